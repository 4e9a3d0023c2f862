//! Tests of the assembly sheet: reproducible bytes, tiling of a large part over pages, a PDF that
//! is written whole.

use super::*;
use crate::tests::sample_part;

#[test]
fn sheet_is_reproducible() {
    let (mut a, mut b) = (Vec::new(), Vec::new());
    Pdf.write(&sample_part(), &ExportOptions::default(), &mut a)
        .unwrap();
    Pdf.write(&sample_part(), &ExportOptions::default(), &mut b)
        .unwrap();
    assert!(a == b, "two writes of the same sheet differ");
}

#[test]
fn a_large_part_tiles_over_several_pages() {
    let mut part = sample_part();
    part.outline = vec![
        [-200.0, -50.0],
        [200.0, -50.0],
        [200.0, 500.0],
        [-200.0, 500.0],
    ];
    let p = pages(&part, &ExportOptions::default()).unwrap();
    // 400 × 550 mm on A4 (186 × 241 mm printable): 3 × 3 tiles + the summary.
    assert_eq!(p.len(), 1 + 9);
    let small = pages(&sample_part(), &ExportOptions::default()).unwrap();
    assert_eq!(small.len(), 2);
}

#[test]
fn tiles_spread_over_the_part_overlap_and_skip_empty_ones() {
    let mut part = sample_part();
    // An L: a 400 mm bar along y and a 400 mm bar along x, 40 mm wide.
    part.outline = vec![
        [-20.0, -50.0],
        [380.0, -50.0],
        [380.0, -10.0],
        [20.0, -10.0],
        [20.0, 350.0],
        [-20.0, 350.0],
    ];
    let o = ExportOptions::default();
    let tiles = Tiles::new(&part, &o);
    let bb = part.bbox();
    let (aw, ah) = (tiles.area[2] - tiles.area[0], tiles.area[3] - tiles.area[1]);
    // The first and last tiles end on the part's edges; neighbours overlap.
    assert!((tiles.xs[0] - bb[0]).abs() < 1e-9);
    assert!((tiles.xs[tiles.xs.len() - 1] + aw - bb[2]).abs() < 1e-9);
    assert!((tiles.ys[tiles.ys.len() - 1] + ah - bb[3]).abs() < 1e-9);
    for w in tiles.xs.windows(2) {
        assert!(w[0] + aw - w[1] >= OVERLAP_MM - 1e-9);
    }
    let kept: usize = (0..tiles.ys.len())
        .map(|r| {
            (0..tiles.xs.len())
                .filter(|&c| tiles.holds_part(&part, r, c))
                .count()
        })
        .sum();
    assert!(kept < tiles.count(), "{kept} of {}", tiles.count());
    assert_eq!(pages(&part, &o).unwrap().len(), 1 + kept);
}

#[test]
fn writes_a_pdf() {
    let mut buf = Vec::new();
    Pdf.write(&sample_part(), &ExportOptions::default(), &mut buf)
        .unwrap();
    assert!(buf.starts_with(b"%PDF-"));
}

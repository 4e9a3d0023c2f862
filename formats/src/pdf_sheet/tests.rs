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
    let o = ExportOptions::default();
    // 400 × 550 mm on A4 (186 × 243 mm of drawing): 3 × 3 tiles as drawn,
    // 2 × 4 turned a quarter (243 mm across the part, 186 along), which
    // the sheet takes.
    assert_eq!(Tiles::with_turn(&part, &o, false).kept(&part), 9);
    assert_eq!(Tiles::with_turn(&part, &o, true).kept(&part), 8);
    let tiles = Tiles::new(&part, &o);
    assert!(tiles.turned);
    assert_eq!(pages(&part, &o).unwrap().len(), 1 + 8);
    // Turned, each tile's part rectangle fills the drawing area exactly.
    let [x0, y0, x1, y1] = tiles.rect(0, 0);
    let (a, b) = (tiles.to_page(0, 0, [x0, y1]), tiles.to_page(0, 0, [x1, y0]));
    let area = tiles.area;
    assert!(
        (a[0] - area[0]).abs() < 1e-9 && (a[1] - area[1]).abs() < 1e-9,
        "{a:?}"
    );
    assert!(
        (b[0] - area[2]).abs() < 1e-9 && (b[1] - area[3]).abs() < 1e-9,
        "{b:?}"
    );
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

#[test]
fn a_printed_plate_has_no_template_pages() {
    let part = crate::tests::printed_sample_part();
    assert_eq!(pages(&part, &ExportOptions::default()).unwrap().len(), 1);
    assert_eq!(
        pages(&sample_part(), &ExportOptions::default())
            .unwrap()
            .len(),
        2
    );
}

#[test]
fn every_text_is_at_least_seven_points() {
    let mut part = sample_part();
    part.outline = vec![
        [-200.0, -50.0],
        [200.0, -50.0],
        [200.0, 500.0],
        [-200.0, 500.0],
    ];
    for part in [part, crate::tests::printed_sample_part()] {
        for page in pages(&part, &ExportOptions::default()).unwrap() {
            for op in &page.ops {
                if let Op::SetFont { size, .. } = op {
                    assert!(size.0 >= 7.0, "a {} pt text", size.0);
                }
            }
        }
    }
}

#[test]
fn press_fits_start_with_a_test_socket() {
    let mut part = sample_part();
    part.press_fit = true;
    assert!(steps(&part).iter().any(|s| s.contains("test socket")));
    part.press_fit = false;
    assert!(!steps(&part).iter().any(|s| s.contains("test socket")));
}

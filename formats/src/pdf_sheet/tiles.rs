//! The assembly sheet's 1:1 template of the plate with numbered sockets,
//! tiled over as many pages as it needs: tiles spread evenly over the part
//! with at least [`OVERLAP_MM`] of overlap, a dashed line on every shared
//! edge, no page for a tile with no part on it.
//!
//! # Units
//! mm on paper and in the part.

use super::*;

/// How the template is tiled over pages: the drawing area of a page, the
/// tiles' lower-left corners in part coordinates across and along (spread
/// evenly from the part's first edge to its last, so every neighbour
/// overlaps by at least [`OVERLAP_MM`] and no tile reaches past the part),
/// and which tiles hold some of the part.
pub(super) struct Tiles {
    /// Drawing area on the page `[x0, y0, x1, y1]`, mm.
    pub(super) area: [f64; 4],
    /// Part `x` of each column's left edge, mm.
    pub(super) xs: Vec<f64>,
    /// Part `y` of each row's lower edge, mm.
    pub(super) ys: Vec<f64>,
}

/// Lower edges of `n` tiles of length `avail` spread over `[start, start + len]`
/// (one tile: centred on it).
fn spread(start: f64, len: f64, avail: f64, n: usize) -> Vec<f64> {
    if n <= 1 {
        return vec![start - (avail - len) / 2.0];
    }
    let step = (len - avail) / (n - 1) as f64;
    (0..n).map(|k| start + step * k as f64).collect()
}

impl Tiles {
    pub(super) fn new(part: &Part, options: &ExportOptions) -> Self {
        let (pw, ph) = options.paper.size_mm();
        let bb = part.bbox();
        let area = [
            MARGIN_MM,
            MARGIN_MM + FOOTER_MM,
            pw - MARGIN_MM,
            ph - MARGIN_MM - HEADER_MM,
        ];
        let (aw, ah) = (area[2] - area[0], area[3] - area[1]);
        let (w, h) = (bb[2] - bb[0], bb[3] - bb[1]);
        let tiles = |len: f64, avail: f64| {
            if len <= avail {
                1
            } else {
                tile_count((len - OVERLAP_MM) / (avail - OVERLAP_MM))
            }
        };
        Tiles {
            area,
            xs: spread(bb[0], w, aw, tiles(w, aw)),
            ys: spread(bb[1], h, ah, tiles(h, ah)),
        }
    }

    /// Tiles across × along.
    pub(super) fn count(&self) -> usize {
        self.xs.len() * self.ys.len()
    }

    /// The tile at `row`, `col` in part coordinates `[x0, y0, x1, y1]`.
    fn rect(&self, row: usize, col: usize) -> [f64; 4] {
        let (aw, ah) = (self.area[2] - self.area[0], self.area[3] - self.area[1]);
        [
            self.xs[col],
            self.ys[row],
            self.xs[col] + aw,
            self.ys[row] + ah,
        ]
    }

    /// Whether the tile at `row`, `col` shows some of the part.
    pub(super) fn holds_part(&self, part: &Part, row: usize, col: usize) -> bool {
        crate::plane::ring_meets_box(&part.outline, self.rect(row, col))
    }
}

/// The template tile at `row`, `col`: header, the cuts clipped to the area,
/// the overlap lines and the scale bar.
pub(super) fn tile_page(
    part: &Part,
    options: &ExportOptions,
    tiles: &Tiles,
    row: usize,
    col: usize,
) -> Page {
    let (_, ph) = options.paper.size_mm();
    let area = tiles.area;
    let (nx, ny) = (tiles.xs.len(), tiles.ys.len());
    let [tx, ty, tx1, ty1] = tiles.rect(row, col);
    let map = |q: Point| [area[0] + (q[0] - tx), area[1] + (q[1] - ty)];
    let mut p = Page::new();
    p.text(
        MARGIN_MM,
        ph - MARGIN_MM - 5.0,
        11.0,
        true,
        format!(
            "Template 1:1, tile row {} of {ny}, column {} of {nx}",
            row + 1,
            col + 1
        ),
    );
    let skipped = (0..ny)
        .flat_map(|r| (0..nx).map(move |c| (r, c)))
        .filter(|&(r, c)| !tiles.holds_part(part, r, c))
        .count();
    let note = if skipped > 0 {
        format!("; {skipped} tile(s) with no part are left out")
    } else {
        String::new()
    };
    p.text(MARGIN_MM, ph - MARGIN_MM - 10.0, 8.0, false, format!("tile covers x {tx:.0}..{tx1:.0} mm, y {ty:.0}..{ty1:.0} mm from the handle centre; green dashed lines: where the neighbouring tiles begin{note}"));
    draw_cuts(&mut p, part, area, [tx, ty, tx1, ty1], map);
    overlap_lines(&mut p, tiles, row, col);
    p.scale_bar(MARGIN_MM, MARGIN_MM + 4.0);
    p
}

/// A dashed green line on every edge the tile shares with a neighbour,
/// where that neighbour's edge falls, named by its tile in the margin
/// outside the drawing; and corner crosses.
fn overlap_lines(p: &mut Page, tiles: &Tiles, row: usize, col: usize) {
    let area = tiles.area;
    let [tx, ty, _, _] = tiles.rect(row, col);
    let (nx, ny) = (tiles.xs.len(), tiles.ys.len());
    let green = || rgb(0.0, 0.6, 0.0);
    p.dashed(true);
    // Neighbours across: the next one's left edge, the previous one's right edge.
    let mut across = Vec::new();
    if col + 1 < nx {
        across.push((tiles.rect(row, col + 1)[0], col + 2, "begins"));
    }
    if col > 0 {
        across.push((tiles.rect(row, col - 1)[2], col, "ends"));
    }
    for (x_part, c, how) in across {
        let x = area[0] + (x_part - tx);
        p.stroke(&[[x, area[1]], [x, area[3]]], false, 0.4, green());
        p.text(
            x - 12.0,
            area[1] - 4.0,
            6.0,
            false,
            format!("tile {},{c} {how}", row + 1),
        );
    }
    let mut along = Vec::new();
    if row + 1 < ny {
        along.push((tiles.rect(row + 1, col)[1], row + 2, "begins"));
    }
    if row > 0 {
        along.push((tiles.rect(row - 1, col)[3], row, "ends"));
    }
    for (y_part, r, how) in along {
        let y = area[1] + (y_part - ty);
        p.stroke(&[[area[0], y], [area[2], y]], false, 0.4, green());
        p.text(
            area[2] + 0.5,
            y - 0.8,
            5.0,
            false,
            format!("{r},{} {how}", col + 1),
        );
    }
    p.dashed(false);
    for c in [
        [area[0], area[1]],
        [area[2], area[1]],
        [area[2], area[3]],
        [area[0], area[3]],
    ] {
        p.stroke(
            &[[c[0] - 3.0, c[1]], [c[0] + 3.0, c[1]]],
            false,
            0.4,
            black(),
        );
        p.stroke(
            &[[c[0], c[1] - 3.0], [c[0], c[1] + 3.0]],
            false,
            0.4,
            black(),
        );
    }
}

/// The number of tiles that cover `ratio` tile widths: its ceiling, saturated
/// past [`MAX_PAGES`] (the caller refuses that many).
#[expect(
    clippy::cast_possible_truncation,
    reason = "the value is clamped to MAX_PAGES + 1 first"
)]
fn tile_count(ratio: f64) -> usize {
    ratio.ceil().clamp(1.0, MAX_PAGES as f64 + 1.0) as usize
}

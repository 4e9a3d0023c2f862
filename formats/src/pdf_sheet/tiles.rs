//! The assembly sheet's 1:1 template of the plate with numbered sockets,
//! tiled over as many pages as it needs: tiles spread evenly over the part
//! with at least [`OVERLAP_MM`] of overlap, a dashed line on every shared
//! edge, no page for a tile with no part on it, and the plate turned a
//! quarter on the page when that needs fewer pages.
//!
//! # Units
//! mm on paper and in the part.

use super::*;

/// How the template is tiled over pages: the drawing area of a page, the
/// tiles' lower-left corners in part coordinates across and along (spread
/// evenly from the part's first edge to its last, so every neighbour
/// overlaps by at least [`OVERLAP_MM`] and no tile reaches past the part),
/// whether the plate is turned on the page, and which tiles hold some of
/// the part.
pub(super) struct Tiles {
    /// Drawing area on the page `[x0, y0, x1, y1]`, mm.
    pub(super) area: [f64; 4],
    /// Part `x` of each column's left edge, mm.
    pub(super) xs: Vec<f64>,
    /// Part `y` of each row's lower edge, mm.
    pub(super) ys: Vec<f64>,
    /// A tile's `[width, height]` in part coordinates, mm: the area's, or
    /// its height and width when turned.
    pub(super) size: [f64; 2],
    /// Whether the plate is turned a quarter counter-clockwise on the page
    /// (its `+x` up the page, its `+y` to the page's left).
    pub(super) turned: bool,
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
    /// The tiling of `part` that needs fewer pages: as drawn, or turned a
    /// quarter (as drawn on a tie).
    pub(super) fn new(part: &Part, options: &ExportOptions) -> Self {
        let drawn = Self::with_turn(part, options, false);
        let turned = Self::with_turn(part, options, true);
        if turned.kept(part) < drawn.kept(part) {
            turned
        } else {
            drawn
        }
    }

    /// The tiling as drawn or turned.
    pub(super) fn with_turn(part: &Part, options: &ExportOptions, turned: bool) -> Self {
        let (pw, ph) = options.paper.size_mm();
        let bb = part.bbox();
        let area = [
            MARGIN_MM,
            MARGIN_MM + FOOTER_MM,
            pw - MARGIN_MM,
            ph - MARGIN_MM - HEADER_MM,
        ];
        let (aw, ah) = (area[2] - area[0], area[3] - area[1]);
        let [tw, th] = if turned { [ah, aw] } else { [aw, ah] };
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
            xs: spread(bb[0], w, tw, tiles(w, tw)),
            ys: spread(bb[1], h, th, tiles(h, th)),
            size: [tw, th],
            turned,
        }
    }

    /// The tiles that hold some of the part: the template's pages.
    pub(super) fn kept(&self, part: &Part) -> usize {
        (0..self.ys.len())
            .map(|r| {
                (0..self.xs.len())
                    .filter(|&c| self.holds_part(part, r, c))
                    .count()
            })
            .sum()
    }

    /// The page point of part point `q` on the tile at `row`, `col`.
    pub(super) fn to_page(&self, row: usize, col: usize, q: Point) -> Point {
        let [tx, ty, _, ty1] = self.rect(row, col);
        if self.turned {
            [self.area[0] + (ty1 - q[1]), self.area[1] + (q[0] - tx)]
        } else {
            [self.area[0] + (q[0] - tx), self.area[1] + (q[1] - ty)]
        }
    }

    /// Tiles across × along.
    pub(super) fn count(&self) -> usize {
        self.xs.len() * self.ys.len()
    }

    /// The tile at `row`, `col` in part coordinates `[x0, y0, x1, y1]`.
    pub(super) fn rect(&self, row: usize, col: usize) -> [f64; 4] {
        [
            self.xs[col],
            self.ys[row],
            self.xs[col] + self.size[0],
            self.ys[row] + self.size[1],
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
    let map = |q: Point| tiles.to_page(row, col, q);
    let mut p = Page::new();
    p.text(
        MARGIN_MM,
        ph - MARGIN_MM - 5.0,
        11.0,
        true,
        format!(
            "Template 1:1, tile row {} of {ny}, column {} of {nx}{}",
            row + 1,
            col + 1,
            if tiles.turned {
                "; the plate turned a quarter: its tip points left"
            } else {
                ""
            }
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
    let [tx, ty, tx1, ty1] = tiles.rect(row, col);
    let (nx, ny) = (tiles.xs.len(), tiles.ys.len());
    let green = || rgb(0.0, 0.6, 0.0);
    p.dashed(true);
    // Neighbours across: the next one's left edge, the previous one's right
    // edge; along: the next one's lower edge, the previous one's upper edge.
    // Each line with its neighbour ("2,1") and whether that tile begins or
    // ends there.
    let mut lines: Vec<([Point; 2], String, &str)> = Vec::new();
    if col + 1 < nx {
        let x = tiles.rect(row, col + 1)[0];
        lines.push((
            [[x, ty], [x, ty1]],
            format!("{},{}", row + 1, col + 2),
            "begins",
        ));
    }
    if col > 0 {
        let x = tiles.rect(row, col - 1)[2];
        lines.push(([[x, ty], [x, ty1]], format!("{},{col}", row + 1), "ends"));
    }
    if row + 1 < ny {
        let y = tiles.rect(row + 1, col)[1];
        lines.push((
            [[tx, y], [tx1, y]],
            format!("{},{}", row + 2, col + 1),
            "begins",
        ));
    }
    if row > 0 {
        let y = tiles.rect(row - 1, col)[3];
        lines.push(([[tx, y], [tx1, y]], format!("{row},{}", col + 1), "ends"));
    }
    for ([a, b], tile, how) in lines {
        let (a, b) = (tiles.to_page(row, col, a), tiles.to_page(row, col, b));
        p.stroke(&[a, b], false, 0.4, green());
        if (a[0] - b[0]).abs() < 1e-9 {
            // A line up the page: named below the drawing.
            p.text(
                a[0] - 12.0,
                area[1] - 4.0,
                7.0,
                false,
                format!("tile {tile} {how}"),
            );
        } else {
            // A line across the page: named in the right margin, "2,1"
            // over "begins".
            p.text(area[2] + 0.5, a[1] - 0.8, 7.0, false, tile);
            p.text(area[2] + 0.5, a[1] - 3.6, 7.0, false, how);
        }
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

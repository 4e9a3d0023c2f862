//! The controller grid, Fujinawa et al. 2017, Sec. 5.5.2 (Fig. 9): square
//! cells of 10 mm inside the outline with a margin to it, none over the
//! handle, mirror-symmetric about the `y` axis and grouped in mirrored pairs
//! that the optimizer treats as one variable. An asymmetric design
//! ([`Symmetry::None`]) keeps every cell as a group of its own.
//!
//! The margin is an exact inset (clipper2, round joins: the Minkowski erosion
//! by a disc), so every cell keeps at least the margin to the outline, also at
//! concave corners. The grid's phase (where its lines fall) is chosen among
//! 1 mm shifts along `y` and the two symmetric phases along `x` (a cell column
//! on the axis, or the axis between two columns) to fit the most cells.
//!
//! # Units
//! Millimetres in the handle frame.

use crate::error::{Error, Field, Result};
use crate::geometry::bands::RegionBands;
use crate::geometry::offset::inset;
use crate::geometry::polygon::{bbox, rects_overlap, Bbox};
use crate::geometry::Point;
use crate::num::{to_i64, to_usize};
use crate::outline::{Outline, Symmetry};
use serde::{Deserialize, Serialize};

/// Default cell side, mm (the paper's).
pub const DEFAULT_CELL_SIZE_MM: f64 = 10.0;
/// Default margin from the outline and the handle to any cell, mm (the paper's ~5 mm).
pub const DEFAULT_MARGIN_MM: f64 = 5.0;
/// Most cells a grid may have (a 3 m × 3 m outline at 10 mm is 90 000).
pub const MAX_CELLS: usize = 100_000;

/// Options of the grid.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GridOptions {
    /// Cell side, mm; default 10.
    pub cell_size_mm: f64,
    /// Smallest distance from a cell to the outline and to the handle, mm; default 5.
    pub margin_mm: f64,
    /// Mirrored pairs of cells, or every cell on its own; default mirror.
    #[serde(default, skip_serializing_if = "Symmetry::is_mirror")]
    pub symmetry: Symmetry,
}

impl Default for GridOptions {
    fn default() -> Self {
        GridOptions {
            cell_size_mm: DEFAULT_CELL_SIZE_MM,
            margin_mm: DEFAULT_MARGIN_MM,
            symmetry: Symmetry::Mirror,
        }
    }
}

/// A cell centre `p` as integer half-cells on a grid of `cell_size_mm`: the
/// key that finds a cell (or its mirror image) by position.
#[allow(clippy::cast_possible_truncation)] // centres lie within ±3 m: far below i64's range
pub(crate) fn cell_key(p: Point, cell_size_mm: f64) -> (i64, i64) {
    (
        (p[0] / cell_size_mm * 2.0).round() as i64,
        (p[1] / cell_size_mm * 2.0).round() as i64,
    )
}

/// The grid: cells and their mirrored pairs.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    /// Options it was built with.
    pub options: GridOptions,
    /// Cell centres, mm, sorted by row (`y`) then `x`.
    pub centers: Vec<Point>,
    /// The groups of cells that share one state: mirrored pairs, indices
    /// into `centers`, `[left, right]` or `[on_axis]`; with
    /// [`Symmetry::None`] every cell alone, `[i]`.
    pub pairs: Vec<Vec<usize>>,
    /// Grid phase: `x` of a cell centre closest to the axis (0 or half a cell), mm.
    pub phase_x_mm: f64,
    /// Grid phase: `y` offset of the cell lines from multiples of the cell size, mm.
    pub phase_y_mm: f64,
}

impl Grid {
    /// Builds the grid of `outline`.
    pub fn build(outline: &Outline, options: GridOptions) -> Result<Self> {
        let s = crate::limits::check(
            Field::CellSize,
            options.cell_size_mm,
            crate::limits::CELL_SIZE_MM,
        )?;
        let m = crate::limits::check(Field::Margin, options.margin_mm, crate::limits::MARGIN_MM)?;
        let region = if m > 0.0 {
            inset(&outline.ring, m)
        } else {
            vec![outline.ring.clone()]
        };
        let h = outline.handle.rect();
        let keep_out: Bbox = [h[0] - m, h[1] - m, h[2] + m, h[3] + m];
        let Some(b) = region.iter().filter_map(|r| bbox(r)).reduce(|a, c| {
            [
                a[0].min(c[0]),
                a[1].min(c[1]),
                a[2].max(c[2]),
                a[3].max(c[3]),
            ]
        }) else {
            return Ok(Grid {
                options,
                centers: vec![],
                pairs: vec![],
                phase_x_mm: 0.0,
                phase_y_mm: 0.0,
            });
        };
        let columns = to_usize(((b[2] - b[0]) / s).ceil()).saturating_add(2);
        let rows = to_usize(((b[3] - b[1]) / s).ceil()).saturating_add(2);
        if columns.saturating_mul(rows) > 4 * MAX_CELLS {
            return Err(Error::invalid(
                "outline",
                format!("a {columns} × {rows} grid of {s} mm cells is larger than heft handles ({MAX_CELLS} cells)"),
            ));
        }
        // One index of the region's edges for the grid's every phase.
        let bands = RegionBands::new(&region, s);
        let mut grid = Grid {
            options,
            pairs: vec![],
            centers: cells_at(&bands, keep_out, b, s, s / 2.0, 0.0),
            phase_x_mm: s / 2.0,
            phase_y_mm: 0.0,
        };
        for phase_x in [s / 2.0, 0.0] {
            for k in 0..to_usize(s.ceil()) {
                let phase_y = k as f64;
                if phase_y >= s {
                    break;
                }
                let centers = cells_at(&bands, keep_out, b, s, phase_x, phase_y);
                if centers.len() > grid.centers.len() {
                    grid = Grid {
                        options,
                        pairs: vec![],
                        centers,
                        phase_x_mm: phase_x,
                        phase_y_mm: phase_y,
                    };
                }
            }
        }
        match options.symmetry {
            Symmetry::Mirror => grid.pair_up(),
            Symmetry::None => grid.pairs = (0..grid.centers.len()).map(|i| vec![i]).collect(),
        }
        Ok(grid)
    }

    /// Groups cells into mirrored pairs and drops any without a mirror image.
    fn pair_up(&mut self) {
        let s = self.options.cell_size_mm;
        let key = |p: Point| cell_key(p, s);
        let index = self.index();
        let mut keep = Vec::new();
        let mut pairs = Vec::new();
        for (i, &p) in self.centers.iter().enumerate() {
            if p[0].abs() < s * 0.25 {
                pairs.push(vec![i]);
                keep.push(i);
            } else if p[0] < 0.0 {
                if let Some(&j) = index.get(&key([-p[0], p[1]])) {
                    pairs.push(vec![i, j]);
                    keep.extend([i, j]);
                }
            }
        }
        // Renumber so that cells are in row order and pairs refer to kept cells.
        keep.sort_unstable();
        let renum: std::collections::HashMap<usize, usize> = keep
            .iter()
            .enumerate()
            .map(|(new, &old)| (old, new))
            .collect();
        self.centers = keep.iter().map(|&i| self.centers[i]).collect();
        self.pairs = pairs
            .into_iter()
            .map(|p| p.into_iter().map(|i| renum[&i]).collect())
            .collect();
    }

    /// The mirrored pair of each cell: #cells, indices into `pairs`.
    pub(crate) fn pair_of(&self) -> Vec<usize> {
        let mut pair_of = vec![0; self.centers.len()];
        for (p, cells) in self.pairs.iter().enumerate() {
            for &i in cells {
                pair_of[i] = p;
            }
        }
        pair_of
    }

    /// The cells by their `cell_key`.
    pub fn index(&self) -> std::collections::HashMap<(i64, i64), usize> {
        let s = self.options.cell_size_mm;
        self.centers
            .iter()
            .enumerate()
            .map(|(i, &p)| (cell_key(p, s), i))
            .collect()
    }

    /// The square of cell `i` shrunk to side `side_mm`, `[x0, y0, x1, y1]`.
    pub fn square(&self, i: usize, side_mm: f64) -> Bbox {
        let c = self.centers[i];
        let h = side_mm / 2.0;
        [c[0] - h, c[1] - h, c[0] + h, c[1] + h]
    }
}

fn cells_at(
    region: &RegionBands,
    keep_out: Bbox,
    b: Bbox,
    s: f64,
    phase_x: f64,
    phase_y: f64,
) -> Vec<Point> {
    let mut out = Vec::new();
    // Centres at x = phase_x + k s (symmetric set), y = phase_y + s/2 + k s.
    let kx_max = to_i64(((b[2].abs().max(b[0].abs()) - phase_x) / s).ceil()) + 1;
    let ky0 = to_i64(((b[1] - phase_y) / s).floor()) - 1;
    let ky1 = to_i64(((b[3] - phase_y) / s).ceil()) + 1;
    for ky in ky0..=ky1 {
        let cy = phase_y + s / 2.0 + ky as f64 * s;
        for kx in -kx_max..=kx_max {
            let cx = phase_x + kx as f64 * s;
            let r = [cx - s / 2.0, cy - s / 2.0, cx + s / 2.0, cy + s / 2.0];
            if !rects_overlap(r, keep_out) && region.rect_inside(r) {
                out.push([cx, cy]);
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::polygon::{point_in_ring, point_segment_distance};

    #[test]
    fn paper_frame_grid_is_symmetric_and_inside_margin() {
        let o = Outline::resolve("paper-frame", None).unwrap();
        let g = Grid::build(&o, GridOptions::default()).unwrap();
        // Inset frame: x in [-95, 95], y in [45, 295]: at most 19 × 25 cells.
        assert!(g.centers.len() >= 18 * 24, "{} cells", g.centers.len());
        for (i, &c) in g.centers.iter().enumerate() {
            let sq = g.square(i, 10.0);
            // Every corner at least 5 mm inside the outline.
            for p in [
                [sq[0], sq[1]],
                [sq[2], sq[1]],
                [sq[2], sq[3]],
                [sq[0], sq[3]],
            ] {
                assert!(
                    p[0].abs() <= 95.0 + 1e-6 && p[1] >= 45.0 - 1e-6 && p[1] <= 295.0 + 1e-6,
                    "{p:?}"
                );
                assert!(point_in_ring(p, &o.ring) || p[1] == 300.0);
            }
            // Not over the handle nor within the margin of it.
            assert!(!rects_overlap(sq, [-20.0, -45.0, 20.0, 45.0]), "cell {c:?}");
        }
        let cells_in_pairs: usize = g.pairs.iter().map(|p| p.len()).sum();
        assert_eq!(cells_in_pairs, g.centers.len());
        for p in &g.pairs {
            if let [a, b] = p[..] {
                assert_eq!(g.centers[a][0], -g.centers[b][0]);
                assert_eq!(g.centers[a][1], g.centers[b][1]);
            }
        }
    }

    fn point_rect_distance(p: Point, r: Bbox) -> f64 {
        let dx = (r[0] - p[0]).max(p[0] - r[2]).max(0.0);
        let dy = (r[1] - p[1]).max(p[1] - r[3]).max(0.0);
        (dx * dx + dy * dy).sqrt()
    }

    #[test]
    fn concave_corner_keeps_margin() {
        // A T: the corners where the bar meets the stem are concave.
        let o = Outline::new(
            "t".into(),
            vec![
                [-15.0, -50.0],
                [15.0, -50.0],
                [15.0, 100.0],
                [80.0, 100.0],
                [80.0, 160.0],
                [-80.0, 160.0],
                [-80.0, 100.0],
                [-15.0, 100.0],
            ],
            crate::outline::DEFAULT_HANDLE,
            std::path::Path::new("t"),
        )
        .unwrap();
        let g = Grid::build(&o, GridOptions::default()).unwrap();
        assert!(g.centers.len() >= 20, "{} cells", g.centers.len());
        for i in 0..g.centers.len() {
            let sq = g.square(i, 10.0);
            let corners = [
                [sq[0], sq[1]],
                [sq[2], sq[1]],
                [sq[2], sq[3]],
                [sq[0], sq[3]],
            ];
            for k in 0..o.ring.len() {
                let (a, b) = (o.ring[k], o.ring[(k + 1) % o.ring.len()]);
                // The segment does not cross the square, so its distance is
                // attained at an endpoint or a corner.
                let d = corners
                    .iter()
                    .map(|&c| point_segment_distance(c, a, b))
                    .chain([point_rect_distance(a, sq), point_rect_distance(b, sq)])
                    .fold(f64::INFINITY, f64::min);
                assert!(
                    d >= 5.0 - 1e-3,
                    "cell {:?} is {d} mm from edge {a:?}-{b:?}",
                    g.centers[i]
                );
            }
        }
    }
}

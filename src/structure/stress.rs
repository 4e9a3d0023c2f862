//! Stresses of the plate and the measures the analysis reports of them:
//! the larger principal stress magnitude, the stress averaged over a disc
//! (the area method of the theory of critical distances, Taylor 2007,
//! "The Theory of Critical Distances", Elsevier, ch. 2), the area's
//! quantiles, the tip's deflection.
//!
//! # Units
//! mm, MPa.

use super::mesh::PlateMesh;
use crate::geometry::buckets::Buckets;
use crate::num::{to_i64, to_usize};
use heft_formats::Point;
use nalgebra::SVector;

/// The larger principal stress magnitude of `(σ_xx, σ_yy, τ_xy)`.
pub(crate) fn principal(s: SVector<f64, 3>) -> f64 {
    let c = (s[0] + s[1]) / 2.0;
    let r = (((s[0] - s[1]) / 2.0).powi(2) + s[2] * s[2]).sqrt();
    c.abs() + r
}

/// The index and value of the largest of `v` (0 when none is positive).
pub(crate) fn argmax(v: &[f64]) -> (usize, f64) {
    v.iter().copied().enumerate().fold(
        (0, 0.0),
        |best, (i, x)| if x > best.1 { (i, x) } else { best },
    )
}

/// Sub-triangles per edge of a triangle in [`averaged`]: each triangle
/// is sampled at the centroids of its `n²` sub-triangles.
const AVERAGE_SUBDIVISION: usize = 3;
/// The share of the largest centroid-sampled average above which a
/// triangle's average is measured with the sub-triangles.
const AVERAGE_REFINE_SHARE: f64 = 0.5;

/// Most grid cells of [`Samples`] per sample (the grid's cells grow past
/// the averaging radius when the samples are fewer).
const CELLS_PER_SAMPLE: usize = 4;
/// Cells of [`Samples`] across the averaging radius, at most: a disc's
/// `(2·2 + 1)²` cells hold 6.25 r² of samples, against 9 r² in the 3 × 3
/// cells of radius-wide ones, for its π r².
const CELLS_PER_RADIUS: f64 = 2.0;

/// Samples of a field constant on each triangle, on a row-major grid of
/// square cells: the samples sorted by cell, so a disc's samples lie in
/// one run of cells per row it crosses.
struct Samples {
    /// Positions, mm, by cell.
    x: Vec<f64>,
    y: Vec<f64>,
    /// Area, mm², and area × value.
    area: Vec<f64>,
    weighted: Vec<f64>,
    radius_mm: f64,
    /// The grid: lower corner, cell size, the cells a disc reaches on
    /// each side of its centre's, cells per row and rows; `start`
    /// (#cells + 1) indexes the sorted samples of each cell.
    origin: Point,
    cell_mm: f64,
    span: usize,
    nx: usize,
    ny: usize,
    start: Vec<usize>,
}

impl Samples {
    /// The triangles `of` of `mesh` sampled at the centroids of their
    /// `n²` sub-triangles.
    fn new(
        mesh: &PlateMesh,
        of: impl ExactSizeIterator<Item = usize>,
        value: &[f64],
        n: usize,
        radius_mm: f64,
    ) -> Self {
        let mut sub = Vec::with_capacity(n * n);
        let nf = n as f64;
        for i in 0..n {
            for j in 0..n - i {
                let (a, b) = (i as f64, j as f64);
                sub.push([(a + 1.0 / 3.0) / nf, (b + 1.0 / 3.0) / nf]);
                if i + j + 1 < n {
                    sub.push([(a + 2.0 / 3.0) / nf, (b + 2.0 / 3.0) / nf]);
                }
            }
        }
        let share = 1.0 / sub.len() as f64;
        let mut points = Vec::with_capacity(of.len() * sub.len());
        for k in of {
            let [p0, p1, p2] = mesh.corners(k);
            let w = mesh.area(k) * share;
            for l in &sub {
                let l2 = 1.0 - l[0] - l[1];
                let p = [
                    l[0] * p0[0] + l[1] * p1[0] + l2 * p2[0],
                    l[0] * p0[1] + l[1] * p1[1] + l2 * p2[1],
                ];
                points.push((p, w, value[k]));
            }
        }
        let (mut lo, mut hi) = ([f64::MAX; 2], [f64::MIN; 2]);
        for (p, _, _) in &points {
            for i in 0..2 {
                lo[i] = lo[i].min(p[i]);
                hi[i] = hi[i].max(p[i]);
            }
        }
        if points.is_empty() {
            (lo, hi) = ([0.0; 2], [0.0; 2]);
        }
        let most = CELLS_PER_SAMPLE * points.len() + 1;
        let mut cell_mm = (radius_mm / CELLS_PER_RADIUS).max(1e-9);
        let cells = |axis: usize, size: f64| to_usize(((hi[axis] - lo[axis]) / size).floor()) + 1;
        while cells(0, cell_mm).saturating_mul(cells(1, cell_mm)) > most {
            cell_mm *= 2.0;
        }
        let (nx, ny) = (cells(0, cell_mm), cells(1, cell_mm));
        let cell_of = |p: Point| {
            let i = to_usize((p[0] - lo[0]) / cell_mm).min(nx - 1);
            let j = to_usize((p[1] - lo[1]) / cell_mm).min(ny - 1);
            j * nx + i
        };
        let mut start = vec![0usize; nx * ny + 1];
        for (p, _, _) in &points {
            start[cell_of(*p) + 1] += 1;
        }
        for c in 0..nx * ny {
            start[c + 1] += start[c];
        }
        let mut fill = start.clone();
        let len = points.len();
        let (mut x, mut y, mut area, mut weighted) = (
            vec![0.0; len],
            vec![0.0; len],
            vec![0.0; len],
            vec![0.0; len],
        );
        for (p, w, v) in points {
            let c = cell_of(p);
            let at = fill[c];
            fill[c] += 1;
            (x[at], y[at], area[at], weighted[at]) = (p[0], p[1], w, w * v);
        }
        Self {
            x,
            y,
            area,
            weighted,
            radius_mm,
            origin: lo,
            cell_mm,
            span: to_usize((radius_mm / cell_mm).ceil()).max(1),
            nx,
            ny,
            start,
        }
    }

    /// The area-weighted mean of the samples within the radius of `c`.
    fn mean_about(&self, c: Point) -> Option<f64> {
        let r2 = self.radius_mm * self.radius_mm;
        let (mut sum, mut area) = (0.0, 0.0);
        let span = i64::try_from(self.span).unwrap_or(i64::MAX);
        // The cells within `span` of the one holding `v`, clipped to the
        // grid; none when the grid lies beyond them.
        let cells = |v: f64, o: f64, n: usize| {
            let k = to_i64(((v - o) / self.cell_mm).floor());
            let last = i64::try_from(n).unwrap_or(i64::MAX) - 1;
            let (lo, hi) = (
                k.saturating_sub(span).max(0),
                k.saturating_add(span).min(last),
            );
            let index = |i: i64| usize::try_from(i).unwrap_or(0);
            (lo <= hi).then(|| (index(lo), index(hi)))
        };
        let (Some((i0, i1)), Some((j0, j1))) = (
            cells(c[0], self.origin[0], self.nx),
            cells(c[1], self.origin[1], self.ny),
        ) else {
            return None;
        };
        for row in j0..=j1 {
            let run = self.start[row * self.nx + i0]..self.start[row * self.nx + i1 + 1];
            // Branch-free: about half of a run's samples lie in the disc.
            for (((x, y), w), a) in self.x[run.clone()]
                .iter()
                .zip(&self.y[run.clone()])
                .zip(&self.weighted[run.clone()])
                .zip(&self.area[run])
            {
                let (dx, dy) = (x - c[0], y - c[1]);
                let inside = f64::from(u8::from(dx * dx + dy * dy <= r2));
                sum += inside * w;
                area += inside * a;
            }
        }
        (area > 0.0).then(|| sum / area)
    }
}

/// Each triangle's value averaged, by area, over the disc of `radius_mm`
/// about its centroid. The triangles' parts in the disc are measured by
/// their centroids, and for the triangles whose average is at least
/// [`AVERAGE_REFINE_SHARE`] of the largest, by the centroids of their
/// sub-triangles ([`AVERAGE_SUBDIVISION`]): a triangle about as large as
/// the disc is then counted by the part of it inside. Only the triangles
/// that can reach those discs are sub-sampled: those whose centroid lies
/// within the radius plus the farthest any triangle's corner lies from
/// its centroid.
pub(crate) fn averaged(mesh: &PlateMesh, value: &[f64], radius_mm: f64) -> Vec<f64> {
    averaged_first(mesh, value, radius_mm, mesh.triangles.len())
}

/// [`averaged`] of the first `count` triangles only (#count), over the
/// discs of the whole mesh: of a mirrored mesh's half (`super::mirror`),
/// whose other half has the same averages.
pub(crate) fn averaged_first(
    mesh: &PlateMesh,
    value: &[f64],
    radius_mm: f64,
    count: usize,
) -> Vec<f64> {
    let nt = mesh.triangles.len();
    let coarse_samples = Samples::new(mesh, 0..nt, value, 1, radius_mm);
    let mut out: Vec<f64> = (0..count.min(nt))
        .map(|k| {
            coarse_samples
                .mean_about(mesh.centroid(k))
                .unwrap_or(value[k])
        })
        .collect();
    let top = out.iter().copied().fold(0.0, f64::max);
    let refined: Vec<usize> = (0..out.len())
        .filter(|&k| out[k] >= AVERAGE_REFINE_SHARE * top)
        .collect();
    let corner_reach = (0..nt)
        .map(|k| {
            let c = mesh.centroid(k);
            mesh.corners(k)
                .iter()
                .map(|p| (p[0] - c[0]).powi(2) + (p[1] - c[1]).powi(2))
                .fold(0.0, f64::max)
        })
        .fold(0.0, f64::max)
        .sqrt();
    let reach = radius_mm + corner_reach;
    let reach2 = reach * reach;
    let near_refined = Buckets::new(refined.iter().map(|&k| mesh.centroid(k)), reach.max(1e-9));
    let reached: Vec<usize> = (0..nt)
        .filter(|&j| {
            let p = mesh.centroid(j);
            near_refined.near(p).any(|i| {
                let q = mesh.centroid(refined[i]);
                (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) <= reach2
            })
        })
        .collect();
    let fine = Samples::new(
        mesh,
        reached.into_iter(),
        value,
        AVERAGE_SUBDIVISION,
        radius_mm,
    );
    for k in refined {
        out[k] = fine.mean_about(mesh.centroid(k)).unwrap_or(out[k]);
    }
    out
}

/// The value exceeded on a fraction `1 − q` of the mesh's area.
pub(crate) fn area_quantile(mesh: &PlateMesh, value: &[f64], q: f64) -> f64 {
    let mut order: Vec<usize> = (0..value.len()).collect();
    order.sort_by(|&a, &b| value[a].total_cmp(&value[b]));
    let total = mesh.total_area();
    let mut acc = 0.0;
    for k in order {
        acc += mesh.area(k);
        if acc >= q * total {
            return value[k];
        }
    }
    0.0
}

/// `|w|` at the vertex farthest along `+y` (the largest of ties within 1 µm).
pub(crate) fn tip_deflection(mesh: &PlateMesh, w: &[f64]) -> f64 {
    let top = mesh.vertices.iter().map(|p| p[1]).fold(f64::MIN, f64::max);
    mesh.vertices
        .iter()
        .zip(w)
        .filter(|(p, _)| p[1] >= top - 1e-3)
        .map(|(_, w)| w.abs())
        .fold(0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::structure::mesh::{test_part, MeshOptions};

    #[test]
    fn averaged_sub_samples_every_triangle_a_refined_disc_reaches() {
        // A peaked value on a coarse mesh of a strip with a hole: every
        // refined triangle's average is what sub-sampling all triangles
        // gives.
        let mut part = test_part(
            vec![[-30.0, -10.0], [30.0, -10.0], [30.0, 120.0], [-30.0, 120.0]],
            [-10.0, -10.0, 10.0, 10.0],
        );
        part.holes.push(heft_formats::SquareHole {
            center_mm: [0.0, 40.0],
            side_mm: 8.0,
        });
        let options = MeshOptions {
            max_area_mm2: 20.0,
            ..MeshOptions::default()
        };
        let mesh = PlateMesh::of_part(&part, &options).unwrap();
        let nt = mesh.triangles.len();
        let value: Vec<f64> = (0..nt)
            .map(|k| {
                let c = mesh.centroid(k);
                1.0 / (1.0 + (c[0] - 4.0).powi(2) + (c[1] - 36.0).powi(2))
            })
            .collect();
        let radius_mm = 5.5;
        let got = averaged(&mesh, &value, radius_mm);
        let coarse = Samples::new(&mesh, 0..nt, &value, 1, radius_mm);
        let all = Samples::new(&mesh, 0..nt, &value, AVERAGE_SUBDIVISION, radius_mm);
        let first: Vec<f64> = (0..nt)
            .map(|k| coarse.mean_about(mesh.centroid(k)).unwrap_or(value[k]))
            .collect();
        let top = first.iter().copied().fold(0.0, f64::max);
        let mut refined = 0;
        for k in 0..nt {
            let want = if first[k] >= AVERAGE_REFINE_SHARE * top {
                refined += 1;
                all.mean_about(mesh.centroid(k)).unwrap_or(first[k])
            } else {
                first[k]
            };
            assert!(
                (got[k] - want).abs() <= 1e-12 * want.abs(),
                "triangle {k}: {} vs {want}",
                got[k]
            );
        }
        assert!(refined > 3 && refined < nt / 2, "{refined} of {nt} refined");
    }
}

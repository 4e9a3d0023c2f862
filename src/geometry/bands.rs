//! Many rectangles tested against one region (an outer ring and its
//! holes, even–odd) by horizontal bands of the rings' edges: an edge is
//! listed in every band its `y` range meets, so a rectangle meets only the
//! edges of the bands it spans, and its centre's crossing count (the
//! even–odd rule along `+x`) only those of its centre's band. The answers
//! are those of [`super::polygon::rect_inside_region`], edge for edge and
//! bit for bit (`tests`); a grid of `n` cells over a ring of `m` edges
//! costs about `n · m / #bands` instead of `n · m`.
//!
//! # Units
//! mm.

use super::polygon::{segment_crosses_open_rect, Bbox, Ring};
use super::Point;
use crate::num::to_usize;

/// Most bands (a band is never thinner than the region's height over this).
const MAX_BANDS: usize = 4096;

/// A region's edges by horizontal band.
#[derive(Debug, Clone)]
pub(crate) struct RegionBands {
    /// The lowest `y` of the rings, mm.
    y0: f64,
    /// Band height, mm.
    band_mm: f64,
    /// Per band, the edges `(ring[k], ring[k + 1])` whose `y` range meets
    /// it: #bands lists.
    bands: Vec<Vec<(Point, Point)>>,
}

impl RegionBands {
    /// The bands of `rings`, each `band_mm` high (at least the region's
    /// height over [`MAX_BANDS`]).
    pub(crate) fn new(rings: &[Ring], band_mm: f64) -> Self {
        let ys = || rings.iter().flatten().map(|p| p[1]);
        let (y0, y1) = (
            ys().fold(f64::INFINITY, f64::min),
            ys().fold(f64::NEG_INFINITY, f64::max),
        );
        if !(y0.is_finite() && y1.is_finite()) || y0 > y1 {
            return Self {
                y0: 0.0,
                band_mm: 1.0,
                bands: Vec::new(),
            };
        }
        let band_mm = band_mm.max((y1 - y0) / MAX_BANDS as f64).max(1e-9);
        let n = (to_usize(((y1 - y0) / band_mm).floor()) + 1).min(MAX_BANDS + 1);
        let mut out = Self {
            y0,
            band_mm,
            bands: vec![Vec::new(); n],
        };
        for ring in rings {
            for k in 0..ring.len() {
                let (p, q) = (ring[k], ring[(k + 1) % ring.len()]);
                for b in out.band(p[1].min(q[1]))..=out.band(p[1].max(q[1])) {
                    out.bands[b].push((p, q));
                }
            }
        }
        out
    }

    /// The band of height `y`, clamped to the bands.
    fn band(&self, y: f64) -> usize {
        let k = ((y - self.y0) / self.band_mm).floor();
        to_usize(k).min(self.bands.len().saturating_sub(1))
    }

    /// Whether the closed rectangle `r` lies inside the region with no
    /// edge passing through its interior: `rect_inside_region(r, rings)`.
    pub(crate) fn rect_inside(&self, r: Bbox) -> bool {
        let Some(last) = self.bands.len().checked_sub(1) else {
            return false;
        };
        let c = [(r[0] + r[2]) / 2.0, (r[1] + r[3]) / 2.0];
        let top = self.y0 + self.band_mm * (last + 1) as f64;
        if !(c[1] >= self.y0 && c[1] <= top) {
            return false;
        }
        // The crossing rule of `point_in_ring`, each edge taken from its
        // later vertex as that function does.
        let mut inside = false;
        for &(p, q) in &self.bands[self.band(c[1])] {
            let (a, b) = (q, p);
            if (a[1] > c[1]) != (b[1] > c[1]) {
                let x = a[0] + (c[1] - a[1]) * (b[0] - a[0]) / (b[1] - a[1]);
                if c[0] < x {
                    inside = !inside;
                }
            }
        }
        inside
            && !(self.band(r[1])..=self.band(r[3])).any(|b| {
                self.bands[b]
                    .iter()
                    .any(|&(p, q)| segment_crosses_open_rect(p, q, r, 1e-9))
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::polygon::rect_inside_region;

    /// A star-shaped ring of `n` points about the origin, radius varying.
    fn star(n: usize, seed: u64) -> Ring {
        let mut rng = crate::rng::Rng::new(seed);
        (0..n)
            .map(|k| {
                let t = std::f64::consts::TAU * k as f64 / n as f64;
                let r = 60.0 + 40.0 * rng.uniform();
                [r * t.cos(), r * t.sin()]
            })
            .collect()
    }

    #[test]
    fn the_bands_answer_as_the_rings_do_for_every_rectangle() {
        for seed in 0..6 {
            let outer = star(40 + 20 * usize::try_from(seed).unwrap(), seed);
            let hole: Ring = vec![[-10.0, -10.0], [-10.0, 10.0], [10.0, 10.0], [10.0, -10.0]];
            let rings = vec![outer, hole];
            let mut rng = crate::rng::Rng::new(100 + seed);
            for band_mm in [0.5, 10.0, 1e3] {
                let bands = RegionBands::new(&rings, band_mm);
                let (mut inside, mut n) = (0, 0);
                for _ in 0..2000 {
                    let (x, y) = (240.0 * rng.uniform() - 120.0, 240.0 * rng.uniform() - 120.0);
                    let s = 1.0 + 15.0 * rng.uniform();
                    let r = [x, y, x + s, y + s];
                    let want = rect_inside_region(r, &rings);
                    assert_eq!(
                        bands.rect_inside(r),
                        want,
                        "seed {seed}, band {band_mm}, {r:?}"
                    );
                    inside += usize::from(want);
                    n += 1;
                }
                assert!(inside > n / 10 && inside < n, "{inside} of {n} inside");
            }
        }
        // Cells on the grid of a square's own vertices, touching its edges.
        let square: Ring = vec![[0.0, 0.0], [50.0, 0.0], [50.0, 50.0], [0.0, 50.0]];
        let rings = vec![square];
        let bands = RegionBands::new(&rings, 10.0);
        for i in -2..7 {
            for j in -2..7 {
                let r = [
                    10.0 * f64::from(i),
                    10.0 * f64::from(j),
                    10.0 * f64::from(i + 1),
                    10.0 * f64::from(j + 1),
                ];
                assert_eq!(bands.rect_inside(r), rect_inside_region(r, &rings), "{r:?}");
            }
        }
        assert!(!RegionBands::new(&[], 10.0).rect_inside([0.0, 0.0, 1.0, 1.0]));
    }
}

//! Web constraints: the material left between neighbouring cuts must be at
//! least the minimum web (default 1 mm) so the plate can be cut and stays
//! rigid. On the 10 mm grid with 9.1 mm sockets (9 mm balls plus clearance)
//! two orthogonally adjacent balls would leave 0.9 mm, and a 9 mm square next
//! to a socket 0.95 mm; so the design stages keep to:
//!
//! - no two balls in cells whose sockets would be closer than the web
//!   (`α_p + α_q ≤ 1` in weight placement, and never both after rounding);
//! - a carving next to a ball at most the side that leaves the web:
//!   the distance from the socket's centre to the square,
//!   `√(max(|dx| − s/2, 0)² + max(|dy| − s/2, 0)²)`, at least `r + web`;
//! - carvings next to each other at most `c − web` wide.
//!
//! The manufacturability check of webs measures the same quantities on the
//! cut geometry.
//!
//! # Units
//! mm.

use super::grid::Grid;

/// Default minimum web between neighbouring cuts, mm.
pub const DEFAULT_MIN_WEB_MM: f64 = 1.0;

/// The web rules of a grid for one socket size.
#[derive(Debug, Clone)]
pub struct WebRules {
    /// Pairs that cannot both hold balls, `(p, q)` with `p ≤ q`; `(p, p)`
    /// means pair `p` cannot hold balls at all (its own cells are too close).
    pub ball_conflicts: Vec<(usize, usize)>,
    /// For every pair, the pairs with a cell next to one of its cells.
    pub neighbours: Vec<Vec<usize>>,
    /// Largest carving ratio of a cell next to a ball.
    pub carve_ratio_next_to_ball: f64,
    /// Largest carving ratio anywhere (squares next to squares).
    pub carve_ratio_max: f64,
    /// For every pair, the pairs of [`WebRules::ball_conflicts`] it is in
    /// (itself when it cannot hold a ball at all), so that a ball is checked
    /// in the time of its own conflicts.
    conflicts_of: Vec<Vec<usize>>,
}

/// Largest square side next to a socket of radius `r` at centre offset `(dx, dy)`.
///
/// With `t` half the side, `a ≥ b` the offset's components: the distance is
/// `a − t` once `t ≥ b`, so the side is `2 (a − r − web)` when that leaves
/// `t ≥ b`; otherwise `t` is the smaller root of
/// `(a − t)² + (b − t)² = (r + web)²`.
fn square_cap(dx: f64, dy: f64, r: f64, web: f64) -> f64 {
    let need = r + web;
    let (a, b) = (dx.abs().max(dy.abs()), dx.abs().min(dy.abs()));
    if a.hypot(b) < need {
        return 0.0;
    }
    if a - b >= need {
        return 2.0 * (a - need);
    }
    let t = ((a + b) - (2.0 * need * need - (a - b).powi(2)).sqrt()) / 2.0;
    2.0 * t
}

impl WebRules {
    /// The rules of `grid` for sockets of `socket_diameter_mm`.
    pub fn new(
        grid: &Grid,
        socket_diameter_mm: f64,
        min_web_mm: f64,
        max_carve_ratio: f64,
    ) -> Self {
        let c = grid.options.cell_size_mm;
        let n = grid.pairs.len();
        let pair_of = grid.pair_of();
        let key = |p: &[f64; 2]| super::grid::cell_key(*p, c);
        let index = grid.index();
        let r = socket_diameter_mm / 2.0;
        let mut conflicts = std::collections::BTreeSet::new();
        let mut neighbours = vec![std::collections::BTreeSet::new(); n];
        let mut cap_side = f64::INFINITY;
        for (i, p) in grid.centers.iter().enumerate() {
            let k = key(p);
            for (kx, ky) in [
                (-2, -2),
                (-2, 0),
                (-2, 2),
                (0, -2),
                (0, 2),
                (2, -2),
                (2, 0),
                (2, 2),
            ] {
                let Some(&j) = index.get(&(k.0 + kx, k.1 + ky)) else {
                    continue;
                };
                let (a, b) = (pair_of[i], pair_of[j]);
                neighbours[a].insert(b);
                let (dx, dy) = (grid.centers[j][0] - p[0], grid.centers[j][1] - p[1]);
                if (dx * dx + dy * dy).sqrt() < socket_diameter_mm + min_web_mm - 1e-9 {
                    conflicts.insert((a.min(b), a.max(b)));
                }
                cap_side = cap_side.min(square_cap(dx, dy, r, min_web_mm));
            }
        }
        let ratio = |side: f64| (side / c).powi(2).min(max_carve_ratio);
        let mut conflicts_of = vec![Vec::new(); n];
        for &(a, b) in &conflicts {
            conflicts_of[a].push(b);
            if a != b {
                conflicts_of[b].push(a);
            }
        }
        WebRules {
            conflicts_of,
            ball_conflicts: conflicts.into_iter().collect(),
            neighbours: neighbours
                .into_iter()
                .map(|s| s.into_iter().collect())
                .collect(),
            carve_ratio_next_to_ball: if cap_side.is_finite() {
                ratio(cap_side)
            } else {
                max_carve_ratio
            },
            carve_ratio_max: ratio(c - min_web_mm),
        }
    }

    #[cfg(test)]
    /// Whether the ball flags break a ball conflict.
    pub(crate) fn violated(&self, balls: &[bool]) -> bool {
        self.ball_conflicts
            .iter()
            .any(|&(p, q)| balls[p] && balls[q])
    }

    /// Whether pair `p` may hold a ball given the other flags.
    pub(crate) fn ball_allowed(&self, p: usize, balls: &[bool]) -> bool {
        self.conflicts_of[p].iter().all(|&q| q != p && !balls[q])
    }

    /// Upper bound of each pair's carving ratio given the balls.
    pub(crate) fn carve_caps(&self, balls: &[bool]) -> Vec<f64> {
        (0..balls.len()).map(|p| self.carve_cap(p, balls)).collect()
    }

    /// Upper bound of pair `p`'s carving ratio given the balls.
    pub(crate) fn carve_cap(&self, p: usize, balls: &[bool]) -> f64 {
        if self.neighbours[p].iter().any(|&q| balls[q]) {
            self.carve_ratio_next_to_ball.min(self.carve_ratio_max)
        } else {
            self.carve_ratio_max
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::design::grid::GridOptions;
    use crate::outline::Outline;

    #[test]
    fn paper_grid_rules() {
        let o = Outline::resolve("paper-frame", None).unwrap();
        let g = Grid::build(&o, GridOptions::default()).unwrap();
        let w = WebRules::new(&g, 9.1, 1.0, 0.81);
        // Orthogonal neighbours conflict (0.9 mm web), diagonal ones do not.
        assert!(!w.ball_conflicts.is_empty());
        // A square next to a 9.1 mm socket: 10 − s/2 − 4.55 ≥ 1 → s ≤ 8.9 mm.
        assert!(
            (w.carve_ratio_next_to_ball - 0.89f64.powi(2)).abs() < 1e-9,
            "{}",
            w.carve_ratio_next_to_ball
        );
        // Squares next to squares: 10 − 9 = 1 mm web, the paper's 0.81 stays.
        assert!((w.carve_ratio_max - 0.81).abs() < 1e-12);
        let mut balls = vec![false; g.pairs.len()];
        let (p, q) = w
            .ball_conflicts
            .iter()
            .copied()
            .find(|(a, b)| a != b)
            .unwrap();
        balls[p] = true;
        assert!(!w.ball_allowed(q, &balls));
        balls[q] = true;
        assert!(w.violated(&balls));
    }

    /// `ball_allowed` by the per-pair lists says what a scan of every
    /// conflict says, for every pair of a paper-frame grid under ball sets
    /// of every density.
    #[test]
    fn ball_allowed_agrees_with_the_list_of_conflicts() {
        let o = Outline::resolve("paper-frame", None).unwrap();
        let g = Grid::build(&o, GridOptions::default()).unwrap();
        let w = WebRules::new(&g, 9.1, 1.0, 0.81);
        let n = g.pairs.len();
        let scan = |p: usize, balls: &[bool]| {
            w.ball_conflicts
                .iter()
                .all(|&(a, b)| !((a == p && (b == p || balls[b])) || (b == p && balls[a])))
        };
        let mut state = 0x9e37_79b9_7f4a_7c15_u64;
        let (mut allowed, mut refused) = (0, 0);
        for every in [2_u64, 3, 5, 9] {
            let balls: Vec<bool> = (0..n)
                .map(|_| {
                    state ^= state << 13;
                    state ^= state >> 7;
                    state ^= state << 17;
                    state.is_multiple_of(every)
                })
                .collect();
            for p in 0..n {
                let ok = w.ball_allowed(p, &balls);
                assert_eq!(ok, scan(p, &balls), "pair {p}, one in {every}");
                if ok {
                    allowed += 1;
                } else {
                    refused += 1;
                }
            }
        }
        assert!(
            allowed > 0 && refused > 0,
            "{allowed} allowed, {refused} refused"
        );
    }

    /// The closed form agrees with a bisection of the distance, which
    /// falls monotonically as the square grows, over offsets in and around
    /// the grid's neighbours.
    #[test]
    fn square_cap_agrees_with_bisection() {
        let (r, web) = (4.55, 1.0);
        let bisected = |dx: f64, dy: f64| {
            let (dx, dy) = (dx.abs(), dy.abs());
            let dist =
                |s: f64| ((dx - s / 2.0).max(0.0).powi(2) + (dy - s / 2.0).max(0.0).powi(2)).sqrt();
            if dist(0.0) < r + web {
                return 0.0;
            }
            let (mut lo, mut hi) = (0.0, 2.0 * dx.max(dy));
            for _ in 0..80 {
                let mid = 0.5 * (lo + hi);
                if dist(mid) >= r + web {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            lo
        };
        let mut positive = 0;
        for i in -30..=30 {
            for j in -30..=30 {
                let (dx, dy) = (f64::from(i) * 0.7, f64::from(j) * 0.7);
                let s = square_cap(dx, dy, r, web);
                assert!((s - bisected(dx, dy)).abs() < 1e-9, "({dx}, {dy}): {s}");
                positive += usize::from(s > 0.0);
            }
        }
        assert!(positive > 1000, "{positive}");
    }

    #[test]
    fn square_cap_diagonal() {
        // Diagonal neighbour: √2 (10 − s/2) ≥ 5.55 → s ≤ 2 (10 − 5.55/√2).
        let s = square_cap(10.0, 10.0, 4.55, 1.0);
        assert!((s - 2.0 * (10.0 - 5.55 / 2f64.sqrt())).abs() < 1e-9);
    }
}

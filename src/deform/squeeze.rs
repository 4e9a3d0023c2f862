//! The squeeze map that moves the cage into Ω: a ramped anisotropic scale
//! that is the identity on the fixed region and injective everywhere.
//!
//! With the handle `[−h, y_b] × [h, y_t]` (half width `h`, length
//! `l = y_t − y_b`), smootherstep ramps `S(u) = 6u⁵ − 15u⁴ + 10u³` (C²,
//! clamped to `[0, 1]`) and their integrals `Φ(u) = ∫₀ᵘ S = u⁶ − 3u⁵ + 2.5u⁴`
//! (`u − ½` beyond 1):
//!
//! ```text
//! a(x) = S((|x| − h) / r)            A(x) = sgn(x) r Φ((|x| − h) / r)
//! b(y) = S((y − y_t) / r)            B(y) = r Φ((y − y_t) / r)
//! c(y) = S((y − y_b) / l)            e(y) = S((y − y_t) / l)
//!
//! X(x, y) = x − k_x c(y) [(1 − e(y)) A(x) + e(y) x]
//! Y(y)    = y − k_y B(y)
//! ```
//!
//! `M = (X, Y)` is the identity on the fixed region (the handle and
//! everything beyond its far end, `y < y_b`), where its Jacobian is `I` too.
//! Beside the handle and just above it, the squeeze across spares the band
//! `|x| ≤ h` (so nothing shears next to the hand); over one handle length
//! above it, it spreads to the whole width, and from there on `M` is the
//! anisotropic scale `(1 − k_x, 1 − k_y)` about the axis (plus a shift
//! along it). Its Jacobian is upper triangular with
//! `det J = ∂X/∂x · dY/dy ≥ (1 − k_x)(1 − k_y) > 0`: `M` never folds, so
//! the image of a simple outline is simple and every corner keeps the
//! direction it turns. `k_y` is fitted in closed form (`Y` depends on `y`
//! alone), `k_x` as the least that brings every outline vertex within Ω
//! (`X` is linear in `k_x`).
//!
//! # Units
//! mm, handle frame.

use crate::error::{Error, Result};
use crate::geometry::Point;

/// Default length `r` of the ramps from the handle, mm.
pub const DEFAULT_RAMP_MM: f64 = 30.0;
/// The smallest far-field scale accepted.
pub const MIN_SCALE: f64 = 0.05;

/// Smootherstep, clamped to `[0, 1]`.
fn s(u: f64) -> f64 {
    let u = u.clamp(0.0, 1.0);
    u * u * u * (10.0 + u * (-15.0 + 6.0 * u))
}

/// Derivative of [`s`].
fn ds(u: f64) -> f64 {
    if u <= 0.0 || u >= 1.0 {
        0.0
    } else {
        30.0 * u * u * (1.0 - u) * (1.0 - u)
    }
}

/// `∫₀ᵘ s`.
fn phi(u: f64) -> f64 {
    if u <= 0.0 {
        0.0
    } else if u >= 1.0 {
        u - 0.5
    } else {
        u.powi(4) * (2.5 + u * (-3.0 + u))
    }
}

/// A fitted squeeze map.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Squeeze {
    /// Handle half width `h`, mm.
    pub half_width_mm: f64,
    /// Handle's far end `y_b`, mm.
    pub y_bottom_mm: f64,
    /// Handle's top edge `y_t`, mm.
    pub y_top_mm: f64,
    /// Ramp across `x`, mm.
    pub ramp_x_mm: f64,
    /// Ramp along `y`, mm.
    pub ramp_y_mm: f64,
    /// Squeeze across, `1 −` the far-field `x` scale.
    pub k_x: f64,
    /// Squeeze along, `1 −` the far-field `y` scale.
    pub k_y: f64,
}

/// The parts of `X` before `k_x`: `X = x − k_x g(x, y)`.
struct Parts {
    g: f64,
    dg_dx: f64,
    dg_dy: f64,
}

impl Squeeze {
    /// The identity map for a handle rectangle `[x0, y0, x1, y1]`.
    pub fn identity(handle: [f64; 4], ramp_mm: f64) -> Self {
        Squeeze {
            half_width_mm: 0.5 * (handle[2] - handle[0]),
            y_bottom_mm: handle[1],
            y_top_mm: handle[3],
            ramp_x_mm: ramp_mm,
            ramp_y_mm: ramp_mm,
            k_x: 0.0,
            k_y: 0.0,
        }
    }

    fn parts(&self, p: Point) -> Parts {
        let (x, y) = (p[0], p[1]);
        let rx = self.ramp_x_mm;
        let hl = (self.y_top_mm - self.y_bottom_mm).max(1e-9);
        let ux = (x.abs() - self.half_width_mm) / rx;
        let (a, big_a) = (s(ux), x.signum() * rx * phi(ux));
        let uc = (y - self.y_bottom_mm) / hl;
        let (c, dc) = (s(uc), ds(uc) / hl);
        let ue = (y - self.y_top_mm) / hl;
        let (e, de) = (s(ue), ds(ue) / hl);
        let inner = (1.0 - e) * big_a + e * x;
        Parts {
            g: c * inner,
            dg_dx: c * ((1.0 - e) * a + e),
            dg_dy: dc * inner + c * de * (x - big_a),
        }
    }

    /// `M(p)`.
    pub fn apply(&self, p: Point) -> Point {
        let uy = (p[1] - self.y_top_mm) / self.ramp_y_mm;
        [
            p[0] - self.k_x * self.parts(p).g,
            p[1] - self.k_y * self.ramp_y_mm * phi(uy),
        ]
    }

    /// The Jacobian `[[∂X/∂x, ∂X/∂y], [0, dY/dy]]` at `p`.
    pub fn jacobian(&self, p: Point) -> [[f64; 2]; 2] {
        let q = self.parts(p);
        let b = s((p[1] - self.y_top_mm) / self.ramp_y_mm);
        [
            [1.0 - self.k_x * q.dg_dx, -self.k_x * q.dg_dy],
            [0.0, 1.0 - self.k_y * b],
        ]
    }

    /// The affine map that agrees with `M` to first order at `p`, as
    /// `[[a, b, tx], [c, d, ty]]` (`p' = [a b; c d] p + t`).
    pub fn linearization(&self, p: Point) -> [[f64; 3]; 2] {
        let m = self.apply(p);
        let j = self.jacobian(p);
        [
            [j[0][0], j[0][1], m[0] - j[0][0] * p[0] - j[0][1] * p[1]],
            [j[1][0], j[1][1], m[1] - j[1][0] * p[0] - j[1][1] * p[1]],
        ]
    }

    /// Far-field scale `[1 − k_x, 1 − k_y]`.
    pub fn far_scale(&self) -> [f64; 2] {
        [1.0 - self.k_x, 1.0 - self.k_y]
    }

    /// Fits `k_x` and `k_y` so that `M` brings every point of `outline`
    /// within `|x| ≤ x_lim`, `y ≤ y_max` (the bound's symmetric part).
    ///
    /// The `y` ramp is shortened to the room the bound leaves above the
    /// handle, so that `k_y < 1`.
    pub fn fit(
        handle: [f64; 4],
        ramp_mm: f64,
        outline: &[Point],
        x_lim: f64,
        y_max: f64,
    ) -> Result<Self> {
        let mut m = Squeeze::identity(handle, ramp_mm);
        let room = y_max - m.y_top_mm;
        let top = outline
            .iter()
            .map(|p| p[1])
            .fold(f64::NEG_INFINITY, f64::max);
        if top > y_max {
            if room <= 0.0 {
                return Err(Error::invalid(
                    "--bound",
                    format!("y_max {y_max} leaves no room beyond the handle's top edge (y = {} mm) for the target, which reaches y = {top:.1} mm", m.y_top_mm),
                ));
            }
            m.ramp_y_mm = ramp_mm.min(room);
            let big_b = m.ramp_y_mm * phi((top - m.y_top_mm) / m.ramp_y_mm);
            m.k_y = (top - y_max) / big_b;
        }
        for p in outline {
            let over = p[0].abs() - x_lim;
            if over <= 0.0 {
                continue;
            }
            let g = m.parts([p[0].abs(), p[1]]).g;
            if g <= 1e-12 {
                return Err(Error::invalid(
                    "--bound",
                    format!(
                        "the target is {:.1} mm wide at y = {:.1} mm, beside the handle or beyond its far end, which is kept as it is; the bound allows {:.1} mm",
                        2.0 * p[0].abs(),
                        p[1],
                        2.0 * x_lim
                    ),
                ));
            }
            m.k_x = m.k_x.max(over / g);
        }
        for (k, axis) in [(m.k_x, "x"), (m.k_y, "y")] {
            if k > 1.0 - MIN_SCALE {
                return Err(Error::invalid(
                    "--bound",
                    format!("is too tight for this target: it would be scaled by {:.3} in {axis} (at least {MIN_SCALE} is needed)", 1.0 - k),
                ));
            }
        }
        Ok(m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const HANDLE: [f64; 4] = [-15.0, -50.0, 15.0, 50.0];

    fn map() -> Squeeze {
        Squeeze {
            k_x: 0.6,
            k_y: 0.7,
            ..Squeeze::identity(HANDLE, DEFAULT_RAMP_MM)
        }
    }

    #[test]
    fn ramps_integrate_to_their_step() {
        let n = 10_000;
        let mut sum = 0.0;
        for i in 0..n {
            sum += s((i as f64 + 0.5) / n as f64) / n as f64;
        }
        assert!((sum - phi(1.0)).abs() < 1e-9);
        assert!((phi(2.0) - 1.5).abs() < 1e-12);
        for u in [0.1, 0.5, 0.9] {
            let h = 1e-6;
            assert!(((s(u + h) - s(u - h)) / (2.0 * h) - ds(u)).abs() < 1e-6);
            assert!(((phi(u + h) - phi(u - h)) / (2.0 * h) - s(u)).abs() < 1e-6);
        }
    }

    #[test]
    fn identity_on_the_fixed_region_and_scale_far_away() {
        let m = map();
        for p in [
            [0.0, 0.0],
            [15.0, 50.0],
            [-15.0, -50.0],
            [80.0, -60.0],
            [-200.0, -300.0],
        ] {
            assert_eq!(m.apply(p), p, "{p:?}");
            assert_eq!(m.jacobian(p), [[1.0, 0.0], [0.0, 1.0]], "{p:?}");
        }
        // Past the ramps: the scale (0.4, 0.3), offset by what the ramps kept.
        let (p, q) = ([200.0, 400.0], [150.0, 500.0]);
        let (mp, mq) = (m.apply(p), m.apply(q));
        assert!(((mp[0] - mq[0]) / (p[0] - q[0]) - 0.4).abs() < 1e-12);
        assert!(((mp[1] - mq[1]) / (p[1] - q[1]) - 0.3).abs() < 1e-12);
        // Just above the handle the band |x| <= h keeps its width; one handle
        // length above it the squeeze is uniform across.
        assert_eq!(m.apply([12.0, 50.0])[0], 12.0);
        assert!((m.apply([12.0, 150.0])[0] - 0.4 * 12.0).abs() < 1e-12);
    }

    #[test]
    fn jacobian_matches_finite_differences_and_never_folds() {
        let m = map();
        let h = 1e-6;
        for i in 0..40 {
            for j in 0..60 {
                let p = [-100.0 + 5.0 * i as f64, -80.0 + 3.0 * j as f64];
                let jac = m.jacobian(p);
                let dx = [
                    (m.apply([p[0] + h, p[1]])[0] - m.apply([p[0] - h, p[1]])[0]) / (2.0 * h),
                    (m.apply([p[0], p[1] + h])[0] - m.apply([p[0], p[1] - h])[0]) / (2.0 * h),
                ];
                let dy = (m.apply([p[0], p[1] + h])[1] - m.apply([p[0], p[1] - h])[1]) / (2.0 * h);
                assert!((dx[0] - jac[0][0]).abs() < 1e-5, "{p:?}");
                assert!((dx[1] - jac[0][1]).abs() < 1e-5, "{p:?}");
                assert!((dy - jac[1][1]).abs() < 1e-5, "{p:?}");
                assert!(jac[0][0] * jac[1][1] >= 0.4 * 0.3 - 1e-12, "{p:?}");
            }
        }
    }

    #[test]
    fn fit_brings_the_outline_into_the_bound() {
        let outline = [
            [-90.0, 50.0],
            [90.0, 50.0],
            [90.0, 66.0],
            [20.0, 760.0],
            [0.0, 840.0],
        ];
        let m = Squeeze::fit(HANDLE, DEFAULT_RAMP_MM, &outline, 60.0, 330.0).unwrap();
        let moved: Vec<Point> = outline.iter().map(|&p| m.apply(p)).collect();
        let xmax = moved.iter().map(|p| p[0].abs()).fold(0.0, f64::max);
        let ymax = moved.iter().map(|p| p[1]).fold(0.0, f64::max);
        assert!((xmax - 60.0).abs() < 1e-9, "{xmax}");
        assert!((ymax - 330.0).abs() < 1e-9, "{ymax}");
        let e = Squeeze::fit(HANDLE, DEFAULT_RAMP_MM, &[[90.0, -60.0]], 60.0, 330.0).unwrap_err();
        assert!(e.to_string().contains("kept as it is"), "{e}");
        let e = Squeeze::fit(HANDLE, DEFAULT_RAMP_MM, &outline, 16.0, 330.0).unwrap_err();
        assert!(e.to_string().contains("too tight"), "{e}");
    }
}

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
//! B(y) = r Φ((y − y_t) / r)          B'(y) = r' Φ((y_b − y) / r')
//! c(y) = S((y − y_b) / l)
//! e(y) = S((y − y_t) / l)            e'(y) = S((y_b − y) / l)
//!
//! X(x, y) = x − k_x c(y) [(1 − e(y)) A(x) + e(y) x]
//!             − k_x' (1 − c(y)) [(1 − e'(y)) A(x) + e'(y) x]
//! Y(y)    = y − k_y B(y) + k_b B'(y)
//! ```
//!
//! `M = (X, Y)` is the identity on the handle, where its Jacobian is `I`
//! too, and on everything beyond the handle's far end (`y < y_b`) when that
//! part fits Ω as it is (a guitar's head): it is kept. Otherwise it is
//! squeezed toward the handle like the part beyond the top edge. Beside the
//! handle and just past its ends, the squeeze across spares the band
//! `|x| ≤ h` (so nothing shears next to the hand); over one handle length it
//! spreads to the whole width, and from there on `M` is the anisotropic
//! scale `(1 − k_x, 1 − k_y)` (`(1 − k_x', 1 − k_b)` past the far end) about
//! the axis plus a shift along it; a kept far end has `k_x' = k_b = 0`.
//! Since `c + (1 − c) = 1`, its Jacobian is upper triangular with
//! `det J = ∂X/∂x · dY/dy ≥ (1 − max(k_x, k_x'))(1 − max(k_y, k_b)) > 0`:
//! `M` never folds, so the image of a simple outline is simple and every
//! corner keeps the direction it turns. `k_y` and `k_b` are fitted in closed
//! form (`Y` depends on `y` alone), `k_x` and `k_x'` as the least that bring
//! every outline vertex within Ω (`X` is linear in them).
//!
//! # Units
//! mm, handle frame.

use crate::error::{Error, Field, Result};
use crate::geometry::Point;

/// Default length `r` of the ramps from the handle, mm.
pub const DEFAULT_RAMP_MM: f64 = 30.0;
/// What the map leaves overshooting Ω, mm: the final projection onto Ω
/// takes it ([`super::BOUND_TOLERANCE_MM`]).
const TOLERANCE_MM: f64 = super::BOUND_TOLERANCE_MM;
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
    /// Ramp along `y` beyond the top edge, `r`, mm.
    pub ramp_y_mm: f64,
    /// Ramp along `y` beyond the far end, `r'`, mm.
    pub ramp_below_mm: f64,
    /// Squeeze across beside and beyond the top edge, `1 −` the far-field
    /// `x` scale there.
    pub k_x: f64,
    /// Squeeze across beyond the far end, `k_x'`: `1 −` the far-field `x`
    /// scale there (0 when kept).
    pub k_xb: f64,
    /// Squeeze along beyond the top edge, `1 −` the far-field `y` scale.
    pub k_y: f64,
    /// Squeeze along beyond the far end, `1 −` its far-field `y` scale.
    pub k_b: f64,
    /// Whether everything beyond the handle's far end is kept as it is.
    pub kept_below: bool,
}

/// The parts of `X` before `k_x`: `X = x − k_x g(x, y)`.
struct Parts {
    g: f64,
    dg_dx: f64,
    dg_dy: f64,
}

impl Squeeze {
    /// The identity map for a handle rectangle `[x0, y0, x1, y1]`.
    pub(crate) fn identity(handle: [f64; 4], ramp_mm: f64) -> Self {
        Squeeze {
            half_width_mm: 0.5 * (handle[2] - handle[0]),
            y_bottom_mm: handle[1],
            y_top_mm: handle[3],
            ramp_x_mm: ramp_mm,
            ramp_y_mm: ramp_mm,
            ramp_below_mm: ramp_mm,
            k_x: 0.0,
            k_xb: 0.0,
            k_y: 0.0,
            k_b: 0.0,
            kept_below: true,
        }
    }

    /// The parts of `X` per squeeze: `X = x − k_x g_top − k_x' g_below`.
    fn parts(&self, p: Point) -> [Parts; 2] {
        let (x, y) = (p[0], p[1]);
        let rx = self.ramp_x_mm;
        let hl = (self.y_top_mm - self.y_bottom_mm).max(1e-9);
        let ux = (x.abs() - self.half_width_mm) / rx;
        let (a, big_a) = (s(ux), x.signum() * rx * phi(ux));
        let uc = (y - self.y_bottom_mm) / hl;
        let (c, dc) = (s(uc), ds(uc) / hl);
        let ut = (y - self.y_top_mm) / hl;
        let ub = (self.y_bottom_mm - y) / hl;
        let part = |c: f64, dc: f64, e: f64, de: f64| {
            let inner = (1.0 - e) * big_a + e * x;
            Parts {
                g: c * inner,
                dg_dx: c * ((1.0 - e) * a + e),
                dg_dy: dc * inner + c * de * (x - big_a),
            }
        };
        [
            part(c, dc, s(ut), ds(ut) / hl),
            part(1.0 - c, -dc, s(ub), -ds(ub) / hl),
        ]
    }

    /// `M(p)`.
    pub fn apply(&self, p: Point) -> Point {
        let up = (p[1] - self.y_top_mm) / self.ramp_y_mm;
        let down = (self.y_bottom_mm - p[1]) / self.ramp_below_mm;
        let [t, b] = self.parts(p);
        [
            p[0] - self.k_x * t.g - self.k_xb * b.g,
            p[1] - self.k_y * self.ramp_y_mm * phi(up) + self.k_b * self.ramp_below_mm * phi(down),
        ]
    }

    /// The Jacobian `[[∂X/∂x, ∂X/∂y], [0, dY/dy]]` at `p`.
    pub(crate) fn jacobian(&self, p: Point) -> [[f64; 2]; 2] {
        let [t, q] = self.parts(p);
        let b = s((p[1] - self.y_top_mm) / self.ramp_y_mm);
        let b_below = s((self.y_bottom_mm - p[1]) / self.ramp_below_mm);
        [
            [
                1.0 - self.k_x * t.dg_dx - self.k_xb * q.dg_dx,
                -self.k_x * t.dg_dy - self.k_xb * q.dg_dy,
            ],
            [0.0, 1.0 - self.k_y * b - self.k_b * b_below],
        ]
    }

    /// The affine map that agrees with `M` to first order at `p`, as
    /// `[[a, b, tx], [c, d, ty]]` (`p' = [a b; c d] p + t`).
    pub(crate) fn linearization(&self, p: Point) -> [[f64; 3]; 2] {
        let m = self.apply(p);
        let j = self.jacobian(p);
        [
            [j[0][0], j[0][1], m[0] - j[0][0] * p[0] - j[0][1] * p[1]],
            [j[1][0], j[1][1], m[1] - j[1][0] * p[0] - j[1][1] * p[1]],
        ]
    }

    /// Far-field scale `[1 − k_x, 1 − k_y]`.
    pub(crate) fn far_scale(&self) -> [f64; 2] {
        [1.0 - self.k_x, 1.0 - self.k_y]
    }

    /// Fits the map that brings every point of `outline` within
    /// `|x| ≤ x_lim`, `y_min ≤ y ≤ y_max` (the bound's symmetric part),
    /// keeping everything beyond the handle's far end as it is when that
    /// part lies within the bound already.
    pub fn fit(handle: [f64; 4], ramp_mm: f64, outline: &[Point], bound: [f64; 3]) -> Result<Self> {
        let [x_lim, y_min, _] = bound;
        let keep = outline
            .iter()
            .filter(|p| p[1] < handle[1])
            .all(|p| p[0].abs() <= x_lim + TOLERANCE_MM && p[1] >= y_min - TOLERANCE_MM);
        if keep {
            match Self::fit_in_mode(handle, ramp_mm, outline, bound, true) {
                Ok(m) => return Ok(m),
                // Too wide beside the handle for the band the kept part
                // leaves: squeeze the far end too.
                Err(_) if outline.iter().any(|p| p[1] < handle[1]) => {}
                Err(e) => return Err(e),
            }
        }
        Self::fit_in_mode(handle, ramp_mm, outline, bound, false)
    }

    /// [`Squeeze::fit`] with the far end kept or squeezed as asked.
    pub(crate) fn fit_in_mode(
        handle: [f64; 4],
        ramp_mm: f64,
        outline: &[Point],
        bound: [f64; 3],
        kept_below: bool,
    ) -> Result<Self> {
        let [x_lim, y_min, y_max] = bound;
        let mut m = Squeeze {
            kept_below,
            ..Squeeze::identity(handle, ramp_mm)
        };
        let bottom = m.fit_along(ramp_mm, outline, y_min, y_max)?;
        m.fit_across(outline, x_lim)?;
        m.check_scales(bottom)?;
        Ok(m)
    }
}

impl Squeeze {
    /// Sets the scales along to bring `outline` within `[y_min, y_max]`
    /// (beyond the far end only when not kept); the outline's lowest `y`.
    fn fit_along(
        &mut self,
        ramp_mm: f64,
        outline: &[Point],
        y_min: f64,
        y_max: f64,
    ) -> Result<f64> {
        let (bottom, top) = outline
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                (lo.min(p[1]), hi.max(p[1]))
            });
        if top > y_max + TOLERANCE_MM {
            let room = y_max - self.y_top_mm;
            if room <= 0.0 {
                return Err(Error::invalid(
                    Field::Bound,
                    format!("y_max {y_max} leaves no room beyond the handle's top edge (y = {} mm) for the target, which reaches y = {top:.1} mm", self.y_top_mm),
                ));
            }
            self.ramp_y_mm = ramp_mm.min(room);
            let big_b = self.ramp_y_mm * phi((top - self.y_top_mm) / self.ramp_y_mm);
            self.k_y = (top - y_max) / big_b;
        }
        if !self.kept_below && bottom < y_min - TOLERANCE_MM {
            let room = self.y_bottom_mm - y_min;
            if room <= 0.0 {
                return Err(Error::invalid(
                    Field::Bound,
                    format!("y_min {y_min} leaves no room beyond the handle's far end (y = {} mm) for the target, which reaches y = {bottom:.1} mm", self.y_bottom_mm),
                ));
            }
            self.ramp_below_mm = ramp_mm.min(room);
            let big_b = self.ramp_below_mm * phi((self.y_bottom_mm - bottom) / self.ramp_below_mm);
            self.k_b = (y_min - bottom) / big_b;
        }
        Ok(bottom)
    }

    /// Sets the scales across to bring `outline` within `|x| ≤ x_lim`.
    fn fit_across(&mut self, outline: &[Point], x_lim: f64) -> Result<()> {
        // Across: beyond the top edge only k_x acts, beyond the far end only
        // k_x'; beside the handle both, weighted c and 1 − c; X falls with
        // each, so raising them together keeps what is already within.
        let over = |p: &Point| p[0].abs() - x_lim;
        let beyond = |p: &&Point| over(p) > TOLERANCE_MM;
        let geometry = *self;
        let parts = |p: &Point| geometry.parts([p[0].abs(), p[1]]);
        for p in outline.iter().filter(beyond) {
            let [t, b] = parts(p);
            if p[1] >= self.y_top_mm {
                self.k_x = self.k_x.max(over(p) / t.g);
            } else if p[1] <= self.y_bottom_mm && !self.kept_below && b.g > 1e-12 {
                self.k_xb = self.k_xb.max(over(p) / b.g);
            }
        }
        for p in outline.iter().filter(beyond) {
            let [t, b] = parts(p);
            let b_g = if self.kept_below { 0.0 } else { b.g };
            let have = self.k_x * t.g + self.k_xb * b_g;
            if have >= over(p) {
                continue;
            }
            if t.g + b_g <= 1e-12 {
                return Err(Error::invalid(
                    Field::Bound,
                    format!(
                        "the target is {:.1} mm wide at y = {:.1} mm, within the handle's width band; the bound allows {:.1} mm",
                        2.0 * p[0].abs(),
                        p[1],
                        2.0 * x_lim
                    ),
                ));
            }
            if have > 0.0 {
                let f = over(p) / have;
                self.k_x *= f;
                self.k_xb *= f;
            } else {
                self.k_x = over(p) / (t.g + b_g);
                if !self.kept_below {
                    self.k_xb = self.k_x;
                }
            }
        }
        Ok(())
    }

    /// Refuses a map that would scale by less than [`MIN_SCALE`] in any
    /// direction; `bottom` is the outline's lowest `y`.
    fn check_scales(&self, bottom: f64) -> Result<()> {
        let hint = format!(
            "; the target reaches y = {bottom:.1} mm beyond the handle's far end, and a y_min of {bottom:.1} keeps it as it is"
        );
        for (k, what, hint) in [
            (self.k_x, "across", ""),
            (
                self.k_xb,
                "across, beyond the handle's far end",
                hint.as_str(),
            ),
            (self.k_y, "along, beyond the handle's top edge", ""),
            (
                self.k_b,
                "along, beyond the handle's far end",
                hint.as_str(),
            ),
        ] {
            if k > 1.0 - MIN_SCALE {
                // A scale at or below 0 is no scale to name.
                let scale = if k >= 1.0 {
                    format!("not even a scale of 0 would fit it {what}")
                } else {
                    format!("it would be scaled by {:.3} {what}", 1.0 - k)
                };
                return Err(Error::invalid(
                    Field::Bound,
                    format!("is too tight for this target: {scale} (at least {MIN_SCALE} is needed){hint}"),
                ));
            }
        }
        Ok(())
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

    /// A map that would have to scale below zero says so, not a negative
    /// scale.
    #[test]
    fn regression_a_scale_below_zero_is_not_named() {
        let over = Squeeze {
            k_xb: 32.0,
            ..Squeeze::identity(HANDLE, DEFAULT_RAMP_MM)
        };
        let e = over.check_scales(-60.0).unwrap_err().to_string();
        assert!(
            e.contains("not even a scale of 0 would fit it across, beyond the handle's far end"),
            "{e}"
        );
        assert!(!e.contains("-31"), "{e}");
        let tight = Squeeze {
            k_x: 0.97,
            ..Squeeze::identity(HANDLE, DEFAULT_RAMP_MM)
        };
        let e = tight.check_scales(-60.0).unwrap_err().to_string();
        assert!(e.contains("scaled by 0.030 across"), "{e}");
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
        for m in [
            map(),
            Squeeze {
                kept_below: false,
                k_b: 0.8,
                k_xb: 0.5,
                ..map()
            },
        ] {
            jacobian_checks(&m);
        }
    }

    fn jacobian_checks(m: &Squeeze) {
        let h = 1e-6;
        for i in 0..40 {
            for j in 0..60 {
                let p = [-100.0 + 5.0 * i as f64, -200.0 + 7.0 * j as f64];
                let jac = m.jacobian(p);
                let dx = [
                    (m.apply([p[0] + h, p[1]])[0] - m.apply([p[0] - h, p[1]])[0]) / (2.0 * h),
                    (m.apply([p[0], p[1] + h])[0] - m.apply([p[0], p[1] - h])[0]) / (2.0 * h),
                ];
                let dy = (m.apply([p[0], p[1] + h])[1] - m.apply([p[0], p[1] - h])[1]) / (2.0 * h);
                assert!((dx[0] - jac[0][0]).abs() < 1e-5, "{p:?}");
                assert!((dx[1] - jac[0][1]).abs() < 1e-5, "{p:?}");
                assert!((dy - jac[1][1]).abs() < 1e-5, "{p:?}");
                assert!(jac[0][0] * jac[1][1] >= 0.4 * 0.2 - 1e-12, "{p:?}");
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
        let m = Squeeze::fit(HANDLE, DEFAULT_RAMP_MM, &outline, [60.0, -70.0, 330.0]).unwrap();
        let moved: Vec<Point> = outline.iter().map(|&p| m.apply(p)).collect();
        let xmax = moved.iter().map(|p| p[0].abs()).fold(0.0, f64::max);
        let ymax = moved.iter().map(|p| p[1]).fold(0.0, f64::max);
        assert!((xmax - 60.0).abs() < 1e-9, "{xmax}");
        assert!((ymax - 330.0).abs() < 1e-9, "{ymax}");
        assert!(m.kept_below && m.k_b == 0.0);
        let e = Squeeze::fit(HANDLE, DEFAULT_RAMP_MM, &outline, [16.0, -70.0, 330.0]).unwrap_err();
        assert!(e.to_string().contains("too tight"), "{e}");
    }

    #[test]
    fn the_far_end_is_kept_when_it_fits_and_squeezed_when_not() {
        // A guitar-like head beyond the far end: kept in a bound that holds it.
        let head = [
            [-45.0, -380.0],
            [45.0, -380.0],
            [45.0, -200.0],
            [22.0, -60.0],
            [110.0, 300.0],
        ];
        let m = Squeeze::fit(HANDLE, DEFAULT_RAMP_MM, &head, [110.0, -400.0, 420.0]).unwrap();
        assert!(m.kept_below);
        assert_eq!(m.apply([45.0, -380.0]), [45.0, -380.0]);
        // A bound that cuts into it: the head is squeezed into it, exactly.
        let m = Squeeze::fit(HANDLE, DEFAULT_RAMP_MM, &head, [110.0, -300.0, 420.0]).unwrap();
        assert!(!m.kept_below && m.k_b > 0.2, "{m:?}");
        assert!((m.apply([45.0, -380.0])[1] + 300.0).abs() < 1e-9);
        for p in [[0.0, 0.0], [15.0, 50.0], [-15.0, -50.0]] {
            assert_eq!(m.apply(p), p);
        }
        // A far end wider than the bound is squeezed across too.
        let wide = [[90.0, -60.0], [20.0, 200.0]];
        let m = Squeeze::fit(HANDLE, DEFAULT_RAMP_MM, &wide, [60.0, -70.0, 330.0]).unwrap();
        assert!(!m.kept_below);
        assert!((m.apply([90.0, -60.0])[0] - 60.0).abs() < 1e-9);
        // No room below the handle at all, or too little for the head.
        let e = Squeeze::fit(HANDLE, DEFAULT_RAMP_MM, &head, [110.0, -50.0, 420.0]).unwrap_err();
        assert!(
            e.to_string()
                .contains("no room beyond the handle's far end"),
            "{e}"
        );
        let e = Squeeze::fit(HANDLE, DEFAULT_RAMP_MM, &head, [110.0, -60.0, 420.0]).unwrap_err();
        assert!(
            e.to_string()
                .contains("a y_min of -380.0 keeps it as it is"),
            "{e}"
        );
    }
}

//! `--deform scale`: a plain anisotropic scale of the outline beyond the
//! handle's ends, the affine comparison to the cage deformation (Fujinawa et
//! al. 2017, Sec. 5.2: the handle stays, the rest is brought into Ω).
//!
//! Across and beyond the handle's top edge the outline scales about the
//! handle's axis and top edge; when the part beyond the far end is not kept,
//! it scales about the far end too. The factors are refitted to the scaled
//! outline's extents until it lies within [`BOUND_TOLERANCE_MM`] of Ω.
//!
//! # Units
//! mm, handle frame.

use super::{overshoot, DeformOptions, Deformed, Method, BOUND_TOLERANCE_MM};
use crate::error::Result;
use crate::geometry::{Point, Ring};
use crate::outline::{Bound, Outline};

/// Scales `outline` into the symmetric bound `b`; `kept`: the part beyond the
/// handle's far end stays as it is. The ring is not yet symmetrized or
/// projected onto Ω (see [`super::deform_with`]).
pub(super) fn deform(
    outline: &Outline,
    b: Bound,
    kept: bool,
    options: &DeformOptions,
) -> Result<Deformed> {
    let h = outline.handle.rect();
    let below = !kept;
    let mut s = scale_for(&outline.ring, b, h, below);
    let mut passes = 0;
    let ring = loop {
        passes += 1;
        let r: Ring = outline
            .ring
            .iter()
            .map(|&p| scale_point(p, s, h, below))
            .collect();
        let o = overshoot(&r, b);
        if o.iter().all(|&v| v <= BOUND_TOLERANCE_MM) || passes >= options.max_passes {
            break r;
        }
        let f = scale_for(&r, b, h, below);
        s = [s[0] * f[0], s[1] * f[1], s[2] * f[2]];
    };
    Ok(Deformed::unrigged(
        ring,
        Method::Scale,
        [s[0], s[1]],
        kept,
        passes,
        None,
    ))
}

/// `s = [s_x, s_y, s_b]` scales across and along about
/// the handle's top edge beyond it, and (when `below`) about its far end
/// beyond that. In the handle's band the handle is left as it is; what
/// reaches out beside it (a crossguard whose edge is level with the handle's
/// top) scales across as well, never inside the handle's width.
fn scale_point(p: Point, s: [f64; 3], h: [f64; 4], below: bool) -> Point {
    if p[1] > h[3] {
        [s[0] * p[0], h[3] + s[1] * (p[1] - h[3])]
    } else if below && p[1] < h[1] {
        [s[0] * p[0], h[1] - s[2] * (h[1] - p[1])]
    } else if p[0].abs() > h[2] {
        [p[0].signum() * (s[0] * p[0].abs()).max(h[2]), p[1]]
    } else {
        p
    }
}

/// The scale that brings the extents beyond the handle into Ω.
fn scale_for(ring: &[Point], b: Bound, h: [f64; 4], below: bool) -> [f64; 3] {
    let beyond = |p: &&Point| p[1] > h[3] || (below && p[1] < h[1]) || p[0].abs() > h[2];
    let xmax = ring
        .iter()
        .filter(beyond)
        .map(|p| p[0].abs())
        .fold(0.0, f64::max);
    let (ymin, ymax) = ring
        .iter()
        .fold((h[1], h[3]), |(lo, hi), p| (lo.min(p[1]), hi.max(p[1])));
    let sx = if xmax > b.x_max { b.x_max / xmax } else { 1.0 };
    let sy = if ymax > b.y_max {
        (b.y_max - h[3]) / (ymax - h[3])
    } else {
        1.0
    };
    let sb = if below && ymin < b.y_min {
        (h[1] - b.y_min) / (h[1] - ymin)
    } else {
        1.0
    };
    [sx, sy, sb]
}

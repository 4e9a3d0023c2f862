//! The lightest design predicted within a tolerance of the target, in both
//! length and width: an objective beside the paper's cost (Fujinawa et al.
//! 2017, Eq. 7), which trades a gram for √(w_m / w_S) mm of error.
//!
//! The design cost with its default weights lands within about 0.01 mm of
//! an aim point and is the lightest design there (the reference check
//! `tests/readers/check_optimum.py` measures it against the exact optimum).
//! Lighter designs lie toward the corner of the tolerance box that feels
//! smaller, so the cost's design is made for [`AIM_POINTS`] aim points on
//! the box (shrunk by [`AIM_MARGIN_MM`], so the design's own error stays
//! inside it): its corners, edge midpoints and centre. Of the designs
//! predicted within the tolerance of the user's target, the lightest is
//! kept; when none is, the design of the cost at the target itself. The
//! grid, web rules and reachable region depend on the outline, not the
//! target: they are computed once.
//!
//! # Units
//! mm, g.

use super::pipeline::{lay_out, DesignObjective, DesignRequest, Optimized, Prepared, StageTimings};
use super::stages::reach;
use crate::error::Result;
use crate::outline::ShapeSize;
use std::time::Instant;

/// Aim points: the corners, the edge midpoints and the centre of the box.
pub const AIM_POINTS: usize = 9;
/// How far inside the tolerance box the aim points lie, mm.
pub const AIM_MARGIN_MM: f64 = 0.05;

/// The lightest design of `req` predicted within `tolerance_mm` of its target.
pub(crate) fn run(req: &DesignRequest, tolerance_mm: f64) -> Result<Optimized> {
    let mut timings = StageTimings::default();
    let t = Instant::now();
    let prepared = Prepared::new(req)?;
    timings.grid = t.elapsed();
    let cost_req = DesignRequest {
        options: super::pipeline::DesignOptions {
            objective: DesignObjective::Cost,
            ..req.options
        },
        ..*req
    };
    let at_target = lay_out(&cost_req, &prepared, &mut timings)?;
    let within = |l: &super::pipeline::Layout| {
        (l.refined_terms.length_mm - req.target.length_mm).abs() <= tolerance_mm
            && (l.refined_terms.width_mm - req.target.width_mm).abs() <= tolerance_mm
    };
    let mass = |l: &super::pipeline::Layout| l.refined_terms.e_mass_g;
    let reach_t = (tolerance_mm - AIM_MARGIN_MM).max(0.0);
    let mut best: Option<(super::pipeline::Layout, ShapeSize)> =
        within(&at_target).then(|| (at_target.clone(), req.target));
    for dl in [-1.0, 0.0, 1.0] {
        for dw in [-1.0, 0.0, 1.0] {
            if dl == 0.0 && dw == 0.0 {
                continue;
            }
            let aim = ShapeSize {
                length_mm: req.target.length_mm + dl * reach_t,
                width_mm: req.target.width_mm + dw * reach_t,
            };
            let aimed = DesignRequest {
                target: aim,
                ..cost_req
            };
            let Ok(mut l) = lay_out(&aimed, &prepared, &mut timings) else {
                continue;
            };
            // Costs against the user's target, not the aim point.
            l.refined_terms = prepared.input(&cost_req).cost(&super::problem::properties(
                &prepared.input(&cost_req),
                req.material,
                &l.refined.balls,
                &l.refined.carving.beta,
            ))?;
            if within(&l) && best.as_ref().is_none_or(|(b, _)| mass(&l) < mass(b)) {
                best = Some((l, aim));
            }
        }
    }
    let t = Instant::now();
    let ranges = reach::ranges(&prepared.input(&cost_req))?;
    timings.reach = t.elapsed();
    let (layout, aim) = best.unwrap_or((at_target, req.target));
    let mut o = layout.into_optimized(prepared.grid, ranges, timings);
    o.aim = Some(aim);
    Ok(o)
}

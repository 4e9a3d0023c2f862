//! The lightest design predicted within a tolerance of the target, in both
//! length and width: an objective beside the paper's cost (Fujinawa et al.
//! 2017, Eq. 7), which trades a gram for √(w_m / w_S) mm of error.
//!
//! The design cost with its default weights lands within about 0.01 mm of
//! an aim point and is the lightest design there (the reference check
//! `tests/readers/check_optimum.py` measures it against the exact optimum).
//! Lighter designs lie toward the corner of the tolerance box that feels
//! smaller, so the cost's design is made for nine aim points on
//! the box (shrunk by [`AIM_MARGIN_MM`], so the design's own error stays
//! inside it): its corners, edge midpoints and centre. Of the designs
//! predicted within the tolerance of the user's target, the lightest is
//! kept; when none is, the design of the cost at the target itself. The
//! grid, web rules and reachable region depend on the outline, not the
//! target: they are computed once.
//!
//! # Units
//! mm, g.

use super::layout::{Layout, Prepared, QpCaches, Warm};
use super::request::{DesignObjective, DesignOptions, DesignRequest, StageTimings};
use crate::error::{Error, Result};
use crate::outline::ShapeSize;

/// How far inside the tolerance box the aim points lie, mm.
pub const AIM_MARGIN_MM: f64 = 0.05;

/// The lightest design of `req` predicted within `tolerance_mm` of its
/// target, laid out on `prepared` (the solves started from `warm`, with the solvers of `caches`), and the
/// aim point it was made for.
pub(crate) fn lay_out(
    req: &DesignRequest,
    prepared: &Prepared,
    tolerance_mm: f64,
    warm: Option<&Warm>,
    caches: &mut QpCaches,
    timings: &mut StageTimings,
) -> Result<(Layout, ShapeSize)> {
    let cost_req = DesignRequest {
        options: DesignOptions {
            objective: DesignObjective::Cost,
            ..req.options
        },
        ..*req
    };
    let at_target = super::layout::lay_out(&cost_req, prepared, warm, caches, timings)?;
    let within = |l: &Layout| req.reached_by(&l.refined_terms, tolerance_mm);
    let mass = |l: &Layout| l.refined_terms.e_mass_g;
    let reach_t = (tolerance_mm - AIM_MARGIN_MM).max(0.0);
    let from_target = at_target.warm.clone();
    let mut best: Option<(Layout, ShapeSize)> =
        within(&at_target).then(|| (at_target.clone(), req.target));
    let input = prepared.input(&cost_req);
    let mut skipped = Vec::new();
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
            let mut l =
                match super::layout::lay_out(&aimed, prepared, Some(&from_target), caches, timings)
                {
                    Ok(l) => l,
                    // A bug fails the design; a solver that fails at one
                    // aim point leaves that point out, counted and shown.
                    Err(e @ Error::Internal(_)) => return Err(e),
                    Err(e) => {
                        skipped.push(format!(
                            "aim {:.1} x {:.1} mm: {e}",
                            aim.length_mm, aim.width_mm
                        ));
                        continue;
                    }
                };
            // Costs against the user's target, not the aim point.
            l.refined_terms = input.cost(&super::problem::properties(
                &input,
                req.material,
                &l.refined.balls,
                &l.refined.carving.beta,
            ))?;
            if within(&l) && best.as_ref().is_none_or(|(b, _)| mass(&l) < mass(b)) {
                best = Some((l, aim));
            }
        }
    }
    let (mut l, aim) = best.unwrap_or((at_target, req.target));
    l.skipped_aims = skipped;
    Ok((l, aim))
}

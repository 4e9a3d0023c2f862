//! The design pipeline: outline → grid → weight placement → inner carving,
//! plus the reachable ranges (Fujinawa et al. 2017, Fig. 8). Cage
//! deformation of a target's own outline (Sec. 5.5.1) plugs in before the grid.
//! The request and its answer are in [`super::request`], the layout of one
//! target in `super::layout`.

use super::layout::{lay_out, Layout, Prepared, QpCaches, Warm};
use super::request::{DesignObjective, DesignRequest, Optimized, StageTimings};
use super::stages::reach;
use crate::error::Result;
use crate::outline::ShapeSize;
use std::time::Instant;

pub use super::request::{
    DesignOptions, Rounding, StartOutcome, DEFAULT_MAX_CARVE_RATIO, DEFAULT_MAX_MASS_G,
    DEFAULT_MIN_FEATURE_MM, REACH_TOLERANCE_MM,
};

/// Optimizes a controller: grid, weight placement, inner carving, flip
/// refinement and the reachable ranges; with
/// [`DesignObjective::Lightest`], the lightest of the designs aimed within
/// the tolerance (`super::lightest`).
pub fn run(req: &DesignRequest) -> Result<Optimized> {
    let opt = req.options;
    opt.validate()?;
    req.target.validate("target")?;
    req.validate_symmetry()?;
    let mut timings = StageTimings::default();
    let t = Instant::now();
    let prepared = Prepared::new(req)?;
    timings.grid = t.elapsed();
    let (layout, aim) =
        lay_out_for_objective(req, &prepared, None, &mut QpCaches::default(), &mut timings)?;
    let t = Instant::now();
    let ranges = reach::ranges(&prepared.input(req))?;
    timings.reach = t.elapsed();
    let mut o = layout.into_optimized(prepared.grid, ranges, timings);
    o.aim = aim;
    Ok(o)
}

/// The layout of the request's objective: of the design cost, or of the
/// lightest design within the tolerance (with the size it aimed at).
pub(crate) fn lay_out_for_objective(
    req: &DesignRequest,
    prepared: &Prepared,
    warm: Option<&Warm>,
    caches: &mut QpCaches,
    timings: &mut StageTimings,
) -> Result<(Layout, Option<ShapeSize>)> {
    match req.options.objective {
        DesignObjective::Cost => Ok((lay_out(req, prepared, warm, caches, timings)?, None)),
        DesignObjective::Lightest { tolerance_mm } => {
            let (l, aim) =
                super::lightest::lay_out(req, prepared, tolerance_mm, warm, caches, timings)?;
            Ok((l, Some(aim)))
        }
    }
}

//! The design pipeline: outline → grid → weight placement → inner carving,
//! plus the reachable ranges (Fujinawa et al. 2017, Fig. 8). Cage
//! deformation of a target's own outline (Sec. 5.5.1) plugs in before the grid.
//! The request and its answer are in [`super::request`], the layout of one
//! target in `super::layout`.

use super::layout::{lay_out, lay_out_solved, Layout, Prepared, QpCaches, Solved, Warm};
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
    let mut timings = StageTimings::default();
    let prepared = prepare(req, &mut timings)?;
    let (layout, aim) =
        lay_out_for_objective(req, &prepared, None, &mut QpCaches::default(), &mut timings)?;
    let t = Instant::now();
    let ranges = reach::ranges(&prepared.input(req))?;
    timings.reach = t.elapsed();
    let mut o = layout.into_optimized(prepared.grid, ranges, timings);
    o.aim = aim;
    Ok(o)
}

/// The request checked and its grid prepared, timed as the grid stage.
fn prepare(req: &DesignRequest, timings: &mut StageTimings) -> Result<Prepared> {
    req.options.validate()?;
    req.target.validate("target")?;
    req.validate_symmetry()?;
    let t = Instant::now();
    let prepared = Prepared::new(req)?;
    timings.grid = t.elapsed();
    Ok(prepared)
}

/// What a run leaves that a re-run of the same request with other carving
/// caps (the strengthening's re-optimizations) takes as it is: its grid,
/// weight placement, convex relaxation and reachable ranges, none of which
/// read the caps (they weigh every cell without a ball fully carved or
/// solid). A re-run then only carves and refines the starts again, and its
/// answer is the one [`run`] gives.
#[derive(Debug, Clone)]
pub struct Recap {
    grid: super::grid::Grid,
    solved: Solved,
    ranges: reach::Ranges,
}

impl Recap {
    /// What `earlier` leaves for its re-runs.
    pub fn of(earlier: &Optimized) -> Recap {
        Recap {
            grid: earlier.grid.clone(),
            solved: Solved {
                placement: earlier.placement.clone(),
                relaxed: earlier.relaxed.clone(),
            },
            ranges: earlier.ranges.clone(),
        }
    }

    /// [`run`] of `req`, which differs from the earlier run's request only
    /// in its carving caps. A request of another grid, or of the lightest
    /// objective (whose aims each have their own placement), is run in
    /// full.
    pub fn run(&self, req: &DesignRequest) -> Result<Optimized> {
        if req.options.objective != DesignObjective::Cost {
            return run(req);
        }
        let mut timings = StageTimings::default();
        let prepared = prepare(req, &mut timings)?;
        if prepared.grid != self.grid {
            return run(req);
        }
        let layout = lay_out_solved(
            req,
            &prepared,
            None,
            Some(&self.solved),
            &mut QpCaches::default(),
            &mut timings,
        )?;
        Ok(layout.into_optimized(prepared.grid, self.ranges.clone(), timings))
    }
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::design::testing::PaperFrame;

    /// A re-run with caps through [`Recap`] is the full run with them: the
    /// continuous solves it takes from the first run do not read the caps.
    #[test]
    fn a_recapped_run_is_the_full_run_of_the_capped_request() {
        let paper = PaperFrame::new();
        let req = paper.request(300.0, 160.0);
        let first = run(&req).unwrap();
        // Caps that bind: the cells carved most kept at half their square.
        let caps: Vec<f64> = first
            .refined
            .carving
            .beta
            .iter()
            .map(|&b| if b > 0.5 { 0.5 } else { 1.0 })
            .collect();
        assert!(caps.iter().any(|&c| c < 1.0));
        let capped = DesignRequest {
            carve_caps: Some(&caps),
            ..req
        };
        let full = run(&capped).unwrap();
        let again = Recap::of(&first).run(&capped).unwrap();
        assert_eq!(again.refined.balls, full.refined.balls);
        assert_eq!(again.refined.carving.beta, full.refined.carving.beta);
        assert_eq!(again.refined_terms, full.refined_terms);
        assert_eq!(again.starts, full.starts);
        assert_eq!(again.ranges, full.ranges);
        assert_ne!(again.refined.carving.beta, first.refined.carving.beta);
    }
}

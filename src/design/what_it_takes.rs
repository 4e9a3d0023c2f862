//! What it would take to reach a target the outline cannot: the scale
//! nearest 1 of the outline beyond the handle's ends (the handle itself
//! kept) at the same mass limit, and the smallest mass limit for the same outline,
//! at which a design lands within [`REACH_TOLERANCE_MM`] of the target.
//!
//! Each is found on the convex relaxation of the design space
//! (per pair a mixture of ball, solid and fully carved; the space of the
//! reachable ranges): at a scale or limit, the relaxed design nearest to the
//! target (the design cost without its mass term) decides. It is found as
//! the reachable region's support points are, by simplicial decomposition
//! ([`crate::design::simplicial`]: a few min-cut LPs and a master over their
//! vertices), finished by the damped SQP only when that stops short. The mass limit is found by bisection (a higher limit
//! reaches more); the scale by a scan of [`SCALE_PROBES`] (a larger plate
//! reaches further but weighs more, so the largest scale need not reach),
//! then bisection in the first bracket that reaches. The answer is then confirmed by a whole
//! design run, and raised by [`CONFIRM_STEP`] until a run reaches the target
//! (at most [`CONFIRM_TRIES`] times); what no run confirms is reported as not
//! found. The search stops at [`MAX_FACTOR`] times the user's value.
//!
//! # Units
//! mm, g; scales are pure numbers.

use super::cost::{CostTerms, Objective};
use super::layout::{Prepared, QpCaches};
use super::pipeline::lay_out_for_objective;
use super::request::{DesignRequest, StageTimings, REACH_TOLERANCE_MM};
use super::simplicial::{self, Polytope, Vertices};
use super::solver::{solve, SolveStatus};
use super::space::DesignSpace;
use crate::error::Result;
use crate::outline::Outline;
use std::sync::atomic::{AtomicBool, Ordering};

/// The search goes up to this many times the user's mass limit, and the
/// outline's scale from 1 / this to this.
pub const MAX_FACTOR: f64 = 2.0;
/// Bisection steps within a bracket of the scan (2^-6 of it).
pub const BISECTION_STEPS: usize = 6;
/// The scales scanned for the first that reaches (and their reciprocals).
pub const SCALE_PROBES: [f64; 8] = [1.02, 1.05, 1.1, 1.2, 1.35, 1.5, 1.75, MAX_FACTOR];
/// Relative step by which an answer the design run does not confirm is raised.
pub const CONFIRM_STEP: f64 = 0.02;
/// Most confirmation runs per answer.
pub const CONFIRM_TRIES: usize = 4;

pub use super::request::WhatItTakes;

/// The outline scaled by `k` beyond the handle's ends, the handle kept: a
/// point above the handle's far end `h` (half its length) moves to
/// `(k x, h + k (y − h))`, one below its near end likewise, the others stay.
fn scaled(outline: &Outline, k: f64, symmetry: crate::outline::Symmetry) -> Result<Outline> {
    let h = outline.handle.length_mm / 2.0;
    let map = |p: &[f64; 2]| {
        if p[1] > h {
            [k * p[0], h + k * (p[1] - h)]
        } else if p[1] < -h {
            [k * p[0], -h + k * (p[1] + h)]
        } else {
            *p
        }
    };
    Outline::new_for(
        outline.name.clone(),
        outline.ring.iter().map(map).collect(),
        outline.handle,
        std::path::Path::new(&outline.name),
        symmetry,
    )
}

/// Whether the relaxation of `req`'s design space reaches its target.
fn relaxed_reaches(req: &DesignRequest) -> bool {
    let Ok(prepared) = Prepared::new(req) else {
        return false;
    };
    let input = prepared.input(req);
    let space = input.relaxation();
    if space.base.mass_g > input.max_mass_g {
        return false;
    }
    let objective = Objective::design(req.target, req.offset_target(), 1.0, 0.0);
    let polytope = Polytope {
        space: &space,
        model: req.model,
        max_mass_g: input.max_mass_g,
    };
    let x0 = vec![0.0; space.len()];
    let stage = "what it would take";
    let decomposed = simplicial::solve(
        stage,
        &polytope,
        &objective,
        &x0,
        &mut Vertices::default(),
        &input.solver,
    );
    let r = match decomposed {
        Ok(r) if r.diagnostics.status == SolveStatus::Converged => r,
        // Out of LPs or stalled: the damped SQP finishes from where the
        // decomposition stopped.
        Ok(r) => match solve(
            stage,
            &space,
            req.model,
            &objective,
            input.max_mass_g,
            &r.x,
            &input.solver,
        ) {
            Ok(r) => r,
            Err(_) => return false,
        },
        Err(_) => return false,
    };
    let Ok((terms, _)) = CostTerms::evaluate(
        req.model,
        &space.eval(&r.x).0,
        req.target,
        req.offset_target(),
        1.0,
        0.0,
    ) else {
        return false;
    };
    req.reached_by(&terms, REACH_TOLERANCE_MM)
}

/// Whether a design of `req` reaches its target: its layout, as a whole
/// run makes it; the reachable region, which does not decide, is not
/// computed.
fn design_reaches(req: &DesignRequest) -> bool {
    let Ok(prepared) = Prepared::new(req) else {
        return false;
    };
    let mut timings = StageTimings::default();
    lay_out_for_objective(req, &prepared, None, &mut QpCaches::default(), &mut timings)
        .is_ok_and(|(l, _)| req.reached_by(&l.refined_terms, REACH_TOLERANCE_MM))
}

/// The least value in `[lo, hi]` at which `reaches` holds, by bisection,
/// when it holds at `hi` (and not at `lo`).
fn bisect(lo: f64, hi: f64, reaches: impl Fn(f64) -> bool) -> Option<f64> {
    if !reaches(hi) {
        return None;
    }
    let (mut a, mut b) = (lo, hi);
    for _ in 0..BISECTION_STEPS {
        let mid = 0.5 * (a + b);
        if reaches(mid) {
            b = mid;
        } else {
            a = mid;
        }
    }
    Some(b)
}

/// The first of `probes` (rising from 1) at which `reaches` holds, refined
/// by bisection from the probe before it.
fn search(probes: impl IntoIterator<Item = f64>, reaches: impl Fn(f64) -> bool) -> Option<f64> {
    let mut before = 1.0;
    for p in probes {
        if reaches(p) {
            return bisect(before, p, &reaches);
        }
        before = p;
    }
    None
}

/// Raises `value` by [`CONFIRM_STEP`] until a design run at it reaches the
/// target, within `limit`.
fn confirm(value: f64, limit: f64, reaches: impl Fn(f64) -> bool) -> Option<f64> {
    let mut v = value;
    for _ in 0..CONFIRM_TRIES {
        if v > limit * (1.0 + 1e-9) {
            return None;
        }
        if reaches(v) {
            return Some(v);
        }
        v *= 1.0 + CONFIRM_STEP;
    }
    None
}

/// What it would take for `req`'s outline to reach its target.
pub fn what_it_takes(req: &DesignRequest) -> Result<WhatItTakes> {
    let scale_reaches = |k: f64, full: bool| {
        let Ok(outline) = scaled(req.outline, k, req.options.grid.symmetry) else {
            return false;
        };
        let r = DesignRequest {
            outline: &outline,
            ..*req
        };
        if full {
            design_reaches(&r)
        } else {
            relaxed_reaches(&r)
        }
    };
    let m0 = req.options.max_mass_g;
    let mass_reaches = |m: f64, full: bool| {
        let mut options = req.options;
        options.max_mass_g = m;
        let r = DesignRequest { options, ..*req };
        if full {
            design_reaches(&r)
        } else {
            relaxed_reaches(&r)
        }
    };
    // A larger outline feels larger, a smaller one smaller; neither is
    // monotone to the end (a larger plate is heavier), so the first scale
    // that reaches is found on a scan, then refined by bisection.
    let grow = || {
        search(SCALE_PROBES, |k| scale_reaches(k, false))
            .and_then(|k| confirm(k, MAX_FACTOR, |k| scale_reaches(k, true)))
    };
    let shrink = |stop: &AtomicBool| {
        let probes = SCALE_PROBES
            .into_iter()
            .take_while(|_| !stop.load(Ordering::Relaxed));
        let found = search(probes, |inv| scale_reaches(1.0 / inv, false));
        if stop.load(Ordering::Relaxed) {
            return None;
        }
        Some(
            found
                .and_then(|inv| confirm(inv, MAX_FACTOR, |inv| scale_reaches(1.0 / inv, true)))
                .map(|inv| 1.0 / inv),
        )
    };
    // The mass search and the growing scale's run side by side; the
    // shrinking scale's, needed only when no larger outline reaches, follows
    // the mass search on its thread and stops once a larger one is found
    // (then it is not needed), so its answer is the one a search after the
    // growing one would give.
    let grown = AtomicBool::new(false);
    let (outline_scale, max_mass_g) = std::thread::scope(|s| {
        let mass = s.spawn(|| {
            let m = bisect(m0, MAX_FACTOR * m0, |m| mass_reaches(m, false))
                .and_then(|m| confirm(m, MAX_FACTOR * m0, |m| mass_reaches(m, true)));
            (m, shrink(&grown))
        });
        let up = grow();
        grown.store(up.is_some(), Ordering::Relaxed);
        // A search thread that panicked found nothing.
        let (m, down) = mass.join().unwrap_or((None, None));
        let outline_scale = match (up, down) {
            (Some(k), _) => Some(k),
            (None, Some(d)) => d,
            (None, None) => shrink(&AtomicBool::new(false)).flatten(),
        };
        (outline_scale, m)
    });
    Ok(WhatItTakes {
        outline_scale,
        max_mass_g,
        method: format!(
            "scan and bisection on the convex relaxation of the design space (the design nearest the target \
             within {REACH_TOLERANCE_MM} mm), each answer confirmed by a design run and raised by \
             {}% until one reaches; searched up to {MAX_FACTOR}x the mass limit and scales from \
             1/{MAX_FACTOR} to {MAX_FACTOR}",
            CONFIRM_STEP * 100.0
        ),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::design::pipeline::run;

    #[test]
    fn scaling_keeps_the_handle_and_moves_the_rest() {
        let o = Outline::resolve("paper-frame", None).unwrap();
        let s = scaled(&o, 1.5, crate::outline::Symmetry::Mirror).unwrap();
        let h = o.handle.length_mm / 2.0;
        for (a, b) in o.ring.iter().zip(&s.ring) {
            if a[1] <= h && a[1] >= -h {
                assert_eq!(a, b);
            } else {
                assert!((b[0] - 1.5 * a[0]).abs() < 1e-9 && b[1].abs() > a[1].abs());
            }
        }
    }

    /// The outline scale the search answers reaches the target when used.
    #[test]
    fn the_outline_scale_it_answers_reaches_the_target() {
        let paper = crate::design::testing::PaperFrame::new();
        let req = paper.request(330.0, 200.0);
        let outline = &paper.outline;
        assert!(!run(&req).unwrap().reaches(&req));
        let takes = what_it_takes(&req).unwrap();
        let k = takes
            .outline_scale
            .expect("a larger outline reaches 330 x 200");
        assert!(k > 1.0 && k <= MAX_FACTOR, "{k}");
        let bigger = scaled(outline, k, crate::outline::Symmetry::Mirror).unwrap();
        let followed = run(&DesignRequest {
            outline: &bigger,
            ..req
        })
        .unwrap();
        assert!(followed.reaches(&req));
    }
}

//! The reachable ranges of an outline: the least and greatest perceived
//! length and width that designs of this outline within the mass limit can
//! have.
//!
//! Found by optimization over the convex relaxation of the design space: per
//! mirrored pair, a mixture of its three extreme states — carved to the
//! largest square (the base), a ball (`a_p`), solid (`s_p`), with
//! `a_p, s_p ≥ 0`, `a_p + s_p ≤ 1`, and `a_p + a_q ≤ 1` for pairs that the
//! web rules keep from both holding balls — under which the mass properties
//! are affine. (The smaller carvings next to balls are not modelled here, so
//! the bounds are that slightly optimistic. Measured on the paper frame at
//! 300 x 160 mm: modelling them, as a fourth state per pair and a row per
//! neighbour, moved the bounds by 0.004–0.02 mm and took the ranges from
//! 237 to 996 ms; not worth it.) Every fabricable design lies in it (a carving of ratio `β` is,
//! up to the square's own `s⁴/12` term, the mixture of solid and fully carved),
//! and its vertices are fabricable designs, so the bounds are tight up to the
//! one pair the mass limit may leave fractional. Each bound minimizes the
//! objective `±f_L` or `±f_W`, linear in the perceived size, by the
//! conditional gradient ([`crate::design::solver::solve_linear`]: a few LPs
//! when the bound is at a vertex, as under the power prior), finished by the
//! damped SQP when it stops short (an optimum inside a face).
//!
//! # Units
//! mm.

use crate::design::cost::Objective;
use crate::design::problem::StageInput;
use crate::design::solver::{solve, solve_linear, SolveDiagnostics, SolveStatus, SolverOptions};
use crate::error::Result;
use serde::{Deserialize, Serialize};

/// Most SQP iterations of one range solve.
pub const RANGE_MAX_ITERATIONS: usize = 60;
/// Relative cost decrease at which a range solve has converged (1e-7 of a
/// 300 mm range is 0.03 µm).
pub const RANGE_TOLERANCE: f64 = 1e-7;

/// The reachable ranges and how they were found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Ranges {
    /// `[min, max]` perceived length, mm.
    pub length_mm: [f64; 2],
    /// `[min, max]` perceived width, mm.
    pub width_mm: [f64; 2],
    /// Diagnostics of the four solves: min L, max L, min W, max W.
    pub solves: Vec<SolveDiagnostics>,
}

/// Computes the reachable ranges.
pub fn ranges(input: &StageInput) -> Result<Ranges> {
    let space = input.relaxation();
    let n = input.grid.pairs.len();
    // A range is reported to a fraction of a millimetre: a looser tolerance
    // and fewer iterations than the design stages (nonlinear models such as
    // GPR otherwise take hundreds of damped steps for digits nobody reads).
    let range_solver = SolverOptions {
        max_iterations: RANGE_MAX_ITERATIONS.min(input.solver.max_iterations),
        tolerance: RANGE_TOLERANCE.max(input.solver.tolerance),
    };
    let mut bounds = [0.0; 4];
    let mut solves = Vec::with_capacity(4);
    for (k, (output, sign)) in [(0, 1.0), (0, -1.0), (1, 1.0), (1, -1.0)]
        .into_iter()
        .enumerate()
    {
        let objective = Objective::extreme(output, sign);
        let mut r = solve_linear(
            "reachable range",
            &space,
            input.model,
            &objective,
            input.max_mass_g,
            &vec![0.0; 2 * n],
            &range_solver,
        )?;
        if r.diagnostics.status != SolveStatus::Converged {
            // An optimum inside a face (a nonlinear model): the damped SQP
            // finishes from where the conditional gradient stopped.
            let lps = r.diagnostics.qp_solves;
            r = solve(
                "reachable range",
                &space,
                input.model,
                &objective,
                input.max_mass_g,
                &r.x,
                &range_solver,
            )?;
            r.diagnostics.qp_solves += lps;
        }
        bounds[k] = sign * r.diagnostics.cost;
        solves.push(r.diagnostics);
    }
    Ok(Ranges {
        length_mm: [bounds[0], bounds[1]],
        width_mm: [bounds[2], bounds[3]],
        solves,
    })
}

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
//! objective `±f_L` or `±f_W`, linear in the perceived size, by simplicial
//! decomposition ([`crate::design::simplicial`]: LPs of the gradient and the
//! best point of the hull of their vertices; a few LPs when the bound is at a
//! vertex, as under the power prior, and no creeping through a face when it
//! is inside one), finished by the damped SQP only when it stops short. An
//! asymmetric design's range of perceived lateral offset is found the same
//! way, maximizing `±f_O`.
//!
//! # Units
//! mm.

use crate::design::cost::Objective;
use crate::design::problem::StageInput;
use crate::design::simplicial::{self, Polytope, Vertices};
use crate::design::solver::{solve, SolveDiagnostics, SolveStatus, SolverOptions};
use crate::design::space::DesignSpace;
use crate::error::Result;
use serde::{Deserialize, Serialize};

/// Most SQP iterations of one range solve.
pub const RANGE_MAX_ITERATIONS: usize = 60;
/// Relative cost decrease at which a range solve has converged (1e-7 of a
/// 300 mm range is 0.03 µm).
pub const RANGE_TOLERANCE: f64 = 1e-7;

/// Directions in (length, width) space along which the region is solved:
/// every 45°, the four axes among them.
pub const REGION_DIRECTIONS: usize = 8;

/// The reachable ranges and region and how they were found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Ranges {
    /// `[min, max]` perceived length, mm.
    pub length_mm: [f64; 2],
    /// `[min, max]` perceived width, mm.
    pub width_mm: [f64; 2],
    /// The reachable region: the support points `(length, width)`, mm, of
    /// the [`REGION_DIRECTIONS`] directions in counter-clockwise order from
    /// +length, a convex polygon (the hull of what the relaxation reaches).
    pub region_mm: Vec<[f64; 2]>,
    /// Diagnostics of the solves, one per direction, in the same order.
    pub solves: Vec<SolveDiagnostics>,
    /// `[min, max]` perceived lateral offset, mm, of an asymmetric design.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub offset_mm: Option<[f64; 2]>,
}

/// Computes the reachable region and ranges: along each direction `d` of
/// [`REGION_DIRECTIONS`] the design of the relaxation that maximizes
/// `d · (L, W)` within the mass limit, each solve started from the last
/// and from the vertices the earlier solves of its sweep found (neighbouring
/// directions have neighbouring optima, often of the same vertices).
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
    // Two sweeps of half the directions each, in parallel, each solve
    // started from the last of its sweep.
    let polytope = Polytope {
        space: &space,
        model: input.model,
        max_mass_g: input.max_mass_g,
    };
    let asymmetric = input.target_offset_mm.is_some();
    // One sweep per half of the directions; with an asymmetric design, the
    // first also finds the greatest offset and the second the least.
    type Swept = (Vec<([f64; 2], SolveDiagnostics)>, Option<f64>);
    let sweep = |ks: std::ops::Range<usize>, offset_sign: f64| -> Result<Swept> {
        let mut out = Vec::with_capacity(ks.len());
        let mut x = vec![0.0; 2 * n];
        let mut known = Vertices::default();
        let solve_toward = |objective: &Objective, x: &[f64], known: &mut Vertices| {
            let mut r = simplicial::solve(
                "reachable region",
                &polytope,
                objective,
                x,
                known,
                &range_solver,
            )?;
            if r.diagnostics.status != SolveStatus::Converged {
                // Out of LPs (or a gap lost in rounding): the damped SQP
                // finishes from where the decomposition stopped.
                let lps = r.diagnostics.qp_solves;
                r = solve(
                    "reachable region",
                    &space,
                    input.model,
                    objective,
                    input.max_mass_g,
                    &r.x,
                    &range_solver,
                )?;
                r.diagnostics.qp_solves += lps;
            }
            Ok::<_, crate::error::Error>(r)
        };
        for k in ks {
            let angle = std::f64::consts::TAU * k as f64 / REGION_DIRECTIONS as f64;
            // Exact zeros on the axes, so each axis bound is one output alone.
            let d = [angle.cos(), angle.sin()].map(|v| if v.abs() < 1e-12 { 0.0 } else { v });
            let r = solve_toward(&Objective::toward(d), &x, &mut known)?;
            let f = input.model.predict(space.eval(&r.x).0.features())?;
            out.push(([f.length_mm, f.width_mm], r.diagnostics));
            x = space.toward_base_within(r.x, input.max_mass_g);
        }
        let offset = if asymmetric {
            let objective = Objective::toward_all([0.0, 0.0, offset_sign]);
            let r = solve_toward(&objective, &x, &mut known)?;
            let props = space.eval(&r.x).0;
            let (values, _) = crate::design::cost::predict_outputs(input.model, &props, true)?;
            Some(values[crate::design::cost::OFFSET])
        } else {
            None
        };
        Ok((out, offset))
    };
    let half = REGION_DIRECTIONS / 2;
    let (first, second) = std::thread::scope(|scope| {
        let other = scope.spawn(|| sweep(half..REGION_DIRECTIONS, -1.0));
        let first = sweep(0..half, 1.0);
        (first, other.join())
    });
    let (second, least_offset) = second.map_err(|_| {
        crate::error::Error::Internal("reachable region: a sweep panicked".into())
    })??;
    let (first, greatest_offset) = first?;
    let (region, solves): (Vec<[f64; 2]>, Vec<SolveDiagnostics>) =
        first.into_iter().chain(second).unzip();
    let axis = |k: usize, i: usize| region[k * REGION_DIRECTIONS / 4][i];
    Ok(Ranges {
        length_mm: [axis(2, 0), axis(0, 0)],
        width_mm: [axis(3, 1), axis(1, 1)],
        region_mm: region,
        solves,
        offset_mm: least_offset.zip(greatest_offset).map(|(lo, hi)| [lo, hi]),
    })
}

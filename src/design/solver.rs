//! The box- and mass-constrained solver of both optimization stages:
//! sequential quadratic programming with Levenberg–Marquardt damping
//! (Gauss–Newton on the perception residuals; Nocedal & Wright 2006,
//! Sec. 10.3 and 18), each subproblem a convex QP solved exactly by clarabel
//! (Goulart & Chen 2024, interior point).
//!
//! At the iterate `x_k`, with `r = f(P(x_k)) − t` and `J = ∂f/∂x` (the model's
//! gradient times the design space's Jacobian), the subproblem over `x` is
//!
//! `min Σ_i s_i (r_i + J_i (x − x_k))² + Σ_i l_i J_i x + w_m ∇m·x + λ/2 ‖x − x_k‖²`
//! `s.t. lo ≤ x ≤ hi, m(x_k) + ∇m (x − x_k) ≤ m_max, A x ≤ b`,
//!
//! with the residual linearization as auxiliary variables so the QP stays
//! sparse. Mass is linear in the variables of every design space, so the mass
//! limit is met exactly, not penalized. A step is accepted when the true cost
//! falls by at least a tenth of what the QP predicted (then `λ` shrinks), else
//! `λ` grows and the step is retried. With the linear perception model and no
//! curvature in the space the first subproblem is the exact QP of the stage.
//!
//! A space without coupling rows (inner carving) has its subproblem solved
//! through the dual in its two or three multipliers instead
//! ([`crate::design::dual_qp`]), with the interior point as the fallback.
//!
//! argmin's L-BFGS has no bounds, which these problems need; the bounds and
//! the mass limit are hard constraints here, not a penalty.

use super::cost::Objective;
use super::dual_qp::BoxQp;
use super::packing::PackingLp;
use super::space::DesignSpace;
use crate::error::{Error, Result};
use crate::perception::Model;
use crate::sparse::csc;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};
use serde::{Deserialize, Serialize};

/// Default most outer iterations.
pub const DEFAULT_MAX_ITERATIONS: usize = 200;
/// Default relative cost decrease below which the solver has converged.
pub const DEFAULT_TOLERANCE: f64 = 1e-10;
/// Gap and feasibility tolerance of each QP subproblem (clarabel's default is
/// 1e-8): the outer iteration corrects what a subproblem leaves, and the
/// designs of the paper-frame targets are the same to the digits reported.
pub const QP_TOLERANCE: f64 = 1e-6;

/// Options of the solver.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolverOptions {
    /// Most outer (SQP) iterations; default 200.
    pub max_iterations: usize,
    /// Relative decrease of the cost that counts as converged; default 1e-10.
    pub tolerance: f64,
}

impl Default for SolverOptions {
    fn default() -> Self {
        SolverOptions {
            max_iterations: DEFAULT_MAX_ITERATIONS,
            tolerance: DEFAULT_TOLERANCE,
        }
    }
}

/// How the solver stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SolveStatus {
    /// The cost stopped decreasing within the tolerance.
    Converged,
    /// No step could be found that decreases the cost (damping at its limit).
    Stalled,
    /// The iteration limit was reached.
    MaxIterations,
}

/// The result of a solve and its diagnostics.
#[derive(Debug, Clone, PartialEq)]
pub struct SolveReport {
    /// The solution, within bounds.
    pub x: Vec<f64>,
    /// How the solve went.
    pub diagnostics: SolveDiagnostics,
}

/// Diagnostics of a solve, as written to `design.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SolveDiagnostics {
    /// Objective at `x`.
    pub cost: f64,
    /// Outer iterations (accepted and rejected steps).
    pub iterations: usize,
    /// QP subproblems solved.
    pub qp_solves: usize,
    /// How it stopped.
    pub status: SolveStatus,
    /// Cost decrease the last subproblem predicted; `None` (`null`) when no
    /// subproblem was solved (nothing free to move).
    #[serde(default)]
    pub last_predicted_decrease: Option<f64>,
    /// Mass at `x`, g.
    pub mass_g: f64,
}

/// Minimizes `objective` over `space` from the feasible start `x0`, keeping
/// the mass at most `max_mass_g`. `stage` names the caller in errors.
pub fn solve(
    stage: &str,
    space: &dyn DesignSpace,
    model: &Model,
    objective: &Objective,
    max_mass_g: f64,
    x0: &[f64],
    options: &SolverOptions,
) -> Result<SolveReport> {
    let problem = Problem {
        stage,
        space,
        model,
        objective,
        max_mass_g,
    };
    solve_cached(&problem, x0, options, &mut QpCache::default())
}

/// What [`solve_cached`] minimizes: `objective` over `space` within the
/// mass limit; `stage` names the caller in errors.
pub(crate) struct Problem<'a> {
    pub(crate) stage: &'a str,
    pub(crate) space: &'a dyn DesignSpace,
    pub(crate) model: &'a Model,
    pub(crate) objective: &'a Objective,
    /// Mass limit, g.
    pub(crate) max_mass_g: f64,
}

/// [`solve`] with the interior-point solver of earlier solves in `cache`:
/// a solve over a space of the same sparsity pattern (the same design space
/// at another target) keeps its ordering and symbolic factorization.
pub(crate) fn solve_cached(
    problem: &Problem<'_>,
    x0: &[f64],
    options: &SolverOptions,
    cache: &mut QpCache,
) -> Result<SolveReport> {
    let Problem {
        stage,
        space,
        model,
        objective,
        max_mass_g,
    } = *problem;
    let n = space.len();
    let evaluate = |x: &[f64]| linearize(space, model, objective, x);
    let (mut x, mut at, mut report) = start(stage, space, model, objective, max_mass_g, x0)?;
    let (jf, jm) = (&at.jf, &at.jm);
    let curvature = (0..n)
        .map(|j| {
            (0..2)
                .map(|i| 2.0 * objective.squared[i] * jf[i][j] * jf[i][j])
                .sum::<f64>()
        })
        .fold(0.0, f64::max);
    let slope = (0..n)
        .map(|j| {
            ((0..2).map(|i| objective.linear[i] * jf[i][j]).sum::<f64>() + objective.w_mass * jm[j])
                .abs()
        })
        .fold(0.0, f64::max);
    let scale = curvature.max(slope).max(1e-12);
    let mut lambda = if curvature > 0.0 {
        1e-4 * scale
    } else {
        10.0 * scale
    };
    let (lambda_min, lambda_max) = (1e-12 * scale, 1e10 * scale);
    let mut failures = 0;
    while report.iterations < options.max_iterations {
        report.iterations += 1;
        if n == 0 {
            report.status = SolveStatus::Converged;
            break;
        }
        report.qp_solves += 1;
        let sub = match subproblem(space, objective, max_mass_g, &x, &at, lambda, cache) {
            Ok(s) => s,
            Err(status) => {
                failures += 1;
                if failures > 20 || lambda > lambda_max {
                    if report.qp_solves == failures {
                        return Err(Error::Solver {
                            stage: stage.into(),
                            iterations: report.iterations,
                            cost: at.cost,
                            reason: format!("QP subproblem failed: {status}"),
                        });
                    }
                    report.status = SolveStatus::Stalled;
                    break;
                }
                lambda *= 10.0;
                continue;
            }
        };
        let predicted = at.cost - sub.predicted_cost;
        report.last_predicted_decrease = Some(predicted);
        let tol = options.tolerance * (1.0 + at.cost.abs());
        if predicted <= tol {
            report.status = SolveStatus::Converged;
            break;
        }
        let trial = evaluate(&sub.x);
        match trial {
            Ok(next) if next.cost.is_finite() && at.cost - next.cost >= 0.1 * predicted => {
                let decrease = at.cost - next.cost;
                x = sub.x;
                at = next;
                lambda = (lambda / 4.0).max(lambda_min);
                if decrease <= tol && predicted <= 10.0 * tol {
                    report.status = SolveStatus::Converged;
                    break;
                }
            }
            _ => {
                lambda *= 8.0;
                if lambda > lambda_max {
                    report.status = SolveStatus::Stalled;
                    break;
                }
            }
        }
    }
    report.cost = at.cost;
    report.mass_g = at.mass;
    Ok(SolveReport {
        x,
        diagnostics: report,
    })
}

/// Diagonal regularization that keeps the region solver's LP
/// subproblem a strictly convex QP; small enough that its solution is the
/// LP's vertex.
pub(super) const LP_REGULARIZATION: f64 = 1e-12;

/// The start of both methods: `x0` clamped to the bounds, its linearization
/// (a model-domain error says it was the start of `stage`), and the empty
/// diagnostics. A start over the mass limit is heft's bug: the callers start
/// from feasible designs.
pub(super) fn start(
    stage: &str,
    space: &dyn DesignSpace,
    model: &Model,
    objective: &Objective,
    max_mass_g: f64,
    x0: &[f64],
) -> Result<(Vec<f64>, Linearization, SolveDiagnostics)> {
    let x: Vec<f64> = x0
        .iter()
        .zip(space.lower().iter().zip(space.upper()))
        .map(|(&v, (&l, &u))| v.clamp(l, u))
        .collect();
    let at = linearize(space, model, objective, &x).map_err(|e| match e {
        Error::ModelDomain { model, message } => Error::ModelDomain {
            model,
            message: format!("{message} (at the start of {stage})"),
        },
        other => other,
    })?;
    if at.mass > max_mass_g * (1.0 + 1e-9) + 1e-9 {
        return Err(Error::Internal(format!(
            "{stage}: start is {:.3} g, over the {max_mass_g} g limit",
            at.mass
        )));
    }
    let report = SolveDiagnostics {
        cost: at.cost,
        iterations: 0,
        qp_solves: 0,
        status: SolveStatus::MaxIterations,
        last_predicted_decrease: None,
        mass_g: at.mass,
    };
    Ok((x, at, report))
}

/// The objective, prediction and Jacobians at `x`.
pub(super) fn linearize(
    space: &dyn DesignSpace,
    model: &Model,
    objective: &Objective,
    x: &[f64],
) -> Result<Linearization> {
    let n = space.len();
    let (p, jac) = space.eval(x);
    let f = model.predict(p.features())?;
    let jf = [f.d_length, f.d_width].map(|g| {
        (0..n)
            .map(|j| g[0] * jac[1][j] + g[1] * jac[2][j] + g[2] * jac[3][j])
            .collect()
    });
    let [jm, ..] = jac;
    Ok(Linearization {
        cost: objective.value([f.length_mm, f.width_mm], p.mass_g),
        f: [f.length_mm, f.width_mm],
        jf,
        jm,
        mass: p.mass_g,
    })
}

/// The objective, prediction and their Jacobians at an iterate.
pub(super) struct Linearization {
    pub(super) cost: f64,
    pub(super) f: [f64; 2],
    /// `∂f_i/∂x`: 2 × #variables.
    pub(super) jf: [Vec<f64>; 2],
    /// `∂m/∂x`: #variables.
    pub(super) jm: Vec<f64>,
    pub(super) mass: f64,
}

pub(super) struct Subproblem {
    pub(super) x: Vec<f64>,
    pub(super) predicted_cost: f64,
}

/// Cost of the linearized model at `x` (without the damping term).
fn model_cost(obj: &Objective, at: &Linearization, x0: &[f64], x: &[f64]) -> f64 {
    let f_lin: [f64; 2] = std::array::from_fn(|i| {
        at.f[i]
            + at.jf[i]
                .iter()
                .zip(x.iter().zip(x0))
                .map(|(j, (a, b))| j * (a - b))
                .sum::<f64>()
    });
    let m_lin = at.mass
        + at.jm
            .iter()
            .zip(x.iter().zip(x0))
            .map(|(j, (a, b))| j * (a - b))
            .sum::<f64>();
    obj.value(f_lin, m_lin)
}

/// A point of the feasible set that minimizes the objective linearized at
/// `x0` (for an objective with no squared terms) within the mass limit: by
/// minimum cuts when `packing` holds the set's structure ([`PackingLp`],
/// the relaxation of the design space), else by the simplex method
/// (microlp); `None` when both fail (or the simplex panics), for the caller
/// to solve the LP by interior point instead.
pub(super) fn lp_vertex(
    space: &dyn DesignSpace,
    obj: &Objective,
    max_mass_g: f64,
    x0: &[f64],
    at: &Linearization,
    packing: Option<&mut PackingLp>,
) -> Option<Subproblem> {
    if obj.squared.iter().any(|&s| s != 0.0) {
        return None;
    }
    let n = space.len();
    let (lo, hi) = (space.lower(), space.upper());
    let cost: Vec<f64> = (0..n)
        .map(|j| (0..2).map(|i| obj.linear[i] * at.jf[i][j]).sum::<f64>() + obj.w_mass * at.jm[j])
        .collect();
    let mass_bound = max_mass_g - at.mass + at.jm.iter().zip(x0).map(|(g, x)| g * x).sum::<f64>();
    if let Some(solved) = packing.and_then(|p| p.solve(&cost, mass_bound).ok()) {
        return Some(Subproblem {
            predicted_cost: model_cost(obj, at, x0, &solved.x),
            x: solved.x,
        });
    }
    let solved = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        let mut lp = microlp::Problem::new(microlp::OptimizationDirection::Minimize);
        let vars: Vec<microlp::Variable> = (0..n)
            .map(|j| lp.add_var(cost[j], (lo[j], hi[j].max(lo[j]))))
            .collect();
        let mass_row: Vec<(microlp::Variable, f64)> = at
            .jm
            .iter()
            .enumerate()
            .filter(|(_, &g)| g != 0.0)
            .map(|(j, &g)| (vars[j], g))
            .collect();
        lp.add_constraint(mass_row, microlp::ComparisonOp::Le, mass_bound);
        for (coefs, rhs) in space.rows() {
            let row: Vec<(microlp::Variable, f64)> =
                coefs.iter().map(|&(j, a)| (vars[j], a)).collect();
            lp.add_constraint(row, microlp::ComparisonOp::Le, *rhs);
        }
        match lp.solve() {
            Ok(microlp::SolveOutcome::Solution(s)) => Some(
                vars.iter()
                    .enumerate()
                    .map(|(j, &v)| s.var_value(v).clamp(lo[j], hi[j]))
                    .collect::<Vec<f64>>(),
            ),
            _ => None,
        }
    }))
    .ok()
    .flatten()?;
    Some(Subproblem {
        predicted_cost: model_cost(obj, at, x0, &solved),
        x: solved,
    })
}

/// The interior-point solver of the last subproblem of one solve, with
/// the sparsity pattern and cones it was set up for.
struct HeldQp {
    cones: [usize; 2],
    p_pattern: (Vec<usize>, Vec<usize>),
    a_pattern: (Vec<usize>, Vec<usize>),
    solver: DefaultSolver<f64>,
}

/// The subproblems of one solve share their sparsity pattern while the
/// Jacobians keep their zeros: the solver is kept and its data overwritten
/// (`update_data`), which keeps its ordering, symbolic factorization and
/// allocations; a subproblem of another pattern sets up a new one.
#[derive(Default)]
pub struct QpCache {
    held: Option<HeldQp>,
}

impl std::fmt::Debug for QpCache {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("QpCache")
            .field("held", &self.held.as_ref().map(|h| h.cones))
            .finish()
    }
}

/// Per variable, whether its upper bound follows from a row with
/// nonnegative coefficients and the other variables' lower bounds
/// (`a_j x_j ≤ b − Σ_k a_k lo_k ≤ a_j hi_j`): such a bound is left out of the
/// interior-point QP, whose rows it would only lengthen. In the relaxation
/// every pair's `a_p + s_p ≤ 1` bounds both of its variables.
fn upper_implied(space: &dyn DesignSpace) -> Vec<bool> {
    let (lo, hi) = (space.lower(), space.upper());
    let mut implied = vec![false; space.len()];
    for (coefs, rhs) in space.rows() {
        if coefs.iter().any(|&(_, a)| a < 0.0) {
            continue;
        }
        let floor: f64 = coefs.iter().map(|&(k, a)| a * lo[k]).sum();
        for &(j, a) in coefs {
            if a > 0.0 && rhs - (floor - a * lo[j]) <= a * hi[j] {
                implied[j] = true;
            }
        }
    }
    implied
}

pub(super) fn subproblem(
    space: &dyn DesignSpace,
    obj: &Objective,
    max_mass_g: f64,
    x0: &[f64],
    at: &Linearization,
    lambda: f64,
    cache: &mut QpCache,
) -> std::result::Result<Subproblem, String> {
    let (f0, jf, jm, m0) = (at.f, &at.jf, &at.jm, at.mass);
    let n = space.len();
    let (lo, hi) = (space.lower(), space.upper());
    let nz = n + 2;
    // Objective ½ zᵀPz + qᵀz over z = [x, r].
    let mut p_diag = vec![lambda; n];
    p_diag.extend([2.0 * obj.squared[0], 2.0 * obj.squared[1]]);
    let mut q: Vec<f64> = (0..n)
        .map(|j| {
            (0..2).map(|i| obj.linear[i] * jf[i][j]).sum::<f64>() + obj.w_mass * jm[j]
                - lambda * x0[j]
        })
        .collect();
    let predicted = |x: Vec<f64>| {
        // Cost of the linearized model at x (without the damping term).
        let f_lin: [f64; 2] =
            std::array::from_fn(|i| f0[i] + (0..n).map(|j| jf[i][j] * (x[j] - x0[j])).sum::<f64>());
        let m_lin = m0 + (0..n).map(|j| jm[j] * (x[j] - x0[j])).sum::<f64>();
        Subproblem {
            predicted_cost: obj.value(f_lin, m_lin),
            x,
        }
    };
    let mass_bound = max_mass_g - m0 + jm.iter().zip(x0).map(|(g, x)| g * x).sum::<f64>();
    let offset = |i: usize| f0[i] - obj.target[i] - (0..n).map(|j| jf[i][j] * x0[j]).sum::<f64>();
    if space.rows().is_empty() && lambda > 0.0 {
        let qp = BoxQp {
            lambda,
            q: &q,
            residuals: (0..2)
                .filter(|&i| obj.squared[i] > 0.0)
                .map(|i| (obj.squared[i], offset(i), jf[i].as_slice()))
                .collect(),
            row: (jm, mass_bound),
            lo,
            hi,
        };
        if let Some(x) = qp.solve() {
            return Ok(predicted(x));
        }
    }
    q.extend([0.0, 0.0]);
    // Constraint rows: A z + s = b, s in cones (zero cone first).
    let mut trips: Vec<(usize, usize, f64)> = Vec::new();
    let mut b: Vec<f64> = Vec::new();
    let mut row = 0;
    for i in 0..2 {
        // r_i − J_i x = f_i − t_i − J_i x0
        trips.push((row, n + i, 1.0));
        for j in 0..n {
            if jf[i][j] != 0.0 {
                trips.push((row, j, -jf[i][j]));
            }
        }
        b.push(offset(i));
        row += 1;
    }
    let fixed: Vec<usize> = (0..n).filter(|&j| hi[j] - lo[j] <= 1e-12).collect();
    for &j in &fixed {
        trips.push((row, j, 1.0));
        b.push(lo[j]);
        row += 1;
    }
    let zero_rows = row;
    let implied = upper_implied(space);
    for j in (0..n).filter(|&j| hi[j] - lo[j] > 1e-12) {
        if !implied[j] {
            trips.push((row, j, 1.0));
            b.push(hi[j]);
            row += 1;
        }
        trips.push((row, j, -1.0));
        b.push(-lo[j]);
        row += 1;
    }
    for (j, &g) in jm.iter().enumerate() {
        if g != 0.0 {
            trips.push((row, j, g));
        }
    }
    b.push(mass_bound);
    row += 1;
    for (coefs, rhs) in space.rows() {
        for &(j, a) in coefs {
            trips.push((row, j, a));
        }
        b.push(*rhs);
        row += 1;
    }
    let a = csc(row, nz, trips);
    let p = csc(
        nz,
        nz,
        p_diag
            .iter()
            .enumerate()
            .filter(|(_, &v)| v != 0.0)
            .map(|(j, &v)| (j, j, v))
            .collect(),
    );
    let cones_of = [zero_rows, row - zero_rows];
    let reuse = cache.held.as_ref().is_some_and(|h| {
        h.cones == cones_of
            && h.p_pattern.0 == p.colptr
            && h.p_pattern.1 == p.rowval
            && h.a_pattern.0 == a.colptr
            && h.a_pattern.1 == a.rowval
    });
    let held = match (reuse, cache.held.as_mut()) {
        (true, Some(h)) => {
            h.solver
                .update_data(&p, &q, &a, &b)
                .map_err(|e| e.to_string())?;
            h
        }
        _ => {
            let cones = [
                SupportedConeT::ZeroConeT(zero_rows),
                SupportedConeT::NonnegativeConeT(row - zero_rows),
            ];
            let settings = DefaultSettingsBuilder::default()
                .verbose(false)
                .max_iter(200)
                .iterative_refinement_enable(false)
                .presolve_enable(false)
                .input_sparse_dropzeros(false)
                .tol_gap_abs(QP_TOLERANCE)
                .tol_gap_rel(QP_TOLERANCE)
                .tol_feas(QP_TOLERANCE)
                .build()
                .map_err(|e| e.to_string())?;
            let solver = DefaultSolver::new(&p, &q, &a, &b, &cones, settings)
                .map_err(|e| format!("{e:?}"))?;
            cache.held.insert(HeldQp {
                cones: cones_of,
                p_pattern: (p.colptr.clone(), p.rowval.clone()),
                a_pattern: (a.colptr.clone(), a.rowval.clone()),
                solver,
            })
        }
    };
    let solver = &mut held.solver;
    solver.solve();
    let solved = |s: &DefaultSolver<f64>| {
        matches!(
            s.solution.status,
            SolverStatus::Solved | SolverStatus::AlmostSolved
        )
    };
    if !solved(solver) && reuse {
        // The kept solver's equilibration is that of the first subproblem;
        // one set up for this subproblem may succeed where it failed.
        cache.held = None;
        return subproblem(space, obj, max_mass_g, x0, at, lambda, cache);
    }
    if !solved(solver) {
        return Err(format!("{:?}", solver.solution.status));
    }
    let z = &solver.solution.x;
    Ok(predicted(
        (0..n).map(|j| z[j].clamp(lo[j], hi[j])).collect(),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::design::space::AffineSpace;
    use crate::design::testing::{linear_model, mp, space};
    use crate::mass::MassProperties;

    #[test]
    fn reaches_interior_target_exactly() {
        let obj = Objective {
            target: [2.5, 1.5],
            squared: [1.0, 1.0],
            linear: [0.0; 2],
            w_mass: 0.0,
        };
        let r = solve(
            "t",
            &space(),
            &linear_model(),
            &obj,
            10.0,
            &[0.0, 0.0],
            &SolverOptions::default(),
        )
        .unwrap();
        assert_eq!(r.diagnostics.status, SolveStatus::Converged);
        assert!(
            (r.x[0] - 0.5).abs() < 1e-6 && (r.x[1] - 0.5).abs() < 1e-6,
            "{:?}",
            r.x
        );
    }

    #[test]
    fn respects_bounds_and_mass_limit() {
        // Target beyond reach: both variables want to go to 1, mass limit 1.2 stops them.
        let obj = Objective {
            target: [10.0, 10.0],
            squared: [1.0, 1.0],
            linear: [0.0; 2],
            w_mass: 0.0,
        };
        let r = solve(
            "t",
            &space(),
            &linear_model(),
            &obj,
            1.2,
            &[0.0, 0.0],
            &SolverOptions::default(),
        )
        .unwrap();
        assert!(r.x.iter().all(|&v| (-1e-9..=1.0 + 1e-9).contains(&v)));
        assert!(
            r.diagnostics.mass_g <= 1.2 + 1e-6,
            "{}",
            r.diagnostics.mass_g
        );
        assert!(
            (r.diagnostics.mass_g - 1.2).abs() < 1e-4,
            "mass limit active: {}",
            r.diagnostics.mass_g
        );
    }

    /// A bound is left out of the QP only where a row with nonnegative
    /// coefficients implies it.
    #[test]
    fn upper_bounds_implied_by_a_row() {
        let mut s = space();
        assert_eq!(upper_implied(&s), [false, false]);
        s.rows.push((vec![(0, 1.0), (1, 1.0)], 1.0));
        assert_eq!(upper_implied(&s), [true, true]);
        // x0 ≤ 1 − x1 ≤ 0.75: that implies a bound of 0.8, not one of 0.5.
        s.lower[1] = 0.25;
        s.upper = vec![0.8, 1.0];
        assert_eq!(upper_implied(&s), [true, true]);
        s.upper = vec![0.5, 1.0];
        assert_eq!(upper_implied(&s), [false, true]);
        // A negative coefficient bounds nothing from above.
        s.rows[0].0[1].1 = -1.0;
        s.upper = vec![1.0, 1.0];
        assert_eq!(upper_implied(&s), [false, false]);
    }

    #[test]
    fn extreme_objective_finds_vertex() {
        // max L = 1 + 2 x0 + x1 with x0 + x1 ≤ 1 (row) → x0 = 1, x1 = 0, L = 3.
        let mut s = space();
        s.rows.push((vec![(0, 1.0), (1, 1.0)], 1.0));
        let r = solve(
            "t",
            &s,
            &linear_model(),
            &Objective::extreme(0, -1.0),
            10.0,
            &[0.0, 0.0],
            &SolverOptions::default(),
        )
        .unwrap();
        assert!((r.diagnostics.cost + 3.0).abs() < 1e-5, "{r:?}");
    }

    /// The simplex vertex, the minimum-cut LP and the interior-point LP
    /// (λ ≈ 0) agree on the optimum of linear objectives over random
    /// relaxation-like spaces: box bounds, pair rows `x_a + x_b ≤ 1` and a
    /// binding mass row.
    #[test]
    fn simplex_cut_and_interior_point_lps_agree() {
        let mut rng = crate::rng::Rng::new(7);
        for case in 0..20 {
            let n = 30;
            let columns: Vec<MassProperties> = (0..n)
                .map(|_| {
                    mp(
                        0.5 + rng.range(0.0, 1.0),
                        5.0 * rng.range(0.0, 1.0) - 1.0,
                        3.0 * rng.range(0.0, 1.0),
                    )
                })
                .collect();
            let mut rows = Vec::new();
            for _ in 0..25 {
                let (a, b) = (rng.below(n), rng.below(n));
                if a != b {
                    rows.push((vec![(a, 1.0), (b, 1.0)], 1.0));
                }
            }
            let s = AffineSpace {
                base: mp(1.0, 1.0, 1.0),
                columns,
                lower: vec![0.0; n],
                upper: (0..n).map(|j| if j % 7 == 0 { 0.0 } else { 1.0 }).collect(),
                rows,
            };
            let model = linear_model();
            let x0 = vec![0.0; n];
            for (output, sign) in [(0, -1.0), (1, 1.0)] {
                let obj = Objective::extreme(output, sign);
                let at = linearize(&s, &model, &obj, &x0).unwrap();
                let max_mass = 1.0 + 4.0 * rng.range(0.0, 1.0);
                let simplex = lp_vertex(&s, &obj, max_mass, &x0, &at, None).unwrap();
                let mut packing = PackingLp::new(&s.lower, &s.upper, &s.rows, &at.jm).unwrap();
                let cut = lp_vertex(&s, &obj, max_mass, &x0, &at, Some(&mut packing)).unwrap();
                let ip = subproblem(
                    &s,
                    &obj,
                    max_mass,
                    &x0,
                    &at,
                    LP_REGULARIZATION,
                    &mut QpCache::default(),
                )
                .unwrap();
                let scale = 1.0 + ip.predicted_cost.abs();
                assert!(
                    (simplex.predicted_cost - ip.predicted_cost).abs() <= 1e-6 * scale,
                    "case {case}: simplex {} interior point {}",
                    simplex.predicted_cost,
                    ip.predicted_cost
                );
                assert!(
                    (cut.predicted_cost - ip.predicted_cost).abs() <= 1e-6 * scale,
                    "case {case}: cut {} interior point {}",
                    cut.predicted_cost,
                    ip.predicted_cost
                );
                for x in [&simplex.x, &cut.x] {
                    assert!(s.eval(x).0.mass_g <= max_mass + 1e-9);
                    for (coefs, rhs) in s.rows() {
                        let v: f64 = coefs.iter().map(|&(j, a)| a * x[j]).sum();
                        assert!(v <= rhs + 1e-9);
                    }
                }
            }
        }
    }

    #[test]
    fn fixed_variables_stay_fixed() {
        let mut s = space();
        s.lower[1] = 0.25;
        s.upper[1] = 0.25;
        let obj = Objective {
            target: [3.0, 3.0],
            squared: [1.0, 1.0],
            linear: [0.0; 2],
            w_mass: 0.0,
        };
        let r = solve(
            "t",
            &s,
            &linear_model(),
            &obj,
            10.0,
            &[0.0, 0.25],
            &SolverOptions::default(),
        )
        .unwrap();
        assert_eq!(r.x[1], 0.25);
    }
}

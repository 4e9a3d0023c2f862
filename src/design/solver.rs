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
//! `λ` grows and the step is retried. With an affine perception model (the
//! linear family), an affine design space (weight placement, the convex
//! relaxation) and no offset weighed, the model of the subproblem is the
//! stage's own objective: its damping starts at its floor, and the first step
//! accepted is the optimum (to the QP's tolerance) and ends the solve.
//!
//! A space without coupling rows (inner carving) has its subproblem solved
//! through the dual in its two or three multipliers instead
//! ([`crate::design::dual_qp`]), with the interior point as the fallback.
//!
//! argmin's L-BFGS has no bounds, which these problems need; the bounds and
//! the mass limit are hard constraints here, not a penalty.

use super::cost::{predict_outputs, Objective, OUTPUTS};
use super::space::DesignSpace;
use crate::error::{Error, Result};
use crate::mass::JACOBIAN_ROWS;
use crate::perception::Model;
use serde::{Deserialize, Serialize};

pub use super::qp::QpCache;
pub(super) use super::qp::{lp_vertex, subproblem};

/// Default most outer iterations.
pub const DEFAULT_MAX_ITERATIONS: usize = 200;
/// Default relative cost decrease below which the solver has converged.
pub const DEFAULT_TOLERANCE: f64 = 1e-10;
/// Gauss–Newton iterations after which a solve that has not converged adds
/// its residuals' second-order term to every subproblem
/// ([`super::curvature`]): a target within reach converges before (the
/// paper-frame designs of the embedded models in at most ~10), one beyond it
/// crawls along the reachable region's edge without it.
pub const GAUSS_NEWTON_ITERATIONS: usize = 8;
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
    let (mut lambda, lambda_min, lambda_max) = initial_damping(objective, &at, n);
    // The subproblem is the stage's own problem: solved undamped, once.
    let exact = model.eval.is_affine() && space.is_affine() && !objective.weighs_offset();
    if exact {
        lambda = lambda_min;
    }
    let mut failures = 0;
    while report.iterations < options.max_iterations {
        report.iterations += 1;
        if n == 0 {
            report.status = SolveStatus::Converged;
            break;
        }
        let augmented = report.iterations > GAUSS_NEWTON_ITERATIONS;
        if augmented && report.iterations == GAUSS_NEWTON_ITERATIONS + 1 {
            at = with_curvature(model, objective, at);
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
                at = if augmented {
                    with_curvature(model, objective, next)
                } else {
                    next
                };
                lambda = (lambda / 4.0).max(lambda_min);
                if exact || (decrease <= tol && predicted <= 10.0 * tol) {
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

/// The damping of the first subproblem and its bounds, `(λ, λ_min, λ_max)`,
/// from the scale of the objective's curvature and slope at the start.
fn initial_damping(objective: &Objective, at: &Linearization, n: usize) -> (f64, f64, f64) {
    let (jf, jm) = (&at.jf, &at.jm);
    let curvature = (0..n)
        .map(|j| {
            objective
                .outputs()
                .map(|i| 2.0 * objective.squared[i] * jf[i][j] * jf[i][j])
                .sum::<f64>()
        })
        .fold(0.0, f64::max);
    let slope = (0..n)
        .map(|j| {
            (objective
                .outputs()
                .map(|i| objective.linear[i] * jf[i][j])
                .sum::<f64>()
                + objective.w_mass * jm[j])
                .abs()
        })
        .fold(0.0, f64::max);
    let scale = curvature.max(slope).max(1e-12);
    let lambda = if curvature > 0.0 {
        1e-4 * scale
    } else {
        10.0 * scale
    };
    (lambda, 1e-12 * scale, 1e10 * scale)
}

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
    let (f, gradient) = predict_outputs(model, &p, objective.weighs_offset())?;
    let jf = gradient.map(|g| {
        (0..n)
            .map(|j| (1..JACOBIAN_ROWS).map(|r| g[r] * jac[r][j]).sum())
            .collect()
    });
    let [jm, jx, jy, jmy, _] = jac;
    Ok(Linearization {
        cost: objective.value(f, p.mass_g),
        f,
        jf,
        jm,
        mass: p.mass_g,
        features: p.features(),
        jc: [jx, jy, jmy],
        curvature: Vec::new(),
    })
}

/// `at` with the rows of its residuals' second-order term
/// ([`super::curvature`]).
fn with_curvature(model: &Model, objective: &Objective, mut at: Linearization) -> Linearization {
    let [jx, jy, jmy] = &at.jc;
    at.curvature = super::curvature::rows(model, objective, at.features, &at.f, &[jx, jy, jmy]);
    at
}

/// The objective, prediction and their Jacobians at an iterate.
pub(super) struct Linearization {
    pub(super) cost: f64,
    pub(super) f: [f64; OUTPUTS],
    /// `∂f_i/∂x`: [`OUTPUTS`] × #variables (the offset's row 0 when the
    /// objective does not weigh it).
    pub(super) jf: [Vec<f64>; OUTPUTS],
    /// `∂m/∂x`: #variables.
    pub(super) jm: Vec<f64>,
    pub(super) mass: f64,
    /// The features `(I_x, I_y, M_y)` at the iterate.
    pub(super) features: [f64; 3],
    /// Their Jacobian rows: 3 × #variables.
    pub(super) jc: [Vec<f64>; 3],
    /// Rows of the second-order term the subproblem adds (≤ 3 ×
    /// #variables; empty in a Gauss–Newton iteration).
    pub(super) curvature: Vec<Vec<f64>>,
}

pub(super) struct Subproblem {
    pub(super) x: Vec<f64>,
    pub(super) predicted_cost: f64,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::design::packing::PackingLp;
    use crate::design::space::AffineSpace;
    use crate::design::testing::{linear_model, mp, space};
    use crate::mass::MassProperties;

    #[test]
    fn reaches_interior_target_exactly() {
        let obj = Objective {
            target: [2.5, 1.5, 0.0],
            squared: [1.0, 1.0, 0.0],
            linear: [0.0; 3],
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
            target: [10.0, 10.0, 0.0],
            squared: [1.0, 1.0, 0.0],
            linear: [0.0; 3],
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

    /// A linear model that does not say it is affine: the solver damps
    /// its subproblems as for any other model.
    #[derive(Debug)]
    struct Opaque(Box<dyn crate::perception::PerceptionModel>);

    impl crate::perception::PerceptionModel for Opaque {
        fn family(&self) -> &'static str {
            self.0.family()
        }
        fn predict(&self, f: [f64; 3]) -> Result<crate::perception::Perceived> {
            self.0.predict(f)
        }
        fn parameters(&self) -> serde_json::Value {
            self.0.parameters()
        }
    }

    /// An affine model over an affine space is solved by one undamped QP,
    /// to the optimum the damped iteration converges to: random spaces
    /// with pair rows and a binding mass limit, targets inside and beyond
    /// reach.
    #[test]
    fn an_affine_stage_is_solved_by_one_qp_at_the_damped_optimum() {
        let mut rng = crate::rng::Rng::new(11);
        for case in 0..12 {
            let n = 30;
            let columns: Vec<MassProperties> = (0..n)
                .map(|_| {
                    mp(
                        0.5 + rng.range(0.0, 1.0),
                        rng.range(0.0, 2.0),
                        rng.range(0.0, 1.0),
                    )
                })
                .collect();
            let rows = (0..20)
                .map(|_| (rng.below(n), rng.below(n)))
                .filter(|(a, b)| a != b)
                .map(|(a, b)| (vec![(a, 1.0), (b, 1.0)], 1.0))
                .collect();
            let s = AffineSpace {
                base: mp(1.0, 1.0, 1.0),
                columns,
                lower: vec![0.0; n],
                upper: vec![1.0; n],
                rows,
            };
            let obj = Objective {
                target: [rng.range(2.0, 40.0), rng.range(2.0, 20.0), 0.0],
                squared: [1.0, 1.0, 0.0],
                linear: [0.0; 3],
                w_mass: 0.02,
            };
            let max_mass = 1.0 + rng.range(2.0, 20.0);
            let exact = linear_model();
            let damped = Model {
                eval: Box::new(Opaque(linear_model().eval)),
                ..linear_model()
            };
            let x0 = vec![0.0; n];
            let run = |model: &Model| {
                solve(
                    "t",
                    &s,
                    model,
                    &obj,
                    max_mass,
                    &x0,
                    &SolverOptions::default(),
                )
                .unwrap()
            };
            let (one, many) = (run(&exact), run(&damped));
            assert_eq!(
                one.diagnostics.status,
                SolveStatus::Converged,
                "case {case}"
            );
            assert_eq!(
                (one.diagnostics.iterations, one.diagnostics.qp_solves),
                (1, 1),
                "case {case}"
            );
            assert!(many.diagnostics.qp_solves > 1, "case {case}: {many:?}");
            let gap = one.diagnostics.cost - many.diagnostics.cost;
            assert!(
                gap.abs() <= 1e-6 * (1.0 + many.diagnostics.cost.abs()),
                "case {case}: one QP {} damped {}",
                one.diagnostics.cost,
                many.diagnostics.cost
            );
            // The interior point meets the mass row to its tolerance, as
            // the damped iteration's last subproblem does.
            let (m, md) = (s.eval(&one.x).0.mass_g, s.eval(&many.x).0.mass_g);
            let slack = QP_TOLERANCE * (1.0 + max_mass);
            assert!(
                m <= max_mass + slack && md <= max_mass + slack,
                "case {case}: {m} g ({md} damped), limit {max_mass}"
            );
        }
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
            target: [3.0, 3.0, 0.0],
            squared: [1.0, 1.0, 0.0],
            linear: [0.0; 3],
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

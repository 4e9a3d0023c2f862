//! The subproblem of the SQP solver ([`super::solver`]) at one iterate: the
//! damped Gauss–Newton QP assembled sparse and solved by clarabel's
//! interior point (Goulart & Chen 2024), its solver kept while the sparsity
//! pattern holds; a space without coupling rows through its dual
//! ([`super::dual_qp`]); a linear objective as an LP, by minimum cuts
//! ([`super::packing`]) or the simplex (microlp).
//!
//! # Units
//! As the design space's variables; masses g.

use super::cost::{Objective, OUTPUTS};
use super::curvature;
use super::dual_qp::BoxQp;
use super::packing::PackingLp;
use super::solver::{Linearization, Subproblem, QP_TOLERANCE};
use super::space::DesignSpace;
use crate::sparse::csc;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};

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
        .map(|j| {
            obj.outputs()
                .map(|i| obj.linear[i] * at.jf[i][j])
                .sum::<f64>()
                + obj.w_mass * at.jm[j]
        })
        .collect();
    let mass_bound = linearized_mass_bound(max_mass_g, at, x0);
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

/// The damped Gauss–Newton QP at `x0`: minimize the objective of the
/// linearized model plus `lambda/2 ‖x − x0‖²` within the bounds, the rows
/// and the linearized mass limit; through the dual when the space has no
/// rows, else by clarabel. The error is the interior point's status.
pub(super) fn subproblem(
    space: &dyn DesignSpace,
    obj: &Objective,
    max_mass_g: f64,
    x0: &[f64],
    at: &Linearization,
    lambda: f64,
    cache: &mut QpCache,
) -> std::result::Result<Subproblem, String> {
    let (jf, jm) = (&at.jf, &at.jm);
    let n = space.len();
    let (lo, hi) = (space.lower(), space.upper());
    let q: Vec<f64> = (0..n)
        .map(|j| {
            obj.outputs().map(|i| obj.linear[i] * jf[i][j]).sum::<f64>() + obj.w_mass * jm[j]
                - lambda * x0[j]
        })
        .collect();
    let predicted = |x: Vec<f64>| Subproblem {
        predicted_cost: model_cost(obj, at, x0, &x),
        x,
    };
    let mass_bound = linearized_mass_bound(max_mass_g, at, x0);
    if space.rows().is_empty() && lambda > 0.0 {
        let qp = BoxQp {
            lambda,
            q: &q,
            residuals: obj
                .outputs()
                .filter(|&i| obj.squared[i] > 0.0)
                .map(|i| {
                    (
                        obj.squared[i],
                        residual_offset(obj, at, x0, i),
                        jf[i].as_slice(),
                    )
                })
                // The second-order rows: `½ (L_k (x − x0))²`.
                .chain(
                    at.curvature
                        .iter()
                        .map(|l| (0.5, curvature::offset(l, x0), l.as_slice())),
                )
                .collect(),
            row: (jm, mass_bound),
            lo,
            hi,
        };
        if let Some(x) = qp.solve() {
            return Ok(predicted(x));
        }
    }
    let data = QpData::assemble(space, obj, x0, at, lambda, q, mass_bound);
    let z = match cache.solve(&data)? {
        Some(z) => z,
        // The kept solver's equilibration is that of the first subproblem;
        // one set up for this subproblem may succeed where it failed.
        None => {
            cache.held = None;
            cache
                .solve(&data)?
                .ok_or("the interior point failed on a fresh solver")?
        }
    };
    Ok(predicted(
        (0..n).map(|j| z[j].clamp(lo[j], hi[j])).collect(),
    ))
}

/// The mass row of the linearized model at `x0`, `J_m x ≤ bound`: the
/// limit less the mass the linearization gives at `x = 0`, g.
fn linearized_mass_bound(max_mass_g: f64, at: &Linearization, x0: &[f64]) -> f64 {
    max_mass_g - at.mass + at.jm.iter().zip(x0).map(|(g, x)| g * x).sum::<f64>()
}

/// `f_i − t_i − J_i x0`: the offset of residual `i`'s linearization.
fn residual_offset(obj: &Objective, at: &Linearization, x0: &[f64], i: usize) -> f64 {
    let n = x0.len();
    at.f[i] - obj.target[i] - (0..n).map(|j| at.jf[i][j] * x0[j]).sum::<f64>()
}

/// The subproblem as clarabel takes it: minimize `½ zᵀPz + qᵀz` over
/// `z = [x, r]` (`#variables +` one residual per output the objective
/// weighs, [`Objective::outputs`]) with `A z + s = b`, `s` in the zero cone
/// (`zero_rows` rows: the residuals' definitions and fixed variables) and
/// then the nonnegative cone (bounds, the mass row, the space's rows).
struct QpData {
    p: clarabel::algebra::CscMatrix<f64>,
    q: Vec<f64>,
    a: clarabel::algebra::CscMatrix<f64>,
    b: Vec<f64>,
    /// Rows of the zero cone and of the nonnegative cone.
    cones: [usize; 2],
}

impl QpData {
    /// Assembles the subproblem; `q` is the linear term over `x`.
    fn assemble(
        space: &dyn DesignSpace,
        obj: &Objective,
        x0: &[f64],
        at: &Linearization,
        lambda: f64,
        mut q: Vec<f64>,
        mass_bound: f64,
    ) -> QpData {
        let jf = &at.jf;
        let n = space.len();
        let (lo, hi) = (space.lower(), space.upper());
        let outputs = obj.outputs();
        let curved = at.curvature.len();
        let first_curved = n + outputs.len();
        let nz = first_curved + curved;
        let mut p_diag = vec![lambda; n];
        p_diag.extend(outputs.clone().map(|i| 2.0 * obj.squared[i]));
        // The second-order rows: residuals of weight ½.
        p_diag.extend((0..curved).map(|_| 1.0));
        q.extend((n..nz).map(|_| 0.0));
        let mut trips: Vec<(usize, usize, f64)> = Vec::new();
        let mut b: Vec<f64> = Vec::new();
        let mut row = 0;
        for i in outputs {
            // r_i − J_i x = f_i − t_i − J_i x0
            trips.push((row, n + i, 1.0));
            for j in 0..n {
                if jf[i][j] != 0.0 {
                    trips.push((row, j, -jf[i][j]));
                }
            }
            b.push(residual_offset(obj, at, x0, i));
            row += 1;
        }
        // c_k − L_k x = −L_k x0, every entry kept so the pattern holds.
        for (k, l) in at.curvature.iter().enumerate() {
            trips.push((row, first_curved + k, 1.0));
            trips.extend(l.iter().enumerate().map(|(j, &v)| (row, j, -v)));
            b.push(curvature::offset(l, x0));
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
        for (j, &g) in at.jm.iter().enumerate() {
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
        QpData {
            p,
            q,
            a: csc(row, nz, trips),
            b,
            cones: [zero_rows, row - zero_rows],
        }
    }
}

impl QpCache {
    /// Solves `data` by the kept solver when its pattern and cones match,
    /// else by a new one kept in its place: `z`, or `None` when the kept
    /// solver did not solve it (for the caller to try a fresh one); the
    /// error is the status of a fresh solver that failed.
    fn solve(&mut self, data: &QpData) -> std::result::Result<Option<Vec<f64>>, String> {
        let QpData { p, q, a, b, cones } = data;
        let reuse = self.held.as_ref().is_some_and(|h| {
            h.cones == *cones
                && h.p_pattern.0 == p.colptr
                && h.p_pattern.1 == p.rowval
                && h.a_pattern.0 == a.colptr
                && h.a_pattern.1 == a.rowval
        });
        let held = match (reuse, self.held.as_mut()) {
            (true, Some(h)) => {
                h.solver
                    .update_data(p, q, a, b)
                    .map_err(|e| e.to_string())?;
                h
            }
            _ => {
                let cone_types = [
                    SupportedConeT::ZeroConeT(cones[0]),
                    SupportedConeT::NonnegativeConeT(cones[1]),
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
                let solver = DefaultSolver::new(p, q, a, b, &cone_types, settings)
                    .map_err(|e| format!("{e:?}"))?;
                self.held.insert(HeldQp {
                    cones: *cones,
                    p_pattern: (p.colptr.clone(), p.rowval.clone()),
                    a_pattern: (a.colptr.clone(), a.rowval.clone()),
                    solver,
                })
            }
        };
        held.solver.solve();
        let status = held.solver.solution.status;
        if matches!(status, SolverStatus::Solved | SolverStatus::AlmostSolved) {
            Ok(Some(held.solver.solution.x.clone()))
        } else if reuse {
            Ok(None)
        } else {
            Err(format!("{status:?}"))
        }
    }
}

/// Cost of the linearized model at `x` (without the damping term).
fn model_cost(obj: &Objective, at: &Linearization, x0: &[f64], x: &[f64]) -> f64 {
    let f_lin: [f64; OUTPUTS] = std::array::from_fn(|i| {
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
    let second: f64 = at
        .curvature
        .iter()
        .map(|l| {
            let c: f64 = l
                .iter()
                .zip(x.iter().zip(x0))
                .map(|(v, (a, b))| v * (a - b))
                .sum();
            0.5 * c * c
        })
        .sum();
    obj.value(f_lin, m_lin) + second
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::design::testing::space;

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
}

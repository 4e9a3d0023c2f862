//! The second-order term of the perception residuals for the SQP's
//! subproblems ([`super::solver`]): Gauss–Newton keeps only `Jᵀ J` of the
//! cost's Hessian and drops `Σ_i (2 s_i r_i + l_i) ∇²f_i`, which is small
//! while the residuals are, and not when the target lies outside what the
//! outline reaches: there the iterates crawl along the reachable region's
//! curved edge (Nocedal & Wright 2006, Sec. 10.3, "large-residual problems";
//! Dennis, Gay & Welsch 1981, NL2SOL's augmented model).
//!
//! The models are functions of the three features `u = (I_x, I_y, M_y)`,
//! and the features are affine in the variables up to the space's own
//! curvature, `u ≈ u_k + C (x − x_k)`, so the term is `Cᵀ S C` with the
//! 3 × 3 matrix `S = Σ_i (2 s_i r_i + l_i) H_i`, `H_i` the model's Hessian of
//! output `i` (length, width) by central differences of its gradient. Its
//! positive part `V max(Λ, 0) Vᵀ` keeps the subproblem convex; it enters as
//! up to three rows `√λ_k v_kᵀ C`, each a residual of weight ½ that the QP
//! already knows how to hold sparse. The lateral offset's curvature is left
//! out.
//!
//! # Units
//! `S` in mm² per feature unit squared; the rows in the variables' units.
//!
//! # Shapes
//! `c`: 3 × #variables (the Jacobian rows of `I_x`, `I_y`, `M_y`); the
//! result: ≤ 3 rows of #variables.

use super::cost::Objective;
use crate::perception::Model;
use nalgebra::{Matrix3, SymmetricEigen};

/// Most rows of the term: one per feature.
pub const MAX_ROWS: usize = 3;

/// Step of the central differences, relative to each feature (at least 1
/// in the feature's unit).
pub const DIFFERENCE_STEP: f64 = 1e-4;

/// Eigenvalues of `S` at most this fraction of its largest magnitude are
/// left out (rounding noise of the differences).
pub const EIGEN_FLOOR: f64 = 1e-9;

/// The rows of the positive part of the residuals' second-order term at
/// features `u` with outputs `f` (length, width, offset), or none when the
/// model has no curvature there or cannot be evaluated around `u`.
///
/// The subproblem holds row `l` as the residual `½ (l · (x − x0))²`, whose
/// offset at `x = 0` is [`offset`].
pub(crate) fn rows(
    model: &Model,
    objective: &Objective,
    u: [f64; 3],
    f: &[f64],
    c: &[&[f64]; 3],
) -> Vec<Vec<f64>> {
    let Some(s) = weighted_hessian(model, objective, u, f) else {
        return Vec::new();
    };
    let eigen = SymmetricEigen::new(s);
    let top = eigen
        .eigenvalues
        .iter()
        .fold(0.0_f64, |m, v| m.max(v.abs()));
    let n = c[0].len();
    (0..MAX_ROWS)
        .filter(|&k| eigen.eigenvalues[k] > EIGEN_FLOOR * top && top > 0.0)
        .map(|k| {
            let root = eigen.eigenvalues[k].sqrt();
            let v = eigen.eigenvectors.column(k);
            (0..n)
                .map(|j| root * (v[0] * c[0][j] + v[1] * c[1][j] + v[2] * c[2][j]))
                .collect()
        })
        .collect()
}

/// `−l · x0`: the offset of row `l`'s residual linearized at `x0`.
pub(crate) fn offset(l: &[f64], x0: &[f64]) -> f64 {
    -l.iter().zip(x0).map(|(a, b)| a * b).sum::<f64>()
}

/// `S = Σ_i (2 s_i r_i + l_i) H_i` over length and width, symmetrized.
fn weighted_hessian(
    model: &Model,
    objective: &Objective,
    u: [f64; 3],
    f: &[f64],
) -> Option<Matrix3<f64>> {
    let weight: [f64; 2] = std::array::from_fn(|i| {
        2.0 * objective.squared[i] * (f[i] - objective.target[i]) + objective.linear[i]
    });
    if weight.iter().all(|&w| w == 0.0) {
        return None;
    }
    let mut s = Matrix3::zeros();
    for k in 0..3 {
        let h = DIFFERENCE_STEP * u[k].abs().max(1.0);
        let at = |sign: f64| {
            let mut v = u;
            v[k] += sign * h;
            model.predict(v).ok()
        };
        let (plus, minus) = (at(1.0)?, at(-1.0)?);
        for r in 0..3 {
            let dl = (plus.d_length[r] - minus.d_length[r]) / (2.0 * h);
            let dw = (plus.d_width[r] - minus.d_width[r]) / (2.0 * h);
            s[(r, k)] = weight[0] * dl + weight[1] * dw;
        }
    }
    let s = (s + s.transpose()) * 0.5;
    s.iter().all(|v| v.is_finite()).then_some(s)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::design::testing::linear_model;

    fn objective() -> Objective {
        Objective {
            target: [300.0, 160.0, 0.0],
            squared: [1.0, 1.0, 0.0],
            linear: [0.0; 3],
            w_mass: 0.0,
        }
    }

    #[test]
    fn a_linear_model_has_no_second_order_term() {
        let c0 = [1.0, 0.0];
        let c1 = [0.0, 1.0];
        let c2 = [0.0, 0.0];
        let rows = rows(
            &linear_model(),
            &objective(),
            [10.0, 20.0, 5.0],
            &[10.0, 20.0, 0.0],
            &[&c0, &c1, &c2],
        );
        assert!(rows.is_empty());
    }

    /// The rows' outer products add up to `Cᵀ S₊ C`, with `S` from the
    /// differences matching the model's Hessian taken by differences of its
    /// outputs (an independent road: second differences of the values).
    #[test]
    fn the_rows_hold_the_positive_part_of_the_weighted_hessian() {
        let model = Model::true_size_prior();
        let u = [2.0e6, 3.0e5, 1.2e4];
        let p = model.predict(u).unwrap();
        // Far from the target, the residuals large.
        let obj = objective();
        let f = [p.length_mm, p.width_mm, 0.0];
        let s = weighted_hessian(&model, &obj, u, &f).unwrap();
        let value = |v: [f64; 3]| {
            let q = model.predict(v).unwrap();
            obj.value([q.length_mm, q.width_mm, 0.0], 0.0)
        };
        // The cost's Hessian by second differences, less Gauss–Newton's part.
        for a in 0..3 {
            for b in 0..3 {
                let (ha, hb) = (1e-3 * u[a], 1e-3 * u[b]);
                let shift = |da: f64, db: f64| {
                    let mut v = u;
                    v[a] += da * ha;
                    v[b] += db * hb;
                    value(v)
                };
                let full = (shift(1.0, 1.0) - shift(1.0, -1.0) - shift(-1.0, 1.0)
                    + shift(-1.0, -1.0))
                    / (4.0 * ha * hb);
                let gn = 2.0 * (p.d_length[a] * p.d_length[b] + p.d_width[a] * p.d_width[b]);
                let want = full - gn;
                assert!(
                    (s[(a, b)] - want).abs() <= 1e-3 * want.abs().max(1e-3 * s.abs().max()),
                    "S[{a},{b}] = {} against {want}",
                    s[(a, b)]
                );
            }
        }
        let c0 = [1.0, 0.0, 2.0];
        let c1 = [0.0, 1.0, 0.0];
        let c2 = [0.5, 0.0, 1.0];
        let c = [&c0[..], &c1[..], &c2[..]];
        let rows = rows(&model, &obj, u, &f, &c);
        let eigen = SymmetricEigen::new(s);
        let positive = eigen.eigenvalues.iter().filter(|&&v| v > 0.0).count();
        assert_eq!(rows.len(), positive);
        let mut plus = Matrix3::zeros();
        for k in 0..3 {
            let v = eigen.eigenvectors.column(k);
            plus += v * v.transpose() * eigen.eigenvalues[k].max(0.0);
        }
        for i in 0..3 {
            for j in 0..3 {
                let from_rows: f64 = rows.iter().map(|r| r[i] * r[j]).sum();
                let want: f64 = (0..3)
                    .flat_map(|a| (0..3).map(move |b| (a, b)))
                    .map(|(a, b)| c[a][i] * plus[(a, b)] * c[b][j])
                    .sum();
                assert!((from_rows - want).abs() <= 1e-9 * want.abs().max(plus.abs().max()));
            }
        }
    }
}

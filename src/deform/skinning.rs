//! Linear blend skinning with affine controls (Jacobson et al. 2011, Eq. 1):
//! `v' = Σ_j w_j(v) T_j v`, and the control transforms that make it
//! reproduce a target map best in the least-squares sense, given the
//! weights (the transform update of skinning decomposition, James & Twigg
//! 2005; Le & Deng 2012; here unconstrained affine and regularized).
//!
//! The `x` and `y` rows of the transforms decouple: for each, with
//! `θ_j = (a_j, b_j, t_j)` and `φ_v = (w_j x_v, w_j y_v, w_j)_j`,
//!
//! ```text
//! min_θ  Σ_v ρ_v (φ_vᵀ θ − (m_v − w_0 p_v))²  +  λ Σ_i d_i (θ_i − θ⁰_i)²
//! ```
//!
//! where control 0 (the fixed region) keeps the identity, `m_v` is the target
//! of vertex `v`, `ρ_v` its weight ([`DEFAULT_INTERIOR_WEIGHT`] inside, 1
//! on the outline), `θ⁰` the first guess and `d_i` the diagonal of the
//! normal matrix (a scale-free Tikhonov term of [`DEFAULT_REGULARIZATION`]).
//!
//! # Shapes
//! `weights`: #vertices × #controls, rows sum to 1; `transforms`: one per
//! control, `[[a, b, tx], [c, d, ty]]`.
//!
//! # Units
//! mm.

use crate::error::{Error, Result};
use crate::geometry::Point;
use nalgebra::{DMatrix, DVector};

/// An affine transform `[[a, b, tx], [c, d, ty]]`: `p' = [a b; c d] p + t`.
pub type Affine = [[f64; 3]; 2];

/// The identity transform.
pub const IDENTITY: Affine = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
/// Weight of an interior vertex in the fit (outline vertices weigh 1).
pub const DEFAULT_INTERIOR_WEIGHT: f64 = 0.01;
/// Tikhonov weight pulling the transforms toward their first guess,
/// relative to the normal matrix's diagonal.
pub const DEFAULT_REGULARIZATION: f64 = 1e-5;

/// `v' = Σ_j w_j(v) T_j v` for every vertex.
pub(crate) fn skin(vertices: &[Point], weights: &[Vec<f64>], transforms: &[Affine]) -> Vec<Point> {
    vertices
        .iter()
        .zip(weights)
        .map(|(p, w)| {
            w.iter().zip(transforms).fold([0.0, 0.0], |acc, (wj, t)| {
                [
                    acc[0] + wj * (t[0][0] * p[0] + t[0][1] * p[1] + t[0][2]),
                    acc[1] + wj * (t[1][0] * p[0] + t[1][1] * p[1] + t[1][2]),
                ]
            })
        })
        .collect()
}

/// The transforms of controls `1..` that bring the skinned vertices closest
/// to `targets`; control 0 keeps the identity.
///
/// `rho[v]` weighs vertex `v`'s residual; `guess` holds a first guess for
/// every control (its entry 0 is ignored).
#[cfg(test)]
pub(crate) fn fit_transforms(
    vertices: &[Point],
    weights: &[Vec<f64>],
    targets: &[Point],
    rho: &[f64],
    guess: &[Affine],
) -> Result<Vec<Affine>> {
    Normal::new(vertices, weights, guess.len()).fit(targets, rho, guess)
}

/// The normal matrix `Σ_v ρ_v φ_v φ_vᵀ` of one mesh and its weights, kept
/// between fits: the same for both rows of the transforms (only the
/// right-hand side differs), and when the residual weights `ρ` change at a
/// few vertices (the unfolding raises them where a triangle flips) only
/// those vertices' terms are added again, `(ρ'_v − ρ_v) φ_v φ_vᵀ`.
///
/// # Shapes
/// `a`: `3 (#controls − 1)` square; `rho`: #vertices.
pub(crate) struct Normal<'a> {
    vertices: &'a [Point],
    weights: &'a [Vec<f64>],
    controls: usize,
    a: DMatrix<f64>,
    rho: Vec<f64>,
}

impl<'a> Normal<'a> {
    /// The normal matrix of `vertices` under `weights` (`controls` per
    /// vertex), every residual weight 0 until the first fit sets them.
    pub(crate) fn new(vertices: &'a [Point], weights: &'a [Vec<f64>], controls: usize) -> Self {
        let k = 3 * controls.saturating_sub(1);
        Normal {
            vertices,
            weights,
            controls,
            a: DMatrix::zeros(k, k),
            rho: vec![0.0; vertices.len()],
        }
    }

    /// `φ_v` of vertex `v` into `phi`, its nonzero entries into `nz`;
    /// false for a vertex of the fixed control alone.
    fn phi(&self, v: usize, phi: &mut [f64], nz: &mut Vec<usize>) -> bool {
        let (w, p) = (&self.weights[v], self.vertices[v]);
        if w[0] >= 1.0 - 1e-12 {
            return false;
        }
        for j in 1..self.controls {
            phi[3 * (j - 1)] = w[j] * p[0];
            phi[3 * (j - 1) + 1] = w[j] * p[1];
            phi[3 * (j - 1) + 2] = w[j];
        }
        nz.clear();
        nz.extend((0..phi.len()).filter(|&i| phi[i] != 0.0));
        true
    }

    /// The matrix brought to the residual weights `rho`.
    fn weigh(&mut self, rho: &[f64], phi: &mut [f64], nz: &mut Vec<usize>) {
        for v in 0..self.vertices.len() {
            let d = rho[v] - self.rho[v];
            if d == 0.0 || !self.phi(v, phi, nz) {
                continue;
            }
            for &i in nz.iter() {
                for &l in nz.iter().filter(|&&l| l >= i) {
                    self.a[(i, l)] += d * phi[i] * phi[l];
                }
            }
            self.rho[v] = rho[v];
        }
    }

    /// [`fit_transforms`] with this matrix: the transforms of controls `1..`
    /// that bring the skinned vertices closest to `targets`, each vertex's
    /// residual weighed by `rho` (#vertices), from the first guess `guess`
    /// (one per control, its entry 0 ignored); control 0 keeps the identity.
    pub(crate) fn fit(
        &mut self,
        targets: &[Point],
        rho: &[f64],
        guess: &[Affine],
    ) -> Result<Vec<Affine>> {
        let m = guess.len();
        if m < 2 {
            return Ok(guess.to_vec());
        }
        if m != self.controls {
            return Err(Error::Internal(format!(
                "skinning transforms: {m} guesses for {} controls",
                self.controls
            )));
        }
        let k = 3 * (m - 1);
        let mut out = guess.to_vec();
        out[0] = IDENTITY;
        let mut phi = vec![0.0; k];
        let mut nz: Vec<usize> = Vec::with_capacity(k);
        self.weigh(rho, &mut phi, &mut nz);
        let mut rhs = [DVector::<f64>::zeros(k), DVector::<f64>::zeros(k)];
        for (v, p) in self.vertices.iter().enumerate() {
            if !self.phi(v, &mut phi, &mut nz) {
                continue;
            }
            let w0 = self.weights[v][0];
            for (row, rhs) in rhs.iter_mut().enumerate() {
                let r = targets[v][row] - w0 * p[row];
                for &i in &nz {
                    rhs[i] += rho[v] * phi[i] * r;
                }
            }
        }
        // The upper triangle was summed; the lower mirrors it.
        let mut a = self.a.clone();
        for i in 0..k {
            for l in 0..i {
                a[(i, l)] = a[(l, i)];
            }
        }
        for i in 0..k {
            let d = DEFAULT_REGULARIZATION * a[(i, i)].max(1e-12);
            a[(i, i)] += d;
            for (row, rhs) in rhs.iter_mut().enumerate() {
                let j = 1 + i / 3;
                rhs[i] += d * guess[j][row][i % 3];
            }
        }
        let chol = a.cholesky().ok_or_else(|| {
            Error::Internal(
                "skinning transforms: the normal matrix is not positive definite".into(),
            )
        })?;
        for (row, rhs) in rhs.iter().enumerate() {
            let theta = chol.solve(rhs);
            for j in 1..m {
                for c in 0..3 {
                    out[j][row][c] = theta[3 * (j - 1) + c];
                }
            }
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn identity_transforms_leave_the_mesh_and_a_reachable_target_is_found() {
        let vertices: Vec<Point> = (0..30)
            .map(|i| [(i % 6) as f64 * 10.0, (i / 6) as f64 * 10.0])
            .collect();
        // Three controls with smooth weights summing to 1; control 0 owns x = 0.
        let weights: Vec<Vec<f64>> = vertices
            .iter()
            .map(|p| {
                let u = p[0] / 50.0;
                let w0 = if p[0] == 0.0 {
                    1.0
                } else {
                    (1.0 - u).powi(2) * 0.5
                };
                let w1 = (1.0 - w0) * (0.3 + 0.4 * p[1] / 40.0);
                vec![w0, w1, 1.0 - w0 - w1]
            })
            .collect();
        let same = skin(&vertices, &weights, &[IDENTITY; 3]);
        for (p, q) in same.iter().zip(&vertices) {
            assert!((p[0] - q[0]).abs() < 1e-12 && (p[1] - q[1]).abs() < 1e-12);
        }
        // A target the skinning space reproduces exactly: control 0 fixed,
        // controls 1 and 2 each a known affine map.
        let truth = [
            IDENTITY,
            [[0.8, 0.1, 2.0], [0.0, 0.5, -3.0]],
            [[0.6, -0.2, 1.0], [0.1, 0.7, 4.0]],
        ];
        let targets = skin(&vertices, &weights, &truth);
        let rho = vec![1.0; vertices.len()];
        let fitted = fit_transforms(&vertices, &weights, &targets, &rho, &[IDENTITY; 3]).unwrap();
        let again = skin(&vertices, &weights, &fitted);
        for (p, q) in again.iter().zip(&targets) {
            assert!(
                (p[0] - q[0]).abs() < 1e-3 && (p[1] - q[1]).abs() < 1e-3,
                "{p:?} {q:?}"
            );
        }
        for (v, p) in vertices
            .iter()
            .enumerate()
            .filter(|(v, _)| weights[*v][0] == 1.0)
        {
            assert_eq!(again[v], *p, "the fixed control moved");
        }
    }

    /// A matrix kept while the weights change at a few vertices fits what a
    /// fresh one does.
    #[test]
    fn a_kept_normal_matrix_fits_as_a_fresh_one() {
        let vertices: Vec<Point> = (0..40)
            .map(|i| [(i % 8) as f64 * 7.0 + 1.0, (i / 8) as f64 * 9.0])
            .collect();
        let weights: Vec<Vec<f64>> = vertices
            .iter()
            .map(|p| {
                let w1 = 0.2 + 0.5 * p[0] / 60.0;
                let w2 = 0.1 + 0.3 * p[1] / 40.0;
                vec![1.0 - w1 - w2, w1, w2]
            })
            .collect();
        let targets: Vec<Point> = vertices
            .iter()
            .map(|p| [1.1 * p[0] + 2.0, 0.9 * p[1] - p[0] * 0.05])
            .collect();
        let mut rho = vec![1.0; vertices.len()];
        let mut kept = Normal::new(&vertices, &weights, 3);
        kept.fit(&targets, &rho, &[IDENTITY; 3]).unwrap();
        for v in [3, 17, 30] {
            rho[v] *= 4.0;
        }
        let again = kept.fit(&targets, &rho, &[IDENTITY; 3]).unwrap();
        let fresh = fit_transforms(&vertices, &weights, &targets, &rho, &[IDENTITY; 3]).unwrap();
        for (a, b) in again.iter().zip(&fresh) {
            for r in 0..2 {
                for c in 0..3 {
                    assert!(
                        (a[r][c] - b[r][c]).abs() <= 1e-9 * (1.0 + b[r][c].abs()),
                        "{a:?} {b:?}"
                    );
                }
            }
        }
        assert_ne!(
            again,
            kept.fit(&targets, &vec![1.0; vertices.len()], &[IDENTITY; 3])
                .unwrap()
        );
    }
}

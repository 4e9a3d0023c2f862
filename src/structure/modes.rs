//! The lowest natural frequency of `K φ = λ M φ` by subspace iteration
//! (Bathe & Wilson 1972; Bathe, "Finite Element Procedures", 2nd ed.,
//! Sec. 11.6): a block of vectors `X` is mapped to `Y = K⁻¹ M X` and
//! replaced by the Ritz vectors of the projected 3 × 3 problem
//! `(Yᵀ K Y) q = λ (Yᵀ M Y) q`, where `K Y = M X` spares a product with `K`
//! and `M X` of the next block is `(M Y) q`, sparing one with `M`.
//! The lowest Ritz value converges to the lowest eigenvalue at the rate
//! `λ₁ / λ₄` of the block's size plus one.

use super::system::{Factor, SymmetricMatrix};
use nalgebra::Matrix3;

/// Block size.
const BLOCK: usize = 3;
/// Most iterations.
pub const MAX_ITERATIONS: usize = 200;
/// Relative change of the lowest eigenvalue that stops the iteration (the
/// frequency, its square root, then changes by half of it: far under the
/// 0.01 Hz it is reported to).
pub const TOLERANCE: f64 = 1e-7;

/// The lowest eigenvalue, 1/s², and the iterations it took; `Err` with
/// the iterations and the last relative change when it did not converge.
pub fn lowest(
    factor: &Factor,
    mass: &SymmetricMatrix,
    starts: [Vec<f64>; BLOCK],
) -> Result<(f64, usize), (usize, f64)> {
    let n = mass.n();
    let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(p, q)| p * q).sum::<f64>();
    // M X, carried from one iteration to the next as M Y q.
    let mut mx: [Vec<f64>; BLOCK] = mass.mul_block(&starts);
    let mut last = f64::NAN;
    let mut change = f64::INFINITY;
    for iteration in 1..=MAX_ITERATIONS {
        let y = factor.solve_block(&mx);
        let my = mass.mul_block(&y);
        let kr = Matrix3::from_fn(|i, j| dot(&y[i], &mx[j]));
        let mr = Matrix3::from_fn(|i, j| dot(&y[i], &my[j]));
        let kr = (kr + kr.transpose()) * 0.5;
        let mr = (mr + mr.transpose()) * 0.5;
        let Some(chol) = mr.cholesky() else {
            return Err((iteration, change));
        };
        let l_inv = chol.l().try_inverse().ok_or((iteration, change))?;
        let a = l_inv * kr * l_inv.transpose();
        let eig = a.symmetric_eigen();
        // Ritz vectors, ascending eigenvalues: X = Y q, so M X = (M Y) q.
        let mut order: [usize; BLOCK] = std::array::from_fn(|k| k);
        order.sort_by(|&i, &j| eig.eigenvalues[i].total_cmp(&eig.eigenvalues[j]));
        let q = l_inv.transpose() * eig.eigenvectors;
        let lambda = eig.eigenvalues[order[0]];
        change = ((lambda - last) / lambda).abs();
        if change < TOLERANCE {
            return Ok((lambda, iteration));
        }
        last = lambda;
        mx = order.map(|k| {
            let c = q.column(k);
            (0..n)
                .map(|r| my[0][r] * c[0] + my[1][r] * c[1] + my[2][r] * c[2])
                .collect()
        });
    }
    Err((MAX_ITERATIONS, change))
}

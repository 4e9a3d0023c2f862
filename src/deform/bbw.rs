//! Bounded biharmonic weights, Jacobson, Baran, Popović & Sorkine 2011,
//! Eq. 5–7: for each control `j`, `w_j = argmin ½ wᵀ Q w` with `Q = L M⁻¹ L`,
//! subject to `w_j = 1` on control `j`'s vertices, `0` on every other
//! control's, and `0 ≤ w_j ≤ 1`. Each is a sparse convex QP solved by clarabel;
//! the weights are then normalized to a partition of unity (the paper's
//! post-normalization; libigl's `normalize_row_sums`).
//!
//! # Shapes
//! `weights`: #vertices × #controls, rows sum to 1 after normalization.

use super::laplacian::{bilaplacian, cotmatrix, voronoi_mass};
use super::trimesh::TriMesh;
use crate::error::{Error, Result};
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};

/// Bounded biharmonic weights of a mesh.
#[derive(Debug, Clone, PartialEq)]
pub struct Weights {
    /// Unnormalized weights: `raw[v][j]`, #vertices × #controls.
    pub raw: Vec<Vec<f64>>,
    /// Normalized weights (rows sum to 1).
    pub normalized: Vec<Vec<f64>>,
    /// Interior-point iterations per control.
    pub iterations: Vec<u32>,
}

/// Computes the weights of `controls` (each a set of vertex indices).
pub fn bbw(mesh: &TriMesh, controls: &[Vec<usize>]) -> Result<Weights> {
    let n = mesh.vertices.len();
    let p = scaled_bilaplacian(mesh);
    let owner = owners(n, controls)?;
    let fixed: Vec<usize> = (0..n).filter(|&v| owner[v] != usize::MAX).collect();
    let free: Vec<usize> = (0..n).filter(|&v| owner[v] == usize::MAX).collect();
    // Rows: w_fixed = bc (zero cone), then -w ≤ 0 and w ≤ 1 for the free ones.
    let rows = fixed.len() + 2 * free.len();
    let mut trip: Vec<(usize, usize, f64)> = Vec::with_capacity(rows);
    for (r, &v) in fixed.iter().enumerate() {
        trip.push((r, v, 1.0));
    }
    for (k, &v) in free.iter().enumerate() {
        trip.push((fixed.len() + 2 * k, v, -1.0));
        trip.push((fixed.len() + 2 * k + 1, v, 1.0));
    }
    let a = crate::sparse::csc(rows, n, trip);
    let cones = [
        SupportedConeT::ZeroConeT(fixed.len()),
        SupportedConeT::NonnegativeConeT(2 * free.len()),
    ];
    let mut raw = vec![vec![0.0; controls.len()]; n];
    let mut iterations = Vec::with_capacity(controls.len());
    // The controls' QPs differ in `b` alone: one solver, its set-up (the
    // equilibration, the KKT ordering and symbolic factorization) kept.
    let mut held: Option<DefaultSolver<f64>> = None;
    for j in 0..controls.len() {
        let mut b: Vec<f64> = fixed
            .iter()
            .map(|&v| if owner[v] == j { 1.0 } else { 0.0 })
            .collect();
        for _ in &free {
            b.push(0.0);
            b.push(1.0);
        }
        let solver = match held.as_mut() {
            Some(solver) => {
                solver
                    .update_b(&b)
                    .map_err(|e| Error::Internal(format!("BBW QP: {e}")))?;
                solver
            }
            None => {
                let settings = DefaultSettingsBuilder::default()
                    .verbose(false)
                    .max_iter(400)
                    .presolve_enable(false)
                    .input_sparse_dropzeros(false)
                    .tol_gap_abs(1e-12)
                    .tol_gap_rel(1e-12)
                    .tol_feas(1e-12)
                    .build()
                    .map_err(|e| Error::Internal(e.to_string()))?;
                let solver = DefaultSolver::new(&p, &vec![0.0; n], &a, &b, &cones, settings)
                    .map_err(|e| Error::Internal(format!("BBW QP: {e:?}")))?;
                held.insert(solver)
            }
        };
        solver.solve();
        if !matches!(
            solver.solution.status,
            SolverStatus::Solved | SolverStatus::AlmostSolved
        ) {
            return Err(Error::Solver {
                stage: format!("bounded biharmonic weights, control {j}"),
                iterations: solver.info.iterations as usize,
                cost: solver.solution.obj_val,
                reason: format!("{:?}", solver.solution.status),
            });
        }
        iterations.push(solver.info.iterations);
        for v in 0..n {
            raw[v][j] = match owner[v] {
                usize::MAX => solver.solution.x[v].clamp(0.0, 1.0),
                o if o == j => 1.0,
                _ => 0.0,
            };
        }
    }
    let normalized = normalize(&raw);
    Ok(Weights {
        raw,
        normalized,
        iterations,
    })
}

/// The upper triangle of `Q = L M⁻¹ L` divided by its largest entry (the
/// minimizer is the same; the interior point's tolerances are relative to
/// entries of order 1).
fn scaled_bilaplacian(mesh: &TriMesh) -> clarabel::algebra::CscMatrix<f64> {
    let n = mesh.vertices.len();
    let q = bilaplacian(&cotmatrix(mesh), &voronoi_mass(mesh));
    let scale = q
        .iter()
        .flat_map(|r| r.iter().map(|e| e.1.abs()))
        .fold(0.0, f64::max)
        .max(1e-300);
    // Symmetric: row j holds column j.
    let upper = q
        .iter()
        .enumerate()
        .flat_map(|(j, row)| {
            row.iter()
                .filter(move |e| e.0 <= j)
                .map(move |&(i, v)| (i, j, v / scale))
        })
        .collect();
    crate::sparse::csc(n, n, upper)
}

/// The control owning each of `n` vertices (`usize::MAX`: free); a vertex
/// out of range or of two controls is a bug of the caller.
fn owners(n: usize, controls: &[Vec<usize>]) -> Result<Vec<usize>> {
    let mut owner = vec![usize::MAX; n];
    for (j, c) in controls.iter().enumerate() {
        for &v in c {
            if v >= n {
                return Err(Error::Internal(format!(
                    "control {j} names vertex {v} of {n}"
                )));
            }
            if owner[v] != usize::MAX && owner[v] != j {
                return Err(Error::Internal(format!(
                    "vertex {v} belongs to controls {} and {j}",
                    owner[v]
                )));
            }
            owner[v] = j;
        }
    }
    Ok(owner)
}

/// Rows divided by their sums (a row of zeros: equal weights).
fn normalize(raw: &[Vec<f64>]) -> Vec<Vec<f64>> {
    raw.iter()
        .map(|r| {
            let s: f64 = r.iter().sum();
            if s > 0.0 {
                r.iter().map(|w| w / s).collect()
            } else {
                vec![1.0 / r.len() as f64; r.len()]
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::polygon::rectangle_ring;
    use proptest::prelude::*;

    fn setup() -> (TriMesh, Vec<Vec<usize>>) {
        let m = TriMesh::of_outline(&rectangle_ring(-40.0, 0.0, 40.0, 200.0)).unwrap();
        let near = |p: [f64; 2]| {
            (0..m.vertices.len())
                .min_by(|&a, &b| {
                    let d = |i: usize| {
                        (m.vertices[i][0] - p[0]).powi(2) + (m.vertices[i][1] - p[1]).powi(2)
                    };
                    d(a).total_cmp(&d(b))
                })
                .unwrap()
        };
        let bottom: Vec<usize> = (0..m.vertices.len())
            .filter(|&i| m.vertices[i][1] < 1e-9)
            .collect();
        let controls = vec![
            bottom,
            vec![near([-40.0, 200.0])],
            vec![near([40.0, 200.0])],
            vec![near([0.0, 120.0])],
        ];
        (m, controls)
    }

    #[test]
    fn weights_are_bounded_interpolating_and_a_partition_of_unity() {
        let (m, controls) = setup();
        let w = bbw(&m, &controls).unwrap();
        for (v, row) in w.normalized.iter().enumerate() {
            let s: f64 = row.iter().sum();
            assert!((s - 1.0).abs() < 1e-12, "row {v} sums to {s}");
            assert!(row.iter().all(|&x| (-1e-12..=1.0 + 1e-12).contains(&x)));
        }
        for (j, c) in controls.iter().enumerate() {
            for &v in c {
                assert_eq!(w.normalized[v][j], 1.0, "own control");
            }
        }
        // Mirror symmetry of the problem shows in the weights of the two top controls.
        let top = (0..m.vertices.len())
            .find(|&i| m.vertices[i][1] > 199.0 && m.vertices[i][0].abs() < 1e-9);
        if let Some(t) = top {
            assert!(
                (w.raw[t][1] - w.raw[t][2]).abs() < 1e-4,
                "{} vs {}",
                w.raw[t][1],
                w.raw[t][2]
            );
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(8))]
        /// Weights stay in [0, 1] and sum to 1 wherever the controls are.
        #[test]
        fn partition_of_unity_for_any_controls(a in 0usize..1000, b in 0usize..1000) {
            let (m, mut controls) = setup();
            let n = m.vertices.len();
            let (a, b) = (a % n, b % n);
            controls.truncate(1);
            let taken: std::collections::HashSet<usize> = controls[0].iter().copied().collect();
            prop_assume!(a != b && !taken.contains(&a) && !taken.contains(&b));
            controls.push(vec![a]);
            controls.push(vec![b]);
            let w = bbw(&m, &controls).unwrap();
            for row in &w.normalized {
                prop_assert!((row.iter().sum::<f64>() - 1.0).abs() < 1e-9);
                prop_assert!(row.iter().all(|&x| (-1e-9..=1.0 + 1e-9).contains(&x)));
            }
        }
    }
}

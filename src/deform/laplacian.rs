//! Discrete operators on a planar triangle mesh, as libigl defines them:
//! the cotangent Laplacian `L` (`L_ij = ½ (cot α_ij + cot β_ij)`,
//! `L_ii = −Σ_j L_ij`; negative semi-definite, `igl::cotmatrix`) and the
//! lumped Voronoi mass matrix `M` with Meyer et al.'s rule for obtuse
//! triangles (`igl::massmatrix`, `MASSMATRIX_TYPE_VORONOI`), and the
//! bi-Laplacian energy `Q = L M⁻¹ L` of bounded biharmonic weights
//! (Jacobson et al. 2011, Eq. 5).
//!
//! # Shapes
//! Sparse matrices as rows of `(column, value)`: #vertices × #vertices.

use super::trimesh::TriMesh;

/// A sparse symmetric matrix as sorted rows.
pub type SparseRows = Vec<Vec<(usize, f64)>>;

fn push(rows: &mut [std::collections::BTreeMap<usize, f64>], i: usize, j: usize, v: f64) {
    *rows[i].entry(j).or_insert(0.0) += v;
}

fn finish(rows: Vec<std::collections::BTreeMap<usize, f64>>) -> SparseRows {
    rows.into_iter().map(|r| r.into_iter().collect()).collect()
}

/// The cotangent Laplacian.
pub(crate) fn cotmatrix(m: &TriMesh) -> SparseRows {
    let n = m.vertices.len();
    let mut rows = vec![std::collections::BTreeMap::new(); n];
    for t in &m.triangles {
        for k in 0..3 {
            let (i, j, o) = (t[(k + 1) % 3], t[(k + 2) % 3], t[k]);
            let (a, b, c) = (m.vertices[i], m.vertices[j], m.vertices[o]);
            let (u, v) = ([a[0] - c[0], a[1] - c[1]], [b[0] - c[0], b[1] - c[1]]);
            let cot = (u[0] * v[0] + u[1] * v[1]) / (u[0] * v[1] - u[1] * v[0]).abs();
            let w = 0.5 * cot;
            push(&mut rows, i, j, w);
            push(&mut rows, j, i, w);
            push(&mut rows, i, i, -w);
            push(&mut rows, j, j, -w);
        }
    }
    finish(rows)
}

/// The lumped Voronoi mass matrix's diagonal, mm².
pub(crate) fn voronoi_mass(m: &TriMesh) -> Vec<f64> {
    let mut mass = vec![0.0; m.vertices.len()];
    for t in &m.triangles {
        let p = t.map(|i| m.vertices[i]);
        // l[k]: length of the side opposite vertex k.
        let l = [0, 1, 2].map(|k| {
            let (a, b) = (p[(k + 1) % 3], p[(k + 2) % 3]);
            ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt()
        });
        let dbl_a = ((p[1][0] - p[0][0]) * (p[2][1] - p[0][1])
            - (p[1][1] - p[0][1]) * (p[2][0] - p[0][0]))
            .abs();
        let cos = [0, 1, 2].map(|k| {
            let (j, i) = ((k + 1) % 3, (k + 2) % 3);
            (l[i] * l[i] + l[j] * l[j] - l[k] * l[k]) / (2.0 * l[i] * l[j])
        });
        let quads = if let Some(obtuse) = (0..3).find(|&k| cos[k] < 0.0) {
            let mut q = [0.125 * dbl_a; 3];
            q[obtuse] = 0.25 * dbl_a;
            q
        } else {
            let bary = [0, 1, 2].map(|k| cos[k] * l[k]);
            let s: f64 = bary.iter().sum();
            let partial = bary.map(|b| b / s * dbl_a * 0.5);
            [0, 1, 2].map(|k| (partial[(k + 1) % 3] + partial[(k + 2) % 3]) * 0.5)
        };
        for k in 0..3 {
            mass[t[k]] += quads[k];
        }
    }
    mass
}

/// `Q = L M⁻¹ L`.
pub(crate) fn bilaplacian(l: &SparseRows, mass: &[f64]) -> SparseRows {
    let n = l.len();
    let mut rows = vec![std::collections::BTreeMap::new(); n];
    for k in 0..n {
        for &(i, lik) in &l[k] {
            for &(j, lkj) in &l[k] {
                push(&mut rows, i, j, lik * lkj / mass[k]);
            }
        }
    }
    finish(rows)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::polygon::rectangle_ring;

    #[test]
    fn laplacian_kills_linear_functions_and_mass_sums_to_area() {
        let m = TriMesh::of_outline(&rectangle_ring(0.0, 0.0, 40.0, 30.0)).unwrap();
        let l = cotmatrix(&m);
        let boundary: std::collections::HashSet<usize> =
            m.boundary().unwrap().into_iter().collect();
        for (i, row) in l.iter().enumerate() {
            let s: f64 = row.iter().map(|&(_, v)| v).sum();
            assert!(s.abs() < 1e-9, "rows sum to 0");
            if !boundary.contains(&i) {
                // Interior: L applied to x is 0 (linear precision).
                let lx: f64 = row.iter().map(|&(j, v)| v * m.vertices[j][0]).sum();
                assert!(lx.abs() < 1e-8, "L x = {lx} at {i}");
            }
        }
        let total: f64 = voronoi_mass(&m).iter().sum();
        assert!((total - 1200.0).abs() < 1e-8, "{total}");
    }
}

//! The plate's in-plane system: plane stress on linear triangles (constant
//! strain; Turner, Clough, Martin & Topp 1956), stiffness `t A Bᵀ C B` with
//! `C = E / (1 − ν²) [[1, ν, 0], [ν, 1, 0], [0, 0, (1 − ν)/2]]`, under the
//! centripetal load along `+y`; the vertices over the handle fixed.
//!
//! # Units
//! mm, N, tonnes, MPa.

use super::loads::Loading;
use super::mesh::PlateMesh;
use super::morley::{at, GAUSS3, TRIANGLE_RULE};
use super::system::{Assembly, Pattern, SymmetricMatrix};
use heft_formats::Point;
use nalgebra::{Matrix3, SMatrix, SVector};

/// The assembled in-plane system.
pub(crate) struct Membrane {
    /// Per vertex, `u` then `v`: the free degree of freedom, if free
    /// (#vertices × 2).
    pub dof: Vec<Option<usize>>,
    /// Each triangle's strain matrix `B` (3 × 6) and degrees of freedom.
    pub elements: Vec<(SMatrix<f64, 3, 6>, [Option<usize>; 6])>,
    /// Stiffness, N/mm.
    pub stiffness: SymmetricMatrix,
    /// Load, N.
    pub load: Vec<f64>,
}

/// The elimination order of the free displacements `dof` (#vertices × 2,
/// [`Membrane::dof`]): each free vertex's `u` then `v` in the order of the
/// vertices' `ranks` of [`super::ordering::vertex_ranks`].
pub(crate) fn order(dof: &[Option<usize>], ranks: &[Option<usize>]) -> Vec<usize> {
    let keys: Vec<(usize, u8)> = dof
        .iter()
        .enumerate()
        .filter(|(_, d)| d.is_some())
        .map(|(i, _)| (ranks[i / 2].unwrap_or(0), u8::from(i % 2 == 1)))
        .collect();
    super::ordering::by_key(&keys)
}

impl Membrane {
    /// The system of `mesh` under `loading`: plane-stress matrix `plane`
    /// (MPa), thickness `t` (mm), acceleration along `+y`
    /// `acceleration(p)` (mm/s²); the unknowns of each free vertex, `u`
    /// then `v`, in the order of the vertices (eliminated in [`order`]'s).
    pub fn assemble(
        mesh: &PlateMesh,
        loading: &Loading,
        plane: &Matrix3<f64>,
        t: f64,
        acceleration: impl Fn(Point) -> f64,
    ) -> Self {
        let mut n = 0usize;
        let mut dof: Vec<Option<usize>> = Vec::with_capacity(2 * mesh.vertices.len());
        for v in 0..mesh.vertices.len() {
            for axis in 0..2 {
                // On a half's axis the displacement across it is fixed.
                let across = axis == 0 && loading.on_axis(v);
                dof.push((!loading.held[v] && !across).then(|| {
                    n += 1;
                    n - 1
                }));
            }
        }
        let element_dofs: Vec<[Option<usize>; 6]> = mesh
            .triangles
            .iter()
            .map(|tri| std::array::from_fn(|i| dof[2 * tri[i / 2] + i % 2]))
            .collect();
        let (pattern, slots) = Pattern::with_slots(n, &element_dofs);
        let mut k_asm = Assembly::new(&pattern);
        let mut load = vec![0.0; n];
        let mut elements = Vec::with_capacity(mesh.triangles.len());
        for (k, &dofs) in element_dofs.iter().enumerate() {
            let c = mesh.corners(k);
            let area = mesh.area(k);
            let bx = [c[1][1] - c[2][1], c[2][1] - c[0][1], c[0][1] - c[1][1]];
            let cy = [c[2][0] - c[1][0], c[0][0] - c[2][0], c[1][0] - c[0][0]];
            let mut bm = SMatrix::<f64, 3, 6>::zeros();
            for i in 0..3 {
                bm[(0, 2 * i)] = bx[i] / (2.0 * area);
                bm[(1, 2 * i + 1)] = cy[i] / (2.0 * area);
                bm[(2, 2 * i)] = cy[i] / (2.0 * area);
                bm[(2, 2 * i + 1)] = bx[i] / (2.0 * area);
            }
            let ke = bm.transpose() * plane * bm * (area * t * loading.section(k).1);
            k_asm.add_at(slots.of(k), |i, j| ke[(i, j)]);
            let density = loading.area_density(k);
            for (l, w) in TRIANGLE_RULE {
                let force = w * area * density * acceleration(at(&c, l));
                for i in 0..3 {
                    if let Some(d) = dofs[2 * i + 1] {
                        load[d] += force * l[i];
                    }
                }
            }
            for (kk, &e) in mesh.triangle_edges[k].iter().enumerate() {
                let Some(line) = loading.rim_density(e) else {
                    continue;
                };
                let (i, j) = (kk, (kk + 1) % 3);
                let (a, b) = (c[i], c[j]);
                let len = (b[0] - a[0]).hypot(b[1] - a[1]);
                for (u, w) in GAUSS3 {
                    let p = [a[0] + u * (b[0] - a[0]), a[1] + u * (b[1] - a[1])];
                    let force = w * len * line * acceleration(p);
                    if let Some(d) = dofs[2 * i + 1] {
                        load[d] += force * (1.0 - u);
                    }
                    if let Some(d) = dofs[2 * j + 1] {
                        load[d] += force * u;
                    }
                }
            }
            elements.push((bm, dofs));
        }
        Self {
            dof,
            elements,
            stiffness: k_asm.finish(),
            load,
        }
    }

    /// The strain `(ε_xx, ε_yy, γ_xy)` of triangle `k` under the free
    /// displacements `uv`.
    pub fn strain(&self, k: usize, uv: &[f64]) -> SVector<f64, 3> {
        let (bm, dofs) = &self.elements[k];
        let pe = SVector::<f64, 6>::from_fn(|i, _| dofs[i].map_or(0.0, |d| uv[d]));
        bm * pe
    }
}

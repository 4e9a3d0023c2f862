//! The plate's bending system on Morley triangles ([`super::morley`]):
//! stiffness `K` ([`Bending`]), and consistent mass `M` and the
//! out-of-plane load `f` ([`Inertia`], apart, so that they are integrated
//! while `K` is factorized) over the free degrees of freedom (`w` at the vertices, `∂w/∂n` at the edges'
//! midpoints; those over the handle fixed). The plate's mass and a sealed
//! ball's are integrated over the triangles (Dunavant's rule), a rim's
//! ball along the rim's edges (Gauss–Legendre).
//!
//! # Units
//! mm, N, tonnes, MPa.

use super::loads::Loading;
use super::mesh::PlateMesh;
use super::mirror::Parity;
use super::morley::{at, MorleyTriangle, GAUSS3, TRIANGLE_RULE};
use super::system::{Assembly, ElementSlots, Kept, Pattern, SymmetricMatrix};
use crate::error::{Error, Result};
use heft_formats::Point;
use nalgebra::{SMatrix, SVector};

/// The assembled bending stiffness.
pub(crate) struct Bending {
    /// Per vertex, then per edge: the free degree of freedom, if free.
    pub dof: Vec<Option<usize>>,
    /// Free degrees of freedom.
    pub n: usize,
    /// Each triangle's element and its six degrees of freedom.
    pub elements: Vec<(MorleyTriangle, [Option<usize>; 6])>,
    /// Stiffness, N/mm.
    pub stiffness: SymmetricMatrix,
    /// The sparsity of the stiffness (the mass's too) and where each
    /// element's entries are stored.
    pattern: Pattern,
    slots: ElementSlots,
}

/// The inertia of the bending system under a swing: the consistent mass
/// and the out-of-plane load, on the stiffness's pattern.
pub(crate) struct Inertia {
    /// Consistent mass, t.
    pub mass: SymmetricMatrix,
    /// Load, N.
    pub load: Vec<f64>,
}

impl Bending {
    /// The stiffness of `mesh` held as `loading` holds it: flexural
    /// rigidity `rigidity` (N·mm), Poisson's ratio `nu`; the unknowns in
    /// the order of the vertices, then of the edges (eliminated in
    /// [`Bending::order`]'s).
    ///
    /// On a half (`loading.on_axis`) both the deflection on the axis and
    /// the slope across it are unknowns: each parity keeps one of them
    /// ([`Restriction`]).
    pub fn assemble(mesh: &PlateMesh, loading: &Loading, rigidity: f64, nu: f64) -> Result<Self> {
        let nv = mesh.vertices.len();
        let mut n = 0usize;
        let mut dof: Vec<Option<usize>> = Vec::with_capacity(nv + mesh.edges.len());
        let mut post = |free: bool| {
            free.then(|| {
                n += 1;
                n - 1
            })
        };
        for v in 0..nv {
            dof.push(post(!loading.held[v]));
        }
        for &[a, b] in &mesh.edges {
            dof.push(post(!(loading.held[a] && loading.held[b])));
        }
        let element_dofs: Vec<[Option<usize>; 6]> = (0..mesh.triangles.len())
            .map(|k| {
                let tri = mesh.triangles[k];
                let edges = mesh.triangle_edges[k];
                [
                    dof[tri[0]],
                    dof[tri[1]],
                    dof[tri[2]],
                    dof[nv + edges[0]],
                    dof[nv + edges[1]],
                    dof[nv + edges[2]],
                ]
            })
            .collect();
        let (pattern, slots) = Pattern::with_slots(n, &element_dofs);
        let mut k_asm = Assembly::new(&pattern);
        let mut elements = Vec::with_capacity(mesh.triangles.len());
        for (k, &dofs) in element_dofs.iter().enumerate() {
            let corners = mesh.corners(k);
            let edges = mesh.triangle_edges[k];
            let el = MorleyTriangle::new(corners, edges.map(|e| edge_normal(mesh, e))).ok_or_else(
                || Error::Internal(format!("structure: triangle {k} of the mesh is degenerate")),
            )?;
            let ke = el.stiffness(rigidity * loading.section(k).0, nu);
            k_asm.add_at(slots.of(k), |i, j| ke[(i, j)]);
            elements.push((el, dofs));
        }
        let stiffness = k_asm.finish();
        Ok(Self {
            dof,
            n,
            elements,
            stiffness,
            pattern,
            slots,
        })
    }

    /// The elimination order of the free degrees of freedom of `mesh`: the
    /// free vertices' `ranks` of [`super::ordering::vertex_ranks`], each
    /// free edge's slope right after the earlier of its two vertices.
    pub fn order(&self, mesh: &PlateMesh, ranks: &[Option<usize>]) -> Vec<usize> {
        super::ordering::by_key(&self.keys(mesh, ranks))
    }

    /// The sort key of each free degree of freedom in [`Bending::order`].
    pub fn keys(&self, mesh: &PlateMesh, ranks: &[Option<usize>]) -> Vec<(usize, u8)> {
        let nv = mesh.vertices.len();
        let mut keys = Vec::with_capacity(self.n);
        keys.extend(ranks.iter().flatten().map(|&r| (r, 0u8)));
        for (e, &[a, b]) in mesh.edges.iter().enumerate() {
            if self.dof[nv + e].is_some() {
                let earlier = match (ranks[a], ranks[b]) {
                    (Some(i), Some(j)) => i.min(j),
                    (Some(i), None) | (None, Some(i)) => i,
                    (None, None) => 0,
                };
                keys.push((earlier, 1u8));
            }
        }
        keys
    }

    /// The consistent mass and the load of `mesh` under `loading` at the
    /// acceleration out of the plane `acceleration(p)` (mm/s²).
    pub fn inertia(
        &self,
        mesh: &PlateMesh,
        loading: &Loading,
        acceleration: impl Fn(Point) -> f64,
    ) -> Inertia {
        let mut m_asm = Assembly::new(&self.pattern);
        let mut load = vec![0.0; self.n];
        for (k, (el, dofs)) in self.elements.iter().enumerate() {
            let corners = mesh.corners(k);
            let edges = mesh.triangle_edges[k];
            let (me, fe) = mass_and_load(el, k, &corners, &edges, loading, &acceleration);
            m_asm.add_at(self.slots.of(k), |i, j| me[(i, j)]);
            for i in 0..6 {
                if let Some(d) = dofs[i] {
                    load[d] += fe[i];
                }
            }
        }
        Inertia {
            mass: m_asm.finish(),
            load,
        }
    }

    /// The curvatures `(w_xx, w_yy, 2 w_xy)` of triangle `k` under the
    /// free degrees of freedom `w`, 1/mm.
    pub fn curvatures(&self, k: usize, w: &[f64]) -> SVector<f64, 3> {
        let (el, dofs) = &self.elements[k];
        let ue = SVector::<f64, 6>::from_fn(|i, _| dofs[i].map_or(0.0, |d| w[d]));
        el.curvatures() * ue
    }
}

/// The system of one parity of a mirror-symmetric plate's half
/// (`super::mirror`): the bending's free degrees of freedom but the
/// slopes across the axis (symmetric) or the deflections on it
/// (antisymmetric).
pub(crate) struct Restriction {
    /// Per free degree of freedom of the bending system (#free): its
    /// number in this one, if kept.
    pub keep: Vec<Option<usize>>,
    /// The entries of the bending system's matrices kept.
    kept: Kept,
}

impl Restriction {
    /// The restriction of `bending` on the half `mesh` (its vertices on
    /// the axis as `loading` has them) to `parity`.
    pub fn new(bending: &Bending, mesh: &PlateMesh, loading: &Loading, parity: Parity) -> Self {
        let nv = mesh.vertices.len();
        let mut dropped = vec![false; bending.n];
        for (v, p) in bending.dof[..nv].iter().enumerate() {
            if let Some(d) = *p {
                dropped[d] = parity == Parity::Antisymmetric && loading.on_axis(v);
            }
        }
        for (e, &[a, b]) in mesh.edges.iter().enumerate() {
            if let Some(d) = bending.dof[nv + e] {
                dropped[d] =
                    parity == Parity::Symmetric && loading.on_axis(a) && loading.on_axis(b);
            }
        }
        let mut n = 0;
        let keep = dropped
            .iter()
            .map(|&gone| {
                (!gone).then(|| {
                    n += 1;
                    n - 1
                })
            })
            .collect::<Vec<_>>();
        let kept = bending.pattern.restricted(&keep, n);
        Self { keep, kept }
    }

    /// The elimination order of the kept degrees of freedom from the
    /// bending system's sort `keys` ([`Bending::keys`]).
    pub fn order(&self, keys: &[(usize, u8)]) -> Vec<usize> {
        let kept: Vec<(usize, u8)> = keys
            .iter()
            .zip(&self.keep)
            .filter(|(_, k)| k.is_some())
            .map(|(key, _)| *key)
            .collect();
        super::ordering::by_key(&kept)
    }

    /// The kept entries of `v` (#free).
    pub fn vector(&self, v: &[f64]) -> Vec<f64> {
        v.iter()
            .zip(&self.keep)
            .filter(|(_, k)| k.is_some())
            .map(|(x, _)| *x)
            .collect()
    }

    /// `v` (#kept) on all the free degrees of freedom, zero where dropped.
    pub fn expand(&self, v: &[f64]) -> Vec<f64> {
        self.keep.iter().map(|k| k.map_or(0.0, |i| v[i])).collect()
    }

    /// The kept rows and columns of `m`, a matrix on the bending system's
    /// pattern (its stiffness or its mass).
    pub fn matrix(&self, m: &SymmetricMatrix) -> SymmetricMatrix {
        m.gather(&self.kept)
    }
}

/// The consistent mass (t) and the inertial load (N) of triangle `k`,
/// element `el`: its area's mass by Dunavant's rule and a rim ball's along
/// the rim's edges by Gauss–Legendre, each under `acceleration(p)`.
fn mass_and_load(
    el: &MorleyTriangle,
    k: usize,
    corners: &[Point; 3],
    edges: &[usize; 3],
    loading: &Loading,
    acceleration: &impl Fn(Point) -> f64,
) -> (SMatrix<f64, 6, 6>, SVector<f64, 6>) {
    let density = loading.area_density(k);
    let mut me = SMatrix::<f64, 6, 6>::zeros();
    let mut fe = SVector::<f64, 6>::zeros();
    for (l, w) in TRIANGLE_RULE {
        let p = at(corners, l);
        let phi = el.values(p);
        let wa = w * el.area_mm2 * density;
        me += phi * phi.transpose() * wa;
        fe += phi * (wa * acceleration(p));
    }
    for (kk, &e) in edges.iter().enumerate() {
        let Some(line) = loading.rim_density(e) else {
            continue;
        };
        let (a, b) = (corners[kk], corners[(kk + 1) % 3]);
        let len = (b[0] - a[0]).hypot(b[1] - a[1]);
        for (u, w) in GAUSS3 {
            let p = [a[0] + u * (b[0] - a[0]), a[1] + u * (b[1] - a[1])];
            let phi = el.values(p);
            let wl = w * len * line;
            me += phi * phi.transpose() * wl;
            fe += phi * (wl * acceleration(p));
        }
    }
    (me, fe)
}

/// The unit normal of edge `e` (`a → b`, `a < b`, turned clockwise).
fn edge_normal(mesh: &PlateMesh, e: usize) -> Point {
    let [a, b] = mesh.edges[e].map(|i| mesh.vertices[i]);
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let l = dx.hypot(dy);
    [dy / l, -dx / l]
}

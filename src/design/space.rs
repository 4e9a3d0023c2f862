//! Design spaces: how the controller's mass properties depend on the
//! optimization variables, with their exact Jacobian (the "analytic
//! derivatives" of Fujinawa et al. 2017, Sec. 5.5.2–5.5.3).
//!
//! - [`AffineSpace`]: `P(x) = P_0 + Σ_j x_j D_j` — weight placement (Sec. 5.5.2:
//!   mass properties are linear in the density ratios α) and the convex
//!   relaxation used for the reachable ranges.
//! - [`CarvingSpace`]: inner carving (Sec. 5.5.3): each pair's cells lose a
//!   centred square of side `c √β`, so mass and `M_y` are linear in `β` and the
//!   second moments carry the square's own `s⁴/12` term, quadratic in `β`.
//!
//! # Shapes
//! `jacobian`: [`JACOBIAN_ROWS`] rows (mass g, `I_x` g·mm², `I_y` g·mm², `M_y`
//! g·mm, `M_x` g·mm: [`MassProperties::as_array`]) × #variables.

use crate::geometry::{AreaMoments, Point};
use crate::mass::{MassProperties, JACOBIAN_ROWS};
use crate::material::Material;

/// A set of variables with box bounds and linear inequality rows, mapped to mass properties.
pub trait DesignSpace {
    /// Number of variables.
    fn len(&self) -> usize;
    /// Whether there are no variables.
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Lower bounds, one per variable.
    fn lower(&self) -> &[f64];
    /// Upper bounds, one per variable.
    fn upper(&self) -> &[f64];
    /// Extra rows `Σ a_j x_j ≤ b`, as `(sparse row, b)`.
    fn rows(&self) -> &[(Vec<(usize, f64)>, f64)];
    /// Mass properties at `x` and their Jacobian ([`JACOBIAN_ROWS`] × #variables).
    fn eval(&self, x: &[f64]) -> (MassProperties, [Vec<f64>; JACOBIAN_ROWS]);
    /// Whether the mass properties are affine in the variables (their
    /// Jacobian the same everywhere); default false.
    fn is_affine(&self) -> bool {
        false
    }
}

/// `P(x) = base + Σ_j x_j columns[j]`.
#[derive(Debug, Clone)]
pub struct AffineSpace {
    /// `P_0`.
    pub base: MassProperties,
    /// `D_j`, one per variable.
    pub columns: Vec<MassProperties>,
    /// Lower bounds.
    pub lower: Vec<f64>,
    /// Upper bounds.
    pub upper: Vec<f64>,
    /// Extra inequality rows.
    pub rows: Vec<(Vec<(usize, f64)>, f64)>,
}

impl AffineSpace {
    /// `x` scaled toward 0 (the base) just enough that the mass is within
    /// `max_mass_g`, when the base is within it: a start for a solver from a
    /// point that met the limit only to a solver's tolerance. Mass is affine
    /// in `x`, so the scale is exact.
    pub(crate) fn toward_base_within(&self, mut x: Vec<f64>, max_mass_g: f64) -> Vec<f64> {
        let base_g = self.base.mass_g;
        let mass_g = self.eval(&x).0.mass_g;
        if mass_g > max_mass_g && mass_g > base_g && base_g <= max_mass_g {
            let k = ((max_mass_g - base_g) / (mass_g - base_g)).clamp(0.0, 1.0) * (1.0 - 1e-12);
            x.iter_mut().for_each(|v| *v *= k);
        }
        x
    }
}

impl DesignSpace for AffineSpace {
    fn len(&self) -> usize {
        self.columns.len()
    }
    fn lower(&self) -> &[f64] {
        &self.lower
    }
    fn upper(&self) -> &[f64] {
        &self.upper
    }
    fn rows(&self) -> &[(Vec<(usize, f64)>, f64)] {
        &self.rows
    }
    fn eval(&self, x: &[f64]) -> (MassProperties, [Vec<f64>; JACOBIAN_ROWS]) {
        let p = self
            .columns
            .iter()
            .zip(x)
            .fold(self.base, |acc, (d, &xj)| acc + *d * xj);
        let jac = std::array::from_fn(|r| self.columns.iter().map(|d| d.as_array()[r]).collect());
        (p, jac)
    }
    fn is_affine(&self) -> bool {
        true
    }
}

/// Inner carving of the cells of each pair by a centred square of side `c √β`.
#[derive(Debug, Clone)]
pub struct CarvingSpace {
    /// Mass properties with nothing carved (plate, sockets and balls).
    pub base: MassProperties,
    /// Cell centres of each variable's pair.
    pub pairs: Vec<Vec<Point>>,
    /// Cell side `c`, mm.
    pub cell_size_mm: f64,
    /// The plate material.
    pub material: Material,
    /// Lower bounds of `β`.
    pub lower: Vec<f64>,
    /// Upper bounds of `β`.
    pub upper: Vec<f64>,
    /// Extra inequality rows (none for carving).
    pub rows: Vec<(Vec<(usize, f64)>, f64)>,
}

impl CarvingSpace {
    /// Area moments removed from one cell at carving ratio `beta`, and their
    /// derivative with respect to `beta`.
    pub fn carved(&self, center: Point, beta: f64) -> (AreaMoments, AreaMoments) {
        let c2 = self.cell_size_mm * self.cell_size_mm;
        let a = c2 * beta;
        let m = AreaMoments::square(center, a.max(0.0).sqrt());
        // A = c² β, S = A c, J = A (c_k² + A/12): dJ/dβ = c² (c_k² + A/6).
        let d = AreaMoments {
            area_mm2: c2,
            sx_mm3: c2 * center[0],
            sy_mm3: c2 * center[1],
            jxx_mm4: c2 * (center[0] * center[0] + a / 6.0),
            jyy_mm4: c2 * (center[1] * center[1] + a / 6.0),
            jxy_mm4: c2 * center[0] * center[1],
        };
        (m, d)
    }
}

impl DesignSpace for CarvingSpace {
    fn len(&self) -> usize {
        self.pairs.len()
    }
    fn lower(&self) -> &[f64] {
        &self.lower
    }
    fn upper(&self) -> &[f64] {
        &self.upper
    }
    fn rows(&self) -> &[(Vec<(usize, f64)>, f64)] {
        &self.rows
    }
    fn eval(&self, x: &[f64]) -> (MassProperties, [Vec<f64>; JACOBIAN_ROWS]) {
        let mut p = self.base;
        let mut jac: [Vec<f64>; JACOBIAN_ROWS] =
            std::array::from_fn(|_| Vec::with_capacity(x.len()));
        for (cells, &beta) in self.pairs.iter().zip(x) {
            let mut removed = AreaMoments::default();
            let mut d = AreaMoments::default();
            for &c in cells {
                let (m, dm) = self.carved(c, beta);
                removed = removed + m;
                d = d + dm;
            }
            p = p - MassProperties::plate(&removed, &self.material);
            let dp = MassProperties::plate(&d, &self.material).as_array();
            for r in 0..JACOBIAN_ROWS {
                jac[r].push(-dp[r]);
            }
        }
        (p, jac)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::Catalog;

    #[test]
    fn carving_jacobian_matches_finite_differences() {
        let material = Catalog::builtin().material("mdf-5.5").unwrap().clone();
        let space = CarvingSpace {
            base: MassProperties {
                mass_g: 100.0,
                ix_g_mm2: 3e6,
                iy_g_mm2: 4e5,
                my_g_mm: 1.2e4,
                mx_g_mm: 0.0,
                ixy_g_mm2: 0.0,
            },
            pairs: vec![
                vec![[-15.0, 55.0], [15.0, 55.0]],
                vec![[5.0, 205.0]],
                vec![[-85.0, 105.0], [85.0, 105.0]],
            ],
            cell_size_mm: 10.0,
            material,
            lower: vec![0.0; 3],
            upper: vec![0.81; 3],
            rows: vec![],
        };
        let x = [0.3, 0.05, 0.7];
        let (_, jac) = space.eval(&x);
        for j in 0..3 {
            let h = 1e-6;
            let (mut xp, mut xm) = (x, x);
            xp[j] += h;
            xm[j] -= h;
            let (pp, pm) = (space.eval(&xp).0.as_array(), space.eval(&xm).0.as_array());
            for r in 0..JACOBIAN_ROWS {
                let fd = (pp[r] - pm[r]) / (2.0 * h);
                assert!(
                    (fd - jac[r][j]).abs() <= 1e-6 * fd.abs().max(1.0),
                    "row {r} var {j}: fd {fd} vs {}",
                    jac[r][j]
                );
            }
        }
    }

    #[test]
    fn affine_jacobian_is_its_columns() {
        let d = MassProperties {
            mass_g: 1.0,
            ix_g_mm2: 2.0,
            iy_g_mm2: 3.0,
            my_g_mm: 4.0,
            mx_g_mm: 0.0,
            ixy_g_mm2: 0.0,
        };
        let s = AffineSpace {
            base: d,
            columns: vec![d * 2.0],
            lower: vec![0.0],
            upper: vec![1.0],
            rows: vec![],
        };
        let (p, jac) = s.eval(&[0.5]);
        assert_eq!(p, d * 2.0);
        assert_eq!(jac, [vec![2.0], vec![4.0], vec![6.0], vec![8.0], vec![0.0]]);
    }
}

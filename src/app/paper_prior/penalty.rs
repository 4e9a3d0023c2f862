//! The penalty method of the paper-consistent prior's derivation (see the
//! parent module): block coordinate descent on `D(θ) + μ Σ_i |A z_i + b −
//! t_i|²` over the model's scaled coefficients (a sign-constrained least
//! squares, by active sets) and the witnesses (an LP each, microlp), `μ`
//! raised until every witness meets its target.
//!
//! # Units
//! Features standardized (`(f − mean) / std`); sizes mm; masses g.

use super::{
    Fact, MAX_ALTERNATIONS, MAX_PENALTY_LEVELS, PENALTY_GROWTH, WITNESS_MASS_MM_PER_G,
    WITNESS_TOLERANCE_MM,
};
use crate::error::{Error, Result};
use crate::mass::MassProperties;
use crate::perception::linear::LinearOutput;
use nalgebra::{DMatrix, DVector};

/// Standardization of the features: `(f − mean) / std`, componentwise.
pub(super) struct Scale {
    pub(super) mean: [f64; 3],
    pub(super) std: [f64; 3],
}

impl Scale {
    fn of(points: &[[f64; 3]]) -> Self {
        let n = points.len().max(1) as f64;
        let mean: [f64; 3] = std::array::from_fn(|k| points.iter().map(|p| p[k]).sum::<f64>() / n);
        let std = std::array::from_fn(|k| {
            let v = points.iter().map(|p| (p[k] - mean[k]).powi(2)).sum::<f64>() / n;
            v.sqrt().max(1e-12)
        });
        Scale { mean, std }
    }
    fn apply(&self, f: [f64; 3]) -> [f64; 3] {
        std::array::from_fn(|k| (f[k] - self.mean[k]) / self.std[k])
    }
    /// A model in scaled coefficients `[c0, c1, c2, c3]` on raw features.
    pub(super) fn unscale(&self, c: &[f64; 4]) -> LinearOutput {
        let coef: [f64; 3] = std::array::from_fn(|k| c[k + 1] / self.std[k]);
        let intercept_mm = c[0] - (0..3).map(|k| coef[k] * self.mean[k]).sum::<f64>();
        LinearOutput { intercept_mm, coef }
    }
}

/// Required signs of `[I_x, I_y, M_y]` per output (`0`: free), fact 1.
const SIGNS: [[i8; 3]; 2] = [[1, -1, 1], [-1, 1, 0]];

/// Weighted least squares of one output in scaled features under its sign
/// constraints: each set of constrained coefficients held at zero is tried
/// (the active sets), the best solution that keeps every sign kept.
///
/// # Shapes
/// `rows`: `[1, z_ix, z_iy, z_my]` per row; `y`, `w`: one per row.
fn signed_lstsq(rows: &[[f64; 4]], y: &[f64], w: &[f64], signs: [i8; 3]) -> Result<[f64; 4]> {
    let constrained: Vec<usize> = (0..3).filter(|&k| signs[k] != 0).collect();
    let mut best: Option<([f64; 4], f64)> = None;
    for mask in 0..(1usize << constrained.len()) {
        let zero: Vec<usize> = (0..constrained.len())
            .filter(|b| mask & (1 << b) != 0)
            .map(|b| constrained[b] + 1)
            .collect();
        let free: Vec<usize> = (0..4).filter(|j| !zero.contains(j)).collect();
        let x = DMatrix::from_fn(rows.len(), free.len(), |i, j| {
            w[i].sqrt() * rows[i][free[j]]
        });
        let b = DVector::from_fn(rows.len(), |i, _| w[i].sqrt() * y[i]);
        let Ok(sol) = crate::perception::fit::lstsq(&x, &b) else {
            continue;
        };
        let mut c = [0.0; 4];
        for (j, &f) in free.iter().enumerate() {
            c[f] = sol[j];
        }
        if (0..3).any(|k| f64::from(signs[k]) * c[k + 1] < 0.0) {
            continue;
        }
        let r: f64 = rows
            .iter()
            .zip(y)
            .zip(w)
            .map(|((row, &yi), &wi)| {
                wi * (row.iter().zip(&c).map(|(a, b)| a * b).sum::<f64>() - yi).powi(2)
            })
            .sum();
        if best.is_none_or(|(_, rb)| r < rb) {
            best = Some((c, r));
        }
    }
    best.map(|(c, _)| c)
        .ok_or_else(|| Error::Internal("no least-squares solution keeps the signs".into()))
}

/// The lightest point of the hull of `points` (scaled features) nearest the
/// target under the model `c` (scaled coefficients per output), in L1; as the
/// hull's weights.
fn witness(
    points: &[[f64; 3]],
    mass_g: &[f64],
    c: &[[f64; 4]; 2],
    t: [f64; 2],
) -> Result<Vec<f64>> {
    let k = points.len();
    let solved = std::panic::catch_unwind(|| {
        let mut lp = microlp::Problem::new(microlp::OptimizationDirection::Minimize);
        let lam: Vec<microlp::Variable> = (0..k)
            .map(|i| lp.add_var(WITNESS_MASS_MM_PER_G * mass_g[i], (0.0, 1.0)))
            .collect();
        lp.add_constraint(
            lam.iter().map(|&v| (v, 1.0)).collect::<Vec<_>>(),
            microlp::ComparisonOp::Eq,
            1.0,
        );
        for (o, co) in c.iter().enumerate() {
            let (rp, rn) = (
                lp.add_var(1.0, (0.0, f64::INFINITY)),
                lp.add_var(1.0, (0.0, f64::INFINITY)),
            );
            let mut row: Vec<(microlp::Variable, f64)> = (0..k)
                .map(|i| {
                    (
                        lam[i],
                        co[1] * points[i][0] + co[2] * points[i][1] + co[3] * points[i][2],
                    )
                })
                .collect();
            row.push((rp, -1.0));
            row.push((rn, 1.0));
            lp.add_constraint(row, microlp::ComparisonOp::Eq, t[o] - co[0]);
        }
        match lp.solve() {
            Ok(microlp::SolveOutcome::Solution(s)) => Some(
                lam.iter()
                    .map(|&v| s.var_value(v).max(0.0))
                    .collect::<Vec<f64>>(),
            ),
            _ => None,
        }
    });
    solved.ok().flatten().ok_or_else(|| {
        Error::Internal("the witness LP of the paper-consistent prior failed".into())
    })
}

fn dot4(c: &[f64; 4], z: [f64; 3]) -> f64 {
    c[0] + c[1] * z[0] + c[2] * z[1] + c[3] * z[2]
}

/// The derivation's problem in scaled features: the norm over the kit and
/// the facts' spaces.
pub(super) struct Problem<'a> {
    facts: &'a [Fact],
    pub(super) scale: Scale,
    /// Per space, its feature vertices scaled: `#vertices × 3`.
    scaled: Vec<Vec<[f64; 3]>>,
    /// Per space, its vertices' masses, g.
    masses: Vec<Vec<f64>>,
    /// The space of each fact.
    space_of: Vec<usize>,
    /// The kit's design rows `[1, z]`, scaled: `#kit × 4`.
    ref_rows: Vec<[f64; 4]>,
    /// What the true-size prior perceives the kit as, `(length, width)` mm.
    reference_size: Vec<[f64; 2]>,
}

/// Scaled coefficients, the witnesses and how many steps they took.
pub(super) struct Solved {
    pub(super) c: [[f64; 4]; 2],
    pub(super) wit: Vec<[f64; 3]>,
    pub(super) wit_mass: Vec<f64>,
    pub(super) levels: usize,
    pub(super) alternations: usize,
}

impl<'a> Problem<'a> {
    pub(super) fn new(
        facts: &'a [Fact],
        spaces: &[Vec<MassProperties>],
        space_of: Vec<usize>,
        reference: &[[f64; 3]],
        reference_size: Vec<[f64; 2]>,
    ) -> Self {
        let all: Vec<[f64; 3]> = spaces
            .iter()
            .flat_map(|v| v.iter().map(|p| p.features()))
            .chain(reference.iter().copied())
            .collect();
        let scale = Scale::of(&all);
        let scaled = spaces
            .iter()
            .map(|v| v.iter().map(|p| scale.apply(p.features())).collect())
            .collect();
        let masses = spaces
            .iter()
            .map(|v| v.iter().map(|p| p.mass_g).collect())
            .collect();
        let ref_rows = reference
            .iter()
            .map(|&f| {
                let z = scale.apply(f);
                [1.0, z[0], z[1], z[2]]
            })
            .collect();
        Problem {
            facts,
            scale,
            scaled,
            masses,
            space_of,
            ref_rows,
            reference_size,
        }
    }

    /// The norm at scaled coefficients `c`: mean squared difference to the
    /// true-size prior over the kit, mm².
    pub(super) fn norm(&self, c: &[[f64; 4]; 2]) -> f64 {
        let n_ref = self.ref_rows.len() as f64;
        self.ref_rows
            .iter()
            .zip(&self.reference_size)
            .map(|(r, s)| {
                let z = [r[1], r[2], r[3]];
                (dot4(&c[0], z) - s[0]).powi(2) + (dot4(&c[1], z) - s[1]).powi(2)
            })
            .sum::<f64>()
            / n_ref
    }

    /// The signed least squares of the norm with the first `wit.len()`
    /// facts' witnesses weighted `mu`; with none, the model of the norm
    /// alone.
    fn fit(&self, wit: &[[f64; 3]], mu: f64) -> Result<[[f64; 4]; 2]> {
        let n_ref = self.ref_rows.len() as f64;
        let mut rows = self.ref_rows.clone();
        let mut w = vec![1.0 / n_ref; self.ref_rows.len()];
        rows.extend(wit.iter().map(|z| [1.0, z[0], z[1], z[2]]));
        w.extend(std::iter::repeat_n(mu, wit.len()));
        let mut out = [[0.0; 4]; 2];
        for o in 0..2 {
            let y: Vec<f64> = self
                .reference_size
                .iter()
                .map(|s| s[o])
                .chain(
                    self.facts
                        .iter()
                        .take(wit.len())
                        .map(|f| [f.target.length_mm, f.target.width_mm][o]),
                )
                .collect();
            out[o] = signed_lstsq(&rows, &y, &w, SIGNS[o])?;
        }
        Ok(out)
    }

    /// The penalty method: alternate the witnesses (each fact's cheapest
    /// point of its space at the model) and the fit, raising the penalty
    /// until every witness meets its target.
    pub(super) fn solve(&self) -> Result<Solved> {
        let facts = self.facts;
        let mut s = Solved {
            c: self.fit(&[], 0.0)?,
            wit: vec![[0.0; 3]; facts.len()],
            wit_mass: vec![0.0; facts.len()],
            levels: 0,
            alternations: 0,
        };
        let mut mu = 1.0;
        loop {
            s.levels += 1;
            self.alternate(&mut s, mu)?;
            let worst = facts
                .iter()
                .zip(&s.wit)
                .map(|(f, &z)| {
                    (dot4(&s.c[0], z) - f.target.length_mm).abs()
                        + (dot4(&s.c[1], z) - f.target.width_mm).abs()
                })
                .fold(0.0, f64::max);
            if worst <= WITNESS_TOLERANCE_MM {
                return Ok(s);
            }
            if s.levels >= MAX_PENALTY_LEVELS {
                return Err(Error::Internal(format!(
                    "the paper-consistent prior: a witness stays {worst:.3} mm from its target after {} penalty levels",
                    s.levels
                )));
            }
            mu *= PENALTY_GROWTH;
        }
    }

    /// One penalty level: witnesses and fit alternated until the penalized
    /// objective settles.
    fn alternate(&self, s: &mut Solved, mu: f64) -> Result<()> {
        let mut last = f64::INFINITY;
        for _ in 0..MAX_ALTERNATIONS {
            s.alternations += 1;
            for (i, fact) in self.facts.iter().enumerate() {
                let sp = self.space_of[i];
                let t = [fact.target.length_mm, fact.target.width_mm];
                let lam = witness(&self.scaled[sp], &self.masses[sp], &s.c, t)?;
                s.wit[i] = std::array::from_fn(|k| {
                    lam.iter()
                        .zip(&self.scaled[sp])
                        .map(|(l, p)| l * p[k])
                        .sum()
                });
                s.wit_mass[i] = lam.iter().zip(&self.masses[sp]).map(|(l, m)| l * m).sum();
            }
            s.c = self.fit(&s.wit, mu)?;
            let pen: f64 = self
                .facts
                .iter()
                .zip(&s.wit)
                .map(|(f, &z)| {
                    (dot4(&s.c[0], z) - f.target.length_mm).powi(2)
                        + (dot4(&s.c[1], z) - f.target.width_mm).powi(2)
                })
                .sum();
            let j = self.norm(&s.c) + mu * pen;
            if (last - j).abs() <= 1e-10 * j.max(1.0) {
                return Ok(());
            }
            last = j;
        }
        Ok(())
    }
}

//! The design cost, Fujinawa et al. 2017, Sec. 5.3–5.5, Eq. 3–7:
//! `E = w_S (E_L + E_W) + w_m m` with `E_L = (f_L − L_target)²`,
//! `E_W = (f_W − W_target)²`, `E_m = m`.
//!
//! For the reachable-range searches the same machinery minimizes a linear
//! function of the prediction instead (`±f_L` or `±f_W`), so the objective is
//! written in general as `Σ_i s_i (f_i − t_i)² + Σ_i l_i f_i + w_m m`.
//!
//! # Units
//! `E_L`, `E_W` in mm²; `w_S` in 1/mm², `w_m` in 1/g, so `E` is a pure number.

use crate::error::Result;
use crate::mass::MassProperties;
use crate::outline::ShapeSize;
use crate::perception::{Model, Perceived};
use serde::{Deserialize, Serialize};

/// Default shape weight `w_S`, 1/mm².
pub const DEFAULT_W_SHAPE: f64 = 1.0;
/// Default mass weight `w_m`, 1/g: small enough that a reachable target comes
/// out well within 1 mm (a gram is worth √0.02 ≈ 0.14 mm of error at most),
/// large enough that among the designs that feel right the lightest wins.
pub const DEFAULT_W_MASS: f64 = 0.02;

/// What the optimizer minimizes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Objective {
    /// Targets `t = (L, W)`, mm.
    pub target: [f64; 2],
    /// Squared-error weights `s = (s_L, s_W)`, 1/mm².
    pub squared: [f64; 2],
    /// Linear weights `l = (l_L, l_W)`, 1/mm.
    pub linear: [f64; 2],
    /// Mass weight `w_m`, 1/g.
    pub w_mass: f64,
}

impl Objective {
    /// The paper's Eq. 7 for a target.
    pub fn design(target: ShapeSize, w_shape: f64, w_mass: f64) -> Self {
        Objective {
            target: [target.length_mm, target.width_mm],
            squared: [w_shape; 2],
            linear: [0.0; 2],
            w_mass,
        }
    }

    /// Minimize `sign · f_output` (0 = length, 1 = width), nothing else.
    #[cfg(test)]
    pub(crate) fn extreme(output: usize, sign: f64) -> Self {
        let mut d = [0.0; 2];
        d[output] = -sign;
        Self::toward(d)
    }

    /// Maximize `d · f` (minimize `−d · f`), nothing else.
    pub(crate) fn toward(d: [f64; 2]) -> Self {
        Objective {
            target: [0.0; 2],
            squared: [0.0; 2],
            linear: [-d[0], -d[1]],
            w_mass: 0.0,
        }
    }

    /// The cost of a prediction `f` with mass `mass_g`.
    pub fn value(&self, f: [f64; 2], mass_g: f64) -> f64 {
        (0..2)
            .map(|i| self.squared[i] * (f[i] - self.target[i]).powi(2) + self.linear[i] * f[i])
            .sum::<f64>()
            + self.w_mass * mass_g
    }
}

/// The cost terms of a design, as reported and written to `design.json`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CostTerms {
    /// `E_L = (L − L_target)²`, mm².
    pub e_length_mm2: f64,
    /// `E_W = (W − W_target)²`, mm².
    pub e_width_mm2: f64,
    /// `E_m = m`, g.
    pub e_mass_g: f64,
    /// `E = w_S (E_L + E_W) + w_m E_m`.
    pub total: f64,
    /// Predicted perceived length, mm.
    pub length_mm: f64,
    /// Predicted perceived width, mm.
    pub width_mm: f64,
}

impl CostTerms {
    /// Evaluates the design cost of mass properties `p`.
    pub(crate) fn evaluate(
        model: &Model,
        p: &MassProperties,
        target: ShapeSize,
        w_shape: f64,
        w_mass: f64,
    ) -> Result<(Self, Perceived)> {
        let f = model.predict(p.features())?;
        let e_l = (f.length_mm - target.length_mm).powi(2);
        let e_w = (f.width_mm - target.width_mm).powi(2);
        Ok((
            CostTerms {
                e_length_mm2: e_l,
                e_width_mm2: e_w,
                e_mass_g: p.mass_g,
                total: w_shape * (e_l + e_w) + w_mass * p.mass_g,
                length_mm: f.length_mm,
                width_mm: f.width_mm,
            },
            f,
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn design_objective_is_eq_7() {
        let o = Objective::design(
            ShapeSize {
                length_mm: 300.0,
                width_mm: 160.0,
            },
            2.0,
            0.5,
        );
        // 2 ((310-300)² + (150-160)²) + 0.5 · 100
        assert_eq!(o.value([310.0, 150.0], 100.0), 2.0 * 200.0 + 50.0);
        assert_eq!(
            Objective::extreme(1, -1.0).value([310.0, 150.0], 100.0),
            -150.0
        );
    }
}

//! The design cost, Fujinawa et al. 2017, Sec. 5.3–5.5, Eq. 3–7:
//! `E = w_S (E_L + E_W) + w_m m` with `E_L = (f_L − L_target)²`,
//! `E_W = (f_W − W_target)²`, `E_m = m`; for an asymmetric target the
//! lateral offset of the centre of mass joins the shape term,
//! `w_S (E_L + E_W + E_O)` with `E_O = (f_O − O_target)²`
//! ([`crate::perception::offset`]).
//!
//! For the reachable-range searches the same machinery minimizes a linear
//! function of the prediction instead (`±f_L` or `±f_W`), so the objective is
//! written in general as `Σ_i s_i (f_i − t_i)² + Σ_i l_i f_i + w_m m`.
//!
//! # Units
//! `E_L`, `E_W`, `E_O` in mm²; `w_S` in 1/mm², `w_m` in 1/g, so `E` is a
//! pure number.

use crate::error::Result;
use crate::mass::{MassProperties, JACOBIAN_ROWS};
use crate::outline::ShapeSize;
use crate::perception::{Model, Perceived};
use serde::{Deserialize, Serialize};

/// The outputs of a prediction the cost weighs: perceived length, width
/// and lateral offset, in that order.
pub const OUTPUTS: usize = 3;
/// The index of the lateral offset among the [`OUTPUTS`].
pub const OFFSET: usize = 2;

/// Default shape weight `w_S`, 1/mm².
pub const DEFAULT_W_SHAPE: f64 = 1.0;
/// Default mass weight `w_m`, 1/g: small enough that a reachable target comes
/// out well within 1 mm (a gram is worth √0.02 ≈ 0.14 mm of error at most),
/// large enough that among the designs that feel right the lightest wins.
pub const DEFAULT_W_MASS: f64 = 0.02;

/// What the optimizer minimizes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Objective {
    /// Targets `t = (L, W, O)`, mm.
    pub target: [f64; OUTPUTS],
    /// Squared-error weights `s = (s_L, s_W, s_O)`, 1/mm².
    pub squared: [f64; OUTPUTS],
    /// Linear weights `l = (l_L, l_W, l_O)`, 1/mm.
    pub linear: [f64; OUTPUTS],
    /// Mass weight `w_m`, 1/g.
    pub w_mass: f64,
}

impl Objective {
    /// The paper's Eq. 7 for a target, with the offset term when the
    /// target has a lateral offset `offset_mm` (an asymmetric design).
    pub fn design(target: ShapeSize, offset_mm: Option<f64>, w_shape: f64, w_mass: f64) -> Self {
        Objective {
            target: [target.length_mm, target.width_mm, offset_mm.unwrap_or(0.0)],
            squared: [
                w_shape,
                w_shape,
                if offset_mm.is_some() { w_shape } else { 0.0 },
            ],
            linear: [0.0; OUTPUTS],
            w_mass,
        }
    }

    /// Whether the lateral offset is weighed at all.
    pub fn weighs_offset(&self) -> bool {
        self.squared[OFFSET] != 0.0 || self.linear[OFFSET] != 0.0
    }

    /// The outputs the objective may weigh: length and width always, the
    /// offset when it is weighed.
    pub(crate) fn outputs(&self) -> std::ops::Range<usize> {
        0..if self.weighs_offset() { OUTPUTS } else { 2 }
    }

    /// Minimize `sign · f_output` (0 = length, 1 = width), nothing else.
    #[cfg(test)]
    pub(crate) fn extreme(output: usize, sign: f64) -> Self {
        let mut d = [0.0; 2];
        d[output] = -sign;
        Self::toward(d)
    }

    /// Maximize `d · f` (minimize `−d · f`) over length and width, nothing else.
    pub(crate) fn toward(d: [f64; 2]) -> Self {
        Self::toward_all([d[0], d[1], 0.0])
    }

    /// Maximize `d · f` (minimize `−d · f`) over the outputs, nothing else.
    pub(crate) fn toward_all(d: [f64; OUTPUTS]) -> Self {
        Objective {
            target: [0.0; OUTPUTS],
            squared: [0.0; OUTPUTS],
            linear: d.map(|v| -v),
            w_mass: 0.0,
        }
    }

    /// The cost of a prediction `f` with mass `mass_g`.
    pub fn value(&self, f: [f64; OUTPUTS], mass_g: f64) -> f64 {
        (0..OUTPUTS)
            .map(|i| self.squared[i] * (f[i] - self.target[i]).powi(2) + self.linear[i] * f[i])
            .sum::<f64>()
            + self.w_mass * mass_g
    }
}

/// The outputs of a model at mass properties `p` and their gradients with
/// respect to the Jacobian rows `[mass, I_x, I_y, M_y, M_x]`: length, width
/// and, when `with_offset`, the lateral offset (else 0 with no gradient).
/// An offset asked of a model without one is heft's bug
/// ([`Model::required_offset`]).
///
/// # Shapes
/// `values`: [`OUTPUTS`]; `gradient`: [`OUTPUTS`] × [`JACOBIAN_ROWS`].
pub(crate) fn predict_outputs(
    model: &Model,
    p: &MassProperties,
    with_offset: bool,
) -> Result<([f64; OUTPUTS], [[f64; JACOBIAN_ROWS]; OUTPUTS])> {
    let f: Perceived = model.predict(p.features())?;
    let mut values = [f.length_mm, f.width_mm, 0.0];
    let row = |g: [f64; 3]| [0.0, g[0], g[1], g[2], 0.0];
    let mut gradient = [row(f.d_length), row(f.d_width), [0.0; JACOBIAN_ROWS]];
    if with_offset {
        let o = model.required_offset(p)?;
        values[OFFSET] = o.offset_mm;
        let [ix, iy, my, mx] = o.gradient;
        gradient[OFFSET] = [0.0, ix, iy, my, mx];
    }
    Ok((values, gradient))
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
    /// `E_O = (O − O_target)²`, mm², for an asymmetric target.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub e_offset_mm2: Option<f64>,
    /// Predicted perceived lateral offset of the centre of mass, mm, for an
    /// asymmetric target.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub offset_mm: Option<f64>,
}

impl CostTerms {
    /// Evaluates the design cost of mass properties `p` for `target` and,
    /// for an asymmetric target, its lateral offset `offset_mm`.
    pub(crate) fn evaluate(
        model: &Model,
        p: &MassProperties,
        target: ShapeSize,
        offset_mm: Option<f64>,
        w_shape: f64,
        w_mass: f64,
    ) -> Result<(Self, Perceived)> {
        let f = model.predict(p.features())?;
        let e_l = (f.length_mm - target.length_mm).powi(2);
        let e_w = (f.width_mm - target.width_mm).powi(2);
        let offset = match offset_mm {
            Some(t) => {
                let o = model.required_offset(p)?.offset_mm;
                Some((o, (o - t).powi(2)))
            }
            None => None,
        };
        let e_o = offset.map(|(_, e)| e);
        Ok((
            CostTerms {
                e_length_mm2: e_l,
                e_width_mm2: e_w,
                e_mass_g: p.mass_g,
                total: w_shape * (e_l + e_w + e_o.unwrap_or(0.0)) + w_mass * p.mass_g,
                length_mm: f.length_mm,
                width_mm: f.width_mm,
                e_offset_mm2: e_o,
                offset_mm: offset.map(|(o, _)| o),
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
        let size = ShapeSize {
            length_mm: 300.0,
            width_mm: 160.0,
        };
        let o = Objective::design(size, None, 2.0, 0.5);
        // 2 ((310-300)² + (150-160)²) + 0.5 · 100; no offset weighed.
        assert_eq!(o.value([310.0, 150.0, 7.0], 100.0), 2.0 * 200.0 + 50.0);
        assert!(!o.weighs_offset());
        assert_eq!(
            Objective::extreme(1, -1.0).value([310.0, 150.0, 7.0], 100.0),
            -150.0
        );
        // With an offset target of 25 mm: + 2 (7 − 25)².
        let a = Objective::design(size, Some(25.0), 2.0, 0.5);
        assert!(a.weighs_offset());
        assert_eq!(a.outputs(), 0..3);
        assert_eq!(
            a.value([310.0, 150.0, 7.0], 100.0),
            2.0 * (200.0 + 18.0 * 18.0) + 50.0
        );
    }
}

//! Power-law (log-linear) shape perception model, after the dynamic-touch
//! literature (Turvey 1996; Pagano et al. 1993; Kingma et al. 2004):
//! `ln L = c0 + a ln I_x + b ln I_y + c ln M_y`, likewise `W`.
//!
//! # Parameters (JSON)
//! `{"length": {"ln_intercept", "ix_exponent", "iy_exponent", "my_exponent"},
//! "width": {…}}`; `exp(ln_intercept)` is in mm for features in g·mm², g·mm², g·mm.
//!
//! Defined for `I_x, I_y, M_y > 0` (a plate extending from the handle toward `+y`).

use super::{check_finite, number, Family, Perceived, PerceptionModel};
use crate::error::{Error, Result};

/// Registry entry.
pub const FAMILY: Family = Family {
    name: "power",
    summary: "log-linear: ln L = c0 + a ln Ix + b ln Iy + c ln My (dynamic-touch power laws)",
    load: |v| Ok(Box::new(Power::from_json(v)?)),
};

/// Exponents of one output.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PowerOutput {
    /// `c0`, natural log of mm.
    pub ln_intercept: f64,
    /// Exponents of `[I_x, I_y, M_y]`.
    pub exponents: [f64; 3],
}

impl PowerOutput {
    fn from_json(v: &serde_json::Value, path: &str) -> std::result::Result<Self, String> {
        Self::read(
            v.get(path).ok_or_else(|| format!("{path} is missing"))?,
            path,
        )
    }

    /// Reads the output's fields from `o`, whose path errors name.
    pub(crate) fn read(o: &serde_json::Value, path: &str) -> std::result::Result<Self, String> {
        Ok(PowerOutput {
            ln_intercept: number(o, path, "ln_intercept")?,
            exponents: [
                number(o, path, "ix_exponent")?,
                number(o, path, "iy_exponent")?,
                number(o, path, "my_exponent")?,
            ],
        })
    }

    pub(crate) fn to_json(self) -> serde_json::Value {
        serde_json::json!({
            "ln_intercept": self.ln_intercept,
            "ix_exponent": self.exponents[0],
            "iy_exponent": self.exponents[1],
            "my_exponent": self.exponents[2],
        })
    }

    /// Value and gradient: `∂v/∂f_k = v · e_k / f_k`.
    pub(crate) fn eval(&self, f: [f64; 3]) -> (f64, [f64; 3]) {
        let ln = self.ln_intercept
            + self
                .exponents
                .iter()
                .zip(f)
                .map(|(e, x)| e * x.ln())
                .sum::<f64>();
        let v = ln.exp();
        (v, [0, 1, 2].map(|k| v * self.exponents[k] / f[k]))
    }
}

/// The power-law model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Power {
    /// Perceived length.
    pub length: PowerOutput,
    /// Perceived width.
    pub width: PowerOutput,
}

impl Power {
    /// Reads the `parameters` object.
    pub fn from_json(v: &serde_json::Value) -> std::result::Result<Self, String> {
        Ok(Power {
            length: PowerOutput::from_json(v, "length")?,
            width: PowerOutput::from_json(v, "width")?,
        })
    }
}

impl PerceptionModel for Power {
    fn family(&self) -> &'static str {
        "power"
    }

    fn predict(&self, f: [f64; 3]) -> Result<Perceived> {
        check_finite("power", f)?;
        if f.iter().any(|&x| x <= 0.0) {
            return Err(Error::ModelDomain {
                model: "power".into(),
                message: format!(
                    "needs I_x, I_y, M_y > 0, got I_x = {:.4e} g·mm², I_y = {:.4e} g·mm², M_y = {:.4e} g·mm \
                     (the plate must extend from the handle toward +y)",
                    f[0], f[1], f[2]
                ),
            });
        }
        let (l, dl) = self.length.eval(f);
        let (w, dw) = self.width.eval(f);
        Ok(Perceived {
            length_mm: l,
            width_mm: w,
            d_length: dl,
            d_width: dw,
        })
    }

    fn parameters(&self) -> serde_json::Value {
        serde_json::json!({"length": self.length.to_json(), "width": self.width.to_json()})
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gradient_matches_finite_differences() {
        let m = Power {
            length: PowerOutput {
                ln_intercept: 0.3,
                exponents: [1.0 / 3.0, -0.14, 0.08],
            },
            width: PowerOutput {
                ln_intercept: -0.2,
                exponents: [-0.1, 1.0 / 3.0, 0.05],
            },
        };
        crate::perception::tests::check_gradient(&m, [4e6, 6e5, 1.5e4]);
        assert_eq!(Power::from_json(&m.parameters()).unwrap(), m);
    }

    #[test]
    fn non_positive_static_moment_is_a_domain_error() {
        let m = Power {
            length: PowerOutput {
                ln_intercept: 0.0,
                exponents: [0.3, 0.0, 0.1],
            },
            width: PowerOutput {
                ln_intercept: 0.0,
                exponents: [0.0, 0.3, 0.0],
            },
        };
        assert!(matches!(
            m.predict([1e6, 1e5, -3.0]),
            Err(Error::ModelDomain { .. })
        ));
    }
}

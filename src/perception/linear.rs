//! Linear shape perception model, the paper's choice (Fujinawa et al. 2017,
//! Sec. 4.2, "LR"): `L = a0 + a1 I_x + a2 I_y + a3 M_y`, likewise `W`.
//!
//! # Parameters (JSON)
//! `{"length": {"intercept_mm", "ix_mm_per_g_mm2", "iy_mm_per_g_mm2",
//! "my_mm_per_g_mm"}, "width": {…same…}}`.

use super::{check_finite, number, Family, Perceived, PerceptionModel};
use crate::error::Result;

/// Registry entry.
pub const FAMILY: Family = Family {
    name: "linear",
    summary: "intercept plus one coefficient per feature, for each output (the paper's LR)",
    load: |v| Ok(Box::new(Linear::from_json(v)?)),
};

/// Coefficients of one output.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearOutput {
    /// Intercept, mm.
    pub intercept_mm: f64,
    /// Coefficients of `[I_x, I_y, M_y]`, mm per feature unit.
    pub coef: [f64; 3],
}

impl LinearOutput {
    fn from_json(v: &serde_json::Value, path: &str) -> std::result::Result<Self, String> {
        Self::read(
            v.get(path).ok_or_else(|| format!("{path} is missing"))?,
            path,
        )
    }

    /// Reads the output's fields from `o`, whose path errors name.
    pub(crate) fn read(o: &serde_json::Value, path: &str) -> std::result::Result<Self, String> {
        Ok(LinearOutput {
            intercept_mm: number(o, path, "intercept_mm")?,
            coef: [
                number(o, path, "ix_mm_per_g_mm2")?,
                number(o, path, "iy_mm_per_g_mm2")?,
                number(o, path, "my_mm_per_g_mm")?,
            ],
        })
    }

    pub(crate) fn to_json(self) -> serde_json::Value {
        serde_json::json!({
            "intercept_mm": self.intercept_mm,
            "ix_mm_per_g_mm2": self.coef[0],
            "iy_mm_per_g_mm2": self.coef[1],
            "my_mm_per_g_mm": self.coef[2],
        })
    }

    pub(crate) fn eval(&self, f: [f64; 3]) -> f64 {
        self.intercept_mm + self.coef.iter().zip(f).map(|(c, x)| c * x).sum::<f64>()
    }
}

/// The linear model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Linear {
    /// Perceived length.
    pub length: LinearOutput,
    /// Perceived width.
    pub width: LinearOutput,
}

impl Linear {
    /// Reads the `parameters` object.
    pub fn from_json(v: &serde_json::Value) -> std::result::Result<Self, String> {
        Ok(Linear {
            length: LinearOutput::from_json(v, "length")?,
            width: LinearOutput::from_json(v, "width")?,
        })
    }
}

impl PerceptionModel for Linear {
    fn family(&self) -> &'static str {
        "linear"
    }

    fn is_affine(&self) -> bool {
        true
    }

    fn predict(&self, f: [f64; 3]) -> Result<Perceived> {
        check_finite("linear", f)?;
        Ok(Perceived {
            length_mm: self.length.eval(f),
            width_mm: self.width.eval(f),
            d_length: self.length.coef,
            d_width: self.width.coef,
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
    fn round_trip_and_gradient() {
        let m = Linear {
            length: LinearOutput {
                intercept_mm: 100.0,
                coef: [5e-5, -1e-4, 2e-3],
            },
            width: LinearOutput {
                intercept_mm: 50.0,
                coef: [-1e-5, 4e-4, 1e-3],
            },
        };
        let back = Linear::from_json(&m.parameters()).unwrap();
        assert_eq!(back, m);
        let p = m.predict([2e6, 3e5, 1e4]).unwrap();
        assert!((p.length_mm - (100.0 + 100.0 - 30.0 + 20.0)).abs() < 1e-9);
        crate::perception::tests::check_gradient(&m, [2e6, 3e5, 1e4]);
        assert!(Linear::from_json(&serde_json::json!({"length": {}}))
            .unwrap_err()
            .contains("length.intercept_mm"));
    }
}

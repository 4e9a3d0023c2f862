//! Quadratic shape perception model (Fujinawa et al. 2017, Sec. 4.2, "QR"):
//! every term up to degree 2 in the standardized features `z`,
//! `L = c · [1, z_ix, z_iy, z_my, z_ix², z_iy², z_my², z_ix z_iy, z_ix z_my, z_iy z_my]`,
//! likewise `W`.
//!
//! # Parameters (JSON)
//! `{"standardization": {"mean": [3], "std": [3]}, "terms": [10 names],
//! "length": {"coefficients_mm": [10]}, "width": {"coefficients_mm": [10]}}`.

use super::standardize::Standardizer;
use super::{check_finite, Family, Perceived, PerceptionModel};
use crate::error::Result;

/// Registry entry.
pub const FAMILY: Family = Family {
    name: "quadratic",
    summary: "all terms up to degree 2 in the standardized features (the paper's QR)",
    load: |v| Ok(Box::new(Quadratic::from_json(v)?)),
};

/// Names of the 10 terms, in coefficient order.
pub const TERMS: [&str; 10] = [
    "1",
    "z_ix",
    "z_iy",
    "z_my",
    "z_ix^2",
    "z_iy^2",
    "z_my^2",
    "z_ix*z_iy",
    "z_ix*z_my",
    "z_iy*z_my",
];

/// The 10 terms at standardized features `z`.
pub fn terms(z: [f64; 3]) -> [f64; 10] {
    [
        1.0,
        z[0],
        z[1],
        z[2],
        z[0] * z[0],
        z[1] * z[1],
        z[2] * z[2],
        z[0] * z[1],
        z[0] * z[2],
        z[1] * z[2],
    ]
}

/// `∂terms/∂z_k`, 10 × 3.
fn term_gradients(z: [f64; 3]) -> [[f64; 3]; 10] {
    [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
        [2.0 * z[0], 0.0, 0.0],
        [0.0, 2.0 * z[1], 0.0],
        [0.0, 0.0, 2.0 * z[2]],
        [z[1], z[0], 0.0],
        [z[2], 0.0, z[0]],
        [0.0, z[2], z[1]],
    ]
}

/// The quadratic model.
#[derive(Debug, Clone, PartialEq)]
pub struct Quadratic {
    /// Feature standardization.
    pub standardization: Standardizer,
    /// Coefficients of `L`, mm.
    pub length: [f64; 10],
    /// Coefficients of `W`, mm.
    pub width: [f64; 10],
}

impl Quadratic {
    /// Reads the `parameters` object.
    pub fn from_json(v: &serde_json::Value) -> std::result::Result<Self, String> {
        let standardization = Standardizer::from_json(v)?;
        Ok(Quadratic {
            standardization,
            length: coefficients(v, "length")?,
            width: coefficients(v, "width")?,
        })
    }

    fn eval(&self, c: &[f64; 10], f: [f64; 3]) -> (f64, [f64; 3]) {
        eval(&self.standardization, c, f)
    }
}

/// Reads the ten `coefficients_mm` of output `out` (`""`: of `v` itself).
pub(crate) fn coefficients(
    v: &serde_json::Value,
    out: &str,
) -> std::result::Result<[f64; 10], String> {
    let (o, path) = if out.is_empty() {
        (Some(v), "coefficients_mm".to_string())
    } else {
        (v.get(out), format!("{out}.coefficients_mm"))
    };
    let a = o
        .and_then(|o| o.get("coefficients_mm"))
        .and_then(|a| a.as_array())
        .ok_or(format!("{path} is missing (10 numbers expected)"))?;
    if a.len() != 10 {
        return Err(format!("{path} has {} numbers, 10 expected", a.len()));
    }
    let mut c = [0.0; 10];
    for (k, x) in a.iter().enumerate() {
        c[k] = x
            .as_f64()
            .filter(|v| v.is_finite())
            .ok_or(format!("{path}[{k}] is not a finite number"))?;
    }
    Ok(c)
}

/// One output `Σ c_j t_j(z)` at raw features `f` and its gradient with
/// respect to them (mm per feature unit).
pub(crate) fn eval(s: &Standardizer, c: &[f64; 10], f: [f64; 3]) -> (f64, [f64; 3]) {
    let z = s.apply(f);
    let t = terms(z);
    let g = term_gradients(z);
    let v = c.iter().zip(t).map(|(a, b)| a * b).sum();
    let d = [0, 1, 2].map(|k| c.iter().zip(&g).map(|(a, gk)| a * gk[k]).sum::<f64>() / s.std[k]);
    (v, d)
}

impl PerceptionModel for Quadratic {
    fn family(&self) -> &'static str {
        "quadratic"
    }
    fn predict(&self, f: [f64; 3]) -> Result<Perceived> {
        check_finite("quadratic", f)?;
        let (l, dl) = self.eval(&self.length, f);
        let (w, dw) = self.eval(&self.width, f);
        Ok(Perceived {
            length_mm: l,
            width_mm: w,
            d_length: dl,
            d_width: dw,
        })
    }
    fn parameters(&self) -> serde_json::Value {
        serde_json::json!({
            "standardization": self.standardization.to_json(),
            "terms": TERMS,
            "length": {"coefficients_mm": self.length},
            "width": {"coefficients_mm": self.width},
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gradient_and_round_trip() {
        let m = Quadratic {
            standardization: Standardizer {
                mean: [3e6, 4e5, 1.5e4],
                std: [1e6, 1e5, 4e3],
            },
            length: [300.0, 40.0, -10.0, 15.0, 2.0, -1.0, 0.5, 3.0, -2.0, 1.0],
            width: [150.0, -5.0, 30.0, 8.0, 1.0, 2.0, -0.5, 0.3, 0.2, -1.5],
        };
        crate::perception::tests::check_gradient(&m, [3.5e6, 3.2e5, 1.7e4]);
        assert_eq!(Quadratic::from_json(&m.parameters()).unwrap(), m);
    }
}

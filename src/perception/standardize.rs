//! Feature standardization stored inside model files, so a model JSON
//! stands alone: `z_k = (x_k − mean_k) / std_k` (population standard
//! deviation, as numpy's default `ddof = 0`).

/// Means and standard deviations of the three features.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Standardizer {
    /// Means of `[I_x, I_y, M_y]`.
    pub mean: [f64; 3],
    /// Standard deviations (never 0: a constant feature gets 1).
    pub std: [f64; 3],
}

impl Standardizer {
    /// Fitted to feature rows.
    pub fn fit(x: &[[f64; 3]]) -> Self {
        let n = x.len().max(1) as f64;
        let mean = [0, 1, 2].map(|k| x.iter().map(|r| r[k]).sum::<f64>() / n);
        let std = [0, 1, 2].map(|k| {
            let v = x.iter().map(|r| (r[k] - mean[k]).powi(2)).sum::<f64>() / n;
            if v > 0.0 {
                v.sqrt()
            } else {
                1.0
            }
        });
        Standardizer { mean, std }
    }

    /// Standardized features.
    pub fn apply(&self, x: [f64; 3]) -> [f64; 3] {
        [0, 1, 2].map(|k| (x[k] - self.mean[k]) / self.std[k])
    }

    /// The JSON object `{"mean": […], "std": […]}`.
    pub fn to_json(self) -> serde_json::Value {
        serde_json::json!({"mean": self.mean, "std": self.std})
    }

    /// Reads `v["standardization"]`.
    pub fn from_json(v: &serde_json::Value) -> Result<Self, String> {
        let s = v
            .get("standardization")
            .ok_or("standardization is missing")?;
        let arr = |key: &str| -> Result<[f64; 3], String> {
            let a = s.get(key).and_then(|a| a.as_array()).ok_or(format!(
                "standardization.{key} is missing (3 numbers expected)"
            ))?;
            if a.len() != 3 {
                return Err(format!(
                    "standardization.{key} has {} numbers, 3 expected",
                    a.len()
                ));
            }
            let mut out = [0.0; 3];
            for (k, x) in a.iter().enumerate() {
                out[k] = x
                    .as_f64()
                    .filter(|v| v.is_finite())
                    .ok_or(format!("standardization.{key}[{k}] is not a finite number"))?;
            }
            Ok(out)
        };
        let (mean, std) = (arr("mean")?, arr("std")?);
        if std.iter().any(|&v| v <= 0.0) {
            return Err("standardization.std must be positive".into());
        }
        Ok(Standardizer { mean, std })
    }
}

//! Gaussian-process regression shape perception model (Rasmussen & Williams
//! 2006, Ch. 2 and 5; Fujinawa et al. 2017, Sec. 4.2, "GPR"): per output, a
//! zero-mean GP on standardized features `z` and standardized responses, with
//! an anisotropic squared-exponential kernel plus noise,
//! `k(z, z') = σ_f² exp(−½ Σ_k (z_k − z'_k)² / ℓ_k²) + σ_n² δ`.
//!
//! Hyperparameters `θ = (ln σ_f², ln ℓ_1..3, ln σ_n²)` maximize the log
//! marginal likelihood (Eq. 5.8) with its gradient (Eq. 5.9) by L-BFGS
//! (argmin; unconstrained in log space) from a few starts. Trials of one
//! controller share its features, so the likelihood is computed exactly on
//! the `m` distinct inputs: the group means `ȳ_i` with noise `σ_n²/n_i`, plus
//! the within-group term `−(N−m)/2 ln 2πσ_n² − ½ Σ ln n_i − S_w / 2σ_n²` —
//! the same value as on all `N` trials, at `m³` instead of `N³`.
//!
//! # Parameters (JSON)
//! `{"standardization": {"mean", "std"}, "kernel": "...", "length": {"y_mean_mm",
//! "y_std_mm", "log_signal_variance", "log_length_scales": [3],
//! "log_noise_variance", "inputs": [[z, z, z], …], "alpha": […],
//! "log_marginal_likelihood"}, "width": {…}}`; `alpha = K⁻¹ ȳ` on the inputs.

use super::standardize::Standardizer;
use super::{check_finite, Family, Perceived, PerceptionModel};
use crate::error::{Error, Result};
use argmin::core::{CostFunction, Executor, Gradient};
use argmin::solver::linesearch::MoreThuenteLineSearch;
use argmin::solver::quasinewton::LBFGS;
use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

/// Registry entry.
pub const FAMILY: Family = Family {
    name: "gpr",
    summary:
        "Gaussian process, anisotropic squared-exponential kernel plus noise (the paper's GPR)",
    load: |v| Ok(Box::new(Gpr::from_json(v)?)),
};

/// Jitter added to the kernel diagonal.
const JITTER: f64 = 1e-10;
/// Largest |θ| the optimizer may visit.
const THETA_LIMIT: f64 = 25.0;
/// Default L-BFGS iterations per start.
pub const DEFAULT_MAX_ITERS: u64 = 200;

/// One output's GP.
#[derive(Debug, Clone, PartialEq)]
pub struct GprOutput {
    /// Mean of the responses, mm.
    pub y_mean_mm: f64,
    /// Standard deviation of the responses, mm.
    pub y_std_mm: f64,
    /// `θ = (ln σ_f², ln ℓ_1, ln ℓ_2, ln ℓ_3, ln σ_n²)`.
    pub theta: [f64; 5],
    /// Distinct standardized inputs.
    pub inputs: Vec<[f64; 3]>,
    /// `K⁻¹ ȳ` on the inputs.
    pub alpha: Vec<f64>,
    /// Log marginal likelihood at `theta` (standardized responses).
    pub log_marginal_likelihood: f64,
}

/// One output's record in the parameters JSON, as written and read.
#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct OutputRecord {
    y_mean_mm: f64,
    y_std_mm: f64,
    log_signal_variance: f64,
    log_length_scales: [f64; 3],
    log_noise_variance: f64,
    inputs: Vec<[f64; 3]>,
    alpha: Vec<f64>,
    /// `null` when it was not computed.
    #[serde(default)]
    log_marginal_likelihood: Option<f64>,
}

impl GprOutput {
    fn from_json(v: &serde_json::Value, out: &str) -> std::result::Result<Self, String> {
        let o = v.get(out).ok_or(format!("{out} is missing"))?;
        let r = OutputRecord::deserialize(o).map_err(|e| format!("{out}: {e}"))?;
        let finite = |k: &str, x: &[f64]| {
            if x.iter().all(|v| v.is_finite()) {
                Ok(())
            } else {
                Err(format!("{out}.{k} holds a non-finite number"))
            }
        };
        finite("y_mean_mm", &[r.y_mean_mm])?;
        finite("log_signal_variance", &[r.log_signal_variance])?;
        finite("log_length_scales", &r.log_length_scales)?;
        finite("log_noise_variance", &[r.log_noise_variance])?;
        finite("inputs", r.inputs.as_flattened())?;
        finite("alpha", &r.alpha)?;
        if !(r.y_std_mm.is_finite() && r.y_std_mm > 0.0) {
            return Err(format!("{out}.y_std_mm must be positive"));
        }
        if r.alpha.len() != r.inputs.len() {
            return Err(format!(
                "{out}.alpha has {} numbers for {} inputs",
                r.alpha.len(),
                r.inputs.len()
            ));
        }
        let [l1, l2, l3] = r.log_length_scales;
        Ok(GprOutput {
            y_mean_mm: r.y_mean_mm,
            y_std_mm: r.y_std_mm,
            theta: [r.log_signal_variance, l1, l2, l3, r.log_noise_variance],
            inputs: r.inputs,
            alpha: r.alpha,
            log_marginal_likelihood: r.log_marginal_likelihood.unwrap_or(f64::NAN),
        })
    }

    fn to_json(&self) -> serde_json::Value {
        let record = OutputRecord {
            y_mean_mm: self.y_mean_mm,
            y_std_mm: self.y_std_mm,
            log_signal_variance: self.theta[0],
            log_length_scales: [self.theta[1], self.theta[2], self.theta[3]],
            log_noise_variance: self.theta[4],
            inputs: self.inputs.clone(),
            alpha: self.alpha.clone(),
            log_marginal_likelihood: Some(self.log_marginal_likelihood).filter(|v| v.is_finite()),
        };
        serde_json::to_value(record).unwrap_or(serde_json::Value::Null)
    }

    /// Prediction and gradient with respect to the standardized features.
    fn eval(&self, z: [f64; 3]) -> (f64, [f64; 3]) {
        let sf2 = self.theta[0].exp();
        let ell2 = [1, 2, 3].map(|k| (2.0 * self.theta[k]).exp());
        let (mut mean, mut grad) = (0.0, [0.0; 3]);
        for (zi, a) in self.inputs.iter().zip(&self.alpha) {
            let d = [0, 1, 2].map(|k| z[k] - zi[k]);
            let kv = sf2 * (-0.5 * (0..3).map(|k| d[k] * d[k] / ell2[k]).sum::<f64>()).exp();
            mean += kv * a;
            for k in 0..3 {
                grad[k] -= a * kv * d[k] / ell2[k];
            }
        }
        (
            self.y_mean_mm + self.y_std_mm * mean,
            grad.map(|g| self.y_std_mm * g),
        )
    }
}

/// The GPR model.
#[derive(Debug, Clone, PartialEq)]
pub struct Gpr {
    /// Feature standardization.
    pub standardization: Standardizer,
    /// Perceived length.
    pub length: GprOutput,
    /// Perceived width.
    pub width: GprOutput,
}

impl Gpr {
    /// Reads the `parameters` object.
    pub fn from_json(v: &serde_json::Value) -> std::result::Result<Self, String> {
        Ok(Gpr {
            standardization: Standardizer::from_json(v)?,
            length: GprOutput::from_json(v, "length")?,
            width: GprOutput::from_json(v, "width")?,
        })
    }
}

impl PerceptionModel for Gpr {
    fn family(&self) -> &'static str {
        "gpr"
    }
    fn predict(&self, f: [f64; 3]) -> Result<Perceived> {
        check_finite("gpr", f)?;
        let z = self.standardization.apply(f);
        let (l, dlz) = self.length.eval(z);
        let (w, dwz) = self.width.eval(z);
        let s = self.standardization.std;
        Ok(Perceived {
            length_mm: l,
            width_mm: w,
            d_length: [0, 1, 2].map(|k| dlz[k] / s[k]),
            d_width: [0, 1, 2].map(|k| dwz[k] / s[k]),
        })
    }
    fn parameters(&self) -> serde_json::Value {
        serde_json::json!({
            "standardization": self.standardization.to_json(),
            "kernel": "signal_variance * exp(-0.5 * sum_k (z_k - z'_k)^2 / length_scale_k^2) + noise_variance * delta",
            "length": self.length.to_json(),
            "width": self.width.to_json(),
        })
    }
}

/// Responses grouped by distinct input: the sufficient statistics of the likelihood.
#[derive(Debug, Clone, PartialEq)]
pub struct Grouped {
    /// Distinct standardized inputs.
    pub z: Vec<[f64; 3]>,
    /// Mean standardized response per input.
    pub ybar: Vec<f64>,
    /// Trials per input.
    pub n: Vec<usize>,
    /// Within-group sum of squares of the standardized responses.
    pub ss_within: f64,
    /// Trials in all.
    pub total: usize,
}

impl Grouped {
    /// Groups standardized `(z, y)` pairs by identical `z` (groups in order
    /// of first appearance; linear in the number of pairs).
    pub fn new(z: &[[f64; 3]], y: &[f64]) -> Self {
        let mut keys: Vec<[f64; 3]> = Vec::new();
        let mut sums: Vec<(f64, f64, usize)> = Vec::new();
        let mut index: std::collections::HashMap<[u64; 3], usize> =
            std::collections::HashMap::new();
        // `+ 0.0` makes −0 and +0 one key, as `==` would.
        let group: Vec<usize> = z
            .iter()
            .map(|zi| {
                *index
                    .entry(zi.map(|v| (v + 0.0).to_bits()))
                    .or_insert_with(|| {
                        keys.push(*zi);
                        sums.push((0.0, 0.0, 0));
                        keys.len() - 1
                    })
            })
            .collect();
        for (&at, &yi) in group.iter().zip(y) {
            sums[at].0 += yi;
            sums[at].2 += 1;
        }
        let ybar: Vec<f64> = sums.iter().map(|s| s.0 / s.2 as f64).collect();
        for (&at, &yi) in group.iter().zip(y) {
            sums[at].1 += (yi - ybar[at]).powi(2);
        }
        Grouped {
            ss_within: sums.iter().map(|s| s.1).sum(),
            n: sums.iter().map(|s| s.2).collect(),
            z: keys,
            ybar,
            total: y.len(),
        }
    }
}

/// Log marginal likelihood of `g` at `θ` and its gradient.
pub(crate) fn log_marginal_likelihood(g: &Grouped, theta: &[f64; 5]) -> Option<(f64, [f64; 5])> {
    let m = g.z.len();
    let sf2 = theta[0].exp();
    let ell2 = [1, 2, 3].map(|k| (2.0 * theta[k]).exp());
    let sn2 = theta[4].exp();
    let mut kf = DMatrix::<f64>::zeros(m, m);
    let mut dist: Vec<[f64; 3]> = vec![[0.0; 3]; m * m];
    for i in 0..m {
        for j in 0..m {
            let d = [0, 1, 2].map(|k| (g.z[i][k] - g.z[j][k]).powi(2));
            dist[i * m + j] = d;
            kf[(i, j)] = sf2 * (-0.5 * (0..3).map(|k| d[k] / ell2[k]).sum::<f64>()).exp();
        }
    }
    let mut k = kf.clone();
    for i in 0..m {
        k[(i, i)] += sn2 / g.n[i] as f64 + JITTER;
    }
    let chol = k.cholesky()?;
    let y = DVector::from_column_slice(&g.ybar);
    let alpha = chol.solve(&y);
    let log_det: f64 = 2.0 * (0..m).map(|i| chol.l_dirty()[(i, i)].ln()).sum::<f64>();
    let two_pi = std::f64::consts::TAU;
    let extra = g.total - m;
    let mut lml = -0.5 * y.dot(&alpha) - 0.5 * log_det - 0.5 * m as f64 * two_pi.ln();
    lml += -0.5 * extra as f64 * (two_pi * sn2).ln()
        - 0.5 * g.n.iter().map(|&n| (n as f64).ln()).sum::<f64>()
        - g.ss_within / (2.0 * sn2);
    let kinv = chol.inverse();
    let mut grad = [0.0; 5];
    for i in 0..m {
        for j in 0..m {
            let w = alpha[i] * alpha[j] - kinv[(i, j)];
            let kv = kf[(i, j)];
            grad[0] += 0.5 * w * kv;
            for d in 0..3 {
                grad[1 + d] += 0.5 * w * kv * dist[i * m + j][d] / ell2[d];
            }
        }
        grad[4] += 0.5 * (alpha[i] * alpha[i] - kinv[(i, i)]) * sn2 / g.n[i] as f64;
    }
    grad[4] += -0.5 * extra as f64 + g.ss_within / (2.0 * sn2);
    lml.is_finite().then_some((lml, grad))
}

struct NegLml<'a>(&'a Grouped);

impl CostFunction for NegLml<'_> {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, p: &Vec<f64>) -> std::result::Result<f64, argmin::core::Error> {
        let t: [f64; 5] = p.as_slice().try_into()?;
        if t.iter().any(|v| v.abs() > THETA_LIMIT) {
            return Ok(1e300);
        }
        Ok(log_marginal_likelihood(self.0, &t)
            .map(|(l, _)| -l)
            .unwrap_or(1e300))
    }
}

impl Gradient for NegLml<'_> {
    type Param = Vec<f64>;
    type Gradient = Vec<f64>;
    fn gradient(&self, p: &Vec<f64>) -> std::result::Result<Vec<f64>, argmin::core::Error> {
        let t: [f64; 5] = p.as_slice().try_into()?;
        Ok(log_marginal_likelihood(self.0, &t)
            .map(|(_, g)| g.map(|v| -v).to_vec())
            .unwrap_or(vec![0.0; 5]))
    }
}

/// Starts of the hyperparameter search: `(ln σ_f², ln ℓ, ln σ_n²)`.
const STARTS: [(f64, f64, f64); 4] = [
    (0.0, 0.0, -2.3),
    (0.0, 0.7, -0.7),
    (0.0, -0.7, -4.6),
    (-1.0, 1.5, -1.6),
];

/// Fits one output: hyperparameters by L-BFGS from `STARTS`, then `α`.
pub(crate) fn fit_output(z: &[[f64; 3]], y_mm: &[f64], max_iters: u64) -> Result<GprOutput> {
    let n = y_mm.len() as f64;
    let y_mean_mm = y_mm.iter().sum::<f64>() / n;
    let var = y_mm.iter().map(|v| (v - y_mean_mm).powi(2)).sum::<f64>() / n;
    let y_std_mm = if var > 0.0 { var.sqrt() } else { 1.0 };
    let ys: Vec<f64> = y_mm.iter().map(|v| (v - y_mean_mm) / y_std_mm).collect();
    let g = Grouped::new(z, &ys);
    let mut best: Option<([f64; 5], f64)> = None;
    let mut failures = Vec::new();
    for (sf, ell, sn) in STARTS {
        let init = vec![sf, ell, ell, ell, sn];
        let solver = LBFGS::new(MoreThuenteLineSearch::new(), 7);
        match Executor::new(NegLml(&g), solver)
            .configure(|s| s.param(init).max_iters(max_iters))
            .run()
        {
            Ok(res) => {
                let st = res.state();
                if let Some(p) = st.best_param.as_ref() {
                    if let Some((t, (l, _))) = <[f64; 5]>::try_from(p.as_slice())
                        .ok()
                        .and_then(|t| Some((t, log_marginal_likelihood(&g, &t)?)))
                    {
                        if best.is_none_or(|b| l > b.1) {
                            best = Some((t, l));
                        }
                    }
                }
            }
            Err(e) => failures.push(e.to_string()),
        }
    }
    let (theta, lml) = best.ok_or_else(|| Error::Solver {
        stage: "GPR hyperparameters".into(),
        iterations: usize::try_from(max_iters).unwrap_or(usize::MAX),
        cost: f64::NAN,
        reason: format!("no start converged: {}", failures.join("; ")),
    })?;
    let alpha = alpha(&g, &theta)
        .ok_or_else(|| Error::Internal("GPR kernel not positive definite at the optimum".into()))?;
    Ok(GprOutput {
        y_mean_mm,
        y_std_mm,
        theta,
        inputs: g.z.clone(),
        alpha,
        log_marginal_likelihood: lml,
    })
}

fn alpha(g: &Grouped, theta: &[f64; 5]) -> Option<Vec<f64>> {
    let m = g.z.len();
    let sf2 = theta[0].exp();
    let ell2 = [1, 2, 3].map(|k| (2.0 * theta[k]).exp());
    let k = DMatrix::from_fn(m, m, |i, j| {
        let kv = sf2
            * (-0.5
                * (0..3)
                    .map(|d| (g.z[i][d] - g.z[j][d]).powi(2) / ell2[d])
                    .sum::<f64>())
            .exp();
        if i == j {
            kv + theta[4].exp() / g.n[i] as f64 + JITTER
        } else {
            kv
        }
    });
    Some(
        k.cholesky()?
            .solve(&DVector::from_column_slice(&g.ybar))
            .as_slice()
            .to_vec(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn data() -> (Vec<[f64; 3]>, Vec<f64>) {
        // 6 inputs, 3 repetitions each, with a smooth function plus fixed "noise".
        let mut z = Vec::new();
        let mut y = Vec::new();
        let noise = [0.1, -0.05, 0.02];
        for i in 0..6 {
            let zi = [
                i as f64 * 0.4 - 1.0,
                (i as f64 * 0.7).sin(),
                0.3 * i as f64 - 0.5,
            ];
            for e in noise {
                z.push(zi);
                y.push(zi[0].sin() + 0.5 * zi[1] + e);
            }
        }
        (z, y)
    }

    /// The grouped likelihood equals the one on all trials.
    #[test]
    fn grouped_likelihood_is_the_full_likelihood() {
        let (z, y) = data();
        let theta = [0.3, -0.2, 0.1, 0.4, -2.0];
        let grouped = log_marginal_likelihood(&Grouped::new(&z, &y), &theta)
            .unwrap()
            .0;
        let n = y.len();
        let (sf2, sn2) = (theta[0].exp(), theta[4].exp());
        let ell2 = [1, 2, 3].map(|k| (2.0 * theta[k]).exp());
        let k = DMatrix::from_fn(n, n, |i, j| {
            let kv = sf2
                * (-0.5
                    * (0..3)
                        .map(|d| (z[i][d] - z[j][d]).powi(2) / ell2[d])
                        .sum::<f64>())
                .exp();
            if i == j {
                kv + sn2 + JITTER
            } else {
                kv
            }
        });
        let yv = DVector::from_column_slice(&y);
        let chol = k.cholesky().unwrap();
        let full = -0.5 * yv.dot(&chol.solve(&yv))
            - (0..n).map(|i| chol.l_dirty()[(i, i)].ln()).sum::<f64>()
            - 0.5 * n as f64 * std::f64::consts::TAU.ln();
        assert!(
            (grouped - full).abs() < 1e-8 * full.abs(),
            "{grouped} vs {full}"
        );
    }

    #[test]
    fn likelihood_gradient_matches_finite_differences() {
        let (z, y) = data();
        let g = Grouped::new(&z, &y);
        let theta = [0.3, -0.2, 0.1, 0.4, -2.0];
        let (_, grad) = log_marginal_likelihood(&g, &theta).unwrap();
        for j in 0..5 {
            let h = 1e-6;
            let (mut tp, mut tm) = (theta, theta);
            tp[j] += h;
            tm[j] -= h;
            let fd = (log_marginal_likelihood(&g, &tp).unwrap().0
                - log_marginal_likelihood(&g, &tm).unwrap().0)
                / (2.0 * h);
            assert!(
                (fd - grad[j]).abs() < 1e-5 * fd.abs().max(1.0),
                "θ{j}: fd {fd} vs {}",
                grad[j]
            );
        }
    }

    #[test]
    fn prediction_gradient_matches_finite_differences() {
        let (z, y) = data();
        let out = fit_output(&z, &y, 100).unwrap();
        let m = Gpr {
            standardization: Standardizer {
                mean: [0.0; 3],
                std: [1.0; 3],
            },
            length: out.clone(),
            width: out,
        };
        crate::perception::tests::check_gradient(&m, [0.35, 0.5, 0.2]);
        assert_eq!(Gpr::from_json(&m.parameters()).unwrap(), m);
    }
}

//! Fitting shape perception models to perceptual data and judging them by
//! leave-one-controller-out cross-validation (Fujinawa et al. 2017, Sec. 4.2,
//! Table 1): every trial of the held-out controller is left out together.
//!
//! Linear, quadratic and power fits are ordinary least squares (Cholesky on
//! the normal equations, `lstsq`) on standardized columns — raw `I_x` is ~10⁶ g·mm² and `M_y` ~10⁴ g·mm — and
//! the linear and power coefficients are mapped back to raw features; GPR is
//! `gpr::fit_output`.
//!
//! # Units
//! Errors in mm.

use super::data::Dataset;
use super::gpr::{self, Gpr};
use super::linear::{Linear, LinearOutput};
use super::power::{Power, PowerOutput};
use super::quadratic::{self, Quadratic};
use super::standardize::Standardizer;
use super::{FeatureUnits, ModelFile, PerceptionModel, MODEL_FORMAT, MODEL_VERSION};
use crate::error::{Error, Result};
use nalgebra::{DMatrix, DVector};
use serde::Serialize;

/// Fits features (`#trials × 3`) to responses (`#trials × [L, W]`, mm).
pub type FitFn = fn(&[[f64; 3]], &[[f64; 2]]) -> Result<Box<dyn PerceptionModel>>;

/// A family that can be fitted.
pub struct Fitter {
    /// Family name (as in model files).
    pub name: &'static str,
    /// Fewest distinct controllers the fit needs.
    pub min_controllers: usize,
    /// Fits features `x` to responses `y = [L, W]` (mm).
    pub fit: FitFn,
}

/// The fitters, in the order of the comparison table.
pub const FITTERS: &[Fitter] = &[
    Fitter {
        name: "linear",
        min_controllers: 4,
        fit: |x, y| Ok(Box::new(fit_linear(x, y)?)),
    },
    Fitter {
        name: "quadratic",
        min_controllers: 10,
        fit: |x, y| Ok(Box::new(fit_quadratic(x, y)?)),
    },
    Fitter {
        name: "power",
        min_controllers: 4,
        fit: |x, y| Ok(Box::new(fit_power(x, y)?)),
    },
    Fitter {
        name: "gpr",
        min_controllers: 3,
        fit: |x, y| Ok(Box::new(fit_gpr(x, y)?)),
    },
];

/// The fitter of a family.
pub fn fitter(name: &str) -> Result<&'static Fitter> {
    FITTERS
        .iter()
        .find(|f| f.name == name)
        .ok_or_else(|| Error::UnknownName {
            kind: "family",
            name: name.into(),
            known: FITTERS
                .iter()
                .map(|f| f.name)
                .collect::<Vec<_>>()
                .join(", "),
        })
}

/// Least squares through the normal equations of the (standardized, so
/// well-conditioned) columns, solved by Cholesky; a rank-deficient design is
/// a user error (too few distinct controllers for the family).
pub(crate) fn lstsq(x: &DMatrix<f64>, y: &DVector<f64>) -> Result<DVector<f64>> {
    let xt = x.transpose();
    let chol = (&xt * x).cholesky().ok_or_else(|| {
        Error::invalid("data", "the controllers' features do not determine the model (too few distinct controllers, or collinear features)")
    })?;
    Ok(chol.solve(&(&xt * y)))
}

/// Least squares of both outputs on the rows `design(z)`.
fn fit_rows<const P: usize>(rows: &[[f64; P]], y: &[[f64; 2]]) -> Result<[Vec<f64>; 2]> {
    let x = DMatrix::from_fn(rows.len(), P, |i, j| rows[i][j]);
    let mut out: [Vec<f64>; 2] = Default::default();
    for k in 0..2 {
        let b = lstsq(&x, &DVector::from_fn(y.len(), |i, _| y[i][k]))?;
        out[k] = b.as_slice().to_vec();
    }
    Ok(out)
}

/// Linear least squares, coefficients on raw features.
pub(crate) fn fit_linear(x: &[[f64; 3]], y: &[[f64; 2]]) -> Result<Linear> {
    let s = Standardizer::fit(x);
    let rows: Vec<[f64; 4]> = x
        .iter()
        .map(|r| {
            let z = s.apply(*r);
            [1.0, z[0], z[1], z[2]]
        })
        .collect();
    let [bl, bw] = fit_rows(&rows, y)?;
    let raw = |b: &[f64]| LinearOutput {
        intercept_mm: b[0] - (0..3).map(|k| b[k + 1] * s.mean[k] / s.std[k]).sum::<f64>(),
        coef: [0, 1, 2].map(|k| b[k + 1] / s.std[k]),
    };
    Ok(Linear {
        length: raw(&bl),
        width: raw(&bw),
    })
}

/// Quadratic least squares on standardized features.
pub(crate) fn fit_quadratic(x: &[[f64; 3]], y: &[[f64; 2]]) -> Result<Quadratic> {
    let s = Standardizer::fit(x);
    let rows: Vec<[f64; 10]> = x.iter().map(|r| quadratic::terms(s.apply(*r))).collect();
    let [bl, bw] = fit_rows(&rows, y)?;
    let arr = |b: Vec<f64>| {
        <[f64; 10]>::try_from(b).map_err(|b| {
            Error::Internal(format!("quadratic fit: {} coefficients, not 10", b.len()))
        })
    };
    Ok(Quadratic {
        standardization: s,
        length: arr(bl)?,
        width: arr(bw)?,
    })
}

/// Log-linear least squares: `ln y = c0 + Σ a_k ln x_k`.
pub(crate) fn fit_power(x: &[[f64; 3]], y: &[[f64; 2]]) -> Result<Power> {
    if let Some(r) = x.iter().find(|r| r.iter().any(|&v| v <= 0.0)) {
        return Err(Error::invalid(
            "family",
            format!("needs positive I_x, I_y and M_y; a controller has {r:?}"),
        ));
    }
    let lx: Vec<[f64; 3]> = x.iter().map(|r| r.map(f64::ln)).collect();
    let ly: Vec<[f64; 2]> = y.iter().map(|r| r.map(f64::ln)).collect();
    let s = Standardizer::fit(&lx);
    let rows: Vec<[f64; 4]> = lx
        .iter()
        .map(|r| {
            let z = s.apply(*r);
            [1.0, z[0], z[1], z[2]]
        })
        .collect();
    let [bl, bw] = fit_rows(&rows, &ly)?;
    let raw = |b: &[f64]| PowerOutput {
        ln_intercept: b[0] - (0..3).map(|k| b[k + 1] * s.mean[k] / s.std[k]).sum::<f64>(),
        exponents: [0, 1, 2].map(|k| b[k + 1] / s.std[k]),
    };
    Ok(Power {
        length: raw(&bl),
        width: raw(&bw),
    })
}

/// GPR with hyperparameters by maximum marginal likelihood.
pub(crate) fn fit_gpr(x: &[[f64; 3]], y: &[[f64; 2]]) -> Result<Gpr> {
    let s = Standardizer::fit(x);
    let z: Vec<[f64; 3]> = x.iter().map(|r| s.apply(*r)).collect();
    let out = |k: usize| {
        gpr::fit_output(
            &z,
            &y.iter().map(|r| r[k]).collect::<Vec<_>>(),
            gpr::DEFAULT_MAX_ITERS,
        )
    };
    Ok(Gpr {
        standardization: s,
        length: out(0)?,
        width: out(1)?,
    })
}

/// Cross-validated errors of a family.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CvErrors {
    /// Family.
    pub family: &'static str,
    /// Root mean square error of the length, mm.
    pub loo_rmse_length_mm: f64,
    /// Root mean square error of the width, mm.
    pub loo_rmse_width_mm: f64,
    /// Mean absolute error of the length, mm.
    pub loo_mae_length_mm: f64,
    /// Mean absolute error of the width, mm.
    pub loo_mae_width_mm: f64,
    /// Folds (controllers held out).
    pub folds: usize,
    /// The offset output's RMSE over the off-axis controllers' trials, mm,
    /// when the data has felt offsets ([`super::offset_fit`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub loo_rmse_offset_mm: Option<f64>,
    /// The offset output's method for this family (its distance law, or
    /// the prior's scale it fell back to).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub offset_method: Option<&'static str>,
}

fn check_enough(f: &Fitter, controllers: usize) -> Result<()> {
    if controllers < f.min_controllers {
        return Err(Error::invalid(
            "data",
            format!(
                "family {} needs at least {} controllers, the data has {controllers}",
                f.name, f.min_controllers
            ),
        ));
    }
    Ok(())
}

/// The first feature that has one value over all of `x` (to 1e-9 of its
/// size), and that value: no model can learn how perception depends on it.
fn constant_feature(x: &[[f64; 3]]) -> Option<(usize, f64)> {
    (0..3).find_map(|k| {
        let (lo, hi) = x
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), r| {
                (a.min(r[k]), b.max(r[k]))
            });
        (x.len() > 1 && hi - lo <= 1e-9 * hi.abs().max(lo.abs()).max(1.0)).then_some((k, lo))
    })
}

/// Refuses data in which a feature does not vary over the trials (of all
/// controllers, or of all but `without`): the user's data, not a failure of
/// the fit.
fn check_varies(d: &Dataset, x: &[[f64; 3]], without: Option<&str>) -> Result<()> {
    let Some((k, v)) = constant_feature(x) else {
        return Ok(());
    };
    let whose = match without {
        None => "every controller".to_string(),
        Some(c) => format!("every controller but {c} (left out by the cross-validation)"),
    };
    Err(Error::bad_file(
        &d.source,
        format!(
            "{whose} has the same {} ({}): a model cannot learn how perception depends on a \
             feature that does not vary; add controllers that differ in it",
            super::data::FEATURE_COLUMNS[k],
            crate::parse::show(v)
        ),
    ))
}

/// The folds: for each controller, the indices of its trials.
pub(crate) fn folds(d: &Dataset) -> Vec<(String, Vec<usize>)> {
    d.controllers()
        .into_iter()
        .map(|c| {
            let idx = d
                .trials
                .iter()
                .enumerate()
                .filter(|(_, t)| t.controller == c)
                .map(|(i, _)| i)
                .collect();
            (c, idx)
        })
        .collect()
}

/// Leave-one-controller-out cross-validation of `f` on `d`: the shape's
/// and, when the data has felt offsets, the offset output's.
pub fn cross_validate(f: &Fitter, d: &Dataset) -> Result<CvErrors> {
    let cv = shape_errors(f, d)?;
    Ok(cv.with_offset(super::offset_fit::fit_to(d, f.name)?.as_ref()))
}

impl CvErrors {
    /// These errors with the offset output's of `offset`.
    fn with_offset(self, offset: Option<&super::offset_fit::OffsetFit>) -> Self {
        CvErrors {
            loo_rmse_offset_mm: offset.map(|o| o.loo_rmse_offset_mm),
            offset_method: offset.map(|o| o.method),
            ..self
        }
    }
}

/// The shape's leave-one-controller-out errors of `f` on `d` (no offset's).
fn shape_errors(f: &Fitter, d: &Dataset) -> Result<CvErrors> {
    let folds = folds(d);
    check_enough(f, folds.len().saturating_sub(1))?;
    let (mut se, mut ae, mut n) = ([0.0; 2], [0.0; 2], 0usize);
    let all: Vec<[f64; 3]> = d.trials.iter().map(|t| t.features).collect();
    check_varies(d, &all, None)?;
    for (held_out, held) in &folds {
        // Linear in the trials: `held` marked once, not searched per trial.
        let mut out = vec![false; d.trials.len()];
        for &i in held {
            out[i] = true;
        }
        let keep: Vec<usize> = (0..d.trials.len()).filter(|&i| !out[i]).collect();
        let x: Vec<[f64; 3]> = keep.iter().map(|&i| d.trials[i].features).collect();
        let y: Vec<[f64; 2]> = keep.iter().map(|&i| d.trials[i].size_mm).collect();
        check_varies(d, &x, Some(held_out.as_str()))?;
        let model = (f.fit)(&x, &y)?;
        for &i in held {
            let t = &d.trials[i];
            let p = model.predict(t.features)?;
            for (k, v) in [p.length_mm, p.width_mm].into_iter().enumerate() {
                let e = v - t.size_mm[k];
                se[k] += e * e;
                ae[k] += e.abs();
            }
            n += 1;
        }
    }
    let n = n as f64;
    Ok(CvErrors {
        loo_rmse_offset_mm: None,
        offset_method: None,
        family: f.name,
        loo_rmse_length_mm: (se[0] / n).sqrt(),
        loo_rmse_width_mm: (se[1] / n).sqrt(),
        loo_mae_length_mm: ae[0] / n,
        loo_mae_width_mm: ae[1] / n,
        folds: folds.len(),
    })
}

/// Fits `f` on all of `d` and writes the model file with its provenance and
/// cross-validated errors.
pub fn fit_model_file(f: &Fitter, d: &Dataset, name: &str) -> Result<ModelFile> {
    let controllers = d.controllers().len();
    check_enough(f, controllers)?;
    let x: Vec<[f64; 3]> = d.trials.iter().map(|t| t.features).collect();
    let y: Vec<[f64; 2]> = d.trials.iter().map(|t| t.size_mm).collect();
    check_varies(d, &x, None)?;
    let model = (f.fit)(&x, &y)?;
    // The offset output is fitted (and cross-validated) once, for its
    // errors and its file.
    let shape_cv = shape_errors(f, d)?;
    let offset = super::offset_fit::fit_to(d, f.name)?;
    let cv = shape_cv.with_offset(offset.as_ref());
    let (mut se, n) = ([0.0; 2], d.trials.len() as f64);
    for t in &d.trials {
        let p = model.predict(t.features)?;
        se[0] += (p.length_mm - t.size_mm[0]).powi(2);
        se[1] += (p.width_mm - t.size_mm[1]).powi(2);
    }
    Ok(ModelFile {
        format: MODEL_FORMAT.into(),
        version: MODEL_VERSION,
        name: name.into(),
        family: f.name.into(),
        is_prior: false,
        features: FeatureUnits::default(),
        parameters: model.parameters(),
        provenance: serde_json::json!({
            "source": if d.synthetic { "fit to SYNTHETIC data" } else { "fit" },
            "description": format!(
                "{} regression on {} trials of {} participants and {} controllers{}",
                f.name, d.trials.len(), d.participants(), controllers,
                if d.synthetic { " (synthetic data, not people)" } else { "" }
            ),
            "synthetic": d.synthetic,
            "data_file": d.source.display().to_string(),
            "data_sha256": d.sha256,
            "participants": d.participants(),
            "controllers": controllers,
            "trials": d.trials.len(),
            "training_rmse_length_mm": (se[0] / n).sqrt(),
            "training_rmse_width_mm": (se[1] / n).sqrt(),
            "cross_validation": cv,
            "domain": domain_record(
                feature_box(&x),
                "the features of the controllers the model was fitted to"
            ),
        }),
        offset: offset.map(|o| o.file),
    })
}

/// The box of the fitted controllers' features, as `provenance.domain`
/// records it (see [`crate::perception::Model::domain`]).
pub(crate) fn domain_record(b: [[f64; 2]; 3], source: &str) -> serde_json::Value {
    serde_json::json!({
        "ix_g_mm2": b[0],
        "iy_g_mm2": b[1],
        "my_g_mm": b[2],
        "source": source,
    })
}

/// `[lowest, highest]` of each feature of `x` (`#rows × [I_x, I_y, M_y]`).
pub(crate) fn feature_box(x: &[[f64; 3]]) -> [[f64; 2]; 3] {
    [0, 1, 2].map(|k| {
        let lo = x.iter().map(|f| f[k]).fold(f64::INFINITY, f64::min);
        let hi = x.iter().map(|f| f[k]).fold(f64::NEG_INFINITY, f64::max);
        [lo, hi]
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::perception::data::Trial;
    use crate::perception::linear::LinearOutput;
    use crate::perception::synthetic::{simulate, SyntheticOptions};
    use crate::perception::Model;
    use crate::rng::Rng;
    use std::path::PathBuf;

    /// 16 controllers with features drawn log-uniformly and independently
    /// (so each coefficient is identifiable), kept where `truth` perceives
    /// them well inside the 30–1500 mm the responses can take.
    fn controllers(truth: &dyn PerceptionModel) -> Vec<(String, [f64; 3])> {
        let mut rng = Rng::new(3);
        let mut out = Vec::new();
        while out.len() < 16 {
            let f = [
                (13.0 + 2.5 * rng.uniform()).exp(),
                (10.0 + 3.0 * rng.uniform()).exp(),
                (7.5 + 2.5 * rng.uniform()).exp(),
            ];
            let p = truth.predict(f).unwrap();
            if [p.length_mm, p.width_mm]
                .iter()
                .all(|&v| (60.0..1200.0).contains(&v))
            {
                out.push((format!("C{:02}", out.len() + 1), f));
            }
        }
        out
    }

    fn dataset(truth: &dyn PerceptionModel, o: &SyntheticOptions) -> Dataset {
        let c = controllers(truth);
        let rows = simulate(&c, truth, None, o).unwrap();
        let feats: std::collections::BTreeMap<_, _> = c.into_iter().collect();
        Dataset {
            trials: rows
                .into_iter()
                .enumerate()
                .map(|(k, r)| Trial {
                    line: k + 2,
                    participant: r.participant,
                    features: feats[&r.controller],
                    controller: r.controller,
                    size_mm: r.size_mm,
                    offset: None,
                })
                .collect(),
            source: PathBuf::from("synthetic"),
            sha256: String::new(),
            synthetic: true,
            excluded: 0,
        }
    }

    fn xy(d: &Dataset) -> (Vec<[f64; 3]>, Vec<[f64; 2]>) {
        (
            d.trials.iter().map(|t| t.features).collect(),
            d.trials.iter().map(|t| t.size_mm).collect(),
        )
    }

    fn quiet() -> SyntheticOptions {
        SyntheticOptions {
            participant_bias: 0.0,
            start_effect: 0.0,
            trial_noise: 0.01,
            ..SyntheticOptions::default()
        }
    }

    #[test]
    fn power_fit_recovers_the_prior_exponents() {
        let truth = Model::true_size_prior();
        let d = dataset(truth.eval.as_ref(), &quiet());
        let (x, y) = xy(&d);
        let fit = fit_power(&x, &y).unwrap();
        let want = Power::from_json(&truth.file.parameters).unwrap();
        for (a, b) in [(fit.length, want.length), (fit.width, want.width)] {
            for k in 0..3 {
                assert!(
                    (a.exponents[k] - b.exponents[k]).abs() < 0.01,
                    "{a:?} vs {b:?}"
                );
            }
        }
    }

    #[test]
    fn linear_fit_recovers_a_linear_truth() {
        let truth = Linear {
            length: LinearOutput {
                intercept_mm: 120.0,
                coef: [3e-5, -1e-4, 4e-3],
            },
            width: LinearOutput {
                intercept_mm: 60.0,
                coef: [-5e-6, 2e-4, 2e-3],
            },
        };
        let d = dataset(
            &truth,
            &SyntheticOptions {
                trial_noise: 0.002,
                ..quiet()
            },
        );
        let (x, y) = xy(&d);
        let fit = fit_linear(&x, &y).unwrap();
        for (a, b) in [(fit.length, truth.length), (fit.width, truth.width)] {
            assert!(
                (a.intercept_mm - b.intercept_mm).abs() < 3.0,
                "{a:?} vs {b:?}"
            );
            for k in 0..3 {
                assert!(
                    (a.coef[k] - b.coef[k]).abs() < 0.03 * b.coef[k].abs(),
                    "coef {k}: {a:?} vs {b:?}"
                );
            }
        }
    }

    #[test]
    fn quadratic_fit_reproduces_a_quadratic_truth() {
        let prior = Model::true_size_prior();
        let d0 = dataset(prior.eval.as_ref(), &quiet());
        let (x, _) = xy(&d0);
        let s = Standardizer::fit(&x);
        let truth = Quadratic {
            standardization: s,
            length: [300.0, 40.0, -10.0, 15.0, 2.0, -1.0, 0.5, 3.0, -2.0, 1.0],
            width: [150.0, -5.0, 30.0, 8.0, 1.0, 2.0, -0.5, 0.3, 0.2, -1.5],
        };
        let y: Vec<[f64; 2]> = x
            .iter()
            .map(|f| {
                let p = truth.predict(*f).unwrap();
                [p.length_mm, p.width_mm]
            })
            .collect();
        let fit = fit_quadratic(&x, &y).unwrap();
        for k in 0..10 {
            assert!(
                (fit.length[k] - truth.length[k]).abs() < 1e-6 * 300.0,
                "{:?}",
                fit.length
            );
            assert!((fit.width[k] - truth.width[k]).abs() < 1e-6 * 300.0);
        }
    }

    #[test]
    fn gpr_cross_validated_error_is_near_the_noise() {
        let truth = Model::true_size_prior();
        let o = SyntheticOptions {
            trial_noise: 0.05,
            ..quiet()
        };
        let d = dataset(truth.eval.as_ref(), &o);
        let cv = cross_validate(fitter("gpr").unwrap(), &d).unwrap();
        // The noise a perfect model would leave: responses against the truth.
        let (se, n) = d.trials.iter().fold((0.0, 0.0), |(s, n), t| {
            let p = truth.predict(t.features).unwrap();
            (s + (p.length_mm - t.size_mm[0]).powi(2), n + 1.0)
        });
        let noise = (se / n).sqrt();
        assert!(
            cv.loo_rmse_length_mm < 2.5 * noise,
            "GPR LOO RMSE {} vs noise {noise}",
            cv.loo_rmse_length_mm
        );
        assert!(cv.loo_rmse_length_mm > 0.8 * noise);
    }

    /// Data whose `my` is the same for every controller is the user's
    /// data, refused naming the column, for every family (GPR's kernel
    /// used to fail as a bug); so is data where it varies only through the
    /// controller a fold leaves out.
    #[test]
    fn regression_a_feature_that_does_not_vary_is_the_users_data() {
        let mut d = dataset(
            Model::true_size_prior().eval.as_ref(),
            &SyntheticOptions::default(),
        );
        for t in &mut d.trials {
            t.features[2] = 12_000.0;
        }
        for family in ["linear", "gpr"] {
            let e = fit_model_file(fitter(family).unwrap(), &d, "m").unwrap_err();
            assert!(e.is_user_error(), "{family}: {e}");
            let text = e.to_string();
            assert!(
                text.contains("my_g_mm") && text.contains("every controller"),
                "{text}"
            );
        }
        let first = d.trials[0].controller.clone();
        for t in d.trials.iter_mut().filter(|t| t.controller == first) {
            t.features[2] = 15_000.0;
        }
        let e = cross_validate(fitter("linear").unwrap(), &d).unwrap_err();
        assert!(
            e.to_string()
                .contains(&format!("every controller but {first}")),
            "{e}"
        );
    }

    #[test]
    fn folds_hold_out_whole_controllers() {
        let d = dataset(
            Model::true_size_prior().eval.as_ref(),
            &SyntheticOptions::default(),
        );
        let f = folds(&d);
        assert_eq!(f.len(), 16);
        let mut seen = vec![false; d.trials.len()];
        for (c, idx) in &f {
            assert_eq!(idx.len(), 10 * 2 * 2, "every trial of {c}");
            for &i in idx {
                assert_eq!(&d.trials[i].controller, c);
                assert!(!seen[i]);
                seen[i] = true;
            }
        }
        assert!(seen.iter().all(|&s| s));
        // The CV error equals a hand-rolled leave-one-controller-out of the linear fit.
        let cv = cross_validate(fitter("linear").unwrap(), &d).unwrap();
        let mut se = 0.0;
        for (c, _) in &f {
            let train: Vec<&Trial> = d.trials.iter().filter(|t| &t.controller != c).collect();
            let m = fit_linear(
                &train.iter().map(|t| t.features).collect::<Vec<_>>(),
                &train.iter().map(|t| t.size_mm).collect::<Vec<_>>(),
            )
            .unwrap();
            for t in d.trials.iter().filter(|t| &t.controller == c) {
                se += (m.predict(t.features).unwrap().length_mm - t.size_mm[0]).powi(2);
            }
        }
        assert!(((se / d.trials.len() as f64).sqrt() - cv.loo_rmse_length_mm).abs() < 1e-9);
    }

    #[test]
    fn too_few_controllers_is_a_clear_error() {
        let mut d = dataset(
            Model::true_size_prior().eval.as_ref(),
            &SyntheticOptions::default(),
        );
        d.trials.retain(|t| t.controller.as_str() < "C06");
        let e = fit_model_file(fitter("quadratic").unwrap(), &d, "q").unwrap_err();
        assert!(e.to_string().contains("at least 10 controllers"), "{e}");
        assert!(e.is_user_error());
    }
}

//! Fitting the offset output ([`super::offset`]) to felt offsets, and
//! judging it by leave-one-controller-out cross-validation as the shape
//! outputs are (Fujinawa et al. 2017, Sec. 4.2).
//!
//! Every method minimizes the error in the offset itself,
//! `Σ_i (o_i − r_i · d(f_i))²` over the trials of controllers off the axis,
//! with `o_i` the felt offset, `r_i = M_x / M_y` and `f_i = (I_x, I_y, M_y)`.
//! The distance `o / r` itself is never fitted: near the axis `r` is small
//! and it would amplify a participant's few millimetres without bound; in
//! the offset each trial weighs what it says.
//!
//! - `linear`, `quadratic`: the shape family's terms of the (standardized)
//!   features times `r_i` are the regressors of ordinary least squares.
//! - `power`: nonlinear in its exponents, fitted by Levenberg–Marquardt
//!   (Marquardt 1963) on centred log features, started from the scaled prior.
//!   `gpr` fits its offset with this law: a Gaussian process of the distance
//!   is not identified by the few controllers a kit puts off the axis.
//! - `prior-scale` ([`PRIOR_SCALE`]): the prior's law with one fitted scale,
//!   `k = Σ o_i p_i / Σ p_i²` over the prior's predictions `p_i`. It is also
//!   what a family falls back to, saying so in the provenance, when the data
//!   has fewer off-axis controllers than the family's terms plus one, or its
//!   law would give a reference plate a centre of mass behind the handle.
//!
//! # Units
//! Offsets and errors in mm; features in g·mm², g·mm², g·mm.

use super::data::Dataset;
use super::linear::LinearOutput;
use super::offset::{fit_prior, ComRatio, DistanceLaw, OffsetFile, FAMILY};
use super::power::PowerOutput;
use super::quadratic;
use super::standardize::Standardizer;
use crate::error::{Error, Result};
use nalgebra::{DMatrix, DVector, Matrix4, Vector4};
use std::collections::BTreeSet;

/// The method that scales the prior's law by one fitted factor.
pub const PRIOR_SCALE: &str = "prior-scale";

/// Fewest controllers off the handle axis an offset fit takes (the prior's
/// scale, left out one at a time).
pub const MIN_OFF_AXIS_CONTROLLERS: usize = 3;

/// Most Levenberg–Marquardt iterations of the power law.
pub const MAX_POWER_ITERATIONS: usize = 200;

/// A fitted offset output with its errors.
#[derive(Debug, Clone)]
pub struct OffsetFit {
    /// The model file's `offset` object.
    pub file: OffsetFile,
    /// The method used: a distance family or [`PRIOR_SCALE`].
    pub method: &'static str,
    /// Why the family asked for was not used, when it was not.
    pub fallback: Option<String>,
    /// RMSE of the fit on the off-axis controllers' trials, mm.
    pub training_rmse_offset_mm: f64,
    /// Leave-one-controller-out RMSE on the same trials, mm.
    pub loo_rmse_offset_mm: f64,
}

/// One trial of a controller off the axis.
#[derive(Debug, Clone, Copy)]
struct Row<'a> {
    controller: &'a str,
    features: [f64; 3],
    /// `M_x / M_y`.
    ratio: f64,
    offset_mm: f64,
}

/// The distance law a shape family's fit gives the offset and the fewest
/// off-axis controllers it takes; `None` for a name no method has.
pub fn method_of(family: &str) -> Option<(&'static str, usize)> {
    match family {
        "linear" => Some(("linear", 5)),
        "quadratic" => Some(("quadratic", quadratic::TERMS.len() + 1)),
        "power" | "gpr" => Some(("power", 5)),
        PRIOR_SCALE => Some((PRIOR_SCALE, MIN_OFF_AXIS_CONTROLLERS)),
        _ => None,
    }
}

/// Fits the offset output for shape family `family` (or [`PRIOR_SCALE`]) to
/// the data's felt offsets; `None` when the data has no `offset_mm` column.
pub fn fit_to(d: &Dataset, family: &str) -> Result<Option<OffsetFit>> {
    let (method, least) = method_of(family).ok_or_else(|| Error::UnknownName {
        kind: "offset method",
        name: family.into(),
        known: "linear, quadratic, power, gpr, prior-scale".into(),
    })?;
    let prior = fit_prior()?.0;
    let mut any = false;
    let mut rows = Vec::new();
    for t in &d.trials {
        let Some(o) = t.offset else { continue };
        any = true;
        if o.mx_g_mm != 0.0 && t.features[2] > 0.0 {
            rows.push(Row {
                controller: &t.controller,
                features: t.features,
                ratio: o.mx_g_mm / t.features[2],
                offset_mm: o.offset_mm,
            });
        }
    }
    if !any {
        return Ok(None);
    }
    let off_axis: BTreeSet<&str> = rows.iter().map(|r| r.controller).collect();
    if off_axis.len() < MIN_OFF_AXIS_CONTROLLERS {
        return Err(Error::bad_file(
            &d.source,
            format!(
                "the offset_mm column needs controllers whose centre of mass is off the handle axis: {} of them, at least {MIN_OFF_AXIS_CONTROLLERS} (an asymmetric kit has them)",
                off_axis.len()
            ),
        ));
    }
    // The scale is every method's start and fallback, and its sign the
    // check of the data's.
    let k = scale_of(&prior, &rows);
    if !(k.is_finite() && k > 0.0) {
        return Err(Error::bad_file(
            &d.source,
            format!("the felt offsets do not follow the controllers' centres of mass (least-squares scale {k:.3} of the prior's, expected positive): check the sign of offset_mm (+x is the side M_x points to)"),
        ));
    }
    let tried = if method == PRIOR_SCALE {
        Err(String::new())
    } else if off_axis.len() < least {
        Err(format!(
            "a {method} distance law needs {least} controllers off the axis, the data has {}",
            off_axis.len()
        ))
    } else {
        cross_validated(&rows, &off_axis, method, &prior)
    };
    let (used, fallback, (model, training, loo)) = match tried {
        Ok(fit) => (method, None, fit),
        Err(why) => (
            PRIOR_SCALE,
            Some(why).filter(|w| !w.is_empty()),
            cross_validated(&rows, &off_axis, PRIOR_SCALE, &prior)
                .map_err(|e| Error::bad_file(&d.source, e))?,
        ),
    };
    let file = OffsetFile {
        family: FAMILY.into(),
        parameters: model.parameters(),
        provenance: provenance(
            d,
            &rows,
            off_axis.len(),
            [family, used],
            fallback.as_deref(),
            k,
            [training, loo],
        ),
    };
    Ok(Some(OffsetFit {
        file,
        method: used,
        fallback,
        training_rmse_offset_mm: training,
        loo_rmse_offset_mm: loo,
    }))
}

/// The `offset.provenance` of a fit: the method asked for and used, why
/// not the one asked for, the prior's scale and the errors (mm).
fn provenance(
    d: &Dataset,
    rows: &[Row],
    controllers_off_axis: usize,
    [family, used]: [&str; 2],
    fallback: Option<&str>,
    k: f64,
    [training, loo]: [f64; 2],
) -> serde_json::Value {
    let how = match used {
        PRIOR_SCALE => format!("the prior's offset scaled by {k:.4}"),
        law => {
            format!("(Mx / My) times a {law} law of the centre of mass's distance along the axis")
        }
    };
    let why = fallback.map(|w| format!(" ({w})")).unwrap_or_default();
    let description = format!(
        "{how}, fitted by least squares in the offset to {} felt offsets of {controllers_off_axis} controllers off the axis{why}",
        rows.len()
    );
    serde_json::json!({
        "source": if d.synthetic { "fit to SYNTHETIC data" } else { "fit" },
        "description": description,
        "method": used,
        "family_asked": family,
        "fallback": fallback,
        "scale_of_prior": k,
        "trials": rows.len(),
        "controllers_off_axis": controllers_off_axis,
        "training_rmse_offset_mm": training,
        "loo_rmse_offset_mm": loo,
        "errors_over": "the trials of the controllers off the axis",
        "domain": super::fit::domain_record(
            domain_of(rows),
            "the features of the controllers off the axis the offset was fitted to"
        ),
    })
}

/// Fits `method` on all rows and on every fold; `(model, training RMSE,
/// LOO RMSE)`, or why the method does not apply.
fn cross_validated(
    rows: &[Row],
    off_axis: &BTreeSet<&str>,
    method: &str,
    prior: &ComRatio,
) -> std::result::Result<(ComRatio, f64, f64), String> {
    let model = fit_rows(rows, method, prior)?;
    // The sum of squared errors of `m` over the rows `of` picks.
    let squared_errors = |m: &ComRatio, of: &dyn Fn(&Row) -> bool| -> f64 {
        rows.iter()
            .filter(|r| of(r))
            .map(|r| (r.offset_mm - predict(m, r)).powi(2))
            .sum()
    };
    let n = rows.len().max(1) as f64;
    let training = (squared_errors(&model, &|_| true) / n).sqrt();
    let mut loo_se = 0.0;
    for &c in off_axis {
        let kept: Vec<Row> = rows.iter().copied().filter(|r| r.controller != c).collect();
        let fold = fit_rows(&kept, method, prior)?;
        loo_se += squared_errors(&fold, &|r| r.controller == c);
    }
    Ok((model, training, (loo_se / n).sqrt()))
}

/// `r · d(f)` of one row.
fn predict(m: &ComRatio, r: &Row) -> f64 {
    r.ratio * m.distance.eval(r.features).0
}

/// The prior's least-squares scale over `rows`.
fn scale_of(prior: &ComRatio, rows: &[Row]) -> f64 {
    let (num, den) = rows.iter().fold((0.0, 0.0), |(n, m), r| {
        let p = predict(prior, r);
        (n + r.offset_mm * p, m + p * p)
    });
    num / den
}

/// One fit of `method` to `rows`; the law must give every reference plate
/// of the prior a centre of mass ahead of the handle (what a model file's
/// reader requires), else the error says where it does not.
fn fit_rows(rows: &[Row], method: &str, prior: &ComRatio) -> std::result::Result<ComRatio, String> {
    let k = scale_of(prior, rows);
    let distance = match method {
        PRIOR_SCALE => prior.distance.scaled(k),
        "power" => power(rows, &prior.distance.scaled(k))?,
        "linear" | "quadratic" => least_squares(rows, method).map_err(|e| e.to_string())?,
        other => return Err(format!("no distance law '{other}'")),
    };
    let m = ComRatio { distance };
    m.check_within(Some(domain_of(rows)))
        .map_err(|e| format!("the {method} law fitted {e}"))?;
    Ok(m)
}

/// Linear least squares of `o` on `r ·` the family's terms.
fn least_squares(rows: &[Row], method: &str) -> Result<DistanceLaw> {
    let x: Vec<[f64; 3]> = rows.iter().map(|r| r.features).collect();
    let s = Standardizer::fit(&x);
    let terms = |f: [f64; 3]| -> Vec<f64> {
        let z = s.apply(f);
        if method == "linear" {
            vec![1.0, z[0], z[1], z[2]]
        } else {
            quadratic::terms(z).to_vec()
        }
    };
    let p = terms(x[0]).len();
    let design = DMatrix::from_fn(rows.len(), p, |i, j| {
        rows[i].ratio * terms(rows[i].features)[j]
    });
    let y = DVector::from_fn(rows.len(), |i, _| rows[i].offset_mm);
    let b = super::fit::lstsq(&design, &y)?;
    Ok(if method == "linear" {
        DistanceLaw::Linear(LinearOutput {
            intercept_mm: b[0] - (0..3).map(|k| b[k + 1] * s.mean[k] / s.std[k]).sum::<f64>(),
            coef: [0, 1, 2].map(|k| b[k + 1] / s.std[k]),
        })
    } else {
        let mut c = [0.0; 10];
        c.copy_from_slice(b.as_slice());
        DistanceLaw::Quadratic {
            standardization: s,
            coefficients_mm: c,
        }
    })
}

/// Levenberg–Marquardt on `b = (c0', a, b, c)` of `d = exp(c0' + Σ e_k u_k)`,
/// `u = ln f − mean(ln f)`, from `start` (a power law).
fn power(rows: &[Row], start: &DistanceLaw) -> std::result::Result<DistanceLaw, String> {
    let DistanceLaw::Power(PowerOutput {
        ln_intercept,
        exponents,
    }) = start
    else {
        return Err("the power fit starts from a power law".into());
    };
    let n = rows.len().max(1) as f64;
    let mean = [0, 1, 2].map(|k| rows.iter().map(|r| r.features[k].ln()).sum::<f64>() / n);
    let u: Vec<[f64; 3]> = rows
        .iter()
        .map(|r| [0, 1, 2].map(|k| r.features[k].ln() - mean[k]))
        .collect();
    let pred = |b: &Vector4<f64>, r: &Row, u: &[f64; 3]| {
        r.ratio * (b[0] + b[1] * u[0] + b[2] * u[1] + b[3] * u[2]).exp()
    };
    let sse = |b: &Vector4<f64>| -> f64 {
        rows.iter()
            .zip(&u)
            .map(|(r, u)| (r.offset_mm - pred(b, r, u)).powi(2))
            .sum()
    };
    let shift: f64 = (0..3).map(|k| exponents[k] * mean[k]).sum();
    let mut b = Vector4::new(
        ln_intercept + shift,
        exponents[0],
        exponents[1],
        exponents[2],
    );
    let (mut cost, mut lambda) = (sse(&b), 1e-3);
    let mut converged = false;
    for _ in 0..MAX_POWER_ITERATIONS {
        let (mut jtj, mut jtr) = (Matrix4::zeros(), Vector4::zeros());
        for (r, u) in rows.iter().zip(&u) {
            let p = pred(&b, r, u);
            let g = Vector4::new(p, p * u[0], p * u[1], p * u[2]);
            jtj += g * g.transpose();
            jtr += g * (r.offset_mm - p);
        }
        let mut stepped = false;
        while lambda < 1e12 {
            let a = jtj + Matrix4::from_diagonal(&jtj.diagonal()) * lambda;
            let Some(chol) = a.cholesky() else {
                lambda *= 4.0;
                continue;
            };
            let next = b + chol.solve(&jtr);
            let c = sse(&next);
            if c.is_finite() && c < cost {
                let gain = (cost - c) / cost.max(f64::MIN_POSITIVE);
                (b, cost, lambda, stepped) = (next, c, (lambda / 3.0).max(1e-12), true);
                converged = gain < 1e-12;
                break;
            }
            lambda *= 4.0;
        }
        // No step lowers the error: a minimum to the solver's precision.
        if !stepped {
            converged = true;
        }
        if converged {
            break;
        }
    }
    if !converged {
        return Err(format!(
            "the power law's Levenberg–Marquardt did not converge in {MAX_POWER_ITERATIONS} iterations (RMSE {:.3} mm)",
            (cost / n).sqrt()
        ));
    }
    Ok(DistanceLaw::Power(PowerOutput {
        ln_intercept: b[0] - (0..3).map(|k| b[k + 1] * mean[k]).sum::<f64>(),
        exponents: [b[1], b[2], b[3]],
    }))
}

/// The box of the rows' features: where the offset's law is checked
/// ([`ComRatio::check_within`]) and what `provenance.domain` records.
fn domain_of(rows: &[Row]) -> [[f64; 2]; 3] {
    let x: Vec<[f64; 3]> = rows.iter().map(|r| r.features).collect();
    super::fit::feature_box(&x)
}

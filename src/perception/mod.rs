//! Shape perception models: `f: (I_x, I_y, M_y) ↦ (L, W)` (Fujinawa et al.
//! 2017, Sec. 3.1, Eq. 2), with the gradient the optimizer needs.
//!
//! A model is a JSON file (see [`ModelFile`]); its `family` picks the code
//! that reads its `parameters` from the registry [`FAMILIES`]. Adding a family
//! is one file plus one line there.
//!
//! # Units
//! Features: `ix_g_mm2`, `iy_g_mm2` in g·mm², `my_g_mm` in g·mm.
//! Outputs: `length_mm`, `width_mm` in mm; gradients in mm per feature unit.

pub mod data;
pub mod fit;
pub(crate) mod gpr;
pub mod linear;
pub mod offset;
pub mod offset_fit;
pub mod power;
pub mod prior;
pub(crate) mod quadratic;
pub(crate) mod standardize;
pub mod synthetic;

use crate::error::{Error, Result};
use crate::mass::MassProperties;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The `format` tag of a model file.
pub const MODEL_FORMAT: &str = "heft-perception-model";
/// The current model file version.
pub const MODEL_VERSION: u32 = 1;
/// A model embedded in heft, chosen by name (`--model NAME`).
#[derive(Debug, Clone, Copy)]
pub struct BuiltinModel {
    /// The name on the command line and in `heft serve`.
    pub name: &'static str,
    /// One line on what it is.
    pub summary: &'static str,
    /// The embedded model file.
    pub json: &'static str,
    /// How errors name it.
    pub origin: &'static str,
}

/// The name of the default model.
pub const DEFAULT_MODEL: &str = "paper-consistent";
/// The name of the true-size prior.
pub const TRUE_SIZE_MODEL: &str = "true-size";

/// The built-in models, the default first.
pub const BUILTIN_MODELS: &[BuiltinModel] = &[
    BuiltinModel {
        name: DEFAULT_MODEL,
        summary: "the linear model closest to the true-size prior that reproduces the paper's own \
            controllers (Table 2, Fig. 10); a PRIOR inferred from the paper's results",
        json: prior::PAPER_CONSISTENT_JSON,
        origin: "<embedded paper-consistent-prior.json>",
    },
    BuiltinModel {
        name: TRUE_SIZE_MODEL,
        summary: "homogeneous plates perceived at their true size, with the cube-root law of the \
            dynamic-touch literature; a PRIOR, the conservative choice",
        json: prior::EMBEDDED_PRIOR_JSON,
        origin: "<embedded true-size-prior.json>",
    },
];

/// Largest model file heft reads, bytes (a GPR model with its training data
/// stays far below this).
const MAX_MODEL_BYTES: u64 = 64 << 20;

/// A perceived shape and its gradient with respect to `(I_x, I_y, M_y)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Perceived {
    /// Perceived length, mm.
    pub length_mm: f64,
    /// Perceived width, mm.
    pub width_mm: f64,
    /// `∂L/∂(I_x, I_y, M_y)`, mm per g·mm², g·mm², g·mm.
    pub d_length: [f64; 3],
    /// `∂W/∂(I_x, I_y, M_y)`.
    pub d_width: [f64; 3],
}

/// A shape perception function with its gradient.
pub trait PerceptionModel: std::fmt::Debug + Send + Sync {
    /// The family name, e.g. `power`.
    fn family(&self) -> &'static str;
    /// Predicts the perceived shape from `features = [I_x g·mm², I_y g·mm², M_y g·mm]`.
    fn predict(&self, features: [f64; 3]) -> Result<Perceived>;
    /// The family-specific `parameters` object of the model file.
    fn parameters(&self) -> serde_json::Value;
    /// Whether both outputs are affine in the features (their gradient
    /// the same everywhere); default false.
    fn is_affine(&self) -> bool {
        false
    }
}

/// A model family in the registry.
pub struct Family {
    /// Name used in model files and on the command line.
    pub name: &'static str,
    /// One line on what it is.
    pub summary: &'static str,
    /// Reads the `parameters` object; the error says which field is wrong.
    pub load: fn(&serde_json::Value) -> std::result::Result<Box<dyn PerceptionModel>, String>,
}

/// The registry of families.
pub const FAMILIES: &[Family] = &[
    linear::FAMILY,
    quadratic::FAMILY,
    power::FAMILY,
    gpr::FAMILY,
];

/// Feature units a model file must declare.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FeatureUnits {
    /// Must be `g_mm2`.
    pub ix: String,
    /// Must be `g_mm2`.
    pub iy: String,
    /// Must be `g_mm`.
    pub my: String,
}

impl Default for FeatureUnits {
    fn default() -> Self {
        FeatureUnits {
            ix: "g_mm2".into(),
            iy: "g_mm2".into(),
            my: "g_mm".into(),
        }
    }
}

/// A perception model file, as written to and read from JSON.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelFile {
    /// Always [`MODEL_FORMAT`].
    pub format: String,
    /// [`MODEL_VERSION`].
    pub version: u32,
    /// A name for reports.
    pub name: String,
    /// The family, a name in [`FAMILIES`].
    pub family: String,
    /// True when the model is an assumption, not a measurement on people.
    pub is_prior: bool,
    /// Units of the features the parameters expect.
    pub features: FeatureUnits,
    /// Family-specific parameters.
    pub parameters: serde_json::Value,
    /// Where the model comes from: free-form, but always with `source` and
    /// `description`.
    pub provenance: serde_json::Value,
    /// The perceived lateral offset of the centre of mass, for asymmetric
    /// targets ([`offset`]); absent: the model designs symmetric ones only.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub offset: Option<offset::OffsetFile>,
}

/// A loaded model: its file and the code that evaluates it.
#[derive(Debug)]
pub struct Model {
    /// The file it came from (or was built as).
    pub file: ModelFile,
    /// The evaluator.
    pub eval: Box<dyn PerceptionModel>,
    /// The offset output, when the file has one.
    pub offset: Option<offset::ComRatio>,
}

impl Model {
    /// Builds a model from a parsed file; `origin` names it in errors.
    pub fn from_file(file: ModelFile, origin: &Path) -> Result<Self> {
        let bad = |msg: String| Error::bad_file(origin, msg);
        if file.format != MODEL_FORMAT {
            return Err(bad(format!(
                "format is '{}', expected '{MODEL_FORMAT}'",
                file.format
            )));
        }
        if file.version != MODEL_VERSION {
            return Err(bad(format!(
                "version is {}, expected {MODEL_VERSION}",
                file.version
            )));
        }
        let units = FeatureUnits::default();
        if file.features != units {
            return Err(bad(format!(
                "features units are {:?}, expected ix = g_mm2, iy = g_mm2, my = g_mm",
                file.features
            )));
        }
        for key in ["source", "description"] {
            if file.provenance.get(key).and_then(|v| v.as_str()).is_none() {
                return Err(bad(format!(
                    "provenance.{key} is missing (a string is expected)"
                )));
            }
        }
        let family = FAMILIES
            .iter()
            .find(|f| f.name == file.family)
            .ok_or_else(|| {
                bad(format!(
                    "family '{}' is unknown (known: {})",
                    file.family,
                    FAMILIES
                        .iter()
                        .map(|f| f.name)
                        .collect::<Vec<_>>()
                        .join(", ")
                ))
            })?;
        let eval = (family.load)(&file.parameters).map_err(|m| bad(format!("parameters.{m}")))?;
        let domain =
            domain_of(&file.provenance).map_err(|m| bad(format!("provenance.domain: {m}")))?;
        check_predictions(eval.as_ref(), domain).map_err(|m| bad(format!("parameters: {m}")))?;
        let offset = file
            .offset
            .as_ref()
            .map(offset::ComRatio::from_file)
            .transpose()
            .map_err(|m| bad(format!("offset.{m}")))?;
        Ok(Model { file, eval, offset })
    }

    /// Reads a model JSON file.
    pub fn load(path: &Path) -> Result<Self> {
        let text = crate::io::read_user_file(path, MAX_MODEL_BYTES)?;
        Self::from_json(&text, path)
    }

    /// Reads a model JSON text; `origin` names it in messages.
    pub fn from_json(text: &str, origin: &Path) -> Result<Self> {
        if text.len() as u64 > MAX_MODEL_BYTES {
            return Err(Error::bad_file(
                origin,
                format!(
                    "{} bytes, more than the {MAX_MODEL_BYTES} of a model",
                    text.len()
                ),
            ));
        }
        let file: ModelFile = serde_json::from_str(text).map_err(|e| {
            Error::bad_file(
                origin,
                format!("line {} column {}: {e}", e.line(), e.column()),
            )
        })?;
        Self::from_file(file, origin)
    }

    /// A built-in model by its name in [`BUILTIN_MODELS`], `None` for
    /// another name.
    #[expect(
        clippy::expect_used,
        reason = "every built-in model is parsed and loaded by a unit test"
    )]
    pub fn builtin(name: &str) -> Option<Self> {
        let b = BUILTIN_MODELS.iter().find(|b| b.name == name)?;
        let file: ModelFile =
            serde_json::from_str(b.json).expect("a built-in model parses (tested)");
        Some(Self::from_file(file, Path::new(b.origin)).expect("a built-in model loads (tested)"))
    }

    /// A built-in model by name (see [`Model::builtin`]) or a model file:
    /// a name of [`BUILTIN_MODELS`] is the built-in model, anything else a
    /// path. Returns the model and its source for `design.json`
    /// (`embedded`, or the path).
    pub fn resolve(name_or_path: &Path) -> Result<(Self, String)> {
        if let Some(m) = name_or_path.to_str().and_then(Self::builtin) {
            return Ok((m, "embedded".into()));
        }
        Ok((
            Self::load(name_or_path)?,
            name_or_path.display().to_string(),
        ))
    }

    /// The default model, [`DEFAULT_MODEL`]: the paper-consistent prior.
    #[expect(
        clippy::expect_used,
        reason = "DEFAULT_MODEL is in BUILTIN_MODELS (tested)"
    )]
    pub fn default_model() -> Self {
        Self::builtin(DEFAULT_MODEL).expect("the default model is built in (tested)")
    }

    /// The true-size prior of the dynamic-touch literature (see [`prior`]).
    #[expect(
        clippy::expect_used,
        reason = "TRUE_SIZE_MODEL is in BUILTIN_MODELS (tested)"
    )]
    pub fn true_size_prior() -> Self {
        Self::builtin(TRUE_SIZE_MODEL).expect("the true-size prior is built in (tested)")
    }

    /// The uncertainty of the model's predictions, `[length, width]` mm: a
    /// prior's stated `provenance.uncertainty_mm`, or a fitted model's
    /// leave-one-controller-out RMS errors (`provenance.cross_validation`);
    /// `None` when the file states neither.
    pub fn uncertainty_mm(&self) -> Option<[f64; 2]> {
        let p = &self.file.provenance;
        let pick = |o: &serde_json::Value, a: &str, b: &str| -> Option<[f64; 2]> {
            let v = [o.get(a)?.as_f64()?, o.get(b)?.as_f64()?];
            v.iter().all(|x| x.is_finite() && *x >= 0.0).then_some(v)
        };
        p.get("uncertainty_mm")
            .and_then(|u| pick(u, "length", "width"))
            .or_else(|| {
                p.get("cross_validation")
                    .and_then(|c| pick(c, "loo_rmse_length_mm", "loo_rmse_width_mm"))
            })
    }

    /// Predicts, see [`PerceptionModel::predict`]; a domain error names the
    /// model as well as its family.
    pub fn predict(&self, features: [f64; 3]) -> Result<Perceived> {
        self.eval
            .predict(features)
            .map_err(|e| self.named(e, &self.file.family))
    }

    /// The perceived lateral offset of `p`'s centre of mass ([`offset`]);
    /// `None` when the model has no offset output.
    pub fn predict_offset(&self, p: &MassProperties) -> Option<Result<offset::PerceivedOffset>> {
        self.offset
            .as_ref()
            .map(|o| o.predict(p).map_err(|e| self.named(e, offset::FAMILY)))
    }

    /// [`Model::predict_offset`] of a model that must have the output (a
    /// request checked by [`Model::require_offset`]): its absence is heft's
    /// bug.
    pub(crate) fn required_offset(&self, p: &MassProperties) -> Result<offset::PerceivedOffset> {
        self.predict_offset(p).ok_or_else(|| {
            Error::Internal(format!("model '{}' has no offset output", self.file.name))
        })?
    }

    /// A domain error of the model's part `part` (its family, or the offset
    /// output's) named with the model as well.
    fn named(&self, e: Error, part: &str) -> Error {
        match e {
            Error::ModelDomain { model, message } if model == part => Error::ModelDomain {
                model: format!("{} ({model})", self.file.name),
                message,
            },
            other => other,
        }
    }

    /// Refuses a model without an offset output for an asymmetric design:
    /// `what` says what asked for it.
    pub fn require_offset(&self, what: &str) -> Result<()> {
        if self.offset.is_some() {
            return Ok(());
        }
        Err(Error::invalid(
            crate::error::Field::Model,
            format!(
                "model '{}' predicts no lateral offset (its file has no `offset` output), so it cannot design {what}; \
                 use a built-in model or fit one with an offset_mm column (`heft fit`)",
                self.file.name
            ),
        ))
    }

    /// The features of the data a fitted model was fitted to,
    /// `[[lo, hi]; 3]` for `[I_x g·mm², I_y g·mm², M_y g·mm]`
    /// (`provenance.domain`, which `heft fit` writes); `None` for a model
    /// that records none (the priors).
    pub fn domain(&self) -> Option<[[f64; 2]; 3]> {
        domain_of(&self.file.provenance).ok().flatten()
    }

    /// A warning when `features` (a design's) lie outside the model's
    /// [`Model::domain`] by more than [`DOMAIN_SLACK`]: its prediction there
    /// extrapolates from its data.
    pub fn domain_warning(&self, features: [f64; 3]) -> Option<String> {
        let domain = self.domain()?;
        let names = ["I_x", "I_y", "M_y"];
        let units = ["g·mm²", "g·mm²", "g·mm"];
        let outside: Vec<String> = (0..3)
            .filter(|&k| {
                let [lo, hi] = domain[k];
                features[k] < lo * (1.0 - DOMAIN_SLACK) || features[k] > hi * (1.0 + DOMAIN_SLACK)
            })
            .map(|k| {
                format!(
                    "{} = {:.4e} {} (data {:.4e} to {:.4e})",
                    names[k], features[k], units[k], domain[k][0], domain[k][1]
                )
            })
            .collect();
        (!outside.is_empty()).then(|| {
            format!(
                "the design lies outside the data model '{}' was fitted to: {}; what it predicts there is an extrapolation (add controllers like it to the data, or use a smaller target)",
                self.file.name,
                outside.join(", ")
            )
        })
    }
}

/// How far past its data's range a design's feature may lie before
/// [`Model::domain_warning`] warns, as a fraction of the range's end.
pub const DOMAIN_SLACK: f64 = 0.05;

/// `provenance.domain` of a model file: `None` when absent, an error when
/// malformed (each range two finite positive numbers, lowest first).
pub(crate) fn domain_of(
    provenance: &serde_json::Value,
) -> std::result::Result<Option<[[f64; 2]; 3]>, String> {
    let Some(d) = provenance.get("domain") else {
        return Ok(None);
    };
    let mut out = [[0.0; 2]; 3];
    for (k, key) in ["ix_g_mm2", "iy_g_mm2", "my_g_mm"].into_iter().enumerate() {
        let r = d
            .get(key)
            .and_then(|v| v.as_array())
            .filter(|a| a.len() == 2)
            .and_then(|a| Some([a[0].as_f64()?, a[1].as_f64()?]))
            .ok_or_else(|| format!("{key} is missing or not [lowest, highest]"))?;
        if !(r[0].is_finite() && r[1].is_finite() && r[0] > 0.0 && r[0] <= r[1]) {
            return Err(format!(
                "{key} is {r:?}, expected two positive numbers, lowest first"
            ));
        }
        out[k] = r;
    }
    Ok(Some(out))
}

/// Reads a finite number at `obj[key]`, naming the path in the error.
pub(crate) fn number(
    obj: &serde_json::Value,
    path: &str,
    key: &str,
) -> std::result::Result<f64, String> {
    match obj.get(key) {
        Some(v) => v
            .as_f64()
            .filter(|x| x.is_finite())
            .ok_or_else(|| format!("{path}.{key} is {v}, expected a finite number")),
        None => Err(format!("{path}.{key} is missing")),
    }
}

/// The largest perceived size a model may predict for a reference plate, mm.
pub const MAX_PREDICTED_MM: f64 = 1e5;

/// Refuses a model whose predictions are not finite, are larger than
/// [`MAX_PREDICTED_MM`] in magnitude, or have non-finite gradients:
/// coefficients no fit of real responses gives, which would only make the
/// optimizer fail. They are checked where the model speaks for its data: at
/// the 27 corners, edge and face middles and centre of its `domain` (log
/// scale) when it records one, else at the prior's reference plates
/// ([`prior::samples`], 150–700 mm long, 60–450 mm wide; a fitted quadratic
/// extrapolates wildly that far from its data). A model may decline a plate
/// outside its domain (an error from `predict`).
fn check_predictions(
    eval: &dyn PerceptionModel,
    domain: Option<[[f64; 2]; 3]>,
) -> std::result::Result<(), String> {
    let points: Vec<([f64; 3], String)> = match domain {
        Some(d) => {
            let at = |k: usize, i: usize| {
                let [lo, hi] = d[k];
                [lo, (lo * hi).sqrt(), hi][i]
            };
            (0..27)
                .map(|n| {
                    let f = [at(0, n % 3), at(1, n / 3 % 3), at(2, n / 9)];
                    (
                        f,
                        format!(
                            "I_x, I_y, M_y = {:.4e}, {:.4e}, {:.4e} (in its data's range)",
                            f[0], f[1], f[2]
                        ),
                    )
                })
                .collect()
        }
        None => prior::samples()
            .map_err(|e| e.to_string())?
            .iter()
            .map(|s| {
                (
                    s.mass.features(),
                    format!("a {} × {} mm reference plate", s.size_mm[0], s.size_mm[1]),
                )
            })
            .collect(),
    };
    for (f, what) in &points {
        let Ok(p) = eval.predict(*f) else {
            continue;
        };
        let sane = |v: f64| v.is_finite() && v.abs() <= MAX_PREDICTED_MM;
        if !(sane(p.length_mm)
            && sane(p.width_mm)
            && p.d_length.iter().chain(&p.d_width).all(|g| g.is_finite()))
        {
            return Err(format!(
                "the model predicts {:.4e} × {:.4e} mm (gradients {:?}, {:?}) for {what}; a shape perception model must predict finite sizes of at most {MAX_PREDICTED_MM} mm with finite gradients",
                p.length_mm, p.width_mm, p.d_length, p.d_width
            ));
        }
    }
    Ok(())
}

/// Checks that every feature is finite.
pub(crate) fn check_finite(family: &str, f: [f64; 3]) -> Result<()> {
    if f.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(Error::ModelDomain {
            model: family.into(),
            message: format!("features {f:?} are not finite"),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_recorded_domain_is_read_and_a_malformed_one_refused() {
        let ok = serde_json::json!({"domain": {
            "ix_g_mm2": [1e5, 5e6], "iy_g_mm2": [1e4, 9e5], "my_g_mm": [1e3, 2e4]}});
        assert_eq!(
            domain_of(&ok).unwrap(),
            Some([[1e5, 5e6], [1e4, 9e5], [1e3, 2e4]])
        );
        assert_eq!(domain_of(&serde_json::json!({})).unwrap(), None);
        for bad in [
            serde_json::json!({"domain": {"ix_g_mm2": [1e5, 5e6]}}),
            serde_json::json!({"domain": {
                "ix_g_mm2": [5e6, 1e5], "iy_g_mm2": [1e4, 9e5], "my_g_mm": [1e3, 2e4]}}),
            serde_json::json!({"domain": {
                "ix_g_mm2": [0.0, 1e5], "iy_g_mm2": [1e4, 9e5], "my_g_mm": [1e3, 2e4]}}),
        ] {
            assert!(domain_of(&bad).is_err(), "{bad}");
        }
    }

    /// Central finite differences of a model against its analytic gradient.
    pub(crate) fn check_gradient(model: &dyn PerceptionModel, f: [f64; 3]) {
        let p = model.predict(f).unwrap();
        for k in 0..3 {
            let h = f[k] * 1e-5;
            let (mut fp, mut fm) = (f, f);
            fp[k] += h;
            fm[k] -= h;
            let (pp, pm) = (model.predict(fp).unwrap(), model.predict(fm).unwrap());
            let dl = (pp.length_mm - pm.length_mm) / (2.0 * h);
            let dw = (pp.width_mm - pm.width_mm) / (2.0 * h);
            let tol = |d: f64| 1e-6 * d.abs().max(1e-3 * (p.length_mm + p.width_mm) / f[k]);
            assert!(
                (dl - p.d_length[k]).abs() <= tol(dl),
                "dL/df{k}: fd {dl} vs {}",
                p.d_length[k]
            );
            assert!(
                (dw - p.d_width[k]).abs() <= tol(dw),
                "dW/df{k}: fd {dw} vs {}",
                p.d_width[k]
            );
        }
    }

    #[test]
    fn every_builtin_model_loads_and_is_marked_prior() {
        for b in BUILTIN_MODELS {
            let m = Model::builtin(b.name).unwrap();
            assert!(m.file.is_prior, "{}", b.name);
        }
        assert_eq!(BUILTIN_MODELS[0].name, DEFAULT_MODEL);
        assert_eq!(Model::default_model().file.family, "linear");
        assert!(Model::builtin("nope").is_none());
        assert_eq!(Model::default_model().uncertainty_mm(), Some([117.5, 99.2]));
        assert_eq!(Model::true_size_prior().uncertainty_mm(), None);
        let m = Model::true_size_prior();
        assert!(m.file.is_prior);
        assert_eq!(m.file.family, "power");
        let p = m.predict([3.0e6, 4.0e5, 1.2e4]).unwrap();
        assert!(p.length_mm > 0.0 && p.width_mm > 0.0);
    }

    #[test]
    fn bad_model_files_name_the_field() {
        let mut file: ModelFile = serde_json::from_str(prior::EMBEDDED_PRIOR_JSON).unwrap();
        file.family = "cubic".into();
        let e = Model::from_file(file.clone(), Path::new("m.json")).unwrap_err();
        assert!(e.to_string().contains("family 'cubic'"), "{e}");
        file.family = "power".into();
        file.parameters["length"]["ix_exponent"] = serde_json::json!("a");
        let e = Model::from_file(file.clone(), Path::new("m.json")).unwrap_err();
        assert!(
            e.to_string().contains("parameters.length.ix_exponent"),
            "{e}"
        );
        file.features.ix = "kg_m2".into();
        let e = Model::from_file(file, Path::new("m.json")).unwrap_err();
        assert!(e.to_string().contains("units"), "{e}");
        assert!(e.is_user_error());
    }
}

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
pub mod gpr;
pub mod linear;
pub mod power;
pub mod prior;
pub mod quadratic;
pub mod standardize;
pub mod synthetic;

use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The `format` tag of a model file.
pub const MODEL_FORMAT: &str = "heft-perception-model";
/// The current model file version.
pub const MODEL_VERSION: u32 = 1;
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
}

/// A loaded model: its file and the code that evaluates it.
#[derive(Debug)]
pub struct Model {
    /// The file it came from (or was built as).
    pub file: ModelFile,
    /// The evaluator.
    pub eval: Box<dyn PerceptionModel>,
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
        check_predictions(eval.as_ref()).map_err(|m| bad(format!("parameters: {m}")))?;
        Ok(Model { file, eval })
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

    /// The embedded default: the dynamic-touch prior (see [`prior`]).
    #[expect(
        clippy::expect_used,
        reason = "the embedded prior is parsed and loaded by a unit test"
    )]
    pub fn default_prior() -> Self {
        let file: ModelFile = serde_json::from_str(prior::EMBEDDED_PRIOR_JSON)
            .expect("embedded prior parses (tested)");
        Self::from_file(file, Path::new("<embedded default-prior.json>"))
            .expect("embedded prior loads (tested)")
    }

    /// Predicts, see [`PerceptionModel::predict`].
    pub fn predict(&self, features: [f64; 3]) -> Result<Perceived> {
        self.eval.predict(features)
    }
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

/// Refuses a model whose predictions for the prior's reference plates
/// ([`prior::samples`], 150–700 mm long, 60–450 mm wide) are not finite, are
/// larger than [`MAX_PREDICTED_MM`] in magnitude, or have non-finite
/// gradients: coefficients no fit of real responses gives, which would only
/// make the optimizer fail. A model may decline a plate outside its domain
/// (an error from `predict`).
fn check_predictions(eval: &dyn PerceptionModel) -> std::result::Result<(), String> {
    let samples = prior::samples().map_err(|e| e.to_string())?;
    for s in &samples {
        let Ok(p) = eval.predict(s.mass.features()) else {
            continue;
        };
        let sane = |v: f64| v.is_finite() && v.abs() <= MAX_PREDICTED_MM;
        if !(sane(p.length_mm)
            && sane(p.width_mm)
            && p.d_length.iter().chain(&p.d_width).all(|g| g.is_finite()))
        {
            return Err(format!(
                "the model predicts {:.4e} × {:.4e} mm (gradients {:?}, {:?}) for a {} × {} mm reference plate; a shape perception model must predict finite sizes of at most {MAX_PREDICTED_MM} mm with finite gradients",
                p.length_mm, p.width_mm, p.d_length, p.d_width, s.size_mm[0], s.size_mm[1]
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
    fn default_prior_loads_and_is_marked_prior() {
        let m = Model::default_prior();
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

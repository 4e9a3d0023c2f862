//! The bodies of the API's requests: JSON, unknown fields refused, every
//! number range-checked where it is used (by the same checks as the
//! command line's flags).
//!
//! # Units
//! mm, g, handle frame (a model's handle point in its own units).

use crate::design::{DesignObjective, Rounding};
use crate::error::{Error, Result};
use serde::Deserialize;

/// `POST /api/sessions/{id}/design`.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct DesignBody {
    /// The page's request counter: a request with a lower `seq` than one the
    /// session has already received is superseded (409); default none (a
    /// request without one is never superseded).
    #[serde(default)]
    pub seq: Option<u64>,
    /// What the controller should feel like.
    pub target: TargetBody,
    /// The bound Ω `[x_min, x_max, y_min, y_max]`, mm; default none for a
    /// size target, [`crate::app::DEFAULT_BOUND`] for a template or model.
    #[serde(default)]
    pub bound_mm: Option<[f64; 4]>,
    /// The controller outline for a size target; default `paper-frame`.
    #[serde(default)]
    pub outline: Option<String>,
    /// Plate material; default `mdf-5.5`.
    #[serde(default)]
    pub material: Option<String>,
    /// Ball weight; default `lead-9`.
    #[serde(default)]
    pub weight: Option<String>,
    /// How a laser-cut plate holds its balls, `glue` or `press`; default glue.
    #[serde(default)]
    pub fit: crate::material::Fit,
    /// Mass limit, g; default 150.
    #[serde(default)]
    pub max_mass_g: Option<f64>,
    /// Rounding; default `multi-start`.
    #[serde(default)]
    pub rounding: Option<Rounding>,
    /// Objective, `{"kind": "cost"}` or `{"kind": "lightest",
    /// "tolerance_mm": 2}`; default cost.
    #[serde(default)]
    pub objective: Option<DesignObjective>,
    /// The perception model; default the embedded prior.
    #[serde(default)]
    pub model: ModelChoice,
    /// Units of an uploaded OBJ or STL, `mm`, `cm` or `m`; default the
    /// format's.
    #[serde(default)]
    pub units: Option<String>,
    /// When the target is unreachable, also work out what it would take
    /// (a larger outline, a higher mass limit), and analyse the swung plate
    /// and keep it strong: slower, for the last request of a drag; default
    /// false.
    #[serde(default)]
    pub explain: bool,
    /// With `explain`: draw the swung plate's averaged stress in the
    /// preview (`id="stress-map"`); default false.
    #[serde(default)]
    pub stress_map: bool,
    /// `mirror` or `none` (an asymmetric design, its centre of mass off the
    /// handle axis); default mirror.
    #[serde(default)]
    pub symmetry: crate::outline::Symmetry,
}

/// The target of a design request.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum TargetBody {
    /// `{"size": {"length_mm": 300, "width_mm": 160}}`, with
    /// `"offset_mm": 25` for an asymmetric design.
    Size {
        /// Perceived length, mm.
        length_mm: f64,
        /// Perceived width, mm.
        width_mm: f64,
        /// Perceived lateral offset of the centre of mass, mm (`+x`), with
        /// symmetry none; default none (0).
        #[serde(default)]
        offset_mm: Option<f64>,
    },
    /// `{"template": "sword"}`.
    Template(String),
    /// `{"upload": {"id": "u1", "handle_node": "grip"}}`, or with
    /// `"handle": {"point": […], "axis": […], "normal": […]}`.
    Upload {
        /// The upload's id.
        id: String,
        /// The part that is the handle.
        #[serde(default)]
        handle_node: Option<String>,
        /// The handle given explicitly, in model units.
        #[serde(default)]
        handle: Option<HandleBody>,
    },
}

/// A handle given by a point and two directions, model units.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct HandleBody {
    /// Handle centre.
    pub point: [f64; 3],
    /// Direction of the handle axis (+y).
    pub axis: [f64; 3],
    /// Normal of the plate (+z).
    pub normal: [f64; 3],
}

/// Which perception model predicts.
#[derive(Debug, Clone, Default, Deserialize, PartialEq)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum ModelChoice {
    /// `"prior"`: the default model, the paper-consistent prior.
    #[default]
    Prior,
    /// `"true_size"`: the true-size prior.
    TrueSize,
    /// `{"file": "name.json"}`: a file of the server's `--models DIR`, by name.
    File(String),
    /// `{"upload": "m1"}`: a model JSON uploaded to the session.
    Upload(String),
}

/// `POST /api/sessions/{id}/check`.
#[derive(Debug, Clone, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CheckBody {
    /// Laser kerf, mm; default 0.
    #[serde(default)]
    pub kerf_mm: f64,
    /// Machine bed `[width, height]`, mm; default the material's (600 × 400
    /// for a laser-cut plate, the default printer's for a printed one).
    #[serde(default)]
    pub bed_mm: Option<[f64; 2]>,
    /// A built-in printer whose bed the part must fit (overrides `bed_mm`).
    #[serde(default)]
    pub printer: Option<String>,
    /// Smallest web, mm; default the design's.
    #[serde(default)]
    pub min_web_mm: Option<f64>,
    /// Smallest distance from a cut to the outline, mm; default the design's.
    #[serde(default)]
    pub margin_mm: Option<f64>,
    /// Mass limit, g; default the design's.
    #[serde(default)]
    pub max_mass_g: Option<f64>,
}

/// Parses a JSON body, naming the line, column and field of a mistake.
pub fn parse<'a, T: Deserialize<'a>>(bytes: &'a [u8], what: &str) -> Result<T> {
    serde_json::from_slice(bytes).map_err(|e| {
        Error::invalid(
            format!("{what} body"),
            format!("line {} column {}: {e}", e.line(), e.column()),
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_minimal_body_takes_the_defaults() {
        let b: DesignBody = parse(
            br#"{"target": {"size": {"length_mm": 300, "width_mm": 160}}}"#,
            "design",
        )
        .unwrap();
        assert_eq!(b.seq, None);
        assert_eq!(b.model, ModelChoice::Prior);
        assert!(!b.explain);
    }

    #[test]
    fn unknown_fields_are_named() {
        let e = parse::<DesignBody>(
            br#"{"target": {"template": "sword"}, "bond_mm": [0,1,0,1]}"#,
            "design",
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("bond_mm") && e.contains("line 1"), "{e}");
    }

    #[test]
    fn every_model_choice_parses() {
        for (text, want) in [
            (r#""prior""#, ModelChoice::Prior),
            (r#""true_size""#, ModelChoice::TrueSize),
            (r#"{"file": "a.json"}"#, ModelChoice::File("a.json".into())),
            (r#"{"upload": "m1"}"#, ModelChoice::Upload("m1".into())),
        ] {
            assert_eq!(
                parse::<ModelChoice>(text.as_bytes(), "model").unwrap(),
                want
            );
        }
    }
}

//! The records of `design.json` besides the controller: units, the ball
//! weight, what was asked for (the request) and what the optimizer found
//! (the outcome: cost terms per stage, reachability, solver diagnostics).
//!
//! # Units
//! Lengths mm, mass g, moments of inertia g·mm², static moments g·mm,
//! densities g/cm³.

use super::run::{
    CostRecord, DiagnosticsRecord, OptionsRecord, RoundingRecord, StartRecord, WhatItTakesRecord,
};
use crate::outline::ShapeSize;
use serde::{Deserialize, Serialize};

/// Units of every quantity in the file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct UnitsRecord {
    /// `mm`.
    pub length: String,
    /// `g`.
    pub mass: String,
    /// `g_mm2`.
    pub moment_of_inertia: String,
    /// `g_mm`.
    pub static_moment: String,
    /// `g_per_cm3`.
    pub density: String,
}

impl Default for UnitsRecord {
    fn default() -> Self {
        UnitsRecord {
            length: "mm".into(),
            mass: "g".into(),
            moment_of_inertia: "g_mm2".into(),
            static_moment: "g_mm".into(),
            density: "g_per_cm3".into(),
        }
    }
}

/// The weight record: the ball and the mass of one.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WeightRecord {
    /// Name, e.g. `lead-9`.
    pub name: String,
    /// Ball diameter, mm; none for a hex nut.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub diameter_mm: Option<f64>,
    /// Ball density, g/cm³; none for a hex nut.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub density_g_per_cm3: Option<f64>,
    /// A hex nut's size and mass; none for a ball.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hex_nut: Option<crate::material::HexNut>,
    /// A shot fill's cavity, metal and packing; none for a ball.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shot_fill: Option<crate::material::ShotFill>,
    /// Mass of one weight, g.
    pub mass_g: f64,
}

impl WeightRecord {
    /// The record of `w`.
    pub fn of(w: &crate::material::Weight) -> Self {
        let mut r = WeightRecord {
            name: w.name.clone(),
            diameter_mm: None,
            density_g_per_cm3: None,
            hex_nut: None,
            shot_fill: None,
            mass_g: w.mass_g(),
        };
        match w.shape {
            crate::material::WeightShape::Ball {
                diameter_mm,
                density_g_per_cm3,
            } => {
                r.diameter_mm = Some(diameter_mm);
                r.density_g_per_cm3 = Some(density_g_per_cm3);
            }
            crate::material::WeightShape::HexNut(n) => r.hex_nut = Some(n),
            crate::material::WeightShape::Shot(f) => r.shot_fill = Some(f),
        }
        r
    }

    /// The weight this record describes; the message names the field a
    /// ball or a nut lacks or should not have.
    pub fn checked(&self) -> std::result::Result<crate::material::Weight, String> {
        let shape = match (
            self.diameter_mm,
            self.density_g_per_cm3,
            self.hex_nut,
            self.shot_fill,
        ) {
            (None, None, Some(n), None) => crate::material::WeightShape::HexNut(n),
            (None, None, None, Some(f)) => crate::material::WeightShape::Shot(f),
            (Some(diameter_mm), Some(density_g_per_cm3), None, None) => {
                crate::material::WeightShape::Ball {
                    diameter_mm,
                    density_g_per_cm3,
                }
            }
            _ => {
                return Err(
                    "a weight is a ball (diameter_mm and density_g_per_cm3), a hex_nut or a shot_fill, one of them"
                        .into(),
                )
            }
        };
        Ok(crate::material::Weight {
            name: self.name.clone(),
            shape,
            cell_size_mm: None,
            description: String::new(),
            source: String::new(),
        })
    }

    /// The weight this record describes, as loaded (a loaded document's
    /// record is [`WeightRecord::checked`]; an unchecked one lacking a
    /// ball's fields reads them as 0).
    pub fn weight(&self) -> crate::material::Weight {
        self.checked().unwrap_or_else(|_| {
            crate::material::Weight::ball(
                &self.name,
                self.diameter_mm.unwrap_or(0.0),
                self.density_g_per_cm3.unwrap_or(0.0),
            )
        })
    }
}

/// The model used.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModelRecord {
    /// Its name.
    pub name: String,
    /// Its family.
    pub family: String,
    /// True when it is a prior, not fitted to people.
    pub is_prior: bool,
    /// The file it was loaded from, or `embedded`.
    pub source: String,
    /// Its provenance, as in the model file.
    pub provenance: serde_json::Value,
}

impl ModelRecord {
    /// What the model was made from, for every place a user reads it: a
    /// prior from the literature, a fit to synthetic (simulated) responses,
    /// or a fit to measurements of people.
    pub fn basis(&self) -> ModelBasis {
        if self.is_prior {
            ModelBasis::Prior
        } else if self
            .provenance
            .get("synthetic")
            .and_then(serde_json::Value::as_bool)
            == Some(true)
        {
            ModelBasis::Synthetic
        } else {
            ModelBasis::Measured
        }
    }
}

impl ModelRecord {
    /// Whether the model is the paper-consistent prior (its provenance
    /// names that derivation).
    pub fn is_paper_consistent(&self) -> bool {
        self.provenance.get("derivation").and_then(|v| v.as_str())
            == Some("heft::app::paper_prior::derive")
    }

    /// Where a prior comes from, in words: inferred from the paper's
    /// results (the paper-consistent prior) or from the dynamic-touch
    /// literature (the true-size prior).
    pub fn prior_origin(&self) -> &'static str {
        if self.is_paper_consistent() {
            "inferred from the paper's published results"
        } else {
            "from the dynamic-touch literature"
        }
    }
}

/// What a perception model was made from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ModelBasis {
    /// A prior from the dynamic-touch literature, not measured on people.
    Prior,
    /// Fitted to synthetic responses (simulated participants).
    Synthetic,
    /// Fitted to responses of people.
    Measured,
}

/// Cost terms after each stage.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StageCosts {
    /// Weight placement, continuous optimum (before rounding).
    pub placement_continuous: CostRecord,
    /// Weight placement rounded by the paper's threshold at 0.5.
    pub placement_threshold: CostRecord,
    /// Weight placement rounded by threshold plus local search over flips.
    pub placement_local_search: CostRecord,
    /// Which rounding the design kept.
    pub placement_rounding: RoundingRecord,
    /// Flips the local search made.
    pub local_search_flips: usize,
    /// After inner carving.
    pub carving: CostRecord,
    /// After flip refinement with carving in the loop: the final design.
    pub refined: CostRecord,
    /// Flips the refinement accepted.
    pub refine_flips: usize,
    /// Carvings the refinement evaluated: candidates carved near their
    /// move, and designs carved whole (solved, or looked up when another
    /// start or round had met the same balls).
    pub refine_candidates: usize,
    /// Every rounding start, carved and refined (the kept design is the one
    /// of lowest cost); empty in files written before there were several.
    #[serde(default)]
    pub starts: Vec<StartRecord>,
    /// With the `lightest` objective: the aim point of the kept design (the
    /// stage costs above are relative to it; `refined` is relative to the
    /// target).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub aim: Option<ShapeSize>,
    /// With the `lightest` objective: the aim points whose layout failed,
    /// each with its error (the others were compared); absent when none.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub skipped_aims: Vec<String>,
}

/// Solver diagnostics of each stage.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SolverRecord {
    /// Weight placement.
    pub placement: DiagnosticsRecord,
    /// Inner carving (its last solve).
    pub carving: DiagnosticsRecord,
    /// Inner carving solves (minimum-feature re-solves included).
    pub carving_rounds: usize,
    /// Reachable-range solves: min L, max L, min W, max W.
    pub reach: Vec<DiagnosticsRecord>,
}

/// Whether the target is reachable and the outline's ranges.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Reachability {
    /// True when the design is predicted within `tolerance_mm` of the target
    /// in both length and width.
    pub reachable: bool,
    /// The tolerance, mm (1).
    pub tolerance_mm: f64,
    /// `[min, max]` perceived length this outline can be made to feel like
    /// within the mass limit, mm.
    pub length_mm: [f64; 2],
    /// `[min, max]` perceived width, mm.
    pub width_mm: [f64; 2],
    /// `[min, max]` perceived lateral offset, mm, of an asymmetric design.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub offset_mm: Option<[f64; 2]>,
    /// The reachable region: a convex polygon of `(length, width)` points,
    /// mm, counter-clockwise from the longest; empty in files written
    /// before it was computed.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub region_mm: Vec<[f64; 2]>,
    /// How the ranges and the region were found.
    pub method: String,
    /// What to do when unreachable.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hint: Option<String>,
    /// When unreachable: the outline scale and the mass limit that would
    /// reach the target.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub what_it_would_take: Option<WhatItTakesRecord>,
}

/// Where the target and the controller's outline came from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TargetSource {
    /// `size` (`--target-size`), `template` or `model` (a 3D file).
    pub kind: String,
    /// The template's name or the model's path.
    pub name: String,
    /// The user's bound Ω `[x_min, x_max, y_min, y_max]`, mm, if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bound_mm: Option<[f64; 4]>,
    /// How the target outline became the controller's (`bbw`, `scale`, `none`) and its diagnostics.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub deformation: Option<serde_json::Value>,
    /// Offset of the target's centre of area from the handle axis, mm.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub asymmetry_mm: Option<f64>,
    /// Warnings given to the user.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub warnings: Vec<String>,
}

/// What the design was asked for.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Request {
    /// The target perceived shape (absent for a controller made without
    /// one, such as the calibration kit's).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub target: Option<ShapeSize>,
    /// The target's perceived lateral offset of the centre of mass from the
    /// handle axis, mm (`+x`), of an asymmetric design (absent: symmetric).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub target_offset_mm: Option<f64>,
    /// Where the target came from (absent for `--target-size` alone).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub target_source: Option<TargetSource>,
    /// The options of the run: the cost, the mass limit, the grid and the
    /// feature sizes the controller was made with.
    pub options: OptionsRecord,
    /// The perception model used.
    pub model: ModelRecord,
}

/// What the run found: the prediction, and for an optimized design its costs, reachability and solver diagnostics.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunResult {
    /// The perceived shape the model predicts for the controller.
    pub predicted: ShapeSize,
    /// The model's uncertainty of `predicted`, `[length, width]` mm: a
    /// prior's stated error, or a fitted model's leave-one-out RMS errors
    /// (absent when the model states none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub predicted_uncertainty_mm: Option<[f64; 2]>,
    /// The perceived lateral offset of the centre of mass the model predicts,
    /// mm, for an asymmetric design (absent: symmetric, or a model without an
    /// offset output).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub predicted_offset_mm: Option<f64>,
    /// The plate swung flat, clamped over the handle: deflection, stress,
    /// safety factor and first mode (absent for a material without
    /// mechanics, and in a design made before the analysis).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub structure: Option<crate::structure::Structure>,
    /// What keeping the strength took the optimizer (absent when the
    /// first design was strong enough).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub strengthening: Option<crate::structure::Strengthening>,
    /// Cost terms after each stage (absent when not optimized).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub costs: Option<StageCosts>,
    /// Reachability (absent when not optimized).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reachable: Option<Reachability>,
    /// Solver diagnostics (absent when not optimized).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub solver: Option<SolverRecord>,
}

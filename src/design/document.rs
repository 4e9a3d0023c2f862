//! `design.json`: the contract every later stage reads (checks, exporters,
//! the assembly sheet). Plain data; all coordinates in the handle frame, mm.
//!
//! # Units
//! Lengths mm, mass g, moments of inertia g·mm², static moments g·mm,
//! densities g/cm³; the `units` object of the file says so.

use super::cost::CostTerms;
use super::pipeline::{DesignOptions, Rounding};
use super::solver::SolveDiagnostics;
use crate::error::{Error, Result};
use crate::mass::MassProperties;
use crate::material::Material;
use crate::target::{Handle, ShapeSize};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The `format` tag of a design file.
pub const DESIGN_FORMAT: &str = "heft-design";
/// The current design file version.
pub const DESIGN_VERSION: u32 = 1;
/// Largest design file heft reads, bytes.
const MAX_DESIGN_BYTES: u64 = 256 << 20;

/// Units of every quantity in the file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Units {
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

impl Default for Units {
    fn default() -> Self {
        Units {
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
    /// Ball diameter, mm.
    pub diameter_mm: f64,
    /// Density, g/cm³.
    pub density_g_per_cm3: f64,
    /// Mass of one ball, g.
    pub mass_g: f64,
}

impl WeightRecord {
    /// The ball this record describes.
    pub fn ball(&self) -> crate::material::Weight {
        crate::material::Weight {
            name: self.name.clone(),
            diameter_mm: self.diameter_mm,
            density_g_per_cm3: self.density_g_per_cm3,
            description: String::new(),
        }
    }
}

/// State of a grid cell.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CellState {
    /// Holds a ball in a socket.
    Ball,
    /// Carved by a centred square.
    Carved,
    /// Left solid.
    Solid,
}

/// One grid cell.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Cell {
    /// Index in `cells`.
    pub id: usize,
    /// Index of its mirrored pair.
    pub pair: usize,
    /// Centre, mm.
    pub center_mm: [f64; 2],
    /// Side, mm (10).
    pub size_mm: f64,
    /// State.
    pub state: CellState,
    /// Carving ratio `β` (carved area / cell area); 0 unless carved.
    pub carve_ratio: f64,
}

/// A square hole as cut.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Hole {
    /// The cell it is in.
    pub cell: usize,
    /// Centre, mm.
    pub center_mm: [f64; 2],
    /// Side, mm.
    pub side_mm: f64,
}

/// A circular socket as cut (a through hole the ball is pressed into).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Socket {
    /// The cell it is in.
    pub cell: usize,
    /// Centre, mm.
    pub center_mm: [f64; 2],
    /// Diameter, mm (ball plus clearance).
    pub diameter_mm: f64,
}

/// A ball, centred on the plate's mid-plane.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Ball {
    /// Number on the assembly sheet, from 1.
    pub number: usize,
    /// The cell it is in.
    pub cell: usize,
    /// Centre, mm.
    pub center_mm: [f64; 2],
    /// Diameter, mm.
    pub diameter_mm: f64,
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

/// Cost terms after each stage.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StageCosts {
    /// Weight placement, continuous optimum (before rounding).
    pub placement_continuous: CostTerms,
    /// Weight placement rounded by the paper's threshold at 0.5.
    pub placement_threshold: CostTerms,
    /// Weight placement rounded by threshold plus local search over flips.
    pub placement_local_search: CostTerms,
    /// Which rounding the design kept.
    pub placement_rounding: Rounding,
    /// Flips the local search made.
    pub local_search_flips: usize,
    /// After inner carving.
    pub carving: CostTerms,
    /// After flip refinement with carving in the loop: the final design.
    pub refined: CostTerms,
    /// Flips the refinement accepted.
    pub refine_flips: usize,
    /// Candidate carvings the refinement solved.
    pub refine_candidates: usize,
}

/// Solver diagnostics of each stage.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SolverRecord {
    /// Weight placement.
    pub placement: SolveDiagnostics,
    /// Inner carving (its last solve).
    pub carving: SolveDiagnostics,
    /// Inner carving solves (minimum-feature re-solves included).
    pub carving_rounds: usize,
    /// Reachable-range solves: min L, max L, min W, max W.
    pub reach: Vec<SolveDiagnostics>,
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
    /// How the ranges were found.
    pub method: String,
    /// What to do when unreachable.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hint: Option<String>,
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

/// A controller design, as written to `design.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Design {
    /// [`DESIGN_FORMAT`].
    pub format: String,
    /// [`DESIGN_VERSION`].
    pub version: u32,
    /// heft's version that wrote it.
    pub generator: String,
    /// Units of every quantity.
    pub units: Units,
    /// The target shape.
    pub target: ShapeSize,
    /// Where the target came from (absent for `--target-size` alone).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub target_source: Option<TargetSource>,
    /// The plate material.
    pub material: Material,
    /// The ball weight.
    pub weight: WeightRecord,
    /// Where the outline came from.
    pub outline_name: String,
    /// The outline, counter-clockwise `[x, y]`, mm.
    pub outline: Vec<[f64; 2]>,
    /// The handle, centred on the origin.
    pub handle: Handle,
    /// Every grid cell.
    pub cells: Vec<Cell>,
    /// Square holes as cut.
    pub holes: Vec<Hole>,
    /// Ball sockets as cut.
    pub sockets: Vec<Socket>,
    /// Balls.
    pub balls: Vec<Ball>,
    /// Mass properties of exactly this geometry: plate minus holes and
    /// sockets, plus the balls at mid-thickness.
    pub mass_properties: MassProperties,
    /// Predicted perceived shape.
    pub predicted: ShapeSize,
    /// The perception model used.
    pub model: ModelRecord,
    /// The options of the run.
    pub options: DesignOptions,
    /// Cost terms after each stage (absent for controllers not optimized,
    /// such as the calibration kit's).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub costs: Option<StageCosts>,
    /// Reachability (absent when not optimized).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reachable: Option<Reachability>,
    /// Solver diagnostics (absent when not optimized).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub solver: Option<SolverRecord>,
}

impl Design {
    /// Whether the design reaches its target (false when not optimized).
    pub fn is_reachable(&self) -> bool {
        self.reachable.as_ref().is_some_and(|r| r.reachable)
    }
}

impl Design {
    /// The design as pretty JSON.
    pub fn to_json(&self) -> String {
        let mut s = serde_json::to_string_pretty(self).expect("a design serializes");
        s.push('\n');
        s
    }

    /// Parses a design file's text; `origin` names it in errors.
    pub fn from_json(text: &str, origin: &Path) -> Result<Self> {
        let value: serde_json::Value = serde_json::from_str(text).map_err(|e| {
            Error::bad_file(
                origin,
                format!("line {} column {}: {e}", e.line(), e.column()),
            )
        })?;
        match value.get("format").and_then(|f| f.as_str()) {
            Some(DESIGN_FORMAT) => {}
            other => {
                return Err(Error::bad_file(
                    origin,
                    format!("format is {other:?}, expected \"{DESIGN_FORMAT}\""),
                ))
            }
        }
        match value.get("version").and_then(|v| v.as_u64()) {
            Some(v) if v == DESIGN_VERSION as u64 => {}
            other => {
                return Err(Error::bad_file(
                    origin,
                    format!("version is {other:?}, expected {DESIGN_VERSION}"),
                ))
            }
        }
        serde_json::from_value(value).map_err(|e| Error::bad_file(origin, e.to_string()))
    }

    /// Reads `design.json`.
    pub fn load(path: &Path) -> Result<Self> {
        Self::from_json(&crate::io::read_user_file(path, MAX_DESIGN_BYTES)?, path)
    }

    /// Mass properties recomputed from the cut geometry (outline, holes,
    /// sockets, balls), independently of the optimizer's bookkeeping.
    pub fn geometry_mass_properties(&self) -> MassProperties {
        MassProperties::cut_plate(
            &self.outline,
            self.holes.iter().map(|h| (h.center_mm, h.side_mm)),
            self.sockets.iter().map(|s| (s.center_mm, s.diameter_mm)),
            self.material.thickness_mm,
            self.material.density_g_per_mm3(),
            self.balls.iter().map(|b| b.center_mm),
            &self.weight.ball(),
        )
    }
}

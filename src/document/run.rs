//! The records of a run in `design.json`: the options a controller was made
//! with, the cost terms after each stage, every rounding start, the solver's
//! diagnostics and what would reach an unreachable target.
//!
//! These are the file's own types. The optimizer has its own (options,
//! cost terms, diagnostics) and the application converts them into these in
//! one place (`app::assemble`), so a change inside the optimizer does not
//! change the file, and the file is read without the optimizer.
//!
//! # Units
//! Lengths mm, mass g; `w_shape` 1/mm², `w_mass` 1/g; costs as in the paper's
//! Eq. 7 (mm² and g weighted).

use crate::error::{Field, Result};
use serde::{Deserialize, Serialize};

/// The options of the run: the cost's weights, the mass limit, the grid and
/// the feature sizes the controller was made with.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OptionsRecord {
    /// Shape weight `w_S`, 1/mm².
    pub w_shape: f64,
    /// Mass weight `w_m`, 1/g.
    pub w_mass: f64,
    /// Mass limit, g.
    pub max_mass_g: f64,
    /// Smallest square side that is cut, mm.
    pub min_feature_mm: f64,
    /// Largest carving ratio `β`.
    pub max_carve_ratio: f64,
    /// Smallest web between neighbouring cuts, mm.
    pub min_web_mm: f64,
    /// The grid.
    pub grid: GridRecord,
    /// How the continuous weight placement became balls.
    pub rounding: RoundingRecord,
    /// Whether flip refinement with carving in the loop ran.
    pub refine: bool,
    /// The solver's limits.
    pub solver: SolverLimitsRecord,
    /// What was optimized; the cost when absent.
    #[serde(default)]
    pub objective: ObjectiveRecord,
}

/// The grid of cells.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GridRecord {
    /// Cell side, mm.
    pub cell_size_mm: f64,
    /// Smallest distance from a cell to the outline and to the handle, mm.
    pub margin_mm: f64,
    /// `none` for an asymmetric design, whose cells are each a group of
    /// their own (absent: `mirror`, mirrored pairs).
    #[serde(default, skip_serializing_if = "crate::outline::Symmetry::is_mirror")]
    pub symmetry: crate::outline::Symmetry,
}

/// The solver's limits.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolverLimitsRecord {
    /// Most outer (SQP) iterations.
    pub max_iterations: usize,
    /// Relative decrease of the cost that counts as converged.
    pub tolerance: f64,
}

/// How the continuous weight placement became balls.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum RoundingRecord {
    /// A ball where `α ≥ 0.5` (the paper's).
    Threshold,
    /// The threshold, then single flips and swaps while the cost falls.
    LocalSearch,
    /// Several rounding starts, each carved and refined; the cheapest kept.
    #[default]
    MultiStart,
}

/// What was optimized.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case", tag = "kind")]
pub enum ObjectiveRecord {
    /// The paper's cost `E = w_S (E_L + E_W) + w_m m` (Eq. 7).
    #[default]
    Cost,
    /// The lightest design predicted within `tolerance_mm` of the target.
    Lightest {
        /// Tolerance in length and in width, mm.
        tolerance_mm: f64,
    },
}

impl OptionsRecord {
    /// Checks every option's range (`crate::limits`), naming the option.
    pub fn validate(&self) -> Result<()> {
        use crate::limits as l;
        l::check(Field::Margin, self.grid.margin_mm, l::MARGIN_MM)?;
        l::check(Field::CellSize, self.grid.cell_size_mm, l::CELL_SIZE_MM)?;
        l::check(Field::WShape, self.w_shape, l::W_SHAPE)?;
        l::check(Field::WMass, self.w_mass, l::W_MASS)?;
        l::check(Field::MaxMass, self.max_mass_g, l::MAX_MASS_G)?;
        l::check(Field::MinFeature, self.min_feature_mm, l::MIN_FEATURE_MM)?;
        l::check(
            Field::MaxCarveRatio,
            self.max_carve_ratio,
            l::MAX_CARVE_RATIO,
        )?;
        l::check(Field::MinWeb, self.min_web_mm, l::MIN_WEB_MM)?;
        if let ObjectiveRecord::Lightest { tolerance_mm } = self.objective {
            l::check(Field::Tolerance, tolerance_mm, l::TOLERANCE_MM)?;
        }
        l::check_count(
            Field::MaxIterations,
            self.solver.max_iterations,
            l::MAX_ITERATIONS,
        )?;
        Ok(())
    }
}

/// The cost terms of a design.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CostRecord {
    /// `E_L = (L − L_target)²`, mm².
    pub e_length_mm2: f64,
    /// `E_W = (W − W_target)²`, mm².
    pub e_width_mm2: f64,
    /// `E_m = m`, g.
    pub e_mass_g: f64,
    /// `E = w_S (E_L + E_W + E_O) + w_m E_m`.
    pub total: f64,
    /// Predicted perceived length, mm.
    pub length_mm: f64,
    /// Predicted perceived width, mm.
    pub width_mm: f64,
    /// `E_O = (O − O_target)²`, mm², of an asymmetric design.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub e_offset_mm2: Option<f64>,
    /// Predicted perceived lateral offset, mm, of an asymmetric design.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub offset_mm: Option<f64>,
}

/// Where one rounding start ended after inner carving and flip refinement.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StartRecord {
    /// The start: `threshold`, `local search` or `relaxation`, joined by
    /// ` = ` when they gave the same balls.
    pub start: String,
    /// Cost `E` after refinement.
    pub cost: f64,
    /// Mass after refinement, g.
    pub mass_g: f64,
    /// Balls after refinement.
    pub balls: usize,
    /// Refinement candidates whose carving failed in a solver and were left
    /// out (written when any did).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub failed_carvings: usize,
    /// The first failed carving's error (written when any failed).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub carving_failure: Option<String>,
}

fn is_zero(n: &usize) -> bool {
    *n == 0
}

/// How a solve stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SolveStatusRecord {
    /// The cost stopped decreasing within the tolerance.
    Converged,
    /// No step could be found that decreases the cost.
    Stalled,
    /// The iteration limit was reached.
    MaxIterations,
}

impl SolveStatusRecord {
    /// How the solve stopped, in words.
    pub fn describe(self) -> &'static str {
        match self {
            SolveStatusRecord::Converged => "converged",
            SolveStatusRecord::Stalled => "stalled (no step decreased the cost)",
            SolveStatusRecord::MaxIterations => "stopped at its iteration limit",
        }
    }
}

/// One solve's diagnostics.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DiagnosticsRecord {
    /// Objective at the solution.
    pub cost: f64,
    /// Outer iterations (accepted and rejected steps).
    pub iterations: usize,
    /// QP subproblems solved.
    pub qp_solves: usize,
    /// How it stopped.
    pub status: SolveStatusRecord,
    /// Cost decrease the last subproblem predicted; `null` when no
    /// subproblem was solved (nothing free to move).
    #[serde(default)]
    pub last_predicted_decrease: Option<f64>,
    /// Mass at the solution, g.
    pub mass_g: f64,
}

/// What would reach an unreachable target.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WhatItTakesRecord {
    /// The outline scaled by this factor beyond the handle's ends (the
    /// handle kept) reaches the target within the same mass limit; `null`
    /// when no scale searched does.
    pub outline_scale: Option<f64>,
    /// This mass limit reaches the target with the same outline, g; `null`
    /// when no limit searched does.
    pub max_mass_g: Option<f64>,
    /// How it was found.
    pub method: String,
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use crate::error::Error;

    fn options() -> OptionsRecord {
        OptionsRecord {
            w_shape: 1.0,
            w_mass: 0.02,
            max_mass_g: 150.0,
            min_feature_mm: 2.0,
            max_carve_ratio: 0.81,
            min_web_mm: 1.0,
            grid: GridRecord {
                cell_size_mm: 10.0,
                margin_mm: 5.0,
                symmetry: crate::outline::Symmetry::Mirror,
            },
            rounding: RoundingRecord::MultiStart,
            refine: true,
            solver: SolverLimitsRecord {
                max_iterations: 200,
                tolerance: 1e-10,
            },
            objective: ObjectiveRecord::Cost,
        }
    }

    #[test]
    fn each_option_out_of_range_is_named() {
        assert!(options().validate().is_ok());
        type Edit = fn(&mut OptionsRecord);
        let cases: [(Edit, Field); 7] = [
            (|o| o.max_mass_g = 0.0, Field::MaxMass),
            // A design.json's margin was refused only later, as a flag.
            (|o| o.grid.margin_mm = -5.0, Field::Margin),
            (|o| o.grid.cell_size_mm = 0.0, Field::CellSize),
            (|o| o.w_shape = f64::NAN, Field::WShape),
            (|o| o.max_carve_ratio = 1.5, Field::MaxCarveRatio),
            (|o| o.solver.max_iterations = 0, Field::MaxIterations),
            (
                |o| o.objective = ObjectiveRecord::Lightest { tolerance_mm: 0.0 },
                Field::Tolerance,
            ),
        ];
        for (edit, field) in cases {
            let mut o = options();
            edit(&mut o);
            match o.validate() {
                Err(Error::InvalidInput { field: f, .. }) => assert_eq!(f, field),
                other => panic!("{field:?}: {other:?}"),
            }
        }
    }

    #[test]
    fn records_read_what_they_write() {
        let o = options();
        let text = serde_json::to_string(&o).unwrap();
        assert!(text.contains(r#""rounding":"multi-start""#), "{text}");
        assert!(text.contains(r#""objective":{"kind":"cost"}"#), "{text}");
        assert_eq!(serde_json::from_str::<OptionsRecord>(&text).unwrap(), o);
    }
}

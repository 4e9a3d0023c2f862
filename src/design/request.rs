//! What a design run is asked and what it answers: its options (with their
//! defaults), the request, the stage timings, the optimized layout
//! ([`Optimized`]), every rounding start's outcome and what would reach an
//! unreachable target. The types every module of the pipeline shares; they
//! use none of its stages' modules but the records the stages return.
//!
//! # Units
//! mm, g; `w_shape` 1/mm², `w_mass` 1/g.

use super::cost::{CostTerms, DEFAULT_W_MASS, DEFAULT_W_SHAPE};
use super::grid::{Grid, GridOptions};
use super::solver::SolverOptions;
use super::stages::placement::Placement;
use super::stages::{reach, refine};
use crate::error::{Field, Result};
use crate::material::{Material, Weight};
use crate::outline::Symmetry;
use crate::outline::{Outline, ShapeSize};
use crate::perception::Model;
use serde::{Deserialize, Serialize};
use std::time::Duration;

/// Default mass limit, g: the safety limit when swinging (the paper kept its
/// controllers at or below 124 g).
pub const DEFAULT_MAX_MASS_G: f64 = 150.0;
/// Default smallest square that is cut, mm.
pub const DEFAULT_MIN_FEATURE_MM: f64 = 2.0;
/// Default largest carving ratio: a 9 × 9 mm square in a 10 mm cell.
pub const DEFAULT_MAX_CARVE_RATIO: f64 = 0.81;
/// A target is reachable when the design is predicted this close in both
/// length and width, mm.
pub const REACH_TOLERANCE_MM: f64 = 1.0;

/// How stage 1's continuous ratios become balls.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Rounding {
    /// The paper's: a ball where `α ≥ 0.5`.
    Threshold,
    /// Threshold, then best single flips and swaps while the placement cost
    /// falls (against the fully carved plate).
    LocalSearch,
    /// Three starts — the threshold, the local search and the threshold of
    /// the optimum of the convex relaxation (per pair a mixture of ball,
    /// solid and fully carved) — each
    /// carved and refined with carving in the loop; the design of lowest
    /// cost is kept.
    #[default]
    MultiStart,
}

/// Options of a design run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DesignOptions {
    /// Shape weight `w_S`, 1/mm²; default 1.
    pub w_shape: f64,
    /// Mass weight `w_m`, 1/g; default 0.02.
    pub w_mass: f64,
    /// Mass limit, a constraint of the optimization, g; default 150.
    pub max_mass_g: f64,
    /// Smallest square side that is cut, mm; default 2.
    pub min_feature_mm: f64,
    /// Largest carving ratio `β`; default 0.81.
    pub max_carve_ratio: f64,
    /// Smallest web between neighbouring cuts, mm; default 1.
    pub min_web_mm: f64,
    /// Grid cell size and margin; default 10 mm and 5 mm.
    pub grid: GridOptions,
    /// Rounding of weight placement; default local search.
    pub rounding: Rounding,
    /// Flip refinement with carving in the loop after inner carving
    /// (`super::stages::refine`); default true.
    pub refine: bool,
    /// Solver options; default 200 iterations, tolerance 1e-10.
    pub solver: SolverOptions,
    /// What is optimized; default the cost `E`.
    #[serde(default)]
    pub objective: DesignObjective,
}

/// What a design run optimizes.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case", tag = "kind")]
pub enum DesignObjective {
    /// The paper's cost `E = w_S (E_L + E_W) + w_m m` (Eq. 7).
    #[default]
    Cost,
    /// The lightest design predicted within `tolerance_mm` of the target in
    /// both length and width (the cost's design when none is).
    Lightest {
        /// Tolerance in length and in width, mm.
        tolerance_mm: f64,
    },
}

impl Default for DesignOptions {
    fn default() -> Self {
        DesignOptions {
            w_shape: DEFAULT_W_SHAPE,
            w_mass: DEFAULT_W_MASS,
            max_mass_g: DEFAULT_MAX_MASS_G,
            min_feature_mm: DEFAULT_MIN_FEATURE_MM,
            max_carve_ratio: DEFAULT_MAX_CARVE_RATIO,
            min_web_mm: super::webs::DEFAULT_MIN_WEB_MM,
            grid: GridOptions::default(),
            rounding: Rounding::default(),
            refine: true,
            solver: SolverOptions::default(),
            objective: DesignObjective::Cost,
        }
    }
}

impl DesignOptions {
    /// Checks every option's range (`crate::limits`), naming the option.
    pub fn validate(&self) -> Result<()> {
        use crate::limits as l;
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
        l::check(Field::Margin, self.grid.margin_mm, l::MARGIN_MM)?;
        l::check(Field::CellSize, self.grid.cell_size_mm, l::CELL_SIZE_MM)?;
        if let DesignObjective::Lightest { tolerance_mm } = self.objective {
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

/// What to design.
#[derive(Debug)]
pub struct DesignRequest<'a> {
    /// Target perceived shape.
    pub target: ShapeSize,
    /// Target perceived lateral offset of the centre of mass, mm (`+x`), for
    /// a grid of [`Symmetry::None`]; `None` for a mirror-symmetric design.
    pub target_offset_mm: Option<f64>,
    /// The controller outline.
    pub outline: &'a Outline,
    /// Plate material.
    pub material: &'a Material,
    /// Ball weight.
    pub weight: &'a Weight,
    /// Perception model.
    pub model: &'a Model,
    /// Options.
    pub options: DesignOptions,
    /// Largest carving ratio of each mirrored pair of the grid (#pairs),
    /// under the options' and the web rules' (a structural limit); `None`:
    /// no limit of its own.
    pub carve_caps: Option<&'a [f64]>,
}

impl DesignRequest<'_> {
    /// The lateral offset the cost weighs, mm: the request's (0 when it
    /// gives none) for an asymmetric grid, none for a mirrored one.
    pub fn offset_target(&self) -> Option<f64> {
        match self.options.grid.symmetry {
            Symmetry::None => Some(self.target_offset_mm.unwrap_or(0.0)),
            Symmetry::Mirror => None,
        }
    }

    /// Whether a design of cost terms `t` is predicted within
    /// `tolerance_mm` of the target in length and width, and in lateral
    /// offset when the target has one.
    pub fn reached_by(&self, t: &CostTerms, tolerance_mm: f64) -> bool {
        self.target.within_mm(t.length_mm, t.width_mm, tolerance_mm)
            && match (self.offset_target(), t.offset_mm) {
                (Some(target), Some(o)) => (o - target).abs() <= tolerance_mm,
                (Some(_), None) => false,
                (None, _) => true,
            }
    }

    /// Checks what the symmetry asks: an offset only of an asymmetric
    /// design, within [`MAX_OFFSET_MM`], and a model that predicts it.
    pub fn validate_symmetry(&self) -> Result<()> {
        match (self.options.grid.symmetry, self.target_offset_mm) {
            (Symmetry::Mirror, Some(o)) if o != 0.0 => Err(crate::Error::invalid(
                Field::TargetOffset,
                format!("{o} mm: a mirror-symmetric design has its centre of mass on the axis; an offset needs symmetry none"),
            )),
            (Symmetry::None, offset) => {
                let o = offset.unwrap_or(0.0);
                if !(o.is_finite() && o.abs() <= MAX_OFFSET_MM) {
                    return Err(crate::Error::invalid(
                        Field::TargetOffset,
                        format!("{o} mm: expected a finite offset of at most {MAX_OFFSET_MM} mm either way"),
                    ));
                }
                self.model.require_offset("an asymmetric design (symmetry none)")
            }
            _ => Ok(()),
        }
    }
}

/// Largest lateral offset of a target's centre of mass, mm, either way.
pub const MAX_OFFSET_MM: f64 = 2500.0;

/// Wall-clock time of each stage. The rounding starts are carved and
/// refined side by side, so `carving` is their first carvings' time added up
/// and `refine` the rest of the time after placement.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StageTimings {
    /// Grid and per-cell properties.
    pub grid: Duration,
    /// Weight placement (solve, threshold, local search) and the convex
    /// relaxation: until every rounding start's balls are known.
    pub placement: Duration,
    /// The first inner carving of every rounding start, added up.
    pub carving: Duration,
    /// Flip refinement with carving in the loop: the time after placement
    /// less `carving`.
    pub refine: Duration,
    /// Reachable ranges.
    pub reach: Duration,
    /// Assembling the design and its exact mass properties.
    pub assemble: Duration,
    /// The structural analyses of the swung plate (and of the designs
    /// optimized again to keep its strength, whose other stages are not
    /// counted).
    pub structure: Duration,
}

impl StageTimings {
    /// Sum of the stages.
    pub fn total(&self) -> Duration {
        self.grid
            + self.placement
            + self.carving
            + self.refine
            + self.reach
            + self.assemble
            + self.structure
    }
}

/// What the optimizer found: the ball set and carving of the refined
/// design, the cost of each stage, the reachable ranges and the diagnostics.
/// [`crate::assemble`] makes the design file of it.
#[derive(Debug, Clone)]
pub struct Optimized {
    /// The grid the per-pair variables refer to.
    pub grid: Grid,
    /// Weight placement: continuous, threshold and local-search results.
    pub placement: Placement,
    /// Cost after the first inner carving.
    pub first_carving_cost: CostTerms,
    /// The refined design: balls per pair, carving ratios per pair.
    pub refined: refine::Refined,
    /// Its cost terms and prediction.
    pub refined_terms: CostTerms,
    /// What it would take to reach an unreachable target; filled by the
    /// caller (`super::what_it_takes`), `None` from [`super::run`].
    pub takes: Option<WhatItTakes>,
    /// With [`DesignObjective::Lightest`]: the point the kept design was
    /// optimized toward (its stage costs are relative to it).
    pub aim: Option<ShapeSize>,
    /// Every rounding start, carved and refined, in the order tried; the
    /// design kept is the one of lowest cost.
    pub starts: Vec<StartOutcome>,
    /// With [`DesignObjective::Lightest`]: the aim points whose layout
    /// failed, each with its error (the others were compared).
    pub skipped_aims: Vec<String>,
    /// The reachable ranges of the outline.
    pub ranges: reach::Ranges,
    /// Wall-clock time of each stage (`assemble` is left 0).
    pub timings: StageTimings,
    /// The convex relaxation's optimum the rounding started from, 2 ×
    /// #pairs (empty when it was not solved).
    pub(crate) relaxed: Vec<f64>,
}

impl Optimized {
    /// Whether the design is predicted within [`REACH_TOLERANCE_MM`] of
    /// `req`'s target ([`DesignRequest::reached_by`]).
    pub fn reaches(&self, req: &DesignRequest) -> bool {
        req.reached_by(&self.refined_terms, REACH_TOLERANCE_MM)
    }
}

/// Where one rounding start ended after inner carving and flip refinement.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StartOutcome {
    /// The start: `threshold`, `local search` or `relaxation`, joined by
    /// ` = ` when they gave the same balls.
    pub start: String,
    /// Cost `E` after refinement.
    pub cost: f64,
    /// Mass after refinement, g.
    pub mass_g: f64,
    /// Balls after refinement.
    pub balls: usize,
    /// Refinement candidates whose carving failed in a solver, left out.
    pub failed_carvings: usize,
    /// The first failed carving's error.
    pub carving_failure: Option<String>,
}

/// What would reach the target.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WhatItTakes {
    /// The outline scaled by this factor beyond the handle's ends (the
    /// handle kept) reaches the target within the same mass limit; `None`: no scale from
    /// 1 / `MAX_FACTOR` to
    /// `MAX_FACTOR` does.
    pub outline_scale: Option<f64>,
    /// This mass limit reaches the target with the same outline, g; `None`:
    /// no limit up to `MAX_FACTOR` times the user's does.
    pub max_mass_g: Option<f64>,
    /// How it was found.
    pub method: String,
}

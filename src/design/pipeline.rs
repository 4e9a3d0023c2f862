//! The design pipeline: outline → grid → weight placement → inner carving,
//! plus the reachable ranges (Fujinawa et al. 2017, Fig. 8). Cage
//! deformation of a target's own outline (Sec. 5.5.1) plugs in before the grid.

use super::cells::CellStates;
use super::cost::{CostTerms, DEFAULT_W_MASS, DEFAULT_W_SHAPE};
use super::grid::{Grid, GridOptions};
use super::problem::{StageInput, MASS_MARGIN_G};
use super::solver::SolverOptions;
use super::stages::placement::{place, Placement};
use super::stages::{carving, reach, refine};
use super::webs::WebRules;
use crate::error::{Error, Result};
use crate::geometry::AreaMoments;
use crate::mass::MassProperties;
use crate::material::{Material, Weight};
use crate::outline::{Outline, ShapeSize};
use crate::perception::Model;
use serde::{Deserialize, Serialize};
use std::time::{Duration, Instant};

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
    /// Threshold, then best single flips while the cost falls.
    #[default]
    LocalSearch,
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
    /// ([`super::stages::refine`]); default true.
    pub refine: bool,
    /// Solver options; default 200 iterations, tolerance 1e-10.
    pub solver: SolverOptions,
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
        }
    }
}

impl DesignOptions {
    /// Checks every option, naming its flag.
    pub fn validate(&self) -> Result<()> {
        let check = |flag: &str, v: f64, lo: f64, hi: f64| {
            if v.is_finite() && v >= lo && v <= hi {
                Ok(())
            } else {
                Err(Error::invalid(
                    flag,
                    format!("{v}: expected a number from {lo} to {hi}"),
                ))
            }
        };
        check("--w-shape", self.w_shape, 1e-12, 1e12)?;
        check("--w-mass", self.w_mass, 0.0, 1e12)?;
        check("--max-mass", self.max_mass_g, 1e-3, 1e6)?;
        check("--min-feature", self.min_feature_mm, 0.0, 9.0)?;
        check("max_carve_ratio", self.max_carve_ratio, 0.0, 1.0)?;
        check("--min-web", self.min_web_mm, 0.0, 5.0)?;
        if self.solver.max_iterations == 0 || self.solver.max_iterations > 100_000 {
            return Err(Error::invalid("max_iterations", "expected 1 to 100000"));
        }
        Ok(())
    }
}

/// What to design.
#[derive(Debug)]
pub struct DesignRequest<'a> {
    /// Target perceived shape.
    pub target: ShapeSize,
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
}

/// Wall-clock time of each stage.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StageTimings {
    /// Grid and per-cell properties.
    pub grid: Duration,
    /// Weight placement (solve, threshold, local search).
    pub placement: Duration,
    /// Inner carving.
    pub carving: Duration,
    /// Flip refinement with carving in the loop.
    pub refine: Duration,
    /// Reachable ranges.
    pub reach: Duration,
    /// Assembling the design and its exact mass properties.
    pub assemble: Duration,
}

impl StageTimings {
    /// Sum of the stages.
    pub fn total(&self) -> Duration {
        self.grid + self.placement + self.carving + self.refine + self.reach + self.assemble
    }
}

/// What the optimizer found: the ball set and carving of the refined
/// design, the cost of each stage, the reachable ranges and the diagnostics.
/// [`crate::document::assemble`] makes the design file of it.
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
    /// The reachable ranges of the outline.
    pub ranges: reach::Ranges,
    /// Wall-clock time of each stage (`assemble` is left 0).
    pub timings: StageTimings,
}

/// Optimizes a controller: grid, weight placement, inner carving, flip
/// refinement and the reachable ranges.
pub fn run(req: &DesignRequest) -> Result<Optimized> {
    let opt = req.options;
    opt.validate()?;
    req.target.validate("target")?;
    let mut timings = StageTimings::default();

    let t = Instant::now();
    let grid = Grid::build(req.outline, opt.grid)?;
    if grid.centers.is_empty() {
        return Err(Error::Infeasible(format!(
            "the outline '{}' has no room for a {} mm cell {} mm inside its edge and away from the handle; \
             use a larger outline or a smaller --margin",
            req.outline.name, opt.grid.cell_size_mm, opt.grid.margin_mm
        )));
    }
    let states = CellStates::new(&grid, req.material, req.weight, opt.max_carve_ratio);
    let plate = MassProperties::plate(&AreaMoments::of_ring(&req.outline.ring), req.material);
    let webs = WebRules::new(
        &grid,
        states.socket_diameter_mm,
        opt.min_web_mm,
        opt.max_carve_ratio,
    );
    let input = StageInput {
        grid: &grid,
        states: &states,
        plate,
        model: req.model,
        target: req.target,
        w_shape: opt.w_shape,
        w_mass: opt.w_mass,
        max_mass_g: opt.max_mass_g - MASS_MARGIN_G,
        solver: opt.solver,
        webs: &webs,
    };
    let lightest = input.all_carved();
    if lightest.mass_g > opt.max_mass_g {
        return Err(Error::Infeasible(format!(
            "the lightest design of outline '{}' in {} (every cell carved, no balls) weighs {:.1} g, \
             over the --max-mass limit of {} g",
            req.outline.name, req.material.name, lightest.mass_g, opt.max_mass_g
        )));
    }
    timings.grid = t.elapsed();

    let t = Instant::now();
    let placement = place(&input)?;
    let mut balls = match opt.rounding {
        Rounding::Threshold => placement.threshold.clone(),
        Rounding::LocalSearch => placement.local_search.clone(),
    };
    // Placement counts a ball's neighbours carved to the full square; the web
    // rules keep more material there. While even the lightest carving of the
    // balls is over the limit, the least wanted ball pair (lowest continuous
    // density) goes: each removal makes the design lighter, and with no balls
    // it is the all-carved design checked above.
    while carving::lightest_mass_g(&input, req.material, &balls, opt.max_carve_ratio)
        > input.max_mass_g
    {
        let Some(p) = (0..balls.len())
            .filter(|&p| balls[p])
            .min_by(|&a, &b| placement.alpha[a].total_cmp(&placement.alpha[b]))
        else {
            break;
        };
        balls[p] = false;
    }
    timings.placement = t.elapsed();

    let t = Instant::now();
    let carving = carving::carve(
        &input,
        req.material,
        &balls,
        opt.max_carve_ratio,
        opt.min_feature_mm,
    )?;
    let first_carving_cost = input.cost(&super::problem::properties(
        &input,
        req.material,
        &balls,
        &carving.beta,
    ))?;
    timings.carving = t.elapsed();

    let t = Instant::now();
    let refined = if opt.refine {
        refine::refine(
            &input,
            req.material,
            balls,
            carving,
            opt.max_carve_ratio,
            opt.min_feature_mm,
        )?
    } else {
        let cost = first_carving_cost.total;
        refine::Refined {
            balls,
            carving,
            cost,
            flips: 0,
            evaluated: 0,
        }
    };
    timings.refine = t.elapsed();

    let t = Instant::now();
    let ranges = reach::ranges(&input)?;
    timings.reach = t.elapsed();

    Ok(Optimized {
        grid,
        placement,
        first_carving_cost,
        refined,
        ranges,
        timings,
    })
}

//! The design pipeline: outline → grid → weight placement → inner carving,
//! plus the reachable ranges (Fujinawa et al. 2017, Fig. 8). Cage
//! deformation of a target's own outline (Sec. 5.5.1) plugs in before the grid.

use super::cells::CellStates;
use super::cost::{CostTerms, DEFAULT_W_MASS, DEFAULT_W_SHAPE};
use super::document::*;
use super::grid::{Grid, GridOptions};
use super::placement::{place, StageInput};
use super::solver::SolverOptions;
use super::webs::WebRules;
use super::{carving, reach, refine};
use crate::error::{Error, Result};
use crate::geometry::AreaMoments;
use crate::mass::MassProperties;
use crate::material::{Material, Weight};
use crate::perception::Model;
use crate::target::{Outline, ShapeSize};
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
    /// ([`super::refine`]); default true.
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
    /// Where the model came from (`embedded` or a path).
    pub model_source: String,
    /// Where the target came from.
    pub target_source: Option<TargetSource>,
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

/// A finished run.
#[derive(Debug, Clone)]
pub struct DesignRun {
    /// The design.
    pub design: Design,
    /// Stage timings.
    pub timings: StageTimings,
}

/// Designs a controller.
pub fn run(req: &DesignRequest) -> Result<DesignRun> {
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
        max_mass_g: opt.max_mass_g,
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
    let balls = match opt.rounding {
        Rounding::Threshold => placement.threshold.clone(),
        Rounding::LocalSearch => placement.local_search.clone(),
    };
    timings.placement = t.elapsed();

    let t = Instant::now();
    let carving = carving::carve(
        &input,
        req.material,
        &balls,
        opt.max_carve_ratio,
        opt.min_feature_mm,
    )?;
    let first_carving_cost = input.cost(&refine::properties(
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

    let t = Instant::now();
    let design = assemble(
        req,
        &grid,
        &states,
        placement,
        first_carving_cost,
        refined,
        ranges,
    )?;
    timings.assemble = t.elapsed();
    Ok(DesignRun { design, timings })
}

/// A design of the given balls and carvings (per pair), not optimized: its
/// cells and cut geometry, exact mass properties and the model's prediction;
/// `costs`, `reachable` and `solver` are left empty. The calibration kit
/// makes its controllers with it; [`run`] fills in the rest.
pub fn layout(
    req: &DesignRequest,
    grid: &Grid,
    states: &CellStates,
    balls: &[bool],
    beta: &[f64],
) -> Result<Design> {
    if balls.len() != grid.pairs.len() || beta.len() != grid.pairs.len() {
        return Err(Error::Internal(format!(
            "layout of {} pairs given {} balls and {} ratios",
            grid.pairs.len(),
            balls.len(),
            beta.len()
        )));
    }
    let c = grid.options.cell_size_mm;
    let mut pair_of = vec![0; grid.centers.len()];
    for (p, cells) in grid.pairs.iter().enumerate() {
        for &i in cells {
            pair_of[i] = p;
        }
    }
    let mut cells = Vec::with_capacity(grid.centers.len());
    let (mut holes, mut sockets, mut ball_list) = (vec![], vec![], vec![]);
    for (i, &center) in grid.centers.iter().enumerate() {
        let p = pair_of[i];
        let (state, ratio) = if balls[p] {
            (CellState::Ball, 0.0)
        } else if beta[p] > 0.0 {
            (CellState::Carved, beta[p])
        } else {
            (CellState::Solid, 0.0)
        };
        match state {
            CellState::Ball => {
                sockets.push(Socket {
                    cell: i,
                    center_mm: center,
                    diameter_mm: states.socket_diameter_mm,
                });
                ball_list.push(Ball {
                    number: ball_list.len() + 1,
                    cell: i,
                    center_mm: center,
                    diameter_mm: req.weight.diameter_mm,
                });
            }
            CellState::Carved => holes.push(Hole {
                cell: i,
                center_mm: center,
                side_mm: c * ratio.sqrt(),
            }),
            CellState::Solid => {}
        }
        cells.push(Cell {
            id: i,
            pair: p,
            center_mm: center,
            size_mm: c,
            state,
            carve_ratio: ratio,
        });
    }
    let mut design = Design {
        format: DESIGN_FORMAT.into(),
        version: DESIGN_VERSION,
        generator: format!("heft {}", env!("CARGO_PKG_VERSION")),
        units: Units::default(),
        target: req.target,
        target_source: req.target_source.clone(),
        material: req.material.clone(),
        weight: WeightRecord {
            name: req.weight.name.clone(),
            diameter_mm: req.weight.diameter_mm,
            density_g_per_cm3: req.weight.density_g_per_cm3,
            mass_g: req.weight.mass_g(),
        },
        outline_name: req.outline.name.clone(),
        outline: req.outline.ring.clone(),
        handle: req.outline.handle,
        cells,
        holes,
        sockets,
        balls: ball_list,
        mass_properties: MassProperties::default(),
        predicted: ShapeSize {
            length_mm: 0.0,
            width_mm: 0.0,
        },
        model: ModelRecord {
            name: req.model.file.name.clone(),
            family: req.model.file.family.clone(),
            is_prior: req.model.file.is_prior,
            source: req.model_source.clone(),
            provenance: req.model.file.provenance.clone(),
        },
        options: req.options,
        costs: None,
        reachable: None,
        solver: None,
    };
    let props = design.geometry_mass_properties();
    let f = req.model.predict(props.features())?;
    design.mass_properties = props;
    design.predicted = ShapeSize {
        length_mm: f.length_mm,
        width_mm: f.width_mm,
    };
    Ok(design)
}

fn assemble(
    req: &DesignRequest,
    grid: &Grid,
    states: &CellStates,
    placement: super::placement::Placement,
    first_carving_cost: CostTerms,
    refined: refine::Refined,
    ranges: reach::Ranges,
) -> Result<Design> {
    let opt = req.options;
    let mut design = layout(req, grid, states, &refined.balls, &refined.carving.beta)?;
    let props = design.mass_properties;
    if props.mass_g > opt.max_mass_g * (1.0 + 1e-6) {
        return Err(Error::Internal(format!(
            "design weighs {:.3} g, over the {} g limit the solver kept",
            props.mass_g, opt.max_mass_g
        )));
    }
    let (terms, _) = CostTerms::evaluate(req.model, &props, req.target, opt.w_shape, opt.w_mass)?;
    design.costs = Some(StageCosts {
        placement_continuous: placement.cost_continuous,
        placement_threshold: placement.cost_threshold,
        placement_local_search: placement.cost_local_search,
        placement_rounding: opt.rounding,
        local_search_flips: placement.flips,
        carving: first_carving_cost,
        refined: terms,
        refine_flips: refined.flips,
        refine_candidates: refined.evaluated,
    });
    let dl = terms.length_mm - req.target.length_mm;
    let dw = terms.width_mm - req.target.width_mm;
    let mut reach = Reachability {
        reachable: dl.abs() <= REACH_TOLERANCE_MM && dw.abs() <= REACH_TOLERANCE_MM,
        tolerance_mm: REACH_TOLERANCE_MM,
        length_mm: ranges.length_mm,
        width_mm: ranges.width_mm,
        method: "extremes of the predicted length and width over the convex relaxation of the design space \
                 (per mirrored pair a mixture of fully carved, ball and solid) within the mass limit, \
                 by the constrained SQP solver"
            .into(),
        hint: None,
    };
    if !reach.reachable {
        reach.hint = Some(hint(design.target, &reach, opt.max_mass_g));
    }
    design.reachable = Some(reach);
    design.solver = Some(SolverRecord {
        placement: placement.report.diagnostics,
        carving: refined.carving.report.diagnostics.clone(),
        carving_rounds: refined.carving.rounds,
        reach: ranges.solves,
    });
    Ok(design)
}

fn hint(target: ShapeSize, r: &Reachability, max_mass_g: f64) -> String {
    let d_target = target;
    let mut parts = Vec::new();
    for (name, t, [lo, hi]) in [
        ("length", d_target.length_mm, r.length_mm),
        ("width", d_target.width_mm, r.width_mm),
    ] {
        if t > hi {
            parts.push(format!(
                "the target {name} {t:.0} mm is above the {hi:.0} mm this outline reaches"
            ));
        } else if t < lo {
            parts.push(format!(
                "the target {name} {t:.0} mm is below the {lo:.0} mm this outline reaches"
            ));
        }
    }
    if parts.is_empty() {
        parts.push("the target length and width are each within range but not together".into());
    }
    let grow = if d_target.length_mm > r.length_mm[1] || d_target.width_mm > r.width_mm[1] {
        format!("; use a larger outline (or raise --max-mass above {max_mass_g} g)")
    } else if d_target.length_mm < r.length_mm[0] || d_target.width_mm < r.width_mm[0] {
        "; use a smaller outline".to_string()
    } else {
        "; try another outline shape".to_string()
    };
    format!("{}{}", parts.join(" and "), grow)
}

//! Making a design file: the controller from a grid and per-pair ball flags
//! and carving ratios, the model's prediction, and for an optimized design
//! the cost terms, reachability (with the hint) and solver diagnostics.
//!
//! The one place where the optimizer's types (options, cost terms, rounding
//! starts, solver diagnostics, what it would take) become the records of
//! `design.json` ([`crate::document::run`]): the file depends on nothing of
//! the optimizer.
//!
//! # Units
//! mm, g (handle frame).

use crate::design::cost::CostTerms;
use crate::design::grid::Grid;
use crate::design::grid::GridOptions;
use crate::design::request::{
    DesignObjective, DesignOptions, DesignRequest, Optimized, Rounding, StartOutcome,
    REACH_TOLERANCE_MM,
};
use crate::design::solver::{SolveDiagnostics, SolveStatus, SolverOptions};
use crate::design::what_it_takes::WhatItTakes;
use crate::document::run::{
    CostRecord, DiagnosticsRecord, GridRecord, ObjectiveRecord, OptionsRecord, RoundingRecord,
    SolveStatusRecord, SolverLimitsRecord, StartRecord, WhatItTakesRecord,
};
use crate::document::{
    Cell, CellState, Controller, Design, ModelRecord, Reachability, Request, RunResult,
    SolverRecord, StageCosts, TargetSource, WeightRecord,
};
use crate::error::{Error, Result};
use crate::material::{Material, Weight};
use crate::outline::{Outline, ShapeSize};
use crate::perception::Model;

/// What a controller is made of and judged by, besides its cells.
#[derive(Debug, Clone)]
pub struct Makeup<'a> {
    /// The controller outline.
    pub outline: &'a Outline,
    /// Plate material.
    pub material: &'a Material,
    /// Ball weight.
    pub weight: &'a Weight,
    /// Perception model.
    pub model: &'a Model,
    /// Where the model came from (`embedded`, `kit` or a path).
    pub model_source: String,
    /// The target, if the controller was made for one.
    pub target: Option<ShapeSize>,
    /// The target's lateral offset, mm, of an asymmetric design.
    pub target_offset_mm: Option<f64>,
    /// Where the target came from.
    pub target_source: Option<TargetSource>,
    /// Options the controller was made with.
    pub options: DesignOptions,
}

impl<'a> Makeup<'a> {
    /// The makeup of a design request.
    pub fn of(
        req: &DesignRequest<'a>,
        model_source: String,
        target_source: Option<TargetSource>,
    ) -> Self {
        Makeup {
            outline: req.outline,
            material: req.material,
            weight: req.weight,
            model: req.model,
            model_source,
            target: Some(req.target),
            target_offset_mm: req.offset_target(),
            target_source,
            options: req.options,
        }
    }
}

/// A design of the given balls and carving ratios (one per mirrored pair of
/// `grid`), not optimized: its controller, exact mass properties and the
/// model's prediction; the result's costs, reachability and solver records
/// are left empty. The calibration kit makes its controllers with it.
pub fn bare(m: &Makeup, grid: &Grid, balls: &[bool], beta: &[f64]) -> Result<Design> {
    if balls.len() != grid.pairs.len() || beta.len() != grid.pairs.len() {
        return Err(Error::Internal(format!(
            "layout of {} pairs given {} balls and {} ratios",
            grid.pairs.len(),
            balls.len(),
            beta.len()
        )));
    }
    let pair_of = grid.pair_of();
    let cells = grid
        .centers
        .iter()
        .enumerate()
        .map(|(i, &center)| {
            let p = pair_of[i];
            let (state, ratio) = if balls[p] {
                (CellState::Ball, 0.0)
            } else if beta[p] > 0.0 {
                (CellState::Carved, beta[p])
            } else {
                (CellState::Solid, 0.0)
            };
            Cell {
                id: i,
                pair: p,
                center_mm: center,
                size_mm: grid.options.cell_size_mm,
                state,
                carve_ratio: ratio,
            }
        })
        .collect();
    let controller = Controller {
        name: m.outline.name.clone(),
        outline: m.outline.ring.clone(),
        handle: m.outline.handle,
        material: m.material.clone(),
        weight: WeightRecord::of(m.weight),
        cells,
    };
    let props = controller.mass_properties();
    let f = m.model.predict(props.features())?;
    let asymmetric = !m.options.grid.symmetry.is_mirror();
    let predicted_offset_mm = if asymmetric {
        m.model
            .predict_offset(&props)
            .transpose()?
            .map(|o| o.offset_mm)
    } else {
        None
    };
    let request = Request {
        target: m.target,
        target_offset_mm: m.target_offset_mm,
        target_source: m.target_source.clone(),
        options: options_record(&m.options),
        model: ModelRecord {
            name: m.model.file.name.clone(),
            family: m.model.file.family.clone(),
            is_prior: m.model.file.is_prior,
            source: m.model_source.clone(),
            provenance: m.model.file.provenance.clone(),
        },
    };
    let result = RunResult {
        predicted: ShapeSize {
            length_mm: f.length_mm,
            width_mm: f.width_mm,
        },
        predicted_uncertainty_mm: m.model.uncertainty_mm(),
        predicted_offset_mm,
        structure: None,
        strengthening: None,
        costs: None,
        reachable: None,
        solver: None,
    };
    Ok(Design::new(controller, request, result))
}

/// The design file of an optimized run of `req`.
pub fn assemble(
    req: &DesignRequest,
    model_source: String,
    target_source: Option<TargetSource>,
    run: &Optimized,
) -> Result<Design> {
    let opt = req.options;
    let refined = &run.refined;
    let mut design = bare(
        &Makeup::of(req, model_source, target_source),
        &run.grid,
        &refined.balls,
        &refined.carving.beta,
    )?;
    let props = design.mass_properties;
    if props.mass_g > opt.max_mass_g * (1.0 + 1e-6) {
        return Err(Error::Internal(format!(
            "design weighs {:.3} g, over the {} g limit the solver kept",
            props.mass_g, opt.max_mass_g
        )));
    }
    let (terms, _) = CostTerms::evaluate(
        req.model,
        &props,
        req.target,
        req.offset_target(),
        opt.w_shape,
        opt.w_mass,
    )?;
    let placement = &run.placement;
    design.result.costs = Some(StageCosts {
        placement_continuous: cost_record(&placement.cost_continuous),
        placement_threshold: cost_record(&placement.cost_threshold),
        placement_local_search: cost_record(&placement.cost_local_search),
        placement_rounding: rounding_record(opt.rounding),
        local_search_flips: placement.flips,
        carving: cost_record(&run.first_carving_cost),
        refined: cost_record(&terms),
        refine_flips: refined.flips,
        refine_candidates: refined.tally.evaluated,
        starts: run.starts.iter().map(start_record).collect(),
        aim: run.aim,
        skipped_aims: run.skipped_aims.clone(),
    });
    let mut reach = Reachability {
        reachable: req.reached_by(&terms, REACH_TOLERANCE_MM),
        tolerance_mm: REACH_TOLERANCE_MM,
        length_mm: run.ranges.length_mm,
        width_mm: run.ranges.width_mm,
        offset_mm: run.ranges.offset_mm,
        region_mm: run.ranges.region_mm.clone(),
        method: format!(
            "support points of the predicted (length, width) along {} directions over the convex \
             relaxation of the design space (per mirrored pair a mixture of fully carved, ball and \
             solid) within the mass limit, by simplicial decomposition (its LPs by minimum cuts and \
             a multiplier on the mass row), \
             finished by the constrained SQP solver where it stops short; the ranges are the four \
             axis directions",
            crate::design::stages::reach::REGION_DIRECTIONS
        ),
        hint: None,
        what_it_would_take: run.takes.as_ref().map(takes_record),
    };
    if !reach.reachable {
        reach.hint = Some(hint(
            req.target,
            req.offset_target(),
            &reach,
            opt.max_mass_g,
        ));
    }
    design.result.reachable = Some(reach);
    design.result.solver = Some(SolverRecord {
        placement: diagnostics_record(&placement.report.diagnostics),
        carving: diagnostics_record(&refined.carving.report.diagnostics),
        carving_rounds: refined.carving.rounds,
        reach: run.ranges.solves.iter().map(diagnostics_record).collect(),
    });
    Ok(design)
}

/// The record of the options a controller was made with.
pub fn options_record(o: &DesignOptions) -> OptionsRecord {
    let GridOptions {
        cell_size_mm,
        margin_mm,
        symmetry,
    } = o.grid;
    let SolverOptions {
        max_iterations,
        tolerance,
    } = o.solver;
    OptionsRecord {
        w_shape: o.w_shape,
        w_mass: o.w_mass,
        max_mass_g: o.max_mass_g,
        min_feature_mm: o.min_feature_mm,
        max_carve_ratio: o.max_carve_ratio,
        min_web_mm: o.min_web_mm,
        grid: GridRecord {
            cell_size_mm,
            margin_mm,
            symmetry,
        },
        rounding: rounding_record(o.rounding),
        refine: o.refine,
        solver: SolverLimitsRecord {
            max_iterations,
            tolerance,
        },
        objective: match o.objective {
            DesignObjective::Cost => ObjectiveRecord::Cost,
            DesignObjective::Lightest { tolerance_mm } => {
                ObjectiveRecord::Lightest { tolerance_mm }
            }
        },
    }
}

fn rounding_record(r: Rounding) -> RoundingRecord {
    match r {
        Rounding::Threshold => RoundingRecord::Threshold,
        Rounding::LocalSearch => RoundingRecord::LocalSearch,
        Rounding::MultiStart => RoundingRecord::MultiStart,
    }
}

fn cost_record(c: &CostTerms) -> CostRecord {
    CostRecord {
        e_length_mm2: c.e_length_mm2,
        e_width_mm2: c.e_width_mm2,
        e_mass_g: c.e_mass_g,
        total: c.total,
        length_mm: c.length_mm,
        width_mm: c.width_mm,
        e_offset_mm2: c.e_offset_mm2,
        offset_mm: c.offset_mm,
    }
}

fn start_record(s: &StartOutcome) -> StartRecord {
    StartRecord {
        start: s.start.clone(),
        cost: s.cost,
        mass_g: s.mass_g,
        balls: s.balls,
        failed_carvings: s.failed_carvings,
        carving_failure: s.carving_failure.clone(),
    }
}

/// The record of one solve's diagnostics.
pub fn diagnostics_record(d: &SolveDiagnostics) -> DiagnosticsRecord {
    DiagnosticsRecord {
        cost: d.cost,
        iterations: d.iterations,
        qp_solves: d.qp_solves,
        status: match d.status {
            SolveStatus::Converged => SolveStatusRecord::Converged,
            SolveStatus::Stalled => SolveStatusRecord::Stalled,
            SolveStatus::MaxIterations => SolveStatusRecord::MaxIterations,
        },
        last_predicted_decrease: d.last_predicted_decrease,
        mass_g: d.mass_g,
    }
}

fn takes_record(w: &WhatItTakes) -> WhatItTakesRecord {
    WhatItTakesRecord {
        outline_scale: w.outline_scale,
        max_mass_g: w.max_mass_g,
        method: w.method.clone(),
    }
}

fn hint(target: ShapeSize, offset: Option<f64>, r: &Reachability, max_mass_g: f64) -> String {
    let t = [target.length_mm, target.width_mm];
    let mut parts = Vec::new();
    if let (Some(o), Some([lo, hi])) = (offset, r.offset_mm) {
        if o > hi || o < lo {
            parts.push(format!(
                "the target offset {o:+.0} mm is outside the {lo:+.0} to {hi:+.0} mm this outline reaches"
            ));
        }
    }
    for (name, v, [lo, hi]) in [("length", t[0], r.length_mm), ("width", t[1], r.width_mm)] {
        if v > hi {
            parts.push(format!(
                "the target {name} {v:.0} mm is above the {hi:.0} mm this outline reaches"
            ));
        } else if v < lo {
            parts.push(format!(
                "the target {name} {v:.0} mm is below the {lo:.0} mm this outline reaches"
            ));
        }
    }
    let nearest = (r.region_mm.len() >= 3)
        .then(|| crate::geometry::polygon::nearest_on_ring(t, &r.region_mm))
        .flatten();
    if parts.is_empty() {
        parts.push(if offset.is_some() {
            "the target length, width and offset are each within range but not all together \
             (outside the reachable region)"
                .into()
        } else {
            "the target length and width are each within range but not together \
             (outside the reachable region)"
                .into()
        });
    }
    let mut text = parts.join(" and ");
    if let Some((p, d)) = nearest {
        if !crate::geometry::polygon::point_in_ring(t, &r.region_mm) {
            text.push_str(&format!(
                "; the nearest this outline feels like is {:.0} x {:.0} mm, {d:.0} mm away",
                p[0], p[1]
            ));
        }
    }
    match &r.what_it_would_take {
        Some(w) => {
            let mut ways = Vec::new();
            if let Some(k) = w.outline_scale {
                ways.push(format!(
                    "the outline scaled by {k:.2} beyond the handle (within {max_mass_g} g)"
                ));
            }
            if let Some(m) = w.max_mass_g {
                ways.push(format!("a mass limit of {m:.0} g with this outline"));
            }
            if ways.is_empty() {
                text.push_str(&format!(
                    "; neither an outline scaled by 0.5 to 2 nor a mass limit up to {:.0} g reaches it",
                    2.0 * max_mass_g
                ));
            } else {
                text.push_str("; it would take ");
                text.push_str(&ways.join(", or "));
            }
        }
        None => {
            let grow = t[0] > r.length_mm[1] || t[1] > r.width_mm[1];
            text.push_str(if grow {
                "; use a larger outline (or raise the mass limit)"
            } else if t[0] < r.length_mm[0] || t[1] < r.width_mm[0] {
                "; use a smaller outline"
            } else {
                "; try another outline shape"
            });
        }
    }
    text
}

//! The layout of one target on a prepared grid: weight placement, then every
//! rounding start carved and refined with carving in the loop, taken by two
//! threads, the design of lowest cost kept (Fujinawa et al. 2017, Sec.
//! 5.5.2-5.5.3, Fig. 8; the multi-start is heft's). `Prepared` holds what
//! does not depend on the target (grid, cell states, plate, web rules).
//!
//! # Units
//! mm, g.

use super::cells::CellStates;
use super::cost::CostTerms;
use super::grid::Grid;
use super::problem::{StageInput, MASS_MARGIN_G, ROUNDED_SOLVE_TOLERANCE};
use super::request::{DesignRequest, Optimized, Rounding, StageTimings, StartOutcome};
use super::solver::QpCache;
use super::stages::carving::{self, CarvingMemo};
use super::stages::placement::{place, Placement};
use super::stages::{reach, refine};
use super::starts::{add_start, finish, finish_all, in_order, Finished, Pending, Start};
use super::webs::WebRules;
use crate::error::{Error, Result};
use crate::geometry::AreaMoments;
use crate::mass::MassProperties;
use crate::material::Material;
use std::time::{Duration, Instant};

/// The balls of the convex relaxation's optimum ([`StageInput::relaxation`]):
/// unlike weight placement, which weighs a ball against a fully carved cell,
/// it lets the cells without balls be solid too, so it spends balls only
/// where a ball is worth more than uncarving; thresholded at 0.5. Starts from
/// the placement's densities `alpha`.
/// Starts from `warm` (an earlier relaxed optimum on the same grid) when
/// given, with the interior-point solver held in `cache`; returns the balls
/// and the relaxed optimum.
fn relaxed_start(
    input: &StageInput,
    alpha: &[f64],
    warm: Option<&[f64]>,
    cache: &mut QpCache,
) -> Result<(Vec<bool>, Vec<f64>)> {
    let space = input.relaxation();
    // The placement meets the mass limit only to its solver's tolerance.
    let start = match warm {
        Some(w) if w.len() == 2 * alpha.len() => w.to_vec(),
        _ => alpha.iter().flat_map(|&a| [a, 0.0]).collect(),
    };
    let x0 = space.toward_base_within(start, input.max_mass_g);
    let report = input.minimize_cost_cached(
        "rounding start",
        &space,
        &x0,
        ROUNDED_SOLVE_TOLERANCE,
        cache,
    )?;
    Ok(relaxed_balls(input, report.x))
}

/// The balls of the relaxed optimum `x` (2 × #pairs, ball and solid
/// alternating), thresholded at 0.5, and `x`.
fn relaxed_balls(input: &StageInput, x: Vec<f64>) -> (Vec<bool>, Vec<f64>) {
    let a: Vec<f64> = x.iter().step_by(2).copied().collect();
    (input.threshold(&a), x)
}

/// The continuous solves of an earlier layout of the same request but for
/// its carving caps: weight placement (with its rounding) and the convex
/// relaxation's optimum. Neither reads the caps (they weigh every cell
/// without a ball fully carved or solid), so a layout with other caps takes
/// them as they are and only carves and refines again.
#[derive(Debug, Clone)]
pub(crate) struct Solved {
    /// Weight placement.
    pub placement: Placement,
    /// The convex relaxation's optimum, 2 × #pairs (empty when it was not
    /// solved).
    pub relaxed: Vec<f64>,
}

/// Drops ball pairs from `balls`, the least wanted (lowest continuous density
/// `alpha`) first, while even the lightest carving around the balls is over
/// the mass limit. Placement counts a ball's neighbours carved to the full
/// square; the web rules keep more material there. Each removal makes the
/// design lighter, and with no balls it is the all-carved design, which is
/// within the limit.
fn within_limit(
    input: &StageInput,
    material: &Material,
    alpha: &[f64],
    mut balls: Vec<bool>,
    max_carve_ratio: f64,
) -> Vec<bool> {
    while carving::lightest_mass_g(input, material, &balls, max_carve_ratio) > input.max_mass_g {
        let Some(p) = (0..balls.len())
            .filter(|&p| balls[p])
            .min_by(|&a, &b| alpha[a].total_cmp(&alpha[b]))
        else {
            break;
        };
        balls[p] = false;
    }
    balls
}

/// What the stages share that depends on the outline, material, weight and
/// options but not on the target: the grid, its cells' states, the solid
/// plate and the web rules.
#[derive(Debug)]
pub(crate) struct Prepared {
    /// The grid.
    pub grid: Grid,
    /// Per-cell state properties.
    pub states: CellStates,
    /// The solid plate of the outline.
    pub plate: MassProperties,
    /// Web rules between neighbouring cuts.
    pub webs: WebRules,
}

impl Prepared {
    /// Builds the grid of the request's outline and what follows from it;
    /// an outline with no room for a cell is refused.
    pub(crate) fn new(req: &DesignRequest) -> Result<Self> {
        let opt = req.options;
        let grid = Grid::build(req.outline, opt.grid)?;
        if grid.centers.is_empty() {
            return Err(Error::Infeasible(format!(
                "the outline '{}' has no room for a {} mm cell {} mm inside its edge and away from the handle; \
                 use a larger outline or a smaller margin",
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
        let prepared = Prepared {
            grid,
            states,
            plate,
            webs,
        };
        let lightest = prepared.input(req).all_carved();
        if lightest.mass_g > opt.max_mass_g {
            return Err(Error::Infeasible(format!(
                "the lightest design of outline '{}' in {} (every cell carved, no balls) weighs {:.1} g, \
                 over the mass limit of {} g",
                req.outline.name, req.material.name, lightest.mass_g, opt.max_mass_g
            )));
        }
        Ok(prepared)
    }

    /// The stages' input for the request's target, model and weights.
    pub(crate) fn input<'a>(&'a self, req: &'a DesignRequest) -> StageInput<'a> {
        let opt = req.options;
        StageInput {
            grid: &self.grid,
            states: &self.states,
            plate: self.plate,
            model: req.model,
            target: req.target,
            target_offset_mm: req.offset_target(),
            w_shape: opt.w_shape,
            w_mass: opt.w_mass,
            max_mass_g: opt.max_mass_g - MASS_MARGIN_G,
            solver: opt.solver,
            webs: &self.webs,
            carve_caps: req.carve_caps,
        }
    }
}

/// The stages that depend on the target: weight placement, inner carving
/// and flip refinement from every rounding start, the best kept.
#[derive(Debug, Clone)]
pub(crate) struct Layout {
    pub warm: Warm,
    pub placement: Placement,
    pub first_carving_cost: CostTerms,
    pub refined: refine::Refined,
    pub refined_terms: CostTerms,
    pub starts: Vec<StartOutcome>,
    /// Aim points of the `lightest` objective whose layout failed, each
    /// with its error; empty for the cost's layout.
    pub skipped_aims: Vec<String>,
}

impl Layout {
    pub(crate) fn into_optimized(
        self,
        grid: Grid,
        ranges: reach::Ranges,
        timings: StageTimings,
    ) -> Optimized {
        Optimized {
            relaxed: self.warm.relaxed,
            refined_terms: self.refined_terms,
            takes: None,
            aim: None,
            grid,
            placement: self.placement,
            first_carving_cost: self.first_carving_cost,
            refined: self.refined,
            starts: self.starts,
            skipped_aims: self.skipped_aims,
            ranges,
            timings,
        }
    }
}

/// Where a re-design starts its continuous solves: the optima of an earlier
/// layout on the same grid.
#[derive(Debug, Clone, Default)]
pub(crate) struct Warm {
    /// Weight placement's densities, one per pair.
    pub alpha: Vec<f64>,
    /// The convex relaxation's optimum, two per pair (empty when not solved).
    pub relaxed: Vec<f64>,
}

/// The interior-point solvers of the two continuous solves of a layout,
/// kept between the layouts of a session: a re-design's solves have the
/// pattern of the last ones and skip the set-up (ordering, symbolic
/// factorization).
#[derive(Debug, Default)]
pub(crate) struct QpCaches {
    /// Weight placement's.
    pub placement: QpCache,
    /// The convex relaxation's.
    pub relaxation: QpCache,
}

/// Weight placement and the starts a thread finished, with their places.
type PlacedAndFinished = (Placement, Vec<(usize, Finished)>);

/// The starts of weight placement (by the options' rounding), each kept
/// within the mass limit, equal ones joined.
fn placement_starts(req: &DesignRequest, input: &StageInput, placement: &Placement) -> Vec<Start> {
    let opt = req.options;
    let named: Vec<(&str, &Vec<bool>)> = match opt.rounding {
        Rounding::Threshold => vec![("threshold", &placement.threshold)],
        Rounding::LocalSearch => vec![("local search", &placement.local_search)],
        Rounding::MultiStart => vec![
            ("threshold", &placement.threshold),
            ("local search", &placement.local_search),
        ],
    };
    let mut unique = Vec::new();
    for (name, balls) in named {
        let balls = within_limit(
            input,
            req.material,
            &placement.alpha,
            balls.clone(),
            opt.max_carve_ratio,
        );
        add_start(&mut unique, name, balls);
    }
    unique
}

/// Lays out the balls and carvings of `req` on `prepared`, the continuous
/// solves started from `warm` (see [`place`]) with the solvers of `caches`,
/// adding each stage's time to `timings`.
///
/// Warm, the relaxation starts from its own last optimum and does not wait
/// for the placement: it is solved on this thread while another places the
/// weights and then carves and refines the placement's starts; the
/// relaxation's start is carved and refined here once it is known, and then
/// any placement start the other thread has not taken yet. The stages of
/// the starts overlap: `placement` is the time until every start's balls
/// are known, `carving` the starts' first carvings added up, and `refine`
/// the rest of the time until every start is refined.
pub(crate) fn lay_out(
    req: &DesignRequest,
    prepared: &Prepared,
    warm: Option<&Warm>,
    caches: &mut QpCaches,
    timings: &mut StageTimings,
) -> Result<Layout> {
    lay_out_solved(req, prepared, warm, None, caches, timings)
}

/// [`lay_out`], with the continuous solves taken from `solved` (see
/// [`Solved`]) when given: the starts are then carved and refined in turn.
pub(crate) fn lay_out_solved(
    req: &DesignRequest,
    prepared: &Prepared,
    warm: Option<&Warm>,
    solved: Option<&Solved>,
    caches: &mut QpCaches,
    timings: &mut StageTimings,
) -> Result<Layout> {
    let opt = req.options;
    if let Some(caps) = req.carve_caps {
        if caps.len() != prepared.grid.pairs.len() {
            return Err(Error::Internal(format!(
                "{} carving caps for a grid of {} pairs",
                caps.len(),
                prepared.grid.pairs.len()
            )));
        }
    }
    let input = prepared.input(req);
    let memo = CarvingMemo::new(
        &input,
        req.material,
        opt.max_carve_ratio,
        opt.min_feature_mm,
    );
    let t = Instant::now();
    let Started {
        placement,
        finished,
        relaxed,
        placed,
    } = match (opt.rounding, warm, solved) {
        (Rounding::MultiStart, Some(w), None) if w.relaxed.len() == 2 * w.alpha.len() => {
            overlapped(req, &input, &memo, w, caches, t)?
        }
        _ => in_turn(req, &input, &memo, warm, solved, caches, t)?,
    };
    timings.placement += placed;
    let carved = finished.iter().map(|f| f.carving).sum::<Duration>();
    timings.carving += carved;
    timings.refine += t.elapsed().saturating_sub(placed).saturating_sub(carved);

    let (first_carving_cost, refined, outcomes) = best_start(req, &input, finished)?;
    let refined_terms = input.cost(&super::problem::properties(
        &input,
        req.material,
        &refined.balls,
        &refined.carving.beta,
    ))?;
    Ok(Layout {
        warm: Warm {
            alpha: placement.alpha.clone(),
            relaxed,
        },
        placement,
        first_carving_cost,
        refined,
        refined_terms,
        starts: outcomes,
        skipped_aims: Vec::new(),
    })
}

/// The placement, every start carved and refined, the relaxation's
/// optimum (empty when it was not solved) and the time until every start's
/// balls were known.
struct Started {
    placement: Placement,
    finished: Vec<Finished>,
    relaxed: Vec<f64>,
    placed: Duration,
}

/// Warm multi-start: the relaxation solved on this thread while another
/// places the weights and finishes the placement's starts; see [`lay_out`].
fn overlapped(
    req: &DesignRequest,
    input: &StageInput,
    memo: &CarvingMemo,
    w: &Warm,
    caches: &mut QpCaches,
    t: Instant,
) -> Result<Started> {
    let opt = req.options;
    let QpCaches {
        placement: placement_cache,
        relaxation: relaxation_cache,
    } = caches;
    let pending = Pending::default();
    let pending = &pending;
    std::thread::scope(|s| -> Result<_> {
        let (tx, rx) = std::sync::mpsc::channel();
        let worker = s.spawn(move || -> Result<PlacedAndFinished> {
            let placement = place(input, Some(w.alpha.as_slice()), placement_cache)?;
            let starts = placement_starts(req, input, &placement);
            let balls: Vec<Vec<bool>> = starts.iter().map(|(_, b)| b.clone()).collect();
            pending.set(starts)?;
            // The receiver hangs up only when the relaxation failed.
            let _ = tx.send((placement.alpha.clone(), balls));
            Ok((placement, pending.finish(req, input, memo)?))
        });
        let join = |worker: std::thread::ScopedJoinHandle<'_, Result<PlacedAndFinished>>| {
            worker
                .join()
                .unwrap_or_else(|_| Err(Error::Internal("the placement's thread panicked".into())))
        };
        let relaxation = relaxed_start(
            input,
            &w.alpha,
            Some(w.relaxed.as_slice()),
            relaxation_cache,
        );
        let (relaxation, (alpha, worker_balls)) = match (relaxation, rx.recv()) {
            (Ok(r), Ok(sent)) => (r, sent),
            (Err(e), _) => {
                drop(rx);
                join(worker)?;
                return Err(e);
            }
            (Ok(_), Err(_)) => {
                join(worker)?;
                return Err(Error::Internal(
                    "weight placement ended without its starts".into(),
                ));
            }
        };
        let (balls, relaxed) = relaxation;
        let balls = within_limit(input, req.material, &alpha, balls, opt.max_carve_ratio);
        let same = worker_balls.iter().position(|b| *b == balls);
        let placed = t.elapsed();
        let own = match same {
            Some(_) => None,
            None => Some(finish(req, input, memo, "relaxation".into(), balls)?),
        };
        // Then the placement's starts the worker has not taken yet.
        let mine = pending.finish(req, input, memo)?;
        let (placement, mut theirs) = join(worker)?;
        theirs.extend(mine);
        let mut finished = in_order(theirs);
        if let Some(k) = same {
            finished[k].name.push_str(" = relaxation");
        }
        finished.extend(own);
        Ok(Started {
            placement,
            finished,
            relaxed,
            placed,
        })
    })
}

/// Cold, one rounding, or solved: the placement, then the relaxation
/// (multi-start), each taken from `solved` when it holds them, then every
/// start finished on the threads of [`finish_all`].
fn in_turn(
    req: &DesignRequest,
    input: &StageInput,
    memo: &CarvingMemo,
    warm: Option<&Warm>,
    solved: Option<&Solved>,
    caches: &mut QpCaches,
    t: Instant,
) -> Result<Started> {
    let opt = req.options;
    let placement = match solved {
        Some(s) if s.placement.alpha.len() == input.grid.pairs.len() => s.placement.clone(),
        _ => place(
            input,
            warm.map(|w| w.alpha.as_slice()),
            &mut caches.placement,
        )?,
    };
    let mut starts = placement_starts(req, input, &placement);
    let mut relaxed = Vec::new();
    if opt.rounding == Rounding::MultiStart {
        let (balls, x) = match solved {
            Some(s) if s.relaxed.len() == 2 * placement.alpha.len() => {
                relaxed_balls(input, s.relaxed.clone())
            }
            _ => relaxed_start(
                input,
                &placement.alpha,
                warm.map(|w| w.relaxed.as_slice()),
                &mut caches.relaxation,
            )?,
        };
        relaxed = x;
        let balls = within_limit(
            input,
            req.material,
            &placement.alpha,
            balls,
            opt.max_carve_ratio,
        );
        add_start(&mut starts, "relaxation", balls);
    }
    let placed = t.elapsed();
    let finished = finish_all(req, input, memo, starts)?;
    Ok(Started {
        placement,
        finished,
        relaxed,
        placed,
    })
}

/// The start refined to the lowest cost (the first of equals), its cost
/// after its first carving, and every start's outcome.
fn best_start(
    req: &DesignRequest,
    input: &StageInput,
    finished: Vec<Finished>,
) -> Result<(CostTerms, refine::Refined, Vec<StartOutcome>)> {
    let grid = input.grid;
    let mut best: Option<(CostTerms, refine::Refined)> = None;
    let mut outcomes = Vec::with_capacity(finished.len());
    for Finished {
        name,
        first,
        refined,
        ..
    } in finished
    {
        let mass_g =
            super::problem::properties(input, req.material, &refined.balls, &refined.carving.beta)
                .mass_g;
        outcomes.push(StartOutcome {
            start: name,
            cost: refined.cost,
            mass_g,
            balls: refined
                .balls
                .iter()
                .zip(&grid.pairs)
                .filter(|(b, _)| **b)
                .map(|(_, p)| p.len())
                .sum(),
            failed_carvings: refined.tally.failed,
            carving_failure: refined.tally.first_failure.clone(),
        });
        if best.as_ref().is_none_or(|(_, b)| refined.cost < b.cost) {
            best = Some((first, refined));
        }
    }
    let Some((first_carving_cost, refined)) = best else {
        return Err(Error::Internal("design: no rounding start".into()));
    };
    Ok((first_carving_cost, refined, outcomes))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::design::request::DesignOptions;
    use crate::design::run;
    use crate::design::stages::carving::carve;
    use crate::material::Catalog;
    use crate::outline::{Outline, ShapeSize};
    use crate::perception::Model;

    /// A small plate over the default handle: few enough ball pairs that
    /// every ball set can be carved and costed.
    fn small_outline() -> Outline {
        Outline::new(
            "small".into(),
            vec![
                [-15.0, -50.0],
                [15.0, -50.0],
                [15.0, 50.0],
                [35.0, 50.0],
                [35.0, 150.0],
                [-35.0, 150.0],
                [-35.0, 50.0],
                [-15.0, 50.0],
            ],
            crate::outline::DEFAULT_HANDLE,
            std::path::Path::new("small"),
        )
        .unwrap()
    }

    /// Every ball set the web rules allow, each carved by inner carving:
    /// the lowest cost and its mass, and how many sets were searched.
    fn exhaustive(req: &DesignRequest) -> (f64, f64, usize) {
        let prepared = Prepared::new(req).unwrap();
        let input = prepared.input(req);
        let grid = &prepared.grid;
        let n = grid.pairs.len();
        let mut best = (f64::INFINITY, 0.0, 0);
        let mut balls = vec![false; n];
        fn visit(
            p: usize,
            balls: &mut Vec<bool>,
            input: &StageInput,
            req: &DesignRequest,
            best: &mut (f64, f64, usize),
        ) {
            if p == balls.len() {
                best.2 += 1;
                let opt = req.options;
                if let Ok(c) = carve(
                    input,
                    req.material,
                    balls,
                    opt.max_carve_ratio,
                    opt.min_feature_mm,
                ) {
                    let props =
                        super::super::problem::properties(input, req.material, balls, &c.beta);
                    if let Ok(cost) = input.cost(&props) {
                        if cost.total < best.0 {
                            *best = (cost.total, props.mass_g, best.2);
                        }
                    }
                }
                return;
            }
            visit(p + 1, balls, input, req, best);
            if input.webs.ball_allowed(p, balls) {
                balls[p] = true;
                visit(p + 1, balls, input, req, best);
                balls[p] = false;
            }
        }
        visit(0, &mut balls, &input, req, &mut best);
        best
    }

    /// Pending starts are taken once each, in their order, by any thread.
    #[test]
    fn default_rounding_matches_exhaustive_search_on_a_small_plate() {
        let outline = small_outline();
        let catalog = Catalog::builtin();
        let material = catalog.material("mdf-5.5").unwrap();
        let weight = catalog.weight("lead-9").unwrap();
        let model = Model::true_size_prior();
        let probe = run(&DesignRequest {
            target: ShapeSize {
                length_mm: 160.0,
                width_mm: 70.0,
            },
            target_offset_mm: None,
            outline: &outline,
            material,
            weight,
            model: &model,
            options: DesignOptions::default(),
            carve_caps: None,
        })
        .unwrap();
        let grid_pairs = probe.grid.pairs.len();
        assert!((6..=40).contains(&grid_pairs), "{grid_pairs} pairs");
        let (l, w) = (probe.ranges.length_mm, probe.ranges.width_mm);
        let mut searched = 0;
        for fl in [0.2, 0.5, 0.8] {
            for fw in [0.2, 0.5, 0.8] {
                let target = ShapeSize {
                    length_mm: l[0] + fl * (l[1] - l[0]),
                    width_mm: w[0] + fw * (w[1] - w[0]),
                };
                let req = DesignRequest {
                    target,
                    target_offset_mm: None,
                    outline: &outline,
                    material,
                    weight,
                    model: &model,
                    options: DesignOptions::default(),
                    carve_caps: None,
                };
                let got = run(&req).unwrap();
                let prepared = Prepared::new(&req).unwrap();
                let props = super::super::problem::properties(
                    &prepared.input(&req),
                    material,
                    &got.refined.balls,
                    &got.refined.carving.beta,
                );
                let (e_best, m_best, sets) = exhaustive(&req);
                searched += sets;
                assert!(
                    got.refined.cost <= e_best * 1.005,
                    "{target:?}: E {} against the exhaustive {e_best} over {sets} ball sets",
                    got.refined.cost
                );
                assert!(
                    props.mass_g <= m_best + 0.5,
                    "{target:?}: {} g against the exhaustive {m_best} g",
                    props.mass_g
                );
            }
        }
        assert!(searched > 9 * 16, "{searched} ball sets in all");
    }
}

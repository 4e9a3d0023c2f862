//! Flip refinement after inner carving: a local search over ball flips and
//! swaps in which every candidate is judged by the cost it has after inner
//! carving is solved again, not by the cost before carving. This goes beyond
//! the paper (Fujinawa et al. 2017, Sec. 5.5.2 rounds once, by a threshold):
//! rounding loses up to a ball's worth of mass properties, and only carving
//! can win it back, so the ball set is chosen with carving in the loop.
//!
//! Each round ranks all flips and swaps (a ball moved to another pair) by the
//! cost the flip gives with the present carving kept, and judges the best
//! [`RefineOptions::candidates`] of them and up to
//! [`RefineOptions::removals`] ball removals by carving them near
//! themselves: the pairs within [`RefineOptions::rings`] steps of web
//! neighbours around the move are carved again, the rest of the carving
//! kept (`carving::carve_region`). That is a design in its own
//! right, so a move that lowers the cost carved near itself lowers it; and
//! it costs the region, not the plate, so a round is linear in the pairs
//! rather than in pairs × candidates. The best improving move is kept, then
//! the round's other improving moves, best first (up to
//! [`RefineOptions::more_moves`]), each carved near itself on top and kept
//! when it lowers the cost again: on a large plate many moves improve at
//! once, and each would otherwise cost a round of its own. The round's
//! design is then carved whole, where the whole plate rebalances.
//!
//! Some moves lower the cost only through the whole plate's rebalance, so
//! when no candidate lowers it carved near itself, the best
//! [`RefineOptions::whole_checks`] of them are carved whole; the refinement
//! stops when none of those lowers it either.

use super::carving::{Carving, CarvingMemo};
use crate::design::cells::CellStates;
use crate::design::problem::{properties, ranked_moves, Move, StageInput};
use crate::error::{Error, Result};
use crate::geometry::AreaMoments;
use crate::mass::MassProperties;
use crate::material::Material;
use crate::outline::Symmetry;

/// Default flips judged per round.
pub const DEFAULT_CANDIDATES: usize = 6;
/// Default most ball removals judged per round besides the candidates.
pub const DEFAULT_REMOVALS: usize = 16;
/// Default most further improving moves of a round tried on top of its
/// best one.
pub const DEFAULT_MORE_MOVES: usize = 4;
/// Default steps of web neighbours around a move's pairs carved again when
/// the move is judged.
pub const DEFAULT_RINGS: usize = 5;
/// Default candidates carved whole in a round where none lowers the cost
/// carved near itself.
pub const DEFAULT_WHOLE_CHECKS: usize = 3;
/// Default most rounds.
pub const DEFAULT_MAX_ROUNDS: usize = 40;

/// How far the refinement searches.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RefineOptions {
    /// Best-ranked flips and swaps judged per round. Default
    /// [`DEFAULT_CANDIDATES`] (6).
    pub candidates: usize,
    /// Most ball removals judged per round besides them. Default
    /// [`DEFAULT_REMOVALS`] (16).
    pub removals: usize,
    /// Most further improving moves of a round tried on top of its best
    /// one. Default [`DEFAULT_MORE_MOVES`] (4).
    pub more_moves: usize,
    /// Steps of web neighbours around a move's pairs carved again when the
    /// move is judged; at least 1 is taken, since a move changes the caps of
    /// its neighbours. Default [`DEFAULT_RINGS`] (5).
    pub rings: usize,
    /// Candidates carved whole in a round where none lowers the cost carved
    /// near itself. Default [`DEFAULT_WHOLE_CHECKS`] (3).
    pub whole_checks: usize,
    /// Most rounds. Default [`DEFAULT_MAX_ROUNDS`] (40).
    pub max_rounds: usize,
}

impl Default for RefineOptions {
    fn default() -> Self {
        RefineOptions {
            candidates: DEFAULT_CANDIDATES,
            removals: DEFAULT_REMOVALS,
            more_moves: DEFAULT_MORE_MOVES,
            rings: DEFAULT_RINGS,
            whole_checks: DEFAULT_WHOLE_CHECKS,
            max_rounds: DEFAULT_MAX_ROUNDS,
        }
    }
}

/// The refined design.
#[derive(Debug, Clone)]
pub struct Refined {
    /// Ball flags per pair.
    pub balls: Vec<bool>,
    /// Its carving: of every pair, or of the last move's region when that
    /// cost less than carving every pair again.
    pub carving: Carving,
    /// Total cost after carving.
    pub cost: f64,
    /// Flips accepted.
    pub flips: usize,
    /// Rounds of ranking and carving, the last one finding no better move.
    pub rounds: usize,
    /// The candidates' carvings: evaluated, and failed in a solver.
    pub tally: Tally,
}

/// What judging candidates counts.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Tally {
    /// Carvings evaluated: candidates carved near themselves, and designs
    /// carved whole (solved, or met before and looked up).
    pub evaluated: usize,
    /// Candidates whose carving failed in a solver: left out of the
    /// refinement, counted here and shown.
    pub failed: usize,
    /// The first failed carving's error.
    pub first_failure: Option<String>,
}

impl Refined {
    /// Takes the design `balls` carved by `carving` at `cost`, one flip more.
    fn keep(&mut self, cost: f64, balls: Vec<bool>, carving: Carving) {
        self.cost = cost;
        self.balls = balls;
        self.carving = carving;
        self.flips += 1;
    }
}

/// Refines `balls` with carving in the loop, starting from its carving
/// `first`; designs are carved by `memo` (of the same input and material),
/// which looks up ball sets met before when it carves them whole.
pub(crate) fn refine(
    input: &StageInput,
    material: &Material,
    balls: Vec<bool>,
    first: Carving,
    memo: &CarvingMemo,
    options: &RefineOptions,
) -> Result<Refined> {
    let r = Refiner {
        input,
        material,
        memo,
        options,
    };
    let mut best = Refined {
        cost: input
            .cost(&properties(input, material, &balls, &first.beta))?
            .total,
        balls,
        carving: first,
        flips: 0,
        rounds: 0,
        tally: Tally::default(),
    };
    for _ in 0..options.max_rounds {
        best.rounds += 1;
        if !r.round(&mut best)? {
            break;
        }
    }
    Ok(best)
}

/// A candidate carved near itself: its cost, its move, its balls and its
/// carving.
type Near = (f64, Move, Vec<bool>, Carving);

/// What one refinement works with.
struct Refiner<'a> {
    input: &'a StageInput<'a>,
    material: &'a Material,
    memo: &'a CarvingMemo<'a>,
    options: &'a RefineOptions,
}

/// Whether cost `c` lowers `cost` beyond rounding.
fn lowers(c: f64, cost: f64) -> bool {
    c < cost - 1e-9 * (1.0 + cost.abs())
}

impl Refiner<'_> {
    /// A candidate's cost and carving, counted as evaluated once carved;
    /// `None` when it cannot be carved within the mass limit, when its
    /// carving fails in a solver (counted as failed) or when the design is
    /// over the mass limit. Any other error is heft's own and returned.
    fn judge(
        &self,
        balls: &[bool],
        carving: Result<Carving>,
        tally: &mut Tally,
    ) -> Result<Option<(f64, Carving)>> {
        let carving = match carving {
            Ok(c) => c,
            Err(Error::Infeasible(_)) => return Ok(None),
            Err(e @ Error::Solver { .. }) => {
                tally.failed += 1;
                tally.first_failure.get_or_insert_with(|| e.to_string());
                return Ok(None);
            }
            Err(e) => return Err(e),
        };
        tally.evaluated += 1;
        let props = properties(self.input, self.material, balls, &carving.beta);
        if props.mass_g > self.input.max_mass_g {
            return Ok(None);
        }
        Ok(Some((self.input.cost(&props)?.total, carving)))
    }

    /// `balls` carved whole.
    fn recarve(&self, balls: &[bool], tally: &mut Tally) -> Result<Option<(f64, Carving)>> {
        self.judge(balls, self.memo.carve(balls), tally)
    }

    /// `balls` carved near the pairs move `m` changed, the rest of `beta`
    /// kept; a region that cannot keep the mass limit alone (a ball added
    /// where the limit binds) leaves the candidate to the whole plate.
    fn carve_near(
        &self,
        balls: &[bool],
        beta: &[f64],
        m: Move,
        tally: &mut Tally,
    ) -> Result<Option<(f64, Carving)>> {
        let near = region(self.input, balls, m, self.options.rings);
        match self.memo.carve_region(balls, beta, &near) {
            Err(Error::Infeasible(_)) => self.judge(balls, self.memo.carve(balls), tally),
            carving => self.judge(balls, carving, tally),
        }
    }

    /// One round of ranking and carving; false when no move lowered the
    /// cost.
    fn round(&self, best: &mut Refined) -> Result<bool> {
        let current = properties(self.input, self.material, &best.balls, &best.carving.beta);
        let flip_delta = self.flip_deltas(best);
        let moves = self.candidate_moves(best, current, &flip_delta);
        // Every candidate carved near itself, cheapest first.
        let mut near: Vec<Near> = Vec::new();
        for m in moves {
            let mut b = best.balls.clone();
            m.apply(&mut b);
            if let Some((c, carving)) =
                self.carve_near(&b, &best.carving.beta, m, &mut best.tally)?
            {
                near.push((c, m, b, carving));
            }
        }
        near.sort_by(|x, y| x.0.total_cmp(&y.0));
        let improving = near.iter().take_while(|n| lowers(n.0, best.cost)).count();
        if improving == 0 {
            return self.settle_whole(best, &near);
        }
        near.truncate(improving.min(1 + self.options.more_moves));
        // On a grid of unpaired cells the offset is balanced by the whole
        // plate: moves judged near themselves one on top of another can end
        // worse, carved whole, than the best one alone.
        let alone = (self.input.grid.options.symmetry == Symmetry::None && near.len() > 1)
            .then(|| near[0].2.clone());
        self.take_improving(best, near)?;
        // The round's design carved whole: the whole plate rebalances.
        if let Some((c, carving)) = self.recarve(&best.balls, &mut best.tally)? {
            if lowers(c, best.cost) {
                best.cost = c;
                best.carving = carving;
            }
        }
        if let Some(b) = alone.filter(|b| *b != best.balls) {
            if let Some((c, carving)) = self.recarve(&b, &mut best.tally)? {
                if lowers(c, best.cost) {
                    best.keep(c, b, carving);
                }
            }
        }
        Ok(true)
    }

    /// What flipping each pair changes, the rest of the carving kept; a
    /// pair that loses its ball starts fully carved, as carving does.
    fn flip_deltas(&self, best: &Refined) -> Vec<MassProperties> {
        let (input, grid) = (self.input, self.input.grid);
        let c = grid.options.cell_size_mm;
        (0..grid.pairs.len())
            .map(|p| {
                let pair = &grid.pairs[p];
                let ball = CellStates::sum(&input.states.ball_in_socket, pair);
                if best.balls[p] {
                    -(ball + CellStates::sum(&input.states.carved_max, pair))
                } else {
                    let side = c * best.carving.beta[p].sqrt();
                    ball + pair
                        .iter()
                        .map(|&i| {
                            MassProperties::plate(
                                &AreaMoments::square(grid.centers[i], side),
                                self.material,
                            )
                        })
                        .sum::<MassProperties>()
                }
            })
            .collect()
    }

    /// The round's candidate moves: the best ranked with the carving kept,
    /// then removals.
    ///
    /// Taking a ball out is ranked far too low with the carving kept (the
    /// mass properties it loses are won back only by uncarving around it),
    /// so removals are judged after carving: every one on a small plate,
    /// the `options.removals` the kept carving ranks best on a large one
    /// (so that a round is linear in the pairs).
    fn candidate_moves(
        &self,
        best: &Refined,
        current: MassProperties,
        flip_delta: &[MassProperties],
    ) -> Vec<Move> {
        let input = self.input;
        let mut moves: Vec<Move> = ranked_moves(
            input,
            current,
            flip_delta,
            &best.balls,
            self.options.candidates,
        )
        .into_iter()
        .map(|(_, m)| m)
        .collect();
        let mut removals: Vec<(f64, usize)> = (0..input.grid.pairs.len())
            .filter(|&p| best.balls[p] && !moves.contains(&Move::Flip(p)))
            .map(|p| {
                let c = input
                    .cost(&(current + flip_delta[p]))
                    .map_or(f64::INFINITY, |c| c.total);
                (c, p)
            })
            .collect();
        removals.sort_by(|x, y| x.0.total_cmp(&y.0));
        moves.extend(
            removals
                .iter()
                .take(self.options.removals)
                .map(|&(_, p)| Move::Flip(p)),
        );
        moves
    }

    /// No move lowers the cost carved near itself: the best few are carved
    /// whole, where the whole plate rebalances; false when none lowers it
    /// then either.
    fn settle_whole(&self, best: &mut Refined, near: &[Near]) -> Result<bool> {
        let mut kept: Option<(f64, Vec<bool>, Carving)> = None;
        for (_, _, b, _) in near.iter().take(self.options.whole_checks) {
            if let Some((c, carving)) = self.recarve(b, &mut best.tally)? {
                if lowers(c, kept.as_ref().map_or(best.cost, |k| k.0)) {
                    kept = Some((c, b.clone(), carving));
                }
            }
        }
        let Some((c, b, carving)) = kept else {
            return Ok(false);
        };
        best.keep(c, b, carving);
        Ok(true)
    }

    /// The best move, then the round's other improving moves, best first,
    /// each carved near itself on top of the ones kept and kept when it
    /// still lowers the cost.
    fn take_improving(&self, best: &mut Refined, near: Vec<Near>) -> Result<()> {
        let mut near = near.into_iter();
        if let Some((c, _, b, carving)) = near.next() {
            best.keep(c, b, carving);
        }
        for (_, m, _, _) in near {
            let applies = match m {
                Move::Flip(p) => best.balls[p] || self.input.webs.ball_allowed(p, &best.balls),
                Move::Swap(a, q) => {
                    best.balls[a] && !best.balls[q] && {
                        let mut without = best.balls.clone();
                        without[a] = false;
                        self.input.webs.ball_allowed(q, &without)
                    }
                }
            };
            if !applies {
                continue;
            }
            let mut b = best.balls.clone();
            m.apply(&mut b);
            let Some((c, carving)) = self.carve_near(&b, &best.carving.beta, m, &mut best.tally)?
            else {
                continue;
            };
            if lowers(c, best.cost) {
                best.keep(c, b, carving);
            }
        }
        Ok(())
    }
}

/// The pairs within `rings` (at least 1) steps of web neighbours of the
/// pairs `m` changes, without the balls of `balls`, in order: the region
/// whose carving a move changes first (the caps it changes are on its
/// neighbours).
fn region(input: &StageInput, balls: &[bool], m: Move, rings: usize) -> Vec<usize> {
    let mut frontier: Vec<usize> = match m {
        Move::Flip(p) => vec![p],
        Move::Swap(a, b) => vec![a, b],
    };
    let mut seen: std::collections::HashSet<usize> = frontier.iter().copied().collect();
    for _ in 0..rings.max(1) {
        let mut next = Vec::new();
        for &p in &frontier {
            next.extend(
                input.webs.neighbours[p]
                    .iter()
                    .copied()
                    .filter(|&q| seen.insert(q)),
            );
        }
        frontier = next;
    }
    let mut region: Vec<usize> = seen.into_iter().filter(|&p| !balls[p]).collect();
    region.sort_unstable();
    region
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::design::layout::Prepared;
    use crate::design::request::DesignRequest;
    use crate::design::DesignOptions;
    use crate::material::Catalog;
    use crate::outline::{Outline, ShapeSize};
    use crate::perception::Model;

    /// A candidate whose carving fails in a solver is left out and counted
    /// with its error; one that cannot keep the mass limit is left out
    /// uncounted; any other error is heft's own and returned.
    #[test]
    fn regression_a_failed_carving_is_counted_not_swallowed() {
        let paper = crate::design::testing::PaperFrame::new();
        let req = paper.request(300.0, 160.0);
        let prepared = Prepared::new(&req).unwrap();
        let input = prepared.input(&req);
        let memo = CarvingMemo::new(&input, req.material, 0.81, 2.0);
        let options = RefineOptions::default();
        let r = Refiner {
            input: &input,
            material: req.material,
            memo: &memo,
            options: &options,
        };
        let balls = vec![false; prepared.grid.pairs.len()];
        let mut tally = Tally::default();
        let mut judge = |e: Error| r.judge(&balls, Err(e), &mut tally);
        let solver = || Error::Solver {
            stage: "inner carving".into(),
            iterations: 7,
            cost: 1.0,
            reason: "MaxIterations".into(),
        };
        assert!(judge(solver()).unwrap().is_none());
        assert!(judge(solver()).unwrap().is_none());
        assert!(judge(Error::Infeasible("over the limit".into()))
            .unwrap()
            .is_none());
        assert!(matches!(
            judge(Error::Internal("a bug".into())),
            Err(Error::Internal(_))
        ));
        assert_eq!(tally.failed, 2);
        assert!(
            tally
                .first_failure
                .as_deref()
                .is_some_and(|m| m.contains("inner carving")),
            "{tally:?}"
        );
        assert_eq!(tally.evaluated, 0);
    }

    /// On a 400 × 500 mm frame over the handle (1,911 cells) several moves
    /// improve in one round; the refinement keeps more of them than it has
    /// rounds, needs fewer rounds than it does keeping one move a round, and
    /// its cost is the cost of its design.
    #[test]
    fn a_round_keeps_more_than_one_improving_move() {
        let (w, l) = (400.0, 500.0);
        let outline = Outline::new(
            "frame-400x500".into(),
            vec![
                [-15.0, -40.0],
                [15.0, -40.0],
                [15.0, 40.0],
                [w / 2.0, 40.0],
                [w / 2.0, 40.0 + l],
                [-w / 2.0, 40.0 + l],
                [-w / 2.0, 40.0],
                [-15.0, 40.0],
            ],
            crate::outline::Handle {
                width_mm: 30.0,
                length_mm: 80.0,
            },
            std::path::Path::new("frame-400x500"),
        )
        .unwrap();
        let catalog = Catalog::builtin();
        let model = Model::true_size_prior();
        let req = DesignRequest {
            target: ShapeSize {
                length_mm: 588.0,
                width_mm: 314.0,
            },
            target_offset_mm: None,
            outline: &outline,
            material: catalog.material("mdf-5.5").unwrap(),
            weight: catalog.weight("lead-9").unwrap(),
            model: &model,
            options: DesignOptions {
                max_mass_g: 577.0,
                ..DesignOptions::default()
            },
            carve_caps: None,
        };
        let prepared = Prepared::new(&req).unwrap();
        let input = prepared.input(&req);
        // The threshold start of the whole run's weight placement.
        let placement = crate::design::run(&req).unwrap().placement;
        let (beta, feature) = (req.options.max_carve_ratio, req.options.min_feature_mm);
        let memo = CarvingMemo::new(&input, req.material, beta, feature);
        let balls = placement.local_search.clone();
        let first = memo.carve(&balls).unwrap();
        let first_cost = input
            .cost(&properties(&input, req.material, &balls, &first.beta))
            .unwrap()
            .total;
        let options = RefineOptions::default();
        let refined = refine(
            &input,
            req.material,
            balls.clone(),
            first.clone(),
            &memo,
            &options,
        )
        .unwrap();
        let one_a_round = RefineOptions {
            more_moves: 0,
            ..options
        };
        let slower = refine(&input, req.material, balls, first, &memo, &one_a_round).unwrap();
        assert!(
            refined.flips >= refined.rounds,
            "{} flips in {} rounds",
            refined.flips,
            refined.rounds
        );
        assert!(
            refined.rounds < slower.rounds,
            "{} rounds, one move a round {}",
            refined.rounds,
            slower.rounds
        );
        assert!(
            refined.cost < first_cost,
            "{} against {first_cost}",
            refined.cost
        );
        let again = input
            .cost(&properties(
                &input,
                req.material,
                &refined.balls,
                &refined.carving.beta,
            ))
            .unwrap()
            .total;
        assert!((again - refined.cost).abs() <= 1e-9 * again.abs());
    }

    /// Paper frame, target 320 × 160 mm: a move there lowers the cost only
    /// when the carving five rings around it changes too. With four rings
    /// the refinement stopped at 139.20 g; with the whole plate carved for
    /// every candidate it reached 138.70 g, as it does now.
    #[test]
    fn regression_paper_frame_320x160_finds_the_design_of_whole_carvings() {
        let paper = crate::design::testing::PaperFrame::new();
        let req = paper.request(320.0, 160.0);
        let design = crate::design::run(&req).unwrap();
        let mass_g = design.refined_terms.e_mass_g;
        assert!(mass_g < 138.71, "{mass_g} g");
    }
}

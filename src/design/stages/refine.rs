//! Flip refinement after inner carving: a local search over ball flips and
//! swaps in which every candidate is judged by the cost it has after inner
//! carving is solved again, not by the cost before carving. This goes beyond
//! the paper (Fujinawa et al. 2017, Sec. 5.5.2 rounds once, by a threshold):
//! rounding loses up to a ball's worth of mass properties, and only carving
//! can win it back, so the ball set is chosen with carving in the loop.
//!
//! Each round ranks all flips and swaps (a ball moved to another pair) by the
//! cost the flip gives with the present carving kept, re-carves the best
//! [`DEFAULT_CANDIDATES`] of them and up to [`DEFAULT_REMOVALS`] ball
//! removals, and keeps the best if it lowers the cost; it stops when none
//! does. The round's other improving moves, best first (up to
//! [`DEFAULT_MORE_MOVES`]), are then added one at a time, each kept when the
//! design re-carved with it costs less again: on a large plate many moves
//! improve at once, and each would otherwise cost a round of its own.

use super::carving::{Carving, CarvingMemo};
use crate::design::cells::CellStates;
use crate::design::problem::{properties, ranked_moves, Move, StageInput};
use crate::error::Result;
use crate::geometry::AreaMoments;
use crate::mass::MassProperties;
use crate::material::Material;

/// Default flips re-carved per round.
pub const DEFAULT_CANDIDATES: usize = 6;
/// Default most ball removals re-carved per round besides the candidates.
pub const DEFAULT_REMOVALS: usize = 16;
/// Default most further improving moves of a round tried on top of its
/// best one.
pub const DEFAULT_MORE_MOVES: usize = 4;
/// Default most rounds.
pub const DEFAULT_MAX_ROUNDS: usize = 40;

/// The refined design.
#[derive(Debug, Clone)]
pub struct Refined {
    /// Ball flags per pair.
    pub balls: Vec<bool>,
    /// Its carving.
    pub carving: Carving,
    /// Total cost after carving.
    pub cost: f64,
    /// Flips accepted.
    pub flips: usize,
    /// Candidate carvings evaluated (solved, or met before and looked up).
    pub evaluated: usize,
    /// Rounds of ranking and re-carving, the last one finding no better move.
    pub rounds: usize,
}

/// Refines `balls` with carving in the loop, starting from its carving
/// `first`; the candidates are carved by `memo` (of the same input and
/// material), which looks up ball sets met before.
pub(crate) fn refine(
    input: &StageInput,
    material: &Material,
    balls: Vec<bool>,
    first: Carving,
    memo: &CarvingMemo,
) -> Result<Refined> {
    let grid = input.grid;
    let c = grid.options.cell_size_mm;
    let cost_of = |balls: &[bool], beta: &[f64]| -> Result<f64> {
        Ok(input.cost(&properties(input, material, balls, beta))?.total)
    };
    // A candidate's cost and carving, counted in `evaluated` once carved;
    // `None` when carving fails or the design is over the mass limit.
    let recarve = |balls: &[bool], evaluated: &mut usize| -> Result<Option<(f64, Carving)>> {
        let Ok(carving) = memo.carve(balls) else {
            return Ok(None);
        };
        *evaluated += 1;
        let props = properties(input, material, balls, &carving.beta);
        if props.mass_g > input.max_mass_g {
            return Ok(None);
        }
        Ok(Some((input.cost(&props)?.total, carving)))
    };
    let lowers = |c: f64, cost: f64| c < cost - 1e-9 * (1.0 + cost.abs());
    let mut best = Refined {
        cost: cost_of(&balls, &first.beta)?,
        balls,
        carving: first,
        flips: 0,
        evaluated: 0,
        rounds: 0,
    };
    for _ in 0..DEFAULT_MAX_ROUNDS {
        best.rounds += 1;
        let current = properties(input, material, &best.balls, &best.carving.beta);
        // What flipping each pair changes, the rest of the carving kept; a
        // pair that loses its ball starts fully carved, as carving does.
        let flip_delta: Vec<MassProperties> = (0..grid.pairs.len())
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
                                material,
                            )
                        })
                        .sum::<MassProperties>()
                }
            })
            .collect();
        let mut improved: Option<(f64, Vec<bool>, Carving)> = None;
        let mut improving: Vec<(f64, Move)> = Vec::new();
        let mut moves: Vec<Move> =
            ranked_moves(input, current, &flip_delta, &best.balls, DEFAULT_CANDIDATES)
                .into_iter()
                .map(|(_, m)| m)
                .collect();
        // Taking a ball out is ranked far too low with the carving kept (the
        // mass properties it loses are won back only by uncarving around it),
        // so removals are judged after carving: every one on a small plate,
        // the [`DEFAULT_REMOVALS`] the kept carving ranks best on a large
        // one (so that a round is linear in the pairs).
        let mut removals: Vec<(f64, usize)> = (0..grid.pairs.len())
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
                .take(DEFAULT_REMOVALS)
                .map(|&(_, p)| Move::Flip(p)),
        );
        for m in moves {
            let mut b = best.balls.clone();
            m.apply(&mut b);
            let Some((c, carving)) = recarve(&b, &mut best.evaluated)? else {
                continue;
            };
            if lowers(c, best.cost) {
                improving.push((c, m));
                if improved.as_ref().is_none_or(|i| c < i.0) {
                    improved = Some((c, b, carving));
                }
            }
        }
        let Some((c, b, carving)) = improved else {
            break;
        };
        best.cost = c;
        best.balls = b;
        best.carving = carving;
        best.flips += 1;
        // The round's other improving moves, best first, each added to the
        // design when it still lowers the cost after carving.
        improving.sort_by(|x, y| x.0.total_cmp(&y.0));
        for &(_, m) in improving.iter().skip(1).take(DEFAULT_MORE_MOVES) {
            let mut b = best.balls.clone();
            let applies = match m {
                Move::Flip(p) => best.balls[p] || input.webs.ball_allowed(p, &best.balls),
                Move::Swap(a, q) => {
                    best.balls[a] && !best.balls[q] && {
                        let mut without = best.balls.clone();
                        without[a] = false;
                        input.webs.ball_allowed(q, &without)
                    }
                }
            };
            if !applies {
                continue;
            }
            m.apply(&mut b);
            let Some((c, carving)) = recarve(&b, &mut best.evaluated)? else {
                continue;
            };
            if lowers(c, best.cost) {
                best.cost = c;
                best.balls = b;
                best.carving = carving;
                best.flips += 1;
            }
        }
    }
    Ok(best)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::design::pipeline::{DesignRequest, Prepared};
    use crate::design::DesignOptions;
    use crate::material::Catalog;
    use crate::outline::{Outline, ShapeSize};
    use crate::perception::Model;

    /// On a 400 × 500 mm frame over the handle (1,911 cells) several moves
    /// improve in one round; the refinement keeps more of them than it has
    /// rounds, and every one it keeps lowers the cost.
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
        let model = Model::default_prior();
        let req = DesignRequest {
            target: ShapeSize {
                length_mm: 588.0,
                width_mm: 314.0,
            },
            outline: &outline,
            material: catalog.material("mdf-5.5").unwrap(),
            weight: catalog.weight("lead-9").unwrap(),
            model: &model,
            options: DesignOptions {
                max_mass_g: 577.0,
                ..DesignOptions::default()
            },
        };
        let prepared = Prepared::new(&req).unwrap();
        let input = prepared.input(&req);
        // The threshold start of the whole run's weight placement.
        let placement = crate::design::run(&req).unwrap().placement;
        let (beta, feature) = (req.options.max_carve_ratio, req.options.min_feature_mm);
        let memo = CarvingMemo::new(&input, req.material, beta, feature);
        let balls = placement.threshold.clone();
        let first = memo.carve(&balls).unwrap();
        let first_cost = input
            .cost(&properties(&input, req.material, &balls, &first.beta))
            .unwrap()
            .total;
        let refined = refine(&input, req.material, balls, first, &memo).unwrap();
        assert!(
            refined.flips >= refined.rounds,
            "{} flips in {} rounds",
            refined.flips,
            refined.rounds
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
}

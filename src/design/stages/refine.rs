//! Flip refinement after inner carving: a local search over ball flips and
//! swaps in which every candidate is judged by the cost it has after inner
//! carving is solved again, not by the cost before carving. This goes beyond
//! the paper (Fujinawa et al. 2017, Sec. 5.5.2 rounds once, by a threshold):
//! rounding loses up to a ball's worth of mass properties, and only carving
//! can win it back, so the ball set is chosen with carving in the loop.
//!
//! Each round ranks all flips and swaps (a ball moved to another pair) by the cost the flip gives with the present
//! carving kept, re-carves the best [`DEFAULT_CANDIDATES`] of them and up to
//! [`DEFAULT_REMOVALS`] ball removals, and keeps the best if it lowers the
//! cost; it stops when none does.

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
}

/// Refines `balls` with carving in the loop, starting from its carving
/// `first`; the candidates' carvings are looked up in, and added to, `memo`.
pub(crate) fn refine(
    input: &StageInput,
    material: &Material,
    balls: Vec<bool>,
    first: Carving,
    max_carve_ratio: f64,
    min_feature_mm: f64,
    memo: &CarvingMemo,
) -> Result<Refined> {
    let grid = input.grid;
    let c = grid.options.cell_size_mm;
    let cost_of = |balls: &[bool], beta: &[f64]| -> Result<f64> {
        Ok(input.cost(&properties(input, material, balls, beta))?.total)
    };
    let mut best = Refined {
        cost: cost_of(&balls, &first.beta)?,
        balls,
        carving: first,
        flips: 0,
        evaluated: 0,
    };
    for _ in 0..DEFAULT_MAX_ROUNDS {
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
            let Ok(carving) = memo.carve(input, material, &b, max_carve_ratio, min_feature_mm)
            else {
                continue;
            };
            best.evaluated += 1;
            let props = properties(input, material, &b, &carving.beta);
            if props.mass_g > input.max_mass_g {
                continue;
            }
            let c = cost_of(&b, &carving.beta)?;
            if c < best.cost - 1e-9 * (1.0 + best.cost.abs())
                && improved.as_ref().is_none_or(|i| c < i.0)
            {
                improved = Some((c, b, carving));
            }
        }
        let Some((c, b, carving)) = improved else {
            break;
        };
        best.cost = c;
        best.balls = b;
        best.carving = carving;
        best.flips += 1;
    }
    Ok(best)
}

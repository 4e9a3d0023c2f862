//! What every stage of the design shares: the grid, the cells' state
//! properties, the target and the cost ([`StageInput`]); the mass properties
//! of a layout; and the ball-set moves ranked by their cost, used by the
//! local search of weight placement and by the flip refinement.
//!
//! # Units
//! mm, g, g·mm², g·mm (handle frame).

use super::cells::CellStates;
use super::cost::CostTerms;
use super::cost::Objective;
use super::grid::Grid;
use super::solver::SolverOptions;
use super::solver::{solve_cached, Problem, QpCache, SolveReport};
use super::space::{AffineSpace, DesignSpace};
use super::webs::WebRules;
use crate::error::Result;
use crate::mass::MassProperties;
use crate::material::Material;
use crate::outline::ShapeSize;
use crate::perception::Model;

/// Inputs shared by the stages.
pub struct StageInput<'a> {
    /// The grid.
    pub grid: &'a Grid,
    /// Per-cell state properties.
    pub states: &'a CellStates,
    /// The solid plate of the outline.
    pub plate: MassProperties,
    /// Perception model.
    pub model: &'a Model,
    /// Target.
    pub target: ShapeSize,
    /// Target lateral offset, mm, of an asymmetric design.
    pub target_offset_mm: Option<f64>,
    /// `w_S`, 1/mm².
    pub w_shape: f64,
    /// `w_m`, 1/g.
    pub w_mass: f64,
    /// The mass every stage keeps to, g: the user's limit less
    /// [`MASS_MARGIN_G`].
    pub max_mass_g: f64,
    /// Solver options.
    pub solver: SolverOptions,
    /// Web rules between neighbouring cuts.
    pub webs: &'a WebRules,
    /// The request's largest carving ratio per pair (#pairs), if any.
    pub carve_caps: Option<&'a [f64]>,
}

impl StageInput<'_> {
    /// Upper bound of pair `p`'s carving ratio given the balls: the web
    /// rules' and the request's own cap.
    pub(crate) fn carve_cap(&self, p: usize, balls: &[bool]) -> f64 {
        let cap = self.webs.carve_cap(p, balls);
        match self.carve_caps {
            Some(caps) => cap.min(caps[p]),
            None => cap,
        }
    }

    /// [`Self::carve_cap`] of every pair.
    pub(crate) fn carve_caps(&self, balls: &[bool]) -> Vec<f64> {
        (0..balls.len()).map(|p| self.carve_cap(p, balls)).collect()
    }
}

/// The optimizer keeps its designs this far under the user's mass limit, g:
/// a million times the float noise between its sums and the mass the checks
/// compute from the cut part (~1e-12 g), and far below what a scale reads, so
/// the mass check passes by construction.
pub const MASS_MARGIN_G: f64 = 1e-6;

/// Relative cost decrease at which a continuous solve that is rounded
/// afterwards (the placement's densities, the relaxation's start) has
/// converged: its densities are thresholded at ½, and the carving and
/// refinement that follow are solved to the solver's own tolerance.
pub const ROUNDED_SOLVE_TOLERANCE: f64 = 1e-6;

impl StageInput<'_> {
    /// Every cell carved to its largest square, no balls: the lightest design.
    pub(crate) fn all_carved(&self) -> MassProperties {
        self.states
            .carved_max
            .iter()
            .fold(self.plate, |acc, c| acc - *c)
    }

    /// What placing a ball in pair `p` adds to the all-carved design.
    pub(crate) fn ball_column(&self, p: usize) -> MassProperties {
        let pair = &self.grid.pairs[p];
        CellStates::sum(&self.states.ball_in_socket, pair)
            + CellStates::sum(&self.states.carved_max, pair)
    }

    /// The convex relaxation of the design space: per mirrored pair `p` a
    /// mixture of its three extreme states — carved to the largest square
    /// (the base), a ball (variable `2p`, `a_p`), solid (variable `2p + 1`,
    /// `s_p`) — with `a_p, s_p ≥ 0`, `a_p + s_p ≤ 1` and `a_p + a_q ≤ 1` for
    /// the pairs the web rules keep from both holding balls. The mass
    /// properties are affine in it; every fabricable design lies in it up to
    /// a square's own `s⁴/12` term and the smaller carvings next to balls.
    ///
    /// # Shapes
    /// 2 × #pairs variables, ball and solid alternating.
    pub(crate) fn relaxation(&self) -> AffineSpace {
        let grid = self.grid;
        let n = grid.pairs.len();
        let mut columns = Vec::with_capacity(2 * n);
        for p in 0..n {
            columns.push(self.ball_column(p));
            columns.push(CellStates::sum(&self.states.carved_max, &grid.pairs[p]));
        }
        let mut rows: Vec<(Vec<(usize, f64)>, f64)> = (0..n)
            .map(|p| (vec![(2 * p, 1.0), (2 * p + 1, 1.0)], 1.0))
            .collect();
        let mut upper = vec![1.0; 2 * n];
        for &(p, q) in &self.webs.ball_conflicts {
            if p == q {
                upper[2 * p] = 0.0;
            } else {
                rows.push((vec![(2 * p, 1.0), (2 * q, 1.0)], 1.0));
            }
        }
        AffineSpace {
            base: self.all_carved(),
            columns,
            lower: vec![0.0; 2 * n],
            upper,
            rows,
        }
    }

    /// Balls where `alpha ≥ 0.5`, the most certain first, each only where
    /// the web rules allow it beside those already placed.
    pub(crate) fn threshold(&self, alpha: &[f64]) -> Vec<bool> {
        let mut by_alpha: Vec<usize> = (0..alpha.len()).filter(|&p| alpha[p] >= 0.5).collect();
        by_alpha.sort_by(|&a, &b| alpha[b].total_cmp(&alpha[a]));
        let mut balls = vec![false; alpha.len()];
        for p in by_alpha {
            if self.webs.ball_allowed(p, &balls) {
                balls[p] = true;
            }
        }
        balls
    }

    /// Minimizes the design cost (Eq. 7 for the target) over `space` from
    /// `x0` within the mass limit; `stage` names the caller in errors.
    pub(crate) fn minimize_cost(
        &self,
        stage: &str,
        space: &dyn DesignSpace,
        x0: &[f64],
    ) -> Result<SolveReport> {
        self.minimize_cost_cached(
            stage,
            space,
            x0,
            self.solver.tolerance,
            &mut QpCache::default(),
        )
    }

    /// [`Self::minimize_cost`] to the looser of `tolerance` and the
    /// solver's own, with the interior-point solver held in `cache` from
    /// earlier solves over a space of the same pattern.
    pub(crate) fn minimize_cost_cached(
        &self,
        stage: &str,
        space: &dyn DesignSpace,
        x0: &[f64],
        tolerance: f64,
        cache: &mut QpCache,
    ) -> Result<SolveReport> {
        let objective = Objective::design(
            self.target,
            self.target_offset_mm,
            self.w_shape,
            self.w_mass,
        );
        let options = SolverOptions {
            tolerance: tolerance.max(self.solver.tolerance),
            ..self.solver
        };
        let problem = Problem {
            stage,
            space,
            model: self.model,
            objective: &objective,
            max_mass_g: self.max_mass_g,
        };
        solve_cached(&problem, x0, &options, cache)
    }

    /// Design cost of mass properties `p`.
    pub fn cost(&self, p: &MassProperties) -> Result<CostTerms> {
        Ok(CostTerms::evaluate(
            self.model,
            p,
            self.target,
            self.target_offset_mm,
            self.w_shape,
            self.w_mass,
        )?
        .0)
    }
}

/// Mass properties of a design with balls `balls` and carving ratios `beta`.
pub fn properties(
    input: &StageInput,
    material: &Material,
    balls: &[bool],
    beta: &[f64],
) -> MassProperties {
    input
        .states
        .layout_properties(input.plate, input.grid, material, balls, beta)
}

/// A change of the ball set.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Move {
    /// Add or remove the ball of one pair.
    Flip(usize),
    /// Move a ball from the first pair to the second.
    Swap(usize, usize),
}

impl Move {
    /// Applies the move to ball flags.
    pub fn apply(self, balls: &mut [bool]) {
        match self {
            Move::Flip(p) => balls[p] = !balls[p],
            Move::Swap(a, b) => {
                balls[a] = false;
                balls[b] = true;
            }
        }
    }
}

/// Pairs a ball may be swapped to in one ranking: the best-ranked single
/// additions.
pub const SWAP_PARTNERS: usize = 48;

/// Every flip, and every swap of a ball to one of the [`SWAP_PARTNERS`]
/// best-ranked additions, ranked by the cost of `current + delta`, where
/// `flip_delta[p]` is what flipping pair `p` changes; moves over the mass
/// limit, against the web rules or outside the model's domain are left out.
/// Returns at most `keep`.
pub(crate) fn ranked_moves(
    input: &StageInput,
    current: MassProperties,
    flip_delta: &[MassProperties],
    balls: &[bool],
    keep: usize,
) -> Vec<(f64, Move)> {
    let n = balls.len();
    // The cost of a move's mass properties, when within the mass limit and
    // the model's domain.
    let cost_within = |props: MassProperties| {
        if props.mass_g <= input.max_mass_g {
            input.cost(&props).ok().map(|c| c.total)
        } else {
            None
        }
    };
    let mut out: Vec<(f64, Move)> = Vec::new();
    let webs = input.webs;
    // Swaps move a ball to one of the pairs whose own addition ranks best
    // (a ball's move is worth about its removal plus the addition), so a
    // round is linear in the pairs, not in pairs × balls. Every addition is
    // costed once, for its flip and for its rank as a partner.
    let mut additions: Vec<(f64, usize)> = Vec::new();
    for p in 0..n {
        let props = current + flip_delta[p];
        if balls[p] {
            out.extend(cost_within(props).map(|c| (c, Move::Flip(p))));
            continue;
        }
        let Ok(c) = input.cost(&props) else {
            continue;
        };
        additions.push((c.total, p));
        if props.mass_g <= input.max_mass_g && webs.ball_allowed(p, balls) {
            out.push((c.total, Move::Flip(p)));
        }
    }
    if additions.len() > SWAP_PARTNERS {
        additions.select_nth_unstable_by(SWAP_PARTNERS, |x, y| x.0.total_cmp(&y.0));
        additions.truncate(SWAP_PARTNERS);
    }
    let mut without = balls.to_vec();
    for a in (0..n).filter(|&a| balls[a]) {
        without[a] = false;
        for b in additions.iter().map(|&(_, b)| b).filter(|&b| b != a) {
            if webs.ball_allowed(b, &without) {
                let props = current + flip_delta[a] + flip_delta[b];
                out.extend(cost_within(props).map(|c| (c, Move::Swap(a, b))));
            }
        }
        without[a] = true;
    }
    out.sort_by(|x, y| x.0.total_cmp(&y.0));
    out.truncate(keep);
    out
}

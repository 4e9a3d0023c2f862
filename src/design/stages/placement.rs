//! Weight placement, Fujinawa et al. 2017, Sec. 5.5.2: starting from every
//! cell carved to its largest square, a density ratio `α_p ∈ [0, 1]` per
//! mirrored pair scales the change a ball makes (the ball, minus the socket it
//! sits in, plus the carving it replaces), so the mass properties are affine
//! in `α`. The continuous problem is solved with the constrained solver of
//! [`crate::design::solver`], then rounded to balls: by the paper's threshold at 0.5,
//! and then by a best-improvement local search over flips and swaps (a ball
//! moved to another pair) that keeps the mass limit. Both costs are reported.

use crate::design::cost::CostTerms;
use crate::design::problem::{ranked_moves, StageInput, ROUNDED_SOLVE_TOLERANCE};
use crate::design::solver::{QpCache, SolveReport};
use crate::design::space::AffineSpace;
use crate::error::Result;
use crate::mass::MassProperties;

/// The result of weight placement.
#[derive(Debug, Clone)]
pub struct Placement {
    /// Continuous density ratios, one per pair.
    pub alpha: Vec<f64>,
    /// Solver diagnostics of the continuous problem.
    pub report: SolveReport,
    /// Cost of the continuous optimum (a lower bound for the rounded designs).
    pub cost_continuous: CostTerms,
    /// Balls by thresholding at 0.5, one flag per pair.
    pub threshold: Vec<bool>,
    /// Its cost.
    pub cost_threshold: CostTerms,
    /// Balls after the local search.
    pub local_search: Vec<bool>,
    /// Its cost.
    pub cost_local_search: CostTerms,
    /// Flips the local search made.
    pub flips: usize,
}

/// Runs weight placement, its solver started from `warm` (densities of an
/// earlier placement on the same grid, scaled within the mass limit) or
/// from no balls, with the interior-point solver held in `cache`.
pub fn place(input: &StageInput, warm: Option<&[f64]>, cache: &mut QpCache) -> Result<Placement> {
    let n = input.grid.pairs.len();
    let base = input.all_carved();
    let columns: Vec<MassProperties> = (0..n).map(|p| input.ball_column(p)).collect();
    // Pairs whose sockets would be too close cannot both hold balls.
    let mut upper = vec![1.0; n];
    let mut rows = Vec::new();
    for &(p, q) in &input.webs.ball_conflicts {
        if p == q {
            upper[p] = 0.0;
        } else {
            rows.push((vec![(p, 1.0), (q, 1.0)], 1.0));
        }
    }
    let space = AffineSpace {
        base,
        columns: columns.clone(),
        lower: vec![0.0; n],
        upper,
        rows,
    };
    let x0 = match warm {
        Some(a) if a.len() == n => space.toward_base_within(a.to_vec(), input.max_mass_g),
        _ => vec![0.0; n],
    };
    let report = input.minimize_cost_cached(
        "weight placement",
        &space,
        &x0,
        ROUNDED_SOLVE_TOLERANCE,
        cache,
    )?;
    let alpha = report.x.clone();
    let props = |balls: &[bool]| {
        balls
            .iter()
            .zip(&columns)
            .filter(|(b, _)| **b)
            .fold(base, |acc, (_, c)| acc + *c)
    };
    let continuous = columns
        .iter()
        .zip(&alpha)
        .fold(base, |acc, (c, &a)| acc + *c * a);
    let cost_continuous = input.cost(&continuous)?;

    // The paper's rounding: threshold at 0.5 (most certain first, keeping the
    // web rules), then drop the least certain balls while over the mass limit.
    let mut threshold = input.threshold(&alpha);
    let mut order: Vec<usize> = (0..n).filter(|&p| threshold[p]).collect();
    order.sort_by(|&a, &b| alpha[a].total_cmp(&alpha[b]));
    for p in order {
        if props(&threshold).mass_g <= input.max_mass_g {
            break;
        }
        threshold[p] = false;
    }
    let cost_threshold = input.cost(&props(&threshold))?;

    // Local search: the best flip or swap while it lowers the cost.
    let mut balls = threshold.clone();
    let mut current = props(&balls);
    let mut cost = cost_threshold.total;
    let mut flips = 0;
    for _ in 0..(4 * n + 16) {
        let delta: Vec<MassProperties> = (0..n)
            .map(|p| if balls[p] { -columns[p] } else { columns[p] })
            .collect();
        let Some(&(c, m)) = ranked_moves(input, current, &delta, &balls, 1).first() else {
            break;
        };
        if c >= cost - 1e-12 * (1.0 + cost.abs()) {
            break;
        }
        m.apply(&mut balls);
        current = props(&balls);
        cost = c;
        flips += 1;
    }
    let cost_local_search = input.cost(&current)?;
    Ok(Placement {
        alpha,
        report,
        cost_continuous,
        threshold,
        cost_threshold,
        local_search: balls,
        cost_local_search,
        flips,
    })
}

//! Inner carving, Fujinawa et al. 2017, Sec. 5.5.3: with the balls placed, a
//! carving ratio `β_p ∈ [0, β_max]` (default 0.81, a 9 × 9 mm square; less
//! next to a ball, by the web rules of [`crate::design::webs`]) per remaining pair; a cell loses a centred square of side `c √β`, so its mass is
//! proportional to `β`. A square smaller than the minimum feature is not cut:
//! pairs that end between 0 and the ratio of the minimum feature are fixed to
//! the nearer of the two and the rest solved again, until none is left there.

use crate::design::problem::{StageInput, MASS_MARGIN_G};
use crate::design::solver::SolveReport;
use crate::design::space::{CarvingSpace, DesignSpace};
use crate::error::{Error, Result};
use crate::material::Material;
use std::collections::HashMap;
use std::sync::Mutex;

/// Most re-solves for the minimum-feature rule.
pub const MAX_SNAP_ROUNDS: usize = 8;
/// Ratios below this are zero (interior-point residue).
const ZERO_RATIO: f64 = 1e-6;

/// The result of inner carving.
#[derive(Debug, Clone)]
pub struct Carving {
    /// Carving ratio per pair (0 for ball pairs).
    pub beta: Vec<f64>,
    /// Diagnostics of the last solve.
    pub report: SolveReport,
    /// Solves made (1 + re-solves for the minimum feature).
    pub rounds: usize,
}

/// Carves more where it can until `x` is within `max_mass_g`: the solver
/// meets the mass row only to its tolerance (~1e-8 relative) and snapping may
/// add a small square's worth. A pair's mass is linear in `β`, so each step
/// is exact: carved pairs are carved further toward their cap, the most room
/// first, and only then an uncarved pair is opened at the minimum feature.
fn within_mass_limit(
    space: &CarvingSpace,
    x: &mut [f64],
    beta_min: f64,
    max_mass_g: f64,
) -> Result<()> {
    let mass = |x: &[f64]| space.eval(x).0.mass_g;
    // Mass removed per unit of β, per pair, g.
    let rate: Vec<f64> = space
        .pairs
        .iter()
        .map(|p| {
            p.len() as f64
                * space.cell_size_mm.powi(2)
                * space.material.thickness_mm
                * space.material.density_g_per_mm3()
        })
        .collect();
    let mut order: Vec<usize> = (0..x.len()).collect();
    order.sort_by(|&a, &b| (space.upper[b] - x[b]).total_cmp(&(space.upper[a] - x[a])));
    let opened = order.iter().copied().filter(|&j| x[j] >= beta_min);
    let closed = order.iter().copied().filter(|&j| x[j] < beta_min);
    let candidates: Vec<usize> = opened.chain(closed).collect();
    for j in candidates {
        let excess = mass(x) - max_mass_g;
        if excess <= 0.0 {
            return Ok(());
        }
        if space.upper[j] - space.lower[j] <= 1e-12 || space.upper[j] < beta_min {
            continue;
        }
        let from = x[j].max(beta_min);
        // 1 % more than the linear step, so rounding cannot leave it over.
        let want = x[j] + 1.01 * excess / rate[j];
        x[j] = want.max(from).min(space.upper[j]);
    }
    // `max_mass_g` keeps MASS_MARGIN_G under the user's limit: an excess
    // under half of it (the placement's lightest carving and this one
    // summed in another order, a solve's tolerance) still keeps that.
    let m = mass(x);
    if m > max_mass_g + MASS_MARGIN_G / 2.0 {
        return Err(Error::Infeasible(format!(
            "inner carving: {m:.6} g with every free pair carved as far as it may, over the {max_mass_g} g limit"
        )));
    }
    Ok(())
}

/// The mass of the lightest design with `balls`: every other pair carved as
/// far as the web rules beside the balls allow (at most `max_carve_ratio`), g.
/// Inner carving can keep the mass limit exactly when this is within it.
pub(crate) fn lightest_mass_g(
    input: &StageInput,
    material: &Material,
    balls: &[bool],
    max_carve_ratio: f64,
) -> f64 {
    let caps: Vec<f64> = input
        .carve_caps(balls)
        .into_iter()
        .zip(balls)
        .map(|(v, &b)| if b { 0.0 } else { v.min(max_carve_ratio) })
        .collect();
    crate::design::problem::properties(input, material, balls, &caps).mass_g
}

/// Inner carvings already solved for one stage input, material, largest
/// ratio and minimum feature, by their ball sets. [`carve`] is
/// deterministic in the balls, so a ball set met again (by another rounding
/// start, or in a later round of the refinement) is looked up rather than
/// solved again; the starts of a layout, refined side by side, share one.
pub(crate) struct CarvingMemo<'a> {
    input: &'a StageInput<'a>,
    material: &'a Material,
    max_carve_ratio: f64,
    min_feature_mm: f64,
    solved: Mutex<HashMap<Vec<bool>, Carving>>,
}

impl<'a> CarvingMemo<'a> {
    /// An empty memo of the carvings of `input` in `material`.
    pub(crate) fn new(
        input: &'a StageInput<'a>,
        material: &'a Material,
        max_carve_ratio: f64,
        min_feature_mm: f64,
    ) -> Self {
        CarvingMemo {
            input,
            material,
            max_carve_ratio,
            min_feature_mm,
            solved: Mutex::default(),
        }
    }

    /// [`carve`] of `balls`, or the carving solved before for them.
    pub(crate) fn carve(&self, balls: &[bool]) -> Result<Carving> {
        let known = self.solved.lock().ok().and_then(|m| m.get(balls).cloned());
        if let Some(c) = known {
            return Ok(c);
        }
        let c = carve(
            self.input,
            self.material,
            balls,
            self.max_carve_ratio,
            self.min_feature_mm,
        )?;
        if let Ok(mut m) = self.solved.lock() {
            m.insert(balls.to_vec(), c.clone());
        }
        Ok(c)
    }

    /// [`carve_region`] of `balls` in `region`, the other pairs at `beta`
    /// (not memoized: it depends on `beta`).
    pub(crate) fn carve_region(
        &self,
        balls: &[bool],
        beta: &[f64],
        region: &[usize],
    ) -> Result<Carving> {
        carve_region(
            self.input,
            self.material,
            balls,
            beta,
            region,
            self.max_carve_ratio,
            self.min_feature_mm,
        )
    }
}

/// Runs inner carving for the pairs without balls.
pub(crate) fn carve(
    input: &StageInput,
    material: &Material,
    balls: &[bool],
    max_carve_ratio: f64,
    min_feature_mm: f64,
) -> Result<Carving> {
    let free: Vec<usize> = (0..input.grid.pairs.len()).filter(|&p| !balls[p]).collect();
    let kept = vec![0.0; balls.len()];
    carve_pairs(
        input,
        material,
        balls,
        (&free, &kept),
        |_, cap| cap,
        max_carve_ratio,
        min_feature_mm,
    )
}

/// Inner carving of the pairs of `region` only (pairs without balls, every
/// pair whose cap the balls change among them), the others keeping their
/// ratio in `beta`: the carving a local change of the balls needs near
/// itself, solved in the time of the region rather than of the plate. The
/// region starts from `beta` within its caps.
///
/// The result keeps every rule of [`carve`] (caps, minimum feature, mass
/// limit), so it is a design, at most as good as carving every pair.
pub(crate) fn carve_region(
    input: &StageInput,
    material: &Material,
    balls: &[bool],
    beta: &[f64],
    region: &[usize],
    max_carve_ratio: f64,
    min_feature_mm: f64,
) -> Result<Carving> {
    let start = |p: usize, cap: f64| beta[p].min(cap);
    carve_pairs(
        input,
        material,
        balls,
        (region, beta),
        start,
        max_carve_ratio,
        min_feature_mm,
    )
}

/// Inner carving of the pairs `free.0`, every other pair without a ball
/// carved at `free.1`; `start(p, cap)` is pair `p`'s starting ratio.
fn carve_pairs(
    input: &StageInput,
    material: &Material,
    balls: &[bool],
    (free, kept): (&[usize], &[f64]),
    start: impl Fn(usize, f64) -> f64,
    max_carve_ratio: f64,
    min_feature_mm: f64,
) -> Result<Carving> {
    let grid = input.grid;
    let mut outside = kept.to_vec();
    for (p, v) in outside.iter_mut().enumerate() {
        if balls[p] {
            *v = 0.0;
        }
    }
    for &p in free {
        outside[p] = 0.0;
    }
    let base = crate::design::problem::properties(input, material, balls, &outside);
    let c = grid.options.cell_size_mm;
    let beta_min = (min_feature_mm / c).powi(2).min(max_carve_ratio);
    let mut space = CarvingSpace {
        base,
        pairs: free
            .iter()
            .map(|&p| grid.pairs[p].iter().map(|&i| grid.centers[i]).collect())
            .collect(),
        cell_size_mm: c,
        material: material.clone(),
        lower: vec![0.0; free.len()],
        upper: free
            .iter()
            .map(|&p| input.carve_cap(p, balls).min(max_carve_ratio))
            .collect(),
        rows: vec![],
    };
    let mut x: Vec<f64> = free
        .iter()
        .zip(&space.upper)
        .map(|(&p, &cap)| start(p, cap))
        .collect();
    if space.eval(&x).0.mass_g > input.max_mass_g {
        // The solver starts within the mass limit: from the region carved
        // as far as it may, when it can be.
        x.clone_from(&space.upper);
        let m = space.eval(&x).0.mass_g;
        if m > input.max_mass_g {
            return Err(Error::Infeasible(format!(
                "inner carving: {m:.6} g with every pair it solves carved as far as it may, over the {} g limit",
                input.max_mass_g
            )));
        }
    }
    let mut rounds = 0;
    let report = loop {
        rounds += 1;
        let report = input.minimize_cost("inner carving", &space, &x)?;
        x = report.x.clone();
        let snapped = snap_small(&mut space, &mut x, beta_min);
        if !snapped || rounds >= MAX_SNAP_ROUNDS {
            // Final clean-up of any that remain below the minimum feature.
            for v in x.iter_mut() {
                if *v < beta_min - 1e-9 {
                    *v = if *v < beta_min / 2.0 { 0.0 } else { beta_min };
                }
            }
            within_mass_limit(&space, &mut x, beta_min, input.max_mass_g)?;
            break report;
        }
        if space.eval(&x).0.mass_g > input.max_mass_g {
            // Filling small carvings pushed the mass over the limit: carve
            // them fully instead; the re-solve restores the balance.
            for j in 0..x.len() {
                if space.upper[j] == 0.0 && space.lower[j] == 0.0 {
                    space.lower[j] = beta_min;
                    space.upper[j] = beta_min;
                    x[j] = beta_min;
                }
            }
        }
    };
    let mut beta = outside;
    for (j, &p) in free.iter().enumerate() {
        beta[p] = x[j];
    }
    Ok(Carving {
        beta,
        report,
        rounds,
    })
}

/// Snaps the free ratios of `x` below the minimum feature `beta_min`:
/// below [`ZERO_RATIO`] to 0, the rest to 0 or `beta_min` (whichever is
/// nearer), fixing those in `space`; true when any was fixed. Snapping up
/// adds no mass, snapping down adds at most one small square's worth; the
/// caller keeps the limit.
fn snap_small(space: &mut CarvingSpace, x: &mut [f64], beta_min: f64) -> bool {
    let mut snapped = false;
    for j in 0..x.len() {
        if space.upper[j] - space.lower[j] <= 1e-12 {
            continue;
        }
        if x[j] < ZERO_RATIO {
            x[j] = 0.0;
        } else if x[j] < beta_min - 1e-9 {
            let v = if x[j] < beta_min / 2.0 { 0.0 } else { beta_min };
            x[j] = v;
            space.lower[j] = v;
            space.upper[j] = v;
            snapped = true;
        }
    }
    snapped
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::design::layout::Prepared;
    use crate::design::testing::PaperFrame;

    /// A limit met by every pair carved to its cap, summed another way and
    /// so a hair over (under half the margin the limit keeps under the
    /// user's), is kept; one a milligram under that carving is refused.
    #[test]
    fn regression_a_limit_met_by_the_fully_carved_plate_to_a_hair_is_kept() {
        let material = crate::material::Catalog::builtin()
            .material("mdf-5.5")
            .unwrap()
            .clone();
        let space = CarvingSpace {
            base: crate::mass::MassProperties {
                mass_g: 100.0,
                ix_g_mm2: 3e6,
                iy_g_mm2: 4e5,
                my_g_mm: 1.2e4,
                mx_g_mm: 0.0,
                ixy_g_mm2: 0.0,
            },
            pairs: vec![vec![[-15.0, 55.0], [15.0, 55.0]], vec![[5.0, 205.0]]],
            cell_size_mm: 10.0,
            material,
            lower: vec![0.0; 2],
            upper: vec![0.81; 2],
            rows: vec![],
        };
        let full = space.eval(&space.upper).0.mass_g;
        let beta_min = 0.04;
        let mut x = vec![0.5, 0.5];
        within_mass_limit(&space, &mut x, beta_min, full - 0.4 * MASS_MARGIN_G).unwrap();
        assert_eq!(x, space.upper);
        let mut x = vec![0.5, 0.5];
        let refused = within_mass_limit(&space, &mut x, beta_min, full - 1e-3);
        assert!(matches!(refused, Err(Error::Infeasible(_))), "{refused:?}");
    }

    /// The memo gives what carving gives, and solves a ball set once.
    #[test]
    fn the_memo_gives_the_carving_of_the_balls_and_solves_each_set_once() {
        let paper = PaperFrame::new();
        let req = paper.request(300.0, 160.0);
        let prepared = Prepared::new(&req).unwrap();
        let input = prepared.input(&req);
        let n = prepared.grid.pairs.len();
        let mut balls = vec![false; n];
        for p in [n / 3, 2 * n / 3] {
            if input.webs.ball_allowed(p, &balls) {
                balls[p] = true;
            }
        }
        let other = vec![false; n];
        let (beta, cap) = (0.81, 2.0);
        let memo = CarvingMemo::new(&input, req.material, beta, cap);
        for b in [&balls, &other, &balls] {
            let looked_up = memo.carve(b).unwrap();
            let solved = carve(&input, req.material, b, beta, cap).unwrap();
            assert_eq!(looked_up.beta, solved.beta);
        }
        assert_eq!(memo.solved.lock().unwrap().len(), 2);
        assert!(balls.iter().any(|&b| b));
    }

    /// A ball set changed at one pair and carved near it is a design: its
    /// ratios keep the caps of the new balls, the pairs outside the region
    /// keep theirs, the mass keeps the limit, and no carving of every pair
    /// costs more; for additions and removals across the plate.
    #[test]
    fn a_region_carved_again_is_a_design_no_better_than_carving_every_pair() {
        let paper = PaperFrame::new();
        let req = paper.request(300.0, 160.0);
        let prepared = Prepared::new(&req).unwrap();
        let input = prepared.input(&req);
        let n = prepared.grid.pairs.len();
        let (ratio, feature) = (req.options.max_carve_ratio, req.options.min_feature_mm);
        let memo = CarvingMemo::new(&input, req.material, ratio, feature);
        let mut balls = vec![false; n];
        for p in (0..n).step_by(61) {
            if input.webs.ball_allowed(p, &balls) {
                balls[p] = true;
            }
        }
        let whole = memo.carve(&balls).unwrap();
        let cost = |b: &[bool], beta: &[f64]| {
            let props = crate::design::problem::properties(&input, req.material, b, beta);
            assert!(
                props.mass_g <= input.max_mass_g + 1e-9,
                "{} g",
                props.mass_g
            );
            input.cost(&props).unwrap().total
        };
        let mut checked = 0;
        for p in (0..n).step_by(5) {
            let mut b = balls.clone();
            b[p] = !b[p];
            if b[p] && !input.webs.ball_allowed(p, &balls) {
                continue;
            }
            let mut region = vec![p];
            for _ in 0..3 {
                let next: Vec<usize> = region
                    .iter()
                    .flat_map(|&q| input.webs.neighbours[q].iter().copied())
                    .collect();
                region.extend(next);
                region.sort_unstable();
                region.dedup();
            }
            region.retain(|&q| !b[q]);
            let near = match memo.carve_region(&b, &whole.beta, &region) {
                Ok(c) => c,
                Err(Error::Infeasible(_)) => continue,
                Err(e) => panic!("pair {p}: {e}"),
            };
            let caps = input.carve_caps(&b);
            for q in 0..n {
                if b[q] {
                    assert_eq!(near.beta[q], 0.0, "ball pair {q}");
                } else if region.contains(&q) {
                    assert!(near.beta[q] <= caps[q].min(ratio) + 1e-12, "pair {q}");
                } else {
                    assert_eq!(near.beta[q], whole.beta[q], "pair {q} outside");
                }
            }
            let Ok(all) = memo.carve(&b) else {
                continue;
            };
            let (c_near, c_all) = (cost(&b, &near.beta), cost(&b, &all.beta));
            assert!(
                c_near >= c_all - 1e-6 * c_all.abs(),
                "pair {p}: {c_near} < {c_all}"
            );
            checked += 1;
        }
        assert!(checked >= 10, "{checked} of {}", n.div_ceil(5));
    }
}

//! Simplicial decomposition (Holloway 1974, "An extension of the Frank and
//! Wolfe method of feasible directions", Math. Programming 6; von Hohenbalken
//! 1977, "Simplicial decomposition in nonlinear programming algorithms",
//! Math. Programming 13) of an objective of the perceived size over a
//! polytope of an [`AffineSpace`]: the reachable region's support points.
//!
//! Over an affine space the mass properties of a convex combination of
//! points are the combination of theirs, `P(Σ_k w_k v_k) = Σ_k w_k P(v_k)`,
//! and the feasible set (box, rows, mass limit) is convex. So with the
//! vertices `v_k` found so far, the best point of their hull is a problem in
//! the weights `w` on the unit simplex alone, whose cost is one prediction of
//! `Σ_k w_k P(v_k)` (the *master* problem, a few dozen variables). Each outer
//! iteration:
//!
//! 1. solves the master from the last weights — a step toward the newest
//!    vertex searched over the whole segment, then pairwise Frank–Wolfe steps
//!    (Lacoste-Julien & Jaggi 2015) with an exact line search (a root of the
//!    directional derivative, or the segment's end when that is lower) — to
//!    a pairwise gap below a tenth of the tolerance;
//! 2. solves the linear program of the objective's gradient at the master's
//!    point `x̄` over the whole polytope (by minimum cuts when the polytope
//!    is the design space's relaxation, [`crate::design::packing`], its
//!    multiplier carried from one LP to the next; else the simplex method,
//!    microlp; the interior point of [`crate::design::solver`] when both
//!    fail);
//! 3. stops when the Frank–Wolfe gap `∇E(x̄)·(x̄ − s)` to the LP's vertex `s`
//!    is within the tolerance of the cost (`x̄` is then stationary over the
//!    polytope), else adds `s` to the vertices.
//!
//! Frank and Wolfe's conditional gradient keeps only the segment to the
//! newest vertex and creeps through a face when the optimum is inside it (the
//! nonlinear models, and the diagonal directions under the prior); the
//! master moves within the face of all the vertices known, and the vertices
//! of one support point are a start for the next direction's ([`Vertices`]).
//! The master starts from the lowest of the start and the known vertices:
//! under a nonconvex model (a GPR) the answer is a local optimum, and which
//! one depends on where it starts.
//!
//! # Units
//! Costs are the objective's (mm for the region's `d · f`); masses g.

use super::cost::{predict_outputs, Objective, OUTPUTS};
use super::packing::PackingLp;
use super::solver::{
    linearize, lp_vertex, start, subproblem, QpCache, SolveReport, SolveStatus, SolverOptions,
    LP_REGULARIZATION,
};
use super::space::{AffineSpace, DesignSpace};
use crate::error::{Error, Result};
use crate::mass::{MassProperties, JACOBIAN_ROWS};
use crate::perception::Model;

/// Most pairwise Frank–Wolfe steps of one master problem.
pub const MASTER_MAX_STEPS: usize = 2000;
/// The master's pairwise gap, as a fraction of the outer tolerance.
pub const MASTER_GAP_FRACTION: f64 = 0.1;
/// Most steps of one exact line search (Illinois regula falsi on the
/// directional derivative).
const LINE_SEARCH_STEPS: usize = 60;
/// Golden-section steps of the search toward a new vertex (0.618^40 ≈ 4e-9
/// of the segment).
const SEGMENT_SEARCH_STEPS: usize = 40;

/// Feasible points of one polytope (within its bounds, rows and mass limit)
/// found by earlier solves: LP vertices, kept with their mass properties.
#[derive(Debug, Clone, Default)]
pub struct Vertices {
    /// The points, each #variables long.
    points: Vec<Vec<f64>>,
    /// Their mass properties, one per point.
    props: Vec<MassProperties>,
}

impl Vertices {
    /// Number of points.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// Adds a feasible point unless it is one already held.
    fn add(&mut self, point: Vec<f64>, props: MassProperties) -> bool {
        let same = |p: &Vec<f64>| p.iter().zip(&point).all(|(a, b)| (a - b).abs() <= 1e-12);
        if self.points.iter().any(same) {
            return false;
        }
        self.points.push(point);
        self.props.push(props);
        true
    }
}

/// The feasible set of a solve: a polytope of an affine space (its bounds
/// and rows) within a mass limit, and the model that predicts sizes on it.
#[derive(Debug, Clone, Copy)]
pub struct Polytope<'a> {
    /// The space, its bounds and rows.
    pub space: &'a AffineSpace,
    /// The perception model.
    pub model: &'a Model,
    /// The mass limit, g.
    pub max_mass_g: f64,
}

/// Minimizes `objective` over `polytope`, from the feasible start `x0` and the vertices of
/// earlier solves over the same polytope in `known` (to which this solve's
/// new vertices are added). `stage` names the caller in errors.
/// `options.max_iterations` bounds the LPs; a solve that stops short says
/// so in its status (`MaxIterations`, or `Stalled` when the LP offers a
/// vertex already held, numerical noise in the gap).
pub fn solve(
    stage: &str,
    polytope: &Polytope<'_>,
    objective: &Objective,
    x0: &[f64],
    known: &mut Vertices,
    options: &SolverOptions,
) -> Result<SolveReport> {
    let Polytope {
        space,
        model,
        max_mass_g,
    } = *polytope;
    let n = space.len();
    let (x_start, mut at, mut report) = start(stage, space, model, objective, max_mass_g, x0)?;
    let mut columns = hull(space, &x_start, known, max_mass_g);
    // The master starts from the lowest of them alone (under a nonconvex
    // model the start's basin may not be the best one known).
    let mut w = vec![0.0; columns.len()];
    w[lowest(model, objective, &columns)?] = 1.0;
    let mut x = x_start;
    let mut cache = QpCache::default();
    let mut packing = PackingLp::new(space.lower(), space.upper(), space.rows(), &at.jm);
    while report.iterations < options.max_iterations {
        report.iterations += 1;
        if n == 0 {
            report.status = SolveStatus::Converged;
            break;
        }
        let tol = options.tolerance * (1.0 + at.cost.abs());
        let newest = (report.iterations > 1).then(|| columns.len() - 1);
        master(
            &columns.props,
            &mut w,
            newest,
            model,
            objective,
            MASTER_GAP_FRACTION * tol,
        )?;
        x = combine_points(&columns.points, &w, n);
        at = linearize(space, model, objective, &x)?;
        // The LP of the gradient at x: the objective with its squared terms
        // linearized (a linear objective is its own).
        let slope = gradient_objective(objective, at.f);
        report.qp_solves += 1;
        let sub = match lp_vertex(space, &slope, max_mass_g, &x, &at, packing.as_mut()) {
            Some(sub) => Ok(sub),
            None => subproblem(
                space,
                &slope,
                max_mass_g,
                &x,
                &at,
                LP_REGULARIZATION,
                &mut cache,
            ),
        }
        .map_err(|status| Error::Solver {
            stage: stage.into(),
            iterations: report.iterations,
            cost: at.cost,
            reason: format!("LP subproblem failed: {status}"),
        })?;
        let gap = slope.value(at.f, at.mass) - sub.predicted_cost;
        report.last_predicted_decrease = Some(gap);
        if gap <= tol {
            report.status = SolveStatus::Converged;
            break;
        }
        let Some((vertex, props)) = next_vertex(polytope, &x, sub.x) else {
            report.status = SolveStatus::Stalled;
            break;
        };
        if props.mass_g > max_mass_g * (1.0 + 1e-12) || !columns.add(vertex.clone(), props) {
            report.status = SolveStatus::Stalled;
            break;
        }
        known.add(vertex, props);
        w.push(0.0);
    }
    report.cost = at.cost;
    report.mass_g = at.mass;
    Ok(SolveReport {
        x,
        diagnostics: report,
    })
}

/// The hull's columns: the start, then every vertex of `known` of this
/// space within the mass limit.
fn hull(space: &AffineSpace, x_start: &[f64], known: &Vertices, max_mass_g: f64) -> Vertices {
    let n = space.len();
    let mut columns = Vertices::default();
    columns.add(x_start.to_vec(), space.eval(x_start).0);
    for (p, q) in known.points.iter().zip(&known.props) {
        if p.len() == n && q.mass_g <= max_mass_g {
            columns.add(p.clone(), *q);
        }
    }
    columns
}

/// The column of lowest cost (the first of equals).
fn lowest(model: &Model, objective: &Objective, columns: &Vertices) -> Result<usize> {
    let mut best = (0, f64::INFINITY);
    for (k, q) in columns.props.iter().enumerate() {
        let c = cost_and_gradient(model, objective, q)?.0;
        if c < best.1 {
            best = (k, c);
        }
    }
    Ok(best.0)
}

/// The hull's new vertex from the LP's point `lp_x`, with its mass
/// properties: the LP meets the mass row to its tolerance, so the point is
/// moved toward the base until it meets it exactly (mass is affine); a
/// point outside the model's domain (the power law's `I_x, I_y, M_y > 0`)
/// is moved back toward `x` to the furthest point where the model
/// predicts. `None` when that is `x` itself.
fn next_vertex(
    polytope: &Polytope<'_>,
    x: &[f64],
    lp_x: Vec<f64>,
) -> Option<(Vec<f64>, MassProperties)> {
    let (space, model) = (polytope.space, polytope.model);
    let vertex = space.toward_base_within(lp_x, polytope.max_mass_g);
    let props = space.eval(&vertex).0;
    if model.predict(props.features()).is_ok() {
        return Some((vertex, props));
    }
    let here = space.eval(x).0;
    let t = domain_edge(model, &here, &props);
    if t <= 0.0 {
        return None;
    }
    let vertex: Vec<f64> = x
        .iter()
        .zip(&vertex)
        .map(|(a, b)| a + t * (b - a))
        .collect();
    let props = space.eval(&vertex).0;
    Some((vertex, props))
}

/// Bisection steps of [`domain_edge`] (2⁻⁴⁰ ≈ 1e-12 of the segment).
const DOMAIN_STEPS: usize = 40;

/// The largest `t ∈ [0, 1]` found where the model predicts at
/// `from + t (to − from)`, `from` inside its domain and `to` outside, by
/// bisection. The domains of heft's models are convex in the mass
/// properties (positive moments, or none), so they meet the segment in an
/// interval from `from`.
fn domain_edge(model: &Model, from: &MassProperties, to: &MassProperties) -> f64 {
    let (mut inside, mut outside) = (0.0, 1.0);
    for _ in 0..DOMAIN_STEPS {
        let t = 0.5 * (inside + outside);
        let p = *from + (*to - *from) * t;
        if model.predict(p.features()).is_ok() {
            inside = t;
        } else {
            outside = t;
        }
    }
    inside
}

/// `Σ_k w_k points_k`, each `n` long.
fn combine_points(points: &[Vec<f64>], w: &[f64], n: usize) -> Vec<f64> {
    let mut x = vec![0.0; n];
    for (p, &wk) in points.iter().zip(w) {
        if wk != 0.0 {
            x.iter_mut().zip(p).for_each(|(xi, pi)| *xi += wk * pi);
        }
    }
    x
}

/// `Σ_k w_k props_k`.
fn combine(props: &[MassProperties], w: &[f64]) -> MassProperties {
    props
        .iter()
        .zip(w)
        .filter(|(_, &wk)| wk != 0.0)
        .map(|(p, &wk)| *p * wk)
        .sum()
}

/// The objective's first-order part at the prediction `f`: the linear
/// objective with weights `∂E/∂f_i = 2 s_i (f_i − t_i) + l_i` and the same
/// mass weight.
fn gradient_objective(objective: &Objective, f: [f64; OUTPUTS]) -> Objective {
    Objective {
        target: [0.0; OUTPUTS],
        squared: [0.0; OUTPUTS],
        linear: std::array::from_fn(|i| {
            2.0 * objective.squared[i] * (f[i] - objective.target[i]) + objective.linear[i]
        }),
        w_mass: objective.w_mass,
    }
}

/// The cost at mass properties `p` and its gradient with respect to
/// `[mass, I_x, I_y, M_y, M_x]`.
fn cost_and_gradient(
    model: &Model,
    objective: &Objective,
    p: &MassProperties,
) -> Result<(f64, [f64; JACOBIAN_ROWS])> {
    let (values, gradient) = predict_outputs(model, p, objective.weighs_offset())?;
    let slope = gradient_objective(objective, values).linear;
    let mut g = [objective.w_mass, 0.0, 0.0, 0.0, 0.0];
    for (r, v) in g.iter_mut().enumerate().skip(1) {
        *v = (0..OUTPUTS).map(|i| slope[i] * gradient[i][r]).sum();
    }
    Ok((objective.value(values, p.mass_g), g))
}

fn dot(g: &[f64; JACOBIAN_ROWS], p: &MassProperties) -> f64 {
    g.iter().zip(p.as_array()).map(|(a, b)| a * b).sum()
}

/// The master problem: the weights `w` (on the unit simplex, one per
/// column) that minimize the cost of `Σ_k w_k props_k`, improved from the
/// given `w` — first by a conditional-gradient step toward the column
/// `newest` (the LP's new vertex), searched over the whole segment, then by
/// pairwise Frank–Wolfe steps until the pairwise gap (the spread of the
/// gradient between the best column and the worst column in use, a bound
/// on the Frank–Wolfe gap) is at most `gap_tolerance`.
fn master(
    props: &[MassProperties],
    w: &mut [f64],
    newest: Option<usize>,
    model: &Model,
    objective: &Objective,
    gap_tolerance: f64,
) -> Result<()> {
    if let Some(s) = newest {
        let p = combine(props, w);
        let cost = cost_and_gradient(model, objective, &p)?.0;
        let dir = props[s] - p;
        let cost_at = |t: f64| {
            cost_and_gradient(model, objective, &(p + dir * t))
                .map(|c| c.0)
                .unwrap_or(f64::INFINITY)
        };
        let (t, best) = segment_search(cost_at);
        if best < cost {
            w.iter_mut().for_each(|v| *v *= 1.0 - t);
            w[s] += t;
        }
    }
    for _ in 0..MASTER_MAX_STEPS {
        let p = combine(props, w);
        let (cost, g) = cost_and_gradient(model, objective, &p)?;
        let gk: Vec<f64> = props.iter().map(|q| dot(&g, q)).collect();
        let toward = (0..gk.len())
            .min_by(|&a, &b| gk[a].total_cmp(&gk[b]))
            .unwrap_or(0);
        let away = (0..gk.len())
            .filter(|&k| w[k] > 0.0)
            .max_by(|&a, &b| gk[a].total_cmp(&gk[b]))
            .unwrap_or(toward);
        if away == toward || gk[away] - gk[toward] <= gap_tolerance {
            break;
        }
        // Move weight δ ∈ [0, w_away] from `away` to `toward`.
        let dir = props[toward] - props[away];
        let max_step = w[away];
        let slope_at = |t: f64| -> Result<f64> {
            let (_, g) = cost_and_gradient(model, objective, &(p + dir * t))?;
            Ok(dot(&g, &dir))
        };
        // The nearest stationary point of the segment, or its end when that
        // is lower (a nonconvex model may have a better basin beyond).
        let root = exact_step(slope_at, gk[toward] - gk[away], max_step)?;
        let at_root = cost_and_gradient(model, objective, &(p + dir * root))?.0;
        let at_end = cost_and_gradient(model, objective, &(p + dir * max_step))?.0;
        let (step, next) = if at_end < at_root {
            (max_step, at_end)
        } else {
            (root, at_root)
        };
        if next.partial_cmp(&cost) != Some(std::cmp::Ordering::Less) {
            break;
        }
        if step >= max_step {
            w[away] = 0.0;
        } else {
            w[away] -= step;
        }
        w[toward] += step;
    }
    Ok(())
}

/// The lowest point `(t, cost)` of `cost(t)` on `[0, 1]` that a golden-
/// section search finds, or the end `t = 1` when that is lower: over a
/// nonconvex model the segment may have more than one basin, and the search
/// samples all of it before it narrows.
fn segment_search(cost: impl Fn(f64) -> f64) -> (f64, f64) {
    let phi = (5f64.sqrt() - 1.0) / 2.0;
    let (mut a, mut b) = (0.0, 1.0);
    let (mut c, mut e) = (b - phi * (b - a), a + phi * (b - a));
    let (mut fc, mut fe) = (cost(c), cost(e));
    for _ in 0..SEGMENT_SEARCH_STEPS {
        if fc < fe {
            b = e;
            e = c;
            fe = fc;
            c = b - phi * (b - a);
            fc = cost(c);
        } else {
            a = c;
            c = e;
            fc = fe;
            e = a + phi * (b - a);
            fe = cost(e);
        }
    }
    let (t, f) = if fc < fe { (c, fc) } else { (e, fe) };
    let f1 = cost(1.0);
    if f1 <= f {
        (1.0, f1)
    } else {
        (t, f)
    }
}

/// The step `t ∈ [0, t_max]` where the directional derivative `slope(t)`
/// (negative at 0, `slope_0`) reaches zero, or `t_max` when it stays
/// negative: Illinois regula falsi.
fn exact_step(slope: impl Fn(f64) -> Result<f64>, slope_0: f64, t_max: f64) -> Result<f64> {
    let s_max = slope(t_max)?;
    if !s_max.is_finite() || s_max <= 0.0 {
        return Ok(if s_max.is_finite() {
            t_max
        } else {
            0.5 * t_max
        });
    }
    let (mut a, mut fa, mut b, mut fb) = (0.0, slope_0, t_max, s_max);
    let mut side = 0i8;
    for _ in 0..LINE_SEARCH_STEPS {
        let t = (a * fb - b * fa) / (fb - fa);
        if !t.is_finite() || b - a <= 1e-15 * t_max {
            break;
        }
        let ft = slope(t)?;
        if ft.abs() <= 1e-14 * slope_0.abs() {
            return Ok(t);
        }
        if ft < 0.0 {
            (a, fa) = (t, ft);
            if side == -1 {
                fb *= 0.5;
            }
            side = -1;
        } else {
            (b, fb) = (t, ft);
            if side == 1 {
                fa *= 0.5;
            }
            side = 1;
        }
    }
    Ok(a.max(0.0))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::design::testing::{linear_model, space};

    #[test]
    fn reaches_the_vertex_in_few_lps_within_the_mass_limit() {
        let mut s = space();
        s.rows.push((vec![(0, 1.0), (1, 1.0)], 1.0));
        let model = linear_model();
        let r = solve(
            "t",
            &Polytope {
                space: &s,
                model: &model,
                max_mass_g: 10.0,
            },
            &Objective::extreme(0, -1.0),
            &[0.0, 0.0],
            &mut Vertices::default(),
            &SolverOptions::default(),
        )
        .unwrap();
        assert!((r.diagnostics.cost + 3.0).abs() < 1e-5, "{r:?}");
        assert_eq!(r.diagnostics.status, SolveStatus::Converged);
        assert!(r.diagnostics.qp_solves <= 3, "{r:?}");
        // With the mass binding, the optimum is on the mass row, within it.
        let limit = s.eval(&[0.5, 0.0]).0.mass_g;
        let tight = solve(
            "t",
            &Polytope {
                space: &s,
                model: &model,
                max_mass_g: limit,
            },
            &Objective::extreme(0, -1.0),
            &[0.0, 0.0],
            &mut Vertices::default(),
            &SolverOptions::default(),
        )
        .unwrap();
        assert!(tight.diagnostics.mass_g <= limit + 1e-9, "{tight:?}");
        assert!(tight.diagnostics.mass_g >= limit - 1e-6, "{tight:?}");
    }

    /// A squared objective whose optimum is inside a face: the master
    /// finds the interior point that the vertices alone cannot give, to the
    /// tolerance, and the vertices it found start the next solve, which
    /// then needs one LP to confirm.
    #[test]
    fn an_optimum_inside_a_face_and_a_warm_start() {
        let mut s = space();
        s.rows.push((vec![(0, 1.0), (1, 1.0)], 1.0));
        let obj = Objective {
            target: [2.0, 1.5, 0.0],
            squared: [1.0, 1.0, 0.0],
            linear: [0.0; 3],
            w_mass: 0.0,
        };
        let mut known = Vertices::default();
        let model = linear_model();
        let polytope = Polytope {
            space: &s,
            model: &model,
            max_mass_g: 10.0,
        };
        let run = |known: &mut Vertices| {
            solve(
                "t",
                &polytope,
                &obj,
                &[0.0, 0.0],
                known,
                &SolverOptions::default(),
            )
            .unwrap()
        };
        let r = run(&mut known);
        assert_eq!(r.diagnostics.status, SolveStatus::Converged, "{r:?}");
        let sqp = crate::design::solver::solve(
            "t",
            &s,
            &model,
            &obj,
            10.0,
            &[0.0, 0.0],
            &SolverOptions::default(),
        )
        .unwrap();
        assert!(
            (r.diagnostics.cost - sqp.diagnostics.cost).abs() < 1e-8,
            "{r:?} against the SQP's {sqp:?}"
        );
        assert_ne!(known.len(), 0);
        let again = run(&mut known);
        assert_eq!(again.diagnostics.qp_solves, 1, "{again:?}");
        assert!((again.diagnostics.cost - r.diagnostics.cost).abs() < 1e-9);
    }

    #[test]
    fn the_exact_step_finds_the_root_or_the_end() {
        // slope(t) = t − 0.3 on [0, 1]: the root.
        let t = exact_step(|t| Ok(t - 0.3), -0.3, 1.0).unwrap();
        assert!((t - 0.3).abs() < 1e-12, "{t}");
        // Negative throughout: the end.
        assert_eq!(exact_step(|t| Ok(t - 3.0), -3.0, 1.0).unwrap(), 1.0);
        // A curved slope, e^t − 2: ln 2.
        let t = exact_step(|t: f64| Ok(t.exp() - 2.0), -1.0, 2.0).unwrap();
        assert!((t - 2f64.ln()).abs() < 1e-10, "{t}");
    }
}

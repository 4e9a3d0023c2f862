//! The SQP subproblem of a design space without coupling rows (inner
//! carving), solved through its dual in at most three multipliers: the two
//! perception residuals and the mass row (Lagrangian duality for a strictly
//! convex QP, Boyd & Vandenberghe 2004, Sec. 5.2; semismooth Newton on the
//! piecewise-quadratic dual, Qi & Sun 1993).
//!
//! The problem is
//!
//! `min ½ λ ‖x‖² + qᵀx + Σ_i s_i r_i²`, `r_i = b_i + J_i x`,
//! `s.t. lo ≤ x ≤ hi`, `gᵀx ≤ c`
//!
//! with `λ > 0`, `s_i > 0`. For multipliers `ν` (one per residual) and
//! `μ ≥ 0` (mass) the minimizer over the box is separable,
//! `x_j = clip(−(q_j + Σ_i ν_i J_ij + μ g_j) / λ, lo_j, hi_j)`, and the dual
//!
//! `D(ν, μ) = Σ_i (ν_i b_i − ν_i² / (4 s_i)) − μ c + Σ_j (½ λ x_j² + u_j x_j)`
//!
//! is concave and piecewise quadratic, with gradient
//! `∂D/∂ν_i = b_i + J_i x − ν_i / (2 s_i)`, `∂D/∂μ = gᵀx − c` and a
//! generalized Hessian from the variables strictly inside their bounds. Newton
//! steps, each with an exact line search (the root of the directional
//! derivative, piecewise linear: a sweep over the sorted breakpoints), find
//! its maximum in a few passes of `O(#variables log #variables)`, where the
//! interior-point QP factorizes a KKT system per iteration. The mass row is
//! then met exactly by a bisection on `μ` (`gᵀx` is monotone in it).
//!
//! It reports failure (no convergence within [`MAX_NEWTON_STEPS`]) rather
//! than a poor answer; the caller then solves the QP by interior point.
//!
//! # Shapes
//! `residuals`: ≤ [`OUTPUTS`] + `MAX_ROWS` rows `J_i` of #variables each; `q`, `g`, `lo`,
//! `hi`, `x`: #variables.

use super::cost::OUTPUTS;
use super::curvature::MAX_ROWS;

/// Unknowns of the dual: one per residual (the outputs' and the rows of
/// their second-order term, [`crate::design::curvature`]) and the row's
/// multiplier.
const DUAL_UNKNOWNS: usize = OUTPUTS + MAX_ROWS + 1;

/// Most Newton steps on the dual.
pub const MAX_NEWTON_STEPS: usize = 100;
/// Relative size of the dual gradient at which the dual is solved.
pub const DUAL_TOLERANCE: f64 = 1e-11;
/// Newton steps after which [`STALLED_DUAL_TOLERANCE`] is enough: with a
/// tiny damping the dual is nearly piecewise linear and the steps circle the
/// maximum at ~1e-10 instead of closing in (the paper-frame carvings take at
/// most 15 steps when they converge).
pub const STALL_STEPS: usize = 20;
/// Relative size of the dual gradient accepted after [`STALL_STEPS`]; still
/// a hundred times tighter than the interior point's tolerance
/// ([`crate::design::solver::QP_TOLERANCE`]) that the fallback would meet.
pub const STALLED_DUAL_TOLERANCE: f64 = 1e-8;
/// Bisection steps that bring the mass row within its bound.
const MASS_BISECTION_STEPS: usize = 100;

/// A breakpoint of the line search, ordered so that a max-heap yields the
/// smallest `t` first.
#[derive(Debug, Clone, Copy)]
struct Event {
    t: f64,
    j: usize,
    entering: bool,
}

impl PartialEq for Event {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == std::cmp::Ordering::Equal
    }
}

impl Eq for Event {}

impl PartialOrd for Event {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Event {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        other.t.total_cmp(&self.t).then(other.j.cmp(&self.j))
    }
}

/// A box QP with up to [`OUTPUTS`] + `MAX_ROWS` squared residuals and one
/// linear row.
pub(crate) struct BoxQp<'a> {
    /// Damping `λ > 0`.
    pub lambda: f64,
    /// Linear cost `q`.
    pub q: &'a [f64],
    /// Residual weights `s_i > 0`, with their offsets `b_i` and rows `J_i`.
    pub residuals: Vec<(f64, f64, &'a [f64])>,
    /// The linear row `g` and its bound `c`: `gᵀx ≤ c`.
    pub row: (&'a [f64], f64),
    /// Lower bounds.
    pub lo: &'a [f64],
    /// Upper bounds.
    pub hi: &'a [f64],
}

impl BoxQp<'_> {
    fn primal(&self, nu: &[f64], mu: f64, x: &mut [f64]) {
        let (g, _) = self.row;
        for (j, xj) in x.iter_mut().enumerate() {
            let u = self.q[j]
                + self
                    .residuals
                    .iter()
                    .zip(nu)
                    .map(|((_, _, r), v)| v * r[j])
                    .sum::<f64>()
                + mu * g[j];
            *xj = (-u / self.lambda).clamp(self.lo[j], self.hi[j]);
        }
    }

    /// The dual's gradient at `(nu, mu)`, with `x` set to the box minimizer:
    /// `b_i + J_i x − ν_i / (2 s_i)` per residual, then `gᵀx − c`.
    fn gradient(&self, nu: &[f64], mu: f64, x: &mut [f64]) -> Vec<f64> {
        self.primal(nu, mu, x);
        let (g, c) = self.row;
        let mut grad = Vec::with_capacity(nu.len() + 1);
        for (&(s, b, r), &v) in self.residuals.iter().zip(nu) {
            let jx: f64 = r.iter().zip(x.iter()).map(|(a, xj)| a * xj).sum();
            grad.push(b + jx - v / (2.0 * s));
        }
        let gx: f64 = g.iter().zip(x.iter()).map(|(a, xj)| a * xj).sum();
        grad.push(gx - c);
        grad
    }

    /// Solves the QP; `None` when the dual does not converge.
    pub(crate) fn solve(&self) -> Option<Vec<f64>> {
        let n = self.q.len();
        let k = self.residuals.len();
        let mut x = vec![0.0; n];
        let mut nu = vec![0.0; k];
        // First without the row (μ = 0); with it only when it is violated.
        let mut mu = 0.0;
        let free_mu = {
            self.maximize(&mut nu, &mut mu, false, &mut x)?;
            let (g, c) = self.row;
            let gx: f64 = g.iter().zip(&x).map(|(a, xj)| a * xj).sum();
            gx > c
        };
        if free_mu {
            self.maximize(&mut nu, &mut mu, true, &mut x)?;
            self.meet_row(&nu, &mut mu, &mut x)?;
        }
        Some(x)
    }

    /// Newton ascent on the dual over `nu` (and `mu ≥ 0` when `with_mu`).
    fn maximize(&self, nu: &mut [f64], mu: &mut f64, with_mu: bool, x: &mut [f64]) -> Option<()> {
        let k = nu.len();
        let m = k + usize::from(with_mu);
        let (g, c) = self.row;
        let scale: Vec<f64> = self
            .residuals
            .iter()
            .map(|(_, b, _)| 1.0 + b.abs())
            .chain([1.0 + c.abs()])
            .collect();
        let mut grad = self.gradient(nu, *mu, x);
        for steps in 0..MAX_NEWTON_STEPS {
            let tolerance = if steps < STALL_STEPS {
                DUAL_TOLERANCE
            } else {
                STALLED_DUAL_TOLERANCE
            };
            let done = (0..m).all(|i| grad[i].abs() <= tolerance * scale[i]);
            if done {
                return Some(());
            }
            // Generalized Hessian (negated, so positive definite) on the free set.
            let mut h = [[0.0f64; DUAL_UNKNOWNS]; DUAL_UNKNOWNS];
            for (i, &(s, _, _)) in self.residuals.iter().enumerate() {
                h[i][i] = 1.0 / (2.0 * s);
            }
            for j in 0..x.len() {
                if x[j] <= self.lo[j] || x[j] >= self.hi[j] {
                    continue;
                }
                let col: [f64; DUAL_UNKNOWNS] = std::array::from_fn(|i| {
                    if i < k {
                        self.residuals[i].2[j]
                    } else if i == k && with_mu {
                        g[j]
                    } else {
                        0.0
                    }
                });
                for a in 0..m {
                    for b in 0..m {
                        h[a][b] += col[a] * col[b] / self.lambda;
                    }
                }
            }
            if with_mu && h[k][k] <= 1e-300 {
                // No free variable moves the row: a small curvature keeps
                // the step finite; the line search keeps it an ascent.
                h[k][k] = 1e-12 * (1.0 + h[0][0]);
            }
            let step = solve_spd(&h, &grad, m)?;
            let t = self.line_search(nu, *mu, &step, with_mu)?;
            if t.is_nan() || t <= 0.0 {
                self.primal(nu, *mu, x);
                let close = (0..m).all(|i| grad[i].abs() <= 1e-7 * scale[i]);
                return close.then_some(());
            }
            for i in 0..k {
                nu[i] += t * step[i];
            }
            if with_mu {
                *mu = (*mu + t * step[k]).max(0.0);
            }
            grad = self.gradient(nu, *mu, x);
        }
        None
    }

    /// The exact maximizer `t ≥ 0` of the dual along `step` from `(nu, mu)`:
    /// the root of its derivative, piecewise linear and non-increasing in
    /// `t`, by a sweep over the breakpoints where a variable reaches or
    /// leaves a bound (in order from a heap, `O(n + k log n)` for the `k`
    /// breakpoints passed); `mu` stays non-negative.
    fn line_search(&self, nu: &[f64], mu: f64, step: &[f64], with_mu: bool) -> Option<f64> {
        let k = nu.len();
        let (g, c) = self.row;
        let d_mu = if with_mu { step[k] } else { 0.0 };
        let lam = self.lambda;
        // dD/dt = a0 − t b + Σ_j w_j x_j(t).
        let mut a0 = -d_mu * c;
        let mut b = 0.0;
        for (i, &(s, off, _)) in self.residuals.iter().enumerate() {
            a0 += step[i] * (off - nu[i] / (2.0 * s));
            b += step[i] * step[i] / (2.0 * s);
        }
        let t_cap = if d_mu < 0.0 {
            mu / -d_mu
        } else {
            f64::INFINITY
        };
        let mut phi = a0;
        let mut slope = -b;
        // Events: (t, j, entering the free set?).
        let mut events: Vec<(f64, usize, bool)> = Vec::new();
        let mut w = vec![0.0; self.q.len()];
        let mut u0 = vec![0.0; self.q.len()];
        for j in 0..self.q.len() {
            let (r_nu, r_w) = self
                .residuals
                .iter()
                .enumerate()
                .fold((0.0, 0.0), |(a, bb), (i, (_, _, r))| {
                    (a + nu[i] * r[j], bb + step[i] * r[j])
                });
            let u = self.q[j] + r_nu + mu * g[j];
            let wj = r_w + d_mu * g[j];
            u0[j] = u;
            w[j] = wj;
            let x0 = (-u / lam).clamp(self.lo[j], self.hi[j]);
            phi += wj * x0;
            if wj == 0.0 || self.hi[j] <= self.lo[j] {
                continue;
            }
            // x_j = −(u + t w)/λ moves toward lo when w > 0, toward hi when
            // w < 0; it is free for t in (t_start, t_end).
            let (start, end) = if wj > 0.0 {
                (self.hi[j], self.lo[j])
            } else {
                (self.lo[j], self.hi[j])
            };
            let t_start = (-lam * start - u) / wj;
            let t_end = (-lam * end - u) / wj;
            if t_end <= 0.0 {
                continue;
            }
            if t_start <= 0.0 {
                slope -= wj * wj / lam;
            } else {
                events.push((t_start, j, true));
            }
            events.push((t_end, j, false));
        }
        if phi.is_nan() || phi <= 0.0 {
            return Some(0.0);
        }
        // The breakpoints in order of t, taken lazily from a heap built in
        // O(n): the root is usually found after a few of them.
        let mut heap = std::collections::BinaryHeap::from(
            events
                .into_iter()
                .map(|(t, j, entering)| Event { t, j, entering })
                .collect::<Vec<_>>(),
        );
        let mut t = 0.0;
        while let Some(Event { t: te, j, entering }) = heap.pop() {
            let te = te.min(t_cap);
            let at_event = phi + slope * (te - t);
            if at_event <= 0.0 {
                return Some(if slope < 0.0 { t - phi / slope } else { t }.min(t_cap));
            }
            if te >= t_cap {
                return Some(t_cap);
            }
            phi = at_event;
            t = te;
            let d = w[j] * w[j] / lam;
            if entering {
                slope -= d;
            } else {
                slope += d;
            }
        }
        if slope < 0.0 {
            Some((t - phi / slope).min(t_cap))
        } else if t_cap.is_finite() {
            Some(t_cap)
        } else {
            None
        }
    }

    /// The `mu ≥ mu0` where `gᵀx(mu) = c`, from `gᵀx(mu0) = value > c`:
    /// each `g_j x_j` is linear in `mu` while `x_j` is free (slope
    /// `−g_j² / λ`) and constant at a bound.
    fn row_root(&self, nu: &[f64], mu0: f64, value: f64) -> Option<f64> {
        let (g, c) = self.row;
        let lam = self.lambda;
        let mut slope = 0.0;
        let mut events: Vec<(f64, f64)> = Vec::new();
        for j in 0..self.q.len() {
            let gj = g[j];
            if gj == 0.0 || self.hi[j] <= self.lo[j] {
                continue;
            }
            let u = self.q[j]
                + self
                    .residuals
                    .iter()
                    .enumerate()
                    .map(|(i, (_, _, r))| nu[i] * r[j])
                    .sum::<f64>();
            // x_j = −(u + mu g_j)/λ is free for mu between these two.
            let (a, b) = ((-lam * self.hi[j] - u) / gj, (-lam * self.lo[j] - u) / gj);
            let (start, end) = (a.min(b), a.max(b));
            let d = gj * gj / lam;
            if end <= mu0 {
                continue;
            }
            if start <= mu0 {
                slope -= d;
            } else {
                events.push((start, -d));
            }
            events.push((end, d));
        }
        events.sort_by(|p, q| p.0.total_cmp(&q.0));
        let (mut t, mut v) = (mu0, value);
        for (te, dslope) in events {
            let next = v + slope * (te - t);
            if next <= c && slope < 0.0 {
                return Some(t + (c - v) / slope);
            }
            v = next;
            t = te;
            slope += dslope;
        }
        (slope < 0.0).then(|| t + (c - v) / slope)
    }

    /// Raises `mu` (holding `nu`) until `gᵀx ≤ c`: `gᵀx` falls as `mu`
    /// grows, piecewise linearly, so the root is found exactly by a sweep
    /// over the breakpoints where a variable reaches or leaves a bound; a
    /// bisection finishes when rounding leaves the row a hair over.
    fn meet_row(&self, nu: &[f64], mu: &mut f64, x: &mut [f64]) -> Option<()> {
        let (g, c) = self.row;
        let row = |mu: f64, x: &mut [f64]| {
            self.primal(nu, mu, x);
            g.iter().zip(x.iter()).map(|(a, xj)| a * xj).sum::<f64>()
        };
        let at_start = row(*mu, x);
        if at_start <= c {
            return Some(());
        }
        if let Some(root) = self.row_root(nu, *mu, at_start) {
            // The root, nudged up until the row holds (rounding).
            let mut t = root;
            for _ in 0..8 {
                if row(t, x) <= c {
                    *mu = t;
                    return Some(());
                }
                t = t * (1.0 + 1e-12) + 1e-300;
            }
        }
        let mut hi = (*mu).max(1e-12) * 2.0;
        let mut steps = 0;
        while row(hi, x) > c {
            hi *= 2.0;
            steps += 1;
            if steps > 200 {
                return None;
            }
        }
        let mut lo = *mu;
        for _ in 0..MASS_BISECTION_STEPS {
            let mid = 0.5 * (lo + hi);
            if row(mid, x) > c {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        *mu = hi;
        (row(hi, x) <= c).then_some(())
    }
}

/// Solves `H d = grad` for the symmetric positive definite leading `m × m`
/// block of `h` (Cholesky); `None` when it is not positive definite.
fn solve_spd(
    h: &[[f64; DUAL_UNKNOWNS]; DUAL_UNKNOWNS],
    grad: &[f64],
    m: usize,
) -> Option<Vec<f64>> {
    let mut l = [[0.0f64; DUAL_UNKNOWNS]; DUAL_UNKNOWNS];
    for i in 0..m {
        for j in 0..=i {
            let s: f64 = (0..j).map(|k| l[i][k] * l[j][k]).sum();
            if i == j {
                let d = h[i][i] - s;
                if !d.is_finite() || d <= 0.0 {
                    return None;
                }
                l[i][i] = d.sqrt();
            } else {
                l[i][j] = (h[i][j] - s) / l[j][j];
            }
        }
    }
    let mut y = vec![0.0; m];
    for i in 0..m {
        let s: f64 = (0..i).map(|k| l[i][k] * y[k]).sum();
        y[i] = (grad[i] - s) / l[i][i];
    }
    let mut d = vec![0.0; m];
    for i in (0..m).rev() {
        let s: f64 = (i + 1..m).map(|k| l[k][i] * d[k]).sum();
        d[i] = (y[i] - s) / l[i][i];
    }
    Some(d)
}

#[cfg(test)]
mod tests;

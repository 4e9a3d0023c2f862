//! Linear programs of fractional vertex packing with one knapsack row:
//!
//! ```text
//! minimize c·x  subject to  x_i + x_j ≤ 1 for every edge (i, j),
//!                           0 ≤ x_i ≤ u_i with u_i ∈ {0, 1},
//!                           m·x ≤ M with m ≥ 0,
//! ```
//!
//! the relaxation of the design space ([`super::problem`]: a ball and a
//! solid state per pair, one of them at most, and no two balls where the
//! web rules forbid them) under a linear objective, which is what the
//! reachable region's support points ask of an LP.
//!
//! Without the knapsack row, the LP's optimum is half-integral and is read
//! from a minimum cut of the bipartite double cover of the graph (Nemhauser
//! & Trotter 1975, "Vertex packings: structural properties and algorithms",
//! Math. Programming 8, Thm. 2; Hochbaum 2002, "Solving integer programs
//! over monotone inequalities in three variables", Sec. 3): a copy `i'` and
//! `i''` of every variable with `w_i = −c_i > 0`, arcs `s → i'` and
//! `i'' → t` of capacity `w_i`, and `i' → j''`, `j' → i''` of infinite
//! capacity for every edge; with `S` the source side of a minimum cut,
//! `x_i = ([i' ∈ S] + [i'' ∉ S]) / 2`. A variable `v` whose only edge is to
//! `u` (a pair's solid state, whose only row is with its ball) is left out:
//! for any `x_u` its best value is `1 − x_u` when `w_v > 0`, worth
//! `w_v⁺ (1 − x_u)`, so `u` takes the weight `w_u − w_v⁺` and the network
//! holds the balls alone. The maximum flow is Dinic's (1970)
//! with current arcs, on integer capacities (the weights scaled to 2⁴⁰ and
//! rounded), over a network built once per LP whose terminal capacities
//! change with the objective. (petgraph's `dinics` resets a vector the size
//! of the network for every augmenting path: 28 ms a cut at 9,500 nodes.)
//!
//! The knapsack row is taken into the objective by a Lagrange multiplier
//! `λ ≥ 0`, `c + λm`. The dual function `g(λ) = min_x (c + λm)·x − λM` is
//! concave and piecewise linear, with slope `m·x(λ) − M`; its maximum is
//! found by Newton's method on the two supporting lines of a bracket
//! `[λ_lo, λ_hi]` (slopes of opposite signs), which ends at a breakpoint in
//! finitely many cuts. There both sides' packings minimize the Lagrangian,
//! and the combination of the two that meets the row with equality is an
//! optimum of the LP (complementary slackness). The bracket starts around
//! the last solve's multiplier: the LPs of one simplicial decomposition
//! differ little from one to the next.
//!
//! # Units
//! Those of the caller: `c` per unit of `x`, `m` and `M` in g.

/// Most minimum cuts of one solve (on the design spaces Newton's method on
/// the dual function ends at a breakpoint within 20).
pub const MAX_CUTS: usize = 100;
/// The bracket's first step from the last multiplier: `λ·1.5` or `λ/1.5`.
pub const BRACKET_FACTOR: f64 = 1.5;
/// The largest integer capacity, `2⁴⁰`: the weights' rounding is 1e-12 of
/// the largest, and a flow of up to 2²¹ variables (ten times a grid's
/// [`crate::design::grid::MAX_CELLS`] in pairs' states) stays below
/// [`INFINITE`].
const CAPACITY_SCALE: f64 = (1u64 << 40) as f64;
/// The capacity of an edge's arcs, unbounded for the cut.
const INFINITE: u64 = u64::MAX / 4;

/// A packing LP whose structure (edges, fixed variables, knapsack row) is
/// set up once, for any number of objectives.
#[derive(Debug, Clone)]
pub struct PackingLp {
    /// Knapsack coefficients `m`, one per variable (≥ 0).
    mass: Vec<f64>,
    /// Whether each variable is fixed at 0 (`u_i = 0`).
    fixed: Vec<bool>,
    /// For a variable whose only edge is to `u` (a pair's solid state, whose
    /// only row is with its ball), `Some(u)`: it is `1 − x_u` when its weight
    /// is positive, else 0, and is not in the network.
    leaf_of: Vec<Option<usize>>,
    /// The double cover: `i'` is node `i`, `i''` node `n + i`, then the
    /// source and the sink.
    network: Network,
    /// The arcs `s → i'` (at `2i`) and `i'' → t` (at `2i + 1`) of every
    /// variable `i`.
    terminal_arcs: Vec<usize>,
    /// The multiplier of the last solve whose row was binding.
    last_lambda: Option<f64>,
}

/// A flow network in compressed rows: the arcs out of node `v` are
/// `start[v]..start[v + 1]`, each with its reverse arc beside its head's.
#[derive(Debug, Clone, Default)]
struct Network {
    start: Vec<usize>,
    head: Vec<usize>,
    reverse: Vec<usize>,
    capacity: Vec<u64>,
    /// Residual capacities of the last flow.
    residual: Vec<u64>,
    level: Vec<u32>,
    current: Vec<usize>,
}

impl Network {
    /// The network of `nodes` nodes and the arcs `(from, to, capacity)`,
    /// each with a reverse arc of capacity 0; arc `k` of the list is arc
    /// `index[k]` of the network.
    fn new(nodes: usize, arcs: &[(usize, usize, u64)]) -> (Self, Vec<usize>) {
        let mut degree = vec![0usize; nodes + 1];
        for &(a, b, _) in arcs {
            degree[a + 1] += 1;
            degree[b + 1] += 1;
        }
        for v in 0..nodes {
            degree[v + 1] += degree[v];
        }
        let m = 2 * arcs.len();
        let mut fill = degree.clone();
        let (mut head, mut reverse, mut capacity) = (vec![0; m], vec![0; m], vec![0; m]);
        let mut index = Vec::with_capacity(arcs.len());
        for &(a, b, c) in arcs {
            let (fwd, back) = (fill[a], fill[b]);
            fill[a] += 1;
            fill[b] += 1;
            (head[fwd], reverse[fwd], capacity[fwd]) = (b, back, c);
            (head[back], reverse[back], capacity[back]) = (a, fwd, 0);
            index.push(fwd);
        }
        let network = Self {
            start: degree,
            head,
            reverse,
            residual: capacity.clone(),
            capacity,
            level: vec![0; nodes],
            current: vec![0; nodes],
        };
        (network, index)
    }

    /// A maximum flow from `s` to `t` by Dinic's algorithm, left in the
    /// residual capacities.
    fn max_flow(&mut self, s: usize, t: usize) {
        self.residual.copy_from_slice(&self.capacity);
        let mut path: Vec<usize> = Vec::new();
        while self.levels(s, t) {
            self.current
                .copy_from_slice(&self.start[..self.level.len()]);
            // Blocking flow: advance along arcs of the level graph, augment
            // at t, retreat from dead ends (cutting them off the level graph).
            path.clear();
            let mut v = s;
            loop {
                if v == t {
                    let push = path.iter().map(|&a| self.residual[a]).min().unwrap_or(0);
                    for &a in &path {
                        self.residual[a] -= push;
                        self.residual[self.reverse[a]] += push;
                    }
                    let saturated = path.iter().position(|&a| self.residual[a] == 0);
                    path.truncate(saturated.unwrap_or(0));
                    v = path.last().map_or(s, |&a| self.head[a]);
                    continue;
                }
                let end = self.start[v + 1];
                let mut next = None;
                while self.current[v] < end {
                    let a = self.current[v];
                    let w = self.head[a];
                    if self.residual[a] > 0 && self.level[w] == self.level[v] + 1 {
                        next = Some(a);
                        break;
                    }
                    self.current[v] += 1;
                }
                match next {
                    Some(a) => {
                        path.push(a);
                        v = self.head[a];
                    }
                    None if v == s => break,
                    None => {
                        self.level[v] = 0;
                        let a = path.pop().unwrap_or(0);
                        v = self.head[self.reverse[a]];
                        self.current[v] += 1;
                    }
                }
            }
        }
    }

    /// Breadth-first levels from `s` over arcs with residual capacity
    /// (1 at `s`, 0 where unreached); whether `t` is reached.
    fn levels(&mut self, s: usize, t: usize) -> bool {
        self.level.fill(0);
        self.level[s] = 1;
        let mut queue = std::collections::VecDeque::from([s]);
        while let Some(v) = queue.pop_front() {
            for a in self.start[v]..self.start[v + 1] {
                let w = self.head[a];
                if self.residual[a] > 0 && self.level[w] == 0 {
                    self.level[w] = self.level[v] + 1;
                    queue.push_back(w);
                }
            }
        }
        self.level[t] > 0
    }

    /// The nodes the residual network reaches from `s`: the source side
    /// of a minimum cut after [`Self::max_flow`].
    fn source_side(&self, s: usize) -> Vec<bool> {
        let mut reached = vec![false; self.level.len()];
        reached[s] = true;
        let mut stack = vec![s];
        while let Some(v) = stack.pop() {
            for a in self.start[v]..self.start[v + 1] {
                let w = self.head[a];
                if self.residual[a] > 0 && !reached[w] {
                    reached[w] = true;
                    stack.push(w);
                }
            }
        }
        reached
    }
}

/// The optimum of one solve.
#[derive(Debug, Clone)]
pub struct PackingSolution {
    /// The optimal point, #variables long, within `[0, 1]`.
    pub x: Vec<f64>,
    /// The knapsack row's multiplier at the optimum (0 when the row is not
    /// binding).
    #[cfg_attr(not(test), expect(dead_code, reason = "a diagnostic the tests read"))]
    pub lambda: f64,
    /// Minimum cuts computed.
    #[cfg_attr(not(test), expect(dead_code, reason = "a diagnostic the tests read"))]
    pub cuts: usize,
}

/// Why a solve found no optimum.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PackingError {
    /// Even `x = 0` is over the knapsack row: `M < 0`.
    #[error("the knapsack row's limit is {limit}: no point meets it")]
    Infeasible {
        /// `M`.
        limit: f64,
    },
    /// Newton's method had not reached a breakpoint after [`MAX_CUTS`].
    #[error("no breakpoint after {cuts} cuts (multiplier bracket [{lo}, {hi}])")]
    NotConverged {
        /// Cuts computed.
        cuts: usize,
        /// The bracket's ends.
        lo: f64,
        /// The bracket's ends.
        hi: f64,
    },
}

/// One side of the multiplier's bracket: a packing that minimizes the
/// Lagrangian at some `λ`, its cost `c·x` and the row's slack `m·x − M`.
struct Side {
    doubled: Vec<u8>,
    cost: f64,
    slope: f64,
}

impl PackingLp {
    /// The LP of a design space's bounds and rows with the knapsack row
    /// `mass · x ≤ M`, or `None` when they are not a packing: a lower
    /// bound other than 0, an upper bound other than 0 or 1, a row other
    /// than `x_i + x_j ≤ 1`, or a negative or non-finite knapsack
    /// coefficient.
    ///
    /// # Shapes
    /// `lower`, `upper`, `mass`: #variables.
    pub fn new(
        lower: &[f64],
        upper: &[f64],
        rows: &[(Vec<(usize, f64)>, f64)],
        mass: &[f64],
    ) -> Option<Self> {
        let n = mass.len();
        if lower.len() != n
            || upper.len() != n
            || lower.iter().any(|&l| l != 0.0)
            || upper.iter().any(|&u| u != 0.0 && u != 1.0)
            || mass.iter().any(|&m| !(m.is_finite() && m >= 0.0))
        {
            return None;
        }
        let fixed: Vec<bool> = upper.iter().map(|&u| u == 0.0).collect();
        let mut edges = Vec::with_capacity(rows.len());
        for (coefs, rhs) in rows {
            let &[(i, a), (j, b)] = coefs.as_slice() else {
                return None;
            };
            if a != 1.0 || b != 1.0 || *rhs != 1.0 || i == j || i >= n || j >= n {
                return None;
            }
            if !(fixed[i] || fixed[j]) {
                edges.push((i, j));
            }
        }
        // A variable with one edge leaves the network, its weight folded
        // into its neighbour's; of an edge alone, the second end leaves.
        let mut degree = vec![0usize; n];
        for &(i, j) in &edges {
            degree[i] += 1;
            degree[j] += 1;
        }
        let mut leaf_of = vec![None; n];
        for &(i, j) in &edges {
            for (v, u) in [(i, j), (j, i)] {
                if degree[v] == 1 && (degree[u] > 1 || v > u) {
                    leaf_of[v] = Some(u);
                }
            }
        }
        let (source, sink) = (2 * n, 2 * n + 1);
        let mut arcs = Vec::with_capacity(2 * n + 2 * edges.len());
        for i in 0..n {
            arcs.push((source, i, 0));
            arcs.push((n + i, sink, 0));
        }
        for &(i, j) in &edges {
            if leaf_of[i].is_none() && leaf_of[j].is_none() {
                arcs.push((i, n + j, INFINITE));
                arcs.push((j, n + i, INFINITE));
            }
        }
        let (network, index) = Network::new(2 * n + 2, &arcs);
        Some(Self {
            mass: mass.to_vec(),
            fixed,
            leaf_of,
            network,
            terminal_arcs: index[..2 * n].to_vec(),
            last_lambda: None,
        })
    }

    /// Number of variables.
    pub fn len(&self) -> usize {
        self.mass.len()
    }

    /// Minimizes `cost · x` over the packing within `mass · x ≤ limit`.
    ///
    /// # Shapes
    /// `cost`: #variables.
    pub fn solve(&mut self, cost: &[f64], limit: f64) -> Result<PackingSolution, PackingError> {
        if limit.is_nan() || limit < 0.0 {
            return Err(PackingError::Infeasible { limit });
        }
        // Past the largest −c_i/m_i every weight is negative: x = 0 but for
        // the variables of no mass, which keep the row's slack ≤ 0.
        let top = 2.0
            * cost
                .iter()
                .zip(&self.mass)
                .filter(|(_, &m)| m > 0.0)
                .map(|(&c, &m)| -c / m)
                .fold(0.0, f64::max)
            + 1.0;
        let cuts = std::cell::Cell::new(0);
        let at = |this: &mut Self, lambda: f64| {
            cuts.set(cuts.get() + 1);
            (this.side(cost, lambda, limit), lambda)
        };
        // The bracket: the last multiplier and a step of BRACKET_FACTOR
        // from it toward the other sign, else the end of [0, top] there.
        let ((mut lo, mut lambda_lo), (mut hi, mut lambda_hi)) =
            match self.last_lambda.filter(|&h| h > 0.0 && h < top) {
                Some(h) => {
                    let mut near = at(self, h);
                    let up = near.0.slope > 0.0;
                    let step = if up {
                        (h * BRACKET_FACTOR).min(top)
                    } else {
                        h / BRACKET_FACTOR
                    };
                    let mut far = at(self, step);
                    let crossed = |s: &Side| if up { s.slope <= 0.0 } else { s.slope > 0.0 };
                    if !crossed(&far.0) {
                        near = far;
                        far = at(self, if up { top } else { 0.0 });
                    }
                    if up {
                        (near, far)
                    } else {
                        (far, near)
                    }
                }
                None => {
                    let lo = at(self, 0.0);
                    if lo.0.slope <= 0.0 {
                        return Ok(self.solution(&lo.0.doubled, 1.0, None, 0.0, cuts.get()));
                    }
                    (lo, at(self, top))
                }
            };
        if lo.slope <= 0.0 {
            // The bracket reached λ = 0 with the row not binding.
            return Ok(self.solution(&lo.doubled, 1.0, None, 0.0, cuts.get()));
        }
        let scale = cost.iter().map(|c| c.abs()).sum::<f64>()
            + lambda_hi * self.mass.iter().sum::<f64>()
            + 1.0;
        while cuts.get() < MAX_CUTS {
            // Where the two sides' lines cross.
            let lambda = ((hi.cost - lo.cost) / (lo.slope - hi.slope)).clamp(lambda_lo, lambda_hi);
            let line = lo.cost + lambda * lo.slope;
            let (mid, _) = at(self, lambda);
            let value = mid.cost + lambda * mid.slope;
            if value >= line - 1e-12 * scale {
                self.last_lambda = Some(lambda);
                let theta = -hi.slope / (lo.slope - hi.slope);
                return Ok(self.solution(
                    &lo.doubled,
                    theta,
                    Some(&hi.doubled),
                    lambda,
                    cuts.get(),
                ));
            }
            if mid.slope > 0.0 {
                (lo, lambda_lo) = (mid, lambda);
            } else if mid.slope < 0.0 {
                (hi, lambda_hi) = (mid, lambda);
            } else {
                self.last_lambda = Some(lambda);
                return Ok(self.solution(&mid.doubled, 1.0, None, lambda, cuts.get()));
            }
        }
        Err(PackingError::NotConverged {
            cuts: cuts.get(),
            lo: lambda_lo,
            hi: lambda_hi,
        })
    }

    /// The side of the bracket at `λ`.
    fn side(&mut self, cost: &[f64], lambda: f64, limit: f64) -> Side {
        let doubled = self.min_cut(cost, lambda);
        let (c, m) = self.cost_and_mass(cost, &doubled);
        Side {
            doubled,
            cost: c,
            slope: m - limit,
        }
    }

    /// `c·x` and `m·x` of a packing given as `2x`.
    fn cost_and_mass(&self, cost: &[f64], doubled: &[u8]) -> (f64, f64) {
        doubled
            .iter()
            .zip(cost.iter().zip(&self.mass))
            .filter(|(&d, _)| d > 0)
            .fold((0.0, 0.0), |(c, m), (&d, (&ci, &mi))| {
                let x = f64::from(d) / 2.0;
                (c + ci * x, m + mi * x)
            })
    }

    /// `θ a + (1 − θ) b` of packings given as `2x`.
    fn solution(
        &self,
        a: &[u8],
        theta: f64,
        b: Option<&[u8]>,
        lambda: f64,
        cuts: usize,
    ) -> PackingSolution {
        let x = match b {
            Some(b) => a
                .iter()
                .zip(b)
                .map(|(&p, &q)| (theta * f64::from(p) + (1.0 - theta) * f64::from(q)) / 2.0)
                .collect(),
            None => a.iter().map(|&p| f64::from(p) / 2.0).collect(),
        };
        PackingSolution { x, lambda, cuts }
    }

    /// The half-integral packing (as `2x`) minimizing `(c + λm)·x` without
    /// the knapsack row: a minimum cut of the double cover.
    fn min_cut(&mut self, cost: &[f64], lambda: f64) -> Vec<u8> {
        let n = self.len();
        let own: Vec<f64> = (0..n)
            .map(|i| {
                if self.fixed[i] {
                    0.0
                } else {
                    (-(cost[i] + lambda * self.mass[i])).max(0.0)
                }
            })
            .collect();
        // A leaf's weight w_v⁺ is won by x_v = 1 − x_u: its neighbour's
        // weight is less by it.
        let mut weight = own.clone();
        for v in 0..n {
            if let Some(u) = self.leaf_of[v] {
                weight[u] -= own[v];
                weight[v] = 0.0;
            }
        }
        let largest = weight.iter().copied().fold(0.0, f64::max);
        let mut free = vec![false; n];
        let mut reached = vec![false; 2 * n + 2];
        if largest > 0.0 && largest.is_finite() {
            let k = CAPACITY_SCALE / largest;
            for i in 0..n {
                // Within [0, 2⁴⁰] by the scale.
                let cap = crate::num::to_i64((weight[i].max(0.0) * k).round()).unsigned_abs();
                free[i] = cap > 0;
                self.network.capacity[self.terminal_arcs[2 * i]] = cap;
                self.network.capacity[self.terminal_arcs[2 * i + 1]] = cap;
            }
            self.network.max_flow(2 * n, 2 * n + 1);
            reached = self.network.source_side(2 * n);
        }
        // A variable of no weight has both copies on the sink's side, and is
        // 0 at no cost; so is one of a weight rounded to 0.
        let mut doubled: Vec<u8> = (0..n)
            .map(|i| {
                if free[i] {
                    u8::from(reached[i]) + u8::from(!reached[n + i])
                } else {
                    0
                }
            })
            .collect();
        for v in 0..n {
            if let Some(u) = self.leaf_of[v] {
                doubled[v] = if own[v] > 0.0 { 2 - doubled[u] } else { 0 };
            }
        }
        doubled
    }
}

#[cfg(test)]
mod tests;

//! Tests of the packing LPs: half-integral odd cycles, the knapsack breakpoint, leaves and lone
//! edges, refused structures and infeasible limits.

use super::*;

type Rows = Vec<(Vec<(usize, f64)>, f64)>;

/// The LP by microlp's simplex, for comparison: the optimal cost.
fn simplex(
    upper: &[f64],
    rows: &[(Vec<(usize, f64)>, f64)],
    mass: &[f64],
    cost: &[f64],
    limit: f64,
) -> f64 {
    let mut lp = microlp::Problem::new(microlp::OptimizationDirection::Minimize);
    let vars: Vec<_> = (0..cost.len())
        .map(|j| lp.add_var(cost[j], (0.0, upper[j])))
        .collect();
    lp.add_constraint(
        vars.iter()
            .zip(mass)
            .map(|(&v, &m)| (v, m))
            .collect::<Vec<_>>(),
        microlp::ComparisonOp::Le,
        limit,
    );
    for (coefs, rhs) in rows {
        let row: Vec<_> = coefs.iter().map(|&(j, a)| (vars[j], a)).collect();
        lp.add_constraint(row, microlp::ComparisonOp::Le, *rhs);
    }
    match lp.solve().unwrap() {
        microlp::SolveOutcome::Solution(s) => s.objective(),
        other => panic!("simplex: {other:?}"),
    }
}

/// A grid graph of `w × h` pairs, each a ball and a solid variable
/// (`a + s ≤ 1`), balls of neighbouring pairs in conflict: the
/// relaxation's structure.
fn pairs(w: usize, h: usize) -> (Rows, usize) {
    let n = w * h;
    let mut rows: Vec<_> = (0..n)
        .map(|p| (vec![(2 * p, 1.0), (2 * p + 1, 1.0)], 1.0))
        .collect();
    for y in 0..h {
        for x in 0..w {
            let p = y * w + x;
            if x + 1 < w {
                rows.push((vec![(2 * p, 1.0), (2 * (p + 1), 1.0)], 1.0));
            }
            if y + 1 < h {
                rows.push((vec![(2 * p, 1.0), (2 * (p + w), 1.0)], 1.0));
            }
        }
    }
    (rows, 2 * n)
}

fn check(
    lp: &mut PackingLp,
    upper: &[f64],
    rows: &[(Vec<(usize, f64)>, f64)],
    mass: &[f64],
    cost: &[f64],
    limit: f64,
) -> PackingSolution {
    let s = lp.solve(cost, limit).unwrap();
    for (coefs, rhs) in rows {
        let lhs: f64 = coefs.iter().map(|&(j, a)| a * s.x[j]).sum();
        assert!(lhs <= rhs + 1e-12, "row {coefs:?}: {lhs}");
    }
    assert!(s.x.iter().zip(upper).all(|(&x, &u)| (0.0..=u).contains(&x)));
    let m: f64 = s.x.iter().zip(mass).map(|(x, m)| x * m).sum();
    assert!(m <= limit * (1.0 + 1e-12) + 1e-12, "mass {m} over {limit}");
    let got: f64 = s.x.iter().zip(cost).map(|(x, c)| x * c).sum();
    let want = simplex(upper, rows, mass, cost, limit);
    assert!(
        (got - want).abs() <= 1e-7 * (1.0 + want.abs()),
        "cost {got}, simplex {want}"
    );
    s
}

#[test]
fn an_odd_cycle_is_half_integral_without_the_row() {
    // x0 + x1 ≤ 1, x1 + x2 ≤ 1, x2 + x0 ≤ 1: the optimum is x = ½.
    let rows: Vec<_> = [(0, 1), (1, 2), (2, 0)]
        .map(|(i, j)| (vec![(i, 1.0), (j, 1.0)], 1.0))
        .to_vec();
    let mass = [1.0; 3];
    let upper = [1.0; 3];
    let mut lp = PackingLp::new(&[0.0; 3], &upper, &rows, &mass).unwrap();
    let s = check(&mut lp, &upper, &rows, &mass, &[-1.0; 3], 10.0);
    assert_eq!(s.x, vec![0.5; 3]);
    assert_eq!(s.lambda, 0.0);
    assert_eq!(s.cuts, 1);
}

#[test]
fn the_knapsack_row_binds_at_a_breakpoint() {
    let (rows, n) = pairs(7, 5);
    let mass: Vec<f64> = (0..n).map(|j| 1.0 + (j % 5) as f64 * 0.7).collect();
    let upper: Vec<f64> = (0..n).map(|j| if j == 6 { 0.0 } else { 1.0 }).collect();
    let mut lp = PackingLp::new(&vec![0.0; n], &upper, &rows, &mass).unwrap();
    for seed in 0..12u32 {
        let cost: Vec<f64> = (0..n)
            .map(|j| (f64::from(seed) * 1.7 + j as f64 * 0.61).sin() * (1.0 + (j % 3) as f64))
            .collect();
        for limit in [0.0, 3.0, 11.0, 40.0, 1e3] {
            let s = check(&mut lp, &upper, &rows, &mass, &cost, limit);
            assert!(s.cuts <= MAX_CUTS);
        }
    }
}

#[test]
fn leaves_and_a_lone_edge_take_their_neighbours_complement() {
    // A star 0–1, 0–2, 0–3 (1, 2, 3 are leaves of 0), a lone edge 4–5,
    // and a path 6–7–8 whose ends are leaves of 7.
    let rows: Vec<_> = [(0, 1), (0, 2), (0, 3), (4, 5), (6, 7), (7, 8)]
        .map(|(i, j)| (vec![(i, 1.0), (j, 1.0)], 1.0))
        .to_vec();
    let n = 9;
    let mass: Vec<f64> = (0..n).map(|j| 1.0 + 0.3 * j as f64).collect();
    let upper = vec![1.0; n];
    let mut lp = PackingLp::new(&vec![0.0; n], &upper, &rows, &mass).unwrap();
    assert_eq!(lp.leaf_of.iter().filter(|l| l.is_some()).count(), 6);
    for seed in 0..20u32 {
        let cost: Vec<f64> = (0..n)
            .map(|j| (f64::from(seed) * 0.9 + j as f64 * 1.3).cos() * 2.0)
            .collect();
        for limit in [0.5, 2.0, 6.0, 100.0] {
            check(&mut lp, &upper, &rows, &mass, &cost, limit);
        }
    }
}

#[test]
fn a_structure_other_than_packing_is_refused() {
    let row = |coefs: Vec<(usize, f64)>, rhs: f64| vec![(coefs, rhs)];
    let ok = row(vec![(0, 1.0), (1, 1.0)], 1.0);
    let (lo, up, m) = ([0.0; 2], [1.0; 2], [1.0; 2]);
    assert!(PackingLp::new(&lo, &up, &ok, &m).is_some());
    assert!(PackingLp::new(&lo, &up, &row(vec![(0, 2.0), (1, 1.0)], 1.0), &m).is_none());
    assert!(PackingLp::new(&lo, &up, &row(vec![(0, 1.0), (1, 1.0)], 2.0), &m).is_none());
    assert!(PackingLp::new(&lo, &up, &row(vec![(0, 1.0)], 1.0), &m).is_none());
    assert!(PackingLp::new(&lo, &[0.5, 1.0], &ok, &m).is_none());
    assert!(PackingLp::new(&[0.1, 0.0], &up, &ok, &m).is_none());
    assert!(PackingLp::new(&lo, &up, &ok, &[-1.0, 1.0]).is_none());
}

#[test]
fn a_negative_limit_is_infeasible() {
    let rows = vec![(vec![(0, 1.0), (1, 1.0)], 1.0)];
    let mut lp = PackingLp::new(&[0.0; 2], &[1.0; 2], &rows, &[1.0; 2]).unwrap();
    assert_eq!(
        lp.solve(&[-1.0, 1.0], -0.5).unwrap_err(),
        PackingError::Infeasible { limit: -0.5 }
    );
}

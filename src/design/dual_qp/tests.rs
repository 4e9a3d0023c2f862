//! Tests of the dual QP against a projected-gradient reference and an interior point, with and
//! without the active mass row.

use super::*;

/// The projection onto the box and the row: `clip(z − θ g)` with the
/// least `θ ≥ 0` that meets the row (bisection).
fn project(qp: &BoxQp, z: &[f64]) -> Vec<f64> {
    let (g, c) = qp.row;
    let at = |theta: f64| -> Vec<f64> {
        (0..z.len())
            .map(|j| (z[j] - theta * g[j]).clamp(qp.lo[j], qp.hi[j]))
            .collect()
    };
    let row = |x: &[f64]| g.iter().zip(x).map(|(a, v)| a * v).sum::<f64>();
    if row(&at(0.0)) <= c {
        return at(0.0);
    }
    let (mut lo, mut hi) = (0.0, 1.0);
    while row(&at(hi)) > c {
        hi *= 2.0;
    }
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if row(&at(mid)) > c {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    at(hi)
}

/// Brute force: projected gradient on the primal, many steps.
fn projected_gradient(qp: &BoxQp) -> Vec<f64> {
    let n = qp.q.len();
    let mut x: Vec<f64> = (0..n).map(|j| qp.lo[j].max(0.0).min(qp.hi[j])).collect();
    let lip = qp.lambda
        + qp.residuals
            .iter()
            .map(|(s, _, r)| 2.0 * s * r.iter().map(|a| a * a).sum::<f64>())
            .sum::<f64>();
    for _ in 0..20_000 {
        let mut grad: Vec<f64> = (0..n).map(|j| qp.lambda * x[j] + qp.q[j]).collect();
        for &(s, b, r) in &qp.residuals {
            let res = b + r.iter().zip(&x).map(|(a, v)| a * v).sum::<f64>();
            for j in 0..n {
                grad[j] += 2.0 * s * res * r[j];
            }
        }
        let z: Vec<f64> = (0..n).map(|j| x[j] - grad[j] / lip).collect();
        x = project(qp, &z);
    }
    x
}

fn objective(qp: &BoxQp, x: &[f64]) -> f64 {
    0.5 * qp.lambda * x.iter().map(|v| v * v).sum::<f64>()
        + qp.q.iter().zip(x).map(|(a, v)| a * v).sum::<f64>()
        + qp.residuals
            .iter()
            .map(|(s, b, r)| s * (b + r.iter().zip(x).map(|(a, v)| a * v).sum::<f64>()).powi(2))
            .sum::<f64>()
}

#[test]
fn matches_projected_gradient_without_the_row() {
    let j0 = [1.0, 0.5, -0.3, 0.8, 0.2];
    let j1 = [0.1, -0.7, 0.9, 0.4, -0.2];
    let q = [0.05, -0.02, 0.03, 0.01, -0.04];
    let g = [1.0; 5];
    let qp = BoxQp {
        lambda: 0.01,
        q: &q,
        residuals: vec![(1.0, -1.0, &j0), (2.0, 0.5, &j1)],
        row: (&g, 100.0),
        lo: &[0.0; 5],
        hi: &[1.0; 5],
    };
    let x = qp.solve().unwrap();
    let reference = projected_gradient(&qp);
    assert!(
        (objective(&qp, &x) - objective(&qp, &reference)).abs() < 1e-9,
        "{x:?} {reference:?}"
    );
}

#[test]
fn meets_an_active_row_exactly() {
    let j0 = [1.0, 0.5, -0.3, 0.8, 0.2];
    let q = [0.0; 5];
    let g = [1.0, 1.0, 1.0, 1.0, 1.0];
    let qp = BoxQp {
        lambda: 1e-3,
        q: &q,
        residuals: vec![(1.0, -2.0, &j0)],
        row: (&g, 1.2),
        lo: &[0.0; 5],
        hi: &[1.0; 5],
    };
    let x = qp.solve().unwrap();
    let gx: f64 = x.iter().sum();
    assert!(gx <= 1.2, "{gx}");
    assert!(gx > 1.2 - 1e-6, "{gx}");
    // Against the penalized brute force (the row as a steep quadratic
    // would be approximate; compare with x's optimality instead): no
    // feasible coordinate pair move improves the objective.
    let f = objective(&qp, &x);
    for a in 0..5 {
        for b in 0..5 {
            let mut y = x.clone();
            let d = 1e-4;
            if y[a] + d <= 1.0 && y[b] - d >= 0.0 && a != b {
                y[a] += d;
                y[b] -= d;
                assert!(objective(&qp, &y) >= f - 1e-9, "{a} {b}");
            }
        }
    }
}

#[test]
fn matches_projected_gradient_on_random_problems() {
    let mut state = 0x2545_f491_4f6c_dd1du64;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    for case in 0..40 {
        let n = 3 + case % 6;
        let j0: Vec<f64> = (0..n).map(|_| next() - 0.3).collect();
        let j1: Vec<f64> = (0..n).map(|_| next() - 0.6).collect();
        // Every other case has a third residual, an asymmetric design's offset;
        // every third case three more, the rows of a second-order term.
        let j2: Vec<f64> = (0..n).map(|_| next() - 0.5).collect();
        let curved: Vec<Vec<f64>> = (0..crate::design::curvature::MAX_ROWS)
            .map(|_| (0..n).map(|_| next() - 0.5).collect())
            .collect();
        let q: Vec<f64> = (0..n).map(|_| 0.1 * (next() - 0.5)).collect();
        let g: Vec<f64> = (0..n).map(|_| next() - 0.8).collect();
        let lo: Vec<f64> = (0..n).map(|_| -next()).collect();
        let hi: Vec<f64> = lo.iter().map(|l| l + 0.2 + next()).collect();
        let lambda = [1e-1, 1e-2, 1e-3][case % 3];
        let c = g
            .iter()
            .zip(lo.iter().zip(&hi))
            .map(|(a, (l, h))| a * 0.5 * (l + h))
            .sum::<f64>()
            + 0.2 * (next() - 0.5);
        let qp = BoxQp {
            lambda,
            q: &q,
            residuals: [(1.0, next() - 0.5, &j0), (0.5, next() - 0.5, &j1)]
                .into_iter()
                .chain((case % 2 == 1).then(|| (0.7, next() - 0.5, &j2)))
                .chain(
                    curved
                        .iter()
                        .filter(|_| case % 3 == 2)
                        .map(|l| (0.5, next() - 0.5, l)),
                )
                .map(|(s, b, j)| (s, b, j.as_slice()))
                .collect(),
            row: (&g, c),
            lo: &lo,
            hi: &hi,
        };
        let x = qp
            .solve()
            .unwrap_or_else(|| panic!("case {case}: no solution"));
        let gx: f64 = g.iter().zip(&x).map(|(a, v)| a * v).sum();
        assert!(gx <= c + 1e-12, "case {case}: row {gx} > {c}");
        let reference = projected_gradient(&qp);
        let (a, b) = (objective(&qp, &x), objective(&qp, &reference));
        assert!(
            a <= b + 1e-7 * (1.0 + b.abs()),
            "case {case}: {a} against {b}"
        );
    }
}

/// The same QP by clarabel's interior point, its residuals and row dense.
fn interior_point(qp: &BoxQp) -> Vec<f64> {
    use clarabel::solver::{DefaultSettingsBuilder, DefaultSolver, IPSolver, SupportedConeT};
    let n = qp.q.len();
    let mut p = vec![(0, 0, 0.0); 0];
    for a in 0..n {
        for b in 0..=a {
            let mut v = qp
                .residuals
                .iter()
                .map(|(s, _, r)| 2.0 * s * r[a] * r[b])
                .sum::<f64>();
            if a == b {
                v += qp.lambda;
            }
            p.push((b, a, v));
        }
    }
    let q: Vec<f64> = (0..n)
        .map(|j| {
            qp.q[j]
                + qp.residuals
                    .iter()
                    .map(|(s, b, r)| 2.0 * s * b * r[j])
                    .sum::<f64>()
        })
        .collect();
    let mut a = Vec::new();
    let mut rhs = Vec::new();
    for j in 0..n {
        a.push((2 * j, j, 1.0));
        rhs.push(qp.hi[j]);
        a.push((2 * j + 1, j, -1.0));
        rhs.push(-qp.lo[j]);
    }
    for (j, &g) in qp.row.0.iter().enumerate() {
        a.push((2 * n, j, g));
    }
    rhs.push(qp.row.1);
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .build()
        .unwrap();
    let mut solver = DefaultSolver::new(
        &crate::sparse::csc(n, n, p),
        &q,
        &crate::sparse::csc(2 * n + 1, n, a),
        &rhs,
        &[SupportedConeT::NonnegativeConeT(2 * n + 1)],
        settings,
    )
    .unwrap();
    solver.solve();
    solver.solution.x.clone()
}

/// A carving subproblem met on paper-frame (241 pairs, damping 3.4e-6,
/// the row active): its dual's gradient circled the maximum at ~3e-11
/// of its scale, never below the 1e-11 asked, so all 100 Newton steps
/// were spent and the interior point solved it again.
#[test]
fn regression_a_dual_with_tiny_damping_is_solved_without_the_interior_point() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/fixtures/solver/carving-dual-tiny-damping.json"
    ))
    .unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let floats = |v: &serde_json::Value| -> Vec<f64> {
        v.as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect()
    };
    let residuals: Vec<(f64, f64, Vec<f64>)> = v["residuals"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| {
            (
                r[0].as_f64().unwrap(),
                r[1].as_f64().unwrap(),
                floats(&r[2]),
            )
        })
        .collect();
    let (q, g, lo, hi) = (
        floats(&v["q"]),
        floats(&v["g"]),
        floats(&v["lo"]),
        floats(&v["hi"]),
    );
    let c = v["c"].as_f64().unwrap();
    let qp = BoxQp {
        lambda: v["lambda"].as_f64().unwrap(),
        q: &q,
        residuals: residuals
            .iter()
            .map(|(s, b, r)| (*s, *b, r.as_slice()))
            .collect(),
        row: (&g, c),
        lo: &lo,
        hi: &hi,
    };
    assert!(qp.lambda < 1e-5 && q.len() == 241);
    let x = qp.solve().expect("the dual is solved");
    let gx: f64 = g.iter().zip(&x).map(|(a, v)| a * v).sum();
    assert!(gx <= c + 1e-9 * c.abs(), "row {gx} > {c}");
    assert!(x
        .iter()
        .zip(lo.iter().zip(&hi))
        .all(|(v, (l, h))| l <= v && v <= h));
    let reference = interior_point(&qp);
    let (a, b) = (objective(&qp, &x), objective(&qp, &reference));
    assert!(
        a <= b + 1e-6 * (1.0 + b.abs()),
        "{a} against the interior point's {b}"
    );
}

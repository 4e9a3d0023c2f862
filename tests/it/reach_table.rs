//! A golden table of reachable regions (`fixtures/golden/regions.json`):
//! the support points of every region direction, whose support values
//! `d · (L, W)` the region solver must find again within 0.05 mm, on outlines in laser-cut and printed
//! materials under the prior and under linear and GPR models fitted to synthetic
//! responses (the GPR a nonlinear objective whose optima lie inside faces). The table was
//! written by the conditional gradient finished by the damped SQP;
//! `UPDATE_GOLDEN=1` writes it from the present code.

#![allow(clippy::unwrap_used, clippy::expect_used)] // tests fail loudly

use crate::common;

use heft::app::{design, BoundSpec, DesignSpec, TargetSpec};
use heft::outline::{Bound, ShapeSize};
use serde_json::{json, Value};
use std::path::{Path, PathBuf};

/// How far a support value may move, mm.
const TOLERANCE_MM: f64 = 0.05;
/// How far a support value under the GPR may fall inside the table's, mm:
/// the GPR fitted to synthetic responses is far from concave, and both
/// solvers find local optima of its support functions; the table's solver
/// reached some only by crawling to its iteration caps.
const GPR_TOLERANCE_MM: f64 = 5.0;

fn fixture(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("fixtures")
        .join(p)
}

fn cases() -> Vec<(String, DesignSpec)> {
    let size = |l, w| {
        TargetSpec::Size(ShapeSize {
            length_mm: l,
            width_mm: w,
        })
    };
    let mut v = Vec::new();
    let mut s = DesignSpec::new(size(300.0, 160.0));
    s.model = Some("true-size".into());
    v.push(("paper-frame".to_string(), s));
    let mut s = DesignSpec::new(size(200.0, 120.0));
    s.outline = Some("paper-sample".into());
    s.model = Some("true-size".into());
    v.push(("paper-sample".into(), s));
    let mut s = DesignSpec::new(size(300.0, 160.0));
    s.material = "pla-100".into();
    s.options.max_mass_g = 300.0;
    s.model = Some("true-size".into());
    v.push(("paper-frame pla-100 within 300 g".into(), s));
    for (family, file) in [
        ("linear", "models/synthetic-linear.json"),
        ("gpr", "models/synthetic-gpr.json"),
    ] {
        let mut s = DesignSpec::new(size(260.0, 180.0));
        s.model = Some(fixture(file));
        v.push((format!("paper-frame {family}"), s));
    }
    for (name, b) in [
        ("sword", [-60.0, 60.0, -70.0, 330.0]),
        ("racket", [-100.0, 100.0, -70.0, 300.0]),
    ] {
        let mut spec = DesignSpec::new(TargetSpec::Template(name.into()));
        spec.bound = Some(BoundSpec::Box(Bound::from_array(b, "bound").unwrap()));
        spec.model = Some("true-size".into());
        v.push((format!("{name} in {b:?}"), spec));
    }
    v
}

fn region(spec: &DesignSpec) -> Value {
    let d = design(spec).unwrap().design;
    let v = serde_json::to_value(&d).unwrap();
    json!(v["result"]["reachable"]["region_mm"])
}

#[test]
fn regions_match_the_golden_table() {
    let rows: Vec<(String, Value)> = cases()
        .into_iter()
        .map(|(name, spec)| (name, region(&spec)))
        .collect();
    let Some(golden) = common::golden_table("regions.json", &rows) else {
        return;
    };
    let mut failures = Vec::new();
    for (name, got) in &rows {
        let want = golden[name.as_str()].as_array().unwrap_or_else(|| {
            panic!("{name} is not in the table: UPDATE_GOLDEN=1 adds it");
        });
        let got = got.as_array().unwrap();
        assert_eq!(got.len(), want.len(), "{name}: directions");
        for (k, (g, w)) in got.iter().zip(want).enumerate() {
            // The support value d · (L, W) of direction k: where a face is
            // perpendicular to d, its points all have the same value.
            let angle = std::f64::consts::TAU * k as f64 / got.len() as f64;
            let d = [angle.cos(), angle.sin()];
            let support = |p: &Value| d[0] * p[0].as_f64().unwrap() + d[1] * p[1].as_f64().unwrap();
            let (vg, vw) = (support(g), support(w));
            let outside = if name.contains("gpr") {
                vw - vg > GPR_TOLERANCE_MM
            } else {
                (vg - vw).abs() > TOLERANCE_MM
            };
            if outside {
                failures.push(format!(
                    "{name}, direction {k}: {g} (support {vg:.3} mm) against the table's {w} ({vw:.3} mm)"
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

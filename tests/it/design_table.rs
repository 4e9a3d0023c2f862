//! A golden table of designs over targets (`fixtures/golden/designs.json`):
//! the optimizer's faster paths must give the designs the table holds —
//! the same mass within 0.5 g, the same error of the prediction within
//! 0.1 mm and the same verdict of reachability. `UPDATE_GOLDEN=1` writes the
//! table from the present code.

#![allow(clippy::unwrap_used, clippy::expect_used)] // tests fail loudly

use crate::common;

use heft::app::{design, BoundSpec, DesignSpec, TargetSpec};
use heft::outline::{Bound, ShapeSize};
use serde_json::{json, Value};

/// The cases: target sizes across the paper frame's region (inside it and
/// beyond it), and the paper's three templates in their Figure 10 bounds.
fn cases() -> Vec<(String, DesignSpec)> {
    let mut v = Vec::new();
    for (l, w) in [
        (200.0, 150.0),
        (220.0, 170.0),
        (240.0, 190.0),
        (255.0, 220.0),
        (260.0, 200.0),
        (280.0, 160.0),
        (300.0, 160.0),
        (320.0, 180.0),
        (340.0, 200.0),
        (300.0, 230.0),
        (380.0, 160.0),
        (180.0, 120.0),
    ] {
        let mut spec = DesignSpec::new(TargetSpec::Size(ShapeSize {
            length_mm: l,
            width_mm: w,
        }));
        spec.model = Some("true-size".into());
        v.push((format!("paper-frame {l}x{w}"), spec));
    }
    for (name, b) in [
        ("sword", [-60.0, 60.0, -70.0, 330.0]),
        ("racket", [-100.0, 100.0, -70.0, 300.0]),
        ("guitar", [-110.0, 110.0, -400.0, 420.0]),
    ] {
        let mut spec = DesignSpec::new(TargetSpec::Template(name.into()));
        spec.bound = Some(BoundSpec::Box(Bound::from_array(b, "bound").unwrap()));
        spec.model = Some("true-size".into());
        v.push((format!("{name} in {b:?}"), spec));
    }
    // The default model, the paper-consistent prior, on the paper's own
    // targets: Table 2's shapes and Figure 10's designs.
    for (l, w) in heft::app::paper_prior::TABLE2_SHAPES_MM {
        let spec = DesignSpec::new(TargetSpec::Size(ShapeSize {
            length_mm: l,
            width_mm: w,
        }));
        v.push((format!("paper-consistent paper-frame {l}x{w}"), spec));
    }
    for (name, ratio) in heft::app::paper_prior::FIGURE10_LENGTH_RATIOS {
        let (_, b) = heft::app::paper_prior::figure10_bound(name, ratio).unwrap();
        let mut spec = DesignSpec::new(TargetSpec::Template(name.into()));
        spec.bound = Some(BoundSpec::Box(b));
        spec.options.max_mass_g = heft::app::paper_prior::FIGURE10_MAX_MASS_G;
        v.push((
            format!("paper-consistent {name} at {ratio} of its length"),
            spec,
        ));
    }
    v
}

fn row(d: &heft::document::Design) -> Value {
    let t = d.target().unwrap();
    let p = d.result.predicted;
    json!({
        "target_mm": [t.length_mm, t.width_mm],
        "predicted_mm": [p.length_mm, p.width_mm],
        "error_mm": (p.length_mm - t.length_mm).abs().max((p.width_mm - t.width_mm).abs()),
        "mass_g": d.mass_properties.mass_g,
        "balls": d.cut.balls.len(),
        "holes": d.cut.holes.len(),
        "reachable": d.is_reachable(),
    })
}

#[test]
fn designs_match_the_golden_table() {
    let rows: Vec<(String, Value)> = cases()
        .into_iter()
        .map(|(name, spec)| (name, row(&design(&spec).unwrap().design)))
        .collect();
    let Some(golden) = common::golden_table("designs.json", &rows) else {
        return;
    };
    let mut failures = Vec::new();
    for (name, got) in &rows {
        let want = &golden[name.as_str()];
        assert!(
            want.is_object(),
            "{name} is not in the table: UPDATE_GOLDEN=1 adds it"
        );
        let f = |v: &Value, k: &str| v[k].as_f64().unwrap();
        let dm = (f(got, "mass_g") - f(want, "mass_g")).abs();
        let de = (f(got, "error_mm") - f(want, "error_mm")).abs();
        if dm > 0.5 || de > 0.1 || got["reachable"] != want["reachable"] {
            failures.push(format!(
                "{name}: {:.3} g, error {:.3} mm, reachable {}; the table: {:.3} g, {:.3} mm, {}",
                f(got, "mass_g"),
                f(got, "error_mm"),
                got["reachable"],
                f(want, "mass_g"),
                f(want, "error_mm"),
                want["reachable"]
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

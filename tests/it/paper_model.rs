//! The default model reproduces the paper's own controllers: the five test
//! shapes of Table 2 on the paper frame, and Figure 10's sword, racket and
//! guitar in bounds of the reported share of their lengths, all reachable
//! within 1 mm; and the simulated Table 3 from the command line.

#![allow(clippy::unwrap_used, clippy::expect_used)] // tests fail loudly

use crate::common;
use common::{heft_default_model, temp_dir, text};
use heft::app::paper_prior::{
    figure10_bound, FIGURE10_LENGTH_RATIOS, FIGURE10_MAX_MASS_G, TABLE2_SHAPES_MM,
};
use heft::document::Design;

fn design(args: &[&str], name: &str) -> Design {
    let dir = temp_dir(name);
    let mut all = vec!["design"];
    all.extend_from_slice(args);
    let out = dir.join("out");
    all.extend(["--out", out.to_str().unwrap()]);
    let o = heft_default_model(&all);
    let (stdout, stderr) = text(&o);
    assert!(o.status.success(), "{args:?}: {stderr}");
    assert!(
        stdout.contains("dynamic-touch-paper-consistent"),
        "{stdout}"
    );
    assert!(
        stdout.contains("± 117.5 mm in length, ± 99.2 mm in width"),
        "{stdout}"
    );
    Design::load(&out.join("design.json")).unwrap()
}

fn assert_reached(d: &Design, what: &str) {
    let t = d.target().unwrap();
    let p = d.result.predicted;
    assert!(d.is_reachable(), "{what}: not reachable");
    assert!(
        (p.length_mm - t.length_mm).abs() <= 1.0 && (p.width_mm - t.width_mm).abs() <= 1.0,
        "{what}: predicted {p:?} for {t:?}"
    );
    assert_eq!(d.result.predicted_uncertainty_mm, Some([117.5, 99.2]));
    assert!(d.request.model.is_prior);
}

#[test]
fn the_five_test_shapes_of_table_2_are_reachable_on_the_paper_frame() {
    for (l, w) in TABLE2_SHAPES_MM {
        let size = format!("{l}x{w}");
        // The paper's controllers, made as the paper made them: without
        // a structural limit on their carving (with it, 640 x 180 takes
        // 0.8 g more than the paper's 124 g: README, "Structure").
        let d = design(
            &[
                "--target-size",
                &size,
                "--outline",
                "paper-frame",
                "--min-safety",
                "0",
            ],
            &format!("table2-{size}"),
        );
        assert_reached(&d, &size);
        assert!(
            d.mass_properties.mass_g <= 124.0 + 0.5,
            "{size}: {} g",
            d.mass_properties.mass_g
        );
    }
}

#[test]
fn figure_10s_designs_reach_their_targets_at_the_reported_lengths() {
    for (name, ratio) in FIGURE10_LENGTH_RATIOS {
        let (_, b) = figure10_bound(name, ratio).unwrap();
        let bound = format!("{},{},{},{}", b.x_min, b.x_max, b.y_min, b.y_max);
        let mass = FIGURE10_MAX_MASS_G.to_string();
        let d = design(
            &[
                "--template",
                name,
                &format!("--bound={bound}"),
                "--max-mass",
                &mass,
            ],
            &format!("figure10-{name}"),
        );
        assert_reached(&d, name);
        let top = d
            .controller
            .outline
            .iter()
            .map(|p| p[1])
            .fold(f64::NEG_INFINITY, f64::max);
        assert!(
            top <= ratio * d.target().unwrap().length_mm + 1e-6,
            "{name}: {top}"
        );
    }
}

#[test]
fn the_true_size_prior_is_a_name_away_and_unchanged() {
    let dir = temp_dir("true-size-name");
    let o = heft_default_model(&[
        "design",
        "--target-size",
        "300x160",
        "--outline",
        "paper-frame",
        "--model",
        "true-size",
        "--out",
        dir.to_str().unwrap(),
    ]);
    let (stdout, stderr) = text(&o);
    assert!(o.status.success(), "{stderr}");
    assert!(stdout.contains("dynamic-touch-prior [power]"), "{stdout}");
    assert!(!stdout.contains("± 117.5"), "{stdout}");
    let d = Design::load(&dir.join("design.json")).unwrap();
    assert_eq!(d.result.predicted_uncertainty_mm, None);
    assert_eq!(d.request.model.source, "embedded");
}

#[test]
fn heft_model_table3_prints_the_simulated_table_beside_the_papers() {
    let o = heft_default_model(&["model", "table3", "--participants", "300"]);
    let (stdout, stderr) = text(&o);
    assert!(o.status.success(), "{stderr}");
    assert!(
        stdout.contains("the designed controller is the most picked of every row: yes"),
        "{stdout}"
    );
    assert!(stdout.contains("S1 640x180"), "{stdout}");
    let bad = heft_default_model(&["model", "table3", "--participants", "0"]);
    assert_eq!(bad.status.code(), Some(2), "{}", text(&bad).1);
    assert!(text(&bad).1.contains("--participants"), "{}", text(&bad).1);
    let list = heft_default_model(&["model", "list"]);
    assert!(
        text(&list).0.starts_with("paper-consistent"),
        "{}",
        text(&list).0
    );
}

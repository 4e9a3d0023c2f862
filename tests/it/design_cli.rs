//! End-to-end tests of `heft design`: outputs, reachability, error paths.

#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::cast_possible_truncation
)] // tests fail loudly

use crate::common;
use common::*;
use heft::document::Design;

/// The design's answer to what it would take to reach its target.
fn what_it_would_take(d: &Design) -> heft::document::run::WhatItTakesRecord {
    let r = d.result.reachable.as_ref().expect("a reachability record");
    r.what_it_would_take
        .clone()
        .expect("an unreachable target's answer")
}

#[test]
fn readme_example_is_reachable_and_writes_both_files() {
    let (d, stdout, out) = design(
        &["--target-size", "300x160", "--outline", "paper-frame"],
        "readme",
    );
    assert!(d.is_reachable(), "{stdout}");
    assert!((d.result.predicted.length_mm - 300.0).abs() <= 1.0);
    assert!((d.result.predicted.width_mm - 160.0).abs() <= 1.0);
    assert!(d.mass_properties.mass_g <= 150.0);
    for word in [
        "target",
        "predicted",
        "mass",
        "balls",
        "carvings",
        "reachable",
        "PRIOR",
        "E_L",
    ] {
        assert!(stdout.contains(word), "report lacks {word}: {stdout}");
    }
    let svg = std::fs::read_to_string(out.join("preview.svg")).unwrap();
    let doc = roxmltree::Document::parse(&svg).unwrap();
    let root = doc.root_element();
    assert!(root.attribute("width").unwrap().ends_with("mm"));
    let circles = doc
        .descendants()
        .filter(|n| {
            n.has_tag_name("circle")
                && n.parent_element().and_then(|g| g.attribute("id")) == Some("balls")
        })
        .count();
    assert_eq!(circles, d.cut.balls.len());
    assert!(doc
        .descendants()
        .any(|n| n.attribute("id") == Some("target")));
    assert!(doc
        .descendants()
        .any(|n| n.attribute("id") == Some("predicted")));
    preview_reads_at_a_glance(&doc, &d);
    // No temporary files left behind: the two files and their manifest.
    let mut names: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["design.json", "heft.sha256", "preview.svg"]);
}

#[test]
fn design_geometry_is_consistent_and_symmetric() {
    let (d, _, _) = design(
        &["--target-size", "330x200", "--outline", "paper-sample"],
        "consistent",
    );
    // Mass and static moment recomputed here, independently of heft's
    // Green's-theorem code, from the written cut lists: shoelace sums over the
    // outline, minus each square and disc, plus each ball.
    let ring = &d.controller.outline;
    let (mut area, mut first_y) = (0.0, 0.0);
    for k in 0..ring.len() {
        let (p, q) = (ring[k], ring[(k + 1) % ring.len()]);
        let cross = p[0] * q[1] - q[0] * p[1];
        area += cross / 2.0;
        first_y += (p[1] + q[1]) * cross / 6.0;
    }
    for h in &d.cut.holes {
        area -= h.side_mm * h.side_mm;
        first_y -= h.side_mm * h.side_mm * h.center_mm[1];
    }
    for s in &d.cut.sockets {
        let a = std::f64::consts::PI * s.diameter_mm * s.diameter_mm / 4.0;
        area -= a;
        first_y -= a * s.center_mm[1];
    }
    let m = &d.controller.material;
    let rho_t = m.density_g_per_cm3 * 1e-3 * m.thickness_mm;
    let ball_g = d.controller.weight.mass_g;
    let mass = rho_t * area + ball_g * d.cut.balls.len() as f64;
    let my = rho_t * first_y
        + d.cut
            .balls
            .iter()
            .map(|b| ball_g * b.center_mm[1])
            .sum::<f64>();
    let p = d.mass_properties;
    assert!(
        (mass - p.mass_g).abs() < 1e-9 * p.mass_g,
        "{mass} vs {}",
        p.mass_g
    );
    assert!(
        (my - p.my_g_mm).abs() < 1e-9 * p.my_g_mm.abs(),
        "{my} vs {}",
        p.my_g_mm
    );
    assert!(d.mass_properties.mx_g_mm.abs() < 1e-6 * d.mass_properties.my_g_mm.abs());
    // Mirrored cells share their state.
    for c in &d.controller.cells {
        let mirror = d
            .controller
            .cells
            .iter()
            .find(|o| o.center_mm == [-c.center_mm[0], c.center_mm[1]])
            .expect("mirror cell");
        assert_eq!(mirror.state, c.state);
        assert_eq!(mirror.carve_ratio, c.carve_ratio);
        assert!(c.carve_ratio <= 0.81 + 1e-12);
        if c.state == heft::document::CellState::Carved {
            assert!(
                10.0 * c.carve_ratio.sqrt() >= 2.0 - 1e-9,
                "carving below the minimum feature"
            );
        }
    }
    assert_eq!(d.cut.sockets.len(), d.cut.balls.len());
    assert!(d
        .cut
        .sockets
        .iter()
        .all(|s| (s.diameter_mm - 9.1).abs() < 1e-12));
    // The cost terms after each stage are reported.
    assert!(
        d.result.costs.as_ref().unwrap().placement_continuous.total
            <= d.result.costs.as_ref().unwrap().placement_threshold.total + 1e-9
    );
    assert!(
        d.result.costs.as_ref().unwrap().refined.total
            <= d.result.costs.as_ref().unwrap().carving.total + 1e-9
    );
}

#[test]
fn unreachable_target_still_designs_with_ranges_and_hint() {
    let (d, stdout, _) = design(
        &["--target-size", "900x160", "--outline", "paper-frame"],
        "unreachable",
    );
    assert!(!d.is_reachable());
    assert!(d.result.reachable.as_ref().unwrap().length_mm[1] < 900.0);
    let hint = d.result.reachable.as_ref().unwrap().hint.clone().unwrap();
    assert!(
        hint.contains("neither an outline scaled by 0.5 to 2 nor a mass limit up to 300 g"),
        "{hint}"
    );
    let takes = what_it_would_take(&d);
    assert_eq!((takes.outline_scale, takes.max_mass_g), (None, None));
    assert!(stdout.contains("NO") && stdout.contains("hint"), "{stdout}");
    // The best design pushes the perceived length toward the target.
    assert!(
        d.result.predicted.length_mm > 0.95 * d.result.reachable.as_ref().unwrap().length_mm[1],
        "{} vs {:?}",
        d.result.predicted.length_mm,
        d.result.reachable.as_ref().unwrap().length_mm
    );
}

/// The reachable region is a convex polygon whose axis extremes are the
/// ranges, around the design of a reachable target; the preview draws it.
#[test]
fn reachable_region_is_a_convex_polygon_around_the_design() {
    let (d, _, out) = design(
        &["--target-size", "300x160", "--outline", "paper-frame"],
        "region",
    );
    let r = d.result.reachable.as_ref().unwrap();
    let g = &r.region_mm;
    assert_eq!(g.len(), heft::design::REGION_DIRECTIONS);
    let n = g.len();
    let cross = |o: [f64; 2], a: [f64; 2], b: [f64; 2]| {
        (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    };
    // Counter-clockwise in (length, width) and convex: every turn left.
    for i in 0..n {
        let c = cross(g[i], g[(i + 1) % n], g[(i + 2) % n]);
        assert!(c >= -1e-6, "turn {i}: {c} in {g:?}");
    }
    let lmax = g.iter().map(|p| p[0]).fold(f64::MIN, f64::max);
    let wmin = g.iter().map(|p| p[1]).fold(f64::MAX, f64::min);
    assert!((lmax - r.length_mm[1]).abs() < 1e-9 && (wmin - r.width_mm[0]).abs() < 1e-9);
    let p = [d.result.predicted.length_mm, d.result.predicted.width_mm];
    for i in 0..n {
        assert!(
            cross(g[i], g[(i + 1) % n], p) > 0.0,
            "the design lies outside edge {i}"
        );
    }
    let svg = std::fs::read_to_string(out.join("preview.svg")).unwrap();
    for id in ["reachable-region", "region-target", "region-predicted"] {
        assert!(svg.contains(&format!("id=\"{id}\"")), "{id}");
    }
}

/// What it would take: the mass limit the report gives for an unreachable
/// target reaches it when it is used.
#[test]
fn the_mass_limit_it_would_take_reaches_the_target() {
    let (d, stdout, _) = design(
        &["--target-size", "330x200", "--outline", "paper-frame"],
        "takes",
    );
    assert!(!d.is_reachable(), "{stdout}");
    let takes = what_it_would_take(&d);
    let m = takes.max_mass_g.expect("a mass limit reaches 330 x 200");
    assert!(m > 150.0 && m < 300.0, "{m}");
    assert!(stdout.contains("it would take"), "{stdout}");
    let limit = format!("{m}");
    let (e, stdout, _) = design(
        &[
            "--target-size",
            "330x200",
            "--outline",
            "paper-frame",
            "--max-mass",
            &limit,
        ],
        "takes-followed",
    );
    assert!(e.is_reachable(), "{stdout}");
}

/// heft once called 255 x 220 on the paper frame unreachable ("each within
/// range but not together") while a design within 1 mm exists (found by the
/// exact reference, 148.85 g; heft's own threshold rounding found one).
#[test]
fn regression_255x220_is_reachable() {
    let (d, stdout, _) = design(
        &["--target-size", "255x220", "--outline", "paper-frame"],
        "255x220",
    );
    assert!(d.is_reachable(), "{stdout}");
    assert!(d.mass_properties.mass_g <= 150.0);
}

/// heft once exited 1 with "internal error (a bug in heft): inner carving:
/// start is 150.163 g, over the 150 g limit" for 300 x 160 mm on a
/// 140 x 180 mm frame over the 80 x 30 mm handle: the rounding checked the
/// mass limit with every cell fully carved, but carvings beside balls are
/// capped, so the carving's start was heavier. Both readings of the frame:
/// 180 mm above the handle, and 180 mm from the handle's bottom.
#[test]
fn regression_a_small_frame_keeps_the_mass_limit_without_an_internal_error() {
    for top_mm in [220.0, 140.0] {
        let dir = temp_dir(&format!("frame-140-{top_mm}"));
        let outline = dir.join("frame.json");
        let ring = serde_json::json!([
            [-15.0, -40.0],
            [15.0, -40.0],
            [15.0, 40.0],
            [70.0, 40.0],
            [70.0, top_mm],
            [-70.0, top_mm],
            [-70.0, 40.0],
            [-15.0, 40.0]
        ]);
        std::fs::write(
            &outline,
            serde_json::json!({
                "name": "frame-140",
                "handle": {"width_mm": 30.0, "length_mm": 80.0},
                "outline": ring,
            })
            .to_string(),
        )
        .unwrap();
        let outline_s = outline.display().to_string();
        let (d, stdout, _) = design(
            &["--target-size", "300x160", "--outline", &outline_s],
            &format!("frame-140-{top_mm}-run"),
        );
        assert!(d.mass_properties.mass_g <= 150.0, "{stdout}");
        assert!(!d.cut.balls.is_empty(), "{stdout}");
    }
}

/// A guitar bound reaching 400 mm below the handle: the region's LPs found
/// vertices whose static moment is negative (the mass below the handle),
/// outside the domain of the prior's power law (`M_y > 0`), and the design
/// exited with the model's domain error. The region now stays where the
/// model predicts.
#[test]
fn regression_a_bound_far_below_the_handle_keeps_the_region_in_the_models_domain() {
    let (d, stdout, _) = design(
        &["--template", "guitar", "--bound=-90,90,-400,300"],
        "guitar-below-handle",
    );
    let r = d.result.reachable.as_ref().expect("a reachability record");
    assert!(r.region_mm.len() >= 3, "{stdout}");
    for p in &r.region_mm {
        assert!(p.iter().all(|v| v.is_finite() && *v >= 0.0), "{p:?}");
    }
    assert!(d.mass_properties.mass_g <= 150.0, "{stdout}");
}

/// `--objective lightest` keeps within the tolerance in both length and
/// width and is at most as heavy as the cost's design; the report says so.
#[test]
fn lightest_objective_is_lighter_and_within_the_tolerance() {
    let args = ["--target-size", "300x160", "--outline", "paper-frame"];
    let (cost, _, _) = design(&args, "objective-cost");
    let mut lightest_args = args.to_vec();
    lightest_args.extend_from_slice(&["--objective", "lightest", "--tolerance-mm", "1.5"]);
    let (light, stdout, _) = design(&lightest_args, "objective-lightest");
    let p = light.result.predicted;
    assert!(
        (p.length_mm - 300.0).abs() <= 1.5 && (p.width_mm - 160.0).abs() <= 1.5,
        "{p:?}"
    );
    assert!(
        light.mass_properties.mass_g < cost.mass_properties.mass_g - 0.5,
        "{} g against the cost's {} g",
        light.mass_properties.mass_g,
        cost.mass_properties.mass_g
    );
    assert!(stdout.contains("the lightest within 1.5 mm"), "{stdout}");
    assert_eq!(
        light.request.options.objective,
        heft::document::run::ObjectiveRecord::Lightest { tolerance_mm: 1.5 }
    );
    design_fails(
        &[
            "--target-size",
            "300x160",
            "--objective",
            "lightest",
            "--tolerance-mm",
            "0",
        ],
        "--tolerance-mm",
        "objective-bad-tolerance",
    );
}

#[test]
fn mass_limit_is_a_constraint() {
    let (d, _, _) = design(
        &["--target-size", "357x246", "--max-mass", "90"],
        "mass-limit",
    );
    assert!(
        d.mass_properties.mass_g <= 90.0 + 1e-6,
        "{}",
        d.mass_properties.mass_g
    );
    assert!(
        d.result.reachable.as_ref().unwrap().length_mm[1] < 357.0,
        "a lower limit shrinks the range"
    );
}

#[test]
fn svg_outline_file_gives_the_same_design_as_the_template() {
    let svg = fixture("outlines/paper-frame.svg");
    let (a, _, _) = design(
        &[
            "--target-size",
            "280x180",
            "--outline",
            &svg,
            "--handle-size",
            "30x80",
        ],
        "svg",
    );
    let (b, _, _) = design(
        &["--target-size", "280x180", "--outline", "paper-frame"],
        "svg-template",
    );
    assert_eq!(a.controller.cells.len(), b.controller.cells.len());
    assert!(a.mass_properties.max_rel_diff(&b.mass_properties) < 1e-9);
}

#[test]
fn threshold_rounding_is_selectable_and_reported() {
    let (d, _, _) = design(
        &["--target-size", "300x160", "--rounding", "threshold"],
        "threshold",
    );
    assert_eq!(
        d.result.costs.as_ref().unwrap().placement_rounding,
        heft::document::run::RoundingRecord::Threshold
    );
    assert!(
        d.result
            .costs
            .as_ref()
            .unwrap()
            .placement_local_search
            .total
            <= d.result.costs.as_ref().unwrap().placement_threshold.total + 1e-9
    );
}

#[test]
fn negative_size_is_an_error() {
    design_fails(&["--target-size", "-300x160"], "--target-size", "neg");
    design_fails(&["--target-size", "300x0"], "--target-size", "zero");
    design_fails(&["--target-size", "300by160"], "LxW", "garbled");
}

#[test]
fn handle_that_does_not_fit_is_an_error() {
    design_fails(
        &[
            "--target-size",
            "300x160",
            "--outline",
            &fixture("outlines/too-small-handle.json"),
        ],
        "does not fit",
        "handle",
    );
    design_fails(
        &["--target-size", "300x160", "--handle-size", "300x80"],
        "does not fit",
        "handle-flag",
    );
}

#[test]
fn unknown_material_and_weight_are_errors() {
    design_fails(
        &["--target-size", "300x160", "--material", "balsa-2"],
        "unknown material 'balsa-2'",
        "material",
    );
    design_fails(
        &["--target-size", "300x160", "--weight", "gold-9"],
        "unknown weight 'gold-9'",
        "weight",
    );
    design_fails(
        &["--target-size", "300x160", "--outline", "paper-triangle"],
        "paper-frame",
        "outline-name",
    );
}

#[test]
fn unreadable_or_malformed_files_are_errors() {
    let dir = temp_dir("files");
    let missing = dir.join("missing.json").display().to_string();
    design_fails(
        &["--target-size", "300x160", "--model", &missing],
        "missing.json",
        "model-missing",
    );
    let bad = dir.join("bad.json");
    std::fs::write(&bad, "{ \"format\": \"heft-perception-model\", ").unwrap();
    design_fails(
        &[
            "--target-size",
            "300x160",
            "--model",
            &bad.display().to_string(),
        ],
        "line",
        "model-bad",
    );
    let wrong = dir.join("wrong.json");
    let mut m: serde_json::Value =
        serde_json::from_str(heft::perception::prior::EMBEDDED_PRIOR_JSON).unwrap();
    m["family"] = "cubic".into();
    std::fs::write(&wrong, m.to_string()).unwrap();
    design_fails(
        &[
            "--target-size",
            "300x160",
            "--model",
            &wrong.display().to_string(),
        ],
        "family 'cubic'",
        "model-family",
    );
    design_fails(
        &[
            "--target-size",
            "300x160",
            "--outline",
            &fixture("outlines/broken.json"),
        ],
        "broken.json",
        "outline-broken",
    );
    let mats = dir.join("m.toml");
    std::fs::write(
        &mats,
        "[[material]]\nname = \"x\"\nthickness_mm = 0\ndensity_g_per_cm3 = 1\n",
    )
    .unwrap();
    design_fails(
        &[
            "--target-size",
            "300x160",
            "--materials",
            &mats.display().to_string(),
        ],
        "thickness_mm",
        "materials",
    );
}

#[test]
fn impossible_mass_limit_is_an_error() {
    design_fails(
        &["--target-size", "300x160", "--max-mass", "20"],
        "over the mass limit of 20 g",
        "too-light",
    );
    design_fails(
        &["--target-size", "300x160", "--max-mass", "-5"],
        "--max-mass",
        "negative-mass",
    );
    design_fails(
        &["--target-size", "300x160", "--w-shape", "0"],
        "--w-shape",
        "w-shape",
    );
}

#[test]
fn model_command_prints_the_prior() {
    let o = heft(&["model", "default"]);
    assert!(o.status.success());
    let (stdout, _) = text(&o);
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(v["is_prior"], true);
    assert_eq!(v["name"], "dynamic-touch-paper-consistent");
    let o = heft(&["model", "derive-paper-prior"]);
    let (derived, _) = text(&o);
    assert_eq!(derived, stdout);
    let o = heft(&["model", "show", "true-size"]);
    let (shown, _) = text(&o);
    let o = heft(&["model", "derive-prior"]);
    let (derived, _) = text(&o);
    assert_eq!(derived, shown);
    let o = heft(&["model", "show", "cubic"]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn deformation_flags_and_bounds_are_checked() {
    let g = ["--template", "guitar", "--bound", "-110,110,-400,420"];
    let with = |extra: &[&'static str]| -> Vec<&str> {
        let mut v: Vec<&str> = g.to_vec();
        v.extend_from_slice(extra);
        v
    };
    design_fails(&with(&["--cage-points", "1"]), "--cage-points", "cage-1");
    design_fails(
        &with(&["--cage-points", "100000"]),
        "--cage-points",
        "cage-big",
    );
    design_fails(&with(&["--ramp", "0"]), "--ramp", "ramp-0");
    design_fails(&with(&["--ramp", "nan"]), "--ramp", "ramp-nan");
    // The guitar's head reaches y = -380 mm: 10 mm beyond the handle's far
    // end cannot hold it, and the error says what would.
    design_fails(
        &["--template", "guitar", "--bound", "-110,110,-60,420"],
        "a y_min of -380.0 keeps it as it is",
        "head-cut",
    );
}

#[test]
fn a_bound_that_cuts_into_the_far_end_squeezes_it_with_a_warning() {
    let dir = temp_dir("far-end");
    let out = dir.join("out");
    let o = heft(&[
        "design",
        "--template",
        "guitar",
        "--bound",
        "-110,110,-300,420",
        "--cage-points",
        "16",
        "--out",
        &out.display().to_string(),
    ]);
    let (stdout, stderr) = text(&o);
    assert!(o.status.success(), "{stdout}{stderr}");
    assert!(
        stderr.contains("warning: the part beyond the handle's far end (down to y = -380.0 mm)"),
        "{stderr}"
    );
    let d = Design::load(&out.join("design.json")).unwrap();
    let src = d.request.target_source.as_ref().unwrap();
    assert!(
        src.warnings
            .iter()
            .any(|w| w.contains("squeezed toward the handle")),
        "{:?}",
        src.warnings
    );
    let def = src.deformation.as_ref().unwrap();
    assert_eq!(def["kept_beyond_far_end"], false);
    // About as many as asked: mirror pairs, two picks on one vertex merged.
    let n = def["cage_points"].as_u64().unwrap();
    assert!((10..=16).contains(&n), "{n} cage points");
    let b = heft::geometry::polygon::bbox(&d.controller.outline).unwrap();
    assert!(
        b[1] >= -300.01 && b[3] <= 420.01 && b[0] >= -110.01,
        "{b:?}"
    );
}

/// The README's example output, every line but the `...` elisions, as the
/// binary prints it today (in order).
#[test]
fn readme_example_output_is_what_heft_prints() {
    let readme =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md")).unwrap();
    let start = readme
        .find("The first prints a report")
        .expect("the README shows the example's output");
    let block = &readme[start..];
    let open = block.find("```\n").unwrap() + 4;
    let close = open + block[open..].find("```").unwrap();
    let shown: Vec<&str> = block[open..close]
        .lines()
        .filter(|l| l.trim() != "...")
        .collect();
    let dir = temp_dir("readme-output");
    let o = heft_default_model(&[
        "design",
        "--target-size",
        "640x180",
        "--outline",
        "paper-frame",
        "--out",
        dir.join("out").to_str().unwrap(),
    ]);
    let (stdout, stderr) = text(&o);
    assert!(o.status.success(), "{stderr}");
    let printed = stdout.replace(&format!("{}/", dir.display()), "");
    let mut lines = printed.lines();
    for want in shown {
        assert!(
            lines.any(|l| l == want),
            "the README shows\n  {want}\nwhich heft no longer prints (in this order):\n{printed}"
        );
    }
}

/// The preview's size boxes run from the handle centre to the length they
/// are labelled with, the target under the prediction and wider, with a
/// legend and a 50 mm scale bar.
fn preview_reads_at_a_glance(doc: &roxmltree::Document, d: &Design) {
    let by_id = |id: &str| {
        doc.descendants()
            .find(|n| n.attribute("id") == Some(id))
            .unwrap_or_else(|| panic!("preview lacks #{id}"))
    };
    let num = |n: roxmltree::Node, a: &str| n.attribute(a).unwrap().parse::<f64>().unwrap();
    let t = d.target().unwrap();
    for (id, length, width) in [
        ("target", t.length_mm, t.width_mm),
        (
            "predicted",
            d.result.predicted.length_mm,
            d.result.predicted.width_mm,
        ),
    ] {
        let r = by_id(id);
        // SVG y is -y: the box's bottom edge sits at the handle centre, y = 0.
        assert!((num(r, "height") - length).abs() < 1e-6, "{id} height");
        assert!(
            (num(r, "y") + length).abs() < 1e-6,
            "{id} from the handle centre"
        );
        assert!((num(r, "width") - width).abs() < 1e-6, "{id} width");
    }
    let label = by_id("target-label").text().unwrap().to_string();
    assert!(
        label.contains(&format!("{:.0} x {:.0}", t.length_mm, t.width_mm)),
        "{label}"
    );
    assert!(by_id("predicted-label")
        .text()
        .unwrap()
        .trim()
        .starts_with("predicted"));
    assert!(num(by_id("target"), "stroke-width") > num(by_id("predicted"), "stroke-width"));
    let legend: Vec<&str> = by_id("legend")
        .descendants()
        .filter_map(|n| n.text())
        .collect();
    for item in [
        "plate",
        "carved square",
        "ball",
        "target size",
        "predicted size",
    ] {
        assert!(
            legend.iter().any(|t| t.contains(item)),
            "legend lacks {item}: {legend:?}"
        );
    }
    assert!(
        legend.iter().any(|t| t.trim().starts_with("50 mm")),
        "{legend:?}"
    );
    by_id("scale-bar");
}

/// `--stress-map` draws every triangle of the analysis in preview.svg,
/// coloured by its stress over the allowed one; without it there is none.
#[test]
fn the_stress_map_draws_the_analysed_plate() {
    let (d, _, out) = design(
        &[
            "--target-size",
            "300x160",
            "--outline",
            "paper-frame",
            "--stress-map",
            "--min-safety",
            "20",
        ],
        "stress-map",
    );
    let s = d.result.structure.clone().expect("an analysed plate");
    let svg = std::fs::read_to_string(out.join("preview.svg")).unwrap();
    let doc = roxmltree::Document::parse(&svg).unwrap();
    let map = doc
        .descendants()
        .find(|n| n.attribute("id") == Some("stress-map"))
        .expect("a stress map");
    let steps: Vec<_> = map.children().filter(|n| n.is_element()).collect();
    let triangles: usize = steps
        .iter()
        .map(|p| p.attribute("d").unwrap().matches('M').count())
        .sum();
    assert_eq!(triangles, s.mesh_triangles);
    // At a required safety of 20 the allowed stress is 1.5 MPa: the plate
    // near the handle is over it, drawn full red.
    assert!(steps
        .iter()
        .any(|p| p.attribute("data-share") == Some("1.00")));
    let (_, _, plain) = design(
        &["--target-size", "300x160", "--outline", "paper-frame"],
        "no-stress-map",
    );
    let svg = std::fs::read_to_string(plain.join("preview.svg")).unwrap();
    assert!(!svg.contains("stress-map"));
}

/// A user's material without mechanics designs and exports; its plate is
/// not analysed and the structural checks say why. Mechanics out of range
/// are refused, naming the field.
#[test]
fn a_material_without_mechanics_is_not_analysed_and_bad_mechanics_are_refused() {
    let dir = temp_dir("no-mechanics");
    let mats = dir.join("m.toml");
    std::fs::write(
        &mats,
        "[[material]]\nname = \"oak-5\"\nthickness_mm = 5\ndensity_g_per_cm3 = 0.7\n",
    )
    .unwrap();
    let m = mats.display().to_string();
    let (d, stdout, out) = design(
        &[
            "--target-size",
            "300x160",
            "--outline",
            "paper-frame",
            "--material",
            "oak-5",
            "--materials",
            &m,
        ],
        "no-mechanics-design",
    );
    assert!(d.result.structure.is_none() && d.result.strengthening.is_none());
    assert!(!stdout.contains("structure  safety"), "{stdout}");
    let o = heft(&["check", out.join("design.json").to_str().unwrap()]);
    let (table, _) = text(&o);
    assert_eq!(o.status.code(), Some(0), "{table}");
    assert!(table.contains("strength       skip"), "{table}");
    assert!(table.contains("oak-5 has no mechanics"), "{table}");
    let bad = dir.join("bad.toml");
    std::fs::write(
        &bad,
        "[[material]]\nname = \"oak-5\"\nthickness_mm = 5\ndensity_g_per_cm3 = 0.7\n\
         [material.mechanics]\nyoungs_modulus_mpa = 9000\nbending_strength_mpa = 60\npoisson_ratio = 0.7\n",
    )
    .unwrap();
    design_fails(
        &[
            "--target-size",
            "300x160",
            "--material",
            "oak-5",
            "--materials",
            &bad.display().to_string(),
        ],
        "mechanics.poisson_ratio",
        "bad-mechanics",
    );
}

#[test]
fn every_built_in_template_designs_in_the_default_largest_size() {
    // `heft serve`'s default bound for a template is this largest size.
    let dir = temp_dir("templates-default-bound");
    let names = std::fs::read_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/templates/targets"))
        .unwrap()
        .map(|e| {
            e.unwrap()
                .path()
                .file_stem()
                .unwrap()
                .to_string_lossy()
                .to_string()
        })
        .collect::<Vec<_>>();
    assert!(names.len() >= 8, "{names:?}");
    for name in &names {
        let out = dir.join(name);
        // The asymmetric ones are designed as they are.
        let symmetry = if ["axe", "hammer"].contains(&name.as_str()) {
            "none"
        } else {
            "mirror"
        };
        let o = heft(&[
            "design",
            "--template",
            name,
            "--max-size",
            "120x300",
            "--model",
            "true-size",
            "--symmetry",
            symmetry,
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{name}: {}", text(&o).1);
    }
    // The guitar reaches 330 mm below its handle and 575 mm above it: the
    // bound holds the handle and shares the rest in that proportion.
    let d: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("guitar/design.json")).unwrap())
            .unwrap();
    let b: Vec<f64> = d["request"]["target_source"]["bound_mm"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    let below = 200.0 * 330.0 / 905.0;
    assert!(
        (b[2] + 50.0 + below).abs() < 1e-6 && (b[3] - b[2] - 300.0).abs() < 1e-6,
        "{b:?}"
    );
}

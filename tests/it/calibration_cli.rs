//! End-to-end calibration: `heft kit --simulate`, `heft fit`, a fitted
//! model in `heft design`, `heft plot`, and the errors of bad data.

#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::cast_possible_truncation
)] // tests fail loudly

use crate::common;
use common::*;

fn kit(name: &str) -> std::path::PathBuf {
    let dir = temp_dir(name).join("kit");
    let o = heft(&[
        "kit",
        "--out",
        &dir.display().to_string(),
        "--simulate",
        "6",
        "--candidates",
        "300",
        "--formats",
        "dxf",
    ]);
    assert!(o.status.success(), "{:?}", text(&o));
    dir
}

#[test]
fn kit_writes_controllers_responses_and_protocol() {
    let dir = kit("kit");
    let controllers = std::fs::read_to_string(dir.join("controllers.csv")).unwrap();
    assert_eq!(controllers.lines().count(), 17, "{controllers}");
    assert!(controllers.starts_with("id,length_mm,width_mm,balls,mass_g,ix_g_mm2,iy_g_mm2,my_g_mm"));
    let responses = std::fs::read_to_string(dir.join("responses.csv")).unwrap();
    assert_eq!(responses.lines().count(), 1 + 6 * 16 * 4);
    assert!(responses.lines().skip(1).all(|l| l.contains("synthetic")));
    let readme = std::fs::read_to_string(dir.join("README.md")).unwrap();
    assert!(
        readme.contains("SYNTHETIC")
            && readme.contains("30 s")
            && readme.contains("reference controller")
    );
    for id in ["C01", "C16"] {
        assert!(
            dir.join(id).join("design.json").exists()
                && dir.join(id).join("controller.dxf").exists()
        );
        let d = heft::document::Design::load(&dir.join(id).join("design.json")).unwrap();
        assert!(d.result.costs.is_none() && d.mass_properties.mass_g <= 124.0);
    }
    // Without --simulate, the sheet is empty but for its header.
    let empty = temp_dir("kit-empty").join("kit");
    let o = heft(&[
        "kit",
        "--out",
        &empty.display().to_string(),
        "--candidates",
        "200",
        "--formats",
        "none",
        "--count",
        "4",
    ]);
    assert!(o.status.success(), "{:?}", text(&o));
    assert_eq!(
        std::fs::read_to_string(empty.join("responses.csv"))
            .unwrap()
            .lines()
            .count(),
        1
    );
}

#[test]
fn fitted_model_loads_into_design_and_changes_it() {
    let dir = kit("fit-design");
    let model = dir.join("linear.json");
    let o = heft(&[
        "fit",
        &dir.join("responses.csv").display().to_string(),
        "--family",
        "linear",
        "--out",
        &model.display().to_string(),
    ]);
    let (stdout, stderr) = text(&o);
    assert!(o.status.success(), "{stdout}{stderr}");
    assert!(stdout.contains("SYNTHETIC"), "{stdout}");
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&model).unwrap()).unwrap();
    assert_eq!(m["family"], "linear");
    assert_eq!(m["is_prior"], false);
    assert_eq!(m["provenance"]["synthetic"], true);
    assert_eq!(m["provenance"]["trials"], 6 * 16 * 4);
    assert_eq!(m["provenance"]["controllers"], 16);
    assert_eq!(m["provenance"]["data_sha256"].as_str().unwrap().len(), 64);
    assert!(
        m["provenance"]["cross_validation"]["loo_rmse_length_mm"]
            .as_f64()
            .unwrap()
            > 0.0
    );

    let run = |extra: &[&str], name: &str| {
        let out = temp_dir(name).join("out");
        let mut args = vec!["design", "--target-size", "280x180", "--out"];
        let s = out.display().to_string();
        args.push(&s);
        args.extend_from_slice(extra);
        let o = heft(&args);
        assert!(o.status.success(), "{:?}", text(&o));
        heft::document::Design::load(&out.join("design.json")).unwrap()
    };
    let m_s = model.display().to_string();
    let fitted = run(&["--model", &m_s], "fitted");
    let prior = run(&[], "prior");
    assert_eq!(fitted.request.model.family, "linear");
    assert_eq!(fitted.request.model.source, m_s);
    assert!(!fitted.request.model.is_prior && prior.request.model.is_prior);
    let states = |d: &heft::document::Design| {
        d.controller
            .cells
            .iter()
            .map(|c| (c.state, c.carve_ratio.to_bits()))
            .collect::<Vec<_>>()
    };
    assert_ne!(
        states(&fitted),
        states(&prior),
        "the fitted model changed nothing"
    );
}

#[test]
fn compare_prints_table_and_json() {
    let dir = kit("compare");
    let r = dir.join("responses.csv").display().to_string();
    let o = heft(&["fit", &r, "--compare"]);
    let (stdout, _) = text(&o);
    assert!(o.status.success());
    for w in [
        "linear",
        "quadratic",
        "power",
        "gpr",
        "RMSE in L [mm]",
        "MAE in W [mm]",
    ] {
        assert!(stdout.contains(w), "{stdout}");
    }
    let o = heft(&["fit", &r, "--compare", "--json"]);
    let v: serde_json::Value = serde_json::from_str(&text(&o).0).unwrap();
    let fams = v["families"].as_array().unwrap();
    assert_eq!(fams.len(), 4);
    for f in fams {
        for k in [
            "family",
            "loo_rmse_length_mm",
            "loo_rmse_width_mm",
            "loo_mae_length_mm",
            "loo_mae_width_mm",
        ] {
            assert!(!f[k].is_null(), "{k} missing in {f}");
        }
    }
}

#[test]
fn plot_writes_an_svg_with_the_controllers() {
    let dir = kit("plot");
    let model = dir.join("gpr.json");
    let o = heft(&[
        "fit",
        &dir.join("responses.csv").display().to_string(),
        "--family",
        "gpr",
        "--out",
        &model.display().to_string(),
    ]);
    assert!(o.status.success(), "{:?}", text(&o));
    let svg = dir.join("model.svg");
    let o = heft(&[
        "plot",
        &model.display().to_string(),
        "--out",
        &svg.display().to_string(),
        "--controllers",
        &dir.join("controllers.csv").display().to_string(),
        "--x",
        "ix",
        "--y",
        "my",
    ]);
    assert!(o.status.success(), "{:?}", text(&o));
    let doc = std::fs::read_to_string(&svg).unwrap();
    let tree = roxmltree::Document::parse(&doc).unwrap();
    assert_eq!(
        tree.descendants()
            .filter(|n| n.has_tag_name("circle"))
            .count(),
        2 * 16
    );
    assert!(doc.contains("perceived length") && doc.contains("perceived width"));
}

#[test]
fn bad_data_is_a_user_error() {
    let dir = temp_dir("bad-data");
    let write = |name: &str, text: &str| {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p.display().to_string()
    };
    let ctrl = write(
        "controllers.csv",
        "id,ix_g_mm2,iy_g_mm2,my_g_mm\nC1,3e6,4e5,1e4\nC2,4e6,3e5,2e4\n",
    );
    let _ = ctrl;
    for (body, needle) in [
        (
            "participant,controller,length_mm\nP1,C1,300\n",
            "missing column 'width_mm'",
        ),
        (
            "participant,controller,length_mm,width_mm\nP1,C1,3oo,150\n",
            "line 2, column length_mm",
        ),
        (
            "participant,controller,length_mm,width_mm\nP1,C7,300,150\n",
            "controller 'C7'",
        ),
        (
            "participant,controller,length_mm,width_mm\nP1,C1,300,150\nP1,C2,320,140\n",
            "needs at least 4 controllers",
        ),
    ] {
        let r = write("responses.csv", body);
        let o = heft(&["fit", &r, "--family", "linear"]);
        let (_, stderr) = text(&o);
        assert_eq!(o.status.code(), Some(2), "{stderr}");
        assert!(stderr.contains(needle), "{stderr} lacks {needle}");
    }
    let r = write(
        "responses.csv",
        "participant,controller,length_mm,width_mm\nP1,C1,300,150\n",
    );
    let o = heft(&["fit", &r, "--family", "cubic"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o).1.contains("unknown family 'cubic'"));
}

#[test]
fn regression_a_model_fitted_to_synthetic_data_says_so_everywhere() {
    let dir = kit("synthetic-basis");
    let model = dir.join("model.json");
    let o = heft(&[
        "fit",
        dir.join("responses.csv").to_str().unwrap(),
        "--family",
        "linear",
        "--out",
        model.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{:?}", text(&o));
    let out = dir.join("design");
    let o = heft(&[
        "design",
        "--target-size",
        "300x160",
        "--outline",
        "paper-frame",
        "--model",
        model.to_str().unwrap(),
        "--formats",
        "pdf",
        "--out",
        out.to_str().unwrap(),
    ]);
    let (stdout, stderr) = text(&o);
    assert!(o.status.success(), "{stdout}{stderr}");
    assert!(
        stdout.contains("fitted to SYNTHETIC data"),
        "report: {stdout}"
    );
    let preview = std::fs::read_to_string(out.join("preview.svg")).unwrap();
    assert!(preview.contains("SYNTHETIC"), "preview");
    // The sheet's labels come from the design's.
    let d = heft::document::Design::load(&out.join("design.json")).unwrap();
    let labels = d.labels().join("\n");
    assert!(
        labels.contains("fitted to SYNTHETIC data") && !labels.contains("fitted to measurements"),
        "{labels}"
    );
}

/// A quadratic fitted to a 16-controller kit was refused by `heft design`
/// ("the model predicts -1.0034e5 × -5.2690e4 mm"): the load check
/// evaluated it at reference plates far outside its data. Now each family's
/// fit designs, and a target that needs the model outside its data says so.
#[test]
fn regression_a_model_fitted_by_each_family_designs() {
    let root = temp_dir("every-family");
    let dir = root.join("kit");
    let o = heft(&[
        "kit",
        "--out",
        dir.to_str().unwrap(),
        "--simulate",
        "4",
        "--seed",
        "1",
        "--formats",
        "none",
    ]);
    assert!(o.status.success(), "{}", text(&o).1);
    let responses = dir.join("responses.csv");
    for family in ["linear", "quadratic", "power", "gpr"] {
        let model = root.join(format!("{family}.json"));
        let o = heft(&[
            "fit",
            responses.to_str().unwrap(),
            "--family",
            family,
            "--out",
            model.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{family}: {}", text(&o).1);
        let out = root.join(format!("d-{family}"));
        let o = heft(&[
            "design",
            "--target-size",
            "300x160",
            "--model",
            model.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{family}: {}", text(&o).1);
    }
    let o = heft(&[
        "design",
        "--target-size",
        "600x300",
        "--model",
        root.join("quadratic.json").to_str().unwrap(),
        "--out",
        root.join("far").to_str().unwrap(),
    ]);
    let (_, err) = text(&o);
    assert!(o.status.success(), "{err}");
    assert!(
        err.contains("outside the data model") && err.contains("extrapolation"),
        "{err}"
    );
}

/// An asymmetric kit, simulated under a truth that feels every centre of
/// mass 25 % farther out than the offset prior, fitted: the offset's scale
/// comes back within 5 % (20 participants: their log bias of σ 0.08 alone
/// leaves about 1.8 % of error in a mean).
#[test]
fn a_fitted_offset_recovers_the_simulated_truth() {
    use heft::perception::offset::{fit_prior, ComRatio};
    use heft::perception::offset_fit::{fit_to, PRIOR_SCALE};
    use heft::perception::synthetic::{simulate, OffsetTruth, SyntheticOptions};
    let cat = heft::material::Catalog::builtin();
    let (m, w) = (
        cat.material("mdf-5.5").unwrap(),
        cat.weight("lead-9").unwrap(),
    );
    let model = heft::perception::Model::default_model();
    let options = heft::kit::KitOptions {
        asymmetric: true,
        candidates: 400,
        ..Default::default()
    };
    let kit = heft::kit::make_kit(&options, m, w, &model).unwrap();
    assert_eq!(kit.len(), 24);
    let off: Vec<bool> = kit
        .iter()
        .map(|c| !c.design.request.options.grid.symmetry.is_mirror())
        .collect();
    assert_eq!(off.iter().filter(|&&o| o).count(), 8);
    for (c, &o) in kit.iter().zip(&off) {
        let x = c.design.mass_properties.mx_g_mm / c.design.mass_properties.mass_g;
        assert!(if o { x > 0.5 } else { x.abs() < 1e-9 }, "{}: {x}", c.id);
    }
    let prior = fit_prior().unwrap().0;
    let truth = ComRatio {
        distance: prior.distance.scaled(1.25),
    };
    let features: Vec<(String, [f64; 3])> = kit
        .iter()
        .map(|c| (c.id.clone(), c.design.mass_properties.features()))
        .collect();
    let mx: Vec<f64> = kit
        .iter()
        .zip(&off)
        .map(|(c, &o)| {
            if o {
                c.design.mass_properties.mx_g_mm
            } else {
                0.0
            }
        })
        .collect();
    let so = SyntheticOptions {
        participants: 20,
        ..Default::default()
    };
    let offsets = OffsetTruth {
        mx_g_mm: &mx,
        model: &truth,
    };
    let rows = simulate(&features, model.eval.as_ref(), Some(offsets), &so).unwrap();
    let dir = temp_dir("offset-recovery");
    let mut csv = Vec::new();
    heft::perception::synthetic::write_csv(&rows, &so, "scaled offset", &mut csv).unwrap();
    let responses = dir.join("responses.csv");
    std::fs::write(&responses, csv).unwrap();
    let mut controllers = String::from("id,ix_g_mm2,iy_g_mm2,my_g_mm,mx_g_mm\n");
    for ((id, f), x) in features.iter().zip(&mx) {
        controllers.push_str(&format!("{id},{:e},{:e},{:e},{x:e}\n", f[0], f[1], f[2]));
    }
    std::fs::write(dir.join("controllers.csv"), controllers).unwrap();
    let d = heft::perception::data::load_responses(&responses, None).unwrap();
    let fitted = fit_to(&d, PRIOR_SCALE)
        .unwrap()
        .expect("an offset output")
        .file;
    let k = fitted.provenance["scale_of_prior"].as_f64().unwrap();
    assert!((k / 1.25 - 1.0).abs() < 0.05, "scale {k}");
    assert_eq!(fitted.provenance["controllers_off_axis"], 8);
    let loo = fitted.provenance["loo_rmse_offset_mm"].as_f64().unwrap();
    assert!(loo < 5.0, "{loo}");
    // Each family's own distance law: its felt offsets of the kit's
    // off-axis controllers against the truth's. The truth is a power law:
    // the power fit (and gpr's, which is one) recovers it within 5 %, the
    // quadratic falls back to the prior's scale (8 controllers off the
    // axis, 10 terms), and cross-validation tells the misspecified linear
    // law from the power law.
    let off_axis: Vec<heft::mass::MassProperties> = kit
        .iter()
        .zip(&off)
        .filter(|(_, &o)| o)
        .map(|(c, _)| c.design.mass_properties)
        .collect();
    let mut loo = std::collections::BTreeMap::new();
    for (family, method) in [
        ("linear", "linear"),
        ("power", "power"),
        ("gpr", "power"),
        ("quadratic", PRIOR_SCALE),
    ] {
        let fit = fit_to(&d, family).unwrap().unwrap();
        assert_eq!(fit.method, method, "{family}");
        assert_eq!(
            fit.fallback.is_some(),
            method == PRIOR_SCALE,
            "{family}: {:?}",
            fit.fallback
        );
        let model = ComRatio::from_file(&fit.file).unwrap();
        let worst = off_axis
            .iter()
            .map(|p| {
                let a = model.predict(p).unwrap().offset_mm;
                (a / truth.predict(p).unwrap().offset_mm - 1.0).abs()
            })
            .fold(0.0f64, f64::max);
        if family != "linear" {
            assert!(worst < 0.05, "{family}: worst relative error {worst}");
            assert!(fit.loo_rmse_offset_mm < 5.0, "{family}: {fit:?}");
        }
        loo.insert(family, fit.loo_rmse_offset_mm);
    }
    assert!(loo["linear"] > 1.5 * loo["power"], "{loo:?}");
}

/// `heft kit --asymmetric --simulate`, `heft fit`, and a design with the
/// fitted model: the whole calibration loop of the offset.
#[test]
fn an_asymmetric_kit_fits_a_model_that_designs_asymmetric_targets() {
    let dir = temp_dir("kit-asymmetric").join("kit");
    let d = dir.display().to_string();
    let o = heft(&[
        "kit",
        "--out",
        &d,
        "--asymmetric",
        "--simulate",
        "6",
        "--candidates",
        "300",
        "--formats",
        "none",
    ]);
    assert!(o.status.success(), "{:?}", text(&o));
    let controllers = std::fs::read_to_string(dir.join("controllers.csv")).unwrap();
    assert!(controllers.lines().next().unwrap().ends_with(",mx_g_mm"));
    assert_eq!(controllers.lines().count(), 25);
    let responses = std::fs::read_to_string(dir.join("responses.csv")).unwrap();
    assert!(responses.starts_with(
        "participant,controller,start,repetition,length_mm,width_mm,offset_mm,source"
    ));
    let model = dir.join("fitted.json");
    let o = heft(&[
        "fit",
        dir.join("responses.csv").to_str().unwrap(),
        "--out",
        model.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{:?}", text(&o));
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&model).unwrap()).unwrap();
    let k = m["offset"]["provenance"]["scale_of_prior"]
        .as_f64()
        .unwrap();
    // The truth of `--simulate` is the default model, whose offset is the prior.
    assert!((k - 1.0).abs() < 0.1, "scale {k}");
    let with_model = [
        &crate::asymmetric::SIDE[..],
        &["--model", model.to_str().unwrap()],
    ]
    .concat();
    let (design, _, _) = design(&with_model, "kit-asymmetric-design");
    assert!(design.result.predicted_offset_mm.is_some());
    // A sheet whose offsets have no M_x to go with them is refused.
    let bad = dir.join("bad.csv");
    std::fs::write(
        &bad,
        "participant,controller,length_mm,width_mm,offset_mm,ix_g_mm2,iy_g_mm2,my_g_mm\nS1,C1,200,100,5,1e6,1e5,1e4\n",
    )
    .unwrap();
    let o = heft(&["fit", bad.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o).1.contains("no mx_g_mm column"), "{:?}", text(&o));
}

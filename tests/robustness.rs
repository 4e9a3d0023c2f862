//! Inputs from outside: heft accepts its own designs and real-world models
//! (every unit, every format, handles a hair off their geometry) and answers
//! user mistakes with exit 2 and a message naming what to change. Each
//! `regression_*` test is a case that once failed.

#![allow(clippy::unwrap_used, clippy::expect_used)] // tests fail loudly

mod common;
use common::meshes::*;
use common::*;
use std::path::Path;

/// The controller outline's bounding box in a written design.json.
fn outline_bbox(dir: &Path) -> [f64; 4] {
    let d: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("design.json")).unwrap()).unwrap();
    let ring = d["controller"]["outline"].as_array().unwrap();
    let mut b = [f64::MAX, f64::MAX, f64::MIN, f64::MIN];
    for p in ring {
        let (x, y) = (p[0].as_f64().unwrap(), p[1].as_f64().unwrap());
        b = [b[0].min(x), b[1].min(y), b[2].max(x), b[3].max(y)];
    }
    b
}

fn assert_inside(b: [f64; 4], bound: [f64; 4], what: &str) {
    assert!(
        b[0] >= bound[0] && b[2] <= bound[1] && b[1] >= bound[2] && b[3] <= bound[3],
        "{what}: outline {b:?} leaves the bound {bound:?}"
    );
}

#[test]
fn regression_readme_sword_example_passes_its_own_checks() {
    let dir = temp_dir("readme-sword");
    let out = dir.join("o");
    let o = heft(&[
        "design",
        "--template",
        "sword",
        "--bound",
        "-60,60,-50,330",
        "--formats",
        "all",
        "--out",
        out.to_str().unwrap(),
    ]);
    let (stdout, stderr) = text(&o);
    assert_eq!(o.status.code(), Some(0), "{stdout}{stderr}");
    assert!(stdout.contains("0 failed"), "{stdout}");
    assert_inside(outline_bbox(&out), [-60.0, 60.0, -50.0, 330.0], "sword");
}

#[test]
fn regression_racket_in_max_size_keeps_the_mass_limit() {
    let dir = temp_dir("racket-mass");
    let out = dir.join("o");
    let o = heft(&[
        "design",
        "--template",
        "racket",
        "--max-size",
        "200x300",
        "--formats",
        "all",
        "--out",
        out.to_str().unwrap(),
    ]);
    let (stdout, stderr) = text(&o);
    assert_eq!(o.status.code(), Some(0), "{stdout}{stderr}");
    let d: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("design.json")).unwrap()).unwrap();
    let m = d["mass_properties"]["mass_g"].as_f64().unwrap();
    assert!(m <= 150.0, "mass {m} g over the 150 g limit");
}

/// Designs the template sword from a model file and returns the outline's
/// bounding box.
fn design_model(dir: &Path, file: &str, extra: &[&str]) -> [f64; 4] {
    let out = dir.join(format!("out-{}", file.replace('.', "-")));
    let model = dir.join(file);
    let mut args = vec![
        "design",
        "--target",
        model.to_str().unwrap(),
        "--handle-node",
        "Grip",
        "--bound",
        "-60,60,-50,330",
        "--formats",
        "dxf",
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let o = heft(&args);
    let (stdout, stderr) = text(&o);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{file} {extra:?}: {stdout}{stderr}"
    );
    outline_bbox(&out)
}

#[test]
fn regression_sword_model_in_metres_and_glb_designs_like_millimetres() {
    let dir = temp_dir("sword-units");
    let s = template_sword();
    std::fs::write(dir.join("mm.obj"), obj(&s, 1.0)).unwrap();
    std::fs::write(dir.join("m.obj"), obj(&s, 1000.0)).unwrap();
    std::fs::write(dir.join("s.glb"), glb(&s)).unwrap();
    let mm = design_model(&dir, "mm.obj", &[]);
    assert_inside(mm, [-60.0, 60.0, -50.0, 330.0], "mm");
    for (file, extra) in [("m.obj", &["--units", "m"][..]), ("s.glb", &[][..])] {
        let b = design_model(&dir, file, extra);
        assert_inside(b, [-60.0, 60.0, -50.0, 330.0], file);
        assert!(
            (0..4).all(|k| (b[k] - mm[k]).abs() < 0.01),
            "{file}: {b:?} vs millimetres {mm:?}"
        );
    }
}

#[test]
fn regression_a_grip_a_hair_outside_the_handle_deforms() {
    let dir = temp_dir("sword-hair");
    std::fs::write(dir.join("mm.obj"), obj(&template_sword(), 1.0)).unwrap();
    for size in [
        "29.9999993x100",
        "29.99x100",
        "30x99.99",
        "29.9x100.0000015",
    ] {
        let b = design_model(&dir, "mm.obj", &["--handle-size", size]);
        assert_inside(b, [-60.0, 60.0, -50.0, 330.0], size);
    }
}

#[test]
fn a_bound_too_tight_for_the_shape_is_a_user_answer_naming_the_dimension() {
    let dir = temp_dir("too-tight");
    let o = heft(&[
        "design",
        "--template",
        "guitar",
        "--bound",
        "-110,110,-55,420",
        "--out",
        dir.join("o").to_str().unwrap(),
    ]);
    let (_, stderr) = text(&o);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("--bound") && stderr.contains("along, beyond the handle's far end"),
        "{stderr}"
    );
    assert!(
        !dir.join("o").exists(),
        "nothing is written for a refused bound"
    );
}

//! Inputs from outside: heft accepts its own designs and real-world models
//! (every unit, every format, handles a hair off their geometry) and answers
//! user mistakes with exit 2 and a message naming what to change. Each
//! `regression_*` test is a case that once failed.

#![allow(clippy::unwrap_used, clippy::expect_used)] // tests fail loudly

use crate::common;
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

/// The template sword with a second box glued to the grip's side (its face
/// at x = 15 shared, so each of that face's edges joins four triangles), as
/// one binary STL: one part holding two touching bodies.
fn sword_with_a_touching_body() -> Vec<u8> {
    let mut s = template_sword();
    let (v, t) = cuboid([15.0, -50.0, -12.5], [45.0, 50.0, 12.5]);
    s.parts.push(("Side".into(), v, t));
    stl_binary(&s)
}

/// The template sword's OBJ with the grip's first face line written twice.
fn sword_with_a_duplicate_face() -> String {
    let text = obj(&template_sword(), 1.0);
    let first = text
        .lines()
        .find(|l| l.starts_with("f "))
        .unwrap()
        .to_string();
    text.replacen(&format!("{first}\n"), &format!("{first}\n{first}\n"), 1)
}

#[test]
fn regression_touching_bodies_and_a_duplicate_face_are_accepted_with_a_warning() {
    let dir = temp_dir("soup");
    std::fs::write(dir.join("touching.stl"), sword_with_a_touching_body()).unwrap();
    std::fs::write(dir.join("duplicate.obj"), sword_with_a_duplicate_face()).unwrap();
    for (name, handle) in [
        (
            "touching.stl",
            &[
                "--handle",
                "0,0,0:0,1,0",
                "--normal",
                "0,0,1",
                "--handle-size",
                "30x100",
            ][..],
        ),
        ("duplicate.obj", &["--handle-node", "Grip"][..]),
    ] {
        let out = dir.join(format!("out-{name}"));
        let model = dir.join(name);
        let mut args = vec![
            "design",
            "--target",
            model.to_str().unwrap(),
            "--bound",
            "-60,60,-50,330",
            "--out",
            out.to_str().unwrap(),
        ];
        args.extend_from_slice(handle);
        let o = heft(&args);
        let (stdout, stderr) = text(&o);
        assert_eq!(o.status.code(), Some(0), "{name}: {stdout}{stderr}");
        if name == "duplicate.obj" {
            assert!(
                stderr.contains("ignored 0 degenerate and 1 duplicate"),
                "{name}: {stderr}"
            );
        }
        assert_inside(outline_bbox(&out), [-60.0, 60.0, -50.0, 330.0], name);
    }
}

/// An edit of a glTF's JSON, given the model's folder.
type Edit = Box<dyn Fn(&mut serde_json::Value, &Path)>;

/// A glTF of the template sword with its buffer in `sword.bin` beside it,
/// edited by `edit`, designed; returns the exit code and stderr.
fn hostile_gltf(name: &str, edit: impl Fn(&mut serde_json::Value, &Path)) -> (i32, String) {
    let dir = temp_dir(&format!("gltf-{name}"));
    let (mut json, bin) = gltf_parts(&template_sword());
    std::fs::write(dir.join("sword.bin"), &bin).unwrap();
    json["buffers"][0]["uri"] = "sword.bin".into();
    edit(&mut json, &dir);
    let model = dir.join("m.gltf");
    std::fs::write(&model, json.to_string()).unwrap();
    let o = heft(&[
        "design",
        "--target",
        model.to_str().unwrap(),
        "--handle-node",
        "Grip",
        "--bound",
        "-60,60,-50,330",
        "--out",
        dir.join("o").to_str().unwrap(),
    ]);
    let (_, stderr) = text(&o);
    (o.status.code().unwrap_or(-1), stderr)
}

#[test]
fn regression_gltf_buffers_are_read_only_inside_the_models_folder() {
    // The untouched file designs.
    assert_eq!(hostile_gltf("ok", |_, _| {}).0, 0);
    let cases: Vec<(&str, Edit, &str)> = vec![
        (
            "dotdot",
            Box::new(|j, _| j["buffers"][0]["uri"] = "../../etc/shadow".into()),
            "leaves the model's folder",
        ),
        (
            "encoded",
            Box::new(|j, _| j["buffers"][0]["uri"] = "%2e%2e/%2e%2e/etc/passwd".into()),
            "leaves the model's folder",
        ),
        (
            "absolute",
            Box::new(|j, _| j["buffers"][0]["uri"] = "/etc/passwd".into()),
            "absolute path",
        ),
        (
            "device",
            Box::new(|j, _| j["buffers"][0]["uri"] = "/dev/zero".into()),
            "absolute path",
        ),
        (
            "scheme",
            Box::new(|j, _| j["buffers"][0]["uri"] = "file:///etc/passwd".into()),
            "scheme",
        ),
        (
            "link",
            Box::new(|j, dir| {
                std::os::unix::fs::symlink("/dev/zero", dir.join("zero.bin")).unwrap();
                j["buffers"][0]["uri"] = "zero.bin".into();
            }),
            "outside the model's folder",
        ),
        (
            "short",
            Box::new(|j, _| {
                let n = j["buffers"][0]["byteLength"].as_u64().unwrap();
                j["buffers"][0]["byteLength"] = (n + 1000).into();
            }),
            "declared",
        ),
    ];
    for (name, edit, needle) in cases {
        let (code, stderr) = hostile_gltf(name, edit);
        assert_eq!(code, 2, "{name}: {stderr}");
        assert!(stderr.contains(needle), "{name}: {stderr}");
        assert!(!stderr.contains("panicked"), "{name}: {stderr}");
    }
}

#[test]
fn regression_gltf_node_cycles_and_bad_accessors_are_refused_without_panic() {
    let cases: Vec<(&str, Edit, &str)> = vec![
        (
            "self",
            Box::new(|j, _| j["nodes"][0]["children"] = serde_json::json!([0])),
            "cycle",
        ),
        (
            "doubling",
            Box::new(|j, _| {
                // 40 mesh-less nodes, each holding the next twice: 2^40 instances.
                let first = j["nodes"].as_array().unwrap().len();
                for k in 0..40 {
                    let children = if k < 39 {
                        serde_json::json!([first + k + 1, first + k + 1])
                    } else {
                        serde_json::json!([])
                    };
                    j["nodes"]
                        .as_array_mut()
                        .unwrap()
                        .push(serde_json::json!({"children": children}));
                }
                j["scenes"][0]["nodes"]
                    .as_array_mut()
                    .unwrap()
                    .push(first.into());
            }),
            "more than 100000 nodes",
        ),
        (
            "float indices",
            Box::new(|j, _| j["accessors"][1]["componentType"] = 5126.into()),
            "not unsigned integers",
        ),
        (
            "stride 4",
            Box::new(|j, _| j["bufferViews"][0]["byteStride"] = 4.into()),
            "byteStride 4",
        ),
        (
            "past the view",
            Box::new(|j, _| j["accessors"][0]["count"] = 100000.into()),
            "run past",
        ),
    ];
    for (name, edit, needle) in cases {
        let (code, stderr) = hostile_gltf(name, edit);
        assert_eq!(code, 2, "{name}: {stderr}");
        assert!(stderr.contains(needle), "{name}: {stderr}");
        assert!(!stderr.contains("panicked"), "{name}: {stderr}");
    }
}

#[test]
fn regression_bad_export_flags_are_refused_before_anything_is_written() {
    let dir = temp_dir("flags-first");
    for (name, flag, value, needle) in [
        ("kerf", "--kerf", "NaN", "--kerf"),
        ("bed", "--bed", "ax1", "--bed"),
        ("negative-kerf", "--kerf", "-1", "--kerf"),
        ("negative-bed", "--bed", "-1x400", "--bed"),
    ] {
        let out = dir.join(name);
        let o = heft(&[
            "design",
            "--template",
            "sword",
            "--bound",
            "-60,60,-50,330",
            "--formats",
            "dxf",
            flag,
            value,
            "--out",
            out.to_str().unwrap(),
        ]);
        let (stdout, stderr) = text(&o);
        assert_eq!(o.status.code(), Some(2), "{name}: {stdout}{stderr}");
        assert!(stderr.contains(needle), "{name}: {stderr}");
        assert!(!out.exists(), "{name}: something was written");
    }
}

#[test]
fn regression_negative_values_name_their_flag() {
    for (args, needle) in [
        (
            &[
                "design",
                "--template",
                "sword",
                "--bound",
                "-60,60,-50,330",
                "--ramp",
                "-1",
                "--out",
                "x",
            ][..],
            "--ramp",
        ),
        (
            &[
                "design",
                "--target-size",
                "300x160",
                "--outline",
                "paper-frame",
                "--max-mass",
                "-5",
                "--out",
                "x",
            ][..],
            "--max-mass",
        ),
        (&["kit", "--count", "-3", "--out", "x"][..], "--count"),
    ] {
        let o = heft(args);
        let (_, stderr) = text(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains(needle), "{args:?}: {stderr}");
        assert!(
            !stderr.contains("unexpected argument"),
            "{args:?}: {stderr}"
        );
    }
}

#[test]
fn regression_failed_checks_write_nothing_and_have_their_own_exit_code() {
    let dir = temp_dir("checks-fail");
    let out = dir.join("o");
    let o = heft(&[
        "design",
        "--template",
        "sword",
        "--bound",
        "-60,60,-50,330",
        "--formats",
        "all",
        "--bed",
        "100x100",
        "--out",
        out.to_str().unwrap(),
    ]);
    let (stdout, stderr) = text(&o);
    assert_eq!(o.status.code(), Some(3), "{stdout}{stderr}");
    assert!(stdout.contains("export refused"), "{stdout}");
    assert!(
        !out.exists(),
        "a partial set was left: {:?}",
        std::fs::read_dir(&out).map(|d| d.count())
    );
}

#[test]
fn regression_two_runs_into_one_folder_leave_one_runs_files() {
    let dir = temp_dir("two-runs");
    let out = dir.join("o");
    let spawn = |template: &str, bound: &str| {
        std::process::Command::new(env!("CARGO_BIN_EXE_heft"))
            .args([
                "design",
                "--template",
                template,
                "--bound",
                bound,
                "--formats",
                "dxf,svg",
                // The racket's neck is under the default safety (a
                // warning); this test is of the folder, not the checks.
                "--force",
                "--out",
                out.to_str().unwrap(),
            ])
            .output()
            .unwrap()
    };
    for _ in 0..3 {
        let (a, b) = std::thread::scope(|s| {
            let a = s.spawn(|| spawn("sword", "-60,60,-50,330"));
            let b = s.spawn(|| spawn("racket", "-100,100,-70,300"));
            (a.join().unwrap(), b.join().unwrap())
        });
        assert_eq!(a.status.code(), Some(0), "{:?}", text(&a));
        assert_eq!(b.status.code(), Some(0), "{:?}", text(&b));
        // The folder's DXF is the one its design.json exports to.
        let again = dir.join("again");
        let o = heft(&[
            "export",
            out.join("design.json").to_str().unwrap(),
            "--formats",
            "dxf",
            "--force",
            "--out",
            again.to_str().unwrap(),
        ]);
        assert_eq!(o.status.code(), Some(0), "{:?}", text(&o));
        assert_eq!(
            std::fs::read(out.join("controller.dxf")).unwrap(),
            std::fs::read(again.join("controller.dxf")).unwrap(),
            "the folder mixes two runs"
        );
        let stray: Vec<_> = std::fs::read_dir(&out)
            .unwrap()
            .filter_map(|e| e.ok())
            .filter(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
            .collect();
        assert!(stray.is_empty(), "temporary files left: {stray:?}");
    }
}

#[test]
fn regression_a_solve_with_nothing_to_move_round_trips() {
    let dir = temp_dir("null-decrease");
    let out = dir.join("o");
    let o = heft(&[
        "design",
        "--target-size",
        "300x160",
        "--outline",
        "paper-frame",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{:?}", text(&o));
    let p = out.join("design.json");
    let mut d: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&p).unwrap()).unwrap();
    // What heft writes when a stage has no free variable.
    d["result"]["solver"]["carving"]["last_predicted_decrease"] = serde_json::Value::Null;
    std::fs::write(&p, serde_json::to_string_pretty(&d).unwrap()).unwrap();
    // Edited by hand, it is no longer the set heft wrote: without the
    // manifest, only the design is checked.
    std::fs::remove_file(out.join("heft.sha256")).unwrap();
    let o = heft(&["check", p.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{:?}", text(&o));
}

#[test]
fn regression_unphysical_inputs_are_user_errors_naming_file_and_field() {
    let dir = temp_dir("unphysical");
    // A model whose intercept overflows every prediction.
    let mut m: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/templates/models/true-size-prior.json"
        ))
        .unwrap(),
    )
    .unwrap();
    m["parameters"]["length"]["ln_intercept"] = 1e300.into();
    let model = dir.join("model.json");
    std::fs::write(&model, m.to_string()).unwrap();
    let materials = dir.join("m.toml");
    std::fs::write(
        &materials,
        "[[material]]\nname = \"thin\"\nthickness_mm = 1e-300\ndensity_g_per_cm3 = 0.75\n",
    )
    .unwrap();
    let out = dir.join("o");
    let base = [
        "design",
        "--target-size",
        "300x160",
        "--outline",
        "paper-frame",
        "--out",
        out.to_str().unwrap(),
    ];
    for (extra, needles) in [
        (
            vec!["--model", model.to_str().unwrap()],
            ["model.json", "parameters"],
        ),
        (
            vec![
                "--materials",
                materials.to_str().unwrap(),
                "--material",
                "thin",
            ],
            ["m.toml", "thickness_mm = 1e-300"],
        ),
    ] {
        let mut args = base.to_vec();
        args.extend(extra);
        let o = heft(&args);
        let (_, stderr) = text(&o);
        assert_eq!(o.status.code(), Some(2), "{stderr}");
        for n in needles {
            assert!(stderr.contains(n), "{n}: {stderr}");
        }
        assert!(
            !stderr.contains("solver failed") && !stderr.contains("internal"),
            "{stderr}"
        );
    }
    // Responses with an absurd length, a negative static moment for the power family.
    let csv = dir.join("responses.csv");
    std::fs::write(&csv, "participant,controller,length_mm,width_mm,ix_g_mm2,iy_g_mm2,my_g_mm\nP1,A,1e308,150,3e6,4e5,1e4\n").unwrap();
    let o = heft(&[
        "fit",
        csv.to_str().unwrap(),
        "--family",
        "power",
        "--out",
        dir.join("f.json").to_str().unwrap(),
    ]);
    let (_, stderr) = text(&o);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("responses.csv: line 2"), "{stderr}");
}

#[test]
fn regression_compare_on_one_controller_is_an_error() {
    let dir = temp_dir("compare-one");
    let csv = dir.join("responses.csv");
    let mut text_csv =
        String::from("participant,controller,length_mm,width_mm,ix_g_mm2,iy_g_mm2,my_g_mm\n");
    for p in 1..=5 {
        text_csv += &format!("P{p},A,{},150,3e6,4e5,1e4\n", 290 + p);
    }
    std::fs::write(&csv, text_csv).unwrap();
    let o = heft(&["fit", csv.to_str().unwrap(), "--compare"]);
    let (stdout, stderr) = text(&o);
    assert_eq!(o.status.code(), Some(2), "{stdout}{stderr}");
    assert!(
        stderr.contains("--compare") && stderr.contains("1 controller"),
        "{stderr}"
    );
}

#[test]
fn regression_balls_whose_web_rules_keep_too_much_material_are_dropped() {
    // A 140 × 180 mm frame over a 30 × 80 mm handle: the placement's balls,
    // with the material the web rules keep beside them, were 150.163 g at
    // best, and inner carving failed as "a bug in heft".
    let dir = temp_dir("web-mass");
    let outline = dir.join("frame.json");
    std::fs::write(
        &outline,
        r#"{"name":"frame140x180","handle":{"width_mm":30,"length_mm":80},"outline":[[-15,-40],[15,-40],[15,40],[70,40],[70,220],[-70,220],[-70,40],[-15,40]]}"#,
    )
    .unwrap();
    let out = dir.join("o");
    let o = heft(&[
        "design",
        "--target-size",
        "300x160",
        "--outline",
        outline.to_str().unwrap(),
        "--formats",
        "dxf",
        "--out",
        out.to_str().unwrap(),
    ]);
    let (stdout, stderr) = text(&o);
    assert_eq!(o.status.code(), Some(0), "{stdout}{stderr}");
    assert!(stdout.contains("0 failed"), "{stdout}");
}

#[test]
fn regression_overlapping_cells_are_refused_on_load() {
    let dir = temp_dir("overlap");
    let out = dir.join("o");
    let o = heft(&[
        "design",
        "--target-size",
        "300x160",
        "--outline",
        "paper-frame",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{:?}", text(&o));
    let p = out.join("design.json");
    let mut d: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&p).unwrap()).unwrap();
    let c0 = d["controller"]["cells"][0]["center_mm"].clone();
    d["controller"]["cells"][1]["center_mm"] = c0;
    std::fs::write(&p, d.to_string()).unwrap();
    let o = heft(&["check", p.to_str().unwrap()]);
    let (_, stderr) = text(&o);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("controller.cells[1].center_mm") && stderr.contains("overlaps cell 0"),
        "{stderr}"
    );
}

#[test]
fn regression_an_impossible_kit_mass_is_refused_at_once() {
    let dir = temp_dir("kit-mass");
    let o = heft(&[
        "kit",
        "--max-mass",
        "0.001",
        "--out",
        dir.join("k").to_str().unwrap(),
    ]);
    let (_, stderr) = text(&o);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("lightest kit plate") && stderr.contains("raise the mass limit"),
        "{stderr}"
    );
}

/// The files of a design folder are one set: `heft.sha256` lists them (and
/// coreutils' `sha256sum` agrees), an export into the folder adds its files
/// to it, and `heft check` fails on a file another run left (exit 3,
/// naming it) and warns when the manifest is gone.
#[test]
fn a_design_folder_is_one_whole_set_and_heft_check_tells_a_mixed_one() {
    let (_, report, out) = design(
        &[
            "--target-size",
            "300x160",
            "--outline",
            "paper-frame",
            "--formats",
            "dxf,svg",
        ],
        "set-whole",
    );
    assert!(
        !report.contains("heft.sha256"),
        "the manifest is not listed: {report}"
    );
    let sha256sum = || {
        std::process::Command::new("sha256sum")
            .args(["--check", "--strict", "--quiet", "heft.sha256"])
            .current_dir(&out)
            .status()
            .unwrap()
            .success()
    };
    let names = || -> Vec<String> {
        std::fs::read_to_string(out.join("heft.sha256"))
            .unwrap()
            .lines()
            .map(|l| l.split_once("  ").unwrap().1.to_owned())
            .collect()
    };
    assert!(sha256sum());
    assert_eq!(
        names(),
        [
            "controller.dxf",
            "controller.svg",
            "design.json",
            "preview.svg"
        ]
    );
    let design_json = out.join("design.json");
    let check = || heft(&["check", design_json.to_str().unwrap()]);
    let o = check();
    let (stdout, stderr) = text(&o);
    assert!(o.status.success(), "{stdout}{stderr}");
    assert!(
        stdout.contains("12 checks, 12 passed, 0 failed"),
        "{stdout}"
    );
    assert!(
        stdout
            .lines()
            .any(|l| l.starts_with("files") && l.contains(" ok ")),
        "{stdout}"
    );
    // An export into the folder: the manifest keeps the design's entries.
    let o = heft(&[
        "export",
        design_json.to_str().unwrap(),
        "--formats",
        "pdf",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{:?}", text(&o));
    assert!(sha256sum());
    assert_eq!(names().len(), 5);
    // Another run's file beside the others: a mixed set, named.
    std::fs::write(out.join("controller.svg"), "<svg/>").unwrap();
    let o = check();
    let (stdout, _) = text(&o);
    assert_eq!(o.status.code(), Some(3), "{stdout}");
    assert!(
        stdout.contains("controller.svg: not the file its set wrote"),
        "{stdout}"
    );
    // A new design into the folder (without exports) starts a new
    // manifest: the old run's exports beside it are of no set it lists.
    let o = heft(&[
        "design",
        "--target-size",
        "300x160",
        "--outline",
        "paper-frame",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{:?}", text(&o));
    assert_eq!(names(), ["design.json", "preview.svg"]);
    let o = check();
    let (stdout, _) = text(&o);
    assert_eq!(o.status.code(), Some(3), "{stdout}");
    assert!(
        stdout.contains("controller.dxf: beside the design but of no set heft.sha256 lists"),
        "{stdout}"
    );
    // No manifest: a warning that the set cannot be told whole.
    std::fs::remove_file(out.join("heft.sha256")).unwrap();
    let o = check();
    let (stdout, _) = text(&o);
    assert!(o.status.success(), "{stdout}");
    assert!(stdout.contains("warning: no heft.sha256 in"), "{stdout}");
    assert!(stdout.contains("11 checks, 11 passed"), "{stdout}");
}

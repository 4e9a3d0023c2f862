//! Targets from 3D models in every supported format, the handle frame, the
//! projected outline, the whole pipeline from a .glb, and bad files.

#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::cast_possible_truncation
)] // tests fail loudly

mod common;
use common::meshes::*;
use common::*;
use heft::import::from_model::{target_from_model, HandleSpec};
use heft::import::mesh::{Model3, ModelUnits};

fn write(dir: &std::path::Path, name: &str, bytes: &[u8]) -> std::path::PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, bytes).unwrap();
    p
}

/// Expected projected outline of the symmetric sword.
const AREA: f64 = 30.0 * 100.0 + 160.0 * 16.0 + 50.0 * 600.0;

fn check_sword(t: &heft::import::from_model::ModelTarget, what: &str) {
    let b = t.outline.bbox();
    assert!((b[3] - 666.0).abs() < 0.01, "{what}: length {b:?}");
    assert!(
        (b[2] - b[0] - 160.0).abs() < 0.01 && (b[1] + 50.0).abs() < 0.01,
        "{what}: {b:?}"
    );
    let area = heft::geometry::AreaMoments::of_ring(&t.outline.ring).area_mm2;
    assert!((area - AREA).abs() < 1.0, "{what}: area {area} vs {AREA}");
    assert!((t.size.length_mm - 666.0).abs() < 0.01 && (t.size.width_mm - 160.0).abs() < 0.01);
    assert!(t.warnings.is_empty(), "{what}: {:?}", t.warnings);
}

#[test]
fn handle_frame_and_outline_from_every_format() {
    let dir = temp_dir("formats");
    let s = sword(false);
    let named = HandleSpec::Named("Grip".into());
    // OBJ in cm, named handle.
    let p = write(&dir, "sword.obj", obj(&s, 10.0).as_bytes());
    let m = Model3::load(&p, Some(ModelUnits::Cm)).unwrap();
    let t = target_from_model(&m, &named, 10.0, None, "obj").unwrap();
    check_sword(&t, "obj");
    assert!(
        (t.outline.handle.width_mm - 30.0).abs() < 1e-6
            && (t.outline.handle.length_mm - 100.0).abs() < 1e-6,
        "{:?}",
        t.outline.handle
    );
    // The frame: y along model +X (toward the blade), z along model ±Y, origin at the grip's centre.
    let f = t.frame;
    assert!((f.axes[1][0] - 1.0).abs() < 1e-9, "y axis {:?}", f.axes[1]);
    assert!(f.axes[2][1].abs() > 1.0 - 1e-9, "z axis {:?}", f.axes[2]);
    let o = to_model([0.0, 0.0, 0.0]);
    assert!(
        (0..3).all(|k| (f.origin[k] - o[k]).abs() < 1e-6),
        "origin {:?} vs {o:?}",
        f.origin
    );
    // STL binary and ASCII: explicit handle in model coordinates.
    let explicit = HandleSpec::Explicit {
        point: to_model([0.0, 0.0, 0.0]),
        axis: [1.0, 0.0, 0.0],
        normal: [0.0, 1.0, 0.0],
    };
    for (name, bytes) in [
        ("b.stl", stl_binary(&s)),
        ("a.stl", stl_ascii(&s).into_bytes()),
    ] {
        let p = write(&dir, name, &bytes);
        let m = Model3::load(&p, None).unwrap();
        let t = target_from_model(
            &m,
            &explicit,
            1.0,
            Some(heft::outline::Handle {
                width_mm: 30.0,
                length_mm: 100.0,
            }),
            name,
        )
        .unwrap();
        check_sword(&t, name);
    }
    // glTF (metres) with a data URI, and GLB: named node.
    for (name, bytes) in [
        ("s.gltf", gltf_embedded(&s).into_bytes()),
        ("s.glb", glb(&s)),
    ] {
        let p = write(&dir, name, &bytes);
        let m = Model3::load(&p, None).unwrap();
        assert!(
            m.part_names().contains(&"Grip".to_string()),
            "{:?}",
            m.part_names()
        );
        let t = target_from_model(&m, &named, 1000.0, None, name).unwrap();
        check_sword(&t, name);
    }
}

#[test]
fn asymmetric_object_warns_with_the_offset() {
    let dir = temp_dir("axe");
    let p = write(&dir, "axe.obj", obj(&sword(true), 1.0).as_bytes());
    let m = Model3::load(&p, None).unwrap();
    let t = target_from_model(&m, &HandleSpec::Named("Grip".into()), 1.0, None, "axe").unwrap();
    assert_eq!(t.warnings.len(), 1);
    assert!(t.warnings[0].contains("asymmetric"), "{}", t.warnings[0]);
    assert!(t.asymmetry_mm.abs() > 10.0, "{}", t.asymmetry_mm);
    // The outline is symmetrized: as wide on both sides.
    let b = t.outline.bbox();
    assert!((b[0] + b[2]).abs() < 1e-6, "{b:?}");
}

#[test]
fn whole_pipeline_from_a_glb() {
    let dir = temp_dir("glb-pipeline");
    let p = write(&dir, "sword.glb", &glb(&sword(false)));
    let out = dir.join("out");
    let o = heft(&[
        "design",
        "--target",
        &p.display().to_string(),
        "--handle-node",
        "Grip",
        "--bound",
        "-60,60,-50,330",
        "--out",
        &out.display().to_string(),
    ]);
    let (stdout, stderr) = text(&o);
    assert!(o.status.success(), "{stdout}{stderr}");
    let d = heft::document::Design::load(&out.join("design.json")).unwrap();
    assert!(
        (d.target().unwrap().length_mm - 666.0).abs() < 0.01
            && (d.target().unwrap().width_mm - 160.0).abs() < 0.01
    );
    let src = d.request.target_source.as_ref().unwrap();
    assert_eq!(src.kind, "model");
    assert_eq!(src.bound_mm, Some([-60.0, 60.0, -50.0, 330.0]));
    assert_eq!(src.deformation.as_ref().unwrap()["method"], "bbw");
    let b = heft::geometry::polygon::bbox(&d.controller.outline).unwrap();
    assert!(
        b[0] >= -60.01 && b[2] <= 60.01 && b[1] >= -50.01 && b[3] <= 330.01,
        "outline {b:?} outside the bound"
    );
    // The handle from the grip's geometry (f32 in the file).
    assert!(
        (d.controller.handle.width_mm - 30.0).abs() < 1e-4
            && (d.controller.handle.length_mm - 100.0).abs() < 1e-4,
        "{:?}",
        d.controller.handle
    );
    // The bound is checked at export.
    let o = heft(&["check", &out.join("design.json").display().to_string()]);
    assert!(text(&o).0.contains("bound"), "{:?}", text(&o));
}

#[test]
fn racket_obj_with_explicit_handle_and_max_size() {
    let dir = temp_dir("racket");
    let p = write(&dir, "racket.obj", obj(&sword(false), 1.0).as_bytes());
    let point = to_model([0.0, 0.0, 0.0]);
    let h = format!("{},{},{}:1,0,0", point[0], point[1], point[2]);
    let out = dir.join("out");
    let o = heft(&[
        "design",
        "--target",
        &p.display().to_string(),
        "--handle",
        &h,
        "--normal",
        "0,1,0",
        "--max-size",
        "200x260",
        "--out",
        &out.display().to_string(),
    ]);
    assert!(o.status.success(), "{:?}", text(&o));
    let d = heft::document::Design::load(&out.join("design.json")).unwrap();
    let b = heft::geometry::polygon::bbox(&d.controller.outline).unwrap();
    assert!(b[3] - b[1] <= 260.01 && b[2] - b[0] <= 200.01, "{b:?}");
}

#[test]
fn bad_model_files_are_clear_errors() {
    let dir = temp_dir("bad-models");
    let mut truncated = stl_binary(&sword(false));
    truncated.truncate(300);
    let mut huge = vec![0u8; 84];
    huge[80..84].copy_from_slice(&u32::MAX.to_le_bytes());
    let flat = "o Grip\nv 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\nf 1 1 2\n";
    let cases: Vec<(&str, Vec<u8>, &[&str], &str)> = vec![
        (
            "t.stl",
            truncated,
            &["--handle", "0,0,0:1,0,0", "--normal", "0,1,0"],
            "claims",
        ),
        (
            "h.stl",
            huge,
            &["--handle", "0,0,0:1,0,0", "--normal", "0,1,0"],
            "claims 4294967295 triangles",
        ),
        (
            "e.obj",
            b"# nothing\n".to_vec(),
            &["--handle-node", "Grip"],
            "no triangles",
        ),
        (
            "g.obj",
            b"v 1 2\nf 1 2 3 4 5\n".to_vec(),
            &["--handle-node", "Grip"],
            "e.obj",
        ),
        (
            "n.obj",
            flat.as_bytes().to_vec(),
            &["--handle", "0,0,0:1,0,0", "--normal", "0,0,1"],
            "no usable triangles (2 degenerate",
        ),
        (
            "m.obj",
            obj(&sword(false), 1.0).into_bytes(),
            &["--handle-node", "Hilt"],
            "no part named 'Hilt'",
        ),
        (
            "x.ply",
            b"ply\n".to_vec(),
            &["--handle-node", "Grip"],
            "unknown model format",
        ),
        (
            "bad.glb",
            b"glTF\x02\x00\x00\x00garbage".to_vec(),
            &["--handle-node", "Grip"],
            "not a valid glTF",
        ),
    ];
    for (name, bytes, flags, needle) in cases {
        let p = write(&dir, name, &bytes);
        let out = dir.join(format!("out-{name}"));
        let ps = p.display().to_string();
        let os = out.display().to_string();
        let mut args = vec![
            "design",
            "--target",
            ps.as_str(),
            "--bound",
            "-60,60,-60,330",
            "--out",
            os.as_str(),
        ];
        args.extend_from_slice(flags);
        let o = heft(&args);
        let (_, stderr) = text(&o);
        assert_eq!(o.status.code(), Some(2), "{name}: {stderr}");
        let needle = if name == "g.obj" { "g.obj" } else { needle };
        assert!(
            stderr.contains(needle),
            "{name}: '{stderr}' lacks '{needle}'"
        );
        assert!(!stderr.contains("panicked"));
        assert!(!out.exists());
    }
    // The missing-part error lists the names there are.
    let p = dir.join("m.obj");
    let o = heft(&[
        "design",
        "--target",
        &p.display().to_string(),
        "--handle-node",
        "Hilt",
        "--bound",
        "-60,60,-60,330",
        "--out",
        &dir.join("o").display().to_string(),
    ]);
    let (_, stderr) = text(&o);
    assert!(
        stderr.contains("Grip") && stderr.contains("Blade") && stderr.contains("Guard"),
        "{stderr}"
    );
}

#[test]
fn dense_model_script_and_the_deformation_bench() {
    // scripts/dense-model.py writes the model the closing note's import +
    // deformation timing uses; here a small one, through `heft bench-deform`.
    let dir = temp_dir("dense");
    let p = dir.join("dense.obj");
    let root = env!("CARGO_MANIFEST_DIR");
    let o = std::process::Command::new("python3")
        .arg(format!("{root}/scripts/dense-model.py"))
        .arg(&p)
        .arg("3000")
        .output()
        .expect("python3 runs");
    assert!(o.status.success(), "{:?}", text(&o));
    let m = Model3::load(&p, None).unwrap();
    let triangles = m.triangles.len();
    assert!((2500..=4500).contains(&triangles), "{triangles} triangles");
    let t = target_from_model(&m, &HandleSpec::Named("Grip".into()), 1.0, None, "obj").unwrap();
    check_sword(&t, "dense obj");
    let o = heft(&[
        "bench-deform",
        "--target",
        &p.display().to_string(),
        "--handle-node",
        "Grip",
        "--bound",
        "-60,60,-50,330",
        "--runs",
        "1",
    ]);
    let (stdout, stderr) = text(&o);
    assert!(o.status.success(), "{stdout}{stderr}");
    for stage in ["load target", "cage deformation", "import + deformation"] {
        assert!(stdout.contains(stage), "{stdout}");
    }
    let o = heft(&["bench-deform", "--template", "sword", "--runs", "1"]);
    assert_eq!(o.status.code(), Some(2), "{:?}", text(&o));
    assert!(text(&o).1.contains("--bound"), "{:?}", text(&o));
}

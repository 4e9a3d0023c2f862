//! Every documented range enforced and every message naming the flag, file
//! and field it is about; the output folder's promises on the rarer paths.
//! Each `regression_*` test is a case that once passed or blamed the wrong
//! thing.

#![allow(clippy::unwrap_used, clippy::expect_used)] // tests fail loudly

use crate::common;
use common::meshes::*;
use common::*;

/// `heft args` exits 2 with a message that contains `needle`.
fn refused(args: &[&str], needle: &str) {
    assert_refused(&heft(args), needle);
}

/// A run that exited 2 with a message that contains `needle`; the message.
fn assert_refused(o: &std::process::Output, needle: &str) -> String {
    let (_, err) = text(o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains(needle), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    err
}

/// A 300 × 160 mm design on the paper frame, written to `dir/d`.
fn paper_frame_design(dir: &std::path::Path) -> std::path::PathBuf {
    let d = dir.join("d");
    let o = heft(&[
        "design",
        "--target-size",
        "300x160",
        "--out",
        d.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o).1);
    d
}

#[test]
fn regression_kit_values_out_of_range_name_their_flag() {
    let dir = temp_dir("kit-ranges");
    let out = dir.join("k");
    let out = out.to_str().unwrap();
    refused(
        &["kit", "--max-mass", "1e308", "--out", out],
        "invalid --max-mass: 1e308",
    );
    refused(
        &["kit", "--handle-size", "500x100", "--out", out],
        "invalid --handle-size",
    );
    refused(
        &[
            "kit",
            "--handle-size",
            "200x100",
            "--max-size",
            "360x150",
            "--out",
            out,
        ],
        "invalid --handle-size",
    );
    assert!(!dir.join("k").exists());
}

#[test]
fn regression_a_zero_bed_and_a_negative_socket_clearance_are_refused() {
    let dir = temp_dir("bed-socket");
    let d = paper_frame_design(&dir);
    let design = d.join("design.json");
    refused(
        &["check", design.to_str().unwrap(), "--bed", "0x0"],
        "invalid --bed",
    );
    let mat = dir.join("m.toml");
    std::fs::write(
        &mat,
        "[[material]]\nname = \"x\"\nthickness_mm = 5\ndensity_g_per_cm3 = 0.7\nsocket_clearance_mm = -0.1\n",
    )
    .unwrap();
    refused(
        &[
            "design",
            "--target-size",
            "300x160",
            "--materials",
            mat.to_str().unwrap(),
            "--material",
            "x",
            "--out",
            dir.join("e").to_str().unwrap(),
        ],
        "socket_clearance_mm = -0.1 mm, expected 0 to 2",
    );
}

/// A design.json's `margin_mm: -5` was blamed on `--margin`.
#[test]
fn regression_a_design_files_bad_option_names_the_file_and_field() {
    let dir = temp_dir("design-margin");
    let d = paper_frame_design(&dir);
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("design.json")).unwrap()).unwrap();
    v["request"]["options"]["grid"]["margin_mm"] = (-5.0).into();
    let bad = dir.join("bad.json");
    std::fs::write(&bad, v.to_string()).unwrap();
    let err = assert_refused(&heft(&["check", bad.to_str().unwrap()]), "bad.json");
    assert!(err.contains("margin_mm"), "{err}");
    assert!(!err.contains("--margin"), "{err}");
}

#[test]
fn regression_plot_names_fixed() {
    let dir = temp_dir("plot-fixed");
    refused(
        &[
            "plot",
            &fixture("models/synthetic-linear.json"),
            "--out",
            dir.join("p.svg").to_str().unwrap(),
            "--fixed",
            "NaN",
        ],
        "invalid --fixed",
    );
}

/// The sword as a glTF JSON whose grip hangs under a chain of `levels`
/// nodes in all.
fn chained(levels: usize) -> Vec<u8> {
    let (mut json, bin) = gltf_parts(&sword(false));
    let nodes = json["nodes"].as_array_mut().unwrap();
    let first = nodes.len();
    for k in 0..levels - 1 {
        let child = if k + 2 < levels { first + k + 1 } else { 0 };
        nodes.push(serde_json::json!({ "children": [child] }));
    }
    json["scenes"][0]["nodes"] = serde_json::json!([first, 1, 2]);
    glb_of(&json, bin)
}

#[test]
fn regression_a_node_chain_over_256_levels_is_refused() {
    let dir = temp_dir("chain");
    let deep = dir.join("deep.glb");
    std::fs::write(&deep, chained(257)).unwrap();
    let ok = dir.join("ok.glb");
    std::fs::write(&ok, chained(256)).unwrap();
    assert_refused(
        &design_grip_model(&deep, &dir.join("o1")),
        "deeper than 256",
    );
    let o = design_grip_model(&ok, &dir.join("o2"));
    assert!(o.status.success(), "{}", text(&o).1);
}

#[test]
fn regression_a_glb_whose_header_length_is_not_the_files_is_refused() {
    let dir = temp_dir("glb-length");
    let mut bytes = glb(&sword(false));
    bytes[8..12].copy_from_slice(&20u32.to_le_bytes());
    let p = dir.join("s.glb");
    std::fs::write(&p, &bytes).unwrap();
    let e = heft::import::model::Model3::load(&p, None).unwrap_err();
    assert!(e.is_user_error());
    assert!(e.to_string().contains("length of 20 bytes"), "{e}");
}

/// A zero matrix on the grip's node said "no part named 'Grip' (it has:
/// …, Grip, …)".
#[test]
fn regression_a_collapsed_handle_part_says_so() {
    let dir = temp_dir("zero-matrix");
    let (mut json, bin) = gltf_parts(&sword(false));
    json["nodes"][0]["scale"] = serde_json::json!([0.0, 0.0, 0.0]);
    let p = dir.join("z.glb");
    std::fs::write(&p, glb_of(&json, bin)).unwrap();
    assert_refused(
        &design_grip_model(&p, &dir.join("o")),
        "part 'Grip' has no usable triangles",
    );
}

/// `--out` naming a file, and a final name taken by a folder (which renamed
/// half a set first), were exit 1; a link planted at `OUT/C01` sent a
/// kit's files elsewhere.
#[test]
fn regression_the_output_folders_promises_hold_on_the_rare_paths() {
    let dir = temp_dir("out-paths");
    let file = dir.join("a-file");
    std::fs::write(&file, "x").unwrap();
    refused(
        &[
            "design",
            "--target-size",
            "300x160",
            "--out",
            file.to_str().unwrap(),
        ],
        "is a file",
    );
    let taken = dir.join("taken");
    std::fs::create_dir_all(taken.join("preview.svg")).unwrap();
    let o = heft(&[
        "design",
        "--target-size",
        "300x160",
        "--out",
        taken.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o).1);
    let mut left: Vec<String> = std::fs::read_dir(&taken)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    left.sort();
    assert_eq!(left, vec!["preview.svg".to_string()], "a mixed set");
    let kit = dir.join("kit");
    let elsewhere = dir.join("elsewhere");
    std::fs::create_dir_all(&kit).unwrap();
    std::fs::create_dir_all(&elsewhere).unwrap();
    std::os::unix::fs::symlink(&elsewhere, kit.join("C01")).unwrap();
    refused(
        &["kit", "--formats", "none", "--out", kit.to_str().unwrap()],
        "symbolic link",
    );
    assert_eq!(std::fs::read_dir(&elsewhere).unwrap().count(), 0);
}

/// A design.json whose carving ratio was 1e-300 (inside the old range)
/// made spade panic while the STL was tessellated, printing the panic.
#[test]
fn regression_a_vanishing_carving_is_refused_or_drawn_never_a_panic() {
    use heft::document::{CellState, Design};
    let dir = temp_dir("tiny-carving");
    let d = paper_frame_design(&dir);
    let base = Design::load(&d.join("design.json")).unwrap();
    let carved: Vec<usize> = (0..base.controller.cells.len())
        .filter(|&i| base.controller.cells[i].state == CellState::Carved)
        .collect();
    let tiny = |min_feature_mm: f64| {
        let mut c = base.controller.clone();
        for &i in &carved {
            c.cells[i].carve_ratio = 1e-300;
        }
        let mut request = base.request.clone();
        request.options.min_feature_mm = min_feature_mm;
        Design::new(c, request, base.result.clone())
            .to_json()
            .unwrap()
    };
    // Under the design's own smallest square: refused, naming the field.
    let p = dir.join("tiny.json");
    std::fs::write(&p, tiny(2.0)).unwrap();
    refused(
        &["check", p.to_str().unwrap()],
        "carve_ratio: 1e-300: expected 0.04",
    );
    // With no smallest square, taken and drawn without the vanishing squares.
    let p = dir.join("tiny-0.json");
    std::fs::write(&p, tiny(0.0)).unwrap();
    let o = heft(&[
        "export",
        p.to_str().unwrap(),
        "--force",
        "--formats",
        "stl,3mf",
        "--out",
        dir.join("e").to_str().unwrap(),
    ]);
    let (_, err) = text(&o);
    assert!(o.status.code() == Some(0), "{err}");
    assert!(!err.contains("panicked"), "{err}");
}

/// `--deform scale` failed ("solver failed in scale deformation", exit 1)
/// on a bound the default deformation takes: the sword's crossguard is
/// level with the grip's top, in the handle's band, and was never scaled.
#[test]
fn regression_scale_deformation_scales_what_reaches_out_beside_the_handle() {
    let dir = temp_dir("scale-guard");
    let out = dir.join("o");
    let o = heft(&[
        "design",
        "--template",
        "sword",
        "--bound",
        "-50,50,-50,330",
        "--deform",
        "scale",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o).1);
    let d: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("design.json")).unwrap()).unwrap();
    for p in d["controller"]["outline"].as_array().unwrap() {
        let (x, y) = (p[0].as_f64().unwrap(), p[1].as_f64().unwrap());
        assert!(
            x.abs() <= 50.0 + 1e-9 && (-50.0 - 1e-9..=330.0 + 1e-9).contains(&y),
            "{p}"
        );
    }
}

/// A primitive whose POSITION names an accessor the file lacks reached a
/// panic inside gltf's own validation; its message named no field.
#[test]
fn regression_a_reference_past_the_accessors_names_the_field() {
    let dir = temp_dir("bad-accessor");
    let (mut json, bin) = gltf_parts(&sword(false));
    json["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = 7.into();
    let p = dir.join("a.glb");
    std::fs::write(&p, glb_of(&json, bin)).unwrap();
    let e = heft::import::model::Model3::load(&p, None).unwrap_err();
    assert!(e.is_user_error());
    assert!(
        e.to_string().contains(
            "meshes[0].primitives[0].attributes.POSITION is 7, but the file has 6 accessors"
        ),
        "{e}"
    );
}

#[test]
fn the_grid_follows_the_weight_and_a_cell_too_small_for_it_is_refused() {
    let dir = temp_dir("cell-size");
    let out = dir.join("o");
    let out = out.to_str().unwrap();
    let base = ["design", "--target-size", "300x160", "--model", "true-size"];
    // 3/8 inch balls take the weight's 11 mm cell and half of it as margin.
    let o = heft(&[&base[..], &["--weight", "steel-3/8in", "--out", out]].concat());
    assert!(o.status.success(), "{}", text(&o).1);
    let d: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("o/design.json")).unwrap()).unwrap();
    let grid = &d["request"]["options"]["grid"];
    assert_eq!(grid["cell_size_mm"], 11.0);
    assert_eq!(grid["margin_mm"], 5.5);
    // A cell that does not hold the ball with a web is refused by flag.
    refused(
        &[
            &base[..],
            &[
                "--weight",
                "steel-3/8in",
                "--cell-size",
                "9.8",
                "--out",
                out,
            ],
        ]
        .concat(),
        "invalid --cell-size: 9.8 mm does not hold the 9.525 mm balls of steel-3/8in",
    );
    refused(
        &[&base[..], &["--cell-size", "0", "--out", out]].concat(),
        "invalid --cell-size",
    );
    // A user's weight: no cell given takes the rule (ball + 1 mm, up to a
    // whole millimetre); one too small for its ball is refused by field.
    let file = dir.join("w.toml");
    std::fs::write(
        &file,
        "[[weight]]\nname = \"nut-ball\"\ndiameter_mm = 11.2\ndensity_g_per_cm3 = 7.8\n",
    )
    .unwrap();
    let o = heft(
        &[
            &base[..],
            &[
                "--weight",
                "nut-ball",
                "--materials",
                file.to_str().unwrap(),
                "--out",
                out,
            ],
        ]
        .concat(),
    );
    assert!(o.status.success(), "{}", text(&o).1);
    let d: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("o/design.json")).unwrap()).unwrap();
    assert_eq!(d["request"]["options"]["grid"]["cell_size_mm"], 13.0);
    std::fs::write(
        &file,
        "[[weight]]\nname = \"tight\"\ndiameter_mm = 9.0\ndensity_g_per_cm3 = 7.8\ncell_size_mm = 9.2\n",
    )
    .unwrap();
    refused(
        &[
            &base[..],
            &[
                "--weight",
                "tight",
                "--materials",
                file.to_str().unwrap(),
                "--out",
                out,
            ],
        ]
        .concat(),
        "weight[0] 'tight': cell_size_mm",
    );
}

//! The design contract: `design.json` is validated on load, its derived
//! lists are checked against the cells they come from, an edit is never
//! silently ignored, and version 1 files are converted.

#![allow(clippy::unwrap_used, clippy::expect_used)] // tests fail loudly

use crate::common;
use common::*;
use heft::document::{Design, DESIGN_VERSION};
use serde_json::{json, Value};
use std::path::Path;

fn fixture() -> Design {
    Design::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/golden/small-design.json"))
        .unwrap()
}

fn value() -> Value {
    serde_json::from_str(&fixture().to_json().unwrap()).unwrap()
}

/// The error of loading `v`, which must name `field`.
fn refused(v: &Value, field: &str) -> String {
    let e = Design::from_json(&v.to_string(), Path::new("edited.json")).unwrap_err();
    let msg = e.to_string();
    assert!(e.is_user_error(), "{msg}");
    assert!(msg.contains("edited.json"), "{msg}");
    assert!(msg.contains(field), "expected {field} in: {msg}");
    msg
}

#[test]
fn version_1_is_converted_and_round_trips_as_version_2() {
    let d = fixture();
    assert_eq!(d.version, DESIGN_VERSION);
    let back = Design::from_json(&d.to_json().unwrap(), Path::new("design.json")).unwrap();
    assert_eq!(back, d);
    assert_eq!(back.cut, d.controller.cut());
}

#[test]
fn regression_a_hole_added_by_hand_is_refused() {
    let mut v = value();
    v["cut"]["holes"]
        .as_array_mut()
        .unwrap()
        .push(json!({"cell": 0, "center_mm": [500.0, 500.0], "side_mm": 5.0}));
    let msg = refused(&v, "cut.holes");
    assert!(msg.contains("derived from controller.cells"), "{msg}");
}

#[test]
fn regression_a_hole_moved_onto_the_edge_is_refused() {
    let mut v = value();
    v["cut"]["holes"][0]["center_mm"] = json!([0.0, 1000.0]);
    refused(&v, "cut.holes[0]");
}

#[test]
fn regression_out_of_range_fields_are_refused_naming_them() {
    type Edit = fn(&mut Value);
    let cases: [(&str, Edit); 8] = [
        ("controller.weight", |v| {
            v["controller"]["weight"]["diameter_mm"] = json!(-9.0)
        }),
        ("controller.material", |v| {
            v["controller"]["material"]["socket_clearance_mm"] = json!(-5.0)
        }),
        ("controller.material", |v| {
            v["controller"]["material"]["density_g_per_cm3"] = json!(0.0)
        }),
        ("controller.cells[0].id", |v| {
            v["controller"]["cells"][0]["id"] = json!(99999)
        }),
        ("controller.cells[0].pair", |v| {
            v["controller"]["cells"][0]["pair"] = json!(99999)
        }),
        ("controller.cells[0].carve_ratio", |v| {
            v["controller"]["cells"][0]["carve_ratio"] = json!(0.99)
        }),
        ("units", |v| v["units"]["length"] = json!("cm")),
        ("request.options", |v| {
            v["request"]["options"]["max_mass_g"] = json!(-1.0)
        }),
    ];
    for (field, edit) in cases {
        let mut v = value();
        edit(&mut v);
        refused(&v, field);
    }
}

#[test]
fn an_edited_cell_state_without_its_lists_is_refused_not_ignored() {
    let mut v = value();
    let cells = v["controller"]["cells"].as_array_mut().unwrap();
    let i = cells.iter().position(|c| c["state"] == "solid").unwrap();
    cells[i]["state"] = json!("ball");
    // The mirror cell is still solid: mirrored cells share their state.
    let msg = refused(&v, "state");
    assert!(msg.contains("mirror"), "{msg}");
}

#[test]
fn regression_check_refuses_an_edited_file_with_exit_2() {
    let dir = temp_dir("contract-cli");
    let mut v = value();
    v["cut"]["holes"][0]["side_mm"] = json!(1.0);
    let path = dir.join("design.json");
    std::fs::write(&path, v.to_string()).unwrap();
    let o = heft(&["check", &path.display().to_string()]);
    let (_, stderr) = text(&o);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("cut.holes[0]"), "{stderr}");
}

#[test]
fn the_kit_writes_bare_controllers_with_no_target() {
    let dir = temp_dir("contract-kit");
    let out = dir.join("kit");
    let o = heft(&[
        "kit",
        "--count",
        "2",
        "--candidates",
        "40",
        "--out",
        &out.display().to_string(),
    ]);
    assert!(o.status.success(), "{}", text(&o).1);
    let d = Design::load(&out.join("C01").join("design.json")).unwrap();
    assert!(d.target().is_none());
    assert!(d.result.costs.is_none() && d.result.reachable.is_none());
    // Its controllers' files are checked against the kit's manifest.
    let o = heft(&[
        "check",
        &out.join("C01").join("design.json").display().to_string(),
    ]);
    let (stdout, stderr) = text(&o);
    assert!(o.status.success(), "{stdout}{stderr}");
    assert!(
        stdout
            .lines()
            .any(|l| l.starts_with("files") && l.contains(" ok ")),
        "{stdout}"
    );
    assert!(!stdout.contains("warning: no heft.sha256"), "{stdout}");
}

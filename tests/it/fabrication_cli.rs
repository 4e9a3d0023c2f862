//! End-to-end tests of `heft check` and `heft export`: the table, JSON,
//! refusal on failed checks, `--force`, and bad flags.

#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::cast_possible_truncation
)] // tests fail loudly

use crate::common;
use common::*;

fn golden_design() -> String {
    fixture("golden/small-design.json")
}

#[test]
fn check_prints_the_table_and_passes() {
    let o = heft(&["check", &golden_design()]);
    let (stdout, stderr) = text(&o);
    assert!(o.status.success(), "{stdout}{stderr}");
    for name in [
        "margin",
        "carving-size",
        "sockets",
        "web",
        "handle",
        "bound",
        "symmetry",
        "bed",
        "mass",
        "strength",
        "stiffness",
    ] {
        assert!(stdout.contains(name), "table lacks {name}: {stdout}");
    }
    assert!(
        stdout.contains("11 checks, 11 passed, 0 failed"),
        "{stdout}"
    );
}

/// A design.json written before designs carried their material's mechanics
/// and `result.structure` is analysed on the fly (the built-in material's
/// mechanics by name); the swing and the requirements are the user's.
#[test]
fn regression_a_design_from_before_the_analysis_is_checked_for_strength() {
    let file = std::fs::read_to_string(golden_design()).unwrap();
    assert!(!file.contains("mechanics") && !file.contains("\"structure\""));
    let golden = golden_design();
    let strength = |extra: &[&str]| {
        let mut args = vec!["check", golden.as_str(), "--json"];
        args.extend(extra);
        let o = heft(&args);
        let (stdout, stderr) = text(&o);
        let v: serde_json::Value =
            serde_json::from_str(&stdout).unwrap_or_else(|_| panic!("{stderr}"));
        let c = v["checks"]
            .as_array()
            .unwrap()
            .iter()
            .find(|c| c["check"] == "strength")
            .unwrap()
            .clone();
        assert!(c["skipped"].is_null(), "{c}");
        (o.status.code(), c["worst"]["measured"].as_f64().unwrap())
    };
    let (code, sf) = strength(&[]);
    assert_eq!(code, Some(0));
    assert!(sf > 2.0, "{sf}");
    // Ten times the swing: about a tenth of the safety (gravity stays).
    let (_, harder) = strength(&["--swing-alpha", "3000"]);
    assert!(harder < sf / 5.0 && harder > sf / 12.0, "{harder} vs {sf}");
    let (code, _) = strength(&["--min-safety", &format!("{}", sf * 1.1)]);
    assert_eq!(code, Some(3));
    let o = heft(&["check", &golden_design(), "--swing-alpha", "-5"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o).1.contains("--swing-alpha"), "{:?}", text(&o));
}

#[test]
fn check_json_is_machine_readable() {
    let o = heft(&["check", &golden_design(), "--json", "--bed", "100x100"]);
    assert_eq!(o.status.code(), Some(3));
    let (stdout, _) = text(&o);
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(v["passed"], false);
    let bed = v["checks"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["check"] == "bed")
        .unwrap();
    assert_eq!(bed["passed"], false);
    let f = &bed["failures"][0];
    assert_eq!(f["required"], 100.0);
    assert!(f["measured"].as_f64().unwrap() > 100.0);
}

#[test]
fn export_is_refused_when_a_check_fails_unless_forced() {
    let dir = temp_dir("refused");
    let out = dir.join("cut");
    let out_s = out.display().to_string();
    // The small design is 80 mm wide and 180 mm long: a 150 × 150 bed is too small.
    let o = heft(&[
        "export",
        &golden_design(),
        "--formats",
        "dxf,svg",
        "--bed",
        "150x150",
        "--out",
        &out_s,
    ]);
    let (stdout, stderr) = text(&o);
    assert_eq!(o.status.code(), Some(3), "{stdout}{stderr}");
    assert!(
        stdout.contains("FAIL") && stdout.contains("export refused"),
        "{stdout}"
    );
    assert!(stderr.contains("checks failed"), "{stderr}");
    assert!(!out.exists(), "files written despite the failed check");
    let o = heft(&[
        "export",
        &golden_design(),
        "--formats",
        "dxf,svg",
        "--bed",
        "150x150",
        "--out",
        &out_s,
        "--force",
    ]);
    assert!(o.status.success());
    assert!(out.join("controller.dxf").exists() && out.join("controller.svg").exists());
    assert!(!out.join("controller.stl").exists());
}

#[test]
fn export_writes_every_format_by_default() {
    let dir = temp_dir("all");
    let out = dir.join("cut");
    let o = heft(&[
        "export",
        &golden_design(),
        "--out",
        &out.display().to_string(),
    ]);
    assert!(o.status.success(), "{:?}", text(&o));
    for f in [
        "controller.dxf",
        "controller.svg",
        "controller.stl",
        "controller.3mf",
        "assembly.pdf",
    ] {
        assert!(out.join(f).exists(), "{f} missing");
    }
    let leftovers: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
        .collect();
    assert!(leftovers.is_empty());
}

#[test]
fn bad_export_flags_are_user_errors() {
    let dir = temp_dir("bad-flags");
    let out = dir.join("cut").display().to_string();
    for (args, needle) in [
        (vec!["--formats", "iges"], "unknown format 'iges'"),
        (vec!["--kerf", "5"], "--kerf"),
        (vec!["--bed", "axb"], "--bed"),
        (vec!["--bound", "1,2,3"], "--bound"),
    ] {
        let mut all = vec!["export", "GOLDEN", "--out", &out];
        let g = golden_design();
        all[1] = &g;
        all.extend(args.iter());
        let o = heft(&all);
        let (_, stderr) = text(&o);
        assert_eq!(o.status.code(), Some(2), "{all:?}: {stderr}");
        assert!(stderr.contains(needle), "{stderr} lacks {needle}");
    }
    let o = heft(&["check", "/nonexistent/design.json"]);
    assert_eq!(o.status.code(), Some(2));
    let dir = temp_dir("not-a-design");
    let p = dir.join("x.json");
    std::fs::write(&p, "{\"format\": \"something-else\"}").unwrap();
    let o = heft(&["check", &p.display().to_string()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o).1.contains("heft-design"));
}

#[test]
fn a_printed_plate_exported_without_its_3mf_is_warned_of_the_settings() {
    let dir = temp_dir("printed-stl");
    let out = dir.join("print");
    let o = heft(&[
        "design",
        "--template",
        "test-320x180",
        "--max-size",
        "150x240",
        "--max-mass",
        "300",
        "--model",
        "true-size",
        "--material",
        "pla-100",
        "--formats",
        "stl",
        "--out",
        &out.display().to_string(),
    ]);
    let (stdout, stderr) = text(&o);
    assert!(o.status.success(), "{stdout}{stderr}");
    let warned = |s: &str| {
        s.contains("warning: controller.stl carries no print settings")
            && s.contains("infill 100% rectilinear")
            && s.contains("before layer")
    };
    assert!(warned(&stdout), "{stdout}");
    // The report states the settings and the pause.
    assert!(
        stdout
            .contains("print      infill 100% rectilinear, layers 0.2 mm (first 0.2 mm); pause at"),
        "{stdout}"
    );
    // `heft check` sees the STL beside the design, and no 3MF.
    let design = out.join("design.json").display().to_string();
    let o = heft(&["check", &design]);
    let (stdout, _) = text(&o);
    assert!(o.status.success() && warned(&stdout), "{stdout}");
    // With the 3MF beside it, nothing is left to the user.
    let o = heft(&[
        "export",
        &design,
        "--formats",
        "3mf",
        "--out",
        &out.display().to_string(),
    ]);
    assert!(o.status.success(), "{:?}", text(&o));
    let o = heft(&["check", &design]);
    let (stdout, _) = text(&o);
    assert!(
        o.status.success() && !stdout.contains("warning"),
        "{stdout}"
    );
}

/// The checks after a design reuse the analysis the design made: it must
/// be the analysis of the part the checks build, for a strengthened
/// laser-cut plate and a printed one.
#[test]
fn a_designs_own_analysis_is_that_of_the_part_it_checks() {
    use heft::app::{DesignSpec, TargetSpec};
    use heft::fabricate::checks::{analysed, CheckOptions};
    use heft::outline::ShapeSize;
    for (material, l, w, max_mass_g) in [
        ("mdf-5.5", 640.0, 180.0, 150.0),
        ("pla-100", 640.0, 200.0, 400.0),
    ] {
        let mut spec = DesignSpec::new(TargetSpec::Size(ShapeSize {
            length_mm: l,
            width_mm: w,
        }));
        spec.outline = Some("paper-frame".into());
        spec.material = material.into();
        spec.options.max_mass_g = max_mass_g;
        let run = heft::app::design(&spec).unwrap();
        let kept = &run.analysis.as_ref().unwrap().structure;
        let d = &run.design;
        let again = analysed(d, &d.part(), CheckOptions::for_design(d).swing).unwrap();
        assert_eq!(kept, &again, "{material} {l}x{w}");
        assert_eq!(d.result.structure.as_ref(), Some(kept));
    }
}

//! End-to-end tests of asymmetric designs (`--symmetry none`): a lateral
//! offset of the centre of mass met with the length and width, the
//! symmetric design kept by the new path, and the errors of what it cannot do.

#![allow(clippy::unwrap_used, clippy::expect_used)] // tests fail loudly

use crate::common;
use common::*;
use heft::document::Design;

/// The side-frame's asymmetric size target.
pub(crate) const SIDE: [&str; 8] = [
    "--target-size",
    "260x180",
    "--target-offset",
    "25",
    "--symmetry",
    "none",
    "--outline",
    "side-frame",
];

#[test]
fn an_asymmetric_target_is_met_in_length_width_and_offset() {
    let (d, stdout, out) = design(&SIDE, "asym-side");
    let p = &d.result.predicted;
    let o = d.result.predicted_offset_mm.expect("a predicted offset");
    assert!(
        (p.length_mm - 260.0).abs() <= 1.0 && (p.width_mm - 180.0).abs() <= 1.0,
        "{p:?}"
    );
    assert!((o - 25.0).abs() <= 1.0, "offset {o}");
    assert!(d.is_reachable(), "{stdout}");
    assert_eq!(d.request.target_offset_mm, Some(25.0));
    // Every cell its own variable, and the balls not in mirrored pairs.
    assert!(d.controller.cells.iter().all(|c| c.pair == c.id));
    let mp = &d.mass_properties;
    assert!(mp.mx_g_mm / mp.mass_g > 5.0, "{mp:?}");
    assert!(mp.ixy_g_mm2 > 0.0, "{mp:?}");
    // The report shows the offset, its cost term and its range.
    for needle in [
        "offset     target +25.0 mm",
        "E_O",
        "offset -",
        "asymmetry  Mx",
    ] {
        assert!(
            stdout.contains(needle),
            "report lacks '{needle}':\n{stdout}"
        );
    }
    let r = d.result.reachable.as_ref().unwrap();
    let [lo, hi] = r.offset_mm.expect("an offset range");
    assert!(lo < 25.0 && 25.0 < hi, "{lo}..{hi}");
    // The preview draws the target's and the felt offset.
    let svg = std::fs::read_to_string(out.join("preview.svg")).unwrap();
    for id in ["target-offset", "predicted-offset", "offset-label"] {
        assert!(svg.contains(&format!("id=\"{id}\"")), "no {id}");
    }
    // The file reads back and its checks pass: the symmetry check compares
    // the centre of mass with the design's own.
    let c = heft(&["check", out.join("design.json").to_str().unwrap()]);
    let (stdout, stderr) = text(&c);
    assert!(c.status.success(), "{stdout}{stderr}");
    assert!(stdout.contains("|M_x/m − designed|"), "{stdout}");
}

/// The asymmetric path does not lose the symmetric design: a symmetric
/// target designed with `--symmetry none` costs what the mirrored design
/// does (it may be a little lower: its space holds the mirrored one) and
/// keeps its centre of mass on the axis.
#[test]
fn a_symmetric_target_designed_without_symmetry_is_the_mirrored_design() {
    let base = ["--target-size", "300x160", "--outline", "paper-frame"];
    let (m, _, mirrored) = design(&base, "asym-mirror");
    let none = [&base[..], &["--symmetry", "none"]].concat();
    let (n, _, _) = design(&none, "asym-none");
    let cost = |d: &Design| d.result.costs.as_ref().unwrap().refined.total;
    let (em, en) = (cost(&m), cost(&n));
    assert!(en <= em + 0.01 && en >= em - 0.05, "mirror {em}, none {en}");
    assert!(
        (m.mass_properties.mass_g - n.mass_properties.mass_g).abs() < 0.5,
        "{} vs {} g",
        m.mass_properties.mass_g,
        n.mass_properties.mass_g
    );
    let o = n.result.predicted_offset_mm.unwrap();
    assert!(o.abs() < 0.5, "offset {o}");
    assert!(m.result.predicted_offset_mm.is_none());
    assert!(m.request.target_offset_mm.is_none());
    let svg = std::fs::read_to_string(mirrored.join("preview.svg")).unwrap();
    assert!(!svg.contains("target-offset"));
}

#[test]
fn what_an_asymmetric_design_cannot_do_is_a_clear_error() {
    design_fails(
        &["--target-size", "260x180", "--target-offset", "25"],
        "invalid --target-offset: 25 mm: a mirror-symmetric design",
        "asym-offset-without-symmetry",
    );
    design_fails(
        &["--target-size", "260x180", "--outline", "side-frame"],
        "not mirror-symmetric about the y axis",
        "asym-outline-mirrored",
    );
    design_fails(
        &["--template", "axe", "--max-size", "200x400"],
        "(at most 0.50 % accepted; an asymmetric design takes it with symmetry none)",
        "asym-template",
    );
    let offset = [
        "--symmetry",
        "none",
        "--outline",
        "side-frame",
        "--target-size",
        "260x180",
    ];
    design_fails(
        &[&offset[..], &["--target-offset", "1e9"]].concat(),
        "invalid --target-offset: 1000000000 mm",
        "asym-far",
    );
    // A model file without an offset output designs symmetric targets only.
    let mut model: serde_json::Value =
        serde_json::from_str(heft::perception::prior::EMBEDDED_PRIOR_JSON).unwrap();
    model.as_object_mut().unwrap().remove("offset");
    let path = temp_dir("asym-model").join("no-offset.json");
    std::fs::write(&path, model.to_string()).unwrap();
    let p = path.to_str().unwrap();
    design_fails(
        &[&offset[..], &["--model", p]].concat(),
        "invalid --model: model 'dynamic-touch-prior' predicts no lateral offset",
        "asym-no-offset",
    );
    let (d, _, _) = design(
        &["--target-size", "300x160", "--model", p],
        "asym-symmetric-without-offset",
    );
    assert!(d.is_reachable());
}

/// The axe template, asymmetric, designs into a bound with symmetry none:
/// its outline is deformed as it is (not mirrored), its target offset is
/// its outline's centre of area, and its balls sit on the bit's side.
#[test]
fn the_axe_template_designs_asymmetric_into_a_bound() {
    // The default model: under the true-size prior an axe squeezed into
    // 400 mm cannot feel 640 mm long.
    let args = [
        "--template",
        "axe",
        "--max-size",
        "200x400",
        "--symmetry",
        "none",
        "--model",
        "paper-consistent",
    ];
    let (d, stdout, _) = design(&args, "asym-axe");
    let t = d.request.target_offset_mm.expect("the template's offset");
    let outline = heft::outline::Outline::resolve_for("axe", None, heft::outline::Symmetry::None);
    assert!(outline.is_err(), "a target template is not an outline");
    let axe = heft::import::templates::target_for("axe", heft::outline::Symmetry::None).unwrap();
    let a = heft::geometry::AreaMoments::of_ring(&axe.ring);
    assert!((t - a.sx_mm3 / a.area_mm2).abs() < 1e-9, "{t}");
    assert!(t > 30.0, "{t}");
    let o = d.result.predicted_offset_mm.unwrap();
    assert!(
        (o - t).abs() < 5.0,
        "offset {o} for a target of {t}:\n{stdout}"
    );
    // Deformed as it is: reaching farther to +x than to −x, inside the bound.
    let xs = d.controller.outline.iter().map(|p| p[0]);
    let (lo, hi) = xs.fold((0.0f64, 0.0f64), |(lo, hi), x| (lo.min(x), hi.max(x)));
    assert!(hi > -lo + 50.0 && hi <= 100.0 + 1e-6, "x {lo}..{hi}");
    assert!(d.cut.balls.iter().filter(|b| b.center_mm[0] > 0.0).count() * 2 > d.cut.balls.len());
    let e = heft::import::templates::target("axe")
        .unwrap_err()
        .to_string();
    assert!(e.contains("symmetry none"), "{e}");
}

/// A design file whose cells are paired although its grid is asymmetric is
/// refused, naming the cell.
#[test]
fn an_asymmetric_design_file_with_paired_cells_is_refused() {
    let (d, _, out) = design(&SIDE, "asym-tampered");
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("design.json")).unwrap()).unwrap();
    v["controller"]["cells"][3]["pair"] = serde_json::json!(2);
    let path = out.join("tampered.json");
    std::fs::write(&path, v.to_string()).unwrap();
    let e = Design::load(&path).unwrap_err().to_string();
    assert!(
        e.contains("controller.cells[3].pair") && e.contains("no cells are paired"),
        "{e}"
    );
    assert!(d.controller.cells.len() > 3);
}

/// A round of the refinement on unpaired cells took two removals judged
/// near themselves, which carved whole ended 0.54 g above the exact optimum
/// (76.48 g against 75.94 g, `check_optimum.py`): the round's best move alone,
/// carved whole, is now kept when it costs less.
#[test]
fn regression_an_unpaired_round_keeps_its_best_move_alone() {
    let args = [&SIDE[..], &["--model", "paper-consistent"]].concat();
    let (d, _, _) = design(&args, "asym-best-alone");
    let e = d.result.costs.as_ref().unwrap().refined.total;
    assert!(e < 1.5195, "E {e}");
    assert!(
        d.mass_properties.mass_g < 76.0,
        "{} g",
        d.mass_properties.mass_g
    );
}

//! The calibration kit as the application makes it (Fujinawa et al. 2017,
//! Sec. 4.1): the sample controllers of [`crate::kit::make_kit`], each
//! checked for manufacturability and rendered in the formats asked, their
//! mass properties (`controllers.csv`), an empty responses sheet or one of
//! simulated participants (`responses.csv`, labelled synthetic) and the
//! protocol (`README.md`). Everything is made in memory; a front end writes
//! the files only when all of it succeeded.
//!
//! # Units
//! mm, g, g·mm², g·mm.

use crate::error::{Error, Field, Result};
use crate::fabricate::checks::{self, CheckOptions};
use crate::fabricate::{build_part, render};
use crate::kit::{make_kit, min_spacing, KitController, KitOptions};
use crate::material::{Catalog, Fit, DEFAULT_MATERIAL, DEFAULT_WEIGHT};
use crate::perception::synthetic::{simulate, write_csv, OffsetTruth, SyntheticOptions};
use crate::perception::Model;
use std::fmt::Write as _;

/// Most simulated participants a kit takes.
pub const MAX_SIMULATED_PARTICIPANTS: usize = 1000;

/// What kit to make.
#[derive(Debug, Clone)]
pub struct KitSpec {
    /// The space-filling design: count, size, mass limit, handle, seed;
    /// default [`KitOptions::default`].
    pub options: KitOptions,
    /// Plate material; default [`DEFAULT_MATERIAL`].
    pub material: String,
    /// Ball weight; default [`DEFAULT_WEIGHT`].
    pub weight: String,
    /// Formats per controller; default DXF, SVG and PDF.
    pub formats: Vec<&'static str>,
    /// Fill `responses.csv` with this many simulated participants (the
    /// truth is the default model); default none (an empty sheet).
    pub simulate: Option<usize>,
}

impl Default for KitSpec {
    fn default() -> Self {
        KitSpec {
            options: KitOptions::default(),
            material: DEFAULT_MATERIAL.into(),
            weight: DEFAULT_WEIGHT.into(),
            formats: vec!["dxf", "svg", "pdf"],
            simulate: None,
        }
    }
}

/// A kit, made in memory.
#[derive(Debug, Clone)]
pub struct Kit {
    /// The controllers, `C01`….
    pub controllers: Vec<KitController>,
    /// Their smallest distance in standardized log features.
    pub min_spacing: f64,
    /// Every file, by its path under the kit's folder (`C01/design.json`,
    /// `controllers.csv`, `responses.csv`, `README.md`).
    pub files: Vec<(String, Vec<u8>)>,
    /// The controllers that fail a structural check under the default
    /// swing, each with what it measured.
    pub warnings: Vec<String>,
}

/// The checks of the plate under a swing, which a kit's layout may fail.
const STRUCTURAL_CHECKS: [&str; 2] = ["strength", "stiffness"];

/// Makes the kit of `spec`; a controller that fails a check is a bug in
/// heft (the kit chooses only feasible layouts).
pub fn kit(spec: &KitSpec) -> Result<Kit> {
    if let Some(n) = spec.simulate {
        if !(1..=MAX_SIMULATED_PARTICIPANTS).contains(&n) {
            return Err(Error::invalid(
                Field::Simulate,
                format!("{n} simulated participants: expected 1 to {MAX_SIMULATED_PARTICIPANTS}"),
            ));
        }
    }
    let (material, weight) = Catalog::builtin().plate(&spec.material, &spec.weight, Fit::Glue)?;
    let model = Model::default_model();
    let opts = &spec.options;
    let mut controllers = make_kit(opts, &material, &weight, &model)?;
    let mut files: Vec<(String, Vec<u8>)> = Vec::new();
    let mut warnings = Vec::new();
    for c in &mut controllers {
        let part = build_part(&c.design);
        let mut copts = CheckOptions::for_design(&c.design);
        copts.max_mass_g = opts.max_mass_g;
        let structure = checks::analysed(&c.design, &part, copts.swing);
        let reports = checks::run_all_on(&c.design, &part, copts.clone(), structure.clone());
        // The kit's layouts are manufacturable by construction; their
        // strength under a swing is the researcher's to know, not kept.
        let structural = |r: &checks::CheckReport| STRUCTURAL_CHECKS.contains(&r.check);
        if reports.iter().any(|r| !r.passed && !structural(r)) {
            return Err(Error::Internal(format!(
                "kit controller {} fails a check:\n{}",
                c.id,
                checks::table(&reports)
            )));
        }
        c.design.result.structure = structure.ok();
        for r in reports.iter().filter(|r| !r.passed && structural(r)) {
            if let Some(f) = &r.worst {
                warnings.push(format!(
                    "{}: {} {} {:.3} {}, {} {}: swing it gently",
                    c.id,
                    r.check,
                    f.what,
                    f.measured,
                    f.unit,
                    match f.requirement {
                        checks::Requirement::AtLeast => "needs at least",
                        checks::Requirement::AtMost => "needs at most",
                    },
                    crate::num::show(f.required)
                ));
            }
        }
        let d = &c.design;
        files.push((format!("{}/design.json", c.id), d.to_json()?.into_bytes()));
        for (name, bytes) in render(
            &part,
            &spec.formats,
            &heft_formats::ExportOptions::default(),
        )? {
            files.push((format!("{}/{name}", c.id), bytes));
        }
    }
    files.push((
        "controllers.csv".into(),
        controllers_csv(&controllers).into_bytes(),
    ));
    files.push((
        "responses.csv".into(),
        responses(&controllers, spec, &model)?,
    ));
    files.push(("README.md".into(), readme(&controllers, spec).into_bytes()));
    let spacing = min_spacing(
        &controllers
            .iter()
            .map(|c| c.design.mass_properties)
            .collect::<Vec<_>>(),
    );
    Ok(Kit {
        controllers,
        min_spacing: spacing,
        files,
        warnings,
    })
}

/// `controllers.csv`: each controller's plate size, balls and exact mass
/// properties about the handle centre; the features as written (7
/// significant digits) are what fitting reads.
/// An asymmetric kit's also have `mx_g_mm`.
fn controllers_csv(kit: &[KitController]) -> String {
    let asymmetric = kit.iter().any(is_off_axis);
    let mut csv = String::from("id,length_mm,width_mm,balls,mass_g,ix_g_mm2,iy_g_mm2,my_g_mm");
    csv.push_str(if asymmetric { ",mx_g_mm\n" } else { "\n" });
    for c in kit {
        let d = &c.design;
        let p = d.mass_properties;
        let _ = write!(
            csv,
            "{},{:.1},{:.1},{},{:.4},{:.6e},{:.6e},{:.6e}",
            c.id,
            c.plate_mm[0],
            c.plate_mm[1],
            d.cut.balls.len(),
            p.mass_g,
            p.ix_g_mm2,
            p.iy_g_mm2,
            p.my_g_mm
        );
        if asymmetric {
            let _ = write!(csv, ",{:.6e}", lateral_moment_g_mm(c));
        }
        csv.push('\n');
    }
    csv
}

/// Whether a kit controller is one of an asymmetric kit's, off the axis.
fn is_off_axis(c: &KitController) -> bool {
    !c.design.request.options.grid.symmetry.is_mirror()
}

/// A kit controller's `M_x`, g·mm: 0 for a mirrored one, whose `M_x` is
/// float noise.
fn lateral_moment_g_mm(c: &KitController) -> f64 {
    if is_off_axis(c) {
        c.design.mass_properties.mx_g_mm
    } else {
        0.0
    }
}

/// `responses.csv`: the header alone, or the responses of simulated
/// participants whose truth is `model`.
fn responses(kit: &[KitController], spec: &KitSpec, model: &Model) -> Result<Vec<u8>> {
    let asymmetric = kit.iter().any(is_off_axis);
    let Some(n) = spec.simulate else {
        let header = if asymmetric {
            "participant,controller,start,repetition,length_mm,width_mm,offset_mm\n"
        } else {
            "participant,controller,start,repetition,length_mm,width_mm\n"
        };
        return Ok(header.as_bytes().to_vec());
    };
    let controllers: Vec<(String, [f64; 3])> = kit
        .iter()
        .map(|c| (c.id.clone(), c.design.mass_properties.features()))
        .collect();
    let so = SyntheticOptions {
        participants: n,
        seed: spec.options.seed,
        ..SyntheticOptions::default()
    };
    let mx: Vec<f64> = kit.iter().map(lateral_moment_g_mm).collect();
    let offsets = match (&model.offset, asymmetric) {
        (Some(m), true) => Some(OffsetTruth {
            mx_g_mm: &mx,
            model: m,
        }),
        _ => None,
    };
    let rows = simulate(&controllers, model.eval.as_ref(), offsets, &so)?;
    let mut buf = Vec::new();
    write_csv(&rows, &so, &model.file.name, &mut buf)
        .map_err(|e| Error::Internal(format!("writing responses.csv in memory: {e}")))?;
    Ok(buf)
}

/// The kit's `README.md`: what is in it and the paper's protocol.
fn readme(kit: &[KitController], spec: &KitSpec) -> String {
    let o = &spec.options;
    let mut s = String::new();
    let _ = writeln!(s, "# heft calibration kit\n");
    let _ = writeln!(
        s,
        "{} sample controllers chosen by a space-filling (maximin) design over feasible layouts: plates of at most \
         {:.0} x {:.0} mm with a {:.0} x {:.0} mm handle, at most {:.0} g. Each folder `Cnn/` holds the controller's \
         `design.json` and its files to cut (`controller.dxf`, `controller.svg`) and the sheet to place its balls \
         (`assembly.pdf`). `controllers.csv` lists each one's exact mass properties about the handle centre.\n",
        kit.len(), o.max_length_mm, o.max_width_mm, o.handle.width_mm, o.handle.length_mm, o.max_mass_g
    );
    if let Some(n) = spec.simulate {
        let _ = writeln!(s, "**`responses.csv` holds SYNTHETIC data from {n} simulated participants (seed {}), generated from the \
            embedded prior with participant bias and trial noise. It is for trying `heft fit`, not a measurement.**\n", o.seed);
    }
    let off: Vec<&str> = kit
        .iter()
        .filter(|c| is_off_axis(c))
        .map(|c| c.id.as_str())
        .collect();
    if !off.is_empty() {
        let _ = writeln!(s, "Controllers {} have their balls right of the handle axis: their centre of mass is off the axis \
            (`mx_g_mm` in `controllers.csv`). For them the participant also places a marker where they feel the centre of \
            mass beside the handle axis, and `offset_mm` records it (+ to the right, the side of the balls; 0 for the \
            others). `heft fit` then fits the model's offset output too, for designs with `--symmetry none`.\n", off.join(", "));
    }
    let _ = writeln!(s, "## Protocol (Fujinawa et al. 2017, Sec. 4.1)\n");
    for step in [
        "Cut and assemble every controller; wrap each handle in the same tape so the material cannot be felt.",
        "Seat the participant, headset on; they hold the VR input in the non-dominant hand and a controller's handle in the dominant hand, touching only the handle.",
        "In VR show a plate at the handle's tip whose length and width the participant adjusts (30 to 1500 mm) until it matches what they feel while wielding the controller in various directions.",
        "Start each trial from the smallest (30 x 30 mm) or the largest (1500 x 1500 mm) plate: both starting sizes, two repetitions each, so 4 trials per controller, in random order.",
        "Limit each trial to 30 s; rest 2 minutes every 16 trials.",
        "Before the session and after every rest, let the participant wield a reference controller whose real shape matches what they see.",
        "Write one row per trial into responses.csv: participant, controller (the id), start (min or max), repetition, length_mm, width_mm.",
        "Fit a model: `heft fit responses.csv --compare`, then `heft fit responses.csv --family gpr --out my-model.json`.",
    ] {
        let _ = writeln!(s, "1. {step}");
    }
    s
}

//! `heft kit`: the calibration kit — sample controllers to cut, their mass
//! properties, an empty responses sheet and the protocol; `--simulate N`
//! fills the sheet with synthetic responses for demos and tests.

use clap::Args;
use heft::error::Error;
use heft::fabricate::checks::{self, CheckOptions};
use heft::fabricate::{build_part, parse_formats, render};
use heft::kit::{make_kit, KitOptions};
use heft::material::{Catalog, DEFAULT_MATERIAL, DEFAULT_WEIGHT};
use heft::outline::Handle;
use heft::parse::pair as parse_pair;
use heft::perception::synthetic::{simulate, write_csv, SyntheticOptions};
use heft::perception::Model;
use std::fmt::Write as _;
use std::path::PathBuf;

/// Arguments of `heft kit`.
#[derive(Debug, Args)]
pub struct KitArgs {
    /// Output folder.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Number of sample controllers.
    #[arg(long, default_value_t = heft::kit::DEFAULT_COUNT, allow_negative_numbers = true)]
    pub count: usize,
    /// Largest controller LxW in mm (overall length with the handle, width).
    #[arg(
        long,
        value_name = "LxW",
        default_value = "360x290",
        allow_hyphen_values = true
    )]
    pub max_size: String,
    /// Mass limit in g.
    #[arg(long, default_value_t = heft::kit::DEFAULT_MAX_MASS_G, allow_negative_numbers = true)]
    pub max_mass: f64,
    /// Handle WxL in mm.
    #[arg(
        long,
        value_name = "WxL",
        default_value = "30x100",
        allow_hyphen_values = true
    )]
    pub handle_size: String,
    /// Plate material.
    #[arg(long, default_value = DEFAULT_MATERIAL)]
    pub material: String,
    /// Ball weight.
    #[arg(long, default_value = DEFAULT_WEIGHT)]
    pub weight: String,
    /// Seed of the space-filling design (and of --simulate).
    #[arg(long, default_value_t = 1, allow_negative_numbers = true)]
    pub seed: u64,
    /// Candidate layouts to choose from.
    #[arg(long, default_value_t = heft::kit::DEFAULT_CANDIDATES, allow_negative_numbers = true)]
    pub candidates: usize,
    /// Formats per controller (comma separated, or `none`).
    #[arg(long, default_value = "dxf,svg,pdf")]
    pub formats: String,
    /// Fill responses.csv with synthetic data from N simulated participants
    /// (labelled synthetic; the truth is the embedded prior).
    #[arg(long, value_name = "N", allow_negative_numbers = true)]
    pub simulate: Option<usize>,
}

/// Runs `heft kit`.
pub fn run(args: &KitArgs, out: &mut dyn std::io::Write) -> anyhow::Result<()> {
    let (ml, mw) = parse_pair(&args.max_size, "--max-size", "LxW in mm, e.g. 360x290")?;
    let (hw, hl) = parse_pair(&args.handle_size, "--handle-size", "WxL in mm, e.g. 30x100")?;
    let opts = KitOptions {
        count: args.count,
        max_length_mm: ml,
        max_width_mm: mw,
        max_mass_g: args.max_mass,
        handle: Handle {
            width_mm: hw,
            length_mm: hl,
        },
        candidates: args.candidates,
        seed: args.seed,
    };
    if let Some(n) = args.simulate {
        if !(1..=1000).contains(&n) {
            return Err(Error::invalid(
                "--simulate",
                format!("{n} participants: expected 1 to 1000"),
            )
            .into());
        }
    }
    let formats = if args.formats == "none" {
        vec![]
    } else {
        parse_formats(&args.formats)?
    };
    let cat = Catalog::builtin();
    let (material, weight) = cat.plate(&args.material, &args.weight, heft::material::Fit::Glue)?;
    let model = Model::default_model();
    let kit = make_kit(&opts, &material, &weight, &model)?;

    // Render everything first; nothing is written unless all of it succeeds.
    let mut files: Vec<(String, Vec<u8>)> = Vec::new();
    let mut csv = String::from("id,length_mm,width_mm,balls,mass_g,ix_g_mm2,iy_g_mm2,my_g_mm\n");
    for c in &kit {
        let d = &c.design;
        let p = d.mass_properties;
        let _ = writeln!(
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
        let part = build_part(d);
        let mut copts = CheckOptions::for_design(d);
        copts.max_mass_g = opts.max_mass_g;
        let reports = checks::run_all(d, &part, copts);
        if !checks::all_passed(&reports) {
            return Err(Error::Internal(format!(
                "kit controller {} fails a check:\n{}",
                c.id,
                checks::table(&reports)
            ))
            .into());
        }
        files.push((format!("{}/design.json", c.id), d.to_json()?.into_bytes()));
        for (name, bytes) in render(&part, &formats, &heft_formats::ExportOptions::default())? {
            files.push((format!("{}/{name}", c.id), bytes));
        }
    }
    // The features as written (rounded to 7 significant digits) are what fitting will read.
    let responses = match args.simulate {
        Some(n) => {
            let controllers: Vec<(String, [f64; 3])> = kit
                .iter()
                .map(|c| (c.id.clone(), c.design.mass_properties.features()))
                .collect();
            let so = SyntheticOptions {
                participants: n,
                seed: args.seed,
                ..SyntheticOptions::default()
            };
            let rows = simulate(&controllers, model.eval.as_ref(), &so)?;
            let mut buf = Vec::new();
            write_csv(&rows, &so, &model.file.name, &mut buf)?;
            buf
        }
        None => b"participant,controller,start,repetition,length_mm,width_mm\n".to_vec(),
    };
    files.push(("controllers.csv".into(), csv.into_bytes()));
    files.push(("responses.csv".into(), responses));
    files.push((
        "README.md".into(),
        readme(&kit, &opts, args.simulate).into_bytes(),
    ));
    for c in &kit {
        std::fs::create_dir_all(args.out.join(&c.id)).map_err(|source| Error::Write {
            path: args.out.join(&c.id),
            source,
        })?;
    }
    let refs: Vec<(&str, Vec<u8>)> = files.iter().map(|(n, b)| (n.as_str(), b.clone())).collect();
    let written = heft::io::write_all(&args.out, &refs)?;
    writeln!(
        out,
        "heft kit: {} controllers (min spacing {:.2} in standardized log features)",
        kit.len(),
        heft::kit::min_spacing(
            &kit.iter()
                .map(|c| c.design.mass_properties)
                .collect::<Vec<_>>()
        )
    )?;
    writeln!(
        out,
        "{:<4} {:>7} {:>7} {:>5} {:>8} {:>12} {:>12} {:>10}",
        "id", "L mm", "W mm", "balls", "mass g", "Ix g·mm²", "Iy g·mm²", "My g·mm"
    )?;
    for c in &kit {
        let d = &c.design;
        let p = d.mass_properties;
        writeln!(
            out,
            "{:<4} {:>7.0} {:>7.0} {:>5} {:>8.1} {:>12.4e} {:>12.4e} {:>10.4e}",
            c.id,
            c.plate_mm[0],
            c.plate_mm[1],
            d.cut.balls.len(),
            p.mass_g,
            p.ix_g_mm2,
            p.iy_g_mm2,
            p.my_g_mm
        )?;
    }
    writeln!(
        out,
        "  wrote      {} files under {}",
        written.len(),
        args.out.display()
    )?;
    if args.simulate.is_some() {
        writeln!(
            out,
            "  responses.csv holds SYNTHETIC data (simulated participants), not measurements"
        )?;
    }
    Ok(())
}

fn readme(kit: &[heft::kit::KitController], o: &KitOptions, simulate: Option<usize>) -> String {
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
    if let Some(n) = simulate {
        let _ = writeln!(s, "**`responses.csv` holds SYNTHETIC data from {n} simulated participants (seed {}), generated from the \
            embedded prior with participant bias and trial noise. It is for trying `heft fit`, not a measurement.**\n", o.seed);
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

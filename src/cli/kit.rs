//! `heft kit`: the calibration kit of the application ([`heft::app::kit`]) —
//! sample controllers to cut, their mass properties, an empty responses
//! sheet and the protocol; `--simulate N` fills the sheet with synthetic
//! responses for demos and tests. The flags in, the files and the table out.

use clap::Args;
use heft::app::kit::{kit, KitSpec};
use heft::error::Field;
use heft::fabricate::parse_formats;
use heft::kit::KitOptions;
use heft::material::{DEFAULT_MATERIAL, DEFAULT_WEIGHT};
use heft::outline::Handle;
use heft::parse::pair as parse_pair;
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
    /// Add half as many controllers again whose centre of mass is off the handle axis (balls right of it), and an offset_mm column to the responses, for fitting the offset output
    #[arg(long)]
    pub asymmetric: bool,
}

/// Runs `heft kit`.
pub fn run(args: &KitArgs, out: &mut dyn std::io::Write) -> anyhow::Result<()> {
    let (ml, mw) = parse_pair(&args.max_size, Field::MaxSize, "LxW in mm, e.g. 360x290")?;
    let (hw, hl) = parse_pair(&args.handle_size, "--handle-size", "WxL in mm, e.g. 30x100")?;
    let spec = KitSpec {
        options: KitOptions {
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
            asymmetric: args.asymmetric,
        },
        material: args.material.clone(),
        weight: args.weight.clone(),
        formats: if args.formats == "none" {
            vec![]
        } else {
            parse_formats(&args.formats)?
        },
        simulate: args.simulate,
    };
    let made = kit(&spec)?;
    for w in &made.warnings {
        eprintln!("heft: warning: {w}");
    }
    let refs: Vec<(&str, Vec<u8>)> = made
        .files
        .iter()
        .map(|(n, b)| (n.as_str(), b.clone()))
        .collect();
    let written = heft::io::write_set(&args.out, &refs, None)?;
    writeln!(
        out,
        "heft kit: {} controllers (min spacing {:.2} in standardized log features)",
        made.controllers.len(),
        made.min_spacing
    )?;
    writeln!(
        out,
        "{:<4} {:>7} {:>7} {:>5} {:>8} {:>12} {:>12} {:>10}",
        "id", "L mm", "W mm", "balls", "mass g", "Ix g·mm²", "Iy g·mm²", "My g·mm"
    )?;
    for c in &made.controllers {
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

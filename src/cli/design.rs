//! `heft design`.

use crate::design::grid::GridOptions;
use crate::design::{self, DesignOptions, DesignRequest, DesignRun, Rounding};
use crate::error::Result;
use crate::material::{Catalog, DEFAULT_MATERIAL, DEFAULT_WEIGHT};
use crate::perception::Model;
use crate::target::{parse_pair, Handle, Outline, ShapeSize};
use clap::{Args, ValueEnum};
use std::path::PathBuf;

/// Rounding of weight placement on the command line.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum RoundingArg {
    /// The paper's threshold at 0.5.
    Threshold,
    /// Threshold, then local search over flips.
    LocalSearch,
}

/// What defines a design (shared by `design` and `bench`).
#[derive(Debug, Clone, Args)]
pub struct DesignInputs {
    /// Target perceived size LxW in mm (length from the handle centre along +y, full width).
    #[arg(long, value_name = "LxW", allow_hyphen_values = true)]
    pub target_size: String,
    /// Controller outline: a built-in name (paper-frame, paper-sample) or a .json/.svg file.
    #[arg(long, value_name = "NAME|FILE", default_value = "paper-frame")]
    pub outline: String,
    /// Handle size WxL in mm, overriding the outline's.
    #[arg(long, value_name = "WxL")]
    pub handle_size: Option<String>,
    /// Plate material.
    #[arg(long, default_value = DEFAULT_MATERIAL)]
    pub material: String,
    /// Ball weight.
    #[arg(long, default_value = DEFAULT_WEIGHT)]
    pub weight: String,
    /// TOML file of extra materials and weights.
    #[arg(long, value_name = "FILE")]
    pub materials: Option<PathBuf>,
    /// Perception model JSON file (default: the embedded dynamic-touch prior).
    #[arg(long, value_name = "FILE")]
    pub model: Option<PathBuf>,
    /// Shape weight w_S of the cost, 1/mm².
    #[arg(long, allow_negative_numbers = true, default_value_t = crate::design::cost::DEFAULT_W_SHAPE)]
    pub w_shape: f64,
    /// Mass weight w_m of the cost, 1/g.
    #[arg(long, allow_negative_numbers = true, default_value_t = crate::design::cost::DEFAULT_W_MASS)]
    pub w_mass: f64,
    /// Mass limit in g (a constraint of the optimization).
    #[arg(long, allow_negative_numbers = true, default_value_t = crate::design::pipeline::DEFAULT_MAX_MASS_G)]
    pub max_mass: f64,
    /// Smallest carved square that is cut, mm.
    #[arg(long, allow_negative_numbers = true, default_value_t = crate::design::pipeline::DEFAULT_MIN_FEATURE_MM)]
    pub min_feature: f64,
    /// Margin from the outline and the handle to every cell, mm.
    #[arg(long, allow_negative_numbers = true, default_value_t = crate::design::grid::DEFAULT_MARGIN_MM)]
    pub margin: f64,
    /// How the continuous weight placement becomes balls.
    #[arg(long, value_enum, default_value = "local-search")]
    pub rounding: RoundingArg,
}

/// Arguments of `heft design`.
#[derive(Debug, Args)]
pub struct DesignArgs {
    /// What to design.
    #[command(flatten)]
    pub inputs: DesignInputs,
    /// Output folder for design.json and preview.svg.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Also write fabrication files, comma separated: dxf, svg, stl, 3mf, pdf, or all.
    #[arg(long)]
    pub formats: Option<String>,
    /// Export flags (with --formats).
    #[command(flatten)]
    pub export: super::export::ExportFlags,
}

/// Resolves the inputs and runs the design pipeline.
pub fn design_from(inputs: &DesignInputs, min_web_mm: Option<f64>) -> Result<DesignRun> {
    let target = ShapeSize::parse(&inputs.target_size, "--target-size")?;
    let handle = match &inputs.handle_size {
        Some(s) => {
            let (w, l) = parse_pair(s, "--handle-size", "WxL in mm, e.g. 30x100")?;
            Some(Handle {
                width_mm: w,
                length_mm: l,
            })
        }
        None => None,
    };
    let outline = Outline::resolve(&inputs.outline, handle)?;
    let catalog = match &inputs.materials {
        Some(p) => Catalog::with_user_file(p)?,
        None => Catalog::builtin(),
    };
    let material = catalog.material(&inputs.material)?;
    let weight = catalog.weight(&inputs.weight)?;
    let (model, model_source) = match &inputs.model {
        Some(p) => (Model::load(p)?, p.display().to_string()),
        None => (Model::default_prior(), "embedded".to_string()),
    };
    let options = DesignOptions {
        w_shape: inputs.w_shape,
        w_mass: inputs.w_mass,
        max_mass_g: inputs.max_mass,
        min_feature_mm: inputs.min_feature,
        grid: GridOptions {
            margin_mm: inputs.margin,
            ..GridOptions::default()
        },
        rounding: match inputs.rounding {
            RoundingArg::Threshold => Rounding::Threshold,
            RoundingArg::LocalSearch => Rounding::LocalSearch,
        },
        min_web_mm: min_web_mm.unwrap_or(crate::design::webs::DEFAULT_MIN_WEB_MM),
        ..DesignOptions::default()
    };
    design::run(&DesignRequest {
        target,
        outline: &outline,
        material,
        weight,
        model: &model,
        model_source,
        options,
    })
}

/// Runs `heft design`.
pub fn run(args: &DesignArgs, out: &mut dyn std::io::Write) -> anyhow::Result<()> {
    let formats = args
        .formats
        .as_deref()
        .map(super::export::formats)
        .transpose()?;
    let run = design_from(&args.inputs, args.export.check.min_web)?;
    let json = run.design.to_json();
    let preview = crate::preview::render(&run.design);
    let written = crate::io::write_all(
        &args.out,
        &[
            ("design.json", json.into_bytes()),
            ("preview.svg", preview.into_bytes()),
        ],
    )?;
    write!(
        out,
        "{}",
        crate::report::render(&run.design, Some(&run.timings))
    )?;
    for p in written {
        writeln!(out, "  wrote      {}", p.display())?;
    }
    if let Some(formats) = formats {
        for p in
            super::export::check_and_write(&run.design, &formats, &args.out, &args.export, out)?
        {
            writeln!(out, "  wrote      {}", p.display())?;
        }
    }
    Ok(())
}

//! `heft plot`: a model's perceived length and width over two of the three
//! features with the third held fixed (the paper's Figure 7), as an SVG of
//! two heat maps (three for a model with an offset output: the centre of
//! mass's felt distance along the axis), with the kit's controllers as points.

use clap::{Args, ValueEnum};
use heft::perception::data::load_controllers;
use heft::perception::Model;
use heft::plot::{render, Feature};
use std::path::PathBuf;

/// A feature on the command line.
#[derive(Debug, Clone, Copy, ValueEnum, PartialEq, Eq)]
pub enum FeatureArg {
    /// I_x, g·mm².
    Ix,
    /// I_y, g·mm².
    Iy,
    /// M_y, g·mm.
    My,
}

/// Arguments of `heft plot`.
#[derive(Debug, Args)]
pub struct PlotArgs {
    /// The model JSON.
    pub model: PathBuf,
    /// Output SVG.
    #[arg(long, value_name = "FILE")]
    pub out: PathBuf,
    /// Feature on the horizontal axis.
    #[arg(long, value_enum, default_value = "ix")]
    pub x: FeatureArg,
    /// Feature on the vertical axis.
    #[arg(long, value_enum, default_value = "iy")]
    pub y: FeatureArg,
    /// Value of the third feature (default: the median of the controllers, or of the model's data).
    #[arg(long, allow_negative_numbers = true)]
    pub fixed: Option<f64>,
    /// controllers.csv whose controllers are drawn as points and set the ranges.
    #[arg(long, value_name = "FILE")]
    pub controllers: Option<PathBuf>,
}

impl From<FeatureArg> for Feature {
    fn from(f: FeatureArg) -> Feature {
        match f {
            FeatureArg::Ix => Feature::Ix,
            FeatureArg::Iy => Feature::Iy,
            FeatureArg::My => Feature::My,
        }
    }
}

/// Runs `heft plot`.
pub fn run(args: &PlotArgs, out: &mut dyn std::io::Write) -> anyhow::Result<()> {
    let model = Model::resolve(&args.model)?.0;
    let points: Vec<(String, [f64; 3])> = match &args.controllers {
        Some(p) => load_controllers(p)?.into_iter().collect(),
        None => vec![],
    };
    let svg = render(&model, &points, args.x.into(), args.y.into(), args.fixed)?;
    heft::io::write_atomic(&args.out, |w| w.write_all(svg.as_bytes()))?;
    writeln!(
        out,
        "heft plot: {} [{}]\n  wrote      {}",
        model.file.name,
        model.file.family,
        args.out.display()
    )?;
    Ok(())
}

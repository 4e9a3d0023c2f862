//! The command line: one file per subcommand.

pub mod check;
pub mod deform;
pub mod design;
pub mod errors;
pub mod export;
pub mod fit;
pub mod inputs;
pub mod kit;
pub mod model;
pub mod plot;
pub mod serve;
pub mod study;
pub mod templates;

use clap::{Parser, Subcommand};

/// heft: design hand-held VR controllers that feel like the virtual object.
#[derive(Debug, Parser)]
#[command(name = "heft", version, about, long_about = None)]
pub struct Cli {
    /// The subcommand.
    #[command(subcommand)]
    pub command: Command,
}

/// Subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Design a controller: report, design.json and preview.svg.
    Design(design::DesignArgs),
    /// Deform a target's outline into the bound (BBW) and write it.
    Deform(deform::DeformArgs),
    /// Check a design.json for manufacturability (exit 3 when a check fails).
    Check(check::CheckArgs),
    /// Write the fabrication files of a design.json: DXF, SVG, STL, 3MF, PDF.
    Export(export::ExportArgs),
    /// Make the calibration kit: sample controllers, their mass properties, the protocol.
    Kit(kit::KitArgs),
    /// Fit a perception model to responses.csv, or compare the families.
    Fit(fit::FitArgs),
    /// Plot a model's perceived length and width over two features (SVG).
    Plot(plot::PlotArgs),
    /// List the built-in targets and outlines with their sizes.
    Templates,
    /// Show perception models: the embedded default, the families.
    Model(model::ModelArgs),
    /// The designer in the browser: pick a target, drag the bound, download the files.
    Serve(serve::ServeArgs),
    /// People in the loop: the perception experiment and the user study (new, simulate, report).
    Study(study::StudyArgs),
}

/// Runs a parsed command line, writing to `out`.
pub fn run(cli: Cli, out: &mut dyn std::io::Write) -> anyhow::Result<()> {
    match cli.command {
        Command::Design(a) => design::run(&a, out),
        Command::Deform(a) => deform::run(&a, out),
        Command::Check(a) => check::run(&a, out),
        Command::Export(a) => export::run(&a, out),
        Command::Templates => templates::run(out),
        Command::Kit(a) => kit::run(&a, out),
        Command::Fit(a) => fit::run(&a, out),
        Command::Plot(a) => plot::run(&a, out),
        Command::Model(a) => model::run(&a, out),
        Command::Serve(a) => serve::run(&a, out),
        Command::Study(a) => study::run(&a, out),
    }
}

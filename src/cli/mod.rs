//! The command line: one file per subcommand.

pub mod bench;
pub mod bench_check;
pub mod bench_deform;
pub mod bench_fit;
pub mod bench_serve;
pub mod bench_session;
pub mod check;
pub mod deform;
pub mod design;
pub mod export;
pub mod fit;
pub mod kit;
pub mod model;
pub mod plot;
pub mod serve;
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
    /// Time fitting every family (and its cross-validation) to responses.csv.
    BenchFit(bench_fit::BenchFitArgs),
    /// Time `heft design` per stage over repeated runs.
    Bench(bench::BenchArgs),
    /// Time loading a target and its cage deformation over repeated runs.
    BenchDeform(bench_deform::BenchDeformArgs),
    /// Time the manufacturability checks on synthetic plates of growing cell counts.
    BenchCheck(bench_check::BenchCheckArgs),
    /// Time re-designs in a session (cached grid and region, warm start) over target changes
    BenchSession(bench_session::BenchSessionArgs),
    /// Time the designer's re-designs through the real server (target and bound changes).
    BenchServe(bench_serve::BenchServeArgs),
    /// Show perception models: the embedded default, the families.
    Model(model::ModelArgs),
    /// The designer in the browser: pick a target, drag the bound, download the files.
    Serve(serve::ServeArgs),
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
        Command::Bench(a) => bench::run(&a, out),
        Command::BenchFit(a) => bench_fit::run(&a, out),
        Command::BenchDeform(a) => bench_deform::run(&a, out),
        Command::BenchCheck(a) => bench_check::run(&a, out),
        Command::BenchSession(a) => bench_session::run_bench(&a, out),
        Command::BenchServe(a) => bench_serve::run(&a, out),
        Command::Model(a) => model::run(&a, out),
        Command::Serve(a) => serve::run(&a, out),
    }
}

/// A value of the library's errors, spelled as the flag that gives it.
pub fn flag(field: &heft::Field) -> &str {
    use heft::Field as F;
    match field {
        F::TargetSize => "--target-size",
        F::Target => "--target",
        F::Outline => "--outline",
        F::Bound => "--bound",
        F::MaxSize => "--max-size",
        F::Deform => "--deform",
        F::Handle => "--handle",
        F::HandleNode => "--handle-node",
        F::Normal => "--normal",
        F::Units => "--units",
        F::MaxMass => "--max-mass",
        F::WShape => "--w-shape",
        F::WMass => "--w-mass",
        F::MinFeature => "--min-feature",
        F::MinWeb => "--min-web",
        F::Margin => "--margin",
        F::Tolerance => "--tolerance-mm",
        F::Fit => "--fit",
        F::Kerf => "--kerf",
        F::Bed => "--bed",
        F::Printer => "--printer",
        F::Formats => "--formats",
        F::Count => "--count",
        F::Participants => "--participants",
        F::Repetitions => "--repetitions",
        F::Noise => "--noise",
        F::BiasShare => "--bias-share",
        F::Address => "--addr",
        // Values no flag of the command line sets.
        F::MaxCarveRatio | F::CellSize | F::MaxIterations | F::Other(_) => field.name(),
    }
}

/// An error as the command line tells it: every cause of the chain, a
/// value of the library named by its flag ([`flag`]).
pub fn describe(e: &anyhow::Error) -> String {
    e.chain()
        .map(|cause| match cause.downcast_ref::<heft::Error>() {
            Some(heft::Error::InvalidInput { field, message }) => {
                format!("invalid {}: {message}", flag(field))
            }
            _ => cause.to_string(),
        })
        .collect::<Vec<_>>()
        .join(": ")
}

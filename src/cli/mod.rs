//! The command line: one file per subcommand.

pub mod bench;
pub mod check;
pub mod design;
pub mod export;
pub mod model;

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
    /// Check a design.json for manufacturability (exit 1 when a check fails).
    Check(check::CheckArgs),
    /// Write the fabrication files of a design.json: DXF, SVG, STL, 3MF, PDF.
    Export(export::ExportArgs),
    /// Time `heft design` per stage over repeated runs.
    Bench(bench::BenchArgs),
    /// Show perception models: the embedded default, the families.
    Model(model::ModelArgs),
}

/// Runs a parsed command line, writing to `out`.
pub fn run(cli: Cli, out: &mut dyn std::io::Write) -> anyhow::Result<()> {
    match cli.command {
        Command::Design(a) => design::run(&a, out),
        Command::Check(a) => check::run(&a, out),
        Command::Export(a) => export::run(&a, out),
        Command::Bench(a) => bench::run(&a, out),
        Command::Model(a) => model::run(&a, out),
    }
}

//! `heft model`: prints the embedded default model or lists the families.

use clap::{Args, Subcommand};
use heft::perception::{prior, FAMILIES};

/// Arguments of `heft model`.
#[derive(Debug, Args)]
pub struct ModelArgs {
    /// What to show.
    #[command(subcommand)]
    pub what: ModelCommand,
}

/// `heft model` subcommands.
#[derive(Debug, Subcommand)]
pub enum ModelCommand {
    /// Print the embedded default model (the dynamic-touch prior) as JSON.
    Default,
    /// Derive the prior from scratch and print it (equals `default`).
    DerivePrior,
    /// List the model families.
    Families,
}

/// Runs `heft model`.
pub fn run(args: &ModelArgs, out: &mut dyn std::io::Write) -> anyhow::Result<()> {
    match args.what {
        ModelCommand::Default => write!(out, "{}", prior::EMBEDDED_PRIOR_JSON)?,
        ModelCommand::DerivePrior => write!(out, "{}", prior::derive_json()?)?,
        ModelCommand::Families => {
            for f in FAMILIES {
                writeln!(out, "{:<10} {}", f.name, f.summary)?;
            }
        }
    }
    Ok(())
}

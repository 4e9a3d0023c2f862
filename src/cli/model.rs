//! `heft model`: prints the built-in models, their derivations, the
//! families, and the paper's user study simulated.

use clap::{Args, Subcommand};
use heft::app::table3::{self, Table3Options};
use heft::perception::{prior, BUILTIN_MODELS, FAMILIES};
use std::path::PathBuf;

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
    /// Print the default model (the paper-consistent prior) as JSON.
    Default,
    /// Print a built-in model as JSON: paper-consistent or true-size.
    Show {
        /// The built-in model's name.
        name: String,
    },
    /// List the built-in models.
    List,
    /// Derive the true-size prior from scratch and print it (equals `show true-size`).
    DerivePrior,
    /// Derive the paper-consistent prior from the paper's facts and print it
    /// (equals `default`).
    DerivePaperPrior,
    /// Simulate the paper's user study (Table 3) with the test controllers
    /// designed under the model, and print it beside the paper's.
    Table3(Table3Args),
    /// List the model families.
    Families,
}

/// Arguments of `heft model table3`.
#[derive(Debug, Args)]
pub struct Table3Args {
    /// Simulated participants.
    #[arg(long, default_value_t = table3::DEFAULT_PARTICIPANTS)]
    pub participants: usize,
    /// Repetitions of each shape per participant (the paper's 4).
    #[arg(long, default_value_t = table3::DEFAULT_REPETITIONS)]
    pub repetitions: usize,
    /// Seed of the simulation.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Share of the judgement's variance that is a participant's bias, 0 to 1.
    #[arg(long, default_value_t = table3::DEFAULT_BIAS_SHARE)]
    pub bias_share: f64,
    /// Perception model: a built-in name or a model JSON file (default: the default model).
    #[arg(long, value_name = "NAME|FILE")]
    pub model: Option<PathBuf>,
}

/// Runs `heft model`.
pub fn run(args: &ModelArgs, out: &mut dyn std::io::Write) -> anyhow::Result<()> {
    match &args.what {
        ModelCommand::Default => write!(out, "{}", BUILTIN_MODELS[0].json)?,
        ModelCommand::Show { name } => {
            let b = BUILTIN_MODELS
                .iter()
                .find(|b| b.name == name)
                .ok_or_else(|| heft::Error::UnknownName {
                    kind: "built-in model",
                    name: name.clone(),
                    known: BUILTIN_MODELS
                        .iter()
                        .map(|b| b.name)
                        .collect::<Vec<_>>()
                        .join(", "),
                })?;
            write!(out, "{}", b.json)?;
        }
        ModelCommand::List => {
            for b in BUILTIN_MODELS {
                writeln!(out, "{:<17} {}", b.name, b.summary)?;
            }
        }
        ModelCommand::DerivePrior => write!(out, "{}", prior::derive_json()?)?,
        ModelCommand::DerivePaperPrior => {
            write!(out, "{}", heft::app::paper_prior::derive_json()?)?;
        }
        ModelCommand::Table3(a) => {
            let o = Table3Options {
                participants: a.participants,
                repetitions: a.repetitions,
                seed: a.seed,
                bias_share: a.bias_share,
                model: a.model.clone(),
                ..Table3Options::default()
            };
            let t = table3::simulate(&o)?;
            write!(out, "{}", table3::render(&t, &o))?;
        }
        ModelCommand::Families => {
            for f in FAMILIES {
                writeln!(out, "{:<10} {}", f.name, f.summary)?;
            }
        }
    }
    Ok(())
}

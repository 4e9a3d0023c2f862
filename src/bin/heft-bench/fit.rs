//! `heft-bench fit`: times fitting every family to a data set, and its
//! leave-one-controller-out cross-validation, over repeated runs.

use crate::design::summary;
use clap::Args;
use heft::perception::data::load_responses;
use heft::perception::fit::{cross_validate, FITTERS};
use std::path::PathBuf;
use std::time::{Duration, Instant};

/// Arguments of `heft-bench fit`.
#[derive(Debug, Args)]
pub struct BenchFitArgs {
    /// responses.csv.
    pub responses: PathBuf,
    /// controllers.csv (default: beside responses.csv).
    #[arg(long, value_name = "FILE")]
    pub controllers: Option<PathBuf>,
    /// Timed runs.
    #[arg(long, default_value_t = 5, allow_negative_numbers = true)]
    pub runs: usize,
}

/// Runs `heft-bench fit`.
pub fn run(args: &BenchFitArgs, out: &mut dyn std::io::Write) -> anyhow::Result<()> {
    anyhow::ensure!(
        (1..=1000).contains(&args.runs),
        "--runs {}: expected 1 to 1000",
        args.runs
    );
    let data = load_responses(&args.responses, args.controllers.as_deref())?;
    let x: Vec<[f64; 3]> = data.trials.iter().map(|t| t.features).collect();
    let y: Vec<[f64; 2]> = data.trials.iter().map(|t| t.size_mm).collect();
    writeln!(
        out,
        "heft-bench fit: {} trials, {} controllers, {} runs",
        data.trials.len(),
        data.controllers().len(),
        args.runs
    )?;
    writeln!(
        out,
        "{:<12} {:>14} {:>14} {:>18}",
        "family", "fit median ms", "fit max ms", "fit + LOO median ms"
    )?;
    let mut all = Vec::new();
    for f in FITTERS {
        let (mut fit, mut cv) = (Vec::<Duration>::new(), Vec::<Duration>::new());
        for _ in 0..args.runs {
            let t = Instant::now();
            std::hint::black_box((f.fit)(&x, &y)?);
            let fitted = t.elapsed();
            fit.push(fitted);
            let t = Instant::now();
            std::hint::black_box(cross_validate(f, &data)?);
            cv.push(t.elapsed() + fitted);
        }
        let (fm, _, fx) = summary(fit);
        let (cm, _, _) = summary(cv.clone());
        all.push(cm);
        writeln!(out, "{:<12} {fm:>14.2} {fx:>14.2} {cm:>18.2}", f.name)?;
    }
    writeln!(out, "{:<12} {:>48.2}", "all", all.iter().sum::<f64>())?;
    Ok(())
}

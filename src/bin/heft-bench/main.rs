//! `heft-bench`: the benchmarks of heft, apart from the product binary.
//! Each times one part over repeated runs and prints the median, minimum
//! and maximum: a whole design per stage and each format (`design`), fitting
//! (`fit`), loading and deforming a target (`deform`), the checks on plates
//! of growing cell counts (`check`), re-designs in a session (`session`) and
//! through the real server (`serve`) and many sessions at once (`load`), importing generated scans (`import`),
//! the structural analysis of a swung plate (`structure`), "what it would
//! take" for unreachable targets (`takes`). It takes the design flags of `heft
//! design` (the same source, `src/cli/inputs.rs`). Exit codes as `heft`'s:
//! 0 success, 1 a failure inside heft, 2 a user's mistake.

/// mimalloc keeps freed pages for the next allocation: an analysis's
/// large vectors are faulted in once, not at every allocation.
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

#[allow(dead_code)] // heft-bench uses a part of the design flags' helpers
#[path = "../../cli/inputs.rs"]
mod inputs;

#[path = "../../cli/errors.rs"]
mod errors;

mod check;
mod deform;
mod design;
mod fit;
mod import;
mod load;
mod serve;
mod session;
mod structure;
mod takes;

use clap::{Parser, Subcommand};
use std::io::Write as _;
use std::process::ExitCode;

/// heft-bench: time heft's design, fitting, deformation, checks and server.
#[derive(Debug, Parser)]
#[command(name = "heft-bench", version)]
struct Cli {
    /// The benchmark.
    #[command(subcommand)]
    command: Command,
}

/// Benchmarks.
#[derive(Debug, Subcommand)]
enum Command {
    /// Time `heft design` per stage over repeated runs, then each format.
    Design(design::BenchArgs),
    /// Time fitting every family (and its cross-validation) to responses.csv.
    Fit(fit::BenchFitArgs),
    /// Time loading a target and its cage deformation over repeated runs.
    Deform(deform::BenchDeformArgs),
    /// Time the manufacturability checks on synthetic plates of growing cell counts.
    Check(check::BenchCheckArgs),
    /// Time re-designs in a session (cached grid and region, warm start) over target changes.
    Session(session::BenchSessionArgs),
    /// Time the designer's re-designs through the real server (target and bound changes).
    Serve(serve::BenchServeArgs),
    /// Many sessions designing at once through the real server: throughput and latencies.
    Load(load::BenchLoadArgs),
    /// Time the structural analysis of a design's swung plate, per step.
    Structure(structure::BenchStructureArgs),
    /// Time "what it would take" for targets an outline cannot reach.
    Takes(takes::BenchTakesArgs),
    /// Time importing generated scans of growing triangle counts (time, peak memory, slope).
    Import(import::BenchImportArgs),
    /// Import one STL and print its measures (one process per import of `import`).
    #[command(hide = true)]
    ImportOne(import::ImportOneArgs),
}

/// The 1-minute load average over which a run's figures are flagged:
/// another process shared the machine's cores while it was measured.
pub const QUIET_LOAD: f64 = 1.0;

/// The load averages when the run began (read once, before any work).
static BEFORE: std::sync::OnceLock<Option<[f64; 3]>> = std::sync::OnceLock::new();

/// The 1-, 5- and 15-minute load averages of `/proc/loadavg`.
fn read_load() -> Option<[f64; 3]> {
    let text = std::fs::read_to_string("/proc/loadavg").ok()?;
    let mut v = text.split_whitespace().map(|w| w.parse::<f64>().ok());
    Some([v.next()??, v.next()??, v.next()??])
}

/// The load averages before the run (1, 5 and 15 minutes), as every
/// benchmark prints them beside its medians.
pub fn load_average() -> String {
    match BEFORE.get_or_init(read_load) {
        Some([a, b, c]) => format!("{a:.2} {b:.2} {c:.2}"),
        None => "unknown".into(),
    }
}

/// Whether the machine was busy before the run (1-minute load over
/// [`QUIET_LOAD`]).
fn busy() -> bool {
    BEFORE
        .get_or_init(read_load)
        .is_some_and(|[one, _, _]| one > QUIET_LOAD)
}

/// The line every benchmark ends with: the load before it ran, and a
/// warning when that was over [`QUIET_LOAD`].
fn load_line() -> String {
    let warning = if busy() {
        format!(
            "; over {QUIET_LOAD}: another process shared the cores, so the figures may be inflated"
        )
    } else {
        String::new()
    };
    format!("load average {} before the run{warning}", load_average())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    // One import of `heft-bench import`'s own child processes: its output
    // is read by the parent, which reports the load.
    let child = matches!(cli.command, Command::ImportOne(_));
    // The load is read now, before any work.
    BEFORE.get_or_init(read_load);
    if busy() && !child {
        eprintln!("heft-bench: warning: {}", load_line());
    }
    let stdout = std::io::stdout();
    let out = &mut stdout.lock();
    let done = errors::catching_panics(|| match cli.command {
        Command::Design(a) => design::run(&a, out),
        Command::Fit(a) => fit::run(&a, out),
        Command::Deform(a) => deform::run(&a, out),
        Command::Check(a) => check::run(&a, out),
        Command::Session(a) => session::run_bench(&a, out),
        Command::Serve(a) => serve::run(&a, out),
        Command::Load(a) => load::run(&a, out),
        Command::Import(a) => import::run(&a, out),
        Command::Structure(a) => structure::run(&a, out),
        Command::Takes(a) => takes::run(&a, out),
        Command::ImportOne(a) => import::run_one(&a, out),
    });
    let done = done.and_then(|()| {
        if !child {
            writeln!(out, "{}", load_line())?;
        }
        Ok(())
    });
    match done {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("heft-bench: error: {}", errors::describe(&e));
            let user = e
                .downcast_ref::<heft::Error>()
                .is_some_and(|h| h.is_user_error());
            ExitCode::from(if user { 2 } else { 1 })
        }
    }
}

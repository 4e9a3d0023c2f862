//! The `heft` binary: parse, run, map errors to exit codes: 0 success, 1 a
//! failure inside heft, 2 a user's mistake, 3 failed manufacturability
//! checks.

/// mimalloc keeps freed pages for the next allocation: an analysis's
/// large vectors are faulted in once, not at every allocation.
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

mod cli;

use clap::Parser;
use std::process::ExitCode;

/// A failure inside heft (a bug, or a solver that did not converge).
const EXIT_INTERNAL: u8 = 1;
/// A mistake in the input: a flag, a file, a field or a line, named.
const EXIT_USER_ERROR: u8 = 2;
/// The design was made but failed a manufacturability check.
const EXIT_CHECKS_FAILED: u8 = 3;

fn main() -> ExitCode {
    let cli = cli::Cli::parse();
    let stdout = std::io::stdout();
    let result = cli::errors::catching_panics(|| cli::run(cli, &mut stdout.lock()));
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("heft: error: {}", cli::errors::describe(&e));
            let user = e
                .downcast_ref::<heft::Error>()
                .is_some_and(|h| h.is_user_error());
            let checks = e.downcast_ref::<cli::check::ChecksFailed>().is_some();
            ExitCode::from(match (checks, user) {
                (true, _) => EXIT_CHECKS_FAILED,
                (false, true) => EXIT_USER_ERROR,
                (false, false) => EXIT_INTERNAL,
            })
        }
    }
}

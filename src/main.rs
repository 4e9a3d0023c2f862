//! The `heft` binary: parse, run, map errors to exit codes: 0 success, 1 a
//! failure inside heft, 2 a user's mistake, 3 failed manufacturability
//! checks.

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
    // A panic is a bug in heft: its place and message are kept (not printed
    // as a panic with a backtrace) and reported as an internal error.
    let panicked = std::sync::Arc::new(std::sync::Mutex::new(String::new()));
    {
        let panicked = std::sync::Arc::clone(&panicked);
        std::panic::set_hook(Box::new(move |info| {
            if let Ok(mut m) = panicked.lock() {
                *m = info.to_string();
            }
        }));
    }
    let stdout = std::io::stdout();
    let run = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        cli::run(cli, &mut stdout.lock())
    }));
    let result = run.unwrap_or_else(|_| {
        let what = panicked.lock().map(|m| m.clone()).unwrap_or_default();
        Err(anyhow::Error::new(heft::Error::Internal(format!(
            "heft stopped on an unexpected condition ({}); please report it with the command and its inputs",
            what.lines().next().unwrap_or("no message")
        ))))
    });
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

//! The `heft` binary: parse, run, map errors to exit codes (2 for a user's
//! mistake, 1 for a failure inside heft).

mod cli;

use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = cli::Cli::parse();
    let stdout = std::io::stdout();
    match cli::run(cli, &mut stdout.lock()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("heft: error: {e:#}");
            let user = e
                .downcast_ref::<heft::Error>()
                .is_some_and(|h| h.is_user_error());
            ExitCode::from(if user { 2 } else { 1 })
        }
    }
}

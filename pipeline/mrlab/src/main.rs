//! `mrlab`: the command-line front end. It parses arguments, resolves them into settings,
//! calls the stage libraries and maps errors to exit codes (0 success, 2 bad input or usage,
//! 1 anything else). All numerical work lives in the `mrlab-*` library crates.

mod cli;
mod commands;
mod output;
mod progress;

use std::process::ExitCode;

use clap::Parser as _;

fn main() -> ExitCode {
    let cli = match cli::Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            // clap prints help/version to stdout (exit 0) and usage errors to stderr (exit 2)
            let code = e.exit_code();
            let _ = e.print();
            return ExitCode::from(u8::try_from(code).unwrap_or(2));
        }
    };
    match commands::run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(failure) => {
            eprintln!("error: {}", output::chain_text(&failure.error));
            ExitCode::from(failure.code)
        }
    }
}

//! `granular`: event-driven simulation and coarse-grained cluster dynamics of the
//! one-dimensional freely cooling granular gas.

mod cli;
mod commands;
mod failure;
mod presets;
mod progress;

use std::process::ExitCode;

fn main() -> ExitCode {
    match cli::main() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            let (code, msg) = failure::report(&e);
            eprintln!("{msg}");
            ExitCode::from(code)
        }
    }
}

//! `granular`: event-driven simulation and coarse-grained cluster dynamics of the
//! one-dimensional freely cooling granular gas.
//!
//! The binary is glue: [`cli`] parses the flags, each command in [`commands`] resolves
//! its flags into a plan of the library API (`granular_api`), executes it and prints
//! what it did.

#[macro_use]
mod out;

mod cli;
mod commands;
mod failure;
mod flags;

use std::process::ExitCode;

fn main() -> ExitCode {
    let code = match cli::main() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            let (code, msg) = failure::report(&e);
            errln!("{msg}");
            ExitCode::from(code)
        }
    };
    match out::finish() {
        Some(e) => {
            errln!("granular: writing standard output: {e}");
            // a command that failed keeps its own code
            if code == ExitCode::SUCCESS {
                ExitCode::FAILURE
            } else {
                code
            }
        }
        None => code,
    }
}

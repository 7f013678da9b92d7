//! Command-line flags (first stage) and dispatch to the commands (second stage).

use crate::commands;
use crate::failure::input;
use crate::flags::FlagError;
use clap::error::{ContextKind, ContextValue};
use clap::{Arg, CommandFactory, FromArgMatches, Parser, Subcommand};
use std::num::{IntErrorKind, ParseIntError};

/// Event-driven simulation of the 1D freely cooling granular gas and its coarse-grained
/// cluster dynamics (Shinde, Das & Rajesh).
#[derive(Debug, Parser)]
#[command(name = "granular", version, about, long_about = None, propagate_version = true)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run an ensemble study (the main job); a bare `granular run` runs the `quick` preset.
    Run(commands::run::Args),
    /// Run one realization and report collisions, speed and energy.
    Simulate(commands::simulate::Args),
    /// Draw the trajectories of one realization (position across, time up) as a PNG.
    Spacetime(commands::spacetime::Args),
    /// Combine shard run directories into one run directory.
    Merge(commands::merge::Args),
    /// Write Slurm batch scripts for a study: a job array of shards and a merge job.
    Slurm(commands::slurm::Args),
    /// Where runs (and `granular slurm` studies) stand: status, realizations done.
    Status(commands::status::Args),
    /// List the embedded presets, or print one.
    Presets(commands::presets::Args),
    /// Estimate every exponent of the paper from a run directory: analysis.json, report.md.
    Analyze(commands::analyze::Args),
    /// Draw the paper's figures from a run directory (PNG and SVG).
    Figures(commands::figures::Args),
    /// Run a study, analyse it and draw its figures, in one go.
    Reproduce(commands::reproduce::Args),
    /// The performance table: engines side by side, thread scaling, observation cost.
    Bench(commands::bench::Args),
    /// Check the engines against exact results (sticky gas, Haff's law) and print a table.
    Validate(commands::validate::Args),
}

/// A refused command line as one line: a value parser's own message as it is, clap's
/// message up to its usage block otherwise.
fn refusal(e: &clap::Error) -> anyhow::Error {
    let source = std::error::Error::source(e);
    if let Some(f) = source.and_then(|s| s.downcast_ref::<FlagError>()) {
        return input(f.0.clone());
    }
    // every integer flag is a count or an index: say so rather than "invalid digit"
    if let (Some(p), Some(ContextValue::String(arg)), Some(ContextValue::String(value))) = (
        source.and_then(|s| s.downcast_ref::<ParseIntError>()),
        e.get(ContextKind::InvalidArg),
        e.get(ContextKind::InvalidValue),
    ) && *p.kind() == IntErrorKind::InvalidDigit
    {
        return input(format!(
            "invalid value '{value}' for '{arg}': expected a whole number >= 0 (see granular --help)"
        ));
    }
    let text = e.to_string();
    let message = text
        .lines()
        .map(str::trim)
        .take_while(|l| !l.is_empty() && !l.starts_with("Usage:"))
        .collect::<Vec<_>>()
        .join(" ");
    let message = message.trim_start_matches("error: ");
    let message = if message.is_empty() {
        "invalid arguments"
    } else {
        message
    };
    input(format!("{message} (see granular --help)"))
}

/// The command line's grammar: [`Cli`], with every flag that takes a value accepting a
/// negative number, so that `--n -5` reaches the flag's own check (`invalid value '-5'
/// for '--n <N>'`, `delta >= 0`) instead of being taken for an unknown flag.
fn grammar() -> clap::Command {
    fn negative_ok(a: Arg) -> Arg {
        if a.get_action().takes_values() {
            a.allow_negative_numbers(true)
        } else {
            a
        }
    }
    Cli::command().mut_subcommands(|s| s.mut_args(negative_ok))
}

fn parse() -> Result<Cli, clap::Error> {
    let matches = grammar().try_get_matches()?;
    Cli::from_arg_matches(&matches)
}

pub fn main() -> anyhow::Result<()> {
    let cli = match parse() {
        Ok(c) => c,
        Err(e) => {
            use clap::error::ErrorKind;
            if matches!(
                e.kind(),
                ErrorKind::DisplayHelp
                    | ErrorKind::DisplayVersion
                    | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
            ) {
                e.exit();
            }
            return Err(refusal(&e));
        }
    };
    match cli.command {
        Command::Run(a) => commands::run::exec(a),
        Command::Simulate(a) => commands::simulate::exec(a),
        Command::Spacetime(a) => commands::spacetime::exec(a),
        Command::Merge(a) => commands::merge::exec(a),
        Command::Slurm(a) => commands::slurm::exec(a),
        Command::Status(a) => commands::status::exec(a),
        Command::Presets(a) => commands::presets::exec(a),
        Command::Analyze(a) => commands::analyze::exec(a),
        Command::Figures(a) => commands::figures::exec(a),
        Command::Reproduce(a) => commands::reproduce::exec(a),
        Command::Bench(a) => commands::bench::exec(a),
        Command::Validate(a) => commands::validate::exec(a),
    }
}

//! `granular reproduce`: run a study, analyse it, draw its figures; the run, analyze and
//! figures plans executed one after the other by those commands' own steps.

use crate::commands::{analyze, figures, run};
use crate::flags::{StudyArgs, ThreadsArgs};
use granular_api::reproduce::{ReproducePlan, ReproduceRequest};
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub study: StudyArgs,
    /// Output run directory (must not exist); default: runs/{name}-{UTC time}.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    #[command(flatten)]
    pub threads: ThreadsArgs,
}

pub fn exec(a: Args) -> anyhow::Result<()> {
    let plan = ReproducePlan::resolve(ReproduceRequest {
        study: a.study.source()?,
        out: a.out,
        threads: a.threads.threads,
    })?;
    run::execute(&plan.run)?;
    analyze::execute(&plan.analyze)?;
    figures::execute(&plan.figures)?;
    outln!("report: {}", plan.analyze.outputs()[1].display());
    Ok(())
}

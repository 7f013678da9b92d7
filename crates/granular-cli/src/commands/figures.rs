//! `granular figures`: the paper's figures from a run directory.

use granular_api::analyze::FiguresPlan;
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// The run directory.
    pub dir: PathBuf,
}

pub fn exec(a: Args) -> anyhow::Result<()> {
    let plan = FiguresPlan { dir: a.dir };
    execute(&plan)?;
    for w in plan.warnings()? {
        errln!("granular: warning: {w}");
    }
    Ok(())
}

/// Draws the figures and says where they are (also `reproduce`'s last step, after the
/// analysis has given the run's warnings).
pub fn execute(plan: &FiguresPlan) -> anyhow::Result<()> {
    let files = plan.exec()?;
    outln!(
        "wrote {} figure files to {}",
        files.len(),
        plan.folder().display()
    );
    Ok(())
}

//! `granular figures`: the paper's figures from a run directory.

use granular_api::analyze::FiguresPlan;
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// The run directory.
    pub dir: PathBuf,
}

pub fn exec(a: Args) -> anyhow::Result<()> {
    execute(&FiguresPlan { dir: a.dir })
}

/// Draws the figures and says where they are (also `reproduce`'s last step).
pub fn execute(plan: &FiguresPlan) -> anyhow::Result<()> {
    let files = plan.exec()?;
    for w in plan.warnings()? {
        eprintln!("granular: warning: {w}");
    }
    outln!(
        "wrote {} figure files to {}",
        files.len(),
        plan.folder().display()
    );
    Ok(())
}

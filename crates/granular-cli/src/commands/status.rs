//! `granular status`: where runs and Slurm studies stand, from their files
//! ([`granular_api::status`]), printed a directory at a time.

use granular_api::status::status;
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Run directories or `granular slurm` study directories.
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
}

pub fn exec(a: Args) -> anyhow::Result<()> {
    for dir in &a.dirs {
        for line in status(dir)?.lines() {
            outln!("{line}");
        }
    }
    Ok(())
}

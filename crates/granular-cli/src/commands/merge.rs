//! `granular merge`: combine shards.

use granular_api::merge::MergePlan;
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Shard run directories.
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
    /// Output run directory (must not exist).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
}

pub fn exec(a: Args) -> anyhow::Result<()> {
    let plan = MergePlan {
        dirs: a.dirs,
        out: a.out,
    };
    let s = plan.exec()?;
    let n = plan.dirs.len();
    outln!(
        "merged {n} run director{} into {}",
        if n == 1 { "y" } else { "ies" },
        s.dir.display()
    );
    for (case, done) in &s.cases {
        outln!("  {case}: {done} realization(s)");
    }
    outln!(
        "next: granular analyze {d}; granular figures {d}",
        d = s.dir.display()
    );
    Ok(())
}

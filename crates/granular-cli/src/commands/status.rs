//! `granular status`: where runs and Slurm studies stand, from their files.

use crate::failure::input;
use granular_ensemble::rundir::{RunDir, Status};
use granular_ensemble::saved::SavedRun;
use std::path::{Path, PathBuf};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Run directories or `granular slurm` study directories.
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
}

/// One line about the run in `dir`: status, realizations done per case (from the state
/// files, which are the record), share.
fn run_line(dir: &Path) -> anyhow::Result<(Status, bool, String)> {
    let run = SavedRun::open(dir).map_err(|e| input(e.to_string()))?;
    let m = run.manifest();
    let [lo, hi] = m.realizations.range;
    let mut parts = Vec::new();
    let mut complete = true;
    for case in run.cases() {
        let done = match run.state(case) {
            Ok(Some(s)) => s.done.len(),
            Ok(None) => 0,
            Err(e) => return Err(input(e.to_string())),
        };
        complete &= done == hi - lo;
        parts.push(format!("{} {done}/{}", case.name, hi - lo));
    }
    let busy = RunDir::in_use(dir);
    let status = match m.status {
        // a lock another node holds may not be visible on every file system
        Status::Running if !busy => {
            "running, but unlocked (its process may be gone: resume it if so)".to_string()
        }
        s => s.name().to_string(),
    };
    let share = m
        .realizations
        .shard
        .map(|s| format!(", shard {}/{}", s.index, s.count))
        .unwrap_or_default();
    Ok((
        m.status,
        complete,
        format!("{status}{share}: {}", parts.join(", ")),
    ))
}

/// The number of tasks of a `granular slurm` study directory.
fn slurm_tasks(dir: &Path) -> Option<u64> {
    let text = std::fs::read_to_string(dir.join("array.sbatch")).ok()?;
    text.lines()
        .find_map(|l| l.strip_prefix("TASKS="))
        .and_then(|n| n.trim().parse().ok())
}

pub fn exec(a: Args) -> anyhow::Result<()> {
    for dir in &a.dirs {
        if let Some(tasks) = slurm_tasks(dir) {
            let mut counts = [0u64; 3]; // complete, in progress, not started
            let mut lines = Vec::new();
            for i in 0..tasks {
                let shard: PathBuf = dir.join("shards").join(i.to_string());
                if !shard.exists() {
                    counts[2] += 1;
                    lines.push(format!("  shards/{i}: not started"));
                    continue;
                }
                let (_, complete, line) = run_line(&shard)?;
                counts[usize::from(!complete)] += 1;
                lines.push(format!("  shards/{i}: {line}"));
            }
            let merged = dir.join("merged");
            let merged = if merged.exists() {
                run_line(&merged)?.2
            } else {
                "not yet".to_string()
            };
            outln!(
                "{}: {tasks} task(s): {} complete, {} in progress or stopped, {} not started; merged: {merged}",
                dir.display(),
                counts[0],
                counts[1],
                counts[2]
            );
            for l in lines {
                outln!("{l}");
            }
        } else {
            let (_, _, line) = run_line(dir)?;
            outln!("{}: {line}", dir.display());
        }
    }
    Ok(())
}

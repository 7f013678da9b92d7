//! `status`: where runs and `granular slurm` studies stand, from their files alone: a
//! run directory's status, share and realizations done per case (counted in its state
//! files, which are the record; the manifest may lag a checkpoint behind), and for a
//! Slurm study directory the same for every shard and for the merge.
//!
//! A Slurm study directory is recognised by its `array.sbatch`, whose `TASKS=` line
//! gives the number of shards; shard `i` runs in `shards/i`, the merge into `merged`
//! (the layout `granular slurm` writes; docs/cluster.md).
//!
//! ```
//! use granular_api::status::status;
//! let tmp = tempfile::tempdir().unwrap();
//! let e = status(tmp.path()).unwrap_err();
//! assert!(e.is_input() && e.to_string().ends_with("is not a run directory (no readable manifest.json)"));
//! ```

use crate::error::{Error, input};
use granular_ensemble::rundir::{Manifest, RunDir, Shard, Status};
use granular_ensemble::saved::SavedRun;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// The script of a Slurm study directory whose `TASKS=` line names its shards.
pub const ARRAY_SCRIPT: &str = "array.sbatch";
/// The variable of [`ARRAY_SCRIPT`] that holds the number of tasks.
pub const TASKS_VARIABLE: &str = "TASKS";

/// The realizations of one case done so far.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct CaseProgress {
    /// The case's name.
    pub name: String,
    /// Realizations done (in its state file).
    pub done: u64,
    /// Realizations this directory's share plans.
    pub planned: u64,
}

/// Where one run directory stands.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct RunState {
    /// The directory.
    pub dir: PathBuf,
    /// Its status, as its manifest records it.
    pub status: Status,
    /// Marked running, but no process holds its lock (its process may be gone; a lock
    /// another node holds may not be visible on every file system).
    pub unlocked: bool,
    /// The share of the study, if a shard.
    pub shard: Option<Shard>,
    /// Realizations done per case, in the study's order.
    pub cases: Vec<CaseProgress>,
    /// Every case has every planned realization.
    pub complete: bool,
}

/// One shard of a Slurm study.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct ShardState {
    /// The task's index (its directory is `shards/<index>`).
    pub index: u64,
    /// Where its run stands; `None`: not started.
    pub run: Option<RunState>,
}

/// Where a `granular slurm` study directory stands.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct SlurmState {
    /// The study directory.
    pub dir: PathBuf,
    /// Its array tasks, one shard each.
    pub tasks: u64,
    /// Shards whose every case is complete.
    pub complete: u64,
    /// Shards started and not complete (running, stopped, failed).
    pub in_progress: u64,
    /// Shards not started.
    pub not_started: u64,
    /// Every shard, in task order.
    pub shards: Vec<ShardState>,
    /// The merged run, once the merge job has started.
    pub merged: Option<RunState>,
}

/// Where a directory named to `status` stands.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum DirStatus {
    /// A run directory.
    Run(RunState),
    /// A `granular slurm` study directory.
    Slurm(SlurmState),
}

/// Which directories to report on.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct StatusPlan {
    /// Run directories or Slurm study directories.
    pub dirs: Vec<PathBuf>,
}

impl StatusPlan {
    /// Where each directory stands, in order; the first that cannot be read is the
    /// error.
    pub fn exec(&self) -> Result<Vec<DirStatus>, Error> {
        self.dirs.iter().map(|d| status(d)).collect()
    }
}

/// A run directory's manifest and the realizations done per case, from its state
/// files: this module's one read of a run directory.
fn read_run(dir: &Path) -> Result<(Manifest, Vec<(String, u64)>), Error> {
    let run = SavedRun::open(dir).map_err(|e| input(e.to_string()))?;
    let mut done = Vec::with_capacity(run.cases().len());
    for case in run.cases() {
        let state = run.state(case).map_err(|e| input(e.to_string()))?;
        done.push((case.name.clone(), state.map_or(0, |s| s.done.len())));
    }
    Ok((run.manifest().clone(), done))
}

/// Where the run in `dir` stands.
pub fn run_state(dir: &Path) -> Result<RunState, Error> {
    let (m, done) = read_run(dir)?;
    let [lo, hi] = m.realizations.range;
    let cases: Vec<CaseProgress> = (done.into_iter())
        .map(|(name, done)| CaseProgress {
            name,
            done,
            planned: hi - lo,
        })
        .collect();
    Ok(RunState {
        dir: dir.to_path_buf(),
        status: m.status,
        unlocked: m.status == Status::Running && !RunDir::in_use(dir),
        shard: m.realizations.shard,
        complete: cases.iter().all(|c| c.done == c.planned),
        cases,
    })
}

/// The number of tasks of a `granular slurm` study directory, if `dir` is one.
fn slurm_tasks(dir: &Path) -> Option<u64> {
    let text = std::fs::read_to_string(dir.join(ARRAY_SCRIPT)).ok()?;
    let prefix = format!("{TASKS_VARIABLE}=");
    text.lines()
        .find_map(|l| l.strip_prefix(&prefix))
        .and_then(|n| n.trim().parse().ok())
}

/// Where the Slurm study in `dir` of `tasks` shards stands.
fn slurm_state(dir: &Path, tasks: u64) -> Result<SlurmState, Error> {
    let mut shards = Vec::new();
    let (mut complete, mut in_progress, mut not_started) = (0, 0, 0);
    for index in 0..tasks {
        let shard = dir.join("shards").join(index.to_string());
        let run = if shard.exists() {
            Some(run_state(&shard)?)
        } else {
            None
        };
        match &run {
            None => not_started += 1,
            Some(r) if r.complete => complete += 1,
            Some(_) => in_progress += 1,
        }
        shards.push(ShardState { index, run });
    }
    let merged = dir.join("merged");
    Ok(SlurmState {
        dir: dir.to_path_buf(),
        tasks,
        complete,
        in_progress,
        not_started,
        shards,
        merged: if merged.exists() {
            Some(run_state(&merged)?)
        } else {
            None
        },
    })
}

/// Where `dir` stands: a Slurm study directory if it holds [`ARRAY_SCRIPT`], else a
/// run directory.
pub fn status(dir: &Path) -> Result<DirStatus, Error> {
    match slurm_tasks(dir) {
        Some(tasks) => slurm_state(dir, tasks).map(DirStatus::Slurm),
        None => run_state(dir).map(DirStatus::Run),
    }
}

impl RunState {
    /// `status[, shard i/n]: case done/planned, ...`, as `granular status` prints it
    /// after the directory.
    #[must_use]
    pub fn summary(&self) -> String {
        let status = if self.unlocked {
            "running, but unlocked (its process may be gone: resume it if so)"
        } else {
            self.status.name()
        };
        let share = self
            .shard
            .map(|s| format!(", shard {}/{}", s.index, s.count))
            .unwrap_or_default();
        let parts: Vec<String> = (self.cases.iter())
            .map(|c| format!("{} {}/{}", c.name, c.done, c.planned))
            .collect();
        format!("{status}{share}: {}", parts.join(", "))
    }
}

impl DirStatus {
    /// The lines `granular status` prints for the directory: one for a run; for a
    /// Slurm study, its totals and the merge, then one per shard.
    #[must_use]
    pub fn lines(&self) -> Vec<String> {
        match self {
            DirStatus::Run(r) => vec![format!("{}: {}", r.dir.display(), r.summary())],
            DirStatus::Slurm(s) => {
                let merged = s
                    .merged
                    .as_ref()
                    .map_or("not yet".into(), RunState::summary);
                let mut lines = vec![format!(
                    "{}: {} task(s): {} complete, {} in progress or stopped, {} not started; merged: {merged}",
                    s.dir.display(),
                    s.tasks,
                    s.complete,
                    s.in_progress,
                    s.not_started
                )];
                for shard in &s.shards {
                    let what = shard
                        .run
                        .as_ref()
                        .map_or("not started".into(), RunState::summary);
                    lines.push(format!("  shards/{}: {what}", shard.index));
                }
                lines
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::run::RunPlan;
    use crate::study::StudySource;
    use std::sync::atomic::AtomicBool;

    fn tiny(realizations: u64) -> StudySource {
        StudySource::Text {
            toml: format!(
                "version = 1\nname = \"tiny\"\n[system]\nn = 40\n[dynamics]\nlaw = \"step\"\n\
                 r0 = 0.1\ndelta = 0.01\n[ensemble]\nrealizations = {realizations}\nseed = 3\n\
                 blocks = 2\n[observe]\ntimes = {{ kind = \"powers_of_two\", t_max = 4 }}\n"
            ),
            origin: "tiny".into(),
        }
    }

    #[test]
    fn a_run_and_a_slurm_study_say_where_they_stand() {
        let tmp = tempfile::tempdir().unwrap();
        let run = tmp.path().join("run");
        let plan = RunPlan::new(tiny(4).load().unwrap(), run.clone(), 1);
        plan.exec(&AtomicBool::new(false), &granular_ensemble::run::Silent)
            .unwrap();
        let s = status(&run).unwrap();
        let DirStatus::Run(r) = &s else {
            panic!("not a run: {s:?}")
        };
        assert!(r.complete && !r.unlocked && r.shard.is_none());
        assert_eq!(
            s.lines(),
            [format!("{}: complete: delta_0.01 4/4", run.display())]
        );
        // a Slurm study of 2 tasks, one shard run, the other not started
        let study = tmp.path().join("study");
        std::fs::create_dir_all(study.join("shards")).unwrap();
        std::fs::write(study.join(ARRAY_SCRIPT), "#!/bin/bash\nTASKS=2\n").unwrap();
        std::fs::rename(&run, study.join("shards/0")).unwrap();
        let s = status(&study).unwrap();
        let DirStatus::Slurm(slurm) = &s else {
            panic!("not a Slurm study: {s:?}")
        };
        assert_eq!(
            (slurm.complete, slurm.in_progress, slurm.not_started),
            (1, 0, 1)
        );
        assert!(slurm.merged.is_none());
        let lines = s.lines();
        assert!(lines[0].ends_with(
            ": 2 task(s): 1 complete, 0 in progress or stopped, 1 not started; merged: not yet"
        ));
        assert_eq!(lines[1], "  shards/0: complete: delta_0.01 4/4");
        assert_eq!(lines[2], "  shards/1: not started");
        let json = serde_json::to_value(&s).unwrap();
        assert_eq!(json["kind"], "slurm");
        assert_eq!(json["shards"][0]["run"]["status"], "complete");
    }
}

//! The study pipeline end to end: new runs, resumed runs, and merges of shards.

use crate::config::{Config, ConfigError};
use crate::run::{Progress, RunError, RunOptions, RunTotals, run};
use crate::rundir::{Manifest, RunDir, RunDirError, Session, Shard, Status, manifest};
use crate::study::{ProgramInfo, Study};
use granular_observe::state::{CaseState, StateError};
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::time::Duration;

/// Why a pipeline step failed.
#[derive(Debug, thiserror::Error)]
pub enum DriverError {
    /// Bad configuration.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// Bad or unusable run directory.
    #[error(transparent)]
    RunDir(#[from] RunDirError),
    /// The ensemble run failed.
    #[error(transparent)]
    Run(#[from] RunError),
    /// Inputs that do not belong together (e.g. shards of different studies).
    #[error("{0}")]
    Mismatch(String),
}

impl DriverError {
    /// True when the error is the user's input (exit code 2) rather than a failure of
    /// the computation.
    #[must_use]
    pub fn is_input_error(&self) -> bool {
        match self {
            DriverError::Config(_) | DriverError::Mismatch(_) => true,
            DriverError::RunDir(e) => !matches!(e, RunDirError::Io { .. }),
            DriverError::Run(e) => matches!(e, RunError::Threads { .. } | RunError::State(_)),
        }
    }
}

/// What a run produced.
#[derive(Debug, Clone)]
pub struct Summary {
    /// The run directory.
    pub dir: PathBuf,
    /// Final status.
    pub status: Status,
    /// What this invocation did.
    pub totals: RunTotals,
    /// Realizations done per case, with the case name.
    pub cases: Vec<(String, u64)>,
    /// Realizations planned for this directory per case.
    pub planned: u64,
}

/// How to run a study.
#[derive(Debug)]
pub struct Launch<'a> {
    /// Worker threads.
    pub threads: usize,
    /// The share to run, if a shard.
    pub shard: Option<Shard>,
    /// Checkpoint interval.
    pub checkpoint: Duration,
    /// Stop flag (signals).
    pub cancel: &'a AtomicBool,
}

/// Runs `study` into a new directory `dir`.
pub fn run_new(
    study: &Study,
    dir: &Path,
    launch: &Launch<'_>,
    progress: &dyn Progress,
) -> Result<Summary, DriverError> {
    if let Some(s) = launch.shard {
        if s.count == 0 || s.index >= s.count {
            return Err(ConfigError(format!(
                "--shard {}/{}: the index must be below the count (shards are 0-based)",
                s.index, s.count
            ))
            .into());
        }
        if s.count > study.realizations() {
            return Err(ConfigError(format!(
                "--shard {}/{}: more shards than realizations ({})",
                s.index,
                s.count,
                study.realizations()
            ))
            .into());
        }
    }
    let rundir = RunDir::create(dir, study)?;
    let states: Vec<CaseState> = study
        .cases
        .iter()
        .map(|c| {
            CaseState::new(
                &study.fingerprint,
                &c.name,
                study.blocks,
                study.schedule.len(),
            )
        })
        .collect();
    drive(study, &rundir, states, Vec::new(), "run", launch, progress)
}

/// Continues the run in `dir`.
pub fn resume(
    dir: &Path,
    program: &ProgramInfo,
    launch: &Launch<'_>,
    progress: &dyn Progress,
) -> Result<Summary, DriverError> {
    let (rundir, old) = RunDir::open(dir)?;
    let study = Study::new(&old.config, program.clone())?;
    if study.fingerprint != old.fingerprint {
        return Err(DriverError::Mismatch(format!(
            "{} was made by {} {}, this is {}: resume it with that version",
            dir.display(),
            old.program.name,
            old.program.version,
            program.version
        )));
    }
    let mut states = Vec::new();
    for case in &study.cases {
        let state = match rundir.read_state(case)? {
            Some(s) => s,
            None => CaseState::new(
                &study.fingerprint,
                &case.name,
                study.blocks,
                study.schedule.len(),
            ),
        };
        if state.fingerprint != study.fingerprint || state.case != case.name {
            return Err(DriverError::Mismatch(format!(
                "state of case {} belongs to another study",
                case.name
            )));
        }
        states.push(state);
    }
    let launch = Launch {
        shard: old.realizations.shard,
        ..*launch
    };
    drive(
        &study,
        &rundir,
        states,
        old.sessions,
        "resume",
        &launch,
        progress,
    )
}

fn drive(
    study: &Study,
    rundir: &RunDir,
    mut states: Vec<CaseState>,
    mut sessions: Vec<Session>,
    kind: &str,
    launch: &Launch<'_>,
    progress: &dyn Progress,
) -> Result<Summary, DriverError> {
    let range = launch
        .shard
        .map_or(0..study.realizations(), |s| s.range(study.realizations()));
    sessions.push(Session::start(kind, launch.threads));
    let write = |states: &[CaseState],
                 sessions: &[Session],
                 status: Status,
                 error: Option<String>|
     -> Result<(), RunDirError> {
        rundir.write_states(study, states)?;
        let mut m: Manifest = manifest(
            study,
            states,
            status,
            range.clone(),
            launch.shard,
            sessions.to_vec(),
        );
        m.error = error;
        rundir.write_manifest(&m)
    };
    write(&states, &sessions, Status::Running, None)?;
    let opts = RunOptions {
        threads: launch.threads,
        range: range.clone(),
        checkpoint: launch.checkpoint,
        cancel: launch.cancel,
    };
    let result = run(study, &mut states, &opts, progress, |states, totals| {
        let mut s = sessions.clone();
        if let Some(last) = s.last_mut() {
            last.update(totals, false);
        }
        write(states, &s, Status::Running, None).map_err(|e| e.to_string())
    });
    let complete = states
        .iter()
        .all(|s| range.clone().all(|r| s.done.contains(r)));
    let (totals, status, error) = match &result {
        Ok(t) => (
            t.clone(),
            if complete {
                Status::Complete
            } else {
                Status::Interrupted
            },
            None,
        ),
        Err(e) => (RunTotals::default(), Status::Failed, Some(e.to_string())),
    };
    if let Some(last) = sessions.last_mut() {
        last.update(&totals, true);
    }
    rundir.write_tables(study, &states)?;
    write(&states, &sessions, status, error)?;
    result?;
    Ok(Summary {
        dir: rundir.path().to_path_buf(),
        status,
        totals,
        cases: study
            .cases
            .iter()
            .zip(&states)
            .map(|(c, s)| (c.name.clone(), s.done.len()))
            .collect(),
        planned: range.end - range.start,
    })
}

/// Merges shard directories into a new run directory `out`; the result is identical to
/// one run of the whole ensemble.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<Summary, DriverError> {
    let Some(first) = dirs.first() else {
        return Err(DriverError::Mismatch(
            "merge needs at least one run directory".into(),
        ));
    };
    let (_, m0) = RunDir::open(first)?;
    let study = Study::new(&m0.config, m0.program.clone())?;
    let mut states: Vec<CaseState> = study
        .cases
        .iter()
        .map(|c| {
            CaseState::new(
                &study.fingerprint,
                &c.name,
                study.blocks,
                study.schedule.len(),
            )
        })
        .collect();
    let mut sessions = Vec::new();
    for dir in dirs {
        let (rundir, m) = RunDir::open(dir)?;
        if m.fingerprint != m0.fingerprint {
            return Err(DriverError::Mismatch(format!(
                "{} and {} belong to different studies (configuration or program version differ)",
                first.display(),
                dir.display()
            )));
        }
        for (case, state) in study.cases.iter().zip(states.iter_mut()) {
            let Some(s) = rundir.read_state(case)? else {
                return Err(DriverError::Mismatch(format!(
                    "{} has no state for case {}",
                    dir.display(),
                    case.name
                )));
            };
            state.merge(&s).map_err(|e| match e {
                StateError::Duplicate(r) => DriverError::Mismatch(format!(
                    "realization {r} of case {} appears twice (in {} and an earlier directory)",
                    case.name,
                    dir.display()
                )),
                other => DriverError::Mismatch(format!("{}: {other}", dir.display())),
            })?;
        }
        sessions.extend(m.sessions);
    }
    for (case, state) in study.cases.iter().zip(&states) {
        if let Some(&r) = state.done.missing(0, study.realizations()).first() {
            return Err(DriverError::Mismatch(format!(
                "realization {r} of case {} is in none of the directories ({} of {} present)",
                case.name,
                state.done.len(),
                study.realizations()
            )));
        }
    }
    let rundir = RunDir::create(out, &study)?;
    let mut session = Session::start("merge", 1);
    session.finished = Some(crate::rundir::now_rfc3339());
    sessions.push(session);
    rundir.write_states(&study, &states)?;
    rundir.write_tables(&study, &states)?;
    let m = manifest(
        &study,
        &states,
        Status::Complete,
        0..study.realizations(),
        None,
        sessions,
    );
    rundir.write_manifest(&m)?;
    Ok(Summary {
        dir: out.to_path_buf(),
        status: Status::Complete,
        totals: RunTotals::default(),
        cases: study
            .cases
            .iter()
            .zip(&states)
            .map(|(c, s)| (c.name.clone(), s.done.len()))
            .collect(),
        planned: study.realizations(),
    })
}

/// Loads a configuration file.
pub fn load_config(path: &Path) -> Result<Config, ConfigError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| ConfigError(format!("{}: cannot read: {}", path.display(), e)))?;
    Config::from_toml(&text, &path.display().to_string())
}

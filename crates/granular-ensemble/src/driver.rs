//! The study pipeline end to end: new runs, resumed runs, and merges of shards.

use crate::config::{Config, ConfigError};
use crate::pool::{PoolError, PoolOptions, PoolTotals, Progress, accumulate};
use crate::rundir::{Manifest, RunDir, RunDirError, Session, Shard, Status, manifest};
use crate::study::{ProgramInfo, Study, difference};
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
    /// Computing the realizations failed.
    #[error(transparent)]
    Pool(#[from] PoolError),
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
            DriverError::Pool(e) => matches!(e, PoolError::Threads { .. } | PoolError::State(_)),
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
    pub totals: PoolTotals,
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

fn empty_states(study: &Study) -> Vec<CaseState> {
    study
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
        .collect()
}

fn shard_range(study: &Study, shard: Option<Shard>) -> std::ops::Range<u64> {
    shard.map_or(0..study.realizations(), |s| s.range(study.realizations()))
}

fn shard_name(shard: Option<Shard>) -> String {
    shard.map_or_else(
        || "the whole study".to_string(),
        |s| format!("shard {}/{}", s.index, s.count),
    )
}

/// Runs `study` into a new directory `dir` (which must not exist).
pub fn run_new(
    study: &Study,
    dir: &Path,
    launch: &Launch<'_>,
    progress: &dyn Progress,
) -> Result<Summary, DriverError> {
    if let Some(s) = launch.shard {
        s.check(study.realizations()).map_err(ConfigError)?;
    }
    let states = empty_states(study);
    let sessions = vec![Session::start("run", launch.threads)];
    let first = manifest(
        study,
        &states,
        Status::Running,
        shard_range(study, launch.shard),
        launch.shard,
        sessions.clone(),
    );
    let rundir = RunDir::create(dir, study, &first, &states, false)?;
    drive(study, &rundir, states, sessions, launch, progress)
}

/// Continues the run in `dir` with its own configuration and shard. The state files
/// are the record of what is done: realizations they hold are kept, every other
/// realization of the directory's share is run.
pub fn resume(
    dir: &Path,
    program: &ProgramInfo,
    launch: &Launch<'_>,
    progress: &dyn Progress,
) -> Result<Summary, DriverError> {
    let (rundir, old) = RunDir::open_for_update(dir)?;
    if let Some(why) = old.program.mismatch(program) {
        return Err(made_by_another(dir, &why, "resume it"));
    }
    let study = Study::new(&old.config, program.clone())?;
    if study.fingerprint != old.fingerprint {
        return Err(DriverError::Mismatch(format!(
            "{}/manifest.json: its fingerprint does not match its configuration (edited?)",
            dir.display()
        )));
    }
    let shard = old.realizations.shard;
    if let Some(s) = shard {
        s.check(study.realizations()).map_err(ConfigError)?;
    }
    let range = shard_range(&study, shard);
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
        if state.fingerprint != study.fingerprint
            || state.case != case.name
            || state.blocks.len() != study.blocks
        {
            return Err(DriverError::Mismatch(format!(
                "{}/state/{}.acc belongs to another study or case",
                dir.display(),
                case.name
            )));
        }
        if let Some(&(lo, hi)) = state
            .done
            .ranges()
            .iter()
            .find(|&&(lo, hi)| lo < range.start || hi > range.end)
        {
            return Err(DriverError::Mismatch(format!(
                "{}/state/{}.acc holds realizations {lo}..{hi}, outside this run's share {}..{}",
                dir.display(),
                case.name,
                range.start,
                range.end
            )));
        }
        states.push(state);
    }
    let launch = Launch { shard, ..*launch };
    let mut sessions = old.sessions;
    sessions.push(Session::start("resume", launch.threads));
    drive(&study, &rundir, states, sessions, &launch, progress)
}

/// Starts `study` in `dir`, or continues it if `dir` already holds this study's run
/// with the same shard: the idempotent form a batch system can repeat after
/// requeueing a task. A `dir` holding anything else is refused.
pub fn run_or_resume(
    study: &Study,
    dir: &Path,
    launch: &Launch<'_>,
    progress: &dyn Progress,
) -> Result<Summary, DriverError> {
    if !dir.exists() {
        return run_new(study, dir, launch, progress);
    }
    let (_, m) = RunDir::open(dir).map_err(|e| match e {
        RunDirError::NotRun(p) => RunDirError::ExistsOther(p),
        other => other,
    })?;
    let why = difference((&m.config, &m.program), (&study.config, &study.program));
    if why.is_some() || m.fingerprint != study.fingerprint {
        return Err(DriverError::Mismatch(match why {
            Some(why)
                if m.config.dynamics.engine == study.config.dynamics.engine
                    && m.program.mismatch(&study.program).is_some() =>
            {
                format!(
                    "{} was made by another program ({why}): resume it with the binary that made it, or choose another --out",
                    dir.display()
                )
            }
            Some(why) => format!(
                "{} holds another study ({why}): choose another --out",
                dir.display()
            ),
            None => format!(
                "{}/manifest.json: its fingerprint does not match its configuration (edited?)",
                dir.display()
            ),
        }));
    }
    if m.realizations.shard != launch.shard {
        return Err(DriverError::Mismatch(format!(
            "{} holds {}, not {}: choose another --out",
            dir.display(),
            shard_name(m.realizations.shard),
            shard_name(launch.shard)
        )));
    }
    resume(dir, &study.program, launch, progress)
}

fn drive(
    study: &Study,
    rundir: &RunDir,
    mut states: Vec<CaseState>,
    mut sessions: Vec<Session>,
    launch: &Launch<'_>,
    progress: &dyn Progress,
) -> Result<Summary, DriverError> {
    let range = shard_range(study, launch.shard);
    let write = |states: &[CaseState],
                 sessions: &[Session],
                 status: Status,
                 error: Option<String>|
     -> Result<(), RunDirError> {
        // the states first: they are the record of what is done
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
    let opts = PoolOptions {
        threads: launch.threads,
        range: range.clone(),
        checkpoint: launch.checkpoint,
        cancel: launch.cancel,
    };
    let result = accumulate(study, &mut states, &opts, progress, |states, totals| {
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
        Err(e) => (PoolTotals::default(), Status::Failed, Some(e.to_string())),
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
        cases: done_per_case(study, &states),
        planned: range.end - range.start,
    })
}

/// `DIR was made by another program (WHY): VERB with the binary that made it`.
fn made_by_another(dir: &Path, why: &str, verb: &str) -> DriverError {
    DriverError::Mismatch(format!(
        "{} was made by another program ({why}): {verb} with the binary that made it",
        dir.display()
    ))
}

/// Merges shard directories into a new run directory `out`; the result is identical to
/// one run of the whole ensemble. The directories must be runs of one study (same
/// resolved configuration, engine included, program version and build, which must be
/// this `program`'s),
/// hold disjoint realizations, and together hold every realization of the study.
/// Nothing is written unless all of that holds.
pub fn merge(dirs: &[PathBuf], out: &Path, program: &ProgramInfo) -> Result<Summary, DriverError> {
    let opened = open_shards(dirs, out)?;
    let study = shards_study(dirs, &opened, program)?;
    let (states, mut sessions) = merge_states(&study, dirs, &opened)?;
    check_complete(&study, dirs, &opened, &states)?;
    let mut session = Session::start("merge", 1);
    session.finished = Some(crate::rundir::now_rfc3339());
    sessions.push(session);
    let m = manifest(
        &study,
        &states,
        Status::Complete,
        0..study.realizations(),
        None,
        sessions,
    );
    RunDir::create(out, &study, &m, &states, true)?;
    Ok(Summary {
        dir: out.to_path_buf(),
        status: Status::Complete,
        totals: PoolTotals::default(),
        cases: done_per_case(&study, &states),
        planned: study.realizations(),
    })
}

/// Opens the run directories `dirs` to merge into `out`: at least one, each once, and
/// `out` new.
fn open_shards(dirs: &[PathBuf], out: &Path) -> Result<Vec<(RunDir, Manifest)>, DriverError> {
    if dirs.is_empty() {
        return Err(DriverError::Mismatch(
            "merge needs at least one run directory".into(),
        ));
    }
    if out.exists() {
        return Err(DriverError::Mismatch(format!(
            "{} exists: merge writes a new run directory (choose another --out)",
            out.display()
        )));
    }
    let mut opened = Vec::new();
    let mut seen: Vec<PathBuf> = Vec::new();
    for dir in dirs {
        let key = dir.canonicalize().unwrap_or_else(|_| dir.clone());
        if seen.contains(&key) {
            return Err(DriverError::Mismatch(format!(
                "{} is given twice",
                dir.display()
            )));
        }
        seen.push(key);
        opened.push(RunDir::open(dir)?);
    }
    Ok(opened)
}

/// The one study the `opened` directories (at least one) hold, made by `program`.
fn shards_study(
    dirs: &[PathBuf],
    opened: &[(RunDir, Manifest)],
    program: &ProgramInfo,
) -> Result<Study, DriverError> {
    let first = &dirs[0];
    let m0 = &opened[0].1;
    for (dir, (_, m)) in dirs.iter().zip(opened).skip(1) {
        let why = difference((&m0.config, &m0.program), (&m.config, &m.program)).or_else(|| {
            (m.fingerprint != m0.fingerprint).then(|| "fingerprints differ: edited?".into())
        });
        if let Some(why) = why {
            return Err(DriverError::Mismatch(format!(
                "{} and {} belong to different studies ({why})",
                first.display(),
                dir.display()
            )));
        }
    }
    if let Some(why) = m0.program.mismatch(program) {
        return Err(made_by_another(first, &why, "merge it"));
    }
    let study = Study::new(&m0.config, program.clone())?;
    if study.fingerprint != m0.fingerprint {
        return Err(DriverError::Mismatch(format!(
            "{}/manifest.json: its fingerprint does not match its configuration (edited?)",
            first.display()
        )));
    }
    Ok(study)
}

/// Every directory's case states added up, with their sessions in order. A realization
/// that two directories hold is refused, naming both.
fn merge_states(
    study: &Study,
    dirs: &[PathBuf],
    opened: &[(RunDir, Manifest)],
) -> Result<(Vec<CaseState>, Vec<Session>), DriverError> {
    let mut states = empty_states(study);
    // per case, what each directory brought, to name both sides of a duplicate
    let mut brought: Vec<Vec<(usize, CaseState)>> = vec![Vec::new(); study.cases.len()];
    let mut sessions = Vec::new();
    for (k, (dir, (rundir, m))) in dirs.iter().zip(opened).enumerate() {
        for (c, case) in study.cases.iter().enumerate() {
            let Some(s) = rundir.read_state(case)? else {
                return Err(DriverError::Mismatch(format!(
                    "{} has no state for case {}",
                    dir.display(),
                    case.name
                )));
            };
            for (j, earlier) in &brought[c] {
                if let Some(r) = earlier.done.first_common(&s.done) {
                    return Err(DriverError::Mismatch(format!(
                        "realization {r} of case {} is in both {} and {}: each shard once",
                        case.name,
                        dirs[*j].display(),
                        dir.display()
                    )));
                }
            }
            states[c].merge(&s).map_err(|e| match e {
                StateError::Duplicate(r) => DriverError::Mismatch(format!(
                    "realization {r} of case {} appears twice",
                    case.name
                )),
                other => DriverError::Mismatch(format!(
                    "{}/state/{}.acc: {other}",
                    dir.display(),
                    case.name
                )),
            })?;
            brought[c].push((k, s));
        }
        sessions.extend(m.sessions.iter().cloned());
    }
    Ok((states, sessions))
}

/// Refuses merged `states` that miss a realization of the study, naming the directory
/// that should hold it by its declared share, or the shard that is missing.
fn check_complete(
    study: &Study,
    dirs: &[PathBuf],
    opened: &[(RunDir, Manifest)],
    states: &[CaseState],
) -> Result<(), DriverError> {
    for (case, state) in study.cases.iter().zip(states) {
        let missing = state.done.missing(0, study.realizations());
        let Some(&r) = missing.first() else {
            continue;
        };
        // a directory that should have it, by its declared share
        let owner = dirs.iter().zip(opened).find(|(_, (_, m))| {
            let [lo, hi] = m.realizations.range;
            (lo..hi).contains(&r)
        });
        return Err(DriverError::Mismatch(match owner {
            Some((dir, (_, m))) => format!(
                "{} is incomplete (status {}): realization {r} of case {} is missing; finish it with granular run --resume {}",
                dir.display(),
                m.status.name(),
                case.name,
                dir.display()
            ),
            None => format!(
                "realization {r} of case {} is in none of the directories: {} of {} present{}",
                case.name,
                state.done.len(),
                study.realizations(),
                missing_shard_hint(study, opened[0].1.realizations.shard, r)
            ),
        }));
    }
    Ok(())
}

/// ` (shard I/N is missing)`: the shard of the split `shard` (the first directory's)
/// that holds realization `r`; empty when the directories are not shards.
fn missing_shard_hint(study: &Study, shard: Option<Shard>, r: u64) -> String {
    shard
        .map(|s| {
            let i = (0..s.count)
                .find(|&i| {
                    Shard {
                        index: i,
                        count: s.count,
                    }
                    .range(study.realizations())
                    .contains(&r)
                })
                .unwrap_or(0);
            format!(" (shard {i}/{} is missing)", s.count)
        })
        .unwrap_or_default()
}

/// Realizations done per case, with the case name.
fn done_per_case(study: &Study, states: &[CaseState]) -> Vec<(String, u64)> {
    study
        .cases
        .iter()
        .zip(states)
        .map(|(c, s)| (c.name.clone(), s.done.len()))
        .collect()
}

/// Loads a configuration file.
pub fn load_config(path: &Path) -> Result<Config, ConfigError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| ConfigError(format!("{}: cannot read: {}", path.display(), e)))?;
    Config::from_toml(&text, &path.display().to_string())
}

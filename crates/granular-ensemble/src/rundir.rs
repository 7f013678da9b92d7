//! The run directory (`docs/run-directory.md`): manifest, resolved configuration,
//! accumulator states and tables, all written atomically.

use crate::config::{Case, Config};
use crate::pool::PoolTotals;
use crate::study::{ProgramInfo, Study};
use granular_observe::correlations::tables::grid_dir_name;
use granular_observe::state::{CaseState, StateError};
use granular_observe::tables::{case_tables, grid_tables, variant_tables};
use serde::{Deserialize, Serialize};
use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

/// The `format` value of a manifest.
pub const FORMAT: &str = "granular-run";

/// A run-directory problem.
#[derive(Debug, thiserror::Error)]
pub enum RunDirError {
    /// The directory is there and is a run.
    #[error(
        "{0} is already a run directory (use --resume to continue it, or choose another --out)"
    )]
    ExistsRun(PathBuf),
    /// The directory is there and is something else.
    #[error("{0} exists and is not a run directory")]
    ExistsOther(PathBuf),
    /// No run here.
    #[error("{0} is not a run directory (no readable manifest.json)")]
    NotRun(PathBuf),
    /// Nothing at all here.
    #[error("{0} does not exist")]
    Missing(PathBuf),
    /// A file could not be read or written.
    #[error("{path}: {error}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The error.
        error: std::io::Error,
    },
    /// A file has the wrong content.
    #[error("{path}: {message}")]
    Invalid {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// A table file is not a numeric CSV table.
    #[error("{path}: {error}")]
    Table {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        error: granular_observe::table::TableError,
    },
    /// An accumulator file is unusable.
    #[error("{path}: {error}")]
    State {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        error: StateError,
    },
    /// Another process works on the directory.
    #[error("{0} is in use by another granular process (it holds {0}/.lock)")]
    Locked(PathBuf),
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> RunDirError + '_ {
    move |error| RunDirError::Io {
        path: path.to_path_buf(),
        error,
    }
}

/// Writes `bytes` to `path` atomically: a temporary file in the same directory, fsync,
/// rename over the target, fsync of the directory. Readers see the old or the new file,
/// never a mix; a failed write removes its temporary file, and a crash leaves at most a
/// stray one.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), RunDirError> {
    let dir = path.parent().unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = dir.join(format!(".{name}.tmp-{}", std::process::id()));
    let written = (|| {
        let mut f = fs::File::create(&tmp).map_err(io(&tmp))?;
        f.write_all(bytes).map_err(io(&tmp))?;
        f.sync_all().map_err(io(&tmp))?;
        drop(f);
        fs::rename(&tmp, path).map_err(io(path))
    })();
    if written.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    written?;
    if let Ok(d) = fs::File::open(dir) {
        let _ = d.sync_all();
    }
    Ok(())
}

/// Run status.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// Running (or killed while running).
    Running,
    /// Stopped early on request; can be resumed.
    Interrupted,
    /// A realization failed.
    Failed,
    /// Every planned realization is in.
    Complete,
}

impl Status {
    /// The name used in `manifest.json`.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Status::Running => "running",
            Status::Interrupted => "interrupted",
            Status::Failed => "failed",
            Status::Complete => "complete",
        }
    }
}

/// One case in the manifest.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CaseEntry {
    /// Case name.
    pub name: String,
    /// Its law.
    pub law: granular_core::restitution::Law,
    /// Accumulator file, relative to the run directory.
    pub state: String,
    /// Tables directory, relative to the run directory.
    pub tables: String,
    /// Realizations included.
    pub realizations_done: u64,
    /// Mean collisions per realization up to the last time.
    pub collisions_per_realization: f64,
    /// Its `N` (0 in manifests written before it was recorded: the manifest's
    /// `particles`).
    #[serde(default)]
    pub particles: u64,
    /// Its boxes (0 in manifests written before it was recorded: the manifest's
    /// `boxes`).
    #[serde(default)]
    pub boxes: u64,
}

/// The share of realizations a run covers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// 0-based index.
    pub index: u64,
    /// Number of shards.
    pub count: u64,
}

impl Shard {
    /// The realizations of this shard out of `total`: the contiguous block
    /// `[index * total / count, (index + 1) * total / count)`. Shards `0..count`
    /// partition `0..total`. Computed in 128 bits, so it never overflows.
    ///
    /// ```
    /// use granular_ensemble::rundir::Shard;
    /// let ranges: Vec<_> = (0..3).map(|i| Shard { index: i, count: 3 }.range(10)).collect();
    /// assert_eq!(ranges, [0..3, 3..6, 6..10]);
    /// ```
    #[must_use]
    pub fn range(&self, total: u64) -> std::ops::Range<u64> {
        let at = |i: u64| {
            let v = u128::from(total) * u128::from(i) / u128::from(self.count.max(1));
            u64::try_from(v).unwrap_or(total)
        };
        at(self.index)..at(self.index.saturating_add(1))
    }

    /// Checks that this is shard `index` of `count`, with every shard of a study of
    /// `total` realizations non-empty.
    pub fn check(&self, total: u64) -> Result<(), String> {
        let (i, n) = (self.index, self.count);
        if n == 0 {
            return Err(format!("--shard {i}/0: the count must be at least 1"));
        }
        if i >= n {
            return Err(format!(
                "--shard {i}/{n}: the index must be below the count (shards are 0-based: 0/{n} .. {}/{n})",
                n.saturating_sub(1)
            ));
        }
        if n > total {
            return Err(format!(
                "--shard {i}/{n}: more shards than realizations ({total}): use at most {total} shards"
            ));
        }
        Ok(())
    }
}

/// Realizations planned and covered.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RealizationInfo {
    /// Per case in the whole study.
    pub planned: u64,
    /// This directory's share, `[lo, hi)`.
    pub range: [u64; 2],
    /// Set when the run is a shard.
    pub shard: Option<Shard>,
}

/// One invocation that worked on the directory.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Session {
    /// `run`, `resume` or `merge`.
    pub kind: String,
    /// Start time (RFC 3339, UTC).
    pub started: String,
    /// End time, when over.
    pub finished: Option<String>,
    /// Worker threads.
    pub threads: u64,
    /// Realizations completed.
    pub realizations: u64,
    /// Their collisions.
    pub collisions: u64,
    /// Wall time.
    pub wall_seconds: f64,
    /// Collisions per wall second over all threads.
    pub collisions_per_second: f64,
    /// Host.
    pub host: Host,
}

/// Where a session ran.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Host {
    /// Host name.
    pub hostname: String,
    /// Operating system.
    pub os: String,
    /// Architecture.
    pub arch: String,
    /// Logical CPUs available.
    pub cpus: u64,
}

impl Host {
    /// This machine.
    #[must_use]
    pub fn this() -> Self {
        let hostname = fs::read_to_string("/proc/sys/kernel/hostname")
            .ok()
            .or_else(|| std::env::var("HOSTNAME").ok())
            .map_or_else(|| "unknown".to_string(), |s| s.trim().to_string());
        Host {
            hostname,
            os: std::env::consts::OS.to_string(),
            arch: std::env::consts::ARCH.to_string(),
            cpus: std::thread::available_parallelism().map_or(1, |n| n.get() as u64),
        }
    }
}

/// Seeds and generator.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Seeds {
    /// Master seed.
    pub master: u64,
    /// How realization streams derive from it.
    pub generator: String,
}

/// The schedule as run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ScheduleInfo {
    /// All observation times.
    pub times: Vec<f64>,
    /// The base times (those with a `t + dt` partner when `dt > 0`).
    pub base_times: Vec<f64>,
    /// Transition interval.
    pub dt: f64,
}

/// `manifest.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// Always [`FORMAT`].
    pub format: String,
    /// Layout version, 1.
    pub format_version: u32,
    /// Where the run stands.
    pub status: Status,
    /// Which program.
    pub program: ProgramInfo,
    /// Study identity (resolved config + program version).
    pub fingerprint: String,
    /// The resolved configuration.
    pub config: Config,
    /// The cases.
    pub cases: Vec<CaseEntry>,
    /// `N` (of the first size; each case's in [`CaseEntry::particles`]).
    pub particles: u64,
    /// `L` (of the first size).
    pub length: f64,
    /// `B` (of the first size).
    pub boxes: u64,
    /// Observation times.
    pub schedule: ScheduleInfo,
    /// Realizations.
    pub realizations: RealizationInfo,
    /// Seeds.
    pub seeds: Seeds,
    /// Invocations, oldest first.
    pub sessions: Vec<Session>,
    /// The error that stopped a failed run.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
}

/// RFC 3339 UTC time, to the second.
#[must_use]
pub fn now_rfc3339() -> String {
    humantime::format_rfc3339_seconds(std::time::SystemTime::now()).to_string()
}

/// A run directory on disk.
///
/// A directory opened to be written ([`RunDir::create`], [`RunDir::open_for_update`])
/// holds an exclusive advisory lock on `DIR/.lock` for as long as any clone of it lives,
/// so two processes never work on one run. Where the file system cannot lock (some
/// network file systems), the run goes on unlocked.
#[derive(Debug, Clone)]
pub struct RunDir {
    path: PathBuf,
    _lock: Option<std::sync::Arc<fs::File>>,
}

/// Takes the lock of the run directory `dir` (creating `dir/.lock` if needed).
fn lock(dir: &Path) -> Result<Option<std::sync::Arc<fs::File>>, RunDirError> {
    let p = dir.join(".lock");
    let f = fs::OpenOptions::new()
        .create(true)
        .truncate(false)
        .write(true)
        .open(&p)
        .map_err(io(&p))?;
    #[cfg(unix)]
    {
        use rustix::fs::{FlockOperation, flock};
        match flock(&f, FlockOperation::NonBlockingLockExclusive) {
            Ok(()) => Ok(Some(std::sync::Arc::new(f))),
            Err(e) if e == rustix::io::Errno::WOULDBLOCK => {
                Err(RunDirError::Locked(dir.to_path_buf()))
            }
            // locking not supported here (ENOLCK, ENOSYS, ...): go on without
            Err(_) => Ok(None),
        }
    }
    #[cfg(not(unix))]
    {
        Ok(Some(std::sync::Arc::new(f)))
    }
}

/// Removes the temporary files that writers killed mid-write left behind
/// (`.NAME.tmp-PID`); call only while holding the directory's lock.
fn remove_stale_temporaries(dir: &Path) {
    let mut dirs = vec![dir.to_path_buf(), dir.join("state")];
    if let Ok(cases) = fs::read_dir(dir.join("tables")) {
        dirs.extend(cases.flatten().map(|e| e.path()));
    }
    for sub in dirs {
        let Ok(entries) = fs::read_dir(&sub) else {
            continue;
        };
        for e in entries.flatten() {
            let name = e.file_name();
            let name = name.to_string_lossy();
            if name.starts_with('.') && name.contains(".tmp-") {
                let _ = fs::remove_file(e.path());
            }
        }
    }
}

/// The parent of the run directory `path` to create (created if needed) and the hidden
/// sibling `.NAME.creating-PID` it is assembled in (cleared of an earlier attempt).
fn staging(path: &Path) -> Result<(PathBuf, PathBuf), RunDirError> {
    let Some(name) = path.file_name() else {
        return Err(RunDirError::Invalid {
            path: path.to_path_buf(),
            message: "not a directory name".into(),
        });
    };
    let parent = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    fs::create_dir_all(parent).map_err(io(parent))?;
    let tmp = parent.join(format!(
        ".{}.creating-{}",
        name.to_string_lossy(),
        std::process::id()
    ));
    if tmp.exists() {
        fs::remove_dir_all(&tmp).map_err(io(&tmp))?;
    }
    Ok((parent.to_path_buf(), tmp))
}

/// Renames the assembled directory `tmp` to `path` (removing `tmp` if that fails) and
/// syncs `parent`. The rename refuses a non-empty target: a racing creator loses here.
fn move_into_place(tmp: &Path, path: &Path, parent: &Path) -> Result<(), RunDirError> {
    if let Err(e) = fs::rename(tmp, path) {
        let _ = fs::remove_dir_all(tmp);
        return Err(if path.exists() {
            RunDirError::ExistsOther(path.to_path_buf())
        } else {
            RunDirError::Io {
                path: path.to_path_buf(),
                error: e,
            }
        });
    }
    if let Ok(d) = fs::File::open(parent) {
        let _ = d.sync_all();
    }
    Ok(())
}

impl RunDir {
    /// The directory's path.
    #[must_use]
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Whether `path` holds a run (a manifest of the right format).
    #[must_use]
    pub fn is_run(path: &Path) -> bool {
        read_manifest(path).is_ok()
    }

    /// Creates the run directory `path` with its resolved configuration, its first
    /// `manifest` and the case `states`, all at once: everything is written into a
    /// hidden sibling directory that is then renamed to `path`, so `path` either does
    /// not exist or is a complete run directory, whenever the process dies. With
    /// `tables`, the tables of `states` are written too. Fails if `path` exists.
    pub fn create(
        path: &Path,
        study: &Study,
        manifest: &Manifest,
        states: &[CaseState],
        tables: bool,
    ) -> Result<Self, RunDirError> {
        if path.exists() {
            return Err(if Self::is_run(path) {
                RunDirError::ExistsRun(path.to_path_buf())
            } else {
                RunDirError::ExistsOther(path.to_path_buf())
            });
        }
        let (parent, tmp) = staging(path)?;
        let built = (|| {
            let dir = Self::create_locked(&tmp)?;
            write_atomic(
                &dir.path.join("config.toml"),
                study.config.to_toml().as_bytes(),
            )?;
            dir.write_states(study, states)?;
            if tables {
                dir.write_tables(study, states)?;
            }
            dir.write_manifest(manifest)?;
            Ok(dir)
        })();
        let dir = match built {
            Ok(d) => d,
            Err(e) => {
                let _ = fs::remove_dir_all(&tmp);
                return Err(e);
            }
        };
        move_into_place(&tmp, path, &parent)?;
        Ok(RunDir {
            path: path.to_path_buf(),
            _lock: dir._lock,
        })
    }

    /// Creates the empty layout (`state/`, `tables/`) at `path` and takes its lock.
    fn create_locked(path: &Path) -> Result<Self, RunDirError> {
        fs::create_dir(path).map_err(io(path))?;
        for sub in ["state", "tables"] {
            let p = path.join(sub);
            fs::create_dir(&p).map_err(io(&p))?;
        }
        Ok(RunDir {
            path: path.to_path_buf(),
            _lock: lock(path)?,
        })
    }

    /// Whether a process holds the lock of the run directory `path` right now (false
    /// where locks are not supported or there is no lock file).
    #[must_use]
    pub fn in_use(path: &Path) -> bool {
        let Ok(f) = fs::OpenOptions::new().write(true).open(path.join(".lock")) else {
            return false;
        };
        #[cfg(unix)]
        {
            use rustix::fs::{FlockOperation, flock};
            match flock(&f, FlockOperation::NonBlockingLockExclusive) {
                Ok(()) => {
                    let _ = flock(&f, FlockOperation::Unlock);
                    false
                }
                Err(e) => e == rustix::io::Errno::WOULDBLOCK,
            }
        }
        #[cfg(not(unix))]
        {
            drop(f);
            false
        }
    }

    /// Opens an existing run directory to read it, returning it with its manifest.
    pub fn open(path: &Path) -> Result<(Self, Manifest), RunDirError> {
        let manifest = read_manifest(path)?;
        Ok((
            RunDir {
                path: path.to_path_buf(),
                _lock: None,
            },
            manifest,
        ))
    }

    /// Opens an existing run directory to continue it: takes its lock (failing if
    /// another process holds it) and removes temporary files of killed writers.
    pub fn open_for_update(path: &Path) -> Result<(Self, Manifest), RunDirError> {
        // a run directory first (no lock file appears in anything else), then the lock,
        // then the manifest as it stands under the lock
        read_manifest(path)?;
        let lock = lock(path)?;
        remove_stale_temporaries(path);
        let manifest = read_manifest(path)?;
        Ok((
            RunDir {
                path: path.to_path_buf(),
                _lock: lock,
            },
            manifest,
        ))
    }

    fn state_path(&self, case: &Case) -> PathBuf {
        self.path.join("state").join(format!("{}.acc", case.name))
    }

    /// Reads the state of `case`, or `None` if the run has none yet.
    pub fn read_state(&self, case: &Case) -> Result<Option<CaseState>, RunDirError> {
        let p = self.state_path(case);
        match fs::read(&p) {
            Ok(bytes) => CaseState::decode(&bytes)
                .map(Some)
                .map_err(|error| RunDirError::State { path: p, error }),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
            Err(e) => Err(RunDirError::Io { path: p, error: e }),
        }
    }

    /// Writes every case's state.
    pub fn write_states(&self, study: &Study, states: &[CaseState]) -> Result<(), RunDirError> {
        for (case, state) in study.cases.iter().zip(states) {
            write_atomic(&self.state_path(case), &state.encode())?;
        }
        Ok(())
    }

    /// Writes every case's tables.
    pub fn write_tables(&self, study: &Study, states: &[CaseState]) -> Result<(), RunDirError> {
        for (k, (case, state)) in study.cases.iter().zip(states).enumerate() {
            let ctx = study.table_context(k);
            let dir = self.path.join("tables").join(&case.name);
            fs::create_dir_all(&dir).map_err(io(&dir))?;
            for (id, table) in case_tables(&ctx, &state.blocks) {
                write_atomic(&dir.join(id.file_name()), table.to_csv().as_bytes())?;
            }
            for (name, tables) in variant_tables(&ctx, &state.blocks) {
                let dir = dir.join("variants").join(name);
                fs::create_dir_all(&dir).map_err(io(&dir))?;
                for (id, table) in tables {
                    write_atomic(&dir.join(id.file_name()), table.to_csv().as_bytes())?;
                }
            }
            for (boxes, tables) in grid_tables(&ctx, &state.blocks, None) {
                let dir = dir.join(grid_dir_name(boxes));
                fs::create_dir_all(&dir).map_err(io(&dir))?;
                for (id, table) in tables {
                    write_atomic(&dir.join(id.file_name()), table.to_csv().as_bytes())?;
                }
            }
        }
        Ok(())
    }

    /// Writes the manifest.
    pub fn write_manifest(&self, manifest: &Manifest) -> Result<(), RunDirError> {
        let text = serde_json::to_string_pretty(manifest).map_err(|e| RunDirError::Invalid {
            path: self.path.join("manifest.json"),
            message: e.to_string(),
        })?;
        write_atomic(
            &self.path.join("manifest.json"),
            format!("{text}\n").as_bytes(),
        )
    }
}

fn read_manifest(path: &Path) -> Result<Manifest, RunDirError> {
    if !path.exists() {
        return Err(RunDirError::Missing(path.to_path_buf()));
    }
    let p = path.join("manifest.json");
    let text = fs::read_to_string(&p).map_err(|_| RunDirError::NotRun(path.to_path_buf()))?;
    let m: Manifest = serde_json::from_str(&text).map_err(|e| RunDirError::Invalid {
        path: p.clone(),
        message: e.to_string(),
    })?;
    if m.format != FORMAT {
        return Err(RunDirError::NotRun(path.to_path_buf()));
    }
    Ok(m)
}

/// The manifest of `study` with the given states and sessions.
#[must_use]
pub fn manifest(
    study: &Study,
    states: &[CaseState],
    status: Status,
    range: std::ops::Range<u64>,
    shard: Option<Shard>,
    sessions: Vec<Session>,
) -> Manifest {
    let last = study.schedule.len().saturating_sub(1);
    let cases = study
        .cases
        .iter()
        .zip(states)
        .enumerate()
        .map(|(k, (case, state))| {
            let (c, r) = state.blocks.iter().fold((0u64, 0u64), |(c, r), b| {
                b.times
                    .get(last)
                    .map_or((c, r), |t| (c + t.collisions[0], r + t.realizations))
            });
            CaseEntry {
                name: case.name.clone(),
                law: case.law,
                state: format!("state/{}.acc", case.name),
                tables: format!("tables/{}", case.name),
                realizations_done: state.done.len(),
                collisions_per_realization: if r > 0 { c as f64 / r as f64 } else { 0.0 },
                particles: case.particles,
                boxes: study.boxes_of(k) as u64,
            }
        })
        .collect();
    let times = study.schedule.times().to_vec();
    let base_times = (0..times.len())
        .filter(|&i| study.schedule.is_base(i))
        .map(|i| times[i])
        .collect();
    Manifest {
        format: FORMAT.to_string(),
        format_version: 1,
        status,
        program: study.program.clone(),
        fingerprint: study.fingerprint.clone(),
        config: study.config.clone(),
        cases,
        particles: study.init.n as u64,
        length: study.init.length(),
        boxes: study.boxes as u64,
        schedule: ScheduleInfo {
            times,
            base_times,
            dt: study.schedule.dt(),
        },
        realizations: RealizationInfo {
            planned: study.realizations(),
            range: [range.start, range.end],
            shard,
        },
        seeds: Seeds {
            master: study.seed(),
            generator:
                "ChaCha8Rng (rand_chacha 0.9): seed_from_u64(master), stream = realization index"
                    .into(),
        },
        sessions,
        error: None,
    }
}

impl Session {
    /// A session starting now.
    #[must_use]
    pub fn start(kind: &str, threads: usize) -> Self {
        Session {
            kind: kind.to_string(),
            started: now_rfc3339(),
            finished: None,
            threads: threads as u64,
            realizations: 0,
            collisions: 0,
            wall_seconds: 0.0,
            collisions_per_second: 0.0,
            host: Host::this(),
        }
    }

    /// Updates the session from the pool's totals.
    pub fn update(&mut self, totals: &PoolTotals, finished: bool) {
        self.realizations = totals.realizations;
        self.collisions = totals.collisions;
        self.wall_seconds = totals.wall_seconds;
        self.collisions_per_second = if totals.wall_seconds > 0.0 {
            totals.collisions as f64 / totals.wall_seconds
        } else {
            0.0
        };
        if finished {
            self.finished = Some(now_rfc3339());
        }
    }
}

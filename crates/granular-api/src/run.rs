//! `run`: an ensemble study into a run directory, new, resumed, or started-or-continued
//! (what a requeued batch job does).
//!
//! ```
//! use granular_api::run::{RunPlan, RunRequest, RunTarget};
//! use granular_api::study::StudySource;
//! let tmp = tempfile::tempdir().unwrap();
//! let plan = RunPlan::resolve(RunRequest {
//!     study: Some(StudySource::Text {
//!         toml: "version = 1\nname = \"tiny\"\n[system]\nn = 40\n[dynamics]\nlaw = \"step\"\n\
//!                r0 = 0.1\ndelta = 0.01\n[ensemble]\nrealizations = 2\nseed = 3\nblocks = 2\n\
//!                [observe]\ntimes = { kind = \"powers_of_two\", t_max = 4 }\n"
//!             .into(),
//!         origin: "tiny".into(),
//!     }),
//!     out: Some(tmp.path().join("run")),
//!     threads: Some(1),
//!     ..RunRequest::default()
//! })
//! .unwrap();
//! assert!(matches!(plan.target, RunTarget::New { .. }));
//! let cancel = std::sync::atomic::AtomicBool::new(false);
//! let summary = plan.exec(&cancel, &granular_ensemble::pool::Silent).unwrap();
//! assert_eq!(summary.cases, [("delta_0.01".to_string(), 2)]);
//! ```

use crate::error::{Error, input};
use crate::program;
use crate::study::{StudySource, default_out};
use granular_ensemble::driver::{self, Launch, Summary};
use granular_ensemble::pool::Progress;
use granular_ensemble::rundir::{Shard, Status};
use granular_ensemble::study::Study;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::time::Duration;

/// Seconds between checkpoints of finished realizations, unless asked otherwise.
pub const CHECKPOINT_SECONDS: f64 = 5.0;

/// Whether to continue a run directory.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub enum Resume {
    /// Start a new run directory.
    #[default]
    No,
    /// Continue the run directory named by `out` (`--out DIR --resume`).
    Out,
    /// Continue this run directory (`--resume DIR`).
    Dir(PathBuf),
}

/// Parses `I/N`, a shard of a study (0-based): realizations `[I*R/N, (I+1)*R/N)` of
/// `R`. The count is checked against a study's realizations when the plan is resolved.
///
/// ```
/// use granular_api::run::parse_shard;
/// assert_eq!(parse_shard("1/4").map(|s| (s.index, s.count)), Ok((1, 4)));
/// assert_eq!(parse_shard("1-3").unwrap_err(), "--shard 1-3: expected I/N with 0 <= I < N, e.g. 0/4");
/// ```
pub fn parse_shard(s: &str) -> Result<Shard, String> {
    let bad = || format!("--shard {s}: expected I/N with 0 <= I < N, e.g. 0/4");
    let (i, n) = s.split_once('/').ok_or_else(bad)?;
    let index: u64 = i.trim().parse().map_err(|_| bad())?;
    let count: u64 = n.trim().parse().map_err(|_| bad())?;
    let shard = Shard { index, count };
    shard.check(u64::MAX)?;
    Ok(shard)
}

/// The interval between checkpoints of `seconds` (`--checkpoint-seconds`): positive
/// and finite. A run's and a Slurm study's tasks' are checked alike.
///
/// ```
/// use granular_api::run::checkpoint_interval;
/// assert_eq!(checkpoint_interval(0.5).unwrap().as_millis(), 500);
/// assert_eq!(
///     checkpoint_interval(0.0).unwrap_err().to_string(),
///     "--checkpoint-seconds 0: must be positive"
/// );
/// ```
pub fn checkpoint_interval(seconds: f64) -> Result<Duration, Error> {
    if !(seconds.is_finite() && seconds > 0.0) {
        return Err(input(format!(
            "--checkpoint-seconds {seconds}: must be positive"
        )));
    }
    Ok(Duration::from_secs_f64(seconds))
}

/// What a front end was asked to run, before any check.
#[derive(Debug, Clone)]
pub struct RunRequest {
    /// The study; `None`: the directory's own when resuming, the default preset otherwise.
    pub study: Option<StudySource>,
    /// Output run directory; default: `runs/<name>-<UTC time>`.
    pub out: Option<PathBuf>,
    /// Worker threads; default: every available core.
    pub threads: Option<usize>,
    /// Run only this shard of the realizations.
    pub shard: Option<Shard>,
    /// Continue a run directory.
    pub resume: Resume,
    /// Seconds between checkpoints.
    pub checkpoint_seconds: f64,
}

impl Default for RunRequest {
    fn default() -> Self {
        RunRequest {
            study: None,
            out: None,
            threads: None,
            shard: None,
            resume: Resume::No,
            checkpoint_seconds: CHECKPOINT_SECONDS,
        }
    }
}

/// What a run plan does.
#[derive(Debug, Clone)]
pub enum RunTarget {
    /// Run `study` (or `shard` of it) into the new directory `out`.
    New {
        /// The resolved study.
        study: Box<Study>,
        /// The directory to create.
        out: PathBuf,
        /// The share of the realizations, if a shard.
        shard: Option<Shard>,
    },
    /// Start `study` in `out`, or continue it if `out` already holds this study and
    /// shard.
    StartOrContinue {
        /// The resolved study.
        study: Box<Study>,
        /// The directory to create or continue.
        out: PathBuf,
        /// The share of the realizations, if a shard.
        shard: Option<Shard>,
    },
    /// Continue the run in `dir` with its own configuration and shard.
    Resume {
        /// The run directory.
        dir: PathBuf,
    },
}

/// A checked run: what to do, with how many threads, checkpointing how often.
#[derive(Debug, Clone)]
pub struct RunPlan {
    /// What to run where.
    pub target: RunTarget,
    /// Worker threads (at least 1).
    pub threads: usize,
    /// Interval between checkpoints.
    pub checkpoint: Duration,
}

impl RunPlan {
    /// Checks a request and resolves its study, output directory and shard. Errors
    /// name the flag (or the configuration key) that is wrong.
    pub fn resolve(req: RunRequest) -> Result<Self, Error> {
        let threads = crate::threads(req.threads)?;
        let checkpoint = checkpoint_interval(req.checkpoint_seconds)?;
        // `--resume DIR` / `--resume --out DIR`: the directory to continue
        let resume_dir = match (req.resume, &req.out) {
            (Resume::No, _) => None,
            (Resume::Out, None) => {
                return Err(input(
                    "--resume needs the run directory: --resume DIR (or --out DIR)",
                ));
            }
            (Resume::Out, Some(out)) => Some(out.clone()),
            (Resume::Dir(d), Some(out)) if d != *out => {
                return Err(input(format!(
                    "--resume {} and --out {} name different directories",
                    d.display(),
                    out.display()
                )));
            }
            (Resume::Dir(d), _) => Some(d),
        };
        let plan = |target| RunPlan {
            target,
            threads,
            checkpoint,
        };
        let Some(source) = req.study else {
            if let Some(dir) = resume_dir {
                if req.shard.is_some() {
                    return Err(input(
                        "--resume DIR continues the run with its own configuration and shard: drop --shard (or give the CONFIG too)",
                    ));
                }
                return Ok(plan(RunTarget::Resume { dir }));
            }
            return Self::start(StudySource::default(), req.out, req.shard, None).map(plan);
        };
        Self::start(source, req.out, req.shard, resume_dir).map(plan)
    }

    fn start(
        source: StudySource,
        out: Option<PathBuf>,
        shard: Option<Shard>,
        resume_dir: Option<PathBuf>,
    ) -> Result<RunTarget, Error> {
        let study = Box::new(source.load()?);
        if let Some(s) = shard {
            s.check(study.realizations()).map_err(input)?;
        }
        Ok(match resume_dir {
            Some(out) => RunTarget::StartOrContinue { study, out, shard },
            None => {
                let out = out.unwrap_or_else(|| default_out(study.name()));
                RunTarget::New { study, out, shard }
            }
        })
    }

    /// A new run of `study` into `out` with the default checkpoint interval.
    #[must_use]
    pub fn new(study: Study, out: PathBuf, threads: usize) -> Self {
        RunPlan {
            target: RunTarget::New {
                study: Box::new(study),
                out,
                shard: None,
            },
            threads,
            checkpoint: Duration::from_secs_f64(CHECKPOINT_SECONDS),
        }
    }

    /// The run directory the plan writes.
    #[must_use]
    pub fn dir(&self) -> &Path {
        match &self.target {
            RunTarget::New { out, .. } | RunTarget::StartOrContinue { out, .. } => out,
            RunTarget::Resume { dir } => dir,
        }
    }

    /// The shard the plan runs, if it names one (a resumed run keeps its own).
    #[must_use]
    pub fn shard(&self) -> Option<Shard> {
        match &self.target {
            RunTarget::New { shard, .. } | RunTarget::StartOrContinue { shard, .. } => *shard,
            RunTarget::Resume { .. } => None,
        }
    }

    /// The line a front end prints when the work starts: the study, its size, the
    /// threads and the directory.
    #[must_use]
    pub fn banner(&self) -> String {
        let (study, out, shard, what) = match &self.target {
            RunTarget::Resume { dir } => return format!("granular: resuming {}", dir.display()),
            RunTarget::New { study, out, shard } => (study, out, shard, "writing to"),
            RunTarget::StartOrContinue { study, out, shard } => {
                (study, out, shard, "starting or continuing")
            }
        };
        let range = shard.map_or(0..study.realizations(), |s| s.range(study.realizations()));
        // the last observation time, and the transitions' t + dt partner beyond it
        let schedule = &study.schedule;
        let last_base = (0..schedule.len()).rev().find(|&i| schedule.is_base(i));
        let horizon = match last_base {
            Some(i) if schedule.partner(i).is_some() => {
                format!("t <= {} + dt", schedule.times()[i])
            }
            _ => format!("t <= {}", schedule.t_max()),
        };
        format!(
            "granular: study '{}': {} case(s) [{}] x {} realizations (N = {}, {horizon}), {} thread(s); {what} {}",
            study.name(),
            study.cases.len(),
            study
                .cases
                .iter()
                .map(|c| c.name.as_str())
                .collect::<Vec<_>>()
                .join(", "),
            range.end - range.start,
            (study.config.system.n.values().iter().map(u64::to_string))
                .collect::<Vec<_>>()
                .join(", "),
            self.threads,
            out.display()
        )
    }

    /// Runs the plan until done or until `cancel` is set. A run stopped by `cancel`
    /// saves what it finished and returns [`Error::Interrupted`] with its summary.
    pub fn exec(&self, cancel: &AtomicBool, progress: &dyn Progress) -> Result<Summary, Error> {
        let launch = Launch {
            threads: self.threads,
            shard: self.shard(),
            checkpoint: self.checkpoint,
            cancel,
        };
        let summary = match &self.target {
            RunTarget::New { study, out, .. } => driver::run_new(study, out, &launch, progress)?,
            RunTarget::StartOrContinue { study, out, .. } => {
                driver::run_or_resume(study, out, &launch, progress)?
            }
            RunTarget::Resume { dir } => driver::resume(dir, &program(), &launch, progress)?,
        };
        if summary.status == Status::Complete {
            Ok(summary)
        } else {
            Err(Error::Interrupted(Box::new(summary)))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reproduce::{ReproducePlan, ReproduceRequest};

    fn resolve(req: RunRequest) -> Result<RunTarget, String> {
        RunPlan::resolve(req)
            .map(|p| p.target)
            .map_err(|e| e.to_string())
    }

    #[test]
    fn resume_forms_resolve_to_their_targets() {
        let quick = || Some(StudySource::Preset("quick".into()));
        let dir = PathBuf::from("somewhere");
        let t = resolve(RunRequest {
            resume: Resume::Dir(dir.clone()),
            ..RunRequest::default()
        });
        assert!(matches!(t, Ok(RunTarget::Resume { dir: d }) if d == dir));
        let t = resolve(RunRequest {
            study: quick(),
            out: Some(dir.clone()),
            resume: Resume::Out,
            ..RunRequest::default()
        });
        assert!(matches!(t, Ok(RunTarget::StartOrContinue { out, .. }) if out == dir));
        let t = resolve(RunRequest {
            study: quick(),
            ..RunRequest::default()
        });
        assert!(matches!(t, Ok(RunTarget::New { out, .. }) if out.starts_with("runs")));
    }

    #[test]
    fn contradictory_requests_are_refused_by_flag() {
        let e = resolve(RunRequest {
            resume: Resume::Out,
            ..RunRequest::default()
        });
        assert_eq!(
            e.unwrap_err(),
            "--resume needs the run directory: --resume DIR (or --out DIR)"
        );
        let e = resolve(RunRequest {
            resume: Resume::Dir("a".into()),
            out: Some("b".into()),
            ..RunRequest::default()
        });
        assert_eq!(
            e.unwrap_err(),
            "--resume a and --out b name different directories"
        );
        let e = resolve(RunRequest {
            resume: Resume::Dir("a".into()),
            shard: Some(Shard { index: 0, count: 2 }),
            ..RunRequest::default()
        });
        assert!(e.unwrap_err().starts_with("--resume DIR continues the run"));
        let e = resolve(RunRequest {
            checkpoint_seconds: f64::NAN,
            ..RunRequest::default()
        });
        assert_eq!(e.unwrap_err(), "--checkpoint-seconds NaN: must be positive");
        let e = resolve(RunRequest {
            shard: Some(Shard {
                index: 0,
                count: 33,
            }),
            ..RunRequest::default()
        });
        assert_eq!(
            e.unwrap_err(),
            "--shard 0/33: more shards than realizations (32): use at most 32 shards"
        );
    }

    #[test]
    fn reproduce_analyses_and_draws_the_directory_it_runs() {
        let p = ReproducePlan::resolve(ReproduceRequest {
            out: Some("here".into()),
            threads: Some(1),
            ..ReproduceRequest::default()
        })
        .unwrap();
        assert_eq!(p.run.dir(), Path::new("here"));
        assert_eq!(p.analyze.dir, p.run.dir());
        assert_eq!(p.figures.dir, p.run.dir());
        assert_eq!(
            p.run.checkpoint,
            Duration::from_secs_f64(CHECKPOINT_SECONDS)
        );
        assert!(
            p.run.banner().starts_with(
                "granular: study 'quick': 3 case(s) [delta_0.004, delta_0.008, sticky]"
            )
        );
        assert!(p.run.banner().ends_with("1 thread(s); writing to here"));
    }
}

//! `bench`: what the engines cost. The straightforward heap engine (the yardstick: what
//! anyone would write), the fast and the ghost engine side by side on the same
//! realization (collisions per second, speed as a multiple of the heap engine's and of
//! the fast engine's, events the ghost engine executed), the soft engine beside the
//! fast one, the ensemble speed-up from one thread to all, the cost of observation, and
//! memory per realization; then a study's projected cost per engine, the paper
//! preset's unless another is named ([`projection`]). Benchmarks report throughput
//! beside a baseline measured in the same run; nothing here judges the numbers.
//!
//! A [`BenchRequest`] (the flags of `granular bench`, the keyword arguments of
//! `granular.bench`) resolves into a [`BenchPlan`], every value and the study checked
//! before anything is measured; its `exec` hands each line of the table to a sink as
//! it is measured and returns the [`BenchReport`] (what `--json` prints).
//!
//! ```
//! use granular_api::bench::{BenchPlan, BenchRequest};
//! let e = BenchPlan::resolve(&BenchRequest { repeats: 0, ..BenchRequest::default() });
//! assert_eq!(e.unwrap_err().to_string(), "--repeats 0: need at least 1");
//! let plan = BenchPlan::resolve(&BenchRequest {
//!     projection: true,
//!     preset: Some("quick".into()),
//!     engines: vec![granular_core::engine::EngineKind::Fast],
//!     ..BenchRequest::default()
//! })
//! .unwrap();
//! assert_eq!(plan.projection.unwrap().study.name(), "quick");
//! ```

pub mod clock;
pub mod engines;
pub mod ensemble;
pub mod projection;
pub mod text;

use crate::error::{Error, input};
use crate::program;
use crate::study::StudySource;
use ensemble::{Observation, Scaling};
use granular_core::engine::EngineKind;
use granular_core::engine::throughput::{Clock, Comparison, ThroughputError, Timing};
use granular_ensemble::study::ProgramInfo;
use projection::{Projection, ProjectionPlan};
use serde::Serialize;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};

/// Where the lines of the bench's table go, one at a time, as they are measured.
pub type Say<'a> = &'a dyn Fn(&str);

/// [`Error::Cancelled`] once `cancel` is set (checked between measurements).
fn check_cancel(cancel: &AtomicBool) -> Result<(), Error> {
    if cancel.load(Ordering::Relaxed) {
        Err(Error::Cancelled)
    } else {
        Ok(())
    }
}

/// A measurement that could not be made (an engine that failed).
fn measurement(e: ThroughputError) -> Error {
    Error::Failed(Box::new(e))
}

/// What a front end asked the bench for, before any check.
#[derive(Debug, Clone, PartialEq)]
pub struct BenchRequest {
    /// The engine table's time (default 2048; 256 with `quick`); with `projection`,
    /// the projection's (default: the study's last time).
    pub t_max: Option<f64>,
    /// Only the projection.
    pub projection: bool,
    /// The study the projection prices: an embedded preset (default: paper).
    pub preset: Option<String>,
    /// The study the projection prices: a configuration file.
    pub config: Option<PathBuf>,
    /// The projection's engines, the first the baseline of its ratios (default: see
    /// [`projection::DEFAULT_ENGINES`]).
    pub engines: Vec<EngineKind>,
    /// Where the projection's runs are split into phases (default:
    /// [`projection::DEFAULT_PHASES`]).
    pub phase_at: Vec<f64>,
    /// Interleaved repeats of each measurement (medians are reported).
    pub repeats: usize,
    /// The short version: `t = 0..256` and no projection.
    pub quick: bool,
    /// Time by the wall clock instead of the measuring thread's CPU time.
    pub wall: bool,
}

impl BenchRequest {
    /// The defaults, as a constant (for flag defaults): the full bench, one repeat.
    pub const DEFAULT: BenchRequest = BenchRequest {
        t_max: None,
        projection: false,
        preset: None,
        config: None,
        engines: Vec::new(),
        phase_at: Vec::new(),
        repeats: 1,
        quick: false,
        wall: false,
    };
}

impl Default for BenchRequest {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// A checked bench: which sections run, to which times, how often, by which clock.
#[derive(Debug, Clone)]
pub struct BenchPlan {
    /// Only the projection (the engine, soft, ensemble and observation sections are
    /// left out).
    pub projection_only: bool,
    /// The engine table's time.
    pub t_max: f64,
    /// The short version's times.
    pub quick: bool,
    /// Interleaved repeats of each measurement.
    pub repeats: usize,
    /// The clock of the single-thread measurements.
    pub clock: Clock,
    /// The projection (none for the short version).
    pub projection: Option<ProjectionPlan>,
}

/// What the bench measured (`granular bench --json`); the sections that did not run
/// are left out (the engine table is empty).
#[derive(Debug, Clone, Serialize)]
pub struct BenchReport {
    /// The program measured.
    pub program: ProgramInfo,
    /// The clock's name (`thread-cpu` or `wall`).
    pub clock: &'static str,
    /// The engine table: one comparison per delta.
    pub engines: Vec<Comparison>,
    /// The soft-contact rows.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub soft: Vec<Timing>,
    /// The ensemble's thread scaling.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub scaling: Option<Scaling>,
    /// The cost of observation.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub observation: Option<Observation>,
    /// The study's projected cost per engine.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub projection: Option<Projection>,
}

impl BenchPlan {
    /// Checks a request and loads the projection's study; errors name the flag (or the
    /// study and its key), before anything is measured.
    pub fn resolve(req: &BenchRequest) -> Result<Self, Error> {
        let t_max = req.t_max.unwrap_or(if req.quick { 256.0 } else { 2048.0 });
        if !(t_max.is_finite() && t_max >= 1.0) {
            return Err(input(format!("--t-max {t_max}: need t_max >= 1")));
        }
        if req.repeats == 0 {
            return Err(input("--repeats 0: need at least 1"));
        }
        let no_projection = req.quick && !req.projection;
        for (given, flag, what) in [
            (!req.engines.is_empty(), "--engine", "engines"),
            (!req.phase_at.is_empty(), "--phase-at", "phases"),
            (req.preset.is_some(), "--preset", "a study"),
            (req.config.is_some(), "--config", "a study"),
        ] {
            if given && no_projection {
                return Err(input(format!(
                    "{flag}: only the projection takes {what}, and --quick has none"
                )));
            }
        }
        projection::check_phases(&req.phase_at)?;
        let source = StudySource::choose(req.config.clone(), req.preset.clone())
            .map_err(|_| input("--config and --preset: give one study, not both"))?;
        let clock = clock::clock(req.wall);
        let projection = if no_projection {
            None
        } else {
            // the full bench runs the study to its last time; the projection alone to
            // the time asked for
            let until = if req.projection { req.t_max } else { None };
            Some(ProjectionPlan::resolve(
                source,
                (&req.engines, &req.phase_at),
                (until, req.repeats),
                clock,
            )?)
        };
        Ok(BenchPlan {
            projection_only: req.projection,
            t_max,
            quick: req.quick,
            repeats: req.repeats,
            clock,
            projection,
        })
    }

    /// Runs the bench's sections in order, handing each line of the table to `say` as
    /// it is measured. Once `cancel` is set, the measurement under way finishes and the
    /// bench stops with [`Error::Cancelled`].
    pub fn exec(&self, cancel: &AtomicBool, say: Say<'_>) -> Result<BenchReport, Error> {
        let (clock, repeats) = (self.clock, self.repeats);
        let mut report = BenchReport {
            program: program(),
            clock: clock.name,
            engines: Vec::new(),
            soft: Vec::new(),
            scaling: None,
            observation: None,
            projection: None,
        };
        if !self.projection_only {
            say(&format!(
                "# granular bench: N = 20000, r0 = 0.1, t = 0..{}, clock {}, {repeats} repeat(s)",
                self.t_max, clock.name
            ));
            report.engines = engines::engine_table(self.t_max, repeats, clock, (cancel, say))?;
            report.soft = engines::soft_table(self.quick, repeats, clock, (cancel, say))?;
            let (realizations, scale_t) = if self.quick { (4, 64.0) } else { (8, 256.0) };
            say(&format!(
                "## ensemble: {realizations} realizations to t = {scale_t}, wall clock"
            ));
            let s = ensemble::scaling(realizations, scale_t, cancel)?;
            say(&s.line());
            let obs_t = if self.quick { 256.0 } else { self.t_max };
            say(&format!(
                "## observation: one realization to t = {obs_t} at every scheduled time ({} clock)",
                clock.name
            ));
            let o = ensemble::observation(obs_t, repeats, clock, cancel)?;
            say(&o.line());
            report.scaling = Some(s);
            report.observation = Some(o);
        }
        if let Some(p) = &self.projection {
            report.projection = Some(p.exec(cancel, say)?);
        }
        Ok(report)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn refusal(req: BenchRequest) -> String {
        BenchPlan::resolve(&req).unwrap_err().to_string()
    }

    #[test]
    fn requests_are_checked_before_anything_runs() {
        let d = BenchRequest::default;
        assert_eq!(
            refusal(BenchRequest {
                t_max: Some(0.5),
                ..d()
            }),
            "--t-max 0.5: need t_max >= 1"
        );
        assert_eq!(
            refusal(BenchRequest {
                quick: true,
                preset: Some("quick".into()),
                config: Some("a.toml".into()),
                ..d()
            }),
            "--preset: only the projection takes a study, and --quick has none"
        );
        assert_eq!(
            refusal(BenchRequest {
                projection: true,
                preset: Some("quick".into()),
                config: Some("a.toml".into()),
                ..d()
            }),
            "--config and --preset: give one study, not both"
        );
        let quick = BenchPlan::resolve(&BenchRequest { quick: true, ..d() }).unwrap();
        assert!(quick.projection.is_none() && !quick.projection_only);
        assert_eq!(quick.t_max, 256.0);
        // the full bench prices the paper preset to its own last time
        let full = BenchPlan::resolve(&d()).unwrap();
        let p = full.projection.unwrap();
        assert_eq!((p.origin.as_str(), p.t_max), ("preset paper", None));
        assert_eq!(p.engines, projection::DEFAULT_ENGINES);
        assert_eq!(p.phases, projection::DEFAULT_PHASES);
    }

    /// The projection alone on a small study: the report holds it and no other
    /// section, and the table's lines name the study; the numbers are not judged.
    #[test]
    fn a_projection_alone_reports_only_the_projection() {
        let tmp = tempfile::tempdir().unwrap();
        let file = tmp.path().join("s.toml");
        std::fs::write(
            &file,
            "version = 1\nname = \"small\"\n[system]\nn = 300\n[dynamics]\nlaw = \"step\"\n\
             r0 = 0.1\ndelta = [0.01, 0.05]\n[ensemble]\nrealizations = 10\nseed = 3\nblocks = 2\n\
             [observe]\ntimes = { kind = \"powers_of_two\", t_max = 4 }\n",
        )
        .unwrap();
        let plan = BenchPlan::resolve(&BenchRequest {
            projection: true,
            config: Some(file),
            engines: vec![EngineKind::Fast, EngineKind::Heap],
            t_max: Some(4.0),
            ..BenchRequest::default()
        })
        .unwrap();
        let lines = std::sync::Mutex::new(Vec::new());
        let say = |l: &str| lines.lock().unwrap().push(l.to_string());
        let report = plan.exec(&AtomicBool::new(false), &say).unwrap();
        assert!(report.engines.is_empty() && report.soft.is_empty());
        assert!(report.scaling.is_none() && report.observation.is_none());
        let p = report.projection.unwrap();
        assert_eq!(
            (p.study.as_str(), p.realizations, p.t_max),
            ("small", 10, 4.0)
        );
        assert_eq!(p.comparisons.len(), 2);
        assert_eq!(p.engines.len(), 2);
        for c in &p.comparisons {
            assert_eq!(c.runs[0].counters, c.runs[1].counters);
        }
        let lines = lines.into_inner().unwrap();
        assert!(
            lines[0].starts_with("## projection: study small ("),
            "{lines:?}"
        );
        // a header, two lines per case, two summary lines
        assert_eq!(lines.len(), 1 + 1 + 2 * 2 + 2, "{lines:?}");
        let cancelled = plan.exec(&AtomicBool::new(true), &|_| {});
        assert!(matches!(cancelled, Err(Error::Cancelled)));
    }
}

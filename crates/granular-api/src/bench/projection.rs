//! The projection: what a study costs with each engine (by default the paper preset).
//! The study's first realization (its seed, realization 0) of each of its cases (one
//! per law: the paper's four deltas) is run from `t = 0` to the study's last time by
//! every engine, interleaved, timed by the measuring thread's CPU time; the study's
//! projected core-hours per engine are the sum over cases of the median seconds per
//! realization times the study's realizations per case. Dynamics only (observation adds
//! 0.3 %, see `docs/performance.md`), and one realization per case, not a sample of
//! them.
//!
//! Each run is also split into phases (by default at t = 2048 and 8192: the late-time
//! window `2048..8192` is one of the ghost engine's targets), and every phase's cost
//! per collision is reported beside the baseline's, per case and summed over them.
//!
//! A study of the soft law is priced with the soft engine (the only one that runs it);
//! its "collisions" are the contacts it counts, and its time goes into time steps, not
//! collisions.

mod costs;
mod lines;

use super::{Say, check_cancel, measurement};
use crate::error::{Error, input};
use crate::study::StudySource;
use granular_core::engine::EngineKind;
use granular_core::engine::throughput::{Clock, Comparison, Workload, compare_phased};
use granular_core::restitution::Law;
use granular_ensemble::study::Study;
use serde::Serialize;
use std::sync::atomic::AtomicBool;

/// The engines a bare projection compares, the baseline of the ratios first.
pub const DEFAULT_ENGINES: &[EngineKind] = &[
    EngineKind::Fast,
    EngineKind::Heap,
    EngineKind::Ghost,
    EngineKind::Hybrid,
];

/// Where the runs are split by default: the late-time window `2048..8192`.
pub const DEFAULT_PHASES: &[f64] = &[2048.0, 8192.0];

/// The study a bare projection prices.
pub const DEFAULT_STUDY: &str = "paper";

/// One phase of one engine's runs, summed over the cases.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PhaseCost {
    /// Start time.
    pub from: f64,
    /// End time.
    pub to: f64,
    /// Collisions in the phase, all cases.
    pub collisions: u64,
    /// Median CPU seconds of the phase, summed over the cases.
    pub seconds: f64,
    /// Whether the clock resolved this phase of every case and repeat, of this engine
    /// and of the first one; without it the rates below are left out (a phase shorter
    /// than the clock's resolution has none).
    pub resolved: bool,
    /// Nanoseconds per collision over the phase, all cases.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ns_per_collision: Option<f64>,
    /// The first engine's nanoseconds per collision over this one's.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub speedup: Option<f64>,
    /// The same within each repeat (the phase's times of that repeat summed over the
    /// cases), in repeat order: the spread of the median above (empty when unresolved).
    pub speedup_by_repeat: Vec<f64>,
}

/// One engine's cost of the study.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EngineCost {
    /// The engine.
    pub engine: EngineKind,
    /// Median CPU seconds of one realization, per case (in the study's order).
    pub seconds: Vec<f64>,
    /// Their sum: one realization of every case.
    pub seconds_all_cases: f64,
    /// Whether the clock resolved every run of this engine and of the first one;
    /// without it the speed-ups are left out.
    pub resolved: bool,
    /// The first engine's total over this one's (the speed-up of a whole realization).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub speedup: Option<f64>,
    /// The same within each repeat (that repeat's times summed over the cases), in
    /// repeat order: the spread of the speed-up above (empty when unresolved).
    pub speedup_by_repeat: Vec<f64>,
    /// Engine state after the last time, per case (bytes).
    pub state_bytes: Vec<usize>,
    /// Projected core-hours of the whole study.
    pub core_hours: f64,
    /// The runs' phases, summed over the cases.
    pub phases: Vec<PhaseCost>,
}

/// One case of the study projected.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ProjectedCase {
    /// The case's name (its tables' directory in a run).
    pub name: String,
    /// Its law.
    pub law: Law,
    /// Its number of particles.
    pub particles: u64,
}

/// What the projection measured and what the study costs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Projection {
    /// The study projected: its name.
    pub study: String,
    /// Where its configuration came from (`preset paper`, a file's path).
    pub source: String,
    /// Its cases.
    pub cases: Vec<ProjectedCase>,
    /// Realizations per case in the study.
    pub realizations: u64,
    /// The time each realization runs to (the study's last time unless overridden).
    pub t_max: f64,
    /// Where the runs were split into phases (those before `t_max`).
    pub phases: Vec<f64>,
    /// The measurements, one comparison per case.
    pub comparisons: Vec<Comparison>,
    /// The cost per engine, in the order measured.
    pub engines: Vec<EngineCost>,
}

/// A checked projection: the study, its engines (the baseline first), where the runs
/// are split, how far they run and how often.
#[derive(Debug, Clone)]
pub struct ProjectionPlan {
    /// The study priced.
    pub study: Box<Study>,
    /// Where it came from (`preset paper`, a file's path), as messages name it.
    pub origin: String,
    /// The engines, the baseline of the ratios first.
    pub engines: Vec<EngineKind>,
    /// Phase edges as asked for (finite, at least 1; those too close to the one
    /// before or to the end are dropped when measured).
    pub phases: Vec<f64>,
    /// The time each realization runs to; `None`: the study's last time.
    pub t_max: Option<f64>,
    /// Interleaved repeats of each measurement.
    pub repeats: usize,
    /// The clock of the measurements.
    pub clock: Clock,
}

/// Refuses phase times that are not finite or below 1 (the first phase, from 0, would
/// be too short to hold collisions at every delta); called before anything is measured.
pub fn check_phases(phases: &[f64]) -> Result<(), Error> {
    for &t in phases {
        if !(t.is_finite() && t >= 1.0) {
            return Err(input(format!("--phase-at {t}: need a finite time >= 1")));
        }
    }
    Ok(())
}

/// The edges of the phases of runs to `t_max`, in order: an edge less than one time
/// unit after the one before (or before `t_max`) is dropped, so that every phase holds
/// collisions at every delta.
fn phase_edges(phases: &[f64], t_max: f64) -> Vec<f64> {
    let mut sorted = phases.to_vec();
    sorted.sort_by(f64::total_cmp);
    let mut edges: Vec<f64> = Vec::new();
    for t in sorted {
        if t - edges.last().copied().unwrap_or(0.0) >= 1.0 && t <= t_max - 1.0 {
            edges.push(t);
        }
    }
    edges
}

/// Whether `study` is of the sticky gas, which [`EngineKind::build_for`] runs with its
/// aggregation engine whatever the kind.
fn sticky_gas(study: &Study) -> bool {
    study.cases.iter().all(|c| c.law == Law::Sticky)
}

/// The engines a projection of `study` (from `origin`) runs: `given`, else
/// [`DEFAULT_ENGINES`] and the study's own engine if it is another (the soft engine
/// alone for a study of the soft law, the study's engine alone for the sticky gas,
/// which every kind runs with its aggregation engine). An engine that cannot run a
/// case's law is refused: the soft engine runs only the soft law, and only it does.
fn engines(study: &Study, origin: &str, given: &[EngineKind]) -> Result<Vec<EngineKind>, Error> {
    let soft = |law: &Law| matches!(law, Law::Soft(_));
    let engines = if !given.is_empty() {
        given.to_vec()
    } else if study.cases.iter().all(|c| soft(&c.law)) {
        vec![EngineKind::Soft]
    } else if sticky_gas(study) {
        // the sticky gas runs its own engine whatever the kind: one run says it all
        vec![study.engine]
    } else {
        let mut all = DEFAULT_ENGINES.to_vec();
        if !all.contains(&study.engine) && study.engine != EngineKind::Soft {
            all.push(study.engine);
        }
        all
    };
    for &e in &engines {
        let Some(case) = study
            .cases
            .iter()
            .find(|c| soft(&c.law) != (e == EngineKind::Soft))
        else {
            continue;
        };
        return Err(input(if e == EngineKind::Soft {
            format!(
                "--engine soft: case {} of {origin} has law {}, and the soft engine runs only the soft law",
                case.name,
                case.law.label()
            )
        } else {
            format!(
                "--engine {}: case {} of {origin} has the soft law, which only the soft engine runs",
                e.name(),
                case.name
            )
        }));
    }
    Ok(engines)
}

impl ProjectionPlan {
    /// The projection of the study `source` names (default: [`DEFAULT_STUDY`]), loaded
    /// and checked, with `engines` (default: see [`DEFAULT_ENGINES`]) split at `phases`
    /// (default: [`DEFAULT_PHASES`]). Errors name the flag, the study and its case.
    pub fn resolve(
        source: Option<StudySource>,
        (engines_given, phases): (&[EngineKind], &[f64]),
        (t_max, repeats): (Option<f64>, usize),
        clock: Clock,
    ) -> Result<Self, Error> {
        check_phases(phases)?;
        let source = source.unwrap_or_else(|| StudySource::Preset(DEFAULT_STUDY.into()));
        let origin = source.origin();
        let study = Box::new(source.load()?);
        let engines = engines(&study, &origin, engines_given)?;
        Ok(ProjectionPlan {
            study,
            origin,
            engines,
            phases: if phases.is_empty() {
                DEFAULT_PHASES.to_vec()
            } else {
                phases.to_vec()
            },
            t_max,
            repeats,
            clock,
        })
    }

    /// What the table calls the study: `preset NAME`, or `study NAME (ORIGIN)`.
    fn what(&self) -> String {
        let origin = &self.origin;
        if *origin == format!("preset {}", self.study.name()) {
            origin.clone()
        } else {
            format!("study {} ({origin})", self.study.name())
        }
    }

    /// Measures the study's cost with every engine; `say` gets each line of the table
    /// as it is measured. Once `cancel` is set, the measurement under way finishes and
    /// the projection stops with [`Error::Cancelled`].
    pub fn exec(&self, cancel: &AtomicBool, say: Say<'_>) -> Result<Projection, Error> {
        let study = &self.study;
        let realizations = study.realizations();
        let t_max = self.t_max.unwrap_or(study.schedule.t_max());
        let phases = phase_edges(&self.phases, t_max);
        let what = self.what();
        say(&format!(
            "## projection: {what}, {} cases x {realizations} realizations, t = 0..{t_max}, \
             N = {}, one realization per case, {} clock",
            study.cases.len(),
            sizes(study),
            self.clock.name
        ));
        if self.engines.contains(&EngineKind::Soft) {
            say("(the soft engine's collisions are the contacts it counts; it steps in time)");
        }
        if sticky_gas(study) {
            say("(the sticky gas runs its aggregation engine whatever the engine named)");
        }
        let width = (study.cases.iter().map(|c| c.name.len()))
            .max()
            .unwrap_or(0)
            .max(4);
        say(&format!(
            "{:>width$} {:>10} {:>14} {:>10} {:>10} {:>10} {:>12}",
            "case", "engine", "collisions", "CPU s", "M/s", "x first", "state bytes"
        ));
        let mut comparisons = Vec::new();
        for (k, case) in study.cases.iter().enumerate() {
            check_cancel(cancel)?;
            let workload = Workload {
                initial: study.init_of(k),
                seed: study.seed(),
                realization: 0,
                law: case.law,
                t_max,
            };
            let c = compare_phased(&workload, &self.engines, self.repeats, self.clock, &phases)
                .map_err(measurement)?;
            lines::case_lines(&case.name, &c, width)
                .iter()
                .for_each(|l| say(l));
            comparisons.push(c);
        }
        let costs = costs::engine_costs(&comparisons, &self.engines, realizations);
        // the sticky gas has no engine of its own to mark: every kind runs it alike
        let own = (!sticky_gas(study)).then_some(study.engine);
        let summary = (&*what, self.engines[0], own);
        (lines::summary(&costs, summary, !phases.is_empty()).iter()).for_each(|l| say(l));
        Ok(Projection {
            study: study.name().to_string(),
            source: self.origin.clone(),
            cases: (study.cases.iter())
                .map(|c| ProjectedCase {
                    name: c.name.clone(),
                    law: c.law,
                    particles: c.particles,
                })
                .collect(),
            realizations,
            t_max,
            phases,
            comparisons,
            engines: costs,
        })
    }
}

/// The study's sizes as the banner says them: `20000`, or `20000, 100000`.
fn sizes(study: &Study) -> String {
    let sizes = study.config.system.n.values();
    (sizes.iter().map(u64::to_string))
        .collect::<Vec<_>>()
        .join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn phase_edges_leave_no_short_phase() {
        assert_eq!(
            phase_edges(&[8192.0, 2048.0], 32769.0),
            vec![2048.0, 8192.0]
        );
        // duplicates, edges closer than 1 to the one before or to the end: dropped
        assert_eq!(
            phase_edges(&[2.0, 2.0, 2.5, 3.0, 31.5, 40.0], 32.0),
            vec![2.0, 3.0]
        );
        assert!(phase_edges(&[1.0], 1.5).is_empty());
        assert!(check_phases(&[0.5]).is_err());
        assert!(check_phases(&[f64::NAN]).is_err());
        assert!(check_phases(&[1.0, 7.0]).is_ok());
    }

    #[test]
    fn default_engines_follow_the_study() {
        let load = |name: &str| {
            let source = StudySource::Preset(name.into());
            (source.load().unwrap(), source.origin())
        };
        let (mut paper, origin) = load("paper");
        assert_eq!(engines(&paper, &origin, &[]).unwrap(), DEFAULT_ENGINES);
        // a study's own engine outside the defaults is priced beside them
        paper.engine = EngineKind::Reference;
        let all = engines(&paper, &origin, &[]).unwrap();
        assert_eq!(all[..DEFAULT_ENGINES.len()], *DEFAULT_ENGINES);
        assert_eq!(all[DEFAULT_ENGINES.len()..], [EngineKind::Reference]);
        assert!(engines(&paper, &origin, &[EngineKind::Soft]).is_err());
        // the sticky gas: one run of the study's engine (every kind runs it alike)
        for case in &mut paper.cases {
            case.law = Law::Sticky;
        }
        assert_eq!(
            engines(&paper, &origin, &[]).unwrap(),
            [EngineKind::Reference]
        );
        let (chi, origin) = load("chi");
        assert_eq!(engines(&chi, &origin, &[]).unwrap(), [EngineKind::Soft]);
        assert!(engines(&chi, &origin, &[EngineKind::Soft, EngineKind::Fast]).is_err());
    }
}

//! Measuring engines side by side: collisions per second on one realization.
//!
//! [`compare`] runs every requested engine on the *same* initial state, interleaved
//! repeat by repeat (heap, fast, ..., heap, fast, ...), so slow drifts of the
//! machine (other jobs, frequency changes) hit all engines alike. Each repeat times only
//! [`Engine::advance`] from `t = 0` to the workload's `t_max` (building the engine, i.e.
//! the first prediction of all `N` gaps, is excluded: it is `O(N)` against `O(N t)`
//! events). It reports the median over repeats of each engine's collisions per second,
//! and the median over repeats of the per-repeat ratio to each engine of the comparison
//! (the first one is the baseline: normally the straightforward heap engine,
//! [`super::heap`], which is what a speed-up should be quoted against; the reference
//! engine is slower than a plain heap engine, and no yardstick): a
//! ratio measured within one repeat is far less noisy than the ratio of two medians.
//!
//! [`compare_phased`] also splits each run at given times and reports every phase's
//! seconds and collisions, so that one run gives the cost of early and late times side
//! by side (the engines' advantages differ between them).
//!
//! A measured duration shorter than [`RESOLVED_TICKS`] ticks of the clock's resolution
//! is *unresolved*: every rate and ratio that rests on it is `None` (left out of the
//! JSON), never a NaN or an infinity, and the phase or run says `resolved: false`.
//!
//! This module only times and returns numbers; printing is left to the caller (the
//! `granular bench` command).
//!
//! ```
//! use granular_core::engine::{EngineKind, throughput::{Workload, compare}};
//! let mut w = Workload::paper(0.004, 4.0);
//! w.initial.n = 500;
//! let c = compare(&w, &[EngineKind::Heap, EngineKind::Fast], 3).unwrap();
//! assert_eq!(c.runs.len(), 2);
//! // same physics: the same number of collisions
//! assert_eq!(c.runs[0].counters, c.runs[1].counters);
//! // the fast engine's speed as a multiple of the heap engine's, and the other way round
//! let up = c.runs[1].ratio_to(EngineKind::Heap).unwrap();
//! assert_eq!(Some(up), c.runs[1].ratio);
//! assert!(up > 0.0 && c.runs[0].ratio_to(EngineKind::Fast).is_some());
//! ```

use super::{BuildError, Counters, Engine, EngineError, EngineKind, EngineVisitor};
use crate::init::InitialState;
use crate::restitution::Law;
use crate::ring::{Ring, RingError};
use serde::Serialize;
use std::sync::OnceLock;
use std::time::Instant;

/// Durations shorter than this many ticks of a clock's [`Clock::resolution`] are
/// unresolved: no rate or ratio is computed from them (a duration of 100 ticks is known
/// to 1 %).
pub const RESOLVED_TICKS: f64 = 100.0;

/// Where times come from: a name for the report, a function returning seconds since
/// some fixed origin, and the clock's resolution. [`Clock::wall`] is the default; on a
/// shared machine a caller may pass the CPU time of the measuring thread instead
/// (`granular bench` reads `CLOCK_THREAD_CPUTIME_ID`), which does not count the time
/// other jobs hold the core. The library itself does no I/O.
#[derive(Debug, Clone, Copy)]
pub struct Clock {
    /// Shown next to the numbers, e.g. `wall` or `thread-cpu`.
    pub name: &'static str,
    /// Seconds since an arbitrary fixed origin.
    pub seconds: fn() -> f64,
    /// The smallest step of [`Clock::seconds`], in seconds (a clock that advances in
    /// scheduler ticks has a resolution of milliseconds).
    pub resolution: f64,
}

impl Clock {
    /// Wall-clock time (`std::time::Instant`).
    #[must_use]
    pub fn wall() -> Self {
        fn seconds() -> f64 {
            static ORIGIN: OnceLock<Instant> = OnceLock::new();
            ORIGIN.get_or_init(Instant::now).elapsed().as_secs_f64()
        }
        Clock {
            name: "wall",
            seconds,
            // `Instant` counts nanoseconds on the platforms the project runs on
            resolution: 1e-9,
        }
    }

    /// Whether a duration of `seconds` is resolved by this clock (at least
    /// [`RESOLVED_TICKS`] ticks).
    #[must_use]
    pub fn resolves(&self, seconds: f64) -> bool {
        seconds.is_finite() && seconds >= RESOLVED_TICKS * self.resolution
    }
}

/// One benchmark case: an initial state, a law and a final time.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Workload {
    /// System size, density, momentum convention.
    pub initial: InitialState,
    /// Master seed of the realization.
    pub seed: u64,
    /// Realization index under `seed`.
    pub realization: u64,
    /// Restitution law (the paper's step law in [`Workload::paper`]); a law a study can
    /// name, run by each engine as a study would ([`EngineKind::build_for`]).
    pub law: Law,
    /// Every engine runs from `t = 0` to `t_max`.
    pub t_max: f64,
}

impl Workload {
    /// The paper's system (`N = 20000`, `rho = 1`, `r0 = 0.1`) with the given `delta`,
    /// realization 0 of seed 1, run to `t_max`.
    #[must_use]
    pub fn paper(delta: f64, t_max: f64) -> Self {
        Workload {
            initial: InitialState::paper(),
            seed: 1,
            realization: 0,
            law: Law::Step { r0: 0.1, delta },
            t_max,
        }
    }

    /// The initial ring of this workload.
    pub fn ring(&self) -> Result<Ring, RingError> {
        self.initial.sample(self.seed, self.realization)
    }
}

/// The measurements of one engine on one workload.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EngineRun {
    /// Which engine.
    pub engine: EngineKind,
    /// Collision counts of one run (identical across repeats: the engines are
    /// deterministic).
    pub counters: Counters,
    /// Events the engine processed (popped and executed) per run; equals
    /// `counters.collisions` for engines that execute every collision.
    pub events: u64,
    /// Wall-clock seconds of each repeat, in order.
    pub seconds: Vec<f64>,
    /// Whether every repeat's duration is resolved by the clock ([`Clock::resolves`]);
    /// without it the rates and ratios below are `None`.
    pub resolved: bool,
    /// Median over repeats of `counters.collisions / seconds`: physical collisions per
    /// second (for an engine that skips events, the real dynamics' collisions that it
    /// accounts for).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub collisions_per_second: Option<f64>,
    /// Median over repeats of this engine's collisions per second divided by the
    /// baseline's (the first engine of the comparison) in the same repeat; 1 for the
    /// baseline itself.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ratio: Option<f64>,
    /// The same median ratio to every engine of the comparison, in its order (this
    /// engine's speed as a multiple of each one's).
    pub ratios: Vec<Ratio>,
    /// Bytes of engine state for this workload's `N` after the run
    /// ([`Engine::state_bytes`]).
    pub state_bytes: usize,
    /// The run split at the phase times of [`compare_phased`] (one phase, the whole
    /// run, without them).
    pub phases: Vec<Phase>,
}

/// One phase `from..to` of a timed run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Phase {
    /// Start time.
    pub from: f64,
    /// End time.
    pub to: f64,
    /// Collisions in the phase (identical across repeats).
    pub collisions: u64,
    /// Seconds of the phase in each repeat, in order.
    pub seconds: Vec<f64>,
    /// Whether every repeat's duration is resolved by the clock ([`Clock::resolves`])
    /// and the phase has collisions; without it its rates are `None`.
    pub resolved: bool,
}

impl Phase {
    /// Median over repeats of the nanoseconds per collision; `None` for an unresolved
    /// phase.
    #[must_use]
    pub fn ns_per_collision(&self) -> Option<f64> {
        if !self.resolved {
            return None;
        }
        let ns: Vec<f64> = self
            .seconds
            .iter()
            .map(|&s| s * 1e9 / self.collisions as f64)
            .collect();
        Some(median(&ns))
    }

    /// This phase's speed per collision as a multiple of `base`'s (the same phase of
    /// another engine): the median over repeats of the ratio within each repeat; `None`
    /// unless both phases are resolved.
    #[must_use]
    pub fn speedup_over(&self, base: &Phase) -> Option<f64> {
        if !(self.resolved && base.resolved) {
            return None;
        }
        let within: Vec<f64> = self
            .seconds
            .iter()
            .zip(&base.seconds)
            .map(|(&s, &b)| (b / base.collisions as f64) / (s / self.collisions as f64))
            .collect();
        Some(median(&within))
    }
}

/// This engine's speed as a multiple of engine `to`'s (median over repeats of the ratio
/// within each repeat).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Ratio {
    /// The engine divided by.
    pub to: EngineKind,
    /// The median ratio; `None` unless both engines' runs are resolved.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ratio: Option<f64>,
}

impl EngineRun {
    /// This engine's speed as a multiple of engine `to`'s, if `to` was in the
    /// comparison.
    #[must_use]
    pub fn ratio_to(&self, to: EngineKind) -> Option<f64> {
        self.ratios
            .iter()
            .find(|r| r.to == to)
            .and_then(|r| r.ratio)
    }
}

/// The result of [`compare`] (serializable, for a `--json` report).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Comparison {
    /// What was run.
    pub workload: Workload,
    /// Number of repeats per engine.
    pub repeats: usize,
    /// Name of the [`Clock`] that timed the runs.
    pub clock: &'static str,
    /// Its resolution in seconds ([`Clock::resolution`]).
    pub clock_resolution: f64,
    /// One entry per requested engine, in the requested order; the first is the
    /// baseline of the ratios.
    pub runs: Vec<EngineRun>,
}

/// Why a measurement could not be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ThroughputError {
    /// The workload's initial state is invalid.
    #[error("bad initial state: {0}")]
    Ring(#[from] RingError),
    /// An engine stopped (e.g. inelastic collapse).
    #[error("engine {engine} failed: {source}")]
    Engine {
        /// The engine's name.
        engine: &'static str,
        /// What went wrong.
        source: EngineError,
    },
    /// Nothing to measure.
    #[error("need at least one engine and one repeat")]
    Empty,
    /// A phase time that is not a finite positive time, or not after the one before.
    #[error("phase time {0}: need finite times > 0, increasing")]
    Phases(f64),
    /// The soft engine runs soft contacts, not the workload's step law: time it with
    /// [`time_engine`].
    #[error("the soft engine does not run the step law; time it with time_engine")]
    NotEventDriven,
    /// An engine that cannot run the workload's law (an event-driven engine and the soft
    /// contact law).
    #[error(transparent)]
    Build(BuildError),
}

/// Result of timing one run.
struct Timed {
    counters: Counters,
    events: u64,
    seconds: f64,
    state_bytes: usize,
    /// Per phase: collisions and seconds.
    phases: Vec<(u64, f64)>,
}

/// Times `engine` advanced to `t_max`, split at `edges` (increasing, inside
/// `0..t_max`): only the advances are timed; the counters read at each edge are not.
fn time_one<E: Engine>(
    mut engine: E,
    t_max: f64,
    edges: &[f64],
    clock: Clock,
) -> Result<Timed, ThroughputError> {
    let mut phases = Vec::with_capacity(edges.len() + 1);
    let mut before = engine.counters().collisions;
    for &until in edges.iter().chain(std::iter::once(&t_max)) {
        let start = (clock.seconds)();
        engine
            .advance(until)
            .map_err(|source| ThroughputError::Engine {
                engine: engine.name(),
                source,
            })?;
        let seconds = (clock.seconds)() - start;
        let now = engine.counters().collisions;
        phases.push((now - before, seconds));
        before = now;
    }
    Ok(Timed {
        counters: engine.counters(),
        events: engine.events(),
        seconds: phases.iter().map(|p| p.1).sum(),
        state_bytes: engine.state_bytes(),
        phases,
    })
}

/// Builds engine `kind` on `ring` for `law`, as a study would, and times one run to
/// `t_max`.
fn run_kind(
    kind: EngineKind,
    ring: Ring,
    law: &Law,
    (t_max, edges): (f64, &[f64]),
    clock: Clock,
) -> Result<Timed, ThroughputError> {
    struct Time<'a> {
        t_max: f64,
        edges: &'a [f64],
        clock: Clock,
    }
    impl EngineVisitor for Time<'_> {
        type Output = Result<Timed, ThroughputError>;
        fn visit<E: Engine + Send + 'static>(self, engine: E) -> Self::Output {
            time_one(engine, self.t_max, self.edges, self.clock)
        }
    }
    kind.build_for(
        ring,
        law,
        Time {
            t_max,
            edges,
            clock,
        },
    )
    .map_err(|e| match e {
        BuildError::Unsupported { .. } if kind == EngineKind::Soft => {
            ThroughputError::NotEventDriven
        }
        e => ThroughputError::Build(e),
    })?
}

/// One engine timed on one run, for engines compared by simulated time rather than
/// collisions (the soft engine integrates in time steps; its collisions are contacts).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Timing {
    /// The engine's name.
    pub engine: &'static str,
    /// The law it ran.
    pub law: String,
    /// Particles.
    pub n: usize,
    /// The run went from its start to this time.
    pub t_max: f64,
    /// Seconds of each repeat (by the clock given).
    pub seconds: Vec<f64>,
    /// Collisions counted.
    pub collisions: u64,
    /// Events processed: collisions for the event-driven engines, time steps for the
    /// soft engine.
    pub events: u64,
    /// Whether every repeat's duration is resolved by the clock ([`Clock::resolves`]);
    /// without it the rates below are `None`.
    pub resolved: bool,
    /// Median of `t_max / seconds`: simulated time per second.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub time_per_second: Option<f64>,
    /// Median of `events / seconds` (for the soft engine, times `n`: particle-steps per
    /// second).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub events_per_second: Option<f64>,
    /// Bytes of engine state after the run.
    pub state_bytes: usize,
}

/// The median over `seconds` of `amount / seconds`, if the clock resolves every one of
/// them (a run shorter than the clock's resolution has no rate).
fn median_rate(amount: f64, seconds: &[f64], clock: &Clock) -> Option<f64> {
    seconds.iter().all(|&s| clock.resolves(s)).then(|| {
        let rates: Vec<f64> = seconds.iter().map(|&s| amount / s).collect();
        median(&rates)
    })
}

/// Times `make()` advanced to `t_max`, `repeats` times (each repeat builds a fresh
/// engine; building is not timed).
pub fn time_engine<E: Engine>(
    make: impl Fn() -> E,
    law: String,
    t_max: f64,
    repeats: usize,
    clock: Clock,
) -> Result<Timing, ThroughputError> {
    if repeats == 0 {
        return Err(ThroughputError::Empty);
    }
    let mut seconds = Vec::new();
    let mut last = None;
    for _ in 0..repeats {
        let e = make();
        let n = e.snapshot().len();
        let t = time_one(e, t_max, &[], clock)?;
        seconds.push(t.seconds);
        last = Some((t, n));
    }
    let (t, n) = last.ok_or(ThroughputError::Empty)?;
    let e = make();
    Ok(Timing {
        engine: e.name(),
        law,
        n,
        t_max,
        resolved: seconds.iter().all(|&s| clock.resolves(s)),
        time_per_second: median_rate(t_max, &seconds, &clock),
        events_per_second: median_rate(t.events as f64, &seconds, &clock),
        seconds,
        collisions: t.counters.collisions,
        events: t.events,
        state_bytes: t.state_bytes,
    })
}

/// Median of a non-empty slice (mean of the two middle values for even length).
#[must_use]
pub fn median(values: &[f64]) -> f64 {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n == 0 {
        f64::NAN
    } else if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// Times each engine of `engines` on `workload`, `repeats` times, interleaved (see the
/// module docs), by the wall clock. The first engine is the baseline of
/// [`EngineRun::ratio`]; [`EngineRun::ratios`] has the ratio to each.
pub fn compare(
    workload: &Workload,
    engines: &[EngineKind],
    repeats: usize,
) -> Result<Comparison, ThroughputError> {
    compare_with(workload, engines, repeats, Clock::wall())
}

/// [`compare`] with a caller-chosen [`Clock`].
pub fn compare_with(
    workload: &Workload,
    engines: &[EngineKind],
    repeats: usize,
    clock: Clock,
) -> Result<Comparison, ThroughputError> {
    compare_phased(workload, engines, repeats, clock, &[])
}

/// [`compare_with`], each run also split at the times `phases` (finite, positive,
/// increasing; those at or after the workload's `t_max` are left out): every
/// [`EngineRun::phases`] has the seconds and collisions of `0..phases[0]`,
/// `phases[0]..phases[1]`, ..., `..t_max`.
pub fn compare_phased(
    workload: &Workload,
    engines: &[EngineKind],
    repeats: usize,
    clock: Clock,
    phases: &[f64],
) -> Result<Comparison, ThroughputError> {
    if engines.is_empty() || repeats == 0 {
        return Err(ThroughputError::Empty);
    }
    let mut last = 0.0;
    for &t in phases {
        if !(t.is_finite() && t > last) {
            return Err(ThroughputError::Phases(t));
        }
        last = t;
    }
    let edges: Vec<f64> = phases
        .iter()
        .copied()
        .filter(|&t| t < workload.t_max)
        .collect();
    let ring = workload.ring()?;
    let mut timed: Vec<Vec<Timed>> = engines.iter().map(|_| Vec::new()).collect();
    for _ in 0..repeats {
        for (e, &kind) in engines.iter().enumerate() {
            timed[e].push(run_kind(
                kind,
                ring.clone(),
                &workload.law,
                (workload.t_max, &edges),
                clock,
            )?);
        }
    }
    let runs = engines
        .iter()
        .zip(&timed)
        .map(|(&kind, runs)| {
            engine_run(
                kind,
                runs,
                (engines, &timed),
                &clock,
                &edges,
                workload.t_max,
            )
        })
        .collect();
    Ok(Comparison {
        workload: *workload,
        repeats,
        clock: clock.name,
        clock_resolution: clock.resolution,
        runs,
    })
}

/// One engine's [`EngineRun`] from its timed repeats `runs`, with its ratios to every
/// engine of the comparison (`all`: the engines and their repeats).
fn engine_run(
    kind: EngineKind,
    runs: &[Timed],
    (engines, all): (&[EngineKind], &[Vec<Timed>]),
    clock: &Clock,
    edges: &[f64],
    t_max: f64,
) -> EngineRun {
    let resolved = |runs: &[Timed]| runs.iter().all(|t| clock.resolves(t.seconds));
    // a run shorter than the clock's resolution has no rate: None, not NaN or inf
    let rate = |t: &Timed| t.counters.collisions as f64 / t.seconds;
    let ratios: Vec<Ratio> = engines
        .iter()
        .zip(all)
        .map(|(&to, base)| Ratio {
            to,
            ratio: (resolved(runs) && resolved(base)).then(|| {
                let within: Vec<f64> = runs
                    .iter()
                    .zip(base)
                    .map(|(t, b)| rate(t) / rate(b))
                    .collect();
                median(&within)
            }),
        })
        .collect();
    let seconds: Vec<f64> = runs.iter().map(|t| t.seconds).collect();
    EngineRun {
        engine: kind,
        counters: runs[0].counters,
        events: runs[0].events,
        resolved: resolved(runs),
        collisions_per_second: median_rate(runs[0].counters.collisions as f64, &seconds, clock),
        seconds,
        ratio: ratios[0].ratio,
        ratios,
        state_bytes: runs[0].state_bytes,
        phases: phases_of(runs, edges, t_max, clock),
    }
}

/// The phases of an engine's repeats (`edges` inside `0..t_max`).
fn phases_of(runs: &[Timed], edges: &[f64], t_max: f64, clock: &Clock) -> Vec<Phase> {
    let bounds: Vec<f64> = std::iter::once(0.0)
        .chain(edges.iter().copied())
        .chain(std::iter::once(t_max))
        .collect();
    bounds
        .windows(2)
        .enumerate()
        .map(|(k, w)| {
            let collisions = runs[0].phases[k].0;
            let seconds: Vec<f64> = runs.iter().map(|t| t.phases[k].1).collect();
            Phase {
                from: w[0],
                to: w[1],
                collisions,
                resolved: collisions > 0 && seconds.iter().all(|&s| clock.resolves(s)),
                seconds,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn median_of_odd_and_even() {
        assert_eq!(median(&[3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(&[4.0, 1.0, 2.0, 3.0]), 2.5);
        assert!(median(&[]).is_nan());
    }

    #[test]
    fn empty_comparison_is_an_error() {
        let w = Workload::paper(0.004, 1.0);
        assert_eq!(compare(&w, &[], 3), Err(ThroughputError::Empty));
        assert_eq!(
            compare(&w, &[EngineKind::Fast], 0),
            Err(ThroughputError::Empty)
        );
    }

    #[test]
    fn phases_split_the_run() {
        let mut w = Workload::paper(0.01, 8.0);
        w.initial.n = 300;
        let engines = [EngineKind::Fast, EngineKind::Ghost];
        let c = compare_phased(&w, &engines, 2, Clock::wall(), &[2.0, 4.0, 8.0, 16.0]).unwrap();
        for r in &c.runs {
            let bounds: Vec<(f64, f64)> = r.phases.iter().map(|p| (p.from, p.to)).collect();
            assert_eq!(bounds, vec![(0.0, 2.0), (2.0, 4.0), (4.0, 8.0)]);
            let sum: u64 = r.phases.iter().map(|p| p.collisions).sum();
            assert_eq!(sum, r.counters.collisions);
            assert!(
                r.phases
                    .iter()
                    .all(|p| p.collisions > 0 && p.seconds.len() == 2)
            );
            for k in 0..2 {
                let total: f64 = r.phases.iter().map(|p| p.seconds[k]).sum();
                assert!((total - r.seconds[k]).abs() <= 1e-9 * r.seconds[k].max(1.0));
            }
        }
        // the same dynamics: the same collisions in each phase, to the ghost engine's
        // rounding
        for (f, g) in c.runs[0].phases.iter().zip(&c.runs[1].phases) {
            let (a, b) = (f.collisions as f64, g.collisions as f64);
            assert!((a - b).abs() <= 0.01 * a, "{a} {b}");
            // a ratio exists exactly when both phases are resolved by the clock
            assert_eq!(f.speedup_over(f).is_some(), f.resolved);
            assert_eq!(g.speedup_over(f).is_some(), f.resolved && g.resolved);
            if let Some(x) = f.speedup_over(f) {
                assert_eq!(x, 1.0);
            }
            if let (Some(x), Some(ns)) = (g.speedup_over(f), g.ns_per_collision()) {
                assert!(x > 0.0 && x.is_finite() && ns > 0.0 && ns.is_finite());
            }
        }
        let whole = compare_with(&w, &engines, 1, Clock::wall()).unwrap();
        assert_eq!(whole.runs[0].phases.len(), 1);
        assert_eq!(
            whole.runs[0].phases[0].collisions,
            whole.runs[0].counters.collisions
        );
        for bad in [[2.0, 2.0], [0.0, 1.0], [1.0, f64::NAN]] {
            assert!(matches!(
                compare_phased(&w, &engines, 1, Clock::wall(), &bad),
                Err(ThroughputError::Phases(_))
            ));
        }
    }

    #[test]
    fn baseline_ratio_is_one_and_counts_agree() {
        let mut w = Workload::paper(0.01, 8.0);
        w.initial.n = 300;
        let c = compare(
            &w,
            &[EngineKind::Fast, EngineKind::Reference, EngineKind::Heap],
            2,
        )
        .unwrap();
        if c.runs.iter().all(|r| r.resolved) {
            assert_eq!(c.runs[0].ratio, Some(1.0));
            assert_eq!(c.runs[2].ratio_to(EngineKind::Heap), Some(1.0));
            assert_eq!(c.runs[1].ratio_to(EngineKind::Fast), c.runs[1].ratio);
        }
        assert_eq!(c.runs[1].ratio_to(EngineKind::Ghost), None);
        assert_eq!(c.runs[0].counters, c.runs[1].counters);
        assert_eq!(c.runs[0].counters, c.runs[2].counters);
        assert_eq!(c.runs[0].events, c.runs[0].counters.collisions);
        assert_eq!(c.runs[1].seconds.len(), 2);
        assert!(c.runs.iter().all(|r| r.state_bytes > 300 * 24));
    }

    thread_local! {
        static TICKS: std::cell::Cell<f64> = const { std::cell::Cell::new(0.0) };
    }

    /// A clock of this thread that advances one second each time it is read.
    fn ticking() -> Clock {
        fn seconds() -> f64 {
            TICKS.with(|t| {
                t.set(t.get() + 1.0);
                t.get()
            })
        }
        Clock {
            name: "ticking",
            seconds,
            resolution: 1e-3,
        }
    }

    /// A clock that never advances: every duration is below its resolution.
    fn stopped() -> Clock {
        Clock {
            name: "stopped",
            seconds: || 0.0,
            resolution: 1e-9,
        }
    }

    /// With a clock that resolves every duration, each phase takes exactly one second
    /// and every rate and ratio follows from the collision counts alone; with one that
    /// resolves none, every rate and ratio is absent (not NaN), in the JSON too.
    #[test]
    fn rates_exist_exactly_when_the_clock_resolves_them() {
        let mut w = Workload::paper(0.01, 4.0);
        w.initial.n = 200;
        let engines = [EngineKind::Fast, EngineKind::Ghost];
        let c = compare_phased(&w, &engines, 2, ticking(), &[2.0]).unwrap();
        assert_eq!(c.clock_resolution, 1e-3);
        for r in &c.runs {
            assert!(r.resolved && r.phases.iter().all(|p| p.resolved));
            assert_eq!(r.seconds, vec![2.0, 2.0]);
            assert_eq!(
                r.collisions_per_second,
                Some(r.counters.collisions as f64 / 2.0)
            );
            for p in &r.phases {
                assert_eq!(p.ns_per_collision(), Some(1e9 / p.collisions as f64));
            }
        }
        let (f, g) = (&c.runs[0], &c.runs[1]);
        let x = g.counters.collisions as f64 / f.counters.collisions as f64;
        assert_eq!(g.ratio, Some(x));
        assert_eq!(f.ratio, Some(1.0));
        let p = (&f.phases[1], &g.phases[1]);
        let per = (p.1.collisions as f64) / (p.0.collisions as f64);
        assert_eq!(p.1.speedup_over(p.0), Some(per));

        let c = compare_phased(&w, &engines, 2, stopped(), &[2.0]).unwrap();
        for r in &c.runs {
            assert!(!r.resolved && r.collisions_per_second.is_none() && r.ratio.is_none());
            assert!(r.ratios.iter().all(|x| x.ratio.is_none()));
            assert!(
                r.phases
                    .iter()
                    .all(|p| !p.resolved && p.ns_per_collision().is_none())
            );
            assert_eq!(r.phases[0].speedup_over(&r.phases[0]), None);
        }
        let json = serde_json::to_string(&c).unwrap();
        assert!(
            !json.contains("null") && !json.contains("collisions_per_second"),
            "{json}"
        );
        let t = time_engine(
            || {
                crate::engine::fast::FastEngine::new(
                    w.ring().unwrap(),
                    crate::restitution::Step {
                        r0: 0.1,
                        delta: 0.01,
                    },
                )
            },
            "step".into(),
            2.0,
            2,
            stopped(),
        )
        .unwrap();
        assert!(!t.resolved && t.time_per_second.is_none() && t.events_per_second.is_none());
    }

    /// A workload of any law a study can name is run as a study runs it: a smooth law
    /// by every event-driven engine alike, the sticky gas by its own engine whatever
    /// the kind; the soft contact law refused by the event-driven engines, and the
    /// soft engine refused on a step law.
    #[test]
    fn workloads_of_other_laws() {
        let mut w = Workload::paper(0.01, 4.0);
        w.initial.n = 200;
        w.law = Law::Smooth {
            r0: 0.5,
            delta: 0.05,
            chi: 2.0,
        };
        let c = compare(&w, &[EngineKind::Fast, EngineKind::Reference], 1).unwrap();
        assert_eq!(c.runs[0].counters, c.runs[1].counters);
        assert!(c.runs[0].counters.inelastic > 0);
        w.law = Law::Sticky;
        let c = compare(&w, &[EngineKind::Fast, EngineKind::Heap], 1).unwrap();
        assert_eq!(c.runs[0].counters, c.runs[1].counters);
        assert_eq!(c.runs[0].counters.elastic, 0);
        let soft = crate::engine::soft::SoftLaw::from_chi_delta(
            1.0,
            0.02,
            &crate::engine::soft::SoftSettings::default(),
        )
        .unwrap();
        w.law = Law::Soft(soft);
        assert!(matches!(
            compare(&w, &[EngineKind::Fast], 1),
            Err(ThroughputError::Build(BuildError::Unsupported {
                engine: "fast",
                ..
            }))
        ));
        w.law = Law::Step {
            r0: 0.1,
            delta: 0.01,
        };
        assert!(matches!(
            compare(&w, &[EngineKind::Soft], 1),
            Err(ThroughputError::NotEventDriven)
        ));
    }
}

//! The projection section of `granular bench`: what a study costs with each engine (by
//! default the paper preset; `--preset` or `--config` names another). The study's first
//! realization (its seed, realization 0) of each of its cases (one per law: the paper's
//! four deltas) is run from `t = 0` to the study's last time by every engine,
//! interleaved, timed by the measuring thread's CPU time; the study's projected
//! core-hours per engine are the sum over cases of the median seconds per realization
//! times the study's realizations per case. Dynamics only (observation adds 0.3 %, see
//! `docs/performance.md`), and one realization per case, not a sample of them.
//!
//! Each run is also split into phases (by default at t = 2048 and 8192: the late-time
//! window `2048..8192` is one of the ghost engine's targets), and every phase's cost
//! per collision is reported beside the baseline's, per case and summed over them.
//!
//! A study of the soft law is priced with the soft engine (the only one that runs it);
//! its "collisions" are the contacts it counts, and its time goes into time steps, not
//! collisions.

use crate::failure::input;
use granular_api::study::StudySource;
use granular_core::engine::EngineKind;
use granular_core::engine::throughput::{
    Clock, Comparison, EngineRun, Phase, Workload, compare_phased, median,
};
use granular_core::restitution::Law;
use granular_ensemble::study::Study;
use serde::Serialize;

/// The engines a bare `--projection` compares, the baseline of the ratios first.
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
#[derive(Debug, Serialize)]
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
#[derive(Debug, Serialize)]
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
#[derive(Debug, Serialize)]
pub struct ProjectedCase {
    /// The case's name (its tables' directory in a run).
    pub name: String,
    /// Its law.
    pub law: Law,
}

/// The projection section.
#[derive(Debug, Serialize)]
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

/// The median over repeats of `base`'s time over `other`'s, taken within each repeat,
/// if the clock resolved both.
fn time_ratio(base: &EngineRun, other: &EngineRun) -> Option<f64> {
    (base.resolved && other.resolved).then(|| {
        let within: Vec<f64> = (base.seconds.iter().zip(&other.seconds))
            .map(|(b, o)| b / o)
            .collect();
        median(&within)
    })
}

/// `x` with `digits` decimals, or `<res` where the clock did not resolve it.
pub fn fixed(x: Option<f64>, digits: usize) -> String {
    x.map_or_else(|| "<res".to_string(), |v| format!("{v:.digits$}"))
}

/// The study a projection prices: the one named, else [`DEFAULT_STUDY`]; loaded and
/// checked (called before anything is measured).
pub fn study(source: Option<StudySource>) -> anyhow::Result<(Study, String)> {
    let source = source.unwrap_or_else(|| StudySource::Preset(DEFAULT_STUDY.into()));
    let origin = source.origin();
    Ok((source.load()?, origin))
}

/// The engines a projection of `study` runs: `given`, else [`DEFAULT_ENGINES`] and the
/// study's own engine if it is another (the soft engine alone for a study of the soft
/// law, the study's engine alone for the sticky gas, which every kind runs with its
/// aggregation engine). An engine that cannot run a case's law is refused: the soft
/// engine runs only the soft law, and only it does (called before anything is
/// measured).
pub fn engines(
    (study, origin): &(Study, String),
    given: &[EngineKind],
) -> anyhow::Result<Vec<EngineKind>> {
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

/// Whether `study` is of the sticky gas, which [`EngineKind::build_for`] runs with its
/// aggregation engine whatever the kind.
fn sticky_gas(study: &Study) -> bool {
    study.cases.iter().all(|c| c.law == Law::Sticky)
}

/// Refuses phase times that are not finite or below 1 (the first phase, from 0, would
/// be too short to hold collisions at every delta); called before anything is measured.
pub fn check_phases(phases: &[f64]) -> anyhow::Result<()> {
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

/// One case's phases of one engine, as a line indented by `width`: nanoseconds per
/// collision and the speed-up per collision over the baseline's same phase.
fn phase_line(phases: &[Phase], base: &[Phase], width: usize) -> String {
    let parts: Vec<String> = phases
        .iter()
        .zip(base)
        .map(|(p, b)| {
            format!(
                "{}..{} {} ns/collision {}x",
                p.from,
                p.to,
                fixed(p.ns_per_collision(), 1),
                fixed(p.speedup_over(b), 2)
            )
        })
        .collect();
    format!("{:>w$} phases: {}", "", parts.join(" | "), w = width + 11)
}

/// For each repeat, engine 0's time over engine `e`'s, each summed over the
/// comparisons (the cases); `seconds(run, repeat)` reads a run's time.
fn speedups_by_repeat(
    comparisons: &[Comparison],
    e: usize,
    seconds: impl Fn(&EngineRun, usize) -> f64,
) -> Vec<f64> {
    let repeats = comparisons.first().map_or(0, |c| c.repeats);
    let sum =
        |e: usize, r: usize| -> f64 { comparisons.iter().map(|c| seconds(&c.runs[e], r)).sum() };
    (0..repeats).map(|r| sum(0, r) / sum(e, r)).collect()
}

/// The range of `values` as text, `" (repeats a-b)"`, or nothing for fewer than two.
fn spread(values: &[f64]) -> String {
    if values.len() < 2 {
        return String::new();
    }
    let lo = values.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    format!(" (repeats {lo:.2}-{hi:.2}x)")
}

/// Core-hours as text: whole hours from 10 on, two significant digits below.
fn hours(h: f64) -> String {
    if h >= 10.0 {
        format!("{h:.0}")
    } else {
        let digits = if h > 0.0 {
            (1.0 - h.log10().floor()).max(0.0) as usize
        } else {
            0
        };
        format!("{h:.digits$}")
    }
}

/// Engine `e`'s phases summed over the cases of `comparisons`, against engine 0's.
fn phase_costs(comparisons: &[Comparison], e: usize) -> Vec<PhaseCost> {
    let sum = |e: usize, k: usize| -> (u64, f64) {
        comparisons.iter().fold((0, 0.0), |(c, s), cmp| {
            let p = &cmp.runs[e].phases[k];
            (c + p.collisions, s + median(&p.seconds))
        })
    };
    let resolved = |k: usize| {
        (comparisons.iter()).all(|c| c.runs[e].phases[k].resolved && c.runs[0].phases[k].resolved)
    };
    let Some(first) = comparisons.first() else {
        return Vec::new();
    };
    first.runs[e]
        .phases
        .iter()
        .enumerate()
        .map(|(k, p)| {
            let (collisions, seconds) = sum(e, k);
            let (bc, bs) = sum(0, k);
            let resolved = resolved(k);
            let ns = 1e9 * seconds / collisions as f64;
            let speedup_by_repeat = if resolved {
                speedups_by_repeat(comparisons, e, |run, r| run.phases[k].seconds[r])
                    .iter()
                    .map(|x| x * collisions as f64 / bc as f64)
                    .collect()
            } else {
                Vec::new()
            };
            PhaseCost {
                from: p.from,
                to: p.to,
                collisions,
                seconds,
                resolved,
                ns_per_collision: resolved.then_some(ns),
                speedup: resolved.then(|| (1e9 * bs / bc as f64) / ns),
                speedup_by_repeat,
            }
        })
        .collect()
}

/// Each engine's cost of the study from the cases' comparisons (engine 0 the
/// baseline), for `realizations` per case.
fn engine_costs(
    comparisons: &[Comparison],
    engines: &[EngineKind],
    realizations: u64,
) -> Vec<EngineCost> {
    let total = |e: usize| -> f64 { comparisons.iter().map(|c| median(&c.runs[e].seconds)).sum() };
    let base = total(0);
    engines
        .iter()
        .enumerate()
        .map(|(e, &engine)| {
            let seconds: Vec<f64> = comparisons
                .iter()
                .map(|c| median(&c.runs[e].seconds))
                .collect();
            let all = total(e);
            let resolved = (comparisons.iter()).all(|c| c.runs[e].resolved && c.runs[0].resolved);
            EngineCost {
                engine,
                seconds,
                seconds_all_cases: all,
                resolved,
                speedup: resolved.then(|| base / all),
                speedup_by_repeat: if resolved {
                    speedups_by_repeat(comparisons, e, |run, r| run.seconds[r])
                } else {
                    Vec::new()
                },
                state_bytes: comparisons.iter().map(|c| c.runs[e].state_bytes).collect(),
                core_hours: all * realizations as f64 / 3600.0,
                phases: phase_costs(comparisons, e),
            }
        })
        .collect()
}

/// The summary lines: each engine's projected study (named `what`; `own`, the study's
/// engine if it has one, marked), then (with `phased`) each phase over all cases,
/// against `baseline`.
fn summary(
    costs: &[EngineCost],
    (what, baseline, own): (&str, EngineKind, Option<EngineKind>),
    phased: bool,
    say: &dyn Fn(String),
) {
    for c in costs {
        say(format!(
            "projected {what}, {}{}: {:.1} CPU s per realization of all cases, {}x {}{}, {} core-hours",
            c.engine.name(),
            if Some(c.engine) == own {
                " (the study's engine)"
            } else {
                ""
            },
            c.seconds_all_cases,
            fixed(c.speedup, 2),
            baseline.name(),
            spread(&c.speedup_by_repeat),
            hours(c.core_hours)
        ));
    }
    if !phased {
        return;
    }
    for c in costs {
        for p in &c.phases {
            say(format!(
                "phase {}..{}, all cases, {}: {} ns per collision, {}x {} per collision{}",
                p.from,
                p.to,
                c.engine.name(),
                fixed(p.ns_per_collision, 1),
                fixed(p.speedup, 2),
                baseline.name(),
                spread(&p.speedup_by_repeat)
            ));
        }
    }
}

/// Measures the cost of `study` (loaded from `origin`) with `engines` (the first is
/// the ratios' baseline), each realization run to `t_max` (default: the study's last
/// time) and split at `phases`, `repeats` interleaved repeats. `say` gets each line of
/// the table as it is measured.
pub fn measure(
    (study, origin): &(Study, String),
    engines: &[EngineKind],
    (t_max, phases): (Option<f64>, &[f64]),
    repeats: usize,
    clock: Clock,
    say: &dyn Fn(String),
) -> anyhow::Result<Projection> {
    let realizations = study.realizations();
    let t_max = t_max.unwrap_or(study.schedule.t_max());
    check_phases(phases)?;
    let phases = phase_edges(phases, t_max);
    let what = if *origin == format!("preset {}", study.name()) {
        origin.clone()
    } else {
        format!("study {} ({origin})", study.name())
    };
    say(format!(
        "## projection: {what}, {} cases x {realizations} realizations, t = 0..{t_max}, \
         N = {}, one realization per case, {} clock",
        study.cases.len(),
        study.init.n,
        clock.name
    ));
    if engines.contains(&EngineKind::Soft) {
        say("(the soft engine's collisions are the contacts it counts; it steps in time)".into());
    }
    if sticky_gas(study) {
        say("(the sticky gas runs its aggregation engine whatever the engine named)".into());
    }
    let width = study
        .cases
        .iter()
        .map(|c| c.name.len())
        .max()
        .unwrap_or(0)
        .max(4);
    say(format!(
        "{:>width$} {:>10} {:>14} {:>10} {:>10} {:>10} {:>12}",
        "case", "engine", "collisions", "CPU s", "M/s", "x first", "state bytes"
    ));
    let mut comparisons = Vec::new();
    for case in &study.cases {
        let workload = Workload {
            initial: study.init,
            seed: study.seed(),
            realization: 0,
            law: case.law,
            t_max,
        };
        let c = compare_phased(&workload, engines, repeats, clock, &phases)?;
        for r in &c.runs {
            say(format!(
                "{:>width$} {:>10} {:>14} {:>10.2} {:>10} {:>9}x {:>12}",
                case.name,
                r.engine.name(),
                r.counters.collisions,
                median(&r.seconds),
                fixed(r.collisions_per_second.map(|x| x / 1e6), 2),
                fixed(time_ratio(&c.runs[0], r), 2),
                r.state_bytes
            ));
            if r.phases.len() > 1 {
                say(phase_line(&r.phases, &c.runs[0].phases, width));
            }
        }
        comparisons.push(c);
    }
    let costs = engine_costs(&comparisons, engines, realizations);
    // the sticky gas has no engine of its own to mark: every kind runs it alike
    let own = (!sticky_gas(study)).then_some(study.engine);
    summary(&costs, (&what, engines[0], own), !phases.is_empty(), say);
    Ok(Projection {
        study: study.name().to_string(),
        source: origin.clone(),
        cases: study
            .cases
            .iter()
            .map(|c| ProjectedCase {
                name: c.name.clone(),
                law: c.law,
            })
            .collect(),
        realizations,
        t_max,
        phases,
        comparisons,
        engines: costs,
    })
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
        let mut paper = load("paper");
        assert_eq!(engines(&paper, &[]).unwrap(), DEFAULT_ENGINES);
        // a study's own engine outside the defaults is priced beside them
        paper.0.engine = EngineKind::Reference;
        let all = engines(&paper, &[]).unwrap();
        assert_eq!(all[..DEFAULT_ENGINES.len()], *DEFAULT_ENGINES);
        assert_eq!(all[DEFAULT_ENGINES.len()..], [EngineKind::Reference]);
        assert!(engines(&paper, &[EngineKind::Soft]).is_err());
        // the sticky gas: one run of the study's engine (every kind runs it alike)
        for case in &mut paper.0.cases {
            case.law = Law::Sticky;
        }
        assert_eq!(engines(&paper, &[]).unwrap(), [EngineKind::Reference]);
        let chi = load("chi");
        assert_eq!(engines(&chi, &[]).unwrap(), [EngineKind::Soft]);
        assert!(engines(&chi, &[EngineKind::Soft, EngineKind::Fast]).is_err());
    }

    #[test]
    fn hours_keep_two_digits() {
        assert_eq!(hours(845.4), "845");
        assert_eq!(hours(12.6), "13");
        assert_eq!(hours(9.87), "9.9");
        assert_eq!(hours(0.166), "0.17");
        assert_eq!(hours(0.0123), "0.012");
        assert_eq!(hours(0.0), "0");
    }

    #[test]
    fn spread_of_repeats() {
        assert_eq!(spread(&[1.5]), "");
        assert_eq!(spread(&[1.5, 1.25, 1.75]), " (repeats 1.25-1.75x)");
    }
}

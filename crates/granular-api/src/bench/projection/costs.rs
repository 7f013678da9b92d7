//! A study's cost per engine from the measured cases: the median seconds of one
//! realization per case summed over the cases, times the realizations, and the same
//! per phase and per collision; every speed-up against the first engine, taken within
//! each repeat as well as of the medians, and only where the clock resolved both.

use super::{EngineCost, PhaseCost};
use granular_core::engine::EngineKind;
use granular_core::engine::throughput::{Comparison, EngineRun, median};

/// The median over repeats of `base`'s time over `other`'s, taken within each repeat,
/// if the clock resolved both.
pub fn time_ratio(base: &EngineRun, other: &EngineRun) -> Option<f64> {
    (base.resolved && other.resolved).then(|| {
        let within: Vec<f64> = (base.seconds.iter().zip(&other.seconds))
            .map(|(b, o)| b / o)
            .collect();
        median(&within)
    })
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
pub fn engine_costs(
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

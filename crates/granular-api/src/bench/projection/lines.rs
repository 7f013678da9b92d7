//! The projection's table as text: one line per case and engine as it is measured, its
//! phases, and the summary of the study's cost per engine and per phase.

use super::EngineCost;
use crate::bench::text::{fixed, hours, spread};
use granular_core::engine::EngineKind;
use granular_core::engine::throughput::{Comparison, EngineRun, Phase, median};

/// The line of engine run `r` of case `case` (the baseline `base`), the case names
/// right-aligned to `width`.
pub fn run_line(case: &str, r: &EngineRun, base: &EngineRun, width: usize) -> String {
    format!(
        "{:>width$} {:>10} {:>14} {:>10.2} {:>10} {:>9}x {:>12}",
        case,
        r.engine.name(),
        r.counters.collisions,
        median(&r.seconds),
        fixed(r.collisions_per_second.map(|x| x / 1e6), 2),
        fixed(super::costs::time_ratio(base, r), 2),
        r.state_bytes
    )
}

/// The lines of one case's comparison: each engine, and its phases if it has more
/// than one.
pub fn case_lines(case: &str, c: &Comparison, width: usize) -> Vec<String> {
    let mut lines = Vec::new();
    for r in &c.runs {
        lines.push(run_line(case, r, &c.runs[0], width));
        if r.phases.len() > 1 {
            lines.push(phase_line(&r.phases, &c.runs[0].phases, width));
        }
    }
    lines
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

/// The summary lines: each engine's projected study (named `what`; `own`, the study's
/// engine if it has one, marked), then (with `phased`) each phase over all cases,
/// against `baseline`.
pub fn summary(
    costs: &[EngineCost],
    (what, baseline, own): (&str, EngineKind, Option<EngineKind>),
    phased: bool,
) -> Vec<String> {
    let mut lines = Vec::new();
    for c in costs {
        lines.push(format!(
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
        return lines;
    }
    for c in costs {
        for p in &c.phases {
            lines.push(format!(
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
    lines
}

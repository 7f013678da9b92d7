//! The bench's first two tables: the engines side by side, and the soft contacts
//! beside the fast engine.
//!
//! The straightforward heap engine is the yardstick (what anyone would write); the
//! fast and the ghost engine run the same realization of the paper's system at two
//! deltas, interleaved repeat by repeat, and each is reported in collisions per second
//! and as a multiple of the heap engine's and the fast engine's speed. The soft engine
//! steps in time, so its rows compare simulated time per second instead.

use super::text::fixed;
use super::{Say, check_cancel, measurement};
use crate::error::{Error, input};
use granular_core::engine::EngineKind;
use granular_core::engine::fast::FastEngine;
use granular_core::engine::soft::{SoftEngine, SoftLaw, SoftSettings, two_body};
use granular_core::engine::throughput::{
    Clock, Comparison, EngineRun, Timing, Workload, compare_with, time_engine,
};
use granular_core::restitution::Step;
use std::sync::atomic::AtomicBool;

/// The deltas of the engine table.
pub const DELTAS: [f64; 2] = [0.004, 0.001];

/// The engines of the engine table, the baseline first.
pub const ENGINES: [EngineKind; 3] = [EngineKind::Heap, EngineKind::Fast, EngineKind::Ghost];

/// The engine table: heap, fast and ghost engine at [`DELTAS`], each to `t_max`; `say`
/// gets its lines as they are measured.
pub fn engine_table(
    t_max: f64,
    repeats: usize,
    clock: Clock,
    (cancel, say): (&AtomicBool, Say<'_>),
) -> Result<Vec<Comparison>, Error> {
    say("## engines (single thread, same realization, interleaved)");
    say(&format!(
        "{:>8} {:>12} {:>10} {:>10} {:>8} {:>10} {:>8} {:>8} {:>12} {:>12}",
        "delta",
        "collisions",
        "heap M/s",
        "fast M/s",
        "x heap",
        "ghost M/s",
        "x heap",
        "x fast",
        "ghost events",
        "fast bytes"
    ));
    let mut engines = Vec::new();
    for delta in DELTAS {
        check_cancel(cancel)?;
        let c = compare_with(&Workload::paper(delta, t_max), &ENGINES, repeats, clock)
            .map_err(measurement)?;
        say(&engine_row(delta, &c));
        engines.push(c);
    }
    say(
        "(x heap: speed as a multiple of the straightforward heap engine's; x fast: of the fast engine's; \
         <res: a run shorter than 100 ticks of the clock, no rate)",
    );
    Ok(engines)
}

/// One line of the engine table: a comparison of [`ENGINES`] at `delta`.
fn engine_row(delta: f64, c: &Comparison) -> String {
    let (h, f, g) = (&c.runs[0], &c.runs[1], &c.runs[2]);
    let x = |r: &EngineRun, to| fixed(r.ratio_to(to), 2);
    let m = |r: &EngineRun| fixed(r.collisions_per_second.map(|x| x / 1e6), 2);
    format!(
        "{:>8} {:>12} {:>10} {:>10} {:>7}x {:>10} {:>7}x {:>7}x {:>12} {:>12}",
        delta,
        f.counters.collisions,
        m(h),
        m(f),
        x(f, EngineKind::Heap),
        m(g),
        x(g, EngineKind::Heap),
        x(g, EngineKind::Fast),
        g.events,
        f.state_bytes
    )
}

/// The soft engine beside the fast one, by simulated time per second, on the paper's
/// `N` and realization: soft contacts at `chi = 1/5` and `chi = 1` (`delta = 0.02`,
/// default settings), the fast engine with the tabulated two-body curve of the
/// `chi = 1` contact (the same `r(v)`), and the fast engine with the paper's step law.
fn soft_rows(
    t_max: f64,
    repeats: usize,
    clock: Clock,
    cancel: &AtomicBool,
) -> Result<Vec<Timing>, Error> {
    let w = Workload::paper(0.004, t_max);
    let ring = w.ring().map_err(|e| input(e.to_string()))?;
    let delta = 0.02;
    let soft = |chi: f64| {
        SoftLaw::from_chi_delta(chi, delta, &SoftSettings::default())
            .map_err(|e| input(e.to_string()))
    };
    let mut rows = Vec::new();
    for chi in [0.2, 1.0] {
        check_cancel(cancel)?;
        let law = soft(chi)?;
        let ring = ring.clone();
        rows.push(
            time_engine(
                move || SoftEngine::new(ring.clone(), law).expect("a validated law"),
                format!("soft chi={chi} delta={delta}"),
                t_max,
                repeats,
                clock,
            )
            .map_err(measurement)?,
        );
    }
    check_cancel(cancel)?;
    let table = two_body::tabulate(&soft(1.0)?, 48).map_err(|e| input(e.to_string()))?;
    let r = ring.clone();
    rows.push(
        time_engine(
            move || FastEngine::new(r.clone(), table),
            format!("tabulated (soft chi=1 delta={delta})"),
            t_max,
            repeats,
            clock,
        )
        .map_err(measurement)?,
    );
    check_cancel(cancel)?;
    let step = Step {
        r0: 0.1,
        delta: 0.004,
    };
    rows.push(
        time_engine(
            move || FastEngine::new(ring.clone(), step),
            "step r0=0.1 delta=0.004".into(),
            t_max,
            repeats,
            clock,
        )
        .map_err(measurement)?,
    );
    Ok(rows)
}

/// The soft-contact rows beside the fast engine, to `t = 2` (`quick`) or 16; `say`
/// gets the table's lines.
pub fn soft_table(
    quick: bool,
    repeats: usize,
    clock: Clock,
    (cancel, say): (&AtomicBool, Say<'_>),
) -> Result<Vec<Timing>, Error> {
    let soft_t = if quick { 2.0 } else { 16.0 };
    say(&format!(
        "## soft contacts beside the fast engine (N = 20000, t = 0..{soft_t}, single thread, {} clock)",
        clock.name
    ));
    say(&format!(
        "{:<36} {:>8} {:>12} {:>12} {:>16} {:>14}",
        "engine, law", "engine", "collisions", "events", "particle-steps/s", "time units/s"
    ));
    let soft = soft_rows(soft_t, repeats, clock, cancel)?;
    for t in &soft {
        let steps = if t.engine == "soft" {
            t.events_per_second
                .map_or_else(|| "<res".to_string(), |e| format!("{:.3e}", t.n as f64 * e))
        } else {
            "-".into()
        };
        say(&format!(
            "{:<36} {:>8} {:>12} {:>12} {:>16} {:>14}",
            t.law,
            t.engine,
            t.collisions,
            t.events,
            steps,
            fixed(t.time_per_second, 4)
        ));
    }
    Ok(soft)
}

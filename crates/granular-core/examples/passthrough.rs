//! How much could a "ghost" engine skip? Measurements behind the pass-through analysis of
//! `docs/performance.md`.
//!
//! With equal masses an elastic collision is a velocity swap, so the unlabeled
//! trajectories are those of ghosts that pass through each other when `g <= delta`. A
//! ghost engine could skip the mutual crossings of a set of ghosts only if it never
//! needed their order, i.e. if no two of them can ever collide inelastically: their
//! velocities must lie in a window of width `delta`. This program runs the paper's
//! system and, at a few times, cuts the ring into maximal runs of consecutive particles
//! whose velocities span at most `delta` ("elastic runs"), and reports how big they are
//! and which fraction of the collisions of the next time unit fall inside one run
//! (both particles in the same run: the only collisions such a scheme could skip, and
//! only while the run's membership does not change).
//!
//! ```text
//! cargo run --release -p granular-core --example passthrough -- [--delta D] [--n N]
//! ```

use granular_core::engine::{Collision, Engine, fast::FastEngine};
use granular_core::init::InitialState;
use granular_core::restitution::Step;
use std::process::ExitCode;

/// Run label of every particle: maximal runs of consecutive particles (in ring order,
/// not wrapping) whose velocities span at most `delta`, greedily from particle 0.
fn runs(u: &[f64], delta: f64) -> Vec<u32> {
    let mut label = vec![0u32; u.len()];
    let (mut lo, mut hi, mut id) = (f64::INFINITY, f64::NEG_INFINITY, 0u32);
    for (i, &v) in u.iter().enumerate() {
        let (nlo, nhi) = (lo.min(v), hi.max(v));
        if nhi - nlo > delta {
            id += 1;
            lo = v;
            hi = v;
        } else {
            lo = nlo;
            hi = nhi;
        }
        label[i] = id;
    }
    label
}

fn main() -> ExitCode {
    let mut delta = 0.004;
    let mut n = 20_000usize;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let parsed = match a.as_str() {
            "--delta" => args.next().and_then(|v| v.parse().ok()).map(|d| delta = d),
            "--n" => args.next().and_then(|v| v.parse().ok()).map(|v| n = v),
            _ => None,
        };
        if parsed.is_none() {
            eprintln!("usage: passthrough [--delta D] [--n N]");
            return ExitCode::from(2);
        }
    }
    let init = InitialState {
        n,
        ..InitialState::paper()
    };
    let ring = match init.sample(1, 0) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let mut engine = FastEngine::new(ring, Step { r0: 0.1, delta });
    println!("N = {n}, r0 = 0.1, delta = {delta}");
    println!(
        "{:>6} {:>8} {:>10} {:>13} {:>10} {:>14} {:>16}",
        "t", "runs", "mean size", "in size >= 8", "elastic %", "inside a run %", "inside size>=3 %"
    );
    for &t in &[16.0, 64.0, 256.0, 1024.0, 2048.0] {
        if let Err(e) = engine.advance(t) {
            eprintln!("error: {e}");
            return ExitCode::FAILURE;
        }
        let snap = engine.snapshot();
        let label = runs(&snap.u, delta);
        let count = label.last().map_or(0, |&l| l as usize + 1);
        let mut size = vec![0usize; count];
        for &l in &label {
            size[l as usize] += 1;
        }
        let big: usize = size.iter().filter(|&&s| s >= 8).sum();
        let mut log: Vec<Collision> = Vec::new();
        if let Err(e) = engine.advance_with(t + 1.0, &mut log) {
            eprintln!("error: {e}");
            return ExitCode::FAILURE;
        }
        let elastic = log.iter().filter(|c| c.r == 1.0).count();
        let same = |c: &&Collision| {
            let i = c.gap as usize;
            i + 1 < n && label[i] == label[i + 1]
        };
        let inside = log.iter().filter(same).count();
        let inside3 = log
            .iter()
            .filter(same)
            .filter(|c| size[label[c.gap as usize] as usize] >= 3)
            .count();
        let share = |k: usize| 100.0 * k as f64 / log.len().max(1) as f64;
        println!(
            "{:>6} {:>8} {:>10.2} {:>12.1}% {:>9.1}% {:>13.1}% {:>15.1}%",
            t,
            count,
            n as f64 / count as f64,
            100.0 * big as f64 / n as f64,
            share(elastic),
            share(inside),
            share(inside3)
        );
    }
    ExitCode::SUCCESS
}

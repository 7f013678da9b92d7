//! Late-time trains of the paper's realization, as the ghost engine would hold them.
//!
//! The paper's system (N = 20000, r0 = 0.1, seed 1, realization 0, the `ghost_late`
//! example's) is run with the fast engine to `t <= 2048` and, past that, with the ghost
//! engine built from the fast engine's state at 2048 (`GhostEngine::from_state`), through
//! the public API only. A state is the particles' lines `(x, u, t)` in ring order: the
//! fast engine's lazy clocks as they are, the ghost engine's snapshot stamped at its
//! time. It is written once under the target directory and read back afterwards (so
//! that the bench runs under callgrind without simulating). The ring is then cut into
//! trains greedily from particle 0, as `GhostEngine::from_state` does: maximal stretches
//! whose velocities span at most `delta`, keyed in label order.

use crate::bucket::Line;
use granular_core::engine::ghost::GhostEngine;
use granular_core::engine::{Engine, fast::FastEngine};
use granular_core::init::InitialState;
use granular_core::restitution::Step;
use granular_core::ring::Ring;

/// The particles' lines at one time, in ring order.
#[derive(Debug, Clone)]
pub struct State {
    pub time: f64,
    pub lines: Vec<(f64, f64, f64)>,
}

fn cache_path(t: f64, delta: f64) -> String {
    format!(
        "{}/ghost_bucket_{t}_{delta}.bin",
        env!("CARGO_TARGET_TMPDIR")
    )
}

fn read(path: &str, t: f64) -> Option<State> {
    let bytes = std::fs::read(path).ok()?;
    let v: Vec<f64> = bytes
        .chunks_exact(8)
        .map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes")))
        .collect();
    (v.first() == Some(&t)).then(|| State {
        time: t,
        lines: v[1..].chunks_exact(3).map(|c| (c[0], c[1], c[2])).collect(),
    })
}

fn write(path: &str, s: &State) {
    let mut out = vec![s.time];
    for &(x, u, t) in &s.lines {
        out.extend([x, u, t]);
    }
    let bytes: Vec<u8> = out.iter().flat_map(|x| x.to_le_bytes()).collect();
    if let Err(e) = std::fs::write(path, bytes) {
        eprintln!("could not cache the state in {path}: {e}");
    }
}

/// The states at `times` (ascending), from the cache or simulated (and cached).
pub fn states(times: &[f64], delta: f64) -> Vec<State> {
    let cached: Option<Vec<State>> = times
        .iter()
        .map(|&t| read(&cache_path(t, delta), t))
        .collect();
    if let Some(s) = cached {
        return s;
    }
    eprintln!(
        "simulating the paper's realization to t = {:?} (once)",
        times
    );
    let law = Step { r0: 0.1, delta };
    let ring = InitialState::paper()
        .sample(1, 0)
        .expect("the paper's state");
    let length = ring.length();
    let mut fast = FastEngine::new(ring, law);
    let mut ghost: Option<GhostEngine<Step>> = None;
    let mut out = Vec::new();
    for &t in times {
        let state = if t <= 2048.0 {
            fast.advance(t).expect("advance");
            let lines = fast.particles().iter().map(|p| (p.x, p.u, p.t)).collect();
            State { time: t, lines }
        } else {
            let g = ghost.get_or_insert_with(|| {
                fast.advance(2048.0).expect("advance");
                let ring = Ring::from_parts(length, fast.particles().to_vec());
                GhostEngine::from_state(ring, 2048.0, fast.counters(), law)
            });
            g.advance(t).expect("advance");
            let snap = g.snapshot();
            let lines = snap
                .x
                .iter()
                .zip(&snap.u)
                .map(|(&x, &u)| (x, u, t))
                .collect();
            State { time: t, lines }
        };
        write(&cache_path(t, delta), &state);
        out.push(state);
    }
    out
}

/// The state cut into trains (span of velocities at most `delta`), keyed in label order.
pub fn trains(state: &State, delta: f64) -> Vec<Vec<Line>> {
    let mut trains = Vec::new();
    let mut start = 0;
    let n = state.lines.len();
    while start < n {
        let (mut lo, mut hi) = (state.lines[start].1, state.lines[start].1);
        let mut end = start + 1;
        while end < n {
            let u = state.lines[end].1;
            if hi.max(u) - lo.min(u) > delta {
                break;
            }
            (lo, hi) = (lo.min(u), hi.max(u));
            end += 1;
        }
        let train = state.lines[start..end]
            .iter()
            .enumerate()
            .map(|(k, &(x, u, t))| Line {
                x,
                u,
                t,
                key: (1 << 20) + k as i64,
            })
            .collect();
        trains.push(train);
        start = end;
    }
    trains
}

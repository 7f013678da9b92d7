//! When the hybrid engine hands over, per paper delta:
//!
//! ```text
//! cargo run --release -p granular-core --example handoff -- [T_MAX] [DELTA...]
//! ```
//!
//! Runs the hybrid engine with its default rule on the paper's system (N = 20000,
//! r0 = 0.1, seed 1, realization 0) to `T_MAX` (default 1024) and prints, per delta, the
//! hand-off time, the collisions up to it and the mean elastic run length at powers of
//! two of `t` (from the fast engine's state, as the rule measures it).
use granular_core::engine::hybrid::{
    DEFAULT_INELASTIC_FRACTION, DEFAULT_MEAN_RUN, HybridEngine, mean_run,
};
use granular_core::engine::{Engine, fast::FastEngine};
use granular_core::init::InitialState;
use granular_core::restitution::{Restitution, Step};

fn main() {
    let mut args = std::env::args().skip(1);
    let t_max: f64 = args.next().and_then(|s| s.parse().ok()).unwrap_or(1024.0);
    let mut deltas: Vec<f64> = args.filter_map(|s| s.parse().ok()).collect();
    if deltas.is_empty() {
        deltas = vec![0.001, 0.002, 0.004, 0.008];
    }
    let ring = InitialState::paper().sample(1, 0).expect("ring");
    for delta in deltas {
        let law = Step { r0: 0.1, delta };
        let mut h = HybridEngine::new(ring.clone(), law);
        h.advance(t_max).expect("advance");
        let mut f = FastEngine::new(ring.clone(), law);
        let mut line = String::new();
        let mut t = 1.0;
        while t <= t_max {
            f.advance(t).expect("advance");
            let m = mean_run(f.particles().iter().map(|p| p.u), law.elastic_up_to());
            line.push_str(&format!(" t={t}:{m:.1}"));
            t *= 2.0;
        }
        println!(
            "delta {delta}: hand-off (inelastic fraction <= {DEFAULT_INELASTIC_FRACTION}, mean run >= {DEFAULT_MEAN_RUN}) at t = {:?}; mean run{line}",
            h.handed_at()
        );
    }
}

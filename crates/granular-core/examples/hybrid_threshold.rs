//! The hybrid engine's hand-off threshold against the whole-run cost:
//!
//! ```text
//! cargo run --release -p granular-core --example hybrid_threshold -- T_MAX DELTA REPEATS RULE...
//! ```
//!
//! On the paper's system (N = 20000, r0 = 0.1, seed 1, realization 0), runs the fast
//! engine and the hybrid engine with each hand-off rule from t = 0 to `T_MAX`,
//! interleaved repeat by repeat, timed by the measuring thread's CPU time, and prints
//! each one's median CPU seconds, its hand-off time and the median over repeats of the
//! fast engine's time over its own. A `RULE` below 1 is an inelastic fraction
//! (`Handoff::inelastic_fraction`, with the default mean-run floor); from 1 on, a mean
//! run length alone (`Handoff::mean_run`, any fraction).
use granular_core::engine::hybrid::{DEFAULT_MEAN_RUN, Handoff, HybridEngine};
use granular_core::engine::{Engine, fast::FastEngine};
use granular_core::init::InitialState;
use granular_core::restitution::Step;

/// CPU seconds of the calling thread (`/proc/thread-self/schedstat`).
fn cpu() -> f64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next()?.parse::<f64>().ok())
        .map_or(f64::NAN, |ns| ns * 1e-9)
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let args: Vec<f64> = std::env::args()
        .skip(1)
        .filter_map(|s| s.parse().ok())
        .collect();
    let (t_max, delta, reps) = (args[0], args[1], args[2] as usize);
    let rules = &args[3..];
    let law = Step { r0: 0.1, delta };
    let ring = InitialState::paper().sample(1, 0).expect("ring");
    let mut fast = Vec::new();
    let mut hyb = vec![Vec::new(); rules.len()];
    let mut ratio = vec![Vec::new(); rules.len()];
    let mut handed = vec![None; rules.len()];
    let mut collisions = (0, vec![0; rules.len()]);
    for _ in 0..reps {
        let s = cpu();
        let mut f = FastEngine::new(ring.clone(), law);
        f.advance(t_max).expect("advance");
        let tf = cpu() - s;
        fast.push(tf);
        collisions.0 = f.counters().collisions;
        for (k, &m) in rules.iter().enumerate() {
            let s = cpu();
            let rule = if m < 1.0 {
                Handoff {
                    mean_run: DEFAULT_MEAN_RUN,
                    inelastic_fraction: m,
                }
            } else {
                Handoff {
                    mean_run: m,
                    inelastic_fraction: 1.0,
                }
            };
            let mut h = HybridEngine::with_handoff(ring.clone(), law, rule);
            h.advance(t_max).expect("advance");
            let th = cpu() - s;
            hyb[k].push(th);
            ratio[k].push(tf / th);
            handed[k] = h.handed_at();
            collisions.1[k] = h.counters().collisions;
        }
    }
    println!(
        "t 0..{t_max}, delta {delta}: fast {:.2} s ({} collisions)",
        median(&mut fast),
        collisions.0
    );
    for (k, m) in rules.iter().enumerate() {
        println!(
            "  hybrid rule {m}: {:.2} s, hand-off at {:?}, {} collisions, fast/hybrid {:.3}",
            median(&mut hyb[k]),
            handed[k],
            collisions.1[k],
            median(&mut ratio[k])
        );
    }
}

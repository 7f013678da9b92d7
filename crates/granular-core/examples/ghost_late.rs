//! The ghost engine alone over a late interval, from a cached state: for comparing two
//! builds of the ghost engine process by process (A B A B) without rerunning the early
//! phase each time.
//!
//! ```text
//! cargo run --release -p granular-core --example ghost_late -- FROM TO [DELTA] [CACHE]
//! ```
//!
//! The fast engine runs the paper's system (N = 20000, r0 = 0.1, seed 1, realization 0)
//! to `FROM` once and the state is written to `CACHE` (default
//! `target/ghost_late_FROM_DELTA.bin`: time, counters, then `x, u, t` of every particle
//! as little-endian `f64`); later calls read it. Then the ghost engine is built from that
//! state and run to `TO`, timed by the thread's CPU time (building included). Printed:
//! CPU seconds, nanoseconds per collision, events per collision. With `GHOST_STATS=1`
//! also the engine's event counts by kind; with `GHOST_MEM=1` the state's bytes by part
//! ([`GhostEngine::memory`]) at each doubling of `t` from `FROM` on the way (the
//! slicing changes nothing; the printing is inside the timed part).
use granular_core::engine::ghost::GhostEngine;
use granular_core::engine::{Counters, Engine, fast::FastEngine};
use granular_core::init::InitialState;
use granular_core::restitution::Step;
use granular_core::ring::{Particle, Ring};

fn cpu() -> f64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next()?.parse::<f64>().ok())
        .map_or(f64::NAN, |ns| ns * 1e-9)
}

fn arg(i: usize, d: f64) -> f64 {
    std::env::args()
        .nth(i)
        .and_then(|s| s.parse().ok())
        .unwrap_or(d)
}

fn f64s(b: &[u8]) -> Vec<f64> {
    b.chunks_exact(8)
        .map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes")))
        .collect()
}

/// The fast engine's state at `from`: ring, counters.
fn state(from: f64, law: Step, cache: &str) -> (Ring, Counters) {
    let ring = InitialState::paper().sample(1, 0).expect("ring");
    if let Ok(bytes) = std::fs::read(cache) {
        let v = f64s(&bytes);
        let counters = Counters {
            collisions: v[1].to_bits(),
            elastic: v[2].to_bits(),
            inelastic: v[3].to_bits(),
        };
        let particles = v[4..]
            .chunks_exact(3)
            .map(|c| Particle {
                x: c[0],
                u: c[1],
                t: c[2],
            })
            .collect();
        assert_eq!(v[0], from, "{cache} holds another time");
        return (Ring::from_parts(ring.length(), particles), counters);
    }
    let mut fast = FastEngine::new(ring.clone(), law);
    fast.advance(from).expect("advance");
    let c = fast.counters();
    let mut out = vec![
        from,
        f64::from_bits(c.collisions),
        f64::from_bits(c.elastic),
        f64::from_bits(c.inelastic),
    ];
    for p in fast.particles() {
        out.extend([p.x, p.u, p.t]);
    }
    let bytes: Vec<u8> = out.iter().flat_map(|x| x.to_le_bytes()).collect();
    std::fs::write(cache, bytes).expect("write the cache");
    (
        Ring::from_parts(ring.length(), fast.particles().to_vec()),
        c,
    )
}

fn main() {
    let (from, to) = (arg(1, 2048.0), arg(2, 3072.0));
    let law = Step {
        r0: 0.1,
        delta: arg(3, 0.004),
    };
    let cache = std::env::args()
        .nth(4)
        .unwrap_or_else(|| format!("target/ghost_late_{from}_{}.bin", law.delta));
    let (ring, counters) = state(from, law, &cache);
    let s = cpu();
    let mut g = GhostEngine::from_state(ring, from, counters, law);
    if std::env::var_os("GHOST_MEM").is_some() {
        let mut tt = from;
        while tt < to {
            tt = (2.0 * tt).max(tt + 1e-3).min(to);
            g.advance(tt).expect("advance");
            println!(
                "t {tt}: runs {} memory (free, blocks, arena, runs, queue) {:?} state {}",
                g.runs(),
                g.memory(),
                g.state_bytes()
            );
        }
    } else {
        g.advance(to).expect("advance");
    }
    let c = g.counters().collisions - counters.collisions;
    let t = cpu() - s;
    println!(
        "ghost {from}..{to} delta {}: {t:.3} s, {:.2} ns/collision, {c} collisions, {:.4} events/collision",
        law.delta,
        t / c as f64 * 1e9,
        g.events() as f64 / c as f64
    );
    if std::env::var_os("GHOST_STATS").is_some() {
        let inelastic = g.counters().inelastic - counters.inelastic;
        println!("inelastic collisions {inelastic}; {:?}", g.stats());
    }
}

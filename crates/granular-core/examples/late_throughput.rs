//! Late-time throughput of the runs engine against the fast engine, the same
//! realization from `FROM` to `TO`: `cargo run --release --example late_throughput -- FROM TO REPEATS [DELTA]`
//! (medians of alternating repeats; the time to reach `FROM` is not counted).
use granular_core::engine::{Engine, fast::FastEngine, runs::RunsEngine};
use granular_core::init::InitialState;
use granular_core::restitution::Step;
use std::time::Instant;
fn late<E: Engine>(mut e: E, from: f64, to: f64) -> (f64, u64, u64) {
    e.advance(from).expect("advance");
    let c = Instant::now();
    let (e0, c0) = (e.events(), e.counters().collisions);
    e.advance(to).expect("advance");
    (
        c.elapsed().as_secs_f64(),
        e.events() - e0,
        e.counters().collisions - c0,
    )
}
fn arg(i: usize, d: f64) -> f64 {
    std::env::args()
        .nth(i)
        .and_then(|s| s.parse().ok())
        .unwrap_or(d)
}
fn main() {
    let (from, to, reps) = (arg(1, 256.0), arg(2, 1024.0), arg(3, 3.0) as usize);
    let law = Step {
        r0: 0.1,
        delta: arg(4, 0.004),
    };
    let ring = InitialState::paper().sample(1, 0).expect("ring");
    let (mut a, mut b) = (Vec::new(), Vec::new());
    let (mut ra, mut rb) = ((0, 0), (0, 0));
    for _ in 0..reps {
        let x = late(RunsEngine::new(ring.clone(), law), from, to);
        let y = late(FastEngine::new(ring.clone(), law), from, to);
        a.push(x.0 / x.2 as f64 * 1e9);
        b.push(y.0 / y.2 as f64 * 1e9);
        ra = (x.1, x.2);
        rb = (y.1, y.2);
    }
    a.sort_by(f64::total_cmp);
    b.sort_by(f64::total_cmp);
    let (ma, mb) = (a[a.len() / 2], b[b.len() / 2]);
    println!(
        "t {from}..{to}: runs {ma:.1} ns/collision ({} events, {} collisions), fast {mb:.1} ns/collision ({} collisions); fast/runs time ratio {:.2}",
        ra.0,
        ra.1,
        rb.1,
        mb / ma
    );
}

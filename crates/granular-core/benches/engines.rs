//! Developer benchmarks of the engines (`cargo bench -p granular-core`), with divan.
//!
//! Each benchmark advances a fresh engine on the same realization of the paper's system
//! (`N = 20000`, `r0 = 0.1`) from `t = 0` to `t_max` and reports collisions per second
//! as divan's throughput ("items"). These are short runs for quick comparisons while
//! working on an engine; the numbers that go into `docs/performance.md` come from
//! `granular bench` (longer runs, interleaved repeats, ratios to the heap engine in the
//! same process).

use divan::{Bencher, counter::ItemsCount};
use granular_core::engine::{Engine, fast::FastEngine, heap::HeapEngine, heap::ReferenceEngine};
use granular_core::init::InitialState;
use granular_core::restitution::Step;
use granular_core::ring::Ring;

fn main() {
    divan::main();
}

const T_MAX: f64 = 32.0;

fn ring() -> Ring {
    InitialState::paper()
        .sample(1, 0)
        .expect("the paper's initial state is valid")
}

/// Collisions to `T_MAX` (the same for every engine: they agree event by event).
fn collisions(law: Step) -> usize {
    let mut e = FastEngine::new(ring(), law);
    e.advance(T_MAX).expect("no collapse with delta > 0");
    e.counters().collisions as usize
}

fn bench<E: Engine>(bencher: Bencher, delta: f64, make: impl Fn(Ring, Step) -> E + Sync) {
    let law = Step { r0: 0.1, delta };
    let ring = ring();
    bencher
        .counter(ItemsCount::new(collisions(law)))
        .with_inputs(|| make(ring.clone(), law))
        .bench_local_values(|mut e| {
            e.advance(T_MAX).expect("no collapse with delta > 0");
            e
        });
}

#[divan::bench(args = [0.004, 0.001], sample_count = 5, sample_size = 1)]
fn reference(bencher: Bencher, delta: f64) {
    bench(bencher, delta, ReferenceEngine::with_order);
}

#[divan::bench(args = [0.004, 0.001], sample_count = 5, sample_size = 1)]
fn fast(bencher: Bencher, delta: f64) {
    bench(bencher, delta, FastEngine::new);
}

#[divan::bench(args = [0.004, 0.001], sample_count = 5, sample_size = 1)]
fn heap(bencher: Bencher, delta: f64) {
    bench(bencher, delta, HeapEngine::new);
}

use granular_core::engine::{Engine, fast::FastEngine, reference::ReferenceEngine};
use granular_core::init::InitialState;
use granular_core::restitution::{Constant, Step};
use std::time::Instant;
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let which = args.get(1).map(|s| s.as_str()).unwrap_or("fast");
    let tmax: f64 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(1024.0);
    let delta: f64 = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(0.004);
    if which == "collapse" {
        let ring = InitialState {
            n: 100,
            density: 1.0,
            zero_momentum: true,
        }
        .sample(1, 0)
        .unwrap();
        let mut e = FastEngine::new(ring, Constant { r: 0.5 });
        let mut t = 1.0;
        while t < 1e6 {
            match e.advance(t) {
                Ok(()) => {}
                Err(err) => {
                    println!("{err} after {:?}", e.counters());
                    return;
                }
            }
            println!("t={t} E={} c={:?}", e.energy(), e.counters());
            t *= 2.0;
        }
        return;
    }
    let ring = InitialState::paper().sample(1, 0).unwrap();
    let law = Step { r0: 0.1, delta };
    let start = Instant::now();
    let mut t = 1.0;
    macro_rules! go {
        ($e:expr) => {{
            let mut e = $e;
            while t <= tmax {
                e.advance(t).unwrap();
                let c = e.counters();
                println!(
                    "t={t:6} E t^2/3={:.4} coll={} el={} inel={} wall={:.2}s rate={:.3e}/s",
                    e.energy() * t.powf(2.0 / 3.0),
                    c.collisions,
                    c.elastic,
                    c.inelastic,
                    start.elapsed().as_secs_f64(),
                    c.collisions as f64 / start.elapsed().as_secs_f64()
                );
                t *= 2.0;
            }
        }};
    }
    if which == "fast" {
        go!(FastEngine::new(ring, law))
    } else {
        go!(ReferenceEngine::new(ring, law))
    }
}

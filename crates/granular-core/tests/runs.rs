//! The elastic-runs engine against the reference engine: the same collision counts,
//! the same inelastic collisions one by one and the same state (to rounding) on small
//! systems and short runs; the same statistics where chaos has separated trajectories.

#![allow(clippy::unwrap_used)]

use granular_core::engine::{Collision, Engine, heap::ReferenceEngine, runs::RunsEngine};
use granular_core::init::InitialState;
use granular_core::restitution::{Constant, Restitution, Step};
use granular_core::ring::Ring;
use rand::{Rng, SeedableRng};

fn random_ring(n: usize, seed: u64, realization: u64) -> Ring {
    InitialState {
        n,
        density: 1.0,
        zero_momentum: true,
    }
    .sample(seed, realization)
    .expect("ring")
}

/// Runs both engines to each of `times`, comparing counters exactly and positions and
/// velocities to `tol`, and finally the inelastic collisions one by one. Returns the
/// number of events the runs engine executed and the number of collisions.
fn agree<R: Restitution>(ring: Ring, law: R, times: &[f64], tol: f64) -> (u64, u64) {
    let mut fast = RunsEngine::new(ring.clone(), law);
    let mut reference = ReferenceEngine::with_order(ring, law);
    let (mut a, mut b) = (Vec::<Collision>::new(), Vec::<Collision>::new());
    for &t in times {
        fast.advance_with(t, &mut a).unwrap();
        reference.advance_with(t, &mut b).unwrap();
        assert_eq!(fast.counters(), reference.counters(), "counters at t = {t}");
        let (s, q) = (fast.snapshot(), reference.snapshot());
        assert_eq!(s.time, q.time);
        for i in 0..s.len() {
            assert!(
                (s.x[i] - q.x[i]).abs() <= tol && (s.u[i] - q.u[i]).abs() <= tol,
                "particle {i} at t = {t}: runs ({}, {}) reference ({}, {})",
                s.x[i],
                s.u[i],
                q.x[i],
                q.u[i]
            );
        }
    }
    let inelastic = |log: &[Collision]| -> Vec<Collision> {
        log.iter().copied().filter(|c| c.r < 1.0).collect()
    };
    let (ia, ib) = (inelastic(&a), inelastic(&b));
    assert_eq!(ia.len(), ib.len());
    for (x, y) in ia.iter().zip(&ib) {
        assert_eq!(x.gap, y.gap);
        assert!((x.time - y.time).abs() <= tol, "{x:?} vs {y:?}");
        assert!((x.g - y.g).abs() <= tol, "{x:?} vs {y:?}");
    }
    assert!(a.len() as u64 <= fast.counters().collisions);
    (fast.events(), fast.counters().collisions)
}

/// Many random small systems with a wide elastic window (so that runs are long and
/// most collisions are skipped) and a few inelastic collisions.
#[test]
fn runs_engine_agrees_with_reference_on_small_systems() {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    let (mut events, mut collisions) = (0, 0);
    for case in 0..300u64 {
        let n = rng.random_range(2..40);
        let law = Step {
            r0: [0.05, 0.1, 0.5, 0.9][rng.random_range(0..4)],
            delta: rng.random_range(0.05..2.5),
        };
        let until = rng.random_range(1.0..30.0);
        let times = [until / 4.0, until / 2.0, until];
        let (e, c) = agree(random_ring(n, case, 3), law, &times, 1e-9);
        events += e;
        collisions += c;
    }
    // The point of the engine: far fewer events than collisions.
    assert!(
        events * 2 < collisions,
        "{events} events for {collisions} collisions"
    );
}

/// At the paper's parameters the gas forms clusters whose gaps shrink to rounding
/// level within a fraction of a time unit, and the outcome of a many-body contact at
/// such gaps depends on the last bits: there the engines part, as any two differently
/// rounded engines would. Up to then (`t = 0.1` here, about 1200 collisions) they agree.
#[test]
fn runs_engine_agrees_with_reference_at_paper_parameters_early() {
    let ring = InitialState::paper().sample(42, 7).unwrap();
    let law = Step {
        r0: 0.1,
        delta: 0.004,
    };
    agree(ring, law, &[0.025, 0.05, 0.1], 1e-9);
}

/// The elastic gas is one run: the engine executes only the collisions across the
/// wrap-around point and counts every other one.
#[test]
fn elastic_gas_is_one_run() {
    let ring = random_ring(200, 5, 0);
    let mut e = RunsEngine::new(ring.clone(), Constant { r: 1.0 });
    assert_eq!(e.runs(), 1);
    let (events, collisions) = agree(ring, Constant { r: 1.0 }, &[1.0, 5.0, 20.0], 1e-9);
    e.advance(20.0).unwrap();
    assert_eq!(e.counters().collisions, collisions);
    assert!(
        events * 20 < collisions,
        "{events} events for {collisions} collisions"
    );
}

/// A law with no elastic window: every run is one particle and the engine is an
/// ordinary event-driven engine.
#[test]
fn no_elastic_window_means_one_particle_runs() {
    let ring = random_ring(60, 9, 1);
    let law = Constant { r: 0.9 };
    let e = RunsEngine::new(ring.clone(), law);
    assert_eq!(e.runs(), 60);
    let (events, collisions) = agree(ring, law, &[0.5, 1.0, 2.0], 1e-9);
    assert_eq!(events, collisions);
}

/// After chaos has separated the trajectories: energy and collision counts per kind of
/// an ensemble agree within their statistical errors.
#[test]
fn runs_engine_statistics_match_reference() {
    let law = Step {
        r0: 0.1,
        delta: 0.004,
    };
    let (n, until, reps) = (1000, 200.0, 12u64);
    let mut stats = [[0.0f64; 2]; 6];
    for rep in 0..reps {
        let ring = random_ring(n, 77, rep);
        let mut a = RunsEngine::new(ring.clone(), law);
        let mut b = ReferenceEngine::with_order(ring, law);
        a.advance(until).unwrap();
        b.advance(until).unwrap();
        let (ca, cb) = (a.counters(), b.counters());
        let values = [
            a.energy(),
            b.energy(),
            ca.elastic as f64,
            cb.elastic as f64,
            ca.inelastic as f64,
            cb.inelastic as f64,
        ];
        for (s, v) in stats.iter_mut().zip(values) {
            s[0] += v;
            s[1] += v * v;
        }
    }
    let k = reps as f64;
    let mean_err = |s: [f64; 2]| {
        let m = s[0] / k;
        (m, ((s[1] / k - m * m).max(0.0) / (k - 1.0)).sqrt())
    };
    for pair in stats.chunks(2) {
        let (ma, ea) = mean_err(pair[0]);
        let (mb, eb) = mean_err(pair[1]);
        let z = (ma - mb).abs() / (ea * ea + eb * eb).sqrt().max(1e-300);
        assert!(z < 4.0, "runs {ma} ± {ea} vs reference {mb} ± {eb}");
    }
}

/// A collision exactly at an observation time is counted at that time, as the other
/// engines execute every event with `time <= until`.
#[test]
fn collision_exactly_at_the_observation_time_counts() {
    let law = Step {
        r0: 0.5,
        delta: 3.0,
    };
    for (length, x, u, t) in [
        (1.0, vec![0.25, 0.75], vec![1.0, -1.0], 0.25),
        (3.0, vec![0.5, 1.5, 2.5], vec![1.0, -1.0, 0.0], 0.5),
        (2.0, vec![0.5, 0.5], vec![1.0, -1.0], 0.0),
    ] {
        let ring = Ring::new(length, &x, &u).unwrap();
        agree(ring, law, &[t, 2.0 * t + 0.1], 1e-12);
    }
}

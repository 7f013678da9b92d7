//! The ghost and hybrid engines against the brute-force oracle.
//!
//! What they agree on, and what these tests check:
//!
//! - the ghost engine, against the oracle at every observation time: the collision
//!   counters exactly (total, elastic, inelastic), positions and velocities to `1e-9`,
//!   and the inelastic collisions one by one (the same sequence, each with the same gap
//!   and its time, approach speed and coefficient to `1e-9`). Not bit for bit: the
//!   collisions inside a train are counted, not executed, so positions are not
//!   re-stamped at them and the rounding differs;
//! - the hybrid engine, bit for bit up to its hand-off (there it is the fast engine:
//!   the same collisions, the same state), then as the ghost engine;
//! - both, where chaos has separated the trajectories (long runs of large systems): the
//!   same statistics as the fast engine.

#![allow(clippy::unwrap_used)]

use granular_core::engine::{Collision, Engine, ghost::GhostEngine, oracle::OracleEngine};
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

/// Runs `e` and the oracle (from the same ring and law) to each of `times`, comparing
/// counters exactly and positions and velocities to `tol`, and finally the inelastic
/// collisions one by one. Returns the collisions `e` reported to its sink and the
/// oracle's.
fn agree_with_oracle<E: Engine, R: Restitution>(
    e: &mut E,
    ring: Ring,
    law: R,
    times: &[f64],
    tol: f64,
) -> (Vec<Collision>, Vec<Collision>) {
    let mut oracle = OracleEngine::new(ring, law);
    let (mut a, mut b) = (Vec::<Collision>::new(), Vec::<Collision>::new());
    for &t in times {
        e.advance_with(t, &mut a).unwrap();
        oracle.advance_with(t, &mut b).unwrap();
        assert_eq!(e.counters(), oracle.counters(), "counters at t = {t}");
        let (s, q) = (e.snapshot(), oracle.snapshot());
        assert_eq!(s.time, q.time);
        for i in 0..s.len() {
            assert!(
                (s.x[i] - q.x[i]).abs() <= tol && (s.u[i] - q.u[i]).abs() <= tol,
                "particle {i} at t = {t}: {} ({}, {}) oracle ({}, {})",
                e.name(),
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
        assert!((x.r - y.r).abs() <= tol, "{x:?} vs {y:?}");
    }
    (a, b)
}

/// The ghost engine against the oracle ([`agree_with_oracle`]), with its event counts
/// checked. Returns the number of events the ghost engine executed and
/// the number of collisions.
fn agree<R: Restitution>(ring: Ring, law: R, times: &[f64], tol: f64) -> (u64, u64) {
    let mut ghost = GhostEngine::new(ring.clone(), law);
    let (a, _) = agree_with_oracle(&mut ghost, ring, law, times, tol);
    assert!(a.len() as u64 <= ghost.counters().collisions);
    let st = ghost.stats();
    assert_eq!(a.len() as u64, st.collisions);
    assert_eq!(
        ghost.events(),
        st.collisions + st.top_certificates + st.bottom_certificates
    );
    (st.collisions, ghost.counters().collisions)
}

/// Many random small systems with a wide elastic window (so that trains are long and
/// most collisions are skipped) and a few inelastic collisions.
#[test]
fn ghost_engine_agrees_with_the_oracle_on_small_systems() {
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
/// such gaps depends on the last bits: there the ghost engine and the oracle part, as
/// any two differently rounded engines would. Up to then (`t = 0.1` here, about 1200
/// collisions) they agree.
#[test]
fn ghost_engine_agrees_with_the_oracle_at_paper_parameters_early() {
    let ring = InitialState::paper().sample(42, 7).unwrap();
    let law = Step {
        r0: 0.1,
        delta: 0.004,
    };
    agree(ring, law, &[0.025, 0.05, 0.1], 1e-9);
}

/// The elastic gas is one train: the engine executes only the collisions across the
/// wrap-around point and counts every other one.
#[test]
fn elastic_gas_is_one_train() {
    let ring = random_ring(200, 5, 0);
    let mut e = GhostEngine::new(ring.clone(), Constant { r: 1.0 });
    assert_eq!(e.trains(), 1);
    let (events, collisions) = agree(ring, Constant { r: 1.0 }, &[1.0, 5.0, 20.0], 1e-9);
    e.advance(20.0).unwrap();
    assert_eq!(e.counters().collisions, collisions);
    assert!(
        events * 20 < collisions,
        "{events} events for {collisions} collisions"
    );
}

/// A law with no elastic window: every train is one particle and the engine is an
/// ordinary event-driven engine.
#[test]
fn no_elastic_window_means_one_particle_trains() {
    let ring = random_ring(60, 9, 1);
    let law = Constant { r: 0.9 };
    let e = GhostEngine::new(ring.clone(), law);
    assert_eq!(e.trains(), 60);
    let (events, collisions) = agree(ring, law, &[0.5, 1.0, 2.0], 1e-9);
    assert_eq!(events, collisions);
}

/// After chaos has separated the trajectories: energy and collision counts per kind of
/// an ensemble agree with the fast engine's within their statistical errors.
#[test]
fn ghost_engine_statistics_match_the_fast_engine() {
    let law = Step {
        r0: 0.1,
        delta: 0.004,
    };
    let (n, until, reps) = (1000, 200.0, 12u64);
    let mut stats = [[0.0f64; 2]; 6];
    for rep in 0..reps {
        let ring = random_ring(n, 77, rep);
        let mut a = GhostEngine::new(ring.clone(), law);
        let mut b = granular_core::engine::fast::FastEngine::new(ring, law);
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
        assert!(z < 4.0, "ghost {ma} ± {ea} vs fast {mb} ± {eb}");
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

/// The ghost engine started from the fast engine's state at the paper's parameters
/// (the hybrid hand-off), run through many thousands of merges, grows and arena
/// compactions: the bookkeeping checks of debug builds (members, keys, the trains' tops
/// and bottoms named by the queue) hold at every event, and the counts match the fast
/// engine's statistically. Regression: a removal that stopped climbing where a node no
/// longer named the removed ghost left an ancestor naming an empty slot.
#[test]
fn ghost_engine_from_the_fast_engines_state() {
    use granular_core::engine::fast::FastEngine;
    let law = Step {
        r0: 0.1,
        delta: 0.004,
    };
    let ring = InitialState::paper().sample(1, 0).unwrap();
    let mut fast = FastEngine::new(ring.clone(), law);
    fast.advance(32.0).unwrap();
    let handed = Ring::from_parts(ring.length(), fast.particles().to_vec());
    let mut ghost = GhostEngine::from_state(handed, 32.0, fast.counters(), law);
    assert_eq!(ghost.counters(), fast.counters());
    assert_eq!(ghost.snapshot().x, fast.snapshot().x);
    ghost.advance(48.0).unwrap();
    fast.advance(48.0).unwrap();
    let (g, f) = (ghost.counters(), fast.counters());
    // chaos has parted the trajectories: the counts agree to a fraction of a percent
    let rel = |a: u64, b: u64| (a as f64 - b as f64).abs() / b as f64;
    assert!(rel(g.collisions, f.collisions) < 0.01, "{g:?} vs {f:?}");
    assert!(rel(g.inelastic, f.inelastic) < 0.02, "{g:?} vs {f:?}");
    assert!((ghost.energy() / fast.energy() - 1.0).abs() < 0.02);
    assert!(ghost.stats().merges_rebuilt > 0 && ghost.stats().grown > 0);
}

/// The hybrid engine as a whole on the random small-system sweep: the fast engine, the
/// hand-off at a check time (thresholds low enough that most systems hand over at
/// `t = 1 .. 8`), then the ghost engine from the fast engine's state, against the
/// oracle: the collisions up to the hand-off bit for bit (all of them, and the state, if
/// it never hands over), and then what the ghost engine agrees on: counters exactly,
/// states within 1e-9, the inelastic collisions one by one.
#[test]
fn hybrid_engine_agrees_with_the_oracle_on_small_systems() {
    use granular_core::engine::hybrid::{Handoff, HybridEngine};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(12);
    let (mut handed, mut cases) = (0, 0);
    for case in 0..300u64 {
        let n = rng.random_range(2..40);
        let law = Step {
            r0: [0.05, 0.1, 0.5, 0.9][rng.random_range(0..4)],
            delta: rng.random_range(0.05..2.5),
        };
        let rule = Handoff {
            mean_train: rng.random_range(1.5..6.0),
            inelastic_fraction: 1.0,
        };
        let until = rng.random_range(2.0..30.0);
        let ring = random_ring(n, case, 4);
        let mut hybrid = HybridEngine::with_handoff(ring.clone(), law, rule);
        let times = [until / 8.0, until / 4.0, until / 2.0, until];
        let (a, b) = agree_with_oracle(&mut hybrid, ring.clone(), law, &times, 1e-9);
        match hybrid.handed_at() {
            Some(t) => {
                assert!(t >= 1.0 && t <= until, "case {case}: hand-off at {t}");
                let before = |log: &[Collision]| log.iter().take_while(|c| c.time <= t).count();
                let k = before(&a);
                assert_eq!(a[..k], b[..before(&b)], "case {case}: before the hand-off");
                handed += 1;
            }
            None => {
                assert_eq!(a, b, "case {case}");
                let mut oracle = OracleEngine::new(ring, law);
                oracle.advance(until).unwrap();
                assert_eq!(hybrid.snapshot(), oracle.snapshot(), "case {case}");
            }
        }
        cases += 1;
    }
    // most systems hand over, so the sweep checks the ghost engine after a hand-off
    assert!(handed * 2 > cases, "{handed} of {cases} handed over");
}

//! Engine correctness: hand-solved cases, conservation laws, the elastic limit, ordering,
//! collapse detection, and the fast and heap engines against the brute-force oracle event
//! by event, bit for bit (ties and simultaneous contacts included).

#![allow(clippy::unwrap_used)]

use granular_core::engine::{
    Collision, Engine, EngineError, EngineKind, EngineVisitor, fast::FastEngine,
    ghost::GhostEngine, heap::HeapEngine, heap::ReferenceEngine, hybrid::HybridEngine,
    oracle::OracleEngine,
};
use granular_core::init::InitialState;
use granular_core::restitution::{Constant, Law, Restitution, Smooth, Step};
use granular_core::ring::Ring;
use proptest::prelude::*;

fn ring(length: f64, x: &[f64], u: &[f64]) -> Ring {
    Ring::new(length, x, u).expect("valid ring")
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + a.abs().max(b.abs()))
}

/// Runs an engine to `until`, returning its events and final snapshot.
fn run<E: Engine>(mut e: E, until: f64) -> (Vec<Collision>, Result<(), EngineError>, E) {
    let mut log = Vec::new();
    let res = e.advance_with(until, &mut log);
    (log, res, e)
}

#[test]
fn two_particles_by_hand() {
    // L = 10, particles at 1 and 3 approaching at g = 2: they meet at t = 1, x = 2.
    // First collision inelastic (g = 2 > delta = 1.5, r = 0.5): u = (-0.5, 0.5).
    // Then the wrap gap (10 long, closing at 1) meets at t = 11, x = 7, g = 1 <= delta:
    // elastic, velocities swap; then gap 0 closes at t = 21, and so on every 10.
    let law = Step {
        r0: 0.5,
        delta: 1.5,
    };
    let (log, res, e) = run(
        FastEngine::new(ring(10.0, &[1.0, 3.0], &[1.0, -1.0]), law),
        35.0,
    );
    res.unwrap();
    let times: Vec<f64> = log.iter().map(|c| c.time).collect();
    let gaps: Vec<u32> = log.iter().map(|c| c.gap).collect();
    assert_eq!(gaps, vec![0, 1, 0, 1]);
    for (t, want) in times.iter().zip([1.0, 11.0, 21.0, 31.0]) {
        assert!(close(*t, want, 1e-13), "t = {t}, want {want}");
    }
    assert_eq!(log[0].r, 0.5);
    assert!(
        log[1..]
            .iter()
            .all(|c| c.r == 1.0 && close(c.g, 1.0, 1e-14))
    );
    let s = e.snapshot();
    assert_eq!(s.u, vec![0.5, -0.5]);
    // at t = 35: particle 0 left x = -3 (t = 31 meet point 7 - 10... see below)
    // meet points alternate 2, 7 (=-3+10), 2, 7; after t = 31 (meet at 7 on the wrap gap,
    // particle 0 at -3 moving +0.5, particle 1 at 7 moving -0.5), 4 time units on:
    assert!(
        close(s.x[0], -3.0 + 2.0, 1e-12) && close(s.x[1], 7.0 - 2.0, 1e-12),
        "{:?}",
        s.x
    );
    assert_eq!(e.counters().elastic, 3);
    assert_eq!(e.counters().inelastic, 1);
}

#[test]
fn three_particles_inelastic_by_hand() {
    // x = (0, 2, 3), u = (1, 0, 0), r = 1/2 on a long ring.
    // t = 2:   0 hits 1 at x = 2      -> u = (1/4, 3/4, 0)
    // t = 10/3: 1 hits 2 at x = 3     -> u = (1/4, 3/16, 9/16)
    // then 0 (at 7/3 at t = 10/3, speed 1/4) catches 1 (at 3, speed 3/16):
    //   gap 2/3, g = 1/16 -> t = 10/3 + 32/3 = 14, x = 2 + 12/4 = 5
    //   -> u = (1/4 * 1/4 + 3/16 * 3/4, ...) = (13/64, 15/64, 9/16)
    // 15/64 < 9/16 and 13/64 < 15/64: no further collision.
    let law = Constant { r: 0.5 };
    let (log, res, e) = run(
        OracleEngine::new(ring(100.0, &[0.0, 2.0, 3.0], &[1.0, 0.0, 0.0]), law),
        50.0,
    );
    res.unwrap();
    let summary: Vec<(u32, f64)> = log.iter().map(|c| (c.gap, c.time)).collect();
    assert_eq!(summary.len(), 3, "{summary:?}");
    let want = [(0, 2.0), (1, 10.0 / 3.0), (0, 14.0)];
    for ((g, t), (wg, wt)) in summary.iter().zip(want) {
        assert_eq!(*g, wg);
        assert!(close(*t, wt, 1e-13), "t = {t}, want {wt}");
    }
    let s = e.snapshot();
    for (u, w) in s.u.iter().zip([13.0 / 64.0, 15.0 / 64.0, 9.0 / 16.0]) {
        assert!(close(*u, w, 1e-14), "u = {u}, want {w}");
    }
    assert!(close(s.x[0], 5.0 + 36.0 * 13.0 / 64.0, 1e-12));
}

#[test]
fn simultaneous_triple_contact_resolves_as_a_pass_through() {
    // Three particles reach x = 1 together at t = 1. The tie goes to gap 0 first, then
    // the zero gaps collide at once, never at an earlier time: elastic swaps turn
    // (1, 0, -1) into (-1, 0, 1), as if they had passed through each other.
    let (log, res, e) = run(
        FastEngine::new(
            ring(100.0, &[0.0, 1.0, 2.0], &[1.0, 0.0, -1.0]),
            Constant { r: 1.0 },
        ),
        2.0,
    );
    res.unwrap();
    let summary: Vec<(u32, f64)> = log.iter().map(|c| (c.gap, c.time)).collect();
    assert_eq!(summary, vec![(0, 1.0), (1, 1.0), (0, 1.0)]);
    assert_eq!(e.snapshot().u, vec![-1.0, 0.0, 1.0]);
}

fn random_ring(n: usize, seed: u64) -> Ring {
    InitialState {
        n,
        density: 1.0,
        zero_momentum: true,
    }
    .sample(seed, 0)
    .expect("ring")
}

/// Momentum, energy bookkeeping, monotone energy and particle order, checked at many
/// intermediate times, for the fast engine and the ghost engine (whose sink sees every
/// inelastic collision, so the energy lost is accounted for event by event as well).
fn check_invariants<R: Restitution>(law: R, n: usize, seed: u64, until: f64, steps: usize) {
    invariants(FastEngine::new(random_ring(n, seed), law), n, until, steps);
    invariants(GhostEngine::new(random_ring(n, seed), law), n, until, steps);
}

fn invariants<E: Engine>(mut e: E, n: usize, until: f64, steps: usize) {
    let s0 = e.snapshot();
    let p_scale: f64 = s0.u.iter().map(|u| u.abs()).sum();
    let p0: f64 = s0.u.iter().sum();
    let mut e_prev = e.energy() * n as f64;
    let mut log = Vec::new();
    for s in 1..=steps {
        let t = until * s as f64 / steps as f64;
        log.clear();
        e.advance_with(t, &mut log).expect("no collapse");
        let snap = e.snapshot();
        let p: f64 = snap.u.iter().sum();
        let name = e.name();
        assert!(
            (p - p0).abs() <= 1e-12 * p_scale,
            "{name}: momentum drift {} at t = {t}",
            p - p0
        );
        let e_now = snap.energy() * n as f64;
        let loss: f64 = log
            .iter()
            .map(|c| 0.25 * (1.0 - c.r * c.r) * c.g * c.g)
            .sum();
        assert!(
            e_now <= e_prev * (1.0 + 1e-14),
            "{name}: energy increased at t = {t}"
        );
        assert!(
            ((e_prev - e_now) - loss).abs() <= 1e-10 * e_prev,
            "{name}: energy lost {} but collisions account for {loss} at t = {t}",
            e_prev - e_now
        );
        for i in 0..n {
            assert!(
                snap.gap(i) >= -1e-9,
                "{name}: order violated at gap {i}, t = {t}: {}",
                snap.gap(i)
            );
        }
        e_prev = e_now;
    }
}

#[test]
fn invariants_step_law() {
    check_invariants(
        Step {
            r0: 0.1,
            delta: 0.004,
        },
        500,
        3,
        200.0,
        50,
    );
}

#[test]
fn invariants_smooth_law() {
    check_invariants(
        Smooth {
            r0: 0.3,
            delta: 0.05,
            chi: 1.5,
        },
        300,
        4,
        100.0,
        40,
    );
}

#[test]
fn invariants_constant_law_near_one() {
    check_invariants(Constant { r: 0.98 }, 200, 5, 20.0, 40);
}

#[test]
fn elastic_gas_is_a_gas_of_ghosts() {
    // With r = 1 every collision swaps velocities: the multiset of velocities never
    // changes, and the set of positions is the free streaming of the initial one.
    let n = 400;
    let r0 = random_ring(n, 9);
    let length = r0.length();
    let mut u0: Vec<f64> = r0.particles().iter().map(|p| p.u).collect();
    u0.sort_by(f64::total_cmp);
    let x0: Vec<(f64, f64)> = r0.particles().iter().map(|p| (p.x, p.u)).collect();
    let mut e = FastEngine::new(
        r0,
        Step {
            r0: 1.0,
            delta: 0.0,
        },
    );
    for &t in &[0.5, 3.0, 17.0, 50.0] {
        e.advance(t).unwrap();
        let s = e.snapshot();
        let mut u: Vec<f64> = s.u.clone();
        u.sort_by(f64::total_cmp);
        assert_eq!(u, u0, "velocity multiset changed by t = {t}");
        let mut ghosts: Vec<f64> = x0
            .iter()
            .map(|&(x, v)| (x + v * t).rem_euclid(length))
            .collect();
        let mut real: Vec<f64> = (0..n).map(|i| s.wrapped(i)).collect();
        ghosts.sort_by(f64::total_cmp);
        real.sort_by(f64::total_cmp);
        for (a, b) in real.iter().zip(&ghosts) {
            let d = (a - b).abs();
            assert!(
                d.min(length - d) < 1e-9,
                "position {a} vs ghost {b} at t = {t}"
            );
        }
    }
    assert_eq!(e.counters().inelastic, 0);
    assert!(e.counters().elastic > 1000);
}

#[test]
fn inelastic_collapse_is_reported_not_hung() {
    // Constant r = 0.5 with N = 100 collapses within a few time units.
    let e = FastEngine::new(random_ring(100, 1), Constant { r: 0.5 });
    let (_, res, e) = run(e, 1e9);
    let time = match res {
        Err(EngineError::Collapse {
            events,
            time,
            elastic_at_rest,
        }) => {
            assert!(!elastic_at_rest);
            assert!(events > 1000);
            time
        }
        other => panic!("expected collapse, got {other:?}"),
    };
    assert!(e.counters().collisions < 10_000_000, "{:?}", e.counters());
    let collapse = Err(EngineError::Collapse {
        time,
        events: 10_001,
        elastic_at_rest: false,
    });
    let o = OracleEngine::new(random_ring(100, 1), Constant { r: 0.5 });
    assert_eq!(run(o, 1e9).1, collapse);
    let r = ReferenceEngine::with_order(random_ring(100, 1), Constant { r: 0.5 });
    assert_eq!(run(r, 1e9).1, collapse);
    let h = HeapEngine::new(random_ring(100, 1), Constant { r: 0.5 });
    assert_eq!(run(h, 1e9).1, collapse);
}

/// A cluster below the floating-point resolution of positions: 300 particles at one
/// position, approaching each other (each faster than its right neighbour), under the
/// smooth law with speeds far below `delta` (nearly elastic). Every collision happens at
/// t = 0, about `n (n - 1) / 2` of them (more than the `max(10_000, 10 n)` a collapsing
/// law is allowed): for a law elastic at rest the engines resolve it, ending with the
/// velocities in ring order and the momentum kept; under a constant `r` the same cluster
/// is a collapse.
#[test]
fn a_cluster_below_the_resolution_of_positions_resolves_under_a_law_elastic_at_rest() {
    let n = 300;
    let x = vec![5000.0; n];
    let u: Vec<f64> = (0..n)
        .map(|i| 1e-3 * (n - 1 - i) as f64 / n as f64)
        .collect();
    let p0: f64 = u.iter().sum();
    let law = Smooth {
        r0: 0.1,
        delta: 1.0,
        chi: 2.0,
    };
    assert!(law.elastic_at_rest() && !Constant { r: 0.9 }.elastic_at_rest());
    assert!(
        Step {
            r0: 0.1,
            delta: 0.004
        }
        .elastic_at_rest()
    );
    fn check<E: Engine>(e: E, n: usize, p0: f64) {
        let name = e.name();
        let (log, res, e) = run(e, 1.0);
        res.unwrap_or_else(|err| panic!("{name}: {err}"));
        assert!(
            log.len() > 10_000 && log.len() > 10 * n,
            "{name}: {}",
            log.len()
        );
        assert!(log.iter().all(|c| c.time == 0.0), "{name}: time advanced");
        let s = e.snapshot();
        assert!(
            s.u.windows(2).all(|w| w[0] <= w[1]),
            "{name}: not in ring order"
        );
        let p: f64 = s.u.iter().sum();
        assert!((p - p0).abs() < 1e-12, "{name}: momentum {p} vs {p0}");
    }
    check(FastEngine::new(ring(1e4, &x, &u), law), n, p0);
    check(HeapEngine::new(ring(1e4, &x, &u), law), n, p0);
    check(OracleEngine::new(ring(1e4, &x, &u), law), n, p0);
    check(GhostEngine::new(ring(1e4, &x, &u), law), n, p0);
    check(HybridEngine::new(ring(1e4, &x, &u), law), n, p0);
    let (_, res, _) = run(FastEngine::new(ring(1e4, &x, &u), Constant { r: 0.9 }), 1.0);
    assert!(
        matches!(
            res,
            Err(EngineError::Collapse {
                elastic_at_rest: false,
                ..
            })
        ),
        "{res:?}"
    );
}

#[test]
fn advancing_to_infinity_without_events_terminates() {
    // Equal velocities: no gap ever closes. Every engine must return (not execute a
    // "collision at +inf") and stand at t = +inf.
    struct ToInfinity;
    impl EngineVisitor for ToInfinity {
        type Output = (&'static str, u64, f64);
        fn visit<E: Engine + Send + 'static>(self, mut e: E) -> Self::Output {
            e.advance(f64::INFINITY).unwrap();
            (e.name(), e.counters().collisions, e.now())
        }
    }
    let r = ring(10.0, &[1.0, 4.0, 6.0], &[0.5, 0.5, 0.5]);
    let law = Step {
        r0: 0.1,
        delta: 0.01,
    };
    let mut seen = vec![ToInfinity.visit(OracleEngine::new(r.clone(), law))];
    for &kind in EngineKind::ALL.iter().filter(|&&k| k != EngineKind::Soft) {
        seen.push(kind.build(r.clone(), law, ToInfinity).unwrap());
    }
    for (name, collisions, now) in seen {
        assert_eq!((collisions, now), (0, f64::INFINITY), "{name}");
    }
}

/// The hybrid engine before its hand-off checked forever once its check times passed
/// `2^1024 = +inf` on a gas with no events left (found by a stress sweep); the ghost
/// engine beside it.
#[test]
fn hybrid_advancing_to_infinity_without_events_terminates() {
    let r = ring(1.0, &[0.0, 0.5], &[0.3, 0.3]);
    let law = Step {
        r0: 0.5,
        delta: 0.3,
    };
    let mut h = HybridEngine::new(r.clone(), law);
    let mut g = GhostEngine::new(r, law);
    h.advance(f64::INFINITY).unwrap();
    g.advance(f64::INFINITY).unwrap();
    assert_eq!(h.counters().collisions, 0);
    assert_eq!(g.counters().collisions, 0);
    assert_eq!(h.now(), f64::INFINITY);
    assert_eq!(h.handed_at(), None);
}

/// `advance(NaN)` is refused by every engine and leaves its time as it was: the
/// reference and the sticky engine read a NaN limit as none and ran forever (found by
/// a stress sweep), and every engine took NaN as its new time.
#[test]
fn nan_until_is_refused_by_every_engine() {
    struct NanAdvance;
    impl EngineVisitor for NanAdvance {
        type Output = (&'static str, f64, Result<(), EngineError>, f64, u64);
        fn visit<E: Engine + Send + 'static>(self, mut e: E) -> Self::Output {
            e.advance(0.5).unwrap();
            let before = e.now();
            let result = e.advance(f64::NAN);
            (e.name(), before, result, e.now(), e.counters().collisions)
        }
    }
    // three particles that keep colliding (a ring of elastic collisions)
    let r = ring(3.0, &[0.5, 1.5, 2.5], &[1.0, -1.0, 0.0]);
    let step = Law::Step {
        r0: 1.0,
        delta: 0.3,
    };
    let mut seen = Vec::new();
    for kind in EngineKind::ALL
        .iter()
        .copied()
        .filter(|&k| k != EngineKind::Soft)
    {
        for law in [step, Law::Sticky] {
            let (name, before, result, after, _) =
                kind.build_for(r.clone(), &law, NanAdvance).unwrap();
            assert!(
                matches!(result, Err(EngineError::NotATime { .. })),
                "{name}: {result:?}"
            );
            assert_eq!(after.to_bits(), before.to_bits(), "{name}");
            seen.push(name);
        }
    }
    let law = Step {
        r0: 1.0,
        delta: 0.3,
    };
    let (name, before, result, after, _) = NanAdvance.visit(OracleEngine::new(r, law));
    assert!(
        matches!(result, Err(EngineError::NotATime { .. })),
        "{name}"
    );
    assert_eq!(after.to_bits(), before.to_bits(), "{name}");
    assert!(seen.contains(&"sticky") && seen.contains(&"reference"));
}

#[test]
fn engines_refuse_to_go_backwards() {
    let mut e = FastEngine::new(
        random_ring(10, 1),
        Step {
            r0: 0.1,
            delta: 0.01,
        },
    );
    e.advance(2.0).unwrap();
    assert!(matches!(e.advance(1.0), Err(EngineError::Backwards { .. })));
}

/// The fast engine and both orderings of the heap engine reproduce the oracle's
/// collisions (gap, time, approach speed and coefficient, bit for bit), its outcome
/// (a collapse included), its final state and its counters.
fn agree<R: Restitution>(ring: Ring, law: R, until: f64) {
    let (ol, or, o) = run(OracleEngine::new(ring.clone(), law), until);
    same_run(
        &ol,
        &or,
        o.particles(),
        run(FastEngine::new(ring.clone(), law), until),
    );
    same_run(
        &ol,
        &or,
        o.particles(),
        run(HeapEngine::new(ring.clone(), law), until),
    );
    same_run(
        &ol,
        &or,
        o.particles(),
        run(ReferenceEngine::with_order(ring, law), until),
    );
    assert_eq!(ol.len() as u64, o.counters().collisions);
}

/// What [`run`] returned for an engine that exposes its particles, against the
/// oracle's log, outcome and particles: equal bit for bit (`PartialEq` of `f64`, and
/// no NaN occurs).
fn same_run<E: Engine + Particles>(
    log: &[Collision],
    res: &Result<(), EngineError>,
    particles: &[granular_core::ring::Particle],
    (other_log, other_res, e): (Vec<Collision>, Result<(), EngineError>, E),
) {
    let name = e.name();
    assert_eq!(&other_res, res, "{name}");
    assert_eq!(other_log.len(), log.len(), "{name}");
    for (a, b) in other_log.iter().zip(log) {
        assert_eq!(a, b, "{name}");
    }
    assert_eq!(e.particles(), particles, "{name}");
    let c = e.counters();
    assert_eq!(c.collisions, log.len() as u64, "{name}");
    let elastic = log.iter().filter(|c| c.r == 1.0).count() as u64;
    assert_eq!(
        (c.elastic, c.inelastic),
        (elastic, c.collisions - elastic),
        "{name}"
    );
}

/// The engines that keep one particle array and expose it.
trait Particles {
    fn particles(&self) -> &[granular_core::ring::Particle];
}
impl<R: Restitution> Particles for FastEngine<R> {
    fn particles(&self) -> &[granular_core::ring::Particle] {
        FastEngine::particles(self)
    }
}
impl<R: Restitution, O: granular_core::engine::heap::EventOrder> Particles for HeapEngine<R, O> {
    fn particles(&self) -> &[granular_core::ring::Particle] {
        HeapEngine::particles(self)
    }
}

/// At the paper's parameters: the oracle against the others for the first few thousand
/// collisions (an oracle event costs `N = 20000` predictions), and the fast engine
/// against both heap engines (two other queues) for 2.4 million.
#[test]
fn fast_and_heap_agree_with_the_oracle_at_paper_parameters() {
    let ring = InitialState::paper().sample(42, 7).unwrap();
    let law = Step {
        r0: 0.1,
        delta: 0.004,
    };
    agree(ring.clone(), law, 0.2);
    let (fl, fr, f) = run(FastEngine::new(ring.clone(), law), 12.0);
    assert!(fl.len() > 2_000_000, "{}", fl.len());
    same_run(
        &fl,
        &fr,
        f.particles(),
        run(HeapEngine::new(ring.clone(), law), 12.0),
    );
    same_run(
        &fl,
        &fr,
        f.particles(),
        run(ReferenceEngine::with_order(ring, law), 12.0),
    );
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, .. ProptestConfig::default() })]

    #[test]
    fn fast_and_heap_agree_with_the_oracle_on_small_systems(
        n in 2usize..40, seed in 0u64..1_000_000, law in 0u8..3,
        r0 in 0.0f64..1.0, delta in 0.0f64..0.5, until in 1.0f64..60.0,
    ) {
        let ring = random_ring(n, seed);
        match law {
            0 => agree(ring, Step { r0, delta: delta.max(1e-3) }, until),
            1 => agree(ring, Smooth { r0, delta: delta.max(1e-3), chi: 1.0 + 2.0 * r0 }, until),
            _ => agree(ring, Constant { r: 0.5 + 0.5 * r0 }, until),
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, .. ProptestConfig::default() })]

    /// Systems full of exact ties: particles on an integer lattice with velocities that
    /// are small multiples of 1/2, so that many gaps close at one instant (pairs apart,
    /// and three or more particles at one point, where the order of the simultaneous
    /// collisions decides the outcome), with restitution 0, 1/2 or 1 (sticking, as in
    /// the sticky limit; inelastic; elastic) above `delta`. Every engine orders them by
    /// `(time, gap)`, as the oracle does, so they agree bit for bit here too.
    #[test]
    fn ties_are_ordered_alike_on_lattices(
        cells in proptest::collection::vec((0u8..3, -4i8..=4), 2..24),
        r0 in prop_oneof![Just(0.0), Just(0.5), Just(1.0)],
        delta in prop_oneof![Just(0.0), Just(0.5), Just(1.5)],
        until in 1.0f64..20.0,
    ) {
        let (mut x, mut u) = (Vec::new(), Vec::new());
        let mut at = 0.0;
        for &(step, v) in &cells {
            at += f64::from(step);
            x.push(at);
            u.push(0.5 * f64::from(v));
        }
        let length = at + 1.0 + f64::from(cells[0].0);
        agree(ring(length, &x, &u), Step { r0, delta }, until);
    }
}

/// The ties of the lattice sweep exist: on this system several collisions happen at
/// one instant, and a three-body contact resolves as the order `(time, gap)` says.
#[test]
fn lattice_systems_have_simultaneous_collisions() {
    let x = [0.0, 1.0, 2.0, 4.0, 5.0, 6.0];
    let u = [1.0, 0.0, -1.0, 1.0, 0.0, -1.0];
    let law = Step {
        r0: 0.5,
        delta: 0.5,
    };
    let (log, res, _) = run(OracleEngine::new(ring(12.0, &x, &u), law), 1.0);
    res.unwrap();
    let at_one = log.iter().filter(|c| c.time == 1.0).count();
    assert!(at_one >= 4, "{log:?}");
    let order: Vec<u32> = log.iter().map(|c| c.gap).take(2).collect();
    assert_eq!(order, [0, 1]);
    agree(ring(12.0, &x, &u), law, 3.0);
}

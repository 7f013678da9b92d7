//! The sticky engine (ballistic aggregation): hand-solved cases, the wrap at `x = L`,
//! conservation laws, agreement with the brute-force inelastic engine (`engine::oracle`)
//! at `r = 0` where that is exact, and agreement aggregate by aggregate with the exact
//! convex-hull oracle (E, Rykov & Sinai 1996) on many random systems.

// Tests unwrap on fixed, valid inputs: a failure there is a test failure.
#![allow(clippy::unwrap_used)]

use granular_core::engine::sticky::{Aggregate, StickyEngine, hull};
use granular_core::engine::{Collision, Engine, EngineError, oracle::OracleEngine};
use granular_core::init::InitialState;
use granular_core::restitution::Constant;
use granular_core::ring::Ring;
use proptest::prelude::*;

fn ring(length: f64, x: &[f64], u: &[f64]) -> Ring {
    Ring::new(length, x, u).expect("valid ring")
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + a.abs().max(b.abs()))
}

fn random_ring(n: usize, seed: u64, zero_momentum: bool) -> Ring {
    InitialState {
        n,
        density: 1.0,
        zero_momentum,
    }
    .sample(seed, 0)
    .expect("ring")
}

#[test]
fn two_particles_merge_once_and_stop() {
    // L = 10, particles at 1 and 3 approaching at g = 2 meet at t = 1, x = 2, and stop
    // (total momentum 0). A single aggregate never does anything again, not even across
    // the wrap gap, which is closed by the same aggregate.
    let mut e = StickyEngine::new(ring(10.0, &[1.0, 3.0], &[1.0, -1.0]));
    let mut log: Vec<Collision> = Vec::new();
    e.advance_with(1e6, &mut log).unwrap();
    assert_eq!(log.len(), 1);
    assert_eq!(
        (log[0].time, log[0].gap, log[0].g, log[0].r),
        (1.0, 0, 2.0, 0.0)
    );
    let s = e.snapshot();
    assert_eq!(s.x, vec![2.0, 2.0]);
    assert_eq!(s.u, vec![0.0, 0.0]);
    assert_eq!(s.aggregates, Some(vec![2]));
    assert_eq!(e.counters().collisions, 1);
    assert_eq!(e.counters().inelastic, 1);
    assert_eq!(e.counters().elastic, 0);
    assert_eq!(e.energy(), 0.0);
}

#[test]
fn three_particles_chain_by_hand() {
    // x = (0, 2, 3), u = (1, 0, 0) on a long ring:
    // t = 2: 0 hits 1 at x = 2 -> mass 2, u = 1/2;
    // t = 4: the pair (at 2 + (t-2)/2) hits 2 at x = 3 -> mass 3, u = 1/3.
    let mut e = StickyEngine::new(ring(100.0, &[0.0, 2.0, 3.0], &[1.0, 0.0, 0.0]));
    let mut log: Vec<Collision> = Vec::new();
    e.advance_with(3.0, &mut log).unwrap();
    assert_eq!(e.masses(), vec![2, 1]);
    let a = e.aggregates();
    assert_eq!((a[0].first, a[1].first), (0, 2));
    assert!(close(a[0].x, 2.5, 1e-15) && a[0].u == 0.5, "{a:?}");
    e.advance_with(5.0, &mut log).unwrap();
    let times: Vec<(u32, f64)> = log.iter().map(|c| (c.gap, c.time)).collect();
    assert_eq!(times, vec![(0, 2.0), (1, 4.0)]);
    assert_eq!(log[1].g, 0.5);
    let s = e.snapshot();
    assert_eq!(s.aggregates, Some(vec![3]));
    for i in 0..3 {
        assert!(close(s.x[i], 3.0 + 1.0 / 3.0, 1e-15), "{:?}", s.x);
        assert!(close(s.u[i], 1.0 / 3.0, 1e-15));
    }
    // Energy: 1/2 at first, then 1/4 after the first merge, 1/6 after the second
    // (p^2 / 2m with p = 1); per particle divide by N = 3.
    assert!(close(e.energy(), 1.0 / 18.0, 1e-15));
}

#[test]
fn merge_across_the_wrap() {
    // L = 10: particle 2 at 9 moving right, particle 0 at 0.5 moving left; the wrap gap
    // 0.5 + 10 - 9 = 1.5 closes at speed 2 at t = 0.75, at x = 9.75 = -0.25 + L.
    // Particle 1 at rest at 5 is never reached (the pair is at rest).
    let mut e = StickyEngine::new(ring(10.0, &[0.5, 5.0, 9.0], &[-1.0, 0.0, 1.0]));
    let mut log: Vec<Collision> = Vec::new();
    e.advance_with(2.0, &mut log).unwrap();
    assert_eq!(log.len(), 1);
    assert_eq!((log[0].gap, log[0].time), (2, 0.75));
    // The aggregate holding particle 0 comes first: it is {2, 0}, then {1}.
    assert_eq!(e.masses(), vec![2, 1]);
    let a = e.aggregates();
    assert_eq!((a[0].first, a[0].mass, a[1].first), (2, 2, 1));
    assert_eq!(a[0].x, 9.75);
    let s = e.snapshot();
    assert_eq!(s.x, vec![-0.25, 5.0, 9.75]);
    assert_eq!(s.aggregates, Some(vec![2, 1]));
    // Ring order holds with the unwrapped positions: x_0 <= x_1 <= x_2 <= x_0 + L.
    assert!(s.x[0] <= s.x[1] && s.x[1] <= s.x[2] && s.x[2] <= s.x[0] + 10.0);
    // The oracle agrees.
    let o = hull::ring(&ring(10.0, &[0.5, 5.0, 9.0], &[-1.0, 0.0, 1.0]), 2.0).unwrap();
    assert_eq!(o.len(), 2);
    assert_eq!((o[0].first, o[0].mass, o[1].first, o[1].mass), (2, 2, 1, 1));
    assert!(close(o[0].x, 9.75, 1e-14) && o[0].u == 0.0, "{o:?}");
}

#[test]
fn wrapping_aggregate_keeps_moving_across_the_origin() {
    // Everything drifts left at speed 1 after the wrap merge: particle 0 at -0.25 - s,
    // particle 1 (hit later) too. Checks unwrapped positions stay continuous.
    let mut e = StickyEngine::new(ring(4.0, &[0.5, 2.0, 3.0], &[-2.0, -1.0, 0.0]));
    // Wrap gap: 0.5 + 4 - 3 = 1.5 at g = 0 - (-2) = 2 -> t = 0.75, x = 3 (= -1 + L).
    // Pair {2,0}: u = -1, same as particle 1, which therefore is never reached.
    e.advance(10.0).unwrap();
    assert_eq!(e.masses(), vec![2, 1]);
    let s = e.snapshot();
    assert!(close(s.x[0], -1.0 - 9.25, 1e-14), "{:?}", s.x);
    assert!(close(s.x[2], s.x[0] + 4.0, 1e-14));
    assert!(close(s.x[1], 2.0 - 10.0, 1e-14));
}

#[test]
fn simultaneous_triple_contact_merges_all_at_once() {
    // x = (0, 1, 2, 3), u = (1, 1, -1, -1): (1,2) meet at t = 0.5 at 1.5 and rest; then 0
    // and 3 both reach 1.5 at t = 1.5. The tie breaks by gap; the second contact is then
    // at zero gap and happens at the same time, never earlier.
    let mut e = StickyEngine::new(ring(100.0, &[0.0, 1.0, 2.0, 3.0], &[1.0, 1.0, -1.0, -1.0]));
    let mut log: Vec<Collision> = Vec::new();
    e.advance_with(2.0, &mut log).unwrap();
    let t: Vec<f64> = log.iter().map(|c| c.time).collect();
    assert_eq!(t, vec![0.5, 1.5, 1.5]);
    assert_eq!(e.masses(), vec![4]);
    let s = e.snapshot();
    assert!(s.x.iter().all(|&x| close(x, 1.5, 1e-15)), "{:?}", s.x);
    assert!(s.u.iter().all(|&u| u == 0.0));
}

#[test]
fn one_aggregate_is_the_end() {
    // A short ring with a net momentum: everything merges into one aggregate, which then
    // drifts at P/N forever with no further event.
    let r = random_ring(50, 3, false);
    let p0 = r.momentum();
    let mut e = StickyEngine::new(r);
    e.advance(1e5).unwrap();
    assert_eq!(e.masses(), vec![50]);
    assert_eq!(e.counters().collisions, 49);
    let x1 = e.aggregates()[0].x;
    e.advance(2e5).unwrap();
    assert_eq!(e.counters().collisions, 49);
    let a = e.aggregates()[0];
    assert!(close(a.u, p0 / 50.0, 1e-13));
    assert!(close(a.x - x1, 1e5 * p0 / 50.0, 1e-9));
}

#[test]
fn engine_refuses_to_go_backwards() {
    let mut e = StickyEngine::new(random_ring(10, 1, true));
    e.advance(2.0).unwrap();
    assert!(matches!(e.advance(1.0), Err(EngineError::Backwards { .. })));
}

/// Runs a sticky engine and the inelastic oracle with `r = 0` and checks that
/// they agree: valid when every contact is between two single particles.
fn agree_with_the_oracle_at_r0(r: Ring, until: f64, merges: u64) {
    let mut s = StickyEngine::new(r.clone());
    let mut i = OracleEngine::new(r, Constant { r: 0.0 });
    s.advance(until).unwrap();
    i.advance(until).unwrap();
    let (a, b) = (s.snapshot(), i.snapshot());
    for k in 0..a.len() {
        assert!(close(a.x[k], b.x[k], 1e-14), "x: {:?} vs {:?}", a.x, b.x);
        assert!(close(a.u[k], b.u[k], 1e-15), "u: {:?} vs {:?}", a.u, b.u);
    }
    assert_eq!(s.counters().collisions, merges);
    assert_eq!(i.counters().inelastic, merges);
    assert!(close(s.energy(), i.energy(), 1e-15));
}

#[test]
fn agrees_with_the_inelastic_oracle_at_r_zero() {
    // Two particles: r = 0 gives both the mean velocity at contact, exactly a merge.
    agree_with_the_oracle_at_r0(ring(10.0, &[1.0, 3.5], &[0.7, -1.3]), 20.0, 1);
    // Across the wrap.
    agree_with_the_oracle_at_r0(ring(10.0, &[0.5, 9.0], &[-0.3, 1.1]), 20.0, 1);
    // Three particles: one pair merges and rests; the third comes round the ring and
    // would hit it at t = 22.75 (gap 44.5 at t = 0.5, closing at 2), after `until`.
    agree_with_the_oracle_at_r0(ring(50.0, &[0.0, 1.0, 5.0], &[1.0, -1.0, 2.0]), 20.0, 1);
    // Four particles: two pairs merge and never meet each other.
    agree_with_the_oracle_at_r0(
        ring(100.0, &[0.0, 1.0, 10.0, 11.0], &[0.5, -0.5, 1.5, 0.5]),
        40.0,
        2,
    );
}

/// The engine's aggregates equal the oracle's: same labels and masses, positions and
/// velocities within rounding.
fn assert_same(engine: &[Aggregate], oracle: &[Aggregate], length: f64, t: f64, what: &str) {
    assert_eq!(
        engine.len(),
        oracle.len(),
        "{what}: {} aggregates vs {} from the hull",
        engine.len(),
        oracle.len()
    );
    // Positions: the engine's are built from midpoints of lazily advanced clocks, the
    // oracle's from centre-of-mass sums; both are exact up to rounding of numbers of
    // size L + |u| t.
    let xtol = 1e-11 * (length + t);
    for (k, (a, b)) in engine.iter().zip(oracle).enumerate() {
        assert_eq!(
            (a.first, a.mass),
            (b.first, b.mass),
            "{what}: aggregate {k}"
        );
        assert!(
            (a.x - b.x).abs() <= xtol,
            "{what}: aggregate {k} at {} vs {} from the hull",
            a.x,
            b.x
        );
        assert!(
            (a.u - b.u).abs() <= 1e-13,
            "{what}: aggregate {k} velocity {} vs {}",
            a.u,
            b.u
        );
    }
}

fn engine_matches_hull(n: usize, seed: u64, zero_momentum: bool, times: &[f64]) {
    let r = random_ring(n, seed, zero_momentum);
    let length = r.length();
    let mut e = StickyEngine::new(r.clone());
    for &t in times {
        e.advance(t).expect("advance");
        let oracle = hull::ring(&r, t).expect("hull");
        let what = format!("N = {n}, seed {seed}, P = 0: {zero_momentum}, t = {t}");
        assert_same(&e.aggregates(), &oracle, length, t, &what);
        let s = e.snapshot();
        assert_eq!(s.aggregates, Some(e.masses()));
    }
}

#[test]
fn engine_matches_hull_oracle_on_random_rings() {
    let times = [0.0, 0.3, 1.0, 3.0, 10.0, 30.0, 100.0, 300.0, 1000.0, 1e4];
    for &n in &[2usize, 3, 4, 7, 20, 100, 1000, 5000] {
        for seed in 0..4 {
            engine_matches_hull(n, seed, true, &times);
            engine_matches_hull(n, seed + 100, false, &times);
        }
    }
}

#[test]
fn conservation_and_order() {
    // Mass and momentum conserved; energy never increases; unwrapped ring order holds;
    // every particle of an aggregate shares its position and velocity.
    let n = 3000;
    let r = random_ring(n, 17, false);
    let length = r.length();
    let p0 = r.momentum();
    let scale: f64 = r.particles().iter().map(|p| p.u.abs()).sum();
    let mut e = StickyEngine::new(r);
    let mut e_prev = e.energy();
    for k in 0..=40 {
        let t = 0.5 * 1.3f64.powi(k);
        e.advance(t).unwrap();
        let s = e.snapshot();
        let masses = s.aggregates.clone().expect("sticky snapshots carry masses");
        assert_eq!(masses.iter().map(|&m| m as usize).sum::<usize>(), n);
        assert_eq!(masses.len(), e.len());
        assert_eq!(e.counters().collisions as usize, n - e.len());
        let p: f64 = s.u.iter().sum();
        assert!((p - p0).abs() <= 1e-12 * scale, "momentum drift {}", p - p0);
        assert!((e.momentum() - p0).abs() <= 1e-12 * scale);
        assert!(close(e.energy(), s.energy(), 1e-12));
        assert!(
            e.energy() <= e_prev * (1.0 + 1e-14),
            "energy rose at t = {t}"
        );
        e_prev = e.energy();
        for i in 0..n {
            assert!(s.gap(i) >= -1e-9 * (length + t), "order violated at {i}");
        }
        for a in e.aggregates() {
            for j in 0..a.mass as usize {
                let label = a.first as usize + j;
                let (i, x) = if label >= n {
                    (label - n, a.x - length)
                } else {
                    (label, a.x)
                };
                assert_eq!((s.x[i], s.u[i]), (x, a.u));
            }
        }
    }
}

#[test]
fn hull_on_the_line_by_hand() {
    let x = [0.0, 2.0, 3.0];
    let u = [1.0, 0.0, 0.0];
    // t = 1: nothing has met.
    let a = hull::line(&x, &u, 1.0).unwrap();
    let m: Vec<u32> = a.iter().map(|a| a.mass).collect();
    assert_eq!(m, vec![1, 1, 1]);
    assert_eq!(a[0].x, 1.0);
    // t = 2.5: {0,1} at 2 + 0.5/2 with u = 1/2; {2} at 3.
    let a = hull::line(&x, &u, 2.5).unwrap();
    assert_eq!(a.len(), 2);
    assert_eq!((a[0].first, a[0].mass, a[1].first), (0, 2, 2));
    assert!(close(a[0].x, 2.25, 1e-15) && a[0].u == 0.5);
    // Separating particles never merge.
    let a = hull::line(&[0.0, 1.0], &[-1.0, 1.0], 100.0).unwrap();
    assert_eq!(a.len(), 2);
    assert_eq!((a[0].x, a[1].x), (-100.0, 101.0));
    // Triple contact at t = 1.5 (see the engine test): at t = 1.5 and after, one
    // aggregate at rest at 1.5; just before, {0}, {1,2}, {3}.
    let x = [0.0, 1.0, 2.0, 3.0];
    let u = [1.0, 1.0, -1.0, -1.0];
    let m = |t| -> Vec<u32> {
        hull::line(&x, &u, t)
            .unwrap()
            .iter()
            .map(|a| a.mass)
            .collect()
    };
    assert_eq!(m(0.25), vec![1, 1, 1, 1]);
    assert_eq!(m(1.0), vec![1, 2, 1]);
    assert_eq!(m(1.5), vec![4]);
    let a = hull::line(&x, &u, 7.0).unwrap();
    assert!(close(a[0].x, 1.5, 1e-15) && a[0].u == 0.0);
}

#[test]
fn hull_rejects_bad_input() {
    assert_eq!(
        hull::line(&[0.0, 1.0], &[0.0], 1.0),
        Err(hull::HullError::Lengths)
    );
    assert_eq!(
        hull::line(&[1.0, 0.0], &[0.0, 0.0], 1.0),
        Err(hull::HullError::BadParticle(1))
    );
    assert!(matches!(
        hull::line(&[0.0, 1.0], &[0.0, 0.0], -1.0),
        Err(hull::HullError::BadTime(_))
    ));
    let r = random_ring(5, 0, true);
    assert!(matches!(
        hull::ring(&r, f64::NAN),
        Err(hull::HullError::BadTime(_))
    ));
}

#[test]
fn ring_hull_equals_line_hull_far_from_the_wrap() {
    // 300 particles in [0, 300) on a ring of length 3000: the wrap gap (about 2700) does
    // not close before t = 50 (|u| < 5 here), so the ring is the open line.
    let r = random_ring(300, 5, true);
    let x: Vec<f64> = r.particles().iter().map(|p| p.x).collect();
    let u: Vec<f64> = r.particles().iter().map(|p| p.u).collect();
    assert!(u.iter().all(|v| v.abs() < 5.0));
    let long = ring(3000.0, &x, &u);
    for &t in &[0.5, 5.0, 50.0] {
        let a = hull::ring(&long, t).unwrap();
        let b = hull::line(&x, &u, t).unwrap();
        assert!(a.len() > 10);
        assert_same(&a, &b, 3000.0, t, &format!("t = {t}"));
    }
}

#[test]
fn ring_hull_does_not_depend_on_where_labels_start() {
    // Relabel the ring starting from particle s (the particles before it move one length
    // on): the same aggregates, listed from the one that holds the new particle 0.
    let n = 400;
    let r = random_ring(n, 8, false);
    let length = r.length();
    let p = r.particles();
    for &s in &[1usize, 37, 399] {
        let x: Vec<f64> = (0..n)
            .map(|i| {
                let j = (i + s) % n;
                p[j].x + if i + s >= n { length } else { 0.0 }
            })
            .collect();
        let u: Vec<f64> = (0..n).map(|i| p[(i + s) % n].u).collect();
        let rotated = ring(length, &x, &u);
        for &t in &[1.0, 20.0, 400.0] {
            let a = hull::ring(&r, t).unwrap();
            let b = hull::ring(&rotated, t).unwrap();
            let total: u32 = b.iter().map(|a| a.mass).sum();
            assert_eq!(total as usize, n);
            // Old label of each aggregate's first particle, as a set of (label, mass).
            let mut old: Vec<(u32, u32)> = a.iter().map(|a| (a.first, a.mass)).collect();
            let mut new: Vec<(u32, u32)> = b
                .iter()
                .map(|b| (((b.first as usize + s) % n) as u32, b.mass))
                .collect();
            old.sort_unstable();
            new.sort_unstable();
            assert_eq!(old, new, "s = {s}, t = {t}");
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, .. ProptestConfig::default() })]

    #[test]
    fn engine_matches_hull_on_small_systems(
        n in 2usize..60, seed in 0u64..1_000_000, zero in any::<bool>(),
        t1 in 0.0f64..5.0, t2 in 0.0f64..200.0,
    ) {
        let (a, b) = if t1 <= t2 { (t1, t2) } else { (t2, t1) };
        engine_matches_hull(n, seed, zero, &[a, b]);
    }
}

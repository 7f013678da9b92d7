//! The hybrid engine: the fast engine while trains are short, the ghost engine after.
//!
//! The ghost engine ([`super::ghost`]) executes one event per train boundary that is
//! crossed, the fast engine one per collision. Early in a run the elastic trains are a
//! few particles long, a boundary event saves few collisions and costs more than the
//! collisions it replaces; late they are hundreds long and the ghost engine is the
//! faster. What the ghost engine's time goes into is mostly the inelastic collisions
//! (each costs it 30-40 collisions of the fast engine) and the events at train
//! boundaries, so the hybrid engine runs the fast engine and, at fixed check times
//! (eight per doubling of `t`, from `t = 1`), looks at the fraction of the collisions
//! since the previous check that were inelastic and at the trains the ghost engine
//! would cut the ring into (an `O(N)` scan of the velocities); once the fraction is at
//! most [`Handoff::inelastic_fraction`] and their mean length at least
//! [`Handoff::mean_train`], it hands the exact state over (particles as the fast engine
//! left them, the time, the collision counts) to [`GhostEngine::from_state`] and goes
//! on with it. The check times and the rule depend only on the state and the counts,
//! never on how `advance` is sliced, so the engine is deterministic.
//!
//! The hand-off changes nothing physical: both engines are exact, and from the
//! hand-off on the trajectory is the ghost engine's (its arithmetic differs from the
//! fast engine's, so a chaotic system then parts from the fast engine's trajectory as two
//! differently rounded engines do). The default fraction is where handing over cost
//! least in whole runs at the paper's smallest and largest delta alike
//! (`docs/performance.md`, "The ghost engine", fourth round).

use super::fast::FastEngine;
use super::ghost::GhostEngine;
use super::{Counters, Engine, EngineError, EventSink};
use crate::restitution::Restitution;
use crate::ring::{Ring, Snapshot};

/// When to hand over from the fast engine to the ghost engine: at the first check time
/// at which both conditions hold.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Handoff {
    /// The mean length of the elastic trains (particles per train, trains cut greedily
    /// from particle 0 with the law's elastic window) is at least this.
    pub mean_train: f64,
    /// At most this fraction of the collisions since the previous check time were
    /// inelastic (none since then: the condition does not hold).
    pub inelastic_fraction: f64,
}

impl Default for Handoff {
    fn default() -> Self {
        Handoff {
            mean_train: DEFAULT_MEAN_TRAIN,
            inelastic_fraction: DEFAULT_INELASTIC_FRACTION,
        }
    }
}

/// The default [`Handoff::mean_train`]: a floor, below the trains of the hand-off the
/// default fraction gives on the paper's system.
pub const DEFAULT_MEAN_TRAIN: f64 = 40.0;

/// The default [`Handoff::inelastic_fraction`]: where handing over costs least on the
/// paper's system, for `delta = 0.001` and `0.008` alike (measured,
/// `docs/performance.md`, "The ghost engine", fourth round); at equal mean train length
/// the smaller `delta` has the larger fraction, which a rule on train lengths alone
/// missed.
pub const DEFAULT_INELASTIC_FRACTION: f64 = 0.022;

/// The mean number of particles per elastic train of velocities `u` (in ring order) for
/// the window `w`: `u.len()` divided by the number of maximal stretches, cut greedily
/// from the first particle, whose velocities span at most `w`.
#[must_use]
pub fn mean_train(u: impl Iterator<Item = f64>, w: f64) -> f64 {
    let (mut n, mut trains) = (0usize, 0usize);
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in u {
        let (l, h) = (lo.min(v), hi.max(v));
        if trains == 0 || h - l > w {
            trains += 1;
            (lo, hi) = (v, v);
        } else {
            (lo, hi) = (l, h);
        }
        n += 1;
    }
    n as f64 / trains.max(1) as f64
}

#[derive(Debug, Clone)]
enum Inner<R> {
    Fast(FastEngine<R>),
    Ghost(Box<GhostEngine<R>>),
}

/// The hybrid engine (see the module docs).
#[derive(Debug, Clone)]
pub struct HybridEngine<R> {
    inner: Inner<R>,
    law: R,
    length: f64,
    rule: Handoff,
    /// Index of the next check time `2^(k/8)`.
    check: u32,
    /// Events the fast engine executed before the hand-off.
    fast_events: u64,
    /// Collisions and inelastic collisions at the previous check time.
    checked: (u64, u64),
    handed_at: Option<f64>,
}

/// The `k`-th check time, `2^(k/8)`.
fn check_time(k: u32) -> f64 {
    (f64::from(k) / 8.0).exp2()
}

impl<R: Restitution> HybridEngine<R> {
    /// An engine at time 0 (all particles stamped at time 0) with the default rule.
    #[must_use]
    pub fn new(ring: Ring, law: R) -> Self {
        Self::with_handoff(ring, law, Handoff::default())
    }

    /// An engine at time 0 that hands over by `rule`.
    #[must_use]
    pub fn with_handoff(ring: Ring, law: R, rule: Handoff) -> Self {
        HybridEngine {
            length: ring.length(),
            inner: Inner::Fast(FastEngine::new(ring, law)),
            law,
            rule,
            check: 0,
            fast_events: 0,
            checked: (0, 0),
            handed_at: None,
        }
    }

    /// The time of the hand-off to the ghost engine, once it happened.
    #[must_use]
    pub fn handed_at(&self) -> Option<f64> {
        self.handed_at
    }

    /// The ghost engine, once handed over (for its statistics).
    #[must_use]
    pub fn ghost(&self) -> Option<&GhostEngine<R>> {
        match &self.inner {
            Inner::Ghost(g) => Some(g),
            Inner::Fast(_) => None,
        }
    }

    /// Hands over to the ghost engine if the rule says so (called at a check time).
    fn consider(&mut self) {
        let Inner::Fast(fast) = &self.inner else {
            return;
        };
        let c = fast.counters();
        let (collisions, inelastic) = (c.collisions - self.checked.0, c.inelastic - self.checked.1);
        self.checked = (c.collisions, c.inelastic);
        // no collisions since the last check: the condition does not hold (nor does a
        // NaN fraction)
        let few = inelastic as f64 <= self.rule.inelastic_fraction * collisions as f64;
        if collisions == 0 || !few {
            return;
        }
        let w = self.law.elastic_up_to();
        if mean_train(fast.particles().iter().map(|p| p.u), w) < self.rule.mean_train {
            return;
        }
        let now = fast.now();
        let ring = Ring::from_parts(self.length, fast.particles().to_vec());
        self.fast_events = fast.events();
        self.inner = Inner::Ghost(Box::new(GhostEngine::from_state(
            ring,
            now,
            fast.counters(),
            self.law,
        )));
        self.handed_at = Some(now);
    }
}

impl<R: Restitution> Engine for HybridEngine<R> {
    fn name(&self) -> &'static str {
        "hybrid"
    }

    fn now(&self) -> f64 {
        match &self.inner {
            Inner::Fast(f) => f.now(),
            Inner::Ghost(g) => g.now(),
        }
    }

    fn advance_with<S: EventSink>(&mut self, until: f64, sink: &mut S) -> Result<(), EngineError> {
        EngineError::check_forward(self.now(), until)?;
        loop {
            match &mut self.inner {
                Inner::Ghost(g) => return g.advance_with(until, sink),
                Inner::Fast(f) => {
                    // past the last finite check time (`2^1024`), no more checks:
                    // without this, `until = +inf` on a gas with no events left would
                    // check forever
                    let t = check_time(self.check);
                    if t > until || t == f64::INFINITY {
                        return f.advance_with(until, sink);
                    }
                    if t > f.now() {
                        f.advance_with(t, sink)?;
                    }
                    self.check += 1;
                    self.consider();
                }
            }
        }
    }

    fn snapshot(&self) -> Snapshot {
        match &self.inner {
            Inner::Fast(f) => f.snapshot(),
            Inner::Ghost(g) => g.snapshot(),
        }
    }

    fn counters(&self) -> Counters {
        match &self.inner {
            Inner::Fast(f) => f.counters(),
            Inner::Ghost(g) => g.counters(),
        }
    }

    fn events(&self) -> u64 {
        match &self.inner {
            Inner::Fast(f) => f.events(),
            Inner::Ghost(g) => self.fast_events + g.events(),
        }
    }

    fn state_bytes(&self) -> usize {
        std::mem::size_of_val(self)
            + match &self.inner {
                Inner::Fast(f) => f.state_bytes(),
                Inner::Ghost(g) => g.state_bytes(),
            }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::init::InitialState;
    use crate::restitution::{Constant, Step};

    #[test]
    fn mean_train_of_a_few_velocities() {
        assert_eq!(
            mean_train([0.0, 0.1, 0.5, 0.55, 2.0].into_iter(), 0.2),
            5.0 / 3.0
        );
        assert_eq!(mean_train([1.0, 2.0].into_iter(), f64::INFINITY), 2.0);
        assert_eq!(mean_train([1.0, 2.0].into_iter(), 0.0), 1.0);
    }

    /// The system of the hand-off tests: N = 3000, a wide elastic window.
    fn system() -> (Ring, Step) {
        let ring = InitialState {
            n: 3000,
            density: 1.0,
            zero_momentum: true,
        }
        .sample(2, 0)
        .unwrap();
        (
            ring,
            Step {
                r0: 0.1,
                delta: 0.02,
            },
        )
    }

    /// It hands over once the trains are long, and the slicing of `advance` changes
    /// nothing: the same hand-off time and the same state.
    #[test]
    fn hands_over_once_and_independently_of_slicing() {
        let (ring, law) = system();
        let rule = Handoff {
            mean_train: 8.0,
            inelastic_fraction: 1.0,
        };
        let mut a = HybridEngine::with_handoff(ring.clone(), law, rule);
        let mut b = HybridEngine::with_handoff(ring, law, rule);
        a.advance(60.0).unwrap();
        for k in 1..=37 {
            b.advance(60.0 * f64::from(k) / 37.0).unwrap();
        }
        let t = a.handed_at().expect("handed over");
        assert!(t > 1.0 && t < 60.0);
        assert_eq!(b.handed_at(), Some(t));
        assert_eq!(a.counters(), b.counters());
        assert_eq!(a.snapshot(), b.snapshot());
        assert!(a.ghost().is_some());
        assert!(a.events() < a.counters().collisions);
    }

    /// The inelastic fraction holds the hand-off back past the mean-train rule alone, and
    /// it too is independent of the slicing.
    #[test]
    fn inelastic_fraction_holds_the_handoff_back() {
        let (ring, law) = system();
        let by_trains = Handoff {
            mean_train: 8.0,
            inelastic_fraction: 1.0,
        };
        let both = Handoff {
            mean_train: 8.0,
            inelastic_fraction: 0.05,
        };
        let mut a = HybridEngine::with_handoff(ring.clone(), law, by_trains);
        let mut b = HybridEngine::with_handoff(ring.clone(), law, both);
        let mut c = HybridEngine::with_handoff(ring, law, both);
        a.advance(200.0).unwrap();
        b.advance(200.0).unwrap();
        for k in 1..=41 {
            c.advance(200.0 * f64::from(k) / 41.0).unwrap();
        }
        let (ta, tb) = (a.handed_at().unwrap(), b.handed_at().expect("handed over"));
        assert!(tb > ta, "{ta} {tb}");
        assert_eq!(c.handed_at(), Some(tb));
        assert_eq!(b.counters(), c.counters());
        assert_eq!(b.snapshot(), c.snapshot());
    }

    /// No collisions between two checks: the fraction `0 / 0` does not let it hand
    /// over, though the one train spans the whole ring.
    #[test]
    fn no_collisions_no_handoff() {
        use crate::ring::Particle;
        let particles = (0..100)
            .map(|i| Particle {
                x: f64::from(i),
                u: 0.5,
                t: 0.0,
            })
            .collect();
        let ring = Ring::from_parts(100.0, particles);
        let law = Step {
            r0: 0.1,
            delta: 0.01,
        };
        let mut e = HybridEngine::new(ring, law);
        e.advance(300.0).unwrap();
        assert_eq!(e.counters().collisions, 0);
        assert_eq!(e.handed_at(), None);
    }

    /// No elastic window: trains are single particles and it never hands over.
    #[test]
    fn no_window_never_hands_over() {
        let ring = InitialState {
            n: 200,
            density: 1.0,
            zero_momentum: true,
        }
        .sample(2, 1)
        .unwrap();
        let mut e = HybridEngine::new(ring, Constant { r: 0.9 });
        e.advance(3.0).unwrap();
        assert_eq!(e.handed_at(), None);
        assert_eq!(e.events(), e.counters().collisions);
    }
}

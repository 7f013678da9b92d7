//! Exact event-driven dynamics on the ring.
//!
//! Every engine follows the same two steps per event, and shares the code for them:
//! [`predict`] computes when one gap closes, [`execute`] carries out the collision with
//! the kernel of [`crate::collision`]. What differs between engines is only how the next
//! event is found:
//!
//! - [`oracle::OracleEngine`]: no queue; every gap scanned for the earliest collision,
//!   `O(N)` per event. Obviously right and slow: the tests' independent reference.
//! - [`heap::HeapEngine`]: a binary heap with lazy invalidation, written plainly, as
//!   anyone would write it: the yardstick that speed-ups are quoted against. Generic
//!   over how the heap compares entries: `heap` ([`heap::Plain`]) and `reference`
//!   ([`heap::ReferenceEngine`], a total order), the same events either way.
//! - [`fast::FastEngine`]: one event slot per gap in a tournament tree; the three gaps a
//!   collision changes are updated together.
//! - [`runs::RunsEngine`]: the pass-through picture; groups particles whose velocities
//!   fit in the elastic window into runs and executes only the collisions between runs,
//!   counting the ones inside exactly. Same physics, different rounding.
//! - [`ghost::GhostEngine`]: the runs of the runs engine with kinetic envelopes, so an
//!   event costs `O(log m)` in the run size `m` instead of `O(m)`.
//! - [`hybrid::HybridEngine`]: the fast engine until the runs are long, then the ghost
//!   engine from the fast engine's exact state.
//! - [`sticky::StickyEngine`]: ballistic aggregation (merging aggregates).
//! - [`soft::SoftEngine`]: not event-driven: soft contacts integrated in time steps,
//!   for restitution laws the others cannot run (`chi < 1`). Same engine interface.
//!
//! **What agrees with what.** Every event-driven engine orders events by `(time, gap)`,
//! the earliest first and ties to the smaller gap, and predicts a gap when one of its
//! particles has just collided. So the oracle, the heap engines and the fast engine
//! execute the same collisions in the same order with the same operands: they agree
//! event by event, bit for bit, simultaneous collisions included (`tests/engines.rs`),
//! and so does the hybrid engine up to its hand-off. The runs and ghost engines (and
//! the hybrid engine after its hand-off) count the collisions inside an elastic stretch
//! without executing them, so their rounding differs: they agree on the collision
//! counts exactly, on the state to rounding, and on the inelastic collisions one by one
//! (`tests/ghost.rs`), for as long as the dynamics does not amplify the rounding.
//! Numerical robustness: a gap that rounding drove to zero or below and is closing
//! collides at once (at the current time, never earlier); a gap that is opening is
//! never scheduled.

pub mod fast;
pub mod ghost;
pub mod heap;
pub mod hybrid;
pub mod oracle;
pub mod runs;
pub mod soft;
pub mod sticky;
pub mod throughput;

use crate::restitution::{Law, LawVisitor, Restitution};
use crate::ring::{Particle, Ring, Snapshot};
use serde::{Deserialize, Serialize};

/// One executed collision.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Collision {
    /// Time of the collision.
    pub time: f64,
    /// The gap that closed: between particle `gap` and particle `(gap + 1) % N`.
    pub gap: u32,
    /// Approach speed `g > 0`.
    pub g: f64,
    /// Coefficient of restitution used.
    pub r: f64,
}

/// Receives every collision an engine executes (for tests and event logs). The unit type
/// ignores them at no cost.
pub trait EventSink {
    /// Whether the sink looks at events at all (engines that must do extra work to list
    /// them skip it when it does not).
    const WANTS_EVENTS: bool = true;
    /// Called after each collision.
    fn collision(&mut self, event: &Collision);
}

impl EventSink for () {
    const WANTS_EVENTS: bool = false;
    #[inline(always)]
    fn collision(&mut self, _event: &Collision) {}
}

impl EventSink for Vec<Collision> {
    fn collision(&mut self, event: &Collision) {
        self.push(*event);
    }
}

/// Cumulative collision counts of one realization.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Counters {
    /// All collisions (for the sticky gas: merges).
    pub collisions: u64,
    /// Collisions with `r = 1`.
    pub elastic: u64,
    /// Collisions with `r < 1`.
    pub inelastic: u64,
}

impl Counters {
    #[inline(always)]
    fn count(&mut self, r: f64) {
        self.collisions += 1;
        if r == 1.0 {
            self.elastic += 1;
        } else {
            self.inelastic += 1;
        }
    }
}

/// An engine that cannot go on.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EngineError {
    /// Inelastic collapse: collisions pile up while time stands still.
    #[error(
        "inelastic collapse at t = {time}: {events} collisions without time advancing \
         (use a restitution law that becomes elastic at small approach speed, e.g. step with delta > 0)"
    )]
    Collapse {
        /// Time at which the dynamics stalled.
        time: f64,
        /// Number of collisions executed while stalled.
        events: u64,
    },
    /// Soft contacts: two particles would pass through each other (their overlap
    /// reached the diameter, or the state is no longer finite).
    #[error(
        "particle {gap} and its right neighbour would pass through each other at t = {time} \
         (overlap {overlap} >= diameter {diameter}): enlarge the diameter, stiffen the contact \
         (shorter contact_time) or take more steps_per_contact"
    )]
    PassThrough {
        /// Time at which it was detected.
        time: f64,
        /// The gap (between particle `gap` and the next).
        gap: u32,
        /// Its overlap.
        overlap: f64,
        /// The particles' diameter.
        diameter: f64,
    },
    /// A time-stepped engine was asked to advance to `t = +inf`.
    #[error("the {engine} engine steps in time and cannot advance to t = inf: give a finite time")]
    Unbounded {
        /// The engine's name.
        engine: &'static str,
    },
    /// An engine was asked to go back in time.
    #[error("cannot advance from t = {now} back to t = {target}")]
    Backwards {
        /// Current time.
        now: f64,
        /// Requested time.
        target: f64,
    },
    /// An engine was asked to advance to `t = NaN`.
    #[error("cannot advance from t = {now} to t = NaN: need a time")]
    NotATime {
        /// Current time.
        now: f64,
    },
}

impl EngineError {
    /// The engines' first step: `Err(Backwards)` if `until` is before `now`,
    /// `Err(NotATime)` if it is NaN (which some engines' loops would read as "no limit",
    /// and every engine would take as its new time).
    pub(crate) fn check_forward(now: f64, until: f64) -> Result<(), EngineError> {
        if until.is_nan() {
            Err(EngineError::NotATime { now })
        } else if until < now {
            Err(EngineError::Backwards { now, target: until })
        } else {
            Ok(())
        }
    }
}

/// Whether an event predicted at `time` is due in `advance_with(until)` for engines
/// whose queue holds `+inf` for "never" (fast, runs): `time <= until`, never `+inf`
/// (not even for `until = +inf`), and nothing for a NaN `until`.
#[inline(always)]
#[must_use]
pub(crate) fn due(time: f64, until: f64) -> bool {
    time <= until && time != f64::INFINITY
}

/// An event-driven engine for the gas on a ring.
pub trait Engine {
    /// Short name (`reference`, `heap`, `fast`, `runs`, `sticky`).
    fn name(&self) -> &'static str;
    /// Time up to which all events have been executed.
    fn now(&self) -> f64;
    /// Executes every event with time `<= until`, reporting each to `sink`.
    fn advance_with<S: EventSink>(&mut self, until: f64, sink: &mut S) -> Result<(), EngineError>;
    /// Executes every event with time `<= until`.
    fn advance(&mut self, until: f64) -> Result<(), EngineError> {
        self.advance_with(until, &mut ())
    }
    /// Positions and velocities at the current time [`Engine::now`]; changes nothing.
    fn snapshot(&self) -> Snapshot;
    /// Collision counts so far.
    fn counters(&self) -> Counters;
    /// Kinetic energy per particle.
    fn energy(&self) -> f64 {
        self.snapshot().energy()
    }
    /// Events the engine has processed so far. For an engine that executes every
    /// collision this is `counters().collisions` (the default); an engine that accounts
    /// for some collisions without executing them one by one reports fewer.
    fn events(&self) -> u64 {
        self.counters().collisions
    }
    /// Bytes of memory the engine's state holds (the struct and its heap buffers, by
    /// capacity). The default counts only the struct itself; engines with heap storage
    /// override it.
    fn state_bytes(&self) -> usize {
        std::mem::size_of_val(self)
    }
}

/// Which engine to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum EngineKind {
    /// The binary-heap reference engine.
    Reference,
    /// The straightforward binary-heap engine (the benchmarks' baseline).
    Heap,
    /// The tournament-tree engine.
    Fast,
    /// The elastic-runs engine.
    Runs,
    /// The ghost engine (runs with kinetic envelopes).
    Ghost,
    /// The fast engine while runs are short, then the ghost engine (the default: the
    /// fastest exact engine over a whole run).
    #[default]
    Hybrid,
    /// Soft contacts in time steps (for `law = "soft"` only).
    Soft,
}

impl EngineKind {
    /// Every engine, in the order help texts and messages list them. A new engine is a
    /// variant, its [`EngineKind::name`], an entry here and an arm in
    /// [`EngineKind::build`]; command lines and configurations take it from there.
    pub const ALL: &'static [EngineKind] = &[
        EngineKind::Reference,
        EngineKind::Heap,
        EngineKind::Fast,
        EngineKind::Runs,
        EngineKind::Ghost,
        EngineKind::Hybrid,
        EngineKind::Soft,
    ];

    /// The name used on the command line and in files.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            EngineKind::Reference => "reference",
            EngineKind::Heap => "heap",
            EngineKind::Fast => "fast",
            EngineKind::Runs => "runs",
            EngineKind::Ghost => "ghost",
            EngineKind::Hybrid => "hybrid",
            EngineKind::Soft => "soft",
        }
    }

    /// The names of all engines in words: `reference, heap, fast, runs, ghost, hybrid or soft`.
    #[must_use]
    pub fn names() -> String {
        let names: Vec<&str> = Self::ALL.iter().map(|k| k.name()).collect();
        match names.split_last() {
            Some((last, [])) => (*last).to_string(),
            Some((last, rest)) => format!("{} or {last}", rest.join(", ")),
            None => String::new(),
        }
    }

    /// Builds this engine on `ring` with the concrete law `law` and hands it to
    /// `visitor`, so the engine is monomorphized for the law. The one place that maps
    /// an engine name to its type. The soft engine runs no restitution law (it runs
    /// contact forces; see [`EngineKind::build_for`]).
    pub fn build<R: Restitution, V: EngineVisitor>(
        self,
        ring: Ring,
        law: R,
        visitor: V,
    ) -> Result<V::Output, BuildError> {
        Ok(match self {
            EngineKind::Reference => visitor.visit(heap::ReferenceEngine::with_order(ring, law)),
            EngineKind::Heap => visitor.visit(heap::HeapEngine::new(ring, law)),
            EngineKind::Fast => visitor.visit(fast::FastEngine::new(ring, law)),
            EngineKind::Runs => visitor.visit(runs::RunsEngine::new(ring, law)),
            EngineKind::Ghost => visitor.visit(ghost::GhostEngine::new(ring, law)),
            EngineKind::Hybrid => visitor.visit(hybrid::HybridEngine::new(ring, law)),
            EngineKind::Soft => {
                return Err(BuildError::Unsupported {
                    engine: self.name(),
                    law: format!("{law:?}"),
                });
            }
        })
    }

    /// [`EngineKind::build`] for a law a configuration names: the sticky gas gets its
    /// own aggregation engine whatever the kind, the soft law the soft engine (and only
    /// it). An error for a law this engine cannot run.
    pub fn build_for<V: EngineVisitor>(
        self,
        ring: Ring,
        law: &Law,
        visitor: V,
    ) -> Result<V::Output, BuildError> {
        struct Concrete<V> {
            kind: EngineKind,
            ring: Ring,
            visitor: V,
        }
        impl<V: EngineVisitor> LawVisitor for Concrete<V> {
            type Output = Result<V::Output, BuildError>;
            fn visit<R: Restitution>(self, law: R) -> Self::Output {
                self.kind.build(self.ring, law, self.visitor)
            }
        }
        let unsupported = || BuildError::Unsupported {
            engine: self.name(),
            law: law.label(),
        };
        match law {
            Law::Sticky => Ok(visitor.visit(sticky::StickyEngine::new(ring))),
            Law::Soft(soft) if self == EngineKind::Soft => {
                match soft::SoftEngine::new(ring, *soft) {
                    Ok(engine) => Ok(visitor.visit(engine)),
                    Err(e) => Err(BuildError::Contact {
                        law: law.label(),
                        reason: e.to_string(),
                    }),
                }
            }
            _ => law
                .visit(Concrete {
                    kind: self,
                    ring,
                    visitor,
                })
                .unwrap_or_else(|| Err(unsupported())),
        }
    }
}

/// Why [`EngineKind::build_for`] built no engine.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BuildError {
    /// The engine does not run this law (the soft engine runs only `law = "soft"`, the
    /// event-driven engines every other law).
    #[error("the {engine} engine cannot run law {law}")]
    Unsupported {
        /// The engine's name.
        engine: &'static str,
        /// The law's label.
        law: String,
    },
    /// The soft contact law could not be set up.
    #[error("{law}: {reason}")]
    Contact {
        /// The law's label.
        law: String,
        /// What is wrong with it.
        reason: String,
    },
}

/// Something to do with an engine once it is built; see [`EngineKind::build`].
pub trait EngineVisitor {
    /// What the visit returns.
    type Output;
    /// Called with the engine.
    fn visit<E: Engine + Send + 'static>(self, engine: E) -> Self::Output;
}

impl std::str::FromStr for EngineKind {
    type Err = String;
    /// An engine by its [`EngineKind::name`].
    ///
    /// ```
    /// use granular_core::engine::EngineKind;
    /// assert_eq!("runs".parse::<EngineKind>(), Ok(EngineKind::Runs));
    /// assert_eq!(
    ///     "warp".parse::<EngineKind>().unwrap_err(),
    ///     "unknown engine 'warp' (expected reference, heap, fast, runs, ghost, hybrid or soft)"
    /// );
    /// ```
    fn from_str(s: &str) -> Result<Self, String> {
        Self::ALL
            .iter()
            .copied()
            .find(|k| k.name() == s)
            .ok_or_else(|| format!("unknown engine '{s}' (expected {})", Self::names()))
    }
}

/// Time at which the gap between `left` and `right` closes, computed at time `now` (no
/// particle is stamped later than `now`). `offset` is `L` for the gap that wraps around
/// the ring and 0 otherwise. Returns `f64::INFINITY` if the gap is not closing, and `now`
/// if it is closing but rounding has already made it zero or negative.
#[inline(always)]
#[must_use]
#[allow(clippy::neg_cmp_op_on_partial_ord)] // `!(g > 0)`: a NaN approach speed never closes
pub fn predict(left: &Particle, right: &Particle, offset: f64, now: f64) -> f64 {
    let g = left.u - right.u;
    if !(g > 0.0) {
        return f64::INFINITY;
    }
    let gap = (right.at(now) + offset) - left.at(now);
    if gap <= 0.0 { now } else { now + gap / g }
}

/// Executes the collision of `left` and `right` at time `time`: both are advanced to
/// the meeting point (the midpoint of their computed positions, so the gap is exactly
/// zero afterwards) and their velocities set by [`crate::collision::collide`] with the
/// law's coefficient. Returns the event (with `gap` left for the caller to fill).
#[inline(always)]
pub fn execute<R: Restitution>(
    left: &mut Particle,
    right: &mut Particle,
    offset: f64,
    time: f64,
    law: &R,
) -> Collision {
    let meet = 0.5 * (left.at(time) + (right.at(time) + offset));
    let g = left.u - right.u;
    let r = law.coefficient(g);
    let (ul, ur) = crate::collision::collide(left.u, right.u, r);
    *left = Particle {
        x: meet,
        u: ul,
        t: time,
    };
    *right = Particle {
        x: meet - offset,
        u: ur,
        t: time,
    };
    Collision { time, gap: 0, g, r }
}

/// The gaps whose prediction changes when gap `k` collides: `k-1, k, k+1` modulo `n`,
/// without repeats (for `n = 2` the two gaps).
#[inline(always)]
#[must_use]
pub fn touched_gaps(k: usize, n: usize) -> ([usize; 3], usize) {
    let prev = if k == 0 { n - 1 } else { k - 1 };
    let next = if k + 1 == n { 0 } else { k + 1 };
    if n == 2 {
        ([k, next, next], 2)
    } else {
        ([prev, k, next], 3)
    }
}

/// The two particles of gap `k` and the offset to add to the right one's position.
#[inline(always)]
#[must_use]
pub fn gap_particles(k: usize, n: usize, length: f64) -> (usize, usize, f64) {
    if k + 1 == n {
        (k, 0, length)
    } else {
        (k, k + 1, 0.0)
    }
}

/// Detects inelastic collapse: too many consecutive collisions at which time does not
/// advance (in floating point). A healthy gas sees at most a handful in a row; a
/// collapsing cluster sees an unbounded number, so the engine stops after `limit`.
#[derive(Debug, Clone, Copy)]
pub struct CollapseGuard {
    last: f64,
    stalled: u64,
    limit: u64,
}

impl CollapseGuard {
    /// A guard for `n` particles: at most `max(10_000, 10 n)` collisions in a row without
    /// time advancing.
    #[must_use]
    pub fn new(n: usize) -> Self {
        CollapseGuard {
            last: 0.0,
            stalled: 0,
            limit: (10 * n as u64).max(10_000),
        }
    }

    /// Records an event at `time`.
    #[inline(always)]
    pub fn check(&mut self, time: f64) -> Result<(), EngineError> {
        if time > self.last {
            self.last = time;
            self.stalled = 0;
            Ok(())
        } else {
            self.stalled += 1;
            if self.stalled > self.limit {
                Err(EngineError::Collapse {
                    time,
                    events: self.stalled,
                })
            } else {
                Ok(())
            }
        }
    }
}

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
//! - [`ghost::GhostEngine`]: the pass-through picture; groups particles whose
//!   velocities fit in the elastic window into trains, executes only the collisions
//!   between trains and counts the ones inside exactly, with kinetic envelopes so that
//!   an event costs `O(log m)` in the train size `m`.
//! - [`hybrid::HybridEngine`]: the fast engine until the trains are long, then the ghost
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
//! and so does the hybrid engine up to its hand-off. The ghost engine (and the hybrid
//! engine after its hand-off) counts the collisions inside a train without executing
//! them, so its rounding differs: it agrees with the others on the collision counts
//! exactly, on the state to rounding, and on the inelastic collisions one by one
//! (`tests/ghost.rs`), for as long as the dynamics does not amplify the rounding.
//! Numerical robustness: a gap that rounding drove to zero or below and is closing
//! collides at once (at the current time, never earlier); a gap that is opening is
//! never scheduled.

pub mod fast;
pub mod ghost;
pub mod heap;
pub mod hybrid;
mod kind;
pub mod oracle;
pub mod soft;
pub mod sticky;
pub mod throughput;

pub use kind::{BuildError, EngineKind, EngineVisitor};

use crate::restitution::Restitution;
use crate::ring::{Particle, Snapshot};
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
    /// For a law that is elastic at rest the guard allows `N^2` collisions at one time,
    /// so meeting it there means a cluster below the resolution of positions that does
    /// not resolve (see [`CollapseGuard`]).
    #[error("{}", collapse_message(*.time, *.events, *.elastic_at_rest))]
    Collapse {
        /// Time at which the dynamics stalled.
        time: f64,
        /// Number of collisions executed while stalled.
        events: u64,
        /// Whether the law is elastic at rest ([`Restitution::elastic_at_rest`]).
        elastic_at_rest: bool,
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

/// Whether an event predicted at `time` is due in `advance_with(until)`, for engines
/// whose queue holds `+inf` for "never": `time <= until`, never `+inf` (not even for
/// `until = +inf`), and nothing for a NaN `until`.
#[inline(always)]
#[must_use]
pub(crate) fn due(time: f64, until: f64) -> bool {
    time <= until && time != f64::INFINITY
}

/// An event-driven engine for the gas on a ring.
pub trait Engine {
    /// Short name: `oracle`, `reference`, `heap`, `fast`, `ghost`, `hybrid`, `sticky` or
    /// `soft` (for the engines an [`EngineKind`] builds, its [`EngineKind::name`]; the
    /// oracle is no kind, the sticky engine runs the sticky gas whatever the kind).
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

/// The one-line message of [`EngineError::Collapse`].
fn collapse_message(time: f64, events: u64, elastic_at_rest: bool) -> String {
    if elastic_at_rest {
        format!(
            "time stands still at t = {time}: {events} collisions at one floating-point time \
             without resolving (a cluster compressed below the floating-point resolution of \
             positions, or inelastic collapse: a law with 1 - r ~ g^chi, chi < 1, needs the \
             soft engine)"
        )
    } else {
        format!(
            "inelastic collapse at t = {time}: {events} collisions without time advancing \
             (use a restitution law that becomes elastic at small approach speed, e.g. step \
             with delta > 0)"
        )
    }
}

/// Detects inelastic collapse: too many consecutive collisions at which time does not
/// advance (in floating point). A healthy gas sees at most a handful in a row; a
/// collapsing cluster sees an unbounded number, so the engine stops after `limit`.
///
/// Time also stands still, without any collapse, when a cluster has been compressed
/// below the floating-point resolution of positions (about `1.8e-12` at `x ~ 10^4`):
/// its particles sit at one computed position, every gap inside it is zero, and its
/// collisions are executed one after another at one floating-point time (their real
/// order is set by sub-resolution gaps, so it is the engine's tie-break). The smooth law
/// does this at late times (at `N = 20000`, `r0 = 0.1`, `delta = 0.004`, `chi = 2`,
/// clusters of 160 particles or so near `t = 3306` hold time still for up to 389519
/// collisions in a row). For a law that is elastic at rest
/// ([`Restitution::elastic_at_rest`]) such a run ends (an elastic point cluster of `k`
/// particles needs at most `k (k - 1) / 2` collisions; a nearly elastic one more, but
/// finitely many), so the guard allows
/// `max(10_000, N^2)` collisions in a row for it; for a law that is not (a constant `r <
/// 1`), `max(10_000, 10 N)`.
#[derive(Debug, Clone, Copy)]
pub struct CollapseGuard {
    last: f64,
    stalled: u64,
    limit: u64,
    elastic_at_rest: bool,
}

impl CollapseGuard {
    /// A guard for `n` particles under a law that is (`elastic_at_rest`) or is not
    /// elastic as the approach speed goes to zero: at most `max(10_000, n^2)` or
    /// `max(10_000, 10 n)` collisions in a row without time advancing.
    #[must_use]
    pub fn new(n: usize, elastic_at_rest: bool) -> Self {
        let n = n as u64;
        let limit = if elastic_at_rest {
            n.saturating_mul(n)
        } else {
            n.saturating_mul(10)
        };
        CollapseGuard {
            last: 0.0,
            stalled: 0,
            limit: limit.max(10_000),
            elastic_at_rest,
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
                    elastic_at_rest: self.elastic_at_rest,
                })
            } else {
                Ok(())
            }
        }
    }
}

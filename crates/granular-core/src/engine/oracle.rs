//! The oracle: the next collision found by scanning every gap, `O(N)` per event.
//!
//! No event queue at all. Before each event the oracle computes every gap's closing
//! time from the particles as they stand and executes the earliest, with the shared
//! kernels [`predict`] and [`execute`]. Nothing is cached between events, so there is
//! nothing to invalidate and nothing to get wrong: it is the independent reference the
//! tests check the engines against event by event. It is far too slow for a study
//! (`N` predictions per collision) and is not an [`super::EngineKind`].
//!
//! **Which time a gap is predicted at.** The gap between particles `i` and `j` closes
//! at `predict(i, j, offset, s)` for any `s` at or after both particles' time stamps;
//! in exact arithmetic the answer does not depend on `s`, in floating point it does
//! (through the rounding of `x + u (s - t)`). The oracle predicts at `s = max(t_i,
//! t_j)`, the time of the last collision of either particle: the moment the gap last
//! changed, which is when an event-driven engine re-predicts it. So the oracle and the
//! engines that share [`predict`] compute every closing time from the same operands,
//! and agree bit for bit.
//!
//! **Order of events.** The earliest closing time first; among equal times the
//! smaller gap index first (`(time, gap)` order, as every queue-based engine orders
//! them). Equal times are common wherever particles meet at one point at one instant
//! (three particles reaching one point, a cluster whose gaps rounding has closed, which
//! collide at once: [`predict`] returns "now" for a closing gap of zero or negative
//! width); their order decides the outcome of the many-body contact, so this rule is
//! what makes those outcomes the same in every engine that keeps it.

use super::{
    CollapseGuard, Collision, Counters, Engine, EngineError, EventSink, due, execute,
    gap_particles, predict,
};
use crate::restitution::Restitution;
use crate::ring::{Particle, Ring, Snapshot};

/// The brute-force engine (see the module docs).
#[derive(Debug, Clone)]
pub struct OracleEngine<R> {
    law: R,
    length: f64,
    particles: Vec<Particle>,
    now: f64,
    counters: Counters,
    guard: CollapseGuard,
}

impl<R: Restitution> OracleEngine<R> {
    /// An engine at time 0 (all particles must be stamped at time 0).
    #[must_use]
    pub fn new(ring: Ring, law: R) -> Self {
        let n = ring.len();
        let (length, particles) = ring.into_parts();
        OracleEngine {
            law,
            length,
            particles,
            now: 0.0,
            counters: Counters::default(),
            guard: CollapseGuard::new(n, law.elastic_at_rest()),
        }
    }

    /// The particles (stamped at various times).
    #[must_use]
    pub fn particles(&self) -> &[Particle] {
        &self.particles
    }

    /// The earliest collision of the current state, `(time, gap)`, ties to the smaller
    /// gap; `+inf` if no gap is closing.
    #[must_use]
    pub fn next_event(&self) -> (f64, usize) {
        let n = self.particles.len();
        let mut best = (f64::INFINITY, 0);
        for k in 0..n {
            let (i, j, offset) = gap_particles(k, n, self.length);
            let (left, right) = (&self.particles[i], &self.particles[j]);
            let time = predict(left, right, offset, left.t.max(right.t));
            if time < best.0 {
                best = (time, k);
            }
        }
        best
    }
}

impl<R: Restitution> Engine for OracleEngine<R> {
    fn name(&self) -> &'static str {
        "oracle"
    }

    fn now(&self) -> f64 {
        self.now
    }

    fn advance_with<S: EventSink>(&mut self, until: f64, sink: &mut S) -> Result<(), EngineError> {
        EngineError::check_forward(self.now, until)?;
        let n = self.particles.len();
        loop {
            let (time, k) = self.next_event();
            if !due(time, until) {
                break;
            }
            self.guard.check(time)?;
            self.now = time;
            let (i, j, offset) = gap_particles(k, n, self.length);
            let mut left = self.particles[i];
            let mut right = self.particles[j];
            let event = execute(&mut left, &mut right, offset, time, &self.law);
            self.particles[i] = left;
            self.particles[j] = right;
            self.counters.count(event.r);
            sink.collision(&Collision {
                gap: k as u32,
                ..event
            });
        }
        self.now = until;
        Ok(())
    }

    fn snapshot(&self) -> Snapshot {
        Snapshot::at(self.length, &self.particles, self.now)
    }

    fn counters(&self) -> Counters {
        self.counters
    }

    fn state_bytes(&self) -> usize {
        std::mem::size_of_val(self) + self.particles.capacity() * std::mem::size_of::<Particle>()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::restitution::Constant;

    /// Two gaps closing at the same instant: the smaller gap goes first (also when the
    /// other is the gap across the wrap-around point); a gap rounding has closed (the
    /// particles level and approaching) collides at once; a ring without a closing gap
    /// has no next event.
    #[test]
    fn ties_go_to_the_smaller_gap() {
        // gaps 0 (0 -> 1) and 2 (2 -> 3) both close at t = 0.5
        let ring = Ring::new(8.0, &[0.0, 1.0, 4.0, 5.0], &[1.0, -1.0, 1.0, -1.0]).unwrap();
        let e = OracleEngine::new(ring, Constant { r: 0.5 });
        assert_eq!(e.next_event(), (0.5, 0));
        // gap 1 and the wrapping gap 3 (7 -> 0 + 8) both close at t = 0.5
        let ring = Ring::new(8.0, &[0.0, 3.0, 4.0, 7.0], &[-1.0, 1.0, -1.0, 1.0]).unwrap();
        let e = OracleEngine::new(ring, Constant { r: 0.5 });
        assert_eq!(e.next_event(), (0.5, 1));
        let ring = Ring::new(8.0, &[0.0, 1.0, 1.0, 5.0], &[0.0, 1.0, -1.0, 0.0]).unwrap();
        let e = OracleEngine::new(ring, Constant { r: 0.5 });
        assert_eq!(e.next_event(), (0.0, 1));
        let ring = Ring::new(8.0, &[0.0, 1.0], &[0.0, 0.0]).unwrap();
        let e = OracleEngine::new(ring, Constant { r: 0.5 });
        assert_eq!(e.next_event().0, f64::INFINITY);
    }
}

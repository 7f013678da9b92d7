//! The straightforward engine: what a competent physicist writes in an afternoon, and the
//! yardstick that speed-ups are quoted against.
//!
//! `std::collections::BinaryHeap` of `(time, gap, version)` with lazy invalidation:
//! every gap has a version number, re-predicting a gap bumps it and pushes the new
//! prediction, and a popped event whose version is stale is dropped. Positions are
//! advanced lazily (each particle carries its own time stamp), the three gaps a
//! collision changes are re-predicted, nothing is tuned. It shares [`predict`] and
//! [`execute`] with the other engines and orders events by `(time, gap)`, so it agrees
//! with the oracle ([`super::oracle`]) and the fast engine event by event, bit for bit.
//!
//! The engine is generic over how the heap compares two entries ([`EventOrder`]); both
//! orderings put the same events in the same order, and differ only in cost:
//!
//! - [`Plain`] (`engine = "heap"`): `partial_cmp` of the times, then the gaps; the
//!   benchmarks' baseline.
//! - [`Total`] (`engine = "reference"`, [`ReferenceEngine`]): `total_cmp` of the
//!   times, then the gaps, then the versions, a strict total order even on NaN; about
//!   0.7 times as fast (`docs/performance.md`). It was the tests' oracle before the
//!   brute-force scan of [`super::oracle`] took that role, and stays because studies
//!   and run directories name it.
//!
//! Why a plain heap engine beside the fast one: quoting a speed-up against anything
//! slower than what a user would write would overstate what the fast engine buys. See
//! `docs/performance.md`.

use super::{
    CollapseGuard, Collision, Counters, Engine, EngineError, EventSink, due, execute,
    gap_particles, predict, touched_gaps,
};
use crate::restitution::Restitution;
use crate::ring::{Particle, Ring, Snapshot};
use std::cmp::Ordering;
use std::collections::BinaryHeap;
use std::marker::PhantomData;

/// A predicted collision of gap `gap`, valid while the gap's version is `version`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Event {
    /// When the gap closes.
    pub time: f64,
    /// The gap.
    pub gap: u32,
    /// The gap's version when it was predicted.
    pub version: u32,
}

/// How the heap orders its entries: [`EventOrder::earlier`] is `Less` when `a` is to be
/// executed before `b`. Times are never NaN ([`predict`] of finite particles), and at
/// most one entry per gap is current, so any order by `(time, gap)` executes the same
/// events in the same order.
pub trait EventOrder: std::fmt::Debug + Clone + Copy + Send + Sync + 'static {
    /// The engine's name with this order.
    const NAME: &'static str;
    /// The order of execution of `a` and `b`.
    fn earlier(a: &Event, b: &Event) -> Ordering;
}

/// `partial_cmp` of the times, ties to the smaller gap (the `heap` engine).
#[derive(Debug, Clone, Copy)]
pub struct Plain;

impl EventOrder for Plain {
    const NAME: &'static str = "heap";
    #[inline(always)]
    fn earlier(a: &Event, b: &Event) -> Ordering {
        match a.time.partial_cmp(&b.time) {
            Some(Ordering::Equal) | None => a.gap.cmp(&b.gap),
            Some(order) => order,
        }
    }
}

/// `total_cmp` of the times, then the gaps, then the versions (the `reference` engine).
#[derive(Debug, Clone, Copy)]
pub struct Total;

impl EventOrder for Total {
    const NAME: &'static str = "reference";
    #[inline(always)]
    fn earlier(a: &Event, b: &Event) -> Ordering {
        a.time
            .total_cmp(&b.time)
            .then(a.gap.cmp(&b.gap))
            .then(a.version.cmp(&b.version))
    }
}

/// A heap entry. `BinaryHeap` is a max-heap, so the entry to execute first must compare
/// greatest: the order of [`EventOrder::earlier`], reversed.
#[derive(Debug, Clone, Copy)]
struct Queued<O> {
    event: Event,
    order: PhantomData<O>,
}

impl<O: EventOrder> Ord for Queued<O> {
    #[inline(always)]
    fn cmp(&self, other: &Self) -> Ordering {
        O::earlier(&other.event, &self.event)
    }
}
impl<O: EventOrder> PartialOrd for Queued<O> {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl<O: EventOrder> PartialEq for Queued<O> {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}
impl<O: EventOrder> Eq for Queued<O> {}

/// Straightforward binary-heap engine (see the module docs).
#[derive(Debug, Clone)]
pub struct HeapEngine<R, O = Plain> {
    law: R,
    length: f64,
    particles: Vec<Particle>,
    heap: BinaryHeap<Queued<O>>,
    version: Vec<u32>,
    now: f64,
    counters: Counters,
    guard: CollapseGuard,
}

/// The heap engine with the [`Total`] order (`engine = "reference"`).
pub type ReferenceEngine<R> = HeapEngine<R, Total>;

impl<R: Restitution> HeapEngine<R, Plain> {
    /// The `heap` engine at time 0 (all particles must be stamped at time 0).
    #[must_use]
    pub fn new(ring: Ring, law: R) -> Self {
        Self::with_order(ring, law)
    }
}

impl<R: Restitution, O: EventOrder> HeapEngine<R, O> {
    /// The engine with the order `O` at time 0 (all particles must be stamped at time
    /// 0): `ReferenceEngine::with_order(ring, law)` for the `reference` engine.
    #[must_use]
    pub fn with_order(ring: Ring, law: R) -> Self {
        let n = ring.len();
        let (length, particles) = ring.into_parts();
        let mut engine = HeapEngine {
            law,
            length,
            particles,
            heap: BinaryHeap::with_capacity(2 * n),
            version: vec![0; n],
            now: 0.0,
            counters: Counters::default(),
            guard: CollapseGuard::new(n, law.elastic_at_rest()),
        };
        for k in 0..n {
            engine.schedule(k);
        }
        engine
    }

    /// Re-predicts gap `k` at the current time (a gap that is not closing is not queued).
    fn schedule(&mut self, k: usize) {
        let (i, j, offset) = gap_particles(k, self.particles.len(), self.length);
        self.version[k] = self.version[k].wrapping_add(1);
        let time = predict(&self.particles[i], &self.particles[j], offset, self.now);
        if time.is_finite() {
            self.heap.push(Queued {
                event: Event {
                    time,
                    gap: k as u32,
                    version: self.version[k],
                },
                order: PhantomData,
            });
        }
    }

    /// The particles (stamped at various times).
    #[must_use]
    pub fn particles(&self) -> &[Particle] {
        &self.particles
    }
}

impl<R: Restitution, O: EventOrder> Engine for HeapEngine<R, O> {
    fn name(&self) -> &'static str {
        O::NAME
    }

    fn now(&self) -> f64 {
        self.now
    }

    fn advance_with<S: EventSink>(&mut self, until: f64, sink: &mut S) -> Result<(), EngineError> {
        EngineError::check_forward(self.now, until)?;
        let n = self.particles.len();
        while let Some(top) = self.heap.peek() {
            if !due(top.event.time, until) {
                break;
            }
            let Some(Queued { event, .. }) = self.heap.pop() else {
                break;
            };
            let k = event.gap as usize;
            if event.version != self.version[k] {
                continue;
            }
            self.guard.check(event.time)?;
            self.now = event.time;
            let (i, j, offset) = gap_particles(k, n, self.length);
            let mut left = self.particles[i];
            let mut right = self.particles[j];
            let done = execute(&mut left, &mut right, offset, event.time, &self.law);
            self.particles[i] = left;
            self.particles[j] = right;
            self.counters.count(done.r);
            sink.collision(&Collision {
                gap: k as u32,
                ..done
            });
            let (gaps, count) = touched_gaps(k, n);
            for &g in &gaps[..count] {
                self.schedule(g);
            }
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
        std::mem::size_of_val(self)
            + self.particles.capacity() * std::mem::size_of::<Particle>()
            + self.heap.capacity() * std::mem::size_of::<Queued<O>>()
            + self.version.capacity() * std::mem::size_of::<u32>()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn queued<O>(time: f64, gap: u32, version: u32) -> Queued<O> {
        Queued {
            event: Event { time, gap, version },
            order: PhantomData,
        }
    }

    /// Both orders: the earliest event is the heap's greatest, ties to the smaller gap,
    /// and a heap pops in `(time, gap)` order.
    fn pops_in_time_gap_order<O: EventOrder>() {
        let e = queued::<O>;
        assert!(e(1.0, 5, 0) > e(2.0, 0, 0));
        assert!(e(1.0, 3, 0) > e(1.0, 4, 0));
        assert_eq!(e(1.0, 3, 0).cmp(&e(1.0, 3, 0)), Ordering::Equal);
        let mut heap: BinaryHeap<Queued<O>> =
            [e(3.0, 0, 1), e(1.0, 2, 1), e(1.0, 1, 2), e(2.0, 0, 3)].into();
        let order: Vec<(f64, u32)> = std::iter::from_fn(|| heap.pop())
            .map(|x| (x.event.time, x.event.gap))
            .collect();
        assert_eq!(order, [(1.0, 1), (1.0, 2), (2.0, 0), (3.0, 0)]);
    }

    #[test]
    fn earliest_event_is_greatest_ties_to_the_smaller_gap() {
        pops_in_time_gap_order::<Plain>();
        pops_in_time_gap_order::<Total>();
        // only the total order looks at versions
        let (a, b) = (queued::<Total>(1.0, 3, 0), queued::<Total>(1.0, 3, 1));
        assert!(a > b);
        let (a, b) = (queued::<Plain>(1.0, 3, 0), queued::<Plain>(1.0, 3, 1));
        assert_eq!(a.cmp(&b), Ordering::Equal);
    }
}

//! The fast engine: one event slot per gap in a tournament tree.
//!
//! The tree is the implicit complete binary tree of a segment tree: node `v` has
//! children `2v` and `2v+1`, the `N` leaves sit at `N..2N`, and every node holds the
//! smallest key of its subtree. A key packs the predicted time (its IEEE bits, which
//! order like the times because they are never negative) above the gap index, so one
//! integer comparison orders events by `(time, gap)`, exactly as the reference engine
//! does. A collision at gap `k` rewrites the keys of gaps `k-1, k, k+1` and then
//! recomputes their common ancestors once per level.

use super::{
    CollapseGuard, Collision, Counters, Engine, EngineError, EventSink, execute, gap_particles,
    predict,
};
use crate::restitution::Restitution;
use crate::ring::{Particle, Ring, Snapshot};

#[inline(always)]
fn key(time: f64, gap: usize) -> u128 {
    debug_assert!(time >= 0.0 && !time.is_nan() && time.to_bits() >> 63 == 0);
    (u128::from(time.to_bits()) << 32) | gap as u128
}

#[inline(always)]
fn key_time(key: u128) -> f64 {
    f64::from_bits((key >> 32) as u64)
}

#[inline(always)]
fn key_gap(key: u128) -> usize {
    (key as u32) as usize
}

/// A tournament tree over `n` keyed slots.
#[derive(Debug, Clone)]
struct Tournament {
    n: usize,
    node: Vec<u128>,
}

impl Tournament {
    fn new(keys: impl ExactSizeIterator<Item = u128>) -> Self {
        let n = keys.len();
        let mut node = vec![u128::MAX; 2 * n];
        for (k, key) in keys.enumerate() {
            node[n + k] = key;
        }
        for v in (1..n).rev() {
            node[v] = node[2 * v].min(node[2 * v + 1]);
        }
        Tournament { n, node }
    }

    #[inline(always)]
    fn min(&self) -> u128 {
        self.node[1]
    }

    #[inline(always)]
    fn set(&mut self, slot: usize, key: u128) {
        self.node[self.n + slot] = key;
    }

    /// Recomputes the ancestors of the leaves of slots `lo..=hi`, level by level, each
    /// level from the right so a node's children are always done before it.
    #[inline(always)]
    fn repair(&mut self, lo: usize, hi: usize) {
        let (mut lo, mut hi) = ((self.n + lo) >> 1, (self.n + hi) >> 1);
        while lo >= 1 {
            let mut v = hi;
            while v >= lo {
                self.node[v] = self.node[2 * v].min(self.node[2 * v + 1]);
                v -= 1;
            }
            lo >>= 1;
            hi >>= 1;
        }
    }
}

/// Tournament-tree engine (see the module docs).
#[derive(Debug, Clone)]
pub struct FastEngine<R> {
    law: R,
    length: f64,
    particles: Vec<Particle>,
    tree: Tournament,
    now: f64,
    counters: Counters,
    guard: CollapseGuard,
}

impl<R: Restitution> FastEngine<R> {
    /// An engine at time 0 (all particles must be stamped at time 0).
    #[must_use]
    pub fn new(ring: Ring, law: R) -> Self {
        let n = ring.len();
        let (length, particles) = ring.into_parts();
        let keys = (0..n).map(|k| {
            let (i, j, offset) = gap_particles(k, n, length);
            key(predict(&particles[i], &particles[j], offset, 0.0), k)
        });
        let tree = Tournament::new(keys);
        FastEngine {
            law,
            length,
            particles,
            tree,
            now: 0.0,
            counters: Counters::default(),
            guard: CollapseGuard::new(n),
        }
    }

    /// The particles (stamped at various times).
    #[must_use]
    pub fn particles(&self) -> &[Particle] {
        &self.particles
    }

    #[inline(always)]
    fn rekey(&mut self, k: usize) {
        let n = self.particles.len();
        let (i, j, offset) = gap_particles(k, n, self.length);
        let time = predict(&self.particles[i], &self.particles[j], offset, self.now);
        self.tree.set(k, key(time, k));
    }
}

impl<R: Restitution> Engine for FastEngine<R> {
    fn name(&self) -> &'static str {
        "fast"
    }

    fn now(&self) -> f64 {
        self.now
    }

    fn advance_with<S: EventSink>(&mut self, until: f64, sink: &mut S) -> Result<(), EngineError> {
        if until < self.now {
            return Err(EngineError::Backwards {
                now: self.now,
                target: until,
            });
        }
        let n = self.particles.len();
        loop {
            let top = self.tree.min();
            let time = key_time(top);
            if !(time <= until) {
                break;
            }
            let k = key_gap(top);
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
            if n == 2 {
                self.rekey(0);
                self.rekey(1);
                self.tree.repair(0, 1);
            } else if k == 0 {
                self.rekey(n - 1);
                self.rekey(0);
                self.rekey(1);
                self.tree.repair(0, 1);
                self.tree.repair(n - 1, n - 1);
            } else if k + 1 == n {
                self.rekey(n - 2);
                self.rekey(n - 1);
                self.rekey(0);
                self.tree.repair(n - 2, n - 1);
                self.tree.repair(0, 0);
            } else {
                self.rekey(k - 1);
                self.rekey(k);
                self.rekey(k + 1);
                self.tree.repair(k - 1, k + 1);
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
            + self.tree.node.capacity() * std::mem::size_of::<u128>()
    }
}

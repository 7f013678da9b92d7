//! Ballistic aggregation: the sticky gas (`r0 = 0`, `delta = 0`, SPEC §1 and §5).
//!
//! Particles that meet stick. An *aggregate* of mass `m` (a stretch of `m` consecutive
//! particle labels) and momentum `p` moves freely at velocity `u = p / m`; when two
//! neighbouring aggregates meet they become one, with
//!
//! ```text
//! m = m_l + m_r,    p = p_l + p_r,    u = p / m,
//! ```
//!
//! losing the kinetic energy `m_l m_r (u_l - u_r)^2 / (2 (m_l + m_r))`. There are at most
//! `N - 1` merges; once a single aggregate is left nothing happens any more.
//!
//! # Algorithm
//!
//! The live aggregates form a doubly linked ring list, each identified by the label of
//! its first particle. Each stores the lazily advanced state of that particle
//! ([`Particle`]: position at a time stamp, velocity), its mass and its momentum. The
//! predicted contact of every gap between neighbours sits in a binary heap ordered by
//! `(time, left aggregate)`, with lazy invalidation by version numbers as in
//! [`super::heap`]. A merge re-predicts the two gaps next to the new aggregate, so
//! a whole run costs `O(N log N)`: at most `N - 1` merges, each with two heap pushes and
//! amortised pops. Predictions use the shared [`super::predict`], so a gap that rounding
//! drove to zero or below while closing merges at once, at the current time, never
//! earlier.
//!
//! The ring closes between the aggregate holding particle `N - 1` and the one holding
//! particle `0`; the right one's position counts one length `L` further on. An aggregate
//! that contains both particles `N - 1` and `0` *wraps*: its particles with labels below
//! `first` sit at its position minus `L` (positions are unwrapped, see [`crate::ring`]).
//!
//! The exact oracle the engine is tested against is [`hull`]: the aggregates at time `t`
//! are the faces of a lower convex hull (E, Rykov & Sinai 1996).
//!
//! ```
//! use granular_core::engine::{Engine, sticky::StickyEngine};
//! use granular_core::ring::Ring;
//! // Two particles approaching at speed 2 meet at t = 1, x = 2, and stop.
//! let ring = Ring::new(10.0, &[1.0, 3.0], &[1.0, -1.0]).unwrap();
//! let mut e = StickyEngine::new(ring);
//! e.advance(5.0).unwrap();
//! assert_eq!(e.masses(), vec![2]);
//! assert_eq!(e.snapshot().x, vec![2.0, 2.0]);
//! assert_eq!(e.counters().collisions, 1);
//! ```

pub mod hull;

use super::{Collision, Counters, Engine, EngineError, EventSink, predict};
use crate::ring::{Particle, Ring, Snapshot};
use std::cmp::{Ordering, Reverse};
use std::collections::BinaryHeap;

/// One aggregate at one time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Aggregate {
    /// Label of its first particle in ring order; it holds the labels
    /// `first, first + 1, ..., first + mass - 1` modulo `N`.
    pub first: u32,
    /// Number of particles.
    pub mass: u32,
    /// Position of particle `first` (unwrapped). Particles whose label wrapped past
    /// `N - 1` sit at `x - L`.
    pub x: f64,
    /// Velocity, total momentum over mass.
    pub u: f64,
}

#[derive(Debug, Clone, Copy)]
struct Entry {
    time: f64,
    left: u32,
    version: u32,
}

impl PartialEq for Entry {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}
impl Eq for Entry {}
impl PartialOrd for Entry {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Entry {
    fn cmp(&self, other: &Self) -> Ordering {
        self.time
            .total_cmp(&other.time)
            .then(self.left.cmp(&other.left))
            .then(self.version.cmp(&other.version))
    }
}

/// Event-driven ballistic aggregation on the ring (see the module docs).
#[derive(Debug, Clone)]
pub struct StickyEngine {
    length: f64,
    /// State of each aggregate's first particle, indexed by aggregate id (= that label).
    head: Vec<Particle>,
    mass: Vec<u32>,
    momentum: Vec<f64>,
    next: Vec<u32>,
    prev: Vec<u32>,
    alive: Vec<bool>,
    version: Vec<u32>,
    heap: BinaryHeap<Reverse<Entry>>,
    /// Number of live aggregates.
    live: usize,
    /// Id of the aggregate that holds particle 0.
    zero: u32,
    now: f64,
    counters: Counters,
}

impl StickyEngine {
    /// An engine at time 0, every particle its own aggregate of mass 1 (all particles
    /// must be stamped at time 0, as [`Ring::new`] and [`crate::init`] make them).
    ///
    /// # Panics
    /// If the ring has more than `u32::MAX` particles.
    #[must_use]
    pub fn new(ring: Ring) -> Self {
        let n = ring.len();
        assert!(
            u32::try_from(n).is_ok(),
            "too many particles for u32 labels"
        );
        let (length, head) = ring.into_parts();
        let momentum = head.iter().map(|p| p.u).collect();
        let mut engine = StickyEngine {
            length,
            head,
            mass: vec![1; n],
            momentum,
            next: (0..n).map(|i| ((i + 1) % n) as u32).collect(),
            prev: (0..n).map(|i| ((i + n - 1) % n) as u32).collect(),
            alive: vec![true; n],
            version: vec![0; n],
            heap: BinaryHeap::with_capacity(2 * n),
            live: n,
            zero: 0,
            now: 0.0,
            counters: Counters::default(),
        };
        for k in 0..n {
            engine.schedule(k);
        }
        engine
    }

    /// Offset to add to the right aggregate's position across the gap `left -> right`:
    /// `L` where the gap closes the ring (the right aggregate's first label is not
    /// after the left one's), else 0.
    #[inline(always)]
    fn offset(&self, left: usize, right: usize) -> f64 {
        if right <= left { self.length } else { 0.0 }
    }

    /// (Re-)predicts the contact of aggregate `k` with its right neighbour.
    fn schedule(&mut self, k: usize) {
        self.version[k] = self.version[k].wrapping_add(1);
        if self.live < 2 {
            return;
        }
        let right = self.next[k] as usize;
        let offset = self.offset(k, right);
        let time = predict(&self.head[k], &self.head[right], offset, self.now);
        if time.is_finite() {
            self.heap.push(Reverse(Entry {
                time,
                left: k as u32,
                version: self.version[k],
            }));
        }
    }

    /// Merges aggregate `a` with its right neighbour at time `time`.
    fn merge<S: EventSink>(&mut self, a: usize, time: f64, sink: &mut S) {
        let n = self.head.len();
        let b = self.next[a] as usize;
        let offset = self.offset(a, b);
        let (left, right) = (self.head[a], self.head[b]);
        let meet = 0.5 * (left.at(time) + (right.at(time) + offset));
        let g = left.u - right.u;
        let closed_gap = ((a + self.mass[a] as usize - 1) % n) as u32;
        let mass = self.mass[a] + self.mass[b];
        let momentum = self.momentum[a] + self.momentum[b];
        self.mass[a] = mass;
        self.momentum[a] = momentum;
        self.head[a] = Particle {
            x: meet,
            u: momentum / f64::from(mass),
            t: time,
        };
        self.alive[b] = false;
        self.version[b] = self.version[b].wrapping_add(1);
        let after = self.next[b];
        self.next[a] = after;
        self.prev[after as usize] = a as u32;
        if self.zero as usize == b {
            self.zero = a as u32;
        }
        self.live -= 1;
        self.counters.count(0.0);
        sink.collision(&Collision {
            time,
            gap: closed_gap,
            g,
            r: 0.0,
        });
        let before = self.prev[a] as usize;
        if before != a {
            self.schedule(before);
        }
        self.schedule(a);
    }

    /// Ids (first labels) of the live aggregates in ring order, starting with the one
    /// that holds particle 0.
    fn order(&self) -> impl Iterator<Item = usize> + '_ {
        let start = self.zero as usize;
        let mut k = start;
        let mut done = false;
        std::iter::from_fn(move || {
            if done {
                return None;
            }
            let here = k;
            k = self.next[k] as usize;
            done = k == start;
            Some(here)
        })
    }

    /// Number of live aggregates.
    #[must_use]
    pub fn len(&self) -> usize {
        self.live
    }

    /// Always false: a ring holds at least one aggregate.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.live == 0
    }

    /// Number of particles `N`.
    #[must_use]
    pub fn particles(&self) -> usize {
        self.head.len()
    }

    /// Ring length `L`.
    #[must_use]
    pub fn length(&self) -> f64 {
        self.length
    }

    /// Masses of the aggregates in ring order, starting with the one that holds
    /// particle 0 (they sum to `N`), as in [`Snapshot::aggregates`].
    #[must_use]
    pub fn masses(&self) -> Vec<u32> {
        self.order().map(|k| self.mass[k]).collect()
    }

    /// The aggregates at the current time [`Engine::now`], in the order of
    /// [`StickyEngine::masses`].
    #[must_use]
    pub fn aggregates(&self) -> Vec<Aggregate> {
        self.order()
            .map(|k| Aggregate {
                first: k as u32,
                mass: self.mass[k],
                x: self.head[k].at(self.now),
                u: self.head[k].u,
            })
            .collect()
    }

    /// Total momentum `Σ p` of the aggregates (conserved up to rounding).
    #[must_use]
    pub fn momentum(&self) -> f64 {
        self.order().map(|k| self.momentum[k]).sum()
    }
}

impl Engine for StickyEngine {
    fn name(&self) -> &'static str {
        "sticky"
    }

    fn now(&self) -> f64 {
        self.now
    }

    fn advance_with<S: EventSink>(&mut self, until: f64, sink: &mut S) -> Result<(), EngineError> {
        EngineError::check_forward(self.now, until)?;
        while let Some(&Reverse(top)) = self.heap.peek() {
            if top.time > until {
                break;
            }
            self.heap.pop();
            let k = top.left as usize;
            if !self.alive[k] || top.version != self.version[k] {
                continue;
            }
            // Predictions are made at the current time, so they are never earlier.
            self.now = top.time;
            self.merge(k, top.time, sink);
        }
        self.now = until;
        Ok(())
    }

    fn snapshot(&self) -> Snapshot {
        let n = self.head.len();
        let mut x = vec![0.0; n];
        let mut u = vec![0.0; n];
        let mut masses = Vec::with_capacity(self.live);
        for k in self.order() {
            let head = self.head[k];
            let here = head.at(self.now);
            let m = self.mass[k] as usize;
            for label in k..k + m {
                let (i, xi) = if label >= n {
                    (label - n, here - self.length)
                } else {
                    (label, here)
                };
                x[i] = xi;
                u[i] = head.u;
            }
            masses.push(self.mass[k]);
        }
        Snapshot {
            time: self.now,
            length: self.length,
            x,
            u,
            aggregates: Some(masses),
        }
    }

    fn counters(&self) -> Counters {
        self.counters
    }

    /// `(1/N) Σ p^2 / (2 m)` over the aggregates.
    fn energy(&self) -> f64 {
        let e: f64 = self
            .order()
            .map(|k| self.momentum[k] * self.momentum[k] / f64::from(self.mass[k]))
            .sum();
        0.5 * e / self.head.len() as f64
    }
}

//! The ghost engine: the pass-through picture with kinetic envelopes, polylogarithmic
//! per event in the size of the trains.
//!
//! With equal masses an elastic collision swaps two velocities, so the unlabeled state
//! evolves as "ghosts" that pass through each other. This engine cuts the ring into
//! **trains**: stretches of consecutive particles whose velocities span at most `w` (the
//! law's [`Restitution::elastic_up_to`], `delta` for the step law). Every collision
//! inside a train is elastic, so a train's members move as free lines and nothing
//! inside it is an event. Events are the collisions between neighbouring trains (the top
//! of the left train's ghosts meets the bottom of the right train's), executed as the
//! real collision with the law's coefficient, and the failures of the certificates that
//! say which ghost is a train's top or bottom. The real particles of a train are its
//! ghosts in position order; the wrap-around point of the ring is always a train
//! boundary, so labels stay contiguous.
//!
//! What makes it polylogarithmic where a rescan of a train per event (the retired runs
//! engine's, `docs/performance.md`) is linear:
//!
//! - **Kinetic envelopes** (`envelope`): a train's top and bottom are the roots of a
//!   kinetic tournament over its ghosts, kept in velocity order; a ghost leaving or
//!   joining recomputes one leaf-to-root path, and a pair's next event is the earlier
//!   of the two boundary ghosts' meeting and the first certificate that could change
//!   one of them. Trains in blocks of at most `envelope::SCAN_SLOTS` slots have no tree:
//!   a scan of their members gives the top, the bottom and the exact times they change.
//! - **Crossings by rank** (`crossings`): a ghost leaving at the top has passed the
//!   members above it in key order, a count of bits in the train's key bitset; the
//!   crossings still inside trains at an observation time are inversions, counted by a
//!   merge sort.
//! - **A queue over train pairs** (`queue`), not over gaps: hundreds of entries late.
//! - **One arena** (`arena`) for every train's ghosts, tree and bitsets.
//!
//! An elastic collision between trains moves one ghost across the boundary when the
//! train on the other side can take it: the left train's top joins the right train
//! beside the bottom ghost it has just passed (or the right train's bottom joins the
//! left train), and the boundary moves by one particle. The passed ghost stays in its
//! slot, so one ghost changes train instead of two, and the collision is counted as the
//! crossing its keys now show.
//!
//! A ghost that joins a train with a velocity outside its window forms a train of its
//! own (it is the outermost particle, so nothing is sorted); neighbouring trains whose
//! velocities fit one window are merged, the smaller one's ghosts inserted into the
//! larger one's tree (or both rebuilt when that is cheaper).
//!
//! **Counters.** [`Engine::counters`] are the real gas's: executed collisions, the
//! crossings of departed ghosts, and the inversions still inside trains, computed when
//! asked (an `O(N log m)` pass, cached until the engine moves). [`Engine::events`]
//! counts the events the engine processed: executed collisions and certificate
//! failures ([`GhostEngine::stats`] has them by kind).
//!
//! **What agrees with the other engines.** The physics is the same in exact arithmetic;
//! the arithmetic is another (positions are not re-stamped at the skipped collisions).
//! Against the oracle ([`super::oracle`]), for as long as the dynamics does not amplify
//! the rounding: the collision counters exactly (total, elastic, inelastic), positions
//! and velocities to rounding, and every inelastic collision one by one (gap, time,
//! approach speed, coefficient; `tests/ghost.rs`); statistically after that. Every
//! inelastic collision is an executed event, so an [`EventSink`] sees each one (and the
//! elastic ones at train boundaries, not the others). Simultaneous events are executed
//! in the order of their trains' ids, so where several collisions happen at one instant
//! (particles stuck together with `r0 = 0`) the outcome of the many-body contact may
//! differ from the other engines'. The same holds for contacts simultaneous to
//! rounding: a stress sweep of 57 000 small random systems against the reference engine
//! (the tests' reference before the oracle) found counters that differ only where
//! particles of a collapsing cluster stood within about `1e-13` of each other (one case
//! in 4 000 at `N <= 6`, `r0 <= 0.1`: two elastic collisions fewer, the velocities
//! after them the same to the bit).
//!
//! **Starting at any time.** [`GhostEngine::from_state`] builds the engine from a ring
//! whose particles are stamped at or before `now`, with the counters so far: the hybrid
//! engine ([`super::hybrid`]) runs the fast engine while trains are short and hands its
//! state over.

mod arena;
mod crossings;
mod envelope;
mod events;
mod free_slots;
mod merge;
mod queue;

use super::{CollapseGuard, Counters, Engine, EngineError, EventSink, due};
use crate::restitution::Restitution;
use crate::ring::{Ring, Snapshot};
use arena::{Arena, Block, key_words};
use envelope::Ghost;
use queue::PairQueue;
use serde::Serialize;
use std::cell::Cell;

/// What the time a train files in the queue is for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Pending {
    /// The collision of this train's top with the next train's bottom (slots in `hit`).
    Collision,
    /// A certificate of this train's top fails.
    Top,
    /// A certificate of the next train's bottom fails.
    Bottom,
}

/// A train: particles `lo .. lo + len` (labels), stored in `block`.
#[derive(Debug, Clone, Copy)]
struct Train {
    lo: u32,
    len: u32,
    prev: u32,
    next: u32,
    block: Block,
    /// Bounds (not necessarily tight) of the members' keys.
    kmin: i64,
    kmax: i64,
    /// The slots of this train's top and the next train's bottom at the last prediction.
    hit: (u32, u32),
    pending: Pending,
    live: bool,
}

/// Events and structure changes of a ghost engine so far, by kind.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct GhostStats {
    /// Collisions executed (between trains): every inelastic one, and the elastic ones at
    /// train boundaries.
    pub collisions: u64,
    /// Of those, elastic ones executed by moving one ghost into the other train (the
    /// boundary moves by one particle) instead of swapping two ghosts.
    pub moved_across: u64,
    /// Failures of a certificate of some train's top (each a queue event).
    pub top_certificates: u64,
    /// Failures of a certificate of some train's bottom.
    pub bottom_certificates: u64,
    /// Tournament nodes recomputed for failed certificates.
    pub certificate_nodes: u64,
    /// Certificate failures that changed the train's top (bottom).
    pub root_changes: u64,
    /// Certificate failures in trains of at most 8 members.
    pub small_train_certificates: u64,
    /// Of those, the ones that changed the train's top (bottom).
    pub small_root_changes: u64,
    /// Tournament nodes recomputed on leaf-to-root paths (ghosts leaving and joining).
    pub path_nodes: u64,
    /// Predictions of the pairs beside a collision left standing (the train's face that
    /// pair reads did not change).
    pub kept_predictions: u64,
    /// Trains created for a ghost that fitted no neighbour's window.
    pub new_trains: u64,
    /// Merges done by inserting the smaller train's ghosts into the larger one's tree.
    pub merges_inserted: u64,
    /// Merges done by rebuilding one tree for both trains.
    pub merges_rebuilt: u64,
    /// Trains moved to a larger block (no free slot left).
    pub grown: u64,
    /// Key bitsets renumbered (keys ran out at one end).
    pub compactions: u64,
    /// Arena compactions (free blocks given back).
    pub compactions_of_arena: u64,
}

/// The ghost engine (see the module docs).
#[derive(Debug, Clone)]
pub struct GhostEngine<R> {
    law: R,
    w: f64,
    length: f64,
    n: usize,
    trains: Vec<Train>,
    free_trains: Vec<u32>,
    /// The train holding particle 0 (it always starts there).
    first: u32,
    arena: Arena,
    queue: PairQueue,
    now: f64,
    /// Executed collisions and the crossings of departed ghosts.
    counters: Counters,
    stats: GhostStats,
    guard: CollapseGuard,
    touched: Vec<u32>,
    /// Slots ghosts left in the current event, whose trees await
    /// [`envelope::Envelope::refill`]: `(train, its block then, slot)`.
    vacant: Vec<(u32, Block, u32)>,
    /// Scratch for sorting ghosts.
    scratch: Vec<Ghost>,
    /// [`Engine::counters`] at `now`, once computed.
    cached: Cell<Option<Counters>>,
}

impl<R: Restitution> GhostEngine<R> {
    /// An engine at time 0 (all particles must be stamped at time 0).
    #[must_use]
    pub fn new(ring: Ring, law: R) -> Self {
        Self::from_state(ring, 0.0, Counters::default(), law)
    }

    /// An engine at time `now` from a ring whose particles are stamped at or before
    /// `now` (as an engine left them), and the collision counts so far.
    #[must_use]
    pub fn from_state(ring: Ring, now: f64, counters: Counters, law: R) -> Self {
        let n = ring.len();
        let w = law.elastic_up_to();
        let (length, particles) = ring.into_parts();
        let mut e = GhostEngine {
            law,
            w,
            length,
            n,
            trains: Vec::new(),
            free_trains: Vec::new(),
            first: 0,
            arena: Arena::new(),
            queue: PairQueue::new(0),
            now,
            counters,
            stats: GhostStats::default(),
            guard: CollapseGuard::new(n, law.elastic_at_rest()),
            touched: Vec::new(),
            vacant: Vec::new(),
            scratch: Vec::new(),
            cached: Cell::new(None),
        };
        // Trains cut greedily from particle 0; members keyed in label (= real) order.
        let mut start = 0;
        while start < n {
            let (mut lo, mut hi) = (particles[start].u, particles[start].u);
            let mut end = start + 1;
            while end < n {
                let u = particles[end].u;
                if hi.max(u) - lo.min(u) > w {
                    break;
                }
                lo = lo.min(u);
                hi = hi.max(u);
                end += 1;
            }
            e.scratch.clear();
            e.scratch.extend(
                particles[start..end]
                    .iter()
                    .enumerate()
                    .map(|(k, p)| Ghost {
                        x: p.x,
                        u: p.u,
                        t: p.t,
                        key: k as i64,
                    }),
            );
            let id = e.trains.len() as u32;
            let train = e.store(Arena::class_for(end - start), start as u32);
            e.trains.push(Train {
                prev: id,
                next: id,
                ..train
            });
            start = end;
        }
        e.trains.shrink_to_fit();
        let k = e.trains.len() as u32;
        for i in 0..k {
            e.trains[i as usize].next = (i + 1) % k;
            e.trains[i as usize].prev = (i + k - 1) % k;
        }
        e.queue = PairQueue::new(k as usize);
        for i in 0..k {
            e.predict(i);
        }
        e
    }

    /// Number of trains the ring is cut into now.
    #[must_use]
    pub fn trains(&self) -> usize {
        self.trains.iter().filter(|r| r.live).count()
    }

    /// Bytes of the state by part: arena (free blocks, all blocks, capacity), trains,
    /// queue (for measurements).
    #[doc(hidden)]
    #[must_use]
    pub fn memory(&self) -> [usize; 5] {
        let (free, all) = self.arena.usage();
        [
            free,
            all,
            self.arena.bytes(),
            self.trains.capacity() * std::mem::size_of::<Train>(),
            self.queue.bytes(),
        ]
    }

    /// Events and structure changes so far, by kind.
    #[must_use]
    pub fn stats(&self) -> GhostStats {
        self.stats
    }

    /// A new train in a block of `class` holding the ghosts in `self.scratch` (keys
    /// `0..` in key order, any slot order), labels from `lo`. Keys are renumbered to the
    /// middle of the bitset (keeping their order), ghosts sorted by velocity and spread
    /// over the slots, and the tree built at `now`. Links are left to the caller.
    fn store(&mut self, class: u8, lo: u32) -> Train {
        let block = self.arena.alloc(class);
        let p = block.p();
        let m = self.scratch.len();
        debug_assert!(m >= 1 && m <= p);
        let kbits = 64 * key_words(p) as i64;
        let base = (kbits - m as i64) / 2;
        self.scratch.sort_unstable_by_key(|g| g.key);
        for (k, g) in self.scratch.iter_mut().enumerate() {
            g.key = base + k as i64;
        }
        self.scratch
            .sort_unstable_by(|a, b| a.u.total_cmp(&b.u).then(a.key.cmp(&b.key)));
        let (mut env, keys) = self.arena.parts(block);
        for (i, g) in self.scratch.iter().enumerate() {
            env.place(i * p / m, *g);
            crossings::insert(keys, g.key);
        }
        env.build(self.now);
        Train {
            lo,
            len: m as u32,
            prev: 0,
            next: 0,
            block,
            kmin: base,
            kmax: base + m as i64 - 1,
            hit: (0, 0),
            pending: Pending::Collision,
            live: true,
        }
    }

    /// The offset to add to positions of train `b` seen from its left neighbour.
    #[inline]
    fn offset_into(&self, b: u32) -> f64 {
        if b == self.first { self.length } else { 0.0 }
    }

    /// The crossings still inside trains at `now` and, if asked, the snapshot.
    fn settle(&self, snapshot: bool) -> (u64, Option<Snapshot>) {
        let mut inside = 0;
        let (mut x, mut u) = (Vec::new(), Vec::new());
        if snapshot {
            x.reserve(self.n);
            u.reserve(self.n);
        }
        let (mut members, mut buf) = (Vec::new(), Vec::new());
        let mut r = self.first;
        loop {
            let train = &self.trains[r as usize];
            members.clear();
            members.extend(self.arena.members(train.block).map(|g| (g.at(self.now), g)));
            members.sort_unstable_by_key(|m| m.1.key);
            inside += crossings::real_order(&mut members, self.w, &mut buf);
            if snapshot {
                x.extend(members.iter().map(|m| m.0));
                u.extend(members.iter().map(|m| m.1.u));
            }
            r = train.next;
            if r == self.first {
                break;
            }
        }
        let snap = snapshot.then_some(Snapshot {
            time: self.now,
            length: self.length,
            x,
            u,
            aggregates: None,
        });
        (inside, snap)
    }

    fn with_inside(&self, inside: u64) -> Counters {
        Counters {
            collisions: self.counters.collisions + inside,
            elastic: self.counters.elastic + inside,
            inelastic: self.counters.inelastic,
        }
    }
}

impl<R: Restitution> Engine for GhostEngine<R> {
    fn name(&self) -> &'static str {
        "ghost"
    }

    fn now(&self) -> f64 {
        self.now
    }

    fn advance_with<S: EventSink>(&mut self, until: f64, sink: &mut S) -> Result<(), EngineError> {
        EngineError::check_forward(self.now, until)?;
        self.cached.set(None);
        loop {
            let (time, a) = self.queue.min();
            if !due(time, until) {
                break;
            }
            self.now = time;
            match self.trains[a as usize].pending {
                Pending::Collision => {
                    self.guard.check(time)?;
                    let event = self.collide(a, time);
                    sink.collision(&event);
                }
                Pending::Top => self.top_certificate(a, time),
                Pending::Bottom => self.bottom_certificate(a, time),
            }
        }
        // A NaN `until` executes nothing and leaves the clock alone (`check_forward`
        // refuses it before).
        if until >= self.now {
            self.now = until;
        }
        Ok(())
    }

    fn snapshot(&self) -> Snapshot {
        let (inside, snap) = self.settle(true);
        self.cached.set(Some(self.with_inside(inside)));
        snap.unwrap_or_else(|| Snapshot::at(self.length, &[], self.now))
    }

    fn counters(&self) -> Counters {
        if let Some(c) = self.cached.get() {
            return c;
        }
        let c = self.with_inside(self.settle(false).0);
        self.cached.set(Some(c));
        c
    }

    fn events(&self) -> u64 {
        self.stats.collisions + self.stats.top_certificates + self.stats.bottom_certificates
    }

    fn state_bytes(&self) -> usize {
        std::mem::size_of_val(self)
            + self.trains.capacity() * std::mem::size_of::<Train>()
            + self.free_trains.capacity() * 4
            + self.arena.bytes()
            + self.queue.bytes()
            + self.touched.capacity() * 4
            + self.scratch.capacity() * std::mem::size_of::<Ghost>()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::init::InitialState;
    use crate::restitution::Step;

    /// After many events the trains still cut the labels `0..N` into contiguous pieces
    /// from particle 0, each holding as many ghosts as its length and spanning at most
    /// the window, and the queue has no event in the past.
    #[test]
    fn trains_cover_the_labels() {
        let init = InitialState {
            n: 2000,
            density: 1.0,
            zero_momentum: true,
        };
        let law = Step {
            r0: 0.1,
            delta: 0.05,
        };
        let mut e = GhostEngine::new(init.sample(3, 1).unwrap(), law);
        for t in [0.5, 2.0, 8.0, 32.0] {
            e.advance(t).unwrap();
            let layout = e.layout();
            let mut next = 0;
            let mut r = e.first;
            for &(lo, len) in &layout {
                assert_eq!(lo, next, "t = {t}");
                let train = &e.trains[r as usize];
                assert_eq!(e.arena.members(train.block).count(), len as usize);
                let range = e.arena.range(train.block);
                assert!(range.hi - range.lo <= law.delta);
                next += len;
                r = train.next;
            }
            assert_eq!(next as usize, e.n);
            assert!(e.queue.min().0 >= e.now);
        }
        assert!(e.stats().collisions > 0);
        assert!(e.stats().moved_across > 0);
    }
}

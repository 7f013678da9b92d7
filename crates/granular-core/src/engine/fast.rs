//! The fast engine: one event slot per gap in a tournament tree.
//!
//! Same physics as the oracle ([`super::oracle`]) and the heap engine
//! ([`super::heap`]), bit for bit: the same [`predict`] (here in a branch-free form
//! with identical results) and [`execute`], and the same event order `(time, gap)`.
//! What differs is the queue: a complete binary tree over the gaps whose nodes hold the
//! winner `(time, slot)` of their subtree, so the next event is the root and a
//! collision at gap `k` rewrites the leaves `k - 1, k, k + 1` and one path to the root.
//! The tree is tuned for what dominates a run, the `log2 N` levels of that path (see
//! `docs/performance.md` for the measurements behind each choice):
//!
//! - power-of-two padding, so neighbouring leaves' paths climb in lockstep;
//! - times and slots in two arrays (indices are addressing modes);
//! - the winner carried up in registers (one sibling load, one match, one store per
//!   level), two levels per pass over a path of fixed length, and the new root handed
//!   to the next event from those registers;
//! - matches without branches (which child wins is a coin toss): the times' IEEE bits
//!   compared as integers, selects forced to conditional moves with
//!   `std::hint::select_unpredictable`, the tie rule folded into the comparison and
//!   kept off the chain of dependent instructions that the next event waits for;
//! - indices masked with `len - 1` instead of bounds-checked;
//! - away from the wrap-around, the four particles of a collision taken as one window:
//!   no offsets, the two that collided not advanced again, the collided gap's
//!   prediction without arithmetic, the two neighbours' with the branch-free one.
//!
//! The engine is bound by that chain (root, particles, collision, division, climb,
//! root), not by its instruction count.

use super::{
    CollapseGuard, Collision, Counters, Engine, EngineError, EventSink, due, execute,
    gap_particles, predict,
};
use crate::restitution::Restitution;
use crate::ring::{Particle, Ring, Snapshot};

/// A tournament tree over `n` slots, each holding a predicted time; it finds the slot
/// with the smallest `(time, slot)` in `O(1)` and updates one in `O(log n)`.
///
/// Layout: the implicit complete binary tree of a segment tree, padded to a power of
/// two `p >= n` leaves (the padding holds [`NEVER`] and never wins an event), so every leaf
/// sits at the same depth and two paths from neighbouring leaves climb in lockstep.
/// Node `v` has children `2v` and `2v + 1`; leaves are `p..2p`. Every node holds the
/// smallest time of its subtree (`time`) and the slot that has it (`win`), ties going
/// to the smaller slot, which is exactly the oracle's and the heap engine's `(time, gap)`
/// order.
///
/// Times are compared as `f64` (the `minsd` instruction, branch-free) and the winner
/// is chosen by a conditional move off the critical path: which child wins is close
/// to a coin toss, so a branch would be mispredicted about half the time, and keeping
/// the time in a floating-point register stops the compiler from turning the select
/// back into a branch (which it does for integer keys in loops).
#[derive(Debug, Clone)]
pub(crate) struct Tournament {
    /// Number of leaves, a power of two.
    p: usize,
    /// `time[p + k]` is slot `k`'s own time; `time[v]` for `v < p` the smallest time of
    /// `v`'s subtree.
    time: Vec<f64>,
    /// `slot[v]`: the slot that holds `time[v]` (the same length as `time`).
    ///
    /// Times and slots are two arrays rather than one of `(time, slot)` pairs: an index
    /// into 8- and 4-byte elements is an x86 addressing mode, one into 16-byte nodes
    /// costs a shift, twice per level of a path.
    slot: Vec<u32>,
}

/// The winner of a subtree: its time and its slot.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Node {
    time: f64,
    slot: u32,
}

/// One match between the winners of two sibling subtrees: the smaller time wins, and a
/// tie goes to the left one, whose slots are all smaller, so the order is `(time, slot)`.
#[inline(always)]
fn play(left: Node, right: Node) -> Node {
    Node {
        time: if right.time < left.time {
            right.time
        } else {
            left.time
        },
        slot: if right.time < left.time {
            right.slot
        } else {
            left.slot
        },
    }
}

/// [`play`] on the way up a path, on the time's IEEE bits (which order like the times,
/// as these are never negative): `cur` is the new winner of a node as `(bits, slot)`,
/// `sib` its sibling, `cur_is_right` tells which is left (the left one wins a tie).
///
/// The tie rule costs no branch: the sibling wins if `sib_bits <= cur_bits` when `cur`
/// is the right child and if `sib_bits < cur_bits` when it is the left one, that is if
/// `sib_bits - is_right < cur_bits` in signed integers (times are non-negative and at
/// most [`NEVER`], so their bits are below `2^63` and `-1 <= sib_bits - is_right`:
/// nothing overflows). The subtraction does not depend on `cur`, so a level adds only a
/// compare and a conditional move to the chain of dependent instructions that runs up
/// the path, which the next event waits for (it reads the root).
/// Both selects are `select_unpredictable`: left to itself the compiler turns them into
/// branches, which which child wins (a coin toss) would mispredict half the time.
#[inline(always)]
fn climb(cur: (i64, u32), sib: Node, cur_is_right: bool) -> (i64, u32) {
    let sib_bits = sib.time.to_bits() as i64;
    let take = sib_bits - i64::from(cur_is_right) < cur.0;
    (
        std::hint::select_unpredictable(take, sib_bits, cur.0),
        std::hint::select_unpredictable(take, sib.slot, cur.1),
    )
}

/// "No event" inside the tree: the largest finite float rather than `+inf` (a sentinel
/// of the tree, below every NaN's bits). Predictions at or beyond it (`+inf`) are
/// stored as `NEVER` and reported as `+inf`.
const NEVER: f64 = f64::MAX;

impl Tournament {
    pub(crate) fn new(times: impl ExactSizeIterator<Item = f64>) -> Self {
        let p = times.len().next_power_of_two().max(2);
        assert!(
            u32::try_from(p).is_ok(),
            "a tournament of more than 2^32 slots"
        );
        let mut tree = Tournament {
            p,
            time: vec![NEVER; 2 * p],
            slot: (0..2 * p).map(|v| (v % p) as u32).collect(),
        };
        for (k, t) in times.enumerate() {
            tree.time[p + k] = if t < NEVER { t } else { NEVER };
        }
        for v in (1..p).rev() {
            tree.pull(v);
        }
        tree
    }

    /// Bytes of the tree's storage.
    pub(crate) fn bytes(&self) -> usize {
        self.time.capacity() * std::mem::size_of::<f64>()
            + self.slot.capacity() * std::mem::size_of::<u32>()
    }

    /// The next event: `(time, slot)`.
    #[inline(always)]
    pub(crate) fn min(&self) -> (f64, usize) {
        let top = self.time[1];
        let time = if top < NEVER { top } else { f64::INFINITY };
        (time, self.slot[1] as usize)
    }

    #[inline(always)]
    pub(crate) fn set(&mut self, slot: usize, time: f64) {
        self.time[self.p + slot] = if time < NEVER { time } else { NEVER };
    }

    /// Node `v` recomputed from its children.
    #[inline(always)]
    fn pull(&mut self, v: usize) {
        let (time, slot) = (&mut self.time[..], &mut self.slot[..]);
        pull_masked(time, slot, v, time.len() - 1);
    }

    /// Recomputes the ancestors of the leaves of slots `lo..=hi`, level by level, each
    /// level from the right so a node's children are always done before it. General
    /// (any range); [`Tournament::repair_three`] is the fast path.
    pub(crate) fn repair(&mut self, lo: usize, hi: usize) {
        let (mut lo, mut hi) = ((self.p + lo) >> 1, (self.p + hi) >> 1);
        while lo >= 1 {
            for v in (lo..=hi).rev() {
                self.pull(v);
            }
            lo >>= 1;
            hi >>= 1;
        }
    }

    /// Recomputes the ancestors of the leaves of slots `k - 1, k, k + 1`
    /// (`1 <= k <= p - 2`), the three gaps a collision at gap `k` changes.
    ///
    /// The ancestors of the neighbour that is not `k`'s sibling, up to where its path
    /// joins `k`'s (one level half of the time, two a quarter, ...), are recomputed
    /// first: the first two levels always, without a branch (when the paths join after
    /// one level the second is an ancestor of `k`, which the climb below rewrites
    /// before anything reads it), further levels in a loop entered a quarter of the
    /// time, so the branch that ends this side path is mispredicted far less often than
    /// a loop from the first level, whose exit is a coin toss. Then the winner is carried up the path of `k` in registers: a level costs
    /// the load of the sibling, one match and one store, and the path always has
    /// `log2 p` levels, so the loop's exit is predicted. Indices are masked with
    /// `len - 1` (a no-op, they are in range), which lets the compiler drop the bounds
    /// checks.
    #[inline(always)]
    fn repair_three(&mut self, k: usize) -> (f64, usize) {
        debug_assert!(k >= 1 && k + 2 <= self.p);
        let time = &mut self.time[..];
        let m = time.len() - 1;
        let slot = &mut self.slot[..=m];
        let leaf = self.p + k;
        // Of `k - 1` and `k + 1`, one is `k`'s sibling, whose ancestors are `k`'s; the
        // other, `o` (`k - 1` if `k` is even), has a parent of its own, and ancestors of
        // its own until its path joins `k`'s: those are recomputed first.
        let o = leaf - 1 + 2 * (leaf & 1);
        for u in [o >> 1, o >> 2] {
            pull_masked(time, slot, u, m);
        }
        let (mut u, mut v) = (o >> 3, leaf >> 3);
        while u != v {
            pull_masked(time, slot, u, m);
            u >>= 1;
            v >>= 1;
        }
        let mut v = leaf;
        let mut w = (time[v & m].to_bits() as i64, slot[v & m]);
        // two levels per pass (the path's length is fixed, `log2 p`; an odd one first)
        if self.p.trailing_zeros() & 1 == 1 {
            (v, w) = step(time, slot, m, v, w);
        }
        while v > 1 {
            (v, w) = step(time, slot, m, v, w);
            (v, w) = step(time, slot, m, v, w);
        }
        // the new root, as `min` would read it back
        let top = f64::from_bits(w.0 as u64);
        (if top < NEVER { top } else { f64::INFINITY }, w.1 as usize)
    }
}

/// One level of [`Tournament::repair_three`]'s climb: the winner `w` of node `v`
/// against its sibling, stored in the parent, which is returned with the new winner.
#[inline(always)]
fn step(
    time: &mut [f64],
    slot: &mut [u32],
    m: usize,
    v: usize,
    w: (i64, u32),
) -> (usize, (i64, u32)) {
    let s = (v ^ 1) & m;
    let sib = Node {
        time: time[s],
        slot: slot[s],
    };
    let w = climb(w, sib, v & 1 == 1);
    let v = v >> 1;
    time[v & m] = f64::from_bits(w.0 as u64);
    slot[v & m] = w.1;
    (v, w)
}

/// Node `v` of a tree's arrays recomputed from its children, indices masked with `m`
/// (`len - 1`; a no-op, they are in range, which lets the compiler drop the bounds
/// checks).
#[inline(always)]
fn pull_masked(time: &mut [f64], slot: &mut [u32], v: usize, m: usize) {
    let (a, b) = ((2 * v) & m, (2 * v + 1) & m);
    let w = play(
        Node {
            time: time[a],
            slot: slot[a],
        },
        Node {
            time: time[b],
            slot: slot[b],
        },
    );
    time[v & m] = w.time;
    slot[v & m] = w.slot;
}

/// [`predict`] without data-dependent branches, bit for bit the same result.
///
/// Whether a neighbouring gap is closing after a collision is close to a coin toss, so
/// `predict`'s early return is mispredicted about half the time; here the division is
/// always done (a few cycles of throughput) and the answer picked by selects:
/// `+inf` if `!(g > 0)`, `now` if the computed gap is `<= 0`, else `now + gap / g`.
#[inline(always)]
fn predict_branch_free(left: &Particle, right: &Particle, offset: f64, now: f64) -> f64 {
    closing_time(
        left.u - right.u,
        (right.at(now) + offset) - left.at(now),
        now,
    )
}

/// The tail of [`predict`]: a gap `gap` wide closing at speed `g` closes at
/// `now + gap / g`, at `now` if rounding made it `<= 0`, never if `!(g > 0)`.
#[inline(always)]
fn closing_time(g: f64, gap: f64, now: f64) -> f64 {
    let t = if gap <= 0.0 { now } else { now + gap / g };
    if g > 0.0 { t } else { f64::INFINITY }
}

/// [`predict`] (offset 0) for a gap whose right particle was stamped at `now` (it has
/// just collided: it is at `x` with velocity `u`), bit for bit: such a particle's
/// `at(now)` is `x` up to the sign of a zero, which changes no prediction.
#[inline(always)]
fn predict_fresh_right(left: &Particle, x: f64, u: f64, now: f64) -> f64 {
    closing_time(left.u - u, x - left.at(now), now)
}

/// [`predict`] (offset 0) for a gap whose left particle was stamped at `now`, at `x`
/// with velocity `u`; see [`predict_fresh_right`].
#[inline(always)]
fn predict_fresh_left(x: f64, u: f64, right: &Particle, now: f64) -> f64 {
    closing_time(u - right.u, right.at(now) - x, now)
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
        let times = (0..n).map(|k| {
            let (i, j, offset) = gap_particles(k, n, length);
            predict(&particles[i], &particles[j], offset, 0.0)
        });
        let tree = Tournament::new(times);
        FastEngine {
            law,
            length,
            particles,
            tree,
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

    /// Re-predicts gap `k` right after its own collision, when its two particles are
    /// separating (`g = -r g_before <= 0`) except in degenerate cases: the branch of
    /// [`predict`] is then almost always the same, and the division is skipped.
    #[inline(always)]
    fn rekey_collided(&mut self, k: usize) {
        let n = self.particles.len();
        let (i, j, offset) = gap_particles(k, n, self.length);
        let time = predict(&self.particles[i], &self.particles[j], offset, self.now);
        self.tree.set(k, time);
    }

    /// The collision at gap `k` and its updates where the touched gaps are not one
    /// window of the particle array: `k` in the last two gaps or `k = 0` (three of `N`
    /// gaps), and `N = 2`.
    #[inline(never)]
    fn boundary(&mut self, k: usize, time: f64) -> Collision {
        let n = self.particles.len();
        let (i, j, offset) = gap_particles(k, n, self.length);
        let mut left = self.particles[i];
        let mut right = self.particles[j];
        let event = execute(&mut left, &mut right, offset, time, &self.law);
        self.particles[i] = left;
        self.particles[j] = right;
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
            self.rekey_collided(k);
            self.rekey(k + 1);
            self.tree.repair_three(k);
        }
        event
    }

    #[inline(always)]
    fn rekey(&mut self, k: usize) {
        let n = self.particles.len();
        let (i, j, offset) = gap_particles(k, n, self.length);
        let time = predict_branch_free(&self.particles[i], &self.particles[j], offset, self.now);
        self.tree.set(k, time);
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
        EngineError::check_forward(self.now, until)?;
        let mut next = self.tree.min();
        loop {
            let (time, k) = next;
            if !due(time, until) {
                break;
            }
            self.guard.check(time)?;
            self.now = time;
            // Away from the wrap-around (all but three gaps), the four particles of the
            // three touched gaps are one window of the particle array: one bounds check,
            // offsets 0, and the two that collide are not advanced again (they stand at
            // `now`). The collided gap's prediction then needs no arithmetic: both stand
            // at the meeting point, so it closes at once if they still approach, never
            // otherwise (what `predict` computes, bit for bit).
            let window = self
                .particles
                .get_mut(k.wrapping_sub(1)..)
                .and_then(|s| s.first_chunk_mut::<4>());
            let event = if let Some([a, left, right, b]) = window {
                let event = execute(left, right, 0.0, time, &self.law);
                let before = predict_fresh_right(a, left.x, left.u, time);
                let own = if left.u - right.u > 0.0 {
                    time
                } else {
                    f64::INFINITY
                };
                let after = predict_fresh_left(right.x, right.u, b, time);
                self.tree.set(k - 1, before);
                self.tree.set(k, own);
                self.tree.set(k + 1, after);
                next = self.tree.repair_three(k);
                event
            } else {
                let event = self.boundary(k, time);
                next = self.tree.min();
                event
            };
            // The counters of `Counters::count`, without its branch: whether a collision
            // is elastic is a weighted coin toss (mispredicted ~0.3 times per event).
            let elastic = u64::from(event.r == 1.0);
            self.counters.collisions += 1;
            self.counters.elastic += elastic;
            self.counters.inelastic += 1 - elastic;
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
        std::mem::size_of_val(self)
            + self.particles.capacity() * std::mem::size_of::<Particle>()
            + self.tree.bytes()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use rand::{Rng, SeedableRng};

    proptest! {
        /// The branch-free prediction is the shared one, bit for bit, including the
        /// `now` of a gap that rounding closed and `+inf` for gaps that open.
        #[test]
        fn branch_free_prediction_is_predict(
            x in -50.0f64..50.0, dx in -1e-9f64..3.0, ul in -3.0f64..3.0, du in -1.0f64..1.0,
            tl in 0.0f64..5.0, tr in 0.0f64..5.0, ahead in 0.0f64..5.0, wrap: bool,
        ) {
            let offset = if wrap { 100.0 } else { 0.0 };
            let left = Particle { x, u: ul, t: tl };
            let right = Particle { x: x + dx - offset, u: ul - du, t: tr };
            let now = tl.max(tr) + ahead;
            let a = predict(&left, &right, offset, now);
            let b = predict_branch_free(&left, &right, offset, now);
            prop_assert_eq!(a.to_bits(), b.to_bits());
        }
    }

    proptest! {
        /// The predictions for a gap with one particle that has just collided (stamped
        /// at `now`) are the shared ones, bit for bit, zeros of either sign included.
        #[test]
        fn fresh_particle_predictions_are_predict(
            x in prop_oneof![Just(0.0f64), Just(-0.0f64), -50.0f64..50.0],
            dx in prop_oneof![Just(0.0f64), Just(-0.0f64), -1e-9f64..3.0],
            u in -3.0f64..3.0, du in prop_oneof![Just(0.0f64), -1.0f64..1.0],
            t in 0.0f64..5.0, ahead in 0.0f64..5.0,
        ) {
            let now = t + ahead;
            // a particle that collided at `now` beside one stamped earlier
            let fresh = Particle { x, u, t: now };
            let old = Particle { x: x + dx - u * ahead, u: u - du, t };
            let mirrored = Particle { x: x - dx + u * ahead, u: u + du, t };
            let a = predict(&fresh, &old, 0.0, now);
            let b = predict_fresh_left(fresh.x, fresh.u, &old, now);
            prop_assert_eq!(a.to_bits(), b.to_bits());
            let a = predict(&mirrored, &fresh, 0.0, now);
            let b = predict_fresh_right(&mirrored, fresh.x, fresh.u, now);
            prop_assert_eq!(a.to_bits(), b.to_bits());
            // both fresh at one meeting point: closes at once iff they approach
            let other = Particle { x, u: u - du, t: now };
            let own = if fresh.u - other.u > 0.0 { now } else { f64::INFINITY };
            prop_assert_eq!(predict(&fresh, &other, 0.0, now).to_bits(), own.to_bits());
        }
    }

    /// Random updates of up to three neighbouring slots (wrapping like the ring's gaps),
    /// with ties and infinities, checked against a linear scan after each, for sizes
    /// around powers of two.
    #[test]
    fn tournament_tracks_the_minimum() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        for n in [2usize, 3, 4, 5, 7, 8, 9, 16, 17, 31, 33, 100] {
            let mut times: Vec<f64> = (0..n).map(|_| rng.random::<f64>()).collect();
            let mut t = Tournament::new(times.iter().copied());
            for _ in 0..2000 {
                let k = rng.random_range(0..n);
                let touched = [(k + n - 1) % n, k, (k + 1) % n];
                for &g in &touched {
                    let x: f64 = rng.random();
                    // a few coarse values so that equal times (ties) are common
                    times[g] = if x < 0.2 {
                        f64::INFINITY
                    } else if x < 0.5 {
                        (x * 10.0).floor()
                    } else {
                        x * 10.0
                    };
                    t.set(g, times[g]);
                }
                if k >= 1 && k + 1 < n {
                    let top = t.repair_three(k);
                    assert_eq!(top, t.min(), "n = {n}");
                } else {
                    for &g in &touched {
                        t.repair(g, g);
                    }
                }
                let best = (0..n)
                    .min_by(|&a, &b| times[a].total_cmp(&times[b]).then(a.cmp(&b)))
                    .unwrap();
                assert_eq!(t.min(), (times[best], best), "n = {n}");
            }
            let node = |v: usize| Node {
                time: t.time[v],
                slot: t.slot[v],
            };
            for v in 1..t.p {
                assert_eq!(node(v), play(node(2 * v), node(2 * v + 1)));
            }
        }
    }
}

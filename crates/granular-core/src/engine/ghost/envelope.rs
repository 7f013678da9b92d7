//! The kinetic envelope of one train: a kinetic tournament over its ghost lines.
//!
//! A train's members move as free lines `x + u (s - t)` while they are members. The
//! tournament is a complete binary tree over `p` slots (a power of two; leaves
//! `p..2p`, internal nodes `1..p`, node `v` has children `2v`, `2v + 1`). Every node
//! holds, at the time it was last computed, the winner of its subtree for the **top**
//! (largest position: the train's rightmost particle) and for the **bottom** (smallest:
//! the leftmost), and for each side a *validity*: the earliest time at which any
//! certificate in its subtree fails. A node's own certificate is the time the losing
//! child's winner overtakes the winning child's (never, if it is not faster outwards).
//! So the root's top is right from the last computation until the root's top validity,
//! and the same for the bottom.
//!
//! - **Replacing a slot** (a ghost leaves or joins) recomputes the path from its leaf
//!   to the root, each side stopping where a node comes out unchanged.
//! - **A failed certificate** is processed at its time `tau` by recomputing, bottom-up,
//!   every node whose subtree holds a certificate `<= tau` (`fix`), one side at a time.
//! - **Empty slots** hold two sentinel ghosts (at `-inf` for the top, `+inf` for the
//!   bottom) that lose every match, so no match tests for emptiness.
//!
//! **Matches.** The winner is the ghost ahead at the node's time; a tie goes to the one
//! moving outwards faster (it is ahead an instant later), then to the outer key (two
//! ghosts on one line keep their key order, as in [`super::crossings`]). A lead so small
//! that the loser's overtaking time rounds to the node's time itself goes to the faster
//! ghost, so every certificate is strictly later than the time it was computed at and
//! processing certificates always makes progress.
//!
//! **Leaf order.** Any order is correct; the order decides how often certificates fail.
//! Siblings in position order are the pairs that collide next, and their certificates
//! fail at the collision rate; siblings in velocity order overtake each other slowly
//! (measured in `docs/performance.md`, "The ghost engine"). Trains are therefore built
//! with their ghosts spread over the slots in velocity order, and a joining ghost takes
//! the free slot nearest its velocity's place ([`Envelope::slot_near`]); a ghost moved
//! across a boundary takes the one nearest the ghost it has just passed
//! ([`Envelope::slot_beside`]), which stays the winner of every subtree holding both.

use super::free_slots::nearest_zero;

/// Blocks of at most this many slots keep no tournament winners: their root (top,
/// bottom and validities) is found by a scan of the members ([`Envelope::scan`]), whose
/// validities are the exact times the top or bottom changes, so a small train's
/// certificates fail only when its top or bottom does. Their velocity ranges are kept
/// as in larger blocks (for [`Envelope::slot_near`]).
pub(crate) const SCAN_SLOTS: usize = 8;

/// A free ghost line: position `x` at time `t`, velocity `u`, and the key that orders it
/// against the other members of its train as they stood when it joined.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Ghost {
    pub(crate) x: f64,
    pub(crate) u: f64,
    pub(crate) t: f64,
    pub(crate) key: i64,
}

impl Ghost {
    /// Position at time `s`.
    #[inline(always)]
    pub(crate) fn at(&self, s: f64) -> f64 {
        self.x + self.u * (s - self.t)
    }
}

/// The ghost that fills empty slots for the top matches (it is never ahead).
pub(crate) const TOP_SENTINEL: Ghost = Ghost {
    x: f64::NEG_INFINITY,
    u: 0.0,
    t: 0.0,
    key: i64::MIN,
};

/// The ghost that fills empty slots for the bottom matches (it is never behind).
pub(crate) const BOTTOM_SENTINEL: Ghost = Ghost {
    x: f64::INFINITY,
    u: 0.0,
    t: 0.0,
    key: i64::MAX,
};

/// One node: the slots of its subtree's top and bottom winners and their validities.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Node {
    pub(crate) tv: f64,
    pub(crate) bv: f64,
    pub(crate) top: u32,
    pub(crate) bot: u32,
}

/// The smallest and largest velocity in a subtree (`+inf, -inf` if it is empty).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Range {
    pub(crate) lo: f64,
    pub(crate) hi: f64,
}

impl Range {
    pub(crate) const EMPTY: Range = Range {
        lo: f64::INFINITY,
        hi: f64::NEG_INFINITY,
    };

    #[inline(always)]
    fn union(a: Range, b: Range) -> Range {
        Range {
            lo: if b.lo < a.lo { b.lo } else { a.lo },
            hi: if b.hi > a.hi { b.hi } else { a.hi },
        }
    }

    /// The span `hi - lo` of the range with `u` added.
    #[inline(always)]
    pub(crate) fn span_with(&self, u: f64) -> f64 {
        self.hi.max(u) - self.lo.min(u)
    }
}

/// One side of a candidate in a match: its winner's slot and ghost, its subtree's
/// extreme velocity on that side (the largest for the top, the smallest for the
/// bottom) and how long its winner is known to be its subtree's.
#[derive(Debug, Clone, Copy)]
struct Side<'g> {
    slot: u32,
    ghost: &'g Ghost,
    extreme: f64,
    valid: f64,
}

/// The match between two sibling subtrees' winners at `now`, for the top (`UP`) or the
/// bottom: the winner's slot and until when it holds.
///
/// The winner is the one ahead (outwards); a tie goes to the one moving outwards
/// faster, then to the outer key; a lead so small that the loser's overtaking time
/// rounds to `now` goes to the faster one. The winner holds against the losing subtree
/// until the earlier of the loser's overtaking time (`cert`) and the time the losing
/// subtree could have caught up anyhow: nothing in it moves outwards faster than its
/// extreme velocity, so from its winner's position at `now` it reaches the winner no
/// earlier than `bound`, and not before its own winner is known to change (`valid`).
/// So the winner holds until `min(valid of its own subtree, cert, max(valid of the
/// losing subtree, bound))`: a change deep inside the
/// losing subtree that cannot threaten the winner does not wake the tree up, and a
/// certificate processed at `now` always yields a time later than `now`.
#[inline(always)]
fn duel<const UP: bool>(a: Side<'_>, b: Side<'_>, now: f64) -> (u32, f64) {
    let s = if UP { 1.0 } else { -1.0 };
    let (pa, pb) = (s * a.ghost.at(now), s * b.ghost.at(now));
    let (ua, ub) = (s * a.ghost.u, s * b.ghost.u);
    let outer_b = if UP {
        b.ghost.key > a.ghost.key
    } else {
        b.ghost.key < a.ghost.key
    };
    let b_ahead = pb > pa || (pb == pa && (ub > ua || (ub == ua && outer_b)));
    let (w, l, pw, pl, uw, ul) = if b_ahead {
        (b, a, pb, pa, ub, ua)
    } else {
        (a, b, pa, pb, ua, ub)
    };
    let lead = pw - pl;
    if ul > uw {
        let cert = now + lead / (ul - uw);
        if cert > now {
            // the slower one leads; the faster loser overtakes at `cert` (its subtree's
            // extreme is at least its own velocity, unless it is empty)
            let ext = s * l.extreme;
            let bound = if ext > uw {
                now + lead / (ext - uw)
            } else {
                f64::INFINITY
            };
            return (w.slot, w.valid.min(cert.min(l.valid.max(bound))));
        }
        // a lead below rounding: the faster one wins and is never overtaken by the
        // other; its subtree is bounded as below
        let (w, l, pw, pl, uw) = (l, w, pl, pw, ul);
        let ext = s * l.extreme;
        let bound = if ext > uw {
            now + (pw - pl) / (ext - uw)
        } else {
            f64::INFINITY
        };
        return (w.slot, w.valid.min(l.valid.max(bound)));
    }
    let ext = s * l.extreme;
    let bound = if ext > uw {
        now + lead / (ext - uw)
    } else {
        f64::INFINITY
    };
    (w.slot, w.valid.min(l.valid.max(bound)))
}

/// A train's envelope, borrowed from the arena: `p` slots of ghosts (plus the two
/// sentinels at `p` and `p + 1`), the `p - 1` internal nodes and velocity ranges
/// (index `1..p`; a leaf's are read off its slot), and the occupancy bits of the slots.
#[derive(Debug)]
pub(crate) struct Envelope<'a> {
    pub(crate) p: usize,
    pub(crate) ghosts: &'a mut [Ghost],
    pub(crate) nodes: &'a mut [Node],
    pub(crate) range: &'a mut [Range],
    pub(crate) used: &'a mut [u64],
}

impl Envelope<'_> {
    /// The top of node `v` from its children at `now`: winner and until when it holds.
    #[inline(always)]
    fn top_of(&self, v: usize, now: f64) -> (u32, f64) {
        let ((l, lr), (r, rr)) = (self.child(2 * v), self.child(2 * v + 1));
        let g = &*self.ghosts;
        duel::<true>(
            Side {
                slot: l.top,
                ghost: &g[l.top as usize],
                extreme: lr.hi,
                valid: l.tv,
            },
            Side {
                slot: r.top,
                ghost: &g[r.top as usize],
                extreme: rr.hi,
                valid: r.tv,
            },
            now,
        )
    }

    /// The bottom's mirror of [`Envelope::top_of`].
    #[inline(always)]
    fn bottom_of(&self, v: usize, now: f64) -> (u32, f64) {
        let ((l, lr), (r, rr)) = (self.child(2 * v), self.child(2 * v + 1));
        let g = &*self.ghosts;
        duel::<false>(
            Side {
                slot: l.bot,
                ghost: &g[l.bot as usize],
                extreme: lr.lo,
                valid: l.bv,
            },
            Side {
                slot: r.bot,
                ghost: &g[r.bot as usize],
                extreme: rr.lo,
                valid: r.bv,
            },
            now,
        )
    }

    /// Whether slot `s` holds a ghost.
    #[inline]
    pub(crate) fn is_used(&self, s: usize) -> bool {
        self.used[s / 64] >> (s % 64) & 1 == 1
    }

    /// The leaf of slot `s` as it is now (empty or holding its ghost).
    fn leaf(&self, s: usize) -> (Node, Range) {
        if self.is_used(s) {
            let u = self.ghosts[s].u;
            (
                Node {
                    tv: f64::INFINITY,
                    bv: f64::INFINITY,
                    top: s as u32,
                    bot: s as u32,
                },
                Range { lo: u, hi: u },
            )
        } else {
            (
                Node {
                    tv: f64::INFINITY,
                    bv: f64::INFINITY,
                    top: self.p as u32,
                    bot: self.p as u32 + 1,
                },
                Range::EMPTY,
            )
        }
    }

    /// Node `c` and its range: an internal node's stored ones, or a leaf's (`c >= p`),
    /// which are not stored but read off its slot.
    #[inline(always)]
    fn child(&self, c: usize) -> (Node, Range) {
        if c >= self.p {
            self.leaf(c - self.p)
        } else {
            (self.nodes[c], self.range[c])
        }
    }

    /// The root: the train's top and bottom and their validities.
    #[cfg(test)]
    pub(crate) fn root(&self) -> Node {
        self.child(1).0
    }

    /// The velocity range of the train.
    #[cfg(test)]
    pub(crate) fn root_range(&self) -> Range {
        self.child(1).1
    }

    /// Empties every slot and writes the sentinels (a fresh block).
    pub(crate) fn clear(&mut self) {
        let p = self.p;
        self.ghosts[p] = TOP_SENTINEL;
        self.ghosts[p + 1] = BOTTOM_SENTINEL;
        self.used.fill(0);
        let (leaf, range) = self.leaf(0);
        self.nodes.fill(leaf);
        self.range.fill(range);
    }

    /// Puts `ghost` into the empty slot `s` without updating the tree (for [`build`]).
    ///
    /// [`build`]: Envelope::build
    pub(crate) fn place(&mut self, s: usize, ghost: Ghost) {
        self.ghosts[s] = ghost;
        self.used[s / 64] |= 1 << (s % 64);
    }

    /// Recomputes every node from the slots, at time `now`.
    pub(crate) fn build(&mut self, now: f64) {
        let p = self.p;
        for v in (1..p).rev() {
            self.range[v] = Range::union(self.child(2 * v).1, self.child(2 * v + 1).1);
            if p <= SCAN_SLOTS {
                continue;
            }
            let (top, tv) = self.top_of(v, now);
            let (bot, bv) = self.bottom_of(v, now);
            self.nodes[v] = Node { tv, bv, top, bot };
        }
        if p <= SCAN_SLOTS && p > 1 {
            self.scan(now);
        }
    }

    /// The root of a small block ([`SCAN_SLOTS`]) from its members at `now`.
    fn scan(&mut self, now: f64) {
        let (top, tv) = self.scan_side::<true>(now);
        let (bot, bv) = self.scan_side::<false>(now);
        self.nodes[1] = Node { tv, bv, top, bot };
    }

    /// The top (`UP`) or bottom of a small block at `now` and until when it holds.
    ///
    /// The leader is the one ahead outwards, then the one moving outwards faster, then
    /// the outer key (the matches' order). It holds until the first time a faster
    /// member overtakes it; a member that would overtake it at a time that rounds to
    /// `now` (a lead below rounding) takes the lead instead, as in the matches, so the
    /// validity is always later than `now`. Each hand-over goes to a faster member, so
    /// the loop ends.
    fn scan_side<const UP: bool>(&self, now: f64) -> (u32, f64) {
        let sign = if UP { 1.0 } else { -1.0 };
        let g = &*self.ghosts;
        // the members' slots, outward positions and velocities at `now`
        let (mut slot, mut pos, mut vel) =
            ([0usize; SCAN_SLOTS], [0.0; SCAN_SLOTS], [0.0; SCAN_SLOTS]);
        let mut m = 0;
        let mut bits = self.used[0] & ((1u64 << self.p) - 1);
        while bits != 0 {
            let i = bits.trailing_zeros() as usize;
            bits &= bits - 1;
            (slot[m], pos[m], vel[m]) = (i, sign * g[i].at(now), sign * g[i].u);
            m += 1;
        }
        if m == 0 {
            let empty = if UP { self.p } else { self.p + 1 };
            return (empty as u32, f64::INFINITY);
        }
        let outer = |a: i64, b: i64| if UP { a > b } else { a < b };
        let mut w = 0;
        for i in 1..m {
            if pos[i] > pos[w]
                || (pos[i] == pos[w]
                    && (vel[i] > vel[w]
                        || (vel[i] == vel[w] && outer(g[slot[i]].key, g[slot[w]].key))))
            {
                w = i;
            }
        }
        loop {
            let (mut first, mut by) = (f64::INFINITY, w);
            for i in 0..m {
                if vel[i] > vel[w] {
                    let c = now + (pos[w] - pos[i]) / (vel[i] - vel[w]);
                    if c < first || (c == first && vel[i] > vel[by]) {
                        (first, by) = (c, i);
                    }
                }
            }
            if first > now {
                return (slot[w] as u32, first);
            }
            w = by;
        }
    }

    /// Writes `ghost` into slot `s` (`None` empties it) and recomputes the path to the
    /// root at time `now`. Returns the number of nodes recomputed.
    pub(crate) fn set(&mut self, s: usize, ghost: Option<Ghost>, now: f64) -> u32 {
        if self.is_used(s) {
            self.vacate(s);
        }
        self.refill(s, ghost, now)
    }

    /// Empties slot `s` and brings the velocity ranges up to date, leaving the winners
    /// for [`Envelope::refill`], which must follow before the tree is used.
    pub(crate) fn vacate(&mut self, s: usize) {
        self.used[s / 64] &= !(1 << (s % 64));
        self.climb_range(s);
    }

    /// After [`Envelope::vacate`] (or on an empty slot): puts `ghost` into slot `s`
    /// (or leaves it empty) and recomputes the winners at `now`.
    ///
    /// A node whose winner was the slot's old ghost is recomputed (removing a line can
    /// only change the nodes it had won; elsewhere the winner is still the maximum of
    /// the others and its validity still a bound, as fewer lines cannot come earlier);
    /// every ancestor is looked at, as a lazily updated node below may no longer name
    /// the old ghost while an ancestor still does.
    /// A new ghost is checked against every ancestor's winner: a node is recomputed only
    /// if the ghost is ahead of its winner or level with it now, or would overtake it
    /// before the node's validity runs out (one division); otherwise its winner and
    /// validity are still right. So leaving at the top recomputes the top side of one
    /// path and nothing of the bottom, and joining at the top the same. One call does
    /// both when a ghost replaces another in the same slot. Returns the nodes
    /// recomputed.
    pub(crate) fn refill(&mut self, s: usize, ghost: Option<Ghost>, now: f64) -> u32 {
        if let Some(g) = ghost {
            self.ghosts[s] = g;
            self.used[s / 64] |= 1 << (s % 64);
            self.climb_range(s);
        }
        if self.p <= SCAN_SLOTS {
            if self.p > 1 {
                self.scan(now);
            }
            return 1;
        }
        let s32 = s as u32;
        let g = self.ghosts[s];
        let pg = g.at(now);
        let new = ghost.is_some();
        let mut v = (self.p + s) >> 1;
        let mut done = 0;
        // To the root: an ancestor may still name the old ghost as its winner after a
        // node below it moved on (a node below is brought up to date lazily, the
        // ancestor's winner stays right until its own validity), so the climb cannot
        // stop at the first node the old ghost no longer wins.
        while v >= 1 {
            let node = self.nodes[v];
            let mut redo_top = node.top == s32;
            let mut redo_bot = node.bot == s32;
            if new && !redo_top {
                let w = &self.ghosts[node.top as usize];
                let pw = w.at(now);
                redo_top = pg > pw
                    || (pg == pw && (g.u > w.u || (g.u == w.u && g.key > w.key)))
                    || (g.u > w.u && now + (pw - pg) / (g.u - w.u) < node.tv);
            }
            if new && !redo_bot {
                let w = &self.ghosts[node.bot as usize];
                let pw = w.at(now);
                redo_bot = pg < pw
                    || (pg == pw && (g.u < w.u || (g.u == w.u && g.key < w.key)))
                    || (g.u < w.u && now + (pg - pw) / (w.u - g.u) < node.bv);
            }
            if redo_top {
                done += self.fresh_children(v, now, true) + 1;
                let (w, tv) = self.top_of(v, now);
                self.nodes[v].top = w;
                self.nodes[v].tv = tv;
            }
            if redo_bot {
                done += self.fresh_children(v, now, false) + 1;
                let (w, bv) = self.bottom_of(v, now);
                self.nodes[v].bot = w;
                self.nodes[v].bv = bv;
            }
            v >>= 1;
        }
        done
    }

    /// Recomputes the velocity ranges above slot `s` until one comes out unchanged.
    fn climb_range(&mut self, s: usize) {
        let mut v = (self.p + s) >> 1;
        while v >= 1 {
            let u = Range::union(self.child(2 * v).1, self.child(2 * v + 1).1);
            if u == self.range[v] {
                break;
            }
            self.range[v] = u;
            v >>= 1;
        }
    }

    /// Brings node `v`'s children up to date at `now` on one side if they are stale
    /// (usually they are not); returns the nodes recomputed.
    #[inline(always)]
    fn fresh_children(&mut self, v: usize, now: f64, top: bool) -> u32 {
        let mut done = 0;
        if 2 * v < self.p {
            for c in [2 * v, 2 * v + 1] {
                let valid = if top {
                    self.nodes[c].tv
                } else {
                    self.nodes[c].bv
                };
                if valid <= now {
                    done += self.fix(c, now, top);
                }
            }
        }
        done
    }

    /// Brings the root's top up to date at `tau` after its validity ran out: recomputes
    /// at `tau`, bottom up, every node on the way whose winner is no longer known to be
    /// right (its validity is `<= tau`). Subtrees whose winners cannot matter yet stay as
    /// they are, to be brought up to date when they do. Returns the nodes recomputed.
    pub(crate) fn fix_top(&mut self, tau: f64) -> u32 {
        if self.p == 1 {
            return 0;
        }
        if self.p <= SCAN_SLOTS {
            (self.nodes[1].top, self.nodes[1].tv) = self.scan_side::<true>(tau);
            return 1;
        }
        self.fix(1, tau, true)
    }

    /// [`Envelope::fix_top`] for the bottom.
    pub(crate) fn fix_bottom(&mut self, tau: f64) -> u32 {
        if self.p == 1 {
            return 0;
        }
        if self.p <= SCAN_SLOTS {
            (self.nodes[1].bot, self.nodes[1].bv) = self.scan_side::<false>(tau);
            return 1;
        }
        self.fix(1, tau, false)
    }

    fn fix(&mut self, v: usize, tau: f64, top: bool) -> u32 {
        if v >= self.p {
            return 0;
        }
        let n = self.nodes[v];
        if (if top { n.tv } else { n.bv }) > tau {
            return 0;
        }
        let k = self.fix(2 * v, tau, top) + self.fix(2 * v + 1, tau, top);
        if top {
            let (w, tv) = self.top_of(v, tau);
            self.nodes[v].top = w;
            self.nodes[v].tv = tv;
        } else {
            let (w, bv) = self.bottom_of(v, tau);
            self.nodes[v].bot = w;
            self.nodes[v].bv = bv;
        }
        k + 1
    }

    /// The empty slot nearest to where a ghost of velocity `u` belongs in the slots'
    /// velocity order, or `None` if every slot is used. The place is found by descending
    /// the tree on the velocity ranges (right if `u` is at least the right subtree's
    /// smallest velocity), the empty slot by scanning the occupancy bits outwards.
    pub(crate) fn slot_near(&self, u: f64) -> Option<usize> {
        let p = self.p;
        let mut v = 1;
        while v < p {
            v = 2 * v + usize::from(u >= self.child(2 * v + 1).1.lo);
        }
        let s = v - p;
        // Next to a slower ghost, prefer the free slot above it; else below.
        let up = self.is_used(s) && self.ghosts[s].u <= u;
        nearest_zero(self.used, p, s, up)
    }

    /// The empty slot nearest to slot `s`: its sibling if that is empty, else the
    /// nearest one (ties to the upper one if `up`), or `None` if every slot is used.
    pub(crate) fn slot_beside(&self, s: usize, up: bool) -> Option<usize> {
        if self.p > 1 && !self.is_used(s ^ 1) {
            return Some(s ^ 1);
        }
        nearest_zero(self.used, self.p, s, up)
    }

    /// The occupied slots, in slot order.
    pub(crate) fn members(&self) -> impl Iterator<Item = usize> + '_ {
        let p = self.p;
        self.used.iter().enumerate().flat_map(move |(w, &bits)| {
            let mut b = bits;
            std::iter::from_fn(move || {
                if b == 0 {
                    return None;
                }
                let i = b.trailing_zeros() as usize;
                b &= b - 1;
                Some(w * 64 + i)
            })
            .filter(move |&s| s < p)
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    struct Owned {
        p: usize,
        ghosts: Vec<Ghost>,
        nodes: Vec<Node>,
        range: Vec<Range>,
        used: Vec<u64>,
    }

    impl Owned {
        fn new(p: usize) -> Owned {
            let mut o = Owned {
                p,
                ghosts: vec![TOP_SENTINEL; p + 2],
                nodes: vec![
                    Node {
                        tv: 0.0,
                        bv: 0.0,
                        top: 0,
                        bot: 0
                    };
                    p
                ],
                range: vec![Range::EMPTY; p],
                used: vec![0; p.div_ceil(64)],
            };
            o.env().clear();
            o
        }
        fn env(&mut self) -> Envelope<'_> {
            Envelope {
                p: self.p,
                ghosts: &mut self.ghosts,
                nodes: &mut self.nodes,
                range: &mut self.range,
                used: &mut self.used,
            }
        }
    }

    /// The brute-force top and bottom of the members at `s`, with the tie rules.
    fn brute(e: &Envelope<'_>, s: f64) -> (Option<usize>, Option<usize>) {
        let better_top = |a: &Ghost, b: &Ghost| {
            let (pa, pb) = (a.at(s), b.at(s));
            pa > pb || (pa == pb && (a.u > b.u || (a.u == b.u && a.key > b.key)))
        };
        let better_bot = |a: &Ghost, b: &Ghost| {
            let (pa, pb) = (a.at(s), b.at(s));
            pa < pb || (pa == pb && (a.u < b.u || (a.u == b.u && a.key < b.key)))
        };
        let (mut top, mut bot): (Option<usize>, Option<usize>) = (None, None);
        for i in e.members() {
            let g = &e.ghosts[i];
            if top.is_none_or(|t| better_top(g, &e.ghosts[t])) {
                top = Some(i);
            }
            if bot.is_none_or(|b| better_bot(g, &e.ghosts[b])) {
                bot = Some(i);
            }
        }
        (top, bot)
    }

    /// Random lines replaced at random times, certificates processed as they fail:
    /// at every step the root's top and bottom are the brute-force ones, and the
    /// validities are never in the past.
    #[test]
    fn tournament_follows_the_envelopes() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
        for p in [1usize, 2, 4, 8, 64, 128] {
            let mut o = Owned::new(p);
            let mut now = 0.0;
            let mut key = 0i64;
            let mut line = |rng: &mut rand_chacha::ChaCha8Rng, now: f64| {
                key += 1;
                // coarse values, so that ties and equal velocities happen
                Ghost {
                    x: (rng.random_range(0..20) as f64) * 0.5,
                    u: (rng.random_range(0..8) as f64) * 0.25 - 1.0,
                    t: now,
                    key,
                }
            };
            for s in 0..p {
                if rng.random_bool(0.7) {
                    let g = line(&mut rng, 0.0);
                    o.env().place(s, g);
                }
            }
            o.env().build(0.0);
            for _ in 0..400 {
                // advance to a random time, processing failures on the way
                let target = now + rng.random_range(0.0..0.7);
                loop {
                    let root = o.env().root();
                    let tau = root.tv.min(root.bv);
                    if tau > target {
                        break;
                    }
                    assert!(tau >= now, "validity {tau} in the past of {now}");
                    now = tau;
                    if root.tv <= root.bv {
                        o.env().fix_top(tau);
                    } else {
                        o.env().fix_bottom(tau);
                    }
                }
                now = target;
                let e = o.env();
                let (top, bot) = brute(&e, now);
                let root = e.root();
                if let (Some(t), Some(b)) = (top, bot) {
                    // The same ghost, or (a lead below rounding that went to the
                    // faster one) a ghost at the same place.
                    let at = |i: u32| e.ghosts[i as usize].at(now);
                    assert!(
                        root.top as usize == t || (at(root.top) - at(t as u32)).abs() < 1e-12,
                        "top, p = {p}, now {now}: root {root:?} brute {t}, ghosts {:?} used {:?} nodes {:?}",
                        e.ghosts,
                        e.used,
                        e.nodes
                    );
                    assert!(
                        root.bot as usize == b || (at(root.bot) - at(b as u32)).abs() < 1e-12,
                        "bottom, p = {p} now {now}: root {root:?} brute {b} ghosts {:?} used {:?} nodes {:?} range {:?}",
                        e.ghosts,
                        e.used,
                        e.nodes,
                        e.range
                    );
                } else {
                    assert_eq!(root.top as usize, p);
                }
                let range = e.root_range();
                let (lo, hi) = e
                    .members()
                    .map(|i| e.ghosts[i].u)
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), u| {
                        (a.min(u), b.max(u))
                    });
                assert_eq!((range.lo, range.hi), (lo, hi));
                // replace a random slot
                let s = rng.random_range(0..p);
                let g = if rng.random_bool(0.6) {
                    Some(line(&mut rng, now))
                } else {
                    None
                };
                let before = o.nodes.clone();
                o.env().set(s, g, now);
                let e = o.env();
                for v in 1..p {
                    if e.nodes[v].tv <= now || (p <= SCAN_SLOTS && v > 1) {
                        continue; // stale, and allowed to be (small blocks keep only a root)
                    }
                    // every node known to be right has its subtree's top
                    let mut best: Option<usize> = None;
                    let lo = v << (p.trailing_zeros() - (usize::BITS - 1 - v.leading_zeros()));
                    let width = p >> (usize::BITS - 1 - v.leading_zeros());
                    for i in (lo - p)..(lo - p + width) {
                        if e.is_used(i) {
                            let gi = e.ghosts[i];
                            if best.is_none_or(|b| {
                                let gb = e.ghosts[b];
                                gi.at(now) > gb.at(now) || (gi.at(now) == gb.at(now) && gi.u > gb.u)
                            }) {
                                best = Some(i);
                            }
                        }
                    }
                    if let Some(b) = best {
                        let at = |i: u32| e.ghosts[i as usize].at(now);
                        assert!(
                            e.nodes[v].top as usize == b
                                || (at(e.nodes[v].top) - at(b as u32)).abs() < 1e-12,
                            "node {v} after set({s}, {g:?}) at {now}: {:?} want {b}; before {before:?} after {:?} used {:?} ghosts {:?}",
                            e.nodes[v],
                            e.nodes,
                            e.used,
                            e.ghosts
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn slot_near_keeps_velocity_order() {
        let mut o = Owned::new(16);
        for (s, u) in [(0usize, -1.0f64), (4, -0.5), (8, 0.0), (12, 0.5)] {
            o.env().place(
                s,
                Ghost {
                    x: 0.0,
                    u,
                    t: 0.0,
                    key: s as i64,
                },
            );
        }
        o.env().build(0.0);
        let e = o.env();
        assert_eq!(e.slot_near(-0.75), Some(1));
        assert_eq!(e.slot_near(0.25), Some(9));
        assert_eq!(e.slot_near(2.0), Some(13));
        assert_eq!(e.slot_near(-3.0), Some(1));
        assert_eq!(e.members().collect::<Vec<_>>(), vec![0, 4, 8, 12]);
    }

    #[test]
    fn slot_beside_takes_the_sibling_first() {
        let filled = |slots: &[usize], p: usize| {
            let mut o = Owned::new(p);
            for &s in slots {
                let g = Ghost {
                    x: 0.0,
                    u: s as f64,
                    t: 0.0,
                    key: s as i64,
                };
                o.env().place(s, g);
            }
            o
        };
        // the sibling when free, whatever the tie direction
        let mut o = filled(&[4, 6, 7], 16);
        assert_eq!(o.env().slot_beside(4, true), Some(5));
        assert_eq!(o.env().slot_beside(4, false), Some(5));
        // sibling used: the nearest free slot, ties by direction
        assert_eq!(o.env().slot_beside(6, true), Some(5));
        let mut o = filled(&[5, 6, 7], 16);
        assert_eq!(o.env().slot_beside(6, true), Some(8));
        assert_eq!(o.env().slot_beside(6, false), Some(4));
        assert_eq!(o.env().slot_beside(7, false), Some(8));
        assert_eq!(filled(&[0, 1], 2).env().slot_beside(0, true), None);
    }
}

//! The ghost engine's events: a collision between two trains, and what it does to them
//! (ghosts leaving and joining, new trains; the merges that follow are in
//! [`super::merge`]), certificate failures, predictions.

use super::arena::{Arena, Block, key_words};
use super::crossings;
use super::envelope::Ghost;
use super::{GhostEngine, Pending};
use crate::collision::collide;
use crate::engine::Collision;
use crate::restitution::Restitution;

/// Time at which ghost `a` (the left train's top) reaches ghost `b` (the right train's
/// bottom, `offset` added to its position), computed at `now`; the arithmetic of
/// [`crate::engine::predict`] on ghost lines.
#[inline(always)]
fn meeting(a: &Ghost, b: &Ghost, offset: f64, now: f64) -> f64 {
    let g = a.u - b.u;
    if g > 0.0 {
        let gap = (b.at(now) + offset) - a.at(now);
        if gap <= 0.0 { now } else { now + gap / g }
    } else {
        f64::INFINITY
    }
}

/// A train's bottom or top as the pair beside it reads it: block, slot, ghost, validity.
type Face = (Block, u32, Ghost, f64);

/// What the pairs beside a collision read of its two trains, before it.
#[derive(Debug, Clone, Copy)]
struct Beside {
    a_bottom: Face,
    b_top: Face,
    structure: u64,
}

impl<R: Restitution> GhostEngine<R> {
    /// Predicts the next event of the pair `(a, next(a))` and files it under `a`.
    pub(super) fn predict(&mut self, a: u32) {
        let (time, pending, hit) = self.prediction(a);
        let train = &mut self.trains[a as usize];
        train.hit = hit;
        train.pending = pending;
        self.queue.set(a, time);
    }

    /// The next event of the pair `(a, next(a))` at `now`: its time, kind, and the slots
    /// of `a`'s top and `next(a)`'s bottom.
    fn prediction(&self, a: u32) -> (f64, Pending, (u32, u32)) {
        let b = self.trains[a as usize].next;
        let off = self.offset_into(b);
        let (ba, bb) = (self.trains[a as usize].block, self.trains[b as usize].block);
        let (na, nb) = (self.arena.root(ba), self.arena.root(bb));
        let top = self.arena.ghost(ba, na.top);
        let bottom = self.arena.ghost(bb, nb.bot);
        let t = meeting(&top, &bottom, off, self.now);
        let (time, pending) = if t < na.tv.min(nb.bv) {
            (t, Pending::Collision)
        } else if na.tv <= nb.bv {
            (na.tv, Pending::Top)
        } else {
            (nb.bv, Pending::Bottom)
        };
        (time, pending, (na.top, nb.bot))
    }

    /// Checks (debug builds) that the prediction filed under `a` is the one a fresh
    /// prediction makes now: the same kind and slots, a certificate at the same time, a
    /// collision at the same time up to the rounding of a prediction made earlier. Where
    /// a collision and a certificate fall within that rounding of each other, either may
    /// be filed: the events are simultaneous to rounding, and either order is exact.
    /// The rounding of a meeting time is that of the gap (a few ulps of the positions)
    /// over the approach speed, large when the two are nearly level in velocity.
    #[cfg(debug_assertions)]
    fn check_prediction(&self, a: u32) {
        let (time, pending, hit) = self.prediction(a);
        let train = &self.trains[a as usize];
        let filed = self.queue.get(a);
        let next = &self.trains[train.next as usize];
        let (top, bottom) = (
            self.arena.ghost(train.block, hit.0),
            self.arena.ghost(next.block, hit.1),
        );
        let g = top.u - bottom.u;
        let scale = top.at(self.now).abs() + bottom.at(self.now).abs() + self.length;
        let rounding = if g > 0.0 {
            16.0 * f64::EPSILON * scale / g
        } else {
            0.0
        };
        let near = (filed - time).abs() <= 1e-9 * time.abs().max(1.0) + rounding;
        let same = (train.pending, train.hit) == (pending, hit);
        let ok = filed >= self.now
            && if same && pending != Pending::Collision {
                filed == time
            } else {
                near
            };
        assert!(
            ok,
            "train {a}: kept prediction {:?} {:?} at {filed}, fresh {pending:?} {hit:?} at {time}, now {}",
            train.pending, train.hit, self.now
        );
    }

    /// A certificate of train `a`'s top failed at `time`.
    pub(super) fn top_certificate(&mut self, a: u32, time: f64) {
        let block = self.trains[a as usize].block;
        self.stats.top_certificates += 1;
        let before = self.arena.root(block).top;
        self.stats.certificate_nodes += u64::from(self.arena.envelope(block).fix_top(time));
        self.stats.root_changes += u64::from(self.arena.root(block).top != before);
        self.stats.small_train_certificates += u64::from(self.trains[a as usize].len <= 8);
        self.stats.small_root_changes +=
            u64::from(self.trains[a as usize].len <= 8 && self.arena.root(block).top != before);
        self.predict(a);
    }

    /// A certificate of the bottom of the train after `a` failed at `time`.
    pub(super) fn bottom_certificate(&mut self, a: u32, time: f64) {
        let b = self.trains[a as usize].next;
        let block = self.trains[b as usize].block;
        self.stats.bottom_certificates += 1;
        let before = self.arena.root(block).bot;
        self.stats.certificate_nodes += u64::from(self.arena.envelope(block).fix_bottom(time));
        self.stats.root_changes += u64::from(self.arena.root(block).bot != before);
        self.stats.small_train_certificates += u64::from(self.trains[b as usize].len <= 8);
        self.stats.small_root_changes +=
            u64::from(self.trains[b as usize].len <= 8 && self.arena.root(block).bot != before);
        self.predict(a);
    }

    /// Executes the predicted collision between train `a`'s top and the next train's
    /// bottom at `time`, then updates the trains around it.
    pub(super) fn collide(&mut self, a: u32, time: f64) -> Collision {
        let b = self.trains[a as usize].next;
        let off = self.offset_into(b);
        let (sa, sb) = self.trains[a as usize].hit;
        let ra = self.trains[a as usize];
        debug_assert_eq!(
            self.arena.root(ra.block).top,
            sa,
            "stale top of train {a} at {time}"
        );
        debug_assert_eq!(
            self.arena.root(self.trains[b as usize].block).bot,
            sb,
            "stale bottom of train {b} at {time}"
        );
        let gap = ra.lo + ra.len - 1;
        let ga = self.arena.ghost(ra.block, sa);
        let gb = self.arena.ghost(self.trains[b as usize].block, sb);
        let meet = 0.5 * (ga.at(time) + (gb.at(time) + off));
        let g = ga.u - gb.u;
        let r = self.law.coefficient(g);
        let (ua, ub) = collide(ga.u, gb.u, r);
        self.stats.collisions += 1;
        let across = self.across(a, b, (&ga, &gb), g, r);
        if across.is_none() {
            self.counters.count(r);
        }
        let top = Ghost {
            x: meet,
            u: ua,
            t: time,
            key: 0,
        };
        let bottom = Ghost {
            x: meet - off,
            u: ub,
            t: time,
            key: 0,
        };
        self.touched.clear();
        // The pairs beside this one read `a`'s bottom and `b`'s top: if the event leaves
        // both as they were and changes no train's extent, their predictions stand.
        let beside = (a != b && self.trains[a as usize].prev != b).then(|| Beside {
            a_bottom: self.face(a, false),
            b_top: self.face(b, true),
            structure: self.structure(),
        });
        self.exchange(a, b, across, (sa, sb), (ga, gb), (top, bottom));
        self.after_exchange(a, b, beside);
        Collision { time, gap, g, r }
    }

    /// Whether the collision of `a`'s top `g.0` and `b`'s bottom `g.1` (approach speed
    /// `g`, coefficient `r`) is executed by moving one ghost across the boundary
    /// ([`Self::move_across`]): `Some(true)` for `a`'s top into `b`, `Some(false)` for
    /// `b`'s bottom into `a`, `None` for an exchange of the two. Only an elastic
    /// collision where one of the two ghosts fits the other train beside the ghost it
    /// has passed: it is then counted as a crossing inside that train, which needs
    /// `g <= w` (see `crossings::overtook`), not only `r == 1`.
    fn across(&self, a: u32, b: u32, ghosts: (&Ghost, &Ghost), g: f64, r: f64) -> Option<bool> {
        let movable = r == 1.0 && g <= self.w && a != b && b != self.first;
        if movable && self.trains[a as usize].len >= 2 && self.fits(b, ghosts.0.u) {
            Some(true)
        } else if movable && self.trains[b as usize].len >= 2 && self.fits(a, ghosts.1.u) {
            Some(false)
        } else {
            None
        }
    }

    /// The ghosts of a collision between `a`'s top and `b`'s bottom (slots `s`, ghosts
    /// `g`) leave their trains and the outgoing ones `out` (top, bottom, stamped at the
    /// collision's time) take their places: by moving one across (`across`, see
    /// [`Self::across`]), else each joining or forming a train ([`Self::place`]).
    fn exchange(
        &mut self,
        a: u32,
        b: u32,
        across: Option<bool>,
        s: (u32, u32),
        g: (Ghost, Ghost),
        out: (Ghost, Ghost),
    ) {
        let (top, bottom) = out;
        if let Some(down) = across {
            self.move_across(a, b, down, s, g, top.t);
        } else if a == b {
            // One train round the ring: its bottom leaves first, so that a top that has
            // passed the bottom (key below it) counts that crossing.
            self.leave(a, s.1, g.1.key, false);
            self.leave(a, s.0, g.0.key, true);
            self.join(a, bottom, false);
            self.join(a, top, true);
        } else {
            self.leave(a, s.0, g.0.key, true);
            self.leave(b, s.1, g.1.key, false);
            self.place(a, b, top, bottom);
        }
    }

    /// After the exchange of a collision between `a` and `b`: the vacated slots'
    /// paths, the merges around both and the new predictions (keeping the pairs beside
    /// that `beside` shows unchanged), and now and then a tidy arena.
    fn after_exchange(&mut self, a: u32, b: u32, beside: Option<Beside>) {
        #[cfg(debug_assertions)]
        {
            let mut r = self.trains[a as usize].prev;
            for _ in 0..6 {
                if !self.vacant.iter().any(|v| v.0 == r) {
                    self.check_train(r, "before refill");
                }
                r = self.trains[r as usize].next;
            }
        }
        self.refill_vacancies();
        self.touched.push(a);
        self.touched.push(b);
        #[cfg(debug_assertions)]
        for &r in &self.touched {
            if self.trains[r as usize].live {
                self.check_train(r, "placed");
            }
        }
        self.merge_and_predict(beside.map(|x| (a, b, x)));
        if self.stats.collisions.is_multiple_of(1024) {
            self.tidy_arena();
        }
    }

    /// Executes an elastic collision at `time` between train `a`'s top ghost and the
    /// bottom ghost of `b = next(a)` (slots `s`, ghosts `g`) by moving one of them
    /// across: `a`'s top into `b`, keyed below `b`'s bottom, which stays where it is
    /// (`down`: the boundary moves down by one particle), or `b`'s bottom into `a`,
    /// keyed above `a`'s top. The moved line is stamped at the position of the ghost it
    /// has passed, so the two are level at `time`. One ghost changes train instead of
    /// two. The collision is not counted here: in key order the moved ghost and the one
    /// it has passed are inverted, a crossing that [`crossings`] counts with the others.
    fn move_across(
        &mut self,
        a: u32,
        b: u32,
        down: bool,
        s: (u32, u32),
        g: (Ghost, Ghost),
        time: f64,
    ) {
        self.stats.moved_across += 1;
        let (from, to, slot, moved, passed) = if down {
            (a, b, s.0, g.0, g.1)
        } else {
            (b, a, s.1, g.1, g.0)
        };
        self.leave(from, slot, moved.key, down);
        let key = self.next_key(to, !down);
        let x = passed.at(time);
        let beside = if down { s.1 } else { s.0 };
        self.insert_beside(
            to,
            Ghost {
                x,
                t: time,
                key,
                ..moved
            },
            beside as usize,
            down,
        );
        let ra = self.trains[a as usize];
        self.trains[b as usize].lo = ra.lo + ra.len;
    }

    /// Checks train `x`'s bookkeeping (debug builds): members, keys and their bounds.
    #[cfg(debug_assertions)]
    pub(super) fn check_train(&self, x: u32, what: &str) {
        let train = &self.trains[x as usize];
        let keys = self.arena.key_bits(train.block);
        let members: Vec<Ghost> = self.arena.members(train.block).collect();
        assert_eq!(
            members.len(),
            train.len as usize,
            "{what}: train {x} members; train {train:?}, vacant {:?}, stats {:?}",
            self.vacant,
            self.stats
        );
        let set: u32 = keys.iter().map(|w| w.count_ones()).sum();
        assert_eq!(set as usize, members.len(), "{what}: train {x} key bits");
        for g in &members {
            assert!(
                g.key >= train.kmin && g.key <= train.kmax,
                "{what}: train {x} key {} outside {}..={}",
                g.key,
                train.kmin,
                train.kmax
            );
            assert!(
                keys[g.key as usize / 64] >> (g.key % 64) & 1 == 1,
                "{what}: train {x} key {} not set",
                g.key
            );
        }
    }

    /// Ghost `key` in slot `slot` leaves train `x` at its top (`top`) or bottom, counting
    /// the members it has passed.
    fn leave(&mut self, x: u32, slot: u32, key: i64, top: bool) {
        #[cfg(debug_assertions)]
        self.check_train(x, "leave");
        let train = self.trains[x as usize];
        let (mut env, keys) = self.arena.parts(train.block);
        let m = u64::from(train.len);
        let passed = if top {
            crossings::count_above(keys, key, train.kmin, train.kmax, m)
        } else {
            crossings::count_below(keys, key, train.kmin, train.kmax, m)
        };
        crossings::remove(keys, key);
        env.vacate(slot as usize);
        self.vacant.push((x, train.block, slot));
        self.counters.collisions += passed;
        self.counters.elastic += passed;
        self.trains[x as usize].len -= 1;
    }

    /// Compacts the arena when more than a quarter of it (and more than 256 KB) is
    /// free blocks: trains grow and merge, so the small classes empty out over a run.
    fn tidy_arena(&mut self) {
        let (free, all) = self.arena.usage();
        if free > (1 << 18) && 4 * free > all {
            let trains = self
                .trains
                .iter_mut()
                .filter(|r| r.live)
                .map(|r| &mut r.block);
            self.arena.compact(trains);
            self.stats.compactions_of_arena += 1;
        }
    }

    /// Completes the departures of the slots left vacant (see [`Self::insert`]).
    fn refill_vacancies(&mut self) {
        while let Some((x, block, slot)) = self.vacant.pop() {
            if self.trains[x as usize].block == block {
                let n = self
                    .arena
                    .envelope(block)
                    .refill(slot as usize, None, self.now);
                self.stats.path_nodes += u64::from(n);
            }
        }
    }

    /// Whether a ghost of velocity `u` fits train `x`'s window.
    #[inline]
    fn fits(&self, x: u32, u: f64) -> bool {
        let train = &self.trains[x as usize];
        train.len == 0 || self.arena.range(train.block).span_with(u) <= self.w
    }

    /// Ghost `g` (an outgoing ghost of a collision, at the meeting point) joins train `x`
    /// at its top (`top`) or bottom if its velocity fits `x`'s window, else forms a train
    /// of its own next to `x`.
    fn join(&mut self, x: u32, g: Ghost, top: bool) {
        if !self.fits(x, g.u) {
            self.new_train(x, &[g], top);
            return;
        }
        let key = self.next_key(x, top);
        self.insert(x, Ghost { key, ..g });
    }

    /// Places the two outgoing ghosts of a collision between trains `a` and `b`
    /// (`left` in real order before `right`, both at the meeting point) into `a`'s top,
    /// `b`'s bottom, or new trains between them, whichever windows they fit, without
    /// making a train that a merge would undo at once. Across the wrap-around point (`b`
    /// is the first train) each stays on its side, so that labels and positions keep
    /// their frame: `left` is the last particle, `right` particle 0.
    fn place(&mut self, a: u32, b: u32, left: Ghost, right: Ghost) {
        let wrap = b == self.first;
        let (fa, fb) = (self.fits(a, left.u), self.fits(b, right.u));
        if fa {
            self.join(a, left, true);
        }
        if fb {
            self.join(b, right, false);
        }
        match (fa, fb) {
            (true, true) => {}
            // `right` after `left` at `a`'s top, or alone before `b`
            (true, false) => {
                if !wrap && self.fits(a, right.u) {
                    self.join(a, right, true);
                } else {
                    self.new_train(b, &[right], false);
                }
            }
            // `left` before `right` at `b`'s bottom, or alone after `a`
            (false, true) => {
                if !wrap && self.fits(b, left.u) {
                    self.join(b, left, false);
                } else {
                    self.new_train(a, &[left], true);
                }
            }
            (false, false) => {
                if !wrap && (left.u - right.u).abs() <= self.w {
                    self.new_train(a, &[left, right], true);
                } else {
                    self.new_train(a, &[left], true);
                    self.new_train(b, &[right], false);
                }
            }
        }
        if !wrap {
            // Labels from `a` on: the ghosts between may have changed sides.
            let mut r = a;
            while r != b {
                let (lo, len, next) = {
                    let train = &self.trains[r as usize];
                    (train.lo, train.len, train.next)
                };
                self.trains[next as usize].lo = lo + len;
                r = next;
            }
        }
    }

    /// The key for a ghost joining train `x` at its top or bottom (renumbering the
    /// train's keys if they ran out at that end); updates the train's key bounds.
    pub(super) fn next_key(&mut self, x: u32, top: bool) -> i64 {
        let train = self.trains[x as usize];
        let kbits = 64 * key_words(train.block.p()) as i64;
        if train.len == 0 {
            let k = kbits / 2;
            let r = &mut self.trains[x as usize];
            r.kmin = k;
            r.kmax = k;
            return k;
        }
        if (top && train.kmax + 1 >= kbits) || (!top && train.kmin < 1) {
            self.compact(x);
        }
        let r = &mut self.trains[x as usize];
        if top {
            r.kmax += 1;
            r.kmax
        } else {
            r.kmin -= 1;
            r.kmin
        }
    }

    /// Renumbers train `x`'s keys to the middle of its bitset, keeping their order.
    fn compact(&mut self, x: u32) {
        self.stats.compactions += 1;
        let train = self.trains[x as usize];
        let kbits = 64 * key_words(train.block.p()) as i64;
        let (env, keys) = self.arena.parts(train.block);
        let mut slots: Vec<(i64, usize)> = env.members().map(|s| (env.ghosts[s].key, s)).collect();
        slots.sort_unstable();
        let m = slots.len() as i64;
        let base = (kbits - m) / 2;
        keys.fill(0);
        for (k, &(_, s)) in slots.iter().enumerate() {
            let key = base + k as i64;
            env.ghosts[s].key = key;
            crossings::insert(keys, key);
        }
        let r = &mut self.trains[x as usize];
        r.kmin = base;
        r.kmax = base + m - 1;
    }

    /// Inserts ghost `g` (its key set) into train `x`: the free slot nearest its place in
    /// velocity order, or a larger block if none is free.
    ///
    /// A slot that a ghost left in this event (still vacant, its winners not yet
    /// recomputed) is taken first: one pass up the tree then does both the departure and
    /// the arrival.
    pub(super) fn insert(&mut self, x: u32, g: Ghost) {
        let train = self.trains[x as usize];
        if let Some(k) = self
            .vacant
            .iter()
            .position(|&(r, b, _)| r == x && b == train.block)
        {
            let (_, _, slot) = self.vacant.swap_remove(k);
            let (mut env, keys) = self.arena.parts(train.block);
            crossings::insert(keys, g.key);
            self.stats.path_nodes += u64::from(env.refill(slot as usize, Some(g), self.now));
            self.trains[x as usize].len += 1;
            #[cfg(debug_assertions)]
            self.check_train(x, "insert into vacancy");
            return;
        }
        let (mut env, keys) = self.arena.parts(train.block);
        match env.slot_near(g.u) {
            Some(s) => {
                crossings::insert(keys, g.key);
                self.stats.path_nodes += u64::from(env.set(s, Some(g), self.now));
                self.trains[x as usize].len += 1;
            }
            None => {
                // full: twice the slots, the tree copied (see `Arena::grow`)
                let block = self.arena.grow(train.block, self.now);
                self.trains[x as usize].block = block;
                self.stats.grown += 1;
                let (mut env, keys) = self.arena.parts(block);
                let s = env.slot_near(g.u).unwrap_or(1);
                crossings::insert(keys, g.key);
                self.stats.path_nodes += u64::from(env.set(s, Some(g), self.now));
                self.trains[x as usize].len += 1;
            }
        }
        #[cfg(debug_assertions)]
        self.check_train(x, "insert");
    }

    /// Inserts ghost `g` (its key set) into train `x` in the free slot nearest to slot
    /// `s` (ties to the upper one if `up`): beside the ghost it has just passed, so that
    /// the two share their ancestors and only the nodes below their common one see a
    /// new winner. Falls back to [`Self::insert`] when the block is full.
    fn insert_beside(&mut self, x: u32, g: Ghost, s: usize, up: bool) {
        let train = self.trains[x as usize];
        let (mut env, keys) = self.arena.parts(train.block);
        let Some(slot) = env.slot_beside(s, up) else {
            self.insert(x, g);
            return;
        };
        crossings::insert(keys, g.key);
        self.stats.path_nodes += u64::from(env.set(slot, Some(g), self.now));
        self.trains[x as usize].len += 1;
        #[cfg(debug_assertions)]
        self.check_train(x, "insert beside");
    }

    /// A train of the ghosts `g` (in real order), linked after train `x` (`after`) or
    /// before it.
    fn new_train(&mut self, x: u32, g: &[Ghost], after: bool) {
        self.stats.new_trains += 1;
        self.scratch.clear();
        self.scratch
            .extend(g.iter().enumerate().map(|(k, g)| Ghost {
                key: k as i64,
                ..*g
            }));
        let m = g.len() as u32;
        let lo = if after {
            self.trains[x as usize].lo + self.trains[x as usize].len
        } else {
            self.trains[x as usize].lo
        };
        let train = self.store(Arena::class_for(g.len()), lo);
        let id = match self.free_trains.pop() {
            Some(id) => {
                self.trains[id as usize] = train;
                id
            }
            None => {
                // grown by a quarter, as the arena: at early times there are nearly as
                // many trains as particles, and doubling would hold memory no train
                // uses
                let len = self.trains.len();
                if len == self.trains.capacity() {
                    self.trains.reserve_exact(len / 4 + 1);
                }
                self.trains.push(train);
                len as u32
            }
        };
        if after {
            let next = self.trains[x as usize].next;
            self.trains[id as usize].prev = x;
            self.trains[id as usize].next = next;
            self.trains[next as usize].prev = id;
            self.trains[x as usize].next = id;
        } else {
            let prev = self.trains[x as usize].prev;
            self.trains[id as usize].prev = prev;
            self.trains[id as usize].next = x;
            self.trains[prev as usize].next = id;
            self.trains[x as usize].prev = id;
            self.trains[x as usize].lo += m;
            if x == self.first {
                self.first = id;
            }
        }
        self.touched.push(id);
    }

    /// What the pair beside a train reads of it: its bottom (or top) as block, slot,
    /// ghost and validity.
    fn face(&self, x: u32, top: bool) -> Face {
        let block = self.trains[x as usize].block;
        let n = self.arena.root(block);
        let (s, v) = if top { (n.top, n.tv) } else { (n.bot, n.bv) };
        (block, s, self.arena.ghost(block, s), v)
    }

    /// Trains created or merged so far: unchanged over an event, no train changed extent.
    fn structure(&self) -> u64 {
        self.stats.new_trains + self.stats.merges_inserted + self.stats.merges_rebuilt
    }

    /// Merges around every touched train, then re-predicts the pairs on both sides of
    /// the trains that are left. After a collision between `a` and `b` (`collided`,
    /// with what the pairs beside them read before it), the pair before `a` is not
    /// re-predicted if `a`'s bottom is as it was, nor the pair after `b` if `b`'s top
    /// is, when no train was created or merged: the prediction filed earlier is still
    /// the pair's next event.
    fn merge_and_predict(&mut self, collided: Option<(u32, u32, Beside)>) {
        let mut k = 0;
        while k < self.touched.len() {
            let r = self.touched[k];
            if self.trains[r as usize].live {
                while self.try_merge(r) {}
                let p = self.trains[r as usize].prev;
                if p != r && self.try_merge(p) {
                    self.touched.push(p);
                }
            }
            k += 1;
        }
        let (mut keep_before, mut keep_after) = (u32::MAX, u32::MAX);
        if let Some((a, b, x)) = collided
            && x.structure == self.structure()
        {
            let before = self.face(a, false) == x.a_bottom;
            let after = self.face(b, true) == x.b_top;
            if before {
                keep_before = a;
            }
            if after {
                keep_after = b;
            }
            self.stats.kept_predictions += u64::from(before) + u64::from(after);
        }
        let mut touched = std::mem::take(&mut self.touched);
        touched.retain(|&r| self.trains[r as usize].live);
        touched.sort_unstable();
        touched.dedup();
        for &r in &touched {
            if r != keep_after {
                self.predict(r);
            }
            let p = self.trains[r as usize].prev;
            if r != keep_before && touched.binary_search(&p).is_err() {
                self.predict(p);
            }
        }
        #[cfg(debug_assertions)]
        {
            if keep_after != u32::MAX {
                self.check_prediction(keep_after);
            }
            if keep_before != u32::MAX {
                self.check_prediction(self.trains[keep_before as usize].prev);
            }
        }
        self.touched = touched;
    }

    /// The trains as `(first label, size)` in ring order from particle 0 (for tests).
    #[cfg(test)]
    pub(super) fn layout(&self) -> Vec<(u32, u32)> {
        let mut out = Vec::new();
        let mut r = self.first;
        loop {
            let train: &super::Train = &self.trains[r as usize];
            out.push((train.lo, train.len));
            r = train.next;
            if r == self.first {
                break;
            }
        }
        out
    }
}

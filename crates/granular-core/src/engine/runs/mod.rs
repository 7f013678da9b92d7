//! The elastic-runs engine: the pass-through picture of SPEC §1 used to skip collisions.
//!
//! With equal masses an elastic collision swaps two velocities, so the *unlabeled* state
//! (the multiset of points `(x, u)`) evolves as "ghosts" that pass through each other.
//! This engine cuts the ring into **runs**: stretches of consecutive particles whose
//! velocities span at most `w` (the law's [`Restitution::elastic_up_to`], `delta` for
//! the step law). Two members of a run that meet have approach speed `<= w`, so every
//! collision inside a run is elastic and the run evolves as free ghosts: nothing inside
//! it is an event. The real particles of a run are its ghosts in position order.
//!
//! Events happen only where two runs meet: the top of the left run's ghosts (an upper
//! envelope of lines) reaches the bottom of the right run's (a lower envelope). The
//! collision is the real one between the two boundary particles, with the law's
//! coefficient: the left run's top ghost and the right run's bottom ghost are replaced
//! by the two outgoing ones (for an elastic collision this moves a ghost from one run to
//! the other). A ghost that joins a run with a velocity that does not fit its window is
//! peeled off into a run of its own (it is the outermost particle, and the others fit
//! together, so nothing needs sorting); neighbouring runs whose velocities fit together
//! are merged. The wrap-around point of the ring is always a run boundary.
//!
//! **Counting the collisions it does not execute.** Two ghosts of a run are straight
//! lines while both are members, so they cross at most once. Every ghost carries a key
//! that orders it against the other members as they stood when it joined (ranks when the
//! run is settled, above everything for a ghost entering at the top, below everything at
//! the bottom, a merged right run above the left one), and a run keeps its ghosts in key
//! order. A pair has crossed iff its order now differs from its key order (see
//! `lines::overtook`): a ghost that leaves at the top has crossed the members above
//! it in key order that it is faster than; when the engine settles at the end of
//! [`Engine::advance_with`], an insertion sort from key order to real order swaps each
//! crossed pair once. Every crossing is one elastic collision of the real gas, so
//! [`Engine::counters`] are those of the real gas, while [`Engine::events`] counts only
//! the boundary collisions the engine executed.
//!
//! **What agrees with the other engines.** Simultaneous events are executed in the order
//! of their runs' slots, not of their gaps, so where several collisions happen at the
//! same instant (lattice-like states, particles stuck together) the order, and with it
//! the outcome of a many-body contact, may differ from the other engines'. The physics
//! is otherwise the same in exact arithmetic;
//! the arithmetic differs (positions are not re-stamped at the skipped collisions), so
//! trajectories agree with the reference engine to rounding for as long as the dynamics
//! does not amplify it, and statistically after that. Every inelastic collision is a
//! boundary event, so an [`EventSink`] sees all of them (and the elastic ones at run
//! boundaries): the sequence of inelastic collisions can be compared one by one.

use super::fast::Tournament;
use super::{CollapseGuard, Collision, Counters, Engine, EngineError, EventSink, due};
use crate::collision::collide;
use crate::restitution::Restitution;
use crate::ring::{Ring, Snapshot};
use lines::{Ghost, Piece, combine, envelope, real_order, stretches, velocity_range};

mod lines;

/// A run of consecutive particles, labels `lo .. lo + ghosts.len()`.
#[derive(Debug, Clone, Default)]
struct Run {
    lo: u32,
    /// The members, in increasing key order.
    ghosts: Vec<Ghost>,
    /// Upper envelope (the run's rightmost particle) from its last rebuild on.
    upper: Vec<Piece>,
    /// Lower envelope (the run's leftmost particle).
    lower: Vec<Piece>,
    /// Envelopes that must be rebuilt before the next prediction.
    upper_stale: bool,
    lower_stale: bool,
    /// The stale upper (lower) envelope starts with the last (first) ghost: one that
    /// has just joined at the top (bottom).
    upper_from_last: bool,
    lower_from_first: bool,
    kmin: i64,
    kmax: i64,
    /// Smallest and largest velocity of the ghosts.
    ulo: f64,
    uhi: f64,
    next: u32,
    prev: u32,
    /// The keys of the ghosts of the predicted collision with `next` (this run's,
    /// `next`'s).
    hit: (i64, i64),
    live: bool,
}

impl Run {
    fn span(&self) -> f64 {
        self.uhi - self.ulo
    }

    fn refresh_range(&mut self) {
        (self.ulo, self.uhi) = velocity_range(&self.ghosts);
    }

    /// Index of the ghost with key `key` (ghosts are in key order).
    fn find(&self, key: i64) -> usize {
        self.ghosts.partition_point(|g| g.key < key)
    }
}

/// The elastic-runs engine (see the module docs).
#[derive(Debug, Clone)]
pub struct RunsEngine<R> {
    law: R,
    w: f64,
    length: f64,
    n: usize,
    runs: Vec<Run>,
    free: Vec<u32>,
    /// The run holding particle 0 (it always starts there).
    first: u32,
    tree: Tournament,
    now: f64,
    counters: Counters,
    events: u64,
    guard: CollapseGuard,
    touched: Vec<u32>,
    pos: Vec<f64>,
    /// Whether every run's ghosts are in real order at `now` (after a settle).
    settled: bool,
}

impl<R: Restitution> RunsEngine<R> {
    /// An engine at time 0 (all particles must be stamped at time 0).
    #[must_use]
    pub fn new(ring: Ring, law: R) -> Self {
        let n = ring.len();
        let w = law.elastic_up_to();
        let (length, particles) = ring.into_parts();
        let mut runs: Vec<Run> = Vec::new();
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
            let ghosts: Vec<Ghost> = particles[start..end]
                .iter()
                .enumerate()
                .map(|(k, p)| Ghost {
                    x: p.x,
                    u: p.u,
                    t: p.t,
                    key: k as i64,
                })
                .collect();
            runs.push(Run {
                lo: start as u32,
                ulo: lo,
                uhi: hi,
                kmin: 0,
                kmax: ghosts.len() as i64 - 1,
                ghosts,
                live: true,
                ..Run::default()
            });
            start = end;
        }
        let k = runs.len();
        for (i, r) in runs.iter_mut().enumerate() {
            r.next = ((i + 1) % k) as u32;
            r.prev = ((i + k - 1) % k) as u32;
        }
        let tree = Tournament::new((0..n).map(|_| f64::INFINITY));
        let mut e = RunsEngine {
            law,
            w,
            length,
            n,
            runs,
            free: Vec::new(),
            first: 0,
            tree,
            now: 0.0,
            counters: Counters::default(),
            events: 0,
            guard: CollapseGuard::new(n),
            touched: Vec::new(),
            pos: Vec::new(),
            settled: true,
        };
        e.rebuild_all();
        e
    }

    /// Number of runs the ring is cut into now.
    #[must_use]
    pub fn runs(&self) -> usize {
        self.runs.iter().filter(|r| r.live).count()
    }

    /// The offset to add to positions of run `b` seen from its left neighbour.
    #[inline]
    fn offset_into(&self, b: u32) -> f64 {
        if b == self.first { self.length } else { 0.0 }
    }

    /// Rebuilds the stale envelopes of run `r` from `now` on.
    fn refresh_envelopes(&mut self, r: u32) {
        let now = self.now;
        let run = &mut self.runs[r as usize];
        if run.upper_stale {
            let start = run.upper_from_last.then(|| run.ghosts.len() - 1);
            envelope(&run.ghosts, now, 1.0, run.uhi, start, &mut run.upper);
            run.upper_stale = false;
        }
        if run.lower_stale {
            let start = run.lower_from_first.then_some(0);
            envelope(&run.ghosts, now, -1.0, -run.ulo, start, &mut run.lower);
            run.lower_stale = false;
        }
        run.upper_from_last = false;
        run.lower_from_first = false;
    }

    /// Predicts the collision between run `a` and its right neighbour and files it:
    /// the first time the upper envelope of `a` reaches the lower envelope of `next`.
    fn predict(&mut self, a: u32) {
        let b = self.runs[a as usize].next;
        let off = self.offset_into(b);
        let (ra, rb) = (&self.runs[a as usize], &self.runs[b as usize]);
        let mut found = (f64::INFINITY, (0, 0));
        for (s, end, pa, pb) in stretches(&ra.upper, &rb.lower, self.now) {
            let g = pa.u - pb.u;
            if g > 0.0 {
                let gap = (pb.at(s) + off) - pa.at(s);
                let t = if gap <= 0.0 { s } else { s + gap / g };
                if t <= end {
                    found = (t, (pa.key, pb.key));
                    break;
                }
            }
        }
        self.runs[a as usize].hit = found.1;
        self.tree.set(a as usize, found.0);
        self.tree.repair(a as usize, a as usize);
    }

    /// Envelopes and predictions of every run (at the start and after settling).
    fn rebuild_all(&mut self) {
        for r in 0..self.runs.len() as u32 {
            let run = &mut self.runs[r as usize];
            if run.live {
                run.upper_stale = true;
                run.lower_stale = true;
                self.refresh_envelopes(r);
            }
        }
        for r in 0..self.runs.len() as u32 {
            if self.runs[r as usize].live {
                self.predict(r);
            }
        }
    }

    /// Replaces the outermost ghost of run `r` at the top (`top`) or bottom, ghost `i`,
    /// by `new` (which joins with the next key beyond the run's). The leaving ghost's
    /// crossings with the remaining members go to the elastic count: a ghost now at the
    /// top has crossed the members above it in key order that it is faster than (see
    /// [`lines::overtook`]). Marks the envelopes that change.
    fn replace(&mut self, r: u32, i: usize, top: bool, new: Ghost) {
        let w = self.w;
        let run = &mut self.runs[r as usize];
        let g = run.ghosts.remove(i);
        let crossed = if top {
            run.ghosts[i..]
                .iter()
                .filter(|c| g.u > c.u && g.u - c.u <= w)
                .count()
        } else {
            run.ghosts[..i]
                .iter()
                .filter(|c| c.u > g.u && c.u - g.u <= w)
                .count()
        } as u64;
        self.counters.collisions += crossed;
        self.counters.elastic += crossed;
        // The side the ghosts leave and join is rebuilt; the other side's envelope only
        // if the leaving ghost is on it, or the new one will be (it is then the
        // slowest, resp. fastest, member and ends up on the far side).
        let on = |p: &[Piece]| p.iter().any(|q| q.g.key == g.key);
        let (old_lo, old_hi) = (run.ulo, run.uhi);
        if g.u == old_lo || g.u == old_hi {
            run.refresh_range();
        }
        if top {
            run.upper_stale = true;
            run.upper_from_last = true;
            run.lower_stale |= on(&run.lower) || new.u < old_lo;
            run.kmax += 1;
            run.ghosts.push(Ghost {
                key: run.kmax,
                ..new
            });
        } else {
            run.lower_stale = true;
            run.lower_from_first = true;
            run.upper_stale |= on(&run.upper) || new.u > old_hi;
            run.kmin -= 1;
            run.ghosts.insert(
                0,
                Ghost {
                    key: run.kmin,
                    ..new
                },
            );
        }
        run.ulo = run.ulo.min(new.u);
        run.uhi = run.uhi.max(new.u);
    }

    fn alloc(&mut self) -> u32 {
        if let Some(r) = self.free.pop() {
            r
        } else {
            self.runs.push(Run::default());
            (self.runs.len() - 1) as u32
        }
    }

    /// Puts run `r`'s ghosts into their real order at `now`, counts the crossings since
    /// their keys were set, and restamps them at `now` with their ranks as keys.
    fn settle(&mut self, r: u32) {
        let now = self.now;
        let run = &mut self.runs[r as usize];
        self.pos.clear();
        self.pos.extend(run.ghosts.iter().map(|g| g.at(now)));
        let crossed = real_order(&mut run.ghosts, &mut self.pos, self.w);
        self.counters.collisions += crossed;
        self.counters.elastic += crossed;
        for (k, (g, &p)) in run.ghosts.iter_mut().zip(&self.pos).enumerate() {
            *g = Ghost {
                x: p,
                u: g.u,
                t: now,
                key: k as i64,
            };
        }
        run.kmin = 0;
        run.kmax = run.ghosts.len() as i64 - 1;
    }

    /// Takes the ghost that has just joined run `r` at its top (`top`) or bottom out
    /// into a run of its own, next to `r`: called when that ghost's velocity does not fit
    /// in `r`'s window. The other ghosts fitted before it joined, and the joining ghost is
    /// the outermost in real order, so both parts are runs without sorting anything.
    fn peel(&mut self, r: u32, top: bool) {
        if self.runs[r as usize].ghosts.len() < 2 {
            return;
        }
        let run = &mut self.runs[r as usize];
        let g = if top {
            run.ghosts.pop()
        } else {
            Some(run.ghosts.remove(0))
        };
        let Some(g) = g else { return };
        let m = run.ghosts.len() as u32;
        run.refresh_range();
        // The joining ghost started the envelope on its side; on the other side it
        // figures only if it was the slowest (fastest), and then that side is stale.
        if top {
            run.upper_stale = true;
            run.upper_from_last = false;
            run.kmax = run.ghosts.last().map_or(run.kmin, |x| x.key);
        } else {
            run.lower_stale = true;
            run.lower_from_first = false;
            run.kmin = run.ghosts.first().map_or(run.kmax, |x| x.key);
        }
        let (lo, prev, next) = (run.lo, run.prev, run.next);
        if !top {
            run.lo += 1;
        }
        let id = self.alloc();
        let mut buf = std::mem::take(&mut self.runs[id as usize].ghosts);
        buf.clear();
        buf.push(Ghost { key: 0, ..g });
        let new = &mut self.runs[id as usize];
        new.ghosts = buf;
        new.kmin = 0;
        new.kmax = 0;
        new.ulo = g.u;
        new.uhi = g.u;
        new.live = true;
        new.upper_stale = true;
        new.lower_stale = true;
        new.upper_from_last = false;
        new.lower_from_first = false;
        if top {
            new.lo = lo + m;
            new.prev = r;
            new.next = next;
            self.runs[next as usize].prev = id;
            self.runs[r as usize].next = id;
        } else {
            new.lo = lo;
            new.prev = prev;
            new.next = r;
            self.runs[prev as usize].next = id;
            self.runs[r as usize].prev = id;
            if r == self.first {
                self.first = id;
            }
        }
        self.touched.push(id);
    }

    /// Merges run `b = next(a)` into `a` if they are different, do not meet across the
    /// wrap-around point and their velocities fit in one window. Returns whether it did.
    fn try_merge(&mut self, a: u32) -> bool {
        let b = self.runs[a as usize].next;
        if b == a || b == self.first {
            return false;
        }
        let (la, ha) = (self.runs[a as usize].ulo, self.runs[a as usize].uhi);
        let (lb, hb) = (self.runs[b as usize].ulo, self.runs[b as usize].uhi);
        if ha.max(hb) - la.min(lb) > self.w {
            return false;
        }
        // The union's envelopes from the two runs' (brought up to date first).
        self.refresh_envelopes(a);
        self.refresh_envelopes(b);
        let shift = self.runs[a as usize].kmax + 1 - self.runs[b as usize].kmin;
        let now = self.now;
        let (mut upper, mut lower) = (Vec::new(), Vec::new());
        {
            let rb = &mut self.runs[b as usize];
            for piece in rb.upper.iter_mut().chain(rb.lower.iter_mut()) {
                piece.g.key += shift;
            }
            let ra = &self.runs[a as usize];
            let rb = &self.runs[b as usize];
            combine(&ra.upper, &rb.upper, now, 1.0, &mut upper);
            combine(&ra.lower, &rb.lower, now, -1.0, &mut lower);
        }
        let mut moved = std::mem::take(&mut self.runs[b as usize].ghosts);
        let kmax_b = self.runs[b as usize].kmax;
        let after = self.runs[b as usize].next;
        {
            let ra = &mut self.runs[a as usize];
            ra.ghosts.extend(moved.iter().map(|g| Ghost {
                key: g.key + shift,
                ..*g
            }));
            ra.kmax = kmax_b + shift;
            ra.ulo = la.min(lb);
            ra.uhi = ha.max(hb);
            ra.next = after;
            ra.upper = upper;
            ra.lower = lower;
        }
        self.runs[after as usize].prev = a;
        // A freed slot keeps small buffers for its reuse (most new runs are one ghost),
        // but only the `SPARE` slots on top of the free stack, which are reused first:
        // one that sinks deeper gives its buffers back, so memory follows the live runs,
        // not the early peak (thousands of runs at t ~ 1).
        const SPARE: usize = 1024;
        moved.clear();
        if moved.capacity() > 8 {
            moved = Vec::new();
        }
        let rb = &mut self.runs[b as usize];
        rb.ghosts = moved;
        for pieces in [&mut rb.upper, &mut rb.lower] {
            pieces.clear();
            if pieces.capacity() > 4 {
                *pieces = Vec::new();
            }
        }
        rb.live = false;
        self.free.push(b);
        if let Some(&deep) = self
            .free
            .len()
            .checked_sub(SPARE + 1)
            .map(|k| &self.free[k])
        {
            let r = &mut self.runs[deep as usize];
            r.ghosts = Vec::new();
            r.upper = Vec::new();
            r.lower = Vec::new();
        }
        self.tree.set(b as usize, f64::INFINITY);
        self.tree.repair(b as usize, b as usize);
        true
    }

    /// Executes the predicted collision between run `a` and its right neighbour at
    /// `time`; returns its approach speed and coefficient of restitution.
    fn execute(&mut self, a: u32, time: f64) -> (f64, f64) {
        let b = self.runs[a as usize].next;
        let off = self.offset_into(b);
        let (ka, kb) = self.runs[a as usize].hit;
        let ia = self.runs[a as usize].find(ka);
        let ib = self.runs[b as usize].find(kb);
        let ga = self.runs[a as usize].ghosts[ia];
        let gb = self.runs[b as usize].ghosts[ib];
        let meet = 0.5 * (ga.at(time) + (gb.at(time) + off));
        let g = ga.u - gb.u;
        let r = self.law.coefficient(g);
        let (ua, ub) = collide(ga.u, gb.u, r);
        self.counters.count(r);
        self.events += 1;
        self.settled = false;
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
        // For a single run both boundary ghosts are in `a`: the top one is replaced
        // first, at the end of the key order, so the bottom one's index stays valid
        // unless it comes after it.
        if a == b && ib > ia {
            self.replace(b, ib, false, bottom);
            self.replace(a, ia + 1, true, top);
        } else {
            self.replace(a, ia, true, top);
            self.replace(b, ib, false, bottom);
        }
        self.touched.clear();
        self.touched.push(a);
        if b != a {
            self.touched.push(b);
        }
        if a == b {
            if self.runs[a as usize].span() > self.w {
                self.peel(a, true);
                self.peel(a, false);
            }
        } else {
            if self.runs[a as usize].span() > self.w {
                self.peel(a, true);
            }
            if self.runs[b as usize].span() > self.w {
                self.peel(b, false);
            }
        }
        // Merges around everything that changed.
        let mut k = 0;
        while k < self.touched.len() {
            let r = self.touched[k];
            if self.runs[r as usize].live {
                while self.try_merge(r) {}
                let p = self.runs[r as usize].prev;
                if p != r && self.try_merge(p) {
                    self.touched.push(p);
                }
            }
            k += 1;
        }
        let mut touched = std::mem::take(&mut self.touched);
        touched.retain(|&r| self.runs[r as usize].live);
        touched.sort_unstable();
        touched.dedup();
        for &r in &touched {
            self.refresh_envelopes(r);
        }
        for &r in &touched {
            self.predict(r);
            let p = self.runs[r as usize].prev;
            if touched.binary_search(&p).is_err() {
                self.predict(p);
            }
        }
        self.touched = touched;
        (g, r)
    }
}

impl<R: Restitution> Engine for RunsEngine<R> {
    fn name(&self) -> &'static str {
        "runs"
    }

    fn now(&self) -> f64 {
        self.now
    }

    fn advance_with<S: EventSink>(&mut self, until: f64, sink: &mut S) -> Result<(), EngineError> {
        EngineError::check_forward(self.now, until)?;
        loop {
            let (time, a) = self.tree.min();
            if !due(time, until) {
                break;
            }
            self.guard.check(time)?;
            self.now = time;
            let a = a as u32;
            let run = &self.runs[a as usize];
            let gap = run.lo + run.ghosts.len() as u32 - 1;
            let (g, r) = self.execute(a, time);
            sink.collision(&Collision { time, gap, g, r });
        }
        // A NaN `until` executes nothing and leaves the clock alone, as in the other
        // engines; `+inf` (only reached when no gap ever closes) is not settled.
        if until >= self.now {
            self.now = until;
        }
        if until.is_finite() {
            for r in 0..self.runs.len() as u32 {
                if self.runs[r as usize].live {
                    self.settle(r);
                }
            }
            self.rebuild_all();
            self.settled = true;
        }
        Ok(())
    }

    fn snapshot(&self) -> Snapshot {
        let mut x = Vec::with_capacity(self.n);
        let mut u = Vec::with_capacity(self.n);
        let mut r = self.first;
        loop {
            let run = &self.runs[r as usize];
            if self.settled {
                x.extend(run.ghosts.iter().map(|g| g.at(self.now)));
                u.extend(run.ghosts.iter().map(|g| g.u));
            } else {
                let mut ghosts = run.ghosts.clone();
                let mut pos: Vec<f64> = ghosts.iter().map(|g| g.at(self.now)).collect();
                real_order(&mut ghosts, &mut pos, self.w);
                x.extend(pos);
                u.extend(ghosts.iter().map(|g| g.u));
            }
            r = run.next;
            if r == self.first {
                break;
            }
        }
        Snapshot {
            time: self.now,
            length: self.length,
            x,
            u,
            aggregates: None,
        }
    }

    fn counters(&self) -> Counters {
        self.counters
    }

    fn events(&self) -> u64 {
        self.events
    }

    fn state_bytes(&self) -> usize {
        std::mem::size_of_val(self)
            + self
                .runs
                .iter()
                .map(|r| {
                    std::mem::size_of::<Run>()
                        + r.ghosts.capacity() * std::mem::size_of::<Ghost>()
                        + (r.upper.capacity() + r.lower.capacity()) * std::mem::size_of::<Piece>()
                })
                .sum::<usize>()
            + self.tree.bytes()
            + self.free.capacity() * 4
    }
}

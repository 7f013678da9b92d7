//! A calendar queue with one slot per gap: the fast engine's event queue.
//!
//! Time is cut into buckets of width `w`; an event at time `t` belongs to the *virtual
//! bucket* `b(t) = floor(t / w)` (computed as `floor(t * (1/w))`, which is monotone in
//! `t` because rounding is), stored in the physical bucket `b(t) mod B` (`B` a power of
//! two, about the number of gaps). The queue keeps a cursor `c` with the invariant that
//! every queued event has `b(t) >= c`. The next event is then the smallest `(t, gap)`
//! among the events of the physical bucket `c mod B` whose virtual bucket is `c`, and if
//! there is none, the cursor moves on. The engine only inserts events at times `>= now`,
//! the time of the event it just executed, which lies in bucket `c`, so the invariant
//! holds. The order is exactly `(time, gap)`: the same as the reference engine's.
//!
//! Each gap has at most one event, so re-predicting a gap removes its old entry (a
//! swap-remove in its bucket, found through a back-pointer) and inserts the new one:
//! O(1) work, no stale entries. A bucket holds about one event to execute plus the
//! entries that will be re-predicted before their time comes and a few from later
//! "years" (`b(t) >= c + B`), so finding the next event scans a handful of entries.
//!
//! The bucket width adapts to the collision rate, which falls as the gas cools: the
//! queue counts executed events and buckets the cursor passed, and when the ratio
//! leaves `[1, 4]` events per bucket it rebuilds itself (O(N), at most once per `B`
//! events) with a width aiming at 2. The width never changes which event comes next,
//! only how fast it is found.

/// No slot in this position.
const NONE: u32 = u32::MAX;

/// Per-gap state: predicted time, its virtual bucket, position inside the bucket.
#[derive(Debug, Clone, Copy)]
struct Slot {
    time: f64,
    vb: u64,
    pos: u32,
}

/// See the module docs.
#[derive(Debug, Clone)]
pub(crate) struct Calendar {
    slots: Vec<Slot>,
    buckets: Vec<Vec<u32>>,
    mask: u64,
    inv_width: f64,
    cursor: u64,
    queued: usize,
    /// Events popped and buckets passed since the last width check.
    popped: u64,
    passed: u64,
}

impl Calendar {
    /// A queue holding `times[k]` for gap `k` (`+inf`: nothing scheduled), with the
    /// cursor at time `now <= min(times)`.
    pub(crate) fn new(times: &[f64], now: f64) -> Self {
        let n = times.len();
        let nb = n.next_power_of_two().max(2);
        let mut q = Calendar {
            slots: vec![
                Slot {
                    time: f64::INFINITY,
                    vb: 0,
                    pos: NONE,
                };
                n
            ],
            buckets: vec![Vec::new(); nb],
            mask: nb as u64 - 1,
            inv_width: 1.0,
            cursor: 0,
            queued: 0,
            popped: 0,
            passed: 0,
        };
        for (k, &t) in times.iter().enumerate() {
            q.slots[k].time = t;
        }
        let width = initial_width(times, now);
        q.rebuild(width, now);
        q
    }

    /// Virtual bucket of time `t` under the current width.
    #[inline(always)]
    fn vb(&self, t: f64) -> u64 {
        // `as` saturates, so huge times land in the last virtual bucket: still >= c.
        (t * self.inv_width) as u64
    }

    /// Re-files every queued event for bucket width `width`, cursor at `now`.
    fn rebuild(&mut self, width: f64, now: f64) {
        let width = if width.is_finite() && width > 0.0 {
            width
        } else {
            1.0
        };
        self.inv_width = 1.0 / width;
        for b in &mut self.buckets {
            b.clear();
        }
        self.queued = 0;
        self.cursor = self.vb(now);
        for k in 0..self.slots.len() {
            let t = self.slots[k].time;
            self.slots[k].pos = NONE;
            if t < f64::INFINITY {
                self.link(k, t);
            }
        }
        self.popped = 0;
        self.passed = 0;
    }

    #[inline(always)]
    fn link(&mut self, k: usize, t: f64) {
        let vb = self.vb(t);
        debug_assert!(vb >= self.cursor);
        let bucket = &mut self.buckets[(vb & self.mask) as usize];
        self.slots[k] = Slot {
            time: t,
            vb,
            pos: bucket.len() as u32,
        };
        bucket.push(k as u32);
        self.queued += 1;
    }

    #[inline(always)]
    fn unlink(&mut self, k: usize) {
        let s = self.slots[k];
        if s.pos == NONE {
            return;
        }
        let bucket = &mut self.buckets[(s.vb & self.mask) as usize];
        let last = bucket.pop().unwrap_or(NONE);
        if last != k as u32 && last != NONE {
            bucket[s.pos as usize] = last;
            self.slots[last as usize].pos = s.pos;
        }
        self.slots[k].pos = NONE;
        self.queued -= 1;
    }

    /// Schedules gap `k` at time `t` (`+inf`: nothing), replacing its old event.
    /// `t` must be at least the time of the last event returned by [`Calendar::peek`].
    #[inline(always)]
    pub(crate) fn set(&mut self, k: usize, t: f64) {
        self.unlink(k);
        if t < f64::INFINITY {
            self.link(k, t);
        } else {
            self.slots[k].time = t;
        }
    }

    /// The next event `(time, gap)`, or `None` if nothing is scheduled.
    #[inline(always)]
    pub(crate) fn peek(&mut self) -> Option<(f64, usize)> {
        if self.queued == 0 {
            return None;
        }
        let mut empty = 0u64;
        loop {
            let bucket = &self.buckets[(self.cursor & self.mask) as usize];
            let mut best = (f64::INFINITY, NONE);
            for &g in bucket {
                let s = &self.slots[g as usize];
                if s.vb == self.cursor && (s.time < best.0 || (s.time == best.0 && g < best.1)) {
                    best = (s.time, g);
                }
            }
            if best.1 != NONE {
                return Some((best.0, best.1 as usize));
            }
            self.cursor += 1;
            self.passed += 1;
            empty += 1;
            if empty > self.mask {
                // A whole year without an event: jump straight to the earliest one.
                self.cursor = self
                    .slots
                    .iter()
                    .filter(|s| s.pos != NONE)
                    .map(|s| s.vb)
                    .min()
                    .unwrap_or(self.cursor);
                empty = 0;
            }
        }
    }

    /// Records that the event returned by the last [`Calendar::peek`] (at time `now`)
    /// was executed, and retunes the bucket width now and then.
    #[inline(always)]
    pub(crate) fn executed(&mut self, now: f64) {
        self.popped += 1;
        if self.popped > self.mask {
            let per_bucket = self.popped as f64 / self.passed.max(1) as f64;
            if !(1.0..=4.0).contains(&per_bucket) {
                let width = 2.0 / (self.inv_width * per_bucket);
                self.rebuild(width, now);
            } else {
                self.popped = 0;
                self.passed = 0;
            }
        }
    }

    /// Bytes held (struct and buffers, by capacity).
    pub(crate) fn bytes(&self) -> usize {
        std::mem::size_of_val(self)
            + self.slots.capacity() * std::mem::size_of::<Slot>()
            + self.buckets.capacity() * std::mem::size_of::<Vec<u32>>()
            + self
                .buckets
                .iter()
                .map(|b| b.capacity() * std::mem::size_of::<u32>())
                .sum::<usize>()
    }
}

/// A first bucket width from the initial predictions: if the `m`-th earliest event is
/// `dt` after `now`, events arrive at about `m / dt`; aim at 2 per bucket.
fn initial_width(times: &[f64], now: f64) -> f64 {
    let mut dt: Vec<f64> = times
        .iter()
        .filter(|t| t.is_finite())
        .map(|&t| t - now)
        .collect();
    if dt.is_empty() {
        return 1.0;
    }
    let m = dt.len().min(64);
    let (_, nth, _) = dt.select_nth_unstable_by(m - 1, f64::total_cmp);
    let w = 2.0 * *nth / m as f64;
    if w > 0.0 { w } else { 1.0 }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    fn brute(times: &[f64]) -> Option<(f64, usize)> {
        (0..times.len())
            .filter(|&k| times[k].is_finite())
            .min_by(|&a, &b| times[a].total_cmp(&times[b]).then(a.cmp(&b)))
            .map(|k| (times[k], k))
    }

    /// A monotone event loop like the engine's, with ties, infinities, bursts of events
    /// at the same time, far-future events and rate changes (so the width retunes),
    /// checked against a linear scan at every step.
    #[test]
    fn calendar_pops_in_time_then_gap_order() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
        for n in [1usize, 2, 3, 5, 17, 64, 300] {
            let mut times: Vec<f64> = (0..n)
                .map(|_| {
                    if rng.random::<f64>() < 0.3 {
                        f64::INFINITY
                    } else {
                        rng.random::<f64>()
                    }
                })
                .collect();
            let mut q = Calendar::new(&times, 0.0);
            let mut now = 0.0;
            for step in 0..20_000 {
                let got = q.peek();
                assert_eq!(got, brute(&times), "n = {n}, step {step}");
                let Some((t, k)) = got else { break };
                assert!(t >= now);
                now = t;
                q.executed(now);
                // the rate changes by orders of magnitude over the run
                let scale = if (step / 2000) % 2 == 0 { 1e-3 } else { 10.0 };
                for d in [0usize, 1, n.saturating_sub(1)] {
                    let g = (k + d) % n;
                    let x: f64 = rng.random();
                    times[g] = if x < 0.25 {
                        f64::INFINITY
                    } else if x < 0.35 {
                        now // an immediate event: ties at the current time
                    } else if x < 0.4 {
                        now + 1e6 // far future, many years ahead
                    } else {
                        now + scale * (x * 8.0).floor() / 8.0 // coarse: ties
                    };
                    q.set(g, times[g]);
                }
            }
        }
    }
}

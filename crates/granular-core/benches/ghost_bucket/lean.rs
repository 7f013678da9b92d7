//! The prototype's trains: buckets in velocity order under two tournaments of records.
//!
//! A train of `m` ghosts is `nb` buckets ([`Bucket`], up to 16 lines each) in velocity
//! order (every velocity of a bucket at most every velocity of the next), and two
//! tournaments over them, one for the top and one for
//! the bottom, each `2p` records ([`Rec`]; `p` a power of two `>= nb`, leaves `p..2p`,
//! a leaf the bucket's scan). Every train's buckets sit in one vector and every train's
//! records in one vector per side, so reaching a train's data is one index, not a chain.
//!
//! - **A ghost leaving** (by the slot its root record names) is taken out of its bucket,
//!   the bucket rescanned, and both tournaments replayed from that leaf to the root
//!   (a side whose leaf record came out of the scan unchanged is not replayed).
//! - **A ghost joining** goes into the bucket whose velocities it falls among (a binary
//!   search on the bottom leaves' extreme velocities), then the same rescan and replay.
//!   A full bucket is split in two and the train's tournaments rebuilt (rare).
//! - **A replay** recomputes every node on the path (no early exit); a sibling whose
//!   hold has run out is brought up to date first ([`Lean::fix`]), as `Envelope::refill`
//!   does with its children.
//! - **A failed certificate** ([`Lean::fix`]) recomputes, bottom up, every node and
//!   leaf whose hold has run out, the leaves by rescanning their buckets.

use crate::bucket::{Bucket, Division, LANES, Line, scan};
use crate::node::{Rec, play};

/// Where a train's buckets and records are.
#[derive(Debug, Clone, Copy)]
pub struct TrainIx {
    /// First bucket and number of buckets (room for `p`).
    pub b0: usize,
    pub nb: usize,
    /// First record of each tournament (`2p` of them) and `p`.
    pub r0: usize,
    pub p: usize,
}

/// Buckets filled to this many lines when a train is built.
pub const FILL: usize = 12;

/// Every train's buckets and tournaments (see the module docs).
#[derive(Debug, Clone)]
pub struct Lean {
    pub buckets: Vec<Bucket>,
    pub top: Vec<Rec>,
    pub bot: Vec<Rec>,
    pub trains: Vec<TrainIx>,
    pub division: Division,
    /// Buckets split (a line joined a full one) and trains rebuilt.
    pub splits: u64,
}

impl Lean {
    pub fn new(division: Division) -> Lean {
        Lean {
            buckets: Vec::new(),
            top: Vec::new(),
            bot: Vec::new(),
            trains: Vec::new(),
            division,
            splits: 0,
        }
    }

    /// Adds a train of `lines` (any order, distinct keys) at `now`; returns its index.
    pub fn add_train(&mut self, lines: &[Line], now: f64) -> usize {
        let mut sorted = lines.to_vec();
        sorted.sort_by(|a, b| a.u.total_cmp(&b.u).then(a.key.cmp(&b.key)));
        let nb = sorted.len().div_ceil(FILL).max(1);
        let p = nb.next_power_of_two();
        let ix = TrainIx {
            b0: self.buckets.len(),
            nb,
            r0: self.top.len(),
            p,
        };
        self.buckets.resize(ix.b0 + p, Bucket::EMPTY);
        self.top.resize(ix.r0 + 2 * p, Rec::empty(true));
        self.bot.resize(ix.r0 + 2 * p, Rec::empty(false));
        let m = sorted.len();
        for k in 0..nb {
            let b = &mut self.buckets[ix.b0 + k];
            for g in &sorted[k * m / nb..(k + 1) * m / nb] {
                b.insert(*g);
            }
        }
        self.trains.push(ix);
        let r = self.trains.len() - 1;
        self.rebuild(r, now);
        r
    }

    /// Rescans every bucket of train `r` and recomputes both tournaments at `now`.
    pub fn rebuild(&mut self, r: usize, now: f64) {
        let ix = self.trains[r];
        for k in 0..ix.p {
            if k < ix.nb {
                self.leaves(r, k, now);
            } else {
                self.top[ix.r0 + ix.p + k] = Rec::empty(true);
                self.bot[ix.r0 + ix.p + k] = Rec::empty(false);
            }
        }
        for v in (1..ix.p).rev() {
            let top = self.side::<true>(ix);
            let pt = top[2 * v].at(now);
            play::<true>(top, 2 * v, pt, now, v);
            let bot = self.side::<false>(ix);
            let pb = -bot[2 * v].at(now);
            play::<false>(bot, 2 * v, pb, now, v);
        }
    }

    /// Writes bucket `k`'s two leaf records from a scan at `now`; returns whether each
    /// (top, bottom) changed.
    #[inline(always)]
    fn leaves(&mut self, r: usize, k: usize, now: f64) -> (bool, bool) {
        let ix = self.trains[r];
        let b = &self.buckets[ix.b0 + k];
        let s = scan(b, now, self.division);
        let leaf = |lane: usize, valid: f64, ext: f64| {
            let g = b.line(lane);
            Rec {
                x: g.x,
                u: g.u,
                t: g.t,
                valid,
                ext,
                id: Rec::id(g.key as i32, (k * LANES + lane) as u32),
            }
        };
        let (top, bot) = (
            leaf(s.top, s.top_valid, s.hi),
            leaf(s.bot, s.bot_valid, s.lo),
        );
        let at = ix.r0 + ix.p + k;
        let changed = (self.top[at] != top, self.bot[at] != bot);
        self.top[at] = top;
        self.bot[at] = bot;
        changed
    }

    /// Rescans bucket `k` of train `r` at `now` and replays the side(s) whose leaf changed
    /// (an unchanged leaf leaves every node above it right).
    #[inline(always)]
    fn refresh(&mut self, r: usize, k: usize, now: f64) {
        let (top, bot) = self.leaves(r, k, now);
        if top {
            self.replay_side::<true>(r, k, now);
        }
        if bot {
            self.replay_side::<false>(r, k, now);
        }
    }

    /// The root records of train `r`: its top and its bottom.
    #[inline(always)]
    pub fn root(&self, r: usize) -> (Rec, Rec) {
        let r0 = self.trains[r].r0;
        (self.top[r0 + 1], self.bot[r0 + 1])
    }

    /// Levels of train `r`'s tournaments (0 for one bucket).
    pub fn levels(&self, r: usize) -> u32 {
        self.trains[r].p.trailing_zeros()
    }

    /// Replays both tournaments of train `r` from leaf `k` to the root at `now`.
    #[inline(always)]
    pub fn replay(&mut self, r: usize, k: usize, now: f64) {
        self.replay_side::<true>(r, k, now);
        self.replay_side::<false>(r, k, now);
    }

    /// Train `r`'s records of one side.
    #[inline(always)]
    fn side<const UP: bool>(&mut self, ix: TrainIx) -> &mut [Rec] {
        let tree = if UP { &mut self.top } else { &mut self.bot };
        &mut tree[ix.r0..ix.r0 + 2 * ix.p]
    }

    #[inline(always)]
    fn replay_side<const UP: bool>(&mut self, r: usize, k: usize, now: f64) {
        let ix = self.trains[r];
        let mut v = ix.p + k;
        let leaf = self.side::<UP>(ix)[v];
        let mut pc = if UP { leaf.at(now) } else { -leaf.at(now) };
        while v > 1 {
            if self.side::<UP>(ix)[v ^ 1].valid <= now {
                self.fix_side::<UP>(r, v ^ 1, now);
            }
            pc = play::<UP>(self.side::<UP>(ix), v, pc, now, v >> 1);
            v >>= 1;
        }
    }

    /// Brings node `v` of train `r`'s top (`UP`) or bottom tournament up to date at
    /// `tau`: every node below whose hold has run out is recomputed, leaves by a rescan.
    /// Returns the nodes recomputed.
    #[cold]
    #[inline(never)]
    pub fn fix_side<const UP: bool>(&mut self, r: usize, v: usize, tau: f64) -> u32 {
        let ix = self.trains[r];
        let tree = if UP { &self.top } else { &self.bot };
        if tree[ix.r0 + v].valid > tau {
            return 0;
        }
        if v >= ix.p {
            let k = v - ix.p;
            if k < ix.nb {
                let keep = if UP {
                    self.bot[ix.r0 + v]
                } else {
                    self.top[ix.r0 + v]
                };
                self.leaves(r, k, tau);
                if UP {
                    self.bot[ix.r0 + v] = keep;
                } else {
                    self.top[ix.r0 + v] = keep;
                }
            }
            return 1;
        }
        let k = self.fix_side::<UP>(r, 2 * v, tau) + self.fix_side::<UP>(r, 2 * v + 1, tau);
        let tree = self.side::<UP>(ix);
        let pc = if UP {
            tree[2 * v].at(tau)
        } else {
            -tree[2 * v].at(tau)
        };
        play::<UP>(tree, 2 * v, pc, tau, v);
        k + 1
    }

    /// The root's top (`UP`) or bottom certificate failed at `tau`: bring it up to date.
    pub fn fix(&mut self, r: usize, up: bool, tau: f64) -> u32 {
        if up {
            self.fix_side::<true>(r, 1, tau)
        } else {
            self.fix_side::<false>(r, 1, tau)
        }
    }

    /// Takes the line in `slot` out of train `r` at `now`, and brings the train's bucket and
    /// tournaments up to date.
    #[inline(always)]
    pub fn remove(&mut self, r: usize, slot: u32, now: f64) -> Line {
        let ix = self.trains[r];
        let (k, lane) = (slot as usize / LANES, slot as usize % LANES);
        let b = &mut self.buckets[ix.b0 + k];
        let g = b.remove(lane);
        if b.n == 0 {
            self.drop_bucket(r, k, now);
            return g;
        }
        self.refresh(r, k, now);
        g
    }

    /// Puts line `g` into train `r` at `now`; returns its slot.
    #[inline(always)]
    pub fn insert(&mut self, r: usize, g: Line, now: f64) -> u32 {
        let mut k = self.bucket_for(r, g.u);
        if self.buckets[self.trains[r].b0 + k].n == LANES {
            self.split(r, k, now);
            k = self.bucket_for(r, g.u);
        }
        let ix = self.trains[r];
        let lane = self.buckets[ix.b0 + k].insert(g);
        self.refresh(r, k, now);
        (k * LANES + lane) as u32
    }

    /// The bucket a line of velocity `u` joins: the last one whose smallest velocity is
    /// at most `u` (the first if none), by a binary search on the bottom leaves.
    #[inline(always)]
    fn bucket_for(&self, r: usize, u: f64) -> usize {
        let ix = self.trains[r];
        let leaves = &self.bot[ix.r0 + ix.p..ix.r0 + ix.p + ix.nb];
        leaves.partition_point(|l| l.ext <= u).saturating_sub(1)
    }

    /// Splits the full bucket `k` of train `r` in two and rebuilds the train at `now` (in a
    /// new place with twice the leaves when every leaf is taken).
    #[cold]
    #[inline(never)]
    fn split(&mut self, r: usize, k: usize, now: f64) {
        self.splits += 1;
        let mut ix = self.trains[r];
        if ix.nb == ix.p {
            let old: Vec<Bucket> = self.buckets[ix.b0..ix.b0 + ix.nb].to_vec();
            ix = TrainIx {
                b0: self.buckets.len(),
                nb: ix.nb,
                r0: self.top.len(),
                p: 2 * ix.p,
            };
            self.buckets.resize(ix.b0 + ix.p, Bucket::EMPTY);
            self.buckets[ix.b0..ix.b0 + ix.nb].copy_from_slice(&old);
            self.top.resize(ix.r0 + 2 * ix.p, Rec::empty(true));
            self.bot.resize(ix.r0 + 2 * ix.p, Rec::empty(false));
        }
        let full = self.buckets[ix.b0 + k];
        self.buckets
            .copy_within(ix.b0 + k + 1..ix.b0 + ix.nb, ix.b0 + k + 2);
        let mut lines: Vec<Line> = (0..LANES).map(|i| full.line(i)).collect();
        lines.sort_by(|a, b| a.u.total_cmp(&b.u).then(a.key.cmp(&b.key)));
        let (mut lo, mut hi) = (Bucket::EMPTY, Bucket::EMPTY);
        for (i, g) in lines.into_iter().enumerate() {
            let half = if i < LANES / 2 { &mut lo } else { &mut hi };
            half.insert(g);
        }
        self.buckets[ix.b0 + k] = lo;
        self.buckets[ix.b0 + k + 1] = hi;
        ix.nb += 1;
        self.trains[r] = ix;
        self.rebuild(r, now);
    }

    /// Drops the emptied bucket `k` of train `r` and rebuilds the train at `now`.
    #[cold]
    #[inline(never)]
    fn drop_bucket(&mut self, r: usize, k: usize, now: f64) {
        let mut ix = self.trains[r];
        assert!(ix.nb > 1, "a train's last ghost left");
        self.buckets
            .copy_within(ix.b0 + k + 1..ix.b0 + ix.nb, ix.b0 + k);
        ix.nb -= 1;
        self.buckets[ix.b0 + ix.nb] = Bucket::EMPTY;
        self.trains[r] = ix;
        self.rebuild(r, now);
    }

    /// The lines of train `r`, bucket by bucket (for the checks).
    pub fn members(&self, r: usize) -> Vec<Line> {
        let ix = self.trains[r];
        (0..ix.nb)
            .flat_map(|k| {
                let b = &self.buckets[ix.b0 + k];
                (0..b.n).map(move |i| b.line(i))
            })
            .collect()
    }

    /// Bytes held by buckets and records.
    pub fn bytes(&self) -> usize {
        self.buckets.len() * size_of::<Bucket>() + 2 * self.top.len() * size_of::<Rec>()
    }
}

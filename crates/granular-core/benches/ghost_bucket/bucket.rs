//! A bucket of up to 16 ghost lines in a structure of arrays, and its scan.
//!
//! The lanes `0..n` hold the members in no particular order (a train keeps its buckets in
//! velocity order, each bucket a slice of the train's velocities, so a lane order inside
//! one would buy nothing but shifts); the lanes past `n` hold NaN positions and
//! velocities, so that every comparison with them is false and no lane needs a mask of
//! its own. One pass over the sixteen lanes, the dead lanes turned into `-inf` (top) and
//! `+inf` (bottom), gives the top, the bottom, the velocity range and the exact times the
//! top and bottom change, the arithmetic of `Envelope::scan_side` lane for lane. Members
//! exactly level with the leader (a tie the matches break by velocity, then key) are
//! settled by a rare branch. An insertion writes lane `n`; a removal moves the last lane
//! into the hole.
//!
//! **Without branches.** A select between two `f64`s becomes a branch unless its
//! condition is one floating-point comparison and it is marked unpredictable
//! (`select_unpredictable`; otherwise the compiler turns a select of loaded values into
//! a branch). So the dead lanes are NaN rather than masked by `i < n`, the selects hang
//! on single comparisons.

/// Lanes of a bucket.
pub const LANES: usize = 16;

use std::hint::select_unpredictable as pick;

/// A free ghost line: position `x` at time `t`, velocity `u`, and its key in the train.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Line {
    pub x: f64,
    pub u: f64,
    pub t: f64,
    pub key: i64,
}

impl Line {
    /// Position at time `s`.
    #[inline(always)]
    pub fn at(&self, s: f64) -> f64 {
        self.x + self.u * (s - self.t)
    }
}

/// Up to [`LANES`] lines in `(u, key)` order, one array per field.
#[derive(Debug, Clone, Copy)]
#[repr(C, align(64))]
pub struct Bucket {
    pub x: [f64; LANES],
    pub u: [f64; LANES],
    pub t: [f64; LANES],
    pub key: [i64; LANES],
    pub n: usize,
}

/// A bucket's top and bottom lanes at the scan's time and until when each holds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scan {
    pub top: usize,
    pub top_valid: f64,
    pub bot: usize,
    pub bot_valid: f64,
    /// The smallest and largest velocity.
    pub lo: f64,
    pub hi: f64,
}

impl Bucket {
    pub const EMPTY: Bucket = Bucket {
        x: [f64::NAN; LANES],
        u: [f64::NAN; LANES],
        t: [0.0; LANES],
        key: [0; LANES],
        n: 0,
    };

    /// The line in lane `i`.
    #[inline(always)]
    pub fn line(&self, i: usize) -> Line {
        Line {
            x: self.x[i],
            u: self.u[i],
            t: self.t[i],
            key: self.key[i],
        }
    }

    /// Puts `g` into lane `n` (the bucket must not be full) and returns the lane.
    #[inline(always)]
    pub fn insert(&mut self, g: Line) -> usize {
        debug_assert!(self.n < LANES);
        let at = self.n;
        self.x[at] = g.x;
        self.u[at] = g.u;
        self.t[at] = g.t;
        self.key[at] = g.key;
        self.n += 1;
        at
    }

    /// Removes the line in lane `lane` (the last lane moves into it) and returns it.
    #[inline(always)]
    pub fn remove(&mut self, lane: usize) -> Line {
        debug_assert!(lane < self.n);
        let g = self.line(lane);
        let last = self.n - 1;
        self.x[lane] = self.x[last];
        self.u[lane] = self.u[last];
        self.t[lane] = self.t[last];
        self.key[lane] = self.key[last];
        self.x[last] = f64::NAN;
        self.u[last] = f64::NAN;
        self.t[last] = 0.0;
        self.key[last] = 0;
        self.n = last;
        g
    }
}

/// The largest of `a` and its lane (the first of equal ones), by a tree of pairs.
#[inline(always)]
fn argmax16(a: &[f64; LANES]) -> (f64, usize) {
    let (mut m, mut k) = ([0.0; 8], [0usize; 8]);
    for i in 0..8 {
        let c = a[i + 8] > a[i];
        m[i] = if a[i + 8] > a[i] { a[i + 8] } else { a[i] };
        k[i] = pick(c, i + 8, i);
    }
    for w in [4, 2, 1] {
        for i in 0..w {
            let c = m[i + w] > m[i];
            m[i] = if m[i + w] > m[i] { m[i + w] } else { m[i] };
            k[i] = pick(c, k[i + w], k[i]);
        }
    }
    (m[0], k[0])
}

/// The smallest of `a` and its lane (the first of equal ones).
#[inline(always)]
fn argmin16(a: &[f64; LANES]) -> (f64, usize) {
    let (mut m, mut k) = ([0.0; 8], [0usize; 8]);
    for i in 0..8 {
        let c = a[i + 8] < a[i];
        m[i] = if a[i + 8] < a[i] { a[i + 8] } else { a[i] };
        k[i] = pick(c, i + 8, i);
    }
    for w in [4, 2, 1] {
        for i in 0..w {
            let c = m[i + w] < m[i];
            m[i] = if m[i + w] < m[i] { m[i + w] } else { m[i] };
            k[i] = pick(c, k[i + w], k[i]);
        }
    }
    (m[0], k[0])
}

#[inline(always)]
fn min16(a: &[f64; LANES]) -> f64 {
    argmin16(a).0
}

#[inline(always)]
fn max16(a: &[f64; LANES]) -> f64 {
    argmax16(a).0
}

/// How many lanes equal `m`.
#[inline(always)]
fn count_equal(a: &[f64; LANES], m: f64) -> u64 {
    let mut n = 0;
    for &v in a {
        n += u64::from(v == m);
    }
    n
}

/// How a scan computes the change times.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Division {
    /// Sixteen divisions for the top and sixteen for the bottom.
    TwoSided,
    /// One division per lane: a lane faster than the top is a candidate for the top
    /// only, one slower than the bottom for the bottom only, unless the bottom is
    /// faster than the top (then some lanes are both, and both sides are divided).
    Shared,
}

/// The top, the bottom and the exact times they change, at `now` (the bucket must not
/// be empty). The arithmetic is `Envelope::scan_side`'s: a member faster outwards than
/// the leader overtakes it at `now + lead / (velocity difference)`; the first of them
/// ends the leader's hold. A hold that rounds to `now` (a lead below rounding) hands the
/// lead over as the scan does ([`settle`], a rare branch).
#[inline(always)]
pub fn scan(b: &Bucket, now: f64, division: Division) -> Scan {
    debug_assert!(b.n > 0);
    let (mut pt, mut pb) = ([0.0; LANES], [0.0; LANES]);
    let (mut ul, mut uh) = ([0.0; LANES], [0.0; LANES]);
    for i in 0..LANES {
        // NaN in the dead lanes, which the selects (on `is_nan`) turn into sentinels
        let u = b.u[i];
        let p = b.x[i] + u * (now - b.t[i]);
        pt[i] = pick(p.is_nan(), f64::NEG_INFINITY, p);
        pb[i] = pick(p.is_nan(), f64::INFINITY, p);
        ul[i] = pick(u.is_nan(), f64::INFINITY, u);
        uh[i] = pick(u.is_nan(), f64::NEG_INFINITY, u);
    }
    let ((mt, mut top), (mb, mut bot)) = (argmax16(&pt), argmin16(&pb));
    if count_equal(&pt, mt) > 1 {
        top = level::<true>(b, &pt, mt);
    }
    if count_equal(&pb, mb) > 1 {
        bot = level::<false>(b, &pb, mb);
    }
    let (ut, ub) = (b.u[top], b.u[bot]);
    let (wt, wb) = (pt[top], pb[bot]);
    let (mut ct, mut cb) = ([f64::INFINITY; LANES], [f64::INFINITY; LANES]);
    if division == Division::Shared && ub <= ut {
        // Faster than the top means faster than the bottom: one quotient per lane.
        for i in 0..LANES {
            let up = b.u[i] > ut;
            let num = pick(up, wt - pt[i], pb[i] - wb);
            let den = pick(up, b.u[i] - ut, ub - b.u[i]);
            let q = now + num / den;
            ct[i] = pick(b.u[i] > ut, q, f64::INFINITY);
            cb[i] = pick(b.u[i] < ub, q, f64::INFINITY);
        }
    } else {
        for i in 0..LANES {
            let qt = now + (wt - pt[i]) / (b.u[i] - ut);
            let qb = now + (pb[i] - wb) / (ub - b.u[i]);
            ct[i] = pick(b.u[i] > ut, qt, f64::INFINITY);
            cb[i] = pick(b.u[i] < ub, qb, f64::INFINITY);
        }
    }
    let (mut s, ft, fb) = (
        Scan {
            top,
            top_valid: 0.0,
            bot,
            bot_valid: 0.0,
            lo: min16(&ul),
            hi: max16(&uh),
        },
        min16(&ct),
        min16(&cb),
    );
    (s.top, s.top_valid) = if ft > now {
        (top, ft)
    } else {
        settle::<true>(b, now, top)
    };
    (s.bot, s.bot_valid) = if fb > now {
        (bot, fb)
    } else {
        settle::<false>(b, now, bot)
    };
    s
}

/// Of the lanes whose position `p` is `m` (members exactly level at the scan's time),
/// the one the matches pick for the top (`UP`) or bottom: the faster outwards, then the
/// outer key.
#[cold]
#[inline(never)]
fn level<const UP: bool>(b: &Bucket, p: &[f64; LANES], m: f64) -> usize {
    let s = if UP { 1.0 } else { -1.0 };
    let mut w = p.iter().position(|&v| v == m).unwrap_or(0);
    for (i, &pi) in p.iter().enumerate() {
        if pi == m {
            let (ui, uw) = (s * b.u[i], s * b.u[w]);
            let outer = if UP {
                b.key[i] > b.key[w]
            } else {
                b.key[i] < b.key[w]
            };
            if ui > uw || (ui == uw && outer) {
                w = i;
            }
        }
    }
    w
}

/// One side of [`scan`] from leader `w`, handing the lead over while the first overtaking
/// rounds to `now`: `Envelope::scan_side`'s loop (ties of times to the faster one).
#[cold]
#[inline(never)]
pub fn settle<const UP: bool>(b: &Bucket, now: f64, mut w: usize) -> (usize, f64) {
    let s = if UP { 1.0 } else { -1.0 };
    let pos = |i: usize| s * b.line(i).at(now);
    let vel = |i: usize| s * b.u[i];
    loop {
        let (mut first, mut by) = (f64::INFINITY, w);
        for i in 0..b.n {
            if vel(i) > vel(w) {
                let c = now + (pos(w) - pos(i)) / (vel(i) - vel(w));
                if c < first || (c == first && vel(i) > vel(by)) {
                    (first, by) = (c, i);
                }
            }
        }
        if first > now {
            return (w, first);
        }
        w = by;
    }
}

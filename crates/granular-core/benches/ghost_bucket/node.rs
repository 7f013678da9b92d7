//! The lean tournament node: one 48-byte record per node and side, the winner's line in
//! it, and the match between two records.
//!
//! A record holds its subtree's winner for one side (top or bottom): the winner's line
//! (`x`, `u`, `t`, and its key), where it sits (its slot: bucket `<< 4 | lane`; key and
//! slot packed in one word, `id`), until when it
//! holds (`valid`), and the subtree's extreme velocity on that side (`ext`: the largest
//! for the top, the smallest for the bottom), which bounds how fast the subtree can
//! catch up and is the train's velocity range at the root, so no separate range climb is
//! needed. The match is `engine::ghost::envelope`'s `duel` with the same arithmetic
//! and the same result; what differs is how it is written: the common case (the two
//! positions differ, the winner's hold is later than `now`) is straight-line code (the
//! winner an index, minima and maxima, selects on single comparisons), and the two rare
//! cases (an exact tie in position, a lead below rounding) leave it through predictable
//! branches to out-of-line code.

use std::hint::select_unpredictable as pick;

/// A subtree's winner for one side (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
#[repr(C)]
pub struct Rec {
    pub x: f64,
    pub u: f64,
    pub t: f64,
    pub valid: f64,
    pub ext: f64,
    /// The winner's key (high 32 bits) and slot (low 32 bits).
    pub id: u64,
}

impl Rec {
    /// An empty subtree for the top (`UP`) or the bottom: never ahead, never a threat.
    pub const fn empty(up: bool) -> Rec {
        Rec {
            x: if up { f64::NEG_INFINITY } else { f64::INFINITY },
            u: 0.0,
            t: 0.0,
            valid: f64::INFINITY,
            ext: if up { f64::NEG_INFINITY } else { f64::INFINITY },
            id: Rec::id(if up { i32::MIN } else { i32::MAX }, u32::MAX),
        }
    }

    /// Key and slot packed as in `id`.
    pub const fn id(key: i32, slot: u32) -> u64 {
        ((key as u32 as u64) << 32) | slot as u64
    }

    /// The winner's key.
    #[inline(always)]
    pub fn key(&self) -> i32 {
        (self.id >> 32) as u32 as i32
    }

    /// The winner's slot.
    #[inline(always)]
    pub fn slot(&self) -> u32 {
        self.id as u32
    }

    /// The winner's position at `s`.
    #[inline(always)]
    pub fn at(&self, s: f64) -> f64 {
        self.x + self.u * (s - self.t)
    }
}

/// `v` seen outwards: as it is for the top, negated for the bottom.
#[inline(always)]
fn out<const UP: bool>(v: f64) -> f64 {
    if UP { v } else { -v }
}

/// The match at `now` between record `i` of `tree` and its sibling `i ^ 1` (`tree` is
/// one train's `2p` records), for the top (`UP`)
/// or the bottom, given record `i`'s outward position `pa` (carried up the path); writes
/// the parent's record into `tree[parent]` and returns its winner's outward position.
/// Same rules and arithmetic as `duel`: the winner is the one ahead, and it holds until
/// `min(its own validity, the loser's overtaking time, max(the loser's validity, the
/// time the losing subtree could catch up at its extreme velocity))`.
///
/// The winner is chosen as an index (a conditional move on integers) and its fields and
/// the loser's are loaded through it: a select between two `f64`s whose condition has
/// other uses becomes a branch on x86-64, whichever way it is written. Fields are read
/// and written one by one, eight bytes each, so that a record written on one level is
/// read back on the next from the store buffer (a wider copy would read across two
/// stores and stall).
#[inline(always)]
pub fn play<const UP: bool>(tree: &mut [Rec], i: usize, pa: f64, now: f64, parent: usize) -> f64 {
    // one train's records are a power of two: masked indices need no bounds checks
    let m = tree.len() - 1;
    let j = (i ^ 1) & m;
    let pb = out::<UP>(tree[j].at(now));
    if pb == pa {
        return tie::<UP>(tree, i, now, parent);
    }
    let wi = pick(pb > pa, j, i) & m;
    let (w, l) = (&tree[wi], &tree[(wi ^ 1) & m]);
    let pw = if pb > pa { pb } else { pa };
    let pl = if pb < pa { pb } else { pa };
    let (uw, ul) = (out::<UP>(w.u), out::<UP>(l.u));
    let lead = pw - pl;
    let cert = now + lead / (ul - uw);
    let later = cert > now;
    if ul > uw && !later {
        return tie::<UP>(tree, i, now, parent);
    }
    let el = out::<UP>(l.ext);
    let bound = now + lead / (el - uw);
    let cert = pick(ul > uw, cert, f64::INFINITY);
    let bound = pick(el > uw, bound, f64::INFINITY);
    let hold = if l.valid > bound { l.valid } else { bound };
    let hold = if cert < hold { cert } else { hold };
    let valid = if w.valid < hold { w.valid } else { hold };
    let ext = if UP {
        if l.ext > w.ext { l.ext } else { w.ext }
    } else if l.ext < w.ext {
        l.ext
    } else {
        w.ext
    };
    let (x, u, t, id) = (w.x, w.u, w.t, w.id);
    let d = &mut tree[parent & m];
    d.x = x;
    d.u = u;
    d.t = t;
    d.valid = valid;
    d.ext = ext;
    d.id = id;
    pw
}

/// [`play`] written as `envelope::duel` is, with every rule spelled out (ties in
/// position, then velocity, then key; a lead below rounding to the faster one): the
/// rare cases, and the oracle the checks compare [`duel`] with.
#[inline(never)]
pub fn duel_plain<const UP: bool>(a: &Rec, b: &Rec, now: f64) -> Rec {
    let s = if UP { 1.0 } else { -1.0 };
    let (pa, pb) = (s * a.at(now), s * b.at(now));
    let (ua, ub) = (s * a.u, s * b.u);
    let outer_b = if UP {
        b.key() > a.key()
    } else {
        b.key() < a.key()
    };
    let b_ahead = pb > pa || (pb == pa && (ub > ua || (ub == ua && outer_b)));
    let (w, l, pw, pl, uw, ul) = if b_ahead {
        (b, a, pb, pa, ub, ua)
    } else {
        (a, b, pa, pb, ua, ub)
    };
    let ext = if UP {
        a.ext.max(b.ext)
    } else {
        a.ext.min(b.ext)
    };
    let lead = pw - pl;
    let bound = |l: &Rec, uw: f64, lead: f64| {
        let e = s * l.ext;
        if e > uw {
            now + lead / (e - uw)
        } else {
            f64::INFINITY
        }
    };
    let valid = if ul > uw {
        let cert = now + lead / (ul - uw);
        if cert > now {
            w.valid.min(cert.min(l.valid.max(bound(l, uw, lead))))
        } else {
            // a lead below rounding: the faster one wins and is never overtaken by the
            // other; its subtree is bounded as below
            let valid = l.valid.min(w.valid.max(bound(w, ul, pl - pw)));
            return Rec { ext, valid, ..*l };
        }
    } else {
        w.valid.min(l.valid.max(bound(l, uw, lead)))
    };
    Rec { ext, valid, ..*w }
}

/// [`play`]'s rare cases by [`duel_plain`].
#[cold]
#[inline(never)]
fn tie<const UP: bool>(tree: &mut [Rec], i: usize, now: f64, parent: usize) -> f64 {
    let r = duel_plain::<UP>(&tree[i], &tree[i ^ 1], now);
    tree[parent] = r;
    out::<UP>(r.at(now))
}

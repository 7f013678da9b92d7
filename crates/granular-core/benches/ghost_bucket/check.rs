//! Brute-force answers the prototype and the baseline are checked against before they
//! are timed, so that the timings are of correct code.
//!
//! The oracle knows nothing of buckets or trees: a train is a list of lines, its top at `s`
//! the line ahead at `s` (ties to the faster one, then the larger key), its bottom the
//! mirror, and a leader's hold the first time a faster member overtakes it, with the
//! hand-over of a lead below rounding (`Envelope::scan_side`'s rule).

use crate::bucket::{self, Bucket, Division, Line, scan};
use crate::lean::Lean;
use crate::node::duel_plain;
use crate::today::Today;
use rand::{Rng, SeedableRng};

/// Outward order of two lines at `s`: whether `a` is ahead of `b` for the top (`up`) or
/// the bottom, ties to the one moving outwards faster, then to the outer key.
fn ahead(a: &Line, b: &Line, s: f64, up: bool) -> bool {
    let k = if up { 1.0 } else { -1.0 };
    let (pa, pb) = (k * a.at(s), k * b.at(s));
    let (ua, ub) = (k * a.u, k * b.u);
    let outer = if up { a.key > b.key } else { a.key < b.key };
    pa > pb || (pa == pb && (ua > ub || (ua == ub && outer)))
}

/// The top (`up`) or bottom of `lines` at `s`.
pub fn extreme(lines: &[Line], s: f64, up: bool) -> Line {
    let mut w = lines[0];
    for g in &lines[1..] {
        if ahead(g, &w, s, up) {
            w = *g;
        }
    }
    w
}

/// The exact hold of the top (`up`) or bottom of `lines` at `s`: leader and the first
/// time a faster member overtakes it, handing over leads below rounding.
pub fn hold(lines: &[Line], s: f64, up: bool) -> (Line, f64) {
    let k = if up { 1.0 } else { -1.0 };
    let mut w = extreme(lines, s, up);
    loop {
        let (mut first, mut by) = (f64::INFINITY, w);
        for g in lines {
            if k * g.u > k * w.u {
                let c = s + (k * w.at(s) - k * g.at(s)) / (k * g.u - k * w.u);
                if c < first || (c == first && k * g.u > k * by.u) {
                    (first, by) = (c, *g);
                }
            }
        }
        if first > s {
            return (w, first);
        }
        w = by;
    }
}

/// Whether `got` is the oracle's extreme `want` at `s`, or a line level with it to
/// rounding (a lead below rounding that went to the faster one).
fn same_place(got: &Line, want: &Line, s: f64) -> bool {
    got.key == want.key || (got.at(s) - want.at(s)).abs() <= 1e-12 * want.at(s).abs().max(1.0)
}

fn sorted_keys(lines: &[Line]) -> Vec<i64> {
    let mut k: Vec<i64> = lines.iter().map(|g| g.key).collect();
    k.sort_unstable();
    k
}

/// One bucket against the oracle: dead lanes NaN, and the scan's answer bit for bit.
pub fn check_bucket(b: &Bucket, now: f64, division: Division) {
    let lines: Vec<Line> = (0..b.n).map(|i| b.line(i)).collect();
    assert!((b.n..bucket::LANES).all(|i| b.x[i].is_nan() && b.u[i].is_nan()));
    let s = scan(b, now, division);
    let lo = lines.iter().map(|g| g.u).fold(f64::INFINITY, f64::min);
    let hi = lines.iter().map(|g| g.u).fold(f64::NEG_INFINITY, f64::max);
    assert_eq!((s.lo, s.hi), (lo, hi), "bucket velocity range");
    for (up, lane, valid) in [(true, s.top, s.top_valid), (false, s.bot, s.bot_valid)] {
        let (w, h) = hold(&lines, now, up);
        assert_eq!(b.line(lane), w, "bucket leader (up = {up})");
        assert_eq!(valid.to_bits(), h.to_bits(), "bucket hold (up = {up})");
    }
}

/// Train `r` of the prototype against the oracle at `now`: members, every bucket, the
/// roots (leaders, holds later than `now`, velocity range), and, where the train's nodes
/// were all computed at `now`, every node equal to the plain match of its children.
pub fn check_lean(l: &Lean, r: usize, members: &[Line], now: f64, fresh: bool) {
    assert_eq!(
        sorted_keys(&l.members(r)),
        sorted_keys(members),
        "train {r} members"
    );
    let ix = l.trains[r];
    for k in 0..ix.nb {
        check_bucket(&l.buckets[ix.b0 + k], now, l.division);
    }
    let (top, bot) = l.root(r);
    let as_line = |x: &crate::node::Rec| Line {
        x: x.x,
        u: x.u,
        t: x.t,
        key: i64::from(x.key()),
    };
    assert!(
        top.valid > now && bot.valid > now,
        "train {r}: a hold in the past"
    );
    let (want_top, want_bot) = (extreme(members, now, true), extreme(members, now, false));
    assert!(same_place(&as_line(&top), &want_top, now), "train {r} top");
    assert!(
        same_place(&as_line(&bot), &want_bot, now),
        "train {r} bottom"
    );
    let hi = members
        .iter()
        .map(|g| g.u)
        .fold(f64::NEG_INFINITY, f64::max);
    let lo = members.iter().map(|g| g.u).fold(f64::INFINITY, f64::min);
    assert_eq!((top.ext, bot.ext), (hi, lo), "train {r} velocity range");
    if fresh {
        for v in 1..ix.p {
            let (t, b) = (&l.top[ix.r0..], &l.bot[ix.r0..]);
            assert_eq!(t[v], duel_plain::<true>(&t[2 * v], &t[2 * v + 1], now));
            assert_eq!(b[v], duel_plain::<false>(&b[2 * v], &b[2 * v + 1], now));
        }
    }
}

/// Train `r` of the baseline against the oracle at `now`.
pub fn check_today(t: &Today, r: usize, members: &[Line], now: f64) {
    assert_eq!(
        sorted_keys(&t.members(r)),
        sorted_keys(members),
        "train {r} members"
    );
    let (top, tv, bot, bv) = t.root(r);
    assert!(tv > now && bv > now, "train {r}: a hold in the past");
    assert!(
        same_place(&top, &extreme(members, now, true), now),
        "train {r} top"
    );
    assert!(
        same_place(&bot, &extreme(members, now, false), now),
        "train {r} bottom"
    );
}

/// The prototype's holds as the engine uses them: from `now`, time advances to random
/// targets; every root hold that runs out on the way is processed ([`Lean::fix`]) at
/// its time, and at every target the roots are the oracle's extremes. Returns the
/// certificate failures processed.
pub fn follow(l: &mut Lean, r: usize, members: &[Line], now: f64, steps: usize) -> u64 {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(r as u64);
    let mut s = now;
    let mut failures = 0;
    for _ in 0..steps {
        let target = s + rng.random_range(0.0..4.0);
        loop {
            let (top, bot) = l.root(r);
            let tau = top.valid.min(bot.valid);
            if tau > target {
                break;
            }
            assert!(tau >= s, "train {r}: hold {tau} before {s}");
            s = tau;
            l.fix(r, top.valid <= bot.valid, tau);
            failures += 1;
        }
        s = target;
        let (top, bot) = l.root(r);
        let line = |x: &crate::node::Rec| Line {
            x: x.x,
            u: x.u,
            t: x.t,
            key: i64::from(x.key()),
        };
        assert!(
            same_place(&line(&top), &extreme(members, s, true), s),
            "train {r} top at {s}"
        );
        assert!(
            same_place(&line(&bot), &extreme(members, s, false), s),
            "train {r} bottom at {s}"
        );
    }
    failures
}

//! The lean ghost node and bucket, prototyped alone and timed against today's envelope.
//!
//! Today's ghost engine keeps one kinetic tournament per train whose leaves are single
//! ghosts, a node spread over three arrays and a slot lookup. The design tested here
//! puts 16 ghosts per leaf (a [`bucket::Bucket`], structure of arrays in velocity order,
//! its top, bottom and their exact change times from one scan) under two tournaments of
//! 48-byte records that carry their winner's line ([`node::Rec`]), so a path is three to
//! four levels shorter and a level reads one record. Before an engine is built on it, the
//! two operations that the engine's events are made of are measured here on the trains of
//! a late-time paper realization ([`sample`]), beside the same operations on today's
//! envelope and arena compiled from the engine's own files ([`today`]):
//!
//! - **a leaf-to-root path**: the train's top leaf changed, both tournaments (top and
//!   bottom) brought up to date; reported per path and per tree level;
//! - **a move across a boundary**: train `a`'s top ghost leaves `a` and joins the next train
//!   `b` level with `b`'s bottom (the elastic collision the engine executes by a move),
//!   then moves back (a ghost leaving `b` and joining `a` at its top); each move is
//!   remove, rescan, replay in one train and insert, rescan, replay in the other;
//! - **a bucket scan** alone, in the two ways of dividing ([`bucket::Division`]).
//!
//! Every answer is checked against a brute-force oracle ([`check`]) before anything is
//! timed. Times are the thread's CPU time, prototype and baseline interleaved within
//! each repeat, medians over repeats; the ratio is taken within each repeat.
//!
//! ```text
//! cargo bench -p granular-core --bench ghost_bucket -- [--at 2048,8192] [--delta 0.004]
//!     [--repeats 11] [--inner 40]
//! ```
//!
//! For instruction counts, run the built binary under
//! `valgrind --tool=callgrind --branch-sim=yes` with `--count --repeats 1 --inner 4`
//! (`--count`: no clock, which does not work under valgrind): the
//! operations are the out-of-line functions `pass_*`, each called `inner` times per
//! state and timed variant, and the program prints how many operations one call does.

mod bucket;
mod calib;
mod check;
mod lean;
mod node;
mod sample;
mod today;

use bucket::{Division, Line, scan};
use lean::Lean;
use std::hint::black_box;
use today::Today;

/// CPU time of the calling thread, seconds.
fn cpu() -> f64 {
    let t = rustix::time::clock_gettime(rustix::time::ClockId::ThreadCPUTime);
    t.tv_sec as f64 + t.tv_nsec as f64 * 1e-9
}

#[derive(Debug, Clone)]
struct Args {
    at: Vec<f64>,
    delta: f64,
    repeats: usize,
    inner: usize,
    /// No clock (for callgrind, under which rustix's clock cannot find the vDSO).
    count: bool,
}

fn args() -> Args {
    let mut a = Args {
        at: vec![2048.0, 8192.0],
        delta: 0.004,
        repeats: 11,
        inner: 40,
        count: false,
    };
    let argv: Vec<String> = std::env::args().skip(1).collect();
    let mut i = 0;
    while i < argv.len() {
        let value = argv.get(i + 1).cloned().unwrap_or_default();
        match argv[i].as_str() {
            "--at" => a.at = value.split(',').filter_map(|s| s.parse().ok()).collect(),
            "--delta" => a.delta = value.parse().expect("--delta takes a number"),
            "--repeats" => a.repeats = value.parse().expect("--repeats takes a count"),
            "--inner" => a.inner = value.parse().expect("--inner takes a count"),
            "--count" => {
                a.count = true;
                i += 1;
                continue;
            }
            // `cargo bench` passes `--bench`
            _ => {
                i += 1;
                continue;
            }
        }
        i += 2;
    }
    a.at.sort_by(f64::total_cmp);
    a
}

/// One state's trains in both structures, and the operations' targets.
struct Setup {
    now: f64,
    members: Vec<Vec<Line>>,
    kmin: Vec<i64>,
    today: Today,
    lean: Lean,
    lean2: Lean,
    /// Trains with a tree in both structures (more than 16 ghosts).
    treed: Vec<usize>,
    /// Neighbouring trains `(a, b)` whose left one can give a ghost.
    pairs: Vec<(usize, usize)>,
}

fn setup(state: &sample::State, delta: f64) -> Setup {
    let now = state.time;
    let members = sample::trains(state, delta);
    let (mut today, mut lean, mut lean2) = (
        Today::new(),
        Lean::new(Division::Shared),
        Lean::new(Division::TwoSided),
    );
    for m in &members {
        today.add_train(m, now);
        lean.add_train(m, now);
        lean2.add_train(m, now);
    }
    let kmin = members
        .iter()
        .map(|m| m.iter().map(|g| g.key).min().unwrap_or(0))
        .collect();
    let treed = (0..members.len())
        .filter(|&r| members[r].len() > 16)
        .collect();
    let pairs = (0..members.len().saturating_sub(1))
        .filter(|&a| members[a].len() >= 2)
        .map(|a| (a, a + 1))
        .collect();
    Setup {
        now,
        members,
        kmin,
        today,
        lean,
        lean2,
        treed,
        pairs,
    }
}

/// Checks both structures against the oracle: after building, after one pass of every
/// operation, and (prototype) while time runs on through certificate failures.
fn verify(s: &mut Setup) -> u64 {
    let now = s.now;
    for r in 0..s.members.len() {
        check::check_lean(&s.lean, r, &s.members[r], now, true);
        check::check_lean(&s.lean2, r, &s.members[r], now, true);
        check::check_today(&s.today, r, &s.members[r], now);
    }
    for (a, b) in s.pairs.clone() {
        verify_move(s, a, b);
    }
    let mut failures = 0;
    for lean in [&s.lean, &s.lean2] {
        let mut follow = lean.clone();
        for r in 0..s.members.len() {
            failures += check::follow(&mut follow, r, &s.members[r], now, 8);
        }
    }
    failures
}

/// One boundary move and its way back, in all three structures, against the oracle.
fn verify_move(s: &mut Setup, a: usize, b: usize) {
    let now = s.now;
    let (slot, g) = s.today.move_down(a, b, now);
    let (lslot, lg) = lean_move_down(&mut s.lean, a, b, s.kmin[b], now);
    let (lslot2, lg2) = lean_move_down(&mut s.lean2, a, b, s.kmin[b], now);
    assert!(g == lg && g == lg2, "the same ghost moves");
    let mut moved = s.members[a].clone();
    moved.retain(|x| x.key != g.key);
    let mut into = s.members[b].clone();
    let passed = check::extreme(&s.members[b], now, false);
    into.push(Line {
        x: passed.at(now),
        t: now,
        key: s.kmin[b] - 1,
        ..g
    });
    for lean in [&s.lean, &s.lean2] {
        check::check_lean(lean, a, &moved, now, false);
        check::check_lean(lean, b, &into, now, false);
    }
    check::check_today(&s.today, a, &moved, now);
    check::check_today(&s.today, b, &into, now);
    s.today.move_up(a, b, slot, g, now);
    lean_move_up(&mut s.lean, a, b, lslot, lg, now);
    lean_move_up(&mut s.lean2, a, b, lslot2, lg2, now);
    for r in [a, b] {
        check::check_lean(&s.lean, r, &s.members[r], now, false);
        check::check_lean(&s.lean2, r, &s.members[r], now, false);
        check::check_today(&s.today, r, &s.members[r], now);
    }
}

/// Prototype: train `a`'s top leaves and joins `b` level with `b`'s bottom; returns its
/// slot in `b` and its line before the move.
#[inline(always)]
fn lean_move_down(l: &mut Lean, a: usize, b: usize, kmin_b: i64, now: f64) -> (u32, Line) {
    let (top, _) = l.root(a);
    let g = l.remove(a, top.slot(), now);
    let (tb, bb) = l.root(b);
    let fits = tb.ext.max(g.u) - bb.ext.min(g.u);
    let moved = Line {
        x: bb.at(now),
        t: now,
        key: kmin_b - 1,
        ..g
    };
    let slot = l.insert(b, moved, now);
    black_box((fits, l.root(a), l.root(b)));
    (slot, g)
}

/// Prototype: the ghost in `slot` of `b` goes back into `a` as `g`.
#[inline(always)]
fn lean_move_up(l: &mut Lean, a: usize, b: usize, slot: u32, g: Line, now: f64) {
    let (ta, ba) = l.root(a);
    let fits = ta.ext.max(g.u) - ba.ext.min(g.u);
    l.remove(b, slot, now);
    l.insert(a, g, now);
    black_box((fits, l.root(a), l.root(b)));
}

#[inline(never)]
fn pass_lean_paths(l: &mut Lean, trains: &[usize], now: f64) {
    for &r in trains {
        let k = l.root(r).0.slot() as usize / bucket::LANES;
        l.replay(r, k, now);
    }
    black_box(&l.top);
}

#[inline(never)]
fn pass_today_paths(t: &mut Today, trains: &[usize], now: f64) {
    for &r in trains {
        black_box(t.path(r, now));
    }
}

#[inline(always)]
fn lean_moves(l: &mut Lean, pairs: &[(usize, usize)], kmin: &[i64], now: f64) {
    for &(a, b) in pairs {
        let (slot, g) = lean_move_down(l, a, b, kmin[b], now);
        lean_move_up(l, a, b, slot, g, now);
    }
}

#[inline(never)]
fn pass_lean_moves(l: &mut Lean, pairs: &[(usize, usize)], kmin: &[i64], now: f64) {
    assert_eq!(l.division, Division::Shared);
    lean_moves(l, pairs, kmin, now);
}

#[inline(never)]
fn pass_lean_moves_two_sided(l: &mut Lean, pairs: &[(usize, usize)], kmin: &[i64], now: f64) {
    assert_eq!(l.division, Division::TwoSided);
    lean_moves(l, pairs, kmin, now);
}

#[inline(never)]
fn pass_today_moves(t: &mut Today, pairs: &[(usize, usize)], now: f64) {
    for &(a, b) in pairs {
        let (slot, g) = t.move_down(a, b, now);
        t.move_up(a, b, slot, g, now);
    }
}

#[inline(always)]
fn scans(l: &Lean, now: f64, division: Division) {
    for ix in &l.trains {
        for b in &l.buckets[ix.b0..ix.b0 + ix.nb] {
            black_box(scan(b, now, division));
        }
    }
}

#[inline(never)]
fn pass_scans(l: &Lean, now: f64) {
    scans(l, now, Division::Shared);
}

#[inline(never)]
fn pass_scans_two_sided(l: &Lean, now: f64) {
    scans(l, now, Division::TwoSided);
}

/// One timed operation: the operations one pass does, and the pass.
struct Op<'a> {
    count: usize,
    pass: Box<dyn FnMut() + 'a>,
}

/// Times `ops` interleaved (the order alternating between repeats), `inner` passes per
/// measurement; returns nanoseconds per operation, `[repeat][op]`.
fn time(ops: &mut [Op<'_>], a: &Args) -> Vec<Vec<f64>> {
    let (repeats, inner) = (a.repeats, a.inner);
    let cpu = || if a.count { 0.0 } else { cpu() };
    let mut out = vec![vec![0.0; ops.len()]; repeats];
    for (rep, row) in out.iter_mut().enumerate() {
        let n = ops.len();
        for j in 0..n {
            let i = if rep % 2 == 0 { j } else { n - 1 - j };
            let op = &mut ops[i];
            let start = cpu();
            for _ in 0..inner {
                (op.pass)();
            }
            row[i] = (cpu() - start) / (inner * op.count.max(1)) as f64 * 1e9;
        }
    }
    out
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n == 0 {
        f64::NAN
    } else if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

fn describe(s: &Setup) {
    let sizes: Vec<usize> = s.members.iter().map(Vec::len).collect();
    let n: usize = sizes.iter().sum();
    let weighted = sizes.iter().map(|&m| m * m).sum::<usize>() as f64 / n as f64;
    let levels = |f: &dyn Fn(usize) -> u32| {
        s.treed.iter().map(|&r| f64::from(f(r))).sum::<f64>() / s.treed.len().max(1) as f64
    };
    println!(
        "t = {}: {} trains (size-weighted mean {:.0}, largest {}), {} of more than 16 ghosts, {} boundaries",
        s.now,
        sizes.len(),
        weighted,
        sizes.iter().max().unwrap_or(&0),
        s.treed.len(),
        s.pairs.len()
    );
    println!(
        "  levels per path (trains of more than 16): today {:.2}, prototype {:.2}; bytes today {} prototype {}",
        levels(&|r| s.today.levels(r)),
        levels(&|r| s.lean.levels(r)),
        s.today.bytes(),
        s.lean.bytes()
    );
}

fn main() {
    let a = args();
    let states = sample::states(&a.at, a.delta);
    println!(
        "lean node and bucket against today's envelope: delta {}, {} repeats of {} passes, thread CPU time",
        a.delta, a.repeats, a.inner
    );
    if !a.count {
        let [add, lat, packed] = calib::calibrate(&cpu, a.repeats.max(3));
        let cycles = |ns: f64| ns * 3.0 / add;
        println!(
            "host: dependent f64 add {add:.3} ns ({:.2} GHz at 3 cycles); f64 division {lat:.2} ns chained ({:.1} cycles), {packed:.2} ns each when independent, two to an instruction ({:.1})",
            3.0 / add,
            cycles(lat),
            cycles(packed)
        );
    }
    for state in &states {
        let mut s = setup(state, a.delta);
        describe(&s);
        let failures = verify(&mut s);
        println!(
            "  checked against the oracle: every train, every boundary move, {failures} certificate failures followed"
        );
        report(&mut s, &a);
    }
}

/// The three groups of operations timed: paths, moves, scans (`[repeat][op]`, ns).
struct Timings {
    paths: Vec<Vec<f64>>,
    moves: Vec<Vec<f64>>,
    scans: Vec<Vec<f64>>,
}

fn measure(s: &mut Setup, a: &Args, buckets: usize) -> Timings {
    let now = s.now;
    let (treed, pairs, kmin) = (&s.treed, &s.pairs, &s.kmin);
    let (today, lean, lean2) = (&mut s.today, &mut s.lean, &mut s.lean2);
    let paths = {
        let mut ops = [
            Op {
                count: treed.len(),
                pass: Box::new(|| pass_today_paths(today, treed, now)),
            },
            Op {
                count: treed.len(),
                pass: Box::new(|| pass_lean_paths(lean, treed, now)),
            },
        ];
        time(&mut ops, a)
    };
    let moves = {
        let mut ops = [
            Op {
                count: 2 * pairs.len(),
                pass: Box::new(|| pass_today_moves(today, pairs, now)),
            },
            Op {
                count: 2 * pairs.len(),
                pass: Box::new(|| pass_lean_moves(lean, pairs, kmin, now)),
            },
            Op {
                count: 2 * pairs.len(),
                pass: Box::new(|| pass_lean_moves_two_sided(lean2, pairs, kmin, now)),
            },
        ];
        time(&mut ops, a)
    };
    let l = &*lean;
    let mut ops = [
        Op {
            count: buckets,
            pass: Box::new(|| pass_scans_two_sided(l, now)),
        },
        Op {
            count: buckets,
            pass: Box::new(|| pass_scans(l, now)),
        },
    ];
    let scans = time(&mut ops, a);
    Timings {
        paths,
        moves,
        scans,
    }
}

fn report(s: &mut Setup, a: &Args) {
    let today_levels: u32 = s.treed.iter().map(|&r| s.today.levels(r)).sum();
    let lean_levels: u32 = s.treed.iter().map(|&r| s.lean.levels(r)).sum();
    let buckets: usize = s.lean.trains.iter().map(|ix| ix.nb).sum();
    let t = measure(s, a, buckets);
    println!(
        "  {:<36} {:>9} {:>9} {:>11} {:>13}",
        "operation (median ns)", "each", "per pass", "baseline/it", "per level"
    );
    let nt = s.treed.len();
    let per_level = |t: &[Vec<f64>], i: usize, levels: u32| {
        median(
            t.iter()
                .map(|row| row[i] * nt as f64 / f64::from(levels))
                .collect(),
        )
    };
    let line = |name: &str, t: &[Vec<f64>], i: usize, n: usize, level: Option<f64>| {
        let r = if i == 0 {
            "baseline".to_string()
        } else {
            format!("{:.2}", ratio(t, 0, i))
        };
        let level = level.map_or(String::new(), |l| format!("{l:.2}"));
        println!(
            "  {name:<36} {:>9.1} {n:>9} {r:>11} {level:>13}",
            median(col(t, i))
        );
    };
    let (p, m, sc) = (&t.paths, &t.moves, &t.scans);
    line("path, today", p, 0, nt, Some(per_level(p, 0, today_levels)));
    let lean_level = Some(per_level(p, 1, lean_levels));
    line("path, prototype (top and bottom)", p, 1, nt, lean_level);
    let np = 2 * s.pairs.len();
    line("move across, today", m, 0, np, None);
    line("move across, prototype", m, 1, np, None);
    line("move across, prototype (two-sided)", m, 2, np, None);
    line("bucket scan, two-sided division", sc, 0, buckets, None);
    line("bucket scan, shared division", sc, 1, buckets, None);
    println!(
        "  buckets split during the passes: {} and {}",
        s.lean.splits, s.lean2.splits
    );
}

fn col(t: &[Vec<f64>], i: usize) -> Vec<f64> {
    t.iter().map(|row| row[i]).collect()
}

fn ratio(t: &[Vec<f64>], base: usize, i: usize) -> f64 {
    median(t.iter().map(|row| row[base] / row[i]).collect())
}

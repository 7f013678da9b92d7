//! What the host's floating-point units cost, measured beside the operations: the time
//! of a dependent addition (3 cycles on the x86-64 cores these benches run on, so it
//! gives the clock), and a division's latency (a dependent chain) and throughput (eight
//! independent chains, which the compiler packs two to an instruction). A tournament node computes two quotients (the loser's overtaking
//! time and the losing subtree's bound), so the divider bounds a node from below.

use std::hint::black_box;

const N: usize = 1 << 20;

#[inline(never)]
fn adds(c: f64) -> f64 {
    let mut x = 1.0;
    for _ in 0..N {
        x += c;
    }
    x
}

#[inline(never)]
fn chained_divisions(a: f64) -> f64 {
    let mut x = 1.5;
    for _ in 0..N {
        x = a / x;
    }
    x
}

#[inline(never)]
fn independent_divisions(a: f64) -> f64 {
    let mut x = [1.5, 1.25, 1.75, 1.125, 1.375, 1.625, 1.875, 1.0625];
    for _ in 0..N / 8 {
        for v in &mut x {
            *v = a / *v;
        }
    }
    x.iter().sum()
}

/// Nanoseconds per dependent addition, per chained division and per division when eight
/// are independent (the compiler packs them two to an instruction): medians of
/// `repeats`.
pub fn calibrate(cpu: &dyn Fn() -> f64, repeats: usize) -> [f64; 3] {
    let time = |f: fn(f64) -> f64, a: f64| {
        let mut t: Vec<f64> = (0..repeats)
            .map(|_| {
                let s = cpu();
                black_box(f(black_box(a)));
                (cpu() - s) / N as f64 * 1e9
            })
            .collect();
        t.sort_by(f64::total_cmp);
        t[t.len() / 2]
    };
    [
        time(adds, 1e-300),
        time(chained_divisions, 2.25),
        time(independent_divisions, 2.25),
    ]
}

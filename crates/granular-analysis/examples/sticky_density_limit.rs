//! How fast does the sticky gas's aggregate density `n(t) t^{2/3}` approach its limit,
//! and which limit: `∫ f = 1.3283` (this crate) or SPEC's 1.3236?
//!
//! The open-line sticky gas with lattice initial positions `q_i = i` and standard normal
//! velocities is, at time `t`, the lower convex hull of `(k, k(k-1)/2 + t B_k)`,
//! `B_k = Σ_{i<k} v_i` (E, Rykov & Sinai): Brownian motion plus a parabola sampled on a
//! grid of spacing `t^{-2/3}` in the scaling variable. So one long chain per time gives
//! `n(t) t^{2/3}` with small statistical errors, streaming (a monotone-chain hull whose
//! stack holds only the current vertices), and a fit in powers of `t^{-1/3}`
//! extrapolates to `t = ∞`.
//!
//! ```text
//! cargo run --release -p granular-analysis --example sticky_density_limit
//! ```
//!
//! Measured (2e6 aggregates per time, t = 10 .. 31623, about a minute): `n t^{2/3}` =
//! 1.0574, 1.1409, 1.2027, 1.2403, 1.2706, 1.2879, 1.3004, 1.3098 (± 0.0007); fits give
//! `n_inf = 1.3278 ± 0.0010` (t >= 100) and `1.3261 ± 0.0014` (t >= 300), with
//! `a ≈ -0.55`: consistent with `∫ f = 1.3283`; the extrapolation is too model
//! dependent to rule out SPEC's 1.3236 outright.
//!
//! Random numbers: xoshiro256++ seeded by SplitMix64, normals by the Marsaglia polar
//! method (a self-contained generator; this is a check, not a production run).

use granular_analysis::theory::sticky_aggregate_density;

struct Xoshiro([u64; 4]);

impl Xoshiro {
    fn new(mut seed: u64) -> Self {
        let mut s = [0u64; 4];
        for v in &mut s {
            seed = seed.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = seed;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            *v = z ^ (z >> 31);
        }
        Xoshiro(s)
    }

    fn next(&mut self) -> u64 {
        let s = &mut self.0;
        let out = (s[0].wrapping_add(s[3])).rotate_left(23).wrapping_add(s[0]);
        let t = s[1] << 17;
        s[2] ^= s[0];
        s[3] ^= s[1];
        s[1] ^= s[2];
        s[0] ^= s[3];
        s[2] ^= t;
        s[3] = s[3].rotate_left(45);
        out
    }

    fn uniform(&mut self) -> f64 {
        (self.next() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Two independent standard normals.
    fn normals(&mut self) -> (f64, f64) {
        loop {
            let x = 2.0 * self.uniform() - 1.0;
            let y = 2.0 * self.uniform() - 1.0;
            let r = x * x + y * y;
            if r > 0.0 && r < 1.0 {
                let f = (-2.0 * r.ln() / r).sqrt();
                return (x * f, y * f);
            }
        }
    }
}

/// Number of hull faces (aggregates) of a chain of `k_total` particles at time `t`,
/// counted in `blocks` equal blocks of particle labels (by each face's first label).
fn faces(t: f64, k_total: u64, blocks: usize, seed: u64) -> Vec<u64> {
    let mut rng = Xoshiro::new(seed);
    // Stack of hull vertices (k, t B_k). Turn test without the large k^2 terms:
    // b is dropped between a < b < c when
    // (tB_b - tB_a)/(b - a) - (tB_c - tB_b)/(c - b) >= (c - a)/2.
    let mut stack: Vec<(u64, f64)> = Vec::with_capacity(1 << 16);
    let mut counts = vec![0u64; blocks];
    let block = k_total.div_ceil(blocks as u64);
    let mut pending = (0.0, false);
    let mut b = 0.0f64;
    // Vertices that can no longer be removed are counted and dropped from the stack's
    // bottom lazily: a vertex is final once a later vertex lies more than the longest
    // face seen so far behind the top (faces are O(t^{2/3}) long; keep a wide margin).
    let margin = (60.0 * t.powf(2.0 / 3.0)) as u64 + 1000;
    let mut base = 0usize;
    for k in 0..=k_total {
        let c = (k, t * b);
        while stack.len() >= base + 2 {
            let (ka, ba) = stack[stack.len() - 2];
            let (kb, bb) = stack[stack.len() - 1];
            let left = (bb - ba) / (kb - ka) as f64;
            let right = (c.1 - bb) / (c.0 - kb) as f64;
            if left - right >= 0.5 * (c.0 - ka) as f64 {
                stack.pop();
            } else {
                break;
            }
        }
        stack.push(c);
        // Count faces whose right vertex is final.
        while stack.len() >= base + 3 && stack[base + 1].0 + margin < k {
            counts[((stack[base].0 / block) as usize).min(blocks - 1)] += 1;
            base += 1;
        }
        if base > (1 << 15) {
            stack.drain(..base);
            base = 0;
        }
        if k < k_total {
            let v = if pending.1 {
                pending.1 = false;
                pending.0
            } else {
                let (x, y) = rng.normals();
                pending = (y, true);
                x
            };
            b += v;
        }
    }
    for w in stack[base..].windows(2) {
        counts[((w[0].0 / block) as usize).min(blocks - 1)] += 1;
    }
    counts
}

fn main() {
    let faces_wanted = 2.0e6;
    let blocks = 40;
    let mut rows = Vec::new();
    println!(
        "     t     particles    n t^2/3            (block errors; first and last block dropped)"
    );
    for (i, &t) in [
        10.0f64, 30.0, 100.0, 300.0, 1000.0, 3000.0, 10_000.0, 31_623.0,
    ]
    .iter()
    .enumerate()
    {
        let s = t.powf(2.0 / 3.0);
        let k_total = (faces_wanted * s / 1.3) as u64;
        let counts = faces(t, k_total, blocks, 1000 + i as u64);
        let per = k_total as f64 / blocks as f64;
        let inner: Vec<f64> = counts[1..blocks - 1]
            .iter()
            .map(|&c| c as f64 / per * s)
            .collect();
        let m = inner.iter().sum::<f64>() / inner.len() as f64;
        let var = inner.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (inner.len() - 1) as f64;
        let err = (var / inner.len() as f64).sqrt();
        println!("{t:8} {k_total:12}    {m:.5} ± {err:.5}");
        rows.push((t, m, err));
    }
    // Weighted least squares: n t^{2/3} = n_inf + a x + b x^2, x = t^{-1/3}.
    for t_min in [100.0, 300.0] {
        let fit: Vec<_> = rows.iter().filter(|r| r.0 >= t_min).collect();
        let mut ata = [[0.0f64; 3]; 3];
        let mut atb = [0.0f64; 3];
        for &&(t, y, e) in &fit {
            let x = t.powf(-1.0 / 3.0);
            let row = [1.0, x, x * x];
            let w = 1.0 / (e * e);
            for i in 0..3 {
                atb[i] += w * row[i] * y;
                for j in 0..3 {
                    ata[i][j] += w * row[i] * row[j];
                }
            }
        }
        let inv = invert3(ata);
        let coef: Vec<f64> = (0..3)
            .map(|i| (0..3).map(|j| inv[i][j] * atb[j]).sum())
            .collect();
        println!(
            "fit (t >= {t_min}): n_inf = {:.4} ± {:.4}, a = {:.3}, b = {:.3}",
            coef[0],
            inv[0][0].sqrt(),
            coef[1],
            coef[2]
        );
    }
    println!(
        "exact ∫ f = {:.5}; SPEC quotes 1.3236",
        sticky_aggregate_density()
    );
}

/// Inverse of a 3x3 matrix by cofactors.
#[allow(clippy::needless_range_loop)] // index arithmetic on both i and j
fn invert3(m: [[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
        - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
        + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
    let mut r = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            let (a, b) = ((j + 1) % 3, (j + 2) % 3);
            let (c, d) = ((i + 1) % 3, (i + 2) % 3);
            r[i][j] = (m[a][c] * m[b][d] - m[a][d] * m[b][c]) / det;
        }
    }
    r
}

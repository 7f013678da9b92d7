//! Statistical check of the sticky engine against the exact late-time theory
//! (SPEC §5; `granular_analysis::theory`). Slow-ish (about ten seconds in release), so
//! ignored by default:
//!
//! ```text
//! cargo test --release -p granular-analysis --test sticky_statistics -- --ignored --nocapture
//! ```
//!
//! `N = 10^5` particles at `rho = 1`, zero total momentum, 32 realizations, times
//! `t = 10 .. 1000`. Printed: `E t^{2/3}`, `n t^{2/3}`, `<M> / t^{2/3}` with standard
//! errors over realizations, and the scaled mass histogram `t^{4/3} N(M, t)` against the
//! bin average of `f(z)` at `t = 1000`, and per mass bin `<u^2> t^{2/3}` against
//! `sticky_mean_square_velocity`.

use granular_analysis::theory::{
    sticky_aggregate_density, sticky_energy, sticky_mass_scaling, sticky_mean_mass,
    sticky_mean_square_velocity,
};
use granular_core::engine::{
    Engine,
    sticky::{StickyEngine, hull},
};
use granular_core::init::InitialState;

const N: usize = 100_000;
const REALIZATIONS: u64 = 32;
const SEED: u64 = 2024;
const TIMES: [f64; 5] = [10.0, 30.0, 100.0, 300.0, 1000.0];
/// Bin edges in `z = M / t^{2/3}` for the histogram at the last time.
const EDGES: [f64; 11] = [0.05, 0.15, 0.3, 0.5, 0.75, 1.0, 1.5, 2.0, 2.5, 3.0, 4.0];

/// The bins of [`EDGES`] as integer mass ranges `lo..hi` at `t^{2/3} = s`.
fn mass_bins(s: f64) -> Vec<(u32, u32)> {
    EDGES
        .windows(2)
        .map(|w| ((w[0] * s).round() as u32, (w[1] * s).round() as u32))
        .collect()
}

/// Mean and standard error of a sample.
fn mean_err(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let m = x.iter().sum::<f64>() / n;
    let v = x.iter().map(|a| (a - m) * (a - m)).sum::<f64>() / (n - 1.0);
    (m, (v / n).sqrt())
}

/// Average of `f` over `[a, b]` (8-point Gauss–Legendre), and the `f`-weighted average
/// of `<u^2 | z> t^{2/3}` over the same interval.
fn bin_average(a: f64, b: f64) -> (f64, f64) {
    const X: [f64; 4] = [
        0.183_434_642_495_649_8,
        0.525_532_409_916_329,
        0.796_666_477_413_626_7,
        0.960_289_856_497_536_3,
    ];
    const W: [f64; 4] = [
        0.362_683_783_378_362,
        0.313_706_645_877_887_3,
        0.222_381_034_453_374_5,
        0.101_228_536_290_376_3,
    ];
    let (mid, half) = (0.5 * (a + b), 0.5 * (b - a));
    let (mut s, mut su) = (0.0, 0.0);
    for (x, w) in X.iter().zip(W) {
        for z in [mid - half * x, mid + half * x] {
            let f = sticky_mass_scaling(z);
            s += w * f;
            su += w * f * sticky_mean_square_velocity(z);
        }
    }
    (0.5 * s, su / s)
}

#[test]
#[ignore = "statistical check, about ten seconds in release mode"]
fn sticky_engine_reproduces_the_exact_scaling_laws() {
    let init = InitialState {
        n: N,
        density: 1.0,
        zero_momentum: true,
    };
    let k = TIMES.len();
    let (mut energy, mut density, mut mean_mass) =
        (vec![vec![]; k], vec![vec![]; k], vec![vec![]; k]);
    let mut hist = vec![vec![0.0; EDGES.len() - 1]; REALIZATIONS as usize];
    // Per bin, pooled over realizations: Σ u^2 t^{2/3}, Σ u^4 t^{4/3}, count.
    let mut velocity = vec![(0.0, 0.0, 0u64); EDGES.len() - 1];
    for r in 0..REALIZATIONS {
        let ring = init.sample(SEED, r).expect("valid initial state");
        let mut engine = StickyEngine::new(ring.clone());
        for (j, &t) in TIMES.iter().enumerate() {
            engine
                .advance(t)
                .expect("the sticky engine cannot fail forwards");
            let s = t.powf(2.0 / 3.0);
            let masses = engine.masses();
            energy[j].push(engine.energy() * s);
            density[j].push(masses.len() as f64 / N as f64 * s);
            mean_mass[j].push(N as f64 / masses.len() as f64 / s);
            if j + 1 == k {
                // The big system also agrees with the exact hull oracle.
                let oracle = hull::ring(&ring, t).expect("valid time");
                let o: Vec<u32> = oracle.iter().map(|a| a.mass).collect();
                assert_eq!(o, masses, "engine and hull differ at N = {N}, t = {t}");
                let bins = mass_bins(s);
                for a in engine.aggregates() {
                    if let Some(b) = bins
                        .iter()
                        .position(|&(lo, hi)| lo <= a.mass && a.mass < hi)
                    {
                        let v = a.u * a.u * s;
                        velocity[b].0 += v;
                        velocity[b].1 += v * v;
                        velocity[b].2 += 1;
                    }
                }
                for &m in &masses {
                    if let Some(b) = bins.iter().position(|&(lo, hi)| lo <= m && m < hi) {
                        // t^{4/3} N(M, t) = t^{4/3} count / (N dM), dM = hi - lo.
                        let dm = f64::from(bins[b].1 - bins[b].0);
                        hist[r as usize][b] += s * s / (N as f64 * dm);
                    }
                }
            }
        }
    }

    let (e_exact, n_exact, m_exact) = (
        sticky_energy(),
        sticky_aggregate_density(),
        sticky_mean_mass(),
    );
    eprintln!("exact: E t^2/3 -> {e_exact:.5}, n t^2/3 -> {n_exact:.5}, <M>/t^2/3 -> {m_exact:.5}");
    eprintln!("     t   E t^2/3            n t^2/3            <M>/t^2/3");
    for (j, &t) in TIMES.iter().enumerate() {
        let (e, de) = mean_err(&energy[j]);
        let (n, dn) = mean_err(&density[j]);
        let (m, dm) = mean_err(&mean_mass[j]);
        eprintln!("{t:6}   {e:.5} ± {de:.5}  {n:.5} ± {dn:.5}  {m:.5} ± {dm:.5}");
        // SPEC §5: E t^{2/3} ≈ 0.222 from t ≈ 10 on. Allow 1.5% for the remaining
        // finite-time correction plus 4 standard errors.
        assert!(
            (e - e_exact).abs() < 0.015 * e_exact + 4.0 * de,
            "E t^2/3 = {e} ± {de} at t = {t}, exact limit {e_exact}"
        );
        // n t^{2/3} approaches its limit slowly from below, roughly as
        // n_inf - 0.55 t^{-1/3} (SPEC §5): check it within 0.15 t^{-1/3} of that.
        let expected = n_exact - 0.55 * t.powf(-1.0 / 3.0);
        assert!(
            (n - expected).abs() < 0.15 * t.powf(-1.0 / 3.0) + 4.0 * dn,
            "n t^2/3 = {n} ± {dn} at t = {t}, expected about {expected}"
        );
    }
    let t = TIMES[k - 1];
    eprintln!("mass distribution at t = {t}: t^4/3 N(M,t) vs bin average of f(z)");
    eprintln!(
        "   z bin          measured             exact     ratio    <u^2> t^2/3 measured, exact"
    );
    let s = t.powf(2.0 / 3.0);
    for (b, &(lo, hi)) in mass_bins(s).iter().enumerate() {
        let column: Vec<f64> = hist.iter().map(|h| h[b]).collect();
        let (f, df) = mean_err(&column);
        // Mass M stands for the continuum interval [M - 1/2, M + 1/2).
        let (exact, u2_exact) = bin_average((f64::from(lo) - 0.5) / s, (f64::from(hi) - 0.5) / s);
        let (sum, sum2, count) = velocity[b];
        let c = count as f64;
        let u2 = sum / c;
        let du2 = ((sum2 / c - u2 * u2) / (c - 1.0)).sqrt();
        eprintln!(
            "[{:4.2}, {:4.2})   {f:.5} ± {df:.5}   {exact:.5}   {:.3}    {u2:.4} ± {du2:.4}, {u2_exact:.4}",
            EDGES[b],
            EDGES[b + 1],
            f / exact
        );
        // Away from the smallest masses (where discreteness and the slow t^{-1/3}
        // correction show), the histogram follows f(z) within 6% plus 4 standard errors.
        if EDGES[b] >= 0.3 && EDGES[b + 1] <= 3.0 {
            assert!(
                (f - exact).abs() < 0.06 * exact + 4.0 * df,
                "bin [{}, {}): {f} ± {df} vs exact {exact}",
                EDGES[b],
                EDGES[b + 1]
            );
            // <u^2 | M> t^{2/3}: within 6% plus 4 standard errors (aggregates pooled).
            assert!(
                (u2 - u2_exact).abs() < 0.06 * u2_exact + 4.0 * du2,
                "bin [{}, {}): <u^2> t^2/3 = {u2} ± {du2} vs exact {u2_exact}",
                EDGES[b],
                EDGES[b + 1]
            );
        }
    }
}

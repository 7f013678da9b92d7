//! The largest of `n` aggregates of the sticky gas: extreme-value statistics of the
//! exact mass distribution, for the finite-`N`, finite-`t` expectation of `M_max`.
//!
//! At time `t` the sticky gas of `N` particles holds about `n = N rho t^{-2/3}`
//! aggregates (`rho = ∫ f`, [`super::sticky_aggregate_density`]) whose scaled masses
//! `z = M / t^{2/3}` are distributed as `p(z) = f(z) / rho` ([`super::sticky_mass_scaling`]).
//! Treating them as `n` independent draws, the expected largest is
//!
//! ```text
//! E[M_max] = t^{2/3} ∫_0^∞ (1 - F(z)^n) dz,    F(z) = ∫_0^z p,
//! ```
//!
//! which grows more slowly than `t^{2/3}` because `n` falls with `t`: the largest of
//! `n` lies where about one draw in `n` lies beyond, and the tail of `f` (`e^{-z^3/24}`
//! times slower factors) moves that point slowly. The independence
//! of the draws is an approximation (the masses of one ring add up to `N`, and
//! neighbours are correlated); it is the leading finite-`N`, finite-`t` correction of
//! the mean largest aggregate, not an exact result.
//!
//! Numerics: `F` by the trapezoidal rule on a uniform grid in `u = sqrt(z)` (where the
//! integrand `2u f(u^2)` is smooth, `-> sqrt(2/pi)` at `u = 0`) over `z <= 3.6^2`
//! (beyond, `f < e^{-90}`), normalised to `F = 1` at the top; the same grid for the
//! expectation. Relative accuracy about `1e-5`.
//!
//! ```
//! use granular_analysis::theory::{sticky_expected_largest, sticky_mean_mass};
//! // the largest of one draw is a draw: its mean is the mean mass
//! assert!((sticky_expected_largest(1.0) / sticky_mean_mass() - 1.0).abs() < 1e-4);
//! assert!(sticky_expected_largest(100.0) > sticky_expected_largest(10.0));
//! ```

use std::sync::OnceLock;

/// Grid spacing in `u = sqrt(z)`.
const H: f64 = 0.005;
/// Top of the grid in `u` (`z = 12.96`).
const TOP: f64 = 3.6;

/// `(u, F(u^2))` on the grid.
fn cdf() -> &'static [(f64, f64)] {
    static CDF: OnceLock<Vec<(f64, f64)>> = OnceLock::new();
    CDF.get_or_init(|| {
        let n = (TOP / H).round() as usize;
        // dz f(z) = 2u f(u^2) du; at u = 0 the limit sqrt(2/pi) of f ~ (2 pi z)^{-1/2}
        let g = |u: f64| {
            if u == 0.0 {
                (2.0 / std::f64::consts::PI).sqrt()
            } else {
                2.0 * u * super::sticky_mass_scaling(u * u)
            }
        };
        let values: Vec<f64> = (0..=n).map(|i| g(i as f64 * H)).collect();
        let mut acc = 0.0;
        let mut out = Vec::with_capacity(n + 1);
        out.push((0.0, 0.0));
        for i in 1..=n {
            acc += 0.5 * H * (values[i - 1] + values[i]);
            out.push((i as f64 * H, acc));
        }
        let total = acc;
        out.iter_mut().for_each(|p| p.1 /= total);
        out
    })
}

/// The expected largest of `n >= 1` independent scaled masses `z = M / t^{2/3}` of the
/// sticky gas, `∫_0^∞ (1 - F(z)^n) dz` (module docs); `E[M_max] = t^{2/3}` times this.
/// `n` need not be an integer. Returns NaN unless `n >= 1` is finite.
#[must_use]
pub fn sticky_expected_largest(n: f64) -> f64 {
    if !(n >= 1.0 && n.is_finite()) {
        return f64::NAN;
    }
    let grid = cdf();
    // ∫ (1 - F^n) dz = ∫ (1 - F(u^2)^n) 2u du
    let h = |p: &(f64, f64)| (1.0 - p.1.powf(n)) * 2.0 * p.0;
    grid.windows(2)
        .map(|w| 0.5 * (w[1].0 - w[0].0) * (h(&w[0]) + h(&w[1])))
        .sum()
}

/// The expected largest aggregate of a sticky gas of `particles` particles at time
/// `t`: `t^{2/3}` times [`sticky_expected_largest`] of `n = particles rho t^{-2/3}`
/// (at least one). Returns NaN for non-positive or non-finite arguments.
#[must_use]
pub fn sticky_expected_largest_mass(particles: f64, t: f64) -> f64 {
    if !(particles > 0.0 && t > 0.0 && particles.is_finite() && t.is_finite()) {
        return f64::NAN;
    }
    let s = t.powf(2.0 / 3.0);
    let n = (particles * super::sticky_aggregate_density() / s).max(1.0);
    s * sticky_expected_largest(n)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn the_expected_largest_matches_a_direct_sample_of_largest_draws() {
        // Draw z from f(z)/rho by rejection in u = sqrt(z) (density 2u f(u^2) / rho,
        // bounded, tabulated at 1e-3 and interpolated linearly; no CDF involved), take
        // the largest of n draws 4000 times, and compare the sample mean with the
        // quadrature within four standard errors. Seeded: the sample is the same on
        // every run.
        let rho = crate::theory::sticky_aggregate_density();
        let step = 1e-3;
        let table: Vec<f64> = (0..=3600)
            .map(|i| {
                let u = f64::from(i) * step;
                if i == 0 {
                    (2.0 / std::f64::consts::PI).sqrt() / rho
                } else {
                    2.0 * u * crate::theory::sticky_mass_scaling(u * u) / rho
                }
            })
            .collect();
        let bound = 1.05 * table.iter().copied().fold(0.0, f64::max);
        let density = |u: f64| {
            let x = u / step;
            let i = (x.floor() as usize).min(table.len() - 2);
            let w = x - i as f64;
            table[i] * (1.0 - w) + table[i + 1] * w
        };
        let mut rng = ChaCha8Rng::seed_from_u64(20_261_225);
        let mut draw = || loop {
            let u = rng.random::<f64>() * TOP;
            if rng.random::<f64>() * bound < density(u) {
                return u * u;
            }
        };
        for n in [3u32, 50] {
            let k = 4000;
            let maxima: Vec<f64> = (0..k)
                .map(|_| (0..n).map(|_| draw()).fold(0.0, f64::max))
                .collect();
            let mean = maxima.iter().sum::<f64>() / f64::from(k);
            let var = maxima.iter().map(|m| (m - mean).powi(2)).sum::<f64>() / f64::from(k - 1);
            let se = (var / f64::from(k)).sqrt();
            let expected = sticky_expected_largest(f64::from(n));
            assert!(
                (mean - expected).abs() < 4.0 * se,
                "n = {n}: sample {mean} ± {se}, quadrature {expected}"
            );
        }
    }

    #[test]
    fn one_draw_has_the_mean_mass_and_more_draws_a_larger_maximum() {
        let one = sticky_expected_largest(1.0);
        assert!(
            (one / crate::theory::sticky_mean_mass() - 1.0).abs() < 1e-4,
            "{one}"
        );
        // the largest of two: E[max] = 2 E[z] - E[min] > E[z]
        let mut last = one;
        for n in [2.0, 10.0, 100.0, 1e3, 1e4, 1e5] {
            let v = sticky_expected_largest(n);
            assert!(v > last, "n = {n}: {v} <= {last}");
            last = v;
        }
        assert!(sticky_expected_largest(0.5).is_nan());
    }

    #[test]
    fn the_largest_of_many_sits_where_one_draw_in_n_lies_beyond() {
        // In the Gumbel domain the expected largest of n lies where the tail mass is
        // about e^(-0.577)/n = 0.56/n; the tail here by direct quadrature of f (Simpson,
        // independent of the grid's CDF).
        let rho = crate::theory::sticky_aggregate_density();
        for n in [1e2, 1e4] {
            let z0 = sticky_expected_largest(n);
            let (top, k) = (14.0, 2000);
            let h = (top - z0) / f64::from(k);
            let tail: f64 = (0..=k)
                .map(|i| {
                    let w = if i == 0 || i == k {
                        1.0
                    } else if i % 2 == 1 {
                        4.0
                    } else {
                        2.0
                    };
                    w * crate::theory::sticky_mass_scaling(z0 + h * f64::from(i))
                })
                .sum::<f64>()
                * h
                / 3.0
                / rho;
            let r = n * tail;
            assert!((0.3..1.0).contains(&r), "n = {n}: n P(z > E[max]) = {r}");
        }
    }

    #[test]
    fn the_expected_largest_mass_grows_more_slowly_than_t_two_thirds() {
        let m = |t: f64| sticky_expected_largest_mass(20000.0, t);
        let slope = (m(32768.0) / m(16.0)).ln() / (32768.0f64 / 16.0).ln();
        assert!(slope < 2.0 / 3.0 && slope > 0.5, "effective slope {slope}");
    }
}

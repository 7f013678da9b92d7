//! Exact results for the sticky gas (ballistic aggregation), SPEC §5.
//!
//! Unit masses at density `rho = 1`, i.i.d. velocities of unit variance, aggregation on
//! contact. At late times (the continuum limit, Frachebourg, PRL 82, 1502 (1999);
//! Frachebourg, Martin & Piasecki (FMP), Physica A 279, 69 (2000)) the number of
//! aggregates of mass in `[M, M + dM]` per particle is
//!
//! ```text
//! N(M, t) dM = t^{-4/3} f(M / t^{2/3}) dM,
//! ```
//!
//! with the exact scaling function [`sticky_mass_scaling`]; the aggregate density
//! `n t^{2/3}`, the mean mass `<M> t^{-2/3}` and the energy per particle `E t^{2/3}` tend
//! to the constants [`sticky_aggregate_density`], [`sticky_mean_mass`] and
//! [`sticky_energy`].
//!
//! [`sticky_expected_largest`] and [`sticky_expected_largest_mass`] (module
//! `extremes`) give the expected largest of `n` independent aggregates of this
//! distribution: the finite-`N`, finite-`t` expectation of `M_max`.
//!
//! # The formula, and where it comes from
//!
//! FMP's eq. 105 (a contour integral of Airy functions) was not available to this
//! code's author in text; what follows was derived independently along the same route
//! (the Brownian representation of FMP and of Frachebourg & Martin's white-noise Burgers
//! problem), and it reproduces every value SPEC §5 quotes from FMP:
//! `f(0.1) = 1.364`, `f(0.5) = 0.714`, `f(1) = 0.486`, `f(2) = 0.166`,
//! `f(3) = 0.0272`, `f(4) = 0.00176`, `f(z) ≈ (2 pi z)^{-1/2}` as `z -> 0`, and
//! `E t^{2/3} -> 0.2214` (see the tests).
//!
//! *Hull.* In the mass coordinate `a`, aggregates at time `t` are the faces of the lower
//! convex hull of `F(a) = a^2 / 2 + t B(a)` (E, Rykov & Sinai; `B` is the cumulative
//! momentum, a two-sided Brownian motion for i.i.d. unit-variance velocities), see
//! `granular_core::engine::sticky::hull`. With `a = t^{2/3} α`,
//! `F = t^{4/3} (α^2/2 + W(α))`: masses scale as `t^{2/3}`, and `f(z)` is the number
//! of faces of length `z` per unit length of the convex minorant of `W(α) + α^2/2`.
//!
//! *Contacts.* A face `[α_1, α_1 + z]` whose supporting line is the tangent of slope
//! `x` (the aggregate's position) splits the path into three independent pieces: the
//! half-lines beyond the two contacts and the bridge between them. Writing
//! `l_1 = x - α_1`, `l_2 = α_2 - x`, `z = l_1 + l_2`, each contact costs a factor `1/2`
//! (the flux of Brownian motion into a boundary), and the faces crossing a given
//! position per unit length come with the Jacobian `z` (the difference of two competing
//! minima changes at rate `z`), so
//!
//! ```text
//! f(z) = (z/4) κ(z) ∫ dl_1 g(l_1) g(z - l_1),
//! ```
//!
//! where `κ(z) = 2 Σ_k e^{-λ_k z}`, `λ_k = -a_k / 2^{1/3}` (`a_k` the zeros of `Ai`), is
//! the bridge: the boundary derivative of the transition density of Brownian motion
//! killed at 0 in the potential `V(y) = y` (Girsanov turns the parabola into that
//! potential; the eigenfunctions are `Ai(2^{1/3} y + a_k)`), and `g(l) e^{l^3/6}` is the
//! boundary derivative of the probability that Brownian motion stays above the parabola
//! `-l r - r^2/2` forever. The same Girsanov step gives `g` by its two-sided Laplace
//! transform, `∫ e^{-λ l} g(l) dl = 2^{2/3} / Ai(-2^{1/3} λ)` (the function of
//! Groeneboom's Chernoff density, which is `g(l) g(-l) / 2` here). With
//! `w = z / 2^{1/3}` the convolution becomes one inverse Laplace transform:
//!
//! ```text
//! f(z) = z S(w) J(w),    S(w) = Σ_{k>=1} e^{a_k w},
//! J(w) = (1 / 2 pi i) ∫_{c - i∞}^{c + i∞} e^{w ξ} / Ai(-ξ)^2 dξ,    c < -a_1 = 2.338...
//! ```
//!
//! Checks of the normalisation: `∫ z f(z) dz = 1` (the faces partition the line: mass
//! conservation), and `z S(w) -> (2 pi z)^{-1/2}` with `J(0) = 1` as `z -> 0`.
//!
//! *Energy.* The aggregate's velocity is `(l_1 - l_2)/2` (in units of `t^{-1/3}`), so
//! `E t^{2/3} -> ∫ e(z) dz` with
//!
//! ```text
//! e(z) = (2^{2/3} / 4) z^2 S(w) J_2(w),
//! J_2(w) = (1 / 2 pi i) ∫ e^{w ξ} [ξ / Ai(-ξ)^2 + Ai'(-ξ)^2 / Ai(-ξ)^4] dξ,
//! ```
//!
//! the inverse transform of `(G G'' - G'^2)/2`, `G(λ) = 2^{2/3}/Ai(-2^{1/3}λ)`. Then
//! `<u^2 | M = z t^{2/3}> t^{2/3} = 2 e(z) / (z f(z))` ([`sticky_mean_square_velocity`]).
//!
//! *Constants.* `n t^{2/3} -> ∫ f(z) dz` and `<M> t^{-2/3} -> 1 / ∫ f(z) dz` (because
//! `∫ z f = 1`). These are computed here by quadrature of the formulas above, not typed
//! in: they give `E t^{2/3} = 0.22138`, matching SPEC's 0.2214, but
//! `n t^{2/3} = 1.3283` and `<M> = 0.7529 t^{2/3}`, which differ from SPEC's 1.3236 and
//! 0.7555 by 0.35%. The `f(z)` that reproduces SPEC's whole table integrates to 1.3283
//! (and its first moment to 1 within 1e-12), so SPEC's pair of numbers does not belong
//! to that `f`; which one the paper printed could not be checked here. A continuum
//! extrapolation of simulated `n(t) t^{2/3}` (example `sticky_density_limit`) gives
//! 1.328 ± 0.001 or 1.326 ± 0.0014 depending on the fit range.
//!
//! # Numerics
//!
//! `Ai` in the complex plane and its zeros: `theory/airy.rs` (asymptotic expansion,
//! connection formula and stable Taylor integration of `Ai'' = z Ai`; a few 1e-12). `S(w)`:
//! 20000 zeros summed directly, the rest by the Euler–Maclaurin (midpoint) formula with
//! the asymptotic zeros, `Σ_{k>K} ≈ w^{-3/2} Γ(3/2, w T_K^{2/3}) / pi`. `J`, `J_2`: the
//! vertical line through the saddle point of `e^{wξ}/Ai(-ξ)^2` (`Ai'/Ai(-c) = -w/2`),
//! trapezoidal rule in `Im ξ` (exponentially accurate for this analytic, fast-decaying
//! integrand), in logarithmic form so that large `z` neither overflows nor underflows.
//! Constants: composite Gauss–Legendre in `u = sqrt(z)`. Relative accuracy of `f`
//! about 1e-10 for `1e-8 <= z <= 12` (tests against an independent mpmath evaluation).
//!
//! ```
//! use granular_analysis::theory::{sticky_mass_scaling, sticky_energy};
//! assert!((sticky_mass_scaling(1.0) - 0.486).abs() < 5e-4); // SPEC §5
//! assert!((sticky_energy() - 0.2214).abs() < 5e-5);
//! ```

mod airy;
mod complex;
mod extremes;

pub use extremes::{sticky_expected_largest, sticky_expected_largest_mass};

use complex::C;
use std::f64::consts::PI;
use std::sync::OnceLock;

/// `2^{1/3}`.
const CBRT2: f64 = 1.259_921_049_894_873_2;
/// Zeros of `Ai` summed one by one in `S(w)`.
const DIRECT_ZEROS: usize = 20_000;
/// First zero of `Ai'`, where `Ai'(-c)/Ai(-c) = 0`: the saddle point for `w = 0`.
const AIP_ZERO_1: f64 = -1.018_792_971_647_471;

fn zeros() -> &'static [f64] {
    static ZEROS: OnceLock<Vec<f64>> = OnceLock::new();
    ZEROS.get_or_init(|| (1..=DIRECT_ZEROS).map(airy::ai_zero).collect())
}

/// `Γ(3/2, x)`, the upper incomplete gamma function, for `x >= 0` (series below 2.5,
/// continued fraction above; Numerical Recipes §6.2).
fn upper_gamma_three_halves(x: f64) -> f64 {
    const A: f64 = 1.5;
    let gamma_a = 0.5 * PI.sqrt();
    if x <= 0.0 {
        return gamma_a;
    }
    let prefactor = (-x + A * x.ln()).exp();
    if x < 2.5 {
        let (mut ap, mut del) = (A, 1.0 / A);
        let mut sum = del;
        for _ in 0..500 {
            ap += 1.0;
            del *= x / ap;
            sum += del;
            if del.abs() < sum.abs() * 1e-17 {
                break;
            }
        }
        gamma_a - sum * prefactor
    } else {
        let tiny = 1e-300;
        let mut b = x + 1.0 - A;
        let mut c = 1.0 / tiny;
        let mut d = 1.0 / b;
        let mut h = d;
        for i in 1..500 {
            let an = -(i as f64) * (i as f64 - A);
            b += 2.0;
            d = an * d + b;
            if d.abs() < tiny {
                d = tiny;
            }
            c = b + an / c;
            if c.abs() < tiny {
                c = tiny;
            }
            d = 1.0 / d;
            let del = d * c;
            h *= del;
            if (del - 1.0).abs() < 1e-16 {
                break;
            }
        }
        prefactor * h
    }
}

/// `ln S(w)`, `S(w) = Σ_{k>=1} e^{a_k w}`, for `w > 0`.
fn ln_zero_sum(w: f64) -> f64 {
    let z = zeros();
    let a1 = z[0];
    // Terms relative to the first, e^{(a_k - a_1) w}, decrease with k.
    let mut s = 0.0;
    for &a in z {
        let term = ((a - a1) * w).exp();
        s += term;
        if term < 1e-18 * s {
            return a1 * w + s.ln();
        }
    }
    // Tail k > K by the midpoint Euler–Maclaurin formula with the leading asymptotic
    // zeros a_k ≈ -T_k^{2/3}, T_k = 3 pi (4k - 1) / 8 (dk = 2 dT / (3 pi)):
    // Σ_{k>K} h(k) = ∫_{K+1/2}^∞ h dk + h'(K + 1/2) / 24 + ..., h' = -w (ds/dk) h with
    // s = T^{2/3}, ds/dk = pi T^{-1/3}.
    let t0 = 3.0 * PI * (4.0 * (DIRECT_ZEROS as f64 + 0.5) - 1.0) / 8.0;
    let x = w * t0.powf(2.0 / 3.0);
    let integral = w.powf(-1.5) * upper_gamma_three_halves(x) / PI;
    let derivative = -w * PI * t0.powf(-1.0 / 3.0) * (-x).exp() / 24.0;
    let tail = (integral + derivative) * (-a1 * w).exp();
    a1 * w + (s + tail).ln()
}

/// The saddle point `c` of `e^{wξ} / Ai(-ξ)^2` on the real axis, `Ai'(-c)/Ai(-c) = -w/2`.
fn saddle(w: f64) -> f64 {
    let ratio = |x: f64| airy::airy_log(C::real(x)).1.re;
    let (mut lo, mut hi) = (AIP_ZERO_1, 2.0 + 0.25 * w * w);
    // ratio decreases from 0 at lo to about -sqrt(hi) < -w/2 at hi.
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if ratio(mid) > -0.5 * w {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    -0.5 * (lo + hi)
}

/// The two contour integrals at `w`: `J(w) = e^{s} i_1`, `J_2(w) = e^{s} i_2`.
#[derive(Debug, Clone, Copy)]
struct Contour {
    ln_scale: f64,
    i1: f64,
    i2: f64,
}

fn contour(w: f64) -> Contour {
    let c = saddle(w);
    // L(y) = w ξ - 2 ln Ai(-ξ), ξ = c + i y, and r = Ai'(-ξ)/Ai(-ξ).
    let at = |y: f64| {
        let xi = C::new(c, y);
        let (ln_ai, r) = airy::airy_log(-xi);
        (xi * w - ln_ai.scale(2.0), xi + r * r)
    };
    let (l0, k0) = at(0.0);
    let ln_scale = l0.re;
    // Trapezoidal rule on the whole line (the integrand is even in y up to conjugation).
    // Its error is below e^{-2 pi d / h}, d >= 1 the distance to the nearest pole of
    // 1/Ai(-ξ)^2 from the line less a margin: h = 0.08 gives e^{-78}.
    let h = 0.08;
    let (mut s1, mut s2) = (0.5, 0.5 * k0.re);
    let mut j = 1usize;
    loop {
        let y = j as f64 * h;
        let (l, k) = at(y);
        let e = C::new(l.re - ln_scale, l.im).exp();
        s1 += e.re;
        s2 += (e * k).re;
        if (e.abs() < 1e-22 && y > 2.0) || y > 200.0 {
            break;
        }
        j += 1;
    }
    Contour {
        ln_scale,
        i1: s1 * h / PI,
        i2: s2 * h / PI,
    }
}

/// `(f(z), e(z))` for `z > 0`.
fn scaling_pair(z: f64) -> (f64, f64) {
    let w = z / CBRT2;
    let c = contour(w);
    let common = (ln_zero_sum(w) + c.ln_scale).exp();
    let f = z * common * c.i1;
    let e = CBRT2 * CBRT2 / 4.0 * z * z * common * c.i2;
    (f, e)
}

/// The exact scaling function `f(z)` of the sticky gas's mass distribution,
/// `N(M, t) = t^{-4/3} f(M / t^{2/3})` (aggregates per particle per unit mass), for
/// unit-variance Gaussian velocities and `rho = 1`:
/// `f(z) = z S(z/2^{1/3}) J(z/2^{1/3})` (see the module docs).
///
/// `f(z) ≈ (2 pi z)^{-1/2}` as `z -> 0`, `∫ z f(z) dz = 1`, and `f` falls off like
/// `e^{-z^3/24}` at large `z`. Returns NaN unless `z > 0` is finite.
///
/// ```
/// use granular_analysis::theory::sticky_mass_scaling;
/// let f = sticky_mass_scaling;
/// assert!((f(2.0) - 0.166).abs() < 5e-4 && (f(4.0) - 0.00176).abs() < 5e-6); // SPEC §5
/// let z = 1e-6;
/// assert!((f(z) * (2.0 * std::f64::consts::PI * z).sqrt() - 1.0).abs() < 1e-5);
/// ```
#[must_use]
pub fn sticky_mass_scaling(z: f64) -> f64 {
    if !(z > 0.0 && z.is_finite()) {
        return f64::NAN;
    }
    scaling_pair(z).0
}

/// `N(M, t) = t^{-4/3} f(M / t^{2/3})`: the late-time number of aggregates per particle
/// per unit mass, at mass `m` and time `t > 0` (in the units of SPEC §1).
#[must_use]
pub fn sticky_mass_distribution(m: f64, t: f64) -> f64 {
    let s = t.powf(2.0 / 3.0);
    sticky_mass_scaling(m / s) / (s * s)
}

/// Mean square velocity of the aggregates of scaled mass `z = M / t^{2/3}`, in units of
/// `t^{-2/3}`: `<u^2 | z> t^{2/3} = 2 e(z) / (z f(z))` (module docs). Returns NaN unless
/// `z > 0` is finite.
#[must_use]
pub fn sticky_mean_square_velocity(z: f64) -> f64 {
    if !(z > 0.0 && z.is_finite()) {
        return f64::NAN;
    }
    let (f, e) = scaling_pair(z);
    2.0 * e / (z * f)
}

/// `(∫ f, ∫ z f, ∫ e)` by composite Gauss–Legendre quadrature in `u = sqrt(z)` over
/// `z <= 3.6^2` (beyond, `f < e^{-90}`).
fn moments() -> (f64, f64, f64) {
    static MOMENTS: OnceLock<(f64, f64, f64)> = OnceLock::new();
    *MOMENTS.get_or_init(|| {
        let (nodes, weights) = gauss_legendre(16);
        let (panels, top) = (6, 3.6);
        let width = top / panels as f64;
        let (mut n, mut mass, mut energy) = (0.0, 0.0, 0.0);
        for p in 0..panels {
            let mid = (p as f64 + 0.5) * width;
            for (x, wt) in nodes.iter().zip(&weights) {
                let u = mid + 0.5 * width * x;
                let jac = 0.5 * width * wt * 2.0 * u; // dz = 2u du
                let (f, e) = scaling_pair(u * u);
                n += jac * f;
                mass += jac * u * u * f;
                energy += jac * e;
            }
        }
        (n, mass, energy)
    })
}

/// Nodes and weights of `n`-point Gauss–Legendre quadrature on `[-1, 1]`.
fn gauss_legendre(n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut nodes = Vec::with_capacity(n);
    let mut weights = Vec::with_capacity(n);
    for i in 0..n {
        let mut x = (PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut dp = 1.0;
        for _ in 0..100 {
            // P_n(x) and P_n'(x) by the three-term recurrence.
            let (mut p0, mut p1) = (1.0, x);
            for k in 2..=n {
                let kf = k as f64;
                let p2 = ((2.0 * kf - 1.0) * x * p1 - (kf - 1.0) * p0) / kf;
                p0 = p1;
                p1 = p2;
            }
            dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
            let dx = p1 / dp;
            x -= dx;
            if dx.abs() < 1e-16 {
                break;
            }
        }
        nodes.push(x);
        weights.push(2.0 / ((1.0 - x * x) * dp * dp));
    }
    (nodes, weights)
}

/// Late-time aggregate density: `n(t) t^{2/3} -> ∫ f(z) dz = 1.3283` (computed; SPEC
/// quotes 1.3236, see the module docs). The approach is slow, roughly as `t^{-1/3}`.
#[must_use]
pub fn sticky_aggregate_density() -> f64 {
    moments().0
}

/// Late-time mean aggregate mass: `<M> t^{-2/3} -> ∫ z f / ∫ f = 0.7529` (computed;
/// SPEC quotes 0.7555, see the module docs).
#[must_use]
pub fn sticky_mean_mass() -> f64 {
    let (n, mass, _) = moments();
    mass / n
}

/// Late-time energy per particle: `E(t) t^{2/3} -> ∫ e(z) dz = 0.22138` (computed;
/// SPEC §5: 0.2214).
#[must_use]
pub fn sticky_energy() -> f64 {
    moments().2
}

#[cfg(test)]
// Reference values are copied with the digits their source printed.
#[allow(clippy::excessive_precision, clippy::inconsistent_digit_grouping)]
mod tests {
    use super::*;

    /// `x` rounded to three significant digits equals `want` (written with three).
    fn three_digits(x: f64, want: f64) -> bool {
        let unit = 10f64.powf(want.abs().log10().floor() - 2.0);
        (x - want).abs() <= 0.5 * unit
    }

    #[test]
    fn mass_scaling_matches_the_spec_table() {
        // SPEC §5, from FMP eq. 105, given to three significant digits.
        for (z, want) in [
            (0.1, 1.364),
            (0.5, 0.714),
            (1.0, 0.486),
            (2.0, 0.166),
            (3.0, 0.0272),
            (4.0, 0.00176),
        ] {
            let f = sticky_mass_scaling(z);
            assert!(three_digits(f, want), "f({z}) = {f}, SPEC: {want}");
        }
    }

    #[test]
    fn mass_scaling_matches_an_independent_evaluation() {
        // The same formula evaluated with mpmath 1.3 (25 digits; Airy functions,
        // zeros and contour quadrature all mpmath's own), 15 digits kept.
        for (z, want) in [
            (0.01, 4.026_774_710_812_59),
            (0.1, 1.364_159_216_254_15),
            (0.5, 0.713_666_190_123_738),
            (1.0, 0.485_945_462_682_888),
            (2.0, 0.165_757_663_933_189),
            (3.0, 0.027_155_565_895_53),
            (4.0, 0.001_756_136_771_698_36),
            (6.0, 2.025_799_876_147_44e-7),
        ] {
            let f = sticky_mass_scaling(z);
            assert!((f / want - 1.0).abs() < 1e-10, "f({z}) = {f}, want {want}");
        }
    }

    #[test]
    fn small_mass_limit() {
        // f(z) sqrt(2 pi z) = 1 + 0.97 z + ...: SPEC's (2 pi z)^{-1/2}.
        for z in [1e-8, 1e-6, 1e-4, 1e-2] {
            let r = sticky_mass_scaling(z) * (2.0 * PI * z).sqrt();
            assert!((r - 1.0).abs() < 1.5 * z, "z = {z}: ratio {r}");
            assert!(r > 1.0, "z = {z}: ratio {r}");
        }
    }

    #[test]
    fn large_mass_is_tiny_not_nan() {
        let f = sticky_mass_scaling(30.0);
        assert!((0.0..1e-200).contains(&f), "f(30) = {f}");
        assert!(sticky_mass_scaling(0.0).is_nan() && sticky_mass_scaling(-1.0).is_nan());
        assert!(sticky_mass_scaling(f64::NAN).is_nan());
    }

    #[test]
    fn mass_is_conserved() {
        // ∫ z f(z) dz = 1: the aggregates hold all the mass (1 - 1e-15 measured).
        let (_, mass, _) = moments();
        assert!((mass - 1.0).abs() < 1e-12, "∫ z f = {mass}");
    }

    #[test]
    fn constants() {
        // SPEC §5: E t^{2/3} -> 0.2214.
        assert!(
            (sticky_energy() - 0.2214).abs() < 5e-5,
            "E = {}",
            sticky_energy()
        );
        // Independent mpmath quadrature of the same formulas (40 and 56 Gauss nodes agree
        // to 1e-13): n = 1.32825735991, E = 0.22137622665.
        assert!((sticky_aggregate_density() - 1.328_257_359_91).abs() < 1e-9);
        assert!((sticky_energy() - 0.221_376_226_65).abs() < 1e-9);
        assert!((sticky_mean_mass() - 0.752_866_146).abs() < 1e-8);
        // SPEC's 1.3236 and 0.7555 agree only to 0.4% (module docs).
        assert!((sticky_aggregate_density() / 1.3236 - 1.0).abs() < 4e-3);
        assert!((sticky_mean_mass() / 0.7555 - 1.0).abs() < 4e-3);
        assert!((sticky_mean_mass() * sticky_aggregate_density() - 1.0).abs() < 1e-10);
    }

    #[test]
    fn incomplete_gamma() {
        // Γ(3/2, x) = sqrt(x) e^{-x} + (sqrt(pi)/2) erfc(sqrt(x)); erfc(1) = 0.157299207050285.
        let want = (-1.0f64).exp() + 0.5 * PI.sqrt() * 0.157_299_207_050_285_13;
        assert!((upper_gamma_three_halves(1.0) - want).abs() < 1e-15);
        // Both branches meet: x = 2.5.
        let (a, b) = (
            upper_gamma_three_halves(2.5 - 1e-12),
            upper_gamma_three_halves(2.5),
        );
        assert!((a - b).abs() < 1e-12);
        // x = 9: sqrt(x) = 3, erfc(3) = 2.209049699858544e-5 (continued-fraction branch).
        let want = 3.0 * (-9.0f64).exp() + 0.5 * PI.sqrt() * 2.209_049_699_858_544e-5;
        assert!((upper_gamma_three_halves(9.0) / want - 1.0).abs() < 1e-13);
    }

    #[test]
    fn zero_sum_tail_is_continuous() {
        // The direct sum stops early for large w and needs the tail for small w: the two
        // regimes must join smoothly. S(w) ~ w^{-3/2} / (2 sqrt(pi)) (1 + ...) as w -> 0
        // (Weyl's law for the zeros).
        for &w in &[1e-7, 1e-5, 1e-3] {
            let s = ln_zero_sum(w).exp();
            let lead = w.powf(-1.5) / (2.0 * PI.sqrt());
            assert!(
                (s / lead - 1.0).abs() < 10.0 * w.sqrt(),
                "w = {w}: {s} vs {lead}"
            );
        }
    }
}

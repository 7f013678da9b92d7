//! The Airy function `Ai` and its derivative in the complex plane, and the zeros of `Ai`.
//!
//! `Ai` solves `w'' = z w` and decays along the positive real axis. Three methods, each
//! used where it is accurate and stable (a few 1e-12 relative or better throughout):
//!
//! - `|z| >= R = 9`, `|arg z| <= 2 pi / 3`: the asymptotic expansion (DLMF 9.7.5, 9.7.6)
//!   `Ai(z) ~ e^{-ζ} / (2 sqrt(pi) z^{1/4}) Σ (-1)^k u_k ζ^{-k}`,
//!   `Ai'(z) ~ -z^{1/4} e^{-ζ} / (2 sqrt(pi)) Σ (-1)^k v_k ζ^{-k}`, `ζ = (2/3) z^{3/2}`,
//!   truncated at its smallest term (`|ζ| >= 18`, so the error is below `e^{-2|ζ|}`).
//! - `|z| >= R`, `|arg z| > 2 pi / 3`: the connection formula
//!   `Ai(z) = -ω Ai(ω z) - ω^2 Ai(ω^2 z)`, `ω = e^{2 pi i / 3}` (DLMF 9.2.12), whose two
//!   rotated arguments fall in the sector above.
//! - `|z| < R`: Taylor steps of the differential equation along the ray through `z`
//!   (coefficients `c_{n+2} = (z_0 c_n + c_{n-1}) / ((n+1)(n+2))`), outward from
//!   `Ai(0), Ai'(0)` where `Ai` does not decay outward (`|arg z| > pi/3`), and inward
//!   from the asymptotic value at radius `R` where it does (`|arg z| <= pi/3`). Either way
//!   the wanted solution grows, or oscillates, in the direction of integration, so
//!   rounding errors are not amplified; and no Maclaurin series with large cancelling
//!   terms is summed.

use super::complex::C;
use std::f64::consts::PI;

/// `Ai(0)`.
const AI0: f64 = 0.355_028_053_887_817_2;
/// `Ai'(0)`.
const AIP0: f64 = -0.258_819_403_792_806_8;
/// Radius beyond which the asymptotic expansion is used.
const R: f64 = 9.0;
/// Largest Taylor step.
const STEP: f64 = 1.0;

/// One Taylor step of `w'' = z w` from `z0` (where `w = w0`, `w' = w1`) to `z0 + h`.
fn taylor_step(z0: C, w0: C, w1: C, h: C) -> (C, C) {
    // c_n is the n-th Taylor coefficient at z0; track c_{n-1}, c_n, c_{n+1}.
    let (mut cm1, mut c0, mut c1) = (C::ZERO, w0, w1);
    let mut hn = C::ONE; // h^n
    let mut hnm1 = C::ZERO; // h^{n-1} (0 for n = 0)
    let (mut w, mut wp) = (C::ZERO, C::ZERO);
    let mut small = 0;
    for n in 0..400usize {
        let term = c0 * hn;
        let dterm = c0 * hnm1 * n as f64;
        w = w + term;
        wp = wp + dterm;
        let scale = w.abs() + (wp * h).abs();
        if term.abs() + (dterm * h).abs() <= 1e-18 * scale {
            small += 1;
            if small >= 3 {
                break;
            }
        } else {
            small = 0;
        }
        let nf = n as f64;
        let c2 = (z0 * c0 + cm1).scale(1.0 / ((nf + 1.0) * (nf + 2.0)));
        cm1 = c0;
        c0 = c1;
        c1 = c2;
        hnm1 = hn;
        hn = hn * h;
    }
    (w, wp)
}

/// Integrates `w'' = z w` along the straight line from `from` to `to` in equal steps of
/// length at most [`STEP`].
fn integrate(from: C, w0: C, w1: C, to: C) -> (C, C) {
    let d = to - from;
    let steps = (d.abs() / STEP).ceil().max(1.0);
    let h = d.scale(1.0 / steps);
    let (mut z, mut w, mut wp) = (from, w0, w1);
    for _ in 0..steps as usize {
        (w, wp) = taylor_step(z, w, wp, h);
        z = z + h;
    }
    (w, wp)
}

/// The asymptotic series for `|z| >= R`, `|arg z| <= 2 pi / 3`:
/// returns `(ζ, z^{1/4}, P, Q)` with `Ai = e^{-ζ} P / (2 sqrt(pi) z^{1/4})` and
/// `Ai' = -z^{1/4} e^{-ζ} Q / (2 sqrt(pi))`.
fn asymptotic(z: C) -> (C, C, C, C) {
    let zeta = z.powf(1.5).scale(2.0 / 3.0);
    let quarter = z.powf(0.25);
    let inv = C::ONE / zeta;
    let (mut p, mut q) = (C::ONE, C::ONE);
    let mut u = 1.0; // u_k
    let mut pow = C::ONE; // (-1/ζ)^k
    let mut last = f64::INFINITY;
    for k in 1..60 {
        let kf = k as f64;
        u *= (6.0 * kf - 5.0) * (6.0 * kf - 3.0) * (6.0 * kf - 1.0)
            / ((2.0 * kf - 1.0) * 216.0 * kf);
        let v = -(6.0 * kf + 1.0) / (6.0 * kf - 1.0) * u;
        pow = -(pow * inv);
        let tp = pow.scale(u);
        let size = tp.abs();
        if size > last {
            break; // past the smallest term
        }
        p = p + tp;
        q = q + pow.scale(v);
        last = size;
        if size < 1e-17 {
            break;
        }
    }
    (zeta, quarter, p, q)
}

const SQRT_PI_2: f64 = 3.544_907_701_811_032; // 2 sqrt(pi)

fn asymptotic_values(z: C) -> (C, C) {
    let (zeta, quarter, p, q) = asymptotic(z);
    let e = (-zeta).exp().scale(1.0 / SQRT_PI_2);
    (e * p / quarter, -(quarter * e * q))
}

/// `(Ai(z), Ai'(z))`.
pub(crate) fn airy(z: C) -> (C, C) {
    let r = z.abs();
    let theta = z.arg().abs();
    if r >= R {
        if theta <= 2.0 * PI / 3.0 {
            asymptotic_values(z)
        } else {
            let w = C::polar(1.0, 2.0 * PI / 3.0);
            let w2 = w * w;
            let (a1, d1) = asymptotic_values(w * z);
            let (a2, d2) = asymptotic_values(w2 * z);
            (-(w * a1) - w2 * a2, -(w2 * d1) - w * d2)
        }
    } else if theta <= PI / 3.0 && r > 1.0 {
        let far = z.scale(R / r);
        let (a, d) = asymptotic_values(far);
        integrate(far, a, d, z)
    } else {
        integrate(C::ZERO, C::real(AI0), C::real(AIP0), z)
    }
}

/// `(ln Ai(z), Ai'(z) / Ai(z))`, without overflow or underflow where `Ai` is huge or
/// tiny (any branch of the logarithm: callers exponentiate it).
pub(crate) fn airy_log(z: C) -> (C, C) {
    if z.abs() >= R && z.arg().abs() <= 2.0 * PI / 3.0 {
        let (zeta, quarter, p, q) = asymptotic(z);
        let ln = -zeta - C::real(SQRT_PI_2.ln()) - quarter.ln() + p.ln();
        (ln, -(quarter * quarter * q / p))
    } else {
        let (a, d) = airy(z);
        (a.ln(), d / a)
    }
}

/// `Ai(x)` and `Ai'(x)` for real `x`.
pub(crate) fn airy_real(x: f64) -> (f64, f64) {
    let (a, d) = airy(C::real(x));
    (a.re, d.re)
}

/// The asymptotic expansion of the `k`-th zero of `Ai` (DLMF 9.9.6, 9.9.18):
/// `a_k = -T(3 pi (4k - 1) / 8)`,
/// `T(t) ~ t^{2/3} (1 + 5/48 t^-2 - 5/36 t^-4 + 77125/82944 t^-6 - 108056875/6967296 t^-8)`.
fn zero_asymptotic(k: usize) -> f64 {
    let t = 3.0 * PI * (4.0 * k as f64 - 1.0) / 8.0;
    let s = 1.0 / (t * t);
    let series = 1.0
        + s * (5.0 / 48.0
            + s * (-5.0 / 36.0 + s * (77125.0 / 82944.0 + s * (-108_056_875.0 / 6_967_296.0))));
    -t.powf(2.0 / 3.0) * series
}

/// The `k`-th zero `a_k` of `Ai` (`k = 1, 2, ...`; `a_1 = -2.338...`). The first 30 are
/// refined by Newton's method on `Ai`; beyond, the asymptotic series is exact to
/// rounding (its error is below `t^{-28/3}`, `t > 140`).
pub(crate) fn ai_zero(k: usize) -> f64 {
    let mut x = zero_asymptotic(k.max(1));
    if k <= 30 {
        for _ in 0..8 {
            let (a, d) = airy_real(x);
            let dx = a / d;
            x -= dx;
            if dx.abs() <= 1e-16 * x.abs() {
                break;
            }
        }
    }
    x
}

#[cfg(test)]
// Reference values are copied with the digits their source printed.
#[allow(clippy::excessive_precision, clippy::inconsistent_digit_grouping)]
mod tests {
    use super::*;

    fn near(a: C, want: C, tol: f64) -> bool {
        (a - want).abs() <= tol * want.abs()
    }

    // Reference values: mpmath 1.3 `airyai` at 25 significant digits, rounded to 17.
    const TABLE: &[(f64, f64, f64, f64, f64, f64)] = &[
        (
            0.0,
            0.0,
            0.355_028_053_887_817_24,
            0.0,
            -0.258_819_403_792_806_8,
            0.0,
        ),
        (
            1.0,
            0.0,
            0.135_292_416_312_881_42,
            0.0,
            -0.159_147_441_296_793_21,
            0.0,
        ),
        (
            -1.0,
            0.0,
            0.535_560_883_292_352_1,
            0.0,
            -0.010_160_567_116_645_209,
            0.0,
        ),
        (
            5.0,
            0.0,
            1.083_444_281_360_744_2e-4,
            0.0,
            -2.474_138_908_684_624_8e-4,
            0.0,
        ),
        (
            10.0,
            0.0,
            1.104_753_255_289_868_6e-10,
            0.0,
            -3.520_633_676_738_923_6e-10,
            0.0,
        ),
        (
            -10.0,
            0.0,
            0.040_241_238_486_443_191,
            0.0,
            0.996_265_044_132_790_06,
            0.0,
        ),
        (
            3.5,
            0.0,
            0.002_584_098_786_989_635,
            0.0,
            -0.005_004_413_967_952_583,
            0.0,
        ),
        (
            -7.0,
            0.0,
            0.184_280_835_250_505_64,
            0.0,
            -0.771_008_168_410_126_6,
            0.0,
        ),
        (
            1.0,
            1.0,
            0.060_458_308_371_838_149,
            -0.151_889_565_877_181_4,
            -0.130_627_953_499_647_52,
            0.163_067_596_449_323_92,
        ),
        (
            -2.0,
            3.0,
            19.473_753_244_266_918,
            -1.982_011_735_065_675,
            -19.778_116_149_507_419,
            -29.660_404_412_075_198,
        ),
        (
            4.0,
            -4.0,
            -0.003_433_588_275_607_915_4,
            0.004_785_979_204_716_722,
            0.003_438_659_527_645_06,
            -0.013_693_170_538_969_2,
        ),
        (
            -1.0188,
            -6.0,
            722.069_739_472_123_1,
            -694.029_605_912_121_7,
            133.872_864_097_245_18,
            2430.918_090_085_971_2,
        ),
        (
            -5.0,
            -0.5,
            0.595_687_103_093_133_44,
            -0.190_607_599_539_735_39,
            0.489_922_997_185_894_9,
            1.087_253_689_678_437_5,
        ),
        (
            8.5,
            2.0,
            1.426_916_829_189_396_1e-8,
            5.739_841_340_333_334_3e-9,
            -4.035_436_969_051_780_2e-8,
            -2.177_762_105_249_905_9e-8,
        ),
        (
            -12.0,
            5.0,
            5_558_409.643_354_845,
            591_014.393_615_556_2,
            -1_745_262.993_338_433_2,
            -20_018_958.353_909_004,
        ),
        (
            0.3,
            -11.0,
            1_896_079.988_334_775_4,
            -1_212_262.640_378_573_7,
            -1_732_837.930_239_875_6,
            7_226_106.400_177_711,
        ),
    ];

    #[test]
    fn airy_matches_reference_values() {
        for &(x, y, ar, ai, dr, di) in TABLE {
            let (a, d) = airy(C::new(x, y));
            // 1e-11 relative: the methods are good to a few 1e-12 (module docs).
            assert!(near(a, C::new(ar, ai), 1e-11), "Ai({x}+{y}i) = {a:?}");
            assert!(near(d, C::new(dr, di), 1e-11), "Ai'({x}+{y}i) = {d:?}");
        }
    }

    #[test]
    fn methods_agree_across_their_borders_and_the_connection_formula_holds() {
        // Ai(z) + ω Ai(ωz) + ω² Ai(ω²z) = 0 (DLMF 9.2.12) at points where the three
        // evaluations use different methods, and continuity across |z| = R and
        // arg z = ±pi/3, ±2pi/3.
        let w = C::polar(1.0, 2.0 * PI / 3.0);
        for &r in &[0.5, 2.0, 5.0, 8.9, 9.1, 12.0] {
            for j in 0..24 {
                let z = C::polar(r, -PI + (j as f64 + 0.37) * PI / 12.0);
                let sum = airy(z).0 + w * airy(w * z).0 + w * w * airy(w * w * z).0;
                let size = airy(z).0.abs() + airy(w * z).0.abs() + airy(w * w * z).0.abs();
                assert!(sum.abs() <= 1e-12 * size, "r = {r}, j = {j}: {sum:?}");
            }
        }
        // Where two methods may be used, at the borders of their regions, they agree at
        // the same point: asymptotic, connection formula, outward and inward Taylor
        // integration.
        let outward = |z: C| integrate(C::ZERO, C::real(AI0), C::real(AIP0), z);
        let inward = |z: C| {
            let far = z.scale(R / z.abs());
            let (a, d) = asymptotic_values(far);
            integrate(far, a, d, z)
        };
        let connection = |z: C| {
            let (a1, d1) = asymptotic_values(w * z);
            let (a2, d2) = asymptotic_values(w * w * z);
            (-(w * a1) - w * w * a2, -(w * w * d1) - w * d2)
        };
        let same = |a: (C, C), b: (C, C)| near(a.0, b.0, 1e-11) && near(a.1, b.1, 1e-11);
        for sign in [1.0, -1.0] {
            let edge = C::polar(R, sign * 2.0 * PI / 3.0);
            assert!(same(asymptotic_values(edge), connection(edge)), "{edge:?}");
            assert!(same(asymptotic_values(edge), outward(edge)), "{edge:?}");
            let edge = C::polar(R, sign * PI / 3.0);
            assert!(same(asymptotic_values(edge), outward(edge)), "{edge:?}");
            for r in [1.0, 4.0, 8.0] {
                let edge = C::polar(r, sign * PI / 3.0);
                assert!(same(inward(edge), outward(edge)), "{edge:?}");
            }
            let edge = C::polar(R, sign * 0.2);
            assert!(same(
                asymptotic_values(edge),
                inward(edge.scale(1.0 - 1e-15))
            ));
        }
    }

    #[test]
    fn log_form_matches_direct_values() {
        for &(x, y) in &[
            (9.5, 1.0),
            (20.0, -3.0),
            (2.0, -10.0),
            (-1.0, -12.0),
            (1.5, 0.5),
        ] {
            let z = C::new(x, y);
            let (a, d) = airy(z);
            let (l, r) = airy_log(z);
            assert!(near(l.exp(), a, 1e-12) && near(r, d / a, 1e-12), "{z:?}");
        }
        // Far out, where Ai itself underflows: Ai(200) = e^{-1885.6...}.
        let (l, r) = airy_log(C::real(200.0));
        let x: f64 = 200.0;
        let want = -(2.0 / 3.0) * x.powf(1.5) - SQRT_PI_2.ln() - 0.25 * x.ln();
        assert!((l.re - want).abs() < 1e-3 && (r.re + x.sqrt()).abs() < 1e-2);
    }

    #[test]
    fn zeros_match_reference_values() {
        // mpmath 1.3 `airyaizero`.
        let want = [
            (1, -2.338_107_410_459_767_038_5),
            (2, -4.087_949_444_130_970_616_6),
            (3, -5.520_559_828_095_551_059_1),
            (10, -12.828_776_752_865_757_2),
            (30, -26.986_985_111_606_367_686),
            (31, -27.588_387_809_882_444_812),
            (100, -60.455_557_274_116_698_707),
        ];
        for (k, a) in want {
            let z = ai_zero(k);
            assert!((z - a).abs() <= 1e-13 * a.abs(), "a_{k} = {z}, want {a}");
        }
    }
}

//! A power law with its leading correction, `y = A x^p (1 + c x^(-omega))`: the form
//! in which the sticky gas approaches its asymptotic laws (SPEC §5: the aggregate
//! density `n t^{2/3} ≈ 1.3236 - 0.55 t^{-1/3}`; `omega = 1/3`).
//!
//! A pure power-law fit over a window where the correction has not died out returns
//! the *effective* exponent `p - omega c x^{-omega} / (1 + c x^{-omega})`; [`fit`] fits
//! `p` and `c` together. For each `c` the model is a straight line in
//! `(ln x, ln y - ln(1 + c x^{-omega}))`, fitted by [`super::wls`]; `c` minimises its
//! `chi2` over `-0.9 x_min^omega <= c <= 10 x_max^omega` (the correction between -90%
//! and ten times the power law: beyond, the model is the pure law `x^(p - omega)`), by
//! a scan in `asinh(c)` and golden-section refinement. The errors are the weighted
//! least-squares covariance of `(ln A, p, c)` at the minimum, Birge-scaled like
//! [`super::wls`]'s. `p` and `c` are strongly correlated over a window of a few
//! decades, so `p`'s error is much larger than the pure law's. [`fit_level`] fits
//! `y = A (1 + c x^(-omega))` the same way, for a curve whose power is already divided
//! out (`E t^(2/3)`, whose limit `A` is the sticky gas's `0.2214`).
//!
//! ```
//! use granular_analysis::fit::{LogPoint, correction::fit};
//! let pts: Vec<LogPoint> = (0..40)
//!     .map(|k| {
//!         let x = 16.0 * 2f64.powf(k as f64 / 4.0);
//!         let y = 2.0 * x.powf(2.0 / 3.0) * (1.0 - 0.8 * x.powf(-1.0 / 3.0));
//!         LogPoint::new(x, y, 1e-4 * y)
//!     })
//!     .collect();
//! let f = fit(&pts, 1.0 / 3.0).unwrap();
//! assert!((f.p - 2.0 / 3.0).abs() < 1e-4 && (f.c + 0.8).abs() < 1e-3);
//! ```

use serde::Serialize;

use super::{LogPoint, wls};

/// The fit of `y = A x^p (1 + c x^(-omega))`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CorrectedFit {
    /// The asymptotic exponent.
    pub p: f64,
    /// Its standard error.
    pub p_se: f64,
    /// The amplitude of the correction.
    pub c: f64,
    /// Its standard error.
    pub c_se: f64,
    /// `ln A`.
    pub ln_a: f64,
    /// The weighted sum of squared residuals.
    pub chi2: f64,
    /// Degrees of freedom, `n - 3`.
    pub dof: usize,
    /// Whether the minimum in `c` lies at an end of its range.
    pub at_edge: bool,
}

/// Fits `y = A x^p (1 + c x^(-omega))` to points with known errors (module docs);
/// `None` with fewer than four points, unknown errors or no minimum.
#[must_use]
pub fn fit(points: &[LogPoint], omega: f64) -> Option<CorrectedFit> {
    let chi2 = |c: f64| profile(points, omega, c).map_or(f64::INFINITY, |f| f.1);
    let (c, at_edge) = search(points, omega, 4, &chi2)?;
    let (line, chi2) = profile(points, omega, c)?;
    let (p_se, c_se) = errors(points, omega, c, chi2)?;
    Some(CorrectedFit {
        p: line.slope,
        p_se,
        c,
        c_se,
        ln_a: line.intercept,
        chi2,
        dof: points.len() - 3,
        at_edge,
    })
}

/// The fit of `y = A (1 + c x^(-omega))`: the level that a curve whose power law is
/// already divided out (`E t^(2/3)`) tends to.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CorrectedLevel {
    /// The asymptotic level `A`.
    pub a: f64,
    /// Its standard error.
    pub a_se: f64,
    /// The amplitude of the correction.
    pub c: f64,
    /// Its standard error.
    pub c_se: f64,
    /// The weighted sum of squared residuals.
    pub chi2: f64,
    /// Degrees of freedom, `n - 2`.
    pub dof: usize,
    /// Whether the minimum in `c` lies at an end of its range.
    pub at_edge: bool,
}

/// Fits `y = A (1 + c x^(-omega))` to points with known errors: the same search in `c`
/// as [`fit`], with the weighted mean of `ln y - ln(1 + c x^(-omega))` as `ln A`;
/// `None` with fewer than three points, unknown errors or no minimum.
#[must_use]
pub fn fit_level(points: &[LogPoint], omega: f64) -> Option<CorrectedLevel> {
    let chi2 = |c: f64| level_profile(points, omega, c).map_or(f64::INFINITY, |f| f.1);
    let (c, at_edge) = search(points, omega, 3, &chi2)?;
    let (ln_a, chi2) = level_profile(points, omega, c)?;
    // J = d ln y / d (ln A, c) = (1, x^-omega / (1 + c x^-omega))
    let (mut s00, mut s01, mut s11) = (0.0, 0.0, 0.0);
    for q in points {
        let e = (-omega * q.lx).exp();
        let j = e / (1.0 + c * e);
        let w = 1.0 / (q.sd * q.sd);
        s00 += w;
        s01 += w * j;
        s11 += w * j * j;
    }
    let det = s00 * s11 - s01 * s01;
    let dof = points.len() - 2;
    let scale = (chi2 / dof as f64).max(1.0);
    if !(det > 0.0 && det.is_finite()) {
        return None;
    }
    let (var_ln_a, var_c) = (scale * s11 / det, scale * s00 / det);
    let a = ln_a.exp();
    Some(CorrectedLevel {
        a,
        a_se: a * var_ln_a.sqrt(),
        c,
        c_se: var_c.sqrt(),
        chi2,
        dof,
        at_edge,
    })
}

/// The `c` that minimises `chi2` over `-0.9 x_min^omega <= c <= 10 x_max^omega` (a
/// scan in `asinh(c)`, then golden-section refinement around the best node), and
/// whether it lies at an end; `None` with fewer than `min_points` points or unknown
/// errors.
fn search(
    points: &[LogPoint],
    omega: f64,
    min_points: usize,
    chi2: &dyn Fn(f64) -> f64,
) -> Option<(f64, bool)> {
    if points.len() < min_points || points.iter().any(|p| !(p.sd.is_finite() && p.sd > 0.0)) {
        return None;
    }
    let x_min = points.iter().map(LogPoint::x).fold(f64::INFINITY, f64::min);
    let x_max = points.iter().map(LogPoint::x).fold(0.0, f64::max);
    let (lo, hi) = (
        (-0.9 * x_min.powf(omega)).asinh(),
        (10.0 * x_max.powf(omega)).asinh(),
    );
    let at_s = |s: f64| chi2(s.sinh());
    let nodes = 400;
    let at = |i: usize| lo + (hi - lo) * i as f64 / nodes as f64;
    let best = (0..=nodes).min_by(|&i, &j| at_s(at(i)).total_cmp(&at_s(at(j))))?;
    let (mut a, mut b) = (at(best.saturating_sub(1)), at((best + 1).min(nodes)));
    let g = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..80 {
        let (u, v) = (b - g * (b - a), a + g * (b - a));
        if at_s(u) < at_s(v) {
            b = v;
        } else {
            a = u;
        }
    }
    Some(((0.5 * (a + b)).sinh(), best == 0 || best == nodes))
}

/// The weighted mean of `ln y - ln(1 + c x^(-omega))` and its `chi2` at fixed `c`.
fn level_profile(points: &[LogPoint], omega: f64, c: f64) -> Option<(f64, f64)> {
    let mut shifted = Vec::with_capacity(points.len());
    for p in points {
        let k = 1.0 + c * (-omega * p.lx).exp();
        if k <= 0.0 {
            return None;
        }
        shifted.push((p.ly - k.ln(), 1.0 / (p.sd * p.sd)));
    }
    let sw: f64 = shifted.iter().map(|v| v.1).sum();
    let mean = shifted.iter().map(|v| v.0 * v.1).sum::<f64>() / sw;
    let chi2 = shifted.iter().map(|v| v.1 * (v.0 - mean).powi(2)).sum();
    Some((mean, chi2))
}

/// The straight-line fit at fixed `c` and its `chi2`.
fn profile(points: &[LogPoint], omega: f64, c: f64) -> Option<(super::LineFit, f64)> {
    let shifted: Option<Vec<LogPoint>> = points
        .iter()
        .map(|p| {
            let k = 1.0 + c * (-omega * p.lx).exp();
            (k > 0.0).then(|| LogPoint {
                ly: p.ly - k.ln(),
                ..*p
            })
        })
        .collect();
    let f = wls(&shifted?)?;
    Some((f, f.chi2))
}

/// The standard errors of `p` and `c` from the covariance of `(ln A, p, c)`.
fn errors(points: &[LogPoint], omega: f64, c: f64, chi2: f64) -> Option<(f64, f64)> {
    // J = d ln y / d (ln A, p, c) = (1, ln x, x^-omega / (1 + c x^-omega))
    let mut m = [[0.0f64; 3]; 3];
    for q in points {
        let e = (-omega * q.lx).exp();
        let j = [1.0, q.lx, e / (1.0 + c * e)];
        let w = 1.0 / (q.sd * q.sd);
        for (row, jr) in m.iter_mut().zip(j) {
            for (v, js) in row.iter_mut().zip(j) {
                *v += w * jr * js;
            }
        }
    }
    let inv = invert3(&m)?;
    let dof = points.len().saturating_sub(3);
    let scale = if dof > 0 {
        (chi2 / dof as f64).max(1.0)
    } else {
        1.0
    };
    let se = |k: usize| (scale * inv[k][k]).sqrt();
    (inv[1][1] > 0.0 && inv[2][2] > 0.0).then(|| (se(1), se(2)))
}

/// The inverse of a symmetric 3x3 matrix, `None` when it is singular.
fn invert3(m: &[[f64; 3]; 3]) -> Option<[[f64; 3]; 3]> {
    let cof = |r: usize, s: usize| {
        let (r1, r2) = ((r + 1) % 3, (r + 2) % 3);
        let (s1, s2) = ((s + 1) % 3, (s + 2) % 3);
        m[r1][s1] * m[r2][s2] - m[r1][s2] * m[r2][s1]
    };
    let det: f64 = (0..3).map(|s| m[0][s] * cof(0, s)).sum();
    if !(det.abs() > 1e-300 && det.is_finite()) {
        return None;
    }
    let mut inv = [[0.0; 3]; 3];
    for (r, row) in inv.iter_mut().enumerate() {
        for (s, v) in row.iter_mut().enumerate() {
            *v = cof(s, r) / det;
        }
    }
    Some(inv)
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    fn points(c: f64, rel: f64) -> Vec<LogPoint> {
        (0..60)
            .map(|k| {
                let x = 17.0 * 2f64.powf(f64::from(k) / 5.0);
                let y = 0.7 * x.powf(2.0 / 3.0) * (1.0 + c * x.powf(-1.0 / 3.0));
                LogPoint::new(x, y, rel * y)
            })
            .collect()
    }

    #[test]
    fn recovers_the_asymptotic_exponent_under_a_correction() {
        for c in [-1.2, 0.5, 2.0] {
            let f = fit(&points(c, 1e-4), 1.0 / 3.0).unwrap();
            assert!((f.p - 2.0 / 3.0).abs() < 1e-4, "c = {c}: p = {}", f.p);
            assert!(
                (f.c - c).abs() < 1e-3 * c.abs().max(1.0),
                "c = {c}: {}",
                f.c
            );
            assert!(!f.at_edge && f.p_se > 0.0 && f.c_se > 0.0);
            // a pure power law over the same points reads an effective exponent
            let plain = wls(&points(c, 1e-4)).unwrap();
            assert!((plain.slope - 2.0 / 3.0).abs() > 0.01, "c = {c}");
        }
    }

    #[test]
    fn recovers_the_asymptotic_level_under_a_correction() {
        // E t^(2/3) of the sticky gas approaches 0.2214 with a t^(-1/3) correction
        let pts: Vec<LogPoint> = (0..40)
            .map(|k| {
                let x = 10.0 * 2f64.powf(f64::from(k) / 4.0);
                let y = 0.2214 * (1.0 + 0.3 * x.powf(-1.0 / 3.0));
                LogPoint::new(x, y, 1e-4 * y)
            })
            .collect();
        let f = fit_level(&pts, 1.0 / 3.0).unwrap();
        assert!((f.a / 0.2214 - 1.0).abs() < 1e-5, "{f:?}");
        assert!((f.c - 0.3).abs() < 1e-3 && !f.at_edge && f.a_se > 0.0);
        // the plain mean of the same points sits above the limit by the correction
        let plain = pts.iter().map(|p| p.ly).sum::<f64>() / pts.len() as f64;
        assert!(plain.exp() / 0.2214 - 1.0 > 0.02);
    }

    #[test]
    fn the_inverse_inverts() {
        let m = [[4.0, 1.0, 0.5], [1.0, 3.0, 0.2], [0.5, 0.2, 2.0]];
        let inv = invert3(&m).unwrap();
        for (r, row) in m.iter().enumerate() {
            for s in 0..3 {
                let v: f64 = row.iter().zip(&inv).map(|(a, b)| a * b[s]).sum();
                assert!((v - f64::from(u8::from(r == s))).abs() < 1e-12);
            }
        }
    }
}

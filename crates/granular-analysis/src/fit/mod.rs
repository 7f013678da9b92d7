//! The fit layer (with [`crate::collapse`] beside it): weighted least-squares
//! power-law fits and the automatic fit-range rule; [`flat`] the longest window on
//! which a power law is a constant within errors; [`correction`] the power law with its
//! leading `t^(-1/3)` correction; [`porod`] holds the measurements on the correlation
//! tables (length scales, cusp fits, floor-and-tail fits).
//!
//! A power law `y = A x^s` is a straight line in `(ln x, ln y)`. The standard error of
//! `ln y` is `stderr / mean` (delta method). [`wls`] fits the line with weights
//! `1/sd^2`; its slope error is the covariance-matrix error scaled up by the Birge
//! ratio `sqrt(chi2/dof)` when that exceeds 1 (so a poor fit reports a larger error).
//!
//! **Fit-range rule** ([`select_window`]): among all windows of consecutive points
//! (at least `min_points`), keep those whose *local slopes* (two-point slopes of
//! neighbouring points) all agree with the window's fitted slope within
//! `k_sigma * sqrt(sd_local^2 + sd_fit^2) + rel_tol * max(|slope|, 0.5)`, whose `chi2/dof`
//! is acceptable and (five points or more) whose quadratic term in `(ln x, ln y)` is
//! within `k_curvature` standard errors of zero; take the widest such window in `ln x`
//! (ties: more points, then smaller `chi2/dof`). So the range is
//! the longest stretch where the data are a straight line in log-log, chosen by the
//! data, not typed in.
//!
//! ```
//! use granular_analysis::fit::{LogPoint, select_window, WindowRule, Anchor};
//! // y = 2 x^-1.5 for x = 1..64, then a plateau
//! let pts: Vec<LogPoint> = (0..10)
//!     .map(|k| {
//!         let x = 2f64.powi(k);
//!         let y = if k < 7 { 2.0 * x.powf(-1.5) } else { 2.0 * 64f64.powf(-1.5) };
//!         LogPoint::new(x, y, 0.01 * y)
//!     })
//!     .collect();
//! let w = select_window(&pts, &WindowRule::default(), Anchor::Any).unwrap();
//! assert!((w.fit.slope + 1.5).abs() < 1e-9);
//! assert_eq!((w.lo, w.hi), (0, 6));
//! ```

pub mod correction;
pub mod flat;
pub mod porod;

use serde::Serialize;

use crate::data::Sample;

/// A point in log-log coordinates: `lx = ln x`, `ly = ln y`, `sd` = standard error of
/// `ly` (`NaN` when unknown).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LogPoint {
    /// `ln x`.
    pub lx: f64,
    /// `ln y`.
    pub ly: f64,
    /// Standard error of `ln y`.
    pub sd: f64,
}

impl LogPoint {
    /// From linear `x`, `y > 0` and the standard error of `y`.
    #[must_use]
    pub fn new(x: f64, y: f64, stderr: f64) -> Self {
        LogPoint {
            lx: x.ln(),
            ly: y.ln(),
            sd: log_sd(y, stderr),
        }
    }

    /// From a table sample (no filtering; see [`log_points`]).
    #[must_use]
    pub fn from_sample(s: &Sample) -> Self {
        LogPoint::new(s.x, s.mean, s.stderr)
    }

    /// `x` in linear units.
    #[must_use]
    pub fn x(&self) -> f64 {
        self.lx.exp()
    }
}

/// Standard error of `ln y` from that of `y`: `stderr / y`, `NaN` if not positive.
#[must_use]
pub fn log_sd(y: f64, stderr: f64) -> f64 {
    let s = stderr / y;
    if s.is_finite() && s > 0.0 {
        s
    } else {
        f64::NAN
    }
}

/// The usable samples of a curve (positive, finite, at least `min_count` samples) in
/// log-log coordinates, sorted by `x`.
#[must_use]
pub fn log_points(curve: &[Sample], min_count: f64) -> Vec<LogPoint> {
    let mut v: Vec<LogPoint> = curve
        .iter()
        .filter(|s| s.usable(min_count))
        .map(LogPoint::from_sample)
        .collect();
    v.sort_by(|a, b| a.lx.total_cmp(&b.lx));
    v
}

/// A straight-line fit `y = intercept + slope * x`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LineFit {
    /// Slope.
    pub slope: f64,
    /// Intercept.
    pub intercept: f64,
    /// Standard error of the slope.
    pub slope_se: f64,
    /// Standard error of the intercept.
    pub intercept_se: f64,
    /// Covariance of slope and intercept.
    pub cov: f64,
    /// Weighted (or plain) sum of squared residuals.
    pub chi2: f64,
    /// Degrees of freedom, `n - 2`.
    pub dof: usize,
    /// Whether the table's standard errors were used as weights.
    pub weighted: bool,
}

impl LineFit {
    /// `chi2 / dof` (`NaN` with no degrees of freedom).
    #[must_use]
    pub fn chi2_dof(&self) -> f64 {
        if self.dof == 0 {
            f64::NAN
        } else {
            self.chi2 / self.dof as f64
        }
    }
}

/// Weighted least-squares line through the points. Weighted with `1/sd^2` when every
/// point has a finite positive `sd`, otherwise unweighted with the error estimated from
/// the residuals. `None` with fewer than 2 points (3 when unweighted) or no spread in x.
#[must_use]
pub fn wls(points: &[LogPoint]) -> Option<LineFit> {
    let n = points.len();
    let weighted = points.iter().all(|p| p.sd.is_finite() && p.sd > 0.0);
    if n < 2 || (!weighted && n < 3) {
        return None;
    }
    let w = |p: &LogPoint| if weighted { 1.0 / (p.sd * p.sd) } else { 1.0 };
    let (mut s, mut sx, mut sy, mut sxx, mut sxy) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for p in points {
        let wi = w(p);
        s += wi;
        sx += wi * p.lx;
        sy += wi * p.ly;
        sxx += wi * p.lx * p.lx;
        sxy += wi * p.lx * p.ly;
    }
    let det = s * sxx - sx * sx;
    if det.abs() <= 1e-300 || !det.is_finite() {
        return None;
    }
    let slope = (s * sxy - sx * sy) / det;
    let intercept = (sxx * sy - sx * sxy) / det;
    let chi2: f64 = points
        .iter()
        .map(|p| {
            let r = p.ly - intercept - slope * p.lx;
            w(p) * r * r
        })
        .sum();
    let dof = n - 2;
    let scale = if weighted {
        if dof > 0 {
            (chi2 / dof as f64).max(1.0)
        } else {
            1.0
        }
    } else {
        chi2 / dof as f64
    };
    Some(LineFit {
        slope,
        intercept,
        slope_se: (scale * s / det).sqrt(),
        intercept_se: (scale * sxx / det).sqrt(),
        cov: -scale * sx / det,
        chi2,
        dof,
        weighted,
    })
}

/// Parameters of the fit-range rule (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct WindowRule {
    /// Fewest points in a window.
    pub min_points: usize,
    /// Allowed deviation of a local slope, in combined standard errors.
    pub k_sigma: f64,
    /// Allowed deviation of a local slope, relative to `max(|slope|, 0.5)`.
    pub rel_tol: f64,
    /// A window of five or more points whose quadratic term in `(ln x, ln y)` differs
    /// from zero by more than this many standard errors is curved, not a power law.
    pub k_curvature: f64,
}

impl Default for WindowRule {
    fn default() -> Self {
        WindowRule {
            min_points: 4,
            k_sigma: 2.0,
            rel_tol: 0.1,
            k_curvature: 3.0,
        }
    }
}

/// Where a window may lie.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Anchor {
    /// Anywhere.
    Any,
    /// It must start at one of the first `k` points (a "small-x regime").
    Start(usize),
    /// It must end at one of the last `k` points (a "large-x regime").
    End(usize),
    /// Every point: the range is fixed by where the law is claimed, not chosen.
    All,
}

/// The window the rule chose and the fit on it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Window {
    /// Index of its first point.
    pub lo: usize,
    /// Index of its last point (inclusive).
    pub hi: usize,
    /// Smallest `x` in it (linear units).
    pub x_lo: f64,
    /// Largest `x` in it (linear units).
    pub x_hi: f64,
    /// The fit on it.
    pub fit: LineFit,
    /// Whether the window also passed the `chi2/dof` test.
    pub chi2_ok: bool,
}

/// Two-point local slopes `(slope, sd)` between neighbouring points.
#[must_use]
pub fn local_slopes(points: &[LogPoint]) -> Vec<(f64, f64)> {
    points
        .windows(2)
        .map(|w| {
            let dx = w[1].lx - w[0].lx;
            let s = (w[1].ly - w[0].ly) / dx;
            let sd = (w[0].sd.powi(2) + w[1].sd.powi(2)).sqrt() / dx.abs();
            (s, sd)
        })
        .collect()
}

/// The fit window chosen by the rule, or `None` if no window of `min_points` is
/// stable (see the module docs).
#[must_use]
pub fn select_window(points: &[LogPoint], rule: &WindowRule, anchor: Anchor) -> Option<Window> {
    if anchor == Anchor::All {
        return whole_window(points, rule);
    }
    select_window_pass(points, rule, anchor, true)
        .or_else(|| select_window_pass(points, rule, anchor, false))
}

/// The window of every point (at least `min_points`), with its `chi2/dof` test.
fn whole_window(points: &[LogPoint], rule: &WindowRule) -> Option<Window> {
    if points.len() < rule.min_points.max(2) {
        return None;
    }
    let fit = wls(points)?;
    let (first, last) = (points.first()?, points.last()?);
    Some(Window {
        lo: 0,
        hi: points.len() - 1,
        x_lo: first.x(),
        x_hi: last.x(),
        fit,
        chi2_ok: !fit.weighted || fit.chi2_dof() <= chi2_dof_limit(fit.dof),
    })
}

/// Upper limit of an acceptable `chi2/dof`: three standard deviations above 1.
#[must_use]
pub fn chi2_dof_limit(dof: usize) -> f64 {
    if dof == 0 {
        f64::INFINITY
    } else {
        1.0 + 3.0 * (2.0 / dof as f64).sqrt()
    }
}

fn select_window_pass(
    points: &[LogPoint],
    rule: &WindowRule,
    anchor: Anchor,
    test_chi2: bool,
) -> Option<Window> {
    let n = points.len();
    let min = rule.min_points.max(2);
    if n < min {
        return None;
    }
    let local = local_slopes(points);
    let mut best: Option<(Window, f64, usize, f64)> = None;
    let max_start = match anchor {
        Anchor::Any | Anchor::End(_) | Anchor::All => n,
        Anchor::Start(k) => k.min(n),
    };
    let min_end = match anchor {
        Anchor::End(k) => n.saturating_sub(k.max(1)),
        _ => 0,
    };
    for lo in 0..max_start {
        for hi in (lo + min - 1).max(min_end)..n {
            let Some(fit) = wls(&points[lo..=hi]) else {
                continue;
            };
            let tol = rule.rel_tol * fit.slope.abs().max(0.5);
            let stable = local[lo..hi].iter().all(|(s, sd)| {
                let sd = if sd.is_finite() { *sd } else { 0.0 };
                let fse = if fit.slope_se.is_finite() {
                    fit.slope_se
                } else {
                    0.0
                };
                (s - fit.slope).abs() <= rule.k_sigma * (sd * sd + fse * fse).sqrt() + tol
            });
            if !stable || (test_chi2 && fit.weighted && fit.chi2_dof() > chi2_dof_limit(fit.dof)) {
                continue;
            }
            // a significant curvature in log-log is not a power law
            if let Some((c, se)) = curvature(&points[lo..=hi])
                && c.abs() > rule.k_curvature * se
            {
                continue;
            }
            let span = points[hi].lx - points[lo].lx;
            let npts = hi - lo + 1;
            let q = fit.chi2_dof();
            let better = match &best {
                None => true,
                Some((_, bspan, bn, bq)) => {
                    span > bspan + 1e-12
                        || ((span - bspan).abs() <= 1e-12
                            && (npts > *bn || (npts == *bn && q.total_cmp(bq).is_lt())))
                }
            };
            if better {
                best = Some((
                    Window {
                        lo,
                        hi,
                        x_lo: points[lo].x(),
                        x_hi: points[hi].x(),
                        fit,
                        chi2_ok: test_chi2 || !fit.weighted,
                    },
                    span,
                    npts,
                    q,
                ));
            }
        }
    }
    best.map(|b| b.0)
}

/// The quadratic coefficient `c` of `ln y = a + b ln x + c (ln x)^2` by weighted least
/// squares, with its standard error (Birge-scaled when `chi2/dof > 1`); `None` with
/// fewer than five points or without usable weights.
#[must_use]
pub fn curvature(points: &[LogPoint]) -> Option<(f64, f64)> {
    let n = points.len();
    if n < 5 || !points.iter().all(|p| p.sd.is_finite() && p.sd > 0.0) {
        return None;
    }
    // centre x for conditioning
    let xm = points.iter().map(|p| p.lx).sum::<f64>() / n as f64;
    let mut a = [[0.0f64; 3]; 3];
    let mut b = [0.0f64; 3];
    for p in points {
        let w = 1.0 / (p.sd * p.sd);
        let x = p.lx - xm;
        let v = [1.0, x, x * x];
        for i in 0..3 {
            b[i] += w * v[i] * p.ly;
            for j in 0..3 {
                a[i][j] += w * v[i] * v[j];
            }
        }
    }
    let inv = invert3(&a)?;
    let coef: Vec<f64> = (0..3)
        .map(|i| (0..3).map(|j| inv[i][j] * b[j]).sum())
        .collect();
    let chi2: f64 = points
        .iter()
        .map(|p| {
            let x = p.lx - xm;
            let r = p.ly - coef[0] - coef[1] * x - coef[2] * x * x;
            r * r / (p.sd * p.sd)
        })
        .sum();
    let scale = (chi2 / (n - 3) as f64).max(1.0);
    Some((coef[2], (inv[2][2] * scale).sqrt()))
}

fn invert3(m: &[[f64; 3]; 3]) -> Option<[[f64; 3]; 3]> {
    let det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
        - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
        + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
    if !det.is_finite() || det.abs() < 1e-300 {
        return None;
    }
    let c = |i: usize, j: usize| {
        let (r0, r1) = ((i + 1) % 3, (i + 2) % 3);
        let (c0, c1) = ((j + 1) % 3, (j + 2) % 3);
        m[r0][c0] * m[r1][c1] - m[r0][c1] * m[r1][c0]
    };
    let mut out = [[0.0; 3]; 3];
    for (i, row) in out.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            // inverse = adjugate / det, adjugate = transpose of cofactors
            *v = c(j, i) / det;
        }
    }
    Some(out)
}

/// The fit restricted to a given x range (linear units, inclusive with a relative
/// tolerance): used to re-apply a window chosen on the full data to a jackknife
/// replica.
#[must_use]
pub fn fit_in_range(points: &[LogPoint], x_lo: f64, x_hi: f64) -> Option<LineFit> {
    let (a, b) = (x_lo.ln() - 1e-9, x_hi.ln() + 1e-9);
    let sel: Vec<LogPoint> = points
        .iter()
        .copied()
        .filter(|p| p.lx >= a && p.lx <= b)
        .collect();
    wls(&sel)
}

/// Inverse-variance weighted mean of values with standard errors, with the error
/// scaled by the Birge ratio when the values scatter more than their errors allow.
/// Values without a usable error get the plain mean and the standard error of the
/// mean (`NaN` for a single value). Returns `(mean, se)`.
#[must_use]
pub fn combine(values: &[(f64, f64)]) -> Option<(f64, f64)> {
    let vals: Vec<(f64, f64)> = values.iter().copied().filter(|v| v.0.is_finite()).collect();
    let n = vals.len();
    if n == 0 {
        return None;
    }
    if vals.iter().all(|(_, s)| s.is_finite() && *s > 0.0) {
        let sw: f64 = vals.iter().map(|(_, s)| 1.0 / (s * s)).sum();
        let mean = vals.iter().map(|(v, s)| v / (s * s)).sum::<f64>() / sw;
        let mut se = (1.0 / sw).sqrt();
        if n > 1 {
            let chi2: f64 = vals.iter().map(|(v, s)| ((v - mean) / s).powi(2)).sum();
            se *= (chi2 / (n - 1) as f64).max(1.0).sqrt();
        }
        Some((mean, se))
    } else {
        let mean = vals.iter().map(|v| v.0).sum::<f64>() / n as f64;
        let se = if n > 1 {
            (vals.iter().map(|v| (v.0 - mean).powi(2)).sum::<f64>() / ((n - 1) as f64 * n as f64))
                .sqrt()
        } else {
            f64::NAN
        };
        Some((mean, se))
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn wls_recovers_exact_line_and_weights() {
        let pts: Vec<LogPoint> = (1..8)
            .map(|i| {
                let x = f64::from(i);
                LogPoint {
                    lx: x,
                    ly: 1.0 - 0.5 * x,
                    sd: 0.1,
                }
            })
            .collect();
        let f = wls(&pts).unwrap();
        assert!((f.slope + 0.5).abs() < 1e-12);
        assert!((f.intercept - 1.0).abs() < 1e-12);
        assert!(f.weighted);
        assert!(f.slope_se > 0.0 && f.slope_se < 0.1);
    }

    #[test]
    fn curvature_of_a_parabola_and_of_a_line() {
        let parabola: Vec<LogPoint> = (0..8)
            .map(|k| {
                let x = f64::from(k);
                LogPoint {
                    lx: x,
                    ly: 1.0 - 0.5 * x + 0.1 * x * x,
                    sd: 0.01,
                }
            })
            .collect();
        let (c, se) = curvature(&parabola).unwrap();
        assert!((c - 0.1).abs() < 1e-9 && se < 0.01);
        let line: Vec<LogPoint> = parabola
            .iter()
            .map(|p| LogPoint {
                ly: 1.0 - 0.5 * p.lx,
                ..*p
            })
            .collect();
        assert!(curvature(&line).unwrap().0.abs() < 1e-9);
        // a curved stretch is not taken as one power-law window
        let w = select_window(&parabola, &WindowRule::default(), Anchor::Any);
        assert!(w.is_none_or(|w| w.hi - w.lo + 1 < 5));
    }

    #[test]
    fn end_anchored_window_ends_at_the_last_points() {
        // slope -0.3 on the first 8 points, then -0.7 on the last 5
        let mut pts = Vec::new();
        let mut y: f64 = 0.0;
        for k in 0..13 {
            pts.push(LogPoint {
                lx: f64::from(k),
                ly: y,
                sd: 0.01,
            });
            y += if k < 7 { -0.3 } else { -0.7 };
        }
        let w = select_window(&pts, &WindowRule::default(), Anchor::End(2)).unwrap();
        assert!((w.fit.slope + 0.7).abs() < 1e-9, "{}", w.fit.slope);
        assert_eq!(w.hi, 12);
    }

    #[test]
    fn combine_weighted_mean() {
        let (m, s) = combine(&[(1.0, 0.1), (1.0, 0.1)]).unwrap();
        assert!((m - 1.0).abs() < 1e-12);
        assert!((s - 0.1 / 2f64.sqrt()).abs() < 1e-12);
    }

    #[test]
    fn anchored_window_starts_at_the_beginning() {
        // slope -2 on the first 5 points, then slope -0.5 on the next 8
        let mut pts = Vec::new();
        let mut y: f64 = 0.0;
        for k in 0..13 {
            pts.push(LogPoint {
                lx: f64::from(k),
                ly: y,
                sd: 0.01,
            });
            y += if k < 4 { -2.0 } else { -0.5 };
        }
        let any = select_window(&pts, &WindowRule::default(), Anchor::Any).unwrap();
        assert!((any.fit.slope + 0.5).abs() < 1e-9);
        let first = select_window(&pts, &WindowRule::default(), Anchor::Start(1)).unwrap();
        assert!((first.fit.slope + 2.0).abs() < 1e-9);
    }
}

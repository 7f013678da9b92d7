//! Flat windows: the longest stretch of consecutive points on which a power law is
//! consistent with a constant, and resolved well enough to say so.
//!
//! A window of consecutive points (at least [`FlatRule::min_points`]) is *flat* when
//! the slope of its weighted power-law fit ([`super::wls`], Birge-scaled error)
//! satisfies `|slope| <= k_sigma * se` (consistent with zero), `se <= max_slope_se`
//! (resolved: a window too short or too noisy to tell a plateau from a decay is not
//! one, however small its slope), and its `chi2/dof` passes the fit rules' limit
//! [`super::chi2_dof_limit`] (a window that bends is not a power law, let alone a
//! constant; without this, the Birge-scaled error of a window reaching one point into
//! a decay would still admit a slope of zero). [`scan`] returns the widest flat window in `ln x`
//! (ties: more points, then the smaller `|slope| / se`), and, for the report when
//! there is none, the *flattest* resolved window of at least [`FlatRule::min_span`]:
//! the one with the smallest `|slope|` (ties: the smaller `|slope| / se`). The
//! flattest window need not be straight: well-measured data bend within any window of
//! an octave (the `chi2/dof` of the shoulder of sigma after `t1` at 2000 realizations
//! fails), and by `|slope| / se` alone a noisy steep stretch would win over a
//! well-measured flat one; its slope error is Birge-scaled like every fit's.
//!
//! ```
//! use granular_analysis::fit::{LogPoint, flat::{scan, FlatRule}};
//! // y = x^-3 up to x = 8, then constant up to x = 64, then x^-2
//! let pts: Vec<LogPoint> = (0..=64)
//!     .map(|k| {
//!         let x = 2f64.powf(k as f64 / 8.0);
//!         let y = if x <= 8.0 { x.powi(-3) } else if x <= 64.0 { 1.0 / 512.0 } else { (64.0 / x).powi(2) / 512.0 };
//!         LogPoint::new(x, y, 0.01 * y)
//!     })
//!     .collect();
//! let w = scan(&pts, &FlatRule::default()).longest.unwrap();
//! assert!((w.x_lo - 8.0).abs() < 1e-9 && (w.x_hi - 64.0).abs() < 1e-9);
//! assert!((w.octaves() - 3.0).abs() < 1e-9);
//! ```

use serde::Serialize;

use super::{LineFit, LogPoint, chi2_dof_limit, wls};

/// What makes a window flat (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FlatRule {
    /// Fewest points in a window.
    pub min_points: usize,
    /// The slope is consistent with zero within this many standard errors.
    pub k_sigma: f64,
    /// The largest slope error of a resolved window.
    pub max_slope_se: f64,
    /// The flattest window reported when none is flat spans at least this (in `ln x`).
    pub min_span: f64,
}

impl Default for FlatRule {
    fn default() -> Self {
        FlatRule {
            min_points: 4,
            k_sigma: 2.0,
            max_slope_se: 0.25,
            min_span: std::f64::consts::LN_2,
        }
    }
}

/// One window of consecutive points and its fit.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FlatWindow {
    /// Index of its first point.
    pub lo: usize,
    /// Index of its last point.
    pub hi: usize,
    /// Its first abscissa (linear units).
    pub x_lo: f64,
    /// Its last abscissa.
    pub x_hi: f64,
    /// The power-law fit on it.
    pub fit: LineFit,
}

impl FlatWindow {
    /// Its extent in octaves, `log2(x_hi / x_lo)`.
    #[must_use]
    pub fn octaves(&self) -> f64 {
        (self.x_hi / self.x_lo).log2()
    }

    /// `|slope| / se`: its distance from a constant in standard errors.
    #[must_use]
    pub fn z(&self) -> f64 {
        self.fit.slope.abs() / self.fit.slope_se
    }

    fn span(&self) -> f64 {
        (self.x_hi / self.x_lo).ln()
    }
}

/// What [`scan`] found.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct FlatScan {
    /// The widest flat window.
    pub longest: Option<FlatWindow>,
    /// The resolved window of at least `min_span` with the smallest `|slope|` (flat
    /// or not, straight or not: module docs).
    pub flattest: Option<FlatWindow>,
}

/// Scans every window of consecutive points (sorted by `x`; module docs).
#[must_use]
pub fn scan(points: &[LogPoint], rule: &FlatRule) -> FlatScan {
    let mut out = FlatScan::default();
    let n = points.len();
    let need = rule.min_points.max(2);
    for lo in 0..n {
        for hi in (lo + need - 1)..n {
            let Some(fit) = wls(&points[lo..=hi]) else {
                continue;
            };
            let straight = !fit.weighted || fit.chi2_dof() <= chi2_dof_limit(fit.dof);
            if !(fit.slope_se.is_finite() && fit.slope_se <= rule.max_slope_se) {
                continue;
            }
            let w = FlatWindow {
                lo,
                hi,
                x_lo: points[lo].x(),
                x_hi: points[hi].x(),
                fit,
            };
            if w.span() >= rule.min_span - 1e-9 && out.flattest.is_none_or(|f| flatter(&w, &f)) {
                out.flattest = Some(w);
            }
            if straight
                && w.fit.slope.abs() <= rule.k_sigma * w.fit.slope_se
                && out.longest.is_none_or(|b| wider(&w, &b))
            {
                out.longest = Some(w);
            }
        }
    }
    out
}

/// Whether `a` is flatter than `b`: a smaller `|slope|`, then a smaller `|slope| / se`.
fn flatter(a: &FlatWindow, b: &FlatWindow) -> bool {
    let (sa, sb) = (a.fit.slope.abs(), b.fit.slope.abs());
    if (sa - sb).abs() > 1e-12 {
        return sa < sb;
    }
    a.z() < b.z()
}

/// Whether `a` beats `b`: wider in `ln x`, then more points, then flatter.
fn wider(a: &FlatWindow, b: &FlatWindow) -> bool {
    let (sa, sb) = (a.span(), b.span());
    if (sa - sb).abs() > 1e-9 {
        return sa > sb;
    }
    let (na, nb) = (a.hi - a.lo, b.hi - b.lo);
    if na != nb {
        return na > nb;
    }
    a.z() < b.z()
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    fn curve(f: impl Fn(f64) -> f64, per_octave: f64, octaves: f64, rel: f64) -> Vec<LogPoint> {
        let n = (per_octave * octaves).round() as i32;
        (0..=n)
            .map(|k| {
                let x = 16.0 * 2f64.powf(f64::from(k) / per_octave);
                let y = f(x);
                LogPoint::new(x, y, rel * y)
            })
            .collect()
    }

    #[test]
    fn a_power_law_has_no_flat_window() {
        let pts = curve(|x| x.powf(-1.9), 8.0, 6.0, 0.02);
        let s = scan(&pts, &FlatRule::default());
        assert!(s.longest.is_none(), "{:?}", s.longest);
        let f = s.flattest.unwrap();
        assert!((f.fit.slope + 1.9).abs() < 1e-6);
    }

    #[test]
    fn the_flattest_window_is_the_one_of_smallest_slope_not_the_noisiest() {
        // a well-measured shoulder of slope -0.5 over two octaves, wiggling by 3% on
        // 1% errors (not straight), then a steeper decay of slope -1.5 known to 10%
        let shoulder = |x: f64| x.powf(-0.5) * (1.0 + 0.03 * (3.0 * x.ln()).sin());
        let mut pts = curve(shoulder, 8.0, 2.0, 0.01);
        let end = pts.last().unwrap().x();
        let y_end = shoulder(end);
        pts.extend(curve(|x| x, 8.0, 2.0, 0.1).into_iter().skip(1).map(|p| {
            let x = end * p.x() / 16.0;
            let y = y_end * (x / end).powf(-1.5);
            LogPoint::new(x, y, 0.1 * y)
        }));
        let s = scan(&pts, &FlatRule::default());
        assert!(s.longest.is_none(), "{:?}", s.longest);
        let f = s.flattest.unwrap();
        assert!(f.x_hi <= end * 1.2, "{f:?}");
        assert!((f.fit.slope + 0.5).abs() < 0.2, "{f:?}");
    }

    #[test]
    fn a_short_noisy_window_is_not_resolved() {
        // four points over half an octave with 30% errors: slope error far above 0.25
        let pts = curve(|_| 1.0, 8.0, 0.375, 0.3);
        assert_eq!(pts.len(), 4);
        assert!(scan(&pts, &FlatRule::default()).longest.is_none());
        // the same points known to 1% make a flat window
        let pts = curve(|_| 1.0, 8.0, 0.375, 0.01);
        assert!(scan(&pts, &FlatRule::default()).longest.is_some());
    }
}

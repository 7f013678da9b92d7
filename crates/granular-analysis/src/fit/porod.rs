//! Measurements on the correlation tables: the length scale `L(t)` of a field (where
//! `C(r,t)` falls to half its value at `r = 0` for the velocity, its first zero for the
//! density and occupation: [`length`]), the cusp exponent of `C` at small `r/L`, the white-noise
//! floor and the power-law tail of `S(k)` fitted together, and the time at which a
//! curve crosses a level for good. Definitions and choices: `docs/correlations.md`.
//!
//! ```
//! use granular_analysis::data::correlations::BinnedRow;
//! use granular_analysis::fit::porod::{cusp_fit, floor_tail};
//! let row = |x: f64, y: f64| BinnedRow { t: 1.0, lo: x, hi: x, x, mean: y, stderr: 1e-3 * y.abs().max(1e-3), count: 8.0 };
//! // a linear cusp: C(r) = 1 - r/100
//! let c: Vec<BinnedRow> = (0..40).map(|r| row(f64::from(r), 1.0 - f64::from(r) / 100.0)).collect();
//! assert!((cusp_fit(&c, 1.0, 30.0).unwrap().slope - 1.0).abs() < 1e-9);
//! // a floor 0.1 under a k^-2 tail
//! let s: Vec<BinnedRow> = (1..60).map(|q| { let k = 0.05 * f64::from(q); row(k, 0.1 + 0.02 * k.powi(-2)) }).collect();
//! let f = floor_tail(&s, 0.1, 3.0).unwrap();
//! assert!((f.theta - 2.0).abs() < 1e-3 && (f.floor - 0.1).abs() < 1e-4);
//! ```

use crate::data::correlations::{BinnedRow, BinnedRows, Field};
use crate::data::{Curve, Sample};
use crate::fit::{self, LineFit, LogPoint};

/// The first crossing of `level` by `C(r)` from above (rows sorted by lag): linear
/// interpolation between the last row above it and the first at or below it, with the
/// standard deviation propagated from the two rows' errors through the local slope.
/// Returns the crossing, its standard deviation and that slope.
fn first_crossing(rows: &[BinnedRow], level: f64) -> Option<(f64, f64, f64)> {
    rows.windows(2).find(|w| w[1].mean <= level).map(|w| {
        let (a, b) = (w[0], w[1]);
        let f = (a.mean - level) / (a.mean - b.mean);
        let x = a.x + f * (b.x - a.x);
        let slope = (b.mean - a.mean) / (b.x - a.x);
        let sd = ((1.0 - f) * a.stderr).hypot(f * b.stderr) / slope.abs();
        (x, sd, slope)
    })
}

/// The first zero of `C(r)` (rows sorted by lag, the first at `r = 0`). `None` when
/// `C(0) <= 0` or `C` stays positive.
#[must_use]
pub fn first_zero(rows: &[BinnedRow]) -> Option<(f64, f64)> {
    if rows.first()?.mean <= 0.0 {
        return None;
    }
    first_crossing(rows, 0.0).map(|(x, sd, _)| (x, sd))
}

/// The half-height length: where `C(r)` first falls to `C(0) / 2` (rows sorted by
/// lag, the first at `r = 0`); the error of `C(0)` enters through the level. `None`
/// when `C(0) <= 0` or `C` stays above half.
#[must_use]
pub fn half_height(rows: &[BinnedRow]) -> Option<(f64, f64)> {
    let c0 = rows.first().filter(|r| r.x == 0.0 && r.mean > 0.0)?;
    let (x, sd, slope) = first_crossing(rows, 0.5 * c0.mean)?;
    Some((x, sd.hypot(0.5 * c0.stderr / slope.abs())))
}

/// `L` of `field` from its `C(r)` at one time. The velocity field's `C_v` falls
/// linearly from `r = 0` and approaches zero tangentially (within its noise over a
/// range of lags at late times), so its first zero jumps between crossings: its `L` is
/// the half-height length. The occupation and density fields' `C(0)` carries the
/// white-noise floor's spike (up to a fifth of it after `t1`), which would bias a
/// half-height, while their first zero is a clean crossing: their `L` is the first
/// zero. `docs/correlations.md` compares the two on the velocity field.
#[must_use]
pub fn length(field: Field, rows: &[BinnedRow]) -> Option<(f64, f64)> {
    match field {
        Field::Velocity => half_height(rows),
        Field::Density | Field::Occupation => first_zero(rows),
    }
}

/// How [`length`] defines `L` for `field`, for reports.
#[must_use]
pub fn length_rule(field: Field) -> &'static str {
    match field {
        Field::Velocity => "half-height of C: C(L) = C(0)/2",
        Field::Density | Field::Occupation => "first zero of C",
    }
}

/// `L(t)` of `field` ([`length`]) at every time of its correlation table, as a time
/// series (`count` = realizations).
#[must_use]
pub fn length_curve(c: &BinnedRows, field: Field) -> Curve {
    c.times()
        .into_iter()
        .filter_map(|t| {
            let rows = c.at(t);
            let (l, sd) = length(field, &rows)?;
            Some(Sample {
                x: t,
                mean: l,
                stderr: sd,
                count: rows[0].count,
            })
        })
        .collect()
}

/// The cusp exponent at one time: the weighted power-law fit of `C(0) - C(r)` against
/// `r` over the rows with `lo <= r <= hi` (`r > 0`); its slope is the exponent (1 for
/// the Porod law). Point errors combine the two rows' errors as if independent (an
/// overestimate: they are positively correlated); the jackknife gives the real error.
#[must_use]
pub fn cusp_fit(rows: &[BinnedRow], lo: f64, hi: f64) -> Option<LineFit> {
    let c0 = rows.first().filter(|r| r.x == 0.0)?;
    let pts: Vec<LogPoint> = rows
        .iter()
        .filter(|r| r.x > 0.0 && r.x >= lo * (1.0 - 1e-9) && r.x <= hi * (1.0 + 1e-9))
        .filter(|r| c0.mean - r.mean > 0.0)
        .map(|r| LogPoint::new(r.x, c0.mean - r.mean, c0.stderr.hypot(r.stderr)))
        .collect();
    if pts.len() < 3 {
        return None;
    }
    fit::wls(&pts)
}

/// `S(k) = F + A k^-theta` fitted by weighted least squares over `lo <= k <= hi`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FloorTail {
    /// The white-noise floor `F`.
    pub floor: f64,
    /// Its standard error (at fixed `theta`).
    pub floor_se: f64,
    /// The tail amplitude `A`.
    pub amplitude: f64,
    /// The tail exponent `theta` (2 for the Porod law).
    pub theta: f64,
    /// Its standard error (`chi2` curvature, scaled by `chi2/dof` when above 1).
    pub theta_se: f64,
    /// `chi2/dof` at the minimum.
    pub chi2_dof: f64,
    /// Points fitted.
    pub points: usize,
    /// Whether the minimum lies at the edge of the `theta` search range.
    pub at_edge: bool,
}

/// Search range of the tail exponent.
pub const THETA_RANGE: (f64, f64) = (0.1, 6.0);

/// Weighted linear least squares of `y = F + A x` (x = `k^-theta`): `(F, A, chi2, se_F)`.
fn floor_amp(pts: &[(f64, f64, f64)], theta: f64) -> Option<(f64, f64, f64, f64)> {
    let (mut s, mut sx, mut sy, mut sxx, mut sxy) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for &(k, y, e) in pts {
        let w = 1.0 / (e * e);
        let x = k.powf(-theta);
        s += w;
        sx += w * x;
        sy += w * y;
        sxx += w * x * x;
        sxy += w * x * y;
    }
    let det = s * sxx - sx * sx;
    if det.abs() <= f64::EPSILON * s * sxx {
        return None;
    }
    let a = (s * sxy - sx * sy) / det;
    let f = (sy - a * sx) / s;
    let chi2 = pts
        .iter()
        .map(|&(k, y, e)| ((y - f - a * k.powf(-theta)) / e).powi(2))
        .sum();
    Some((f, a, chi2, (sxx / det).sqrt()))
}

/// Fits `S(k) = F + A k^-theta` over the rows with `lo <= k <= hi` (at least five, all
/// with a positive standard error): `theta` by a grid search over [`THETA_RANGE`] in
/// steps of 0.005 with a parabola through the best three, `F` and `A` linear at each
/// `theta`. The floor is the `k`-independent white noise of the field on the grid
/// (for a field of points it is the whole large-`k` spectrum); the tail above it is
/// what the Porod law speaks of.
#[must_use]
pub fn floor_tail(rows: &[BinnedRow], lo: f64, hi: f64) -> Option<FloorTail> {
    floor_power(rows, lo, hi, THETA_RANGE)
}

/// Search range of the cusp exponent with a free constant.
pub const CUSP_RANGE: (f64, f64) = (0.05, 3.0);

/// The cusp exponent with the floor separated: `C(r) = c - a r^alpha` fitted over the
/// rows with `lo <= r <= hi` (`r > 0`, at least five), `c` free. The `r = 0` row is not
/// used: a white-noise floor `F` in `S` is a spike `F` at `r = 0` alone in `C`, which a
/// plain fit of `C(0) - C(r)` reads as a flatter cusp. Returns the fit with `theta` =
/// `alpha`, `floor` = `c` and `amplitude` = `a`.
#[must_use]
pub fn cusp_free(rows: &[BinnedRow], lo: f64, hi: f64) -> Option<FloorTail> {
    let pos: Vec<BinnedRow> = rows.iter().copied().filter(|r| r.x > 0.0).collect();
    let mut f = floor_power(&pos, lo, hi, (-CUSP_RANGE.1, -CUSP_RANGE.0))?;
    f.theta = -f.theta;
    f.amplitude = -f.amplitude;
    Some(f)
}

/// `y = F + A x^-theta` over `lo <= x <= hi`, `theta` searched in `range`.
fn floor_power(rows: &[BinnedRow], lo: f64, hi: f64, range: (f64, f64)) -> Option<FloorTail> {
    let pts: Vec<(f64, f64, f64)> = rows
        .iter()
        .filter(|r| r.x >= lo * (1.0 - 1e-9) && r.x <= hi * (1.0 + 1e-9))
        .filter(|r| r.x > 0.0 && r.stderr.is_finite() && r.stderr > 0.0 && r.mean.is_finite())
        .map(|r| (r.x, r.mean, r.stderr))
        .collect();
    if pts.len() < 5 {
        return None;
    }
    let step = 0.005;
    let n = ((range.1 - range.0) / step).round() as usize;
    let grid: Vec<(f64, f64)> = (0..=n)
        .filter_map(|i| {
            let th = range.0 + step * i as f64;
            floor_amp(&pts, th).map(|(_, _, c, _)| (th, c))
        })
        .collect();
    let (ib, _) = grid
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.1.total_cmp(&b.1.1))?;
    let at_edge = ib == 0 || ib + 1 == grid.len();
    let (theta, curv) = if at_edge {
        (grid[ib].0, f64::NAN)
    } else {
        let (c0, c1, c2) = (grid[ib - 1].1, grid[ib].1, grid[ib + 1].1);
        let d2 = (c0 - 2.0 * c1 + c2) / (step * step);
        let shift = if d2 > 0.0 {
            0.5 * step * (c0 - c2) / (c0 - 2.0 * c1 + c2)
        } else {
            0.0
        };
        (grid[ib].0 + shift, d2)
    };
    let (floor, amplitude, chi2, floor_se) = floor_amp(&pts, theta)?;
    let dof = pts.len() - 3;
    let chi2_dof = chi2 / dof as f64;
    // Delta chi2 = 1: se^2 = 2 / chi2''
    let theta_se = (2.0 / curv).sqrt() * chi2_dof.max(1.0).sqrt();
    Some(FloorTail {
        floor,
        floor_se: floor_se * chi2_dof.max(1.0).sqrt(),
        amplitude,
        theta,
        theta_se: if theta_se.is_finite() {
            theta_se
        } else {
            f64::NAN
        },
        chi2_dof,
        points: pts.len(),
        at_edge,
    })
}

/// Where between its two bracketing observation times a crossing is placed: the
/// observations are discrete, and the crossing lies somewhere between the last time on
/// the wrong side of the level and the next.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum CrossingRule {
    /// Log-log interpolation between the two (the nominal rule).
    #[default]
    LogLog,
    /// The last observation time on the wrong side of the level.
    Before,
    /// The first observation time after which the curve stays on the right side.
    After,
}

/// The time after which `y(t) > level` at every later time (`rising`) or `y(t) <
/// level` (falling), log-log interpolated between the two times around the last
/// crossing, with the standard deviation of `ln t` from the two points' errors through
/// the local slope. `None` when the curve ends on the wrong side or never crosses.
#[must_use]
pub fn crossing(curve: &[Sample], level: f64, rising: bool) -> Option<(f64, f64)> {
    crossing_by(curve, level, rising, CrossingRule::LogLog)
}

/// [`crossing`] with the crossing placed by `rule` inside its bracket; the standard
/// deviation of `ln t` is the interpolation's in every case (a bracket end moves with
/// the data only when the last crossing moves to another bracket).
#[must_use]
pub fn crossing_by(
    curve: &[Sample],
    level: f64,
    rising: bool,
    rule: CrossingRule,
) -> Option<(f64, f64)> {
    let above = |s: &Sample| {
        if rising {
            s.mean > level
        } else {
            s.mean < level
        }
    };
    let pts: Vec<&Sample> = curve.iter().filter(|s| s.mean > 0.0).collect();
    if !above(pts.last()?) {
        return None;
    }
    let k = pts.iter().rposition(|s| !above(s))?;
    let (a, b) = (pts[k], pts[k + 1]);
    let (la, lb) = (a.mean.ln(), b.mean.ln());
    let f = (level.ln() - la) / (lb - la);
    let (ta, tb) = (a.x.ln(), b.x.ln());
    let slope = (lb - la) / (tb - ta);
    let sd_ly = ((1.0 - f) * a.stderr / a.mean).hypot(f * b.stderr / b.mean);
    let t = match rule {
        CrossingRule::LogLog => (ta + f * (tb - ta)).exp(),
        CrossingRule::Before => a.x,
        CrossingRule::After => b.x,
    };
    Some((t, sd_ly / slope.abs()))
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    fn row(x: f64, y: f64, e: f64) -> BinnedRow {
        BinnedRow {
            t: 1.0,
            lo: x,
            hi: x,
            x,
            mean: y,
            stderr: e,
            count: 8.0,
        }
    }

    /// `L(t) = 0.5 t^(1/2)` crosses 3 at `t = 36` exactly; observed at 8 times per
    /// octave, log-log interpolation finds it, and the bracket ends lie on either side
    /// within one step (a factor `2^(1/8)`).
    #[test]
    fn a_crossing_is_found_and_bracketed_by_its_observation_times() {
        let curve: Vec<Sample> = (0..80)
            .map(|i| {
                let t = 2f64.powf(f64::from(i) / 8.0);
                Sample {
                    x: t,
                    mean: 0.5 * t.sqrt(),
                    stderr: 0.01,
                    count: 8.0,
                }
            })
            .collect();
        let (t, sd) = crossing(&curve, 3.0, true).unwrap();
        assert!((t - 36.0).abs() < 1e-9, "{t}");
        // sd of ln t: the two points' relative errors (about 0.01/3), weighted by the
        // interpolation and added in quadrature, through the slope 1/2
        let one = 2.0 * 0.01 / 3.0;
        assert!(sd > one / 2f64.sqrt() * 0.95 && sd < one * 1.05, "{sd}");
        let (lo, _) = crossing_by(&curve, 3.0, true, CrossingRule::Before).unwrap();
        let (hi, _) = crossing_by(&curve, 3.0, true, CrossingRule::After).unwrap();
        let step = 2f64.powf(1.0 / 8.0);
        assert!(lo < 36.0 && 36.0 < hi, "{lo} {hi}");
        assert!((hi / lo - step).abs() < 1e-12);
        // on a curve that is not a power law the interpolation misses the crossing
        // by less than the bracket: L = 3 + (t - 36)/10 is linear in t
        let bent: Vec<Sample> = curve
            .iter()
            .map(|s| Sample {
                mean: 3.0 + (s.x - 36.0) / 10.0,
                ..*s
            })
            .collect();
        let (t, _) = crossing(&bent, 3.0, true).unwrap();
        let (lo, _) = crossing_by(&bent, 3.0, true, CrossingRule::Before).unwrap();
        let (hi, _) = crossing_by(&bent, 3.0, true, CrossingRule::After).unwrap();
        assert!(t != 36.0 && (t - 36.0).abs() < (hi - lo));
        assert!(lo < 36.0 && 36.0 < hi);
        // a curve that falls back below the level: the last crossing counts
        let mut back = curve.clone();
        back[60].mean = 1.0;
        let (t, _) = crossing(&back, 3.0, true).unwrap();
        assert!(t > back[60].x && t < back[61].x);
    }

    #[test]
    fn first_zero_interpolates_between_the_rows_around_it() {
        let rows = [row(0.0, 1.0, 0.1), row(1.0, 0.5, 0.1), row(2.0, -0.5, 0.1)];
        let (x, sd) = first_zero(&rows).unwrap();
        assert!((x - 1.5).abs() < 1e-12);
        // f = 1/2: sd = hypot(0.05, 0.05) / 1
        assert!((sd - 0.05f64.hypot(0.05)).abs() < 1e-12);
        assert!(first_zero(&rows[..2]).is_none());
        assert!(first_zero(&[row(0.0, -1.0, 0.1), row(1.0, -2.0, 0.1)]).is_none());
    }

    #[test]
    fn half_height_is_where_c_falls_to_half_of_c0() {
        // C = 1 - r/8: half at r = 4, slope -1/8
        let rows: Vec<BinnedRow> = (0..12)
            .map(|r| row(f64::from(r), 1.0 - f64::from(r) / 8.0, 0.0))
            .collect();
        assert_eq!(half_height(&rows), Some((4.0, 0.0)));
        // the error of C(0) moves the level: sd = (0.1 / 2) / (1/8)
        let mut noisy = rows.clone();
        noisy[0].stderr = 0.1;
        assert!((half_height(&noisy).unwrap().1 - 0.4).abs() < 1e-12);
        // a C that stays above half has no half-height; its first zero is used for
        // the occupation field, the half-height for the velocity
        assert!(half_height(&rows[..4]).is_none());
        assert_eq!(length(Field::Velocity, &rows), Some((4.0, 0.0)));
        assert_eq!(length(Field::Occupation, &rows), Some((8.0, 0.0)));
    }

    #[test]
    fn half_height_does_not_jump_where_c_grazes_zero() {
        // C falls to 0.01 at r = 25, stays there and crosses zero for good at r = 41:
        // a noise-sized dip near r = 25 moves the first zero, not the half-height
        let c = |r: f64, dip: f64| {
            let base = if r < 25.0 {
                (1.0 - r / 25.0).powi(2)
            } else {
                0.0
            };
            let late = if r > 40.0 { (r - 40.0) / 100.0 } else { 0.0 };
            base + 0.01 - late - dip * (-(r - 25.0).powi(2) / 4.0).exp()
        };
        let rows = |dip: f64| -> Vec<BinnedRow> {
            (0..60)
                .map(|r| row(f64::from(r), c(f64::from(r), dip), 1e-3))
                .collect()
        };
        let (z0, _) = first_zero(&rows(0.0)).unwrap();
        let (z1, _) = first_zero(&rows(0.02)).unwrap();
        assert!(z0 > 40.0 && z1 < 25.0, "{z0} {z1}");
        let (h0, _) = half_height(&rows(0.0)).unwrap();
        let (h1, _) = half_height(&rows(0.02)).unwrap();
        assert!((h0 - h1).abs() < 1e-9, "{h0} {h1}");
    }

    #[test]
    fn cusp_fit_reads_a_smaller_exponent() {
        let rows: Vec<BinnedRow> = (0..50)
            .map(|r| {
                let x = f64::from(r);
                row(x, 2.0 - 0.1 * x.sqrt(), 1e-4)
            })
            .collect();
        let f = cusp_fit(&rows, 1.0, 40.0).unwrap();
        assert!((f.slope - 0.5).abs() < 1e-9);
        // no r = 0 row: no cusp
        assert!(cusp_fit(&rows[1..], 1.0, 40.0).is_none());
    }

    #[test]
    fn floor_tail_separates_a_floor_from_a_slower_tail() {
        // a plain power-law fit over kL in [5, 60] of 0.05 + k^-1.5 reads about -0.9
        let s: Vec<BinnedRow> = (1..80)
            .map(|q| {
                let k = 0.1 * f64::from(q);
                let y = 0.05 + 0.03 * k.powf(-1.5);
                row(k, y, 1e-3 * y)
            })
            .collect();
        let f = floor_tail(&s, 0.2, 8.0).unwrap();
        assert!((f.theta - 1.5).abs() < 1e-3, "{f:?}");
        assert!((f.floor - 0.05).abs() < 1e-5);
        assert!((f.amplitude - 0.03).abs() < 1e-5);
        assert!(!f.at_edge && f.theta_se > 0.0 && f.theta_se < 0.01);
    }

    #[test]
    fn cusp_free_ignores_the_spike_at_r_zero() {
        // C(r) = 1 - 0.01 r for r > 0 under a spike of 0.5 at r = 0: a plain fit of
        // C(0) - C(r) reads a flat cusp, the free constant recovers the line
        let rows: Vec<BinnedRow> = (0..40)
            .map(|r| {
                let x = f64::from(r);
                let y = if r == 0 { 1.5 } else { 1.0 - 0.01 * x };
                row(x, y, 1e-4)
            })
            .collect();
        let naive = cusp_fit(&rows, 1.0, 20.0).unwrap().slope;
        assert!(naive < 0.5, "{naive}");
        let f = cusp_free(&rows, 1.0, 20.0).unwrap();
        assert!((f.theta - 1.0).abs() < 1e-3, "{f:?}");
        assert!((f.floor - 1.0).abs() < 1e-4 && (f.amplitude - 0.01).abs() < 1e-5);
    }

    #[test]
    fn crossing_is_the_last_passage_of_the_level() {
        let s = |x: f64, y: f64| Sample {
            x,
            mean: y,
            stderr: 0.01 * y,
            count: 8.0,
        };
        // 1, 3, 1.5, 2, 8 at t = 1, 2, 4, 8, 16: above 2.5 for good from between 8 and 16
        let c = [
            s(1.0, 1.0),
            s(2.0, 3.0),
            s(4.0, 1.5),
            s(8.0, 2.0),
            s(16.0, 8.0),
        ];
        let (t, sd) = crossing(&c, 4.0, true).unwrap();
        // ln 4 = ln 2 + f (ln 8 - ln 2): f = 1/2, t = sqrt(8 * 16)
        assert!((t - 128f64.sqrt()).abs() < 1e-9);
        assert!(sd > 0.0);
        assert!(crossing(&c, 10.0, true).is_none());
        assert!(crossing(&c, 0.5, false).is_none());
    }
}

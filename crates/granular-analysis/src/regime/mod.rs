//! The regime layer: where the scaling forms of the paper may be fitted, and where
//! they may not, located by stated rules on the data.
//!
//! [`config`] holds the knobs of every rule and estimator ([`AnalysisConfig`]);
//! [`series`] picks the series a rule or an estimate reads (a quantity at one size,
//! exact or binned; the usable points of a curve); [`rules`] are the rules below.
//!
//! Every exponent of SPEC §4 belongs to one regime of the `(t, m)` plane, and the fit
//! ranges and collapse regions of [`crate::estimate`] are the parts of the data inside
//! it. The boundaries are measured from the data, never typed in:
//!
//! - **Compact clusters**, `t >= t_c(m)` ([`rules::coherence_time`]). At early times the
//!   coarse-grained "clusters" are chance groupings of particles in neighbouring boxes:
//!   their internal velocity spread is as large as their centre-of-mass motion
//!   (`sigma >= <u_c^2>`), and `sigma` follows the cooling of the whole gas, not the
//!   power law of compact clusters. The paper: "when `sigma` is much smaller than
//!   `u_c^2`, then the cluster is compact". `t_c(m)` is the time after which
//!   `<sigma>(m,t) < <u_c^2>(m,t)` holds at every later observation (the threshold is
//!   [`AnalysisConfig::coherence_ratio`], default 1/2). The global
//!   `t_c` of the report is `t_c(m_ref)` at the first reference size (`m_ref = 19`):
//!   it ends the early transient (homogeneous cooling and the formation of clusters)
//!   for every quantity that is not resolved in `m`.
//! - **Velocity fluctuations of order `delta^2`**, the crossover `t1(delta, m)`
//!   ([`falls_below`], [`rules::crossover_time`]): the time after which `<sigma>(m,t) < delta^2` for good. Power
//!   laws of `sigma` and `sigma_max` are fitted before it.
//! - **Fragmenting sizes**, `m < m*(t, delta)` ([`crossover_size`], [`rules::fragmenting_size`]): the same line of
//!   the `(t, m)` plane read at fixed `t`: the size above which `<sigma>(m,t) > delta^2`
//!   holds at every larger size (the paper's `m* ~ delta^{2/x2} t^{x1/x2}` solves
//!   `m^{x2} t^{-x1} ~ delta^2`). When `sigma < delta^2` at every resolved size, `m*`
//!   lies beyond the data and is *unresolved*; such times give no large-m region.
//! - **Fragmentation products**, `m < m_x(t, delta)`
//!   ([`rules::excess_size`]): the sizes at which `N(m,t)` exceeds twice the exact
//!   sticky-gas aggregate distribution `t^{-4/3} f(m/t^{2/3})` (computed, not fitted).
//!   At late times `sigma` falls below `delta^2` even for clusters far larger than the
//!   sticky mass scale while the size distribution there is still that of the sticky
//!   gas (the paper: "for fixed time, `N(m,t)` for large masses has no dependence on
//!   `delta`"); the small-m region is the smaller of `m*/2` and `m_x`. The sticky curve
//!   only bounds the small-m region; the large-m collapse, which tests the sticky
//!   scaling, is not selected by agreement with it.
//!
//! "For good" makes the rules robust to a single noisy point: a crossing is the last
//! one, after which the series stays on the other side.

pub mod config;
pub mod rules;
pub mod series;

pub use config::{AnalysisConfig, CrossingRule, RiseRule, T1Rule};

use crate::data::{BinRow, BinnedTable, CaseData, same};
use crate::fit::LogPoint;

/// Where a monotone-in-trend series crosses a level, "for good".
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Crossing {
    /// At this abscissa (log-log interpolation between the bracketing points), with the
    /// standard error of its logarithm from the errors of the bracketing points.
    At {
        /// The crossing abscissa.
        x: f64,
        /// Standard error of `ln x`.
        sd_ln: f64,
    },
    /// Already on the far side at the first usable point (at this abscissa).
    Before(f64),
    /// Still on the near side at the last usable point (at this abscissa).
    Never(f64),
    /// No usable points.
    NoData,
}

impl Crossing {
    /// The crossing abscissa when it was resolved.
    #[must_use]
    pub fn at(&self) -> Option<f64> {
        match self {
            Crossing::At { x, .. } => Some(*x),
            _ => None,
        }
    }
}

fn interpolate(a: &LogPoint, b: &LogPoint, l: f64) -> Crossing {
    let f = (l - a.ly) / (b.ly - a.ly);
    let lx = a.lx + f * (b.lx - a.lx);
    let slope = (b.ly - a.ly) / (b.lx - a.lx);
    let sd_y = ((1.0 - f).powi(2) * a.sd.powi(2) + f * f * b.sd.powi(2)).sqrt();
    let sd_ln = if sd_y.is_finite() && slope != 0.0 {
        sd_y / slope.abs()
    } else {
        f64::NAN
    };
    Crossing::At { x: lx.exp(), sd_ln }
}

/// Where the points (sorted by `x`) fall below `level` for good: the last downward
/// crossing after which every point is below.
#[must_use]
pub fn falls_below(points: &[LogPoint], level: f64) -> Crossing {
    crossing(points, level.ln(), true)
}

/// Where the points (sorted by `x`) rise above `level` for good: the last upward
/// crossing after which every point is above.
#[must_use]
pub fn rises_above(points: &[LogPoint], level: f64) -> Crossing {
    crossing(points, level.ln(), false)
}

fn crossing(points: &[LogPoint], l: f64, falling: bool) -> Crossing {
    let far = |p: &LogPoint| if falling { p.ly < l } else { p.ly >= l };
    let (Some(first), Some(last)) = (points.first(), points.last()) else {
        return Crossing::NoData;
    };
    if !far(last) {
        return Crossing::Never(last.x());
    }
    // the last point on the near side
    match points.iter().rposition(|p| !far(p)) {
        None => Crossing::Before(first.x()),
        Some(i) => interpolate(&points[i], &points[i + 1], l),
    }
}

/// The least factor by which a rate must rise above its minimum to count as a rise.
pub const RISE_FACTOR: f64 = 3.0;

/// Where a rate that falls or stays low and then rises (a fragmentation rate) rises
/// for good: from its minimum to its largest later value, the last upward crossing of
/// their geometric mean (log-log interpolation). An early transient above the later
/// rate does not count. `NoData` with fewer than three points or when the later
/// maximum is less than [`RISE_FACTOR`] times the minimum.
#[must_use]
pub fn rise_time(points: &[LogPoint]) -> Crossing {
    let Some((imin, imax)) = rise_extent(points) else {
        return Crossing::NoData;
    };
    let (lmin, lmax) = (points[imin].ly, points[imax].ly);
    crossing(&points[imin..=imax], 0.5 * (lmin + lmax), false)
}

/// The rise of a rate: the index of its minimum and of its largest later value, when
/// there are at least three points and the latter is at least [`RISE_FACTOR`] times
/// the former.
fn rise_extent(points: &[LogPoint]) -> Option<(usize, usize)> {
    if points.len() < 3 {
        return None;
    }
    let imin = (0..points.len()).min_by(|&i, &j| points[i].ly.total_cmp(&points[j].ly))?;
    let imax = (imin..points.len()).max_by(|&i, &j| points[i].ly.total_cmp(&points[j].ly))?;
    let rise = points[imax].ly - points[imin].ly;
    (imax != imin && rise.is_finite() && rise >= RISE_FACTOR.ln()).then_some((imin, imax))
}

/// Where a rate that falls or stays low and then rises starts to rise: its minimum
/// before the largest later value (as [`rise_time`] finds them), located as the vertex
/// of the parabola in `ln y` vs `ln x` through the lowest point and its two neighbours
/// (kept within them), with the standard error of `ln x` from the three points' errors.
/// `Before` when the lowest point is the first (the rise starts at or before the data),
/// `NoData` as for [`rise_time`].
#[must_use]
pub fn rise_onset(points: &[LogPoint]) -> Crossing {
    let Some((imin, _)) = rise_extent(points) else {
        return Crossing::NoData;
    };
    if imin == 0 {
        return Crossing::Before(points[0].x());
    }
    let (a, b, c) = (&points[imin - 1], &points[imin], &points[imin + 1]);
    let vertex = |ya: f64, yb: f64, yc: f64| -> f64 {
        // the parabola through (a.lx, ya), (b.lx, yb), (c.lx, yc): its vertex
        let (d1, d2) = (b.lx - a.lx, c.lx - b.lx);
        let (s1, s2) = ((yb - ya) / d1, (yc - yb) / d2);
        let curvature = (s2 - s1) / (d1 + d2);
        if curvature <= 0.0 {
            return b.lx;
        }
        (0.5 * (a.lx + b.lx) - s1 / (2.0 * curvature)).clamp(a.lx, c.lx)
    };
    let lx = vertex(a.ly, b.ly, c.ly);
    // the spread of the vertex under one-sigma moves of each point, in quadrature
    let moves = [
        vertex(a.ly + a.sd, b.ly, c.ly) - lx,
        vertex(a.ly, b.ly + b.sd, c.ly) - lx,
        vertex(a.ly, b.ly, c.ly + c.sd) - lx,
    ];
    let sd_ln = moves.iter().map(|m| m * m).sum::<f64>().sqrt();
    Crossing::At { x: lx.exp(), sd_ln }
}

/// The points of `a` divided by those of `b` at the same abscissa (`ln a - ln b`).
#[must_use]
pub fn ratio(a: &[LogPoint], b: &[LogPoint]) -> Vec<LogPoint> {
    a.iter()
        .filter_map(|p| {
            let q = b.iter().find(|q| (q.lx - p.lx).abs() < 1e-9)?;
            Some(LogPoint {
                lx: p.lx,
                ly: p.ly - q.ly,
                sd: (p.sd.powi(2) + q.sd.powi(2)).sqrt(),
            })
        })
        .collect()
}

/// The coherence time `t_c(m)` from the `sigma` and `<u_c^2>` time series of one size
/// (usable points, sorted by `t`): where `sigma / <u_c^2>` falls below `threshold` for
/// good (module docs).
#[must_use]
pub fn coherence_crossing(sigma: &[LogPoint], uc2: &[LogPoint], threshold: f64) -> Crossing {
    falls_below(&ratio(sigma, uc2), threshold)
}

/// The rows of a binned table at time `t`, sorted by `m_lo`.
#[must_use]
pub fn bins_at(table: &BinnedTable, t: f64) -> Vec<BinRow> {
    let mut v: Vec<BinRow> = table
        .rows
        .iter()
        .copied()
        .filter(|r| same(r.t, t))
        .collect();
    v.sort_by(|a, b| a.m_lo.total_cmp(&b.m_lo));
    v
}

/// The crossover size `m*(t, delta)` of a case at time `t` (module docs), from the
/// binned `<sigma>` (exact sizes without it), using sizes with at least `min_count`
/// clusters. `Crossing::Before` means every size is above `delta^2` (no fragmenting
/// sizes, `m* = 0`), `Crossing::Never` that every size is below (`m*` unresolved).
#[must_use]
pub fn crossover_size(case: &CaseData, t: f64, min_count: f64) -> Crossing {
    let Some(delta) = case.delta() else {
        return Crossing::NoData;
    };
    let mut pts: Vec<LogPoint> = match (&case.sigma_binned, &case.sigma) {
        (Some(b), _) if !bins_at(b, t).is_empty() => bins_at(b, t)
            .iter()
            .filter(|r| r.count >= min_count && r.mean > 0.0 && r.mean.is_finite())
            .map(|r| LogPoint::new(bin_size(r), r.mean, r.stderr))
            .collect(),
        (_, Some(s)) => s
            .at_time(t)
            .iter()
            .filter(|s| s.usable(min_count))
            .map(LogPoint::from_sample)
            .collect(),
        _ => Vec::new(),
    };
    pts.sort_by(|a, b| a.lx.total_cmp(&b.lx));
    rises_above(&pts, delta * delta)
}

/// The representative size of a bin: its cluster-weighted mean size, or the geometric
/// centre when that is missing.
#[must_use]
pub fn bin_size(r: &BinRow) -> f64 {
    if r.m_mean.is_finite() && r.m_mean > 0.0 {
        r.m_mean
    } else {
        (r.m_lo.max(1.0) * r.m_hi.max(1.0)).sqrt()
    }
}

/// The largest size up to which the clusters at time `t` are compact: scanning the
/// bins upwards from `from`, the upper end of the last bin before the first one with
/// `sigma / <u_c^2> >= threshold` (bins with fewer than `min_count` clusters end the
/// scan). `None` without binned `sigma` and `<u_c^2>` at `t`.
#[must_use]
pub fn compact_up_to(
    case: &CaseData,
    t: f64,
    from: f64,
    threshold: f64,
    min_count: f64,
) -> Option<f64> {
    let (Some(sb), Some(ub)) = (&case.sigma_binned, &case.uc2_binned) else {
        return None;
    };
    let s = bins_at(sb, t);
    let u = bins_at(ub, t);
    if s.is_empty() || u.is_empty() {
        return None;
    }
    let mut hi = from;
    for r in s.iter().filter(|r| r.m_hi >= from) {
        if r.count < min_count {
            break;
        }
        let Some(q) = u.iter().find(|q| same(q.m_lo, r.m_lo)) else {
            break;
        };
        if q.mean <= 0.0 || q.mean.is_nan() || r.mean / q.mean >= threshold {
            break;
        }
        hi = r.m_hi;
    }
    Some(hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pts(ys: &[f64]) -> Vec<LogPoint> {
        ys.iter()
            .enumerate()
            .map(|(i, &y)| LogPoint::new(2f64.powi(i as i32), y, 0.01 * y))
            .collect()
    }

    #[test]
    fn a_rate_rises_where_it_passes_the_geometric_mean_of_its_extremes() {
        // flat at 1e-4, a blip to 1e-2 at x = 2 and back, then rises for good to 1e-2
        // between x = 16 and 32: the level is 1e-3, crossed upward for good at 16 sqrt(2)
        let p = pts(&[1e-4, 1e-2, 1e-4, 1e-4, 1e-4, 1e-2, 1e-2]);
        match rise_time(&p) {
            Crossing::At { x, .. } => assert!((x - 16.0 * 2f64.sqrt()).abs() < 1e-9, "{x}"),
            c => panic!("{c:?}"),
        }
        // a rate that only falls has no rise
        assert!(matches!(
            rise_time(&pts(&[1e-2, 1e-3, 1e-4])),
            Crossing::NoData
        ));
    }

    #[test]
    fn crossing_for_good_ignores_an_early_dip() {
        // dips below 1 at x = 2, comes back, falls below for good between 8 and 16
        let p = pts(&[4.0, 0.9, 3.0, 2.0, 0.5, 0.2]);
        match falls_below(&p, 1.0) {
            Crossing::At { x, .. } => assert!(x > 8.0 && x < 16.0, "{x}"),
            c => panic!("{c:?}"),
        }
        assert_eq!(falls_below(&pts(&[0.5, 0.2]), 1.0), Crossing::Before(1.0));
        assert_eq!(falls_below(&pts(&[4.0, 2.0]), 1.0), Crossing::Never(2.0));
        match rises_above(&pts(&[0.1, 2.0, 0.5, 3.0, 9.0]), 1.0) {
            Crossing::At { x, .. } => assert!(x > 4.0 && x < 8.0, "{x}"),
            c => panic!("{c:?}"),
        }
    }

    #[test]
    fn log_interpolation_is_exact_on_a_power_law() {
        // y = x^-2 crosses 1/16 at x = 4 exactly
        let p: Vec<LogPoint> = [1.0f64, 3.0, 5.0, 9.0]
            .iter()
            .map(|&x| LogPoint::new(x, x.powi(-2), 0.01))
            .collect();
        let x = falls_below(&p, 1.0 / 16.0).at().unwrap_or(f64::NAN);
        assert!((x - 4.0).abs() < 1e-9, "{x}");
    }

    /// The onset of a rate with a known minimum: `y = (x/x0)^-1 + (x/x0)^2` has its
    /// minimum at `x = x0 2^(-1/3)`; on 8 points per octave the parabola's vertex finds
    /// it to well within the grid spacing, and the midpoint lies after it.
    #[test]
    fn the_onset_of_a_rise_is_the_minimum_of_the_rate() {
        let x0 = 300.0;
        let p: Vec<LogPoint> = (0..90)
            .map(|k| {
                let x = 2f64.powf(f64::from(k) / 8.0);
                let y = (x / x0).powi(-1) + (x / x0).powi(2);
                LogPoint::new(x, y, 0.01 * y)
            })
            .collect();
        let want = x0 * 2f64.powf(-1.0 / 3.0);
        let Crossing::At { x, sd_ln } = rise_onset(&p) else {
            panic!("no onset")
        };
        assert!((x / want - 1.0).abs() < 0.01, "onset {x} vs {want}");
        assert!(sd_ln.is_finite() && sd_ln < 0.1, "{sd_ln}");
        let mid = rise_time(&p).at().unwrap_or(f64::NAN);
        assert!(mid > 2.0 * x, "midpoint {mid} after the onset {x}");
        // a rate that rises from its first point has its onset before the data; one
        // that does not rise by a factor of 3 has none
        assert!(matches!(
            rise_onset(&pts(&[1e-4, 1e-3, 1e-2])),
            Crossing::Before(_)
        ));
        assert!(matches!(
            rise_onset(&pts(&[2e-4, 1e-4, 2e-4])),
            Crossing::NoData
        ));
    }
}

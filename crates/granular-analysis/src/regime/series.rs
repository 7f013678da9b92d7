//! Series selection: the time series of a per-size quantity at one size (exact or
//! from its logarithmic bin), the size distribution at one time, and the points of a
//! curve that may enter a fit or a collapse.
//!
//! These functions read a [`CaseData`]; what they return is measured, never tuned:
//! the choice between an exact size and its bin depends only on how many usable
//! points each has.

use std::borrow::Cow;

use serde::Serialize;

use crate::data::tables::TimeAxis;
use crate::data::{BinnedTable, CaseData, Curve, Sample, SizeTable, same};
use crate::fit::{self, LogPoint};
use crate::regime::AnalysisConfig;

/// Which per-size quantity.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Qty {
    /// `<sigma>(m,t)`.
    Sigma,
    /// `<u_c^2>(m,t)`.
    Uc2,
    /// `W_f(m,t)`.
    Frag,
}

/// Where a per-size time series came from.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "kind", content = "m", rename_all = "snake_case")]
pub enum Source {
    /// The exact size.
    Exact(f64),
    /// The logarithmic bin `[lo, hi]`.
    Bin(f64, f64),
}

impl Source {
    /// Text for legends and reasons: `m=19`, `m=16..19`.
    #[must_use]
    pub fn label(self) -> String {
        match self {
            Source::Exact(m) => format!("m={m}"),
            Source::Bin(lo, hi) if same(lo, hi) => format!("m={lo}"),
            Source::Bin(lo, hi) => format!("m={lo}..{hi}"),
        }
    }
}

pub(crate) fn tables(
    case: &CaseData,
    q: Qty,
) -> (Option<Cow<'_, SizeTable>>, Option<&BinnedTable>) {
    match q {
        Qty::Sigma => (
            case.sigma.as_ref().map(Cow::Borrowed),
            case.sigma_binned.as_ref(),
        ),
        Qty::Uc2 => (
            case.uc2.as_ref().map(Cow::Borrowed),
            case.uc2_binned.as_ref(),
        ),
        Qty::Frag => (
            case.fragmentation.as_ref().map(Cow::Borrowed).or_else(|| {
                case.transitions
                    .as_ref()
                    .map(|t| Cow::Owned(t.fragmentation()))
            }),
            case.fragmentation_binned.as_ref(),
        ),
    }
}

/// The time series of a per-size quantity at size `m` from a given source (a rate at
/// the middle of the span its row averages, [`TimeAxis::Span`]).
pub fn series_from(case: &CaseData, q: Qty, src: Source) -> Curve {
    series_on(case, q, src, TimeAxis::Span)
}

/// [`series_from`] with the abscissa of a rate on `axis` (the other quantities are at
/// their observation times on either).
pub fn series_on(case: &CaseData, q: Qty, src: Source, axis: TimeAxis) -> Curve {
    let (exact, binned) = tables(case, q);
    match src {
        Source::Exact(m) => exact.map(|t| t.at_size_on(m, axis)).unwrap_or_default(),
        Source::Bin(lo, _) => binned
            .map(|b| b.containing_on(lo, axis))
            .unwrap_or_default(),
    }
}

/// The time series of a per-size quantity at size `m` for one case: the exact size if
/// it has at least `need` points with `min_count` samples, else the logarithmic bin
/// containing `m`.
pub fn size_series(
    case: &CaseData,
    q: Qty,
    m: f64,
    min_count: f64,
    need: usize,
) -> Option<(Curve, Source)> {
    let (exact, binned) = tables(case, q);
    let count = |c: &Curve| c.iter().filter(|s| s.usable(min_count)).count();
    if let Some(t) = exact {
        let c = t.at_size(m);
        if count(&c) >= need {
            return Some((c, Source::Exact(m)));
        }
    }
    let b = binned?;
    let c = b.containing(m);
    if count(&c) < need {
        return None;
    }
    let (lo, hi) = b
        .rows
        .iter()
        .find(|r| r.m_lo <= m && m <= r.m_hi)
        .map_or((m, m), |r| (r.m_lo, r.m_hi));
    Some((c, Source::Bin(lo, hi)))
}

/// The usable points of a curve (`min_count` samples, positive mean, relative error
/// at most `max_rel_err`), in log-log coordinates sorted by `x`.
pub fn usable(c: &[Sample], cfg: &AnalysisConfig) -> Vec<LogPoint> {
    let mut v: Vec<LogPoint> = c
        .iter()
        .filter(|s| s.usable(cfg.min_count))
        .filter(|s| (s.stderr / s.mean).is_nan() || s.stderr / s.mean <= cfg.max_rel_err)
        .map(LogPoint::from_sample)
        .collect();
    v.sort_by(|a, b| a.lx.total_cmp(&b.lx));
    v
}

/// Points with `min_count` samples and a positive mean, whatever their error (for
/// locating crossovers, where a noisy point still says on which side it lies).
pub fn counted(c: &[Sample], min_count: f64) -> Vec<LogPoint> {
    fit::log_points(c, min_count)
}

/// The points at the given abscissae, within 5% (a size bin's cluster-weighted mean
/// size moves a little from replica to replica; bins are about 19% apart, times a
/// factor 2 or 1 + dt/t).
pub fn pick(points: &[LogPoint], xs: &[f64]) -> Vec<LogPoint> {
    let mut idx: Vec<usize> = xs
        .iter()
        .filter_map(|x| {
            let lx = x.ln();
            points
                .iter()
                .enumerate()
                .map(|(i, p)| (i, (p.lx - lx).abs()))
                .filter(|(_, d)| *d < 0.05)
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .map(|(i, _)| i)
        })
        .collect();
    idx.sort_unstable();
    idx.dedup();
    idx.into_iter().map(|i| points[i]).collect()
}

pub fn within(points: &[LogPoint], lo: f64, hi: f64) -> Vec<LogPoint> {
    let (a, b) = (lo.ln() - 1e-9, hi.ln() + 1e-9);
    points
        .iter()
        .copied()
        .filter(|p| p.lx >= a && p.lx <= b)
        .collect()
}

/// `N(m, t)` at time `t`: binned (per unit m) when available, else exact.
pub fn n_curve(case: &CaseData, t: f64) -> Curve {
    match (&case.cluster_number_binned, &case.cluster_number) {
        (Some(b), _) if b.rows.iter().any(|r| same(r.t, t)) => b.at_time(t),
        (_, Some(n)) => n.at_time(t),
        _ => Vec::new(),
    }
}

/// The observation times of the size distribution of a case (base times only: the
/// loader drops the `t + dt` partners, [`crate::data::StudyData::keep_base_times`]).
pub fn n_times(case: &CaseData) -> Vec<f64> {
    case.cluster_number_binned
        .as_ref()
        .map(BinnedTable::times)
        .or_else(|| case.cluster_number.as_ref().map(SizeTable::times))
        .unwrap_or_default()
}

/// Sizes for a collapse over sizes: exact sizes `>= min_size` whose usable points at
/// `t >= t_c(m)` number at least `need`, thinned to be `ratio` apart, at most `max`.
pub fn pick_sizes(
    table: &SizeTable,
    ok: &dyn Fn(f64) -> usize,
    min_size: f64,
    need: usize,
    ratio: f64,
    max: usize,
) -> Vec<f64> {
    let mut good: Vec<f64> = table
        .sizes()
        .into_iter()
        .filter(|&m| m >= min_size)
        .filter(|&m| ok(m) >= need)
        .collect();
    good.sort_by(f64::total_cmp);
    let mut thinned: Vec<f64> = Vec::new();
    for m in good {
        if thinned.last().is_none_or(|&l| m >= l * ratio) {
            thinned.push(m);
        }
    }
    if thinned.len() > max && max >= 2 {
        let n = thinned.len();
        let mut p: Vec<f64> = (0..max)
            .map(|i| thinned[(i * (n - 1)) / (max - 1)])
            .collect();
        p.dedup_by(|a, b| same(*a, *b));
        p
    } else {
        thinned
    }
}

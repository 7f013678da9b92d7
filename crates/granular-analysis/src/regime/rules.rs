//! The regime rules applied to a case: `t_c(m)`, `t1(delta, m)`, `m*(t, delta)`,
//! `m_x(t, delta)`, the small-m and large-m regions and the fixed time of the delta
//! collapse (the definitions are in the parent module's docs).

use super::{Crossing, compact_up_to, crossover_size, falls_below};
use crate::data::text::short;
use crate::data::{CaseData, StudyData, same};
use crate::fit::LogPoint;
use crate::regime::series::{
    Qty, Source, counted, n_curve, n_times, series_from, size_series, usable, within,
};
use crate::regime::{AnalysisConfig, T1Rule};

/// The coherence time `t_c(m)` of a case (see [`crate::regime`]): from the exact size
/// when it has data enough, else from the bin containing `m`. `Before` counts as
/// compact from the first observation.
pub fn coherence_time(case: &CaseData, m: f64, cfg: &AnalysisConfig) -> Result<f64, String> {
    let Some((_, src)) = size_series(case, Qty::Sigma, m, cfg.min_count, 2) else {
        return Err(format!("no sigma data at m={m}"));
    };
    coherence_time_of(case, src, cfg)
}

/// [`coherence_time`] from a given source (exact size or bin).
pub fn coherence_time_of(
    case: &CaseData,
    src: Source,
    cfg: &AnalysisConfig,
) -> Result<f64, String> {
    let s = series_from(case, Qty::Sigma, src);
    let u = series_from(case, Qty::Uc2, src);
    if u.is_empty() {
        return Err(format!("no <u_c^2> data at {}", src.label()));
    }
    match super::coherence_crossing(
        &counted(&s, cfg.min_count),
        &counted(&u, cfg.min_count),
        cfg.coherence_ratio,
    ) {
        Crossing::At { x, .. } => Ok(x),
        Crossing::Before(x) => Ok(x),
        Crossing::Never(x) => Err(format!(
            "clusters of {} are not compact (sigma >= <u_c^2>) up to t={}",
            src.label(),
            short(x)
        )),
        Crossing::NoData => Err(format!("no sigma and <u_c^2> at {}", src.label())),
    }
}

/// `t1(delta, m)`: where `sigma(m, t)` falls below `c delta^2` for good, after `t_c(m)`
/// (`c` = [`AnalysisConfig::t1_level`]), or the knee there ([`T1Rule::Knee`]).
pub fn crossover_time(case: &CaseData, m: f64, cfg: &AnalysisConfig) -> Result<(f64, f64), String> {
    let (_, src) = size_series(case, Qty::Sigma, m, cfg.min_count, 2)
        .ok_or_else(|| format!("no sigma data at m={m}"))?;
    crossover_time_of(case, src, cfg)
}

/// [`crossover_time`] from a given source (exact size or bin): the time and the
/// standard error of its logarithm.
pub fn crossover_time_of(
    case: &CaseData,
    src: Source,
    cfg: &AnalysisConfig,
) -> Result<(f64, f64), String> {
    let delta = case.delta().ok_or("not a delta case")?;
    let tc = coherence_time_of(case, src, cfg)?;
    let s = series_from(case, Qty::Sigma, src);
    let pts: Vec<LogPoint> = counted(&s, cfg.min_count)
        .into_iter()
        .filter(|p| p.x() >= tc * (1.0 - 1e-9))
        .collect();
    let level = cfg.t1_level * delta * delta;
    let words = |c: f64| {
        if c == 1.0 {
            "delta^2".to_string()
        } else {
            format!("{} delta^2", short(c))
        }
    };
    let (t1, sd) = match falls_below(&pts, level) {
        Crossing::At { x, sd_ln } => (x, sd_ln),
        Crossing::Before(x) => {
            return Err(format!(
                "sigma({}) is already below {} at t_c = {}",
                src.label(),
                words(cfg.t1_level),
                short(x)
            ));
        }
        Crossing::Never(x) => {
            return Err(format!(
                "sigma({}) stays above {} up to the last usable time t={}",
                src.label(),
                words(cfg.t1_level),
                short(x)
            ));
        }
        Crossing::NoData => return Err(format!("no sigma data at {} after t_c", src.label())),
    };
    match cfg.t1_rule {
        T1Rule::Threshold => Ok((t1, sd)),
        T1Rule::Knee => knee(&pts, t1).ok_or_else(|| {
            format!(
                "sigma({}): no knee (the power law before t1 = {} or the level after it is not resolved)",
                src.label(),
                short(t1)
            )
        }),
    }
}

/// The knee of a `sigma` series (points from `t_c` on) whose threshold crossing is
/// `t1`: where the weighted power law through the points in `[t_c, t1/2]` (all points
/// before `t1` when those are fewer than three: the half keeps the bend out) meets the
/// late level, the mean `ln sigma` of the flattest [`KNEE_WINDOW`] consecutive points in
/// `[t1, 16 t1]` (the smallest fitted slope in magnitude: the plateau or shoulder after
/// the crossover); the time and the standard error of its logarithm (from the line's
/// and the level's errors).
#[must_use]
pub fn knee(pts: &[LogPoint], t1: f64) -> Option<(f64, f64)> {
    let before =
        |hi: f64| -> Vec<LogPoint> { pts.iter().copied().filter(|p| p.x() <= hi).collect() };
    let mut early = before(0.5 * t1);
    if early.len() < 3 {
        early = before(t1);
    }
    let line = crate::fit::wls(&early)?;
    let after: Vec<LogPoint> = pts
        .iter()
        .copied()
        .filter(|p| p.x() >= t1 * (1.0 - 1e-9) && p.x() <= 16.0 * t1)
        .collect();
    if line.slope >= 0.0 {
        return None;
    }
    let flattest = after
        .windows(KNEE_WINDOW)
        .filter_map(|w| Some((crate::fit::wls(w)?.slope.abs(), w)))
        .min_by(|a, b| a.0.total_cmp(&b.0))?
        .1;
    let n = flattest.len() as f64;
    let level = flattest.iter().map(|p| p.ly).sum::<f64>() / n;
    let level_se = (flattest.iter().map(|p| p.sd * p.sd).sum::<f64>()).sqrt() / n;
    let lx = (level - line.intercept) / line.slope;
    // ln y = a + b lx at the knee: var(a + b lx) from the fit, plus the level's
    let var_line =
        line.intercept_se.powi(2) + lx * lx * line.slope_se.powi(2) + 2.0 * lx * line.cov;
    let sd_ln = (var_line.max(0.0) + level_se * level_se).sqrt() / line.slope.abs();
    Some((lx.exp(), sd_ln))
}

/// Consecutive points whose mean is the late level of [`knee`].
pub const KNEE_WINDOW: usize = 4;

/// `m*(t, delta)` as a number: `Some(0)` when no size fragments, `None` when it is
/// unresolved (beyond the data) or there are no sigma data.
pub fn fragmenting_size(case: &CaseData, t: f64, cfg: &AnalysisConfig) -> Option<f64> {
    match crossover_size(case, t, cfg.min_count) {
        Crossing::At { x, .. } => Some(x),
        Crossing::Before(_) => Some(0.0),
        Crossing::Never(_) | Crossing::NoData => None,
    }
}

/// The small-m region at time `t`: `small_m_min_size <= m < min(m*(t)/small_m_margin,
/// m_x(t))`, where `m_x` is the fragmentation-excess size ([`excess_size`]); `None`
/// when neither bound is resolved or the region is empty.
pub fn small_region(case: &CaseData, t: f64, cfg: &AnalysisConfig) -> Option<(f64, f64)> {
    let by_sigma = fragmenting_size(case, t, cfg).map(|m| m / cfg.small_m_margin);
    let by_excess = excess_size(case, t, cfg);
    let hi = match (by_sigma, by_excess) {
        (Some(a), Some(b)) => a.min(b),
        (Some(a), None) => a,
        (None, Some(b)) => b,
        (None, None) => return None,
    };
    (hi.is_finite() && hi > cfg.small_m_min_size)
        .then_some((cfg.small_m_min_size, hi * (1.0 - 1e-9)))
}

/// `t^{-4/3} f(m / t^{2/3})` with the exact sticky-gas `f` ([`crate::theory`]) from a
/// table (1200 points, log-log interpolation, relative error below 1e-3), since the
/// regime rules evaluate it for every size and time of every replica.
fn sticky_distribution(m: f64, t: f64) -> f64 {
    static TABLE: std::sync::OnceLock<Vec<(f64, f64)>> = std::sync::OnceLock::new();
    const LO: f64 = -14.0; // ln z
    const HI: f64 = 1.8; // ln 6
    const N: usize = 1200;
    let table = TABLE.get_or_init(|| {
        (0..N)
            .map(|i| {
                let lz = LO + (HI - LO) * i as f64 / (N - 1) as f64;
                (lz, crate::theory::sticky_mass_scaling(lz.exp()).ln())
            })
            .collect()
    });
    let s = t.powf(2.0 / 3.0);
    let z = m / s;
    let lz = z.ln();
    let lf = if lz < LO {
        -0.5 * (2.0 * std::f64::consts::PI * z).ln()
    } else if lz >= HI {
        return 0.0;
    } else {
        let x = (lz - LO) / (HI - LO) * (N - 1) as f64;
        let i = (x.floor() as usize).min(N - 2);
        let w = x - i as f64;
        (1.0 - w) * table[i].1 + w * table[i + 1].1
    };
    lf.exp() / (s * s)
}

/// The fragmentation-excess size `m_x(t)`: scanning up from `small_m_min_size`, where
/// `N(m,t)` first falls below `excess_factor` times the exact sticky-gas distribution
/// `t^{-4/3} f(m / t^{2/3})` (log-log interpolation). `Some(0)` when there is no
/// excess at the smallest size, `None` when the excess reaches the largest usable size
/// (unresolved).
pub fn excess_size(case: &CaseData, t: f64, cfg: &AnalysisConfig) -> Option<f64> {
    let pts: Vec<LogPoint> = counted(&n_curve(case, t), cfg.min_count)
        .into_iter()
        .filter(|p| p.x() >= cfg.small_m_min_size * (1.0 - 1e-9))
        .filter_map(|p| {
            let f = sticky_distribution(p.x(), t);
            (f.is_finite() && f > 0.0).then(|| LogPoint {
                ly: p.ly - f.ln(),
                ..p
            })
        })
        .collect();
    let l = cfg.excess_factor.ln();
    let first = pts.first()?;
    if first.ly < l {
        return Some(0.0);
    }
    pts.windows(2).find(|w| w[1].ly < l).map(|w| {
        let f = (l - w[0].ly) / (w[1].ly - w[0].ly);
        (w[0].lx + f * (w[1].lx - w[0].lx)).exp()
    })
}

/// The large-m region at time `t` (module docs), when `m*` is resolved and the
/// compact sizes reach beyond the lower end.
pub fn large_region(case: &CaseData, t: f64, cfg: &AnalysisConfig) -> Option<(f64, f64)> {
    let ms = fragmenting_size(case, t, cfg)?;
    let lo = cfg.min_collapse_size.max(cfg.large_m_margin * ms);
    let hi =
        compact_up_to(case, t, lo, cfg.coherence_ratio, cfg.min_count).unwrap_or(f64::INFINITY);
    (hi > lo).then_some((lo, hi))
}

/// The fixed time for the delta collapse (see [`AnalysisConfig::fixed_time`]): among
/// the times, not after the configured one, observed by every step case, the one at
/// which the most deltas have a small-m region with `min_curve_points` usable sizes
/// (the latest of those; the latest common time when no delta has one).
pub fn fixed_time(data: &StudyData, cfg: &AnalysisConfig) -> Option<f64> {
    let cases = data.step_cases();
    let per: Vec<Vec<f64>> = cases.iter().map(|(c, _)| n_times(c)).collect();
    let first = per.first()?;
    let common: Vec<f64> = first
        .iter()
        .copied()
        .filter(|t| per.iter().all(|ts| ts.iter().any(|u| same(*u, *t))))
        .filter(|t| *t <= cfg.fixed_time * (1.0 + 1e-9))
        .collect();
    let with_region = |t: f64| {
        cases
            .iter()
            .filter(|(c, _)| {
                small_region(c, t, cfg).is_some_and(|(lo, hi)| {
                    within(&usable(&n_curve(c, t), cfg), lo, hi).len() >= cfg.min_curve_points
                })
            })
            .count()
    };
    let best = common
        .iter()
        .map(|&t| (with_region(t), t))
        .max_by(|a, b| a.0.cmp(&b.0).then(a.1.total_cmp(&b.1)))?;
    if best.0 == 0 {
        common.last().copied()
    } else {
        Some(best.1)
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::data::{SizeRow, SizeTable};
    use granular_core::restitution::Law;

    /// Regression (medium, partial: tau = 1.13 over m in [2, 669] at t = 16384): where
    /// sigma < delta^2 at every size, m* put the sticky part of N(m) into the small-m
    /// region. The excess over the sticky-gas distribution now ends it.
    #[test]
    fn small_m_region_ends_where_the_fragmentation_excess_does() {
        let t = 16384.0;
        let rows: Vec<SizeRow> = (1..2000)
            .map(|m| {
                let m = f64::from(m);
                // twice the sticky distribution exactly at m = 20
                let n = sticky_distribution(m, t) * (1.0 + (m / 20.0).powi(-2));
                SizeRow {
                    t,
                    m,
                    mean: n,
                    stderr: 0.01 * n,
                    count: 1000.0,
                    span: None,
                }
            })
            .collect();
        let mut case = CaseData::empty(
            "delta_0.001",
            Law::Step {
                r0: 0.1,
                delta: 0.001,
            },
        );
        case.cluster_number = Some(SizeTable { rows });
        let cfg = AnalysisConfig::default();
        let mx = excess_size(&case, t, &cfg).unwrap();
        assert!((mx / 20.0 - 1.0).abs() < 0.02, "m_x = {mx}");
        // no sigma table: m* is unknown, the excess alone bounds the region
        let (lo, hi) = small_region(&case, t, &cfg).unwrap();
        assert_eq!(lo, 2.0);
        assert!((hi / 20.0 - 1.0).abs() < 0.02, "{hi}");
    }

    #[test]
    fn sticky_table_matches_the_exact_function() {
        for z in [1e-5, 0.01, 0.1, 0.5, 1.0, 2.0, 4.0] {
            let exact = crate::theory::sticky_mass_distribution(z * 100.0, 1000.0);
            let table = sticky_distribution(z * 100.0, 1000.0);
            assert!(
                (table / exact - 1.0).abs() < 1e-3,
                "z = {z}: {table} vs {exact}"
            );
        }
    }

    /// A synthetic case: `sigma(19, t) = max(A t^-3, L)` with a known corner, clusters
    /// compact from the start (`<u_c^2>` a hundred times larger), on 8 times per octave.
    fn cornered(delta: f64, corner: f64, level_over_delta2: f64) -> CaseData {
        let level = level_over_delta2 * delta * delta;
        let a = level * corner.powi(3);
        let row = |t: f64, y: f64| SizeRow {
            t,
            m: 19.0,
            mean: y,
            stderr: 1e-3 * y,
            count: 1000.0,
            span: None,
        };
        let times: Vec<f64> = (0..96).map(|k| 2f64.powf(f64::from(k) / 8.0)).collect();
        let sigma: Vec<SizeRow> = times
            .iter()
            .map(|&t| row(t, (a * t.powi(-3)).max(level)))
            .collect();
        let uc2: Vec<SizeRow> = sigma.iter().map(|r| row(r.t, 100.0 * r.mean)).collect();
        let mut case = CaseData::empty("delta_0.004", Law::Step { r0: 0.1, delta });
        case.sigma = Some(SizeTable { rows: sigma });
        case.uc2 = Some(SizeTable { rows: uc2 });
        case
    }

    /// `t1` at `c delta^2` for `c = 1/3, 1, 3`, and the knee, on a curve that falls as
    /// `t^-3` to a plateau at `delta^2 / 15` reached at `t = 200`: the threshold
    /// crossings are where `A t^-3 = c delta^2` (`t = 200 (1/(15 c))^(1/3)`), the knee is
    /// the corner itself.
    #[test]
    fn t1_by_threshold_and_by_knee_on_a_known_corner() {
        let (delta, corner) = (0.004, 200.0);
        let case = cornered(delta, corner, 1.0 / 15.0);
        for c in [1.0 / 3.0, 1.0, 3.0] {
            let cfg = AnalysisConfig {
                t1_level: c,
                ..AnalysisConfig::default()
            };
            let (t1, _) = crossover_time(&case, 19.0, &cfg).unwrap();
            let want = corner * (1.0 / (15.0 * c)).cbrt();
            assert!((t1 / want - 1.0).abs() < 1e-6, "c = {c}: {t1} vs {want}");
        }
        let cfg = AnalysisConfig {
            t1_rule: T1Rule::Knee,
            ..AnalysisConfig::default()
        };
        let (knee, sd_ln) = crossover_time(&case, 19.0, &cfg).unwrap();
        assert!((knee / corner - 1.0).abs() < 1e-6, "knee {knee}");
        assert!(sd_ln.is_finite() && sd_ln < 0.01, "{sd_ln}");
        // a level above delta^2: never below the threshold, no t1 by either rule
        let high = cornered(delta, corner, 2.0);
        assert!(crossover_time(&high, 19.0, &AnalysisConfig::default()).is_err());
        assert!(crossover_time(&high, 19.0, &cfg).is_err());
    }
}

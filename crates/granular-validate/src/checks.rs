//! The checks: measured values (with delete-one-block jackknife errors computed from
//! the run's accumulator state) against exact ones, each with its tolerance and source.

use crate::ValidateError;
use crate::studies::Tier;
use granular_analysis::data::CaseData;
use granular_analysis::data::Dataset;
use granular_analysis::theory;
use granular_core::engine::Engine;
use granular_core::engine::hybrid::HybridEngine;
use granular_core::restitution::{Law, Step};
use granular_ensemble::study::Study;
use granular_observe::jackknife::standard_error;
use serde::Serialize;
use std::path::Path;

/// One comparison of a measurement with an exact value.
#[derive(Debug, Clone, Serialize)]
pub struct Check {
    /// Which validation (sticky gas, Haff, inelastic).
    pub group: String,
    /// What is compared.
    pub quantity: String,
    /// The measurement.
    pub measured: f64,
    /// Its standard error (jackknife over blocks of realizations).
    pub stderr: f64,
    /// The exact value.
    pub exact: f64,
    /// Allowed relative deviation `|measured - exact| / |exact|`.
    pub tolerance: f64,
    /// Where the exact value comes from.
    pub reference: String,
    /// Whether the deviation is within the tolerance (for a bound, whether the
    /// measurement is at most `exact`).
    pub passed: bool,
    /// A one-sided check: `exact` is an upper bound, not a value to reach.
    pub bound: bool,
}

impl Check {
    pub(crate) fn new(
        group: &str,
        quantity: String,
        (measured, stderr): (f64, f64),
        exact: f64,
        tolerance: f64,
        reference: &str,
    ) -> Self {
        let passed = measured.is_finite() && (measured - exact).abs() <= tolerance * exact.abs();
        Check {
            group: group.into(),
            quantity,
            measured,
            stderr,
            exact,
            tolerance,
            reference: reference.into(),
            passed,
            bound: false,
        }
    }

    /// A one-sided check: `measured` must be finite and at most `bound`.
    pub(crate) fn at_most(
        group: &str,
        quantity: String,
        measured: f64,
        bound: f64,
        reference: &str,
    ) -> Self {
        Check {
            group: group.into(),
            quantity,
            measured,
            stderr: f64::NAN,
            exact: bound,
            tolerance: 0.0,
            reference: reference.into(),
            passed: measured.is_finite() && measured <= bound,
            bound: true,
        }
    }

    /// The deviation in standard errors.
    #[must_use]
    pub fn z(&self) -> f64 {
        (self.measured - self.exact) / self.stderr
    }
}

/// The outcome of a validation run.
#[derive(Debug, Clone, Serialize)]
pub struct Report {
    /// Tier run.
    pub tier: Tier,
    /// Every check.
    pub checks: Vec<Check>,
    /// Wall time.
    pub seconds: f64,
}

impl Report {
    /// True when every check passed.
    #[must_use]
    pub fn passed(&self) -> bool {
        self.checks.iter().all(|c| c.passed)
    }

    /// The table as Markdown: quantity, measured, exact, tolerance, pass/fail.
    #[must_use]
    pub fn to_markdown(&self) -> String {
        let mut s = String::from(
            "| group | quantity | measured | exact | deviation | tolerance | result | reference |\n| --- | --- | --- | --- | --- | --- | --- | --- |\n",
        );
        for c in &self.checks {
            let dev = (c.measured - c.exact) / c.exact;
            let z = if c.z().is_finite() {
                format!(" ({:+.1}σ)", c.z())
            } else {
                String::new()
            };
            let tolerance = if c.bound {
                "at most".to_string()
            } else {
                percent(c.tolerance)
            };
            s.push_str(&format!(
                "| {} | {} | {:.5} ± {:.5} | {:.5} | {:+.2}%{} | {} | {} | {} |\n",
                c.group,
                c.quantity,
                c.measured,
                c.stderr,
                c.exact,
                100.0 * dev,
                z,
                tolerance,
                if c.passed { "pass" } else { "FAIL" },
                c.reference
            ));
        }
        s
    }
}

/// A tolerance in per cent with the digits it needs (`1.0%`, `0.020%`, `0.00010%`).
fn percent(tolerance: f64) -> String {
    let p = 100.0 * tolerance;
    let digits = if p >= 0.1 || p <= 0.0 || !p.is_finite() {
        1
    } else {
        // two significant digits
        (-p.log10()).ceil() as usize + 1
    };
    format!("{p:.digits$}%")
}

/// A run directory read by the analysis: the full tables and jackknife replicas from
/// the accumulator states.
struct Run(Dataset);

impl Run {
    fn load(dir: &Path) -> Result<Self, ValidateError> {
        let run = Dataset::open(dir)
            .map_err(|e| ValidateError::Table(format!("{}: {e}", dir.display())))?;
        if !run.has_states() {
            return Err(ValidateError::Table(format!(
                "{}: no accumulator states",
                dir.display()
            )));
        }
        Ok(Run(run))
    }

    fn study(&self) -> &Study {
        self.0.study()
    }

    /// `f` on the first case of the full data, with its delete-one-block jackknife
    /// standard error.
    fn jackknife(&self, f: impl Fn(&CaseData) -> Option<f64>) -> (f64, f64) {
        self.0
            .jackknife(|d| d.cases.first().and_then(&f))
            .unwrap_or((f64::NAN, f64::NAN))
    }

    /// `f` on the first case of every jackknife replica (`None` when it fails on one,
    /// or without replicas).
    fn replica_values(&self, f: &dyn Fn(&CaseData) -> Option<f64>) -> Option<Vec<f64>> {
        let n = self.0.replica_count();
        if n < 2 {
            return None;
        }
        (0..n)
            .map(|k| self.0.nominal_replica(k).ok()?.cases.first().and_then(f))
            .collect()
    }
}

/// `f(a) / f(b)` for two runs of the same realizations in the same blocks (one study
/// run by two engines), with the jackknife error of the ratio over paired replicas:
/// the two runs' fluctuations are shared, so they cancel in the ratio rather than add
/// (`NaN` when the runs' replicas do not pair up).
fn paired_ratio(a: &Run, b: &Run, f: &dyn Fn(&CaseData) -> Option<f64>) -> (f64, f64) {
    let full = |run: &Run| run.0.data.cases.first().and_then(f).unwrap_or(f64::NAN);
    let r = full(a) / full(b);
    let se = match (a.replica_values(f), b.replica_values(f)) {
        (Some(x), Some(y)) if x.len() == y.len() => {
            let ratios: Vec<f64> = x.iter().zip(&y).map(|(p, q)| p / q).collect();
            standard_error(&ratios).unwrap_or(f64::NAN)
        }
        _ => f64::NAN,
    };
    (r, se)
}

/// `E(t)` of a case.
fn energy(c: &CaseData, t: f64) -> Option<f64> {
    c.energy.as_ref()?.at(t).map(|s| s.mean)
}

/// Weighted least squares `y = a - b x`; returns `(a, b)`.
fn fit_line(points: &[(f64, f64, f64)]) -> Option<(f64, f64)> {
    let (mut s, mut sx, mut sy, mut sxx, mut sxy) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for &(x, y, e) in points {
        let w = if e > 0.0 && e.is_finite() {
            1.0 / (e * e)
        } else {
            1.0
        };
        s += w;
        sx += w * x;
        sy += w * y;
        sxx += w * x * x;
        sxy += w * x * y;
    }
    let d = s * sxx - sx * sx;
    if points.len() < 3 || d.abs() < 1e-300 {
        return None;
    }
    let slope = (s * sxy - sx * sy) / d;
    let intercept = (sy - slope * sx) / s;
    Some((intercept, -slope))
}

const FMP: &str = "FMP Physica A 279, 69 (2000), computed";

/// Sticky gas: energy amplitude, aggregate density and mean mass, mass distribution.
pub fn sticky(dir: &Path, _all: &Path, tier: Tier) -> Result<Vec<Check>, ValidateError> {
    let data = Run::load(dir)?;
    let g = "sticky gas";
    // the fast tier is a smoke test: small systems, early times, loose tolerances
    let (tol, dist_tol, energy_times, fit_from, dist_t): (f64, f64, &[f64], f64, f64) = match tier {
        Tier::Fast => (0.05, 0.12, &[16.0, 64.0, 256.0], 16.0, 256.0),
        // E t^{2/3} is still 1% high at t = 16 (a finite-time correction), so the 1%
        // checks start at t = 64
        Tier::Full => (0.01, 0.02, &[64.0, 256.0, 1024.0, 4096.0], 64.0, 1024.0),
    };
    let mut out = Vec::new();
    let e_exact = theory::sticky_energy();
    for &t in energy_times {
        let m = data.jackknife(|c| energy(c, t).map(|e| e * t.powf(2.0 / 3.0)));
        out.push(Check::new(
            g,
            format!("E t^(2/3) at t = {t}"),
            m,
            e_exact,
            tol,
            "Frachebourg PRL 82, 1502 (1999), computed",
        ));
    }
    out.extend(sticky_density(&data, fit_from, tol));
    out.extend(sticky_distribution(&data, dist_t, dist_tol));
    Ok(out)
}

/// Sticky gas: the aggregate density and the mean mass, extrapolated from `n t^(2/3)`
/// at `t >= fit_from`.
fn sticky_density(data: &Run, fit_from: f64, tol: f64) -> Vec<Check> {
    let g = "sticky gas";
    let mut out = Vec::new();
    // n t^{2/3} = a - b t^{-1/3}, fitted over t >= fit_from
    let fit = |c: &CaseData| -> Option<(f64, f64)> {
        let pts: Vec<(f64, f64, f64)> = c
            .aggregate_density
            .as_ref()?
            .samples
            .iter()
            .filter(|s| s.x >= fit_from)
            .map(|s| {
                let f = s.x.powf(2.0 / 3.0);
                (s.x.powf(-1.0 / 3.0), s.mean * f, s.stderr * f)
            })
            .collect();
        fit_line(&pts)
    };
    let a = data.jackknife(|c| fit(c).map(|f| f.0));
    let b = data.jackknife(|c| fit(c).map(|f| f.1));
    out.push(Check::new(
        g,
        format!("n t^(2/3) extrapolated (fit a - b t^(-1/3), t >= {fit_from})"),
        a,
        theory::sticky_aggregate_density(),
        tol,
        FMP,
    ));
    out.push(Check::new(
        g,
        "slow correction b of n t^(2/3) = a - b t^(-1/3)".into(),
        b,
        0.55,
        0.3,
        "SPEC §5 (rough)",
    ));
    let mean_mass = data.jackknife(|c| fit(c).map(|f| 1.0 / f.0));
    out.push(Check::new(
        g,
        "<M> / t^(2/3) extrapolated (= 1/a)".into(),
        mean_mass,
        theory::sticky_mean_mass(),
        tol,
        FMP,
    ));
    out
}

/// Sticky gas: `t^(4/3) N(M,t)` against `f(z)`, bin by bin, at a few `z` at time `t`.
fn sticky_distribution(data: &Run, t: f64, dist_tol: f64) -> Vec<Check> {
    let g = "sticky gas";
    let mut out = Vec::new();
    let scale = t.powf(2.0 / 3.0);
    for z in [0.25, 0.5, 1.0, 2.0] {
        let ratio = |c: &CaseData| -> Option<f64> {
            let m0 = (z * scale).round();
            let row = *c
                .aggregate_number_binned
                .as_ref()?
                .rows
                .iter()
                .find(|r| r.t == t && r.m_lo <= m0 && m0 <= r.m_hi)?;
            let (lo, hi) = (row.m_lo as u32, row.m_hi as u32);
            let expected = (lo..=hi)
                .map(|m| theory::sticky_mass_distribution(f64::from(m), t))
                .sum::<f64>()
                / f64::from(hi - lo + 1);
            Some(row.mean / expected)
        };
        let m = data.jackknife(ratio);
        out.push(Check::new(
            g,
            format!("N(M,t) / [t^(-4/3) f(M/t^(2/3))] at t = {t}, z = {z}"),
            m,
            1.0,
            dist_tol,
            "FMP eq. 105, computed",
        ));
    }
    out
}

/// Haff's law at early times, against time and against collisions per particle.
pub fn haff(dir: &Path, _all: &Path, tier: Tier) -> Result<Vec<Check>, ValidateError> {
    let data = Run::load(dir)?;
    let g = "Haff";
    let tol = match tier {
        Tier::Fast => 0.01,
        Tier::Full => 0.005,
    };
    let Some(r) = (match data.study().cases[0].law {
        Law::Constant { r } => Some(r),
        _ => None,
    }) else {
        return Err(ValidateError::Table(
            "haff study must use the constant law".into(),
        ));
    };
    let n = data.study().init.n as f64;
    let rho = data.study().init.density;
    let e0 = data
        .0
        .data
        .cases
        .first()
        .and_then(|c| energy(c, 0.0))
        .ok_or_else(|| ValidateError::Table("haff: no energy at t = 0".into()))?;
    let t0 = std::f64::consts::PI.sqrt() / ((1.0 - r * r) * rho * (2.0 * e0).sqrt());
    let mut out = Vec::new();
    for t in [5.0, 10.0] {
        let m = data.jackknife(|c| Some(energy(c, t)? / energy(c, 0.0)?));
        let exact = 1.0 / (1.0 + t / t0).powi(2);
        out.push(Check::new(
            g,
            format!("E/E0 at t = {t} (r = {r}, t0 = {t0:.2})"),
            m,
            exact,
            tol,
            "SPEC §5: E0/(1+t/t0)^2",
        ));
        let m = data.jackknife(|c| {
            let e = energy(c, t)? / energy(c, 0.0)?;
            let tau = 2.0 * c.collisions_total.as_ref()?.at(t)?.mean / n;
            Some(e / (-(1.0 - r * r) * tau).exp())
        });
        out.push(Check::new(
            g,
            format!("E/E0 over exp(-(1-r^2) tau) at t = {t}"),
            m,
            1.0,
            tol,
            "SPEC §5: E0 exp(-(1-r^2) tau)",
        ));
    }
    Ok(out)
}

/// The inelastic gas in its sticky regime: energy amplitude and large-m distribution.
pub fn inelastic(dir: &Path, all: &Path, tier: Tier) -> Result<Vec<Check>, ValidateError> {
    let times: &[f64] = match tier {
        Tier::Fast => &[16.0, 32.0, 64.0],
        Tier::Full => &[16.0, 32.0, 64.0, 128.0],
    };
    inelastic_checks(dir, all, tier, times, "inelastic (step, delta = 0.001)")
}

/// The same study run with the ghost engine from `t = 0` (the pass-through picture,
/// other arithmetic): the same checks against the same exact values, up to `t = 64`
/// (its full-tier study is half the size and stops at `t = 64`: by `t = 128` the gas
/// already leaves the sticky value by 2 %, `t1 ~ 100` at this delta).
pub fn inelastic_ghost(dir: &Path, all: &Path, tier: Tier) -> Result<Vec<Check>, ValidateError> {
    inelastic_checks(
        dir,
        all,
        tier,
        &[16.0, 32.0, 64.0],
        "inelastic, ghost engine",
    )
}

/// When the hybrid engine (its default hand-off rule, as `engine = "hybrid"` runs it)
/// hands over on realization 0 of `study`'s first case, if it does by `until`.
fn handoff_time(study: &Study, until: f64) -> Result<Option<f64>, ValidateError> {
    let bad = |e: String| ValidateError::Table(format!("hybrid hand-off: {e}"));
    let Some(Law::Step { r0, delta }) = study.cases.first().map(|c| c.law) else {
        return Err(bad("the late study must use the step law".into()));
    };
    let ring = study
        .init
        .sample(study.seed(), 0)
        .map_err(|e| bad(e.to_string()))?;
    let mut engine = HybridEngine::new(ring, Step { r0, delta });
    engine.advance(until).map_err(|e| bad(e.to_string()))?;
    Ok(engine.handed_at())
}

/// A study whose checks are made by another study's evaluation.
pub fn none(_dir: &Path, _all: &Path, _tier: Tier) -> Result<Vec<Check>, ValidateError> {
    Ok(Vec::new())
}

/// The hybrid engine past its hand-off against the fast engine on the same
/// realizations (`late-fast`): energy and collisions per particle after the hand-off,
/// and the large-m cluster distribution, as ratios that must be 1; and the hand-off
/// itself, before the first time compared (else the ratios would compare the fast
/// engine with itself), on the study's first realization rebuilt and run again.
pub fn late_hybrid(dir: &Path, all: &Path, tier: Tier) -> Result<Vec<Check>, ValidateError> {
    let g = "hybrid engine after its hand-off, against the fast engine";
    let hybrid = Run::load(dir)?;
    let fast = Run::load(&all.join("late-fast"))?;
    let first = 1024.0;
    let handed = handoff_time(hybrid.study(), first)?;
    let mut out = vec![Check::at_most(
        g,
        format!("hand-off time of the hybrid engine, realization 0 (none by t = {first}: inf)"),
        handed.unwrap_or(f64::INFINITY),
        first,
        "the comparisons below are after it",
    )];
    let tol = match tier {
        Tier::Fast => 0.05,
        Tier::Full => 0.02,
    };
    let n = hybrid.study().init.n as f64;
    let ratio = |f: &dyn Fn(&CaseData) -> Option<f64>| paired_ratio(&hybrid, &fast, f);
    for t in [first, 2048.0] {
        out.push(Check::new(
            g,
            format!("E at t = {t}, hybrid / fast"),
            ratio(&|c| energy(c, t)),
            1.0,
            tol,
            "same realizations up to the hand-off",
        ));
        out.push(Check::new(
            g,
            format!("collisions per particle at t = {t}, hybrid / fast"),
            ratio(&|c| Some(c.collisions_total.as_ref()?.at(t)?.mean / n)),
            1.0,
            tol,
            "same realizations up to the hand-off",
        ));
    }
    let t: f64 = 2048.0;
    let (lo, hi) = (t.powf(2.0 / 3.0), 4.0 * t.powf(2.0 / 3.0));
    out.push(Check::new(
        g,
        format!("Σ N(m,t) over m in [{lo:.0}, {hi:.0}] at t = {t}, hybrid / fast"),
        ratio(&|c| {
            let rows = &c.cluster_number.as_ref()?.rows;
            Some(
                rows.iter()
                    .filter(|r| r.t == t && r.m >= lo && r.m <= hi)
                    .map(|r| r.mean)
                    .sum(),
            )
        }),
        1.0,
        2.0 * tol,
        "same realizations up to the hand-off",
    ));
    Ok(out)
}

fn inelastic_checks(
    dir: &Path,
    all: &Path,
    tier: Tier,
    times: &[f64],
    g: &str,
) -> Result<Vec<Check>, ValidateError> {
    let data = Run::load(dir)?;
    let tol = match tier {
        Tier::Fast => 0.05,
        Tier::Full => 0.02,
    };
    let mut out = Vec::new();
    let e_exact = theory::sticky_energy();
    for &t in times {
        let m = data.jackknife(|c| energy(c, t).map(|e| e * t.powf(2.0 / 3.0)));
        out.push(Check::new(
            g,
            format!("E t^(2/3) at t = {t}"),
            m,
            e_exact,
            tol,
            "Shinde et al. PRE 79, 021303 (2009): sticky value",
        ));
    }
    // large-m box-cluster distribution against the sticky gas's, pooled over
    // m in [t^{2/3}, 4 t^{2/3}] at t = 32
    let t: f64 = 32.0;
    let (lo, hi) = (t.powf(2.0 / 3.0), 4.0 * t.powf(2.0 / 3.0));
    let pooled = |c: &CaseData| -> Option<f64> {
        let rows = &c.cluster_number.as_ref()?.rows;
        Some(
            rows.iter()
                .filter(|r| r.t == t && r.m >= lo && r.m <= hi)
                .map(|r| r.mean)
                .sum(),
        )
    };
    let sticky = Run::load(&all.join("sticky"))?;
    let (num, num_se) = data.jackknife(pooled);
    let (den, den_se) = sticky.jackknife(pooled);
    let ratio = num / den;
    let se = ratio * ((num_se / num).powi(2) + (den_se / den).powi(2)).sqrt();
    out.push(Check::new(
        g,
        format!("Σ N(m,t) over m in [{lo:.0}, {hi:.0}] at t = {t}, inelastic / sticky"),
        (ratio, se),
        1.0,
        2.0 * tol,
        "Shinde et al. PRE 79, 021303 (2009)",
    ));
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::percent;

    #[test]
    fn tolerances_print_with_their_digits() {
        assert_eq!(percent(0.01), "1.0%");
        assert_eq!(percent(0.3), "30.0%");
        assert_eq!(percent(0.0002), "0.020%");
        assert_eq!(percent(0.000_001), "0.00010%");
        assert_eq!(percent(0.0), "0.0%");
    }
}

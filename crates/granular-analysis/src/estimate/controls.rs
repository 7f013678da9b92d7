//! Controls of the verdicts: the sticky gas through the inelastic gas's estimators,
//! the measure `S` of the best free collapses, and the expected largest aggregate of
//! the exact sticky gas at the study's `N` and times.
//!
//! **The sticky control** (SPEC §8). Several of the paper's values are the sticky gas's
//! asymptotic laws (`M_max ~ t^(2/3)`, `N = t^(-4/3) f3(m / t^(2/3))`, `E ~ t^(-2/3)`).
//! At finite `N` and `t` the sticky gas itself misses them by its known corrections; a
//! study with `dynamics.sticky_control = true` has a `sticky` case (the same `N`,
//! realizations and times) whose tables are those of any case. Each estimate of
//! [`CONTROLLED`] is measured again on it *with the choices made on the inelastic
//! cases* ("choose once, replay many", [`crate::estimate::selection`]): every component
//! of the inelastic estimate (a fit window of one delta, the regions of one delta's
//! collapse) is measured on the sticky case's series at the same points, and the
//! results are combined with the inelastic weights. That is `<id>[sticky]`; the
//! difference `sticky_offset[<id>]` (inelastic minus sticky) is a derived estimate, so
//! its jackknife error counts the correlation of the two (the same blocks of
//! realizations). A disagreement with the paper that the sticky control shares within
//! errors is a property of the sticky gas at this `N` and `t`, not of the inelastic
//! gas ([`crate::estimate::claims`]).
//!
//! **The expected largest aggregate**, `m_max_expected`: the effective exponent of
//! `E[M_max](t)` for `n = N rho t^(-2/3)` independent aggregates of the exact sticky
//! distribution ([`crate::theory::sticky_expected_largest_mass`]) over the times of each
//! component of `m_max_slope`, combined with its weights: the extreme-value correction
//! alone, from theory; each part also holds (`corrected_p`) what the `t^(-1/3)`-corrected
//! fit of `m_max_slope_corrected` reads on that curve. `N` is the case's, as the run records it (each
//! case of a study of several sizes has its own), or, for data that do not say it, read from the
//! tables: the particles in the clusters of every size at one time, over the realizations
//! (`sum_m m count(m)` of `cluster_number.csv`, divided by the realizations behind `energy.csv`).
//!
//! **The free collapses' S**, `free_collapse_s[<test>]`: beside every paper's test
//! (the full-data pass's `paper_test`) the measure at the free minimum, on the
//! same curves, with a jackknife error (measured at the full data's minimum on every
//! replica); its fit-based error is `max(S, 1) sqrt(2/N)` (`N` overlap points, the
//! spread of a mean of `N` squared standard deviates).

use super::claims::Claim;
use super::id::EstimateId as I;
use super::id::{Declaration, EstimateId, Key};
use super::pass::{Pass, derived};
use super::selection::{Component, Measure, Rule};
use super::types::{Estimate, Kind, Part, Status};
use crate::data::CaseData;
use crate::fit::{self, LogPoint};
use granular_core::restitution::Law;

/// The estimates of this family, each declared once.
impl EstimateId {
    /// An estimate minus the same estimator on the sticky control (`sticky_offset[<id>]`).
    pub const STICKY_OFFSET: EstimateId = EstimateId::declare(&Declaration {
        name: "sticky_offset",
        symbol: "inelastic - sticky",
        relation: "an estimate minus the same estimator on the sticky control over the same windows = 0 when the inelastic gas follows the sticky gas there",
        kind: Kind::Check,
        paper: None,
        form: None,
    });
    /// `S` at the free minimum of the collapse a paper's test uses (`free_collapse_s[<test>]`).
    pub const FREE_COLLAPSE_S: EstimateId = EstimateId::declare(&Declaration {
        name: "free_collapse_s",
        symbol: "S (best free collapse)",
        relation: "the collapse measure at the free minimum, on the curves and regions of the paper's test: about 1 when the form holds within errors",
        kind: Kind::Test,
        paper: None,
        form: None,
    });
    /// The effective exponent of the expected largest sticky aggregate.
    pub const M_MAX_EXPECTED: EstimateId = EstimateId::declare(&Declaration {
        name: "m_max_expected",
        symbol: "d ln E[M_max]/d ln t (exact sticky f, n iid)",
        relation: "the expected largest of n = N rho t^(-2/3) independent aggregates of the exact sticky distribution, over the times of m_max_slope",
        kind: Kind::Test,
        paper: None,
        form: None,
    });
}

/// The estimates of this family, in report order.
pub(crate) const ESTIMATES: [EstimateId; 3] = [
    EstimateId::STICKY_OFFSET,
    EstimateId::FREE_COLLAPSE_S,
    EstimateId::M_MAX_EXPECTED,
];

/// The paper's claims this family tests: none of its own (it controls the others).
pub(crate) const CLAIMS: [Claim; 0] = [];

/// The estimates measured again on the sticky control.
pub const CONTROLLED: [EstimateId; 8] = [
    EstimateId::M_MAX_SLOPE,
    EstimateId::M_MAX_SLOPE_CORRECTED,
    EstimateId::LARGE_M_AMPLITUDE,
    EstimateId::LARGE_M_EXPONENT,
    EstimateId::ENERGY_SLOPE,
    EstimateId::ENERGY_SLOPE_CORRECTED,
    EstimateId::ENERGY_AMPLITUDE,
    EstimateId::ENERGY_AMPLITUDE_CORRECTED,
];

/// The controls: the sticky replays of [`CONTROLLED`] and their offsets (with a
/// sticky case), and `m_max_expected`.
pub(crate) fn estimate(a: &mut Pass<'_>) {
    if let Some(sticky) = sticky_case(a) {
        for id in CONTROLLED {
            replay_on(a, id, &sticky);
        }
    }
    expected_largest(a);
}

/// The name of the study's sticky case of the paper's family's `N` (the first sticky
/// case when the cases do not say their `N`), if it has one.
fn sticky_case(a: &Pass<'_>) -> Option<String> {
    let n = a.data.step_cases().first().and_then(|(c, _)| c.particles);
    let sticky = || a.data.cases.iter().filter(|c| matches!(c.law, Law::Sticky));
    sticky()
        .find(|c| n.is_some() && c.particles == n)
        .or_else(|| sticky().next())
        .map(|c| c.name.clone())
}

impl Pass<'_> {
    /// The components of a finished estimate, as chosen on the full data.
    pub(crate) fn components(&self, id: EstimateId) -> Option<Vec<Component>> {
        let key = Key::from(id);
        match &self.selection.specs.iter().find(|s| s.key == key)?.rule {
            Rule::Combine(c) => Some(c.clone()),
            _ => None,
        }
    }
}

/// `id[sticky]` and `sticky_offset[id]` (module docs).
fn replay_on(a: &mut Pass<'_>, id: EstimateId, sticky: &str) {
    let Some(inelastic) = a.get(id).cloned() else {
        return;
    };
    let mut e = Estimate::new(
        Key::of_case(id, sticky),
        &format!(
            "{}'s estimator on the sticky control, over the fit windows, collapse regions and weights chosen on the inelastic cases",
            id.name()
        ),
    );
    let comps = a.components(id).unwrap_or_default();
    let mut replayed = Vec::new();
    for (c, p) in comps.iter().zip(&inelastic.parts) {
        let Some(measure) = c.measure.on_case(sticky) else {
            continue;
        };
        let values = |k: &Key| a.value(k.clone());
        let Ok(out) = measure.evaluate(a.data, a.cfg, &values) else {
            e.note(format!("no value on the window of {}", p.who()));
            continue;
        };
        // the part is labelled by the inelastic component whose window it replays
        let label = format!("{sticky} on the window of {}", p.who());
        let mut q = Part::new(Some(&label), p.size, out.value(), out.se());
        q.range = p.range.clone();
        q.regions = p.regions.clone();
        q.status = if c.ok { Status::Ok } else { Status::Unreliable };
        e.parts.push(q);
        replayed.push(Component {
            measure,
            ..c.clone()
        });
    }
    let rule = Rule::Combine(replayed);
    let values = |k: &Key| a.value(k.clone());
    match rule.value(a.data, a.cfg, &values) {
        Some(v) => {
            e.set(v, fixed_weight_se(&e.parts, &rule));
            e.status = inelastic.status;
            e.flaws.clone_from(&inelastic.flaws);
            e.reason.clone_from(&inelastic.reason);
        }
        None => e.insufficient("the sticky case has no value on the inelastic windows"),
    }
    let sticky_e = e.clone();
    a.push(e, rule);
    let (mut off, rule) = derived(
        I::STICKY_OFFSET,
        &[&inelastic, &sticky_e],
        |v| v[0] - v[1],
        "difference of the inelastic estimate and the sticky control's over the same windows",
    );
    off.key = Key::of_case(I::STICKY_OFFSET, id.name());
    off.relation = Some(format!("{} - {}[{sticky}] = 0", id.name(), id.name()));
    a.push(off, rule);
}

/// The error of a mean with fixed weights `1/weight_se^2` over the components the
/// rule combines: `sqrt(sum w^2 se^2) / sum w`.
fn fixed_weight_se(parts: &[Part], rule: &Rule) -> f64 {
    let Rule::Combine(comps) = rule else {
        return f64::NAN;
    };
    let any_ok = comps.iter().any(|c| c.ok);
    let (mut sw, mut var) = (0.0, 0.0);
    for (c, p) in comps.iter().zip(parts) {
        if c.ok || !any_ok {
            let w = 1.0 / (c.weight_se * c.weight_se);
            sw += w;
            var += (w * p.se).powi(2);
        }
    }
    var.sqrt() / sw
}

/// The particles of a case: its `N` as the run says it, else `sum_m m count(m, t)` at
/// its last time over the realizations behind its energy (module docs).
fn particles(case: &CaseData) -> Option<f64> {
    if let Some(n) = case.particles {
        return Some(n as f64);
    }
    let r = case.energy.as_ref()?.samples.last()?.count;
    let table = case.cluster_number.as_ref()?;
    let t = *table.times().last()?;
    let total: f64 = table.at_time(t).iter().map(|s| s.x * s.count).sum();
    (r > 0.0 && total > 0.0).then(|| (total / r).round())
}

/// `m_max_expected` (module docs).
fn expected_largest(a: &mut Pass<'_>) {
    let mut e = Estimate::new(
        I::M_MAX_EXPECTED,
        "slope of ln E[M_max] vs ln t, E[M_max] = t^(2/3) int (1 - F(z)^n) dz with n = N rho t^(-2/3) and F the exact sticky-gas distribution (crate::theory), at the times of each component of m_max_slope; combined with its weights",
    );
    // its times are those of m_max_slope's windows
    e.bounded_by(Key::from(I::M_MAX_SLOPE));
    let n = a.data.step_cases().first().and_then(|(c, _)| particles(c));
    let (Some(n), Some(comps)) = (n, a.components(I::M_MAX_SLOPE)) else {
        e.insufficient("needs m_max_slope and the number of particles");
        a.push(e, Rule::Nothing);
        return;
    };
    let inelastic = a
        .get(I::M_MAX_SLOPE)
        .map(|x| x.parts.clone())
        .unwrap_or_default();
    let mut vals = Vec::new();
    for (c, p) in comps.iter().zip(&inelastic) {
        let Measure::Slope { pick, .. } = &c.measure else {
            continue;
        };
        let pts: Vec<LogPoint> = pick
            .xs
            .iter()
            .map(|&t| LogPoint {
                lx: t.ln(),
                ly: crate::theory::sticky_expected_largest_mass(n, t).ln(),
                sd: f64::NAN,
            })
            .collect();
        let Some(f) = fit::wls(&pts) else { continue };
        let mut q = Part::new(p.case.as_deref(), None, f.slope, f64::NAN);
        q.range = p.range.clone();
        q.other.push(("N".into(), n));
        // the t^(-1/3)-corrected fit of m_max_slope_corrected on the same curve (equal
        // weights in ln M): what that fit reads on the extreme-value correction alone
        let weighted: Vec<LogPoint> = pts.iter().map(|q| LogPoint { sd: 1e-3, ..*q }).collect();
        if let Some(c) = crate::fit::correction::fit(&weighted, 1.0 / 3.0) {
            q.other.push(("corrected_p".into(), c.p));
        }
        for (name, w) in [
            ("local_first_octave", first_octave(&pts)),
            ("local_last_octave", last_octave(&pts)),
        ] {
            if let Some(s) = w {
                q.other.push((name.into(), s));
            }
        }
        if c.ok {
            vals.push((f.slope, c.weight_se));
        }
        e.parts.push(q);
    }
    match fit::combine(&vals) {
        Some((v, _)) => {
            e.set(v, f64::NAN);
            e.note("n independent draws: the constraint that the masses add up to N and the correlation of neighbours are left out".into());
            let corrected: Vec<f64> = e
                .parts
                .iter()
                .filter_map(|q| q.get("corrected_p"))
                .collect();
            if !corrected.is_empty() {
                let mean = corrected.iter().sum::<f64>() / corrected.len() as f64;
                e.note(format!(
                    "the t^(-1/3)-corrected fit (m_max_slope_corrected's) on this curve reads p = {}: the extreme-value correction is not a power t^(-1/3) (the largest of n lies near z ~ (24 ln n)^(1/3), a logarithm of n = N rho t^(-2/3))",
                    crate::data::text::short(mean)
                ));
            }
        }
        None => e.insufficient("no component of m_max_slope with a window"),
    }
    a.push(e, Rule::Nothing);
}

/// The two-point slope over the first octave of the points.
fn first_octave(pts: &[LogPoint]) -> Option<f64> {
    let a = pts.first()?;
    let b = pts
        .iter()
        .rfind(|p| p.lx <= a.lx + std::f64::consts::LN_2 + 1e-9)?;
    (b.lx > a.lx).then(|| (b.ly - a.ly) / (b.lx - a.lx))
}

/// The two-point slope over the last octave of the points.
fn last_octave(pts: &[LogPoint]) -> Option<f64> {
    let b = pts.last()?;
    let a = pts
        .iter()
        .find(|p| p.lx >= b.lx - std::f64::consts::LN_2 - 1e-9)?;
    (b.lx > a.lx).then(|| (b.ly - a.ly) / (b.lx - a.lx))
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::data::{Sample, SizeRow, SizeTable, StudyData, TimeSeries};
    use crate::estimate::estimate_with;
    use crate::regime::AnalysisConfig;

    fn times() -> Vec<f64> {
        (0..=96).map(|k| 2f64.powf(f64::from(k) / 8.0)).collect()
    }

    fn series(f: impl Fn(f64) -> f64) -> TimeSeries {
        TimeSeries {
            samples: times()
                .iter()
                .map(|&t| Sample {
                    x: t,
                    mean: f(t),
                    stderr: 0.01 * f(t),
                    count: 1000.0,
                })
                .collect(),
        }
    }

    /// A step case whose `M_max = t^0.6` (compact from the start) beside a sticky case
    /// whose `M_max` is `sticky(t)`.
    fn study(sticky: impl Fn(f64) -> f64) -> StudyData {
        let mut case = CaseData::empty(
            "delta_0.01",
            Law::Step {
                r0: 0.1,
                delta: 0.01,
            },
        );
        let rows = |v: f64| SizeTable {
            rows: times()
                .iter()
                .map(|&t| SizeRow {
                    t,
                    m: 19.0,
                    mean: v,
                    stderr: 0.01 * v,
                    count: 1000.0,
                    span: None,
                })
                .collect(),
        };
        case.sigma = Some(rows(1e-3));
        case.uc2 = Some(rows(1.0));
        case.largest_size = Some(series(|t| t.powf(0.6)));
        let mut control = CaseData::empty("sticky", Law::Sticky);
        control.largest_size = Some(series(sticky));
        StudyData {
            cases: vec![case, control],
            dt: None,
            schedule_dt: None,
        }
    }

    #[test]
    fn the_sticky_control_is_measured_on_the_inelastic_windows() {
        let cfg = AnalysisConfig::default();
        let offset_key = Key::of_case(I::STICKY_OFFSET, I::M_MAX_SLOPE.name());
        let sticky_key = Key::of_case(I::M_MAX_SLOPE, "sticky");
        // the same curve: the same exponent over the same window, an offset of zero
        let est = estimate_with(&study(|t| t.powf(0.6)), &cfg);
        let inelastic = est.get(I::M_MAX_SLOPE).unwrap();
        let sticky = est.get(sticky_key.clone()).unwrap();
        assert!((inelastic.value.unwrap() - 0.6).abs() < 1e-9);
        assert!((sticky.value.unwrap() - 0.6).abs() < 1e-9);
        assert_eq!(sticky.parts[0].range, inelastic.parts[0].range);
        assert!(est.get(offset_key.clone()).unwrap().value.unwrap().abs() < 1e-9);
        // a sticky gas whose M_max bends from t^0.5 to t^0.7 at t = 64: its value is
        // the slope over the inelastic window, whatever window suits its own curve
        let bent = |t: f64| {
            if t < 64.0 {
                t.powf(0.5)
            } else {
                8.0f64.powf(-0.4) * t.powf(0.7)
            }
        };
        let est = estimate_with(&study(bent), &cfg);
        let r = est.get(I::M_MAX_SLOPE).unwrap().parts[0]
            .range
            .clone()
            .unwrap();
        let pts: Vec<LogPoint> = times()
            .into_iter()
            .filter(|&t| t >= r.lo * (1.0 - 1e-9) && t <= r.hi * (1.0 + 1e-9))
            .map(|t| LogPoint::new(t, bent(t), 0.01 * bent(t)))
            .collect();
        let direct = fit::wls(&pts).unwrap().slope;
        let sticky = est.get(sticky_key).unwrap().value.unwrap();
        assert!((sticky - direct).abs() < 1e-9, "{sticky} vs {direct}");
        let offset = est.get(offset_key).unwrap().value.unwrap();
        assert!((offset - (0.6 - direct)).abs() < 1e-9, "{offset}");
    }
}

//! Crossover times: the end of the early transient `t_c`, the crossover `t1` where
//! `sigma(m_ref)` reaches `delta^2`, its scaling `t1 ~ delta^(-2/x1)` (section III), and
//! the onset `t_f` of the rise of `W_f(m_ref)` against `t1` (Fig. 5).
//!
//! | id | estimator | data used |
//! | --- | --- | --- |
//! | `t_c[<case>]` | `t_c(m_ref)` ([`crate::regime::rules::coherence_time`]) | |
//! | `t1[<case>]` | `t1(delta, m_ref)` ([`crate::regime::rules::crossover_time`]) | `t >= t_c(m_ref)` |
//! | `t1_delta_exponent` | weighted fit of `ln t1` vs `ln delta` (expected `-2/x1`) | |
//! | `t_f[<case>]` | the onset of the rise of `W_f(m_ref)`: its minimum ([`crate::regime::rise_onset`]) | `t >= t_c`, points with `min_events` fragmentations |
//! | `rise_over_t1` | `ln(t_f / t1)` averaged over the deltas: onset against onset | |
//!
//! Every crossover time has several definitions, all in the systematic error
//! ([`super::systematic`], SPEC §8): `t1` where `sigma` stays below `c delta^2` for
//! `c = 1/3, 1, 3`, at the knee of `sigma` ([`crate::regime::T1Rule::Knee`]), and at the
//! reference sizes `m_ref = 10, 19, 38`; `t_f` at the onset (the nominal) and the
//! midpoint of the rise ([`crate::regime::RiseRule`]). The nominal choice is `c = 1`,
//! `m_ref = 19`, the onset.

use super::claims::Claim;
use super::id::{Declaration, EstimateId, paper};
use super::id::{EstimateId as I, Key};
use super::pass::{Draft, Pass};
use super::selection::{Measure, Rule, line_through};
use super::types::{Estimate, Flaw, Kind, Part};
use crate::fit::{self, LogPoint};
use crate::regime::rules::{coherence_time, crossover_time};
use crate::regime::series::{Qty, Source, size_series, usable};

/// The estimates of this family, each declared once.
impl EstimateId {
    /// End of the early transient of a case.
    pub const TC: EstimateId = EstimateId::declare(&Declaration {
        name: "t_c",
        symbol: "t_c",
        relation: "end of the early transient: clusters of size m_ref become compact",
        kind: Kind::Crossover,
        paper: None,
        form: None,
    });
    /// Crossover time of a case.
    pub const T1: EstimateId = EstimateId::declare(&Declaration {
        name: "t1",
        symbol: "t1",
        relation: "crossover time: sigma(m_ref, t) reaches delta^2",
        kind: Kind::Crossover,
        paper: None,
        form: None,
    });
    /// Slope of `ln t1` against `ln delta`.
    pub const T1_DELTA_EXPONENT: EstimateId = EstimateId::declare(&Declaration {
        name: "t1_delta_exponent",
        symbol: "d ln t1/d ln delta",
        relation: "t1 ~ delta^(-2/x1)",
        kind: Kind::Exponent,
        paper: paper(-0.66, None, "t1 ~ delta^(-2/x1), section III"),
        form: None,
    });
    /// Where `W_f(m_ref)` of a case rises.
    pub const TF: EstimateId = EstimateId::declare(&Declaration {
        name: "t_f",
        symbol: "t_f",
        relation: "W_f(m_ref, t) starts to rise: its minimum before the rise (the midpoint of the rise a variant)",
        kind: Kind::Crossover,
        paper: None,
        form: None,
    });
    /// `ln(t_f / t1)`: the rise of `W_f` against the crossover of `sigma`.
    pub const RISE_OVER_T1: EstimateId = EstimateId::declare(&Declaration {
        name: "rise_over_t1",
        symbol: "ln(t_f / t1)",
        relation: "the increase of W_f coincides with the crossover of sigma: onset (the minimum of W_f) against onset (t1) (Fig. 5 inset)",
        kind: Kind::Test,
        paper: paper(
            0.0,
            None,
            "Fig. 5 inset: \"increase in fragmentation rate coincides with saturation of velocity fluctuations\"",
        ),
        form: None,
    });
}

/// The estimates of this family, in report order.
pub(crate) const ESTIMATES: [EstimateId; 5] = [
    EstimateId::TC,
    EstimateId::T1,
    EstimateId::T1_DELTA_EXPONENT,
    EstimateId::TF,
    EstimateId::RISE_OVER_T1,
];

/// The paper's claims this family tests.
pub(crate) const CLAIMS: [Claim; 2] = [
    Claim {
        statement: "t1 ~ delta^(-2/x1) = delta^-0.66",
        figure: "section III",
        estimate: I::T1_DELTA_EXPONENT,
        test: None,
    },
    Claim {
        statement: "the increase of the fragmentation rate coincides with the crossover of sigma",
        figure: "Fig. 5 inset",
        estimate: I::RISE_OVER_T1,
        test: None,
    },
];

/// The crossover family: `t_c` and `t1` per case, then `t1_delta_exponent`, the rise
/// times `t_f` of `W_f` and `rise_over_t1`.
pub(crate) fn estimate(a: &mut Pass<'_>) {
    coherence_times(a);
    crossover_times(a);
    t1_delta_exponent(a);
    rise_times(a);
    rise_over_t1(a);
}

/// `t_f[<case>]`: where `W_f(m_ref, t)` (exact size, points with at least
/// `min_events` fragmentations, `t >= t_c`) starts to rise, by
/// [`crate::regime::AnalysisConfig::rise_rule`].
fn rise_times(a: &mut Pass<'_>) {
    let m = a.cfg.m_ref();
    let dt = a.data.dt.unwrap_or(1.0);
    let method = match a.cfg.rise_rule {
        crate::regime::RiseRule::Onset => format!(
            "the minimum of W_f(m={m}, t) before its rise by a factor of 3 or more (t >= t_c): the vertex of the parabola through the lowest point and its neighbours in ln W_f vs ln t; points with >= min_events fragmentations"
        ),
        crate::regime::RiseRule::Midpoint => format!(
            "W_f(m={m}, t) crosses sqrt(min W_f * max W_f) upwards for good (min before the maximum, t >= t_c), log-log interpolation; points with >= min_events fragmentations"
        ),
    };
    for (case, delta) in a.data.step_cases() {
        let mut e = Estimate::new(Key::of_case(I::TF, &case.name), &method);
        e.symbol = format!("t_f(delta={delta})");
        let tc = coherence_time(case, m, a.cfg).unwrap_or(0.0);
        let curve = crate::regime::series::series_from(case, Qty::Frag, Source::Exact(m));
        let xs: Vec<f64> = usable(&curve, a.cfg)
            .iter()
            .filter(|p| p.x() >= tc * (1.0 - 1e-9))
            .filter(|p| {
                curve.iter().any(|s| {
                    crate::data::same(s.x, p.x()) && s.mean * dt * s.count >= a.cfg.min_events
                })
            })
            .map(LogPoint::x)
            .collect();
        let pick = super::selection::Pick {
            curve: super::selection::CurveRef::Sized {
                case: case.name.clone(),
                qty: Qty::Frag,
                src: Source::Exact(m),
            },
            xs,
        };
        let measure = Measure::Rise { pick };
        let rule = match measure.evaluate(a.data, a.cfg, &|_| None) {
            Ok(super::selection::Outcome::Time(t, sd)) => {
                e.set(t, t * sd);
                e.parts
                    .push(Part::new(Some(&case.name), Some(m), t, t * sd));
                one(measure)
            }
            Ok(_) | Err(_) => {
                e.insufficient(&format!("W_f(m={m}) of {} shows no rise", case.name));
                Rule::Nothing
            }
        };
        a.push(e, rule);
    }
}

/// `ln(t_f / t1)` averaged over the cases that have both.
fn rise_over_t1(a: &mut Pass<'_>) {
    let mut inputs = Vec::new();
    for (case, _) in a.data.step_cases() {
        let tf = a.get(Key::of_case(I::TF, &case.name)).cloned();
        let t1 = a.get(Key::of_case(I::T1, &case.name)).cloned();
        if let (Some(tf), Some(t1)) = (tf, t1)
            && tf.value.is_some()
            && t1.value.is_some()
        {
            inputs.push(tf);
            inputs.push(t1);
        }
    }
    let refs: Vec<&Estimate> = inputs.iter().collect();
    let method = "mean over the deltas of ln(t_f / t1) at m_ref: 0 when the rise of W_f coincides with the crossover of sigma";
    let (mut e, rule) = super::pass::derived(I::RISE_OVER_T1, &refs, mean_log_ratio, method);
    if refs.is_empty() {
        e.insufficient("no delta with both a rise of W_f and a crossover of sigma");
    }
    a.push(e, rule);
}

/// The mean of `ln(v[2k] / v[2k+1])`.
fn mean_log_ratio(v: &[f64]) -> f64 {
    let n = v.len() / 2;
    (0..n).map(|k| (v[2 * k] / v[2 * k + 1]).ln()).sum::<f64>() / n as f64
}

/// The source (exact size or bin) of the sigma series at `m_ref` of a case.
fn reference_source(
    case: &crate::data::CaseData,
    a: &Pass<'_>,
) -> Option<crate::regime::series::Source> {
    size_series(case, Qty::Sigma, a.cfg.m_ref(), a.cfg.min_count, 2).map(|(_, src)| src)
}

fn coherence_times(a: &mut Pass<'_>) {
    let m = a.cfg.m_ref();
    for (case, delta) in a.data.step_cases() {
        let mut e = Estimate::new(
            Key::of_case(I::TC, &case.name),
            &format!(
                "time after which sigma(m={m}, t) < <u_c^2>(m={m}, t) at every later observation (log-log interpolation)"
            ),
        );
        e.symbol = format!("t_c(delta={delta})");
        e.description =
            format!("end of the early transient: clusters of size m_ref = {m} become compact");
        let rule = match (coherence_time(case, m, a.cfg), reference_source(case, a)) {
            (Ok(t), Some(src)) => {
                e.set(t, f64::NAN);
                e.fit_se = None;
                e.parts
                    .push(Part::new(Some(&case.name), Some(m), t, f64::NAN));
                one(Measure::Coherence {
                    case: case.name.clone(),
                    src,
                })
            }
            (Err(why), _) => {
                e.insufficient(&why);
                Rule::Nothing
            }
            (Ok(_), None) => Rule::Nothing,
        };
        a.push(e, rule);
    }
}

/// A rule of one component.
fn one(measure: Measure) -> Rule {
    Rule::Combine(vec![super::selection::Component {
        measure,
        weight_se: f64::NAN,
        ok: true,
    }])
}

/// The method of `t1` under the configuration's definition.
fn t1_method(m_ref: f64, cfg: &crate::regime::AnalysisConfig) -> String {
    let level = if cfg.t1_level == 1.0 {
        "delta^2".to_string()
    } else {
        format!("{} delta^2", crate::data::text::short(cfg.t1_level))
    };
    let threshold = format!(
        "time after which sigma(m={m_ref}, t) < {level} at every later observation, searched from t_c(m={m_ref}) on, log-log interpolation between observation times"
    );
    match cfg.t1_rule {
        crate::regime::T1Rule::Threshold => threshold,
        crate::regime::T1Rule::Knee => format!(
            "the knee of sigma(m={m_ref}, t): the power law through [t_c, t1/2] meets the level of the flattest four points in [t1, 16 t1], t1 the {threshold}"
        ),
    }
}

fn crossover_times(a: &mut Pass<'_>) {
    let m_ref = a.cfg.m_ref();
    for (case, delta) in a.data.step_cases() {
        let mut e = Estimate::new(Key::of_case(I::T1, &case.name), &t1_method(m_ref, a.cfg));
        e.symbol = format!("t1(delta={delta})");
        let rule = match (
            crossover_time(case, m_ref, a.cfg),
            reference_source(case, a),
        ) {
            (Ok((t1, sd_ln)), Some(src)) => {
                e.set(t1, t1 * sd_ln);
                e.parts
                    .push(Part::new(Some(&case.name), Some(m_ref), t1, t1 * sd_ln));
                one(Measure::Crossover {
                    case: case.name.clone(),
                    src,
                })
            }
            (Err(why), _) => {
                e.insufficient(&why);
                Rule::Nothing
            }
            (Ok(_), None) => Rule::Nothing,
        };
        a.push(e, rule);
    }
}

fn t1_delta_exponent(a: &mut Pass<'_>) {
    let mut d = Draft::new(
        I::T1_DELTA_EXPONENT,
        "weighted least-squares fit of ln t1 vs ln delta over all deltas with a crossover",
    );
    let mut points = Vec::new();
    for (case, delta) in a.data.step_cases() {
        let key = Key::of_case(I::T1, &case.name);
        if let Some(e) = a.get(key.clone())
            && let (Some(t1), Some(se)) = (e.value, e.fit_se.or(Some(f64::NAN)))
        {
            points.push((delta, key, se / t1));
        }
    }
    if points.len() < 2 {
        d.e.insufficient(&format!(
            "{} delta(s) with a crossover time; the fit needs at least two",
            points.len()
        ));
        a.push(d.e, Rule::Nothing);
        return;
    }
    let pts: Vec<LogPoint> = points
        .iter()
        .filter_map(|(x, k, sd)| {
            let y = a.value(k.clone())?;
            Some(LogPoint {
                lx: x.ln(),
                ly: y.ln(),
                sd: *sd,
            })
        })
        .collect();
    let Some(f) = line_through(&pts) else {
        d.e.insufficient("the t1 values do not determine a line");
        a.push(d.e, Rule::Nothing);
        return;
    };
    let mut p = Part::delta_line(&points, &f, Some(a.cfg.m_ref()));
    if points.len() < 3 {
        p.unreliable(
            Flaw::TooFewCurves,
            format!(
                "t1 at only two deltas (of {}): the line has no degrees of freedom to test the power law",
                a.data.step_cases().len()
            ),
        );
    } else if f.weighted && f.chi2_dof() > fit::chi2_dof_limit(f.dof) {
        p.unreliable(Flaw::PoorFit, format!("chi2/dof = {:.2}", f.chi2_dof()));
    }
    d.add(p, Measure::LineThrough { points });
    a.finish(d);
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::data::{CaseData, SizeRow, SizeTable, StudyData};
    use crate::estimate::estimate_with;
    use crate::regime::{AnalysisConfig, RiseRule};
    use granular_core::restitution::Law;

    /// One step case at delta = 0.01: sigma(19) = 100 t^-3 (through delta^2 at
    /// t1 = 100), then constant; W_f(19) falls as 1/t to its minimum at t = 100 and
    /// rises as t^2 to t = 1000, then stays (the midpoint of the rise, where it passes
    /// sqrt(min max), is t = 316). Eight times per octave, 2% errors.
    fn study() -> StudyData {
        let times: Vec<f64> = (0..=112).map(|k| 2f64.powf(f64::from(k) / 8.0)).collect();
        let table = |f: &dyn Fn(f64) -> f64| SizeTable {
            rows: times
                .iter()
                .map(|&t| SizeRow {
                    t,
                    m: 19.0,
                    mean: f(t),
                    stderr: 0.02 * f(t),
                    count: 1e5,
                    span: None,
                })
                .collect(),
        };
        let mut case = CaseData::empty(
            "delta_0.01",
            Law::Step {
                r0: 0.1,
                delta: 0.01,
            },
        );
        case.sigma = Some(table(&|t| 100.0 * t.min(128.0).powi(-3)));
        case.uc2 = Some(table(&|_| 1.0));
        case.fragmentation = Some(table(&|t| {
            let t = t.min(1000.0);
            if t <= 100.0 {
                0.01 * 100.0 / t
            } else {
                0.01 * (t / 100.0).powi(2)
            }
        }));
        StudyData {
            cases: vec![case],
            dt: Some(1.0),
            schedule_dt: None,
        }
    }

    fn rise_over_t1(cfg: &AnalysisConfig) -> f64 {
        let est = estimate_with(&study(), cfg);
        let t1 = est.get(Key::of_case(I::T1, "delta_0.01")).unwrap();
        assert!((t1.value.unwrap() / 100.0 - 1.0).abs() < 0.01, "{t1:?}");
        est.get(I::RISE_OVER_T1).unwrap().value.unwrap()
    }

    #[test]
    fn the_increase_of_w_f_is_compared_with_t1_onset_against_onset() {
        // the nominal rule: the onset of the rise (the minimum of W_f) at t1
        let nominal = AnalysisConfig::default();
        assert_eq!(nominal.rise_rule, RiseRule::Onset);
        let onset = rise_over_t1(&nominal);
        assert!(onset.abs() < 0.05, "ln(t_f / t1) = {onset}");
        // the midpoint variant reads the rise half a decade later
        let midpoint = rise_over_t1(&AnalysisConfig {
            rise_rule: RiseRule::Midpoint,
            ..nominal
        });
        assert!(
            (midpoint - (316.2f64 / 100.0).ln()).abs() < 0.05,
            "ln(t_f / t1) = {midpoint}"
        );
    }
}

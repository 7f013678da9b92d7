//! Growth and cooling laws (the paper's Figs. 3-4, section III): `<u_c^2> ~ t^(-2/3)`
//! with no `delta` dependence, `sigma_max ~ t^(2 x2/3 - x1)`, `M_max ~ t^(2/3)`,
//! `E ~ t^(-2/3)`.
//!
//! | id | estimator | data used |
//! | --- | --- | --- |
//! | `uc2_slope` | slope of `<u_c^2>(m,t)` vs `t` at the reference sizes over the last decade of usable times | `t >= max(t_c(m), t_last/10)` |
//! | `sigma_max_slope` | slope of `sigma_max` vs `t`, window starting at `t_c` | `t_c <= t <` the time `sigma_max < delta^2` for good |
//! | `m_max_slope` | slope of `M_max` vs `t` | `t >= t_c` |
//! | `m_max_slope_corrected` | `p` of `M_max = A t^p (1 + c t^(-1/3))` ([`crate::fit::correction`]) | the points of `m_max_slope` |
//! | `energy_slope` | slope of `E` vs `t` | `t >= t_c` |
//! | `energy_slope_corrected` | `p` of `E = A t^p (1 + c t^(-1/3))` | the points of `energy_slope` |
//! | `energy_amplitude` | `E t^(2/3)`, weighted mean of its logarithm | the points of `energy_slope` |
//! | `energy_amplitude_corrected` | `A` of `E t^(2/3) = A (1 + c t^(-1/3))` ([`crate::fit::correction::fit_level`]) | the points of `energy_slope` |
//!
//! The corrected fits and `E t^(2/3)` are made on exactly the points the power-law fits
//! chose, so that the sticky control ([`crate::estimate::controls`]) replays all of
//! them over the same windows.

use super::id::{Declaration, EstimateId, paper};
use super::types::{Kind, Part};
use granular_observe::table_id::TableId;

use super::claims::Claim;
use super::id::EstimateId as I;
use super::pass::{Draft, FitRequest, Pass};
use super::selection::{CurveRef, Measure, Outcome, Pick};
use super::types::{Flaw, Status};
use crate::data::CaseData;
use crate::fit::{Anchor, LogPoint};
use crate::regime::rules::coherence_time;
use crate::regime::series::{Qty, counted, size_series, usable, within};
use crate::regime::{Crossing, falls_below};

/// The estimates of this family, each declared once.
impl EstimateId {
    /// Slope of `<u_c^2>`.
    pub const UC2_SLOPE: EstimateId = EstimateId::declare(&Declaration {
        name: "uc2_slope",
        symbol: "d ln<u_c^2>/d ln t",
        relation: "<u_c^2> ~ t^(-2/3), no delta dependence",
        kind: Kind::Exponent,
        paper: paper(-2.0 / 3.0, None, "Fig. 3, line of slope -2/3"),
        form: None,
    });
    /// Slope of `sigma_max`.
    pub const SIGMA_MAX_SLOPE: EstimateId = EstimateId::declare(&Declaration {
        name: "sigma_max_slope",
        symbol: "d ln sigma_max/d ln t",
        relation: "sigma_max ~ t^(2 x2/3 - x1)",
        kind: Kind::Exponent,
        paper: paper(-1.22, None, "Fig. 4, 2 x2/3 - x1"),
        form: None,
    });
    /// Slope of `M_max`.
    pub const M_MAX_SLOPE: EstimateId = EstimateId::declare(&Declaration {
        name: "m_max_slope",
        symbol: "d ln M_max/d ln t",
        relation: "M_max ~ t^(2/3)",
        kind: Kind::Exponent,
        paper: paper(2.0 / 3.0, None, "sticky-gas law M_max ~ t^(2/3)"),
        form: None,
    });
    /// Slope of `E`.
    pub const ENERGY_SLOPE: EstimateId = EstimateId::declare(&Declaration {
        name: "energy_slope",
        symbol: "d ln E/d ln t",
        relation: "E ~ t^(-2/3) in the clustered regime",
        kind: Kind::Exponent,
        paper: paper(-2.0 / 3.0, None, "E ~ t^(-2/3), section III"),
        form: None,
    });
    /// `p` of `M_max = A t^p (1 + c t^(-1/3))`.
    pub const M_MAX_SLOPE_CORRECTED: EstimateId = EstimateId::declare(&Declaration {
        name: "m_max_slope_corrected",
        symbol: "M_max exponent (t^(-1/3) corrected)",
        relation: "M_max = A t^p (1 + c t^(-1/3)): the power law with the sticky gas's leading correction",
        kind: Kind::Exponent,
        paper: paper(2.0 / 3.0, None, "sticky-gas law M_max ~ t^(2/3)"),
        form: None,
    });
    /// `p` of `E = A t^p (1 + c t^(-1/3))`.
    pub const ENERGY_SLOPE_CORRECTED: EstimateId = EstimateId::declare(&Declaration {
        name: "energy_slope_corrected",
        symbol: "E exponent (t^(-1/3) corrected)",
        relation: "E = A t^p (1 + c t^(-1/3)) in the clustered regime",
        kind: Kind::Exponent,
        paper: paper(-2.0 / 3.0, None, "E ~ t^(-2/3), section III"),
        form: None,
    });
    /// `E t^(2/3)` over the window of the energy's power law.
    pub const ENERGY_AMPLITUDE: EstimateId = EstimateId::declare(&Declaration {
        name: "energy_amplitude",
        symbol: "E t^(2/3)",
        relation: "E t^(2/3) over the window of the energy's power law (a constant when E ~ t^(-2/3))",
        kind: Kind::Test,
        paper: None,
        form: None,
    });
    /// The limit `A` of `E t^(2/3) = A (1 + c t^(-1/3))`.
    pub const ENERGY_AMPLITUDE_CORRECTED: EstimateId = EstimateId::declare(&Declaration {
        name: "energy_amplitude_corrected",
        symbol: "E t^(2/3) (t^(-1/3) corrected limit)",
        relation: "E t^(2/3) = A (1 + c t^(-1/3)) over the window of the energy's power law: A is the limit (the sticky gas's 0.2214)",
        kind: Kind::Test,
        paper: None,
        form: None,
    });
    /// Change of the energy's slope across `t1`.
    pub const ENERGY_KINK: EstimateId = EstimateId::declare(&Declaration {
        name: "energy_kink",
        symbol: "slope change of E at t1",
        relation: "the energy shows no signature of t1 (section IV)",
        kind: Kind::Test,
        paper: paper(
            0.0,
            None,
            "section IV: \"no signature of the structural changes\" in the energy",
        ),
        form: None,
    });
    /// `ln` of `<u_c^2>` of the largest over the smallest `delta`, late times.
    pub const UC2_DELTA_RATIO: EstimateId = EstimateId::declare(&Declaration {
        name: "uc2_delta_ratio",
        symbol: "ln <u_c^2>(delta_max)/<u_c^2>(delta_min)",
        relation: "<u_c^2> does not depend on delta (Fig. 3)",
        kind: Kind::Test,
        paper: paper(0.0, None, "Fig. 3: \"there is no dependence on delta\""),
        form: None,
    });
}

/// The estimates of this family, in report order.
pub(crate) const ESTIMATES: [EstimateId; 10] = [
    EstimateId::UC2_SLOPE,
    EstimateId::SIGMA_MAX_SLOPE,
    EstimateId::M_MAX_SLOPE,
    EstimateId::M_MAX_SLOPE_CORRECTED,
    EstimateId::ENERGY_SLOPE,
    EstimateId::ENERGY_SLOPE_CORRECTED,
    EstimateId::ENERGY_AMPLITUDE,
    EstimateId::ENERGY_AMPLITUDE_CORRECTED,
    EstimateId::ENERGY_KINK,
    EstimateId::UC2_DELTA_RATIO,
];

/// The paper's claims this family tests.
pub(crate) const CLAIMS: [Claim; 6] = [
    Claim {
        statement: "<u_c^2> decreases as t^(-2/3) at large t",
        figure: "Fig. 3",
        estimate: I::UC2_SLOPE,
        test: None,
    },
    Claim {
        statement: "<u_c^2> does not depend on delta",
        figure: "Fig. 3",
        estimate: I::UC2_DELTA_RATIO,
        test: None,
    },
    Claim {
        statement: "sigma_max ~ t^(2 x2/3 - x1) = t^-1.22 where it does not depend on delta",
        figure: "Fig. 4",
        estimate: I::SIGMA_MAX_SLOPE,
        test: None,
    },
    Claim {
        statement: "M_max ~ t^(2/3)",
        figure: "section III",
        estimate: I::M_MAX_SLOPE,
        test: None,
    },
    Claim {
        statement: "E ~ t^(-2/3)",
        figure: "section IV",
        estimate: I::ENERGY_SLOPE,
        test: None,
    },
    Claim {
        statement: "the energy shows no signature of the crossover t1",
        figure: "section IV",
        estimate: I::ENERGY_KINK,
        test: None,
    },
];

/// The growth family: `uc2_slope`, `sigma_max_slope`, `m_max_slope`, `energy_slope`.
pub(crate) fn estimate(a: &mut Pass<'_>) {
    uc2_slope(a);
    sigma_max_slope(a);
    m_max_slope(a);
    corrected(a, I::M_MAX_SLOPE, I::M_MAX_SLOPE_CORRECTED);
    energy_slope(a);
    corrected(a, I::ENERGY_SLOPE, I::ENERGY_SLOPE_CORRECTED);
    energy_amplitude(a, false);
    energy_amplitude(a, true);
    energy_kink(a);
    uc2_delta_ratio(a);
}

/// The usable points of a curve in `[lo, hi]`, as a pick.
fn pick_in(a: &Pass<'_>, curve: CurveRef, lo: f64, hi: f64) -> Pick {
    let xs = within(&usable(&curve.samples(a.data), a.cfg), lo, hi)
        .iter()
        .map(LogPoint::x)
        .collect();
    Pick { curve, xs }
}

/// The slope of `E` over `[t1, t_last]` minus that over `[t_c, t1]`, per case: the
/// paper's "no signature" of the crossover in the energy is a change of 0.
fn energy_kink(a: &mut Pass<'_>) {
    let mut d = Draft::new(
        I::ENERGY_KINK,
        "slope of E vs t over t1(delta, m_ref) <= t <= t_last minus its slope over t_c <= t <= t1, every point of each range; combined over cases",
    );
    let m = a.cfg.m_ref();
    for (case, _) in a.data.step_cases() {
        let (Ok(tc), Ok((t1, _))) = (
            coherence_time(case, m, a.cfg),
            crate::regime::rules::crossover_time(case, m, a.cfg),
        ) else {
            d.skip(format!("{}: no t_c or t1", case.name));
            continue;
        };
        let curve = CurveRef::System {
            case: case.name.clone(),
            table: TableId::Energy,
        };
        let earlier = pick_in(a, curve.clone(), tc, t1);
        let later = pick_in(a, curve, t1, f64::INFINITY);
        if earlier.xs.len() < a.cfg.window.min_points || later.xs.len() < a.cfg.window.min_points {
            d.skip(format!(
                "{}: too few energy points on one side of t1",
                case.name
            ));
            continue;
        }
        let measure = Measure::SlopeChange { later, earlier };
        match measure.evaluate(a.data, a.cfg, &|_| None) {
            Ok(Outcome::Value(v, se)) => {
                let mut p = Part::new(Some(&case.name), None, v, se);
                p.other.push(("t1".into(), t1));
                d.add(p, measure);
            }
            _ => d.skip(format!("{}: no fit", case.name)),
        }
    }
    a.finish(d);
}

/// `ln(<u_c^2>(delta_max) / <u_c^2>(delta_min))` at `m_ref` over the late decade of
/// their common times: 0 when `<u_c^2>` does not depend on `delta`.
fn uc2_delta_ratio(a: &mut Pass<'_>) {
    let mut d = Draft::new(
        I::UC2_DELTA_RATIO,
        "weighted mean over the common times of the last decade of ln(<u_c^2>(m_ref, t; largest delta) / <u_c^2>(m_ref, t; smallest delta))",
    );
    let cases = a.data.step_cases();
    let m = a.cfg.m_ref();
    let (Some((lo, _)), Some((hi, _))) = (cases.first(), cases.last()) else {
        d.e.insufficient("no step-law case");
        a.push(d.e, super::selection::Rule::Nothing);
        return;
    };
    if cases.len() < 2 {
        d.e.insufficient("one delta: nothing to compare");
        a.push(d.e, super::selection::Rule::Nothing);
        return;
    }
    let pick = |case: &CaseData| -> Option<Pick> {
        let (c, src) = size_series(case, Qty::Uc2, m, a.cfg.min_count, 2)?;
        let curve = CurveRef::Sized {
            case: case.name.clone(),
            qty: Qty::Uc2,
            src,
        };
        Some(pick_in(a, curve, last_decade(&c, a.cfg), f64::INFINITY))
    };
    let (Some(num), Some(den)) = (pick(hi), pick(lo)) else {
        d.e.insufficient(&format!("no <u_c^2> series at m = {m}"));
        a.push(d.e, super::selection::Rule::Nothing);
        return;
    };
    let measure = Measure::LogRatio { num, den };
    match measure.evaluate(a.data, a.cfg, &|_| None) {
        Ok(Outcome::Value(v, se)) => d.add(Part::new(None, Some(m), v, se), measure),
        _ => d.skip("no common late times".into()),
    }
    a.finish(d);
}

fn uc2_slope(a: &mut Pass<'_>) {
    let mut d = Draft::new(
        I::UC2_SLOPE,
        "power-law fit of <u_c^2>(m,t) vs t at the reference sizes over the last decade of usable times (t_last/10 <= t <= t_last, and t >= t_c(m)): the paper's t^(-2/3) holds \"at large t\"; combined over cases and sizes",
    );
    let cfg = a.cfg;
    for (case, _) in a.data.step_cases() {
        for &m in &cfg.reference_sizes {
            let Some((c, src)) = size_series(case, Qty::Uc2, m, cfg.min_count, 2) else {
                d.skip(format!("{} m={m}: no <u_c^2> series", case.name));
                continue;
            };
            let tc = match coherence_time(case, m, cfg) {
                Ok(t) => t,
                Err(w) => {
                    d.skip(format!("{}: {w}", case.name));
                    continue;
                }
            };
            let request = FitRequest {
                case: Some(&case.name),
                size: Some(m),
                curve: CurveRef::Sized {
                    case: case.name.clone(),
                    qty: Qty::Uc2,
                    src,
                },
                bounds: (tc.max(last_decade(&c, cfg)), f64::INFINITY),
                anchor: Anchor::All,
                variable: "t",
                sign: 1.0,
            };
            match a.power_fit(request) {
                Ok((p, measure)) => d.add(p, measure),
                Err(w) => d.skip(w),
            }
        }
    }
    a.finish(d);
}

/// The "large t" of the paper's `<u_c^2> ~ t^(-2/3)`: the last decade of usable
/// times, from the latest usable time at or before `t_last / 10` (so that the window
/// spans at least a decade on any schedule), or from the first usable time when the
/// series is shorter than a decade.
fn last_decade(c: &[crate::data::Sample], cfg: &crate::regime::AnalysisConfig) -> f64 {
    let pts = usable(c, cfg);
    let Some(last) = pts.last().map(LogPoint::x) else {
        return 0.0;
    };
    let edge = last / 10.0 * (1.0 + 1e-9);
    pts.iter()
        .map(LogPoint::x)
        .rfind(|&x| x <= edge)
        .or_else(|| pts.first().map(LogPoint::x))
        .unwrap_or(0.0)
}

/// A whole-system time series fitted from the case's global `t_c` on, up to the bound
/// `hi` computes from its points.
fn system_fit(
    a: &Pass<'_>,
    d: &mut Draft,
    case: &CaseData,
    table: TableId,
    hi: &dyn Fn(&[LogPoint]) -> Result<f64, String>,
    anchor: Anchor,
) {
    let Some(s) = case.time_series(table) else {
        d.skip(format!("{}: no {}", case.name, table.file_name()));
        return;
    };
    let tc = match coherence_time(case, a.cfg.m_ref(), a.cfg) {
        Ok(t) => t,
        Err(w) => {
            d.skip(format!("{}: {w} (no t_c)", case.name));
            return;
        }
    };
    let upper = match hi(&counted(&s.samples, a.cfg.min_count)) {
        Ok(h) => h,
        Err(w) => {
            d.skip(format!("{}: {w}", case.name));
            return;
        }
    };
    let request = FitRequest {
        case: Some(&case.name),
        size: None,
        curve: CurveRef::System {
            case: case.name.clone(),
            table,
        },
        bounds: (tc, upper),
        anchor,
        variable: "t",
        sign: 1.0,
    };
    match a.power_fit(request) {
        Ok((mut p, measure)) => {
            p.other.push(("t_c".into(), tc));
            d.add(p, measure);
        }
        Err(w) => d.skip(w),
    }
}

fn sigma_max_slope(a: &mut Pass<'_>) {
    let mut d = Draft::new(
        I::SIGMA_MAX_SLOPE,
        "power-law fit of sigma_max vs t from t_c until sigma_max falls below delta^2 for good, fit-range rule with the window starting at one of the first two usable times (the paper: the power law holds \"for short times\", where the curves do not depend on delta; later sigma_max levels off); combined over cases",
    );
    let min_count = a.cfg.min_count;
    for (case, delta) in a.data.step_cases() {
        let hi = |pts: &[LogPoint]| match falls_below(pts, delta * delta) {
            Crossing::At { x, .. } => Ok(x * (1.0 - 1e-9)),
            Crossing::Never(_) => Ok(f64::INFINITY),
            Crossing::Before(_) => Err("sigma_max below delta^2 from the start".to_string()),
            Crossing::NoData => Err(format!(
                "no usable sigma_max points (each needs at least {min_count} realizations: min_count)"
            )),
        };
        system_fit(
            a,
            &mut d,
            case,
            TableId::LargestSigma,
            &hi,
            Anchor::Start(2),
        );
    }
    a.finish(d);
}

fn m_max_slope(a: &mut Pass<'_>) {
    let mut d = Draft::new(
        I::M_MAX_SLOPE,
        "power-law fit of M_max vs t for t >= t_c, fit-range rule; combined over cases",
    );
    for (case, _) in a.data.step_cases() {
        system_fit(
            a,
            &mut d,
            case,
            TableId::LargestSize,
            &|_| Ok(f64::INFINITY),
            Anchor::Any,
        );
    }
    if !d.e.parts.is_empty() {
        d.e.note("the mean of the largest of ~N t^(-2/3) clusters carries extreme-value corrections (a slowly varying factor), so its effective exponent may sit below 2/3 at these sizes".into());
    }
    a.finish(d);
}

fn energy_slope(a: &mut Pass<'_>) {
    let mut d = Draft::new(
        I::ENERGY_SLOPE,
        "power-law fit of E vs t for t >= t_c (after the Haff regime and the formation of clusters), fit-range rule; combined over cases",
    );
    for (case, _) in a.data.step_cases() {
        system_fit(
            a,
            &mut d,
            case,
            TableId::Energy,
            &|_| Ok(f64::INFINITY),
            Anchor::Any,
        );
    }
    a.finish(d);
}

/// The exponent of the corrected power law `y = A t^p (1 + c t^(-1/3))` on the points
/// each component of `plain` fitted, combined over cases.
fn corrected(a: &mut Pass<'_>, plain: I, id: I) {
    let mut d = Draft::new(
        id,
        &format!(
            "fit of y = A t^p (1 + c t^(-1/3)) ({}) on the points of each component of {}; combined over cases",
            "crate::fit::correction",
            plain.name()
        ),
    );
    let parts = a.get(plain).map(|e| e.parts.clone()).unwrap_or_default();
    for (c, p) in a.components(plain).unwrap_or_default().iter().zip(&parts) {
        let Measure::Slope { pick, sign } = &c.measure else {
            continue;
        };
        let Some(f) = crate::fit::correction::fit(&pick.points(a.data), 1.0 / 3.0) else {
            d.skip(format!("{}: no corrected fit", p.who()));
            continue;
        };
        let mut q = Part::new(p.case.as_deref(), p.size, sign * f.p, f.p_se);
        q.range = p.range.clone();
        q.xs = pick.xs.clone();
        q.quality = (f.dof > 0).then(|| f.chi2 / f.dof as f64);
        q.other.push(("c".into(), f.c));
        q.other.push(("c_se".into(), f.c_se));
        q.other.push(("amplitude_ln".into(), f.ln_a));
        if !c.ok {
            q.status = Status::Unreliable;
            q.flaws.clone_from(&p.flaws);
            q.reason.clone_from(&p.reason);
        }
        if f.at_edge {
            q.unreliable(
                Flaw::Degenerate,
                format!(
                    "the correction's amplitude c = {} lies at the end of its range: p and c are not fixed apart",
                    crate::data::text::short(f.c)
                ),
            );
        }
        let limit = crate::fit::chi2_dof_limit(f.dof);
        if f.dof > 0 && f.chi2 / f.dof as f64 > limit {
            q.unreliable(
                Flaw::PoorFit,
                format!("chi2/dof = {:.2} (limit {limit:.2})", f.chi2 / f.dof as f64),
            );
        }
        let measure = Measure::Corrected {
            pick: pick.clone(),
            omega: 1.0 / 3.0,
            sign: *sign,
        };
        d.add(q, measure);
    }
    if d.is_empty() {
        d.skip(format!("no component of {}", plain.name()));
    }
    a.finish(d);
}

/// `E t^(2/3)` on the points of each component of `energy_slope`, combined over cases:
/// its weighted mean, or with `corrected` the limit of `A (1 + c t^(-1/3))`.
fn energy_amplitude(a: &mut Pass<'_>, corrected: bool) {
    let mut d = if corrected {
        Draft::new(
            I::ENERGY_AMPLITUDE_CORRECTED,
            "fit of E t^(2/3) = A (1 + c t^(-1/3)) (crate::fit::correction::fit_level) on the points of each component of energy_slope; A combined over cases",
        )
    } else {
        Draft::new(
            I::ENERGY_AMPLITUDE,
            "weighted mean of ln(E t^(2/3)) over the points of each component of energy_slope (reported as its exponential); combined over cases",
        )
    };
    let parts = a
        .get(I::ENERGY_SLOPE)
        .map(|e| e.parts.clone())
        .unwrap_or_default();
    for (c, p) in a
        .components(I::ENERGY_SLOPE)
        .unwrap_or_default()
        .iter()
        .zip(&parts)
    {
        let Measure::Slope { pick, .. } = &c.measure else {
            continue;
        };
        let measure = if corrected {
            Measure::CorrectedLevel {
                pick: pick.clone(),
                power: 2.0 / 3.0,
                omega: 1.0 / 3.0,
            }
        } else {
            Measure::Level {
                pick: pick.clone(),
                power: 2.0 / 3.0,
                scale: 1.0,
            }
        };
        let Ok(out) = measure.evaluate(a.data, a.cfg, &|_| None) else {
            d.skip(format!("{}: no energy level on its points", p.who()));
            continue;
        };
        let mut q = Part::new(p.case.as_deref(), None, out.value(), out.se());
        q.range = p.range.clone();
        q.xs = pick.xs.clone();
        if !c.ok {
            q.status = Status::Unreliable;
            q.flaws.clone_from(&p.flaws);
            q.reason.clone_from(&p.reason);
        }
        d.add(q, measure);
    }
    if d.is_empty() {
        d.skip("no component of energy_slope".into());
    }
    a.finish(d);
}

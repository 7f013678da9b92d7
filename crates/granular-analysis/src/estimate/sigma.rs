//! Velocity fluctuations inside clusters (the paper's eqs. 5-6, Figs. 1-2):
//! `sigma(t,delta) = delta^2 f1(t delta^(2/x1))` at fixed `m`,
//! `sigma(t,m) = f2(t / m^(x2/x1))` at fixed `delta`, `sigma ~ m^x2 t^-x1` early.
//!
//! | id | estimator | data used |
//! | --- | --- | --- |
//! | `x1` | 1-D collapse over `delta` of `sigma delta^-2` vs `t delta^a` at each reference size, `x1 = 2/a` | `t_c(m) <= t <= sigma_collapse_span t1(delta, m)` |
//! | `x1_slope` | `-`slope of `sigma(m,t)` vs `t` at the reference sizes | `t_c(m) <= t < t1(delta, m)` |
//! | `x2_over_x1` | 1-D collapse over sizes of `sigma` vs `t m^-c`, per case | sizes `m >= min_collapse_size`, each `t_c(m) <= t <= sigma_collapse_span t1(delta, m)` |
//! | `x2` | `c x1` | |
//! | `sigma_plateau` | the longest window after `t1` on which `sigma(m_ref, t)` is constant within errors and resolved ([`crate::fit::flat`]), per case, in octaves; the claim's test ("constant for a while": at least `plateau_min_octaves`) | consecutive usable points at `t >= t1(delta, m_ref)` |
//! | `sigma_plateau_level[<case>]` | `sigma / delta^2` on that window (weighted mean of its logarithm) | the window's points |
//! | `sigma_plateau_slope` | slope of `sigma(m_ref)` over `t1 ... 4 t1`, every point (secondary: a fixed window on the steep knee after `t1`) | `t1 <= t <= 4 t1` |
//!
//! **Constant for a while.** The paper: "at large times, sigma deviates from the power
//! law behaviour and is constant for a while". Per delta, among the windows of
//! consecutive usable points of the `m_ref` series after `t1` (at least the fit rules'
//! `min_points`), the widest in `ln t` whose power-law slope is within two standard
//! errors of zero, whose slope error is at most `plateau_max_slope_se` (resolved: able
//! to tell a plateau from a decay) and whose `chi2/dof` passes the fit rules' limit. It
//! is reported with its extent in octaves, its ends and its level `sigma / delta^2`
//! (with a jackknife error: the window's points are measured again on every replica).
//! The claim holds when every delta whose data after `t1` span at least
//! `plateau_min_octaves` has such a window at least that long; a delta whose data are
//! shorter cannot test it. Where there is no plateau the verdict says what the data
//! show: the flattest resolved window of at least that length and its slope. The
//! measurement and the verdict in words are in [`crate::estimate::plateau`].

use super::claims::{Claim, Judge};
use super::id::EstimateId as I;
use super::id::{Declaration, EstimateId, paper};
use super::pass::{Candidate, CollapseRequest, Draft, FitRequest, Pass, derived};
use super::plateau;
use super::selection::{CurveRef, Linear, Output};
use super::types::{Kind, Status};
use crate::collapse::ParamRange;
use crate::fit::Anchor;
use crate::regime::rules::{coherence_time, crossover_time_of};
use crate::regime::series::{Qty, Source, counted, pick_sizes, size_series, usable};
use crate::regime::{Crossing, falls_below};

/// The estimates of this family, each declared once.
impl EstimateId {
    /// `x1` from the collapse over `delta`.
    pub const X1: EstimateId = EstimateId::declare(&Declaration {
        name: "x1",
        symbol: "x1",
        relation: "sigma(t,delta) = delta^2 f1(t delta^(2/x1)) at fixed m",
        kind: Kind::Exponent,
        paper: paper(3.00, Some(0.06), "eq. (5a), collapse of Fig. 2a"),
        form: None,
    });
    /// `x1` from the power-law slope of `sigma`.
    pub const X1_SLOPE: EstimateId = EstimateId::declare(&Declaration {
        name: "x1_slope",
        symbol: "x1 (slope)",
        relation: "sigma ~ t^-x1 between the transient and the crossover",
        kind: Kind::Exponent,
        paper: paper(3.00, Some(0.06), "eq. (5a)"),
        form: None,
    });
    /// `x2/x1` from the collapse over sizes.
    pub const X2_OVER_X1: EstimateId = EstimateId::declare(&Declaration {
        name: "x2_over_x1",
        symbol: "x2/x1",
        relation: "sigma(t,m) = f2(t / m^(x2/x1)) at fixed delta",
        kind: Kind::Exponent,
        paper: paper(0.88, None, "Fig. 2b scaling t m^-0.88"),
        form: None,
    });
    /// `x2 = (x2/x1) x1`.
    pub const X2: EstimateId = EstimateId::declare(&Declaration {
        name: "x2",
        symbol: "x2",
        relation: "sigma ~ m^x2 t^-x1 at early times",
        kind: Kind::Exponent,
        paper: paper(2.66, Some(0.08), "eq. (5b), collapse of Fig. 2b"),
        form: None,
    });
    /// The longest flat window of `sigma(m_ref)` after `t1`, in octaves: "constant for
    /// a while" (module docs).
    pub const SIGMA_PLATEAU: EstimateId = EstimateId::declare(&Declaration {
        name: "sigma_plateau",
        symbol: "octaves of constant sigma after t1",
        relation: "sigma(m_ref, t) is constant within errors for a while after t1 (Fig. 1): the longest flat window after t1 (the shortest over the deltas that can test it)",
        kind: Kind::Test,
        paper: paper(
            1.0,
            None,
            "Fig. 1: \"sigma deviates from the power law and is constant for a while\", read as at least one octave",
        ),
        form: None,
    });
    /// `sigma / delta^2` on the flat window of one case (`sigma_plateau_level[<case>]`).
    pub const SIGMA_PLATEAU_LEVEL: EstimateId = EstimateId::declare(&Declaration {
        name: "sigma_plateau_level",
        symbol: "sigma/delta^2 on the plateau",
        relation: "the level of sigma(m_ref) on its flat window after t1, in units of delta^2",
        kind: Kind::Test,
        paper: None,
        form: None,
    });
    /// Slope of `sigma(m_ref)` over `[t1, 4 t1]` (secondary: a fixed window).
    pub const SIGMA_PLATEAU_SLOPE: EstimateId = EstimateId::declare(&Declaration {
        name: "sigma_plateau_slope",
        symbol: "d ln sigma/d ln t after t1",
        relation: "sigma is constant for a while after t1 (Fig. 1)",
        kind: Kind::Test,
        paper: paper(
            0.0,
            None,
            "Fig. 1: \"sigma deviates from the power law and is constant for a while\"",
        ),
        form: None,
    });
    /// `S` of the delta collapse of sigma at `t delta^0.66` (Fig. 2a).
    pub const PAPER_X1: EstimateId = EstimateId::declare(&Declaration {
        name: "paper_x1",
        symbol: "S (Fig. 2a, t delta^0.66)",
        relation: "sigma delta^-2 vs t delta^0.66 at fixed m collapses (paper's x1 = 3.00)",
        kind: Kind::Test,
        paper: None,
        form: Some((0.66, -2.0)),
    });
    /// `S` of the size collapse of sigma at `t m^-0.88` (Fig. 2b).
    pub const PAPER_X2_OVER_X1: EstimateId = EstimateId::declare(&Declaration {
        name: "paper_x2_over_x1",
        symbol: "S (Fig. 2b, t m^-0.88)",
        relation: "sigma vs t m^-0.88 at fixed delta collapses (paper's x2/x1 = 0.88)",
        kind: Kind::Test,
        paper: None,
        form: Some((-0.88, 0.0)),
    });
}

/// The estimates of this family, in report order.
pub(crate) const ESTIMATES: [EstimateId; 9] = [
    EstimateId::X1,
    EstimateId::X1_SLOPE,
    EstimateId::X2_OVER_X1,
    EstimateId::X2,
    EstimateId::SIGMA_PLATEAU,
    EstimateId::SIGMA_PLATEAU_LEVEL,
    EstimateId::SIGMA_PLATEAU_SLOPE,
    EstimateId::PAPER_X1,
    EstimateId::PAPER_X2_OVER_X1,
];

/// Method of `x2` when x1 comes from the delta collapse.
const X2_FROM_COLLAPSE: &str = "x2 = (x2/x1) * x1, with x1 from the delta collapse";
/// Method of `x2` when x1 comes from the power-law slope.
const X2_FROM_SLOPE: &str = "x2 = (x2/x1) * x1, with x1 from the power-law slope of sigma (the delta collapse is not a result)";

/// The paper's claims this family tests.
pub(crate) const CLAIMS: [Claim; 5] = [
    Claim {
        statement: "sigma(t, delta) = delta^2 f1(t delta^(2/x1)) at fixed m, x1 = 3.00 ± 0.06",
        figure: "Fig. 2a, eq. 5",
        estimate: I::X1,
        test: Some(I::PAPER_X1),
    },
    Claim {
        statement: "sigma decays as t^-x1 before the crossover, independent of delta, x1 = 3.00 ± 0.06",
        figure: "Fig. 1, eq. 5",
        estimate: I::X1_SLOPE,
        test: None,
    },
    Claim {
        statement: "sigma(t, m) = f2(t / m^(x2/x1)) at fixed delta, x2/x1 = 0.88",
        figure: "Fig. 2b",
        estimate: I::X2_OVER_X1,
        test: Some(I::PAPER_X2_OVER_X1),
    },
    Claim {
        statement: "x2 = 2.66 ± 0.08",
        figure: "eq. 6",
        estimate: I::X2,
        test: None,
    },
    Claim {
        statement: "after the crossover sigma is constant for a while",
        figure: "Fig. 1",
        estimate: I::SIGMA_PLATEAU,
        test: None,
    },
];

/// The verdict rules of this family: "constant for a while" is a statement, not a
/// number.
pub(crate) const JUDGES: [Judge; 1] = [Judge::Verdict(I::SIGMA_PLATEAU, plateau::verdict)];

/// The sigma family: `x1`, `x1_slope`, `x2_over_x1`, `x2`.
pub(crate) fn estimate(a: &mut Pass<'_>) {
    x1_collapse(a);
    x1_slope(a);
    x2_over_x1(a);
    x2(a);
    plateau::plateau(a);
    plateau_slope(a);
}

/// The slope of `sigma(m_ref)` over `[t1, 4 t1]`, every point (secondary: the claim's
/// test is [`plateau::plateau`]; this fixed window holds the steep knee just after `t1`).
fn plateau_slope(a: &mut Pass<'_>) {
    let mut d = Draft::new(
        I::SIGMA_PLATEAU_SLOPE,
        "power-law fit of sigma(m_ref, t) vs t over t1(delta, m_ref) <= t <= 4 t1, every point (no window choice); combined over cases; secondary (the claim's test is sigma_plateau)",
    );
    let cfg = a.cfg;
    let m = cfg.m_ref();
    for (case, _) in a.data.step_cases() {
        let Some((_, src)) = size_series(case, Qty::Sigma, m, cfg.min_count, 2) else {
            d.skip(format!("{} m={m}: no sigma series", case.name));
            continue;
        };
        let Ok((t1, _)) = crossover_time_of(case, src, cfg) else {
            d.skip(format!("{}: no crossover t1", case.name));
            continue;
        };
        let request = FitRequest {
            case: Some(&case.name),
            size: Some(m),
            curve: CurveRef::Sized {
                case: case.name.clone(),
                qty: Qty::Sigma,
                src,
            },
            bounds: (t1, 4.0 * t1),
            anchor: Anchor::All,
            variable: "t",
            sign: 1.0,
        };
        match a.power_fit(request) {
            Ok((mut p, measure)) => {
                // the window is fixed at two octaves: its length is not a flaw
                p.flaws.retain(|f| *f != super::types::Flaw::ShortWindow);
                if p.flaws.is_empty() {
                    p.status = Status::Ok;
                    p.reason = None;
                }
                p.other.push(("t1".into(), t1));
                d.add(p, measure);
            }
            Err(w) => d.skip(w),
        }
    }
    a.finish(d);
}

/// The `x1` the derived quantities use: the delta collapse when it is a result, else
/// the power-law slope when that is.
pub(crate) fn x1_used(a: &Pass<'_>) -> I {
    let ok = |id| a.get(id).is_some_and(|e| e.status == Status::Ok);
    if !ok(I::X1) && ok(I::X1_SLOPE) {
        I::X1_SLOPE
    } else {
        I::X1
    }
}

fn x1_collapse(a: &mut Pass<'_>) {
    let mut d = Draft::new(
        I::X1,
        "1-D collapse over delta of ln(sigma/delta^2) vs ln(t delta^a), a in [0.05, 3], x1 = 2/a; each curve for t_c(m) <= t <= sigma_collapse_span t1(delta, m) (power law, crossover, start of the plateau); per reference size, combined",
    );
    let cases = a.data.step_cases();
    if cases.len() < 2 {
        d.e.insufficient(&format!(
            "{} step-law case(s); the delta collapse needs at least two deltas",
            cases.len()
        ));
        a.push(d.e, super::selection::Rule::Nothing);
        return;
    }
    let cfg = a.cfg;
    let mut reference = None;
    for &m in &cfg.reference_sizes {
        let mut candidates = Vec::new();
        for (case, delta) in &cases {
            let Some((_, src)) =
                size_series(case, Qty::Sigma, m, cfg.min_count, cfg.min_curve_points)
            else {
                d.skip(format!("{} m={m}: no sigma series", case.name));
                continue;
            };
            match coherence_time(case, m, cfg) {
                Ok(tc) => candidates.push(Candidate {
                    param: *delta,
                    label: format!("delta={delta}, {}", src.label()),
                    curve: CurveRef::Sized {
                        case: case.name.clone(),
                        qty: Qty::Sigma,
                        src,
                    },
                    lo: tc,
                    hi: crossover_time_of(case, src, cfg)
                        .map_or(f64::INFINITY, |t| t.0 * cfg.sigma_collapse_span),
                    only: None,
                }),
                Err(why) => d.skip(format!("{}: {why}", case.name)),
            }
        }
        let request = CollapseRequest {
            candidates,
            params: vec![ParamRange::new("a", 0.05, 3.0)],
            gx: Linear::fixed(0.0, [1.0, 0.0]),
            gy: Linear::fixed(-2.0, [0.0, 0.0]),
            variable: "t",
        };
        match a.collapse(request) {
            Ok(c) => {
                let (mut p, measure) = c.part(Output::TwoOver(0), None, Some(m));
                p.other.push(("a=2/x1".into(), c.result.params[0]));
                d.add(p, measure);
                if reference.is_none() {
                    reference = Some((c, m));
                }
            }
            Err(why) => d.skip(format!("m={m}: {why}")),
        }
    }
    a.finish(d);
    let m = reference.as_ref().map(|r| r.1);
    a.paper_test(I::PAPER_X1, reference.as_ref().map(|r| &r.0), (None, m));
}

fn x1_slope(a: &mut Pass<'_>) {
    let mut d = Draft::new(
        I::X1_SLOPE,
        "power-law fit of sigma(m,t) vs t at the reference sizes for t_c(m) <= t < t1(delta, m), fit-range rule; combined over cases and sizes",
    );
    let cfg = a.cfg;
    for (case, delta) in a.data.step_cases() {
        for &m in &cfg.reference_sizes {
            let Some((c, src)) = size_series(case, Qty::Sigma, m, cfg.min_count, 2) else {
                d.skip(format!("{} m={m}: no sigma series", case.name));
                continue;
            };
            let tc = match coherence_time(case, m, cfg) {
                Ok(t) => t,
                Err(w) => {
                    d.skip(format!("{}: {w}", case.name));
                    continue;
                }
            };
            let after: Vec<_> = counted(&c, cfg.min_count)
                .into_iter()
                .filter(|p| p.x() >= tc * (1.0 - 1e-9))
                .collect();
            let hi = match falls_below(&after, delta * delta) {
                // the last observation before the crossing
                Crossing::At { x, .. } => x * (1.0 - 1e-9),
                Crossing::Never(_) => f64::INFINITY,
                Crossing::Before(_) | Crossing::NoData => {
                    d.skip(format!(
                        "{} {}: sigma below delta^2 already at t_c",
                        case.name,
                        src.label()
                    ));
                    continue;
                }
            };
            let request = FitRequest {
                case: Some(&case.name),
                size: Some(m),
                curve: CurveRef::Sized {
                    case: case.name.clone(),
                    qty: Qty::Sigma,
                    src,
                },
                bounds: (tc, hi),
                anchor: Anchor::Any,
                variable: "t",
                sign: -1.0,
            };
            match a.power_fit(request) {
                Ok((mut p, measure)) => {
                    p.other.push(("t_c".into(), tc));
                    d.add(p, measure);
                }
                Err(w) => d.skip(w),
            }
        }
    }
    if d.is_empty() {
        d.skip("no step-law case".into());
    }
    a.finish(d);
}

/// The sizes of one case's collapse over sizes (exact `m`, by `pick_sizes`) and
/// their curves, each for `t_c(m) <= t <= sigma_collapse_span t1(delta, m)`.
fn size_candidates(
    case: &crate::data::CaseData,
    sigma: &crate::data::SizeTable,
    cfg: &crate::regime::AnalysisConfig,
) -> (Vec<f64>, Vec<Candidate>) {
    let tc_of = |m: f64| coherence_time(case, m, cfg).ok();
    let usable_after_tc = |m: f64| match tc_of(m) {
        Some(tc) => usable(&sigma.at_size(m), cfg)
            .iter()
            .filter(|p| p.x() >= tc * (1.0 - 1e-9))
            .count(),
        None => 0,
    };
    let sizes = pick_sizes(
        sigma,
        &usable_after_tc,
        cfg.min_collapse_size,
        cfg.min_curve_points + 2,
        cfg.size_ratio,
        cfg.max_sizes,
    );
    let candidates = sizes
        .iter()
        .filter_map(|&m| {
            Some(Candidate {
                param: m,
                label: format!("m={m}"),
                curve: CurveRef::Sized {
                    case: case.name.clone(),
                    qty: Qty::Sigma,
                    src: Source::Exact(m),
                },
                lo: tc_of(m)?,
                hi: crossover_time_of(case, Source::Exact(m), cfg)
                    .map_or(f64::INFINITY, |t| t.0 * cfg.sigma_collapse_span),
                only: None,
            })
        })
        .collect();
    (sizes, candidates)
}

fn x2_over_x1(a: &mut Pass<'_>) {
    let mut d = Draft::new(
        I::X2_OVER_X1,
        "1-D collapse over sizes (exact m >= min_collapse_size, at least 1.4 apart, with min_curve_points + 2 usable times) of ln sigma vs ln(t m^-c), c in [0, 3], each curve for t_c(m) <= t <= sigma_collapse_span t1(delta, m); per step case, combined",
    );
    let cfg = a.cfg;
    let cases = a.data.step_cases();
    if cases.is_empty() {
        d.e.insufficient("no step-law case");
        a.push(d.e, super::selection::Rule::Nothing);
        return;
    }
    let ref_case = a.nearest_case(cfg.reference_delta);
    let mut reference = None;
    for (case, _) in cases {
        let Some(sigma) = &case.sigma else {
            d.skip(format!("{}: no sigma.csv", case.name));
            continue;
        };
        let (sizes, candidates) = size_candidates(case, sigma, cfg);
        let request = CollapseRequest {
            candidates,
            params: vec![ParamRange::new("c", 0.0, 3.0)],
            gx: Linear::fixed(0.0, [-1.0, 0.0]),
            gy: Linear::fixed(0.0, [0.0, 0.0]),
            variable: "t",
        };
        match a.collapse(request) {
            Ok(c) => {
                let (mut p, measure) = c.part(Output::Param(0), Some(&case.name), None);
                p.range = Some(super::types::Range {
                    variable: "m".into(),
                    lo: sizes.first().copied().unwrap_or(f64::NAN),
                    hi: sizes.last().copied().unwrap_or(f64::NAN),
                    points: c.result.quality.points,
                });
                d.add(p, measure);
                if ref_case.as_deref() == Some(case.name.as_str()) {
                    reference = Some(c);
                }
            }
            Err(why) => d.skip(format!("{}: {why}", case.name)),
        }
    }
    a.finish(d);
    let who = ref_case.clone();
    a.paper_test(
        I::PAPER_X2_OVER_X1,
        reference.as_ref(),
        (who.as_deref(), None),
    );
}

fn x2(a: &mut Pass<'_>) {
    let x1_id = x1_used(a);
    let method = if x1_id == I::X1_SLOPE {
        X2_FROM_SLOPE
    } else {
        X2_FROM_COLLAPSE
    };
    let (Some(c), Some(x1)) = (a.get(I::X2_OVER_X1).cloned(), a.get(x1_id).cloned()) else {
        return;
    };
    let (e, rule) = derived(I::X2, &[&c, &x1], |v| v[0] * v[1], method);
    a.push(e, rule);
}

//! Cluster-size distributions (the paper's eqs. 7-11, Figs. 7-9): the sticky-gas
//! scaling `N = t^(-4/3) f3(m / t^(2/3))` at large `m`, and at small `m`
//! `N = t^-alpha f4(m / t^(x1/x2))` (fixed `delta`), `f4(z) ~ z^-tau`,
//! `N = delta^-beta f5(m / delta^(2/x2))` (fixed `t`).
//!
//! | id | estimator | data used |
//! | --- | --- | --- |
//! | `alpha` | 1-D collapse over times of `N t^alpha` vs `m t^-b`, `b = x1/x2` from the sigma estimates (the paper's procedure) | the small-m region `small_m_min_size <= m < min(m*(t)/small_m_margin, m_x(t))` |
//! | `small_m_exponent` | the same collapse with `(alpha, b)` free (secondary) | same |
//! | `tau` | `-`slope of `N(m,t)` vs `m`, window anchored at the smallest sizes, at the latest time with a resolved small-m region | same region |
//! | `beta` | 1-D collapse over `delta` at fixed `t` of `N delta^beta` vs `m delta^-b'`, `b' = 2/x2` | same region at the fixed time |
//! | `delta_size_exponent` | the same with `(beta, b')` free (secondary) | same |
//! | `n_delta_slope[m=<m>]` | slope of `ln N(m; delta)` vs `ln delta` at the fixed time over every delta, at each of `delta_exponent_sizes` (the bin containing `m`) | the fixed time of `beta` |
//! | `n_delta_slope_fall` | `n_delta_slope` at the smallest minus the largest of those sizes inside every delta's small-m region: zero for one scaling form | same |
//! | `large_m_amplitude`, `large_m_exponent` | 2-D collapse over times of `N t^a` vs `m t^-b` (sticky law `4/3`, `2/3`) | `t >= t_c`, `m >= max(min_collapse_size, large_m_margin m*(t))`, sizes still compact (`sigma < <u_c^2>`) |

use super::claims::{Claim, Judge, Measured, Qualifier, find};
use super::id::EstimateId as I;
use super::id::{Declaration, EstimateId, Key, paper};
use super::pass::{Candidate, CollapseRequest, Draft, FitRequest, Pass, derived};
use super::selection::{Component, CurveRef, Linear, Measure, Output, Pick, Rule};
use super::types::{Estimate, Flaw, Kind, Part, Status};
use crate::collapse::ParamRange;
use crate::data::CaseData;
use crate::fit::Anchor;
use crate::regime::rules::{coherence_time, fixed_time, large_region, small_region};
use crate::regime::series::{n_curve, n_times, usable, within};

/// The estimates of this family, each declared once.
impl EstimateId {
    /// `alpha` of the small-m collapse in `t`.
    pub const ALPHA: EstimateId = EstimateId::declare(&Declaration {
        name: "alpha",
        symbol: "alpha",
        relation: "N(m,t) = t^-alpha f4(m / t^(x1/x2)), small m, fixed delta",
        kind: Kind::Exponent,
        paper: paper(1.56, None, "eq. (9), 1 + x1/(2 x2)"),
        form: None,
    });
    /// The free size exponent of the small-m collapse in `t`.
    pub const SMALL_M_EXPONENT: EstimateId = EstimateId::declare(&Declaration {
        name: "small_m_exponent",
        symbol: "x1/x2 (free small-m collapse, secondary)",
        relation: "the size scale of the small-m collapse, m / t^b",
        kind: Kind::Exponent,
        paper: paper(3.00 / 2.66, None, "eq. (8), m / t^(x1/x2)"),
        form: None,
    });
    /// `tau`.
    pub const TAU: EstimateId = EstimateId::declare(&Declaration {
        name: "tau",
        symbol: "tau",
        relation: "f4(z) ~ z^-tau for small z: N ~ m^-tau for m << m*",
        kind: Kind::Exponent,
        paper: paper(1.75, Some(0.08), "Fig. 9a, f4(z) ~ z^-tau"),
        form: None,
    });
    /// `beta` of the small-m collapse in `delta`.
    pub const BETA: EstimateId = EstimateId::declare(&Declaration {
        name: "beta",
        symbol: "beta",
        relation: "N(m,delta) = delta^-beta f5(m / delta^(2/x2)), small m, fixed t",
        kind: Kind::Exponent,
        paper: paper(0.37, None, "eq. (11), 1/x2"),
        form: None,
    });
    /// The free size exponent of the small-m collapse in `delta`.
    pub const DELTA_SIZE_EXPONENT: EstimateId = EstimateId::declare(&Declaration {
        name: "delta_size_exponent",
        symbol: "2/x2 (free delta collapse, secondary)",
        relation: "size scale of the delta collapse, m / delta^b'",
        kind: Kind::Exponent,
        paper: paper(2.0 / 2.66, None, "eq. (10), m / delta^(2/x2)"),
        form: None,
    });
    /// The delta exponent of `N(m; delta)` at one fixed size (`n_delta_slope[m=<m>]`).
    pub const N_DELTA_SLOPE: EstimateId = EstimateId::declare(&Declaration {
        name: "n_delta_slope",
        symbol: "d ln N/d ln delta at fixed m",
        relation: "N(m, delta) at fixed m and t: one scaling form N = delta^-beta f5(m / delta^b') with f5(z) ~ z^-tau makes it tau b' - beta at every m << m*",
        kind: Kind::Exponent,
        paper: None,
        form: None,
    });
    /// How much the delta exponent at fixed `m` changes across the small-m region.
    pub const N_DELTA_SLOPE_FALL: EstimateId = EstimateId::declare(&Declaration {
        name: "n_delta_slope_fall",
        symbol: "change of d ln N/d ln delta over the small-m region",
        relation: "d ln N/d ln delta at the smallest minus the largest size inside every delta's small-m region = 0 (one scaling form)",
        kind: Kind::Check,
        paper: None,
        form: None,
    });
    /// Amplitude exponent of the large-m collapse.
    pub const LARGE_M_AMPLITUDE: EstimateId = EstimateId::declare(&Declaration {
        name: "large_m_amplitude",
        symbol: "a (large-m collapse, 4/3)",
        relation: "N(m,t) = t^-a f3(m / t^b), large m",
        kind: Kind::Exponent,
        paper: paper(4.0 / 3.0, None, "eq. (7), sticky-gas t^(-4/3)"),
        form: None,
    });
    /// Size exponent of the large-m collapse.
    pub const LARGE_M_EXPONENT: EstimateId = EstimateId::declare(&Declaration {
        name: "large_m_exponent",
        symbol: "b (large-m collapse, 2/3)",
        relation: "size scale of the large-m collapse, m / t^b",
        kind: Kind::Exponent,
        paper: paper(2.0 / 3.0, None, "eq. (7), sticky-gas m / t^(2/3)"),
        form: None,
    });
    /// `S` of the large-m collapse at the sticky-gas `4/3`, `2/3` (Fig. 8).
    pub const PAPER_LARGE_M: EstimateId = EstimateId::declare(&Declaration {
        name: "paper_large_m",
        symbol: "S (Fig. 8, t^(4/3), t^(2/3))",
        relation: "t^(4/3) N vs m / t^(2/3) collapses at large m",
        kind: Kind::Test,
        paper: None,
        form: Some((-2.0 / 3.0, 4.0 / 3.0)),
    });
    /// `S` of the small-m collapse in `t` at `alpha = 1 + x1/(2 x2)`, `x1/x2` (Fig. 9a).
    pub const PAPER_ALPHA: EstimateId = EstimateId::declare(&Declaration {
        name: "paper_alpha",
        symbol: "S (Fig. 9a, alpha = 1.56)",
        relation: "t^1.56 N vs m / t^1.128 collapses at small m (x1 = 3.00, x2 = 2.66)",
        kind: Kind::Test,
        paper: None,
        form: Some((-3.00 / 2.66, 1.0 + 3.00 / (2.0 * 2.66))),
    });
    /// `S` of the small-m collapse in `delta` at `beta = 1/x2`, `2/x2` (Fig. 9b).
    pub const PAPER_BETA: EstimateId = EstimateId::declare(&Declaration {
        name: "paper_beta",
        symbol: "S (Fig. 9b, beta = 0.376)",
        relation: "delta^0.376 N vs m / delta^0.752 collapses at small m, fixed t (x2 = 2.66)",
        kind: Kind::Test,
        paper: None,
        form: Some((-2.0 / 2.66, 1.0 / 2.66)),
    });
}

/// The estimates of this family, in report order.
pub(crate) const ESTIMATES: [EstimateId; 12] = [
    EstimateId::ALPHA,
    EstimateId::SMALL_M_EXPONENT,
    EstimateId::TAU,
    EstimateId::BETA,
    EstimateId::DELTA_SIZE_EXPONENT,
    EstimateId::N_DELTA_SLOPE,
    EstimateId::N_DELTA_SLOPE_FALL,
    EstimateId::LARGE_M_AMPLITUDE,
    EstimateId::LARGE_M_EXPONENT,
    EstimateId::PAPER_LARGE_M,
    EstimateId::PAPER_ALPHA,
    EstimateId::PAPER_BETA,
];

/// Standing caveat on the free size exponents of the small-m collapses.
const WEAK_2D: &str = "secondary estimate: where N(m) is close to a pure power law in the region, the free 2-D collapse is constrained only along alpha - tau b = const, so b can be biased far beyond its fit error by small corrections to scaling (the paper: 'possible to obtain data collapse for a range of x2'); alpha and beta use b from the sigma estimates";

/// The paper's claims this family tests.
pub(crate) const CLAIMS: [Claim; 5] = [
    Claim {
        statement: "N(m, t) = t^(-4/3) f3(m / t^(2/3)) at large m (sticky gas)",
        figure: "Fig. 8, eq. 7",
        estimate: I::LARGE_M_AMPLITUDE,
        test: Some(I::PAPER_LARGE_M),
    },
    Claim {
        statement: "the size scale of the large-m collapse is t^(2/3)",
        figure: "Fig. 8, eq. 7",
        estimate: I::LARGE_M_EXPONENT,
        test: None,
    },
    Claim {
        statement: "N(m, t) = t^-alpha f4(m / t^(x1/x2)) at small m, alpha = 1 + x1/(2 x2) = 1.56",
        figure: "Fig. 9a, eqs. 8-9",
        estimate: I::ALPHA,
        test: Some(I::PAPER_ALPHA),
    },
    Claim {
        statement: "f4(z) ~ z^-tau at small z, tau = 1.75 ± 0.08",
        figure: "Fig. 9a",
        estimate: I::TAU,
        test: None,
    },
    Claim {
        statement: "N(m, delta) = delta^-beta f5(m / delta^(2/x2)) at small m, beta = 1/x2 = 0.37",
        figure: "Fig. 9b, eqs. 10-11",
        estimate: I::BETA,
        test: Some(I::PAPER_BETA),
    },
];

/// The qualifiers of this family: `beta` is one exponent only if the delta dependence
/// at fixed `m` is.
pub(crate) const JUDGES: [Judge; 1] = [Judge::Qualifier(I::BETA, no_single_form)];

/// The size-distribution family: `alpha`, `small_m_exponent`, `tau`, `beta`,
/// `delta_size_exponent`, `large_m_amplitude`, `large_m_exponent`.
pub(crate) fn estimate(a: &mut Pass<'_>) {
    small_m_time(a);
    tau(a);
    small_m_delta(a);
    delta_exponents(a);
    large_m(a);
}

/// The curves `N(m, t)` of one case over its times, with their small-m (or large-m)
/// regions.
fn n_candidates(a: &Pass<'_>, case: &CaseData, small: bool) -> Vec<Candidate> {
    let tc = coherence_time(case, a.cfg.m_ref(), a.cfg).ok();
    n_times(case)
        .into_iter()
        .filter_map(|t| {
            let (lo, hi) = if small {
                small_region(case, t, a.cfg)?
            } else {
                if t < tc? * (1.0 - 1e-9) {
                    return None;
                }
                large_region(case, t, a.cfg)?
            };
            Some(Candidate {
                param: t,
                label: format!("t={t}"),
                curve: CurveRef::Distribution {
                    case: case.name.clone(),
                    t,
                },
                lo,
                hi,
                only: None,
            })
        })
        .collect()
}

fn has_distribution(case: &CaseData) -> bool {
    case.cluster_number.is_some() || case.cluster_number_binned.is_some()
}

fn small_m_time(a: &mut Pass<'_>) {
    let mut alpha = Draft::new(
        I::ALPHA,
        "1-D collapse over times of ln(N t^alpha) vs ln(m t^-b) with b = x1/x2 = 1/(x2/x1) from the sigma collapse over sizes (the paper's procedure), alpha in [0, 4], binned sizes in the small-m region small_m_min_size <= m < min(m*(t)/small_m_margin, m_x(t)) (m_x: where N(m,t) falls below excess_factor times the exact sticky-gas distribution); per step case, combined",
    );
    let mut free = Draft::new(
        I::SMALL_M_EXPONENT,
        "2-D collapse over times of ln(N t^alpha) vs ln(m t^-b), alpha in [0, 4], b in [0.05, 3], same region as alpha; per step case, combined (the free alpha is param0 of the parts)",
    );
    let c = a.get(I::X2_OVER_X1).cloned();
    // x1/x2 = 1/(x2/x1)
    let b_fixed = c.as_ref().and_then(|e| e.value).map(|c| 1.0 / c);
    let ref_case = a.nearest_case(a.cfg.reference_delta);
    let mut reference = None;
    for (case, _) in a.data.step_cases() {
        if !has_distribution(case) {
            alpha.skip(format!("{}: no cluster_number tables", case.name));
            continue;
        }
        let two_d = CollapseRequest {
            candidates: n_candidates(a, case, true),
            params: vec![
                ParamRange::new("alpha", 0.0, 4.0),
                ParamRange::new("b", 0.05, 3.0),
            ],
            gx: Linear::fixed(0.0, [0.0, -1.0]),
            gy: Linear::fixed(0.0, [1.0, 0.0]),
            variable: "m",
        };
        match a.collapse(two_d) {
            Ok(col) => {
                let (p, m) = col.part(Output::Param(1), Some(&case.name), None);
                free.add(p, m);
                if ref_case.as_deref() == Some(case.name.as_str()) {
                    reference = Some(col);
                }
            }
            Err(w) => free.skip(format!("{}: {w}", case.name)),
        }
        let Some(bf) = b_fixed else { continue };
        let one_d = CollapseRequest {
            candidates: n_candidates(a, case, true),
            params: vec![ParamRange::new("alpha", 0.0, 4.0)],
            gx: Linear::of(I::X2_OVER_X1, |c| -1.0 / c, [0.0, 0.0]),
            gy: Linear::fixed(0.0, [1.0, 0.0]),
            variable: "m",
        };
        match a.collapse(one_d) {
            Ok(col) => {
                let (mut p, m) = col.part(Output::Param(0), Some(&case.name), None);
                p.other.push(("b".into(), bf));
                alpha.add(p, m);
            }
            Err(w) => alpha.skip(format!("{}: {w}", case.name)),
        }
    }
    match (b_fixed, &c) {
        (Some(_), Some(c)) => {
            alpha.uses(c);
            a.finish(alpha);
        }
        _ => {
            alpha.e.insufficient("needs x2/x1 from the sigma collapse");
            a.push(alpha.e, Rule::Nothing);
        }
    }
    free.e.note(WEAK_2D.into());
    a.finish(free);
    a.paper_test(
        I::PAPER_ALPHA,
        reference.as_ref(),
        (ref_case.as_deref(), None),
    );
}

fn tau(a: &mut Pass<'_>) {
    let mut d = Draft::new(
        I::TAU,
        "-slope of N(m,t) vs m (binned sizes) in the small-m region small_m_min_size <= m < min(m*(t)/small_m_margin, m_x(t)) at the latest time where it holds enough sizes, fit window anchored at the two smallest sizes; combined over cases",
    );
    let cfg = a.cfg;
    for (case, _) in a.data.step_cases() {
        let mut found = false;
        for t in n_times(case).into_iter().rev() {
            let Some((lo, hi)) = small_region(case, t, cfg) else {
                continue;
            };
            if within(&usable(&n_curve(case, t), cfg), lo, hi).len() < cfg.window.min_points {
                continue;
            }
            found = true;
            let request = FitRequest {
                case: Some(&case.name),
                size: None,
                curve: CurveRef::Distribution {
                    case: case.name.clone(),
                    t,
                },
                bounds: (lo, hi),
                anchor: Anchor::Start(2),
                variable: "m",
                sign: -1.0,
            };
            match a.power_fit(request) {
                Ok((mut p, m)) => {
                    p.other.push(("t".into(), t));
                    p.other.push(("m*".into(), hi * cfg.small_m_margin));
                    d.add(p, m);
                }
                Err(w) => d.skip(format!("{w} at t={t}")),
            }
            break;
        }
        if !found {
            d.skip(format!(
                "{}: no time with >= {} sizes in the small-m region (m* unresolved or fragmentation regime not reached)",
                case.name, cfg.window.min_points
            ));
        }
    }
    a.finish(d);
}

/// The small-m curves of every delta at time `t`; cases without a region are skipped.
fn delta_candidates(a: &Pass<'_>, t: f64, skipped: &mut Vec<String>) -> Vec<Candidate> {
    a.data
        .step_cases()
        .into_iter()
        .filter_map(|(case, delta)| match small_region(case, t, a.cfg) {
            Some((lo, hi)) => Some(Candidate {
                param: delta,
                label: format!("delta={delta}"),
                curve: CurveRef::Distribution {
                    case: case.name.clone(),
                    t,
                },
                lo,
                hi,
                only: None,
            }),
            None => {
                skipped.push(format!(
                    "{}: m*(t={t}) unresolved or below the smallest size",
                    case.name
                ));
                None
            }
        })
        .collect()
}

fn small_m_delta(a: &mut Pass<'_>) {
    let mut beta = Draft::new(
        I::BETA,
        "1-D collapse over deltas at fixed t of ln(N delta^beta) vs ln(m delta^-b') with b' = 2/x2 from the sigma estimates (the paper's procedure), beta in [-2, 3], binned sizes in the small-m region of each delta at the fixed time (the common time at which most deltas have one)",
    );
    let mut free = Draft::new(
        I::DELTA_SIZE_EXPONENT,
        "2-D collapse over deltas at fixed t of ln(N delta^beta) vs ln(m delta^-b'), beta in [-2, 3], b' in [0.05, 3], same region as beta (the free beta is param0 of the part)",
    );
    let n = a.data.step_cases().len();
    let t = match fixed_time(a.data, a.cfg) {
        _ if n < 2 => Err(format!(
            "{n} step-law case(s); the delta collapse needs at least two deltas"
        )),
        None => Err("no time observed by every step case".to_string()),
        Some(t) => Ok(t),
    };
    let t = match t {
        Ok(t) => t,
        Err(why) => {
            beta.e.insufficient(&why);
            free.e.insufficient(&why);
            a.push(free.e, Rule::Nothing);
            a.push(beta.e, Rule::Nothing);
            return;
        }
    };
    let mut skip2 = Vec::new();
    let two_d = CollapseRequest {
        candidates: delta_candidates(a, t, &mut skip2),
        params: vec![
            ParamRange::new("beta", -2.0, 3.0),
            ParamRange::new("b'", 0.05, 3.0),
        ],
        gx: Linear::fixed(0.0, [0.0, -1.0]),
        gy: Linear::fixed(0.0, [1.0, 0.0]),
        variable: "m",
    };
    skip2.into_iter().for_each(|s| free.skip(s));
    let mut reference = None;
    match a.collapse(two_d) {
        Ok(col) => {
            let (mut p, m) = col.part(Output::Param(1), None, None);
            p.other.push(("t".into(), t));
            free.add(p, m);
            reference = Some(col);
        }
        Err(w) => free.skip(format!("t={t}: {w}")),
    }
    free.e.note(WEAK_2D.into());
    a.finish(free);
    a.paper_test(I::PAPER_BETA, reference.as_ref(), (None, None));
    let x2 = a.get(I::X2).cloned();
    let Some(bf) = x2.as_ref().and_then(|e| e.value).map(|x| 2.0 / x) else {
        beta.e.insufficient("needs x2 from the sigma estimates");
        a.push(beta.e, Rule::Nothing);
        return;
    };
    let mut skipped = Vec::new();
    let one_d = CollapseRequest {
        candidates: delta_candidates(a, t, &mut skipped),
        params: vec![ParamRange::new("beta", -2.0, 3.0)],
        gx: Linear::of(I::X2, |x| -2.0 / x, [0.0, 0.0]),
        gy: Linear::fixed(0.0, [1.0, 0.0]),
        variable: "m",
    };
    skipped.into_iter().for_each(|s| beta.skip(s));
    match a.collapse(one_d) {
        Ok(col) => {
            let (mut p, m) = col.part(Output::Param(0), None, None);
            p.other.push(("t".into(), t));
            p.other.push(("b'".into(), bf));
            beta.add(p, m);
        }
        Err(w) => beta.skip(format!("t={t}: {w}")),
    }
    if let Some(x2) = &x2 {
        beta.uses(x2);
    }
    a.finish(beta);
}

/// `n_delta_slope[m=<m>]` at each of `delta_exponent_sizes` and `n_delta_slope_fall`
/// (module docs), at the fixed time of `beta` (none with fewer than two deltas).
fn delta_exponents(a: &mut Pass<'_>) {
    let cfg = a.cfg;
    let Some(t) = fixed_time(a.data, cfg).filter(|_| a.data.step_cases().len() >= 2) else {
        return;
    };
    // the size exponent beta was measured with, for the words
    let b_fixed = a
        .get(I::BETA)
        .and_then(|e| e.parts.first())
        .and_then(|p| p.get("b'"))
        .unwrap_or(f64::NAN);
    let cases = a.data.step_cases();
    let region_hi = cases
        .iter()
        .filter_map(|(c, _)| small_region(c, t, cfg).map(|r| r.1))
        .reduce(f64::min);
    let mut inside = Vec::new();
    for &m in &cfg.delta_exponent_sizes {
        let in_region = region_hi.is_some_and(|hi| m >= cfg.small_m_min_size && m <= hi);
        let (e, rule) = delta_exponent(a, t, m, in_region);
        if in_region && e.value.is_some() {
            inside.push(e.clone());
        }
        a.push(e, rule);
    }
    let (Some(first), Some(last)) = (inside.first(), inside.last().filter(|_| inside.len() >= 2))
    else {
        let mut e = Estimate::new(I::N_DELTA_SLOPE_FALL, "difference of own estimates");
        e.relation = Some(I::N_DELTA_SLOPE_FALL.relation().to_string());
        e.insufficient(&format!(
            "fewer than two of the sizes {:?} with a delta exponent lie in every delta's small-m region at t = {t}",
            cfg.delta_exponent_sizes
        ));
        a.push(e, Rule::Nothing);
        return;
    };
    let (mut e, rule) = derived(
        I::N_DELTA_SLOPE_FALL,
        &[first, last],
        |v| v[0] - v[1],
        "difference of own estimates: n_delta_slope at the smallest minus the largest size inside every delta's small-m region",
    );
    let mut p = Part::new(
        None,
        None,
        e.value.unwrap_or(f64::NAN),
        e.fit_se.unwrap_or(f64::NAN),
    );
    let size = |x: &Estimate| x.parts.first().and_then(|q| q.size).unwrap_or(f64::NAN);
    let decades = first
        .parts
        .first()
        .and_then(|q| q.get("decades"))
        .unwrap_or(f64::NAN);
    p.other = vec![
        ("t".into(), t),
        ("m_from".into(), size(first)),
        ("m_to".into(), size(last)),
        ("decades".into(), decades),
        ("b'".into(), b_fixed),
    ];
    e.parts.push(p);
    e.relation = Some(I::N_DELTA_SLOPE_FALL.relation().to_string());
    a.push(e, rule);
}

/// `n_delta_slope[m=<m>]`: the line `ln N` vs `ln delta` through the bin containing `m`
/// of every delta at time `t`.
fn delta_exponent(a: &Pass<'_>, t: f64, m: f64, in_region: bool) -> (Estimate, Rule) {
    let mut e = Estimate::new(
        Key::of_case(
            I::N_DELTA_SLOPE,
            &format!("m={}", crate::data::text::short(m)),
        ),
        "weighted line ln N(m, t) vs ln delta through every step case at the fixed time of beta, N of the logarithmic bin containing m (binned N per unit m)",
    );
    e.symbol = format!("d ln N/d ln delta at m = {}", crate::data::text::short(m));
    let mut points = Vec::new();
    for (case, delta) in a.data.step_cases() {
        let pts = usable(&n_curve(case, t), a.cfg);
        let near = pts
            .iter()
            .min_by(|p, q| (p.lx - m.ln()).abs().total_cmp(&(q.lx - m.ln()).abs()))
            .filter(|p| (p.lx - m.ln()).abs() < 0.1);
        if let Some(p) = near {
            let curve = CurveRef::Distribution {
                case: case.name.clone(),
                t,
            };
            points.push((
                delta,
                Pick {
                    curve,
                    xs: vec![p.x()],
                },
            ));
        }
    }
    let measure = Measure::AcrossCases { points };
    let Ok(out) = measure.evaluate(a.data, a.cfg, &|_| None) else {
        e.insufficient(&format!(
            "fewer than two deltas with a usable N at m = {m}, t = {t}"
        ));
        return (e, Rule::Nothing);
    };
    let Measure::AcrossCases { points } = &measure else {
        return (e, Rule::Nothing);
    };
    let ds: Vec<f64> = points.iter().map(|p| p.0).collect();
    let lo = ds.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = ds.iter().copied().fold(0.0, f64::max);
    let mut p = Part::new(None, Some(m), out.value(), out.se());
    if let super::selection::Outcome::Fit(f, _) = &out {
        p.quality = Some(f.chi2_dof());
    }
    p.other = vec![
        ("t".into(), t),
        ("deltas".into(), ds.len() as f64),
        ("decades".into(), (hi / lo).log10()),
        ("in_region".into(), f64::from(u8::from(in_region))),
    ];
    if ds.len() < 3 {
        p.unreliable(
            Flaw::TooFewCurves,
            format!("{} deltas: two points always lie on a line", ds.len()),
        );
    }
    let ok = p.status == Status::Ok;
    e.set(p.value, p.se);
    if !ok {
        e.unreliable(&p.flaws.clone(), &p.reason.clone().unwrap_or_default());
    }
    if !in_region {
        e.note("outside the small-m region of some delta at this time: not part of the scaling form's test".into());
    }
    e.parts.push(p);
    let rule = Rule::Combine(vec![Component {
        measure,
        weight_se: out.se(),
        ok,
    }]);
    (e, rule)
}

/// [`Qualifier::NoSingleForm`] for `beta` when `n_delta_slope_fall` differs from zero by
/// more than twice its combined error.
fn no_single_form(m: &Measured<'_>, all: &[Measured<'_>]) -> Option<Qualifier> {
    let fall = find(all, &Key::from(I::N_DELTA_SLOPE_FALL))?;
    let (v, err) = (fall.estimate.value?, fall.error()?);
    if v.abs() <= 2.0 * err || err <= 0.0 {
        return None;
    }
    let p = fall.estimate.parts.first()?;
    let end = |k: usize| -> Option<(f64, Option<f64>)> {
        let x = find(all, fall.estimate.inputs.get(k)?)?;
        Some((x.estimate.value?, x.stat))
    };
    let ((from, from_se), (to, to_se)) = (end(0)?, end(1)?);
    let b = m
        .estimate
        .parts
        .first()
        .and_then(|q| q.get("b'"))
        .or(p.get("b'"))
        .filter(|b| b.is_finite());
    Some(Qualifier::NoSingleForm {
        m_from: p.get("m_from")?,
        from,
        from_se,
        m_to: p.get("m_to")?,
        to,
        to_se,
        apart: v.abs() / err,
        decades: p.get("decades").unwrap_or(f64::NAN),
        size_exponent: b,
    })
}

fn large_m(a: &mut Pass<'_>) {
    let method = "2-D collapse over times of ln(N t^a) vs ln(m t^-b), a in [0, 4], b in [0.05, 2], binned sizes m >= max(min_collapse_size, large_m_margin m*(t)) that are still compact (sigma < <u_c^2>), times t >= t_c; per step case, combined";
    let mut amp = Draft::new(I::LARGE_M_AMPLITUDE, method);
    let mut size = Draft::new(I::LARGE_M_EXPONENT, method);
    let ref_case = a.nearest_case(a.cfg.reference_delta);
    let mut reference = None;
    for (case, _) in a.data.step_cases() {
        if !has_distribution(case) {
            let why = format!("{}: no cluster_number tables", case.name);
            amp.skip(why.clone());
            size.skip(why);
            continue;
        }
        let request = CollapseRequest {
            candidates: n_candidates(a, case, false),
            params: vec![
                ParamRange::new("a", 0.0, 4.0),
                ParamRange::new("b", 0.05, 2.0),
            ],
            gx: Linear::fixed(0.0, [0.0, -1.0]),
            gy: Linear::fixed(0.0, [1.0, 0.0]),
            variable: "m",
        };
        match a.collapse(request) {
            Ok(col) => {
                let (p, m) = col.part(Output::Param(0), Some(&case.name), None);
                amp.add(p, m);
                let (p, m) = col.part(Output::Param(1), Some(&case.name), None);
                size.add(p, m);
                if ref_case.as_deref() == Some(case.name.as_str()) {
                    reference = Some(col);
                }
            }
            Err(w) => {
                let why = format!("{}: {w}", case.name);
                amp.skip(why.clone());
                size.skip(why);
            }
        }
    }
    a.finish(amp);
    a.finish(size);
    a.paper_test(
        I::PAPER_LARGE_M,
        reference.as_ref(),
        (ref_case.as_deref(), None),
    );
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::estimate::claims::{judge, verdict_text};

    fn valued(key: Key, v: f64, part: Option<Part>, inputs: &[Key]) -> Estimate {
        let mut e = Estimate::new(key, "test");
        e.set(v, 0.01);
        e.parts.extend(part);
        e.inputs = inputs.to_vec();
        e
    }

    #[test]
    fn beta_says_when_the_delta_dependence_is_not_one_exponent() {
        let small = Key::of_case(I::N_DELTA_SLOPE, "m=2");
        let large = Key::of_case(I::N_DELTA_SLOPE, "m=30");
        let mut bp = Part::new(None, None, 0.05, 0.03);
        bp.other.push(("b'".into(), 0.74));
        let beta = valued(I::BETA.into(), 0.05, Some(bp), &[]);
        let x = valued(small.clone(), 1.40, None, &[]);
        let y = valued(large.clone(), 0.90, None, &[]);
        let text = |fall: f64, se: f64| {
            let mut p = Part::new(None, None, fall, se);
            p.other = vec![
                ("m_from".into(), 2.0),
                ("m_to".into(), 30.0),
                ("decades".into(), 0.9),
            ];
            let f = valued(
                I::N_DELTA_SLOPE_FALL.into(),
                fall,
                Some(p),
                &[small.clone(), large.clone()],
            );
            let m = |e| Measured {
                estimate: e,
                stat: Some(0.05),
                syst: None,
            };
            let all = [
                m(&beta),
                m(&x),
                m(&y),
                Measured {
                    stat: Some(se),
                    ..m(&f)
                },
            ];
            let (v, q) = judge(&all[0], &all);
            verdict_text(&v.unwrap(), &q)
        };
        let t = text(0.5, 0.05);
        assert!(
            t.contains("no single scaling form: the delta exponent at fixed m falls from 1.400 ± 0.050 (m = 2) to 0.900 ± 0.050 (m = 30), 10.0 σ apart"),
            "{t}"
        );
        assert!(t.contains("delta^0.74 (2/x2)"), "{t}");
        // a change within twice its error is no finding
        assert!(!text(0.08, 0.05).contains("no single"));
    }
}

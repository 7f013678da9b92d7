//! Correlation functions and the Porod law (the earlier papers' side of the story,
//! `docs/correlations.md`): length scales, cusp exponents, the floor and tail of
//! `S(k)`, and the time at which the occupation field leaves the sticky-gas form.
//!
//! | id | estimator | data used |
//! | --- | --- | --- |
//! | `corr_length_slope[<case>]` | power-law fit of `L_v(t)` (half-height of the velocity `C`) | `t >= T_MIN`, fit-range rule |
//! | `cusp_exponent[<case>:<window>]` | weighted mean over the window's times of `alpha` of `C_v(r) = c - a r^alpha` (`c` free) | `1 box <= r <= L_v/2` (`velocity_cusp_span`) |
//! | `tail_exponent[<case>:<window>]` | `theta` of `S_v = F + A k^-theta` | `1/L_v <= k <= k_N` |
//! | `occupation_cusp_exponent[..]` | the same for the occupation field (`L_phi`: first zero of `C_phi`) | `1 box <= r <= L_phi/3` |
//! | `occupation_cusp_naive[..]` | the plain slope of `C_phi(0) - C_phi(r)` (what a fit that ignores the floor reads) | the same |
//! | `occupation_tail_exponent[..]`, `occupation_floor[..]` | `theta` and `F / C_phi(0)` of `S_phi = F + A k^-theta` | `2/L_phi <= k <= k_N` |
//! | `porod_breakdown[<case>]` | time after which `L_phi(t) > 3` boxes for good (`breakdown.rs`: its interpolation error is systematic) | step cases |
//! | `porod_breakdown[<case>:B<boxes>]` | the same on a further correlation grid | step cases |
//! | `porod_breakdown_ratio[<case>]` | `t_P / t1` | |
//! | `porod_breakdown_delta_exponent` (`[B<boxes>]`) | line through `ln t_P` vs `ln delta` (on a further grid) | step cases |
//! | `check_porod_t1_exponent` (`[B<boxes>]`) | that exponent minus `t1_delta_exponent` (same realizations) | |
//!
//! Windows: for a step case `early` is `T_MIN <= t <= t1` (t1 from sigma) and `late`
//! is `t >= 4 t1`; for any other case one window `all`, `t >= T_MIN`. A time enters a
//! cusp estimate when its fit range spans at least [`MIN_CUSP_BOXES`] boxes, a tail
//! estimate when its `k` range holds five modes. An estimate with no such time says
//! why (on unit boxes the occupation field's `L` stays below one box before `t1`:
//! its cusp and tail are then not measurable on the grid, which is the finding).

mod breakdown;

use super::claims::Claim;
use super::id::{Declaration, EstimateId, paper};
use super::id::{EstimateId as I, Key};
use super::pass::{Draft, FitRequest, Pass};
use super::selection::{CurveRef, Measure};
use super::types::{Flaw, Kind, Part, Range};
use crate::data::correlations::{BinnedRow, BinnedRows, Field};
use crate::data::text::short;
use crate::data::{CaseData, StudyData};
use crate::fit::Anchor;
use crate::fit::porod::{
    CrossingRule, crossing_by, cusp_fit, cusp_free, floor_tail, length, length_curve, length_rule,
};

/// The estimates of this family, each declared once.
impl EstimateId {
    /// Slope of the velocity correlation length `L_v(t)`.
    pub const CORR_LENGTH_SLOPE: EstimateId = EstimateId::declare(&Declaration {
        name: "corr_length_slope",
        symbol: "d ln L_v/d ln t",
        relation: "L(t) ~ t^(2/3), the cluster scale (L_v: half-height of the velocity C)",
        kind: Kind::Exponent,
        paper: paper(2.0 / 3.0, None, "sticky-gas cluster scale t^(2/3)"),
        form: None,
    });
    /// Cusp exponent of the velocity correlation (per case and window).
    pub const CUSP_EXPONENT: EstimateId = EstimateId::declare(&Declaration {
        name: "cusp_exponent",
        symbol: "cusp exponent of C_v",
        relation: "C_v(r) = c - a r^alpha at r << L (Porod: alpha = 1)",
        kind: Kind::Exponent,
        paper: paper(1.0, None, "Porod law (earlier papers: t < t1)"),
        form: None,
    });
    /// Tail exponent of the velocity structure factor above its floor.
    pub const TAIL_EXPONENT: EstimateId = EstimateId::declare(&Declaration {
        name: "tail_exponent",
        symbol: "tail exponent of S_v",
        relation: "S_v(k) - floor ~ k^-theta at kL >> 1 (Porod: theta = 2)",
        kind: Kind::Exponent,
        paper: paper(2.0, None, "Porod law S ~ k^-2 (earlier papers: t < t1)"),
        form: None,
    });
    /// Cusp exponent of the occupation correlation.
    pub const OCCUPATION_CUSP_EXPONENT: EstimateId = EstimateId::declare(&Declaration {
        name: "occupation_cusp_exponent",
        symbol: "cusp exponent of C_phi",
        relation: "C_phi(r) = c - a r^alpha at 0 < r << L_phi (Porod: alpha = 1)",
        kind: Kind::Exponent,
        paper: paper(1.0, None, "Porod law (earlier papers: t < t1)"),
        form: None,
    });
    /// The plain (floor-blind) cusp exponent of the occupation correlation.
    pub const OCCUPATION_CUSP_NAIVE: EstimateId = EstimateId::declare(&Declaration {
        name: "occupation_cusp_naive",
        symbol: "plain cusp exponent of C_phi",
        relation: "slope of C_phi(0) - C_phi(r) vs r with the r = 0 spike of the floor included",
        kind: Kind::Exponent,
        paper: None,
        form: None,
    });
    /// Tail exponent of the occupation structure factor above its floor.
    pub const OCCUPATION_TAIL_EXPONENT: EstimateId = EstimateId::declare(&Declaration {
        name: "occupation_tail_exponent",
        symbol: "tail exponent of S_phi",
        relation: "S_phi(k) - floor ~ k^-theta at kL_phi >> 1 (Porod: theta = 2)",
        kind: Kind::Exponent,
        paper: paper(2.0, None, "Porod law S ~ k^-2 (earlier papers: t < t1)"),
        form: None,
    });
    /// White-noise floor of the occupation structure factor over `C_phi(0)`.
    pub const OCCUPATION_FLOOR: EstimateId = EstimateId::declare(&Declaration {
        name: "occupation_floor",
        symbol: "floor of S_phi / C_phi(0)",
        relation: "white-noise floor of the occupation structure factor, over C_phi(0)",
        kind: Kind::Exponent,
        paper: None,
        form: None,
    });
    /// Porod breakdown time of a case.
    pub const POROD_BREAKDOWN: EstimateId = EstimateId::declare(&Declaration {
        name: "porod_breakdown",
        symbol: "t_P",
        relation: "Porod breakdown: the occupation length leaves the point-cluster (sticky) form",
        kind: Kind::Crossover,
        paper: None,
        form: None,
    });
    /// `t_P / t1` of a case.
    pub const POROD_BREAKDOWN_RATIO: EstimateId = EstimateId::declare(&Declaration {
        name: "porod_breakdown_ratio",
        symbol: "t_P/t1",
        relation: "t_P / t1 = O(1) if the macroscopic and mesoscopic crossovers coincide",
        kind: Kind::Crossover,
        paper: None,
        form: None,
    });
    /// Slope of `ln t_P` against `ln delta`.
    pub const POROD_BREAKDOWN_DELTA_EXPONENT: EstimateId = EstimateId::declare(&Declaration {
        name: "porod_breakdown_delta_exponent",
        symbol: "d ln t_P/d ln delta",
        relation: "t_P ~ delta^p (earlier papers: p = -1)",
        kind: Kind::Exponent,
        paper: paper(-1.0, None, "t1 ~ 1/delta (arXiv 0811.0231)"),
        form: None,
    });
    /// `porod_breakdown_delta_exponent - t1_delta_exponent`.
    pub const CHECK_POROD_T1_EXPONENT: EstimateId = EstimateId::declare(&Declaration {
        name: "check_porod_t1_exponent",
        symbol: "check_porod_t1_exponent",
        relation: "d ln t_P/d ln delta - d ln t1/d ln delta = 0",
        kind: Kind::Check,
        paper: paper(
            0.0,
            None,
            "one crossover if t_P and t1 mark the same change (t_P ~ 1/delta beside t1 ~ delta^(-2/x1) would give -1/3)",
        ),
        form: None,
    });
}

/// The estimates of this family, in report order.
pub(crate) const ESTIMATES: [EstimateId; 11] = [
    EstimateId::CORR_LENGTH_SLOPE,
    EstimateId::CUSP_EXPONENT,
    EstimateId::TAIL_EXPONENT,
    EstimateId::OCCUPATION_CUSP_EXPONENT,
    EstimateId::OCCUPATION_CUSP_NAIVE,
    EstimateId::OCCUPATION_TAIL_EXPONENT,
    EstimateId::OCCUPATION_FLOOR,
    EstimateId::POROD_BREAKDOWN,
    EstimateId::POROD_BREAKDOWN_RATIO,
    EstimateId::POROD_BREAKDOWN_DELTA_EXPONENT,
    EstimateId::CHECK_POROD_T1_EXPONENT,
];

/// The claims this family tests.
pub(crate) const CLAIMS: [Claim; 2] = [
    Claim {
        statement: "t1 ~ 1/delta from the correlation functions (arXiv 0811.0231)",
        figure: "Fig. 11",
        estimate: I::POROD_BREAKDOWN_DELTA_EXPONENT,
        test: None,
    },
    Claim {
        statement: "the Porod breakdown of the correlations and the crossover of sigma scale alike with delta: d ln t_P/d ln delta - d ln t1/d ln delta = 0 (same realizations)",
        figure: "Fig. 14",
        estimate: I::CHECK_POROD_T1_EXPONENT,
        test: None,
    },
];

/// The earliest time of the cusp and length estimates (the end of the early
/// transient in every case we ran: clusters form by `t ~ 8`).
pub const T_MIN: f64 = 8.0;
/// Fewest boxes a cusp fit range spans (five lags: the fit has three parameters).
pub const MIN_CUSP_BOXES: f64 = 5.0;
/// The occupation cusp is fitted for `r <= L_phi / OCCUPATION_CUSP_SPAN` (a third of
/// the first zero); the velocity cusp for `r <= velocity_cusp_span * L_v`
/// ([`crate::estimate::AnalysisConfig::velocity_cusp_span`]).
pub const OCCUPATION_CUSP_SPAN: f64 = 3.0;
/// The tail of `S` is fitted from `k = tail_start(field) / L`: for the velocity
/// `1/L_v` (a quarter of a first zero, which lies near `4 L_v` while `C_v` crosses
/// cleanly), for the occupation `2/L_phi`.
#[must_use]
pub fn tail_start(field: Field) -> f64 {
    match field {
        Field::Velocity => 1.0,
        Field::Density | Field::Occupation => 2.0,
    }
}
/// A tail fit needs `k_hi / k_lo` of at least this (two octaves).
pub const MIN_TAIL_RANGE: f64 = 4.0;
/// The occupation length (in boxes) whose crossing marks the Porod breakdown: three
/// times what a gas of point clusters (the sticky gas) can reach on any grid.
pub const BREAKDOWN_BOXES: f64 = 3.0;
/// Late window: `t >= LATE_FACTOR t1`.
pub const LATE_FACTOR: f64 = 4.0;

/// One correlation measurement, replayed on every replica.
#[derive(Debug, Clone, PartialEq)]
pub enum CorrMeasure {
    /// Cusp exponent of `field` at time `t` over `lo <= r <= hi`: with the constant
    /// free (`free`, [`cusp_free`]) or as the slope of `C(0) - C(r)` ([`cusp_fit`]).
    Cusp {
        /// Free constant.
        free: bool,
        /// Case name.
        case: String,
        /// Field.
        field: Field,
        /// Time.
        t: f64,
        /// Range of `r`.
        lo: f64,
        /// Upper end.
        hi: f64,
    },
    /// Floor-and-tail fit of `S` at time `t` over `lo <= k <= hi`: `theta`, or the
    /// floor over `C(0)` when `floor`.
    Spectrum {
        /// Case name.
        case: String,
        /// Field.
        field: Field,
        /// Time.
        t: f64,
        /// Range of `k`.
        lo: f64,
        /// Upper end.
        hi: f64,
        /// Report `F / C(0)` instead of `theta`.
        floor: bool,
    },
    /// The time after which `L(t)` of `field` exceeds `level` for good, placed between
    /// its observation times by `rule`.
    Breakdown {
        /// Case name.
        case: String,
        /// Field.
        field: Field,
        /// Level (same units as `r`).
        level: f64,
        /// The grid's boxes for a further grid (`None`: the nominal grid).
        grid: Option<usize>,
        /// Where between the bracketing times.
        rule: CrossingRule,
    },
}

fn tables<'d>(data: &'d StudyData, case: &str, field: Field) -> Result<&'d BinnedRows, String> {
    tables_on(data, case, field, None)
}

/// The correlation table of `field` on the grid of `grid` boxes (`None`: the nominal
/// grid).
fn tables_on<'d>(
    data: &'d StudyData,
    case: &str,
    field: Field,
    grid: Option<usize>,
) -> Result<&'d BinnedRows, String> {
    let c = data.case(case);
    match grid {
        None => c.and_then(|c| c.correlations.as_ref()),
        Some(b) => c.and_then(|c| {
            c.correlation_grids
                .iter()
                .find(|g| g.boxes == b)
                .map(|g| &g.data)
        }),
    }
    .and_then(|c| c.field(field).c.as_ref())
    .ok_or_else(|| match grid {
        None => format!("{case}: no {} correlation table", field.name()),
        Some(b) => format!(
            "{case}: no {} correlation table on the grid of {b} boxes",
            field.name()
        ),
    })
}

fn spectrum<'d>(data: &'d StudyData, case: &str, field: Field) -> Result<&'d BinnedRows, String> {
    data.case(case)
        .and_then(|c| c.correlations.as_ref())
        .and_then(|c| c.field(field).s.as_ref())
        .ok_or_else(|| format!("{case}: no {} structure factor", field.name()))
}

impl CorrMeasure {
    /// The value and its fit-based standard deviation on `data`.
    pub fn evaluate(&self, data: &StudyData) -> Result<(f64, f64), String> {
        match self {
            CorrMeasure::Cusp {
                free,
                case,
                field,
                t,
                lo,
                hi,
            } => {
                let rows = tables(data, case, *field)?.at(*t);
                if *free {
                    cusp_free(&rows, *lo, *hi).map(|f| (f.theta, f.theta_se))
                } else {
                    cusp_fit(&rows, *lo, *hi).map(|f| (f.slope, f.slope_se))
                }
                .ok_or_else(|| "no cusp fit".into())
            }
            CorrMeasure::Spectrum {
                case,
                field,
                t,
                lo,
                hi,
                floor,
            } => {
                let rows = spectrum(data, case, *field)?.at(*t);
                let f = floor_tail(&rows, *lo, *hi).ok_or("no floor-and-tail fit")?;
                if *floor {
                    let c0 = tables(data, case, *field)?
                        .at(*t)
                        .first()
                        .map(|r| r.mean)
                        .ok_or("no C(0)")?;
                    Ok((f.floor / c0, f.floor_se / c0))
                } else {
                    Ok((f.theta, f.theta_se))
                }
            }
            CorrMeasure::Breakdown {
                case,
                field,
                level,
                grid,
                rule,
            } => {
                let l = length_curve(tables_on(data, case, *field, *grid)?, *field);
                let l: Vec<_> = l.into_iter().filter(|s| s.x >= T_MIN * 0.99).collect();
                crossing_by(&l, *level, true, *rule)
                    .map(|(t, sd)| (t, t * sd))
                    .ok_or_else(|| format!("L_{} never exceeds {level} for good", field.symbol()))
            }
        }
    }
}

/// The grid's box width from a correlation table (`x = mean lag * width`).
fn box_width(rows: &[BinnedRow]) -> Option<f64> {
    rows.iter()
        .find(|r| r.hi > 0.0)
        .map(|r| r.x / (0.5 * (r.lo + r.hi)))
}

/// A time window of a case.
struct Window {
    name: &'static str,
    lo: f64,
    hi: f64,
}

impl Window {
    /// Its upper end for a report: "the end" when it runs to the last time.
    fn end(&self) -> String {
        if self.hi.is_finite() {
            short(self.hi)
        } else {
            "the end".into()
        }
    }
}

fn windows(a: &Pass<'_>, case: &CaseData) -> Vec<Window> {
    if a.data.step_cases().iter().any(|(c, _)| c.name == case.name) {
        match a.value(Key::of_case(I::T1, &case.name)) {
            Some(t1) => vec![
                Window {
                    name: "early",
                    lo: T_MIN,
                    hi: t1,
                },
                Window {
                    name: "late",
                    lo: LATE_FACTOR * t1,
                    hi: f64::INFINITY,
                },
            ],
            None => Vec::new(),
        }
    } else {
        vec![Window {
            name: "all",
            lo: T_MIN,
            hi: f64::INFINITY,
        }]
    }
}

/// Base times of a table in `[lo, hi]` (drops each base time's `t + dt` partner).
fn times_in(c: &BinnedRows, lo: f64, hi: f64, dt: Option<f64>) -> Vec<f64> {
    crate::data::correlations::base_times(&c.times(), dt.unwrap_or(1.0))
        .into_iter()
        .filter(|&t| t >= lo * (1.0 - 1e-9) && t <= hi * (1.0 + 1e-9))
        .collect()
}

/// The correlation family.
pub(crate) fn estimate(a: &mut Pass<'_>) {
    let cases: Vec<&CaseData> = a
        .data
        .cases
        .iter()
        .filter(|c| c.correlations.is_some())
        .collect();
    for case in &cases {
        length_slope(a, case);
        for w in windows(a, case) {
            cusp(a, case, &w, Field::Velocity, I::CUSP_EXPONENT, true);
            cusp(
                a,
                case,
                &w,
                Field::Occupation,
                I::OCCUPATION_CUSP_EXPONENT,
                true,
            );
            cusp(
                a,
                case,
                &w,
                Field::Occupation,
                I::OCCUPATION_CUSP_NAIVE,
                false,
            );
            tail(a, case, &w, Field::Velocity, I::TAIL_EXPONENT, false);
            tail(
                a,
                case,
                &w,
                Field::Occupation,
                I::OCCUPATION_TAIL_EXPONENT,
                false,
            );
            tail(a, case, &w, Field::Occupation, I::OCCUPATION_FLOOR, true);
        }
    }
    breakdown::breakdowns(a);
}

fn length_slope(a: &mut Pass<'_>, case: &CaseData) {
    let mut d = Draft::new(
        Key::of_case(I::CORR_LENGTH_SLOPE, &case.name),
        "power-law fit of L_v(t), the half-height of the velocity correlation (C_v(L_v) = C_v(0)/2, linear interpolation between lags), for t >= 8, fit-range rule",
    );
    d.e.symbol = format!("{} ({})", I::CORR_LENGTH_SLOPE.symbol(), case.name);
    match a.power_fit(FitRequest {
        case: Some(&case.name),
        size: None,
        curve: CurveRef::CorrLength {
            case: case.name.clone(),
            field: Field::Velocity,
        },
        bounds: (T_MIN, f64::INFINITY),
        anchor: Anchor::Any,
        variable: "t",
        sign: 1.0,
    }) {
        Ok((p, m)) => d.add(p, m),
        Err(why) => d.skip(why),
    }
    a.finish(d);
}

fn window_key(id: I, case: &CaseData, w: &Window) -> Key {
    Key::of_case(id, &format!("{}:{}", case.name, w.name))
}

/// A window before or after `t1` is bounded by the case's `t1` estimate.
fn bound(d: &mut Draft, case: &CaseData, w: &Window) {
    if w.name != "all" {
        d.e.bounded_by(Key::of_case(I::T1, &case.name));
    }
}

fn cusp(a: &mut Pass<'_>, case: &CaseData, w: &Window, field: Field, id: I, free: bool) {
    let how = if free {
        "of the fit C(r) = c - a r^alpha (c free: the r = 0 spike of a white-noise floor left out)"
    } else {
        "of the slope of ln(C(0) - C(r)) vs ln r (a plain fit, floor included)"
    };
    let span = match field {
        Field::Velocity => a.cfg.velocity_cusp_span,
        Field::Density | Field::Occupation => 1.0 / OCCUPATION_CUSP_SPAN,
    };
    let mut d = Draft::new(
        window_key(id, case, w),
        &format!(
            "weighted mean over the window's base times {how} of the {} field, r from one box to {} L (L: {}); times whose range spans fewer than {MIN_CUSP_BOXES} boxes are left out",
            field.name(),
            short(span),
            length_rule(field)
        ),
    );
    d.e.symbol = format!("{} ({}, {})", id.symbol(), case.name, w.name);
    bound(&mut d, case, w);
    let Ok(c) = tables(a.data, &case.name, field) else {
        d.skip(format!("{}: no {} table", case.name, field.name()));
        return a.finish(d);
    };
    let mut too_short = 0;
    for t in times_in(c, w.lo, w.hi, a.data.partner_dt()) {
        let rows = c.at(t);
        let (Some(width), Some((l, _))) = (box_width(&rows), length(field, &rows)) else {
            continue;
        };
        let (lo, hi) = (width, l * span);
        if hi < MIN_CUSP_BOXES * width {
            too_short += 1;
            continue;
        }
        let m = CorrMeasure::Cusp {
            free,
            case: case.name.clone(),
            field,
            t,
            lo,
            hi,
        };
        let Some(mut p) = cusp_part(a, &case.name, &rows, free, (lo, hi)) else {
            continue;
        };
        p.other.push(("t".into(), t));
        p.other.push(("L".into(), l));
        d.add(p, Measure::Correlation(m));
    }
    if d.e.parts.is_empty() {
        d.skip(format!(
            "{}: no time in [{}, {}] with {} L >= {MIN_CUSP_BOXES} boxes ({too_short} with a shorter range): the {} correlation length is below the grid's resolution",
            case.name,
            short(w.lo),
            w.end(),
            short(span),
            field.name()
        ));
    }
    a.finish(d);
}

/// The status rules of a floor-and-power fit.
/// One time's cusp fit over `r` in `lo..=hi`, judged: the fit with a free constant
/// (`free`) or the plain fit of `ln(C(0) - C(r))`.
fn cusp_part(
    a: &Pass<'_>,
    case: &str,
    rows: &[BinnedRow],
    free: bool,
    (lo, hi): (f64, f64),
) -> Option<Part> {
    if free {
        let f = cusp_free(rows, lo, hi)?;
        let mut p = Part::new(Some(case), None, f.theta, f.theta_se);
        p.quality = Some(f.chi2_dof);
        p.other.push(("c".into(), f.floor));
        p.other.push(("spike".into(), rows[0].mean - f.floor));
        p.range = Some(Range {
            variable: "r".into(),
            lo,
            hi,
            points: f.points,
        });
        judge_floor_fit(&mut p, &f);
        Some(p)
    } else {
        let f = cusp_fit(rows, lo, hi)?;
        let mut p = Part::new(Some(case), None, f.slope, f.slope_se);
        p.range = Some(Range {
            variable: "r".into(),
            lo,
            hi,
            points: f.dof + 2,
        });
        p.quality = Some(f.chi2_dof());
        a.judge_fit(&mut p, &f, lo, hi, true);
        Some(p)
    }
}

fn judge_floor_fit(p: &mut Part, f: &crate::fit::porod::FloorTail) {
    if f.at_edge {
        p.unreliable(
            Flaw::EdgeOfBox,
            "the exponent lies at the edge of its search range".into(),
        );
    } else if !f.theta_se.is_finite() {
        p.unreliable(Flaw::NoError, "no curvature error".into());
    } else if f.chi2_dof > crate::fit::chi2_dof_limit(f.points - 3) {
        p.unreliable(Flaw::PoorFit, format!("chi2/dof = {:.2}", f.chi2_dof));
    } else if f.theta_se > (0.25 * f.theta.abs()).max(0.1) {
        p.unreliable(
            Flaw::NotDetermined,
            format!(
                "exponent {} ± {}: not determined (error above max(25%, 0.1))",
                short(f.theta),
                short(f.theta_se)
            ),
        );
    }
}

fn tail(a: &mut Pass<'_>, case: &CaseData, w: &Window, field: Field, id: I, floor: bool) {
    let what = if floor { "F / C(0)" } else { "theta" };
    let kl = tail_start(field);
    let mut d = Draft::new(
        window_key(id, case, w),
        &format!(
            "weighted mean over the window's base times of {what} of the fit S(k) = F + A k^-theta of the {} field over {kl}/L <= k <= k_Nyquist (L: {})",
            field.name(),
            length_rule(field)
        ),
    );
    d.e.symbol = format!("{} ({}, {})", id.symbol(), case.name, w.name);
    bound(&mut d, case, w);
    let (Ok(c), Ok(s)) = (
        tables(a.data, &case.name, field),
        spectrum(a.data, &case.name, field),
    ) else {
        d.skip(format!("{}: no {} tables", case.name, field.name()));
        return a.finish(d);
    };
    for t in times_in(c, w.lo, w.hi, a.data.partner_dt()) {
        let rows = c.at(t);
        let (Some(width), Some((l, _))) = (box_width(&rows), length(field, &rows)) else {
            continue;
        };
        let (lo, hi) = (kl / l, std::f64::consts::PI / width);
        if hi < MIN_TAIL_RANGE * lo {
            continue;
        }
        let Some(f) = floor_tail(&s.at(t), lo, hi) else {
            continue;
        };
        let m = CorrMeasure::Spectrum {
            case: case.name.clone(),
            field,
            t,
            lo,
            hi,
            floor,
        };
        let Ok((v, se)) = m.evaluate(a.data) else {
            continue;
        };
        let mut p = Part::new(Some(&case.name), None, v, se);
        p.range = Some(Range {
            variable: "k".into(),
            lo,
            hi,
            points: f.points,
        });
        p.quality = Some(f.chi2_dof);
        p.other.push(("t".into(), t));
        p.other.push(("L".into(), l));
        p.other.push(("floor".into(), f.floor));
        p.other.push(("amplitude".into(), f.amplitude));
        p.other.push(("theta".into(), f.theta));
        judge_floor_fit(&mut p, &f);
        d.add(p, Measure::Correlation(m));
    }
    if d.e.parts.is_empty() {
        d.skip(format!(
            "{}: no time in [{}, {}] with five modes and two octaves in {kl}/L <= k <= k_Nyquist: the {} correlation length is below the grid's resolution",
            case.name,
            short(w.lo),
            w.end(),
            field.name()
        ));
    }
    a.finish(d);
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::data::correlations::{CorrelationData, FieldTables};
    use crate::estimate::{Status, estimate_with};
    use crate::regime::AnalysisConfig;
    use granular_core::restitution::Law;

    /// A sticky-like case whose velocity correlation is an exact linear cusp
    /// `C = 1 - r/L` with `L = 4 t^(2/3)` boxes, and whose `S` is a floor plus `k^-2`.
    fn synthetic() -> StudyData {
        let mut c = Vec::new();
        let mut s = Vec::new();
        for t in [8.0f64, 16.0, 32.0, 64.0, 128.0, 256.0, 512.0] {
            let l = 4.0 * t.powf(2.0 / 3.0);
            for r in 0..400 {
                let x = f64::from(r);
                let y = 1.0 - x / l;
                c.push(BinnedRow {
                    t,
                    lo: x,
                    hi: x,
                    x,
                    mean: y,
                    stderr: 1e-3,
                    count: 16.0,
                });
            }
            for q in 1..500 {
                let k = 0.006 * f64::from(q);
                let y = 1e-4 + 0.01 * k.powi(-2) / l;
                s.push(BinnedRow {
                    t,
                    lo: f64::from(q),
                    hi: f64::from(q),
                    x: k,
                    mean: y,
                    stderr: 1e-3 * y,
                    count: 16.0,
                });
            }
        }
        let mut case = CaseData::empty("sticky", Law::Sticky);
        let mut data = CorrelationData::default();
        data.fields[Field::Velocity as usize] = FieldTables {
            c: Some(BinnedRows { rows: c }),
            s: Some(BinnedRows { rows: s }),
        };
        case.correlations = Some(data);
        StudyData {
            cases: vec![case],
            dt: None,
            schedule_dt: None,
        }
    }

    #[test]
    fn a_linear_cusp_and_a_k2_tail_are_porod() {
        let est = estimate_with(&synthetic(), &AnalysisConfig::default());
        let cusp = est
            .get(Key::of_case(I::CUSP_EXPONENT, "sticky:all"))
            .unwrap();
        assert_eq!(cusp.status, Status::Ok, "{cusp:?}");
        assert!((cusp.value.unwrap() - 1.0).abs() < 1e-3);
        let tail = est
            .get(Key::of_case(I::TAIL_EXPONENT, "sticky:all"))
            .unwrap();
        assert!((tail.value.unwrap() - 2.0).abs() < 1e-2, "{tail:?}");
        let slope = est
            .get(Key::of_case(I::CORR_LENGTH_SLOPE, "sticky"))
            .unwrap();
        assert!((slope.value.unwrap() - 2.0 / 3.0).abs() < 0.02, "{slope:?}");
        // no occupation table: said, not guessed
        let occ = est
            .get(Key::of_case(I::OCCUPATION_CUSP_EXPONENT, "sticky:all"))
            .unwrap();
        assert!(occ.value.is_none());
        // no step case: no breakdown exponent
        assert!(est.value(I::POROD_BREAKDOWN_DELTA_EXPONENT).is_none());
    }
}

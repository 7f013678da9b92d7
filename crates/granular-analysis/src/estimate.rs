//! The exponents of SPEC §4, estimated from typed series.
//!
//! [`estimate_all`] takes a [`StudyData`] (never files), so it can be re-run on
//! jackknife replicas ([`crate::jackknife`]). Every estimate is an [`Estimate`] with an
//! id (table below), a value or a reason why there is none, a fit-based standard
//! error, the fit ranges or collapse regions used ([`Part`]), a status, and the
//! paper's value for comparison only.
//!
//! # Where each exponent is measured
//!
//! The regimes are located by the rules of [`crate::regime`]: `t_c(m)` (clusters of
//! size `m` compact: `sigma < <u_c^2>` for good), `t1(delta, m)` (`sigma < delta^2` for
//! good) and `m*(t, delta)` (the same line read at fixed `t`); and `m_x(t, delta)`, the
//! size below which `N(m,t)` exceeds twice the exact sticky-gas aggregate distribution
//! (the fragmentation products). The global `t_c` of a case is `t_c(m_ref)` at the
//! first reference size.
//!
//! | id | estimator | data used |
//! | --- | --- | --- |
//! | `x1` | 1-D collapse over `delta` of `sigma delta^-2` vs `t delta^a` at each reference size, `x1 = 2/a` | `t_c(m) <= t <= sigma_collapse_span t1(delta, m)` |
//! | `x1_slope` | `-`slope of `sigma(m,t)` vs `t` at the reference sizes | `t_c(m) <= t < t1(delta, m)` |
//! | `x2_over_x1` | 1-D collapse over sizes of `sigma` vs `t m^-c`, per case | sizes `m >= min_collapse_size`, each `t_c(m) <= t <= sigma_collapse_span t1(delta, m)` |
//! | `x2` | `c x1` | |
//! | `uc2_slope` | slope of `<u_c^2>(m,t)` vs `t` at the reference sizes, window ending at the latest times | `t >= t_c(m)` |
//! | `sigma_max_slope` | slope of `sigma_max` vs `t` | `t_c <= t <` the time `sigma_max < delta^2` for good |
//! | `m_max_slope` | slope of `M_max` vs `t` | `t >= t_c` |
//! | `energy_slope` | slope of `E` vs `t` | `t >= t_c` |
//! | `eta` | 1-D collapse over sizes of `W_f m^-eta` vs `t m^-c`, `c = x2/x1` | sizes `>= min_collapse_size`, the fragmentation regime `t >= t1(delta, m)`, points with `>= min_events` fragmentations |
//! | `alpha` | 1-D collapse over times of `N t^alpha` vs `m t^-b`, `b = x1/x2` from the sigma estimates (the paper's procedure) | the small-m region `small_m_min_size <= m < min(m*(t)/small_m_margin, m_x(t))` |
//! | `small_m_exponent` | the same collapse with `(alpha, b)` free (secondary) | same |
//! | `tau` | `-`slope of `N(m,t)` vs `m`, window anchored at the smallest sizes, at the latest time with a resolved small-m region | same region |
//! | `beta` | 1-D collapse over `delta` at fixed `t` of `N delta^beta` vs `m delta^-b'`, `b' = 2/x2` | same region at the fixed time |
//! | `delta_size_exponent` | the same with `(beta, b')` free (secondary) | same |
//! | `large_m_amplitude`, `large_m_exponent` | 2-D collapse over times of `N t^a` vs `m t^-b` (sticky law `4/3`, `2/3`) | `t >= t_c`, `m >= max(min_collapse_size, large_m_margin m*(t))`, sizes still compact (`sigma < <u_c^2>`) |
//! | `t_c[<case>]` | `t_c(m_ref)` | |
//! | `t1[<case>]` | `t1(delta, m_ref)` | `t >= t_c(m_ref)` |
//! | `t1_delta_exponent` | weighted fit of `ln t1` vs `ln delta` (expected `-2/x1`) | |
//! | `check_*` | consistency relations as differences that should vanish | |
//!
//! Points enter a fit or a collapse only with at least `min_count` samples behind them
//! and a relative standard error of at most `max_rel_err` (the log-error of a mean
//! known to worse than 50% is not a standard error any more). In fits over time, of
//! two observation times less than `time_merge_ratio` apart (a base time `t` and its
//! `t + dt` partner) only the first is used: they are the same realizations one time
//! unit apart, not independent points.
//!
//! # When a number is not a result
//!
//! A component ([`Part`]) is `unreliable` when its power-law window spans less than
//! `min_decades` decades or fails the `chi2/dof` test, or its collapse minimum lies at
//! the edge of the search box, has `S > max_collapse_s`, rests on fewer than three
//! curves, or is not quadratic (no curvature error). An estimate is the weighted mean
//! of its `ok` components; with none it is the mean of the unreliable ones and is
//! itself `unreliable`; with no component at all it is `insufficient data`. Estimates
//! computed from others inherit their status.

use std::borrow::Cow;

use serde::Serialize;

use crate::collapse::{self, CollapseCurve, CollapseResult, ParamRange};
use crate::data::{BinnedTable, CaseData, Curve, SizeTable, StudyData, same};
use crate::fit::{self, Anchor, LineFit, LogPoint, WindowRule};
use crate::paper::{PaperValue, paper_value};
use crate::regime::{self, Crossing};

/// Knobs of the estimators, all with documented defaults; the report prints them.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AnalysisConfig {
    /// Sizes at which the paper's Figs. 1, 3 and 5 are drawn (exact `m`; the
    /// logarithmic bin containing `m` is used when the exact size is too rare). The
    /// first is `m_ref`, whose coherence time is the global `t_c` and whose `sigma`
    /// defines `t1`.
    pub reference_sizes: Vec<f64>,
    /// Fewest samples (clusters or realizations) behind a mean for it to be used.
    pub min_count: f64,
    /// Largest relative standard error of a mean for it to be used.
    pub max_rel_err: f64,
    /// Fit-range rule.
    pub window: WindowRule,
    /// A power-law window shorter than this many decades makes its fit unreliable.
    pub min_decades: f64,
    /// Of two observation times closer than this ratio, fits over time use the first.
    pub time_merge_ratio: f64,
    /// Clusters are compact when `sigma / <u_c^2>` is below this.
    pub coherence_ratio: f64,
    /// The sigma collapses (x1, x2/x1) use `t <= sigma_collapse_span * t1(delta, m)`:
    /// the power law, the crossover and the start of the plateau. The bound is the same
    /// scaled time for every curve when the scaling holds; later, sigma of these sizes
    /// decays again, outside the scaling form.
    pub sigma_collapse_span: f64,
    /// Fewest distinct points in the overlap of a collapse.
    pub min_overlap: usize,
    /// Fewest points of one curve in a collapse.
    pub min_curve_points: usize,
    /// A collapse with a larger measure `S` at its minimum is unreliable.
    pub max_collapse_s: f64,
    /// At most this many sizes in a collapse over sizes.
    pub max_sizes: usize,
    /// Consecutive sizes in a collapse over sizes differ by at least this factor.
    pub size_ratio: f64,
    /// Smallest size in the collapses over sizes (sigma, W_f) and in the large-m
    /// collapse: the scaling forms are for clusters, `m >> 1`; pairs and triples are
    /// lattice-scale objects.
    pub min_collapse_size: f64,
    /// Smallest size in the small-m distribution fits (singletons, `m = 1`, are
    /// particles evaporated from clusters, not small clusters).
    pub small_m_min_size: f64,
    /// The small-m region is `m < m*(t) / small_m_margin` ("`m << m*`").
    pub small_m_margin: f64,
    /// The small-m region also ends where `N(m,t)` first falls below this multiple of
    /// the exact sticky-gas (aggregate) distribution: beyond it fragmentation
    /// products no longer dominate.
    pub excess_factor: f64,
    /// The large-m region is `m > large_m_margin * m*(t)`.
    pub large_m_margin: f64,
    /// Fewest fragmentation events (`W_f dt` times the clusters seen) behind a `W_f`.
    pub min_events: f64,
    /// The `delta` of the paper's fixed-`delta` figures (2b, 7a, 8, 9a); the nearest
    /// available case is drawn. Estimates use every case.
    pub reference_delta: f64,
    /// The `delta` of the paper's Fig. 6.
    pub fragmentation_delta: f64,
    /// The paper's fixed time (Figs. 7b, 9b); the latest earlier common time with a
    /// resolved small-m region is used when it was not observed.
    pub fixed_time: f64,
    /// A two-parameter collapse whose Hessian correlation exceeds this in magnitude is
    /// nearly degenerate (unreliable).
    pub max_correlation: f64,
}

impl Default for AnalysisConfig {
    fn default() -> Self {
        AnalysisConfig {
            reference_sizes: vec![19.0, 76.0],
            min_count: 10.0,
            max_rel_err: 0.5,
            window: WindowRule::default(),
            min_decades: 1.0,
            time_merge_ratio: 1.1,
            coherence_ratio: 0.5,
            sigma_collapse_span: 8.0,
            min_overlap: 6,
            min_curve_points: 3,
            max_collapse_s: 5.0,
            max_sizes: 8,
            size_ratio: 1.4,
            min_collapse_size: 5.0,
            small_m_min_size: 2.0,
            small_m_margin: 2.0,
            excess_factor: 2.0,
            large_m_margin: 2.0,
            min_events: 5.0,
            reference_delta: 0.004,
            fragmentation_delta: 0.008,
            fixed_time: 16384.0,
            max_correlation: 0.98,
        }
    }
}

impl AnalysisConfig {
    /// The reference size `m_ref` (the first reference size, 19 by default).
    #[must_use]
    pub fn m_ref(&self) -> f64 {
        self.reference_sizes.first().copied().unwrap_or(19.0)
    }
}

/// Whether an estimate is a result.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// A value with an uncertainty, measured in a regime the rules accept.
    Ok,
    /// A value that the data do not support as a result; `reason` says why (range
    /// shorter than a decade, poor fit, collapse at the edge of its search box, two
    /// curves only, inputs unreliable, ...).
    Unreliable,
    /// No value: the data are too thin; `reason` says why.
    InsufficientData,
}

impl Status {
    /// Text for reports.
    #[must_use]
    pub fn label(self) -> &'static str {
        match self {
            Status::Ok => "ok",
            Status::Unreliable => "unreliable",
            Status::InsufficientData => "insufficient data",
        }
    }
}

/// What an estimate is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Kind {
    /// A scaling exponent.
    Exponent,
    /// A crossover time.
    Crossover,
    /// A consistency relation (a difference that should vanish).
    Check,
}

/// A fit range: variable, ends (inclusive, linear units) and the points in it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Range {
    /// `t`, `m`, `delta` or a scaled variable.
    pub variable: String,
    /// Lower end.
    pub lo: f64,
    /// Upper end.
    pub hi: f64,
    /// Points used.
    pub points: usize,
}

/// The part of one curve of a collapse family that entered the collapse.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Region {
    /// The curve's parameter (a `delta`, a size `m` or a time `t`).
    pub param: f64,
    /// Smallest abscissa used (linear units).
    pub lo: f64,
    /// Largest abscissa used.
    pub hi: f64,
    /// Points used.
    pub points: usize,
    /// Their abscissae (a jackknife replica uses exactly these).
    pub xs: Vec<f64>,
}

/// One component of an estimate: a fit on one series or a collapse of one family.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Part {
    /// The case (`delta_0.004`), if the component is per case.
    pub case: Option<String>,
    /// The size, if the component is per size.
    pub size: Option<f64>,
    /// Its value.
    pub value: f64,
    /// Its fit-based standard error.
    pub se: f64,
    /// The fit range (power-law fits) or the extent of the data region (collapses).
    pub range: Option<Range>,
    /// `chi2/dof` of a fit, or the measure `S` of a collapse.
    pub quality: Option<f64>,
    /// Collapses: the part of each curve used.
    pub regions: Vec<Region>,
    /// Other parameters of the same fit or collapse, by name (`amplitude_ln` of a
    /// power-law fit, the fixed or second parameter of a collapse, the time `t` of a
    /// fixed-time component).
    pub other: Vec<(String, f64)>,
    /// Whether this component is a result.
    pub status: Status,
    /// Why it is not.
    pub reason: Option<String>,
    /// Power-law fits: the abscissae of the points fitted (a jackknife replica uses
    /// exactly these).
    pub xs: Vec<f64>,
}

impl Part {
    fn new(case: Option<&str>, size: Option<f64>, value: f64, se: f64) -> Self {
        Part {
            case: case.map(str::to_string),
            size,
            value,
            se,
            range: None,
            quality: None,
            regions: Vec::new(),
            other: Vec::new(),
            status: Status::Ok,
            reason: None,
            xs: Vec::new(),
        }
    }

    fn unreliable(&mut self, why: String) {
        self.status = Status::Unreliable;
        self.reason = Some(match self.reason.take() {
            Some(r) => format!("{r}; {why}"),
            None => why,
        });
    }

    /// A named value of [`Part::other`].
    #[must_use]
    pub fn get(&self, name: &str) -> Option<f64> {
        self.other.iter().find(|o| o.0 == name).map(|o| o.1)
    }

    /// Who this part is about, for reasons: `delta_0.004 m=19`.
    #[must_use]
    pub fn who(&self) -> String {
        let mut v = Vec::new();
        if let Some(c) = &self.case {
            v.push(c.clone());
        }
        if let Some(m) = self.size {
            v.push(format!("m={m}"));
        }
        if let Some(t) = self.get("t") {
            v.push(format!("t={t}"));
        }
        if v.is_empty() {
            "all cases".into()
        } else {
            v.join(" ")
        }
    }
}

/// One estimated quantity.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Estimate {
    /// Stable id (module docs).
    pub id: String,
    /// Symbol as the paper writes it.
    pub symbol: String,
    /// What it is.
    pub description: String,
    /// Exponent, crossover or check.
    pub kind: Kind,
    /// The estimate, if the data allow one.
    pub value: Option<f64>,
    /// Fit-based standard error (weighted least squares on the tables' stderr, or the
    /// collapse-measure curvature), propagated through combinations.
    pub fit_se: Option<f64>,
    /// How it was estimated.
    pub method: String,
    /// Components (fit ranges, families, regions).
    pub parts: Vec<Part>,
    /// Ok, unreliable or insufficient data.
    pub status: Status,
    /// Why it is unreliable or missing.
    pub reason: Option<String>,
    /// Remarks that do not change the status (components left out, caveats).
    pub notes: Vec<String>,
    /// The paper's value (comparison only).
    pub paper: Option<PaperValue>,
    /// For checks: the relation.
    pub relation: Option<String>,
    /// Ids of the estimates this one is computed from (derived quantities and checks).
    pub inputs: Vec<String>,
}

impl Estimate {
    fn new(id: &str, symbol: &str, description: &str, kind: Kind, method: &str) -> Self {
        Estimate {
            id: id.to_string(),
            symbol: symbol.to_string(),
            description: description.to_string(),
            kind,
            value: None,
            fit_se: None,
            method: method.to_string(),
            parts: Vec::new(),
            status: Status::InsufficientData,
            reason: Some("not estimated".into()),
            notes: Vec::new(),
            paper: paper_value(id),
            relation: None,
            inputs: Vec::new(),
        }
    }

    fn set(&mut self, value: f64, se: f64) {
        if value.is_finite() {
            self.value = Some(value);
            self.fit_se = se.is_finite().then_some(se);
            self.status = Status::Ok;
            self.reason = None;
        } else {
            self.insufficient("the estimate is not a finite number");
        }
    }

    /// Marks a value as not a result, with the reason (appended to earlier ones).
    pub fn unreliable(&mut self, why: &str) {
        if self.value.is_none() {
            return;
        }
        self.status = Status::Unreliable;
        self.reason = Some(match self.reason.take() {
            Some(r) => format!("{r}; {why}"),
            None => why.to_string(),
        });
    }

    fn insufficient(&mut self, why: &str) {
        self.value = None;
        self.fit_se = None;
        self.status = Status::InsufficientData;
        self.reason = Some(if why.is_empty() {
            "no data".to_string()
        } else {
            why.to_string()
        });
    }

    fn note(&mut self, what: String) {
        self.notes.push(what);
    }

    /// The fit ranges of the parts, as one line of text.
    #[must_use]
    pub fn range_text(&self) -> String {
        let v: Vec<String> = self
            .parts
            .iter()
            .filter_map(|p| {
                let r = p.range.as_ref()?;
                let who = p.who();
                Some(format!(
                    "{} in [{}, {}] ({} pts{}{})",
                    r.variable,
                    short(r.lo),
                    short(r.hi),
                    r.points,
                    if who == "all cases" {
                        String::new()
                    } else {
                        format!(", {who}")
                    },
                    if p.status == Status::Ok {
                        ""
                    } else {
                        ", unreliable"
                    }
                ))
            })
            .collect();
        v.join("; ")
    }
}

/// Compact number formatting for reports.
#[must_use]
pub fn short(v: f64) -> String {
    if !v.is_finite() {
        return format!("{v}");
    }
    let a = v.abs();
    if a != 0.0 && !(1e-3..1e5).contains(&a) {
        format!("{v:.3e}")
    } else if a >= 100.0 {
        format!("{v:.0}")
    } else {
        let s = format!("{v:.4}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    }
}

/// All estimates of one data set.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Estimates {
    /// The estimates in a fixed order.
    pub items: Vec<Estimate>,
    /// The configuration used.
    pub config: AnalysisConfig,
}

impl Estimates {
    /// The estimate with this id.
    #[must_use]
    pub fn get(&self, id: &str) -> Option<&Estimate> {
        self.items.iter().find(|e| e.id == id)
    }

    /// Its value.
    #[must_use]
    pub fn value(&self, id: &str) -> Option<f64> {
        self.get(id).and_then(|e| e.value)
    }

    /// The component of an estimate for a case and size.
    #[must_use]
    pub fn part(&self, id: &str, case: Option<&str>, size: Option<f64>) -> Option<&Part> {
        self.get(id)?.parts.iter().find(|p| matches(p, case, size))
    }
}

fn matches(p: &Part, case: Option<&str>, size: Option<f64>) -> bool {
    p.case.as_deref() == case
        && match (p.size, size) {
            (Some(a), Some(b)) => same(a, b),
            (None, None) => true,
            _ => false,
        }
}

/// Estimates everything with the default configuration.
#[must_use]
pub fn estimate_all(data: &StudyData) -> Estimates {
    estimate_with(data, &AnalysisConfig::default(), None)
}

/// Estimates everything. With a `plan` (the estimates of the full data), every
/// power-law fit reuses the plan's fit range and every collapse the plan's curves and
/// regions, so that jackknife replicas differ from the full estimate only through the
/// data, not through a different automatic choice.
#[must_use]
pub fn estimate_with(
    data: &StudyData,
    cfg: &AnalysisConfig,
    plan: Option<&Estimates>,
) -> Estimates {
    let ctx = Ctx { data, cfg, plan };
    let mut items = Vec::new();
    let tcs = ctx.coherence_times();
    items.push(ctx.x1_collapse());
    items.push(ctx.x1_slope());
    let c = ctx.x2_over_x1();
    // x1 for the derived quantities: the delta collapse when it is a result, else the
    // power-law slope when that is (replicas follow the full data's choice)
    let from_slope = match plan.and_then(|p| p.get("x2")) {
        Some(x2) => x2.method == X2_FROM_SLOPE,
        None => items[0].status != Status::Ok && items[1].status == Status::Ok,
    };
    let x1_id = if from_slope { "x1_slope" } else { "x1" };
    let x1_used = find(&items, x1_id).cloned();
    let x2 = derived(
        "x2",
        "x2",
        "sigma ~ m^x2 t^-x1 at early times",
        &[&c, x1_used.as_ref().unwrap_or(&items[0])],
        |v| v[0] * v[1],
        if from_slope {
            X2_FROM_SLOPE
        } else {
            X2_FROM_COLLAPSE
        },
    );
    items.push(c);
    items.push(x2);
    items.push(ctx.uc2_slope());
    items.push(ctx.sigma_max_slope());
    items.push(ctx.m_max_slope());
    items.push(ctx.energy_slope());
    let (t1s, t1_exp) = ctx.t1();
    let c_est = find(&items, "x2_over_x1").cloned();
    items.push(ctx.eta(c_est.as_ref()));
    let x2e = find(&items, "x2").cloned();
    let (alpha, b) = ctx.small_m_time(c_est.as_ref());
    items.push(alpha);
    items.push(b);
    items.push(ctx.tau());
    let (beta, bp) = ctx.small_m_delta(x2e.as_ref());
    items.push(beta);
    items.push(bp);
    let (a3, b3) = ctx.large_m();
    items.push(a3);
    items.push(b3);
    items.push(t1_exp);
    items.extend(tcs);
    items.extend(t1s);
    let checks = checks(&items, x1_id);
    items.extend(checks);
    Estimates {
        items,
        config: cfg.clone(),
    }
}

/// Method of `x2` when x1 comes from the delta collapse.
const X2_FROM_COLLAPSE: &str = "x2 = (x2/x1) * x1, with x1 from the delta collapse";
/// Method of `x2` when x1 comes from the power-law slope.
const X2_FROM_SLOPE: &str = "x2 = (x2/x1) * x1, with x1 from the power-law slope of sigma (the delta collapse is not a result)";

fn find<'a>(items: &'a [Estimate], id: &str) -> Option<&'a Estimate> {
    items.iter().find(|e| e.id == id)
}

/// A quantity computed from other estimates, with the fit-based error propagated by
/// numerical derivatives assuming independent inputs; it inherits the worst status.
fn derived(
    id: &str,
    symbol: &str,
    desc: &str,
    inputs: &[&Estimate],
    f: impl Fn(&[f64]) -> f64,
    method: &str,
) -> Estimate {
    let mut e = Estimate::new(id, symbol, desc, Kind::Exponent, method);
    e.inputs = inputs.iter().map(|i| i.id.clone()).collect();
    let missing: Vec<&str> = inputs
        .iter()
        .filter(|i| i.value.is_none())
        .map(|i| i.id.as_str())
        .collect();
    if !missing.is_empty() {
        e.insufficient(&format!("needs {} (not estimated)", missing.join(", ")));
        return e;
    }
    let v: Vec<f64> = inputs.iter().filter_map(|i| i.value).collect();
    let value = f(&v);
    let mut var = 0.0;
    for (k, inp) in inputs.iter().enumerate() {
        let se = inp.fit_se.unwrap_or(f64::NAN);
        let h = 1e-6 * v[k].abs().max(1e-3);
        let mut vp = v.clone();
        vp[k] += h;
        let d = (f(&vp) - value) / h;
        var += (d * se).powi(2);
    }
    e.set(value, var.sqrt());
    inherit(&mut e, inputs);
    e
}

/// Marks `e` unreliable when any input is.
fn inherit(e: &mut Estimate, inputs: &[&Estimate]) {
    let weak: Vec<&str> = inputs
        .iter()
        .filter(|i| i.status != Status::Ok)
        .map(|i| i.id.as_str())
        .collect();
    if !weak.is_empty() {
        e.unreliable(&format!("uses {} (unreliable)", weak.join(", ")));
    }
}

fn checks(items: &[Estimate], x1_id: &str) -> Vec<Estimate> {
    let get = |id: &str| find(items, id);
    let mut out = Vec::new();
    let mut check = |id: &str, rel: &str, ids: &[&str], f: &dyn Fn(&[f64]) -> f64| {
        let inputs: Vec<&Estimate> = ids.iter().filter_map(|i| get(i)).collect();
        let mut e = derived(id, id, rel, &inputs, f, "difference of own estimates");
        e.kind = Kind::Check;
        e.relation = Some(rel.to_string());
        e.paper = None;
        out.push(e);
    };
    check(
        "check_alpha",
        "alpha - (1 + x1/(2 x2)) = 0",
        &["alpha", "x2_over_x1"],
        &|v| v[0] - (1.0 + 1.0 / (2.0 * v[1])),
    );
    check("check_beta", "beta - 1/x2 = 0", &["beta", "x2"], &|v| {
        v[0] - 1.0 / v[1]
    });
    check(
        "check_sigma_max",
        "sigma_max slope - (2 x2/3 - x1) = 0",
        &["sigma_max_slope", x1_id, "x2"],
        &|v| v[0] - (2.0 * v[2] / 3.0 - v[1]),
    );
    check(
        "check_small_m_exponent",
        "b (small-m collapse) - x1/x2 = 0",
        &["small_m_exponent", "x2_over_x1"],
        &|v| v[0] - 1.0 / v[1],
    );
    check(
        "check_delta_size_exponent",
        "b' (delta collapse) - 2/x2 = 0",
        &["delta_size_exponent", "x2"],
        &|v| v[0] - 2.0 / v[1],
    );
    check(
        "check_large_m",
        "a - 2 b (large-m collapse; mass conservation) = 0",
        &["large_m_amplitude", "large_m_exponent"],
        &|v| v[0] - 2.0 * v[1],
    );
    check(
        "check_t1",
        "t1 delta exponent - (-2/x1) = 0",
        &["t1_delta_exponent", x1_id],
        &|v| v[0] + 2.0 / v[1],
    );
    check(
        "check_x1_slope",
        "x1 (slope) - x1 (collapse) = 0",
        &["x1_slope", "x1"],
        &|v| v[0] - v[1],
    );
    out
}

/// Combines the parts of an estimate (module docs): the weighted mean of the `ok`
/// parts, else of the unreliable ones (then the estimate is unreliable), else no
/// value. `skipped` are reasons for components that gave no part at all.
fn finish_with(mut e: Estimate, skipped: Vec<String>, prior: Option<&Estimate>) -> Estimate {
    // replaying a plan, the weights are the full data's, so that a replica differs
    // from the full estimate only through the values of its components
    // and so is the choice of components
    let twin = |p: &Part| {
        prior.and_then(|q| {
            q.parts
                .iter()
                .find(|r| matches(r, p.case.as_deref(), p.size) && r.get("t") == p.get("t"))
        })
    };
    let weight_se = |p: &Part| twin(p).map_or(p.se, |r| r.se);
    let is_ok = |p: &Part| match prior {
        Some(_) => twin(p).is_some_and(|r| r.status == Status::Ok),
        None => p.status == Status::Ok,
    };
    let ok: Vec<(f64, f64)> = e
        .parts
        .iter()
        .filter(|p| is_ok(p))
        .map(|p| (p.value, weight_se(p)))
        .collect();
    let weak: Vec<String> = e
        .parts
        .iter()
        .filter(|p| !is_ok(p))
        .map(|p| format!("{}: {}", p.who(), p.reason.clone().unwrap_or_default()))
        .collect();
    if let Some((v, se)) = fit::combine(&ok) {
        e.set(v, se);
        if e.fit_se.is_none() {
            e.unreliable("no fit-based uncertainty");
        }
        for w in weak {
            e.note(format!("left out (unreliable) {w}"));
        }
        for s in skipped {
            e.note(format!("no component: {s}"));
        }
        return e;
    }
    let all: Vec<(f64, f64)> = e.parts.iter().map(|p| (p.value, weight_se(p))).collect();
    match fit::combine(&all) {
        Some((v, se)) => {
            e.set(v, se);
            e.unreliable(&weak.join("; "));
            for s in skipped {
                e.note(format!("no component: {s}"));
            }
        }
        None => e.insufficient(&skipped.join("; ")),
    }
    e
}

// ---------------------------------------------------------------- data access

/// Standing caveat on the free size exponents of the small-m collapses.
const WEAK_2D: &str = "secondary estimate: where N(m) is close to a pure power law in the region, the free 2-D collapse is constrained only along alpha - tau b = const, so b can be biased far beyond its fit error by small corrections to scaling (the paper: 'possible to obtain data collapse for a range of x2'); alpha and beta use b from the sigma estimates";

/// Which per-size quantity.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Qty {
    Sigma,
    Uc2,
    Frag,
}

/// Where a per-size time series came from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Source {
    /// The exact size.
    Exact(f64),
    /// The logarithmic bin `[lo, hi]`.
    Bin(f64, f64),
}

impl Source {
    pub(crate) fn label(self) -> String {
        match self {
            Source::Exact(m) => format!("m={m}"),
            Source::Bin(lo, hi) if same(lo, hi) => format!("m={lo}"),
            Source::Bin(lo, hi) => format!("m={lo}..{hi}"),
        }
    }
}

fn tables(case: &CaseData, q: Qty) -> (Option<Cow<'_, SizeTable>>, Option<&BinnedTable>) {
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

/// The time series of a per-size quantity at size `m` from a given source.
pub(crate) fn series_from(case: &CaseData, q: Qty, src: Source) -> Curve {
    let (exact, binned) = tables(case, q);
    match src {
        Source::Exact(m) => exact.map(|t| t.at_size(m)).unwrap_or_default(),
        Source::Bin(lo, _) => binned.map(|b| b.containing(lo)).unwrap_or_default(),
    }
}

/// The time series of a per-size quantity at size `m` for one case: the exact size if
/// it has at least `need` points with `min_count` samples, else the logarithmic bin
/// containing `m`.
pub(crate) fn size_series(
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
pub(crate) fn usable(c: &[crate::data::Sample], cfg: &AnalysisConfig) -> Vec<LogPoint> {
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
fn counted(c: &[crate::data::Sample], min_count: f64) -> Vec<LogPoint> {
    fit::log_points(c, min_count)
}

/// Of points closer than `ratio` in `x`, keeps the first.
pub(crate) fn thin(points: Vec<LogPoint>, ratio: f64) -> Vec<LogPoint> {
    let lr = ratio.ln();
    let mut out: Vec<LogPoint> = Vec::with_capacity(points.len());
    for p in points {
        if out.last().is_none_or(|l| p.lx - l.lx >= lr - 1e-12) {
            out.push(p);
        }
    }
    out
}

/// The points at the given abscissae, within 5% (a size bin's cluster-weighted mean
/// size moves a little from replica to replica; bins are about 19% apart, times a
/// factor 2 or 1 + dt/t).
fn pick(points: &[LogPoint], xs: &[f64]) -> Vec<LogPoint> {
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

fn within(points: &[LogPoint], lo: f64, hi: f64) -> Vec<LogPoint> {
    let (a, b) = (lo.ln() - 1e-9, hi.ln() + 1e-9);
    points
        .iter()
        .copied()
        .filter(|p| p.lx >= a && p.lx <= b)
        .collect()
}

/// The coherence time `t_c(m)` of a case (see [`crate::regime`]): from the exact size
/// when it has data enough, else from the bin containing `m`. `Before` counts as
/// compact from the first observation.
pub(crate) fn coherence_time(case: &CaseData, m: f64, cfg: &AnalysisConfig) -> Result<f64, String> {
    let Some((_, src)) = size_series(case, Qty::Sigma, m, cfg.min_count, 2) else {
        return Err(format!("no sigma data at m={m}"));
    };
    coherence_time_src(case, src, cfg)
}

/// [`coherence_time`] from a given source.
pub(crate) fn coherence_time_src(
    case: &CaseData,
    src: Source,
    cfg: &AnalysisConfig,
) -> Result<f64, String> {
    let s = series_from(case, Qty::Sigma, src);
    let u = series_from(case, Qty::Uc2, src);
    if u.is_empty() {
        return Err(format!("no <u_c^2> data at {}", src.label()));
    }
    match regime::coherence_time(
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

/// `t1(delta, m)`: where `sigma(m, t)` falls below `delta^2` for good, after `t_c(m)`.
pub(crate) fn crossover_time(
    case: &CaseData,
    m: f64,
    cfg: &AnalysisConfig,
) -> Result<(f64, f64), String> {
    let (_, src) = size_series(case, Qty::Sigma, m, cfg.min_count, 2)
        .ok_or_else(|| format!("no sigma data at m={m}"))?;
    crossover_time_src(case, src, cfg)
}

/// [`crossover_time`] from a given source.
pub(crate) fn crossover_time_src(
    case: &CaseData,
    src: Source,
    cfg: &AnalysisConfig,
) -> Result<(f64, f64), String> {
    let delta = case.delta().ok_or("not a delta case")?;
    let tc = coherence_time_src(case, src, cfg)?;
    let s = series_from(case, Qty::Sigma, src);
    let pts: Vec<LogPoint> = counted(&s, cfg.min_count)
        .into_iter()
        .filter(|p| p.x() >= tc * (1.0 - 1e-9))
        .collect();
    match regime::falls_below(&pts, delta * delta) {
        Crossing::At { x, sd_ln } => Ok((x, sd_ln)),
        Crossing::Before(x) => Err(format!(
            "sigma({}) is already below delta^2 at t_c = {}",
            src.label(),
            short(x)
        )),
        Crossing::Never(x) => Err(format!(
            "sigma({}) stays above delta^2 up to the last usable time t={}",
            src.label(),
            short(x)
        )),
        Crossing::NoData => Err(format!("no sigma data at {} after t_c", src.label())),
    }
}

/// `m*(t, delta)` as a number: `Some(0)` when no size fragments, `None` when it is
/// unresolved (beyond the data) or there are no sigma data.
pub(crate) fn crossover_size(case: &CaseData, t: f64, cfg: &AnalysisConfig) -> Option<f64> {
    match regime::crossover_size(case, t, cfg.min_count) {
        Crossing::At { x, .. } => Some(x),
        Crossing::Before(_) => Some(0.0),
        Crossing::Never(_) | Crossing::NoData => None,
    }
}

/// `N(m, t)` at time `t`: binned (per unit m) when available, else exact.
pub(crate) fn n_curve(case: &CaseData, t: f64) -> Curve {
    match (&case.cluster_number_binned, &case.cluster_number) {
        (Some(b), _) if b.rows.iter().any(|r| same(r.t, t)) => b.at_time(t),
        (_, Some(n)) => n.at_time(t),
        _ => Vec::new(),
    }
}

/// The base observation times of the size distribution of a case (of a time and its
/// `t + dt` partner less than 10% later, only the first: the same realizations one
/// time unit apart are not a second independent curve).
pub(crate) fn n_times(case: &CaseData) -> Vec<f64> {
    let all = case
        .cluster_number_binned
        .as_ref()
        .map(BinnedTable::times)
        .or_else(|| case.cluster_number.as_ref().map(SizeTable::times))
        .unwrap_or_default();
    let mut out: Vec<f64> = Vec::new();
    for t in all {
        if out.last().is_none_or(|&l| t >= l * 1.1) {
            out.push(t);
        }
    }
    out
}

/// The small-m region at time `t`: `small_m_min_size <= m < min(m*(t)/small_m_margin,
/// m_x(t))`, where `m_x` is the fragmentation-excess size ([`excess_size`]); `None`
/// when neither bound is resolved or the region is empty.
pub(crate) fn small_region(case: &CaseData, t: f64, cfg: &AnalysisConfig) -> Option<(f64, f64)> {
    let by_sigma = crossover_size(case, t, cfg).map(|m| m / cfg.small_m_margin);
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
pub(crate) fn excess_size(case: &CaseData, t: f64, cfg: &AnalysisConfig) -> Option<f64> {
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
pub(crate) fn large_region(case: &CaseData, t: f64, cfg: &AnalysisConfig) -> Option<(f64, f64)> {
    let ms = crossover_size(case, t, cfg)?;
    let lo = cfg.min_collapse_size.max(cfg.large_m_margin * ms);
    let hi = regime::compact_up_to(case, t, lo, cfg.coherence_ratio, cfg.min_count)
        .unwrap_or(f64::INFINITY);
    (hi > lo).then_some((lo, hi))
}

/// Sizes for a collapse over sizes: exact sizes `>= min_size` whose usable points at
/// `t >= t_c(m)` number at least `need`, thinned to be `ratio` apart, at most `max`.
fn pick_sizes(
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

/// The fixed time for the delta collapse (see [`AnalysisConfig::fixed_time`]): among
/// the times, not after the configured one, observed by every step case, the one at
/// which the most deltas have a small-m region with `min_curve_points` usable sizes
/// (the latest of those; the latest common time when no delta has one).
pub(crate) fn fixed_time(data: &StudyData, cfg: &AnalysisConfig) -> Option<f64> {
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

// ---------------------------------------------------------------- estimators

struct Ctx<'a> {
    data: &'a StudyData,
    cfg: &'a AnalysisConfig,
    plan: Option<&'a Estimates>,
}

/// A collapse curve with its rule-based region.
struct Candidate {
    param: f64,
    label: String,
    points: Vec<LogPoint>,
    lo: f64,
    hi: f64,
}

/// The result of one collapse: the optimiser's result and the regions used.
struct Collapsed {
    result: CollapseResult,
    regions: Vec<Region>,
    status: Status,
    reason: Option<String>,
    extent: Range,
}

impl Ctx<'_> {
    fn prior(&self, id: &str, case: Option<&str>, size: Option<f64>) -> Option<&Part> {
        self.plan.and_then(|p| p.part(id, case, size))
    }

    /// The usable points of a curve; replaying a plan, every positive point (the plan's
    /// ranges and regions select them, and a replica must not lose a point the full
    /// data used because its own error or count fell past a threshold).
    fn pts(&self, c: &[crate::data::Sample]) -> Vec<LogPoint> {
        if self.plan.is_some() {
            counted(c, 1.0)
        } else {
            usable(c, self.cfg)
        }
    }

    /// [`finish_with`] with the plan's estimate of the same id.
    fn finish(&self, e: Estimate, skipped: Vec<String>) -> Estimate {
        let prior = self.plan.and_then(|p| p.get(&e.id));
        finish_with(e, skipped, prior)
    }

    /// A rule-based region, or (replaying a plan, whose regions are used instead) an
    /// open one when the rule fails on this replica.
    fn region<T>(&self, rule: Option<T>, open: T) -> Option<T> {
        match rule {
            Some(r) => Some(r),
            None if self.plan.is_some() => Some(open),
            None => None,
        }
    }

    /// `t_c[<case>]`.
    fn coherence_times(&self) -> Vec<Estimate> {
        let m = self.cfg.m_ref();
        self.data
            .step_cases()
            .into_iter()
            .map(|(case, delta)| {
                let mut e = Estimate::new(
                    &format!("t_c[{}]", case.name),
                    &format!("t_c(delta={delta})"),
                    &format!("end of the early transient: clusters of size m_ref = {m} become compact"),
                    Kind::Crossover,
                    &format!(
                        "time after which sigma(m={m}, t) < <u_c^2>(m={m}, t) at every later observation (log-log interpolation)"
                    ),
                );
                match coherence_time(case, m, self.cfg) {
                    Ok(t) => {
                        e.set(t, f64::NAN);
                        e.fit_se = None;
                        e.parts.push(Part::new(Some(&case.name), Some(m), t, f64::NAN));
                    }
                    Err(why) => e.insufficient(&why),
                }
                e
            })
            .collect()
    }

    /// A power-law fit of one series over `[lo, hi]` by the fit-range rule (or the
    /// plan's range), as a part with its status.
    #[allow(clippy::too_many_arguments)]
    fn power_fit(
        &self,
        id: &str,
        case: Option<&str>,
        size: Option<f64>,
        points: Vec<LogPoint>,
        bounds: (f64, f64),
        anchor: Anchor,
        variable: &str,
        sign: f64,
    ) -> Result<Part, String> {
        let who = {
            let p = Part::new(case, size, 0.0, 0.0);
            p.who()
        };
        let pts = if self.plan.is_some() {
            points.clone()
        } else {
            within(&points, bounds.0, bounds.1)
        };
        let pts = if variable == "t" {
            thin(pts, self.cfg.time_merge_ratio)
        } else {
            pts
        };
        let mut used: Vec<f64> = Vec::new();
        let (fit, lo, hi, n, chi2_ok) = if self.plan.is_some() {
            let p = self
                .prior(id, case, size)
                .ok_or_else(|| format!("{who}: not in the plan"))?;
            let r = p.range.as_ref().ok_or("no range")?;
            let sel = pick(&points, &p.xs);
            let f = fit::wls(&sel).ok_or("no fit on the plan's points")?;
            (f, r.lo, r.hi, r.points, true)
        } else {
            if pts.len() < self.cfg.window.min_points {
                return Err(format!(
                    "{who}: {} usable points in {variable} in [{}, {}] (need {})",
                    pts.len(),
                    short(bounds.0),
                    short(bounds.1.min(f64::MAX)),
                    self.cfg.window.min_points
                ));
            }
            let w = fit::select_window(&pts, &self.cfg.window, anchor)
                .ok_or_else(|| format!("{who}: no window with stable local slopes"))?;
            used = pts[w.lo..=w.hi].iter().map(LogPoint::x).collect();
            (w.fit, w.x_lo, w.x_hi, w.hi - w.lo + 1, w.chi2_ok)
        };
        let mut p = Part::new(case, size, sign * fit.slope, fit.slope_se);
        p.xs = match self.prior(id, case, size) {
            Some(q) if self.plan.is_some() => q.xs.clone(),
            _ => used,
        };
        p.range = Some(Range {
            variable: variable.to_string(),
            lo,
            hi,
            points: n,
        });
        p.quality = Some(fit.chi2_dof());
        p.other.push(("amplitude_ln".into(), fit.intercept));
        p.other.push(("slope".into(), fit.slope));
        self.judge_fit(&mut p, &fit, lo, hi, chi2_ok);
        Ok(p)
    }

    fn judge_fit(&self, p: &mut Part, fit: &LineFit, lo: f64, hi: f64, chi2_ok: bool) {
        let decades = (hi / lo).log10();
        if decades < self.cfg.min_decades - 1e-9 {
            p.unreliable(format!(
                "the power-law window spans {decades:.2} decades (< {})",
                self.cfg.min_decades
            ));
        }
        if !chi2_ok || (fit.weighted && fit.chi2_dof() > fit::chi2_dof_limit(fit.dof)) {
            p.unreliable(format!(
                "chi2/dof = {:.2} (limit {:.2})",
                fit.chi2_dof(),
                fit::chi2_dof_limit(fit.dof)
            ));
        }
        if !fit.slope_se.is_finite() {
            p.unreliable("no slope error".into());
        } else if fit.slope_se > (0.25 * fit.slope.abs()).max(0.1) {
            p.unreliable(format!(
                "slope {} ± {}: not determined (error above max(25%, 0.1))",
                short(fit.slope),
                short(fit.slope_se)
            ));
        }
    }

    /// A collapse of candidate curves (or of the plan's regions of them).
    fn collapse(
        &self,
        prior: Option<&Part>,
        candidates: Vec<Candidate>,
        ranges: &[ParamRange],
        transform: &dyn Fn(&[f64]) -> (f64, f64),
        variable: &str,
    ) -> Result<Collapsed, String> {
        let mut curves = Vec::new();
        let mut regions = Vec::new();
        for c in candidates {
            let (lo, hi) = match prior {
                Some(p) => match p.regions.iter().find(|r| same(r.param, c.param)) {
                    Some(r) => (r.lo, r.hi),
                    None => continue,
                },
                None if self.plan.is_some() => continue,
                None => (c.lo, c.hi),
            };
            let pts = match prior.and_then(|p| p.regions.iter().find(|r| same(r.param, c.param))) {
                Some(r) => pick(&c.points, &r.xs),
                None => within(&c.points, lo, hi),
            };
            if pts.len() < self.cfg.min_curve_points {
                continue;
            }
            regions.push(Region {
                param: c.param,
                lo: pts.first().map_or(lo, LogPoint::x),
                hi: pts.last().map_or(hi, LogPoint::x),
                points: pts.len(),
                xs: pts.iter().map(LogPoint::x).collect(),
            });
            curves.push(CollapseCurve {
                label: c.label,
                p: c.param.ln(),
                points: pts,
            });
        }
        if curves.len() < 2 {
            return Err(format!(
                "{} curve(s) with >= {} usable points in the region (a collapse needs two)",
                curves.len(),
                self.cfg.min_curve_points
            ));
        }
        let r = collapse::optimise(&curves, ranges, transform, self.cfg.min_overlap)?;
        let mut why = Vec::new();
        for (k, b) in r.at_boundary.iter().enumerate() {
            if *b {
                why.push(format!(
                    "minimum at the edge of the search box in {} ({} in [{}, {}])",
                    ranges[k].name,
                    short(r.params[k]),
                    short(ranges[k].lo),
                    short(ranges[k].hi)
                ));
            }
        }
        if r.quality.s > self.cfg.max_collapse_s {
            why.push(format!(
                "S = {:.1} at the minimum (> {}): the curves do not collapse within their errors",
                r.quality.s, self.cfg.max_collapse_s
            ));
        }
        if r.quality.curves < 3 {
            why.push(format!(
                "only {} curves overlap: two curves always match by a shift, the scaling form is not tested",
                r.quality.curves
            ));
        }
        if r.se.iter().any(|s| !s.is_finite()) {
            why.push("the minimum is not quadratic (no curvature error)".into());
        }
        if let Some(rho) = r.correlation
            && rho.abs() > self.cfg.max_correlation
        {
            why.push(format!(
                    "nearly degenerate (parameter correlation {rho:.3}): the data fix only a combination of the two exponents"
                ));
        }
        let xs: Vec<f64> = regions.iter().flat_map(|g| [g.lo, g.hi]).collect();
        let extent = Range {
            variable: variable.to_string(),
            lo: xs.iter().copied().fold(f64::INFINITY, f64::min),
            hi: xs.iter().copied().fold(0.0, f64::max),
            points: r.quality.points,
        };
        Ok(Collapsed {
            result: r,
            regions,
            status: if why.is_empty() {
                Status::Ok
            } else {
                Status::Unreliable
            },
            reason: (!why.is_empty()).then(|| why.join("; ")),
            extent,
        })
    }

    fn part_of(
        &self,
        c: &Collapsed,
        k: usize,
        case: Option<&str>,
        size: Option<f64>,
        value: f64,
        se: f64,
    ) -> Part {
        let mut p = Part::new(case, size, value, se);
        p.quality = Some(c.result.quality.s);
        p.range = Some(c.extent.clone());
        p.regions = c.regions.clone();
        p.status = c.status;
        p.reason = c.reason.clone();
        for (j, v) in c.result.params.iter().enumerate() {
            if j != k {
                p.other.push((format!("param{j}"), *v));
            }
        }
        if let Some(rho) = c.result.correlation {
            p.other.push(("correlation".into(), rho));
        }
        p
    }

    // ---- sigma

    /// Lower time bound of per-size series: `t_c(m)`.
    fn t_lower(&self, case: &CaseData, m: f64) -> Result<f64, String> {
        coherence_time(case, m, self.cfg).map_err(|e| format!("{}: {e}", case.name))
    }

    fn x1_collapse(&self) -> Estimate {
        let mut e = Estimate::new(
            "x1",
            "x1",
            "sigma(t,delta) = delta^2 f1(t delta^(2/x1)) at fixed m",
            Kind::Exponent,
            "1-D collapse over delta of ln(sigma/delta^2) vs ln(t delta^a), a in [0.05, 3], x1 = 2/a; each curve for t_c(m) <= t <= sigma_collapse_span t1(delta, m) (power law, crossover, start of the plateau); per reference size, combined",
        );
        let cases = self.data.step_cases();
        if cases.len() < 2 {
            e.insufficient(&format!(
                "{} step-law case(s); the delta collapse needs at least two deltas",
                cases.len()
            ));
            return e;
        }
        let mut skipped = Vec::new();
        for &m in &self.cfg.reference_sizes {
            let mut cands = Vec::new();
            for (case, delta) in &cases {
                let Some((c, src)) = size_series(
                    case,
                    Qty::Sigma,
                    m,
                    self.cfg.min_count,
                    self.cfg.min_curve_points,
                ) else {
                    skipped.push(format!("{} m={m}: no sigma series", case.name));
                    continue;
                };
                match self
                    .t_lower(case, m)
                    .or_else(|e| if self.plan.is_some() { Ok(0.0) } else { Err(e) })
                {
                    Ok(tc) => cands.push(Candidate {
                        param: *delta,
                        label: format!("delta={delta}, {}", src.label()),
                        points: self.pts(&c),
                        lo: tc,
                        hi: crossover_time_src(case, src, self.cfg)
                            .map_or(f64::INFINITY, |t| t.0 * self.cfg.sigma_collapse_span),
                    }),
                    Err(why) => skipped.push(why),
                }
            }
            let prior = self.prior("x1", None, Some(m));
            if self.plan.is_some() && prior.is_none() {
                continue;
            }
            match self.collapse(
                prior,
                cands,
                &[ParamRange::new("a", 0.05, 3.0)],
                &|th| (th[0], -2.0),
                "t",
            ) {
                Ok(c) => {
                    let a = c.result.params[0];
                    let se = 2.0 * c.result.se[0] / (a * a);
                    let mut p = self.part_of(&c, 0, None, Some(m), 2.0 / a, se);
                    p.other.push(("a=2/x1".into(), a));
                    e.parts.push(p);
                }
                Err(why) => skipped.push(format!("m={m}: {why}")),
            }
        }
        self.finish(e, skipped)
    }

    fn x1_slope(&self) -> Estimate {
        let mut e = Estimate::new(
            "x1_slope",
            "x1 (slope)",
            "sigma ~ t^-x1 between the transient and the crossover",
            Kind::Exponent,
            "power-law fit of sigma(m,t) vs t at the reference sizes for t_c(m) <= t < t1(delta, m), fit-range rule; combined over cases and sizes",
        );
        let mut skipped = Vec::new();
        for (case, delta) in self.data.step_cases() {
            for &m in &self.cfg.reference_sizes {
                let Some((c, src)) = size_series(case, Qty::Sigma, m, self.cfg.min_count, 2) else {
                    skipped.push(format!("{} m={m}: no sigma series", case.name));
                    continue;
                };
                let tc = match self.t_lower(case, m) {
                    Ok(t) => t,
                    Err(_) if self.plan.is_some() => 0.0,
                    Err(w) => {
                        skipped.push(w);
                        continue;
                    }
                };
                let pts = self.pts(&c);
                let hi = match regime::falls_below(
                    &counted(&c, self.cfg.min_count)
                        .into_iter()
                        .filter(|p| p.x() >= tc * (1.0 - 1e-9))
                        .collect::<Vec<_>>(),
                    delta * delta,
                ) {
                    // the last observation before the crossing
                    Crossing::At { x, .. } => x * (1.0 - 1e-9),
                    Crossing::Never(_) => f64::INFINITY,
                    _ if self.plan.is_some() => f64::INFINITY,
                    Crossing::Before(_) | Crossing::NoData => {
                        skipped.push(format!(
                            "{} {}: sigma below delta^2 already at t_c",
                            case.name,
                            src.label()
                        ));
                        continue;
                    }
                };
                match self.power_fit(
                    "x1_slope",
                    Some(&case.name),
                    Some(m),
                    pts,
                    (tc, hi),
                    Anchor::Any,
                    "t",
                    -1.0,
                ) {
                    Ok(mut p) => {
                        p.other.push(("t_c".into(), tc));
                        e.parts.push(p);
                    }
                    Err(w) => skipped.push(w),
                }
            }
        }
        if e.parts.is_empty() && skipped.is_empty() {
            skipped.push("no step-law case".into());
        }
        self.finish(e, skipped)
    }

    fn x2_over_x1(&self) -> Estimate {
        let mut e = Estimate::new(
            "x2_over_x1",
            "x2/x1",
            "sigma(t,m) = f2(t / m^(x2/x1)) at fixed delta",
            Kind::Exponent,
            "1-D collapse over sizes (exact m >= min_collapse_size, at least 1.4 apart, with min_curve_points + 2 usable times) of ln sigma vs ln(t m^-c), c in [0, 3], each curve for t_c(m) <= t <= sigma_collapse_span t1(delta, m); per step case, combined",
        );
        let mut skipped = Vec::new();
        let cases = self.data.step_cases();
        if cases.is_empty() {
            e.insufficient("no step-law case");
            return e;
        }
        for (case, _) in cases {
            let Some(sigma) = &case.sigma else {
                skipped.push(format!("{}: no sigma.csv", case.name));
                continue;
            };
            let prior = self.prior("x2_over_x1", Some(&case.name), None);
            if self.plan.is_some() && prior.is_none() {
                continue;
            }
            let tc_of = |m: f64| coherence_time(case, m, self.cfg).ok();
            let sizes: Vec<f64> = match prior {
                Some(p) => p.regions.iter().map(|r| r.param).collect(),
                None => pick_sizes(
                    sigma,
                    &|m| match tc_of(m) {
                        Some(tc) => self
                            .pts(&sigma.at_size(m))
                            .iter()
                            .filter(|p| p.x() >= tc * (1.0 - 1e-9))
                            .count(),
                        None => 0,
                    },
                    self.cfg.min_collapse_size,
                    self.cfg.min_curve_points + 2,
                    self.cfg.size_ratio,
                    self.cfg.max_sizes,
                ),
            };
            let cands: Vec<Candidate> = sizes
                .iter()
                .filter_map(|&m| {
                    Some(Candidate {
                        param: m,
                        label: format!("m={m}"),
                        points: self.pts(&sigma.at_size(m)),
                        lo: self.region(tc_of(m), 0.0)?,
                        hi: crossover_time_src(case, Source::Exact(m), self.cfg)
                            .map_or(f64::INFINITY, |t| t.0 * self.cfg.sigma_collapse_span),
                    })
                })
                .collect();
            match self.collapse(
                prior,
                cands,
                &[ParamRange::new("c", 0.0, 3.0)],
                &|th| (-th[0], 0.0),
                "t",
            ) {
                Ok(c) => {
                    let (v, se) = (c.result.params[0], c.result.se[0]);
                    let mut p = self.part_of(&c, 0, Some(&case.name), None, v, se);
                    p.range = Some(Range {
                        variable: "m".into(),
                        lo: sizes.first().copied().unwrap_or(f64::NAN),
                        hi: sizes.last().copied().unwrap_or(f64::NAN),
                        points: c.result.quality.points,
                    });
                    e.parts.push(p);
                }
                Err(why) => skipped.push(format!("{}: {why}", case.name)),
            }
        }
        self.finish(e, skipped)
    }

    fn uc2_slope(&self) -> Estimate {
        let mut e = Estimate::new(
            "uc2_slope",
            "d ln<u_c^2>/d ln t",
            "<u_c^2> ~ t^(-2/3), no delta dependence",
            Kind::Exponent,
            "power-law fit of <u_c^2>(m,t) vs t at the reference sizes for t >= t_c(m), fit-range rule with the window ending at one of the last two usable times (the paper: t^(-2/3) \"at large t\"); combined over cases and sizes",
        );
        let mut skipped = Vec::new();
        for (case, _) in self.data.step_cases() {
            for &m in &self.cfg.reference_sizes {
                let Some((c, _)) = size_series(case, Qty::Uc2, m, self.cfg.min_count, 2) else {
                    skipped.push(format!("{} m={m}: no <u_c^2> series", case.name));
                    continue;
                };
                let tc = match self.t_lower(case, m) {
                    Ok(t) => t,
                    Err(_) if self.plan.is_some() => 0.0,
                    Err(w) => {
                        skipped.push(w);
                        continue;
                    }
                };
                match self.power_fit(
                    "uc2_slope",
                    Some(&case.name),
                    Some(m),
                    self.pts(&c),
                    (tc, f64::INFINITY),
                    Anchor::End(2),
                    "t",
                    1.0,
                ) {
                    Ok(p) => e.parts.push(p),
                    Err(w) => skipped.push(w),
                }
            }
        }
        self.finish(e, skipped)
    }

    /// A whole-system time series fitted from the case's global `t_c` on, up to `hi`.
    #[allow(clippy::too_many_arguments)]
    fn system_fit(
        &self,
        e: &mut Estimate,
        skipped: &mut Vec<String>,
        case: &CaseData,
        series: Option<&crate::data::TimeSeries>,
        name: &str,
        hi: &dyn Fn(&[LogPoint]) -> Result<f64, String>,
    ) {
        let Some(s) = series else {
            skipped.push(format!("{}: no {name}.csv", case.name));
            return;
        };
        let tc = match self.t_lower(case, self.cfg.m_ref()) {
            Ok(t) => t,
            Err(_) if self.plan.is_some() => 0.0,
            Err(w) => {
                skipped.push(format!("{w} (no t_c)"));
                return;
            }
        };
        let pts = self.pts(&s.samples);
        let upper = match hi(&counted(&s.samples, self.cfg.min_count)) {
            Ok(h) => h,
            Err(_) if self.plan.is_some() => f64::INFINITY,
            Err(w) => {
                skipped.push(format!("{}: {w}", case.name));
                return;
            }
        };
        match self.power_fit(
            &e.id.clone(),
            Some(&case.name),
            None,
            pts,
            (tc, upper),
            Anchor::Any,
            "t",
            1.0,
        ) {
            Ok(mut p) => {
                p.other.push(("t_c".into(), tc));
                e.parts.push(p);
            }
            Err(w) => skipped.push(w),
        }
    }

    fn sigma_max_slope(&self) -> Estimate {
        let mut e = Estimate::new(
            "sigma_max_slope",
            "d ln sigma_max/d ln t",
            "sigma_max ~ t^(2 x2/3 - x1)",
            Kind::Exponent,
            "power-law fit of sigma_max vs t from t_c until sigma_max falls below delta^2 for good (the delta-independent regime), fit-range rule; combined over cases",
        );
        let mut skipped = Vec::new();
        for (case, delta) in self.data.step_cases() {
            let hi = |pts: &[LogPoint]| match regime::falls_below(pts, delta * delta) {
                Crossing::At { x, .. } => Ok(x * (1.0 - 1e-9)),
                Crossing::Never(_) => Ok(f64::INFINITY),
                _ => Err("sigma_max below delta^2 from the start".to_string()),
            };
            self.system_fit(
                &mut e,
                &mut skipped,
                case,
                case.largest_sigma.as_ref(),
                "largest_sigma",
                &hi,
            );
        }
        self.finish(e, skipped)
    }

    fn m_max_slope(&self) -> Estimate {
        let mut e = Estimate::new(
            "m_max_slope",
            "d ln M_max/d ln t",
            "M_max ~ t^(2/3)",
            Kind::Exponent,
            "power-law fit of M_max vs t for t >= t_c, fit-range rule; combined over cases",
        );
        let mut skipped = Vec::new();
        for (case, _) in self.data.step_cases() {
            self.system_fit(
                &mut e,
                &mut skipped,
                case,
                case.largest_size.as_ref(),
                "largest_size",
                &|_| Ok(f64::INFINITY),
            );
        }
        let mut e = self.finish(e, skipped);
        if e.value.is_some() {
            e.note("the mean of the largest of ~N t^(-2/3) clusters carries extreme-value corrections (a slowly varying factor), so its effective exponent may sit below 2/3 at these sizes".into());
        }
        e
    }

    fn energy_slope(&self) -> Estimate {
        let mut e = Estimate::new(
            "energy_slope",
            "d ln E/d ln t",
            "E ~ t^(-2/3) in the clustered regime",
            Kind::Exponent,
            "power-law fit of E vs t for t >= t_c (after the Haff regime and the formation of clusters), fit-range rule; combined over cases",
        );
        let mut skipped = Vec::new();
        for (case, _) in self.data.step_cases() {
            self.system_fit(
                &mut e,
                &mut skipped,
                case,
                case.energy.as_ref(),
                "energy",
                &|_| Ok(f64::INFINITY),
            );
        }
        self.finish(e, skipped)
    }

    fn t1(&self) -> (Vec<Estimate>, Estimate) {
        let mut out = Vec::new();
        let mut pts = Vec::new();
        let m_ref = self.cfg.m_ref();
        for (case, delta) in self.data.step_cases() {
            let id = format!("t1[{}]", case.name);
            let mut e = Estimate::new(
                &id,
                &format!("t1(delta={delta})"),
                "crossover time: sigma(m_ref, t) reaches delta^2",
                Kind::Crossover,
                &format!(
                    "time after which sigma(m={m_ref}, t) < delta^2 at every later observation, searched from t_c(m={m_ref}) on, log-log interpolation between observation times"
                ),
            );
            match crossover_time(case, m_ref, self.cfg) {
                Ok((t1, sd_ln)) => {
                    e.set(t1, t1 * sd_ln);
                    e.parts
                        .push(Part::new(Some(&case.name), Some(m_ref), t1, t1 * sd_ln));
                    pts.push(LogPoint {
                        lx: delta.ln(),
                        ly: t1.ln(),
                        sd: sd_ln,
                    });
                }
                Err(why) => e.insufficient(&why),
            }
            out.push(e);
        }
        let mut g = Estimate::new(
            "t1_delta_exponent",
            "d ln t1/d ln delta",
            "t1 ~ delta^(-2/x1)",
            Kind::Exponent,
            "weighted least-squares fit of ln t1 vs ln delta over all deltas with a crossover",
        );
        if pts.len() < 2 {
            g.insufficient(&format!(
                "{} delta(s) with a crossover time; the fit needs at least two",
                pts.len()
            ));
            return (out, g);
        }
        let fit = fit::wls(&pts).or_else(|| {
            let unweighted: Vec<LogPoint> = pts
                .iter()
                .map(|p| LogPoint { sd: f64::NAN, ..*p })
                .collect();
            fit::wls(&unweighted)
        });
        match fit {
            Some(f) => {
                let mut p = Part::new(None, Some(m_ref), f.slope, f.slope_se);
                p.range = Some(Range {
                    variable: "delta".into(),
                    lo: pts.iter().map(|p| p.lx.exp()).fold(f64::INFINITY, f64::min),
                    hi: pts.iter().map(|p| p.lx.exp()).fold(0.0, f64::max),
                    points: pts.len(),
                });
                p.quality = Some(f.chi2_dof());
                p.other.push(("amplitude_ln".into(), f.intercept));
                if pts.len() < 3 {
                    p.unreliable(
                        "only two deltas: the line has no degrees of freedom to test the power law"
                            .into(),
                    );
                } else if f.weighted && f.chi2_dof() > fit::chi2_dof_limit(f.dof) {
                    p.unreliable(format!("chi2/dof = {:.2}", f.chi2_dof()));
                }
                g.parts.push(p);
                g = self.finish(g, Vec::new());
            }
            None => g.insufficient("the t1 values do not determine a line"),
        }
        (out, g)
    }

    // ---- fragmentation

    fn eta(&self, c: Option<&Estimate>) -> Estimate {
        let mut e = Estimate::new(
            "eta",
            "eta",
            "W_f(t,m) = m^eta f_w(t / m^(x2/x1)) at fixed delta",
            Kind::Exponent,
            "1-D collapse over sizes (logarithmic bins, m >= min_collapse_size) of ln(W_f m^-eta) vs ln(t m^-c) with c = x2/x1 from the sigma collapse, eta in [-3, 3]; each curve in its fragmentation regime t >= t1(delta, m) (sigma(m) < delta^2 for good: where W_f rises), points with >= min_events fragmentations; per step case, combined",
        );
        let Some(cv) = c.and_then(|c| c.value) else {
            e.insufficient("needs x2/x1 from the sigma collapse");
            return e;
        };
        let dt = self.data.dt.unwrap_or(1.0);
        let mut skipped = Vec::new();
        for (case, _) in self.data.step_cases() {
            let prior = self.prior("eta", Some(&case.name), None);
            if self.plan.is_some() && prior.is_none() {
                continue;
            }
            let cands = self.frag_candidates(case, dt);
            if cands.is_empty() {
                skipped.push(format!("{}: no fragmentation data", case.name));
                continue;
            }
            match self.collapse(
                prior,
                cands,
                &[ParamRange::new("eta", -3.0, 3.0)],
                &|th| (-cv, -th[0]),
                "t",
            ) {
                Ok(col) => {
                    let (v, se) = (col.result.params[0], col.result.se[0]);
                    let mut p = self.part_of(&col, 0, Some(&case.name), None, v, se);
                    p.other.push(("c".into(), cv));
                    let ms: Vec<f64> = col.regions.iter().map(|r| r.param).collect();
                    p.range = Some(Range {
                        variable: "m".into(),
                        lo: ms.iter().copied().fold(f64::INFINITY, f64::min),
                        hi: ms.iter().copied().fold(0.0, f64::max),
                        points: col.result.quality.points,
                    });
                    e.parts.push(p);
                }
                Err(why) => skipped.push(format!("{}: {why}", case.name)),
            }
        }
        let mut e = self.finish(e, skipped);
        if let Some(c) = c {
            inherit(&mut e, &[c]);
            e.inputs = vec![c.id.clone()];
        }
        e
    }

    /// `W_f` curves of one case for the collapse over sizes: the logarithmic bins (or
    /// exact sizes without them) with `m >= min_collapse_size`, points with at least
    /// `min_events` fragmentations, each from `t1(delta, m)` on.
    fn frag_candidates(&self, case: &CaseData, dt: f64) -> Vec<Candidate> {
        let enough = |s: &crate::data::Sample| s.mean * dt * s.count >= self.cfg.min_events;
        let mut out = Vec::new();
        if let Some(b) = &case.fragmentation_binned {
            let mut bins: Vec<(f64, f64)> = b.rows.iter().map(|r| (r.m_lo, r.m_hi)).collect();
            bins.sort_by(|a, b| a.0.total_cmp(&b.0));
            bins.dedup_by(|a, b| same(a.0, b.0));
            for (lo, hi) in bins {
                let rows: Vec<f64> = b
                    .rows
                    .iter()
                    .filter(|r| same(r.m_lo, lo))
                    .map(regime::bin_size)
                    .collect();
                let mut sorted = rows.clone();
                sorted.sort_by(f64::total_cmp);
                let m = sorted.get(sorted.len() / 2).copied().unwrap_or(lo);
                if m < self.cfg.min_collapse_size {
                    continue;
                }
                let t1 = crossover_time_src(case, Source::Bin(lo, hi), self.cfg)
                    .ok()
                    .map(|t| t.0);
                let Some(t1) = self.region(t1, 0.0) else {
                    continue;
                };
                let c: Curve = b.containing(lo).into_iter().filter(enough).collect();
                out.push(Candidate {
                    param: m,
                    label: Source::Bin(lo, hi).label(),
                    points: self.pts(&c),
                    lo: t1,
                    hi: f64::INFINITY,
                });
            }
            // keep bins at least size_ratio apart
            let mut kept: Vec<Candidate> = Vec::new();
            for c in out {
                if kept
                    .last()
                    .is_none_or(|l| c.param >= l.param * self.cfg.size_ratio)
                {
                    kept.push(c);
                }
            }
            return kept;
        }
        let (Some(table), _) = tables(case, Qty::Frag) else {
            return out;
        };
        for m in table.sizes() {
            if m < self.cfg.min_collapse_size {
                continue;
            }
            let t1 = crossover_time_src(case, Source::Exact(m), self.cfg)
                .ok()
                .map(|t| t.0);
            let Some(t1) = self.region(t1, 0.0) else {
                continue;
            };
            let c: Curve = table.at_size(m).into_iter().filter(enough).collect();
            out.push(Candidate {
                param: m,
                label: format!("m={m}"),
                points: self.pts(&c),
                lo: t1,
                hi: f64::INFINITY,
            });
        }
        let mut kept: Vec<Candidate> = Vec::new();
        for c in out
            .into_iter()
            .filter(|c| c.points.len() >= self.cfg.min_curve_points)
        {
            if kept
                .last()
                .is_none_or(|l| c.param >= l.param * self.cfg.size_ratio)
            {
                kept.push(c);
            }
        }
        if kept.len() > self.cfg.max_sizes && self.cfg.max_sizes >= 2 {
            let n = kept.len();
            let idx: Vec<usize> = (0..self.cfg.max_sizes)
                .map(|i| (i * (n - 1)) / (self.cfg.max_sizes - 1))
                .collect();
            kept = kept
                .into_iter()
                .enumerate()
                .filter(|(i, _)| idx.contains(i))
                .map(|(_, c)| c)
                .collect();
        }
        kept
    }

    // ---- size distributions

    /// `N(m, t)` curves of one case over times, with their small-m or large-m regions.
    fn n_candidates(&self, case: &CaseData, small: bool) -> Vec<Candidate> {
        let tc = self.t_lower(case, self.cfg.m_ref()).ok();
        n_times(case)
            .into_iter()
            .filter_map(|t| {
                let open = (0.0, f64::INFINITY);
                let (lo, hi) = if small {
                    self.region(small_region(case, t, self.cfg), open)?
                } else {
                    if self.plan.is_none() && t < tc? * (1.0 - 1e-9) {
                        return None;
                    }
                    self.region(large_region(case, t, self.cfg), open)?
                };
                Some(Candidate {
                    param: t,
                    label: format!("t={t}"),
                    points: self.pts(&n_curve(case, t)),
                    lo,
                    hi,
                })
            })
            .collect()
    }

    fn small_m_time(&self, c: Option<&Estimate>) -> (Estimate, Estimate) {
        let mut e1 = Estimate::new(
            "alpha",
            "alpha",
            "N(m,t) = t^-alpha f4(m / t^(x1/x2)), small m, fixed delta",
            Kind::Exponent,
            "1-D collapse over times of ln(N t^alpha) vs ln(m t^-b) with b = x1/x2 = 1/(x2/x1) from the sigma collapse over sizes (the paper's procedure), alpha in [0, 4], binned sizes in the small-m region small_m_min_size <= m < min(m*(t)/small_m_margin, m_x(t)) (m_x: where N(m,t) falls below excess_factor times the exact sticky-gas distribution); per step case, combined",
        );
        let mut e2 = Estimate::new(
            "small_m_exponent",
            "x1/x2 (free small-m collapse, secondary)",
            "the size scale of the small-m collapse, m / t^b",
            Kind::Exponent,
            "2-D collapse over times of ln(N t^alpha) vs ln(m t^-b), alpha in [0, 4], b in [0.05, 3], same region as alpha; per step case, combined (the free alpha is param0 of the parts)",
        );
        // x1/x2 = 1/(x2/x1)
        let b_fixed = c.and_then(|e| e.value).map(|c| 1.0 / c);
        let mut skip1 = Vec::new();
        let mut skip2 = Vec::new();
        for (case, _) in self.data.step_cases() {
            if case.cluster_number.is_none() && case.cluster_number_binned.is_none() {
                skip1.push(format!("{}: no cluster_number tables", case.name));
                continue;
            }
            let p2 = self.prior("small_m_exponent", Some(&case.name), None);
            if !(self.plan.is_some() && p2.is_none()) {
                match self.collapse(
                    p2,
                    self.n_candidates(case, true),
                    &[
                        ParamRange::new("alpha", 0.0, 4.0),
                        ParamRange::new("b", 0.05, 3.0),
                    ],
                    &|th| (-th[1], th[0]),
                    "m",
                ) {
                    Ok(c) => {
                        let (v, se) = (c.result.params[1], c.result.se[1]);
                        e2.parts
                            .push(self.part_of(&c, 1, Some(&case.name), None, v, se));
                    }
                    Err(w) => skip2.push(format!("{}: {w}", case.name)),
                }
            }
            let Some(bf) = b_fixed else { continue };
            let p1 = self.prior("alpha", Some(&case.name), None);
            if self.plan.is_some() && p1.is_none() {
                continue;
            }
            match self.collapse(
                p1,
                self.n_candidates(case, true),
                &[ParamRange::new("alpha", 0.0, 4.0)],
                &|th| (-bf, th[0]),
                "m",
            ) {
                Ok(c) => {
                    let (v, se) = (c.result.params[0], c.result.se[0]);
                    let mut p = self.part_of(&c, 0, Some(&case.name), None, v, se);
                    p.other.push(("b".into(), bf));
                    e1.parts.push(p);
                }
                Err(w) => skip1.push(format!("{}: {w}", case.name)),
            }
        }
        let mut e1 = if b_fixed.is_none() {
            let mut e = e1;
            e.insufficient("needs x2/x1 from the sigma collapse");
            e
        } else {
            self.finish(e1, skip1)
        };
        if let Some(c) = c {
            inherit(&mut e1, &[c]);
            e1.inputs = vec![c.id.clone()];
        }
        let mut e2 = self.finish(e2, skip2);
        e2.note(WEAK_2D.into());
        (e1, e2)
    }

    fn tau(&self) -> Estimate {
        let mut e = Estimate::new(
            "tau",
            "tau",
            "f4(z) ~ z^-tau for small z: N ~ m^-tau for m << m*",
            Kind::Exponent,
            "-slope of N(m,t) vs m (binned sizes) in the small-m region small_m_min_size <= m < min(m*(t)/small_m_margin, m_x(t)) at the latest time where it holds enough sizes, fit window anchored at the two smallest sizes; combined over cases",
        );
        let mut skipped = Vec::new();
        for (case, _) in self.data.step_cases() {
            let prior = self.prior("tau", Some(&case.name), None);
            if self.plan.is_some() && prior.is_none() {
                continue;
            }
            let times: Vec<f64> = match prior.and_then(|p| p.get("t")) {
                Some(t) => vec![t],
                None => n_times(case).into_iter().rev().collect(),
            };
            let mut found = false;
            for t in times {
                let region = match prior.and_then(|p| p.range.as_ref()) {
                    Some(r) => Some((r.lo, r.hi)),
                    None => small_region(case, t, self.cfg),
                };
                let Some((lo, hi)) = region else { continue };
                let pts = within(&self.pts(&n_curve(case, t)), lo, hi);
                if pts.len() < self.cfg.window.min_points {
                    continue;
                }
                found = true;
                match self.power_fit(
                    "tau",
                    Some(&case.name),
                    None,
                    pts,
                    (lo, hi),
                    Anchor::Start(2),
                    "m",
                    -1.0,
                ) {
                    Ok(mut p) => {
                        p.other.push(("t".into(), t));
                        p.other.push(("m*".into(), hi * self.cfg.small_m_margin));
                        e.parts.push(p);
                    }
                    Err(w) => skipped.push(format!("{w} at t={t}")),
                }
                break;
            }
            if !found {
                skipped.push(format!(
                    "{}: no time with >= {} sizes in the small-m region (m* unresolved or fragmentation regime not reached)",
                    case.name, self.cfg.window.min_points
                ));
            }
        }
        self.finish(e, skipped)
    }

    fn small_m_delta(&self, x2: Option<&Estimate>) -> (Estimate, Estimate) {
        let mut e1 = Estimate::new(
            "beta",
            "beta",
            "N(m,delta) = delta^-beta f5(m / delta^(2/x2)), small m, fixed t",
            Kind::Exponent,
            "1-D collapse over deltas at fixed t of ln(N delta^beta) vs ln(m delta^-b') with b' = 2/x2 from the sigma estimates (the paper's procedure), beta in [-2, 3], binned sizes in the small-m region of each delta at the fixed time (the common time at which most deltas have one)",
        );
        let mut e2 = Estimate::new(
            "delta_size_exponent",
            "2/x2 (free delta collapse, secondary)",
            "size scale of the delta collapse, m / delta^b'",
            Kind::Exponent,
            "2-D collapse over deltas at fixed t of ln(N delta^beta) vs ln(m delta^-b'), beta in [-2, 3], b' in [0.05, 3], same region as beta (the free beta is param0 of the part)",
        );
        let cases = self.data.step_cases();
        if cases.len() < 2 {
            let why = format!(
                "{} step-law case(s); the delta collapse needs at least two deltas",
                cases.len()
            );
            e1.insufficient(&why);
            e2.insufficient(&why);
            return (e1, e2);
        }
        let t = match self
            .prior("delta_size_exponent", None, None)
            .or_else(|| self.prior("beta", None, None))
            .and_then(|p| p.get("t"))
        {
            Some(t) => Some(t),
            None => fixed_time(self.data, self.cfg),
        };
        let Some(t) = t else {
            e1.insufficient("no time observed by every step case");
            e2.insufficient("no time observed by every step case");
            return (e1, e2);
        };
        let mut skipped = Vec::new();
        let cands = |skipped: &mut Vec<String>| -> Vec<Candidate> {
            cases
                .iter()
                .filter_map(|(case, delta)| {
                    match self.region(small_region(case, t, self.cfg), (0.0, f64::INFINITY)) {
                        Some((lo, hi)) => Some(Candidate {
                            param: *delta,
                            label: format!("delta={delta}"),
                            points: self.pts(&n_curve(case, t)),
                            lo,
                            hi,
                        }),
                        None => {
                            skipped.push(format!(
                                "{}: m*(t={t}) unresolved or below the smallest size",
                                case.name
                            ));
                            None
                        }
                    }
                })
                .collect()
        };
        let mut skip2 = Vec::new();
        let p2 = self.prior("delta_size_exponent", None, None);
        if !(self.plan.is_some() && p2.is_none()) {
            match self.collapse(
                p2,
                cands(&mut skip2),
                &[
                    ParamRange::new("beta", -2.0, 3.0),
                    ParamRange::new("b'", 0.05, 3.0),
                ],
                &|th| (-th[1], th[0]),
                "m",
            ) {
                Ok(c) => {
                    let (v, se) = (c.result.params[1], c.result.se[1]);
                    let mut p = self.part_of(&c, 1, None, None, v, se);
                    p.other.push(("t".into(), t));
                    e2.parts.push(p);
                }
                Err(w) => skip2.push(format!("t={t}: {w}")),
            }
        }
        let mut e2 = self.finish(e2, skip2);
        e2.note(WEAK_2D.into());
        let Some(bf) = x2.and_then(|e| e.value).map(|x| 2.0 / x) else {
            e1.insufficient("needs x2 from the sigma estimates");
            return (e1, e2);
        };
        let p1 = self.prior("beta", None, None);
        if !(self.plan.is_some() && p1.is_none()) {
            match self.collapse(
                p1,
                cands(&mut skipped),
                &[ParamRange::new("beta", -2.0, 3.0)],
                &|th| (-bf, th[0]),
                "m",
            ) {
                Ok(c) => {
                    let (v, se) = (c.result.params[0], c.result.se[0]);
                    let mut p = self.part_of(&c, 0, None, None, v, se);
                    p.other.push(("t".into(), t));
                    p.other.push(("b'".into(), bf));
                    e1.parts.push(p);
                }
                Err(w) => skipped.push(format!("t={t}: {w}")),
            }
        }
        let mut e1 = self.finish(e1, skipped);
        if let Some(x2) = x2 {
            inherit(&mut e1, &[x2]);
            e1.inputs = vec![x2.id.clone()];
        }
        (e1, e2)
    }

    fn large_m(&self) -> (Estimate, Estimate) {
        let method = "2-D collapse over times of ln(N t^a) vs ln(m t^-b), a in [0, 4], b in [0.05, 2], binned sizes m >= max(min_collapse_size, large_m_margin m*(t)) that are still compact (sigma < <u_c^2>), times t >= t_c; per step case, combined";
        let mut e1 = Estimate::new(
            "large_m_amplitude",
            "a (large-m collapse, 4/3)",
            "N(m,t) = t^-a f3(m / t^b), large m",
            Kind::Exponent,
            method,
        );
        let mut e2 = Estimate::new(
            "large_m_exponent",
            "b (large-m collapse, 2/3)",
            "size scale of the large-m collapse, m / t^b",
            Kind::Exponent,
            method,
        );
        let mut skipped = Vec::new();
        for (case, _) in self.data.step_cases() {
            if case.cluster_number_binned.is_none() && case.cluster_number.is_none() {
                skipped.push(format!("{}: no cluster_number tables", case.name));
                continue;
            }
            let prior = self.prior("large_m_amplitude", Some(&case.name), None);
            if self.plan.is_some() && prior.is_none() {
                continue;
            }
            match self.collapse(
                prior,
                self.n_candidates(case, false),
                &[
                    ParamRange::new("a", 0.0, 4.0),
                    ParamRange::new("b", 0.05, 2.0),
                ],
                &|th| (-th[1], th[0]),
                "m",
            ) {
                Ok(c) => {
                    let r = &c.result;
                    e1.parts.push(self.part_of(
                        &c,
                        0,
                        Some(&case.name),
                        None,
                        r.params[0],
                        r.se[0],
                    ));
                    e2.parts.push(self.part_of(
                        &c,
                        1,
                        Some(&case.name),
                        None,
                        r.params[1],
                        r.se[1],
                    ));
                }
                Err(w) => skipped.push(format!("{}: {w}", case.name)),
            }
        }
        (self.finish(e1, skipped.clone()), self.finish(e2, skipped))
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    /// Regression (medium, partial: tau = 1.13 over m in [2, 669] at t = 16384): where
    /// sigma < delta^2 at every size, m* put the sticky part of N(m) into the small-m
    /// region. The excess over the sticky-gas distribution now ends it.
    #[test]
    fn small_m_region_ends_where_the_fragmentation_excess_does() {
        use crate::data::{Law, SizeRow};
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
                }
            })
            .collect();
        let mut case = CaseData::empty(
            "delta_0.001",
            Law::Step {
                r0: Some(0.1),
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

    #[test]
    fn thinning_keeps_the_base_time_of_a_pair() {
        let pts: Vec<LogPoint> = [1.0, 2.0, 4.0, 5.0, 8.0, 9.0, 16.0, 17.0, 32.0, 33.0]
            .iter()
            .map(|&t| LogPoint::new(t, 1.0, 0.1))
            .collect();
        let x: Vec<f64> = thin(pts, 1.1).iter().map(LogPoint::x).collect();
        let want = [1.0, 2.0, 4.0, 5.0, 8.0, 9.0, 16.0, 32.0];
        assert_eq!(x.len(), want.len(), "{x:?}");
        for (a, b) in x.iter().zip(want) {
            assert!((a - b).abs() < 1e-9);
        }
    }

    #[test]
    fn a_short_window_is_unreliable() {
        let cfg = AnalysisConfig::default();
        let data = StudyData {
            cases: Vec::new(),
            dt: None,
        };
        let ctx = Ctx {
            data: &data,
            cfg: &cfg,
            plan: None,
        };
        // a clean power law over 0.9 decades: a value, but not a result
        let pts: Vec<LogPoint> = [16.0f64, 32.0, 64.0, 128.0]
            .iter()
            .map(|&t| LogPoint::new(t, t.powi(-3), 0.01 * t.powi(-3)))
            .collect();
        let p = ctx
            .power_fit("x", None, None, pts, (1.0, 1e9), Anchor::Any, "t", -1.0)
            .unwrap();
        assert!((p.value - 3.0).abs() < 1e-9);
        assert_eq!(p.status, Status::Unreliable);
        assert!(p.reason.unwrap().contains("decades"));
    }
}

//! The exponents of SPEC §4, estimated from typed series.
//!
//! [`estimate_all`] takes a [`StudyData`] (never files), so it can be re-run on
//! jackknife replicas ([`crate::jackknife`]). Every estimate is an [`Estimate`] with an
//! id (table below), a value or a reason why there is none, a fit-based standard
//! error, the fit ranges or data regions used ([`Part`]), and the paper's value for
//! comparison only.
//!
//! | id | estimator |
//! | --- | --- |
//! | `x1` | 1-D collapse of `sigma delta^-2` vs `t delta^{a}` over the step cases at each reference size; `x1 = 2/a` |
//! | `x1_slope` | `-`slope of `sigma(m,t)` vs `t` at the reference sizes, before `sigma` first falls below `delta^2` |
//! | `x2_over_x1` | 1-D collapse of `sigma` vs `t m^{-c}` over sizes, per step case |
//! | `x2` | `c * x1` |
//! | `uc2_slope` | slope of `<u_c^2>(m,t)` vs `t` at the reference sizes |
//! | `sigma_max_slope` | slope of `sigma_max` vs `t` before it first falls below `delta^2` |
//! | `m_max_slope` | slope of `M_max` vs `t` |
//! | `energy_slope` | slope of `E` vs `t` (the widest stable regime: `t^{-2/3}`) |
//! | `eta` | 1-D collapse of `W_f m^{-eta}` vs `t m^{-c}` with `c = x2_over_x1` |
//! | `alpha` | 1-D collapse of `N t^{alpha}` vs `m t^{-b}` for `m < m*(t)` with `b = x1/x2` from the sigma collapses (the paper's procedure) |
//! | `small_m_exponent` | the same collapse in 2-D, `(alpha, b)` free: `b` estimates `x1/x2` (nearly degenerate when the region is a pure power law) |
//! | `tau` | `-`slope of `N(m,t)` vs `m` for `m < m*(t)` at the latest usable time, window anchored at the smallest sizes |
//! | `beta` | 1-D collapse of `N delta^{beta}` vs `m delta^{-b'}` at fixed `t`, `m < m*`, with `b' = 2/x2` from the sigma collapses |
//! | `delta_size_exponent` | the same collapse in 2-D, `(beta, b')` free: `b'` estimates `2/x2` |
//! | `large_m_amplitude`, `large_m_exponent` | 2-D collapse of `N t^{a}` vs `m t^{-b}` for `m > 2 m*(t)` (sticky law: `4/3`, `2/3`) |
//! | `t1[<case>]` | time at which `sigma(m_ref, t)` first falls below `delta^2` (log-log interpolation) |
//! | `t1_delta_exponent` | slope of `ln t1` vs `ln delta` (expected `-2/x1`) |
//! | `check_*` | consistency relations as differences that should vanish |
//!
//! The crossover size `m*(t, delta)` is where `<sigma>(m,t)` (binned when available)
//! first rises above `delta^2` (clusters smaller than it have intra-cluster relative
//! velocities below `delta`, so their collisions are elastic and they fragment; the
//! paper's `m* ~ delta^{2/x2} t^{x1/x2}` is exactly the solution of
//! `m^{x2} t^{-x1} ~ delta^2`).
//!
//! Values combined over several cases or sizes are inverse-variance weighted means
//! ([`crate::fit::combine`]).

use serde::Serialize;

use crate::collapse::{self, CollapseCurve, ParamRange};
use crate::data::{CaseData, Curve, Sample, SizeTable, StudyData, same};
use crate::fit::{self, Anchor, LogPoint, WindowRule};
use crate::paper::{PaperValue, paper_value};

/// Knobs of the estimators, all with documented defaults; the report prints them.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AnalysisConfig {
    /// Sizes at which the paper's Figs. 1, 3 and 5 are drawn (exact `m`; the
    /// logarithmic bin containing `m` is used when the exact size is too rare).
    pub reference_sizes: Vec<f64>,
    /// Fewest samples (clusters or realizations) behind a mean for it to be used.
    pub min_count: f64,
    /// Fit-range rule.
    pub window: WindowRule,
    /// Fewest distinct points in the overlap of a collapse.
    pub min_overlap: usize,
    /// Fewest points of one curve in a collapse.
    pub min_curve_points: usize,
    /// At most this many sizes in a collapse over sizes.
    pub max_sizes: usize,
    /// Consecutive sizes in a collapse over sizes differ by at least this factor.
    pub size_ratio: f64,
    /// The `delta` of the paper's fixed-`delta` figures (2b, 7a, 8, 9a); the nearest
    /// available case is drawn. Estimates use every case.
    pub reference_delta: f64,
    /// The `delta` of the paper's Fig. 6.
    pub fragmentation_delta: f64,
    /// The paper's fixed time (Figs. 7b, 9b); the largest time common to all step
    /// cases is used when it was not observed.
    pub fixed_time: f64,
    /// The large-m collapse uses sizes `m > large_m_margin * m*(t)` (clear of the
    /// crossover, where fragmentation still enhances `N`).
    pub large_m_margin: f64,
    /// A two-parameter collapse whose Hessian correlation exceeds this in magnitude is
    /// flagged as nearly degenerate.
    pub max_correlation: f64,
}

impl Default for AnalysisConfig {
    fn default() -> Self {
        AnalysisConfig {
            reference_sizes: vec![19.0, 76.0],
            min_count: 10.0,
            window: WindowRule::default(),
            min_overlap: 6,
            min_curve_points: 3,
            max_sizes: 8,
            size_ratio: 1.4,
            reference_delta: 0.004,
            fragmentation_delta: 0.008,
            fixed_time: 16384.0,
            large_m_margin: 2.0,
            max_correlation: 0.98,
        }
    }
}

/// Whether an estimate has a value.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// A value with an uncertainty.
    Ok,
    /// A value, with a warning in `reason` (e.g. a collapse minimum at the edge of
    /// the search box, or no uncertainty).
    Flagged,
    /// No value: the data are too thin; `reason` says why.
    InsufficientData,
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
    /// The fit range (power-law fits) or data region (collapses).
    pub range: Option<Range>,
    /// `chi2/dof` of a fit, or the measure `S` of a collapse.
    pub quality: Option<f64>,
    /// Sizes or times that make up a collapse family.
    pub family: Vec<f64>,
    /// Crossover sizes `(t, m*)` that bounded a collapse region.
    pub cuts: Vec<(f64, f64)>,
    /// Other parameters of the same fit or collapse, by name.
    pub other: Vec<(String, f64)>,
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
            family: Vec::new(),
            cuts: Vec::new(),
            other: Vec::new(),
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
    /// Ok, flagged or insufficient data.
    pub status: Status,
    /// Why it is flagged or missing.
    pub reason: Option<String>,
    /// The paper's value (comparison only).
    pub paper: Option<PaperValue>,
    /// For checks: the two sides of the relation.
    pub relation: Option<String>,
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
            reason: None,
            paper: paper_value(id),
            relation: None,
        }
    }

    fn set(&mut self, value: f64, se: f64) {
        if value.is_finite() {
            self.value = Some(value);
            self.fit_se = se.is_finite().then_some(se);
            self.status = Status::Ok;
            if !se.is_finite() {
                self.flag("no fit-based uncertainty (single component without an error)");
            }
        } else {
            self.insufficient("the estimate is not a finite number");
        }
    }

    fn flag(&mut self, why: &str) {
        if self.value.is_some() {
            self.status = Status::Flagged;
        }
        self.reason = Some(match self.reason.take() {
            Some(r) => format!("{r}; {why}"),
            None => why.to_string(),
        });
    }

    fn insufficient(&mut self, why: &str) {
        self.value = None;
        self.fit_se = None;
        self.status = Status::InsufficientData;
        self.reason = Some(why.to_string());
    }

    /// The fit ranges of the parts, as one line of text.
    #[must_use]
    pub fn range_text(&self) -> String {
        let v: Vec<String> = self
            .parts
            .iter()
            .filter_map(|p| {
                let r = p.range.as_ref()?;
                let mut who = Vec::new();
                if let Some(c) = &p.case {
                    who.push(c.clone());
                }
                if let Some(m) = p.size {
                    who.push(format!("m={m}"));
                }
                Some(format!(
                    "{} in [{}, {}] ({} pts{})",
                    r.variable,
                    short(r.lo),
                    short(r.hi),
                    r.points,
                    if who.is_empty() {
                        String::new()
                    } else {
                        format!(", {}", who.join(" "))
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
}

/// Estimates everything with the default configuration.
#[must_use]
pub fn estimate_all(data: &StudyData) -> Estimates {
    estimate_with(data, &AnalysisConfig::default(), None)
}

/// Estimates everything. With a `plan` (the estimates of the full data), every
/// power-law fit reuses the plan's fit range and every collapse the plan's family and
/// region, so that jackknife replicas differ from the full estimate only through the
/// data, not through a different automatic choice.
#[must_use]
pub fn estimate_with(
    data: &StudyData,
    cfg: &AnalysisConfig,
    plan: Option<&Estimates>,
) -> Estimates {
    let ctx = Ctx { data, cfg, plan };
    let mut items = Vec::new();
    let x1 = ctx.x1_collapse();
    let x1_slope = ctx.x1_slope();
    let c = ctx.x2_over_x1();
    let x2 = derived(
        "x2",
        "x2",
        "sigma ~ m^x2 t^-x1 at early times",
        &[&c, &x1],
        |v| v[0] * v[1],
        "x2 = (x2/x1) * x1, from the two sigma collapses",
    );
    items.extend([x1, x1_slope, c, x2]);
    items.push(ctx.uc2_slope());
    items.push(ctx.sigma_max_slope());
    items.push(ctx.m_max_slope());
    items.push(ctx.energy_slope());
    let (t1s, t1_exp) = ctx.t1();
    let c_val = find(&items, "x2_over_x1").and_then(|e| e.value);
    items.push(ctx.eta(c_val));
    let x1v = find(&items, "x1").and_then(|e| e.value);
    let x2v = find(&items, "x2").and_then(|e| e.value);
    let (alpha, b) = ctx.small_m_time(x1v.zip(x2v).map(|(a, b)| a / b));
    items.push(alpha);
    items.push(b);
    items.push(ctx.tau());
    let (beta, bp) = ctx.small_m_delta(x2v.map(|x| 2.0 / x));
    items.push(beta);
    items.push(bp);
    let (a3, b3) = ctx.large_m();
    items.push(a3);
    items.push(b3);
    items.push(t1_exp);
    items.extend(t1s);
    let checks = checks(&items);
    items.extend(checks);
    Estimates {
        items,
        config: cfg.clone(),
    }
}

fn find<'a>(items: &'a [Estimate], id: &str) -> Option<&'a Estimate> {
    items.iter().find(|e| e.id == id)
}

/// A quantity computed from other estimates, with the fit-based error propagated by
/// numerical derivatives assuming independent inputs.
fn derived(
    id: &str,
    symbol: &str,
    desc: &str,
    inputs: &[&Estimate],
    f: impl Fn(&[f64]) -> f64,
    method: &str,
) -> Estimate {
    let mut e = Estimate::new(id, symbol, desc, Kind::Exponent, method);
    let missing: Vec<&str> = inputs
        .iter()
        .filter(|i| i.value.is_none())
        .map(|i| i.id.as_str())
        .collect();
    if !missing.is_empty() {
        e.insufficient(&format!("needs {}", missing.join(", ")));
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
    e
}

fn checks(items: &[Estimate]) -> Vec<Estimate> {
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
        &["alpha", "x1", "x2"],
        &|v| v[0] - (1.0 + v[1] / (2.0 * v[2])),
    );
    check("check_beta", "beta - 1/x2 = 0", &["beta", "x2"], &|v| {
        v[0] - 1.0 / v[1]
    });
    check(
        "check_sigma_max",
        "sigma_max slope - (2 x2/3 - x1) = 0",
        &["sigma_max_slope", "x1", "x2"],
        &|v| v[0] - (2.0 * v[2] / 3.0 - v[1]),
    );
    check(
        "check_small_m_exponent",
        "b (small-m collapse) - x1/x2 = 0",
        &["small_m_exponent", "x1", "x2"],
        &|v| v[0] - v[1] / v[2],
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
        &["t1_delta_exponent", "x1"],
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

// ---------------------------------------------------------------- context

/// Standing warning on the free size exponents of the small-m collapses.
const WEAK_2D: &str = "secondary estimate: where N(m) is close to a pure power law in the region, the free 2-D collapse is constrained only along alpha - tau b = const, so b can be biased far beyond its fit error by small corrections to scaling (the paper: 'possible to obtain data collapse for a range of x2'); alpha and beta use b from the sigma collapses";

/// A series for a slope fit: case, size, points, label.
type SlopeSeries = (Option<String>, Option<f64>, Vec<LogPoint>, String);

/// A collapse family: case, curves, crossover cuts, and the curve parameters.
type Family = (
    Option<String>,
    Vec<CollapseCurve>,
    Vec<(f64, f64)>,
    Vec<f64>,
);

struct Ctx<'a> {
    data: &'a StudyData,
    cfg: &'a AnalysisConfig,
    plan: Option<&'a Estimates>,
}

/// Which per-size quantity.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Qty {
    Sigma,
    Uc2,
    Frag,
}

/// The time series of a per-size quantity at size `m` for one case: the exact size if
/// it has at least `need` usable points, else the logarithmic bin containing `m`.
/// Returns the curve and a label saying which was used.
pub(crate) fn size_series(
    case: &CaseData,
    q: Qty,
    m: f64,
    min_count: f64,
    need: usize,
) -> Option<(Curve, String)> {
    let (exact, binned) = match q {
        Qty::Sigma => (case.sigma.as_ref(), case.sigma_binned.as_ref()),
        Qty::Uc2 => (case.uc2.as_ref(), case.uc2_binned.as_ref()),
        Qty::Frag => (
            case.fragmentation.as_ref(),
            case.fragmentation_binned.as_ref(),
        ),
    };
    let derived_frag;
    let exact = match (exact, q) {
        (None, Qty::Frag) => {
            derived_frag = case.transitions.as_ref().map(|t| t.fragmentation());
            derived_frag.as_ref()
        }
        (e, _) => e,
    };
    let usable = |c: &Curve| c.iter().filter(|s| s.usable(min_count)).count();
    if let Some(t) = exact {
        let c = t.at_size(m);
        if usable(&c) >= need {
            return Some((c, format!("m={m}")));
        }
    }
    if let Some(b) = binned {
        let c = b.containing(m);
        if usable(&c) >= need {
            let (lo, hi) = b
                .rows
                .iter()
                .find(|r| r.m_lo <= m && m <= r.m_hi)
                .map_or((m, m), |r| (r.m_lo, r.m_hi));
            return Some((c, format!("bin m={lo}..{hi}")));
        }
    }
    None
}

/// First time at which a decaying curve falls below `level` (log-log interpolation
/// between the bracketing points), with its standard error in `ln t`.
/// `Err` says why there is no crossing.
pub(crate) fn crossing_time(points: &[LogPoint], level: f64) -> Result<(f64, f64), String> {
    let l = level.ln();
    let Some(first) = points.first() else {
        return Err("no usable points".into());
    };
    if first.ly < l {
        return Err(format!(
            "already below delta^2 at the first usable time t={}",
            short(first.x())
        ));
    }
    for w in points.windows(2) {
        if w[0].ly >= l && w[1].ly < l {
            let f = (l - w[0].ly) / (w[1].ly - w[0].ly);
            let lt = w[0].lx + f * (w[1].lx - w[0].lx);
            let slope = (w[1].ly - w[0].ly) / (w[1].lx - w[0].lx);
            let sd_y = ((1.0 - f).powi(2) * w[0].sd.powi(2) + f * f * w[1].sd.powi(2)).sqrt();
            return Ok((lt.exp(), (sd_y / slope.abs())));
        }
    }
    Err(format!(
        "stays above delta^2 up to the last usable time t={}",
        short(points[points.len() - 1].x())
    ))
}

/// The crossover size `m*(t)` of a case at time `t` (module docs): the size at which
/// `<sigma>(m,t)` first rises above `delta^2`. `0` when even the smallest usable size
/// is above (no fragmenting sizes), `+inf` when every usable size is below, `None`
/// without sigma data at `t`.
pub(crate) fn crossover_size(case: &CaseData, t: f64, min_count: f64) -> Option<f64> {
    let delta = case.delta()?;
    let curve: Curve = match (&case.sigma_binned, &case.sigma) {
        (Some(b), _) if !b.at_time(t).is_empty() => b.at_time(t),
        (_, Some(s)) => s.at_time(t),
        _ => return None,
    };
    let mut pts = fit::log_points(&curve, min_count);
    if pts.is_empty() {
        return None;
    }
    pts.sort_by(|a, b| a.lx.total_cmp(&b.lx));
    let l = (delta * delta).ln();
    if pts[0].ly >= l {
        return Some(0.0);
    }
    for w in pts.windows(2) {
        if w[0].ly < l && w[1].ly >= l {
            let f = (l - w[0].ly) / (w[1].ly - w[0].ly);
            return Some((w[0].lx + f * (w[1].lx - w[0].lx)).exp());
        }
    }
    Some(f64::INFINITY)
}

/// Sizes for a collapse over sizes: sizes with at least `need` usable points, thinned
/// to be at least `ratio` apart, at most `max` of them (spread evenly in `ln m`).
fn pick_sizes(table: &SizeTable, min_count: f64, need: usize, ratio: f64, max: usize) -> Vec<f64> {
    let mut ok: Vec<f64> = table
        .sizes()
        .into_iter()
        .filter(|&m| m >= 2.0)
        .filter(|&m| {
            table
                .at_size(m)
                .iter()
                .filter(|s| s.usable(min_count))
                .count()
                >= need
        })
        .collect();
    ok.sort_by(f64::total_cmp);
    let mut thin: Vec<f64> = Vec::new();
    for m in ok {
        if thin.last().is_none_or(|&l| m >= l * ratio) {
            thin.push(m);
        }
    }
    if thin.len() > max && max >= 2 {
        let n = thin.len();
        let picked: Vec<f64> = (0..max).map(|i| thin[(i * (n - 1)) / (max - 1)]).collect();
        let mut p = picked;
        p.dedup_by(|a, b| same(*a, *b));
        p
    } else {
        thin
    }
}

impl Ctx<'_> {
    fn prior(&self, id: &str) -> Option<&Estimate> {
        self.plan.and_then(|p| p.get(id))
    }

    fn prior_part(&self, id: &str, case: Option<&str>, size: Option<f64>) -> Option<&Part> {
        self.prior(id)?.parts.iter().find(|p| {
            p.case.as_deref() == case
                && match (p.size, size) {
                    (Some(a), Some(b)) => same(a, b),
                    (None, None) => true,
                    _ => false,
                }
        })
    }

    /// Power-law slope estimate over several series, combined by weighted mean.
    /// `sign` turns the slope into the exponent (`-1` for `x1 = -slope`).
    #[allow(clippy::too_many_arguments)]
    fn slope_estimate(
        &self,
        mut e: Estimate,
        series: Vec<SlopeSeries>,
        anchor: Anchor,
        sign: f64,
        variable: &str,
        no_series: &str,
    ) -> Estimate {
        if series.is_empty() {
            e.insufficient(no_series);
            return e;
        }
        let mut reasons = Vec::new();
        let mut warnings: Vec<String> = Vec::new();
        let mut vals = Vec::new();
        for (case, size, pts, label) in series {
            let who = format!(
                "{}{}",
                case.as_deref().unwrap_or(""),
                if label.is_empty() {
                    String::new()
                } else {
                    format!(" {label}")
                }
            );
            let prior = self.prior_part(&e.id, case.as_deref(), size);
            let fitted = match (self.plan, prior) {
                (Some(_), Some(p)) => p.range.as_ref().and_then(|r| {
                    fit::fit_in_range(&pts, r.lo, r.hi).map(|f| (f, r.lo, r.hi, r.points))
                }),
                (Some(_), None) => None,
                (None, _) => {
                    if pts.len() < self.cfg.window.min_points {
                        reasons.push(format!(
                            "{who}: {} usable points (need {}, each with >= {} samples)",
                            pts.len(),
                            self.cfg.window.min_points,
                            self.cfg.min_count
                        ));
                        None
                    } else {
                        let w = fit::select_window(&pts, &self.cfg.window, anchor);
                        match &w {
                            None => {
                                reasons.push(format!("{who}: no window with stable local slopes"))
                            }
                            Some(w) if !w.chi2_ok => warnings.push(format!(
                                "{who}: no window with acceptable chi2/dof, local-slope rule only"
                            )),
                            Some(_) => {}
                        }
                        w.map(|w| (w.fit, w.x_lo, w.x_hi, w.hi - w.lo + 1))
                    }
                }
            };
            if let Some((f, lo, hi, n)) = fitted {
                let mut p = Part::new(case.as_deref(), size, sign * f.slope, f.slope_se);
                p.range = Some(Range {
                    variable: variable.to_string(),
                    lo,
                    hi,
                    points: n,
                });
                p.quality = Some(f.chi2_dof());
                p.other.push(("amplitude_ln".into(), f.intercept));
                vals.push((p.value, p.se));
                e.parts.push(p);
            }
        }
        match fit::combine(&vals) {
            Some((v, se)) => {
                e.set(v, se);
                if !reasons.is_empty() {
                    e.flag(&format!("skipped: {}", reasons.join("; ")));
                    if e.fit_se.is_some() {
                        e.status = Status::Ok;
                    }
                }
                if !warnings.is_empty() {
                    e.flag(&warnings.join("; "));
                }
            }
            None => e.insufficient(&reasons.join("; ")),
        }
        e
    }

    fn x1_collapse(&self) -> Estimate {
        let mut e = Estimate::new(
            "x1",
            "x1",
            "sigma(t,delta) = delta^2 f1(t delta^(2/x1)) at fixed m",
            Kind::Exponent,
            "collapse over delta of ln(sigma/delta^2) vs ln(t delta^a), a in [0.05, 3], x1 = 2/a; per reference size, combined",
        );
        let cases = self.data.step_cases();
        if cases.len() < 2 {
            e.insufficient(&format!(
                "{} step-law case(s); the delta collapse needs at least two deltas",
                cases.len()
            ));
            return e;
        }
        let mut vals = Vec::new();
        let mut reasons = Vec::new();
        for &m in &self.cfg.reference_sizes {
            let mut curves = Vec::new();
            for (case, delta) in &cases {
                if let Some((c, _)) = size_series(
                    case,
                    Qty::Sigma,
                    m,
                    self.cfg.min_count,
                    self.cfg.min_curve_points,
                ) {
                    let pts = fit::log_points(&c, self.cfg.min_count);
                    curves.push(CollapseCurve {
                        label: case.name.clone(),
                        p: delta.ln(),
                        points: pts,
                    });
                }
            }
            if curves.len() < 2 {
                reasons.push(format!(
                    "m={m}: {} delta(s) with >= {} usable times",
                    curves.len(),
                    self.cfg.min_curve_points
                ));
                continue;
            }
            match collapse::optimise(
                &curves,
                &[ParamRange::new("a", 0.05, 3.0)],
                &|th| (th[0], -2.0),
                self.cfg.min_overlap,
            ) {
                Ok(r) => {
                    let a = r.params[0];
                    let x1 = 2.0 / a;
                    let se = 2.0 * r.se[0] / (a * a);
                    let mut p = Part::new(None, Some(m), x1, se);
                    p.quality = Some(r.quality.s);
                    p.family = cases.iter().map(|c| c.1).collect();
                    p.other.push(("a=2/x1".into(), a));
                    let ts: Vec<f64> = curves
                        .iter()
                        .flat_map(|c| c.points.iter().map(LogPoint::x))
                        .collect();
                    p.range = Some(Range {
                        variable: "t".into(),
                        lo: ts.iter().copied().fold(f64::INFINITY, f64::min),
                        hi: ts.iter().copied().fold(0.0, f64::max),
                        points: r.quality.points,
                    });
                    if r.at_boundary[0] {
                        reasons.push(format!("m={m}: minimum at the search-box edge"));
                    }
                    vals.push((x1, se));
                    e.parts.push(p);
                }
                Err(why) => reasons.push(format!("m={m}: {why}")),
            }
        }
        self.finish(e, &vals, reasons)
    }

    fn finish(&self, mut e: Estimate, vals: &[(f64, f64)], reasons: Vec<String>) -> Estimate {
        match fit::combine(vals) {
            Some((v, se)) => {
                e.set(v, se);
                if !reasons.is_empty() {
                    let boundary = reasons
                        .iter()
                        .any(|r| r.contains("edge") || r.contains("degenerate"));
                    e.flag(&reasons.join("; "));
                    if !boundary && e.fit_se.is_some() {
                        e.status = Status::Ok;
                    }
                }
            }
            None => e.insufficient(&if reasons.is_empty() {
                "no data".to_string()
            } else {
                reasons.join("; ")
            }),
        }
        e
    }

    fn x1_slope(&self) -> Estimate {
        let e = Estimate::new(
            "x1_slope",
            "x1 (slope)",
            "sigma ~ t^-x1 before sigma reaches delta^2",
            Kind::Exponent,
            "power-law fit of sigma(m,t) vs t at the reference sizes, restricted to t before sigma first falls below delta^2, fit-range rule; combined over cases and sizes",
        );
        let mut series = Vec::new();
        for (case, delta) in self.data.step_cases() {
            for &m in &self.cfg.reference_sizes {
                if let Some((c, label)) = size_series(case, Qty::Sigma, m, self.cfg.min_count, 2) {
                    let pts = fit::log_points(&c, self.cfg.min_count);
                    let pts = before_crossing(pts, delta * delta);
                    series.push((Some(case.name.clone()), Some(m), pts, label));
                }
            }
        }
        self.slope_estimate(
            e,
            series,
            Anchor::Any,
            -1.0,
            "t",
            "no sigma data at the reference sizes",
        )
    }

    fn x2_over_x1(&self) -> Estimate {
        let mut e = Estimate::new(
            "x2_over_x1",
            "x2/x1",
            "sigma(t,m) = f2(t / m^(x2/x1)) at fixed delta",
            Kind::Exponent,
            "collapse over sizes of ln sigma vs ln(t m^-c), c in [0, 3], per step case; combined",
        );
        let mut vals = Vec::new();
        let mut reasons = Vec::new();
        let cases = self.data.step_cases();
        if cases.is_empty() {
            e.insufficient("no step-law case");
            return e;
        }
        for (case, _) in cases {
            let Some(sigma) = &case.sigma else {
                reasons.push(format!("{}: no sigma.csv", case.name));
                continue;
            };
            let sizes = match self.prior_part(&e.id, Some(&case.name), None) {
                Some(p) => p.family.clone(),
                None if self.plan.is_some() => continue,
                None => pick_sizes(
                    sigma,
                    self.cfg.min_count,
                    self.cfg.min_curve_points,
                    self.cfg.size_ratio,
                    self.cfg.max_sizes,
                ),
            };
            let curves: Vec<CollapseCurve> = sizes
                .iter()
                .map(|&m| CollapseCurve {
                    label: format!("m={m}"),
                    p: m.ln(),
                    points: fit::log_points(&sigma.at_size(m), self.cfg.min_count),
                })
                .collect();
            if curves.len() < 2 {
                reasons.push(format!(
                    "{}: {} size(s) with >= {} usable times",
                    case.name,
                    curves.len(),
                    self.cfg.min_curve_points
                ));
                continue;
            }
            match collapse::optimise(
                &curves,
                &[ParamRange::new("c", 0.0, 3.0)],
                &|th| (-th[0], 0.0),
                self.cfg.min_overlap,
            ) {
                Ok(r) => {
                    let mut p = Part::new(Some(&case.name), None, r.params[0], r.se[0]);
                    p.quality = Some(r.quality.s);
                    p.family = sizes.clone();
                    p.range = Some(Range {
                        variable: "m".into(),
                        lo: sizes.first().copied().unwrap_or(f64::NAN),
                        hi: sizes.last().copied().unwrap_or(f64::NAN),
                        points: r.quality.points,
                    });
                    if r.at_boundary[0] {
                        reasons.push(format!("{}: minimum at the search-box edge", case.name));
                    }
                    vals.push((r.params[0], r.se[0]));
                    e.parts.push(p);
                }
                Err(why) => reasons.push(format!("{}: {why}", case.name)),
            }
        }
        self.finish(e, &vals, reasons)
    }

    fn uc2_slope(&self) -> Estimate {
        let e = Estimate::new(
            "uc2_slope",
            "d ln<u_c^2>/d ln t",
            "<u_c^2> ~ t^(-2/3), no delta dependence",
            Kind::Exponent,
            "power-law fit of <u_c^2>(m,t) vs t at the reference sizes, fit-range rule; combined over cases and sizes",
        );
        let mut series = Vec::new();
        for (case, _) in self.data.step_cases() {
            for &m in &self.cfg.reference_sizes {
                if let Some((c, label)) = size_series(case, Qty::Uc2, m, self.cfg.min_count, 2) {
                    series.push((
                        Some(case.name.clone()),
                        Some(m),
                        fit::log_points(&c, self.cfg.min_count),
                        label,
                    ));
                }
            }
        }
        self.slope_estimate(
            e,
            series,
            Anchor::Any,
            1.0,
            "t",
            "no <u_c^2> data at the reference sizes",
        )
    }

    fn sigma_max_slope(&self) -> Estimate {
        let e = Estimate::new(
            "sigma_max_slope",
            "d ln sigma_max/d ln t",
            "sigma_max ~ t^(2 x2/3 - x1)",
            Kind::Exponent,
            "power-law fit of sigma_max vs t before it first falls below delta^2 (the delta-independent regime), fit-range rule; combined over cases",
        );
        let series = self
            .data
            .step_cases()
            .into_iter()
            .filter_map(|(case, delta)| {
                let s = case.largest_sigma.as_ref()?;
                let pts = fit::log_points(&s.samples, self.cfg.min_count);
                Some((
                    Some(case.name.clone()),
                    None,
                    before_crossing(pts, delta * delta),
                    String::new(),
                ))
            })
            .collect();
        self.slope_estimate(e, series, Anchor::Any, 1.0, "t", "no largest_sigma.csv")
    }

    fn m_max_slope(&self) -> Estimate {
        let e = Estimate::new(
            "m_max_slope",
            "d ln M_max/d ln t",
            "M_max ~ t^(2/3)",
            Kind::Exponent,
            "power-law fit of M_max vs t, fit-range rule; combined over cases",
        );
        let series = self
            .data
            .step_cases()
            .into_iter()
            .filter_map(|(case, _)| {
                let s = case.largest_size.as_ref()?;
                Some((
                    Some(case.name.clone()),
                    None,
                    fit::log_points(&s.samples, self.cfg.min_count),
                    String::new(),
                ))
            })
            .collect();
        self.slope_estimate(e, series, Anchor::Any, 1.0, "t", "no largest_size.csv")
    }

    fn energy_slope(&self) -> Estimate {
        let e = Estimate::new(
            "energy_slope",
            "d ln E/d ln t",
            "E ~ t^(-2/3) in the clustered regime",
            Kind::Exponent,
            "power-law fit of E vs t, fit-range rule (the widest stable regime); combined over cases",
        );
        let series = self
            .data
            .step_cases()
            .into_iter()
            .filter_map(|(case, _)| {
                let s = case.energy.as_ref()?;
                Some((
                    Some(case.name.clone()),
                    None,
                    fit::log_points(&s.samples, self.cfg.min_count),
                    String::new(),
                ))
            })
            .collect();
        self.slope_estimate(e, series, Anchor::Any, 1.0, "t", "no energy.csv")
    }

    fn t1(&self) -> (Vec<Estimate>, Estimate) {
        let mut out = Vec::new();
        let mut pts = Vec::new();
        let m_ref = self.cfg.reference_sizes.first().copied().unwrap_or(19.0);
        for (case, delta) in self.data.step_cases() {
            let id = format!("t1[{}]", case.name);
            let mut e = Estimate::new(
                &id,
                &format!("t1(delta={delta})"),
                "crossover time: sigma(m_ref, t) reaches delta^2",
                Kind::Crossover,
                &format!(
                    "first time sigma(m={m_ref}, t) falls below delta^2, log-log interpolation between observation times"
                ),
            );
            match size_series(case, Qty::Sigma, m_ref, self.cfg.min_count, 2) {
                None => e.insufficient(&format!("no sigma data at m={m_ref}")),
                Some((c, label)) => {
                    let lp = fit::log_points(&c, self.cfg.min_count);
                    match crossing_time(&lp, delta * delta) {
                        Ok((t1, sd_ln)) => {
                            e.set(t1, t1 * sd_ln);
                            let mut p = Part::new(Some(&case.name), Some(m_ref), t1, t1 * sd_ln);
                            p.other.push(("source".into(), f64::NAN));
                            p.range = Some(Range {
                                variable: format!("t ({label})"),
                                lo: lp.first().map_or(f64::NAN, LogPoint::x),
                                hi: lp.last().map_or(f64::NAN, LogPoint::x),
                                points: lp.len(),
                            });
                            e.parts.push(p);
                            pts.push(LogPoint {
                                lx: delta.ln(),
                                ly: t1.ln(),
                                sd: sd_ln,
                            });
                        }
                        Err(why) => e.insufficient(&format!("sigma(m={m_ref}) {why}")),
                    }
                }
            }
            out.push(e);
        }
        let mut g = Estimate::new(
            "t1_delta_exponent",
            "d ln t1/d ln delta",
            "t1 ~ delta^(-2/x1)",
            Kind::Exponent,
            "weighted least-squares fit of ln t1 vs ln delta over all deltas with a crossing",
        );
        if pts.len() < 2 {
            g.insufficient(&format!(
                "{} delta(s) with a crossing time; the fit needs at least two",
                pts.len()
            ));
        } else {
            let fit = fit::wls(&pts).or_else(|| {
                let unweighted: Vec<LogPoint> = pts
                    .iter()
                    .map(|p| LogPoint { sd: f64::NAN, ..*p })
                    .collect();
                fit::wls(&unweighted)
            });
            match fit {
                Some(f) => {
                    g.set(f.slope, f.slope_se);
                    let mut p = Part::new(None, Some(m_ref), f.slope, f.slope_se);
                    p.range = Some(Range {
                        variable: "delta".into(),
                        lo: pts.iter().map(|p| p.lx.exp()).fold(f64::INFINITY, f64::min),
                        hi: pts.iter().map(|p| p.lx.exp()).fold(0.0, f64::max),
                        points: pts.len(),
                    });
                    p.quality = Some(f.chi2_dof());
                    g.parts.push(p);
                    if pts.len() == 2 {
                        g.flag("only two deltas: the line has no degrees of freedom");
                    }
                }
                None => g.insufficient("the t1 values do not determine a line"),
            }
        }
        (out, g)
    }

    fn eta(&self, c: Option<f64>) -> Estimate {
        let mut e = Estimate::new(
            "eta",
            "eta",
            "W_f(t,m) = m^eta f_w(t / m^(x2/x1)) at fixed delta",
            Kind::Exponent,
            "collapse over sizes of ln(W_f m^-eta) vs ln(t m^-c) with c = x2/x1 from the sigma collapse, eta in [-3, 3], per step case; combined",
        );
        let Some(c) = c else {
            e.insufficient("needs x2/x1 from the sigma collapse");
            return e;
        };
        let mut vals = Vec::new();
        let mut reasons = Vec::new();
        for (case, _) in self.data.step_cases() {
            let derived;
            let table = match (&case.fragmentation, &case.transitions) {
                (Some(f), _) => f,
                (None, Some(t)) => {
                    derived = t.fragmentation();
                    &derived
                }
                _ => {
                    reasons.push(format!("{}: no fragmentation.csv", case.name));
                    continue;
                }
            };
            let sizes = match self.prior_part(&e.id, Some(&case.name), None) {
                Some(p) => p.family.clone(),
                None if self.plan.is_some() => continue,
                None => pick_sizes(
                    table,
                    self.cfg.min_count,
                    self.cfg.min_curve_points,
                    self.cfg.size_ratio,
                    self.cfg.max_sizes,
                ),
            };
            let curves: Vec<CollapseCurve> = sizes
                .iter()
                .map(|&m| CollapseCurve {
                    label: format!("m={m}"),
                    p: m.ln(),
                    points: fit::log_points(&table.at_size(m), self.cfg.min_count),
                })
                .filter(|cv| cv.points.len() >= 2)
                .collect();
            if curves.len() < 2 {
                reasons.push(format!(
                    "{}: {} size(s) with nonzero W_f at >= {} times",
                    case.name,
                    curves.len(),
                    self.cfg.min_curve_points
                ));
                continue;
            }
            match collapse::optimise(
                &curves,
                &[ParamRange::new("eta", -3.0, 3.0)],
                &|th| (-c, -th[0]),
                self.cfg.min_overlap,
            ) {
                Ok(r) => {
                    let mut p = Part::new(Some(&case.name), None, r.params[0], r.se[0]);
                    p.quality = Some(r.quality.s);
                    p.family = sizes.clone();
                    p.other.push(("c".into(), c));
                    p.range = Some(Range {
                        variable: "m".into(),
                        lo: sizes.first().copied().unwrap_or(f64::NAN),
                        hi: sizes.last().copied().unwrap_or(f64::NAN),
                        points: r.quality.points,
                    });
                    if r.at_boundary[0] {
                        reasons.push(format!("{}: minimum at the search-box edge", case.name));
                    }
                    vals.push((r.params[0], r.se[0]));
                    e.parts.push(p);
                }
                Err(why) => reasons.push(format!("{}: {why}", case.name)),
            }
        }
        self.finish(e, &vals, reasons)
    }

    /// Curves `N(m, t)` vs `m` of one case for a collapse over times, each restricted
    /// to `m < m*(t)` (`small`) or `m > m*(t)` (large, from the binned table).
    fn n_curves(
        &self,
        case: &CaseData,
        small: bool,
        prior: Option<&Part>,
    ) -> (Vec<CollapseCurve>, Vec<(f64, f64)>) {
        let mut curves = Vec::new();
        let mut cuts = Vec::new();
        let times: Vec<f64> = if small {
            case.cluster_number
                .as_ref()
                .map(SizeTable::times)
                .unwrap_or_default()
        } else {
            case.cluster_number_binned
                .as_ref()
                .map(|b| b.times())
                .or_else(|| case.cluster_number.as_ref().map(SizeTable::times))
                .unwrap_or_default()
        };
        for t in times {
            let cut = match prior {
                Some(p) => match p.cuts.iter().find(|c| same(c.0, t)) {
                    Some(c) => Some(c.1),
                    None => continue,
                },
                None => crossover_size(case, t, self.cfg.min_count),
            };
            let Some(cut) = cut else { continue };
            let curve: Curve = if small {
                case.cluster_number
                    .as_ref()
                    .map(|n| n.at_time(t))
                    .unwrap_or_default()
            } else {
                match (&case.cluster_number_binned, &case.cluster_number) {
                    (Some(b), _) => b.at_time(t),
                    (None, Some(n)) => n.at_time(t),
                    _ => Vec::new(),
                }
            };
            let sel: Vec<Sample> = curve
                .into_iter()
                .filter(|s| {
                    if small {
                        s.x < cut
                    } else {
                        s.x > cut * self.cfg.large_m_margin
                    }
                })
                .collect();
            let pts = fit::log_points(&sel, self.cfg.min_count);
            if pts.len() >= self.cfg.min_curve_points {
                curves.push(CollapseCurve {
                    label: format!("t={t}"),
                    p: t.ln(),
                    points: pts,
                });
                cuts.push((t, cut));
            }
        }
        (curves, cuts)
    }

    #[allow(clippy::too_many_arguments)]
    fn two_param_collapse(
        &self,
        mut e1: Estimate,
        mut e2: Estimate,
        families: Vec<Family>,
        ranges: [ParamRange; 2],
        transform: &dyn Fn(&[f64]) -> (f64, f64),
        mut reasons: Vec<String>,
        variable: &str,
    ) -> (Estimate, Estimate) {
        let (mut v1, mut v2) = (Vec::new(), Vec::new());
        let mut reasons2 = Vec::new();
        for (case, curves, cuts, family) in families {
            let who = case.clone().unwrap_or_else(|| "all cases".into());
            if curves.len() < 2 {
                reasons.push(format!(
                    "{who}: {} curve(s) with >= {} usable points in the region",
                    curves.len(),
                    self.cfg.min_curve_points
                ));
                continue;
            }
            match collapse::optimise(&curves, &ranges, transform, self.cfg.min_overlap) {
                Ok(r) => {
                    let xs: Vec<f64> = curves
                        .iter()
                        .flat_map(|c| c.points.iter().map(LogPoint::x))
                        .collect();
                    let range = Range {
                        variable: variable.to_string(),
                        lo: xs.iter().copied().fold(f64::INFINITY, f64::min),
                        hi: xs.iter().copied().fold(0.0, f64::max),
                        points: r.quality.points,
                    };
                    for (k, (est, vals)) in [(&mut e1, &mut v1), (&mut e2, &mut v2)]
                        .into_iter()
                        .enumerate()
                    {
                        let mut p = Part::new(case.as_deref(), None, r.params[k], r.se[k]);
                        p.quality = Some(r.quality.s);
                        p.range = Some(range.clone());
                        p.cuts = cuts.clone();
                        p.family = family.clone();
                        p.other.push((ranges[1 - k].name.clone(), r.params[1 - k]));
                        if let Some(rho) = r.correlation {
                            p.other.push(("correlation".into(), rho));
                        }
                        vals.push((r.params[k], r.se[k]));
                        est.parts.push(p);
                    }
                    if let Some(rho) = r.correlation {
                        if rho.abs() > self.cfg.max_correlation {
                            reasons2.push(format!(
                                "{who}: nearly degenerate collapse (parameter correlation {rho:.3}): the region is close to a pure power law, which collapses along a line of exponents"
                            ));
                        }
                    }
                    for (k, b) in r.at_boundary.iter().enumerate() {
                        if *b {
                            let msg = format!(
                                "{who}: minimum at the search-box edge in {}",
                                ranges[k].name
                            );
                            if k == 0 {
                                reasons.push(msg)
                            } else {
                                reasons2.push(msg)
                            }
                        }
                    }
                }
                Err(why) => reasons.push(format!("{who}: {why}")),
            }
        }
        let mut r2 = reasons.clone();
        r2.extend(reasons2);
        let e1 = self.finish(e1, &v1, reasons);
        let e2 = self.finish(e2, &v2, r2);
        (e1, e2)
    }

    /// One-parameter collapses of several families (one per case), combined.
    #[allow(clippy::too_many_arguments)]
    fn fixed_collapse(
        &self,
        mut e: Estimate,
        families: Vec<Family>,
        range: ParamRange,
        transform: &dyn Fn(&[f64]) -> (f64, f64),
        mut reasons: Vec<String>,
        variable: &str,
        fixed: (&str, f64),
    ) -> Estimate {
        let mut vals = Vec::new();
        for (case, curves, cuts, family) in families {
            let who = case.clone().unwrap_or_else(|| "all cases".into());
            if curves.len() < 2 {
                reasons.push(format!(
                    "{who}: {} curve(s) with >= {} usable points in the region",
                    curves.len(),
                    self.cfg.min_curve_points
                ));
                continue;
            }
            match collapse::optimise(
                &curves,
                std::slice::from_ref(&range),
                transform,
                self.cfg.min_overlap,
            ) {
                Ok(r) => {
                    let xs: Vec<f64> = curves
                        .iter()
                        .flat_map(|c| c.points.iter().map(LogPoint::x))
                        .collect();
                    let mut p = Part::new(case.as_deref(), None, r.params[0], r.se[0]);
                    p.quality = Some(r.quality.s);
                    p.range = Some(Range {
                        variable: variable.to_string(),
                        lo: xs.iter().copied().fold(f64::INFINITY, f64::min),
                        hi: xs.iter().copied().fold(0.0, f64::max),
                        points: r.quality.points,
                    });
                    p.cuts = cuts;
                    p.family = family;
                    p.other.push((fixed.0.to_string(), fixed.1));
                    if r.at_boundary[0] {
                        reasons.push(format!("{who}: minimum at the search-box edge"));
                    }
                    vals.push((r.params[0], r.se[0]));
                    e.parts.push(p);
                }
                Err(why) => reasons.push(format!("{who}: {why}")),
            }
        }
        self.finish(e, &vals, reasons)
    }

    fn small_m_time(&self, b_fixed: Option<f64>) -> (Estimate, Estimate) {
        let method = "2-D collapse over times of ln(N t^alpha) vs ln(m t^-b), alpha in [0, 4], b in [0.05, 3], sizes m < m*(t); per step case, combined (the free alpha is in the parts)";
        let e1 = Estimate::new(
            "alpha",
            "alpha",
            "N(m,t) = t^-alpha f4(m / t^(x1/x2)), small m, fixed delta",
            Kind::Exponent,
            "1-D collapse over times of ln(N t^alpha) vs ln(m t^-b) with b = x1/x2 from the sigma collapses (the paper's procedure), alpha in [0, 4], sizes m < m*(t); per step case, combined",
        );
        let e1_free = Estimate::new("alpha_free", "alpha", "", Kind::Exponent, method);
        let e2 = Estimate::new(
            "small_m_exponent",
            "x1/x2 (small-m collapse)",
            "the size scale of the small-m collapse, m / t^b",
            Kind::Exponent,
            method,
        );
        let mut fams = Vec::new();
        let mut reasons = Vec::new();
        for (case, _) in self.data.step_cases() {
            if case.cluster_number.is_none() {
                reasons.push(format!("{}: no cluster_number.csv", case.name));
                continue;
            }
            let prior = self.prior_part("small_m_exponent", Some(&case.name), None);
            if self.plan.is_some() && prior.is_none() {
                continue;
            }
            let (curves, cuts) = self.n_curves(case, true, prior);
            let fam = cuts.iter().map(|c| c.0).collect();
            fams.push((Some(case.name.clone()), curves, cuts, fam));
        }
        if fams.is_empty() && reasons.is_empty() {
            reasons.push("no step-law case".into());
        }
        let fixed = fams.clone();
        let (_, b) = self.two_param_collapse(
            e1_free,
            e2,
            fams,
            [
                ParamRange::new("alpha", 0.0, 4.0),
                ParamRange::new("b", 0.05, 3.0),
            ],
            &|th| (-th[1], th[0]),
            reasons.clone(),
            "m",
        );
        let alpha = match b_fixed {
            Some(bf) => self.fixed_collapse(
                e1,
                fixed,
                ParamRange::new("alpha", 0.0, 4.0),
                &|th| (-bf, th[0]),
                reasons,
                "m",
                ("b", bf),
            ),
            None => {
                let mut e = e1;
                e.insufficient("needs x1 and x2 from the sigma collapses");
                e
            }
        };
        let mut b = b;
        b.flag(WEAK_2D);
        (alpha, b)
    }

    fn large_m(&self) -> (Estimate, Estimate) {
        let method = "2-D collapse over times of ln(N t^a) vs ln(m t^-b), a in [0, 4], b in [0.05, 2], binned sizes m > m*(t); per step case, combined";
        let e1 = Estimate::new(
            "large_m_amplitude",
            "a (large-m collapse, 4/3)",
            "N(m,t) = t^-a f3(m / t^b), large m",
            Kind::Exponent,
            method,
        );
        let e2 = Estimate::new(
            "large_m_exponent",
            "b (large-m collapse, 2/3)",
            "size scale of the large-m collapse, m / t^b",
            Kind::Exponent,
            method,
        );
        let mut fams = Vec::new();
        let mut reasons = Vec::new();
        for (case, _) in self.data.step_cases() {
            if case.cluster_number_binned.is_none() && case.cluster_number.is_none() {
                reasons.push(format!("{}: no cluster_number tables", case.name));
                continue;
            }
            let prior = self.prior_part("large_m_amplitude", Some(&case.name), None);
            if self.plan.is_some() && prior.is_none() {
                continue;
            }
            let (curves, cuts) = self.n_curves(case, false, prior);
            let fam = cuts.iter().map(|c| c.0).collect();
            fams.push((Some(case.name.clone()), curves, cuts, fam));
        }
        if fams.is_empty() && reasons.is_empty() {
            reasons.push("no step-law case".into());
        }
        self.two_param_collapse(
            e1,
            e2,
            fams,
            [
                ParamRange::new("a", 0.0, 4.0),
                ParamRange::new("b", 0.05, 2.0),
            ],
            &|th| (-th[1], th[0]),
            reasons,
            "m",
        )
    }

    /// The fixed time of the delta collapse: the configured time if every step case
    /// observed it, else the largest time all step cases observed.
    pub(crate) fn fixed_time(&self) -> Option<f64> {
        fixed_time(self.data, self.cfg.fixed_time)
    }

    fn small_m_delta(&self, bp_fixed: Option<f64>) -> (Estimate, Estimate) {
        let method = "2-D collapse over deltas at fixed t of ln(N delta^beta) vs ln(m delta^-b'), beta in [-2, 3], b' in [0.05, 3], sizes m < m*(t, delta) (the free beta is in the parts)";
        let mut e1 = Estimate::new(
            "beta",
            "beta",
            "N(m,delta) = delta^-beta f5(m / delta^(2/x2)), small m, fixed t",
            Kind::Exponent,
            "1-D collapse over deltas at fixed t of ln(N delta^beta) vs ln(m delta^-b') with b' = 2/x2 from the sigma collapses (the paper's procedure), beta in [-2, 3], sizes m < m*(t, delta)",
        );
        let mut e2 = Estimate::new(
            "delta_size_exponent",
            "2/x2 (delta collapse)",
            "size scale of the delta collapse, m / delta^b'",
            Kind::Exponent,
            method,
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
        let Some(t) = self.fixed_time() else {
            e1.insufficient("no time observed by every step case");
            e2.insufficient("no time observed by every step case");
            return (e1, e2);
        };
        let prior = self.prior_part("delta_size_exponent", None, None);
        let mut curves = Vec::new();
        let mut cuts = Vec::new();
        let mut family = Vec::new();
        let mut reasons = Vec::new();
        for (case, delta) in &cases {
            let Some(n) = &case.cluster_number else {
                reasons.push(format!("{}: no cluster_number.csv", case.name));
                continue;
            };
            let cut = match prior {
                Some(p) => p.cuts.iter().find(|c| same(c.0, *delta)).map(|c| c.1),
                None => crossover_size(case, t, self.cfg.min_count),
            };
            let Some(cut) = cut else {
                reasons.push(format!("{}: no sigma data at t={t} for m*", case.name));
                continue;
            };
            let sel: Vec<Sample> = n.at_time(t).into_iter().filter(|s| s.x < cut).collect();
            let pts = fit::log_points(&sel, self.cfg.min_count);
            if pts.len() >= self.cfg.min_curve_points {
                curves.push(CollapseCurve {
                    label: case.name.clone(),
                    p: delta.ln(),
                    points: pts,
                });
                cuts.push((*delta, cut));
                family.push(*delta);
            } else {
                reasons.push(format!(
                    "{}: {} usable sizes below m*={} at t={t}",
                    case.name,
                    pts.len(),
                    short(cut)
                ));
            }
        }
        let fam = vec![(None, curves, cuts, family)];
        let free = Estimate::new("beta_free", "beta", "", Kind::Exponent, method);
        let (_, mut b) = self.two_param_collapse(
            free,
            e2,
            fam.clone(),
            [
                ParamRange::new("beta", -2.0, 3.0),
                ParamRange::new("b'", 0.05, 3.0),
            ],
            &|th| (-th[1], th[0]),
            reasons.clone(),
            &format!("m (t={t})"),
        );
        b.flag(WEAK_2D);
        let mut a = match bp_fixed {
            Some(bf) => self.fixed_collapse(
                e1,
                fam,
                ParamRange::new("beta", -2.0, 3.0),
                &|th| (-bf, th[0]),
                reasons,
                &format!("m (t={t})"),
                ("b'", bf),
            ),
            None => {
                e1.insufficient("needs x2 from the sigma collapses");
                e1
            }
        };
        for e in [&mut a, &mut b] {
            for p in &mut e.parts {
                p.other.push(("t".into(), t));
            }
        }
        (a, b)
    }

    fn tau(&self) -> Estimate {
        let e = Estimate::new(
            "tau",
            "tau",
            "f4(z) ~ z^-tau for small z: N ~ m^-tau for m < m*",
            Kind::Exponent,
            "-slope of N(m,t) vs m for m < m*(t) at the latest time with enough sizes, fit window anchored at the two smallest sizes; combined over cases",
        );
        let mut series = Vec::new();
        for (case, _) in self.data.step_cases() {
            let Some(n) = &case.cluster_number else {
                continue;
            };
            let prior = self.prior_part("tau", Some(&case.name), None);
            let times: Vec<f64> = match prior {
                Some(p) => p.other.iter().filter(|o| o.0 == "t").map(|o| o.1).collect(),
                None => {
                    let mut t = n.times();
                    t.reverse();
                    t
                }
            };
            for t in times {
                let Some(cut) = crossover_size(case, t, self.cfg.min_count) else {
                    continue;
                };
                let sel: Vec<Sample> = n.at_time(t).into_iter().filter(|s| s.x < cut).collect();
                let pts = fit::log_points(&sel, self.cfg.min_count);
                if pts.len() >= self.cfg.window.min_points {
                    series.push((Some(case.name.clone()), None, pts, format!("t={t}")));
                    break;
                }
            }
        }
        let mut e = self.slope_estimate(
            e,
            series.clone(),
            Anchor::Start(2),
            -1.0,
            "m",
            "no time with enough sizes below m*(t) (fragmentation regime not reached or too few clusters)",
        );
        for p in &mut e.parts {
            if let Some((_, _, _, label)) = series.iter().find(|s| s.0 == p.case) {
                if let Some(t) = label.strip_prefix("t=").and_then(|t| t.parse().ok()) {
                    p.other.push(("t".into(), t));
                }
            }
        }
        e
    }
}

/// The fixed time for the delta collapse (see [`AnalysisConfig::fixed_time`]).
pub(crate) fn fixed_time(data: &StudyData, wanted: f64) -> Option<f64> {
    let cases = data.step_cases();
    let per: Vec<Vec<f64>> = cases
        .iter()
        .filter_map(|(c, _)| c.cluster_number.as_ref().map(SizeTable::times))
        .collect();
    if per.is_empty() {
        return None;
    }
    let common: Vec<f64> = per[0]
        .iter()
        .copied()
        .filter(|t| per.iter().all(|ts| ts.iter().any(|u| same(*u, *t))))
        .collect();
    if common.iter().any(|t| same(*t, wanted)) {
        Some(wanted)
    } else {
        common.last().copied()
    }
}

/// The points before a decaying series first falls below `level`.
fn before_crossing(pts: Vec<LogPoint>, level: f64) -> Vec<LogPoint> {
    let l = level.ln();
    match pts.iter().position(|p| p.ly < l) {
        Some(i) => pts[..i].to_vec(),
        None => pts,
    }
}

//! The full-data pass: the estimators' shared machinery. A [`Pass`] holds the
//! estimates made so far and the [`Selection`] being recorded; a [`Draft`] collects one
//! estimate's components (a [`Part`] each, with the [`Measure`] that made it), and
//! [`Pass::finish`] combines them, judges the result and records its spec.
//!
//! Every component is measured through its [`Measure`], on the full data exactly as
//! it will be on the replicas: the rules only choose what to measure.

use super::id::{EstimateId, Key};
use super::selection::{
    CollapseSpec, Component, CurveRef, Linear, Measure, Outcome, Output, Pick, Rule, Selection,
    Spec, Term,
};
use super::types::{Estimate, Flaw, Part, Range, Region, Status, find};
use crate::collapse::{CollapseResult, ParamRange};
use crate::data::StudyData;
use crate::data::text::short;
use crate::fit::{self, Anchor, LineFit, LogPoint};
use crate::regime::AnalysisConfig;
use crate::regime::series::{usable, within};

/// The estimators' context on the full data.
#[derive(Debug)]
pub(crate) struct Pass<'a> {
    /// The full data.
    pub data: &'a StudyData,
    /// The knobs.
    pub cfg: &'a AnalysisConfig,
    /// The estimates made so far.
    pub items: Vec<Estimate>,
    /// Their selection.
    pub selection: Selection,
}

/// One estimate being made.
#[derive(Debug)]
pub(crate) struct Draft {
    /// The estimate (its parts are the components so far).
    pub e: Estimate,
    /// How each part was measured, in the order of `e.parts`.
    measures: Vec<Measure>,
    /// Components that gave no part, with the reason.
    skipped: Vec<String>,
    /// Estimates it is computed from: it inherits their status.
    inputs: Vec<Estimate>,
}

impl Draft {
    /// A new draft of `key`.
    pub fn new(key: impl Into<Key>, method: &str) -> Self {
        Draft {
            e: Estimate::new(key, method),
            measures: Vec::new(),
            skipped: Vec::new(),
            inputs: Vec::new(),
        }
    }

    /// Marks `input` as an input: the estimate inherits its status.
    pub fn uses(&mut self, input: &Estimate) {
        self.inputs.push(input.clone());
    }

    /// Adds a component.
    pub fn add(&mut self, part: Part, measure: Measure) {
        self.e.parts.push(part);
        self.measures.push(measure);
    }

    /// Records a component that gave no part.
    pub fn skip(&mut self, why: String) {
        self.skipped.push(why);
    }

    /// Whether there is neither a component nor a skipped one.
    pub fn is_empty(&self) -> bool {
        self.e.parts.is_empty() && self.skipped.is_empty()
    }
}

/// A power-law fit to be chosen: the curve, the regime bounds, where the window may
/// lie, the variable's name and the sign of the exponent.
#[derive(Debug, Clone)]
pub(crate) struct FitRequest<'c> {
    /// The case, if the component is per case.
    pub case: Option<&'c str>,
    /// The size, if the component is per size.
    pub size: Option<f64>,
    /// The series.
    pub curve: CurveRef,
    /// The regime `[lo, hi]` (linear units).
    pub bounds: (f64, f64),
    /// Where the window may lie.
    pub anchor: Anchor,
    /// `t` or `m`.
    pub variable: &'static str,
    /// `-1` for decay exponents.
    pub sign: f64,
}

/// A collapse curve with its rule-based region.
#[derive(Debug, Clone)]
pub(crate) struct Candidate {
    /// The curve's parameter.
    pub param: f64,
    /// Its label.
    pub label: String,
    /// Its series.
    pub curve: CurveRef,
    /// The region's ends (linear units).
    pub lo: f64,
    /// Upper end.
    pub hi: f64,
    /// When given, only points at these abscissae may enter (e.g. `W_f` points with
    /// enough fragmentations seen).
    pub only: Option<Vec<f64>>,
}

/// A collapse to be chosen: candidates, search box, scaling form, variable.
#[derive(Debug, Clone)]
pub(crate) struct CollapseRequest {
    /// The curves and their regions.
    pub candidates: Vec<Candidate>,
    /// The free parameters.
    pub params: Vec<ParamRange>,
    /// `gx`.
    pub gx: Linear,
    /// `gy`.
    pub gy: Linear,
    /// `t` or `m`.
    pub variable: &'static str,
}

/// A collapse made on the full data: its spec, result, the regions used and its status.
#[derive(Debug, Clone)]
pub(crate) struct Collapsed {
    /// What replicas measure.
    pub spec: CollapseSpec,
    /// The optimiser's result.
    pub result: CollapseResult,
    /// The part of each curve used.
    pub regions: Vec<Region>,
    /// Ok or unreliable.
    pub status: Status,
    /// Why unreliable.
    pub reason: Option<String>,
    /// The kinds of flaw.
    pub flaws: Vec<Flaw>,
    /// The extent of the data region.
    pub extent: Range,
}

impl<'a> Pass<'a> {
    /// A pass over `data`.
    pub fn new(data: &'a StudyData, cfg: &'a AnalysisConfig) -> Self {
        Pass {
            data,
            cfg,
            items: Vec::new(),
            selection: Selection::default(),
        }
    }

    /// An estimate made so far.
    pub fn get(&self, key: impl Into<Key>) -> Option<&Estimate> {
        find(&self.items, &key.into())
    }

    /// Its value.
    pub fn value(&self, key: impl Into<Key>) -> Option<f64> {
        self.get(key).and_then(|e| e.value)
    }

    /// Adds an estimate with its rule.
    pub fn push(&mut self, e: Estimate, rule: Rule) {
        let rule = if e.value.is_none() {
            Rule::Nothing
        } else {
            rule
        };
        self.selection.specs.push(Spec {
            key: e.key.clone(),
            rule,
        });
        self.items.push(e);
    }

    /// Combines a draft's parts (the weighted mean of the `ok` ones, else of all of
    /// them, then unreliable, else no value), records its spec and adds it.
    pub fn finish(&mut self, d: Draft) {
        let components =
            d.e.parts
                .iter()
                .zip(d.measures)
                .map(|(p, measure)| Component {
                    measure,
                    weight_se: p.se,
                    ok: p.status == Status::Ok,
                })
                .collect();
        let mut e = combine(d.e, d.skipped);
        if !d.inputs.is_empty() {
            inherit(&mut e, &d.inputs.iter().collect::<Vec<_>>());
        }
        self.push(e, Rule::Combine(components));
    }

    /// The case nearest (in `ln delta`) to `delta`: the one the paper's figure shows.
    pub fn nearest_case(&self, delta: f64) -> Option<String> {
        self.data
            .step_cases()
            .into_iter()
            .min_by(|a, b| {
                (a.1.ln() - delta.ln())
                    .abs()
                    .total_cmp(&(b.1.ln() - delta.ln()).abs())
            })
            .map(|(c, _)| c.name.clone())
    }

    /// Chooses the window of a power-law fit by the fit-range rule, measures it and
    /// judges it: the part and its measure.
    pub fn power_fit(&self, r: FitRequest<'_>) -> Result<(Part, Measure), String> {
        let who = Part::new(r.case, r.size, 0.0, 0.0).who();
        let samples = r.curve.samples(self.data);
        let pts = within(&usable(&samples, self.cfg), r.bounds.0, r.bounds.1);
        if pts.len() < self.cfg.window.min_points {
            let inside = |x: f64| x >= r.bounds.0 && x <= r.bounds.1;
            let thin = samples
                .iter()
                .filter(|s| inside(s.x) && s.count < self.cfg.min_count)
                .count();
            let thin = if thin > 0 {
                format!(
                    "; {thin} point(s) there have fewer than {} samples (min_count)",
                    self.cfg.min_count
                )
            } else {
                String::new()
            };
            let hi = if r.bounds.1 < f64::MAX {
                short(r.bounds.1)
            } else {
                "the end".to_string()
            };
            return Err(format!(
                "{who}: {} usable points in {} in [{}, {hi}] (need {}{thin})",
                pts.len(),
                r.variable,
                short(r.bounds.0),
                self.cfg.window.min_points
            ));
        }
        let w = fit::select_window(&pts, &self.cfg.window, r.anchor)
            .ok_or_else(|| format!("{who}: no window with stable local slopes"))?;
        let xs: Vec<f64> = pts[w.lo..=w.hi].iter().map(LogPoint::x).collect();
        let measure = Measure::Slope {
            pick: Pick { curve: r.curve, xs },
            sign: r.sign,
        };
        let Ok(Outcome::Fit(fit, _)) = measure.evaluate(self.data, self.cfg, &|_| None) else {
            return Err(format!("{who}: no fit on the window's points"));
        };
        let mut p = Part::new(r.case, r.size, r.sign * fit.slope, fit.slope_se);
        if let Measure::Slope { pick, .. } = &measure {
            p.xs = pick.xs.clone();
        }
        p.range = Some(Range {
            variable: r.variable.to_string(),
            lo: w.x_lo,
            hi: w.x_hi,
            points: w.hi - w.lo + 1,
        });
        p.quality = Some(fit.chi2_dof());
        p.other.push(("amplitude_ln".into(), fit.intercept));
        p.other.push(("slope".into(), fit.slope));
        self.judge_fit(&mut p, &fit, w.x_lo, w.x_hi, w.chi2_ok);
        Ok((p, measure))
    }

    /// The status rules of a power-law fit (module docs of [`crate::estimate`]).
    pub fn judge_fit(&self, p: &mut Part, fit: &LineFit, lo: f64, hi: f64, chi2_ok: bool) {
        let decades = (hi / lo).log10();
        if decades < self.cfg.min_decades - 1e-9 {
            p.unreliable(
                Flaw::ShortWindow,
                format!(
                    "the power-law window spans {decades:.2} decades (< {})",
                    self.cfg.min_decades
                ),
            );
        }
        if !chi2_ok || (fit.weighted && fit.chi2_dof() > fit::chi2_dof_limit(fit.dof)) {
            p.unreliable(
                Flaw::PoorFit,
                format!(
                    "chi2/dof = {:.2} (limit {:.2})",
                    fit.chi2_dof(),
                    fit::chi2_dof_limit(fit.dof)
                ),
            );
        }
        if !fit.slope_se.is_finite() {
            p.unreliable(Flaw::NoError, "no slope error".into());
        } else if fit.slope_se > (0.25 * fit.slope.abs()).max(0.1) {
            p.unreliable(
                Flaw::NotDetermined,
                format!(
                    "slope {} ± {}: not determined (error above max(25%, 0.1))",
                    short(fit.slope),
                    short(fit.slope_se)
                ),
            );
        }
    }

    /// Chooses the regions of a collapse (the candidates' usable points inside their
    /// regions), runs it on the full data and judges it.
    pub fn collapse(&self, r: CollapseRequest) -> Result<Collapsed, String> {
        let mut curves = Vec::new();
        let mut regions = Vec::new();
        for c in r.candidates {
            let mut pts = within(&usable(&c.curve.samples(self.data), self.cfg), c.lo, c.hi);
            if let Some(only) = &c.only {
                pts.retain(|p| only.iter().any(|x| crate::data::same(*x, p.x())));
            }
            if pts.len() < self.cfg.min_curve_points {
                continue;
            }
            regions.push(Region {
                param: c.param,
                lo: pts.first().map_or(c.lo, LogPoint::x),
                hi: pts.last().map_or(c.hi, LogPoint::x),
                points: pts.len(),
                xs: pts.iter().map(LogPoint::x).collect(),
            });
            let xs = pts.iter().map(LogPoint::x).collect();
            curves.push((c.param, c.label, Pick { curve: c.curve, xs }));
        }
        if curves.len() < 2 {
            return Err(format!(
                "{} curve(s) with >= {} usable points in the region (a collapse needs two)",
                curves.len(),
                self.cfg.min_curve_points
            ));
        }
        let spec = CollapseSpec {
            curves,
            params: r.params,
            gx: r.gx,
            gy: r.gy,
            min_overlap: self.cfg.min_overlap,
        };
        let values = |k: &Key| self.value(k.clone());
        let result = spec.optimise(self.data, &values)?;
        let why = self.judge_collapse(&spec.params, &result);
        let xs: Vec<f64> = regions.iter().flat_map(|g| [g.lo, g.hi]).collect();
        let extent = Range {
            variable: r.variable.to_string(),
            lo: xs.iter().copied().fold(f64::INFINITY, f64::min),
            hi: xs.iter().copied().fold(0.0, f64::max),
            points: result.quality.points,
        };
        Ok(Collapsed {
            spec,
            result,
            regions,
            status: if why.is_empty() {
                Status::Ok
            } else {
                Status::Unreliable
            },
            reason: (!why.is_empty()).then(|| {
                why.iter()
                    .map(|w| w.1.clone())
                    .collect::<Vec<_>>()
                    .join("; ")
            }),
            flaws: why.iter().map(|w| w.0).collect(),
            extent,
        })
    }

    /// The status rules of a collapse: why it is not a result (empty when it is).
    fn judge_collapse(&self, params: &[ParamRange], r: &CollapseResult) -> Vec<(Flaw, String)> {
        let mut why = Vec::new();
        for (k, b) in r.at_boundary.iter().enumerate() {
            if *b {
                why.push((
                    Flaw::EdgeOfBox,
                    format!(
                        "minimum at the edge of the search box in {} ({} in [{}, {}])",
                        params[k].name,
                        short(r.params[k]),
                        short(params[k].lo),
                        short(params[k].hi)
                    ),
                ));
            }
        }
        if r.quality.s > self.cfg.max_collapse_s {
            why.push((Flaw::NoCollapse, format!(
                "S = {:.1} at the minimum (> {}): the curves do not collapse within their errors",
                r.quality.s, self.cfg.max_collapse_s
            )));
        }
        if r.quality.curves < 3 {
            why.push((Flaw::TooFewCurves, format!(
                "only {} curves overlap: two curves always match by a shift, the scaling form is not tested",
                r.quality.curves
            )));
        }
        if r.se.iter().any(|s| !s.is_finite()) {
            why.push((
                Flaw::NoError,
                "the minimum is not quadratic (no curvature error)".into(),
            ));
        }
        if let Some(rho) = r.correlation
            && rho.abs() > self.cfg.max_correlation
        {
            why.push((Flaw::Degenerate, format!(
                "nearly degenerate (parameter correlation {rho:.3}): the data fix only a combination of the two exponents"
            )));
        }
        why
    }
}

impl Pass<'_> {
    /// The paper's test of a collapse: the measure on the same curves and regions as
    /// our free collapse `free`, at the paper's coefficients ([`EstimateId::form`]
    /// of `id`), with the free minimum beside it (`S_free`), the overlap points and the
    /// distance `sqrt(N (S_paper - S_free) / max(S_free, 1))` in Birge-scaled standard
    /// deviations of the free collapse.
    pub fn paper_test(
        &mut self,
        id: EstimateId,
        free: Option<&Collapsed>,
        who: (Option<&str>, Option<f64>),
    ) {
        let mut d = Draft::new(
            id,
            "the collapse measure S on the curves and regions of the program's own free collapse, at the exponents the paper's figure uses",
        );
        let (Some(free), Some((gx, gy))) = (free, id.form()) else {
            d.skip("no free collapse to compare with".into());
            self.finish(d);
            return;
        };
        self.free_s(id, free, who);
        let spec = CollapseSpec {
            params: Vec::new(),
            gx: Linear::fixed(gx, [0.0, 0.0]),
            gy: Linear::fixed(gy, [0.0, 0.0]),
            ..free.spec.clone()
        };
        let measure = Measure::Quality { spec };
        match measure.evaluate(self.data, self.cfg, &|_| None) {
            Ok(Outcome::Quality(q)) => {
                let mut p = Part::new(who.0, who.1, q.s, f64::NAN);
                let s_free = free.result.quality.s;
                let n = free.result.quality.points as f64;
                let dist = (n * (q.s - s_free).max(0.0) / s_free.max(1.0)).sqrt();
                p.quality = Some(q.s);
                p.other = vec![
                    ("S_free".into(), s_free),
                    ("points".into(), n),
                    ("distance".into(), dist),
                    ("gx".into(), gx),
                    ("gy".into(), gy),
                ];
                p.regions = free.regions.clone();
                d.add(p, measure);
            }
            Ok(_) => d.skip("not a collapse measure".into()),
            Err(why) => d.skip(why),
        }
        self.finish(d);
    }
}

impl Pass<'_> {
    /// `free_collapse_s[<test>]` beside the paper's test `id`: the measure at the free
    /// minimum of `free`, on its curves, replayed at the same coefficients on every
    /// replica ([`crate::estimate::controls`]). A coefficient that depends on another
    /// estimate and on a free parameter cannot be fixed; then there is no value.
    fn free_s(&mut self, id: EstimateId, free: &Collapsed, who: (Option<&str>, Option<f64>)) {
        let key = Key::of_case(EstimateId::FREE_COLLAPSE_S, id.name());
        let mut e = Estimate::new(
            key,
            "the collapse measure S at the free minimum, on the curves and regions of the program's own free collapse (those of the paper's test), measured at the same coefficients on every replica",
        );
        let th = &free.result.params;
        let fix = |l: &Linear| {
            let d: f64 = l.k.iter().zip(th).map(|(k, t)| k * t).sum();
            match l.constant {
                Term::Fixed(c) => Some(Linear::fixed(c + d, [0.0, 0.0])),
                Term::Of(ref_id, f) if d == 0.0 => Some(Linear::of(ref_id, f, [0.0, 0.0])),
                Term::Of(..) => None,
            }
        };
        let (Some(gx), Some(gy)) = (fix(&free.spec.gx), fix(&free.spec.gy)) else {
            e.insufficient("a coefficient depends on another estimate and on a free parameter");
            self.push(e, Rule::Nothing);
            return;
        };
        let measure = Measure::Quality {
            spec: CollapseSpec {
                params: Vec::new(),
                gx,
                gy,
                ..free.spec.clone()
            },
        };
        let values = |k: &Key| self.value(k.clone());
        let Ok(Outcome::Quality(q)) = measure.evaluate(self.data, self.cfg, &values) else {
            e.insufficient("no measure at the free minimum");
            self.push(e, Rule::Nothing);
            return;
        };
        let n = q.points.max(1) as f64;
        let se = q.s.max(1.0) * (2.0 / n).sqrt();
        let mut p = Part::new(who.0, who.1, q.s, se);
        p.quality = Some(q.s);
        p.regions = free.regions.clone();
        p.other.push(("points".into(), n));
        e.parts.push(p);
        e.set(q.s, se);
        let rule = Rule::Combine(vec![Component {
            measure,
            weight_se: se,
            ok: true,
        }]);
        self.push(e, rule);
    }
}

impl Collapsed {
    /// The part reporting `output` of this collapse, with its measure.
    pub fn part(&self, output: Output, case: Option<&str>, size: Option<f64>) -> (Part, Measure) {
        let (value, se) = output.of(&self.result);
        let mut p = Part::new(case, size, value, se);
        p.quality = Some(self.result.quality.s);
        p.range = Some(self.extent.clone());
        p.regions = self.regions.clone();
        p.status = self.status;
        p.reason = self.reason.clone();
        p.flaws = self.flaws.clone();
        let k = match output {
            Output::Param(k) | Output::TwoOver(k) => k,
        };
        for (j, v) in self.result.params.iter().enumerate() {
            if j != k {
                p.other.push((format!("param{j}"), *v));
            }
        }
        if let Some(rho) = self.result.correlation {
            p.other.push(("correlation".into(), rho));
        }
        let m = Measure::Collapse {
            spec: self.spec.clone(),
            output,
        };
        (p, m)
    }
}

/// Combines the parts of an estimate (module docs of [`crate::estimate`]).
fn combine(mut e: Estimate, skipped: Vec<String>) -> Estimate {
    let ok: Vec<(f64, f64)> = e
        .parts
        .iter()
        .filter(|p| p.status == Status::Ok)
        .map(|p| (p.value, p.se))
        .collect();
    let weak: Vec<String> = e
        .parts
        .iter()
        .filter(|p| p.status != Status::Ok)
        .map(|p| format!("{}: {}", p.who(), p.reason.clone().unwrap_or_default()))
        .collect();
    if let Some((v, se)) = fit::combine(&ok) {
        e.set(v, se);
        if e.fit_se.is_none() && e.kind != super::types::Kind::Test {
            e.unreliable(&[Flaw::NoError], "no fit-based uncertainty");
        }
        for w in weak {
            e.note(format!("left out (unreliable) {w}"));
        }
        for s in skipped {
            e.note(format!("no component: {s}"));
        }
        return e;
    }
    let all: Vec<(f64, f64)> = e.parts.iter().map(|p| (p.value, p.se)).collect();
    match fit::combine(&all) {
        Some((v, se)) => {
            e.set(v, se);
            let flaws: Vec<Flaw> = e.parts.iter().flat_map(|p| p.flaws.clone()).collect();
            e.unreliable(&flaws, &weak.join("; "));
            for s in skipped {
                e.note(format!("no component: {s}"));
            }
        }
        None => e.insufficient(&skipped.join("; ")),
    }
    e
}

/// Marks `e` unreliable when any input is, and records the inputs.
pub(crate) fn inherit(e: &mut Estimate, inputs: &[&Estimate]) {
    let weak: Vec<String> = inputs
        .iter()
        .filter(|i| i.status != Status::Ok)
        .map(|i| i.key.to_string())
        .collect();
    if !weak.is_empty() {
        let flaws: Vec<Flaw> = inputs.iter().flat_map(|i| i.flaws.clone()).collect();
        e.unreliable(&flaws, &format!("uses {} (unreliable)", weak.join(", ")));
    }
    e.inputs = inputs.iter().map(|i| i.key.clone()).collect();
}

/// A quantity computed from other estimates, with the fit-based error propagated by
/// numerical derivatives assuming independent inputs; it inherits the worst status.
pub(crate) fn derived(
    id: EstimateId,
    inputs: &[&Estimate],
    f: fn(&[f64]) -> f64,
    method: &str,
) -> (Estimate, Rule) {
    let mut e = Estimate::new(id, method);
    let rule = Rule::Derived {
        inputs: inputs.iter().map(|i| i.key.clone()).collect(),
        f,
    };
    e.inputs = inputs.iter().map(|i| i.key.clone()).collect();
    let missing: Vec<String> = inputs
        .iter()
        .filter(|i| i.value.is_none())
        .map(|i| i.key.to_string())
        .collect();
    if !missing.is_empty() {
        e.insufficient(&format!("needs {} (not estimated)", missing.join(", ")));
        return (e, rule);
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
    (e, rule)
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::data::{CaseData, Sample, TimeSeries};
    use granular_core::restitution::Law;
    use granular_observe::table_id::TableId;

    #[test]
    fn a_short_window_is_unreliable() {
        let cfg = AnalysisConfig::default();
        // a clean power law over 0.9 decades: a value, but not a result
        let mut case = CaseData::empty("sticky", Law::Sticky);
        case.energy = Some(TimeSeries {
            samples: [16.0f64, 32.0, 64.0, 128.0]
                .iter()
                .map(|&t| Sample {
                    x: t,
                    mean: t.powi(-3),
                    stderr: 0.01 * t.powi(-3),
                    count: 100.0,
                })
                .collect(),
        });
        let data = StudyData {
            cases: vec![case],
            dt: None,
            schedule_dt: None,
        };
        let a = Pass::new(&data, &cfg);
        let (p, _) = a
            .power_fit(FitRequest {
                case: None,
                size: None,
                curve: CurveRef::System {
                    case: "sticky".into(),
                    table: TableId::Energy,
                },
                bounds: (1.0, 1e9),
                anchor: Anchor::Any,
                variable: "t",
                sign: -1.0,
            })
            .unwrap();
        assert!((p.value - 3.0).abs() < 1e-9);
        assert_eq!(p.status, Status::Unreliable);
        assert!(p.reason.unwrap().contains("decades"));
    }
}

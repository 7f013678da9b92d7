//! The explicit selection: what every estimate measures, chosen once on the full data
//! and measured again, unchanged, on every jackknife replica.
//!
//! The rules of [`crate::regime`] and the fit-range rule choose, on the full data, the
//! points of every power-law fit, the curves and regions of every collapse, the source
//! (exact size or size bin) of every crossing, the components of every estimate and
//! their weights. A [`Selection`] records those choices as data: a [`Spec`] per
//! estimate, in order. [`Selection::replay`] measures the specs on any data set (the
//! full data or a replica) without consulting a rule, so a replica differs from the
//! full estimate only through the data, never through a different automatic choice.

use std::collections::BTreeMap;

use granular_observe::table_id::TableId;
use serde::Serialize;

use super::id::Key;
use crate::collapse::{self, CollapseCurve, CollapseResult, ParamRange};
use crate::data::{Curve, StudyData};
use crate::fit::{self, LineFit, LogPoint};
use crate::regime;
use crate::regime::AnalysisConfig;
use crate::regime::series::{self, Qty, Source};

/// Where the points of a curve come from, so that any data set can rebuild it.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum CurveRef {
    /// A per-size quantity's time series at an exact size or a size bin.
    Sized {
        /// Case name.
        case: String,
        /// Which quantity.
        qty: Qty,
        /// Exact size or bin.
        src: Source,
    },
    /// A whole-system time series (`E`, `M_max`, `sigma_max`).
    System {
        /// Case name.
        case: String,
        /// Which table.
        table: TableId,
    },
    /// The size distribution `N(m, t)` at one time (binned when available).
    Distribution {
        /// Case name.
        case: String,
        /// The time.
        t: f64,
    },
    /// The length scale `L(t)` of a correlation field (`correlations::porod::length`).
    CorrLength {
        /// Case name.
        case: String,
        /// The field.
        field: crate::data::correlations::Field,
    },
}

impl CurveRef {
    /// The same series of another case (the sticky control measured where an
    /// inelastic case was: "choose once, replay many").
    #[must_use]
    pub fn on_case(&self, to: &str) -> CurveRef {
        let case = to.to_string();
        match self {
            CurveRef::Sized { qty, src, .. } => CurveRef::Sized {
                case,
                qty: *qty,
                src: *src,
            },
            CurveRef::System { table, .. } => CurveRef::System {
                case,
                table: *table,
            },
            CurveRef::Distribution { t, .. } => CurveRef::Distribution { case, t: *t },
            CurveRef::CorrLength { field, .. } => CurveRef::CorrLength {
                case,
                field: *field,
            },
        }
    }

    /// Its samples in `data` (empty when the case or the table is missing).
    #[must_use]
    pub fn samples(&self, data: &StudyData) -> Curve {
        match self {
            CurveRef::Sized { case, qty, src } => data
                .case(case)
                .map(|c| series::series_from(c, *qty, *src))
                .unwrap_or_default(),
            CurveRef::System { case, table } => data
                .case(case)
                .and_then(|c| c.time_series(*table))
                .map(|s| s.samples.clone())
                .unwrap_or_default(),
            CurveRef::Distribution { case, t } => data
                .case(case)
                .map(|c| series::n_curve(c, *t))
                .unwrap_or_default(),
            CurveRef::CorrLength { case, field } => data
                .case(case)
                .and_then(|c| c.correlations.as_ref())
                .and_then(|c| c.field(*field).c.as_ref())
                .map(|c| crate::fit::porod::length_curve(c, *field))
                .unwrap_or_default(),
        }
    }
}

/// The points of one curve chosen on the full data, by abscissa.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Pick {
    /// The curve.
    pub curve: CurveRef,
    /// The abscissae of the chosen points.
    pub xs: Vec<f64>,
}

impl Pick {
    /// The same abscissae of the same series of another case.
    #[must_use]
    pub fn on_case(&self, to: &str) -> Pick {
        Pick {
            curve: self.curve.on_case(to),
            xs: self.xs.clone(),
        }
    }

    /// The chosen points in `data`: every positive point of the curve at one of the
    /// chosen abscissae (a replica keeps a point the full data used even when its
    /// own error or count fell past a threshold).
    #[must_use]
    pub fn points(&self, data: &StudyData) -> Vec<LogPoint> {
        series::pick(&series::counted(&self.curve.samples(data), 1.0), &self.xs)
    }
}

/// A scaling coefficient of a collapse, `constant + k . theta`.
#[derive(Debug, Clone, Copy)]
pub struct Linear {
    /// The constant part.
    pub constant: Term,
    /// Coefficients of the free parameters.
    pub k: [f64; 2],
}

/// The constant of a [`Linear`] coefficient.
#[derive(Debug, Clone, Copy)]
pub enum Term {
    /// A number.
    Fixed(f64),
    /// A function of another estimate of the same data set (e.g. `b = 1/(x2/x1)`).
    Of(EstimateRef, fn(f64) -> f64),
}

/// A reference to an earlier estimate by id (per-case quantities are not referenced).
pub type EstimateRef = super::id::EstimateId;

impl Linear {
    /// `c + k . theta` with a fixed `c`.
    #[must_use]
    pub fn fixed(c: f64, k: [f64; 2]) -> Self {
        Linear {
            constant: Term::Fixed(c),
            k,
        }
    }

    /// `f(value of id) + k . theta`.
    #[must_use]
    pub fn of(id: EstimateRef, f: fn(f64) -> f64, k: [f64; 2]) -> Self {
        Linear {
            constant: Term::Of(id, f),
            k,
        }
    }

    fn resolve(&self, values: &dyn Fn(&Key) -> Option<f64>) -> Option<(f64, [f64; 2])> {
        let c = match self.constant {
            Term::Fixed(c) => c,
            Term::Of(id, f) => f(values(&Key::from(id))?),
        };
        c.is_finite().then_some((c, self.k))
    }
}

/// A collapse: its curves (parameter, label, chosen points), its search box and its
/// scaling form `X = ln x + gx p`, `Y = ln y + gy p`.
#[derive(Debug, Clone)]
pub struct CollapseSpec {
    /// `(parameter, label, points)` per curve.
    pub curves: Vec<(f64, String, Pick)>,
    /// The free parameters and their search box.
    pub params: Vec<ParamRange>,
    /// `gx` as a function of the parameters.
    pub gx: Linear,
    /// `gy` as a function of the parameters.
    pub gy: Linear,
    /// Fewest overlapping points.
    pub min_overlap: usize,
}

impl CollapseSpec {
    /// The same collapse (curves, points, search box, form) on another case.
    #[must_use]
    pub fn on_case(&self, to: &str) -> CollapseSpec {
        CollapseSpec {
            curves: self
                .curves
                .iter()
                .map(|(p, label, pick)| (*p, label.clone(), pick.on_case(to)))
                .collect(),
            ..self.clone()
        }
    }

    /// The curves in `data`, with at least two points each.
    #[must_use]
    pub fn curves(&self, data: &StudyData) -> Vec<CollapseCurve> {
        self.curves
            .iter()
            .map(|(param, label, pick)| CollapseCurve {
                label: label.clone(),
                p: param.ln(),
                points: pick.points(data),
            })
            .filter(|c| c.points.len() >= 2)
            .collect()
    }

    /// The measure at fixed coefficients (a spec without free parameters).
    pub fn evaluate(
        &self,
        data: &StudyData,
        values: &dyn Fn(&Key) -> Option<f64>,
    ) -> Result<crate::collapse::Quality, String> {
        let (cx, _) = self
            .gx
            .resolve(values)
            .ok_or("an input estimate is missing")?;
        let (cy, _) = self
            .gy
            .resolve(values)
            .ok_or("an input estimate is missing")?;
        collapse::evaluate(&self.curves(data), cx, cy, self.min_overlap)
    }

    /// Optimises the collapse on `data`.
    pub fn optimise(
        &self,
        data: &StudyData,
        values: &dyn Fn(&Key) -> Option<f64>,
    ) -> Result<CollapseResult, String> {
        let (cx, kx) = self
            .gx
            .resolve(values)
            .ok_or("an input estimate is missing")?;
        let (cy, ky) = self
            .gy
            .resolve(values)
            .ok_or("an input estimate is missing")?;
        let transform = move |th: &[f64]| {
            let dot = |k: [f64; 2]| k.iter().zip(th).map(|(a, b)| a * b).sum::<f64>();
            (cx + dot(kx), cy + dot(ky))
        };
        collapse::optimise(
            &self.curves(data),
            &self.params,
            &transform,
            self.min_overlap,
        )
    }
}

/// What a collapse component reports.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Output {
    /// Parameter `k`.
    Param(usize),
    /// `2 / parameter k` (x1 from `a = 2/x1`).
    TwoOver(usize),
}

impl Output {
    /// The value and its fit-based error.
    #[must_use]
    pub fn of(self, r: &CollapseResult) -> (f64, f64) {
        match self {
            Output::Param(k) => (r.params[k], r.se[k]),
            Output::TwoOver(k) => {
                let a = r.params[k];
                (2.0 / a, 2.0 * r.se[k] / (a * a))
            }
        }
    }
}

/// How one component of an estimate is measured.
#[derive(Debug, Clone)]
pub enum Measure {
    /// `sign * slope` of the weighted power-law fit of the chosen points.
    Slope {
        /// The points.
        pick: Pick,
        /// `-1` for decay exponents.
        sign: f64,
    },
    /// The measure `S` of a collapse at fixed coefficients.
    Quality {
        /// The collapse (no free parameters).
        spec: CollapseSpec,
    },
    /// One output of a collapse.
    Collapse {
        /// The collapse.
        spec: CollapseSpec,
        /// What it reports.
        output: Output,
    },
    /// `t_c(m)` of a case from a given source ([`regime::rules::coherence_time_of`]).
    Coherence {
        /// Case name.
        case: String,
        /// Exact size or bin.
        src: Source,
    },
    /// `t1(delta, m)` of a case from a given source ([`regime::rules::crossover_time_of`]).
    Crossover {
        /// Case name.
        case: String,
        /// Exact size or bin.
        src: Source,
    },
    /// The slope of the power-law fit of `later` minus that of `earlier` (a change of
    /// exponent across a crossover).
    SlopeChange {
        /// The points after.
        later: Pick,
        /// The points before.
        earlier: Pick,
    },
    /// The weighted mean of `ln(num / den)` at the abscissae both have.
    LogRatio {
        /// Numerator curve.
        num: Pick,
        /// Denominator curve.
        den: Pick,
    },
    /// Where a rate starts to rise (its minimum, [`crate::regime::rise_onset`]) or rises
    /// for good above the geometric mean of its minimum and its later maximum
    /// ([`crate::regime::rise_time`]), by [`AnalysisConfig::rise_rule`], on the chosen
    /// points.
    Rise {
        /// The points (`W_f` at one size).
        pick: Pick,
    },
    /// The slope of the weighted line `ln y` vs `ln x` through other estimates
    /// `(x, estimate, sd of ln y on the full data)`.
    LineThrough {
        /// The points.
        points: Vec<(f64, Key, f64)>,
    },
    /// A measurement on the correlation tables.
    Correlation(super::correlations::CorrMeasure),
    /// The level of a curve on the chosen points: the weighted mean of
    /// `ln(y x^power / scale)` (Birge-scaled error), reported as its exponential
    /// (`sigma / delta^2` on a plateau, `E t^(2/3)`).
    Level {
        /// The points.
        pick: Pick,
        /// The power of `x` the values are multiplied by.
        power: f64,
        /// What they are divided by.
        scale: f64,
    },
    /// The slope of the weighted line `ln y` vs `ln p` through one chosen point of
    /// each curve `(p, pick)`: the dependence on a parameter (`delta`) at a fixed
    /// abscissa.
    AcrossCases {
        /// `(parameter, the point)` per curve.
        points: Vec<(f64, Pick)>,
    },
    /// `A` of the fit `y x^power = A (1 + c x^(-omega))` of the chosen points
    /// ([`crate::fit::correction::fit_level`]): a level with its leading correction.
    CorrectedLevel {
        /// The points.
        pick: Pick,
        /// The power of `x` the values are multiplied by.
        power: f64,
        /// The exponent of the correction.
        omega: f64,
    },
    /// `sign * p` of the fit `y = A x^p (1 + c x^(-omega))` of the chosen points
    /// ([`crate::fit::correction`]).
    Corrected {
        /// The points.
        pick: Pick,
        /// The exponent of the correction.
        omega: f64,
        /// `-1` for decay exponents.
        sign: f64,
    },
}

/// What a measurement gave on one data set.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    /// A power-law fit and the number of points fitted.
    Fit(LineFit, f64),
    /// A collapse.
    Collapse(CollapseResult, Output),
    /// A crossing time and the standard deviation of its logarithm.
    Time(f64, f64),
    /// A collapse measure at fixed coefficients.
    Quality(crate::collapse::Quality),
    /// A value and its fit-based error.
    Value(f64, f64),
}

impl Outcome {
    /// The fit-based standard error of the value (NaN when there is none).
    #[must_use]
    pub fn se(&self) -> f64 {
        match self {
            Outcome::Fit(f, _) => f.slope_se,
            Outcome::Collapse(r, out) => out.of(r).1,
            Outcome::Value(_, se) => *se,
            Outcome::Time(..) | Outcome::Quality(_) => f64::NAN,
        }
    }

    /// The measured value.
    #[must_use]
    pub fn value(&self) -> f64 {
        match self {
            Outcome::Fit(f, sign) => sign * f.slope,
            Outcome::Collapse(r, out) => out.of(r).0,
            Outcome::Time(t, _) => *t,
            Outcome::Quality(q) => q.s,
            Outcome::Value(v, _) => *v,
        }
    }
}

impl Measure {
    /// The same measurement on another case's series, for the kinds that read
    /// curves (slopes, levels, corrected slopes, collapses and their measure, slope
    /// changes, log ratios); `None` for the others.
    #[must_use]
    pub fn on_case(&self, to: &str) -> Option<Measure> {
        Some(match self {
            Measure::Slope { pick, sign } => Measure::Slope {
                pick: pick.on_case(to),
                sign: *sign,
            },
            Measure::Level { pick, power, scale } => Measure::Level {
                pick: pick.on_case(to),
                power: *power,
                scale: *scale,
            },
            Measure::Corrected { pick, omega, sign } => Measure::Corrected {
                pick: pick.on_case(to),
                omega: *omega,
                sign: *sign,
            },
            Measure::CorrectedLevel { pick, power, omega } => Measure::CorrectedLevel {
                pick: pick.on_case(to),
                power: *power,
                omega: *omega,
            },
            Measure::Collapse { spec, output } => Measure::Collapse {
                spec: spec.on_case(to),
                output: *output,
            },
            Measure::Quality { spec } => Measure::Quality {
                spec: spec.on_case(to),
            },
            Measure::SlopeChange { later, earlier } => Measure::SlopeChange {
                later: later.on_case(to),
                earlier: earlier.on_case(to),
            },
            Measure::LogRatio { num, den } => Measure::LogRatio {
                num: num.on_case(to),
                den: den.on_case(to),
            },
            _ => return None,
        })
    }

    /// Measures on `data`; `values` gives the estimates of the same data set.
    pub fn evaluate(
        &self,
        data: &StudyData,
        cfg: &AnalysisConfig,
        values: &dyn Fn(&Key) -> Option<f64>,
    ) -> Result<Outcome, String> {
        match self {
            Measure::Slope { pick, sign } => fit::wls(&pick.points(data))
                .map(|f| Outcome::Fit(f, *sign))
                .ok_or_else(|| "no fit on the chosen points".to_string()),
            Measure::Collapse { spec, output } => spec
                .optimise(data, values)
                .map(|r| Outcome::Collapse(r, *output)),
            Measure::Quality { spec } => spec.evaluate(data, values).map(Outcome::Quality),
            Measure::Coherence { case, src } => {
                let c = data.case(case).ok_or("case missing")?;
                regime::rules::coherence_time_of(c, *src, cfg).map(|t| Outcome::Time(t, f64::NAN))
            }
            Measure::Crossover { case, src } => {
                let c = data.case(case).ok_or("case missing")?;
                regime::rules::crossover_time_of(c, *src, cfg).map(|(t, sd)| Outcome::Time(t, sd))
            }
            Measure::Correlation(m) => m.evaluate(data).map(|(v, sd)| Outcome::Value(v, sd)),
            Measure::SlopeChange { later, earlier } => {
                let (a, b) = (
                    fit::wls(&later.points(data)),
                    fit::wls(&earlier.points(data)),
                );
                let (Some(a), Some(b)) = (a, b) else {
                    return Err("no fit on the chosen points".into());
                };
                Ok(Outcome::Value(
                    a.slope - b.slope,
                    a.slope_se.hypot(b.slope_se),
                ))
            }
            Measure::LogRatio { num, den } => {
                log_ratio(&num.points(data), &den.points(data)).map(|(v, se)| Outcome::Value(v, se))
            }
            Measure::Rise { pick } => {
                let points = pick.points(data);
                let found = match cfg.rise_rule {
                    regime::RiseRule::Onset => regime::rise_onset(&points),
                    regime::RiseRule::Midpoint => regime::rise_time(&points),
                };
                match found {
                    regime::Crossing::At { x, sd_ln } => Ok(Outcome::Time(x, sd_ln)),
                    _ => Err("no rise".into()),
                }
            }
            Measure::Level { pick, power, scale } => {
                level(&pick.points(data), *power, *scale).map(|(v, se)| Outcome::Value(v, se))
            }
            Measure::AcrossCases { points } => across(data, points).map(|f| Outcome::Fit(f, 1.0)),
            Measure::Corrected { pick, omega, sign } => {
                corrected(&pick.points(data), *omega, *sign).map(|(v, se)| Outcome::Value(v, se))
            }
            Measure::CorrectedLevel { pick, power, omega } => {
                corrected_level(&pick.points(data), *power, *omega)
                    .map(|(v, se)| Outcome::Value(v, se))
            }
            Measure::LineThrough { points } => {
                let pts: Vec<LogPoint> = points
                    .iter()
                    .filter_map(|(x, key, sd)| {
                        let y = values(key)?;
                        (y > 0.0).then(|| LogPoint {
                            lx: x.ln(),
                            ly: y.ln(),
                            sd: *sd,
                        })
                    })
                    .collect();
                if pts.len() < points.len() {
                    return Err("an input estimate is missing".into());
                }
                line_through(&pts)
                    .map(|f| Outcome::Fit(f, 1.0))
                    .ok_or_else(|| "the points do not determine a line".into())
            }
        }
    }
}

/// The level `exp(mean ln(y x^power / scale))` of the points (weighted, Birge-scaled)
/// and its standard error.
pub fn level(points: &[LogPoint], power: f64, scale: f64) -> Result<(f64, f64), String> {
    let vals: Vec<(f64, f64)> = points
        .iter()
        .map(|p| (p.ly + power * p.lx - scale.ln(), p.sd))
        .collect();
    let (m, se) = fit::combine(&vals).ok_or("no points")?;
    Ok((m.exp(), m.exp() * se))
}

/// `sign * p` of the corrected power law `y = A x^p (1 + c x^(-omega))` and its error.
fn corrected(points: &[LogPoint], omega: f64, sign: f64) -> Result<(f64, f64), String> {
    crate::fit::correction::fit(points, omega)
        .map(|f| (sign * f.p, f.p_se))
        .ok_or_else(|| "no corrected fit on the chosen points".to_string())
}

/// `A` of `y x^power = A (1 + c x^(-omega))` and its error.
fn corrected_level(points: &[LogPoint], power: f64, omega: f64) -> Result<(f64, f64), String> {
    let pts: Vec<LogPoint> = points
        .iter()
        .map(|p| LogPoint {
            ly: p.ly + power * p.lx,
            ..*p
        })
        .collect();
    crate::fit::correction::fit_level(&pts, omega)
        .map(|f| (f.a, f.a_se))
        .ok_or_else(|| "no corrected level on the chosen points".to_string())
}

/// The line `ln y` vs `ln p` through one point of each curve.
fn across(data: &StudyData, points: &[(f64, Pick)]) -> Result<LineFit, String> {
    let pts: Vec<LogPoint> = points
        .iter()
        .filter_map(|(p, pick)| {
            let q = pick.points(data).into_iter().next()?;
            Some(LogPoint { lx: p.ln(), ..q })
        })
        .collect();
    if pts.len() < points.len() {
        return Err("a chosen point is missing".into());
    }
    line_through(&pts).ok_or_else(|| "the points do not determine a line".into())
}

/// The weighted mean of `ln(a / b)` at the abscissae both curves have, and its error.
pub fn log_ratio(a: &[LogPoint], b: &[LogPoint]) -> Result<(f64, f64), String> {
    let r = regime::ratio(a, b);
    let vals: Vec<(f64, f64)> = r.iter().map(|p| (p.ly, p.sd)).collect();
    fit::combine(&vals).ok_or_else(|| "no common abscissae".to_string())
}

/// A weighted line fit, unweighted when the weights do not give one.
#[must_use]
pub fn line_through(pts: &[LogPoint]) -> Option<LineFit> {
    fit::wls(pts).or_else(|| {
        let unweighted: Vec<LogPoint> = pts
            .iter()
            .map(|p| LogPoint { sd: f64::NAN, ..*p })
            .collect();
        fit::wls(&unweighted)
    })
}

/// One component of an estimate as chosen on the full data.
#[derive(Debug, Clone)]
pub struct Component {
    /// How it is measured.
    pub measure: Measure,
    /// Its weight in the combination: the full data's fit-based error.
    pub weight_se: f64,
    /// Whether it was a result on the full data (`ok` components are combined; only
    /// when there is none are all of them).
    pub ok: bool,
}

/// How an estimate is obtained from its components or from other estimates.
#[derive(Debug, Clone)]
pub enum Rule {
    /// The weighted mean of the components (those `ok` on the full data; all when
    /// none is).
    Combine(Vec<Component>),
    /// A function of other estimates of the same data set.
    Derived {
        /// The inputs, in the order `f` takes them.
        inputs: Vec<Key>,
        /// The function.
        f: fn(&[f64]) -> f64,
    },
    /// Not measured on replicas (no value on the full data).
    Nothing,
}

/// The selection of one estimate.
#[derive(Debug, Clone)]
pub struct Spec {
    /// The estimate.
    pub key: Key,
    /// How it is measured.
    pub rule: Rule,
}

/// Every estimate's selection, in the order the estimates were made (inputs first).
#[derive(Debug, Clone, Default)]
pub struct Selection {
    /// The specs.
    pub specs: Vec<Spec>,
}

impl Selection {
    /// Measures every spec on `data`, in order; an estimate that cannot be measured
    /// is absent from the result.
    #[must_use]
    pub fn replay(&self, data: &StudyData, cfg: &AnalysisConfig) -> BTreeMap<Key, f64> {
        let mut values: BTreeMap<Key, f64> = BTreeMap::new();
        for spec in &self.specs {
            let v = {
                let get = |k: &Key| values.get(k).copied();
                spec.rule.value(data, cfg, &get)
            };
            if let Some(v) = v.filter(|v| v.is_finite()) {
                values.insert(spec.key.clone(), v);
            }
        }
        values
    }
}

impl Rule {
    /// The value of the estimate on `data`.
    #[must_use]
    pub fn value(
        &self,
        data: &StudyData,
        cfg: &AnalysisConfig,
        values: &dyn Fn(&Key) -> Option<f64>,
    ) -> Option<f64> {
        match self {
            Rule::Combine(parts) => {
                let any_ok = parts.iter().any(|c| c.ok);
                let measured: Vec<(f64, f64)> = parts
                    .iter()
                    .filter(|c| c.ok || !any_ok)
                    .filter_map(|c| {
                        let v = c.measure.evaluate(data, cfg, values).ok()?.value();
                        Some((v, c.weight_se))
                    })
                    .collect();
                fit::combine(&measured).map(|(v, _)| v)
            }
            Rule::Derived { inputs, f } => {
                let v: Option<Vec<f64>> = inputs.iter().map(values).collect();
                v.map(|v| f(&v))
            }
            Rule::Nothing => None,
        }
    }
}

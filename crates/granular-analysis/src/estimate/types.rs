//! The result types of the estimators: [`Estimate`] (a value or the reason there is
//! none, its components and status), [`Part`] (one fit or collapse), [`Estimates`].

use serde::Serialize;

use super::choices::Choice;
use super::id::{Key, PaperValue};
use super::selection::Selection;
use crate::data::same;
use crate::data::text::short;
use crate::fit::LineFit;
use crate::regime::AnalysisConfig;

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
            Status::Ok => "determined",
            Status::Unreliable => "unreliable",
            Status::InsufficientData => "insufficient data",
        }
    }
}

/// Why a number is not a result: what the verdict on a claim needs to know.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Flaw {
    /// The power-law window spans less than `min_decades`.
    ShortWindow,
    /// The fit fails its `chi2/dof` test: not a power law within the errors.
    PoorFit,
    /// The uncertainty exceeds `max(25%, 0.1)`: the value is not determined.
    NotDetermined,
    /// A collapse minimum at the edge of its search box.
    EdgeOfBox,
    /// `S` above `max_collapse_s`: the curves do not collapse within their errors.
    NoCollapse,
    /// Fewer than three curves (or deltas): the form is not tested.
    TooFewCurves,
    /// No error estimate (no curvature, no slope error).
    NoError,
    /// Two parameters fixed only in combination.
    Degenerate,
}

impl Flaw {
    /// Whether an estimate with this flaw still tests a claim: a poor fit or a failed
    /// collapse is a finding about the data; the other flaws mean the data are too thin
    /// to test it.
    #[must_use]
    pub fn testable(self) -> bool {
        matches!(self, Flaw::PoorFit | Flaw::NoCollapse)
    }
}

/// Adds `f` to a set of flaws.
pub(crate) fn add_flaw(flaws: &mut Vec<Flaw>, f: Flaw) {
    if !flaws.contains(&f) {
        flaws.push(f);
        flaws.sort();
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
    /// A test of the paper's own kind: the collapse measure `S` with the paper's
    /// exponents, or a qualitative statement made a number.
    Test,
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
    /// What kind of flaws make it unreliable.
    pub flaws: Vec<Flaw>,
    /// Power-law fits: the abscissae of the points fitted (a jackknife replica uses
    /// exactly these).
    pub xs: Vec<f64>,
}

impl Part {
    /// A component for a case and size with its value and fit-based error.
    #[must_use]
    pub fn new(case: Option<&str>, size: Option<f64>, value: f64, se: f64) -> Self {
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
            flaws: Vec::new(),
            xs: Vec::new(),
        }
    }

    /// The slope of a line through `ln t` against `ln delta` (crossover times at the
    /// deltas of `points`) as a component: its error, range in delta, chi2/dof and
    /// intercept (`amplitude_ln`).
    #[must_use]
    pub fn delta_line(points: &[(f64, Key, f64)], f: &LineFit, size: Option<f64>) -> Self {
        let mut p = Part::new(None, size, f.slope, f.slope_se);
        p.range = Some(Range {
            variable: "delta".into(),
            lo: points.iter().map(|p| p.0).fold(f64::INFINITY, f64::min),
            hi: points.iter().map(|p| p.0).fold(0.0, f64::max),
            points: points.len(),
        });
        p.quality = Some(f.chi2_dof());
        p.other.push(("amplitude_ln".into(), f.intercept));
        p
    }

    /// Marks the component as not a result, with the flaw and the reason.
    pub fn unreliable(&mut self, flaw: Flaw, why: String) {
        self.status = Status::Unreliable;
        add_flaw(&mut self.flaws, flaw);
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
    /// Stable id (module docs), written as text (`x1`, `t1[delta_0.004]`).
    #[serde(rename = "id")]
    pub key: Key,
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
    /// What kind of flaws make it unreliable (inherited from its components and
    /// inputs).
    pub flaws: Vec<Flaw>,
    /// Remarks that do not change the status (components left out, caveats).
    pub notes: Vec<String>,
    /// The paper's value (comparison only).
    pub paper: Option<PaperValue>,
    /// For checks: the relation.
    pub relation: Option<String>,
    /// The estimates this one is computed from (derived quantities and checks).
    pub inputs: Vec<Key>,
    /// Choices its estimator declares it depends on besides those its selection records
    /// ([`super::choices`]): a regime rule that bounds its regions, say.
    pub reads: Vec<Choice>,
    /// Estimates whose values bound the regions it measures (not inputs: it does not
    /// inherit their status); it depends on what they depend on.
    pub bounds: Vec<Key>,
}

impl Estimate {
    /// A new estimate of `key` with its id's symbol, relation and kind, not yet
    /// estimated.
    #[must_use]
    pub fn new(key: impl Into<Key>, method: &str) -> Self {
        let key = key.into();
        let id = key.id;
        Estimate {
            key,
            symbol: id.symbol().to_string(),
            description: id.relation().to_string(),
            kind: id.kind(),
            value: None,
            fit_se: None,
            method: method.to_string(),
            parts: Vec::new(),
            status: Status::InsufficientData,
            reason: Some("not estimated".into()),
            flaws: Vec::new(),
            notes: Vec::new(),
            paper: id.paper(),
            relation: None,
            inputs: Vec::new(),
            reads: Vec::new(),
            bounds: Vec::new(),
        }
    }

    /// Declares a choice the estimate depends on that its selection does not record.
    pub fn depends_on(&mut self, choice: Choice) {
        if !self.reads.contains(&choice) {
            self.reads.push(choice);
        }
    }

    /// Declares an estimate whose value bounds the regions this one measures.
    pub fn bounded_by(&mut self, key: Key) {
        if !self.bounds.contains(&key) {
            self.bounds.push(key);
        }
    }

    /// Sets the value and its fit-based error (a non-finite value is no value).
    pub fn set(&mut self, value: f64, se: f64) {
        if value.is_finite() {
            self.value = Some(value);
            self.fit_se = se.is_finite().then_some(se);
            self.status = Status::Ok;
            self.reason = None;
        } else {
            self.insufficient("the estimate is not a finite number");
        }
    }

    /// Marks a value as not a result, with its flaws and the reason (appended to
    /// earlier ones).
    pub fn unreliable(&mut self, flaws: &[Flaw], why: &str) {
        if self.value.is_none() {
            return;
        }
        self.status = Status::Unreliable;
        for f in flaws {
            add_flaw(&mut self.flaws, *f);
        }
        self.reason = Some(match self.reason.take() {
            Some(r) => format!("{r}; {why}"),
            None => why.to_string(),
        });
    }

    /// No value, with the reason.
    pub fn insufficient(&mut self, why: &str) {
        self.value = None;
        self.fit_se = None;
        self.status = Status::InsufficientData;
        self.reason = Some(if why.is_empty() {
            "no data".to_string()
        } else {
            why.to_string()
        });
    }

    /// A remark that does not change the status.
    pub fn note(&mut self, what: String) {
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

/// All estimates of one data set.
#[derive(Debug, Clone, Serialize)]
pub struct Estimates {
    /// The estimates in a fixed order.
    pub items: Vec<Estimate>,
    /// The configuration used.
    pub config: AnalysisConfig,
    /// What every estimate measured, chosen on these data (replayed on replicas).
    #[serde(skip)]
    pub selection: Selection,
}

impl Estimates {
    /// The estimate with this key.
    #[must_use]
    pub fn get(&self, key: impl Into<Key>) -> Option<&Estimate> {
        find(&self.items, &key.into())
    }

    /// Its value.
    #[must_use]
    pub fn value(&self, key: impl Into<Key>) -> Option<f64> {
        self.get(key).and_then(|e| e.value)
    }

    /// The component of an estimate for a case and size.
    #[must_use]
    pub fn part(
        &self,
        key: impl Into<Key>,
        case: Option<&str>,
        size: Option<f64>,
    ) -> Option<&Part> {
        self.get(key)?.parts.iter().find(|p| matches(p, case, size))
    }
}

/// Whether a part is the component for `case` and `size`.
pub(crate) fn matches(p: &Part, case: Option<&str>, size: Option<f64>) -> bool {
    p.case.as_deref() == case
        && match (p.size, size) {
            (Some(a), Some(b)) => same(a, b),
            (None, None) => true,
            _ => false,
        }
}

/// The estimate with this key in a list.
#[must_use]
pub fn find<'a>(items: &'a [Estimate], key: &Key) -> Option<&'a Estimate> {
    items.iter().find(|e| &e.key == key)
}

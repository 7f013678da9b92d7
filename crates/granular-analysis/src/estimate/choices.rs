//! The choices an estimate's value depends on, read from what its estimator measured.
//!
//! An estimate's [`Selection`](super::Selection) spec records what it reads: the curves of its fits and
//! collapses (each a table of one coarse graining), the regime rules it evaluates
//! again on every data set (`t_c`, `t1`, the rise of `W_f`), and the estimates it is
//! computed from. Each of those reads depends on fixed choices, declared once here
//! beside the kind of read ([`Measure`], [`CurveRef`]): a rate table on the cluster
//! separator, the transition interval, the successor rule and the rates' intervals; a
//! crossing `t1` on the reference size `m_ref` and the `delta^2` level; and so on. An
//! estimator declares besides what its selection does not record
//! ([`super::Estimate::depends_on`], [`super::Estimate::bounded_by`]: the regime rule
//! or the estimate that bounds its regions). An estimate depends on the union over its
//! reads, its declarations, its inputs and its bounds ([`depends`]).
//!
//! The systematic errors ([`super::systematic`]) vary some of these choices (rule
//! variants change [`AnalysisConfig`] knobs, data variants the coarse graining); an
//! estimate that no variant moves names the choices it depends on that no variant
//! varies ([`Choice::varied_by_rules`], [`Choice::varied_by_data`]), so a systematic
//! error of zero is never silent. The list covers what the Selection records; the
//! rules that chose an estimate's points and regions on the full data (the fit-range
//! rule, the regime bounds of a collapse) enter through the kind of measurement only.

use std::collections::{BTreeMap, BTreeSet};

use granular_observe::table_id::TableId;
use serde::Serialize;

use super::id::Key;
use super::selection::{CollapseSpec, CurveRef, Measure, Pick, Rule, Term};
use super::types::Estimates;
use crate::data::text::short;
use crate::data::variants::Coarsening;
use crate::regime::series::{Qty, Source};
use crate::regime::{AnalysisConfig, CrossingRule, RiseRule, T1Rule};
use granular_observe::rates::Variant;

/// An analysis rule an estimate depends on: a knob of [`AnalysisConfig`], or a
/// constant of the regime rules.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Knob {
    /// The reference size `m_ref` (`reference_sizes`) a curve or a crossing is taken at.
    ReferenceSize,
    /// The definition of `t1`: where `sigma(m)` stays below `t1_level delta^2`, or
    /// the knee of `sigma` (`t1_level`, `t1_rule`).
    CrossoverRule,
    /// Compact clusters, `sigma / <u_c^2> < coherence_ratio` (`t_c`).
    CoherenceRatio,
    /// The definition of the rise time `t_f` of `W_f`: its onset (the minimum) or its
    /// midpoint (`rise_rule`).
    RiseRule,
    /// Fewest fragmentations behind a `W_f` (`min_events`).
    MinEvents,
    /// The points a mean enters with (`min_count`, `max_rel_err`).
    PointThresholds,
    /// The fit-range rule (`window`).
    FitWindow,
    /// Fewest overlapping points of a collapse (`min_overlap`).
    CollapseOverlap,
    /// The level of the Porod breakdown time `t_P` (a constant of the correlation
    /// estimates).
    BreakdownLevel,
    /// Where `t_P` is placed between its bracketing observation times
    /// (`breakdown_crossing`).
    BreakdownCrossing,
    /// What makes a window of sigma after `t1` flat, and how long "a while" is
    /// (`plateau_max_slope_se`, `plateau_min_octaves`).
    PlateauRule,
}

impl Knob {
    /// The [`AnalysisConfig`] fields (as `analysis.json` names them) that set it; none
    /// for a constant of the rules.
    #[must_use]
    pub fn fields(self) -> &'static [&'static str] {
        match self {
            Knob::ReferenceSize => &["reference_sizes"],
            Knob::CrossoverRule => &["t1_level", "t1_rule"],
            Knob::RiseRule => &["rise_rule"],
            Knob::BreakdownLevel => &[],
            Knob::BreakdownCrossing => &["breakdown_crossing"],
            Knob::CoherenceRatio => &["coherence_ratio"],
            Knob::MinEvents => &["min_events"],
            Knob::PointThresholds => &["min_count", "max_rel_err"],
            Knob::FitWindow => &["window"],
            Knob::CollapseOverlap => &["min_overlap"],
            Knob::PlateauRule => &["plateau_max_slope_se", "plateau_min_octaves"],
        }
    }

    /// What it is, with its value in `cfg`.
    #[must_use]
    pub fn label(self, cfg: &AnalysisConfig) -> String {
        match self {
            Knob::ReferenceSize => format!("the reference size m_ref = {}", short(cfg.m_ref())),
            Knob::CrossoverRule => match cfg.t1_rule {
                T1Rule::Threshold => format!(
                    "the definition of t1 (sigma < {} delta^2 for good)",
                    short(cfg.t1_level)
                ),
                T1Rule::Knee => "the definition of t1 (the knee of sigma)".into(),
            },
            Knob::CoherenceRatio => format!(
                "the compactness threshold sigma/<u_c^2> < {}",
                short(cfg.coherence_ratio)
            ),
            Knob::RiseRule => match cfg.rise_rule {
                RiseRule::Onset => "the definition of t_f (the onset of the rise of W_f)".into(),
                RiseRule::Midpoint => {
                    "the definition of t_f (the midpoint of the rise of W_f)".into()
                }
            },
            Knob::MinEvents => format!(
                "the {} fragmentations a W_f point needs",
                short(cfg.min_events)
            ),
            Knob::PointThresholds => format!(
                "the point thresholds (min_count = {}, max_rel_err = {})",
                short(cfg.min_count),
                short(cfg.max_rel_err)
            ),
            Knob::FitWindow => format!(
                "the fit-range rule (windows of >= {} points, slopes within {} sigma)",
                cfg.window.min_points,
                short(cfg.window.k_sigma)
            ),
            Knob::CollapseOverlap => format!(
                "the {} overlapping points a collapse needs",
                cfg.min_overlap
            ),
            Knob::BreakdownLevel => format!(
                "the level of t_P (L_phi above {} boxes)",
                short(super::correlations::BREAKDOWN_BOXES)
            ),
            Knob::BreakdownCrossing => match cfg.breakdown_crossing {
                CrossingRule::LogLog => {
                    "the placing of t_P between its observation times (log-log interpolation)"
                        .into()
                }
                CrossingRule::Before => {
                    "the placing of t_P between its observation times (the earlier)".into()
                }
                CrossingRule::After => {
                    "the placing of t_P between its observation times (the later)".into()
                }
            },
            Knob::PlateauRule => format!(
                "the flatness rule (a slope within 2 sigma of 0 with an error of at most {}, for at least {} octave(s))",
                short(cfg.plateau_max_slope_se),
                short(cfg.plateau_min_octaves)
            ),
        }
    }
}

/// A choice an estimate's value depends on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize)]
#[serde(tag = "kind", content = "name", rename_all = "snake_case")]
pub enum Choice {
    /// An analysis rule.
    Rule(Knob),
    /// A coarse-graining choice of the observer.
    CoarseGraining(Coarsening),
}

impl Choice {
    /// What it is, with its value in `cfg` where the analysis knows it.
    #[must_use]
    pub fn label(self, cfg: &AnalysisConfig) -> String {
        match self {
            Choice::Rule(k) => k.label(cfg),
            Choice::CoarseGraining(c) => c.label().to_string(),
        }
    }

    /// Whether one of `rules` (each the nominal configuration changed by one rule
    /// variant) changes a field that sets this choice.
    #[must_use]
    pub fn varied_by_rules(self, nominal: &AnalysisConfig, rules: &[AnalysisConfig]) -> bool {
        let Choice::Rule(k) = self else {
            return false;
        };
        let fields = |c: &AnalysisConfig| {
            let v = serde_json::to_value(c).unwrap_or_default();
            k.fields()
                .iter()
                .map(|f| v.get(*f).cloned())
                .collect::<Vec<_>>()
        };
        let base = fields(nominal);
        rules.iter().any(|c| fields(c) != base)
    }

    /// Whether one of the coarse-graining variants `data` varies this choice.
    #[must_use]
    pub fn varied_by_data(self, data: &[Variant]) -> bool {
        match self {
            Choice::CoarseGraining(c) => data.iter().any(|v| Coarsening::of(*v) == c),
            Choice::Rule(_) => false,
        }
    }
}

use Coarsening as C;

/// The coarse-graining choices of the clusters of one frame.
const CLUSTERS: [Coarsening; 2] = [C::BoxSize, C::Separator];
/// The coarse-graining choices of a transition rate.
const RATES: [Coarsening; 5] = [
    C::BoxSize,
    C::Separator,
    C::Interval,
    C::Successor,
    C::RateSampling,
];

/// The coarse-graining choices behind a curve.
fn curve_reads(curve: &CurveRef, out: &mut BTreeSet<Choice>) {
    let mut add = |cs: &[Coarsening]| out.extend(cs.iter().map(|c| Choice::CoarseGraining(*c)));
    match curve {
        CurveRef::Sized { qty, src, .. } => {
            add(if *qty == Qty::Frag { &RATES } else { &CLUSTERS });
            if matches!(src, Source::Bin(..)) {
                add(&[C::SizeBins]);
            }
        }
        CurveRef::System { table, .. } => match table {
            TableId::ClusterCount | TableId::LargestSize | TableId::LargestSigma => add(&CLUSTERS),
            _ => {}
        },
        CurveRef::Distribution { .. } => {
            add(&CLUSTERS);
            add(&[C::SizeBins]);
        }
        CurveRef::CorrLength { .. } => add(&[C::CorrelationGrid]),
    }
}

/// Whether a single curve is taken at one of the reference sizes.
fn at_reference(pick: &Pick, cfg: &AnalysisConfig) -> bool {
    let CurveRef::Sized { src, .. } = &pick.curve else {
        return false;
    };
    cfg.reference_sizes.iter().any(|&m| match *src {
        Source::Exact(x) => crate::data::same(x, m),
        Source::Bin(lo, hi) => lo <= m && m <= hi,
    })
}

/// The choices one measurement reads, and the estimates it takes values from.
fn measure_reads(m: &Measure, cfg: &AnalysisConfig, out: &mut BTreeSet<Choice>) -> Vec<Key> {
    let rule =
        |k: &[Knob], out: &mut BTreeSet<Choice>| out.extend(k.iter().map(|k| Choice::Rule(*k)));
    let single = |p: &Pick, out: &mut BTreeSet<Choice>| {
        curve_reads(&p.curve, out);
        rule(&[Knob::PointThresholds], out);
        if at_reference(p, cfg) {
            rule(&[Knob::ReferenceSize], out);
        }
    };
    match m {
        Measure::Slope { pick, .. } => {
            single(pick, out);
            rule(&[Knob::FitWindow], out);
        }
        Measure::SlopeChange { later, earlier } => {
            single(later, out);
            single(earlier, out);
            rule(&[Knob::FitWindow], out);
        }
        Measure::LogRatio { num, den } => {
            single(num, out);
            single(den, out);
        }
        // points chosen by a window rule (a fit's window, a flat window after t1)
        Measure::Level { pick, .. }
        | Measure::Corrected { pick, .. }
        | Measure::CorrectedLevel { pick, .. } => {
            single(pick, out);
            rule(&[Knob::FitWindow], out);
        }
        Measure::AcrossCases { points } => {
            for (_, pick) in points {
                single(pick, out);
            }
        }
        Measure::Rise { pick } => {
            single(pick, out);
            rule(&[Knob::RiseRule, Knob::MinEvents], out);
        }
        Measure::Quality { spec } | Measure::Collapse { spec, .. } => {
            return collapse_reads(spec, out);
        }
        Measure::Coherence { src, .. } | Measure::Crossover { src, .. } => {
            let q = if matches!(m, Measure::Coherence { .. }) {
                Knob::CoherenceRatio
            } else {
                Knob::CrossoverRule
            };
            rule(&[q, Knob::ReferenceSize, Knob::PointThresholds], out);
            out.extend(CLUSTERS.iter().map(|c| Choice::CoarseGraining(*c)));
            if matches!(src, Source::Bin(..)) {
                out.insert(Choice::CoarseGraining(C::SizeBins));
            }
        }
        Measure::LineThrough { points } => return points.iter().map(|p| p.1.clone()).collect(),
        Measure::Correlation(_) => {
            out.insert(Choice::CoarseGraining(C::CorrelationGrid));
        }
    }
    Vec::new()
}

fn collapse_reads(spec: &CollapseSpec, out: &mut BTreeSet<Choice>) -> Vec<Key> {
    for (_, _, pick) in &spec.curves {
        curve_reads(&pick.curve, out);
    }
    out.insert(Choice::Rule(Knob::PointThresholds));
    out.insert(Choice::Rule(Knob::CollapseOverlap));
    [spec.gx.constant, spec.gy.constant]
        .into_iter()
        .filter_map(|t| match t {
            Term::Of(id, _) => Some(Key::from(id)),
            Term::Fixed(_) => None,
        })
        .collect()
}

/// The choices every estimate of `est` depends on: what its spec reads, what its
/// estimator declares, and what the estimates it is computed from or bounded by depend
/// on.
#[must_use]
pub fn depends(est: &Estimates) -> BTreeMap<Key, BTreeSet<Choice>> {
    let cfg = &est.config;
    let mut all: BTreeMap<Key, BTreeSet<Choice>> = BTreeMap::new();
    for spec in &est.selection.specs {
        let mut own = BTreeSet::new();
        let mut inputs: Vec<Key> = Vec::new();
        if let Some(e) = est.get(spec.key.clone()) {
            own.extend(e.reads.iter().copied());
            inputs.extend(e.inputs.iter().chain(&e.bounds).cloned());
        }
        match &spec.rule {
            Rule::Combine(parts) => {
                for c in parts {
                    inputs.extend(measure_reads(&c.measure, cfg, &mut own));
                }
            }
            Rule::Derived { inputs: i, .. } => inputs.extend(i.iter().cloned()),
            Rule::Nothing => {}
        }
        for k in &inputs {
            if let Some(d) = all.get(k) {
                own.extend(d.iter().copied());
            }
        }
        all.insert(spec.key.clone(), own);
    }
    all
}

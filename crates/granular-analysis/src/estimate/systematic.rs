//! Systematic errors: how far an estimate moves when a rule that chooses its data, or
//! a coarse-graining choice that makes its data, is set to another reasonable value.
//!
//! Every estimate is made again on the full data under each [`ALTERNATIVE_RULES`] entry, one
//! knob at a time (fit-range rule, transient threshold, collapse span, size limits,
//! the margins of the small-m and large-m regions, the definitions of the crossover
//! times `t1` and `t_f` and the reference size `m_ref`, the placing of the Porod time
//! `t_P` between its observation times), and on each coarse-graining
//! variant the study measured ([`StudyData::variant`]: another cluster separator,
//! transition interval, successor rule, or the rates at the observation times only).
//! The systematic error is the largest shift from the nominal value among all of them
//! that give a value; the record keeps the shift under every choice, rule and coarse
//! graining apart ([`Shift`]). The shifts include some statistical noise (different
//! points enter), so the systematic error is, if anything, an overestimate. No variant
//! is chosen by its result. The coarse-graining variants need the full data only: one
//! pass each, no replicas.
//!
//! An estimate that no variant moves says which choices it depends on that no variant
//! varies ([`Systematic::unvaried`], from what its estimator reads:
//! [`super::choices`]).

use std::collections::BTreeMap;

use rayon::prelude::*;
use serde::Serialize;

use super::choices::{Choice, depends};
use super::id::Key;
use super::{Estimates, estimate_with};
use crate::data::StudyData;
use crate::regime::AnalysisConfig;

/// One alternative rule.
#[derive(Debug, Clone, Copy)]
pub struct AlternativeRule {
    /// What changes, for the report.
    pub name: &'static str,
    /// The change.
    pub apply: fn(&mut AnalysisConfig),
}

/// The alternative rules, each a factor of about 1.5-2 around the default.
pub const ALTERNATIVE_RULES: [AlternativeRule; 26] = [
    AlternativeRule {
        name: "fit windows of at least 6 points (4)",
        apply: |c| c.window.min_points = 6,
    },
    AlternativeRule {
        name: "local slopes within 1.5 sigma (2)",
        apply: |c| c.window.k_sigma = 1.5,
    },
    AlternativeRule {
        name: "local slopes within 3 sigma (2)",
        apply: |c| c.window.k_sigma = 3.0,
    },
    AlternativeRule {
        name: "compact when sigma < <u_c^2>/4 (/2)",
        apply: |c| c.coherence_ratio = 0.25,
    },
    AlternativeRule {
        name: "compact when sigma < <u_c^2> (/2)",
        apply: |c| c.coherence_ratio = 1.0,
    },
    AlternativeRule {
        name: "sigma collapses up to 4 t1 (8)",
        apply: |c| c.sigma_collapse_span = 4.0,
    },
    AlternativeRule {
        name: "sigma collapses up to 16 t1 (8)",
        apply: |c| c.sigma_collapse_span = 16.0,
    },
    AlternativeRule {
        name: "collapses over sizes from m = 3 (5)",
        apply: |c| c.min_collapse_size = 3.0,
    },
    AlternativeRule {
        name: "collapses over sizes from m = 10 (5)",
        apply: |c| c.min_collapse_size = 10.0,
    },
    AlternativeRule {
        name: "sizes at least 1.2 apart (1.4)",
        apply: |c| c.size_ratio = 1.2,
    },
    AlternativeRule {
        name: "small-m region m < m*/1.5 (m*/2)",
        apply: |c| c.small_m_margin = 1.5,
    },
    AlternativeRule {
        name: "small-m region m < m*/3 (m*/2)",
        apply: |c| c.small_m_margin = 3.0,
    },
    AlternativeRule {
        name: "fragmentation excess 1.5x sticky (2x)",
        apply: |c| c.excess_factor = 1.5,
    },
    AlternativeRule {
        name: "fragmentation excess 3x sticky (2x)",
        apply: |c| c.excess_factor = 3.0,
    },
    AlternativeRule {
        name: "large-m region m > 1.5 m* (2 m*)",
        apply: |c| c.large_m_margin = 1.5,
    },
    AlternativeRule {
        name: "large-m region m > 3 m* (2 m*)",
        apply: |c| c.large_m_margin = 3.0,
    },
    AlternativeRule {
        name: "velocity cusp fitted to r = L_v/4 (L_v/2)",
        apply: |c| c.velocity_cusp_span = 0.25,
    },
    AlternativeRule {
        name: "velocity cusp fitted to r = L_v (L_v/2)",
        apply: |c| c.velocity_cusp_span = 1.0,
    },
    AlternativeRule {
        name: "t1 where sigma stays below delta^2/3 (delta^2)",
        apply: |c| c.t1_level = 1.0 / 3.0,
    },
    AlternativeRule {
        name: "t1 where sigma stays below 3 delta^2 (delta^2)",
        apply: |c| c.t1_level = 3.0,
    },
    AlternativeRule {
        name: "t1 at the knee of sigma (the threshold crossing)",
        apply: |c| c.t1_rule = crate::regime::T1Rule::Knee,
    },
    AlternativeRule {
        name: "reference size m_ref = 10 (19)",
        apply: |c| c.reference_sizes.iter_mut().take(1).for_each(|m| *m = 10.0),
    },
    AlternativeRule {
        name: "reference size m_ref = 38 (19)",
        apply: |c| c.reference_sizes.iter_mut().take(1).for_each(|m| *m = 38.0),
    },
    AlternativeRule {
        name: "t_f at the midpoint of the rise of W_f (its onset)",
        apply: |c| c.rise_rule = crate::regime::RiseRule::Midpoint,
    },
    AlternativeRule {
        name: "t_P at the last observation below its level (log-log interpolated)",
        apply: |c| c.breakdown_crossing = crate::regime::CrossingRule::Before,
    },
    AlternativeRule {
        name: "t_P at the first observation above its level for good (log-log interpolated)",
        apply: |c| c.breakdown_crossing = crate::regime::CrossingRule::After,
    },
];

/// The crossover times an alternative rule defines another way, each with a label of
/// its definition under the rule (read off the knobs the rule changes): the level,
/// rule and reference size of `t1`; the reference size and compactness ratio of `t_c`;
/// the rise rule and reference size of `t_f`; the placing of `t_P` in its bracket.
#[must_use]
pub fn definitions(rule: &AlternativeRule) -> Vec<(super::EstimateId, String)> {
    use super::EstimateId as I;
    use crate::data::text::short;
    let nominal = AnalysisConfig::default();
    let mut c = nominal.clone();
    (rule.apply)(&mut c);
    let mut out = Vec::new();
    if c.t1_level != nominal.t1_level {
        out.push((I::T1, format!("sigma = {} delta^2", short(c.t1_level))));
    }
    if c.t1_rule != nominal.t1_rule {
        out.push((I::T1, "knee".to_string()));
    }
    if c.coherence_ratio != nominal.coherence_ratio {
        let ratio = format!("sigma = {} <u_c^2>", short(c.coherence_ratio));
        out.push((I::TC, ratio));
    }
    if c.m_ref() != nominal.m_ref() {
        let m = format!("m_ref = {}", short(c.m_ref()));
        out.extend([I::TC, I::T1, I::TF].map(|id| (id, m.clone())));
    }
    if c.rise_rule != nominal.rise_rule {
        out.push((I::TF, "midpoint of the rise".to_string()));
    }
    if c.breakdown_crossing != nominal.breakdown_crossing {
        let end = match c.breakdown_crossing {
            crate::regime::CrossingRule::Before => "bracket start",
            crate::regime::CrossingRule::After => "bracket end",
            crate::regime::CrossingRule::LogLog => "log-log",
        };
        out.push((I::POROD_BREAKDOWN, end.to_string()));
    }
    out
}

/// The nominal definition of a crossover time, in the words of [`definitions`].
#[must_use]
pub fn nominal_definition(id: super::EstimateId) -> Option<String> {
    use super::EstimateId as I;
    let c = AnalysisConfig::default();
    let m = crate::data::text::short(c.m_ref());
    let ratio = crate::data::text::short(c.coherence_ratio);
    [
        (I::TC, format!("sigma = {ratio} <u_c^2>, m_ref = {m}")),
        (I::T1, format!("sigma = delta^2, m_ref = {m}")),
        (I::TF, format!("onset (minimum of W_f), m_ref = {m}")),
        (I::POROD_BREAKDOWN, "log-log in its bracket".to_string()),
    ]
    .into_iter()
    .find_map(|(i, words)| (i == id).then_some(words))
}

/// What kind of alternative an estimate was made again under.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ChoiceKind {
    /// An alternative analysis rule ([`ALTERNATIVE_RULES`]), on the same tables.
    Rule,
    /// A coarse-graining variant the study measured: other tables of the same
    /// realizations.
    CoarseGraining,
}

/// The shift of an estimate under one alternative.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Shift {
    /// The alternative: a rule variant's description, or a coarse-graining variant's
    /// name (`separator_2`, `dt_2`, ...).
    pub choice: String,
    /// Which kind it is.
    pub kind: ChoiceKind,
    /// Its value minus the nominal value.
    pub shift: f64,
}

/// The systematic error of one estimate.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Systematic {
    /// The estimate.
    pub id: Key,
    /// The largest shift from the nominal value (in magnitude).
    pub shift: Option<f64>,
    /// The variant that made it.
    pub by: Option<String>,
    /// Variants that gave a value.
    pub variants: usize,
    /// The shift under every alternative that gave a value, rules first, then the
    /// coarse-graining variants, each in its list's order.
    pub shifts: Vec<Shift>,
    /// Every choice the estimate depends on ([`super::choices::depends`]).
    pub depends: Vec<Choice>,
    /// The choices of [`Systematic::depends`] that no variant varies.
    pub unvaried: Vec<Choice>,
}

impl Systematic {
    /// The largest shift (in magnitude) of one kind, with its choice.
    #[must_use]
    pub fn largest(&self, kind: ChoiceKind) -> Option<&Shift> {
        self.shifts
            .iter()
            .filter(|s| s.kind == kind)
            .max_by(|a, b| a.shift.abs().total_cmp(&b.shift.abs()))
    }
}

/// The values of every estimate under one alternative.
struct Alternative {
    choice: String,
    kind: ChoiceKind,
    values: BTreeMap<Key, f64>,
}

impl Alternative {
    fn of(choice: String, kind: ChoiceKind, e: &Estimates) -> Self {
        let values = (e.items.iter())
            .filter_map(|x| Some((x.key.clone(), x.value?)))
            .collect();
        Alternative {
            choice,
            kind,
            values,
        }
    }
}

/// The systematic errors of the estimates `est` (made on `data` with `cfg`): every
/// estimate again under each rule variant and on each coarse-graining variant of
/// `data`.
#[must_use]
pub fn systematics(data: &StudyData, cfg: &AnalysisConfig, est: &Estimates) -> Vec<Systematic> {
    let rules: Vec<AnalysisConfig> = ALTERNATIVE_RULES
        .iter()
        .map(|v| {
            let mut c = cfg.clone();
            (v.apply)(&mut c);
            c
        })
        .collect();
    // every alternative is an independent pass over the same data: in parallel, in
    // their order (the result does not depend on the number of threads)
    let mut alts: Vec<Alternative> = (ALTERNATIVE_RULES.par_iter().zip(rules.par_iter()))
        .map(|(v, c)| Alternative::of(v.name.into(), ChoiceKind::Rule, &estimate_with(data, c)))
        .collect();
    let coarse = data.variants();
    alts.par_extend(coarse.par_iter().map(|v| {
        let e = estimate_with(&data.variant(*v), cfg);
        Alternative::of(v.name(), ChoiceKind::CoarseGraining, &e)
    }));
    let deps = depends(est);
    est.items
        .iter()
        .map(|e| {
            let shifts: Vec<Shift> = alts
                .iter()
                .filter_map(|a| {
                    let shift = a.values.get(&e.key)? - e.value?;
                    shift.is_finite().then(|| Shift {
                        choice: a.choice.clone(),
                        kind: a.kind,
                        shift,
                    })
                })
                .collect();
            let max = shifts
                .iter()
                .max_by(|a, b| a.shift.abs().total_cmp(&b.shift.abs()));
            let depends: Vec<Choice> = deps
                .get(&e.key)
                .map_or_else(Vec::new, |d| d.iter().copied().collect());
            let unvaried = (depends.iter().copied())
                .filter(|c| !c.varied_by_rules(cfg, &rules) && !c.varied_by_data(&coarse))
                .collect();
            Systematic {
                id: e.key.clone(),
                shift: max.map(|m| m.shift.abs()),
                // a zero shift names no variant: none moved the estimate
                by: max.filter(|m| m.shift != 0.0).map(|m| m.choice.clone()),
                variants: shifts.len(),
                shifts,
                depends,
                unvaried,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::estimate::EstimateId as I;

    fn of(id: I) -> Vec<String> {
        (ALTERNATIVE_RULES.iter())
            .flat_map(definitions)
            .filter(|(of, _)| *of == id)
            .map(|(_, words)| words)
            .collect()
    }

    #[test]
    fn every_crossover_time_has_its_other_definitions_among_the_rules() {
        assert_eq!(
            of(I::T1),
            [
                "sigma = 0.3333 delta^2",
                "sigma = 3 delta^2",
                "knee",
                "m_ref = 10",
                "m_ref = 38"
            ]
        );
        assert_eq!(
            of(I::TF),
            ["m_ref = 10", "m_ref = 38", "midpoint of the rise"]
        );
        assert_eq!(of(I::POROD_BREAKDOWN), ["bracket start", "bracket end"]);
        assert_eq!(of(I::TC).len(), 4);
        // a rule that defines no crossover time another way
        assert!(definitions(&ALTERNATIVE_RULES[0]).is_empty());
        assert_eq!(
            nominal_definition(I::T1).as_deref(),
            Some("sigma = delta^2, m_ref = 19")
        );
        assert_eq!(nominal_definition(I::ETA), None);
    }
}

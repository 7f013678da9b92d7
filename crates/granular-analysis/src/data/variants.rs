//! The coarse-graining variants of a study (SPEC §8, `docs/run-directory.md`,
//! "Coarse-graining variants"): each case's tables under another cluster separator,
//! transition interval, successor rule or rate sampling, measured in the same
//! realizations as the nominal tables.
//!
//! A case holds the tables of each variant it was observed with ([`VariantTables`]:
//! the rate tables for every variant, the cluster tables too for a separator
//! variant). [`StudyData::variant`] turns a study into the study of one variant: every
//! case's tables replaced by that variant's where it has them, so every estimator runs
//! on it unchanged (the systematic errors of [`crate::estimate::systematic`] do). A
//! variant's name is the observer's ([`Variant::name`]): the directory
//! `tables/<case>/variants/<name>/`.
//!
//! ```
//! use granular_analysis::data::{CaseData, StudyData, VariantTables};
//! use granular_core::restitution::Law;
//! use granular_observe::rates::Variant;
//! let law = Law::Step { r0: 0.1, delta: 0.004 };
//! let mut case = CaseData::empty("delta_0.004", law);
//! case.variants.push(VariantTables {
//!     variant: Variant::Dt(2.0),
//!     tables: CaseData::empty("delta_0.004", law),
//! });
//! let data = StudyData { cases: vec![case], dt: Some(1.0), schedule_dt: Some(1.0) };
//! assert_eq!(data.variants(), [Variant::Dt(2.0)]);
//! let v = data.variant(Variant::Dt(2.0));
//! assert_eq!(v.dt, Some(2.0)); // the rates are per unit time of the variant's interval
//! assert!(v.cases[0].variants.is_empty());
//! ```

use granular_observe::clusters::SuccessorRule;
use granular_observe::rates::Variant;

use super::text::short;
use super::{CaseData, StudyData};

/// One variant's tables of one case: a [`CaseData`] whose only tables are those the
/// variant measures (the rate tables; for a separator variant the cluster tables too).
#[derive(Debug, Clone, PartialEq)]
pub struct VariantTables {
    /// The coarse-graining choice.
    pub variant: Variant,
    /// Its tables (the case's name and law).
    pub tables: CaseData,
}

/// The coarse-graining choice a variant changes, for reports.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Coarsening {
    /// The boxes' size (`L / B`).
    BoxSize,
    /// How many empty boxes separate two clusters.
    Separator,
    /// The transition interval `dt`.
    Interval,
    /// The successor rule.
    Successor,
    /// Which intervals of a row the rates average.
    RateSampling,
    /// The logarithmic size bins of the binned tables.
    SizeBins,
    /// The grid of the correlation functions (boxes, lags, bins).
    CorrelationGrid,
}

impl Coarsening {
    /// What the choice is, with its nominal value where it has one.
    #[must_use]
    pub fn label(self) -> &'static str {
        match self {
            Coarsening::BoxSize => "the box size L/B",
            Coarsening::Separator => "the cluster separator (one empty box)",
            Coarsening::Interval => "the transition interval dt",
            Coarsening::Successor => "the successor rule (most particles)",
            Coarsening::RateSampling => "the rates' intervals (every interval of a row)",
            Coarsening::SizeBins => "the logarithmic size bins",
            Coarsening::CorrelationGrid => "the correlation grid",
        }
    }

    /// The choice `variant` changes.
    #[must_use]
    pub fn of(variant: Variant) -> Coarsening {
        match variant {
            Variant::Separator(_) => Coarsening::Separator,
            Variant::Dt(_) => Coarsening::Interval,
            Variant::Successor(_) => Coarsening::Successor,
            Variant::PointRates => Coarsening::RateSampling,
        }
    }
}

/// What `variant` changes, against the nominal choice (`dt` the nominal interval).
#[must_use]
pub fn describe(variant: Variant, dt: Option<f64>) -> String {
    let nominal = dt.map_or_else(String::new, |d| format!(" ({})", short(d)));
    match variant {
        Variant::Separator(s) => format!(
            "clusters separated by {} or more empty boxes (1)",
            s.empty_boxes()
        ),
        Variant::Dt(d) => format!("transition interval dt = {}{nominal}", short(d)),
        Variant::Successor(SuccessorRule::CentreOfMass) => {
            "successor: the cluster holding the centre of mass (most particles)".into()
        }
        Variant::Successor(SuccessorRule::MostParticles) => {
            "successor: the cluster holding most particles".into()
        }
        Variant::PointRates => {
            "rates from the first interval of each row only (every interval up to the next base time)"
                .into()
        }
    }
}

impl CaseData {
    /// This case's tables under `variant`, if it was observed with it.
    #[must_use]
    pub fn variant_tables(&self, variant: Variant) -> Option<&CaseData> {
        self.variants
            .iter()
            .find(|v| v.variant == variant)
            .map(|v| &v.tables)
    }

    /// The case under `variant`: its rate tables replaced by the variant's, and for a
    /// separator variant its cluster tables too; the rest (energy, collisions,
    /// aggregates, correlations) as they are. A case the variant was not measured on
    /// has none of the tables the variant would replace (not the nominal ones: an
    /// estimate on them would show no shift where nothing was measured). The result
    /// has no variants of its own.
    #[must_use]
    pub fn with_variant(&self, variant: Variant) -> CaseData {
        let mut c = self.clone();
        c.variants = Vec::new();
        let empty = CaseData::empty(&self.name, self.law);
        let v = self.variant_tables(variant).unwrap_or(&empty);
        c.transitions.clone_from(&v.transitions);
        c.fragmentation.clone_from(&v.fragmentation);
        c.split.clone_from(&v.split);
        c.fragmentation_binned.clone_from(&v.fragmentation_binned);
        c.split_binned.clone_from(&v.split_binned);
        if variant.clusters().is_some() {
            c.cluster_count.clone_from(&v.cluster_count);
            c.largest_size.clone_from(&v.largest_size);
            c.largest_sigma.clone_from(&v.largest_sigma);
            c.cluster_number.clone_from(&v.cluster_number);
            c.sigma.clone_from(&v.sigma);
            c.uc2.clone_from(&v.uc2);
            c.cluster_number_binned.clone_from(&v.cluster_number_binned);
            c.sigma_binned.clone_from(&v.sigma_binned);
            c.uc2_binned.clone_from(&v.uc2_binned);
        }
        c
    }
}

impl StudyData {
    /// The variants any case was observed with, in the order of the first case that
    /// has each.
    #[must_use]
    pub fn variants(&self) -> Vec<Variant> {
        let mut out: Vec<Variant> = Vec::new();
        for v in self.cases.iter().flat_map(|c| &c.variants) {
            if !out.contains(&v.variant) {
                out.push(v.variant);
            }
        }
        out
    }

    /// The study under `variant`: every case [`CaseData::with_variant`], and for an
    /// interval variant its `dt` (a rate is per unit time of its interval, and the
    /// fragmentations behind a rate are `W_f dt` times the clusters seen). The
    /// schedule's `t + dt` partners stay those of the nominal interval.
    #[must_use]
    pub fn variant(&self, variant: Variant) -> StudyData {
        let dt = match variant {
            Variant::Dt(d) => Some(d),
            _ => self.dt,
        };
        StudyData {
            cases: self.cases.iter().map(|c| c.with_variant(variant)).collect(),
            dt,
            schedule_dt: self.partner_dt(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data::{Sample, SizeRow, SizeTable, TimeSeries};
    use granular_core::restitution::Law;
    use granular_observe::clusters::Separator;

    const LAW: Law = Law::Step {
        r0: 0.1,
        delta: 0.004,
    };

    fn sizes(value: f64) -> SizeTable {
        SizeTable {
            rows: vec![SizeRow {
                t: 16.0,
                m: 19.0,
                mean: value,
                stderr: 0.1,
                count: 10.0,
                span: Some((16.0, 18.0)),
            }],
        }
    }

    fn series(value: f64) -> TimeSeries {
        TimeSeries {
            samples: vec![Sample {
                x: 16.0,
                mean: value,
                stderr: 0.1,
                count: 10.0,
            }],
        }
    }

    /// A case whose every table holds `value`, with the given variants.
    fn case(value: f64, variants: Vec<VariantTables>) -> CaseData {
        let mut c = CaseData::empty("delta_0.004", LAW);
        c.energy = Some(series(value));
        c.cluster_count = Some(series(value));
        c.largest_size = Some(series(value));
        c.sigma = Some(sizes(value));
        c.cluster_number = Some(sizes(value));
        c.fragmentation = Some(sizes(value));
        c.split = Some(sizes(value));
        c.variants = variants;
        c
    }

    fn tables(value: f64, clusters: bool) -> CaseData {
        let mut c = CaseData::empty("delta_0.004", LAW);
        c.fragmentation = Some(sizes(value));
        c.split = Some(sizes(value));
        if clusters {
            c.cluster_count = Some(series(value));
            c.largest_size = Some(series(value));
            c.sigma = Some(sizes(value));
            c.cluster_number = Some(sizes(value));
        }
        c
    }

    #[test]
    fn a_variant_study_takes_exactly_that_variants_tables() {
        let sep = Variant::Separator(Separator::TWO);
        let dt = Variant::Dt(4.0);
        let data = StudyData {
            cases: vec![case(
                1.0,
                vec![
                    VariantTables {
                        variant: sep,
                        tables: tables(2.0, true),
                    },
                    VariantTables {
                        variant: dt,
                        tables: tables(3.0, false),
                    },
                ],
            )],
            dt: Some(1.0),
            schedule_dt: Some(1.0),
        };
        assert_eq!(data.variants(), [sep, dt]);
        let mean = |t: &Option<SizeTable>| t.as_ref().map(|t| t.rows[0].mean);
        let level = |t: &Option<TimeSeries>| t.as_ref().map(|t| t.samples[0].mean);
        // the separator variant: its rates and its clusters, the energy as it was
        let s = data.variant(sep);
        let c = &s.cases[0];
        assert_eq!(mean(&c.fragmentation), Some(2.0));
        assert_eq!(mean(&c.split), Some(2.0));
        assert_eq!(mean(&c.sigma), Some(2.0));
        assert_eq!(mean(&c.cluster_number), Some(2.0));
        assert_eq!(level(&c.cluster_count), Some(2.0));
        assert_eq!(level(&c.largest_size), Some(2.0));
        assert_eq!(level(&c.energy), Some(1.0));
        // tables the variant lacks are the variant's (absent), not the nominal ones
        assert_eq!(c.uc2, None);
        assert_eq!(s.dt, Some(1.0));
        assert!(c.variants.is_empty());
        // the interval variant: its rates at its own dt, the nominal clusters
        let d = data.variant(dt);
        let c = &d.cases[0];
        assert_eq!(mean(&c.fragmentation), Some(3.0));
        assert_eq!(mean(&c.split), Some(3.0));
        assert_eq!(mean(&c.sigma), Some(1.0));
        assert_eq!(level(&c.cluster_count), Some(1.0));
        assert_eq!((d.dt, d.schedule_dt), (Some(4.0), Some(1.0)));
        // a variant the case was not measured with: no rates, not the nominal ones
        let none = data.variant(Variant::PointRates);
        assert_eq!(mean(&none.cases[0].fragmentation), None);
        assert_eq!(mean(&none.cases[0].sigma), Some(1.0));
        assert!(none.cases[0].variants.is_empty());
    }
}

//! The data layer: a run directory read into typed tables, the bottom of the analysis.
//!
//! A run directory holds `manifest.json`, `state/<case>.acc` and `tables/<case>/*.csv`
//! (`docs/run-directory.md`). [`Dataset`] reads one through the one reader of run
//! directories (`granular_ensemble::saved::SavedRun`): the full tables of every case
//! ([`StudyData`] of [`CaseData`]) and, from the accumulator states, its jackknife
//! replicas. The modules:
//!
//! | module | what |
//! | --- | --- |
//! | [`tables`] | typed tables: [`Curve`], [`TimeSeries`], [`SizeTable`], [`BinnedTable`], [`TransitionTable`] |
//! | [`correlations`] | typed correlation tables (`C(r,t)`, `S(k,t)`, `P(rho)`, distances, run lengths) |
//! | [`read`] | a case's typed tables from numeric tables (files or memory) |
//! | [`dataset`] | [`Dataset`]: a run directory with its jackknife replicas |
//! | [`families`] | families of cases that differ only in `delta` |
//! | [`variants`] | the coarse-graining variants' tables; a study under one variant |
//! | [`text`] | numbers as text (reports, family names) |
//!
//! A missing table file is not an error (the field is `None`, and the analyses that
//! need it say so); a table that exists but cannot be parsed, or lacks a column, is.
//!
//! ```
//! use granular_analysis::data::CaseData;
//! use granular_core::restitution::Law;
//! let case = CaseData::empty("delta_0.004", Law::Step { r0: 0.1, delta: 0.004 });
//! assert_eq!(case.delta(), Some(0.004));
//! assert!(case.tables().is_empty());
//! ```

pub mod correlations;
pub mod dataset;
pub mod families;
pub mod read;
pub mod tables;
pub mod text;
pub mod variants;

use granular_core::restitution::Law;
use granular_ensemble::config::ContactScale;
use granular_observe::table_id::TableId;

pub use dataset::Dataset;
pub use families::CaseFamily;
pub use tables::{
    BinRow, BinnedTable, Curve, Sample, SizeRow, SizeTable, TimeSeries, TransitionRow,
    TransitionTable, same,
};
pub use variants::VariantTables;

use tables::distinct;

/// All tables of one case, typed. A table the run did not write is `None`.
#[derive(Debug, Clone, PartialEq)]
pub struct CaseData {
    /// Case name (`delta_0.004`).
    pub name: String,
    /// Its restitution law.
    pub law: Law,
    /// The soft contact the law was made from (soft and tabulated cases given by
    /// `chi` and `delta`).
    pub contact: Option<ContactScale>,
    /// Its number of particles `N`, when the run says it (every run directory's study
    /// does; data built by hand may not).
    pub particles: Option<u64>,
    /// `E(t)`.
    pub energy: Option<TimeSeries>,
    /// Cumulative collisions per realization.
    pub collisions_total: Option<TimeSeries>,
    /// Cumulative elastic collisions.
    pub collisions_elastic: Option<TimeSeries>,
    /// Cumulative inelastic collisions.
    pub collisions_inelastic: Option<TimeSeries>,
    /// Clusters per box.
    pub cluster_count: Option<TimeSeries>,
    /// `N(m,t)`.
    pub cluster_number: Option<SizeTable>,
    /// `<sigma>(m,t)`.
    pub sigma: Option<SizeTable>,
    /// `<u_c^2>(m,t)`.
    pub uc2: Option<SizeTable>,
    /// `M_max(t)`.
    pub largest_size: Option<TimeSeries>,
    /// `sigma_max(t)`.
    pub largest_sigma: Option<TimeSeries>,
    /// `W(m -> m'; t)`.
    pub transitions: Option<TransitionTable>,
    /// `W_f(m,t)`.
    pub fragmentation: Option<SizeTable>,
    /// Split fraction.
    pub split: Option<SizeTable>,
    /// `N(m,t)` per unit `m` in logarithmic bins.
    pub cluster_number_binned: Option<BinnedTable>,
    /// `<sigma>` per bin.
    pub sigma_binned: Option<BinnedTable>,
    /// `<u_c^2>` per bin.
    pub uc2_binned: Option<BinnedTable>,
    /// `W_f` per bin.
    pub fragmentation_binned: Option<BinnedTable>,
    /// Split fraction per bin.
    pub split_binned: Option<BinnedTable>,
    /// Sticky gas: aggregates per unit length.
    pub aggregate_density: Option<TimeSeries>,
    /// Sticky gas: `N(M,t)` of aggregates (the `mass` column is read as `m`).
    pub aggregate_number: Option<SizeTable>,
    /// Sticky gas: `N(M,t)` per unit mass in bins.
    pub aggregate_number_binned: Option<BinnedTable>,
    /// Correlation functions, structure factors and their distributions
    /// ([`crate::data::correlations`]), for a study that measures them.
    pub correlations: Option<crate::data::correlations::CorrelationData>,
    /// The correlation tables of each further grid of the study (`correlations.boxes` a
    /// list), in its order; empty with one grid.
    pub correlation_grids: Vec<crate::data::correlations::GridData>,
    /// The tables of each coarse-graining variant the case was observed with
    /// ([`variants`]), in the study's order.
    pub variants: Vec<VariantTables>,
}

impl CaseData {
    /// A case with no tables.
    #[must_use]
    pub fn empty(name: &str, law: Law) -> Self {
        CaseData {
            name: name.to_string(),
            law,
            contact: None,
            particles: None,
            energy: None,
            collisions_total: None,
            collisions_elastic: None,
            collisions_inelastic: None,
            cluster_count: None,
            cluster_number: None,
            sigma: None,
            uc2: None,
            largest_size: None,
            largest_sigma: None,
            transitions: None,
            fragmentation: None,
            split: None,
            cluster_number_binned: None,
            sigma_binned: None,
            uc2_binned: None,
            fragmentation_binned: None,
            split_binned: None,
            aggregate_density: None,
            aggregate_number: None,
            aggregate_number_binned: None,
            correlations: None,
            correlation_grids: Vec::new(),
            variants: Vec::new(),
        }
    }

    /// The velocity scale `delta` of a step, smooth or soft law, or of the soft contact
    /// a tabulated law measures; `None` for the others.
    #[must_use]
    pub fn delta(&self) -> Option<f64> {
        match self.law {
            Law::Step { delta, .. } | Law::Smooth { delta, .. } => Some(delta),
            Law::Soft(s) => self.contact.map(|c| c.delta).or_else(|| s.delta()),
            Law::Tabulated(_) => self.contact.map(|c| c.delta),
            Law::Constant { .. } | Law::Sticky => None,
        }
    }

    /// The exponent `chi` of a smooth or soft law, or of the soft contact a tabulated
    /// law measures.
    #[must_use]
    pub fn chi(&self) -> Option<f64> {
        match self.law {
            Law::Smooth { chi, .. } => Some(chi),
            Law::Soft(s) => Some(self.contact.map_or_else(|| s.chi(), |c| c.chi)),
            Law::Tabulated(_) => self.contact.map(|c| c.chi),
            Law::Step { .. } | Law::Constant { .. } | Law::Sticky => None,
        }
    }

    /// The `r0` of a step or smooth law.
    #[must_use]
    pub fn r0(&self) -> Option<f64> {
        match self.law {
            Law::Step { r0, .. } | Law::Smooth { r0, .. } => Some(r0),
            _ => None,
        }
    }

    /// Every observation time of any table of this case, sorted.
    #[must_use]
    pub fn times(&self) -> Vec<f64> {
        let mut all: Vec<f64> = Vec::new();
        for s in [&self.energy, &self.cluster_count, &self.largest_size]
            .into_iter()
            .flatten()
        {
            all.extend(s.samples.iter().map(|x| x.x));
        }
        for t in [&self.cluster_number, &self.sigma, &self.uc2]
            .into_iter()
            .flatten()
        {
            all.extend(t.times());
        }
        for b in [&self.cluster_number_binned, &self.sigma_binned]
            .into_iter()
            .flatten()
        {
            all.extend(b.times());
        }
        distinct(all.into_iter())
    }

    /// Keeps only the rows at times `keep` accepts, in every table (a rate table's by
    /// their base times), the variants' too.
    pub fn retain_times(&mut self, keep: &dyn Fn(f64) -> bool) {
        for v in &mut self.variants {
            v.tables.retain_times(keep);
        }
        for s in [
            &mut self.energy,
            &mut self.collisions_total,
            &mut self.collisions_elastic,
            &mut self.collisions_inelastic,
            &mut self.cluster_count,
            &mut self.largest_size,
            &mut self.largest_sigma,
            &mut self.aggregate_density,
        ]
        .into_iter()
        .flatten()
        {
            s.samples.retain(|x| keep(x.x));
        }
        for t in [
            &mut self.cluster_number,
            &mut self.sigma,
            &mut self.uc2,
            &mut self.fragmentation,
            &mut self.split,
            &mut self.aggregate_number,
        ]
        .into_iter()
        .flatten()
        {
            t.rows.retain(|r| keep(r.t));
        }
        for b in [
            &mut self.cluster_number_binned,
            &mut self.sigma_binned,
            &mut self.uc2_binned,
            &mut self.fragmentation_binned,
            &mut self.split_binned,
            &mut self.aggregate_number_binned,
        ]
        .into_iter()
        .flatten()
        {
            b.rows.retain(|r| keep(r.t));
        }
        if let Some(t) = &mut self.transitions {
            t.rows.retain(|r| keep(r.t));
        }
    }

    /// A whole-system time series by table (`None` for tables that are not one).
    #[must_use]
    pub fn time_series(&self, table: TableId) -> Option<&TimeSeries> {
        use TableId as T;
        match table {
            T::Energy => self.energy.as_ref(),
            T::CollisionsTotal => self.collisions_total.as_ref(),
            T::CollisionsElastic => self.collisions_elastic.as_ref(),
            T::CollisionsInelastic => self.collisions_inelastic.as_ref(),
            T::ClusterCount => self.cluster_count.as_ref(),
            T::LargestSize => self.largest_size.as_ref(),
            T::LargestSigma => self.largest_sigma.as_ref(),
            T::AggregateDensity => self.aggregate_density.as_ref(),
            _ => None,
        }
    }

    /// The tables this case has, in [`TableId::ALL`] order.
    #[must_use]
    pub fn tables(&self) -> Vec<TableId> {
        use TableId as T;
        TableId::ALL
            .into_iter()
            .filter(|t| match t {
                T::Energy => self.energy.is_some(),
                T::CollisionsTotal => self.collisions_total.is_some(),
                T::CollisionsElastic => self.collisions_elastic.is_some(),
                T::CollisionsInelastic => self.collisions_inelastic.is_some(),
                T::ClusterCount => self.cluster_count.is_some(),
                T::LargestSize => self.largest_size.is_some(),
                T::LargestSigma => self.largest_sigma.is_some(),
                T::ClusterNumber => self.cluster_number.is_some(),
                T::Sigma => self.sigma.is_some(),
                T::Uc2 => self.uc2.is_some(),
                T::ClusterNumberBinned => self.cluster_number_binned.is_some(),
                T::SigmaBinned => self.sigma_binned.is_some(),
                T::Uc2Binned => self.uc2_binned.is_some(),
                T::Transitions => self.transitions.is_some(),
                T::Fragmentation => self.fragmentation.is_some(),
                T::Split => self.split.is_some(),
                T::FragmentationBinned => self.fragmentation_binned.is_some(),
                T::SplitBinned => self.split_binned.is_some(),
                T::AggregateDensity => self.aggregate_density.is_some(),
                T::AggregateNumber => self.aggregate_number.is_some(),
                T::AggregateNumberBinned => self.aggregate_number_binned.is_some(),
                _ => self.correlations.as_ref().is_some_and(|c| c.has(*t)),
            })
            .collect()
    }
}

/// The tables of all cases of one study (or of one jackknife replica of it).
#[derive(Debug, Clone, PartialEq)]
pub struct StudyData {
    /// Cases in manifest order.
    pub cases: Vec<CaseData>,
    /// The transition interval `dt` of the rate tables, if the manifest states it.
    pub dt: Option<f64>,
    /// The offset of the schedule's `t + dt` partners of the base times (the nominal
    /// transition interval), when it differs from `dt` or is known apart from it (a
    /// study under an interval variant, [`StudyData::variant`]); `None`: `dt`.
    pub schedule_dt: Option<f64>,
}

impl StudyData {
    /// The offset of the schedule's `t + dt` partners: [`StudyData::schedule_dt`], else
    /// `dt`.
    #[must_use]
    pub fn partner_dt(&self) -> Option<f64> {
        self.schedule_dt.or(self.dt)
    }

    /// Drops every row at a time that is only a `t + dt` partner of a base time: the
    /// same realizations one time unit later are not a second independent point of a
    /// time series (the transition rates, at base times, already use them). With the
    /// schedule's base times given (sorted), every other time goes; without, a time `t` goes
    /// when `t - dt` is also a time and `dt < 0.1 t` (the partner of a base time).
    pub fn keep_base_times(&mut self, base: Option<&[f64]>) {
        let dt = self.partner_dt().unwrap_or(1.0);
        for c in &mut self.cases {
            let times = c.times();
            let keep = |t: f64| match base {
                Some(b) => {
                    let i = b.partition_point(|x| *x < t);
                    [i.wrapping_sub(1), i]
                        .iter()
                        .any(|&j| b.get(j).is_some_and(|x| same(*x, t)))
                }
                None => !(dt > 0.0 && dt < 0.1 * t && times.iter().any(|x| same(*x, t - dt))),
            };
            c.retain_times(&keep);
        }
    }

    /// The case with this name.
    #[must_use]
    pub fn case(&self, name: &str) -> Option<&CaseData> {
        self.cases.iter().find(|c| c.name == name)
    }

    /// The step-law cases sorted by `delta`: the paper's family. When cases with
    /// several `r0` or several `N` are present, the `(r0, N)` shared by the most cases
    /// is taken (the first of equal counts, in study order). A study
    /// without step cases analyses its largest family of other cases that differ only
    /// in `delta` (soft contacts of one `chi`, say; see [`families`]).
    #[must_use]
    pub fn step_cases(&self) -> Vec<(&CaseData, f64)> {
        if !self.cases.iter().any(|c| matches!(c.law, Law::Step { .. })) {
            return families::largest(self);
        }
        let step: Vec<(&CaseData, f64, f64)> = self
            .cases
            .iter()
            .filter_map(|c| match c.law {
                Law::Step { r0, delta } if delta > 0.0 && delta.is_finite() => Some((c, delta, r0)),
                _ => None,
            })
            .collect();
        let key = |c: &CaseData, r0: f64| (r0.to_bits(), c.particles);
        let mut best: Option<((u64, Option<u64>), usize)> = None;
        for (c, _, r0) in &step {
            let k = key(c, *r0);
            let n = step.iter().filter(|(d, _, s)| key(d, *s) == k).count();
            if best.is_none_or(|(_, b)| n > b) {
                best = Some((k, n));
            }
        }
        let mut out: Vec<(&CaseData, f64)> = step
            .iter()
            .filter(|(c, _, r0)| best.is_some_and(|(k, _)| key(c, *r0) == k))
            .map(|(c, d, _)| (*c, *d))
            .collect();
        out.sort_by(|a, b| a.1.total_cmp(&b.1));
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn series(ts: &[f64]) -> TimeSeries {
        TimeSeries {
            samples: ts
                .iter()
                .map(|&x| Sample {
                    x,
                    mean: 1.0,
                    stderr: 0.1,
                    count: 10.0,
                })
                .collect(),
        }
    }

    /// Regression: partners were dropped as "within 10% of the previous time", which at
    /// eight times per octave (a factor 1.09) would have dropped every other base time.
    #[test]
    fn base_times_stay_and_partners_go() {
        let base: Vec<f64> = (0..24)
            .map(|k| 16.0 * 2f64.powf(f64::from(k) / 8.0))
            .collect();
        let mut all: Vec<f64> = base.iter().flat_map(|t| [*t, t + 1.0]).collect();
        all.sort_by(f64::total_cmp);
        let law = Law::Step {
            r0: 0.1,
            delta: 0.004,
        };
        let mut c = CaseData::empty("delta_0.004", law);
        c.energy = Some(series(&all));
        let mut known = StudyData {
            cases: vec![c.clone()],
            dt: Some(1.0),
            schedule_dt: None,
        };
        known.keep_base_times(Some(&base));
        let kept: Vec<f64> = known.cases[0].times();
        assert_eq!(kept.len(), base.len());
        assert!(kept.iter().zip(&base).all(|(a, b)| same(*a, *b)));
        // without the schedule: t goes when t - dt is a time and dt < 0.1 t
        let mut guessed = StudyData {
            cases: vec![c],
            dt: Some(1.0),
            schedule_dt: None,
        };
        guessed.keep_base_times(None);
        assert_eq!(guessed.cases[0].times().len(), base.len());
    }
}

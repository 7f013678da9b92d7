//! Exactly mergeable sums of the observables (SPEC §3).
//!
//! A [`Tally`] holds, for every observation time, integer counts and [`ExactSum`]s over
//! the realizations it has seen. One realization makes a tally; tallies add with
//! [`Tally::merge`], which is exact and so independent of order and grouping. The run
//! keeps one tally per jackknife block; tables are computed from the blocks.

use crate::clusters::{Frame, Successor};
use crate::correlations::CorrelationTally;
use crate::exact::ExactSum;
use granular_core::engine::Counters;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Sums over the clusters of one size `m` at one time.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct SizeTally {
    /// Number of clusters of this size.
    pub clusters: u64,
    /// Σ sigma over them.
    pub sigma: ExactSum,
    /// Σ u_c^2 over them.
    pub uc2: ExactSum,
}

/// Transition counts from clusters of one size `m` at a base time.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct TransitionTally {
    /// Successor size `m'` -> number of size-`m` clusters whose successor has size `m'`.
    pub to: BTreeMap<u32, u64>,
    /// Number of size-`m` clusters that split.
    pub split: u64,
}

/// Sums over the clusters of one frame at one time, for a coarse-graining variant
/// with its own clusters ([`crate::rates::Variant::Separator`]).
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct ClusterTally {
    /// Σ number of clusters.
    pub clusters: u64,
    /// Σ size of the largest cluster.
    pub largest_size: u64,
    /// Σ sigma of the largest cluster.
    pub largest_sigma: ExactSum,
    /// Per cluster size.
    pub by_size: BTreeMap<u32, SizeTally>,
}

impl ClusterTally {
    /// Adds one frame's clusters.
    pub fn record(&mut self, frame: &Frame) {
        self.clusters += frame.clusters().len() as u64;
        if let Some(big) = frame.largest() {
            self.largest_size += u64::from(big.size);
            self.largest_sigma.add(big.sigma);
        }
        add_sizes(&mut self.by_size, frame);
    }

    /// Adds another exactly.
    pub fn merge(&mut self, o: &ClusterTally) {
        self.clusters += o.clusters;
        self.largest_size += o.largest_size;
        self.largest_sigma.merge(&o.largest_sigma);
        merge_sizes(&mut self.by_size, &o.by_size);
    }
}

/// What one coarse-graining variant adds at one time: its clusters (a separator
/// variant, at observation times) and its transitions (base times).
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct VariantTally {
    /// The variant's clusters (empty for a variant of the rates only).
    pub clusters: ClusterTally,
    /// Per cluster size, the variant's transitions.
    pub transitions: BTreeMap<u32, TransitionTally>,
}

impl VariantTally {
    /// Adds another exactly.
    pub fn merge(&mut self, o: &VariantTally) {
        self.clusters.merge(&o.clusters);
        merge_transitions(&mut self.transitions, &o.transitions);
    }
}

fn add_sizes(by_size: &mut BTreeMap<u32, SizeTally>, frame: &Frame) {
    for c in frame.clusters() {
        let e = by_size.entry(c.size).or_default();
        e.clusters += 1;
        e.sigma.add(c.sigma);
        e.uc2.add(c.u_c * c.u_c);
    }
}

fn merge_sizes(into: &mut BTreeMap<u32, SizeTally>, from: &BTreeMap<u32, SizeTally>) {
    for (m, s) in from {
        let e = into.entry(*m).or_default();
        e.clusters += s.clusters;
        e.sigma.merge(&s.sigma);
        e.uc2.merge(&s.uc2);
    }
}

fn merge_transitions(
    into: &mut BTreeMap<u32, TransitionTally>,
    from: &BTreeMap<u32, TransitionTally>,
) {
    for (m, t) in from {
        let e = into.entry(*m).or_default();
        e.split += t.split;
        for (to, c) in &t.to {
            *e.to.entry(*to).or_default() += c;
        }
    }
}

/// Records where the clusters of `frame` went.
pub fn record_transitions(
    into: &mut BTreeMap<u32, TransitionTally>,
    frame: &Frame,
    successors: &[Successor],
) {
    for (c, s) in frame.clusters().iter().zip(successors) {
        let e = into.entry(c.size).or_default();
        *e.to.entry(s.size).or_default() += 1;
        e.split += u64::from(s.split);
    }
}

/// Sums at one observation time.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct TimeTally {
    /// Realizations observed at this time.
    pub realizations: u64,
    /// Σ kinetic energy per particle.
    pub energy: ExactSum,
    /// Σ cumulative collisions: total, elastic, inelastic.
    pub collisions: [u64; 3],
    /// Σ number of clusters.
    pub clusters: u64,
    /// Σ size of the largest cluster.
    pub largest_size: u64,
    /// Σ sigma of the largest cluster.
    pub largest_sigma: ExactSum,
    /// Per cluster size.
    pub by_size: BTreeMap<u32, SizeTally>,
    /// Per cluster size, the nominal transitions of the row of this base time (every
    /// interval `dt` up to the next base time, [`crate::rates`]).
    pub transitions: BTreeMap<u32, TransitionTally>,
    /// Sticky gas: Σ number of aggregates.
    pub aggregates: u64,
    /// Sticky gas: aggregate mass -> Σ number of aggregates of that mass.
    pub aggregate_masses: BTreeMap<u32, u64>,
    /// Correlation observables (base times of a study with a correlation grid).
    pub correlations: Option<Box<CorrelationTally>>,
    /// The correlation observables on each further grid of the study (`[correlations]`
    /// with several `boxes`), in its order; empty with one grid. Not part of this
    /// type's serde form: [`crate::state::CaseState::encode`] carries them after the
    /// blocks, so a state of one grid keeps the bytes of format version 2.
    #[serde(skip)]
    pub correlation_grids: Vec<CorrelationTally>,
    /// One per coarse-graining variant of the study, in its order (empty without
    /// variants).
    pub variants: Vec<VariantTally>,
}

/// Sums over a set of realizations, one entry per observation time.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Tally {
    /// Number of realizations included.
    pub realizations: u64,
    /// One per observation time of the schedule.
    pub times: Vec<TimeTally>,
}

impl Tally {
    /// An empty tally for a schedule of `times` observation times.
    #[must_use]
    pub fn new(times: usize) -> Self {
        Tally {
            realizations: 0,
            times: vec![TimeTally::default(); times],
        }
    }

    /// Adds another tally exactly.
    ///
    /// # Panics
    /// If the two tallies are for schedules of different lengths.
    pub fn merge(&mut self, other: &Tally) {
        assert_eq!(
            self.times.len(),
            other.times.len(),
            "tallies of different schedules"
        );
        self.realizations += other.realizations;
        for (a, b) in self.times.iter_mut().zip(&other.times) {
            a.merge(b);
        }
    }
}

impl TimeTally {
    /// Adds another time tally exactly.
    pub fn merge(&mut self, o: &TimeTally) {
        self.realizations += o.realizations;
        self.energy.merge(&o.energy);
        for k in 0..3 {
            self.collisions[k] += o.collisions[k];
        }
        self.clusters += o.clusters;
        self.largest_size += o.largest_size;
        self.largest_sigma.merge(&o.largest_sigma);
        merge_sizes(&mut self.by_size, &o.by_size);
        merge_transitions(&mut self.transitions, &o.transitions);
        self.aggregates += o.aggregates;
        for (m, c) in &o.aggregate_masses {
            *self.aggregate_masses.entry(*m).or_default() += c;
        }
        CorrelationTally::merge_into(&mut self.correlations, &o.correlations);
        if self.correlation_grids.len() < o.correlation_grids.len() {
            self.correlation_grids
                .resize(o.correlation_grids.len(), CorrelationTally::default());
        }
        for (a, b) in self.correlation_grids.iter_mut().zip(&o.correlation_grids) {
            a.merge(b);
        }
        if self.variants.len() < o.variants.len() {
            self.variants
                .resize(o.variants.len(), VariantTally::default());
        }
        for (a, b) in self.variants.iter_mut().zip(&o.variants) {
            a.merge(b);
        }
    }

    /// Records one realization's frame at this time.
    pub fn record(&mut self, frame: &Frame, counters: &Counters) {
        self.realizations += 1;
        self.energy.add(frame.energy());
        self.collisions[0] += counters.collisions;
        self.collisions[1] += counters.elastic;
        self.collisions[2] += counters.inelastic;
        self.clusters += frame.clusters().len() as u64;
        if let Some(big) = frame.largest() {
            self.largest_size += u64::from(big.size);
            self.largest_sigma.add(big.sigma);
        }
        add_sizes(&mut self.by_size, frame);
        if let Some(masses) = frame.aggregates() {
            self.aggregates += masses.len() as u64;
            for &m in masses {
                *self.aggregate_masses.entry(m).or_default() += 1;
            }
        }
    }

    /// The transitions of rate set `set` ([`crate::rates::RatePlan::sets`]: 0 the
    /// nominal one, `k + 1` variant `k`), made if missing.
    pub fn transitions_of(&mut self, set: usize) -> &mut BTreeMap<u32, TransitionTally> {
        match set {
            0 => &mut self.transitions,
            k => &mut self.variant(k - 1).transitions,
        }
    }

    /// Variant `k`'s tally, made if missing.
    pub fn variant(&mut self, k: usize) -> &mut VariantTally {
        if self.variants.len() <= k {
            self.variants.resize(k + 1, VariantTally::default());
        }
        &mut self.variants[k]
    }
}

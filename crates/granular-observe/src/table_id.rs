//! The names of the tables a run writes: one enum shared by the writer
//! ([`crate::tables`], the run directory) and every reader (analysis, validation).
//!
//! A table's file is `tables/<case>/<stem>.csv` (`docs/run-directory.md`); its
//! [`Layout`] says which columns it has.
//!
//! ```
//! use granular_observe::table_id::{Layout, TableId};
//! assert_eq!(TableId::Sigma.file_name(), "sigma.csv");
//! assert_eq!(TableId::from_stem("uc2_binned"), Some(TableId::Uc2Binned));
//! assert_eq!(TableId::Transitions.layout(), Layout::Transitions);
//! assert!(TableId::ALL.iter().all(|t| TableId::from_stem(t.stem()) == Some(*t)));
//! ```

use serde::{Deserialize, Serialize};

/// Which columns a table has.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Layout {
    /// `t, mean, stderr, count`: one value per observation time.
    Time,
    /// `t, m, mean, stderr, count`: per time and exact cluster size.
    Size,
    /// `t, mass, mean, stderr, count`: per time and exact aggregate mass.
    Mass,
    /// `t, m_lo, m_hi, m_mean, mean, stderr, count`: per time and logarithmic size bin.
    Binned,
    /// `t, t_from, t_to, m, m_to, mean, stderr, count`: sparse transition rates, each
    /// row of base time `t` averaged over the intervals covering `[t_from, t_to]`.
    Transitions,
    /// `t, t_from, t_to, m, mean, stderr, count`: a rate per time and exact size,
    /// averaged over the intervals covering `[t_from, t_to]`.
    Rates,
    /// `t, t_from, t_to, m_lo, m_hi, m_mean, mean, stderr, count`: the same per size bin.
    RatesBinned,
    /// `t, r_lo, r_hi, r, mean, stderr, count`: per lag bin (boxes `r_lo..=r_hi`, mean
    /// lag `r` in units of the mean spacing).
    Lag,
    /// `t, q_lo, q_hi, k, mean, stderr, count`: per mode bin (modes `q_lo..=q_hi`, wave
    /// number `k = 2 pi q / L` at the bin's mean mode).
    Wave,
    /// `t, n, rho, mean, stderr, count`: per number of particles in a box.
    Occupancy,
    /// `t, n_lo, n_hi, n_mean, mean, stderr, count`: per logarithmic bin of `n`.
    OccupancyBinned,
    /// `t, d_lo, d_hi, d_mean, mean, stderr, count`: per logarithmic bin of distance.
    Spacing,
    /// `t, l, mean, stderr, count`: per stretch length in boxes.
    Length,
    /// `t, l_lo, l_hi, l_mean, mean, stderr, count`: per logarithmic bin of stretch
    /// length.
    LengthBinned,
}

impl Layout {
    /// The column names, in file order.
    #[must_use]
    pub fn columns(self) -> &'static [&'static str] {
        match self {
            Layout::Time => &["t", "mean", "stderr", "count"],
            Layout::Size => &["t", "m", "mean", "stderr", "count"],
            Layout::Mass => &["t", "mass", "mean", "stderr", "count"],
            Layout::Binned => &["t", "m_lo", "m_hi", "m_mean", "mean", "stderr", "count"],
            Layout::Transitions => &[
                "t", "t_from", "t_to", "m", "m_to", "mean", "stderr", "count",
            ],
            Layout::Rates => &["t", "t_from", "t_to", "m", "mean", "stderr", "count"],
            Layout::RatesBinned => &[
                "t", "t_from", "t_to", "m_lo", "m_hi", "m_mean", "mean", "stderr", "count",
            ],
            Layout::Lag => &["t", "r_lo", "r_hi", "r", "mean", "stderr", "count"],
            Layout::Wave => &["t", "q_lo", "q_hi", "k", "mean", "stderr", "count"],
            Layout::Occupancy => &["t", "n", "rho", "mean", "stderr", "count"],
            Layout::OccupancyBinned => &["t", "n_lo", "n_hi", "n_mean", "mean", "stderr", "count"],
            Layout::Spacing => &["t", "d_lo", "d_hi", "d_mean", "mean", "stderr", "count"],
            Layout::Length => &["t", "l", "mean", "stderr", "count"],
            Layout::LengthBinned => &["t", "l_lo", "l_hi", "l_mean", "mean", "stderr", "count"],
        }
    }
}

/// One table of a case (`docs/run-directory.md` describes each).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TableId {
    /// Kinetic energy per particle `E(t)`.
    Energy,
    /// Cumulative collisions per realization.
    CollisionsTotal,
    /// Cumulative elastic collisions (`r = 1`).
    CollisionsElastic,
    /// Cumulative inelastic collisions.
    CollisionsInelastic,
    /// Clusters per box.
    ClusterCount,
    /// `M_max(t)`: size of the largest cluster.
    LargestSize,
    /// `sigma_max(t)`: velocity variance of the largest cluster.
    LargestSigma,
    /// `N(m,t)`: clusters of size `m` per box.
    ClusterNumber,
    /// `<sigma>(m,t)`.
    Sigma,
    /// `<u_c^2>(m,t)`.
    Uc2,
    /// `N(m,t)` per logarithmic size bin, per unit `m`.
    ClusterNumberBinned,
    /// `<sigma>` per size bin.
    SigmaBinned,
    /// `<u_c^2>` per size bin.
    Uc2Binned,
    /// `W(m -> m'; t)`.
    Transitions,
    /// `W_f(m,t)`.
    Fragmentation,
    /// Fraction of size-`m` clusters that split.
    Split,
    /// `W_f` per size bin.
    FragmentationBinned,
    /// Split fraction per size bin.
    SplitBinned,
    /// Sticky gas: aggregates per unit length.
    AggregateDensity,
    /// Sticky gas: `N(M,t)` per unit length.
    AggregateNumber,
    /// Sticky gas: `N(M,t)` per mass bin, per unit mass.
    AggregateNumberBinned,
    // ---- correlations (crate::correlations; docs/correlations.md)
    /// `C(r,t)` of the density `rho`.
    CorrelationDensity,
    /// `C(r,t)` of the occupation `phi`.
    CorrelationOccupation,
    /// `C(r,t)` of the velocity field.
    CorrelationVelocity,
    /// `S(k,t)` of the density.
    StructureDensity,
    /// `S(k,t)` of the occupation.
    StructureOccupation,
    /// `S(k,t)` of the velocity field.
    StructureVelocity,
    /// `P(rho)`: fraction of boxes holding `n` particles.
    BoxDensity,
    /// `P(rho)` per logarithmic bin of `n >= 1`, per unit `n`.
    BoxDensityBinned,
    /// Distribution of the distances between ring neighbours.
    Spacing,
    /// Occupied stretches of boxes (cluster lengths) of length `l`, per box.
    OccupiedLength,
    /// The same per logarithmic bin of `l`, per unit `l`.
    OccupiedLengthBinned,
    /// Empty stretches of boxes (void lengths) of length `l`, per box.
    EmptyLength,
    /// The same per logarithmic bin of `l`, per unit `l`.
    EmptyLengthBinned,
}

impl TableId {
    /// The tables of a coarse-graining variant (`tables/<case>/variants/<name>/`): the
    /// rates, and for a separator variant the cluster tables before them.
    pub const VARIANT: [TableId; 14] = [
        TableId::ClusterCount,
        TableId::LargestSize,
        TableId::LargestSigma,
        TableId::ClusterNumber,
        TableId::Sigma,
        TableId::Uc2,
        TableId::ClusterNumberBinned,
        TableId::SigmaBinned,
        TableId::Uc2Binned,
        TableId::Transitions,
        TableId::Fragmentation,
        TableId::Split,
        TableId::FragmentationBinned,
        TableId::SplitBinned,
    ];

    /// Every table, in the order a run writes them.
    pub const ALL: [TableId; 34] = [
        TableId::Energy,
        TableId::CollisionsTotal,
        TableId::CollisionsElastic,
        TableId::CollisionsInelastic,
        TableId::ClusterCount,
        TableId::LargestSize,
        TableId::LargestSigma,
        TableId::ClusterNumber,
        TableId::Sigma,
        TableId::Uc2,
        TableId::ClusterNumberBinned,
        TableId::SigmaBinned,
        TableId::Uc2Binned,
        TableId::Transitions,
        TableId::Fragmentation,
        TableId::Split,
        TableId::FragmentationBinned,
        TableId::SplitBinned,
        TableId::AggregateDensity,
        TableId::AggregateNumber,
        TableId::AggregateNumberBinned,
        TableId::CorrelationDensity,
        TableId::CorrelationOccupation,
        TableId::CorrelationVelocity,
        TableId::StructureDensity,
        TableId::StructureOccupation,
        TableId::StructureVelocity,
        TableId::BoxDensity,
        TableId::BoxDensityBinned,
        TableId::Spacing,
        TableId::OccupiedLength,
        TableId::OccupiedLengthBinned,
        TableId::EmptyLength,
        TableId::EmptyLengthBinned,
    ];

    /// The tables of the correlation observables (`[correlations]` in a study), in
    /// the order a run writes them.
    pub const CORRELATIONS: [TableId; 13] = [
        TableId::CorrelationDensity,
        TableId::CorrelationOccupation,
        TableId::CorrelationVelocity,
        TableId::StructureDensity,
        TableId::StructureOccupation,
        TableId::StructureVelocity,
        TableId::BoxDensity,
        TableId::BoxDensityBinned,
        TableId::Spacing,
        TableId::OccupiedLength,
        TableId::OccupiedLengthBinned,
        TableId::EmptyLength,
        TableId::EmptyLengthBinned,
    ];

    /// True for the tables of [`TableId::CORRELATIONS`].
    #[must_use]
    pub fn is_correlation(self) -> bool {
        TableId::CORRELATIONS.contains(&self)
    }

    /// The file name without `.csv`.
    #[must_use]
    pub fn stem(self) -> &'static str {
        match self {
            TableId::Energy => "energy",
            TableId::CollisionsTotal => "collisions_total",
            TableId::CollisionsElastic => "collisions_elastic",
            TableId::CollisionsInelastic => "collisions_inelastic",
            TableId::ClusterCount => "cluster_count",
            TableId::LargestSize => "largest_size",
            TableId::LargestSigma => "largest_sigma",
            TableId::ClusterNumber => "cluster_number",
            TableId::Sigma => "sigma",
            TableId::Uc2 => "uc2",
            TableId::ClusterNumberBinned => "cluster_number_binned",
            TableId::SigmaBinned => "sigma_binned",
            TableId::Uc2Binned => "uc2_binned",
            TableId::Transitions => "transitions",
            TableId::Fragmentation => "fragmentation",
            TableId::Split => "split",
            TableId::FragmentationBinned => "fragmentation_binned",
            TableId::SplitBinned => "split_binned",
            TableId::AggregateDensity => "aggregate_density",
            TableId::AggregateNumber => "aggregate_number",
            TableId::AggregateNumberBinned => "aggregate_number_binned",
            TableId::CorrelationDensity => "correlation_density",
            TableId::CorrelationOccupation => "correlation_occupation",
            TableId::CorrelationVelocity => "correlation_velocity",
            TableId::StructureDensity => "structure_density",
            TableId::StructureOccupation => "structure_occupation",
            TableId::StructureVelocity => "structure_velocity",
            TableId::BoxDensity => "box_density",
            TableId::BoxDensityBinned => "box_density_binned",
            TableId::Spacing => "spacing",
            TableId::OccupiedLength => "occupied_length",
            TableId::OccupiedLengthBinned => "occupied_length_binned",
            TableId::EmptyLength => "empty_length",
            TableId::EmptyLengthBinned => "empty_length_binned",
        }
    }

    /// The file name, `<stem>.csv`.
    #[must_use]
    pub fn file_name(self) -> String {
        format!("{}.csv", self.stem())
    }

    /// The table with this file stem.
    #[must_use]
    pub fn from_stem(stem: &str) -> Option<TableId> {
        TableId::ALL.iter().copied().find(|t| t.stem() == stem)
    }

    /// Its columns.
    #[must_use]
    pub fn layout(self) -> Layout {
        match self {
            TableId::Energy
            | TableId::CollisionsTotal
            | TableId::CollisionsElastic
            | TableId::CollisionsInelastic
            | TableId::ClusterCount
            | TableId::LargestSize
            | TableId::LargestSigma
            | TableId::AggregateDensity => Layout::Time,
            TableId::ClusterNumber | TableId::Sigma | TableId::Uc2 => Layout::Size,
            TableId::Fragmentation | TableId::Split => Layout::Rates,
            TableId::AggregateNumber => Layout::Mass,
            TableId::ClusterNumberBinned
            | TableId::SigmaBinned
            | TableId::Uc2Binned
            | TableId::AggregateNumberBinned => Layout::Binned,
            TableId::FragmentationBinned | TableId::SplitBinned => Layout::RatesBinned,
            TableId::Transitions => Layout::Transitions,
            TableId::CorrelationDensity
            | TableId::CorrelationOccupation
            | TableId::CorrelationVelocity => Layout::Lag,
            TableId::StructureDensity
            | TableId::StructureOccupation
            | TableId::StructureVelocity => Layout::Wave,
            TableId::BoxDensity => Layout::Occupancy,
            TableId::BoxDensityBinned => Layout::OccupancyBinned,
            TableId::Spacing => Layout::Spacing,
            TableId::OccupiedLength | TableId::EmptyLength => Layout::Length,
            TableId::OccupiedLengthBinned | TableId::EmptyLengthBinned => Layout::LengthBinned,
        }
    }
}

impl std::fmt::Display for TableId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.stem())
    }
}

//! Typed tables: the numeric tables of a run directory (`docs/run-directory.md`) as
//! series. A [`Curve`] is one sequence of samples along one variable (time `t` at
//! fixed size, or size `m` at fixed time); a [`TimeSeries`] is a whole-system quantity
//! of `t`; a [`SizeTable`] holds a quantity of `(t, m)` such as `N(m,t)` or
//! `<sigma>(m,t)`, a [`BinnedTable`] the same per logarithmic size bin, a
//! [`TransitionTable`] the sparse rates `W(m -> m'; t)`. A table that lacks a column
//! is an error naming the file. A rate table's row keeps its base time `t` and the span
//! `t_from, t_to` its intervals cover; as a series in time it sits at the middle of
//! that span ([`TimeAxis`]).
//!
//! ```
//! use granular_analysis::data::tables::SizeTable;
//! use granular_observe::table::Table;
//! let mut t = Table::new(&["t", "m", "mean", "stderr", "count"]);
//! t.push(vec![1.0, 19.0, 0.5, 0.01, 100.0]);
//! t.push(vec![2.0, 19.0, 0.25, 0.01, 90.0]);
//! let sigma = SizeTable::from_table(&t, "sigma.csv".as_ref()).unwrap();
//! assert_eq!(sigma.at_size(19.0).len(), 2);
//! assert_eq!(sigma.times(), [1.0, 2.0]);
//! ```

use std::collections::BTreeSet;
use std::path::Path;

use granular_observe::table::Table;
use serde::Serialize;

use crate::error::AnalysisError;

/// One sample of an averaged quantity: `mean`, its standard error, and the number of
/// samples behind it, at the abscissa `x` (a time or a size).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Sample {
    /// Abscissa: `t` for a time series, `m` for a size distribution.
    pub x: f64,
    /// Ensemble estimate.
    pub mean: f64,
    /// Its standard error (`NaN` when undefined).
    pub stderr: f64,
    /// Number of samples behind it (realizations or clusters).
    pub count: f64,
}

impl Sample {
    /// True when the sample can be drawn on log-log axes and has at least
    /// `min_count` samples behind it.
    #[must_use]
    pub fn usable(&self, min_count: f64) -> bool {
        self.x.is_finite()
            && self.x > 0.0
            && self.mean.is_finite()
            && self.mean > 0.0
            && self.count >= min_count
    }
}

/// A sequence of samples along one variable, sorted by `x`.
pub type Curve = Vec<Sample>;

/// A time series `t, mean, stderr, count` (energy, `M_max`, `sigma_max`, ...).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TimeSeries {
    /// Samples sorted by `t` (`x = t`).
    pub samples: Curve,
}

/// One row of a `t, m, mean, stderr, count` table.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SizeRow {
    /// Observation time (a rate table's base time).
    pub t: f64,
    /// Cluster size.
    pub m: f64,
    /// Ensemble estimate.
    pub mean: f64,
    /// Standard error.
    pub stderr: f64,
    /// Samples behind it.
    pub count: f64,
    /// A rate table's `(t_from, t_to)`: the span its row's intervals cover (`None`
    /// for the other tables and for rate tables written before the spans were).
    pub span: Option<(f64, f64)>,
}

impl SizeRow {
    /// Where the row sits on a time axis ([`on_axis`]).
    #[must_use]
    pub fn time(&self, axis: TimeAxis) -> f64 {
        on_axis(self.t, self.span, axis)
    }
}

/// A quantity of time and exact cluster size: `N(m,t)`, `<sigma>(m,t)`, `<u_c^2>(m,t)`,
/// `W_f(m,t)`, split fraction.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SizeTable {
    /// Rows sorted by `t`, then `m`.
    pub rows: Vec<SizeRow>,
}

/// One row of a `*_binned.csv` table.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BinRow {
    /// Observation time (a rate table's base time).
    pub t: f64,
    /// Smallest size in the bin.
    pub m_lo: f64,
    /// Largest size in the bin (inclusive).
    pub m_hi: f64,
    /// Cluster-weighted mean size in the bin.
    pub m_mean: f64,
    /// Ensemble estimate (per unit `m` for `cluster_number_binned`).
    pub mean: f64,
    /// Standard error.
    pub stderr: f64,
    /// Samples behind it.
    pub count: f64,
    /// A rate table's `(t_from, t_to)` ([`SizeRow::span`]).
    pub span: Option<(f64, f64)>,
}

impl BinRow {
    /// Where the row sits on a time axis ([`on_axis`]).
    #[must_use]
    pub fn time(&self, axis: TimeAxis) -> f64 {
        on_axis(self.t, self.span, axis)
    }
}

/// A quantity per logarithmic size bin.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct BinnedTable {
    /// Rows sorted by `t`, then `m_lo`.
    pub rows: Vec<BinRow>,
}

/// One row of `transitions.csv`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TransitionRow {
    /// Base time of the row (its first interval starts there).
    pub t: f64,
    /// `(t_from, t_to)`: the span the row's intervals cover ([`SizeRow::span`]).
    pub span: Option<(f64, f64)>,
    /// Size at `t`.
    pub m: f64,
    /// Size of the successor an interval later.
    pub m_to: f64,
    /// Rate `W(m -> m_to; t)` per unit time.
    pub mean: f64,
    /// Standard error.
    pub stderr: f64,
    /// Clusters of size `m` at `t`.
    pub count: f64,
}

/// The sparse transition rates `W(m -> m'; t)`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TransitionTable {
    /// Rows sorted by `t`, `m`, `m_to`.
    pub rows: Vec<TransitionRow>,
}

/// Where a row of a rate table sits on a time axis.
///
/// A rate row of base time `t` averages every interval `[t', t' + dt]` from `t` up to
/// the next base time, which together cover `[t_from, t_to]`
/// (`docs/run-directory.md`); as a function of time it belongs at the middle of that
/// span. Its base time `t` pairs it with the other tables' rows at the same
/// observation time.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TimeAxis {
    /// `(t_from + t_to) / 2`; `t` for a row without a span (other tables, or rate
    /// tables written before the spans were).
    Span,
    /// The base time `t`.
    Base,
}

/// A row's abscissa on `axis`: the middle of its span, or its time `t`.
///
/// ```
/// use granular_analysis::data::tables::{TimeAxis, on_axis};
/// assert_eq!(on_axis(16.0, Some((16.0, 18.0)), TimeAxis::Span), 17.0);
/// assert_eq!(on_axis(16.0, Some((16.0, 18.0)), TimeAxis::Base), 16.0);
/// assert_eq!(on_axis(16.0, None, TimeAxis::Span), 16.0);
/// ```
#[must_use]
pub fn on_axis(t: f64, span: Option<(f64, f64)>, axis: TimeAxis) -> f64 {
    match (axis, span) {
        (TimeAxis::Span, Some((from, to))) if from.is_finite() && to.is_finite() => {
            0.5 * (from + to)
        }
        _ => t,
    }
}

/// The `t_from, t_to` columns of a rate table, when it has both.
fn span_columns(table: &Table) -> Option<(usize, usize)> {
    Some((table.column_index("t_from")?, table.column_index("t_to")?))
}

fn span_of(r: &[f64], cols: Option<(usize, usize)>) -> Option<(f64, f64)> {
    cols.map(|(a, b)| (r[a], r[b]))
}

fn col(table: &Table, path: &Path, name: &str) -> Result<usize, AnalysisError> {
    table
        .column_index(name)
        .ok_or_else(|| AnalysisError::MissingColumn {
            path: path.to_path_buf(),
            column: name.to_string(),
        })
}

impl TimeSeries {
    /// Reads a `t, mean, stderr, count` table.
    pub fn from_table(table: &Table, path: &Path) -> Result<Self, AnalysisError> {
        let [t, mean, se, n] = ["t", "mean", "stderr", "count"].map(|c| col(table, path, c));
        let (t, mean, se, n) = (t?, mean?, se?, n?);
        let mut samples: Curve = table
            .rows
            .iter()
            .map(|r| Sample {
                x: r[t],
                mean: r[mean],
                stderr: r[se],
                count: r[n],
            })
            .collect();
        samples.sort_by(|a, b| a.x.total_cmp(&b.x));
        Ok(TimeSeries { samples })
    }

    /// The sample at time `t` (exact match up to a relative 1e-9).
    #[must_use]
    pub fn at(&self, t: f64) -> Option<Sample> {
        self.samples.iter().copied().find(|s| same(s.x, t))
    }
}

impl SizeTable {
    /// Reads a `t, m, mean, stderr, count` table; `size_column` is `m` (or `mass`).
    pub fn from_table_with(
        table: &Table,
        path: &Path,
        size_column: &str,
    ) -> Result<Self, AnalysisError> {
        let t = col(table, path, "t")?;
        let m = col(table, path, size_column)?;
        let mean = col(table, path, "mean")?;
        let se = col(table, path, "stderr")?;
        let n = col(table, path, "count")?;
        let spans = span_columns(table);
        let mut rows: Vec<SizeRow> = table
            .rows
            .iter()
            .map(|r| SizeRow {
                t: r[t],
                m: r[m],
                mean: r[mean],
                stderr: r[se],
                count: r[n],
                span: span_of(r, spans),
            })
            .collect();
        rows.sort_by(|a, b| a.t.total_cmp(&b.t).then(a.m.total_cmp(&b.m)));
        Ok(SizeTable { rows })
    }

    /// Reads a `t, m, mean, stderr, count` table.
    pub fn from_table(table: &Table, path: &Path) -> Result<Self, AnalysisError> {
        Self::from_table_with(table, path, "m")
    }

    /// The time series at exact size `m` (`x = t`; for a rate table the middle of the
    /// row's span, [`TimeAxis::Span`]).
    #[must_use]
    pub fn at_size(&self, m: f64) -> Curve {
        self.at_size_on(m, TimeAxis::Span)
    }

    /// The time series at exact size `m` with `x` on `axis`.
    #[must_use]
    pub fn at_size_on(&self, m: f64, axis: TimeAxis) -> Curve {
        self.rows
            .iter()
            .filter(|r| same(r.m, m))
            .map(|r| Sample {
                x: r.time(axis),
                mean: r.mean,
                stderr: r.stderr,
                count: r.count,
            })
            .collect()
    }

    /// The size distribution at time `t` (`x = m`).
    #[must_use]
    pub fn at_time(&self, t: f64) -> Curve {
        let mut c: Curve = self
            .rows
            .iter()
            .filter(|r| same(r.t, t))
            .map(|r| Sample {
                x: r.m,
                mean: r.mean,
                stderr: r.stderr,
                count: r.count,
            })
            .collect();
        c.sort_by(|a, b| a.x.total_cmp(&b.x));
        c
    }

    /// The observation times present, ascending.
    #[must_use]
    pub fn times(&self) -> Vec<f64> {
        distinct(self.rows.iter().map(|r| r.t))
    }

    /// The sizes present, ascending.
    #[must_use]
    pub fn sizes(&self) -> Vec<f64> {
        distinct(self.rows.iter().map(|r| r.m))
    }
}

impl BinnedTable {
    /// Reads a `t, m_lo, m_hi, m_mean, mean, stderr, count` table.
    pub fn from_table(table: &Table, path: &Path) -> Result<Self, AnalysisError> {
        let t = col(table, path, "t")?;
        let lo = col(table, path, "m_lo")?;
        let hi = col(table, path, "m_hi")?;
        let mm = col(table, path, "m_mean")?;
        let mean = col(table, path, "mean")?;
        let se = col(table, path, "stderr")?;
        let n = col(table, path, "count")?;
        let spans = span_columns(table);
        let mut rows: Vec<BinRow> = table
            .rows
            .iter()
            .map(|r| BinRow {
                t: r[t],
                m_lo: r[lo],
                m_hi: r[hi],
                m_mean: r[mm],
                mean: r[mean],
                stderr: r[se],
                count: r[n],
                span: span_of(r, spans),
            })
            .collect();
        rows.sort_by(|a, b| a.t.total_cmp(&b.t).then(a.m_lo.total_cmp(&b.m_lo)));
        Ok(BinnedTable { rows })
    }

    /// The binned distribution at time `t`, with `x = m_mean` (or the geometric bin
    /// centre when `m_mean` is not a positive number).
    #[must_use]
    pub fn at_time(&self, t: f64) -> Curve {
        self.rows
            .iter()
            .filter(|r| same(r.t, t))
            .map(|r| Sample {
                x: bin_x(r),
                mean: r.mean,
                stderr: r.stderr,
                count: r.count,
            })
            .collect()
    }

    /// The time series of the bin that contains size `m` (`x = t`; for a rate table
    /// the middle of the row's span, [`TimeAxis::Span`]).
    #[must_use]
    pub fn containing(&self, m: f64) -> Curve {
        self.containing_on(m, TimeAxis::Span)
    }

    /// The time series of the bin that contains size `m` with `x` on `axis`.
    #[must_use]
    pub fn containing_on(&self, m: f64, axis: TimeAxis) -> Curve {
        self.rows
            .iter()
            .filter(|r| r.m_lo <= m && m <= r.m_hi)
            .map(|r| Sample {
                x: r.time(axis),
                mean: r.mean,
                stderr: r.stderr,
                count: r.count,
            })
            .collect()
    }

    /// The observation times present, ascending.
    #[must_use]
    pub fn times(&self) -> Vec<f64> {
        distinct(self.rows.iter().map(|r| r.t))
    }
}

fn bin_x(r: &BinRow) -> f64 {
    if r.m_mean.is_finite() && r.m_mean > 0.0 {
        r.m_mean
    } else {
        (r.m_lo.max(1.0) * r.m_hi.max(1.0)).sqrt()
    }
}

impl TransitionTable {
    /// Reads a `t, m, m_to, mean, stderr, count` table (with `t_from, t_to` when it
    /// has them).
    pub fn from_table(table: &Table, path: &Path) -> Result<Self, AnalysisError> {
        let t = col(table, path, "t")?;
        let m = col(table, path, "m")?;
        let to = col(table, path, "m_to")?;
        let mean = col(table, path, "mean")?;
        let se = col(table, path, "stderr")?;
        let n = col(table, path, "count")?;
        let spans = span_columns(table);
        let rows = table
            .rows
            .iter()
            .map(|r| TransitionRow {
                t: r[t],
                span: span_of(r, spans),
                m: r[m],
                m_to: r[to],
                mean: r[mean],
                stderr: r[se],
                count: r[n],
            })
            .collect();
        Ok(TransitionTable { rows })
    }

    /// `W_f(m,t) = Σ_{m'<m} W(m -> m'; t)` recomputed from the transitions (the
    /// standard error is not recoverable from the sparse table and is `NaN`).
    #[must_use]
    pub fn fragmentation(&self) -> SizeTable {
        let mut rows: Vec<SizeRow> = Vec::new();
        for r in &self.rows {
            let gain = if r.m_to < r.m { r.mean } else { 0.0 };
            match rows.iter_mut().find(|s| same(s.t, r.t) && same(s.m, r.m)) {
                Some(s) => s.mean += gain,
                None => rows.push(SizeRow {
                    t: r.t,
                    m: r.m,
                    mean: gain,
                    stderr: f64::NAN,
                    count: r.count,
                    span: r.span,
                }),
            }
        }
        rows.sort_by(|a, b| a.t.total_cmp(&b.t).then(a.m.total_cmp(&b.m)));
        SizeTable { rows }
    }
}

/// Equality of two table abscissae (times and sizes are written in shortest
/// round-trip form, so this is exact in practice; the tolerance absorbs rounding in
/// hand-made files).
#[must_use]
pub fn same(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * a.abs().max(b.abs()).max(1.0)
}

pub(crate) fn distinct(values: impl Iterator<Item = f64>) -> Vec<f64> {
    let set: BTreeSet<u64> = values
        .filter(|v| v.is_finite())
        .map(|v| v.to_bits())
        .collect();
    let mut out: Vec<f64> = set.into_iter().map(f64::from_bits).collect();
    out.sort_by(f64::total_cmp);
    out.dedup_by(|a, b| same(*a, *b));
    out
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    /// A rate row sits at the middle of the span it averages (on every table that
    /// holds rates, and on `W_f` recomputed from the transitions); its base time stays
    /// `t`; a table without the span keeps `t`.
    #[test]
    fn rates_sit_at_the_middle_of_their_spans() {
        let path: &Path = "fragmentation.csv".as_ref();
        let mut t = Table::new(&["t", "t_from", "t_to", "m", "mean", "stderr", "count"]);
        t.push(vec![16.0, 16.0, 32.0, 19.0, 0.1, 0.01, 100.0]);
        t.push(vec![32.0, 32.0, 33.0, 19.0, 0.2, 0.01, 100.0]);
        let rates = SizeTable::from_table(&t, path).unwrap();
        let xs = |c: Curve| c.iter().map(|s| s.x).collect::<Vec<_>>();
        assert_eq!(xs(rates.at_size(19.0)), [24.0, 32.5]);
        assert_eq!(xs(rates.at_size_on(19.0, TimeAxis::Base)), [16.0, 32.0]);
        assert_eq!(rates.times(), [16.0, 32.0]);
        let mut b = Table::new(&[
            "t", "t_from", "t_to", "m_lo", "m_hi", "m_mean", "mean", "stderr", "count",
        ]);
        b.push(vec![16.0, 16.0, 20.0, 16.0, 22.0, 19.0, 0.1, 0.01, 100.0]);
        let binned = BinnedTable::from_table(&b, path).unwrap();
        assert_eq!(xs(binned.containing(19.0)), [18.0]);
        assert_eq!(xs(binned.containing_on(19.0, TimeAxis::Base)), [16.0]);
        let mut w = Table::new(&[
            "t", "t_from", "t_to", "m", "m_to", "mean", "stderr", "count",
        ]);
        w.push(vec![16.0, 16.0, 18.0, 19.0, 7.0, 0.1, 0.01, 100.0]);
        w.push(vec![16.0, 16.0, 18.0, 19.0, 19.0, 0.8, 0.01, 100.0]);
        let frag = TransitionTable::from_table(&w, path)
            .unwrap()
            .fragmentation();
        assert_eq!(xs(frag.at_size(19.0)), [17.0]);
        // an older table without the span: the rate at its base time
        let mut old = Table::new(&["t", "m", "mean", "stderr", "count"]);
        old.push(vec![16.0, 19.0, 0.1, 0.01, 100.0]);
        let old = SizeTable::from_table(&old, path).unwrap();
        assert_eq!(old.rows[0].span, None);
        assert_eq!(xs(old.at_size(19.0)), [16.0]);
    }
}

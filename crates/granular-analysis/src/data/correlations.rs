//! Typed correlation tables of a case (`docs/correlations.md`): `C(r,t)` and
//! `S(k,t)` of the three coarse-grained fields, and the distributions `P(rho)`,
//! neighbour distances, occupied and empty run lengths. The measurements on them
//! (length scale, floor and tail of `S`, cusp of `C`) are in [`crate::fit::porod`].
//!
//! ```
//! use granular_analysis::data::correlations::{BinnedRows, Field};
//! use granular_observe::table::Table;
//! let mut t = Table::new(&["t", "r_lo", "r_hi", "r", "mean", "stderr", "count"]);
//! t.push(vec![4.0, 0.0, 0.0, 0.0, 2.0, 0.1, 8.0]);
//! t.push(vec![4.0, 1.0, 1.0, 1.0, 1.0, 0.1, 8.0]);
//! let c = BinnedRows::from_table(&t, "c.csv".as_ref(), ["r_lo", "r_hi", "r"]).unwrap();
//! assert_eq!(c.at(4.0).len(), 2);
//! assert_eq!(Field::Occupation.name(), "occupation");
//! ```

use std::path::Path;

use granular_observe::table::Table;
use granular_observe::table_id::TableId;

use crate::data::same;
use crate::error::AnalysisError;

/// A coarse-grained field.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Field {
    /// `rho_j = n_j B / N`.
    Density,
    /// `phi_j = 1` if box `j` is occupied.
    Occupation,
    /// The velocity field (empty boxes take the nearest occupied box's velocity).
    Velocity,
}

impl Field {
    /// Every field.
    pub const ALL: [Field; 3] = [Field::Density, Field::Occupation, Field::Velocity];

    /// Its name in tables and reports.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Field::Density => "density",
            Field::Occupation => "occupation",
            Field::Velocity => "velocity",
        }
    }

    /// Its symbol.
    #[must_use]
    pub fn symbol(self) -> &'static str {
        match self {
            Field::Density => "rho",
            Field::Occupation => "phi",
            Field::Velocity => "v",
        }
    }

    /// Its correlation and structure-factor tables.
    #[must_use]
    pub fn tables(self) -> (TableId, TableId) {
        match self {
            Field::Density => (TableId::CorrelationDensity, TableId::StructureDensity),
            Field::Occupation => (TableId::CorrelationOccupation, TableId::StructureOccupation),
            Field::Velocity => (TableId::CorrelationVelocity, TableId::StructureVelocity),
        }
    }
}

/// One row of a binned table: time, bin `lo..=hi`, abscissa `x`, estimate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BinnedRow {
    /// Observation time.
    pub t: f64,
    /// First index of the bin (lag, mode, size or distance).
    pub lo: f64,
    /// Last index (inclusive).
    pub hi: f64,
    /// The bin's abscissa (mean lag, wave number, mean size or distance).
    pub x: f64,
    /// Ensemble estimate.
    pub mean: f64,
    /// Standard error.
    pub stderr: f64,
    /// Samples behind it.
    pub count: f64,
}

/// A binned quantity of `(t, x)`: `C(r,t)`, `S(k,t)`, a distribution.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct BinnedRows {
    /// Rows sorted by `t`, then `x`.
    pub rows: Vec<BinnedRow>,
}

impl BinnedRows {
    /// Reads a table whose bin columns are `[lo, hi, x]` (for an exact table, pass
    /// the same column three times).
    pub fn from_table(table: &Table, path: &Path, cols: [&str; 3]) -> Result<Self, AnalysisError> {
        let col = |name: &str| {
            table
                .column_index(name)
                .ok_or_else(|| AnalysisError::MissingColumn {
                    path: path.to_path_buf(),
                    column: name.to_string(),
                })
        };
        let (t, lo, hi, x) = (col("t")?, col(cols[0])?, col(cols[1])?, col(cols[2])?);
        let (mean, se, n) = (col("mean")?, col("stderr")?, col("count")?);
        let mut rows: Vec<BinnedRow> = table
            .rows
            .iter()
            .map(|r| BinnedRow {
                t: r[t],
                lo: r[lo],
                hi: r[hi],
                x: r[x],
                mean: r[mean],
                stderr: r[se],
                count: r[n],
            })
            .collect();
        rows.sort_by(|a, b| a.t.total_cmp(&b.t).then(a.x.total_cmp(&b.x)));
        Ok(BinnedRows { rows })
    }

    /// The rows at time `t`, sorted by `x`.
    #[must_use]
    pub fn at(&self, t: f64) -> Vec<BinnedRow> {
        self.rows.iter().copied().filter(|r| same(r.t, t)).collect()
    }

    /// The distinct times, sorted.
    #[must_use]
    pub fn times(&self) -> Vec<f64> {
        let mut ts: Vec<f64> = Vec::new();
        for r in &self.rows {
            if ts.last().is_none_or(|&l| !same(l, r.t)) {
                ts.push(r.t);
            }
        }
        ts
    }
}

/// Base times only: drops a time `t` when `t - dt` is also a time and `dt < 0.1 t`
/// (the `t + dt` partner of a base time, as [`crate::data::StudyData::keep_base_times`]
/// does for the other tables).
#[must_use]
pub fn base_times(v: &[f64], dt: f64) -> Vec<f64> {
    v.iter()
        .copied()
        .filter(|&t| !(dt > 0.0 && dt < 0.1 * t && v.iter().any(|&x| same(x, t - dt))))
        .collect()
}

/// The correlation and structure factor of one field.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct FieldTables {
    /// `C(r,t)`, `x` = mean lag in units of the mean spacing, `lo..=hi` in boxes.
    pub c: Option<BinnedRows>,
    /// `S(k,t)`, `x` = wave number, `lo..=hi` in modes.
    pub s: Option<BinnedRows>,
}

/// Every correlation table of a case.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct CorrelationData {
    /// Density, occupation, velocity (in [`Field::ALL`] order).
    pub fields: [FieldTables; 3],
    /// Fraction of boxes with `n` particles (`x = rho`).
    pub box_density: Option<BinnedRows>,
    /// The same per logarithmic bin of `n >= 1`, per unit `n` (`x` = mean `n`).
    pub box_density_binned: Option<BinnedRows>,
    /// Distances between ring neighbours (`x` = mean distance in the bin).
    pub spacing: Option<BinnedRows>,
    /// Occupied stretches per box by length.
    pub occupied_length: Option<BinnedRows>,
    /// The same binned.
    pub occupied_length_binned: Option<BinnedRows>,
    /// Empty stretches per box by length.
    pub empty_length: Option<BinnedRows>,
    /// The same binned.
    pub empty_length_binned: Option<BinnedRows>,
}

/// The correlation tables of one further grid of a case.
#[derive(Debug, Clone, PartialEq)]
pub struct GridData {
    /// Its number of boxes `B`.
    pub boxes: usize,
    /// Its tables.
    pub data: CorrelationData,
}

impl CorrelationData {
    /// The tables of one field.
    #[must_use]
    pub fn field(&self, f: Field) -> &FieldTables {
        &self.fields[f as usize]
    }

    /// Whether the case has the table `id` (a correlation table).
    #[must_use]
    pub fn has(&self, id: TableId) -> bool {
        use TableId as T;
        let f = |k: usize, c: bool| {
            if c {
                self.fields[k].c.is_some()
            } else {
                self.fields[k].s.is_some()
            }
        };
        match id {
            T::CorrelationDensity => f(0, true),
            T::CorrelationOccupation => f(1, true),
            T::CorrelationVelocity => f(2, true),
            T::StructureDensity => f(0, false),
            T::StructureOccupation => f(1, false),
            T::StructureVelocity => f(2, false),
            T::BoxDensity => self.box_density.is_some(),
            T::BoxDensityBinned => self.box_density_binned.is_some(),
            T::Spacing => self.spacing.is_some(),
            T::OccupiedLength => self.occupied_length.is_some(),
            T::OccupiedLengthBinned => self.occupied_length_binned.is_some(),
            T::EmptyLength => self.empty_length.is_some(),
            T::EmptyLengthBinned => self.empty_length_binned.is_some(),
            _ => false,
        }
    }
}

/// Reads the correlation tables of a case (of one grid); `None` when it has none.
pub(crate) fn load(
    get: &super::read::Source<'_>,
) -> Result<Option<CorrelationData>, AnalysisError> {
    let read = |id: TableId, cols: [&str; 3]| -> Result<Option<BinnedRows>, AnalysisError> {
        get(id)?
            .map(|(t, p)| BinnedRows::from_table(&t, &p, cols))
            .transpose()
    };
    let lag = ["r_lo", "r_hi", "r"];
    let wave = ["q_lo", "q_hi", "k"];
    let field = |f: Field| -> Result<FieldTables, AnalysisError> {
        let (c, s) = f.tables();
        Ok(FieldTables {
            c: read(c, lag)?,
            s: read(s, wave)?,
        })
    };
    let data = CorrelationData {
        fields: [
            field(Field::Density)?,
            field(Field::Occupation)?,
            field(Field::Velocity)?,
        ],
        box_density: read(TableId::BoxDensity, ["n", "n", "rho"])?,
        box_density_binned: read(TableId::BoxDensityBinned, ["n_lo", "n_hi", "n_mean"])?,
        spacing: read(TableId::Spacing, ["d_lo", "d_hi", "d_mean"])?,
        occupied_length: read(TableId::OccupiedLength, ["l", "l", "l"])?,
        occupied_length_binned: read(TableId::OccupiedLengthBinned, ["l_lo", "l_hi", "l_mean"])?,
        empty_length: read(TableId::EmptyLength, ["l", "l", "l"])?,
        empty_length_binned: read(TableId::EmptyLengthBinned, ["l_lo", "l_hi", "l_mean"])?,
    };
    let any = TableId::CORRELATIONS.iter().any(|&id| data.has(id));
    Ok(any.then_some(data))
}

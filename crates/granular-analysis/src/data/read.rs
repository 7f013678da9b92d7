//! A case's typed tables ([`CaseData`]) from numeric tables: the files a run wrote
//! ([`case_from_files`], a variant's: [`case_variant_from_files`], the further
//! correlation grids': [`case_grids_from_files`]), or tables computed
//! in memory from its accumulator states ([`case_from_tables`], full or a jackknife
//! replica).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use granular_ensemble::config::Case;
use granular_ensemble::saved::SavedRun;
use granular_observe::table::Table;
use granular_observe::table_id::TableId;

use granular_observe::rates::Variant;

use super::correlations::GridData;
use super::{BinnedTable, CaseData, SizeTable, TimeSeries, TransitionTable, VariantTables};
use crate::error::AnalysisError;

/// Every known table of `case` as the run directory holds it (`tables/<case>/*.csv`).
pub fn case_from_files(run: &SavedRun, case: &Case) -> Result<CaseData, AnalysisError> {
    build_case(case, &|id| {
        let table = run.table(case, id)?;
        Ok(table.map(|t| (t, run.table_path(case, id))))
    })
}

/// The tables of `case` under the coarse-graining variant `variant` as the run
/// directory holds them (`tables/<case>/variants/<name>/*.csv`); `None` when it holds
/// none of them.
pub fn case_variant_from_files(
    run: &SavedRun,
    case: &Case,
    variant: Variant,
) -> Result<Option<VariantTables>, AnalysisError> {
    let name = variant.name();
    let tables = build_case(case, &|id| {
        if !TableId::VARIANT.contains(&id) {
            return Ok(None);
        }
        let table = run.variant_table(case, &name, id)?;
        Ok(table.map(|t| (t, run.variant_table_path(case, &name, id))))
    })?;
    Ok((!tables.tables().is_empty()).then_some(VariantTables { variant, tables }))
}

/// The correlation tables of `case` on each further grid of the study as the run
/// directory holds them (`tables/<case>/correlations_B<boxes>/*.csv`); a grid without
/// files is left out.
pub fn case_grids_from_files(run: &SavedRun, case: &Case) -> Result<Vec<GridData>, AnalysisError> {
    let mut out = Vec::new();
    for spec in &run.study().correlation_grids {
        let boxes = spec.boxes;
        let data = super::correlations::load(&|id| {
            let table = run.grid_table(case, boxes, id)?;
            Ok(table.map(|t| (t, run.grid_table_path(case, boxes, id))))
        })?;
        out.extend(data.map(|data| GridData { boxes, data }));
    }
    Ok(out)
}

/// The correlation tables of one further grid from tables in memory (a jackknife
/// replica's, say); `None` when there are none.
pub fn grid_from_tables(
    case: &Case,
    boxes: usize,
    tables: &BTreeMap<TableId, Table>,
) -> Result<Option<GridData>, AnalysisError> {
    let data = super::correlations::load(&|id| {
        Ok(tables.get(&id).map(|t| {
            let dir = granular_observe::correlations::tables::grid_dir_name(boxes);
            (
                t.clone(),
                PathBuf::from(format!("{}/{dir}/{}", case.name, id.file_name())),
            )
        }))
    })?;
    Ok(data.map(|data| GridData { boxes, data }))
}

/// A case from tables already in memory (e.g. a jackknife replica computed from the
/// accumulator state).
pub fn case_from_tables(
    case: &Case,
    tables: &BTreeMap<TableId, Table>,
) -> Result<CaseData, AnalysisError> {
    build_case(case, &|id| {
        Ok(tables.get(&id).map(|t| {
            (
                t.clone(),
                PathBuf::from(format!("{}/{}", case.name, id.file_name())),
            )
        }))
    })
}

/// A table by id, with the path to name in errors.
pub(crate) type Source<'a> =
    dyn Fn(TableId) -> Result<Option<(Table, PathBuf)>, AnalysisError> + 'a;

fn build_case(case: &Case, get: &Source<'_>) -> Result<CaseData, AnalysisError> {
    fn parse<T>(
        got: Option<(Table, PathBuf)>,
        f: impl Fn(&Table, &Path) -> Result<T, AnalysisError>,
    ) -> Result<Option<T>, AnalysisError> {
        got.map(|(t, p)| f(&t, &p)).transpose()
    }
    let ts = |n: TableId| parse(get(n)?, TimeSeries::from_table);
    let st = |n: TableId| parse(get(n)?, SizeTable::from_table);
    let bt = |n: TableId| parse(get(n)?, BinnedTable::from_table);
    use TableId as T;
    Ok(CaseData {
        name: case.name.clone(),
        law: case.law,
        contact: case.contact,
        particles: (case.particles > 0).then_some(case.particles),
        energy: ts(T::Energy)?,
        collisions_total: ts(T::CollisionsTotal)?,
        collisions_elastic: ts(T::CollisionsElastic)?,
        collisions_inelastic: ts(T::CollisionsInelastic)?,
        cluster_count: ts(T::ClusterCount)?,
        cluster_number: st(T::ClusterNumber)?,
        sigma: st(T::Sigma)?,
        uc2: st(T::Uc2)?,
        largest_size: ts(T::LargestSize)?,
        largest_sigma: ts(T::LargestSigma)?,
        transitions: parse(get(T::Transitions)?, TransitionTable::from_table)?,
        fragmentation: st(T::Fragmentation)?,
        split: st(T::Split)?,
        cluster_number_binned: bt(T::ClusterNumberBinned)?,
        sigma_binned: bt(T::SigmaBinned)?,
        uc2_binned: bt(T::Uc2Binned)?,
        fragmentation_binned: bt(T::FragmentationBinned)?,
        split_binned: bt(T::SplitBinned)?,
        aggregate_density: ts(T::AggregateDensity)?,
        aggregate_number: parse(get(T::AggregateNumber)?, |t, p| {
            SizeTable::from_table_with(t, p, "mass")
        })?,
        aggregate_number_binned: bt(T::AggregateNumberBinned)?,
        correlations: super::correlations::load(get)?,
        correlation_grids: Vec::new(),
        variants: Vec::new(),
    })
}

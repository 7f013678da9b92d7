//! `load`: a run directory read back as numbers (what the Python package turns into
//! data frames), through the one reader of run directories, [`SavedRun`]. Tables are
//! the CSV files as written, so every value is the one written, bit for bit.

use crate::error::{Error, input};
use granular_ensemble::config::Case;
use granular_ensemble::rundir::RunDirError;
use granular_ensemble::saved::SavedRun;
use granular_observe::table::Table;
use std::path::Path;

/// Opens the run directory `dir` (bad input when it is not one, or its files do not
/// read).
pub fn load(dir: &Path) -> Result<SavedRun, Error> {
    SavedRun::open(dir).map_err(error)
}

/// A case's tables as written: `(file stem, table)`, in name order.
pub type CaseTables = Vec<(String, Table)>;

/// Every case of `run` with its tables (`tables/<case>/*.csv`), in the study's order.
pub fn tables(run: &SavedRun) -> Result<Vec<(&Case, CaseTables)>, Error> {
    run.cases()
        .iter()
        .map(|case| Ok((case, run.table_files(case).map_err(error)?)))
        .collect()
}

/// A run directory that cannot be read, as bad input naming the file.
fn error(e: RunDirError) -> Error {
    input(e.to_string())
}

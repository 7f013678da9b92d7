//! `status`: where run directories and Slurm studies stand, on the same library call
//! as `granular status`, as JSON the Python layer turns into a list of dicts.

use crate::errors::{to_py, unwritable};
use granular_api::status::StatusPlan;
use pyo3::prelude::*;
use std::path::PathBuf;

/// `status(dirs)`: where each directory stands, as JSON text: a list of objects, each
/// with the lines `granular status` prints for it.
#[pyfunction]
pub fn status(py: Python<'_>, dirs: Vec<PathBuf>) -> PyResult<String> {
    let plan = StatusPlan { dirs };
    let states = py.detach(|| plan.exec()).map_err(to_py)?;
    let mut out = Vec::with_capacity(states.len());
    for s in &states {
        let mut v = serde_json::to_value(s).map_err(unwritable)?;
        v["lines"] = s.lines().into();
        out.push(v);
    }
    serde_json::to_string(&out).map_err(unwritable)
}

//! The native part of the Python package `granular` (`granular._native`). The public
//! functions, their signatures, defaults and docstrings are in `python/granular/`; they
//! call these with their keyword arguments, and these call the library API
//! (`granular_api`) that the command line calls too. Long calls release the GIL and
//! honour Ctrl-C (`wait`).

mod bench;
mod errors;
mod options;
mod status;
mod studies;
mod system;
mod wait;

use pyo3::prelude::*;

/// The program's version and the git revision it was built from.
#[pyfunction]
fn version() -> (String, String) {
    let p = granular_api::program();
    (p.version, p.git_revision)
}

/// The library's defaults for `simulate`, `System`, `run` and `bench` (the Python signatures
/// spell them out; a test checks they agree).
#[pyfunction]
fn defaults(py: Python<'_>) -> PyResult<Bound<'_, pyo3::types::PyDict>> {
    use granular_api::simulate::SimulateRequest;
    let s = SimulateRequest::DEFAULT;
    let d = pyo3::types::PyDict::new(py);
    d.set_item("n", s.system.n)?;
    d.set_item("law", s.system.law.name())?;
    d.set_item("r0", s.system.r0)?;
    d.set_item("delta", s.system.delta)?;
    d.set_item("r", s.system.r)?;
    d.set_item("chi", s.system.chi)?;
    d.set_item("density", s.system.density)?;
    d.set_item("seed", s.system.seed)?;
    d.set_item("realization", s.system.realization)?;
    d.set_item("engine", s.system.engine.name())?;
    d.set_item("soft_a", s.system.soft.a)?;
    d.set_item("contact_time", s.system.soft.contact_time)?;
    d.set_item("diameter", s.system.soft.diameter)?;
    d.set_item("steps_per_contact", s.system.soft.steps_per_contact)?;
    d.set_item("t_max", s.t_max)?;
    d.set_item("checkpoint_seconds", granular_api::run::CHECKPOINT_SECONDS)?;
    d.set_item(
        "repeats",
        granular_api::bench::BenchRequest::DEFAULT.repeats,
    )?;
    Ok(d)
}

/// Event-driven simulation of the one-dimensional freely cooling granular gas (native part).
#[pymodule]
mod _native {
    #[pymodule_export]
    use super::bench::bench;
    #[pymodule_export]
    use super::errors::GranularError;
    #[pymodule_export]
    use super::status::status;
    #[pymodule_export]
    use super::studies::{analyze, figures, load, merge, presets, run};
    #[pymodule_export]
    use super::system::{PySystem, simulate};
    #[pymodule_export]
    use super::{defaults, version};
}

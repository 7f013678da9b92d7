//! `bench`: what the engines cost, on the same plan as `granular bench`, returned as
//! the JSON of `granular bench --json`, which the Python layer turns into a dict.

use crate::errors::{to_py, unwritable};
use crate::options::Options;
use crate::wait::cancellable;
use granular_api::bench::{BenchPlan, BenchRequest};
use granular_core::engine::EngineKind;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The bench's options as a request; errors name the flag as the command line does.
fn bench_request(o: &mut Options<'_>) -> PyResult<BenchRequest> {
    let d = BenchRequest::DEFAULT;
    let engines = (o.get::<Vec<String>>("engines")?.unwrap_or_default().iter())
        .map(|s| {
            s.parse::<EngineKind>()
                .map_err(|e| PyValueError::new_err(format!("--engine: {e}")))
        })
        .collect::<PyResult<Vec<_>>>()?;
    let repeats = match o.get::<i64>("repeats")? {
        None => d.repeats,
        Some(r) => usize::try_from(r)
            .map_err(|_| PyValueError::new_err(format!("--repeats {r}: need at least 1")))?,
    };
    Ok(BenchRequest {
        t_max: o.get("t_max")?,
        projection: o.get("projection")?.unwrap_or(d.projection),
        preset: o.get("preset")?,
        config: o.get("config")?,
        engines,
        phase_at: o.get("phase_at")?.unwrap_or_default(),
        repeats,
        quick: o.get("quick")?.unwrap_or(d.quick),
        wall: o.get("wall")?.unwrap_or(d.wall),
    })
}

/// `bench(**options)`: the report of `granular bench --json`, as JSON text; with
/// `progress`, the table's lines go to `sys.stderr` as they are measured.
#[pyfunction]
#[pyo3(signature = (**options))]
pub fn bench<'py>(py: Python<'py>, options: Option<Bound<'py, PyDict>>) -> PyResult<String> {
    let mut o = Options::new(options, py, "bench");
    let req = bench_request(&mut o)?;
    let progress = o.get("progress")?.unwrap_or(true);
    o.finish()?;
    let plan = BenchPlan::resolve(&req).map_err(to_py)?;
    let (result, raised) = cancellable(py, |cancel, lines| {
        plan.exec(cancel, &|line| {
            if progress {
                lines.say(line);
            }
        })
    });
    if let Some(e) = raised {
        return Err(e);
    }
    serde_json::to_string(&result.map_err(to_py)?).map_err(unwritable)
}

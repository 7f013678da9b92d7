//! Studies and their run directories: `run`, `merge`, `load`, `analyze`, `figures`, on
//! the same plans as the command line (same directories, progress, Ctrl-C and resume).

use crate::errors::{threads, to_py};
use crate::options::Options;
use crate::wait::cancellable;
use granular_api::Error;
use granular_api::analyze::{AnalyzePlan, FiguresPlan};
use granular_api::merge::MergePlan;
use granular_api::progress::Bar;
use granular_api::run::{CHECKPOINT_SECONDS, Resume, RunPlan, RunRequest, parse_shard};
use granular_api::study::StudySource;
use granular_ensemble::driver::Summary;
use granular_ensemble::pool::Silent;
use granular_observe::table::Table;
use numpy::{IntoPyArray, PyArrayMethods};
use pyo3::exceptions::{PyKeyboardInterrupt, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::path::PathBuf;

/// The study named by `config`, `preset` or `toml` (at most one).
fn study(o: &mut Options<'_>) -> PyResult<Option<StudySource>> {
    let config: Option<PathBuf> = o.get("config")?;
    let preset: Option<String> = o.get("preset")?;
    let toml: Option<String> = o.get("toml")?;
    match toml {
        Some(_) if config.is_some() || preset.is_some() => Err(PyValueError::new_err(
            "give a config file, a preset or toml text, not more than one",
        )),
        Some(toml) => Ok(Some(StudySource::Text {
            toml,
            origin: "toml".into(),
        })),
        None => StudySource::choose(config, preset).map_err(to_py),
    }
}

fn summary<'py>(py: Python<'py>, s: &Summary) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("dir", &s.dir)?;
    d.set_item("status", s.status.name())?;
    d.set_item("realizations", s.totals.realizations)?;
    d.set_item("collisions", s.totals.collisions)?;
    d.set_item("wall_seconds", s.totals.wall_seconds)?;
    d.set_item("planned", s.planned)?;
    d.set_item("cases", s.cases.clone())?;
    Ok(d)
}

/// The exception for a run that stopped on Ctrl-C: `KeyboardInterrupt` with the
/// command line's message (how to resume), or whatever else a signal handler raised.
fn interrupted(py: Python<'_>, raised: PyErr, result: Result<Summary, Error>) -> PyErr {
    if !raised.is_instance_of::<PyKeyboardInterrupt>(py) {
        return raised;
    }
    match result {
        Err(e @ Error::Interrupted(_)) => to_py(e),
        _ => raised,
    }
}

/// `run(**options)`: see `granular.run`.
#[pyfunction]
#[pyo3(signature = (**options))]
pub fn run<'py>(
    py: Python<'py>,
    options: Option<Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let mut o = Options::new(options, py, "run");
    let study = study(&mut o)?;
    let out: Option<PathBuf> = o.get("out")?;
    let threads = threads(o.get("threads")?)?;
    let shard = match o.get::<String>("shard")? {
        None => None,
        Some(s) => Some(parse_shard(&s).map_err(PyValueError::new_err)?),
    };
    let resume = match o.get_any("resume")? {
        None => Resume::No,
        Some(v) => match v.extract::<bool>() {
            Ok(true) => Resume::Out,
            Ok(false) => Resume::No,
            Err(_) => Resume::Dir(v.extract::<PathBuf>()?),
        },
    };
    let checkpoint_seconds = o.get("checkpoint_seconds")?.unwrap_or(CHECKPOINT_SECONDS);
    let progress = o.get("progress")?.unwrap_or(true);
    o.finish()?;
    let plan = RunPlan::resolve(RunRequest {
        study,
        out,
        threads,
        shard,
        resume,
        checkpoint_seconds,
    })
    .map_err(to_py)?;
    let (result, raised) = cancellable(py, |cancel, lines| {
        if progress {
            let sink = lines.clone();
            let bar = Bar::with_sink(plan.banner(), Box::new(move |l| sink.say(l)));
            plan.exec(cancel, &bar)
        } else {
            plan.exec(cancel, &Silent)
        }
    });
    if let Some(e) = raised {
        return Err(interrupted(py, e, result));
    }
    summary(py, &result.map_err(to_py)?)
}

/// `merge(dirs, out)`: see `granular.merge`.
#[pyfunction]
pub fn merge<'py>(
    py: Python<'py>,
    dirs: Vec<PathBuf>,
    out: PathBuf,
) -> PyResult<Bound<'py, PyDict>> {
    let plan = MergePlan { dirs, out };
    let s = py.detach(|| plan.exec()).map_err(to_py)?;
    summary(py, &s)
}

/// A case's name, law and tables as `load` returns them.
type LoadedCase = (String, String, Vec<(String, Table)>);

/// `load(dir)`: `(manifest JSON, [(case, law label, [(table, columns, rows x columns
/// array)])])`; the manifest is the typed one the reader parsed, as JSON.
#[pyfunction]
pub fn load<'py>(py: Python<'py>, dir: PathBuf) -> PyResult<(String, Bound<'py, PyList>)> {
    let (manifest, loaded) = py
        .detach(|| -> Result<(String, Vec<LoadedCase>), Error> {
            let run = granular_api::load::load(&dir)?;
            let manifest =
                serde_json::to_string(run.manifest()).map_err(|e| Error::Failed(Box::new(e)))?;
            let cases = granular_api::load::tables(&run)?
                .into_iter()
                .map(|(case, tables)| (case.name.clone(), case.law.label(), tables))
                .collect();
            Ok((manifest, cases))
        })
        .map_err(to_py)?;
    let cases = PyList::empty(py);
    for (name, law, list) in loaded {
        let tables = PyList::empty(py);
        for (stem, table) in list {
            let (rows, cols) = (table.rows.len(), table.columns.len());
            let flat: Vec<f64> = table.rows.into_iter().flatten().collect();
            let array = flat.into_pyarray(py).reshape([rows, cols])?;
            tables.append((stem, table.columns, array))?;
        }
        cases.append((name, law, tables))?;
    }
    Ok((manifest, cases))
}

/// `analyze(dir, progress)`: the analysis output as JSON text.
#[pyfunction]
pub fn analyze(py: Python<'_>, dir: PathBuf, progress: bool) -> PyResult<String> {
    let plan = AnalyzePlan { dir };
    let (result, raised) = cancellable(py, |_, lines| {
        plan.exec(&|line| {
            if progress {
                lines.say(line);
            }
        })
    });
    if let Some(e) = raised {
        return Err(e);
    }
    let out = result.map_err(to_py)?;
    serde_json::to_string(&out).map_err(|e| to_py(Error::Failed(Box::new(e))))
}

/// `figures(dir)`: the files written.
#[pyfunction]
pub fn figures(py: Python<'_>, dir: PathBuf) -> PyResult<Vec<PathBuf>> {
    let plan = FiguresPlan { dir };
    py.detach(|| plan.exec()).map_err(to_py)
}

/// `presets()`: `[(name, TOML text)]`.
#[pyfunction]
pub fn presets() -> Vec<(&'static str, &'static str)> {
    granular_api::presets::PRESETS.to_vec()
}

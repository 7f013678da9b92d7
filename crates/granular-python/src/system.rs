//! `simulate` and `System`: one realization, as arrays.

use crate::errors::{count, to_py};
use crate::options::Options;
use crate::wait::cancellable;
use granular_api::simulate::{SimulatePlan, SimulateRequest};
use granular_api::system::{System, SystemRequest};
use granular_core::engine::EngineKind;
use granular_core::engine::soft::SoftSettings;
use granular_core::restitution::LawKind;
use granular_core::ring::Snapshot;
use granular_observe::clusters::Cluster;
use numpy::{IntoPyArray, PyArrayMethods};
use pyo3::exceptions::{PyKeyboardInterrupt, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::{Mutex, MutexGuard, TryLockError};

/// The system options shared by `simulate` and `System` (defaults: the paper's).
fn system_request(o: &mut Options<'_>) -> PyResult<SystemRequest> {
    let d = SystemRequest::DEFAULT;
    let engine = match o.get::<String>("engine")? {
        None => d.engine,
        Some(s) => s
            .parse::<EngineKind>()
            .map_err(|e| PyValueError::new_err(format!("--engine: {e}")))?,
    };
    let law = match o.get::<String>("law")? {
        // the soft engine runs the soft law, as `granular simulate --engine soft`
        None if engine == EngineKind::Soft => LawKind::Soft,
        None => d.law,
        Some(s) => s
            .parse::<LawKind>()
            .map_err(|e| PyValueError::new_err(format!("--law: {e}")))?,
    };
    let int = |o: &mut Options<'_>, key: &str, default: u64| -> PyResult<u64> {
        o.get::<i64>(key)?.map_or(Ok(default), |v| count(key, v))
    };
    Ok(SystemRequest {
        n: int(o, "n", d.n)?,
        law,
        r0: o.get("r0")?.unwrap_or(d.r0),
        delta: o.get("delta")?.unwrap_or(d.delta),
        r: o.get("r")?,
        chi: o.get("chi")?.unwrap_or(d.chi),
        density: o.get("density")?.unwrap_or(d.density),
        seed: int(o, "seed", d.seed)?,
        realization: int(o, "realization", d.realization)?,
        engine,
        soft: SoftSettings {
            a: o.get("soft_a")?.unwrap_or(d.soft.a),
            contact_time: o.get("contact_time")?.unwrap_or(d.soft.contact_time),
            diameter: o.get("diameter")?.unwrap_or(d.soft.diameter),
            steps_per_contact: o
                .get("steps_per_contact")?
                .unwrap_or(d.soft.steps_per_contact),
            ..d.soft
        },
    })
}

/// A per-cluster array: its name and how to read it from a cluster.
type Column<T> = (&'static str, fn(&Cluster) -> T);

/// Positions wrapped into `[0, L)`, in label order.
fn wrapped(s: &Snapshot) -> Vec<f64> {
    (0..s.len()).map(|i| s.wrapped(i)).collect()
}

/// `simulate(**options)`: see `granular.simulate`.
#[pyfunction]
#[pyo3(signature = (**options))]
pub fn simulate<'py>(
    py: Python<'py>,
    options: Option<Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let mut o = Options::new(options, py, "simulate");
    let system = system_request(&mut o)?;
    let req = SimulateRequest {
        system,
        t_max: o.get("t_max")?.unwrap_or(SimulateRequest::DEFAULT.t_max),
        times: o.get("times")?,
        snapshots: o.get("snapshots")?.unwrap_or(false),
    };
    o.finish()?;
    let plan = SimulatePlan::resolve(&req).map_err(to_py)?;
    let (trace, raised) = cancellable(py, |cancel, _| plan.exec(Some(cancel)));
    if let Some(e) = raised {
        return Err(e);
    }
    let trace = trace.map_err(to_py)?;
    let out = PyDict::new(py);
    out.set_item("engine", trace.engine)?;
    out.set_item("n", plan.system.init.n)?;
    out.set_item("length", plan.system.init.length())?;
    out.set_item("law", plan.system.law.label())?;
    out.set_item("collisions_total", trace.counters.collisions)?;
    out.set_item("elastic_total", trace.counters.elastic)?;
    out.set_item("inelastic_total", trace.counters.inelastic)?;
    out.set_item("events", trace.events)?;
    out.set_item("wall_seconds", trace.wall_seconds)?;
    out.set_item("collisions_per_second", trace.collisions_per_second())?;
    if plan.snapshots {
        let (k, n) = (trace.snapshots.len(), plan.system.init.n);
        let mut x = Vec::with_capacity(k * n);
        let mut u = Vec::with_capacity(k * n);
        for s in &trace.snapshots {
            x.extend(wrapped(s));
            u.extend_from_slice(&s.u);
        }
        out.set_item("positions", x.into_pyarray(py).reshape([k, n])?)?;
        out.set_item("velocities", u.into_pyarray(py).reshape([k, n])?)?;
    }
    out.set_item("times", trace.times.into_pyarray(py))?;
    out.set_item("energy", trace.energy.into_pyarray(py))?;
    out.set_item("collisions", trace.collisions_at.into_pyarray(py))?;
    out.set_item("elastic", trace.elastic_at.into_pyarray(py))?;
    out.set_item("inelastic", trace.inelastic_at.into_pyarray(py))?;
    Ok(out)
}

/// One realization in memory (see `granular.System`).
#[pyclass(module = "granular._native", name = "System")]
#[derive(Debug)]
pub struct PySystem {
    inner: Mutex<System>,
    boxes: usize,
}

impl PySystem {
    /// The system, locked. Another thread may hold it in `advance` with the GIL
    /// released; waiting for it releases the GIL too (holding it would deadlock).
    fn lock(&self, py: Python<'_>) -> PyResult<MutexGuard<'_, System>> {
        loop {
            match self.inner.try_lock() {
                Ok(guard) => return Ok(guard),
                Err(TryLockError::WouldBlock) => py.detach(|| drop(self.inner.lock())),
                Err(TryLockError::Poisoned(_)) => {
                    return Err(PyValueError::new_err(
                        "System: a previous call failed midway",
                    ));
                }
            }
        }
    }

    fn with<T>(&self, py: Python<'_>, f: impl FnOnce(&System) -> T) -> PyResult<T> {
        let guard = self.lock(py)?;
        Ok(f(&guard))
    }
}

#[pymethods]
impl PySystem {
    #[new]
    #[pyo3(signature = (**options))]
    fn new(py: Python<'_>, options: Option<Bound<'_, PyDict>>) -> PyResult<Self> {
        let mut o = Options::new(options, py, "System");
        let req = system_request(&mut o)?;
        let boxes = match o.get::<i64>("boxes")? {
            None => None,
            Some(b) if b >= 1 => usize::try_from(b).ok(),
            Some(b) => {
                return Err(PyValueError::new_err(format!(
                    "boxes = {b}: need at least 1"
                )));
            }
        };
        o.finish()?;
        let plan = req.resolve().map_err(to_py)?;
        let system = System::new(&plan).map_err(to_py)?;
        Ok(PySystem {
            boxes: boxes.unwrap_or(plan.init.n),
            inner: Mutex::new(system),
        })
    }

    /// Advances to time `t` (Ctrl-C stops it, and the system stays at the time reached).
    fn advance(&self, py: Python<'_>, t: f64) -> PyResult<()> {
        let mut s = self.lock(py)?;
        let system = &mut *s;
        let (result, raised) = cancellable(py, |cancel, _| system.advance(t, Some(cancel)));
        if let Some(e) = raised {
            return Err(if e.is_instance_of::<PyKeyboardInterrupt>(py) {
                PyKeyboardInterrupt::new_err(format!(
                    "interrupted at t = {}: call advance again to go on",
                    system.time()
                ))
            } else {
                e
            });
        }
        result.map_err(to_py)
    }

    #[getter]
    fn time(&self, py: Python<'_>) -> PyResult<f64> {
        self.with(py, System::time)
    }

    #[getter]
    fn n(&self, py: Python<'_>) -> PyResult<usize> {
        self.with(py, |s| s.plan().init.n)
    }

    #[getter]
    fn length(&self, py: Python<'_>) -> PyResult<f64> {
        self.with(py, |s| s.plan().init.length())
    }

    #[getter]
    fn boxes(&self) -> usize {
        self.boxes
    }

    #[getter]
    fn engine(&self, py: Python<'_>) -> PyResult<&'static str> {
        self.with(py, System::engine)
    }

    #[getter]
    fn law(&self, py: Python<'_>) -> PyResult<String> {
        self.with(py, |s| s.plan().law.label())
    }

    #[getter]
    fn energy(&self, py: Python<'_>) -> PyResult<f64> {
        self.with(py, System::energy)
    }

    #[getter]
    fn events(&self, py: Python<'_>) -> PyResult<u64> {
        self.with(py, System::events)
    }

    /// `(collisions, elastic, inelastic)` so far.
    #[getter]
    fn collisions(&self, py: Python<'_>) -> PyResult<(u64, u64, u64)> {
        self.with(py, |s| {
            let c = s.counters();
            (c.collisions, c.elastic, c.inelastic)
        })
    }

    #[getter]
    fn positions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, numpy::PyArray1<f64>>> {
        let x = self.with(py, |s| wrapped(&s.snapshot()))?;
        Ok(x.into_pyarray(py))
    }

    #[getter]
    fn unwrapped_positions<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<Bound<'py, numpy::PyArray1<f64>>> {
        let x = self.with(py, |s| s.snapshot().x)?;
        Ok(x.into_pyarray(py))
    }

    #[getter]
    fn velocities<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, numpy::PyArray1<f64>>> {
        let u = self.with(py, |s| s.snapshot().u)?;
        Ok(u.into_pyarray(py))
    }

    /// The clusters now, as a dict of arrays (one entry per cluster, in ring order from
    /// box 0) and `owner` (the cluster of each particle).
    #[pyo3(signature = (boxes = None))]
    fn clusters<'py>(&self, py: Python<'py>, boxes: Option<i64>) -> PyResult<Bound<'py, PyDict>> {
        let b = match boxes {
            None => self.boxes,
            Some(b) if b >= 1 => usize::try_from(b).unwrap_or(self.boxes),
            Some(b) => {
                return Err(PyValueError::new_err(format!(
                    "boxes = {b}: need at least 1"
                )));
            }
        };
        let frame = self.with(py, |s| s.frame(b))?;
        let c = frame.clusters();
        let out = PyDict::new(py);
        out.set_item("boxes_total", b)?;
        let counts: [Column<u32>; 4] = [
            ("size", |c| c.size),
            ("start", |c| c.start),
            ("first_box", |c| c.first_box),
            ("boxes", |c| c.boxes),
        ];
        for (name, field) in counts {
            out.set_item(
                name,
                c.iter().map(field).collect::<Vec<_>>().into_pyarray(py),
            )?;
        }
        let values: [Column<f64>; 2] = [("u_c", |c| c.u_c), ("sigma", |c| c.sigma)];
        for (name, field) in values {
            out.set_item(
                name,
                c.iter().map(field).collect::<Vec<_>>().into_pyarray(py),
            )?;
        }
        out.set_item("owner", frame.owners().into_pyarray(py))?;
        Ok(out)
    }
}

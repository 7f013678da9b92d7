//! The bench's ensemble measurements: the speed-up of a small study from one thread to
//! every core (and that its tables stay bitwise identical), and the cost of observing
//! one realization at every scheduled time beside the bare engine stopping at the same
//! times.

use super::check_cancel;
use crate::error::{Error, input};
use crate::program;
use granular_core::engine::fast::FastEngine;
use granular_core::engine::throughput::{Clock, median};
use granular_core::engine::{Engine, EngineError};
use granular_core::restitution::Step;
use granular_ensemble::config::Config;
use granular_ensemble::driver::{self, Launch};
use granular_ensemble::run::Silent;
use granular_ensemble::rundir::Status;
use granular_ensemble::study::Study;
use granular_observe::observer::Observer;
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::{Duration, Instant};

/// A study run with one thread and with all, by the wall clock.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Scaling {
    /// Realizations of the study's one case.
    pub realizations: u64,
    /// Their last time.
    pub t_max: f64,
    /// Threads of the second run (every available core).
    pub threads: usize,
    /// Wall seconds with one thread.
    pub seconds_one_thread: f64,
    /// Wall seconds with [`Scaling::threads`].
    pub seconds_all_threads: f64,
    /// The first over the second.
    pub speedup: f64,
    /// Whether the two runs wrote the same table files, byte for byte.
    pub tables_identical: bool,
}

/// One realization with and without observation.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Observation {
    /// Its last time.
    pub t_max: f64,
    /// Observation times of the schedule.
    pub observation_times: usize,
    /// Where the engine stops: the observation times and the transition intervals'
    /// frames (every interval dt between base times, at most 16 per row).
    pub stops: usize,
    /// Median seconds of the engine alone, stopping at every stop.
    pub seconds_engine_only: f64,
    /// Median seconds with the observer at every stop.
    pub seconds_with_observation: f64,
    /// The relative cost of observing, where the clock resolved both runs.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub overhead: Option<f64>,
}

impl Scaling {
    /// The line of the bench's table.
    #[must_use]
    pub fn line(&self) -> String {
        format!(
            "1 thread {:.2} s, {} threads {:.2} s: speed-up {:.2}x; tables bitwise identical: {}",
            self.seconds_one_thread,
            self.threads,
            self.seconds_all_threads,
            self.speedup,
            self.tables_identical
        )
    }
}

impl Observation {
    /// The line of the bench's table.
    #[must_use]
    pub fn line(&self) -> String {
        format!(
            "engine only {:.3} s (stopping at the same {} times), with observation at {} times and \
             the transitions' frames {:.3} s: overhead {}%",
            self.seconds_engine_only,
            self.stops,
            self.observation_times,
            self.seconds_with_observation,
            self.overhead
                .map_or_else(|| "<res".to_string(), |x| format!("{:+.2}", 100.0 * x))
        )
    }
}

/// The paper's system (`N = n`, `r0 = 0.1`, `delta = 0.004`) as a study of
/// `realizations` observed at powers of two up to `t_max`.
fn study(n: u64, realizations: u64, t_max: f64) -> Result<Study, Error> {
    let text = format!(
        "version = 1\nname = \"bench\"\n[system]\nn = {n}\n[dynamics]\nlaw = \"step\"\nr0 = 0.1\ndelta = 0.004\n\
         [ensemble]\nrealizations = {realizations}\nseed = 99\nblocks = 4\n\
         [observe]\ntimes = {{ kind = \"powers_of_two\", t_max = {t_max} }}\n"
    );
    let config = Config::from_toml(&text, "bench").map_err(|e| input(e.0))?;
    Study::new(&config, program()).map_err(|e| input(e.0))
}

/// The table files of the run directory `dir`, by `case/file`.
fn tables(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    let mut out = BTreeMap::new();
    let Ok(cases) = std::fs::read_dir(dir.join("tables")) else {
        return out;
    };
    for case in cases.flatten() {
        for f in std::fs::read_dir(case.path())
            .into_iter()
            .flatten()
            .flatten()
        {
            if let Ok(bytes) = std::fs::read(f.path()) {
                out.insert(
                    format!(
                        "{}/{}",
                        case.file_name().to_string_lossy(),
                        f.file_name().to_string_lossy()
                    ),
                    bytes,
                );
            }
        }
    }
    out
}

/// A fresh scratch directory for the scaling runs (one per call, even for calls side
/// by side in one process).
fn scratch() -> PathBuf {
    static CALLS: AtomicU64 = AtomicU64::new(0);
    let k = CALLS.fetch_add(1, Ordering::Relaxed);
    std::env::temp_dir().join(format!("granular-bench-{}-{k}", std::process::id()))
}

/// `realizations` of the paper's system to `t_max`, run with one thread and with every
/// core into a scratch directory (removed afterwards).
pub fn scaling(realizations: u64, t_max: f64, cancel: &AtomicBool) -> Result<Scaling, Error> {
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let study = study(20_000, realizations, t_max)?;
    let tmp = scratch();
    let _ = std::fs::remove_dir_all(&tmp);
    let runs = (|| -> Result<Vec<f64>, Error> {
        let mut seconds = Vec::new();
        for (k, th) in [1, threads].into_iter().enumerate() {
            check_cancel(cancel)?;
            let launch = Launch {
                threads: th,
                shard: None,
                checkpoint: Duration::from_secs(3600),
                cancel,
            };
            let start = Instant::now();
            let summary = driver::run_new(&study, &tmp.join(format!("run{k}")), &launch, &Silent)?;
            if summary.status != Status::Complete {
                return Err(Error::Cancelled);
            }
            seconds.push(start.elapsed().as_secs_f64());
        }
        Ok(seconds)
    })();
    let identical = tables(&tmp.join("run0")) == tables(&tmp.join("run1"));
    let _ = std::fs::remove_dir_all(&tmp);
    let seconds = runs?;
    Ok(Scaling {
        realizations,
        t_max,
        threads,
        seconds_one_thread: seconds[0],
        seconds_all_threads: seconds[1],
        speedup: seconds[0] / seconds[1],
        tables_identical: identical,
    })
}

/// One realization of the paper's system to `t_max`, stopping at every stop of its
/// schedule, timed bare and with the observer (`repeats` interleaved pairs, medians).
pub fn observation(
    t_max: f64,
    repeats: usize,
    clock: Clock,
    cancel: &AtomicBool,
) -> Result<Observation, Error> {
    let study = study(20_000, 1, t_max)?;
    let ring = study
        .init
        .sample(study.seed(), 0)
        .map_err(|e| input(e.to_string()))?;
    let law = Step {
        r0: 0.1,
        delta: 0.004,
    };
    let stops = study.plan.stops();
    let engine_failed = |e: EngineError| Error::Failed(Box::new(e));
    let (mut bare, mut observed) = (Vec::new(), Vec::new());
    for _ in 0..repeats.max(1) {
        for with in [false, true] {
            check_cancel(cancel)?;
            let mut engine = FastEngine::new(ring.clone(), law);
            let mut observer = Observer::new(&study.schedule, &study.plan, study.boxes);
            let start = (clock.seconds)();
            for (k, stop) in stops.iter().enumerate() {
                engine.advance(stop.time).map_err(engine_failed)?;
                if with {
                    observer.observe(k, &engine.snapshot(), &|| engine.counters());
                }
            }
            let s = (clock.seconds)() - start;
            if with {
                observed.push(s);
            } else {
                bare.push(s);
            }
            std::hint::black_box(observer.finish());
        }
    }
    let (a, b) = (median(&bare), median(&observed));
    Ok(Observation {
        t_max,
        observation_times: study.schedule.len(),
        stops: stops.len(),
        seconds_engine_only: a,
        seconds_with_observation: b,
        overhead: (clock.resolves(a) && clock.resolves(b)).then(|| b / a - 1.0),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The structure of the two measurements on a small workload, never their numbers.
    #[test]
    fn scaling_and_observation_report_what_they_ran() {
        let never = AtomicBool::new(false);
        let s = scaling(2, 4.0, &never).unwrap();
        assert!(s.tables_identical);
        assert_eq!((s.realizations, s.t_max), (2, 4.0));
        assert!(s.threads >= 1 && s.seconds_one_thread > 0.0);
        let o = observation(4.0, 1, Clock::wall(), &never).unwrap();
        assert!(o.stops >= o.observation_times && o.observation_times > 0);
        assert_eq!(o.overhead.is_some(), {
            let c = Clock::wall();
            c.resolves(o.seconds_engine_only) && c.resolves(o.seconds_with_observation)
        });
        let now = AtomicBool::new(true);
        assert!(matches!(scaling(2, 4.0, &now), Err(Error::Cancelled)));
        assert!(matches!(
            observation(4.0, 1, Clock::wall(), &now),
            Err(Error::Cancelled)
        ));
    }
}

//! Running one realization: initial state, engine, observation along the schedule.

use crate::study::Study;
use granular_core::engine::{Counters, Engine, EngineError, EngineVisitor};
use granular_core::ring::RingError;
use granular_observe::observer::Observer;
use granular_observe::tally::Tally;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// The result of one realization.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// Its observations.
    pub tally: Tally,
    /// Final collision counts.
    pub counters: Counters,
    /// Wall time it took.
    pub seconds: f64,
}

/// Why a realization did not finish.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RealizationError {
    /// The engine stopped (e.g. inelastic collapse).
    #[error(transparent)]
    Engine(#[from] EngineError),
    /// The initial state could not be built.
    #[error(transparent)]
    Init(#[from] RingError),
    /// The case's engine cannot run its law.
    #[error("{0}")]
    Unsupported(String),
    /// Stopped by request.
    #[error("cancelled")]
    Cancelled,
}

/// Drives `engine` along the study's stops (its observation times and the ends of
/// its transition intervals, `Study::plan`), observing at each. Between stops it
/// advances in slices of `t/64` (at least 1) so a cancellation takes effect quickly.
/// Neither slicing nor the stops change anything else (no engine's trajectory depends
/// on where `advance` stops); `granular_api::system::System::advance` (`granular
/// simulate`, the Python package) slices by the same rule.
pub fn observe<E: Engine>(
    mut engine: E,
    study: &Study,
    case: usize,
    cancel: &AtomicBool,
) -> Result<(Tally, Counters), RealizationError> {
    let mut observer = Observer::new(&study.schedule, &study.plan, study.boxes_of(case))
        .with_correlations(study.correlations_of(case).as_ref())
        .with_correlation_grids(&study.correlation_grids_of(case));
    for (k, stop) in study.plan.stops().iter().enumerate() {
        let t = stop.time;
        let slice = (t / 64.0).max(1.0);
        loop {
            let to = (engine.now() + slice).min(t);
            engine.advance(to)?;
            if cancel.load(Ordering::Relaxed) {
                return Err(RealizationError::Cancelled);
            }
            if to >= t {
                break;
            }
        }
        observer.observe(k, &engine.snapshot(), &|| engine.counters());
    }
    Ok((observer.finish(), engine.counters()))
}

struct Observe<'a> {
    study: &'a Study,
    case: usize,
    cancel: &'a AtomicBool,
}

impl EngineVisitor for Observe<'_> {
    type Output = Result<(Tally, Counters), RealizationError>;
    fn visit<E: Engine + Send + 'static>(self, engine: E) -> Self::Output {
        observe(engine, self.study, self.case, self.cancel)
    }
}

/// Runs realization `r` of case `case` of `study`.
pub fn run_realization(
    study: &Study,
    case: usize,
    r: u64,
    cancel: &AtomicBool,
) -> Result<Outcome, RealizationError> {
    let start = Instant::now();
    let ring = study.init_of(case).sample(study.seed(), r)?;
    let law = study.cases[case].law;
    let observe = Observe {
        study,
        case,
        cancel,
    };
    let (tally, counters) = study
        .engine
        .build_for(ring, &law, observe)
        .map_err(|e| RealizationError::Unsupported(e.to_string()))??;
    Ok(Outcome {
        tally,
        counters,
        seconds: start.elapsed().as_secs_f64(),
    })
}

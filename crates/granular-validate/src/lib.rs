//! Validation against exact results (SPEC §5).
//!
//! Each validation study is an ordinary study run through the whole pipeline (engine,
//! observer, exact accumulators, run directory, tables); the checks read its tables and
//! compare them with exact theory. Every check carries its reference and its tolerance.
//!
//! | group | quantity | exact | source |
//! | --- | --- | --- | --- |
//! | sticky gas | `E t^{2/3}` | `0.2214` | Frachebourg, PRL 82, 1502 (1999); computed in `granular_analysis::theory` |
//! | sticky gas | `n t^{2/3} -> a`, from a fit `a - b t^{-1/3}` | `a` | FMP, Physica A 279, 69 (2000); computed |
//! | sticky gas | `<M> / t^{2/3} -> 1/a` | | same |
//! | sticky gas | `t^{4/3} N(M,t)` against `f(M/t^{2/3})` | FMP eq. 105 | computed |
//! | Haff | `E(t)/E0` against `1/(1 + t/t0)^2`, `t0 = sqrt(pi)/((1-r^2) rho sqrt(T0))` | | SPEC §5 |
//! | Haff | `E/E0` against `exp(-(1-r^2) tau)`, `tau = 2 C/N` | | SPEC §5 |
//! | inelastic | `E t^{2/3}` of the step law for `t_c << t << t1` | sticky value | Shinde et al., PRE 79, 021303 (2009) |
//! | inelastic | large-`m` `N(m,t)` against the sticky gas's | ratio 1 | same |
//! | inelastic, ghost engine | the two inelastic checks, the study run with the ghost engine from `t = 0` | the same | the same |
//! | hybrid engine after its hand-off | `E`, collisions per particle and large-`m` `N(m,t)` at t = 1024, 2048, hybrid over fast engine on the same realizations | ratio 1 | the hand-off is exact |
//! | soft contacts | two-body `r(v)` of the soft engine over decades of `v`, `chi = 1/5, 1, 2` | the integrated equation of motion | `soft::two_body` |
//! | soft contacts | `(1 - r)/(v/delta)^chi` at small `v` | 1 | first-order theory |
//! | soft contacts | total energy with the damping off; second-order convergence | 1; 4 | velocity Verlet |
//! | soft gas | `E(t)` and clusters per box, soft engine / fast engine with the tabulated `r(v)` | 1 | same physics |
//!
//! Two tiers: [`Tier::Fast`] (small systems, loose tolerances; runs in the default
//! tests) and [`Tier::Full`] (sized so the statistical error is well below the
//! tolerance; `granular validate`).

mod checks;
mod soft;
mod studies;

pub use checks::{Check, Report};
pub use studies::{Tier, ValidationStudy, studies};

use granular_ensemble::driver::{self, DriverError, Launch};
use granular_ensemble::pool::Progress;
use granular_ensemble::rundir::Status;
use granular_ensemble::study::{ProgramInfo, Study};
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// A validation that could not be carried out (as opposed to one that failed).
#[derive(Debug, thiserror::Error)]
pub enum ValidateError {
    /// Running a validation study failed.
    #[error("validation study {study}: {error}")]
    Run {
        /// Study name.
        study: String,
        /// Why.
        error: DriverError,
    },
    /// A table is missing or unreadable.
    #[error("{0}")]
    Table(String),
    /// A soft-contact check could not be carried out.
    #[error("soft-contact validation: {0}")]
    Soft(String),
    /// A study stopped on request (`cancel`) before it was complete: no checks were
    /// evaluated.
    #[error("validation study {study} interrupted: no report written")]
    Interrupted {
        /// Study name.
        study: String,
    },
}

/// Runs every study of `tier` under `out` (one run directory each) and evaluates the
/// checks. `progress` sees each study's realizations. Once `cancel` is set, the study
/// under way saves what it finished and stops, and no check is evaluated:
/// [`ValidateError::Interrupted`].
pub fn run(
    tier: Tier,
    out: &Path,
    threads: usize,
    program: &ProgramInfo,
    cancel: &AtomicBool,
    progress: &dyn Progress,
    mut on_study: impl FnMut(&str),
) -> Result<Report, ValidateError> {
    let start = Instant::now();
    let mut checks = Vec::new();
    let mut runs = Vec::new();
    for vs in studies(tier) {
        on_study(vs.name);
        let config =
            granular_ensemble::config::Config::from_toml(&vs.toml, vs.name).map_err(|e| {
                ValidateError::Run {
                    study: vs.name.into(),
                    error: e.into(),
                }
            })?;
        let study = Study::new(&config, program.clone()).map_err(|e| ValidateError::Run {
            study: vs.name.into(),
            error: e.into(),
        })?;
        let dir = out.join(vs.name);
        let launch = Launch {
            threads,
            shard: None,
            checkpoint: Duration::from_secs(30),
            cancel,
        };
        let summary = driver::run_new(&study, &dir, &launch, progress).map_err(|error| {
            ValidateError::Run {
                study: vs.name.into(),
                error,
            }
        })?;
        if summary.status != Status::Complete {
            return Err(ValidateError::Interrupted {
                study: vs.name.into(),
            });
        }
        runs.push((vs, dir));
    }
    let stopped = |study: &str| {
        if cancel.load(Ordering::SeqCst) {
            Err(ValidateError::Interrupted {
                study: study.into(),
            })
        } else {
            Ok(())
        }
    };
    stopped("the checks")?;
    for (vs, dir) in &runs {
        checks.extend((vs.evaluate)(dir, out, tier)?);
    }
    let soft = "soft contacts, two-body and integrator";
    on_study(soft);
    checks.extend(soft::direct(tier)?);
    stopped(soft)?;
    Ok(Report {
        tier,
        checks,
        seconds: start.elapsed().as_secs_f64(),
    })
}

//! The library API of `granular`: what the `granular` command and the Python package
//! both call.
//!
//! A front end turns what it was given (flags, keyword arguments) into a *request*
//! ([`run::RunRequest`], [`simulate::SimulateRequest`], ...), whose `resolve` checks
//! every value and names the one that is wrong; the result is a *plan*
//! ([`run::RunPlan`], [`simulate::SimulatePlan`], [`merge::MergePlan`],
//! [`analyze::AnalyzePlan`], [`analyze::FiguresPlan`], [`reproduce::ReproducePlan`],
//! [`validate::ValidatePlan`], [`bench::BenchPlan`], [`status::StatusPlan`]) that holds
//! only checked, typed values, and whose `exec` does the work. Plans compose:
//! [`reproduce::ReproducePlan`] is a run plan, an analysis plan and a figures plan.
//! Printing is the front end's: `exec` returns what it did (the bench and the status
//! as serializable reports, with the lines of their tables), and long work hands its
//! lines to a sink the front end gives.
//!
//! Errors are one [`Error`] with the three kinds front ends tell apart (bad input,
//! interrupted, failed).
//!
//! ```
//! use granular_api::simulate::{SimulatePlan, SimulateRequest};
//! use granular_api::system::SystemRequest;
//! let plan = SimulatePlan::resolve(&SimulateRequest {
//!     system: SystemRequest { n: 200, ..SystemRequest::default() },
//!     t_max: 16.0,
//!     ..SimulateRequest::default()
//! })
//! .unwrap();
//! let trace = plan.exec(None).unwrap();
//! assert_eq!(trace.times, [1.0, 2.0, 4.0, 8.0, 16.0]);
//! assert!(trace.energy[4] < trace.energy[0]); // the gas cools
//! assert_eq!(trace.counters.collisions, trace.collisions_at[4]);
//! ```

pub mod analyze;
pub mod bench;
pub mod error;
pub mod load;
pub mod merge;
pub mod presets;
pub mod progress;
pub mod reproduce;
pub mod run;
pub mod simulate;
pub mod spacetime;
pub mod status;
pub mod study;
pub mod system;
pub mod validate;

pub use error::Error;
pub use granular_ensemble::driver::Summary;
pub use granular_ensemble::study::ProgramInfo;

/// This program's identity, as run manifests record it: the same for the command line
/// and the Python package built from one checkout, so either can resume or merge what
/// the other wrote.
#[must_use]
pub fn program() -> ProgramInfo {
    ProgramInfo {
        name: "granular".into(),
        version: env!("CARGO_PKG_VERSION").into(),
        git_revision: env!("GRANULAR_GIT_REVISION").into(),
        build: env!("GRANULAR_BUILD_ID").into(),
        toolchain: env!("GRANULAR_BUILD_TOOLCHAIN").into(),
    }
}

/// Worker threads: the number asked for (at least 1), or every available core.
pub fn threads(requested: Option<usize>) -> Result<usize, Error> {
    match requested {
        Some(0) => Err(error::input("--threads 0: need at least 1")),
        Some(t) => Ok(t),
        None => Ok(std::thread::available_parallelism().map_or(1, |n| n.get())),
    }
}

//! Ensembles of realizations of the granular gas.
//!
//! A [`config::Config`] (TOML) becomes a [`study::Study`]: cases, schedule, initial
//! conditions, and a fingerprint. [`realization`] runs one realization of one case;
//! [`run`] runs many in parallel into exactly mergeable case states; [`rundir`] is the
//! directory layout on disk; [`driver`] ties it together: new runs, resumes, merges.
//! [`saved`] reads a run directory back, for everything downstream of a run.

pub mod config;
pub mod driver;
pub mod observe;
pub mod realization;
pub mod run;
pub mod rundir;
pub mod saved;
pub mod soft;
pub mod study;

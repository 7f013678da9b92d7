//! Ensembles of realizations of the granular gas.
//!
//! A [`config::Config`] (TOML) becomes a [`study::Study`]: cases, schedule, initial
//! conditions, and a fingerprint. [`realization`] computes one realization of one case;
//! [`pool`] computes many in parallel into exactly mergeable case states; [`rundir`] is
//! the directory layout on disk; [`driver`] ties it together: new runs, resumes, merges.
//! [`saved`] reads a run directory back, for everything downstream of a run; [`sweep`]
//! makes a study's cases over several sizes and `r0`.

pub mod config;
pub mod driver;
pub mod observe;
pub mod pool;
pub mod realization;
pub mod rundir;
pub mod saved;
pub mod soft;
pub mod study;
pub mod sweep;

//! Coarse-grained observables of the granular gas (SPEC §2–3).
//!
//! The pipeline, in module order: a [`schedule`] says when to look and a
//! [`rates::RatePlan`] where the engine stops for the transition rates (every interval
//! `dt` between observation times, and the coarse-graining variants); the [`observer`]
//! turns each snapshot into a [`clusters::Frame`] (boxes, clusters, per-cluster
//! statistics, successors) and adds it to a [`tally::Tally`] of exact sums
//! ([`exact::ExactSum`]); a [`state::CaseState`] keeps one tally per jackknife block and
//! the realizations done; [`tables`] turns blocks into the [`table::Table`]s a run writes,
//! each named by a [`table_id::TableId`]. With a correlation grid, the observer also
//! measures the [`correlations`] of the coarse-grained fields (`docs/correlations.md`).
//! Measuring never changes the engine, and every sum merges exactly, so results do not
//! depend on thread count, shard split or resume point.

pub mod clusters;
pub mod correlations;
pub mod exact;
pub mod jackknife;
pub mod observer;
pub mod rate_tables;
pub mod rates;
pub mod schedule;
pub mod state;
pub mod table;
pub mod table_id;
pub mod tables;
pub mod tally;

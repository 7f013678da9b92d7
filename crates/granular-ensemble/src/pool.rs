//! The thread pool and the exact accumulation of a study's realizations.
//!
//! The work is every (realization, case) pair of the requested realization range that
//! the case states do not hold yet. Workers of a rayon pool compute realizations and
//! send their tallies to the calling thread, which adds them to the case states
//! (exactly, so the order of arrival does not matter), reports progress, and calls the
//! checkpoint hook every `checkpoint` interval and at the end. A cancellation (the
//! `cancel` flag) or a failing realization stops the workers at their next slice;
//! realizations not finished by then are simply not included, and a resumed run redoes
//! them.

use crate::realization::{RealizationError, run_realization};
use crate::study::Study;
use granular_observe::state::{CaseState, StateError};
use std::ops::Range;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;
use std::time::{Duration, Instant};

/// Receives progress reports.
pub trait Progress: Sync {
    /// The work starts with `total` realizations to do (over all cases).
    fn start(&self, _total: u64) {}
    /// `done` of them are finished.
    fn tick(&self, _done: u64) {}
    /// The work is over.
    fn finish(&self) {}
}

/// Progress that reports nothing.
#[derive(Debug, Clone, Copy, Default)]
pub struct Silent;
impl Progress for Silent {}

/// What the pool computes, and how.
#[derive(Debug)]
pub struct PoolOptions<'a> {
    /// Worker threads (>= 1).
    pub threads: usize,
    /// Realization indices to compute (a shard's share, or all).
    pub range: Range<u64>,
    /// Interval between checkpoints.
    pub checkpoint: Duration,
    /// Set to stop early (e.g. by a signal handler).
    pub cancel: &'a AtomicBool,
}

/// What one call of [`accumulate`] did.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PoolTotals {
    /// Realizations completed.
    pub realizations: u64,
    /// Their collisions.
    pub collisions: u64,
    /// Sum of their wall times (CPU-ish seconds).
    pub realization_seconds: f64,
    /// Wall time of the call.
    pub wall_seconds: f64,
    /// Stopped before finishing.
    pub interrupted: bool,
}

/// Why accumulating realizations failed.
#[derive(Debug, thiserror::Error)]
pub enum PoolError {
    /// A realization could not be computed.
    #[error("case {case}, realization {realization}: {error}")]
    Realization {
        /// Case name.
        case: String,
        /// Realization index.
        realization: u64,
        /// Why.
        error: RealizationError,
    },
    /// The thread pool could not start.
    #[error("cannot start {threads} worker threads: {message}")]
    Threads {
        /// Requested threads.
        threads: usize,
        /// Why.
        message: String,
    },
    /// Accumulator bookkeeping failed.
    #[error(transparent)]
    State(#[from] StateError),
    /// The checkpoint hook failed.
    #[error("checkpoint failed: {0}")]
    Checkpoint(String),
}

/// Computes what is missing of `opts.range` for every case into `states` (one per
/// case, in the study's case order). `checkpoint(states, totals)` is called every
/// `opts.checkpoint` while new realizations come in, and once at the end, also when
/// stopping early. The first failure (a realization, the bookkeeping, a checkpoint)
/// stops the workers and is returned after the final checkpoint.
pub fn accumulate<P, C>(
    study: &Study,
    states: &mut [CaseState],
    opts: &PoolOptions<'_>,
    progress: &P,
    mut checkpoint: C,
) -> Result<PoolTotals, PoolError>
where
    P: Progress + ?Sized,
    C: FnMut(&[CaseState], &PoolTotals) -> Result<(), String>,
{
    let start = Instant::now();
    let jobs: Vec<(u64, usize)> = opts
        .range
        .clone()
        .flat_map(|r| (0..study.cases.len()).map(move |c| (r, c)))
        .filter(|&(r, c)| !states[c].done.contains(r))
        .collect();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.threads.max(1))
        .thread_name(|i| format!("granular-worker-{i}"))
        .build()
        .map_err(|e| PoolError::Threads {
            threads: opts.threads,
            message: e.to_string(),
        })?;
    progress.start(jobs.len() as u64);
    let stop = AtomicBool::new(false);
    let mut totals = PoolTotals::default();
    let mut failure: Option<PoolError> = None;
    let mut last_checkpoint = Instant::now();
    let mut saved = 0u64; // realizations in the last checkpoint
    std::thread::scope(|scope| {
        let (tx, rx) = mpsc::channel();
        let stop = &stop;
        let jobs = &jobs;
        scope.spawn(move || {
            pool.install(|| {
                use rayon::prelude::*;
                jobs.par_iter().for_each_with(tx, |tx, &(r, c)| {
                    if stop.load(Ordering::Relaxed) {
                        return;
                    }
                    let res = run_realization(study, c, r, stop);
                    // the receiver only goes away after every sender is dropped
                    let _ = tx.send((r, c, res));
                });
            });
        });
        // every failure stops the workers and is kept; the loop drains what they
        // still send until they are all done
        let fail = |e: PoolError, failure: &mut Option<PoolError>| {
            stop.store(true, Ordering::Relaxed);
            failure.get_or_insert(e);
        };
        loop {
            // workers watch `stop` only; a cancellation reaches them through here
            if opts.cancel.load(Ordering::Relaxed) {
                stop.store(true, Ordering::Relaxed);
            }
            match rx.recv_timeout(Duration::from_millis(200)) {
                Ok((r, c, Ok(outcome))) => match states[c].add(r, &outcome.tally) {
                    Ok(()) => {
                        totals.realizations += 1;
                        totals.collisions += outcome.counters.collisions;
                        totals.realization_seconds += outcome.seconds;
                        progress.tick(totals.realizations);
                    }
                    Err(e) => fail(e.into(), &mut failure),
                },
                Ok((_, _, Err(RealizationError::Cancelled))) => {}
                Ok((r, c, Err(e))) => fail(
                    PoolError::Realization {
                        case: study.cases[c].name.clone(),
                        realization: r,
                        error: e,
                    },
                    &mut failure,
                ),
                Err(mpsc::RecvTimeoutError::Timeout) => {}
                Err(mpsc::RecvTimeoutError::Disconnected) => break,
            }
            // a checkpoint only when there is something new to save
            if failure.is_none()
                && totals.realizations > saved
                && last_checkpoint.elapsed() >= opts.checkpoint
            {
                totals.wall_seconds = start.elapsed().as_secs_f64();
                match checkpoint(states, &totals) {
                    Ok(()) => saved = totals.realizations,
                    Err(e) => fail(PoolError::Checkpoint(e), &mut failure),
                }
                last_checkpoint = Instant::now();
            }
        }
    });
    totals.wall_seconds = start.elapsed().as_secs_f64();
    totals.interrupted = opts.cancel.load(Ordering::Relaxed) || failure.is_some();
    progress.finish();
    if let Err(e) = checkpoint(states, &totals) {
        failure.get_or_insert(PoolError::Checkpoint(e));
    }
    match failure {
        Some(e) => Err(e),
        None => Ok(totals),
    }
}

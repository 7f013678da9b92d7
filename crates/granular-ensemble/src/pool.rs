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

use crate::realization::{Outcome, RealizationError, run_realization};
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

/// What a worker sends back: the realization, the case, and its outcome.
type Message = (u64, usize, Result<Outcome, RealizationError>);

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
    checkpoint: C,
) -> Result<PoolTotals, PoolError>
where
    P: Progress + ?Sized,
    C: FnMut(&[CaseState], &PoolTotals) -> Result<(), String>,
{
    let start = Instant::now();
    let jobs = missing(study, states, &opts.range);
    let pool = thread_pool(opts.threads)?;
    progress.start(jobs.len() as u64);
    let stop = AtomicBool::new(false);
    let mut intake = Intake {
        study,
        states,
        progress,
        checkpoint,
        stop: &stop,
        start,
        totals: PoolTotals::default(),
        failure: None,
        last_checkpoint: Instant::now(),
        saved: 0,
    };
    std::thread::scope(|scope| {
        let (tx, rx) = mpsc::channel();
        let (stop, jobs) = (&stop, &jobs);
        scope.spawn(move || work(&pool, study, jobs, stop, tx));
        intake.drain(&rx, opts);
    });
    intake.finish(opts.cancel)
}

/// The (realization, case) pairs of `range` that `states` do not hold yet, realization
/// by realization.
fn missing(study: &Study, states: &[CaseState], range: &Range<u64>) -> Vec<(u64, usize)> {
    range
        .clone()
        .flat_map(|r| (0..study.cases.len()).map(move |c| (r, c)))
        .filter(|&(r, c)| !states[c].done.contains(r))
        .collect()
}

/// A rayon pool of `threads` (at least one) named workers.
fn thread_pool(threads: usize) -> Result<rayon::ThreadPool, PoolError> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads.max(1))
        .thread_name(|i| format!("granular-worker-{i}"))
        .build()
        .map_err(|e| PoolError::Threads {
            threads,
            message: e.to_string(),
        })
}

/// The workers: every job of `jobs` not yet begun when `stop` is set is skipped.
fn work(
    pool: &rayon::ThreadPool,
    study: &Study,
    jobs: &[(u64, usize)],
    stop: &AtomicBool,
    tx: mpsc::Sender<Message>,
) {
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
}

/// The calling thread's side: what arrives from the workers goes into the states.
struct Intake<'a, P: ?Sized, C> {
    study: &'a Study,
    states: &'a mut [CaseState],
    progress: &'a P,
    checkpoint: C,
    /// Stops the workers.
    stop: &'a AtomicBool,
    start: Instant,
    totals: PoolTotals,
    /// The first failure; every failure stops the workers.
    failure: Option<PoolError>,
    last_checkpoint: Instant,
    /// Realizations in the last checkpoint.
    saved: u64,
}

impl<P, C> Intake<'_, P, C>
where
    P: Progress + ?Sized,
    C: FnMut(&[CaseState], &PoolTotals) -> Result<(), String>,
{
    /// Receives until every worker is done, checkpointing on the way. After a failure
    /// it drains what the workers still send.
    fn drain(&mut self, rx: &mpsc::Receiver<Message>, opts: &PoolOptions<'_>) {
        loop {
            // workers watch `stop` only; a cancellation reaches them through here
            if opts.cancel.load(Ordering::Relaxed) {
                self.stop.store(true, Ordering::Relaxed);
            }
            match rx.recv_timeout(Duration::from_millis(200)) {
                Ok(message) => self.receive(message),
                Err(mpsc::RecvTimeoutError::Timeout) => {}
                Err(mpsc::RecvTimeoutError::Disconnected) => break,
            }
            self.checkpoint_if_due(opts.checkpoint);
        }
    }

    /// Adds one realization's tally to its case, or keeps its failure.
    fn receive(&mut self, (r, c, res): Message) {
        match res {
            Ok(outcome) => match self.states[c].add(r, &outcome.tally) {
                Ok(()) => {
                    self.totals.realizations += 1;
                    self.totals.collisions += outcome.counters.collisions;
                    self.totals.realization_seconds += outcome.seconds;
                    self.progress.tick(self.totals.realizations);
                }
                Err(e) => self.fail(e.into()),
            },
            Err(RealizationError::Cancelled) => {}
            Err(e) => self.fail(PoolError::Realization {
                case: self.study.cases[c].name.clone(),
                realization: r,
                error: e,
            }),
        }
    }

    /// Stops the workers and keeps `e` unless an earlier failure is kept.
    fn fail(&mut self, e: PoolError) {
        self.stop.store(true, Ordering::Relaxed);
        self.failure.get_or_insert(e);
    }

    /// A checkpoint once `every` has passed, only when there is something new to save.
    fn checkpoint_if_due(&mut self, every: Duration) {
        if self.failure.is_none()
            && self.totals.realizations > self.saved
            && self.last_checkpoint.elapsed() >= every
        {
            self.totals.wall_seconds = self.start.elapsed().as_secs_f64();
            match (self.checkpoint)(self.states, &self.totals) {
                Ok(()) => self.saved = self.totals.realizations,
                Err(e) => self.fail(PoolError::Checkpoint(e)),
            }
            self.last_checkpoint = Instant::now();
        }
    }

    /// The final checkpoint, and the totals or the first failure.
    fn finish(mut self, cancel: &AtomicBool) -> Result<PoolTotals, PoolError> {
        self.totals.wall_seconds = self.start.elapsed().as_secs_f64();
        self.totals.interrupted = cancel.load(Ordering::Relaxed) || self.failure.is_some();
        self.progress.finish();
        if let Err(e) = (self.checkpoint)(self.states, &self.totals) {
            self.failure.get_or_insert(PoolError::Checkpoint(e));
        }
        match self.failure {
            Some(e) => Err(e),
            None => Ok(self.totals),
        }
    }
}

//! Progress of a run: a bar with rate and ETA when stderr is a terminal; otherwise (a
//! batch job's log, a notebook) one plain line at most every [`LOG_EVERY`], so a job
//! can be followed with `tail -f`. Lines go to a sink: stderr for the command line,
//! Python's `sys.stderr` for the Python package.

use granular_ensemble::pool::Progress;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::{IsTerminal, Write};
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// Interval between progress lines when stderr is not a terminal.
pub const LOG_EVERY: Duration = Duration::from_secs(60);

/// Where the lines of a [`Bar`] go.
pub type Sink = Box<dyn Fn(&str) + Send + Sync>;

/// A progress display (see the module docs).
pub struct Bar {
    banner: String,
    bar: Option<ProgressBar>,
    log: Mutex<Log>,
    sink: Sink,
}

impl std::fmt::Debug for Bar {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Bar")
            .field("banner", &self.banner)
            .field("terminal", &self.bar.is_some())
            .finish_non_exhaustive()
    }
}

struct Log {
    total: u64,
    start: Instant,
    last: Instant,
}

impl Bar {
    /// A progress display on stderr that first prints `banner` (if not empty) when the
    /// work starts (after every check of the input, so a refused command prints only
    /// its error).
    #[must_use]
    pub fn new(banner: String) -> Self {
        // a closed stderr (`2>&1 | head`) is ignored, not a panic
        Self::with_sink(
            banner,
            Box::new(|line| {
                let _ = writeln!(std::io::stderr().lock(), "{line}");
            }),
        )
    }

    /// [`Bar::new`] with the banner and the log lines sent to `sink`. The bar itself,
    /// on a terminal, is drawn on stderr.
    #[must_use]
    pub fn with_sink(banner: String, sink: Sink) -> Self {
        let now = Instant::now();
        let log = Mutex::new(Log {
            total: 0,
            start: now,
            last: now,
        });
        let bar = std::io::stderr().is_terminal().then(|| {
            let bar = ProgressBar::with_draw_target(Some(0), ProgressDrawTarget::stderr());
            let style = ProgressStyle::with_template(
                "{elapsed_precise} [{bar:32}] {pos}/{len} realizations  {per_sec}  ETA {eta}",
            )
            .map(|s| s.progress_chars("=> "))
            .unwrap_or_else(|_| ProgressStyle::default_bar());
            bar.set_style(style);
            bar
        });
        Bar {
            banner,
            bar,
            log,
            sink,
        }
    }
}

impl Progress for Bar {
    fn start(&self, total: u64) {
        if !self.banner.is_empty() {
            (self.sink)(&self.banner);
        }
        if let Some(bar) = &self.bar {
            bar.set_length(total);
            bar.reset_eta();
        }
        if let Ok(mut log) = self.log.lock() {
            log.total = total;
            log.start = Instant::now();
            log.last = log.start;
        }
    }
    fn tick(&self, done: u64) {
        if let Some(bar) = &self.bar {
            bar.set_position(done);
            return;
        }
        let Ok(mut log) = self.log.lock() else {
            return;
        };
        if log.last.elapsed() < LOG_EVERY {
            return;
        }
        log.last = Instant::now();
        let secs = log.start.elapsed().as_secs_f64();
        let eta = if done > 0 {
            secs / done as f64 * log.total.saturating_sub(done) as f64
        } else {
            f64::NAN
        };
        (self.sink)(&format!(
            "granular: {done}/{} realizations in this session, {secs:.0} s, about {eta:.0} s to go",
            log.total
        ));
    }
    fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}

//! `granular run`: the ensemble study (the main job).

use crate::flags::{self, StudyArgs, ThreadsArgs};
use granular_api::Error;
use granular_api::progress::Bar;
use granular_api::run::{CHECKPOINT_SECONDS, Resume, RunPlan, RunRequest};
use granular_ensemble::driver::Summary;
use granular_ensemble::rundir::{Shard, Status};
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub study: StudyArgs,
    /// Output run directory (must not exist, except with --resume); default:
    /// runs/{name}-{UTC time}.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    #[command(flatten)]
    pub threads: ThreadsArgs,
    /// Run only shard I of N (0-based): realizations [I*R/N, (I+1)*R/N).
    #[arg(long, value_name = "I/N", value_parser = flags::shard)]
    pub shard: Option<Shard>,
    /// Continue the run in DIR (or in --out) with its own configuration and shard.
    /// With a CONFIG (or --preset): start the study in DIR, or continue it if DIR
    /// already holds this study and shard (what a requeued batch job does).
    #[arg(long, value_name = "DIR", num_args = 0..=1)]
    pub resume: Option<Option<PathBuf>>,
    /// Seconds between checkpoints of finished realizations.
    #[arg(long, value_name = "S", default_value_t = CHECKPOINT_SECONDS)]
    pub checkpoint_seconds: f64,
}

impl Args {
    /// The flags resolved into a plan.
    pub fn plan(self) -> Result<RunPlan, Error> {
        RunPlan::resolve(RunRequest {
            study: self.study.source()?,
            out: self.out,
            threads: self.threads.threads,
            shard: self.shard,
            resume: match self.resume {
                None => Resume::No,
                Some(None) => Resume::Out,
                Some(Some(dir)) => Resume::Dir(dir),
            },
            checkpoint_seconds: self.checkpoint_seconds,
        })
    }
}

pub fn exec(a: Args) -> anyhow::Result<()> {
    let plan = a.plan()?;
    let summary = execute(&plan)?;
    print_next_steps(&summary);
    Ok(())
}

/// A stop flag set by SIGINT / SIGTERM (a second one exits at once, code 130).
pub(crate) fn stop_flag() -> Arc<AtomicBool> {
    let flag = Arc::new(AtomicBool::new(false));
    let f = flag.clone();
    // a second handler cannot be installed (e.g. `reproduce` after `run`): keep the first
    let _ = ctrlc::set_handler(move || {
        if f.swap(true, Ordering::SeqCst) {
            errln!("granular: second interrupt, exiting without saving");
            std::process::exit(130);
        }
        errln!("granular: interrupt: finishing the current checkpoint, then stopping");
    });
    flag
}

/// Runs (or resumes) a planned study with a progress display, stopping on SIGINT or
/// SIGTERM after a final checkpoint, and prints its summary (also `reproduce`'s first
/// step). An interrupted run is an error (exit code 3) after its summary is printed.
pub fn execute(plan: &RunPlan) -> anyhow::Result<Summary> {
    let cancel = stop_flag();
    // said when the work starts, after every check: a refusal is one line
    let bar = Bar::new(plan.banner());
    match plan.exec(&cancel, &bar) {
        Ok(summary) => {
            print_summary(&summary);
            Ok(summary)
        }
        Err(Error::Interrupted(summary)) => {
            print_summary(&summary);
            Err(Error::Interrupted(summary).into())
        }
        Err(e) => Err(e.into()),
    }
}

fn print_summary(s: &Summary) {
    let t = &s.totals;
    let rate = if t.wall_seconds > 0.0 {
        t.collisions as f64 / t.wall_seconds
    } else {
        0.0
    };
    if s.status == Status::Complete && t.realizations == 0 {
        outln!(
            "done: the run was already complete, nothing to do; run directory {}",
            s.dir.display()
        );
    } else if s.status == Status::Complete {
        outln!(
            "done: {} realization(s) in {:.1} s ({:.3e} collisions/s); run directory {}",
            t.realizations,
            t.wall_seconds,
            rate,
            s.dir.display()
        );
    } else {
        outln!(
            "stopped: {} realization(s) in {:.1} s; run directory {}",
            t.realizations,
            t.wall_seconds,
            s.dir.display()
        );
    }
    for (case, done) in &s.cases {
        outln!(
            "  {case}: {done} realization(s), tables in {}/tables/{case}",
            s.dir.display()
        );
    }
}

/// What to do with a finished run directory: analyse it and draw its figures, or, for
/// a shard, merge it with the others first.
fn print_next_steps(s: &Summary) {
    let d = s.dir.display();
    let shard = granular_ensemble::rundir::RunDir::open(&s.dir)
        .ok()
        .and_then(|(_, m)| m.realizations.shard);
    match shard {
        Some(sh) => outln!(
            "next: when all {} shards are done, granular merge SHARD_DIRS... --out DIR, then granular analyze DIR and granular figures DIR",
            sh.count
        ),
        None => {
            outln!(
                "next: granular analyze {d}    # exponents with jackknife errors -> analysis.json, report.md"
            );
            outln!("      granular figures {d}    # the paper's figures -> figures/*.png, *.svg");
        }
    }
}

//! `granular run`: the ensemble study.

use crate::cli::RunArgs;
use crate::commands::program;
use crate::failure::{Interrupted, from_driver, input};
use crate::presets;
use crate::progress::Bar;
use granular_ensemble::config::Config;
use granular_ensemble::driver::{self, Launch, Summary};
use granular_ensemble::rundir::{Shard, Status};
use granular_ensemble::study::Study;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

/// Parses `I/N`.
pub fn parse_shard(s: &str) -> anyhow::Result<Shard> {
    let bad = || {
        input(format!(
            "--shard {s}: expected I/N with 0 <= I < N, e.g. 0/4"
        ))
    };
    let (i, n) = s.split_once('/').ok_or_else(bad)?;
    let index: u64 = i.trim().parse().map_err(|_| bad())?;
    let count: u64 = n.trim().parse().map_err(|_| bad())?;
    let shard = Shard { index, count };
    // the range check without a study; the count is checked against it later
    shard.check(u64::MAX).map_err(input)?;
    Ok(shard)
}

/// The study named by a file or preset (default `quick`), checked and resolved; an
/// error names the file (or preset) and the key.
pub fn load_study(config: Option<&Path>, preset: Option<&str>) -> anyhow::Result<Study> {
    let (config, origin) = match (config, preset) {
        (Some(_), Some(_)) => return Err(input("give a CONFIG file or --preset, not both")),
        (Some(path), None) => (
            driver::load_config(path).map_err(|e| input(e.0))?,
            path.display().to_string(),
        ),
        (None, name) => {
            let name = name.unwrap_or("quick");
            let text = presets::get(name).ok_or_else(|| {
                input(format!(
                    "unknown preset '{name}' (presets: {})",
                    presets::names()
                ))
            })?;
            let origin = format!("preset {name}");
            (
                Config::from_toml(text, &origin).map_err(|e| input(e.0))?,
                origin,
            )
        }
    };
    Study::new(&config, program()).map_err(|e| input(format!("{origin}: {}", e.0)))
}

pub fn default_out(name: &str) -> PathBuf {
    let stamp: String = granular_ensemble::rundir::now_rfc3339()
        .chars()
        .filter(|c| c.is_ascii_digit() || *c == 'T')
        .collect::<String>()
        .replace('T', "-");
    let base = PathBuf::from("runs").join(format!("{name}-{stamp}"));
    let mut out = base.clone();
    let mut k = 1;
    while out.exists() {
        k += 1;
        out = PathBuf::from(format!("{}-{k}", base.display()));
    }
    out
}

/// A stop flag set by SIGINT / SIGTERM.
fn stop_flag() -> Arc<AtomicBool> {
    let flag = Arc::new(AtomicBool::new(false));
    let f = flag.clone();
    // a second handler cannot be installed (e.g. `reproduce` after `run`): keep the first
    let _ = ctrlc::set_handler(move || {
        if f.swap(true, Ordering::SeqCst) {
            eprintln!("granular: second interrupt, exiting without saving");
            std::process::exit(130);
        }
        eprintln!("granular: interrupt: finishing the current checkpoint, then stopping");
    });
    flag
}

pub fn run(a: RunArgs) -> anyhow::Result<()> {
    execute(a).map(|_| ())
}

/// Runs (or resumes) a study and returns its summary; an interrupted run is an
/// [`Interrupted`] error (exit code 3) after its summary is printed.
pub fn execute(a: RunArgs) -> anyhow::Result<Summary> {
    let threads = match a.threads {
        Some(0) => return Err(input("--threads 0: need at least 1")),
        Some(t) => t,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    if !(a.checkpoint_seconds.is_finite() && a.checkpoint_seconds > 0.0) {
        return Err(input(format!(
            "--checkpoint-seconds {}: must be positive",
            a.checkpoint_seconds
        )));
    }
    let checkpoint = Duration::from_secs_f64(a.checkpoint_seconds);
    let has_study = a.config.is_some() || a.preset.is_some();
    // `--resume DIR` / `--resume --out DIR`: the directory to continue
    let resume_dir = match (a.resume, &a.out) {
        (None, _) => None,
        (Some(None), None) => {
            return Err(input(
                "--resume needs the run directory: --resume DIR (or --out DIR)",
            ));
        }
        (Some(None), Some(out)) => Some(out.clone()),
        (Some(Some(d)), Some(out)) if d != *out => {
            return Err(input(format!(
                "--resume {} and --out {} name different directories",
                d.display(),
                out.display()
            )));
        }
        (Some(Some(d)), _) => Some(d),
    };
    if let Some(dir) = resume_dir.as_ref().filter(|_| !has_study) {
        if a.shard.is_some() {
            return Err(input(
                "--resume DIR continues the run with its own configuration and shard: drop --shard (or give the CONFIG too)",
            ));
        }
        let cancel = stop_flag();
        // said when the work starts, after every check: a refusal is one line
        let bar = Bar::new(format!("granular: resuming {}", dir.display()));
        let launch = Launch {
            threads,
            shard: None,
            checkpoint,
            cancel: &cancel,
        };
        let summary = driver::resume(dir, &program(), &launch, &bar).map_err(from_driver)?;
        return finish(summary);
    }
    let study = load_study(a.config.as_deref(), a.preset.as_deref())?;
    let shard = a.shard.as_deref().map(parse_shard).transpose()?;
    if let Some(s) = shard {
        s.check(study.realizations()).map_err(input)?;
    }
    let out = resume_dir
        .clone()
        .or(a.out)
        .unwrap_or_else(|| default_out(study.name()));
    let range = shard.map_or(0..study.realizations(), |s| s.range(study.realizations()));
    let cancel = stop_flag();
    let what = if resume_dir.is_some() {
        "starting or continuing"
    } else {
        "writing to"
    };
    let bar = Bar::new(format!(
        "granular: study '{}': {} case(s) [{}] x {} realizations (N = {}, t <= {}), {} thread(s); {what} {}",
        study.name(),
        study.cases.len(),
        study
            .cases
            .iter()
            .map(|c| c.name.as_str())
            .collect::<Vec<_>>()
            .join(", "),
        range.end - range.start,
        study.init.n,
        study.schedule.t_max(),
        threads,
        out.display()
    ));
    let launch = Launch {
        threads,
        shard,
        checkpoint,
        cancel: &cancel,
    };
    let summary = if resume_dir.is_some() {
        driver::run_or_resume(&study, &out, &launch, &bar).map_err(from_driver)?
    } else {
        driver::run_new(&study, &out, &launch, &bar).map_err(from_driver)?
    };
    finish(summary)
}

fn finish(summary: Summary) -> anyhow::Result<Summary> {
    print_summary(&summary);
    if summary.status == Status::Complete {
        return Ok(summary);
    }
    let done: u64 = summary.cases.iter().map(|(_, d)| d).sum();
    Err(Interrupted(format!(
        "interrupted: {done} of {} realization(s) saved in {}; continue with: granular run --resume {}",
        summary.planned * summary.cases.len() as u64,
        summary.dir.display(),
        summary.dir.display()
    ))
    .into())
}

fn print_summary(s: &Summary) {
    let t = &s.totals;
    let rate = if t.wall_seconds > 0.0 {
        t.collisions as f64 / t.wall_seconds
    } else {
        0.0
    };
    if s.status == Status::Complete {
        println!(
            "done: {} realization(s) in {:.1} s ({:.3e} collisions/s); run directory {}",
            t.realizations,
            t.wall_seconds,
            rate,
            s.dir.display()
        );
    } else {
        println!(
            "stopped: {} realization(s) in {:.1} s; run directory {}",
            t.realizations,
            t.wall_seconds,
            s.dir.display()
        );
    }
    for (case, done) in &s.cases {
        println!(
            "  {case}: {done} realization(s), tables in {}/tables/{case}",
            s.dir.display()
        );
    }
}

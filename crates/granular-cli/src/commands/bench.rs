//! `granular bench`: the performance table. The straightforward heap engine (the
//! yardstick: what anyone would write), the fast and the ghost engine side by side on
//! the same realization (collisions per second, speed as a multiple of the heap
//! engine's and of the fast engine's, events the ghost engine executed), the ensemble
//! speed-up from one thread to all, the cost of observation, and memory per
//! realization. Benchmarks print throughput beside a baseline measured in the same run.
//! The full bench ends with a study's projected cost per engine, the paper preset's
//! unless `--preset` or `--config` names another ([`super::projection`]);
//! `--projection` runs that section alone.

use super::projection::fixed;
use crate::failure::input;
use granular_api::program;
use granular_api::study::StudySource;
use granular_core::engine::soft::{SoftEngine, SoftLaw, SoftSettings, two_body};
use granular_core::engine::throughput::{
    Clock, Comparison, Timing, Workload, compare_with, median, time_engine,
};
use granular_core::engine::{Engine, EngineKind, fast::FastEngine};
use granular_core::restitution::Step;
use granular_ensemble::config::Config;
use granular_ensemble::driver::{self, Launch};
use granular_ensemble::run::Silent;
use granular_ensemble::study::Study;
use granular_observe::observer::Observer;
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::Path;
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

/// CPU time of the calling thread (`CLOCK_THREAD_CPUTIME_ID`, nanoseconds; not
/// `/proc/thread-self/schedstat`, which advances only at scheduler ticks of a few
/// milliseconds) and the clock's resolution.
#[cfg(unix)]
fn thread_cpu() -> Option<Clock> {
    use rustix::time::{ClockId, Timespec, clock_getres, clock_gettime};
    fn seconds_of(t: Timespec) -> f64 {
        t.tv_sec as f64 + 1e-9 * t.tv_nsec as f64
    }
    fn seconds() -> f64 {
        seconds_of(clock_gettime(ClockId::ThreadCPUTime))
    }
    let resolution = seconds_of(clock_getres(ClockId::ThreadCPUTime));
    (resolution > 0.0 && resolution < 1e-3).then_some(Clock {
        name: "thread-cpu",
        seconds,
        resolution,
    })
}

#[cfg(not(unix))]
fn thread_cpu() -> Option<Clock> {
    None
}

/// The measuring thread's CPU time, or the wall clock (with `wall`, or where the
/// system has no fine thread clock).
fn clock(wall: bool) -> Clock {
    match thread_cpu() {
        Some(c) if !wall => c,
        _ => Clock::wall(),
    }
}

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Run the engines to this time (default 2048; 256 with --quick; with --projection
    /// the study's last time, 32769 for the paper preset).
    #[arg(long, value_name = "T")]
    pub t_max: Option<f64>,
    /// Only the projection: seconds per realization of each case of a study (the paper
    /// preset's four deltas unless --preset or --config names another) and the study's
    /// projected core-hours per engine (a quarter of an hour for the paper preset with
    /// the default engines; part of the full bench, not of --quick).
    #[arg(long)]
    pub projection: bool,
    /// The study the projection prices: an embedded preset (default: paper; see
    /// `granular presets`).
    #[arg(long, value_name = "NAME")]
    pub preset: Option<String>,
    /// The study the projection prices: a configuration file.
    #[arg(long, value_name = "FILE")]
    pub config: Option<std::path::PathBuf>,
    /// An engine of the projection, repeatable, the first the baseline of its ratios
    /// (default: fast, heap, ghost, hybrid and the study's own engine; soft for a study
    /// of the soft law, which only it runs; one run for the sticky gas, which every
    /// engine runs with its aggregation engine).
    #[arg(long = "engine", value_name = "ENGINE", value_parser = crate::flags::named::<EngineKind>())]
    pub engines: Vec<EngineKind>,
    /// Where the projection's runs are split into phases, each reported per collision
    /// beside the baseline's; repeatable (default: 2048 and 8192, the late-time window
    /// 2048..8192); times >= 1, an edge within 1 of the one before or of the end dropped.
    #[arg(long = "phase-at", value_name = "T")]
    pub phase_at: Vec<f64>,
    /// Interleaved repeats of each measurement (medians are reported).
    #[arg(long, default_value_t = 1)]
    pub repeats: usize,
    /// A short version: t = 0..256 and no projection (two or three minutes on a slow core,
    /// against an hour or more for the full bench).
    #[arg(long)]
    pub quick: bool,
    /// Time by the wall clock instead of the measuring thread's CPU time.
    #[arg(long)]
    pub wall: bool,
    /// One JSON object on stdout instead of the table.
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, Serialize)]
struct Scaling {
    realizations: u64,
    t_max: f64,
    threads: usize,
    seconds_one_thread: f64,
    seconds_all_threads: f64,
    speedup: f64,
    tables_identical: bool,
}

#[derive(Debug, Serialize)]
struct Observation {
    t_max: f64,
    observation_times: usize,
    /// Where the engine stops: the observation times and the transition intervals'
    /// frames (every interval dt between base times, at most 16 per row).
    stops: usize,
    seconds_engine_only: f64,
    seconds_with_observation: f64,
    /// The relative cost of observing, where the clock resolved both runs.
    #[serde(skip_serializing_if = "Option::is_none")]
    overhead: Option<f64>,
}

#[derive(Debug, Serialize)]
struct Report {
    program: granular_ensemble::study::ProgramInfo,
    clock: &'static str,
    engines: Vec<Comparison>,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    soft: Vec<Timing>,
    #[serde(skip_serializing_if = "Option::is_none")]
    scaling: Option<Scaling>,
    #[serde(skip_serializing_if = "Option::is_none")]
    observation: Option<Observation>,
    #[serde(skip_serializing_if = "Option::is_none")]
    projection: Option<super::projection::Projection>,
}

/// The soft engine beside the fast one, by simulated time per second, on the paper's
/// `N` and realization: soft contacts at `chi = 1/5` and `chi = 1` (`delta = 0.02`,
/// default settings), the fast engine with the tabulated two-body curve of the
/// `chi = 1` contact (the same `r(v)`), and the fast engine with the paper's step law.
fn soft_rows(t_max: f64, repeats: usize, clock: Clock) -> anyhow::Result<Vec<Timing>> {
    let w = Workload::paper(0.004, t_max);
    let ring = w.ring().map_err(|e| input(e.to_string()))?;
    let delta = 0.02;
    let soft = |chi: f64| {
        SoftLaw::from_chi_delta(chi, delta, &SoftSettings::default())
            .map_err(|e| input(e.to_string()))
    };
    let mut rows = Vec::new();
    for chi in [0.2, 1.0] {
        let law = soft(chi)?;
        let ring = ring.clone();
        rows.push(time_engine(
            move || SoftEngine::new(ring.clone(), law).expect("a validated law"),
            format!("soft chi={chi} delta={delta}"),
            t_max,
            repeats,
            clock,
        )?);
    }
    let table = two_body::tabulate(&soft(1.0)?, 48).map_err(|e| input(e.to_string()))?;
    let r = ring.clone();
    rows.push(time_engine(
        move || FastEngine::new(r.clone(), table),
        format!("tabulated (soft chi=1 delta={delta})"),
        t_max,
        repeats,
        clock,
    )?);
    rows.push(time_engine(
        move || {
            FastEngine::new(
                ring.clone(),
                Step {
                    r0: 0.1,
                    delta: 0.004,
                },
            )
        },
        "step r0=0.1 delta=0.004".into(),
        t_max,
        repeats,
        clock,
    )?);
    Ok(rows)
}

fn scaling_study(n: u64, realizations: u64, t_max: f64) -> Result<Study, anyhow::Error> {
    let text = format!(
        "version = 1\nname = \"bench\"\n[system]\nn = {n}\n[dynamics]\nlaw = \"step\"\nr0 = 0.1\ndelta = 0.004\n\
         [ensemble]\nrealizations = {realizations}\nseed = 99\nblocks = 4\n\
         [observe]\ntimes = {{ kind = \"powers_of_two\", t_max = {t_max} }}\n"
    );
    let config = Config::from_toml(&text, "bench").map_err(|e| input(e.0))?;
    Study::new(&config, program()).map_err(|e| input(e.0))
}

fn tables(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    let mut out = BTreeMap::new();
    let Ok(cases) = std::fs::read_dir(dir.join("tables")) else {
        return out;
    };
    for case in cases.flatten() {
        for f in std::fs::read_dir(case.path())
            .into_iter()
            .flatten()
            .flatten()
        {
            if let Ok(bytes) = std::fs::read(f.path()) {
                out.insert(
                    format!(
                        "{}/{}",
                        case.file_name().to_string_lossy(),
                        f.file_name().to_string_lossy()
                    ),
                    bytes,
                );
            }
        }
    }
    out
}

fn scaling(realizations: u64, t_max: f64) -> anyhow::Result<Scaling> {
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let study = scaling_study(20_000, realizations, t_max)?;
    let tmp = std::env::temp_dir().join(format!("granular-bench-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&tmp);
    let cancel = AtomicBool::new(false);
    let mut seconds = Vec::new();
    for (k, th) in [1, threads].into_iter().enumerate() {
        let dir = tmp.join(format!("run{k}"));
        let launch = Launch {
            threads: th,
            shard: None,
            checkpoint: Duration::from_secs(3600),
            cancel: &cancel,
        };
        let start = Instant::now();
        driver::run_new(&study, &dir, &launch, &Silent).map_err(granular_api::Error::from)?;
        seconds.push(start.elapsed().as_secs_f64());
    }
    let identical = tables(&tmp.join("run0")) == tables(&tmp.join("run1"));
    let _ = std::fs::remove_dir_all(&tmp);
    Ok(Scaling {
        realizations,
        t_max,
        threads,
        seconds_one_thread: seconds[0],
        seconds_all_threads: seconds[1],
        speedup: seconds[0] / seconds[1],
        tables_identical: identical,
    })
}

fn observation(t_max: f64, repeats: usize, clock: Clock) -> anyhow::Result<Observation> {
    let study = scaling_study(20_000, 1, t_max)?;
    let ring = study
        .init
        .sample(study.seed(), 0)
        .map_err(|e| input(e.to_string()))?;
    let law = Step {
        r0: 0.1,
        delta: 0.004,
    };
    let stops = study.plan.stops();
    let (mut bare, mut observed) = (Vec::new(), Vec::new());
    for _ in 0..repeats.max(1) {
        for with in [false, true] {
            let mut engine = FastEngine::new(ring.clone(), law);
            let mut observer = Observer::new(&study.schedule, &study.plan, study.boxes);
            let start = (clock.seconds)();
            for (k, stop) in stops.iter().enumerate() {
                engine.advance(stop.time)?;
                if with {
                    observer.observe(k, &engine.snapshot(), &|| engine.counters());
                }
            }
            let s = (clock.seconds)() - start;
            if with {
                observed.push(s)
            } else {
                bare.push(s)
            }
            std::hint::black_box(observer.finish());
        }
    }
    let (a, b) = (median(&bare), median(&observed));
    Ok(Observation {
        t_max,
        observation_times: study.schedule.len(),
        stops: stops.len(),
        seconds_engine_only: a,
        seconds_with_observation: b,
        overhead: (clock.resolves(a) && clock.resolves(b)).then(|| b / a - 1.0),
    })
}

/// What the flags ask for, checked before anything runs (defaults filled in).
struct Checked {
    /// The engine table's time.
    t_max: f64,
    /// The projection's engines, the baseline first.
    projected: Vec<EngineKind>,
    /// The projection's phase edges.
    phases: Vec<f64>,
    /// The study the projection prices and where it came from (none with `--quick`).
    study: Option<(Study, String)>,
}

/// The flags checked before anything runs: the engines' time, the projection's
/// engines, phase edges and study (loaded and checked).
fn checked(a: &Args) -> anyhow::Result<Checked> {
    let t_max = a.t_max.unwrap_or(if a.quick { 256.0 } else { 2048.0 });
    if !(t_max.is_finite() && t_max >= 1.0) {
        return Err(input(format!("--t-max {t_max}: need t_max >= 1")));
    }
    if a.repeats == 0 {
        return Err(input("--repeats 0: need at least 1"));
    }
    let no_projection = a.quick && !a.projection;
    for (given, flag, what) in [
        (!a.engines.is_empty(), "--engine", "engines"),
        (!a.phase_at.is_empty(), "--phase-at", "phases"),
        (a.preset.is_some(), "--preset", "a study"),
        (a.config.is_some(), "--config", "a study"),
    ] {
        if given && no_projection {
            return Err(input(format!(
                "{flag}: only the projection takes {what}, and --quick has none"
            )));
        }
    }
    super::projection::check_phases(&a.phase_at)?;
    let source = StudySource::choose(a.config.clone(), a.preset.clone())
        .map_err(|_| input("--config and --preset: give one study, not both"))?;
    let study = if no_projection {
        None
    } else {
        Some(super::projection::study(source)?)
    };
    let projected = match &study {
        Some(study) => super::projection::engines(study, &a.engines)?,
        None => Vec::new(),
    };
    Ok(Checked {
        t_max,
        projected,
        phases: if a.phase_at.is_empty() {
            super::projection::DEFAULT_PHASES.to_vec()
        } else {
            a.phase_at.clone()
        },
        study,
    })
}

/// The engine table: heap, fast and ghost engine at two deltas.
fn engine_table(
    t_max: f64,
    repeats: usize,
    clock: Clock,
    say: &dyn Fn(String),
) -> anyhow::Result<Vec<Comparison>> {
    say("## engines (single thread, same realization, interleaved)".into());
    say(format!(
        "{:>8} {:>12} {:>10} {:>10} {:>8} {:>10} {:>8} {:>8} {:>12} {:>12}",
        "delta",
        "collisions",
        "heap M/s",
        "fast M/s",
        "x heap",
        "ghost M/s",
        "x heap",
        "x fast",
        "ghost events",
        "fast bytes"
    ));
    let mut engines = Vec::new();
    for delta in [0.004, 0.001] {
        let c = compare_with(
            &Workload::paper(delta, t_max),
            &[EngineKind::Heap, EngineKind::Fast, EngineKind::Ghost],
            repeats,
            clock,
        )?;
        let (h, f, g) = (&c.runs[0], &c.runs[1], &c.runs[2]);
        let x = |r: &granular_core::engine::throughput::EngineRun, to| fixed(r.ratio_to(to), 2);
        let m = |r: &granular_core::engine::throughput::EngineRun| {
            fixed(r.collisions_per_second.map(|x| x / 1e6), 2)
        };
        say(format!(
            "{:>8} {:>12} {:>10} {:>10} {:>7}x {:>10} {:>7}x {:>7}x {:>12} {:>12}",
            delta,
            f.counters.collisions,
            m(h),
            m(f),
            x(f, EngineKind::Heap),
            m(g),
            x(g, EngineKind::Heap),
            x(g, EngineKind::Fast),
            g.events,
            f.state_bytes
        ));
        engines.push(c);
    }
    say("(x heap: speed as a multiple of the straightforward heap engine's; x fast: of the fast engine's; \
         <res: a run shorter than 100 ticks of the clock, no rate)"
        .into());
    Ok(engines)
}

/// The soft-contact rows beside the fast engine.
fn soft_table(
    quick: bool,
    repeats: usize,
    clock: Clock,
    say: &dyn Fn(String),
) -> anyhow::Result<Vec<Timing>> {
    let soft_t = if quick { 2.0 } else { 16.0 };
    say(format!(
        "## soft contacts beside the fast engine (N = 20000, t = 0..{soft_t}, single thread, {} clock)",
        clock.name
    ));
    say(format!(
        "{:<36} {:>8} {:>12} {:>12} {:>16} {:>14}",
        "engine, law", "engine", "collisions", "events", "particle-steps/s", "time units/s"
    ));
    let soft = soft_rows(soft_t, repeats, clock)?;
    for t in &soft {
        let steps = if t.engine == "soft" {
            t.events_per_second
                .map_or_else(|| "<res".to_string(), |e| format!("{:.3e}", t.n as f64 * e))
        } else {
            "-".into()
        };
        say(format!(
            "{:<36} {:>8} {:>12} {:>12} {:>16} {:>14}",
            t.law,
            t.engine,
            t.collisions,
            t.events,
            steps,
            fixed(t.time_per_second, 4)
        ));
    }
    Ok(soft)
}

pub fn exec(a: Args) -> anyhow::Result<()> {
    let Checked {
        t_max,
        projected,
        phases,
        study,
    } = checked(&a)?;
    let clock = clock(a.wall);
    let say = |s: String| {
        if !a.json {
            outln!("{s}");
        }
    };
    // the projection of the study, to `t_max` (default: the study's last time)
    let project = |study: &(Study, String), t_max: Option<f64>| {
        super::projection::measure(study, &projected, (t_max, &phases), a.repeats, clock, &say)
    };
    if let (true, Some(study)) = (a.projection, &study) {
        let p = project(study, a.t_max)?;
        if a.json {
            let report = Report {
                program: program(),
                clock: clock.name,
                engines: Vec::new(),
                soft: Vec::new(),
                scaling: None,
                observation: None,
                projection: Some(p),
            };
            outln!("{}", serde_json::to_string(&report)?);
        }
        return Ok(());
    }
    say(format!(
        "# granular bench: N = 20000, r0 = 0.1, t = 0..{t_max}, clock {}, {} repeat(s)",
        clock.name, a.repeats
    ));
    let engines = engine_table(t_max, a.repeats, clock, &say)?;
    let soft = soft_table(a.quick, a.repeats, clock, &say)?;
    let (realizations, scale_t) = if a.quick { (4, 64.0) } else { (8, 256.0) };
    say(format!(
        "## ensemble: {realizations} realizations to t = {scale_t}, wall clock"
    ));
    let s = scaling(realizations, scale_t)?;
    say(format!(
        "1 thread {:.2} s, {} threads {:.2} s: speed-up {:.2}x; tables bitwise identical: {}",
        s.seconds_one_thread, s.threads, s.seconds_all_threads, s.speedup, s.tables_identical
    ));
    let obs_t = if a.quick { 256.0 } else { t_max };
    say(format!(
        "## observation: one realization to t = {obs_t} at every scheduled time ({} clock)",
        clock.name
    ));
    let o = observation(obs_t, a.repeats, clock)?;
    say(format!(
        "engine only {:.3} s (stopping at the same {} times), with observation at {} times and \
         the transitions' frames {:.3} s: overhead {}%",
        o.seconds_engine_only,
        o.stops,
        o.observation_times,
        o.seconds_with_observation,
        o.overhead
            .map_or_else(|| "<res".to_string(), |x| format!("{:+.2}", 100.0 * x))
    ));
    let projection = study.as_ref().map(|s| project(s, None)).transpose()?;
    if a.json {
        let report = Report {
            program: program(),
            clock: clock.name,
            engines,
            soft,
            scaling: Some(s),
            observation: Some(o),
            projection,
        };
        outln!("{}", serde_json::to_string(&report)?);
    }
    Ok(())
}

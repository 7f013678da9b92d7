//! The engine table: collisions per second of the engines side by side, in one process,
//! on the same realization, with their speed as a multiple of the first engine's
//! (by default the straightforward heap engine, the honest yardstick) and of the fast
//! engine's (medians of the ratios within interleaved repeats), plus the bytes of engine
//! state per realization.
//!
//! ```text
//! cargo run --release -p granular-core --example engines -- [--json] [--repeats R]
//!     [--t-max T] [--n N] [--delta D]... [--engine NAME]...
//! ```
//!
//! Defaults: `N = 20000`, `r0 = 0.1`, `delta = 0.004` and `0.001`, `t_max = 1024`,
//! 5 repeats, engines `heap` and `fast` (`--engine reference` adds the oracle; put the
//! baseline first). Runs are timed by the CPU time of the
//! measuring thread (`/proc/thread-self/schedstat`), which leaves out the time other
//! jobs on a shared machine hold the core; `--wall` times by the wall clock instead.

use granular_core::engine::EngineKind;
use granular_core::engine::throughput::{Clock, Comparison, Workload, compare_with};
use granular_core::restitution::Law;
use std::process::ExitCode;

/// CPU time of the calling thread, from `/proc/thread-self/schedstat` (first field,
/// nanoseconds on the CPU). NaN where that file cannot be read.
fn thread_cpu_seconds() -> f64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next()?.parse::<f64>().ok())
        .map_or(f64::NAN, |ns| ns * 1e-9)
}

/// The thread's CPU time where the system offers it, else the wall clock.
fn clock(wall: bool) -> Clock {
    if !wall && thread_cpu_seconds().is_finite() {
        Clock {
            name: "thread-cpu",
            seconds: thread_cpu_seconds,
            resolution: 4e-3,
        }
    } else {
        Clock::wall()
    }
}

struct Args {
    wall: bool,
    json: bool,
    repeats: usize,
    t_max: f64,
    n: usize,
    deltas: Vec<f64>,
    engines: Vec<EngineKind>,
}

fn parse() -> Result<Args, String> {
    let mut a = Args {
        wall: false,
        json: false,
        repeats: 5,
        t_max: 1024.0,
        n: 20_000,
        deltas: Vec::new(),
        engines: Vec::new(),
    };
    let mut it = std::env::args().skip(1);
    while let Some(flag) = it.next() {
        let mut value = |name: &str| it.next().ok_or_else(|| format!("{name} needs a value"));
        match flag.as_str() {
            "--json" => a.json = true,
            "--wall" => a.wall = true,
            "--repeats" => {
                a.repeats = value("--repeats")?
                    .parse()
                    .map_err(|e| format!("--repeats: {e}"))?;
            }
            "--t-max" => {
                a.t_max = value("--t-max")?
                    .parse()
                    .map_err(|e| format!("--t-max: {e}"))?;
            }
            "--n" => a.n = value("--n")?.parse().map_err(|e| format!("--n: {e}"))?,
            "--delta" => a.deltas.push(
                value("--delta")?
                    .parse()
                    .map_err(|e| format!("--delta: {e}"))?,
            ),
            "--engine" => a.engines.push(value("--engine")?.parse()?),
            "-h" | "--help" => {
                return Err(
                    "usage: engines [--json] [--wall] [--repeats R] [--t-max T] [--n N] \
                     [--delta D]... [--engine NAME]..."
                        .into(),
                );
            }
            other => return Err(format!("unknown argument '{other}'")),
        }
    }
    if a.repeats == 0 {
        return Err("--repeats must be at least 1".into());
    }
    if !(a.t_max.is_finite() && a.t_max > 0.0) {
        return Err("--t-max must be positive and finite".into());
    }
    if a.n < 2 {
        return Err("--n must be at least 2".into());
    }
    if a.deltas.iter().any(|d| !(d.is_finite() && *d >= 0.0)) {
        return Err("--delta must be >= 0 and finite".into());
    }
    if a.deltas.is_empty() {
        a.deltas = vec![0.004, 0.001];
    }
    if a.engines.is_empty() {
        a.engines = vec![EngineKind::Heap, EngineKind::Fast];
    }
    Ok(a)
}

fn json(results: &[Comparison]) -> String {
    let cases: Vec<String> = results
        .iter()
        .map(|c| {
            let w = &c.workload;
            let runs: Vec<String> = c
                .runs
                .iter()
                .map(|r| {
                    let secs: Vec<String> = r.seconds.iter().map(|s| format!("{s:.6}")).collect();
                    let ratios: Vec<String> = r
                        .ratios
                        .iter()
                        .map(|q| format!("\"{}\":{:.4}", q.to.name(), q.ratio.unwrap_or(f64::NAN)))
                        .collect();
                    format!(
                        "{{\"engine\":\"{}\",\"collisions\":{},\"elastic\":{},\"inelastic\":{},\
                         \"events\":{},\"collisions_per_second\":{:.1},\"ratio\":{:.4},\
                         \"ratios\":{{{}}},\"state_bytes\":{},\"seconds\":[{}]}}",
                        r.engine.name(),
                        r.counters.collisions,
                        r.counters.elastic,
                        r.counters.inelastic,
                        r.events,
                        r.collisions_per_second.unwrap_or(f64::NAN),
                        r.ratio.unwrap_or(f64::NAN),
                        ratios.join(","),
                        r.state_bytes,
                        secs.join(",")
                    )
                })
                .collect();
            format!(
                "{{\"n\":{},\"r0\":{},\"delta\":{},\"t_max\":{},\"seed\":{},\"realization\":{},\
                 \"repeats\":{},\"clock\":\"{}\",\"runs\":[{}]}}",
                w.initial.n,
                step_of(w).0,
                step_of(w).1,
                w.t_max,
                w.seed,
                w.realization,
                c.repeats,
                c.clock,
                runs.join(",")
            )
        })
        .collect();
    format!("{{\"cases\":[{}]}}", cases.join(","))
}

/// The workload's step law as `(r0, delta)` (every workload here is the paper's).
fn step_of(w: &Workload) -> (f64, f64) {
    match w.law {
        Law::Step { r0, delta } => (r0, delta),
        _ => (f64::NAN, f64::NAN),
    }
}

fn main() -> ExitCode {
    let args = match parse() {
        Ok(a) => a,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let mut results = Vec::new();
    for &delta in &args.deltas {
        let mut w = Workload::paper(delta, args.t_max);
        w.initial.n = args.n;
        match compare_with(&w, &args.engines, args.repeats, clock(args.wall)) {
            Ok(c) => results.push(c),
            Err(e) => {
                eprintln!("error: {e}");
                return ExitCode::FAILURE;
            }
        }
    }
    if args.json {
        println!("{}", json(&results));
        return ExitCode::SUCCESS;
    }
    let base = args.engines[0].name();
    println!(
        "N = {}, r0 = 0.1, t = 0..{}, seed 1 realization 0, {} interleaved repeats (medians), clock: {}",
        args.n,
        args.t_max,
        args.repeats,
        results.first().map_or("-", |c| c.clock)
    );
    println!(
        "{:>7} {:>10} {:>12} {:>10} {:>8} {:>14} {:>9} {:>9} {:>12}",
        "delta",
        "engine",
        "collisions",
        "elastic%",
        "events",
        "collisions/s",
        format!("x {base}"),
        "x fast",
        "state bytes"
    );
    for c in &results {
        for r in &c.runs {
            let vs_fast = r
                .ratio_to(EngineKind::Fast)
                .map_or_else(|| "-".to_string(), |q| format!("{q:.2}x"));
            println!(
                "{:>7} {:>10} {:>12} {:>9.2}% {:>8.3} {:>12.3} M {:>8.2}x {:>9} {:>12}",
                step_of(&c.workload).1,
                r.engine.name(),
                r.counters.collisions,
                100.0 * r.counters.elastic as f64 / r.counters.collisions.max(1) as f64,
                r.events as f64 / r.counters.collisions.max(1) as f64,
                r.collisions_per_second.unwrap_or(f64::NAN) / 1e6,
                r.ratio.unwrap_or(f64::NAN),
                vs_fast,
                r.state_bytes
            );
        }
    }
    ExitCode::SUCCESS
}

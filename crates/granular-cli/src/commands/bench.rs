//! `granular bench`: the performance table ([`granular_api::bench`]): the engines side
//! by side, the soft contacts, the ensemble speed-up, the cost of observation, and a
//! study's projected cost per engine (the paper preset's unless `--preset` or
//! `--config` names another); `--projection` runs that section alone. The table is
//! printed as it is measured; `--json` prints the report instead.

use granular_api::bench::{BenchPlan, BenchRequest};
use granular_core::engine::EngineKind;
use std::sync::atomic::AtomicBool;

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
    #[arg(long, default_value_t = BenchRequest::DEFAULT.repeats)]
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

pub fn exec(a: Args) -> anyhow::Result<()> {
    let plan = BenchPlan::resolve(&BenchRequest {
        t_max: a.t_max,
        projection: a.projection,
        preset: a.preset,
        config: a.config,
        engines: a.engines,
        phase_at: a.phase_at,
        repeats: a.repeats,
        quick: a.quick,
        wall: a.wall,
    })?;
    let json = a.json;
    let say = |line: &str| {
        if !json {
            outln!("{line}");
        }
    };
    // Ctrl-C ends the bench at once, as it always has: nothing is saved
    let report = plan.exec(&AtomicBool::new(false), &say)?;
    if json {
        outln!("{}", serde_json::to_string(&report)?);
    }
    Ok(())
}

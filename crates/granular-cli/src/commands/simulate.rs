//! `granular simulate`: one realization, its collision counts, speed and energy.

use crate::flags::named;
use granular_api::simulate::{SimulatePlan, SimulateRequest, Trace};
use granular_api::system::SystemRequest;
use granular_core::engine::EngineKind;
use granular_core::engine::soft::SoftSettings;
use granular_core::restitution::Law;
use granular_core::restitution::LawKind;
use serde::Serialize;

const DEFAULT: SystemRequest = SimulateRequest::DEFAULT.system;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Number of particles.
    #[arg(long, default_value_t = DEFAULT.n)]
    pub n: u64,
    /// Restitution law (default: step; soft with --engine soft). soft: contact forces,
    /// run by the soft engine; tabulated: the soft contact's measured two-body r(v), run
    /// by an event-driven engine.
    #[arg(long, value_parser = named::<LawKind>())]
    pub law: Option<LawKind>,
    /// Restitution above delta (step, smooth).
    #[arg(long, default_value_t = DEFAULT.r0)]
    pub r0: f64,
    /// Velocity scale below which collisions are elastic (step, smooth).
    #[arg(long, default_value_t = DEFAULT.delta)]
    pub delta: f64,
    /// Coefficient of restitution (constant law).
    #[arg(long)]
    pub r: Option<f64>,
    /// Exponent of the smooth law; for soft and tabulated, 1 - r ≈ (v/delta)^chi.
    #[arg(long, default_value_t = DEFAULT.chi)]
    pub chi: f64,
    /// Number density N/L.
    #[arg(long, default_value_t = DEFAULT.density)]
    pub density: f64,
    /// Final time.
    #[arg(long, default_value_t = SimulateRequest::DEFAULT.t_max)]
    pub t_max: f64,
    /// Master seed.
    #[arg(long, default_value_t = DEFAULT.seed)]
    pub seed: u64,
    /// Realization index (its stream under the master seed).
    #[arg(long, default_value_t = DEFAULT.realization)]
    pub realization: u64,
    /// Engine for the inelastic laws (soft: contact forces in time steps).
    #[arg(long, default_value = DEFAULT.engine.name(), value_parser = named::<EngineKind>())]
    pub engine: EngineKind,
    #[command(flatten)]
    pub soft: SoftArgs,
    /// One JSON object on stdout instead of a table.
    #[arg(long)]
    pub json: bool,
}

const SOFT: SoftSettings = SoftSettings::DEFAULT;

/// The contact model of `--law soft` and `--law tabulated` (see docs/soft.md).
#[derive(Debug, clap::Args)]
pub struct SoftArgs {
    /// Soft contacts: elastic exponent a of F = k xi^a + gamma xi^b xi_dot (3/2: Hertz).
    #[arg(long = "soft-a", value_name = "A", default_value_t = SOFT.a)]
    pub a: f64,
    /// Soft contacts: duration of an elastic head-on contact at unit approach speed.
    #[arg(long, value_name = "T", default_value_t = SOFT.contact_time)]
    pub contact_time: f64,
    /// Soft contacts: particle diameter (the largest overlap allowed).
    #[arg(long, value_name = "D", default_value_t = SOFT.diameter)]
    pub diameter: f64,
    /// Soft contacts: time steps per contact (accuracy).
    #[arg(long, value_name = "N", default_value_t = SOFT.steps_per_contact)]
    pub steps_per_contact: f64,
}

impl Args {
    /// The flags resolved into a plan.
    pub fn plan(&self) -> Result<SimulatePlan, granular_api::Error> {
        SimulatePlan::resolve(&SimulateRequest {
            system: SystemRequest {
                n: self.n,
                law: self.law.unwrap_or(match self.engine {
                    EngineKind::Soft => LawKind::Soft,
                    _ => LawKind::Step,
                }),
                r0: self.r0,
                delta: self.delta,
                r: self.r,
                chi: self.chi,
                density: self.density,
                seed: self.seed,
                realization: self.realization,
                engine: self.engine,
                soft: SoftSettings {
                    a: self.soft.a,
                    contact_time: self.soft.contact_time,
                    diameter: self.soft.diameter,
                    steps_per_contact: self.soft.steps_per_contact,
                    ..SOFT
                },
            },
            t_max: self.t_max,
            ..SimulateRequest::DEFAULT
        })
    }
}

#[derive(Debug, Serialize)]
struct Report {
    n: u64,
    law: Law,
    engine: &'static str,
    seed: u64,
    realization: u64,
    t_max: f64,
    collisions: u64,
    elastic: u64,
    inelastic: u64,
    /// Events the engine executed: the collisions for the heap, reference and fast
    /// engines; for the ghost engine (and the hybrid engine after its hand-off) the
    /// collisions between trains and the certificate failures (it counts the
    /// collisions inside trains); the time steps for the soft engine.
    events: u64,
    /// Soft engine: particle-steps per second of wall time (`N` times steps).
    #[serde(skip_serializing_if = "Option::is_none")]
    particle_steps_per_second: Option<f64>,
    wall_seconds: f64,
    collisions_per_second: f64,
    times: Vec<f64>,
    energy: Vec<f64>,
    energy_t23: Vec<f64>,
    collisions_at: Vec<u64>,
}

pub fn exec(a: Args) -> anyhow::Result<()> {
    let plan = a.plan()?;
    let trace = plan.exec(None)?;
    let report = Report::new(&a, plan.system.law, trace);
    if a.json {
        outln!("{}", serde_json::to_string(&report)?);
        return Ok(());
    }
    print_table(&a, &report);
    Ok(())
}

impl Report {
    /// The report of `trace`, the realization the flags `a` asked for under `law`.
    fn new(a: &Args, law: Law, trace: Trace) -> Self {
        Report {
            n: a.n,
            law,
            engine: trace.engine,
            seed: a.seed,
            realization: a.realization,
            t_max: a.t_max,
            collisions: trace.counters.collisions,
            elastic: trace.counters.elastic,
            inelastic: trace.counters.inelastic,
            events: trace.events,
            particle_steps_per_second: (a.engine == EngineKind::Soft && trace.wall_seconds > 0.0)
                .then(|| a.n as f64 * trace.events as f64 / trace.wall_seconds),
            wall_seconds: trace.wall_seconds,
            collisions_per_second: trace.collisions_per_second(),
            energy_t23: trace
                .times
                .iter()
                .zip(&trace.energy)
                .map(|(t, e)| e * t.powf(2.0 / 3.0))
                .collect(),
            times: trace.times,
            energy: trace.energy,
            collisions_at: trace.collisions_at,
        }
    }
}

/// The report as a table: a header line, one row per time, the counts and speeds.
fn print_table(a: &Args, report: &Report) {
    outln!(
        "# {} engine, {}, N = {}, seed {} realization {}",
        report.engine,
        report.law.label(),
        a.n,
        a.seed,
        a.realization
    );
    outln!(
        "{:>10} {:>14} {:>12} {:>14}",
        "t",
        "E",
        "E t^(2/3)",
        "collisions"
    );
    for i in 0..report.times.len() {
        outln!(
            "{:>10} {:>14.6e} {:>12.5} {:>14}",
            report.times[i],
            report.energy[i],
            report.energy_t23[i],
            report.collisions_at[i]
        );
    }
    outln!(
        "collisions {} (elastic {}, inelastic {}) in {:.2} s: {:.3e} collisions/s",
        report.collisions,
        report.elastic,
        report.inelastic,
        report.wall_seconds,
        report.collisions_per_second
    );
    if let Some(ps) = report.particle_steps_per_second {
        outln!(
            "time steps {} ({:.3e} particle-steps/s, {:.3} time units per second)",
            report.events,
            ps,
            a.t_max / report.wall_seconds
        );
    } else if report.events != report.collisions {
        outln!(
            "events executed {} ({:.1} collisions per event)",
            report.events,
            report.collisions as f64 / report.events.max(1) as f64
        );
    }
}

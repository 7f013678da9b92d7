//! `granular spacetime`: the trajectories of one realization as a PNG (position
//! across, time up; clusters are the dark lines).

use crate::flags::named;
use granular_api::spacetime::{SpacetimePlan, SpacetimeRequest};
use granular_api::system::SystemRequest;
use granular_core::engine::EngineKind;
use granular_core::restitution::LawKind;
use std::path::PathBuf;

const DEFAULT: SpacetimeRequest = SpacetimeRequest::DEFAULT;
const SYSTEM: SystemRequest = SpacetimeRequest::SYSTEM;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Number of particles (a few thousand show the clusters best).
    #[arg(long, default_value_t = SYSTEM.n)]
    pub n: u64,
    /// Restitution law.
    #[arg(long, default_value = SYSTEM.law.name(), value_parser = named::<LawKind>())]
    pub law: LawKind,
    /// Restitution above delta (step, smooth).
    #[arg(long, default_value_t = SYSTEM.r0)]
    pub r0: f64,
    /// Velocity scale below which collisions are elastic (step, smooth).
    #[arg(long, default_value_t = SYSTEM.delta)]
    pub delta: f64,
    /// Coefficient of restitution (constant law).
    #[arg(long)]
    pub r: Option<f64>,
    /// Exponent of the smooth law.
    #[arg(long, default_value_t = SYSTEM.chi)]
    pub chi: f64,
    /// Number density N/L.
    #[arg(long, default_value_t = SYSTEM.density)]
    pub density: f64,
    /// First time shown (> 0 on the log axis; 0 allowed with --linear).
    #[arg(long, default_value_t = DEFAULT.t_min)]
    pub t_min: f64,
    /// Last time shown.
    #[arg(long, default_value_t = DEFAULT.t_max)]
    pub t_max: f64,
    /// Frames (rows of the picture).
    #[arg(long, default_value_t = DEFAULT.frames)]
    pub frames: usize,
    /// Linear time axis instead of the logarithmic one.
    #[arg(long)]
    pub linear: bool,
    /// Master seed.
    #[arg(long, default_value_t = SYSTEM.seed)]
    pub seed: u64,
    /// Realization index (its stream under the master seed).
    #[arg(long, default_value_t = SYSTEM.realization)]
    pub realization: u64,
    /// Engine for the inelastic laws.
    #[arg(long, default_value = SYSTEM.engine.name(), value_parser = named::<EngineKind>())]
    pub engine: EngineKind,
    /// The PNG to write.
    #[arg(long, default_value = "spacetime.png")]
    pub out: PathBuf,
}

impl Args {
    /// The flags resolved into a plan.
    pub fn plan(&self) -> Result<SpacetimePlan, granular_api::Error> {
        SpacetimePlan::resolve(&SpacetimeRequest {
            system: SystemRequest {
                n: self.n,
                law: self.law,
                r0: self.r0,
                delta: self.delta,
                r: self.r,
                chi: self.chi,
                density: self.density,
                seed: self.seed,
                realization: self.realization,
                engine: self.engine,
                // the space-time picture runs the event-driven laws (soft contacts
                // keep their default model)
                soft: SYSTEM.soft,
            },
            t_min: self.t_min,
            t_max: self.t_max,
            frames: self.frames,
            log_time: !self.linear,
            out: Some(self.out.clone()),
        })
    }
}

pub fn exec(a: Args) -> anyhow::Result<()> {
    let plan = a.plan()?;
    let file = plan.exec(None)?;
    outln!("wrote {}", file.display());
    Ok(())
}

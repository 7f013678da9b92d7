//! One realization held in memory: an engine that advances to a time and shows its
//! particles and clusters. What `granular simulate` runs, and what the Python
//! package's `System` wraps.
//!
//! ```
//! use granular_api::system::{System, SystemRequest};
//! let plan = SystemRequest { n: 100, ..SystemRequest::default() }.resolve().unwrap();
//! let mut system = System::new(&plan).unwrap();
//! system.advance(8.0, None).unwrap();
//! assert_eq!(system.time(), 8.0);
//! let frame = system.frame(100);
//! let sizes: u32 = frame.clusters().iter().map(|c| c.size).sum();
//! assert_eq!(sizes, 100); // every particle is in one cluster
//! ```

use crate::error::{Error, failed, input};
use granular_core::engine::soft::{SoftLaw, SoftSettings, two_body};
use granular_core::engine::{Counters, Engine, EngineError, EngineKind, EngineVisitor};
use granular_core::init::InitialState;
use granular_core::restitution::{Law, LawKind};
use granular_core::ring::Snapshot;
use granular_ensemble::soft::TABLE_POINTS;
use granular_observe::clusters::Frame;
use std::sync::atomic::{AtomicBool, Ordering};

/// One realization as a front end asked for it, before any check. The defaults are
/// the paper's parameters (`N = 20000`, step law, `r0 = 0.1`, `delta = 0.004`).
#[derive(Debug, Clone, PartialEq)]
pub struct SystemRequest {
    /// Number of particles.
    pub n: u64,
    /// Restitution law.
    pub law: LawKind,
    /// Restitution above delta (step, smooth).
    pub r0: f64,
    /// Velocity scale below which collisions are elastic (step, smooth).
    pub delta: f64,
    /// Coefficient of restitution (constant law).
    pub r: Option<f64>,
    /// Exponent of the smooth law; for soft and tabulated, `1 - r ≈ (v/delta)^chi`.
    pub chi: f64,
    /// Number density `N/L`.
    pub density: f64,
    /// Master seed.
    pub seed: u64,
    /// Realization index (its stream under the master seed).
    pub realization: u64,
    /// Engine for the inelastic laws (`soft` for the soft law, and only for it).
    pub engine: EngineKind,
    /// The contact model of the soft and tabulated laws (`elastic_restitution` too).
    pub soft: SoftSettings,
}

impl SystemRequest {
    /// The defaults, as a constant (for flag defaults).
    pub const DEFAULT: SystemRequest = SystemRequest {
        n: 20000,
        law: LawKind::Step,
        r0: 0.1,
        delta: 0.004,
        r: None,
        chi: 1.0,
        density: 1.0,
        seed: 1,
        realization: 0,
        engine: EngineKind::Hybrid,
        soft: SoftSettings::DEFAULT,
    };

    /// Checks the values and builds the law; errors name the flag.
    pub fn resolve(&self) -> Result<SystemPlan, Error> {
        if self.r.is_some() && self.law != LawKind::Constant {
            return Err(input(format!(
                "--r is the constant law's restitution; --law {} does not take it",
                self.law.name()
            )));
        }
        let law = match self.law {
            LawKind::Step => Law::Step {
                r0: self.r0,
                delta: self.delta,
            },
            LawKind::Smooth => Law::Smooth {
                r0: self.r0,
                delta: self.delta,
                chi: self.chi,
            },
            LawKind::Constant => Law::Constant {
                r: self.r.ok_or_else(|| input("--law constant needs --r"))?,
            },
            LawKind::Sticky => Law::Sticky,
            LawKind::Soft => Law::Soft(self.soft_law()?),
            LawKind::Tabulated => Law::Tabulated(
                two_body::tabulate(&self.soft_law()?, TABLE_POINTS)
                    .map_err(|e| input(format!("--law tabulated: {e}")))?,
            ),
        };
        if (self.engine == EngineKind::Soft) != matches!(law, Law::Soft(_)) {
            return Err(input(format!(
                "--engine {} cannot run --law {}: the soft engine runs exactly the soft law",
                self.engine.name(),
                self.law.name()
            )));
        }
        law.validate().map_err(|e| input(format!("--{e}")))?;
        if !(2..=100_000_000).contains(&self.n) {
            return Err(input(format!("--n {}: need 2 <= n <= 100000000", self.n)));
        }
        let d = self.density;
        if !(d.is_finite() && d > 0.0) {
            return Err(input(format!("--density {d}: must be positive")));
        }
        Ok(SystemPlan {
            init: InitialState {
                n: usize::try_from(self.n)
                    .map_err(|_| input(format!("--n {}: too large", self.n)))?,
                density: d,
                zero_momentum: true,
            },
            law,
            engine: self.engine,
            seed: self.seed,
            realization: self.realization,
        })
    }
}

impl SystemRequest {
    /// The soft contact of `chi`, `delta` and [`SystemRequest::soft`]; errors name the
    /// flag.
    fn soft_law(&self) -> Result<SoftLaw, Error> {
        SoftLaw::from_chi_delta(self.chi, self.delta, &self.soft).map_err(|e| {
            let flag = match e.key {
                "a" => "soft-a".to_string(),
                key => key.replace('_', "-"),
            };
            input(format!("--{flag} {}: out of range: {}", e.value, e.allowed))
        })
    }
}

impl Default for SystemRequest {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// A checked realization: initial state, law, engine, and its random stream.
#[derive(Debug, Clone, PartialEq)]
pub struct SystemPlan {
    /// Initial conditions.
    pub init: InitialState,
    /// The restitution law.
    pub law: Law,
    /// The engine (the sticky gas has its own, whatever this says).
    pub engine: EngineKind,
    /// Master seed.
    pub seed: u64,
    /// Realization index.
    pub realization: u64,
}

/// What [`System`] needs of an engine, as an object.
trait AnyEngine: Send {
    fn name(&self) -> &'static str;
    fn now(&self) -> f64;
    fn advance(&mut self, until: f64) -> Result<(), EngineError>;
    fn snapshot(&self) -> Snapshot;
    fn counters(&self) -> Counters;
    fn energy(&self) -> f64;
    fn events(&self) -> u64;
}

impl<E: Engine + Send> AnyEngine for E {
    fn name(&self) -> &'static str {
        Engine::name(self)
    }
    fn now(&self) -> f64 {
        Engine::now(self)
    }
    fn advance(&mut self, until: f64) -> Result<(), EngineError> {
        Engine::advance(self, until)
    }
    fn snapshot(&self) -> Snapshot {
        Engine::snapshot(self)
    }
    fn counters(&self) -> Counters {
        Engine::counters(self)
    }
    fn energy(&self) -> f64 {
        Engine::energy(self)
    }
    fn events(&self) -> u64 {
        Engine::events(self)
    }
}

struct Boxed;

impl EngineVisitor for Boxed {
    type Output = Box<dyn AnyEngine>;
    fn visit<E: Engine + Send + 'static>(self, engine: E) -> Self::Output {
        Box::new(engine)
    }
}

/// One realization in memory.
pub struct System {
    engine: Box<dyn AnyEngine>,
    plan: SystemPlan,
}

impl std::fmt::Debug for System {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("System")
            .field("engine", &self.engine.name())
            .field("time", &self.engine.now())
            .field("plan", &self.plan)
            .finish()
    }
}

impl System {
    /// Samples the initial state of the plan's realization and builds its engine.
    pub fn new(plan: &SystemPlan) -> Result<Self, Error> {
        let ring = plan
            .init
            .sample(plan.seed, plan.realization)
            .map_err(|e| input(e.to_string()))?;
        let engine = plan
            .engine
            .build_for(ring, &plan.law, Boxed)
            .map_err(|e| failed(e.to_string()))?;
        Ok(System {
            engine,
            plan: plan.clone(),
        })
    }

    /// Executes every event up to time `t`, in slices of `t/64` (at least 1) as a
    /// study's realizations advance, so that a `cancel` flag, if given, stops it soon
    /// after it is set ([`Error::Cancelled`], at a slice boundary). The slices change
    /// nothing else: no engine's trajectory depends on where `advance` stops.
    pub fn advance(&mut self, t: f64, cancel: Option<&AtomicBool>) -> Result<(), Error> {
        if t.is_nan() {
            return Err(input("t = NaN: need a time"));
        }
        let engine_error = |e: EngineError| match e {
            EngineError::Backwards { .. } | EngineError::NotATime { .. } => input(e.to_string()),
            other => Error::Failed(Box::new(other)),
        };
        let slice = (t / 64.0).max(1.0);
        loop {
            let to = (self.engine.now() + slice).min(t);
            self.engine.advance(to).map_err(engine_error)?;
            if to >= t {
                return Ok(());
            }
            if cancel.is_some_and(|c| c.load(Ordering::Relaxed)) {
                return Err(Error::Cancelled);
            }
        }
    }

    /// The plan it was built from.
    #[must_use]
    pub fn plan(&self) -> &SystemPlan {
        &self.plan
    }

    /// The engine's name ([`granular_core::engine::Engine::name`]: `hybrid`, `fast`,
    /// `ghost`, `heap`, `reference`, `soft`, or `sticky` for the sticky gas).
    #[must_use]
    pub fn engine(&self) -> &'static str {
        self.engine.name()
    }

    /// Time up to which all events are executed.
    #[must_use]
    pub fn time(&self) -> f64 {
        self.engine.now()
    }

    /// Positions (unwrapped) and velocities at [`System::time`].
    #[must_use]
    pub fn snapshot(&self) -> Snapshot {
        self.engine.snapshot()
    }

    /// Collision counts so far.
    #[must_use]
    pub fn counters(&self) -> Counters {
        self.engine.counters()
    }

    /// Events the engine executed (fewer than the collisions for the ghost engine and
    /// the hybrid engine after its hand-off, which count the collisions inside trains).
    #[must_use]
    pub fn events(&self) -> u64 {
        self.engine.events()
    }

    /// Kinetic energy per particle.
    #[must_use]
    pub fn energy(&self) -> f64 {
        self.engine.energy()
    }

    /// The clusters now, with `boxes` boxes (SPEC §2; the studies' default is `N`).
    #[must_use]
    pub fn frame(&self, boxes: usize) -> Frame {
        Frame::new(&self.engine.snapshot(), boxes)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn laws_parse_by_name_and_say_what_they_expect() {
        assert_eq!("smooth".parse::<LawKind>(), Ok(LawKind::Smooth));
        assert_eq!(
            "warp".parse::<LawKind>().unwrap_err(),
            "unknown law 'warp' (expected step, constant, smooth, sticky, soft or tabulated)"
        );
    }

    #[test]
    fn bad_values_name_their_flag() {
        let bad = |r: SystemRequest| r.resolve().unwrap_err().to_string();
        let d = SystemRequest::default();
        assert_eq!(
            bad(SystemRequest { n: 1, ..d.clone() }),
            "--n 1: need 2 <= n <= 100000000"
        );
        assert_eq!(
            bad(SystemRequest {
                delta: -1.0,
                ..d.clone()
            }),
            "--delta = -1 is out of range: delta >= 0, finite"
        );
        assert_eq!(
            bad(SystemRequest {
                law: LawKind::Constant,
                ..d.clone()
            }),
            "--law constant needs --r"
        );
        assert_eq!(
            bad(SystemRequest { density: 0.0, ..d }),
            "--density 0: must be positive"
        );
    }

    #[test]
    fn a_cancelled_advance_stops_early() {
        let plan = SystemRequest {
            n: 300,
            ..SystemRequest::default()
        }
        .resolve()
        .unwrap();
        let mut whole = System::new(&plan).unwrap();
        whole.advance(64.0, None).unwrap();
        let mut watched = System::new(&plan).unwrap();
        let never = AtomicBool::new(false);
        watched.advance(64.0, Some(&never)).unwrap();
        assert_eq!(whole.snapshot(), watched.snapshot());
        assert_eq!(whole.counters(), watched.counters());
        let mut stopped = System::new(&plan).unwrap();
        let now = AtomicBool::new(true);
        assert!(matches!(
            stopped.advance(64.0, Some(&now)),
            Err(Error::Cancelled)
        ));
        assert!(stopped.time() < 64.0);
        assert!(matches!(whole.advance(1.0, None), Err(Error::Input(_))));
    }

    #[test]
    fn no_event_driven_engine_depends_on_the_slices() {
        for &engine in EngineKind::ALL.iter().filter(|&&k| k != EngineKind::Soft) {
            let plan = SystemRequest {
                n: 300,
                engine,
                ..SystemRequest::default()
            }
            .resolve()
            .unwrap();
            let mut sliced = System::new(&plan).unwrap();
            sliced.advance(100.0, None).unwrap();
            let mut once = System::new(&plan).unwrap();
            once.engine.advance(100.0).unwrap();
            assert_eq!(sliced.snapshot(), once.snapshot(), "{}", engine.name());
            assert_eq!(sliced.counters(), once.counters(), "{}", engine.name());
        }
    }
}

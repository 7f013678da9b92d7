//! Soft-contact molecular dynamics on the ring: the engine for restitution laws that no
//! event-driven engine can run.
//!
//! **Why.** With `1 - r(v) ≈ (v/delta)^chi` and `chi < 1` (viscoelastic spheres have
//! `chi = 1/5`), event-driven dynamics ends in inelastic collapse: infinitely many
//! collisions in finite time. Particles with a finite contact force never collapse: a
//! collapsing cluster becomes particles resting in (persistent) contact. This engine
//! integrates Newton's equations for the paper's ring with the force of
//! [`contact::Contact`] between neighbours, `F = max(0, k xi^a + gamma xi^b xi_dot)` on
//! overlap `xi`, so the paper's open question (do its observations hold for
//! `chi < 1`?) can be asked of the same observables, tables and figures.
//!
//! **Geometry.** Particles are rods of diameter `d` on a line. In one dimension rods of
//! diameter `d` with centres `y_i` on a ring of length `L + N d` are exactly point
//! particles on a ring of length `L` in the *contracted* coordinates `x_i = y_i - i d`:
//! two neighbours touch when `x_{i+1} - x_i` reaches 0 and overlap by
//! `xi = x_i - x_{i+1}`. The engine works, and reports positions, in these coordinates,
//! on the same ring of length `L = N / rho` as the event-driven engines, so densities,
//! boxes and clusters compare with theirs without an excluded-volume correction; during
//! a contact the two contracted positions are inverted by the overlap (`xi` is of order
//! `1e-3` at unit approach speed by default), which the coarse graining treats as the
//! same box. The diameter enters only as the largest overlap the contact may reach:
//! at `xi = d` the centres would cross, and the engine stops with an error instead
//! (checked every step).
//!
//! **Dynamics.** Velocity Verlet with the forces of ring neighbours only
//! (`kernel`), over a structure of arrays of gaps and velocities; the step resolves
//! the shortest contact present and grows as the gas cools (`timestep`).
//!
//! **Collisions, for the counters.** A collision is a contact that begins (a gap
//! closes) and ends (it opens again); it is counted when it ends, with restitution
//! `r = (separation speed at the end) / (approach speed at the start)`, and counted as
//! *elastic* when `r >= elastic_restitution` (default 0.9: the pair kept at least 81%
//! of its relative kinetic energy) and *inelastic* otherwise. A contact in progress is
//! not counted yet; particles resting in contact at late times (the soft counterpart of
//! inelastic collapse) are one long contact each and count once, if ever they part.
//! Observables need only positions and velocities, so clusters are the boxes' as for
//! every engine. [`Engine::events`] counts time steps.
//!
//! **Two-body restitution.** [`two_body`] measures `r(v)` with this engine and integrates
//! the contact's equation of motion independently; [`two_body::tabulate`] turns the
//! measured curve into a [`crate::restitution::Tabulated`] law, so the event-driven
//! engines can run the same `r(v)` where they can (`chi >= 1`).
//!
//! ```
//! use granular_core::engine::{Engine, soft::{SoftEngine, SoftLaw, SoftSettings}};
//! use granular_core::init::InitialState;
//! let law = SoftLaw::from_chi_delta(1.0, 0.02, &SoftSettings::default()).unwrap();
//! let ring = InitialState { n: 200, density: 1.0, zero_momentum: true }.sample(1, 0).unwrap();
//! let mut engine = SoftEngine::new(ring, law).unwrap();
//! let e0 = engine.energy();
//! engine.advance(4.0).unwrap();
//! assert!(engine.energy() < e0);
//! assert!(engine.counters().collisions > 0);
//! ```

pub mod contact;
pub(crate) mod kernel;
mod law;
pub(crate) mod timestep;
pub mod two_body;

pub use law::{CHECK_SPEED, SoftLaw, SoftSettings};

use super::{Collision, Counters, Engine, EngineError, EventSink};
use crate::ring::{Ring, Snapshot};
use contact::ContactError;
use kernel::{General, Params, Quarters, State, StepStats};
use timestep::StepRule;

#[derive(Debug, Clone, Copy)]
enum PowerKind {
    Quarters(Quarters),
    General(General),
}

/// The soft-contact engine (see the module docs).
///
/// The trajectory lives on the engine's own grid of time steps, whatever times it is
/// advanced to: `advance(t)` takes every grid step that ends by `t`, and the state at
/// `t` itself (for [`Engine::snapshot`], the energy and the counters) is a copy carried
/// the rest of the way by one partial step. So observation times and the slicing of a
/// run never change the dynamics.
#[derive(Debug, Clone)]
pub struct SoftEngine {
    law: SoftLaw,
    params: Params,
    rule: StepRule,
    powers: PowerKind,
    /// The grid state, at `grid_time`, with the first half kick of its next step
    /// (of length `next`) already applied.
    grid: State,
    grid_time: f64,
    next: f64,
    grid_counters: Counters,
    /// The state at `now` (synchronized velocities) and its counters.
    view: State,
    view_counters: Counters,
    length: f64,
    now: f64,
    steps: u64,
}

impl SoftEngine {
    /// The engine on `ring` (positions taken as contracted coordinates, see the module
    /// docs) with `law`. Fails if the law does not validate.
    pub fn new(ring: Ring, law: SoftLaw) -> Result<Self, ContactError> {
        law.validate()?;
        let length = ring.length();
        let now = ring.particles().iter().fold(0.0_f64, |t, p| t.max(p.t));
        let snap = ring.snapshot(now);
        let n = snap.len();
        let h: Vec<f64> = (0..n).map(|i| snap.gap(i)).collect();
        let c = law.contact;
        let powers = Quarters::new(c.a, c.b).map_or(
            PowerKind::General(General::new(c.a, c.b)),
            PowerKind::Quarters,
        );
        let params = Params::new(&c, law.diameter, law.elastic_restitution);
        let rule = StepRule::new(&c, law.steps_per_contact);
        let mut grid = State::new(snap.x[0], h, snap.u);
        // a step of length 0: forces and statistics of the initial state
        let st = drift_and_forces(&mut grid, powers, &params, 0.0, timestep::MAX_STEP);
        grid.accelerate(0.0);
        let next = rule.next(timestep::MAX_STEP, &st);
        let view = grid.clone();
        grid.kick(0.5 * next);
        Ok(SoftEngine {
            law,
            params,
            rule,
            powers,
            grid,
            grid_time: now,
            next,
            grid_counters: Counters::default(),
            view,
            view_counters: Counters::default(),
            length,
            now,
            steps: 0,
        })
    }

    /// The law it runs.
    #[must_use]
    pub fn law(&self) -> &SoftLaw {
        &self.law
    }

    /// Time steps taken so far (grid steps; the partial steps to observation times
    /// are not counted).
    #[must_use]
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// The length of the next grid step.
    #[must_use]
    pub fn step_size(&self) -> f64 {
        self.next
    }

    /// Pairs in contact now.
    #[must_use]
    pub fn contacts(&self) -> usize {
        self.view.h.iter().filter(|&&h| h < 0.0).count()
    }

    /// Potential energy per particle stored in the contacts now.
    #[must_use]
    pub fn potential_energy(&self) -> f64 {
        self.view.potential(&self.law.contact) / self.view.h.len() as f64
    }

    /// Kinetic plus potential energy per particle now.
    #[must_use]
    pub fn total_energy(&self) -> f64 {
        self.energy() + self.potential_energy()
    }

    /// The velocities now, in label order.
    #[must_use]
    pub fn velocities(&self) -> &[f64] {
        &self.view.u
    }

    /// One grid step; reports the contacts it ended to `sink`.
    fn grid_step<S: EventSink>(&mut self, sink: &mut S) -> Result<(), EngineError> {
        let dt = self.next;
        let before = S::WANTS_EVENTS.then(|| self.grid.onset.clone());
        let st = drift_and_forces(&mut self.grid, self.powers, &self.params, dt, self.next);
        self.steps += 1;
        self.grid_time += dt;
        if st.passed > 0 {
            return Err(pass_through(&self.grid, self.grid_time, self.law.diameter));
        }
        count(&mut self.grid_counters, &st);
        if let Some(before) = before {
            report(&self.grid, &before, self.grid_time, sink);
        }
        self.next = self.rule.next(dt, &st);
        self.grid.accelerate(0.5 * (dt + self.next));
        Ok(())
    }

    /// The view at `t` (`grid_time <= t < grid_time + next`): the grid state with its
    /// pending half kick undone, carried to `t` by one partial step.
    fn make_view(&mut self, t: f64) -> Result<(), EngineError> {
        self.view.copy_from(&self.grid);
        self.view.kick(-0.5 * self.next);
        self.view_counters = self.grid_counters;
        let dt = t - self.grid_time;
        if dt > 0.0 {
            self.view.kick(0.5 * dt);
            let st = drift_and_forces(&mut self.view, self.powers, &self.params, dt, self.next);
            if st.passed > 0 {
                return Err(pass_through(&self.view, t, self.law.diameter));
            }
            count(&mut self.view_counters, &st);
            self.view.accelerate(0.5 * dt);
        }
        Ok(())
    }
}

/// Passes 2 and 3 of a step of length `dt`, before which the rule allowed `allowed`.
fn drift_and_forces(
    s: &mut State,
    powers: PowerKind,
    p: &Params,
    dt: f64,
    allowed: f64,
) -> StepStats {
    let reach = StepRule::reach(allowed);
    match powers {
        PowerKind::Quarters(q) => s.drift_and_forces(&q, p, dt, reach),
        PowerKind::General(g) => s.drift_and_forces(&g, p, dt, reach),
    }
}

fn count(c: &mut Counters, st: &StepStats) {
    c.collisions += st.ended;
    c.elastic += st.elastic;
    c.inelastic += st.ended - st.elastic;
}

fn pass_through(s: &State, time: f64, d: f64) -> EngineError {
    let (gap, h) =
        s.h.iter()
            .enumerate()
            .find(|&(_, &h)| kernel::centres_met(h, d))
            .map_or((0, f64::NAN), |(i, &h)| (i, h));
    EngineError::PassThrough {
        time,
        gap: gap as u32,
        overlap: -h,
        diameter: d,
    }
}

/// Reports the contacts of `s` that ended in its last step (`before`: the onsets
/// before it).
fn report<S: EventSink>(s: &State, before: &[f64], time: f64, sink: &mut S) {
    let n = before.len();
    for (i, (&was, &now)) in before.iter().zip(&s.onset).enumerate() {
        if was > 0.0 && now == 0.0 {
            let j = if i + 1 == n { 0 } else { i + 1 };
            let g_out = s.u[j] - s.u[i];
            sink.collision(&Collision {
                time,
                gap: i as u32,
                g: was,
                r: g_out / was,
            });
        }
    }
}

impl Engine for SoftEngine {
    fn name(&self) -> &'static str {
        "soft"
    }

    fn now(&self) -> f64 {
        self.now
    }

    fn advance_with<S: EventSink>(&mut self, until: f64, sink: &mut S) -> Result<(), EngineError> {
        EngineError::check_forward(self.now, until)?;
        if until == f64::INFINITY {
            return Err(EngineError::Unbounded { engine: "soft" });
        }
        if until.is_nan() || self.now >= until {
            return Ok(());
        }
        while self.grid_time + self.next <= until {
            self.grid_step(sink)?;
        }
        self.make_view(until)?;
        self.now = until;
        Ok(())
    }

    fn snapshot(&self) -> Snapshot {
        let h = &self.view.h;
        let mut x = Vec::with_capacity(h.len());
        let mut at = self.view.x0;
        for &g in h {
            x.push(at);
            at += g;
        }
        Snapshot {
            time: self.now,
            length: self.length,
            x,
            u: self.view.u.clone(),
            aggregates: None,
        }
    }

    fn counters(&self) -> Counters {
        self.view_counters
    }

    fn energy(&self) -> f64 {
        crate::ring::energy(self.view.u.iter().copied())
    }

    fn events(&self) -> u64 {
        self.steps
    }

    fn state_bytes(&self) -> usize {
        std::mem::size_of_val(self) + 2 * self.grid.bytes()
    }
}

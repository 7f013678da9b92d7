//! Physics of the one-dimensional freely cooling granular gas.
//!
//! `N` point particles of unit mass on a ring of length `L` fly freely between
//! collisions; neighbours that meet collide with a coefficient of restitution that may
//! depend on their approach speed (paper eq. 1 and 2). The crate holds the pure pieces:
//! the collision kernel ([`collision`]), restitution laws ([`restitution`]), the ring
//! state ([`ring`]), seeded initial conditions ([`init`]) and exact event-driven engines
//! ([`engine`]). It does no I/O and spawns no threads.
//!
//! Units: lengths in the initial mean spacing `L/N`, velocities in the width of the
//! initial Gaussian, so time is in spacing / velocity width; in these units the initial
//! mean time between collisions of a particle is `sqrt(pi)/2 ≈ 0.886`.
//!
//! ```
//! use granular_core::{engine::{Engine, fast::FastEngine}, init::InitialState,
//!                     restitution::Step};
//! let ring = InitialState { n: 1000, density: 1.0, zero_momentum: true }.sample(1, 0).unwrap();
//! let mut engine = FastEngine::new(ring, Step { r0: 0.1, delta: 0.004 });
//! let e0 = engine.energy();
//! engine.advance(16.0).unwrap();
//! assert!(engine.energy() < e0);
//! assert!(engine.counters().collisions > 0);
//! ```

pub mod collision;
pub mod engine;
pub mod init;
pub mod restitution;
pub mod ring;

//! The two-body restitution curve `r(v)`: measured with the engine, and integrated
//! independently.
//!
//! [`measure`] collides two particles head-on at approach speed `v` on an otherwise
//! empty ring with the [`SoftEngine`] itself (same integrator, same step rule as a gas)
//! and returns `r = (separation speed) / v`. [`reference`](fn@reference) integrates the contact's
//! dimensionless equation of motion (see [`super::contact`])
//!
//! ```text
//! y'' = -max(0, ((a+1)/2) y^a + (beta / (2 I)) y^b y'),   y(0) = 0, y'(0) = 1,
//! ```
//!
//! by adaptive fourth-order Runge–Kutta (step doubling, local error `1e-12`), giving
//! `R(beta) = -y'` when `y` returns to 0, so `r(v) = R(beta(v))`. To first order
//! `1 - R = beta`, i.e. `1 - r ≈ (v/delta)^chi`. [`tabulate`] measures `r` on a
//! logarithmic grid of speeds and returns a [`Tabulated`] law: the event-driven engines
//! then run the soft contact's `r(v)`.

use super::contact::{Contact, i_integral};
use super::{SoftEngine, SoftLaw};
use crate::engine::{Engine, EngineError};
use crate::restitution::{Tabulated, TabulatedError};
use crate::ring::Ring;

/// Why a two-body measurement failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TwoBodyError {
    /// The engine stopped.
    #[error(transparent)]
    Engine(#[from] EngineError),
    /// The contact did not end within the time allowed.
    #[error("a contact at approach speed {v} did not end within t = {time}")]
    Endless {
        /// Approach speed.
        v: f64,
        /// Time waited.
        time: f64,
    },
    /// The measured points do not make a table.
    #[error(transparent)]
    Tabulated(#[from] TabulatedError),
    /// The law has no velocity scale to place the table's speeds.
    #[error("the contact has no velocity scale delta (no damping, or chi <= 0)")]
    NoScale,
}

/// The restitution of a head-on contact at approach speed `v > 0`, measured with the
/// engine (see the module docs).
pub fn measure(law: &SoftLaw, v: f64) -> Result<f64, TwoBodyError> {
    let c = law.contact;
    let x = c.max_overlap(v);
    // particle 1 starts one maximal overlap away; the ring is long enough that the
    // pair meets once
    let length = 1.0e6 * (1.0 + x);
    let ring = Ring::new(length, &[0.0, x], &[0.5 * v, -0.5 * v])
        .map_err(|_| TwoBodyError::Endless { v, time: 0.0 })?;
    let mut e = SoftEngine::new(ring, *law).map_err(|_| TwoBodyError::Endless { v, time: 0.0 })?;
    let chunk = 4.0 * c.contact_time(v) + x / v;
    let mut t = 0.0;
    for _ in 0..100_000 {
        t += chunk;
        e.advance(t)?;
        if e.counters().collisions > 0 {
            let u = e.velocities();
            return Ok((u[1] - u[0]) / v);
        }
    }
    Err(TwoBodyError::Endless { v, time: t })
}

/// `R(beta)` for the contact exponents of `c`: the numerically integrated restitution
/// at dimensionless damping `beta` (see the module docs).
#[must_use]
pub fn reference(c: &Contact, beta: f64) -> f64 {
    let (a, b) = (c.a, c.b);
    let spring = 0.5 * (a + 1.0);
    let damp = beta / (2.0 * i_integral(a, b));
    let accel = |y: f64, w: f64| {
        if y <= 0.0 {
            0.0
        } else {
            -(spring * y.powf(a) + damp * y.powf(b) * w).max(0.0)
        }
    };
    let rk4 = |(y, w): (f64, f64), h: f64| {
        let (k1y, k1w) = (w, accel(y, w));
        let (k2y, k2w) = (
            w + 0.5 * h * k1w,
            accel(y + 0.5 * h * k1y, w + 0.5 * h * k1w),
        );
        let (k3y, k3w) = (
            w + 0.5 * h * k2w,
            accel(y + 0.5 * h * k2y, w + 0.5 * h * k2w),
        );
        let (k4y, k4w) = (w + h * k3w, accel(y + h * k3y, w + h * k3w));
        (
            y + h / 6.0 * (k1y + 2.0 * k2y + 2.0 * k3y + k4y),
            w + h / 6.0 * (k1w + 2.0 * k2w + 2.0 * k3w + k4w),
        )
    };
    const TOL: f64 = 1e-12;
    let mut s = (0.0, 1.0);
    let mut h = 1e-4;
    for _ in 0..10_000_000 {
        let big = rk4(s, 2.0 * h);
        let half = rk4(rk4(s, h), h);
        let err = (big.0 - half.0).abs() + (big.1 - half.1).abs();
        if err <= TOL || h < 1e-12 {
            // accept, with Richardson extrapolation
            let next = (
                half.0 + (half.0 - big.0) / 15.0,
                half.1 + (half.1 - big.1) / 15.0,
            );
            if next.0 <= 0.0 && s.0 > 0.0 {
                return -next.1;
            }
            s = next;
        }
        let grow = if err > 0.0 {
            0.9 * (TOL / err).powf(0.2)
        } else {
            2.0
        };
        h *= grow.clamp(0.2, 2.0);
    }
    f64::NAN
}

/// The restitution at approach speed `v` by [`reference`](fn@reference) (`beta = C v^chi`).
#[must_use]
pub fn reference_at(c: &Contact, v: f64) -> f64 {
    reference(c, c.beta(v))
}

/// `1 - r` at the slowest speed [`tabulate`] measures: well above the integration
/// error of a nearly elastic contact (rms `5e-5` at 40 steps per contact), so the
/// table's power-law continuation below it, `1 - r ∝ v^chi`, starts from a measured
/// slope.
pub const TABLE_LOWEST: f64 = 0.01;

/// The speeds at which [`tabulate`] measures: `points` logarithmically spaced from
/// `delta · TABLE_LOWEST^(1/chi)` (where `1 - r ≈ 0.01`) to `max(16, 1000 delta)`.
#[must_use]
pub fn table_speeds(delta: f64, chi: f64, points: usize) -> Vec<f64> {
    let lo = (delta * TABLE_LOWEST.powf(1.0 / chi)).ln();
    let hi = (16.0f64).max(1e3 * delta).ln();
    (0..points)
        .map(|i| (lo + (hi - lo) * i as f64 / (points - 1).max(1) as f64).exp())
        .collect()
}

/// The law's measured two-body `r(v)` as a [`Tabulated`] law on
/// [`table_speeds`]`(delta, chi, points)`, continued below its slowest point by the
/// exact small-speed law `1 - r ∝ v^chi`.
pub fn tabulate(law: &SoftLaw, points: usize) -> Result<Tabulated, TwoBodyError> {
    let delta = law.delta().ok_or(TwoBodyError::NoScale)?;
    let g = table_speeds(delta, law.chi(), points);
    let r = g
        .iter()
        .map(|&v| measure(law, v))
        .collect::<Result<Vec<f64>, _>>()?;
    Ok(Tabulated::new(&g, &r)?.with_tail(law.chi())?)
}

//! Initial conditions, seeded per realization.
//!
//! Realization `k` of a study with master seed `s` draws from a ChaCha8 generator
//! (`rand_chacha::ChaCha8Rng`) keyed by `seed_from_u64(s)` on stream `k`, so every
//! realization has its own independent stream whatever order, thread, shard or machine
//! runs it. Positions are i.i.d. uniform on `[0, L)`, then sorted; velocities are i.i.d.
//! standard normal (unit width, the unit of velocity); by default their mean is
//! subtracted so the total momentum is zero up to rounding.
//!
//! ```
//! use granular_core::init::InitialState;
//! let init = InitialState { n: 1000, density: 1.0, zero_momentum: true };
//! let a = init.sample(7, 3).unwrap();
//! let b = init.sample(7, 3).unwrap();
//! assert_eq!(a, b); // same (seed, realization): same state, bit for bit
//! assert!(a.momentum().abs() < 1e-10);
//! ```

use crate::ring::{Ring, RingError};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};

/// How realizations start.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InitialState {
    /// Number of particles `N >= 2`.
    pub n: usize,
    /// Number density `rho = N / L`.
    pub density: f64,
    /// Subtract the mean velocity so the total momentum is zero.
    pub zero_momentum: bool,
}

impl InitialState {
    /// The paper's system: `N = 20000`, `rho = 1`, zero total momentum.
    #[must_use]
    pub fn paper() -> Self {
        InitialState {
            n: 20_000,
            density: 1.0,
            zero_momentum: true,
        }
    }

    /// Ring length `L = N / rho`.
    #[must_use]
    pub fn length(&self) -> f64 {
        self.n as f64 / self.density
    }

    /// The generator of realization `realization` under master seed `seed`.
    #[must_use]
    pub fn rng(seed: u64, realization: u64) -> ChaCha8Rng {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(realization);
        rng
    }

    /// Draws the initial ring of one realization.
    pub fn sample(&self, seed: u64, realization: u64) -> Result<Ring, RingError> {
        let length = self.length();
        let mut rng = Self::rng(seed, realization);
        let mut x: Vec<f64> = (0..self.n).map(|_| rng.random::<f64>() * length).collect();
        x.sort_by(f64::total_cmp);
        let mut u: Vec<f64> = (0..self.n).map(|_| rng.sample(StandardNormal)).collect();
        if self.zero_momentum && !u.is_empty() {
            let mean = u.iter().sum::<f64>() / u.len() as f64;
            u.iter_mut().for_each(|v| *v -= mean);
        }
        Ring::new(length, &x, &u)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn realizations_differ_and_repeat() {
        let init = InitialState {
            n: 100,
            density: 2.0,
            zero_momentum: false,
        };
        let a = init.sample(1, 0).unwrap();
        assert_eq!(a.length(), 50.0);
        assert_ne!(a, init.sample(1, 1).unwrap());
        assert_ne!(a, init.sample(2, 0).unwrap());
        assert_eq!(a, init.sample(1, 0).unwrap());
        assert!(a.particles().windows(2).all(|w| w[0].x <= w[1].x));
        assert!(a.particles().iter().all(|p| (0.0..50.0).contains(&p.x)));
    }

    #[test]
    fn velocities_have_unit_variance() {
        let init = InitialState {
            n: 200_000,
            density: 1.0,
            zero_momentum: true,
        };
        let r = init.sample(11, 0).unwrap();
        let e = r.energy();
        // 2E = <u^2> - <u>^2 = 1 within 5 standard errors (sd of u^2 is sqrt(2)).
        assert!(
            (2.0 * e - 1.0).abs() < 5.0 * (2.0f64 / 200_000.0).sqrt(),
            "2E = {}",
            2.0 * e
        );
        assert!(r.momentum().abs() < 1e-9);
    }

    #[test]
    fn too_few_particles_is_an_error() {
        let init = InitialState {
            n: 1,
            density: 1.0,
            zero_momentum: true,
        };
        assert!(init.sample(0, 0).is_err());
    }
}

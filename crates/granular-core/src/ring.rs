//! The state of the gas on a ring: particles with lazily advanced clocks.
//!
//! Each [`Particle`] stores its position `x` at its own time stamp `t` and its velocity
//! `u`; its position at any later time `s` is `x + u (s - t)`. An engine touches only the
//! particles of a collision, so an event costs O(1) particle updates whatever `N` is, and
//! every position is computed from a time difference, never from the absolute time, so no
//! precision is lost as `t` grows.
//!
//! Positions are *unwrapped*: particle labels run `0..N` along the ring and, at any common
//! time, `x_0 <= x_1 <= ... <= x_{N-1} <= x_0 + L`. The gap behind particle `N-1` is
//! `x_0 + L - x_{N-1}`. Wrapping into `[0, L)` happens only when a snapshot is taken, and
//! `floor(x / L)` is each particle's winding number.

/// One point particle of unit mass.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Particle {
    /// Position at time `t` (unwrapped).
    pub x: f64,
    /// Velocity.
    pub u: f64,
    /// Time stamp of `x`.
    pub t: f64,
}

impl Particle {
    /// Position at time `s >= self.t`.
    #[inline(always)]
    #[must_use]
    pub fn at(&self, s: f64) -> f64 {
        self.x + self.u * (s - self.t)
    }
}

/// Particles on a ring of length `length`, in label (= ring) order.
#[derive(Debug, Clone, PartialEq)]
pub struct Ring {
    length: f64,
    particles: Vec<Particle>,
}

/// Why a ring cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RingError {
    /// Fewer than two particles.
    #[error("a ring needs at least 2 particles, got {0}")]
    TooFewParticles(usize),
    /// Length not positive and finite.
    #[error("ring length must be positive and finite, got {0}")]
    BadLength(f64),
    /// Positions not in ring order or velocities not finite.
    #[error("particle {0} is out of ring order or not finite")]
    BadParticle(usize),
}

impl Ring {
    /// A ring from positions (non-decreasing, spanning less than `length`) and velocities,
    /// all stamped at time 0.
    pub fn new(length: f64, x: &[f64], u: &[f64]) -> Result<Self, RingError> {
        if !(length.is_finite() && length > 0.0) {
            return Err(RingError::BadLength(length));
        }
        let n = x.len();
        if n < 2 || u.len() != n {
            return Err(RingError::TooFewParticles(n.min(u.len())));
        }
        for i in 0..n {
            let ordered = i == 0 || x[i] >= x[i - 1];
            if !(x[i].is_finite() && u[i].is_finite() && ordered) {
                return Err(RingError::BadParticle(i));
            }
        }
        if x[n - 1] > x[0] + length {
            return Err(RingError::BadParticle(n - 1));
        }
        let particles = x
            .iter()
            .zip(u)
            .map(|(&x, &u)| Particle { x, u, t: 0.0 })
            .collect();
        Ok(Ring { length, particles })
    }

    /// Ring length `L`.
    #[must_use]
    pub fn length(&self) -> f64 {
        self.length
    }

    /// Number of particles `N`.
    #[must_use]
    pub fn len(&self) -> usize {
        self.particles.len()
    }

    /// Always false: a ring has at least two particles.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.particles.is_empty()
    }

    /// The particles in label order.
    #[must_use]
    pub fn particles(&self) -> &[Particle] {
        &self.particles
    }

    /// Mutable access for engines.
    pub fn particles_mut(&mut self) -> &mut [Particle] {
        &mut self.particles
    }

    /// The particles and the length, taken apart.
    #[must_use]
    pub fn into_parts(self) -> (f64, Vec<Particle>) {
        (self.length, self.particles)
    }

    /// Rebuilds a ring from parts an engine owned (no checks).
    #[must_use]
    pub fn from_parts(length: f64, particles: Vec<Particle>) -> Self {
        Ring { length, particles }
    }

    /// Kinetic energy per particle, `(1/N) Σ u_i^2 / 2`.
    #[must_use]
    pub fn energy(&self) -> f64 {
        energy(self.particles.iter().map(|p| p.u))
    }

    /// Total momentum `Σ u_i`.
    #[must_use]
    pub fn momentum(&self) -> f64 {
        self.particles.iter().map(|p| p.u).sum()
    }

    /// The state at time `s` (no particle stamped later than `s`), without changing it.
    #[must_use]
    pub fn snapshot(&self, s: f64) -> Snapshot {
        Snapshot::at(self.length, &self.particles, s)
    }
}

/// Kinetic energy per particle of a set of unit-mass velocities.
pub fn energy(u: impl ExactSizeIterator<Item = f64>) -> f64 {
    let n = u.len();
    let s: f64 = u.map(|v| v * v).sum();
    0.5 * s / n as f64
}

/// Positions and velocities of every particle at one time, in label order.
///
/// `x` is unwrapped (see the module docs); [`Snapshot::wrapped`] gives `[0, L)`.
#[derive(Debug, Clone, PartialEq)]
pub struct Snapshot {
    /// Observation time.
    pub time: f64,
    /// Ring length.
    pub length: f64,
    /// Unwrapped positions at `time`.
    pub x: Vec<f64>,
    /// Velocities at `time`.
    pub u: Vec<f64>,
    /// For the sticky gas only: the masses of the aggregates in ring order, starting
    /// with the aggregate that holds particle 0 (they sum to `N`). `None` for engines
    /// whose particles never merge.
    pub aggregates: Option<Vec<u32>>,
}

impl Snapshot {
    /// Snapshot of lazily advanced particles at time `s`.
    #[must_use]
    pub fn at(length: f64, particles: &[Particle], s: f64) -> Self {
        Snapshot {
            time: s,
            length,
            x: particles.iter().map(|p| p.at(s)).collect(),
            u: particles.iter().map(|p| p.u).collect(),
            aggregates: None,
        }
    }

    /// Position of particle `i` wrapped into `[0, L)`.
    #[inline]
    #[must_use]
    pub fn wrapped(&self, i: usize) -> f64 {
        let y = self.x[i].rem_euclid(self.length);
        if y >= self.length { 0.0 } else { y }
    }

    /// Number of particles.
    #[must_use]
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// True when the snapshot holds no particles.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// Kinetic energy per particle.
    #[must_use]
    pub fn energy(&self) -> f64 {
        energy(self.u.iter().copied())
    }

    /// Gap between particle `i` and its right neighbour (the last particle's right
    /// neighbour is particle 0, one length further on).
    #[inline]
    #[must_use]
    pub fn gap(&self, i: usize) -> f64 {
        let n = self.x.len();
        if i + 1 == n {
            self.x[0] + self.length - self.x[i]
        } else {
            self.x[i + 1] - self.x[i]
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rejects_bad_rings() {
        assert!(matches!(
            Ring::new(1.0, &[0.1], &[0.0]),
            Err(RingError::TooFewParticles(1))
        ));
        assert!(matches!(
            Ring::new(0.0, &[0.1, 0.2], &[0.0, 0.0]),
            Err(RingError::BadLength(_))
        ));
        assert!(matches!(
            Ring::new(1.0, &[0.3, 0.2], &[0.0, 0.0]),
            Err(RingError::BadParticle(1))
        ));
        assert!(matches!(
            Ring::new(1.0, &[0.3, 0.4], &[0.0, f64::NAN]),
            Err(RingError::BadParticle(1))
        ));
    }

    #[test]
    fn snapshot_wraps_and_measures_gaps() {
        let r = Ring::new(10.0, &[-0.5, 3.0, 9.0], &[1.0, 0.0, 0.0]).unwrap();
        let s = r.snapshot(0.25);
        assert_eq!(s.x[0], -0.25);
        assert_eq!(s.wrapped(0), 9.75);
        assert_eq!(s.gap(2), -0.25 + 10.0 - 9.0);
        assert_eq!(s.gap(0), 3.25);
    }
}

//! The collision kernel of the paper's eq. 1.
//!
//! Two point particles of equal mass, `i` on the left and `j` on the right, meet with
//! approach speed `g = u_i - u_j > 0`. With coefficient of restitution `r`,
//!
//! ```text
//! u_i' = u_i (1 - r)/2 + u_j (1 + r)/2
//! u_j' = u_j (1 - r)/2 + u_i (1 + r)/2
//! ```
//!
//! Momentum `u_i + u_j` is conserved, the relative velocity is reversed and scaled,
//! `u_i' - u_j' = -r g`, and the kinetic energy (mass 1, `u^2/2` per particle) drops by
//! exactly `(1 - r^2) g^2 / 4`. For `r = 1` the velocities are swapped bit for bit.
//!
//! ```
//! use granular_core::collision::collide;
//! let (a, b) = collide(1.0, -1.0, 0.5);
//! assert_eq!((a, b), (-0.5, 0.5));
//! // elastic: an exact swap
//! assert_eq!(collide(0.3, -0.7, 1.0), (-0.7, 0.3));
//! ```

/// Post-collision velocities `(u_i', u_j')` of the left particle `i` and the right particle
/// `j` for coefficient of restitution `r` (paper eq. 1). Pure; every engine calls it.
#[inline(always)]
#[must_use]
pub fn collide(ui: f64, uj: f64, r: f64) -> (f64, f64) {
    let keep = 0.5 * (1.0 - r);
    let give = 0.5 * (1.0 + r);
    (ui * keep + uj * give, uj * keep + ui * give)
}

/// Kinetic energy lost in a collision with approach speed `g` and restitution `r`:
/// `(1 - r^2) g^2 / 4` (unit masses).
#[inline]
#[must_use]
pub fn energy_loss(g: f64, r: f64) -> f64 {
    0.25 * (1.0 - r * r) * g * g
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn ke(a: f64, b: f64) -> f64 {
        0.5 * (a * a + b * b)
    }

    #[test]
    fn elastic_is_an_exact_swap() {
        for &(a, b) in &[(1.0, -1.0), (0.123_456_789, -3.5e-7), (1e-300, -2.0)] {
            assert_eq!(collide(a, b, 1.0), (b, a));
        }
    }

    #[test]
    fn perfectly_inelastic_gives_equal_velocities() {
        let (a, b) = collide(0.7, -0.1, 0.0);
        assert_eq!(a, b);
        assert!((a - 0.3).abs() < 1e-15);
    }

    proptest! {
        #[test]
        fn conserves_momentum_and_loses_the_stated_energy(
            ui in -10.0f64..10.0, dg in 1e-6f64..10.0, r in 0.0f64..=1.0
        ) {
            let uj = ui - dg;
            let g = ui - uj;
            let (a, b) = collide(ui, uj, r);
            let p = ui + uj;
            let scale = ui.abs() + uj.abs();
            prop_assert!(((a + b) - p).abs() <= 1e-12 * scale.max(1e-300));
            // relative velocity reversed and scaled by r
            prop_assert!(((a - b) + r * g).abs() <= 1e-12 * scale);
            let loss = ke(ui, uj) - ke(a, b);
            prop_assert!((loss - energy_loss(g, r)).abs() <= 1e-11 * ke(ui, uj).max(1e-300));
        }
    }
}

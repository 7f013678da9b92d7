//! The exact sticky-gas curves the figures draw, from [`crate::theory`]: `f(z)` of
//! `N(M,t) = t^{-4/3} f(M/t^{2/3})` and `lim E t^{2/3}`, both computed, not tabulated.

/// `lim E(t) t^{2/3}` of the sticky gas with unit-variance Gaussian velocities, `rho = 1`.
#[must_use]
pub fn sticky_energy_constant() -> f64 {
    crate::theory::sticky_energy()
}

/// The sticky-gas mass scaling function `f(z)`; `None` where it is not defined or too
/// small to draw (`z <= 0` or `z > 6`).
#[must_use]
pub fn sticky_mass_scaling(z: f64) -> Option<f64> {
    if !(z > 0.0 && z <= 6.0) {
        return None;
    }
    let f = crate::theory::sticky_mass_scaling(z);
    f.is_finite().then_some(f)
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn matches_the_tabulated_values() {
        // SPEC §5: f(1) = 0.486, f(4) = 0.00176, to three digits (half a unit of the last)
        assert!((sticky_mass_scaling(1.0).unwrap() - 0.486).abs() <= 5e-4);
        assert!((sticky_mass_scaling(4.0).unwrap() - 0.00176).abs() <= 5e-6);
        assert!(sticky_mass_scaling(7.0).is_none());
        assert!((sticky_energy_constant() - 0.2214).abs() < 1e-4);
    }
}

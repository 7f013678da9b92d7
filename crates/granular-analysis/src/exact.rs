//! The exact sticky-gas curves the figures draw, behind one seam.
//!
//! The exact results live in [`crate::theory`] (written separately: FMP eq. 105 for
//! `f(z)` of `N(M,t) = t^{-4/3} f(M/t^{2/3})`, and `E t^{2/3} -> 0.2214`). Until that
//! module provides them, this file is a **stub**: the energy constant is the number of
//! SPEC §5, and `f(z)` is a log-log interpolation of the values tabulated in SPEC §5
//! (`f(0.1) = 1.364, ..., f(4) = 0.00176`), with the small-`z` asymptote
//! `(2 pi z)^{-1/2}` below `z = 0.1`. Replace the two bodies with calls to
//! `crate::theory` when it exists; nothing else in the crate needs to change.

/// `lim E(t) t^{2/3}` of the sticky gas with unit-variance Gaussian velocities, `rho = 1`.
#[must_use]
pub fn sticky_energy_constant() -> f64 {
    0.2214
}

/// The sticky-gas mass scaling function `f(z)` (stub, see the module docs); `None`
/// outside `0 < z <= 4`.
#[must_use]
pub fn sticky_mass_scaling(z: f64) -> Option<f64> {
    const TABLE: [(f64, f64); 6] = [
        (0.1, 1.364),
        (0.5, 0.714),
        (1.0, 0.486),
        (2.0, 0.166),
        (3.0, 0.0272),
        (4.0, 0.00176),
    ];
    if !(z > 0.0 && z <= 4.0) {
        return None;
    }
    if z < TABLE[0].0 {
        return Some((2.0 * std::f64::consts::PI * z).powf(-0.5));
    }
    TABLE.windows(2).find_map(|w| {
        let ((z0, f0), (z1, f1)) = (w[0], w[1]);
        (z >= z0 && z <= z1).then(|| {
            let a = (z.ln() - z0.ln()) / (z1.ln() - z0.ln());
            (f0.ln() + a * (f1.ln() - f0.ln())).exp()
        })
    })
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn stub_reproduces_the_tabulated_values() {
        assert!((sticky_mass_scaling(1.0).unwrap() - 0.486).abs() < 1e-12);
        assert!((sticky_mass_scaling(4.0).unwrap() - 0.00176).abs() < 1e-12);
        assert!(sticky_mass_scaling(5.0).is_none());
        // the small-z asymptote joins the table within 10% at z = 0.1
        let asym = (2.0 * std::f64::consts::PI * 0.1f64).powf(-0.5);
        assert!((asym / 1.364 - 1.0).abs() < 0.1);
    }
}

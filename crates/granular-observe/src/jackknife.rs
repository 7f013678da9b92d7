//! The delete-one-block jackknife, written once: every standard error of the program
//! (table entries here, estimates in the analysis, validation checks) comes from
//! [`standard_error`].
//!
//! Realizations are grouped into `G` blocks. An estimate `θ` is recomputed with each
//! block `g` left out, `θ_{-g}`, and
//!
//! `SE^2 = (G-1)/G Σ_g (θ_{-g} - θ̄)^2`,  `θ̄ = (1/G) Σ_g θ_{-g}`.
//!
//! This accounts for the correlation between the clusters (or times, or sizes) of one
//! realization, which a per-sample error ignores. Table entries are ratios of sums over
//! blocks, `θ = f(Σ_g a_g, Σ_g b_g)`; [`ratio`] forms the leave-one-out sums exactly
//! (integers, or [`ExactSum`]s), so a table is a pure function of its block sums.
//!
//! ```
//! use granular_observe::jackknife::{ratio, standard_error};
//! // four blocks of one realization each, values 1, 2, 3, 4: the mean and its error
//! let parts: Vec<(i128, i128)> = vec![(1, 1), (2, 1), (3, 1), (4, 1)];
//! let (mean, se) = ratio(&parts, |a, b| a / b);
//! assert_eq!(mean, 2.5);
//! // the jackknife error of a mean is the usual s / sqrt(G)
//! let s = (5.0f64 / 3.0).sqrt();
//! assert!((se - s / 2.0).abs() < 1e-12);
//! assert_eq!(standard_error(&[1.0]), None); // one block: no error
//! ```

use crate::exact::ExactSum;

/// The jackknife standard error from the leave-one-out values `θ_{-g}` of `G` blocks,
/// `sqrt((G-1)/G Σ_g (θ_{-g} - θ̄)^2)`; `None` with fewer than two.
#[must_use]
pub fn standard_error(leave_one_out: &[f64]) -> Option<f64> {
    let g = leave_one_out.len();
    if g < 2 {
        return None;
    }
    let avg = leave_one_out.iter().sum::<f64>() / g as f64;
    let var =
        leave_one_out.iter().map(|v| (v - avg).powi(2)).sum::<f64>() * (g as f64 - 1.0) / g as f64;
    Some(var.sqrt())
}

/// A per-block sum that adds and subtracts exactly, so leave-one-out sums are exact.
pub trait BlockSum: Copy {
    /// The empty sum.
    fn zero() -> Self;
    /// `self + other`, exactly.
    fn plus(self, other: Self) -> Self;
    /// `self - other`, exactly.
    fn minus(self, other: Self) -> Self;
    /// The sum as the nearest `f64`.
    fn value(self) -> f64;
    /// Whether the sum is zero.
    fn is_zero(self) -> bool;
}

impl BlockSum for i128 {
    fn zero() -> Self {
        0
    }
    fn plus(self, other: Self) -> Self {
        self + other
    }
    fn minus(self, other: Self) -> Self {
        self - other
    }
    fn value(self) -> f64 {
        self as f64
    }
    fn is_zero(self) -> bool {
        self == 0
    }
}

impl BlockSum for ExactSum {
    fn zero() -> Self {
        ExactSum::default()
    }
    fn plus(mut self, other: Self) -> Self {
        self.merge(&other);
        self
    }
    fn minus(self, other: Self) -> Self {
        ExactSum::minus(&self, &other)
    }
    fn value(self) -> f64 {
        ExactSum::value(&self)
    }
    fn is_zero(self) -> bool {
        ExactSum::is_zero(&self)
    }
}

/// `θ = theta(A, B)` of the block sums `A = Σ_g a_g`, `B = Σ_g b_g` (one `(a_g, b_g)` per
/// block in `parts`), with its jackknife standard error from `theta(A - a_g, B - b_g)`:
/// `(θ, SE)`. `θ` is `NaN` when `B = 0`; the error is `NaN` with fewer than two blocks or
/// when a leave-one-out `B` is zero.
pub fn ratio<A: BlockSum, B: BlockSum>(
    parts: &[(A, B)],
    theta: impl Fn(f64, f64) -> f64,
) -> (f64, f64) {
    let (a, b) = parts.iter().fold((A::zero(), B::zero()), |(x, y), (p, q)| {
        (x.plus(*p), y.plus(*q))
    });
    let mean = if b.is_zero() {
        f64::NAN
    } else {
        theta(a.value(), b.value())
    };
    if parts.len() < 2 {
        return (mean, f64::NAN);
    }
    let mut loo = Vec::with_capacity(parts.len());
    for (p, q) in parts {
        let d = b.minus(*q);
        if d.is_zero() {
            return (mean, f64::NAN);
        }
        loo.push(theta(a.minus(*p).value(), d.value()));
    }
    (mean, standard_error(&loo).unwrap_or(f64::NAN))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn leave_one_out_is_exact_and_a_single_block_has_no_error() {
        // blocks with values 1, 2, 4 (one realization each): mean 7/3
        let parts = [(1i128, 1i128), (2, 1), (4, 1)];
        let (m, s) = ratio(&parts, |a, b| a / b);
        assert!((m - 7.0 / 3.0).abs() < 1e-15);
        let xs = [1.0f64, 2.0, 4.0];
        let sd = (xs.iter().map(|x| (x - m).powi(2)).sum::<f64>() / 2.0).sqrt();
        assert!((s - sd / 3f64.sqrt()).abs() < 1e-12);
        let (m, s) = ratio(&[(3i128, 1i128)], |a, b| a / b);
        assert_eq!(m, 3.0);
        assert!(s.is_nan());
        // a block that holds all of the denominator: no leave-one-out value
        let (m, s) = ratio(&[(1i128, 0i128), (2, 2)], |a, b| a / b);
        assert_eq!(m, 1.5);
        assert!(s.is_nan());
        assert!(ratio::<i128, i128>(&[], |a, b| a / b).0.is_nan());
    }

    #[test]
    fn exact_sums_and_integers_give_the_same_ratio() {
        let ints = [(3i128, 2i128), (5, 2), (11, 3)];
        let exact: Vec<(ExactSum, ExactSum)> = ints
            .iter()
            .map(|&(a, b)| {
                let (mut x, mut y) = (ExactSum::default(), ExactSum::default());
                x.add(a as f64);
                y.add(b as f64);
                (x, y)
            })
            .collect();
        let theta = |a: f64, b: f64| 0.5 * a / b;
        assert_eq!(ratio(&ints, theta), ratio(&exact, theta));
    }
}

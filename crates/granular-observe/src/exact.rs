//! Exact, order-independent sums of floating-point values.
//!
//! An [`ExactSum`] rounds each value once to a fixed-point grid of `2^-80` and adds the
//! integers in 128 bits. Integer addition is associative, so a sum over realizations is
//! the same bit pattern whatever the order of addition: across threads, shards merged
//! later, or a resumed run. The grid is fine enough for every quantity the run
//! accumulates (a velocity variance of `1e-14` keeps ten significant digits) and the
//! range, `|sum| < 2^47 ≈ 1.4e14`, far exceeds any ensemble sum of them.
//!
//! ```
//! use granular_observe::exact::ExactSum;
//! let xs = [0.1, 1e-9, 3.0, -0.25, 7e-13];
//! let mut a = ExactSum::default();
//! xs.iter().for_each(|&x| a.add(x));
//! let mut b = ExactSum::default();
//! xs.iter().rev().for_each(|&x| b.add(x));
//! assert_eq!(a, b); // order never matters
//! assert!((a.value() - 2.850_000_001_000_7).abs() < 1e-15);
//! ```

use serde::{Deserialize, Serialize};

const FRACTION_BITS: i32 = 80;

/// A fixed-point sum with 80 fractional bits in an `i128`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct ExactSum(i128);

impl ExactSum {
    /// The grid spacing, `2^-80`.
    pub const RESOLUTION: f64 = 1.0 / (1u128 << FRACTION_BITS) as f64;

    #[inline]
    fn quantize(x: f64) -> i128 {
        assert!(
            x.is_finite() && x.abs() < (1u64 << 46) as f64,
            "value {x} outside the exact-sum range"
        );
        (x * (1u128 << FRACTION_BITS) as f64).round() as i128
    }

    /// Adds one value (rounded once to the grid).
    #[inline]
    pub fn add(&mut self, x: f64) {
        self.0 = self
            .0
            .checked_add(Self::quantize(x))
            .expect("exact sum overflow");
    }

    /// Adds another sum exactly.
    #[inline]
    pub fn merge(&mut self, other: &ExactSum) {
        self.0 = self.0.checked_add(other.0).expect("exact sum overflow");
    }

    /// The difference `self - other`, exactly (for leave-one-out estimates).
    #[must_use]
    pub fn minus(&self, other: &ExactSum) -> ExactSum {
        ExactSum(self.0 - other.0)
    }

    /// The sum as the nearest `f64`.
    #[must_use]
    pub fn value(&self) -> f64 {
        self.0 as f64 * Self::RESOLUTION
    }

    /// True when nothing (or only zeros) was added.
    #[must_use]
    pub fn is_zero(&self) -> bool {
        self.0 == 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn any_grouping_gives_the_same_bits(xs in proptest::collection::vec(-1e6f64..1e6, 1..60), split in 0usize..60) {
            let split = split.min(xs.len());
            let mut whole = ExactSum::default();
            xs.iter().for_each(|&x| whole.add(x));
            let mut left = ExactSum::default();
            xs[..split].iter().rev().for_each(|&x| left.add(x));
            let mut right = ExactSum::default();
            xs[split..].iter().for_each(|&x| right.add(x));
            right.merge(&left);
            prop_assert_eq!(whole, right);
            let plain: f64 = xs.iter().sum();
            prop_assert!((whole.value() - plain).abs() <= 1e-9 * (1.0 + plain.abs()));
        }
    }

    #[test]
    fn tiny_values_keep_their_digits() {
        let mut s = ExactSum::default();
        s.add(1.234_567_890_123e-14);
        assert!((s.value() / 1.234_567_890_123e-14 - 1.0).abs() < 1e-9);
        assert_eq!(s.minus(&s), ExactSum::default());
    }
}

//! A restitution law from a table of points `(g_i, r_i)`: the event-driven engines'
//! way to run a measured `r(g)`, e.g. the two-body curve of a soft contact
//! ([`crate::engine::soft::two_body::tabulate`]).
//!
//! Between points, `1 - r` is interpolated as a power law (linearly in
//! `ln g, ln(1 - r)`), which is exact for `1 - r = (g/delta)^chi` and keeps the
//! interpolation monotone wherever the points are. Below the first point a power law
//! continues: with the exponent given as the table's `tail` (a soft contact's `chi`,
//! exact as `g -> 0`), else the first segment's, so `r -> 1` as `g -> 0` if `1 - r`
//! grows there; above the last point `r` stays at its last value.
//!
//! ```
//! use granular_core::restitution::{Restitution, Tabulated};
//! // 1 - r = (g / 0.01)^2 at two points: the law is that power law everywhere below 0.01
//! let t = Tabulated::new(&[0.001, 0.005], &[1.0 - 0.01, 1.0 - 0.25]).unwrap();
//! assert!((t.coefficient(0.002) - (1.0 - 0.04)).abs() < 1e-12);
//! assert!((t.coefficient(0.0001) - (1.0 - 1e-4)).abs() < 1e-12);
//! assert_eq!(t.coefficient(1.0), 0.75);
//! ```

use super::Restitution;
use serde::{Deserialize, Serialize};

/// Most points a table holds (the law is `Copy`, so its storage is fixed).
pub const TABLE_CAPACITY: usize = 64;

/// Why points do not make a table.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TabulatedError {
    /// Too few or too many points, or lists of different lengths.
    #[error(
        "a table needs 2 to {TABLE_CAPACITY} points (g and r of equal length), got {g} g and {r} r"
    )]
    Size {
        /// Number of speeds.
        g: usize,
        /// Number of coefficients.
        r: usize,
    },
    /// A speed that is not positive, finite and above the previous one.
    #[error("table point {index}: g = {value} must be positive, finite and above the previous g")]
    Speed {
        /// Index of the point.
        index: usize,
        /// The speed.
        value: f64,
    },
    /// A tail exponent that is not positive and finite.
    #[error("table tail = {0} is out of range: tail > 0, finite")]
    Tail(f64),
    /// A coefficient outside `[0, 1)`.
    #[error("table point {index}: r = {value} is out of range: 0 <= r < 1")]
    Coefficient {
        /// Index of the point.
        index: usize,
        /// The coefficient.
        value: f64,
    },
}

/// The tabulated law (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(into = "TablePoints", try_from = "TablePoints")]
pub struct Tabulated {
    len: usize,
    ln_g: [f64; TABLE_CAPACITY],
    ln_q: [f64; TABLE_CAPACITY],
    r_last: f64,
    /// Exponent of `1 - r` below the first point (`NaN`: the first segment's).
    tail: f64,
}

/// The serialized form: the points as given.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct TablePoints {
    g: Vec<f64>,
    r: Vec<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    tail: Option<f64>,
}

impl From<Tabulated> for TablePoints {
    fn from(t: Tabulated) -> Self {
        let (g, r) = t.points();
        TablePoints {
            g,
            r,
            tail: t.tail(),
        }
    }
}

impl TryFrom<TablePoints> for Tabulated {
    type Error = TabulatedError;
    fn try_from(p: TablePoints) -> Result<Self, TabulatedError> {
        let t = Tabulated::new(&p.g, &p.r)?;
        match p.tail {
            Some(e) => t.with_tail(e),
            None => Ok(t),
        }
    }
}

impl Tabulated {
    /// A table from speeds `g` (strictly increasing, positive) and coefficients `r`
    /// (`0 <= r < 1`).
    pub fn new(g: &[f64], r: &[f64]) -> Result<Self, TabulatedError> {
        let n = g.len();
        if n != r.len() || !(2..=TABLE_CAPACITY).contains(&n) {
            return Err(TabulatedError::Size { g: n, r: r.len() });
        }
        let mut t = Tabulated {
            len: n,
            ln_g: [0.0; TABLE_CAPACITY],
            ln_q: [0.0; TABLE_CAPACITY],
            r_last: r[n - 1],
            tail: f64::NAN,
        };
        for i in 0..n {
            let ok = g[i].is_finite() && g[i] > 0.0 && (i == 0 || g[i] > g[i - 1]);
            if !ok {
                return Err(TabulatedError::Speed {
                    index: i,
                    value: g[i],
                });
            }
            if !(r[i] >= 0.0 && r[i] < 1.0) {
                return Err(TabulatedError::Coefficient {
                    index: i,
                    value: r[i],
                });
            }
            t.ln_g[i] = g[i].ln();
            t.ln_q[i] = (1.0 - r[i]).ln();
        }
        Ok(t)
    }

    /// The same table with `1 - r ∝ g^exponent` below its first point.
    pub fn with_tail(mut self, exponent: f64) -> Result<Self, TabulatedError> {
        if !(exponent.is_finite() && exponent > 0.0) {
            return Err(TabulatedError::Tail(exponent));
        }
        self.tail = exponent;
        Ok(self)
    }

    /// The exponent below the first point, if one was given.
    #[must_use]
    pub fn tail(&self) -> Option<f64> {
        self.tail.is_finite().then_some(self.tail)
    }

    /// The points, as given (up to rounding through logarithms).
    #[must_use]
    pub fn points(&self) -> (Vec<f64>, Vec<f64>) {
        let n = self.len;
        (
            self.ln_g[..n].iter().map(|l| l.exp()).collect(),
            self.ln_q[..n].iter().map(|l| 1.0 - l.exp()).collect(),
        )
    }

    /// Number of points.
    #[must_use]
    pub fn len(&self) -> usize {
        self.len
    }

    /// Always false: a table has at least two points.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }
}

impl Restitution for Tabulated {
    #[inline]
    fn coefficient(&self, g: f64) -> f64 {
        let n = self.len;
        let x = g.ln();
        if x >= self.ln_g[n - 1] {
            return self.r_last;
        }
        // the segment [k, k+1] holding x (k = 0 also below the first point)
        let k = self.ln_g[1..n - 1].partition_point(|&l| l <= x);
        let segment = (self.ln_q[k + 1] - self.ln_q[k]) / (self.ln_g[k + 1] - self.ln_g[k]);
        let slope = if x < self.ln_g[0] && self.tail.is_finite() {
            self.tail
        } else {
            segment
        };
        let q = (self.ln_q[k] + slope * (x - self.ln_g[k])).exp();
        (1.0 - q).clamp(0.0, 1.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolates_power_laws_exactly_and_is_monotone() {
        let g = [1e-4, 1e-3, 1e-2, 0.1, 1.0];
        let q = |g: f64| (0.5 * (g / 0.02).powf(1.0)).min(0.9);
        let r: Vec<f64> = g.iter().map(|&g| 1.0 - q(g)).collect();
        let t = Tabulated::new(&g, &r).unwrap();
        for &x in &[1e-6, 2e-4, 5e-4, 3e-3] {
            assert!((t.coefficient(x) - (1.0 - q(x))).abs() < 1e-12, "{x}");
        }
        let mut prev = 1.0;
        for i in 0..200 {
            let x = 1e-7 * 10f64.powf(i as f64 / 25.0);
            let c = t.coefficient(x);
            assert!(c <= prev + 1e-15 && (0.0..=1.0).contains(&c));
            prev = c;
        }
        assert_eq!(t.coefficient(5.0), r[4]);
        // the points come back
        let (g2, r2) = t.points();
        for i in 0..5 {
            assert!((g2[i] - g[i]).abs() < 1e-15 * g[i]);
            assert!((r2[i] - r[i]).abs() < 1e-14);
        }
    }

    #[test]
    fn a_tail_exponent_continues_below_the_first_point() {
        let t = Tabulated::new(&[0.01, 0.1], &[0.99, 0.5])
            .unwrap()
            .with_tail(2.0)
            .unwrap();
        assert!((t.coefficient(0.001) - (1.0 - 0.01 * 0.01)).abs() < 1e-15);
        assert_eq!(t.tail(), Some(2.0));
        // the serialized form keeps it
        let back = Tabulated::try_from(TablePoints::from(t)).unwrap();
        assert_eq!(back.tail(), Some(2.0));
        assert!(
            Tabulated::new(&[0.01, 0.1], &[0.99, 0.5])
                .unwrap()
                .with_tail(-1.0)
                .is_err()
        );
    }

    #[test]
    fn bad_points_are_named() {
        assert!(matches!(
            Tabulated::new(&[1.0], &[0.5]),
            Err(TabulatedError::Size { .. })
        ));
        assert_eq!(
            Tabulated::new(&[1.0, 0.5], &[0.5, 0.5]),
            Err(TabulatedError::Speed {
                index: 1,
                value: 0.5
            })
        );
        assert_eq!(
            Tabulated::new(&[0.5, 1.0], &[0.5, 1.0]),
            Err(TabulatedError::Coefficient {
                index: 1,
                value: 1.0
            })
        );
    }
}

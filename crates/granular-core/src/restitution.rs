//! Coefficients of restitution as functions of the approach speed `g`.
//!
//! A law is anything that implements [`Restitution`]; engines are generic over it, so a
//! new law costs nothing at run time. [`Law`] is the closed set a configuration file can
//! name, and dispatches to the concrete laws; [`LawKind`] is its name alone (the
//! `law` key of a configuration, the `--law` flag), the one list of law names.
//!
//! ```
//! use granular_core::restitution::{Restitution, Step, Smooth};
//! let step = Step { r0: 0.1, delta: 0.004 };
//! assert_eq!(step.coefficient(0.005), 0.1);
//! assert_eq!(step.coefficient(0.004), 1.0); // g <= delta is elastic (paper eq. 2)
//! let smooth = Smooth { r0: 0.1, delta: 0.004, chi: 1.0 };
//! assert!((smooth.coefficient(0.002) - 0.55).abs() < 1e-15);
//! ```

use serde::{Deserialize, Serialize};

mod tabulated;
pub use tabulated::{TABLE_CAPACITY, Tabulated, TabulatedError};

/// A coefficient of restitution `r(g)` for approach speed `g > 0`, with `0 <= r <= 1`.
pub trait Restitution: Copy + Send + Sync + std::fmt::Debug + 'static {
    /// The coefficient of restitution for a collision with approach speed `g`.
    fn coefficient(&self, g: f64) -> f64;

    /// The largest approach speed `w` such that every collision with `0 < g <= w` is
    /// elastic (`r = 1`): `delta` for the step law, `+inf` for a law that is elastic
    /// everywhere, `0` when no interval is elastic. The ghost engine
    /// ([`crate::engine::ghost`]) groups particles whose velocities span at most `w`
    /// into trains.
    fn elastic_up_to(&self) -> f64 {
        0.0
    }

    /// Whether collisions become elastic as the approach speed goes to zero (`r -> 1`
    /// as `g -> 0`, read at the smallest positive `g`): true for the step law with
    /// `delta > 0`, the smooth law and the tabulated soft-contact laws, false for a
    /// constant `r < 1`. A law that is elastic at rest cannot collapse (infinitely many
    /// collisions in a finite time); its clusters can still be compressed below the
    /// floating-point resolution of positions, and the engines' collapse guard allows
    /// them far more collisions at one floating-point time (see
    /// [`crate::engine::CollapseGuard`]).
    fn elastic_at_rest(&self) -> bool {
        self.coefficient(f64::MIN_POSITIVE) == 1.0
    }
}

/// The paper's eq. 2: `r = r0` if `g > delta`, `r = 1` (elastic) if `g <= delta`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Step {
    /// Restitution above the velocity scale.
    pub r0: f64,
    /// Velocity scale below which collisions are elastic.
    pub delta: f64,
}

impl Restitution for Step {
    #[inline(always)]
    fn coefficient(&self, g: f64) -> f64 {
        if g > self.delta { self.r0 } else { 1.0 }
    }

    fn elastic_up_to(&self) -> f64 {
        if self.r0 == 1.0 {
            f64::INFINITY
        } else {
            self.delta
        }
    }
}

/// A constant coefficient of restitution (Haff's-law tests). For `r < 1` a long run ends
/// in inelastic collapse, which the engines detect and report.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Constant {
    /// The coefficient of restitution.
    pub r: f64,
}

impl Restitution for Constant {
    #[inline(always)]
    fn coefficient(&self, _g: f64) -> f64 {
        self.r
    }

    fn elastic_up_to(&self) -> f64 {
        if self.r == 1.0 { f64::INFINITY } else { 0.0 }
    }
}

/// A smooth law with `r -> 1` as `g -> 0`:
/// `r(g) = 1 - (1 - r0) * min(1, (g/delta)^chi)`, `chi >= 1`, `delta > 0`.
///
/// At `g = delta` it reaches `r0` and stays there; near `g = 0` it behaves like
/// `1 - (1 - r0)(g/delta)^chi`, the form the paper's discussion quotes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Smooth {
    /// Restitution for `g >= delta`.
    pub r0: f64,
    /// Velocity scale.
    pub delta: f64,
    /// Exponent of the approach to elasticity.
    pub chi: f64,
}

impl Restitution for Smooth {
    #[inline(always)]
    fn coefficient(&self, g: f64) -> f64 {
        let s = g / self.delta;
        if s >= 1.0 {
            self.r0
        } else {
            1.0 - (1.0 - self.r0) * s.powf(self.chi)
        }
    }

    fn elastic_up_to(&self) -> f64 {
        if self.r0 == 1.0 { f64::INFINITY } else { 0.0 }
    }
}

/// The laws a configuration can name. `Sticky` is ballistic aggregation (`r0 = 0`,
/// `delta = 0`); it has no coefficient of its own because it needs its own engine.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "law", rename_all = "snake_case", deny_unknown_fields)]
#[allow(clippy::large_enum_variant)] // Copy on purpose: a case's law travels by value
pub enum Law {
    /// See [`Step`].
    Step {
        /// Restitution above `delta`.
        r0: f64,
        /// Velocity scale.
        delta: f64,
    },
    /// See [`Constant`].
    Constant {
        /// The coefficient.
        r: f64,
    },
    /// See [`Smooth`].
    Smooth {
        /// Restitution for `g >= delta`.
        r0: f64,
        /// Velocity scale.
        delta: f64,
        /// Exponent, `>= 1`.
        chi: f64,
    },
    /// Ballistic aggregation: particles that meet merge.
    Sticky,
    /// See [`Tabulated`]: `r(g)` interpolated between points.
    Tabulated(Tabulated),
    /// Soft contacts, run by the time-stepped [`crate::engine::soft::SoftEngine`]; no
    /// coefficient of its own (its `r(v)` follows from the contact force).
    Soft(crate::engine::soft::SoftLaw),
}

/// A law's name without its parameters: what a configuration's `law = "..."` and the
/// `--law` flag say ([`Law::kind`] of a law). Parameters come separately, so a name
/// alone is no [`Law`].
///
/// ```
/// use granular_core::restitution::{Law, LawKind};
/// assert_eq!("smooth".parse::<LawKind>(), Ok(LawKind::Smooth));
/// assert_eq!(Law::Sticky.kind().name(), "sticky");
/// assert_eq!(LawKind::names(), "step, constant, smooth, sticky, soft or tabulated");
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LawKind {
    /// [`Law::Step`], the paper's law.
    #[default]
    Step,
    /// [`Law::Constant`].
    Constant,
    /// [`Law::Smooth`].
    Smooth,
    /// [`Law::Sticky`].
    Sticky,
    /// [`Law::Soft`].
    Soft,
    /// [`Law::Tabulated`].
    Tabulated,
}

impl LawKind {
    /// Every law, in the order messages list them.
    pub const ALL: &'static [LawKind] = &[
        LawKind::Step,
        LawKind::Constant,
        LawKind::Smooth,
        LawKind::Sticky,
        LawKind::Soft,
        LawKind::Tabulated,
    ];

    /// The name in configurations and on the command line.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            LawKind::Step => "step",
            LawKind::Constant => "constant",
            LawKind::Smooth => "smooth",
            LawKind::Sticky => "sticky",
            LawKind::Soft => "soft",
            LawKind::Tabulated => "tabulated",
        }
    }

    /// The names in words: `step, constant, smooth, sticky, soft or tabulated`.
    #[must_use]
    pub fn names() -> String {
        let names: Vec<&str> = Self::ALL.iter().map(|k| k.name()).collect();
        match names.split_last() {
            Some((last, rest)) if !rest.is_empty() => format!("{} or {last}", rest.join(", ")),
            _ => names.join(""),
        }
    }
}

impl std::fmt::Display for LawKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for LawKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Self::ALL
            .iter()
            .copied()
            .find(|k| k.name() == s)
            .ok_or_else(|| format!("unknown law '{s}' (expected {})", Self::names()))
    }
}

/// Why a set of law parameters is not acceptable.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{key} = {value} is out of range: {allowed}")]
pub struct LawError {
    /// The parameter's name.
    pub key: &'static str,
    /// The rejected value.
    pub value: f64,
    /// The allowed range, in words.
    pub allowed: &'static str,
}

/// Something to do with a concrete restitution law; see [`Law::visit`].
pub trait LawVisitor {
    /// What the visit returns.
    type Output;
    /// Called with the concrete law.
    fn visit<R: Restitution>(self, law: R) -> Self::Output;
}

impl Law {
    /// Calls `visitor` with the concrete law, so engines are monomorphized for it.
    /// Returns `None` for [`Law::Sticky`] and [`Law::Soft`], which have no coefficient.
    pub fn visit<V: LawVisitor>(&self, visitor: V) -> Option<V::Output> {
        match *self {
            Law::Step { r0, delta } => Some(visitor.visit(Step { r0, delta })),
            Law::Constant { r } => Some(visitor.visit(Constant { r })),
            Law::Smooth { r0, delta, chi } => Some(visitor.visit(Smooth { r0, delta, chi })),
            Law::Tabulated(t) => Some(visitor.visit(t)),
            Law::Sticky | Law::Soft(_) => None,
        }
    }

    /// The law's name.
    #[must_use]
    pub fn kind(&self) -> LawKind {
        match self {
            Law::Step { .. } => LawKind::Step,
            Law::Constant { .. } => LawKind::Constant,
            Law::Smooth { .. } => LawKind::Smooth,
            Law::Sticky => LawKind::Sticky,
            Law::Tabulated(_) => LawKind::Tabulated,
            Law::Soft(_) => LawKind::Soft,
        }
    }

    /// Checks every parameter and names the first one out of range.
    pub fn validate(&self) -> Result<(), LawError> {
        let check = |key, value: f64, ok: bool, allowed| {
            if ok {
                Ok(())
            } else {
                Err(LawError {
                    key,
                    value,
                    allowed,
                })
            }
        };
        match *self {
            Law::Step { r0, delta } => {
                check("r0", r0, (0.0..=1.0).contains(&r0), "0 <= r0 <= 1")?;
                check(
                    "delta",
                    delta,
                    delta.is_finite() && delta >= 0.0,
                    "delta >= 0, finite",
                )
            }
            Law::Constant { r } => check("r", r, (0.0..=1.0).contains(&r), "0 <= r <= 1"),
            Law::Smooth { r0, delta, chi } => {
                check("r0", r0, (0.0..=1.0).contains(&r0), "0 <= r0 <= 1")?;
                check(
                    "delta",
                    delta,
                    delta.is_finite() && delta > 0.0,
                    "delta > 0, finite",
                )?;
                check(
                    "chi",
                    chi,
                    chi.is_finite() && chi >= 1.0,
                    "chi >= 1, finite",
                )
            }
            Law::Sticky | Law::Tabulated(_) => Ok(()),
            Law::Soft(s) => s.validate().map_err(|e| LawError {
                key: e.key,
                value: e.value,
                allowed: e.allowed,
            }),
        }
    }

    /// The velocity scale `delta` of the law, if it has one (0 for the sticky gas).
    #[must_use]
    pub fn delta(&self) -> Option<f64> {
        match *self {
            Law::Step { delta, .. } | Law::Smooth { delta, .. } => Some(delta),
            Law::Sticky => Some(0.0),
            Law::Soft(s) => s.delta(),
            Law::Constant { .. } | Law::Tabulated(_) => None,
        }
    }

    /// A short human-readable label, e.g. `step r0=0.1 delta=0.004`.
    #[must_use]
    pub fn label(&self) -> String {
        match *self {
            Law::Step { r0, delta } => format!("step r0={r0} delta={delta}"),
            Law::Constant { r } => format!("constant r={r}"),
            Law::Smooth { r0, delta, chi } => format!("smooth r0={r0} delta={delta} chi={chi}"),
            Law::Sticky => "sticky".to_string(),
            Law::Tabulated(t) => format!("tabulated ({} points)", t.len()),
            Law::Soft(s) => s.label(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn step_is_elastic_at_and_below_delta() {
        let s = Step {
            r0: 0.1,
            delta: 0.004,
        };
        assert_eq!(s.coefficient(0.004), 1.0);
        assert_eq!(s.coefficient(0.003_999), 1.0);
        assert_eq!(s.coefficient(0.004_000_1), 0.1);
    }

    #[test]
    fn smooth_goes_to_one_and_reaches_r0() {
        let s = Smooth {
            r0: 0.2,
            delta: 0.01,
            chi: 2.0,
        };
        assert!((s.coefficient(1e-6) - 1.0).abs() < 1e-7);
        assert_eq!(s.coefficient(0.01), 0.2);
        assert_eq!(s.coefficient(5.0), 0.2);
        let mid = s.coefficient(0.005);
        assert!((mid - (1.0 - 0.8 * 0.25)).abs() < 1e-15);
    }

    #[test]
    fn validation_names_the_parameter() {
        let e = Law::Step {
            r0: 1.5,
            delta: 0.1,
        }
        .validate()
        .unwrap_err();
        assert_eq!(e.key, "r0");
        let e = Law::Step {
            r0: 0.5,
            delta: -0.1,
        }
        .validate()
        .unwrap_err();
        assert_eq!(e.key, "delta");
        let e = Law::Smooth {
            r0: 0.5,
            delta: 0.1,
            chi: 0.5,
        }
        .validate()
        .unwrap_err();
        assert_eq!(e.key, "chi");
        assert!(
            Law::Step {
                r0: f64::NAN,
                delta: 0.1
            }
            .validate()
            .is_err()
        );
        assert!(Law::Sticky.validate().is_ok());
    }
}

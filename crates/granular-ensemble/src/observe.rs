//! `[observe]`: when to observe, how transitions are sampled, and the coarse-graining
//! variants measured side by side (SPEC §3, §8; `granular_observe::rates`).
//!
//! ```toml
//! [observe]
//! times = { kind = "powers_of_two", t_max = 4096, per_octave = 8 }
//! dt = 1.0
//! rates = { sampling = "intervals", max_intervals = 16 }
//!
//! [observe.variants]
//! separator = [2]
//! dt = [0.5, 2.0, 4.0]
//! successor = ["centre_of_mass"]
//! point_rates = true
//! ```

use crate::config::ConfigError;
use granular_observe::clusters::{Separator, SuccessorRule};
use granular_observe::rates::{RateError, RatePlan, RateSpec, Variant};
use granular_observe::schedule::{Schedule, Times};
use serde::{Deserialize, Serialize};

/// The most intervals per row by default: 16 (at 8 times per octave the rows are wider
/// than that from t of about 180 on). Each interval is a stop of the engine and a
/// snapshot, which the ghost engine (the hybrid engine's late times) pays for with a
/// sort of every train: 16 keep a study's cost within about a fifth more than the
/// point-in-time rates' (docs/performance.md, "Transitions over every interval").
pub const DEFAULT_MAX_INTERVALS: u32 = 16;

/// `[observe]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObserveConfig {
    /// Base observation times.
    pub times: Times,
    /// Transition interval.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dt: Option<f64>,
    /// Number of boxes (default `N`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub boxes: Option<u64>,
    /// Logarithmic bins per octave of cluster size.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bins_per_octave: Option<u32>,
    /// How the nominal transitions are sampled.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rates: Option<RatesConfig>,
    /// Coarse-graining variants (absent: none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub variants: Option<VariantsConfig>,
}

/// Which intervals the transitions are counted over.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SamplingName {
    /// Every interval `dt` from a base time to the next.
    Intervals,
    /// Only `(t, t + dt)` at each base time.
    Points,
}

/// `observe.rates`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RatesConfig {
    /// `intervals` (default) or `points`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sampling: Option<SamplingName>,
    /// With `intervals`: at most this many per row (0: all; default
    /// [`DEFAULT_MAX_INTERVALS`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_intervals: Option<u32>,
}

/// A successor rule as a configuration names it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SuccessorName {
    /// The cluster holding most of the particles (the nominal rule).
    MostParticles,
    /// The cluster holding the centre of mass.
    CentreOfMass,
}

impl SuccessorName {
    fn rule(self) -> SuccessorRule {
        match self {
            SuccessorName::MostParticles => SuccessorRule::MostParticles,
            SuccessorName::CentreOfMass => SuccessorRule::CentreOfMass,
        }
    }
}

/// `[observe.variants]`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VariantsConfig {
    /// Other separators: numbers of empty boxes (>= 2; 1 is the nominal one).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub separator: Vec<u32>,
    /// Other transition intervals (> 0, not the nominal `dt`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub dt: Vec<f64>,
    /// Other successor rules.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub successor: Vec<SuccessorName>,
    /// Also the rates at the observation times only.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub point_rates: bool,
}

fn err<T>(msg: impl Into<String>) -> Result<T, ConfigError> {
    Err(ConfigError(msg.into()))
}

impl ObserveConfig {
    /// Checks the rates and variants of a configuration whose schedule is `schedule`
    /// and fills their defaults.
    pub fn resolve_rates(&mut self, schedule: &Schedule) -> Result<(), ConfigError> {
        let r = self.rates.get_or_insert(RatesConfig {
            sampling: None,
            max_intervals: None,
        });
        let sampling = *r.sampling.get_or_insert(SamplingName::Intervals);
        if sampling == SamplingName::Intervals {
            let max = *r.max_intervals.get_or_insert(DEFAULT_MAX_INTERVALS);
            if max > 1_000_000 {
                return err(format!(
                    "observe.rates.max_intervals = {max} is out of range: 0 (all) <= max_intervals <= 1000000"
                ));
            }
        } else if let Some(m) = r.max_intervals {
            return err(format!(
                "observe.rates.max_intervals = {m}: only for sampling = \"intervals\""
            ));
        }
        if let Some(v) = &self.variants {
            v.check(schedule.dt())?;
            let max = r.max_intervals.unwrap_or(0);
            if v.point_rates && (sampling == SamplingName::Points || max == 1) {
                return err(
                    "observe.variants.point_rates: the nominal rates are point-in-time already \
                     (observe.rates sampling = \"points\" or max_intervals = 1), so the variant \
                     would be the nominal",
                );
            }
        }
        self.rate_plan(schedule).map(|_| ())
    }

    /// The nominal rate set of a resolved configuration.
    #[must_use]
    pub fn nominal(&self) -> RateSpec {
        let dt = self.dt.unwrap_or(1.0);
        let r = self.rates.as_ref();
        match r
            .and_then(|r| r.sampling)
            .unwrap_or(SamplingName::Intervals)
        {
            SamplingName::Intervals => {
                let max = r
                    .and_then(|r| r.max_intervals)
                    .unwrap_or(DEFAULT_MAX_INTERVALS);
                RateSpec::nominal(dt, (max > 0).then_some(max))
            }
            SamplingName::Points => RateSpec {
                sampling: granular_observe::rates::Sampling::Points,
                ..RateSpec::nominal(dt, None)
            },
        }
    }

    /// The variants of a resolved configuration, in table order: separators, then
    /// intervals, successor rules and the point rates.
    #[must_use]
    pub fn variant_list(&self) -> Vec<Variant> {
        let Some(v) = &self.variants else {
            return Vec::new();
        };
        let mut out: Vec<Variant> = v
            .separator
            .iter()
            .filter_map(|&e| Separator::new(e).map(Variant::Separator))
            .collect();
        out.extend(v.dt.iter().map(|&dt| Variant::Dt(dt)));
        out.extend(v.successor.iter().map(|s| Variant::Successor(s.rule())));
        if v.point_rates {
            out.push(Variant::PointRates);
        }
        out
    }

    /// The stops and intervals of a resolved configuration on `schedule`.
    pub fn rate_plan(&self, schedule: &Schedule) -> Result<RatePlan, ConfigError> {
        RatePlan::new(schedule, self.nominal(), &self.variant_list()).map_err(|e| match e {
            RateError::BadDt(dt) => ConfigError(format!(
                "observe.variants.dt lists {dt}: intervals must be > 0 and finite"
            )),
            RateError::TooMany(n) => ConfigError(format!(
                "observe: the transition intervals need {n} stops per realization; at most \
                 10000000 are allowed (lower observe.rates.max_intervals or the variants' dt)"
            )),
        })
    }
}

impl VariantsConfig {
    /// Checks the variants against the nominal interval `dt`.
    fn check(&self, dt: f64) -> Result<(), ConfigError> {
        if dt == 0.0 && (!self.dt.is_empty() || !self.successor.is_empty() || self.point_rates) {
            return err(
                "observe.variants: dt, successor and point_rates need transitions (observe.dt > 0)",
            );
        }
        for (i, &e) in self.separator.iter().enumerate() {
            if !(2..=1000).contains(&e) {
                return err(format!(
                    "observe.variants.separator lists {e}: 2 <= empty boxes <= 1000 (1 is the nominal separator)"
                ));
            }
            if self.separator[..i].contains(&e) {
                return err(format!("observe.variants.separator lists {e} twice"));
            }
        }
        for (i, &d) in self.dt.iter().enumerate() {
            if !(d.is_finite() && d > 0.0) || d == dt {
                return err(format!(
                    "observe.variants.dt lists {d}: intervals must be > 0, finite and not observe.dt ({dt})"
                ));
            }
            if self.dt[..i].contains(&d) {
                return err(format!("observe.variants.dt lists {d} twice"));
            }
        }
        for (i, s) in self.successor.iter().enumerate() {
            if *s == SuccessorName::MostParticles || self.successor[..i].contains(s) {
                return err(
                    "observe.variants.successor: list \"centre_of_mass\" once (most_particles is the nominal rule)",
                );
            }
        }
        Ok(())
    }
}

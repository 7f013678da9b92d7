//! The study configuration: a versioned TOML file.
//!
//! ```toml
//! version = 1
//! name = "quick"
//!
//! [system]
//! n = 20000            # particles, >= 2; or a list: one set of cases per size
//! density = 1.0        # N / L, > 0
//! zero_momentum = true # subtract the mean initial velocity
//!
//! [dynamics]
//! law = "step"         # step | constant | smooth | sticky | soft | tabulated
//! r0 = 0.1             # step, smooth: restitution above delta, 0..=1; or a list
//! delta = [0.004, 0.008] # step, smooth, soft, tabulated: one case per value, >= 0 (> 0 but for step)
//! # r = 0.9           # constant: one case per value, 0..=1
//! # chi = 2.0         # smooth (>= 1), soft, tabulated (> 0): exponent(s), one case per value
//! # points = [[0.001, 0.99], [0.1, 0.5]]  # tabulated: (g, r) points instead of chi and delta
//! # sticky_control = true  # one more case, "sticky": the sticky gas on the same states
//! # smooth_control = { r0 = 0.1, chi = 2.0 }  # step: the smooth law at every delta too
//! engine = "hybrid"    # hybrid (default) | fast | ghost | heap | reference (not for sticky); soft (only, and the default) for law soft
//!
//! # [dynamics.soft]    # soft (and tabulated from chi, delta): the contact model, all optional
//! # a = 1.5              # elastic exponent (Hertz)
//! # contact_time = 0.01  # elastic contact duration at unit approach speed (sets k)
//! # diameter = 0.05      # largest overlap allowed
//! # steps_per_contact = 40
//! # elastic_restitution = 0.9  # a contact with r at least this counts as elastic
//! # b = 0.5, k = 1e5, gamma = 3.0  # an explicit force instead of chi and delta
//!
//! [ensemble]
//! realizations = 24    # per case, >= 1
//! seed = 20260101      # master seed
//! blocks = 16          # jackknife blocks, 1..=1024
//!
//! [observe]
//! times = { kind = "powers_of_two", t_max = 4096 }  # or { kind = "list", times = [...] }
//!                                                  # or { kind = "log", start, stop, per_decade }
//! dt = 1.0             # transition interval (0: no transitions)
//! boxes = 20000        # default N (each case's N with several sizes; then not allowed)
//! bins_per_octave = 4  # logarithmic size bins
//! rates = { sampling = "intervals", max_intervals = 16 }  # every interval dt between
//!                      # base times, at most 16 per row (0: all); or "points": (t, t + dt)
//!
//! [observe.variants]   # optional: coarse-graining choices measured beside the nominal
//! separator = [2]      # clusters separated by two empty boxes (own cluster tables too)
//! dt = [0.5, 2.0, 4.0] # other transition intervals
//! successor = ["centre_of_mass"]  # the successor holding the cluster's centre of mass
//! point_rates = true   # the rates at the observation times only
//!
//! [correlations]       # optional: correlation functions, structure factors and the
//!                      # distributions behind the Porod law (docs/correlations.md)
//! boxes = 20000        # grid of the fields, default observe.boxes; or a list of grids,
//!                      # [20000, 10000, 5000]: the first is the nominal one, the others'
//!                      # tables go to tables/<case>/correlations_B<boxes>/
//! lags = 32            # lags and modes kept one by one before logarithmic bins
//! bins_per_octave = 8  # logarithmic bins of lags, modes and distances
//! ```
//!
//! Unknown keys are errors; every value is checked and an error names the key and its
//! allowed range. [`Config::resolve`] fills every default, and the resolved file, written
//! into each run directory, runs again as input. Several sizes, several `r0` and the
//! smooth control, and the case names they make, are [`crate::sweep`]'s.

use granular_core::engine::EngineKind;
use granular_core::restitution::{Law, LawKind};
use granular_observe::schedule::{Schedule, ScheduleError};
use serde::{Deserialize, Serialize};

/// The configuration format version this program reads.
pub const CONFIG_VERSION: u32 = 1;

/// A configuration as written (defaults may be missing).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Config {
    /// Format version, must be 1.
    pub version: u32,
    /// Study name (used for the default output directory).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// Free text.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    /// The gas.
    pub system: SystemConfig,
    /// Collision rules.
    pub dynamics: DynamicsConfig,
    /// Realizations and seeds.
    pub ensemble: EnsembleConfig,
    /// What to measure, when.
    pub observe: ObserveConfig,
    /// Correlation observables (absent: not measured).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub correlations: Option<CorrelationsConfig>,
}

/// `[correlations]`: the grid and binning of the correlation observables.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CorrelationsConfig {
    /// Boxes of the fields (default `observe.boxes`): one grid, or several (the first
    /// the nominal one).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub boxes: Option<BoxCounts>,
    /// Lags and modes kept one by one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lags: Option<u64>,
    /// Logarithmic bins per octave.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bins_per_octave: Option<u32>,
}

/// `correlations.boxes`: one number of boxes, or a list of them.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(
    untagged,
    expecting = "a number of boxes or a list of numbers of boxes"
)]
pub enum BoxCounts {
    /// One grid.
    One(u64),
    /// Several grids, the nominal one first.
    Many(Vec<u64>),
}

impl BoxCounts {
    /// The grids, the nominal one first.
    #[must_use]
    pub fn values(&self) -> Vec<u64> {
        match self {
            BoxCounts::One(b) => vec![*b],
            BoxCounts::Many(v) => v.clone(),
        }
    }
}

impl CorrelationsConfig {
    /// Fills the defaults and checks the ranges (`boxes` defaults to `cluster_boxes`;
    /// `None`, several sizes: each case's `N`, and `boxes` given is refused).
    fn resolve(&mut self, cluster_boxes: Option<u64>, sizes: &Sizes) -> Result<(), ConfigError> {
        match cluster_boxes {
            Some(b) => {
                let grids = self.boxes.get_or_insert(BoxCounts::One(b)).values();
                if grids.is_empty() {
                    return err(
                        "correlations.boxes = [] lists no grid: give a number of boxes or a non-empty list",
                    );
                }
                for (i, &boxes) in grids.iter().enumerate() {
                    check_correlation_boxes(boxes)?;
                    if grids[..i].contains(&boxes) {
                        return err(format!(
                            "correlations.boxes lists {boxes} twice: every grid once"
                        ));
                    }
                }
            }
            None if self.boxes.is_some() => {
                return err(
                    "correlations.boxes cannot be given with several system.n: each case's grid is its N; remove it",
                );
            }
            None => {
                for n in sizes.values() {
                    check_correlation_boxes(n)?;
                }
            }
        }
        let lags = *self.lags.get_or_insert(32);
        if !(1..=65_536).contains(&lags) {
            return err(format!(
                "correlations.lags = {lags} is out of range: 1 <= lags <= 65536"
            ));
        }
        let bins = *self.bins_per_octave.get_or_insert(8);
        if !(1..=64).contains(&bins) {
            return err(format!(
                "correlations.bins_per_octave = {bins} is out of range: 1 <= bins_per_octave <= 64"
            ));
        }
        Ok(())
    }

    /// The observer's nominal grid (of a resolved configuration) for a case of
    /// `particles` particles (the boxes when the configuration leaves them to each case).
    #[must_use]
    pub fn spec(&self, particles: u64) -> granular_observe::correlations::CorrelationSpec {
        self.specs(particles).swap_remove(0)
    }

    /// Every grid of a resolved configuration for a case of `particles` particles, the
    /// nominal one first.
    #[must_use]
    pub fn specs(&self, particles: u64) -> Vec<granular_observe::correlations::CorrelationSpec> {
        let grids = self
            .boxes
            .as_ref()
            .map_or_else(|| vec![particles], BoxCounts::values);
        let grids = if grids.is_empty() {
            vec![particles]
        } else {
            grids
        };
        (grids.into_iter())
            .map(|boxes| granular_observe::correlations::CorrelationSpec {
                boxes: boxes as usize,
                lags: self.lags.unwrap_or(32) as usize,
                bins_per_octave: self.bins_per_octave.unwrap_or(8),
            })
            .collect()
    }
}

fn check_correlation_boxes(boxes: u64) -> Result<(), ConfigError> {
    if (2..=MAX_CORRELATION_BOXES).contains(&boxes) {
        Ok(())
    } else {
        err(format!(
            "correlations.boxes = {boxes} is out of range: 2 <= boxes <= {MAX_CORRELATION_BOXES}"
        ))
    }
}

/// The finest correlation grid: 2^24 boxes (a few hundred MB of FFT buffers per
/// thread at most).
pub const MAX_CORRELATION_BOXES: u64 = 1 << 24;

/// `[system]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SystemConfig {
    /// Number of particles, or several (one set of cases per size).
    pub n: Sizes,
    /// Number density.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub density: Option<f64>,
    /// Subtract the mean initial velocity.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub zero_momentum: Option<bool>,
}

/// One number or a list of numbers.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum OneOrMany {
    /// A single value.
    One(f64),
    /// A list.
    Many(Vec<f64>),
}

impl OneOrMany {
    fn values(&self) -> Vec<f64> {
        match self {
            OneOrMany::One(v) => vec![*v],
            OneOrMany::Many(v) => v.clone(),
        }
    }
}

/// `[dynamics]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DynamicsConfig {
    /// Which law.
    pub law: LawKind,
    /// `step`, `smooth`: restitution above `delta`; several: one case each.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub r0: Option<OneOrMany>,
    /// `step`, `smooth`: velocity scale(s); one case each.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub delta: Option<OneOrMany>,
    /// `constant`: coefficient(s); one case each.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub r: Option<OneOrMany>,
    /// `smooth`, `soft`, `tabulated`: exponent(s); one case each.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub chi: Option<OneOrMany>,
    /// `tabulated`: the points `[g, r]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub points: Option<Vec<[f64; 2]>>,
    /// Engine for the inelastic laws.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub engine: Option<EngineKind>,
    /// `soft`, `tabulated`: the contact model.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub soft: Option<crate::soft::SoftConfig>,
    /// The sticky gas as a control: one more case, `sticky`, on the same initial states
    /// and times, through the same estimators (the corrections to scaling the inelastic
    /// gas shares with it, SPEC §8).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub sticky_control: bool,
    /// `step`: the smooth law at every `delta` too, one more family ([`SmoothControl`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub smooth_control: Option<SmoothControl>,
}

/// `[ensemble]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EnsembleConfig {
    /// Realizations per case.
    pub realizations: u64,
    /// Master seed.
    pub seed: u64,
    /// Jackknife blocks.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub blocks: Option<u64>,
}

pub use crate::observe::{ObserveConfig, RatesConfig, VariantsConfig};
pub use crate::sweep::{Sizes, SmoothControl};

/// A configuration that cannot be used: always names the key (or the file position).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct ConfigError(pub String);

fn err<T>(msg: impl Into<String>) -> Result<T, ConfigError> {
    Err(ConfigError(msg.into()))
}

impl SystemConfig {
    /// Checks `n` and the density and fills the defaults.
    fn resolve(&mut self) -> Result<(), ConfigError> {
        self.n.check()?;
        let density = *self.density.get_or_insert(1.0);
        if !(density.is_finite() && density > 0.0) {
            return err(format!(
                "system.density = {density} is out of range: density > 0, finite"
            ));
        }
        self.zero_momentum.get_or_insert(true);
        Ok(())
    }
}

impl DynamicsConfig {
    /// Checks that the law has the keys it needs and none it does not use, and fills
    /// the engine.
    fn resolve(&mut self) -> Result<(), ConfigError> {
        let d = self;
        let law = d.law.name();
        let unused = |key: &str, present: bool| {
            if present {
                err(format!(
                    "dynamics.{key} is not used by law \"{law}\"; remove it"
                ))
            } else {
                Ok(())
            }
        };
        match d.law {
            LawKind::Step | LawKind::Smooth => {
                unused("r", d.r.is_some())?;
                if d.law == LawKind::Step {
                    unused("chi", d.chi.is_some())?;
                }
                if d.r0.is_none() {
                    return err(format!("dynamics.r0 is required by law \"{law}\""));
                }
                if d.delta.is_none() {
                    return err(format!("dynamics.delta is required by law \"{law}\""));
                }
                if d.law == LawKind::Smooth && d.chi.is_none() {
                    return err("dynamics.chi is required by law \"smooth\"");
                }
                if let Some(s) = &d.smooth_control {
                    if d.law != LawKind::Step {
                        return err(format!(
                            "dynamics.smooth_control is used only by law \"step\", not \"{law}\"; remove it"
                        ));
                    }
                    s.check()?;
                }
            }
            LawKind::Constant => {
                unused("r0", d.r0.is_some())?;
                unused("delta", d.delta.is_some())?;
                unused("chi", d.chi.is_some())?;
                if d.r.is_none() {
                    return err("dynamics.r is required by law \"constant\"");
                }
                unused("smooth_control", d.smooth_control.is_some())?;
            }
            LawKind::Sticky => {
                for (k, p) in [
                    ("r0", d.r0.is_some()),
                    ("delta", d.delta.is_some()),
                    ("r", d.r.is_some()),
                    ("chi", d.chi.is_some()),
                    ("engine", d.engine.is_some()),
                    ("smooth_control", d.smooth_control.is_some()),
                ] {
                    unused(k, p)?;
                }
                if d.sticky_control {
                    return err(
                        "dynamics.sticky_control: a study of law \"sticky\" is its own control",
                    );
                }
            }
            LawKind::Soft | LawKind::Tabulated => {
                unused("smooth_control", d.smooth_control.is_some())?;
                crate::soft::resolve(d)?;
            }
        }
        if !matches!(d.law, LawKind::Soft | LawKind::Tabulated) {
            unused("points", d.points.is_some())?;
            unused("soft", d.soft.is_some())?;
        }
        if d.law != LawKind::Sticky {
            let engine = *d.engine.get_or_insert(EngineKind::Hybrid);
            if engine == EngineKind::Soft && d.law != LawKind::Soft {
                return err(format!(
                    "dynamics.engine = \"soft\" cannot run law \"{law}\": the soft engine runs \
                     contact forces, law = \"soft\" (or use engine hybrid, fast, ghost, heap or \
                     reference)"
                ));
            }
        }
        Ok(())
    }
}

impl EnsembleConfig {
    /// Checks the realizations and blocks and fills the defaults.
    fn resolve(&mut self) -> Result<(), ConfigError> {
        if !(1..=1_000_000_000).contains(&self.realizations) {
            return err(format!(
                "ensemble.realizations = {} is out of range: 1 <= realizations <= 1000000000",
                self.realizations
            ));
        }
        let blocks = *self.blocks.get_or_insert(16);
        if !(1..=1024).contains(&blocks) {
            return err(format!(
                "ensemble.blocks = {blocks} is out of range: 1 <= blocks <= 1024"
            ));
        }
        Ok(())
    }
}

impl ObserveConfig {
    /// Checks the schedule, boxes and bins and fills the defaults (`boxes`: the
    /// number of particles `n`; with several sizes each case's `n`, not filled in, and
    /// `boxes` given is refused); returns the boxes (`None`: each case's `n`).
    fn resolve(&mut self, n: &Sizes) -> Result<Option<u64>, ConfigError> {
        let dt = *self.dt.get_or_insert(1.0);
        if n.several() && self.boxes.is_some() {
            return err(
                "observe.boxes cannot be given with several system.n: each case's boxes are its N; remove it",
            );
        }
        if !n.several() {
            let boxes = *self.boxes.get_or_insert(n.first());
            if !(1..=1_000_000_000).contains(&boxes) {
                return err(format!(
                    "observe.boxes = {boxes} is out of range: 1 <= boxes <= 1000000000"
                ));
            }
        }
        let bins = *self.bins_per_octave.get_or_insert(4);
        if !(1..=64).contains(&bins) {
            return err(format!(
                "observe.bins_per_octave = {bins} is out of range: 1 <= bins_per_octave <= 64"
            ));
        }
        let schedule = Schedule::new(&self.times, dt).map_err(schedule_error)?;
        self.resolve_rates(&schedule)?;
        Ok(self.boxes)
    }
}

/// One case of a study: a named restitution law.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Case {
    /// Directory name under `tables/` and file name under `state/`.
    pub name: String,
    /// The law.
    pub law: Law,
    /// The soft contact the law was made from, for `law = "soft"` and for
    /// `law = "tabulated"` from a soft contact given by `chi` and `delta`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub contact: Option<ContactScale>,
    /// Its number of particles (`system.n`, or one of its sizes).
    #[serde(default)]
    pub particles: u64,
}

/// The `chi` and `delta` of a soft contact as the configuration gives them: a soft
/// law's own `chi()` and `delta()` are derived from its force constants (a few ulps
/// off), and a tabulated law's points do not say which contact they came from.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ContactScale {
    /// `1 - r ≈ (v/delta)^chi` at small `v`.
    pub chi: f64,
    /// The velocity scale.
    pub delta: f64,
}

impl Config {
    /// Parses TOML text; `origin` names the file in error messages.
    pub fn from_toml(text: &str, origin: &str) -> Result<Self, ConfigError> {
        toml::from_str(text).map_err(|e| {
            // 1-based line of the error's first byte (bytes, not chars: a span need not
            // fall on a char boundary)
            let line = e.span().map(|s| {
                let upto = &text.as_bytes()[..s.start.min(text.len())];
                upto.iter().filter(|&&b| b == b'\n').count() + 1
            });
            let msg = e.message().replace('\n', " ");
            match line {
                Some(l) => ConfigError(format!("{origin}: line {l}: {msg}")),
                None => ConfigError(format!("{origin}: {msg}")),
            }
        })
    }

    /// The TOML text of this configuration.
    #[must_use]
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("a configuration always serializes")
    }

    /// Checks every value and fills every default.
    pub fn resolve(&self) -> Result<Config, ConfigError> {
        if self.version != CONFIG_VERSION {
            return err(format!(
                "version = {} is not supported: this program reads version {CONFIG_VERSION}",
                self.version
            ));
        }
        let mut c = self.clone();
        if let Some(name) = &c.name {
            let ok = !name.is_empty()
                && name.len() <= 64
                && name
                    .chars()
                    .all(|ch| ch.is_ascii_alphanumeric() || "-_.".contains(ch));
            if !ok {
                return err(format!(
                    "name = {name:?} is not allowed: 1 to 64 characters from [A-Za-z0-9._-]"
                ));
            }
        }
        c.system.resolve()?;
        c.dynamics.resolve()?;
        c.ensemble.resolve()?;
        let boxes = c.observe.resolve(&c.system.n)?;
        if let Some(k) = c.correlations.as_mut() {
            k.resolve(boxes, &c.system.n)?;
        }
        c.cases()?;
        Ok(c)
    }

    /// The cases of a (resolved) configuration, one per listed `delta` or `r` (and
    /// `r0`, and `chi`), at every size ([`crate::sweep`]).
    pub fn cases(&self) -> Result<Vec<Case>, ConfigError> {
        let d = &self.dynamics;
        let list = |key: &str, v: &Option<OneOrMany>| -> Result<Vec<f64>, ConfigError> {
            let values = v.as_ref().map(OneOrMany::values).unwrap_or_default();
            if values.is_empty() {
                return err(format!("dynamics.{key} is empty: list at least one value"));
            }
            for (i, a) in values.iter().enumerate() {
                if values[..i].contains(a) {
                    return err(format!("dynamics.{key} lists {a} twice"));
                }
            }
            Ok(values)
        };
        let fmt = |v: f64| format!("{v}");
        let case = |name: String, law: Law| Case {
            name,
            law,
            contact: None,
            particles: 0,
        };
        let mut cases = Vec::new();
        match d.law {
            LawKind::Step | LawKind::Smooth => {
                let r0s = list("r0", &d.r0)?;
                let several = r0s.len() > 1;
                for &r0 in &r0s {
                    let at = crate::sweep::r0_part(several, r0);
                    if d.law == LawKind::Step {
                        for delta in list("delta", &d.delta)? {
                            let name = format!("{at}delta_{}", fmt(delta));
                            cases.push(case(name, Law::Step { r0, delta }));
                        }
                        continue;
                    }
                    for chi in list("chi", &d.chi)? {
                        for delta in list("delta", &d.delta)? {
                            let name = format!("smooth_{at}delta_{}_chi_{}", fmt(delta), fmt(chi));
                            cases.push(case(name, Law::Smooth { r0, delta, chi }));
                        }
                    }
                }
            }
            LawKind::Soft | LawKind::Tabulated => {
                cases = crate::soft::cases(d, &list)?;
            }
            LawKind::Constant => {
                for r in list("r", &d.r)? {
                    cases.push(case(format!("constant_r_{}", fmt(r)), Law::Constant { r }));
                }
            }
            LawKind::Sticky => cases.push(case("sticky".into(), Law::Sticky)),
        }
        for c in &cases {
            c.law
                .validate()
                .map_err(|e| ConfigError(format!("{}{e}", crate::soft::key_prefix(e.key))))?;
        }
        if let Some(s) = d.smooth_control {
            for delta in list("delta", &d.delta)? {
                let law = Law::Smooth {
                    r0: s.r0,
                    delta,
                    chi: s.chi,
                };
                law.validate().map_err(|e| {
                    ConfigError(format!("dynamics.smooth_control at delta = {delta}: {e}"))
                })?;
                let name = format!(
                    "smooth_r0_{}_delta_{}_chi_{}",
                    fmt(s.r0),
                    fmt(delta),
                    fmt(s.chi)
                );
                cases.push(case(name, law));
            }
        }
        if d.sticky_control {
            cases.push(case("sticky".into(), Law::Sticky));
        }
        Ok(crate::sweep::over_sizes(cases, &self.system.n))
    }

    /// The observation schedule of a resolved configuration.
    pub fn schedule(&self) -> Result<Schedule, ConfigError> {
        Schedule::new(&self.observe.times, self.observe.dt.unwrap_or(1.0)).map_err(schedule_error)
    }

    /// The stops and transition intervals of a resolved configuration.
    pub fn rate_plan(&self) -> Result<granular_observe::rates::RatePlan, ConfigError> {
        self.observe.rate_plan(&self.schedule()?)
    }
}

fn schedule_error(e: ScheduleError) -> ConfigError {
    // the allowed range of each key, said for that key
    match e {
        ScheduleError::BadTime { key, value } if key.starts_with("observe.times.t_max") => {
            ConfigError(format!(
                "observe.times.t_max = {value} is out of range: t_max >= t_min (default 1), finite"
            ))
        }
        ScheduleError::BadTime {
            key: "observe.times.times",
            value,
        } => ConfigError(format!(
            "observe.times.times lists {value}: times must be finite and >= 0"
        )),
        ScheduleError::BadTime { key, value } => ConfigError(format!(
            "{key} = {value} is out of range: {} > 0, finite",
            key.rsplit('.').next().unwrap_or(key)
        )),
        e => ConfigError(e.to_string()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOOD: &str = r#"
version = 1
name = "t"
[system]
n = 100
[dynamics]
law = "step"
r0 = 0.1
delta = [0.004, 0.008]
[ensemble]
realizations = 3
seed = 1
[observe]
times = { kind = "powers_of_two", t_max = 64 }
"#;

    #[test]
    fn resolves_defaults_and_round_trips() {
        let c = Config::from_toml(GOOD, "good.toml")
            .unwrap()
            .resolve()
            .unwrap();
        assert_eq!(c.observe.boxes, Some(100));
        assert_eq!(c.ensemble.blocks, Some(16));
        assert_eq!(c.dynamics.engine, Some(EngineKind::Hybrid));
        let again = Config::from_toml(&c.to_toml(), "resolved")
            .unwrap()
            .resolve()
            .unwrap();
        assert_eq!(again, c);
        let names: Vec<String> = c.cases().unwrap().into_iter().map(|c| c.name).collect();
        assert_eq!(names, ["delta_0.004", "delta_0.008"]);
        assert_eq!(c.correlations, None);
        // a [correlations] section takes its grid from observe.boxes by default
        let with = Config::from_toml(&format!("{GOOD}[correlations]\n"), "good.toml")
            .unwrap()
            .resolve()
            .unwrap();
        let k = with.correlations.clone().unwrap();
        assert_eq!(
            (k.boxes, k.lags, k.bins_per_octave),
            (Some(BoxCounts::One(100)), Some(32), Some(8))
        );
        let again = Config::from_toml(&with.to_toml(), "resolved")
            .unwrap()
            .resolve()
            .unwrap();
        assert_eq!(again, with);
    }

    fn error_of(text: &str) -> String {
        match Config::from_toml(text, "bad.toml").and_then(|c| c.resolve()) {
            Ok(_) => panic!("accepted:\n{text}"),
            Err(e) => e.0,
        }
    }

    #[test]
    fn several_correlation_grids_round_trip_and_one_stays_a_number() {
        let with = |boxes: &str| {
            Config::from_toml(
                &format!("{GOOD}[correlations]\nboxes = {boxes}\n"),
                "g.toml",
            )
            .unwrap()
            .resolve()
            .unwrap()
        };
        let many = with("[100, 50, 25]");
        let k = many.correlations.clone().unwrap();
        let boxes: Vec<usize> = k.specs(400).iter().map(|s| s.boxes).collect();
        assert_eq!(boxes, [100, 50, 25]);
        assert_eq!(k.spec(400).boxes, 100);
        let again = Config::from_toml(&many.to_toml(), "resolved")
            .unwrap()
            .resolve()
            .unwrap();
        assert_eq!(again, many);
        // a single grid is written as a number, as before lists were allowed
        assert!(with("100").to_toml().contains("boxes = 100\n"));
    }

    #[test]
    fn errors_name_the_key() {
        assert!(error_of(&GOOD.replace("r0 = 0.1", "r0 = 1.5")).contains("dynamics.r0 = 1.5"));
        assert!(error_of(&GOOD.replace("n = 100", "n = 1")).contains("system.n = 1"));
        assert!(
            error_of(&GOOD.replace("seed = 1", "seed = 1\nfoo = 2"))
                .contains("unknown field `foo`")
        );
        assert!(error_of(&GOOD.replace("[0.004, 0.008]", "[0.004, 0.004]")).contains("twice"));
        assert!(
            error_of(&GOOD.replace("[0.004, 0.008]", "-0.1")).contains("dynamics.delta = -0.1")
        );
        assert!(error_of(&GOOD.replace("t_max = 64", "t_max = 0")).contains("t_max"));
        assert!(
            error_of(&GOOD.replace("law = \"step\"", "law = \"sticky\""))
                .contains("dynamics.r0 is not used")
        );
        let e = error_of(&GOOD.replace("n = 100", "n = \"many\""));
        assert!(e.starts_with("bad.toml: line "), "{e}");
        let corr = |body: &str| error_of(&format!("{GOOD}[correlations]\n{body}\n"));
        assert!(corr("boxes = 1").contains("correlations.boxes = 1 is out of range"));
        assert!(corr("boxes = [100, 1]").contains("correlations.boxes = 1 is out of range"));
        assert!(corr("boxes = [100, 50, 100]").contains("lists 100 twice"));
        assert!(corr("boxes = []").contains("lists no grid"));
        assert!(corr("boxes = \"many\"").contains("a number of boxes or a list"));
        assert!(corr("lags = 0").contains("correlations.lags = 0"));
        assert!(corr("bins_per_octave = 65").contains("correlations.bins_per_octave = 65"));
        assert!(corr("fields = 3").contains("unknown field `fields`"));
        assert!(!e.contains('\n'));
    }

    #[test]
    fn toml_error_line_numbers_were_one_too_small() {
        // the count of lines before the error was reported, not the error's line
        let e = error_of(&GOOD.replace("n = 100", "n = \"many\""));
        let line = GOOD
            .lines()
            .position(|l| l == "n = 100")
            .map(|i| i + 1)
            .unwrap_or(0);
        assert!(e.starts_with(&format!("bad.toml: line {line}: ")), "{e}");
        let e = error_of("version = 1\n\n\n[system]\nn = 1.5\n");
        assert!(e.starts_with("bad.toml: line 5: "), "{e}");
    }

    /// A sticky control adds one case, the sticky gas, after the others; its
    /// realizations start from the same states (the same seed and indices).
    #[test]
    fn a_sticky_control_is_one_more_case() {
        let text = GOOD.replace(
            "delta = [0.004, 0.008]",
            "delta = [0.004, 0.008]\nsticky_control = true",
        );
        let c = Config::from_toml(&text, "t").unwrap().resolve().unwrap();
        let cases = c.cases().unwrap();
        assert_eq!(cases.len(), 3);
        assert_eq!(
            (cases[2].name.as_str(), cases[2].law),
            ("sticky", Law::Sticky)
        );
        let plain = Config::from_toml(GOOD, "t").unwrap().resolve().unwrap();
        assert_eq!(plain.cases().unwrap().len(), 2);
    }
}

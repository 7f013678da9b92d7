//! The exponents of SPEC §4, estimated from typed series, one module per family of
//! scaling relations:
//!
//! | module | relations | ids |
//! | --- | --- | --- |
//! | [`sigma`] | `sigma = delta^2 f1(t delta^(2/x1))`, `sigma = f2(t / m^(x2/x1))` | `x1`, `x1_slope`, `x2_over_x1`, `x2`, `sigma_plateau`, `sigma_plateau_level[<case>]`, `sigma_plateau_slope`, `paper_x1`, `paper_x2_over_x1` |
//! | [`growth`] | `<u_c^2>`, `sigma_max`, `M_max`, `E` against `t` | `uc2_slope`, `sigma_max_slope`, `m_max_slope`, `m_max_slope_corrected`, `energy_slope`, `energy_slope_corrected`, `energy_amplitude`, `energy_amplitude_corrected`, `energy_kink`, `uc2_delta_ratio` |
//! | [`crossovers`] | `t_c`, `t1 ~ delta^(-2/x1)`, the rise of `W_f` | `t_c[<case>]`, `t1[<case>]`, `t1_delta_exponent`, `t_f[<case>]`, `rise_over_t1` |
//! | [`fragmentation`] | `W_f = m^eta f_w(t / m^(x2/x1))` | `eta`, `paper_eta` |
//! | [`sizes`] | `N(m,t)` at large and small `m` | `alpha`, `small_m_exponent`, `tau`, `beta`, `delta_size_exponent`, `n_delta_slope[m=<m>]`, `n_delta_slope_fall`, `large_m_amplitude`, `large_m_exponent`, `paper_large_m`, `paper_alpha`, `paper_beta` |
//! | [`correlations`] | `L(t)`, the Porod cusp and tail, the breakdown time `t_P ~ delta^p` | `corr_length_slope`, `cusp_exponent`, `tail_exponent`, `occupation_*`, `porod_breakdown*`, `check_porod_t1_exponent` |
//! | [`controls`] | the sticky control through the inelastic estimators, over the same windows; the free collapses' `S`; the expected largest sticky aggregate | `<id>[sticky]`, `sticky_offset[<id>]`, `free_collapse_s[<test>]`, `m_max_expected` |
//! | [`checks`] | the paper's consistency relations | `check_*` (with the measured exponents; `*_paper_form`, `*_paper_x1`, `*_paper_x2` with the paper's) |
//!
//! Each module declares its estimates (see [`id`]): one record each, with the name,
//! symbol, relation, kind, the paper's value and, for a test of the paper's own
//! collapse, its form.
//!
//! [`estimate_with`] takes a [`StudyData`] (never files) and runs the families in
//! order (each sees the estimates of those before it). Every estimate is an
//! [`Estimate`] with a typed [`Key`], a value or a reason why there is none, a
//! fit-based standard error, the fit ranges or collapse regions used ([`Part`]), a
//! status, and the paper's value for comparison only. What each estimate measured is
//! recorded as an explicit [`Selection`], which jackknife replicas replay
//! ([`crate::estimate::jackknife`](mod@crate::estimate::jackknife)).
//!
//! # Where each exponent is measured
//!
//! The regimes are located by the rules of [`crate::regime`]: `t_c(m)` (clusters of
//! size `m` compact: `sigma < <u_c^2>` for good), `t1(delta, m)` (`sigma < delta^2` for
//! good) and `m*(t, delta)` (the same line read at fixed `t`); and `m_x(t, delta)`, the
//! size below which `N(m,t)` exceeds twice the exact sticky-gas aggregate distribution
//! (the fragmentation products). The global `t_c` of a case is `t_c(m_ref)` at the
//! first reference size. Each family module lists its estimators and the data they use.
//!
//! Points enter a fit or a collapse only with at least `min_count` samples behind them
//! and a relative standard error of at most `max_rel_err` (the log-error of a mean
//! known to worse than 50% is not a standard error any more). Only the schedule's base
//! times enter: the loader drops the `t + dt` partners (the same realizations one time
//! unit later, used only for the transition rates).
//!
//! # When a number is not a result
//!
//! A component ([`Part`]) is `unreliable` when its power-law window spans less than
//! `min_decades` decades or fails the `chi2/dof` test, or its collapse minimum lies at
//! the edge of the search box, has `S > max_collapse_s`, rests on fewer than three
//! curves, or is not quadratic (no curvature error). An estimate is the weighted mean
//! of its `ok` components; with none it is the mean of the unreliable ones and is
//! itself `unreliable`; with no component at all it is `insufficient data`. Estimates
//! computed from others inherit their status.
//!
//! # Adding a family
//!
//! A new family of scaling relations is one more module: a `pub(crate) fn
//! estimate(a: &mut Pass)` that makes its estimates with `pass::Draft`,
//! `pass::Pass::power_fit` and `pass::Pass::collapse` (or pushes derived ones), the
//! declaration of each of its estimates (`impl EstimateId { pub const ...:
//! EstimateId = EstimateId::declare(&Declaration { .. }) }`: name, symbol, relation,
//! kind, the paper's value and form, see [`id`]) and their list `ESTIMATES`, its
//! `CLAIMS` (the paper's statements it tests, [`claims::Claim`]), and one entry in
//! [`FAMILIES`]. A new estimate in an existing family is one declaration, one line in
//! its `ESTIMATES` and the code that makes it. Replicas, the report and
//! `analysis.json` pick it up from the [`Selection`] and the estimates.

pub mod checks;
pub mod choices;
pub mod claims;
pub mod controls;
pub mod correlations;
pub mod crossovers;
pub mod fragmentation;
pub mod growth;
pub mod id;
pub mod jackknife;
pub(crate) mod pass;
pub mod plateau;
pub mod selection;
pub mod sigma;
pub mod sizes;
pub mod systematic;
pub mod types;

pub use claims::{Claim, Judge, Qualifier, Verdict};
pub use id::{Declaration, EstimateId, Key, PaperValue};
pub use selection::Selection;
pub use types::{Estimate, Estimates, Flaw, Kind, Part, Range, Region, Status};

use crate::data::StudyData;
use crate::regime::AnalysisConfig;

/// A family of scaling relations: how it estimates, and the paper's claims it tests.
#[derive(Debug, Clone, Copy)]
pub struct Family {
    /// Its name (the module's).
    pub name: &'static str,
    /// Makes its estimates (it may use those of the families before it).
    pub(crate) estimate: fn(&mut pass::Pass<'_>),
    /// The estimates it declares (`impl EstimateId` in its module), in report order.
    pub estimates: &'static [EstimateId],
    /// The paper's claims it tests, in the paper's order.
    pub claims: &'static [Claim],
    /// Its own verdict rules and qualifiers ([`claims::judge`]).
    pub judges: &'static [Judge],
    /// Its estimates compared across the families of a study (several `r0`, several
    /// `N`, the smooth law beside the step law: `crate::output::across`); a per-case one
    /// is compared at each `delta`.
    pub compared: &'static [EstimateId],
}

/// The families in the order they run (one line per family module).
pub const FAMILIES: [Family; 8] = [
    Family {
        name: "sigma",
        estimate: sigma::estimate,
        estimates: &sigma::ESTIMATES,
        claims: &sigma::CLAIMS,
        judges: &sigma::JUDGES,
        compared: &[EstimateId::X1, EstimateId::X2_OVER_X1, EstimateId::X2],
    },
    Family {
        name: "growth",
        estimate: growth::estimate,
        estimates: &growth::ESTIMATES,
        claims: &growth::CLAIMS,
        judges: &[],
        compared: &[
            EstimateId::M_MAX_SLOPE,
            EstimateId::M_MAX_SLOPE_CORRECTED,
            EstimateId::ENERGY_SLOPE,
            EstimateId::ENERGY_AMPLITUDE,
            EstimateId::ENERGY_AMPLITUDE_CORRECTED,
        ],
    },
    Family {
        name: "crossovers",
        estimate: crossovers::estimate,
        estimates: &crossovers::ESTIMATES,
        claims: &crossovers::CLAIMS,
        judges: &[],
        compared: &[EstimateId::T1, EstimateId::T1_DELTA_EXPONENT],
    },
    Family {
        name: "fragmentation",
        estimate: fragmentation::estimate,
        estimates: &fragmentation::ESTIMATES,
        claims: &fragmentation::CLAIMS,
        judges: &[],
        compared: &[EstimateId::ETA],
    },
    Family {
        name: "sizes",
        estimate: sizes::estimate,
        estimates: &sizes::ESTIMATES,
        claims: &sizes::CLAIMS,
        judges: &sizes::JUDGES,
        compared: &[
            EstimateId::TAU,
            EstimateId::ALPHA,
            EstimateId::LARGE_M_AMPLITUDE,
            EstimateId::LARGE_M_EXPONENT,
        ],
    },
    Family {
        name: "correlations",
        estimate: correlations::estimate,
        estimates: &correlations::ESTIMATES,
        claims: &correlations::CLAIMS,
        judges: &[],
        compared: &[],
    },
    Family {
        name: "controls",
        estimate: controls::estimate,
        estimates: &controls::ESTIMATES,
        claims: &controls::CLAIMS,
        judges: &[],
        compared: &[],
    },
    Family {
        name: "checks",
        estimate: checks::estimate,
        estimates: &checks::ESTIMATES,
        claims: &checks::CLAIMS,
        judges: &[],
        compared: &[],
    },
];

/// Estimates everything with the default configuration.
#[must_use]
pub fn estimate_all(data: &StudyData) -> Estimates {
    estimate_with(data, &AnalysisConfig::default())
}

/// Estimates everything, choosing every fit range, collapse region and component on
/// `data` by the rules, and records the choices ([`Estimates::selection`]).
#[must_use]
pub fn estimate_with(data: &StudyData, cfg: &AnalysisConfig) -> Estimates {
    let mut a = pass::Pass::new(data, cfg);
    for family in FAMILIES {
        (family.estimate)(&mut a);
    }
    Estimates {
        items: a.items,
        config: cfg.clone(),
        selection: a.selection,
    }
}

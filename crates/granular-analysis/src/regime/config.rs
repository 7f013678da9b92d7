//! Knobs of the estimators ([`AnalysisConfig`]), all with documented defaults; the
//! report prints them.

use serde::Serialize;

use crate::fit::WindowRule;
pub use crate::fit::porod::CrossingRule;

/// Knobs of the estimators, all with documented defaults; the report prints them.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AnalysisConfig {
    /// Sizes at which the paper's Figs. 1, 3 and 5 are drawn (exact `m`; the
    /// logarithmic bin containing `m` is used when the exact size is too rare). The
    /// first is `m_ref`, whose coherence time is the global `t_c` and whose `sigma`
    /// defines `t1`.
    pub reference_sizes: Vec<f64>,
    /// Fewest samples (clusters or realizations) behind a mean for it to be used.
    pub min_count: f64,
    /// Largest relative standard error of a mean for it to be used.
    pub max_rel_err: f64,
    /// Fit-range rule.
    pub window: WindowRule,
    /// A power-law window shorter than this many decades makes its fit unreliable.
    pub min_decades: f64,
    /// Clusters are compact when `sigma / <u_c^2>` is below this.
    pub coherence_ratio: f64,
    /// The sigma collapses (x1, x2/x1) use `t <= sigma_collapse_span * t1(delta, m)`:
    /// the power law, the crossover and the start of the plateau. The bound is the same
    /// scaled time for every curve when the scaling holds; later, sigma of these sizes
    /// decays again, outside the scaling form.
    pub sigma_collapse_span: f64,
    /// Fewest distinct points in the overlap of a collapse.
    pub min_overlap: usize,
    /// Fewest points of one curve in a collapse.
    pub min_curve_points: usize,
    /// A collapse with a larger measure `S` at its minimum is unreliable.
    pub max_collapse_s: f64,
    /// At most this many sizes in a collapse over sizes.
    pub max_sizes: usize,
    /// Consecutive sizes in a collapse over sizes differ by at least this factor.
    pub size_ratio: f64,
    /// Smallest size in the collapses over sizes (sigma, W_f) and in the large-m
    /// collapse: the scaling forms are for clusters, `m >> 1`; pairs and triples are
    /// lattice-scale objects.
    pub min_collapse_size: f64,
    /// Smallest size in the small-m distribution fits (singletons, `m = 1`, are
    /// particles evaporated from clusters, not small clusters).
    pub small_m_min_size: f64,
    /// The small-m region is `m < m*(t) / small_m_margin` ("`m << m*`").
    pub small_m_margin: f64,
    /// The small-m region also ends where `N(m,t)` first falls below this multiple of
    /// the exact sticky-gas (aggregate) distribution: beyond it fragmentation
    /// products no longer dominate.
    pub excess_factor: f64,
    /// The large-m region is `m > large_m_margin * m*(t)`.
    pub large_m_margin: f64,
    /// Fewest fragmentation events (`W_f dt` times the clusters seen) behind a `W_f`.
    pub min_events: f64,
    /// The `delta` of the paper's fixed-`delta` figures (2b, 7a, 8, 9a); the nearest
    /// available case is drawn. Estimates use every case.
    pub reference_delta: f64,
    /// The `delta` of the paper's Fig. 6.
    pub fragmentation_delta: f64,
    /// The paper's fixed time (Figs. 7b, 9b); the latest earlier common time with a
    /// resolved small-m region is used when it was not observed.
    pub fixed_time: f64,
    /// A two-parameter collapse whose Hessian correlation exceeds this in magnitude is
    /// nearly degenerate (unreliable).
    pub max_correlation: f64,
    /// The velocity cusp is fitted over `1 box <= r <= velocity_cusp_span * L_v`
    /// (`L_v` the half-height length, where `C_v` has fallen by half): at `L_v / 2`
    /// `C_v` has fallen by a quarter. `C_v` bends beyond its linear cusp, so the fitted
    /// exponent depends on this span (the systematic variants measure by how much).
    pub velocity_cusp_span: f64,
    /// A window of sigma after `t1` is flat ("constant for a while") only when its
    /// slope error is at most this: a slope within two errors of zero is then below
    /// `2 x 0.25 = 0.5` in magnitude, a sixth of the early `t^-3` decay and a quarter
    /// of the post-`t1` fall (`~t^-2`), so neither passes for a plateau.
    pub plateau_max_slope_se: f64,
    /// The paper's "constant for a while", read as at least this many octaves.
    pub plateau_min_octaves: f64,
    /// The sizes at which the local delta exponent `d ln N(m; delta) / d ln delta` is
    /// measured at the fixed time, beside `beta`.
    pub delta_exponent_sizes: Vec<f64>,
    /// `t1` is where `sigma(m_ref, t)` falls below `t1_level * delta^2` for good (SPEC
    /// §8: the nominal 1, with 1/3 and 3 as variants), or, with [`T1Rule::Knee`], where
    /// the early power law meets the level after the crossover.
    pub t1_level: f64,
    /// Which definition of `t1`.
    pub t1_rule: T1Rule,
    /// Which definition of the rise time `t_f` of `W_f`.
    pub rise_rule: RiseRule,
    /// Where the Porod breakdown time `t_P` is placed between its two bracketing
    /// observation times (log-log interpolation; the bracket's ends are the variants
    /// that carry the interpolation into its systematic error).
    pub breakdown_crossing: CrossingRule,
}

/// The definitions of the crossover `t1(delta, m)` of `sigma` (SPEC §8).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum T1Rule {
    /// The first time after `t_c` from which `sigma < t1_level delta^2` for good (log-log
    /// interpolation): the nominal definition.
    Threshold,
    /// The knee: where the power law fitted to `sigma` between `t_c` and half the
    /// threshold crossing `t1` meets the level of `sigma` after it (the flattest stretch
    /// of `[t1, 16 t1]`, [`crate::regime::rules::knee`]).
    Knee,
}

/// The definitions of the rise time `t_f` of the fragmentation rate (SPEC §8).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum RiseRule {
    /// The onset: where `W_f` has its minimum before it rises (the vertex of a parabola
    /// in `ln W_f` vs `ln t` through the lowest point and its neighbours): the nominal
    /// definition, an onset to compare with the onset `t1`.
    Onset,
    /// The midpoint: where `W_f` crosses the geometric mean of that minimum and its later
    /// maximum upwards for good.
    Midpoint,
}

impl Default for AnalysisConfig {
    fn default() -> Self {
        AnalysisConfig {
            reference_sizes: vec![19.0, 76.0],
            min_count: 10.0,
            max_rel_err: 0.5,
            window: WindowRule::default(),
            min_decades: 1.0,
            coherence_ratio: 0.5,
            sigma_collapse_span: 8.0,
            min_overlap: 6,
            min_curve_points: 3,
            max_collapse_s: 5.0,
            max_sizes: 8,
            size_ratio: 1.4,
            min_collapse_size: 5.0,
            small_m_min_size: 2.0,
            small_m_margin: 2.0,
            excess_factor: 2.0,
            large_m_margin: 2.0,
            min_events: 5.0,
            reference_delta: 0.004,
            fragmentation_delta: 0.008,
            fixed_time: 16384.0,
            max_correlation: 0.98,
            velocity_cusp_span: 0.5,
            plateau_max_slope_se: 0.25,
            plateau_min_octaves: 1.0,
            delta_exponent_sizes: vec![2.0, 5.0, 10.0, 30.0, 100.0],
            t1_level: 1.0,
            t1_rule: T1Rule::Threshold,
            rise_rule: RiseRule::Onset,
            breakdown_crossing: CrossingRule::LogLog,
        }
    }
}

impl AnalysisConfig {
    /// The reference size `m_ref` (the first reference size, 19 by default).
    #[must_use]
    pub fn m_ref(&self) -> f64 {
        self.reference_sizes.first().copied().unwrap_or(19.0)
    }
}

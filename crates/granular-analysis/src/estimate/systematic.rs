//! Systematic errors: how far an estimate moves when a rule that chooses its data is
//! set to another reasonable value.
//!
//! Every estimate is made again on the full data under each [`VARIANTS`] entry, one
//! knob at a time (fit-range rule, transient threshold, collapse span, size limits,
//! the margins of the small-m and large-m regions, the definitions of the crossover
//! times `t1` and `t_f` and the reference size `m_ref`), and the systematic error is the
//! largest shift from the nominal value among the variants that give a value. The
//! shifts include some statistical noise (different points enter), so the systematic
//! error is, if anything, an overestimate. No variant is chosen by its result.

use std::collections::BTreeMap;

use serde::Serialize;

use super::id::Key;
use super::{Estimates, estimate_with};
use crate::data::StudyData;
use crate::regime::AnalysisConfig;

/// One alternative rule.
#[derive(Debug, Clone, Copy)]
pub struct Variant {
    /// What changes, for the report.
    pub name: &'static str,
    /// The change.
    pub apply: fn(&mut AnalysisConfig),
}

/// The alternative rules, each a factor of about 1.5-2 around the default.
pub const VARIANTS: [Variant; 24] = [
    Variant {
        name: "fit windows of at least 6 points (4)",
        apply: |c| c.window.min_points = 6,
    },
    Variant {
        name: "local slopes within 1.5 sigma (2)",
        apply: |c| c.window.k_sigma = 1.5,
    },
    Variant {
        name: "local slopes within 3 sigma (2)",
        apply: |c| c.window.k_sigma = 3.0,
    },
    Variant {
        name: "compact when sigma < <u_c^2>/4 (/2)",
        apply: |c| c.coherence_ratio = 0.25,
    },
    Variant {
        name: "compact when sigma < <u_c^2> (/2)",
        apply: |c| c.coherence_ratio = 1.0,
    },
    Variant {
        name: "sigma collapses up to 4 t1 (8)",
        apply: |c| c.sigma_collapse_span = 4.0,
    },
    Variant {
        name: "sigma collapses up to 16 t1 (8)",
        apply: |c| c.sigma_collapse_span = 16.0,
    },
    Variant {
        name: "collapses over sizes from m = 3 (5)",
        apply: |c| c.min_collapse_size = 3.0,
    },
    Variant {
        name: "collapses over sizes from m = 10 (5)",
        apply: |c| c.min_collapse_size = 10.0,
    },
    Variant {
        name: "sizes at least 1.2 apart (1.4)",
        apply: |c| c.size_ratio = 1.2,
    },
    Variant {
        name: "small-m region m < m*/1.5 (m*/2)",
        apply: |c| c.small_m_margin = 1.5,
    },
    Variant {
        name: "small-m region m < m*/3 (m*/2)",
        apply: |c| c.small_m_margin = 3.0,
    },
    Variant {
        name: "fragmentation excess 1.5x sticky (2x)",
        apply: |c| c.excess_factor = 1.5,
    },
    Variant {
        name: "fragmentation excess 3x sticky (2x)",
        apply: |c| c.excess_factor = 3.0,
    },
    Variant {
        name: "large-m region m > 1.5 m* (2 m*)",
        apply: |c| c.large_m_margin = 1.5,
    },
    Variant {
        name: "large-m region m > 3 m* (2 m*)",
        apply: |c| c.large_m_margin = 3.0,
    },
    Variant {
        name: "velocity cusp fitted to r = L_v/4 (L_v/2)",
        apply: |c| c.velocity_cusp_span = 0.25,
    },
    Variant {
        name: "velocity cusp fitted to r = L_v (L_v/2)",
        apply: |c| c.velocity_cusp_span = 1.0,
    },
    Variant {
        name: "t1 where sigma stays below delta^2/3 (delta^2)",
        apply: |c| c.t1_level = 1.0 / 3.0,
    },
    Variant {
        name: "t1 where sigma stays below 3 delta^2 (delta^2)",
        apply: |c| c.t1_level = 3.0,
    },
    Variant {
        name: "t1 at the knee of sigma (the threshold crossing)",
        apply: |c| c.t1_rule = crate::regime::T1Rule::Knee,
    },
    Variant {
        name: "reference size m_ref = 10 (19)",
        apply: |c| c.reference_sizes.iter_mut().take(1).for_each(|m| *m = 10.0),
    },
    Variant {
        name: "reference size m_ref = 38 (19)",
        apply: |c| c.reference_sizes.iter_mut().take(1).for_each(|m| *m = 38.0),
    },
    Variant {
        name: "t_f at the midpoint of the rise of W_f (its onset)",
        apply: |c| c.rise_rule = crate::regime::RiseRule::Midpoint,
    },
];

/// The systematic error of one estimate.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Systematic {
    /// The estimate.
    pub id: Key,
    /// The largest shift from the nominal value.
    pub shift: Option<f64>,
    /// The variant that made it.
    pub by: Option<String>,
    /// Variants that gave a value.
    pub variants: usize,
}

/// The systematic errors of the estimates `est` (made on `data` with `cfg`).
#[must_use]
pub fn systematics(data: &StudyData, cfg: &AnalysisConfig, est: &Estimates) -> Vec<Systematic> {
    let runs: Vec<(&str, Estimates)> = VARIANTS
        .iter()
        .map(|v| {
            let mut c = cfg.clone();
            (v.apply)(&mut c);
            (v.name, estimate_with(data, &c))
        })
        .collect();
    let values: Vec<(&str, BTreeMap<Key, f64>)> = runs
        .iter()
        .map(|(n, e)| {
            let m = e
                .items
                .iter()
                .filter_map(|x| Some((x.key.clone(), x.value?)))
                .collect();
            (*n, m)
        })
        .collect();
    est.items
        .iter()
        .map(|e| {
            let shifts: Vec<(f64, &str)> = values
                .iter()
                .filter_map(|(n, m)| Some(((m.get(&e.key)? - e.value?).abs(), *n)))
                .filter(|(d, _)| d.is_finite())
                .collect();
            let max = shifts.iter().copied().max_by(|a, b| a.0.total_cmp(&b.0));
            Systematic {
                id: e.key.clone(),
                shift: max.map(|m| m.0),
                // a zero shift names no variant: none moved the estimate
                by: max.filter(|m| m.0 > 0.0).map(|m| m.1.to_string()),
                variants: shifts.len(),
            }
        })
        .collect()
}

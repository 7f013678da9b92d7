//! Delete-one-block jackknife over whole estimates (the standard error itself is
//! `granular_observe::jackknife::standard_error`, the one used for every table entry).
//!
//! Replica `g` is the full set of tables recomputed with block `g` of realizations left
//! out. Every estimate is measured again on every replica *with the fit ranges,
//! families, regions and weights chosen on the full data*: the estimates' explicit
//! [`Selection`](crate::estimate::Selection) is replayed on the replica
//! ([`crate::estimate::Selection::replay`]), and
//!
//! `SE^2 = (G-1)/G Σ_g (θ_g - θ̄)^2`
//!
//! over the `G` replicas where the estimate exists. This includes the correlation
//! between times, sizes and cases (they come from the same realizations), which the
//! fit-based errors ignore. When fewer than two replicas give a value, the fit-based
//! error is kept and the method says so.

use granular_observe::jackknife;
use serde::Serialize;

use std::collections::BTreeMap;

use crate::data::StudyData;
use crate::estimate::{Estimates, Flaw, Key, Kind, Status, estimate_with};
use crate::regime::AnalysisConfig;

/// How the uncertainty of one estimate was obtained.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum UncertaintyMethod {
    /// Delete-one-block jackknife over replicas.
    Jackknife,
    /// Weighted least squares on the tables' stderr / collapse-measure curvature.
    FitBased,
    /// None available.
    None,
}

/// The uncertainty of one estimate.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Uncertainty {
    /// Estimate id.
    pub id: Key,
    /// Standard error.
    pub se: Option<f64>,
    /// How it was obtained.
    pub method: UncertaintyMethod,
    /// Replicas that gave a value (jackknife only).
    pub replicas_used: usize,
    /// Jackknife estimate of the bias, `(G-1)(θ̄ - θ)`.
    pub bias: Option<f64>,
}

/// The uncertainties of all estimates, in the order of [`Estimates::items`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Uncertainties {
    /// One per estimate.
    pub items: Vec<Uncertainty>,
    /// Number of replicas offered.
    pub replicas: usize,
}

impl Uncertainties {
    /// The uncertainty of the estimate with this id.
    #[must_use]
    pub fn get(&self, key: &Key) -> Option<&Uncertainty> {
        self.items.iter().find(|u| &u.id == key)
    }

    /// Fit-based uncertainties only (no replicas).
    #[must_use]
    pub fn fit_based(est: &Estimates) -> Self {
        Uncertainties {
            items: est
                .items
                .iter()
                .map(|e| Uncertainty {
                    id: e.key.clone(),
                    se: e.fit_se,
                    method: if e.fit_se.is_some() {
                        UncertaintyMethod::FitBased
                    } else {
                        UncertaintyMethod::None
                    },
                    replicas_used: 0,
                    bias: None,
                })
                .collect(),
            replicas: 0,
        }
    }
}

/// Estimates on the full data and jackknife uncertainties from the replicas, with the
/// default configuration. With no replicas the uncertainties are fit-based.
#[must_use]
pub fn jackknife(full: &StudyData, replicas: &[StudyData]) -> (Estimates, Uncertainties) {
    jackknife_with(full, replicas, &AnalysisConfig::default())
}

/// [`jackknife()`] with a configuration.
#[must_use]
pub fn jackknife_with(
    full: &StudyData,
    replicas: &[StudyData],
    cfg: &AnalysisConfig,
) -> (Estimates, Uncertainties) {
    let est = estimate_with(full, cfg);
    let reps: Vec<Replica> = replicas
        .iter()
        .map(|r| est.selection.replay(r, cfg))
        .collect();
    combine(est, &reps)
}

/// The values of the estimates on one replica.
pub type Replica = BTreeMap<Key, f64>;

/// Uncertainties of the full-data estimates `est` from the values on each replica
/// (`est.selection.replay(replica, cfg)`, so fit ranges and size sets are those of the
/// full data). With no replicas the uncertainties are fit-based.
#[must_use]
pub fn combine(est: Estimates, reps: &[Replica]) -> (Estimates, Uncertainties) {
    let (est, u) = combine_raw(est, reps);
    (judge_precision(est, &u), u)
}

/// An exponent whose uncertainty exceeds `max(25% of its value, 0.1)` is not
/// determined by the data: it becomes unreliable, and so does everything computed
/// from it.
fn judge_precision(mut est: Estimates, unc: &Uncertainties) -> Estimates {
    for e in &mut est.items {
        if e.kind != Kind::Exponent || e.status != Status::Ok {
            continue;
        }
        let (Some(v), Some(se)) = (e.value, unc.get(&e.key).and_then(|u| u.se)) else {
            continue;
        };
        let limit = (0.25 * v.abs()).max(0.1);
        if se > limit {
            e.unreliable(&[Flaw::NotDetermined], &format!(
                "uncertainty {se:.3} above max(25% of the value, 0.1) = {limit:.3}: not determined"
            ));
        }
    }
    // propagate to derived quantities, in order (inputs come first)
    for i in 0..est.items.len() {
        if est.items[i].inputs.is_empty() || est.items[i].status != Status::Ok {
            continue;
        }
        let weak: Vec<String> = est.items[i]
            .inputs
            .iter()
            .filter(|k| {
                est.get((*k).clone())
                    .is_some_and(|x| x.status != Status::Ok)
            })
            .map(ToString::to_string)
            .collect();
        if !weak.is_empty() {
            let why = format!("uses {} (unreliable)", weak.join(", "));
            let flaws: Vec<Flaw> = est.items[i]
                .inputs
                .iter()
                .filter_map(|k| est.get(k.clone()))
                .flat_map(|x| x.flaws.clone())
                .collect();
            est.items[i].unreliable(&flaws, &why);
        }
    }
    est
}

fn combine_raw(est: Estimates, reps: &[Replica]) -> (Estimates, Uncertainties) {
    if reps.is_empty() {
        let u = Uncertainties::fit_based(&est);
        return (est, u);
    }
    let g = reps.len();
    let items = est
        .items
        .iter()
        .map(|e| {
            let vals: Vec<f64> = reps
                .iter()
                .filter_map(|r| r.get(&e.key).copied())
                .filter(|v| v.is_finite())
                .collect();
            match (e.value, jackknife::standard_error(&vals)) {
                (Some(v), Some(se)) => {
                    let mean = vals.iter().sum::<f64>() / vals.len() as f64;
                    Uncertainty {
                        id: e.key.clone(),
                        se: Some(se),
                        method: UncertaintyMethod::Jackknife,
                        replicas_used: vals.len(),
                        bias: Some((vals.len() as f64 - 1.0) * (mean - v)),
                    }
                }
                _ => Uncertainty {
                    id: e.key.clone(),
                    se: e.fit_se,
                    method: if e.fit_se.is_some() {
                        UncertaintyMethod::FitBased
                    } else {
                        UncertaintyMethod::None
                    },
                    replicas_used: vals.len(),
                    bias: None,
                },
            }
        })
        .collect();
    (est, Uncertainties { items, replicas: g })
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::estimate::{Estimate, EstimateId, Kind, Status};

    fn est(id: EstimateId, value: f64, se: f64, inputs: &[EstimateId]) -> Estimate {
        Estimate {
            key: id.into(),
            symbol: id.name().into(),
            description: String::new(),
            kind: Kind::Exponent,
            value: Some(value),
            fit_se: Some(se),
            method: String::new(),
            parts: Vec::new(),
            status: Status::Ok,
            reason: None,
            flaws: Vec::new(),
            notes: Vec::new(),
            paper: None,
            relation: None,
            inputs: inputs.iter().map(|i| Key::from(*i)).collect(),
            reads: Vec::new(),
            bounds: Vec::new(),
        }
    }

    /// Regression (medium: eta = 0.37 ± 0.70 was printed as a result): an exponent
    /// known to worse than max(25%, 0.1) is not determined, nor is what uses it.
    #[test]
    fn imprecise_exponents_and_their_descendants_are_unreliable() {
        use EstimateId as I;
        let items = vec![
            est(I::ETA, 0.37, 0.70, &[]),
            est(I::X1, 2.9, 0.1, &[]),
            est(I::ALPHA, 1.0, 0.01, &[I::ETA]),
            est(I::BETA, 1.0, 0.01, &[I::X1]),
        ];
        let e = Estimates {
            items,
            config: AnalysisConfig::default(),
            selection: Default::default(),
        };
        let (e, _) = combine(e, &[]);
        let st = |id: EstimateId| e.get(id).unwrap().status;
        assert_eq!(st(I::ETA), Status::Unreliable);
        assert!(
            e.get(I::ETA)
                .unwrap()
                .reason
                .as_ref()
                .unwrap()
                .contains("not determined")
        );
        assert_eq!(st(I::X1), Status::Ok);
        assert_eq!(st(I::ALPHA), Status::Unreliable);
        assert_eq!(st(I::BETA), Status::Ok);
    }
}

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
//!
//! An estimate combined from parts (one per delta, say) carries the spread between them:
//! when the parts scatter about the combined value more than their errors allow, its
//! error is scaled by the Birge ratio `sqrt(chi2 / (n - 1))` of the parts (SPEC §8; the
//! jackknife alone measures the noise of the weighted mean, not whether the parts
//! agree).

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
    /// The Birge ratio `sqrt(chi2 / (n - 1))` of the estimate's parts about its value,
    /// when it has two or more and they scatter more than their errors allow (`se`
    /// includes it as a factor).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub birge: Option<f64>,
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
                    birge: None,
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
                    let birge = birge_ratio(e);
                    Uncertainty {
                        id: e.key.clone(),
                        se: Some(se * birge.unwrap_or(1.0)),
                        method: UncertaintyMethod::Jackknife,
                        replicas_used: vals.len(),
                        bias: Some((vals.len() as f64 - 1.0) * (mean - v)),
                        birge,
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
                    birge: None,
                },
            }
        })
        .collect();
    (est, Uncertainties { items, replicas: g })
}

/// The Birge ratio of an estimate's usable parts about its value, when there are two
/// or more with errors and `chi2 / (n - 1) > 1` (module docs).
fn birge_ratio(e: &crate::estimate::Estimate) -> Option<f64> {
    let v = e.value?;
    let parts: Vec<(f64, f64)> = e
        .parts
        .iter()
        .filter(|p| p.status == Status::Ok && p.value.is_finite())
        .filter(|p| p.se.is_finite() && p.se > 0.0)
        .map(|p| (p.value, p.se))
        .collect();
    if parts.len() < 2 {
        return None;
    }
    let chi2: f64 = parts.iter().map(|(x, s)| ((x - v) / s).powi(2)).sum();
    let r = chi2 / (parts.len() - 1) as f64;
    (r > 1.0).then(|| r.sqrt())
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

    /// Parts that scatter beyond their errors scale the jackknife error by the Birge
    /// ratio; parts that agree leave it alone.
    #[test]
    fn combined_estimates_carry_the_spread_between_their_parts() {
        use crate::estimate::Part;
        let mut e = est(EstimateId::TAU, 1.70, 0.01, &[]);
        e.parts = vec![
            Part::new(Some("delta_0.001"), None, 1.60, 0.01),
            Part::new(Some("delta_0.008"), None, 1.80, 0.01),
        ];
        let reps: Vec<Replica> = [1.69, 1.71, 1.70, 1.70]
            .iter()
            .map(|&v| BTreeMap::from([(e.key.clone(), v)]))
            .collect();
        let base = granular_observe::jackknife::standard_error(&[1.69, 1.71, 1.70, 1.70]).unwrap();
        let items = vec![e.clone()];
        let (_, u) = combine(
            Estimates {
                items,
                config: AnalysisConfig::default(),
                selection: Default::default(),
            },
            &reps,
        );
        let u = &u.items[0];
        // chi2 = 2 * (0.1/0.01)^2 = 200 over one degree of freedom
        let b = 200f64.sqrt();
        assert!((u.birge.unwrap() - b).abs() < 1e-9, "{:?}", u.birge);
        assert!((u.se.unwrap() - base * b).abs() < 1e-12);
        e.parts[1].value = 1.705;
        e.parts[0].value = 1.695;
        assert_eq!(birge_ratio(&e), None);
    }
}

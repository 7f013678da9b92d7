//! The report's section on the sticky control: every estimate of
//! [`crate::estimate::controls::CONTROLLED`] beside the same estimator on the sticky
//! case over the same windows, their difference (jackknifed together), and what the
//! exact sticky gas gives where that is cheap to compute (the expected largest of `n`
//! independent aggregates for `M_max`; the limit of `E t^(2/3)`).

use super::{AnalysisOutput, Row};
use crate::data::text::short;
use crate::estimate::controls::CONTROLLED;
use crate::estimate::{EstimateId, Key, claims};

/// The section's markdown, empty when the analysis has no sticky control.
#[must_use]
pub fn section(out: &AnalysisOutput) -> String {
    let sticky_of = |id: EstimateId| {
        out.rows
            .iter()
            .find(|r| r.id.id == id && r.id.case.is_some())
    };
    if CONTROLLED.iter().all(|id| sticky_of(*id).is_none()) {
        return String::new();
    }
    let mut s = String::new();
    s.push_str("## The sticky control\n\n");
    s.push_str("Each estimate below made again on the sticky case of the same study (the same N, realizations and times), over the fit windows and collapse regions chosen on the inelastic cases and with their weights; the difference is jackknifed as one estimate, so the correlation of the two counts. *Exact sticky gas*: the effective exponent of the expected largest of n = N rho t^(-2/3) independent aggregates of the exact distribution over the same times (crate::theory), and what the t^(-1/3)-corrected fit reads on that curve; the limit of E t^(2/3); — where there is nothing cheap to compute.\n\n");
    s.push_str("| estimate | inelastic | sticky (same windows) | inelastic - sticky | exact sticky gas | verdict |\n");
    s.push_str("| --- | --- | --- | --- | --- | --- |\n");
    let cell = |r: Option<&Row>| {
        r.map_or("—".to_string(), |r| {
            super::markdown::pm2(r.value, r.uncertainty, r.systematic)
        })
    };
    for id in CONTROLLED {
        let Some(inelastic) = out.row(id) else {
            continue;
        };
        let offset = out.row(Key::of_case(EstimateId::STICKY_OFFSET, id.name()));
        let exact = if id == EstimateId::M_MAX_SLOPE {
            out.row(EstimateId::M_MAX_EXPECTED)
                .and_then(|r| r.value)
                .map_or("—".into(), short)
        } else if id == EstimateId::M_MAX_SLOPE_CORRECTED {
            corrected_expected(out).map_or("—".into(), short)
        } else if id == EstimateId::ENERGY_AMPLITUDE || id == EstimateId::ENERGY_AMPLITUDE_CORRECTED
        {
            format!("{} (t -> inf)", short(crate::theory::sticky_energy()))
        } else {
            "—".into()
        };
        let verdict = inelastic.verdict.as_ref().map_or("—".into(), |v| {
            claims::verdict_text(v, &inelastic.qualifiers)
        });
        s.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} |\n",
            inelastic.symbol.replace('|', "\\|"),
            cell(Some(inelastic)),
            cell(sticky_of(id)),
            cell(offset),
            exact,
            verdict.replace('|', "\\|")
        ));
    }
    s.push('\n');
    s
}

/// What the `t^(-1/3)`-corrected fit reads on the expected largest sticky aggregate
/// (the mean over the parts of `m_max_expected`).
fn corrected_expected(out: &AnalysisOutput) -> Option<f64> {
    let r = out.row(EstimateId::M_MAX_EXPECTED)?;
    let v: Vec<f64> = r
        .parts
        .iter()
        .filter_map(|p| p.get("corrected_p"))
        .collect();
    (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
}

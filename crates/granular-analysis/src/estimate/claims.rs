//! The paper's claims and the verdict on each: does the data agree?
//!
//! A [`Claim`] names a statement of the paper, the figure that shows it, the
//! program's own free estimate of the quantity it is about, and (for a scaling form)
//! the paper's own test: the collapse measure with the paper's exponents
//! ([`EstimateId::form`]), beside the best free collapse on the same curves.
//! Each family module lists its claims (`CLAIMS`); [`verdict`] compares the estimate
//! with the paper's value in combined standard deviations:
//!
//! `d = (value - paper) / sqrt(stat^2 + syst^2 + paper_err^2)`,
//!
//! `stat` the jackknife error, `syst` the largest shift of the estimate under the
//! alternative rules of [`crate::estimate::systematic`], `paper_err` the paper's
//! quoted error (0 where it quotes none). `|d| <= 2` agrees; `|d| > 2` disagrees.
//! Agreement within a combined uncertainty above `max(25% of the paper's value, 0.1)`
//! (the rule that makes an estimate "not determined") says nothing: such a claim is
//! *not testable*, with the size of the uncertainty as the reason; a disagreement
//! beyond it still stands.
//! An estimate that does not exist, or is unreliable because the data are too thin
//! (window under a decade, too few curves, error above 25%, ...), makes the claim
//! *not testable at this statistics*, with the reason. A poor fit or a failed collapse
//! is not thinness: the verdict is given, and the caveat beside it.

use serde::Serialize;

use super::id::EstimateId;
use super::id::PaperValue;
use super::types::{Estimate, Flaw, Status};

/// One claim of the paper.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Claim {
    /// The statement, as the paper makes it.
    pub statement: &'static str,
    /// Where the paper shows it.
    pub figure: &'static str,
    /// The program's own estimate of the quantity.
    pub estimate: EstimateId,
    /// The paper's own test (a collapse at its exponents), when the claim is a
    /// scaling form.
    pub test: Option<EstimateId>,
}

/// The verdict on a claim.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "verdict", rename_all = "snake_case")]
pub enum Verdict {
    /// Within two combined standard deviations.
    Agrees {
        /// The distance in combined standard deviations.
        sigma: f64,
    },
    /// More than two combined standard deviations apart.
    Disagrees {
        /// The distance in combined standard deviations.
        sigma: f64,
    },
    /// The data cannot test it.
    NotTestable {
        /// Why.
        why: String,
    },
}

impl Verdict {
    /// Text for reports: `agrees (0.8 sigma)`.
    #[must_use]
    pub fn text(&self) -> String {
        match self {
            Verdict::Agrees { sigma } => format!("agrees ({:.1} σ)", sigma.abs()),
            Verdict::Disagrees { sigma } => format!("**disagrees** ({:.1} σ)", sigma.abs()),
            Verdict::NotTestable { why } => format!("not testable: {why}"),
        }
    }
}

/// The combined standard deviation of an estimate against the paper's value.
#[must_use]
pub fn combined(stat: Option<f64>, syst: Option<f64>, paper: &PaperValue) -> Option<f64> {
    let s = stat.filter(|v| v.is_finite())?;
    let y = syst.filter(|v| v.is_finite()).unwrap_or(0.0);
    let p = paper.uncertainty.unwrap_or(0.0);
    let c = (s * s + y * y + p * p).sqrt();
    (c > 0.0).then_some(c)
}

/// The verdict on an estimate with statistical error `stat` and systematic error
/// `syst` against the paper's value (module docs).
#[must_use]
pub fn verdict(e: &Estimate, stat: Option<f64>, syst: Option<f64>) -> Verdict {
    let not = |why: String| Verdict::NotTestable { why };
    let Some(paper) = e.paper else {
        return not("the paper gives no value".into());
    };
    let Some(v) = e.value else {
        return not(e.reason.clone().unwrap_or_else(|| "no estimate".into()));
    };
    if e.status == Status::Unreliable && e.flaws.iter().any(|f| !f.testable()) {
        return not(thin_reason(e));
    }
    let Some(c) = combined(stat, syst, &paper) else {
        return not("no uncertainty".into());
    };
    let d = (v - paper.value) / c;
    let wide = (0.25 * paper.value.abs()).max(0.1);
    if d.abs() <= 2.0 && c > wide {
        return not(format!(
            "the combined uncertainty {} (statistical {}, systematic {}) exceeds max(25% of the paper's value, 0.1) = {}: agreement within it would mean nothing",
            crate::data::text::short(c),
            stat.map_or("—".into(), crate::data::text::short),
            syst.map_or("—".into(), crate::data::text::short),
            crate::data::text::short(wide)
        ));
    }
    if d.abs() <= 2.0 {
        Verdict::Agrees { sigma: d }
    } else {
        Verdict::Disagrees { sigma: d }
    }
}

/// The flaws that make an estimate untestable, in words.
fn thin_reason(e: &Estimate) -> String {
    let words: Vec<&str> = e
        .flaws
        .iter()
        .filter(|f| !f.testable())
        .map(|f| match f {
            Flaw::ShortWindow => "the power-law range spans less than a decade",
            Flaw::NotDetermined => "the uncertainty exceeds 25% of the value",
            Flaw::EdgeOfBox => "the best collapse lies at the edge of the search range",
            Flaw::TooFewCurves => "fewer than three curves (deltas) to test the form",
            Flaw::NoError => "no error estimate",
            Flaw::Degenerate => "the data fix only a combination of two exponents",
            Flaw::PoorFit | Flaw::NoCollapse => "",
        })
        .collect();
    format!("{} at this statistics", words.join("; "))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn est(v: f64, flaws: &[Flaw]) -> Estimate {
        let mut e = Estimate::new(EstimateId::X1, "test");
        e.set(v, 0.1);
        if !flaws.is_empty() {
            e.unreliable(flaws, "because");
        }
        e
    }

    #[test]
    fn distance_in_combined_sigma_and_untestable_thin_data() {
        // paper x1 = 3.00 ± 0.06; stat 0.08, syst 0: combined 0.1
        let v = verdict(&est(3.15, &[]), Some(0.08), Some(0.0));
        assert!(
            matches!(v, Verdict::Agrees { sigma } if (sigma - 1.5).abs() < 1e-9),
            "{v:?}"
        );
        let v = verdict(&est(2.5, &[]), Some(0.08), None);
        assert!(
            matches!(v, Verdict::Disagrees { sigma } if (sigma + 5.0).abs() < 1e-9),
            "{v:?}"
        );
        // a failed collapse is a finding; a short window is thin data
        let v = verdict(&est(2.5, &[Flaw::NoCollapse]), Some(0.08), None);
        assert!(matches!(v, Verdict::Disagrees { .. }), "{v:?}");
        let v = verdict(&est(2.5, &[Flaw::ShortWindow]), Some(0.08), None);
        assert!(matches!(v, Verdict::NotTestable { .. }), "{v:?}");
        // a systematic spread of 0.8 makes agreement meaningless, not a disagreement
        let v = verdict(&est(3.5, &[]), Some(0.08), Some(0.8));
        assert!(
            matches!(&v, Verdict::NotTestable { why } if why.contains("combined uncertainty")),
            "{v:?}"
        );
        let v = verdict(&est(6.0, &[]), Some(0.08), Some(0.8));
        assert!(matches!(v, Verdict::Disagrees { .. }), "{v:?}");
    }
}

//! The claims table: every claim of the paper ([`crate::estimate::FAMILIES`]' `CLAIMS`)
//! with the paper's own test, the program's free estimate and the verdict.

use serde::Serialize;

use super::Row;
use crate::estimate::{FAMILIES, Key, Qualifier, Verdict};

/// The paper's own test of a scaling form: the collapse measure at its exponents on
/// the curves of the free collapse, beside the free minimum.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PaperTest {
    /// The test's estimate id.
    pub id: Key,
    /// `S` at the paper's exponents.
    pub s_paper: Option<f64>,
    /// Its jackknife error.
    pub s_paper_se: Option<f64>,
    /// `S` at the best free exponents on the same curves.
    pub s_free: Option<f64>,
    /// `sqrt(N (S_paper - S_free) / max(S_free, 1))`: how many (Birge-scaled) standard
    /// deviations of the free collapse the paper's exponents are from its minimum.
    pub distance: Option<f64>,
    /// Why there is no test, if there is none.
    pub reason: Option<String>,
}

/// One row of the claims table.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ClaimRow {
    /// The family of scaling relations.
    pub family: String,
    /// The paper's statement.
    pub statement: String,
    /// Where the paper shows it.
    pub figure: String,
    /// The program's estimate of the quantity.
    pub estimate: Key,
    /// Its symbol.
    pub symbol: String,
    /// Its value.
    pub value: Option<f64>,
    /// Statistical error (jackknife, else fit-based).
    pub stat: Option<f64>,
    /// Systematic error (largest shift under alternative rules).
    pub syst: Option<f64>,
    /// The paper's value.
    pub paper: Option<f64>,
    /// The paper's quoted error.
    pub paper_uncertainty: Option<f64>,
    /// The paper's own test, for scaling forms.
    pub test: Option<PaperTest>,
    /// The verdict.
    pub verdict: Verdict,
    /// What the verdict's distance does not say ([`Qualifier`]).
    pub qualifiers: Vec<Qualifier>,
    /// What to keep in mind (a poor fit, a failed collapse), when the verdict stands
    /// despite it.
    pub caveat: Option<String>,
}

/// The claims table from the rows of the exponent table.
#[must_use]
pub fn claims_rows(rows: &[Row]) -> Vec<ClaimRow> {
    let row = |k: &Key| rows.iter().find(|r| &r.id == k);
    FAMILIES
        .iter()
        .flat_map(|f| f.claims.iter().map(move |c| (f.name, c)))
        .filter_map(|(family, c)| {
            let r = row(&c.estimate.into())?;
            let test = c.test.map(|t| paper_test(row(&t.into()), t.into()));
            let verdict = r.verdict.clone().unwrap_or(Verdict::NotTestable {
                why: "the paper gives no value".into(),
            });
            let caveat = match (&verdict, &r.reason) {
                (Verdict::NotTestable { .. }, _) | (_, None) => None,
                (_, Some(why)) => Some(why.clone()),
            };
            Some(ClaimRow {
                family: family.to_string(),
                statement: c.statement.to_string(),
                figure: c.figure.to_string(),
                estimate: r.id.clone(),
                symbol: r.symbol.clone(),
                value: r.value,
                stat: r.uncertainty,
                syst: r.systematic,
                paper: r.paper_value,
                paper_uncertainty: r.paper_uncertainty,
                test,
                verdict,
                qualifiers: r.qualifiers.clone(),
                caveat,
            })
        })
        .collect()
}

fn paper_test(r: Option<&Row>, id: Key) -> PaperTest {
    let part = r.and_then(|r| r.parts.first());
    let get = |name: &str| part.and_then(|p| p.get(name));
    PaperTest {
        id,
        s_paper: r.and_then(|r| r.value),
        s_paper_se: r.and_then(|r| r.uncertainty),
        s_free: get("S_free"),
        distance: get("distance"),
        reason: r.and_then(|r| r.value.is_none().then(|| r.reason.clone()).flatten()),
    }
}

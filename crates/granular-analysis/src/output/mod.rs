//! `analysis.json` and `report.md`: what `granular analyze DIR` writes.
//!
//! Both are written atomically: to a temporary file in the same directory, then
//! renamed over the target, so a reader never sees half a file.

use std::path::{Path, PathBuf};

use serde::Serialize;

use granular_core::restitution::Law;
use granular_ensemble::rundir::Status as RunStatus;
use granular_ensemble::saved::SavedRun;

use crate::data::{CaseData, Dataset, StudyData};
use crate::error::AnalysisError;
use crate::estimate::choices::Choice;
use crate::estimate::claims;
use crate::estimate::claims::Measured;
use crate::estimate::fragmentation::master::MasterEquation;
use crate::estimate::jackknife::{Uncertainties, UncertaintyMethod};
use crate::estimate::systematic::{Shift, Systematic};
use crate::estimate::{Estimates, Key, Kind, Part, Qualifier, Status, Verdict};
use crate::regime::AnalysisConfig;

/// Format tag of `analysis.json`.
pub const FORMAT: &str = "granular-analysis/1";

pub mod across;
mod claims_table;
mod control;
mod definitions;
mod markdown;
mod master;
mod moves_table;

pub use claims_table::{ClaimRow, PaperTest, claims_rows};
pub use moves_table::{CoarseVariant, MoveCell, MoveRow, MovesTable, Unmoved, moves_table};

pub use markdown::report_markdown;

/// One case as the analysis saw it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CaseSummary {
    /// Case name.
    pub name: String,
    /// Its law, as the analysis sees it ([`LawSummary`]).
    pub law: LawSummary,
    /// Tables found.
    pub tables: Vec<String>,
    /// Observation times in `energy.csv` (or `cluster_number.csv`).
    pub times: usize,
    /// The smallest of them.
    pub t_min: Option<f64>,
    /// The largest of them.
    pub t_max: Option<f64>,
    /// Realizations behind the tables (from the manifest), if known.
    pub realizations: Option<f64>,
    /// Its number of particles, if known.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub particles: Option<u64>,
    /// The coarse-graining variants whose tables it has.
    pub variants: Vec<String>,
}

/// One row of the exponent table.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Row {
    /// Stable id (`x1`, `t1[delta_0.004]`).
    pub id: Key,
    /// Symbol.
    pub symbol: String,
    /// Scaling relation it belongs to.
    pub description: String,
    /// Exponent, crossover or check.
    pub kind: Kind,
    /// The estimate.
    pub value: Option<f64>,
    /// Its uncertainty (see `uncertainty_method`).
    pub uncertainty: Option<f64>,
    /// `jackknife`, `fit_based` or `none`.
    pub uncertainty_method: UncertaintyMethod,
    /// The fit-based error, always reported.
    pub fit_se: Option<f64>,
    /// Jackknife replicas that gave a value.
    pub replicas_used: usize,
    /// The Birge ratio its error includes, when its parts scatter beyond their errors
    /// ([`crate::estimate::jackknife::Uncertainty::birge`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub birge: Option<f64>,
    /// How it was estimated.
    pub method: String,
    /// The fit ranges / regions as text.
    pub fit_range: String,
    /// Components.
    pub parts: Vec<Part>,
    /// The paper's value (comparison only).
    pub paper_value: Option<f64>,
    /// The paper's quoted uncertainty.
    pub paper_uncertainty: Option<f64>,
    /// Where the paper's value comes from.
    pub paper_source: Option<String>,
    /// Ok, unreliable or insufficient data.
    pub status: Status,
    /// Why unreliable or missing.
    pub reason: Option<String>,
    /// Remarks that do not change the status.
    pub notes: Vec<String>,
    /// For checks: the relation.
    pub relation: Option<String>,
    /// The largest shift of the estimate under the alternative rules and the
    /// coarse-graining variants ([`crate::estimate::systematic`]).
    pub systematic: Option<f64>,
    /// The rule or coarse-graining variant that made it.
    pub systematic_by: Option<String>,
    /// The shift under every alternative that gave a value: `(choice, kind, shift)`,
    /// kind `rule` or `coarse_graining`.
    pub systematic_shifts: Vec<Shift>,
    /// Every choice the estimate depends on ([`crate::estimate::choices`]), as text.
    pub systematic_depends: Vec<String>,
    /// Those of them that no variant varies.
    pub systematic_unvaried: Vec<String>,
    /// Against the paper's value (where it gives one, or by the family's own rule):
    /// agrees, disagrees, disagrees like the sticky gas, holds, fails, not testable
    /// ([`crate::estimate::claims::judge`]).
    pub verdict: Option<Verdict>,
    /// What the verdict's distance does not say: a failed best collapse, a dependence
    /// that is not one exponent.
    pub qualifiers: Vec<Qualifier>,
}

/// Everything `analyze` produces; serialised as `analysis.json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AnalysisOutput {
    /// [`FORMAT`].
    pub format: String,
    /// Version of this crate.
    pub program_version: String,
    /// The run directory.
    pub run_dir: String,
    /// Which uncertainties were used, in words.
    pub uncertainty_method: String,
    /// Jackknife replicas used (0: fit-based errors).
    pub replicas: usize,
    /// The cases.
    pub cases: Vec<CaseSummary>,
    /// Estimator settings.
    pub config: AnalysisConfig,
    /// The paper's claims, each with its test and verdict.
    pub claims: Vec<ClaimRow>,
    /// Exponents, crossovers and checks.
    pub rows: Vec<Row>,
    /// Which coarse-graining choice moves which estimate.
    pub moves: MovesTable,
    /// Figure files `granular figures` writes, relative to the run directory.
    pub figures: Vec<String>,
    /// Remarks.
    pub notes: Vec<String>,
    /// What a reader must know about the run before trusting its estimates: a run
    /// that is not complete, cases with too few realizations for some estimates.
    pub warnings: Vec<String>,
    /// The paper's eq. 3 integrated from the measured `N(m, t0)` with the measured
    /// rates, against the measured `N(m, t)`
    /// ([`crate::estimate::fragmentation::master`]); absent without transition tables
    /// (and in the per-family outputs).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub master_equation: Option<MasterEquation>,
    /// The comparison of the study's families, when it has several
    /// ([`across::Across`]; the top-level analysis only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub across: Option<across::Across>,
}

impl AnalysisOutput {
    /// The row with this key.
    #[must_use]
    pub fn row(&self, key: impl Into<Key>) -> Option<&Row> {
        let key = key.into();
        self.rows.iter().find(|r| r.id == key)
    }
}

/// A case's law in `analysis.json` and `report.md`: the law's own record (`{"law":
/// "step", "r0": 0.1, "delta": 0.004}`), except for soft contacts and the tables
/// measured from them, which show the `delta` and `chi` of the contact instead of
/// the force constants or the points.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum LawSummary {
    /// The law as recorded in the manifest.
    Law(Box<Law>),
    /// A soft or tabulated law by its contact's scales.
    Contact {
        /// `soft` or `tabulated`.
        law: &'static str,
        /// The contact's velocity scale, if it has one.
        delta: Option<f64>,
        /// Its exponent.
        chi: Option<f64>,
    },
}

impl LawSummary {
    /// The summary of a case's law.
    #[must_use]
    pub fn of(case: &CaseData) -> Self {
        match case.law {
            Law::Soft(_) | Law::Tabulated(_) => LawSummary::Contact {
                law: case.law.kind().name(),
                delta: case.delta(),
                chi: case.chi(),
            },
            law => LawSummary::Law(Box::new(law)),
        }
    }
}

fn summarize(data: &StudyData, run: &SavedRun) -> Vec<CaseSummary> {
    data.cases
        .iter()
        .map(|c| {
            let tables: Vec<String> = c.tables().iter().map(|t| t.stem().to_string()).collect();
            let times: Vec<f64> = match (&c.energy, &c.cluster_number) {
                (Some(e), _) => e.samples.iter().map(|s| s.x).collect(),
                (None, Some(n)) => n.times(),
                _ => Vec::new(),
            };
            let realizations = run.entry(&c.name).map(|e| e.realizations_done as f64);
            let variants = c.variants.iter().map(|v| v.variant.name()).collect();
            CaseSummary {
                name: c.name.clone(),
                law: LawSummary::of(c),
                tables,
                times: times.len(),
                t_min: times.iter().copied().reduce(f64::min),
                t_max: times.iter().copied().reduce(f64::max),
                realizations,
                particles: c.particles,
                variants,
            }
        })
        .collect()
}

/// The exponent table's row of one estimate, judged among all of them.
pub(super) fn row(
    m: &Measured<'_>,
    all: &[Measured<'_>],
    unc: &Uncertainties,
    syst: &[Systematic],
    cfg: &AnalysisConfig,
) -> Row {
    let e = m.estimate;
    let u = unc.get(&e.key);
    let uncertainty = m.stat;
    let sy = syst.iter().find(|s| s.id == e.key);
    let systematic = m.syst;
    let (verdict, qualifiers) = claims::judge(m, all);
    Row {
        id: e.key.clone(),
        symbol: e.symbol.clone(),
        description: e.description.clone(),
        kind: e.kind,
        value: e.value,
        uncertainty,
        uncertainty_method: u.map_or(UncertaintyMethod::None, |u| u.method),
        fit_se: e.fit_se,
        replicas_used: u.map_or(0, |u| u.replicas_used),
        birge: u.and_then(|u| u.birge),
        method: e.method.clone(),
        fit_range: e.range_text(),
        parts: e.parts.clone(),
        paper_value: e.paper.map(|p| p.value),
        paper_uncertainty: e.paper.and_then(|p| p.uncertainty),
        paper_source: e.paper.map(|p| p.source.to_string()),
        status: e.status,
        reason: e.reason.clone(),
        notes: e.notes.clone(),
        relation: e.relation.clone(),
        systematic,
        systematic_by: sy.and_then(|s| s.by.clone()),
        systematic_shifts: sy.map_or_else(Vec::new, |s| s.shifts.clone()),
        systematic_depends: sy.map_or_else(Vec::new, |s| labels(&s.depends, cfg)),
        systematic_unvaried: sy.map_or_else(Vec::new, |s| labels(&s.unvaried, cfg)),
        verdict,
        qualifiers,
    }
}

/// The choices as the report names them.
fn labels(choices: &[Choice], cfg: &AnalysisConfig) -> Vec<String> {
    choices.iter().map(|c| c.label(cfg)).collect()
}

/// Assembles the output from estimates and uncertainties.
#[must_use]
pub fn assemble(
    run: &SavedRun,
    data: &StudyData,
    est: &Estimates,
    unc: &Uncertainties,
    syst: &[Systematic],
) -> AnalysisOutput {
    let measured: Vec<Measured<'_>> = est
        .items
        .iter()
        .map(|e| Measured {
            estimate: e,
            stat: unc.get(&e.key).and_then(|u| u.se),
            syst: syst.iter().find(|s| s.id == e.key).and_then(|s| s.shift),
        })
        .collect();
    let rows: Vec<Row> = measured
        .iter()
        .map(|m| row(m, &measured, unc, syst, &est.config))
        .collect();
    let uncertainty_method = if unc.replicas > 0 {
        format!(
            "delete-one-block jackknife over {} replicas (SE^2 = (G-1)/G sum (theta_g - theta_bar)^2), fit ranges and regions fixed to those chosen on the full data; fit-based errors where fewer than two replicas gave a value",
            unc.replicas
        )
    } else {
        "fit-based: weighted least squares on the tables' stderr (Birge-scaled), collapse errors from the curvature of the collapse measure; no jackknife replicas were given, so correlations between times, sizes and cases are ignored".to_string()
    };
    let claims = claims_rows(&rows);
    // every variant the study lists, measured or not (a listed variant without tables
    // is said so, never read as no shift)
    let coarse = (run.study().plan.variants().iter())
        .map(|v| CoarseVariant::of(*v, data))
        .collect();
    let moves = moves_table(&rows, coarse);
    let cases = summarize(data, run);
    let warnings = warnings(&cases, run.manifest().status, est.config.min_count);
    AnalysisOutput {
        format: FORMAT.to_string(),
        program_version: env!("CARGO_PKG_VERSION").to_string(),
        run_dir: run.path().display().to_string(),
        uncertainty_method,
        replicas: unc.replicas,
        cases,
        config: est.config.clone(),
        claims,
        rows,
        moves,
        figures: crate::figures::catalog()
            .iter()
            .map(|f| format!("figures/{}.png", f.name))
            .collect(),
        notes: vec![
            "Paper values are a comparison column only; no estimate, fit range, collapse region or figure uses them.".into(),
            "The exact sticky-gas curves in the figures (f(z) and lim E t^(2/3) = 0.2214) are computed in crate::theory (Frachebourg; Frachebourg, Martin & Piasecki), not fitted.".into(),
        ],
        warnings,
        master_equation: None,
        across: None,
    }
}

/// The warnings [`assemble`] gives a loaded run (for `granular figures`, which draws
/// without assembling).
#[must_use]
pub fn run_warnings(set: &Dataset, cfg: &AnalysisConfig) -> Vec<String> {
    let status = set.run.manifest().status;
    warnings(&summarize(&set.data, &set.run), status, cfg.min_count)
}

/// The run's warnings (see [`AnalysisOutput::warnings`]): its status when it is not
/// complete, and every case whose realizations are fewer than `min_count`, the samples
/// a point of a per-realization quantity needs.
#[must_use]
pub fn warnings(cases: &[CaseSummary], status: RunStatus, min_count: f64) -> Vec<String> {
    let mut w = Vec::new();
    if status != RunStatus::Complete {
        let status = status.name();
        let done: Vec<String> = cases
            .iter()
            .map(|c| {
                let r = c.realizations.map_or("?".into(), |r| format!("{r}"));
                format!("{} {r}", c.name)
            })
            .collect();
        w.push(format!(
            "the run's status is '{status}', not complete: these estimates are from the realizations done so far ({})",
            done.join(", ")
        ));
    }
    for c in cases {
        if let Some(r) = c.realizations.filter(|r| *r < min_count) {
            w.push(format!(
                "case {}: {r} realizations, fewer than the {min_count} (min_count) behind every point of a per-realization quantity (E, M_max, sigma_max, collisions): those estimates and panels have no data",
                c.name
            ));
        }
    }
    w
}

/// Writes `contents` to `path` atomically with the run directory's one writer
/// ([`granular_ensemble::rundir::write_atomic`]); a failure names `path`.
pub fn write_atomic(path: &Path, contents: &[u8]) -> Result<(), AnalysisError> {
    use granular_ensemble::rundir::{RunDirError, write_atomic};
    write_atomic(path, contents).map_err(|e| match e {
        RunDirError::Io { error, .. } => AnalysisError::io(path, error),
        other => other.into(),
    })
}

/// The JSON text of `analysis.json`.
pub fn to_json(out: &AnalysisOutput, path: &Path) -> Result<String, AnalysisError> {
    // NaN is not JSON: serde_json writes it as null.
    serde_json::to_string_pretty(out).map_err(|error| AnalysisError::Json {
        path: path.to_path_buf(),
        error,
    })
}

pub use crate::estimate::claims::pm;

/// Writes `analysis.json` and `report.md` into `dir` atomically; returns their paths.
pub fn write_outputs(dir: &Path, out: &AnalysisOutput) -> Result<Vec<PathBuf>, AnalysisError> {
    let json_path = dir.join("analysis.json");
    let json = to_json(out, &json_path)?;
    write_atomic(&json_path, json.as_bytes())?;
    let md_path = dir.join("report.md");
    write_atomic(&md_path, report_markdown(out).as_bytes())?;
    Ok(vec![json_path, md_path])
}

#[cfg(test)]
mod tests {
    use super::pm;

    #[test]
    fn a_case_law_reads_as_its_record_or_by_its_contact() {
        use super::{CaseData, LawSummary};
        use granular_core::restitution::{Law, Tabulated};
        use granular_ensemble::config::ContactScale;
        let step = CaseData::empty(
            "delta_0.004",
            Law::Step {
                r0: 0.1,
                delta: 0.004,
            },
        );
        let json = |c: &CaseData| serde_json::to_string(&LawSummary::of(c)).unwrap_or_default();
        assert_eq!(json(&step), r#"{"law":"step","r0":0.1,"delta":0.004}"#);
        let points = Tabulated::new(&[0.1, 1.0], &[0.9, 0.5]).unwrap_or_else(|e| panic!("{e}"));
        let mut tab = CaseData::empty("tabulated_chi_2_delta_0.5", Law::Tabulated(points));
        tab.contact = Some(ContactScale {
            chi: 2.0,
            delta: 0.5,
        });
        assert_eq!(json(&tab), r#"{"law":"tabulated","delta":0.5,"chi":2.0}"#);
    }

    #[test]
    fn value_and_error_share_their_last_digit() {
        assert_eq!(pm(Some(2.9543), Some(0.1151)), "2.95 ± 0.12");
        assert_eq!(pm(Some(206.67), Some(17.18)), "207 ± 17");
        assert_eq!(pm(Some(0.0033), Some(0.0107)), "0.003 ± 0.011");
        assert_eq!(pm(Some(1.5), None), "1.5");
        assert_eq!(pm(None, Some(1.0)), "—");
    }
}

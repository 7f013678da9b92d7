//! `analysis.json` and `report.md`: what `granular analyze DIR` writes.
//!
//! Both are written atomically: to a temporary file in the same directory, then
//! renamed over the target, so a reader never sees half a file.

use std::io::Write;
use std::path::{Path, PathBuf};

use serde::Serialize;

use crate::data::{Law, StudyData};
use crate::error::AnalysisError;
use crate::estimate::{AnalysisConfig, Estimates, Kind, Part, Status, short};
use crate::jackknife::{Uncertainties, UncertaintyMethod};

/// Format tag of `analysis.json`.
pub const FORMAT: &str = "granular-analysis/1";

/// One case as the analysis saw it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CaseSummary {
    /// Case name.
    pub name: String,
    /// Its law.
    pub law: Law,
    /// Tables found.
    pub tables: Vec<String>,
    /// Observation times in `energy.csv` (or `cluster_number.csv`).
    pub times: usize,
    /// The largest of them.
    pub t_max: Option<f64>,
}

/// One row of the exponent table.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Row {
    /// Stable id.
    pub id: String,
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
    /// Ok, flagged or insufficient data.
    pub status: Status,
    /// Why flagged or missing.
    pub reason: Option<String>,
    /// For checks: the relation.
    pub relation: Option<String>,
    /// For checks: `consistent`, `tension` or `not computable`.
    pub verdict: Option<String>,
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
    /// Exponents, crossovers and checks.
    pub rows: Vec<Row>,
    /// Figure files `granular figures` writes, relative to the run directory.
    pub figures: Vec<String>,
    /// Remarks.
    pub notes: Vec<String>,
}

impl AnalysisOutput {
    /// The row with this id.
    #[must_use]
    pub fn row(&self, id: &str) -> Option<&Row> {
        self.rows.iter().find(|r| r.id == id)
    }
}

fn summarize(data: &StudyData) -> Vec<CaseSummary> {
    data.cases
        .iter()
        .map(|c| {
            let mut tables = Vec::new();
            let mut add = |present: bool, n: &str| {
                if present {
                    tables.push(n.to_string());
                }
            };
            add(c.energy.is_some(), "energy");
            add(c.collisions_total.is_some(), "collisions_total");
            add(c.collisions_elastic.is_some(), "collisions_elastic");
            add(c.collisions_inelastic.is_some(), "collisions_inelastic");
            add(c.cluster_count.is_some(), "cluster_count");
            add(c.cluster_number.is_some(), "cluster_number");
            add(c.sigma.is_some(), "sigma");
            add(c.uc2.is_some(), "uc2");
            add(c.largest_size.is_some(), "largest_size");
            add(c.largest_sigma.is_some(), "largest_sigma");
            add(c.transitions.is_some(), "transitions");
            add(c.fragmentation.is_some(), "fragmentation");
            add(c.split.is_some(), "split");
            add(c.cluster_number_binned.is_some(), "cluster_number_binned");
            add(c.sigma_binned.is_some(), "sigma_binned");
            add(c.uc2_binned.is_some(), "uc2_binned");
            add(c.fragmentation_binned.is_some(), "fragmentation_binned");
            add(c.split_binned.is_some(), "split_binned");
            add(c.aggregate_density.is_some(), "aggregate_density");
            add(c.aggregate_number.is_some(), "aggregate_number");
            add(
                c.aggregate_number_binned.is_some(),
                "aggregate_number_binned",
            );
            let times: Vec<f64> = match (&c.energy, &c.cluster_number) {
                (Some(e), _) => e.samples.iter().map(|s| s.x).collect(),
                (None, Some(n)) => n.times(),
                _ => Vec::new(),
            };
            CaseSummary {
                name: c.name.clone(),
                law: c.law.clone(),
                tables,
                times: times.len(),
                t_max: times.iter().copied().reduce(f64::max),
            }
        })
        .collect()
}

/// Assembles the output from estimates and uncertainties.
#[must_use]
pub fn assemble(
    run_dir: &Path,
    data: &StudyData,
    est: &Estimates,
    unc: &Uncertainties,
) -> AnalysisOutput {
    let rows: Vec<Row> = est
        .items
        .iter()
        .map(|e| {
            let u = unc.get(&e.id);
            let uncertainty = u.and_then(|u| u.se);
            let verdict = (e.kind == Kind::Check).then(|| match (e.value, uncertainty) {
                (Some(d), Some(s)) if s > 0.0 => {
                    let k = d.abs() / s;
                    if k <= 2.0 {
                        format!("consistent ({k:.1} sigma)")
                    } else {
                        format!("tension ({k:.1} sigma)")
                    }
                }
                (Some(_), _) => "no uncertainty".to_string(),
                _ => "not computable".to_string(),
            });
            Row {
                id: e.id.clone(),
                symbol: e.symbol.clone(),
                description: e.description.clone(),
                kind: e.kind,
                value: e.value,
                uncertainty,
                uncertainty_method: u.map_or(UncertaintyMethod::None, |u| u.method),
                fit_se: e.fit_se,
                replicas_used: u.map_or(0, |u| u.replicas_used),
                method: e.method.clone(),
                fit_range: e.range_text(),
                parts: e.parts.clone(),
                paper_value: e.paper.map(|p| p.value),
                paper_uncertainty: e.paper.and_then(|p| p.uncertainty),
                paper_source: e.paper.map(|p| p.source.to_string()),
                status: e.status,
                reason: e.reason.clone(),
                relation: e.relation.clone(),
                verdict,
            }
        })
        .collect();
    let uncertainty_method = if unc.replicas > 0 {
        format!(
            "delete-one-block jackknife over {} replicas (SE^2 = (G-1)/G sum (theta_g - theta_bar)^2), fit ranges and regions fixed to those chosen on the full data; fit-based errors where fewer than two replicas gave a value",
            unc.replicas
        )
    } else {
        "fit-based: weighted least squares on the tables' stderr (Birge-scaled), collapse errors from the curvature of the collapse measure; no jackknife replicas were given, so correlations between times, sizes and cases are ignored".to_string()
    };
    AnalysisOutput {
        format: FORMAT.to_string(),
        program_version: env!("CARGO_PKG_VERSION").to_string(),
        run_dir: run_dir.display().to_string(),
        uncertainty_method,
        replicas: unc.replicas,
        cases: summarize(data),
        config: est.config.clone(),
        rows,
        figures: crate::figures::FIGURE_NAMES
            .iter()
            .map(|n| format!("figures/{n}.png"))
            .collect(),
        notes: vec![
            "Paper values are a comparison column only; no estimate, fit range or figure uses them.".into(),
            "The exact sticky-gas curve and the energy constant in the figures come from crate::exact, a stub (SPEC §5 table, log-log interpolated) until crate::theory provides FMP eq. 105.".into(),
        ],
    }
}

/// Writes `contents` to `path` atomically (temporary file in the same directory,
/// then rename).
pub fn write_atomic(path: &Path, contents: &[u8]) -> Result<(), AnalysisError> {
    let dir = path.parent().unwrap_or_else(|| Path::new("."));
    let name = path
        .file_name()
        .map_or_else(|| "out".into(), |n| n.to_string_lossy().into_owned());
    let tmp: PathBuf = dir.join(format!(".{name}.tmp-{}", std::process::id()));
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(contents)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if let Err(e) = result {
        let _ = std::fs::remove_file(&tmp);
        return Err(AnalysisError::io(path, e));
    }
    Ok(())
}

/// The JSON text of `analysis.json`.
pub fn to_json(out: &AnalysisOutput, path: &Path) -> Result<String, AnalysisError> {
    // NaN is not JSON: serde_json writes it as null.
    serde_json::to_string_pretty(out).map_err(|error| AnalysisError::Json {
        path: path.to_path_buf(),
        error,
    })
}

fn pm(v: Option<f64>, u: Option<f64>) -> String {
    match (v, u) {
        (Some(v), Some(u)) => format!("{} ± {}", short(v), short(u)),
        (Some(v), None) => short(v),
        _ => "—".to_string(),
    }
}

fn md_escape(s: &str) -> String {
    s.replace('|', "\\|")
}

/// The text of `report.md`.
#[must_use]
pub fn report_markdown(out: &AnalysisOutput) -> String {
    let mut s = String::new();
    let push = |s: &mut String, line: &str| {
        s.push_str(line);
        s.push('\n');
    };
    push(&mut s, "# Analysis report");
    push(&mut s, "");
    push(
        &mut s,
        &format!(
            "Run directory `{}`, analysed by granular-analysis {}.",
            out.run_dir, out.program_version
        ),
    );
    push(&mut s, "");
    push(&mut s, "## Cases");
    push(&mut s, "");
    push(&mut s, "| case | law | times | t_max | tables |");
    push(&mut s, "| --- | --- | --- | --- | --- |");
    for c in &out.cases {
        let law = serde_json::to_string(&c.law).unwrap_or_default();
        push(
            &mut s,
            &format!(
                "| {} | `{}` | {} | {} | {} |",
                c.name,
                law,
                c.times,
                c.t_max.map_or("—".into(), short),
                c.tables.len()
            ),
        );
    }
    push(&mut s, "");
    push(&mut s, "## Uncertainties");
    push(&mut s, "");
    push(&mut s, &format!("Used: {}.", out.uncertainty_method));
    push(&mut s, "");
    for (title, kind) in [
        ("Exponents", Kind::Exponent),
        ("Crossover times", Kind::Crossover),
    ] {
        push(&mut s, &format!("## {title}"));
        push(&mut s, "");
        push(
            &mut s,
            "| quantity | relation | estimate | error from | paper | fit range / region | status |",
        );
        push(&mut s, "| --- | --- | --- | --- | --- | --- | --- |");
        for r in out.rows.iter().filter(|r| r.kind == kind) {
            let status = match (&r.status, &r.reason) {
                (Status::Ok, _) => "ok".to_string(),
                (Status::Unreliable, w) => {
                    format!("unreliable: {}", w.clone().unwrap_or_default())
                }
                (Status::InsufficientData, w) => {
                    format!("insufficient data: {}", w.clone().unwrap_or_default())
                }
            };
            let how = match r.uncertainty_method {
                UncertaintyMethod::Jackknife => format!("jackknife ({})", r.replicas_used),
                UncertaintyMethod::FitBased => "fit".to_string(),
                UncertaintyMethod::None => "—".to_string(),
            };
            push(
                &mut s,
                &format!(
                    "| {} | {} | {} | {} | {} | {} | {} |",
                    md_escape(&r.symbol),
                    md_escape(&r.description),
                    pm(r.value, r.uncertainty),
                    how,
                    pm(r.paper_value, r.paper_uncertainty),
                    md_escape(&r.fit_range),
                    md_escape(&status)
                ),
            );
        }
        push(&mut s, "");
    }
    push(&mut s, "## Consistency checks");
    push(&mut s, "");
    push(
        &mut s,
        "Each relation is evaluated as a difference of the program's own estimates; with jackknife replicas its error includes the correlation of the terms, otherwise the terms' fit errors are added in quadrature.",
    );
    push(&mut s, "");
    push(&mut s, "| relation | difference | verdict | note |");
    push(&mut s, "| --- | --- | --- | --- |");
    for r in out.rows.iter().filter(|r| r.kind == Kind::Check) {
        push(
            &mut s,
            &format!(
                "| {} | {} | {} | {} |",
                md_escape(r.relation.as_deref().unwrap_or(&r.id)),
                pm(r.value, r.uncertainty),
                r.verdict.clone().unwrap_or_default(),
                md_escape(r.reason.as_deref().unwrap_or(""))
            ),
        );
    }
    push(&mut s, "");
    push(&mut s, "## Methods");
    push(&mut s, "");
    for line in METHODS {
        push(&mut s, line);
    }
    push(&mut s, "");
    push(&mut s, "Per-quantity estimators:");
    push(&mut s, "");
    for r in out.rows.iter().filter(|r| r.kind != Kind::Check) {
        if r.kind == Kind::Crossover && !r.id.starts_with("t1[") {
            continue;
        }
        push(
            &mut s,
            &format!("- **{}** (`{}`): {}.", md_escape(&r.symbol), r.id, r.method),
        );
    }
    push(&mut s, "");
    let c = &out.config;
    push(&mut s, "Settings: ");
    push(
        &mut s,
        &format!(
            "reference sizes {:?}; at least {} samples behind a mean; windows of at least {} points, local slopes within {} sigma + {} x max(|slope|, 0.5); collapse overlap of at least {} points, curves of at least {} points; at most {} sizes {}x apart; figures at delta = {} (Fig. 6: {}), fixed time {}.",
            c.reference_sizes,
            c.min_count,
            c.window.min_points,
            c.window.k_sigma,
            c.window.rel_tol,
            c.min_overlap,
            c.min_curve_points,
            c.max_sizes,
            c.size_ratio,
            c.reference_delta,
            c.fragmentation_delta,
            c.fixed_time
        ),
    );
    push(&mut s, "");
    push(&mut s, "## Figures");
    push(&mut s, "");
    push(
        &mut s,
        "Drawn by `granular figures DIR` (PNG and SVG side by side); fitted lines use the estimates above.",
    );
    push(&mut s, "");
    for (f, cap) in out.figures.iter().zip(crate::figures::FIGURE_CAPTIONS) {
        push(
            &mut s,
            &format!("- [{cap}]({f}) ([svg]({}))", f.replace(".png", ".svg")),
        );
    }
    push(&mut s, "");
    push(&mut s, "## Notes");
    push(&mut s, "");
    for n in &out.notes {
        push(&mut s, &format!("- {n}"));
    }
    s
}

const METHODS: &[&str] = &[
    "- **Power-law fits**: weighted least squares of ln y on ln x with weights 1/(stderr/mean)^2; the slope error is scaled by the Birge ratio sqrt(chi2/dof) when it exceeds 1.",
    "- **Fit-range rule**: among all windows of consecutive observation points (at least the stated minimum), keep those whose two-point local slopes all agree with the window's fitted slope within k sigma plus a relative tolerance; the widest such window (in ln x) is used. For series that end in a delta-dependent regime (sigma, sigma_max) only the times before the series first falls below delta^2 are offered; for tau the window must start at one of the two smallest sizes.",
    "- **Collapse measure**: for each scaled point and each other curve covering its abscissa, the other curve is linearly interpolated between its bracketing points; S = mean of (Y - Y_q)^2 / (dY^2 + dY_q^2) over these overlap terms (Houdayer-Hartmann / Bhattacharjee-Seno). Points outside every other curve's range do not count; fewer than the minimum overlap gives S = infinity. Minimised by a grid scan of the stated box, then golden-section (1 parameter) or Nelder-Mead (2 parameters). Fit-based error: where S rises by max(S_min, 1)/N (N = distinct overlap points), from the Hessian. A minimum at the edge of the box is flagged.",
    "- **Crossover size m*(t, delta)**: where <sigma>(m,t) first rises above delta^2 (binned sigma when available). Small-m collapses use m < m*, the large-m collapse m > m*.",
    "- **Combination**: values from several cases or sizes are combined by the inverse-variance weighted mean, with Birge scaling.",
];

/// Writes `analysis.json` and `report.md` into `dir` atomically; returns their paths.
pub fn write_outputs(dir: &Path, out: &AnalysisOutput) -> Result<Vec<PathBuf>, AnalysisError> {
    let json_path = dir.join("analysis.json");
    let json = to_json(out, &json_path)?;
    write_atomic(&json_path, json.as_bytes())?;
    let md_path = dir.join("report.md");
    write_atomic(&md_path, report_markdown(out).as_bytes())?;
    Ok(vec![json_path, md_path])
}

//! `granular analyze`: every exponent of the paper from a run directory.

use granular_analysis::estimate::{Status, Verdict};
use granular_analysis::output::AnalysisOutput;
use granular_api::analyze::AnalyzePlan;
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// The run directory.
    pub dir: PathBuf,
}

pub fn exec(a: Args) -> anyhow::Result<()> {
    execute(&AnalyzePlan { dir: a.dir }).map(|_| ())
}

/// Analyses, prints the exponents and says where the outputs are (also `reproduce`'s
/// second step).
pub fn execute(plan: &AnalyzePlan) -> anyhow::Result<AnalysisOutput> {
    let out = plan.exec(&|line| errln!("{line}"))?;
    for w in &out.warnings {
        errln!("granular: warning: {w}");
    }
    print_rows(&out);
    let [json, report] = plan.outputs();
    outln!("wrote {} and {}", json.display(), report.display());
    Ok(out)
}

fn fmt(v: Option<f64>) -> String {
    v.map_or_else(|| "-".into(), |x| format!("{x:.4}"))
}

fn print_rows(out: &AnalysisOutput) {
    outln!(
        "{:<26} {:>10} {:>10} {:>10}  {:<17} {:<22} range / reason",
        "quantity",
        "estimate",
        "error",
        "paper",
        "status",
        "vs paper"
    );
    for r in &out.rows {
        let what = match (&r.reason, r.status) {
            (Some(reason), s) if s != Status::Ok => reason.clone(),
            _ => r.fit_range.clone(),
        };
        let what: String = what.chars().take(90).collect();
        let verdict = r.verdict.as_ref().map_or_else(
            || "-".to_string(),
            |v| match v {
                Verdict::Agrees { sigma } => format!("agrees ({:.1} sigma)", sigma.abs()),
                Verdict::Disagrees { sigma } => format!("DISAGREES ({:.1} sigma)", sigma.abs()),
                Verdict::NotTestable { .. } => "not testable".to_string(),
                Verdict::DisagreesLikeSticky { sigma, .. } => {
                    format!("DISAGREES like sticky ({:.1} sigma)", sigma.abs())
                }
                Verdict::DisagreesMostlyLikeSticky { sigma, .. } => {
                    format!("DISAGREES mostly like sticky ({:.1} sigma)", sigma.abs())
                }
                Verdict::Holds { .. } => "holds".to_string(),
                Verdict::Fails { .. } => "DOES NOT HOLD".to_string(),
            },
        );
        outln!(
            "{:<26} {:>10} {:>10} {:>10}  {:<17} {:<22} {}",
            r.symbol,
            fmt(r.value),
            fmt(r.uncertainty),
            fmt(r.paper_value),
            r.status.label(),
            verdict,
            what
        );
    }
}

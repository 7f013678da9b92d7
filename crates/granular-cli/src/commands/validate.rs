//! `granular validate`: the validation suite against exact results, as a table.

use crate::flags::ThreadsArgs;
use granular_api::Error;
use granular_api::progress::Bar;
use granular_api::validate::{ValidatePlan, ValidateRequest};
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// The fast tier (small systems, loose tolerances) instead of the full one.
    #[arg(long)]
    pub fast: bool,
    /// Output directory for the validation runs; default: runs/validate-{UTC time}.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    #[command(flatten)]
    pub threads: ThreadsArgs,
    /// One JSON object on stdout instead of the table.
    #[arg(long)]
    pub json: bool,
}

pub fn exec(a: Args) -> anyhow::Result<()> {
    let plan = ValidatePlan::resolve(ValidateRequest {
        fast: a.fast,
        out: a.out,
        threads: a.threads.threads,
    })?;
    errln!(
        "granular: validation ({} tier) into {}",
        plan.tier_name(),
        plan.out.display()
    );
    let cancel = super::run::stop_flag();
    let bar = Bar::new(String::new());
    let mut current = String::new();
    let report = match plan.exec(&cancel, &bar, &mut |name| {
        errln!("granular: validation study '{name}'");
        current = name.to_string();
    }) {
        Ok(report) => report,
        Err(Error::Cancelled) => {
            return Err(anyhow::anyhow!(Error::Cancelled).context(format!(
                "validation interrupted in '{current}': no report written; its runs so far are in {}; run it again with a new --out",
                plan.out.display()
            )));
        }
        Err(e) => return Err(e.into()),
    };
    if a.json {
        outln!("{}", serde_json::to_string(&report)?);
    } else {
        out!("{}", report.to_markdown());
        let failed = report.checks.iter().filter(|c| !c.passed).count();
        outln!(
            "{} checks, {} failed; written to {}",
            report.checks.len(),
            failed,
            plan.out.join("validation.md").display()
        );
    }
    Ok(plan.verdict(&report)?)
}

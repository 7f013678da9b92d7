//! `granular validate`: the validation suite against exact results, as a table.

use crate::cli::ValidateArgs;
use crate::commands::program;
use crate::failure::input;
use crate::progress::Bar;
use granular_ensemble::rundir::write_atomic;
use granular_validate::Tier;
use std::path::PathBuf;
use std::sync::atomic::AtomicBool;

pub fn run(a: ValidateArgs) -> anyhow::Result<()> {
    let tier = if a.fast { Tier::Fast } else { Tier::Full };
    let threads = match a.threads {
        Some(0) => return Err(input("--threads 0: need at least 1")),
        Some(t) => t,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    let out = a.out.unwrap_or_else(|| {
        let stamp: String = granular_ensemble::rundir::now_rfc3339()
            .chars()
            .filter(char::is_ascii_digit)
            .collect();
        PathBuf::from("runs").join(format!("validate-{stamp}"))
    });
    if out.exists() {
        return Err(input(format!(
            "{} exists: choose a new --out directory",
            out.display()
        )));
    }
    std::fs::create_dir_all(&out).map_err(|e| input(format!("{}: {e}", out.display())))?;
    eprintln!(
        "granular: validation ({} tier) into {}",
        if a.fast { "fast" } else { "full" },
        out.display()
    );
    let cancel = AtomicBool::new(false);
    let bar = Bar::new(String::new());
    let report = granular_validate::run(tier, &out, threads, &program(), &cancel, &bar, |name| {
        eprintln!("granular: validation study '{name}'");
    })?;
    let md = format!(
        "# Validation ({} tier)\n\nRun by granular {} ({}) in {:.0} s.\n\n{}",
        if a.fast { "fast" } else { "full" },
        env!("CARGO_PKG_VERSION"),
        env!("GRANULAR_GIT_REVISION"),
        report.seconds,
        report.to_markdown()
    );
    write_atomic(&out.join("validation.md"), md.as_bytes())?;
    write_atomic(
        &out.join("validation.json"),
        serde_json::to_string_pretty(&report)?.as_bytes(),
    )?;
    if a.json {
        println!("{}", serde_json::to_string(&report)?);
    } else {
        print!("{}", report.to_markdown());
        let failed = report.checks.iter().filter(|c| !c.passed).count();
        println!(
            "{} checks, {} failed; written to {}",
            report.checks.len(),
            failed,
            out.join("validation.md").display()
        );
    }
    if report.passed() {
        Ok(())
    } else {
        Err(anyhow::anyhow!(
            "validation failed: see {}",
            out.join("validation.md").display()
        ))
    }
}

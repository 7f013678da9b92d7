//! `validate`: the validation studies against exact results (sticky gas, Haff's law,
//! the inelastic gas in its sticky regime), with `validation.md` and `validation.json`.

use crate::error::{Error, failed, input};
use crate::program;
use granular_ensemble::pool::Progress;
use granular_ensemble::rundir::write_atomic;
use granular_validate::{Report, Tier};
use std::path::PathBuf;
use std::sync::atomic::AtomicBool;

/// What a front end was asked to validate, before any check.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct ValidateRequest {
    /// The fast tier (small systems, loose tolerances) instead of the full one.
    pub fast: bool,
    /// Output directory (must not exist); default: `runs/validate-<UTC time>`.
    pub out: Option<PathBuf>,
    /// Worker threads; default: every available core.
    pub threads: Option<usize>,
}

/// A checked validation.
#[derive(Debug, Clone)]
pub struct ValidatePlan {
    /// Which tier.
    pub tier: Tier,
    /// The new directory for its runs and reports.
    pub out: PathBuf,
    /// Worker threads.
    pub threads: usize,
}

impl ValidatePlan {
    /// Checks the request; the output directory must not exist.
    pub fn resolve(req: ValidateRequest) -> Result<Self, Error> {
        let tier = if req.fast { Tier::Fast } else { Tier::Full };
        let threads = crate::threads(req.threads)?;
        let out = req.out.unwrap_or_else(|| {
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
        Ok(ValidatePlan { tier, out, threads })
    }

    /// The tier's name, `fast` or `full`.
    #[must_use]
    pub fn tier_name(&self) -> &'static str {
        match self.tier {
            Tier::Fast => "fast",
            Tier::Full => "full",
        }
    }

    /// Runs every study of the tier under `out`, writes `validation.md` and
    /// `validation.json` there and returns the report (whether or not every check
    /// passed: see [`ValidatePlan::verdict`]). `on_study` hears each study's name as it
    /// starts. Once `cancel` is set, the study under way saves what it finished and
    /// stops, and the validation ends with [`Error::Cancelled`], writing no report.
    pub fn exec(
        &self,
        cancel: &AtomicBool,
        progress: &dyn Progress,
        on_study: &mut dyn FnMut(&str),
    ) -> Result<Report, Error> {
        std::fs::create_dir_all(&self.out)
            .map_err(|e| input(format!("{}: {e}", self.out.display())))?;
        let p = program();
        let report = granular_validate::run(
            self.tier,
            &self.out,
            self.threads,
            &p,
            cancel,
            progress,
            |name| on_study(name),
        )
        .map_err(|e| match e {
            granular_validate::ValidateError::Interrupted { .. } => Error::Cancelled,
            e => Error::Failed(Box::new(e)),
        })?;
        let md = format!(
            "# Validation ({} tier)\n\nRun by granular {} ({}) in {:.0} s.\n\n{}",
            self.tier_name(),
            p.version,
            p.git_revision,
            report.seconds,
            report.to_markdown()
        );
        let write = |name: &str, bytes: &[u8]| {
            write_atomic(&self.out.join(name), bytes).map_err(|e| Error::Failed(Box::new(e)))
        };
        write("validation.md", md.as_bytes())?;
        let json = serde_json::to_string_pretty(&report).map_err(|e| Error::Failed(Box::new(e)))?;
        write("validation.json", json.as_bytes())?;
        Ok(report)
    }

    /// `Ok` when every check passed, otherwise a failure that points at the report.
    pub fn verdict(&self, report: &Report) -> Result<(), Error> {
        if report.passed() {
            Ok(())
        } else {
            Err(failed(format!(
                "validation failed: see {}",
                self.out.join("validation.md").display()
            )))
        }
    }
}

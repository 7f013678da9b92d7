//! Analysis of a granular run directory: typed series, power-law fits, data-collapse
//! exponents with jackknife (or fit-based) errors, the report and the paper's figures.
//!
//! The pipeline, in module order:
//!
//! 1. [`data`]: `DIR/manifest.json` and `DIR/tables/<case>/*.csv` -> [`data::StudyData`].
//! 2. [`fit`] and [`collapse`]: weighted power-law fits with an automatic fit-range
//!    rule; the collapse-quality measure and its minimisation.
//! 3. [`estimate`]: every exponent of SPEC §4 from a `StudyData` ([`estimate::estimate_all`]).
//! 4. [`jackknife`]: the same estimates on delete-one-block replicas -> uncertainties.
//! 5. [`output`]: `analysis.json` and `report.md`; [`figures`]: the paper's nine figures
//!    and the energy figure, PNG and SVG.
//!
//! Entry points for the command line: [`analyze_run`] (`granular analyze DIR`) and
//! [`draw_figures`] (`granular figures DIR`).
//!
//! The exact sticky-gas results are computed in [`theory`] (Airy functions, FMP's
//! scaling function); the figures reach them through [`exact`].

pub mod collapse;
pub mod data;
pub mod error;
pub mod estimate;
pub mod exact;
pub mod figures;
pub mod fit;
pub mod jackknife;
pub mod output;
pub mod paper;
pub mod theory;

use std::path::{Path, PathBuf};

pub use data::StudyData;
pub use error::AnalysisError;
pub use estimate::{AnalysisConfig, Estimate, Estimates, estimate_all};
pub use jackknife::{Uncertainties, jackknife};
pub use output::AnalysisOutput;

/// Jackknife replicas for [`analyze_run`].
#[derive(Debug, Clone, Copy)]
pub enum Replicas<'a> {
    /// Replica directories, each with the run-directory layout
    /// (`<replica>/tables/<case>/*.csv`), replica `g` = block `g` left out.
    Dirs(&'a [PathBuf]),
    /// Replicas already loaded.
    Data(&'a [StudyData]),
}

/// `granular analyze DIR`: loads the run directory, estimates every exponent (with
/// jackknife errors when `replicas` are given, fit-based errors otherwise), and writes
/// `DIR/analysis.json` and `DIR/report.md` atomically. Returns what it wrote.
///
/// Errors: unreadable or malformed manifest or table files, a run directory without
/// cases, an unwritable directory. Thin data are not errors: the affected estimates
/// carry a reason instead of a value.
pub fn analyze_run(
    dir: &Path,
    replicas: Option<Replicas<'_>>,
) -> Result<AnalysisOutput, AnalysisError> {
    analyze_run_with(dir, replicas, &AnalysisConfig::default())
}

/// [`analyze_run`] with a configuration.
pub fn analyze_run_with(
    dir: &Path,
    replicas: Option<Replicas<'_>>,
    cfg: &AnalysisConfig,
) -> Result<AnalysisOutput, AnalysisError> {
    let (full, _) = data::load_study(dir)?;
    let loaded;
    let reps: &[StudyData] = match replicas {
        None => &[],
        Some(Replicas::Data(d)) => d,
        Some(Replicas::Dirs(dirs)) => {
            loaded = data::load_replicas(dirs)?;
            &loaded
        }
    };
    for (i, r) in reps.iter().enumerate() {
        for c in &full.cases {
            if r.case(&c.name).is_none() {
                return Err(AnalysisError::Replica {
                    index: i,
                    message: format!("case '{}' is missing", c.name),
                });
            }
        }
    }
    let (est, unc) = jackknife::jackknife_with(&full, reps, cfg);
    let out = output::assemble(dir, &full, &est, &unc);
    output::write_outputs(dir, &out)?;
    Ok(out)
}

/// `granular figures DIR`: loads the run directory, estimates the exponents the
/// figures draw as lines, and writes `DIR/figures/<name>.png` and `.svg` for each
/// figure of [`figures::FIGURE_NAMES`]. Returns the files written. A panel whose data
/// are missing says so inside the figure instead of failing.
pub fn draw_figures(dir: &Path) -> Result<Vec<PathBuf>, AnalysisError> {
    let (data, _) = data::load_study(dir)?;
    let est = estimate_all(&data);
    figures::draw_all(&data, &est, &dir.join("figures"))
}

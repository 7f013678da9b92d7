//! `analyze` and `figures`: a run directory's exponents with jackknife errors over its
//! blocks of realizations (`analysis.json`, `report.md`), and the paper's figures.

use crate::error::{Error, input};
use granular_analysis::output::AnalysisOutput;
use granular_analysis::{AnalysisConfig, Dataset};
use granular_ensemble::rundir::RunDir;
use std::path::PathBuf;

/// Analyse a run directory.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct AnalyzePlan {
    /// The run directory.
    pub dir: PathBuf,
}

/// Draw a run directory's figures.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FiguresPlan {
    /// The run directory.
    pub dir: PathBuf,
}

impl AnalyzePlan {
    /// Estimates every exponent (with jackknife errors over the run's blocks when it
    /// has at least two) and writes `analysis.json` and `report.md` into the run
    /// directory. `note` receives one line saying what is analysed, when it starts.
    pub fn exec(&self, note: &dyn Fn(&str)) -> Result<AnalysisOutput, Error> {
        if !self.dir.exists() {
            return Err(input(format!("{} does not exist", self.dir.display())));
        }
        let set = Dataset::open(&self.dir)?;
        let replicas = if set.replica_count() >= 2 {
            set.replica_count()
        } else {
            0
        };
        note(&format!(
            "granular: analysing {} ({} case(s), {} jackknife replicas)",
            self.dir.display(),
            set.data.cases.len(),
            replicas
        ));
        Ok(granular_analysis::analyze_loaded(
            &set,
            &AnalysisConfig::default(),
        )?)
    }

    /// The files [`AnalyzePlan::exec`] writes.
    #[must_use]
    pub fn outputs(&self) -> [PathBuf; 2] {
        [self.dir.join("analysis.json"), self.dir.join("report.md")]
    }
}

impl FiguresPlan {
    /// Draws the paper's figures and the energy figure into `DIR/figures/` (PNG and
    /// SVG) and returns the files written.
    pub fn exec(&self) -> Result<Vec<PathBuf>, Error> {
        if !RunDir::is_run(&self.dir) {
            return Err(input(format!(
                "{} is not a run directory (no readable manifest.json)",
                self.dir.display()
            )));
        }
        Ok(granular_analysis::draw_figures(&self.dir)?)
    }

    /// What a reader of the figures must know about the run (see
    /// [`AnalysisOutput::warnings`]): a run that is not complete, cases with too few
    /// realizations for some panels.
    pub fn warnings(&self) -> Result<Vec<String>, Error> {
        let set = Dataset::open(&self.dir)?;
        Ok(granular_analysis::output::run_warnings(
            &set,
            &AnalysisConfig::default(),
        ))
    }

    /// Where the figures go.
    #[must_use]
    pub fn folder(&self) -> PathBuf {
        self.dir.join("figures")
    }
}

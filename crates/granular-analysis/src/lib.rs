//! Analysis of a granular run directory: typed series, power-law fits, data-collapse
//! exponents with jackknife (or fit-based) errors, the report and the paper's figures.
//!
//! The pipeline, in module order:
//!
//! 1. [`data`]: `DIR/manifest.json` and `DIR/tables/<case>/*.csv` -> [`data::StudyData`].
//! 2. [`regime`]: where each scaling form holds (transient `t_c`, crossover `t1`,
//!    fragmenting sizes `m*`), located by stated rules.
//! 3. [`fit`] and [`collapse`]: weighted power-law fits with an automatic fit-range
//!    rule; the collapse-quality measure and its minimisation.
//! 4. [`estimate`]: every exponent of SPEC §4 from a `StudyData` ([`estimate::estimate_all`]).
//! 5. [`jackknife`](mod@jackknife): the same estimates on delete-one-block replicas -> uncertainties.
//! 6. [`output`]: `analysis.json` and `report.md`; [`figures`]: the paper's nine figures
//!    and the energy figure, PNG and SVG.
//!
//! Entry points for the command line: [`analyze_dir`] (`granular analyze DIR`: the run
//! directory loaded by [`run::RunData`], with jackknife replicas from its accumulator
//! states) and [`draw_figures`] (`granular figures DIR`).
//!
//! The exact sticky-gas results are computed in [`theory`] (Airy functions, FMP's
//! scaling function); the figures reach them through [`exact`].

pub mod collapse;
pub mod correlations;
pub mod data;
pub mod error;
pub mod estimate;
pub mod exact;
pub mod family;
pub mod figures;
pub mod fit;
pub mod jackknife;
pub mod output;
pub mod paper;
pub mod regime;
pub mod run;
pub mod series;
pub mod theory;

use std::path::{Path, PathBuf};

pub use data::StudyData;
pub use error::AnalysisError;
pub use estimate::{AnalysisConfig, Estimate, Estimates, estimate_all};
pub use jackknife::{Uncertainties, jackknife};
pub use output::AnalysisOutput;
pub use run::RunData;

/// Jackknife replicas for [`analyze_run`].
#[derive(Clone, Copy)]
pub enum Replicas<'a> {
    /// Replica directories, each with the run-directory layout
    /// (`<replica>/tables/<case>/*.csv`), replica `g` = block `g` left out.
    Dirs(&'a [PathBuf]),
    /// Replicas already loaded.
    Data(&'a [StudyData]),
    /// `count` replicas made one at a time by `make(g)` (only one is in memory at once).
    Generated {
        /// Number of replicas.
        count: usize,
        /// Builds replica `g`.
        make: &'a dyn Fn(usize) -> Result<StudyData, AnalysisError>,
    },
}

impl std::fmt::Debug for Replicas<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Replicas::Dirs(d) => f.debug_tuple("Dirs").field(d).finish(),
            Replicas::Data(d) => write!(f, "Data({} replicas)", d.len()),
            Replicas::Generated { count, .. } => write!(f, "Generated({count} replicas)"),
        }
    }
}

/// `granular analyze DIR`: loads the run directory, estimates every exponent (with
/// jackknife errors when `replicas` are given, fit-based errors otherwise), and writes
/// `DIR/analysis.json` and `DIR/report.md` atomically (and the same under
/// `DIR/families/<key>/` for each family when the study has several, see [`family`]).
/// Returns what it wrote for the whole study.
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
    let (full, manifest) = data::load_study(dir)?;
    analyze_data(dir, &full, manifest.as_ref(), replicas, cfg)
}

/// `granular analyze DIR`: loads the run directory with [`RunData::open`] (from its
/// accumulator states when it has them, so an unfinished run is analysed from its
/// last checkpoint), estimates every exponent with jackknife errors from the replicas
/// of its blocks (fit-based errors without states), and writes `DIR/analysis.json`
/// and `DIR/report.md` atomically.
pub fn analyze_dir(dir: &Path) -> Result<AnalysisOutput, AnalysisError> {
    analyze_loaded(&RunData::open(dir)?, &AnalysisConfig::default())
}

/// [`analyze_dir`] on a run directory already loaded, with a configuration.
pub fn analyze_loaded(
    run: &RunData,
    cfg: &AnalysisConfig,
) -> Result<AnalysisOutput, AnalysisError> {
    let make = |k: usize| run.replica(k);
    let replicas = (run.replica_count() >= 2).then_some(Replicas::Generated {
        count: run.replica_count(),
        make: &make,
    });
    analyze_data(&run.dir, &run.data, run.manifest.as_ref(), replicas, cfg)
}

fn analyze_data(
    dir: &Path,
    full: &StudyData,
    manifest: Option<&data::ManifestInfo>,
    replicas: Option<Replicas<'_>>,
    cfg: &AnalysisConfig,
) -> Result<AnalysisOutput, AnalysisError> {
    let est = estimate::estimate_with(full, cfg);
    let check = |i: usize, r: &StudyData| -> Result<(), AnalysisError> {
        match full.cases.iter().find(|c| r.case(&c.name).is_none()) {
            Some(c) => Err(AnalysisError::Replica {
                index: i,
                message: format!("case '{}' is missing", c.name),
            }),
            None => Ok(()),
        }
    };
    // with several families (soft contacts at several chi, say), each is also analysed
    // on its own; every replica is made once and serves them all
    let fams = family::families(full);
    let fams = if fams.len() > 1 { fams } else { Vec::new() };
    let fam_full: Vec<StudyData> = fams
        .iter()
        .map(|f| family::subset(full, &f.cases))
        .collect();
    let fam_est: Vec<Estimates> = fam_full
        .iter()
        .map(|d| estimate::estimate_with(d, cfg))
        .collect();
    let mut reps = Vec::new();
    let mut fam_reps: Vec<Vec<_>> = fams.iter().map(|_| Vec::new()).collect();
    let mut each = |r: &StudyData| {
        reps.push(est.selection.replay(r, cfg));
        for (k, f) in fams.iter().enumerate() {
            let sub = family::subset(r, &f.cases);
            fam_reps[k].push(fam_est[k].selection.replay(&sub, cfg));
        }
    };
    match replicas {
        None => {}
        Some(Replicas::Data(d)) => {
            for (i, r) in d.iter().enumerate() {
                check(i, r)?;
                each(r);
            }
        }
        Some(Replicas::Dirs(dirs)) => {
            for (i, r) in data::load_replicas(dirs)?.iter().enumerate() {
                check(i, r)?;
                each(r);
            }
        }
        Some(Replicas::Generated { count, make }) => {
            for g in 0..count {
                let r = make(g)?;
                check(g, &r)?;
                each(&r);
            }
        }
    }
    for (k, f) in fams.iter().enumerate() {
        let syst = estimate::systematic::systematics(&fam_full[k], cfg, &fam_est[k]);
        let (e, u) = jackknife::combine(fam_est[k].clone(), &fam_reps[k]);
        let out = output::assemble(dir, &fam_full[k], manifest, &e, &u, &syst);
        let fdir = dir.join("families").join(&f.key);
        std::fs::create_dir_all(&fdir).map_err(|e| AnalysisError::io(&fdir, e))?;
        output::write_outputs(&fdir, &out)?;
    }
    let syst = estimate::systematic::systematics(full, cfg, &est);
    let (est, unc) = jackknife::combine(est, &reps);
    let out = output::assemble(dir, full, manifest, &est, &unc, &syst);
    output::write_outputs(dir, &out)?;
    Ok(out)
}

/// `granular figures DIR`: loads the run directory, estimates the exponents the
/// figures draw as lines, and writes `DIR/figures/<name>.png` and `.svg` for each
/// figure of [`figures::catalog`] (and the same under `DIR/families/<key>/figures/`
/// for each family when the study has several, see [`family`]). Returns the files
/// written. A panel whose data are missing says so inside the figure instead of
/// failing.
pub fn draw_figures(dir: &Path) -> Result<Vec<PathBuf>, AnalysisError> {
    let run = RunData::open(dir)?;
    let data = &run.data;
    let est = estimate_all(data);
    let mut files = figures::draw_all(data, &est, &dir.join("figures"))?;
    let fams = family::families(data);
    if fams.len() > 1 {
        for f in &fams {
            let sub = family::subset(data, &f.cases);
            let est = estimate_all(&sub);
            let fdir = dir.join("families").join(&f.key).join("figures");
            files.extend(figures::draw_all(&sub, &est, &fdir)?);
        }
    }
    Ok(files)
}

//! Analysis of a granular run directory: typed series, power-law fits, data-collapse
//! exponents with jackknife (or fit-based) errors, the report and the paper's figures.
//!
//! # Layers
//!
//! The crate is a pipeline of layers, each a folder; a module imports only from its own
//! layer or the layers below it (a unit test reads every `crate::` path of the sources
//! and fails on an upward one):
//!
//! | layer | folders | what |
//! | --- | --- | --- |
//! | 0 | [`theory`] (and [`error`]) | exact sticky-gas results (Airy functions, FMP's `f(z)`, constants) |
//! | 1 | [`data`] | a run directory read into typed tables ([`data::Dataset`], [`StudyData`]), families of cases, numbers as text |
//! | 2 | [`fit`], [`collapse`] | weighted power-law fits with a fit-range rule, the Porod measurements; the collapse measure and its minimisers |
//! | 3 | [`regime`] | the analysis's knobs ([`AnalysisConfig`]), series selection, and the rules that locate each regime (`t_c`, `t1`, `m*`, ...) |
//! | 4 | [`estimate`] | every exponent of SPEC §4 inside its regime, with its status; jackknife uncertainties and systematic errors |
//! | 5 | [`figures`], [`output`] | the paper's figures (PNG, SVG); `analysis.json` and `report.md` |
//!
//! Entry points for the command line: [`analyze_dir`] (`granular analyze DIR`: the run
//! directory read by [`data::Dataset`], with jackknife replicas from its accumulator
//! states) and [`draw_figures`] (`granular figures DIR`).

pub mod collapse;
pub mod data;
pub mod error;
pub mod estimate;
pub mod figures;
pub mod fit;
pub mod output;
pub mod regime;
pub mod theory;

#[cfg(test)]
mod layers;

use std::path::PathBuf;

pub use data::{Dataset, StudyData};
pub use error::AnalysisError;
pub use estimate::jackknife::Uncertainties;
pub use estimate::{Estimate, Estimates, estimate_all};
pub use output::AnalysisOutput;
pub use regime::AnalysisConfig;

use data::families;

/// The jackknife replicas of an analysis.
#[derive(Clone, Copy)]
pub enum Replicas<'a> {
    /// None: fit-based errors.
    None,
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
            Replicas::None => f.write_str("None"),
            Replicas::Data(d) => write!(f, "Data({} replicas)", d.len()),
            Replicas::Generated { count, .. } => write!(f, "Generated({count} replicas)"),
        }
    }
}

impl Replicas<'_> {
    /// Calls `each(g, replica)` for every replica, in order.
    fn for_each(
        self,
        mut each: impl FnMut(usize, &StudyData) -> Result<(), AnalysisError>,
    ) -> Result<(), AnalysisError> {
        match self {
            Replicas::None => Ok(()),
            Replicas::Data(d) => d.iter().enumerate().try_for_each(|(g, r)| each(g, r)),
            Replicas::Generated { count, make } => (0..count).try_for_each(|g| each(g, &make(g)?)),
        }
    }
}

/// `granular analyze DIR`: reads the run directory with [`Dataset::open`] (from its
/// accumulator states when it has them, so an unfinished run is analysed from its last
/// checkpoint), estimates every exponent with jackknife errors from the replicas of
/// its blocks (fit-based errors without states), and writes `DIR/analysis.json` and
/// `DIR/report.md` atomically.
pub fn analyze_dir(dir: &std::path::Path) -> Result<AnalysisOutput, AnalysisError> {
    analyze_loaded(&Dataset::open(dir)?, &AnalysisConfig::default())
}

/// [`analyze_dir`] on a run directory already read, with a configuration.
pub fn analyze_loaded(
    set: &Dataset,
    cfg: &AnalysisConfig,
) -> Result<AnalysisOutput, AnalysisError> {
    // the coarse-graining variants enter the systematic errors on the full data only
    let make = |k: usize| set.nominal_replica(k);
    let replicas = if set.replica_count() >= 2 {
        Replicas::Generated {
            count: set.replica_count(),
            make: &make,
        }
    } else {
        Replicas::None
    };
    analyze(set, &set.data, replicas, cfg)
}

/// Estimates every exponent of `full` (the tables of the run `set`, or any data of
/// its cases) with jackknife errors from `replicas` (fit-based errors without), and
/// writes `analysis.json` and `report.md` into the run directory (and the same under
/// `DIR/families/<key>/` for each family when the study has several, see
/// [`data::families`]). Returns what it wrote for the whole study.
///
/// Errors: a replica without a case of `full`, an unwritable directory. Thin data are
/// not errors: the affected estimates carry a reason instead of a value.
pub fn analyze(
    set: &Dataset,
    full: &StudyData,
    replicas: Replicas<'_>,
    cfg: &AnalysisConfig,
) -> Result<AnalysisOutput, AnalysisError> {
    let dir = set.dir();
    let est = estimate::estimate_with(full, cfg);
    // with several families (soft contacts at several chi, say), each is also analysed
    // on its own; every replica is made once and serves them all
    let fams = families::families(full);
    let fams = if fams.len() > 1 { fams } else { Vec::new() };
    let fam_full: Vec<StudyData> = fams
        .iter()
        .map(|f| families::subset_family(full, f))
        .collect();
    let fam_est: Vec<Estimates> = fam_full
        .iter()
        .map(|d| estimate::estimate_with(d, cfg))
        .collect();
    let mut reps = Vec::new();
    let mut fam_reps: Vec<Vec<_>> = fams.iter().map(|_| Vec::new()).collect();
    replicas.for_each(|g, r| {
        if let Some(c) = full.cases.iter().find(|c| r.case(&c.name).is_none()) {
            return Err(AnalysisError::Replica {
                index: g,
                message: format!("case '{}' is missing", c.name),
            });
        }
        reps.push(est.selection.replay(r, cfg));
        for (k, f) in fams.iter().enumerate() {
            let sub = families::subset_family(r, f);
            fam_reps[k].push(fam_est[k].selection.replay(&sub, cfg));
        }
        Ok(())
    })?;
    let mut fam_outs = Vec::with_capacity(fams.len());
    for (k, f) in fams.iter().enumerate() {
        let syst = estimate::systematic::systematics(&fam_full[k], cfg, &fam_est[k]);
        let (e, u) = estimate::jackknife::combine(fam_est[k].clone(), &fam_reps[k]);
        let out = output::assemble(&set.run, &fam_full[k], &e, &u, &syst);
        let fdir = dir.join("families").join(&f.key);
        std::fs::create_dir_all(&fdir).map_err(|e| AnalysisError::io(&fdir, e))?;
        output::write_outputs(&fdir, &out)?;
        fam_outs.push(out);
    }
    let syst = estimate::systematic::systematics(full, cfg, &est);
    let (est, unc) = estimate::jackknife::combine(est, &reps);
    let mut out = output::assemble(&set.run, full, &est, &unc, &syst);
    // the families side by side: one place reads every family's estimates
    let results: Vec<output::across::FamilyResult<'_>> = (fams.iter().zip(&fam_full))
        .zip(&fam_outs)
        .map(|((family, data), out)| output::across::FamilyResult { family, data, out })
        .collect();
    out.across = output::across::compare(&results);
    output::write_outputs(dir, &out)?;
    Ok(out)
}

/// `granular figures DIR`: reads the run directory, estimates the exponents the
/// figures draw as lines, and writes `DIR/figures/<name>.png` and `.svg` for each
/// figure of [`figures::catalog`] (and the same under `DIR/families/<key>/figures/`
/// for each family when the study has several, see [`data::families`]). Returns the
/// files written. A panel whose data are missing says so inside the figure instead of
/// failing.
pub fn draw_figures(dir: &std::path::Path) -> Result<Vec<PathBuf>, AnalysisError> {
    let set = Dataset::open(dir)?;
    let data = &set.data;
    let est = estimate_all(data);
    let mut files = figures::draw_all(data, &est, &dir.join("figures"))?;
    let fams = families::families(data);
    if fams.len() > 1 {
        for f in &fams {
            let sub = families::subset_family(data, f);
            let est = estimate_all(&sub);
            let fdir = dir.join("families").join(&f.key).join("figures");
            files.extend(figures::draw_all(&sub, &est, &fdir)?);
        }
    }
    Ok(files)
}

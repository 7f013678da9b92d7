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
use rayon::prelude::*;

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
        .par_iter()
        .map(|d| estimate::estimate_with(d, cfg))
        .collect();
    let master = estimate::fragmentation::master::master_equation(full);
    let mut master_reps = Vec::new();
    let mut reps = Vec::new();
    let mut fam_reps: Vec<Vec<_>> = fams.iter().map(|_| Vec::new()).collect();
    replicas.for_each(|g, r| {
        if let Some(c) = full.cases.iter().find(|c| r.case(&c.name).is_none()) {
            return Err(AnalysisError::Replica {
                index: g,
                message: format!("case '{}' is missing", c.name),
            });
        }
        // the replays of one replica are independent: in parallel, kept in order
        let ((rep, master_rep), fam_rep) = rayon::join(
            || {
                rayon::join(
                    || est.selection.replay(r, cfg),
                    || master.as_ref().map(|m| m.replay(r)),
                )
            },
            || {
                (fams.par_iter().zip(fam_est.par_iter()))
                    .map(|(f, e)| e.selection.replay(&families::subset_family(r, f), cfg))
                    .collect::<Vec<_>>()
            },
        );
        reps.push(rep);
        master_reps.extend(master_rep);
        for (k, rep) in fam_rep.into_iter().enumerate() {
            fam_reps[k].push(rep);
        }
        Ok(())
    })?;
    // the systematic errors (a pass per alternative rule and variant) of the whole
    // study and of every family, in parallel
    let (syst, fam_syst) = rayon::join(
        || estimate::systematic::systematics(full, cfg, &est),
        || {
            (fam_full.par_iter().zip(fam_est.par_iter()))
                .map(|(d, e)| estimate::systematic::systematics(d, cfg, e))
                .collect::<Vec<_>>()
        },
    );
    let mut fam_outs = Vec::with_capacity(fams.len());
    for (k, (f, syst)) in fams.iter().zip(fam_syst).enumerate() {
        let (e, u) = estimate::jackknife::combine(fam_est[k].clone(), &fam_reps[k]);
        let out = output::assemble(&set.run, &fam_full[k], &e, &u, &syst);
        let fdir = dir.join("families").join(&f.key);
        std::fs::create_dir_all(&fdir).map_err(|e| AnalysisError::io(&fdir, e))?;
        output::write_outputs(&fdir, &out)?;
        fam_outs.push(out);
    }
    let (est, unc) = estimate::jackknife::combine(est, &reps);
    let mut out = output::assemble(&set.run, full, &est, &unc, &syst);
    out.master_equation = master.map(|m| m.with_errors(&master_reps));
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

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use granular_ensemble::config::Config;
    use granular_ensemble::driver::{Launch, run_new};
    use granular_ensemble::pool::Silent;
    use granular_ensemble::study::{ProgramInfo, Study};

    /// A study of two sizes: one family per N, each analysed with the sticky case of
    /// its N, and the top-level output compares them with the values the families'
    /// own files hold.
    #[test]
    fn families_of_two_sizes_are_analysed_apart_and_compared() {
        let text = "version = 1\n[system]\nn = [300, 600]\n[dynamics]\nlaw = \"step\"\nr0 = 0.1\n\
                    delta = [0.01, 0.02]\nsticky_control = true\n[ensemble]\nrealizations = 12\n\
                    seed = 3\nblocks = 3\n[observe]\ndt = 1.0\n\
                    times = { kind = \"powers_of_two\", t_max = 64, per_octave = 2 }\n";
        let program = ProgramInfo {
            name: "granular".into(),
            version: "0".into(),
            git_revision: "unknown".into(),
            build: "test".into(),
            toolchain: String::new(),
        };
        let study = Study::new(&Config::from_toml(text, "t.toml").unwrap(), program).unwrap();
        let root = tempfile::tempdir().unwrap();
        let dir = root.path().join("run");
        let cancel = std::sync::atomic::AtomicBool::new(false);
        let launch = Launch {
            threads: 1,
            shard: None,
            checkpoint: std::time::Duration::from_secs(3600),
            cancel: &cancel,
        };
        run_new(&study, &dir, &launch, &Silent).unwrap();
        let set = Dataset::open(&dir).unwrap();
        let sizes: Vec<Option<u64>> = set.data.cases.iter().map(|c| c.particles).collect();
        assert_eq!(sizes, [300, 300, 300, 600, 600, 600].map(Some));
        // the analysis runs its passes in parallel; its output does not depend on the
        // number of threads
        let pool = |n| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .unwrap()
        };
        let out = (pool(3).install(|| analyze_loaded(&set, &AnalysisConfig::default()))).unwrap();
        let one = (pool(1).install(|| analyze_loaded(&set, &AnalysisConfig::default()))).unwrap();
        assert_eq!(
            serde_json::to_string(&out).unwrap(),
            serde_json::to_string(&one).unwrap()
        );
        let across = out.across.clone().unwrap();
        assert_eq!(across.differ_in, ["N"]);
        let fams: Vec<(&str, Option<&str>)> = (across.families.iter())
            .map(|f| (f.key.as_str(), f.control.as_deref()))
            .collect();
        assert_eq!(
            fams,
            [
                ("step_r0_0.1_n_300", Some("sticky_n_300")),
                ("step_r0_0.1_n_600", Some("sticky_n_600"))
            ]
        );
        // every compared value is the family's own, as its analysis.json has it
        let mut compared = 0;
        for (k, f) in across.families.iter().enumerate() {
            let path = dir.join("families").join(&f.key).join("analysis.json");
            let own: serde_json::Value =
                serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
            let cases: Vec<&str> = own["cases"]
                .as_array()
                .unwrap()
                .iter()
                .filter_map(|c| c["name"].as_str())
                .collect();
            assert!(cases.contains(&f.control.as_deref().unwrap()), "{cases:?}");
            for row in across.rows.iter().filter(|r| !r.estimate.contains('[')) {
                let value = own["rows"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .find(|r| r["id"] == row.estimate.as_str())
                    .and_then(|r| r["value"].as_f64());
                assert_eq!(
                    row.values[k].as_ref().map(|c| c.value),
                    value,
                    "{}",
                    row.estimate
                );
                compared += usize::from(value.is_some());
            }
        }
        assert!(compared > 0, "{:?}", across.rows);
        let report = std::fs::read_to_string(dir.join("report.md")).unwrap();
        assert!(report.contains("## Across families"));
    }
}

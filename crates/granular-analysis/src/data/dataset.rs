//! [`Dataset`]: a run directory's tables with its jackknife replicas, what `granular
//! analyze`, `granular figures` and `granular validate` analyse.
//!
//! The run directory is read through the one reader of run directories,
//! [`SavedRun`]. A run written by `granular run` holds the accumulator state of every
//! case (`state/<case>.acc`); the tables are a pure function of it. When every case
//! has its state, the full tables are computed from the states, and jackknife replica
//! `k` from them with one block left out (only the blocks that hold realizations in
//! every case count). So a run still in progress, or interrupted before it wrote its
//! tables, is analysed from its last checkpoint. Without states (tables made by
//! another program in the run-directory format, say) the tables are read from
//! `tables/<case>/*.csv` and there are no replicas.
//!
//! Every case comes with the tables of each coarse-graining variant the study lists
//! (`[observe.variants]`, [`crate::data::variants`]): from the states, full and per
//! replica, or from `tables/<case>/variants/<name>/*.csv`. A study without variants
//! reads as before. Likewise every case comes with the correlation tables of each
//! further grid of the study ([`crate::data::correlations::GridData`], from the states
//! or from `tables/<case>/correlations_B<boxes>/*.csv`), in every replica too.
//!
//! ```no_run
//! use granular_analysis::data::Dataset;
//! let set = Dataset::open("runs/quick".as_ref())?;
//! println!("{} cases, {} replicas", set.data.cases.len(), set.replica_count());
//! let first = set.replica(0)?; // the tables with the first live block left out
//! # Ok::<(), granular_analysis::AnalysisError>(())
//! ```

use std::collections::BTreeMap;
use std::path::Path;

use granular_ensemble::saved::SavedRun;
use granular_ensemble::study::Study;
use granular_observe::jackknife;
use granular_observe::state::CaseState;
use granular_observe::table::Table;
use granular_observe::table_id::TableId;
use granular_observe::tables::{
    case_tables, grid_tables, replica_tables, replica_variant_tables, variant_tables,
};

use super::read::{
    case_from_files, case_from_tables, case_grids_from_files, case_variant_from_files,
    grid_from_tables,
};
use super::{StudyData, VariantTables};
use crate::error::AnalysisError;

/// A run directory read back: its full tables and, when it has accumulator states,
/// the means to build jackknife replicas.
#[derive(Debug)]
pub struct Dataset {
    /// The run directory.
    pub run: SavedRun,
    /// The full tables.
    pub data: StudyData,
    blocks: Option<Blocks>,
}

/// The accumulator states of a run.
#[derive(Debug)]
struct Blocks {
    states: Vec<CaseState>,
    /// Blocks that hold realizations in every case.
    live: Vec<usize>,
}

impl Dataset {
    /// Reads the run directory `dir`: from its accumulator states when every case has
    /// one, else from its tables. Errors: not a run directory, unreadable or malformed
    /// files.
    pub fn open(dir: &Path) -> Result<Dataset, AnalysisError> {
        let run = SavedRun::open(dir)?;
        let blocks = run.states()?.map(|states| Blocks::new(run.study(), states));
        let data = match &blocks {
            Some(b) => b.tables(run.study(), None, Variants::Read)?,
            None => {
                let mut cases = Vec::with_capacity(run.cases().len());
                for case in run.cases() {
                    let mut c = case_from_files(&run, case)?;
                    c.correlation_grids = case_grids_from_files(&run, case)?;
                    for &v in run.study().plan.variants() {
                        c.variants.extend(case_variant_from_files(&run, case, v)?);
                    }
                    cases.push(c);
                }
                study_data(run.study(), cases)
            }
        };
        Ok(Dataset { run, data, blocks })
    }

    /// The run directory.
    #[must_use]
    pub fn dir(&self) -> &Path {
        self.run.path()
    }

    /// The study the run was made from.
    #[must_use]
    pub fn study(&self) -> &Study {
        self.run.study()
    }

    /// Whether the tables come from the accumulator states (every case has one).
    #[must_use]
    pub fn has_states(&self) -> bool {
        self.blocks.is_some()
    }

    /// Number of jackknife replicas (live blocks; 0 without states).
    #[must_use]
    pub fn replica_count(&self) -> usize {
        self.blocks.as_ref().map_or(0, |b| b.live.len())
    }

    /// Replica `k` (`0 <= k < replica_count()`): every case's tables, its variants'
    /// too, with the `k`-th live block left out.
    pub fn replica(&self, k: usize) -> Result<StudyData, AnalysisError> {
        self.replica_of(k, Variants::Read)
    }

    /// Replica `k` without the variants' tables (what the jackknife of the nominal
    /// estimates needs: the variants enter the systematic errors on the full data).
    pub fn nominal_replica(&self, k: usize) -> Result<StudyData, AnalysisError> {
        self.replica_of(k, Variants::Skip)
    }

    fn replica_of(&self, k: usize, variants: Variants) -> Result<StudyData, AnalysisError> {
        let b = self.blocks.as_ref().ok_or_else(|| AnalysisError::Replica {
            index: k,
            message: "the run directory has no accumulator states".into(),
        })?;
        let g = *b.live.get(k).ok_or_else(|| AnalysisError::Replica {
            index: k,
            message: format!("only {} replicas", b.live.len()),
        })?;
        b.tables(self.study(), Some(g), variants)
    }

    /// `f` on the full data with its delete-one-block jackknife standard error
    /// (`NaN` with fewer than two replicas, or when `f` fails on a replica). The
    /// replicas are nominal ([`Self::nominal_replica`]): `f` sees the variants' tables
    /// on the full data only.
    pub fn jackknife(
        &self,
        f: impl Fn(&StudyData) -> Option<f64>,
    ) -> Result<(f64, f64), AnalysisError> {
        let full = f(&self.data).unwrap_or(f64::NAN);
        let mut reps = Vec::with_capacity(self.replica_count());
        for k in 0..self.replica_count() {
            match f(&self.nominal_replica(k)?) {
                Some(v) => reps.push(v),
                None => return Ok((full, f64::NAN)),
            }
        }
        Ok((full, jackknife::standard_error(&reps).unwrap_or(f64::NAN)))
    }
}

/// Whether the tables of the coarse-graining variants are made.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Variants {
    Read,
    Skip,
}

/// The cases with the study's transition interval, at its base times only.
fn study_data(study: &Study, cases: Vec<super::CaseData>) -> StudyData {
    let schedule = &study.schedule;
    let base: Vec<f64> = (0..schedule.len())
        .filter(|&i| schedule.is_base(i))
        .map(|i| schedule.times()[i])
        .collect();
    let mut data = StudyData {
        cases,
        dt: Some(schedule.dt()),
        schedule_dt: None,
    };
    data.keep_base_times(Some(&base));
    data
}

impl Blocks {
    fn new(study: &Study, states: Vec<CaseState>) -> Blocks {
        let live = (0..study.blocks)
            .filter(|&g| {
                states
                    .iter()
                    .all(|s| s.blocks.get(g).is_some_and(|t| t.realizations > 0))
            })
            .collect();
        Blocks { states, live }
    }

    /// Every case's tables (and its variants', unless skipped), with block `left_out`
    /// removed.
    fn tables(
        &self,
        study: &Study,
        left_out: Option<usize>,
        variants: Variants,
    ) -> Result<StudyData, AnalysisError> {
        let mut cases = Vec::with_capacity(study.cases.len());
        for (k, (case, state)) in study.cases.iter().zip(&self.states).enumerate() {
            let ctx = study.table_context(k);
            let list = match left_out {
                None => case_tables(&ctx, &state.blocks),
                Some(g) => replica_tables(&ctx, &state.blocks, g),
            };
            let tables: BTreeMap<TableId, Table> = list.into_iter().collect();
            let mut c = case_from_tables(case, &tables)?;
            for (boxes, list) in grid_tables(&ctx, &state.blocks, left_out) {
                let tables: BTreeMap<TableId, Table> = list.into_iter().collect();
                c.correlation_grids
                    .extend(grid_from_tables(case, boxes, &tables)?);
            }
            if variants == Variants::Read && !study.plan.variants().is_empty() {
                let lists = match left_out {
                    None => variant_tables(&ctx, &state.blocks),
                    Some(g) => replica_variant_tables(&ctx, &state.blocks, g),
                };
                for (name, list) in lists {
                    let Some(&variant) = study.plan.variants().iter().find(|v| v.name() == name)
                    else {
                        continue;
                    };
                    let tables: BTreeMap<TableId, Table> = list.into_iter().collect();
                    let tables = case_from_tables(case, &tables)?;
                    c.variants.push(VariantTables { variant, tables });
                }
            }
            cases.push(c);
        }
        Ok(study_data(study, cases))
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use granular_ensemble::config::Config;
    use granular_ensemble::rundir::{RunDir, Status, manifest};
    use granular_ensemble::study::ProgramInfo;

    /// A small step study with every kind of coarse-graining variant, run into `dir`.
    fn run_with_variants(dir: &Path) -> Study {
        run_text(
            dir,
            "[observe.variants]\nseparator = [2]\ndt = [2.0]\n\
             successor = [\"centre_of_mass\"]\npoint_rates = true\n",
        )
    }

    /// A small step study with `extra` after its `[observe]` section, run into `dir`.
    fn run_text(dir: &Path, extra: &str) -> Study {
        use granular_ensemble::driver::{Launch, run_new};
        use granular_ensemble::pool::Silent;
        let text = format!(
            "version = 1\n[system]\nn = 200\n[dynamics]\nlaw = \"step\"\nr0 = 0.1\n\
             delta = [0.05]\n[ensemble]\nrealizations = 4\nseed = 3\nblocks = 2\n\
             [observe]\ndt = 1.0\nboxes = 200\n\
             times = {{ kind = \"powers_of_two\", t_max = 16 }}\n{extra}"
        );
        let study = Study::new(&Config::from_toml(&text, "t.toml").unwrap(), program()).unwrap();
        let cancel = std::sync::atomic::AtomicBool::new(false);
        let launch = Launch {
            threads: 1,
            shard: None,
            checkpoint: std::time::Duration::from_secs(3600),
            cancel: &cancel,
        };
        run_new(&study, dir, &launch, &Silent).unwrap();
        study
    }

    fn program() -> ProgramInfo {
        ProgramInfo {
            name: "granular".into(),
            version: "0".into(),
            git_revision: "unknown".into(),
            build: "test".into(),
            toolchain: String::new(),
        }
    }

    /// The variants are read for every case, from the states (full data and replicas)
    /// and, the same, from `tables/<case>/variants/` without states; a study under one
    /// variant takes that variant's tables and only them.
    #[test]
    fn variants_are_read_from_states_and_files_alike() {
        let root = tempfile::tempdir().unwrap();
        let dir = root.path().join("run");
        let study = run_with_variants(&dir);
        let listed = study.plan.variants().to_vec();
        assert_eq!(listed.len(), 4);
        let set = Dataset::open(&dir).unwrap();
        assert!(set.has_states());
        assert_eq!(set.data.variants(), listed);
        let case = &set.data.cases[0];
        // tables hold NaN standard errors: compared as text
        let text = |x: &dyn std::fmt::Debug| format!("{x:?}");
        for v in &listed {
            let own = case.variant_tables(*v).unwrap();
            let under = &set.data.variant(*v).cases[0];
            let name = v.name();
            assert!(own.fragmentation.is_some(), "{name}");
            assert_eq!(
                text(&under.fragmentation),
                text(&own.fragmentation),
                "{name}"
            );
            assert_eq!(text(&under.split_binned), text(&own.split_binned), "{name}");
            assert!(
                text(&own.fragmentation) != text(&case.fragmentation),
                "{name}"
            );
            // only the separator variant has cluster tables of its own
            assert_eq!(own.sigma.is_some(), v.clusters().is_some(), "{name}");
            let sigma = if v.clusters().is_some() { own } else { case };
            assert_eq!(text(&under.sigma), text(&sigma.sigma), "{name}");
            assert_eq!(text(&under.energy), text(&case.energy), "{name}");
        }
        assert!(set.replica(0).unwrap().cases[0].variants.len() == listed.len());
        assert!(set.nominal_replica(0).unwrap().cases[0].variants.is_empty());
        // without states the same tables come from the files
        std::fs::remove_dir_all(dir.join("state")).unwrap();
        let files = Dataset::open(&dir).unwrap();
        assert!(!files.has_states());
        assert_eq!(text(&files.data.cases[0].variants), text(&case.variants));
    }

    /// The further correlation grids are read for every case, from the states (full
    /// data and replicas) and, the same, from `tables/<case>/correlations_B<boxes>/`.
    #[test]
    fn correlation_grids_are_read_from_states_and_files_alike() {
        let root = tempfile::tempdir().unwrap();
        let dir = root.path().join("run");
        run_text(&dir, "[correlations]\nboxes = [200, 100, 50]\nlags = 8\n");
        let set = Dataset::open(&dir).unwrap();
        let case = &set.data.cases[0];
        let boxes: Vec<usize> = case.correlation_grids.iter().map(|g| g.boxes).collect();
        assert_eq!(boxes, [100, 50]);
        let text = |x: &dyn std::fmt::Debug| format!("{x:?}");
        let grid = &case.correlation_grids[0].data;
        assert!(
            grid.field(crate::data::correlations::Field::Occupation)
                .c
                .is_some()
        );
        assert!(text(grid) != text(case.correlations.as_ref().unwrap()));
        let replica = set.replica(0).unwrap();
        assert_eq!(replica.cases[0].correlation_grids.len(), 2);
        assert!(text(&replica.cases[0].correlation_grids) != text(&case.correlation_grids));
        std::fs::remove_dir_all(dir.join("state")).unwrap();
        let files = Dataset::open(&dir).unwrap();
        assert!(!files.has_states());
        assert_eq!(
            text(&files.data.cases[0].correlation_grids),
            text(&case.correlation_grids)
        );
    }

    /// A rate's abscissa is the middle of the span its row averages; its base time
    /// stays `t`.
    #[test]
    fn a_rate_sits_at_the_middle_of_its_span() {
        let root = tempfile::tempdir().unwrap();
        let dir = root.path().join("run");
        run_with_variants(&dir);
        let set = Dataset::open(&dir).unwrap();
        let case = &set.data.cases[0];
        let table = case.fragmentation.as_ref().unwrap();
        let m = table.rows.iter().find(|r| r.t >= 4.0).unwrap().m;
        let curve = table.at_size(m);
        let rows: Vec<_> = table.rows.iter().filter(|r| r.m == m).collect();
        assert_eq!(curve.len(), rows.len());
        let mut wider = 0;
        for (s, r) in curve.iter().zip(&rows) {
            let (from, to) = r.span.unwrap();
            assert_eq!(from, r.t);
            assert_eq!(s.x, 0.5 * (from + to));
            wider += usize::from(to - from > 1.0);
        }
        // rows at t >= 2 average several unit intervals up to the next base time
        assert!(wider > 0);
        // the point rates' rows hold one interval: (t, t + dt)
        let points = case.variant_tables(granular_observe::rates::Variant::PointRates);
        let first = points.unwrap().fragmentation.as_ref().unwrap().rows[0];
        assert_eq!(first.span, Some((first.t, first.t + 1.0)));
    }

    /// Regression: read from the accumulator states, a tabulated case measured from a
    /// soft contact had no `delta` (its points do not say which contact they came
    /// from), so a tabulated study had no family to analyse.
    #[test]
    fn tabulated_cases_from_states_keep_their_contact() {
        let text = "version = 1\n[system]\nn = 50\n[dynamics]\nlaw = \"tabulated\"\nchi = 2.0\n\
                    delta = [0.5, 1.0]\n[ensemble]\nrealizations = 2\nseed = 5\nblocks = 2\n\
                    [observe]\ntimes = { kind = \"powers_of_two\", t_max = 4 }\n";
        let program = ProgramInfo {
            name: "granular".into(),
            version: "0".into(),
            git_revision: "unknown".into(),
            build: "test".into(),
            toolchain: String::new(),
        };
        let study = Study::new(&Config::from_toml(text, "t.toml").unwrap(), program).unwrap();
        let n = study.schedule.len();
        let states: Vec<CaseState> = study
            .cases
            .iter()
            .map(|c| CaseState::new(&study.fingerprint, &c.name, study.blocks, n))
            .collect();
        let m = manifest(&study, &states, Status::Running, 0..2, None, Vec::new());
        let root = tempfile::tempdir().unwrap();
        let dir = root.path().join("run");
        drop(RunDir::create(&dir, &study, &m, &states, false).unwrap());
        let set = Dataset::open(&dir).unwrap();
        assert!(set.has_states());
        let deltas: Vec<Option<f64>> = set.data.cases.iter().map(|c| c.delta()).collect();
        assert_eq!(deltas, [Some(0.5), Some(1.0)]);
        let fams = crate::data::families::families(&set.data);
        assert_eq!(fams.len(), 1);
        assert_eq!(fams[0].key, "tabulated_chi_2");
        assert_eq!(set.data.step_cases().len(), 2);
    }
}

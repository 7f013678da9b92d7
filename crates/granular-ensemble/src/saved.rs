//! A run directory read back: [`SavedRun`], the one reader of `manifest.json`,
//! `state/<case>.acc` and `tables/<case>/*.csv` (`docs/run-directory.md`).
//!
//! Everything that reads a run it did not just write goes through it: the analysis
//! (its tables, and jackknife replicas from the states), the library API's `load` and
//! so the Python package's `granular.load`, and `granular status`. The manifest is
//! read as the typed [`Manifest`] (fields added since the first format have defaults,
//! so older run directories read too), and the study is resolved again from the
//! configuration it records, so every case comes with its law and, for soft contacts,
//! the `chi` and `delta` it was made from.
//!
//! ```no_run
//! use granular_ensemble::saved::SavedRun;
//! let run = SavedRun::open("runs/quick".as_ref())?;
//! for case in run.cases() {
//!     let done = run.state(case)?.map_or(0, |s| s.done.len());
//!     println!("{}: {done} realizations", case.name);
//! }
//! # Ok::<(), granular_ensemble::rundir::RunDirError>(())
//! ```

use std::path::{Path, PathBuf};

use granular_observe::state::CaseState;
use granular_observe::table::Table;
use granular_observe::table_id::TableId;

use crate::config::Case;
use crate::rundir::{CaseEntry, Manifest, RunDir, RunDirError};
use crate::study::Study;

/// A run directory opened to be read: its manifest and the study it holds.
#[derive(Debug)]
pub struct SavedRun {
    dir: RunDir,
    manifest: Manifest,
    study: Study,
}

impl SavedRun {
    /// Opens the run directory `path`. Errors: `path` missing, no readable manifest of
    /// a run (`is not a run directory`), a manifest or configuration that does not
    /// parse or resolve.
    pub fn open(path: &Path) -> Result<SavedRun, RunDirError> {
        let (dir, manifest) = RunDir::open(path)?;
        let study = Study::new(&manifest.config, manifest.program.clone()).map_err(|e| {
            RunDirError::Invalid {
                path: path.join("manifest.json"),
                message: e.0,
            }
        })?;
        Ok(SavedRun {
            dir,
            manifest,
            study,
        })
    }

    /// The run directory.
    #[must_use]
    pub fn path(&self) -> &Path {
        self.dir.path()
    }

    /// The manifest.
    #[must_use]
    pub fn manifest(&self) -> &Manifest {
        &self.manifest
    }

    /// The study, resolved from the manifest's configuration.
    #[must_use]
    pub fn study(&self) -> &Study {
        &self.study
    }

    /// The cases, in the study's order.
    #[must_use]
    pub fn cases(&self) -> &[Case] {
        &self.study.cases
    }

    /// The manifest's entry of the case named `name` (its realizations when the
    /// manifest was written).
    #[must_use]
    pub fn entry(&self, name: &str) -> Option<&CaseEntry> {
        self.manifest.cases.iter().find(|e| e.name == name)
    }

    /// The accumulator state of `case`, or `None` if the run has none yet.
    pub fn state(&self, case: &Case) -> Result<Option<CaseState>, RunDirError> {
        self.dir.read_state(case)
    }

    /// Every case's state, in the study's order; `None` unless every case has one.
    pub fn states(&self) -> Result<Option<Vec<CaseState>>, RunDirError> {
        let mut states = Vec::with_capacity(self.cases().len());
        for case in self.cases() {
            match self.state(case)? {
                Some(s) => states.push(s),
                None => return Ok(None),
            }
        }
        Ok(Some(states))
    }

    /// The folder of `case`'s tables (the manifest's `cases[i].tables`).
    #[must_use]
    pub fn tables_dir(&self, case: &Case) -> PathBuf {
        match self.entry(&case.name) {
            Some(e) => self.path().join(&e.tables),
            None => self.path().join("tables").join(&case.name),
        }
    }

    /// The file of table `id` of `case`.
    #[must_use]
    pub fn table_path(&self, case: &Case, id: TableId) -> PathBuf {
        self.tables_dir(case).join(id.file_name())
    }

    /// Table `id` of `case` as written, or `None` when the run has not written it.
    pub fn table(&self, case: &Case, id: TableId) -> Result<Option<Table>, RunDirError> {
        read_table(&self.table_path(case, id))
    }

    /// The file of table `id` of `case` under the coarse-graining variant `variant`
    /// (its name: `tables/<case>/variants/<variant>/`).
    #[must_use]
    pub fn variant_table_path(&self, case: &Case, variant: &str, id: TableId) -> PathBuf {
        self.tables_dir(case)
            .join("variants")
            .join(variant)
            .join(id.file_name())
    }

    /// Table `id` of `case` under the variant `variant` as written, or `None` when the
    /// run has not written it.
    pub fn variant_table(
        &self,
        case: &Case,
        variant: &str,
        id: TableId,
    ) -> Result<Option<Table>, RunDirError> {
        read_table(&self.variant_table_path(case, variant, id))
    }

    /// The file of table `id` of `case` on the further correlation grid of `boxes`
    /// boxes (`tables/<case>/correlations_B<boxes>/`).
    #[must_use]
    pub fn grid_table_path(&self, case: &Case, boxes: usize, id: TableId) -> PathBuf {
        self.tables_dir(case)
            .join(granular_observe::correlations::tables::grid_dir_name(boxes))
            .join(id.file_name())
    }

    /// Table `id` of `case` on the further correlation grid of `boxes` boxes as
    /// written, or `None` when the run has not written it.
    pub fn grid_table(
        &self,
        case: &Case,
        boxes: usize,
        id: TableId,
    ) -> Result<Option<Table>, RunDirError> {
        read_table(&self.grid_table_path(case, boxes, id))
    }

    /// Every table file of `case` as written (`*.csv`, by file stem, in name order);
    /// none before the run's first checkpoint.
    pub fn table_files(&self, case: &Case) -> Result<Vec<(String, Table)>, RunDirError> {
        let folder = self.tables_dir(case);
        let list = match std::fs::read_dir(&folder) {
            Ok(list) => list,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
            Err(error) => {
                return Err(RunDirError::Io {
                    path: folder,
                    error,
                });
            }
        };
        let mut files: Vec<PathBuf> = list
            .filter_map(Result::ok)
            .map(|e| e.path())
            .filter(|p| p.extension().is_some_and(|x| x == "csv"))
            .collect();
        files.sort();
        let mut tables = Vec::with_capacity(files.len());
        for path in files {
            let stem = path
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default();
            if let Some(t) = read_table(&path)? {
                tables.push((stem, t));
            }
        }
        Ok(tables)
    }
}

fn read_table(path: &Path) -> Result<Option<Table>, RunDirError> {
    match std::fs::read_to_string(path) {
        Ok(text) => Table::from_csv(&text)
            .map(Some)
            .map_err(|error| RunDirError::Table {
                path: path.to_path_buf(),
                error,
            }),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
        Err(error) => Err(RunDirError::Io {
            path: path.to_path_buf(),
            error,
        }),
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::config::Config;
    use crate::rundir::{Status, manifest};
    use crate::study::ProgramInfo;

    fn study() -> Study {
        let text = "version = 1\n[system]\nn = 50\n[dynamics]\nlaw = \"step\"\nr0 = 0.1\n\
                    delta = [0.01, 0.02]\n[ensemble]\nrealizations = 4\nseed = 5\nblocks = 2\n\
                    [observe]\ntimes = { kind = \"powers_of_two\", t_min = 0.0625, t_max = 4, per_octave = 8 }\n";
        let program = ProgramInfo {
            name: "granular".into(),
            version: "0".into(),
            git_revision: "unknown".into(),
            build: "test".into(),
            toolchain: String::new(),
        };
        Study::new(&Config::from_toml(text, "t.toml").unwrap(), program).unwrap()
    }

    #[test]
    fn a_run_directory_reads_back_through_its_typed_manifest() {
        let root = tempfile::tempdir().unwrap();
        let path = root.path().join("run");
        let s = study();
        let n = s.schedule.len();
        let states: Vec<CaseState> = s
            .cases
            .iter()
            .map(|c| CaseState::new(&s.fingerprint, &c.name, s.blocks, n))
            .collect();
        let m = manifest(&s, &states, Status::Running, 0..4, None, Vec::new());
        drop(RunDir::create(&path, &s, &m, &states, true).unwrap());
        let run = SavedRun::open(&path).unwrap();
        let names: Vec<&str> = run.cases().iter().map(|c| c.name.as_str()).collect();
        assert_eq!(names, ["delta_0.01", "delta_0.02"]);
        assert_eq!(run.manifest().status, Status::Running);
        // every time read back to the bit (0.0625 2^(6/8) = 0.10511205190671433 read as
        // ...431 without exact float parsing)
        assert_eq!(run.manifest().schedule.times, s.schedule.times());
        assert_eq!(run.study().schedule.times(), s.schedule.times());
        assert_eq!(run.entry("delta_0.02").unwrap().realizations_done, 0);
        assert_eq!(run.states().unwrap().unwrap().len(), 2);
        let case = &run.cases()[1];
        let files = run.table_files(case).unwrap();
        assert!(files.iter().any(|(stem, _)| stem == "energy"));
        assert!(run.table(case, TableId::Energy).unwrap().is_some());
        assert!(run.table(case, TableId::AggregateNumber).unwrap().is_none());
        // a state file gone: that case has no state, so the run has no states
        std::fs::remove_file(path.join("state/delta_0.01.acc")).unwrap();
        assert!(run.state(&run.cases()[0]).unwrap().is_none());
        assert!(run.states().unwrap().is_none());
        // a malformed table names its file
        std::fs::write(run.table_path(case, TableId::Energy), "t,mean\n1,x\n").unwrap();
        let e = run.table(case, TableId::Energy).unwrap_err().to_string();
        assert!(e.contains("energy.csv"), "{e}");
    }

    #[test]
    fn a_manifest_of_an_older_program_reads_and_other_directories_are_named() {
        let root = tempfile::tempdir().unwrap();
        let path = root.path().join("run");
        let s = study();
        let m = manifest(&s, &[], Status::Complete, 0..4, None, Vec::new());
        drop(RunDir::create(&path, &s, &m, &[], false).unwrap());
        // written before the build id and the toolchain were recorded
        let mut json: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(path.join("manifest.json")).unwrap())
                .unwrap();
        let program = json["program"].as_object_mut().unwrap();
        program.remove("build");
        program.remove("toolchain");
        std::fs::write(path.join("manifest.json"), json.to_string()).unwrap();
        let run = SavedRun::open(&path).unwrap();
        assert_eq!(run.manifest().program.build, "unknown");
        assert_eq!(run.cases().len(), 2);
        let e = SavedRun::open(root.path()).unwrap_err().to_string();
        assert!(
            e.ends_with("is not a run directory (no readable manifest.json)"),
            "{e}"
        );
        let e = SavedRun::open(&root.path().join("nowhere")).unwrap_err();
        assert!(e.to_string().ends_with("nowhere does not exist"), "{e}");
    }
}

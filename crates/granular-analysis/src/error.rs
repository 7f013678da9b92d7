//! Typed errors of the analysis library.

use std::path::PathBuf;

use granular_ensemble::rundir::RunDirError;

/// Everything that can go wrong while loading a run directory, analysing it, or
/// writing its report and figures. Every variant names the file or the figure.
#[derive(Debug, thiserror::Error)]
pub enum AnalysisError {
    /// A file or directory could not be read or written.
    #[error("{}: {error}", path.display())]
    Io {
        /// The file or directory.
        path: PathBuf,
        /// The underlying error.
        error: std::io::Error,
    },
    /// The run directory cannot be read: not a run, or a manifest, state or table
    /// file that does not parse (named in the message).
    #[error(transparent)]
    RunDir(#[from] RunDirError),
    /// A table file lacks a column the run-directory format requires.
    #[error("{}: missing column '{column}'", path.display())]
    MissingColumn {
        /// The table file.
        path: PathBuf,
        /// The column name.
        column: String,
    },
    /// A jackknife replica does not match the full data set.
    #[error("jackknife replica {index}: {message}")]
    Replica {
        /// 0-based index of the replica.
        index: usize,
        /// What does not match.
        message: String,
    },
    /// A figure could not be drawn or encoded.
    #[error("figure {name}: {message}")]
    Figure {
        /// The figure's file stem.
        name: String,
        /// What went wrong.
        message: String,
    },
    /// The output could not be serialised.
    #[error("{}: {error}", path.display())]
    Json {
        /// The output file.
        path: PathBuf,
        /// The serialisation error.
        error: serde_json::Error,
    },
}

impl AnalysisError {
    pub(crate) fn io(path: impl Into<PathBuf>, error: std::io::Error) -> Self {
        AnalysisError::Io {
            path: path.into(),
            error,
        }
    }
}

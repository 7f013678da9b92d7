//! What can go wrong, in the three kinds every front end tells apart: bad input (the
//! command line exits with code 2, Python raises `ValueError`), a run stopped on request
//! after saving its state (exit code 3, `KeyboardInterrupt`), and a computation that
//! failed (exit code 1, `RuntimeError`). Messages are one line and name the flag, key or
//! file that is wrong; front ends print them as they are.

use granular_analysis::AnalysisError;
use granular_ensemble::driver::{DriverError, Summary};
use granular_ensemble::rundir::RunDirError;

/// An error of the library API.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// Bad input: a flag, key, file or directory that cannot be used. Nothing was
    /// written.
    #[error("{0}")]
    Input(String),
    /// A run stopped on request (a signal, Ctrl-C) after saving the realizations it
    /// finished; it can be resumed.
    #[error("{}", interrupted(.0))]
    Interrupted(Box<Summary>),
    /// A computation that cannot be continued (one realization, a validation) stopped on
    /// request.
    #[error("cancelled")]
    Cancelled,
    /// The computation failed.
    #[error(transparent)]
    Failed(Box<dyn std::error::Error + Send + Sync>),
}

/// Shorthand for [`Error::Input`].
pub fn input(message: impl Into<String>) -> Error {
    Error::Input(message.into())
}

/// Shorthand for [`Error::Failed`] with a message.
pub fn failed(message: impl Into<String>) -> Error {
    Error::Failed(message.into().into())
}

fn interrupted(s: &Summary) -> String {
    let done: u64 = s.cases.iter().map(|(_, d)| d).sum();
    format!(
        "interrupted: {done} of {} realization(s) saved in {}; continue with: granular run --resume {}",
        s.planned * s.cases.len() as u64,
        s.dir.display(),
        s.dir.display()
    )
}

impl Error {
    /// The message with the messages of its causes, on one line, as the command line
    /// prints it (`a: b: c`).
    #[must_use]
    pub fn one_line(&self) -> String {
        let mut text = self.to_string();
        let mut cause = std::error::Error::source(self);
        while let Some(c) = cause {
            text.push_str(": ");
            text.push_str(&c.to_string());
            cause = c.source();
        }
        text.replace('\n', " ")
    }

    /// True for [`Error::Input`].
    #[must_use]
    pub fn is_input(&self) -> bool {
        matches!(self, Error::Input(_))
    }
}

impl From<DriverError> for Error {
    fn from(e: DriverError) -> Self {
        if e.is_input_error() {
            Error::Input(e.to_string())
        } else {
            Error::Failed(Box::new(e))
        }
    }
}

impl From<AnalysisError> for Error {
    fn from(e: AnalysisError) -> Self {
        match e {
            AnalysisError::Io { .. }
            | AnalysisError::Figure { .. }
            | AnalysisError::RunDir(RunDirError::Io { .. }) => Error::Failed(Box::new(e)),
            other => Error::Input(other.to_string()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, thiserror::Error)]
    #[error("outer")]
    struct Outer(#[source] std::io::Error);

    #[test]
    fn one_line_joins_the_causes() {
        let e = Error::Failed(Box::new(Outer(std::io::Error::other("inner\ndetail"))));
        assert_eq!(e.one_line(), "outer: inner detail");
        assert!(!e.is_input());
        assert_eq!(input("--n 1: bad").one_line(), "--n 1: bad");
    }
}

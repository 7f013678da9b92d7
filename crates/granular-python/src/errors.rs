//! The library's errors as Python exceptions, with the command line's one-line
//! messages: bad input is `ValueError`, a run stopped by Ctrl-C after saving is
//! `KeyboardInterrupt`, a failed computation is `granular.GranularError` (a
//! `RuntimeError`).

use granular_api::Error;
use pyo3::exceptions::{PyKeyboardInterrupt, PyRuntimeError, PyValueError};
use pyo3::{PyErr, create_exception};

create_exception!(
    granular,
    GranularError,
    PyRuntimeError,
    "A computation that failed (the command line's exit code 1)."
);

/// The Python exception for a library error.
pub fn to_py(e: Error) -> PyErr {
    let message = e.one_line();
    match e {
        Error::Input(_) => PyValueError::new_err(message),
        Error::Interrupted(_) | Error::Cancelled => PyKeyboardInterrupt::new_err(message),
        Error::Failed(_) => GranularError::new_err(message),
    }
}

/// A failure to write a result as JSON (a `GranularError`).
pub fn unwritable(e: serde_json::Error) -> PyErr {
    to_py(Error::Failed(Box::new(e)))
}

/// A non-negative integer argument, or `ValueError` naming the flag.
pub fn count(flag: &str, value: i64) -> Result<u64, PyErr> {
    u64::try_from(value)
        .map_err(|_| PyValueError::new_err(format!("--{flag} {value}: must not be negative")))
}

/// An optional thread count (`--threads -1` is bad input, not an overflow).
pub fn threads(value: Option<i64>) -> Result<Option<usize>, PyErr> {
    value
        .map(|t| {
            usize::try_from(t)
                .map_err(|_| PyValueError::new_err(format!("--threads {t}: need at least 1")))
        })
        .transpose()
}

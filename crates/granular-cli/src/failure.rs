//! Errors as the command line reports them: one line on stderr, and an exit code:
//! 1 for a computation that failed, 2 for bad input (nothing was written), 3 for a run
//! that stopped early on a signal and saved its state (continue it with `--resume`).

use std::fmt;

/// A bad input: exit code 2.
#[derive(Debug)]
pub struct InputError(pub String);

impl fmt::Display for InputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for InputError {}

/// A run stopped by a signal after saving its state: exit code 3.
#[derive(Debug)]
pub struct Interrupted(pub String);

impl fmt::Display for Interrupted {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for Interrupted {}

/// Shorthand for an input error.
pub fn input(msg: impl Into<String>) -> anyhow::Error {
    InputError(msg.into()).into()
}

/// Converts a pipeline error, keeping the input/failure distinction.
pub fn from_driver(e: granular_ensemble::driver::DriverError) -> anyhow::Error {
    if e.is_input_error() {
        input(e.to_string())
    } else {
        anyhow::Error::new(e)
    }
}

/// The exit code and the one line to print for an error.
pub fn report(e: &anyhow::Error) -> (u8, String) {
    let msg = format!("{e:#}").replace('\n', " ");
    if e.chain().any(|c| c.is::<Interrupted>()) {
        (3, format!("granular: {msg}"))
    } else if e.chain().any(|c| c.is::<InputError>()) {
        (2, format!("error: {msg}"))
    } else {
        (1, format!("error: {msg}"))
    }
}

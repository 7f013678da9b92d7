//! Errors as the command line reports them: one line, and an exit code (2 for bad
//! input, 1 for a computation that failed).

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

/// The exit code and the one-line message for an error.
pub fn report(e: &anyhow::Error) -> (u8, String) {
    let code = if e.chain().any(|c| c.is::<InputError>()) {
        2
    } else {
        1
    };
    let msg = format!("{e:#}").replace('\n', " ");
    (code, msg)
}

//! Errors as the command line reports them: one line on stderr, and an exit code:
//! 1 for a computation that failed, 2 for bad input (nothing was written), 3 for a run
//! that stopped early on a signal and saved its state (continue it with `--resume`), or
//! another computation stopped on request (a validation: run it again).

use granular_api::Error;

/// Shorthand for a bad-input error of the command line itself.
pub fn input(msg: impl Into<String>) -> anyhow::Error {
    Error::Input(msg.into()).into()
}

/// The exit code and the one line to print for an error.
pub fn report(e: &anyhow::Error) -> (u8, String) {
    let msg = format!("{e:#}").replace('\n', " ");
    match e.chain().find_map(|c| c.downcast_ref::<Error>()) {
        Some(Error::Interrupted(_)) => (3, format!("granular: {msg}")),
        // what was cancelled, said by the command's context, is the whole message
        Some(Error::Cancelled) => (3, format!("granular: {e}")),
        Some(Error::Input(_)) => (2, format!("error: {msg}")),
        _ => (1, format!("error: {msg}")),
    }
}

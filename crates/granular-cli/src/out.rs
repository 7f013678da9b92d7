//! Standard output that a closed pipe does not break. `granular analyze DIR | head`
//! prints what `head` reads, and the command still finishes its work (files written,
//! a run saved) with its own exit code, instead of panicking at the first line after
//! the reader has gone. Any other failure to write is reported once, at the end, and
//! fails a command that would have succeeded (exit 1). Standard error goes through
//! `errln!`, which ignores a closed or failing stderr (`granular analyze DIR 2>&1 |
//! head`): there is nowhere left to say anything.

use std::io::{ErrorKind, Write};
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, Ordering};

/// Set once standard output can no longer be written.
static CLOSED: AtomicBool = AtomicBool::new(false);
/// The first failure that was not a closed pipe.
static FAILURE: Mutex<Option<String>> = Mutex::new(None);

/// Writes `args` (and a newline when `newline`) to standard output, as `print!` and
/// `println!` do; after a failure, nothing more.
pub fn write(args: std::fmt::Arguments<'_>, newline: bool) {
    if CLOSED.load(Ordering::Relaxed) {
        return;
    }
    let mut out = std::io::stdout().lock();
    let written = out.write_fmt(args).and_then(|()| {
        if newline {
            out.write_all(b"\n")
        } else {
            Ok(())
        }
    });
    if let Err(e) = written {
        CLOSED.store(true, Ordering::Relaxed);
        if e.kind() != ErrorKind::BrokenPipe
            && let Ok(mut f) = FAILURE.lock()
        {
            f.get_or_insert_with(|| e.to_string());
        }
    }
}

/// Flushes standard output and returns the first failure to write it that was not a
/// closed pipe, if any.
pub fn finish() -> Option<String> {
    if !CLOSED.load(Ordering::Relaxed)
        && let Err(e) = std::io::stdout().lock().flush()
        && e.kind() != ErrorKind::BrokenPipe
    {
        return Some(e.to_string());
    }
    FAILURE.lock().ok().and_then(|f| f.clone())
}

/// Writes `args` and a newline to standard error, as `eprintln!` does, ignoring a
/// failure to write.
pub fn write_err(args: std::fmt::Arguments<'_>) {
    let _ = writeln!(std::io::stderr().lock(), "{args}");
}

/// `println!` through [`write()`].
macro_rules! outln {
    () => {
        $crate::out::write(format_args!(""), true)
    };
    ($($arg:tt)*) => {
        $crate::out::write(format_args!($($arg)*), true)
    };
}

/// `print!` through [`write()`].
macro_rules! out {
    ($($arg:tt)*) => {
        $crate::out::write(format_args!($($arg)*), false)
    };
}

/// `eprintln!` through [`write_err()`].
macro_rules! errln {
    ($($arg:tt)*) => {
        $crate::out::write_err(format_args!($($arg)*))
    };
}

//! The command's own output: stdout and stderr lines that never panic.
//!
//! `println!` panics on a closed stdout (`softskin info LOG | head -0`:
//! "failed printing to stdout: Broken pipe", exit 101). Every line the
//! command prints goes through [`say`] or [`warn`] instead: a broken pipe is
//! remembered, later lines are dropped, the work itself (an output file
//! being written) goes on to its end, and the program exits with the
//! conventional status of a process whose reader went away, 141 (128 +
//! SIGPIPE), quietly ([`closed_exit_code`]).

use std::io::Write;
use std::sync::atomic::{AtomicBool, Ordering};

static STDOUT_CLOSED: AtomicBool = AtomicBool::new(false);

/// Exit status of a run whose stdout was closed under it (128 + SIGPIPE).
pub const CLOSED_STDOUT_EXIT: u8 = 141;

/// Prints `text` and a newline on stdout; a closed stdout is remembered
/// and later lines are dropped.
pub fn say(text: &str) {
    if STDOUT_CLOSED.load(Ordering::Relaxed) {
        return;
    }
    let mut out = std::io::stdout().lock();
    let r = out
        .write_all(text.as_bytes())
        .and_then(|()| out.write_all(b"\n"))
        .and_then(|()| out.flush());
    if r.is_err() {
        // EPIPE or any other failure of stdout: nobody reads it any more
        STDOUT_CLOSED.store(true, Ordering::Relaxed);
    }
}

/// Prints `softskin: warning: {text}` on stderr (a failing stderr is ignored).
pub fn warn(text: &str) {
    let _ = writeln!(std::io::stderr().lock(), "softskin: warning: {text}");
}

/// Prints `softskin: error: {text}` on stderr, on one line.
pub fn error(text: &str) {
    let line = text.replace('\n', " ");
    let _ = writeln!(std::io::stderr().lock(), "softskin: error: {line}");
}

/// Prints a help text on stderr (a command given without its subcommand).
pub fn help_on_stderr(text: &str) {
    let _ = writeln!(std::io::stderr().lock(), "{text}");
}

/// Prints a progress line (`softskin: {text}`) on stderr.
pub fn progress(text: &str) {
    let _ = writeln!(std::io::stderr().lock(), "softskin: {text}");
}

/// `Some(141)` when stdout was found closed during the run.
pub fn closed_exit_code() -> Option<u8> {
    STDOUT_CLOSED
        .load(Ordering::Relaxed)
        .then_some(CLOSED_STDOUT_EXIT)
}

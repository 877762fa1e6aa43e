//! Running the `softskin` binary from the CLI's integration tests.
#![allow(dead_code)]

use std::process::Command;

/// Runs `softskin args...`: (exit code, stdout, stderr).
pub fn softskin(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_softskin"))
        .args(args)
        .output()
        .expect("runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

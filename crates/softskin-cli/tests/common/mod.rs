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

/// The address-space cap of the "no abort" tests: 1 GiB, as on a small
/// robot computer or under `ulimit -v 1048576`.
pub const AS_CAP: &str = "--as=1073741824";

/// `prlimit` (util-linux) when it is here and can cap a child, else `None`
/// (the capped tests then say they are skipped).
pub fn prlimit() -> Option<std::path::PathBuf> {
    let p = std::path::PathBuf::from("prlimit");
    let ok = Command::new(&p)
        .args([AS_CAP, "--", "true"])
        .status()
        .map(|s| s.success())
        .unwrap_or(false);
    ok.then_some(p)
}

/// Runs `softskin args...` under `prlimit` with [`AS_CAP`].
pub fn softskin_capped(prlimit: &std::path::Path, args: &[&str]) -> std::process::Output {
    Command::new(prlimit)
        .arg(AS_CAP)
        .arg("--")
        .arg(env!("CARGO_BIN_EXE_softskin"))
        .args(args)
        .env("RUST_BACKTRACE", "0")
        .output()
        .expect("runs prlimit")
}

//! Any bytes as an input log file, through what the command line runs on
//! it: `input_summary` (`softskin info`), `read_log` (Python's
//! `softskin.read_log`) and `replay` with the default options into a
//! temporary output (`softskin replay`). Inputs over 256 KiB are skipped to
//! keep runs cheap (the reader's own limits are exercised by `log_reader`).
//! Errors are fine; panics and aborts are not; a replay's counts must
//! reconcile.
#![no_main]

use libfuzzer_sys::fuzz_target;
use softskin_replay::replay::{replay, ReplaySettings};
use softskin_replay::{input_summary, read_log};
use std::path::PathBuf;
use std::sync::OnceLock;

/// (input, output) paths of this process in the temp dir.
fn paths() -> &'static (PathBuf, PathBuf) {
    static P: OnceLock<(PathBuf, PathBuf)> = OnceLock::new();
    P.get_or_init(|| {
        let dir = std::env::temp_dir().join(format!("softskin-fuzz-replay-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("a temp dir");
        (dir.join("in.mcap"), dir.join("out.mcap"))
    })
}

fuzz_target!(|data: &[u8]| {
    if data.len() > 256 << 10 {
        return;
    }
    let (input, output) = paths();
    std::fs::write(input, data).expect("writes the input");
    let _ = input_summary(input);
    let _ = read_log(input);
    let _ = std::fs::remove_file(output);
    if let Ok(s) = replay(
        input,
        output,
        &ReplaySettings::default(),
        &mut |_| {},
        &mut |_| {},
    ) {
        assert_eq!(
            s.samples.input,
            s.samples.output + s.samples.rejected,
            "samples do not reconcile"
        );
    }
});

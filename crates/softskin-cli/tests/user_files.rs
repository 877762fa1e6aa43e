//! Nothing lost, nothing aborted (issue 13), from the command line: the
//! user's files survive every mistake, a closed stdout or a signal ends the
//! run quietly, and bad arguments get one `softskin: error:` line naming
//! the flag.

mod common;
use common::softskin;
use std::os::unix::fs::FileTypeExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("softskin-cli-files-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// A copy of the bundled spiral log in `d`.
fn log_in(d: &Path) -> PathBuf {
    let log = d.join("log.mcap");
    std::fs::copy(
        root().join("fixtures/logs/parallel-dragonskin10-spiral.mcap"),
        &log,
    )
    .unwrap();
    log
}

fn one_error_line(code: i32, err: &str, expect: &str) {
    assert_eq!(code, 2, "{err}");
    let lines: Vec<&str> = err.lines().collect();
    assert_eq!(lines.len(), 1, "{err}");
    assert!(lines[0].starts_with("softskin: error: "), "{err}");
    assert!(lines[0].contains(expect), "{err}");
}

fn no_temp_left(d: &Path) {
    for e in std::fs::read_dir(d).unwrap() {
        let n = e.unwrap().file_name().to_string_lossy().into_owned();
        assert!(!n.contains(".tmp-"), "temporary file left: {n}");
    }
}

#[test]
fn replay_onto_its_input_refuses_and_leaves_it_byte_identical() {
    let d = dir("self");
    let log = log_in(&d);
    let before = std::fs::read(&log).unwrap();
    let hard = d.join("hard.mcap");
    std::fs::hard_link(&log, &hard).unwrap();
    let soft = d.join("soft.mcap");
    std::os::unix::fs::symlink(&log, &soft).unwrap();
    for out in [&log, &hard, &soft] {
        for force in [false, true] {
            let mut args = vec!["replay", s(&log), "-o", s(out)];
            if force {
                args.push("--force");
            }
            let (code, _, err) = softskin(&args);
            one_error_line(code, &err, "is the input");
        }
    }
    assert_eq!(std::fs::read(&log).unwrap(), before);
    no_temp_left(&d);
}

#[test]
fn devices_folders_and_existing_outputs_are_not_replaced_without_force() {
    let d = dir("outputs");
    let log = log_in(&d);
    let (code, _, err) = softskin(&["replay", s(&log), "-o", "/dev/null", "--force"]);
    one_error_line(code, &err, "is a device");
    let meta = std::fs::metadata("/dev/null").unwrap();
    assert!(meta.file_type().is_char_device());
    let (code, _, err) = softskin(&["replay", s(&log), "-o", s(&d), "--force"]);
    one_error_line(code, &err, "is a folder");

    let out = d.join("out.mcap");
    std::fs::write(&out, b"an older result").unwrap();
    let (code, _, err) = softskin(&["replay", s(&log), "-o", s(&out)]);
    one_error_line(code, &err, "exists (--force to overwrite it)");
    assert_eq!(std::fs::read(&out).unwrap(), b"an older result");
    let (code, _, err) = softskin(&["replay", s(&log), "-o", s(&out), "--force"]);
    assert_eq!(code, 0, "{err}");
    assert_ne!(std::fs::read(&out).unwrap(), b"an older result");

    let sim = d.join("sim.mcap");
    std::fs::write(&sim, b"keep").unwrap();
    let (code, _, err) = softskin(&[
        "simulate",
        "--protocol",
        "sweep",
        "--steps",
        "1",
        "-o",
        s(&sim),
    ]);
    one_error_line(code, &err, "exists");
    assert_eq!(std::fs::read(&sim).unwrap(), b"keep");

    let lost = d.join("no/such/dir/x.mcap");
    let (code, _, err) = softskin(&["replay", s(&log), "-o", s(&lost)]);
    one_error_line(code, &err, "folder");
    assert!(err.contains(s(&lost)) && !err.contains(".tmp-"), "{err}");
    no_temp_left(&d);
}

#[test]
fn inputs_that_are_not_files_are_named_as_such() {
    let d = dir("inputs");
    for cmd in ["replay", "info"] {
        let (code, _, err) = softskin(&[cmd, s(&d)]);
        one_error_line(code, &err, "is a folder");
        let (code, _, err) = softskin(&[cmd, "/dev/zero"]);
        one_error_line(code, &err, "is a device");
        let (code, _, err) = softskin(&[cmd, s(&d.join("missing.mcap"))]);
        one_error_line(code, &err, "no such file");
    }
}

/// Runs `softskin args` with its stdout a pipe whose reader has gone:
/// (exit status, stderr).
fn with_closed_stdout(args: &[&str]) -> (i32, String) {
    let cmd = "(sleep 0.3; exec \"$0\" \"$@\") | true; exit ${PIPESTATUS[0]}";
    let out = Command::new("bash")
        .arg("-c")
        .arg(cmd)
        .arg(env!("CARGO_BIN_EXE_softskin"))
        .args(args)
        .stdin(Stdio::null())
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn a_closed_stdout_ends_quietly_with_141() {
    let d = dir("pipe");
    let log = log_in(&d);
    let out = d.join("out.mcap");
    for args in [
        vec!["info", s(&log)],
        vec!["info", s(&log), "--json"],
        vec![
            "mechanics",
            "--model",
            "parallel-dragonskin10",
            "--pressures",
            "50e3,0,0,0",
        ],
        vec!["--help"],
        vec!["replay", s(&log), "-o", s(&out)],
    ] {
        let (code, err) = with_closed_stdout(&args);
        assert_eq!(code, 141, "{args:?}: {err}");
        assert!(
            !err.contains("panicked") && !err.contains("Broken pipe"),
            "{args:?}: {err}"
        );
    }
    // the replay's work is not lost with its stdout: the output is whole
    let (code, text, err) = softskin(&["info", s(&out)]);
    assert_eq!(code, 0, "{err}");
    assert!(text.contains("/softskin/state"), "{text}");
}

#[test]
fn a_signal_drops_the_output_being_written_and_nothing_else() {
    let d = dir("signal");
    let log = d.join("big.mcap");
    let (code, _, err) = softskin(&[
        "simulate",
        "--protocol",
        "spiral",
        "--rate",
        "1000",
        "--samples",
        "40000",
        "--noise",
        "0.1",
        "--compression",
        "none",
        "-o",
        s(&log),
    ]);
    assert_eq!(code, 0, "{err}");
    for (signal, status) in [("TERM", 143), ("INT", 130)] {
        let out = d.join(format!("out-{signal}.mcap"));
        let mut child = Command::new(env!("CARGO_BIN_EXE_softskin"))
            .args(["replay", s(&log), "-o", s(&out)])
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        // until its temporary file exists: the replay is under way
        let tmp = d.join(format!(".out-{signal}.mcap.tmp-{}", child.id()));
        for _ in 0..200 {
            if tmp.exists() {
                break;
            }
            std::thread::sleep(std::time::Duration::from_millis(10));
        }
        assert!(tmp.exists(), "the replay never started writing");
        assert!(
            child.try_wait().unwrap().is_none(),
            "finished before the signal"
        );
        let killed = Command::new("kill")
            .args([&format!("-{signal}"), &child.id().to_string()])
            .status()
            .unwrap();
        assert!(killed.success());
        let o = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(status), "{err}");
        assert!(err.contains("interrupted"), "{err}");
        assert!(!out.exists());
        no_temp_left(&d);
    }
    assert!(log.exists());
}

#[test]
fn temporaries_of_a_killed_run_are_swept_by_the_next() {
    let d = dir("sweep");
    let log = log_in(&d);
    let out = d.join("out.mcap");
    let mut child = Command::new("true").spawn().unwrap();
    let dead = child.id();
    child.wait().unwrap();
    let stale = d.join(format!(".out.mcap.tmp-{dead}"));
    std::fs::write(&stale, b"left by a SIGKILLed replay").unwrap();
    let (code, _, err) = softskin(&["replay", s(&log), "-o", s(&out)]);
    assert_eq!(code, 0, "{err}");
    assert!(!stale.exists());
    no_temp_left(&d);
}

#[test]
fn bad_arguments_name_their_flag() {
    let d = dir("args");
    let log = log_in(&d);
    let o = d.join("o.mcap");
    for (args, expect) in [
        (
            vec![
                "simulate",
                "--protocol",
                "spiral",
                "--noise",
                "-1",
                "-o",
                s(&o),
            ],
            "--noise must be finite and >= 0",
        ),
        (
            vec![
                "simulate",
                "--protocol",
                "spiral",
                "--samples",
                "0",
                "-o",
                s(&o),
            ],
            "--samples must be 2 ..",
        ),
        (
            vec![
                "simulate",
                "--protocol",
                "spiral",
                "--samples",
                "1000000000000",
                "-o",
                s(&o),
            ],
            "--samples must be 2 ..",
        ),
        (
            vec![
                "simulate",
                "--protocol",
                "sweep",
                "--steps",
                "1000000000",
                "-o",
                s(&o),
            ],
            "--steps must be 1 ..",
        ),
        (
            vec![
                "simulate",
                "--protocol",
                "sweep",
                "--set",
                "features.gravity=true",
                "-o",
                s(&o),
            ],
            "changes nothing",
        ),
        (
            vec!["replay", s(&log), "--topics", "/skin/sensor", "-o", s(&o)],
            "\"/skin/sensor\" is not a topic",
        ),
        (
            vec!["replay", s(&log), "--sensor-noise", "-1", "-o", s(&o)],
            "--sensor-noise",
        ),
        (vec!["replay"], "usage: softskin replay"),
        (vec!["frobnicate"], "unrecognized subcommand"),
    ] {
        let (code, _, err) = softskin(&args);
        one_error_line(code, &err, expect);
    }
    assert!(!o.exists());
}

#[test]
fn oversized_requests_fail_cleanly_under_a_1_gib_address_space() {
    let Some(prlimit) = common::prlimit() else {
        eprintln!("prlimit not installed: skipped");
        return;
    };
    let d = dir("caps");
    let o = d.join("o.mcap");
    for args in [
        vec![
            "simulate",
            "--protocol",
            "spiral",
            "--samples",
            "1000000000000",
            "-o",
            s(&o),
        ],
        vec![
            "simulate",
            "--protocol",
            "sweep",
            "--steps",
            "1000000000",
            "-o",
            s(&o),
        ],
    ] {
        let out = common::softskin_capped(&prlimit, &args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(!err.contains("memory allocation"), "{err}");
    }
}

#[test]
fn a_model_of_another_skin_is_warned_about() {
    let d = dir("mismatch");
    let log = log_in(&d);
    let o = d.join("o.mcap");
    let (code, _, err) = softskin(&[
        "replay",
        s(&log),
        "--model",
        "twisting-dragonskin10",
        "-o",
        s(&o),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(
        err.lines()
            .any(|l| l.starts_with("softskin: warning:") && l.contains("describes another skin")),
        "{err}"
    );
}

#[test]
fn diagnose_outputs_are_checked_before_the_run() {
    let d = dir("diagnose");
    let log = log_in(&d);
    let before = std::fs::read(&log).unwrap();
    let (code, _, err) = softskin(&["diagnose", s(&log), "--report", s(&log)]);
    one_error_line(code, &err, "--report");
    assert!(err.contains("is the input"), "{err}");
    assert_eq!(std::fs::read(&log).unwrap(), before);
    let old = d.join("model.toml");
    std::fs::write(&old, b"an earlier calibration").unwrap();
    let (code, _, err) = softskin(&["diagnose", s(&log), "--write-model", s(&old)]);
    one_error_line(code, &err, "exists (--force to overwrite it)");
    assert_eq!(std::fs::read(&old).unwrap(), b"an earlier calibration");
    let r = d.join("r.json");
    let (code, _, err) = softskin(&[
        "diagnose",
        s(&log),
        "--report",
        s(&r),
        "--write-model",
        s(&r),
    ]);
    one_error_line(code, &err, "the same file");
}

#[test]
fn a_preset_typo_lists_the_presets_once() {
    for cmd in [
        vec![
            "mechanics",
            "--model",
            "parallel-dragonskn10",
            "--pressures",
            "0,0,0,0",
        ],
        vec![
            "simulate",
            "--model",
            "parallel-dragonskn10",
            "--protocol",
            "sweep",
            "-o",
            "/tmp/never.mcap",
        ],
    ] {
        let (code, _, err) = softskin(&cmd);
        one_error_line(code, &err, "parallel-dragonskin10, parallel-smoothsil936");
        assert_eq!(err.matches("parallel-dragonskn10").count(), 1, "{err}");
    }
}

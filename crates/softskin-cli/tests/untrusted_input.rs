//! Untrusted input under an address-space cap (issue 13): every file of
//! `fixtures/crash/` (inputs that once aborted the program; drop a new one
//! there and it is tested) through `softskin info` and `softskin replay`
//! under `prlimit --as=1073741824` (1 GiB, as on a small robot computer or
//! under `ulimit -v`). None may abort or panic: the exit status is a code
//! (0, 1 or 2), never a signal, and every line on stderr is one of the
//! program's own (`softskin: ...`).

mod common;
use common::{prlimit, softskin_capped, AS_CAP};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// What `info` must say about each hand-made input (fixtures/crash/README.md):
/// the record and the field whose size lies. Inputs not listed here (e.g.
/// fuzzer finds) get the generic checks only.
const EXPECT: &[(&str, &str)] = &[
    (
        "header-profile.mcap",
        "Header record: profile claims 4294967295 bytes, 2 remain",
    ),
    (
        "schema-name.mcap",
        "Schema record: name claims 4294967295 bytes",
    ),
    (
        "channel-topic.mcap",
        "Channel record: topic claims 4294967295 bytes",
    ),
    (
        "channel-metadata.mcap",
        "Channel record: metadata map key claims 4294967295 bytes, 6 remain in the map",
    ),
    (
        "chunk-compression.mcap",
        "Chunk record: compression claims 4294967295 bytes",
    ),
    (
        "chunk-record-topic.mcap",
        "of the chunk: Channel record: topic claims 4294967295 bytes",
    ),
    (
        "chunk-lz4-1gib.mcap",
        "chunk declares 1073741824 bytes uncompressed (more than 268435456)",
    ),
    (
        "attachment-name.mcap",
        "Attachment record: name claims 4294967295 bytes",
    ),
    (
        "attachment-no-crc.mcap",
        "Attachment record: crc cut (needs 4 bytes, 0 remain)",
    ),
    (
        "metadata-map.mcap",
        "Metadata record: metadata map claims 4294967295 bytes",
    ),
    (
        "summary-schema-name.mcap",
        "Schema record: name claims 4294967295 bytes",
    ),
    (
        "summary-attachment-index-name.mcap",
        "AttachmentIndex record: name claims 4294967295 bytes",
    ),
];

fn crash_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/crash")
}

/// The checks every run must pass; the run's stdout and stderr.
fn no_abort(what: &str, out: &Output) -> (String, String) {
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    let code = out
        .status
        .code()
        .unwrap_or_else(|| panic!("{what}: killed by a signal ({:?})\n{stderr}", out.status));
    assert!(
        (0..=2).contains(&code),
        "{what}: exit {code}\n{stdout}\n{stderr}"
    );
    for bad in ["memory allocation", "panicked", "stack backtrace"] {
        assert!(
            !stderr.contains(bad),
            "{what}: {bad:?} on stderr:\n{stderr}"
        );
    }
    for line in stderr.lines().filter(|l| !l.trim().is_empty()) {
        assert!(
            line.starts_with("softskin: "),
            "{what}: a stderr line not the program's own: {line:?}\n{stderr}"
        );
    }
    if code != 0 {
        assert!(
            stderr.lines().any(|l| l.starts_with("softskin: error")),
            "{what}: exit {code} without an error line:\n{stderr}"
        );
    }
    (stdout, stderr)
}

#[test]
fn crash_inputs_under_an_address_space_cap() {
    let Some(prlimit) = prlimit() else {
        eprintln!("note: no usable prlimit (util-linux): the address-space-cap test is skipped");
        return;
    };
    let mut inputs: Vec<PathBuf> = std::fs::read_dir(crash_dir())
        .expect("fixtures/crash exists")
        .map(|e| e.expect("a directory entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "mcap"))
        .collect();
    inputs.sort();
    // the hand-made inputs are all there (and listed in EXPECT)
    for (name, _) in EXPECT {
        assert!(
            inputs
                .iter()
                .any(|p| p.file_name().is_some_and(|n| n == *name)),
            "fixtures/crash/{name} missing"
        );
    }
    let work = std::env::temp_dir().join(format!("softskin-untrusted-{}", std::process::id()));
    std::fs::create_dir_all(&work).expect("a temp dir");
    for input in &inputs {
        let name = input
            .file_name()
            .and_then(|n| n.to_str())
            .expect("a UTF-8 name");
        // a copy, so that nothing the program does can touch the fixture
        let log = work.join(name);
        std::fs::copy(input, &log).expect("copies the input");
        let log_s = log.to_str().expect("a UTF-8 path");
        let out = work.join(format!("{name}.replay.mcap"));
        let _ = std::fs::remove_file(&out);
        let out_s = out.to_str().expect("a UTF-8 path");

        let info = softskin_capped(&prlimit, &["info", log_s]);
        let (text, err) = no_abort(&format!("info {name}"), &info);
        let replay = softskin_capped(&prlimit, &["replay", log_s, "-o", out_s]);
        let (rtext, rerr) = no_abort(&format!("replay {name}"), &replay);

        if let Some((_, expect)) = EXPECT.iter().find(|(n, _)| *n == name) {
            // the damage is said, naming the record and field: by `info` in
            // its problems, by `replay` as a warning (or its error)
            assert!(
                text.contains(expect) || err.contains(expect),
                "info {name} does not say {expect:?}:\n{text}\n{err}"
            );
            assert!(
                rerr.contains(expect) || rtext.contains(expect),
                "replay {name} does not say {expect:?}:\n{rtext}\n{rerr}"
            );
            // and the records around it were read: both messages (t = 1 and
            // 2 ns) of every file but the bare header one
            if name != "header-profile.mcap" {
                assert!(
                    text.lines()
                        .any(|l| l.starts_with("messages:") && l.trim_end().ends_with(" 2")),
                    "info {name}: the two good messages are not counted:\n{text}"
                );
            }
            // the file is otherwise good, so both commands finish normally
            assert_eq!(info.status.code(), Some(0), "info {name}: {err}");
            assert_eq!(replay.status.code(), Some(0), "replay {name}: {rerr}");
        }
    }
    let _ = std::fs::remove_dir_all(&work);
}

#[test]
fn the_cap_is_real() {
    // the test means something only if the cap makes a 4 GiB reservation
    // fail: a child that asks for one under it must not get it
    let Some(prlimit) = prlimit() else {
        eprintln!("note: no usable prlimit (util-linux): skipped");
        return;
    };
    let out = Command::new(&prlimit)
        .args([AS_CAP, "--", "sh", "-c", "ulimit -v"])
        .output()
        .expect("runs prlimit");
    let text = String::from_utf8_lossy(&out.stdout);
    assert_eq!(text.trim(), "1048576", "ulimit -v (KiB) under the cap");
}

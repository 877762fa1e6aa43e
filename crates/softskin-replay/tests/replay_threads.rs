//! The replay's pipeline over threads (issue 18): the output's bytes and
//! the summary do not depend on the number of threads, on clean logs, on a
//! cut log, on a log with a damaged chunk and bad records, and a fatal
//! error is the same error with no output left.

use softskin_replay::reader::{read_summary, Event, LogReader};
use softskin_replay::replay::{replay, Diagnostic, ReplaySettings};
use softskin_replay::schema::*;
use softskin_replay::{LogWriter, WriterSettings};
use softskin_replay::{Overwrite, ReplayError, ReplaySummary};
use std::fs::File;
use std::io::BufReader;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("softskin-threads-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A replay with `threads`: its summary (wall time zeroed), diagnostics and
/// the output's bytes.
fn run(
    input: &Path,
    output: &Path,
    threads: usize,
) -> (Result<ReplaySummary, ReplayError>, Vec<Diagnostic>, Vec<u8>) {
    let opts = ReplaySettings {
        threads,
        overwrite: Overwrite::Replace,
        ..ReplaySettings::default()
    };
    let mut diags = Vec::new();
    let mut progress = Vec::new();
    let r = replay(input, output, &opts, &mut |b| progress.push(b), &mut |d| {
        diags.push(d.clone())
    })
    .map(|mut s| {
        s.wall_time = 0.0;
        s
    });
    // progress only grows, and ends at the bytes read
    assert!(progress.windows(2).all(|w| w[0] <= w[1]), "{progress:?}");
    let bytes = std::fs::read(output).unwrap_or_default();
    (r, diags, bytes)
}

fn same_for_every_thread_count(input: &Path, d: &Path) -> ReplaySummary {
    let out = d.join("out.mcap");
    let (one, diags, bytes) = run(input, &out, 1);
    let one = one.unwrap();
    assert!(!bytes.is_empty());
    for threads in [2, 3, 4, 5, 8, 0] {
        let (s, dg, b) = run(input, &out, threads);
        let s = s.unwrap();
        assert_eq!(
            s,
            one,
            "summary with {threads} threads, {}",
            input.display()
        );
        assert_eq!(dg, diags, "diagnostics with {threads} threads");
        assert!(
            b == bytes,
            "{}: output bytes with {threads} threads differ from one thread's ({} vs {} bytes)",
            input.display(),
            b.len(),
            bytes.len()
        );
    }
    one
}

#[test]
fn fixtures_give_the_same_bytes_on_any_number_of_threads() {
    let d = dir("fixtures");
    for name in [
        "parallel-dragonskin10-sweep",
        "parallel-dragonskin10-spiral",
        "twisting-dragonskin10-sweep",
    ] {
        let s = same_for_every_thread_count(&root().join(format!("fixtures/logs/{name}.mcap")), &d);
        assert!(s.complete && s.samples.output > 0, "{name}: {s:?}");
        assert!(s.markers.is_some(), "{name}: the fixtures have markers");
    }
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn damaged_logs_give_the_same_bytes_on_any_number_of_threads() {
    let d = dir("damaged");
    let fixture = root().join("fixtures/logs/parallel-dragonskin10-spiral.mcap");
    let bytes = std::fs::read(&fixture).unwrap();
    // the tail cut at 60 %: an incomplete replay, the error said at the end
    let cut = d.join("cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() * 6 / 10]).unwrap();
    let s = same_for_every_thread_count(&cut, &d);
    assert!(
        !s.complete && s.error.is_some() && s.samples.output > 0,
        "{s:?}"
    );
    // a chunk in the middle damaged: reported, the rest replayed
    let mut f = File::open(&fixture).unwrap();
    let sum = read_summary(&mut f).unwrap().unwrap();
    assert!(sum.chunk_indexes.len() > 2);
    let ci = &sum.chunk_indexes[sum.chunk_indexes.len() / 2];
    let mut b = bytes.clone();
    let at = ci.chunk_start_offset as usize + ci.chunk_length as usize / 2;
    for x in &mut b[at..at + 64] {
        *x ^= 0x5a;
    }
    let damaged = d.join("damaged.mcap");
    std::fs::write(&damaged, &b).unwrap();
    let s = same_for_every_thread_count(&damaged, &d);
    assert!(s.records.bad_chunks + s.records.bad_records > 0, "{s:?}");
    assert_eq!(s.samples.input, s.samples.output + s.samples.rejected);
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_fatal_error_is_the_same_on_any_number_of_threads_and_leaves_no_output() {
    let d = dir("fatal");
    // the fixture's samples without its model: the replay cannot go on at
    // the first sample (an error from inside the pipeline)
    let fixture = root().join("fixtures/logs/parallel-dragonskin10-sweep.mcap");
    let bad = d.join("no-model.mcap");
    let mut w = LogWriter::create(&bad, WriterSettings::default()).unwrap();
    let ch = w.channel(TOPIC_SENSORS, SCHEMA_SENSORS).unwrap();
    let reader = LogReader::new(BufReader::new(File::open(&fixture).unwrap()));
    for ev in reader {
        if let Ok(Event::Message(m)) = ev {
            if m.channel.topic == TOPIC_SENSORS {
                w.write_with_sequence(ch, m.sequence, m.log_time, m.log_time, &m.data)
                    .unwrap();
            }
        }
    }
    w.finish().unwrap();
    let mut errors = Vec::new();
    for threads in [1, 2, 3, 5] {
        let out = d.join(format!("out-{threads}.mcap"));
        let (r, _, _) = run(&bad, &out, threads);
        let e = r.expect_err("no model is an error");
        assert!(matches!(e, ReplayError::NoModel { .. }), "{e:?}");
        assert!(!out.exists(), "no output is left after a fatal error");
        errors.push(e.to_string());
    }
    assert!(errors.windows(2).all(|w| w[0] == w[1]), "{errors:?}");
    let leftovers: Vec<_> = std::fs::read_dir(&d)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains("out"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
    let _ = std::fs::remove_dir_all(&d);
}

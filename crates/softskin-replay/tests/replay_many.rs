//! Many logs at once (issue 18): a batch over worker threads gives what
//! one replay per file gives, byte for byte; a bad file fails alone; a
//! batch whose outputs collide is refused before anything runs.

use softskin_replay::many::{jobs, replay_many, BatchError, BatchEvent, Job, Outputs};
use softskin_replay::replay::{replay, ReplaySettings};
use softskin_replay::{ReplayError, ReplaySummary};
use std::path::{Path, PathBuf};

const FIXTURES: [&str; 3] = [
    "parallel-dragonskin10-sweep.mcap",
    "parallel-dragonskin10-spiral.mcap",
    "twisting-dragonskin10-sweep.mcap",
];

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("softskin-many-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures/logs")
        .join(name)
}

/// The fixtures copied into `d` (their default outputs then land there).
fn copies(d: &Path) -> Vec<PathBuf> {
    FIXTURES
        .iter()
        .map(|n| {
            let p = d.join(n);
            std::fs::copy(fixture(n), &p).unwrap();
            p
        })
        .collect()
}

/// A summary without what differs between two runs of the same replay:
/// the wall-clock time and the output's path.
fn comparable(s: &ReplaySummary) -> ReplaySummary {
    ReplaySummary {
        wall_time: 0.0,
        output: String::new(),
        ..s.clone()
    }
}

fn quiet(
    jobs: &[Job],
    opts: &ReplaySettings,
) -> Result<Vec<Result<ReplaySummary, ReplayError>>, BatchError> {
    replay_many(jobs, opts, &mut |_| {})
}

#[test]
fn a_batch_gives_the_single_replays_summaries_and_bytes() {
    let d = dir("same");
    let inputs = copies(&d);
    let single_dir = d.join("single");
    std::fs::create_dir_all(&single_dir).unwrap();
    let opts = ReplaySettings::default();
    let singles: Vec<(ReplaySummary, Vec<u8>)> = inputs
        .iter()
        .map(|i| {
            let out = single_dir.join(i.file_name().unwrap());
            let s = replay(i, &out, &opts, &mut |_| {}, &mut |_| {}).unwrap();
            (s, std::fs::read(&out).unwrap())
        })
        .collect();
    // two at a time on one thread each, the third when one is done
    let batch_dir = d.join("batch/nested");
    let list = jobs(&inputs, Outputs::Folder(&batch_dir)).unwrap();
    assert!(batch_dir.is_dir(), "the output folder is created");
    let mut finished = Vec::new();
    let mut progress = 0u64;
    let results = replay_many(
        &list,
        &ReplaySettings {
            threads: 2,
            ..opts.clone()
        },
        &mut |e| match e {
            BatchEvent::Finished { job, result } => {
                assert!(result.is_ok(), "{result:?}");
                finished.push(job)
            }
            BatchEvent::Progress { .. } => progress += 1,
            BatchEvent::Diagnostic { .. } => {}
        },
    )
    .unwrap();
    finished.sort_unstable();
    assert_eq!(finished, [0, 1, 2], "each job ends once");
    assert!(progress > 0);
    assert_eq!(results.len(), 3);
    for ((r, (single, bytes)), job) in results.iter().zip(&singles).zip(&list) {
        let s = r.as_ref().unwrap();
        assert_eq!(s.input, job.input.display().to_string(), "input order kept");
        assert_eq!(s.output, job.output.display().to_string());
        assert_eq!(
            job.output,
            batch_dir.join(format!(
                "{}.replay.mcap",
                job.input.file_stem().unwrap().to_string_lossy()
            ))
        );
        assert!(s.complete && s.error.is_none());
        assert_eq!(s.samples.input, s.samples.output + s.samples.rejected);
        assert!(s.samples.output > 0);
        let m = s.markers.as_ref().expect("the fixtures log markers");
        assert!(m.estimate.overall.is_some());
        assert_eq!(comparable(s), comparable(single), "{}", s.input);
        let got = std::fs::read(&job.output).unwrap();
        assert!(got == *bytes, "{}: output bytes differ", s.output);
    }
}

#[test]
fn a_bad_file_fails_alone() {
    let d = dir("bad");
    let good = copies(&d);
    let missing = d.join("missing.mcap");
    let junk = d.join("junk.mcap");
    std::fs::write(&junk, b"not an MCAP file at all").unwrap();
    let inputs = vec![
        good[0].clone(),
        missing.clone(),
        junk.clone(),
        good[2].clone(),
    ];
    let out = d.join("out");
    let list = jobs(&inputs, Outputs::Folder(&out)).unwrap();
    let results = quiet(
        &list,
        &ReplaySettings {
            threads: 2,
            ..ReplaySettings::default()
        },
    )
    .unwrap();
    assert_eq!(results.len(), 4);
    for k in [0, 3] {
        let s = results[k].as_ref().unwrap();
        assert!(s.complete && s.samples.output > 0, "{s:?}");
        assert!(list[k].output.is_file());
    }
    match &results[1] {
        Err(ReplayError::Io { path, source }) => {
            assert_eq!(path, &missing);
            assert_eq!(source.kind(), std::io::ErrorKind::NotFound);
        }
        other => panic!("missing input: {other:?}"),
    }
    assert!(
        matches!(&results[2], Err(ReplayError::NotMcap { path, .. }) if *path == junk),
        "{:?}",
        results[2]
    );
    // no output for a file that was not replayed
    assert!(!list[1].output.exists() && !list[2].output.exists());
    // and the JSON entry of a failed file says so
    let v = softskin_replay::many::result_json(&list[2], &results[2]);
    assert_eq!(v["failed"], true);
    assert_eq!(v["complete"], false);
    assert!(v["error"]
        .as_str()
        .unwrap()
        .contains("not a readable MCAP file"));
    let ok = softskin_replay::many::result_json(&list[0], &results[0]);
    assert_eq!(
        ok["samples"]["input"],
        results[0].as_ref().unwrap().samples.input
    );
    assert!(ok.get("failed").is_none());
}

#[test]
fn colliding_outputs_are_refused_before_anything_runs() {
    let d = dir("collide");
    let (a, b) = (d.join("a"), d.join("b"));
    std::fs::create_dir_all(&a).unwrap();
    std::fs::create_dir_all(&b).unwrap();
    let (xa, xb) = (a.join("x.mcap"), b.join("x.mcap"));
    std::fs::copy(fixture(FIXTURES[0]), &xa).unwrap();
    std::fs::copy(fixture(FIXTURES[2]), &xb).unwrap();
    let out = d.join("out");
    // the same file name from two folders into one
    match jobs(&[xa.clone(), xb.clone()], Outputs::Folder(&out)) {
        Err(e @ BatchError::SameOutput { .. }) => {
            let text = e.to_string();
            assert!(
                text.contains(&*xa.to_string_lossy()) && text.contains(&*xb.to_string_lossy()),
                "names both: {text}"
            );
        }
        other => panic!("{other:?}"),
    }
    assert!(!out.exists(), "nothing made: not even the folder");
    // the same, spelled differently, given straight to replay_many
    std::fs::create_dir_all(&out).unwrap();
    let same = [
        Job {
            input: xa.clone(),
            output: out.join("x.replay.mcap"),
        },
        Job {
            input: xb.clone(),
            output: out.join("../out/./x.replay.mcap"),
        },
    ];
    let r = quiet(&same, &ReplaySettings::default());
    assert!(matches!(r, Err(BatchError::SameOutput { .. })), "{r:?}");
    // an output that is another input of the batch, by path ...
    let onto = [
        Job {
            input: xa.clone(),
            output: xb.clone(),
        },
        Job {
            input: xb.clone(),
            output: out.join("b.mcap"),
        },
    ];
    match quiet(&onto, &ReplaySettings::default()) {
        Err(BatchError::OutputIsInput {
            output,
            input,
            other,
        }) => assert_eq!((output, input, other), (xb.clone(), xa.clone(), xb.clone())),
        other => panic!("{other:?}"),
    }
    // ... and through a link
    #[cfg(unix)]
    {
        let link = out.join("link.mcap");
        std::os::unix::fs::symlink(&xb, &link).unwrap();
        let via = [
            Job {
                input: xa.clone(),
                output: link.clone(),
            },
            Job {
                input: xb.clone(),
                output: out.join("b.mcap"),
            },
        ];
        let r = quiet(&via, &ReplaySettings::default());
        assert!(
            matches!(&r, Err(BatchError::OutputIsInput { other, .. }) if *other == xb),
            "{r:?}"
        );
    }
    // nothing was written, the inputs are untouched
    let names: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(names.iter().all(|n| n == "link.mcap"), "{names:?}");
    assert_eq!(
        std::fs::read(&xb).unwrap(),
        std::fs::read(fixture(FIXTURES[2])).unwrap()
    );
}

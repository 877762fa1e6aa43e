//! The golden replay of each fixture log (and of one with a damaged tail):
//! the same estimates, predictions, errors, counts and reports as the
//! replay gave when the golden files were written (`tests/golden/*.json`,
//! written by the code before its Foxglove outputs became protobuf, issue
//! 18). Numbers agree to 1e-9 relative, or 1e-12 absolute near zero (a
//! rounding-level change in the core does not fail it), everything else
//! exactly.
//!
//! To write the golden files again (only when a change of the results is
//! meant): `SOFTSKIN_GOLDEN=write cargo test --release -p softskin-replay --test golden_replay`.

use serde_json::{json, Value};
use softskin_replay::read_log;
use softskin_replay::reader::{Event, LogReader};
use softskin_replay::replay::{replay, ReplaySettings};
use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufReader;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn golden_path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("tests/golden/{name}.json"))
}

/// Messages per topic of a finished output (any damage fails).
fn topic_counts(path: &Path) -> BTreeMap<String, u64> {
    let mut n = BTreeMap::new();
    for e in LogReader::new(BufReader::new(File::open(path).unwrap())) {
        match e.unwrap() {
            Event::Message(m) => *n.entry(m.channel.topic.clone()).or_default() += 1,
            Event::BadChunk { error, .. } | Event::BadRecord { error, .. } => {
                panic!("damaged output: {error}")
            }
            _ => {}
        }
    }
    n
}

/// What a replay of `input` gives, as JSON (paths replaced by `INPUT`).
fn replayed(input: &Path, dir: &Path) -> Value {
    let out = dir.join("out.mcap");
    let opts = ReplaySettings {
        overwrite: softskin_replay::Overwrite::Replace,
        ..ReplaySettings::default()
    };
    let mut diags = Vec::new();
    let s = replay(input, &out, &opts, &mut |_| {}, &mut |d| {
        diags.push(d.to_string())
    })
    .unwrap();
    let path = input.display().to_string();
    let scrub = |t: &str| t.replace(&path, "INPUT");
    let mut summary = serde_json::to_value(&s).unwrap();
    let o = summary.as_object_mut().unwrap();
    for k in ["input", "output", "wall_time"] {
        o.remove(k);
    }
    if let Some(e) = s.error.as_deref() {
        o.insert("error".into(), json!(scrub(e)));
    }
    let log = read_log(&out).unwrap();
    assert!(
        log.complete && log.problems.is_empty(),
        "{:?}",
        log.problems
    );
    let est = log.estimates.unwrap_or_default();
    let pred = log.predicted.unwrap_or_default();
    let nan_null = |v: &[f64]| -> Vec<Value> {
        v.iter()
            .map(|x| if x.is_finite() { json!(x) } else { Value::Null })
            .collect()
    };
    json!({
        "summary": summary,
        "diagnostics": diags.iter().map(|d| scrub(d)).collect::<Vec<_>>(),
        "topics": topic_counts(&out),
        "estimate": {
            "time_ns": est.time_ns,
            "state": est.state,
            "marker_error": nan_null(&est.marker_error),
            "exact_model_probability": est.exact_model_probability,
            "converged": est.converged,
            "iterations": est.iterations,
            "cost": est.cost,
        },
        "predicted": {
            "time_ns": pred.time_ns,
            "state": pred.state,
            "marker_error": nan_null(&pred.marker_error),
        },
    })
}

/// `a` equals `b`: numbers to 1e-9 relative (1e-12 absolute near zero),
/// the rest exactly. Returns
/// the first difference's path.
fn differs(a: &Value, b: &Value, at: &str) -> Option<String> {
    match (a, b) {
        (Value::Number(x), Value::Number(y)) => {
            let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
            let tol = (1e-9 * x.abs().max(y.abs())).max(1e-12);
            ((x - y).abs() > tol).then(|| format!("{at}: {x} vs {y}"))
        }
        (Value::Array(x), Value::Array(y)) => {
            if x.len() != y.len() {
                return Some(format!("{at}: {} vs {} items", x.len(), y.len()));
            }
            x.iter()
                .zip(y)
                .enumerate()
                .find_map(|(i, (x, y))| differs(x, y, &format!("{at}[{i}]")))
        }
        (Value::Object(x), Value::Object(y)) => {
            let kx: Vec<&String> = x.keys().collect();
            let ky: Vec<&String> = y.keys().collect();
            if kx != ky {
                return Some(format!("{at}: keys {kx:?} vs {ky:?}"));
            }
            x.iter()
                .find_map(|(k, v)| differs(v, &y[k], &format!("{at}.{k}")))
        }
        _ => (a != b).then(|| format!("{at}: {a} vs {b}")),
    }
}

fn check(name: &str, input: &Path, dir: &Path) {
    let got = replayed(input, dir);
    let path = golden_path(name);
    if std::env::var("SOFTSKIN_GOLDEN").as_deref() == Ok("write") {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(&path, serde_json::to_string_pretty(&got).unwrap() + "\n").unwrap();
        return;
    }
    let want: Value = serde_json::from_slice(&std::fs::read(&path).unwrap()).unwrap();
    if let Some(d) = differs(&want, &got, name) {
        panic!("the replay of {name} differs from its golden file: {d}");
    }
}

#[test]
fn each_fixture_replays_to_its_golden_results() {
    let dir = std::env::temp_dir().join(format!("softskin-golden-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for name in [
        "parallel-dragonskin10-sweep",
        "parallel-dragonskin10-spiral",
        "twisting-dragonskin10-sweep",
    ] {
        check(
            name,
            &root().join(format!("fixtures/logs/{name}.mcap")),
            &dir,
        );
    }
    // a damaged tail: the spiral cut at 60 % of its bytes
    let bytes =
        std::fs::read(root().join("fixtures/logs/parallel-dragonskin10-spiral.mcap")).unwrap();
    let cut = dir.join("spiral-cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() * 6 / 10]).unwrap();
    check("parallel-dragonskin10-spiral-cut", &cut, &dir);
    let _ = std::fs::remove_dir_all(&dir);
}

/// A replay output of the JSON era (every channel `json` / `jsonschema`,
/// the `foxglove.*` ones too; written by the code before issue 18 from the
/// parallel sweep fixture, scene at 1 Hz): still read, its estimates those
/// of today's replay of the same fixture with the exact-model test off
/// (`exact_model_switch = 0`: the estimator of that time, which had no such
/// test; the golden files, with the test on, differ from it). The code of
/// today writes protobuf, so it cannot write this file again:
/// `SOFTSKIN_GOLDEN=write` leaves it alone.
#[test]
fn an_output_of_the_json_era_is_still_read() {
    let old = golden_path("json-era-output").with_extension("mcap");
    if std::env::var("SOFTSKIN_GOLDEN").as_deref() == Ok("write") {
        return;
    }
    let mut encodings = BTreeMap::new();
    for e in LogReader::new(BufReader::new(File::open(&old).unwrap())) {
        if let Event::Message(m) = e.unwrap() {
            let schema = m.channel.schema.as_ref().map(|s| s.encoding.clone());
            encodings.insert(
                m.channel.topic.clone(),
                (m.channel.message_encoding.clone(), schema),
            );
        }
    }
    for t in ["/softskin/tip", "/softskin/body", "/tf", "/softskin/state"] {
        assert_eq!(
            encodings[t],
            ("json".to_string(), Some("jsonschema".to_string())),
            "{t}"
        );
    }
    let log = read_log(&old).unwrap();
    assert!(
        log.complete && log.problems.is_empty(),
        "{:?}",
        log.problems
    );
    assert_eq!(log.other_topics["/softskin/tip"], 44);
    let est = log.estimates.unwrap();
    // a field the JSON era did not write reads as 0
    assert!(est.exact_model_probability.iter().all(|&p| p == 0.0));
    let dir = std::env::temp_dir().join(format!("softskin-golden-json-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("today.mcap");
    let mut opts = ReplaySettings {
        overwrite: softskin_replay::Overwrite::Replace,
        ..ReplaySettings::default()
    };
    opts.estimator_overrides.exact_model_switch = Some(0.0);
    let fixture = root().join("fixtures/logs/parallel-dragonskin10-sweep.mcap");
    replay(&fixture, &out, &opts, &mut |_| {}, &mut |_| {}).unwrap();
    let today = read_log(&out).unwrap().estimates.unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    let got = json!({"time_ns": est.time_ns, "state": est.state});
    let want = json!({"time_ns": today.time_ns, "state": today.state});
    assert_eq!(differs(&want, &got, "estimate"), None);
}

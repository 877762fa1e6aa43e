//! `softskin simulate | replay | info`: outputs, exit codes, one-line
//! errors, and the fixture logs' regeneration.

use softskin_replay::foxglove::Decode;
use softskin_replay::reader::{Event, LogReader};
use softskin_replay::schema::fox;
use std::fs::File;
use std::io::BufReader;
use std::path::{Path, PathBuf};

mod common;
use common::softskin;

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("softskin-cli-replay-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn simulate_replay_info_and_json_summary() {
    let d = dir("basic");
    let (log, out) = (d.join("sweep.mcap"), d.join("out.mcap"));
    let (code, text, err) = softskin(&[
        "simulate",
        "--protocol",
        "sweep",
        "--noise",
        "0.1",
        "-o",
        s(&log),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(text.contains("44 samples"), "{text}");
    let (code, text, err) = softskin(&["info", s(&log)]);
    assert_eq!(code, 0, "{err}");
    assert!(
        text.contains("/skin/sensors") && text.contains("model.toml"),
        "{text}"
    );
    let (code, text, err) = softskin(&["replay", s(&log), "-o", s(&out), "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(v["samples"]["input"], 44);
    assert_eq!(v["samples"]["output"], 44);
    assert_eq!(v["log"]["messages"], 176);
    assert!(v["markers"]["estimate"]["overall"].as_f64().unwrap() < 0.05);
    assert!(v["markers"]["estimate"]["per_actuator"]["1"].is_number());
    assert!(v["solver"]["mean_iterations"].as_f64().unwrap() > 0.0);
    // text form, default output beside the input
    let (code, text, err) = softskin(&["replay", s(&log)]);
    assert_eq!(code, 0, "{err}");
    assert!(
        text.contains("samples:     in 44 = out 44 + rejected 0"),
        "{text}"
    );
    assert!(d.join("sweep.replay.mcap").exists());
    // the estimator's settings as flags; every sample alone
    let alone = d.join("alone.mcap");
    let (code, text, err) = softskin(&[
        "replay",
        s(&log),
        "-o",
        s(&alone),
        "--json",
        "--no-tracking",
        "--model-error",
        "1,1,0.01,0.05",
        "--model-error-ticks",
        "20",
        "--model-error-pressure",
        "30000",
        "--pressure-noise",
        "1000",
        "--pressure-walk",
        "10000",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(v["samples"]["output"], 44);
    assert!(v["markers"]["estimate"]["overall"].as_f64().unwrap() < 0.05);
}

#[test]
fn truncated_input_exits_1_with_one_line_and_a_finished_output() {
    let d = dir("trunc");
    let (log, cut, out) = (d.join("s.mcap"), d.join("cut.mcap"), d.join("out.mcap"));
    let (code, _, err) = softskin(&[
        "simulate",
        "--protocol",
        "spiral",
        "--samples",
        "200",
        "-o",
        s(&log),
    ]);
    assert_eq!(code, 0, "{err}");
    let b = std::fs::read(&log).unwrap();
    std::fs::write(&cut, &b[..b.len() / 2]).unwrap();
    let (code, text, err) = softskin(&["replay", s(&cut), "-o", s(&out)]);
    assert_eq!(code, 1, "{text}\n{err}");
    let last = err.trim_end().lines().last().unwrap();
    assert!(
        last.starts_with("softskin: error: input") && last.contains("unreadable"),
        "{err}"
    );
    assert!(text.contains("incomplete:"), "{text}");
    // the finished output says where the input ended, as Foxglove's last
    // log line (protobuf, foxglove.Log, level ERROR)
    let mut last_log = None;
    for e in LogReader::new(BufReader::new(File::open(&out).unwrap())) {
        if let Event::Message(m) = e.unwrap() {
            if m.channel.topic == "/softskin/log" {
                assert_eq!(m.channel.message_encoding, "protobuf");
                last_log = Some(fox::Log::decode(&m.data[..]).unwrap());
            }
        }
    }
    let line = last_log.expect("a /softskin/log line");
    assert_eq!(line.level, fox::log::Level::Error as i32);
    assert!(
        line.message.contains("unreadable after byte") && line.message.contains("cut.mcap"),
        "{line:?}"
    );
    let (code, info, err) = softskin(&["info", s(&out)]);
    assert_eq!(code, 0, "{err}");
    assert!(
        info.contains("indexed (summary section)") && info.contains("/softskin/state"),
        "{info}"
    );
}

#[test]
fn bad_input_exits_2_with_one_line() {
    let d = dir("bad");
    let junk = d.join("junk.mcap");
    std::fs::write(&junk, b"not mcap").unwrap();
    let (code, _, err) = softskin(&["replay", s(&junk), "-o", s(&d.join("o.mcap"))]);
    assert_eq!(code, 2, "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(err.contains("not a readable MCAP file"), "{err}");
    assert!(!d.join("o.mcap").exists());
    let (code, _, err) = softskin(&["replay", s(&d.join("missing.mcap"))]);
    assert_eq!(code, 2, "{err}");
    let (code, _, err) = softskin(&[
        "simulate",
        "--protocol",
        "zigzag",
        "-o",
        s(&d.join("x.mcap")),
    ]);
    assert_eq!(code, 2, "{err}");
    // simulate's pressure noise: a bad spread is one line naming the flag,
    // a good one is said in the summary
    let x = d.join("p.mcap");
    let (code, _, err) = softskin(&[
        "simulate",
        "--protocol",
        "sweep",
        "--pressure-noise",
        "-5",
        "-o",
        s(&x),
    ]);
    assert_ne!(code, 0, "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(err.contains("--pressure-noise"), "{err}");
    assert!(!x.exists());
    let (code, text, err) = softskin(&[
        "simulate",
        "--protocol",
        "sweep",
        "--pressure-noise",
        "50",
        "-o",
        s(&x),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(text.contains("pressures logged with 50 Pa noise"), "{text}");
    // the estimator's flags are checked before the input is read: one line
    // naming the flag
    for (flag, value) in [
        ("--model-error", "1,2"),
        ("--model-error", "1,1,0.01,-1"),
        ("--model-error", "1,1,0.01,x"),
        ("--model-error-ticks", "0"),
        ("--model-error-pressure", "-5"),
        ("--pressure-noise", "nan"),
        ("--pressure-walk", "-1"),
    ] {
        let (code, _, err) = softskin(&["replay", s(&junk), flag, value]);
        assert_eq!(code, 2, "{flag} {value}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
        assert!(
            err.starts_with("softskin: error: ") && err.contains(&format!("{flag}:")),
            "{flag} {value}: {err}"
        );
    }
    // the flags that are gone are usage errors
    let (code, _, err) = softskin(&["replay", s(&junk), "--process-noise", "off"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--process-noise"), "{err}");
}

/// Every message of a log: (topic, log time, JSON), attachments and metadata.
#[allow(clippy::type_complexity)]
fn decode(
    path: &Path,
) -> (
    Vec<(String, u64, serde_json::Value)>,
    Vec<(String, Vec<u8>)>,
    usize,
) {
    let f = std::io::BufReader::new(std::fs::File::open(path).unwrap());
    let (mut msgs, mut att, mut meta) = (Vec::new(), Vec::new(), 0);
    for e in LogReader::new(f) {
        match e.unwrap() {
            Event::Message(m) => msgs.push((
                m.channel.topic.clone(),
                m.log_time,
                serde_json::from_slice(&m.data).unwrap(),
            )),
            Event::Attachment { name, data, .. } => att.push((name, data)),
            Event::Metadata { .. } => meta += 1,
            _ => {}
        }
    }
    (msgs, att, meta)
}

/// Equal JSON, numbers to 1e-9 relative (a core change of rounding moves
/// the last bits; anything more means: regenerate the fixtures).
fn close(a: &serde_json::Value, b: &serde_json::Value) -> bool {
    use serde_json::Value as V;
    match (a, b) {
        (V::Number(x), V::Number(y)) => {
            let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
            (x - y).abs() <= 1e-9 * x.abs().max(y.abs()).max(1e-3)
        }
        (V::Array(x), V::Array(y)) => {
            x.len() == y.len() && x.iter().zip(y).all(|(a, b)| close(a, b))
        }
        (V::Object(x), V::Object(y)) => {
            x.len() == y.len() && x.iter().all(|(k, v)| y.get(k).is_some_and(|w| close(v, w)))
        }
        _ => a == b,
    }
}

/// The fixtures are `softskin simulate` outputs (fixtures/logs/regenerate.sh):
/// the same commands give the same messages (numbers to 1e-9 relative).
#[test]
fn fixtures_regenerate_exactly_and_replay() {
    let d = dir("fixtures");
    for (name, model, protocol, seed) in [
        (
            "parallel-dragonskin10-sweep",
            "parallel-dragonskin10",
            "sweep",
            "1",
        ),
        (
            "parallel-dragonskin10-spiral",
            "parallel-dragonskin10",
            "spiral",
            "2",
        ),
        (
            "twisting-dragonskin10-sweep",
            "twisting-dragonskin10",
            "sweep",
            "3",
        ),
        // an arm of two segments (issue 21): the chain layout
        ("arm2-dragonskin10-sweep", "arm2-dragonskin10", "sweep", "4"),
    ] {
        let fixture = root().join(format!("fixtures/logs/{name}.mcap"));
        let made = d.join(format!("{name}.mcap"));
        let (code, _, err) = softskin(&[
            "simulate",
            "--model",
            model,
            "--protocol",
            protocol,
            "--noise",
            "0.1",
            "--seed",
            seed,
            "-o",
            s(&made),
        ]);
        assert_eq!(code, 0, "{err}");
        let a = std::fs::read(&fixture).unwrap();
        assert!(a.len() < 1 << 20, "{name} is {} bytes", a.len());
        let (fa, fb) = (decode(&fixture), decode(&made));
        assert_eq!(fa.0.len(), fb.0.len(), "{name}");
        assert_eq!((fa.1.len(), fa.2), (fb.1.len(), fb.2), "{name}");
        for (x, y) in fa.0.iter().zip(&fb.0) {
            assert!(
                x.0 == y.0 && x.1 == y.1 && close(&x.2, &y.2),
                "{name}: {} at {} differs from a regeneration: run fixtures/logs/regenerate.sh",
                x.0,
                x.1
            );
        }
        let (code, text, err) = softskin(&[
            "replay",
            s(&fixture),
            "-o",
            s(&d.join("o.mcap")),
            "--json",
            "--force",
        ]);
        assert_eq!(code, 0, "{err}");
        let v: serde_json::Value = serde_json::from_str(&text).unwrap();
        assert_eq!(v["samples"]["rejected"], 0, "{name}");
    }
}

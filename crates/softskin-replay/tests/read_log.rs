//! `read_log`: a simulated log, a replay output, damage and bad records.

use softskin_replay::replay::{replay, ReplaySettings};
use softskin_replay::schema::*;
use softskin_replay::simulate::{simulate, Protocol, SimulateSettings};
use softskin_replay::{read_log, Compression, LogWriter, ReplayError, WriterSettings};
use std::path::{Path, PathBuf};

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("softskin-readlog-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn sim(path: &Path, protocol: Protocol, noise: f64, samples: usize) {
    let model = softskin_model::load("parallel-dragonskin10").unwrap();
    let o = SimulateSettings {
        protocol,
        noise,
        samples,
        writer: WriterSettings {
            compression: Compression::Zstd,
            chunk_size: 16 * 1024,
        },
        ..SimulateSettings::default()
    };
    simulate(&model, "parallel-dragonskin10", &o, path).unwrap();
}

fn increasing(t: &[u64]) -> bool {
    t.windows(2).all(|w| w[0] < w[1])
}

#[test]
fn simulated_sweep_reads_back_whole() {
    let d = dir("sweep");
    let p = d.join("sweep.mcap");
    sim(&p, Protocol::Sweep, 0.0, 0);
    let log = read_log(&p).unwrap();
    assert!(log.complete, "{:?}", log.problems);
    assert!(log.problems.is_empty(), "{:?}", log.problems);
    assert_eq!(log.rejected, 0);
    let model = log.model.as_ref().unwrap();
    assert_eq!(
        log.model_source.as_deref(),
        Some("log attachment model.toml")
    );
    let seg = model.to_segment().unwrap();
    // 4 actuators x (10 steps + 1)
    let n = 44;
    assert_eq!(log.sensors.len(), n);
    assert_eq!(log.sensors.width, seg.n_sensors());
    assert_eq!(log.pressures.len(), n);
    assert_eq!(log.pressures.width, seg.n_actuators());
    assert_eq!(log.markers.len(), n);
    assert_eq!(log.markers.reference.len(), 8);
    assert!(log.markers.positions.iter().all(|r| r.len() == 8));
    let truth = log.truth.as_ref().unwrap();
    assert_eq!(truth.state.len(), n);
    assert!(log.estimates.is_none() && log.predicted.is_none());
    assert!(increasing(&log.sensors.time_ns));
    assert_eq!(log.sensors.time_ns, log.pressures.time_ns);
    assert_eq!(log.sensors.time_ns, truth.time_ns);
    assert!(log
        .sensors
        .lengths
        .iter()
        .flatten()
        .all(|&l| l > 0.0 && l.is_finite()));
    assert!(log.sensors.valid.iter().flatten().all(|&v| v));
    assert!(log.metadata.contains_key(METADATA_TRUTH));
    // noise free: the sensor lengths are the truth's equilibrium lengths
    let mem = seg.initial_memory();
    let k = 5;
    let eq = softskin_core::mechanics::solve(
        &seg,
        &log.pressures.pressures[k],
        &mem,
        softskin_core::mechanics::Start::STRAIGHT,
        &Default::default(),
    )
    .unwrap();
    let q = truth.state[k];
    assert!(
        (eq.state.kx - q[0]).abs() < 1e-6 * (1.0 + q[0].abs()),
        "{q:?}"
    );
    // the first sample is at rest: all pressures zero
    assert!(log.pressures.pressures[0].iter().all(|&p| p == 0.0));
}

#[test]
fn replay_output_has_estimates_and_predictions() {
    let d = dir("replayed");
    let (p, out) = (d.join("s.mcap"), d.join("out.mcap"));
    sim(&p, Protocol::Spiral, 1e-4, 60);
    let s = replay(
        &p,
        &out,
        &ReplaySettings::default(),
        &mut |_| {},
        &mut |_| {},
    )
    .unwrap();
    let log = read_log(&out).unwrap();
    assert!(
        log.complete && log.problems.is_empty(),
        "{:?}",
        log.problems
    );
    assert_eq!(log.sensors.len(), 60);
    let e = log.estimates.as_ref().unwrap();
    assert_eq!(e.time_ns.len() as u64, s.samples.output);
    assert_eq!(e.width, log.sensors.width);
    assert!(e.converged.iter().all(|&c| c));
    assert!(increasing(&e.time_ns));
    for c in &e.covariance {
        for (i, row) in c.iter().enumerate() {
            for (j, &v) in row.iter().enumerate() {
                assert!(v.is_nan() || (v - c[j][i]).abs() <= 1e-12 * v.abs().max(1e-30));
            }
        }
    }
    // markers at every sample: the error is there
    assert!(e.marker_error.iter().all(|v| v.is_finite()));
    let pr = log.predicted.as_ref().unwrap();
    assert!(!pr.time_ns.is_empty());
    assert_eq!(pr.width, log.pressures.width);
    assert!(log.other_topics.contains_key(TOPIC_TF));
    assert!(log.other_topics.contains_key(TOPIC_TIP));
    assert!(log.metadata.contains_key(METADATA_REPLAY));
    assert!(log.model.is_some());
}

#[test]
fn truncated_file_keeps_what_came_before() {
    let d = dir("truncated");
    let (p, cut) = (d.join("s.mcap"), d.join("cut.mcap"));
    sim(&p, Protocol::Spiral, 0.0, 300);
    let bytes = std::fs::read(&p).unwrap();
    std::fs::write(&cut, &bytes[..bytes.len() * 6 / 10]).unwrap();
    let log = read_log(&cut).unwrap();
    assert!(!log.complete);
    assert!(
        log.problems.iter().any(|p| p.contains("unreadable")),
        "{:?}",
        log.problems
    );
    let n = log.sensors.len();
    assert!(n > 50 && n < 300, "{n}");
    assert!(log.model.is_some(), "the attachment comes first");
    // the same first rows as the whole file
    let whole = read_log(&p).unwrap();
    assert_eq!(whole.sensors.len(), 300);
    assert_eq!(&whole.sensors.lengths[..n], &log.sensors.lengths[..]);
}

#[test]
fn missing_and_non_mcap_files_are_errors() {
    let d = dir("errors");
    let r = read_log(&d.join("nope.mcap"));
    assert!(
        matches!(&r, Err(ReplayError::Io { source, .. }) if source.kind() == std::io::ErrorKind::NotFound),
        "{r:?}"
    );
    let bad = d.join("bad.mcap");
    std::fs::write(&bad, b"this is not an mcap file at all, just text").unwrap();
    assert!(matches!(read_log(&bad), Err(ReplayError::NotMcap { .. })));
    let empty = d.join("empty.mcap");
    std::fs::write(&empty, b"").unwrap();
    assert!(matches!(read_log(&empty), Err(ReplayError::NotMcap { .. })));
}

#[test]
fn bad_records_are_reported_and_left_out() {
    let d = dir("bad");
    let p = d.join("bad.mcap");
    let mut w = LogWriter::create(&p, WriterSettings::default()).unwrap();
    let s = w.channel(TOPIC_SENSORS, SCHEMA_SENSORS).unwrap();
    let pr = w.channel(TOPIC_PRESSURES, SCHEMA_SENSORS).unwrap(); // wrong schema
    let mk = |t: u64, body: &str| {
        let ts = Time::from_ns(t);
        format!(
            r#"{{"timestamp":{{"sec":{},"nsec":{}}},{body}}}"#,
            ts.sec, ts.nsec
        )
    };
    let msgs: [(u64, String); 6] = [
        (10, mk(10, r#""lengths":[0.1,null,0.12]"#)),
        (
            20,
            mk(20, r#""lengths":[0.1,0.11,0.12],"valid":[true,false,true]"#),
        ),
        (30, mk(30, r#""lengths":[0.1,0.11]"#)), // wrong count
        (15, mk(15, r#""lengths":[0.1,0.11,0.12]"#)), // out of order
        (40, "{not json".into()),
        (50, mk(50, r#""lengths":[0.1,0.11,0.13]"#)),
    ];
    for (t, m) in &msgs {
        w.write_raw(s, *t, *t, m.as_bytes()).unwrap();
    }
    for t in [10u64, 20] {
        w.write_raw(pr, t, t, mk(t, r#""lengths":[1.0]"#).as_bytes())
            .unwrap();
    }
    w.finish().unwrap();
    let log = read_log(&p).unwrap();
    assert!(log.complete);
    assert!(log.model.is_none());
    assert_eq!(log.sensors.time_ns, vec![10, 20, 50]);
    assert_eq!(log.sensors.width, 3);
    assert!(log.sensors.lengths[0][1].is_nan());
    assert_eq!(log.sensors.valid[0], vec![true, false, true]);
    assert_eq!(log.sensors.valid[1], vec![true, false, true]);
    assert_eq!(log.sensors.lengths[1][1], 0.11);
    assert!(log.pressures.is_empty());
    // 3 bad sensor messages, 2 messages of the wrong-schema channel
    assert_eq!(log.rejected, 5, "{:?}", log.problems);
    let all = log.problems.join("\n");
    for needle in [
        "wrong",
        "out of order",
        "bad message",
        "the first message had 3",
    ] {
        if needle == "wrong" {
            assert!(all.contains("expected softskin.Pressures"), "{all}");
        } else {
            assert!(all.contains(needle), "{needle}: {all}");
        }
    }
}

/// `pressure_noise`: the log's pressures are the commanded ones plus noise
/// of that spread, and the truth (the commanded pressures' equilibrium),
/// the sensors and the markers are those of the noise-free log; the
/// metadata records it; a negative or non-finite spread is refused.
#[test]
fn pressure_noise_moves_the_logged_pressures_and_not_the_truth() {
    let d = dir("pressure-noise");
    let model = softskin_model::load("parallel-dragonskin10").unwrap();
    let run = |pressure_noise: f64, name: &str| {
        let p = d.join(name);
        let o = SimulateSettings {
            protocol: Protocol::Sweep,
            steps: 30,
            pressure_noise,
            overwrite: softskin_replay::Overwrite::Replace,
            ..SimulateSettings::default()
        };
        simulate(&model, "parallel-dragonskin10", &o, &p).map(|_| read_log(&p).unwrap())
    };
    let clean = run(0.0, "clean.mcap").unwrap();
    let noisy = run(500.0, "noisy.mcap").unwrap();
    assert_eq!(clean.truth, noisy.truth);
    assert_eq!(clean.sensors, noisy.sensors);
    assert_eq!(clean.markers, noisy.markers);
    let diffs: Vec<f64> = clean
        .pressures
        .pressures
        .iter()
        .flatten()
        .zip(noisy.pressures.pressures.iter().flatten())
        .map(|(a, b)| b - a)
        .collect();
    let n = diffs.len() as f64;
    let mean = diffs.iter().sum::<f64>() / n;
    let sd = (diffs.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
    // 496 draws: the sample spread within 10 % of 500 Pa, the mean within 4 sigma
    assert!((sd - 500.0).abs() < 50.0, "spread {sd} Pa");
    assert!(mean.abs() < 4.0 * 500.0 / n.sqrt(), "mean {mean} Pa");
    let meta = &noisy.metadata[METADATA_TRUTH];
    assert_eq!(meta["pressure_noise_pa"].parse::<f64>().unwrap(), 500.0);
    for bad in [-1.0, f64::NAN, f64::INFINITY] {
        match run(bad, "bad.mcap") {
            Err(ReplayError::Options(m)) => assert!(m.contains("--pressure-noise"), "{m}"),
            other => panic!("{bad}: {other:?}"),
        }
    }
}

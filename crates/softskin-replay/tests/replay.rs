//! Replay behaviour: the round trip, and each bad-input case of issue 4 on a
//! log the test makes itself (simulate, then truncate / corrupt / rewrite).

use softskin_replay::reader::{read_summary, Event, LogReader, RawMessage};
use softskin_replay::replay::{replay, Diagnostic, DiagnosticKind, ReplaySettings};
use softskin_replay::schema::*;
use softskin_replay::simulate::{simulate, Protocol, SimulateSettings};
use softskin_replay::{Compression, LogWriter, ReplayError, ReplaySummary, WriterSettings};
use std::collections::HashMap;
use std::fs::File;
use std::io::BufReader;
use std::path::{Path, PathBuf};

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("softskin-replay-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn sim(path: &Path, protocol: Protocol, noise: f64, samples: usize, chunk: u64) {
    let model = softskin_model::load("parallel-dragonskin10").unwrap();
    let o = SimulateSettings {
        protocol,
        noise,
        samples,
        writer: WriterSettings {
            compression: Compression::Zstd,
            chunk_size: chunk,
        },
        ..SimulateSettings::default()
    };
    simulate(&model, "parallel-dragonskin10", &o, path).unwrap();
}

fn run(
    input: &Path,
    output: &Path,
    opts: &ReplaySettings,
) -> (Result<ReplaySummary, ReplayError>, Vec<Diagnostic>) {
    let mut diags = Vec::new();
    let r = replay(input, output, opts, &mut |_| {}, &mut |d| {
        diags.push(d.clone())
    });
    (r, diags)
}

fn reconciles(s: &ReplaySummary) {
    assert_eq!(
        s.samples.input,
        s.samples.output + s.samples.rejected,
        "{s:#?}"
    );
    let by_reason: u64 = s.samples.rejected_by_reason.values().sum();
    assert_eq!(by_reason, s.samples.rejected);
}

/// Reads a whole MCAP file: messages per topic; panics on any damage.
fn read_all(path: &Path) -> HashMap<String, Vec<RawMessage>> {
    let mut f = File::open(path).unwrap();
    assert!(
        read_summary(&mut f).unwrap().is_some(),
        "finished file has a summary"
    );
    let mut out: HashMap<String, Vec<RawMessage>> = HashMap::new();
    for e in LogReader::new(BufReader::new(File::open(path).unwrap())) {
        match e.unwrap() {
            Event::Message(m) => out.entry(m.channel.topic.clone()).or_default().push(m),
            Event::BadChunk { error, .. } => panic!("bad chunk {error}"),
            Event::BadRecord { error, .. } => panic!("bad record {error}"),
            _ => {}
        }
    }
    out
}

fn no_temp_left(d: &Path) {
    for e in std::fs::read_dir(d).unwrap() {
        let n = e.unwrap().file_name().to_string_lossy().into_owned();
        assert!(!n.contains(".tmp-"), "temporary file left: {n}");
    }
}

/// Rewrites `src` into `dst`, passing each message through `f`, which may
/// drop it or give (topic, schema name, data, log time, sequence) records.
#[allow(clippy::type_complexity)]
fn rewrite(
    src: &Path,
    dst: &Path,
    mut f: impl FnMut(&RawMessage) -> Vec<(String, String, Vec<u8>, u64, u32)>,
) {
    let mut w = LogWriter::create(dst, WriterSettings::default()).unwrap();
    let mut chans = HashMap::new();
    for e in LogReader::new(BufReader::new(File::open(src).unwrap())) {
        match e.unwrap() {
            Event::Message(m) => {
                for (topic, schema, data, t, seq) in f(&m) {
                    let key = (topic.clone(), schema.clone());
                    let ch = *chans.entry(key).or_insert_with(|| {
                        let text = json_schema(&schema).unwrap_or_else(|| "{}".into());
                        w.raw_channel(
                            &topic,
                            Some((&schema, SCHEMA_ENCODING, text.as_bytes())),
                            MESSAGE_ENCODING,
                            &Default::default(),
                        )
                        .unwrap()
                    });
                    w.write_with_sequence(ch, seq, t, t, &data).unwrap();
                }
            }
            Event::Attachment {
                name,
                media_type,
                log_time,
                data,
            } => w.attach(&name, &media_type, log_time, &data).unwrap(),
            _ => {}
        }
    }
    w.finish().unwrap();
}

fn keep(m: &RawMessage) -> Vec<(String, String, Vec<u8>, u64, u32)> {
    vec![(
        m.channel.topic.clone(),
        m.channel.schema_name().to_string(),
        m.data.clone(),
        m.log_time,
        m.sequence,
    )]
}

fn every_sample_alone() -> ReplaySettings {
    let mut o = ReplaySettings::default();
    o.estimator.tracking = false;
    o
}

#[test]
fn round_trip_noise_free_estimates_equal_the_truth() {
    let d = dir("roundtrip");
    let (log, out) = (d.join("sweep.mcap"), d.join("out.mcap"));
    sim(&log, Protocol::Sweep, 0.0, 0, 64 * 1024);
    let (s, diags) = run(&log, &out, &every_sample_alone());
    let s = s.unwrap();
    assert!(diags.is_empty(), "{diags:?}");
    assert!(s.complete);
    reconciles(&s);
    assert_eq!((s.samples.input, s.samples.output), (44, 44));
    // from the output file itself: every estimate against the logged truth
    let msgs = read_all(&out);
    let truth: HashMap<u64, TruthMsg> = msgs[TOPIC_TRUTH]
        .iter()
        .map(|m| (m.log_time, serde_json::from_slice(&m.data).unwrap()))
        .collect();
    assert_eq!(msgs[TOPIC_STATE].len(), 44);
    for m in &msgs[TOPIC_STATE] {
        let e: EstimateMsg =
            softskin_replay::proto::decode_estimate(&m.channel.message_encoding, &m.data).unwrap();
        let t = truth[&m.log_time].state;
        for (a, b) in [
            (e.state.kx, t.kx),
            (e.state.ky, t.ky),
            (e.state.lambda, t.lambda),
            (e.state.alpha_max, t.alpha_max),
        ] {
            assert!(
                (a - b).abs() <= 1e-8,
                "estimate {a} vs truth {b} at {}",
                m.log_time
            );
        }
    }
    for m in &msgs[TOPIC_PREDICTED] {
        let p: PredictionMsg =
            softskin_replay::proto::decode_prediction(&m.channel.message_encoding, &m.data)
                .unwrap();
        let t = truth[&m.log_time].state;
        assert!((p.state.kx - t.kx).abs() <= 1e-8 && (p.state.ky - t.ky).abs() <= 1e-8);
    }
    // markers: the estimate's eq. 20 error is (numerically) zero
    let mk = s.markers.unwrap();
    assert!(mk.l_max > 0.02 && mk.estimate.overall.unwrap() < 1e-8);
    assert_eq!(
        mk.estimate.per_actuator.len(),
        5,
        "{:?}",
        mk.estimate.per_actuator
    );
    // Foxglove outputs, one per sample
    for t in [TOPIC_TIP, TOPIC_TF, TOPIC_PREDICTED] {
        assert_eq!(msgs[t].len(), 44, "{t}");
    }
    assert!(!msgs[TOPIC_BODY].is_empty());
    let tip =
        <fox::PoseInFrame as foxglove::Decode>::decode(&msgs[TOPIC_TIP][10].data[..]).unwrap();
    assert_eq!(tip.frame_id, FRAME_MOUNT);
    let scene =
        <fox::SceneUpdate as foxglove::Decode>::decode(&msgs[TOPIC_BODY][0].data[..]).unwrap();
    assert_eq!(
        scene.entities[0].lines.len(),
        1 + 4 + 1,
        "centerline, 4 paths, rim"
    );
    no_temp_left(&d);
}

#[test]
fn default_settings_stay_close_on_a_noisy_spiral() {
    let d = dir("spiral");
    let (log, out) = (d.join("spiral.mcap"), d.join("out.mcap"));
    sim(&log, Protocol::Spiral, 1e-4, 60, 64 * 1024);
    let (s, _) = run(&log, &out, &ReplaySettings::default());
    let s = s.unwrap();
    reconciles(&s);
    assert_eq!(s.samples.output, 60);
    let m = s.markers.unwrap();
    // one tracked point (the top-cap centre); 0.1 mm noise on an 18 mm
    // trace: the prediction is at the noise, the estimate some 1 mm off
    // (the parallel skin's weakly observed direction; see BENCHMARKS.md)
    assert!(m.predicted.overall.unwrap() < 0.02, "{m:?}");
    assert!(m.estimate.overall.unwrap() < 0.1, "{m:?}");
}

#[test]
fn truncated_file_keeps_a_finished_output_of_everything_before() {
    let d = dir("truncated");
    let (log, cut, out) = (d.join("s.mcap"), d.join("cut.mcap"), d.join("out.mcap"));
    sim(&log, Protocol::Spiral, 0.0, 300, 16 * 1024);
    let bytes = std::fs::read(&log).unwrap();
    std::fs::write(&cut, &bytes[..bytes.len() * 6 / 10]).unwrap();
    let mut o = ReplaySettings::default();
    o.estimator.tracking = false;
    let (s, _) = run(&cut, &out, &o);
    let s = s.unwrap();
    assert!(!s.complete);
    let e = s.error.as_deref().unwrap();
    assert!(e.contains("unreadable") && e.contains("cut.mcap"), "{e}");
    reconciles(&s);
    assert!(
        s.samples.output > 50 && s.samples.output < 300,
        "{}",
        s.samples.output
    );
    let msgs = read_all(&out);
    assert_eq!(msgs[TOPIC_STATE].len() as u64, s.samples.output);
    no_temp_left(&d);
}

#[test]
fn corrupt_chunk_is_reported_and_skipped() {
    let d = dir("corrupt");
    let (log, bad, out) = (d.join("s.mcap"), d.join("bad.mcap"), d.join("out.mcap"));
    sim(&log, Protocol::Spiral, 0.0, 300, 16 * 1024);
    let mut f = File::open(&log).unwrap();
    let sum = read_summary(&mut f).unwrap().unwrap();
    assert!(sum.chunk_indexes.len() >= 3, "{}", sum.chunk_indexes.len());
    let ci = &sum.chunk_indexes[1];
    let mut bytes = std::fs::read(&log).unwrap();
    let at = (ci.chunk_start_offset + ci.chunk_length - ci.compressed_size / 2) as usize;
    bytes[at] ^= 0x5a;
    std::fs::write(&bad, &bytes).unwrap();
    let (s, diags) = run(&bad, &out, &ReplaySettings::default());
    let s = s.unwrap();
    assert!(s.complete, "{:?}", s.error);
    assert_eq!(s.records.bad_chunks, 1);
    let d0 = diags
        .iter()
        .find(|d| d.kind == DiagnosticKind::Damaged)
        .unwrap();
    assert_eq!(d0.log_time, Some(ci.message_start_time));
    reconciles(&s);
    assert!(s.samples.input < 300 && s.samples.input > 100);
    // the report says what the chunk took with it: every message not read
    let lost = 4 * 300 - s.records.messages_read;
    assert!(
        d0.message.contains(&format!(
            "at byte {} ({lost} messages,",
            ci.chunk_start_offset
        )),
        "{} (lost {lost})",
        d0.message
    );
    read_all(&out);
}

#[test]
fn wrong_schema_rejects_every_sample_of_the_channel() {
    let d = dir("schema");
    let (log, bad, out) = (d.join("s.mcap"), d.join("bad.mcap"), d.join("out.mcap"));
    sim(&log, Protocol::Sweep, 0.0, 0, 64 * 1024);
    rewrite(&log, &bad, |m| {
        let mut v = keep(m);
        if m.channel.topic == TOPIC_SENSORS {
            v[0].1 = "acme.Lengths".into();
        }
        v
    });
    let (s, diags) = run(&bad, &out, &ReplaySettings::default());
    let s = s.unwrap();
    reconciles(&s);
    assert_eq!((s.samples.input, s.samples.rejected), (44, 44));
    assert_eq!(s.samples.rejected_by_reason["wrong schema"], 44);
    let d0 = &diags[0];
    assert_eq!(d0.topic, TOPIC_SENSORS);
    assert!(d0.message.contains("acme.Lengths"), "{d0}");
    assert_eq!(read_all(&out)[TOPIC_LOG].len(), 44);
}

#[test]
fn unknown_topics_are_reported_once_and_copied() {
    let d = dir("unknown");
    let (log, bad, out) = (d.join("s.mcap"), d.join("bad.mcap"), d.join("out.mcap"));
    sim(&log, Protocol::Sweep, 0.0, 0, 64 * 1024);
    rewrite(&log, &bad, |m| {
        let mut v = keep(m);
        if m.channel.topic == TOPIC_SENSORS {
            v.push((
                "/camera/notes".into(),
                "acme.Note".into(),
                b"{\"x\":1}".to_vec(),
                m.log_time,
                m.sequence,
            ));
        }
        v
    });
    let (s, diags) = run(&bad, &out, &ReplaySettings::default());
    let s = s.unwrap();
    reconciles(&s);
    assert_eq!(s.samples.output, 44);
    assert_eq!(s.records.unknown_topics["/camera/notes"], 44);
    let unknown: Vec<_> = diags
        .iter()
        .filter(|d| d.kind == DiagnosticKind::UnknownTopic)
        .collect();
    assert_eq!(unknown.len(), 1);
    assert_eq!(read_all(&out)["/camera/notes"].len(), 44);
}

fn sensors_payload(t: u64, lengths: &str) -> Vec<u8> {
    let ts = Time::from_ns(t);
    format!(
        r#"{{"timestamp":{{"sec":{},"nsec":{}}},"lengths":{lengths}}}"#,
        ts.sec, ts.nsec
    )
    .into_bytes()
}

#[test]
fn nan_inf_and_negative_lengths_are_rejected() {
    let d = dir("nan");
    let (log, bad, out) = (d.join("s.mcap"), d.join("bad.mcap"), d.join("out.mcap"));
    sim(&log, Protocol::Sweep, 0.0, 0, 64 * 1024);
    let mut k = 0;
    rewrite(&log, &bad, |m| {
        let mut v = keep(m);
        if m.channel.topic == TOPIC_SENSORS {
            k += 1;
            let bad = match k {
                5 => Some("[NaN, 0.09, 0.09, 0.09]"),
                6 => Some("[0.09, Infinity, 0.09, 0.09]"),
                7 => Some("[0.09, 0.09, -0.01, 0.09]"),
                8 => Some("[0.09, 0.09, 0.0, 0.09]"),
                _ => None,
            };
            if let Some(b) = bad {
                v[0].2 = sensors_payload(m.log_time, b);
            }
        }
        v
    });
    let (s, diags) = run(&bad, &out, &ReplaySettings::default());
    let s = s.unwrap();
    reconciles(&s);
    assert_eq!((s.samples.output, s.samples.rejected), (40, 4));
    assert_eq!(s.samples.rejected_by_reason["bad value"], 4);
    let msgs: Vec<String> = diags.iter().map(|d| d.to_string()).collect();
    assert!(
        msgs[0].contains("NaN") && msgs[0].starts_with(TOPIC_SENSORS),
        "{msgs:?}"
    );
    assert!(
        msgs[2].contains("sensor 3") && msgs[2].contains("-0.01"),
        "{msgs:?}"
    );
}

#[test]
fn missing_samples_and_readings_are_counted() {
    let d = dir("missing");
    let (log, bad, out) = (d.join("s.mcap"), d.join("bad.mcap"), d.join("out.mcap"));
    sim(&log, Protocol::Sweep, 0.0, 0, 64 * 1024);
    let mut k = 0;
    rewrite(&log, &bad, |m| {
        let mut v = keep(m);
        if m.channel.topic == TOPIC_SENSORS {
            k += 1;
            match k {
                10 | 11 => return Vec::new(), // two samples never logged
                20 => v[0].2 = sensors_payload(m.log_time, "[null, 0.09, null, 0.09]"),
                _ => {}
            }
        }
        v
    });
    let (s, diags) = run(&bad, &out, &every_sample_alone());
    let s = s.unwrap();
    reconciles(&s);
    assert_eq!(s.samples.input, 42);
    assert_eq!(s.samples.missing, 2);
    assert_eq!(s.samples.invalid_readings, 2);
    let m = diags
        .iter()
        .find(|d| d.kind == DiagnosticKind::Missing)
        .unwrap();
    assert!(m.message.contains("2 samples missing"), "{m}");
}

#[test]
fn timestamps_out_of_order_are_rejected() {
    let d = dir("order");
    let (log, bad, out) = (d.join("s.mcap"), d.join("bad.mcap"), d.join("out.mcap"));
    sim(&log, Protocol::Sweep, 0.0, 0, 64 * 1024);
    let mut k = 0;
    rewrite(&log, &bad, |m| {
        let mut v = keep(m);
        if m.channel.topic == TOPIC_SENSORS {
            k += 1;
            if k == 15 {
                v[0].3 = 1_000; // far in the past
            }
        }
        v
    });
    let (s, diags) = run(&bad, &out, &ReplaySettings::default());
    let s = s.unwrap();
    reconciles(&s);
    assert_eq!(s.samples.rejected_by_reason["out of order"], 1);
    assert_eq!(s.samples.output, 43);
    let d0 = diags
        .iter()
        .find(|d| d.kind == DiagnosticKind::OutOfOrder)
        .unwrap();
    assert_eq!(
        (d0.topic.as_str(), d0.log_time),
        (TOPIC_SENSORS, Some(1_000))
    );
}

#[test]
fn no_model_and_no_override_is_an_error_and_leaves_no_output() {
    let d = dir("nomodel");
    let (log, bad, out) = (d.join("s.mcap"), d.join("bad.mcap"), d.join("out.mcap"));
    sim(&log, Protocol::Sweep, 0.0, 0, 64 * 1024);
    let mut w = LogWriter::create(&bad, WriterSettings::default()).unwrap();
    let all = read_all(&log);
    let chp = w.channel(TOPIC_PRESSURES, SCHEMA_PRESSURES).unwrap();
    let chs = w.channel(TOPIC_SENSORS, SCHEMA_SENSORS).unwrap();
    for (i, (p, m)) in all[TOPIC_PRESSURES]
        .iter()
        .zip(&all[TOPIC_SENSORS])
        .enumerate()
    {
        w.write_with_sequence(chp, i as u32, p.log_time, p.log_time, &p.data)
            .unwrap();
        w.write_with_sequence(chs, i as u32, m.log_time, m.log_time, &m.data)
            .unwrap();
    }
    w.finish().unwrap();
    let (r, _) = run(&bad, &out, &ReplaySettings::default());
    match r {
        Err(ReplayError::NoModel { .. }) => {}
        other => panic!("{other:?}"),
    }
    assert!(!out.exists());
    no_temp_left(&d);
    // --model supplies it
    let o = ReplaySettings {
        model: Some("parallel-dragonskin10".into()),
        ..every_sample_alone()
    };
    let (s, _) = run(&bad, &out, &o);
    let s = s.unwrap();
    assert_eq!(s.samples.output, 44);
    assert!(s.model.contains("--model"));
}

#[test]
fn not_an_mcap_file_is_an_error() {
    let d = dir("garbage");
    let (bad, out) = (d.join("bad.mcap"), d.join("out.mcap"));
    std::fs::write(&bad, b"this is not an mcap file at all, just text").unwrap();
    let (r, _) = run(&bad, &out, &ReplaySettings::default());
    assert!(matches!(r, Err(ReplayError::NotMcap { .. })), "{r:?}");
    assert!(!out.exists());
}

#[test]
fn topic_and_time_selection() {
    let d = dir("select");
    let (log, out) = (d.join("s.mcap"), d.join("out.mcap"));
    sim(&log, Protocol::Sweep, 0.0, 0, 64 * 1024);
    let t = |i: u32| (f64::from(i) * 1e9 / 30.0).round() as u64;
    let o = ReplaySettings {
        topics: Some(vec![TOPIC_SENSORS.into(), TOPIC_PRESSURES.into()]),
        start: Some(t(10)),
        end: Some(t(19)),
        ..ReplaySettings::default()
    };
    let (s, _) = run(&log, &out, &o);
    let s = s.unwrap();
    reconciles(&s);
    assert_eq!(s.samples.input, 10);
    assert!(s.markers.is_none() && s.truth.is_none());
    let msgs = read_all(&out);
    assert!(!msgs.contains_key(TOPIC_MARKERS));
    assert_eq!(msgs[TOPIC_SENSORS].len(), 10);
}

/// Damage anywhere in a chunk (its record length, its header fields, its
/// compressed records) ends in a report, never an abort: the reader
/// decompresses a chunk itself within its declared size and checks its CRC
/// and record lengths before mcap parses it. Samples reconcile whenever the
/// replay runs.
#[test]
fn damaged_chunks_are_reported_never_aborted() {
    let d = dir("damaged");
    let (log, bad, out) = (d.join("s.mcap"), d.join("bad.mcap"), d.join("out.mcap"));
    sim(&log, Protocol::Spiral, 0.0, 300, 16 * 1024);
    let mut f = File::open(&log).unwrap();
    let sum = read_summary(&mut f).unwrap().unwrap();
    let ci = &sum.chunk_indexes[1];
    let bytes = std::fs::read(&log).unwrap();
    let start = ci.chunk_start_offset as usize;
    // opcode 1, length 8, start/end time 16, then uncompressed size 8
    let size_at = start + 1 + 8 + 16;
    let mut cases: Vec<(usize, Vec<u8>)> = vec![
        (size_at, u64::MAX.to_le_bytes().to_vec()),
        (
            size_at,
            (3_205_771_493_282_689_081u64).to_le_bytes().to_vec(),
        ),
        (size_at, 1u64.to_le_bytes().to_vec()),
        (start + 1, (1u64 << 62).to_le_bytes().to_vec()),
        (start + 1, 3u64.to_le_bytes().to_vec()),
    ];
    let len = ci.chunk_length as usize;
    for at in (start + 9..start + len).step_by(len / 40) {
        cases.push((at, vec![bytes[at] ^ 0x5a]));
    }
    let mut bad_chunks = 0;
    let again = ReplaySettings {
        overwrite: softskin_replay::Overwrite::Replace,
        ..ReplaySettings::default()
    };
    for (at, patch) in &cases {
        let mut b = bytes.clone();
        b[*at..*at + patch.len()].copy_from_slice(patch);
        std::fs::write(&bad, &b).unwrap();
        let (s, _) = run(&bad, &out, &again);
        if let Ok(s) = s {
            reconciles(&s);
            bad_chunks += s.records.bad_chunks;
            assert!(s.samples.input <= 300);
        }
    }
    assert!(bad_chunks >= 3, "{bad_chunks}");
    // the declared size itself: reported as a damaged header
    let mut b = bytes.clone();
    b[size_at..size_at + 8].copy_from_slice(&u64::MAX.to_le_bytes());
    std::fs::write(&bad, &b).unwrap();
    let (s, diags) = run(&bad, &out, &again);
    let s = s.unwrap();
    assert_eq!(s.records.bad_chunks, 1);
    assert!(
        diags.iter().any(|d| d.message.contains("damaged header")),
        "{diags:?}"
    );
}

#[test]
fn impossible_pressures_and_far_markers_are_flagged_and_counted() {
    let d = dir("impossible");
    let (log, bad, out) = (d.join("s.mcap"), d.join("bad.mcap"), d.join("out.mcap"));
    sim(&log, Protocol::Sweep, 0.0, 0, 64 * 1024);
    let (mut kp, mut km) = (0, 0);
    rewrite(&log, &bad, |m| {
        let mut v = keep(m);
        if m.channel.topic == TOPIC_PRESSURES {
            kp += 1;
            // -100 kPa, then 10 MPa (58 x the limit)
            let p = match kp {
                3 => Some(-100e3),
                9 => Some(10e6),
                _ => None,
            };
            if let Some(p) = p {
                let mut msg: PressuresMsg = serde_json::from_slice(&m.data).unwrap();
                msg.pressures[0] = p;
                v[0].2 = serde_json::to_vec(&msg).unwrap();
            }
        }
        if m.channel.topic == TOPIC_MARKERS {
            km += 1;
            if km == 5 {
                let mut msg: MarkersMsg = serde_json::from_slice(&m.data).unwrap();
                msg.positions[1] = Some([1e300, 0.0, 0.0]);
                v[0].2 = serde_json::to_vec(&msg).unwrap();
            }
        }
        v
    });
    let (s, diags) = run(&bad, &out, &ReplaySettings::default());
    let s = s.unwrap();
    reconciles(&s);
    // the samples are estimated (without the bad pressures), none rejected
    assert_eq!((s.samples.output, s.samples.rejected), (44, 0));
    assert_eq!(s.records.pressures.1, 2, "{:?}", s.records);
    assert_eq!(s.records.markers.1, 1, "{:?}", s.records);
    let text: Vec<String> = diags.iter().map(|d| d.to_string()).collect();
    let pressure_lines: Vec<&String> = text.iter().filter(|t| t.contains("kPa")).collect();
    assert_eq!(pressure_lines.len(), 2, "{text:?}");
    assert!(pressure_lines[0].contains("-100.0 kPa"), "{text:?}");
    assert!(pressure_lines[1].contains("10000.0 kPa"), "{text:?}");
    assert!(
        text.iter()
            .any(|t| t.starts_with(TOPIC_MARKERS) && t.contains("marker 2")),
        "{text:?}"
    );
    // every flag is a line on /softskin/log too
    let logged = read_all(&out)[TOPIC_LOG].len() as u64;
    assert_eq!(logged, s.diagnostics);
    // and the eq. 20 error stays that of a good log (no 1e300 in the mean)
    let m = s.markers.as_ref().expect("markers");
    let e20 = m.estimate.overall.expect("scored");
    assert!(e20.is_finite() && e20 < 0.05, "{m:?}");
    assert_eq!(m.estimate.samples, 43, "{m:?}");
}

#[test]
fn a_truncated_input_is_said_on_the_softskin_log_topic() {
    let d = dir("truncated-log");
    let (log, cut, out) = (d.join("s.mcap"), d.join("cut.mcap"), d.join("out.mcap"));
    sim(&log, Protocol::Spiral, 0.0, 100, 16 * 1024);
    let bytes = std::fs::read(&log).unwrap();
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    let (s, _) = run(&cut, &out, &every_sample_alone());
    let s = s.unwrap();
    assert!(!s.complete);
    let lines: Vec<fox::Log> = read_all(&out)[TOPIC_LOG]
        .iter()
        .map(|m| <fox::Log as foxglove::Decode>::decode(&m.data[..]).unwrap())
        .collect();
    let last = lines.last().expect("a log line");
    assert_eq!(last.level, fox::log::Level::Error as i32, "{last:?}");
    assert!(last.message.contains("unreadable"), "{last:?}");
    assert!(last.message.contains("cut.mcap"), "{last:?}");
}

#[test]
fn the_input_and_existing_outputs_are_never_overwritten() {
    let d = dir("outputs");
    let (log, out) = (d.join("s.mcap"), d.join("out.mcap"));
    sim(&log, Protocol::Spiral, 0.0, 20, 16 * 1024);
    let before = std::fs::read(&log).unwrap();
    let link = d.join("link.mcap");
    let _ = std::fs::remove_file(&link);
    std::os::unix::fs::symlink(&log, &link).unwrap();
    for o in [&log, &link] {
        for overwrite in [
            softskin_replay::Overwrite::Refuse,
            softskin_replay::Overwrite::Replace,
        ] {
            let opts = ReplaySettings {
                overwrite,
                ..ReplaySettings::default()
            };
            let (r, _) = run(&log, o, &opts);
            let e = r.unwrap_err().to_string();
            assert!(e.contains("is the input"), "{e}");
        }
    }
    assert_eq!(std::fs::read(&log).unwrap(), before);
    std::fs::write(&out, b"keep me").unwrap();
    let (r, _) = run(&log, &out, &ReplaySettings::default());
    assert!(r.unwrap_err().to_string().contains("exists"));
    assert_eq!(std::fs::read(&out).unwrap(), b"keep me");
    let opts = ReplaySettings {
        overwrite: softskin_replay::Overwrite::Replace,
        ..ReplaySettings::default()
    };
    let (r, _) = run(&log, &out, &opts);
    assert_eq!(r.unwrap().samples.output, 20);
    let (r, _) = run(&log, Path::new("/dev/null"), &opts);
    assert!(r.unwrap_err().to_string().contains("device"));
    no_temp_left(&d);
}

#[test]
fn a_model_for_another_skin_is_named_as_a_mismatch() {
    let d = dir("mismatch");
    let (log, out) = (d.join("s.mcap"), d.join("out.mcap"));
    sim(&log, Protocol::Spiral, 0.0, 20, 16 * 1024);
    let opts = ReplaySettings {
        model: Some("twisting-dragonskin10".into()),
        ..ReplaySettings::default()
    };
    let (s, diags) = run(&log, &out, &opts);
    s.unwrap();
    let m: Vec<&Diagnostic> = diags
        .iter()
        .filter(|d| d.kind == DiagnosticKind::ModelMismatch)
        .collect();
    assert_eq!(m.len(), 1, "{diags:?}");
    assert!(m[0].message.contains("parallel-dragonskin10"), "{}", m[0]);
    // the same skin under another name (a calibrated copy) is no mismatch
    let opts = ReplaySettings {
        model: Some("parallel-dragonskin10".into()),
        overwrite: softskin_replay::Overwrite::Replace,
        ..ReplaySettings::default()
    };
    let (_, diags) = run(&log, &out, &opts);
    assert!(diags
        .iter()
        .all(|d| d.kind != DiagnosticKind::ModelMismatch));
}

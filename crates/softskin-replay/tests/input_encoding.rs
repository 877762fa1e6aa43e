//! The inputs' protobuf form (`softskin simulate --encoding protobuf`,
//! docs/log-format.md): a protobuf log holds the same numbers as its JSON
//! twin (the same seed), reads into the same columns and replays to the
//! same bytes of every `softskin.*` output; bad protobuf records are
//! reported and counted as bad JSON ones are; a channel whose encoding and
//! schema do not pair is rejected.

use softskin_replay::proto::{
    MarkersProto, SensorLengthsProto, Timestamp, PROTOBUF, SCHEMA_TRUTH_PROTO,
};
use softskin_replay::reader::{Event, LogReader, RawMessage};
use softskin_replay::replay::{replay, Diagnostic, DiagnosticKind, ReplaySettings};
use softskin_replay::schema::*;
use softskin_replay::simulate::{simulate, Protocol, SimulateSettings};
use softskin_replay::{read_log, LogWriter, Overwrite, ReplaySummary, WriterSettings};
use std::collections::{BTreeMap, HashMap};
use std::fs::File;
use std::io::BufReader;
use std::path::{Path, PathBuf};

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("softskin-encoding-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn sim(path: &Path, protocol: Protocol, encoding: InputEncoding) {
    let model = softskin_model::load("parallel-dragonskin10").unwrap();
    let o = SimulateSettings {
        protocol,
        noise: 1e-4,
        samples: 200,
        // a marker noise that hides some markers would need a seen flag;
        // the sweep's rim markers and the spiral's centre are all seen
        encoding,
        overwrite: Overwrite::Replace,
        ..SimulateSettings::default()
    };
    simulate(&model, "parallel-dragonskin10", &o, path).unwrap();
}

fn run(input: &Path, output: &Path) -> (ReplaySummary, Vec<Diagnostic>) {
    let mut diags = Vec::new();
    let opts = ReplaySettings {
        overwrite: Overwrite::Replace,
        ..ReplaySettings::default()
    };
    let s = replay(input, output, &opts, &mut |_| {}, &mut |d| {
        diags.push(d.clone())
    })
    .unwrap();
    (s, diags)
}

/// Every message of a finished file by topic: (encoding, schema, data).
fn messages(path: &Path) -> BTreeMap<String, Vec<(String, String, Vec<u8>)>> {
    let mut by_topic: BTreeMap<String, Vec<_>> = BTreeMap::new();
    for e in LogReader::new(BufReader::new(File::open(path).unwrap())) {
        if let Event::Message(m) = e.unwrap() {
            by_topic.entry(m.channel.topic.clone()).or_default().push((
                m.channel.message_encoding.clone(),
                m.channel.schema_name().to_string(),
                m.data,
            ));
        }
    }
    by_topic
}

#[test]
fn a_protobuf_log_replays_as_its_json_twin() {
    let d = dir("twin");
    for protocol in [Protocol::Spiral, Protocol::Sweep] {
        let (json, proto) = (d.join("json.mcap"), d.join("proto.mcap"));
        sim(&json, protocol, InputEncoding::Json);
        sim(&proto, protocol, InputEncoding::Protobuf);
        // the inputs: each topic in its encoding, the protobuf one smaller
        let (mj, mp) = (messages(&json), messages(&proto));
        for topic in [TOPIC_SENSORS, TOPIC_PRESSURES, TOPIC_MARKERS, TOPIC_TRUTH] {
            assert_eq!(mj[topic].len(), mp[topic].len(), "{topic}");
            assert!(mj[topic].iter().all(|m| m.0 == MESSAGE_ENCODING));
            assert!(mp[topic].iter().all(|m| m.0 == PROTOBUF));
            let bytes =
                |v: &[(String, String, Vec<u8>)]| v.iter().map(|m| m.2.len()).sum::<usize>();
            assert!(
                bytes(&mp[topic]) < bytes(&mj[topic]),
                "{topic}: {} protobuf bytes against {} JSON",
                bytes(&mp[topic]),
                bytes(&mj[topic])
            );
        }
        assert_eq!(mp[TOPIC_TRUTH][0].1, SCHEMA_TRUTH_PROTO);
        // the same columns (Debug: NaN for an unseen marker prints alike)
        let (lj, lp) = (read_log(&json).unwrap(), read_log(&proto).unwrap());
        assert!(
            lj.problems.is_empty() && lp.problems.is_empty(),
            "{:?}",
            lp.problems
        );
        assert_eq!(format!("{:?}", lj.sensors), format!("{:?}", lp.sensors));
        assert_eq!(format!("{:?}", lj.pressures), format!("{:?}", lp.pressures));
        assert_eq!(format!("{:?}", lj.markers), format!("{:?}", lp.markers));
        assert_eq!(format!("{:?}", lj.truth), format!("{:?}", lp.truth));
        // the same replay: counts, errors and the outputs' bytes
        let (oj, op) = (d.join("out-json.mcap"), d.join("out-proto.mcap"));
        let ((sj, dj), (sp, dp)) = (run(&json, &oj), run(&proto, &op));
        assert!(dj.is_empty() && dp.is_empty(), "{dp:?}");
        assert_eq!(sj.samples, sp.samples);
        assert_eq!(sj.samples.output, mj[TOPIC_SENSORS].len() as u64);
        assert_eq!(format!("{:?}", sj.markers), format!("{:?}", sp.markers));
        assert_eq!(format!("{:?}", sj.truth), format!("{:?}", sp.truth));
        let (rj, rp) = (messages(&oj), messages(&op));
        for topic in [TOPIC_STATE, TOPIC_PREDICTED, "/softskin/tip", "/tf"] {
            assert_eq!(rj[topic], rp[topic], "{topic}");
        }
        // the output's copies of the inputs keep their encoding, and the
        // output reads back (estimates and inputs)
        assert_eq!(rp[TOPIC_SENSORS], mp[TOPIC_SENSORS]);
        let back = read_log(&op).unwrap();
        assert!(back.problems.is_empty(), "{:?}", back.problems);
        assert_eq!(format!("{:?}", back.sensors), format!("{:?}", lp.sensors));
        assert_eq!(
            format!("{:?}", back.estimates),
            format!("{:?}", read_log(&oj).unwrap().estimates)
        );
    }
}

/// Rewrites `src` into `dst`, each message through `f` (its new data, or
/// `None` to keep it), every channel with its own schema and encoding.
fn rewrite(src: &Path, dst: &Path, mut f: impl FnMut(&RawMessage) -> Option<Vec<u8>>) {
    let mut w = LogWriter::create(dst, WriterSettings::default()).unwrap();
    let mut chans = HashMap::new();
    for e in LogReader::new(BufReader::new(File::open(src).unwrap())) {
        match e.unwrap() {
            Event::Message(m) => {
                let ch = *chans.entry(m.channel.id).or_insert_with(|| {
                    let s = m.channel.schema.as_deref().unwrap();
                    w.raw_channel(
                        &m.channel.topic,
                        Some((&s.name, &s.encoding, &s.data)),
                        &m.channel.message_encoding,
                        &Default::default(),
                    )
                    .unwrap()
                });
                let data = f(&m).unwrap_or_else(|| m.data.clone());
                w.write_with_sequence(ch, m.sequence, m.log_time, m.log_time, &data)
                    .unwrap();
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

#[test]
fn bad_protobuf_records_are_reported_and_counted() {
    use prost::Message;
    let d = dir("bad");
    let (log, bad, out) = (d.join("p.mcap"), d.join("bad.mcap"), d.join("out.mcap"));
    sim(&log, Protocol::Sweep, InputEncoding::Protobuf);
    let (mut k, mut km) = (0, 0);
    rewrite(&log, &bad, |m| {
        let ts = Some(Timestamp {
            seconds: (m.log_time / 1_000_000_000) as i64,
            nanos: (m.log_time % 1_000_000_000) as i32,
        });
        let sensors = |lengths: Vec<f64>| {
            SensorLengthsProto {
                timestamp: ts,
                lengths,
                valid: vec![],
            }
            .encode_to_vec()
        };
        match m.channel.topic.as_str() {
            TOPIC_SENSORS => {
                k += 1;
                match k {
                    // not protobuf at all (a truncated varint key)
                    3 => Some(vec![0xff; 5]),
                    // a negative length
                    4 => Some(sensors(vec![0.09, 0.09, -0.01, 0.09])),
                    // infinity is a bad value; NaN is "no reading"
                    5 => Some(sensors(vec![0.09, f64::INFINITY, 0.09, 0.09])),
                    6 => Some(sensors(vec![f64::NAN, 0.09, 0.09, 0.09])),
                    _ => None,
                }
            }
            TOPIC_MARKERS => {
                km += 1;
                (km == 7).then(|| {
                    MarkersProto {
                        timestamp: ts,
                        frame_id: FRAME_MOUNT.into(),
                        reference: vec![0.0; 5],
                        positions: vec![0.0; 6],
                    }
                    .encode_to_vec()
                })
            }
            _ => None,
        }
    });
    let (s, diags) = run(&bad, &out);
    assert_eq!(s.samples.input, s.samples.output + s.samples.rejected);
    assert_eq!(s.samples.rejected, 3, "{s:#?}");
    assert_eq!(s.samples.rejected_by_reason["bad message"], 1);
    assert_eq!(s.samples.rejected_by_reason["bad value"], 2);
    assert_eq!(s.samples.invalid_readings, 1, "the NaN reading");
    let text: Vec<String> = diags.iter().map(|d| d.to_string()).collect();
    let of = |kind: DiagnosticKind, topic: &str| {
        diags
            .iter()
            .filter(|d| d.kind == kind && d.topic == topic)
            .count()
    };
    assert_eq!(of(DiagnosticKind::BadMessage, TOPIC_SENSORS), 1, "{text:?}");
    assert_eq!(of(DiagnosticKind::BadValue, TOPIC_SENSORS), 2, "{text:?}");
    assert_eq!(of(DiagnosticKind::BadMessage, TOPIC_MARKERS), 1, "{text:?}");
    assert!(
        text.iter().any(|t| t.contains("5 reference coordinates")),
        "{text:?}"
    );
    // read_log leaves out the two records that do not decode, one line
    // each (the values are replay's to check)
    let l = read_log(&bad).unwrap();
    assert_eq!(l.rejected, 2, "{:?}", l.problems);
    assert!(l.problems[0].contains("invalid varint"), "{:?}", l.problems);
}

#[test]
fn an_encoding_and_a_schema_that_do_not_pair_are_rejected() {
    use softskin_replay::proto::is_input_channel;
    let ok = [
        (TOPIC_SENSORS, "json", SCHEMA_SENSORS, "jsonschema"),
        (TOPIC_SENSORS, PROTOBUF, SCHEMA_SENSORS, PROTOBUF),
        (TOPIC_TRUTH, "json", SCHEMA_TRUTH, "jsonschema"),
        (TOPIC_TRUTH, PROTOBUF, SCHEMA_TRUTH_PROTO, PROTOBUF),
    ];
    for (topic, enc, name, senc) in ok {
        assert!(
            is_input_channel(topic, enc, Some((name, senc))),
            "{topic} {enc}"
        );
    }
    let wrong = [
        // protobuf messages with a JSON Schema, and the reverse
        (TOPIC_SENSORS, PROTOBUF, SCHEMA_SENSORS, "jsonschema"),
        (TOPIC_SENSORS, "json", SCHEMA_SENSORS, PROTOBUF),
        // the truth's protobuf message is TruthState, not the bare State
        (TOPIC_TRUTH, PROTOBUF, SCHEMA_TRUTH, PROTOBUF),
        (TOPIC_PRESSURES, PROTOBUF, SCHEMA_SENSORS, PROTOBUF),
        (TOPIC_SENSORS, "cdr", SCHEMA_SENSORS, "ros2msg"),
    ];
    for (topic, enc, name, senc) in wrong {
        assert!(
            !is_input_channel(topic, enc, Some((name, senc))),
            "{topic} {enc} {name} {senc}"
        );
    }
    assert!(!is_input_channel(TOPIC_SENSORS, PROTOBUF, None));
}

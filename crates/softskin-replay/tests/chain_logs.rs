//! Logs of arms of several segments (issue 21): `simulate_chain` writes
//! the chain's equilibria in the chain layout (docs/log-format.md,
//! "Chains"), `read_log` reads them back, and `replay` puts them through
//! the chain estimator and the open-loop prediction, with the bad-input
//! guarantees of a segment's replay.

use nalgebra::Point3;
use softskin_core::chain::Chain;
use softskin_core::mechanics::EquilibriumSettings;
use softskin_core::{State, MAX_PATHS};
use softskin_model::{chain_preset_names, load_chain, ChainFile, ChainModel};
use softskin_replay::reader::{Event, LogReader, RawMessage};
use softskin_replay::replay::{replay, Diagnostic, ReplaySettings};
use softskin_replay::schema::*;
use softskin_replay::simulate::{Protocol, SimulateSettings};
use softskin_replay::{read_log, simulate_chain, ReplayError, ReplaySummary};
use std::collections::HashMap;
use std::fs::File;
use std::io::BufReader;
use std::path::{Path, PathBuf};

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("softskin-chain-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn settings(protocol: Protocol, noise: f64) -> SimulateSettings {
    SimulateSettings {
        protocol,
        noise,
        steps: 3,
        samples: 60,
        ..SimulateSettings::default()
    }
}

fn run(input: &Path, output: &Path, opts: &ReplaySettings) -> (ReplaySummary, Vec<Diagnostic>) {
    let mut diags = Vec::new();
    let s = replay(input, output, opts, &mut |_| {}, &mut |d| {
        diags.push(d.clone())
    })
    .unwrap();
    assert_eq!(
        s.samples.input,
        s.samples.output + s.samples.rejected,
        "the samples reconcile: {s:#?}"
    );
    (s, diags)
}

fn messages(path: &Path) -> HashMap<String, Vec<RawMessage>> {
    let mut out: HashMap<String, Vec<RawMessage>> = HashMap::new();
    for e in LogReader::new(BufReader::new(File::open(path).unwrap())) {
        if let Event::Message(m) = e.unwrap() {
            out.entry(m.channel.topic.clone()).or_default().push(m);
        }
    }
    out
}

/// The chain's equilibria along `pressures` (flat, base segment first),
/// solved here as the simulation should have, with the sensor memory
/// committed sample by sample: the states and the concatenated lengths.
fn equilibria(chain: &Chain, pressures: &[Vec<f64>]) -> Vec<(Vec<State>, Vec<f64>)> {
    let n = chain.len();
    let mut mem = chain.initial_memory();
    let mut warm: Option<Vec<State>> = None;
    let mut buf = [0.0; MAX_PATHS];
    pressures
        .iter()
        .map(|flat| {
            let mut rows = Vec::new();
            let mut at = 0;
            for l in chain.links() {
                let na = l.segment.n_actuators();
                rows.push(&flat[at..at + na]);
                at += na;
            }
            let eq = chain
                .solve(
                    &rows,
                    &mem[..n],
                    warm.as_deref(),
                    &EquilibriumSettings::default(),
                )
                .unwrap();
            let mut lengths = Vec::new();
            for i in 0..n {
                let m = eq.sensor_lengths(chain, i, &mut buf);
                lengths.extend_from_slice(&buf[..m]);
            }
            for (i, l) in chain.links().iter().enumerate() {
                mem[i].commit(&l.segment, &eq.paths[i]);
            }
            warm = Some(eq.states().to_vec());
            (eq.states().to_vec(), lengths)
        })
        .collect()
}

#[test]
fn a_chain_log_holds_each_segments_equilibrium_in_the_chain_layout() {
    let d = dir("layout");
    for name in chain_preset_names() {
        let model = load_chain(name).unwrap();
        let chain = &model.chain;
        for (protocol, encoding) in [
            (Protocol::Sweep, InputEncoding::Json),
            (Protocol::Spiral, InputEncoding::Protobuf),
        ] {
            let path = d.join(format!("{name}-{}.mcap", protocol.name()));
            let o = SimulateSettings {
                encoding,
                ..settings(protocol, 0.0)
            };
            let s = simulate_chain(&model, name, &o, &path).unwrap();
            let log = read_log(&path).unwrap();
            assert!(
                log.complete && log.problems.is_empty(),
                "{:?}",
                log.problems
            );
            assert!(log.model.is_none(), "a chain's log has no segment model");
            let read = log.chain.as_ref().expect("the chain from the attachment");
            assert_eq!(read.models, model.models, "{name}: every segment inline");
            assert_eq!(read.chain, *chain, "{name}: the same arm");
            let truth = log.truth_states.as_ref().expect("/truth/states");
            assert!(log.truth.is_none(), "not /truth/state");
            assert_eq!(truth.states.len(), s.samples);
            assert_eq!(log.sensors.len(), s.samples);
            let n_sensors: usize = chain.links().iter().map(|l| l.segment.n_sensors()).sum();
            assert_eq!(
                log.sensors.width, n_sensors,
                "{name}: the segments' sensors side by side"
            );
            if protocol == Protocol::Sweep {
                // each actuator of each segment alone, base segment first
                let n_act: usize = chain.links().iter().map(|l| l.segment.n_actuators()).sum();
                assert_eq!(s.samples, n_act * (o.steps + 1));
                let p = &log.pressures.pressures;
                let last_of_first = p[o.steps].iter().position(|&x| x > 0.0);
                assert_eq!(last_of_first, Some(0), "the base's first actuator first");
            }
            let expected = equilibria(chain, &log.pressures.pressures);
            for (k, (states, lengths)) in expected.iter().enumerate() {
                for (i, q) in states.iter().enumerate() {
                    let a = q.to_array();
                    let b = truth.states[k][i];
                    assert!(
                        (0..4).all(|c| (a[c] - b[c]).abs() <= 1e-12 * (1.0 + a[c].abs())),
                        "{name} sample {k} segment {i}: {a:?} vs {b:?}"
                    );
                }
                for (j, l) in lengths.iter().enumerate() {
                    assert!(
                        (log.sensors.lengths[k][j] - l).abs() < 1e-15,
                        "{name} {k} {j}"
                    );
                }
                // the markers are on the tip's top plane, in the base frame
                let tip = chain.tip_pose(states);
                for (r, p) in log.markers.reference.iter().zip(&log.markers.positions[k]) {
                    let x = tip * Point3::new(r[0], r[1], 0.0);
                    let dist = (x - Point3::new(p[0], p[1], p[2])).norm();
                    assert!(dist < 1e-12, "{name} {k}: marker {dist} m off");
                }
            }
        }
    }
}

#[test]
fn set_changes_the_truth_chain_only_and_bad_requests_are_typed_errors() {
    let d = dir("set");
    let model = load_chain("arm2-dragonskin10").unwrap();
    let path = d.join("payload.mcap");
    let o = SimulateSettings {
        set: vec!["payload.mass=0.05".into()],
        ..settings(Protocol::Sweep, 0.0)
    };
    simulate_chain(&model, "arm2-dragonskin10", &o, &path).unwrap();
    let log = read_log(&path).unwrap();
    assert_eq!(log.chain.as_ref().unwrap().chain.payload().mass, 0.0);
    let meta = &log.metadata[METADATA_TRUTH];
    let truth: ChainModel = ChainFile::from_toml_str(&meta["truth_toml"]).unwrap();
    assert_eq!(truth.chain.payload().mass, 0.05);
    assert_eq!(meta["effects"], "payload.mass=0.05");

    let refused = |o: SimulateSettings, what: &str| {
        let out = d.join("refused.mcap");
        match simulate_chain(&model, "arm2-dragonskin10", &o, &out) {
            Err(ReplayError::Options(m)) => assert!(m.contains(what), "{m}"),
            other => panic!("{what}: {other:?}"),
        }
        assert!(!out.exists(), "no output for a refused request");
    };
    refused(settings(Protocol::Square, 0.0), "square");
    refused(
        SimulateSettings {
            set: vec!["payload.mass=0.0".into()],
            ..settings(Protocol::Sweep, 0.0)
        },
        "changes nothing",
    );
    refused(
        SimulateSettings {
            samples: 1,
            ..settings(Protocol::Spiral, 0.0)
        },
        "--samples",
    );
    match simulate_chain(
        &model,
        "arm2-dragonskin10",
        &SimulateSettings {
            set: vec!["segments[0].model.body.mass=-1".into()],
            ..settings(Protocol::Sweep, 0.0)
        },
        &d.join("bad.mcap"),
    ) {
        Err(ReplayError::Model { error, .. }) => assert!(error.to_string().contains("body.mass")),
        other => panic!("{other:?}"),
    }
}

#[test]
fn a_chain_log_replays_through_the_chain_estimator() {
    let d = dir("replay");
    for name in chain_preset_names() {
        let model = load_chain(name).unwrap();
        let n = model.chain.len();
        let log = d.join(format!("{name}.mcap"));
        simulate_chain(&model, name, &settings(Protocol::Spiral, 0.0), &log).unwrap();
        let out = d.join(format!("{name}.replay.mcap"));
        let (s, diags) = run(&log, &out, &ReplaySettings::default());
        assert!(diags.is_empty(), "{diags:?}");
        assert!(s.complete);
        assert_eq!((s.samples.input, s.samples.output), (60, 60));
        let c = s.chain.as_ref().expect("a chain's summary");
        assert_eq!(c.segments, n);
        // exact readings and the right model: the truth back, both ways
        for i in 0..n {
            for comp in 0..4 {
                assert!(c.estimate_rms_error[i][comp] < 1e-6, "{name} {i}: {c:?}");
                assert!(c.predicted_rms_error[i][comp] < 1e-9, "{name} {i}: {c:?}");
            }
        }
        let m = s.markers.as_ref().unwrap();
        assert!(m.estimate.mean_distance < 1e-7, "{m:?}");
        let msgs = messages(&out);
        for i in 0..n {
            assert_eq!(msgs[&segment_topic(i, "state")].len(), 60);
            assert_eq!(msgs[&segment_topic(i, "predicted")].len(), 60);
        }
        assert_eq!(msgs[TOPIC_TIP].len(), 60);
        for topic in [
            TOPIC_SENSORS,
            TOPIC_PRESSURES,
            TOPIC_MARKERS,
            TOPIC_TRUTH_STATES,
        ] {
            assert_eq!(msgs[topic].len(), 60, "{topic}: the input copied");
        }
        // the transforms chain the segments' top caps from the mount
        use softskin_replay::foxglove::Decode;
        let tf = fox::FrameTransforms::decode(&msgs[TOPIC_TF][0].data[..]).unwrap();
        let children: Vec<&str> = tf
            .transforms
            .iter()
            .map(|t| t.child_frame_id.as_str())
            .collect();
        assert!(children.contains(&FRAME_TOP_CAP));
        for i in 0..n {
            let child = format!("softskin/segments/{i}/top_cap");
            let t = tf
                .transforms
                .iter()
                .find(|t| t.child_frame_id == child)
                .unwrap();
            let parent = if i == 0 {
                FRAME_MOUNT.to_string()
            } else {
                format!("softskin/segments/{}/top_cap", i - 1)
            };
            assert_eq!(t.parent_frame_id, parent);
            let q = t.rotation.unwrap();
            let norm = (q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w).sqrt();
            assert!((norm - 1.0).abs() < 1e-12);
        }
        let read = read_log(&out).unwrap();
        assert!(read.chain.is_some(), "the output describes itself too");
        assert!(read.problems.is_empty(), "{:?}", read.problems);
        assert_eq!(read.segment_estimates.len(), n);
        assert_eq!(read.segment_predictions.len(), n);
        let truth = read.truth_states.as_ref().unwrap();
        for (i, e) in &read.segment_estimates {
            assert_eq!(e.state.len(), 60);
            assert_eq!(e.width, model.chain.links()[*i].segment.n_sensors());
            for (k, q) in e.state.iter().enumerate() {
                let d = (0..4)
                    .map(|c| (q[c] - truth.states[k][*i][c]).abs())
                    .fold(0.0, f64::max);
                assert!(d < 1e-5, "segment {i} sample {k}: {d}");
            }
            assert_eq!(
                read.segment_predictions[i].width,
                model.chain.links()[*i].segment.n_actuators()
            );
        }
    }
}

#[test]
fn on_a_wrong_model_the_chain_replay_beats_the_open_loop_prediction() {
    // a hidden 50 g payload at the tip; 0.1 mm sensor noise
    let d = dir("payload");
    let model = load_chain("arm2-dragonskin10").unwrap();
    let log = d.join("payload.mcap");
    let o = SimulateSettings {
        set: vec!["payload.mass=0.05".into()],
        samples: 150,
        ..settings(Protocol::Spiral, 1e-4)
    };
    simulate_chain(&model, "arm2-dragonskin10", &o, &log).unwrap();
    let (s, _) = run(&log, &d.join("out.mcap"), &ReplaySettings::default());
    let c = s.chain.unwrap();
    let rms = |v: &[[f64; 4]]| {
        (v.iter().map(|e| e[0] * e[0] + e[1] * e[1]).sum::<f64>() / v.len() as f64).sqrt()
    };
    let (e, p) = (rms(&c.estimate_rms_error), rms(&c.predicted_rms_error));
    assert!(
        e < 0.6 * p,
        "RMS curvature error: estimate {e} 1/m, prediction {p} 1/m"
    );
    let m = s.markers.unwrap();
    assert!(
        m.estimate.overall.unwrap() < m.predicted.overall.unwrap(),
        "eq. 20: {m:?}"
    );
}

#[test]
fn a_damaged_chain_log_keeps_a_finished_output_and_bad_values_are_reported() {
    let d = dir("damaged");
    let model = load_chain("arm2-dragonskin10").unwrap();
    let log = d.join("whole.mcap");
    let o = SimulateSettings {
        samples: 300,
        writer: softskin_replay::WriterSettings {
            compression: softskin_replay::Compression::Zstd,
            chunk_size: 16 * 1024,
        },
        ..settings(Protocol::Spiral, 0.0)
    };
    simulate_chain(&model, "arm2-dragonskin10", &o, &log).unwrap();
    let bytes = std::fs::read(&log).unwrap();
    let cut = d.join("cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() * 6 / 10]).unwrap();
    let out = d.join("cut.replay.mcap");
    let (s, _) = run(&cut, &out, &ReplaySettings::default());
    assert!(!s.complete);
    assert!(s.error.is_some());
    assert!(
        s.samples.output > 50 && s.samples.output < 300,
        "{}",
        s.samples.output
    );
    let msgs = messages(&out);
    assert_eq!(
        msgs[&segment_topic(0, "state")].len() as u64,
        s.samples.output
    );
    use softskin_replay::foxglove::Decode;
    let said = msgs[TOPIC_LOG].iter().any(|m| {
        let line = fox::Log::decode(&m.data[..]).unwrap();
        line.level == fox::log::Level::Error as i32 && line.message.contains("ends early")
    });
    assert!(said, "the output's log says where the input ended");

    // without the pressures (not selected) the chain is estimated from its
    // sensors alone, and nothing is predicted
    let o = ReplaySettings {
        topics: Some(vec![TOPIC_SENSORS.into(), TOPIC_MARKERS.into()]),
        ..ReplaySettings::default()
    };
    let (s, _) = run(&log, &d.join("sensors-only.mcap"), &o);
    assert_eq!(s.samples.output, 300);
    let msgs = messages(&d.join("sensors-only.mcap"));
    assert!(!msgs.contains_key(&segment_topic(0, "predicted")));
    assert!(
        !msgs.contains_key(TOPIC_PRESSURES),
        "not selected, not copied"
    );
    let c = s.chain.unwrap();
    assert!(c.predicted_rms_error.is_empty());
    assert!(c.estimate_rms_error[0][0] < 0.05, "{c:?}");

    // the options with a chain counterpart set the chain estimator (the
    // summary says so); the others are refused, named
    let mut o = ReplaySettings::default();
    o.estimator_overrides.sensor_noise = Some(2e-4);
    o.estimator_overrides.model_error = Some(vec![0.5, 0.5, 0.01, 0.05]);
    let (s, _) = run(&log, &d.join("tuned.mcap"), &o);
    let e = &s.chain.unwrap().estimator;
    assert_eq!(e.sensor_noise.value, 2e-4);
    assert_eq!(
        e.sensor_noise.source,
        softskin_replay::summary::SettingSource::Option
    );
    assert_eq!(e.model_noise.value, [0.5, 0.5, 0.01, 0.05]);
    assert_eq!(
        e.pressure_walk.source,
        softskin_replay::summary::SettingSource::Default
    );
    // without tracking every sample is a cold tick, with its wide prior:
    // the posterior spread stays as wide as the first sample's, where the
    // tracked replay's narrows
    let mut o = ReplaySettings::default();
    o.estimator.tracking = false;
    let (cold, _) = run(&log, &d.join("cold.mcap"), &o);
    assert_eq!(cold.samples.output, 300);
    run(&log, &d.join("warm.mcap"), &ReplaySettings::default());
    let kx_var = |p: &str| {
        let e = &read_log(&d.join(p)).unwrap().segment_estimates[&0];
        (e.covariance[0][0][0], e.covariance[299][0][0])
    };
    let (c0, c299) = kx_var("cold.mcap");
    let (w0, w299) = kx_var("warm.mcap");
    assert_eq!(c0, w0, "the first sample is cold in both");
    assert!(c299 > 0.3 * c0, "cold: {c0} .. {c299}");
    assert!(w299 < 0.5 * c299, "tracked: {w299} against cold {c299}");
    let mut o = ReplaySettings::default();
    o.estimator_overrides.model_error_ticks = Some(10.0);
    match replay(&log, &d.join("x.mcap"), &o, &mut |_| {}, &mut |_| {}) {
        Err(ReplayError::Options(m)) => assert!(m.contains("model_error_ticks"), "{m}"),
        r => panic!("{r:?}"),
    }
    let mut o = ReplaySettings::default();
    o.estimator_overrides.sensor_noise = Some(-1.0);
    match replay(&log, &d.join("x.mcap"), &o, &mut |_| {}, &mut |_| {}) {
        Err(ReplayError::Options(m)) => assert!(m.contains("sensor_noise"), "{m}"),
        r => panic!("{r:?}"),
    }
    assert!(!d.join("x.mcap").exists());
}

#[test]
fn on_a_right_model_the_chain_replay_keeps_near_the_prediction() {
    // the exact-model test keeps the estimate near the model where the
    // sensors cannot fault it: eq. 20 1.14-1.16 x the prediction's on the
    // chain presets' spirals (docs/chains.md; issue 14's 1.15 x is at its
    // edge); without the test it was 8-10 x. This guards the 1.3 x.
    let d = dir("right");
    for name in chain_preset_names() {
        let model = load_chain(name).unwrap();
        let log = d.join(format!("{name}.mcap"));
        let o = SimulateSettings {
            samples: 300,
            seed: 7,
            ..settings(Protocol::Spiral, 1e-4)
        };
        simulate_chain(&model, name, &o, &log).unwrap();
        let out = d.join(format!("{name}.replay.mcap"));
        let (s, _) = run(&log, &out, &ReplaySettings::default());
        let m = s.markers.unwrap();
        let (e, p) = (m.estimate.overall.unwrap(), m.predicted.overall.unwrap());
        assert!(e < 1.3 * p, "{name}: eq. 20 estimate {e}, prediction {p}");
    }
}

#[test]
fn a_stuck_sensor_of_a_chain_is_flagged_in_the_replay() {
    // arm2, the truth = the model, 0.1 mm noise; the base segment's sensor
    // 1 (the log's second length) frozen from sample 100 on
    let d = dir("stuck");
    let model = load_chain("arm2-dragonskin10").unwrap();
    let log = d.join("healthy.mcap");
    let o = SimulateSettings {
        samples: 300,
        ..settings(Protocol::Spiral, 1e-4)
    };
    simulate_chain(&model, "arm2-dragonskin10", &o, &log).unwrap();
    let stuck = d.join("stuck.mcap");
    let mut w = softskin_replay::LogWriter::create(&stuck, Default::default()).unwrap();
    let mut chans = HashMap::new();
    let mut frozen = None;
    let mut k = 0;
    for e in LogReader::new(BufReader::new(File::open(&log).unwrap())) {
        match e.unwrap() {
            Event::Message(m) => {
                let c = &m.channel;
                let id = *chans.entry(c.id).or_insert_with(|| {
                    let s = c.schema.as_ref().unwrap();
                    w.raw_channel(
                        &c.topic,
                        Some((&s.name, &s.encoding, &s.data)),
                        &c.message_encoding,
                        &c.metadata,
                    )
                    .unwrap()
                });
                let mut data = m.data.clone();
                if c.topic == TOPIC_SENSORS {
                    let mut msg: SensorsMsg = serde_json::from_slice(&m.data).unwrap();
                    if k >= 100 {
                        let f = *frozen.get_or_insert(msg.lengths[1]);
                        msg.lengths[1] = f;
                    }
                    data = serde_json::to_vec(&msg).unwrap();
                    k += 1;
                }
                w.write_with_sequence(id, m.sequence, m.log_time, m.publish_time, &data)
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
    let (healthy, _) = run(
        &log,
        &d.join("healthy.replay.mcap"),
        &ReplaySettings::default(),
    );
    let (s, _) = run(
        &stuck,
        &d.join("stuck.replay.mcap"),
        &ReplaySettings::default(),
    );
    assert_eq!(s.samples.output, 300);
    let out = read_log(&d.join("stuck.replay.mcap")).unwrap();
    let base = &out.segment_estimates[&0];
    let first = base.flagged.iter().position(|f| f[1]);
    assert!(
        first.is_some_and(|t| t >= 100),
        "the frozen sensor flagged, not before it froze: {first:?}"
    );
    assert!(
        base.flagged[..100].iter().all(|f| !f.iter().any(|&x| x)),
        "no healthy sensor flagged"
    );
    let flagged_after = base.flagged[first.unwrap()..]
        .iter()
        .filter(|f| f[1])
        .count();
    assert_eq!(base.weights[299][1], 0.0, "left out");
    let rms = |s: &ReplaySummary| {
        let v = &s.chain.as_ref().unwrap().estimate_rms_error;
        (v.iter().map(|e| e[0] * e[0] + e[1] * e[1]).sum::<f64>() / v.len() as f64).sqrt()
    };
    let (h, f) = (rms(&healthy), rms(&s));
    println!(
        "frozen from sample 100, flagged at {first:?}; RMS curvature error {:.2} x the healthy log's",
        f / h
    );
    // flagged and left out for most of the rest; the error within issue
    // 14's 1.3 x the healthy log's (1.13 x: the frozen-reading test flags
    // it at sample 146; 1.87 x at 150 by the innovation test alone)
    assert!(flagged_after > 100, "{flagged_after}");
    assert!(
        f < 1.3 * h,
        "RMS curvature error: stuck {f}, healthy {h} 1/m"
    );
}

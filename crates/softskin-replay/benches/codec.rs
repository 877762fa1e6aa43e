//! The replay's message codecs alone (issue 18), per message: the
//! `softskin.*` outputs encoded as protobuf (prost, what replay writes) and
//! in their JSON form (serde_json, what it wrote before session 9), the
//! inputs decoded by serde_json, and the `foxglove` crate's protobuf
//! encoding of the `foxglove.*` outputs. The
//! messages are those of a replay of a simulated 1 kHz spiral (Dragon Skin
//! 10 parallel preset, 0.1 mm noise): per sample one `/softskin/state`, one
//! `/softskin/predicted` and one `/softskin/tip` written, one
//! `/skin/sensors` and one `/skin/pressures` read (`/tf` and
//! `/softskin/body` at 30 Hz of log time).
//!
//! Until issue 18 the `softskin.*` JSON had a hand-written encoder and the
//! inputs a hand-written decoder; this bench measured them against
//! serde_json (BENCHMARKS.md, session 8): together they saved ~1 us of a
//! sample, under the 10 % end to end that would have kept them.
//! Run: `cargo bench -p softskin-replay --bench codec`.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use softskin_replay::proto;
use softskin_replay::reader::{Event, LogReader};
use softskin_replay::replay::{replay, ReplaySettings};
use softskin_replay::schema::fox;
use softskin_replay::schema::*;
use softskin_replay::simulate::{simulate, Protocol, SimulateSettings};
use softskin_replay::Overwrite;
use std::collections::HashMap;
use std::fs::File;
use std::hint::black_box;
use std::io::BufReader;

const SAMPLES: usize = 500;

/// Every message's bytes per topic of the replay of a 1 kHz spiral.
fn messages() -> HashMap<String, Vec<Vec<u8>>> {
    let dir = std::env::temp_dir().join(format!("softskin-bench-codec-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let (log, out) = (dir.join("spiral.mcap"), dir.join("out.mcap"));
    let model = softskin_model::load("parallel-dragonskin10").expect("preset");
    let opts = SimulateSettings {
        protocol: Protocol::Spiral,
        noise: 1e-4,
        samples: SAMPLES,
        rate: 1000.0,
        overwrite: Overwrite::Replace,
        ..SimulateSettings::default()
    };
    simulate(&model, "parallel-dragonskin10", &opts, &log).expect("simulates");
    let ro = ReplaySettings {
        overwrite: Overwrite::Replace,
        ..ReplaySettings::default()
    };
    replay(&log, &out, &ro, &mut |_| {}, &mut |_| {}).expect("replays");
    let mut by_topic: HashMap<String, Vec<Vec<u8>>> = HashMap::new();
    for e in LogReader::new(BufReader::new(File::open(&out).expect("output"))) {
        if let Ok(Event::Message(m)) = e {
            by_topic
                .entry(m.channel.topic.clone())
                .or_default()
                .push(m.data);
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    by_topic
}

fn protobuf<T: prost::Message + Default>(data: &[Vec<u8>]) -> Vec<T> {
    data.iter()
        .map(|d| T::decode(&d[..]).expect("decodes"))
        .collect()
}

/// The `softskin.*` outputs of `data` (protobuf) encoded by prost and, in
/// their JSON form, by serde_json: the two choices measured side by side.
fn softskin_encode<T, J>(
    g: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
    name: &str,
    data: &[Vec<u8>],
) where
    T: prost::Message + Default + Clone,
    J: serde::Serialize + From<T>,
{
    let msgs: Vec<T> = protobuf(data);
    let json: Vec<J> = msgs.iter().cloned().map(J::from).collect();
    let mut buf = Vec::with_capacity(4096);
    g.throughput(Throughput::Elements(msgs.len() as u64));
    g.bench_function(format!("encode/{name}/protobuf"), |b| {
        b.iter(|| {
            for m in &msgs {
                buf.clear();
                m.encode_raw(&mut buf);
                black_box(&buf);
            }
        })
    });
    g.bench_function(format!("encode/{name}/serde_json"), |b| {
        b.iter(|| {
            for m in &json {
                buf.clear();
                serde_json::to_writer(&mut buf, m).expect("encodes");
                black_box(&buf);
            }
        })
    });
    let (pb, js): (usize, usize) = msgs.iter().zip(&json).fold((0, 0), |(a, b), (m, j)| {
        let js = serde_json::to_vec(j).map_or(0, |v| v.len());
        (a + m.encoded_len(), b + js)
    });
    eprintln!(
        "{name}: {:.0} bytes a message as protobuf, {:.0} as JSON",
        pb as f64 / msgs.len() as f64,
        js as f64 / msgs.len() as f64
    );
}

/// The messages of `data` decoded as `T`, then encoded again, each timed.
fn foxglove_encode<T: foxglove::Encode + foxglove::Decode>(
    g: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
    name: &str,
    data: &[Vec<u8>],
) {
    let msgs: Vec<T> = data
        .iter()
        .map(|d| T::decode(&d[..]).expect("decodes"))
        .collect();
    let mut buf = Vec::with_capacity(4096);
    g.throughput(Throughput::Elements(msgs.len() as u64));
    g.bench_function(format!("encode/{name}/protobuf"), |b| {
        b.iter(|| {
            for m in &msgs {
                buf.clear();
                m.encode(&mut buf).expect("encodes");
                black_box(&buf);
            }
        })
    });
}

fn bench(c: &mut Criterion) {
    let m = messages();
    let sensors = &m[TOPIC_SENSORS];
    let pressures = &m[TOPIC_PRESSURES];
    let mut g = c.benchmark_group("codec");
    g.sample_size(20)
        .warm_up_time(std::time::Duration::from_secs(1))
        .measurement_time(std::time::Duration::from_secs(3));
    softskin_encode::<proto::EstimateProto, EstimateMsg>(
        &mut g,
        "softskin.Estimate",
        &m[TOPIC_STATE],
    );
    softskin_encode::<proto::PredictionProto, PredictionMsg>(
        &mut g,
        "softskin.Prediction",
        &m[TOPIC_PREDICTED],
    );
    foxglove_encode::<fox::PoseInFrame>(&mut g, "foxglove.PoseInFrame", &m[TOPIC_TIP]);
    foxglove_encode::<fox::FrameTransforms>(&mut g, "foxglove.FrameTransforms", &m[TOPIC_TF]);
    foxglove_encode::<fox::SceneUpdate>(&mut g, "foxglove.SceneUpdate", &m[TOPIC_BODY]);
    g.throughput(Throughput::Elements(sensors.len() as u64));
    g.bench_function("decode/softskin.SensorLengths/serde_json", |b| {
        b.iter(|| {
            for d in sensors {
                black_box(serde_json::from_slice::<SensorsMsg>(d).expect("decodes"));
            }
        })
    });
    g.throughput(Throughput::Elements(pressures.len() as u64));
    g.bench_function("decode/softskin.Pressures/serde_json", |b| {
        b.iter(|| {
            for d in pressures {
                black_box(serde_json::from_slice::<PressuresMsg>(d).expect("decodes"));
            }
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);

//! The replay's message codecs alone (issue 18): the hand-written JSON
//! encoder of the `softskin.*` outputs and the hand-written decoder of the
//! inputs, each against serde_json on the same messages. The messages are
//! those of a replay of a simulated 1 kHz spiral (Dragon Skin 10 parallel
//! preset, 0.1 mm noise): per sample one `/softskin/state` and one
//! `/softskin/predicted` written, one `/skin/sensors` and one
//! `/skin/pressures` read. Run: `cargo bench -p softskin-replay --bench codec`.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use softskin_replay::reader::{Event, LogReader};
use softskin_replay::replay::{replay, ReplayOptions};
use softskin_replay::schema::*;
use softskin_replay::simulate::{simulate, Protocol, SimulateOptions};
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
    let opts = SimulateOptions {
        protocol: Protocol::Spiral,
        noise: 1e-4,
        samples: SAMPLES,
        rate: 1000.0,
        overwrite: Overwrite::Replace,
        ..SimulateOptions::default()
    };
    simulate(&model, "parallel-dragonskin10", &opts, &log).expect("simulates");
    let ro = ReplayOptions {
        overwrite: Overwrite::Replace,
        ..ReplayOptions::default()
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

fn typed<T: serde::de::DeserializeOwned>(data: &[Vec<u8>]) -> Vec<T> {
    data.iter()
        .map(|d| serde_json::from_slice(d).expect("decodes"))
        .collect()
}

fn bench(c: &mut Criterion) {
    let m = messages();
    let estimates: Vec<EstimateMsg> = typed(&m[TOPIC_STATE]);
    let predictions: Vec<PredictionMsg> = typed(&m[TOPIC_PREDICTED]);
    let sensors = &m[TOPIC_SENSORS];
    let pressures = &m[TOPIC_PRESSURES];
    let mut g = c.benchmark_group("codec");
    g.sample_size(20)
        .warm_up_time(std::time::Duration::from_secs(1))
        .measurement_time(std::time::Duration::from_secs(3));
    let mut buf = Vec::with_capacity(4096);
    g.throughput(Throughput::Elements(estimates.len() as u64));
    g.bench_function("encode/softskin.Estimate/hand", |b| {
        b.iter(|| {
            for e in &estimates {
                buf.clear();
                e.encode_json(&mut buf);
                black_box(&buf);
            }
        })
    });
    g.bench_function("encode/softskin.Estimate/serde_json", |b| {
        b.iter(|| {
            for e in &estimates {
                buf.clear();
                serde_json::to_writer(&mut buf, e).expect("encodes");
                black_box(&buf);
            }
        })
    });
    g.throughput(Throughput::Elements(predictions.len() as u64));
    g.bench_function("encode/softskin.Prediction/hand", |b| {
        b.iter(|| {
            for p in &predictions {
                buf.clear();
                p.encode_json(&mut buf);
                black_box(&buf);
            }
        })
    });
    g.bench_function("encode/softskin.Prediction/serde_json", |b| {
        b.iter(|| {
            for p in &predictions {
                buf.clear();
                serde_json::to_writer(&mut buf, p).expect("encodes");
                black_box(&buf);
            }
        })
    });
    g.throughput(Throughput::Elements(sensors.len() as u64));
    g.bench_function("decode/softskin.SensorLengths/hand", |b| {
        b.iter(|| {
            for d in sensors {
                black_box(softskin_replay::decode::sensors(d).expect("decodes"));
            }
        })
    });
    g.bench_function("decode/softskin.SensorLengths/serde_json", |b| {
        b.iter(|| {
            for d in sensors {
                black_box(serde_json::from_slice::<SensorsMsg>(d).expect("decodes"));
            }
        })
    });
    g.throughput(Throughput::Elements(pressures.len() as u64));
    g.bench_function("decode/softskin.Pressures/hand", |b| {
        b.iter(|| {
            for d in pressures {
                black_box(softskin_replay::decode::pressures(d).expect("decodes"));
            }
        })
    });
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

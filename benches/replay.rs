//! Replay throughput, end to end (read and decode the MCAP log, estimate,
//! solve the mechanics prediction, encode and write the outputs), on
//! simulated spirals of the Dragon Skin 10 parallel preset with 0.1 mm
//! noise: issue 18's 30 000-sample 1 kHz log (target >= 100 000 samples/s
//! with the default threads, the one-thread figure beside it) and a
//! 3000-sample 30 Hz (webcam-rate) log, whose scene is drawn every sample;
//! the 1 kHz log again with its inputs as protobuf (`simulate --encoding
//! protobuf`, `1000Hz-protobuf-input/...`); and an arm's log (issue 21):
//! a 3000-sample 1 kHz spiral of `arm2-dragonskin10` through the chain's
//! replay (`replay/arm2-dragonskin10/spiral`). Run: `cargo bench --bench
//! replay`.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use softskin::replay::replay::{replay, ReplaySettings};
use softskin::replay::schema::InputEncoding;
use softskin::replay::simulate::{simulate, Protocol, SimulateSettings};
use softskin::replay::{Compression, Overwrite};
use std::hint::black_box;
use std::path::PathBuf;

fn log(rate: f64, samples: usize, encoding: InputEncoding) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("softskin-bench-replay-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let path = dir.join(format!("spiral-{rate}-{samples}-{encoding:?}.mcap"));
    let model = softskin::model::load("parallel-dragonskin10").expect("preset");
    let opts = SimulateSettings {
        protocol: Protocol::Spiral,
        noise: 1e-4,
        samples,
        rate,
        encoding,
        overwrite: Overwrite::Replace,
        ..SimulateSettings::default()
    };
    simulate(&model, "parallel-dragonskin10", &opts, &path).expect("simulates");
    path
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("replay/parallel-dragonskin10/spiral");
    g.sample_size(10);
    // the benchmark replays onto the same output again and again
    let default = ReplaySettings {
        overwrite: Overwrite::Replace,
        ..ReplaySettings::default()
    };
    let one_thread = ReplaySettings {
        threads: 1,
        ..default.clone()
    };
    let mut alone = default.clone();
    alone.estimator.tracking = false;
    let mut bare = ReplaySettings {
        body_rate: 1.0,
        ..default.clone()
    };
    bare.writer.compression = Compression::None;
    let mut lz4 = default.clone();
    lz4.writer.compression = Compression::Lz4;
    // a 1 kHz sensor log (scene updates at 30 Hz of log time) and a
    // webcam-rate log (a scene update every sample)
    for (rate, samples, encoding) in [
        (1000.0, 30_000, InputEncoding::Json),
        (30.0, 3000, InputEncoding::Json),
        (1000.0, 30_000, InputEncoding::Protobuf),
    ] {
        let input = log(rate, samples, encoding);
        let output = input.with_file_name("out.mcap");
        g.throughput(Throughput::Elements(samples as u64));
        let label = match encoding {
            InputEncoding::Json => format!("{rate}Hz"),
            InputEncoding::Protobuf => format!("{rate}Hz-protobuf-input"),
        };
        let cases: &[(&str, &ReplaySettings)] = if encoding == InputEncoding::Protobuf {
            &[("default", &default), ("one-thread", &one_thread)]
        } else if rate > 100.0 {
            &[
                ("default", &default),
                ("one-thread", &one_thread),
                ("every-sample-alone", &alone),
                ("lz4", &lz4),
                ("no-scene-no-compression", &bare),
            ]
        } else {
            &[("default", &default), ("one-thread", &one_thread)]
        };
        for (name, opts) in cases {
            g.bench_function(format!("{label}/{name}"), |b| {
                b.iter(|| {
                    let s =
                        replay(&input, &output, opts, &mut |_| {}, &mut |_| {}).expect("replays");
                    assert_eq!(s.samples.input, samples as u64);
                    black_box(s)
                })
            });
        }
        let _ = std::fs::remove_dir_all(input.parent().expect("dir"));
    }
    g.finish();
}

/// The chain's replay (sequential: a chain estimator tick and a chain
/// equilibrium per sample).
fn chain_bench(c: &mut Criterion) {
    let dir = std::env::temp_dir().join(format!("softskin-bench-chain-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let input = dir.join("arm2-spiral.mcap");
    let samples = 3000;
    let model = softskin::model::load_chain("arm2-dragonskin10").expect("preset");
    let opts = SimulateSettings {
        protocol: Protocol::Spiral,
        noise: 1e-4,
        samples,
        rate: 1000.0,
        overwrite: Overwrite::Replace,
        ..SimulateSettings::default()
    };
    softskin::replay::simulate_chain(&model, "arm2-dragonskin10", &opts, &input)
        .expect("simulates");
    let output = dir.join("out.mcap");
    let settings = ReplaySettings {
        overwrite: Overwrite::Replace,
        ..ReplaySettings::default()
    };
    let mut g = c.benchmark_group("replay/arm2-dragonskin10/spiral");
    g.sample_size(10);
    g.throughput(Throughput::Elements(samples as u64));
    g.bench_function("1000Hz/default", |b| {
        b.iter(|| {
            let s = replay(&input, &output, &settings, &mut |_| {}, &mut |_| {}).expect("replays");
            assert_eq!(s.samples.input, samples as u64);
            black_box(s)
        })
    });
    g.finish();
    let _ = std::fs::remove_dir_all(&dir);
}

criterion_group!(benches, bench, chain_bench);
criterion_main!(benches);

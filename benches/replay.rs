//! Replay throughput, end to end (read and decode the MCAP log, estimate,
//! solve the mechanics prediction, encode and write the outputs), on a
//! simulated 3000-sample spiral of the Dragon Skin 10 parallel preset with
//! 0.1 mm noise. Issue 4 target: >= 100 000 samples/s on one core.
//! Run: `cargo bench --bench replay`.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use softskin::replay::replay::{replay, ReplayOptions};
use softskin::replay::simulate::{simulate, Protocol, SimulateOptions};
use softskin::replay::{Compression, Overwrite};
use std::path::PathBuf;

const SAMPLES: usize = 3000;

fn log(rate: f64) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("softskin-bench-replay-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let path = dir.join(format!("spiral-{rate}.mcap"));
    let model = softskin::model::load("parallel-dragonskin10").expect("preset");
    let opts = SimulateOptions {
        protocol: Protocol::Spiral,
        noise: 1e-4,
        samples: SAMPLES,
        rate,
        overwrite: Overwrite::Replace,
        ..SimulateOptions::default()
    };
    simulate(&model, "parallel-dragonskin10", &opts, &path).expect("simulates");
    path
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("replay/parallel-dragonskin10/spiral");
    g.sample_size(10);
    g.throughput(Throughput::Elements(SAMPLES as u64));
    // the benchmark replays onto the same output again and again
    let default = ReplayOptions {
        overwrite: Overwrite::Replace,
        ..ReplayOptions::default()
    };
    let mut alone = default.clone();
    alone.estimator.tracking = false;
    let mut bare = ReplayOptions {
        body_rate: 1.0,
        ..default.clone()
    };
    bare.writer.compression = Compression::None;
    let mut lz4 = default.clone();
    lz4.writer.compression = Compression::Lz4;
    // a webcam-rate log (a scene update every sample) and a 1 kHz sensor
    // log (scene updates at 30 Hz of log time)
    for rate in [30.0, 1000.0] {
        let input = log(rate);
        let output = input.with_file_name("out.mcap");
        for (name, opts) in [
            ("default", &default),
            ("every-sample-alone", &alone),
            ("lz4", &lz4),
            ("no-scene-no-compression", &bare),
        ] {
            g.bench_function(format!("{rate}Hz/{name}"), |b| {
                b.iter(|| {
                    let s =
                        replay(&input, &output, opts, &mut |_| {}, &mut |_| {}).expect("replays");
                    assert_eq!(s.samples.input, SAMPLES as u64);
                })
            });
        }
        let _ = std::fs::remove_dir_all(input.parent().expect("dir"));
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);

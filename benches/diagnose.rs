//! Diagnose on a 1000-sample sweep log with the whole effect catalog
//! (issue 6 target: <= 60 s on the 2-core CI machine), from two starts:
//! the parallel Dragon Skin 10 preset without gravity (one effect to find),
//! and the paper's previous model (no C/G/F/I, no plasticity: five to find,
//! seven candidates at the first step). Marker noise 0.2 mm, sensor noise
//! 0.1 mm. Run: `cargo bench --bench diagnose`.

use criterion::{criterion_group, criterion_main, Criterion};
use softskin::fit::effects::remove;
use softskin::fit::log_dataset::to_dataset;
use softskin::fit::{diagnose, DiagnoseSettings, Noise};
use softskin::replay::simulate::{simulate, Protocol, SimulateSettings};
use softskin::replay::{read_log, Overwrite};
use std::hint::black_box;

fn dataset(truth: &softskin::model::ModelFile, tag: &str) -> softskin::fit::Dataset {
    let dir = std::env::temp_dir().join(format!("softskin-bench-diagnose-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let path = dir.join(format!("{tag}.mcap"));
    let opts = SimulateSettings {
        protocol: Protocol::Sweep,
        steps: 249, // 4 actuators x 250 = 1000 samples
        sensor_noise: Some(0.1e-3),
        marker_noise: Some(0.2e-3),
        seed: 5,
        overwrite: Overwrite::Replace,
        ..SimulateSettings::default()
    };
    simulate(truth, tag, &opts, &path).expect("simulates");
    let log = read_log(&path).expect("reads");
    let d = to_dataset(&log, Noise::default()).expect("dataset");
    assert_eq!(d.len(), 1000);
    d
}

fn bench(c: &mut Criterion) {
    let truth = softskin::model::load("parallel-dragonskin10").expect("preset");
    let data = dataset(&truth, "ds10");
    let no_g = remove(&truth, "G").expect("effect");
    let mut previous = truth.clone();
    for e in ["C", "G", "F", "I", "plasticity"] {
        previous = remove(&previous, e).expect("effect");
    }
    let settings = DiagnoseSettings::default();
    let mut g = c.benchmark_group("diagnose/parallel-dragonskin10/sweep-1000");
    g.sample_size(10);
    g.bench_function("start-without-G", |b| {
        b.iter(|| diagnose(black_box(&no_g), black_box(&data), &settings).expect("diagnoses"))
    });
    g.bench_function("start-previous-model", |b| {
        b.iter(|| diagnose(black_box(&previous), black_box(&data), &settings).expect("diagnoses"))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);

//! Seed 001's reduced-order PneuNet bending model (`softskin-spa`): one
//! design at one pressure, and a 0-30 kPa sweep of 31 pressures, Dragon
//! Skin 10 with the FEM calibration. Issue 8's target: microseconds per
//! design.

use criterion::{criterion_group, criterion_main, Criterion};
use softskin::core::materials::Material;
use softskin::spa::{bend, sweep, BendingCalibration, BendingSettings, PneuNet};
use std::hint::black_box;

fn spa(c: &mut Criterion) {
    let g = PneuNet::default();
    let Ok(m) = Material::preset("dragonskin10") else {
        return;
    };
    let cal = BendingCalibration::FEM;
    let s = BendingSettings::default();
    let pressures: Vec<f64> = (0..=30).map(|i| f64::from(i) * 1e3).collect();
    let mut group = c.benchmark_group("spa");
    group.bench_function("bend/ds10-30kPa", |b| {
        b.iter(|| bend(black_box(&g), black_box(&m), black_box(30e3), &cal, &s))
    });
    group.bench_function("sweep/ds10-31-pressures", |b| {
        b.iter(|| {
            sweep(
                black_box(&g),
                black_box(&m),
                black_box(&pressures),
                &cal,
                &s,
            )
        })
    });
    group.finish();
}

criterion_group!(benches, spa);
criterion_main!(benches);

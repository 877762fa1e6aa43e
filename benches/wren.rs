//! Seed 002's finite-difference shell model: one full simulation with the
//! paper's settings (I = 200 load steps, J = 21 nodes, 0 -> 1 bar), Table I
//! design at theta0 = 70 deg. Issue target: <= 250 us (paper: 0.25 s in
//! Matlab on an Intel Core i7). And one calibration (section IV.C):
//! identifiability of C1-C3 plus Levenberg-Marquardt on their 32 synthetic
//! measurements (16 pressures, 3 ramps per model evaluation).

use criterion::{criterion_group, criterion_main, Criterion};
use softskin::wren::calibrate::{calibrate, synthesize, ShellCalibrationSettings};
use softskin::wren::chamber::{Design, Materials};
use softskin::wren::design::CALIBRATED;
use softskin::wren::identify::{DPHI_Z, DU_Z};
use softskin::wren::kinematics::{fig3_family, Fig3Settings};
use softskin::wren::measure::paper_calibration;
use softskin::wren::shell::{simulate, ShellSettings};
use std::hint::black_box;

fn wren(c: &mut Criterion) {
    let design = Design::table1(70f64.to_radians());
    let materials = Materials::TABLE1;
    let settings = ShellSettings::default();
    let mut g = c.benchmark_group("wren");
    g.bench_function("simulate/I200-J21", |b| {
        b.iter(|| {
            simulate(
                black_box(&design),
                black_box(&materials),
                black_box(&settings),
            )
        })
    });
    let fig3 = Fig3Settings::default();
    g.bench_function("fig3_family", |b| b.iter(|| fig3_family(black_box(&fig3))));
    let measured = synthesize(
        &paper_calibration(),
        &CALIBRATED,
        &settings,
        DU_Z,
        DPHI_Z,
        1,
    );
    if let Ok(measured) = measured {
        let cs = ShellCalibrationSettings::default();
        g.sample_size(20);
        g.bench_function("calibrate/C1-C3", |b| {
            b.iter(|| calibrate(black_box(&measured), black_box(&materials), black_box(&cs)))
        });
    }
    g.finish();
}

criterion_group!(benches, wren);
criterion_main!(benches);

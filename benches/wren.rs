//! Seed 002's finite-difference shell model: one full simulation with the
//! paper's settings (I = 200 load steps, J = 21 nodes, 0 -> 1 bar), Table I
//! design at theta0 = 70 deg. Issue target: <= 250 us (paper: 0.25 s in
//! Matlab on an Intel Core i7).

use criterion::{criterion_group, criterion_main, Criterion};
use softskin::wren::chamber::{Design, Materials};
use softskin::wren::kinematics::{fig3_family, Fig3Settings};
use softskin::wren::shell::{simulate, Settings};
use std::hint::black_box;

fn wren(c: &mut Criterion) {
    let design = Design::table1(70f64.to_radians());
    let materials = Materials::TABLE1;
    let settings = Settings::default();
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
    g.finish();
}

criterion_group!(benches, wren);
criterion_main!(benches);

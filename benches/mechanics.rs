//! Mechanics solve on the Dragon Skin 10 parallel preset, all features on,
//! one actuator at 100 kPa: cold (from straight) and warm (from the
//! solution at 95 kPa). Issue targets: cold <= 50 us, warm <= 10 us.

use criterion::{criterion_group, criterion_main, Criterion};
use softskin::core::mechanics::{solve, Settings};
use softskin::core::resultant::evaluate;
use std::hint::black_box;

fn mechanics(c: &mut Criterion) {
    let seg = softskin::model::preset("parallel-dragonskin10")
        .and_then(|f| f.to_segment())
        .expect("preset loads");
    let mem = seg.initial_memory();
    let s = Settings::default();
    let p = [100e3, 0.0, 0.0, 0.0];
    let warm = solve(&seg, &[95e3, 0.0, 0.0, 0.0], &mem, None, &s)
        .expect("converges")
        .state;
    let mut g = c.benchmark_group("mechanics/parallel-dragonskin10/100kPa");
    g.bench_function("cold", |b| {
        b.iter(|| solve(black_box(&seg), black_box(&p), &mem, None, &s))
    });
    g.bench_function("warm", |b| {
        b.iter(|| {
            solve(
                black_box(&seg),
                black_box(&p),
                &mem,
                Some(black_box(&warm)),
                &s,
            )
        })
    });
    g.bench_function("residual", |b| {
        b.iter(|| evaluate(black_box(&seg), black_box(&warm), &p, &mem, false))
    });
    g.bench_function("residual+jacobian", |b| {
        b.iter(|| evaluate(black_box(&seg), black_box(&warm), &p, &mem, true))
    });
    let q = warm.to_array();
    g.bench_function("path_lengths", |b| {
        b.iter(|| softskin::core::resultant::path_lengths(black_box(&seg), black_box(&q)))
    });
    let qd = softskin::core::dual::Dual::<4>::vars(q);
    g.bench_function("path_lengths_dual4", |b| {
        b.iter(|| softskin::core::resultant::path_lengths(black_box(&seg), black_box(&qd)))
    });
    g.finish();
}

criterion_group!(benches, mechanics);
criterion_main!(benches);

//! Times warm estimator ticks along a smooth pressure path (a control
//! loop's), with and without the pressures, and the criterion bench's 95
//! -> 100 kPa step tick: a diagnosis aid beside the criterion benchmark
//! (`cargo run --release -p softskin-replay --example tick_loop [known |
//! unknown | step-known | step-unknown]`, one case for a profiler).
use softskin_core::estimate::{Estimator, EstimatorSettings, Measurement};
use softskin_core::mechanics::{solve, EquilibriumSettings, Start};

fn main() {
    let seg = softskin_model::load("parallel-dragonskin10")
        .and_then(|f| f.to_segment())
        .expect("preset loads");
    let mem = seg.initial_memory();
    let pm = seg.max_pressure();
    let n = 2000;
    let mut data = Vec::new();
    for i in 0..n {
        let t = i as f64 / n as f64;
        let p = [
            (0.3 + 0.2 * (6.0 * t).sin()) * pm,
            (0.3 + 0.2 * (6.0 * t).cos()) * pm,
            0.1 * pm,
            0.0,
        ];
        let e = solve(
            &seg,
            &p,
            &mem,
            Start::STRAIGHT,
            &EquilibriumSettings::default(),
        )
        .expect("mechanics");
        let mut l = [0.0; 4];
        e.sensor_lengths(&seg, &mut l);
        data.push((p, l));
    }
    // `known` / `unknown`: only that case (for a profiler)
    let only = std::env::args().nth(1);
    if let Some(known) = only.as_deref().and_then(|o| o.strip_prefix("step-")) {
        step(&seg, known == "known");
        return;
    }
    for known in [true, false] {
        if only.as_deref().is_some_and(|o| (o == "known") != known) {
            continue;
        }
        // under a profiler (`only` given), ten passes so the ticks dominate
        let passes = if only.is_some() { 10 } else { 1 };
        let mut est = Estimator::new(seg, EstimatorSettings::default()).expect("settings");
        let mut evals = 0;
        let t0 = std::time::Instant::now();
        for (p, l) in data.iter().cycle().take(passes * n) {
            let e = est
                .estimate(&Measurement {
                    lengths: l,
                    valid: None,
                    pressures: known.then_some(&p[..]),
                })
                .expect("tick");
            evals += e.report.evaluations;
        }
        let dt = t0.elapsed().as_secs_f64() / (passes * n) as f64;
        println!(
            "pressures known {known}: {:.1} us per tick, {:.2} evaluations",
            dt * 1e6,
            evals as f64 / (passes * n) as f64
        );
    }
}

/// The criterion bench's warm step tick (the estimate at 95 kPa, then the
/// sensors of the 100 kPa equilibrium), from a copy of the same warm
/// estimator each time.
fn step(seg: &softskin_core::Segment, known: bool) {
    let mem = seg.initial_memory();
    let lengths = |p: &[f64; 4]| {
        let e = solve(
            seg,
            p,
            &mem,
            Start::STRAIGHT,
            &EquilibriumSettings::default(),
        )
        .expect("mechanics");
        let mut l = [0.0; 4];
        e.sensor_lengths(seg, &mut l);
        l
    };
    let (p95, p100) = ([95e3, 0.0, 0.0, 0.0], [100e3, 0.0, 0.0, 0.0]);
    let (l95, l100) = (lengths(&p95), lengths(&p100));
    let mut warm = Estimator::new(*seg, EstimatorSettings::default()).expect("settings");
    warm.estimate(&Measurement {
        lengths: &l95,
        valid: None,
        pressures: Some(&p95[..]),
    })
    .expect("tick");
    let m = Measurement {
        lengths: &l100,
        valid: None,
        pressures: known.then_some(&p100[..]),
    };
    let n = 100_000;
    let mut est = warm.clone();
    let mut evals = 0;
    let t0 = std::time::Instant::now();
    for _ in 0..n {
        est.clone_from(&warm);
        evals += std::hint::black_box(est.estimate(std::hint::black_box(&m)))
            .expect("tick")
            .report
            .evaluations;
    }
    let dt = t0.elapsed().as_secs_f64() / n as f64;
    println!(
        "step, pressures known {known}: {:.2} us per tick (with a copy of the estimator, ~30 KB), {:.2} evaluations",
        dt * 1e6,
        evals as f64 / n as f64
    );
}

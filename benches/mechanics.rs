//! Mechanics solve on the Dragon Skin 10 parallel preset, all features on,
//! one actuator at 100 kPa: cold (from straight) and warm (from the
//! solution at 95 kPa). Issue targets: cold <= 50 us, warm <= 10 us.

use criterion::{criterion_group, criterion_main, Criterion};
use softskin::core::mechanics::{solve, EquilibriumSettings, Start};
use softskin::core::resultant::evaluate;
use std::hint::black_box;

fn mechanics(c: &mut Criterion) {
    let seg = softskin::model::preset("parallel-dragonskin10")
        .and_then(|f| f.to_segment())
        .expect("preset loads");
    let mem = seg.initial_memory();
    let s = EquilibriumSettings::default();
    let p = [100e3, 0.0, 0.0, 0.0];
    let warm = solve(&seg, &[95e3, 0.0, 0.0, 0.0], &mem, Start::STRAIGHT, &s)
        .expect("converges")
        .state;
    let stiff = seg.with_features(softskin::core::Features {
        strain_stiffening: true,
        ..seg.features()
    });
    let distributed = seg.with_features(softskin::core::Features {
        gravity_model: softskin::core::features::GravityModel::Distributed,
        ..seg.features()
    });
    // (warm from its own 95 kPa equilibrium, as the others)
    let warm_distributed = solve(
        &distributed,
        &[95e3, 0.0, 0.0, 0.0],
        &mem,
        Start::STRAIGHT,
        &s,
    )
    .expect("converges")
    .state;
    let mut g = c.benchmark_group("mechanics/parallel-dragonskin10/100kPa");
    // the weight distributed by virtual work (issue 20: <= 1.2 x warm)
    g.bench_function("warm/distributed-gravity", |b| {
        b.iter(|| {
            solve(
                black_box(&distributed),
                black_box(&p),
                &mem,
                Start::at(black_box(&warm_distributed)),
                &s,
            )
        })
    });
    g.bench_function("residual+jacobian/distributed-gravity", |b| {
        b.iter(|| {
            evaluate(
                black_box(&distributed),
                black_box(&warm),
                &p,
                &mem,
                true,
                None,
            )
        })
    });
    g.bench_function("warm/strain-stiffening", |b| {
        b.iter(|| {
            solve(
                black_box(&stiff),
                black_box(&p),
                &mem,
                Start::at(black_box(&warm)),
                &s,
            )
        })
    });
    g.bench_function("cold", |b| {
        b.iter(|| solve(black_box(&seg), black_box(&p), &mem, Start::STRAIGHT, &s))
    });
    g.bench_function("warm", |b| {
        b.iter(|| {
            solve(
                black_box(&seg),
                black_box(&p),
                &mem,
                Start::at(black_box(&warm)),
                &s,
            )
        })
    });
    g.bench_function("residual", |b| {
        b.iter(|| evaluate(black_box(&seg), black_box(&warm), &p, &mem, false, None))
    });
    g.bench_function("residual+jacobian", |b| {
        b.iter(|| evaluate(black_box(&seg), black_box(&warm), &p, &mem, true, None))
    });
    let q = warm.to_array();
    g.bench_function("path_lengths", |b| {
        b.iter(|| softskin::core::resultant::path_lengths(black_box(&seg), black_box(&q)))
    });
    let qd = softskin::core::dual::Dual::<4>::vars(q);
    g.bench_function("path_lengths_dual4", |b| {
        b.iter(|| softskin::core::resultant::path_lengths(black_box(&seg), black_box(&qd)))
    });
    g.bench_function("path_lengths_with_gradient", |b| {
        b.iter(|| {
            softskin::core::resultant::path_lengths_with_gradient(black_box(&seg), black_box(&q))
        })
    });
    g.finish();
}

/// The estimator on the same preset (issue 3): one tick from the sensor
/// lengths of the 100 kPa equilibrium, cold (no previous estimate) and warm
/// (the previous tick at 95 kPa), with and without the pressures.
fn estimate(c: &mut Criterion) {
    use softskin::core::estimate::{Estimator, EstimatorSettings, Measurement};
    let seg = softskin::model::preset("parallel-dragonskin10")
        .and_then(|f| f.to_segment())
        .expect("preset loads");
    let mem = seg.initial_memory();
    let s = EquilibriumSettings::default();
    let lengths = |p: [f64; 4]| {
        let e = solve(&seg, &p, &mem, Start::STRAIGHT, &s).expect("converges");
        let mut l = [0.0; 4];
        e.sensor_lengths(&seg, &mut l);
        l
    };
    let (p95, p100) = ([95e3, 0.0, 0.0, 0.0], [100e3, 0.0, 0.0, 0.0]);
    let (l95, l100) = (lengths(p95), lengths(p100));
    let mut g = c.benchmark_group("estimate/parallel-dragonskin10/100kPa");
    // "sensors": this tick's pressures unknown (estimated with the state,
    // from the 95 kPa tick's); "sensors+pressures": known; the last, the
    // exact-model test's own cost: the warm tick it tests with the test off.
    let off = EstimatorSettings {
        exact_model_switch: 0.0,
        ..EstimatorSettings::default()
    };
    for (label, with_p, settings) in [
        ("sensors", false, EstimatorSettings::default()),
        ("sensors+pressures", true, EstimatorSettings::default()),
        ("sensors+pressures, exact-model test off", true, off),
        ("sensors, exact-model test off", false, off),
    ] {
        let m95 = Measurement {
            lengths: &l95,
            valid: None,
            pressures: Some(&p95[..]),
        };
        let m100 = Measurement {
            lengths: &l100,
            valid: None,
            pressures: with_p.then_some(&p100[..]),
        };
        if settings.exact_model_switch > 0.0 {
            // (a cold tick is not tested: one cold bench per input)
            let mut est = Estimator::new(seg, settings).expect("settings");
            g.bench_function(format!("cold/{label}"), |b| {
                b.iter(|| {
                    est.reset();
                    est.estimate(black_box(&m100))
                })
            });
        }
        let mut est = Estimator::new(seg, settings).expect("settings");
        est.estimate(&m95).expect("tick");
        let warm = est.clone();
        // (by reference: the estimator's workspace is ~14 KB, and moving
        // each clone into the routine cost more than a microsecond)
        g.bench_function(format!("warm/{label}"), |b| {
            b.iter_batched_ref(
                || warm.clone(),
                |e| {
                    e.estimate(black_box(&m100))
                        .map(|x| x.report.jacobian_evaluations)
                },
                criterion::BatchSize::SmallInput,
            )
        });
        let mut e = warm.clone();
        let r = e.estimate(&m100).expect("tick");
        println!(
            "warm/{label}: {:?}, {} residual+Jacobian evaluations",
            r.report.status, r.report.jacobian_evaluations
        );
    }
    g.finish();
}

/// The feedforward controller on the same preset (issue 3): the target is
/// The estimator in a 1 kHz control loop: ticks along a smooth, periodic
/// pressure path (two actuators circling between 10 % and 50 % of `P_max`
/// in 2000 ticks, a third at 10 %; at most 0.11 kPa a tick, where the 95
/// -> 100 kPa bench above steps 5 kPa), one warm tick per iteration on one
/// estimator, with and without the pressures: what a loop pays per tick on
/// average.
fn estimate_loop(c: &mut Criterion) {
    use softskin::core::estimate::{Estimator, EstimatorSettings, Measurement};
    let seg = softskin::model::preset("parallel-dragonskin10")
        .and_then(|f| f.to_segment())
        .expect("preset loads");
    let mem = seg.initial_memory();
    let pm = seg.max_pressure();
    let n = 2000;
    let mut path = Vec::with_capacity(n);
    let mut last = None;
    for i in 0..n {
        let t = std::f64::consts::TAU * i as f64 / n as f64;
        let p = [
            (0.3 + 0.2 * t.sin()) * pm,
            (0.3 + 0.2 * t.cos()) * pm,
            0.1 * pm,
            0.0,
        ];
        let at = last.as_ref().map_or(Start::STRAIGHT, Start::at);
        let e = solve(&seg, &p, &mem, at, &EquilibriumSettings::default()).expect("converges");
        let mut l = [0.0; 4];
        e.sensor_lengths(&seg, &mut l);
        last = Some(e.state);
        path.push((p, l));
    }
    let mut g = c.benchmark_group("estimate/parallel-dragonskin10/loop");
    for (label, known) in [("sensors+pressures", true), ("sensors", false)] {
        let mut est = Estimator::new(seg, EstimatorSettings::default()).expect("settings");
        // one lap first: the sensor memory and the filter settle
        for (p, l) in &path {
            est.estimate(&Measurement {
                lengths: l,
                valid: None,
                pressures: known.then_some(&p[..]),
            })
            .expect("tick");
        }
        let mut ticks = path.iter().cycle();
        g.bench_function(format!("warm/{label}"), |b| {
            b.iter(|| {
                let (p, l) = ticks.next().expect("cycles");
                est.estimate(black_box(&Measurement {
                    lengths: l,
                    valid: None,
                    pressures: known.then_some(&p[..]),
                }))
                .map(|x| x.report.jacobian_evaluations)
            })
        });
        let evaluations: u32 = path
            .iter()
            .map(|(p, l)| {
                est.estimate(&Measurement {
                    lengths: l,
                    valid: None,
                    pressures: known.then_some(&p[..]),
                })
                .map_or(0, |x| x.report.jacobian_evaluations)
            })
            .sum();
        println!(
            "loop/warm/{label}: {:.2} residual+Jacobian evaluations a tick",
            evaluations as f64 / n as f64
        );
    }
    g.finish();
}

/// the 100 kPa equilibrium's curvature, cold (no previous command) and warm
/// (the previous command reached the 95 kPa equilibrium's).
fn control(c: &mut Criterion) {
    use softskin::core::control::{ControlSettings, Controller, Target};
    let seg = softskin::model::preset("parallel-dragonskin10")
        .and_then(|f| f.to_segment())
        .expect("preset loads");
    let mem = seg.initial_memory();
    let s = EquilibriumSettings::default();
    let state = |p: [f64; 4]| {
        solve(&seg, &p, &mem, Start::STRAIGHT, &s)
            .expect("converges")
            .state
    };
    let (q95, q100) = (state([95e3, 0.0, 0.0, 0.0]), state([100e3, 0.0, 0.0, 0.0]));
    let t95 = Target::curvature(q95.kx, q95.ky);
    let t100 = Target::curvature(q100.kx, q100.ky);
    let mut g = c.benchmark_group("control/parallel-dragonskin10/100kPa");
    let mut ctl = Controller::new(seg, ControlSettings::default()).expect("settings");
    g.bench_function("cold", |b| {
        b.iter(|| {
            ctl.reset();
            ctl.solve(black_box(&t100))
        })
    });
    let mut warm = Controller::new(seg, ControlSettings::default()).expect("settings");
    warm.solve(&t95).expect("reaches");
    // (by reference: the controller carries its 24 KB table of equilibria)
    g.bench_function("warm", |b| {
        b.iter_batched_ref(
            || warm.clone(),
            |c| c.solve(black_box(&t100)).map(|x| x.report.iterations),
            criterion::BatchSize::SmallInput,
        )
    });
    g.finish();
}

/// Cold control over random reachable targets (issue 16: <= 200 us at
/// the p90): per preset, 100 targets that are the equilibria of random
/// pressures in the box, full state and curvature only (200 cold calls an
/// iteration: the figure divided by 200 is the mean per call). The p90 of
/// single calls is `examples/control_cold.rs`'s.
fn control_random(c: &mut Criterion) {
    use softskin::core::control::{ControlSettings, Controller, Target};
    use softskin::core::random::SplitMix64;
    let mut g = c.benchmark_group("control-cold-200-random-targets");
    g.sample_size(10);
    for name in ["parallel-dragonskin10", "twisting-dragonskin10"] {
        let seg = softskin::model::preset(name)
            .and_then(|f| f.to_segment())
            .expect("preset loads");
        let mem = seg.initial_memory();
        let s = EquilibriumSettings::default();
        let pm = seg.max_pressure();
        let mut rng = SplitMix64::new(1000);
        let mut targets = Vec::new();
        for _ in 0..100 {
            let p: Vec<f64> = (0..seg.n_actuators()).map(|_| rng.uniform() * pm).collect();
            let q = solve(&seg, &p, &mem, Start::STRAIGHT, &s)
                .expect("converges")
                .state;
            targets.push(Target::state(q));
            targets.push(Target::curvature(q.kx, q.ky));
        }
        let mut ctl = Controller::new(seg, ControlSettings::default()).expect("settings");
        g.bench_function(name, |b| {
            b.iter(|| {
                for t in &targets {
                    ctl.reset();
                    let _ = black_box(ctl.solve(black_box(t)));
                }
            })
        });
    }
    g.finish();
}

/// One closed-loop tick (issue 16): the estimate of the 100 kPa sensors
/// with the pressures measured, then the feedback's command for the 100
/// kPa equilibrium's curvature, both warm from the 95 kPa tick.
fn closed_loop(c: &mut Criterion) {
    use softskin::core::control::Target;
    use softskin::core::estimate::{Estimator, EstimatorSettings, Measurement};
    use softskin::core::feedback::{Feedback, FeedbackSettings};
    let seg = softskin::model::preset("parallel-dragonskin10")
        .and_then(|f| f.to_segment())
        .expect("preset loads");
    let mem = seg.initial_memory();
    let s = EquilibriumSettings::default();
    let eq = |p: [f64; 4]| solve(&seg, &p, &mem, Start::STRAIGHT, &s).expect("converges");
    let (p95, p100) = ([95e3, 0.0, 0.0, 0.0], [100e3, 0.0, 0.0, 0.0]);
    let (e95, e100) = (eq(p95), eq(p100));
    let (mut l95, mut l100) = ([0.0; 4], [0.0; 4]);
    e95.sensor_lengths(&seg, &mut l95);
    e100.sensor_lengths(&seg, &mut l100);
    let t95 = Target::curvature(e95.state.kx, e95.state.ky);
    let t100 = Target::curvature(e100.state.kx, e100.state.ky);
    let mut est = Estimator::new(seg, EstimatorSettings::default()).expect("settings");
    let mut fb = Feedback::new(seg, FeedbackSettings::default()).expect("settings");
    let m95 = Measurement {
        lengths: &l95,
        valid: None,
        pressures: Some(&p95[..]),
    };
    let e = est.estimate(&m95).expect("tick");
    fb.tick(&t95, Some(&e), 1e-3, Some(&p95)).expect("tick");
    let warm = (est, fb);
    let mut g = c.benchmark_group("closed_loop/parallel-dragonskin10/100kPa");
    g.bench_function("warm tick (estimate + feedback)", |b| {
        b.iter_batched_ref(
            || warm.clone(),
            |(est, fb)| {
                let m = Measurement {
                    lengths: &l100,
                    valid: None,
                    pressures: Some(&p95[..]),
                };
                let e = est.estimate(black_box(&m)).ok();
                fb.tick(black_box(&t100), e.as_ref(), 1e-3, None)
                    .map(|a| a.command.report.iterations)
            },
            criterion::BatchSize::SmallInput,
        )
    });
    g.finish();
}

/// Chains of 1 to 4 parallel Dragon Skin 10 segments (issue 21), hanging,
/// each top cap 20 g, a 50 g payload (so that a chain of one takes the
/// stacked Newton too): the warm solve (the first segment's actuator 95 ->
/// 100 kPa, from the 95 kPa equilibrium extrapolated) and one evaluation of the stacked
/// `G` with its Jacobian, to show how the cost grows with the segments.
fn chain(c: &mut Criterion) {
    use softskin::core::chain::{Chain, Link, Payload};
    let seg = softskin::model::preset("parallel-dragonskin10")
        .and_then(|f| f.to_segment())
        .expect("preset loads")
        .with_gravity([0.0, 0.0, 9.81])
        .expect("gravity");
    let s = EquilibriumSettings::default();
    let mut g = c.benchmark_group("chain/parallel-dragonskin10/hanging");
    for n in 1..=4 {
        let links = vec![
            Link {
                segment: seg,
                top_cap_mass: 0.02,
            };
            n
        ];
        let chain = Chain::new(
            &links,
            Payload {
                mass: 0.05,
                force: [0.0; 3],
            },
        )
        .expect("chain");
        let mem = vec![seg.initial_memory(); n];
        let (p95, p100, z) = ([95e3, 0.0, 0.0, 0.0], [100e3, 0.0, 0.0, 0.0], [0.0; 4]);
        fn at<'a>(p: &'a [f64; 4], z: &'a [f64; 4], n: usize) -> Vec<&'a [f64]> {
            (0..n)
                .map(|i| if i == 0 { &p[..] } else { &z[..] })
                .collect()
        }
        let (pr95, pr100) = (at(&p95, &z, n), at(&p100, &z, n));
        let start = chain.solve(&pr95, &mem, None, &s).expect("converges");
        // (from the 95 kPa equilibrium extrapolated to 100 kPa, as the
        // single segment's warm solve starts)
        let guess = start.extrapolate(&pr100).expect("a sensitivity");
        let guess = &guess[..n];
        let warm = chain
            .solve(&pr100, &mem, Some(guess), &s)
            .expect("converges");
        println!(
            "chain of {n}: warm solve {:?}, {} iterations, {} evaluations",
            warm.report.status, warm.report.iterations, warm.report.evaluations
        );
        g.bench_function(format!("{n} segments/warm"), |b| {
            b.iter(|| chain.solve(black_box(&pr100), &mem, Some(guess), &s))
        });
        g.bench_function(format!("{n} segments/G+jacobian"), |b| {
            b.iter(|| chain.evaluate(black_box(start.states()), &pr100, &mem, true, None))
        });
    }
    g.finish();
}

/// The chain's controller (issue 21) on the chain presets: a warm call
/// (the tip 2 mm from the last command's, which was the tip of 40 % of
/// `P_max` everywhere) and a cold one (the table's nearest entries first)
/// for the same target.
fn chain_control(c: &mut Criterion) {
    use softskin::core::chain_control::{ChainController, ChainGoal};
    let mut g = c.benchmark_group("chain-control");
    for name in softskin::model::chain_preset_names() {
        let chain = softskin::model::load_chain(name).expect("preset").chain;
        // the tip's pose under every actuator at 40 % of P_max but the
        // first segment's first, at `first_u` of it
        let pose_at = |first_u: f64| {
            let p: Vec<Vec<f64>> = chain
                .links()
                .iter()
                .enumerate()
                .map(|(i, l)| {
                    (0..l.segment.n_actuators())
                        .map(|a| {
                            let u = if i == 0 && a == 0 { first_u } else { 0.4 };
                            u * l.segment.max_pressure()
                        })
                        .collect()
                })
                .collect();
            let rows: Vec<&[f64]> = p.iter().map(|v| &v[..]).collect();
            let mem = chain.initial_memory();
            let e = chain
                .solve(
                    &rows,
                    &mem[..chain.len()],
                    None,
                    &EquilibriumSettings::default(),
                )
                .expect("converges");
            let pose = chain.tip_pose(e.states());
            (
                pose.translation.vector,
                pose.rotation * nalgebra::Vector3::z(),
            )
        };
        let (t, _) = pose_at(0.4);
        let first = ChainGoal::Tip {
            position: [t[0], t[1], t[2]],
        };
        let next = ChainGoal::Tip {
            position: [t[0] + 2e-3, t[1], t[2]],
        };
        let ctl = ChainController::new(chain, Default::default()).expect("controller");
        warm_and_cold(&mut g, &ctl, &format!("{name}/"), &first, &next);
        // the tip's pose (position and axis): from the pose of 40 % of
        // P_max everywhere to that of the first actuator at 45 % (a
        // reachable pose nearby), warm and cold
        let pose_of = |first_u: f64| {
            let (t, z) = pose_at(first_u);
            ChainGoal::TipPose {
                position: [t[0], t[1], t[2]],
                axis: [z[0], z[1], z[2]],
            }
        };
        let (from, to) = (pose_of(0.4), pose_of(0.45));
        warm_and_cold(&mut g, &ctl, &format!("{name}/pose-"), &from, &to);
    }
    g.finish();
}

/// A chain controller's call for `to`, warm (after the call for `first`)
/// and cold (from its table), benched as `{label}warm` and `{label}cold`.
fn warm_and_cold(
    g: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
    ctl: &softskin::core::chain_control::ChainController,
    label: &str,
    first: &softskin::core::chain_control::ChainGoal,
    to: &softskin::core::chain_control::ChainGoal,
) {
    let mut warm = ctl.clone();
    warm.solve(first).expect("reached");
    let c = warm.clone().solve(to).expect("reached");
    println!(
        "{label}warm: reachable {}, {} iterations, {} evaluations",
        c.reachable, c.report.iterations, c.report.evaluations
    );
    g.bench_function(format!("{label}warm"), |b| {
        b.iter_batched_ref(
            || warm.clone(),
            |ctl| ctl.solve(black_box(to)).map(|c| c.error),
            criterion::BatchSize::SmallInput,
        )
    });
    let mut cold = warm.clone();
    g.bench_function(format!("{label}cold"), |b| {
        b.iter(|| {
            cold.reset();
            cold.solve(black_box(to)).map(|c| c.error)
        })
    });
}

/// The chain's estimator (issue 21) on the chain presets: one tick from
/// the exact sensor lengths of an equilibrium (each segment's actuator 0
/// at 55 % and actuator 1 at 35 % of `P_max`, then actuator 0 5 kPa
/// higher), warm (after the tick before, as a control loop runs it) with
/// the pressures and sensors-only, and cold (no previous estimate).
fn chain_estimate(c: &mut Criterion) {
    use softskin::core::chain_estimate::{ChainEstimator, ChainMeasurement};
    let mut g = c.benchmark_group("chain-estimate");
    for name in softskin::model::chain_preset_names() {
        let chain = softskin::model::load_chain(name).expect("preset").chain;
        let n = chain.len();
        let pressures = |dp: f64| -> Vec<Vec<f64>> {
            chain
                .links()
                .iter()
                .map(|l| {
                    let pm = l.segment.max_pressure();
                    (0..l.segment.n_actuators())
                        .map(|a| match a {
                            0 => 0.55 * pm + dp,
                            1 => 0.35 * pm,
                            _ => 0.0,
                        })
                        .collect()
                })
                .collect()
        };
        let lengths = |p: &[Vec<f64>]| -> Vec<Vec<f64>> {
            let rows: Vec<&[f64]> = p.iter().map(|v| &v[..]).collect();
            let mem = chain.initial_memory();
            let e = chain
                .solve(&rows, &mem[..n], None, &EquilibriumSettings::default())
                .expect("converges");
            chain
                .links()
                .iter()
                .enumerate()
                .map(|(i, l)| {
                    (0..l.segment.n_sensors())
                        .map(|j| e.paths[i][l.segment.sensor_path(j).unwrap()].component_length)
                        .collect()
                })
                .collect()
        };
        let (p0, p1) = (pressures(0.0), pressures(5e3));
        let (l0, l1) = (lengths(&p0), lengths(&p1));
        let (r0, r1): (Vec<&[f64]>, Vec<&[f64]>) = (
            l0.iter().map(|v| &v[..]).collect(),
            l1.iter().map(|v| &v[..]).collect(),
        );
        let (q0, q1): (Vec<&[f64]>, Vec<&[f64]>) = (
            p0.iter().map(|v| &v[..]).collect(),
            p1.iter().map(|v| &v[..]).collect(),
        );
        for (label, with_p) in [("pressures", true), ("sensors-only", false)] {
            let m0 = ChainMeasurement {
                lengths: &r0,
                valid: None,
                pressures: with_p.then_some(&q0[..]),
            };
            let m1 = ChainMeasurement {
                lengths: &r1,
                valid: None,
                pressures: with_p.then_some(&q1[..]),
            };
            let mut est = ChainEstimator::new(chain, Default::default()).expect("estimator");
            est.estimate(&m0).expect("tick");
            let r = est.clone().estimate(&m1).expect("tick");
            println!(
                "{name} warm/{label}: {:?}, {} iterations, {} evaluations",
                r.report.status, r.report.iterations, r.report.evaluations
            );
            // in place, as a control loop runs it (a clone of the ~150 KB
            // estimator before each tick would start it from a cold cache):
            // each iteration ticks back to the first pressures (not timed),
            // then the timed warm tick to the second
            g.bench_function(format!("{name}/warm/{label}"), |b| {
                b.iter_custom(|iters| {
                    let mut total = std::time::Duration::ZERO;
                    for _ in 0..iters {
                        let _ = black_box(est.estimate(black_box(&m0)));
                        let t = std::time::Instant::now();
                        let _ = black_box(est.estimate(black_box(&m1)));
                        total += t.elapsed();
                    }
                    total
                })
            });
            est.reset();
            let r = est.clone().estimate(&m1).expect("tick");
            println!(
                "{name} cold/{label}: {:?}, {} iterations, {} evaluations (+{} for the start)",
                r.report.status,
                r.report.iterations,
                r.report.evaluations,
                r.report.start_evaluations
            );
            g.bench_function(format!("{name}/cold/{label}"), |b| {
                b.iter(|| {
                    est.reset();
                    est.estimate(black_box(&m1)).map(|x| x.report.evaluations)
                })
            });
        }
    }
    g.finish();
}

criterion_group!(
    benches,
    mechanics,
    estimate,
    estimate_loop,
    control,
    control_random,
    closed_loop,
    chain,
    chain_control,
    chain_estimate
);
criterion_main!(benches);

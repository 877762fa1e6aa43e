//! The chain's state estimator (issue 21): exact round trips on the two
//! chain presets' twins, with and without the pressures; noisy sensors on a
//! chain whose model is wrong (the estimate beats the open-loop
//! prediction); bad inputs as typed errors and never a panic; a chain of
//! one against the single segment's estimator.
//!
//! The arms are built in code from `common`'s segments (as
//! `tests/chain_control.rs` builds them; this crate does not depend on
//! `softskin-model`): `arm2-dragonskin10` (two parallel Dragon Skin 10
//! segments hanging, massless caps, no payload) and `arm3-mixed` (parallel
//! Dragon Skin 10, twisting Dragon Skin 10, parallel EcoFlex 00-50,
//! hanging), the values of `fixtures/chains/` (field by field the same
//! segments, caps, payload and gravity as `softskin_model::load_chain`
//! gives; the bench, `benches/mechanics.rs`, loads the presets themselves).

#![allow(clippy::needless_range_loop)]

mod common;

use proptest::prelude::*;
use softskin_core::chain::{Chain, Link, Payload};
use softskin_core::chain_estimate::{
    ChainEstimateError, ChainEstimator, ChainEstimatorSettings, ChainMeasurement,
};
use softskin_core::error::InvalidSetting;
use softskin_core::mechanics::EquilibriumSettings;
use softskin_core::random::SplitMix64;
use softskin_core::sensor::SensorMemory;
use softskin_core::{Features, Segment, State};

const HANGING: [f64; 3] = [0.0, 0.0, 9.81];

fn preset(name: &str) -> Segment {
    common::all_presets(Features::ALL)
        .into_iter()
        .find(|(n, _)| *n == name)
        .map(|(_, s)| s)
        .unwrap()
        .with_gravity(HANGING)
        .unwrap()
}

/// The chain presets' twins, from their segments (a transform of each
/// segment: a stiffer host, for the wrong-model test).
fn arms_with(f: impl Fn(Segment) -> Segment) -> Vec<(&'static str, Chain)> {
    let ds = f(preset("parallel-dragonskin10"));
    let arm2 = Chain::new(&[Link::new(ds), Link::new(ds)], Payload::default()).unwrap();
    let links: Vec<Link> = [
        "parallel-dragonskin10",
        "twisting-dragonskin10",
        "parallel-ecoflex0050",
    ]
    .iter()
    .map(|n| Link::new(f(preset(n))))
    .collect();
    let arm3 = Chain::new(&links, Payload::default()).unwrap();
    vec![("arm2-dragonskin10", arm2), ("arm3-mixed", arm3)]
}

fn arms() -> Vec<(&'static str, Chain)> {
    arms_with(|s| s)
}

/// A smooth path of pressures over `ticks`: per segment, actuators 0 and
/// 1 (or 1 and 2) swing between 45 and 95 % of `P_max`, the others at 0
/// (slack).
fn smooth_path(chain: &Chain, ticks: usize) -> Vec<Vec<Vec<f64>>> {
    (0..ticks)
        .map(|k| {
            chain
                .links()
                .iter()
                .enumerate()
                .map(|(i, l)| {
                    let seg = &l.segment;
                    (0..seg.n_actuators())
                        .map(|a| {
                            let on = (a + i) % 4 < 2;
                            let phase = 2.0 * std::f64::consts::PI * k as f64 / ticks as f64
                                + 1.3 * a as f64
                                + 0.7 * i as f64;
                            if on {
                                seg.max_pressure() * (0.7 + 0.25 * phase.sin())
                            } else {
                                0.0
                            }
                        })
                        .collect()
                })
                .collect()
        })
        .collect()
}

/// One simulated tick: the states, the sensor lengths (m), the pressures.
struct Truth {
    states: Vec<State>,
    lengths: Vec<Vec<f64>>,
    pressures: Vec<Vec<f64>>,
}

/// The chain's equilibria along `path` (each from the last), with the
/// sensors' memory committed tick by tick as a real skin's moves.
fn simulate(chain: &Chain, path: &[Vec<Vec<f64>>]) -> Vec<Truth> {
    let n = chain.len();
    let mut mem = chain.initial_memory();
    let mut last: Option<Vec<State>> = None;
    let s = EquilibriumSettings::default();
    path.iter()
        .map(|p| {
            let rows: Vec<&[f64]> = p.iter().map(|v| &v[..]).collect();
            let eq = chain
                .solve(&rows, &mem[..n], last.as_deref(), &s)
                .expect("the truth's equilibrium");
            let lengths = (0..n)
                .map(|i| {
                    let seg = &chain.links()[i].segment;
                    (0..seg.n_sensors())
                        .map(|j| eq.paths[i][seg.sensor_path(j).unwrap()].component_length)
                        .collect()
                })
                .collect();
            for i in 0..n {
                mem[i].commit(&chain.links()[i].segment, &eq.paths[i]);
            }
            last = Some(eq.states().to_vec());
            Truth {
                states: eq.states().to_vec(),
                lengths,
                pressures: p.clone(),
            }
        })
        .collect()
}

fn rows<T>(v: &[Vec<T>]) -> Vec<&[T]> {
    v.iter().map(|x| &x[..]).collect()
}

/// `values` with Gaussian noise of standard deviation `sd` (their units)
/// added, each then at least `floor` (0 for a pressure).
fn with_noise(values: &[Vec<f64>], sd: f64, floor: f64, rng: &mut SplitMix64) -> Vec<Vec<f64>> {
    values
        .iter()
        .map(|s| {
            s.iter()
                .map(|v| (v + sd * rng.normal()).max(floor))
                .collect()
        })
        .collect()
}

/// The largest absolute error per component of `q` against `truth` (1/m,
/// 1/m, -, rad).
fn component_errors(q: &[State], truth: &[State], worst: &mut [f64; 4]) {
    for (a, b) in q.iter().zip(truth) {
        for (c, (x, y)) in a.to_array().iter().zip(b.to_array()).enumerate() {
            worst[c] = worst[c].max((x - y).abs());
        }
    }
}

/// The largest error of `q` against `truth`, each component relative to
/// `1 + |truth|` (1/m, -, rad).
fn state_error(q: &[State], truth: &[State]) -> f64 {
    let mut worst: f64 = 0.0;
    for (a, b) in q.iter().zip(truth) {
        for (x, y) in a.to_array().iter().zip(b.to_array()) {
            worst = worst.max((x - y).abs() / (1.0 + y.abs()));
        }
    }
    worst
}

#[test]
fn exact_readings_give_the_truth_back_on_both_chains() {
    for (name, chain) in arms() {
        let path = smooth_path(&chain, 30);
        let truth = simulate(&chain, &path);
        // with the pressures
        let mut est = ChainEstimator::new(chain, ChainEstimatorSettings::default()).unwrap();
        let mut worst: f64 = 0.0;
        let mut evaluations = 0;
        for (k, t) in truth.iter().enumerate() {
            let (l, p) = (rows(&t.lengths), rows(&t.pressures));
            let e = est
                .estimate(&ChainMeasurement {
                    lengths: &l,
                    valid: None,
                    pressures: Some(&p),
                })
                .unwrap_or_else(|e| panic!("{name} tick {k}: {e}"));
            assert!(e.report.converged());
            let err = state_error(e.states(), &t.states);
            assert!(err < 1e-6, "{name} tick {k}: {err:.3e}");
            worst = worst.max(err);
            evaluations += e.report.evaluations;
            for i in 0..chain.len() {
                for j in 0..chain.links()[i].segment.n_sensors() {
                    assert!(e.residuals[i][j].abs() < 1e-8, "{name}: {:?}", e.residuals);
                }
                assert!(e.residuals[i][chain.links()[i].segment.n_sensors()].is_nan());
            }
        }
        println!(
            "{name}, with pressures: worst {worst:.2e}, {:.2} evaluations per tick",
            evaluations as f64 / truth.len() as f64
        );
        // sensors only
        let mut est = ChainEstimator::new(chain, ChainEstimatorSettings::default()).unwrap();
        let (mut worst, mut worst_p, mut failed) = (0.0f64, 0.0f64, 0);
        let mut by_component = [0.0; 4];
        let mut evaluations = 0;
        for (k, t) in truth.iter().enumerate() {
            let l = rows(&t.lengths);
            let e = match est.estimate(&ChainMeasurement {
                lengths: &l,
                valid: None,
                pressures: None,
            }) {
                Ok(e) => e,
                Err(e) => {
                    println!("{name} tick {k}: {e}");
                    failed += 1;
                    continue;
                }
            };
            evaluations += e.report.evaluations;
            let err = state_error(e.states(), &t.states);
            worst = worst.max(err);
            component_errors(e.states(), &t.states, &mut by_component);
            assert!(err < 2e-3, "{name} tick {k} sensors only: {err:.3e}");
            // the pressures, where the actuator pulls (observable)
            for i in 0..chain.len() {
                let seg = &chain.links()[i].segment;
                for a in 0..seg.n_actuators() {
                    let truth = t.pressures[i][a];
                    if truth > 0.4 * seg.max_pressure() {
                        let d = (e.pressures[i][a] - truth).abs() / seg.max_pressure();
                        worst_p = worst_p.max(d);
                        assert!(
                            d < 1e-2,
                            "{name} tick {k} segment {i} actuator {a}: {} vs {truth} Pa (std {})",
                            e.pressures[i][a],
                            e.pressure_std[i][a]
                        );
                    }
                    // every pressure within two of its reported spreads
                    // (a slack actuator's covers [0, its threshold])
                    let off = (e.pressures[i][a] - truth).abs();
                    assert!(
                        off <= 2.0 * e.pressure_std[i][a] + 1e-2 * seg.max_pressure(),
                        "{name} tick {k} segment {i} actuator {a}: {} vs {truth} Pa, std {}",
                        e.pressures[i][a],
                        e.pressure_std[i][a]
                    );
                }
            }
        }
        println!(
            "{name}, sensors only: worst state {worst:.2e} (kx, ky, lambda, alpha: {:.1e} {:.1e} {:.1e} {:.1e}), pressures {:.2e} of P_max, {:.2} evaluations per tick",
            by_component[0],
            by_component[1],
            by_component[2],
            by_component[3],
            worst_p,
            evaluations as f64 / truth.len() as f64
        );
        assert_eq!(failed, 0, "{name}: {failed} failed ticks");
    }
}

/// RMS over ticks and components of `q - truth`, per component class
/// (curvatures 1/m).
fn rms_curvature(q: &[Vec<State>], truth: &[Truth]) -> f64 {
    let mut sum = 0.0;
    let mut count = 0;
    for (a, t) in q.iter().zip(truth) {
        for (x, y) in a.iter().zip(&t.states) {
            sum += (x.kx - y.kx).powi(2) + (x.ky - y.ky).powi(2);
            count += 2;
        }
    }
    (sum / count as f64).sqrt()
}

/// The two wrong models of the noise test, as the truth's chain from the
/// estimator's: a host 20 % stiffer than modelled, and a 50 g tip payload
/// the model does not know.
fn plants() -> Vec<(&'static str, Vec<(&'static str, Chain)>)> {
    let stiffer = |s: Segment| {
        let mut b = *s.body();
        b.youngs_modulus *= 1.2;
        s.with_body(b).unwrap()
    };
    let loaded: Vec<(&'static str, Chain)> = arms()
        .into_iter()
        .map(|(name, c)| {
            let payload = Payload {
                mass: 0.05,
                force: [0.0; 3],
            };
            (name, Chain::new(c.links(), payload).unwrap())
        })
        .collect();
    vec![
        ("host 20 % stiffer", arms_with(stiffer)),
        ("unknown 50 g payload", loaded),
    ]
}

#[test]
fn with_noisy_sensors_the_estimate_beats_the_wrong_models_prediction() {
    for (wrong, plant_arms) in plants() {
        for ((name, model), (_, plant)) in arms().into_iter().zip(plant_arms) {
            let path = smooth_path(&model, 30);
            let truth = simulate(&plant, &path);
            let mut rng = SplitMix64::new(2026);
            let sigma = 1e-4;
            let settings = ChainEstimatorSettings {
                sensor_noise: sigma,
                ..ChainEstimatorSettings::default()
            };
            let mut est = ChainEstimator::new(model, settings).unwrap();
            let n = model.len();
            let mut mem = model.initial_memory();
            let (mut estimated, mut predicted) = (vec![], vec![]);
            for (k, t) in truth.iter().enumerate() {
                let noisy: Vec<Vec<f64>> = t
                    .lengths
                    .iter()
                    .map(|s| s.iter().map(|l| l + sigma * rng.normal()).collect())
                    .collect();
                let (l, p) = (rows(&noisy), rows(&t.pressures));
                let e = est
                    .estimate(&ChainMeasurement {
                        lengths: &l,
                        valid: None,
                        pressures: Some(&p),
                    })
                    .unwrap_or_else(|e| panic!("{name}, {wrong}, tick {k}: {e}"));
                estimated.push(e.states().to_vec());
                // the open-loop prediction: the estimating chain's own
                // equilibrium under the known pressures
                let eq = model
                    .solve(&p, &mem[..n], None, &EquilibriumSettings::default())
                    .unwrap();
                for i in 0..n {
                    mem[i].commit(&model.links()[i].segment, &eq.paths[i]);
                }
                predicted.push(eq.states().to_vec());
            }
            let (e, p) = (
                rms_curvature(&estimated, &truth),
                rms_curvature(&predicted, &truth),
            );
            println!(
                "{name}, {wrong}: RMS curvature error, estimate {e:.4} 1/m, prediction {p:.4} 1/m ({:.2} x)",
                e / p
            );
            assert!(e < p, "{name}, {wrong}: estimate {e} vs prediction {p}");
        }
    }
}

/// The sensors' fit statistic: with 0.1 mm noise on the true model its
/// mean per sensor row stays under 1 (the estimate absorbs part of the
/// noise); with one sensor reading 1 mm long (a bias no state explains,
/// the model's rows holding the state) it is above 4 and 8 x that, and a
/// missing sensor has no row in it.
#[test]
fn the_sensors_fit_says_when_a_reading_does_not_fit() {
    for (name, chain) in arms() {
        let path = smooth_path(&chain, 20);
        let truth = simulate(&chain, &path);
        let sigma = 1e-4;
        let settings = ChainEstimatorSettings {
            sensor_noise: sigma,
            // (the fault test off: it would leave the biased sensor out,
            // `a_stuck_or_dead_sensor_is_flagged_within_ten_ticks`)
            fault_chi2: 1e12,
            ..ChainEstimatorSettings::default()
        };
        let mut healthy = f64::NAN;
        for bias in [0.0, 1e-3] {
            let mut rng = SplitMix64::new(7);
            let mut est = ChainEstimator::new(chain, settings).unwrap();
            let (mut chi2, mut rows_in) = (0.0, 0);
            for t in &truth {
                let mut noisy: Vec<Vec<f64>> = t
                    .lengths
                    .iter()
                    .map(|s| s.iter().map(|l| l + sigma * rng.normal()).collect())
                    .collect();
                noisy[0][1] += bias;
                let valid: Vec<Vec<bool>> = noisy
                    .iter()
                    .enumerate()
                    .map(|(i, s)| (0..s.len()).map(|j| !(i == 1 && j == 0)).collect())
                    .collect();
                let (l, p, v) = (rows(&noisy), rows(&t.pressures), rows(&valid));
                let e = est
                    .estimate(&ChainMeasurement {
                        lengths: &l,
                        valid: Some(&v),
                        pressures: Some(&p),
                    })
                    .unwrap();
                let total: usize = noisy.iter().map(|s| s.len()).sum();
                assert_eq!(e.sensor_rows, total - 1);
                chi2 += e.sensor_chi2;
                rows_in += e.sensor_rows;
            }
            let mean = chi2 / rows_in as f64;
            println!("{name}, bias {bias} m: sensors' chi2 per row {mean:.2}");
            if bias == 0.0 {
                assert!(mean < 1.0, "{name}: {mean}");
                healthy = mean;
            } else {
                // (10 sigma on one of 7 rows, part of it absorbed)
                assert!(
                    mean > 4.0 && mean > 8.0 * healthy,
                    "{name}: {mean} vs {healthy}"
                );
            }
        }
    }
}

#[test]
fn a_chain_of_one_is_the_single_segments_estimate() {
    use softskin_core::estimate::{Estimator, EstimatorSettings, Measurement};
    let seg = preset("parallel-dragonskin10");
    let chain = Chain::single(seg);
    let path = smooth_path(&chain, 20);
    let truth = simulate(&chain, &path);
    let mut est = ChainEstimator::new(chain, ChainEstimatorSettings::default()).unwrap();
    let mut single = Estimator::new(seg, EstimatorSettings::default()).unwrap();
    for (k, t) in truth.iter().enumerate() {
        let (l, p) = (rows(&t.lengths), rows(&t.pressures));
        let e = est
            .estimate(&ChainMeasurement {
                lengths: &l,
                valid: None,
                pressures: Some(&p),
            })
            .unwrap();
        let s = single
            .estimate(&Measurement {
                lengths: &t.lengths[0],
                valid: None,
                pressures: Some(&t.pressures[0]),
            })
            .unwrap();
        let (ec, es) = (
            state_error(e.states(), &t.states),
            state_error(&[s.state], &t.states),
        );
        assert!(
            ec < 1e-6 && es < 1e-6,
            "tick {k}: chain {ec:.2e}, single {es:.2e}"
        );
        // the two agree with each other as with the truth
        assert!(state_error(e.states(), &[s.state]) < 2e-6);
        // and carry the same sensor memory
        for j in 0..8 {
            assert!((e.memory[0].eps_max[j] - s.memory.eps_max[j]).abs() < 1e-9);
        }
    }
}

#[test]
fn missing_sensors_and_a_reset_are_handled() {
    let (_, chain) = arms().remove(0);
    let path = smooth_path(&chain, 6);
    let truth = simulate(&chain, &path);
    let mut est = ChainEstimator::new(chain, ChainEstimatorSettings::default()).unwrap();
    let valid = vec![vec![true, false, true, true], vec![true, true, true, false]];
    let v = rows(&valid);
    for (k, t) in truth.iter().enumerate() {
        if k == 3 {
            est.reset();
        }
        let (l, p) = (rows(&t.lengths), rows(&t.pressures));
        let e = est
            .estimate(&ChainMeasurement {
                lengths: &l,
                valid: Some(&v),
                pressures: Some(&p),
            })
            .unwrap();
        assert_eq!(e.report.cold, k == 0 || k == 3);
        assert!(e.residuals[0][1].is_nan() && e.residuals[1][3].is_nan());
        assert!(state_error(e.states(), &t.states) < 1e-6);
        assert!(e.state_std(0).iter().all(|s| s.is_finite() && *s > 0.0));
    }
}

#[test]
fn bad_inputs_and_settings_are_typed_errors() {
    let (_, chain) = arms().remove(1);
    let d = ChainEstimatorSettings::default();
    for (s, field) in [
        (
            ChainEstimatorSettings {
                sensor_noise: 0.0,
                ..d
            },
            "sensor_noise",
        ),
        (
            ChainEstimatorSettings {
                model_noise: [0.1, f64::NAN, 1e-3, 1e-3],
                ..d
            },
            "model_noise",
        ),
        (
            ChainEstimatorSettings {
                process_noise: [0.1, 0.1, -1.0, 1e-3],
                ..d
            },
            "process_noise",
        ),
        (
            ChainEstimatorSettings {
                pressure_walk: f64::INFINITY,
                ..d
            },
            "pressure_walk",
        ),
        (
            ChainEstimatorSettings {
                max_iterations: 0,
                ..d
            },
            "max_iterations",
        ),
        (
            ChainEstimatorSettings {
                mechanics: EquilibriumSettings {
                    max_bend_step: 0.0,
                    ..d.mechanics
                },
                ..d
            },
            "mechanics.max_bend_step",
        ),
        (
            ChainEstimatorSettings {
                pressure_noise: 0.0,
                ..d
            },
            "pressure_noise",
        ),
        (
            ChainEstimatorSettings {
                exact_model_switch: 0.6,
                ..d
            },
            "exact_model_switch",
        ),
    ] {
        match ChainEstimator::new(chain, s) {
            Err(ChainEstimateError::Settings(InvalidSetting { field: f, .. })) => {
                assert_eq!(f, field)
            }
            other => panic!("{field}: {other:?}"),
        }
    }
    let mut est = ChainEstimator::new(chain, d).unwrap();
    let good: Vec<Vec<f64>> = chain
        .links()
        .iter()
        .map(|l| vec![0.1; l.segment.n_sensors()])
        .collect();
    let p: Vec<Vec<f64>> = chain
        .links()
        .iter()
        .map(|l| vec![50e3; l.segment.n_actuators()])
        .collect();
    let (g, pr) = (rows(&good), rows(&p));
    // too few segments
    let e = est.estimate(&ChainMeasurement {
        lengths: &g[..2],
        valid: None,
        pressures: None,
    });
    assert_eq!(
        e.unwrap_err(),
        ChainEstimateError::SegmentCount {
            what: "lengths",
            expected: 3,
            got: 2
        }
    );
    let e = est.estimate(&ChainMeasurement {
        lengths: &g,
        valid: None,
        pressures: Some(&pr[..1]),
    });
    assert!(matches!(
        e,
        Err(ChainEstimateError::SegmentCount {
            what: "pressures",
            ..
        })
    ));
    // a segment with a sensor too few
    let mut short = good.clone();
    short[1].pop();
    let s = rows(&short);
    assert_eq!(
        est.estimate(&ChainMeasurement {
            lengths: &s,
            valid: None,
            pressures: None,
        })
        .unwrap_err(),
        ChainEstimateError::ValueCount {
            segment: 1,
            what: "lengths",
            expected: 4,
            got: 3
        }
    );
    // flags of the wrong length
    let flags = vec![vec![true; 4], vec![true; 5], vec![true; 4]];
    let f = rows(&flags);
    assert!(matches!(
        est.estimate(&ChainMeasurement {
            lengths: &g,
            valid: Some(&f),
            pressures: None,
        }),
        Err(ChainEstimateError::ValueCount {
            segment: 1,
            what: "valid",
            ..
        })
    ));
    // a NaN reading, then the same reading marked missing
    let mut nan = good.clone();
    nan[2][3] = f64::NAN;
    let nn = rows(&nan);
    assert!(matches!(
        est.estimate(&ChainMeasurement {
            lengths: &nn,
            valid: None,
            pressures: Some(&pr),
        }),
        Err(ChainEstimateError::BadLength {
            segment: 2,
            sensor: 3,
            ..
        })
    ));
    let mut mask = vec![vec![true; 4]; 3];
    mask[2][3] = false;
    let mk = rows(&mask);
    assert!(!matches!(
        est.estimate(&ChainMeasurement {
            lengths: &nn,
            valid: Some(&mk),
            pressures: Some(&pr),
        }),
        Err(ChainEstimateError::BadLength { .. })
    ));
    est.reset();
    // NaN and negative pressures, a pressure too few
    for (bad, value) in [(f64::NAN, true), (-1.0, true), (0.0, false)] {
        let mut q = p.clone();
        if value {
            q[0][2] = bad;
        } else {
            q[2].pop();
        }
        let qq = rows(&q);
        let e = est.estimate(&ChainMeasurement {
            lengths: &g,
            valid: None,
            pressures: Some(&qq),
        });
        if value {
            assert!(
                matches!(
                    e,
                    Err(ChainEstimateError::BadPressure {
                        segment: 0,
                        actuator: 2,
                        ..
                    })
                ),
                "{e:?}"
            );
        } else {
            assert!(matches!(
                e,
                Err(ChainEstimateError::ValueCount {
                    segment: 2,
                    what: "pressures",
                    ..
                })
            ));
        }
    }
    // errors carry their data into their message
    let msg = ChainEstimateError::BadLength {
        segment: 1,
        sensor: 2,
        value: f64::NAN,
    }
    .to_string();
    assert!(msg.contains("lengths[1][2]"), "{msg}");
}

#[test]
fn a_tick_that_does_not_converge_is_an_error_and_not_the_next_prior() {
    let (_, chain) = arms().remove(0);
    let path = smooth_path(&chain, 3);
    let truth = simulate(&chain, &path);
    let tight = ChainEstimatorSettings {
        max_iterations: 1,
        ..ChainEstimatorSettings::default()
    };
    let mut est = ChainEstimator::new(chain, tight).unwrap();
    // readings far from anything the model does: 1 cm off each
    let off: Vec<Vec<f64>> = truth[0]
        .lengths
        .iter()
        .map(|s| s.iter().map(|l| l + 0.01).collect())
        .collect();
    let o = rows(&off);
    let before: [SensorMemory; 4] = *est.memory();
    let e = est.estimate(&ChainMeasurement {
        lengths: &o,
        valid: None,
        pressures: None,
    });
    match e {
        Err(ChainEstimateError::NotConverged { report }) => {
            assert!(!report.converged() && report.iterations >= 1);
            assert!(report.initial_cost.is_finite());
        }
        other => panic!("{other:?}"),
    }
    assert!(!est.is_warm(), "a failed tick is no prior");
    assert_eq!(*est.memory(), before, "nor does it move the memory");
}

/// The random readings of the property test: per segment four lengths,
/// some wild.
fn reading() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => 0.085f64..0.125,
        1 => prop::num::f64::ANY,
        1 => 1e-9f64..1e3,
        1 => Just(0.0),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn random_readings_never_panic(
        lengths in prop::collection::vec(prop::collection::vec(reading(), 4), 2),
        valid in prop::collection::vec(prop::collection::vec(any::<bool>(), 4), 2),
        pressures in prop::collection::vec(prop::collection::vec(
            prop_oneof![4 => 0.0f64..172e3, 1 => prop::num::f64::ANY], 4), 2),
        with_pressures in any::<bool>(),
        ticks in 1usize..4,
    ) {
        let (_, chain) = arms().remove(0);
        let mut est = ChainEstimator::new(chain, ChainEstimatorSettings::default()).unwrap();
        let (l, v, p) = (rows(&lengths), rows(&valid), rows(&pressures));
        for _ in 0..ticks {
            let m = ChainMeasurement {
                lengths: &l,
                valid: Some(&v),
                pressures: with_pressures.then_some(&p[..]),
            };
            if let Ok(e) = est.estimate(&m) {
                prop_assert!(e.states().iter().all(|q| q.is_finite()));
                prop_assert!(e.report.converged());
                prop_assert!(e.pressures.iter().flatten().all(|p| p.is_finite()));
            }
        }
    }
}

/// How a log gives the estimator the pressures.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Pressures {
    /// Measured, with 50 Pa of noise.
    Noisy,
    /// Not given (latent).
    Latent,
}

/// One simulated log's outcome: per tick the estimate and the open-loop
/// prediction (the model's equilibrium under the noisy pressures, its
/// sensor memory committed tick by tick), the truth, and the exact-model
/// test's mean probability and misfit over the warm ticks.
struct Log {
    /// Per tick, per segment: the sensors flagged (bit `j`).
    flagged: Vec<Vec<u8>>,
    estimated: Vec<Vec<State>>,
    predicted: Vec<Vec<State>>,
    truth: Vec<Truth>,
    probability: f64,
    misfit: f64,
}

/// The estimator on `model` against the truth's chain `plant` along a
/// smooth path of `ticks`, with 0.1 mm sensor noise and the pressures as
/// `pressures` says.
fn run_log(
    model: Chain,
    plant: &Chain,
    ticks: usize,
    pressures: Pressures,
    settings: ChainEstimatorSettings,
) -> Log {
    run_faulty_log(model, plant, ticks, pressures, settings, None)
}

/// A sensor gone wrong: segment, sensor, the tick it goes, and what it
/// reads from then on.
#[derive(Clone, Copy, Debug)]
enum Fault {
    /// Its reading of that tick, frozen.
    Stuck(usize, usize, usize),
    /// A constant 1 cm short of its reading of that tick.
    Dead(usize, usize, usize),
}

/// [`run_log`] with a sensor gone wrong.
fn run_faulty_log(
    model: Chain,
    plant: &Chain,
    ticks: usize,
    pressures: Pressures,
    settings: ChainEstimatorSettings,
    fault: Option<Fault>,
) -> Log {
    let path = smooth_path(&model, ticks);
    let truth = simulate(plant, &path);
    let mut rng = SplitMix64::new(2027);
    let sigma = settings.sensor_noise;
    let mut est = ChainEstimator::new(model, settings).unwrap();
    let n = model.len();
    let mut mem = model.initial_memory();
    let (mut estimated, mut predicted, mut flagged) = (vec![], vec![], vec![]);
    let (mut probability, mut misfit, mut warm) = (0.0, 0.0, 0);
    let mut frozen = f64::NAN;
    for (k, t) in truth.iter().enumerate() {
        let mut noisy = with_noise(&t.lengths, sigma, f64::NEG_INFINITY, &mut rng);
        match fault {
            Some(Fault::Stuck(i, j, from)) | Some(Fault::Dead(i, j, from)) if k >= from => {
                if k == from {
                    frozen = noisy[i][j]
                        - if matches!(fault, Some(Fault::Dead(..))) {
                            0.01
                        } else {
                            0.0
                        };
                }
                noisy[i][j] = frozen;
            }
            _ => {}
        }
        let given = with_noise(&t.pressures, 50.0, 0.0, &mut rng);
        let (l, p) = (rows(&noisy), rows(&given));
        let e = est
            .estimate(&ChainMeasurement {
                lengths: &l,
                valid: None,
                pressures: (pressures == Pressures::Noisy).then_some(&p[..]),
            })
            .unwrap_or_else(|e| panic!("tick {k}: {e}"));
        assert!(e.report.converged());
        assert!((0.0..=1.0).contains(&e.exact_model_probability));
        if !e.report.cold && settings.exact_model_switch > 0.0 {
            probability += e.exact_model_probability;
            misfit += e.exact_model_misfit;
            warm += 1;
        } else {
            assert_eq!(e.exact_model_probability, 0.0);
            assert!(e.exact_model_misfit.is_nan());
        }
        estimated.push(e.states().to_vec());
        flagged.push(
            (0..n)
                .map(|i| {
                    (0..model.links()[i].segment.n_sensors())
                        .filter(|&j| e.is_flagged(i, j))
                        .fold(0u8, |b, j| b | 1 << j)
                })
                .collect(),
        );
        let eq = model
            .solve(&p, &mem[..n], None, &EquilibriumSettings::default())
            .unwrap();
        for i in 0..n {
            mem[i].commit(&model.links()[i].segment, &eq.paths[i]);
        }
        predicted.push(eq.states().to_vec());
    }
    Log {
        flagged,
        estimated,
        predicted,
        truth,
        probability: probability / warm.max(1) as f64,
        misfit: misfit / warm.max(1) as f64,
    }
}

/// RMS over ticks and segments of `q - truth` per component (1/m, 1/m,
/// -, rad).
fn rms_by_component(q: &[Vec<State>], truth: &[Truth]) -> [f64; 4] {
    let mut sum = [0.0; 4];
    let mut count = 0;
    for (a, t) in q.iter().zip(truth) {
        for (x, y) in a.iter().zip(&t.states) {
            for (c, (u, v)) in x.to_array().iter().zip(y.to_array()).enumerate() {
                sum[c] += (u - v) * (u - v);
            }
            count += 1;
        }
    }
    sum.map(|s| (s / count as f64).sqrt())
}

/// The right-model logs of the exact-model tests: per arm and pressure
/// mode, the RMS curvature error (1/m) of the estimate with the test on,
/// of the filter alone (the test off), of the open-loop prediction, and
/// the test's mean probability and misfit.
fn right_model_cells(pressures: Pressures) -> Vec<(&'static str, [f64; 5])> {
    arms()
        .into_iter()
        .map(|(name, chain)| {
            let on = ChainEstimatorSettings::default();
            let off = ChainEstimatorSettings {
                exact_model_switch: 0.0,
                ..on
            };
            let with = run_log(chain, &chain, 300, pressures, on);
            let without = run_log(chain, &chain, 300, pressures, off);
            let e = rms_curvature(&with.estimated, &with.truth);
            let f = rms_curvature(&without.estimated, &without.truth);
            let p = rms_curvature(&with.predicted, &with.truth);
            let (ec, pc) = (
                rms_by_component(&with.estimated, &with.truth),
                rms_by_component(&with.predicted, &with.truth),
            );
            println!(
                "{name}, right model, {pressures:?}: RMS curvature error, estimate {e:.2e} 1/m, prediction {p:.2e} 1/m ({:.2} x), filter alone {f:.2e} 1/m ({:.2} x); lambda {:.1e} vs {:.1e}, alpha {:.1e} vs {:.1e}; P(exact) {:.3}, misfit {:.2}",
                e / p,
                f / p,
                ec[2],
                pc[2],
                ec[3],
                pc[3],
                with.probability,
                with.misfit
            );
            (name, [e, f, p, with.probability, with.misfit])
        })
        .collect()
}

/// On a right model (truth = model; 300 ticks, 0.1 mm sensor noise) the
/// exact-model test keeps the estimate to the model: with the pressures
/// given (50 Pa of noise) its RMS curvature error is under a quarter of
/// the filter's alone (which follows the sensors' noise), the probability
/// that the model is exact is high and its misfit about 1 per row. Without
/// the pressures it is under the filter's alone too, though only just: as
/// many latent pressures as sensors (arm2: 8 and 8) leave the exact model
/// able to explain any reading but for the pressures' walk, so the test
/// tells the hypotheses apart only weakly (probability about 0.1-0.2).
#[test]
fn on_a_right_model_the_estimate_keeps_to_the_model() {
    for (name, [e, f, _, probability, misfit]) in right_model_cells(Pressures::Noisy) {
        assert!(e < 0.25 * f, "{name}: {e} vs the filter's {f}");
        assert!(probability > 0.9, "{name}: {probability}");
        assert!((0.5..2.0).contains(&misfit), "{name}: {misfit}");
    }
    for (name, [e, f, _, _, _]) in right_model_cells(Pressures::Latent) {
        assert!(e < f, "{name}, sensors only: {e} vs the filter's {f}");
    }
}

/// The target (issue 14's, for the chain): on a right model with the
/// pressures given, the estimate's RMS curvature error within 1.15 x the
/// open-loop prediction's. A miss (docs/chains.md): about 6 x. The chain's
/// filter follows the sensors' noise at about 40 x the prediction's error
/// (the single segment's at 1.2-1.5 x), and on the few ticks whose noise
/// the filter's wider predictive explains better the probability dips to
/// 0.4-0.8 (the switch, 0.02, bounds how sure the test can become): those
/// ticks cost most of it.
#[test]
#[ignore = "a miss: about 6 x the prediction (docs/chains.md)"]
fn on_a_right_model_the_estimate_is_within_1_15_x_the_prediction() {
    for (name, [e, _, p, _, _]) in right_model_cells(Pressures::Noisy) {
        assert!(e <= 1.15 * p, "{name}: {e} vs {p}");
    }
}

/// On a wrong model (a host 20 % stiffer, or a 50 g payload the model
/// does not know) the test finds the model in error and the estimate is
/// the filter's: it beats the open-loop prediction as without the test,
/// and the probability that the model is exact stays low.
#[test]
fn on_a_wrong_model_the_test_leaves_the_estimate_to_the_filter() {
    for (wrong, plant_arms) in plants() {
        for ((name, model), (_, plant)) in arms().into_iter().zip(plant_arms) {
            for pressures in [Pressures::Noisy, Pressures::Latent] {
                let on = ChainEstimatorSettings::default();
                let off = ChainEstimatorSettings {
                    exact_model_switch: 0.0,
                    ..on
                };
                let with = run_log(model, &plant, 300, pressures, on);
                let without = run_log(model, &plant, 300, pressures, off);
                let e = rms_curvature(&with.estimated, &with.truth);
                let f = rms_curvature(&without.estimated, &without.truth);
                let p = rms_curvature(&with.predicted, &with.truth);
                println!(
                    "{name}, {wrong}, {pressures:?}: RMS curvature error, estimate {e:.4} 1/m, prediction {p:.4} 1/m ({:.2} x), filter alone {f:.4} ({:.2} x); P(exact) {:.3}, misfit {:.1}",
                    e / p,
                    f / p,
                    with.probability,
                    with.misfit
                );
                assert!(e < p, "{name}, {wrong}: {e} vs {p}");
                assert!(e < 1.05 * f, "{name}, {wrong}: {e} vs the filter's {f}");
                assert!(
                    with.probability < 0.1,
                    "{name}, {wrong}: {}",
                    with.probability
                );
            }
        }
    }
}

/// (arm, fault, tick 5 sigma off, tick flagged, error ratio, a healthy
/// sensor flagged)
type FaultCell = (String, Fault, Option<usize>, Option<usize>, f64, bool);

/// The fault logs: per arm and fault, the tick the sensor's reading is
/// first 5 sigma off the truth and the tick it is flagged, the RMS
/// curvature error against the healthy log's (the same noise), and
/// whether a healthy sensor was flagged (in either log).
fn fault_cells() -> Vec<FaultCell> {
    let mut out = vec![];
    for (name, chain) in arms() {
        let s = ChainEstimatorSettings::default();
        let healthy = run_log(chain, &chain, 300, Pressures::Noisy, s);
        let h = rms_curvature(&healthy.estimated, &healthy.truth);
        let healthy_flagged = healthy.flagged.iter().flatten().any(|b| *b != 0);
        for fault in [
            Fault::Stuck(0, 1, 100),
            Fault::Dead(0, 1, 100),
            Fault::Stuck(1, 2, 150),
        ] {
            let (Fault::Stuck(i, j, from) | Fault::Dead(i, j, from)) = fault;
            let log = run_faulty_log(chain, &chain, 300, Pressures::Noisy, s, Some(fault));
            // (the same noise: the frozen reading is the healthy log's
            // noisy one; its truth within noise of it)
            let frozen = match fault {
                Fault::Stuck(..) => log.truth[from].lengths[i][j],
                Fault::Dead(..) => log.truth[from].lengths[i][j] - 0.01,
            };
            let off = (from..300)
                .find(|&k| (log.truth[k].lengths[i][j] - frozen).abs() > 5.0 * s.sensor_noise);
            let flag = (from..300).find(|&k| log.flagged[k][i] & (1 << j) != 0);
            let others = log.flagged.iter().any(|b| {
                b.iter()
                    .enumerate()
                    .any(|(ii, v)| if ii == i { v & !(1 << j) != 0 } else { *v != 0 })
            });
            let ratio = rms_curvature(&log.estimated, &log.truth) / h;
            println!(
                "{name}, {fault:?}: 5 sigma off at tick {off:?}, flagged at {flag:?}; RMS curvature error {:.2} x the healthy log's ({h:.2e} 1/m)",
                ratio
            );
            out.push((
                name.to_string(),
                fault,
                off,
                flag,
                ratio,
                others || healthy_flagged,
            ));
        }
    }
    out
}

/// A stuck or dead sensor on a right model (pressures given, 300 ticks,
/// 0.1 mm noise): flagged within 10 ticks of its reading being 5 sigma off
/// the truth (`ChainEstimate::status`), no healthy sensor ever flagged (in
/// the faulty log nor in the healthy one), and a dead sensor's log within
/// 1.3 x the healthy log's RMS curvature error (the stuck sensor's: the
/// test below).
#[test]
fn a_stuck_or_dead_sensor_is_flagged_within_ten_ticks() {
    for (name, fault, off, flag, ratio, others) in fault_cells() {
        let off = off.unwrap_or(300);
        if off < 290 {
            let flag = flag.unwrap_or(usize::MAX);
            assert!(
                flag <= off + 10,
                "{name}, {fault:?}: off at {off}, flagged at {flag}"
            );
        }
        assert!(!others, "{name}, {fault:?}: a healthy sensor flagged");
        if let Fault::Dead(..) = fault {
            assert!(ratio <= 1.3, "{name}, {fault:?}: {ratio} x the healthy log");
        }
    }
}

/// Issue 14's target for a stuck sensor: the log's RMS curvature error
/// within 1.3 x the healthy log's (1.06, 1.22 / 1.09, 0.97 x). Until
/// session 21 a miss (1.42, 2.22 / 1.18, 1.69 x): the frozen reading was
/// taken again as a new measurement on every tick until it was flagged.
/// Now a reading repeated bit for bit while most of its segment's sensors'
/// changed is a stale sample, missing that tick (the single segment's
/// rule), and a frozen one is stuck by its own look (`FrozenRun`).
#[test]
fn a_stuck_sensors_log_is_within_1_3_x_the_healthy_logs() {
    for (name, fault, _, _, ratio, _) in fault_cells() {
        assert!(ratio <= 1.3, "{name}, {fault:?}: {ratio} x the healthy log");
    }
}

/// Measured pressures that take actuators slack and taut again, at a
/// control loop's rate (1000 ticks a swing, 0.1 mm sensor noise, 50 Pa on
/// the pressures): every tick converges. Where an actuator goes slack the
/// model rows' slope jumps in the state (its pull vanishes, seed 000 eq.
/// 10's clamp); before the chain tick held a step on that kink too (as it
/// held latent pressures' kinks), such ticks stalled the line search
/// (`NoProgress`, about one in a thousand on a 1 kHz arm2 spiral).
#[test]
fn measured_pressures_across_an_actuators_threshold_never_fail_a_tick() {
    for (name, chain) in arms() {
        let n = chain.len();
        let ticks = 3000;
        let path: Vec<Vec<Vec<f64>>> = (0..ticks)
            .map(|k| {
                chain
                    .links()
                    .iter()
                    .enumerate()
                    .map(|(i, l)| {
                        let seg = &l.segment;
                        (0..seg.n_actuators())
                            .map(|a| {
                                let phase = 2.0 * std::f64::consts::PI * k as f64 / 1000.0
                                    + 1.9 * a as f64
                                    + 0.7 * i as f64;
                                seg.max_pressure() * (0.3 + 0.3 * phase.sin()).max(0.0)
                            })
                            .collect()
                    })
                    .collect()
            })
            .collect();
        let truth = simulate(&chain, &path);
        let settings = ChainEstimatorSettings::default();
        let mut est = ChainEstimator::new(chain, settings).unwrap();
        let mut rng = SplitMix64::new(7);
        let mut failed = vec![];
        for (k, t) in truth.iter().enumerate() {
            let noisy = with_noise(
                &t.lengths,
                settings.sensor_noise,
                f64::NEG_INFINITY,
                &mut rng,
            );
            let given = with_noise(&t.pressures, 50.0, 0.0, &mut rng);
            let (l, p) = (rows(&noisy), rows(&given));
            match est.estimate(&ChainMeasurement {
                lengths: &l,
                valid: None,
                pressures: Some(&p[..]),
            }) {
                Ok(e) => assert!(e.states()[..n].iter().all(|q| q.is_finite())),
                Err(e) => failed.push(format!("tick {k}: {e}")),
            }
        }
        assert!(
            failed.is_empty(),
            "{name}: {} ticks failed: {failed:?}",
            failed.len()
        );
    }
}

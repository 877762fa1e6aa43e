//! The state estimator: noise-free round trips over the pressure grid on
//! every preset, an honest covariance (NEES inside its chi-square band),
//! an unresponsive sensor flagged, missing sensors, bad input.

#![allow(clippy::needless_range_loop)]

mod common;

use softskin_core::estimate::{EstimateError, Estimator, Measurement, Settings};
use softskin_core::mechanics::{solve, Settings as MechSettings};
use softskin_core::{Features, Segment, State};

fn lengths(seg: &Segment, p: &[f64]) -> (State, Vec<f64>) {
    let mem = seg.initial_memory();
    let e = solve(seg, p, &mem, None, &MechSettings::default()).expect("mechanics");
    let mut l = vec![0.0; seg.n_sensors()];
    e.sensor_lengths(seg, &mut l);
    (e.state, l)
}

fn grid(pmax: f64) -> Vec<[f64; 4]> {
    let lv = [0.0, 0.3, 0.6, 1.0];
    let mut v = Vec::new();
    for k in 0..4 {
        for &a in &lv {
            let mut p = [0.0; 4];
            p[k] = a * pmax;
            v.push(p);
            let mut p2 = p;
            p2[(k + 1) % 4] = 0.5 * pmax;
            v.push(p2);
        }
    }
    v.push([0.4 * pmax; 4]);
    v
}

fn err(a: &State, b: &State) -> f64 {
    (a.to_vector() - b.to_vector()).amax()
}

#[test]
fn noise_free_round_trip_with_pressures() {
    for (name, seg) in common::all_presets(Features::ALL) {
        for p in grid(seg.max_pressure()) {
            let (truth, l) = lengths(&seg, &p);
            // sensors + mechanics prior, cold
            let mut est = Estimator::new(seg, Settings::default()).unwrap();
            let e = est
                .estimate(&Measurement {
                    lengths: &l,
                    valid: None,
                    pressures: Some(&p),
                })
                .unwrap_or_else(|e| panic!("{name} {p:?}: {e}"));
            assert!(
                err(&e.state, &truth) < 1e-8,
                "{name} {p:?}: {:?} vs {truth:?}",
                e.state
            );
            assert_eq!(e.flagged, 0);
        }
    }
}

#[test]
fn noise_free_round_trip_from_the_sensors_alone() {
    // no mechanics prior, no walk: the sensors (and the pressures' share of
    // the interface stretch) alone; parallel skins do not see the twist at
    // first order, which stays at its start (0, the truth)
    let mut settings = Settings {
        mechanics_prior: None,
        process_noise: None,
        ..Settings::default()
    };
    // along the all-but-flat direction of a parallel skin LM needs more steps;
    // and this test asks for the lengths to 1e-10 m, a tighter solve than
    // the default stop (a predicted decrease below 1e-10 sigma^2)
    settings.solver.max_iterations = 300;
    settings.solver.min_predicted_decrease = 1e-16;
    let mut weak = 0;
    let mut total = 0;
    for (name, seg) in common::all_presets(Features::ALL) {
        for p in grid(seg.max_pressure()) {
            total += 1;
            let (_, l) = lengths(&seg, &p);
            let mut est = Estimator::new(seg, settings).unwrap();
            let e = est
                .estimate(&Measurement {
                    lengths: &l,
                    valid: None,
                    pressures: Some(&p),
                })
                .unwrap_or_else(|e| panic!("{name} {p:?}: {e}"));
            // the modelled lengths reproduce the measured ones
            for j in 0..4 {
                assert!(
                    e.residuals[j].abs() < 1e-10,
                    "{name} {p:?}: sensor {j} {}",
                    e.residuals[j]
                );
            }
            // Both skins leave a direction all but open to the sensors alone
            // (a parallel skin sees the twist only at second order; half-turn
            // helices of alternating hand see bending along e1 only weakly):
            // the estimate explains the lengths (above) and says which
            // direction it cannot pin down; the priors of the default
            // settings pin it (previous test).
            let ev = e.data_eigenvalues;
            if ev[3] < 1e-6 * ev[0] {
                weak += 1;
                let w = e.data_eigenvectors.column(3).into_owned();
                assert!(w.dot(&(e.covariance * w)) > 1e-2, "{name} {p:?}");
            }
        }
    }
    assert!(weak > total / 2, "{weak} of {total}");
}

/// A small deterministic normal generator (xorshift64* and Box-Muller).
struct Gauss(u64);
impl Gauss {
    fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        ((self.0.wrapping_mul(0x2545F4914F6CDD1D) >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }
    fn normal(&mut self) -> f64 {
        let (u, v) = (self.uniform(), self.uniform());
        (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()
    }
}

/// Sensor lengths of state `q` under pressures `p` (not an equilibrium:
/// the truth deviates from the mechanics prediction as its prior says).
fn model_lengths(seg: &Segment, q: &State, p: &[f64]) -> Vec<f64> {
    let mem = seg.initial_memory();
    let ev = softskin_core::resultant::evaluate(seg, q, p, &mem, false);
    (0..seg.n_sensors())
        .map(|j| ev.paths[seg.sensor_path(j).unwrap()].component_length)
        .collect()
}

/// Draws a truth around the mechanics prediction (from the prior), and its
/// noisy sensor lengths.
fn draw(seg: &Segment, rng: &mut Gauss, s: &Settings) -> ([f64; 4], State, Vec<f64>) {
    let pmax = seg.max_pressure();
    let p = [
        rng.uniform() * pmax,
        rng.uniform() * pmax * 0.5,
        0.0,
        rng.uniform() * pmax * 0.3,
    ];
    let (mech, _) = lengths(seg, &p);
    let sd = s.mechanics_prior.unwrap();
    let mut a = mech.to_array();
    for i in 0..4 {
        a[i] += sd[i] * rng.normal();
    }
    if !seg.features().twist {
        a[3] = 0.0;
    }
    let truth = State::from_array(a);
    let l = model_lengths(seg, &truth, &p)
        .into_iter()
        .map(|x| x + s.sensor_noise * rng.normal())
        .collect();
    (p, truth, l)
}

#[test]
fn covariance_is_honest_nees_in_its_chi_square_band() {
    // 1000 samples, 4 degrees of freedom each: sum of NEES ~ chi2(4000),
    // whose 95 % band is [3826, 4178], i.e. a mean NEES in [3.826, 4.178].
    for (name, seg) in common::all_presets(Features::ALL) {
        if name != "parallel-dragonskin10" && name != "twisting-dragonskin10" {
            continue;
        }
        let s = Settings::default();
        let mut est = Estimator::new(seg, s).unwrap();
        let mut rng = Gauss(0x5eed_0000 + name.len() as u64);
        let mut sum = 0.0;
        let n = 1000;
        for _ in 0..n {
            let (p, truth, l) = draw(&seg, &mut rng, &s);
            est.reset();
            let e = est
                .estimate(&Measurement {
                    lengths: &l,
                    valid: None,
                    pressures: Some(&p),
                })
                .expect("estimate");
            let d = e.state.to_vector() - truth.to_vector();
            let info = e
                .covariance
                .try_inverse()
                .expect("full rank with the priors");
            sum += d.dot(&(info * d));
        }
        let mean = sum / n as f64;
        assert!((3.826..=4.178).contains(&mean), "{name}: mean NEES {mean}");
    }
}

/// A stuck sensor (the paper's Fig. 12: the sensor under the inflating
/// actuator stops responding). The truth is a different segment than the
/// estimator's model (host 8 % stiffer, interface springs 15 % softer: a
/// model error of the size calibration leaves), sensed with 0.1 mm noise;
/// the estimator knows the pressures. (A truth drawn from the mechanics
/// prior's own spread, 1 1/m in curvature, is ambiguous: once bent, three
/// sensors plus the priors fit about as well whichever sensor is dropped.)
#[test]
fn a_stuck_sensor_is_flagged_and_the_estimate_holds() {
    let model = common::ds10();
    let mut body = *model.body();
    body.youngs_modulus *= 1.08;
    let mut truth_seg = model.with_body(body).unwrap();
    for k in 0..4 {
        let mut p = *model.path(k).unwrap();
        p.interface_stiffness = p.interface_stiffness.map(|x| x * 0.85);
        truth_seg = truth_seg.with_path(k, p).unwrap();
    }
    let s = Settings::default();
    let mut rng = Gauss(42);
    let rest = lengths(&truth_seg, &[0.0; 4]).1;
    for k in 0..4 {
        let (mut healthy, mut faulty) = (0.0, 0.0);
        let mut flagged = 0;
        let mut est_h = Estimator::new(model, s).unwrap();
        let mut est_f = Estimator::new(model, s).unwrap();
        let steps = 40;
        for i in 0..=steps {
            let mut p = [0.0; 4];
            p[k] = model.max_pressure() * i as f64 / steps as f64;
            let (truth, clean) = lengths(&truth_seg, &p);
            let l: Vec<f64> = clean
                .iter()
                .map(|x| x + s.sensor_noise * rng.normal())
                .collect();
            let mut stuck = l.clone();
            stuck[k] = rest[k];
            let mh = Measurement {
                lengths: &l,
                valid: None,
                pressures: Some(&p),
            };
            let mf = Measurement {
                lengths: &stuck,
                valid: None,
                pressures: Some(&p),
            };
            let eh = est_h
                .estimate(&mh)
                .unwrap_or_else(|e| panic!("healthy {k} {i}: {e}"));
            let ef = est_f
                .estimate(&mf)
                .unwrap_or_else(|e| panic!("faulty {k} {i}: {e}"));
            healthy += (eh.state.to_vector() - truth.to_vector()).norm_squared();
            faulty += (ef.state.to_vector() - truth.to_vector()).norm_squared();
            if (l[k] - rest[k]).abs() > 20.0 * s.sensor_noise {
                assert!(
                    ef.is_flagged(k),
                    "sensor {k} at {p:?}: weight {}",
                    ef.weights[k]
                );
                flagged += 1;
                for j in (0..4).filter(|&j| j != k) {
                    assert!(!ef.is_flagged(j), "healthy sensor {j} flagged at {p:?}");
                }
            }
            assert_eq!(eh.flagged, 0, "no flag on a healthy skin ({k}, {p:?})");
        }
        assert!(
            flagged > steps / 3,
            "sensor {k}: flagged only {flagged} times"
        );
        let ratio = (faulty / healthy).sqrt();
        assert!(ratio <= 2.0, "sensor {k}: faulty/healthy RMS error {ratio}");
    }
}

#[test]
fn missing_sensors_still_give_an_estimate_that_says_what_is_open() {
    let seg = common::twisting(216e3, [193.0, 111.0, 215.0, 82.0], Features::ALL);
    let p = [120e3, 0.0, 40e3, 0.0];
    let (truth, l) = lengths(&seg, &p);
    // priors on: two sensors missing, the estimate comes back near the truth
    let mut est = Estimator::new(seg, Settings::default()).unwrap();
    let valid = [true, false, true, false];
    let e = est
        .estimate(&Measurement {
            lengths: &l,
            valid: Some(&valid),
            pressures: Some(&p),
        })
        .unwrap();
    assert!(err(&e.state, &truth) < 1e-8);
    assert!(e.data_rank <= 2 && e.residuals[1].is_nan() && e.weights[1] == 0.0);
    assert!(e.unconstrained_directions().count() >= 2);
    // sensors alone: the state still comes back, the open directions are
    // named and carry a large variance
    let alone = Settings {
        mechanics_prior: None,
        process_noise: None,
        ..Settings::default()
    };
    let mut est = Estimator::new(seg, alone).unwrap();
    let e = est
        .estimate(&Measurement {
            lengths: &l,
            valid: Some(&valid),
            pressures: Some(&p),
        })
        .unwrap();
    assert!(e.data_rank <= 2);
    for d in e.unconstrained_directions() {
        assert!(d.dot(&(e.covariance * d)) > 1e6);
    }
    for j in [0, 2] {
        assert!(e.residuals[j].abs() < 1e-9);
    }
}

#[test]
fn tracking_over_ticks_with_the_walk_prior_and_memory() {
    let seg = common::ds10();
    let mut est = Estimator::new(seg, Settings::default()).unwrap();
    let m0 = *est.memory();
    let mut last = None;
    for i in 0..=20 {
        let p = [seg.max_pressure() * i as f64 / 20.0, 0.0, 0.0, 0.0];
        let (truth, l) = lengths(&seg, &p);
        // pressures unknown after the first tick: the walk prior carries it
        let pressures = if i == 0 { Some(&p[..]) } else { None };
        let e = est
            .estimate(&Measurement {
                lengths: &l,
                valid: None,
                pressures,
            })
            .unwrap();
        if i > 0 {
            assert!(e.predicted.is_none());
        }
        // (without the pressures the interface share of the actuator is a
        // guess: the estimate is close, not exact)
        assert!(
            err(&e.state, &truth) < 0.5,
            "{i}: {:?} vs {truth:?}",
            e.state
        );
        last = Some(e);
    }
    let e = last.unwrap();
    // the opposite sensor (path 3) was stretched past its memory: it moved
    assert!(e.memory.eps_max[2] >= m0.eps_max[2]);
    assert!(e.report.converged());
}

#[test]
fn bad_measurements_are_typed_errors() {
    let seg = common::ds10();
    let mut est = Estimator::new(seg, Settings::default()).unwrap();
    let l = [0.1; 4];
    assert!(matches!(
        est.estimate(&Measurement {
            lengths: &l[..3],
            valid: None,
            pressures: None
        }),
        Err(EstimateError::SensorCount {
            expected: 4,
            got: 3
        })
    ));
    let bad = [0.1, f64::NAN, 0.1, 0.1];
    assert!(matches!(
        est.estimate(&Measurement {
            lengths: &bad,
            valid: None,
            pressures: None
        }),
        Err(EstimateError::BadLength { index: 1, .. })
    ));
    // a NaN that is marked missing is fine
    let valid = [true, false, true, true];
    assert!(est
        .estimate(&Measurement {
            lengths: &bad,
            valid: Some(&valid),
            pressures: None
        })
        .is_ok());
    let neg = [0.1, 0.1, -0.1, 0.1];
    assert!(matches!(
        est.estimate(&Measurement {
            lengths: &neg,
            valid: None,
            pressures: None
        }),
        Err(EstimateError::BadLength { index: 2, .. })
    ));
    assert!(matches!(
        est.estimate(&Measurement {
            lengths: &l,
            valid: None,
            pressures: Some(&[0.0; 3])
        }),
        Err(EstimateError::Pressures(_))
    ));
    assert!(matches!(
        est.estimate(&Measurement {
            lengths: &l,
            valid: Some(&[true; 5]),
            pressures: None
        }),
        Err(EstimateError::SensorCount { .. })
    ));
    let s = Settings {
        sensor_noise: 0.0,
        ..Settings::default()
    };
    assert!(matches!(
        Estimator::new(seg, s),
        Err(EstimateError::Settings(_))
    ));
}

/// A warm tick starts from the linearised MAP of the last tick: small
/// pressure changes (a fast loop's, ~0.6 % of P_max per tick) with fresh
/// noise cost two evaluations on average, on every preset.
#[test]
fn warm_ticks_start_from_the_linearised_estimate() {
    for (name, seg) in common::all_presets(Features::ALL) {
        let pm = seg.max_pressure();
        let mut est = Estimator::new(seg, Settings::default()).unwrap();
        let (mut counts, ticks) = (Vec::new(), 200);
        for i in 0..ticks {
            let t = i as f64 / ticks as f64;
            let p = [
                (0.3 + 0.2 * (6.0 * t).sin()) * pm,
                (0.3 + 0.2 * (6.0 * t).cos()) * pm,
                0.1 * pm,
                0.0,
            ];
            let (truth, mut l) = lengths(&seg, &p);
            // +-0.1 mm of deterministic "noise"
            for (j, x) in l.iter_mut().enumerate() {
                *x += 1e-4 * ((i * 7 + j * 3) as f64).sin();
            }
            let m = Measurement {
                lengths: &l,
                valid: None,
                pressures: Some(&p),
            };
            let e = est.estimate(&m).unwrap();
            assert!(e.report.converged());
            assert!(
                err(&e.state, &truth) < 2.0,
                "{name}: {:?} vs {truth:?}",
                e.state
            );
            if i > 0 {
                counts.push(e.report.evaluations);
            }
        }
        counts.sort();
        let mean = counts.iter().sum::<u32>() as f64 / counts.len() as f64;
        let median = counts[counts.len() / 2];
        let worst = counts[counts.len() - 1];
        // (3.0-3.5 from the mechanics prediction; a tick whose optimum sits
        // on an actuator's slack/taut kink took ~50 before the solver's kink
        // steps)
        println!("{name}: {mean:.2} evaluations per warm tick, median {median}, at most {worst}");
        assert!(worst <= 8, "{name}: {worst} evaluations");
        assert!(
            mean <= 2.5 && median <= 2,
            "{name}: {mean} (median {median})"
        );
    }
}

/// Issue 13: a series of identical samples (a robot at rest) gave an
/// estimate on every other tick only. A tick without pressures on a cold
/// start has no prior, and a parallel skin's sensors do not see the twist:
/// its covariance is unbounded along that direction, so the next tick's
/// random-walk prior pins it by ~1e-12. The warm start, one Gauss-Newton
/// step of the linearised sensor model, then divided a gradient that is
/// rounding along that direction by a curvature that is rounding too
/// (identical samples: 0/0), jumped thousands of state units away, and the
/// solve ran out of iterations; the batch restarted cold, and so on.
#[test]
fn identical_consecutive_samples_give_equal_finite_estimates() {
    // a measurement noise pattern of about 1 sigma, the same every tick
    const NOISE: [f64; 8] = [0.3, -0.7, 0.5, 1.1, -0.2, 0.9, 0.1, -0.4];
    let mut warm_ticks = 0;
    let mut unknown_pressure_cases = 0;
    for (name, seg) in common::all_presets(Features::ALL) {
        for p in grid(seg.max_pressure()) {
            let (_, mut l) = lengths(&seg, &p);
            for (v, e) in l.iter_mut().zip(NOISE) {
                *v += 1e-4 * e;
            }
            let at_rest = p.iter().all(|&x| x == 0.0);
            for known in [true, false] {
                let mut est = Estimator::new(seg, Settings::default()).unwrap();
                let tick = |est: &mut Estimator| {
                    est.estimate(&Measurement {
                        lengths: &l,
                        valid: None,
                        pressures: known.then_some(&p[..]),
                    })
                };
                // Without the pressures a pressurised skin may not be fitted
                // at all (the model takes them as zero): the cold tick says
                // so, and then every tick does. At rest it must be fitted.
                let first = match tick(&mut est) {
                    Ok(e) => e,
                    Err(e) if !known && !at_rest => {
                        assert!(matches!(e, EstimateError::NotConverged { .. }));
                        continue;
                    }
                    Err(e) => panic!("{name} {p:?} pressures known {known}: tick 0: {e}"),
                };
                if !known {
                    unknown_pressure_cases += 1;
                }
                for i in 1..12 {
                    let e = tick(&mut est).unwrap_or_else(|e| {
                        panic!("{name} {p:?} pressures known {known}: tick {i}: {e}")
                    });
                    warm_ticks += 1;
                    assert!(e.state.is_finite(), "{name} {p:?}: tick {i}");
                    // the same data and a prior centred on the last estimate:
                    // the same MAP, to the solver's stop (1e-5 of a sigma or so)
                    let (a, b) = (e.state.to_vector(), first.state.to_vector());
                    for k in 0..4 {
                        let sd = e.covariance[(k, k)].sqrt();
                        assert!(
                            (a[k] - b[k]).abs() <= 1e-2 * sd + 1e-9,
                            "{name} {p:?} pressures known {known}: tick {i} state[{k}] \
                             {} vs {} (sd {sd})",
                            a[k],
                            b[k]
                        );
                    }
                }
            }
        }
    }
    // the test is not vacuous: at rest, and some pressurised cases, without
    // the pressures (the case of the issue), on every preset
    assert!(unknown_pressure_cases >= 2 * common::all_presets(Features::ALL).len());
    assert!(warm_ticks >= 11 * 200, "{warm_ticks}");
}

/// Issue 14's "no lag": noise-free sensors of a robot the model describes
/// exactly, pressures known; after each pressure jump the estimate is the
/// truth on that very tick (the random walk is on the model's error, so its
/// mean moves with the prediction instead of holding the last state back).
#[test]
fn no_lag_after_a_pressure_jump() {
    for (name, seg) in common::all_presets(Features::ALL) {
        let pmax = seg.max_pressure();
        let na = seg.n_actuators();
        let mut est = Estimator::new(seg, Settings::default()).unwrap();
        let mut mem = seg.initial_memory();
        let steps: [[f64; 4]; 5] = [
            [0.0; 4],
            [0.2 * pmax, 0.0, 0.0, 0.0],
            [0.9 * pmax, 0.0, 0.0, 0.0],
            [0.9 * pmax, 0.6 * pmax, 0.0, 0.0],
            [0.1 * pmax; 4],
        ];
        for (k, p) in steps.iter().enumerate() {
            let p = &p[..na];
            let eq = solve(&seg, p, &mem, None, &MechSettings::default()).expect("mechanics");
            let mut l = vec![0.0; seg.n_sensors()];
            eq.sensor_lengths(&seg, &mut l);
            mem = eq.commit(&seg, &mem);
            let e = est
                .estimate(&Measurement {
                    lengths: &l,
                    valid: None,
                    pressures: Some(p),
                })
                .unwrap_or_else(|e| panic!("{name} tick {k}: {e}"));
            let scale = eq.state.to_vector().amax().max(1.0);
            assert!(
                err(&e.state, &eq.state) <= 1e-6 * scale,
                "{name} tick {k} ({p:?}): {:?} vs the truth {:?}",
                e.state,
                eq.state
            );
        }
    }
}

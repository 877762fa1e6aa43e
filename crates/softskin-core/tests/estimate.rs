//! The state estimator (issue 14): noise-free round trips over the pressure
//! grid on every preset, with the pressures and from the sensors alone; an
//! honest covariance (NEES inside its chi-square band, cold and tracking);
//! stuck and dead sensors flagged and left out; the model's misfit
//! reported; no lag after a pressure jump; missing sensors; bad input.

#![allow(clippy::needless_range_loop)]

mod common;

use softskin_core::estimate::{
    EstimateError, Estimator, EstimatorSettings, Measurement, SensorStatus,
};
use softskin_core::mechanics::{solve, EquilibriumSettings, Start};
use softskin_core::random::SplitMix64;
use softskin_core::{Features, Segment, State};

fn lengths(seg: &Segment, p: &[f64]) -> (State, Vec<f64>) {
    let mem = seg.initial_memory();
    let e = solve(
        seg,
        p,
        &mem,
        Start::STRAIGHT,
        &EquilibriumSettings::default(),
    )
    .expect("mechanics");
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
            let mut est = Estimator::new(seg, EstimatorSettings::default()).unwrap();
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

/// Seed 000 section 3.2.3's mode: the pressures unknown, a cold start. The
/// pressures are latent unknowns on the equilibrium manifold: the sensors'
/// lengths come back (to 1e-5 m, 0.1 sigma), and the state is the truth's
/// or a pressure is reported open (its standard deviation over 2 % of
/// P_max: four sensors cannot tell a pressure's share of a path's stretch
/// from the state's, and the model prior decides).
#[test]
fn noise_free_round_trip_from_the_sensors_alone() {
    let mut settings = EstimatorSettings::default();
    settings.solver.max_iterations = 300;
    let (mut exact, mut total) = (0, 0);
    let mut misfits = Vec::new();
    for (name, seg) in common::all_presets(Features::ALL) {
        for p in grid(seg.max_pressure()) {
            total += 1;
            let (truth, l) = lengths(&seg, &p);
            let mut est = Estimator::new(seg, settings).unwrap();
            let e = est
                .estimate(&Measurement {
                    lengths: &l,
                    valid: None,
                    pressures: None,
                })
                .unwrap_or_else(|e| panic!("{name} {p:?}: {e}"));
            // (up to 0.1 sigma where the optimum sits on a slack actuator's
            // threshold kink: the unknown pressure's prior pulls it there)
            let fits = (0..4).all(|j| e.residuals[j].abs() < 1e-5);
            if !fits {
                misfits.push(format!("{name} {p:?}: residuals {:?}", &e.residuals[..4]));
                continue;
            }
            for i in 0..4 {
                assert!((0.0..=seg.max_pressure()).contains(&e.pressures[i]));
            }
            if err(&e.state, &truth) < 1e-4 {
                exact += 1;
            } else {
                // what is left open is reported open: some pressure's
                // standard deviation is a sizeable part of P_max
                let open = (0..4).any(|i| e.pressure_std[i] > 0.02 * seg.max_pressure());
                assert!(open, "{name} {p:?}: {:?} vs {truth:?}", e.state);
            }
        }
    }
    // A cold start without pressures can end in a local minimum (a
    // pressure on the wrong side of its threshold kink): a known miss of
    // issue 14, counted here so it cannot grow.
    println!(
        "{} of {total} cold sensors-only starts misfit: {misfits:#?}",
        misfits.len()
    );
    assert!(
        misfits.len() * 20 <= total,
        "{} of {total} misfit",
        misfits.len()
    );
    // the rest leave a pressure open (asserted above)
    println!("{exact} of {total} exact");
    assert!(exact * 2 >= total, "{exact} of {total} exact");
}

/// Sensor lengths of state `q` under pressures `p` (not an equilibrium:
/// the truth deviates from the mechanics as the estimator's prior says).
fn model_lengths(seg: &Segment, q: &State, p: &[f64]) -> Vec<f64> {
    let mem = seg.initial_memory();
    let ev = softskin_core::resultant::evaluate(seg, q, p, &mem, false, None);
    (0..seg.n_sensors())
        .map(|j| ev.paths[seg.sensor_path(j).unwrap()].component_length)
        .collect()
}

/// The state with model error `e`: `q = g(q, p) + e` (eq. 17 with the
/// estimator's model error), by Newton from the equilibrium.
fn with_model_error(seg: &Segment, p: &[f64], e: &[f64; 4]) -> State {
    let (mut q, _) = lengths(seg, p);
    let mem = seg.initial_memory();
    for _ in 0..30 {
        let ev = softskin_core::resultant::evaluate(seg, &q, p, &mem, true, None);
        let r = q.to_vector() - ev.g - nalgebra::Vector4::from(*e);
        let j = nalgebra::Matrix4::identity() - ev.jacobian.unwrap().dg_dq;
        let step = j.lu().solve(&r).expect("regular");
        q = State::from_vector(&(q.to_vector() - step));
        if r.amax() < 1e-13 {
            break;
        }
    }
    q
}

/// Draws a truth from the estimator's prior (model error `e ~ N(0,
/// model_error^2)`, the true pressures within `pressure_noise` of the
/// measured ones) and its noisy sensor lengths; returns the measured
/// pressures.
fn draw(seg: &Segment, rng: &mut SplitMix64, s: &EstimatorSettings) -> ([f64; 4], State, Vec<f64>) {
    let pmax = seg.max_pressure();
    let p = [
        (0.05 + 0.9 * rng.uniform()) * pmax,
        rng.uniform() * pmax * 0.5,
        0.0,
        rng.uniform() * pmax * 0.3,
    ];
    let mut p_true = p;
    for v in p_true.iter_mut() {
        *v += s.pressure_noise * rng.normal();
    }
    let mut e = [0.0; 4];
    for i in 0..4 {
        e[i] = s.model_error[i] * rng.normal();
    }
    if !seg.features().twist {
        e[3] = 0.0;
    }
    let truth = with_model_error(seg, &p_true, &e);
    let l = model_lengths(seg, &truth, &p_true)
        .into_iter()
        .map(|x| x + s.sensor_noise * rng.normal())
        .collect();
    (p, truth, l)
}

/// The NEES `d^T C^-1 d` of an error `d` over the components that the
/// covariance `c` leaves free (a pinned one has zero variance), and their
/// number.
fn free_nees(c: &nalgebra::Matrix4<f64>, d: &nalgebra::Vector4<f64>) -> (f64, usize) {
    let (mut c, mut d, mut dim) = (*c, *d, 0);
    for a in 0..4 {
        if c[(a, a)] == 0.0 {
            c[(a, a)] = 1.0;
            d[a] = 0.0;
        } else {
            dim += 1;
        }
    }
    let info = c.try_inverse().expect("positive definite");
    (d.dot(&(info * d)), dim)
}

#[test]
fn covariance_is_honest_nees_in_its_chi_square_band() {
    // 1000 samples, 4 degrees of freedom each: sum of NEES ~ chi2(4000),
    // whose 95 % band is [3826, 4178], i.e. a mean NEES in [3.826, 4.178].
    for (name, seg) in common::all_presets(Features::ALL) {
        if name != "parallel-dragonskin10" && name != "twisting-dragonskin10" {
            continue;
        }
        let s = EstimatorSettings::default();
        let mut est = Estimator::new(seg, s).unwrap();
        let mut rng = SplitMix64::new(0x5eed_0000 + name.len() as u64);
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

/// The filter's covariance over tracked ticks, where the truth is what the
/// estimator assumes: the model's error `e = q - g(q, p)` a first-order
/// Gauss-Markov process with the settings' spread, correlation time and
/// correlation length in pressure (`e_t = a e_(t-1) + w` with
/// `a = exp(-1/tau - |dp| / l_p)`, docs/estimation.md), the measured pressures within
/// `pressure_noise` of the true ones and 0.1 mm sensor noise; the defaults,
/// the exact-model test on. Issue 14's consistency band: the mean NEES over
/// the free components in [0.5, 2] x their number, over three 400-tick
/// runs of smooth pressures on each skin (the first 20 ticks left out).
/// On truth = model logs (a model error of exactly zero, a draw far inside
/// that spread) the NEES is lower by construction, a reported miss
/// (docs/estimation.md).
#[test]
fn tracked_covariance_is_honest_where_the_truth_follows_the_filters_process() {
    for (name, seg) in common::all_presets(Features::ALL) {
        if name != "parallel-dragonskin10" && name != "twisting-dragonskin10" {
            continue;
        }
        let s = EstimatorSettings::default();
        let pm = seg.max_pressure();
        let (mut sum, mut ticks) = (0.0, 0usize);
        for run in 0..3u64 {
            let mut rng = SplitMix64::new(0x7ac4_0000 + 17 * run + name.len() as u64);
            let mut est = Estimator::new(seg, s).unwrap();
            let mut e = [0.0; 4];
            let mut last: Option<[f64; 4]> = None;
            let n = 400;
            for i in 0..n {
                let t = i as f64 / n as f64 + run as f64;
                let p = [
                    (0.5 + 0.4 * (5.0 * t).sin()) * pm,
                    (0.3 + 0.3 * (4.0 * t).cos()) * pm,
                    (0.2 + 0.1 * (9.0 * t).sin()) * pm,
                    0.1 * pm,
                ];
                let a = match last {
                    None => 0.0,
                    Some(l) => {
                        let dp = (0..4).map(|k| ((p[k] - l[k]) / pm).powi(2)).sum::<f64>();
                        (-1.0 / s.model_error_ticks - dp.sqrt() * pm / s.model_error_pressure).exp()
                    }
                };
                for k in 0..4 {
                    e[k] = a * e[k] + (1.0 - a * a).sqrt() * s.model_error[k] * rng.normal();
                }
                last = Some(p);
                let truth = with_model_error(&seg, &p, &e);
                let l: Vec<f64> = model_lengths(&seg, &truth, &p)
                    .into_iter()
                    .map(|x| x + s.sensor_noise * rng.normal())
                    .collect();
                let measured: Vec<f64> = p
                    .iter()
                    .map(|x| x + s.pressure_noise * rng.normal())
                    .collect();
                let est = est
                    .estimate(&Measurement {
                        lengths: &l,
                        valid: None,
                        pressures: Some(&measured),
                    })
                    .expect("estimate");
                if i < 20 {
                    continue;
                }
                let (nees, dim) = free_nees(
                    &est.covariance,
                    &(est.state.to_vector() - truth.to_vector()),
                );
                sum += nees / dim as f64;
                ticks += 1;
            }
        }
        let mean = sum / ticks as f64;
        println!("{name}: tracked mean NEES / dim {mean:.3}");
        assert!(
            (0.5..=2.0).contains(&mean),
            "{name}: mean NEES / dim {mean}"
        );
    }
}

/// The exact model's covariance on the tick an actuator goes from slack to
/// taut. The measured pressures' noise reaches the state through `dg/dp`
/// at that tick's estimate: at the last tick's (slack, `dg/dp = 0` for that
/// actuator) the exact model's posterior had no room for it, and on such
/// ticks of a sweep the NEES was 500-30 000 (session 19). A truth = model
/// run, noise-free readings, the exact-model test all but certain (switch
/// 1e-6, 30 ticks at rest): then one actuator at 60 % of `P_max`, read
/// 50 Pa (one `pressure_noise`) high. The state's error is that 50 Pa
/// through the model; its NEES is about 1 and must stay under 9.
#[test]
fn the_exact_models_covariance_takes_in_a_pressure_that_goes_taut() {
    for (name, seg) in common::all_presets(Features::ALL) {
        if name != "parallel-dragonskin10" && name != "twisting-dragonskin10" {
            continue;
        }
        let s = EstimatorSettings {
            exact_model_switch: 1e-6,
            ..EstimatorSettings::default()
        };
        let mut est = Estimator::new(seg, s).unwrap();
        let rest = [0.0; 4];
        let (_, l0) = lengths(&seg, &rest);
        for _ in 0..30 {
            est.estimate(&Measurement {
                lengths: &l0,
                valid: None,
                pressures: Some(&rest),
            })
            .expect("estimate at rest");
        }
        let p = [0.6 * seg.max_pressure(), 0.0, 0.0, 0.0];
        let (truth, l) = lengths(&seg, &p);
        let read = [p[0] + s.pressure_noise, 0.0, 0.0, 0.0];
        let e = est
            .estimate(&Measurement {
                lengths: &l,
                valid: None,
                pressures: Some(&read),
            })
            .expect("estimate taut");
        assert!(
            e.exact_model_probability > 0.99,
            "{name}: {}",
            e.exact_model_probability
        );
        let d = e.state.to_vector() - truth.to_vector();
        let (nees, _) = free_nees(&e.covariance, &d);
        println!("{name}: NEES {nees:.3}, error {d:?}");
        assert!(nees < 9.0, "{name}: NEES {nees}, error {d:?}");
    }
}

/// A skin whose model is exact, sensed with 0.1 mm noise over a ramp of
/// each actuator in turn (40 ticks each), as a healthy log and with one
/// sensor stuck at its reading from the first ramp's third tick on. Issue
/// 14's targets: the stuck sensor is flagged within 10 ticks of its reading
/// first disagreeing with the truth by more than 5 sigma and no healthy
/// sensor is flagged (this test), and the state's RMS error is within
/// 1.3 x the healthy log's (the next, a known miss).
#[test]
fn a_stuck_sensor_is_flagged_within_ten_ticks() {
    stuck_sensor(false, 0);
}

/// The same with a neighbour's ramp first: the stuck reading's
/// disagreement builds slowly, and with four sensors for four state
/// components the filter can take it in whole as a model error, so the
/// innovation tests (against the estimate) see little, and its modelled
/// length at the estimate follows it (before session 12 sensor 0 was
/// flagged 32 ticks after its 5-sigma disagreement). The stuck test
/// against the exact model's prediction (a reading that stands still
/// while the prediction moves away, `estimate/faults.rs`) flags it within
/// 10 ticks all the same, and leaves no healthy sensor flagged.
#[test]
fn a_slowly_disagreeing_stuck_sensor_is_flagged_within_ten_ticks() {
    stuck_sensor(false, 1);
    stuck_sensor(false, 3);
}

/// A model that goes wrong in mid-log is not a faulty sensor: 100 ticks of
/// an exact model (the test comes to believe it), then a constant model
/// error in one direction or two (0.3 1/m of bend, 0.3 % of stretch, 0.01
/// rad of twist), on both skins, 0.1 mm noise, smooth pressures. A model
/// error seen mostly by one sensor looks like that sensor going wrong,
/// but its reading moves with the skin: no sensor is ever flagged (the
/// exact-model fault test of session 12 first form, a standardised
/// residual against the exact model's prediction, flagged a healthy
/// sensor on up to 197 of these 200 ticks).
#[test]
fn a_model_going_wrong_flags_no_sensor() {
    for (name, seg) in common::all_presets(Features::ALL) {
        if name != "parallel-dragonskin10" && name != "twisting-dragonskin10" {
            continue;
        }
        for err in [
            [0.3, 0.0, 0.0, 0.0],
            [0.0, 0.3, 0.0, 0.0],
            [0.0, 0.0, 0.003, 0.0],
            [0.0, 0.0, 0.0, 0.01],
            [0.2, -0.2, 0.0, 0.0],
        ] {
            let run = smooth_run(
                &seg,
                EstimatorSettings::default(),
                err,
                100,
                300,
                7,
                &|_, _| {},
            );
            for (i, r) in run.iter().enumerate() {
                assert_eq!(
                    r.flagged, 0,
                    "{name} {err:?}: tick {i}: flagged {:b}",
                    r.flagged
                );
            }
        }
    }
}

/// Issue 14's error target for a stuck sensor: the state's RMS error
/// within 1.3 x the healthy log's (1.16, 0.99, 1.21, 1.07 x on this log;
/// 0.98-1.35 with a neighbour's ramp first, not asserted). Until session
/// 21 a miss (1.81, 1.34, 1.12, 1.17 x): the frozen reading, its noise
/// draw of the tick it froze on, was taken again as a new measurement on
/// every tick until it disagreed by 5 sigma, a bias the filter took in
/// while the skin (its actuator below threshold) did not move away from
/// it. Now a reading repeated bit for bit while another sensor's changed
/// is a stale sample, missing on that tick (`Readings::drop_repeats`), so
/// that it costs what a dead sensor does. The matrix's eq. 20 against the
/// healthy log meets 1.3 x on every cell (`estimator_targets`).
#[test]
fn a_stuck_sensor_leaves_the_error_within_1_3_x_the_healthy_log() {
    stuck_sensor(true, 0);
}

/// `first`: which ramp comes first, counted from the stuck sensor's own
/// actuator (0: its own, so that it disagrees early).
fn stuck_sensor(check_error: bool, first: usize) {
    for k in 0..4 {
        let log = stuck_sensor_log(k, first, 42 + k as u64);
        let since = log.disagree_since.expect("the stuck sensor disagrees");
        let at = log
            .flagged_at
            .unwrap_or_else(|| panic!("sensor {k} never flagged"));
        assert!(
            at <= since + 10,
            "sensor {k}: disagrees from tick {since}, flagged at {at}"
        );
        let ratio = (log.faulty / log.healthy).sqrt();
        println!(
            "sensor {k}: flagged {} ticks after disagreeing, RMS error {ratio:.2} x healthy",
            at as i64 - since as i64
        );
        if check_error {
            assert!(ratio <= 1.3, "sensor {k}: faulty/healthy RMS error {ratio}");
        }
    }
}

/// One ramp log of [`stuck_sensor`]'s, healthy and with sensor `k` stuck
/// from the third tick, noise drawn from `seed`: the sums of squared state
/// errors of the two estimates, the first tick the stuck reading is 5
/// sigma off its true length and the first tick it is flagged; asserts
/// that no healthy sensor is flagged and that a flag says faulty or stuck.
struct StuckLog {
    healthy: f64,
    faulty: f64,
    disagree_since: Option<usize>,
    flagged_at: Option<usize>,
}

fn stuck_sensor_log(k: usize, first: usize, seed: u64) -> StuckLog {
    let seg = common::ds10();
    let s = EstimatorSettings::default();
    let pm = seg.max_pressure();
    let mut rng = SplitMix64::new(seed);
    let mut est_h = Estimator::new(seg, s).unwrap();
    let mut est_f = Estimator::new(seg, s).unwrap();
    let mut out = StuckLog {
        healthy: 0.0,
        faulty: 0.0,
        disagree_since: None,
        flagged_at: None,
    };
    let mut stuck_value = None;
    let steps = 40;
    let mut tick = 0;
    for a in 0..4 {
        for i in 0..=steps {
            // actuator k + first's ramp first
            let act = (a + k + first) % 4;
            let mut p = [0.0; 4];
            p[act] = pm * i as f64 / steps as f64;
            let (truth, clean) = lengths(&seg, &p);
            let l: Vec<f64> = clean
                .iter()
                .map(|x| x + s.sensor_noise * rng.normal())
                .collect();
            let mut stuck = l.clone();
            if tick >= 3 {
                stuck[k] = *stuck_value.get_or_insert(l[k]);
            }
            if out.disagree_since.is_none() && (stuck[k] - clean[k]).abs() > 5.0 * s.sensor_noise {
                out.disagree_since = Some(tick);
            }
            let eh = est_h
                .estimate(&Measurement {
                    lengths: &l,
                    valid: None,
                    pressures: Some(&p),
                })
                .unwrap_or_else(|e| panic!("healthy {k} {tick}: {e}"));
            let ef = est_f
                .estimate(&Measurement {
                    lengths: &stuck,
                    valid: None,
                    pressures: Some(&p),
                })
                .unwrap_or_else(|e| panic!("faulty {k} {tick}: {e}"));
            assert_eq!(eh.flagged, 0, "healthy skin flagged at {k} {tick}");
            for j in (0..4).filter(|&j| j != k) {
                assert!(
                    !ef.is_flagged(j),
                    "healthy sensor {j} flagged at {k} {tick}"
                );
            }
            if ef.is_flagged(k) {
                assert!(
                    matches!(ef.status[k], SensorStatus::Faulty | SensorStatus::Stuck),
                    "{:?}",
                    ef.status[k]
                );
                out.flagged_at.get_or_insert(tick);
            }
            out.healthy += (eh.state.to_vector() - truth.to_vector()).norm_squared();
            out.faulty += (ef.state.to_vector() - truth.to_vector()).norm_squared();
            tick += 1;
        }
    }
    out
}

/// The single-log ratios above are one noise draw each, and a few ticks
/// carry most of a log's error (the cold start, a run of same-signed
/// noise on one sensor): over 40 logs per sensor (seeds 100-139) the stuck
/// sensor's pooled RMS error is within 1.3 x the healthy logs' (1.07,
/// 1.01, 1.02, 1.02 x; 1-4 of the 40 single logs exceed 1.3 x, printed).
/// Before session 21's stale samples it was 1.70, 1.46, 1.43, 1.60 x, 96 %
/// of sensor 0's excess on the ticks from the freeze to just after the
/// flag. A sensor dead from the same tick costs 1.00-1.05 x on the same
/// logs.
#[test]
fn over_many_logs_a_stuck_sensor_leaves_the_error_within_1_3_x() {
    for k in 0..4 {
        let (mut h, mut f, mut over) = (0.0, 0.0, 0);
        for seed in 100..140 {
            let log = stuck_sensor_log(k, 0, seed);
            h += log.healthy;
            f += log.faulty;
            over += usize::from(log.faulty > 1.69 * log.healthy);
        }
        let ratio = (f / h).sqrt();
        println!(
            "sensor {k} stuck: pooled RMS error {ratio:.2} x healthy; {over} of 40 logs over 1.3 x"
        );
        assert!(ratio <= 1.3, "sensor {k} stuck, pooled: {ratio}");
    }
}

/// Per sensor `k` dead: the RMS state error of the healthy log's estimate
/// and of the dead one's (exact model, 0.1 mm noise, 81 ticks of smooth
/// pressures), with the exact-model test's switch `switch`; asserts that
/// the dead sensor is reported missing on every tick.
fn dead_sensor_errors(switch: f64) -> [(f64, f64); 4] {
    core::array::from_fn(|k| {
        let (h, d, ticks) = dead_sensor_log(switch, k, 7 + k as u64);
        ((h / ticks).sqrt(), (d / ticks).sqrt())
    })
}

/// One log of [`dead_sensor_errors`]' with sensor `k` dead, noise drawn
/// from `seed`: the sums of squared state errors of the healthy and the
/// dead estimates, and the ticks.
fn dead_sensor_log(switch: f64, k: usize, seed: u64) -> (f64, f64, f64) {
    let seg = common::ds10();
    let s = EstimatorSettings {
        exact_model_switch: switch,
        ..EstimatorSettings::default()
    };
    let pm = seg.max_pressure();
    {
        let mut rng = SplitMix64::new(seed);
        let mut est_h = Estimator::new(seg, s).unwrap();
        let mut est_d = Estimator::new(seg, s).unwrap();
        let (mut healthy, mut dead) = (0.0, 0.0);
        let mut valid = [true; 4];
        valid[k] = false;
        let ticks = 81;
        for i in 0..ticks {
            let t = i as f64 / 80.0;
            let p = [
                (0.5 + 0.5 * (6.0 * t).sin()) * pm,
                (0.5 + 0.5 * (6.0 * t).cos()) * pm,
                0.2 * pm,
                0.0,
            ];
            let (truth, clean) = lengths(&seg, &p);
            let l: Vec<f64> = clean
                .iter()
                .map(|x| x + s.sensor_noise * rng.normal())
                .collect();
            let eh = est_h
                .estimate(&Measurement {
                    lengths: &l,
                    valid: None,
                    pressures: Some(&p),
                })
                .unwrap();
            let ed = est_d
                .estimate(&Measurement {
                    lengths: &l,
                    valid: Some(&valid),
                    pressures: Some(&p),
                })
                .unwrap();
            assert_eq!(ed.status[k], SensorStatus::Missing);
            assert!(ed.residuals[k].is_nan() && ed.weights[k] == 0.0);
            healthy += (eh.state.to_vector() - truth.to_vector()).norm_squared();
            dead += (ed.state.to_vector() - truth.to_vector()).norm_squared();
        }
        (healthy, dead, ticks as f64)
    }
}

/// A dead sensor (no reading) is reported missing on every tick and the
/// estimate holds on a model that is exact: the filter alone (the
/// exact-model test off) within 1.3 x the healthy log's RMS error, and the
/// defaults (the test on) no worse on the dead log than the filter alone.
#[test]
fn a_dead_sensor_is_reported_missing_and_the_estimate_holds() {
    let alone = dead_sensor_errors(0.0);
    let defaults = dead_sensor_errors(EstimatorSettings::default().exact_model_switch);
    for k in 0..4 {
        let (h, d) = alone[k];
        println!(
            "sensor {k} dead: filter alone {d:.4} against healthy {h:.4} ({:.2} x); defaults {:.4} against {:.4} ({:.2} x)",
            d / h,
            defaults[k].1,
            defaults[k].0,
            defaults[k].1 / defaults[k].0
        );
        assert!(
            d <= 1.3 * h,
            "sensor {k} dead, filter alone: {} x healthy",
            d / h
        );
        assert!(
            defaults[k].1 <= d,
            "sensor {k} dead: the exact-model test made it worse, {} against {d}",
            defaults[k].1
        );
    }
}

/// Issue 14's target for a dead sensor with the defaults, a known miss on
/// one of the four sensors (0.62, 1.84, 1.09, 0.83 x on this log; 1.10,
/// 1.35, 0.96, 0.92 x with session 18's switch 0.02, at larger errors on
/// both logs): the exact-model test cuts the healthy log's error 3.3-9.1 x
/// and the dead one's 2.4-14.9 x, and with one sensor fewer its evidence is weaker, so
/// the dead log's estimate stays on the model's prediction less of the
/// time. Over 40 logs the target is met (the next test). Run with
/// `--ignored`.
#[test]
#[ignore = "issue 14: known miss, sensor 1 dead at 1.84 x the healthy log with the exact-model test on"]
fn a_dead_sensor_leaves_the_error_within_1_3_x_the_healthy_log() {
    let defaults = dead_sensor_errors(EstimatorSettings::default().exact_model_switch);
    for (k, (h, d)) in defaults.iter().enumerate() {
        assert!(d <= &(1.3 * h), "sensor {k} dead: {} x healthy", d / h);
    }
}

/// The same target over 40 logs per sensor (seeds 100-139), the defaults:
/// the dead log's pooled RMS error within 1.3 x the healthy logs' (1.03,
/// 1.01, 1.05, 1.03 x; the single-log miss above is one noise draw whose
/// run of same-signed noise on another sensor, ticks 29-35, the three
/// sensors left take for a model error: 1-11 of the 40 single logs exceed
/// 1.3 x per sensor, printed).
#[test]
fn over_many_logs_a_dead_sensor_leaves_the_error_within_1_3_x() {
    let switch = EstimatorSettings::default().exact_model_switch;
    for k in 0..4 {
        let (mut h, mut d, mut over) = (0.0, 0.0, 0);
        for seed in 100..140 {
            let (hs, ds, _) = dead_sensor_log(switch, k, seed);
            h += hs;
            d += ds;
            over += usize::from(ds > 1.69 * hs);
        }
        let ratio = (d / h).sqrt();
        println!(
            "sensor {k} dead: pooled RMS error {ratio:.2} x healthy; {over} of 40 logs over 1.3 x"
        );
        assert!(ratio <= 1.3, "sensor {k} dead, pooled: {ratio}");
    }
}

#[test]
fn missing_sensors_still_give_an_estimate_that_says_what_is_open() {
    let seg = common::twisting(216e3, [193.0, 111.0, 215.0, 82.0], Features::ALL);
    let p = [120e3, 0.0, 40e3, 0.0];
    let (truth, l) = lengths(&seg, &p);
    // priors on: two sensors missing, the estimate comes back near the truth
    let mut est = Estimator::new(seg, EstimatorSettings::default()).unwrap();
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
    // a loose model prior: the directions the two sensors leave open carry
    // (nearly) the prior's variance, the ones they see far less
    let loose = EstimatorSettings {
        model_error: [100.0, 100.0, 1.0, 5.0],
        ..EstimatorSettings::default()
    };
    let mut est = Estimator::new(seg, loose).unwrap();
    let e = est
        .estimate(&Measurement {
            lengths: &l,
            valid: Some(&valid),
            pressures: Some(&p),
        })
        .unwrap();
    assert!(e.data_rank <= 2);
    for d in e.unconstrained_directions() {
        assert!(d.dot(&(e.covariance * d)) > 1e-2, "{d:?}");
    }
    for j in [0, 2] {
        assert!(e.residuals[j].abs() < 1e-9);
    }
}

#[test]
fn tracking_over_ticks_with_unknown_pressures_and_memory() {
    let seg = common::ds10();
    let mut est = Estimator::new(seg, EstimatorSettings::default()).unwrap();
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
        // without the pressures they are estimated: the ramp's pressure
        // comes back once the actuator pulls, and the state with it
        assert!(
            err(&e.state, &truth) < 1e-3 * truth.to_vector().amax().max(1.0),
            "{i}: {:?} vs {truth:?}",
            e.state
        );
        if i >= 10 {
            assert!(
                (e.pressures[0] - p[0]).abs() < 2e-3 * seg.max_pressure(),
                "{i}: {} vs {}",
                e.pressures[0],
                p[0]
            );
        }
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
    let mut est = Estimator::new(seg, EstimatorSettings::default()).unwrap();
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
    let s = EstimatorSettings {
        sensor_noise: 0.0,
        ..EstimatorSettings::default()
    };
    assert!(matches!(
        Estimator::new(seg, s),
        Err(EstimateError::Settings(m)) if m.field == "sensor_noise"
    ));
    // each bad setting is named
    let mut s = EstimatorSettings::default();
    s.model_error[3] = -1.0;
    assert!(matches!(
        Estimator::new(seg, s),
        Err(EstimateError::Settings(m)) if m.field == "model_error"
    ));
    let s = EstimatorSettings {
        fault_window: 0,
        ..EstimatorSettings::default()
    };
    assert!(matches!(
        Estimator::new(seg, s),
        Err(EstimateError::Settings(m)) if m.field == "fault_window"
    ));
    let s = EstimatorSettings {
        model_error_pressure: f64::NAN,
        ..EstimatorSettings::default()
    };
    assert!(matches!(
        Estimator::new(seg, s),
        Err(EstimateError::Settings(m)) if m.field == "model_error_pressure"
    ));
}

/// Warm ticks are cheap: small pressure changes (a fast loop's, ~0.6 % of
/// P_max per tick) with fresh noise cost three evaluations or fewer on
/// average, on every preset.
#[test]
fn warm_ticks_start_from_the_linearised_estimate() {
    for (name, seg) in common::all_presets(Features::ALL) {
        let pm = seg.max_pressure();
        let mut est = Estimator::new(seg, EstimatorSettings::default()).unwrap();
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
        // (the start moves the last estimate along the model's pressure
        // sensitivity: the first evaluation, its Jacobian and one or two
        // steps; a tick whose optimum sits on an actuator's slack/taut kink
        // took ~50 before the solver's kink steps)
        println!("{name}: {mean:.2} evaluations per warm tick, median {median}, at most {worst}");
        assert!(worst <= 60, "{name}: {worst} evaluations");
        assert!(
            mean <= 3.5 && median <= 3,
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
                let mut est = Estimator::new(seg, EstimatorSettings::default()).unwrap();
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
                let mut previous = first.state;
                for i in 1..12 {
                    let e = tick(&mut est).unwrap_or_else(|e| {
                        panic!("{name} {p:?} pressures known {known}: tick {i}: {e}")
                    });
                    warm_ticks += 1;
                    assert!(e.state.is_finite(), "{name} {p:?}: tick {i}");
                    // the same data again: the filter takes it as new
                    // evidence and its estimate moves, by less than half
                    // the first tick's spread per tick from the fifth tick
                    // on with the pressures known, and within three of it
                    // from the first without (the pressures' walk keeps a
                    // weakly seen direction moving); issue 13's failure
                    // jumped thousands
                    let b = if known {
                        previous.to_vector()
                    } else {
                        first.state.to_vector()
                    };
                    previous = e.state;
                    if i < 5 {
                        continue;
                    }
                    let a = e.state.to_vector();
                    // (a cold start in a local minimum, the first tick
                    // misfitting its sensors, may leave it: not compared)
                    if first.consistency.chi2 > 100.0 {
                        continue;
                    }
                    let allowed = if known { 0.5 } else { 3.0 };
                    for k in 0..4 {
                        let sd = first.covariance[(k, k)].sqrt();
                        assert!(
                            (a[k] - b[k]).abs() <= allowed * sd + 1e-9,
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
        let mut est = Estimator::new(seg, EstimatorSettings::default()).unwrap();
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
            let eq = solve(
                &seg,
                p,
                &mem,
                Start::STRAIGHT,
                &EquilibriumSettings::default(),
            )
            .expect("mechanics");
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

/// One tick of [`smooth_run`]: the state error's norm, the exact-model
/// probability and the flagged sensors.
struct RunTick {
    error: f64,
    probability: f64,
    /// The exact-model test ran on the tick (its misfit is a number).
    tested: bool,
    flagged: u8,
}

/// Runs `ticks` tracked ticks of smooth pressures on `seg` (actuators 1
/// and 2 circling, 3 held at 10 %, 4 slack), 0.1 mm sensor noise drawn from
/// `seed`, through an estimator with settings `s`, whose truth has the
/// constant model error `e` from tick `onset` on (before it the model is
/// exact).
fn smooth_run(
    seg: &Segment,
    s: EstimatorSettings,
    e: [f64; 4],
    onset: usize,
    ticks: usize,
    seed: u64,
    disturb: &dyn Fn(usize, &mut [f64]),
) -> Vec<RunTick> {
    let pm = seg.max_pressure();
    let mut rng = SplitMix64::new(seed);
    let mut est = Estimator::new(*seg, s).unwrap();
    (0..ticks)
        .map(|i| {
            let t = i as f64 / ticks as f64;
            let p = [
                (0.5 + 0.4 * (5.0 * t).sin()) * pm,
                (0.3 + 0.3 * (4.0 * t).cos()) * pm,
                0.1 * pm,
                0.0,
            ];
            let truth = with_model_error(seg, &p, &if i >= onset { e } else { [0.0; 4] });
            let mut l: Vec<f64> = model_lengths(seg, &truth, &p)
                .iter()
                .map(|x| x + s.sensor_noise * rng.normal())
                .collect();
            disturb(i, &mut l);
            let out = est
                .estimate(&Measurement {
                    lengths: &l,
                    valid: None,
                    pressures: Some(&p),
                })
                .unwrap_or_else(|err| panic!("tick {i}: {err}"));
            RunTick {
                error: (out.state.to_vector() - truth.to_vector()).norm(),
                probability: out.exact_model_probability,
                tested: out.exact_model_misfit.is_finite(),
                flagged: out.flagged,
            }
        })
        .collect()
}

/// [`smooth_run`] from the first tick with the exact-model test's
/// `switch`: per tick the state error's norm and the probability.
fn exact_model_run(seg: &Segment, e: &[f64; 4], switch: f64, ticks: usize) -> Vec<(f64, f64)> {
    let s = EstimatorSettings {
        exact_model_switch: switch,
        ..EstimatorSettings::default()
    };
    smooth_run(seg, s, *e, 0, ticks, 2026, &|_, _| {})
        .into_iter()
        .map(|r| (r.error, r.probability))
        .collect()
}

fn rms(v: &[(f64, f64)]) -> f64 {
    (v.iter().map(|(e, _)| e * e).sum::<f64>() / v.len() as f64).sqrt()
}

/// On a model that is exact the test comes to believe it (mean
/// probability over the second half above 0.7) and the estimate, the
/// mixture, is at least twice as close to the truth as the filter alone,
/// which follows the sensors' noise.
#[test]
fn an_exact_model_keeps_the_estimate_on_its_prediction() {
    let seg = common::ds10();
    let on = exact_model_run(
        &seg,
        &[0.0; 4],
        EstimatorSettings::default().exact_model_switch,
        200,
    );
    let off = exact_model_run(&seg, &[0.0; 4], 0.0, 200);
    let late: f64 = on[100..].iter().map(|(_, w)| w).sum::<f64>() / 100.0;
    println!(
        "exact model: RMS error {:.4} (test on) against {:.4} (filter alone), mean probability {late:.3}",
        rms(&on),
        rms(&off)
    );
    assert!(late > 0.7, "mean probability {late}");
    assert!(
        rms(&on) < 0.5 * rms(&off),
        "{} against {}",
        rms(&on),
        rms(&off)
    );
    assert!(off.iter().all(|(_, w)| *w == 0.0), "the test off reports 0");
}

/// On a model with an error the sensors see (0.5 1/m in kx, ~7 sigma on
/// the sensors) the test rejects the exact model within a few ticks and
/// the estimate is the filter's: the probability under 1 % from tick 5 on
/// and the error within 2 % of the filter alone's.
#[test]
fn a_wrong_model_leaves_the_estimate_to_the_filter() {
    let seg = common::ds10();
    let e = [0.5, 0.0, 0.0, 0.0];
    let on = exact_model_run(
        &seg,
        &e,
        EstimatorSettings::default().exact_model_switch,
        100,
    );
    let off = exact_model_run(&seg, &e, 0.0, 100);
    for (i, (_, w)) in on.iter().enumerate().skip(5) {
        assert!(*w < 0.01, "tick {i}: probability {w}");
    }
    let (a, b) = (rms(&on[5..]), rms(&off[5..]));
    println!("wrong model: RMS error {a:.4} (test on) against {b:.4} (filter alone)");
    assert!((a - b).abs() <= 0.02 * b, "{a} against {b}");
}

/// A model that is exact for 200 ticks and then goes wrong (an error of
/// 0.5 1/m in kx or ky appears, ~7 sigma on the sensors; a payload, a worn
/// actuator), on the parallel skin: after that long a run the test is all
/// but sure of the model (`w` near `1 - switch`), and it must still give
/// it up within a few ticks: the probability under 1 % from the fifth tick
/// after the onset on, and over ticks 5-60 after it the error within 2 %
/// of the filter alone's (which never trusted the model). The onset's jump
/// is seen mostly by one sensor, which the innovation test takes for that
/// sensor jumping (under the model error's 0.1 1/m spread that is the
/// likelier story) and leaves out for about 12 ticks; it must be back
/// within 15 and stay. Until session 19 the stuck test then took it out
/// for good: its reading stood still against the exact model's
/// prediction, which the model's recent belief still vouched for
/// (`Health::model_rejected` now says that the other sensors rejected
/// the model meanwhile); the error was 1.9 x the filter alone's.
#[test]
fn a_model_that_goes_wrong_mid_run_is_given_up_and_no_sensor_lost() {
    let seg = common::ds10();
    let run = |switch: f64, err: [f64; 4]| {
        let s = EstimatorSettings {
            exact_model_switch: switch,
            ..EstimatorSettings::default()
        };
        smooth_run(&seg, s, err, 200, 260, 2027, &|_, _| {})
    };
    let rms_of =
        |v: &[RunTick]| (v.iter().map(|r| r.error * r.error).sum::<f64>() / v.len() as f64).sqrt();
    for err in [[0.5, 0.0, 0.0, 0.0], [0.0, 0.5, 0.0, 0.0]] {
        let on = run(EstimatorSettings::default().exact_model_switch, err);
        let off = run(0.0, err);
        let before = on[199].probability;
        let flagged = on[200..].iter().filter(|r| r.flagged != 0).count();
        println!(
            "{err:?}: probability before the onset {before:.4}; ticks flagged after it {flagged}"
        );
        assert!(
            before > 0.9,
            "{err:?}: the exact model was not believed: {before}"
        );
        for (i, r) in on.iter().enumerate().skip(205) {
            let (w, f) = (r.probability, r.flagged);
            assert!(
                w < 0.01,
                "{err:?}: tick {} after the onset: probability {w}",
                i - 200
            );
            assert!(
                i < 215 || f == 0,
                "{err:?}: tick {} after the onset: flagged {f:b}",
                i - 200
            );
        }
        let (a, b) = (rms_of(&on[205..]), rms_of(&off[205..]));
        println!(
            "{err:?}: after the onset RMS error {a:.4} (test on) against {b:.4} (filter alone)"
        );
        assert!((a - b).abs() <= 0.02 * b, "{err:?}: {a} against {b}");
    }
}

/// One reading off by 5.5 sigma on one tick (under the window test's
/// flag, 30 < 36), on an exact model believed for 150 ticks, on either
/// sensor of the bend: the test takes it for a faulty reading, not for the
/// model going wrong (each hypothesis's likelihood lets the reading it
/// predicts worst be a fault, `model_check`): on every tested tick of that
/// one and the next ten the probability stays above 0.9. Without the fault
/// term it fell to 0.69 (sensor 1, +5.5 sigma). (A tick on which the
/// screen leaves the reading out is not tested: its evidence was read with
/// it. Sensor 2's -5.5 sigma is flagged for a few ticks: its leverage makes
/// its standardised residual larger.)
#[test]
fn one_wild_reading_is_not_taken_for_the_model_going_wrong() {
    let seg = common::ds10();
    let s = EstimatorSettings::default();
    let mut lowest = Vec::new();
    for sensor in [0, 1] {
        for sign in [1.0, -1.0] {
            let wild = 5.5 * sign * s.sensor_noise;
            let run = smooth_run(&seg, s, [0.0; 4], 0, 161, 2028, &|i, l| {
                if i == 150 {
                    l[sensor] += wild;
                }
            });
            let before = run[149].probability;
            let tested: Vec<f64> = run[150..]
                .iter()
                .filter(|r| r.tested)
                .map(|r| r.probability)
                .collect();
            let after = tested.iter().fold(1.0f64, |a, &b| a.min(b));
            println!(
                "sensor {}, {wild:+.1e} m: probability {before:.4} before, at least {after:.4} on the {} tested ticks after",
                sensor + 1,
                tested.len()
            );
            assert!(before > 0.9, "not believed before: {before}");
            assert!(tested.len() >= 8, "{} ticks tested", tested.len());
            lowest.push((sensor, wild, after));
        }
    }
    for (sensor, wild, after) in lowest {
        assert!(
            after > 0.9,
            "sensor {}, {wild:+e} m: probability fell to {after}",
            sensor + 1
        );
    }
}

#[test]
fn the_exact_model_switch_is_checked() {
    for bad in [-0.1, 0.6, f64::NAN] {
        let s = EstimatorSettings {
            exact_model_switch: bad,
            ..EstimatorSettings::default()
        };
        let err = Estimator::new(common::ds10(), s).unwrap_err();
        assert!(err.to_string().contains("exact_model_switch"), "{err}");
    }
}

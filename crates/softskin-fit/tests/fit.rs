//! Datasets, parameters, calibration, identifiability and error location
//! on data made in code from a preset (noise-free or with seeded noise).

use softskin_fit::identify::identifiability;
use softskin_fit::locate::locate;
use softskin_fit::params::Coordinates;
use softskin_fit::{
    calibrate, predict, CalibrationSettings, Dataset, FitStatus, Noise, Param, Sample,
};
use softskin_model::ModelFile;

fn sweep(model: &ModelFile, steps: usize) -> Vec<Vec<f64>> {
    let seg = model.to_segment().unwrap();
    let na = seg.n_actuators();
    let mut v = Vec::new();
    for a in 0..na {
        for k in 0..=steps {
            let mut p = vec![0.0; na];
            p[a] = seg.max_pressure() * k as f64 / steps as f64;
            v.push(p);
        }
    }
    v
}

/// Noise-free (or perturbed by `noise(i)`) measurements of `truth`.
fn data_of(truth: &ModelFile, steps: usize, offset: [f64; 3]) -> Dataset {
    let seg = truth.to_segment().unwrap();
    let refs: Vec<[f64; 2]> = (0..8)
        .map(|i| softskin_core::kinematics::rim_marker(&seg, i, 8))
        .collect();
    let samples: Vec<Sample> = sweep(truth, steps)
        .into_iter()
        .enumerate()
        .map(|(i, p)| Sample {
            time_ns: i as u64 * 1000,
            pressures: p,
            sensors: vec![0.0; seg.n_sensors()],
            markers: vec![[0.0; 3]; 8],
        })
        .collect();
    let mut d = Dataset::new(refs, samples, Noise::default()).unwrap();
    let pred = predict(&seg, &d).unwrap();
    for (i, s) in d.samples.iter_mut().enumerate() {
        s.sensors = pred.sensors[i].clone();
        s.markers = pred.markers[i]
            .iter()
            .map(|m| [m[0] + offset[0], m[1] + offset[1], m[2] + offset[2]])
            .collect();
    }
    d
}

#[test]
fn calibration_recovers_the_truth_from_exact_data() {
    let truth = softskin_model::load("parallel-dragonskin10").unwrap();
    let data = data_of(&truth, 6, [0.0; 3]);
    let mut start = truth.clone();
    Param::YoungsModulus.set(&mut start, 150e3).unwrap();
    Param::InterfaceStiffness(2).set(&mut start, 500.0).unwrap();
    let params = [Param::YoungsModulus, Param::InterfaceStiffness(2)];
    let c = calibrate(
        &start,
        &params,
        &data,
        None,
        &CalibrationSettings::default(),
    )
    .unwrap();
    assert_eq!(c.status, FitStatus::Converged, "{}", c.reason);
    assert!(
        c.iterations > 0 && c.chi2 < 1e-6 * c.chi2_start,
        "{} -> {}",
        c.chi2_start,
        c.chi2
    );
    let e = c.fitted[0].value;
    let k = c.fitted[1].value;
    assert!((e - 216e3).abs() < 1e-4 * 216e3, "{e}");
    assert!((k - 819.0).abs() < 1e-3 * 819.0, "{k}");
    assert_eq!(Param::YoungsModulus.get(&c.model).unwrap(), e);
    // a fit stopped early says so
    let short = calibrate(
        &start,
        &params,
        &data,
        None,
        &CalibrationSettings {
            max_iterations: 1,
            ..CalibrationSettings::default()
        },
    )
    .unwrap();
    assert_eq!(short.status, FitStatus::MaxIterations);
    // nothing to fit: evaluated only
    let none = calibrate(&truth, &[], &data, None, &CalibrationSettings::default()).unwrap();
    assert_eq!(none.status, FitStatus::NothingToFit);
    assert!(none.chi2 < 1e-12, "{}", none.chi2);
}

#[test]
fn identifiability_finds_what_the_data_cannot_see() {
    let truth = softskin_model::load("parallel-dragonskin10").unwrap();
    let data = data_of(&truth, 4, [0.0; 3]);
    // the parallel skin barely twists: K_t is invisible; E is plain to see
    let params = [Param::YoungsModulus, Param::TorsionalStiffness];
    let probe = calibrate(
        &truth,
        &params,
        &data,
        None,
        &CalibrationSettings {
            max_iterations: 0,
            ..CalibrationSettings::default()
        },
    )
    .unwrap();
    let coords = Coordinates::new(&truth, &params).unwrap();
    let rows = softskin_fit::predict::rows_per_sample(&data);
    let id = identifiability(&probe.jacobian, &coords, &[0.0, 0.0], rows, 0.05);
    assert_eq!(id.identifiable, [true, false], "{id:?}");
    assert!(id.singular_values[0] > 10.0, "{:?}", id.singular_values);
    assert!(
        id.informative_samples[0] > 5 && id.informative_samples[1] == 0,
        "{id:?}"
    );
    assert!(
        id.advice[0].contains("body.torsional_stiffness"),
        "{:?}",
        id.advice
    );
    assert!(id.observability_o1 > 0.0);
    // the twisting skin does see it
    let tw = softskin_model::load("twisting-ecoflex0050").unwrap();
    let data = data_of(&tw, 4, [0.0; 3]);
    let probe = calibrate(
        &tw,
        &params,
        &data,
        None,
        &CalibrationSettings {
            max_iterations: 0,
            ..CalibrationSettings::default()
        },
    )
    .unwrap();
    let coords = Coordinates::new(&tw, &params).unwrap();
    let id = identifiability(&probe.jacobian, &coords, &[0.0, 0.0], rows, 0.05);
    assert!(id.all_identifiable(), "{id:?}");
}

#[test]
fn location_reads_a_pure_axial_offset_as_axial() {
    let truth = softskin_model::load("parallel-ecoflex0050").unwrap();
    let data = data_of(&truth, 4, [0.0, 0.0, 1e-3]);
    let seg = truth.to_segment().unwrap();
    let pred = predict(&seg, &data).unwrap();
    let loc = locate(&pred, &data, None, seg.max_pressure());
    // measured 1 mm above the model everywhere: straight caps point up,
    // bent ones tilt, so most of the 1 mm is axial, none of it twist
    assert!(
        (loc.mean_distance - 1e-3).abs() < 1e-9,
        "{}",
        loc.mean_distance
    );
    assert!(loc.components.axial > 0.7e-3, "{:?}", loc.components);
    assert!(loc.components.twist < 1e-9, "{:?}", loc.components);
    assert!(loc.summary.contains("along the axis"), "{}", loc.summary);
    assert_eq!(loc.per_actuator.len(), 5); // four actuators and rest
    assert!(loc.sensor_rms.iter().all(|&r| r < 1e-12));
}

#[test]
fn parameters_round_trip_through_their_names_and_the_model() {
    let mut m = softskin_model::load("parallel-dragonskin10").unwrap();
    for p in [
        Param::YoungsModulus,
        Param::InterfaceStiffness(3),
        Param::TorsionalStiffness,
        Param::YeohC2,
        Param::YeohC3,
        Param::Mass,
    ] {
        assert_eq!(Param::parse(&p.name()).unwrap(), p);
        let v = p.get(&m).unwrap();
        let w = if v == 0.0 { 123.0 } else { v * 1.5 };
        p.set(&mut m, w).unwrap();
        assert_eq!(p.get(&m).unwrap(), w, "{p}");
        m.to_segment().unwrap();
    }
    assert!(Param::parse("body.nonsense").is_err());
    assert!(Param::InterfaceStiffness(9).get(&m).is_err());
}

#[test]
fn bad_datasets_name_the_field() {
    let s = |p: Vec<f64>, t: u64| Sample {
        time_ns: t,
        pressures: p,
        sensors: vec![0.1],
        markers: vec![[0.0; 3]],
    };
    let refs = vec![[0.01, 0.0]];
    let n = Noise::default();
    let cases: Vec<(Vec<Sample>, Noise, &str)> = vec![
        (vec![], n, "samples"),
        (
            vec![s(vec![0.0], 0), s(vec![0.0, 1.0], 1)],
            n,
            "samples[1].pressures",
        ),
        (vec![s(vec![f64::NAN], 0)], n, "samples[0].pressures"),
        (
            vec![s(vec![0.0], 5), s(vec![0.0], 1)],
            n,
            "samples[1].time_ns",
        ),
        (
            vec![s(vec![0.0], 0)],
            Noise {
                marker: 0.0,
                sensor: 1e-4,
            },
            "noise.marker",
        ),
    ];
    for (samples, noise, field) in cases {
        let e = Dataset::new(refs.clone(), samples, noise)
            .unwrap_err()
            .to_string();
        assert!(e.contains(field), "{field}: {e}");
    }
    // a model with other counts cannot predict it
    let d = Dataset::new(refs, vec![s(vec![0.0], 0)], n).unwrap();
    let seg = softskin_model::load("parallel-dragonskin10")
        .unwrap()
        .to_segment()
        .unwrap();
    let e = predict(&seg, &d).unwrap_err().to_string();
    assert!(e.contains("4 actuators"), "{e}");
}

#[test]
fn a_fit_pushed_out_of_range_stops_on_the_bound_and_says_so() {
    // the truth's interface on path 2 is a hundred times stiffer than the
    // admissible 1 MN/m: the fit goes to the edge and reports it
    let mut truth = softskin_model::load("parallel-ecoflex0050").unwrap();
    Param::InterfaceStiffness(2).set(&mut truth, 1e8).unwrap();
    let data = data_of(&truth, 6, [0.0; 3]);
    let mut start = truth.clone();
    Param::InterfaceStiffness(2).set(&mut start, 800.0).unwrap();
    let p = [Param::InterfaceStiffness(2)];
    let c = calibrate(&start, &p, &data, None, &CalibrationSettings::default()).unwrap();
    assert!(c.fitted[0].at_bound, "{:?}", c.fitted[0]);
    assert_eq!(c.fitted[0].value, 1e6);
    assert!(c.chi2 < c.chi2_start);
    // an in-range fit is not at a bound
    let ok = calibrate(
        &truth,
        &[Param::YoungsModulus],
        &data,
        None,
        &CalibrationSettings::default(),
    )
    .unwrap();
    assert!(!ok.fitted[0].at_bound);
    // a start outside the range is refused, naming the parameter
    let e = calibrate(&truth, &p, &data, None, &CalibrationSettings::default())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("paths[2].interface_stiffness") && e.contains("outside its range"),
        "{e}"
    );
}

/// `data`'s markers with their recorded noise added, drawn from `normal`.
fn add_marker_noise(data: &mut Dataset, normal: &mut impl FnMut() -> f64) {
    let sigma = data.noise.marker;
    for s in data.samples.iter_mut() {
        for m in s.markers.iter_mut() {
            for c in m.iter_mut() {
                *c += sigma * normal();
            }
        }
    }
}

/// Issue 15: on a null log (the model is the truth, the markers carry
/// their 0.2 mm noise) the location states no pattern: no part
/// "concentrates", no trend with pressure, no actuator singled out; the
/// same log with a real 1 mm axial offset still names the axis.
#[test]
fn location_states_no_pattern_in_pure_noise() {
    // the workspace's generator (softskin_core::random)
    let mut rng = softskin_core::random::SplitMix64::new(0x9e37_79b9_7f4a_7c15);
    let mut normal = move || rng.normal();
    for name in ["parallel-dragonskin10", "twisting-dragonskin10"] {
        let truth = softskin_model::load(name).unwrap();
        let seg = truth.to_segment().unwrap();
        for seed_round in 0..3 {
            let mut data = data_of(&truth, 10, [0.0; 3]);
            add_marker_noise(&mut data, &mut normal);
            let pred = predict(&seg, &data).unwrap();
            let loc = locate(&pred, &data, None, seg.max_pressure());
            for claim in [
                "concentrates",
                "grows with pressure",
                "falls with pressure",
                "largest with actuator",
            ] {
                assert!(
                    !loc.summary.contains(claim),
                    "{name} round {seed_round}: {claim:?} in pure noise: {}",
                    loc.summary
                );
            }
            assert!(
                loc.summary.contains("no part stands out"),
                "{}",
                loc.summary
            );
        }
        let mut data = data_of(&truth, 10, [0.0, 0.0, 1e-3]);
        add_marker_noise(&mut data, &mut normal);
        let pred = predict(&seg, &data).unwrap();
        let loc = locate(&pred, &data, None, seg.max_pressure());
        assert!(
            loc.summary.contains("concentrates along the axis"),
            "{name}: {}",
            loc.summary
        );
    }
}

/// Issue 15: the stiffening candidate (Yeoh C2, C3) starts on every preset,
/// also after the host modulus was fitted lower than the one its Yeoh law
/// was set with (the range was `-E/12` from the current `E`, and a
/// Dragon Skin law's C2, about -0.50 C1, fell outside it: "start value
/// -16592.92 is outside its range [-16590.50, ...]").
#[test]
fn the_stiffening_candidate_starts_on_every_preset() {
    for name in softskin_model::preset_names() {
        let mut m = softskin_model::load(name).unwrap();
        m.features.strain_stiffening = true;
        let [c1, _, _] = softskin_fit::params::yeoh_of(&m).unwrap();
        m.body.yeoh = Some([c1, -0.5001 * c1, 0.0]);
        // E fitted 1 % lower afterwards
        let e = Param::YoungsModulus.get(&m).unwrap();
        Param::YoungsModulus.set(&mut m, 0.99 * e).unwrap();
        let c = Coordinates::new(&m, &[Param::YeohC2, Param::YeohC3]);
        assert!(c.is_ok(), "{name}: {:?}", c.err());
    }
}

/// Issue 15: a stuck sensor seen from the paper's previous model made
/// diagnose name `I` with interface stiffnesses at their 1e6 N/m edge. A
/// candidate whose fit ends on a parameter's edge is reported as not
/// plausible and never named: every named effect's fitted parameters lie
/// inside their ranges, and the report says which candidates were not
/// plausible.
#[test]
fn a_fit_on_a_parameters_edge_is_never_named() {
    // the truth is the paper's previous model (C, G, F, I off) and the
    // diagnosis starts from it: nothing physical is missing
    let mut truth = softskin_model::load("parallel-dragonskin10").unwrap();
    truth.features.compressibility = false;
    truth.features.gravity = false;
    truth.features.sensor_forces = false;
    truth.features.interface = false;
    let mut data = data_of(&truth, 8, [0.0; 3]);
    // sensor 1 stuck from a third of the samples on
    let n = data.samples.len();
    let held = data.samples[n / 3].sensors[0];
    for s in data.samples.iter_mut().skip(n / 3) {
        s.sensors[0] = held;
    }
    // (the sensor faults off: with them the stuck sensor is named, see
    // the end; here the physical candidates alone)
    let settings = softskin_fit::DiagnoseSettings {
        sensor_faults: false,
        ..Default::default()
    };
    let d = softskin_fit::diagnose::diagnose(&truth, &data, &settings).unwrap();
    for st in &d.steps {
        if st.effect.is_some() {
            for f in &st.fitted {
                assert!(
                    !f.at_bound,
                    "{:?} named with {} on its edge",
                    st.effect, f.name
                );
            }
        }
        for c in &st.candidates {
            if c.implausible.is_some() {
                assert!(!c.significant, "{c:?}");
                assert!(
                    !d.named.contains(&c.effect)
                        || d.steps.iter().any(|s| s.effect.as_ref() == Some(&c.effect)
                            && s.fitted.iter().all(|f| !f.at_bound)),
                    "{c:?}"
                );
            }
        }
    }
    // the interface effect fits the stuck sensor with a stiffness at 1e6
    // N/m: reported, not named; nothing is named
    assert!(d.named.is_empty(), "{:?}\n{}", d.named, d.to_text());
    let i = d.steps[0]
        .candidates
        .iter()
        .find(|c| c.effect == "I")
        .expect("I tried");
    assert!(
        i.improvement > 25.0
            && i.implausible
                .as_deref()
                .is_some_and(|w| w.contains("interface_stiffness")),
        "{i:?}"
    );
    // (the report's candidates say so; the conclusion lists it only where
    // it beat the bar, which the misfit of a stuck sensor raises: issue 15)
    assert!(
        d.to_text().contains(", not plausible (paths["),
        "{}",
        d.to_text()
    );
    // with the sensor faults, the stuck sensor is named as such, from the
    // sample it froze at, and nothing physical is
    let d = softskin_fit::diagnose::diagnose(&truth, &data, &Default::default()).unwrap();
    assert_eq!(d.named, ["sensor 1 stuck"], "{}", d.to_text());
    assert_eq!(d.faults.len(), 1);
    // (from the third of the samples, or earlier where the skin at rest
    // already read the frozen value: noise-free, the same reading)
    let from = d.faults[0].from_sample;
    assert!(from <= n / 3, "{:?}", d.faults[0]);
    for smp in &data.samples[from..n / 3] {
        assert!((smp.sensors[0] - held).abs() < 1e-12, "{:?}", d.faults[0]);
    }
    assert!((d.faults[0].value - held).abs() < 1e-9, "{:?}", d.faults[0]);
}

/// Issue 18, eq. 20 computed once: on a sweep whose number of visible
/// markers changes from sample to sample (8 down to 1), the training and
/// held-out errors of `assess` are the core accumulator's figure (each
/// sample's mean over its visible markers, then the mean over samples),
/// not the pooled mean over all visible marker pairs.
#[test]
fn assess_scores_eq_20_per_sample_then_over_samples() {
    use softskin_core::kinematics::TrackingError;
    use softskin_fit::{assess, DiagnoseSettings};
    let truth = softskin_model::load("parallel-dragonskin10").unwrap();
    let mut data = data_of(&truth, 6, [0.0; 3]);
    // hide `i % 8` of sample i's markers
    for (i, s) in data.samples.iter_mut().enumerate() {
        for m in s.markers.iter_mut().take(i % 8) {
            *m = [f64::NAN; 3];
        }
    }
    let mut model = truth.clone();
    Param::YoungsModulus.set(&mut model, 150e3).unwrap();
    let settings = DiagnoseSettings {
        free: Some(vec![]),
        ..DiagnoseSettings::default()
    };
    let a = assess(&model, &data, &settings).unwrap();
    // the same figure by hand: the model's prediction, the core accumulator
    let pred = predict(&model.to_segment().unwrap(), &data).unwrap();
    let (mut core, mut pooled, mut pairs) = (TrackingError::default(), 0.0, 0usize);
    for (s, q) in data.samples.iter().zip(&pred.markers) {
        let (mut mdl, mut trk) = (Vec::new(), Vec::new());
        for (p, q) in s.markers.iter().zip(q) {
            if p[0].is_finite() {
                mdl.push(nalgebra::Point3::from(*q));
                trk.push(nalgebra::Point3::from(*p));
                pooled += (nalgebra::Point3::from(*q) - nalgebra::Point3::from(*p)).norm();
                pairs += 1;
            }
        }
        core.add(&mdl, &trk);
    }
    let l_max = data.l_max();
    assert_eq!(core.samples() as usize, data.len());
    let expected = 100.0 * core.error(l_max).unwrap();
    let pooled = 100.0 * pooled / (pairs as f64 * l_max);
    assert!(expected > 0.5, "{expected} %");
    assert!(
        (a.training_error - expected).abs() <= 1e-12 * expected,
        "training {} % vs per-sample {expected} %",
        a.training_error
    );
    // nothing is fitted, so every fold predicts with the start model: the
    // held-out samples (all of them, once) give the same figure
    assert!(
        (a.held_out_error - expected).abs() <= 1e-12 * expected,
        "held out {} % vs per-sample {expected} %",
        a.held_out_error
    );
    assert!(
        (a.training_error - pooled).abs() > 0.01 * expected,
        "per-sample {} % vs pooled {pooled} %",
        a.training_error
    );
}

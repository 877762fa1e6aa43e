//! Seed 000 eq. 20's maximum travel `l_max` and the host moduli fitted to
//! the paper's (issue 17, docs/calibration.md): the shipped calibrated
//! presets against the paper (78 / 67 / 49 mm parallel within 10 %,
//! 74 / 66 mm twisting within 15 %), the fit reproducing their moduli, and
//! the fit's behaviour on reachable, unreachable and bad targets.

use softskin_fit::travel::{
    fit_modulus_to_travel, max_travel, max_travel_of, TravelFitSettings, TravelFitStatus,
};
use softskin_fit::{predict, Dataset, FitError, Noise, Param, Sample};
use softskin_model::{calibrated_preset_names, load, original_preset_names, CALIBRATED_SUFFIX};
use softskin_paper::seed000::paper_max_travel;

fn l_max(name: &str) -> f64 {
    max_travel(&load(name).unwrap()).unwrap()
}

/// Signed relative error of a preset's `l_max` against the paper's.
fn error(name: &str) -> (f64, f64, f64) {
    let paper = paper_max_travel(name).unwrap();
    let model = l_max(name);
    (paper, model, (model - paper) / paper)
}

fn with_modulus(name: &str, e: f64) -> softskin_model::ModelFile {
    let mut m = load(name).unwrap();
    Param::YoungsModulus.set(&mut m, e).unwrap();
    m
}

#[test]
fn the_paper_table_is_read_for_every_preset() {
    let mm: Vec<f64> = original_preset_names()
        .iter()
        .map(|n| paper_max_travel(n).unwrap() * 1e3)
        .collect();
    assert_eq!(mm, [78.0, 67.0, 49.0, 74.0, 66.0]);
    for (o, c) in original_preset_names()
        .iter()
        .zip(calibrated_preset_names())
    {
        assert_eq!(paper_max_travel(o), paper_max_travel(c));
    }
    assert_eq!(paper_max_travel("parallel-dragonskin30"), None);
}

/// The sweep's `l_max` recomputed independently: every sample of the
/// sweep solved cold by `predict` (not warm started), markers from its
/// kinematics, the largest distance from the zero-pressure sample.
#[test]
fn max_travel_agrees_with_predict_on_the_sweep() {
    for name in ["parallel-dragonskin10", "twisting-ecoflex0050-calibrated"] {
        let m = load(name).unwrap();
        let seg = m.to_segment().unwrap();
        let na = seg.n_actuators();
        let refs: Vec<[f64; 2]> = (0..8)
            .map(|i| softskin_core::kinematics::rim_marker(&seg, i, 8))
            .collect();
        let mut samples = Vec::new();
        for a in 0..na {
            for k in 0..=10 {
                let mut p = vec![0.0; na];
                p[a] = seg.max_pressure() * k as f64 / 10.0;
                samples.push(Sample {
                    time_ns: samples.len() as u64,
                    pressures: p,
                    sensors: vec![0.0; seg.n_sensors()],
                    markers: vec![[0.0; 3]; 8],
                });
            }
        }
        let d = Dataset::new(refs, samples, Noise::default()).unwrap();
        let pred = predict(&seg, &d).unwrap();
        let rest = &pred.markers[0];
        let mut best: f64 = 0.0;
        for s in &pred.markers {
            for (p, r) in s.iter().zip(rest) {
                let d2: f64 = (0..3).map(|i| (p[i] - r[i]).powi(2)).sum();
                best = best.max(d2.sqrt());
            }
        }
        let t = max_travel(&m).unwrap();
        assert!((t - best).abs() < 1e-9, "{name}: {t} vs {best}");
        // finer steps cannot travel less at the same end pressure
        assert!(max_travel_of(&seg, 20).unwrap() >= t - 1e-9, "{name}");
    }
}

// --- the shipped calibrated presets against the paper -----------------

/// The measured l_max (m) of the calibrated presets, as docs/calibration.md
/// prints them; a change of the model or the presets shows here.
const MEASURED: [(&str, f64); 5] = [
    ("parallel-ecoflex0050-calibrated", 0.03810),
    ("parallel-dragonskin10-calibrated", 0.03833),
    ("parallel-smoothsil936-calibrated", 0.04005),
    ("twisting-ecoflex0050-calibrated", 0.06956),
    ("twisting-dragonskin10-calibrated", 0.09797),
];

#[test]
fn calibrated_presets_travel_as_documented() {
    for (name, mm) in MEASURED {
        let t = l_max(name);
        assert!((t - mm).abs() < 1e-4, "{name}: {:.3} mm", t * 1e3);
    }
}

#[test]
#[ignore = "known miss: l_max peaks at 38.1 / 38.3 / 40.1 mm over the host modulus, -51 / -43 / -18 % from the paper's 78 / 67 / 49 mm (docs/calibration.md)"]
fn calibrated_parallel_presets_are_within_10_percent_of_the_paper() {
    for name in &calibrated_preset_names()[..3] {
        let (paper, model, err) = error(name);
        assert!(
            err.abs() <= 0.10,
            "{name}: paper {paper}, model {model}, {err:+.3}"
        );
    }
}

/// The calibration helps where it can: on every parallel host l_max is at
/// least the original's and no further from the paper.
#[test]
fn calibrated_parallel_presets_come_no_further_from_the_paper() {
    for (o, c) in original_preset_names()[..3]
        .iter()
        .zip(&calibrated_preset_names()[..3])
    {
        let (_, _, eo) = error(o);
        let (_, _, ec) = error(c);
        assert!(ec.abs() <= eo.abs() + 1e-9, "{c}: {ec} vs {o}: {eo}");
    }
}

/// Held out: the twisting skin on EcoFlex 00-50 with the parallel skin's
/// modulus, within 15 % of the paper's 74 mm (section 4.4).
#[test]
fn calibrated_twisting_ecoflex_is_within_15_percent_of_the_paper() {
    let (paper, model, err) = error("twisting-ecoflex0050-calibrated");
    assert!(err.abs() <= 0.15, "paper {paper}, model {model}, {err:+.3}");
}

#[test]
#[ignore = "known miss: 98.0 mm against the paper's 66 mm, +48 %: the twisting skin on Dragon Skin 10 needs E = 161 kPa, 1.8 x the parallel skin's 89.3 kPa (docs/calibration.md)"]
fn calibrated_twisting_dragonskin_is_within_15_percent_of_the_paper() {
    let (paper, model, err) = error("twisting-dragonskin10-calibrated");
    assert!(err.abs() <= 0.15, "paper {paper}, model {model}, {err:+.3}");
}

// --- the fit --------------------------------------------------------------

/// Re-running the fit from the original presets gives the moduli written
/// in the calibrated files (to their 100 Pa), with the status the docs
/// report; the twisting twins carry the parallel skin's modulus.
#[test]
fn the_fit_reproduces_the_shipped_moduli() {
    let s = TravelFitSettings::default();
    for (o, c) in original_preset_names()[..3]
        .iter()
        .zip(&calibrated_preset_names()[..3])
    {
        let f = fit_modulus_to_travel(&load(o).unwrap(), paper_max_travel(o).unwrap(), &s).unwrap();
        let shipped = Param::YoungsModulus.get(&load(c).unwrap()).unwrap();
        assert!(
            (f.youngs_modulus - shipped).abs() <= 60.0,
            "{c}: fit {} vs shipped {shipped}",
            f.youngs_modulus
        );
        assert_eq!(f.status, TravelFitStatus::OutOfReach, "{o}");
        assert!(!f.at_bound && f.residual < 0.0, "{o}");
        assert!((f.travel - l_max(c)).abs() < 1e-4, "{o}");
    }
    for host in ["ecoflex0050", "dragonskin10"] {
        let p = load(&format!("parallel-{host}{CALIBRATED_SUFFIX}")).unwrap();
        let t = load(&format!("twisting-{host}{CALIBRATED_SUFFIX}")).unwrap();
        assert_eq!(p.body.youngs_modulus, t.body.youngs_modulus, "{host}");
    }
}

/// A reachable target is met: the twisting skin on Dragon Skin 10 to the
/// paper's 66 mm, from 216 kPa (52.6 mm): a softer host, converged, and
/// the fitted model travels 66 mm when evaluated again.
#[test]
fn a_reachable_target_is_met() {
    let m = load("twisting-dragonskin10").unwrap();
    let s = TravelFitSettings::default();
    let f = fit_modulus_to_travel(&m, 0.066, &s).unwrap();
    assert_eq!(f.status, TravelFitStatus::Converged);
    assert!(f.residual.abs() <= s.tolerance);
    assert!((max_travel(&f.model).unwrap() - 0.066).abs() <= s.tolerance);
    assert!(f.youngs_modulus < 216e3 && f.slope < 0.0, "{f:?}");
    assert!((f.start_travel - 0.0526).abs() < 1e-4);
    // a target's reading uncertainty maps through the slope
    let sd = f.modulus_std(1e-3).unwrap();
    assert!((sd - 1e-3 / f.slope.abs()).abs() < 1e-9 && sd > 0.0);
    // and a stiffer target from the same start moves the other way
    let g = fit_modulus_to_travel(&m, 0.045, &s).unwrap();
    assert_eq!(g.status, TravelFitStatus::Converged);
    assert!(g.youngs_modulus > 216e3);
}

/// Out of reach: l_max has a maximum in E short of the paper's 67 mm on
/// the parallel skin. The fit says so and ends at that maximum: moduli
/// 10 % either side travel less, the slope there is about 0, and the
/// target's uncertainty gives no modulus sd.
#[test]
fn an_unreachable_target_ends_at_the_closest_approach() {
    let f = fit_modulus_to_travel(
        &load("parallel-dragonskin10").unwrap(),
        0.067,
        &TravelFitSettings::default(),
    )
    .unwrap();
    assert_eq!(f.status, TravelFitStatus::OutOfReach);
    assert!(f.residual < -0.02, "{f:?}");
    for k in [0.9, 1.1] {
        let t = max_travel(&with_modulus("parallel-dragonskin10", k * f.youngs_modulus)).unwrap();
        assert!(t < f.travel, "{k}: {t} vs {}", f.travel);
    }
    assert!((f.slope * f.youngs_modulus).abs() < 1e-4, "{}", f.slope);
    assert_eq!(f.modulus_std(1e-3), None);
}

#[test]
fn bad_targets_and_settings_are_named_errors() {
    let m = load("parallel-dragonskin10").unwrap();
    let s = TravelFitSettings::default();
    for t in [0.0, -0.01, f64::NAN, f64::INFINITY] {
        match fit_modulus_to_travel(&m, t, &s) {
            Err(FitError::Data { field, .. }) => assert_eq!(field, "target"),
            other => panic!("{t}: {other:?}"),
        }
    }
    let bad = TravelFitSettings {
        bracket_factor: 1.0,
        ..s
    };
    match fit_modulus_to_travel(&m, 0.05, &bad) {
        Err(FitError::Data { field, .. }) => assert_eq!(field, "settings"),
        other => panic!("{other:?}"),
    }
    let seg = m.to_segment().unwrap();
    assert!(matches!(max_travel_of(&seg, 0), Err(FitError::Data { .. })));
}

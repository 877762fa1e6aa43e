//! Material fits (issue 8, "Fitting"): recovery of known constants from
//! synthetic curves, the refit of seed 001's Dragon Skin constants, the
//! Drucker check, extrapolation warnings and bad inputs.

use proptest::prelude::*;
use softskin_core::materials::{
    Hyperelastic, Material, Mode, MooneyRivlin, NeoHookean, Ogden, OgdenConvention, Yeoh,
};
use softskin_fit::material_fit::{
    drucker_check, fit, fit_curves, Curve, FitResult, FitSettings, Law, MaterialFitError,
};
use std::time::Instant;

fn linspace(a: f64, b: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|k| a + (b - a) * k as f64 / (n - 1) as f64)
        .collect()
}

/// A noise-free curve of `m` in `mode` at `n` stretches from `a` to `b`.
fn curve(m: &Material, mode: Mode, a: f64, b: f64, n: usize) -> Curve {
    let l = linspace(a, b, n);
    let p = l
        .iter()
        .map(|&x| m.nominal_stress(mode, x).unwrap())
        .collect();
    Curve::new(mode, l, p)
}

/// Uniaxial 0.7-3, equibiaxial 1-2, planar 0.8-2.5, 25 points each.
fn three_modes(m: &Material) -> Vec<Curve> {
    vec![
        curve(m, Mode::Uniaxial, 0.7, 3.0, 25),
        curve(m, Mode::Equibiaxial, 1.0, 2.0, 25),
        curve(m, Mode::Planar, 0.8, 2.5, 25),
    ]
}

/// The curves with seeded Gaussian noise of standard deviation `sigma`
/// (Pa), which the curves declare.
fn noisy(curves: &[Curve], sigma: f64, seed: u64) -> Vec<Curve> {
    let mut g = softskin_core::random::SplitMix64::new(seed);
    curves
        .iter()
        .map(|c| {
            let p = c.stress.iter().map(|y| y + sigma * g.normal()).collect();
            Curve::new(c.mode, c.stretch.clone(), p).with_sigma(sigma)
        })
        .collect()
}

fn values(m: &Material) -> Vec<f64> {
    match *m {
        Material::NeoHookean(l) => vec![l.mu],
        Material::MooneyRivlin(l) => vec![l.c10, l.c01],
        Material::Yeoh(l) => vec![l.c1, l.c2, l.c3],
        Material::Ogden(l) => {
            let n = l.terms;
            l.mu[..n].iter().chain(&l.alpha[..n]).copied().collect()
        }
        Material::SensorLaw(_) => vec![],
    }
}

fn cases() -> Vec<(Law, Material)> {
    vec![
        (Law::NeoHookean, NeoHookean::new(120e3).unwrap().into()),
        (
            Law::MooneyRivlin,
            MooneyRivlin::new(40e3, 8e3).unwrap().into(),
        ),
        (Law::Yeoh, Yeoh::new(36e3, 250.0, 23.0).unwrap().into()),
        (
            Law::Ogden {
                terms: 1,
                convention: OgdenConvention::Classic,
            },
            Ogden::new(&[60e3], &[3.3], OgdenConvention::Classic)
                .unwrap()
                .into(),
        ),
        (
            Law::Ogden {
                terms: 2,
                convention: OgdenConvention::Classic,
            },
            Ogden::new(&[-2e3, 30e3], &[-2.4, 1.7], OgdenConvention::Classic)
                .unwrap()
                .into(),
        ),
        (
            Law::Ogden {
                terms: 2,
                convention: OgdenConvention::Abaqus,
            },
            Ogden::new(&[25e3, 1.5e3], &[1.3, 5.0], OgdenConvention::Abaqus)
                .unwrap()
                .into(),
        ),
    ]
}

fn assert_recovers(r: &FitResult, truth: &[f64], rel: f64, scale: f64) {
    let got = r.values();
    assert_eq!(got.len(), truth.len());
    for (j, (g, t)) in got.iter().zip(truth).enumerate() {
        assert!(
            (g - t).abs() <= rel * t.abs().max(scale),
            "{}: got {g}, expected {t} ({:?})",
            r.parameters[j].name,
            r.solver
        );
    }
}

#[test]
fn recovers_every_law_from_noise_free_curves() {
    for (law, m) in cases() {
        let t0 = Instant::now();
        let r = fit_curves(law, &three_modes(&m)).unwrap();
        let dt = t0.elapsed();
        eprintln!(
            "{law:?}: {} iterations, {} starts, cost {:e}, {:.2} ms",
            r.solver.iterations,
            r.solver.starts,
            r.solver.cost,
            dt.as_secs_f64() * 1e3
        );
        assert!(r.solver.converged, "{law:?}: {:?}", r.solver);
        let truth = values(&m);
        // exponents are O(1), moduli O(1e4): each to 1e-8 of itself
        assert_recovers(&r, &truth, 1e-8, 0.0);
        assert!(r.rms < 1e-6, "{law:?} rms {}", r.rms);
        assert!(r.r2 > 1.0 - 1e-12);
        assert!(r.drucker.stable, "{law:?} {:?}", r.drucker);
        assert_eq!(r.material.law(), m.law());
        assert!(r.inadmissible.is_none());
        // the fitted material reproduces the data
        for mode in Mode::ALL {
            let (a, b) = (
                m.nominal_stress(mode, 1.6).unwrap(),
                r.material.nominal_stress(mode, 1.6).unwrap(),
            );
            assert!((a - b).abs() <= 1e-7 * a.abs());
        }
        assert!(r.warnings.is_empty(), "{law:?}: {:?}", r.warnings);
    }
}

#[test]
fn noisy_fits_land_within_three_sigma_of_the_truth() {
    for (law, m) in cases() {
        let clean = three_modes(&m);
        let scale = clean[0].stress.iter().fold(0.0f64, |a, y| a.max(y.abs()));
        let sigma = 0.01 * scale;
        for seed in [1u64, 2, 3] {
            let r = fit_curves(law, &noisy(&clean, sigma, seed)).unwrap();
            assert!(r.solver.converged, "{law:?} seed {seed}: {:?}", r.solver);
            assert!(r.sigma_given);
            for (q, t) in r.parameters.iter().zip(values(&m)) {
                assert!(q.std > 0.0 && q.std.is_finite(), "{}", q.name);
                assert!(
                    (q.value - t).abs() <= 3.0 * q.std,
                    "{law:?} seed {seed}: {} = {} +- {}, truth {t}",
                    q.name,
                    q.value,
                    q.std
                );
            }
            // reduced chi-square near 1 (75 points)
            assert!(
                (r.residual_variance - 1.0).abs() < 0.5,
                "{}",
                r.residual_variance
            );
            assert!((r.rms / sigma - 1.0).abs() < 0.3);
        }
    }
}

#[test]
fn reported_std_matches_the_scatter_of_repeated_fits() {
    // Monte Carlo: 200 noisy Yeoh uniaxial refits; the empirical std of
    // each constant agrees with the reported one (without sigma, so that
    // the residual-variance scaling is tested too).
    let m: Material = Yeoh::new(36e3, 250.0, 23.0).unwrap().into();
    let clean = vec![curve(&m, Mode::Uniaxial, 1.0, 3.0, 40)];
    let sigma = 200.0;
    let k = 200;
    let mut est = vec![Vec::new(); 3];
    let mut reported = [0.0; 3];
    for seed in 0..k {
        let c: Vec<Curve> = noisy(&clean, sigma, 1000 + seed)
            .into_iter()
            .map(|c| Curve::new(c.mode, c.stretch, c.stress))
            .collect();
        let r = fit_curves(Law::Yeoh, &c).unwrap();
        assert!(!r.sigma_given);
        for j in 0..3 {
            est[j].push(r.parameters[j].value);
            reported[j] += r.parameters[j].std / k as f64;
        }
        let var = r.residual_variance;
        assert!(var > 0.3 * sigma * sigma && var < 2.0 * sigma * sigma);
    }
    for j in 0..3 {
        let mean = est[j].iter().sum::<f64>() / k as f64;
        let sd = (est[j].iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (k - 1) as f64).sqrt();
        assert!(
            (sd / reported[j] - 1.0).abs() < 0.2,
            "parameter {j}: scatter {sd}, reported {}",
            reported[j]
        );
    }
}

/// Seed 001 Table 2 from the fixture (kPa), independently of the presets.
fn table2() -> Vec<(String, [f64; 3])> {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../fixtures/paper/seed001_table2_yeoh_constants.csv"
    );
    let text = std::fs::read_to_string(path).unwrap();
    text.lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with("material"))
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            let c = |i: usize| f[i].trim().parse::<f64>().unwrap_or(0.0) * 1e3;
            (f[0].to_string(), [c(2), c(3), c(4)])
        })
        .collect()
}

#[test]
fn refits_seed_001_dragon_skin_constants_from_their_curves() {
    let rows = table2();
    assert_eq!(rows.len(), 2);
    for (name, c) in rows {
        let m: Material = Yeoh::new(c[0], c[1], c[2]).unwrap().into();
        let preset = if name.contains("10") {
            "dragonskin10"
        } else {
            "dragonskin30"
        };
        assert_eq!(values(&Material::preset(preset).unwrap()), c.to_vec());
        // (a) the seed's own strain range: its largest reported strains are
        // 0.565 (Dragon Skin 10) and 0.204 (Dragon Skin 30); (b) the
        // presets' stretch range up to 2
        let seed_max = if preset == "dragonskin10" {
            1.565
        } else {
            1.204
        };
        for top in [seed_max, 2.0] {
            let r = fit_curves(Law::Yeoh, &[curve(&m, Mode::Uniaxial, 1.0, top, 50)]).unwrap();
            assert!(r.solver.converged);
            // to 1e-8 of C1 (C3 of Dragon Skin 30 is 0)
            assert_recovers(&r, &c, 1e-8, c[0]);
            assert!(r.drucker.stable);
            eprintln!(
                "{name} 1..{top}: C = {:?} Pa, std {:?}",
                r.values(),
                r.std()
            );
        }
        // with 0.5 % noise over the seed's range, C1 stays within 3 sigma
        let clean = [curve(&m, Mode::Uniaxial, 1.0, seed_max, 50)];
        let sigma = 0.005 * clean[0].stress.last().unwrap();
        let r = fit_curves(Law::Yeoh, &noisy(&clean, sigma, 7)).unwrap();
        let c1 = &r.parameters[0];
        assert!((c1.value - c[0]).abs() <= 3.0 * c1.std && c1.std < 0.01 * c[0]);
    }
}

#[test]
fn drucker_check_flags_an_unstable_fit() {
    // Yeoh with a negative C2: W1 = C1 + 2 C2 x + 3 C3 x^2 < 0 at large x
    let m: Material = Yeoh::new(10e3, -1e3, 10.0).unwrap().into();
    let r = fit_curves(Law::Yeoh, &[curve(&m, Mode::Uniaxial, 1.0, 3.0, 60)]).unwrap();
    assert_recovers(&r, &values(&m), 1e-8, 0.0);
    assert!(!r.drucker.stable);
    let u = r.drucker.first_unstable().unwrap();
    assert!(u.tangent <= 0.0 && u.stretch > 1.0 && u.stretch <= 3.0);
    // independently: the tangent is positive just inside the reported point
    let step = (r.drucker.range[1] - r.drucker.range[0]) / (r.drucker.points_per_mode - 1) as f64;
    assert!(m.tangent(u.mode, u.stretch).unwrap() <= 0.0);
    assert!(m.tangent(u.mode, u.stretch - step).unwrap() > 0.0);
    assert!(r.warnings.iter().any(|w| w.contains("Drucker unstable")));
    // an Ogden set with mixed signs and a bad exponent, fitted uniaxially
    let o: Material = Ogden::new(&[40e3, -8e3], &[1.0, 3.0], OgdenConvention::Classic)
        .unwrap()
        .into();
    let d = drucker_check(&o, [1.0, 3.0], 301).unwrap();
    assert!(!d.stable);
    let law = Law::Ogden {
        terms: 2,
        convention: OgdenConvention::Classic,
    };
    let r = fit_curves(law, &three_modes(&o)).unwrap();
    assert!(!r.drucker.stable, "{:?}", r.values());
    // the seed's constants are stable well beyond the data
    let ds10 = Material::preset("dragonskin10").unwrap();
    assert!(drucker_check(&ds10, [0.2, 8.0], 1000).unwrap().stable);
}

#[test]
fn extrapolation_warnings_outside_the_fitted_range_only() {
    let m = Material::preset("dragonskin10").unwrap();
    let r = fit_curves(Law::Yeoh, &[curve(&m, Mode::Uniaxial, 1.1, 2.0, 30)]).unwrap();
    for l in [1.0, 1.05, 1.5, 2.0] {
        assert_eq!(r.extrapolation_warning(Mode::Uniaxial, l), None, "{l}");
        assert!(r.check_range(Mode::Uniaxial, l).is_ok());
    }
    for l in [0.9, 2.01, 4.0] {
        let w = r.extrapolation_warning(Mode::Uniaxial, l).unwrap();
        assert!(w.contains("extrapolation") && w.contains("uniaxial"), "{w}");
        assert!(matches!(
            r.check_range(Mode::Uniaxial, l),
            Err(MaterialFitError::Extrapolation {
                mode: "uniaxial",
                ..
            })
        ));
    }
    assert!(matches!(
        r.check_range(Mode::Equibiaxial, 1.2),
        Err(MaterialFitError::UnfittedMode {
            mode: "equibiaxial"
        })
    ));
    let (p, w) = r.stress(Mode::Uniaxial, 1.5).unwrap();
    assert!((p - m.uniaxial(1.5).unwrap()).abs() < 1e-6 * p && w.is_none());
    let (_, w) = r.stress(Mode::Uniaxial, 3.0).unwrap();
    assert!(w.is_some());
    // the fit itself says which modes were not fitted
    assert!(r.warnings.iter().any(|w| w.contains("no planar curve")));
    assert!(r
        .warnings
        .iter()
        .any(|w| w.contains("no equibiaxial curve")));
    assert!(!r.warnings.iter().any(|w| w.contains("no uniaxial curve")));
}

#[test]
fn solver_reports_non_convergence_honestly() {
    let o: Material = Ogden::new(&[30e3, -2e3], &[1.7, -2.4], OgdenConvention::Classic)
        .unwrap()
        .into();
    let law = Law::Ogden {
        terms: 2,
        convention: OgdenConvention::Classic,
    };
    let settings = FitSettings {
        max_iters: 1,
        ogden_starts: 1,
        ..FitSettings::default()
    };
    let r = fit(law, &three_modes(&o), &settings).unwrap();
    assert_eq!(r.solver.iterations, 1);
    assert!(!r.solver.converged, "{:?}", r.solver);
    assert!(r.warnings.iter().any(|w| w.contains("did not converge")));
    let full = fit_curves(law, &three_modes(&o)).unwrap();
    assert!(full.solver.converged && full.solver.cost < r.solver.cost);
}

#[test]
fn bad_inputs_are_typed_errors_naming_the_field() {
    let m = Material::preset("dragonskin10").unwrap();
    let good = curve(&m, Mode::Uniaxial, 1.0, 2.0, 10);
    let field = |e: MaterialFitError| match e {
        MaterialFitError::Empty { field }
        | MaterialFitError::LengthMismatch { field, .. }
        | MaterialFitError::NotFinite { field, .. }
        | MaterialFitError::NotPositive { field, .. }
        | MaterialFitError::TooFewPoints { field, .. }
        | MaterialFitError::MixedSigma { field, .. }
        | MaterialFitError::NoLoad { field }
        | MaterialFitError::BadSetting { field, .. }
        | MaterialFitError::NotIdentifiable { field, .. } => field,
        other => panic!("unexpected {other:?}"),
    };
    let err = |curves: &[Curve]| field(fit_curves(Law::Yeoh, curves).unwrap_err());
    assert_eq!(err(&[]), "curves");
    assert_eq!(
        err(&[good.clone(), Curve::new(Mode::Planar, vec![], vec![])]),
        "curves[1].stretch"
    );
    let mut c = good.clone();
    c.stress.pop();
    assert_eq!(err(&[c]), "curves[0].stress");
    let mut c = good.clone();
    c.stress[3] = f64::NAN;
    assert_eq!(err(&[c]), "curves[0].stress[3]");
    for bad in [0.0, -1.0, f64::INFINITY, f64::NAN] {
        let mut c = good.clone();
        c.stretch[2] = bad;
        assert_eq!(err(&[good.clone(), c]), "curves[1].stretch[2]");
    }
    let c = curve(&m, Mode::Uniaxial, 1.1, 2.0, 3);
    assert!(matches!(
        fit_curves(Law::Yeoh, &[c]),
        Err(MaterialFitError::TooFewPoints {
            points: 3,
            parameters: 3,
            needed: 4,
            ..
        })
    ));
    assert_eq!(
        err(&[good.clone(), good.clone().with_sigma(10.0)]),
        "curves.sigma"
    );
    assert_eq!(err(&[good.clone().with_sigma(0.0)]), "curves[0].sigma[0]");
    assert_eq!(
        err(&[good.clone().with_sigmas(vec![1.0; 4])]),
        "curves[0].sigma"
    );
    assert_eq!(
        err(&[Curve::new(Mode::Uniaxial, vec![1.0; 6], vec![0.0; 6])]),
        "curves.stress"
    );
    // an overflowing stretch is an error, not a hang or a NaN fit
    let mut c = good.clone();
    c.stretch[9] = 1e200;
    assert_eq!(err(&[c]), "yeoh.c1, yeoh.c2, yeoh.c3");
    // four points at one stretch cannot separate C1, C2, C3
    let same = Curve::new(
        Mode::Uniaxial,
        vec![1.5; 4],
        vec![m.uniaxial(1.5).unwrap(); 4],
    );
    assert_eq!(err(&[same]), "yeoh.c1, yeoh.c2, yeoh.c3");
    for terms in [0, 5] {
        let law = Law::Ogden {
            terms,
            convention: OgdenConvention::Classic,
        };
        assert_eq!(
            field(fit_curves(law, std::slice::from_ref(&good)).unwrap_err()),
            "law.terms"
        );
    }
    let bad = FitSettings {
        step_tolerance: f64::NAN,
        ..FitSettings::default()
    };
    assert_eq!(
        field(fit(Law::Yeoh, std::slice::from_ref(&good), &bad).unwrap_err()),
        "settings.step_tolerance"
    );
    let r = fit_curves(Law::Yeoh, &[good]).unwrap();
    assert!(matches!(
        r.check_range(Mode::Uniaxial, -1.0),
        Err(MaterialFitError::NotPositive { .. })
    ));
    assert!(matches!(
        drucker_check(&m, [0.0, 2.0], 10),
        Err(MaterialFitError::NotPositive { .. })
    ));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn yeoh_round_trip(c1 in 1e3f64..3e5, c2 in -0.05f64..0.2, c3 in 0.0f64..0.02) {
        // C2, C3 as fractions of C1
        let m: Material = Yeoh::new(c1, c2 * c1, c3 * c1).unwrap().into();
        let r = fit_curves(Law::Yeoh, &[curve(&m, Mode::Uniaxial, 0.8, 2.5, 30)]).unwrap();
        for (g, t) in r.values().iter().zip(values(&m)) {
            prop_assert!((g - t).abs() <= 1e-8 * c1);
        }
    }

    #[test]
    fn ogden_one_term_round_trip(mu in 1e3f64..1e5, alpha in prop_oneof![-6.0f64..-0.5, 0.5f64..8.0]) {
        // stable sets: mu alpha > 0
        let mu = mu * alpha.signum();
        let m: Material = Ogden::new(&[mu], &[alpha], OgdenConvention::Classic).unwrap().into();
        let law = Law::Ogden { terms: 1, convention: OgdenConvention::Classic };
        let r = fit_curves(law, &[curve(&m, Mode::Uniaxial, 0.8, 2.5, 30)]).unwrap();
        prop_assert!(r.solver.converged, "{:?}", r.solver);
        let v = r.values();
        prop_assert!((v[0] - mu).abs() <= 1e-8 * mu.abs(), "{v:?}");
        prop_assert!((v[1] - alpha).abs() <= 1e-8 * alpha.abs(), "{v:?}");
    }
}

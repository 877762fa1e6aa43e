//! Seed 002 section IV.C: calibration on synthetic measurements.
use softskin_core::random::SplitMix64;
use softskin_wren::calibrate::{
    calibrate, errors, synthesize, Measured, ShellCalibrationSettings, MAX_RESIDUALS,
};
use softskin_wren::chamber::Materials;
use softskin_wren::identify::{DPHI_Z, DU_Z, XI_NAMES};
use softskin_wren::measure::{paper_calibration, paper_verification, MeasuredActuator};
use softskin_wren::shell::ShellSettings;

/// E_tb +25 %, G_tb +30 % (and E_vw +10 %, below the measurements'
/// resolution) off Table I.
fn truth() -> Materials {
    Materials {
        e_tb: 1.25e6,
        g_tb: 0.43e6,
        e_vw: 1.1 * 1830e6,
        ..Materials::TABLE1
    }
}

/// Noise at the paper's accuracies (20 um, 0.5 deg, as standard
/// deviations) on C1-C3: E_tb and G_tb are fitted and recovered within 3
/// of their predicted standard deviations, for several noise seeds; the
/// other four are reported unidentifiable and left at nominal; the
/// verification predictions (V1-V7) move towards the truth.
#[test]
fn synthetic_calibration_recovers_e_tb_and_g_tb() {
    let s = ShellSettings::default();
    let settings = ShellCalibrationSettings::default();
    let clean_ver = synthesize(&paper_verification(), &truth(), &s, 0.0, 0.0, 0).unwrap();
    let mut z_max: f64 = 0.0;
    for seed in [1u64, 2, 3] {
        let meas = synthesize(&paper_calibration(), &truth(), &s, DU_Z, DPHI_Z, seed).unwrap();
        let c = calibrate(&meas, &Materials::TABLE1, &settings).unwrap();
        assert!(c.converged(), "{:?}", c.report);
        assert!(
            c.report.final_cost < 0.1 * c.report.initial_cost,
            "{:?}",
            c.report
        );
        assert_eq!(c.residuals, 32);
        assert_eq!(c.fitted, [false, true, false, true, false, false]);
        assert!(
            c.reduced_chi2 > 0.3 && c.reduced_chi2 < 2.5,
            "{}",
            c.reduced_chi2
        );
        let (est, tr, nom) = (
            c.estimate.to_array(),
            truth().to_array(),
            Materials::TABLE1.to_array(),
        );
        for j in 0..6 {
            if c.fitted[j] {
                let z = (est[j] - tr[j]) / c.std_dev[j];
                eprintln!(
                    "seed {seed}: {} = {:.4e} +- {:.2e} (truth {:.4e}, z = {z:.2})",
                    XI_NAMES[j], est[j], c.std_dev[j], tr[j]
                );
                assert!(z.abs() < 3.0, "{} z = {z}", XI_NAMES[j]);
                // the uncertainty is small against the offset it corrects
                assert!(c.std_dev[j] < 0.1 * (tr[j] - nom[j]).abs());
                z_max = z_max.max(z.abs());
            } else {
                assert_eq!(est[j], nom[j], "{} must stay nominal", XI_NAMES[j]);
                assert!(c.std_dev[j].is_nan());
                assert!(c.covariance[j].iter().all(|&x| x == 0.0));
            }
        }
        let cov = c.covariance;
        assert!(cov[1][3] == cov[3][1] && cov[1][1] > 0.0 && cov[3][3] > 0.0);
        assert!(cov[1][3] * cov[1][3] < cov[1][1] * cov[3][3]);

        let before = errors(&clean_ver, &Materials::TABLE1, &s).unwrap();
        let after = errors(&clean_ver, &c.estimate, &s).unwrap();
        for (b, a) in before.iter().zip(&after) {
            assert!(
                a.rms_phi_z < 0.5 * b.rms_phi_z,
                "{}: {b:?} -> {a:?}",
                b.name
            );
            assert!(a.rms_u_z < b.rms_u_z, "{}: {b:?} -> {a:?}", b.name);
        }
    }
    eprintln!("largest |z| = {z_max:.2}");
}

/// Without noise the fit is exact and the cost falls to ~0.
#[test]
fn noiseless_calibration_is_exact() {
    let s = ShellSettings::default();
    let meas = synthesize(&paper_calibration()[..1], &truth(), &s, 0.0, 0.0, 0).unwrap();
    let c = calibrate(
        &meas,
        &Materials::TABLE1,
        &ShellCalibrationSettings::default(),
    )
    .unwrap();
    assert!(c.converged(), "{:?}", c.report);
    // E_vw is 10 % off in the truth and not fitted: a residual misfit far
    // below one accuracy unit remains
    assert!(c.report.final_cost < 0.05, "{:?}", c.report);
    assert!((c.estimate.e_tb / 1.25e6 - 1.0).abs() < 0.01);
    assert!((c.estimate.g_tb / 0.43e6 - 1.0).abs() < 0.01);
}

#[test]
fn rng_is_deterministic_and_standard_normal() {
    let mut a = SplitMix64::new(42);
    let mut b = SplitMix64::new(42);
    let xs: Vec<f64> = (0..20000).map(|_| a.normal()).collect();
    assert!(xs
        .iter()
        .zip((0..20000).map(|_| b.normal()))
        .all(|(x, y)| *x == y));
    let n = xs.len() as f64;
    let mean = xs.iter().sum::<f64>() / n;
    let var = xs.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / n;
    assert!(
        mean.abs() < 0.03 && (var - 1.0).abs() < 0.05,
        "{mean} {var}"
    );
}

#[test]
fn bad_measurements_are_rejected() {
    let cs = ShellCalibrationSettings::default();
    let m = Materials::TABLE1;
    let e = calibrate(&[], &m, &cs).unwrap_err();
    assert!(e.to_string().contains("measured"), "{e}");
    let a = MeasuredActuator::from_table("C1", 3.0, 70.0, 1.0, 2.5, 10, &[0.5, 0.6]);
    let short = Measured {
        actuator: a.clone(),
        values: vec![0.0; 3],
    };
    let e = calibrate(&[short], &m, &cs).unwrap_err();
    assert!(e.to_string().contains("measured.values"), "{e}");
    let nan = Measured {
        actuator: a.clone(),
        values: vec![0.0, f64::NAN, 0.0, 0.0],
    };
    assert!(calibrate(&[nan], &m, &cs).is_err());
    let many = Measured {
        actuator: MeasuredActuator {
            pressures: vec![1e4; MAX_RESIDUALS],
            ..a
        },
        values: vec![0.0; 2 * MAX_RESIDUALS],
    };
    let e = calibrate(&[many], &m, &cs).unwrap_err();
    assert!(e.to_string().contains("MAX_RESIDUALS"), "{e}");
    let e = synthesize(
        &paper_calibration(),
        &m,
        &ShellSettings::default(),
        -1.0,
        0.0,
        0,
    )
    .unwrap_err();
    assert!(e.to_string().contains("noise_u_z"), "{e}");
}

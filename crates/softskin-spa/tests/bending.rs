//! The reduced-order bending model's limits, physics signs and bad inputs.

use proptest::prelude::*;
use softskin_core::materials::{Hyperelastic, Material, NeoHookean, Yeoh};
use softskin_spa::bending::pressure_moment;
use softskin_spa::{
    bend, linear_angle, sweep, BendingCalibration, BendingSettings, PneuNet, SpaError,
};

fn ds(name: &str) -> Material {
    Material::preset(name).unwrap()
}

const CALS: [BendingCalibration; 2] = [BendingCalibration::NONE, BendingCalibration::FEM];

#[test]
fn zero_pressure_gives_zero_bending() {
    let g = PneuNet::default();
    for cal in CALS {
        let b = bend(
            &g,
            &ds("dragonskin10"),
            0.0,
            &cal,
            &BendingSettings::default(),
        )
        .unwrap();
        assert_eq!(b.angle, 0.0);
        assert_eq!(b.tip_displacement, 0.0);
        assert_eq!(b.top_stress, 0.0);
        assert_eq!(b.iterations, 0);
    }
}

#[test]
fn balance_holds_and_is_reported() {
    let g = PneuNet::default();
    let s = BendingSettings::default();
    for p in [1e3, 10e3, 30e3] {
        let b = bend(&g, &ds("dragonskin10"), p, &BendingCalibration::FEM, &s).unwrap();
        assert!(b.residual <= s.rel_tol, "{b:?}");
        assert!(b.top_stress > 0.0 && b.top_strain > 0.0);
        assert!(((b.wall_moment - b.pressure_moment) / b.pressure_moment).abs() <= s.rel_tol);
        assert!(b.iterations >= 1 && b.iterations < 30, "{b:?}");
        assert_eq!(
            b.pressure_moment,
            pressure_moment(&g, p, &BendingCalibration::FEM)
        );
    }
}

#[test]
fn bends_toward_the_base_and_stiffer_material_bends_less() {
    let g = PneuNet::default();
    let s = BendingSettings::default();
    for p in [2e3, 15e3, 30e3] {
        let soft = bend(&g, &ds("dragonskin10"), p, &BendingCalibration::FEM, &s).unwrap();
        let stiff = bend(&g, &ds("dragonskin30"), p, &BendingCalibration::FEM, &s).unwrap();
        assert!(soft.angle > 0.0 && soft.tip[1] < 0.0, "{soft:?}");
        assert!(stiff.angle > 0.0 && stiff.angle < soft.angle);
        assert!(stiff.top_strain < soft.top_strain);
        assert!(stiff.tip_displacement < soft.tip_displacement);
    }
}

#[test]
fn reduces_to_the_linear_closed_form_at_small_pressure() {
    let g = PneuNet::default();
    let s = BendingSettings::default();
    for name in ["dragonskin10", "dragonskin30", "ecoflex0050"] {
        let m = ds(name);
        for cal in CALS {
            // 1 Pa: strains ~1e-5, the law is linear to ~1e-5
            let b = bend(&g, &m, 1.0, &cal, &s).unwrap();
            let lin = linear_angle(&g, &m, 1.0, &cal).unwrap();
            assert!(
                (b.angle / lin - 1.0).abs() < 1e-4,
                "{name}: {} vs {lin}",
                b.angle
            );
            // and departs from it at 30 kPa (large strain)
            let b = bend(&g, &m, 30e3, &cal, &s).unwrap();
            let lin = linear_angle(&g, &m, 30e3, &cal).unwrap();
            assert!(b.angle != lin);
        }
    }
}

#[test]
fn neo_hookean_root_against_a_plain_bisection() {
    // an independent computation: bisection on a midpoint-rule moment of
    // the closed-form neo-Hookean uniaxial stress mu (l - l^-2)
    let g = PneuNet::default();
    let mu = 72e3;
    let m = NeoHookean::new(mu).unwrap();
    let cal = BendingCalibration {
        pressure_factor: 0.8,
        strain_factor: 1.4,
    };
    let p = 20e3;
    let mp = cal.pressure_factor * p * g.cavity_area() * g.cavity_centroid();
    let moment = |k: f64| {
        let mut sum = 0.0;
        for (z0, z1, b) in g.wall_bands() {
            let n = 4000;
            let dz = (z1 - z0) / n as f64;
            for i in 0..n {
                let z = z0 + (i as f64 + 0.5) * dz;
                let l = 1.0 + cal.strain_factor * k * z;
                sum += b * mu * (l - 1.0 / (l * l)) * z * dz;
            }
        }
        sum
    };
    let (mut lo, mut hi) = (0.0, 1000.0);
    for _ in 0..80 {
        let mid = 0.5 * (lo + hi);
        if moment(mid) < mp {
            lo = mid
        } else {
            hi = mid
        }
    }
    let b = bend(&g, &m, p, &cal, &BendingSettings::default()).unwrap();
    assert!(
        (b.curvature / lo - 1.0).abs() < 1e-6,
        "{} vs {lo}",
        b.curvature
    );
    assert!((b.angle - lo * g.bending_length()).abs() < 1e-9);
}

#[test]
fn bad_inputs_are_typed_errors() {
    let g = PneuNet::default();
    let m = ds("dragonskin10");
    let s = BendingSettings::default();
    let c = BendingCalibration::FEM;
    for p in [-1.0, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            bend(&g, &m, p, &c, &s),
            Err(SpaError::Invalid {
                field: "pressure",
                ..
            })
        ));
    }
    let mut bad = g;
    bad.base = 0.0;
    assert!(matches!(
        bend(&bad, &m, 1e3, &c, &s),
        Err(SpaError::Invalid {
            field: "geometry.base",
            ..
        })
    ));
    let cal = BendingCalibration {
        pressure_factor: -1.0,
        strain_factor: 1.0,
    };
    assert!(matches!(
        bend(&g, &m, 1e3, &cal, &s),
        Err(SpaError::Invalid {
            field: "calibration.pressure_factor",
            ..
        })
    ));
    let cal = BendingCalibration {
        pressure_factor: 1.0,
        strain_factor: f64::NAN,
    };
    assert!(matches!(
        linear_angle(&g, &m, 1e3, &cal),
        Err(SpaError::Invalid {
            field: "calibration.strain_factor",
            ..
        })
    ));
    let st = BendingSettings { max_iter: 0, ..s };
    assert!(matches!(
        bend(&g, &m, 1e3, &c, &st),
        Err(SpaError::Invalid {
            field: "settings.max_iter",
            ..
        })
    ));
    let st = BendingSettings { rel_tol: 0.0, ..s };
    assert!(matches!(
        bend(&g, &m, 1e3, &c, &st),
        Err(SpaError::Invalid {
            field: "settings.rel_tol",
            ..
        })
    ));
    // a bad law is the material's own error
    let y = Yeoh {
        c1: -1.0,
        c2: 0.0,
        c3: 0.0,
    };
    assert!(matches!(
        bend(&g, &y, 1e3, &c, &s),
        Err(SpaError::Material(_))
    ));
    // a softening law (negative C2) loses stability at large stretch
    let y = Yeoh {
        c1: 36e3,
        c2: -100e3,
        c3: 0.0,
    };
    assert!(y.validate().is_ok());
    assert!(matches!(
        bend(&g, &y, 30e3, &c, &s),
        Err(SpaError::Unstable { .. } | SpaError::NoBracket { .. })
    ));
}

#[test]
fn iteration_limit_is_reported_not_hidden() {
    let g = PneuNet::default();
    let s = BendingSettings {
        max_iter: 1,
        rel_tol: 1e-15,
        ..BendingSettings::default()
    };
    match bend(&g, &ds("dragonskin10"), 30e3, &BendingCalibration::FEM, &s) {
        Err(SpaError::NotConverged {
            iterations,
            residual,
        }) => {
            assert_eq!(iterations, 1);
            assert!(residual > 1e-15);
        }
        other => panic!("expected NotConverged, got {other:?}"),
    }
    // a curvature cap below the root is a missing bracket
    let s = BendingSettings {
        max_curvature: 1e-3,
        ..BendingSettings::default()
    };
    assert!(matches!(
        bend(&g, &ds("dragonskin10"), 30e3, &BendingCalibration::FEM, &s),
        Err(SpaError::NoBracket { .. })
    ));
}

proptest! {
    #[test]
    fn monotone_in_pressure(p0 in 0.0..40e3f64, dp in 1.0..10e3f64) {
        let g = PneuNet::default();
        let m = ds("dragonskin10");
        let r = sweep(&g, &m, &[p0, p0 + dp], &BendingCalibration::FEM, &BendingSettings::default()).unwrap();
        prop_assert!(r[1].angle > r[0].angle);
        prop_assert!(r[1].tip_displacement > r[0].tip_displacement);
        prop_assert!(r[1].top_strain > r[0].top_strain);
    }

    #[test]
    fn stiffer_yeoh_bends_less(c1 in 10e3..200e3f64, f in 1.05..5.0f64, p in 100.0..30e3f64) {
        let g = PneuNet::default();
        let soft = Yeoh::new(c1, 100.0, 10.0).unwrap();
        let stiff = Yeoh::new(c1 * f, 100.0 * f, 10.0 * f).unwrap();
        let s = BendingSettings::default();
        let a = bend(&g, &soft, p, &BendingCalibration::FEM, &s).unwrap();
        let b = bend(&g, &stiff, p, &BendingCalibration::FEM, &s).unwrap();
        prop_assert!(b.angle < a.angle);
    }
}

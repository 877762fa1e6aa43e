//! Seed 002 eqs. 1-4 and Fig. 3.
use softskin_wren::kinematics::{axial_displacement, branch_limit, fig3_family, Fig3Settings};
use softskin_wren::WrenError;
use std::f64::consts::PI;

const R: f64 = 0.012;
const L: f64 = 0.040;

#[test]
fn satisfies_eqs_1_to_3_and_printed_eq_4() {
    for deg in [5.0f64, 30.0, 55.0, 80.0, 89.0] {
        let th = deg.to_radians();
        let lb = L / th.sin();
        for phi_deg in [-40.0f64, -10.0, -1.0, 0.5, 3.0] {
            let phi = phi_deg.to_radians();
            let m = axial_displacement(phi, th, R, lb).unwrap();
            let (s, c) = th.sin_cos();
            assert!((m.lambda + 3.0 * m.f * m.f / (5.0 * lb)).abs() < 1e-15); // eq. 1
            assert!((m.f * s + m.lambda * c - R * phi).abs() < 1e-14); // eq. 2
            assert!((m.lambda * s - m.f * c - m.u_z).abs() < 1e-15); // eq. 3
                                                                     // eq. 4, + branch
            let eq4 = (6.0 * R * phi * s * c - 5.0 * lb * s) / (6.0 * c * c)
                + (5.0 * lb).sqrt() / (6.0 * c * c)
                    * (5.0 * lb * s * s - 12.0 * R * phi * c).sqrt();
            assert!(
                (eq4 - m.u_z).abs() < 1e-9 * lb,
                "{deg} {phi_deg}: {eq4} vs {}",
                m.u_z
            );
        }
    }
}

#[test]
fn starts_at_rest_with_slope_minus_r_cot_theta() {
    for deg in [5.0f64, 45.0, 85.0] {
        let th = deg.to_radians();
        let lb = L / th.sin();
        assert_eq!(axial_displacement(0.0, th, R, lb).unwrap().u_z, 0.0);
        let h = 1e-7;
        let slope = (axial_displacement(h, th, R, lb).unwrap().u_z
            - axial_displacement(-h, th, R, lb).unwrap().u_z)
            / (2.0 * h);
        let want = -R / th.tan();
        assert!((slope - want).abs() < 1e-6 * R, "{deg}: {slope} vs {want}");
    }
}

#[test]
fn axial_legs_give_the_parallel_stage_parabola() {
    // theta0 = 90 deg: f = R phi, u_z = lambda = -3 (R phi)^2 / (5 L_B)
    let phi = -0.5;
    let m = axial_displacement(phi, PI / 2.0, R, L).unwrap();
    let want = -3.0 * (R * phi).powi(2) / (5.0 * L);
    assert!((m.u_z - want).abs() < 1e-15, "{} vs {want}", m.u_z);
    assert!(m.u_z < 0.0);
}

#[test]
fn mirrored_legs_mirror_the_rotation() {
    for deg in [10.0f64, 40.0, 70.0] {
        let th = deg.to_radians();
        for phi in [-0.6, -0.1, 0.02] {
            let a = axial_displacement(phi, th, R, L).unwrap().u_z;
            let b = axial_displacement(-phi, PI - th, R, L).unwrap().u_z;
            assert!((a - b).abs() < 1e-15, "{a} vs {b}");
        }
    }
}

#[test]
fn branch_ends_where_eq_4_turns_imaginary() {
    let th = 30f64.to_radians();
    let lim = branch_limit(th, R, L);
    assert!(lim > 0.0);
    assert!(axial_displacement(0.999 * lim, th, R, L).is_ok());
    assert!(matches!(
        axial_displacement(1.001 * lim, th, R, L),
        Err(WrenError::BeyondBranch { .. })
    ));
}

#[test]
fn rejects_bad_inputs() {
    assert!(matches!(
        axial_displacement(0.1, 0.0, R, L),
        Err(WrenError::Invalid {
            field: "theta0",
            ..
        })
    ));
    assert!(matches!(
        axial_displacement(0.1, 1.0, -R, L),
        Err(WrenError::Invalid {
            field: "radius",
            ..
        })
    ));
    assert!(matches!(
        axial_displacement(f64::NAN, 1.0, R, L),
        Err(WrenError::Invalid { field: "phi_z", .. })
    ));
    let bad = Fig3Settings {
        points: 1,
        ..Default::default()
    };
    assert!(fig3_family(&bad).is_err());
}

#[test]
fn fig3_family_fans_out_from_translation_to_rotation() {
    let fam = fig3_family(&Fig3Settings::default()).unwrap();
    assert_eq!(fam.len(), 9);
    assert!((fam[0].theta0.to_degrees() - 5.0).abs() < 1e-12);
    assert!((fam[8].theta0.to_degrees() - 85.0).abs() < 1e-12);
    for c in &fam {
        assert_eq!(c.points.len(), 41);
        assert!((c.points[40].phi_z.to_degrees() + 40.0).abs() < 1e-12);
        assert!((c.beam_length - L / c.theta0.sin()).abs() < 1e-15);
    }
    // at -5 deg of rotation, the translation falls with theta0 (steep curves
    // for small angles, nearly flat -- pure rotation -- towards 90 deg)
    let k = 5;
    let u: Vec<f64> = fam.iter().map(|c| c.points[k].u_z).collect();
    for w in u.windows(2) {
        assert!(w[0] > w[1], "{u:?}");
    }
    assert!(u[0] > 0.010 && u[8].abs() < 0.0003, "{u:?}");
}

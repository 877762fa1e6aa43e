//! Seed 002 section IV.B: conditions (14) and (15).
use softskin_wren::accuracy::{
    condition14, condition15, dxi, Inaccuracies, Sampling, Workspace, DD, DP, TARGET_U_Z,
};
use softskin_wren::chamber::{Design, Materials};
use softskin_wren::measure::{bar_steps, paper_calibration, sensitivities, MeasuredActuator};
use softskin_wren::shell::ShellSettings;

fn small() -> Sampling {
    Sampling {
        theta0_levels: 4, // 40, 55, 70, 85 deg
        pressures: vec![0.5e5, 1e5],
        ..Sampling::default()
    }
}

/// Fig. 6's features: the admissible dE grows with theta0 (both rows), is
/// about zero or negative near theta0 = 40 deg, and the worst case over
/// the other parameters is the paper's corner (P = 1 bar, t0 = 3 mm,
/// t_vw = 1 mm, w_vw = 2.5 mm, n = 10) in the reduced workspace.
///
/// This holds for eqs. 9-10 as printed ([`ShellSettings::printed`], the
/// default); the consistent reading is `condition14_consistent_reading`
/// below.
#[test]
fn condition14_printed_reading_reproduces_fig6_features_and_worst_corner() {
    let c = condition14(
        &Workspace::table2(),
        &small(),
        &Materials::TABLE1,
        &Inaccuracies::default(),
        &ShellSettings::printed(),
    )
    .unwrap();
    assert_eq!(c.theta0.len(), 4);
    // n = 24 with w_vw = 5 mm overlaps: 4 of the 16 corners per theta0
    assert_eq!(c.skipped, 4 * 4 * 2);
    assert_eq!(c.evaluated, 4 * 12 * 2);
    let l = 2; // dnu = 0.1
    assert!((c.dnu[l] - 0.1).abs() < 1e-12);
    for k in 0..2 {
        let col: Vec<f64> = c.de_max[k].iter().map(|r| r[l]).collect();
        assert!(col.windows(2).all(|w| w[1] > w[0]), "row {k}: {col:?}");
        // and decreasing in dnu
        for row in &c.de_max[k] {
            assert!(row.windows(2).all(|w| w[1] <= w[0]), "{row:?}");
        }
    }
    assert!(
        c.de_max[0][0][l] < 5e6,
        "dE at 40 deg = {}",
        c.de_max[0][0][l]
    );
    assert!(
        c.de_max[0][3][l] > 100e6,
        "dE at 85 deg = {}",
        c.de_max[0][3][l]
    );
    for (i, w) in c.worst_per_theta0.iter().enumerate().skip(2) {
        let d = w.design;
        assert_eq!(w.pressure, 1e5, "theta0 #{i}");
        assert_eq!(
            (d.n, d.t0, d.t_vw, d.w_vw),
            (10, 3e-3, 1e-3, 2.5e-3),
            "theta0 #{i}"
        );
    }
    // the joint value is the smaller row; the reduced workspace's value is
    // the 70 deg one (the smallest of 70 and 85)
    let red = c.admissible_de_over(70f64.to_radians(), 85f64.to_radians());
    assert_eq!(red, c.de_max_joint[2][l].min(c.de_max_joint[3][l]));
    assert!(red > 10e6 && red < 200e6, "{red}");
}

/// The consistent reading ([`ShellSettings::consistent`]): translations of a few mm, quadratic
/// in `P`, so the pressure inaccuracy alone moves `u_z` by more than the
/// 0.3 mm target at large leg angles and the `u_z` row admits no `dE`
/// there (negative from 55 deg on). The `phi_z` row keeps Fig. 6's shape:
/// about zero at 40 deg, growing with theta0, ~300 MPa at 85 deg. The
/// worst case is at 1 bar, t0 = 3 mm, t_vw = 1 mm, w_vw = 2.5 mm at every
/// theta0; the paper's n = 10 at 55 deg, n = 24 at 70 and 85 deg.
#[test]
fn condition14_consistent_reading() {
    let c = condition14(
        &Workspace::table2(),
        &small(),
        &Materials::TABLE1,
        &Inaccuracies::default(),
        &ShellSettings::consistent(),
    )
    .unwrap();
    let l = 2; // dnu = 0.1
    let uz: Vec<f64> = c.de_max[0].iter().map(|r| r[l]).collect();
    let phi: Vec<f64> = c.de_max[1].iter().map(|r| r[l]).collect();
    assert!(phi.windows(2).all(|w| w[1] > w[0]), "{phi:?}");
    assert!(phi[0].abs() < 5e6, "{phi:?}");
    assert!(phi[3] > 200e6 && phi[3] < 400e6, "{phi:?}");
    assert!(uz.windows(2).all(|w| w[1] < w[0]), "{uz:?}");
    assert!(uz[0] > 0.0 && uz[1..].iter().all(|&d| d < 0.0), "{uz:?}");
    // the pressure inaccuracy alone exceeds the target at 85 deg, 1 bar
    let d85 = Design::table1(85f64.to_radians());
    let s = sensitivities(
        &d85,
        &Materials::TABLE1,
        &ShellSettings::consistent(),
        &[1e5],
    )
    .unwrap();
    assert!(
        s.d_rho[0][0].abs() * DP > TARGET_U_Z,
        "{}",
        s.d_rho[0][0] * DP
    );
    let ns: Vec<u32> = c.worst_per_theta0.iter().map(|w| w.design.n).collect();
    assert_eq!(ns, [24, 10, 24, 24]);
    for w in &c.worst_per_theta0 {
        let d = w.design;
        assert_eq!(w.pressure, 1e5);
        assert_eq!((d.t0, d.t_vw, d.w_vw), (3e-3, 1e-3, 2.5e-3));
    }
    let red = c.admissible_de_over(70f64.to_radians(), 85f64.to_radians());
    assert_eq!(red, c.de_max_joint[2][l].min(c.de_max_joint[3][l]));
    assert!(red < 0.0, "{red}");
}

/// The worst sample's admissible dE makes condition (14) an equality,
/// against an independent evaluation of its two sides.
#[test]
fn condition14_equality_at_admissible_de() {
    let c = condition14(
        &Workspace::reduced(),
        &Sampling {
            theta0_levels: 1,
            pressures: vec![1e5],
            ..Sampling::default()
        },
        &Materials::TABLE1,
        &Inaccuracies::default(),
        &ShellSettings::default(),
    )
    .unwrap();
    let w = c.worst.unwrap();
    let s = sensitivities(
        &w.design,
        &Materials::TABLE1,
        &ShellSettings::default(),
        &[1e5],
    )
    .unwrap();
    let inacc = Inaccuracies::default();
    let drho = inacc.drho(&w.design);
    let dth = (DD * w.design.theta0.sin() / w.design.l0).atan();
    assert_eq!(drho, [DP, DD, DD, DD, dth, DD, DD, 0.0]);
    for (k, target) in [(0, inacc.target_u_z), (1, inacc.target_phi_z)] {
        let de = w.admissible_de(k, 0.1);
        let x = dxi(de, 0.1);
        let lhs: f64 = (0..6).map(|j| s.d_xi[k][j].abs() * x[j]).sum();
        let rhs = target - (0..8).map(|l| s.d_rho[k][l].abs() * drho[l]).sum::<f64>();
        assert!((lhs - rhs).abs() < 1e-9 * target, "row {k}: {lhs} vs {rhs}");
    }
}

fn c1_condition15(settings: &ShellSettings) -> softskin_wren::accuracy::Condition15 {
    let c1 = &paper_calibration()[0];
    let a = MeasuredActuator {
        pressures: bar_steps(0.1, 1.0).iter().map(|p| p * 1e5).collect(),
        ..c1.clone()
    };
    let r = condition15(
        &a,
        &Materials::TABLE1,
        &dxi(75e6, 0.1),
        &Inaccuracies::default(),
        settings,
    )
    .unwrap();
    assert_eq!(r.rows.len(), 10);
    // the parameter signal grows with pressure in both rows
    for k in 0..2 {
        assert!(r.rows.windows(2).all(|w| w[1].signal[k] > w[0].signal[k]));
    }
    for row in &r.rows {
        assert_eq!(row.holds, (0..2).all(|k| row.noise[k] < row.signal[k]));
    }
    r
}

/// Condition (15) for C1 with the paper's dE = 75 MPa, dnu = 0.1, eqs. 9-10
/// as printed (the default): the translation row holds from low pressure, and there is a
/// lowest pressure from which both hold.
#[test]
fn condition15_on_c1_printed_reading() {
    let r = c1_condition15(&ShellSettings::printed());
    assert!(r.rows[3..].iter().all(|row| row.noise[0] < row.signal[0]));
    let p = r.min_pressure.unwrap();
    assert!(p > 0.3e5 && p <= 1e5, "{p}");
    for row in &r.rows {
        assert_eq!(row.holds, row.pressure >= p - 1.0, "{row:?}");
    }
}

/// The consistent reading: the rotation row holds from 0.7 bar, but the
/// translation row never does (its design and pressure noise, from a
/// translation of a few mm, grows faster than the parameter signal), so
/// (15) never holds for C1 on both rows.
#[test]
fn condition15_on_c1_consistent_reading() {
    let r = c1_condition15(&ShellSettings::consistent());
    assert!(r.rows.iter().all(|row| row.noise[0] > row.signal[0]));
    assert!(r.rows.windows(2).all(|w| w[1].noise[0] > w[0].noise[0]));
    assert_eq!(r.min_pressure, None);
    for row in &r.rows {
        let phi_holds = row.noise[1] < row.signal[1];
        assert_eq!(phi_holds, row.pressure >= 0.7e5 - 1.0, "{row:?}");
    }
}

#[test]
fn bad_inputs_are_named() {
    let ws = Workspace::table2();
    let m = Materials::TABLE1;
    let s = ShellSettings::default();
    let bad = Sampling {
        pressures: vec![-1.0],
        ..small()
    };
    let e = condition14(&ws, &bad, &m, &Inaccuracies::default(), &s).unwrap_err();
    assert!(e.to_string().contains("pressures"), "{e}");
    let bad = Inaccuracies {
        dd: f64::NAN,
        ..Inaccuracies::default()
    };
    let e = condition14(&ws, &small(), &m, &bad, &s).unwrap_err();
    assert!(e.to_string().contains("dd"), "{e}");
    let a = MeasuredActuator::from_table("x", 3.0, 70.0, 1.0, 2.5, 10, &[0.5]);
    let e = condition15(&a, &m, &[f64::NAN; 6], &Inaccuracies::default(), &s).unwrap_err();
    assert!(e.to_string().contains("dxi"), "{e}");
    let overlapping = MeasuredActuator {
        design: Design {
            n: 40,
            w_vw: 5e-3,
            ..a.design
        },
        ..a
    };
    let e = condition15(
        &overlapping,
        &m,
        &dxi(75e6, 0.1),
        &Inaccuracies::default(),
        &s,
    )
    .unwrap_err();
    assert!(e.to_string().starts_with("invalid n = 40"), "{e}");
}

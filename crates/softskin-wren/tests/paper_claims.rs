//! Seed 002's reported results, claim by claim, under both readings of
//! eqs. 9-10 (issue 17 item 2; docs/wren.md, "The two readings against the
//! paper"). Paper's I = 200, J = 21; Table I materials unless said.
//!
//! Under the printed reading (the default) each test asserts the paper's
//! claim; a claim it misses is asserted anyway and `#[ignore]`d with the
//! value it gets. Under the consistent reading each test asserts what the
//! reading does, with a message saying how it misses the paper, so that a
//! change in it is noticed.
use softskin_wren::chamber::{Design, Materials};
use softskin_wren::design::{predict, Goal, CALIBRATED};
use softskin_wren::measure::MeasuredActuator;
use softskin_wren::shell::{simulate, Reading, ShellSettings};

/// Fig. 5's pressures (bar).
const FIG5_BAR: [f64; 5] = [0.2, 0.4, 0.6, 0.8, 1.0];

/// Table V (R1-R3), from fixtures/paper/seed002_table5_rotary_actuators.csv.
const TABLE5: &str = include_str!("../../../fixtures/paper/seed002_table5_rotary_actuators.csv");

/// The top's final `u_z` (m) of Table I at `deg`, `bar`, under `reading`.
fn u_z(reading: Reading, deg: f64, bar: f64) -> f64 {
    let s = ShellSettings {
        pressure: bar * 1e5,
        ..reading.settings()
    };
    simulate(&Design::table1(deg.to_radians()), &Materials::TABLE1, &s)
        .unwrap()
        .final_u_z()
}

/// The theta0 (deg, first of `degs`) of the largest `|u_z|` at `bar`.
fn argmax_abs_u_z(reading: Reading, degs: &[f64], bar: f64) -> f64 {
    let mut best = (f64::NAN, -1.0);
    for &d in degs {
        let a = u_z(reading, d, bar).abs();
        if a > best.1 {
            best = (d, a);
        }
    }
    best.0
}

/// theta0 (deg) of the zero translation at `bar`, by bisection on
/// [40, 70] deg (u_z > 0 at 40 deg, < 0 at 70 deg under both readings).
fn zero_deg(reading: Reading, bar: f64) -> f64 {
    let (mut a, mut b) = (40.0, 70.0);
    assert!(u_z(reading, a, bar) > 0.0 && u_z(reading, b, bar) < 0.0);
    for _ in 0..20 {
        let m = 0.5 * (a + b);
        if u_z(reading, m, bar) > 0.0 {
            a = m;
        } else {
            b = m;
        }
    }
    0.5 * (a + b)
}

/// R1-R3 of Table V (R0 = 12 mm, L0 = 40 mm).
fn table5() -> Vec<MeasuredActuator> {
    TABLE5
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with("actuator"))
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            let x = |i: usize| f[i].parse::<f64>().unwrap();
            MeasuredActuator::from_table(f[0], x(1), x(2), x(3), x(4), f[5].parse().unwrap(), &[])
        })
        .collect()
}

/// (u_z m, phi_z rad) of an actuator at 0.92 bar with the calibrated moduli
/// (section IV.C: E_tb = 1.05, G_tb = 0.47 MPa), one ramp 0 -> 0.92 bar.
fn at_0_92_bar(a: &MeasuredActuator, reading: Reading) -> (f64, f64) {
    let s = ShellSettings {
        pressure: 0.92e5,
        ..reading.settings()
    };
    let r = simulate(&a.design, &CALIBRATED, &s).unwrap();
    (r.final_u_z(), r.final_phi_z())
}

// --- Fig. 5 (section III.C): "for theta0 ~ 55 deg, translation is close
// to zero for any pressure"; tolerance |u_z(55 deg)| <= 0.5 mm (an eighth
// of Fig. 5's 4 mm axis).

#[test]
fn fig5_zero_translation_at_55_deg_printed_reading() {
    for bar in FIG5_BAR {
        let u = u_z(Reading::Printed, 55.0, bar);
        // 0.2..1 bar: -0.064, -0.054, 0.019, 0.156, 0.362 mm
        assert!(u.abs() <= 0.5e-3, "|u_z(55 deg)| at {bar} bar = {u}");
    }
}

/// The printed reading's exact zero is not at one angle "for any
/// pressure": it drifts from 49.8 deg (0.2 bar) to 63.8 deg (1 bar),
/// through 55 deg at 0.6 bar. Against `paper.TOLERANCES`' 5 deg it is
/// within at 0.4-0.8 bar and misses at 0.2 bar (by 0.2 deg) and 1 bar (by
/// 3.8 deg).
#[test]
fn fig5_zero_drifts_with_pressure_printed_reading() {
    let z: Vec<f64> = FIG5_BAR
        .iter()
        .map(|&b| zero_deg(Reading::Printed, b))
        .collect();
    assert!(z.windows(2).all(|w| w[1] > w[0]), "{z:?}");
    assert!(
        (z[0] - 49.8).abs() < 0.5 && (z[4] - 63.8).abs() < 0.5,
        "{z:?}"
    );
    assert!(z[2] > 54.0 && z[2] < 57.0, "{z:?}");
    let within: Vec<bool> = z.iter().map(|d| (d - 55.0).abs() <= 5.0).collect();
    assert_eq!(
        within,
        [false, true, true, true, false],
        "the printed reading's zero is within 5 deg of 55 deg at 0.4-0.8 bar only: {z:?}"
    );
}

#[test]
fn fig5_zero_translation_at_55_deg_consistent_reading() {
    for bar in FIG5_BAR {
        let u = u_z(Reading::Consistent, 55.0, bar);
        let zero = zero_deg(Reading::Consistent, bar);
        // 0.2..1 bar: u_z(55) = -0.21 .. -1.98 mm, zero 44.6 .. 42.5 deg
        assert!(
            zero > 42.0 && zero < 45.0,
            "the consistent reading misses Fig. 5's 55 deg: zero at {zero} deg at {bar} bar"
        );
        assert!(
            u < -0.2e-3,
            "the consistent reading misses Fig. 5's zero at 55 deg: u_z = {u} m at {bar} bar"
        );
    }
    assert!(u_z(Reading::Consistent, 55.0, 1.0) < -1.5e-3);
}

// --- Fig. 5: "large values of theta0 allow negative displacements":
// u_z < 0 for theta0 in 65-85 deg (every 1 deg), at every pressure.

fn negative_over_65_85(reading: Reading) {
    for bar in FIG5_BAR {
        for deg in (65..=85).map(f64::from) {
            let u = u_z(reading, deg, bar);
            assert!(u < 0.0, "{reading}: u_z({deg} deg) at {bar} bar = {u}");
        }
    }
}

#[test]
fn fig5_negative_translation_65_to_85_deg_printed_reading() {
    // the smallest margin: u_z(65 deg) = -0.027 mm at 1 bar (zero at 63.8)
    negative_over_65_85(Reading::Printed);
}

#[test]
fn fig5_negative_translation_65_to_85_deg_consistent_reading() {
    // meets the claim (down to -3.57 mm at 85 deg, 1 bar)
    negative_over_65_85(Reading::Consistent);
}

// --- Section IV.B: "Fig. 5 indicates that the largest displacements when
// theta0 in [70, 85] deg are obtained for theta0 = 70 deg".

/// On the 5 deg grid 70, 75, 80, 85 deg (the spacing of section IV.B's
/// theta0 samples; Fig. 5's curves are not given at finer resolution).
#[test]
fn largest_translation_over_70_85_at_70_deg_printed_reading() {
    for bar in FIG5_BAR {
        let at = argmax_abs_u_z(Reading::Printed, &[70.0, 75.0, 80.0, 85.0], bar);
        assert_eq!(at, 70.0, "largest |u_z| at {bar} bar");
    }
}

/// On a 1 deg grid, 0.2-0.8 bar: at 70 deg.
#[test]
fn largest_translation_over_70_85_at_70_deg_1_deg_grid_printed_reading() {
    let degs: Vec<f64> = (70..=85).map(f64::from).collect();
    for bar in &FIG5_BAR[..4] {
        let at = argmax_abs_u_z(Reading::Printed, &degs, *bar);
        assert_eq!(at, 70.0, "largest |u_z| at {bar} bar");
    }
}

/// On a 1 deg grid at 1 bar the printed reading's largest |u_z| is at
/// 72 deg (0.094 mm; 0.089 mm at 70 deg).
#[test]
#[ignore = "known miss: at 1 bar on a 1 deg grid the largest |u_z| is at 72 deg (0.094 mm, 70 deg: 0.089 mm)"]
fn largest_translation_over_70_85_at_70_deg_1_deg_grid_1_bar_printed_reading() {
    let degs: Vec<f64> = (70..=85).map(f64::from).collect();
    assert_eq!(argmax_abs_u_z(Reading::Printed, &degs, 1.0), 70.0);
}

#[test]
fn largest_translation_over_70_85_consistent_reading() {
    let grid = [70.0, 75.0, 80.0, 85.0];
    let at: Vec<f64> = FIG5_BAR
        .iter()
        .map(|&b| argmax_abs_u_z(Reading::Consistent, &grid, b))
        .collect();
    // at 70 deg up to 0.4 bar, then 75, 80, 85 deg
    assert_eq!(
        at,
        [70.0, 70.0, 75.0, 80.0, 85.0],
        "the consistent reading misses section IV.B's 70 deg above 0.4 bar: largest |u_z| at {at:?} deg"
    );
}

// --- Section V: R1-R3 (Table V) designed for |phi_z| > 15 deg and
// |u_z| < 0.1 mm over 0-1 bar with the calibrated moduli.

#[test]
#[ignore = "known miss: max |u_z| over 0-1 bar is 0.177 mm (R1), 0.185 mm (R2, R3)"]
fn r1_r3_meet_the_translation_goal_printed_reading() {
    for a in table5() {
        let m = predict(
            &a.design,
            &CALIBRATED,
            &ShellSettings::printed(),
            &Goal::default(),
        )
        .unwrap();
        assert!(m.max_abs_u_z < 0.1e-3, "{}: {}", a.name, m.max_abs_u_z);
    }
}

/// What the printed reading gives: the rotation goal is met, the
/// translation goal is missed by less than a factor 2.
#[test]
fn r1_r3_at_design_printed_reading() {
    let t = table5();
    assert_eq!(
        t.iter().map(|a| a.name.as_str()).collect::<Vec<_>>(),
        ["R1", "R2", "R3"]
    );
    for a in t {
        let m = predict(
            &a.design,
            &CALIBRATED,
            &ShellSettings::printed(),
            &Goal::default(),
        )
        .unwrap();
        assert!(m.max_abs_phi_z > 15f64.to_radians(), "{}: {m:?}", a.name);
        assert!(
            m.max_abs_u_z > 0.15e-3 && m.max_abs_u_z < 0.2e-3,
            "{}: the printed reading misses |u_z| < 0.1 mm by {} m",
            a.name,
            m.max_abs_u_z
        );
    }
}

#[test]
fn r1_r3_at_design_consistent_reading() {
    for a in table5() {
        let m = predict(
            &a.design,
            &CALIBRATED,
            &ShellSettings::consistent(),
            &Goal::default(),
        )
        .unwrap();
        // 1.43 mm (R1), 1.53 mm (R2, R3)
        assert!(
            m.max_abs_u_z > 1.2e-3 && m.max_abs_u_z < 1.8e-3,
            "the consistent reading misses R1-R3's |u_z| < 0.1 mm: {} {}",
            a.name,
            m.max_abs_u_z
        );
        assert!(m.max_abs_phi_z > 15f64.to_radians(), "{}: {m:?}", a.name);
    }
}

// --- Section V: R2 at 0.92 bar, measured 13 deg for 0.33 mm; the model
// after calibration is valid within the paper's dx_f = [0.3 mm, 5 deg]
// (eq. 18). Judged by magnitude: the paper gives no sign.

#[test]
fn r2_at_0_92_bar_within_the_targeted_accuracy_printed_reading() {
    let r2 = &table5()[1];
    let (u, phi) = at_0_92_bar(r2, Reading::Printed);
    // 0.16 mm, -16.7 deg
    assert!((u.abs() - 0.33e-3).abs() < 0.3e-3, "translation {u} m");
    assert!(
        (phi.to_degrees().abs() - 13.0).abs() < 5.0,
        "rotation {} deg",
        phi.to_degrees()
    );
}

#[test]
fn r2_at_0_92_bar_consistent_reading() {
    let r2 = &table5()[1];
    let (u, phi) = at_0_92_bar(r2, Reading::Consistent);
    // -1.30 mm, -15.0 deg
    assert!(
        (u.abs() - 0.33e-3).abs() > 0.3e-3 && u < -1.2e-3,
        "the consistent reading misses R2's 0.33 mm by more than 0.3 mm: {u} m"
    );
    assert!(
        (phi.to_degrees().abs() - 13.0).abs() < 5.0,
        "rotation {} deg",
        phi.to_degrees()
    );
}

/// The default is the printed reading, and every claim above is run with
/// the paper's I = 200, J = 21.
#[test]
fn the_default_is_the_printed_reading() {
    assert_eq!(ShellSettings::default(), ShellSettings::printed());
    assert_eq!(Reading::default(), Reading::Printed);
    assert_eq!(Reading::default().settings(), ShellSettings::default());
    let s = ShellSettings::default();
    assert_eq!((s.load_steps, s.nodes), (200, 21));
}

#[test]
fn readings_parse_and_show_their_names() {
    for r in Reading::ALL {
        assert_eq!(r.to_string().parse::<Reading>(), Ok(r));
    }
    assert_eq!("printed".parse(), Ok(Reading::Printed));
    assert_eq!("consistent".parse(), Ok(Reading::Consistent));
    let e = "Printed".parse::<Reading>().unwrap_err();
    assert_eq!(e.value, "Printed");
    let msg = e.to_string();
    assert!(
        msg.contains("\"Printed\"") && msg.contains("printed, consistent"),
        "{msg}"
    );
    assert_ne!(Reading::Printed.settings(), Reading::Consistent.settings());
}

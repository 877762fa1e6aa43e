//! Seed 002 eqs. 6-11: the incremental finite-difference shell model.
use softskin_wren::chamber::{Design, Materials};
use softskin_wren::shell::{simulate, HoopTerm, Meridian, Reading, ShellSettings};
use softskin_wren::WrenError;
use std::f64::consts::PI;

fn run(deg: f64, i: usize, j: usize) -> (f64, f64) {
    run_with(deg, i, j, ShellSettings::default())
}

fn run_with(deg: f64, i: usize, j: usize, s: ShellSettings) -> (f64, f64) {
    let s = ShellSettings {
        load_steps: i,
        nodes: j,
        ..s
    };
    let sim = simulate(&Design::table1(deg.to_radians()), &Materials::TABLE1, &s).unwrap();
    (sim.final_u_z(), sim.final_phi_z())
}

#[test]
fn converges_in_load_steps() {
    for deg in [35.0, 70.0] {
        let a = run(deg, 200, 21);
        let b = run(deg, 400, 21);
        let c = run(deg, 800, 21);
        // first order in dP: the differences halve
        let (d1, d2) = ((a.1 - b.1).abs(), (b.1 - c.1).abs());
        assert!(d2 < 0.7 * d1, "{deg}: phi diffs {d1} {d2}");
        assert!((a.1 - c.1).abs() < 0.02 * c.1.abs(), "{deg}: {a:?} {c:?}");
        assert!(
            (a.0 - c.0).abs() < 0.05 * c.0.abs() + 2e-5,
            "{deg}: {a:?} {c:?}"
        );
    }
}

#[test]
fn converges_in_nodes() {
    // the explicit scheme needs I ~ J^2 (module docs): scale them together;
    // the error against a fine run (I = 3200, J = 81) shrinks with J, or is
    // already below 0.1 % of the value (the printed reading's rotation at
    // 70 deg: -22.176 deg at J = 21, -22.179 at 41, -22.175 at 81)
    for reading in Reading::ALL {
        let s = reading.settings();
        for deg in [35.0, 70.0] {
            let a = run_with(deg, 50, 11, s);
            let b = run_with(deg, 200, 21, s);
            let c = run_with(deg, 800, 41, s);
            let r = run_with(deg, 3200, 81, s);
            for (k, what) in [(0, "u_z"), (1, "phi_z")] {
                let pick = |x: (f64, f64)| if k == 0 { x.0 } else { x.1 };
                let e = |x: (f64, f64)| (pick(x) - pick(r)).abs();
                let tiny = 1e-3 * pick(r).abs();
                let ctx = format!("{reading} {deg} {what}: {a:?} {b:?} {c:?} {r:?}");
                assert!(e(b) < 0.7 * e(a) || e(b) < tiny, "{ctx}");
                assert!(e(c) < 0.7 * e(b) || e(c) < tiny, "{ctx}");
            }
            assert!((b.1 - r.1).abs() < 0.02 * r.1.abs(), "{deg}: {b:?} {r:?}");
            // u_z within 5 % and 50 um (printed, 70 deg: -0.089 mm at
            // J = 21 against -0.100 mm at J = 81)
            assert!(
                (b.0 - r.0).abs() < 0.05 * r.0.abs() + 5e-5,
                "{reading} {deg}: {b:?} {r:?}"
            );
        }
    }
}

fn ramp(deg: f64) -> softskin_wren::shell::Simulation {
    ramp_with(deg, &ShellSettings::default())
}

fn ramp_with(deg: f64, s: &ShellSettings) -> softskin_wren::shell::Simulation {
    simulate(&Design::table1(deg.to_radians()), &Materials::TABLE1, s).unwrap()
}

/// The consistent reading's Fig. 5 (the printed default's is
/// tests/paper_claims.rs): Table I, 1 bar in 200 steps.
#[test]
fn fig5_features_with_table1_consistent_reading() {
    let cons = ShellSettings::consistent();
    let ramp = |deg: f64| ramp_with(deg, &cons);
    let s85 = ramp(85.0);
    assert_eq!(s85.pressure.len(), 201);
    assert!((s85.pressure[200] - 1e5).abs() < 1e-9);
    // the zero translation lies in 40-48 deg at every pressure step: the
    // translation is positive at and below 40 deg, negative from 48 deg up
    // (docs/wren.md: 42.5-44.6 deg, not Fig. 5's ~55 deg)
    for deg in [30.0, 35.0, 40.0] {
        let s = ramp(deg);
        assert!(s.u_z[1..].iter().all(|&u| u > 0.0), "{deg}");
    }
    for deg in [48.0, 50.0, 55.0, 60.0, 65.0, 70.0, 75.0, 80.0, 85.0] {
        let s = ramp(deg);
        assert!(s.u_z[1..].iter().all(|&u| u < 0.0), "{deg}");
    }
    // large leg angles: the bulge shortens the chamber by a few mm at 1 bar
    // (Fig. 5: about -4 mm at 85 deg)
    let u85 = s85.final_u_z();
    assert!(u85 < -2e-3 && u85 > -5e-3, "{u85}");
    // small leg angles extend by a few mm
    let s25 = ramp(25.0);
    assert!(s25.final_u_z() > 2e-3 && s25.final_u_z() < 10e-3);
    // rotations of tens of degrees at 1 bar, one sign, growing with pressure
    for deg in [25.0, 40.0, 45.0, 50.0, 55.0, 60.0, 65.0, 70.0] {
        let s = ramp(deg);
        let phi = s.final_phi_z().to_degrees();
        assert!(phi < -10.0 && phi > -80.0, "{deg}: {phi}");
        assert!(s.phi_z.windows(2).all(|w| w[1] < w[0]), "{deg}");
    }
    // the wall bulges: positive radial displacement inside, none at the ends
    let s55 = ramp(55.0);
    let w = &s55.wall;
    assert_eq!((w.u_r[0], w.u_r[20]), (0.0, 0.0));
    assert!(w.u_r[1..20].iter().all(|&u| u > 0.0));
    assert!(w.u_r[10] > 1e-3 && w.u_r[10] < 12e-3);
    assert!((w.radius[10] - 0.012 - w.u_r[10]).abs() < 1e-15);
    assert!(w.thickness[10] < 3e-3);
    assert!(s55.stability_number < 1.0);
}

#[test]
fn mirrored_legs_turn_the_other_way() {
    let a = ramp(40.0);
    let b = ramp(140.0);
    assert!((a.final_u_z() - b.final_u_z()).abs() < 1e-12);
    assert!((a.final_phi_z() + b.final_phi_z()).abs() < 1e-12);
}

#[test]
fn small_pressures_are_linear_and_zero_is_rest() {
    let at = |p: f64| {
        let s = ShellSettings {
            pressure: p,
            ..Default::default()
        };
        let sim = simulate(&Design::table1(1.0), &Materials::TABLE1, &s).unwrap();
        (sim.final_u_z(), sim.final_phi_z())
    };
    assert_eq!(at(0.0), (0.0, 0.0));
    // the arc-length meridian adds O(P^2) (1.7 % of u_z at 100 Pa here)
    let (a, b) = (at(10.0), at(20.0));
    assert!((b.0 / a.0 - 2.0).abs() < 1e-2 && (b.1 / a.1 - 2.0).abs() < 1e-2);
}

#[test]
fn printed_hoop_sign_diverges_membrane_sign_does_not() {
    let printed = ShellSettings {
        hoop: HoopTerm::Printed,
        ..Default::default()
    };
    let d = Design::table1(25f64.to_radians());
    match simulate(&d, &Materials::TABLE1, &printed) {
        Err(WrenError::Diverged { pressure, .. }) => assert!(pressure < 1e5),
        other => panic!("expected divergence, got {other:?}"),
    }
    assert!(simulate(&d, &Materials::TABLE1, &ShellSettings::default()).is_ok());
}

#[test]
fn too_few_load_steps_for_the_nodes_diverge() {
    let s = ShellSettings {
        load_steps: 50,
        nodes: 61,
        ..Default::default()
    };
    let r = simulate(&Design::table1(70f64.to_radians()), &Materials::TABLE1, &s);
    assert!(matches!(r, Err(WrenError::Diverged { .. })), "{r:?}");
}

#[test]
fn arc_length_reading_shortens_more() {
    // the consistent reading (arc-length meridian) against eq. 9 as printed
    let s = ShellSettings {
        meridian: Meridian::Projected,
        ..ShellSettings::consistent()
    };
    let d = Design::table1(85f64.to_radians());
    let proj = simulate(&d, &Materials::TABLE1, &s).unwrap().final_u_z();
    let arc = ramp_with(85.0, &ShellSettings::consistent()).final_u_z();
    assert!(arc < proj - 1e-3, "{arc} {proj}");
    let printed = simulate(&d, &Materials::TABLE1, &ShellSettings::printed()).unwrap();
    assert_eq!(
        printed.u_z,
        simulate(&d, &Materials::TABLE1, &s).unwrap().u_z
    );
}

#[test]
fn rejects_bad_settings() {
    let d = Design::table1(1.0);
    let m = Materials::TABLE1;
    for (s, field) in [
        (
            ShellSettings {
                load_steps: 0,
                ..Default::default()
            },
            "load_steps",
        ),
        (
            ShellSettings {
                nodes: 2,
                ..Default::default()
            },
            "nodes",
        ),
        (
            ShellSettings {
                pressure: f64::INFINITY,
                ..Default::default()
            },
            "pressure",
        ),
    ] {
        match simulate(&d, &m, &s) {
            Err(WrenError::Invalid { field: f, .. }) => assert_eq!(f, field),
            other => panic!("{field}: {other:?}"),
        }
    }
    let mut bad = d;
    bad.theta0 = -PI;
    assert!(simulate(&bad, &m, &ShellSettings::default()).is_err());
}

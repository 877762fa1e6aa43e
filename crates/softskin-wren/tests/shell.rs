//! Seed 002 eqs. 6-11: the incremental finite-difference shell model.
use softskin_wren::chamber::{Design, Materials};
use softskin_wren::shell::{simulate, HoopTerm, Meridian, Settings};
use softskin_wren::WrenError;
use std::f64::consts::PI;

fn run(deg: f64, i: usize, j: usize) -> (f64, f64) {
    let s = Settings {
        load_steps: i,
        nodes: j,
        ..Default::default()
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
    // the explicit scheme needs I ~ J^2 (module docs): scale them together
    for deg in [35.0, 70.0] {
        let a = run(deg, 50, 11);
        let b = run(deg, 200, 21);
        let c = run(deg, 800, 41);
        let (d1, d2) = ((a.1 - b.1).abs(), (b.1 - c.1).abs());
        assert!(d2 < 0.7 * d1, "{deg}: phi diffs {d1} {d2}");
        assert!((b.1 - c.1).abs() < 0.05 * c.1.abs(), "{deg}: {b:?} {c:?}");
        assert!(
            (b.0 - c.0).abs() < 0.1 * c.0.abs() + 5e-5,
            "{deg}: {b:?} {c:?}"
        );
    }
}

fn ramp(deg: f64) -> softskin_wren::shell::Simulation {
    simulate(
        &Design::table1(deg.to_radians()),
        &Materials::TABLE1,
        &Settings::default(),
    )
    .unwrap()
}

#[test]
fn fig5_features_with_table1() {
    // near 55 deg the translation stays near zero at every pressure
    let s55 = ramp(55.0);
    assert_eq!(s55.pressure.len(), 201);
    assert!((s55.pressure[200] - 1e5).abs() < 1e-9);
    let max55 = s55.u_z.iter().fold(0.0f64, |m, u| m.max(u.abs()));
    assert!(max55 < 0.4e-3, "{max55}");
    // small leg angles extend by a few mm, an order more than at 55 deg
    let s25 = ramp(25.0);
    assert!(s25.final_u_z() > 2e-3 && s25.final_u_z() < 10e-3);
    assert!(s25.final_u_z() > 8.0 * max55);
    // large leg angles: negative translation at every pressure
    for deg in [75.0, 85.0] {
        let s = ramp(deg);
        assert!(s.u_z[1..].iter().all(|&u| u < 0.0), "{deg}");
    }
    // rotations of tens of degrees at 1 bar, one sign, growing with pressure
    for deg in [25.0, 45.0, 65.0] {
        let s = ramp(deg);
        let phi = s.final_phi_z().to_degrees();
        assert!(phi < -10.0 && phi > -80.0, "{deg}: {phi}");
        assert!(s.phi_z.windows(2).all(|w| w[1] < w[0]), "{deg}");
    }
    // the wall bulges: positive radial displacement inside, none at the ends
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
        let s = Settings {
            pressure: p,
            ..Default::default()
        };
        let sim = simulate(&Design::table1(1.0), &Materials::TABLE1, &s).unwrap();
        (sim.final_u_z(), sim.final_phi_z())
    };
    assert_eq!(at(0.0), (0.0, 0.0));
    let (a, b) = (at(100.0), at(200.0));
    assert!((b.0 / a.0 - 2.0).abs() < 1e-2 && (b.1 / a.1 - 2.0).abs() < 1e-2);
}

#[test]
fn printed_hoop_sign_diverges_membrane_sign_does_not() {
    let printed = Settings {
        hoop: HoopTerm::Printed,
        ..Default::default()
    };
    let d = Design::table1(25f64.to_radians());
    match simulate(&d, &Materials::TABLE1, &printed) {
        Err(WrenError::Diverged { pressure, .. }) => assert!(pressure < 1e5),
        other => panic!("expected divergence, got {other:?}"),
    }
    assert!(simulate(&d, &Materials::TABLE1, &Settings::default()).is_ok());
}

#[test]
fn too_few_load_steps_for_the_nodes_diverge() {
    let s = Settings {
        load_steps: 50,
        nodes: 61,
        ..Default::default()
    };
    let r = simulate(&Design::table1(70f64.to_radians()), &Materials::TABLE1, &s);
    assert!(matches!(r, Err(WrenError::Diverged { .. })), "{r:?}");
}

#[test]
fn arc_length_reading_shortens_more() {
    let s = Settings {
        meridian: Meridian::ArcLength,
        ..Default::default()
    };
    let d = Design::table1(85f64.to_radians());
    let arc = simulate(&d, &Materials::TABLE1, &s).unwrap().final_u_z();
    let proj = ramp(85.0).final_u_z();
    assert!(arc < proj - 1e-3, "{arc} {proj}");
}

#[test]
fn rejects_bad_settings() {
    let d = Design::table1(1.0);
    let m = Materials::TABLE1;
    for (s, field) in [
        (
            Settings {
                load_steps: 0,
                ..Default::default()
            },
            "load_steps",
        ),
        (
            Settings {
                nodes: 2,
                ..Default::default()
            },
            "nodes",
        ),
        (
            Settings {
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
    assert!(simulate(&bad, &m, &Settings::default()).is_err());
}

//! Seed 002 Fig. 5 (issue 7) under the readings of eqs. 6, 9 and 10: what
//! each reading predicts with Table I, and why none puts a
//! pressure-independent zero translation at Fig. 5's ~55 deg (docs/wren.md,
//! "Fig. 5"; the paper's claims one by one: tests/paper_claims.rs).
use softskin_wren::chamber::{Design, Materials};
use softskin_wren::shell::{simulate, ShellSettings, Simulation, StressUpdate, Twist};
use softskin_wren::WrenError;

fn sim(deg: f64, s: &ShellSettings) -> Simulation {
    simulate(&Design::table1(deg.to_radians()), &Materials::TABLE1, s).unwrap()
}

/// theta0 (deg) where the top's final u_z changes sign, by bisection on
/// [lo, hi] (u_z > 0 at lo, < 0 at hi).
fn zero_angle(s: &ShellSettings, lo: f64, hi: f64) -> f64 {
    let (mut a, mut b) = (lo, hi);
    assert!(sim(a, s).final_u_z() > 0.0 && sim(b, s).final_u_z() < 0.0);
    for _ in 0..30 {
        let m = 0.5 * (a + b);
        if sim(m, s).final_u_z() > 0.0 {
            a = m;
        } else {
            b = m;
        }
    }
    0.5 * (a + b)
}

#[test]
fn the_small_pressure_zero_does_not_depend_on_the_geometric_reading() {
    // Every consistent reading agrees with eq. 9 to first order in P, so
    // the P -> 0 zero-translation angle is fixed by the linear model
    // (eqs. 5-8 with Table I): 46.9 deg, not Fig. 5's ~55 deg.
    let at = |s: ShellSettings| ShellSettings {
        pressure: 100.0,
        ..s
    };
    let proj = zero_angle(&at(ShellSettings::printed()), 30.0, 70.0);
    let cons = zero_angle(&at(ShellSettings::consistent()), 30.0, 70.0);
    assert!((proj - cons).abs() < 0.2, "{proj} {cons}");
    assert!(proj > 46.0 && proj < 48.0, "{proj}");
}

#[test]
fn consistent_reading_with_table1() {
    // the default from issue 7 to issue 17 (now `printed`)
    let s = ShellSettings::consistent();
    // the bulge shortens the chamber: a few mm at large leg angles,
    // negative at every pressure (Fig. 5: about -4 mm)
    let u85 = sim(85.0, &s).final_u_z();
    assert!(u85 < -3.0e-3 && u85 > -4.5e-3, "{u85}");
    for deg in [75.0, 85.0] {
        assert!(sim(deg, &s).u_z[1..].iter().all(|&u| u < 0.0), "{deg}");
    }
    // a pressure-independent zero translation (Fig. 5's feature), but at
    // 42-45 deg: positive at 40 deg, negative at 48 deg, at every step
    let (a, b) = (sim(40.0, &s), sim(48.0, &s));
    assert!(a.u_z[1..].iter().all(|&u| u > 0.0));
    assert!(b.u_z[1..].iter().all(|&u| u < 0.0));
    let z = zero_angle(&s, 40.0, 48.0);
    assert!(z > 42.0 && z < 43.0, "{z}");
    // so at Fig. 5's 55 deg it shortens by about 2 mm
    let u55 = sim(55.0, &s).final_u_z();
    assert!(u55 < -1.5e-3, "{u55}");
    // rotations of tens of degrees at 1 bar
    for deg in [45.0, 65.0] {
        let phi = sim(deg, &s).final_phi_z().to_degrees();
        assert!(phi < -20.0 && phi > -60.0, "{deg}: {phi}");
    }
}

#[test]
fn printed_reading_with_table1() {
    // eqs. 9-10 as printed (the default again since issue 17: it
    // reproduces the paper's reported results, tests/paper_claims.rs):
    // zero near 64 deg at 1 bar, and almost no translation at 85 deg
    // (Fig. 5: about -4 mm)
    assert_eq!(ShellSettings::default(), ShellSettings::printed());
    let s = ShellSettings::printed();
    let z = zero_angle(&s, 60.0, 65.0);
    assert!(z > 63.0 && z < 65.0, "{z}");
    assert!(sim(85.0, &s).final_u_z().abs() < 0.1e-3);
    // its zero drifts through 55 deg, where |u_z| stays below 0.4 mm
    let max55 = sim(55.0, &s).u_z.iter().fold(0.0f64, |m, u| m.max(u.abs()));
    assert!(max55 > 0.1e-3 && max55 < 0.4e-3, "{max55}");
}

fn final_of(deg: f64, s: ShellSettings, i: usize, j: usize) -> (f64, f64) {
    let r = sim(
        deg,
        &ShellSettings {
            load_steps: i,
            nodes: j,
            ..s
        },
    );
    (r.final_u_z(), r.final_phi_z())
}

#[test]
fn consistent_reading_converges_in_i_and_j() {
    let s = ShellSettings::consistent();
    for deg in [35.0, 70.0] {
        let a = final_of(deg, s, 200, 21);
        let b = final_of(deg, s, 400, 21);
        let c = final_of(deg, s, 800, 21);
        assert!((b.1 - c.1).abs() < 0.7 * (a.1 - b.1).abs(), "{deg}");
        assert!((a.1 - c.1).abs() < 0.02 * c.1.abs(), "{deg}: {a:?} {c:?}");
        assert!((a.0 - c.0).abs() < 0.02 * c.0.abs() + 2e-5, "{deg}");
        // nodes, with I ~ J^2 (explicit scheme)
        let (p, q, r) = (
            final_of(deg, s, 50, 11),
            final_of(deg, s, 800, 41),
            final_of(deg, s, 3200, 81),
        );
        assert!((q.0 - r.0).abs() < 0.5 * (p.0 - q.0).abs(), "{deg}");
        assert!(
            (a.0 - r.0).abs() < 0.05 * r.0.abs() + 5e-5,
            "{deg}: {a:?} {r:?}"
        );
        assert!((a.1 - r.1).abs() < 0.02 * r.1.abs(), "{deg}: {a:?} {r:?}");
    }
}

#[test]
fn integrated_twist_turns_a_bulged_wall_less() {
    let node = ShellSettings {
        twist: Twist::Node,
        ..ShellSettings::consistent()
    };
    let int = ShellSettings::consistent();
    // 1 bar, the wall bulges ~5 mm: gamma / R is smaller mid-wall
    let (a, b) = (
        sim(55.0, &node).final_phi_z(),
        sim(55.0, &int).final_phi_z(),
    );
    let d = (a - b).to_degrees();
    assert!(a < b && d < -2.0 && d > -10.0, "{a} {b}");
    // the translation does not depend on how the rotation is read
    assert_eq!(sim(55.0, &node).u_z, sim(55.0, &int).u_z);
    // no bulge, no difference
    let tiny = |s: ShellSettings| ShellSettings {
        pressure: 100.0,
        ..s
    };
    let (a, b) = (
        sim(55.0, &tiny(node)).final_phi_z(),
        sim(55.0, &tiny(int)).final_phi_z(),
    );
    assert!((a / b - 1.0).abs() < 1e-3, "{a} {b}");
}

#[test]
fn current_geometry_stresses_reach_the_inflation_limit_before_1_bar() {
    let at = |i: usize| {
        let s = ShellSettings {
            stress: StressUpdate::Current,
            load_steps: i,
            ..ShellSettings::consistent()
        };
        simulate(&Design::table1(85f64.to_radians()), &Materials::TABLE1, &s)
    };
    let p = |r: Result<Simulation, WrenError>| match r {
        Err(WrenError::Diverged { pressure, .. }) => pressure,
        other => panic!("expected divergence, got {other:?}"),
    };
    let (p200, p800) = (p(at(200)), p(at(800)));
    // not a step-size effect: the divergence pressure converges in I
    assert!(p200 > 0.5e5 && p200 < 0.7e5, "{p200}");
    assert!((p200 - p800).abs() < 0.05e5, "{p200} {p800}");
    // below it the reading runs, and agrees with eq. 6 at small pressure
    let small = |stress| ShellSettings {
        stress,
        pressure: 100.0,
        ..ShellSettings::consistent()
    };
    let a = sim(85.0, &small(StressUpdate::Current)).final_phi_z();
    let b = sim(85.0, &small(StressUpdate::Increment)).final_phi_z();
    assert!((a / b - 1.0).abs() < 1e-3, "{a} {b}");
}

//! Seed 002 section V: the design search.
use softskin_wren::accuracy::Workspace;
use softskin_wren::chamber::Materials;
use softskin_wren::design::{predict, search, Goal, SearchSettings, CALIBRATED};
use softskin_wren::measure::Actuator;
use softskin_wren::shell::Settings;

fn small(goal: Goal) -> SearchSettings {
    SearchSettings {
        workspace: Workspace::table2(),
        goal,
        levels: [1, 4, 1, 1, 2], // theta0 = 40, 55, 70, 85 deg; n = 10, 24
        refine: 2,
        refine_halvings: 2,
        keep: 5,
        shell: Settings::default(),
    }
}

/// On a small grid: ranked by score, feasibility is `score > 1`, the
/// refinement never loses to the grid, and every reported motion is what
/// [`predict`] gives for its design.
#[test]
fn small_search_is_consistent() {
    let goal = Goal::default();
    let r = search(&CALIBRATED, &small(goal)).unwrap();
    assert_eq!(r.grid_evaluated + r.skipped, 8);
    assert!(!r.best.is_empty() && r.best.len() <= 5);
    assert!(r.best.windows(2).all(|w| w[0].score >= w[1].score));
    assert!(r.refine_evaluated > 0);
    let grid_best = {
        let mut s = small(goal);
        s.refine = 0;
        search(&CALIBRATED, &s).unwrap().best[0].score
    };
    assert!(r.best[0].score >= grid_best);
    for m in &r.best {
        assert_eq!(m.feasible, m.score > 1.0, "{m:?}");
        let again = predict(&m.design, &CALIBRATED, &Settings::default(), &goal).unwrap();
        assert_eq!(again, *m);
        assert!(m.design.theta0 >= 40f64.to_radians() - 1e-12);
        assert!(m.design.theta0 <= 85f64.to_radians() + 1e-12);
    }
    // the best rotary compromise lies at large leg angles (Fig. 5: pure
    // rotation needs the translation's zero crossing)
    assert!(
        r.best[0].design.theta0 > 60f64.to_radians(),
        "{:?}",
        r.best[0]
    );
}

/// A looser goal is met by some designs; they are ranked first.
#[test]
fn loose_goal_finds_feasible_designs() {
    let goal = Goal {
        min_rotation: 5f64.to_radians(),
        max_translation: 0.5e-3,
        pressure: 1e5,
    };
    let r = search(&CALIBRATED, &small(goal)).unwrap();
    assert!(r.grid_feasible > 0);
    assert!(r.best[0].feasible);
    assert!(r.best[0].max_abs_phi_z > goal.min_rotation);
    assert!(r.best[0].max_abs_u_z < goal.max_translation);
}

/// The calibrated model turns R1-R3 the paper's way (negative phi_z, tens
/// of degrees) and flips the sign of their translation against the initial
/// model, as the paper observed for R1 (Fig. 10).
#[test]
fn r1_translation_flips_with_calibration() {
    let r1 = Actuator::from_table("R1", 4.0, 70.0, 1.0, 3.0, 12, &[1.0]);
    let g = Goal::default();
    let s = Settings::default();
    let cal = predict(&r1.design, &CALIBRATED, &s, &g).unwrap();
    let ini = predict(&r1.design, &Materials::TABLE1, &s, &g).unwrap();
    assert!(cal.phi_z < -10f64.to_radians() && ini.phi_z < -10f64.to_radians());
    assert!(cal.u_z * ini.u_z < 0.0, "{} {}", cal.u_z, ini.u_z);
}

#[test]
fn bad_settings_are_named() {
    let mut s = small(Goal::default());
    s.levels[2] = 0;
    let e = search(&CALIBRATED, &s).unwrap_err();
    assert!(e.to_string().contains("levels"), "{e}");
    let s = small(Goal {
        pressure: -1.0,
        ..Goal::default()
    });
    let e = search(&CALIBRATED, &s).unwrap_err();
    assert!(e.to_string().contains("pressure"), "{e}");
}

//! Seed 002 section V: the design search.
use softskin_wren::accuracy::Workspace;
use softskin_wren::chamber::Materials;
use softskin_wren::design::{predict, search, Goal, SearchSettings, CALIBRATED};
use softskin_wren::measure::MeasuredActuator;
use softskin_wren::shell::{Reading, ShellSettings};

fn small(goal: Goal) -> SearchSettings {
    small_with(goal, ShellSettings::default())
}

fn small_with(goal: Goal, shell: ShellSettings) -> SearchSettings {
    SearchSettings {
        workspace: Workspace::table2(),
        goal,
        levels: [1, 4, 1, 1, 2], // theta0 = 40, 55, 70, 85 deg; n = 10, 24
        refine: 2,
        refine_halvings: 2,
        keep: 5,
        shell,
    }
}

/// On a small grid, under either reading: ranked by score, feasibility is
/// `score > 1`, the refinement never loses to the grid, and every reported
/// motion is what [`predict`] gives for its design (with the search's
/// reading).
#[test]
fn small_search_is_consistent() {
    let goal = Goal::default();
    for reading in Reading::ALL {
        let shell = reading.settings();
        let r = search(&CALIBRATED, &small_with(goal, shell)).unwrap();
        assert_eq!(r.grid_evaluated + r.skipped, 8);
        assert!(!r.best.is_empty() && r.best.len() <= 5);
        assert!(r.best.windows(2).all(|w| w[0].score >= w[1].score));
        assert!(r.refine_evaluated > 0);
        let grid_best = {
            let mut s = small_with(goal, shell);
            s.refine = 0;
            search(&CALIBRATED, &s).unwrap().best[0].score
        };
        assert!(r.best[0].score >= grid_best, "{reading}");
        for m in &r.best {
            assert_eq!(m.feasible, m.score > 1.0, "{m:?}");
            let again = predict(&m.design, &CALIBRATED, &shell, &goal).unwrap();
            assert_eq!(again, *m, "{reading}");
            assert!(m.design.theta0 >= 40f64.to_radians() - 1e-12);
            assert!(m.design.theta0 <= 85f64.to_radians() + 1e-12);
        }
        assert_eq!(r.diverged, 0, "{reading}");
    }
    // the default search runs the printed reading
    let a = search(&CALIBRATED, &small(goal)).unwrap();
    let b = search(&CALIBRATED, &small_with(goal, ShellSettings::printed())).unwrap();
    assert_eq!(a.best, b.best);
}

/// The consistent reading: pure rotation needs the translation's zero
/// crossing (Fig. 5), which this reading keeps at one theta0 for every
/// pressure (about 49 deg at 1 bar with the calibrated moduli): the best
/// design lies near it and meets the goal over the whole ramp.
#[test]
fn consistent_reading_search_finds_the_zero_crossing() {
    let r = search(
        &CALIBRATED,
        &small_with(Goal::default(), ShellSettings::consistent()),
    )
    .unwrap();
    let t = r.best[0].design.theta0.to_degrees();
    assert!(t > 45.0 && t < 60.0, "{:?}", r.best[0]);
    assert!(r.best[0].feasible, "{:?}", r.best[0]);
}

/// A looser goal is met by some designs; they are ranked first.
#[test]
fn loose_goal_finds_feasible_designs() {
    let goal = Goal {
        min_rotation: 5f64.to_radians(),
        max_translation: 0.5e-3,
        pressure: 1e5,
    };
    let mut s = small(goal);
    s.levels[1] = 10; // theta0 every 5 deg
    let r = search(&CALIBRATED, &s).unwrap();
    assert!(r.grid_feasible > 0);
    assert!(r.best[0].feasible);
    assert!(r.best[0].max_abs_phi_z > goal.min_rotation);
    assert!(r.best[0].max_abs_u_z < goal.max_translation);
}

fn r1_initial_and_calibrated(s: &ShellSettings) -> (f64, f64) {
    let r1 = MeasuredActuator::from_table("R1", 4.0, 70.0, 1.0, 3.0, 12, &[1.0]);
    let g = Goal::default();
    let cal = predict(&r1.design, &CALIBRATED, s, &g).unwrap();
    let ini = predict(&r1.design, &Materials::TABLE1, s, &g).unwrap();
    assert!(cal.phi_z < -10f64.to_radians() && ini.phi_z < -10f64.to_radians());
    (ini.u_z, cal.u_z)
}

/// Eqs. 9-10 as printed (the default): the calibrated model turns R1 the paper's way
/// (negative phi_z, tens of degrees) and flips the sign of its translation
/// against the initial model, as the paper observed for R1 (Fig. 10).
#[test]
fn r1_translation_flips_with_calibration_printed_reading() {
    let (ini, cal) = r1_initial_and_calibrated(&ShellSettings::printed());
    assert!(cal * ini < 0.0, "{cal} {ini}");
}

/// The consistent reading: R1 (70 deg) lies above the zero-translation
/// angle for both material sets (43 deg Table I, 49 deg calibrated, at
/// 1 bar), so calibration shrinks its shortening but does not flip it: it
/// misses the paper's observation (Fig. 10) that the initial model
/// translates R1 the wrong way.
#[test]
fn r1_translation_shrinks_with_calibration_consistent_reading() {
    let (ini, cal) = r1_initial_and_calibrated(&ShellSettings::consistent());
    assert!(ini < 0.0 && cal < 0.0, "{cal} {ini}");
    assert!(cal.abs() < 0.8 * ini.abs(), "{cal} {ini}");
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

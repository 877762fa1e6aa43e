//! The documented caps on the sizes that set a run's work: every size above
//! its cap is refused by the settings' `validate` (and so by the runs that
//! call it) with `WrenError::TooLarge` naming the field, the value and the
//! cap, at once and before anything is allocated; a size at its cap is
//! accepted. Also the leg angle in degrees (`theta0_from_degrees`).
use softskin_wren::accuracy::{
    condition14, Inaccuracies, Sampling, Workspace, MAX_DESIGNS, MAX_DNU, MAX_LEVELS,
    MAX_PRESSURES, MAX_THETA0_LEVELS,
};
use softskin_wren::chamber::{theta0_from_degrees, Design, Materials, THETA0_DEG_RANGE};
use softskin_wren::design::{
    search, SearchSettings, CALIBRATED, MAX_GRID_DESIGNS, MAX_REFINE, MAX_REFINE_HALVINGS,
    MAX_SEARCH_LEVELS,
};
use softskin_wren::kinematics::{fig3_family, Fig3Settings, MAX_FIG3_POINTS, MAX_FIG3_TOTAL};
use softskin_wren::shell::{simulate, ShellSettings, MAX_LOAD_STEPS, MAX_NODES};
use softskin_wren::WrenError;
use std::time::{Duration, Instant};

/// `r` is `TooLarge` for `field` with `value` and `cap`, and its message
/// names all three.
fn too_large<T: std::fmt::Debug>(
    r: Result<T, WrenError>,
    field: &'static str,
    value: usize,
    cap: usize,
) {
    let e = r.expect_err(field);
    assert_eq!(e, WrenError::TooLarge { field, value, cap });
    let msg = e.to_string();
    assert_eq!(msg, format!("{field} = {value} is above its cap of {cap}"));
}

/// Runs `f` and checks it returned at once (no work was started).
fn quick<T>(what: &str, f: impl FnOnce() -> T) -> T {
    let t = Instant::now();
    let r = f();
    assert!(
        t.elapsed() < Duration::from_millis(500),
        "{what}: took {:?}",
        t.elapsed()
    );
    r
}

fn table1() -> Design {
    Design::table1(55f64.to_radians())
}

#[test]
fn caps_are_generous_multiples_of_the_defaults() {
    let s = ShellSettings::default();
    assert_eq!(MAX_LOAD_STEPS, 100 * s.load_steps);
    assert_eq!(MAX_NODES, 100 * s.nodes);
    let a = Sampling::default();
    assert_eq!(MAX_THETA0_LEVELS, 100 * a.theta0_levels);
    assert_eq!(MAX_PRESSURES, 100 * a.pressures.len());
    assert_eq!(
        MAX_DESIGNS,
        100 * a.theta0_levels * a.levels.pow(4),
        "100 x the default designs"
    );
    assert!(MAX_LEVELS >= 10 * a.levels && MAX_DNU >= 10 * a.dnu.len());
    let d = SearchSettings::default();
    assert_eq!(MAX_GRID_DESIGNS, 100 * d.levels.iter().product::<usize>());
    assert_eq!(MAX_REFINE, 100 * d.refine);
    assert!(MAX_SEARCH_LEVELS >= 100 * d.levels.iter().max().copied().unwrap_or(0));
    assert!(MAX_REFINE_HALVINGS >= 5 * d.refine_halvings);
    let f = Fig3Settings::default();
    assert_eq!(MAX_FIG3_POINTS, 100 * f.points);
    assert_eq!(MAX_FIG3_TOTAL, 100 * f.points * f.theta0.len());
}

#[test]
fn shell_counts_above_their_caps_are_refused() {
    let m = Materials::TABLE1;
    for (steps, nodes, field, value, cap) in [
        (
            1_000_000_000,
            21,
            "load_steps",
            1_000_000_000,
            MAX_LOAD_STEPS,
        ),
        (
            MAX_LOAD_STEPS + 1,
            21,
            "load_steps",
            MAX_LOAD_STEPS + 1,
            MAX_LOAD_STEPS,
        ),
        (usize::MAX, 21, "load_steps", usize::MAX, MAX_LOAD_STEPS),
        (200, MAX_NODES + 1, "nodes", MAX_NODES + 1, MAX_NODES),
        (200, usize::MAX, "nodes", usize::MAX, MAX_NODES),
    ] {
        let s = ShellSettings {
            load_steps: steps,
            nodes,
            ..ShellSettings::default()
        };
        too_large(s.validate(), field, value, cap);
        too_large(
            quick(field, || simulate(&table1(), &m, &s)),
            field,
            value,
            cap,
        );
    }
    // the lower bounds stay Invalid, named
    for (s, field) in [
        (
            ShellSettings {
                load_steps: 0,
                ..ShellSettings::default()
            },
            "load_steps",
        ),
        (
            ShellSettings {
                nodes: 2,
                ..ShellSettings::default()
            },
            "nodes",
        ),
    ] {
        assert!(
            matches!(s.validate(), Err(WrenError::Invalid { field: f, .. }) if f == field),
            "{field}"
        );
    }
}

#[test]
fn shell_counts_at_their_caps_run() {
    let m = Materials::TABLE1;
    let at_cap = ShellSettings {
        load_steps: MAX_LOAD_STEPS,
        ..ShellSettings::default()
    };
    assert_eq!(at_cap.validate(), Ok(()));
    let sim = simulate(&table1(), &m, &at_cap).unwrap();
    assert_eq!(sim.pressure.len(), MAX_LOAD_STEPS + 1);
    // the same top as the default run, to the discretisation
    let base = simulate(&table1(), &m, &ShellSettings::default()).unwrap();
    assert!((sim.final_phi_z() - base.final_phi_z()).abs() < 1e-3);
    let nodes = ShellSettings {
        nodes: MAX_NODES,
        ..ShellSettings::default()
    };
    assert_eq!(nodes.validate(), Ok(()));
    // that many nodes need far more load steps: a clear divergence, not a hang
    let t = Instant::now();
    let r = simulate(&table1(), &m, &nodes);
    assert!(
        matches!(r, Err(WrenError::Diverged { .. })) || r.is_ok(),
        "{r:?}"
    );
    assert!(t.elapsed() < Duration::from_secs(30));
}

#[test]
fn sampling_sizes_above_their_caps_are_refused() {
    let run = |s: &Sampling| {
        condition14(
            &Workspace::table2(),
            s,
            &Materials::TABLE1,
            &Inaccuracies::default(),
            &ShellSettings::default(),
        )
    };
    let d = Sampling::default();
    let cases: Vec<(Sampling, &str, usize, usize)> = vec![
        (
            Sampling {
                theta0_levels: 1_000_000_000,
                ..d.clone()
            },
            "theta0_levels",
            1_000_000_000,
            MAX_THETA0_LEVELS,
        ),
        (
            Sampling {
                levels: 1_000_000_000,
                ..d.clone()
            },
            "levels",
            1_000_000_000,
            MAX_LEVELS,
        ),
        (
            Sampling {
                levels: MAX_LEVELS + 1,
                ..d.clone()
            },
            "levels",
            MAX_LEVELS + 1,
            MAX_LEVELS,
        ),
        (
            Sampling {
                theta0_levels: MAX_THETA0_LEVELS,
                levels: 3,
                ..d.clone()
            },
            "designs (theta0_levels * levels^4)",
            MAX_THETA0_LEVELS * 81,
            MAX_DESIGNS,
        ),
        (
            Sampling {
                theta0_levels: 1,
                levels: MAX_LEVELS,
                ..d.clone()
            },
            "designs (theta0_levels * levels^4)",
            MAX_LEVELS.pow(4),
            MAX_DESIGNS,
        ),
        (
            Sampling {
                pressures: vec![1e4; MAX_PRESSURES + 1],
                ..d.clone()
            },
            "pressures",
            MAX_PRESSURES + 1,
            MAX_PRESSURES,
        ),
        (
            Sampling {
                dnu: vec![0.1; MAX_DNU + 1],
                ..d.clone()
            },
            "dnu",
            MAX_DNU + 1,
            MAX_DNU,
        ),
    ];
    for (s, field, value, cap) in cases {
        too_large(s.validate(), field, value, cap);
        too_large(quick(field, || run(&s)), field, value, cap);
    }
    // zero levels are named, not treated as one
    for s in [
        Sampling {
            levels: 0,
            ..d.clone()
        },
        Sampling {
            theta0_levels: 0,
            ..d.clone()
        },
    ] {
        assert!(matches!(s.validate(), Err(WrenError::Invalid { .. })));
    }
    // the sampling's shell settings go through the same check
    let r = quick("shell", || {
        condition14(
            &Workspace::table2(),
            &d,
            &Materials::TABLE1,
            &Inaccuracies::default(),
            &ShellSettings {
                load_steps: usize::MAX,
                ..ShellSettings::default()
            },
        )
    });
    too_large(r, "load_steps", usize::MAX, MAX_LOAD_STEPS);
    // at the caps of the lists (with one design) the sampling is accepted
    let wide = Sampling {
        theta0_levels: 1,
        levels: 1,
        pressures: vec![1e5; MAX_PRESSURES],
        dnu: vec![0.1; MAX_DNU],
        reference_dnu: 0.1,
    };
    assert_eq!(wide.validate(), Ok(()));
    let c = run(&wide).unwrap();
    assert_eq!(c.evaluated, MAX_PRESSURES);
    assert_eq!(c.de_max_joint[0].len(), MAX_DNU);
}

#[test]
fn search_sizes_above_their_caps_are_refused() {
    let d = SearchSettings::default();
    let names = [
        "levels.t0",
        "levels.theta0",
        "levels.t_vw",
        "levels.w_vw",
        "levels.n",
    ];
    for (k, &name) in names.iter().enumerate() {
        let mut s = d;
        s.levels = [1; 5];
        s.levels[k] = 1_000_000_000;
        too_large(s.validate(), name, 1_000_000_000, MAX_SEARCH_LEVELS);
        too_large(
            quick(name, || search(&CALIBRATED, &s)),
            name,
            1_000_000_000,
            MAX_SEARCH_LEVELS,
        );
        s.levels[k] = 0;
        assert!(
            matches!(s.validate(), Err(WrenError::Invalid { field, .. }) if field == name),
            "{name}"
        );
    }
    let mut s = d;
    s.levels = [MAX_SEARCH_LEVELS, MAX_SEARCH_LEVELS, 1, 1, 1];
    let grid = MAX_SEARCH_LEVELS * MAX_SEARCH_LEVELS;
    too_large(
        s.validate(),
        "levels (grid designs)",
        grid,
        MAX_GRID_DESIGNS,
    );
    // every entry at its cap: the product is far beyond (no overflow)
    s.levels = [MAX_SEARCH_LEVELS; 5];
    too_large(
        quick("grid", || search(&CALIBRATED, &s)),
        "levels (grid designs)",
        MAX_SEARCH_LEVELS.pow(5),
        MAX_GRID_DESIGNS,
    );
    let s = SearchSettings {
        refine: 1_000_000_000,
        ..d
    };
    too_large(
        quick("refine", || search(&CALIBRATED, &s)),
        "refine",
        1_000_000_000,
        MAX_REFINE,
    );
    let s = SearchSettings {
        refine_halvings: MAX_REFINE_HALVINGS + 1,
        ..d
    };
    too_large(
        s.validate(),
        "refine_halvings",
        MAX_REFINE_HALVINGS + 1,
        MAX_REFINE_HALVINGS,
    );
}

#[test]
fn fig3_points_above_their_caps_are_refused() {
    let d = Fig3Settings::default();
    let s = Fig3Settings {
        points: 1_000_000_000,
        ..d.clone()
    };
    too_large(
        quick("points", || fig3_family(&s)),
        "points",
        1_000_000_000,
        MAX_FIG3_POINTS,
    );
    let s = Fig3Settings {
        points: MAX_FIG3_POINTS,
        theta0: vec![1.0; 10],
        ..d.clone()
    };
    too_large(
        fig3_family(&s),
        "points (all curves)",
        10 * MAX_FIG3_POINTS,
        MAX_FIG3_TOTAL,
    );
    let s = Fig3Settings {
        points: MAX_FIG3_POINTS,
        theta0: vec![1.0; MAX_FIG3_TOTAL / MAX_FIG3_POINTS],
        ..d
    };
    let f = fig3_family(&s).unwrap();
    assert_eq!(f.len(), 9);
}

#[test]
fn theta0_in_degrees_is_checked_in_degrees() {
    assert_eq!(THETA0_DEG_RANGE, (0.0, 180.0));
    for ok in [1e-9, 1.0, 55.0, 90.0, 179.0, 179.999_999] {
        let r = theta0_from_degrees("theta0_deg", ok).unwrap();
        assert!((r - ok.to_radians()).abs() < 1e-15);
        assert_eq!(Design::table1(r).validate(), Ok(()));
    }
    for bad in [0.0, -30.0, 180.0, 200.0, 1e300, f64::NAN, f64::INFINITY] {
        match theta0_from_degrees("theta0_deg", bad) {
            Err(e @ WrenError::Invalid { .. }) => {
                let WrenError::Invalid { field, value, .. } = e else {
                    unreachable!()
                };
                assert_eq!(field, "theta0_deg");
                assert!(
                    value.to_bits() == bad.to_bits(),
                    "the value as given, in deg"
                );
                let msg = e.to_string();
                assert!(msg.contains("between 0 and 180 deg"), "{msg}");
                assert!(!msg.contains("rad") && !msg.contains("pi"), "{msg}");
            }
            other => panic!("{bad}: {other:?}"),
        }
    }
    // the field is the caller's name for the angle
    let e = theta0_from_degrees("theta0_max_deg", 190.0).unwrap_err();
    assert!(
        e.to_string().starts_with("invalid theta0_max_deg = 190"),
        "{e}"
    );
}

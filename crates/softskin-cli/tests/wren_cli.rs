//! `softskin wren simulate`: the text and JSON outputs, and a one-line
//! error with exit 2 on bad input.

mod common;
use common::softskin;

#[test]
fn json_has_the_final_motion_and_the_series() {
    let (code, out, err) = softskin(&[
        "wren", "simulate", "--theta0", "55", "--steps", "100", "--nodes", "11", "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).expect("json");
    assert_eq!(v["theta0_deg"], 55.0);
    assert_eq!(v["pressure_pa"], 1e5);
    assert_eq!(v["load_steps"], 100);
    assert_eq!(v["nodes"], 11);
    assert_eq!(v["reading"], "printed");
    let u_z = v["u_z_mm"].as_f64().expect("u_z_mm");
    let phi = v["phi_z_deg"].as_f64().expect("phi_z_deg");
    // the printed reading (the default) keeps 55 deg near Fig. 5's zero
    // translation at 1 bar (0.43 mm with I = 100, J = 11; 0.36 mm at the
    // paper's I = 200, J = 21)
    assert!(u_z.abs() < 0.5, "55 deg is near Fig. 5's zero: {u_z} mm");
    assert!(phi.abs() > 10.0, "but turns tens of degrees: {phi} deg");
    assert!(v["stability_number"].as_f64().expect("stability") <= 1.0);
    let series = &v["series"];
    for key in ["pressure_pa", "u_z_mm", "phi_z_deg"] {
        assert_eq!(series[key].as_array().expect(key).len(), 101, "{key}");
    }
    let last = series["phi_z_deg"][100].as_f64().expect("last");
    assert!((last - phi).abs() < 1e-12);
    assert_eq!(series["pressure_pa"][0], 0.0);
}

#[test]
fn text_reports_the_top() {
    let (code, out, err) = softskin(&["wren", "simulate", "--theta0", "70", "--pressure", "5e4"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("theta0 = 70 deg"), "{out}");
    assert!(out.contains("u_z = ") && out.contains(" mm"), "{out}");
    assert!(out.contains("phi_z = ") && out.contains(" deg"), "{out}");
}

#[test]
fn bad_theta0_is_one_line_and_exit_2() {
    for bad in ["0", "180", "-30"] {
        let (code, out, err) = softskin(&["wren", "simulate", "--theta0", bad]);
        assert_eq!(code, 2, "{bad}: {err}");
        assert!(out.is_empty());
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
        assert!(err.starts_with("softskin: error: --theta0"), "{err}");
    }
    let (code, _, err) = softskin(&["wren", "simulate", "--theta0", "55", "--nodes", "2"]);
    assert_eq!(code, 2);
    assert!(err.contains("nodes"), "{err}");
}

#[test]
fn theta0_out_of_range_is_refused_in_degrees() {
    for (bad, shown) in [
        ("200", "200"),
        ("180", "180"),
        ("0", "0"),
        ("-30", "-30"),
        ("1e300", "1e300"),
        ("nan", "NaN"),
    ] {
        let (code, out, err) = softskin(&["wren", "simulate", "--theta0", bad]);
        assert_eq!(code, 2, "{bad}: {err}");
        assert!(out.is_empty(), "{out}");
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
        let line = err.trim_end();
        assert!(
            line.starts_with(&format!("softskin: error: --theta0 {shown}")),
            "{line}"
        );
        assert!(
            line.contains("strictly between 0 and 180 deg"),
            "the range in degrees: {line}"
        );
        assert!(line.contains(&format!("got {shown} deg")), "{line}");
        // nothing in radians: not the library's (0, pi) rad, not 3.49
        assert!(!line.contains("rad") && !line.contains("pi"), "{line}");
        assert!(!line.contains("3.49"), "{line}");
    }
    // just inside the range runs
    let (code, out, err) = softskin(&[
        "wren", "simulate", "--theta0", "179", "--steps", "20", "--nodes", "5",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("theta0 = 179 deg"), "{out}");
}

/// Runs `softskin args...` under the 1 GiB cap when prlimit can cap a
/// child here, else plainly: (exit code, stdout, stderr, whether capped).
fn softskin_capped(args: &[&str]) -> (i32, String, String, bool) {
    match common::prlimit() {
        Some(p) => {
            let out = common::softskin_capped(&p, args);
            (
                out.status.code().unwrap_or(-1),
                String::from_utf8_lossy(&out.stdout).into_owned(),
                String::from_utf8_lossy(&out.stderr).into_owned(),
                true,
            )
        }
        None => {
            let (code, out, err) = softskin(args);
            (code, out, err, false)
        }
    }
}

#[test]
fn sizes_above_their_caps_are_refused_at_once_under_1_gib() {
    use softskin_wren::accuracy::{MAX_DESIGNS, MAX_LEVELS, MAX_THETA0_LEVELS};
    use softskin_wren::design::{MAX_GRID_DESIGNS, MAX_REFINE, MAX_SEARCH_LEVELS};
    use softskin_wren::shell::{MAX_LOAD_STEPS, MAX_NODES};
    let cases: Vec<(Vec<&str>, String)> = vec![
        (
            vec!["wren", "simulate", "--theta0", "55", "--steps", "1000000000"],
            format!("--steps 1000000000: load_steps = 1000000000 is above its cap of {MAX_LOAD_STEPS}"),
        ),
        (
            vec!["wren", "simulate", "--theta0", "55", "--nodes", "18446744073709551615"],
            format!("--nodes 18446744073709551615: nodes = 18446744073709551615 is above its cap of {MAX_NODES}"),
        ),
        (
            vec!["wren", "accuracy", "--levels", "1000000000"],
            format!("--levels 1000000000: levels = 1000000000 is above its cap of {MAX_LEVELS}"),
        ),
        (
            vec!["wren", "accuracy", "--theta0-levels", "1000000000"],
            format!("--theta0-levels 1000000000: theta0_levels = 1000000000 is above its cap of {MAX_THETA0_LEVELS}"),
        ),
        (
            vec!["wren", "accuracy", "--theta0-levels", "1000", "--levels", "20"],
            format!(
                "--theta0-levels 1000 --levels 20: designs (theta0_levels * levels^4) = 160000000 is above its cap of {MAX_DESIGNS}"
            ),
        ),
        (
            vec!["wren", "design", "--levels", "3,1000000000,3,3,8"],
            format!(
                "--levels 3,1000000000,3,3,8: levels.theta0 = 1000000000 is above its cap of {MAX_SEARCH_LEVELS}"
            ),
        ),
        (
            vec!["wren", "design", "--levels", "1000,1000,1,1,1"],
            format!("--levels 1000,1000,1,1,1: levels (grid designs) = 1000000 is above its cap of {MAX_GRID_DESIGNS}"),
        ),
        (
            vec!["wren", "design", "--refine", "1000000000"],
            format!("--refine 1000000000: refine = 1000000000 is above its cap of {MAX_REFINE}"),
        ),
    ];
    for (args, message) in cases {
        let t = std::time::Instant::now();
        let (code, out, err, capped) = softskin_capped(&args);
        let took = t.elapsed();
        assert_eq!(code, 2, "{args:?} (capped: {capped}): {err}");
        assert!(out.is_empty(), "{out}");
        assert_eq!(
            err.trim_end(),
            format!("softskin: error: {message}"),
            "{args:?}"
        );
        assert!(
            took < std::time::Duration::from_secs(5),
            "{args:?}: {took:?}"
        );
    }
    // zero is still named as such
    let (code, _, err, _) = softskin_capped(&["wren", "accuracy", "--levels", "0"]);
    assert_eq!(code, 2);
    assert!(
        err.starts_with("softskin: error: --levels 0: invalid levels = 0"),
        "{err}"
    );
}

#[test]
fn the_help_states_the_caps_the_library_enforces() {
    use softskin_wren::accuracy::{MAX_DESIGNS, MAX_LEVELS, MAX_THETA0_LEVELS};
    use softskin_wren::design::{MAX_GRID_DESIGNS, MAX_REFINE, MAX_SEARCH_LEVELS};
    use softskin_wren::shell::{MAX_LOAD_STEPS, MAX_NODES};
    let help = |cmd: &str| {
        let (code, out, err) = softskin(&["wren", cmd, "--help"]);
        assert_eq!(code, 0, "{err}");
        out.split_whitespace().collect::<Vec<_>>().join(" ")
    };
    let sim = help("simulate");
    assert!(sim.contains(&format!("(1 to {MAX_LOAD_STEPS})")), "{sim}");
    assert!(sim.contains(&format!("(3 to {MAX_NODES})")), "{sim}");
    assert!(
        sim.contains("in degrees, strictly between 0 and 180"),
        "{sim}"
    );
    let acc = help("accuracy");
    assert!(
        acc.contains(&format!("(1 to {MAX_THETA0_LEVELS})")),
        "{acc}"
    );
    assert!(acc.contains(&format!("1 to {MAX_LEVELS},")), "{acc}");
    assert!(
        acc.contains(&format!("at most {MAX_DESIGNS} designs")),
        "{acc}"
    );
    let des = help("design");
    assert!(
        des.contains(&format!("each 1 to {MAX_SEARCH_LEVELS}")),
        "{des}"
    );
    assert!(
        des.contains(&format!("at most {MAX_GRID_DESIGNS} designs")),
        "{des}"
    );
    assert!(des.contains(&format!("(at most {MAX_REFINE})")), "{des}");
}

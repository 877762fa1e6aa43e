//! `--reading printed|consistent` on every `softskin wren` subcommand
//! (issue 17 item 2): the default is `printed`, the JSON names the reading
//! used, the two readings give different results, and a bad value is one
//! line with exit 2.

mod common;
use common::softskin;

/// Each subcommand with small, fast arguments (`--json` is appended).
const COMMANDS: [&[&str]; 5] = [
    &["wren", "simulate", "--theta0", "55"],
    &["wren", "identify"],
    &["wren", "accuracy", "--theta0-levels", "2"],
    &["wren", "calibrate", "--noise-free"],
    &[
        "wren",
        "design",
        "--levels",
        "1,3,1,1,2",
        "--refine",
        "1",
        "--keep",
        "2",
    ],
];

fn json(args: &[&str], reading: Option<&str>) -> serde_json::Value {
    let mut a = args.to_vec();
    if let Some(r) = reading {
        a.extend(["--reading", r]);
    }
    a.push("--json");
    let (code, out, err) = softskin(&a);
    assert_eq!(code, 0, "{a:?}: {err}");
    serde_json::from_str(&out).expect("json")
}

/// `v` without its `reading` field.
fn without_reading(mut v: serde_json::Value) -> serde_json::Value {
    v.as_object_mut().expect("object").remove("reading");
    v
}

#[test]
fn every_subcommand_takes_the_reading_and_names_it() {
    for args in COMMANDS {
        let default = json(args, None);
        let printed = json(args, Some("printed"));
        let consistent = json(args, Some("consistent"));
        assert_eq!(default["reading"], "printed", "{args:?}");
        assert_eq!(printed["reading"], "printed", "{args:?}");
        assert_eq!(consistent["reading"], "consistent", "{args:?}");
        assert_eq!(default, printed, "{args:?}: the default is printed");
        assert_ne!(
            without_reading(printed),
            without_reading(consistent),
            "{args:?}: the reading changes the result"
        );
    }
}

#[test]
fn simulate_readings_against_fig5() {
    // 55 deg at 1 bar: near Fig. 5's zero translation under the printed
    // reading (0.36 mm), shortened by ~2 mm under the consistent one
    let p = json(COMMANDS[0], Some("printed"));
    let c = json(COMMANDS[0], Some("consistent"));
    let u = |v: &serde_json::Value| v["u_z_mm"].as_f64().expect("u_z_mm");
    assert!(u(&p).abs() < 0.5, "{}", u(&p));
    assert!(u(&c) < -1.5 && u(&c) > -2.5, "{}", u(&c));
    let (code, out, err) = softskin(&[
        "wren",
        "simulate",
        "--theta0",
        "55",
        "--reading",
        "consistent",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("consistent reading"), "{out}");
}

#[test]
fn identify_condition15_follows_the_reading() {
    // C1: condition (15) holds from 0.7 bar under the printed reading (the
    // translation row from 0.2 bar), never under the consistent one (its
    // translation row never holds); Table III: 0.5 bar
    let p = json(COMMANDS[1], Some("printed"));
    let c = json(COMMANDS[1], Some("consistent"));
    let c1 = |v: &serde_json::Value| v["actuators"][0].clone();
    assert_eq!(c1(&p)["condition15_min_pressure_bar"], 0.7);
    assert_eq!(c1(&p)["condition15_u_z_min_pressure_bar"], 0.2);
    assert!(c1(&c)["condition15_min_pressure_bar"].is_null());
    assert!(c1(&c)["condition15_u_z_min_pressure_bar"].is_null());
    // the identifiable set is the paper's under both
    for v in [&p, &c] {
        assert_eq!(v["identifiable"], serde_json::json!(["E_tb", "G_tb"]));
    }
}

#[test]
fn a_bad_reading_is_one_line_and_exit_2() {
    for args in COMMANDS {
        let mut a = args.to_vec();
        a.extend(["--reading", "Printed"]);
        let (code, out, err) = softskin(&a);
        assert_eq!(code, 2, "{a:?}: {err}");
        assert!(out.is_empty(), "{out}");
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
        assert!(err.starts_with("softskin: error:"), "{err}");
        assert!(
            err.contains("--reading")
                && err.contains("\"Printed\"")
                && err.contains("printed, consistent"),
            "names the flag, the value and the choices: {err}"
        );
    }
}

#[test]
fn the_help_names_the_readings_and_the_default() {
    for sub in ["simulate", "identify", "accuracy", "calibrate", "design"] {
        let (code, out, err) = softskin(&["wren", sub, "--help"]);
        assert_eq!(code, 0, "{err}");
        assert!(out.contains("--reading"), "{sub}: {out}");
        assert!(out.contains("[default: printed]"), "{sub}: {out}");
        assert!(out.contains("consistent"), "{sub}: {out}");
    }
}

//! `softskin wren identify | accuracy | calibrate | design`: outputs, and a
//! one-line error with a non-zero exit on bad input.

mod common;
use common::softskin;

#[test]
fn identify_finds_e_tb_and_g_tb() {
    let (code, out, err) = softskin(&["wren", "identify", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).expect("json");
    assert_eq!(v["identifiable"], serde_json::json!(["E_tb", "G_tb"]));
    let acts = v["actuators"].as_array().expect("actuators");
    assert_eq!(acts.len(), 3);
    assert_eq!(acts[0]["name"], "C1");
    let (code, out, _) = softskin(&["wren", "identify"]);
    assert_eq!(code, 0);
    assert!(out.contains("identifiable: E_tb, G_tb"), "{out}");
    // a condition that never holds on the ramp says so (the JSON's null),
    // one that does gives its pressure
    for (a, line) in acts
        .iter()
        .zip(out.lines().filter(|l| l.contains("condition (15)")))
    {
        match a["condition15_min_pressure_bar"].as_f64() {
            None => assert!(
                line.contains("dnu = 0.1) never holds on the ramp"),
                "{line}"
            ),
            Some(p) => assert!(line.contains(&format!("holds from {p:.1} bar")), "{line}"),
        }
    }
    assert!(!out.contains("holds from never"), "{out}");
}

fn accuracy_json(reading: &str) -> serde_json::Value {
    let (code, out, err) = softskin(&[
        "wren",
        "accuracy",
        "--theta0-levels",
        "2",
        "--reading",
        reading,
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).expect("json");
    assert_eq!(v["reading"], reading);
    assert_eq!(v["theta0_deg"].as_array().expect("theta0").len(), 2);
    v
}

fn f(x: &serde_json::Value) -> f64 {
    x.as_f64().expect("f64")
}

/// The default (printed) reading: at 85 deg the worst corner is the
/// paper's (P = 1 bar, t0 = 3 mm, t_vw = 1 mm, w_vw = 2.5 mm, n = 10), and
/// both rows of condition (14) grow with theta0 (Fig. 6: 846 and 221 MPa
/// at 85 deg).
#[test]
fn accuracy_reports_the_worst_corner() {
    let (code, out, err) = softskin(&["wren", "accuracy", "--theta0-levels", "2", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).expect("json");
    assert_eq!(v, accuracy_json("printed"));
    let w = &v["worst_per_theta0"][1];
    assert_eq!(w["pressure_bar"], 1.0);
    assert_eq!(w["design"]["n"], 10);
    assert_eq!(w["design"]["t0_mm"], 3.0);
    assert_eq!(w["design"]["t_vw_mm"], 1.0);
    assert_eq!(w["design"]["w_vw_mm"], 2.5);
    let phi = v["de_max_phi_z_mpa"].as_array().expect("de phi");
    let uz = v["de_max_u_z_mpa"].as_array().expect("de u_z");
    assert!(f(&phi[1]) > f(&phi[0]) && f(&uz[1]) > f(&uz[0]));
    assert!(f(&uz[1]) > 500.0 && f(&phi[1]) > 100.0, "{uz:?} {phi:?}");
    assert_eq!(f(&v["reduced_workspace_de_max_mpa"]), f(&phi[1]));
}

/// The consistent reading: at 85 deg the worst corner has n = 24, and the
/// translation row admits no dE (pressure and design noise exceed 0.3 mm).
#[test]
fn accuracy_consistent_reading() {
    let v = accuracy_json("consistent");
    let w = &v["worst_per_theta0"][1];
    assert_eq!(w["pressure_bar"], 1.0);
    assert_eq!(w["design"]["n"], 24);
    let phi = v["de_max_phi_z_mpa"].as_array().expect("de phi");
    assert!(f(&phi[1]) > f(&phi[0]));
    let uz = v["de_max_u_z_mpa"].as_array().expect("de u_z");
    assert!(f(&uz[1]) < 0.0 && f(&uz[0]) > 0.0);
    assert_eq!(f(&v["reduced_workspace_de_max_mpa"]), f(&uz[1]));
}

#[test]
fn calibrate_synthetic_recovers_the_truth() {
    let (code, out, err) = softskin(&[
        "wren",
        "calibrate",
        "--true-e-tb",
        "1.3",
        "--true-g-tb",
        "0.4",
        "--noise-free",
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).expect("json");
    assert_eq!(v["converged"], true);
    let p = v["parameters"].as_array().expect("parameters");
    assert_eq!(p[1]["name"], "E_tb");
    assert_eq!(p[1]["fitted"], true);
    assert!((p[1]["value"].as_f64().expect("E_tb") / 1.3e6 - 1.0).abs() < 1e-3);
    assert!((p[3]["value"].as_f64().expect("G_tb") / 0.4e6 - 1.0).abs() < 1e-3);
    assert_eq!(p[0]["fitted"], false);
    assert!(p[0]["std_dev"].is_null());
    for row in v["verification"].as_array().expect("verification") {
        let b = row["max_u_z_mm_before"].as_f64().expect("before");
        let a = row["max_u_z_mm_after"].as_f64().expect("after");
        assert!(a < 0.01 * b, "{row}");
    }
}

#[test]
fn calibrate_reads_a_csv() {
    let dir = std::env::temp_dir().join(format!("softskin-wren-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let path = dir.join("m.csv");
    // C1 measured values (from the model with E_tb = 1.05, G_tb = 0.47 MPa,
    // rounded): only their format matters here
    std::fs::write(
        &path,
        "# test\nactuator,t0_mm,theta0_deg,t_vw_mm,w_vw_mm,n,pressure_bar,u_z_mm,phi_z_deg\n\
         C1,3,70,1,2.5,10,0.5,0.10,-12.0\nC1,3,70,1,2.5,10,0.6,0.13,-14.3\nC1,3,70,1,2.5,10,0.7,0.16,-16.5\n",
    )
    .expect("write");
    let (code, out, err) = softskin(&[
        "wren",
        "calibrate",
        "--measurements",
        path.to_str().expect("utf8"),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("E_tb") && out.contains("(fitted)"), "{out}");
    std::fs::write(&path, "C1,3,70,1,2.5,10,0.5,abc,-12.0\n").expect("write");
    let (code, _, err) = softskin(&[
        "wren",
        "calibrate",
        "--measurements",
        path.to_str().expect("utf8"),
    ]);
    assert_eq!(code, 2);
    assert!(err.contains(":1:") && err.contains("field 8"), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn design_on_a_small_grid() {
    let (code, out, err) = softskin(&[
        "wren",
        "design",
        "--levels",
        "1,3,1,1,2",
        "--refine",
        "1",
        "--keep",
        "2",
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).expect("json");
    let best = v["best"].as_array().expect("best");
    assert_eq!(best.len(), 2);
    assert!(best[0]["score"].as_f64().expect("s") >= best[1]["score"].as_f64().expect("s"));
    assert!(best[0]["max_abs_phi_z_deg"].as_f64().expect("phi") > 1.0);
}

#[test]
fn bad_inputs_are_one_line_and_exit_2() {
    for args in [
        &["wren", "design", "--levels", "1,2,3"][..],
        &["wren", "design", "--levels", "1,0,1,1,1"][..],
        &["wren", "calibrate", "--true-e-tb", "-1"][..],
        &["wren", "identify", "--scaling", "bogus"][..],
        &["wren", "accuracy", "--dnu", "-0.1"][..],
        &["wren", "calibrate", "--measurements", "/nonexistent/m.csv"][..],
    ] {
        let (code, _, err) = softskin(args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{args:?}: {err}");
        assert!(err.starts_with("softskin: error:"), "{args:?}: {err}");
    }
}

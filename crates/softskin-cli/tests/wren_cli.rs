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
    let u_z = v["u_z_mm"].as_f64().expect("u_z_mm");
    let phi = v["phi_z_deg"].as_f64().expect("phi_z_deg");
    // the consistent reading (the default) shortens 55 deg by ~2 mm at 1 bar
    assert!(u_z < -1.0 && u_z > -3.0, "55 deg shortens ~2 mm: {u_z} mm");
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

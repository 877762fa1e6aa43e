//! The `softskin` binary: output, JSON contract, and one-line errors with a
//! non-zero exit on bad input.

mod common;
use common::softskin;

#[test]
fn mechanics_json_has_the_contract_fields() {
    let (code, out, err) = softskin(&[
        "mechanics",
        "--model",
        "parallel-dragonskin10",
        "--pressures",
        "100e3,0,0,0",
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).expect("json");
    let state = v["state"].as_array().expect("state array");
    assert_eq!(state.len(), 4);
    let kx = state[0].as_f64().unwrap();
    let lambda = state[2].as_f64().unwrap();
    assert!(kx > 0.5, "actuator 1 at psi = 0 bends toward +e1");
    assert!(lambda < 1.0);
    assert_eq!(v["converged"], true);
    assert_eq!(v["sensor_lengths"].as_array().unwrap().len(), 4);
    assert_eq!(v["actuator_lengths"].as_array().unwrap().len(), 4);
    assert_eq!(v["tensions"].as_array().unwrap().len(), 4);
    let pos = v["top_cap"]["position"].as_array().unwrap();
    assert!(pos[0].as_f64().unwrap() > 0.0 && pos[2].as_f64().unwrap() > 0.17);
    assert!(v["residual"].as_f64().unwrap() < 1e-10);
}

#[test]
fn mechanics_text_and_model_file() {
    let dir = std::env::temp_dir().join(format!("softskin-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("m.toml");
    let src = softskin_model_source();
    std::fs::write(&path, src).unwrap();
    let (code, out, err) = softskin(&[
        "mechanics",
        "--model",
        path.to_str().unwrap(),
        "--pressures",
        "0,150e3,0,0",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("state") && out.contains("top cap"), "{out}");
}

fn softskin_model_source() -> String {
    std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../fixtures/presets/twisting-dragonskin10.toml"
    ))
    .unwrap()
}

#[test]
fn bad_inputs_are_one_line_and_non_zero() {
    for args in [
        vec![
            "mechanics",
            "--model",
            "no-such-preset",
            "--pressures",
            "0,0,0,0",
        ],
        vec![
            "mechanics",
            "--model",
            "parallel-dragonskin10",
            "--pressures",
            "1,2,3",
        ],
        vec![
            "mechanics",
            "--model",
            "parallel-dragonskin10",
            "--pressures",
            "1,x,3,4",
        ],
        vec![
            "mechanics",
            "--model",
            "parallel-dragonskin10",
            "--pressures",
            "1,NaN,3,4",
        ],
        vec!["mechanics", "--model", "/nonexistent/model.toml"],
    ] {
        let (code, out, err) = softskin(&args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(out.is_empty());
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
        assert!(err.starts_with("softskin: error: "), "{err}");
    }
}

#[test]
fn a_bad_value_in_a_model_file_names_the_field() {
    let dir = std::env::temp_dir().join(format!("softskin-cli-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("bad.toml");
    let src = softskin_model_source().replacen("width = 0.010", "width = 0.0", 1);
    assert!(src.contains("width = 0.0"), "fixture changed: {src}");
    std::fs::write(&path, src).unwrap();
    let (code, _, err) = softskin(&["mechanics", "--model", path.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(err.contains("paths[0].sensor.width"), "{err}");
}

/// `mechanics` with `pressures` on `model`: (exit code, stdout, stderr).
fn mechanics(model: &str, pressures: &str) -> (i32, String, String) {
    softskin(&["mechanics", "--model", model, "--pressures", pressures])
}

#[test]
fn pressures_outside_the_models_limit_are_refused_naming_the_actuator() {
    let model = "parallel-dragonskin10";
    for (pressures, actuator, value, side) in [
        ("1e9,0,0,0", 1, "1000000000", "above the model's limit"),
        ("0,0,172376,0", 3, "172376", "above the model's limit"),
        ("-1,0,0,0", 1, "-1", "below 0"),
        ("0,0,0,-1e3", 4, "-1000", "below 0"),
        ("1e300,0,0,0", 1, "1e300", "above the model's limit"),
    ] {
        let (code, out, err) = mechanics(model, pressures);
        assert_eq!(code, 2, "{pressures}: {err}");
        assert!(out.is_empty(), "nothing solved: {out}");
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
        let want = format!(
            "softskin: error: --pressures: actuator {actuator} (path {actuator}): {value} Pa is {side}; \
             the pressures must lie in [0, 172375] Pa (0 to 172.4 kPa, limits.max_pressure of the model)"
        );
        assert_eq!(err.trim_end(), want, "{pressures}");
    }
    // a negative number alone parses as a number (and is out of range,
    // after the count)
    let (code, _, err) = softskin(&["mechanics", "--pressures", "-1"]);
    assert_eq!(code, 2);
    assert!(
        err.contains("expected 4 values (one per actuator), got 1"),
        "{err}"
    );
    let (code, _, err) = softskin(&["mechanics", "--pressures=-5,0,0,0"]);
    assert_eq!(code, 2);
    assert!(
        err.contains("actuator 1 (path 1): -5 Pa is below 0"),
        "{err}"
    );
    // the ends of the range are accepted
    for ok in ["0,0,0,0", "172375,0,0,0", "0,172375,0,0"] {
        let (code, out, err) = mechanics(model, ok);
        assert_eq!(code, 0, "{ok}: {err}");
        assert!(!out.contains("pressure outside"), "{out}");
    }
}

#[test]
fn the_limit_is_the_model_files_own() {
    let dir = std::env::temp_dir().join(format!("softskin-cli-limit-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("low-limit.toml");
    let src =
        softskin_model_source().replacen("max_pressure = 172375.0", "max_pressure = 50000.0", 1);
    assert!(src.contains("max_pressure = 50000.0"), "fixture changed");
    std::fs::write(&path, src).unwrap();
    let p = path.to_str().unwrap();
    let (code, _, err) = mechanics(p, "0,60e3,0,0");
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("actuator 2 (path 2): 60000 Pa is above the model's limit")
            && err.contains("[0, 50000] Pa (0 to 50.0 kPa"),
        "{err}"
    );
    let (code, _, err) = mechanics(p, "0,50e3,0,0");
    assert_eq!(code, 0, "{err}");
}

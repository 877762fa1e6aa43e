//! `softskin replay` with a model file that has an `[estimator]` section:
//! its values are used (and said), the flags win over them, and a bad
//! section is one error line naming its field.

use std::path::{Path, PathBuf};

mod common;
use common::softskin;

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!(
        "softskin-cli-replay-estimator-{}-{name}",
        std::process::id()
    ));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// The parallel Dragon Skin 10 preset with `[estimator]` `section` (TOML
/// lines) appended, written to `path`.
fn model_with(path: &Path, section: &str) {
    let text = softskin_model::preset_source("parallel-dragonskin10").unwrap();
    std::fs::write(path, format!("{text}\n[estimator]\n{section}")).unwrap();
}

fn simulated(d: &Path) -> PathBuf {
    let log = d.join("sweep.mcap");
    let (code, _, err) = softskin(&[
        "simulate",
        "--protocol",
        "sweep",
        "--noise",
        "0.1",
        "-o",
        s(&log),
        "--force",
    ]);
    assert_eq!(code, 0, "{err}");
    log
}

#[test]
fn a_model_with_an_estimator_section_replays_and_says_so() {
    let d = dir("ok");
    let log = simulated(&d);
    let model = d.join("calibrated.toml");
    model_with(
        &model,
        "model_error = [1.0, 1.0, 0.01, 0.05]\nmodel_error_ticks = 20.0\nsensor_noise = 2e-4\nexact_model_switch = 0.1\n",
    );
    let out = d.join("out.mcap");
    let (code, text, err) = softskin(&[
        "replay",
        s(&log),
        "-o",
        s(&out),
        "--model",
        s(&model),
        "--json",
        "--force",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(v["samples"]["output"], 44);
    let e = &v["estimator"];
    assert_eq!(
        e["model_error"]["value"],
        serde_json::json!([1.0, 1.0, 0.01, 0.05])
    );
    assert_eq!(e["model_error"]["source"], "model");
    assert_eq!(e["model_error_ticks"]["value"], 20.0);
    assert_eq!(e["model_error_ticks"]["source"], "model");
    assert_eq!(e["sensor_noise"]["value"], 2e-4);
    assert_eq!(e["sensor_noise"]["source"], "model");
    assert_eq!(e["model_error_pressure"]["source"], "default");
    assert_eq!(e["pressure_noise"]["source"], "default");
    assert_eq!(e["exact_model_switch"]["value"], 0.1);
    assert_eq!(e["exact_model_switch"]["source"], "model");
    // the flags win over the section
    let (code, text, err) = softskin(&[
        "replay",
        s(&log),
        "-o",
        s(&out),
        "--model",
        s(&model),
        "--json",
        "--force",
        "--model-error-ticks",
        "7",
        "--sensor-noise",
        "0.3",
        "--pressure-noise",
        "100",
        "--exact-model-switch",
        "0",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let e = &v["estimator"];
    assert_eq!(e["model_error_ticks"]["value"], 7.0);
    assert_eq!(e["model_error_ticks"]["source"], "option");
    assert!((e["sensor_noise"]["value"].as_f64().unwrap() - 3e-4).abs() < 1e-15);
    assert_eq!(e["sensor_noise"]["source"], "option");
    assert_eq!(e["pressure_noise"]["source"], "option");
    assert_eq!(e["exact_model_switch"]["value"], 0.0);
    assert_eq!(e["exact_model_switch"]["source"], "option");
    assert_eq!(e["model_error"]["source"], "model");
    // the text summary says it too
    let (code, text, err) = softskin(&[
        "replay",
        s(&log),
        "-o",
        s(&out),
        "--model",
        s(&model),
        "--force",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(
        text.contains("estimator:   sensor_noise 0.0002 m (model)")
            && text.contains("model_error_ticks 20 (model)")
            && text.contains("exact_model_switch 0.1 (model)"),
        "{text}"
    );
    // without a section: the defaults
    let (code, text, err) = softskin(&["replay", s(&log), "-o", s(&out), "--json", "--force"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(v["estimator"]["model_error"]["source"], "default");
    assert_eq!(v["estimator"]["exact_model_switch"]["source"], "default");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_bad_section_is_one_error_line_naming_the_field() {
    let d = dir("bad");
    let log = simulated(&d);
    for (section, field) in [
        ("model_error = [1.0, 1.0]\n", "estimator.model_error"),
        (
            "model_error = [1.0, 1.0, 0.01, -1.0]\n",
            "estimator.model_error",
        ),
        ("fault_window = 0\n", "estimator.fault_window"),
        ("pressure_noise = -5.0\n", "estimator.pressure_noise"),
        ("readmit_chi2 = 100.0\n", "estimator.readmit_chi2"),
        ("exact_model_switch = 0.6\n", "estimator.exact_model_switch"),
        // an unknown key: the parser names it
        ("sensor_nosie = 1e-4\n", "sensor_nosie"),
    ] {
        let model = d.join("bad.toml");
        model_with(&model, section);
        let out = d.join("o.mcap");
        let (code, text, err) = softskin(&["replay", s(&log), "-o", s(&out), "--model", s(&model)]);
        assert_ne!(code, 0, "{section}: {text}");
        assert_eq!(err.trim_end().lines().count(), 1, "{section}: {err}");
        assert!(
            err.starts_with("softskin: error: ") && err.contains(field),
            "{section}: {err}"
        );
        assert!(text.is_empty(), "{section}: {text}");
        assert!(!out.exists(), "{section}");
    }
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_bad_exact_model_switch_flag_is_one_line_naming_it() {
    let d = dir("bad-flag");
    // checked before the input is read: any file will do
    let junk = d.join("junk.mcap");
    std::fs::write(&junk, b"not mcap").unwrap();
    for value in ["0.6", "-0.1", "nan", "inf"] {
        let (code, text, err) = softskin(&["replay", s(&junk), "--exact-model-switch", value]);
        assert_eq!(code, 2, "{value}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{value}: {err}");
        assert!(
            err.starts_with("softskin: error: --exact-model-switch: must be in [0, 0.5], got "),
            "{value}: {err}"
        );
        assert!(text.is_empty(), "{value}: {text}");
    }
    // the help gives the default
    let (code, text, _) = softskin(&["replay", "--help"]);
    assert_eq!(code, 0);
    let default = softskin_core::estimate::EstimatorSettings::default().exact_model_switch;
    assert!(
        text.contains("--exact-model-switch <P>") && text.contains(&format!("else {default})")),
        "{text}"
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn the_fault_test_flags_set_either_estimator_and_bad_ones_are_named() {
    let d = dir("fault-flags");
    let junk = d.join("junk.mcap");
    std::fs::write(&junk, b"not mcap").unwrap();
    for (flag, value, rule) in [
        ("--fault-window", "0", "must be 1 to 16"),
        ("--fault-window", "17", "must be 1 to 16"),
        ("--fault-chi2", "-3", "must be finite and > 0"),
        ("--readmit-chi2", "nan", "must be"),
    ] {
        let (code, _, err) = softskin(&["replay", s(&junk), flag, value]);
        assert_eq!(code, 2, "{flag} {value}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
        assert!(
            err.contains(&format!("{flag}: {rule}")),
            "{flag} {value}: {err}"
        );
    }
    // a segment's log and a chain's: the value is used and said to be the option's
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    for log in ["parallel-dragonskin10-sweep", "arm2-dragonskin10-sweep"] {
        let input = root.join(format!("fixtures/logs/{log}.mcap"));
        let out = d.join(format!("{log}.replay.mcap"));
        let (code, text, err) = softskin(&[
            "replay",
            s(&input),
            "-o",
            s(&out),
            "--fault-window",
            "8",
            "--fault-chi2",
            "50",
            "--json",
        ]);
        assert_eq!(code, 0, "{log}: {err}");
        let v: serde_json::Value = serde_json::from_str(&text).unwrap();
        let e = if log.starts_with("arm2") {
            &v["chain"]["estimator"]
        } else {
            &v["estimator"]
        };
        assert_eq!(e["fault_window"]["value"], 8, "{log}: {e}");
        assert_eq!(e["fault_chi2"]["value"], 50.0, "{log}: {e}");
        assert_eq!(e["fault_chi2"]["source"], "option", "{log}: {e}");
        assert_eq!(e["readmit_chi2"]["source"], "default", "{log}: {e}");
    }
    let _ = std::fs::remove_dir_all(&d);
}

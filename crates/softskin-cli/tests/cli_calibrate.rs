//! `softskin calibrate` (issue 14): the estimator tuned on a log with
//! markers and written as the model's `[estimator]` section; on the
//! held-out part the chosen settings do no worse than the open-loop
//! prediction when the model is exact, and beat it when gravity is hidden
//! from the model; the output rules of every command; one-line errors.

use softskin_core::estimate::EstimatorSettings;
use std::path::{Path, PathBuf};

mod common;
use common::softskin;

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!(
        "softskin-cli-calibrate-{}-{name}",
        std::process::id()
    ));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// A 600-sample spiral of parallel-dragonskin10 (0.1 mm sensors, 0.2 mm
/// markers) whose truth adds `set` to `model`.
fn log(d: &Path, name: &str, model: &str, set: &[&str]) -> PathBuf {
    let p = d.join(name);
    let mut args = vec![
        "simulate",
        "--model",
        model,
        "--protocol",
        "spiral",
        "--samples",
        "600",
        "--sensor-noise",
        "0.1",
        "--marker-noise",
        "0.2",
        "-o",
        s(&p),
    ];
    for x in set {
        args.push("--set");
        args.push(x);
    }
    let (code, _, err) = softskin(&args);
    assert_eq!(code, 0, "{err}");
    p
}

/// The calibration's JSON report.
fn calibrate(log: &Path, model: Option<&str>, out: &Path) -> serde_json::Value {
    let mut args = vec!["calibrate", s(log), "-o", s(out), "--json"];
    if let Some(m) = model {
        args.push("--model");
        args.push(m);
    }
    let (code, stdout, err) = softskin(&args);
    assert_eq!(code, 0, "{err}");
    serde_json::from_str(&stdout).expect("JSON report")
}

#[test]
fn an_exact_model_is_left_alone_and_a_wrong_one_corrected_on_held_out_samples() {
    let d = dir("held-out");
    // exact: the chosen estimate within 1.15 x the prediction (issue 14's
    // truth = model target, here at 0.1 mm, which the defaults miss)
    let exact = log(&d, "exact.mcap", "parallel-dragonskin10", &[]);
    let out = d.join("exact.toml");
    let j = calibrate(&exact, None, &out);
    let h = &j["held_out"];
    let (chosen, pred) = (
        h["chosen"].as_f64().unwrap(),
        h["prediction"].as_f64().unwrap(),
    );
    assert!(
        chosen <= 1.15 * pred,
        "exact: {chosen} vs prediction {pred}"
    );
    // the written model carries the section and loads
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(
        text.contains("[estimator]") && text.contains("model_error"),
        "{text}"
    );
    // the exact-model test's switch is not searched: the default, kept
    let switch = EstimatorSettings::default().exact_model_switch;
    assert_eq!(j["exact_model_switch"]["value"], switch);
    assert_eq!(j["exact_model_switch"]["source"], "default");
    assert!(
        text.contains(&format!("exact_model_switch = {switch}")),
        "{text}"
    );
    let (code, _, err) = softskin(&[
        "replay",
        s(&exact),
        "--model",
        s(&out),
        "-o",
        s(&d.join("r.mcap")),
    ]);
    assert_eq!(code, 0, "{err}");
    // calibrating a model that has a section already scores every
    // candidate with its own settings (the section does not override them)
    let again = calibrate(&exact, Some(s(&out)), &d.join("again.toml"));
    assert_eq!(
        again["exact_model_switch"]["source"],
        "the model's [estimator]"
    );
    let errors: Vec<f64> = again["candidates"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|c| c["fit_error"].as_f64())
        .collect();
    assert!(errors.len() >= 20, "{errors:?}");
    let spread = errors.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
        - errors.iter().cloned().fold(f64::INFINITY, f64::min);
    assert!(spread > 1e-4, "every candidate scored the same: {errors:?}");
    // gravity hidden from the model: the chosen estimate beats the
    // prediction by at least 0.8 x
    let text = std::fs::read_to_string("../../fixtures/presets/parallel-dragonskin10.toml")
        .or_else(|_| std::fs::read_to_string("fixtures/presets/parallel-dragonskin10.toml"))
        .expect("the preset file");
    let no_g = d.join("no-gravity.toml");
    std::fs::write(&no_g, text.replacen("gravity = true", "gravity = false", 1)).unwrap();
    let grav = log(&d, "gravity.mcap", s(&no_g), &["features.gravity=true"]);
    let j = calibrate(&grav, Some(s(&no_g)), &d.join("gravity-cal.toml"));
    let h = &j["held_out"];
    let (chosen, pred) = (
        h["chosen"].as_f64().unwrap(),
        h["prediction"].as_f64().unwrap(),
    );
    assert!(
        chosen <= 0.8 * pred,
        "gravity hidden: {chosen} vs prediction {pred}"
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn outputs_are_checked_before_the_work_and_errors_are_one_line() {
    let d = dir("errors");
    let exact = log(&d, "exact.mcap", "parallel-dragonskin10", &[]);
    // the log itself is never the output
    let (code, _, err) = softskin(&["calibrate", s(&exact), "-o", s(&exact)]);
    assert_ne!(code, 0);
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(err.starts_with("softskin: error:"), "{err}");
    // an existing output needs --force
    let out = d.join("m.toml");
    std::fs::write(&out, "keep me").unwrap();
    let (code, _, err) = softskin(&["calibrate", s(&exact), "-o", s(&out)]);
    assert_ne!(code, 0, "{err}");
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "keep me");
    let (code, _, err) = softskin(&["calibrate", s(&exact), "-o", s(&out), "--force"]);
    assert_eq!(code, 0, "{err}");
    // a fit fraction outside (0, 1)
    let (code, _, err) = softskin(&[
        "calibrate",
        s(&exact),
        "-o",
        s(&out),
        "--force",
        "--fit-fraction",
        "1.5",
    ]);
    assert_ne!(code, 0);
    assert!(err.contains("fit fraction"), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    // a missing log
    let (code, _, err) = softskin(&[
        "calibrate",
        s(&d.join("none.mcap")),
        "-o",
        s(&out),
        "--force",
    ]);
    assert_ne!(code, 0);
    assert!(err.contains("no such file"), "{err}");
    let _ = std::fs::remove_dir_all(&d);
}

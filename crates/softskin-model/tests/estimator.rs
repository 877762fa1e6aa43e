//! The `[estimator]` section: parsed, written back unchanged (TOML and
//! JSON, through files too), refused with the field named, and applied to
//! the estimator's defaults key by key.

mod util;

use softskin_core::estimate::EstimatorSettings;
use softskin_model::{load_file, EstimatorFile, ModelError, ModelFile};
use toml::Value;
use util::{assert_invalid, assert_parse, json_with, toml_with};

fn f(v: f64) -> Value {
    Value::Float(v)
}

fn floats(v: &[f64]) -> Value {
    Value::Array(v.iter().map(|&x| Value::Float(x)).collect())
}

/// The base model's TOML with an `[estimator]` section of `keys` (TOML
/// text, one `key = value` a line) appended.
fn with_section(keys: &str) -> String {
    let base = util::base_toml();
    let mut text = toml::to_string(&base).unwrap();
    text.push_str("\n[estimator]\n");
    text.push_str(keys);
    text
}

fn dir(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!(
        "softskin-model-estimator-{}-{name}",
        std::process::id()
    ));
    std::fs::create_dir_all(&d).unwrap();
    d
}

const FULL: &str = "sensor_noise = 2e-4
pressure_noise = 120.0
pressure_walk = 5000.0
model_error = [0.3, 0.2, 0.004, 0.01]
model_error_ticks = 50.0
model_error_pressure = 40000.0
fault_window = 8
fault_chi2 = 40.0
drift_chi2 = 70.0
readmit_chi2 = 12.0
consistency_limit = 2.5
exact_model_switch = 0.1
";

#[test]
fn a_file_with_an_estimator_section_parses() {
    let m = ModelFile::from_toml_str(&with_section(FULL)).unwrap();
    let e = m.estimator.as_ref().expect("the section");
    assert_eq!(e.sensor_noise, Some(2e-4));
    assert_eq!(e.pressure_noise, Some(120.0));
    assert_eq!(e.pressure_walk, Some(5000.0));
    assert_eq!(e.model_error.as_deref(), Some(&[0.3, 0.2, 0.004, 0.01][..]));
    assert_eq!(e.model_error_ticks, Some(50.0));
    assert_eq!(e.model_error_pressure, Some(40000.0));
    assert_eq!(e.fault_window, Some(8));
    assert_eq!(e.fault_chi2, Some(40.0));
    assert_eq!(e.drift_chi2, Some(70.0));
    assert_eq!(e.readmit_chi2, Some(12.0));
    assert_eq!(e.consistency_limit, Some(2.5));
    assert_eq!(e.exact_model_switch, Some(0.1));
    // a model without the section has none, and the estimator's defaults
    let plain = ModelFile::from_toml_str(&toml::to_string(&util::base_toml()).unwrap()).unwrap();
    assert_eq!(plain.estimator, None);
    assert_eq!(plain.estimator_settings(), EstimatorSettings::default());
    // an empty section is a section with no keys: the defaults again
    let empty = ModelFile::from_toml_str(&with_section("")).unwrap();
    assert_eq!(empty.estimator, Some(EstimatorFile::default()));
    assert_eq!(empty.estimator_settings(), EstimatorSettings::default());
}

#[test]
fn the_section_round_trips_through_toml_and_json_text_and_files() {
    for keys in [FULL, "model_error = [1.0, 1.0, 0.01, 0.05]\n"] {
        let m = ModelFile::from_toml_str(&with_section(keys)).unwrap();
        // text
        let toml_text = m.to_toml_string().unwrap();
        assert!(toml_text.contains("[estimator]"), "{toml_text}");
        assert_eq!(ModelFile::from_toml_str(&toml_text).unwrap(), m);
        let json_text = m.to_json_string().unwrap();
        assert!(json_text.contains("\"estimator\""), "{json_text}");
        let from_json = ModelFile::from_json_str(&json_text).unwrap();
        assert_eq!(from_json, m);
        assert_eq!(from_json.estimator_settings(), m.estimator_settings());
        // files: save and load, both formats
        let d = dir("roundtrip");
        for name in ["m.toml", "m.json"] {
            let path = d.join(name);
            m.save(&path).unwrap();
            let back = load_file(&path).unwrap();
            assert_eq!(back, m, "{name}");
            assert_eq!(back.estimator_settings(), m.estimator_settings(), "{name}");
        }
        let _ = std::fs::remove_dir_all(&d);
    }
    // keys left out stay out (written back, they are not filled in)
    let m = ModelFile::from_toml_str(&with_section("pressure_noise = 75.0\n")).unwrap();
    let text = m.to_toml_string().unwrap();
    assert!(!text.contains("sensor_noise"), "{text}");
    // a model without the section writes none
    let plain = ModelFile::from_toml_str(&toml::to_string(&util::base_toml()).unwrap()).unwrap();
    assert!(!plain.to_toml_string().unwrap().contains("estimator"));
    assert!(!plain.to_json_string().unwrap().contains("estimator"));
}

#[test]
fn from_settings_writes_every_key_and_reads_back_the_same_settings() {
    let s = EstimatorSettings {
        model_error: [0.25, 0.5, 0.002, 0.02],
        model_error_ticks: 42.0,
        sensor_noise: 3e-4,
        exact_model_switch: 0.25,
        ..EstimatorSettings::default()
    };
    let mut m = ModelFile::from_toml_str(&toml::to_string(&util::base_toml()).unwrap()).unwrap();
    m.estimator = Some(EstimatorFile::from_settings(&s));
    let back = ModelFile::from_toml_str(&m.to_toml_string().unwrap()).unwrap();
    assert_eq!(back.estimator_settings(), s);
    let back = ModelFile::from_json_str(&m.to_json_string().unwrap()).unwrap();
    assert_eq!(back.estimator_settings(), s);
}

#[test]
fn estimator_settings_applies_the_section_and_keeps_the_defaults_for_missing_keys() {
    let d = EstimatorSettings::default();
    let m = ModelFile::from_toml_str(&with_section(
        "model_error = [0.3, 0.2, 0.004, 0.01]\nmodel_error_ticks = 50.0\nsensor_noise = 2e-4\n",
    ))
    .unwrap();
    let s = m.estimator_settings();
    assert_eq!(s.model_error, [0.3, 0.2, 0.004, 0.01]);
    assert_eq!(s.model_error_ticks, 50.0);
    assert_eq!(s.sensor_noise, 2e-4);
    // every other field is the default's, those the section has no key for too
    let expect = EstimatorSettings {
        model_error: s.model_error,
        model_error_ticks: s.model_error_ticks,
        sensor_noise: s.sensor_noise,
        ..d
    };
    assert_eq!(s, expect);
    // every key applied
    let s = ModelFile::from_toml_str(&with_section(FULL))
        .unwrap()
        .estimator_settings();
    assert_eq!(
        (
            s.sensor_noise,
            s.pressure_noise,
            s.pressure_walk,
            s.model_error,
            s.model_error_ticks,
            s.model_error_pressure
        ),
        (2e-4, 120.0, 5000.0, [0.3, 0.2, 0.004, 0.01], 50.0, 40000.0)
    );
    assert_eq!(
        (
            s.fault_window,
            s.fault_chi2,
            s.drift_chi2,
            s.readmit_chi2,
            s.consistency_limit,
            s.exact_model_switch
        ),
        (8, 40.0, 70.0, 12.0, 2.5, 0.1)
    );
    assert_eq!(
        (s.tracking, s.loss, s.solver),
        (d.tracking, d.loss, d.solver)
    );
    // apply onto another base replaces only the keys given
    let base = EstimatorSettings {
        pressure_walk: 1.0,
        tracking: false,
        ..d
    };
    let e = EstimatorFile {
        pressure_noise: Some(9.0),
        ..EstimatorFile::default()
    };
    let s = e.apply(base);
    assert_eq!(
        (s.pressure_noise, s.pressure_walk, s.tracking),
        (9.0, 1.0, false)
    );
}

#[track_caller]
fn refused(field: &str, value: Value) -> String {
    assert_invalid(ModelFile::from_toml_str(&toml_with(field, value)), field)
}

#[test]
fn bad_values_are_refused_naming_the_field() {
    let m = refused("estimator.model_error", floats(&[0.1, 0.1, 0.001, -1.0]));
    assert!(m.contains("finite and > 0"), "{m}");
    refused(
        "estimator.model_error",
        floats(&[0.1, 0.1, 0.001, f64::NAN]),
    );
    // a wrong length of model_error
    for v in [&[0.1, 0.1][..], &[0.1; 5][..], &[][..]] {
        let m = refused("estimator.model_error", floats(v));
        assert!(m.contains("must have 4 values"), "{m}");
        assert!(m.contains(&format!("got {}", v.len())), "{m}");
    }
    // fault_window 0 and past the window's end
    for w in [0, 17] {
        let m = refused("estimator.fault_window", Value::Integer(w));
        assert!(m.contains("1 to 16"), "{m}");
    }
    for field in [
        "estimator.sensor_noise",
        "estimator.pressure_noise",
        "estimator.pressure_walk",
        "estimator.model_error_ticks",
        "estimator.model_error_pressure",
        "estimator.fault_chi2",
        "estimator.drift_chi2",
        "estimator.consistency_limit",
    ] {
        for v in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            refused(field, f(v));
        }
    }
    // the exact-model test's switch: a probability in [0, 0.5], where 0
    // (the test off) and 0.5 are valid
    for v in [-0.01, 0.51, 1.0, f64::NAN, f64::INFINITY] {
        let m = refused("estimator.exact_model_switch", f(v));
        assert!(m.contains("in [0, 0.5]"), "{m}");
    }
    for v in [0.0, 0.5] {
        let m = ModelFile::from_toml_str(&toml_with("estimator.exact_model_switch", f(v))).unwrap();
        assert_eq!(m.estimator_settings().exact_model_switch, v);
    }
    // readmit_chi2 above fault_chi2 (the default's 36)
    refused("estimator.readmit_chi2", f(40.0));
    refused("estimator.readmit_chi2", f(-1.0));
    // the message is the field, then what is wrong
    let e = ModelFile::from_toml_str(&toml_with("estimator.fault_window", Value::Integer(0)))
        .unwrap_err();
    assert_eq!(e.to_string(), "estimator.fault_window: must be 1 to 16");
    assert_eq!(e.field(), Some("estimator.fault_window"));
    // JSON too
    let text = json_with("estimator.model_error", serde_json::json!([1.0, 2.0]));
    assert_invalid(ModelFile::from_json_str(&text), "estimator.model_error");
}

#[test]
fn unknown_and_mistyped_keys_in_the_section_are_refused() {
    let m = assert_parse(
        ModelFile::from_toml_str(&with_section("sensor_nosie = 1e-4\n")),
        "TOML",
        "sensor_nosie",
    );
    assert!(m.contains("unknown field"), "{m}");
    // tracking is an option of the estimator, not of the robot
    assert_parse(
        ModelFile::from_toml_str(&with_section("tracking = false\n")),
        "TOML",
        "tracking",
    );
    assert_parse(
        ModelFile::from_json_str(&json_with(
            "estimator.process_noise",
            serde_json::json!(1.0),
        )),
        "JSON",
        "process_noise",
    );
    // a negative window is no window (a parse error naming the type)
    assert!(matches!(
        ModelFile::from_toml_str(&toml_with("estimator.fault_window", Value::Integer(-1))),
        Err(ModelError::Parse { .. })
    ));
    assert!(matches!(
        ModelFile::from_toml_str(&toml_with(
            "estimator.model_error",
            Value::String("big".into())
        )),
        Err(ModelError::Parse { .. })
    ));
}

/// The README's table of the section (key, unit, current default) lists
/// every key, with `EstimatorSettings::default()`'s values, and its example parses.
#[test]
fn the_readme_documents_every_key_with_the_current_default() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../README.md");
    let readme = std::fs::read_to_string(path).unwrap();
    let start = readme
        .find("### The model file's `[estimator]` section")
        .expect("the README's [estimator] section");
    let section = &readme[start..];
    let d = EstimatorFile::from_settings(&EstimatorSettings::default());
    let expected = serde_json::to_value(&d).unwrap();
    let expected = expected.as_object().unwrap();
    let mut seen = Vec::new();
    for line in section.lines().take_while(|l| !l.starts_with("```")) {
        let cells: Vec<&str> = line.split('|').map(str::trim).collect();
        if cells.len() < 5 || !cells[1].starts_with('`') {
            continue;
        }
        let key = cells[1].trim_matches('`');
        let documented: toml::Value =
            toml::from_str::<toml::Table>(&format!("v = {}", cells[3].trim_matches('`')))
                .unwrap_or_else(|e| panic!("{key}: {e}"))["v"]
                .clone();
        let documented = serde_json::to_value(documented).unwrap();
        let want = &expected[key];
        let close = |a: &serde_json::Value, b: &serde_json::Value| {
            (a.as_f64().unwrap() - b.as_f64().unwrap()).abs() <= 1e-12 * b.as_f64().unwrap().abs()
        };
        let same = match (want, &documented) {
            (serde_json::Value::Array(w), serde_json::Value::Array(g)) => {
                w.len() == g.len() && w.iter().zip(g).all(|(a, b)| close(b, a))
            }
            (w, g) => close(g, w),
        };
        assert!(same, "README: {key} = {documented}, the default is {want}");
        seen.push(key.to_string());
    }
    let mut all: Vec<String> = expected.keys().cloned().collect();
    all.sort();
    seen.sort();
    assert_eq!(seen, all, "the README's table lists every key once");
    // the example block is a valid section
    let block = section.split("```toml\n").nth(1).unwrap();
    let block = block.split("```").next().unwrap();
    let m = ModelFile::from_toml_str(&format!(
        "{}\n{block}",
        toml::to_string(&util::base_toml()).unwrap()
    ))
    .unwrap();
    assert!(m.estimator.is_some());
}

//! Helpers shared by the integration tests: a valid model as a TOML or JSON
//! value tree, edited at a field path (`paths[2].sensor.width`) before it is
//! written back to text, so that every check runs through the real parser.
#![allow(dead_code)]

use softskin_model::{preset_source, ModelError, ModelFile};

/// The base model: the Dragon Skin 10 parallel preset, as a TOML table.
pub fn base_toml() -> toml::Table {
    let text = preset_source("parallel-dragonskin10").unwrap();
    toml::from_str(text).unwrap()
}

/// The base model as a JSON value.
pub fn base_json() -> serde_json::Value {
    let file = ModelFile::from_toml_str(preset_source("parallel-dragonskin10").unwrap()).unwrap();
    serde_json::to_value(&file).unwrap()
}

/// Splits `paths[2].sensor.width` into `["paths", 2, "sensor", "width"]`.
enum Step {
    Key(String),
    Index(usize),
}

fn steps(path: &str) -> Vec<Step> {
    let mut out = Vec::new();
    for part in path.split('.') {
        let (key, rest) = match part.find('[') {
            Some(i) => (&part[..i], &part[i..]),
            None => (part, ""),
        };
        out.push(Step::Key(key.to_string()));
        for idx in rest.split('[').filter(|s| !s.is_empty()) {
            out.push(Step::Index(idx.trim_end_matches(']').parse().unwrap()));
        }
    }
    out
}

/// The base TOML model with the value at `path` set (created if missing).
pub fn toml_with(path: &str, value: toml::Value) -> String {
    let mut root = toml::Value::Table(base_toml());
    let steps = steps(path);
    let (last, init) = steps.split_last().unwrap();
    let mut v = &mut root;
    for s in init {
        v = match s {
            Step::Key(k) => v
                .as_table_mut()
                .unwrap()
                .entry(k.clone())
                .or_insert_with(|| toml::Value::Table(toml::Table::new())),
            Step::Index(i) => &mut v.as_array_mut().unwrap()[*i],
        };
    }
    match last {
        Step::Key(k) => {
            v.as_table_mut().unwrap().insert(k.clone(), value);
        }
        Step::Index(i) => v.as_array_mut().unwrap()[*i] = value,
    }
    toml::to_string(&root).unwrap()
}

/// The base TOML model with the key at `path` removed.
pub fn toml_without(path: &str) -> String {
    let mut root = toml::Value::Table(base_toml());
    let steps = steps(path);
    let (last, init) = steps.split_last().unwrap();
    let mut v = &mut root;
    for s in init {
        v = match s {
            Step::Key(k) => v.as_table_mut().unwrap().get_mut(k).unwrap(),
            Step::Index(i) => &mut v.as_array_mut().unwrap()[*i],
        };
    }
    match last {
        Step::Key(k) => {
            assert!(v.as_table_mut().unwrap().remove(k).is_some(), "{path}");
        }
        Step::Index(i) => {
            v.as_array_mut().unwrap().remove(*i);
        }
    }
    toml::to_string(&root).unwrap()
}

/// The base JSON model with the value at `path` set (created if missing).
pub fn json_with(path: &str, value: serde_json::Value) -> String {
    let mut root = base_json();
    let steps = steps(path);
    let (last, init) = steps.split_last().unwrap();
    let mut v = &mut root;
    for s in init {
        v = match s {
            Step::Key(k) => v
                .as_object_mut()
                .unwrap()
                .entry(k.clone())
                .or_insert_with(|| serde_json::json!({})),
            Step::Index(i) => &mut v.as_array_mut().unwrap()[*i],
        };
    }
    match last {
        Step::Key(k) => {
            v.as_object_mut().unwrap().insert(k.clone(), value);
        }
        Step::Index(i) => v.as_array_mut().unwrap()[*i] = value,
    }
    serde_json::to_string_pretty(&root).unwrap()
}

/// Asserts that `result` is an `Invalid` error naming `field`, and returns
/// its message.
#[track_caller]
pub fn assert_invalid(result: Result<ModelFile, ModelError>, field: &str) -> String {
    match result {
        Err(ModelError::Invalid { field: f, message }) => {
            assert_eq!(f, field, "wrong field (message: {message})");
            message
        }
        Err(e) => panic!("expected an Invalid error at {field}, got {e}"),
        Ok(_) => panic!("expected an Invalid error at {field}, but the file was accepted"),
    }
}

/// Asserts that `result` is a parse error whose message contains `needle`.
#[track_caller]
pub fn assert_parse(result: Result<ModelFile, ModelError>, format: &str, needle: &str) -> String {
    match result {
        Err(e @ ModelError::Parse { .. }) => {
            let ModelError::Parse { format: f, message } = &e else {
                unreachable!()
            };
            assert_eq!(*f, format);
            assert!(message.contains(needle), "{needle:?} not in: {message}");
            e.to_string()
        }
        Err(e) => panic!("expected a {format} parse error, got {e}"),
        Ok(_) => panic!("expected a {format} parse error, but the file was accepted"),
    }
}

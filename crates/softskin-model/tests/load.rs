//! `load`: preset names first, then files by extension.

use softskin_model::{load, load_file, preset, preset_names, ModelError, ModelFile};
use std::path::PathBuf;

/// A fresh file path under the system's temp directory.
fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("softskin-model-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

#[test]
fn loads_every_preset_by_name() {
    assert_eq!(preset_names().len(), 5);
    for name in preset_names() {
        let m = load(name).unwrap();
        assert_eq!(&m.name, name);
        assert_eq!(m, preset(name).unwrap());
    }
}

#[test]
fn unknown_preset_names_are_an_error() {
    match preset("parallel-dragonskin11") {
        Err(ModelError::UnknownPreset(n)) => assert_eq!(n, "parallel-dragonskin11"),
        other => panic!("{other:?}"),
    }
    let msg = preset("nope").unwrap_err().to_string();
    assert!(msg.contains("parallel-dragonskin10"), "{msg}");
}

#[test]
fn loads_toml_and_json_files_by_extension() {
    let mut m = preset("twisting-ecoflex0050").unwrap();
    m.name = "from-disk".into();
    let t = temp("model.toml");
    m.save(&t).unwrap();
    assert_eq!(load(t.to_str().unwrap()).unwrap(), m);
    assert_eq!(load_file(&t).unwrap(), m);

    let j = temp("model.JSON");
    m.save(&j).unwrap();
    let text = std::fs::read_to_string(&j).unwrap();
    assert!(text.trim_start().starts_with('{'), "{text}");
    assert_eq!(load(j.to_str().unwrap()).unwrap(), m);

    // a JSON text in a .toml file is read as TOML, and fails as such
    let wrong = temp("wrong.toml");
    std::fs::write(&wrong, m.to_json_string().unwrap()).unwrap();
    match load_file(&wrong) {
        Err(ModelError::Parse { format, .. }) => assert_eq!(format, "TOML"),
        other => panic!("{other:?}"),
    }
}

#[test]
fn other_extensions_try_toml_then_json() {
    let m = preset("parallel-smoothsil936").unwrap();
    let a = temp("model.skin");
    std::fs::write(&a, m.to_toml_string().unwrap()).unwrap();
    assert_eq!(load_file(&a).unwrap(), m);
    let b = temp("model");
    std::fs::write(&b, m.to_json_string().unwrap()).unwrap();
    assert_eq!(load_file(&b).unwrap(), m);

    let c = temp("garbage.txt");
    std::fs::write(&c, "neither { toml nor json").unwrap();
    match load_file(&c) {
        Err(ModelError::Parse { format, message }) => {
            assert_eq!(format, "TOML or JSON");
            assert!(
                message.contains("as TOML") && message.contains("as JSON"),
                "{message}"
            );
        }
        other => panic!("{other:?}"),
    }

    // valid TOML with a bad value: the value is reported, not the format
    let d = temp("bad.model");
    let text = m
        .to_toml_string()
        .unwrap()
        .replace("mass = 0.11", "mass = -0.11");
    std::fs::write(&d, text).unwrap();
    assert_eq!(load_file(&d).unwrap_err().field(), Some("body.mass"));
}

#[test]
fn a_missing_file_is_an_io_error_naming_it() {
    let p = temp("does-not-exist.toml");
    match load(p.to_str().unwrap()) {
        Err(ModelError::Io { path, source }) => {
            assert_eq!(path, p.display().to_string());
            assert_eq!(source.kind(), std::io::ErrorKind::NotFound);
        }
        other => panic!("{other:?}"),
    }
    assert!(matches!(load("no-such-model"), Err(ModelError::Io { .. })));
}

#[test]
fn saving_an_invalid_model_writes_nothing() {
    let mut m: ModelFile = preset("parallel-ecoflex0050").unwrap();
    m.body.radius = f64::NAN;
    let p = temp("invalid.toml");
    assert_eq!(m.save(&p).unwrap_err().field(), Some("body.radius"));
    assert!(!p.exists());
}

//! `load`: preset names first, then files by extension.

use softskin_model::{load, load_file, preset, preset_list, preset_names, ModelError, ModelFile};
use std::path::PathBuf;

/// A fresh file path under the system's temp directory.
fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("softskin-model-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

#[test]
fn loads_every_preset_by_name() {
    // the paper's five experiments and their calibrated twins (issue 17)
    assert_eq!(preset_names().len(), 10);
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
    match load_file(&p) {
        Err(ModelError::Io { path, source }) => {
            assert_eq!(path, p.display().to_string());
            assert_eq!(source.kind(), std::io::ErrorKind::NotFound);
        }
        other => panic!("{other:?}"),
    }
}

/// Issue 13: `softskin simulate --model parallel-dragonskn10` said only
/// "No such file or directory (os error 2)".
#[test]
fn neither_a_preset_nor_a_file_names_the_argument_and_lists_the_presets() {
    let missing = temp("does-not-exist.toml");
    for arg in [
        "parallel-dragonskn10",
        "no-such-model",
        missing.to_str().unwrap(),
    ] {
        let e = load(arg).unwrap_err();
        let msg = e.to_string();
        match &e {
            ModelError::NoSuchModel { name, source } => {
                assert_eq!(name, arg);
                assert_eq!(source.kind(), std::io::ErrorKind::NotFound);
            }
            other => panic!("{arg}: {other:?}"),
        }
        assert!(
            msg.starts_with(&format!(
                "{arg:?} is neither a preset nor an existing model file; the presets are "
            )),
            "{msg}"
        );
        for name in preset_names() {
            assert!(msg.contains(name), "{name} not in {msg}");
        }
        assert!(!msg.contains("os error"), "{msg}");
    }
    // one list, written once: the same in every message that lists them
    assert_eq!(preset_list(), preset_names().join(", "));
    assert!(preset("x")
        .unwrap_err()
        .to_string()
        .ends_with(&preset_list()));
    // a file that exists but cannot be read as a model is not "no such model"
    let dir = temp("a-directory");
    std::fs::create_dir_all(&dir).unwrap();
    assert!(matches!(
        load(dir.to_str().unwrap()),
        Err(ModelError::Io { .. })
    ));
}

#[test]
fn saving_an_invalid_model_writes_nothing() {
    let mut m: ModelFile = preset("parallel-ecoflex0050").unwrap();
    m.body.radius = f64::NAN;
    let p = temp("invalid.toml");
    assert_eq!(m.save(&p).unwrap_err().field(), Some("body.radius"));
    assert!(!p.exists());
}

#[test]
fn save_replaces_whole_and_never_a_folder_or_device() {
    let m = preset("parallel-dragonskin10").unwrap();
    let t = temp("replaced.toml");
    std::fs::write(&t, "an older model").unwrap();
    m.save(&t).unwrap();
    assert_eq!(load_file(&t).unwrap(), m);
    let folder = temp("a-folder.toml");
    std::fs::create_dir_all(&folder).unwrap();
    let e = m.save(&folder).unwrap_err().to_string();
    assert!(e.contains("is a folder"), "{e}");
    let e = m.save("/dev/null").unwrap_err().to_string();
    assert!(e.contains("is a device"), "{e}");
    // (only this test's own temporaries: the other tests of this binary
    // save beside it at the same time)
    let dir = t.parent().unwrap();
    for f in std::fs::read_dir(dir).unwrap() {
        let n = f.unwrap().file_name().to_string_lossy().into_owned();
        let mine = n.starts_with(".replaced.toml.tmp-") || n.starts_with(".a-folder.toml.tmp-");
        assert!(!mine, "temporary file left: {n}");
    }
}

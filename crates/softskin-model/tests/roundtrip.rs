//! Writing and reading back changes nothing: presets through TOML and JSON,
//! and segments through model files.

use softskin_core::body::Body;
use softskin_model::{preset, preset_names, ModelFile};

#[test]
fn presets_round_trip_through_toml() {
    for name in preset_names() {
        let m = preset(name).unwrap();
        let text = m.to_toml_string().unwrap();
        let back = ModelFile::from_toml_str(&text).unwrap();
        assert_eq!(back, m, "{name}:\n{text}");
        assert_eq!(
            back.to_segment().unwrap(),
            m.to_segment().unwrap(),
            "{name}"
        );
    }
}

#[test]
fn presets_round_trip_through_json_and_toml_equals_json() {
    for name in preset_names() {
        let m = preset(name).unwrap();
        let json = m.to_json_string().unwrap();
        assert!(json.contains("\n  \"body\": {"), "not pretty: {json}");
        let from_json = ModelFile::from_json_str(&json).unwrap();
        assert_eq!(from_json, m, "{name}");
        let from_toml = ModelFile::from_toml_str(&from_json.to_toml_string().unwrap()).unwrap();
        assert_eq!(from_toml, from_json, "{name}");
        assert_eq!(from_json.to_segment().unwrap(), m.to_segment().unwrap());
    }
}

#[test]
fn segments_round_trip_through_model_files() {
    for name in preset_names() {
        let m = preset(name).unwrap();
        let seg = m.to_segment().unwrap();
        let back = ModelFile::from_segment(&seg, m.name.clone(), m.description.clone());
        // presets name their paths "1".."4" and leave radius at its default
        assert_eq!(back, m, "{name}");
        assert_eq!(back.to_segment().unwrap(), seg);
    }
}

#[test]
fn from_segment_writes_stiffness_overrides_and_radii_only_when_set() {
    let seg = preset("parallel-dragonskin10")
        .unwrap()
        .to_segment()
        .unwrap();
    let plain = ModelFile::from_segment(&seg, "x", "");
    assert!(plain.body.bending_stiffness.is_none());
    let text = plain.to_toml_string().unwrap();
    assert!(!text.contains("bending_stiffness"), "{text}");
    let table: toml::Table = toml::from_str(&text).unwrap();
    for p in table["paths"].as_array().unwrap() {
        assert!(p.get("radius").is_none(), "{text}");
    }

    let body = Body {
        bending_stiffness: Some(2.5e-3),
        torsional_stiffness: Some(1.5e-3),
        ..*seg.body()
    };
    let mut path = *seg.path(1).unwrap();
    path.radius = 0.016;
    let tuned = seg.with_body(body).unwrap().with_path(1, path).unwrap();
    let file = ModelFile::from_segment(&tuned, "tuned", "calibrated");
    assert_eq!(file.body.bending_stiffness, Some(2.5e-3));
    assert_eq!(file.body.axial_stiffness, None);
    assert_eq!(file.body.torsional_stiffness, Some(1.5e-3));
    assert_eq!(file.paths[1].radius, Some(0.016));
    assert_eq!(file.paths[0].radius, None);
    let text = file.to_toml_string().unwrap();
    assert!(text.contains("bending_stiffness = 0.0025"), "{text}");
    let back = ModelFile::from_toml_str(&text).unwrap();
    assert_eq!(back, file);
    let seg2 = back.to_segment().unwrap();
    assert_eq!(seg2, tuned);
    assert_eq!(seg2.stiffness().bending, 2.5e-3);
}

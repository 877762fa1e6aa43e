//! `body.material` (issue 8): a host material preset by name, whose `E0`
//! is the Young's modulus when `youngs_modulus` is absent.

mod util;

use softskin_core::materials::PRESETS;
use softskin_model::{preset, ModelFile};
use toml::Value;
use util::{assert_invalid, base_toml, json_with, toml_with};

fn name(s: &str) -> Value {
    Value::String(s.into())
}

/// The base model with `body.material` set and `body.youngs_modulus` removed.
fn toml_material_only(material: &str) -> String {
    let mut root = base_toml();
    let body = root.get_mut("body").and_then(Value::as_table_mut).unwrap();
    assert!(body.remove("youngs_modulus").is_some());
    body.insert("material".into(), name(material));
    toml::to_string(&root).unwrap()
}

#[test]
fn material_alone_gives_the_preset_e0() {
    let m = ModelFile::from_toml_str(&toml_material_only("dragonskin10")).unwrap();
    assert_eq!(m.body.material.as_deref(), Some("dragonskin10"));
    assert_eq!(m.body.youngs_modulus, None);
    assert_eq!(m.body.resolved_youngs_modulus().unwrap(), 216e3); // 6 x 36 kPa
    assert!(m.body.material_law().unwrap().is_some());
    let seg = m.to_segment().unwrap();
    assert_eq!(seg.body().youngs_modulus, 216e3);
    // the base preset states E = 216 kPa explicitly: the same segment,
    // but for the host law the material names (used by strain stiffening)
    let plain = preset("parallel-dragonskin10")
        .unwrap()
        .to_segment()
        .unwrap();
    assert_eq!(seg.body().host_law, m.body.material_law().unwrap());
    let with_law = softskin_core::body::Body {
        host_law: seg.body().host_law,
        ..*plain.body()
    };
    assert_eq!(seg, plain.with_body(with_law).unwrap());
}

#[test]
fn every_core_preset_is_accepted_by_name() {
    for p in &PRESETS {
        let m = ModelFile::from_toml_str(&toml_material_only(p.name)).unwrap();
        let e = m.to_segment().unwrap().body().youngs_modulus;
        assert!(e > 0.0, "{}", p.name);
    }
    let m = ModelFile::from_toml_str(&toml_material_only("smoothsil936")).unwrap();
    assert_eq!(m.to_segment().unwrap().body().youngs_modulus, 1.2e6);
}

#[test]
fn explicit_youngs_modulus_wins_over_the_material() {
    let text = toml_with("body.material", name("dragonskin30"));
    let m = ModelFile::from_toml_str(&text).unwrap();
    assert_eq!(m.body.youngs_modulus, Some(216e3));
    assert_eq!(m.body.resolved_youngs_modulus().unwrap(), 216e3);
    assert_eq!(m.to_segment().unwrap().body().youngs_modulus, 216e3);
}

#[test]
fn unknown_material_is_an_error_naming_body_material() {
    let msg = assert_invalid(
        ModelFile::from_toml_str(&toml_with("body.material", name("x"))),
        "body.material",
    );
    assert_eq!(
        msg,
        "unknown material \"x\"; known: ecoflex0050, dragonskin10, dragonskin30, \
         dragonskin30-sorotoki, smoothsil936"
    );
    assert_invalid(
        ModelFile::from_toml_str(&toml_material_only("dragonskin20")),
        "body.material",
    );
    assert_invalid(
        ModelFile::from_json_str(&json_with("body.material", "x".into())),
        "body.material",
    );
}

#[test]
fn neither_material_nor_modulus_is_an_error_naming_youngs_modulus() {
    let text = util::toml_without("body.youngs_modulus");
    let msg = assert_invalid(ModelFile::from_toml_str(&text), "body.youngs_modulus");
    assert!(msg.contains("body.material"), "{msg}");
}

#[test]
fn material_survives_toml_and_json_round_trips() {
    for text in [
        toml_material_only("dragonskin10"),
        toml_with("body.material", name("ecoflex0050")),
    ] {
        let m = ModelFile::from_toml_str(&text).unwrap();
        let toml_text = m.to_toml_string().unwrap();
        assert!(toml_text.contains("material = "), "{toml_text}");
        let back = ModelFile::from_toml_str(&toml_text).unwrap();
        assert_eq!(back, m);
        let json = m.to_json_string().unwrap();
        assert!(json.contains("\"material\": "), "{json}");
        let back = ModelFile::from_json_str(&json).unwrap();
        assert_eq!(back, m);
        assert_eq!(back.to_segment().unwrap(), m.to_segment().unwrap());
    }
}

#[test]
fn from_segment_writes_the_modulus_not_the_material() {
    let m = ModelFile::from_toml_str(&toml_material_only("dragonskin10")).unwrap();
    let seg = m.to_segment().unwrap();
    let back = ModelFile::from_segment(&seg, m.name.clone(), m.description.clone());
    assert_eq!(back.body.material, None);
    assert_eq!(back.body.youngs_modulus, Some(216e3));
    assert_eq!(back.to_segment().unwrap(), seg);
}

#[test]
fn files_without_material_do_not_write_it() {
    let m = preset("parallel-dragonskin10").unwrap();
    assert_eq!(m.body.material, None);
    assert!(!m.to_toml_string().unwrap().contains("material"));
    assert!(!m.to_json_string().unwrap().contains("\"material\""));
}

#[test]
fn strain_stiffening_takes_the_host_law_from_yeoh_else_material() {
    use softskin_core::materials::{Material, Yeoh};
    // off by default, and a preset file says nothing of it
    let m = preset("parallel-dragonskin10").unwrap();
    assert!(!m.features.strain_stiffening);
    assert!(!m.to_toml_string().unwrap().contains("yeoh"));
    let seg = m.to_segment().unwrap();
    assert!(!seg.features().strain_stiffening);
    assert_eq!(seg.body().host_law, None);

    // material names the law
    let text = toml_with("features.strain_stiffening", Value::Boolean(true));
    let root: toml::Table = toml::from_str(&text).unwrap();
    let mut root = root;
    root.get_mut("body")
        .and_then(Value::as_table_mut)
        .unwrap()
        .insert("material".into(), name("dragonskin10"));
    let m = ModelFile::from_toml_str(&toml::to_string(&root).unwrap()).unwrap();
    let seg = m.to_segment().unwrap();
    assert!(seg.features().strain_stiffening);
    assert_eq!(
        seg.host_law(),
        Material::Yeoh(Yeoh {
            c1: 36e3,
            c2: 0.25e3,
            c3: 0.023e3
        })
    );

    // an explicit yeoh wins, and survives the round trips
    root.get_mut("body")
        .and_then(Value::as_table_mut)
        .unwrap()
        .insert(
            "yeoh".into(),
            Value::Array(vec![
                Value::Float(20e3),
                Value::Float(5e3),
                Value::Float(0.0),
            ]),
        );
    let m = ModelFile::from_toml_str(&toml::to_string(&root).unwrap()).unwrap();
    let seg = m.to_segment().unwrap();
    assert_eq!(
        seg.host_law(),
        Material::Yeoh(Yeoh {
            c1: 20e3,
            c2: 5e3,
            c3: 0.0
        })
    );
    let back = ModelFile::from_toml_str(&m.to_toml_string().unwrap()).unwrap();
    assert_eq!(back, m);
    let back = ModelFile::from_json_str(&m.to_json_string().unwrap()).unwrap();
    assert_eq!(back, m);
    let from_seg = ModelFile::from_segment(&seg, "x", "y");
    assert_eq!(from_seg.body.yeoh, Some([20e3, 5e3, 0.0]));
    assert_eq!(from_seg.to_segment().unwrap(), seg);
}

#[test]
fn bad_yeoh_constants_name_the_field() {
    let arr = |c: [f64; 3]| Value::Array(c.iter().map(|&x| Value::Float(x)).collect());
    assert_invalid(
        ModelFile::from_toml_str(&toml_with("body.yeoh", arr([0.0, 1.0, 0.0]))),
        "body.yeoh[0] (C1)",
    );
    assert_invalid(
        ModelFile::from_toml_str(&toml_with("body.yeoh", arr([1e3, f64::NAN, 0.0]))),
        "body.yeoh[1] (C2)",
    );
}

//! Every inadmissible value is refused with the field at fault named; the
//! files are TOML text written from an edited valid model, so the checks
//! run through the real parser (which accepts `nan` and `inf`).

mod util;

use softskin_model::{ModelError, ModelFile};
use toml::Value;
use util::{assert_invalid, assert_parse, toml_with, toml_without};

fn parse(text: &str) -> Result<ModelFile, ModelError> {
    ModelFile::from_toml_str(text)
}

fn f(v: f64) -> Value {
    Value::Float(v)
}

fn floats(v: &[f64]) -> Value {
    Value::Array(v.iter().map(|&x| Value::Float(x)).collect())
}

#[track_caller]
fn refused(field: &str, value: Value) -> String {
    assert_invalid(parse(&toml_with(field, value)), field)
}

#[test]
fn the_base_model_and_its_edits_are_valid() {
    // guards the helpers: an edit that keeps the values admissible passes
    assert!(parse(&toml_with("body.length", f(0.12))).is_ok());
    assert!(parse(&toml_with("paths[2].sensor.width", f(0.011))).is_ok());
    assert!(parse(&toml_with("body.poisson_ratio", f(0.5))).is_ok());
    assert!(parse(&toml_with("body.poisson_ratio", f(-0.99))).is_ok());
}

#[test]
fn the_documented_example_message() {
    let e = parse(&toml_with("paths[2].sensor.width", f(0.0))).unwrap_err();
    assert_eq!(e.to_string(), "paths[2].sensor.width: must be > 0, got 0");
    assert_eq!(e.field(), Some("paths[2].sensor.width"));
}

#[test]
fn non_finite_numbers_are_refused() {
    for v in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        for field in [
            "body.length",
            "body.radius",
            "body.cap_length",
            "body.mass",
            "body.youngs_modulus",
            "body.poisson_ratio",
            "body.bending_stiffness",
            "body.axial_stiffness",
            "body.torsional_stiffness",
            "limits.max_pressure",
            "paths[0].beta0",
            "paths[1].beta1",
            "paths[2].radius",
            "paths[3].interface_stiffness",
            "paths[1].sensor.width",
            "paths[1].sensor.thickness",
            "paths[1].sensor.initial_length",
            "paths[1].sensor.max_length",
            "paths[1].sensor.poisson_ratio",
            "paths[1].sensor.plastic_d0",
            "paths[1].sensor.plastic_d1",
        ] {
            let m = refused(field, f(v));
            assert!(m.contains("must be finite"), "{field}: {m}");
        }
    }
}

#[test]
fn toml_nan_and_inf_literals_are_refused() {
    let text = toml_with("body.length", f(0.1)).replace("length = 0.1\n", "length = nan\n");
    assert!(text.contains("length = nan"));
    assert_invalid(parse(&text), "body.length");
    let text = toml_with("body.mass", f(0.2)).replace("mass = 0.2\n", "mass = +inf\n");
    assert!(text.contains("mass = +inf"));
    assert_invalid(parse(&text), "body.mass");
}

#[test]
fn non_positive_sizes_and_stiffnesses_are_refused() {
    for v in [0.0, -1e-3] {
        for field in [
            "body.length",
            "body.radius",
            "body.cap_length",
            "body.mass",
            "body.youngs_modulus",
            "body.bending_stiffness",
            "body.axial_stiffness",
            "body.torsional_stiffness",
            "limits.max_pressure",
            "paths[0].radius",
            "paths[3].interface_stiffness",
            "paths[2].sensor.width",
            "paths[2].sensor.thickness",
            "paths[2].sensor.initial_length",
            "paths[2].sensor.max_length",
        ] {
            let m = refused(field, f(v));
            assert_eq!(m, format!("must be > 0, got {v}"), "{field}");
        }
    }
}

#[test]
fn poisson_ratios_outside_minus_one_to_half_are_refused() {
    for v in [0.5000001, 0.6, -1.0, -3.0] {
        for field in ["body.poisson_ratio", "paths[3].sensor.poisson_ratio"] {
            let m = refused(field, f(v));
            assert!(m.starts_with("must lie in (-1, 0.5]"), "{field}: {m}");
        }
    }
}

#[test]
fn a_sensor_max_length_below_its_initial_length_is_refused() {
    let m = refused("paths[1].sensor.max_length", f(0.08));
    assert!(m.contains("initial_length"), "{m}");
}

#[test]
fn gravity_must_be_three_finite_numbers() {
    refused("environment.gravity", floats(&[0.0, -9.81]));
    refused("environment.gravity", floats(&[0.0, 0.0, -9.81, 0.0]));
    refused("environment.gravity", floats(&[]));
    assert_invalid(
        parse(&toml_with(
            "environment.gravity",
            floats(&[0.0, f64::NAN, -9.81]),
        )),
        "environment.gravity[1]",
    );
    // not a list of numbers: the parser says which key
    assert_parse(
        parse(&toml_with(
            "environment.gravity",
            Value::String("down".into()),
        )),
        "TOML",
        "gravity",
    );
    // zero gravity is a valid environment
    assert!(parse(&toml_with("environment.gravity", floats(&[0.0; 3]))).is_ok());
}

#[test]
fn path_count_must_be_one_to_eight() {
    refused("paths", Value::Array(vec![]));
    // no [[paths]] at all
    assert_invalid(parse(&toml_without("paths")), "paths");
    // nine paths
    let mut t = util::base_toml();
    let paths = t.get_mut("paths").unwrap().as_array_mut().unwrap();
    let p = paths[0].clone();
    while paths.len() < 9 {
        let mut q = p.clone();
        q.as_table_mut()
            .unwrap()
            .insert("name".into(), Value::String(format!("p{}", paths.len())));
        paths.push(q);
    }
    let text = toml::to_string(&t).unwrap();
    let m = assert_invalid(parse(&text), "paths");
    assert!(m.contains("got 9"), "{m}");
    // eight are fine
    t.get_mut("paths").unwrap().as_array_mut().unwrap().pop();
    assert!(parse(&toml::to_string(&t).unwrap()).is_ok());
}

#[test]
fn a_path_with_neither_actuator_nor_sensor_is_refused() {
    let mut t = util::base_toml();
    let p = t["paths"].as_array_mut().unwrap()[1]
        .as_table_mut()
        .unwrap();
    p.remove("actuator");
    // a sensor alone is a valid path ...
    assert!(parse(&toml::to_string(&t).unwrap()).is_ok());
    let p = t["paths"].as_array_mut().unwrap()[1]
        .as_table_mut()
        .unwrap();
    p.remove("sensor");
    // ... nothing at all is not
    assert_invalid(parse(&toml::to_string(&t).unwrap()), "paths[1]");
    // an actuator alone is valid too
    assert!(parse(&toml_without("paths[0].sensor")).is_ok());
}

#[test]
fn actuator_coefficients_must_be_exactly_five_finite_numbers() {
    for n in [0, 1, 4, 6] {
        let m = refused("paths[1].actuator.coefficients", floats(&vec![1.0; n]));
        assert!(m.contains(&format!("got {n}")), "{m}");
    }
    assert_invalid(
        parse(&toml_with(
            "paths[1].actuator.coefficients",
            floats(&[204.0, -6.97e-4, f64::NAN, 8.19e-3, 2.15e4]),
        )),
        "paths[1].actuator.coefficients[2]",
    );
    assert_invalid(
        parse(&toml_with(
            "paths[1].actuator.coefficients[4]",
            f(f64::INFINITY),
        )),
        "paths[1].actuator.coefficients[4]",
    );
}

#[test]
fn ogden_terms_must_be_one_to_four_and_match() {
    refused("paths[0].sensor.ogden_mu", floats(&[]));
    let m = refused("paths[0].sensor.ogden_mu", floats(&[1.0; 5]));
    assert!(m.contains("1 to 4"), "{m}");
    // mu and alpha of unequal lengths
    let m = refused("paths[3].sensor.ogden_alpha", floats(&[7.8766, 0.6886]));
    assert!(m.contains("as many"), "{m}");
    // four terms of each are fine
    let t = toml_with("paths[3].sensor.ogden_mu", floats(&[1.0, 2.0, 3.0, 4.0]));
    let mut tt: toml::Table = toml::from_str(&t).unwrap();
    tt["paths"].as_array_mut().unwrap()[3]["sensor"]
        .as_table_mut()
        .unwrap()
        .insert("ogden_alpha".into(), floats(&[1.0, 2.0, 3.0, 4.0]));
    let ok = parse(&toml::to_string(&tt).unwrap()).unwrap();
    assert_eq!(
        ok.to_segment()
            .unwrap()
            .path(3)
            .unwrap()
            .sensor
            .unwrap()
            .terms,
        4
    );
    // non-finite terms
    assert_invalid(
        parse(&toml_with("paths[0].sensor.ogden_mu[1]", f(f64::NAN))),
        "paths[0].sensor.ogden_mu[1]",
    );
    assert_invalid(
        parse(&toml_with(
            "paths[0].sensor.ogden_alpha[2]",
            f(f64::NEG_INFINITY),
        )),
        "paths[0].sensor.ogden_alpha[2]",
    );
}

#[test]
fn names_must_be_present_and_paths_named_uniquely() {
    assert_invalid(
        parse(&toml_with("name", Value::String("  ".into()))),
        "name",
    );
    assert_invalid(
        parse(&toml_with("paths[2].name", Value::String(String::new()))),
        "paths[2].name",
    );
    let m = assert_invalid(
        parse(&toml_with("paths[3].name", Value::String("2".into()))),
        "paths[3].name",
    );
    assert!(m.contains("paths[1]"), "{m}");
}

#[test]
fn unknown_keys_are_refused_and_named() {
    for (at, key) in [
        ("colour", "colour"),
        ("body.stiffnes", "stiffnes"),
        ("environment.wind", "wind"),
        ("features.friction", "friction"),
        ("limits.min_pressure", "min_pressure"),
        ("paths[2].beta2", "beta2"),
        ("paths[1].actuator.length", "length"),
        ("paths[0].sensor.widht", "widht"),
    ] {
        let m = assert_parse(parse(&toml_with(at, f(1.0))), "TOML", key);
        assert!(m.contains("unknown field"), "{m}");
    }
}

#[test]
fn missing_required_fields_are_named() {
    for (at, key) in [
        ("name", "name"),
        ("body", "body"),
        ("paths[0].beta1", "beta1"),
        ("paths[2].sensor.plastic_d0", "plastic_d0"),
        ("paths[1].actuator.coefficients", "coefficients"),
    ] {
        assert_parse(parse(&toml_without(at)), "TOML", key);
    }
}

#[test]
fn wrong_types_are_parse_errors() {
    assert_parse(
        parse(&toml_with("body.mass", Value::String("heavy".into()))),
        "TOML",
        "mass",
    );
    assert_parse(
        parse(&toml_with("features.gravity", f(1.0))),
        "TOML",
        "gravity",
    );
    assert_parse(parse("this is not toml"), "TOML", "");
}

#[test]
fn optional_sections_take_their_documented_defaults() {
    let text = "name = \"tiny\"\n\
        [body]\nlength = 0.1\nradius = 0.015\ncap_length = 0.043\nmass = 0.11\n\
        youngs_modulus = 216000\npoisson_ratio = 0.5\n\
        [features]\ngravity = false\n\
        [[paths]]\nname = \"a\"\nbeta0 = 0\nbeta1 = 0\n\
        [paths.actuator]\ncoefficients = [204.0, -6.97e-4, -4.25e3, 8.19e-3, 2.15e4]\n";
    let m = parse(text).unwrap();
    assert_eq!(m.description, "");
    assert_eq!(m.environment.gravity, vec![0.0, 0.0, -9.81]);
    assert_eq!(m.limits.max_pressure, 172_375.0);
    assert!(!m.features.gravity);
    assert!(m.features.compressibility && m.features.twist && m.features.interface);
    // integers are read as numbers
    assert_eq!(m.body.youngs_modulus, Some(216e3));
    let seg = m.to_segment().unwrap();
    assert_eq!(seg.path(0).unwrap().radius, 0.015);
    assert_eq!(seg.path(0).unwrap().interface_stiffness, None);
    assert_eq!(seg.n_sensors(), 0);
    assert_eq!(seg.gravity(), [0.0, 0.0, -9.81]);
}

#[test]
fn edits_in_code_are_checked_again_before_use_or_writing() {
    let mut m = parse(&toml_with("name", Value::String("ok".into()))).unwrap();
    m.paths[2].sensor.as_mut().unwrap().width = 0.0;
    match m.to_segment() {
        Err(e) => assert_eq!(e.field(), Some("paths[2].sensor.width")),
        Ok(_) => panic!("accepted"),
    }
    assert_eq!(
        m.to_toml_string().unwrap_err().field(),
        Some("paths[2].sensor.width")
    );
    assert_eq!(
        m.to_json_string().unwrap_err().field(),
        Some("paths[2].sensor.width")
    );
    m.paths[2].sensor.as_mut().unwrap().width = 0.01;
    m.paths[0].actuator.as_mut().unwrap().coefficients.pop();
    assert_eq!(
        m.to_segment().unwrap_err().field(),
        Some("paths[0].actuator.coefficients")
    );
}

/// The whole message of the error for `text`, which must be an `Invalid`
/// naming `field`; the field is also in the displayed message.
#[track_caller]
fn refused_text(text: &str, field: &str) -> String {
    let e = parse(text).unwrap_err();
    assert_eq!(e.field(), Some(field), "{e}");
    let shown = e.to_string();
    assert!(shown.starts_with(&format!("{field}: ")), "{shown}");
    shown
}

#[test]
fn a_sensor_law_that_is_not_stable_is_refused() {
    // issue 13: all Ogden moduli negative (the paper's, sign flipped)
    let text = toml_with(
        "paths[2].sensor.ogden_mu",
        floats(&[-2961.0, -50215.0, -75698.0]),
    );
    let m = refused_text(&text, "paths[2].sensor.ogden_mu");
    assert!(m.contains("not stable") && m.contains("E0"), "{m}");
    // E0 = sum mu_i (alpha_i + 1) with the paper's exponents
    let e0 = -(2961.0 * 8.8766 + (50215.0 + 75698.0) * 1.6886);
    let got: f64 = m
        .rsplit("got ")
        .next()
        .and_then(|v| v.strip_suffix(" Pa"))
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| panic!("no value in {m}"));
    assert!((got - e0).abs() <= 1e-9 * e0.abs(), "{got} vs {e0}");
    // the rule is the law's stiffness, not the signs: one negative term in
    // a stiff law is a valid fit, two that outweigh the rest are not
    assert!(parse(&toml_with(
        "paths[2].sensor.ogden_mu",
        floats(&[-2961.0, 50215.0, 75698.0]),
    ))
    .is_ok());
    refused(
        "paths[2].sensor.ogden_mu",
        floats(&[-2961.0, 50215.0, -75698.0]),
    );
    // exponents of -1 make eq. 12's f vanish identically: E0 = 0
    let text = toml_with("paths[0].sensor.ogden_alpha", floats(&[-1.0; 3]));
    let m = refused_text(&text, "paths[0].sensor.ogden_mu");
    assert!(m.contains("got 0 Pa"), "{m}");
}

#[test]
fn ogden_exponents_that_are_all_zero_are_refused() {
    let text = toml_with("paths[1].sensor.ogden_alpha", floats(&[0.0; 3]));
    let m = refused_text(&text, "paths[1].sensor.ogden_alpha");
    assert!(m.contains("must not all be 0"), "{m}");
    // one zero exponent among others is a term that adds nothing, not an error
    assert!(parse(&toml_with(
        "paths[1].sensor.ogden_alpha",
        floats(&[7.8766, 0.0, 0.6886]),
    ))
    .is_ok());
}

#[test]
fn an_actuator_that_cannot_produce_a_pressure_driven_force_is_refused() {
    let field = "paths[3].actuator.coefficients";
    let m = refused_text(&toml_with(field, floats(&[0.0; 5])), field);
    assert!(m.contains("no force"), "{m}");
    // c1 = c3 = 0: a force that does not depend on the pressure
    let m = refused_text(
        &toml_with(field, floats(&[204.0, 0.0, -4.25e3, 0.0, 2.15e4])),
        field,
    );
    assert!(m.contains("c1 and c3") && m.contains("pressure"), "{m}");
    // either pressure term alone drives it
    for c in [
        [204.0, 0.0, -4.25e3, 8.19e-3, 2.15e4],
        [204.0, -6.97e-4, -4.25e3, 0.0, 2.15e4],
        [0.0, 1e-3, 0.0, 0.0, 0.0],
    ] {
        assert!(parse(&toml_with(field, floats(&c))).is_ok(), "{c:?}");
    }
}

#[test]
fn every_preset_passes_the_physical_checks() {
    for name in softskin_model::preset_names() {
        let m = softskin_model::preset(name).unwrap();
        m.validate().unwrap();
        // and each edit above is refused on every path, not only the one tested
        for i in 0..m.paths.len() {
            let mut bad = m.clone();
            if let Some(a) = bad.paths[i].actuator.as_mut() {
                a.coefficients = vec![0.0; 5];
                let field = format!("paths[{i}].actuator.coefficients");
                assert_eq!(bad.validate().unwrap_err().field(), Some(field.as_str()));
            }
            let mut bad = m.clone();
            if let Some(s) = bad.paths[i].sensor.as_mut() {
                s.ogden_mu.iter_mut().for_each(|v| *v = -*v);
                let field = format!("paths[{i}].sensor.ogden_mu");
                assert_eq!(bad.validate().unwrap_err().field(), Some(field.as_str()));
            }
        }
    }
}

/// `features.gravity_model` (issue 20): `"lumped"` (the default, seed 000
/// eqs. 15-16) or `"distributed"`; anything else is refused naming the
/// key and the two choices.
#[test]
fn the_gravity_model_is_lumped_or_distributed() {
    use softskin_core::features::GravityModel;
    let base = parse(&toml_with("body.length", f(0.1))).unwrap();
    assert_eq!(base.features.gravity_model, GravityModel::Lumped);
    let m = parse(&toml_with(
        "features.gravity_model",
        Value::String("distributed".into()),
    ))
    .unwrap();
    assert_eq!(m.features.gravity_model, GravityModel::Distributed);
    let seg = m.to_segment().unwrap();
    assert_eq!(seg.features().gravity_model, GravityModel::Distributed);
    let msg = assert_parse(
        parse(&toml_with(
            "features.gravity_model",
            Value::String("spread".into()),
        )),
        "TOML",
        "spread",
    );
    assert!(
        msg.contains("lumped") && msg.contains("distributed"),
        "{msg}"
    );
}

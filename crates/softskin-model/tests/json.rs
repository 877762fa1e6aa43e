//! The JSON form: same structure, same checks, same field names.

mod util;

use serde_json::json;
use softskin_model::{ModelError, ModelFile};
use util::{assert_invalid, assert_parse, json_with};

fn parse(text: &str) -> Result<ModelFile, ModelError> {
    ModelFile::from_json_str(text)
}

#[test]
fn the_base_json_model_is_valid() {
    assert!(parse(&json_with("name", json!("ok"))).is_ok());
}

#[test]
fn bad_values_name_their_field() {
    let e = parse(&json_with("paths[2].sensor.width", json!(0.0))).unwrap_err();
    assert_eq!(e.to_string(), "paths[2].sensor.width: must be > 0, got 0");
    assert_invalid(
        parse(&json_with("body.poisson_ratio", json!(0.7))),
        "body.poisson_ratio",
    );
    assert_invalid(
        parse(&json_with("paths[1].sensor.ogden_alpha", json!([1.0]))),
        "paths[1].sensor.ogden_alpha",
    );
    assert_invalid(
        parse(&json_with(
            "paths[0].actuator.coefficients",
            json!([1.0, 2.0]),
        )),
        "paths[0].actuator.coefficients",
    );
    assert_invalid(
        parse(&json_with("environment.gravity", json!([0.0, -9.81]))),
        "environment.gravity",
    );
    assert_invalid(parse(&json_with("paths", json!([]))), "paths");
    assert_invalid(
        parse(&json_with("limits.max_pressure", json!(-1.0))),
        "limits.max_pressure",
    );
    assert_invalid(
        parse(&json_with("paths[3].interface_stiffness", json!(0))),
        "paths[3].interface_stiffness",
    );
}

#[test]
fn null_optionals_read_as_absent() {
    let m = parse(&json_with("paths[0].sensor", json!(null))).unwrap();
    assert!(m.paths[0].sensor.is_none());
    let m = parse(&json_with("body.bending_stiffness", json!(null))).unwrap();
    assert!(m.body.bending_stiffness.is_none());
}

#[test]
fn unknown_keys_and_out_of_range_numbers_are_parse_errors() {
    assert_parse(parse(&json_with("extra", json!(1))), "JSON", "extra");
    assert_parse(
        parse(&json_with("body.color", json!("red"))),
        "JSON",
        "color",
    );
    assert_parse(
        parse(&json_with("paths[1].twist", json!(1.0))),
        "JSON",
        "twist",
    );
    // JSON has no NaN or infinity; 1e400 overflows f64
    let text = json_with("body.mass", json!(0.5)).replace("0.5", "1e400");
    assert_parse(parse(&text), "JSON", "");
    assert_parse(parse("{ not json"), "JSON", "");
}

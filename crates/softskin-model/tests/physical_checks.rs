//! Each physical rule is the core's, written once (issue 19): a model file
//! built from any preset with one physical value made invalid (0, negative,
//! NaN, or outside the Poisson range) is refused by `to_segment` with the
//! file's field in the message, and the same value in a hand-built core
//! `Segment` is refused by `Segment::new` naming the same field (the file's
//! `paths[i].` prefix being the core error's path index) with the same text.

use proptest::prelude::*;
use softskin_core::body::Body;
use softskin_core::error::InputField;
use softskin_core::path::Path;
use softskin_core::{Features, Segment};
use softskin_model::{preset, preset_names, ModelFile};

/// What values of a field are inadmissible.
#[derive(Clone, Copy, Debug)]
enum Rule {
    /// Must be finite and `> 0`: 0, negative and NaN are all refused.
    Positive,
    /// A Poisson ratio, in (-1, 0.5]: NaN, -1.5 and 0.6 are refused.
    Poisson,
}

impl Rule {
    fn bad_value(self, pick: usize, magnitude: f64) -> f64 {
        match (self, pick % 3) {
            (Rule::Positive, 0) => 0.0,
            (Rule::Positive, 1) => -magnitude,
            (Rule::Poisson, 1) => -1.0 - magnitude,
            (Rule::Poisson, 0) => 0.5 + magnitude,
            _ => f64::NAN,
        }
    }
}

/// The core's inputs of a segment, edited in place.
struct Parts {
    body: Body,
    paths: Vec<Path>,
    max_pressure: f64,
}

/// One physical field: its name in the file (within a path for a path's
/// field), its rule, and how to set it in the file and in the core's parts
/// (`false` when the path has nothing there, e.g. no sensor).
struct Field {
    name: &'static str,
    per_path: bool,
    rule: Rule,
    file: fn(&mut ModelFile, usize, f64) -> bool,
    core: fn(&mut Parts, usize, f64),
}

macro_rules! body_field {
    ($name:literal, $f:ident, $rule:expr) => {
        Field {
            name: concat!("body.", $name),
            per_path: false,
            rule: $rule,
            file: |m, _, v| {
                m.body.$f = v.into();
                true
            },
            core: |p, _, v| p.body.$f = v.into(),
        }
    };
}

macro_rules! sensor_field {
    ($name:literal, $f:ident, $rule:expr) => {
        Field {
            name: concat!("sensor.", $name),
            per_path: true,
            rule: $rule,
            file: |m, k, v| match m.paths[k].sensor.as_mut() {
                Some(s) => {
                    s.$f = v.into();
                    true
                }
                None => false,
            },
            core: |p, k, v| {
                if let Some(s) = p.paths[k].sensor.as_mut() {
                    s.$f = v.into();
                }
            },
        }
    };
}

fn fields() -> Vec<Field> {
    vec![
        body_field!("length", length, Rule::Positive),
        body_field!("radius", radius, Rule::Positive),
        body_field!("cap_length", cap_length, Rule::Positive),
        body_field!("mass", mass, Rule::Positive),
        body_field!("youngs_modulus", youngs_modulus, Rule::Positive),
        body_field!("poisson_ratio", poisson_ratio, Rule::Poisson),
        body_field!("bending_stiffness", bending_stiffness, Rule::Positive),
        body_field!("axial_stiffness", axial_stiffness, Rule::Positive),
        body_field!("torsional_stiffness", torsional_stiffness, Rule::Positive),
        Field {
            name: "limits.max_pressure",
            per_path: false,
            rule: Rule::Positive,
            file: |m, _, v| {
                m.limits.max_pressure = v;
                true
            },
            core: |p, _, v| p.max_pressure = v,
        },
        Field {
            name: "radius",
            per_path: true,
            rule: Rule::Positive,
            file: |m, k, v| {
                m.paths[k].radius = Some(v);
                true
            },
            core: |p, k, v| p.paths[k].radius = v,
        },
        Field {
            name: "interface_stiffness",
            per_path: true,
            rule: Rule::Positive,
            file: |m, k, v| {
                m.paths[k].interface_stiffness = Some(v);
                true
            },
            core: |p, k, v| p.paths[k].interface_stiffness = Some(v),
        },
        sensor_field!("width", width, Rule::Positive),
        sensor_field!("thickness", thickness, Rule::Positive),
        sensor_field!("initial_length", initial_length, Rule::Positive),
        sensor_field!("max_length", max_length, Rule::Positive),
        sensor_field!("poisson_ratio", poisson_ratio, Rule::Poisson),
    ]
}

/// The file's name of a field, for path `k` when it is a path's.
fn file_name(f: &Field, k: usize) -> String {
    if f.per_path {
        format!("paths[{k}].{}", f.name)
    } else {
        f.name.to_string()
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn one_bad_value_is_refused_by_the_file_and_the_core_naming_the_same_field(
        which_preset in 0..preset_names().len(),
        which_field in 0..fields().len(),
        which_path in 0usize..8,
        pick in 0usize..3,
        magnitude in 1e-9f64..1e3,
    ) {
        let fields = fields();
        let field = &fields[which_field];
        let mut file = preset(preset_names()[which_preset]).unwrap();
        let good = file.to_segment().unwrap();
        let k = which_path % file.paths.len();
        let v = field.rule.bad_value(pick, magnitude);
        prop_assume!((field.file)(&mut file, k, v));
        let name = file_name(field, k);

        // the file: refused by to_segment, naming the file's field
        let e = file.to_segment().unwrap_err();
        prop_assert_eq!(e.field(), Some(name.as_str()), "{}", e);
        let shown = e.to_string();
        prop_assert!(shown.starts_with(&format!("{name}: ")), "{}", shown);

        // the core: the same value in a hand-built segment
        let mut parts = Parts {
            body: *good.body(),
            paths: good.paths().copied().collect(),
            max_pressure: good.max_pressure(),
        };
        (field.core)(&mut parts, k, v);
        let core = Segment::new(
            parts.body,
            &parts.paths,
            Features::ALL,
            good.gravity(),
            parts.max_pressure,
        )
        .unwrap_err();
        let expected = InputField {
            path: field.per_path.then_some(k),
            what: field.name,
        };
        prop_assert_eq!(core.field(), Some(expected), "{}", core);
        // one rule, one text: the file's message is the core's
        prop_assert_eq!(core.to_string(), shown);
    }
}

#[test]
fn the_rules_moved_into_the_core_hold_for_a_hand_built_segment() {
    // a Rust user building a Segment by hand gets the rules the model
    // crate alone had before (issue 19), with the path named
    let good = preset("parallel-dragonskin10")
        .unwrap()
        .to_segment()
        .unwrap();
    let paths: Vec<Path> = good.paths().copied().collect();
    let refused = |edit: &dyn Fn(&mut Vec<Path>)| {
        let mut p = paths.clone();
        edit(&mut p);
        Segment::new(
            *good.body(),
            &p,
            Features::ALL,
            good.gravity(),
            good.max_pressure(),
        )
        .unwrap_err()
        .to_string()
    };
    let m2 = refused(&|p| {
        let a = p[1].actuator.as_mut().unwrap();
        a.coefficients[1] = 0.0;
        a.coefficients[3] = 0.0;
    });
    assert!(
        m2.starts_with("paths[1].actuator.coefficients: c1 and c3"),
        "{m2}"
    );
    let m = refused(&|p| p[2].actuator.as_mut().unwrap().coefficients = [0.0; 5]);
    assert!(
        m.starts_with("paths[2].actuator.coefficients: must not all be 0"),
        "{m}"
    );
    let m = refused(&|p| {
        let s = p[0].sensor.as_mut().unwrap();
        s.max_length = Some(s.initial_length * 0.9);
    });
    assert!(
        m.starts_with("paths[0].sensor.max_length: must be >= initial_length"),
        "{m}"
    );
    let m = refused(&|p| {
        let s = p[3].sensor.as_mut().unwrap();
        s.ogden_mu.iter_mut().for_each(|v| *v = -*v);
    });
    assert!(
        m.starts_with("paths[3].sensor.ogden_mu: the sensor law is not stable"),
        "{m}"
    );
    let m = refused(&|p| p[1].sensor.as_mut().unwrap().ogden_alpha = [0.0; 4]);
    assert!(
        m.starts_with("paths[1].sensor.ogden_alpha: must not all be 0"),
        "{m}"
    );
    let m = refused(&|p| p[2].sensor.as_mut().unwrap().ogden_alpha[1] = f64::NAN);
    assert_eq!(m, "paths[2].sensor.ogden_alpha[1]: must be finite, got NaN");
    let m = refused(&|p| {
        p[3].actuator = None;
        p[3].sensor = None;
    });
    assert_eq!(m, "paths[3]: must carry an actuator, a sensor or both");
    // and replacing a path checks it the same way, with its index
    let mut bad = paths[2];
    bad.sensor.as_mut().unwrap().width = 0.0;
    assert_eq!(
        good.with_path(2, bad).unwrap_err().to_string(),
        "paths[2].sensor.width: must be > 0, got 0"
    );
}

#[test]
fn features_read_into_the_core_type_with_its_defaults() {
    // an empty [features] (or none) is Features::ALL, field by field the
    // file's documented defaults: all on, strain_stiffening off
    let text = softskin_model::preset_source("parallel-dragonskin10").unwrap();
    let mut t: toml::Table = toml::from_str(text).unwrap();
    t.insert("features".into(), toml::Value::Table(toml::Table::new()));
    let m = ModelFile::from_toml_str(&toml::to_string(&t).unwrap()).unwrap();
    assert_eq!(m.features, Features::ALL);
    assert!(!m.features.strain_stiffening && m.features.twist);
    t.remove("features");
    let m = ModelFile::from_toml_str(&toml::to_string(&t).unwrap()).unwrap();
    assert_eq!(m.features, Features::ALL);
}

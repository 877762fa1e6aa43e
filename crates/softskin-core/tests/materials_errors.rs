//! Bad parameters and bad stretches give typed errors naming the field.

use softskin_core::materials::{
    Hyperelastic, Material, MaterialError, Mode, MooneyRivlin, NeoHookean, Ogden, OgdenConvention,
    SensorLaw, Yeoh, PRESETS,
};

fn field(e: MaterialError) -> &'static str {
    match e {
        MaterialError::NotFinite { field, .. }
        | MaterialError::NotPositive { field, .. }
        | MaterialError::OutOfRange { field, .. } => field,
        other => panic!("not a parameter error: {other:?}"),
    }
}

#[test]
fn constructors_name_the_bad_field() {
    assert_eq!(field(NeoHookean::new(-1.0).unwrap_err()), "neo_hookean.mu");
    assert_eq!(
        field(NeoHookean::from_youngs_modulus(0.0).unwrap_err()),
        "neo_hookean.e0"
    );
    assert_eq!(
        field(MooneyRivlin::new(f64::NAN, 1.0).unwrap_err()),
        "mooney_rivlin.c10"
    );
    assert_eq!(
        field(MooneyRivlin::new(-2.0, 1.0).unwrap_err()),
        "mooney_rivlin.c10 + mooney_rivlin.c01"
    );
    assert_eq!(field(Yeoh::new(0.0, 1.0, 1.0).unwrap_err()), "yeoh.c1");
    assert_eq!(field(Yeoh::new(1.0, 1.0, f64::NAN).unwrap_err()), "yeoh.c3");
    let c = OgdenConvention::Classic;
    assert_eq!(
        field(Ogden::new(&[1.0; 5], &[1.0; 5], c).unwrap_err()),
        "ogden.terms"
    );
    assert_eq!(
        field(Ogden::new(&[1.0, 1.0, 1.0], &[2.0, 2.0, 0.0], c).unwrap_err()),
        "ogden.alpha[2]"
    );
    assert_eq!(
        field(Ogden::new(&[1.0, f64::INFINITY], &[2.0, 2.0], c).unwrap_err()),
        "ogden.mu[1]"
    );
    assert!(field(Ogden::new(&[1.0], &[-2.0], c).unwrap_err()).starts_with("ogden.mu"));

    let mut s = SensorLaw::PAPER;
    s.gamma[1] = f64::NAN;
    assert_eq!(field(s.validate().unwrap_err()), "sensor_law.gamma[1]");
    s = SensorLaw::PAPER;
    s.terms = 0;
    assert_eq!(field(s.validate().unwrap_err()), "sensor_law.terms");
    s = SensorLaw::PAPER;
    s.mu = [-1.0; 4];
    assert!(field(s.validate().unwrap_err()).starts_with("sensor_law.mu"));

    // plain data: a hand-built bad value is caught by validate, also
    // through the enum
    let m = Material::Yeoh(Yeoh {
        c1: 1.0,
        c2: f64::NAN,
        c3: 0.0,
    });
    assert_eq!(field(m.validate().unwrap_err()), "yeoh.c2");
}

#[test]
fn messages_name_the_field() {
    let msg = Yeoh::new(-5.0, 0.0, 0.0).unwrap_err().to_string();
    assert!(msg.starts_with("yeoh.c1:") && msg.contains("-5"), "{msg}");
}

#[test]
fn bad_stretches_are_rejected_everywhere() {
    for p in &PRESETS {
        let m = p.material;
        for &l in &[0.0, -1.0, f64::NAN, f64::INFINITY] {
            for mode in Mode::ALL {
                assert!(matches!(
                    m.nominal_stress(mode, l),
                    Err(MaterialError::BadStretch { .. })
                ));
                assert!(matches!(
                    m.tangent(mode, l),
                    Err(MaterialError::BadStretch { .. })
                ));
            }
            assert!(matches!(
                m.uniaxial(l),
                Err(MaterialError::BadStretch { .. })
            ));
            assert!(matches!(
                m.energy([l, 1.0, 1.0]),
                Err(MaterialError::BadStretch { .. })
            ));
        }
        assert!(matches!(
            m.energy([1.1, 1.0, 1.0]),
            Err(MaterialError::Compressible { .. })
        ));
    }
}

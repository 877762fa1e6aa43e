//! Seed 000's sensor law as a material against `Sensor::tension` (eq. 12 in
//! `sensor.rs`) divided by the section `w t`, plasticity off.

use proptest::prelude::*;
use softskin_core::dual::Dual;
use softskin_core::materials::sensor_law::FITTED_MAX_STRETCH;
use softskin_core::materials::{Hyperelastic, MaterialError, Mode, SensorLaw};
use softskin_core::sensor::Sensor;

fn nominal_from_sensor(s: &Sensor, l: f64) -> f64 {
    s.tension(l * s.initial_length, 0.0, false) / (s.width * s.thickness)
}

proptest! {
    #[test]
    fn matches_sensor_tension_per_section(l in 1.0f64..2.0) {
        let s = Sensor::PAPER;
        let law = SensorLaw::from_sensor(&s).unwrap();
        let ours = law.uniaxial(l).unwrap();
        let theirs = nominal_from_sensor(&s, l);
        prop_assert!((ours - theirs).abs() <= 1e-12 * (1.0 + theirs.abs()), "{l}: {ours} vs {theirs}");

        // and the tangent against the sensor's exact length derivative
        let d = s.tension(Dual::<1>::var(l * s.initial_length, 0), 0.0, false).d[0];
        let theirs_t = d * s.initial_length / (s.width * s.thickness);
        let ours_t = law.tangent(Mode::Uniaxial, l).unwrap();
        prop_assert!((ours_t - theirs_t).abs() <= 1e-10 * (1.0 + theirs_t.abs()));
    }
}

#[test]
fn paper_constants_and_from_sensor_agree() {
    assert_eq!(
        SensorLaw::from_sensor(&Sensor::PAPER).unwrap(),
        SensorLaw::PAPER
    );
    // E0 = sum mu (gamma + 1), about 239 kPa
    let e0 = SensorLaw::PAPER.e0();
    assert!((e0 - 238_901.0).abs() < 1.0, "{e0}");
}

#[test]
fn slack_is_the_sensors_business() {
    // the sensor carries no load below its rest length; the law itself is
    // the bare formula, negative in compression
    let s = Sensor::PAPER;
    assert_eq!(nominal_from_sensor(&s, 0.9), 0.0);
    assert!(SensorLaw::PAPER.uniaxial(0.9).unwrap() < 0.0);
}

#[test]
fn stable_over_the_fitted_range() {
    let law = SensorLaw::PAPER;
    for i in 0..=200 {
        let l = 1.0 + (FITTED_MAX_STRETCH - 1.0) * i as f64 / 200.0;
        assert!(law.tangent(Mode::Uniaxial, l).unwrap() > 0.0, "{l}");
    }
}

#[test]
fn compressible_sensor_is_rejected() {
    let mut s = Sensor::PAPER;
    s.poisson_ratio = 0.3;
    assert!(matches!(
        SensorLaw::from_sensor(&s),
        Err(MaterialError::OutOfRange {
            field: "sensor.poisson_ratio",
            ..
        })
    ));
}

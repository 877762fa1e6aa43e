//! The validity flags of an equilibrium in words: one text per flag and
//! path, in a fixed order, only where the bit of that path is set.

use softskin_core::mechanics::{PathWarning, Validity};

#[test]
fn each_flag_of_a_path_has_its_text() {
    let v = Validity {
        actuator_off_branch: 0b001,
        sensor_over_range: 0b011,
        pressure_out_of_range: 0b100,
    };
    let text = |k: usize| -> Vec<String> {
        v.path_warnings(k, 172_400.0)
            .map(|w| w.to_string())
            .collect()
    };
    assert_eq!(
        text(0),
        [
            "actuator length below the fitted law's physical branch",
            "sensor stretched past its fitted range"
        ]
    );
    assert_eq!(text(1), ["sensor stretched past its fitted range"]);
    assert_eq!(text(2), ["pressure outside [0, 172400] Pa"]);
    assert!(text(3).is_empty());
    // past the flags' 8 bits: nothing, no panic
    assert!(text(8).is_empty() && text(usize::MAX).is_empty());
    assert_eq!(Validity::default().path_warnings(0, 1.0).count(), 0);
    assert_eq!(
        v.path_warnings(2, 5.0).next(),
        Some(PathWarning::PressureOutOfRange { max_pressure: 5.0 })
    );
}

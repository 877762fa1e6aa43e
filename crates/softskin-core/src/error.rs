//! Typed errors of the core crate.

use crate::materials::MaterialError;

/// A model or input that the core cannot use. Each variant names what is
/// wrong; the core never panics on bad input.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum InputError {
    /// A value of the segment (body, path, actuator, sensor, gravity,
    /// limits, the path list) is inadmissible: the field and what is wrong,
    /// e.g. `paths[2].sensor.width: must be > 0, got 0`.
    #[error("{field}: {problem}")]
    Invalid {
        /// The field at fault (with its path, if it is a path's).
        field: InputField,
        /// What is wrong with its value.
        problem: InputProblem,
    },
    /// The pressure vector's length is not the number of actuators.
    #[error("expected {expected} pressures (one per actuator), got {got}")]
    PressureCount {
        /// Number of actuators.
        expected: usize,
        /// Number of pressures given.
        got: usize,
    },
    /// A pressure is not finite.
    #[error("pressure {index} is not finite")]
    PressureNotFinite {
        /// Index of the actuator.
        index: usize,
    },
    /// The host law's constants are invalid (the law's own error, which
    /// names its constant, e.g. `yeoh.c1`).
    #[error("body.host_law: {0}")]
    HostLaw(MaterialError),
    /// The sensor law (uniaxial only) cannot be a host law.
    #[error("body.host_law: {0}")]
    BadHostLaw(&'static str),
    /// A state with a non-finite component or a non-positive stretch.
    #[error("state must be finite with lambda > 0")]
    BadState,
}

/// The field an [`InputError::Invalid`] is about, named as in the model
/// file (`shared/spec/model-file.md`): `body.length`, or a path's field
/// `paths[2].sensor.width` (0-based path index).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct InputField {
    /// The path the field belongs to (0-based), `None` for the body, the
    /// environment, the limits and the path list.
    pub path: Option<usize>,
    /// The field's name, within its path for a path's field
    /// (`sensor.width`); empty for the path as a whole.
    pub what: &'static str,
}

impl core::fmt::Display for InputField {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match (self.path, self.what) {
            (Some(k), "") => write!(f, "paths[{k}]"),
            (Some(k), what) => write!(f, "paths[{k}].{what}"),
            (None, what) => f.write_str(what),
        }
    }
}

/// What is wrong with a field's value ([`InputError::Invalid`]).
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum InputProblem {
    /// A value that must be finite is not.
    #[error("must be finite, got {value}")]
    NotFinite {
        /// Its value.
        value: f64,
    },
    /// A value that must be positive is not.
    #[error("must be > 0, got {value}")]
    NotPositive {
        /// Its value.
        value: f64,
    },
    /// A value outside its admissible range.
    #[error("must lie in {range}, got {value}")]
    OutOfRange {
        /// The admissible range, in words.
        range: &'static str,
        /// Its value.
        value: f64,
    },
    /// A value below another field's (e.g. a sensor's `max_length` below
    /// its `initial_length`).
    #[error("must be >= {bound_name} ({bound}), got {value}")]
    Below {
        /// The other field's name.
        bound_name: &'static str,
        /// The other field's value.
        bound: f64,
        /// Its value.
        value: f64,
    },
    /// A list with too few or too many entries.
    #[error("must have {range} entries, got {got}")]
    Count {
        /// The admissible number, in words (`"1 to 8"`).
        range: &'static str,
        /// The number given.
        got: usize,
    },
    /// A sensor law that is not stable: its small-strain modulus
    /// `E0 = sum(mu_i (alpha_i + 1))` (seed 000 eq. 12) is not `> 0`.
    #[error(
        "the sensor law is not stable: its small-strain modulus \
         E0 = sum(mu_i (alpha_i + 1)) (eq. 12) must be > 0 (a stretched sensor \
         must pull), got {e0} Pa"
    )]
    UnstableSensorLaw {
        /// The law's `E0` (Pa).
        e0: f64,
    },
    /// A rule about the field's values that is not a sign or a range.
    #[error("{0}")]
    Rule(&'static str),
}

impl InputError {
    /// An [`InputError::Invalid`] for `what` (not a path's field).
    pub(crate) const fn invalid(what: &'static str, problem: InputProblem) -> Self {
        InputError::Invalid {
            field: InputField { path: None, what },
            problem,
        }
    }

    /// The same error, about path `k`'s field (a path's own checks do not
    /// know its index; the segment adds it).
    pub const fn at_path(self, k: usize) -> Self {
        match self {
            InputError::Invalid { field, problem } => InputError::Invalid {
                field: InputField {
                    path: Some(k),
                    what: field.what,
                },
                problem,
            },
            e => e,
        }
    }

    /// The field at fault, for an [`InputError::Invalid`].
    pub const fn field(&self) -> Option<InputField> {
        match self {
            InputError::Invalid { field, .. } => Some(*field),
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::string::ToString;

    #[test]
    fn a_path_field_is_named_as_in_the_model_file() {
        let e = InputError::invalid("sensor.width", InputProblem::NotPositive { value: 0.0 });
        assert_eq!(e.to_string(), "sensor.width: must be > 0, got 0");
        assert_eq!(
            e.at_path(2).to_string(),
            "paths[2].sensor.width: must be > 0, got 0"
        );
        let whole = InputError::invalid("", InputProblem::Rule("must carry something")).at_path(1);
        assert_eq!(whole.to_string(), "paths[1]: must carry something");
        // only field errors take a path
        assert_eq!(InputError::BadState.at_path(3), InputError::BadState);
    }
}

/// A setting out of its admissible range: the field (of the settings
/// struct that was checked, e.g. [`EstimatorSettings`](crate::estimate::EstimatorSettings)'s
/// `sensor_noise`) and what it must be. The one error of every
/// `*Settings::validate` of the core.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{field}: must be {requirement}")]
pub struct InvalidSetting {
    /// The field.
    pub field: &'static str,
    /// What it must be.
    pub requirement: &'static str,
}

impl InvalidSetting {
    /// `field` must be `requirement`.
    pub const fn new(field: &'static str, requirement: &'static str) -> Self {
        InvalidSetting { field, requirement }
    }
}

//! Typed errors of the core crate.

/// A model or input that the core cannot use. Each variant names what is
/// wrong; the core never panics on bad input.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum InputError {
    /// A parameter that must be finite is not.
    #[error("{0}: must be finite")]
    NotFinite(&'static str),
    /// A parameter that must be positive is not.
    #[error("{what}: must be > 0, got {value}")]
    NotPositive {
        /// The parameter.
        what: &'static str,
        /// Its value.
        value: f64,
    },
    /// A parameter outside its admissible range.
    #[error("{what}: must lie in {range}, got {value}")]
    OutOfRange {
        /// The parameter.
        what: &'static str,
        /// The admissible range, in words.
        range: &'static str,
        /// Its value.
        value: f64,
    },
    /// Too many or too few paths.
    #[error("a segment has 1 to 8 paths, got {0}")]
    PathCount(usize),
    /// A path carries neither an actuator nor a sensor.
    #[error("path {0} has neither an actuator nor a sensor")]
    EmptyPath(usize),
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
    /// The host law cannot serve as one (invalid constants, or the sensor
    /// law, which is uniaxial only).
    #[error("body.host_law: {0}")]
    BadHostLaw(&'static str),
    /// A state with a non-finite component or a non-positive stretch.
    #[error("state must be finite with lambda > 0")]
    BadState,
}

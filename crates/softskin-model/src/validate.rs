//! Checking a model file, with the field at fault named as in the file
//! (`paths[2].sensor.width`, 0-based index). Nothing is fixed silently: the
//! first inadmissible value is an error.
//!
//! Each rule is written once. The physical ones (signs, ranges, the
//! actuator's and the sensor law's) are the core's: [`Segment::new`] runs
//! them when [`ModelFile::to_segment`] builds the segment, and its error
//! already names the field as the file does. This module holds only what
//! the core cannot know: names, the lengths of the file's lists, and the
//! mapping of a core error onto the file's field.

use crate::error::ModelError;
use crate::file::{BodyFile, ModelFile};
use softskin_core::materials::MaterialError;
use softskin_core::{InputError, Segment};

/// Number of coefficients of the actuator law (eq. 10).
pub const ACTUATOR_COEFFICIENTS: usize = 5;

impl ModelFile {
    /// Checks every value of the file, by building its segment
    /// ([`ModelFile::to_segment`]): each check runs once.
    ///
    /// Refused by the file's own checks: an empty name; empty or duplicate
    /// path names; an unknown `body.material`; a `body` with neither
    /// `youngs_modulus` nor `material`; gravity without exactly 3
    /// components; actuator coefficients that are not exactly 5; Ogden
    /// lists of 0 or more than 4 terms, or of unequal lengths; an invalid
    /// `[estimator]` section. Refused by the core ([`Segment::new`]):
    /// 0 or more than 8 paths; a path with neither actuator nor sensor;
    /// non-finite numbers; lengths, radii, mass, modulus, stiffnesses,
    /// sensor width and thickness, and `max_pressure` that are not `> 0`;
    /// Poisson ratios outside (-1, 0.5]; a sensor `max_length` below its
    /// `initial_length`; invalid `body.yeoh` constants; and, as physically
    /// meaningless, an actuator whose force does not depend on its pressure
    /// (`c1 = c3 = 0`, among them all coefficients 0: no force at all), Ogden
    /// exponents that are all 0, and a sensor law that is not stable, whose
    /// small-strain modulus `E0 = sum(mu_i (alpha_i + 1))` (eq. 12) is not
    /// `> 0` (a stretched sensor would push). The error names the field,
    /// e.g. `paths[2].sensor.width: must be > 0, got 0`.
    pub fn validate(&self) -> Result<(), ModelError> {
        self.to_segment().map(|_: Segment| ())
    }

    /// The checks of names and of the estimator section, which the core
    /// does not have.
    pub(crate) fn check_file(&self) -> Result<(), ModelError> {
        if self.name.trim().is_empty() {
            return Err(ModelError::invalid("name", "must not be empty"));
        }
        for (i, p) in self.paths.iter().enumerate() {
            if p.name.trim().is_empty() {
                return Err(ModelError::invalid(
                    format!("paths[{i}].name"),
                    "must not be empty",
                ));
            }
            if let Some(j) = self.paths[..i].iter().position(|q| q.name == p.name) {
                return Err(ModelError::invalid(
                    format!("paths[{i}].name"),
                    format!("must be unique, {:?} is also paths[{j}].name", p.name),
                ));
            }
        }
        if let Some(e) = &self.estimator {
            e.validate()?;
        }
        Ok(())
    }

    /// `environment.gravity` as the core's three components (m/s^2); their
    /// values are the core's to check.
    pub(crate) fn gravity(&self) -> Result<[f64; 3], ModelError> {
        three_components("environment.gravity", &self.environment.gravity)
    }
}

/// The three components of a vector field `field` of the file (gravity, a
/// chain's payload force), or an error naming it.
pub(crate) fn three_components(field: &str, v: &[f64]) -> Result<[f64; 3], ModelError> {
    match v {
        &[x, y, z] => Ok([x, y, z]),
        g => Err(ModelError::invalid(
            field,
            format!("must have 3 components, got {}", g.len()),
        )),
    }
}

impl ModelError {
    /// A core error on the segment built from a file whose body is `body`,
    /// as the file's field. The core names its fields as the file does
    /// (`paths[2].sensor.width`), except the host law's constants, which the
    /// file holds in `body.yeoh` (or names by `body.material`).
    pub(crate) fn from_core(e: InputError, body: &BodyFile) -> ModelError {
        match e {
            InputError::Invalid { field, problem } => {
                ModelError::invalid(field.to_string(), problem.to_string())
            }
            InputError::HostLaw(law) => {
                use softskin_core::error::InputProblem as P;
                let (constant, problem) = match law {
                    MaterialError::NotFinite { field, value } => (field, P::NotFinite { value }),
                    MaterialError::NotPositive { field, value } => {
                        (field, P::NotPositive { value })
                    }
                    MaterialError::OutOfRange {
                        field,
                        range,
                        value,
                    } => (field, P::OutOfRange { range, value }),
                    other => return ModelError::invalid("body", other.to_string()),
                };
                let field = match (body.yeoh.is_some(), constant) {
                    (true, "yeoh.c1") => "body.yeoh[0] (C1)".to_string(),
                    (true, "yeoh.c2") => "body.yeoh[1] (C2)".to_string(),
                    (true, "yeoh.c3") => "body.yeoh[2] (C3)".to_string(),
                    (true, c) => format!("body.yeoh ({c})"),
                    (false, c) => format!("body.material ({c})"),
                };
                ModelError::invalid(field, problem.to_string())
            }
            e => ModelError::Core(e),
        }
    }
}

// How many times this thread ran the checks (unit tests only; each test
// runs on its own thread, so the count is exact): `ModelFile::to_segment`
// counts itself, and it is the one place the file's values are checked.
#[cfg(test)]
std::thread_local! {
    static CHECKS: std::cell::Cell<usize> = const { std::cell::Cell::new(0) };
}

#[cfg(test)]
pub(crate) fn count_check() {
    CHECKS.with(|c| c.set(c.get() + 1));
}

#[cfg(test)]
mod tests {
    use super::*;

    /// How many times `f` ran the checks.
    fn checks(f: impl FnOnce()) -> usize {
        let before = CHECKS.with(|c| c.get());
        f();
        CHECKS.with(|c| c.get()) - before
    }

    #[test]
    fn loading_converting_and_validating_each_check_once() {
        let text = crate::presets::preset_source("parallel-dragonskin10").unwrap();
        assert_eq!(checks(|| drop(ModelFile::from_toml_str(text).unwrap())), 1);
        assert_eq!(
            checks(|| drop(crate::load("parallel-dragonskin10").unwrap())),
            1
        );
        let m = ModelFile::from_toml_str(text).unwrap();
        let json = m.to_json_string().unwrap();
        assert_eq!(checks(|| drop(ModelFile::from_json_str(&json).unwrap())), 1);
        assert_eq!(checks(|| assert!(m.to_segment().is_ok())), 1);
        assert_eq!(checks(|| m.validate().unwrap()), 1);
        // and a refused file is refused by that one pass
        let mut bad = m.clone();
        bad.body.mass = 0.0;
        assert_eq!(checks(|| assert!(bad.to_segment().is_err())), 1);
    }
}

//! Checking a parsed model file value by value, with the field at fault
//! named as in the file (`paths[2].sensor.width`, 0-based index).
//!
//! Nothing is fixed silently: the first inadmissible value is an error.

use crate::error::ModelError;
use crate::file::{ActuatorFile, BodyFile, ModelFile, PathFile, SensorFile};
use softskin_core::materials::{Hyperelastic, MaterialError, SensorLaw};
use softskin_core::sensor::MAX_OGDEN_TERMS;
use softskin_core::MAX_PATHS;

/// Number of coefficients of the actuator law (eq. 10).
pub const ACTUATOR_COEFFICIENTS: usize = 5;

impl ModelFile {
    /// Checks every value of the file.
    ///
    /// Refused: an unknown `body.material`; a `body` with neither
    /// `youngs_modulus` nor `material`; non-finite numbers; lengths, radii, mass, modulus,
    /// stiffnesses, sensor width and thickness, and `max_pressure` that are
    /// not `> 0`; Poisson ratios outside (-1, 0.5]; a sensor `max_length`
    /// below its `initial_length`; gravity without exactly 3 components;
    /// 0 or more than 8 paths; empty or duplicate path names; a path with
    /// neither actuator nor sensor; actuator coefficients that are not
    /// exactly 5; Ogden lists of 0 or more than 4 terms, or of unequal
    /// lengths. Refused too, as physically meaningless: an actuator whose
    /// force does not depend on its pressure (`c1 = c3 = 0`, among them all
    /// coefficients 0: no force at all); Ogden exponents that are all 0; a
    /// sensor law that is not stable, whose small-strain modulus
    /// `E0 = sum(mu_i (alpha_i + 1))` (eq. 12) is not `> 0` (a stretched
    /// sensor would push; e.g. all `mu_i` negative). The error names the
    /// field, e.g. `paths[2].sensor.width: must be > 0, got 0`.
    pub fn validate(&self) -> Result<(), ModelError> {
        if self.name.trim().is_empty() {
            return Err(ModelError::invalid("name", "must not be empty"));
        }
        validate_body(&self.body)?;

        let g = &self.environment.gravity;
        if g.len() != 3 {
            return Err(ModelError::invalid(
                "environment.gravity",
                format!("must have 3 components, got {}", g.len()),
            ));
        }
        for (i, &v) in g.iter().enumerate() {
            finite(&format!("environment.gravity[{i}]"), v)?;
        }

        positive("limits.max_pressure", self.limits.max_pressure)?;

        if self.paths.is_empty() || self.paths.len() > MAX_PATHS {
            return Err(ModelError::invalid(
                "paths",
                format!(
                    "must have 1 to {MAX_PATHS} entries, got {}",
                    self.paths.len()
                ),
            ));
        }
        for (i, p) in self.paths.iter().enumerate() {
            validate_path(&format!("paths[{i}]"), p)?;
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
}

fn validate_body(b: &BodyFile) -> Result<(), ModelError> {
    positive("body.length", b.length)?;
    positive("body.radius", b.radius)?;
    positive("body.cap_length", b.cap_length)?;
    positive("body.mass", b.mass)?;
    // an unknown material, or neither material nor modulus, is an error
    let e = b.resolved_youngs_modulus()?;
    positive("body.youngs_modulus", e)?;
    poisson("body.poisson_ratio", b.poisson_ratio)?;
    optional_positive("body.bending_stiffness", b.bending_stiffness)?;
    optional_positive("body.axial_stiffness", b.axial_stiffness)?;
    optional_positive("body.torsional_stiffness", b.torsional_stiffness)?;
    if let Some([c1, c2, c3]) = b.yeoh {
        positive("body.yeoh[0] (C1)", c1)?;
        finite("body.yeoh[1] (C2)", c2)?;
        finite("body.yeoh[2] (C3)", c3)?;
    }
    Ok(())
}

fn validate_path(at: &str, p: &PathFile) -> Result<(), ModelError> {
    if p.name.trim().is_empty() {
        return Err(ModelError::invalid(
            format!("{at}.name"),
            "must not be empty",
        ));
    }
    finite(&format!("{at}.beta0"), p.beta0)?;
    finite(&format!("{at}.beta1"), p.beta1)?;
    optional_positive(&format!("{at}.radius"), p.radius)?;
    optional_positive(&format!("{at}.interface_stiffness"), p.interface_stiffness)?;
    if p.actuator.is_none() && p.sensor.is_none() {
        return Err(ModelError::invalid(
            at,
            "must carry an actuator, a sensor or both",
        ));
    }
    if let Some(a) = &p.actuator {
        validate_actuator(&format!("{at}.actuator"), a)?;
    }
    if let Some(s) = &p.sensor {
        validate_sensor(&format!("{at}.sensor"), s)?;
    }
    Ok(())
}

fn validate_actuator(at: &str, a: &ActuatorFile) -> Result<(), ModelError> {
    let field = format!("{at}.coefficients");
    if a.coefficients.len() != ACTUATOR_COEFFICIENTS {
        return Err(ModelError::invalid(
            field,
            format!(
                "must have exactly {ACTUATOR_COEFFICIENTS} entries (c0..c4), got {}",
                a.coefficients.len()
            ),
        ));
    }
    for (i, &c) in a.coefficients.iter().enumerate() {
        finite(&format!("{field}[{i}]"), c)?;
    }
    // F = c0 + c1 P + c2 l + c3 P l + c4 l^2: the pressure acts through c1, c3
    if a.coefficients.iter().all(|&c| c == 0.0) {
        return Err(ModelError::invalid(
            field,
            "must not all be 0: the actuator would produce no force (eq. 10)",
        ));
    }
    if a.coefficients[1] == 0.0 && a.coefficients[3] == 0.0 {
        return Err(ModelError::invalid(
            field,
            "c1 and c3, the pressure terms of eq. 10, must not both be 0: the actuator's \
             force would not depend on its pressure",
        ));
    }
    Ok(())
}

/// The sensor law of eq. 12 with the file's Ogden constants (their lists
/// already checked: 1 to 4 terms, as many exponents as moduli).
fn sensor_law(s: &SensorFile) -> SensorLaw {
    let mut law = SensorLaw {
        mu: [0.0; MAX_OGDEN_TERMS],
        gamma: [0.0; MAX_OGDEN_TERMS],
        terms: s.ogden_mu.len().min(MAX_OGDEN_TERMS),
    };
    for (o, v) in law.mu.iter_mut().zip(&s.ogden_mu) {
        *o = *v;
    }
    for (o, v) in law.gamma.iter_mut().zip(&s.ogden_alpha) {
        *o = *v;
    }
    law
}

fn validate_sensor(at: &str, s: &SensorFile) -> Result<(), ModelError> {
    positive(&format!("{at}.width"), s.width)?;
    positive(&format!("{at}.thickness"), s.thickness)?;
    positive(&format!("{at}.initial_length"), s.initial_length)?;
    if let Some(m) = s.max_length {
        let field = format!("{at}.max_length");
        positive(&field, m)?;
        if m < s.initial_length {
            return Err(ModelError::invalid(
                field,
                format!("must be >= initial_length ({}), got {m}", s.initial_length),
            ));
        }
    }
    let n = s.ogden_mu.len();
    if n == 0 || n > MAX_OGDEN_TERMS {
        return Err(ModelError::invalid(
            format!("{at}.ogden_mu"),
            format!("must have 1 to {MAX_OGDEN_TERMS} terms, got {n}"),
        ));
    }
    if s.ogden_alpha.len() != n {
        return Err(ModelError::invalid(
            format!("{at}.ogden_alpha"),
            format!(
                "must have as many terms as ogden_mu ({n}), got {}",
                s.ogden_alpha.len()
            ),
        ));
    }
    for (i, &v) in s.ogden_mu.iter().enumerate() {
        finite(&format!("{at}.ogden_mu[{i}]"), v)?;
    }
    for (i, &v) in s.ogden_alpha.iter().enumerate() {
        finite(&format!("{at}.ogden_alpha[{i}]"), v)?;
    }
    if s.ogden_alpha.iter().all(|&g| g == 0.0) {
        return Err(ModelError::invalid(
            format!("{at}.ogden_alpha"),
            "must not all be 0: an Ogden term of exponent 0 stores no strain energy \
             (Ogden's initial shear modulus sum(mu_i alpha_i)/2 would be 0), so these \
             are not the constants of a fitted law",
        ));
    }
    // The stability rule is the core's (`SensorLaw::validate`): E0 > 0.
    let law = sensor_law(s);
    if let Err(e) = law.validate() {
        let message = match e {
            MaterialError::NotPositive { value, .. } => format!(
                "the sensor law is not stable: its small-strain modulus \
                 E0 = sum(mu_i (alpha_i + 1)) (eq. 12) must be > 0 (a stretched sensor \
                 must pull), got {value} Pa"
            ),
            e => e.to_string(),
        };
        return Err(ModelError::invalid(format!("{at}.ogden_mu"), message));
    }
    poisson(&format!("{at}.poisson_ratio"), s.poisson_ratio)?;
    finite(&format!("{at}.plastic_d0"), s.plastic_d0)?;
    finite(&format!("{at}.plastic_d1"), s.plastic_d1)?;
    Ok(())
}

/// `Ok` when `v` is finite.
fn finite(field: &str, v: f64) -> Result<(), ModelError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(ModelError::invalid(
            field,
            format!("must be finite, got {v}"),
        ))
    }
}

/// `Ok` when `v` is finite and `> 0`.
fn positive(field: &str, v: f64) -> Result<(), ModelError> {
    finite(field, v)?;
    if v > 0.0 {
        Ok(())
    } else {
        Err(ModelError::invalid(field, format!("must be > 0, got {v}")))
    }
}

fn optional_positive(field: &str, v: Option<f64>) -> Result<(), ModelError> {
    match v {
        Some(v) => positive(field, v),
        None => Ok(()),
    }
}

/// `Ok` when `v` lies in (-1, 0.5].
fn poisson(field: &str, v: f64) -> Result<(), ModelError> {
    finite(field, v)?;
    if v > -1.0 && v <= 0.5 {
        Ok(())
    } else {
        Err(ModelError::invalid(
            field,
            format!("must lie in (-1, 0.5], got {v}"),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn helpers_name_the_field_and_the_value() {
        let e = positive("a.b", 0.0).unwrap_err();
        assert_eq!(e.to_string(), "a.b: must be > 0, got 0");
        let e = positive("a.b", f64::NAN).unwrap_err();
        assert_eq!(e.to_string(), "a.b: must be finite, got NaN");
        assert!(optional_positive("x", None).is_ok());
        assert!(optional_positive("x", Some(-1.0)).is_err());
    }

    #[test]
    fn poisson_range_is_open_below_and_closed_above() {
        assert!(poisson("nu", 0.5).is_ok());
        assert!(poisson("nu", -0.999).is_ok());
        assert!(poisson("nu", -1.0).is_err());
        assert!(poisson("nu", 0.5 + 1e-12).is_err());
        assert!(poisson("nu", f64::INFINITY).is_err());
    }
}

//! Model file <-> core [`Segment`].

use crate::error::ModelError;
use crate::file::{
    ActuatorFile, BodyFile, EnvironmentFile, LimitsFile, ModelFile, PathFile, SensorFile,
};
use crate::validate::ACTUATOR_COEFFICIENTS;
use softskin_core::actuator::Actuator;
use softskin_core::body::Body;
use softskin_core::materials::Material;
use softskin_core::path::Path;
use softskin_core::sensor::{Sensor, MAX_OGDEN_TERMS};
use softskin_core::Segment;

impl ModelFile {
    /// The core segment this file describes; this is the file's validation
    /// ([`ModelFile::validate`] calls it), and every check runs once.
    ///
    /// The checks only the file has run first (names, list lengths,
    /// `body.material`, the estimator section: [`crate::validate`]), while
    /// the core values are built; then [`Segment::new`] checks every
    /// physical value once, and its error, which names the field as the
    /// file does, becomes [`ModelError::Invalid`]
    /// (`paths[2].sensor.width: must be > 0, got 0`).
    ///
    /// The body's Young's modulus is `youngs_modulus`, or the `material`
    /// preset's `E0` when the modulus is absent (the explicit value wins);
    /// the host law (strain stiffening) is `yeoh`, else the `material`'s. A
    /// path without `radius` gets `body.radius`; Ogden lists shorter than
    /// four terms are padded with zeros and `terms` set to their length.
    pub fn to_segment(&self) -> Result<Segment, ModelError> {
        #[cfg(test)]
        crate::validate::count_check();
        self.check_file()?;
        let body = self.body.to_core()?;
        let mut paths = Vec::with_capacity(self.paths.len());
        for (i, p) in self.paths.iter().enumerate() {
            paths.push(p.to_core(&format!("paths[{i}]"), body.radius)?);
        }
        let gravity = self.gravity()?;
        Segment::new(
            body,
            &paths,
            self.features,
            gravity,
            self.limits.max_pressure,
        )
        .map_err(|e| ModelError::from_core(e, &self.body))
    }

    /// The model file of a segment, e.g. for calibration to write back.
    ///
    /// Paths are named `"1"`, `"2"`, ... (a segment keeps no names; rename
    /// them afterwards if needed). A path's `radius` is written only when it
    /// differs from the body's, and the stiffness overrides only when the
    /// body has them. `body.material` is left out (a segment holds only the
    /// Young's modulus, which is written explicitly).
    pub fn from_segment(
        segment: &Segment,
        name: impl Into<String>,
        description: impl Into<String>,
    ) -> ModelFile {
        let body = BodyFile::from_core(segment.body());
        let paths = segment
            .paths()
            .enumerate()
            .map(|(k, p)| PathFile::from_core(&(k + 1).to_string(), p, body.radius))
            .collect();
        ModelFile {
            name: name.into(),
            description: description.into(),
            body,
            environment: EnvironmentFile {
                gravity: segment.gravity().to_vec(),
            },
            features: segment.features(),
            limits: LimitsFile {
                max_pressure: segment.max_pressure(),
            },
            paths,
            // (a segment carries no estimator settings)
            estimator: None,
        }
    }
}

impl TryFrom<&ModelFile> for Segment {
    type Error = ModelError;
    fn try_from(file: &ModelFile) -> Result<Segment, ModelError> {
        file.to_segment()
    }
}

impl BodyFile {
    fn to_core(&self) -> Result<Body, ModelError> {
        Ok(Body {
            length: self.length,
            radius: self.radius,
            cap_length: self.cap_length,
            mass: self.mass,
            youngs_modulus: self.resolved_youngs_modulus()?,
            poisson_ratio: self.poisson_ratio,
            bending_stiffness: self.bending_stiffness,
            axial_stiffness: self.axial_stiffness,
            torsional_stiffness: self.torsional_stiffness,
            host_law: self.host_law()?,
        })
    }

    fn from_core(b: &Body) -> BodyFile {
        BodyFile {
            length: b.length,
            radius: b.radius,
            cap_length: b.cap_length,
            mass: b.mass,
            material: None,
            yeoh: match b.host_law {
                Some(Material::Yeoh(y)) => Some([y.c1, y.c2, y.c3]),
                _ => None,
            },
            youngs_modulus: Some(b.youngs_modulus),
            poisson_ratio: b.poisson_ratio,
            bending_stiffness: b.bending_stiffness,
            axial_stiffness: b.axial_stiffness,
            torsional_stiffness: b.torsional_stiffness,
        }
    }
}

impl PathFile {
    fn to_core(&self, at: &str, body_radius: f64) -> Result<Path, ModelError> {
        let actuator = match &self.actuator {
            Some(a) => Some(a.to_core(at)?),
            None => None,
        };
        let sensor = match &self.sensor {
            Some(s) => Some(s.to_core(at)?),
            None => None,
        };
        Ok(Path {
            beta0: self.beta0,
            beta1: self.beta1,
            radius: self.radius.unwrap_or(body_radius),
            interface_stiffness: self.interface_stiffness,
            actuator,
            sensor,
        })
    }

    fn from_core(name: &str, p: &Path, body_radius: f64) -> PathFile {
        PathFile {
            name: name.to_string(),
            beta0: p.beta0,
            beta1: p.beta1,
            radius: (p.radius != body_radius).then_some(p.radius),
            interface_stiffness: p.interface_stiffness,
            actuator: p.actuator.map(|a| ActuatorFile {
                coefficients: a.coefficients.to_vec(),
            }),
            sensor: p.sensor.map(|s| SensorFile::from_core(&s)),
        }
    }
}

impl ActuatorFile {
    fn to_core(&self, at: &str) -> Result<Actuator, ModelError> {
        let coefficients: [f64; ACTUATOR_COEFFICIENTS] =
            self.coefficients.as_slice().try_into().map_err(|_| {
                ModelError::invalid(
                    format!("{at}.actuator.coefficients"),
                    format!(
                        "must have exactly {ACTUATOR_COEFFICIENTS} entries (c0..c4), got {}",
                        self.coefficients.len()
                    ),
                )
            })?;
        Ok(Actuator { coefficients })
    }
}

impl SensorFile {
    fn to_core(&self, at: &str) -> Result<Sensor, ModelError> {
        let terms = self.ogden_mu.len();
        if terms == 0 || terms > MAX_OGDEN_TERMS {
            return Err(ModelError::invalid(
                format!("{at}.sensor.ogden_mu"),
                format!("must have 1 to {MAX_OGDEN_TERMS} terms, got {terms}"),
            ));
        }
        if self.ogden_alpha.len() != terms {
            return Err(ModelError::invalid(
                format!("{at}.sensor.ogden_alpha"),
                format!(
                    "must have as many terms as ogden_mu ({terms}), got {}",
                    self.ogden_alpha.len()
                ),
            ));
        }
        let mut ogden_mu = [0.0; MAX_OGDEN_TERMS];
        let mut ogden_alpha = [0.0; MAX_OGDEN_TERMS];
        ogden_mu[..terms].copy_from_slice(&self.ogden_mu);
        ogden_alpha[..terms].copy_from_slice(&self.ogden_alpha);
        Ok(Sensor {
            width: self.width,
            thickness: self.thickness,
            initial_length: self.initial_length,
            max_length: self.max_length,
            ogden_mu,
            ogden_alpha,
            terms,
            poisson_ratio: self.poisson_ratio,
            plastic_d0: self.plastic_d0,
            plastic_d1: self.plastic_d1,
        })
    }

    fn from_core(s: &Sensor) -> SensorFile {
        let n = s.terms.min(MAX_OGDEN_TERMS);
        SensorFile {
            width: s.width,
            thickness: s.thickness,
            initial_length: s.initial_length,
            max_length: s.max_length,
            ogden_mu: s.ogden_mu[..n].to_vec(),
            ogden_alpha: s.ogden_alpha[..n].to_vec(),
            poisson_ratio: s.poisson_ratio,
            plastic_d0: s.plastic_d0,
            plastic_d1: s.plastic_d1,
        }
    }
}

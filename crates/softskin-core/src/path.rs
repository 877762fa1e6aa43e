//! Skin paths: the space curves that actuators and sensors follow on the
//! cylinder (seed 000 eqs. 8-9 and 13; spec section 3).

use crate::actuator::Actuator;
use crate::body::{finite, positive};
use crate::error::{InputError, InputProblem};
use crate::sensor::Sensor;

/// One path of the skin and what it carries.
///
/// Undeformed, the path is the helix `R(s) = (r cos psi, r sin psi, s)`
/// with azimuth `psi(s) = beta0 s + beta1` (eq. 8), `s` in `[0, l_cyl]`.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Path {
    /// Azimuth rate `beta0` (rad/m); 0 for a parallel skin.
    pub beta0: f64,
    /// Azimuth at the base `beta1` (rad).
    pub beta1: f64,
    /// Path radius `r` (m), by default the cylinder radius.
    pub radius: f64,
    /// Interface spring stiffness `k_int` (N/m), eq. 7; `None`: rigid.
    pub interface_stiffness: Option<f64>,
    /// The actuator on this path, if any.
    pub actuator: Option<Actuator>,
    /// The sensor on this path, if any (under the actuator when both).
    pub sensor: Option<Sensor>,
}

impl Path {
    /// Azimuth `psi(s) = beta0 s + beta1` (rad).
    pub fn azimuth(&self, s: f64) -> f64 {
        self.beta0 * s + self.beta1
    }

    /// In-plane offset `rho(s) = (r cos psi, r sin psi)` (m) and its
    /// derivative `d rho / ds` (-).
    pub fn offset(&self, s: f64) -> ([f64; 2], [f64; 2]) {
        let psi = self.azimuth(s);
        let (sn, cs) = (crate::math::sin(psi), crate::math::cos(psi));
        let r = self.radius;
        (
            [r * cs, r * sn],
            [-r * self.beta0 * sn, r * self.beta0 * cs],
        )
    }

    /// Unit tangent `t = R'(l) / |R'(l)|` of the undeformed path at the top
    /// (eq. 9).
    pub fn top_tangent(&self, l_cyl: f64) -> [f64; 3] {
        let (_, d) = self.offset(l_cyl);
        let n = crate::math::sqrt(d[0] * d[0] + d[1] * d[1] + 1.0);
        [d[0] / n, d[1] / n, 1.0 / n]
    }

    /// Moment arm of the path's pull on the top plane,
    /// `a = (r cos psi(l), r sin psi(l), 0)` (m), spec section 5.
    pub fn moment_arm(&self, l_cyl: f64) -> [f64; 3] {
        let (r, _) = self.offset(l_cyl);
        [r[0], r[1], 0.0]
    }

    /// Undeformed path length `l_cyl sqrt(1 + (r beta0)^2)` (m).
    pub fn rest_length(&self, l_cyl: f64) -> f64 {
        l_cyl * crate::math::sqrt(1.0 + (self.radius * self.beta0) * (self.radius * self.beta0))
    }

    /// Checks the path's own values (not the segment context): the
    /// azimuths finite, radius and interface stiffness positive, the
    /// actuator's and sensor's own checks; it must carry an actuator, a
    /// sensor or both. The error names the field within
    /// the path (`radius`, `sensor.width`); [`Segment`](crate::Segment)
    /// adds the path's index ([`InputError::at_path`]).
    pub fn validate(&self) -> Result<(), InputError> {
        if self.actuator.is_none() && self.sensor.is_none() {
            return Err(InputError::invalid(
                "",
                InputProblem::Rule("must carry an actuator, a sensor or both"),
            ));
        }
        finite("beta0", self.beta0)?;
        finite("beta1", self.beta1)?;
        positive("radius", self.radius)?;
        if let Some(k) = self.interface_stiffness {
            positive("interface_stiffness", k)?;
        }
        if let Some(a) = &self.actuator {
            a.validate()?;
        }
        if let Some(s) = &self.sensor {
            s.validate()?;
        }
        Ok(())
    }
}

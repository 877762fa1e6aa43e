//! Kinematics of the unwrapped Wren mechanism (seed 002 section II.B,
//! eqs. 1-4, Fig. 3).
//!
//! Unwrapping the chamber (`R0 -> infinity`) turns the `n` legs into parallel
//! compliant beams between base and output, inclined at `theta0`. Rotating
//! the picture by `theta0` gives a parallel-spring stage whose output moves on
//! a parabola: transverse displacement `f`, displacement along the beams
//!
//! ```text
//! lambda = -3 f^2 / (5 L_B)                                  (seed 002 eq. 1)
//! f0     = f sin(theta0) + lambda cos(theta0) = R phi_z      (seed 002 eq. 2)
//! u_z    = lambda sin(theta0) - f cos(theta0)                (seed 002 eq. 3)
//! ```
//!
//! Eqs. 2-3 fix the frame: the beams run along `(cos theta0, sin theta0)` in
//! the (circumferential, axial) plane, so **`theta0` is measured from the
//! circumferential direction** (90 degrees = axial legs, the pure-rotation
//! limit of Fig. 3; the same angle is the fibre angle of eq. 8, whose `a11`
//! with `c = cos theta` multiplies the hoop stress).
//!
//! Eq. 4 is the closed-form solution of eqs. 1-3 for `u_z(phi_z)`; the branch
//! through `u_z(0) = 0` is the `+` sign. This module evaluates it through the
//! root of `3 cos(theta0) f^2 - 5 L_B sin(theta0) f + 5 L_B R phi_z = 0` in its
//! cancellation-free form
//! `f = 10 L_B R phi_z / (5 L_B sin theta0 + sqrt(25 L_B^2 sin^2 theta0 - 60 L_B R phi_z cos theta0))`,
//! then eqs. 1 and 3, which stays accurate at `theta0 = 90` degrees where
//! eq. 4 as printed divides by `cos^2 theta0 = 0`.
//!
//! The beam length: Fig. 3's caption gives `L = 40 mm`, the chamber length of
//! Table I. A leg at `theta0` spanning an axial height `L` is
//! `L_B = L / sin(theta0)` long; [`fig3_family`] uses that reading and
//! [`axial_displacement`] takes `L_B` itself, so either reading can be used.
//!
//! Units: m and rad.

use crate::shell::check_cap;
use crate::WrenError;
use std::f64::consts::PI;

/// One point of the output path: rotation `phi_z` (rad) and axial
/// displacement `u_z` (m) of the output element.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OutputMotion {
    /// Rotation of the output about the axis (rad).
    pub phi_z: f64,
    /// Axial displacement of the output (m), positive away from the base.
    pub u_z: f64,
    /// Transverse displacement `f` of the equivalent parallel stage (m).
    pub f: f64,
    /// Displacement `lambda` along the beams of the parallel stage (m), eq. 1.
    pub lambda: f64,
}

/// Output axial displacement for the output rotation `phi_z` (rad) of an
/// unwrapped Wren mechanism with leg angle `theta0` (rad, in `(0, pi)`,
/// from the circumferential direction), radius `radius` (m) and beam length
/// `beam_length` (m) (seed 002 eqs. 1-4, the branch with `u_z(0) = 0`).
///
/// Errors: non-finite or non-positive lengths, `theta0` outside `(0, pi)`,
/// and rotations past the end of the branch
/// (`12 R phi_z cos theta0 > 5 L_B sin^2 theta0`, where eq. 4's root turns
/// imaginary: the stage cannot turn further that way).
pub fn axial_displacement(
    phi_z: f64,
    theta0: f64,
    radius: f64,
    beam_length: f64,
) -> Result<OutputMotion, WrenError> {
    check_positive("radius", radius)?;
    check_positive("beam_length", beam_length)?;
    check_angle(theta0)?;
    if !phi_z.is_finite() {
        return Err(WrenError::Invalid {
            field: "phi_z",
            value: phi_z,
            reason: "must be finite",
        });
    }
    let (s, c) = theta0.sin_cos();
    let lb = beam_length;
    let disc = 25.0 * lb * lb * s * s - 60.0 * lb * radius * phi_z * c;
    if disc < 0.0 {
        return Err(WrenError::BeyondBranch {
            phi_z,
            limit: 5.0 * lb * s * s / (12.0 * radius * c),
        });
    }
    // Root of 3 c f^2 - 5 L_B s f + 5 L_B R phi = 0 through f(0) = 0.
    let f = 10.0 * lb * radius * phi_z / (5.0 * lb * s + disc.sqrt());
    let lambda = -3.0 * f * f / (5.0 * lb); // eq. 1
    let u_z = lambda * s - f * c; // eq. 3
    Ok(OutputMotion {
        phi_z,
        u_z,
        f,
        lambda,
    })
}

/// The rotation limit of the branch (rad): the largest `phi_z` (if
/// `cos theta0 > 0`) or smallest (if `< 0`) for which eq. 4 is real;
/// infinite for `theta0 = 90` degrees.
pub fn branch_limit(theta0: f64, radius: f64, beam_length: f64) -> f64 {
    let (s, c) = theta0.sin_cos();
    if c == 0.0 {
        f64::INFINITY
    } else {
        5.0 * beam_length * s * s / (12.0 * radius * c)
    }
}

/// One curve of Fig. 3.
#[derive(Clone, Debug, PartialEq)]
pub struct Fig3Curve {
    /// Leg angle (rad).
    pub theta0: f64,
    /// Beam length used, `L / sin(theta0)` (m).
    pub beam_length: f64,
    /// The points, `phi_z` from 0 to the requested end.
    pub points: Vec<OutputMotion>,
}

/// Largest [`Fig3Settings::points`] per curve (a count): 100 times the
/// default 41.
pub const MAX_FIG3_POINTS: usize = 4_100;

/// Largest number of points of a whole family, curves times points (a
/// count): 100 times the default `9 x 41`, about 12 MB of
/// [`OutputMotion`].
pub const MAX_FIG3_TOTAL: usize = 36_900;

/// Settings of [`fig3_family`]: the figure's defaults are
/// `L = 40 mm`, `R = 12 mm`, `theta0 = 5, 15, ..., 85` degrees,
/// `phi_z` from 0 to -40 degrees.
#[derive(Clone, Debug, PartialEq)]
pub struct Fig3Settings {
    /// Axial length spanned by the legs (m).
    pub length: f64,
    /// Radius at which the rotation is converted to `f0 = R phi_z` (m).
    pub radius: f64,
    /// Leg angles (rad).
    pub theta0: Vec<f64>,
    /// Last rotation of each curve (rad; Fig. 3: -40 degrees).
    pub phi_end: f64,
    /// Points per curve (2 to [`MAX_FIG3_POINTS`]; curves times points at
    /// most [`MAX_FIG3_TOTAL`]).
    pub points: usize,
}

impl Default for Fig3Settings {
    fn default() -> Self {
        Self {
            length: 0.040,
            radius: 0.012,
            theta0: (0..9)
                .map(|k| (5.0 + 10.0 * k as f64) * PI / 180.0)
                .collect(),
            phi_end: -40.0 * PI / 180.0,
            points: 41,
        }
    }
}

/// The family of output paths of Fig. 3 as data (seed 002 eq. 4 with
/// `L_B = L / sin(theta0)`). A curve stops early if the branch ends before
/// `phi_end` (only possible for `phi_end` of the sign of `cos theta0`).
///
/// Errors: a bad length or leg angle, fewer than 2 points, more than
/// [`MAX_FIG3_POINTS`] points or [`MAX_FIG3_TOTAL`] in all
/// ([`WrenError::TooLarge`]).
pub fn fig3_family(settings: &Fig3Settings) -> Result<Vec<Fig3Curve>, WrenError> {
    check_positive("length", settings.length)?;
    if settings.points < 2 {
        return Err(WrenError::Invalid {
            field: "points",
            value: settings.points as f64,
            reason: "must be at least 2",
        });
    }
    check_cap("points", settings.points, MAX_FIG3_POINTS)?;
    check_cap(
        "points (all curves)",
        settings.points.saturating_mul(settings.theta0.len()),
        MAX_FIG3_TOTAL,
    )?;
    let mut out = Vec::with_capacity(settings.theta0.len());
    for &theta0 in &settings.theta0 {
        check_angle(theta0)?;
        let lb = settings.length / theta0.sin();
        let mut points = Vec::with_capacity(settings.points);
        for k in 0..settings.points {
            let phi = settings.phi_end * k as f64 / (settings.points - 1) as f64;
            match axial_displacement(phi, theta0, settings.radius, lb) {
                Ok(p) => points.push(p),
                Err(WrenError::BeyondBranch { .. }) => break,
                Err(e) => return Err(e),
            }
        }
        out.push(Fig3Curve {
            theta0,
            beam_length: lb,
            points,
        });
    }
    Ok(out)
}

pub(crate) fn check_positive(field: &'static str, value: f64) -> Result<(), WrenError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(WrenError::Invalid {
            field,
            value,
            reason: "must be finite and positive",
        })
    }
}

fn check_angle(theta0: f64) -> Result<(), WrenError> {
    if theta0.is_finite() && theta0 > 0.0 && theta0 < PI {
        Ok(())
    } else {
        Err(WrenError::Invalid {
            field: "theta0",
            value: theta0,
            reason: "leg angle must lie in (0, pi) rad",
        })
    }
}

//! # softskin-spa
//!
//! Seed 001 (`shared/seeds/001_*.txt`): a PneuNet bending actuator of a
//! Yeoh silicone. This crate is the reduced-order model of issue 8: a
//! moment balance, in the manner of Polygerinos et al. 2015 (IEEE T-RO 31(3),
//! "Modeling of soft fiber-reinforced bending actuators", section IV), of
//! the cavity pressure acting on a chamber's end walls about the
//! strain-limiting layer against the moment of the stretched walls from the
//! nonlinear uniaxial law of [`softskin_core::materials`]. It runs in
//! microseconds per design, so a design sweep is cheap; the finite-element
//! study it is calibrated against is `softskin.spa` (Python, FElupe), see
//! `docs/spa.md`.
//!
//! - [`geometry`]: the actuator's dimensions (m), the same fields as the
//!   Python `PneuNetGeometry`, and its chamber section;
//! - [`bending`]: the moment balance, its calibration factors, the
//!   safeguarded Newton/bisection solve per pressure, the linear-elastic
//!   closed form it reduces to at small pressure, pressure sweeps.
//!
//! Everything is SI: m, Pa, rad, N m.
//!
//! ```
//! use softskin_core::materials::Material;
//! use softskin_spa::{bending::{bend, BendingCalibration, BendingSettings}, geometry::PneuNet};
//! let ds10 = Material::preset("dragonskin10")?;
//! let b = bend(&PneuNet::default(), &ds10, 20e3, &BendingCalibration::FEM, &BendingSettings::default())?;
//! println!("20 kPa: {:.1} deg, tip moves {:.1} mm", b.angle.to_degrees(), b.tip_displacement * 1e3);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod bending;
pub mod geometry;

pub use bending::{bend, linear_angle, sweep, Bending, BendingCalibration, BendingSettings};
pub use geometry::PneuNet;

use softskin_core::materials::MaterialError;

/// Errors of this crate: bad inputs (named by field) and failed solves.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SpaError {
    /// An input is out of its domain.
    #[error("invalid {field} = {value}: {reason}")]
    Invalid {
        /// The offending field (`"geometry.wall"`, `"pressure"`, ...).
        field: &'static str,
        /// Its value (counts converted to f64).
        value: f64,
        /// What is required of it.
        reason: &'static str,
    },
    /// The material law rejected a parameter or a stretch.
    #[error("material: {0}")]
    Material(#[from] MaterialError),
    /// The material law is not stable (tangent <= 0) at a stretch the solve
    /// needed, so the wall moment is not monotone and the balance may have
    /// no unique root.
    #[error("material loses stability at stretch {stretch} (tangent {tangent} Pa)")]
    Unstable {
        /// The stretch (dimensionless).
        stretch: f64,
        /// The uniaxial tangent modulus there (Pa).
        tangent: f64,
    },
    /// The wall moment did not reach the pressure moment at any curvature
    /// up to the search limit.
    #[error("no bracket: the wall moment stays below the pressure moment {pressure_moment} N m up to curvature {curvature} 1/m")]
    NoBracket {
        /// The pressure moment (N m).
        pressure_moment: f64,
        /// The largest curvature tried (1/m).
        curvature: f64,
    },
    /// The root solve stopped at its iteration limit.
    #[error("not converged after {iterations} iterations (relative residual {residual})")]
    NotConverged {
        /// Iterations spent.
        iterations: usize,
        /// `|M_wall - M_p| / M_p` at the last iterate.
        residual: f64,
    },
}

/// `Ok` when `value` is finite and `> 0`.
pub(crate) fn positive(field: &'static str, value: f64) -> Result<(), SpaError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(SpaError::Invalid {
            field,
            value,
            reason: "must be finite and > 0",
        })
    }
}

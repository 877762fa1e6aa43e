//! The host cylinder (seed 000 section 3.1.1) and its stiffnesses (eq. 17).

use crate::error::{InputError, InputProblem};
use crate::materials::{Hyperelastic, Material, MaterialError, NeoHookean};

/// The soft host cylinder and its rigid end caps. SI units.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Body {
    /// Length of the deformable cylinder `l_cyl` (m).
    pub length: f64,
    /// Radius of the cylinder (m).
    pub radius: f64,
    /// Length of each rigid end cap `l_cap` (m), eq. 5.
    pub cap_length: f64,
    /// Mass of the whole segment (kg), eq. 15.
    pub mass: f64,
    /// Young's modulus of the host material (Pa).
    pub youngs_modulus: f64,
    /// Poisson ratio of the host material, in (-1, 0.5].
    pub poisson_ratio: f64,
    /// Optional override of the bending stiffness `K_b` (N m^2).
    pub bending_stiffness: Option<f64>,
    /// Optional override of the axial stiffness `K_a` (N).
    pub axial_stiffness: Option<f64>,
    /// Optional override of the torsional stiffness `K_t` (N m^2).
    pub torsional_stiffness: Option<f64>,
    /// The host's hyperelastic law, used with the `strain_stiffening`
    /// feature ([`host`](crate::host)); only its shape matters, its
    /// small-strain modulus is rescaled to `youngs_modulus`. `None`: the
    /// neo-Hookean solid (the nonlinearity of large stretches alone).
    pub host_law: Option<Material>,
}

/// The stiffnesses that map resultants to the state (eq. 17).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Stiffness {
    /// Bending stiffness `K_b = E I` (N m^2).
    pub bending: f64,
    /// Axial stiffness `K_a = E A` (N).
    pub axial: f64,
    /// Torsional stiffness `K_t = G J = E I / (1 + nu)` (N m^2).
    pub torsional: f64,
}

impl Body {
    /// Second moment of area of the solid circular section, `I = pi r^4 / 4` (m^4).
    pub fn second_moment(&self) -> f64 {
        core::f64::consts::PI * crate::math::pow(self.radius, 4.0) / 4.0
    }
    /// Cross-section area `A = pi r^2` (m^2).
    pub fn area(&self) -> f64 {
        core::f64::consts::PI * self.radius * self.radius
    }

    /// The stiffnesses, from the overrides where given, else from the section.
    ///
    /// `K_t = G J` with `G = E / (2 (1 + nu))` and `J = 2 I`, so
    /// `K_t = E I / (1 + nu)`. The paper prints `E I / (2 (1 + nu))`, half
    /// of `G J` (spec section 5; the authors' sample code uses `G J`).
    pub fn stiffness(&self) -> Stiffness {
        let e = self.youngs_modulus;
        let i = self.second_moment();
        Stiffness {
            bending: self.bending_stiffness.unwrap_or(e * i),
            axial: self.axial_stiffness.unwrap_or(e * self.area()),
            torsional: self
                .torsional_stiffness
                .unwrap_or(e * i / (1.0 + self.poisson_ratio)),
        }
    }

    /// The host law the `strain_stiffening` feature uses: `host_law`, or the
    /// neo-Hookean solid of this body's modulus.
    pub fn resolved_host_law(&self) -> Material {
        self.host_law.unwrap_or(Material::NeoHookean(NeoHookean {
            mu: self.youngs_modulus / 3.0,
        }))
    }

    /// Checks every field: lengths, mass, modulus and stiffnesses positive and
    /// finite, the Poisson ratio in (-1, 0.5], the host law's constants
    /// valid with a small-strain modulus `E0 > 0`. The error names the field
    /// (`body.length: must be > 0, got 0`).
    pub fn validate(&self) -> Result<(), InputError> {
        positive("body.length", self.length)?;
        positive("body.radius", self.radius)?;
        positive("body.cap_length", self.cap_length)?;
        positive("body.mass", self.mass)?;
        positive("body.youngs_modulus", self.youngs_modulus)?;
        poisson("body.poisson_ratio", self.poisson_ratio)?;
        if let Some(k) = self.bending_stiffness {
            positive("body.bending_stiffness", k)?;
        }
        if let Some(k) = self.axial_stiffness {
            positive("body.axial_stiffness", k)?;
        }
        if let Some(k) = self.torsional_stiffness {
            positive("body.torsional_stiffness", k)?;
        }
        if let Some(law) = &self.host_law {
            if matches!(law, Material::SensorLaw(_)) {
                return Err(InputError::BadHostLaw(
                    "the sensor law (uniaxial only) cannot be a host law",
                ));
            }
            law.validate().map_err(InputError::HostLaw)?;
            let e0 = law.e0();
            if !(e0 > 0.0 && e0.is_finite()) {
                return Err(InputError::HostLaw(MaterialError::NotPositive {
                    field: "e0 (the law's small-strain modulus)",
                    value: e0,
                }));
            }
        }
        Ok(())
    }
}

/// `Ok` when `v` is finite.
pub(crate) fn finite(what: &'static str, v: f64) -> Result<(), InputError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(InputError::invalid(
            what,
            InputProblem::NotFinite { value: v },
        ))
    }
}

/// `Ok` when `v` is finite and `> 0`.
pub(crate) fn positive(what: &'static str, v: f64) -> Result<(), InputError> {
    finite(what, v)?;
    if v > 0.0 {
        Ok(())
    } else {
        Err(InputError::invalid(
            what,
            InputProblem::NotPositive { value: v },
        ))
    }
}

/// `Ok` when the Poisson ratio `v` is finite and lies in (-1, 0.5].
pub(crate) fn poisson(what: &'static str, v: f64) -> Result<(), InputError> {
    finite(what, v)?;
    if v > -1.0 && v <= 0.5 {
        Ok(())
    } else {
        Err(InputError::invalid(
            what,
            InputProblem::OutOfRange {
                range: "(-1, 0.5]",
                value: v,
            },
        ))
    }
}

#[cfg(test)]
impl Body {
    /// The body of the crate's unit tests: 100 mm long, 15 mm radius,
    /// Dragon Skin 10 (E0 = 216 kPa), 110 g, 43 mm caps.
    pub(crate) fn for_tests() -> Self {
        Body {
            length: 0.1,
            radius: 0.015,
            cap_length: 0.043,
            mass: 0.11,
            youngs_modulus: 216e3,
            poisson_ratio: 0.5,
            bending_stiffness: None,
            axial_stiffness: None,
            torsional_stiffness: None,
            host_law: None,
        }
    }
}

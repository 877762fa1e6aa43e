//! The incompressible neo-Hookean law, `W = (mu/2)(I1 - 3)`.

use super::{first_invariant, invariant_stress, positive};
use super::{Hyperelastic, MaterialError, Mode};
use crate::real::Real;

/// Neo-Hookean solid: `W = (mu / 2)(I1 - 3)` with
/// `I1 = l1^2 + l2^2 + l3^2` (the Yeoh and Mooney-Rivlin forms with
/// `C10 = mu / 2`). Uniaxial nominal stress `P = mu (l - l^-2)`.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct NeoHookean {
    /// Shear modulus `mu` (Pa), `> 0`; `E0 = 3 mu`.
    pub mu: f64,
}

impl NeoHookean {
    /// A neo-Hookean solid of shear modulus `mu` (Pa), checked.
    pub fn new(mu: f64) -> Result<Self, MaterialError> {
        let m = NeoHookean { mu };
        m.validate()?;
        Ok(m)
    }

    /// The neo-Hookean solid of small-strain Young's modulus `e0` (Pa),
    /// `mu = e0 / 3`, checked.
    pub fn from_youngs_modulus(e0: f64) -> Result<Self, MaterialError> {
        positive("neo_hookean.e0", e0)?;
        Self::new(e0 / 3.0)
    }
}

impl Hyperelastic for NeoHookean {
    fn law(&self) -> &'static str {
        "neo-Hookean"
    }

    fn validate(&self) -> Result<(), MaterialError> {
        positive("neo_hookean.mu", self.mu)
    }

    fn mu0(&self) -> f64 {
        self.mu
    }

    fn energy_real<T: Real>(&self, s: [T; 3]) -> Result<T, MaterialError> {
        Ok((first_invariant(s) - 3.0) * (0.5 * self.mu))
    }

    fn nominal_stress_real<T: Real>(&self, mode: Mode, l: T) -> Result<T, MaterialError> {
        Ok(invariant_stress(
            mode,
            l,
            T::cst(0.5 * self.mu),
            T::cst(0.0),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closed_forms() {
        let m = NeoHookean::new(1000.0).unwrap();
        let l = 1.7;
        let u = m.uniaxial(l).unwrap();
        assert!((u - 1000.0 * (l - 1.0 / (l * l))).abs() < 1e-9);
        let p = m.planar(l).unwrap();
        assert!((p - 1000.0 * (l - 1.0 / (l * l * l))).abs() < 1e-9);
        let b = m.biaxial(l).unwrap();
        assert!((b - 1000.0 * (l - l.powi(-5))).abs() < 1e-9);
        assert_eq!(m.e0(), 3000.0);
    }

    #[test]
    fn rejects_bad_modulus() {
        assert!(matches!(
            NeoHookean::new(0.0),
            Err(MaterialError::NotPositive {
                field: "neo_hookean.mu",
                ..
            })
        ));
        assert!(matches!(
            NeoHookean::new(f64::NAN),
            Err(MaterialError::NotFinite {
                field: "neo_hookean.mu",
                ..
            })
        ));
    }
}

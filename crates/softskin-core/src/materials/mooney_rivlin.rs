//! The incompressible two-term Mooney-Rivlin law,
//! `W = C10 (I1 - 3) + C01 (I2 - 3)`.

use super::{finite, first_invariant, invariant_stress, second_invariant};
use super::{Hyperelastic, MaterialError, Mode};
use crate::real::Real;

/// Mooney-Rivlin solid: `W = C10 (I1 - 3) + C01 (I2 - 3)` with
/// `I1 = sum l_i^2`, `I2 = l1^2 l2^2 + l2^2 l3^2 + l3^2 l1^2`.
/// Small-strain shear modulus `mu0 = 2 (C10 + C01)`; `C01 = 0` is the
/// neo-Hookean solid with `mu = 2 C10`.
///
/// Stable (tangent `> 0`) at every stretch of every mode when both
/// constants are `>= 0`; fits with a negative constant (allowed when
/// `C10 + C01 > 0`) lose stability at large enough stretches.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct MooneyRivlin {
    /// `C10` (Pa).
    pub c10: f64,
    /// `C01` (Pa).
    pub c01: f64,
}

impl MooneyRivlin {
    /// A Mooney-Rivlin solid from `C10`, `C01` (Pa), checked.
    pub fn new(c10: f64, c01: f64) -> Result<Self, MaterialError> {
        let m = MooneyRivlin { c10, c01 };
        m.validate()?;
        Ok(m)
    }
}

impl Hyperelastic for MooneyRivlin {
    fn law(&self) -> &'static str {
        "Mooney-Rivlin"
    }

    fn validate(&self) -> Result<(), MaterialError> {
        finite("mooney_rivlin.c10", self.c10)?;
        finite("mooney_rivlin.c01", self.c01)?;
        let sum = self.c10 + self.c01;
        if sum > 0.0 {
            Ok(())
        } else {
            Err(MaterialError::NotPositive {
                field: "mooney_rivlin.c10 + mooney_rivlin.c01",
                value: sum,
            })
        }
    }

    fn mu0(&self) -> f64 {
        2.0 * (self.c10 + self.c01)
    }

    fn energy_real<T: Real>(&self, s: [T; 3]) -> Result<T, MaterialError> {
        Ok((first_invariant(s) - 3.0) * self.c10 + (second_invariant(s) - 3.0) * self.c01)
    }

    fn nominal_stress_real<T: Real>(&self, mode: Mode, l: T) -> Result<T, MaterialError> {
        Ok(invariant_stress(
            mode,
            l,
            T::cst(self.c10),
            T::cst(self.c01),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uniaxial_closed_form() {
        let m = MooneyRivlin::new(20e3, 5e3).unwrap();
        let l: f64 = 2.2;
        let expect = 2.0 * (l - l.powi(-2)) * (20e3 + 5e3 / l);
        assert!((m.uniaxial(l).unwrap() - expect).abs() < 1e-8 * expect);
        assert_eq!(m.mu0(), 50e3);
    }

    #[test]
    fn rejects_non_positive_shear_modulus() {
        assert!(matches!(
            MooneyRivlin::new(1e3, -1e3),
            Err(MaterialError::NotPositive {
                field: "mooney_rivlin.c10 + mooney_rivlin.c01",
                ..
            })
        ));
        assert!(matches!(
            MooneyRivlin::new(1e3, f64::INFINITY),
            Err(MaterialError::NotFinite {
                field: "mooney_rivlin.c01",
                ..
            })
        ));
    }
}

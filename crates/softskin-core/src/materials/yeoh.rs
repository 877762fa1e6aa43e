//! The incompressible Yeoh law,
//! `W = C1 (I1 - 3) + C2 (I1 - 3)^2 + C3 (I1 - 3)^3`.
//!
//! This is Yeoh's form: the energy depends on the first invariant only.
//! Seed 001 (eq. 4) prints `C1 (I1 - 3) + C2 (I2 - 3)^2 + C3 (I3 - 3)^3`,
//! which is wrong: with `I3 = 1` for an incompressible solid its last term
//! is a constant and `C3` would have no effect, contradicting the seed's
//! own text ("depends solely on the first invariant") and its fitted `C3`
//! (see `shared/spec/parameters.md`, known slips).

use super::{finite, first_invariant, i1_minus_3, invariant_stress, positive};
use super::{Hyperelastic, MaterialError, Mode};
use crate::real::Real;

/// Yeoh solid: `W = C1 x + C2 x^2 + C3 x^3`, `x = I1 - 3`,
/// `I1 = l1^2 + l2^2 + l3^2`. Small-strain shear modulus `mu0 = 2 C1`,
/// so `E0 = 6 C1`; `C2 = C3 = 0` is the neo-Hookean solid with `mu = 2 C1`.
///
/// Stable (tangent `> 0`) at every stretch of every mode when `C2, C3 >= 0`
/// (then `dW/dI1 > 0` and `d2W/dI1^2 >= 0`). Fits with a negative `C2` or
/// `C3` (allowed) lose stability at large enough stretches.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Yeoh {
    /// `C1` (Pa), `> 0`.
    pub c1: f64,
    /// `C2` (Pa).
    pub c2: f64,
    /// `C3` (Pa).
    pub c3: f64,
}

impl Yeoh {
    /// A Yeoh solid from `C1`, `C2`, `C3` (Pa), checked.
    pub fn new(c1: f64, c2: f64, c3: f64) -> Result<Self, MaterialError> {
        let m = Yeoh { c1, c2, c3 };
        m.validate()?;
        Ok(m)
    }

    /// `dW/dI1` (Pa) at `x = I1 - 3`.
    fn w1<T: Real>(&self, x: T) -> T {
        (x * (3.0 * self.c3) + 2.0 * self.c2) * x + self.c1
    }
}

impl Hyperelastic for Yeoh {
    fn law(&self) -> &'static str {
        "Yeoh"
    }

    fn validate(&self) -> Result<(), MaterialError> {
        positive("yeoh.c1", self.c1)?;
        finite("yeoh.c2", self.c2)?;
        finite("yeoh.c3", self.c3)
    }

    fn mu0(&self) -> f64 {
        2.0 * self.c1
    }

    fn energy_real<T: Real>(&self, s: [T; 3]) -> Result<T, MaterialError> {
        let x = first_invariant(s) - 3.0;
        Ok(((x * self.c3 + self.c2) * x + self.c1) * x)
    }

    fn nominal_stress_real<T: Real>(&self, mode: Mode, l: T) -> Result<T, MaterialError> {
        let w1 = self.w1(i1_minus_3(mode, l));
        Ok(invariant_stress(mode, l, w1, T::cst(0.0)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uniaxial_closed_form() {
        let m = Yeoh::new(36e3, 250.0, 23.0).unwrap();
        let l: f64 = 3.0;
        let x = l * l + 2.0 / l - 3.0;
        let expect = 2.0 * (l - l.powi(-2)) * (36e3 + 2.0 * 250.0 * x + 3.0 * 23.0 * x * x);
        assert!((m.uniaxial(l).unwrap() - expect).abs() < 1e-10 * expect);
        assert_eq!(m.e0(), 216e3);
    }

    #[test]
    fn rejects_bad_constants() {
        assert!(matches!(
            Yeoh::new(-1.0, 0.0, 0.0),
            Err(MaterialError::NotPositive {
                field: "yeoh.c1",
                ..
            })
        ));
        assert!(matches!(
            Yeoh::new(1.0, f64::NAN, 0.0),
            Err(MaterialError::NotFinite {
                field: "yeoh.c2",
                ..
            })
        ));
        assert!(matches!(
            Yeoh::new(1.0, 0.0, f64::NEG_INFINITY),
            Err(MaterialError::NotFinite {
                field: "yeoh.c3",
                ..
            })
        ));
    }
}

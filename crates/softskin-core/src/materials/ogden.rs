//! The incompressible Ogden law in principal stretches, in the classical
//! (Ogden 1972) or the Abaqus normalisation.
//!
//! Convention (the default, [`OgdenConvention::Classic`]):
//!
//! `W = sum_i (mu_i / alpha_i) (l1^alpha_i + l2^alpha_i + l3^alpha_i - 3)`,
//! small-strain shear modulus `mu0 = (1/2) sum_i mu_i alpha_i`.
//!
//! The Abaqus (and Ansys) form, [`OgdenConvention::Abaqus`], is
//! `W = sum_i (2 mu_i / alpha_i^2) (l1^alpha_i + l2^alpha_i + l3^alpha_i - 3)`
//! with `mu0 = sum_i mu_i`. The two describe the same laws; only the meaning
//! of `mu_i` differs (`mu_i,Abaqus = mu_i,classic alpha_i / 2`), so a
//! parameter set must be read in the convention it was fitted in. In both,
//! one term with `alpha = 2` is the neo-Hookean solid with `mu = mu_1`.
//!
//! Each term is stable at every stretch when `mu_i alpha_i > 0`; sets with
//! mixed signs (allowed when `mu0 > 0`) may lose stability somewhere.

use super::{finite, Hyperelastic, MaterialError, Mode};
use crate::real::Real;

/// Largest number of Ogden terms.
pub const MAX_OGDEN_TERMS: usize = 4;

const MU_FIELDS: [&str; MAX_OGDEN_TERMS] =
    ["ogden.mu[0]", "ogden.mu[1]", "ogden.mu[2]", "ogden.mu[3]"];
const ALPHA_FIELDS: [&str; MAX_OGDEN_TERMS] = [
    "ogden.alpha[0]",
    "ogden.alpha[1]",
    "ogden.alpha[2]",
    "ogden.alpha[3]",
];

/// How the Ogden moduli `mu_i` are normalised (see the module docs).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum OgdenConvention {
    /// `W = sum mu_i / alpha_i (sum_k l_k^alpha_i - 3)`, `mu0 = sum mu_i alpha_i / 2`.
    #[default]
    Classic,
    /// `W = sum 2 mu_i / alpha_i^2 (sum_k l_k^alpha_i - 3)`, `mu0 = sum mu_i`.
    Abaqus,
}

/// Ogden solid with 1 to [`MAX_OGDEN_TERMS`] terms.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Ogden {
    /// Moduli `mu_i` (Pa), in `convention`; the first `terms` entries are used.
    pub mu: [f64; MAX_OGDEN_TERMS],
    /// Exponents `alpha_i` (dimensionless, nonzero); the first `terms` are used.
    pub alpha: [f64; MAX_OGDEN_TERMS],
    /// Number of terms in use, 1 to [`MAX_OGDEN_TERMS`].
    pub terms: usize,
    /// The normalisation of `mu`.
    pub convention: OgdenConvention,
}

impl Ogden {
    /// An Ogden solid from moduli `mu` (Pa) and exponents `alpha` (equal
    /// lengths, 1 to [`MAX_OGDEN_TERMS`]), in `convention`, checked.
    pub fn new(
        mu: &[f64],
        alpha: &[f64],
        convention: OgdenConvention,
    ) -> Result<Self, MaterialError> {
        if mu.is_empty() || mu.len() > MAX_OGDEN_TERMS {
            return Err(MaterialError::OutOfRange {
                field: "ogden.terms",
                range: "1 to 4 terms",
                value: mu.len() as f64,
            });
        }
        if alpha.len() != mu.len() {
            return Err(MaterialError::OutOfRange {
                field: "ogden.alpha",
                range: "as many exponents as moduli",
                value: alpha.len() as f64,
            });
        }
        let mut m = Ogden {
            mu: [0.0; MAX_OGDEN_TERMS],
            alpha: [0.0; MAX_OGDEN_TERMS],
            terms: mu.len(),
            convention,
        };
        m.mu[..mu.len()].copy_from_slice(mu);
        m.alpha[..alpha.len()].copy_from_slice(alpha);
        m.validate()?;
        Ok(m)
    }

    /// Terms in use, clamped to the arrays.
    fn n(&self) -> usize {
        self.terms.min(MAX_OGDEN_TERMS)
    }

    /// The energy coefficient `c_i` (Pa) of term `i`,
    /// `W = sum c_i (sum_k l_k^alpha_i - 3)`: `mu_i / alpha_i` (classic) or
    /// `2 mu_i / alpha_i^2` (Abaqus); `None` past the terms in use.
    pub fn energy_coefficient(&self, i: usize) -> Option<f64> {
        (i < self.n()).then(|| self.coefficient(i))
    }

    /// `c_i` for `i < MAX_OGDEN_TERMS`.
    fn coefficient(&self, i: usize) -> f64 {
        let (m, a) = (self.mu[i], self.alpha[i]);
        match self.convention {
            OgdenConvention::Classic => m / a,
            OgdenConvention::Abaqus => 2.0 * m / (a * a),
        }
    }

    /// The same law in the other convention (moduli rescaled).
    pub fn to_convention(&self, convention: OgdenConvention) -> Ogden {
        let mut out = *self;
        out.convention = convention;
        for i in 0..self.n() {
            let a = self.alpha[i];
            out.mu[i] = match (self.convention, convention) {
                (OgdenConvention::Classic, OgdenConvention::Abaqus) => self.mu[i] * a / 2.0,
                (OgdenConvention::Abaqus, OgdenConvention::Classic) => self.mu[i] * 2.0 / a,
                _ => self.mu[i],
            };
        }
        out
    }
}

impl Hyperelastic for Ogden {
    fn law(&self) -> &'static str {
        "Ogden"
    }

    fn validate(&self) -> Result<(), MaterialError> {
        if self.terms == 0 || self.terms > MAX_OGDEN_TERMS {
            return Err(MaterialError::OutOfRange {
                field: "ogden.terms",
                range: "1 to 4 terms",
                value: self.terms as f64,
            });
        }
        for i in 0..self.terms {
            finite(MU_FIELDS[i], self.mu[i])?;
            finite(ALPHA_FIELDS[i], self.alpha[i])?;
            if self.alpha[i] == 0.0 {
                return Err(MaterialError::OutOfRange {
                    field: ALPHA_FIELDS[i],
                    range: "nonzero exponents",
                    value: 0.0,
                });
            }
        }
        let mu0 = self.mu0();
        if mu0 > 0.0 && mu0.is_finite() {
            Ok(())
        } else {
            Err(MaterialError::NotPositive {
                field: "ogden.mu (small-strain shear modulus)",
                value: mu0,
            })
        }
    }

    fn mu0(&self) -> f64 {
        (0..self.n())
            .map(|i| 0.5 * self.coefficient(i) * self.alpha[i] * self.alpha[i])
            .sum()
    }

    fn energy_real<T: Real>(&self, s: [T; 3]) -> Result<T, MaterialError> {
        let mut w = T::cst(0.0);
        for i in 0..self.n() {
            let a = self.alpha[i];
            w = w + (s[0].powf(a) + s[1].powf(a) + s[2].powf(a) - 3.0) * self.coefficient(i);
        }
        Ok(w)
    }

    fn nominal_stress_real<T: Real>(&self, mode: Mode, l: T) -> Result<T, MaterialError> {
        // P = sum k_i (l^(a-1) - l^(b_i)), k_i = c_i alpha_i, with
        // b = -a/2 - 1 (uniaxial), -2a - 1 (equibiaxial), -a - 1 (planar).
        let mut p = T::cst(0.0);
        for i in 0..self.n() {
            let a = self.alpha[i];
            let b = match mode {
                Mode::Uniaxial => -0.5 * a - 1.0,
                Mode::Equibiaxial => -2.0 * a - 1.0,
                Mode::Planar => -a - 1.0,
            };
            p = p + (l.powf(a - 1.0) - l.powf(b)) * (self.coefficient(i) * a);
        }
        Ok(p)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn conventions_agree_after_conversion() {
        let c = Ogden::new(&[1.2e3, -3e2], &[2.5, -1.5], OgdenConvention::Classic).unwrap();
        assert_eq!(c.energy_coefficient(2), None);
        assert!((c.energy_coefficient(0).unwrap() - 1.2e3 / 2.5).abs() < 1e-12);
        let a = c.to_convention(OgdenConvention::Abaqus);
        assert_eq!(a.convention, OgdenConvention::Abaqus);
        for &l in &[0.6, 1.0, 1.3, 2.9] {
            for mode in Mode::ALL {
                let (x, y) = (
                    c.nominal_stress(mode, l).unwrap(),
                    a.nominal_stress(mode, l).unwrap(),
                );
                assert!((x - y).abs() <= 1e-12 * (1.0 + x.abs()), "{mode:?} {l}");
            }
        }
        assert!((c.mu0() - a.mu0()).abs() < 1e-9);
        assert!((a.mu0() - (1.2e3 * 2.5 / 2.0 + 3e2 * 1.5 / 2.0)).abs() < 1e-9);
        let back = a.to_convention(OgdenConvention::Classic);
        assert!((back.mu[0] - 1.2e3).abs() < 1e-9 && (back.mu[1] + 3e2).abs() < 1e-9);
    }

    #[test]
    fn rejects_bad_terms() {
        assert!(matches!(
            Ogden::new(&[], &[], OgdenConvention::Classic),
            Err(MaterialError::OutOfRange {
                field: "ogden.terms",
                ..
            })
        ));
        assert!(matches!(
            Ogden::new(&[1.0, 2.0], &[1.0], OgdenConvention::Classic),
            Err(MaterialError::OutOfRange {
                field: "ogden.alpha",
                ..
            })
        ));
        assert!(matches!(
            Ogden::new(&[1.0, 2.0], &[1.0, 0.0], OgdenConvention::Classic),
            Err(MaterialError::OutOfRange {
                field: "ogden.alpha[1]",
                ..
            })
        ));
        assert!(matches!(
            Ogden::new(&[1.0, f64::NAN], &[1.0, 2.0], OgdenConvention::Abaqus),
            Err(MaterialError::NotFinite {
                field: "ogden.mu[1]",
                ..
            })
        ));
        assert!(matches!(
            Ogden::new(&[-1.0], &[2.0], OgdenConvention::Classic),
            Err(MaterialError::NotPositive { .. })
        ));
    }
}

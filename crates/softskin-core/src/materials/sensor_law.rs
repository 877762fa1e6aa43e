//! Seed 000's sensor law (eq. 12) as a material law of its own: the
//! Ogden-type uniaxial force law of the elastomer-graphite strain sensor,
//! per unit section, without the sensor's plasticity and slack.
//!
//! Eq. 12a-b give the sensor tension `F = w t l^(-2 nu) sum_i mu_i f(l, g_i)`
//! with `f = l^(g-1) - (2 l^(-(1+g)/2) + l^(1+g)) l^-2 / 3`, which simplifies
//! to `f = (2/3)(l^(g-1) - l^(-(g+5)/2))` (as in [`crate::sensor`]). With the
//! sensor incompressible (`nu = 1/2`, the paper's value) the nominal stress
//! `F / (w t)` is
//!
//! `P(l) = (2/3) sum_i mu_i (l^(g_i - 2) - l^(-(g_i + 7)/2))`,
//!
//! small-strain modulus `E0 = dP/dl (1) = sum_i mu_i (g_i + 1)`, `mu0 = E0 / 3`.
//!
//! This is a one-dimensional fit (uniaxial tension, stretch 1 to
//! [`FITTED_MAX_STRETCH`]), not an Ogden energy of the three principal
//! stretches: no finite sum of Ogden (or Valanis-Landel) terms has this
//! uniaxial response (each Ogden term pairs the exponents `a-1` and
//! `-a/2-1`, eq. 12 pairs `g-2` with `-(g+7)/2`). So the law is defined in
//! uniaxial deformation only: the energy is the work along the uniaxial path,
//! `W(l) = int_1^l P`, at any state `(l, l^-1/2, l^-1/2)` (any order of the
//! axes; note that equibiaxial states are uniaxial compressions), and the
//! equibiaxial and planar stresses are [`MaterialError::UnsupportedMode`].
//! Unlike [`crate::sensor::Sensor::tension`], which is zero for `l <= 1` (a
//! slack strip carries no load), the law here is the bare formula, negative
//! in compression (an extrapolation: the fit has tension data only).

use super::{finite, Hyperelastic, MaterialError, Mode};
use crate::real::Real;
use crate::sensor::Sensor;

pub use crate::sensor::FITTED_MAX_STRETCH;

use crate::sensor::MAX_OGDEN_TERMS;

const MU_FIELDS: [&str; MAX_OGDEN_TERMS] = [
    "sensor_law.mu[0]",
    "sensor_law.mu[1]",
    "sensor_law.mu[2]",
    "sensor_law.mu[3]",
];
const GAMMA_FIELDS: [&str; MAX_OGDEN_TERMS] = [
    "sensor_law.gamma[0]",
    "sensor_law.gamma[1]",
    "sensor_law.gamma[2]",
    "sensor_law.gamma[3]",
];

/// Seed 000's incompressible sensor law (module docs), uniaxial only.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct SensorLaw {
    /// Moduli `mu_i` (Pa); the first `terms` entries are used.
    pub mu: [f64; MAX_OGDEN_TERMS],
    /// Exponents `gamma_i` (dimensionless); the first `terms` are used.
    pub gamma: [f64; MAX_OGDEN_TERMS],
    /// Number of terms in use, 1 to [`MAX_OGDEN_TERMS`].
    pub terms: usize,
}

impl SensorLaw {
    /// The paper's fit (eq. 12 with the sample code's digits, see
    /// `parameters.md`): `mu = 2961, 50215, 75698 Pa`,
    /// `gamma = 7.8766, 0.6886, 0.6886`. `E0` is about 239 kPa.
    pub const PAPER: SensorLaw = SensorLaw {
        mu: [2961.0, 50215.0, 75698.0, 0.0],
        gamma: [7.8766, 0.6886, 0.6886, 0.0],
        terms: 3,
    };

    /// The law of `sensor` (its Ogden constants), checked. The sensor must
    /// be incompressible (`poisson_ratio = 0.5`).
    pub fn from_sensor(sensor: &Sensor) -> Result<Self, MaterialError> {
        if sensor.poisson_ratio != 0.5 {
            return Err(MaterialError::OutOfRange {
                field: "sensor.poisson_ratio",
                range: "0.5 (incompressible)",
                value: sensor.poisson_ratio,
            });
        }
        if sensor.terms == 0 || sensor.terms > MAX_OGDEN_TERMS {
            return Err(MaterialError::OutOfRange {
                field: "sensor.terms",
                range: "1 to 4 terms",
                value: sensor.terms as f64,
            });
        }
        let law = SensorLaw {
            mu: sensor.ogden_mu,
            gamma: sensor.ogden_alpha,
            terms: sensor.terms,
        };
        law.validate()?;
        Ok(law)
    }

    /// Terms in use, clamped to the arrays.
    fn n(&self) -> usize {
        self.terms.min(MAX_OGDEN_TERMS)
    }

    /// Work `W(l) = int_1^l P(x) dx` (Pa) along uniaxial stretch `l`.
    fn uniaxial_work<T: Real>(&self, l: T) -> T {
        let mut w = T::cst(0.0);
        for i in 0..self.n() {
            let g = self.gamma[i];
            w = w + (power_integral(l, g - 2.0) - power_integral(l, -(g + 7.0) / 2.0)) * self.mu[i];
        }
        w * (2.0 / 3.0)
    }
}

/// `int_1^l x^p dx = (l^q - 1) / q`, `q = p + 1` (`ln l` for `q = 0`),
/// by a short series when `q ln l` is small (no cancellation near `l = 1`).
fn power_integral<T: Real>(l: T, p: f64) -> T {
    let q = p + 1.0;
    let ln = l.ln();
    let y = ln * q;
    if y.value().abs() < 1e-4 {
        // (e^y - 1)/q = ln (1 + y/2 + y^2/6 + y^3/24 + ...)
        ln * (y * (y * (y / 24.0 + 1.0 / 6.0) + 0.5) + 1.0)
    } else {
        (y.exp() - 1.0) / q
    }
}

/// The axial stretch of a uniaxial state: the stretch whose two companions
/// are equal (relative tolerance 1e-9), if any.
fn axial<T: Real>(s: [T; 3]) -> Option<T> {
    (0..3).find_map(|i| {
        let (a, b) = (s[(i + 1) % 3].value(), s[(i + 2) % 3].value());
        ((a - b).abs() <= 1e-9 * a.abs().max(b.abs())).then_some(s[i])
    })
}

impl Hyperelastic for SensorLaw {
    fn law(&self) -> &'static str {
        "sensor law (seed 000 eq. 12)"
    }

    fn validate(&self) -> Result<(), MaterialError> {
        if self.terms == 0 || self.terms > MAX_OGDEN_TERMS {
            return Err(MaterialError::OutOfRange {
                field: "sensor_law.terms",
                range: "1 to 4 terms",
                value: self.terms as f64,
            });
        }
        for i in 0..self.terms {
            finite(MU_FIELDS[i], self.mu[i])?;
            finite(GAMMA_FIELDS[i], self.gamma[i])?;
        }
        let e0 = self.e0();
        if e0 > 0.0 && e0.is_finite() {
            Ok(())
        } else {
            Err(MaterialError::NotPositive {
                field: "sensor_law.mu (small-strain modulus sum mu_i (gamma_i + 1))",
                value: e0,
            })
        }
    }

    fn mu0(&self) -> f64 {
        self.e0() / 3.0
    }

    fn e0(&self) -> f64 {
        (0..self.n())
            .map(|i| self.mu[i] * (self.gamma[i] + 1.0))
            .sum()
    }

    fn energy_real<T: Real>(&self, s: [T; 3]) -> Result<T, MaterialError> {
        match axial(s) {
            Some(l) => Ok(self.uniaxial_work(l)),
            None => Err(MaterialError::UnsupportedMode {
                law: self.law(),
                mode: "a state without two equal principal stretches",
            }),
        }
    }

    fn nominal_stress_real<T: Real>(&self, mode: Mode, l: T) -> Result<T, MaterialError> {
        if mode != Mode::Uniaxial {
            return Err(MaterialError::UnsupportedMode {
                law: self.law(),
                mode: mode.name(),
            });
        }
        let mut p = T::cst(0.0);
        for i in 0..self.n() {
            let g = self.gamma[i];
            p = p + (l.powf(g - 2.0) - l.powf(-(g + 7.0) / 2.0)) * self.mu[i];
        }
        Ok(p * (2.0 / 3.0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_modulus() {
        let e0 = SensorLaw::PAPER.e0();
        assert!((e0 - (2961.0 * 8.8766 + 125913.0 * 1.6886)).abs() < 1e-6);
        assert!(SensorLaw::PAPER.validate().is_ok());
    }

    #[test]
    fn power_integral_branches_agree() {
        for &p in &[-1.0, -1.0 + 1e-7, 0.5, -3.2] {
            for &l in &[0.5, 1.0 + 1e-6, 1.3] {
                let x: f64 = l;
                // reference without cancellation: expm1 and ln_1p (std)
                let ln = (x - 1.0).ln_1p();
                let q = p + 1.0;
                let exact = if q == 0.0 { ln } else { (q * ln).exp_m1() / q };
                let got = power_integral(x, p);
                assert!(
                    (got - exact).abs() <= 1e-9 * (1e-12 + exact.abs()),
                    "{p} {l}: {got} {exact}"
                );
            }
        }
    }

    #[test]
    fn other_modes_are_unsupported() {
        let s = SensorLaw::PAPER;
        assert!(matches!(
            s.biaxial(1.2),
            Err(MaterialError::UnsupportedMode {
                mode: "equibiaxial",
                ..
            })
        ));
        assert!(matches!(
            s.planar(1.2),
            Err(MaterialError::UnsupportedMode { mode: "planar", .. })
        ));
        assert!(matches!(
            s.energy([1.2, 1.0, 1.0 / 1.2]),
            Err(MaterialError::UnsupportedMode { .. })
        ));
        // an equibiaxial state is a uniaxial compression
        let l: f64 = 1.1;
        let w = s.energy([l, l, 1.0 / (l * l)]).unwrap();
        let u = s.energy([1.0 / (l * l), l, l]).unwrap();
        assert_eq!(w, u);
    }
}

//! The stretchable strain sensor: Ogden-type tension with plastic
//! pre-strain and strain memory (seed 000 eqs. 11-12; spec section 4).

use crate::body::{finite, poisson, positive};
use crate::error::{InputError, InputProblem};
use crate::materials::{Hyperelastic, SensorLaw};
use crate::real::Real;

/// Largest number of Ogden terms a sensor law may have.
pub const MAX_OGDEN_TERMS: usize = 4;

/// The largest stretch `l / l_s,init` over which the paper's Ogden fit was
/// made (the sensor's maximum length 125 mm over its 90 mm initial length);
/// beyond it the force law is an extrapolation and is flagged.
pub const FITTED_MAX_STRETCH: f64 = 0.125 / 0.090;

/// An elastomer-graphite strain sensor on a skin path.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Sensor {
    /// Width `w` (m).
    pub width: f64,
    /// Thickness `t` (m).
    pub thickness: f64,
    /// Initial (designed) length `l_s,init` (m).
    pub initial_length: f64,
    /// Largest length seen before use (m), the start of the plastic memory;
    /// `None`: the sensor is new (memory starts at strain 0).
    pub max_length: Option<f64>,
    /// Ogden moduli `mu_i` (Pa), first `terms` entries used.
    pub ogden_mu: [f64; MAX_OGDEN_TERMS],
    /// Ogden exponents `gamma_i`, first `terms` entries used.
    pub ogden_alpha: [f64; MAX_OGDEN_TERMS],
    /// Number of Ogden terms in use (1 to 4).
    pub terms: usize,
    /// Poisson ratio of the sensor material `nu_s`.
    pub poisson_ratio: f64,
    /// Plastic fit slope `d0` (eq. 11b).
    pub plastic_d0: f64,
    /// Plastic fit offset `d1` (eq. 11b).
    pub plastic_d1: f64,
}

impl Sensor {
    /// The paper's sensor (seed 000 eq. 12 and sample-code values, see
    /// `parameters.md`): 10 x 1.5 mm section, 90 mm long, stretched to 125 mm
    /// before use.
    pub const PAPER: Sensor = Sensor {
        width: 0.010,
        thickness: 0.0015,
        initial_length: 0.090,
        max_length: Some(0.125),
        ogden_mu: [2961.0, 50215.0, 75698.0, 0.0],
        ogden_alpha: [7.8766, 0.6886, 0.6886, 0.0],
        terms: 3,
        poisson_ratio: 0.5,
        plastic_d0: 0.0679,
        plastic_d1: -0.0093,
    };

    /// The strain memory a new copy of this sensor starts with:
    /// `(max_length - l_init) / l_init`, or 0.
    pub fn initial_memory(&self) -> f64 {
        match self.max_length {
            Some(m) => ((m - self.initial_length) / self.initial_length).max(0.0),
            None => 0.0,
        }
    }

    /// Strain `(l - l_init) / l_init` of a sensor of length `l` (m).
    pub fn strain(&self, length: f64) -> f64 {
        (length - self.initial_length) / self.initial_length
    }

    /// Plastic pre-strain of eq. 11b, `eps_pl = d0 eps_max + d1` when
    /// `eps_max > -d1/d0`, else 0.
    pub fn plastic_strain<T: Real>(&self, eps_max: T) -> T {
        let e = eps_max * self.plastic_d0 + self.plastic_d1;
        if e.value() > 0.0 {
            e
        } else {
            T::cst(0.0)
        }
    }

    /// Unstrained length `l_s0 = l_init (1 + eps_pl)` (eq. 12d) of a sensor at
    /// length `length` whose memory holds strain `memory`. Within one solve
    /// `eps_max = max(memory, current strain)`.
    pub fn rest_length<T: Real>(&self, length: T, memory: f64, plasticity: bool) -> T {
        if !plasticity {
            return T::cst(self.initial_length);
        }
        let eps = (length - self.initial_length) / self.initial_length;
        let eps_max = if eps.value() > memory {
            eps
        } else {
            T::cst(memory)
        };
        (self.plastic_strain(eps_max) + 1.0) * self.initial_length
    }

    /// Tension (N) at length `length` (m), eq. 12a:
    /// `F_s = w t lambda_s^(-2 nu_s) sum_i mu_i f(lambda_s, gamma_i)` for
    /// `l >= l_s0`, else 0, with `f` of eq. 12b and `lambda_s = l / l_s0`.
    pub fn tension<T: Real>(&self, length: T, memory: f64, plasticity: bool) -> T {
        self.tension_in(&OgdenForm::of(self), length, memory, plasticity)
    }

    /// [`Sensor::tension`] with the law's terms merged once
    /// ([`OgdenForm::of`] of this sensor), for a caller that evaluates it
    /// many times.
    pub(crate) fn tension_in<T: Real>(
        &self,
        form: &OgdenForm,
        length: T,
        memory: f64,
        plasticity: bool,
    ) -> T {
        let l0 = self.rest_length(length, memory, plasticity);
        let lam = length / l0;
        if lam.value() <= 1.0 {
            return T::cst(0.0);
        }
        form.force(lam)
    }

    /// True when `length` lies in the stretch range the force law was fitted
    /// on (`l / l_init <= FITTED_MAX_STRETCH`).
    pub fn in_fitted_range(&self, length: f64) -> bool {
        length / self.initial_length <= FITTED_MAX_STRETCH
    }

    /// Checks every field: sizes positive, `max_length >= initial_length`,
    /// 1 to 4 finite Ogden terms whose exponents are not all 0 and whose
    /// law is stable (`E0 = sum(mu_i (alpha_i + 1)) > 0`, eq. 12: a
    /// stretched sensor pulls), the Poisson ratio in (-1, 0.5], the plastic
    /// fit finite. The error names the field (`sensor.width`); a
    /// [`Segment`](crate::Segment) adds the path.
    pub fn validate(&self) -> Result<(), InputError> {
        positive("sensor.width", self.width)?;
        positive("sensor.thickness", self.thickness)?;
        positive("sensor.initial_length", self.initial_length)?;
        if let Some(m) = self.max_length {
            positive("sensor.max_length", m)?;
            if m < self.initial_length {
                return Err(InputError::invalid(
                    "sensor.max_length",
                    InputProblem::Below {
                        bound_name: "initial_length",
                        bound: self.initial_length,
                        value: m,
                    },
                ));
            }
        }
        if self.terms == 0 || self.terms > MAX_OGDEN_TERMS {
            return Err(InputError::invalid(
                "sensor.ogden_mu",
                InputProblem::Count {
                    range: "1 to 4",
                    got: self.terms,
                },
            ));
        }
        let n = self.terms;
        for (what, &v) in MU_FIELDS.iter().zip(&self.ogden_mu[..n]) {
            finite(what, v)?;
        }
        for (what, &v) in ALPHA_FIELDS.iter().zip(&self.ogden_alpha[..n]) {
            finite(what, v)?;
        }
        if self.ogden_alpha[..n].iter().all(|&g| g == 0.0) {
            return Err(InputError::invalid(
                "sensor.ogden_alpha",
                InputProblem::Rule(
                    "must not all be 0: an Ogden term of exponent 0 stores no strain energy \
                     (Ogden's initial shear modulus sum(mu_i alpha_i)/2 would be 0), so these \
                     are not the constants of a fitted law",
                ),
            ));
        }
        // the law's own stability rule (SensorLaw::validate): E0 > 0
        let law = SensorLaw {
            mu: self.ogden_mu,
            gamma: self.ogden_alpha,
            terms: n,
        };
        if law.validate().is_err() {
            return Err(InputError::invalid(
                "sensor.ogden_mu",
                InputProblem::UnstableSensorLaw { e0: law.e0() },
            ));
        }
        poisson("sensor.poisson_ratio", self.poisson_ratio)?;
        finite("sensor.plastic_d0", self.plastic_d0)?;
        finite("sensor.plastic_d1", self.plastic_d1)?;
        Ok(())
    }
}

/// The Ogden lists' entries' field names, as in the model file.
const MU_FIELDS: [&str; MAX_OGDEN_TERMS] = [
    "sensor.ogden_mu[0]",
    "sensor.ogden_mu[1]",
    "sensor.ogden_mu[2]",
    "sensor.ogden_mu[3]",
];
const ALPHA_FIELDS: [&str; MAX_OGDEN_TERMS] = [
    "sensor.ogden_alpha[0]",
    "sensor.ogden_alpha[1]",
    "sensor.ogden_alpha[2]",
    "sensor.ogden_alpha[3]",
];

/// Eq. 12 with the sensor's Ogden terms merged by exponent:
/// `F_s = c sum_j mu_j (lambda^a_j - lambda^b_j)`, `c = 2 w t / 3`. Eq. 12b,
/// `f = lam^(g-1) - (2 lam^(-(1+g)/2) + lam^(1+g)) lam^-2 / 3`, is
/// `(2/3)(lam^(g-1) - lam^(-(g+5)/2))` since `lam^(1+g) lam^-2 = lam^(g-1)`;
/// with eq. 12a's factor `lam^(-2 nu)` folded into the exponents,
/// `a = g - 1 - 2 nu` and `b = -(g + 5)/2 - 2 nu`. Terms sharing an
/// exponent share their two exponentials (their moduli summed).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct OgdenForm {
    /// `[a_j, b_j, mu_j]` per distinct exponent (-, -, Pa).
    terms: [[f64; 3]; MAX_OGDEN_TERMS],
    /// Number of distinct exponents in use.
    n: usize,
    /// `c = 2 w t / 3` (m^2).
    scale: f64,
}

impl OgdenForm {
    /// No law (a path without a sensor): no terms, no force.
    pub(crate) const NONE: OgdenForm = OgdenForm {
        terms: [[0.0; 3]; MAX_OGDEN_TERMS],
        n: 0,
        scale: 0.0,
    };

    /// The merged law of `sensor` (its first `terms` entries).
    pub(crate) fn of(sensor: &Sensor) -> Self {
        let nu2 = 2.0 * sensor.poisson_ratio;
        let n = sensor.terms.min(MAX_OGDEN_TERMS);
        let (alpha, mu) = (&sensor.ogden_alpha[..n], &sensor.ogden_mu[..n]);
        let mut form = OgdenForm {
            scale: 2.0 / 3.0 * sensor.width * sensor.thickness,
            ..OgdenForm::NONE
        };
        for (i, &g) in alpha.iter().enumerate() {
            if alpha[..i].contains(&g) {
                continue;
            }
            let m: f64 = (i..n).filter(|&j| alpha[j] == g).map(|j| mu[j]).sum();
            form.terms[form.n] = [g - 1.0 - nu2, -(g + 5.0) / 2.0 - nu2, m];
            form.n += 1;
        }
        form
    }

    /// `F_s` (N) at stretch `lam > 1` (-).
    #[inline]
    pub(crate) fn force<T: Real>(&self, lam: T) -> T {
        let ln = lam.ln();
        let mut sum = T::cst(0.0);
        for &[a, b, mu] in &self.terms[..self.n] {
            sum = sum + ((ln * a).exp() - (ln * b).exp()) * mu;
        }
        sum * self.scale
    }
}

/// The strain memory `eps_max` of every sensor of a segment (one slot a
/// path; slots without a sensor are unused). It is explicit state: the
/// caller carries it from sample to sample and commits a sample to move it
/// (spec section 4).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct SensorMemory {
    /// Largest strain each path's sensor has seen (-).
    pub eps_max: [f64; crate::segment::MAX_PATHS],
}

impl SensorMemory {
    /// Memory of a fresh sensor (strain 0 everywhere).
    pub const ZERO: SensorMemory = SensorMemory {
        eps_max: [0.0; crate::segment::MAX_PATHS],
    };

    /// Commits a sample (spec section 4, eq. 11's memory): each sensor's
    /// `eps_max <- max(eps_max, strain)` at its component length `l_x` (m)
    /// in `paths` (a solve's or an estimate's path states). The one place
    /// the memory moves.
    pub fn commit(
        &mut self,
        seg: &crate::segment::Segment,
        paths: &[crate::resultant::PathState; crate::segment::MAX_PATHS],
    ) {
        for (k, (eps, p)) in self.eps_max.iter_mut().zip(paths).enumerate() {
            if let Some(s) = seg.path(k).and_then(|p| p.sensor) {
                let e = s.strain(p.component_length);
                if e > *eps {
                    *eps = e;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dual::Dual;

    #[test]
    fn zero_at_rest_and_positive_when_stretched() {
        let s = Sensor::PAPER;
        assert_eq!(s.tension(0.090, 0.0, false), 0.0);
        assert_eq!(s.tension(0.085, 0.0, false), 0.0);
        let t = s.tension(0.100, s.initial_memory(), true);
        // hand calculation in the design notes: about 0.26 N at 100 mm
        assert!(t > 0.2 && t < 0.32, "{t}");
    }

    /// eq. 12a-b exactly as printed, for comparison with the simplified form.
    fn printed_eq12(s: &Sensor, l: f64, l0: f64) -> f64 {
        let lam = l / l0;
        if lam < 1.0 {
            return 0.0;
        }
        let mut sum = 0.0;
        for i in 0..s.terms {
            let g = s.ogden_alpha[i];
            let f = lam.powf(g - 1.0)
                - (2.0 * lam.powf(-(1.0 + g) / 2.0) + lam.powf(1.0 + g)) * lam.powf(-2.0) / 3.0;
            sum += s.ogden_mu[i] * f;
        }
        s.width * s.thickness * lam.powf(-2.0 * s.poisson_ratio) * sum
    }

    #[test]
    fn matches_eq12_as_printed() {
        let mut s = Sensor::PAPER;
        for &nu in &[0.5, 0.3] {
            s.poisson_ratio = nu;
            for i in 0..60 {
                let l = 0.09 + i as f64 * 1e-3;
                let ours = s.tension(l, 0.0, false);
                let printed = printed_eq12(&s, l, s.initial_length);
                assert!(
                    (ours - printed).abs() <= 1e-13 * (1.0 + printed),
                    "{l}: {ours} vs {printed}"
                );
            }
        }
    }

    #[test]
    fn plastic_pre_strain_follows_eq_11() {
        let s = Sensor::PAPER;
        // below the threshold -d1/d0 there is no plastic strain
        assert_eq!(s.plastic_strain(0.1), 0.0);
        let e = 0.4;
        assert!((s.plastic_strain(e) - (0.0679 * e - 0.0093)).abs() < 1e-15);
        // memory lengthens the rest length, lowering the tension
        let fresh = s.tension(0.11, 0.0, true);
        let used = s.tension(0.11, 0.5, true);
        assert!(used < fresh);
    }

    #[test]
    fn monotone_in_length_with_and_without_memory() {
        let s = Sensor::PAPER;
        for &m in &[0.0, 0.2, 0.39] {
            let mut prev = 0.0;
            for i in 0..300 {
                let l = 0.08 + i as f64 * 1e-4;
                let t = s.tension(l, m, true);
                assert!(t >= prev - 1e-15, "l = {l}, memory {m}");
                let d = s.tension(Dual::<1>::var(l, 0), m, true).d[0];
                assert!(d >= 0.0);
                prev = t;
            }
        }
    }
}

//! The pneumatic actuator's empirical force law (seed 000 eq. 10; spec
//! section 4), restricted to its physical branch.

use crate::body::finite;
use crate::error::{InputError, InputProblem};
use crate::real::Real;

/// The coefficients' field names, as in the model file.
const COEFFICIENT_FIELDS: [&str; 5] = [
    "actuator.coefficients[0]",
    "actuator.coefficients[1]",
    "actuator.coefficients[2]",
    "actuator.coefficients[3]",
    "actuator.coefficients[4]",
];

/// A pneumatic actuator whose tension follows the fitted polynomial of eq. 10:
/// `F_a = c0 + c1 P + c2 l + c3 P l + c4 l^2` (F in N, P gauge pressure in Pa,
/// l in m).
///
/// The fit is valid only near its data. With the authors' constants
/// (`c4 > 0`), the polynomial has a second, unphysical branch at short
/// lengths where the force would grow as the actuator shortens. The physical
/// law used here is monotone: below the polynomial's vertex `l*` the force is
/// held at its vertex value, and it is clamped at 0 (an actuator pulls, never
/// pushes), and 0 when `P <= 0` (an uninflated actuator is slack).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Actuator {
    /// `c0..c4` of eq. 10, in N, N/Pa, N/m, N/(Pa m), N/m^2.
    pub coefficients: [f64; 5],
}

impl Actuator {
    /// The raw polynomial of eq. 10 (N), without clamping or branch rule.
    pub fn polynomial<T: Real>(&self, pressure: T, length: T) -> T {
        let [c0, c1, c2, c3, c4] = self.coefficients;
        pressure * c1 + length * c2 + pressure * length * c3 + length * length * c4 + c0
    }

    /// Start of the physical branch at pressure `p` (m): the vertex
    /// `l* = -(c2 + c3 P) / (2 c4)` when `c4 > 0`, else `-inf` (the polynomial
    /// has no short-length branch then).
    pub fn branch_start(&self, pressure: f64) -> f64 {
        let [_, _, c2, c3, c4] = self.coefficients;
        if c4 > 0.0 {
            -(c2 + c3 * pressure) / (2.0 * c4)
        } else {
            f64::NEG_INFINITY
        }
    }

    /// True when `length` lies on the physical branch at `pressure`.
    pub fn on_branch(&self, pressure: f64, length: f64) -> bool {
        length >= self.branch_start(pressure)
    }

    /// The physical tension (N) at gauge pressure `pressure` (Pa) and length
    /// `length` (m): eq. 10 on its physical branch, `>= 0`, 0 for `P <= 0`.
    /// Non-decreasing in `length` when `c4 >= 0`.
    pub fn tension<T: Real>(&self, pressure: T, length: T) -> T {
        if pressure.value() <= 0.0 {
            return T::cst(0.0);
        }
        let l_star = self.branch_start(pressure.value());
        let f = if length.value() < l_star {
            // Held at the vertex: l* depends on P, so build it from the dual P.
            let [_, _, c2, c3, c4] = self.coefficients;
            let l_v = -(pressure * c3 + c2) / (2.0 * c4);
            self.polynomial(pressure, l_v)
        } else {
            self.polynomial(pressure, length)
        };
        if f.value() > 0.0 {
            f
        } else {
            T::cst(0.0)
        }
    }

    /// Checks the coefficients: finite, not all 0 (no force at all), and
    /// the pressure terms `c1`, `c3` of eq. 10 not both 0 (the force would
    /// not depend on the pressure). The error names the field
    /// (`actuator.coefficients[2]`, `actuator.coefficients`).
    pub fn validate(&self) -> Result<(), InputError> {
        for (what, &c) in COEFFICIENT_FIELDS.iter().zip(&self.coefficients) {
            finite(what, c)?;
        }
        let rule = |text| {
            Err(InputError::invalid(
                "actuator.coefficients",
                InputProblem::Rule(text),
            ))
        };
        // F = c0 + c1 P + c2 l + c3 P l + c4 l^2: the pressure acts through c1, c3
        if self.coefficients.iter().all(|&c| c == 0.0) {
            return rule("must not all be 0: the actuator would produce no force (eq. 10)");
        }
        if self.coefficients[1] == 0.0 && self.coefficients[3] == 0.0 {
            return rule(
                "c1 and c3, the pressure terms of eq. 10, must not both be 0: the actuator's \
                 force would not depend on its pressure",
            );
        }
        Ok(())
    }

    /// The pressure (Pa) at which the actuator starts to pull at `length`:
    /// the smallest `P >= 0` with positive tension, or `None` if none exists.
    pub fn threshold_pressure(&self, length: f64) -> Option<f64> {
        let [c0, c1, c2, c3, c4] = self.coefficients;
        let a = c0 + c2 * length + c4 * length * length;
        let b = c1 + c3 * length;
        if a > 0.0 {
            Some(0.0)
        } else if b > 0.0 {
            Some(-a / b)
        } else {
            None
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dual::Dual;

    const PAPER: Actuator = Actuator {
        coefficients: [204.0, -6.97e-4, -4.25e3, 8.19e-3, 2.15e4],
    };

    #[test]
    fn slack_without_pressure_and_never_pushes() {
        assert_eq!(PAPER.tension(0.0, 0.1), 0.0);
        assert_eq!(PAPER.tension(-1e3, 0.1), 0.0);
        // at 20 kPa and the rest length the polynomial is negative: slack
        assert_eq!(PAPER.tension(20e3, 0.1), 0.0);
        assert!(PAPER.tension(100e3, 0.1) > 5.0);
    }

    #[test]
    fn stays_off_the_short_length_branch() {
        let p = 172_375.0;
        // the raw polynomial climbs again at short lengths ...
        assert!(PAPER.polynomial(p, 0.03) > 1.0);
        // ... the physical law does not
        assert_eq!(PAPER.tension(p, 0.03), 0.0);
        let mut prev = 0.0;
        for i in 0..200 {
            let l = 0.02 + i as f64 * 0.0005;
            let t = PAPER.tension(p, l);
            assert!(t >= prev, "not monotone at l = {l}");
            prev = t;
        }
    }

    #[test]
    fn derivatives_by_duals() {
        let [p, l] = Dual::<2>::vars([120e3, 0.098]);
        let t = PAPER.tension(p, l);
        let [_, c1, c2, c3, c4] = PAPER.coefficients;
        assert!((t.d[0] - (c1 + c3 * 0.098)).abs() < 1e-12);
        assert!((t.d[1] - (c2 + c3 * 120e3 + 2.0 * c4 * 0.098)).abs() < 1e-9);
    }

    #[test]
    fn threshold() {
        let p0 = PAPER.threshold_pressure(0.1).unwrap();
        assert!(PAPER.polynomial(p0 * 1.001, 0.1) > 0.0);
        assert!(PAPER.polynomial(p0 * 0.999, 0.1) < 0.0);
    }
}

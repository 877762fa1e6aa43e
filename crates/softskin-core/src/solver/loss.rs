//! Robust losses, applied per residual by iteratively reweighted least
//! squares.
//!
//! A loss `rho(s)` acts on the squared residual `s = r^2`, as in Ceres: the
//! cost is `F(x) = 1/2 sum_i rho(r_i(x)^2)`. Every loss here has
//! `rho(0) = 0`, `rho'(0) = 1` (small residuals are treated as in plain
//! least squares) and `rho'' <= 0` (large ones are down-weighted).
//!
//! | loss          | `rho(s)`                                         | `rho'(s)`                   |
//! |---------------|--------------------------------------------------|-----------------------------|
//! | `Trivial`     | `s`                                              | `1`                         |
//! | `Huber(a)`    | `s` if `s <= a^2`, else `2 a sqrt(s) - a^2`      | `1`, else `a / sqrt(s)`     |
//! | `Cauchy(c)`   | `c^2 ln(1 + s / c^2)`                            | `1 / (1 + s / c^2)`         |
//!
//! The parameter (`a`, `c`) is in residual units: with residuals scaled by
//! `1/sigma`, `Huber(1.345)` and `Cauchy(2.385)` are the classic 95 %
//! efficiency choices.

use nalgebra::SVector;

/// A robust loss `rho(s)` on the squared residual `s` (see the
/// [module documentation](self) for the formulas).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Loss {
    /// Plain least squares, `rho(s) = s`.
    #[default]
    Trivial,
    /// Huber's loss with threshold `a > 0` (residual units): quadratic for
    /// `|r| <= a`, linear beyond.
    Huber(f64),
    /// Cauchy's (Lorentzian) loss with scale `c > 0` (residual units).
    Cauchy(f64),
}

impl Loss {
    /// True when the parameter is finite and positive.
    #[inline]
    pub fn is_valid(&self) -> bool {
        match *self {
            Loss::Trivial => true,
            Loss::Huber(a) | Loss::Cauchy(a) => a.is_finite() && a > 0.0,
        }
    }

    /// `(rho(s), rho'(s))` for a squared residual `s >= 0`.
    #[inline]
    pub fn evaluate(&self, s: f64) -> (f64, f64) {
        match *self {
            Loss::Trivial => (s, 1.0),
            Loss::Huber(a) => {
                if s <= a * a {
                    (s, 1.0)
                } else {
                    let r = libm::sqrt(s);
                    (2.0 * a * r - a * a, a / r)
                }
            }
            Loss::Cauchy(c) => {
                let c2 = c * c;
                let u = s / c2;
                (c2 * libm::log1p(u), 1.0 / (1.0 + u))
            }
        }
    }

    /// `rho(s)`.
    #[inline]
    pub fn rho(&self, s: f64) -> f64 {
        self.evaluate(s).0
    }

    /// The weight `rho'(s)` of a residual with square `s`: 1 for an inlier,
    /// small for an outlier.
    #[inline]
    pub fn weight(&self, s: f64) -> f64 {
        self.evaluate(s).1
    }

    /// `rho(r^2) - rho(r_new^2)`, computed without the cancellation of the
    /// plain difference (from `(r - r_new)(r + r_new)`), so that the gain
    /// ratio stays meaningful when a step changes the cost by less than its
    /// rounding error.
    #[inline]
    pub fn decrease(&self, r: f64, r_new: f64) -> f64 {
        let ds = (r - r_new) * (r + r_new);
        match *self {
            Loss::Trivial => ds,
            Loss::Huber(a) => {
                let (s, s_new, a2) = (r * r, r_new * r_new, a * a);
                match (s <= a2, s_new <= a2) {
                    (true, true) => ds,
                    (false, false) => 2.0 * a * (libm::fabs(r) - libm::fabs(r_new)),
                    _ => self.rho(s) - self.rho(s_new),
                }
            }
            Loss::Cauchy(c) => {
                let c2 = c * c;
                c2 * libm::log1p(ds / (c2 + r_new * r_new))
            }
        }
    }

    /// The robust cost `1/2 sum_i rho(r_i^2)`.
    #[inline]
    pub fn cost<const M: usize>(&self, residuals: &SVector<f64, M>) -> f64 {
        0.5 * residuals.iter().map(|r| self.rho(r * r)).sum::<f64>()
    }

    /// Writes each residual's weight `rho'(r_i^2)` into `weights`.
    #[inline]
    pub fn weights<const M: usize>(
        &self,
        residuals: &SVector<f64, M>,
        weights: &mut SVector<f64, M>,
    ) {
        for (w, r) in weights.iter_mut().zip(residuals.iter()) {
            *w = self.weight(r * r);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const LOSSES: [Loss; 3] = [Loss::Trivial, Loss::Huber(0.7), Loss::Cauchy(1.3)];

    #[test]
    fn derivative_matches_finite_difference() {
        for loss in LOSSES {
            for s in [0.01, 0.3, 0.49, 0.51, 2.0, 50.0] {
                let h = 1e-6 * s;
                let fd = (loss.rho(s + h) - loss.rho(s - h)) / (2.0 * h);
                assert!((fd - loss.weight(s)).abs() < 1e-6, "{loss:?} at {s}");
            }
        }
    }

    #[test]
    fn unit_slope_at_zero_and_continuity() {
        for loss in LOSSES {
            assert_eq!(loss.rho(0.0), 0.0);
            assert_eq!(loss.weight(0.0), 1.0);
        }
        let a = 0.7;
        let h = Loss::Huber(a);
        let s = a * a;
        assert!((h.rho(s * (1.0 + 1e-12)) - h.rho(s)).abs() < 1e-9);
        assert!((h.weight(s * (1.0 + 1e-12)) - 1.0).abs() < 1e-9);
    }

    #[test]
    fn stable_decrease_matches_the_difference() {
        for loss in LOSSES {
            for (r, rn) in [
                (0.1, 0.05),
                (0.3, -0.6),
                (2.0, 1.5),
                (-3.0, 0.2),
                (0.9, 0.8),
                (5.0, -5.0),
            ] {
                let plain = loss.rho(r * r) - loss.rho(rn * rn);
                assert!(
                    (loss.decrease(r, rn) - plain).abs() < 1e-13,
                    "{loss:?} {r} {rn}"
                );
            }
            // A change far below the rounding of rho itself is still resolved.
            let (r, rn) = (1.5, 1.5 - 1e-12);
            let exact = 2.0 * loss.weight(r * r) * r * 1e-12;
            assert!(
                (loss.decrease(r, rn) / exact - 1.0).abs() < 1e-3,
                "{loss:?}"
            );
        }
    }

    #[test]
    fn validity() {
        assert!(Loss::Trivial.is_valid());
        assert!(Loss::Huber(1.0).is_valid());
        assert!(!Loss::Huber(0.0).is_valid());
        assert!(!Loss::Cauchy(-1.0).is_valid());
        assert!(!Loss::Cauchy(f64::NAN).is_valid());
        assert!(!Loss::Huber(f64::INFINITY).is_valid());
    }
}

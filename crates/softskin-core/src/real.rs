//! The scalar abstraction that lets the model's kernels run on plain `f64`
//! (values) or on [`Dual`](crate::dual::Dual) numbers (values and exact
//! derivatives) from one source.

use core::ops::{Add, Div, Mul, Neg, Sub};

/// A real scalar: `f64`, or a forward-mode dual number carrying derivatives.
///
/// Elementary functions are expressed through [`Real::chain`], which applies
/// the chain rule: `f(x)` with value `f` and derivative `df = f'(x.value())`.
pub trait Real:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + Add<f64, Output = Self>
    + Sub<f64, Output = Self>
    + Mul<f64, Output = Self>
    + Div<f64, Output = Self>
{
    /// A constant (all derivatives zero).
    fn cst(v: f64) -> Self;
    /// The value part.
    fn value(self) -> f64;
    /// `g(self)` where `g(self.value()) = f` and `g'(self.value()) = df`.
    fn chain(self, f: f64, df: f64) -> Self;

    /// Square root (`x >= 0`; the derivative is infinite at 0).
    #[inline]
    fn sqrt(self) -> Self {
        let s = crate::math::sqrt(self.value());
        self.chain(s, 0.5 / s)
    }
    /// Sine.
    #[inline]
    fn sin(self) -> Self {
        let x = self.value();
        self.chain(crate::math::sin(x), crate::math::cos(x))
    }
    /// Cosine.
    #[inline]
    fn cos(self) -> Self {
        let x = self.value();
        self.chain(crate::math::cos(x), -crate::math::sin(x))
    }
    /// `(sin self, cos self)`, from one evaluation of both.
    #[inline]
    fn sin_cos(self) -> (Self, Self) {
        let (s, c) = crate::math::sin_cos(self.value());
        (self.chain(s, c), self.chain(c, -s))
    }
    /// Natural logarithm (`self > 0`).
    #[inline]
    fn ln(self) -> Self {
        let x = self.value();
        self.chain(crate::math::ln(x), 1.0 / x)
    }
    /// Exponential.
    #[inline]
    fn exp(self) -> Self {
        let e = crate::math::exp(self.value());
        self.chain(e, e)
    }
    /// `self^e` for `self > 0`.
    #[inline]
    fn powf(self, e: f64) -> Self {
        let x = self.value();
        let p = crate::math::pow(x, e);
        self.chain(p, e * p / x)
    }
}

impl Real for f64 {
    #[inline]
    fn cst(v: f64) -> Self {
        v
    }
    #[inline]
    fn value(self) -> f64 {
        self
    }
    #[inline]
    fn chain(self, f: f64, _df: f64) -> Self {
        f
    }
}

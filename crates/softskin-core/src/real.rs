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
    /// True for scalars that carry second derivatives: kernels then give
    /// [`Real::chain2`] the second derivative of a function they evaluate
    /// by hand (false: they need not compute it).
    const SECOND_ORDER: bool = false;
    /// A constant (all derivatives zero).
    fn cst(v: f64) -> Self;
    /// The value part.
    fn value(self) -> f64;
    /// `g(self)` where `g(self.value()) = f` and `g'(self.value()) = df`.
    fn chain(self, f: f64, df: f64) -> Self;
    /// `g(self)` with also `g''(self.value()) = ddf`, for scalars that carry
    /// second derivatives ([`HyperDual`](crate::hyperdual::HyperDual)); the
    /// others ignore `ddf` ([`Real::chain`]).
    #[inline]
    fn chain2(self, f: f64, df: f64, _ddf: f64) -> Self {
        self.chain(f, df)
    }

    /// Square root (`x >= 0`; the derivative is infinite at 0).
    #[inline]
    fn sqrt(self) -> Self {
        let s = crate::math::sqrt(self.value());
        self.chain2(s, 0.5 / s, -0.25 / (s * s * s))
    }
    /// Sine.
    #[inline]
    fn sin(self) -> Self {
        let x = self.value();
        let s = crate::math::sin(x);
        self.chain2(s, crate::math::cos(x), -s)
    }
    /// Cosine.
    #[inline]
    fn cos(self) -> Self {
        let x = self.value();
        let c = crate::math::cos(x);
        self.chain2(c, -crate::math::sin(x), -c)
    }
    /// `(sin self, cos self)`, from one evaluation of both.
    #[inline]
    fn sin_cos(self) -> (Self, Self) {
        let (s, c) = crate::math::sin_cos(self.value());
        (self.chain2(s, c, -s), self.chain2(c, -s, -c))
    }
    /// Natural logarithm (`self > 0`).
    #[inline]
    fn ln(self) -> Self {
        let x = self.value();
        self.chain2(crate::math::ln(x), 1.0 / x, -1.0 / (x * x))
    }
    /// Exponential.
    #[inline]
    fn exp(self) -> Self {
        let e = crate::math::exp(self.value());
        self.chain2(e, e, e)
    }
    /// `self^e` for `self > 0`.
    #[inline]
    fn powf(self, e: f64) -> Self {
        let x = self.value();
        let p = crate::math::pow(x, e);
        self.chain2(p, e * p / x, e * (e - 1.0) * p / (x * x))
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

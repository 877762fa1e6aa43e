//! Forward-mode dual numbers with `N` derivative directions, the crate's own
//! small automatic differentiation (existing AD crates need `std`).
//!
//! `Dual<N>` carries a value and its gradient with respect to `N` seeds; the
//! model's kernels, written once over [`Real`], give exact Jacobians (to
//! rounding) when evaluated on duals.

use crate::real::Real;
use core::ops::{Add, Div, Mul, Neg, Sub};

/// A value `v` and its derivatives `d[i] = dv/dx_i`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dual<const N: usize> {
    /// Value.
    pub v: f64,
    /// Derivatives with respect to the `N` seed variables.
    pub d: [f64; N],
}

impl<const N: usize> Dual<N> {
    /// The `i`-th seed variable with value `v` (derivative 1 along `i`).
    /// An out-of-range `i` gives a constant.
    #[inline]
    pub fn var(v: f64, i: usize) -> Self {
        let mut d = [0.0; N];
        if let Some(x) = d.get_mut(i) {
            *x = 1.0;
        }
        Self { v, d }
    }
    /// Seeds `N` variables from an array of values.
    #[inline]
    pub fn vars(v: [f64; N]) -> [Self; N] {
        let mut out = [Self::cst(0.0); N];
        for (i, (o, x)) in out.iter_mut().zip(v.iter()).enumerate() {
            *o = Self::var(*x, i);
        }
        out
    }
}

impl<const N: usize> Real for Dual<N> {
    #[inline]
    fn cst(v: f64) -> Self {
        Self { v, d: [0.0; N] }
    }
    #[inline]
    fn value(self) -> f64 {
        self.v
    }
    #[inline]
    fn chain(self, f: f64, df: f64) -> Self {
        let mut d = self.d;
        for x in d.iter_mut() {
            *x *= df;
        }
        Self { v: f, d }
    }
}

impl<const N: usize> Add for Dual<N> {
    type Output = Self;
    #[inline]
    fn add(self, o: Self) -> Self {
        let mut d = self.d;
        for (x, y) in d.iter_mut().zip(o.d.iter()) {
            *x += *y;
        }
        Self { v: self.v + o.v, d }
    }
}
impl<const N: usize> Sub for Dual<N> {
    type Output = Self;
    #[inline]
    fn sub(self, o: Self) -> Self {
        let mut d = self.d;
        for (x, y) in d.iter_mut().zip(o.d.iter()) {
            *x -= *y;
        }
        Self { v: self.v - o.v, d }
    }
}
impl<const N: usize> Mul for Dual<N> {
    type Output = Self;
    #[inline]
    fn mul(self, o: Self) -> Self {
        let mut d = [0.0; N];
        for ((r, x), y) in d.iter_mut().zip(self.d.iter()).zip(o.d.iter()) {
            *r = x * o.v + self.v * y;
        }
        Self { v: self.v * o.v, d }
    }
}
impl<const N: usize> Div for Dual<N> {
    type Output = Self;
    #[inline]
    fn div(self, o: Self) -> Self {
        let inv = 1.0 / o.v;
        let v = self.v * inv;
        let mut d = [0.0; N];
        for ((r, x), y) in d.iter_mut().zip(self.d.iter()).zip(o.d.iter()) {
            *r = (x - v * y) * inv;
        }
        Self { v, d }
    }
}
impl<const N: usize> Neg for Dual<N> {
    type Output = Self;
    #[inline]
    fn neg(self) -> Self {
        let mut d = self.d;
        for x in d.iter_mut() {
            *x = -*x;
        }
        Self { v: -self.v, d }
    }
}
impl<const N: usize> Add<f64> for Dual<N> {
    type Output = Self;
    #[inline]
    fn add(self, o: f64) -> Self {
        Self {
            v: self.v + o,
            d: self.d,
        }
    }
}
impl<const N: usize> Sub<f64> for Dual<N> {
    type Output = Self;
    #[inline]
    fn sub(self, o: f64) -> Self {
        Self {
            v: self.v - o,
            d: self.d,
        }
    }
}
impl<const N: usize> Mul<f64> for Dual<N> {
    type Output = Self;
    #[inline]
    fn mul(self, o: f64) -> Self {
        let mut d = self.d;
        for x in d.iter_mut() {
            *x *= o;
        }
        Self { v: self.v * o, d }
    }
}
impl<const N: usize> Div<f64> for Dual<N> {
    type Output = Self;
    #[inline]
    fn div(self, o: f64) -> Self {
        self * (1.0 / o)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn product_and_quotient_rules() {
        let [x, y] = Dual::<2>::vars([3.0, 2.0]);
        let f = x * y / (x + y);
        // f = xy/(x+y); df/dx = y^2/(x+y)^2, df/dy = x^2/(x+y)^2
        assert!((f.v - 1.2).abs() < 1e-15);
        assert!((f.d[0] - 4.0 / 25.0).abs() < 1e-15);
        assert!((f.d[1] - 9.0 / 25.0).abs() < 1e-15);
    }

    #[test]
    fn elementary_functions_match_central_differences() {
        let g = |x: f64| (x.sin() * x.cos()).sqrt() + x.powf(1.7);
        let gd = |x: Dual<1>| (x.sin() * x.cos()).sqrt() + x.powf(1.7);
        for &x0 in &[0.3, 0.7, 1.1] {
            let h = 1e-6;
            let fd = (g(x0 + h) - g(x0 - h)) / (2.0 * h);
            let ad = gd(Dual::var(x0, 0)).d[0];
            assert!((fd - ad).abs() < 1e-8, "{fd} vs {ad}");
        }
    }
}

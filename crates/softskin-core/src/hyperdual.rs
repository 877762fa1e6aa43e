//! Second-order forward-mode numbers (hyper-duals) with `N` directions: a
//! value, its gradient and its Hessian with respect to `N` seeds. The
//! model's kernels, written once over [`Real`], give exact second
//! derivatives (to rounding) when evaluated on them; distributed gravity's
//! Jacobian needs them (its generalised force is a gradient already,
//! [`crate::gravity`]).
//!
//! Elementary functions must go through [`Real::chain2`] with their second
//! derivative; [`Real::chain`] (first derivative only) cannot give a
//! Hessian and marks it NaN, so a kernel that forgets one is seen, not
//! silently wrong.

#![allow(clippy::needless_range_loop)]

use crate::real::Real;
use core::ops::{Add, Div, Mul, Neg, Sub};

/// A value `v`, its derivatives `d[i] = dv/dx_i` and its second
/// derivatives `h[i][j] = d2v/dx_i dx_j` (symmetric).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HyperDual<const N: usize> {
    /// Value.
    pub v: f64,
    /// Gradient with respect to the `N` seeds.
    pub d: [f64; N],
    /// Hessian with respect to the `N` seeds.
    pub h: [[f64; N]; N],
}

impl<const N: usize> HyperDual<N> {
    /// The `i`-th seed with value `v`; an out-of-range `i` gives a constant.
    #[inline]
    pub fn var(v: f64, i: usize) -> Self {
        let mut x = Self::cst(v);
        if let Some(d) = x.d.get_mut(i) {
            *d = 1.0;
        }
        x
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

impl<const N: usize> Real for HyperDual<N> {
    const SECOND_ORDER: bool = true;
    #[inline]
    fn cst(v: f64) -> Self {
        Self {
            v,
            d: [0.0; N],
            h: [[0.0; N]; N],
        }
    }
    #[inline]
    fn value(self) -> f64 {
        self.v
    }
    /// Without the second derivative the Hessian is unknown: NaN.
    #[inline]
    fn chain(self, f: f64, df: f64) -> Self {
        self.chain2(f, df, f64::NAN)
    }
    /// `g(x)`: `g' d` and `g' h + g'' d d^T`.
    #[inline]
    fn chain2(self, f: f64, df: f64, ddf: f64) -> Self {
        let mut out = Self::cst(f);
        for i in 0..N {
            out.d[i] = df * self.d[i];
            for j in 0..N {
                out.h[i][j] = df * self.h[i][j] + ddf * self.d[i] * self.d[j];
            }
        }
        out
    }
}

impl<const N: usize> Add for HyperDual<N> {
    type Output = Self;
    #[inline]
    fn add(mut self, o: Self) -> Self {
        self.v += o.v;
        for i in 0..N {
            self.d[i] += o.d[i];
            for j in 0..N {
                self.h[i][j] += o.h[i][j];
            }
        }
        self
    }
}
impl<const N: usize> Sub for HyperDual<N> {
    type Output = Self;
    #[inline]
    fn sub(self, o: Self) -> Self {
        self + (-o)
    }
}
impl<const N: usize> Mul for HyperDual<N> {
    type Output = Self;
    #[inline]
    fn mul(self, o: Self) -> Self {
        let mut out = Self::cst(self.v * o.v);
        for i in 0..N {
            out.d[i] = self.d[i] * o.v + self.v * o.d[i];
            for j in 0..N {
                out.h[i][j] = self.h[i][j] * o.v
                    + self.v * o.h[i][j]
                    + self.d[i] * o.d[j]
                    + self.d[j] * o.d[i];
            }
        }
        out
    }
}
impl<const N: usize> Div for HyperDual<N> {
    type Output = Self;
    #[inline]
    fn div(self, o: Self) -> Self {
        // 1/x: derivative -1/x^2, second 2/x^3
        let inv = 1.0 / o.v;
        self * o.chain2(inv, -inv * inv, 2.0 * inv * inv * inv)
    }
}
impl<const N: usize> Neg for HyperDual<N> {
    type Output = Self;
    #[inline]
    fn neg(self) -> Self {
        self * -1.0
    }
}
impl<const N: usize> Add<f64> for HyperDual<N> {
    type Output = Self;
    #[inline]
    fn add(mut self, o: f64) -> Self {
        self.v += o;
        self
    }
}
impl<const N: usize> Sub<f64> for HyperDual<N> {
    type Output = Self;
    #[inline]
    fn sub(mut self, o: f64) -> Self {
        self.v -= o;
        self
    }
}
impl<const N: usize> Mul<f64> for HyperDual<N> {
    type Output = Self;
    #[inline]
    fn mul(mut self, o: f64) -> Self {
        self.v *= o;
        for i in 0..N {
            self.d[i] *= o;
            for j in 0..N {
                self.h[i][j] *= o;
            }
        }
        self
    }
}
impl<const N: usize> Div<f64> for HyperDual<N> {
    type Output = Self;
    #[inline]
    fn div(self, o: f64) -> Self {
        self * (1.0 / o)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `f(x, y) = sin(x y) / (x + y^2) + sqrt(x) exp(y) - ln(x) y^1.5`:
    /// the hyper-dual's gradient and Hessian against central differences of
    /// the values.
    #[test]
    fn gradient_and_hessian_match_central_differences() {
        fn f<T: Real>(x: T, y: T) -> T {
            (x * y).sin() / (x + y * y) + x.sqrt() * y.exp() - x.ln() * y.powf(1.5)
                + (x * 0.3).cos() * 2.0
                - y
        }
        for &(x0, y0) in &[(0.7, 0.4), (1.3, 1.1), (2.0, 0.2)] {
            let [x, y] = HyperDual::<2>::vars([x0, y0]);
            let v = f(x, y);
            let p = [x0, y0];
            let at = |p: [f64; 2]| f(p[0], p[1]);
            let h = 1e-4;
            for i in 0..2 {
                let mut a = p;
                let mut b = p;
                a[i] += h;
                b[i] -= h;
                let fd = (at(a) - at(b)) / (2.0 * h);
                assert!((fd - v.d[i]).abs() < 1e-7, "d{i}: {fd} vs {}", v.d[i]);
                for j in 0..2 {
                    let e = |si: f64, sj: f64| {
                        let mut q = p;
                        q[i] += si * h;
                        q[j] += sj * h;
                        at(q)
                    };
                    let fdd =
                        (e(1.0, 1.0) - e(1.0, -1.0) - e(-1.0, 1.0) + e(-1.0, -1.0)) / (4.0 * h * h);
                    assert!(
                        (fdd - v.h[i][j]).abs() < 1e-5 * (1.0 + fdd.abs()),
                        "h{i}{j}: {fdd} vs {}",
                        v.h[i][j]
                    );
                }
            }
            assert!((v.h[0][1] - v.h[1][0]).abs() < 1e-14, "symmetric");
        }
    }

    /// The centerline position `p(s)` of the frame's kernel on hyper-duals:
    /// its Hessian in `(kx, ky, lambda)` against central differences of the
    /// first-order duals' gradient, straight (the series) and bent (the
    /// closed forms).
    #[test]
    fn the_centerline_hessian_matches_differences_of_its_gradient() {
        use crate::dual::Dual;
        use crate::frame::Node;
        let (s, l) = (0.07, 0.1);
        for q0 in [
            [0.0, 0.0, 1.0],
            [3.0, -2.0, 0.97],
            [15.0, 9.0, 0.9],
            [1e-3, 2e-3, 1.0],
        ] {
            let [kx, ky, la] = HyperDual::<3>::vars(q0);
            let p = Node::new(&[kx, ky, la, HyperDual::cst(0.1)], s, l).p;
            let grad = |q: [f64; 3]| {
                let [a, b, c] = Dual::<3>::vars(q);
                Node::new(&[a, b, c, Dual::cst(0.1)], s, l).p.map(|x| x.d)
            };
            let h = 1e-6;
            for j in 0..3 {
                let (mut up, mut dn) = (q0, q0);
                up[j] += h;
                dn[j] -= h;
                let (gu, gd) = (grad(up), grad(dn));
                for c in 0..3 {
                    for i in 0..3 {
                        let fd = (gu[c][i] - gd[c][i]) / (2.0 * h);
                        let ad = p[c].h[i][j];
                        assert!(
                            (fd - ad).abs() < 1e-6 * (1e-4 + fd.abs()),
                            "q {q0:?} p[{c}] d2/d{i}d{j}: {fd} vs {ad}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn a_first_order_chain_marks_the_hessian_unknown() {
        let x = HyperDual::<1>::var(0.5, 0);
        let y = x.chain(0.25, 1.0);
        assert_eq!(y.d[0], 1.0);
        assert!(y.h[0][0].is_nan());
    }
}

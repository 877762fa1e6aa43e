//! The centerline frame of the deformed cylinder (seed 000 eq. 4), in the
//! form of spec section 2 that is exact and smooth through `kappa = 0`.
//!
//! `R(s) = Rz(alpha(s)) R_pcc(s)`, `p(s) = Rz(alpha(s)) p_pcc(s)`, with
//! `R_pcc = exp([w]x)` for the rotation vector `w(s) = lambda s (-ky, kx, 0)`
//! (angle `th = kappa lambda s`) and
//! `p_pcc = lambda s (B(th) wy, -B(th) wx, A(th))`, where
//! `A = sin(th)/th`, `B = (1 - cos th)/th^2` are evaluated as functions of
//! `th^2` (series near 0), so values and derivatives are smooth at `kappa = 0`.
//!
//! The kernels are generic over [`Real`]: on `f64` they give values, on
//! [`Dual`](crate::dual::Dual) numbers exact derivatives with respect to the state.

use crate::real::Real;
use crate::state::State;
use nalgebra::{Isometry3, Matrix3, Matrix4, Rotation3, Translation3, UnitQuaternion, Vector3};

/// `A(u) = sin(sqrt u)/sqrt u`, `B(u) = (1 - cos sqrt u)/u` and their
/// derivatives `dA/du`, `dB/du` (u = th^2 >= 0): `(A, dA, B, dB)`. Series
/// below `u = 1e-2`, where the closed forms lose digits to cancellation.
#[inline]
pub fn rodrigues_coefficients(u: f64) -> (f64, f64, f64, f64) {
    if u < 1e-2 {
        let a = 1.0 - u / 6.0 * (1.0 - u / 20.0 * (1.0 - u / 42.0 * (1.0 - u / 72.0)));
        let da = -1.0 / 6.0 + u / 60.0 - u * u / 1680.0 + u * u * u / 90720.0;
        let b = 0.5 * (1.0 - u / 12.0 * (1.0 - u / 30.0 * (1.0 - u / 56.0 * (1.0 - u / 90.0))));
        let db = -1.0 / 24.0 + u / 360.0 - u * u / 13440.0 + u * u * u / 907200.0;
        (a, da, b, db)
    } else {
        let th = crate::math::sqrt(u);
        let (s, c) = crate::math::sin_cos(th);
        // one division: 1/th = th/u
        let inv_u = 1.0 / u;
        let inv_th = th * inv_u;
        (
            s * inv_th,
            (th * c - s) * (0.5 * inv_u * inv_th),
            (1.0 - c) * inv_u,
            (th * s - 2.0 * (1.0 - c)) * (0.5 * inv_u * inv_u),
        )
    }
}

/// The second derivatives `(d2A/du2, d2B/du2)` of
/// [`rodrigues_coefficients`]' `A` and `B`, for scalars that carry them
/// ([`Real::SECOND_ORDER`]): series below `u = 0.5` (six terms; the
/// closed forms, `(3 sin t - 3 t cos t - t^2 sin t) / (4 t^5)` and
/// `(t^2 cos t - 5 t sin t + 8 (1 - cos t)) / (4 t^6)` with `t = sqrt u`,
/// cancel there).
#[inline]
pub fn rodrigues_second(u: f64) -> (f64, f64) {
    if u < 0.5 {
        let dda = 1.0 / 60.0 - u / 840.0 + u * u / 30240.0 - u * u * u / 1995840.0
            + u * u * u * u / 207567360.0
            - u * u * u * u * u / 31135104000.0;
        let ddb = 1.0 / 360.0 - u / 6720.0 + u * u / 302400.0 - u * u * u / 23950080.0
            + u * u * u * u / 2905943040.0
            - u * u * u * u * u / 498161664000.0;
        (dda, ddb)
    } else {
        let t = crate::math::sqrt(u);
        let (s, c) = crate::math::sin_cos(t);
        let t5 = u * u * t;
        (
            (3.0 * s - 3.0 * t * c - u * s) / (4.0 * t5),
            (u * c - 5.0 * t * s + 8.0 * (1.0 - c)) / (4.0 * t5 * t),
        )
    }
}

/// `(A(u), B(u))` of [`rodrigues_coefficients`] as scalars of `T`: with
/// their derivatives on duals, and their second derivatives too on
/// scalars that carry them ([`Real::SECOND_ORDER`]).
#[inline]
pub fn rodrigues_ab<T: Real>(u: T) -> (T, T) {
    let (av, dav, bv, dbv) = rodrigues_coefficients(u.value());
    if T::SECOND_ORDER {
        let (dda, ddb) = rodrigues_second(u.value());
        (u.chain2(av, dav, dda), u.chain2(bv, dbv, ddb))
    } else {
        (u.chain(av, dav), u.chain(bv, dbv))
    }
}

/// `A(u) = sin(sqrt u)/sqrt u` and `dA/du`.
#[inline]
pub fn sinc_a(u: f64) -> (f64, f64) {
    let (a, da, _, _) = rodrigues_coefficients(u);
    (a, da)
}

/// `B(u) = (1 - cos sqrt u)/u` and `dB/du`.
#[inline]
pub fn cosc_b(u: f64) -> (f64, f64) {
    let (_, _, b, db) = rodrigues_coefficients(u);
    (b, db)
}

/// The pieces of the frame at material coordinate `s` that every path and
/// the centerline share, before the twist `Rz(alpha(s))` is applied.
#[derive(Clone, Copy, Debug)]
pub struct Node<T> {
    /// Rotation vector `w = lambda s (-ky, kx)` (its z-component is 0).
    pub w: [T; 2],
    /// `omega = dw/ds = lambda (-ky, kx)`.
    pub omega: [T; 2],
    /// `A(th)`.
    pub a: T,
    /// `B(th)`.
    pub b: T,
    /// `R_pcc e3`: the centerline tangent direction.
    pub tangent: [T; 3],
    /// `p_pcc(s)` (m).
    pub p: [T; 3],
    /// Centerline stretch `lambda`.
    pub lambda: T,
    /// Twist rate `alpha_max / l_cyl` (rad/m).
    pub twist_rate: T,
    /// Twist `alpha(s) = alpha_max s / l_cyl` (rad), eq. 3.
    pub twist: T,
}

impl<T: Real> Node<T> {
    /// The shared terms at `s` (m) for state `q = [kx, ky, lambda, alpha_max]`.
    #[inline]
    pub fn new(q: &[T; 4], s: f64, l_cyl: f64) -> Self {
        let [kx, ky, lambda, alpha] = *q;
        let omega = [-(ky * lambda), kx * lambda];
        let w = [omega[0] * s, omega[1] * s];
        let th2 = w[0] * w[0] + w[1] * w[1];
        let (a, b) = rodrigues_ab(th2);
        let tangent = [a * w[1], -(a * w[0]), T::cst(1.0) - b * th2];
        let ls = lambda * s;
        let p = [ls * b * w[1], -(ls * b * w[0]), ls * a];
        let twist_rate = alpha / l_cyl;
        Self {
            w,
            omega,
            a,
            b,
            tangent,
            p,
            lambda,
            twist_rate,
            twist: twist_rate * s,
        }
    }

    /// `R_pcc v` for a vector `v = (vx, vy, 0)` in the cross-section plane.
    #[inline]
    pub fn rotate_planar(&self, v: [f64; 2]) -> [T; 3] {
        // w x v has only a z-component c; w x (w x v) = (wy c, -wx c, 0)
        let c = self.w[0] * v[1] - self.w[1] * v[0];
        [
            self.b * self.w[1] * c + v[0],
            -(self.b * self.w[0] * c) + v[1],
            self.a * c,
        ]
    }

    /// `|dr/ds|` of the path point `r(s) = p(s) + R(s) rho(s)` (spec section
    /// 3), where `rho = (r cos psi, r sin psi, 0)` and `drho = d rho / ds`.
    ///
    /// In the frame rotated back by `Rz(alpha(s))` (norms do not change):
    /// `v = a' e3 x (p_pcc + R_pcc rho) + lambda R_pcc e3 + omega x (R_pcc rho)
    /// + R_pcc drho`, with `a' = alpha_max / l_cyl`.
    #[inline]
    pub fn path_speed(&self, rho: [f64; 2], drho: [f64; 2]) -> T {
        let r = self.rotate_planar(rho);
        let dr = self.rotate_planar(drho);
        let u = [self.p[0] + r[0], self.p[1] + r[1]];
        let [ox, oy] = self.omega;
        let vx = -(self.twist_rate * u[1]) + self.lambda * self.tangent[0] + oy * r[2] + dr[0];
        let vy = self.twist_rate * u[0] + self.lambda * self.tangent[1] - ox * r[2] + dr[1];
        let vz = self.lambda * self.tangent[2] + ox * r[1] - oy * r[0] + dr[2];
        (vx * vx + vy * vy + vz * vz).sqrt()
    }

    /// The affine map `(rho, drho) -> v` behind [`Node::path_speed`], shared by
    /// every path at this node: `v = c + A rho + P drho`, where `P` holds the
    /// first two columns of `R_pcc`, `A = a' [e3]x P + [omega]x P` and
    /// `c = a' e3 x p_pcc + lambda R_pcc e3`.
    #[inline]
    pub fn path_map(&self) -> PathMap<T> {
        let [w0, w1] = self.w;
        let (a, b) = (self.a, self.b);
        let bw01 = b * w0 * w1;
        let p = [
            [T::cst(1.0) - b * w1 * w1, bw01],
            [bw01, T::cst(1.0) - b * w0 * w0],
            [-(a * w1), a * w0],
        ];
        let tr = self.twist_rate;
        let [o0, o1] = self.omega;
        let mut am = [[T::cst(0.0); 2]; 3];
        for j in 0..2 {
            am[0][j] = o1 * p[2][j] - tr * p[1][j];
            am[1][j] = tr * p[0][j] - o0 * p[2][j];
            am[2][j] = o0 * p[1][j] - o1 * p[0][j];
        }
        let l = self.lambda;
        let c = [
            l * self.tangent[0] - tr * self.p[1],
            l * self.tangent[1] + tr * self.p[0],
            l * self.tangent[2],
        ];
        PathMap { c, a: am, p }
    }

    /// The centerline point `p(s) = Rz(alpha(s)) p_pcc(s)` in frame 1 (m).
    #[inline]
    pub fn position(&self) -> [T; 3] {
        let (s, c) = self.twist.sin_cos();
        [
            c * self.p[0] - s * self.p[1],
            s * self.p[0] + c * self.p[1],
            self.p[2],
        ]
    }
}

/// The affine map from a path's in-plane offset and its rate to the path's
/// velocity `dr/ds` (rotated back by `Rz(alpha(s))`), see [`Node::path_map`].
#[derive(Clone, Copy, Debug)]
pub struct PathMap<T> {
    /// Constant part `c` (-).
    pub c: [T; 3],
    /// `A` (1/m), applied to `rho`.
    pub a: [[T; 2]; 3],
    /// `P` (-), applied to `drho`.
    pub p: [[T; 2]; 3],
}

impl<T: Real> PathMap<T> {
    /// `|dr/ds|` for offset `rho` (m) and rate `drho` (-); equal to
    /// [`Node::path_speed`] up to rounding.
    #[inline]
    pub fn speed(&self, rho: [f64; 2], drho: [f64; 2]) -> T {
        let mut v = self.c;
        for (i, vi) in v.iter_mut().enumerate() {
            *vi = *vi + self.a[i][0] * rho[0] + self.a[i][1] * rho[1];
        }
        if drho[0] != 0.0 || drho[1] != 0.0 {
            for (i, vi) in v.iter_mut().enumerate() {
                *vi = *vi + self.p[i][0] * drho[0] + self.p[i][1] * drho[1];
            }
        }
        (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
    }
}

/// The rotation `R(s)` and position `p(s)` of the centerline frame at
/// material coordinate `s` (m), in frame 1 (the base of the cylinder).
pub fn centerline(state: &State, s: f64, l_cyl: f64) -> Isometry3<f64> {
    let n = Node::<f64>::new(&state.to_array(), s, l_cyl);
    let [wx, wy] = n.w;
    let th2 = wx * wx + wy * wy;
    // R_pcc = I + A [w]x + B [w]x^2, with w = (wx, wy, 0)
    let r_pcc = Matrix3::new(
        1.0 + n.b * (wx * wx - th2),
        n.b * wx * wy,
        n.a * wy,
        n.b * wx * wy,
        1.0 + n.b * (wy * wy - th2),
        -n.a * wx,
        -n.a * wy,
        n.a * wx,
        1.0 - n.b * th2,
    );
    let rz = Rotation3::from_axis_angle(&Vector3::z_axis(), n.twist);
    let rot = rz * Rotation3::from_matrix_unchecked(r_pcc);
    let p = n.position();
    Isometry3::from_parts(
        Translation3::new(p[0], p[1], p[2]),
        UnitQuaternion::from_rotation_matrix(&rot),
    )
}

/// The homogeneous transform `1T2(s)` of eq. 4 as a 4x4 matrix.
pub fn transform(state: &State, s: f64, l_cyl: f64) -> Matrix4<f64> {
    centerline(state, s, l_cyl).to_homogeneous()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dual::Dual;

    /// The paper's eq. 4, transcribed with `phi = atan2(ky, kx)` (kappa > 0).
    fn paper_eq4(q: &State, s: f64, l: f64) -> Matrix4<f64> {
        let kappa = q.curvature();
        let phi = q.bending_angle();
        let th = kappa * q.lambda * s;
        let a = q.alpha_max * s / l;
        let (cp, sp) = (phi.cos(), phi.sin());
        let (ca, sa) = (a.cos(), a.sin());
        let (cap, sap) = ((a + phi).cos(), (a + phi).sin());
        let (ct, st) = (th.cos(), th.sin());
        let v = ct - 1.0;
        Matrix4::new(
            cp * v * cap + ca,
            cp * v * sap - sa * ct,
            st * cap,
            -v * cap / kappa,
            cp * v * sap + sa,
            -cp * v * cap + ca * ct,
            st * sap,
            -v * sap / kappa,
            -cp * st,
            -sp * st,
            ct,
            st / kappa,
            0.0,
            0.0,
            0.0,
            1.0,
        )
    }

    #[test]
    fn agrees_with_paper_eq4_where_bent() {
        let l = 0.1;
        for &(kx, ky, lam, al) in &[
            (5.0, 0.0, 0.97, 0.0),
            (3.0, -4.0, 0.9, 0.3),
            (-8.0, 2.0, 1.02, -0.7),
            (0.5, 0.5, 1.0, 1.5),
            (0.0, 12.0, 0.95, 0.1),
        ] {
            let q = State::new(kx, ky, lam, al);
            for &s in &[0.01, 0.05, 0.1] {
                let ours = transform(&q, s, l);
                let paper = paper_eq4(&q, s, l);
                let d = (ours - paper).abs().max();
                assert!(d < 1e-12, "{q:?} s={s}: {d}");
            }
        }
    }

    #[test]
    fn path_map_equals_path_speed() {
        for &(kx, ky, lam, al) in &[
            (5.0, -3.0, 0.97, 0.4),
            (0.0, 0.0, 1.0, 0.0),
            (-12.0, 7.0, 0.9, -1.1),
        ] {
            let q = Dual::<4>::vars([kx, ky, lam, al]);
            for &s in &[0.003, 0.05, 0.097] {
                let n = Node::new(&q, s, 0.1);
                let m = n.path_map();
                for &(rho, drho) in &[([0.015, 0.0], [0.0, 0.0]), ([-0.01, 0.011], [0.3, -0.4])] {
                    let a = n.path_speed(rho, drho);
                    let b = m.speed(rho, drho);
                    assert!((a.v - b.v).abs() < 1e-15);
                    for j in 0..4 {
                        assert!((a.d[j] - b.d[j]).abs() < 1e-14);
                    }
                }
            }
        }
    }

    #[test]
    fn series_and_closed_forms_meet() {
        for &u in &[0.009_999, 0.010_001] {
            let (a, da) = sinc_a(u);
            let (b, db) = cosc_b(u);
            let th = u.sqrt();
            assert!((a - th.sin() / th).abs() < 1e-15);
            assert!((b - (1.0 - th.cos()) / u).abs() < 1e-14);
            let h = 1e-7;
            let fa = (sinc_a(u + h).0 - sinc_a(u - h).0) / (2.0 * h);
            let fb = (cosc_b(u + h).0 - cosc_b(u - h).0) / (2.0 * h);
            assert!((da - fa).abs() < 1e-8 && (db - fb).abs() < 1e-8);
        }
    }

    #[test]
    fn smooth_through_straight() {
        // values and state derivatives of the tip position are continuous at kappa = 0
        let l = 0.1;
        let tip = |kx: f64| {
            let q = Dual::<4>::vars([kx, 0.3 * kx, 0.98, 0.2]);
            Node::new(&q, l, l).position()
        };
        let (a, b, c) = (tip(-1e-9), tip(0.0), tip(1e-9));
        for i in 0..3 {
            assert!((a[i].v - c[i].v).abs() < 1e-10);
            for j in 0..4 {
                assert!((a[i].d[j] - b[i].d[j]).abs() < 1e-9);
                assert!((c[i].d[j] - b[i].d[j]).abs() < 1e-9);
            }
        }
        // at kappa = 0 the tip moves by (lambda l)^2/2 per unit curvature, turned by the twist
        assert!((b[0].d[0] - 0.2f64.cos() * 0.98 * 0.98 * l * l / 2.0).abs() < 1e-12);
    }
}

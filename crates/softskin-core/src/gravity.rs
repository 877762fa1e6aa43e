//! The segment's weight in the equilibrium `q = g(q, P)` (feature G), in
//! either of its two forms ([`GravityModel`]):
//!
//! - **lumped** (seed 000 eqs. 15-16, spec section 5): the weight
//!   `W = m g` at the deformed centerline midpoint `p(l_cyl / 2)`, its
//!   moment `p(l_cyl / 2) x W` about frame 1's origin and its force `W`
//!   through the state map (eq. 17);
//! - **distributed** (issue 20): the weight spread uniformly along the
//!   body, `mu = m / l_cyl` per metre of material length, entering as the
//!   generalised force of its virtual work through the centerline
//!   kinematics (spec section 2).
//!
//! The distributed form's generalised force (Gauss-Legendre, the path
//! rule) is `Q = int_0^l_cyl mu g . dp(s)/dq ds`, balanced against the
//! host's elastic energy `K_b l_cyl (kx^2 + ky^2) / 2 + K_a l_cyl (lambda -
//! 1)^2 / 2 + K_t alpha^2 / (2 l_cyl)` (eq. 17's stiffnesses): `kx = Q_kx /
//! (K_b l_cyl)`, `ky = Q_ky / (K_b l_cyl)`, `lambda - 1 = Q_lambda / (K_a
//! l_cyl)` and `alpha_max = l_cyl Q_alpha / K_t` (the twist turns a bent
//! centerline's plane along it, `p(s) = Rz(alpha(s)) p_pcc(s)`). Its
//! Jacobian needs `d2p/dq2`, exact from [`HyperDual`] numbers.
//!
//! Why the second form (issue 20's FEM comparison): a point weight at the
//! midpoint with its moment about the base stands for the bending moment
//! at the base, while a constant-curvature segment takes the mean moment
//! along its length. For an upright column bent by `kappa` the
//! distributed form adds `m g kappa l_cyl^2 / (12 K_b)` of curvature against
//! the lumped form's `m g kappa l_cyl^2 / (8 K_b)`, and its mean axial load
//! is `m g / 2` against `m g`.

#![allow(clippy::needless_range_loop)]

use crate::dual::Dual;
use crate::features::GravityModel;
use crate::frame::rodrigues_ab;
use crate::hyperdual::HyperDual;
use crate::real::Real;
use crate::segment::{cross, Segment};
use crate::state::State;
use nalgebra::{Matrix4, Vector4};

/// Adds the weight's share of `g(q)` (and of `dg/dq` when `dg` is given) in
/// the segment's gravity model under the gravity `gv` (m/s^2, frame 1: the
/// segment's own, or the one a chain's segments below give it); `mid` and
/// `dmid` are the deformed midpoint (m) and its gradient in `q`, which the
/// lumped form uses. Nothing when G is off.
pub(crate) fn add(
    seg: &Segment,
    gv: [f64; 3],
    q: &State,
    mid: [f64; 3],
    dmid: &[[f64; 4]; 3],
    g: &mut Vector4<f64>,
    dg: Option<&mut Matrix4<f64>>,
) {
    let f = seg.features();
    if !f.gravity {
        return;
    }
    match f.gravity_model {
        GravityModel::Lumped => lumped(seg, gv, mid, dmid, g, dg),
        GravityModel::Distributed => distributed(seg, gv, q, g, dg),
    }
}

/// Seed 000 eqs. 15-16: `W = m g` at the deformed midpoint, moment about
/// frame 1's origin.
fn lumped(
    seg: &Segment,
    gv: [f64; 3],
    mid: [f64; 3],
    dmid: &[[f64; 4]; 3],
    g: &mut Vector4<f64>,
    dg: Option<&mut Matrix4<f64>>,
) {
    let m = seg.body().mass;
    let w = gv.map(|x| m * x);
    let gm = seg.state_map(cross(mid, w), w);
    for i in 0..4 {
        g[i] += gm[i];
    }
    if let Some(dg) = dg {
        for j in 0..4 {
            let dm = cross([dmid[0][j], dmid[1][j], dmid[2][j]], w);
            let col = seg.state_map(dm, [0.0; 3]);
            for i in 0..4 {
                dg[(i, j)] += col[i];
            }
        }
    }
}

/// Gauss-Legendre nodes of the distributed weight's integral: the work
/// density is analytic in `s` (sines of at most the bend and twist
/// angles), and 8 nodes integrate it to ~1e-9 up to a 2 rad bend (the
/// path lengths' 16 serve an integrand with a square root).
pub const WEIGHT_NODES: usize = 8;

/// The rule on `[0, l]` (m): `(s_i, w_i)` (m, m).
pub(crate) fn weight_rule(l: f64) -> [[f64; 2]; WEIGHT_NODES] {
    let (x, w) = crate::quadrature::gauss_legendre::<WEIGHT_NODES>();
    let half = 0.5 * l;
    let mut out = [[0.0; 2]; WEIGHT_NODES];
    for i in 0..WEIGHT_NODES {
        out[i] = [half * (x[i] + 1.0), half * w[i]];
    }
    out
}

/// `g . p(s)` (m^2/s^2) for the centerline point at material coordinate
/// `s` (m) of a segment of length `l` (m) in state `q`, gravity `gv`
/// (m/s^2, frame 1): spec section 2's `p(s) = Rz(alpha s / l) p_pcc(s)`,
/// `p_pcc = (lambda^2 s^2 B(u) kx, lambda^2 s^2 B(u) ky, lambda s A(u))`,
/// `u = lambda^2 s^2 (kx^2 + ky^2)`, in the compact form
/// `lambda^2 s^2 B(u) (kx a + ky b) + g_z lambda s A(u)` with `a = g_x cos
/// th + g_y sin th`, `b = g_y cos th - g_x sin th`, `th = alpha s / l`.
/// Generic: on duals its gradient, on hyper-duals its Hessian too.
pub fn work_density<T: Real>(q: &[T; 4], s: f64, l: f64, gv: [f64; 3]) -> T {
    let [kx, ky, la, alpha] = *q;
    let ls = la * s;
    let c = ls * ls;
    let u = c * (kx * kx + ky * ky);
    let (a, b) = rodrigues_ab(u);
    let axial = ls * a * gv[2];
    if gv[0] == 0.0 && gv[1] == 0.0 {
        return axial;
    }
    let (sn, cs) = (alpha * (s / l)).sin_cos();
    let ga = cs * gv[0] + sn * gv[1];
    let gb = cs * gv[1] - sn * gv[0];
    c * b * (kx * ga + ky * gb) + axial
}

/// The generalised force of the distributed weight, `Q_j = sum_i w_i mu
/// d(g . p(s_i))/dq_j` over the state `(kx, ky, lambda, alpha_max)` (N m,
/// N m, N m, N m per rad: the virtual work per unit of each component),
/// and (with `hessian`) its Jacobian `dQ_j/dq_k = sum_i w_i mu d2(g .
/// p(s_i))/dq_j dq_k` ([`work_density`]).
pub fn generalised_force(seg: &Segment, q: &State, hessian: bool) -> ([f64; 4], [[f64; 4]; 4]) {
    generalised_force_under(seg, seg.gravity(), q, hessian)
}

/// [`generalised_force`] under the gravity `gv` (m/s^2, frame 1) in place
/// of the segment's own.
fn generalised_force_under(
    seg: &Segment,
    gv: [f64; 3],
    q: &State,
    hessian: bool,
) -> ([f64; 4], [[f64; 4]; 4]) {
    // upright or hanging the work does not depend on the twist, and three
    // directions are cheaper than four
    let upright = gv[0] == 0.0 && gv[1] == 0.0;
    let three = |a: f64| [q.kx, q.ky, q.lambda, a];
    let mut force = [0.0; 4];
    let mut jac = [[0.0; 4]; 4];
    match (hessian, upright) {
        (true, true) => integrate(
            seg,
            gv,
            seeded::<HyperDual<3>, 3>(three(q.alpha_max)),
            |phi, w| accumulate(&mut force, Some(&mut jac), &phi.d, Some(&phi.h), w),
        ),
        (true, false) => integrate(seg, gv, HyperDual::<4>::vars(q.to_array()), |phi, w| {
            accumulate(&mut force, Some(&mut jac), &phi.d, Some(&phi.h), w)
        }),
        (false, true) => integrate(
            seg,
            gv,
            seeded::<Dual<3>, 3>(three(q.alpha_max)),
            |phi, w| accumulate::<3>(&mut force, None, &phi.d, None, w),
        ),
        (false, false) => integrate(seg, gv, Dual::<4>::vars(q.to_array()), |phi, w| {
            accumulate::<4>(&mut force, None, &phi.d, None, w)
        }),
    }
    (force, jac)
}

/// A scalar type with `K` seed directions, for [`seeded`].
trait Seeds<const K: usize>: Real {
    fn seed(v: f64, i: usize) -> Self;
}
impl<const K: usize> Seeds<K> for Dual<K> {
    fn seed(v: f64, i: usize) -> Self {
        Dual::var(v, i)
    }
}
impl<const K: usize> Seeds<K> for HyperDual<K> {
    fn seed(v: f64, i: usize) -> Self {
        HyperDual::var(v, i)
    }
}

/// `q` with its first `K` components seeded, the rest constants.
fn seeded<T: Seeds<K>, const K: usize>(q: [f64; 4]) -> [T; 4] {
    core::array::from_fn(|i| {
        if i < K {
            T::seed(q[i], i)
        } else {
            T::cst(q[i])
        }
    })
}

/// Calls `f(work density, weight mu w_i)` at each node of the weight's rule.
fn integrate<T: Real>(seg: &Segment, gv: [f64; 3], q: [T; 4], mut f: impl FnMut(T, f64)) {
    let body = seg.body();
    let (l, mu) = (body.length, body.mass / body.length);
    for [s, w] in seg.weight_rule() {
        f(work_density(&q, *s, l, gv), w * mu);
    }
}

/// `force += w d` and `jac += w h` over the first `K` directions.
fn accumulate<const K: usize>(
    force: &mut [f64; 4],
    jac: Option<&mut [[f64; 4]; 4]>,
    d: &[f64; K],
    h: Option<&[[f64; K]; K]>,
    w: f64,
) {
    for j in 0..K {
        force[j] += w * d[j];
    }
    if let (Some(jac), Some(h)) = (jac, h) {
        for j in 0..K {
            for k in 0..K {
                jac[j][k] += w * h[j][k];
            }
        }
    }
}

/// The distributed weight in the state map (eq. 17, [`Segment::state_map`]
/// with its pinning): the generalised force as the resultants it stands
/// for, `M = (-Q_ky / l, Q_kx / l, Q_alpha)` and `F . e3 = Q_lambda / l`,
/// so that `kx = Q_kx / (K_b l)`, `ky = Q_ky / (K_b l)`, `lambda - 1 =
/// Q_lambda / (K_a l)` and `alpha_max = l Q_alpha / K_t` (the module's
/// docs).
/// A generalised force `f` over the state (N m per unit of each
/// component, [`generalised_force`]) as its share of `g(q)`: the state
/// map's pinning rule `M = (-f_ky / l, f_kx / l, f_alpha)`, `F . e3 =
/// f_lambda / l` ([`Segment::state_map`]). The distributed weight's, and
/// the virtual work of a chain's loads ([`crate::chain`]).
pub(crate) fn as_resultant(seg: &Segment, f: [f64; 4]) -> [f64; 4] {
    let l = seg.body().length;
    seg.state_map([-f[1] / l, f[0] / l, f[3]], [0.0, 0.0, f[2] / l])
}

fn distributed(
    seg: &Segment,
    gv: [f64; 3],
    q: &State,
    g: &mut Vector4<f64>,
    dg: Option<&mut Matrix4<f64>>,
) {
    let (force, jac) = generalised_force_under(seg, gv, q, dg.is_some());
    let as_resultant = |f: [f64; 4]| as_resultant(seg, f);
    let gq = as_resultant(force);
    for j in 0..4 {
        g[j] += gq[j];
    }
    if let Some(dg) = dg {
        for c in 0..4 {
            let col = as_resultant([jac[0][c], jac[1][c], jac[2][c], jac[3][c]]);
            for j in 0..4 {
                dg[(j, c)] += col[j];
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frame::Node;

    /// The compact work density against `g . p(s)` from the frame's own
    /// kernel ([`Node::position`]) on hyper-duals: value, gradient and
    /// Hessian, in three mounts and bent, twisted states.
    #[test]
    fn the_work_density_is_g_dot_the_frame_position() {
        let l = 0.1;
        for gv in [[0.0, 0.0, -9.81], [-9.81, 2.0, 0.5], [0.0, 9.81, 0.0]] {
            for q in [
                [0.0, 0.0, 1.0, 0.0],
                [6.0, -4.0, 0.95, 0.4],
                [-18.0, 9.0, 0.9, -1.2],
            ] {
                for s in [0.013, 0.05, 0.1] {
                    let qh = HyperDual::<4>::vars(q);
                    let p = Node::new(&qh, s, l).position();
                    let want = p[0] * gv[0] + p[1] * gv[1] + p[2] * gv[2];
                    let got = work_density(&qh, s, l, gv);
                    let tol = 1e-12 * (1.0 + want.v.abs());
                    assert!((got.v - want.v).abs() < tol, "{gv:?} {q:?} {s}");
                    for j in 0..4 {
                        assert!((got.d[j] - want.d[j]).abs() < tol, "d{j} {gv:?} {q:?} {s}");
                        for k in 0..4 {
                            assert!(
                                (got.h[j][k] - want.h[j][k]).abs()
                                    < 1e-10 * (1.0 + want.h[j][k].abs()),
                                "h{j}{k} {gv:?} {q:?} {s}: {} vs {}",
                                got.h[j][k],
                                want.h[j][k]
                            );
                        }
                    }
                }
            }
        }
    }

    /// 8 nodes against 16 on a 2 rad, twisted bend in a slanted mount.
    #[test]
    fn eight_nodes_integrate_the_weight() {
        let (l, gv) = (0.1, [-5.0, 3.0, -7.0]);
        let q = Dual::<4>::vars([17.0, -8.0, 0.92, 1.1]);
        let coarse = weight_rule(l)
            .iter()
            .fold(0.0, |a, [s, w]| a + w * work_density(&q, *s, l, gv).d[0]);
        let (x, w) = crate::quadrature::gauss_legendre::<16>();
        let fine = (0..16).fold(0.0, |a, i| {
            a + 0.5 * l * w[i] * work_density(&q, 0.5 * l * (x[i] + 1.0), l, gv).d[0]
        });
        assert!(
            (coarse - fine).abs() < 1e-9 * fine.abs(),
            "{coarse} vs {fine}"
        );
    }
}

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
use crate::frame::Node;
use crate::hyperdual::HyperDual;
use crate::quadrature::NODES;
use crate::segment::{cross, Segment};
use crate::state::State;
use nalgebra::{Matrix4, Vector4};

/// Adds the weight's share of `g(q)` (and of `dg/dq` when `dg` is given) in
/// the segment's gravity model; `mid` and `dmid` are the deformed midpoint
/// (m) and its gradient in `q`, which the lumped form uses. Nothing when G
/// is off.
pub(crate) fn add(
    seg: &Segment,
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
        GravityModel::Lumped => lumped(seg, mid, dmid, g, dg),
        GravityModel::Distributed => distributed(seg, q, g, dg),
    }
}

/// Seed 000 eqs. 15-16: `W = m g` at the deformed midpoint, moment about
/// frame 1's origin.
fn lumped(
    seg: &Segment,
    mid: [f64; 3],
    dmid: &[[f64; 4]; 3],
    g: &mut Vector4<f64>,
    dg: Option<&mut Matrix4<f64>>,
) {
    let m = seg.body().mass;
    let w = seg.gravity().map(|x| m * x);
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

/// The generalised force of the distributed weight, `Q_j = sum_i w_i mu
/// g . dp(s_i)/dq_j` over the state `(kx, ky, lambda, alpha_max)` (N m,
/// N m, N m, N m per rad: the virtual work per unit of each component),
/// and (with `hessian`) its Jacobian `dQ_j/dq_k = sum_i w_i mu g .
/// d2p(s_i)/dq_j dq_k`.
pub fn generalised_force(seg: &Segment, q: &State, hessian: bool) -> ([f64; 4], [[f64; 4]; 4]) {
    let body = seg.body();
    let l = body.length;
    let mu = body.mass / l;
    let gv = seg.gravity();
    let (nodes, weights) = seg.quadrature();
    let mut force = [0.0; 4];
    let mut jac = [[0.0; 4]; 4];
    if hessian {
        let qh = HyperDual::<4>::vars(q.to_array());
        for i in 0..NODES {
            let p = Node::new(&qh, nodes[i], l).position();
            let w = weights[i] * mu;
            for c in 0..3 {
                for j in 0..4 {
                    force[j] += w * gv[c] * p[c].d[j];
                    for k in 0..4 {
                        jac[j][k] += w * gv[c] * p[c].h[j][k];
                    }
                }
            }
        }
    } else {
        let qd = Dual::<4>::vars(q.to_array());
        for i in 0..NODES {
            let p = Node::new(&qd, nodes[i], l).position();
            let w = weights[i] * mu;
            for c in 0..3 {
                for j in 0..4 {
                    force[j] += w * gv[c] * p[c].d[j];
                }
            }
        }
    }
    (force, jac)
}

/// The distributed weight in the state map: `Q / (K l_cyl)` per free
/// component (the module's docs).
fn distributed(seg: &Segment, q: &State, g: &mut Vector4<f64>, dg: Option<&mut Matrix4<f64>>) {
    let (force, jac) = generalised_force(seg, q, dg.is_some());
    let k = seg.stiffness();
    let l = seg.body().length;
    let free = seg.features().free();
    let scale = [
        1.0 / (k.bending * l),
        1.0 / (k.bending * l),
        if free[2] { 1.0 / (k.axial * l) } else { 0.0 },
        if free[3] { l / k.torsional } else { 0.0 },
    ];
    for j in 0..4 {
        g[j] += force[j] * scale[j];
    }
    if let Some(dg) = dg {
        for j in 0..4 {
            for c in 0..4 {
                dg[(j, c)] += jac[j][c] * scale[j];
            }
        }
    }
}

//! From a state to the forces the skin and gravity put on the body, and back
//! to the state they demand: the map `g(q, P)` of eqs. 13-17 (spec sections
//! 3-5), with its exact Jacobian.

use crate::dual::Dual;
use crate::frame::Node;
use crate::interface::split_from;
use crate::quadrature::NODES;
use crate::real::Real;
use crate::segment::{cross, Segment, MAX_PATHS};
use crate::sensor::SensorMemory;
use crate::state::State;
use nalgebra::{Matrix4, Vector4};

/// What one path does at a given state and pressure.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct PathState {
    /// Deformed path length `l_k` (m), eq. 13a.
    pub path_length: f64,
    /// Component (actuator/sensor) length `l_x = l_k - l_int` (m), eq. 14;
    /// the measured sensor length.
    pub component_length: f64,
    /// Path tension `T_k = F_a + F_s` (N), eq. 6.
    pub tension: f64,
    /// Actuator tension `F_a` (N), eq. 10.
    pub actuator_tension: f64,
    /// Sensor tension `F_s` (N), eq. 12 (0 without feature F).
    pub sensor_tension: f64,
    /// `dT_k / dl_k` through the interface (N/m).
    pub dt_dlk: f64,
    /// `dl_x / dl_k` (-).
    pub dlx_dlk: f64,
    /// `dT_k / dP_k` at fixed path length (N/Pa).
    pub dt_dp: f64,
    /// `dT_k / dl_k` on the other side of the actuator's slack/taut kink
    /// (the clamp at zero force of eq. 10): with the actuator's polynomial
    /// slope added when it is slack, removed when it pulls. Equal to
    /// `dt_dlk` for a path without a pressurised actuator. The mechanics
    /// solve uses it where a Newton step crosses the kink.
    pub dt_dlk_other: f64,
    /// Eq. 10's force polynomial at the component length (N), held at the
    /// vertex below the physical branch: the actuator pulls where it is
    /// `> 0` (its slack/taut kink is at 0); 0 without a pressurised actuator.
    pub force_polynomial: f64,
    /// `d force_polynomial / dl_x` (N/m); 0 below the branch.
    pub force_polynomial_slope: f64,
    /// The pressure of the path's actuator (Pa), 0 without one.
    pub pressure: f64,
    /// False when the actuator's length left the fitted law's physical branch.
    pub actuator_on_branch: bool,
    /// False when the sensor is stretched past the range its law was fitted on.
    pub sensor_in_range: bool,
}

/// `g(q, P)`, the path states, and (optionally) `dg/dq` and `dl_k/dq`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Evaluation {
    /// The state demanded by the resultants, `g(q, P)` (eq. 17).
    pub g: Vector4<f64>,
    /// `dg/dq` (zero when not requested).
    pub dg_dq: Matrix4<f64>,
    /// Per path; entries past `n_paths` are default.
    pub paths: [PathState; MAX_PATHS],
    /// `dl_k/dq` per path (zero when not requested).
    pub dl_dq: [[f64; 4]; MAX_PATHS],
    /// The deformed centerline midpoint `p(l_cyl/2)` in frame 1 (m).
    pub midpoint: [f64; 3],
    /// True when every interface split converged.
    pub splits_converged: bool,
}

/// Path lengths (eq. 13a, Gauss-Legendre) and the centerline midpoint for
/// state `q`, generic over the scalar (values or duals).
pub fn path_lengths<T: Real>(seg: &Segment, q: &[T; 4]) -> ([T; MAX_PATHS], [T; 3]) {
    let l = seg.body().length;
    let (nodes, weights) = seg.quadrature();
    let mut lengths = [T::cst(0.0); MAX_PATHS];
    for i in 0..NODES {
        let map = Node::new(q, nodes[i], l).path_map();
        for (k, len) in lengths.iter_mut().enumerate().take(seg.n_paths()) {
            let c = seg.cache(k);
            *len = *len + map.speed(c.rho[i], c.drho[i]) * weights[i];
        }
    }
    let mid = Node::new(q, 0.5 * l, l).position();
    (lengths, mid)
}

/// Path lengths (eq. 13a) and their gradients `dl_k/dq`, with the centerline
/// midpoint and its gradient: the values and derivatives of
/// [`path_lengths`] on `Dual<4>`, to rounding, at about half the cost.
///
/// The frame depends on the state through `omega = lambda (-ky, kx)`
/// (rotation), `lambda` (stretch, at fixed `omega`) and `tau = alpha_max /
/// l_cyl` (twist rate), spec section 2. Only the `omega` dependence is
/// nonlinear: it runs on `Dual<2>`; the velocity `v` of a path point is
/// affine in `lambda` at fixed `omega` (`dv/dlambda = R_pcc e3 + tau e3 x
/// p_pcc / lambda`, the same for every path) and in `tau` (`dv/dtau = e3 x
/// (p_pcc + R_pcc rho)`); `d|v| = v.dv / |v|`, then the chain rule back to
/// `q`. Falls back to `Dual<4>` where `lambda <= 0`.
#[allow(clippy::type_complexity)]
pub fn path_lengths_with_gradient(
    seg: &Segment,
    q: &[f64; 4],
) -> (
    [f64; MAX_PATHS],
    [[f64; 4]; MAX_PATHS],
    [f64; 3],
    [[f64; 4]; 3],
) {
    let [kx, ky, lambda, _] = *q;
    let l = seg.body().length;
    let mid = Node::new(&Dual::<4>::vars(*q), 0.5 * l, l).position();
    let midpoint = [mid[0].v, mid[1].v, mid[2].v];
    let dmid = [mid[0].d, mid[1].d, mid[2].d];
    let mut lengths = [0.0; MAX_PATHS];
    let mut grads = [[0.0; 4]; MAX_PATHS];
    if !(lambda > 0.0 && lambda.is_finite()) {
        let (lv, _) = path_lengths(seg, &Dual::<4>::vars(*q));
        for k in 0..seg.n_paths() {
            lengths[k] = lv[k].v;
            grads[k] = lv[k].d;
        }
        return (lengths, grads, midpoint, dmid);
    }
    // seeds: d omega_0 / d(ky) = -lambda, d omega_1 / d(kx) = lambda, so
    // that the duals below are d/d omega at fixed lambda and tau
    let qd = [
        Dual::<2> {
            v: kx,
            d: [0.0, 1.0 / lambda],
        },
        Dual::<2> {
            v: ky,
            d: [-1.0 / lambda, 0.0],
        },
        Dual::<2>::cst(lambda),
        Dual::<2>::cst(q[3]),
    ];
    let (nodes, weights) = seg.quadrature();
    // gradients in (omega_0, omega_1, lambda, tau)
    let mut g = [[0.0; 4]; MAX_PATHS];
    let n = seg.n_paths();
    for i in 0..NODES {
        let node = Node::new(&qd, nodes[i], l);
        let map = node.path_map();
        let tau = node.twist_rate.v;
        let p = [node.p[0].v, node.p[1].v];
        // d v / d lambda at fixed omega: R_pcc e3 + tau e3 x p_pcc / lambda
        let v_lambda = [
            node.tangent[0].v - tau * p[1] / lambda,
            node.tangent[1].v + tau * p[0] / lambda,
            node.tangent[2].v,
        ];
        let w = weights[i];
        // the map's rows, unpacked once per node
        let (c0, c1, c2) = (map.c[0], map.c[1], map.c[2]);
        let [a0, a1, a2] = map.a;
        let [p0, p1, p2] = map.p;
        for (k, gk) in g.iter_mut().enumerate().take(n) {
            let c = seg.cache(k);
            let (rho, drho) = (c.rho[i], c.drho[i]);
            let mut v0 = c0 + a0[0] * rho[0] + a0[1] * rho[1];
            let mut v1 = c1 + a1[0] * rho[0] + a1[1] * rho[1];
            let mut v2 = c2 + a2[0] * rho[0] + a2[1] * rho[1];
            if drho[0] != 0.0 || drho[1] != 0.0 {
                v0 = v0 + p0[0] * drho[0] + p0[1] * drho[1];
                v1 = v1 + p1[0] * drho[0] + p1[1] * drho[1];
                v2 = v2 + p2[0] * drho[0] + p2[1] * drho[1];
            }
            let speed = (v0.v * v0.v + v1.v * v1.v + v2.v * v2.v).sqrt();
            lengths[k] += speed * w;
            if speed <= 0.0 {
                continue;
            }
            let ws = w / speed;
            let u = [v0.v * ws, v1.v * ws, v2.v * ws];
            // R_pcc rho: the first two columns of R_pcc (map.p) times rho
            let rr0 = p0[0].v * rho[0] + p0[1].v * rho[1];
            let rr1 = p1[0].v * rho[0] + p1[1].v * rho[1];
            // d v / d omega (duals); d v / d lambda (shared); d v / d tau = e3 x (p_pcc + R_pcc rho)
            gk[0] += u[0] * v0.d[0] + u[1] * v1.d[0] + u[2] * v2.d[0];
            gk[1] += u[0] * v0.d[1] + u[1] * v1.d[1] + u[2] * v2.d[1];
            gk[2] += u[0] * v_lambda[0] + u[1] * v_lambda[1] + u[2] * v_lambda[2];
            gk[3] += u[1] * (p[0] + rr0) - u[0] * (p[1] + rr1);
        }
    }
    // back to q = (kx, ky, lambda, alpha_max): omega = lambda (-ky, kx)
    for k in 0..n {
        let [go0, go1, gl, gt] = g[k];
        grads[k] = [
            lambda * go1,
            -lambda * go0,
            gl - ky * go0 + kx * go1,
            gt / l,
        ];
    }
    (lengths, grads, midpoint, dmid)
}

/// The tension law of path `k` at pressure `p` (Pa): `l -> (T, dT/dl)`.
fn tension_law<'a>(
    seg: &'a Segment,
    k: usize,
    p: f64,
    memory: &SensorMemory,
) -> impl Fn(f64) -> (f64, f64) + 'a {
    let path = seg.path(k);
    let f = seg.features();
    let mem = memory.eps_max[k];
    move |l: f64| {
        let x = Dual::<1>::var(l, 0);
        let mut t = Dual::<1>::cst(0.0);
        if let Some(path) = path {
            if let Some(a) = path.actuator {
                t = t + a.tension(Dual::cst(p), x);
            }
            if let (Some(s), true) = (path.sensor, f.sensor_forces) {
                t = t + s.tension(x, mem, f.sensor_plasticity);
            }
        }
        (t.v, t.d[0])
    }
}

/// The pressure of path `k`'s actuator, or 0.
fn path_pressure(seg: &Segment, k: usize, pressures: &[f64]) -> f64 {
    seg.cache(k)
        .actuator_index
        .and_then(|i| pressures.get(i).copied())
        .unwrap_or(0.0)
}

/// Evaluates `g(q, P)` at state `q` for actuator pressures `pressures` (Pa,
/// one per actuator, in path order) and sensor memory `memory`. With
/// `jacobian`, also `dg/dq` exact to rounding (dual numbers through the path
/// integrals, the chain rule through the interface splits).
///
/// The caller checks the inputs (see [`crate::mechanics::solve`]).
pub fn evaluate(
    seg: &Segment,
    q: &State,
    pressures: &[f64],
    memory: &SensorMemory,
    jacobian: bool,
) -> Evaluation {
    evaluate_near(seg, q, pressures, memory, jacobian, None)
}

/// [`evaluate`], with the interface splits started from a nearby earlier
/// evaluation's component lengths (same pressures), which saves most of
/// their iterations inside a Newton solve. The result does not depend on
/// `near` beyond rounding.
pub fn evaluate_near(
    seg: &Segment,
    q: &State,
    pressures: &[f64],
    memory: &SensorMemory,
    jacobian: bool,
    near: Option<&Evaluation>,
) -> Evaluation {
    evaluate_guided(seg, q, pressures, memory, jacobian, near.map(|e| &e.paths))
}

/// [`evaluate`], with the interface splits started from the path states of
/// a nearby earlier evaluation or equilibrium (at this or other pressures:
/// the guess moves with the path length only, and a guess that is off
/// costs iterations, not accuracy). The result does not depend on `near`
/// beyond rounding.
pub fn evaluate_guided(
    seg: &Segment,
    q: &State,
    pressures: &[f64],
    memory: &SensorMemory,
    jacobian: bool,
    near: Option<&[PathState; MAX_PATHS]>,
) -> Evaluation {
    let n = seg.n_paths();
    let (lk, dl_dq, mid, dmid) = if jacobian {
        path_lengths_with_gradient(seg, &q.to_array())
    } else {
        let (l, m) = path_lengths(seg, &q.to_array());
        (l, [[0.0; 4]; MAX_PATHS], m, [[0.0; 4]; 3])
    };

    let f = seg.features();
    let mut g = Vector4::new(0.0, 0.0, 1.0, 0.0);
    let mut dg = Matrix4::zeros();
    let mut paths = [PathState::default(); MAX_PATHS];
    let mut all_converged = true;
    for k in 0..n {
        let Some(path) = seg.path(k) else { continue };
        let p = path_pressure(seg, k, pressures);
        let k_int = if f.interface {
            path.interface_stiffness
        } else {
            None
        };
        let law = tension_law(seg, k, p, memory);
        // the near split moved to first order in the path length and, at
        // fixed path length, in the pressure (l_k - l_x = T/k_int, eq. 14)
        let guess = near.map(|paths| {
            let n = &paths[k];
            let dp = match k_int {
                Some(ki) => -n.dt_dp / ki * (p - n.pressure),
                None => 0.0,
            };
            n.component_length + n.dlx_dlk * (lk[k] - n.path_length) + dp
        });
        let sp = split_from(lk[k], k_int, &law, guess);
        all_converged &= sp.converged;
        let lx = sp.component_length;
        let (fa, dfa_dp, on_branch) = match path.actuator {
            Some(a) => {
                let t = a.tension(Dual::<1>::var(p, 0), Dual::cst(lx));
                (t.v, t.d[0], p <= 0.0 || a.on_branch(p, lx))
            }
            None => (0.0, 0.0, true),
        };
        // eq. 10's polynomial at l_x and its slope: where the actuator's
        // slack/taut kink lies (held at the vertex below the branch)
        let mut force_polynomial = (0.0, 0.0);
        let dt_dlk_other = match path.actuator {
            Some(a) if p > 0.0 => {
                let poly = a.polynomial(Dual::<1>::cst(p), Dual::var(lx, 0));
                let start = a.branch_start(p);
                force_polynomial = if lx < start {
                    (a.polynomial(p, start), 0.0)
                } else {
                    (poly.v, poly.d[0])
                };
                let slope = poly.d[0].max(0.0);
                let other = if fa > 0.0 {
                    sp.stiffness - slope
                } else {
                    sp.stiffness + slope
                }
                .max(0.0);
                match k_int {
                    Some(k) => other / (1.0 + other / k),
                    None => other,
                }
            }
            _ => sp.dt_dlk,
        };
        let fs = sp.tension - fa;
        let in_range = path.sensor.is_none_or(|s| s.in_fitted_range(lx));
        paths[k] = PathState {
            path_length: lk[k],
            component_length: lx,
            tension: sp.tension,
            actuator_tension: fa,
            sensor_tension: fs,
            dt_dlk: sp.dt_dlk,
            dlx_dlk: sp.dlx_dlk,
            dt_dp: dfa_dp * sp.dlx_dlk,
            dt_dlk_other,
            force_polynomial: force_polynomial.0,
            force_polynomial_slope: force_polynomial.1,
            pressure: p,
            actuator_on_branch: on_branch,
            sensor_in_range: in_range,
        };
        let s = seg.cache(k).per_tension;
        for i in 0..4 {
            g[i] += sp.tension * s[i];
            if jacobian {
                for j in 0..4 {
                    dg[(i, j)] += s[i] * sp.dt_dlk * dl_dq[k][j];
                }
            }
        }
    }
    if f.gravity {
        // W = m g at the deformed midpoint, moment about frame 1's origin (eqs. 15-16)
        let m = seg.body().mass;
        let w = seg.gravity().map(|x| m * x);
        let gm = seg.state_map(cross(mid, w), w);
        for i in 0..4 {
            g[i] += gm[i];
        }
        if jacobian {
            for j in 0..4 {
                let dm = cross([dmid[0][j], dmid[1][j], dmid[2][j]], w);
                let col = seg.state_map(dm, [0.0; 3]);
                for i in 0..4 {
                    dg[(i, j)] += col[i];
                }
            }
        }
    }
    if f.strain_stiffening {
        // the host's law: q + Delta(q) = g(q), i.e. g_eff = g - Delta (host.rs)
        let c = crate::host::correction(seg, q, jacobian);
        for i in 0..4 {
            g[i] -= c.delta[i];
            if jacobian {
                for j in 0..4 {
                    dg[(i, j)] -= c.jacobian[i][j];
                }
            }
        }
    }
    Evaluation {
        g,
        dg_dq: dg,
        paths,
        dl_dq,
        midpoint: mid,
        splits_converged: all_converged,
    }
}

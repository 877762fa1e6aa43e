//! From a state to the forces the skin and gravity put on the body, and back
//! to the state they demand: the map `g(q, P)` of eqs. 13-17 (spec sections
//! 3-5), with its exact Jacobian.

use crate::dual::Dual;
use crate::frame::{rodrigues_coefficients, Node};
use crate::interface::{split, split_trusting};
use crate::quadrature::NODES;
use crate::real::Real;
use crate::segment::{Segment, MAX_PATHS};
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
    /// Its derivatives with respect to the state, when requested.
    pub jacobian: Option<StateJacobian>,
    /// Per path; entries past `n_paths` are default.
    pub paths: [PathState; MAX_PATHS],
    /// The deformed centerline midpoint `p(l_cyl/2)` in frame 1 (m).
    pub midpoint: [f64; 3],
    /// True when every interface split converged.
    pub splits_converged: bool,
}

/// The derivatives of an [`Evaluation`] with respect to the state
/// `q = (kx, ky, lambda, alpha_max)`, exact to rounding.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StateJacobian {
    /// `dg/dq` (state units per state unit).
    pub dg_dq: Matrix4<f64>,
    /// `dl_k/dq` per path (m per state unit); entries past `n_paths` zero.
    pub dl_dq: [[f64; 4]; MAX_PATHS],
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
            let rho = [c.rho[0][i], c.rho[1][i]];
            let drho = [c.drho[0][i], c.drho[1][i]];
            *len = *len + map.speed(rho, drho) * weights[i];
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
/// nonlinear: its derivatives are carried in two lanes beside the value,
/// over all nodes at once (struct of arrays); the velocity `v` of a path point is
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
    let lanes = NodeLanes::new(seg, q);
    // gradients in (omega_0, omega_1, lambda, tau)
    let mut g = [[0.0; 4]; MAX_PATHS];
    let n = seg.n_paths();
    for k in 0..n {
        let c = seg.cache(k);
        let (len, gk) = if c.helical {
            lanes.path::<true>(&c.rho, &c.drho)
        } else {
            lanes.path::<false>(&c.rho, &c.drho)
        };
        lengths[k] = len;
        g[k] = gk;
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

/// The per-node data of [`path_lengths_with_gradient`], struct of arrays
/// over the quadrature nodes (so that the per-path loop over the nodes
/// vectorises): the affine map `v = c + A rho + P drho` of
/// [`Node::path_map`] in three lanes (value, `d/d omega_0`, `d/d omega_1`),
/// `dv/dlambda` at fixed `omega` (shared by every path), `p_pcc`'s
/// in-plane part and the weights.
struct NodeLanes {
    /// `m[lane][row][col][i]`: columns `c` (-), `A e1`, `A e2` (1/m), `P e1`,
    /// `P e2` (-); lanes 1 and 2 are their derivatives in `omega` (m).
    m: [[[[f64; NODES]; 5]; 3]; 3],
    /// `dv/dlambda = R_pcc e3 + tau e3 x p_pcc / lambda` (-), by row.
    v_lambda: [[f64; NODES]; 3],
    /// `p_pcc`'s first two components (m).
    p: [[f64; NODES]; 2],
    /// The quadrature weights (m).
    w: [f64; NODES],
}

impl NodeLanes {
    /// The lanes at every node for state `q = [kx, ky, lambda, alpha_max]`
    /// with `lambda > 0`. The derivatives in `omega = lambda (-ky, kx)` (at
    /// fixed `lambda` and `tau`) are the product rule written out over the
    /// terms of [`Node::new`] and [`Node::path_map`] (spec section 2):
    /// with `w = omega s`, `d w_k / d omega_j = s delta_jk`, and `A`, `B`
    /// functions of `th^2 = |w|^2`, `dA/d omega_j = 2 s A'(th^2) w_j`
    /// (likewise `B`).
    #[inline]
    fn new(seg: &Segment, q: &[f64; 4]) -> Self {
        let l = seg.body().length;
        let (nodes, weights) = seg.quadrature();
        let [kx, ky, lambda, alpha] = *q;
        let (o0, o1) = (-(ky * lambda), kx * lambda);
        let tr = alpha / l;
        // A, B and their th^2-derivatives times 2 s, per node (libm calls)
        let mut ab = [[0.0; NODES]; 4];
        for i in 0..NODES {
            let s = nodes[i];
            let (w0, w1) = (o0 * s, o1 * s);
            let (a, da, b, db) = rodrigues_coefficients(w0 * w0 + w1 * w1);
            ab[0][i] = a;
            ab[1][i] = 2.0 * s * da;
            ab[2][i] = b;
            ab[3][i] = 2.0 * s * db;
        }
        let mut out = NodeLanes {
            m: [[[[0.0; NODES]; 5]; 3]; 3],
            v_lambda: [[0.0; NODES]; 3],
            p: [[0.0; NODES]; 2],
            w: *weights,
        };
        for i in 0..NODES {
            let s = nodes[i];
            let (w0, w1) = (o0 * s, o1 * s);
            let th2 = w0 * w0 + w1 * w1;
            let (a, ga, b, gb) = (ab[0][i], ab[1][i], ab[2][i], ab[3][i]);
            let ls = lambda * s;
            // R_pcc's first two columns P (rows 0..2) and R_pcc e3, p_pcc
            let pm = [
                [1.0 - b * w1 * w1, b * w0 * w1],
                [b * w0 * w1, 1.0 - b * w0 * w0],
                [-(a * w1), a * w0],
            ];
            let t = [a * w1, -(a * w0), 1.0 - b * th2];
            let pp = [ls * b * w1, -(ls * b * w0)];
            // the map's value lane
            let am = |p: &[[f64; 2]; 3], c: usize, d0: f64, d1: f64, tr: f64| {
                [
                    d1 * p[2][c] - tr * p[1][c],
                    tr * p[0][c] - d0 * p[2][c],
                    d0 * p[1][c] - d1 * p[0][c],
                ]
            };
            let a0 = am(&pm, 0, o0, o1, tr);
            let a1 = am(&pm, 1, o0, o1, tr);
            let c = [
                lambda * t[0] - tr * pp[1],
                lambda * t[1] + tr * pp[0],
                lambda * t[2],
            ];
            for row in 0..3 {
                out.m[0][row][0][i] = c[row];
                out.m[0][row][1][i] = a0[row];
                out.m[0][row][2][i] = a1[row];
                out.m[0][row][3][i] = pm[row][0];
                out.m[0][row][4][i] = pm[row][1];
            }
            out.v_lambda[0][i] = t[0] - tr * pp[1] / lambda;
            out.v_lambda[1][i] = t[1] + tr * pp[0] / lambda;
            out.v_lambda[2][i] = t[2];
            out.p[0][i] = pp[0];
            out.p[1][i] = pp[1];
            // the two derivative lanes, d/d omega_0 and d/d omega_1, with
            // dB/d omega_j = gb w_j, d w_k/d omega_j = s delta_jk; the
            // (d omega) x P part of d(A col c) is written out per lane
            let (bs, as_) = (b * s, a * s);
            for (j, wj) in [(0, w0), (1, w1)] {
                let (daj, dbj) = (ga * wj, gb * wj);
                let (dpm, dpp, da0, da1) = if j == 0 {
                    let x = dbj * w0 * w1 + bs * w1;
                    (
                        [
                            [-(dbj * w1 * w1), x],
                            [x, -(dbj * w0 * w0) - 2.0 * bs * w0],
                            [-(daj * w1), daj * w0 + as_],
                        ],
                        [ls * dbj * w1, -(ls * (dbj * w0 + bs))],
                        [0.0, -pm[2][0], pm[1][0]],
                        [0.0, -pm[2][1], pm[1][1]],
                    )
                } else {
                    let x = dbj * w0 * w1 + bs * w0;
                    (
                        [
                            [-(dbj * w1 * w1) - 2.0 * bs * w1, x],
                            [x, -(dbj * w0 * w0)],
                            [-(daj * w1) - as_, daj * w0],
                        ],
                        [ls * (dbj * w1 + bs), -(ls * dbj * w0)],
                        [pm[2][0], 0.0, -pm[0][0]],
                        [pm[2][1], 0.0, -pm[0][1]],
                    )
                };
                let dt = [-dpm[2][0], -dpm[2][1], -(dbj * th2) - 2.0 * bs * wj];
                // the omega x dP and tau e3 x dP parts (tau fixed)
                let db0 = am(&dpm, 0, o0, o1, tr);
                let db1 = am(&dpm, 1, o0, o1, tr);
                let dc = [
                    lambda * dt[0] - tr * dpp[1],
                    lambda * dt[1] + tr * dpp[0],
                    lambda * dt[2],
                ];
                for row in 0..3 {
                    out.m[1 + j][row][0][i] = dc[row];
                    out.m[1 + j][row][1][i] = da0[row] + db0[row];
                    out.m[1 + j][row][2][i] = da1[row] + db1[row];
                    out.m[1 + j][row][3][i] = dpm[row][0];
                    out.m[1 + j][row][4][i] = dpm[row][1];
                }
            }
        }
        out
    }

    /// One path's length (m) and its gradient in `(omega_0, omega_1,
    /// lambda, tau)` from its offsets `rho[c][i]` (m) and rates
    /// `drho[c][i]` (-) at the nodes; `HELICAL` false skips the zero `drho`.
    #[inline]
    fn path<const HELICAL: bool>(
        &self,
        rho: &[[f64; NODES]; 2],
        drho: &[[f64; NODES]; 2],
    ) -> (f64, [f64; 4]) {
        let m = &self.m;
        // per-node contributions: length, then the four gradient entries
        let mut acc = [[0.0; NODES]; 5];
        for i in 0..NODES {
            let (r0, r1) = (rho[0][i], rho[1][i]);
            let (d0, d1) = (drho[0][i], drho[1][i]);
            let mut v = [[0.0; 3]; 3];
            for (lane, vl) in v.iter_mut().enumerate() {
                for (row, x) in vl.iter_mut().enumerate() {
                    let mr = &m[lane][row];
                    let mut s = mr[0][i] + mr[1][i] * r0 + mr[2][i] * r1;
                    if HELICAL {
                        s = s + mr[3][i] * d0 + mr[4][i] * d1;
                    }
                    *x = s;
                }
            }
            let [v0, v1, v2] = v[0];
            let speed = (v0 * v0 + v1 * v1 + v2 * v2).sqrt();
            let w = self.w[i];
            acc[0][i] = speed * w;
            // (as the speed's derivative: none where it vanishes, NaN stays NaN)
            let ws = if speed <= 0.0 { 0.0 } else { w / speed };
            let u = [v0 * ws, v1 * ws, v2 * ws];
            // R_pcc rho: the first two columns of R_pcc (the P columns) times rho
            let rr0 = m[0][0][3][i] * r0 + m[0][0][4][i] * r1;
            let rr1 = m[0][1][3][i] * r0 + m[0][1][4][i] * r1;
            let vl = [
                self.v_lambda[0][i],
                self.v_lambda[1][i],
                self.v_lambda[2][i],
            ];
            // d v / d omega (lanes); d v / d lambda (shared); d v / d tau = e3 x (p_pcc + R_pcc rho)
            acc[1][i] = u[0] * v[1][0] + u[1] * v[1][1] + u[2] * v[1][2];
            acc[2][i] = u[0] * v[2][0] + u[1] * v[2][1] + u[2] * v[2][2];
            acc[3][i] = u[0] * vl[0] + u[1] * vl[1] + u[2] * vl[2];
            acc[4][i] = u[1] * (self.p[0][i] + rr0) - u[0] * (self.p[1][i] + rr1);
        }
        (
            pairwise_sum(&acc[0]),
            [
                pairwise_sum(&acc[1]),
                pairwise_sum(&acc[2]),
                pairwise_sum(&acc[3]),
                pairwise_sum(&acc[4]),
            ],
        )
    }
}

const _: () = assert!(NODES.is_power_of_two(), "pairwise_sum halves NODES");

/// `sum_i x_i` over the nodes, by halves (vectorises; rounding of a
/// pairwise sum).
#[inline]
fn pairwise_sum(x: &[f64; NODES]) -> f64 {
    let mut h = *x;
    let mut n = NODES;
    while n > 1 {
        let half = n / 2;
        for i in 0..half {
            h[i] += h[i + half];
        }
        n = half;
    }
    h[0]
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
    // (by reference: the laws are not copied per call)
    let actuator = path.and_then(|p| p.actuator.as_ref());
    let sensor = path
        .and_then(|p| p.sensor.as_ref())
        .filter(|_| f.sensor_forces);
    let form = &seg.cache(k).sensor_form;
    move |l: f64| {
        let x = Dual::<1>::var(l, 0);
        let mut t = Dual::<1>::cst(0.0);
        if let Some(a) = actuator {
            t = t + a.tension(Dual::cst(p), x);
        }
        if let Some(s) = sensor {
            t = t + s.tension_in(form, x, mem, f.sensor_plasticity);
        }
        (t.v, t.d[0])
    }
}

/// Relative band (of `l_k`) around a kink of a path's tension law within
/// which a split is checked: twice the longest first-order step of
/// [`crate::interface::split`] (`1e-8 l_k`).
const KINK_BAND: f64 = 2e-8;

/// A path's actuator (eq. 10) at component length `l_x` under pressure
/// `p`: what the evaluation and the kink test both read, computed once.
#[derive(Clone, Copy)]
struct ActuatorAt {
    /// Its force `F_a` (N).
    tension: f64,
    /// `dF_a/dP` at fixed `l_x` (N/Pa).
    dtension_dp: f64,
    /// On the physical branch of eq. 10 (or unpressurised).
    on_branch: bool,
    /// Pressurised: eq. 10's force polynomial at `l_x` with its slope
    /// (N, N/m), and the branch start (m).
    polynomial: Option<(Dual<1>, f64)>,
}

impl ActuatorAt {
    fn of(path: &crate::path::Path, p: f64, lx: f64) -> Self {
        match path.actuator.as_ref() {
            Some(a) => {
                let t = a.tension(Dual::<1>::var(p, 0), Dual::cst(lx));
                ActuatorAt {
                    tension: t.v,
                    dtension_dp: t.d[0],
                    on_branch: p <= 0.0 || a.on_branch(p, lx),
                    polynomial: (p > 0.0).then(|| {
                        (
                            a.polynomial(Dual::<1>::cst(p), Dual::var(lx, 0)),
                            a.branch_start(p),
                        )
                    }),
                }
            }
            None => ActuatorAt {
                tension: 0.0,
                dtension_dp: 0.0,
                on_branch: true,
                polynomial: None,
            },
        }
    }
}

/// Whether the component length `sp.component_length` lies within
/// [`KINK_BAND`] of a kink of the path's tension law: the actuator (`act`,
/// at that length) starting to pull (eq. 10's force polynomial at zero)
/// or reaching its branch start, or the sensor (where its force acts,
/// `sensor_pulls`) going slack (its tension at most the band's worth of
/// the stiffness, while the path pulls: a path that does not pull takes
/// no first-order step).
fn near_kink(
    path: &crate::path::Path,
    act: &ActuatorAt,
    sensor_pulls: bool,
    sp: &crate::interface::Split,
    lk: f64,
) -> bool {
    let band = KINK_BAND * lk;
    if let Some((poly, start)) = act.polynomial {
        if poly.v.abs() <= poly.d[0].abs() * band || (sp.component_length - start).abs() <= band {
            return true;
        }
    }
    sensor_pulls
        && path.sensor.is_some()
        && sp.tension > 0.0
        && sp.tension - act.tension <= sp.stiffness.abs() * band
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
/// `jacobian`, also [`StateJacobian`] (`dg/dq` and `dl_k/dq`), exact to
/// rounding (dual numbers through the path integrals, the chain rule
/// through the interface splits).
///
/// `near`: the path states of a nearby earlier evaluation or equilibrium
/// (at this or other pressures) to start the interface splits (eq. 14)
/// from; the guess moves with the path length and the pressure, and one
/// that is off costs iterations, not accuracy. The result does not depend
/// on `near` beyond rounding.
///
/// The caller checks the inputs (see [`crate::mechanics::solve`]).
pub fn evaluate(
    seg: &Segment,
    q: &State,
    pressures: &[f64],
    memory: &SensorMemory,
    jacobian: bool,
    near: Option<&[PathState; MAX_PATHS]>,
) -> Evaluation {
    evaluate_under(seg, seg.gravity(), q, pressures, memory, jacobian, near)
}

/// [`evaluate`] under the gravity `gv` (m/s^2, frame 1) in place of the
/// segment's own: a chain's segment, whose gravity the segments below it
/// turn ([`crate::chain`]), without a copy of the segment.
pub(crate) fn evaluate_under(
    seg: &Segment,
    gv: [f64; 3],
    q: &State,
    pressures: &[f64],
    memory: &SensorMemory,
    jacobian: bool,
    near: Option<&[PathState; MAX_PATHS]>,
) -> Evaluation {
    evaluate_at_under(
        seg,
        gv,
        q,
        &Geometry::of(seg, q, jacobian),
        pressures,
        memory,
        near,
    )
}

/// What [`evaluate`] needs of the state's geometry alone, which does not
/// depend on the pressures: the path lengths (eq. 13a) and the centerline
/// midpoint, with their state derivatives when asked for.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Geometry {
    /// `l_k` per path (m); entries past `n_paths` zero.
    pub lengths: [f64; MAX_PATHS],
    /// `dl_k/dq` per path (m per state unit); zero without the Jacobian.
    pub dl_dq: [[f64; 4]; MAX_PATHS],
    /// The deformed centerline midpoint in frame 1 (m).
    pub midpoint: [f64; 3],
    /// Its derivatives, `dmidpoint[i][j] = d p_i / d q_j` (m per state
    /// unit); zero without the Jacobian.
    pub dmidpoint: [[f64; 4]; 3],
    /// Whether the derivatives were computed.
    pub jacobian: bool,
}

impl Geometry {
    /// The geometry of state `q`, with its derivatives when `jacobian`.
    pub fn of(seg: &Segment, q: &State, jacobian: bool) -> Self {
        let (lengths, dl_dq, midpoint, dmidpoint) = if jacobian {
            path_lengths_with_gradient(seg, &q.to_array())
        } else {
            let (l, m) = path_lengths(seg, &q.to_array());
            (l, [[0.0; 4]; MAX_PATHS], m, [[0.0; 4]; 3])
        };
        Self {
            lengths,
            dl_dq,
            midpoint,
            dmidpoint,
            jacobian,
        }
    }
}

/// [`evaluate`] at state `q` whose geometry is known (from
/// [`Geometry::of`] at the same `q`): the same result, without the path
/// integrals (for several pressure vectors at one state).
pub fn evaluate_at(
    seg: &Segment,
    q: &State,
    geometry: &Geometry,
    pressures: &[f64],
    memory: &SensorMemory,
    near: Option<&[PathState; MAX_PATHS]>,
) -> Evaluation {
    evaluate_at_under(seg, seg.gravity(), q, geometry, pressures, memory, near)
}

/// [`evaluate_at`] under the gravity `gv` (m/s^2, frame 1; [`evaluate_under`]).
fn evaluate_at_under(
    seg: &Segment,
    gv: [f64; 3],
    q: &State,
    geometry: &Geometry,
    pressures: &[f64],
    memory: &SensorMemory,
    near: Option<&[PathState; MAX_PATHS]>,
) -> Evaluation {
    let n = seg.n_paths();
    let jacobian = geometry.jacobian;
    let (lk, dl_dq, mid, dmid) = (
        geometry.lengths,
        geometry.dl_dq,
        geometry.midpoint,
        geometry.dmidpoint,
    );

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
        let mut sp = split_trusting(lk[k], k_int, &law, guess);
        let mut act = ActuatorAt::of(path, p, sp.component_length);
        if near_kink(path, &act, f.sensor_forces, &sp, lk[k]) {
            // (within a first-order step of a kink the trusting split may
            // report one side's stiffness at a length on the other)
            sp = split(lk[k], k_int, &law, guess);
            act = ActuatorAt::of(path, p, sp.component_length);
        }
        all_converged &= sp.converged;
        let lx = sp.component_length;
        let (fa, dfa_dp, on_branch) = (act.tension, act.dtension_dp, act.on_branch);
        // eq. 10's polynomial at l_x and its slope: where the actuator's
        // slack/taut kink lies (held at the vertex below the branch)
        let mut force_polynomial = (0.0, 0.0);
        let dt_dlk_other = match (path.actuator, act.polynomial) {
            (Some(a), Some((poly, start))) => {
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
    // the weight, lumped (eqs. 15-16) or distributed (issue 20)
    crate::gravity::add(seg, gv, q, mid, &dmid, &mut g, jacobian.then_some(&mut dg));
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
        jacobian: jacobian.then_some(StateJacobian { dg_dq: dg, dl_dq }),
        paths,
        midpoint: mid,
        splits_converged: all_converged,
    }
}

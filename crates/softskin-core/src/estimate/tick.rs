//! One tick's maximum a posteriori problem (spec section 7, issue 14): the
//! joint unknown `x = (q, p / P_max)`, the state and the actuators'
//! pressures (scaled to `[0, 1]`), against
//!
//! - the sensor rows `(l_x,j(q, p) - y_j) / sigma_s` (eq. 14: the sensor's
//!   component length, behind its interface spring, depends on the path's
//!   tension and so on its actuator's pressure), under the robust loss;
//! - the prior rows `L^T (z(x) - z_bar)` over `z = (e, p / P_max)`, where
//!   `e = q - g(q, p)` is the equilibrium's residual (eq. 17), the model's
//!   error carried by the filter ([`super::prior`]), and the pressures'
//!   prior holds their measurement, when there is one, and their walk from
//!   the last tick.
//!
//! With the pressures unknown, `x` lies near the equilibrium manifold
//! `q = g(q, p)` and the sensors pick the pressures on it (seed 000 section
//! 3.2.3's sensors-only estimate, well posed); with them measured, the
//! pressure rows hold `p` and the estimate is the model's equilibrium moved
//! by what the sensors and the filtered model error say.

#![allow(clippy::needless_range_loop)]

use super::prior::Prior;
use crate::resultant::{evaluate, Evaluation, PathState, StateJacobian};
use crate::segment::{Segment, MAX_PATHS};
use crate::sensor::SensorMemory;
use crate::solver::{Kinks, LeastSquaresProblem};
use crate::state::State;
use nalgebra::{Matrix4, SMatrix, SVector};

/// The full unknown: the state (4) and one scaled pressure per possible
/// actuator. A tick solves for its first `N` components (4: the pressures
/// are measured and held; 8: up to four unknown pressures; 12: up to
/// eight), the rest held at their values in the tick's template.
pub(super) const FULL: usize = 4 + MAX_PATHS;

/// `dz/dx` and `z(x)` of an evaluation: `z = (q - g(q, p), p / P_max)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Linearised {
    /// The point.
    pub x: SVector<f64, FULL>,
    /// The evaluation there.
    pub ev: Evaluation,
    /// Its Jacobian.
    pub jacobian: StateJacobian,
    /// `z(x)`.
    pub z: SVector<f64, FULL>,
    /// `dz/dx`.
    pub dz_dx: SMatrix<f64, FULL, FULL>,
    /// The sensor rows' Jacobian `d l_x,j / dx` (m per unit of `x`).
    pub dl_dx: [[f64; FULL]; MAX_PATHS],
}

/// The state and the pressures (Pa) of a point `x`.
pub(super) fn unpack(
    x: &SVector<f64, FULL>,
    n_actuators: usize,
    pmax: f64,
) -> (State, [f64; MAX_PATHS]) {
    let mut p = [0.0; MAX_PATHS];
    for (i, v) in p.iter_mut().enumerate().take(n_actuators) {
        *v = x[4 + i] * pmax;
    }
    (State::new(x[0], x[1], x[2], x[3]), p)
}

/// `z(x)`, `dz/dx` and the sensor lengths' Jacobian at `x` from its
/// evaluation `ev` (`None` when it was made without its Jacobian): eq. 17's `dg/dq` and, per actuator
/// `i` on path `k`, `dg/dP_i = (dg/dT_k) dT_k/dP_i` (spec section 5) and
/// `dl_x/dP_i = -(dT_k/dP_i) / k_int` at fixed path length (eq. 14).
pub(super) fn linearise(
    seg: &Segment,
    x: &SVector<f64, FULL>,
    ev: &Evaluation,
) -> Option<Linearised> {
    let mut out = Linearised {
        x: *x,
        ev: *ev,
        jacobian: ev.jacobian?,
        z: *x,
        dz_dx: SMatrix::identity(),
        dl_dx: [[0.0; FULL]; MAX_PATHS],
    };
    linearise_into(seg, x, ev, &mut out).then_some(out)
}

/// [`linearise`] written over `out` in place (a tick's evaluations reuse
/// one, some kilobytes); false, `out` untouched, without the Jacobian.
pub(super) fn linearise_into(
    seg: &Segment,
    x: &SVector<f64, FULL>,
    ev: &Evaluation,
    out: &mut Linearised,
) -> bool {
    let Some(d) = ev.jacobian else {
        return false;
    };
    let pmax = seg.max_pressure();
    let interface = seg.features().interface;
    out.x = *x;
    out.ev = *ev;
    out.jacobian = d;
    let z = &mut out.z;
    let dz = &mut out.dz_dx;
    *z = *x;
    *dz = SMatrix::identity();
    for a in 0..4 {
        z[a] = x[a] - ev.g[a];
        for b in 0..4 {
            dz[(a, b)] = if a == b { 1.0 } else { 0.0 } - d.dg_dq[(a, b)];
        }
    }
    let dl = &mut out.dl_dx;
    *dl = [[0.0; FULL]; MAX_PATHS];
    for j in 0..seg.n_sensors() {
        let Some(k) = seg.sensor_path(j) else {
            continue;
        };
        let ps = &ev.paths[k];
        for c in 0..4 {
            dl[j][c] = ps.dlx_dlk * d.dl_dq[k][c];
        }
        if let (Some(i), Some(ki), true) = (
            seg.cache(k).actuator_index,
            seg.path(k).and_then(|p| p.interface_stiffness),
            interface,
        ) {
            dl[j][4 + i] = -ps.dt_dp / ki * pmax;
        }
    }
    for i in 0..seg.n_actuators() {
        let Some(k) = seg.actuator_path(i) else {
            continue;
        };
        let per = seg.cache(k).per_tension;
        for a in 0..4 {
            dz[(a, 4 + i)] = -per[a] * ev.paths[k].dt_dp * pmax;
        }
    }
    true
}

/// The MAP problem of one tick over the first `N` components of the full
/// unknown (`R = MAX_PATHS + N` rows).
pub(super) struct Tick<'a, const N: usize> {
    pub seg: &'a Segment,
    pub memory: &'a SensorMemory,
    /// The sensors' measured lengths (m).
    pub lengths: [f64; MAX_PATHS],
    /// The sensors in this solve (valid and not excluded as faulty).
    pub used: [bool; MAX_PATHS],
    /// `1 / sigma_s` (1/m).
    pub inv_sigma: f64,
    /// The prior over `z`'s first `N` components.
    pub prior: &'a Prior<N>,
    /// The full unknown whose components past `N` the tick holds.
    pub template: SVector<f64, FULL>,
    /// Path states of the last evaluation (starts for the interface splits).
    pub guess: Option<[PathState; MAX_PATHS]>,
    /// The last evaluation made with its Jacobian.
    pub last: Option<Linearised>,
    /// The actuators' kink data of the last evaluations with their Jacobian.
    kinks: [Option<KinkMap<N>>; KINK_MEMORY],
    kinks_next: usize,
    /// Evaluations made for the kink data alone (counted in the report).
    pub extra_evaluations: u32,
}

impl<'a, const N: usize> Tick<'a, N> {
    /// A tick's problem.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        seg: &'a Segment,
        memory: &'a SensorMemory,
        lengths: [f64; MAX_PATHS],
        used: [bool; MAX_PATHS],
        inv_sigma: f64,
        prior: &'a Prior<N>,
        template: SVector<f64, FULL>,
        guess: Option<[PathState; MAX_PATHS]>,
    ) -> Self {
        Self {
            seg,
            memory,
            lengths,
            used,
            inv_sigma,
            prior,
            template,
            guess,
            last: None,
            kinks: [None; KINK_MEMORY],
            kinks_next: 0,
            extra_evaluations: 0,
        }
    }

    /// The full unknown of a point of the tick's.
    pub fn full(&self, x: &SVector<f64, N>) -> SVector<f64, FULL> {
        let mut f = self.template;
        f.rows_mut(0, N).copy_from(x);
        f
    }

    /// The evaluation at the full `x` (with its Jacobian when asked), its
    /// splits started from the last one's.
    pub fn evaluation(&mut self, x: &SVector<f64, FULL>, jacobian: bool) -> Option<Evaluation> {
        if !crate::math::all_finite(x) || x[2] <= 0.0 {
            return None;
        }
        let na = self.seg.n_actuators();
        let (q, p) = unpack(x, na, self.seg.max_pressure());
        let ev = evaluate(
            self.seg,
            &q,
            &p[..na],
            self.memory,
            jacobian,
            self.guess.as_ref(),
        );
        self.guess = Some(ev.paths);
        Some(ev)
    }
}

/// How many evaluations' kink data a tick keeps.
const KINK_MEMORY: usize = 4;

/// Each pressurised actuator's distance from its slack/taut kink (eq. 10's
/// clamp at zero force) at a point: `c_k = F_poly(P_k, l_x)` (N; > 0 taut),
/// and its gradient in `x` (N per unit of `x`).
#[derive(Clone, Copy, Debug, PartialEq)]
struct KinkMap<const N: usize> {
    x: SVector<f64, N>,
    c: [f64; MAX_PATHS],
    grad: [[f64; N]; MAX_PATHS],
    /// Bit `k`: path `k` has a pressurised actuator (and so a kink).
    active: u8,
}

impl<const N: usize> KinkMap<N> {
    /// The kink data at `lin` (the point `x` of the tick's unknowns):
    /// `dc/dx = dF/dl_x dl_x/dx + dF/dP dP/dx`, with `dF/dP = c1 + c3 l_x`
    /// (eq. 10).
    fn of(seg: &Segment, x: &SVector<f64, N>, lin: &Linearised) -> Self {
        let pmax = seg.max_pressure();
        let interface = seg.features().interface;
        let mut k = KinkMap {
            x: *x,
            c: [0.0; MAX_PATHS],
            grad: [[0.0; N]; MAX_PATHS],
            active: 0,
        };
        for p in 0..seg.n_paths() {
            let ps = &lin.ev.paths[p];
            let Some(act) = seg.path(p).and_then(|path| path.actuator) else {
                continue;
            };
            if ps.pressure <= 0.0 {
                continue;
            }
            k.c[p] = ps.force_polynomial;
            let slope = ps.force_polynomial_slope;
            for c in 0..4 {
                k.grad[p][c] = slope * ps.dlx_dlk * lin.jacobian.dl_dq[p][c];
            }
            if let Some(i) = seg.cache(p).actuator_index.filter(|i| 4 + i < N) {
                let [_, c1, _, c3, _] = act.coefficients;
                let dlx_dp = match (interface, seg.path(p).and_then(|q| q.interface_stiffness)) {
                    (true, Some(ki)) => -ps.dt_dp / ki,
                    _ => 0.0,
                };
                k.grad[p][4 + i] = (c1 + c3 * ps.component_length + slope * dlx_dp) * pmax;
            }
            k.active |= 1 << p;
        }
        k
    }
}

impl<const N: usize, const R: usize> LeastSquaresProblem<N, R> for Tick<'_, N> {
    fn evaluate(
        &mut self,
        x: &SVector<f64, N>,
        r: &mut SVector<f64, R>,
        j: Option<&mut SMatrix<f64, R, N>>,
    ) -> bool {
        let xf = self.full(x);
        let Some(ev) = self.evaluation(&xf, j.is_some()) else {
            return false;
        };
        let seg = self.seg;
        r.as_mut_slice().fill(0.0);
        for s in 0..seg.n_sensors() {
            if self.used[s] {
                let k = seg.sensor_path(s).unwrap_or(0);
                r[s] = (ev.paths[k].component_length - self.lengths[s]) * self.inv_sigma;
            }
        }
        let mut z = SVector::<f64, N>::zeros();
        z.copy_from(&xf.rows(0, N));
        for a in 0..4 {
            z[a] = xf[a] - ev.g[a];
        }
        let d = self.prior.residual(&z);
        for i in 0..N {
            r[MAX_PATHS + i] = d[i];
        }
        if let Some(jac) = j {
            // (in place over the last one: the kinks' memory keeps what
            // the next steps need of it)
            let filled = match &mut self.last {
                Some(l) => linearise_into(seg, &xf, &ev, l),
                None => {
                    self.last = linearise(seg, &xf, &ev);
                    self.last.is_some()
                }
            };
            let (true, Some(lin)) = (filled, self.last.as_ref()) else {
                return false;
            };
            jac.as_mut_slice().fill(0.0);
            for s in 0..seg.n_sensors() {
                if self.used[s] {
                    for c in 0..N {
                        jac[(s, c)] = lin.dl_dx[s][c] * self.inv_sigma;
                    }
                }
            }
            let dz = lin.dz_dx.fixed_view::<N, N>(0, 0).into_owned();
            let dp = self.prior.jacobian(&dz);
            for a in 0..N {
                for c in 0..N {
                    jac[(MAX_PATHS + a, c)] = dp[(a, c)];
                }
            }
            self.kinks[self.kinks_next % KINK_MEMORY] = Some(KinkMap::of(seg, x, lin));
            self.kinks_next = self.kinks_next.wrapping_add(1);
        }
        true
    }

    /// The pressurised actuators that are taut at one of `x` and
    /// `candidate` and slack at the other (or that `x` sits on the edge
    /// of): their kinks `F_poly(P, l_x) = 0` linearised at `x`.
    fn kinks(&mut self, x: &SVector<f64, N>, candidate: &SVector<f64, N>) -> Kinks<N> {
        let mut out = Kinks::NONE;
        let find = |kinks: &[Option<KinkMap<N>>; KINK_MEMORY], at: &SVector<f64, N>| {
            kinks.iter().flatten().find(|k| k.x == *at).copied()
        };
        let Some(cand) = find(&self.kinks, candidate) else {
            return out;
        };
        let at_x = match find(&self.kinks, x) {
            Some(k) => k,
            None => {
                // (not kept: evaluate it again, and say so in the report)
                let xf = self.full(x);
                let Some(ev) = self.evaluation(&xf, true) else {
                    return out;
                };
                self.extra_evaluations += 1;
                let Some(lin) = linearise(self.seg, &xf, &ev) else {
                    return out;
                };
                KinkMap::of(self.seg, x, &lin)
            }
        };
        // crossing: the sides differ, or x sits on the kink compared with
        // how far the step moves across it
        for p in 0..self.seg.n_paths() {
            let (cx, cc) = (at_x.c[p], cand.c[p]);
            if at_x.active & cand.active & (1 << p) != 0
                && ((cx > 0.0) != (cc > 0.0) || cx.abs() <= 1e-3 * (cc - cx).abs())
            {
                out.push(cx, SVector::<f64, N>::from(at_x.grad[p]));
            }
        }
        out
    }
}

/// `I - dg/dq` of a linearisation (the equilibrium's Jacobian in `q`).
pub(super) fn equilibrium_jacobian(lin: &Linearised) -> Matrix4<f64> {
    lin.dz_dx.fixed_view::<4, 4>(0, 0).into_owned()
}

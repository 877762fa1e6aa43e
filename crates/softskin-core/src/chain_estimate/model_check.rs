//! Is the chain's model exact? Each warm tick weighs two hypotheses about
//! the model by how well each predicted the sensors (multiple-model
//! adaptive estimation; issue 14 design, as `estimate/model_check.rs`,
//! ported to the chain):
//!
//! - **exact**: the model's error is zero, `e = Q - G(Q, P) = 0` (seed 000
//!   eq. 17 stacked, [`Chain::evaluate`]): the stacked state is the chain's
//!   own equilibrium under the pressures, which keep their prior (measured,
//!   with their noise [`ChainEstimatorSettings::pressure_noise`]; or, latent,
//!   the filter's walk from the last estimate);
//! - **in error**: the filter's (the module docs of [`super`]): its prior
//!   rows and model rows, as the tick solved them.
//!
//! Both are Gaussian over the tick's unknowns `x` in its final
//! linearisation at the estimate `x^`. The sensors read `res = (y -
//! l(x^)) / sigma_s = -J dx + n`, `J` the sensor rows' Jacobian (as
//! `Model::normal` forms it), `n ~ N(0, I)`.
//!
//! - The filter's prior is what the tick's normal equations hold without
//!   the sensor rows: `H_p = H - J^T J`, `g_p = g - J^T res`, so `dx ~
//!   N(-H_p^-1 g_p, H_p^-1)`.
//! - The exact model's: linearising `e(x^ + dx) = 0`, `e + T dQ - (dG/du)
//!   du = 0` (`T = I - dG/dQ`, spec section 5), so `dQ = -T^-1 e + S du`
//!   with `S = T^-1 dG/du` the chain's equilibrium sensitivity; `du` has the
//!   pressures' prior: latent, `u ~ N(u_(t-1), C_uu)` (the tick's prior
//!   marginal, the filter's), measured, `du ~ N(0, (pressure_noise /
//!   P_max)^2)` per actuator (the pressures are held; their noise moves the
//!   equilibrium). With `A = [S; I]` (latent) or `A = S` (measured) and `Sigma`
//!   the pressures' covariance, `dx ~ N(dx_0, A Sigma A^T)`.
//!
//! Each gives the readings a predictive density `N(-J mu_h, I + J Q_h
//! J^T)`; its log-likelihood (the constants the two share dropped) feeds
//! the two-state Markov chain (`switch` per tick between the hypotheses,
//! the single segment's [`Belief`]), and the estimate the caller gets mixes
//! the exact model's posterior (the Kalman update of its prior by the
//! readings) with the filter's ([`mix`]). The filter carries its own
//! posterior on, unmixed, so a wrong model is corrected as before, while
//! on a model the sensors cannot fault the estimate keeps to the model
//! instead of following the sensors' noise. Allocation-free and `no_std`.

#![allow(clippy::needless_range_loop)]

pub(super) use crate::estimate::model_check::Belief;

use super::dense::{cholesky, cholesky_solve};
use super::{
    ChainEstimate, Last, Model, Readings, Square, Vector, Workspace, CHAIN_DIM, MAX_LATENT, NX,
};
use crate::chain::MAX_SEGMENTS;
use crate::segment::MAX_PATHS;
use crate::state::State;

/// Most sensor rows of a tick (every segment's every path).
const ROWS: usize = MAX_SEGMENTS * MAX_PATHS;
// (the sensor rows' square matrices live in the `NX x NX` scratch)
const _: () = assert!(ROWS <= NX);

/// A sensor row of `J`: at most its segment's four state components and
/// its own actuator's pressure are not zero.
#[derive(Clone, Copy)]
struct Row {
    cols: [usize; 5],
    vals: [f64; 5],
    nnz: usize,
}

impl Row {
    const EMPTY: Row = Row {
        cols: [0; 5],
        vals: [0.0; 5],
        nnz: 0,
    };

    /// `J_a . v` over the unknowns.
    fn dot(&self, v: &[f64]) -> f64 {
        let mut s = 0.0;
        for p in 0..self.nnz {
            s += self.vals[p] * v[self.cols[p]];
        }
        s
    }
}

/// The test's buffers, made once with the estimator's workspace (only the
/// leading blocks of a tick's size are written and read).
#[derive(Clone)]
pub(super) struct Scratch {
    /// The sensor rows of `J` (in units of `sensor_noise`, as
    /// `Model::normal` forms them) and their residuals `res`.
    rows: [Row; ROWS],
    res: Vector,
    /// The filter's prior information `H_p` and its Cholesky factor `L`.
    hp: Square,
    /// Per sensor row `a`: `L^-1 J_a^T` (the filter), then `Q_0 J_a^T`
    /// over the unknowns (the exact model).
    qj: Square,
    /// The predictive covariance `I + J Q_h J^T` and its factor.
    s: Square,
    /// Per state unknown `k`: `L_0^-1 J Q_0 e_k` over the sensor rows.
    y: Square,
    /// `A` over the state unknowns (`dQ/du`, per actuator slot) and the
    /// pressures' covariance `Sigma` over the slots.
    a: [[f64; MAX_LATENT]; CHAIN_DIM],
    sigma: [[f64; MAX_LATENT]; MAX_LATENT],
}

impl Scratch {
    pub(super) fn new() -> Self {
        Self {
            rows: [Row::EMPTY; ROWS],
            res: [0.0; NX],
            hp: [[0.0; NX]; NX],
            qj: [[0.0; NX]; NX],
            s: [[0.0; NX]; NX],
            y: [[0.0; NX]; NX],
            a: [[0.0; MAX_LATENT]; CHAIN_DIM],
            sigma: [[0.0; MAX_LATENT]; MAX_LATENT],
        }
    }
}

/// The two hypotheses' log-likelihoods of a tick's readings (constants
/// they share dropped), and the exact model's posterior.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Evidence {
    /// The model is exact.
    pub exact: f64,
    /// The model has the filter's error.
    pub in_error: f64,
    /// The exact model's posterior: the full point (stacked state, then
    /// scaled pressures per slot) and the stacked state's covariance (state
    /// units squared; zero for pinned components and past the chain).
    pub full: Vector,
    pub covariance: [[f64; CHAIN_DIM]; CHAIN_DIM],
    /// The readings' chi-square against the exact model's predictive
    /// density (its whitened innovations' squared norm; `rows` degrees of
    /// freedom where the model is exact), and the sensor rows in it.
    pub exact_chi2: f64,
    pub rows: usize,
    /// Per sensor row: its segment and sensor, and its standardised
    /// innovation against each hypothesis's prediction, `nu_a / sqrt(S_aa)`
    /// (the fault tests', `faults`).
    pub row_sensor: [(usize, usize); ROWS],
    pub z_exact: [f64; ROWS],
    pub z_filter: [f64; ROWS],
    /// Per sensor row: its innovation against the exact model's
    /// prediction, the reading minus the predicted length (units of
    /// `sensor_noise`; the frozen-reading test's yardstick, `faults`).
    pub nu_exact: [f64; ROWS],
}

/// A lower-triangular solve `L w = b` over the leading `n` entries (`L`
/// from [`cholesky`]).
fn forward(l: &Square, n: usize, b: &Vector) -> Vector {
    let mut w = [0.0; NX];
    for i in 0..n {
        let mut v = b[i];
        for k in 0..i {
            v -= l[i][k] * w[k];
        }
        w[i] = v / l[i][i];
    }
    w
}

/// A hypothesis's log-likelihood of the readings and its chi-square:
/// innovations `nu = res + J mu`, predictive covariance `S = I + J Q J^T`
/// (written into `s` by the caller, factorised here); `-(nu^T S^-1 nu +
/// log det S) / 2` (the Gaussian's, `2 pi` and `R` dropped: the two share
/// them).
fn likelihood(s: &mut Square, m: usize, nu: &Vector) -> Option<(f64, f64)> {
    if !cholesky(s, m) {
        return None;
    }
    let white = forward(s, m, nu);
    let mut chi2 = 0.0;
    let mut log_det = 0.0;
    for a in 0..m {
        chi2 += white[a] * white[a];
        log_det += 2.0 * libm::log(s[a][a]);
    }
    Some((-0.5 * (chi2 + log_det), chi2))
}

impl Model<'_> {
    /// The tick's evidence for each hypothesis (module docs), at the
    /// converged solve's final evaluation `at` (its normal equations in
    /// `ws.h`, `ws.grad`) with `last` the posterior just written (`T^-1`
    /// and `dQ/du` at the estimate); `None` where a matrix cannot be
    /// factorised or no sensor reads (the tick then leaves the probability
    /// to the Markov chain's step alone).
    pub(super) fn evidence(
        &self,
        ws: &mut Workspace,
        r: &Readings,
        at: usize,
        last: &Last,
    ) -> Option<Evidence> {
        let l = self.layout;
        let s = self.settings;
        let Workspace {
            evals,
            tick: t,
            h,
            grad,
            cov,
            check,
            ..
        } = ws;
        let e = &evals[at];
        let (nx, nq, na) = (t.nx, t.nq, l.na);
        let latent = r.measured.is_none();
        let inv_s = 1.0 / s.sensor_noise;
        // the sensor rows, as `Model::normal` forms them (seed 000 eqs.
        // 13-14)
        let mut m = 0;
        let mut row_sensor = [(0, 0); ROWS];
        for i in 0..l.n {
            for j in 0..l.n_sensors[i] {
                if !r.valid[i][j] || m >= ROWS {
                    continue;
                }
                let k = l.sensor_path[i][j];
                let ps = &e.ev.paths[i][k];
                let mut row = Row::EMPTY;
                for c in 0..4 {
                    if let Some(a) = t.pos[4 * i + c] {
                        row.cols[row.nnz] = a;
                        row.vals[row.nnz] = -ps.dlx_dlk * e.ev.dl_dq[i][k][c] * inv_s;
                        row.nnz += 1;
                    }
                }
                if let Some((slot, ki)) = l.sensor_slot[i][j] {
                    if let Some(a) = t.pos[CHAIN_DIM + slot] {
                        row.cols[row.nnz] = a;
                        row.vals[row.nnz] = ps.dt_dp / ki * l.p_max[i] * inv_s;
                        row.nnz += 1;
                    }
                }
                check.rows[m] = row;
                row_sensor[m] = (i, j);
                check.res[m] = (r.lengths[i][j] - ps.component_length) * inv_s;
                m += 1;
            }
        }
        if m == 0 {
            return None;
        }
        let rows = &check.rows;
        let res = &check.res;

        // the filter's prior: the normal equations without the sensor
        // rows, H_p = H - J^T J, g_p = g - J^T res; mu_1 = -H_p^-1 g_p
        let mut mu1 = [0.0; NX];
        for p in 0..nx {
            mu1[p] = -grad[p];
            check.hp[p][..nx].copy_from_slice(&h[p][..nx]);
        }
        for a in 0..m {
            let row = &rows[a];
            for p in 0..row.nnz {
                let (cp, vp) = (row.cols[p], row.vals[p]);
                mu1[cp] += vp * res[a];
                for q in 0..row.nnz {
                    check.hp[cp][row.cols[q]] -= vp * row.vals[q];
                }
            }
        }
        if !cholesky(&mut check.hp, nx) {
            return None;
        }
        cholesky_solve(&check.hp, nx, &mut mu1);
        // S_1 = I + J H_p^-1 J^T = I + W^T W, W = L^-1 J^T
        for a in 0..m {
            let mut v = [0.0; NX];
            let row = &rows[a];
            for p in 0..row.nnz {
                v[row.cols[p]] = row.vals[p];
            }
            check.qj[a] = forward(&check.hp, nx, &v);
        }
        let mut nu1 = [0.0; NX];
        for a in 0..m {
            nu1[a] = res[a] + rows[a].dot(&mu1);
            for b in 0..=a {
                let v = dot(&check.qj[a], &check.qj[b], nx) + if a == b { 1.0 } else { 0.0 };
                check.s[a][b] = v;
                check.s[b][a] = v;
            }
        }
        let mut z_filter = [f64::NAN; ROWS];
        for a in 0..m {
            z_filter[a] = nu1[a] / crate::math::sqrt(check.s[a][a]);
        }
        let (in_error, _) = likelihood(&mut check.s, m, &nu1)?;

        // the exact model: dx_0 = (-T^-1 e + S du_0, du_0), du_0 = u_(t-1)
        // - u^ (latent) or 0 (measured); Q_0 = A Sigma A^T, A = [S; I] or S
        let full = Self::full(t, &e.x);
        let mut error = [0.0; CHAIN_DIM];
        for f in 0..4 * l.n {
            if l.free[f] {
                error[f] = full[f] - e.ev.g[f];
            }
        }
        for k in 0..nq {
            check.a[k][..na].copy_from_slice(&last.sensitivity[t.idx[k]][..na]);
        }
        let mut du = [0.0; MAX_LATENT];
        for j in 0..na {
            check.sigma[j][..na].fill(0.0);
        }
        if latent {
            for k in nq..nx {
                let slot = t.idx[k] - CHAIN_DIM;
                du[slot] = t.mean[k] - e.x[k];
                for k2 in nq..nx {
                    check.sigma[slot][t.idx[k2] - CHAIN_DIM] = cov[t.idx[k]][t.idx[k2]];
                }
            }
        } else {
            for j in 0..na {
                let sd = s.pressure_noise / l.p_max[l.slot_segment[j]];
                check.sigma[j][j] = sd * sd;
            }
        }
        let mut mu0 = [0.0; NX];
        for k in 0..nq {
            let f = t.idx[k];
            let mut v = 0.0;
            for f2 in 0..4 * l.n {
                v -= last.t_inv[f][f2] * error[f2];
            }
            v += dot_n(&check.a[k], &du, na);
            mu0[k] = v;
        }
        if latent {
            for k in nq..nx {
                mu0[k] = du[t.idx[k] - CHAIN_DIM];
            }
        }
        // (A^T J_a^T per slot, then Sigma times it, then A times that:
        // Q_0 J_a^T over the unknowns)
        for a in 0..m {
            let row = &rows[a];
            let mut ja = [0.0; MAX_LATENT];
            for p in 0..row.nnz {
                let (c, v) = (row.cols[p], row.vals[p]);
                if c < nq {
                    for j in 0..na {
                        ja[j] += v * check.a[c][j];
                    }
                } else {
                    ja[t.idx[c] - CHAIN_DIM] += v;
                }
            }
            let mut sja = [0.0; MAX_LATENT];
            if latent {
                for j in 0..na {
                    sja[j] = dot_n(&check.sigma[j], &ja, na);
                }
            } else {
                for j in 0..na {
                    sja[j] = check.sigma[j][j] * ja[j];
                }
            }
            let out = &mut check.qj[a];
            for k in 0..nq {
                out[k] = dot_n(&check.a[k], &sja, na);
            }
            for k in nq..nx {
                out[k] = sja[t.idx[k] - CHAIN_DIM];
            }
        }
        let mut nu0 = [0.0; NX];
        for a in 0..m {
            nu0[a] = res[a] + rows[a].dot(&mu0);
            for b in 0..=a {
                let v = rows[a].dot(&check.qj[b]) + if a == b { 1.0 } else { 0.0 };
                check.s[a][b] = v;
                check.s[b][a] = v;
            }
        }
        let mut z_exact = [f64::NAN; ROWS];
        let mut nu_exact = [f64::NAN; ROWS];
        for a in 0..m {
            z_exact[a] = nu0[a] / crate::math::sqrt(check.s[a][a]);
            nu_exact[a] = nu0[a];
        }
        let (exact, exact_chi2) = likelihood(&mut check.s, m, &nu0)?;
        // the exact model's posterior: its prior moved by the Kalman gain,
        // dx = mu_0 - Q_0 J^T S_0^-1 nu_0, P = Q_0 - Q_0 J^T S_0^-1 J Q_0
        // (over the state: A Sigma A^T - Y^T Y, Y = L_0^-1 J Q_0)
        let mut gain = nu0;
        cholesky_solve(&check.s, m, &mut gain);
        let mut x = full;
        for k in 0..nx {
            let mut v = mu0[k];
            for a in 0..m {
                v -= check.qj[a][k] * gain[a];
            }
            let f = t.idx[k];
            x[f] = (x[f] + v).clamp(t.lower[k], t.upper[k]);
        }
        for k in 0..nq {
            let mut col = [0.0; NX];
            for a in 0..m {
                col[a] = check.qj[a][k];
            }
            check.y[k] = forward(&check.s, m, &col);
        }
        let mut covariance = [[0.0; CHAIN_DIM]; CHAIN_DIM];
        for p in 0..nq {
            // (row p of A Sigma)
            let mut a_sigma = [0.0; MAX_LATENT];
            if latent {
                for j in 0..na {
                    let v = check.a[p][j];
                    for j2 in 0..na {
                        a_sigma[j2] += v * check.sigma[j][j2];
                    }
                }
            } else {
                for j in 0..na {
                    a_sigma[j] = check.a[p][j] * check.sigma[j][j];
                }
            }
            for q in 0..=p {
                let v = dot_n(&a_sigma, &check.a[q], na) - dot(&check.y[p], &check.y[q], m);
                let (fp, fq) = (t.idx[p], t.idx[q]);
                covariance[fp][fq] = v;
                covariance[fq][fp] = v;
            }
        }
        let ok = exact.is_finite()
            && in_error.is_finite()
            && x.iter().all(|v| v.is_finite())
            && covariance.iter().flatten().all(|v| v.is_finite());
        ok.then_some(Evidence {
            exact,
            in_error,
            full: x,
            covariance,
            exact_chi2,
            rows: m,
            row_sensor,
            z_exact,
            z_filter,
            nu_exact,
        })
    }
}

fn dot(a: &Vector, b: &Vector, n: usize) -> f64 {
    dot_n(a, b, n)
}

fn dot_n(a: &[f64], b: &[f64], n: usize) -> f64 {
    let mut v = 0.0;
    for (x, y) in a[..n].iter().zip(&b[..n]) {
        v += x * y;
    }
    v
}

/// The estimate the caller gets: the mixture of the exact model's
/// posterior `Q_0` (weight `w`, covariance `P_0`) and the filter's `Q`
/// (covariance `P_1`): `Q_0 + (1 - w) (Q - Q_0)`, covariance `w P_0 + (1 -
/// w) P_1 + w (1 - w) d d^T` with `d = Q - Q_0` (issue 14 design, as
/// `estimate/model_check.rs`'s `mix`); the latent pressures, where the
/// tick estimated them, mixed the same way (their spreads stay the
/// filter's). The probability and the misfit are written too.
pub(super) fn mix(
    estimate: &mut ChainEstimate,
    w: f64,
    exact: &Evidence,
    model: &Model,
    latent: bool,
) {
    let l = model.layout;
    let w = w.clamp(0.0, 1.0);
    let n4 = 4 * l.n;
    let mut d = [0.0; CHAIN_DIM];
    let mut q = [0.0; CHAIN_DIM];
    for f in 0..n4 {
        let q0 = exact.full[f];
        d[f] = estimate.states[f / 4].to_array()[f % 4] - q0;
        q[f] = q0 + d[f] * (1.0 - w);
    }
    let mut cov = estimate.covariance;
    for a in 0..n4 {
        for b in 0..n4 {
            let v = exact.covariance[a][b] * w
                + estimate.covariance[(a, b)] * (1.0 - w)
                + d[a] * d[b] * (w * (1.0 - w));
            // a pinned component stays pinned
            cov[(a, b)] = if l.free[a] && l.free[b] { v } else { 0.0 };
        }
    }
    if !(q.iter().all(|v| v.is_finite()) && crate::math::all_finite(&cov)) {
        return;
    }
    for i in 0..l.n {
        estimate.states[i] = State::new(q[4 * i], q[4 * i + 1], q[4 * i + 2], q[4 * i + 3]);
    }
    estimate.covariance = cov;
    estimate.exact_model_probability = w;
    if exact.rows > 0 {
        estimate.exact_model_misfit = exact.exact_chi2 / exact.rows as f64;
    }
    if latent {
        for i in 0..l.n {
            for a in 0..l.n_actuators[i] {
                let p0 = exact.full[CHAIN_DIM + l.slot_of[i][a]] * l.p_max[i];
                let p = &mut estimate.pressures[i][a];
                *p = p0 + (*p - p0) * (1.0 - w);
            }
        }
    }
}

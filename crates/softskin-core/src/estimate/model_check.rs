//! Is the model exact? Each tracked tick with measured pressures weighs two
//! hypotheses about the model by how well each predicted the sensors
//! (multiple-model adaptive estimation; issue 14, docs/estimation.md):
//!
//! - **exact**: the state is the model's own equilibrium under the
//!   measured pressures, `q0 = q - (I - dg/dq)^-1 e` (seed 000 eq. 17,
//!   linearised at the estimate; [`super::Estimate::predicted`]), and the
//!   sensors read `l_x(q0)` with their noise alone;
//! - **in error**: the filter's (spec section 7): the model's error `e`
//!   follows its prior carried from the last tick, so the sensors read
//!   `l_x` at the prior's state with the prior's spread added.
//!
//! Both predictive densities are Gaussian in the tick's linearisation (the
//! final one of the solve, at the estimate `q`):
//!
//! - exact: `nu_0 = y - l(q) + L T^-1 e`, covariance `R = sigma^2 I`;
//! - in error: `nu_1 = y - l(q) - L T^-1 (e_bar - e)`, covariance
//!   `S_1 = R + L T^-1 P_e T^-T L^T`,
//!
//! with `T = I - dg/dq`, `L = dl_x/dq` of the sensors used, `e_bar, P_e`
//! the model error's prior and `y` the readings. The probability that the
//! model is exact follows a two-state Markov chain (`switch` per tick
//! between the hypotheses) updated by the two likelihoods, and the estimate
//! the caller gets is the mixture of the two states. The filter itself
//! carries the "in error" posterior, so a model that is wrong is corrected
//! as before, while on a model the sensors cannot fault the estimate stays
//! on the model's own prediction instead of following the sensors' noise.

use super::tick::{equilibrium_jacobian, Linearised};
use super::Estimate;
use crate::segment::{Segment, MAX_PATHS};
use nalgebra::{Matrix4, SMatrix, SVector, Vector4};

/// The two hypotheses' log-likelihoods of a tick's readings (constants
/// they share dropped).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Evidence {
    /// The model is exact.
    pub exact: f64,
    /// The model has the filter's error.
    pub in_error: f64,
}

/// What the test needs from the tick.
pub(super) struct TickModel<'a> {
    pub seg: &'a Segment,
    /// The state components that are not pinned.
    pub free: &'a [bool],
    /// The final linearisation of the solve.
    pub lin: &'a Linearised,
    /// The readings (m) and which sensors the solve used.
    pub lengths: &'a [f64; MAX_PATHS],
    pub used: &'a [bool; MAX_PATHS],
    /// The sensors' noise this tick (m).
    pub sigma: f64,
    /// The model error's prior: mean and covariance (state units).
    pub prior_mean: Vector4<f64>,
    pub prior_cov: Matrix4<f64>,
}

/// The tick's evidence for each hypothesis; `None` where the equilibrium's
/// Jacobian or the predictive covariance cannot be factorised (the tick
/// then leaves the probability as it was).
pub(super) fn evidence(t: &TickModel) -> Option<Evidence> {
    let mut jac = equilibrium_jacobian(t.lin);
    let mut p_e = t.prior_cov;
    for a in 0..4 {
        if !t.free[a] {
            jac.row_mut(a).fill(0.0);
            jac.column_mut(a).fill(0.0);
            jac[(a, a)] = 1.0;
            p_e.row_mut(a).fill(0.0);
            p_e.column_mut(a).fill(0.0);
        }
    }
    let t_inv = jac.try_inverse()?;
    let mut e = Vector4::new(t.lin.z[0], t.lin.z[1], t.lin.z[2], t.lin.z[3]);
    let mut e_bar = t.prior_mean;
    for a in 0..4 {
        if !t.free[a] {
            e[a] = 0.0;
            e_bar[a] = 0.0;
        }
    }
    // the state moves of each hypothesis from the estimate
    let to_exact = -(t_inv * e);
    let to_prior = t_inv * (e_bar - e);
    let q_cov = t_inv * p_e * t_inv.transpose();
    let var = t.sigma * t.sigma;
    let mut s1 = SMatrix::<f64, MAX_PATHS, MAX_PATHS>::identity() * var;
    let mut nu1 = SVector::<f64, MAX_PATHS>::zeros();
    let mut rows = [Vector4::zeros(); MAX_PATHS];
    let mut chi0 = 0.0;
    let mut m = 0usize;
    for j in 0..t.seg.n_sensors() {
        if !t.used[j] {
            continue;
        }
        let k = t.seg.sensor_path(j).unwrap_or(0);
        let d = &t.lin.dl_dx[j];
        let mut l = Vector4::new(d[0], d[1], d[2], d[3]);
        for a in 0..4 {
            if !t.free[a] {
                l[a] = 0.0;
            }
        }
        let r = t.lengths[j] - t.lin.ev.paths[k].component_length;
        let nu0 = r - l.dot(&to_exact);
        chi0 += nu0 * nu0 / var;
        nu1[m] = r - l.dot(&to_prior);
        rows[m] = l;
        m += 1;
    }
    if m == 0 {
        return None;
    }
    for a in 0..m {
        for b in 0..m {
            s1[(a, b)] += rows[a].dot(&(q_cov * rows[b]));
        }
    }
    let chol = s1.cholesky()?;
    let white = chol.l().solve_lower_triangular(&nu1)?;
    let chi1 = white.norm_squared();
    // log det S_1 - log det R over the m rows used (the padding is var)
    let mut log_det = 0.0;
    let l = chol.l();
    for a in 0..m {
        log_det += 2.0 * libm::log(l[(a, a)]) - libm::log(var);
    }
    let ev = Evidence {
        exact: -0.5 * chi0,
        in_error: -0.5 * (chi1 + log_det),
    };
    (ev.exact.is_finite() && ev.in_error.is_finite()).then_some(ev)
}

/// The probability that the model is exact after a tick: the Markov
/// chain's step (`switch`, the probability per tick of moving between the
/// hypotheses) and Bayes' rule with the tick's evidence.
pub(super) fn update(probability: f64, switch: f64, evidence: Option<Evidence>) -> f64 {
    let before = probability * (1.0 - switch) + (1.0 - probability) * switch;
    let Some(ev) = evidence else {
        return before;
    };
    if before <= 0.0 {
        return 0.0;
    }
    // odds of "in error" against "exact"
    let log_odds = libm::log((1.0 - before) / before) + (ev.in_error - ev.exact);
    1.0 / (1.0 + libm::exp(log_odds.clamp(-700.0, 700.0)))
}

/// The estimate the caller gets: the mixture of the model's prediction
/// `q0` (weight `exact`; its covariance the measured pressures' noise,
/// `pressure_noise` in scaled units squared, through `dq*/dp`,
/// `sensitivity`) and the filter's state `q` (covariance `P_1`):
/// `q0 + (1 - w) (q - q0)`, covariance `w P_0 + (1 - w) P_1 + w (1 - w) d d^T`
/// with `d = q - q0`. Left as the filter's where there is no prediction.
pub(super) fn mix(
    estimate: &mut Estimate,
    exact: f64,
    sensitivity: &SMatrix<f64, 4, MAX_PATHS>,
    pressure_noise: f64,
) {
    let Some(q0) = estimate.predicted else {
        return;
    };
    let w = exact.clamp(0.0, 1.0);
    let q = estimate.state.to_vector();
    let d = q - q0.to_vector();
    let p0 = sensitivity * sensitivity.transpose() * pressure_noise;
    let mut cov = p0 * w + estimate.covariance * (1.0 - w) + d * d.transpose() * (w * (1.0 - w));
    // a pinned component stays pinned
    for a in 0..4 {
        if estimate.covariance[(a, a)] == 0.0 {
            cov.row_mut(a).fill(0.0);
            cov.column_mut(a).fill(0.0);
        }
    }
    let mixed = q0.to_vector() + d * (1.0 - w);
    let state = crate::state::State::from_vector(&mixed);
    if state.is_finite() && cov.iter().all(|v| v.is_finite()) {
        estimate.state = state;
        estimate.covariance = cov;
        estimate.exact_model_probability = w;
    }
}

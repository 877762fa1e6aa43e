//! Is the model exact? Each tracked tick weighs two hypotheses about the
//! model by how well each predicted the sensors (multiple-model adaptive
//! estimation; issue 14, docs/estimation.md):
//!
//! - **exact**: the model's error is zero, `e = q - g(q, p) = 0` (seed 000
//!   eq. 17): the state is the model's own equilibrium under the
//!   pressures, which keep their prior (measured, or the walk from the last
//!   estimate when unknown);
//! - **in error**: the filter's (spec section 7): `e` follows its prior
//!   carried from the last tick.
//!
//! Both are Gaussian in the tick's final linearisation at the estimate `x`
//! (the unknowns the tick solved for: the state, and the pressures when
//! unknown). With `z(x) = (e, p / P_max)` and its Jacobian `Z`, a prior
//! `z ~ N(m, P)` puts `x ~ N(x + Z^-1 (m - z(x)), Z^-1 P Z^-T)`, and the
//! sensors read `y = l(x) + D dx` (`D = dl_x/dx`) with noise `R = sigma^2
//! I`. The filter's prior is `(m, P)`; the exact model's the same with
//! the error block of `m` and `P` zero. Each gives the readings a
//! predictive density `N(l(x) + D dx_h, R + D Q_h D^T)`; the probability
//! that the model is exact follows a two-state Markov chain (`switch` per
//! tick between the hypotheses) updated by the two likelihoods, and the
//! estimate the caller gets mixes the exact model's posterior (the Kalman
//! update of its prior by the readings) with the filter's. The filter
//! carries its own posterior on, unmixed, so a wrong model is corrected as
//! before, while on a model the sensors cannot fault the estimate keeps to
//! the model instead of following the sensors' noise.

#![allow(clippy::needless_range_loop)]

use super::faults::MAX_WINDOW;
use super::tick::{Linearised, FULL};
use super::Estimate;
use crate::segment::{Segment, MAX_PATHS};
use crate::state::State;
use nalgebra::{Matrix4, SMatrix, SVector};

/// The two hypotheses' log-likelihoods of a tick's readings (constants
/// they share dropped), and the exact model's posterior.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Evidence {
    /// The model is exact.
    pub exact: f64,
    /// The model has the filter's error.
    pub in_error: f64,
    /// The exact model's posterior state and its covariance.
    pub state: State,
    pub covariance: Matrix4<f64>,
    /// Its pressures (Pa), where the tick estimated them.
    pub pressures: Option<[f64; MAX_PATHS]>,
    /// The readings' chi-square against the exact model's predictive
    /// density (its whitened innovations' squared norm; `rows` degrees of
    /// freedom where the model is exact), and the sensor rows in it.
    pub exact_chi2: f64,
    pub rows: usize,
    /// Per sensor in the tick (by index; NaN for one not used): its
    /// length as the exact model predicts it before this tick's readings,
    /// `l(x) + D dx_0` (m): the model's equilibrium under the pressures'
    /// prior, which a wrong reading does not pull.
    pub predicted_lengths: [f64; MAX_PATHS],
}

/// What the test needs from the tick.
pub(super) struct TickModel<'a> {
    pub seg: &'a Segment,
    /// The unknowns that are not held (pinned state components, absent
    /// actuators).
    pub free: &'a [bool; FULL],
    /// How many leading unknowns the tick solved for (4: the pressures
    /// measured; 8 or 12: with the pressures).
    pub size: usize,
    /// The final linearisation of the solve.
    pub lin: &'a Linearised,
    /// The readings (m) and which sensors the solve used.
    pub lengths: &'a [f64; MAX_PATHS],
    pub used: &'a [bool; MAX_PATHS],
    /// The sensors' noise this tick (m).
    pub sigma: f64,
    /// The tick's prior over `z` (its first `size` components).
    pub prior_mean: &'a SVector<f64, FULL>,
    pub prior_cov: &'a SMatrix<f64, FULL, FULL>,
    /// With the pressures measured (held): their noise seen through
    /// `dg/dp`, added to the error block (the exact model keeps it: the
    /// equilibrium under noisy pressures).
    pub prior_extra: Option<&'a Matrix4<f64>>,
}

/// The tick's evidence for each hypothesis; `None` where a matrix cannot
/// be factorised (the tick then leaves the probability as it was).
pub(super) fn evidence(t: &TickModel) -> Option<Evidence> {
    match t.size {
        4 => evidence_n::<4>(t),
        8 => evidence_n::<8>(t),
        _ => evidence_n::<FULL>(t),
    }
}

fn evidence_n<const N: usize>(t: &TickModel) -> Option<Evidence> {
    let active = |i: usize| t.free[i];
    let mut zj = t.lin.dz_dx.fixed_view::<N, N>(0, 0).into_owned();
    let mut p1 = t.prior_cov.fixed_view::<N, N>(0, 0).into_owned();
    let mut m1 = SVector::<f64, N>::zeros();
    let mut z = SVector::<f64, N>::zeros();
    for i in 0..N {
        m1[i] = t.prior_mean[i];
        z[i] = t.lin.z[i];
    }
    for i in 0..N {
        if !active(i) {
            zj.row_mut(i).fill(0.0);
            zj.column_mut(i).fill(0.0);
            zj[(i, i)] = 1.0;
            p1.row_mut(i).fill(0.0);
            p1.column_mut(i).fill(0.0);
            m1[i] = z[i];
        }
    }
    // the exact model: no error (its mean and spread zero; held pressures'
    // noise through dg/dp stays, the equilibrium's own spread), the
    // pressures' prior as the filter's
    let mut m0 = m1;
    let mut p0 = p1;
    for a in 0..4 {
        m0[a] = 0.0;
        for b in 0..N {
            p0[(a, b)] = 0.0;
            p0[(b, a)] = 0.0;
        }
    }
    if let Some(e) = t.prior_extra {
        for a in 0..4 {
            for b in 0..4 {
                if active(a) && active(b) {
                    p0[(a, b)] += e[(a, b)];
                    p1[(a, b)] += e[(a, b)];
                }
            }
        }
    }
    let zinv = zj.try_inverse()?;
    let shift = |m: &SVector<f64, N>| zinv * (m - z);
    let spread = |p: &SMatrix<f64, N, N>| {
        let q = zinv * p * zinv.transpose();
        0.5 * (q + q.transpose())
    };
    let (dx0, q0) = (shift(&m0), spread(&p0));
    let (dx1, q1) = (shift(&m1), spread(&p1));
    // the sensors used: residuals at the estimate and their rows of D
    let var = t.sigma * t.sigma;
    let mut d = SMatrix::<f64, MAX_PATHS, N>::zeros();
    let mut r = SVector::<f64, MAX_PATHS>::zeros();
    let mut m = 0usize;
    let mut sensor_of_row = [0usize; MAX_PATHS];
    for j in 0..t.seg.n_sensors() {
        if !t.used[j] {
            continue;
        }
        sensor_of_row[m] = j;
        let k = t.seg.sensor_path(j).unwrap_or(0);
        for c in 0..N {
            d[(m, c)] = if active(c) { t.lin.dl_dx[j][c] } else { 0.0 };
        }
        r[m] = t.lengths[j] - t.lin.ev.paths[k].component_length;
        m += 1;
    }
    if m == 0 {
        return None;
    }
    // (rows past the m used are zero in D and r)
    let g = d.transpose() * d;
    let h0 = predictive(&d, &g, &r, &dx0, &q0, var)?;
    let h1 = predictive(&d, &g, &r, &dx1, &q1, var)?;
    let (exact_chi2, nu0) = (h0.chi2, h0.nu);
    let mut predicted_lengths = [f64::NAN; MAX_PATHS];
    for a in 0..m {
        let j = sensor_of_row[a];
        predicted_lengths[j] = t.lengths[j] - nu0[a];
    }
    // a sensor's reading may be faulty on any tick, whatever the model:
    // each hypothesis's likelihood also takes the reading the exact model
    // predicts worst as a fault (drawn from a broad density about the
    // prediction, the other rows as before), so that one sensor going
    // wrong is not read as the model going wrong
    let suspect = (m >= 2)
        .then(|| (0..m).max_by(|&a, &b| nu0[a].abs().total_cmp(&nu0[b].abs())))
        .flatten();
    let sound = libm::log(1.0 - m as f64 * FAULT_PROBABILITY);
    // (per hypothesis: the density without the suspect reading, where its
    // fault could move the likelihood at all)
    let mut fault = 0.0;
    let mut row = SVector::<f64, N>::zeros();
    let (f0, f1) = match suspect {
        Some(a) => {
            row = d.row(a).transpose();
            // the faulty reading's log-density, less the constant the
            // sound rows share (-log(2 pi sigma^2) / 2)
            let z = nu0[a] / (FAULT_SPREAD * t.sigma);
            fault = libm::log(FAULT_PROBABILITY / FAULT_SPREAD) - 0.5 * z * z;
            (
                h0.without_row(a, &row, &q0, var, fault - sound),
                h1.without_row(a, &row, &q1, var, fault - sound),
            )
        }
        None => (None, None),
    };
    let robust = |whole: &Predictive<N>, part: &Option<Predictive<N>>| match part {
        Some(p) => log_add(sound + whole.log_likelihood, p.log_likelihood + fault),
        None => whole.log_likelihood,
    };
    let (exact, in_error) = (robust(&h0, &f0), robust(&h1, &f1));
    // the exact model's posterior: its prior moved by the Kalman gain
    // ([`predictive`]: `Q - Q D^T S^-1 D Q = Q - M^-1 Q G Q`), from the
    // sound rows where the fault explains the readings better
    let (h, g) = match &f0 {
        Some(f) if f.log_likelihood + fault > sound + h0.log_likelihood => {
            (f, g - row * row.transpose())
        }
        _ => (&h0, g),
    };
    let post = q0 - h.m_inv * (q0 * g * q0);
    let x = t.lin.x.fixed_rows::<N>(0).into_owned() + dx0 + h.gain;
    let state = State::new(x[0], x[1], x[2], x[3]);
    let mut covariance = post.fixed_view::<4, 4>(0, 0).into_owned();
    covariance = 0.5 * (covariance + covariance.transpose());
    let pressures = (N > 4).then(|| {
        let pmax = t.seg.max_pressure();
        let mut p = [0.0; MAX_PATHS];
        for i in 0..(N - 4).min(MAX_PATHS) {
            p[i] = (x[4 + i] * pmax).clamp(0.0, pmax);
        }
        p
    });
    let ev = Evidence {
        exact,
        in_error,
        state,
        covariance,
        pressures,
        exact_chi2,
        rows: m,
        predicted_lengths,
    };
    (exact.is_finite() && in_error.is_finite() && state.is_finite()).then_some(ev)
}

/// The probability per tick that a given sensor's reading is faulty, in
/// the hypotheses' likelihoods ([`evidence`]).
const FAULT_PROBABILITY: f64 = 1e-3;

/// A faulty reading's spread about the exact model's prediction, in
/// sensor sigmas: with [`FAULT_PROBABILITY`], a reading that a hypothesis
/// predicts worse than about 4.6 sigma (`z^2 / 2 > log(30 / 1e-3)`) is
/// likelier a fault than its own (docs/estimation.md, session 20).
const FAULT_SPREAD: f64 = 30.0;

/// Below this log-weight (1e-4) an alternative density is left out of a
/// likelihood (it would move the log-likelihood by less than 1e-4).
const NEGLIGIBLE: f64 = -9.21;

/// `log(exp(a) + exp(b))`.
fn log_add(a: f64, b: f64) -> f64 {
    let (hi, lo) = if a >= b { (a, b) } else { (b, a) };
    hi + libm::log1p(libm::exp(lo - hi))
}

/// One hypothesis's predictive density of the readings `r` (m; rows past
/// the sensors used zero, as in `d`), `N(D dx, S)` with `S = sigma^2 I +
/// D Q D^T`: its log-likelihood (constants the hypotheses share dropped),
/// chi-square, innovations and Kalman update.
struct Predictive<const N: usize> {
    /// `-(chi2 + log det(S / sigma^2)) / 2`.
    log_likelihood: f64,
    /// `nu^T S^-1 nu`.
    chi2: f64,
    /// The innovations `nu = r - D dx` (m).
    nu: SVector<f64, MAX_PATHS>,
    /// The update of the unknowns, `Q D^T S^-1 nu`.
    gain: SVector<f64, N>,
    /// `M^-1`, so that `Q D^T S^-1 D Q = M^-1 Q G Q`.
    m_inv: SMatrix<f64, N, N>,
    /// `b = D^T nu` (m^2 per unit of the unknowns).
    b: SVector<f64, N>,
    /// `log det(M / sigma^2)`.
    log_det: f64,
}

impl<const N: usize> Predictive<N> {
    /// The same density without reading `a` (`row`: its row of `D`, as a
    /// column): `M_a = M - (Q d) d^T` by Sherman and Morrison, `det M_a =
    /// det M (1 - d^T M^-1 Q d)`, `b_a = b - d nu_a`; O(N^2). `None` where
    /// the row carried all of the information (`1 - d^T M^-1 Q d` not
    /// positive), or where an alternative of log-weight `offset` against
    /// this density (the fault's, [`evidence`]) would move its
    /// log-likelihood by less than [`NEGLIGIBLE`]: the reading's own
    /// chi-square given the others is at most the whole `chi2`, so that
    /// weight is at most `exp(chi2 / 2 + log(1 / (1 - d^T M^-1 Q d)) / 2 +
    /// offset)`.
    fn without_row(
        &self,
        a: usize,
        row: &SVector<f64, N>,
        q: &SMatrix<f64, N, N>,
        var: f64,
        offset: f64,
    ) -> Option<Predictive<N>> {
        let u = q * row;
        let mu = self.m_inv * u;
        let c = 1.0 - row.dot(&mu);
        if !(c > 1e-12 && c.is_finite()) {
            return None;
        }
        if 0.5 * (self.chi2 - libm::log(c)) + offset < NEGLIGIBLE {
            return None;
        }
        let vm = row.transpose() * self.m_inv;
        let m_inv = self.m_inv + mu * vm / c;
        let mut nu = self.nu;
        let b = self.b - row * nu[a];
        nu[a] = 0.0;
        let gain = m_inv * (q * b);
        let chi2 = (nu.norm_squared() - b.dot(&gain)) / var;
        Some(Predictive::new(
            chi2,
            self.log_det + libm::log(c),
            nu,
            gain,
            m_inv,
            b,
        ))
    }

    /// The density from its parts; its log-likelihood `-(chi2 + log
    /// det(M / sigma^2)) / 2` (the constants the hypotheses share dropped).
    fn new(
        chi2: f64,
        log_det: f64,
        nu: SVector<f64, MAX_PATHS>,
        gain: SVector<f64, N>,
        m_inv: SMatrix<f64, N, N>,
        b: SVector<f64, N>,
    ) -> Self {
        Predictive {
            log_likelihood: -0.5 * (chi2 + log_det),
            chi2,
            nu,
            gain,
            m_inv,
            b,
            log_det,
        }
    }
}

/// [`Predictive`] worked in the unknowns' N x N space rather than the
/// readings' m x m: the push-through identity `Q D^T S^-1 = M^-1 Q D^T`
/// with `M = sigma^2 I + Q G`, `G = D^T D`, and Sylvester's `det S =
/// sigma^(2m) det(M / sigma^2)`, so `chi2 = (nu^T nu - b^T y) / sigma^2`
/// with `b = D^T nu`, `y = M^-1 Q b` (the gain). Neither needs `Q^-1`:
/// the exact model's `Q` is singular where its error is held at zero.
/// `var` is `sigma^2` (m^2); `None` where `M` is singular.
fn predictive<const N: usize>(
    d: &SMatrix<f64, MAX_PATHS, N>,
    g: &SMatrix<f64, N, N>,
    r: &SVector<f64, MAX_PATHS>,
    dx: &SVector<f64, N>,
    q: &SMatrix<f64, N, N>,
    var: f64,
) -> Option<Predictive<N>> {
    let nu = r - d * dx;
    let b = d.transpose() * nu;
    // M / sigma^2 = I + Q G / sigma^2
    let mut scaled = q * g / var;
    for a in 0..N {
        scaled[(a, a)] += 1.0;
    }
    let (det, scaled_inv) = inverse_with_determinant(&scaled)?;
    let m_inv = scaled_inv / var;
    let gain = m_inv * (q * b);
    // det(M / sigma^2) > 0 (the eigenvalues of Q G are >= 0)
    if !(det > 0.0 && det.is_finite()) {
        return None;
    }
    let chi2 = (nu.norm_squared() - b.dot(&gain)) / var;
    Some(Predictive::new(chi2, libm::log(det), nu, gain, m_inv, b))
}

/// The inverse of `a` and its determinant, by Gauss-Jordan elimination
/// with partial pivoting (nalgebra's LU wants a typenum dimension, which a
/// generic `N` is not); `None` where `a` is singular or not finite.
fn inverse_with_determinant<const N: usize>(
    a: &SMatrix<f64, N, N>,
) -> Option<(f64, SMatrix<f64, N, N>)> {
    let mut m = *a;
    let mut inv = SMatrix::<f64, N, N>::identity();
    let mut det = 1.0;
    for col in 0..N {
        let mut p = col;
        for r in col + 1..N {
            if m[(r, col)].abs() > m[(p, col)].abs() {
                p = r;
            }
        }
        let pivot = m[(p, col)];
        if !(pivot.abs() > 0.0 && pivot.is_finite()) {
            return None;
        }
        if p != col {
            m.swap_rows(p, col);
            inv.swap_rows(p, col);
            det = -det;
        }
        det *= pivot;
        for c in 0..N {
            m[(col, c)] /= pivot;
            inv[(col, c)] /= pivot;
        }
        for r in 0..N {
            let f = m[(r, col)];
            if r == col || f == 0.0 {
                continue;
            }
            for c in 0..N {
                m[(r, c)] -= f * m[(col, c)];
                inv[(r, c)] -= f * inv[(col, c)];
            }
        }
    }
    (det.is_finite() && crate::math::all_finite(&inv)).then_some((det, inv))
}

/// The test's belief over ticks: the probability that the model is exact
/// and what it was on each of the last [`MAX_WINDOW`] ticks, so that the
/// evidence of the ticks a sensor now found faulty was read on can be
/// withdrawn ([`Belief::withdraw`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Belief {
    /// The probability now.
    pub probability: f64,
    /// The probability entering each of the last ticks (a ring).
    history: [f64; MAX_WINDOW],
    next: usize,
    filled: usize,
}

impl Belief {
    /// Before any tick: `start`.
    pub const fn new(start: f64) -> Self {
        Self {
            probability: start,
            history: [start; MAX_WINDOW],
            next: 0,
            filled: 0,
        }
    }

    /// One tick: the Markov chain's step and the tick's evidence
    /// ([`update`]); 0 with the test off.
    pub(super) fn step(&mut self, switch: f64, evidence: Option<&Evidence>) {
        self.step_with(switch, evidence.map(|e| (e.exact, e.in_error)));
    }

    /// The same from the two log-likelihoods `(exact, in_error)` alone
    /// (the chain's test, `chain_estimate/model_check.rs`, shares the
    /// chain of beliefs).
    pub fn step_with(&mut self, switch: f64, likelihoods: Option<(f64, f64)>) {
        self.history[self.next] = self.probability;
        self.next = (self.next + 1) % MAX_WINDOW;
        self.filled = (self.filled + 1).min(MAX_WINDOW);
        self.probability = if switch > 0.0 {
            update(self.probability, switch, likelihoods)
        } else {
            0.0
        };
    }

    /// The highest probability over this tick and the last
    /// [`MAX_WINDOW`] (whether the model was believed exact before a
    /// sensor's disagreement built up).
    pub fn recent_max(&self) -> f64 {
        let mut m = self.probability;
        for back in 1..=self.filled {
            m = m.max(self.history[(self.next + MAX_WINDOW - back) % MAX_WINDOW]);
        }
        m
    }

    /// A sensor was found faulty this tick: its readings over the fault
    /// tests' longest window, the ticks in which its disagreement built up
    /// to the flag, also weighed the hypotheses, and a stuck or drifting
    /// sensor reads as a model error. Their evidence is withdrawn: the
    /// probability goes back to what it was entering the oldest of those
    /// ticks, where that is higher (the filter, likewise, drops its memory
    /// of the model error on such a tick and is solved again from a cold
    /// prior). A model that is wrong is found again within a few ticks.
    pub fn withdraw(&mut self) {
        if self.filled == 0 {
            return;
        }
        let oldest = (self.next + MAX_WINDOW - self.filled) % MAX_WINDOW;
        self.withdraw_to(self.history[oldest]);
    }

    /// The same back to `before`, the probability before the faulty
    /// sensor's readings went wrong, where that is known.
    pub fn withdraw_to(&mut self, before: f64) {
        self.probability = self.probability.max(before);
    }
}

/// The probability that the model is exact after a tick: the Markov
/// chain's step (`switch`, the probability per tick of moving between the
/// hypotheses) and Bayes' rule with the tick's evidence, its two
/// log-likelihoods `(exact, in_error)`.
fn update(probability: f64, switch: f64, likelihoods: Option<(f64, f64)>) -> f64 {
    let before = probability * (1.0 - switch) + (1.0 - probability) * switch;
    let Some((exact, in_error)) = likelihoods else {
        return before;
    };
    if before <= 0.0 {
        return 0.0;
    }
    // odds of "in error" against "exact"
    let log_odds = libm::log((1.0 - before) / before) + (in_error - exact);
    1.0 / (1.0 + libm::exp(log_odds.clamp(-700.0, 700.0)))
}

/// The estimate the caller gets: the mixture of the exact model's
/// posterior `q0` (weight `w`, covariance `P_0`) and the filter's `q`
/// (covariance `P_1`): `q0 + (1 - w) (q - q0)`, covariance `w P_0 + (1 -
/// w) P_1 + w (1 - w) d d^T` with `d = q - q0`; the estimated pressures,
/// where the tick estimated them, mixed the same way (their spreads stay
/// the filter's).
pub(super) fn mix(estimate: &mut Estimate, w: f64, exact: &Evidence) {
    let w = w.clamp(0.0, 1.0);
    let q0 = exact.state.to_vector();
    let d = estimate.state.to_vector() - q0;
    let mut cov = exact.covariance * w
        + estimate.covariance * (1.0 - w)
        + d * d.transpose() * (w * (1.0 - w));
    // a pinned component stays pinned
    for a in 0..4 {
        if estimate.covariance[(a, a)] == 0.0 {
            cov.row_mut(a).fill(0.0);
            cov.column_mut(a).fill(0.0);
        }
    }
    let state = State::from_vector(&(q0 + d * (1.0 - w)));
    if !(state.is_finite() && crate::math::all_finite(&cov)) {
        return;
    }
    estimate.state = state;
    estimate.covariance = cov;
    estimate.exact_model_probability = w;
    if let Some(p0) = exact.pressures {
        for (p, e) in estimate.pressures.iter_mut().zip(p0.iter()) {
            *p = e + (*p - e) * (1.0 - w);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::random::SplitMix64;

    /// A random predictive problem over `m` readings of 4 unknowns:
    /// sensitivities `D` (m), residuals `r` (m), a spread `Q` (singular
    /// where `singular`: the first two rows and columns held, as the exact
    /// model's error block) and a shift `dx`.
    #[allow(clippy::type_complexity)]
    fn random_problem(
        rng: &mut SplitMix64,
        m: usize,
        singular: bool,
    ) -> (
        SMatrix<f64, MAX_PATHS, 4>,
        SVector<f64, MAX_PATHS>,
        SMatrix<f64, 4, 4>,
        SVector<f64, 4>,
    ) {
        let mut d = SMatrix::<f64, MAX_PATHS, 4>::zeros();
        let mut r = SVector::<f64, MAX_PATHS>::zeros();
        for a in 0..m {
            for c in 0..4 {
                d[(a, c)] = 1e-3 * rng.normal();
            }
            r[a] = 1e-4 * rng.normal();
        }
        let mut l = SMatrix::<f64, 4, 4>::zeros();
        for a in 0..4 {
            for c in 0..=a {
                l[(a, c)] = rng.normal();
            }
        }
        let mut q = l * l.transpose();
        if singular {
            for a in 0..2 {
                q.row_mut(a).fill(0.0);
                q.column_mut(a).fill(0.0);
            }
        }
        let dx = SVector::<f64, 4>::from_fn(|_, _| 0.1 * rng.normal());
        (d, r, q, dx)
    }

    /// The N x N form against the readings' m x m one (a Cholesky of `S`)
    /// on random sensitivities and priors, one of them singular (the exact
    /// model's, its error block held at zero).
    #[test]
    fn the_push_through_form_is_the_predictive_density() {
        let mut rng = SplitMix64::new(14);
        for case in 0..50 {
            let m = 1 + case % MAX_PATHS;
            let (d, r, q, dx) = random_problem(&mut rng, m, case % 2 == 0);
            let var = 1e-8;
            let g = d.transpose() * d;
            let p = predictive(&d, &g, &r, &dx, &q, var).unwrap();
            // direct: S over the m rows (padded with var)
            let mut s = d * q * d.transpose();
            for a in 0..MAX_PATHS {
                s[(a, a)] += var;
            }
            let chol = s.cholesky().unwrap();
            let nu = r - d * dx;
            let chi2 = nu.dot(&chol.solve(&nu));
            let mut log_det = 0.0;
            for a in 0..m {
                log_det += 2.0 * libm::log(chol.l()[(a, a)]) - libm::log(var);
            }
            let gain = q * d.transpose() * chol.solve(&nu);
            let qd = q * d.transpose();
            let post = q - qd * chol.solve(&qd.transpose());
            let close = |a: f64, b: f64, what: &str| {
                assert!(
                    (a - b).abs() <= 1e-8 * (1.0 + b.abs()),
                    "case {case} (m = {m}): {what} {a} against {b}"
                );
            };
            close(p.chi2, chi2, "chi2");
            close(p.log_likelihood, -0.5 * (chi2 + log_det), "log-likelihood");
            for c in 0..4 {
                close(p.gain[c], gain[c], "gain");
                for c2 in 0..4 {
                    close(
                        (q - p.m_inv * (q * g * q))[(c, c2)],
                        post[(c, c2)],
                        "posterior",
                    );
                }
            }
        }
    }

    /// A reading left out by the rank-one downdate against the density
    /// worked afresh over the other rows, on random problems (the exact
    /// model's singular spread among them).
    #[test]
    fn a_reading_left_out_is_the_density_of_the_others() {
        let mut rng = SplitMix64::new(20);
        for case in 0..60 {
            let m = 2 + case % (MAX_PATHS - 1);
            let (d, r, q, dx) = random_problem(&mut rng, m, case % 2 == 0);
            let var = 1e-8;
            let whole = predictive(&d, &(d.transpose() * d), &r, &dx, &q, var).unwrap();
            let a = case % m;
            let row = d.row(a).transpose();
            let fast = whole.without_row(a, &row, &q, var, f64::INFINITY).unwrap();
            let (mut da, mut ra) = (d, r);
            da.row_mut(a).fill(0.0);
            ra[a] = 0.0;
            let slow = predictive(&da, &(da.transpose() * da), &ra, &dx, &q, var).unwrap();
            let close = |x: f64, y: f64, what: &str| {
                assert!(
                    (x - y).abs() <= 1e-8 * (1.0 + y.abs()),
                    "case {case} (m = {m}, row {a}): {what} {x} against {y}"
                );
            };
            close(fast.chi2, slow.chi2, "chi2");
            close(fast.log_likelihood, slow.log_likelihood, "log-likelihood");
            for c in 0..4 {
                close(fast.gain[c] * 1e4, slow.gain[c] * 1e4, "gain");
                for c2 in 0..4 {
                    close(fast.m_inv[(c, c2)] * var, slow.m_inv[(c, c2)] * var, "M^-1");
                }
            }
        }
    }

    #[test]
    fn a_singular_matrix_has_no_inverse() {
        let a = SMatrix::<f64, 3, 3>::new(1.0, 2.0, 3.0, 2.0, 4.0, 6.0, 0.0, 1.0, 1.0);
        assert!(inverse_with_determinant(&a).is_none());
        let b = SMatrix::<f64, 3, 3>::new(0.0, 2.0, 1.0, 1.0, 0.0, 0.0, 0.0, 3.0, 4.0);
        let (det, inv) = inverse_with_determinant(&b).unwrap();
        assert!((det - b.determinant()).abs() < 1e-12);
        assert!((inv * b - SMatrix::<f64, 3, 3>::identity()).norm() < 1e-12);
    }
}

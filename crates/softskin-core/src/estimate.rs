//! The state estimator: measured sensor lengths (and, where known, the
//! pressures) -> the state whose modelled sensor lengths match (seed 000
//! section 3.2.3; spec section 7), every tick of a control loop.
//!
//! Each tick solves a maximum a posteriori problem over the state `q` with
//! the fixed-size Levenberg-Marquardt solver ([`crate::solver`]):
//!
//! - sensor rows `(l_model,j(q) - l_meas,j) / sigma_s` for the valid
//!   sensors, under a robust loss (Huber by default) so that an
//!   unresponsive or faulty sensor is down-weighted and flagged;
//! - a random-walk prior from the previous estimate, `q ~ N(q_prev, P_prev + Q)`
//!   (an iterated extended Kalman filter in information form); when this
//!   tick and the last have a mechanics prediction, the walk is on the
//!   model's error `q - q_mech(P)`: its mean is `q_prev + q_mech(P) -
//!   q_mech(P_prev)`, so that the estimate does not lag a pressure change
//!   (issue 14);
//! - when the pressures are known, a prior from the mechanics prediction,
//!   `q ~ N(q_mech(P), diag(sigma_mech^2))`, whose state also starts the
//!   iteration.
//!
//! The modelled sensor length is the component length `l_x` of the sensor's
//! path (eq. 14), which depends on the path's tension through the interface
//! spring: with the pressures unknown, the last known pressures (or zero)
//! stand in for the actuators' share. The sensors' plastic strain memory is
//! carried from tick to tick (committed from the modelled lengths at each
//! estimate).
//!
//! Nothing is allocated after [`Estimator::new`].

use crate::mechanics::{self, MechanicsError};
use crate::resultant::{evaluate_guided, evaluate_near, Evaluation, PathState};
use crate::segment::{Segment, MAX_PATHS};
use crate::sensor::SensorMemory;
use crate::solver::{
    covariance_analysis, Bounds, LeastSquaresProblem, LevenbergMarquardt, Loss, Report,
    Settings as SolverSettings,
};
use crate::state::State;
use nalgebra::{Matrix4, SMatrix, SVector, Vector4};

/// Largest residual `max |q - g(q)|` (state units) of the last tick's
/// equilibrium under this tick's pressures for which one Newton step stands
/// in for the mechanics solve (its error is then about 1e-3 or less, against
/// a prior sigma of order 1).
const NEWTON_PREDICTION_RANGE: f64 = 0.5;

/// Largest pressure change, as a fraction of `P_max` (about 5 kPa), over
/// which the last tick's linearised equilibrium stands in for a prediction
/// (a control loop's tick-to-tick change). Its error grows with the square of
/// the change and shows where the sensors see little (the prior then rules):
/// larger changes take the Newton step or the full solve.
const LINEAR_PREDICTION_RANGE: f64 = 0.03;

/// Residual rows: 8 sensors, 4 random-walk prior, 4 mechanics prior.
const ROWS: usize = MAX_PATHS + 8;

/// Settings of the estimator. Units: m for lengths, the state's units
/// (1/m, -, rad) for state standard deviations.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settings {
    /// Standard deviation of a sensor length measurement (m).
    pub sensor_noise: f64,
    /// Robust loss on the normalised sensor residuals `r / sigma_s`. The
    /// default, Huber at 3 sigma, is convex and leaves Gaussian residuals
    /// unweighted (so the covariance stays honest), while a sensor tens of
    /// sigma off gets a weight of a few per cent.
    pub loss: Loss,
    /// Per-tick standard deviation of the state's random walk
    /// `(kx, ky, lambda, alpha_max)` (of the model's error `q - q_mech(P)`
    /// while the pressures are known); `None`: no prior from the previous
    /// estimate (every tick stands alone).
    pub process_noise: Option<[f64; 4]>,
    /// Standard deviation of the mechanics prediction's error; `None`: the
    /// pressures only set the actuators' share of the interface stretch.
    pub mechanics_prior: Option<[f64; 4]>,
    /// A sensor whose final robust weight falls below this is flagged.
    pub flag_weight: f64,
    /// Solve again without the flagged sensors (from the first solution),
    /// so that an outlier's bounded but non-zero pull under Huber's loss
    /// does not bias the estimate, and the covariance carries no
    /// information from it.
    pub drop_flagged: bool,
    /// Relative eigenvalue threshold under which a direction counts as not
    /// pinned down: by the data (the estimate's `data_rank`), and, for a
    /// warm tick's linearised start, by the data and the priors (the start
    /// does not move along such a direction).
    pub rank_tolerance: f64,
    /// The least-squares solver's settings (loss and robust rows are set by
    /// the estimator).
    pub solver: SolverSettings,
    /// The mechanics solve behind the mechanics prior.
    pub mechanics: mechanics::Settings,
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            sensor_noise: 1e-4,
            loss: Loss::Huber(3.0),
            process_noise: Some([2.0, 2.0, 0.01, 0.05]),
            mechanics_prior: Some([1.0, 1.0, 0.01, 0.05]),
            flag_weight: 0.25,
            drop_flagged: true,
            rank_tolerance: 1e-9,
            solver: SolverSettings {
                max_iterations: 100,
                gradient_tolerance: 1e-10,
                // a minimum can sit on an actuator's slack/taut kink, where
                // the gradient test cannot pass: the step test ends it
                step_tolerance: 1e-10,
                cost_change_tolerance: 1e-14,
                // no step could move the state by more than ~1e-5 of its
                // standard deviation
                min_predicted_decrease: 1e-10,
                cost_threshold: 1e-16,
                initial_mu: 1e-8,
                eager_jacobian: true,
                ..SolverSettings::default()
            },
            mechanics: mechanics::Settings::default(),
        }
    }
}

/// One tick's measurement. Sensors are numbered in path order.
#[derive(Clone, Copy, Debug)]
pub struct Measurement<'a> {
    /// Measured sensor lengths (m), one per sensor.
    pub lengths: &'a [f64],
    /// Which lengths are valid (missing samples are normal); `None`: all.
    pub valid: Option<&'a [bool]>,
    /// Actuator pressures (Pa), one per actuator, when known.
    pub pressures: Option<&'a [f64]>,
}

/// Why a tick produced no estimate.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum EstimateError {
    /// The number of lengths or flags is not the number of sensors.
    #[error("expected {expected} sensor lengths, got {got}")]
    SensorCount {
        /// Sensors of the segment.
        expected: usize,
        /// Values given.
        got: usize,
    },
    /// A length marked valid is not finite or not positive.
    #[error("sensor {index}: length must be finite and > 0, got {value}")]
    BadLength {
        /// Sensor index.
        index: usize,
        /// The value.
        value: f64,
    },
    /// The pressures are unusable.
    #[error("pressures: {0}")]
    Pressures(crate::error::ModelError),
    /// The settings are unusable (non-positive noise, ...).
    #[error("estimator settings: {0}")]
    Settings(&'static str),
    /// The least-squares solve did not converge; `last` is not an estimate.
    #[error("estimate did not converge: {:?} after {} iterations", report.status, report.iterations)]
    NotConverged {
        /// The solver's report.
        report: Report,
        /// The final iterate.
        last: State,
    },
}

/// One tick's estimate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Estimate {
    /// The estimated state.
    pub state: State,
    /// Posterior covariance of the state (state units squared), priors
    /// included; a pinned component (feature off) has zero variance.
    pub covariance: Matrix4<f64>,
    /// Information about the state from the sensors alone, `J^T W J`.
    pub data_information: Matrix4<f64>,
    /// Rank of `data_information`: below the number of free state
    /// components, the sensors no longer pin some direction down (see
    /// [`Estimate::unconstrained_directions`]).
    pub data_rank: usize,
    /// Eigenvalues of `data_information`, largest first.
    pub data_eigenvalues: Vector4<f64>,
    /// Its eigenvectors (columns, in the order of the eigenvalues).
    pub data_eigenvectors: Matrix4<f64>,
    /// Per sensor: measured minus modelled length (m); NaN where missing.
    pub residuals: [f64; MAX_PATHS],
    /// Per sensor: final robust weight (1 for an inlier, 0 where missing or
    /// dropped as flagged).
    pub weights: [f64; MAX_PATHS],
    /// Per sensor: the modelled length at the estimate (m).
    pub modelled_lengths: [f64; MAX_PATHS],
    /// Bit `j` set: sensor `j` was down-weighted below `flag_weight`.
    pub flagged: u8,
    /// Number of sensors.
    pub n_sensors: usize,
    /// The mechanics prediction used as prior, if any: the equilibrium, or,
    /// on a warm tick whose pressures moved little, one Newton step toward it
    /// from the last tick's (see [`crate::mechanics::newton_predict`]).
    pub predicted: Option<State>,
    /// The solver's report.
    pub report: Report,
    /// The sensor memory after committing this tick.
    pub memory: SensorMemory,
}

impl Estimate {
    /// The unit directions of state space (in state units) that the sensors
    /// do not pin down: eigenvectors of the data information beyond its rank.
    pub fn unconstrained_directions(&self) -> impl Iterator<Item = Vector4<f64>> + '_ {
        (self.data_rank..4).map(|i| self.data_eigenvectors.column(i).into_owned())
    }
    /// True when sensor `j` is flagged as unresponsive or faulty.
    pub fn is_flagged(&self, j: usize) -> bool {
        j < 8 && self.flagged & (1 << j) != 0
    }
}

/// The MAP problem of one tick.
struct Tick<'a> {
    seg: &'a Segment,
    pressures: &'a [f64],
    memory: &'a SensorMemory,
    /// Path of each sensor.
    sensor_path: [usize; MAX_PATHS],
    n_sensors: usize,
    lengths: [f64; MAX_PATHS],
    valid: [bool; MAX_PATHS],
    inv_sigma: f64,
    /// Random-walk prior: mean and `L^T` with `L L^T` its information.
    walk: Option<(Vector4<f64>, Matrix4<f64>)>,
    /// Mechanics prior: mean and `1/sigma`.
    mech: Option<(Vector4<f64>, Vector4<f64>)>,
    /// Last evaluation (interface split guesses), its point, and whether it
    /// carried its Jacobian.
    near: Option<Evaluation>,
    near_x: Option<(SVector<f64, 4>, bool)>,
    /// Before the first evaluation: the last tick's final path states.
    guess: Option<[PathState; MAX_PATHS]>,
    /// The actuators' kink data of the last evaluations with their
    /// Jacobian (newest at `kinks_next - 1`), for [`LeastSquaresProblem::kink`].
    kinks: [Option<Kinks>; KINK_MEMORY],
    kinks_next: usize,
    /// Evaluations made for the kink data alone (counted in the report).
    extra_evaluations: u32,
}

/// How many evaluations' kink data a tick keeps.
const KINK_MEMORY: usize = 4;

/// Each pressurised actuator's distance from its slack/taut kink (eq. 10's
/// clamp at zero force) at a point: `c_k = F_poly(P_k, l_x)` (N; > 0 taut),
/// and its gradient in the state (N per state unit).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Kinks {
    x: SVector<f64, 4>,
    c: [f64; MAX_PATHS],
    grad: [[f64; 4]; MAX_PATHS],
    /// Bit `k`: path `k` has a pressurised actuator (and so a kink).
    active: u8,
}

impl Kinks {
    /// The kink data of evaluation `ev` (with its Jacobian) at `x`, from
    /// its path states' force polynomials.
    fn of(seg: &Segment, ev: &Evaluation, x: &SVector<f64, 4>) -> Self {
        let mut k = Kinks {
            x: *x,
            c: [0.0; MAX_PATHS],
            grad: [[0.0; 4]; MAX_PATHS],
            active: 0,
        };
        for p in 0..seg.n_paths() {
            let ps = &ev.paths[p];
            if ps.pressure <= 0.0 || seg.path(p).is_none_or(|path| path.actuator.is_none()) {
                continue;
            }
            k.c[p] = ps.force_polynomial;
            let f = ps.force_polynomial_slope * ps.dlx_dlk;
            for j in 0..4 {
                k.grad[p][j] = f * ev.dl_dq[p][j];
            }
            k.active |= 1 << p;
        }
        k
    }
}

impl LeastSquaresProblem<4, ROWS> for Tick<'_> {
    fn evaluate(
        &mut self,
        x: &SVector<f64, 4>,
        r: &mut SVector<f64, ROWS>,
        j: Option<&mut SMatrix<f64, ROWS, 4>>,
    ) -> bool {
        if x[2].is_nan() || x[2] <= 0.0 || !x.iter().all(|v| v.is_finite()) {
            return false;
        }
        let jac_given = j.is_some();
        let q = State::from_vector(x);
        let ev = match &self.near {
            Some(near) => evaluate_near(
                self.seg,
                &q,
                self.pressures,
                self.memory,
                j.is_some(),
                Some(near),
            ),
            None => evaluate_guided(
                self.seg,
                &q,
                self.pressures,
                self.memory,
                j.is_some(),
                self.guess.as_ref(),
            ),
        };
        r.fill(0.0);
        for s in 0..self.n_sensors {
            if self.valid[s] {
                let p = &ev.paths[self.sensor_path[s]];
                r[s] = (p.component_length - self.lengths[s]) * self.inv_sigma;
            }
        }
        if let Some((m, lt)) = &self.walk {
            let d = lt * (x - m);
            for i in 0..4 {
                r[MAX_PATHS + i] = d[i];
            }
        }
        if let Some((m, inv)) = &self.mech {
            for i in 0..4 {
                r[MAX_PATHS + 4 + i] = (x[i] - m[i]) * inv[i];
            }
        }
        if let Some(jac) = j {
            jac.fill(0.0);
            for s in 0..self.n_sensors {
                if self.valid[s] {
                    let k = self.sensor_path[s];
                    let f = ev.paths[k].dlx_dlk * self.inv_sigma;
                    for c in 0..4 {
                        jac[(s, c)] = f * ev.dl_dq[k][c];
                    }
                }
            }
            if let Some((_, lt)) = &self.walk {
                for a in 0..4 {
                    for c in 0..4 {
                        jac[(MAX_PATHS + a, c)] = lt[(a, c)];
                    }
                }
            }
            if let Some((_, inv)) = &self.mech {
                for i in 0..4 {
                    jac[(MAX_PATHS + 4 + i, i)] = inv[i];
                }
            }
        }
        if jac_given {
            self.kinks[self.kinks_next % KINK_MEMORY] = Some(Kinks::of(self.seg, &ev, x));
            self.kinks_next = self.kinks_next.wrapping_add(1);
        }
        self.near = Some(ev);
        self.near_x = Some((
            *x,
            ev.dg_dq != Matrix4::zeros() || ev.dl_dq != [[0.0; 4]; MAX_PATHS],
        ));
        true
    }

    /// The first pressurised actuator that is taut at one of `x` and
    /// `candidate` and slack at the other: its kink `F_poly(P, l_x(q)) = 0`
    /// linearised at `x`.
    fn kink(
        &mut self,
        x: &SVector<f64, 4>,
        candidate: &SVector<f64, 4>,
    ) -> Option<(f64, SVector<f64, 4>)> {
        let find = |kinks: &[Option<Kinks>; KINK_MEMORY], at: &SVector<f64, 4>| {
            kinks.iter().flatten().find(|k| k.x == *at).copied()
        };
        let cand = find(&self.kinks, candidate)?;
        let at_x = match find(&self.kinks, x) {
            Some(k) => k,
            None => {
                // (not kept: evaluate it again, and say so in the report)
                let q = State::from_vector(x);
                let ev = evaluate_near(self.seg, &q, self.pressures, self.memory, true, None);
                self.extra_evaluations += 1;
                Kinks::of(self.seg, &ev, x)
            }
        };
        // crossing: the sides differ, or x sits on the kink compared with
        // how far the step moves across it (the side of a point on the kink
        // is a matter of rounding and of which side the split's slope came from)
        (0..self.seg.n_paths())
            .find(|&p| {
                let (cx, cc) = (at_x.c[p], cand.c[p]);
                at_x.active & cand.active & (1 << p) != 0
                    && ((cx > 0.0) != (cc > 0.0) || cx.abs() <= 1e-3 * (cc - cx).abs())
            })
            .map(|p| (at_x.c[p], SVector::<f64, 4>::from(at_x.grad[p])))
            .filter(|(_, g)| g.iter().any(|v| *v != 0.0))
    }
}

/// The state estimator: the model, its settings, the solver's workspace,
/// the previous estimate and the sensors' memory.
#[derive(Clone, Debug)]
pub struct Estimator {
    segment: Segment,
    settings: Settings,
    solver: LevenbergMarquardt<4, ROWS>,
    last: Option<(State, Matrix4<f64>)>,
    memory: SensorMemory,
    last_pressures: [f64; MAX_PATHS],
    warm_mechanics: Option<State>,
    /// The mechanics equilibrium linearised at the last estimate (under the
    /// last tick's pressures): `q*(P) ~ c + D (P - P_last)`, from that tick's
    /// final evaluation; it predicts the next tick's mechanics prior without
    /// an evaluation of its own.
    linear: Option<LinearPrediction>,
    /// The sensor model linearised at the last estimate, from that tick's
    /// final evaluation: it predicts the next tick's estimate, the start of
    /// its iteration, without an evaluation of its own.
    fit: Option<LinearFit>,
    /// The last tick's mechanics prediction, when it had one: the random
    /// walk is on the model's error `q - q_mech(P)`, so its mean moves with
    /// the prediction from one tick to the next.
    last_predicted: Option<State>,
}

/// The modelled sensor lengths near the last estimate `x`:
/// `l_j(q, P) ~ l_j + J_j (q - x) + dl_j/dP (P - p)` (m; per sensor).
#[derive(Clone, Copy, Debug, PartialEq)]
struct LinearFit {
    x: Vector4<f64>,
    lengths: [f64; MAX_PATHS],
    jacobian: [[f64; 4]; MAX_PATHS],
    /// `dl_x/dP` of the sensor's path at fixed path length, `-(dT/dP)/k_int`
    /// (eq. 14), for the actuator on it, if any: (actuator, m/Pa).
    dl_dp: [Option<(usize, f64)>; MAX_PATHS],
    /// The final robust weights.
    weights: [f64; MAX_PATHS],
    p: [f64; MAX_PATHS],
    /// The final evaluation's path states (guesses for the interface splits).
    paths: [PathState; MAX_PATHS],
}

/// `q*(P) ~ c + D (P - p)` (state units; `D` per Pa).
#[derive(Clone, Copy, Debug, PartialEq)]
struct LinearPrediction {
    c: Vector4<f64>,
    d: SMatrix<f64, 4, MAX_PATHS>,
    p: [f64; MAX_PATHS],
    /// `|g(q) - q|` at the linearisation point (state units).
    residual: f64,
}

impl Estimator {
    /// An estimator for `segment`; the sensor memory starts from the model's
    /// `max_length`s.
    pub fn new(segment: Segment, settings: Settings) -> Result<Self, EstimateError> {
        if !(settings.sensor_noise > 0.0 && settings.sensor_noise.is_finite()) {
            return Err(EstimateError::Settings(
                "sensor_noise must be finite and > 0",
            ));
        }
        let positive = |v: &[f64; 4]| v.iter().all(|x| *x > 0.0 && x.is_finite());
        if settings.process_noise.is_some_and(|v| !positive(&v)) {
            return Err(EstimateError::Settings(
                "process_noise must be finite and > 0",
            ));
        }
        if settings.mechanics_prior.is_some_and(|v| !positive(&v)) {
            return Err(EstimateError::Settings(
                "mechanics_prior must be finite and > 0",
            ));
        }
        if !settings.loss.is_valid() || !settings.solver.is_valid() {
            return Err(EstimateError::Settings("invalid loss or solver settings"));
        }
        let mut solver_settings = settings.solver;
        solver_settings.loss = settings.loss;
        solver_settings.robust_residuals = MAX_PATHS;
        let f = segment.features();
        let lo = Vector4::new(
            f64::NEG_INFINITY,
            f64::NEG_INFINITY,
            if f.compressibility { 1e-3 } else { 1.0 },
            if f.twist { f64::NEG_INFINITY } else { 0.0 },
        );
        let hi = Vector4::new(
            f64::INFINITY,
            f64::INFINITY,
            if f.compressibility {
                f64::INFINITY
            } else {
                1.0
            },
            if f.twist { f64::INFINITY } else { 0.0 },
        );
        let bounds = Bounds::new(lo, hi).map_err(|_| EstimateError::Settings("bounds"))?;
        Ok(Self {
            memory: segment.initial_memory(),
            segment,
            settings,
            solver: LevenbergMarquardt::with_bounds(solver_settings, bounds),
            last: None,
            last_pressures: [0.0; MAX_PATHS],
            warm_mechanics: None,
            last_predicted: None,
            linear: None,
            fit: None,
        })
    }

    /// The segment.
    pub fn segment(&self) -> &Segment {
        &self.segment
    }
    /// The settings.
    pub fn settings(&self) -> &Settings {
        &self.settings
    }
    /// The sensors' strain memory as carried now.
    pub fn memory(&self) -> &SensorMemory {
        &self.memory
    }
    /// Replaces the sensors' strain memory.
    pub fn set_memory(&mut self, memory: SensorMemory) {
        self.memory = memory;
    }
    /// The previous estimate's state and covariance, if any.
    pub fn last(&self) -> Option<&(State, Matrix4<f64>)> {
        self.last.as_ref()
    }
    /// Forgets the previous estimate (the next tick is a cold start); the
    /// sensor memory is kept.
    pub fn reset(&mut self) {
        self.last = None;
        self.last_predicted = None;
        self.warm_mechanics = None;
        self.linear = None;
        self.fit = None;
    }

    /// Estimates the state of one tick; on success the estimate becomes the
    /// prior of the next tick and the sensor memory moves.
    pub fn estimate(&mut self, m: &Measurement) -> Result<Estimate, EstimateError> {
        let seg = &self.segment;
        let n = seg.n_sensors();
        if m.lengths.len() != n {
            return Err(EstimateError::SensorCount {
                expected: n,
                got: m.lengths.len(),
            });
        }
        let mut valid = [false; MAX_PATHS];
        match m.valid {
            Some(v) if v.len() != n => {
                return Err(EstimateError::SensorCount {
                    expected: n,
                    got: v.len(),
                })
            }
            Some(v) => valid[..n].copy_from_slice(v),
            None => valid[..n].fill(true),
        }
        let mut lengths = [0.0; MAX_PATHS];
        for (j, &l) in m.lengths.iter().enumerate() {
            if valid[j] && !(l.is_finite() && l > 0.0) {
                return Err(EstimateError::BadLength { index: j, value: l });
            }
            lengths[j] = l;
        }
        let mut sensor_path = [0; MAX_PATHS];
        for (j, sp) in sensor_path.iter_mut().enumerate().take(n) {
            *sp = seg.sensor_path(j).unwrap_or(0);
        }
        let na = seg.n_actuators();
        if let Some(p) = m.pressures {
            mechanics::check_pressures(seg, p).map_err(EstimateError::Pressures)?;
            self.last_pressures[..na].copy_from_slice(p);
        }
        let pressures = self.last_pressures;
        let pressures = &pressures[..na];

        // The mechanics prediction: prior and starting point.
        let mut predicted = None;
        let mut mech = None;
        if let (Some(p), Some(sigma)) = (m.pressures, self.settings.mechanics_prior) {
            // Warm and near: one Newton step from the last tick's
            // equilibrium predicts this one to about the square of the change,
            // far inside the prior's sigma; else a full solve.
            let linear = self.linear.and_then(|lp| {
                let pmax = seg.max_pressure();
                let mut dp = SVector::<f64, MAX_PATHS>::zeros();
                for i in 0..na {
                    dp[i] = p[i] - lp.p[i];
                }
                // near: a small pressure change from an estimate near its equilibrium
                (dp.amax() <= LINEAR_PREDICTION_RANGE * pmax
                    && lp.residual < NEWTON_PREDICTION_RANGE)
                    .then(|| State::from_vector(&(lp.c + lp.d * dp)))
                    .filter(|q| q.is_finite() && q.lambda > 0.0)
            });
            let predicted_near = linear.or_else(|| {
                self.warm_mechanics.and_then(|w| {
                    mechanics::newton_predict(seg, p, &self.memory, &w, &self.settings.mechanics)
                        .ok()
                        .filter(|(_, res)| *res < NEWTON_PREDICTION_RANGE)
                        .map(|(q, _)| q)
                })
            });
            let solved = match predicted_near {
                Some(q) => Ok(q),
                None => mechanics::solve(
                    seg,
                    p,
                    &self.memory,
                    self.warm_mechanics.as_ref(),
                    &self.settings.mechanics,
                )
                .map(|eq| eq.state),
            };
            match solved {
                Ok(q) => {
                    predicted = Some(q);
                    self.warm_mechanics = Some(q);
                    mech = Some((q.to_vector(), Vector4::from(sigma.map(|s| 1.0 / s))));
                }
                Err(MechanicsError::Input(e)) => return Err(EstimateError::Pressures(e)),
                // No equilibrium: estimate from the sensors and the walk alone.
                Err(MechanicsError::NotConverged { .. }) => self.warm_mechanics = None,
            }
        }
        // The walk is on the model's error (issue 14): with a prediction
        // now and at the last tick, the prior's mean is the last estimate
        // moved by the prediction's change, `q_prev + q_mech(P) -
        // q_mech(P_prev)`, so that a pressure change does not lag behind by
        // the walk; without, it is the last estimate.
        let walk = match (self.last, self.settings.process_noise) {
            (Some((q, p)), Some(sd)) => {
                let mean = match (predicted, self.last_predicted) {
                    (Some(now), Some(before)) => {
                        q.to_vector() + now.to_vector() - before.to_vector()
                    }
                    _ => q.to_vector(),
                };
                walk_prior(&q, &p, &sd).map(|lt| (mean, lt))
            }
            _ => None,
        };
        self.last_predicted = predicted;
        // Start: on a warm tick, the MAP of the sensor model linearised at
        // the last estimate (one Gauss-Newton step from it, no evaluation),
        // else the prediction or the last estimate.
        let linear_start = match (self.fit, self.last) {
            (Some(fit), Some(_)) if walk.is_some() => predict_start(
                seg,
                &fit,
                &lengths,
                &valid,
                n,
                pressures,
                &walk,
                &mech,
                self.settings.sensor_noise,
                self.settings.rank_tolerance,
            ),
            _ => None,
        };
        let start = linear_start
            .or(predicted)
            .or(self.last.map(|l| l.0))
            .unwrap_or(State::STRAIGHT);
        let mut x = start.to_vector();
        let memory = self.memory;
        let mut tick = Tick {
            seg,
            pressures,
            memory: &memory,
            sensor_path,
            n_sensors: n,
            lengths,
            valid,
            inv_sigma: 1.0 / self.settings.sensor_noise,
            walk,
            mech,
            near: None,
            near_x: None,
            guess: self.fit.map(|f| f.paths),
            kinks: [None; KINK_MEMORY],
            kinks_next: 0,
            extra_evaluations: 0,
        };
        let mut report = self.solver.solve(&mut tick, &mut x);
        let extra = core::mem::take(&mut tick.extra_evaluations);
        report.evaluations += extra;
        report.jacobian_evaluations += extra;
        if !report.converged() {
            return Err(EstimateError::NotConverged {
                report,
                last: State::from_vector(&x),
            });
        }
        // The sensors the robust loss flags; with `drop_flagged`, solve
        // again without them.
        let mut dropped = 0u8;
        if let Some(w1) = self.solver.weights().copied() {
            for j in 0..n {
                if valid[j] && w1[j] < self.settings.flag_weight {
                    dropped |= 1 << j;
                }
            }
        }
        if dropped != 0 && self.settings.drop_flagged {
            for j in 0..n {
                if dropped & (1 << j) != 0 {
                    tick.valid[j] = false;
                }
            }
            let mut second = self.solver.solve(&mut tick, &mut x);
            let extra = core::mem::take(&mut tick.extra_evaluations);
            second.evaluations += extra;
            second.jacobian_evaluations += extra;
            if !second.converged() {
                return Err(EstimateError::NotConverged {
                    report: second,
                    last: State::from_vector(&x),
                });
            }
            report.iterations += second.iterations;
            report.evaluations += second.evaluations;
            report.jacobian_evaluations += second.jacobian_evaluations;
            report.accepted_steps += second.accepted_steps;
            report.final_cost = second.final_cost;
            report.gradient_norm = second.gradient_norm;
            report.mu = second.mu;
            report.status = second.status;
        } else {
            dropped = 0;
        }
        let state = State::from_vector(&x);
        let tick_near_x = tick.near_x;
        let (Some(info), Some(w), Some(ev)) = (
            self.solver.information().copied(),
            self.solver.weights().copied(),
            tick.near,
        ) else {
            return Err(EstimateError::NotConverged {
                report,
                last: state,
            });
        };
        // Prior information (constant in q) and the pinned components.
        let mut prior = Matrix4::zeros();
        if let Some((_, lt)) = &walk {
            prior += lt.transpose() * lt;
        }
        if let Some((_, inv)) = &mech {
            for i in 0..4 {
                prior[(i, i)] += inv[i] * inv[i];
            }
        }
        let f = seg.features();
        let pinned = [false, false, !f.compressibility, !f.twist];
        let free = pinned.iter().filter(|p| !**p).count();
        let mut data = info - prior;
        let mut posterior = info;
        for (i, &p) in pinned.iter().enumerate() {
            if p {
                for k in 0..4 {
                    data[(i, k)] = 0.0;
                    data[(k, i)] = 0.0;
                    posterior[(i, k)] = 0.0;
                    posterior[(k, i)] = 0.0;
                }
                posterior[(i, i)] = 1.0;
            }
        }
        let data = 0.5 * (data + data.transpose());
        let tol = self.settings.rank_tolerance;
        let (data_rank, data_eigenvalues, data_eigenvectors) = match covariance_analysis(&data, tol)
        {
            Some(a) => (a.rank.min(free), a.eigenvalues, a.eigenvectors),
            None => (0, Vector4::zeros(), Matrix4::identity()),
        };
        let chol = posterior.cholesky().map(|c| c.inverse());
        let mut covariance = match chol.filter(|c| c.iter().all(|x| x.is_finite())) {
            // the usual case (priors on): positive definite, a Cholesky inverse
            Some(c) => c,
            None => match covariance_analysis(&posterior, tol) {
                Some(a) if a.is_full_rank() => a.pseudo_inverse,
                // Directions neither data nor priors pin: report them as unbounded.
                Some(a) => unbounded(&a.eigenvalues, &a.eigenvectors, a.threshold),
                None => Matrix4::from_element(f64::INFINITY),
            },
        };
        for (i, &p) in pinned.iter().enumerate() {
            if p {
                for k in 0..4 {
                    covariance[(i, k)] = 0.0;
                    covariance[(k, i)] = 0.0;
                }
            }
        }
        let mut residuals = [f64::NAN; MAX_PATHS];
        let mut weights = [0.0; MAX_PATHS];
        let mut modelled = [0.0; MAX_PATHS];
        let mut flagged = 0u8;
        for j in 0..n {
            let k = sensor_path[j];
            modelled[j] = ev.paths[k].component_length;
            if valid[j] {
                residuals[j] = lengths[j] - modelled[j];
                if dropped & (1 << j) != 0 {
                    // left out of the final solve
                    weights[j] = 0.0;
                    flagged |= 1 << j;
                } else {
                    weights[j] = w[j];
                    if w[j] < self.settings.flag_weight {
                        flagged |= 1 << j;
                    }
                }
            }
        }
        // Commit the tick: the sensors' memory moves with the modelled lengths.
        let mut mem = self.memory;
        for k in 0..seg.n_paths() {
            if let Some(s) = seg.path(k).and_then(|p| p.sensor) {
                let e = s.strain(ev.paths[k].component_length);
                if e > mem.eps_max[k] {
                    mem.eps_max[k] = e;
                }
            }
        }
        self.memory = mem;
        self.last = Some((state, covariance));
        // Linearise the equilibrium at the estimate from the final evaluation
        // (when it is at the estimate and carries its Jacobian): the next
        // tick's prior, a Newton step in q and first order in P.
        self.linear = None;
        self.fit = None;
        if let Some((xe, true)) = tick_near_x {
            if xe == x {
                if m.pressures.is_some() && mech.is_some() {
                    self.linear = linearise(seg, &ev, &x, pressures);
                }
                self.fit = Some(linear_fit(
                    seg,
                    &ev,
                    &x,
                    &sensor_path,
                    n,
                    &weights,
                    pressures,
                ));
            }
        }
        Ok(Estimate {
            state,
            covariance,
            data_information: data,
            data_rank,
            data_eigenvalues,
            data_eigenvectors,
            residuals,
            weights,
            modelled_lengths: modelled,
            flagged,
            n_sensors: n,
            predicted,
            report,
            memory: mem,
        })
    }
}

/// The equilibrium near the state `x` of evaluation `ev` (taken under
/// `pressures`), linearised: one Newton step in `q` and first order in `P`
/// (seed 000 eq. 17 with the implicit function theorem, spec section 5).
fn linearise(
    seg: &Segment,
    ev: &Evaluation,
    x: &SVector<f64, 4>,
    pressures: &[f64],
) -> Option<LinearPrediction> {
    let jacobian = Matrix4::identity() - ev.dg_dq;
    let r = ev.g - x;
    let c = x + jacobian.lu().solve(&r)?;
    let d = mechanics::pressure_sensitivity(seg, &jacobian, ev)?;
    let mut p = [0.0; MAX_PATHS];
    for (o, v) in p.iter_mut().zip(pressures.iter()) {
        *o = *v;
    }
    Some(LinearPrediction {
        c,
        d,
        p,
        residual: r.amax(),
    })
}

/// The sensor model at the final evaluation `ev` (at `x`, with its
/// Jacobian) of a tick under `pressures`.
#[allow(clippy::needless_range_loop)]
fn linear_fit(
    seg: &Segment,
    ev: &Evaluation,
    x: &Vector4<f64>,
    sensor_path: &[usize; MAX_PATHS],
    n: usize,
    weights: &[f64; MAX_PATHS],
    pressures: &[f64],
) -> LinearFit {
    let mut fit = LinearFit {
        x: *x,
        lengths: [0.0; MAX_PATHS],
        jacobian: [[0.0; 4]; MAX_PATHS],
        dl_dp: [None; MAX_PATHS],
        weights: *weights,
        p: [0.0; MAX_PATHS],
        paths: ev.paths,
    };
    let interface = seg.features().interface;
    for j in 0..n {
        let k = sensor_path[j];
        let ps = &ev.paths[k];
        fit.lengths[j] = ps.component_length;
        for c in 0..4 {
            fit.jacobian[j][c] = ps.dlx_dlk * ev.dl_dq[k][c];
        }
        // l_k - l_x = T / k_int at fixed l_k: dl_x/dP = -(dT/dP) / k_int
        let k_int = seg.path(k).and_then(|p| p.interface_stiffness);
        if let (Some(i), Some(ki), true) = (seg.cache(k).actuator_index, k_int, interface) {
            fit.dl_dp[j] = Some((i, -ps.dt_dp / ki));
        }
    }
    for (o, v) in fit.p.iter_mut().zip(pressures.iter()) {
        *o = *v;
    }
    fit
}

/// The MAP of a tick under the linearised sensor model `fit` (the priors
/// are linear already): `x0 = x + (J^T W J + prior)^-1 J^T W (y - l)`, with
/// the last tick's robust weights. The components a feature pins stay put,
/// and so do the directions the normal matrix does not pin (an eigenvalue at
/// most `rank_tolerance` times the largest: the inverse is the
/// pseudo-inverse). Such a direction is one the sensors do not see and the
/// walk prior does not hold (after a tick with no prior: its covariance is
/// unbounded there); along it both the gradient and the curvature are
/// rounding, and their ratio (identical samples: 0/0) would throw the start
/// anywhere (issue 13). `None` when the matrix is not finite or `x0` is not
/// a usable state.
#[allow(clippy::too_many_arguments)]
fn predict_start(
    seg: &Segment,
    fit: &LinearFit,
    lengths: &[f64; MAX_PATHS],
    valid: &[bool; MAX_PATHS],
    n: usize,
    pressures: &[f64],
    walk: &Option<(Vector4<f64>, Matrix4<f64>)>,
    mech: &Option<(Vector4<f64>, Vector4<f64>)>,
    sigma: f64,
    rank_tolerance: f64,
) -> Option<State> {
    let x = fit.x;
    let mut a = Matrix4::zeros();
    let mut b = Vector4::zeros();
    let w0 = 1.0 / (sigma * sigma);
    for j in 0..n {
        if !valid[j] {
            continue;
        }
        let mut l = fit.lengths[j];
        if let Some((i, d)) = fit.dl_dp[j] {
            l += d * (pressures.get(i).copied().unwrap_or(0.0) - fit.p[i]);
        }
        let jr = Vector4::from(fit.jacobian[j]);
        let w = w0 * fit.weights[j].clamp(0.0, 1.0);
        a += jr * jr.transpose() * w;
        b += jr * ((lengths[j] - l) * w);
    }
    if let Some((m, lt)) = walk {
        let info = lt.transpose() * lt;
        a += info;
        b += info * (m - x);
    }
    if let Some((m, inv)) = mech {
        for i in 0..4 {
            let w = inv[i] * inv[i];
            a[(i, i)] += w;
            b[i] += w * (m[i] - x[i]);
        }
    }
    let f = seg.features();
    for (i, pinned) in [false, false, !f.compressibility, !f.twist]
        .into_iter()
        .enumerate()
    {
        if pinned {
            for k in 0..4 {
                a[(i, k)] = 0.0;
                a[(k, i)] = 0.0;
            }
            a[(i, i)] = 1.0;
            b[i] = 0.0;
        }
    }
    // not a Cholesky solve: it "succeeds" on a numerically singular matrix
    let step = covariance_analysis(&a, rank_tolerance)?.pseudo_inverse * b;
    let q = State::from_vector(&(x + step));
    (q.is_finite() && q.lambda > 1e-3).then_some(q)
}

/// Variance given to a direction nothing pins down (state units squared).
const UNBOUNDED_VARIANCE: f64 = 1e12;

/// A covariance from an information matrix's eigen-decomposition, with the
/// directions below `threshold` given [`UNBOUNDED_VARIANCE`].
fn unbounded(values: &Vector4<f64>, vectors: &Matrix4<f64>, threshold: f64) -> Matrix4<f64> {
    let mut c = Matrix4::zeros();
    for i in 0..4 {
        let v = vectors.column(i);
        let var = if values[i] > threshold {
            1.0 / values[i]
        } else {
            UNBOUNDED_VARIANCE
        };
        c += v * v.transpose() * var;
    }
    c
}

/// `L^T` of the random-walk prior's information `(P + Q)^-1 = L L^T`.
fn walk_prior(_q: &State, p: &Matrix4<f64>, sd: &[f64; 4]) -> Option<Matrix4<f64>> {
    let mut pq = *p;
    for i in 0..4 {
        if !pq[(i, i)].is_finite() {
            return None;
        }
        pq[(i, i)] += sd[i] * sd[i];
    }
    let pq = 0.5 * (pq + pq.transpose());
    let info = pq.cholesky()?.inverse();
    let info = 0.5 * (info + info.transpose());
    Some(info.cholesky()?.l().transpose())
}

//! State estimation for chains of segments (issue 21): every segment's
//! state, and where they are not measured the actuators' pressures, from
//! every segment's sensor lengths, each tick of a control loop.
//!
//! # Formulation
//!
//! Each tick is one maximum a posteriori problem (seed 000 section 3.2.3's
//! estimate, spec section 7, as the single segment's
//! [`crate::estimate`]) over the stacked state `Q = (q_0, .., q_(n-1))`
//! (4 per segment, `q = (kx, ky, lambda, alpha_max)`; a component pinned
//! by its segment's features, [`crate::Features::free`], stays at its
//! pinned value and is no unknown) and, when the tick's pressures are not
//! given, the pressures of all the chain's actuators as latent unknowns,
//! scaled `u = P / P_max` and bounded to `[0, 1]` (`P_max` their segment's
//! [`Segment::max_pressure`](crate::Segment::max_pressure)). It minimises
//! half the sum of squares of
//!
//! - **the sensors**: `(l_meas - l_x(q_i, P_i)) / sigma_s` for each valid
//!   sensor `j` of segment `i`, with `l_x` the sensor's component length
//!   behind its interface spring (seed 000 eq. 14) from the segment's
//!   state, pressures and sensor memory;
//! - **the model**: `(Q - G(Q, P)) / sigma_m` per free component, `G` the
//!   chain's stacked state map (seed 000 eq. 17 with the loads above each
//!   segment, [`Chain::evaluate`]); `sigma_m` the model's error spread per
//!   component (1/m, 1/m, -, rad);
//! - **the prior** (issue 21): a random walk of the stacked state about
//!   the model's motion from the last tick's estimate. The state follows
//!   the pressures through the model with the model's error held,
//!   `e(Q_t, P_t) = e(Q_(t-1), P_(t-1)) + T w_q`, `e = Q - G` and `T = I -
//!   dG/dQ` at the last estimate, so that to first order `Q_t = Q_(t-1) +
//!   dQ/du (u_t - u_(t-1)) + w_q` (an extended Kalman filter's predict
//!   step, `dQ/du` the chain's equilibrium sensitivity); latent pressures
//!   walk, `u_t = u_(t-1) + w_u`. `w_q ~ N(0, diag(process_noise^2))`
//!   (state units per tick), `w_u ~ N(0, (pressure_walk / P_max)^2)`. The
//!   rows are `z^T C^-1 z / 2` with `z = (T^-1 (e(Q_t, P_t) - e_(t-1)),
//!   u_t - u_(t-1))` and `C` the last posterior carried one tick on plus the
//!   walks. Taking the model's motion exactly (not linearised) leaves an
//!   exact model's estimate on its equilibrium: exact readings give the
//!   truth back (to the solve's tolerance), however tight the walk.
//!   A cold tick's prior is wide (`cold_spread`, and `P_max` on latent
//!   pressures) about the model's equilibrium under the tick's pressures
//!   (measured, or zero).
//!
//! Measured pressures are **held** (not estimated, and taken as exact: no
//! `pressure_noise`; a pressure sensor's noise is the model error's to
//! absorb, through `model_noise`): the tick's unknowns are then the state
//! alone, started from the last estimate extrapolated along `dQ/du` by the
//! measured change. Without them the pressures are estimated with the
//! state; the sensors pick them on the model's equilibrium manifold, so
//! that a sensors-only tick is well posed (where an actuator is slack its
//! pressure is not seen, and its reported spread says so).
//!
//! The solve is a projected Gauss-Newton iteration ([`ChainEstimator`]'s
//! docs): exact Jacobians (the chain's `dG/dQ`, `dG/dP = s_k dT_k/dP`
//! per actuator path, the sensors' `dl_x/dq = (dl_x/dl_k) dl_k/dq` and
//! `dl_x/dP = -(dT_k/dP)/k_int`, seed 000 eqs. 13-14, spec section 5), each
//! segment's step bounded as in the mechanics solve, a backtracking line
//! search, and the latent pressures' bounds held by an active set. The
//! cost is only piecewise smooth where an actuator goes slack: below its
//! threshold (seed 000 eq. 10's clamp at zero force) the actuator pulls
//! nothing, a latent pressure has no gradient, and the model rows lose
//! the actuator's pull (in the state, at a measured pressure too). A step that would
//! cross such a kink from the side its derivatives are of is held on it as
//! a linear constraint (the step then moves along the kink, where the cost
//! is smooth), as the single segment's solver stops on kinks
//! ([`crate::solver::Kinks`]); without this, sensors-only ticks with slack
//! actuators stalled on their kinks, and 1 kHz spirals with measured
//! pressures lost a tick in a thousand where an actuator went slack. The posterior covariance is the inverse of the Gauss-Newton normal matrix at
//! the estimate (the prior included): the next tick's prior (an iterated
//! extended Kalman filter in information form).
//!
//! **Is the model exact?** (`model_check`, issue 14 design as the single
//! segment's `estimate/model_check.rs`.) A filter that allows for a model
//! error follows the sensors' noise where the model happens to be exact.
//! Each warm tick therefore weighs two hypotheses by the predictive
//! likelihood of its readings, in the tick's final linearisation: the
//! model is exact (the state the chain's equilibrium under the pressures'
//! prior), or it has the filter's error; the probability that it is exact
//! is a two-state Markov chain (`exact_model_switch` per tick), and the
//! estimate the caller gets mixes the exact model's posterior with the
//! filter's ([`ChainEstimate::exact_model_probability`]). The filter
//! carries its own posterior on, unmixed, as the next tick's prior.
//!
//! **Sensor faults** (`faults`, issue 14 design as `estimate/faults.rs`,
//! reduced): each sensor's innovation against the exact model's (or, the
//! model not believed exact, the filter's) predictive density, summed over
//! a window; a sensor standing out is flagged faulty or stuck
//! ([`ChainEstimate::status`]), the tick solved again without it, and it
//! is left out until it agrees again.
//!
//! A tick that does not converge is an error carrying its report
//! ([`ChainEstimateError::NotConverged`]); it neither becomes the next
//! tick's prior (the next tick's process noise covers the missed ticks) nor
//! moves the sensors' memory. Allocation-free and `no_std`.

#![allow(clippy::needless_range_loop)]

mod dense;
mod faults;
mod model_check;
mod tick;

use crate::chain::{Chain, ChainEvaluation, CHAIN_DIM, MAX_SEGMENTS};
use crate::error::InvalidSetting;
use crate::estimate::{SensorStatus, MAX_WINDOW};
use crate::mechanics::{self, threshold_pressure, EquilibriumSettings};
use crate::resultant::PathState;
use crate::segment::MAX_PATHS;
use crate::sensor::SensorMemory;
use crate::state::State;
use nalgebra::{SMatrix, Vector4};

/// The probability that the model is exact before any tick has tested it
/// (as the single segment's).
const EXACT_MODEL_START: f64 = 0.5;

/// Most actuators of a chain whose pressures the estimator can take as
/// latent unknowns (over all segments; four segments of four actuators).
pub const MAX_LATENT: usize = 16;

/// The full index space of a tick's unknowns: the stacked state
/// (`4 i + c`), then one scaled pressure per actuator slot.
const NX: usize = CHAIN_DIM + MAX_LATENT;

type Square = [[f64; NX]; NX];
type Vector = [f64; NX];

/// Settings of the chain's estimator. Units: m for lengths, Pa for
/// pressures, the state's units (1/m, 1/m, -, rad) per component.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ChainEstimatorSettings {
    /// Standard deviation of a sensor length measurement (m).
    pub sensor_noise: f64,
    /// Standard deviation of the model's error, the equilibrium residual
    /// `q - G(Q, P)` of each segment, per component `(kx, ky, lambda,
    /// alpha_max)` (1/m, 1/m, -, rad).
    pub model_noise: [f64; 4],
    /// Standard deviation per tick of the states' random walk about the
    /// model's motion (the change the pressures' change does not explain;
    /// module docs), per component (1/m, 1/m, -, rad per tick).
    pub process_noise: [f64; 4],
    /// Standard deviation per tick of a latent pressure's random walk (Pa
    /// per tick).
    pub pressure_walk: f64,
    /// Standard deviation of a cold tick's prior on each segment's state
    /// about the model's equilibrium (1/m, 1/m, -, rad): wide, so that the
    /// sensors decide. (A cold tick's latent pressures have a prior of
    /// spread `P_max` about where they start.)
    pub cold_spread: [f64; 4],
    /// Gauss-Newton iterations allowed per solve (1 to 1000).
    pub max_iterations: u32,
    /// Converged when the Gauss-Newton step from the current point would
    /// lower the cost (half the sum of squared, normalised rows) by at most
    /// this (cost units; the default `1e-10` is a step of at most `1.4e-5`
    /// of the posterior spread, in the normal matrix's metric).
    pub tolerance: f64,
    /// The chain's equilibrium solve of a cold tick's start, and each
    /// segment's largest step (`max_bend_step`, `max_stretch_step`,
    /// `max_twist_step`).
    pub mechanics: EquilibriumSettings,
    /// Standard deviation of a measured pressure (Pa). The filter holds
    /// measured pressures (module docs: its model error absorbs their
    /// noise); the exact-model test, where the model has no error, gives
    /// the model's equilibrium their noise through `dQ/du`
    /// (`chain_estimate/model_check.rs`).
    pub pressure_noise: f64,
    /// Probability per tick (in `[0, 0.5]`) that the model switches between
    /// exact and in error, in the test of whether it is exact
    /// ([`ChainEstimate::exact_model_probability`]): on warm ticks the
    /// estimate is the mixture of the exact model's posterior and the
    /// filter's state, weighted by how well each predicted the sensors.
    /// 0 turns the test off (the estimate is the filter's state).
    pub exact_model_switch: f64,
    /// Window of the sensor fault test (ticks, 1 to [`MAX_WINDOW`]; the
    /// single segment's `fault_window`).
    pub fault_window: usize,
    /// A sensor whose window sum of `z^2` (its innovations, standardised)
    /// exceeds this, the largest and more than half of all sensors' sum, is
    /// flagged and left out (chi-square with `fault_window` degrees of
    /// freedom; `chain_estimate/faults.rs`).
    pub fault_chi2: f64,
    /// A flagged sensor is taken back when its window sum falls below this
    /// (and, if stuck, its reading moves again).
    pub readmit_chi2: f64,
}

impl Default for ChainEstimatorSettings {
    fn default() -> Self {
        Self {
            sensor_noise: 1e-4,
            // wide: the model row is renewed each tick, so it pulls the
            // estimate towards the model's equilibrium by the ratio of its
            // information to the sensors' (a curvature 1/m here, against
            // the sensors' ~0.05 1/m at 0.1 mm: a 20 %-wrong model keeps a
            // few % of its error). The model's error carried from tick to
            // tick is the prior's, through the held `e`
            model_noise: [1.0, 1.0, 0.01, 0.05],
            // a walk of a few times the sensors' per-tick spread smooths
            // their noise over a few ticks (tests/chain_estimate.rs, the
            // wrong-model test: 0.18-0.67 x the prediction's error; with 6
            // x this walk, 0.59-1.1 x)
            process_noise: [0.05, 0.05, 5e-4, 2.5e-3],
            pressure_walk: 20e3,
            cold_spread: [30.0, 30.0, 0.3, 3.0],
            max_iterations: 50,
            tolerance: 1e-10,
            mechanics: EquilibriumSettings::default(),
            // as the single segment's (`EstimatorSettings`)
            pressure_noise: 50.0,
            exact_model_switch: 0.02,
            fault_window: 5,
            fault_chi2: 36.0,
            readmit_chi2: 10.0,
        }
    }
}

impl ChainEstimatorSettings {
    /// Checks every field; the error names the first bad one.
    pub fn validate(&self) -> Result<(), ChainEstimateError> {
        let positive = |v: f64| v > 0.0 && v.is_finite();
        let bad = |field, requirement| {
            Err(ChainEstimateError::Settings(InvalidSetting::new(
                field,
                requirement,
            )))
        };
        if !positive(self.sensor_noise) {
            return bad("sensor_noise", "finite and > 0");
        }
        if !self.model_noise.iter().all(|v| positive(*v)) {
            return bad("model_noise", "finite and > 0");
        }
        if !self.process_noise.iter().all(|v| positive(*v)) {
            return bad("process_noise", "finite and > 0");
        }
        if !positive(self.pressure_walk) {
            return bad("pressure_walk", "finite and > 0");
        }
        if !self.cold_spread.iter().all(|v| positive(*v)) {
            return bad("cold_spread", "finite and > 0");
        }
        if !(1..=1000).contains(&self.max_iterations) {
            return bad("max_iterations", "1 to 1000");
        }
        if !positive(self.tolerance) {
            return bad("tolerance", "finite and > 0");
        }
        let m = &self.mechanics;
        if !positive(m.tolerance) {
            return bad("mechanics.tolerance", "finite and > 0");
        }
        if m.max_iterations == 0 {
            return bad("mechanics.max_iterations", ">= 1");
        }
        if !positive(m.max_bend_step) {
            return bad("mechanics.max_bend_step", "finite and > 0");
        }
        if !positive(m.max_stretch_step) {
            return bad("mechanics.max_stretch_step", "finite and > 0");
        }
        if !positive(m.max_twist_step) {
            return bad("mechanics.max_twist_step", "finite and > 0");
        }
        if !positive(self.pressure_noise) {
            return bad("pressure_noise", "finite and > 0");
        }
        if !(0.0..=0.5).contains(&self.exact_model_switch) {
            return bad("exact_model_switch", "in [0, 0.5]");
        }
        if !(1..=MAX_WINDOW).contains(&self.fault_window) {
            return bad("fault_window", "1 to 16");
        }
        if !positive(self.fault_chi2) {
            return bad("fault_chi2", "finite and > 0");
        }
        if !(self.readmit_chi2 >= 0.0 && self.readmit_chi2 <= self.fault_chi2) {
            return bad("readmit_chi2", "in [0, fault_chi2]");
        }
        Ok(())
    }
}

/// One tick's measurement of a chain, per segment (base first); each
/// segment's sensors numbered in path order, its actuators too.
#[derive(Clone, Copy, Debug)]
pub struct ChainMeasurement<'a> {
    /// Per segment, the measured sensor lengths (m), one per sensor.
    pub lengths: &'a [&'a [f64]],
    /// Per segment, which lengths are valid (missing samples are normal);
    /// `None`: all.
    pub valid: Option<&'a [&'a [bool]]>,
    /// Per segment, the actuators' pressures (Pa), when known; `None`: the
    /// pressures are estimated.
    pub pressures: Option<&'a [&'a [f64]]>,
}

/// How a tick's solve ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ChainEstimateStatus {
    /// Converged: the Gauss-Newton step from the estimate would lower the
    /// cost by at most [`ChainEstimatorSettings::tolerance`].
    Converged,
    /// Failed: the iteration budget ran out.
    MaxIterations,
    /// Failed: no step along the Gauss-Newton direction lowered the cost
    /// (30 halvings).
    NoProgress,
    /// Failed: the model could not be evaluated at the start (a state with
    /// `lambda <= 0`, an interface split that did not converge, a value
    /// not finite).
    EvaluationFailed,
    /// Failed: the normal matrix (or the prior's covariance) is not
    /// positive definite.
    Singular,
}

/// The account of a tick's solve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ChainEstimateReport {
    /// How it ended.
    pub status: ChainEstimateStatus,
    /// Gauss-Newton steps computed (over both starts when the tick was
    /// started again).
    pub iterations: u32,
    /// Evaluations of the chain's model in the MAP solve (each the stacked
    /// `G` with its Jacobian and the sensors' length gradients).
    pub evaluations: u32,
    /// Evaluations made by the chain's equilibrium solves that gave the
    /// start (a cold tick's, or a warm tick's second start).
    pub start_evaluations: u32,
    /// The cost (half the sum of squared normalised rows, prior included)
    /// at the start of the last solve; NaN if it could not be evaluated.
    pub initial_cost: f64,
    /// The cost at the final point; NaN if unknown.
    pub final_cost: f64,
    /// The decrease of the cost the Gauss-Newton model predicts for the
    /// next step from the final point (cost units); NaN if unknown.
    pub predicted_decrease: f64,
    /// No previous estimate: the tick started from the model's equilibrium
    /// under a wide prior.
    pub cold: bool,
    /// The warm start failed and the tick was solved again from the
    /// model's equilibrium.
    pub restarted: bool,
    /// The pressures were latent unknowns (not measured).
    pub pressures_estimated: bool,
}

impl ChainEstimateReport {
    fn new(cold: bool, pressures_estimated: bool) -> Self {
        Self {
            status: ChainEstimateStatus::EvaluationFailed,
            iterations: 0,
            evaluations: 0,
            start_evaluations: 0,
            initial_cost: f64::NAN,
            final_cost: f64::NAN,
            predicted_decrease: f64::NAN,
            cold,
            restarted: false,
            pressures_estimated,
        }
    }

    /// True when the solve converged.
    pub fn converged(&self) -> bool {
        self.status == ChainEstimateStatus::Converged
    }
}

/// Why a tick of the chain's estimator gave no estimate.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum ChainEstimateError {
    /// A settings field is unusable.
    #[error("chain estimator settings: {0}")]
    Settings(InvalidSetting),
    /// The chain has more actuators than the estimator takes.
    #[error("the chain has {got} actuators; the estimator takes at most {max}", max = MAX_LATENT)]
    TooManyActuators {
        /// Actuators over all segments.
        got: usize,
    },
    /// A per-segment list (lengths, validity flags, pressures) is not one
    /// entry per segment.
    #[error("{what}: expected one per segment ({expected}), got {got}")]
    SegmentCount {
        /// The list (`"lengths"`, `"valid"`, `"pressures"`).
        what: &'static str,
        /// Segments of the chain.
        expected: usize,
        /// Entries given.
        got: usize,
    },
    /// A segment's list is not one entry per sensor (lengths, flags) or
    /// per actuator (pressures).
    #[error("{what}[{segment}]: expected {expected} values, got {got}")]
    ValueCount {
        /// The segment (0-based).
        segment: usize,
        /// The list (`"lengths"`, `"valid"`, `"pressures"`).
        what: &'static str,
        /// Sensors (or actuators) of the segment.
        expected: usize,
        /// Values given.
        got: usize,
    },
    /// A length marked valid is not finite or not positive.
    #[error("lengths[{segment}][{sensor}]: must be finite and > 0 m, got {value}")]
    BadLength {
        /// The segment (0-based).
        segment: usize,
        /// The sensor (0-based, path order).
        sensor: usize,
        /// The value (m).
        value: f64,
    },
    /// A measured pressure is not finite or negative.
    #[error("pressures[{segment}][{actuator}]: must be finite and >= 0 Pa, got {value}")]
    BadPressure {
        /// The segment (0-based).
        segment: usize,
        /// The actuator (0-based, path order).
        actuator: usize,
        /// The value (Pa).
        value: f64,
    },
    /// The tick's solve did not converge (from either start); nothing of
    /// it is kept.
    #[error("chain estimate did not converge: {:?} after {} iterations (cost {:.3e} -> {:.3e})", report.status, report.iterations, report.initial_cost, report.final_cost)]
    NotConverged {
        /// The solve's report.
        report: ChainEstimateReport,
    },
}

/// One tick's estimate of a chain.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ChainEstimate {
    /// Per segment, its estimated state (1/m, 1/m, -, rad); entries past
    /// `n` are straight.
    pub states: [State; MAX_SEGMENTS],
    /// Number of segments.
    pub n: usize,
    /// Posterior covariance of the stacked state (state units squared;
    /// row and column `4 i + c` for segment `i`'s component `c`): the
    /// inverse of the Gauss-Newton normal matrix at the estimate, prior
    /// included, marginalised over latent pressures. Zero for pinned
    /// components and past the chain's segments.
    pub covariance: SMatrix<f64, CHAIN_DIM, CHAIN_DIM>,
    /// Per segment, the pressures (Pa): the measured ones (held), or the
    /// estimated; entries past the segment's actuators 0.
    pub pressures: [[f64; MAX_PATHS]; MAX_SEGMENTS],
    /// Their posterior standard deviations (Pa; 0 where measured).
    pub pressure_std: [[f64; MAX_PATHS]; MAX_SEGMENTS],
    /// Per segment, per sensor: measured minus modelled length at the
    /// estimate (m); NaN where missing, left out by the fault test
    /// ([`Self::status`]) and past the segment's sensors.
    pub residuals: [[f64; MAX_PATHS]; MAX_SEGMENTS],
    /// The sensors' fit at the estimate: the sum of the squared residuals
    /// in units of `sensor_noise` over the sensors in the solve (about
    /// `sensor_rows` minus what the estimate absorbed where the model and
    /// the noise are right; far above where the model or a sensor is
    /// wrong in a way no state explains).
    pub sensor_chi2: f64,
    /// The sensors in `sensor_chi2` (valid and not left out).
    pub sensor_rows: usize,
    /// Per segment, the model's error at the estimate, `q - G(Q, P)`
    /// (state units).
    pub model_error: [[f64; 4]; MAX_SEGMENTS],
    /// The sensors' memory per segment after this tick's commit.
    pub memory: [SensorMemory; MAX_SEGMENTS],
    /// The solve's report.
    pub report: ChainEstimateReport,
    /// The probability that the model is exact, that the sensors do not
    /// tell the chain's own equilibrium from the truth: a two-hypothesis
    /// test over the warm ticks (`chain_estimate/model_check.rs`, issue 14
    /// design as the single segment's
    /// [`Estimate::exact_model_probability`](crate::estimate::Estimate::exact_model_probability)).
    /// `states`, `covariance` and, where estimated, `pressures` are the
    /// mixture of the exact model's posterior (this weight) and the
    /// filter's; `model_error`, `residuals`, `sensor_chi2` and the spreads
    /// are the filter's, and the filter's own posterior is the next tick's
    /// prior. 0 where the test is off
    /// ([`ChainEstimatorSettings::exact_model_switch`] 0) or the tick is
    /// not tested (a cold tick, or one whose test could not be formed).
    pub exact_model_probability: f64,
    /// How well the exact model predicted this tick's readings: their
    /// chi-square against its predictive density (before the readings: the
    /// chain's equilibrium under the pressures' prior), per sensor row, in
    /// units of `sensor_noise` (about 1 where the model is exact, growing
    /// with the square of a model error the sensors see). NaN where the
    /// tick is not tested (as for [`Self::exact_model_probability`]).
    pub exact_model_misfit: f64,
    /// Per segment, per sensor: used, missing, or left out as faulty or
    /// stuck by the fault test (`chain_estimate/faults.rs`); `Used` past
    /// the segment's sensors.
    pub status: [[SensorStatus; MAX_PATHS]; MAX_SEGMENTS],
}

impl ChainEstimate {
    /// The segments' states.
    pub fn states(&self) -> &[State] {
        &self.states[..self.n.min(MAX_SEGMENTS)]
    }

    /// True when segment `i`'s sensor `j` is left out as faulty or stuck.
    pub fn is_flagged(&self, i: usize, j: usize) -> bool {
        i < MAX_SEGMENTS
            && j < MAX_PATHS
            && matches!(
                self.status[i][j],
                SensorStatus::Faulty | SensorStatus::Stuck
            )
    }

    /// Segment `i`'s posterior standard deviations per component (1/m,
    /// 1/m, -, rad); zeros past the chain.
    pub fn state_std(&self, i: usize) -> [f64; 4] {
        if i >= self.n.min(MAX_SEGMENTS) {
            return [0.0; 4];
        }
        core::array::from_fn(|c| {
            let v = self.covariance[(4 * i + c, 4 * i + c)];
            crate::math::sqrt(v.max(0.0))
        })
    }
}

/// Where each of the chain's sensors and actuators sits, fixed when the
/// estimator is made.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Layout {
    n: usize,
    n_sensors: [usize; MAX_SEGMENTS],
    n_actuators: [usize; MAX_SEGMENTS],
    p_max: [f64; MAX_SEGMENTS],
    /// Per segment, per sensor: its path.
    sensor_path: [[usize; MAX_PATHS]; MAX_SEGMENTS],
    /// Per segment, per sensor: the actuator slot on its path and that
    /// path's interface stiffness (N/m), when the interface feature is on.
    sensor_slot: [[Option<(usize, f64)>; MAX_PATHS]; MAX_SEGMENTS],
    /// Per segment, per actuator: its path.
    actuator_path: [[usize; MAX_PATHS]; MAX_SEGMENTS],
    /// Per segment, per actuator: its slot (index over the chain).
    slot_of: [[usize; MAX_PATHS]; MAX_SEGMENTS],
    /// Per slot, its segment and actuator.
    slot_segment: [usize; MAX_LATENT],
    slot_actuator: [usize; MAX_LATENT],
    /// Slots in use (the chain's actuators).
    na: usize,
    /// Per stacked component, whether it is free.
    free: [bool; CHAIN_DIM],
}

impl Layout {
    /// The full space's indices in use: the chain's stacked state, then its
    /// actuators' slots.
    fn used(&self) -> ([usize; NX], usize) {
        let mut u = [0; NX];
        let mut k = 0;
        for f in (0..4 * self.n).chain(CHAIN_DIM..CHAIN_DIM + self.na) {
            u[k] = f;
            k += 1;
        }
        (u, k)
    }

    fn of(chain: &Chain) -> Result<Self, ChainEstimateError> {
        let mut l = Layout {
            n: chain.len(),
            n_sensors: [0; MAX_SEGMENTS],
            n_actuators: [0; MAX_SEGMENTS],
            p_max: [0.0; MAX_SEGMENTS],
            sensor_path: [[0; MAX_PATHS]; MAX_SEGMENTS],
            sensor_slot: [[None; MAX_PATHS]; MAX_SEGMENTS],
            actuator_path: [[0; MAX_PATHS]; MAX_SEGMENTS],
            slot_of: [[0; MAX_PATHS]; MAX_SEGMENTS],
            slot_segment: [0; MAX_LATENT],
            slot_actuator: [0; MAX_LATENT],
            na: 0,
            free: [false; CHAIN_DIM],
        };
        let total: usize = chain.links().iter().map(|k| k.segment.n_actuators()).sum();
        if total > MAX_LATENT {
            return Err(ChainEstimateError::TooManyActuators { got: total });
        }
        for (i, link) in chain.links().iter().enumerate() {
            let seg = &link.segment;
            l.n_sensors[i] = seg.n_sensors();
            l.n_actuators[i] = seg.n_actuators();
            l.p_max[i] = seg.max_pressure();
            let free = seg.features().free();
            for c in 0..4 {
                l.free[4 * i + c] = free[c];
            }
            let mut path_slot = [None; MAX_PATHS];
            for a in 0..seg.n_actuators() {
                let k = seg.actuator_path(a).unwrap_or(0);
                l.actuator_path[i][a] = k;
                l.slot_of[i][a] = l.na;
                l.slot_segment[l.na] = i;
                l.slot_actuator[l.na] = a;
                path_slot[k] = Some(l.na);
                l.na += 1;
            }
            let interface = seg.features().interface;
            for j in 0..seg.n_sensors() {
                let k = seg.sensor_path(j).unwrap_or(0);
                l.sensor_path[i][j] = k;
                let k_int = seg.path(k).and_then(|p| p.interface_stiffness);
                l.sensor_slot[i][j] = match (interface, path_slot[k], k_int) {
                    (true, Some(s), Some(ki)) if ki > 0.0 => Some((s, ki)),
                    _ => None,
                };
            }
        }
        Ok(l)
    }
}

/// What a tick leaves for the next: the estimate, its covariance over the
/// full index space (state units and scaled pressures; zero for held
/// pressures and pinned components), the model's linearisation there and
/// the interface splits.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Last {
    /// The full point: stacked state, then scaled pressures per slot.
    x: Vector,
    cov: Square,
    /// Whether the pressures were latent (their covariance is not zero).
    latent: bool,
    /// `T^-1 = (I - dG/dQ)^-1` at the estimate (a pinned component's row
    /// and column those of the identity).
    t_inv: Stacked,
    /// `dQ/du = T^-1 dG/du` at the estimate (state units per unit of
    /// scaled pressure; `[component][slot]`).
    sensitivity: [[f64; MAX_LATENT]; CHAIN_DIM],
    /// The model's error `e = Q - G(Q, P)` at the estimate (state units;
    /// 0 for pinned components).
    model_error: [f64; CHAIN_DIM],
    paths: [[PathState; MAX_PATHS]; MAX_SEGMENTS],
}

impl Last {
    const EMPTY: Last = Last {
        x: [0.0; NX],
        cov: [[0.0; NX]; NX],
        latent: false,
        t_inv: [[0.0; CHAIN_DIM]; CHAIN_DIM],
        sensitivity: [[0.0; MAX_LATENT]; CHAIN_DIM],
        model_error: [0.0; CHAIN_DIM],
        paths: [[PathState {
            path_length: 0.0,
            component_length: 0.0,
            tension: 0.0,
            actuator_tension: 0.0,
            sensor_tension: 0.0,
            dt_dlk: 0.0,
            dlx_dlk: 0.0,
            dt_dp: 0.0,
            dt_dlk_other: 0.0,
            force_polynomial: 0.0,
            force_polynomial_slope: 0.0,
            pressure: 0.0,
            actuator_on_branch: false,
            sensor_in_range: false,
        }; MAX_PATHS]; MAX_SEGMENTS],
    };
}

type Stacked = [[f64; CHAIN_DIM]; CHAIN_DIM];

/// The state estimator of a chain: the chain, the settings, the sensors'
/// memories, the last tick's posterior and the solve's workspace (so that
/// a tick touches only the blocks of its own size).
///
/// The solve of a tick: from the start (warm: the last estimate, moved
/// along `dQ/du` by the measured pressures' change, with latent pressures
/// below their actuator's threshold put on it; cold: the model's
/// equilibrium), each iteration forms the normal equations `H = J^T J`,
/// `g = J^T r` of all rows (prior included), holds the latent pressures on
/// a bound of `[0, 1]` whose descent points out of it, and an actuator's
/// kink the step would cross as a constraint (`ChainEstimator::kink`),
/// solves for the step (Cholesky), stops when the predicted decrease is at
/// most the tolerance, and otherwise takes the step (scaled so that no
/// segment's state moves more than the mechanics solve allows, projected
/// onto the box, halved until the cost falls by at least `1e-4` of the
/// first-order prediction). A warm start that fails is followed by a
/// second start from the model's equilibrium under the tick's (or the
/// last estimate's) pressures.
#[derive(Clone)]
pub struct ChainEstimator {
    chain: Chain,
    settings: ChainEstimatorSettings,
    layout: Layout,
    memory: [SensorMemory; MAX_SEGMENTS],
    /// Whether the current of `lasts` holds an estimate (the next tick is
    /// warm).
    warm: bool,
    /// The last tick's posterior (`lasts[current]`) and the buffer the next
    /// is written into (so that a tick solved again reads the prior it was
    /// solved under).
    lasts: [Last; 2],
    current: usize,
    /// Ticks since the last estimate that did not converge.
    missed: u32,
    /// The probability that the model is exact ([`model_check`]).
    exact_model: model_check::Belief,
    /// The sensor fault tests' memory ([`faults`]).
    health: faults::Health,
    ws: Workspace,
}

impl core::fmt::Debug for ChainEstimator {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("ChainEstimator")
            .field("chain", &self.chain)
            .field("settings", &self.settings)
            .field("memory", &self.memory)
            .field("warm", &self.warm)
            .field("missed", &self.missed)
            .field("exact_model", &self.exact_model)
            .finish_non_exhaustive()
    }
}

/// A tick's checked readings.
struct Readings {
    lengths: [[f64; MAX_PATHS]; MAX_SEGMENTS],
    valid: [[bool; MAX_PATHS]; MAX_SEGMENTS],
    /// Per slot, the measured scaled pressure.
    measured: Option<[f64; MAX_LATENT]>,
}

/// The unknowns of a tick and their prior (beside its whitening, in the
/// workspace).
#[derive(Clone, Copy)]
struct Tick {
    /// Per unknown, its index in the full space (the free state
    /// components first, then the latent pressures' slots).
    idx: [usize; NX],
    /// Per full index, its unknown.
    pos: [Option<usize>; NX],
    nx: usize,
    /// The unknowns that are state components.
    nq: usize,
    /// The full point whose held components (pinned, measured pressures)
    /// the tick keeps.
    template: Vector,
    /// The bounds per unknown.
    lower: Vector,
    upper: Vector,
    /// Where the prior's `z` is linear, `z = x - mean`: its mean (a cold
    /// tick's unknowns, a warm tick's latent pressures).
    mean: Vector,
    /// A warm tick: `z` of the state is `T^-1 (e - e_(t-1))` (the last
    /// estimate's, [`Last`]).
    warm: bool,
}

impl Tick {
    const EMPTY: Tick = Tick {
        idx: [0; NX],
        pos: [None; NX],
        nx: 0,
        nq: 0,
        template: [0.0; NX],
        lower: [f64::NEG_INFINITY; NX],
        upper: [f64::INFINITY; NX],
        mean: [0.0; NX],
        warm: false,
    };
}

/// One evaluation of the model at a point.
#[derive(Clone, Copy)]
struct Eval {
    /// The chain's `G`, its Jacobian and each segment's `dl_k/dq`.
    ev: ChainEvaluation,
    /// The point (unknowns).
    x: Vector,
    /// The prior's `z` there.
    z: Vector,
    /// The cost there.
    cost: f64,
}

impl Eval {
    fn empty() -> Self {
        Self {
            ev: ChainEvaluation::empty(),
            x: [0.0; NX],
            z: [0.0; NX],
            cost: f64::NAN,
        }
    }
}

/// An actuator's kink at a point ([`Model::kink`]).
#[derive(Clone, Copy)]
struct Kink {
    /// Eq. 10's polynomial (N; > 0 taut).
    c: f64,
    /// Its gradient over the unknowns (N per unit).
    grad: Vector,
    /// The point's derivatives are the taut side's.
    taut: bool,
}

/// The solve's buffers, made once: only the blocks of a tick's size are
/// written and read.
#[derive(Clone)]
struct Workspace {
    evals: [Eval; 2],
    tick: Tick,
    /// The prior's whitening: `W = L^-1` with `L L^T = C`, the prior's
    /// covariance over `z`, and on a warm tick `W P` (its rows then `W P
    /// de'`, [`Model::tick`]).
    whiten: Square,
    /// The normal matrix and its Cholesky factor at the current point.
    h: Square,
    factor: Square,
    /// A constrained step's reduced matrix; also the posterior's `L^-1`.
    reduced: Square,
    /// A constrained step's Schur complement and `H^-1 a` columns.
    schur: Square,
    columns: [[f64; NX]; MAX_LATENT],
    /// The kinks of the current point.
    kinks: [Kink; MAX_LATENT],
    /// Scratch of the whitening's product; `de/dx`.
    jz: Square,
    de: [[f64; NX]; CHAIN_DIM],
    /// The prior's covariance over the full space, and over the unknowns.
    cov: Square,
    gathered: Square,
    /// The gradient `g = J^T r` at a solve's final point.
    grad: Vector,
    /// The exact-model test's buffers.
    check: model_check::Scratch,
}

impl Workspace {
    fn new() -> Self {
        Self {
            evals: [Eval::empty(), Eval::empty()],
            tick: Tick::EMPTY,
            whiten: [[0.0; NX]; NX],
            h: [[0.0; NX]; NX],
            factor: [[0.0; NX]; NX],
            reduced: [[0.0; NX]; NX],
            schur: [[0.0; NX]; NX],
            columns: [[0.0; NX]; MAX_LATENT],
            kinks: [Kink {
                c: 0.0,
                grad: [0.0; NX],
                taut: false,
            }; MAX_LATENT],
            jz: [[0.0; NX]; NX],
            de: [[0.0; NX]; CHAIN_DIM],
            cov: [[0.0; NX]; NX],
            gathered: [[0.0; NX]; NX],
            grad: [0.0; NX],
            check: model_check::Scratch::new(),
        }
    }
}

/// A solve's outcome (the factor of the normal matrix at its final point
/// is the workspace's `factor`).
struct Solved {
    at: usize,
    status: ChainEstimateStatus,
    iterations: u32,
    evaluations: u32,
    initial_cost: f64,
    predicted_decrease: f64,
}

/// What a tick's computations read: the chain, the settings, where the
/// sensors and actuators are, the sensors' memories, the last estimate.
#[derive(Clone, Copy)]
struct Model<'a> {
    chain: &'a Chain,
    settings: &'a ChainEstimatorSettings,
    layout: &'a Layout,
    memory: &'a [SensorMemory; MAX_SEGMENTS],
    last: Option<&'a Last>,
    /// Ticks since the last estimate that did not converge.
    missed: u32,
}

impl ChainEstimator {
    /// An estimator for `chain`; each segment's sensor memory starts as
    /// [`Chain::initial_memory`].
    pub fn new(chain: Chain, settings: ChainEstimatorSettings) -> Result<Self, ChainEstimateError> {
        settings.validate()?;
        let layout = Layout::of(&chain)?;
        Ok(Self {
            memory: chain.initial_memory(),
            chain,
            settings,
            layout,
            warm: false,
            lasts: [Last::EMPTY; 2],
            current: 0,
            missed: 0,
            exact_model: model_check::Belief::new(EXACT_MODEL_START),
            health: faults::Health::NEW,
            ws: Workspace::new(),
        })
    }

    /// The chain.
    pub fn chain(&self) -> &Chain {
        &self.chain
    }

    /// The settings.
    pub fn settings(&self) -> &ChainEstimatorSettings {
        &self.settings
    }

    /// The sensors' memory per segment as carried now (entries past the
    /// chain unused).
    pub fn memory(&self) -> &[SensorMemory; MAX_SEGMENTS] {
        &self.memory
    }

    /// Replaces the sensors' memories (per segment, base first; entries
    /// past `memory.len()` kept).
    pub fn set_memory(&mut self, memory: &[SensorMemory]) {
        for (m, v) in self.memory.iter_mut().zip(memory.iter()) {
            *m = *v;
        }
    }

    /// Whether a previous estimate is carried (the next tick is warm).
    pub fn is_warm(&self) -> bool {
        self.warm
    }

    /// Forgets the previous estimate, the exact-model test's belief and
    /// the fault tests' windows and flags (the next tick is cold); the
    /// sensors' memories are kept.
    pub fn reset(&mut self) {
        self.warm = false;
        self.missed = 0;
        self.exact_model = model_check::Belief::new(EXACT_MODEL_START);
        self.health = faults::Health::NEW;
    }

    /// Estimates one tick (module docs). On success the estimate becomes
    /// the next tick's prior and each segment's sensor memory commits the
    /// modelled lengths at the estimate ([`SensorMemory::commit`], as the
    /// single segment's estimator commits); on failure neither happens.
    pub fn estimate(&mut self, m: &ChainMeasurement) -> Result<ChainEstimate, ChainEstimateError> {
        // (the last tick's posterior is read, the next written beside it)
        let (lo, hi) = self.lasts.split_at_mut(1);
        let (prev, next) = if self.current == 0 {
            (&lo[0], &mut hi[0])
        } else {
            (&hi[0], &mut lo[0])
        };
        let model = Model {
            chain: &self.chain,
            settings: &self.settings,
            layout: &self.layout,
            memory: &self.memory,
            last: self.warm.then_some(prev),
            missed: self.missed,
        };
        let mut readings = model.check(m)?;
        // (a sensor the fault test left out is not in the solve)
        let read = readings.valid;
        for i in 0..self.layout.n {
            for j in 0..self.layout.n_sensors[i] {
                readings.valid[i][j] &= !self.health.excluded(i, j);
            }
        }
        let latent = readings.measured.is_none();
        // stale samples, per segment (the single segment's rule,
        // `Readings::drop_repeats`: with the pressures measured, a reading
        // repeated bit for bit while most of its segment's sensors' changed
        // is missing this tick; the fault tests still see it, as a left-out
        // sensor; a segment at rest keeps its readings)
        let mut stale = [[false; MAX_PATHS]; MAX_SEGMENTS];
        if !latent {
            for i in 0..self.layout.n {
                let ns = self.layout.n_sensors[i];
                stale[i] = self.health.stale_samples(
                    i,
                    &readings.valid[i][..ns],
                    &readings.lengths[i][..ns],
                );
                for (v, r) in readings.valid[i].iter_mut().zip(stale[i]) {
                    *v &= !r;
                }
            }
        }
        let cold = !self.warm;
        let mut report = ChainEstimateReport::new(cold, latent);
        let ws = &mut self.ws;
        let (ok, x0, near, start_evals) = model.tick(&readings, ws);
        report.start_evaluations = start_evals;
        let mut solved = None;
        if ok {
            let mut s = model.solve(ws, &readings, &x0, near.as_ref());
            if s.status != ChainEstimateStatus::Converged && !cold {
                // a second start: the model's equilibrium under the tick's
                // pressures (measured, else the last estimate's)
                let first = (s.iterations, s.evaluations);
                let mut x1 = ws.tick.template;
                let (paths, evaluations) = model.equilibrium(&mut x1);
                if let (true, Some(p)) = (latent, paths.as_ref()) {
                    model.lift_to_thresholds(&mut x1, p);
                }
                report.start_evaluations += evaluations;
                report.restarted = true;
                s = model.solve(ws, &readings, &x1, paths.as_ref());
                s.iterations += first.0;
                s.evaluations += first.1;
            }
            solved = Some(s);
        }
        let Some(mut solved) = solved else {
            report.status = ChainEstimateStatus::Singular;
            self.missed = self.missed.saturating_add(1);
            return Err(ChainEstimateError::NotConverged { report });
        };
        let account = |report: &mut ChainEstimateReport, solved: &Solved, ws: &Workspace| {
            report.status = solved.status;
            report.iterations = solved.iterations;
            report.evaluations = solved.evaluations;
            report.initial_cost = solved.initial_cost;
            report.final_cost = ws.evals[solved.at].cost;
            report.predicted_decrease = solved.predicted_decrease;
        };
        account(&mut report, &solved, ws);
        if solved.status != ChainEstimateStatus::Converged {
            self.missed = self.missed.saturating_add(1);
            return Err(ChainEstimateError::NotConverged { report });
        }
        let mut estimate = model.posterior(ws, &readings, solved.at, report, next);
        // the exact-model test (`model_check`) on warm ticks, as the single
        // segment's on tracked ones (a cold tick's prior is so wide that a
        // model a little wrong wins it); the filter's posterior, just
        // written to `next`, is carried on unmixed
        let switch = self.settings.exact_model_switch;
        let mut evidence = (switch > 0.0 && !cold)
            .then(|| model.evidence(ws, &readings, solved.at, next))
            .flatten();
        let belief = self.exact_model.recent_max();
        // the fault tests (`faults`): the used sensors' innovations, the
        // left-out ones' residuals at the estimate (which they do not pull)
        let l = &self.layout;
        let mut z2 = [[f64::NAN; MAX_PATHS]; MAX_SEGMENTS];
        // the modelled lengths at the estimate, and as the exact model
        // predicts them where the tick is tested (m)
        let mut modelled = [[f64::NAN; MAX_PATHS]; MAX_SEGMENTS];
        let mut predicted = [[f64::NAN; MAX_PATHS]; MAX_SEGMENTS];
        if let Some(ev) = &evidence {
            let exact = belief >= faults::EXACT_PREDICTION_GATE;
            for a in 0..ev.rows {
                let (i, j) = ev.row_sensor[a];
                let z = if exact { ev.z_exact[a] } else { ev.z_filter[a] };
                z2[i][j] = z * z;
                predicted[i][j] =
                    readings.lengths[i][j] - ev.nu_exact[a] * self.settings.sensor_noise;
            }
        }
        let inv_s = 1.0 / self.settings.sensor_noise;
        {
            let paths = &ws.evals[solved.at].ev.paths;
            for i in 0..l.n {
                for j in 0..l.n_sensors[i] {
                    modelled[i][j] = paths[i][l.sensor_path[i][j]].component_length;
                    if !predicted[i][j].is_finite() {
                        predicted[i][j] = modelled[i][j];
                    }
                    if read[i][j] && (self.health.excluded(i, j) || stale[i][j]) {
                        let d = (readings.lengths[i][j]
                            - paths[i][l.sensor_path[i][j]].component_length)
                            * inv_s;
                        z2[i][j] = d * d;
                    }
                }
            }
        }
        let newly = self.health.record(&faults::TickFaults {
            z2: &z2,
            lengths: &readings.lengths,
            modelled: &modelled,
            predicted: &predicted,
            n_sensors: &l.n_sensors,
            n: l.n,
            sigma: self.settings.sensor_noise,
            window: self.settings.fault_window,
            fault_chi2: self.settings.fault_chi2,
            readmit_chi2: self.settings.readmit_chi2,
        });
        if let Some((i, j)) = newly {
            // newly left out: its pull is in the exact-model test's evidence
            // of the ticks it built up over (withdrawn; this tick is not
            // tested, as the single segment's) and in the filter's memory
            // of its segment's model error (dropped); the tick is solved
            // again without it, from this solve's estimate, under the same
            // prior
            self.exact_model.withdraw();
            evidence = None;
            readings.valid[i][j] = false;
            let start = Model::full(&ws.tick, &ws.evals[solved.at].x);
            let paths = ws.evals[solved.at].ev.paths;
            let first = (solved.iterations, solved.evaluations);
            let again = model.solve(ws, &readings, &start, Some(&paths));
            if again.status == ChainEstimateStatus::Converged {
                solved = again;
                solved.iterations += first.0;
                solved.evaluations += first.1;
                account(&mut report, &solved, ws);
                estimate = model.posterior(ws, &readings, solved.at, report, next);
            }
            for c in 0..4 {
                next.model_error[4 * i + c] = 0.0;
            }
        }
        self.exact_model
            .step_with(switch, evidence.as_ref().map(|e| (e.exact, e.in_error)));
        if let Some(ev) = &evidence {
            let w = self.exact_model.probability;
            model_check::mix(&mut estimate, w, ev, &model, latent);
        }
        // the sensors' memories commit the estimate's lengths (as the
        // single segment's estimator commits, `SensorMemory::commit`: the
        // filter's)
        let e = &ws.evals[solved.at];
        for i in 0..l.n {
            self.memory[i].commit(&self.chain.links()[i].segment, &e.ev.paths[i]);
        }
        estimate.memory = self.memory;
        for i in 0..l.n {
            for j in 0..l.n_sensors[i] {
                let status = self.health.status[i][j];
                estimate.status[i][j] =
                    if !read[i][j] || (stale[i][j] && status == SensorStatus::Used) {
                        SensorStatus::Missing
                    } else {
                        status
                    };
            }
        }
        self.current = 1 - self.current;
        self.warm = true;
        self.missed = 0;
        Ok(estimate)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_bad_setting_is_named() {
        let s = ChainEstimatorSettings {
            tolerance: 0.0,
            ..ChainEstimatorSettings::default()
        };
        assert_eq!(
            s.validate(),
            Err(ChainEstimateError::Settings(InvalidSetting::new(
                "tolerance",
                "finite and > 0"
            )))
        );
        assert_eq!(ChainEstimatorSettings::default().validate(), Ok(()));
    }
}

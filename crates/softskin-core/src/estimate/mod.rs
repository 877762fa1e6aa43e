//! The state estimator: measured sensor lengths (and, where known, the
//! pressures) -> the state, the pressures and the model's error, every tick
//! of a control loop (seed 000 section 3.2.3; spec section 7; issue 14).
//!
//! # Formulation
//!
//! Each tick solves one maximum a posteriori problem over the joint unknown
//! `x = (q, p)`, the state and the actuators' pressures (bounded to
//! `[0, P_max]`), with the fixed-size Levenberg-Marquardt solver
//! ([`crate::solver`]; the rows are in `tick`):
//!
//! - the sensors: `(l_x,j(q, p) - y_j) / sigma_s`, under a robust loss;
//! - the model: the equilibrium's residual `e = q - g(q, p)` (eq. 17), the
//!   model's error, has a prior carried from tick to tick by a first-order
//!   Gauss-Markov filter (`prior`): spread `model_error`, correlation
//!   time `model_error_ticks`;
//! - the pressures: measured ones are measurements with noise
//!   `pressure_noise`; unknown ones walk by `pressure_walk` per tick from
//!   the last estimate. With the pressures unknown the sensors pick them on
//!   the equilibrium manifold (the paper's sensors-only mode, well posed).
//!
//! The posterior covariance (the solve's information, priors included)
//! carries to the next tick's prior, so the estimator is an iterated
//! extended Kalman filter in information form. Faulty sensors are found by
//! innovation tests over a window and left out, and the model's fit is
//! reported (`faults`).
//!
//! Nothing is allocated after [`Estimator::new`].

pub(crate) mod faults;
pub(crate) mod model_check;
mod posterior;
mod prior;
mod tick;

pub use faults::{Consistency, SensorStatus, MAX_WINDOW, STUCK_WINDOW};

use crate::error::InvalidSetting;
use crate::mechanics::{self, threshold_pressure};
use crate::resultant::PathState;
use crate::segment::{Segment, MAX_PATHS};
use crate::sensor::SensorMemory;
use crate::solver::{
    covariance_analysis, Bounds, LevenbergMarquardt, Loss, SolveReport, SolverSettings,
};
use crate::state::State;
use faults::Health;
use nalgebra::{Matrix4, SMatrix, SVector, Vector4};
use prior::{hold, Process};
use tick::{linearise, Linearised, Tick, FULL};

/// Settings of the estimator. Units: m for lengths, Pa for pressures, the
/// state's units (1/m, -, rad) for the model error.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EstimatorSettings {
    /// Standard deviation of a sensor length measurement (m).
    pub sensor_noise: f64,
    /// Robust loss on the normalised sensor residuals `r / sigma_s`. The
    /// default, Huber at 3 sigma, leaves Gaussian residuals unweighted (so
    /// the covariance stays honest) and bounds a wild sensor's pull until
    /// the innovation test leaves it out.
    pub loss: Loss,
    /// Standard deviation of a measured pressure (Pa).
    pub pressure_noise: f64,
    /// Per-tick standard deviation of the unknown pressures' random walk
    /// (Pa per tick).
    pub pressure_walk: f64,
    /// Stationary standard deviation of the model's error, the equilibrium
    /// residual `e = q - g(q, p)`, per state component `(kx, ky, lambda,
    /// alpha_max)` (1/m, 1/m, -, rad).
    pub model_error: [f64; 4],
    /// Correlation time of the model's error (ticks, > 0): how many ticks a
    /// correction the sensors make is remembered while the pressures stay.
    pub model_error_ticks: f64,
    /// Correlation length of the model's error in pressure (Pa, > 0): a
    /// correction is forgotten as the pressures move away from where it was
    /// made (the model's error depends on the operating point).
    pub model_error_pressure: f64,
    /// Carry each tick's estimate to the next (the filter); `false`: every
    /// tick starts cold, from the model's prior alone.
    pub tracking: bool,
    /// Window of the innovation tests (ticks, 1 to [`MAX_WINDOW`]).
    pub fault_window: usize,
    /// A sensor whose window sum of `z^2` exceeds this is flagged faulty
    /// (chi-square with `fault_window` degrees of freedom; the default, 36
    /// over 5 ticks, has a false-alarm rate of about 2e-6 per tick).
    pub fault_chi2: f64,
    /// A sensor whose sum of `z^2` over the last [`MAX_WINDOW`] ticks
    /// exceeds this is flagged faulty too (a persistent bias; chi-square
    /// with 16 degrees of freedom, the default 60 has a false-alarm rate of
    /// about 1e-6 per tick).
    pub drift_chi2: f64,
    /// A faulty sensor is taken back when its window sum falls below this.
    pub readmit_chi2: f64,
    /// The model fits while the window's mean `z^2` per sensor row is at
    /// most this. Above it, the next tick's sensor noise is `sensor_noise`
    /// times the square root of that mean (a misfit no state explains
    /// widens the sensors' noise), and the fault tests judge each sensor
    /// against the misfit all of them share (docs/estimation.md).
    pub consistency_limit: f64,
    /// Relative eigenvalue threshold under which a direction counts as not
    /// pinned down by the sensors (the estimate's `data_rank`).
    pub rank_tolerance: f64,
    /// The least-squares solver's settings (loss and robust rows are set by
    /// the estimator).
    pub solver: SolverSettings,
    /// The mechanics solve of a cold start.
    pub mechanics: mechanics::EquilibriumSettings,
    /// Probability per tick (in `[0, 0.5]`) that the model switches between
    /// exact and in error, in the test of whether it is exact
    /// ([`Estimate::exact_model_probability`]): on tracked ticks the
    /// estimate is the mixture of the exact model's posterior and the
    /// filter's state, weighted by how well each predicted the sensors.
    /// 0 turns the test off (the estimate is the filter's state).
    pub exact_model_switch: f64,
}

impl Default for EstimatorSettings {
    fn default() -> Self {
        Self {
            sensor_noise: 1e-4,
            loss: Loss::Huber(3.0),
            // the values that do best over issue 14's matrix
            // (docs/estimation.md)
            pressure_noise: 50.0,
            pressure_walk: 20e3,
            model_error: [0.1, 0.1, 0.001, 0.005],
            model_error_ticks: 300.0,
            model_error_pressure: 80e3,
            tracking: true,
            fault_window: 5,
            fault_chi2: 36.0,
            drift_chi2: 60.0,
            readmit_chi2: 10.0,
            consistency_limit: 3.0,
            rank_tolerance: 1e-9,
            solver: SolverSettings {
                max_iterations: 300,
                gradient_tolerance: 1e-10,
                // a minimum can sit on an actuator's slack/taut kink, where
                // the gradient test cannot pass: the step test ends it
                step_tolerance: 1e-10,
                cost_change_tolerance: 1e-14,
                min_predicted_decrease: 1e-8,
                cost_threshold: 1e-16,
                initial_mu: 1e-8,
                eager_jacobian: true,
                ..SolverSettings::default()
            },
            mechanics: mechanics::EquilibriumSettings::default(),
            // (session 19: 1e-3 over 0.02 is as good or better on every
            // cell of issue 14's matrix but one, and 9x closer on an exact
            // model; a model error that appears mid-run costs up to 15 %
            // more over its first ten ticks; docs/estimation.md)
            exact_model_switch: 1e-3,
        }
    }
}

impl EstimatorSettings {
    /// Checks every field; the error names the first bad one.
    pub fn validate(&self) -> Result<(), EstimateError> {
        let positive = |v: f64| v > 0.0 && v.is_finite();
        let bad = |field, requirement| {
            Err(EstimateError::Settings(InvalidSetting::new(
                field,
                requirement,
            )))
        };
        if !positive(self.sensor_noise) {
            return bad("sensor_noise", "finite and > 0");
        }
        if !positive(self.pressure_noise) {
            return bad("pressure_noise", "finite and > 0");
        }
        if !positive(self.pressure_walk) {
            return bad("pressure_walk", "finite and > 0");
        }
        if !self.model_error.iter().all(|v| positive(*v)) {
            return bad("model_error", "finite and > 0");
        }
        if !positive(self.model_error_ticks) {
            return bad("model_error_ticks", "finite and > 0");
        }
        if !positive(self.model_error_pressure) {
            return bad("model_error_pressure", "finite and > 0");
        }
        if !(1..=MAX_WINDOW).contains(&self.fault_window) {
            return bad("fault_window", "1 to 16");
        }
        if !positive(self.fault_chi2) {
            return bad("fault_chi2", "finite and > 0");
        }
        if !positive(self.drift_chi2) {
            return bad("drift_chi2", "finite and > 0");
        }
        if !(self.readmit_chi2 >= 0.0 && self.readmit_chi2 <= self.fault_chi2) {
            return bad("readmit_chi2", "in [0, fault_chi2]");
        }
        if !positive(self.consistency_limit) {
            return bad("consistency_limit", "finite and > 0");
        }
        if !(self.rank_tolerance >= 0.0 && self.rank_tolerance < 1.0) {
            return bad("rank_tolerance", "in [0, 1)");
        }
        if !(0.0..=0.5).contains(&self.exact_model_switch) {
            return bad("exact_model_switch", "in [0, 0.5]");
        }
        if !self.loss.is_valid() {
            return bad("loss", "a finite scale > 0");
        }
        self.solver.validate().map_err(EstimateError::Solver)?;
        Ok(())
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
    Pressures(crate::error::InputError),
    /// A field of [`EstimatorSettings`] is unusable.
    #[error("estimator settings: {0}")]
    Settings(crate::error::InvalidSetting),
    /// A field of the solver's settings (`EstimatorSettings::solver`) is
    /// unusable.
    #[error("estimator settings: solver.{0}")]
    Solver(crate::error::InvalidSetting),
    /// The least-squares solve did not converge; `last` is not an estimate.
    #[error("estimate did not converge: {:?} after {} iterations", report.status, report.iterations)]
    NotConverged {
        /// The solver's report.
        report: SolveReport,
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
    /// The estimated pressures (Pa), one per actuator: the measured ones
    /// fused with the sensors, or, unknown, from the sensors.
    pub pressures: [f64; MAX_PATHS],
    /// Their posterior standard deviations (Pa).
    pub pressure_std: [f64; MAX_PATHS],
    /// The model's error at the estimate, `e = q - g(q, p)` (state units).
    pub model_error: Vector4<f64>,
    /// Its posterior standard deviations.
    pub model_error_std: Vector4<f64>,
    /// Information about the state from the sensors alone (at the
    /// estimated pressures), `J^T W J`.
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
    /// Per sensor: the standardised residual `z_j` of the innovation test
    /// (`faults`); NaN where missing, or where the estimate follows the
    /// sensor all but wholly (leverage near 1: not testable this tick).
    pub standardised: [f64; MAX_PATHS],
    /// Per sensor: final robust weight (1 for an inlier, 0 where missing or
    /// left out as faulty).
    pub weights: [f64; MAX_PATHS],
    /// Per sensor: the modelled length at the estimate (m).
    pub modelled_lengths: [f64; MAX_PATHS],
    /// Per sensor: used, missing or faulty.
    pub status: [SensorStatus; MAX_PATHS],
    /// Bit `j` set: sensor `j` is flagged faulty (left out).
    pub flagged: u8,
    /// Number of sensors.
    pub n_sensors: usize,
    /// The model's fit over the last ticks. Where it does not fit,
    /// `state` and `covariance` lean on `predicted` by as much as the
    /// misfit exceeds `consistency_limit` (`estimate/faults.rs`,
    /// docs/estimation.md).
    pub consistency: Consistency,
    /// The model's own equilibrium under the estimated pressures,
    /// linearised at the estimate (one Newton step from it without the model
    /// error: `q - (I - dg/dq)^-1 e`).
    pub predicted: Option<State>,
    /// The solver's report (both solves, when a sensor was left out).
    pub report: SolveReport,
    /// The probability that the model is exact, that the sensors do not
    /// tell its own equilibrium from the truth: a two-hypothesis test over
    /// the tracked ticks (`estimate/model_check.rs`, docs/estimation.md).
    /// `state`, `covariance` and, where estimated, `pressures` are the
    /// mixture of the exact model's posterior (this weight) and the
    /// filter's; `model_error` and the spreads are the filter's. 0 where
    /// the test is off ([`EstimatorSettings::exact_model_switch`] 0) or the
    /// tick is not tested (a cold tick, one re-solved without a newly
    /// faulty sensor or under the jump hypothesis).
    pub exact_model_probability: f64,
    /// How well the exact model predicted this tick's readings: their
    /// chi-square against its predictive density (before the readings: the
    /// model's equilibrium under the pressures' prior), per sensor row, in
    /// units of the sensors' nominal noise (about 1 where the model is
    /// exact, growing with the square of a model error the sensors see).
    /// NaN where the tick is not tested (as for
    /// [`Self::exact_model_probability`]). [`crate::feedback`] gates its
    /// correction on it.
    pub exact_model_misfit: f64,
    /// The sensor memory after committing this tick.
    pub memory: SensorMemory,
}

impl Estimate {
    /// The unit directions of state space (in state units) that the sensors
    /// do not pin down: eigenvectors of the data information beyond its rank.
    pub fn unconstrained_directions(&self) -> impl Iterator<Item = Vector4<f64>> + '_ {
        (self.data_rank..4).map(|i| self.data_eigenvectors.column(i).into_owned())
    }
    /// True when sensor `j` is flagged as faulty.
    pub fn is_flagged(&self, j: usize) -> bool {
        j < 8 && self.flagged & (1 << j) != 0
    }
}

/// Smallest `1 - h` (a residual's spread, in sensor sigmas squared) for
/// which the sensor's innovation test is made.
const MIN_SPREAD: f64 = 0.05;

/// Twice the final cost per sensor row above which a tick with unknown
/// pressures is solved again under the jump hypothesis (the prior's cost
/// counts too: about 1 per row when the walk fits, tens when it holds a
/// jumped pressure back).
const JUMP_MISFIT: f64 = 9.0;

/// The probability that the model is exact before any tick has tested it.
const EXACT_MODEL_START: f64 = 0.5;

/// Where the probability that the model is exact was at least this as a
/// sensor's reading began to stand still, or on one of the last ticks
/// ([`model_check::Belief::recent_max`]), the stuck test also judges the
/// reading against the exact model's predicted lengths ([`faults`]): a
/// sensor going wrong drives the probability down as its disagreement
/// builds, so the gate looks back to before it.
const EXACT_PREDICTION_GATE: f64 = 0.8;

/// What a tick leaves for the next.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Last {
    state: State,
    covariance: Matrix4<f64>,
    x: SVector<f64, FULL>,
    /// Posterior over `z = (e, p / P_max)`.
    z: SVector<f64, FULL>,
    z_covariance: SMatrix<f64, FULL, FULL>,
    /// How far the estimated scaled pressures moved this tick.
    pressure_step: f64,
    /// `dq*/dp` at the estimate (per unit of scaled pressure).
    sensitivity: SMatrix<f64, 4, MAX_PATHS>,
    /// The final linearisation: the next tick's start is its MAP.
    lin: Linearised,
    /// The eigenvectors of the sensors' information (the next tick's
    /// analysis starts from them).
    data_eigenvectors: Matrix4<f64>,
}

/// The state estimator: the model, its settings, the solver's workspace,
/// the filter's last posterior, the sensors' memory and the fault tests.
#[derive(Clone, Debug)]
pub struct Estimator {
    segment: Segment,
    settings: EstimatorSettings,
    solvers: Solvers,
    process: Process,
    /// The unknowns (and prior components) that are not held.
    free: [bool; FULL],
    last: Option<Last>,
    last_public: Option<(State, Matrix4<f64>)>,
    memory: SensorMemory,
    health: Health,
    /// The probability that the model is exact, and its recent past
    /// ([`model_check`]).
    exact_model: model_check::Belief,
}

/// The solvers of the three sizes of tick ([`tick::FULL`]'s prefixes):
/// pressures measured (held), up to four unknown, up to eight.
#[derive(Clone, Debug)]
struct Solvers {
    held: LevenbergMarquardt<4, { MAX_PATHS + 4 }>,
    four: LevenbergMarquardt<8, { MAX_PATHS + 8 }>,
    eight: LevenbergMarquardt<FULL, { MAX_PATHS + FULL }>,
}

/// What the solves of one tick share (borrowed from the estimator and the
/// measurement, so that no solve copies the segment).
#[derive(Clone, Copy)]
struct TickInputs<'a> {
    seg: &'a Segment,
    /// The unknowns that are not held.
    free: &'a [bool; FULL],
    memory: &'a SensorMemory,
    /// The sensors' lengths (m).
    lengths: &'a [f64; MAX_PATHS],
    /// The sensors in the solve.
    used: &'a [bool; MAX_PATHS],
    /// `1 / sigma_s` (1/m).
    inv_sigma: f64,
    rank_tolerance: f64,
    mechanics: &'a mechanics::EquilibriumSettings,
}

/// A solve's outcome, in the full unknown.
struct Solved {
    x: SVector<f64, FULL>,
    report: SolveReport,
    lin: Linearised,
    /// The solve's covariance (its information's inverse; the
    /// pseudo-inverse where that is singular), zero outside the free
    /// components it solved for.
    covariance: SMatrix<f64, FULL, FULL>,
    /// The components it solved for.
    solved: [bool; FULL],
    weights: [f64; MAX_PATHS],
    /// Solved under the tick's own prior (not the jump hypothesis's
    /// widened one).
    prior_kept: bool,
}

/// A tick's prior over the full `z`, before it is cut to the tick's size.
struct FullPrior {
    mean: SVector<f64, FULL>,
    cov: SMatrix<f64, FULL, FULL>,
    /// Added to the model error's block when the pressures are held: their
    /// measurement noise seen through `dg/dp`.
    extra: Option<Matrix4<f64>>,
}

impl Estimator {
    /// An estimator for `segment`; the sensor memory starts from the model's
    /// `max_length`s.
    pub fn new(segment: Segment, settings: EstimatorSettings) -> Result<Self, EstimateError> {
        settings.validate()?;
        let mut solver_settings = settings.solver;
        solver_settings.loss = settings.loss;
        solver_settings.robust_residuals = MAX_PATHS;
        let f = segment.features();
        let na = segment.n_actuators();
        let mut free = [true; FULL];
        free[..4].copy_from_slice(&f.free());
        for (i, v) in free.iter_mut().enumerate().skip(4) {
            *v = i - 4 < na;
        }
        let mut lo = SVector::<f64, FULL>::zeros();
        let mut hi = SVector::<f64, FULL>::zeros();
        lo[0] = f64::NEG_INFINITY;
        hi[0] = f64::INFINITY;
        lo[1] = f64::NEG_INFINITY;
        hi[1] = f64::INFINITY;
        // a pinned component (Features::free) is held at its straight value
        let straight = State::STRAIGHT;
        (lo[2], hi[2]) = if free[2] {
            (1e-3, f64::INFINITY)
        } else {
            (straight.lambda, straight.lambda)
        };
        (lo[3], hi[3]) = if free[3] {
            (f64::NEG_INFINITY, f64::INFINITY)
        } else {
            (straight.alpha_max, straight.alpha_max)
        };
        for i in 0..na {
            hi[4 + i] = 1.0;
        }
        let bad = |_| EstimateError::Settings(InvalidSetting::new("bounds", "a valid box"));
        let held =
            Bounds::new(lo.fixed_rows::<4>(0).into(), hi.fixed_rows::<4>(0).into()).map_err(bad)?;
        let four =
            Bounds::new(lo.fixed_rows::<8>(0).into(), hi.fixed_rows::<8>(0).into()).map_err(bad)?;
        let eight = Bounds::new(lo, hi).map_err(bad)?;
        let pmax = segment.max_pressure();
        let process = Process {
            per_tick: 1.0 / settings.model_error_ticks,
            per_pressure: pmax / settings.model_error_pressure,
            stationary: settings.model_error.map(|s| s * s),
            pressure_walk: square(settings.pressure_walk / pmax),
            pressure_noise: square(settings.pressure_noise / pmax),
        };
        Ok(Self {
            memory: segment.initial_memory(),
            segment,
            settings,
            solvers: Solvers {
                held: LevenbergMarquardt::with_bounds(solver_settings, held),
                four: LevenbergMarquardt::with_bounds(solver_settings, four),
                eight: LevenbergMarquardt::with_bounds(solver_settings, eight),
            },
            process,
            free,
            last: None,
            last_public: None,
            health: Health::NEW,
            exact_model: model_check::Belief::new(EXACT_MODEL_START),
        })
    }

    /// The segment.
    pub fn segment(&self) -> &Segment {
        &self.segment
    }
    /// The settings.
    pub fn settings(&self) -> &EstimatorSettings {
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
        self.last_public.as_ref()
    }
    /// Forgets the previous estimate and the fault tests' windows (the next
    /// tick is a cold start); the sensor memory is kept.
    pub fn reset(&mut self) {
        self.last = None;
        self.last_public = None;
        self.health = Health::NEW;
        self.exact_model = model_check::Belief::new(EXACT_MODEL_START);
    }

    /// Estimates one tick; on success the estimate becomes the prior of the
    /// next tick and the sensor memory moves.
    ///
    /// The steps, each its own function: check the measurement
    /// (`Readings::check`), the tick's prior (`Estimator::tick_prior`),
    /// the start (`warm_start`), the MAP solve with its fallbacks
    /// (`Solvers::solve_with_fallbacks`), the fault tests and a solve without a
    /// newly faulty sensor (`Estimator::screen`), the fit statistic
    /// (`Estimator::record_fit`), the posterior
    /// (`posterior::assemble`) and the commit (`Estimator::commit`).
    pub fn estimate(&mut self, m: &Measurement) -> Result<Estimate, EstimateError> {
        if !self.settings.tracking {
            self.reset();
        }
        let mut readings = Readings::check(&self.segment, m)?;
        readings.drop_repeats(&self.health);
        let measured = readings.measured(self.segment.n_actuators());
        let (prior, size) = self.tick_prior(measured);
        let misfit_scale = self.misfit_scale();
        let used = self.usable(&readings);
        let memory = self.memory;
        let inputs = TickInputs {
            seg: &self.segment,
            free: &self.free,
            memory: &memory,
            lengths: &readings.lengths,
            used: &used,
            inv_sigma: 1.0 / (self.settings.sensor_noise * misfit_scale),
            rank_tolerance: self.settings.rank_tolerance,
            mechanics: &self.settings.mechanics,
        };
        let start = self
            .last
            .as_ref()
            .and_then(|l| warm_start(&self.segment, l, measured));
        let tracking = self.last.is_some();
        let mut solved = self
            .solvers
            .solve_with_fallbacks(size, &inputs, &prior, start, measured, tracking)?;
        let switch = self.settings.exact_model_switch;
        // (tested on tracked ticks solved under their own prior: not one
        // the jump hypothesis's widened prior won, nor, below, one
        // re-solved without a newly faulty sensor from a cold prior)
        let tested = switch > 0.0 && tracking && solved.prior_kept;
        // (the measured pressures' noise through `dg/dp` at this tick's
        // estimate, not the last tick's: where an actuator went from slack
        // to taut the last one does not see its pressure at all, and the
        // exact model's posterior would be too tight)
        let evidence = tested
            .then(|| {
                let extra = measured.map(|_| self.process.through_pressures(&solved.lin.dz_dx));
                model_check::evidence(&model_check::TickModel {
                    seg: &self.segment,
                    free: &self.free,
                    size,
                    lin: &solved.lin,
                    lengths: &readings.lengths,
                    used: &used,
                    sigma: self.settings.sensor_noise * misfit_scale,
                    prior_mean: &prior.mean,
                    prior_cov: &prior.cov,
                    prior_extra: extra.as_ref(),
                })
            })
            .flatten();
        let predicted = evidence.as_ref().map(|e| e.predicted_lengths);
        let screened = self.screen(
            &readings,
            used,
            measured,
            size,
            &prior,
            misfit_scale,
            &mut solved,
            predicted.as_ref(),
        )?;
        let consistency = self.record_fit(&readings, &screened, misfit_scale);
        let newly_excluded = (0..MAX_PATHS).any(|j| used[j] && !screened.used[j]);
        let evidence = evidence.filter(|_| !newly_excluded);
        if switch > 0.0 && newly_excluded {
            self.exact_model.withdraw();
        }
        self.exact_model.step(switch, evidence.as_ref());
        self.note_rejection(&readings, &screened.used, evidence.is_some());
        let mut estimate = posterior::assemble(
            &self.segment,
            &self.free,
            &self.settings,
            &self.health,
            &readings,
            &solved,
            &screened,
            consistency,
            &mut self.last,
        );
        if let Some(ev) = &evidence {
            model_check::mix(&mut estimate, self.exact_model.probability, ev);
            // (the test's noise was widened by the misfit scale: back to
            // the nominal noise's units)
            if ev.rows > 0 {
                estimate.exact_model_misfit =
                    ev.exact_chi2 * misfit_scale * misfit_scale / ev.rows as f64;
            }
        }
        faults::lean_on_the_prediction(&mut estimate, self.settings.consistency_limit);
        Ok(self.commit(estimate))
    }

    /// The tick's prior over the full `z` (the last posterior carried one
    /// tick on, or a cold one) and the solve's size: 4 unknowns with the
    /// pressures measured (held; their noise enters the model error's
    /// prior through `dg/dp`), else the state and up to 4 or 8 pressures.
    fn tick_prior(&self, measured: Option<&[f64]>) -> (FullPrior, usize) {
        let na = self.segment.n_actuators();
        let carried = self.last.as_ref().map(|l| (l.z, l.z_covariance));
        // how far the pressures moved: measured, or the last tick's move
        let dp = match (&self.last, measured) {
            (Some(l), Some(p)) => norm((0..na).map(|i| p[i] - l.x[4 + i])),
            (Some(l), None) => l.pressure_step,
            _ => 0.0,
        };
        let decay = self.process.decay(dp);
        let (mean, cov) = prior::next(carried, decay, &self.process, measured);
        let extra = match (measured, &self.last) {
            (Some(_), Some(l)) => Some(self.process.through_pressures(&l.lin.dz_dx)),
            _ => None,
        };
        let size = if measured.is_some() {
            4
        } else if na <= 4 {
            8
        } else {
            FULL
        };
        (FullPrior { mean, cov, extra }, size)
    }

    /// The factor on the sensors' noise: where the sensors have not fitted
    /// the model over the last window (mean chi-square per row above
    /// `consistency_limit`), the model or the sensors are wrong in a way no
    /// state explains, and the noise is widened by the misfit so that they
    /// pull no harder than the model they disagree with.
    fn misfit_scale(&self) -> f64 {
        let fit = self.health.fit_mean(self.settings.fault_window);
        if fit > self.settings.consistency_limit {
            libm::sqrt(fit)
        } else {
            1.0
        }
    }

    /// The sensors a tick starts with: valid and not flagged faulty.
    fn usable(&self, readings: &Readings) -> [bool; MAX_PATHS] {
        let mut u = readings.valid;
        for (j, v) in u.iter_mut().enumerate().take(readings.n) {
            *v &= self.health.faulty & (1 << j) == 0;
        }
        u
    }

    /// The fault tests on a solved tick: a sensor whose reading stands
    /// still while the model moves (stuck), else one whose innovations
    /// stand out ([`Estimator::newly_faulty`]), is left out and the tick
    /// solved again without it from a cold prior (the filter's memory of
    /// the model error took in its pull).
    #[allow(clippy::too_many_arguments)]
    fn screen(
        &mut self,
        readings: &Readings,
        mut used: [bool; MAX_PATHS],
        measured: Option<&[f64]>,
        size: usize,
        prior: &FullPrior,
        misfit_scale: f64,
        solved: &mut Solved,
        predicted: Option<&[f64; MAX_PATHS]>,
    ) -> Result<Screened, EstimateError> {
        let seg = &self.segment;
        let n = readings.n;
        let valid = &readings.valid;
        // (a repeated reading is tested as a left-out one)
        let seen = readings.seen();
        let sigma = self.settings.sensor_noise;
        let cov = covariance_of(seg, &self.process, solved);
        let z = standardised(seg, solved, &cov, &readings.lengths, &seen, &used, sigma);
        // The stuck test: the readings against the modelled lengths.
        let mut newly_stuck = None;
        // per sensor, the model's belief as a stuck reading began
        let mut behind_belief = [0.0f64; MAX_PATHS];
        let belief = self.exact_model.recent_max();
        let mut live = [false; MAX_PATHS];
        // per sensor: its modelled length and the exact model's prediction
        let mut lengths_now = [(0.0, None); MAX_PATHS];
        for j in 0..n {
            if !seen[j] {
                continue;
            }
            let k = seg.sensor_path(j).unwrap_or(0);
            let modelled = solved.lin.ev.paths[k].component_length;
            let exact = predicted.map(|p| p[j]).filter(|v| v.is_finite());
            lengths_now[j] = (modelled, exact);
            self.health.push_reading(
                j,
                readings.lengths[j],
                modelled,
                exact.unwrap_or(modelled),
                sigma,
                belief,
            );
            live[j] = !self.health.frozen[j].frozen();
        }
        for j in 0..n {
            if !seen[j] {
                continue;
            }
            let (modelled, exact) = lengths_now[j];
            // (with the pressures measured: without them the modelled
            // lengths follow the readings, and a fit that is off for a few
            // ticks would look like a stuck sensor)
            let behind = exact
                .filter(|_| !self.health.model_rejected)
                .and_then(|p| self.health.left_behind(j, p, sigma))
                .map(|b| b.max(belief))
                .filter(|&b| b >= EXACT_PREDICTION_GATE);
            let still = self.health.stillness(j, sigma);
            let stuck = still.is_some_and(|s| s.still && s.moved) || behind.is_some();
            // (a frozen reading is stuck without the pressures too: no fit
            // that is off for a few ticks looks like one)
            let another_live = (0..n).any(|o| o != j && live[o]);
            let frozen = self.health.frozen[j].stuck(
                modelled,
                exact.unwrap_or(modelled),
                sigma,
                another_live,
            );
            if (measured.is_some() && stuck) || frozen {
                self.health.stuck |= 1 << j;
                if let Some(b) = behind {
                    behind_belief[j] = b;
                }
            }
            // (a repeated reading is out of this tick's solve already: a
            // stuck one is flagged without a second solve)
            if readings.repeated[j] && self.health.stuck & (1 << j) != 0 {
                self.health.faulty |= 1 << j;
            }
            if used[j] && self.health.stuck & (1 << j) != 0 && newly_stuck.is_none() {
                newly_stuck = Some(j);
            }
        }
        let out = (0..n).filter(|&j| valid[j] && !used[j]).count();
        let newly_stuck = newly_stuck.filter(|_| 2 * (out + 1) <= n);
        let relative = z.map(|v| v / misfit_scale);
        let Some(j) = newly_stuck.or_else(|| self.newly_faulty(&relative, valid, &used, n)) else {
            return Ok(Screened {
                covariance: cov,
                z,
                used,
            });
        };
        used[j] = false;
        // (a reading left behind: the exact-model test's evidence since it
        // stood still is withdrawn)
        self.exact_model.withdraw_to(behind_belief[j]);
        let (mean, cold_cov) = prior::next(None, 1.0, &self.process, measured);
        let cold = FullPrior {
            mean,
            cov: cold_cov,
            extra: prior.extra,
        };
        let memory = self.memory;
        let inputs = TickInputs {
            seg,
            free: &self.free,
            memory: &memory,
            lengths: &readings.lengths,
            used: &used,
            inv_sigma: 1.0 / (sigma * misfit_scale),
            rank_tolerance: self.settings.rank_tolerance,
            mechanics: &self.settings.mechanics,
        };
        let again = self.solvers.solve(
            size,
            &inputs,
            &cold,
            solved.x,
            Some(&solved.lin.ev.paths),
            None,
        )?;
        let mut r = counted_with(again.report, &solved.report);
        r.initial_cost = solved.report.initial_cost;
        *solved = Solved { report: r, ..again };
        self.health.faulty |= 1 << j;
        self.health.clear(j);
        let cov = covariance_of(seg, &self.process, solved);
        let z = standardised(seg, solved, &cov, &readings.lengths, &seen, &used, sigma);
        Ok(Screened {
            covariance: cov,
            z,
            used,
        })
    }

    /// After a tested tick: while a sensor is left out and the others
    /// reject the exact model (its probability under
    /// [`EXACT_PREDICTION_GATE`]), the model went wrong, and until it is
    /// believed again no sensor is judged against the exact model's
    /// prediction (a model that went wrong in a way seen mostly by one or
    /// two sensors is not those sensors stuck).
    fn note_rejection(&mut self, readings: &Readings, used: &[bool; MAX_PATHS], tested: bool) {
        if !tested {
            return;
        }
        if self.exact_model.probability >= EXACT_PREDICTION_GATE {
            self.health.model_rejected = false;
            return;
        }
        let mut out = readings.valid.iter().zip(used).take(readings.n);
        if out.any(|(&v, &u)| v && !u) {
            self.health.model_rejected = true;
        }
    }

    /// Records the tick's innovations in the fault tests' windows (a
    /// sensor left out comes back once its window agrees again and, if it
    /// was stuck, its reading moves) and returns the model's fit.
    fn record_fit(
        &mut self,
        readings: &Readings,
        screened: &Screened,
        misfit_scale: f64,
    ) -> Consistency {
        let window = self.settings.fault_window;
        let sigma = self.settings.sensor_noise;
        let (z, used) = (&screened.z, &screened.used);
        let mut chi2 = 0.0;
        let mut rows = 0;
        let seen = readings.seen();
        for j in 0..readings.n {
            if !seen[j] || z[j].is_nan() {
                continue;
            }
            let z2 = z[j] * z[j];
            if used[j] {
                chi2 += z2;
                rows += 1;
            }
            // (the fault tests are relative to the misfit all sensors share)
            let z2 = z2 / (misfit_scale * misfit_scale);
            if !used[j] && self.health.faulty & (1 << j) != 0 {
                let (sum, full) = self.health.sum_with(j, z2, window);
                // a stuck sensor comes back only once its reading moves
                let moving = self.health.stuck & (1 << j) == 0
                    || self.health.stillness(j, sigma).is_some_and(|s| !s.still);
                if full && sum < self.settings.readmit_chi2 && moving {
                    self.health.stuck &= !(1 << j);
                    // agrees again: back in from the next tick
                    self.health.faulty &= !(1 << j);
                    self.health.clear(j);
                    continue;
                }
            }
            self.health.push(j, z2);
        }
        let window_mean = self.health.push_fit(chi2, rows, window);
        Consistency {
            chi2,
            rows,
            window_mean,
            fits: window_mean <= self.settings.consistency_limit,
        }
    }

    /// Commits the tick whose posterior [`posterior::assemble`] wrote as
    /// the next tick's prior: the sensors' memory moves with the modelled
    /// lengths ([`SensorMemory::commit`]).
    fn commit(&mut self, mut estimate: Estimate) -> Estimate {
        if let Some(last) = &self.last {
            self.memory.commit(&self.segment, &last.lin.ev.paths);
        }
        estimate.memory = self.memory;
        self.last_public = Some((estimate.state, estimate.covariance));
        estimate
    }

    /// The sensor the innovation tests flag this tick, if any: its sum over
    /// the short window above `fault_chi2` (a jump, a wild reading) or over
    /// the long window ([`MAX_WINDOW`] ticks) above `drift_chi2` (a
    /// persistent bias the filter half follows, a stuck sensor whose truth
    /// moves slowly), the most exceeding; it must stand out (over the short
    /// window more than half of all sensors' sum, over the long one three
    /// times any other sensor's), and at most half of the sensors are left
    /// out.
    fn newly_faulty(
        &self,
        z: &[f64; MAX_PATHS],
        valid: &[bool; MAX_PATHS],
        used: &[bool; MAX_PATHS],
        n: usize,
    ) -> Option<usize> {
        let out = (0..n).filter(|&j| valid[j] && !used[j]).count();
        if 2 * (out + 1) > n {
            return None;
        }
        let s = &self.settings;
        let mut best: Option<(usize, f64, f64)> = None;
        let mut total_short = 0.0;
        for j in 0..n {
            if !used[j] {
                continue;
            }
            if z[j].is_nan() {
                continue;
            }
            let z2 = z[j] * z[j];
            let (short, _) = self.health.sum_with(j, z2, s.fault_window);
            let (long, _) = self.health.sum_with(j, z2, MAX_WINDOW);
            total_short += short;
            let excess = (short / s.fault_chi2).max(long / s.drift_chi2);
            if best.is_none_or(|(_, b, _)| excess > b) {
                best = Some((j, excess, short));
            }
        }
        let (j, excess, short) = best?;
        let (long, _) = self.health.sum_with(j, z[j] * z[j], MAX_WINDOW);
        // the others' largest long sum: a model error spreads over several
        // sensors, a faulty sensor stands out
        let mut other = 0.0f64;
        for k in (0..n).filter(|&k| used[k] && k != j && !z[k].is_nan()) {
            other = other.max(self.health.sum_with(k, z[k] * z[k], MAX_WINDOW).0);
        }
        let dominates = if short > s.fault_chi2 {
            short > 0.5 * total_short
        } else {
            long > 3.0 * other
        };
        (excess > 1.0 && dominates).then_some(j)
    }
}

/// A measurement checked against the segment, in fixed-size arrays.
struct Readings {
    /// Number of sensors.
    n: usize,
    /// The sensors' lengths (m); unused where not valid.
    lengths: [f64; MAX_PATHS],
    /// Which readings are present.
    valid: [bool; MAX_PATHS],
    /// Readings that repeat the last tick's while most changed (stale
    /// samples, [`Readings::drop_repeats`]): not valid this tick, but seen
    /// by the fault tests.
    repeated: [bool; MAX_PATHS],
    /// The measured pressures over `P_max`, when measured.
    pressures: Option<[f64; MAX_PATHS]>,
}

impl Readings {
    /// `m` checked: one length per sensor (finite and > 0 where valid),
    /// one validity flag per sensor if any, the pressures as
    /// [`mechanics::check_pressures`] wants them.
    fn check(seg: &Segment, m: &Measurement) -> Result<Readings, EstimateError> {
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
        let pressures = match m.pressures {
            Some(p) => {
                mechanics::check_pressures(seg, p).map_err(EstimateError::Pressures)?;
                let mut scaled = [0.0; MAX_PATHS];
                for (s, p) in scaled.iter_mut().zip(p) {
                    *s = p / seg.max_pressure();
                }
                Some(scaled)
            }
            None => None,
        };
        Ok(Readings {
            n,
            lengths,
            valid,
            repeated: [false; MAX_PATHS],
            pressures,
        })
    }

    /// A reading that repeats the last tick's bit for bit while most of the
    /// sensors' changed ([`faults::stale_samples`]) is a stale sample, not a new measurement: this tick takes it as
    /// missing (a repeated value counted again as new would pull the
    /// estimate toward its own noise draw, tick after tick), and the stuck
    /// test still sees it (`repeated`). Where as many readings repeat as
    /// change (a held input, a skin at rest sensed without noise or with
    /// coarsely quantised sensors, one of them flickering) they are all
    /// kept, and so are they without the pressures: then the
    /// sensors are the state's only source, the walk of the pressures'
    /// prior forgets the last tick's reading, and a length that did not
    /// change (a noise-free or coarsely quantised sensor on a path the
    /// motion does not move) still pins the state.
    fn drop_repeats(&mut self, health: &Health) {
        if self.pressures.is_none() {
            return;
        }
        let n = self.n;
        self.repeated = faults::stale_samples(&self.valid[..n], &self.lengths[..n], &health.frozen);
        for (v, r) in self.valid.iter_mut().zip(self.repeated) {
            *v &= !r;
        }
    }

    /// The readings present: valid this tick, or repeated.
    fn seen(&self) -> [bool; MAX_PATHS] {
        core::array::from_fn(|j| self.valid[j] || self.repeated[j])
    }

    /// The measured pressures over `P_max` of the `na` actuators.
    fn measured(&self, na: usize) -> Option<&[f64]> {
        self.pressures.as_ref().map(|p| &p[..na])
    }
}

/// A warm start from the last tick: the point, the interface splits'
/// guess and the linearisation whose MAP starts the solve.
type WarmStart<'a> = (
    SVector<f64, FULL>,
    Option<&'a [PathState; MAX_PATHS]>,
    Option<&'a Linearised>,
);

/// The start from the last tick: its estimate moved along the model's
/// pressure sensitivity (a pressure change does not lag); `None` when that
/// is not a usable point (then the tick starts cold).
fn warm_start<'a>(seg: &Segment, l: &'a Last, measured: Option<&[f64]>) -> Option<WarmStart<'a>> {
    let na = seg.n_actuators();
    let pmax = seg.max_pressure();
    let mut x = l.x;
    if let Some(p) = measured {
        let mut dp = SVector::<f64, MAX_PATHS>::zeros();
        for i in 0..na {
            dp[i] = p[i] - l.x[4 + i];
            x[4 + i] = p[i];
        }
        let dq = l.sensitivity * dp;
        for a in 0..4 {
            x[a] += dq[a];
        }
    } else {
        // An unknown pressure below its actuator's threshold starts at the
        // threshold: the same skin (the actuator is slack either way), but
        // on the edge where the sensors' gradient sees the actuator start
        // to pull (below it the gradient in that pressure is zero, and a
        // ramp that starts could never be followed).
        for i in 0..na {
            if let Some(threshold) = threshold_pressure(seg, i, &l.lin.ev.paths) {
                let t = threshold / pmax * (1.0 + 1e-6);
                if x[4 + i] < t && t <= 1.0 {
                    x[4 + i] = t;
                }
            }
        }
    }
    // (with the pressures held, the last linearisation's MAP starts the
    // solve; with them unknown it would not: an actuator slack there has
    // no gradient in its pressure, and the step's kinks cost more
    // evaluations than it saves)
    let lin = measured.is_some().then_some(&l.lin);
    (x.iter().all(|v| v.is_finite()) && x[2] > 1e-3).then_some((x, Some(&l.lin.ev.paths), lin))
}

/// What the fault tests leave of a solved tick (the solve itself, re-run
/// where they left a sensor out, is the caller's, kept in place).
struct Screened {
    /// The covariance of the full unknown ([`covariance_of`]).
    covariance: SMatrix<f64, FULL, FULL>,
    /// The sensors' standardised residuals ([`standardised`]).
    z: [f64; MAX_PATHS],
    /// The sensors in the final solve.
    used: [bool; MAX_PATHS],
}

/// The covariance of the full unknown after `s`: the solved components'
/// ([`Solved::covariance`]), a held measured pressure's its noise, the
/// rest zero.
fn covariance_of(seg: &Segment, process: &Process, s: &Solved) -> SMatrix<f64, FULL, FULL> {
    let mut c = s.covariance;
    for i in 0..seg.n_actuators() {
        if !s.solved[4 + i] {
            c[(4 + i, 4 + i)] = process.pressure_noise;
        }
    }
    c
}

/// `prior` with its first `na` pressures' variance widened by the whole
/// range (the jump hypothesis: a command that stepped).
fn widened(prior: &FullPrior, na: usize) -> FullPrior {
    let mut wide = FullPrior {
        mean: prior.mean,
        cov: prior.cov,
        extra: prior.extra,
    };
    for i in 0..na {
        wide.cov[(4 + i, 4 + i)] += 1.0;
    }
    wide
}

/// `later`'s report with `earlier`'s iterations and evaluations added (a
/// tick solved twice reports its whole work).
fn counted_with(mut later: SolveReport, earlier: &SolveReport) -> SolveReport {
    later.iterations += earlier.iterations;
    later.evaluations += earlier.evaluations;
    later.jacobian_evaluations += earlier.jacobian_evaluations;
    later.accepted_steps += earlier.accepted_steps;
    later
}

/// `x^2` (`f64::powi` needs `std`).
fn square(x: f64) -> f64 {
    x * x
}

/// The Euclidean norm of the values.
fn norm(v: impl Iterator<Item = f64>) -> f64 {
    libm::sqrt(v.map(|x| x * x).sum())
}

/// What a solve of one size needs: the segment, the free components, the
/// prior, the sensors' memory, the lengths, the sensors used, `1/sigma_s`,
/// the rank tolerance, the start, the interface splits' guess and the last
/// tick's linearisation (whose MAP starts the solve).
/// A cold start: the prior's pressures (a measured pressure is its
/// measurement; an unknown one starts at its actuator's threshold, see
/// [`threshold_pressure`]) and the model's equilibrium under them (the
/// straight state if it has none).
fn cold_start(
    inputs: &TickInputs,
    mean: &SVector<f64, FULL>,
    measured: bool,
) -> SVector<f64, FULL> {
    let seg = inputs.seg;
    let na = seg.n_actuators();
    let pmax = seg.max_pressure();
    let mut x = SVector::<f64, FULL>::zeros();
    let mut p = [0.0; MAX_PATHS];
    for i in 0..na {
        x[4 + i] = mean[4 + i].clamp(0.0, 1.0);
        p[i] = x[4 + i] * pmax;
    }
    let eq = mechanics::solve(
        seg,
        &p[..na],
        inputs.memory,
        mechanics::Start::STRAIGHT,
        inputs.mechanics,
    )
    .ok();
    let q = eq
        .map(|e| e.state)
        .filter(|q| q.is_finite())
        .unwrap_or(State::STRAIGHT);
    if let (false, Some(eq)) = (measured, eq) {
        for i in 0..na {
            if let Some(t) = threshold_pressure(seg, i, &eq.paths) {
                let t = t / pmax * (1.0 + 1e-6);
                if x[4 + i] < t && t <= 1.0 {
                    x[4 + i] = t;
                }
            }
        }
    }
    x[0] = q.kx;
    x[1] = q.ky;
    x[2] = q.lambda;
    x[3] = q.alpha_max;
    x
}

impl Solvers {
    /// The tick's MAP solve from `start` (else cold, [`cold_start`]), a
    /// cold start where the warm one fails, then [`last_resort`]. With the
    /// pressures unknown and a last tick (`tracking`), a solve whose
    /// sensors misfit ([`JUMP_MISFIT`]) is tried again under the jump
    /// hypothesis ([`widened`]: a command stepping from one actuator to the
    /// next), and the lower cost kept.
    fn solve_with_fallbacks(
        &mut self,
        size: usize,
        inputs: &TickInputs,
        prior: &FullPrior,
        start: Option<WarmStart<'_>>,
        measured: Option<&[f64]>,
        tracking: bool,
    ) -> Result<Solved, EstimateError> {
        let cold = |inputs: &TickInputs| cold_start(inputs, &prior.mean, measured.is_some());
        let first = match start {
            Some((x0, guess, lin)) => self
                .solve(size, inputs, prior, x0, guess, lin)
                .or_else(|_| self.solve(size, inputs, prior, cold(inputs), None, None)),
            None => self.solve(size, inputs, prior, cold(inputs), None, None),
        };
        let solved = first.or_else(|e| {
            last_resort(self, e, size, inputs, prior, measured).map(|s| Solved {
                prior_kept: false,
                ..s
            })
        })?;
        if measured.is_some() || !tracking {
            return Ok(solved);
        }
        let n = inputs.seg.n_sensors();
        let rows = (0..n).filter(|&j| inputs.used[j]).count().max(1) as f64;
        if 2.0 * solved.report.final_cost <= JUMP_MISFIT * rows {
            return Ok(solved);
        }
        let wide = widened(prior, inputs.seg.n_actuators());
        let x0 = cold_start(inputs, &prior.mean, false);
        match self.solve(size, inputs, &wide, x0, None, None) {
            Ok(jump) if jump.report.final_cost < solved.report.final_cost => {
                let report = counted_with(jump.report, &solved.report);
                Ok(Solved {
                    report,
                    prior_kept: false,
                    ..jump
                })
            }
            _ => Ok(solved),
        }
    }

    /// One MAP solve from `x0` over the first `size` components of the
    /// full unknown (the rest held at `x0`'s values), the interface splits
    /// started from `guess` and the solve from `start`'s MAP.
    fn solve(
        &mut self,
        size: usize,
        inputs: &TickInputs,
        prior: &FullPrior,
        x0: SVector<f64, FULL>,
        guess: Option<&[PathState; MAX_PATHS]>,
        start: Option<&Linearised>,
    ) -> Result<Solved, EstimateError> {
        match size {
            4 => solve_tick(&mut self.held, inputs, prior, x0, guess, start),
            8 => solve_tick(&mut self.four, inputs, prior, x0, guess, start),
            _ => solve_tick(&mut self.eight, inputs, prior, x0, guess, start),
        }
    }
}

/// With the pressures unknown, the solves a tick tries when the warm and
/// cold starts fail (`e`, else returned): the cold start under the
/// jump hypothesis ([`widened`]), then from mid-range pressures (a
/// kink's other basin).
fn last_resort(
    solvers: &mut Solvers,
    e: EstimateError,
    size: usize,
    inputs: &TickInputs,
    prior: &FullPrior,
    measured: Option<&[f64]>,
) -> Result<Solved, EstimateError> {
    if measured.is_some() {
        return Err(e);
    }
    let na = inputs.seg.n_actuators();
    let wide = widened(prior, na);
    let x0 = cold_start(inputs, &prior.mean, false);
    solvers
        .solve(size, inputs, &wide, x0, None, None)
        .or_else(|_| {
            let mut mid = prior.mean;
            for i in 0..na {
                mid[4 + i] = 0.5;
            }
            let x0 = cold_start(inputs, &mid, false);
            solvers.solve(size, inputs, &wide, x0, None, None)
        })
}

/// One MAP solve over the first `N` components of the full unknown.
fn solve_tick<const N: usize, const R: usize>(
    solver: &mut LevenbergMarquardt<N, R>,
    inputs: &TickInputs,
    prior: &FullPrior,
    x0: SVector<f64, FULL>,
    guess: Option<&[PathState; MAX_PATHS]>,
    start: Option<&Linearised>,
) -> Result<Solved, EstimateError> {
    let TickInputs {
        seg,
        free,
        memory,
        lengths,
        used,
        inv_sigma,
        rank_tolerance,
        ..
    } = *inputs;
    let not_converged = |report: SolveReport, x: &SVector<f64, FULL>| EstimateError::NotConverged {
        report,
        last: State::new(x[0], x[1], x[2], x[3]),
    };
    let cut = prior::Prior::<N>::new(&prior.mean, &prior.cov, free, prior.extra.as_ref()).ok_or(
        EstimateError::Settings(InvalidSetting::new(
            "model_error",
            "a positive definite prior",
        )),
    )?;
    let mut tick = Tick::<N>::new(
        seg,
        memory,
        *lengths,
        *used,
        inv_sigma,
        &cut,
        x0,
        guess.copied(),
    );
    let mut x = SVector::<f64, N>::zeros();
    x.copy_from(&x0.rows(0, N));
    if let Some(xs) = start.and_then(|l| linear_start(seg, l, &x0, lengths, used, inv_sigma, &cut))
    {
        for i in 0..N {
            // an unknown pressure the start raised to its threshold stays
            // at least there (the linearisation, slack, does not see it)
            x[i] = if i >= 4 && x0[i] > start.map_or(0.0, |l| l.x[i]) {
                xs[i].max(x0[i])
            } else {
                xs[i]
            };
        }
    }
    let mut report = solver.solve(&mut tick, &mut x);
    report.evaluations += tick.extra_evaluations;
    report.jacobian_evaluations += tick.extra_evaluations;
    let xf = tick.full(&x);
    if !report.converged() {
        return Err(not_converged(report, &xf));
    }
    let (Some(info), Some(w)) = (solver.information().copied(), solver.weights().copied()) else {
        return Err(not_converged(report, &xf));
    };
    let lin = match tick.last {
        Some(l) if l.x == xf => l,
        _ => {
            let ev = tick
                .evaluation(&xf, true)
                .ok_or_else(|| not_converged(report, &xf))?;
            report.evaluations += 1;
            report.jacobian_evaluations += 1;
            linearise(seg, &xf, &ev).ok_or_else(|| not_converged(report, &xf))?
        }
    };
    let mut f = [true; N];
    f.copy_from_slice(&free[..N]);
    let mut m = 0.5 * (info + info.transpose());
    hold(&mut m, &f, 1.0);
    let mut c = match m.cholesky().map(|c| c.inverse()) {
        Some(c) if crate::math::all_finite(&c) => c,
        _ => covariance_analysis(&m, rank_tolerance)
            .map(|a| a.pseudo_inverse)
            .unwrap_or_else(SMatrix::zeros),
    };
    hold(&mut c, &f, 0.0);
    let mut covariance = SMatrix::<f64, FULL, FULL>::zeros();
    covariance.fixed_view_mut::<N, N>(0, 0).copy_from(&c);
    let mut solved = [false; FULL];
    solved[..N].fill(true);
    let mut weights = [0.0; MAX_PATHS];
    for (j, v) in weights.iter_mut().enumerate() {
        *v = if used[j] { w[j] } else { 0.0 };
    }
    Ok(Solved {
        x: xf,
        report,
        lin,
        covariance,
        solved,
        weights,
        prior_kept: true,
    })
}

/// The MAP of a tick under the last tick's linearisation `lin` (one
/// Gauss-Newton step from it, no evaluation), with this tick's lengths,
/// prior and held components (`x0`'s past `N`); `None` when the normal
/// matrix is singular or the step is not finite.
fn linear_start<const N: usize>(
    seg: &Segment,
    lin: &Linearised,
    x0: &SVector<f64, FULL>,
    lengths: &[f64; MAX_PATHS],
    used: &[bool; MAX_PATHS],
    inv_sigma: f64,
    prior: &prior::Prior<N>,
) -> Option<SVector<f64, N>> {
    // the held components' change since the linearisation
    let mut dh = x0 - lin.x;
    dh.rows_mut(0, N).fill(0.0);
    let mut ata = SMatrix::<f64, N, N>::zeros();
    let mut atb = SVector::<f64, N>::zeros();
    for j in 0..seg.n_sensors() {
        if !used[j] {
            continue;
        }
        let k = seg.sensor_path(j)?;
        let row = SVector::<f64, FULL>::from(lin.dl_dx[j]);
        let mut a = SVector::<f64, N>::zeros();
        a.copy_from(&row.rows(0, N));
        let a = a * inv_sigma;
        let r = (lin.ev.paths[k].component_length + row.dot(&dh) - lengths[j]) * inv_sigma;
        ata += a * a.transpose();
        atb += a * r;
    }
    let mut z = SVector::<f64, N>::zeros();
    z.copy_from(&(lin.z + lin.dz_dx * dh).rows(0, N));
    let jz = prior.jacobian(&lin.dz_dx.fixed_view::<N, N>(0, 0).into_owned());
    let rz = prior.residual(&z);
    ata += jz.transpose() * jz;
    atb += jz.transpose() * rz;
    // a component nothing sees (an actuator slot the segment lacks) stays
    for i in 0..N {
        if ata.column(i).iter().all(|v| *v == 0.0) {
            ata[(i, i)] = 1.0;
        }
    }
    let dx = ata.cholesky()?.solve(&atb);
    let mut x = SVector::<f64, N>::zeros();
    x.copy_from(&lin.x.rows(0, N));
    let x = x - dx;
    (x.iter().all(|v| v.is_finite()) && x[2] > 1e-3).then_some(x)
}

/// The standardised residuals `z_j` of the sensors read (`valid`;
/// [`faults`]).
fn standardised(
    seg: &Segment,
    s: &Solved,
    cov: &SMatrix<f64, FULL, FULL>,
    lengths: &[f64; MAX_PATHS],
    valid: &[bool; MAX_PATHS],
    used: &[bool; MAX_PATHS],
    sigma: f64,
) -> [f64; MAX_PATHS] {
    let mut z = [f64::NAN; MAX_PATHS];
    for j in 0..seg.n_sensors() {
        if !valid[j] {
            continue;
        }
        let k = seg.sensor_path(j).unwrap_or(0);
        let r = (lengths[j] - s.lin.ev.paths[k].component_length) / sigma;
        let a = SVector::<f64, FULL>::from(s.lin.dl_dx[j]) / sigma;
        let h = (a.transpose() * cov * a)[(0, 0)];
        let spread = if used[j] {
            // the robust weight scales the sensor's own information
            1.0 - h * s.weights[j]
        } else {
            1.0 + h
        };
        // A sensor the estimate follows all but wholly (leverage near 1:
        // with the pressures unknown there are more unknowns than sensors)
        // has a residual near 0 over a spread near 0: it cannot be tested
        // this tick (NaN, left out of the tests and the fit statistic).
        z[j] = if spread > MIN_SPREAD {
            r / libm::sqrt(spread)
        } else {
            f64::NAN
        };
    }
    z
}

//! The feedforward controller: a desired state -> the pressures in
//! `[0, P_max]` whose equilibrium comes closest to it (seed 000 section
//! 3.2.2; spec section 7).
//!
//! Each call solves, with the fixed-size Levenberg-Marquardt solver and its
//! box constraints ([`crate::solver`]),
//!
//! `min_u  sum_i (w_i (q_i(u P_max) - t_i))^2 + eps^2 |u - u_ref|^2`,  `0 <= u <= 1`,
//!
//! over the normalised pressures `u = P / P_max`, where `q(P)` is the
//! mechanics equilibrium ([`crate::mechanics::solve`], warm-started from the
//! previous evaluation's); the optional regularisation (off by default)
//! pulls toward the previous command. A cold start begins at half the
//! pressure limit, where every actuator pulls (below its threshold pressure
//! an actuator is slack and the error does not depend on its pressure); a
//! warm one at the previous command. Where that start does not reach the
//! target, the solve is started again from the equilibria of a table over
//! the pressure box nearest the target (built once per controller, issue
//! 16), then from the best result with its slack actuators raised to just
//! past their thresholds, and the best answer is kept. The sensitivity `dq/dP` is the
//! implicit function theorem's: with `r(q, P) = q - g(q, P) = 0`,
//! `dq/dP = (I - dg/dq)^-1 dg/dP`, no nested finite differences.
//!
//! A target out of reach gives the closest reachable state (in the weighted
//! norm), its pressures (typically on their bounds) and `reachable = false`.
//! Nothing is allocated after [`Controller::new`].

use crate::error::InvalidSetting;
use crate::mechanics::{self, MechanicsError};
use crate::segment::{Segment, MAX_PATHS};
use crate::sensor::SensorMemory;
use crate::solver::{Bounds, LeastSquaresProblem, LevenbergMarquardt, SolveReport, SolverSettings};
use crate::state::State;
use crate::statics_inverse::{self, Held};
use nalgebra::{SMatrix, SVector};

/// Residual rows: 4 state components, one regularisation row per actuator.
const ROWS: usize = 4 + MAX_PATHS;

/// Entries of the table of equilibria over the pressure box (issue 16).
pub const TABLE: usize = 256;

/// Table starts a cold call tries, nearest first (in the target's weighted
/// state error), before the heuristic ones.
const TABLE_STARTS: usize = 16;

/// The equilibria of a grid over the pressure box `[0, 1]^n` (normalised
/// pressures), built once per controller: `L = floor(TABLE^(1/n))` levels
/// per actuator (4 for four actuators, 2 for eight), `L^n` entries. A cold
/// call starts from the entries whose states come nearest the target, so
/// that a target in another basin of the pressure box (an actuator slack at
/// one start and taut at the answer) is reached.
#[derive(Clone, Debug)]
struct EquilibriumTable {
    pressures: [[f64; MAX_PATHS]; TABLE],
    states: [State; TABLE],
    len: usize,
    /// The equilibrium at half the pressure limit (every actuator taut),
    /// with its normalised pressures.
    middle: Option<(State, [f64; MAX_PATHS])>,
}

impl EquilibriumTable {
    fn build(
        seg: &Segment,
        memory: &SensorMemory,
        settings: &mechanics::EquilibriumSettings,
    ) -> Self {
        let n = seg.n_actuators().max(1);
        let pmax = seg.max_pressure();
        let mut levels = 1usize;
        while (levels + 1)
            .checked_pow(n as u32)
            .is_some_and(|c| c <= TABLE)
        {
            levels += 1;
        }
        let mut t = EquilibriumTable {
            pressures: [[0.0; MAX_PATHS]; TABLE],
            states: [State::STRAIGHT; TABLE],
            len: 0,
            middle: None,
        };
        let mut half = [0.0; MAX_PATHS];
        half[..n].fill(0.5);
        let mut p = [0.0; MAX_PATHS];
        p[..n].fill(0.5 * pmax);
        t.middle = mechanics::solve(seg, &p[..n], memory, mechanics::Start::STRAIGHT, settings)
            .ok()
            .map(|eq| (eq.state, half));
        let count = levels.pow(n as u32).min(TABLE);
        let mut warm: Option<State> = None;
        for idx in 0..count {
            let mut u = [0.0; MAX_PATHS];
            let mut rest = idx;
            for v in u.iter_mut().take(n) {
                let l = rest % levels;
                rest /= levels;
                *v = if levels > 1 {
                    l as f64 / (levels - 1) as f64
                } else {
                    0.5
                };
            }
            let mut p = [0.0; MAX_PATHS];
            for i in 0..n {
                p[i] = u[i] * pmax;
            }
            let eq = mechanics::solve(
                seg,
                &p[..n],
                memory,
                mechanics::Start::from(warm.as_ref()),
                settings,
            )
            .or_else(|_| {
                mechanics::solve(seg, &p[..n], memory, mechanics::Start::STRAIGHT, settings)
            });
            if let Ok(eq) = eq {
                warm = Some(eq.state);
                t.pressures[t.len] = u;
                t.states[t.len] = eq.state;
                t.len += 1;
            }
        }
        t
    }

    /// The indices of the `K` entries nearest `target` (weighted state
    /// error), nearest first; `usize::MAX` past the table's length.
    fn nearest<const K: usize>(&self, target: &Target) -> [usize; K] {
        let mut best = [(f64::INFINITY, usize::MAX); K];
        let t = target.state.to_vector();
        for (k, q) in self.states[..self.len].iter().enumerate() {
            let q = q.to_vector();
            let mut d = 0.0;
            for i in 0..4 {
                let e = target.weights[i] * (q[i] - t[i]);
                d += e * e;
            }
            if d < best[K - 1].0 {
                let mut j = K - 1;
                while j > 0 && best[j - 1].0 > d {
                    best[j] = best[j - 1];
                    j -= 1;
                }
                best[j] = (d, k);
            }
        }
        best.map(|(_, k)| k)
    }
}

/// A desired state and how much each component matters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Target {
    /// The desired state `(kx, ky, lambda, alpha_max)`.
    pub state: State,
    /// Weights in inverse state units (m, -, 1/rad): 0 = don't care.
    pub weights: [f64; 4],
}

impl Target {
    /// Every component, weighted 1 per state unit (1/m, -, rad).
    pub fn state(state: State) -> Self {
        Self {
            state,
            weights: [1.0; 4],
        }
    }
    /// The curvature vector only (the tip direction and amount of bending).
    pub fn curvature(kx: f64, ky: f64) -> Self {
        Self {
            state: State::new(kx, ky, 1.0, 0.0),
            weights: [1.0, 1.0, 0.0, 0.0],
        }
    }
}

/// Settings of the controller.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControlSettings {
    /// Regularisation `eps` on the normalised pressures (-), toward the
    /// previous command (zero when cold). Default 0: among commands that
    /// reach the same state, the damped steps from the previous command
    /// already pick a near one, and a non-zero `eps` biases reachable
    /// targets by about `eps^2` while LM crawls along the equivalent
    /// commands at a rate set by `eps^2`.
    pub regularization: f64,
    /// A target counts as reached when the weighted state error is at most
    /// this (state units).
    pub reach_tolerance: f64,
    /// Continuation through targets out of reach (calls): after a call
    /// whose target was out of reach, up to this many warm calls in a row
    /// keep the answer the previous command's basin gives when it does not
    /// reach the target either, instead of searching the table (a tracking
    /// loop's commands stay continuous and each such call costs one local
    /// solve); the next one searches globally again. 0 (the default):
    /// every call that misses its target searches globally.
    pub continuation: u32,
    /// The least-squares solver's settings.
    pub solver: SolverSettings,
    /// The inner mechanics solves.
    pub mechanics: mechanics::EquilibriumSettings,
}

impl Default for ControlSettings {
    fn default() -> Self {
        Self {
            regularization: 0.0,
            reach_tolerance: 1e-8,
            continuation: 0,
            solver: SolverSettings {
                max_iterations: 60,
                gradient_tolerance: 1e-16,
                step_tolerance: 1e-13,
                cost_change_tolerance: 1e-12,
                cost_threshold: 1e-26,
                // along pressure combinations that reach the same state only
                // the tiny regularisation acts, and LM's damping makes those
                // steps crawl: stop once no step can change the weighted state
                // error's square by 1e-22 (an error change of 1e-11)
                min_predicted_decrease: 1e-22,
                initial_mu: 1e-6,
                // (Undamped Gauss-Newton would leap into the actuators' dead
                // zone below their threshold pressure, where the gradient
                // vanishes: LM's damped steps do not.)
                eager_jacobian: true,
                ..SolverSettings::default()
            },
            mechanics: mechanics::EquilibriumSettings::default(),
        }
    }
}

/// The controller's answer.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Command {
    /// Pressures (Pa), one per actuator in path order; entries past
    /// `n_actuators` are 0.
    pub pressures: [f64; MAX_PATHS],
    /// Number of actuators.
    pub n_actuators: usize,
    /// The equilibrium state these pressures produce.
    pub state: State,
    /// Weighted state error `|w (q - t)|` (state units).
    pub error: f64,
    /// True when `error <= reach_tolerance`.
    pub reachable: bool,
    /// Bit `i`: actuator `i` sits on a bound (0 or `P_max`).
    pub at_bounds: u8,
    /// The solver's report.
    pub report: SolveReport,
}

impl Command {
    /// The pressures as a slice, one per actuator (Pa).
    pub fn pressures(&self) -> &[f64] {
        &self.pressures[..self.n_actuators]
    }
}

/// Why no command came back.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum ControlError {
    /// A target value or weight is not finite, or a weight is negative.
    #[error("target: {0}")]
    Target(&'static str),
    /// A field of the controller's or the feedback's settings is unusable.
    #[error("controller settings: {0}")]
    Settings(crate::error::InvalidSetting),
    /// A field of the solver's settings (`ControlSettings::solver`) is
    /// unusable.
    #[error("controller settings: solver.{0}")]
    Solver(crate::error::InvalidSetting),
    /// The segment has no actuator.
    #[error("the segment has no actuator")]
    NoActuator,
    /// No equilibrium at the starting pressures.
    #[error("mechanics did not converge at the starting pressures")]
    Mechanics,
    /// A feedback tick's input is unusable ([`crate::feedback`]).
    #[error("feedback tick: {0}")]
    Tick(&'static str),
    /// The solve did not converge; its last iterate is not a command.
    #[error("controller did not converge: {:?} after {} iterations", report.status, report.iterations)]
    NotConverged {
        /// The solver's report.
        report: SolveReport,
    },
}

/// The least-squares problem of one call.
struct Problem<'a> {
    seg: &'a Segment,
    memory: &'a SensorMemory,
    settings: &'a ControlSettings,
    n: usize,
    target: Target,
    reference: [f64; MAX_PATHS],
    /// Warm start of the next mechanics solve, and the last equilibrium.
    warm: Option<State>,
    /// The last equilibrium solved, whose sensitivity extrapolates the next
    /// solve's start while `warm` is its state.
    last: Option<mechanics::Equilibrium>,
}

impl Problem<'_> {
    fn pressures(&self, x: &SVector<f64, MAX_PATHS>) -> [f64; MAX_PATHS] {
        let pmax = self.seg.max_pressure();
        let mut p = [0.0; MAX_PATHS];
        for i in 0..self.n {
            p[i] = x[i] * pmax;
        }
        p
    }
}

impl LeastSquaresProblem<MAX_PATHS, ROWS> for Problem<'_> {
    fn evaluate(
        &mut self,
        x: &SVector<f64, MAX_PATHS>,
        r: &mut SVector<f64, ROWS>,
        j: Option<&mut SMatrix<f64, ROWS, MAX_PATHS>>,
    ) -> bool {
        let p = self.pressures(x);
        let p = &p[..self.n];
        // the start: the last equilibrium moved along its sensitivity (off
        // by the square of the pressure step), while it is the warm start
        let start = match (&self.last, &self.warm) {
            (Some(e), Some(w)) if e.state == *w => e.extrapolate(p).or(self.warm),
            _ => self.warm,
        };
        let eq = match mechanics::solve(
            self.seg,
            p,
            self.memory,
            mechanics::Start::from(start.as_ref()),
            &self.settings.mechanics,
        ) {
            Ok(eq) => eq,
            Err(_) => return false,
        };
        self.warm = Some(eq.state);
        let q = eq.state.to_vector();
        let t = self.target.state.to_vector();
        let w = self.target.weights;
        let eps = self.settings.regularization;
        r.fill(0.0);
        for i in 0..4 {
            r[i] = w[i] * (q[i] - t[i]);
        }
        for i in 0..self.n {
            r[4 + i] = eps * (x[i] - self.reference[i]);
        }
        let solved = eq.sensitivity;
        let state = eq.state;
        self.last = Some(eq);
        if let Some(jac) = j {
            // Implicit function theorem at the equilibrium: dq/dP = A^-1 B,
            // from the solve's last Jacobian (at the final state or one
            // converging Newton step before it), else afresh.
            let Some(dq_dp) =
                solved.or_else(|| mechanics::sensitivity(self.seg, &state, p, self.memory))
            else {
                return false;
            };
            jac.fill(0.0);
            let pmax = self.seg.max_pressure();
            for i in 0..self.n {
                for c in 0..4 {
                    jac[(c, i)] = w[c] * dq_dp[(c, i)] * pmax;
                }
                jac[(4 + i, i)] = eps;
            }
        }
        true
    }
}

/// Bit `i` set: actuator `i` is slack (pulls nothing) at pressures `p`;
/// and each actuator's threshold pressure there (normalised; 0 where none).
fn slack_actuators(
    seg: &Segment,
    memory: &SensorMemory,
    settings: &ControlSettings,
    p: &[f64; MAX_PATHS],
    n: usize,
    warm: State,
) -> (u8, [f64; MAX_PATHS]) {
    let mut thresholds = [0.0; MAX_PATHS];
    let Ok(eq) = mechanics::solve(
        seg,
        &p[..n],
        memory,
        mechanics::Start::at(&warm),
        &settings.mechanics,
    ) else {
        return (0, thresholds);
    };
    let mut mask = 0u8;
    for (i, th) in thresholds.iter_mut().enumerate().take(n) {
        if let Some(k) = seg.actuator_path(i) {
            if eq.paths[k].actuator_tension <= 0.0 {
                mask |= 1 << i;
            }
        }
        if let Some(t) = mechanics::threshold_pressure(seg, i, &eq.paths) {
            *th = t / seg.max_pressure();
        }
    }
    (mask, thresholds)
}

/// The inverse statics' answer ([`statics_inverse`]) where it reaches the
/// target, with its normalised pressures: searched from the equilibrium
/// at half the pressure limit (where a target with free components is
/// met, its answer keeps every actuator near mid-range, with room both
/// ways for what follows), then from the table's entry nearest the target.
/// With no regularisation a reached target is the problem's minimum, so
/// that is the answer.
fn held_command(
    seg: &Segment,
    table: &EquilibriumTable,
    memory: &SensorMemory,
    settings: &ControlSettings,
    target: &Target,
) -> Option<(Command, [f64; MAX_PATHS])> {
    let mut starts = [(State::STRAIGHT, [0.0; MAX_PATHS]); 2];
    let mut count = 0;
    if let Some(middle) = table.middle {
        starts[count] = middle;
        count += 1;
    }
    let e = table.nearest::<1>(target)[0];
    if e < table.len {
        starts[count] = (table.states[e], table.pressures[e]);
        count += 1;
    }
    for (state, u) in &starts[..count] {
        let Some(held) =
            statics_inverse::hold(seg, memory, target, (state, u), &settings.mechanics)
        else {
            continue;
        };
        let command = command_of(seg, target, &held, settings.reach_tolerance);
        if command.reachable {
            let u = held.pressures.map(|p| p / seg.max_pressure());
            return Some((command, u));
        }
    }
    None
}

/// The command of an inverse statics answer, scored against `target`.
fn command_of(seg: &Segment, target: &Target, held: &Held, reach_tolerance: f64) -> Command {
    let n = seg.n_actuators();
    let pmax = seg.max_pressure();
    let mut at_bounds = 0u8;
    for i in 0..n {
        let p = held.pressures[i];
        if p <= 0.0 || p >= pmax {
            at_bounds |= 1 << i;
        }
    }
    let error = weighted_error(target, &held.equilibrium.state);
    Command {
        pressures: held.pressures,
        n_actuators: n,
        state: held.equilibrium.state,
        error,
        reachable: error <= reach_tolerance,
        at_bounds,
        report: held.report,
    }
}

/// `|w (q - t)|`, the weighted state error (state units).
fn weighted_error(target: &Target, q: &State) -> f64 {
    let q = q.to_vector();
    let t = target.state.to_vector();
    let mut err2 = 0.0;
    for i in 0..4 {
        let d = target.weights[i] * (q[i] - t[i]);
        err2 += d * d;
    }
    libm::sqrt(err2)
}

/// The feedforward controller: the model, its settings, the solver's
/// workspace and the previous command.
#[derive(Clone, Debug)]
pub struct Controller {
    segment: Segment,
    settings: ControlSettings,
    solver: LevenbergMarquardt<MAX_PATHS, ROWS>,
    last: Option<([f64; MAX_PATHS], State)>,
    /// Whether the last call's target was out of reach, and how many calls
    /// in a row have continued locally since the last global search.
    unreached: Option<u32>,
    memory: SensorMemory,
    table: EquilibriumTable,
    /// The memory the table was built under; the table is rebuilt when a
    /// call needs it and the memory has changed since.
    table_memory: SensorMemory,
}

impl Controller {
    /// A controller for `segment` (sensor memory from the model's
    /// `max_length`s).
    pub fn new(segment: Segment, settings: ControlSettings) -> Result<Self, ControlError> {
        let n = segment.n_actuators();
        if n == 0 {
            return Err(ControlError::NoActuator);
        }
        if !(settings.regularization >= 0.0 && settings.regularization.is_finite()) {
            return Err(ControlError::Settings(InvalidSetting::new(
                "regularization",
                "finite and >= 0",
            )));
        }
        if settings.reach_tolerance.is_nan() || settings.reach_tolerance <= 0.0 {
            return Err(ControlError::Settings(InvalidSetting::new(
                "reach_tolerance",
                "> 0",
            )));
        }
        settings.solver.validate().map_err(ControlError::Solver)?;
        let mut lo = SVector::<f64, MAX_PATHS>::zeros();
        let mut hi = SVector::<f64, MAX_PATHS>::zeros();
        for i in 0..n {
            lo[i] = 0.0;
            hi[i] = 1.0;
        }
        let bounds = Bounds::new(lo, hi)
            .map_err(|_| ControlError::Settings(InvalidSetting::new("bounds", "a valid box")))?;
        let memory = segment.initial_memory();
        Ok(Self {
            table: EquilibriumTable::build(&segment, &memory, &settings.mechanics),
            table_memory: memory,
            memory,
            solver: LevenbergMarquardt::with_bounds(settings.solver, bounds),
            segment,
            settings,
            last: None,
            unreached: None,
        })
    }

    /// The segment.
    pub fn segment(&self) -> &Segment {
        &self.segment
    }
    /// Replaces the sensors' strain memory used by the inner mechanics
    /// (the table of equilibria is rebuilt under it when a call next needs
    /// the table: a warm call that reaches its target from the previous
    /// command does not).
    pub fn set_memory(&mut self, memory: SensorMemory) {
        self.memory = memory;
    }
    /// Forgets the previous command (the next call is a cold start).
    pub fn reset(&mut self) {
        self.last = None;
        self.unreached = None;
    }

    /// The pressures that bring the equilibrium closest to `target`; warm
    /// from the previous command when there is one.
    pub fn solve(&mut self, target: &Target) -> Result<Command, ControlError> {
        if !target.state.is_finite() {
            return Err(ControlError::Target("state must be finite"));
        }
        if !target.weights.iter().all(|w| w.is_finite() && *w >= 0.0) {
            return Err(ControlError::Target("weights must be finite and >= 0"));
        }
        let seg = &self.segment;
        let n = seg.n_actuators();
        let pmax = seg.max_pressure();
        // Cold: start mid-range (every actuator past its threshold, so that
        // each has a sensitivity) and regularise toward zero pressure;
        // warm: start at and regularise toward the previous command.
        let (start, reference, warm) = match self.last {
            Some((u, q)) => (u, u, Some(q)),
            None => {
                let mut u = [0.0; MAX_PATHS];
                u[..n].fill(0.5);
                (u, [0.0; MAX_PATHS], None)
            }
        };
        let memory = self.memory;
        let settings = self.settings;
        // A cold call first tries the inverse statics (`statics_inverse`):
        // the pressures that make a state with the target's components an
        // equilibrium. (A warm call keeps to its local solve from the
        // previous command, and its search below where that falls short:
        // the commands of a tracking loop stay on their branch. With a
        // regularisation the problem's minimum is another.)
        if settings.regularization == 0.0 && warm.is_none() {
            if self.table_memory != memory {
                self.table = EquilibriumTable::build(&self.segment, &memory, &settings.mechanics);
                self.table_memory = memory;
            }
            if let Some((command, u)) =
                held_command(&self.segment, &self.table, &memory, &settings, target)
            {
                self.last = Some((u, command.state));
                self.unreached = None;
                return Ok(command);
            }
        }
        let seg = &self.segment;
        let mut problem = Problem {
            seg,
            memory: &memory,
            settings: &settings,
            n,
            target: *target,
            reference,
            warm,
            last: None,
        };
        // Below its threshold pressure an actuator is slack and the error
        // does not depend on it, so a solve can stop short in that dead zone.
        // When the target is not reached, try again from other starts (the
        // result with every slack actuator raised to half the limit, then all
        // at the limit, at a quarter, at three quarters) and keep the best.
        let mut best: Option<(SVector<f64, MAX_PATHS>, SolveReport, State)> = None;
        // the start (the previous command, or mid-range), the table's
        // entries nearest the target, then the heuristics: the result with
        // its slack actuators raised, all at the limit, a quarter, three
        // quarters
        const STARTS: usize = 6 + TABLE_STARTS;
        let mut starts = [SVector::<f64, MAX_PATHS>::from(start); STARTS];
        let mut warms = [warm; STARTS];
        // the other starts are laid out only when the first does not reach
        // the target (a warm call near the last command needs none)
        let mut used = 1;
        let mut raised_slot = usize::MAX;
        let mut attempt = 0;
        while attempt < used {
            let this = attempt;
            attempt += 1;
            let mut x = starts[this];
            problem.warm = warms[this];
            let report = self.solver.solve(&mut problem, &mut x);
            let solved = match (report.converged(), problem.warm) {
                (true, Some(q)) => Some(q),
                _ => None,
            };
            if let Some(q) = solved {
                let cost = report.final_cost;
                if best.as_ref().is_none_or(|(_, r, _)| cost < r.final_cost) {
                    best = Some((x, report, q));
                }
                let reached = best.as_ref().is_some_and(|(_, r, _)| {
                    libm::sqrt(2.0 * r.final_cost) <= settings.reach_tolerance
                });
                if reached {
                    break;
                }
            }
            // continuation: the previous target was out of reach too, and
            // this warm call's local answer is kept (see `continuation`)
            let continued = self
                .unreached
                .filter(|&k| warm.is_some() && k < settings.continuation);
            if this == 0 && best.is_some() && continued.is_some() {
                break;
            }
            if this == 0 {
                if self.table_memory != memory {
                    self.table = EquilibriumTable::build(seg, &memory, &settings.mechanics);
                    self.table_memory = memory;
                }
                let near = self.table.nearest::<TABLE_STARTS>(target);
                let mut k = 1;
                for &e in &near {
                    if e < self.table.len {
                        starts[k] = SVector::from(self.table.pressures[e]);
                        warms[k] = Some(self.table.states[e]);
                        k += 1;
                    }
                }
                raised_slot = k;
                used = k + 2;
                for level in [1.0, 0.25, 0.75] {
                    starts[used] = SVector::zeros();
                    starts[used].rows_mut(0, n).fill(level);
                    warms[used] = None;
                    used += 1;
                }
            }
            match solved {
                None if best.is_none() && attempt == used => {
                    return Err(ControlError::NotConverged { report });
                }
                Some(q) if attempt == raised_slot => {
                    // from the best so far: its slack actuators raised to
                    // just past their thresholds (where their pressure
                    // starts to act), and to half the limit
                    let (bx, _, bq) = best.as_ref().map_or((x, report, q), |b| *b);
                    let (slack, thresholds) =
                        slack_actuators(seg, &memory, &settings, &problem.pressures(&bx), n, bq);
                    let (mut edge, mut half) = (bx, bx);
                    for i in 0..n {
                        if slack & (1 << i) != 0 {
                            edge[i] = (thresholds[i] * (1.0 + 1e-3) + 1e-6).min(1.0);
                            half[i] = half[i].max(0.5);
                        }
                    }
                    starts[raised_slot] = edge;
                    starts[raised_slot + 1] = half;
                    warms[raised_slot] = Some(bq);
                    warms[raised_slot + 1] = Some(bq);
                }
                _ => {}
            }
        }
        let Some((x, report, q_last)) = best else {
            return Err(ControlError::Mechanics);
        };
        problem.warm = Some(q_last);
        let mut pressures = [0.0; MAX_PATHS];
        let mut u = [0.0; MAX_PATHS];
        let mut at_bounds = 0u8;
        for i in 0..n {
            u[i] = x[i];
            pressures[i] = x[i] * pmax;
            if x[i] <= 0.0 || x[i] >= 1.0 {
                at_bounds |= 1 << i;
            }
        }
        // The state at the final pressures, solved afresh (not a by-product
        // of the last trial).
        let eq = mechanics::solve(
            seg,
            &pressures[..n],
            &memory,
            mechanics::Start::from(problem.warm.as_ref()),
            &settings.mechanics,
        )
        .map_err(|e| match e {
            MechanicsError::Input(_) | MechanicsError::NotConverged { .. } => {
                ControlError::NotConverged { report }
            }
        })?;
        let error = weighted_error(target, &eq.state);
        let reachable = error <= settings.reach_tolerance;
        self.last = Some((u, eq.state));
        self.unreached = match (reachable, self.unreached, attempt) {
            (true, _, _) => None,
            // kept locally: one more in the run
            (false, Some(k), 1) if warm.is_some() && k < settings.continuation => Some(k + 1),
            // searched globally
            (false, _, _) => Some(0),
        };
        Ok(Command {
            pressures,
            n_actuators: n,
            state: eq.state,
            error,
            reachable,
            at_bounds,
            report,
        })
    }
}

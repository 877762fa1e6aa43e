//! Feedforward control of a chain of segments (issue 21): the pressures of
//! every segment whose equilibrium ([`Chain::solve`]) puts the tip at a
//! target position, the tip at a position pointing along an axis, or one
//! segment's state at a target ([`Target`]), within `[0, P_max]` per
//! actuator.
//!
//! The unknowns are the normalised pressures `u = P / P_max` of all the
//! chain's actuators (up to [`MAX_CONTROLLED`]), bounded to `[0, 1]`; the
//! residual is
//!
//! - **tip**: `(tip(Q(P)) - x*) / reach` (3 rows; `reach` the chain's
//!   straight height, so that the error is a fraction of the arm's size),
//! - **tip pose**: the tip's rows and `axis(Q(P)) - a*` (3 more: the tip's
//!   axis, the last top plane's normal, against the unit target axis; their
//!   norm is about the angle between them, so that a radian weighs as much
//!   as an arm's height),
//! - **segment `i`**: `w ⊙ (q_i(P) - q*)` (4 rows, as the single segment's
//!   controller, [`crate::control`], weighs its target),
//!
//! minimised by the bounded Levenberg-Marquardt solver
//! ([`crate::solver::LevenbergMarquardt`]) with the exact Jacobian
//! `dr/dQ dQ/dP P_max`: the chain's sensitivity `dQ/dP` (the implicit
//! function theorem on the stacked equilibrium) and, for the tip, the
//! kinematics' `d tip / dQ` and `d axis / dQ` ([`Chain::tip_pose_jacobian`]). Each
//! evaluation solves the chain's equilibrium from the last one
//! extrapolated by its sensitivity. A call starts from the last command
//! (warm), then from the entries of a table of [`TABLE`] equilibria over
//! the pressure box nearest the goal (`1 + restarts` of them); it stops at
//! the first start that reaches the target. An actuator the solver leaves
//! slack (below its threshold pressure its tension is flat: no gradient)
//! is put just above its threshold once where a start misses, and the
//! solve goes on from there. A target no start reaches comes back as
//! the closest state found, `reachable = false` (the residual is
//! underdetermined with more actuators than rows, so a reachable target has
//! many commands: the one returned is the solver's, nearest its start).
//! Allocation-free and `no_std`.

use crate::chain::{Chain, ChainEquilibrium, CHAIN_DIM, MAX_SEGMENTS};
use crate::control::Target;
use crate::error::InvalidSetting;
use crate::mechanics::EquilibriumSettings;
use crate::random::SplitMix64;
use crate::segment::MAX_PATHS;
use crate::sensor::SensorMemory;
use crate::solver::{Bounds, LevenbergMarquardt, SolveReport, SolveStatus, SolverSettings};
use crate::state::State;
use nalgebra::{SMatrix, SVector};

/// Rows of the residual (the tip's 3, the tip pose's 6, a segment's 4).
const ROWS: usize = 6;

/// Most actuators a controlled chain has, over all its segments (the
/// solver's unknowns; four segments of four actuators).
pub const MAX_CONTROLLED: usize = 16;

type Params = SVector<f64, MAX_CONTROLLED>;

/// What a chain's command is for.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ChainGoal {
    /// The tip (the origin of the last top cap's top plane) at `position`
    /// (m, the chain's base frame).
    Tip {
        /// m
        position: [f64; 3],
    },
    /// The tip at `position` (m, base frame) with its axis (the last top
    /// plane's normal) along `axis` (base frame; any length > 0, taken as
    /// its direction). The twist about the axis is free.
    TipPose {
        /// m
        position: [f64; 3],
        /// The direction the tip points in (normalised by the controller).
        axis: [f64; 3],
    },
    /// Segment `segment`'s state at `target` (its weights as in
    /// [`crate::control`]).
    Segment {
        /// The segment (0-based).
        segment: usize,
        /// Its target state and weights.
        target: Target,
    },
}

/// Settings of the chain's controller.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ChainControlSettings {
    /// The bounded least-squares solver (default: 60 iterations, cost
    /// threshold `0.5 * 1e-22`, i.e. the weighted error `1e-11`).
    pub solver: SolverSettings,
    /// The chain's equilibrium solves.
    pub mechanics: EquilibriumSettings,
    /// Further starts (table entries) after the first when it does not
    /// reach the target (default 8; at most 64).
    pub restarts: usize,
    /// The weighted error (the residual's norm) under which a target is
    /// reached (default `1e-9`: a nanometre per metre of arm at the tip).
    pub reach_tolerance: f64,
}

impl Default for ChainControlSettings {
    fn default() -> Self {
        Self {
            solver: SolverSettings {
                max_iterations: 60,
                gradient_tolerance: 1e-16,
                step_tolerance: 1e-13,
                cost_threshold: 0.5e-22,
                // (as the segment's controller: with more actuators than
                // rows, stop once no step can change the error's square by
                // 1e-24; LM's damped steps stay out of the dead zone)
                min_predicted_decrease: 1e-24,
                initial_mu: 1e-6,
                eager_jacobian: true,
                ..SolverSettings::default()
            },
            mechanics: EquilibriumSettings::default(),
            restarts: 8,
            reach_tolerance: 1e-9,
        }
    }
}

impl ChainControlSettings {
    /// Checks every field; the error names the first bad one.
    pub fn validate(&self) -> Result<(), ChainControlError> {
        self.solver.validate().map_err(ChainControlError::Solver)?;
        if self.restarts > 64 {
            return Err(ChainControlError::Settings(InvalidSetting::new(
                "restarts",
                "at most 64",
            )));
        }
        if !(self.reach_tolerance.is_finite() && self.reach_tolerance > 0.0) {
            return Err(ChainControlError::Settings(InvalidSetting::new(
                "reach_tolerance",
                "finite and > 0",
            )));
        }
        Ok(())
    }
}

/// Why no command came back.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum ChainControlError {
    /// The goal is unusable (a value not finite, a weight negative, a
    /// segment past the chain's).
    #[error("goal: {0}")]
    Goal(&'static str),
    /// A settings field is unusable.
    #[error("chain controller settings: {0}")]
    Settings(InvalidSetting),
    /// A field of the solver's settings (`ChainControlSettings::solver`)
    /// is unusable.
    #[error("chain controller settings: solver.{0}")]
    Solver(InvalidSetting),
    /// The chain has no actuator.
    #[error("the chain has no actuator")]
    NoActuator,
    /// The chain has more actuators than the controller takes.
    #[error("the chain has {got} actuators; the controller takes at most {max}", max = MAX_CONTROLLED)]
    TooManyActuators {
        /// Actuators over all segments.
        got: usize,
    },
    /// No start gave a usable solve (the chain's equilibrium failed at
    /// every start, or the solver stopped on a failure).
    #[error("chain controller: no start converged ({:?} after {} iterations at the last)", report.status, report.iterations)]
    NotConverged {
        /// The last start's solver report.
        report: SolveReport,
    },
}

/// A command for the chain.
#[derive(Clone, Copy, Debug)]
pub struct ChainCommand {
    /// Per segment, its actuators' pressures (Pa; unused entries 0).
    pub pressures: [[f64; MAX_PATHS]; MAX_SEGMENTS],
    /// The chain's equilibrium under them.
    pub equilibrium: ChainEquilibrium,
    /// The weighted error at it (the residual's norm: a fraction of the
    /// reach for the tip; with the tip pose, that and the axis's error
    /// (about the angle, rad) in quadrature; weighted state units for a
    /// segment).
    pub error: f64,
    /// Whether `error <= reach_tolerance`.
    pub reachable: bool,
    /// The solver's report of the start that gave the command.
    pub report: SolveReport,
    /// Starts tried (1 when the first reached the target).
    pub starts: usize,
}

impl ChainCommand {
    /// Segment `i`'s pressures (Pa), one per actuator.
    pub fn pressures_of(&self, chain: &Chain, i: usize) -> &[f64] {
        let n = chain.links().get(i).map_or(0, |l| l.segment.n_actuators());
        &self.pressures[i.min(MAX_SEGMENTS - 1)][..n]
    }
}

/// Entries of the controller's table of equilibria over the pressure box
/// (the starts of a cold call).
pub const TABLE: usize = 64;

/// One equilibrium of the table: its normalised pressures, the states, the
/// tip (m) and its axis (unit).
#[derive(Clone, Copy, Debug)]
struct Entry {
    u: Params,
    states: [State; MAX_SEGMENTS],
    tip: [f64; 3],
    axis: [f64; 3],
}

/// The chain's controller; it keeps the last command as the next call's
/// start (warm), and a table of [`TABLE`] equilibria over the pressure box
/// (the middle, then a fixed pseudo-random sequence) built once, whose
/// entries nearest a cold call's goal are its starts.
#[derive(Clone, Debug)]
pub struct ChainController {
    chain: Chain,
    settings: ChainControlSettings,
    memory: [SensorMemory; MAX_SEGMENTS],
    /// Per segment, actuators and `P_max`.
    actuators: [usize; MAX_SEGMENTS],
    p_max: [f64; MAX_SEGMENTS],
    /// Per unknown, its segment and actuator; unknowns in use.
    slots: [(usize, usize); MAX_CONTROLLED],
    m: usize,
    /// The chain's straight height (m), the tip residual's scale.
    reach: f64,
    table: [Entry; TABLE],
    /// Entries of `table` whose equilibrium was found.
    entries: usize,
    last: Option<(Params, ChainEquilibrium)>,
}

impl ChainController {
    /// A controller for `chain` (its sensors' memories: each segment's
    /// initial one).
    pub fn new(chain: Chain, settings: ChainControlSettings) -> Result<Self, ChainControlError> {
        settings.validate()?;
        let mut actuators = [0; MAX_SEGMENTS];
        let mut p_max = [0.0; MAX_SEGMENTS];
        let mut reach = 0.0;
        for (i, link) in chain.links().iter().enumerate() {
            let seg = &link.segment;
            actuators[i] = seg.n_actuators();
            p_max[i] = seg.max_pressure();
            reach += seg.body().length + 2.0 * seg.body().cap_length;
        }
        let m: usize = actuators.iter().sum();
        if m == 0 {
            return Err(ChainControlError::NoActuator);
        }
        if m > MAX_CONTROLLED {
            return Err(ChainControlError::TooManyActuators { got: m });
        }
        let mut slots = [(0, 0); MAX_CONTROLLED];
        let mut k = 0;
        for (i, &n) in actuators.iter().enumerate() {
            for a in 0..n {
                slots[k] = (i, a);
                k += 1;
            }
        }
        let mut ctl = Self {
            chain,
            settings,
            memory: chain.initial_memory(),
            actuators,
            p_max,
            slots,
            m,
            reach,
            table: [Entry {
                u: Params::zeros(),
                states: [State::STRAIGHT; MAX_SEGMENTS],
                tip: [0.0; 3],
                axis: [0.0, 0.0, 1.0],
            }; TABLE],
            entries: 0,
            last: None,
        };
        ctl.build_table();
        Ok(ctl)
    }

    /// Fills the table: the middle of the box, then pseudo-random points of
    /// it, each equilibrium reached by ramping the pressures from zero in
    /// four steps (each from the last extrapolated: the stacked Newton from
    /// straight can stop on an actuator's slack kink); a point whose ramp
    /// fails is left out.
    fn build_table(&mut self) {
        let mut rng = SplitMix64::new(0x5eed_c4a1);
        self.entries = 0;
        for k in 0..TABLE {
            let mut u = Params::zeros();
            for j in 0..self.m {
                u[j] = if k == 0 { 0.5 } else { rng.uniform() };
            }
            let mut problem = Problem {
                ctl: self,
                goal: ChainGoal::Tip { position: [0.0; 3] },
                last: None,
                seed: None,
            };
            let mut reached = None;
            for step in 1..=4 {
                reached = problem.at(&(u * (step as f64 / 4.0))).copied();
                if reached.is_none() {
                    break;
                }
            }
            if let Some(eq) = reached {
                let pose = self.chain.tip_pose(eq.states());
                let t = pose.translation.vector;
                let a = pose.rotation * nalgebra::Vector3::z();
                self.table[self.entries] = Entry {
                    u,
                    states: eq.states,
                    tip: [t[0], t[1], t[2]],
                    axis: [a[0], a[1], a[2]],
                };
                self.entries += 1;
            }
        }
    }

    /// The goal's weighted error at a table entry.
    fn entry_error(&self, e: &Entry, goal: &ChainGoal) -> f64 {
        match goal {
            ChainGoal::Tip { position } => {
                let d: f64 = (0..3).map(|a| sq(e.tip[a] - position[a])).sum();
                libm::sqrt(d) / self.reach
            }
            ChainGoal::TipPose { position, axis } => {
                let d: f64 = (0..3).map(|a| sq(e.tip[a] - position[a])).sum();
                let w: f64 = (0..3).map(|a| sq(e.axis[a] - axis[a])).sum();
                libm::sqrt(d / (self.reach * self.reach) + w)
            }
            ChainGoal::Segment { segment, target } => {
                let (q, t) = (e.states[*segment].to_array(), target.state.to_array());
                let d: f64 = (0..4).map(|c| sq(target.weights[c] * (q[c] - t[c]))).sum();
                libm::sqrt(d)
            }
        }
    }

    /// The chain.
    pub fn chain(&self) -> &Chain {
        &self.chain
    }

    /// Forgets the last command (the next call is cold).
    pub fn reset(&mut self) {
        self.last = None;
    }

    /// The command for `goal` (module docs).
    pub fn solve(&mut self, goal: &ChainGoal) -> Result<ChainCommand, ChainControlError> {
        let goal = &self.check(goal)?;
        let mut bounds_upper = Params::zeros();
        for j in 0..self.m {
            bounds_upper[j] = 1.0;
        }
        let bounds = Bounds::new(Params::zeros(), bounds_upper)
            .map_err(|_| ChainControlError::Settings(InvalidSetting::new("bounds", "[0, 1]")))?;
        // the starts: the last command, then the table's entries nearest
        // the goal (picked in order, without sorting the table)
        let mut used = [false; TABLE];
        let mut best: Option<ChainCommand> = None;
        let mut last_report = None;
        let warm = self.last;
        let tries = (1 + self.settings.restarts).min(self.entries) + usize::from(warm.is_some());
        for k in 0..tries {
            let (mut u, eq, seed) = match (k, warm) {
                (0, Some((u, eq))) => (u, Some(eq), None),
                _ => {
                    let mut pick = None;
                    let mut nearest = f64::INFINITY;
                    for (e, entry) in self.table[..self.entries].iter().enumerate() {
                        let err = self.entry_error(entry, goal);
                        if !used[e] && (pick.is_none() || err < nearest) {
                            (pick, nearest) = (Some(e), err);
                        }
                    }
                    let Some(e) = pick else {
                        break;
                    };
                    used[e] = true;
                    (self.table[e].u, None, Some(self.table[e].states))
                }
            };
            let mut problem = Problem {
                ctl: self,
                goal: *goal,
                last: eq,
                seed,
            };
            let mut lm = LevenbergMarquardt::<MAX_CONTROLLED, ROWS>::with_bounds(
                self.settings.solver,
                bounds,
            );
            let mut report = lm.solve(&mut problem, &mut u);
            // an actuator left slack (below its threshold pressure) has no
            // gradient and never comes back by itself: where the target is
            // missed and some are, they are put just above their threshold
            // (2 % of P_max; the threshold of the path's length at the
            // solver's point, spec section 4) once and the solve goes on
            // from there
            let missed = report.final_cost > 0.5 * sq(self.settings.reach_tolerance);
            let mut revived = false;
            if let (true, Some(info)) = (missed, lm.information()) {
                if let Some(eq) = problem.at(&u) {
                    for j in 0..self.m {
                        if info[(j, j)] == 0.0 {
                            let (i, a) = self.slots[j];
                            let seg = &self.chain.links()[i].segment;
                            let th = crate::mechanics::threshold_pressure(seg, a, &eq.paths[i])
                                .unwrap_or(0.5 * self.p_max[i]);
                            u[j] = (th / self.p_max[i] + 0.02).min(1.0);
                            revived = true;
                        }
                    }
                }
            }
            if revived {
                let first = report;
                report = lm.solve(&mut problem, &mut u);
                report.iterations += first.iterations;
                report.evaluations += first.evaluations;
                report.jacobian_evaluations += first.jacobian_evaluations;
                report.accepted_steps += first.accepted_steps;
                report.initial_cost = first.initial_cost;
            }
            last_report = Some(report);
            // the command is the equilibrium at the solver's point (the last
            // evaluated where the solver stopped after an accepted step, else
            // solved again)
            let Some(eq) = problem.at(&u).copied() else {
                continue;
            };
            let error = problem.residual(&eq).norm();
            // (a start the solver left on a failure gives no command; one
            // that ran out of iterations or progress gives its point, the
            // report saying so)
            let failed = matches!(
                report.status,
                SolveStatus::EvaluationFailed
                    | SolveStatus::NonFinite
                    | SolveStatus::InvalidSettings
            );
            if !error.is_finite() || failed {
                continue;
            }
            let command = ChainCommand {
                pressures: self.pressures(&u),
                equilibrium: eq,
                error,
                reachable: error <= self.settings.reach_tolerance,
                report,
                starts: k + 1,
            };
            if best.as_ref().is_none_or(|b| command.error < b.error) {
                best = Some(command);
                self.last = Some((u, eq));
            }
            if command.reachable {
                break;
            }
        }
        match best {
            Some(b) => Ok(b),
            None => Err(ChainControlError::NotConverged {
                report: last_report.unwrap_or(SolveReport::new(SolveStatus::EvaluationFailed)),
            }),
        }
    }

    /// The goal checked, a tip pose's axis normalised.
    fn check(&self, goal: &ChainGoal) -> Result<ChainGoal, ChainControlError> {
        match goal {
            ChainGoal::Tip { position } => {
                if !position.iter().all(|x| x.is_finite()) {
                    return Err(ChainControlError::Goal("tip position not finite"));
                }
            }
            ChainGoal::TipPose { position, axis } => {
                if !position.iter().all(|x| x.is_finite()) {
                    return Err(ChainControlError::Goal("tip position not finite"));
                }
                let norm = libm::sqrt(axis.iter().map(|a| a * a).sum::<f64>());
                if !(norm.is_finite() && norm > 0.0) {
                    return Err(ChainControlError::Goal(
                        "tip axis must be finite and not zero",
                    ));
                }
                return Ok(ChainGoal::TipPose {
                    position: *position,
                    axis: axis.map(|a| a / norm),
                });
            }
            ChainGoal::Segment { segment, target } => {
                if *segment >= self.chain.len() {
                    return Err(ChainControlError::Goal("segment past the chain's"));
                }
                if !target.state.is_finite() {
                    return Err(ChainControlError::Goal("target state not finite"));
                }
                if !target.weights.iter().all(|w| w.is_finite() && *w >= 0.0) {
                    return Err(ChainControlError::Goal("weights must be finite and >= 0"));
                }
            }
        }
        Ok(*goal)
    }

    /// The normalised pressures of per-segment pressures (Pa).
    fn normalised(&self, p: &[[f64; MAX_PATHS]; MAX_SEGMENTS]) -> Params {
        let mut u = Params::zeros();
        for j in 0..self.m {
            let (i, a) = self.slots[j];
            u[j] = p[i][a] / self.p_max[i];
        }
        u
    }

    /// Per segment, the pressures (Pa) of the normalised `u`.
    fn pressures(&self, u: &Params) -> [[f64; MAX_PATHS]; MAX_SEGMENTS] {
        let mut p = [[0.0; MAX_PATHS]; MAX_SEGMENTS];
        for j in 0..self.m {
            let (i, a) = self.slots[j];
            p[i][a] = (u[j] * self.p_max[i]).clamp(0.0, self.p_max[i]);
        }
        p
    }
}

fn sq(x: f64) -> f64 {
    x * x
}

/// One call's least-squares problem.
struct Problem<'a> {
    ctl: &'a ChainController,
    goal: ChainGoal,
    /// The last equilibrium solved (the next solve's start, extrapolated).
    last: Option<ChainEquilibrium>,
    /// The first solve's start when there is no last equilibrium (a table
    /// entry's states, at its own pressures).
    seed: Option<[State; MAX_SEGMENTS]>,
}

impl Problem<'_> {
    /// The chain's equilibrium at `u`, from the last one extrapolated.
    fn at(&mut self, u: &Params) -> Option<&ChainEquilibrium> {
        if !self.solve_from_last(u) {
            // the stacked Newton can stop on an actuator's slack kink
            // ([`Chain::solve_stacked`]): walk there from the last
            // equilibrium's pressures in four steps, each from the one before
            // extrapolated
            let from = self
                .last
                .as_ref()
                .map(|e| self.ctl.normalised(&e.pressures))?;
            for step in 1..=4 {
                let v = from + (u - from) * (step as f64 / 4.0);
                if !self.solve_from_last(&v) {
                    return None;
                }
            }
        }
        self.last.as_ref()
    }

    /// The chain's equilibrium at `u` from the last one extrapolated (or the
    /// seed), kept as the last; false when the solve fails.
    fn solve_from_last(&mut self, u: &Params) -> bool {
        let ctl = self.ctl;
        let n = ctl.chain.len();
        let p = ctl.pressures(u);
        // (the last equilibrium is this one when the pressures are its: a
        // warm call's first point, the point a solve stopped at)
        if self.last.as_ref().is_some_and(|e| e.pressures == p) {
            return true;
        }
        let mut rows: [&[f64]; MAX_SEGMENTS] = [&[]; MAX_SEGMENTS];
        for i in 0..n {
            rows[i] = &p[i][..ctl.actuators[i]];
        }
        let start = match &self.last {
            Some(e) => e.extrapolate(&rows[..n]),
            None => self.seed,
        };
        match ctl.chain.solve(
            &rows[..n],
            &ctl.memory[..n],
            start.as_ref().map(|s| &s[..n]),
            &ctl.settings.mechanics,
        ) {
            Ok(eq) => {
                self.last = Some(eq);
                true
            }
            Err(_) => false,
        }
    }

    /// The residual at an equilibrium (module docs).
    fn residual(&self, eq: &ChainEquilibrium) -> SVector<f64, ROWS> {
        let mut r = SVector::<f64, ROWS>::zeros();
        match self.goal {
            ChainGoal::Tip { position } => {
                let tip = self.ctl.chain.tip_pose(eq.states()).translation.vector;
                for a in 0..3 {
                    r[a] = (tip[a] - position[a]) / self.ctl.reach;
                }
            }
            ChainGoal::TipPose { position, axis } => {
                let pose = self.ctl.chain.tip_pose(eq.states());
                let (tip, z) = (
                    pose.translation.vector,
                    pose.rotation * nalgebra::Vector3::z(),
                );
                for a in 0..3 {
                    r[a] = (tip[a] - position[a]) / self.ctl.reach;
                    r[3 + a] = z[a] - axis[a];
                }
            }
            ChainGoal::Segment { segment, target } => {
                let (q, t) = (eq.states[segment].to_array(), target.state.to_array());
                for c in 0..4 {
                    r[c] = target.weights[c] * (q[c] - t[c]);
                }
            }
        }
        r
    }

    /// `dr/dQ` (rows of the residual by the stacked state).
    fn residual_by_state(&self, eq: &ChainEquilibrium) -> SMatrix<f64, ROWS, CHAIN_DIM> {
        let mut d = SMatrix::<f64, ROWS, CHAIN_DIM>::zeros();
        match self.goal {
            ChainGoal::Tip { .. } => {
                let (_, j) = self.ctl.chain.tip_position_jacobian(eq.states());
                for a in 0..3 {
                    for c in 0..CHAIN_DIM {
                        d[(a, c)] = j[(a, c)] / self.ctl.reach;
                    }
                }
            }
            ChainGoal::TipPose { .. } => {
                let t = self.ctl.chain.tip_pose_jacobian(eq.states());
                for a in 0..3 {
                    for c in 0..CHAIN_DIM {
                        d[(a, c)] = t.d_position[(a, c)] / self.ctl.reach;
                        d[(3 + a, c)] = t.d_axis[(a, c)];
                    }
                }
            }
            ChainGoal::Segment { segment, target } => {
                for c in 0..4 {
                    d[(c, 4 * segment + c)] = target.weights[c];
                }
            }
        }
        d
    }
}

impl crate::solver::LeastSquaresProblem<MAX_CONTROLLED, ROWS> for Problem<'_> {
    fn evaluate(
        &mut self,
        u: &Params,
        residuals: &mut SVector<f64, ROWS>,
        jacobian: Option<&mut SMatrix<f64, ROWS, MAX_CONTROLLED>>,
    ) -> bool {
        if self.at(u).is_none() {
            return false;
        }
        let Some(eq) = self.last.as_ref() else {
            return false;
        };
        *residuals = self.residual(eq);
        if let Some(j) = jacobian {
            let Some(dq_dp) = eq.sensitivity.as_ref() else {
                return false;
            };
            // dr/du = dr/dQ dQ/dP P_max, column by unknown
            let d = self.residual_by_state(eq);
            j.fill(0.0);
            for k in 0..self.ctl.m {
                let (i, a) = self.ctl.slots[k];
                let col = d * dq_dp.column(MAX_PATHS * i + a) * self.ctl.p_max[i];
                j.set_column(k, &col);
            }
        }
        residuals.iter().all(|x| x.is_finite())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_bad_setting_is_named() {
        let s = ChainControlSettings {
            reach_tolerance: 0.0,
            ..ChainControlSettings::default()
        };
        assert_eq!(
            s.validate(),
            Err(ChainControlError::Settings(InvalidSetting::new(
                "reach_tolerance",
                "finite and > 0"
            )))
        );
    }
}

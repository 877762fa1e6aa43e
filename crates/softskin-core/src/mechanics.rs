//! The mechanics module: pressures -> equilibrium state (seed 000 section
//! 3.2.1; spec section 5).
//!
//! The equilibrium is the fixed point `q = g(q, P)` of the resultant map
//! ([`crate::resultant`]). It is found by Newton's method on
//! `r(q) = q - g(q, P) = 0` with the exact Jacobian, a bounded step (so that
//! an iterate cannot leap past the physical branch of the actuator law) and
//! a backtracking line search on `|r|^2 / 2`. The plain fixed-point iteration
//! of the authors' code diverges without heavy relaxation: the actuators'
//! force falls steeply as the segment bends toward them.

use crate::error::InputError;
use crate::resultant::{evaluate, Evaluation, PathState, StateJacobian};
use crate::segment::{Segment, MAX_PATHS};
use crate::sensor::SensorMemory;
use crate::state::State;
use nalgebra::{Matrix4, SMatrix, Vector4};

/// Settings of the equilibrium solve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EquilibriumSettings {
    /// Converged when `max_i |q_i - g_i(q)| <= tolerance` (state units:
    /// 1/m, -, rad), or, where rounding keeps the residual above it (a very
    /// soft host's large generalised forces), when a Newton step no longer
    /// halves a residual already within [`ROUNDING_FLOOR`] x `tolerance`.
    pub tolerance: f64,
    /// Newton iterations allowed.
    pub max_iterations: u32,
    /// Largest change of the bending angle at the top, `|dk| l_cyl`, per step (rad).
    pub max_bend_step: f64,
    /// Largest change of `lambda` per step (-).
    pub max_stretch_step: f64,
    /// Largest change of `alpha_max` per step (rad).
    pub max_twist_step: f64,
}

impl Default for EquilibriumSettings {
    fn default() -> Self {
        Self {
            tolerance: 1e-12,
            max_iterations: 60,
            max_bend_step: 0.6,
            max_stretch_step: 0.05,
            max_twist_step: 0.5,
        }
    }
}

/// Actuator `i`'s threshold pressure (Pa; eq. 10's force polynomial at
/// zero: below it the actuator is slack) at its path's component length in
/// `paths`.
pub(crate) fn threshold_pressure(
    seg: &Segment,
    i: usize,
    paths: &[PathState; MAX_PATHS],
) -> Option<f64> {
    let k = seg.actuator_path(i)?;
    let act = seg.path(k)?.actuator?;
    act.threshold_pressure(paths[k].component_length)
}

/// How far above `EquilibriumSettings::tolerance` a residual that Newton steps no
/// longer reduce still counts as converged (rounding: the generalised
/// forces of a soft host are sums of terms a thousand times the
/// tolerance's scale).
pub const ROUNDING_FLOOR: f64 = 1e3;

/// How a solve ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EquilibriumStatus {
    /// The residual fell below the tolerance.
    Converged,
    /// The iteration budget ran out first.
    MaxIterations,
    /// No step along the Newton direction reduced the residual.
    LineSearchFailed,
    /// The Jacobian `I - dg/dq` could not be factorised.
    SingularJacobian,
    /// A non-finite value appeared.
    NonFinite,
    /// A path's interface split (eq. 14) did not converge at the final state.
    InterfaceNotConverged,
}

/// The honest account of a solve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EquilibriumReport {
    /// How it ended.
    pub status: EquilibriumStatus,
    /// Newton iterations taken.
    pub iterations: u32,
    /// Evaluations of `g` (with or without Jacobian).
    pub evaluations: u32,
    /// Final residual `max_i |q_i - g_i(q)|` (state units).
    pub residual: f64,
}

impl EquilibriumReport {
    /// True when the solve converged.
    pub fn converged(&self) -> bool {
        self.status == EquilibriumStatus::Converged
    }
}

/// Validity flags of an equilibrium: where a component left the range in
/// which its law holds (bit `k` for path `k`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct Validity {
    /// Actuators whose length fell below the physical branch of eq. 10.
    pub actuator_off_branch: u8,
    /// Sensors stretched past the range eq. 12 was fitted on.
    pub sensor_over_range: u8,
    /// Actuators whose pressure lies outside `[0, P_max]`.
    pub pressure_out_of_range: u8,
}

impl Validity {
    /// True when no flag is set.
    pub fn is_clean(&self) -> bool {
        self.actuator_off_branch == 0
            && self.sensor_over_range == 0
            && self.pressure_out_of_range == 0
    }

    /// The flags set on path `k` (0-based), in a fixed order, each with its
    /// text ([`PathWarning`]'s `Display`): the one place a flag becomes
    /// words, for the CLI and Python.
    pub fn path_warnings(&self, k: usize, max_pressure: f64) -> impl Iterator<Item = PathWarning> {
        let on = |flags: u8| k < 8 && flags & (1u8 << k) != 0;
        [
            on(self.actuator_off_branch).then_some(PathWarning::ActuatorOffBranch),
            on(self.sensor_over_range).then_some(PathWarning::SensorOverRange),
            on(self.pressure_out_of_range)
                .then_some(PathWarning::PressureOutOfRange { max_pressure }),
        ]
        .into_iter()
        .flatten()
    }
}

/// One [`Validity`] flag of one path.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PathWarning {
    /// The actuator's length fell below the physical branch of eq. 10.
    ActuatorOffBranch,
    /// The sensor is stretched past the range eq. 12 was fitted on.
    SensorOverRange,
    /// The pressure lies outside `[0, max_pressure]` (Pa).
    PressureOutOfRange {
        /// `P_max` (Pa).
        max_pressure: f64,
    },
}

impl core::fmt::Display for PathWarning {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            PathWarning::ActuatorOffBranch => {
                f.write_str("actuator length below the fitted law's physical branch")
            }
            PathWarning::SensorOverRange => f.write_str("sensor stretched past its fitted range"),
            PathWarning::PressureOutOfRange { max_pressure } => {
                write!(f, "pressure outside [0, {max_pressure}] Pa")
            }
        }
    }
}

/// An equilibrium of the segment under given pressures.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Equilibrium {
    /// The equilibrium state.
    pub state: State,
    /// Per path: lengths (m) and tensions (N); entries past `n_paths` unused.
    pub paths: [PathState; MAX_PATHS],
    /// Number of paths in use.
    pub n_paths: usize,
    /// Where components left their valid range.
    pub validity: Validity,
    /// The solve's report.
    pub report: EquilibriumReport,
    /// The pressures (Pa) it holds under, actuators in path order; entries
    /// past `n_actuators` are 0.
    pub pressures: [f64; MAX_PATHS],
    /// Number of actuators (pressures) of the segment.
    pub n_actuators: usize,
    /// Its sensitivity `dq/dP` (state units per Pa, column `i` for actuator
    /// `i`; zero past `n_actuators`), by the implicit function theorem as in
    /// [`sensitivity`], from the solve's last Jacobian: the one at the final
    /// state, or at the iterate one (converging) Newton step before it,
    /// whose difference is of the order of that step. `None` when that
    /// Jacobian could not be factorised.
    pub sensitivity: Option<SMatrix<f64, 4, MAX_PATHS>>,
}

impl Equilibrium {
    /// A first-order prediction of the equilibrium under other pressures,
    /// `q + dq/dP (P' - P)` (spec section 5): a start for [`solve`] that
    /// is off by about the square of the pressure change, where the last
    /// equilibrium alone is off by the change itself (a control loop's or a
    /// replay's next tick). `None` without a sensitivity, when the pressure
    /// count is wrong, or when the prediction is not a usable state.
    pub fn extrapolate(&self, pressures: &[f64]) -> Option<State> {
        let d = self.sensitivity?;
        if pressures.len() != self.n_actuators {
            return None;
        }
        let mut q = self.state.to_vector();
        for (i, p) in pressures.iter().enumerate() {
            let dp = p - self.pressures.get(i)?;
            q += d.column(i) * dp;
        }
        let q = State::from_vector(&q);
        (q.is_finite() && q.lambda > 0.0).then_some(q)
    }

    /// Measured-equivalent sensor lengths (m), sensors in path order, into
    /// `out`; returns how many were written.
    pub fn sensor_lengths(&self, seg: &Segment, out: &mut [f64]) -> usize {
        sensor_lengths_of(seg, &self.paths[..self.n_paths.min(MAX_PATHS)], out)
    }

    /// The sensor memory after committing this equilibrium as a sample
    /// ([`SensorMemory::commit`]).
    pub fn commit(&self, seg: &Segment, memory: &SensorMemory) -> SensorMemory {
        let mut m = *memory;
        m.commit(seg, &self.paths);
        m
    }
}

/// Why a solve returned no equilibrium.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum MechanicsError {
    /// The inputs are unusable.
    #[error(transparent)]
    Input(#[from] InputError),
    /// The iteration did not converge; `last` is the final iterate, which is
    /// not an equilibrium.
    #[error("mechanics did not converge: {:?} after {} iterations, residual {:.3e}", report.status, report.iterations, report.residual)]
    NotConverged {
        /// The solve's report.
        report: EquilibriumReport,
        /// The final iterate (not an equilibrium).
        last: State,
    },
}

/// What `seg`'s sensors read at path states `paths` (m, its sensors in path
/// order: the component length of each path with a sensor) into `out`;
/// returns how many sensors there are. The one rule of
/// [`Equilibrium::sensor_lengths`] and
/// [`crate::chain::ChainEquilibrium::sensor_lengths`].
pub(crate) fn sensor_lengths_of(seg: &Segment, paths: &[PathState], out: &mut [f64]) -> usize {
    let mut j = 0;
    for (k, p) in paths.iter().enumerate().take(seg.n_paths()) {
        if seg.path(k).is_some_and(|p| p.sensor.is_some()) {
            if let Some(o) = out.get_mut(j) {
                *o = p.component_length;
            }
            j += 1;
        }
    }
    j
}

/// Checks a pressure vector against the segment: one finite value per actuator.
pub fn check_pressures(seg: &Segment, pressures: &[f64]) -> Result<(), InputError> {
    if pressures.len() != seg.n_actuators() {
        return Err(InputError::PressureCount {
            expected: seg.n_actuators(),
            got: pressures.len(),
        });
    }
    if let Some(i) = pressures.iter().position(|p| !p.is_finite()) {
        return Err(InputError::PressureNotFinite { index: i });
    }
    Ok(())
}

fn residual_norm(q: &Vector4<f64>, e: &Evaluation) -> f64 {
    (q - e.g).amax()
}

/// The step `dq` scaled into the trust region of `settings` (state units;
/// `l` the cylinder length), and the scale applied.
pub(crate) fn bounded(
    mut dq: Vector4<f64>,
    settings: &EquilibriumSettings,
    l: f64,
) -> (Vector4<f64>, f64) {
    let bend = crate::math::hypot(dq[0], dq[1]) * l;
    let mut scale: f64 = 1.0;
    if bend > settings.max_bend_step {
        scale = scale.min(settings.max_bend_step / bend);
    }
    if dq[2].abs() > settings.max_stretch_step {
        scale = scale.min(settings.max_stretch_step / dq[2].abs());
    }
    if dq[3].abs() > settings.max_twist_step {
        scale = scale.min(settings.max_twist_step / dq[3].abs());
    }
    dq *= scale;
    (dq, scale)
}

/// The semismooth fallback of a failed line search: the Newton step with
/// every pressurised actuator's stiffness taken from the other side of its
/// kink where the full Newton step changes its slack/taut state, then a
/// backtracking line search along it. `None` when that fails too.
#[allow(clippy::too_many_arguments)]
fn kink_step(
    seg: &Segment,
    qv: &Vector4<f64>,
    ev: &Evaluation,
    r: &Vector4<f64>,
    pressures: &[f64],
    memory: &SensorMemory,
    settings: &EquilibriumSettings,
    l: f64,
    evaluations: &mut u32,
) -> Option<(Vector4<f64>, Evaluation)> {
    let d: &StateJacobian = ev.jacobian.as_ref()?;
    let jac = nalgebra::Matrix4::identity() - d.dg_dq;
    let full = qv - jac.lu().solve(r)?;
    if full[2] <= 0.0 {
        return None;
    }
    let at_full = evaluate(
        seg,
        &State::from_vector(&full),
        pressures,
        memory,
        false,
        Some(&ev.paths),
    );
    *evaluations += 1;
    // Candidate paths: those whose slack/taut state the full step changes,
    // and those sitting at their kink (pressurised, pulling under 1 mN or
    // slack): a root on a kink can need any side's Jacobian.
    let mut candidates = [0usize; MAX_PATHS];
    let mut m = 0;
    for k in 0..seg.n_paths() {
        let (now, then) = (&ev.paths[k], &at_full.paths[k]);
        if now.dt_dlk_other == now.dt_dlk {
            continue;
        }
        let crossed = (now.actuator_tension > 0.0) != (then.actuator_tension > 0.0);
        let at_kink = now.actuator_tension < 1e-3;
        if (crossed || at_kink) && m < 4 {
            candidates[m] = k;
            m += 1;
        }
    }
    if m == 0 {
        return None;
    }
    let phi0 = 0.5 * r.norm_squared();
    // Every non-empty subset of the candidates flipped (at most 15).
    for subset in 1u32..(1 << m) {
        let mut alt = d.dg_dq;
        for (bit, &k) in candidates.iter().enumerate().take(m) {
            if subset & (1 << bit) == 0 {
                continue;
            }
            let now = &ev.paths[k];
            let s = seg.cache(k).per_tension;
            let flip = now.dt_dlk_other - now.dt_dlk;
            for i in 0..4 {
                for j in 0..4 {
                    alt[(i, j)] += s[i] * flip * d.dl_dq[k][j];
                }
            }
        }
        let jac = nalgebra::Matrix4::identity() - alt;
        let Some(step) = jac.lu().solve(r) else {
            continue;
        };
        let (dq, _) = bounded(-step, settings, l);
        let mut t = 1.0;
        for _ in 0..30 {
            let trial = qv + dq * t;
            if trial[2] > 0.0 {
                let e = evaluate(
                    seg,
                    &State::from_vector(&trial),
                    pressures,
                    memory,
                    true,
                    Some(&ev.paths),
                );
                *evaluations += 1;
                let phi = 0.5 * (trial - e.g).norm_squared();
                if phi.is_finite() && phi < phi0 * (1.0 - 1e-4 * t) {
                    return Some((trial, e));
                }
            }
            t *= 0.5;
        }
    }
    None
}

/// Where an equilibrium solve starts: a state (else the straight one,
/// [`State::STRAIGHT`]) and the path states of a nearby equilibrium to
/// start the interface splits from (e.g. the last tick's, whose
/// [`Equilibrium::extrapolate`] gives the state). The result does not
/// depend on the start beyond rounding, as long as it lies in the same
/// equilibrium's basin.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Start<'a> {
    /// The first iterate (state units); `None`: straight.
    pub state: Option<&'a State>,
    /// Path states of a nearby evaluation or equilibrium; `None`: the
    /// interface splits start from their brackets.
    pub paths: Option<&'a [PathState; MAX_PATHS]>,
}

impl<'a> Start<'a> {
    /// From the straight state, with no path-state guess.
    pub const STRAIGHT: Start<'static> = Start {
        state: None,
        paths: None,
    };

    /// From `state`, with no path-state guess.
    pub fn at(state: &'a State) -> Self {
        Start {
            state: Some(state),
            paths: None,
        }
    }

    /// From `state` (e.g. `near.extrapolate(P)`) with the interface splits
    /// started from `near`'s path states.
    pub fn near(state: &'a State, near: &'a Equilibrium) -> Self {
        Start {
            state: Some(state),
            paths: Some(&near.paths),
        }
    }
}

impl<'a> From<Option<&'a State>> for Start<'a> {
    fn from(state: Option<&'a State>) -> Self {
        Start { state, paths: None }
    }
}

/// Solves for the equilibrium under `pressures` (Pa, one per actuator in
/// path order) from `start`, with the sensors' strain `memory` (which this
/// does not move: see [`Equilibrium::commit`]).
///
/// Allocates nothing. Returns the equilibrium only when the residual is
/// below `settings.tolerance`; otherwise [`MechanicsError::NotConverged`].
pub fn solve(
    seg: &Segment,
    pressures: &[f64],
    memory: &SensorMemory,
    start: Start<'_>,
    settings: &EquilibriumSettings,
) -> Result<Equilibrium, MechanicsError> {
    check_pressures(seg, pressures)?;
    let f = seg.features();
    let mut q = start.state.copied().unwrap_or(State::STRAIGHT);
    if !q.is_finite() || q.lambda <= 0.0 {
        return Err(InputError::BadState.into());
    }
    // Components a feature switches off are pinned.
    q = f.pin(q);
    let l = seg.body().length;
    let mut qv = q.to_vector();
    let mut ev = evaluate(seg, &q, pressures, memory, true, start.paths);
    let mut evaluations = 1;
    let mut res = residual_norm(&qv, &ev);
    let mut iterations = 0;
    let mut status = EquilibriumStatus::MaxIterations;
    // When the observed quadratic rate `res_k ~ C res_{k-1}^2` predicts that
    // the next step lands within the tolerance, the trial is evaluated
    // without its Jacobian; should it miss, the Jacobian follows.
    let mut res_prev = f64::NAN;
    // `I - dg/dq` of the last evaluation that carried its Jacobian
    let mut jacobian = Matrix4::identity() - dg_dq(&ev);
    loop {
        if !res.is_finite() {
            status = EquilibriumStatus::NonFinite;
            break;
        }
        if res <= settings.tolerance {
            status = EquilibriumStatus::Converged;
            break;
        }
        // at the rounding floor: the last step did not halve the residual
        if res <= ROUNDING_FLOOR * settings.tolerance && res > 0.5 * res_prev {
            status = EquilibriumStatus::Converged;
            break;
        }
        if iterations >= settings.max_iterations {
            break;
        }
        iterations += 1;
        let r = qv - ev.g;
        let jac = jacobian;
        let Some(step) = jac.lu().solve(&r) else {
            status = EquilibriumStatus::SingularJacobian;
            break;
        };
        // Bound the step (a trust region in state units).
        let (dq, scale) = bounded(-step, settings, l);
        // Backtracking on phi = |r|^2/2 (Armijo; Newton's direction has slope -|r|^2).
        let phi0 = 0.5 * r.norm_squared();
        let rate = res / (res_prev * res_prev);
        // (NaN on the first iteration, where there is no rate yet: Jacobian)
        let predicted = rate * res * res;
        let with_jacobian = predicted.is_nan() || predicted >= 0.1 * settings.tolerance;
        res_prev = res;
        let mut t = 1.0;
        let mut accepted = None;
        for _ in 0..30 {
            let trial = qv + dq * t;
            if trial[2] > 0.0 {
                let ts = State::from_vector(&trial);
                let e = evaluate(seg, &ts, pressures, memory, with_jacobian, Some(&ev.paths));
                evaluations += 1;
                let rt = trial - e.g;
                if accepts(0.5 * rt.norm_squared(), phi0, t, scale, rt.amax(), settings) {
                    accepted = Some((trial, e));
                    break;
                }
            }
            t *= 0.5;
        }
        let accepted = match accepted {
            Some(a) => Some(a),
            // A step that crosses an actuator's slack/taut kink (eq. 10's
            // clamp at zero force) is mispredicted by the one-sided
            // Jacobian: take the Newton step of the other side's Jacobian
            // (a semismooth Newton step) for the paths that cross.
            None => kink_step(
                seg,
                &qv,
                &ev,
                &r,
                pressures,
                memory,
                settings,
                l,
                &mut evaluations,
            ),
        };
        let Some((trial, e)) = accepted else {
            // No step along Newton's direction reduces the residual: at the
            // rounding floor of `EquilibriumSettings::tolerance` when it is already
            // within ROUNDING_FLOOR x tolerance (a Newton step that no
            // longer halves it), a failure otherwise.
            status = if res <= ROUNDING_FLOOR * settings.tolerance {
                EquilibriumStatus::Converged
            } else {
                EquilibriumStatus::LineSearchFailed
            };
            break;
        };
        qv = trial;
        res = residual_norm(&qv, &e);
        ev = if with_jacobian || res <= settings.tolerance {
            e
        } else {
            evaluations += 1;
            evaluate(
                seg,
                &State::from_vector(&qv),
                pressures,
                memory,
                true,
                Some(&e.paths),
            )
        };
        if let Some(d) = &ev.jacobian {
            jacobian = Matrix4::identity() - d.dg_dq;
        }
    }
    let state = State::from_vector(&qv);
    let report = match ended(status, iterations, evaluations, res, ev.splits_converged) {
        Ok(r) => r,
        Err(report) => {
            return Err(MechanicsError::NotConverged {
                report,
                last: state,
            })
        }
    };
    let mut validity = Validity::default();
    for k in 0..seg.n_paths() {
        let p = &ev.paths[k];
        if !p.actuator_on_branch {
            validity.actuator_off_branch |= 1 << k;
        }
        if !p.sensor_in_range {
            validity.sensor_over_range |= 1 << k;
        }
        if let Some(i) = seg.cache(k).actuator_index {
            let pk = pressures.get(i).copied().unwrap_or(0.0);
            if !(0.0..=seg.max_pressure()).contains(&pk) {
                validity.pressure_out_of_range |= 1 << k;
            }
        }
    }
    let mut held = [0.0; MAX_PATHS];
    for (h, p) in held.iter_mut().zip(pressures.iter()) {
        *h = *p;
    }
    Ok(Equilibrium {
        state,
        paths: ev.paths,
        n_paths: seg.n_paths(),
        validity,
        report,
        pressures: held,
        n_actuators: seg.n_actuators(),
        sensitivity: pressure_sensitivity(seg, &jacobian, &ev),
    })
}

/// Whether the line search takes a step of length `t` (of the bounded
/// Newton step, `scale` its trust-region scale) whose residual has
/// `phi = |r|^2 / 2` and `max |r| = amax`, from `phi0`: Armijo's decrease
/// (Newton's direction has slope `-|r|^2`), or, near the solution where
/// rounding can stall Armijo, no increase once the residual is within
/// 1e3 x the tolerance. The segment's solve and a chain's.
pub(crate) fn accepts(
    phi: f64,
    phi0: f64,
    t: f64,
    scale: f64,
    amax: f64,
    settings: &EquilibriumSettings,
) -> bool {
    let armijo = phi <= phi0 * (1.0 - 1e-4 * t * scale.min(1.0));
    let tiny = phi <= phi0 && amax < 1e3 * settings.tolerance;
    phi.is_finite() && (armijo || tiny)
}

/// The report of a solve that ended with `status` after `iterations` and
/// `evaluations` at residual `residual`: `Ok` when it is an equilibrium
/// (converged, and every interface split converged at the final state),
/// else `Err` with the status that says why (a converged residual whose
/// splits did not converge is `InterfaceNotConverged`). The rule of the
/// segment's solve and of a chain's ([`crate::chain`]).
pub(crate) fn ended(
    status: EquilibriumStatus,
    iterations: u32,
    evaluations: u32,
    residual: f64,
    splits_converged: bool,
) -> Result<EquilibriumReport, EquilibriumReport> {
    let report = EquilibriumReport {
        status,
        iterations,
        evaluations,
        residual,
    };
    match (status, splits_converged) {
        (EquilibriumStatus::Converged, true) => Ok(report),
        (EquilibriumStatus::Converged, false) => Err(EquilibriumReport {
            status: EquilibriumStatus::InterfaceNotConverged,
            ..report
        }),
        _ => Err(report),
    }
}

/// `dg/dq` of an evaluation made with its Jacobian (zero, which no
/// caller meets, otherwise).
fn dg_dq(ev: &Evaluation) -> Matrix4<f64> {
    ev.jacobian.map_or_else(Matrix4::zeros, |d| d.dg_dq)
}

/// The sensitivity `dq/dP` (state units per Pa; column `i` for actuator
/// `i`, columns past `n_actuators` zero) of the equilibrium `state` under
/// `pressures`, by the implicit function theorem on `r(q, P) = q - g(q, P)`:
/// `dq/dP = (I - dg/dq)^-1 dg/dP`, with `dg/dP_i = s_k dT_k/dP_i` for the
/// path `k` of actuator `i` (spec section 5). A slack actuator has a zero
/// column. `None` when `I - dg/dq` is singular or the inputs are unusable.
pub fn sensitivity(
    seg: &Segment,
    state: &State,
    pressures: &[f64],
    memory: &SensorMemory,
) -> Option<nalgebra::SMatrix<f64, 4, MAX_PATHS>> {
    check_pressures(seg, pressures).ok()?;
    let ev = evaluate(seg, state, pressures, memory, true, None);
    pressure_sensitivity(seg, &(Matrix4::identity() - dg_dq(&ev)), &ev)
}

/// `dq/dP = (I - dg/dq)^-1 dg/dP` from a factorisable `I - dg/dq` and the
/// path states of `ev` (their `dT_k/dP_k`), spec section 5; `None` when
/// it is singular.
pub(crate) fn pressure_sensitivity(
    seg: &Segment,
    jacobian: &Matrix4<f64>,
    ev: &Evaluation,
) -> Option<SMatrix<f64, 4, MAX_PATHS>> {
    let lu = jacobian.lu();
    let mut out = SMatrix::<f64, 4, MAX_PATHS>::zeros();
    for i in 0..seg.n_actuators() {
        let k = seg.actuator_path(i)?;
        let b = Vector4::from(seg.cache(k).per_tension) * ev.paths[k].dt_dp;
        out.set_column(i, &lu.solve(&b)?);
    }
    crate::math::all_finite(&out).then_some(out)
}

/// One Newton step toward the equilibrium under `pressures` from a nearby
/// state `from` (e.g. the previous tick's equilibrium), bounded like the
/// solve's steps: a cheap prediction (one evaluation with its Jacobian)
/// whose error is about the square of `from`'s. Returns the predicted state
/// and the residual `max |q - g(q)|` at `from`; not an equilibrium: use
/// [`solve`] where one is needed.
pub fn newton_predict(
    seg: &Segment,
    pressures: &[f64],
    memory: &SensorMemory,
    from: &State,
    settings: &EquilibriumSettings,
) -> Result<(State, f64), MechanicsError> {
    check_pressures(seg, pressures)?;
    if !from.is_finite() || from.lambda <= 0.0 {
        return Err(InputError::BadState.into());
    }
    let qv = from.to_vector();
    let ev = evaluate(seg, from, pressures, memory, true, None);
    let r = qv - ev.g;
    let jac = nalgebra::Matrix4::identity() - dg_dq(&ev);
    let report = |status| EquilibriumReport {
        status,
        iterations: 1,
        evaluations: 1,
        residual: r.amax(),
    };
    let Some(step) = jac.lu().solve(&r) else {
        return Err(MechanicsError::NotConverged {
            report: report(EquilibriumStatus::SingularJacobian),
            last: *from,
        });
    };
    let (dq, _) = bounded(-step, settings, seg.body().length);
    let q = State::from_vector(&(qv + dq));
    if !q.is_finite() || q.lambda <= 0.0 {
        return Err(MechanicsError::NotConverged {
            report: report(EquilibriumStatus::NonFinite),
            last: *from,
        });
    }
    Ok((q, r.amax()))
}

//! Feedback through the estimator (issue 16): each tick takes the target
//! and the estimator's output and returns the pressures to apply,
//! correcting what the feedforward model gets wrong.
//!
//! The correction is a disturbance observer, the integral action of a
//! model-inverting loop. The plant's state under the pressures `P` is the
//! model's equilibrium plus an offset, `q(P) = q_model(P) + d`. The
//! estimator measures that offset each tick as `d_hat = q_est - q_model(P)`
//! (its estimate less the model's own equilibrium under the pressures
//! applied: the last command's state, or, where the rate limit cut the
//! command, the estimator's linearised [`Estimate::predicted`]), and the
//! offset is low-pass filtered over ticks,
//!
//! `d <- d + k (d_hat - d)`,  `k = 1 - exp(-dt / time_constant)`,
//!
//! then the feedforward controller ([`crate::control`], seed 000 section
//! 3.2.2) is asked for the shifted target `t - d`: the pressures whose
//! *model* equilibrium is `t - d` put the plant at `t`. With a constant
//! offset the loop settles with no error (type 1). Because `d` is measured
//! from the plant's response and not summed from the tracking error, a
//! command held at a pressure bound or by the rate limit does not wind it
//! up: when the target comes back within reach the command follows at
//! once. The offset is bounded per component (`max_correction`), and the
//! command moves at most `max_rate dt` per actuator per tick inside
//! `[0, P_max]`.
//!
//! Nothing is allocated after [`Feedback::new`].

use crate::control::{Command, ControlError, ControlSettings, Controller, Target};
use crate::error::InvalidSetting;
use crate::estimate::Estimate;
use crate::segment::{Segment, MAX_PATHS};
use crate::sensor::SensorMemory;
use crate::state::State;
use nalgebra::Vector4;

/// Settings of the feedback loop.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FeedbackSettings {
    /// Time constant of the disturbance filter (s); the default, 0.05 s,
    /// averages 50 ticks at 1 kHz. Shorter follows a model error that
    /// changes along the trajectory faster and passes more of the
    /// estimate's noise to the command.
    pub time_constant: f64,
    /// Largest pressure change per actuator (Pa/s); `f64::INFINITY` (the
    /// default) for none.
    pub max_rate: f64,
    /// Largest correction per state component `(kx, ky, lambda, alpha)`
    /// (1/m, 1/m, -, rad): the filtered offset is clamped to it.
    pub max_correction: [f64; 4],
    /// Where the correction acts, by how well the exact model predicts
    /// the sensors ([`Estimate::exact_model_misfit`], filtered over ticks
    /// with `time_constant`): `[a, b]`, the misfit per sensor row (about 1
    /// where the model is exact) below which the offset is taken as zero
    /// and above which it is taken in full, linearly between. The default
    /// `[1.5, 3.0]`: a model the sensors cannot fault is trusted as it is,
    /// so that the loop adds no sensor noise to an exact feedforward
    /// command, at the cost of leaving a model error under about the
    /// sensors' noise uncorrected. `[0, 0]` takes the offset in full
    /// always (as does an estimate without the test).
    pub misfit_gate: [f64; 2],
    /// The feedforward controller's settings; the default continues
    /// through targets out of reach for up to 100 ticks between global
    /// searches ([`ControlSettings::continuation`]), so that the command
    /// stays continuous where the shifted target leaves the reachable set.
    pub control: ControlSettings,
}

/// Ticks of continuation between global searches while the shifted target
/// is out of reach (the default [`FeedbackSettings::control`]'s).
pub const CONTINUATION: u32 = 100;

impl Default for FeedbackSettings {
    fn default() -> Self {
        Self {
            time_constant: 0.05,
            max_rate: f64::INFINITY,
            max_correction: [5.0, 5.0, 0.2, 1.0],
            misfit_gate: [1.5, 3.0],
            control: ControlSettings {
                continuation: CONTINUATION,
                ..ControlSettings::default()
            },
        }
    }
}

impl FeedbackSettings {
    /// Checks every field; the error names the one that is wrong.
    pub fn validate(&self) -> Result<(), ControlError> {
        if !(self.time_constant.is_finite() && self.time_constant > 0.0) {
            return Err(ControlError::Settings(InvalidSetting::new(
                "time_constant",
                "finite and > 0 s",
            )));
        }
        if self.max_rate.is_nan() || self.max_rate <= 0.0 {
            return Err(ControlError::Settings(InvalidSetting::new(
                "max_rate",
                "> 0 Pa/s (infinity for no limit)",
            )));
        }
        if !self
            .max_correction
            .iter()
            .all(|c| c.is_finite() && *c >= 0.0)
        {
            return Err(ControlError::Settings(InvalidSetting::new(
                "max_correction",
                "finite and >= 0 in every component",
            )));
        }
        let [a, b] = self.misfit_gate;
        if !(a.is_finite() && b.is_finite() && a >= 0.0 && b >= a) {
            return Err(ControlError::Settings(InvalidSetting::new(
                "misfit_gate",
                "finite, 0 <= a <= b",
            )));
        }
        Ok(())
    }
}

/// What one tick of the loop applies, and why.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Actuation {
    /// The pressures to apply (Pa), one per actuator in path order, within
    /// `[0, P_max]` and the rate limit; entries past `n_actuators` are 0.
    pub pressures: [f64; MAX_PATHS],
    /// Number of actuators.
    pub n_actuators: usize,
    /// The feedforward command for the shifted target (before the rate
    /// limit): its `state` is the model's equilibrium there, its
    /// `reachable` whether the model can reach the shifted target.
    pub command: Command,
    /// The shifted target the feedforward controller was asked for.
    pub shifted: Target,
    /// The filtered offset `d` (plant less model) after this tick's update,
    /// `(kx, ky, lambda, alpha)` in 1/m, 1/m, -, rad.
    pub disturbance: Vector4<f64>,
    /// Bit `i`: actuator `i`'s move was cut by the rate limit.
    pub rate_limited: u8,
    /// Bit `i`: a component of the correction sits on `max_correction`.
    pub correction_limited: u8,
}

impl Actuation {
    /// The pressures as a slice, one per actuator (Pa).
    pub fn pressures(&self) -> &[f64] {
        &self.pressures[..self.n_actuators]
    }
}

/// The closed-loop controller: the feedforward controller, the filtered
/// model offset and the last pressures applied.
#[derive(Clone, Debug)]
pub struct Feedback {
    controller: Controller,
    settings: FeedbackSettings,
    disturbance: Vector4<f64>,
    /// The exact model's misfit, filtered ([`FeedbackSettings::misfit_gate`]),
    /// and how long the estimator has not tested it (s).
    misfit: f64,
    untested: f64,
    applied: Option<[f64; MAX_PATHS]>,
    /// The model's equilibrium under the pressures applied last tick, when
    /// known exactly (the last command, not cut by the rate limit).
    model_state: Option<State>,
}

impl Feedback {
    /// A feedback loop for `segment` (the model the estimator uses).
    pub fn new(segment: Segment, settings: FeedbackSettings) -> Result<Self, ControlError> {
        settings.validate()?;
        Ok(Self {
            controller: Controller::new(segment, settings.control)?,
            settings,
            disturbance: Vector4::zeros(),
            misfit: 1.0,
            untested: 0.0,
            applied: None,
            model_state: None,
        })
    }

    /// The segment.
    pub fn segment(&self) -> &Segment {
        self.controller.segment()
    }

    /// The settings.
    pub fn settings(&self) -> &FeedbackSettings {
        &self.settings
    }

    /// The filtered offset (plant less model), `(kx, ky, lambda, alpha)`.
    pub fn disturbance(&self) -> Vector4<f64> {
        self.disturbance
    }

    /// The sensors' strain memory the inner mechanics use (the estimator's
    /// [`Estimate::memory`]).
    pub fn set_memory(&mut self, memory: SensorMemory) {
        self.controller.set_memory(memory);
    }

    /// Forgets the offset, the last command and the pressures applied.
    pub fn reset(&mut self) {
        self.controller.reset();
        self.disturbance = Vector4::zeros();
        self.misfit = 1.0;
        self.untested = 0.0;
        self.applied = None;
        self.model_state = None;
    }

    /// One tick, `dt` seconds after the last: the offset updated from
    /// `estimate` (none: a tick the estimator could not answer, the offset
    /// is held), the feedforward command for the shifted target, and the
    /// pressures after the rate limit. The first tick's rate limit starts
    /// from the pressures `from` when given, else it does not apply.
    pub fn tick(
        &mut self,
        target: &Target,
        estimate: Option<&Estimate>,
        dt: f64,
        from: Option<&[f64]>,
    ) -> Result<Actuation, ControlError> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(ControlError::Tick("dt must be finite and > 0 s"));
        }
        let seg = self.controller.segment();
        let n = seg.n_actuators();
        let pmax = seg.max_pressure();
        if let Some(f) = from {
            if f.len() != n || !f.iter().all(|p| p.is_finite() && *p >= 0.0 && *p <= pmax) {
                return Err(ControlError::Tick(
                    "from: one pressure per actuator, each in [0, P_max]",
                ));
            }
            if self.applied.is_none() {
                let mut a = [0.0; MAX_PATHS];
                a[..n].copy_from_slice(f);
                self.applied = Some(a);
            }
        }
        // The offset the estimator sees (seed 000 eq. 17 with the
        // estimator's model error, linearised: `(I - dg/dq)^-1 e`), filtered.
        // Taken in the measure that the exact model misfits the sensors
        // (`misfit_gate`; the filtered misfit starts at 1, a model that
        // fits). A tick the estimator did not test (a cold one) holds the
        // offset; untested for a whole time constant, the estimator does
        // not test, and the offset is taken in full.
        if let Some(e) = estimate {
            let k = 1.0 - libm::exp(-dt / self.settings.time_constant);
            let gate = if e.exact_model_misfit.is_finite() {
                self.untested = 0.0;
                self.misfit += k * (e.exact_model_misfit - self.misfit);
                Some(misfit_gate(self.misfit, self.settings.misfit_gate))
            } else {
                self.untested += dt;
                (self.untested >= self.settings.time_constant).then_some(1.0)
            };
            if let (Some(gate), Some(d_hat)) = (gate, offset(e, self.model_state.as_ref())) {
                self.disturbance += k * (d_hat * gate - self.disturbance);
            }
        }
        let mut correction_limited = 0u8;
        for c in 0..4 {
            let m = self.settings.max_correction[c];
            let d = self.disturbance[c];
            if d.abs() > m {
                self.disturbance[c] = d.signum() * m;
                correction_limited |= 1 << c;
            }
        }
        let shifted = Target {
            state: State::from_vector(&(target.state.to_vector() - self.disturbance)),
            weights: target.weights,
        };
        let command = self.controller.solve(&shifted)?;
        let mut pressures = command.pressures;
        let mut rate_limited = 0u8;
        if let Some(last) = &self.applied {
            let step = self.settings.max_rate * dt;
            for i in 0..n {
                let lo = (last[i] - step).max(0.0);
                let hi = (last[i] + step).min(pmax);
                let p = pressures[i].clamp(lo, hi);
                if p != pressures[i] {
                    rate_limited |= 1 << i;
                }
                pressures[i] = p;
            }
        }
        self.applied = Some(pressures);
        self.model_state = (rate_limited == 0).then_some(command.state);
        Ok(Actuation {
            pressures,
            n_actuators: n,
            command,
            shifted,
            disturbance: self.disturbance,
            rate_limited,
            correction_limited,
        })
    }
}

/// The share of the offset taken at the filtered misfit `m`: 0 up to `a`,
/// 1 from `b`, linear between ([`FeedbackSettings::misfit_gate`]).
fn misfit_gate(m: f64, [a, b]: [f64; 2]) -> f64 {
    if m >= b {
        1.0
    } else if m <= a {
        0.0
    } else {
        (m - a) / (b - a)
    }
}

/// The estimate's offset from the model's own equilibrium under the
/// pressures applied: `model`, the last command's state, when the
/// pressures applied were that command; else the estimator's linearised
/// [`Estimate::predicted`]. `None` when neither is there or it is not
/// finite.
fn offset(e: &Estimate, model: Option<&State>) -> Option<Vector4<f64>> {
    let q = model.copied().or(e.predicted)?;
    let d = e.state.to_vector() - q.to_vector();
    d.iter().all(|v| v.is_finite()).then_some(d)
}

//! The options of a replay, and the estimator settings they give with a model.

use crate::error::ReplayError;
use crate::summary::{ChainEstimatorSummary, EstimatorSummary, Setting, SettingSource};
use crate::writer::WriterSettings;
use softskin_core::chain_estimate::ChainEstimatorSettings;
use softskin_core::estimate::EstimatorSettings;
use softskin_files::Overwrite;
use softskin_model::{EstimatorFile, ModelFile};

/// Options of a replay.
#[derive(Clone, Debug)]
pub struct ReplaySettings {
    /// A model (preset name or file) that overrides the log's.
    pub model: Option<String>,
    /// Input topics to read (`None`: all); others are skipped, not copied.
    pub topics: Option<Vec<String>>,
    /// First log time to read (ns, inclusive).
    pub start: Option<u64>,
    /// Last log time to read (ns, inclusive).
    pub end: Option<u64>,
    /// The estimator's base settings (default: [`EstimatorSettings::default()`]).
    /// The model's `[estimator]` section, when it has one, replaces the
    /// keys it sets; what the section has no key for (`tracking`, `loss`,
    /// `rank_tolerance`, `solver`, `mechanics`) is used as it is here
    /// (`tracking = false` makes every sample stand alone, a cold start).
    /// To win over the model's section, give a value in
    /// [`ReplaySettings::estimator_overrides`] (or use
    /// [`ReplaySettings::with_exact_estimator`]).
    pub estimator: EstimatorSettings,
    /// Explicit estimator values that win over the model's `[estimator]`
    /// section (the CLI's `--sensor-noise`, `--model-error`, ...); `None`
    /// keys leave the model's value, else the base's ([`Self::estimator`]).
    ///
    /// The settings used are therefore, key by key: the override, else the
    /// model's `[estimator]` value, else `estimator`'s (the default unless
    /// the caller changed it); [`ReplaySettings::estimator_settings`]
    /// computes them, and the summary says which was taken
    /// ([`crate::summary::ReplaySummary::estimator`]). The model is the one replay uses:
    /// `model` when given, else the log's `model.toml` attachment.
    pub estimator_overrides: EstimatorFile,
    /// Rate (Hz of log time) of the 3-D view: `/softskin/body` scene
    /// updates and `/tf` transforms (the state, prediction and tip pose are
    /// written for every sample); 0: every sample.
    pub body_rate: f64,
    /// Output compression and chunk size.
    pub writer: WriterSettings,
    /// Whether an existing output is replaced (the CLI's `--force`); the
    /// input itself, a device or a folder is never replaced
    /// ([`softskin_files::check_output`]).
    pub overwrite: Overwrite,
    /// Threads of the replay's pipeline (reading, estimation, prediction,
    /// writing); 0: one per core. The output's bytes do not depend on it.
    pub threads: usize,
}

impl Default for ReplaySettings {
    fn default() -> Self {
        Self {
            model: None,
            topics: None,
            start: None,
            end: None,
            estimator: EstimatorSettings::default(),
            estimator_overrides: EstimatorFile::default(),
            body_rate: 30.0,
            writer: WriterSettings::default(),
            overwrite: Overwrite::Refuse,
            threads: 0,
        }
    }
}

impl ReplaySettings {
    /// These options with the estimator's settings exactly `s`, whatever
    /// the model's `[estimator]` section says (every key of the section
    /// given as an override; the rest of `s` as the base).
    pub fn with_exact_estimator(mut self, s: EstimatorSettings) -> Self {
        self.estimator = s;
        self.estimator_overrides = EstimatorFile::from_settings(&s);
        self
    }

    /// The estimator's settings for a replay with `model` (the model
    /// replay uses, `None` when there is none): key by key, the override
    /// ([`Self::estimator_overrides`]), else the model's `[estimator]`
    /// value, else the base's ([`Self::estimator`]); with where each came
    /// from. Not checked here ([`EstimatorSettings::validate`]).
    pub fn estimator_settings(
        &self,
        model: Option<&ModelFile>,
    ) -> (EstimatorSettings, EstimatorSummary) {
        let section = model.and_then(|m| m.estimator.as_ref());
        let over = &self.estimator_overrides;
        let base = &self.estimator;
        let mut s = *base;
        if let Some(e) = section {
            s = e.apply(s);
        }
        s = over.apply(s);
        let d = EstimatorSettings::default();
        let in_model = |has: fn(&EstimatorFile) -> bool| section.is_some_and(has);
        fn pick<T: PartialEq + Copy>(
            value: T,
            overridden: bool,
            in_model: bool,
            base: T,
            default: T,
        ) -> Setting<T> {
            let source = if overridden {
                SettingSource::Option
            } else if in_model {
                SettingSource::Model
            } else if base != default {
                SettingSource::Option
            } else {
                SettingSource::Default
            };
            Setting { value, source }
        }
        let four = |m: &Option<Vec<f64>>| m.as_ref().is_some_and(|m| m.len() == 4);
        // a key of the section: overridden, in the model, the base's
        macro_rules! key {
            ($f:ident) => {
                pick(
                    s.$f,
                    over.$f.is_some(),
                    in_model(|e| e.$f.is_some()),
                    base.$f,
                    d.$f,
                )
            };
        }
        let summary = EstimatorSummary {
            sensor_noise: key!(sensor_noise),
            pressure_noise: key!(pressure_noise),
            pressure_walk: key!(pressure_walk),
            model_error: pick(
                s.model_error,
                four(&over.model_error),
                section.is_some_and(|e| four(&e.model_error)),
                base.model_error,
                d.model_error,
            ),
            model_error_ticks: key!(model_error_ticks),
            model_error_pressure: key!(model_error_pressure),
            tracking: pick(s.tracking, false, false, base.tracking, d.tracking),
            fault_window: key!(fault_window),
            fault_chi2: key!(fault_chi2),
            drift_chi2: key!(drift_chi2),
            readmit_chi2: key!(readmit_chi2),
            consistency_limit: key!(consistency_limit),
            exact_model_switch: key!(exact_model_switch),
        };
        (s, summary)
    }

    /// The estimator's settings for `model`, checked: an error names the
    /// field (an override's `model_error` of other than 4 values too).
    pub(super) fn checked_estimator(
        &self,
        model: Option<&ModelFile>,
    ) -> Result<EstimatorSettings, ReplayError> {
        if let Some(m) = &self.estimator_overrides.model_error {
            model_error4(m)?;
        }
        let (s, _) = self.estimator_settings(model);
        s.validate()
            .map_err(|e| ReplayError::Options(e.to_string()))?;
        Ok(s)
    }
}

impl ReplaySettings {
    /// The chain estimator's settings of a chain's replay: its defaults
    /// ([`ChainEstimatorSettings::default`]) with the options that have a
    /// chain counterpart ([`ReplaySettings::estimator_overrides`]:
    /// `sensor_noise`, `pressure_noise`, `pressure_walk`,
    /// `exact_model_switch`, `fault_window`, `fault_chi2`, `readmit_chi2`,
    /// and `model_error` as the chain's `model_noise`), checked, each with
    /// its source. An option the chain
    /// estimator has no counterpart for is refused, named.
    pub fn chain_estimator_settings(
        &self,
    ) -> Result<(ChainEstimatorSettings, ChainEstimatorSummary), ReplayError> {
        let o = &self.estimator_overrides;
        let unused = [
            ("model_error_ticks", o.model_error_ticks.is_some()),
            ("model_error_pressure", o.model_error_pressure.is_some()),
            ("drift_chi2", o.drift_chi2.is_some()),
            ("consistency_limit", o.consistency_limit.is_some()),
        ];
        if let Some((name, _)) = unused.iter().find(|(_, given)| *given) {
            return Err(ReplayError::Options(format!(
                "estimator option {name}: a segment's estimator's; the chain estimator has no such setting \
                 (a chain's replay takes sensor_noise, pressure_noise, pressure_walk, exact_model_switch, fault_window, fault_chi2, readmit_chi2 and model_error)"
            )));
        }
        let mut s = ChainEstimatorSettings::default();
        s.sensor_noise = o.sensor_noise.unwrap_or(s.sensor_noise);
        s.pressure_walk = o.pressure_walk.unwrap_or(s.pressure_walk);
        s.pressure_noise = o.pressure_noise.unwrap_or(s.pressure_noise);
        s.exact_model_switch = o.exact_model_switch.unwrap_or(s.exact_model_switch);
        s.fault_window = o.fault_window.unwrap_or(s.fault_window);
        s.fault_chi2 = o.fault_chi2.unwrap_or(s.fault_chi2);
        s.readmit_chi2 = o.readmit_chi2.unwrap_or(s.readmit_chi2);
        if let Some(m) = &o.model_error {
            s.model_noise = model_error4(m)?;
        }
        s.validate()
            .map_err(|e| ReplayError::Options(e.to_string()))?;
        fn setting<T>(value: T, given: bool) -> Setting<T> {
            let source = if given {
                SettingSource::Option
            } else {
                SettingSource::Default
            };
            Setting { value, source }
        }
        let summary = ChainEstimatorSummary {
            sensor_noise: setting(s.sensor_noise, o.sensor_noise.is_some()),
            model_noise: setting(s.model_noise, o.model_error.is_some()),
            process_noise: setting(s.process_noise, false),
            pressure_walk: setting(s.pressure_walk, o.pressure_walk.is_some()),
            pressure_noise: setting(s.pressure_noise, o.pressure_noise.is_some()),
            exact_model_switch: setting(s.exact_model_switch, o.exact_model_switch.is_some()),
            fault_window: setting(s.fault_window, o.fault_window.is_some()),
            fault_chi2: setting(s.fault_chi2, o.fault_chi2.is_some()),
            readmit_chi2: setting(s.readmit_chi2, o.readmit_chi2.is_some()),
        };
        Ok((s, summary))
    }
}

/// The option `model_error`'s four values `(kx, ky, lambda, alpha_max)`,
/// or an error naming it.
fn model_error4(m: &[f64]) -> Result<[f64; 4], ReplayError> {
    <[f64; 4]>::try_from(m).map_err(|_| {
        ReplayError::Options(format!(
            "estimator override model_error: must have 4 values (kx, ky, lambda, alpha_max), got {}",
            m.len()
        ))
    })
}

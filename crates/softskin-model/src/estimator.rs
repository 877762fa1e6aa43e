//! `[estimator]`: the state estimator's settings for this robot (issue
//! 14), written by `softskin calibrate` and read by replay, Python and
//! anyone building an [`Estimator`](softskin_core::estimate::Estimator)
//! from the model file. Every key is optional; a missing one keeps the
//! default of [`EstimatorSettings`]. SI units (m, Pa), the state's units for the
//! model error.

use crate::error::ModelError;
use serde::{Deserialize, Serialize};
use softskin_core::estimate::{EstimateError, EstimatorSettings};

/// `[estimator]`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EstimatorFile {
    /// Standard deviation of a sensor length (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sensor_noise: Option<f64>,
    /// Standard deviation of a measured pressure (Pa).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pressure_noise: Option<f64>,
    /// Random walk of the unknown pressures (Pa per tick).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pressure_walk: Option<f64>,
    /// Stationary standard deviation of the model's error `(kx, ky,
    /// lambda, alpha_max)` (1/m, 1/m, -, rad); 4 values.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model_error: Option<Vec<f64>>,
    /// Correlation time of the model's error (ticks).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model_error_ticks: Option<f64>,
    /// Correlation length of the model's error in pressure (Pa).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model_error_pressure: Option<f64>,
    /// Window of the fault tests (ticks, 1 to 16).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fault_window: Option<usize>,
    /// Short-window chi-square above which a sensor is faulty.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fault_chi2: Option<f64>,
    /// 16-tick chi-square above which a sensor is faulty.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub drift_chi2: Option<f64>,
    /// Chi-square below which a faulty sensor is taken back.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub readmit_chi2: Option<f64>,
    /// Mean `z^2` per sensor row up to which the model fits.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub consistency_limit: Option<f64>,
    /// Probability per tick (in `[0, 0.5]`) that the model switches between
    /// exact and in error, in the estimator's test of whether the model is
    /// exact; 0 turns the test off.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub exact_model_switch: Option<f64>,
}

impl EstimatorFile {
    /// `base` with the section's values in place of its own. The model
    /// error's list must have 4 values ([`EstimatorFile::validate`]);
    /// another length leaves `base`'s.
    pub fn apply(&self, base: EstimatorSettings) -> EstimatorSettings {
        let mut s = base;
        let set = |v: Option<f64>, d: &mut f64| {
            if let Some(v) = v {
                *d = v;
            }
        };
        set(self.sensor_noise, &mut s.sensor_noise);
        set(self.pressure_noise, &mut s.pressure_noise);
        set(self.pressure_walk, &mut s.pressure_walk);
        if let Some(m) = self
            .model_error
            .as_deref()
            .and_then(|m| <[f64; 4]>::try_from(m).ok())
        {
            s.model_error = m;
        }
        set(self.model_error_ticks, &mut s.model_error_ticks);
        set(self.model_error_pressure, &mut s.model_error_pressure);
        if let Some(w) = self.fault_window {
            s.fault_window = w;
        }
        set(self.fault_chi2, &mut s.fault_chi2);
        set(self.drift_chi2, &mut s.drift_chi2);
        set(self.readmit_chi2, &mut s.readmit_chi2);
        set(self.consistency_limit, &mut s.consistency_limit);
        set(self.exact_model_switch, &mut s.exact_model_switch);
        s
    }

    /// The section from `s`: every key written.
    pub fn from_settings(s: &EstimatorSettings) -> Self {
        Self {
            sensor_noise: Some(s.sensor_noise),
            pressure_noise: Some(s.pressure_noise),
            pressure_walk: Some(s.pressure_walk),
            model_error: Some(s.model_error.to_vec()),
            model_error_ticks: Some(s.model_error_ticks),
            model_error_pressure: Some(s.model_error_pressure),
            fault_window: Some(s.fault_window),
            fault_chi2: Some(s.fault_chi2),
            drift_chi2: Some(s.drift_chi2),
            readmit_chi2: Some(s.readmit_chi2),
            consistency_limit: Some(s.consistency_limit),
            exact_model_switch: Some(s.exact_model_switch),
        }
    }

    /// Checks the section as the estimator will: the error names the
    /// field, e.g. `estimator.model_error: must be finite and > 0`.
    pub fn validate(&self) -> Result<(), ModelError> {
        if let Some(m) = &self.model_error {
            if m.len() != 4 {
                return Err(ModelError::invalid(
                    "estimator.model_error",
                    format!(
                        "must have 4 values (kx, ky, lambda, alpha_max), got {}",
                        m.len()
                    ),
                ));
            }
        }
        match self.apply(EstimatorSettings::default()).validate() {
            Ok(()) => Ok(()),
            Err(EstimateError::Settings(bad)) => Err(ModelError::invalid(
                format!("estimator.{}", bad.field),
                format!("must be {}", bad.requirement),
            )),
            Err(e) => Err(ModelError::invalid("estimator", e.to_string())),
        }
    }
}

impl crate::file::ModelFile {
    /// The estimator's settings for this model: the defaults with the
    /// `[estimator]` section, if any, applied.
    pub fn estimator_settings(&self) -> EstimatorSettings {
        let d = EstimatorSettings::default();
        self.estimator.as_ref().map_or(d, |e| e.apply(d))
    }
}

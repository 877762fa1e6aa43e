//! Tuning the estimator from data (issue 14): which model-error statistics
//! fit a robot, chosen on one part of a log and checked on the rest.
//!
//! The log must carry tracked markers (`/mocap/markers`), as the diagnose
//! workflow's logs do: the score of a candidate is the eq. 20 error of the
//! estimate against them (seed 000 eq. 20), the same figure replay
//! reports. The log's first `fit_fraction` of log time chooses among the
//! candidates (a grid over the model error's spread, correlation time and
//! correlation length in pressure); the rest is held out and reports the
//! chosen settings beside the defaults and the open-loop prediction. The
//! chosen settings replace the base ones only where they beat them on the
//! held-out part by [`MIN_HELD_OUT_GAIN`]: a choice the held-out part
//! cannot tell from the base is the fitting part's noise, and on another
//! log of the same robot it can lose badly (issue 14's matrix, sensors
//! only at 0.03 mm: 1.04 against 1.05 % held out, 13.4 against 1.1 % on the
//! next log). The
//! sensor noise is the log's recorded one (a simulated log's
//! `softskin.truth` metadata), else the base settings'.

use crate::error::ReplayError;
use crate::log::read_log;
use crate::replay::{replay, ReplaySettings};
use crate::summary::input_summary;
use softskin_core::estimate::EstimatorSettings;
use softskin_files::Overwrite;
use std::path::{Path, PathBuf};

/// The grid of candidates.
#[derive(Clone, Debug, PartialEq)]
pub struct CalibrationGrid {
    /// Multiples of the base settings' `model_error` tried.
    pub model_error_scales: Vec<f64>,
    /// `model_error_ticks` tried (ticks).
    pub model_error_ticks: Vec<f64>,
    /// `model_error_pressure` tried (Pa).
    pub model_error_pressure: Vec<f64>,
}

impl Default for CalibrationGrid {
    fn default() -> Self {
        Self {
            model_error_scales: vec![0.1, 0.3, 1.0, 3.0, 10.0],
            model_error_ticks: vec![30.0, 300.0],
            model_error_pressure: vec![20e3, 80e3, 320e3],
        }
    }
}

/// Options of a calibration.
#[derive(Clone, Debug)]
pub struct EstimatorCalibrationSettings {
    /// The model (preset or file) the estimator carries; `None`: the log's.
    pub model: Option<String>,
    /// The settings the grid varies (sensor and pressure noise, fault
    /// tests are kept as they are, the sensor noise replaced by the log's
    /// recorded one when it has one).
    pub base: EstimatorSettings,
    /// The candidates.
    pub grid: CalibrationGrid,
    /// Fraction of the log's time span that chooses (the rest is held out),
    /// in (0, 1).
    pub fit_fraction: f64,
    /// Input topics the replays read (`None`: all; without
    /// `/skin/pressures` the estimator is tuned for unknown pressures).
    pub topics: Option<Vec<String>>,
}

impl Default for EstimatorCalibrationSettings {
    fn default() -> Self {
        Self {
            model: None,
            base: EstimatorSettings::default(),
            grid: CalibrationGrid::default(),
            fit_fraction: 0.5,
            topics: None,
        }
    }
}

/// One candidate's score.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct EstimatorCandidate {
    /// Its model error spread (state units).
    pub model_error: [f64; 4],
    /// Its correlation time (ticks).
    pub model_error_ticks: f64,
    /// Its correlation length in pressure (Pa).
    pub model_error_pressure: f64,
    /// Eq. 20 of the estimate on the fitting part (-); `None` when it
    /// could not be scored.
    pub fit_error: Option<f64>,
    /// Samples the estimator could not answer on the fitting part.
    pub failed_ticks: u64,
}

/// Eq. 20 on the held-out part.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct HeldOut {
    /// The chosen settings' estimate.
    pub chosen: Option<f64>,
    /// The base settings' estimate.
    pub base: Option<f64>,
    /// The open-loop mechanics prediction (pressures known).
    pub prediction: Option<f64>,
    /// Samples of the held-out part.
    pub samples: u64,
}

/// With the pressures unknown, the smallest multiple of the base's
/// `model_error` the grid tries (0.3). Tighter, the estimate cannot follow
/// a pressure jump the walk cannot (a sweep's release from `P_max`): it
/// locks on the old pressures (issue 14's matrix: the parallel sweep at
/// 0.1 mm, sensors only, 1.7 % with the defaults, 11.7 % with 0.1 x, and
/// the calibrations that chose 0.1 x lost 13.4 and 25.2 % on another log).
pub const MIN_SCALE_UNKNOWN_PRESSURES: f64 = 0.3;

/// The least relative gain in held-out eq. 20 for the best candidate to
/// replace the base settings (0.05: 5 % lower error).
pub const MIN_HELD_OUT_GAIN: f64 = 0.05;

/// What a calibration found.
#[derive(Clone, Debug)]
pub struct EstimatorCalibration {
    /// The settings to use: the base with the best candidate's model error
    /// statistics and the sensor noise used, or, where that did not beat
    /// the base by [`MIN_HELD_OUT_GAIN`] on the held-out part
    /// (`kept_base`), the base with the sensor noise used.
    pub settings: EstimatorSettings,
    /// True when the best candidate did not beat the base settings on the
    /// held-out part by [`MIN_HELD_OUT_GAIN`] (or could not be scored
    /// there), so `settings` are the base's.
    pub kept_base: bool,
    /// Where the sensor noise came from: `"log"` or `"base"`.
    pub sensor_noise_source: &'static str,
    /// Every candidate, in grid order.
    pub candidates: Vec<EstimatorCandidate>,
    /// Index of the chosen one in `candidates`.
    pub best: usize,
    /// The held-out check.
    pub held_out: HeldOut,
}

/// Calibrates the estimator on `log` (see the module's docs); `work` is a
/// folder for the replays' outputs (removed as they are read).
pub fn calibrate_estimator(
    log: &Path,
    opts: &EstimatorCalibrationSettings,
    work: &Path,
    on_candidate: &mut dyn FnMut(usize, usize),
) -> Result<EstimatorCalibration, ReplayError> {
    if !(opts.fit_fraction > 0.0 && opts.fit_fraction < 1.0) {
        return Err(ReplayError::Options(format!(
            "fit fraction must be in (0, 1), got {}",
            opts.fit_fraction
        )));
    }
    let g = &opts.grid;
    if g.model_error_scales.is_empty()
        || g.model_error_ticks.is_empty()
        || g.model_error_pressure.is_empty()
    {
        return Err(ReplayError::Options("the calibration grid is empty".into()));
    }
    let info = input_summary(log)?;
    let (Some(t0), Some(t1)) = (info.start_time, info.end_time) else {
        return Err(ReplayError::Options(format!(
            "{}: the log holds no messages",
            log.display()
        )));
    };
    let split = t0 + ((t1 - t0) as f64 * opts.fit_fraction) as u64;
    let mut base = opts.base;
    let mut sensor_noise_source = "base";
    let data = read_log(log)?;
    // (a noise-free simulation records 0: the base's noise stands)
    if let Some(n) = data.recorded_noise().filter(|n| n.sensor > 0.0) {
        base.sensor_noise = n.sensor;
        sensor_noise_source = "log";
    }
    let pressures_known = !data.pressures.is_empty()
        && opts
            .topics
            .as_ref()
            .is_none_or(|t| t.iter().any(|x| x == crate::schema::TOPIC_PRESSURES));
    let mut index = 0usize;
    let score = |settings: EstimatorSettings, start: u64, end: u64, index: &mut usize| {
        *index += 1;
        let out: PathBuf = work.join(format!("calibration-{index}.mcap"));
        // exactly these settings, whatever section the model carries
        let ro = ReplaySettings {
            model: opts.model.clone(),
            topics: opts.topics.clone(),
            start: Some(start),
            end: Some(end),
            body_rate: 1.0,
            overwrite: Overwrite::Replace,
            ..ReplaySettings::default()
        }
        .with_exact_estimator(settings);
        let s = replay(log, &out, &ro, &mut |_| {}, &mut |_| {});
        let _ = std::fs::remove_file(&out);
        s
    };
    let total =
        g.model_error_scales.len() * g.model_error_ticks.len() * g.model_error_pressure.len();
    let mut candidates = Vec::with_capacity(total);
    for &k in &g.model_error_scales {
        for &ticks in &g.model_error_ticks {
            for &lp in &g.model_error_pressure {
                let mut s = base;
                s.model_error = base.model_error.map(|v| v * k);
                s.model_error_ticks = ticks;
                s.model_error_pressure = lp;
                // with the pressures unknown a spread under MIN_SCALE_UNKNOWN
                // of the base's cannot follow a pressure jump: not tried
                let too_tight = !pressures_known && k < MIN_SCALE_UNKNOWN_PRESSURES;
                let (fit_error, failed_ticks) = match s.validate() {
                    _ if too_tight => (None, 0),
                    Err(_) => (None, 0),
                    Ok(()) => {
                        let r = score(s, t0, split, &mut index)?;
                        (
                            r.markers.as_ref().and_then(|m| m.estimate.overall),
                            r.samples.rejected,
                        )
                    }
                };
                candidates.push(EstimatorCandidate {
                    model_error: s.model_error,
                    model_error_ticks: ticks,
                    model_error_pressure: lp,
                    fit_error,
                    failed_ticks,
                });
                on_candidate(candidates.len(), total);
            }
        }
    }
    // the lowest fitting error; a failed tick counts against a candidate
    // as the worst error seen
    let worst = candidates
        .iter()
        .filter_map(|c| c.fit_error)
        .fold(0.0f64, f64::max);
    let key = |c: &EstimatorCandidate| {
        c.fit_error
            .map(|e| if c.failed_ticks > 0 { e.max(worst) } else { e })
    };
    let best = candidates
        .iter()
        .enumerate()
        .filter_map(|(i, c)| key(c).map(|e| (i, e)))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(i, _)| i)
        .ok_or_else(|| {
            ReplayError::Options(format!(
                "{}: no candidate could be scored (the log needs /mocap/markers over its first part)",
                log.display()
            ))
        })?;
    let c = &candidates[best];
    let mut settings = base;
    settings.model_error = c.model_error;
    settings.model_error_ticks = c.model_error_ticks;
    settings.model_error_pressure = c.model_error_pressure;
    let chosen = score(settings, split + 1, t1, &mut index)?;
    let reference = score(base, split + 1, t1, &mut index)?;
    let held_out = HeldOut {
        chosen: chosen.markers.as_ref().and_then(|m| m.estimate.overall),
        base: reference.markers.as_ref().and_then(|m| m.estimate.overall),
        prediction: reference.markers.as_ref().and_then(|m| m.predicted.overall),
        samples: chosen.samples.input,
    };
    let kept_base = !beats(held_out.chosen, held_out.base);
    let settings = if kept_base { base } else { settings };
    Ok(EstimatorCalibration {
        settings,
        kept_base,
        sensor_noise_source,
        candidates,
        best,
        held_out,
    })
}

/// Whether the chosen settings' held-out error beats the base's by
/// [`MIN_HELD_OUT_GAIN`]: not where the chosen could not be scored; yes
/// where only the base could not.
fn beats(chosen: Option<f64>, base: Option<f64>) -> bool {
    match (chosen, base) {
        (Some(c), Some(b)) => c < (1.0 - MIN_HELD_OUT_GAIN) * b,
        (Some(_), None) => true,
        (None, _) => false,
    }
}

#[cfg(test)]
mod tests {
    use super::beats;

    #[test]
    fn the_chosen_settings_must_beat_the_base_by_the_margin() {
        assert!(beats(Some(0.9), Some(1.0)));
        assert!(!beats(Some(0.96), Some(1.0)), "within 5 %: the base stays");
        assert!(!beats(Some(1.1), Some(1.0)));
        assert!(!beats(None, Some(1.0)));
        assert!(beats(Some(1.0), None));
        assert!(!beats(None, None));
    }
}

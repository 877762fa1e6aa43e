//! Measured data of one segment: pressures, sensor lengths and tracked
//! points, sample by sample in time order (a log or arrays).

use crate::error::FitError;
use crate::tracking::visible;

/// The measurement noise, one standard deviation per coordinate (m).
///
/// It whitens the residuals of every fit (a marker coordinate's residual
/// is divided by `marker`, a sensor length's by `sensor`) and sets the
/// significance threshold of [`diagnose`](fn@crate::diagnose).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Noise {
    /// Tracked-point noise per coordinate (m), `> 0`.
    pub marker: f64,
    /// Sensor-length noise (m), `> 0`.
    pub sensor: f64,
}

impl Default for Noise {
    /// The test levels: 0.2 mm on the markers, 0.1 mm on the sensors.
    fn default() -> Self {
        Noise {
            marker: 0.2e-3,
            sensor: 0.1e-3,
        }
    }
}

/// One sample: what was commanded and measured at one time.
#[derive(Clone, Debug, PartialEq)]
pub struct Sample {
    /// Log time (ns).
    pub time_ns: u64,
    /// Actuator pressures (Pa), one per actuator.
    pub pressures: Vec<f64>,
    /// Measured sensor lengths (m), one per sensor; NaN where missing.
    pub sensors: Vec<f64>,
    /// Tracked points (m, frame 0), one per marker; NaN where not seen.
    pub markers: Vec<[f64; 3]>,
}

/// A dataset: samples in time order, the markers' places on the top cap,
/// and the noise.
#[derive(Clone, Debug, PartialEq)]
pub struct Dataset {
    /// Each marker's place `(x, y)` (m) on the top plane of the top cap.
    pub marker_refs: Vec<[f64; 2]>,
    /// The samples, in time order (the sensors' plastic memory makes the
    /// order matter).
    pub samples: Vec<Sample>,
    /// The measurement noise.
    pub noise: Noise,
}

impl Dataset {
    /// A dataset, checked: at least one sample; every sample with the same
    /// numbers of pressures, sensors and markers (`marker_refs.len()`);
    /// pressures finite; times non-decreasing; noise positive and finite.
    pub fn new(
        marker_refs: Vec<[f64; 2]>,
        samples: Vec<Sample>,
        noise: Noise,
    ) -> Result<Self, FitError> {
        if samples.is_empty() {
            return Err(FitError::data("samples", "no samples"));
        }
        for (name, v) in [
            ("noise.marker", noise.marker),
            ("noise.sensor", noise.sensor),
        ] {
            if !(v > 0.0 && v.is_finite()) {
                return Err(FitError::data(
                    name,
                    format!("must be finite and > 0, got {v}"),
                ));
            }
        }
        for (i, r) in marker_refs.iter().enumerate() {
            if !(r[0].is_finite() && r[1].is_finite()) {
                return Err(FitError::data(format!("marker_refs[{i}]"), "not finite"));
            }
        }
        let (na, ns) = (samples[0].pressures.len(), samples[0].sensors.len());
        let mut last = 0;
        for (i, s) in samples.iter().enumerate() {
            if s.pressures.len() != na {
                return Err(FitError::data(
                    format!("samples[{i}].pressures"),
                    format!("{} values, sample 0 has {na}", s.pressures.len()),
                ));
            }
            if s.sensors.len() != ns {
                return Err(FitError::data(
                    format!("samples[{i}].sensors"),
                    format!("{} values, sample 0 has {ns}", s.sensors.len()),
                ));
            }
            if s.markers.len() != marker_refs.len() {
                return Err(FitError::data(
                    format!("samples[{i}].markers"),
                    format!(
                        "{} points for {} markers",
                        s.markers.len(),
                        marker_refs.len()
                    ),
                ));
            }
            if let Some(p) = s.pressures.iter().find(|p| !p.is_finite()) {
                return Err(FitError::data(
                    format!("samples[{i}].pressures"),
                    format!("not finite: {p}"),
                ));
            }
            if s.time_ns < last {
                return Err(FitError::data(
                    format!("samples[{i}].time_ns"),
                    "earlier than the sample before (samples must be in time order)",
                ));
            }
            last = s.time_ns;
        }
        Ok(Dataset {
            marker_refs,
            samples,
            noise,
        })
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.samples.len()
    }

    /// No samples (never true for a checked dataset).
    pub fn is_empty(&self) -> bool {
        self.samples.is_empty()
    }

    /// Number of actuators (pressures per sample).
    pub fn n_actuators(&self) -> usize {
        self.samples.first().map_or(0, |s| s.pressures.len())
    }

    /// Number of sensors (lengths per sample).
    pub fn n_sensors(&self) -> usize {
        self.samples.first().map_or(0, |s| s.sensors.len())
    }

    /// The actuator with the largest pressure in sample `i`, or `None` at
    /// rest (no pressure above 0): the paper's sweep runs one at a time.
    pub fn active_actuator(&self, i: usize) -> Option<usize> {
        let s = self.samples.get(i)?;
        let (k, p) =
            s.pressures
                .iter()
                .enumerate()
                .fold((0, 0.0), |a, (k, &p)| if p > a.1 { (k, p) } else { a });
        (p > 0.0).then_some(k)
    }

    /// The largest travel of a tracked point from where it was first seen
    /// (m): the `l_max` of eq. 20, as the replay computes it.
    pub fn l_max(&self) -> f64 {
        let mut rest: Vec<Option<[f64; 3]>> = vec![None; self.marker_refs.len()];
        let mut l = 0.0f64;
        for s in &self.samples {
            for (m, p) in s.markers.iter().enumerate() {
                if !visible(p) {
                    continue;
                }
                let r = *rest[m].get_or_insert(*p);
                let d =
                    ((p[0] - r[0]).powi(2) + (p[1] - r[1]).powi(2) + (p[2] - r[2]).powi(2)).sqrt();
                l = l.max(d);
            }
        }
        l
    }

    /// Fold of each sample for `k`-fold cross-validation over interleaved
    /// pressure steps: sample `i` is in fold `i mod k`, so that every fold
    /// spans every actuator and the whole pressure range.
    pub fn folds(&self, k: usize) -> Vec<usize> {
        let k = k.max(1);
        (0..self.len()).map(|i| i % k).collect()
    }
}

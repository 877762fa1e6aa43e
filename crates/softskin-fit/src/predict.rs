//! What a model predicts for a dataset, sample by sample, and the whitened
//! residuals of the prediction against the measurements.

use crate::dataset::Dataset;
use crate::error::FitError;
use nalgebra::Point3;
use softskin_core::kinematics::top_points;
use softskin_core::mechanics::{solve, EquilibriumSettings, Start};
use softskin_core::{Segment, State, MAX_PATHS};

/// The model's prediction of every sample of a dataset.
#[derive(Clone, Debug, PartialEq)]
pub struct Prediction {
    /// The equilibrium state per sample.
    pub states: Vec<State>,
    /// The tracked points per sample and marker (m, frame 0), eq. 18.
    pub markers: Vec<Vec<[f64; 3]>>,
    /// The sensor lengths per sample (m), eq. 14.
    pub sensors: Vec<Vec<f64>>,
}

/// Checks that `seg` can predict `data`: as many actuators and sensors.
pub fn check_compatible(seg: &Segment, data: &Dataset) -> Result<(), FitError> {
    if seg.n_actuators() != data.n_actuators() {
        return Err(FitError::Mismatch(format!(
            "the model has {} actuators, the dataset {} pressures per sample",
            seg.n_actuators(),
            data.n_actuators()
        )));
    }
    if seg.n_sensors() != data.n_sensors() {
        return Err(FitError::Mismatch(format!(
            "the model has {} sensors, the dataset {} lengths per sample",
            seg.n_sensors(),
            data.n_sensors()
        )));
    }
    Ok(())
}

/// The mechanics equilibrium (spec section 5) of every sample under its
/// pressures, in time order, each warm-started from the one before and
/// the sensors' plastic memory committed sample by sample (as the skin
/// remembers, and as `softskin simulate` makes its logs). A sample whose
/// warm solve fails is solved again cold; if that fails too the
/// prediction fails, naming the sample.
pub fn predict(seg: &Segment, data: &Dataset) -> Result<Prediction, FitError> {
    check_compatible(seg, data)?;
    let settings = EquilibriumSettings::default();
    let mut memory = seg.initial_memory();
    let mut warm: Option<State> = None;
    let n = data.len();
    let mut out = Prediction {
        states: Vec::with_capacity(n),
        markers: Vec::with_capacity(n),
        sensors: Vec::with_capacity(n),
    };
    let mut pts = vec![Point3::origin(); data.marker_refs.len()];
    let mut lengths = [0.0; MAX_PATHS];
    for (i, s) in data.samples.iter().enumerate() {
        let eq = match solve(
            seg,
            &s.pressures,
            &memory,
            Start::from(warm.as_ref()),
            &settings,
        ) {
            Ok(eq) => eq,
            Err(_) => {
                solve(seg, &s.pressures, &memory, Start::STRAIGHT, &settings).map_err(|e| {
                    FitError::Mechanics {
                        sample: i,
                        message: e.to_string(),
                    }
                })?
            }
        };
        warm = Some(eq.state);
        memory = eq.commit(seg, &memory);
        let ns = eq.sensor_lengths(seg, &mut lengths);
        top_points(seg, &eq.state, &data.marker_refs, &mut pts);
        out.states.push(eq.state);
        out.markers
            .push(pts.iter().map(|p| [p.x, p.y, p.z]).collect());
        out.sensors.push(lengths[..ns].to_vec());
    }
    Ok(out)
}

/// Whether sample `i` is selected by `mask` (every sample when `None`;
/// a sample past the mask's end is not).
pub(crate) fn selected(mask: Option<&[bool]>, i: usize) -> bool {
    mask.is_none_or(|m| m.get(i).copied().unwrap_or(false))
}

/// Rows per sample of [`residuals`]: three per marker, one per sensor.
pub fn rows_per_sample(data: &Dataset) -> usize {
    3 * data.marker_refs.len() + data.n_sensors()
}

/// The whitened residuals `(model - measured) / noise` of the samples
/// where `mask` is true (all when `None`), sample by sample: each marker's
/// three coordinates over `noise.marker`, then each sensor over
/// `noise.sensor`. A missing measurement gives a zero row, so the layout is
/// fixed.
pub fn residuals(pred: &Prediction, data: &Dataset, mask: Option<&[bool]>) -> Vec<f64> {
    let mut r = Vec::with_capacity(data.len() * rows_per_sample(data));
    let (wm, ws) = (1.0 / data.noise.marker, 1.0 / data.noise.sensor);
    for (i, s) in data.samples.iter().enumerate() {
        if !selected(mask, i) {
            continue;
        }
        for (m, p) in s.markers.iter().enumerate() {
            let q = pred.markers[i][m];
            for c in 0..3 {
                r.push(if p[c].is_finite() {
                    (q[c] - p[c]) * wm
                } else {
                    0.0
                });
            }
        }
        for (k, &l) in s.sensors.iter().enumerate() {
            let q = pred.sensors[i].get(k).copied().unwrap_or(f64::NAN);
            r.push(if l.is_finite() { (q - l) * ws } else { 0.0 });
        }
    }
    r
}

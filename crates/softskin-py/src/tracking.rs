//! `softskin.tracking_error`: seed 000 eq. 20 over a run of samples from
//! numpy arrays, through the workspace's one rule (`softskin_fit::tracking`
//! per sample, `softskin_core::kinematics::TrackingError` over samples), so
//! that Python computes the metric nowhere itself.

use crate::arrays::{self, reals};
use crate::sizes;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use softskin_core::kinematics::TrackingError;
use softskin_fit::tracking::visible_mean_distance;

/// Sample `i`'s `k` points of C-ordered `(N, k, 3)` values into `out`.
fn sample_points(data: &[f64], i: usize, k: usize, out: &mut Vec<[f64; 3]>) {
    out.clear();
    let at = 3 * k * i;
    if let Some(values) = data.get(at..at + 3 * k) {
        out.extend(values.chunks_exact(3).map(|c| [c[0], c[1], c[2]]));
    }
}

/// Seed 000 eq. 20 over a run: `model_points` and `tracked_points`
/// `(N, k, 3)` (m; N samples of k markers), a tracked marker not seen in a
/// sample marked by a non-finite coordinate (NaN). Each sample's error is
/// the mean distance between the model's and the tracked points over its
/// visible markers over `l_max` (m, > 0); the run's is the mean of the
/// samples' mean distances over `l_max` (a sample with few visible markers
/// weighs as much as one with all of them). A sample without a visible
/// marker, or with a non-finite model point where a marker is visible, has
/// the error NaN and is left out of the run's. Returns `(error,
/// per_sample)`: a float (NaN when no sample has one) and an `(N,)` array,
/// both dimensionless (times 100 for %).
#[pyfunction]
#[pyo3(signature = (model_points, tracked_points, l_max))]
pub fn tracking_error<'py>(
    py: Python<'py>,
    model_points: &Bound<'py, PyAny>,
    tracked_points: &Bound<'py, PyAny>,
    l_max: f64,
) -> PyResult<(f64, Bound<'py, PyAny>)> {
    if !(l_max.is_finite() && l_max > 0.0) {
        return Err(PyValueError::new_err(format!(
            "l_max: must be finite and > 0 (m), got {l_max}"
        )));
    }
    let m = reals(model_points, "model_points")?;
    let (n, k) = match m.shape.as_slice() {
        [n, k, 3] => (*n, *k),
        s => {
            return Err(PyValueError::new_err(format!(
                "model_points: expected shape (N, k, 3) (samples, markers, xyz), got {s:?}"
            )))
        }
    };
    let t = reals(tracked_points, "tracked_points")?;
    if t.shape != m.shape {
        return Err(PyValueError::new_err(format!(
            "tracked_points: expected the shape of model_points, ({n}, {k}, 3), got {:?}",
            t.shape
        )));
    }
    let mut per_sample = sizes::buffer("model_points (one error per sample)", n)?;
    // one sample's points at a time, as points
    let mut model = sizes::buffer("model_points (a sample's points)", k)?;
    let mut tracked = sizes::buffer("tracked_points (a sample's points)", k)?;
    let run = py.detach(|| {
        let mut run = TrackingError::default();
        for i in 0..n {
            sample_points(&m.data, i, k, &mut model);
            sample_points(&t.data, i, k, &mut tracked);
            match visible_mean_distance(&model, &tracked) {
                Some(d) => {
                    run.add_distance(d);
                    per_sample.push(d / l_max);
                }
                None => per_sample.push(f64::NAN),
            }
        }
        run.error(l_max).unwrap_or(f64::NAN)
    });
    Ok((run, arrays::vector(py, per_sample)))
}

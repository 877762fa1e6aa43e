//! `softskin.closed_loop`: `softskin loop` from Python (issue 16): the
//! feedforward and the closed-loop runs of a protocol against a plant
//! that is the model with `truth_set` applied, as a dict of floats and
//! numpy arrays (`softskin_replay::closed_loop::run_loop`, run with the GIL
//! released).

use crate::arrays;
use crate::errors;
use crate::model::Model;
use crate::sizes;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use softskin_replay::closed_loop::{run_loop, LoopRun, LoopSettings};
use softskin_replay::{Overwrite, Protocol};
use std::path::PathBuf;

fn table<'py>(py: Python<'py>, name: &str, rows: &[[f64; 4]]) -> PyResult<Bound<'py, PyAny>> {
    let n = sizes::product(name, rows.len(), 4)?;
    let data = sizes::collect(name, n, rows.iter().flatten().copied())?;
    arrays::array(py, &[rows.len(), 4], data)
}

fn points<'py>(py: Python<'py>, name: &str, rows: &[[f64; 3]]) -> PyResult<Bound<'py, PyAny>> {
    let n = sizes::product(name, rows.len(), 3)?;
    let data = sizes::collect(name, n, rows.iter().flatten().copied())?;
    arrays::array(py, &[rows.len(), 3], data)
}

fn run_dict<'py>(py: Python<'py>, r: &LoopRun, na: usize) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("tracking_error_percent", r.tracking_error * 100.0)?;
    d.set_item("worst_error", r.worst_error)?;
    let t = PyDict::new(py);
    t.set_item("median", r.tick_us_median)?;
    t.set_item("max", r.tick_us_max)?;
    d.set_item("tick_us", t)?;
    d.set_item("command_variation", r.command_variation)?;
    d.set_item("unreachable", r.unreachable)?;
    d.set_item("estimator_failures", r.estimator_failures)?;
    d.set_item("control_failures", r.control_failures)?;
    d.set_item("plant", table(py, "plant", &r.plant)?)?;
    d.set_item("estimate", table(py, "estimate", &r.estimate)?)?;
    d.set_item("tip", points(py, "tip", &r.tip)?)?;
    let n = sizes::product("pressures", r.pressures.len(), na)?;
    let p = sizes::collect("pressures", n, r.pressures.iter().flatten().copied())?;
    d.set_item("pressures", arrays::array(py, &[r.pressures.len(), na], p)?)?;
    Ok(d)
}

/// The feedforward and closed-loop runs of `protocol` (`"spiral"`,
/// `"square"` or `"sweep"`) for `duration` s at `rate` Hz against a plant
/// that is `model` with each `key=value` of `truth_set` applied, the
/// sensors read with `sensor_noise` (m); the estimator and the controller
/// use `model` unchanged. Returns a dict: `protocol`, `ticks`, `rate`
/// (Hz), `dt` (s), `l_max` (m, the target's travel), `effects`, `time`
/// `(N,)` (s), `target` `(N, 4)`, `target_weights` `(4,)`, `target_tip`
/// `(N, 3)` (m), `ratio`, and `feedforward` / `closed_loop` dicts with
/// `tracking_error_percent` (eq. 20, %), `worst_error` (m), `tick_us`
/// (`median`, `max`: estimate + control, us), `command_variation` (Pa),
/// `unreachable`, `estimator_failures`, `control_failures`, `plant` and
/// `estimate` `(N, 4)`, `tip` `(N, 3)` (m), `pressures` `(N,
/// n_actuators)` (Pa). With `output`, the closed-loop run is written as an
/// MCAP log (`overwrite` to replace an existing file).
#[pyfunction]
#[pyo3(signature = (
    model, *, protocol="spiral", truth_set=None, sensor_noise=1e-4, rate=1000.0,
    duration=10.0, seed=1, time_constant=0.05, max_rate=None, output=None, overwrite=false
))]
#[allow(clippy::too_many_arguments)]
pub fn closed_loop<'py>(
    py: Python<'py>,
    model: &Bound<'py, PyAny>,
    protocol: &str,
    truth_set: Option<Vec<String>>,
    sensor_noise: f64,
    rate: f64,
    duration: f64,
    seed: u64,
    time_constant: f64,
    max_rate: Option<f64>,
    output: Option<&Bound<'py, PyAny>>,
    overwrite: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let protocol: Protocol = protocol
        .parse()
        .map_err(|e: String| PyValueError::new_err(format!("protocol: {e}")))?;
    let (file, name) = if let Ok(m) = model.cast::<Model>() {
        let m = m.get();
        (m.file.clone(), m.file.name.clone())
    } else {
        let path: String = py
            .import("os")?
            .call_method1("fspath", (model,))
            .and_then(|p| p.extract())
            .map_err(|_| {
                PyValueError::new_err(
                    "model: expected a softskin.Model, a preset name or a model file path",
                )
            })?;
        (softskin_model::load(&path).map_err(errors::model)?, path)
    };
    let output: Option<PathBuf> = match output.filter(|o| !o.is_none()) {
        Some(o) => Some(py.import("os")?.call_method1("fspath", (o,))?.extract()?),
        None => None,
    };
    let mut o = LoopSettings {
        protocol,
        set: truth_set.unwrap_or_default(),
        sensor_noise,
        rate,
        duration,
        seed,
        estimator: file.estimator_settings(),
        output,
        overwrite: Overwrite::when(overwrite),
        ..LoopSettings::default()
    };
    o.feedback.time_constant = time_constant;
    if let Some(r) = max_rate {
        o.feedback.max_rate = r;
    }
    let s = py
        .detach(|| run_loop(&file, &name, &o))
        .map_err(errors::replay)?;
    let na = file.to_segment().map_err(errors::model)?.n_actuators();
    let d = PyDict::new(py);
    d.set_item("protocol", s.protocol)?;
    d.set_item("ticks", s.ticks)?;
    d.set_item("rate", s.rate)?;
    d.set_item("dt", s.dt)?;
    d.set_item("l_max", s.l_max)?;
    d.set_item("sensor_noise", s.sensor_noise)?;
    d.set_item("effects", s.effects.clone())?;
    let time = sizes::collect("time", s.ticks, (0..s.ticks).map(|k| k as f64 * s.dt))?;
    d.set_item("time", arrays::vector(py, time))?;
    d.set_item("target", table(py, "target", &s.target)?)?;
    d.set_item(
        "target_weights",
        arrays::vector(py, s.target_weights.to_vec()),
    )?;
    d.set_item("target_tip", points(py, "target_tip", &s.target_tip)?)?;
    d.set_item("ratio", s.ratio())?;
    d.set_item("feedforward", run_dict(py, &s.feedforward, na)?)?;
    d.set_item("closed_loop", run_dict(py, &s.closed_loop, na)?)?;
    d.set_item("output", s.output.as_ref().map(|p| p.display().to_string()))?;
    Ok(d)
}

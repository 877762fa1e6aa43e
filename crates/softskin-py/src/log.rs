//! `softskin.read_log`: an MCAP log as a dict of numpy arrays per topic
//! (`softskin_replay::read_log`, run with the GIL released).

use crate::arrays;
use crate::chain::Chain;
use crate::errors;
use crate::model::Model;
use crate::sizes;
use numpy::{ndarray::Array, IntoPyArray};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use softskin_replay::schema::*;
use std::path::PathBuf;

fn nd<'py, T: numpy::Element>(
    py: Python<'py>,
    shape: &[usize],
    data: Vec<T>,
) -> PyResult<Bound<'py, PyAny>> {
    let a = Array::from_shape_vec(shape.to_vec(), data)
        .map_err(|e| PyValueError::new_err(format!("internal shape error: {e}")))?;
    Ok(a.into_pyarray(py).into_any())
}

/// A dict with `time` (s, float64) and `time_ns` (int64).
fn times<'py>(py: Python<'py>, t: &[u64]) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let s = sizes::collect("time", t.len(), t.iter().map(|&n| n as f64 * 1e-9))?;
    d.set_item("time", arrays::vector(py, s))?;
    let ns: Vec<i64> = sizes::collect(
        "time_ns",
        t.len(),
        t.iter().map(|&n| i64::try_from(n).unwrap_or(i64::MAX)),
    )?;
    d.set_item("time_ns", ns.into_pyarray(py))?;
    Ok(d)
}

/// Rows of equal width `w` as an `(N, w)` array.
fn rows<'py, T: numpy::Element + Copy>(
    py: Python<'py>,
    rows: &[Vec<T>],
    w: usize,
) -> PyResult<Bound<'py, PyAny>> {
    let count = sizes::product("rows", rows.len(), w)?;
    let data: Vec<T> = sizes::collect("rows", count, rows.iter().flatten().copied())?;
    nd(py, &[rows.len(), w], data)
}

fn states<'py>(py: Python<'py>, s: &[[f64; 4]]) -> PyResult<Bound<'py, PyAny>> {
    let count = sizes::product("state", s.len(), 4)?;
    nd(
        py,
        &[s.len(), 4],
        sizes::collect("state", count, s.iter().flatten().copied())?,
    )
}

/// `/softskin/state` (or a chain segment's) as a dict of arrays.
fn estimates<'py>(
    py: Python<'py>,
    e: softskin_replay::log::EstimateSeries,
) -> PyResult<Bound<'py, PyDict>> {
    let n = e.time_ns.len();
    let d = times(py, &e.time_ns)?;
    d.set_item("state", states(py, &e.state)?)?;
    let count = sizes::product("covariance", n, 16)?;
    let cov: Vec<f64> = sizes::collect(
        "covariance",
        count,
        e.covariance.iter().flatten().flatten().copied(),
    )?;
    d.set_item("covariance", nd(py, &[n, 4, 4], cov)?)?;
    let rank: Vec<i64> = sizes::collect("data_rank", n, e.data_rank.iter().map(|&r| r as i64))?;
    d.set_item("data_rank", rank.into_pyarray(py))?;
    d.set_item("weights", rows(py, &e.weights, e.width)?)?;
    d.set_item("flagged", rows(py, &e.flagged, e.width)?)?;
    d.set_item("residuals", rows(py, &e.residuals, e.width)?)?;
    d.set_item("modelled_lengths", rows(py, &e.modelled_lengths, e.width)?)?;
    d.set_item("converged", e.converged.into_pyarray(py))?;
    let it: Vec<i64> = sizes::collect(
        "iterations",
        e.iterations.len(),
        e.iterations.iter().map(|&i| i as i64),
    )?;
    d.set_item("iterations", it.into_pyarray(py))?;
    d.set_item("cost", arrays::vector(py, e.cost))?;
    d.set_item("marker_error", arrays::vector(py, e.marker_error))?;
    d.set_item(
        "exact_model_probability",
        arrays::vector(py, e.exact_model_probability),
    )?;
    Ok(d)
}

/// `/softskin/predicted` (or a chain segment's) as a dict of arrays.
fn predictions<'py>(
    py: Python<'py>,
    pr: softskin_replay::log::PredictionSeries,
) -> PyResult<Bound<'py, PyDict>> {
    let d = times(py, &pr.time_ns)?;
    d.set_item("state", states(py, &pr.state)?)?;
    d.set_item("pressures", rows(py, &pr.pressures, pr.width)?)?;
    d.set_item("marker_error", arrays::vector(py, pr.marker_error))?;
    Ok(d)
}

/// Reads an MCAP log (`docs/log-format.md`) whole.
#[pyfunction]
pub fn read_log<'py>(py: Python<'py>, path: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyDict>> {
    let os = py.import("os")?;
    let path: PathBuf = os.call_method1("fspath", (path,))?.extract()?;
    let mut log = py
        .detach(|| softskin_replay::read_log(&path))
        .map_err(errors::replay)?;
    let out = PyDict::new(py);
    let s = &log.sensors;
    if !s.is_empty() {
        let d = times(py, &s.time_ns)?;
        d.set_item("lengths", rows(py, &s.lengths, s.width)?)?;
        d.set_item("valid", rows(py, &s.valid, s.width)?)?;
        out.set_item(TOPIC_SENSORS, d)?;
    }
    let p = &log.pressures;
    if !p.is_empty() {
        let d = times(py, &p.time_ns)?;
        d.set_item("pressures", rows(py, &p.pressures, p.width)?)?;
        out.set_item(TOPIC_PRESSURES, d)?;
    }
    let m = &log.markers;
    if !m.is_empty() {
        let k = m.reference.len();
        let d = times(py, &m.time_ns)?;
        let count = sizes::product("positions", sizes::product("positions", m.len(), k)?, 3)?;
        let pos: Vec<f64> = sizes::collect(
            "positions",
            count,
            m.positions.iter().flatten().flatten().copied(),
        )?;
        d.set_item("positions", nd(py, &[m.len(), k, 3], pos)?)?;
        let r: Vec<f64> =
            sizes::collect("reference", 2 * k, m.reference.iter().flatten().copied())?;
        d.set_item("reference", nd(py, &[k, 2], r)?)?;
        out.set_item(TOPIC_MARKERS, d)?;
    }
    if let Some(t) = &log.truth {
        let d = times(py, &t.time_ns)?;
        d.set_item("state", states(py, &t.state)?)?;
        out.set_item(TOPIC_TRUTH, d)?;
    }
    // moved out, not copied: the log is ours
    if let Some(e) = log.estimates.take() {
        out.set_item(TOPIC_STATE, estimates(py, e)?)?;
    }
    if let Some(pr) = log.predicted.take() {
        out.set_item(TOPIC_PREDICTED, predictions(py, pr)?)?;
    }
    for (i, e) in std::mem::take(&mut log.segment_estimates) {
        out.set_item(segment_topic(i, "state"), estimates(py, e)?)?;
    }
    for (i, pr) in std::mem::take(&mut log.segment_predictions) {
        out.set_item(segment_topic(i, "predicted"), predictions(py, pr)?)?;
    }
    if let Some(t) = log.truth_states.take() {
        let d = times(py, &t.time_ns)?;
        let k = t.states.first().map_or(0, |r| r.len());
        let count = sizes::product("states", sizes::product("states", t.states.len(), k)?, 4)?;
        let flat: Vec<f64> = sizes::collect(
            "states",
            count,
            t.states.iter().flatten().flatten().copied(),
        )?;
        d.set_item("states", nd(py, &[t.states.len(), k, 4], flat)?)?;
        out.set_item(TOPIC_TRUTH_STATES, d)?;
    }
    let chain = log.chain.take().map(|model| Chain { model });
    out.set_item("chain", chain)?;
    let model = match log.model {
        Some(file) => Some(Model::from_file(file)?),
        None => None,
    };
    out.set_item("model", model)?;
    out.set_item("model_source", log.model_source)?;
    out.set_item("problems", PyList::new(py, &log.problems)?)?;
    out.set_item("complete", log.complete)?;
    let meta = PyDict::new(py);
    for (name, entries) in &log.metadata {
        let e = PyDict::new(py);
        for (k, v) in entries {
            e.set_item(k, v)?;
        }
        meta.set_item(name, e)?;
    }
    out.set_item("metadata", meta)?;
    Ok(out)
}

//! `softskin.replay`: `softskin replay` from Python (issue 18), one log or
//! many at once over the cores (`softskin_replay::many`), run with the GIL
//! released so that threads, Ray or Dask can fan it out.

use crate::errors;
use pyo3::exceptions::{PyOSError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use softskin_model::EstimatorFile;
use softskin_replay::many::{jobs, replay_many, result_json, BatchError, Job, Outputs};
use softskin_replay::replay::ReplaySettings;
use softskin_replay::{Compression, Overwrite, ReplayError, ReplaySummary, WriterSettings};
use std::path::PathBuf;

/// `os.fspath(v)` as a path, `None` when `v` is not path-like.
fn fspath(py: Python<'_>, v: &Bound<'_, PyAny>) -> PyResult<Option<PathBuf>> {
    match py.import("os")?.call_method1("fspath", (v,)) {
        Ok(p) => Ok(p.extract().ok()),
        Err(_) => Ok(None),
    }
}

/// One path, or a sequence of paths: `(paths, one)` with `one` when a
/// single path was given; anything else is a `ValueError` naming `arg`.
fn paths(py: Python<'_>, v: &Bound<'_, PyAny>, arg: &str) -> PyResult<(Vec<PathBuf>, bool)> {
    if let Some(p) = fspath(py, v)? {
        return Ok((vec![p], true));
    }
    let bad = || {
        PyValueError::new_err(format!(
            "{arg}: expected a path or a list of paths, got {}",
            v.get_type()
                .name()
                .map(|n| n.to_string())
                .unwrap_or_default()
        ))
    };
    let mut out = Vec::new();
    for item in v.try_iter().map_err(|_| bad())? {
        let item = item?;
        match fspath(py, &item)? {
            Some(p) => out.push(p),
            None => return Err(bad()),
        }
    }
    Ok((out, false))
}

/// A time argument in s as ns: finite and >= 0, else a `ValueError` naming it.
fn seconds(name: &str, v: Option<f64>) -> PyResult<Option<u64>> {
    match v {
        None => Ok(None),
        Some(s) if s.is_finite() && s >= 0.0 => Ok(Some((s * 1e9).round() as u64)),
        Some(s) => Err(PyValueError::new_err(format!(
            "{name}: must be a finite time >= 0 s, got {s}"
        ))),
    }
}

/// A batch refused before it ran, as a Python exception naming the argument.
fn batch(e: BatchError) -> PyErr {
    match &e {
        BatchError::NoInputs => PyValueError::new_err(format!("paths: {e}")),
        BatchError::OutputCount { .. } => PyValueError::new_err(format!("outputs: {e}")),
        BatchError::Folder { .. } => PyOSError::new_err(format!("output_dir: {e}")),
        BatchError::SameOutput { .. } | BatchError::OutputIsInput { .. } => {
            PyValueError::new_err(e.to_string())
        }
    }
}

/// One file's result as a dict: the keys of `softskin replay --json` for
/// one file (the summary's serialization, without the input summary
/// `log`); a file that was not replayed: `input`, `output`, `complete`
/// (False), `error` (its message), `failed` (True) and `exception` (the
/// exception a call with that file alone raises).
fn entry<'py>(
    py: Python<'py>,
    job: &Job,
    result: Result<ReplaySummary, ReplayError>,
) -> PyResult<Bound<'py, PyAny>> {
    let text = result_json(job, &result).to_string();
    let d = py.import("json")?.call_method1("loads", (text,))?;
    if let Err(e) = result {
        d.cast::<PyDict>()?
            .set_item("exception", errors::replay(e).into_value(py))?;
    }
    Ok(d)
}

/// Replays MCAP logs through the estimator (`softskin replay`): `paths` is
/// one path or a list; each output goes to `outputs` (one path, or a list
/// of one per input), else into `output_dir` as `NAME.replay.mcap` (the
/// folder is created when missing), else beside its input. The files run
/// at once over `threads` threads in all (0: one per core), without the
/// GIL. One path returns one dict (and raises when the file cannot be
/// replayed); a list returns a list of dicts in its order, where a file
/// that failed has `failed: True` and the others are kept. `estimator`: a
/// dict of `[estimator]` keys (the model file's names and SI units:
/// `sensor_noise` m, `model_error` 4 values, `pressure_noise` Pa, ...)
/// that win over each model's section, as the CLI's flags do; an unknown
/// key or a bad value is a `ValueError` naming it. `tracking=False`: every
/// sample a cold start.
#[pyfunction]
#[pyo3(signature = (
    paths, output_dir=None, outputs=None, *, model=None, force=false, threads=0,
    topics=None, start=None, end=None, body_rate=30.0, compression="zstd",
    estimator=None, tracking=true
))]
#[allow(clippy::too_many_arguments)]
pub fn replay<'py>(
    py: Python<'py>,
    paths: &Bound<'py, PyAny>,
    output_dir: Option<&Bound<'py, PyAny>>,
    outputs: Option<&Bound<'py, PyAny>>,
    model: Option<&Bound<'py, PyAny>>,
    force: bool,
    threads: i64,
    topics: Option<Vec<String>>,
    start: Option<f64>,
    end: Option<f64>,
    body_rate: f64,
    compression: &str,
    estimator: Option<&Bound<'py, PyDict>>,
    tracking: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let (inputs, one) = self::paths(py, paths, "paths")?;
    let output_dir = match output_dir.filter(|o| !o.is_none()) {
        Some(o) => Some(fspath(py, o)?.ok_or_else(|| {
            PyValueError::new_err("output_dir: expected a path (str or os.PathLike)")
        })?),
        None => None,
    };
    let outputs = match outputs.filter(|o| !o.is_none()) {
        Some(o) => Some(self::paths(py, o, "outputs")?.0),
        None => None,
    };
    let model = match model.filter(|m| !m.is_none()) {
        Some(m) => Some(
            fspath(py, m)?
                .map(|p| p.display().to_string())
                .ok_or_else(|| {
                    PyValueError::new_err("model: expected a preset name or a model file path")
                })?,
        ),
        None => None,
    };
    let threads = usize::try_from(threads)
        .map_err(|_| PyValueError::new_err(format!("threads: must be >= 0, got {threads}")))?;
    let (start, end) = (seconds("start", start)?, seconds("end", end)?);
    if let (Some(a), Some(b)) = (start, end) {
        if b < a {
            return Err(PyValueError::new_err("end: is before start"));
        }
    }
    if !(body_rate.is_finite() && body_rate >= 0.0) {
        return Err(PyValueError::new_err(format!(
            "body_rate: must be finite and >= 0 Hz, got {body_rate}"
        )));
    }
    let compression: Compression = compression
        .parse()
        .map_err(|e: String| PyValueError::new_err(format!("compression: {e}")))?;
    // the estimator's keys that win over each model's [estimator] section
    // (the same keys, names and SI units as the section's); refused by
    // name when unknown
    let estimator_overrides = match estimator {
        Some(d) => {
            let text: String = py.import("json")?.call_method1("dumps", (d,))?.extract()?;
            serde_json::from_str::<EstimatorFile>(&text)
                .map_err(|e| PyValueError::new_err(format!("estimator: {e}")))?
        }
        None => EstimatorFile::default(),
    };
    // (checked before anything runs, as a model's section is; the error
    // names the key, `estimator.sensor_noise: must be ...`)
    estimator_overrides
        .validate()
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    let mut base = ReplaySettings::default().estimator;
    base.tracking = tracking;
    let opts = ReplaySettings {
        model,
        topics,
        estimator: base,
        estimator_overrides,
        start,
        end,
        body_rate,
        writer: WriterSettings {
            compression,
            ..WriterSettings::default()
        },
        overwrite: Overwrite::when(force),
        threads,
    };
    let place = match (&outputs, &output_dir) {
        (Some(_), Some(_)) => {
            return Err(PyValueError::new_err(
                "outputs and output_dir: give one of them",
            ))
        }
        (Some(o), None) => Outputs::Paths(o),
        (None, Some(d)) => Outputs::Folder(d),
        (None, None) => Outputs::Beside,
    };
    let list = jobs(&inputs, place).map_err(batch)?;
    let results = py
        .detach(|| replay_many(&list, &opts, &mut |_| {}))
        .map_err(batch)?;
    if one {
        return match list.iter().zip(results).next() {
            Some((job, r)) => entry(py, job, Ok(r.map_err(errors::replay)?)),
            None => Err(PyValueError::new_err("paths: no input log given")),
        };
    }
    let out = pyo3::types::PyList::empty(py);
    for (job, r) in list.iter().zip(results) {
        out.append(entry(py, job, r)?)?;
    }
    Ok(out.into_any())
}

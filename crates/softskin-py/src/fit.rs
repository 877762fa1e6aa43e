//! `softskin.diagnose`, `softskin.factorial` (issue 6, `softskin-fit`):
//! a log or arrays -> where the model and the data disagree, the missing
//! effect named, added and scored on held-out samples; the seed 000
//! factorial study. The reports are the Rust serde reports as dicts
//! (through JSON: exact floats, NaN -> None), with an `input` entry saying
//! where the model and the noise came from.

use crate::arrays::reals;
use crate::model::Model;
use crate::sizes;
use pyo3::exceptions::{PyFileNotFoundError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use softskin_fit::log_dataset::{choose_noise, to_dataset, ChosenNoise, LogModel};
use softskin_fit::{Dataset, DiagnoseSettings, FitError, Noise, Sample};
use softskin_model::ModelError;
use std::path::PathBuf;

/// A model-file error, the message prefixed with the argument's name (a
/// name that is neither a preset nor a file lists the presets).
fn model_error(e: ModelError) -> PyErr {
    crate::errors::model_for(e, Some("model"))
}

/// A fit error: bad data, model or names are `ValueError`; a mechanics or
/// solver failure is `softskin.ConvergenceError`.
pub(crate) fn fit_error(e: FitError) -> PyErr {
    match e {
        FitError::Mechanics { .. } | FitError::Solver(_) | FitError::Sweep { .. } => {
            crate::errors::ConvergenceError::new_err(e.to_string())
        }
        _ => PyValueError::new_err(e.to_string()),
    }
}

/// The `model` argument: `None`, a `softskin.Model`, a `softskin.Chain`,
/// a preset name or a model file path, a chain preset name or a chain
/// file path (a chain: `diagnose` only).
fn model_arg(
    py: Python<'_>,
    obj: Option<&Bound<'_, PyAny>>,
) -> PyResult<Option<(LogModel, String)>> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else {
        return Ok(None);
    };
    if let Ok(m) = obj.cast::<Model>() {
        let m = m.get();
        return Ok(Some((
            LogModel::Segment(m.file.clone()),
            format!("softskin.Model {:?}", m.file.name),
        )));
    }
    if let Ok(c) = obj.cast::<crate::chain::Chain>() {
        let c = &c.get().model;
        return Ok(Some((
            LogModel::of_chain(c),
            format!("softskin.Chain {:?}", c.file.name),
        )));
    }
    let path: String = py
        .import("os")?
        .call_method1("fspath", (obj,))
        .and_then(|p| p.extract())
        .map_err(|_| {
            PyValueError::new_err(
                "model: expected a softskin.Model, a softskin.Chain, a preset name or a model \
                 or chain file path",
            )
        })?;
    if softskin_model::names_a_chain(&path) {
        let c = softskin_model::load_chain(&path).map_err(model_error)?;
        return Ok(Some((LogModel::of_chain(&c), format!("model {path}"))));
    }
    let file = softskin_model::load(&path).map_err(model_error)?;
    Ok(Some((LogModel::Segment(file), format!("model {path}"))))
}

/// A noise argument (m): `None`, or finite and `> 0`.
fn noise_arg(v: Option<f64>, name: &str) -> PyResult<Option<f64>> {
    match v {
        Some(x) if !(x > 0.0 && x.is_finite()) => Err(PyValueError::new_err(format!(
            "{name}: must be finite and > 0 (m), got {x}"
        ))),
        v => Ok(v),
    }
}

/// The `effects` argument: `None`, a comma-separated string or a sequence
/// of strings, each a catalog name (any case).
fn effects_arg(obj: Option<&Bound<'_, PyAny>>) -> PyResult<Vec<String>> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else {
        return Ok(Vec::new());
    };
    let given: Vec<String> = if let Ok(s) = obj.extract::<String>() {
        s.split(',').map(|x| x.to_string()).collect()
    } else {
        obj.extract().map_err(|_| {
            PyValueError::new_err(
                "effects: expected a list of effect names (or a comma-separated string)",
            )
        })?
    };
    softskin_fit::effects::canonical_names(&given).map_err(|e| match e {
        softskin_fit::FitError::Unknown { name, reason, .. } => PyValueError::new_err(format!(
            "effects: unknown effect {name:?} (the catalog has {})",
            reason.trim_start_matches("known: ")
        )),
        other => PyValueError::new_err(format!("effects: {other}")),
    })
}

/// The arrays of a dataset (none is `None` when any is given).
struct ArrayArgs<'a, 'py> {
    pressures: Option<&'a Bound<'py, PyAny>>,
    sensors: Option<&'a Bound<'py, PyAny>>,
    markers: Option<&'a Bound<'py, PyAny>>,
    marker_refs: Option<&'a Bound<'py, PyAny>>,
    times: Option<&'a Bound<'py, PyAny>>,
}

impl ArrayArgs<'_, '_> {
    fn given(&self) -> Vec<&'static str> {
        [
            ("pressures", self.pressures),
            ("sensors", self.sensors),
            ("markers", self.markers),
            ("marker_refs", self.marker_refs),
            ("times", self.times),
        ]
        .into_iter()
        .filter(|(_, v)| v.is_some_and(|v| !v.is_none()))
        .map(|(n, _)| n)
        .collect()
    }
}

fn required<'a, 'py>(
    v: Option<&'a Bound<'py, PyAny>>,
    name: &str,
) -> PyResult<&'a Bound<'py, PyAny>> {
    v.filter(|o| !o.is_none()).ok_or_else(|| {
        PyValueError::new_err(format!(
            "{name}: required with arrays (pressures, sensors, markers and marker_refs)"
        ))
    })
}

/// The dataset of the arrays, checked against the model's sizes (a
/// chain's: all its segments', concatenated base first).
fn dataset_of(a: &ArrayArgs<'_, '_>, model: &LogModel, noise: Noise) -> PyResult<Dataset> {
    let (na, ns) = match model {
        LogModel::Segment(m) => {
            let seg = m.to_segment().map_err(model_error)?;
            (seg.n_actuators(), seg.n_sensors())
        }
        LogModel::Chain(c) => {
            let c = c.build().map_err(model_error)?;
            c.chain.links().iter().fold((0, 0), |(a, s), l| {
                (a + l.segment.n_actuators(), s + l.segment.n_sensors())
            })
        }
    };
    let (p, n) = reals(required(a.pressures, "pressures")?, "pressures")?.matrix(na)?;
    let (s, n_s) = reals(required(a.sensors, "sensors")?, "sensors")?.matrix(ns)?;
    if n_s != n {
        return Err(PyValueError::new_err(format!(
            "sensors: expected {n} rows (one per row of pressures), got {n_s}"
        )));
    }
    let (r, k) = reals(required(a.marker_refs, "marker_refs")?, "marker_refs")?.matrix(2)?;
    let m = reals(required(a.markers, "markers")?, "markers")?;
    if m.shape != [n, k, 3] {
        return Err(PyValueError::new_err(format!(
            "markers: expected shape ({n}, {k}, 3) (rows of pressures, rows of marker_refs, xyz), got {:?}",
            m.shape
        )));
    }
    if n == 0 {
        return Err(PyValueError::new_err("pressures: no rows"));
    }
    if let Some(i) = p.iter().position(|x| !x.is_finite()) {
        return Err(PyValueError::new_err(format!(
            "pressures: row {} has a value that is not finite",
            i / na.max(1)
        )));
    }
    if let Some(i) = r.iter().position(|x| !x.is_finite()) {
        return Err(PyValueError::new_err(format!(
            "marker_refs: row {} is not finite",
            i / 2
        )));
    }
    let times: Vec<u64> = match a.times.filter(|o| !o.is_none()) {
        None => sizes::collect("pressures (the times)", n, 0..n as u64)?,
        Some(t) => {
            let t = reals(t, "times")?.vector(n)?;
            let mut out = sizes::buffer("times", n)?;
            for (i, &x) in t.iter().enumerate() {
                if !(x >= 0.0 && x.is_finite() && x < 1.8e10) {
                    return Err(PyValueError::new_err(format!(
                        "times: row {i} must be finite and >= 0 (s), got {x}"
                    )));
                }
                if i > 0 && x < t[i - 1] {
                    return Err(PyValueError::new_err(format!(
                        "times: row {i} is earlier than the row before (samples must be in time order)"
                    )));
                }
                out.push((x * 1e9).round() as u64);
            }
            out
        }
    };
    let mut samples = sizes::buffer("pressures (the samples)", n)?;
    for i in 0..n {
        let at = 3 * k * i;
        samples.push(Sample {
            time_ns: times[i],
            pressures: sizes::copy_of("pressures", &p[na * i..na * (i + 1)])?,
            sensors: sizes::copy_of("sensors", &s[ns * i..ns * (i + 1)])?,
            markers: sizes::collect(
                "markers",
                k,
                m.data[at..at + 3 * k]
                    .chunks_exact(3)
                    .map(|c| [c[0], c[1], c[2]]),
            )?,
        });
    }
    let refs = sizes::collect("marker_refs", k, r.chunks_exact(2).map(|c| [c[0], c[1]]))?;
    Dataset::new(refs, samples, noise).map_err(fit_error)
}

/// Model, dataset and where they came from, from a log or arrays.
struct Inputs {
    model: LogModel,
    data: Dataset,
    input: serde_json::Value,
}

fn noise_text(v: f64, src: &str) -> String {
    format!("{:.3} mm ({src})", v * 1e3)
}

fn inputs(
    py: Python<'_>,
    log: Option<&Bound<'_, PyAny>>,
    model: Option<&Bound<'_, PyAny>>,
    arrays: &ArrayArgs<'_, '_>,
    marker_noise: Option<f64>,
    sensor_noise: Option<f64>,
) -> PyResult<Inputs> {
    let marker_noise = noise_arg(marker_noise, "marker_noise")?;
    let sensor_noise = noise_arg(sensor_noise, "sensor_noise")?;
    let given_model = model_arg(py, model)?;
    let log = log.filter(|o| !o.is_none());
    let given = arrays.given();
    let names = ["marker_noise", "sensor_noise"];
    let noise_input = |c: &ChosenNoise| {
        serde_json::json!({
            "marker": c.noise.marker,
            "sensor": c.noise.sensor,
            "source": format!(
                "noise: markers {}, sensors {}",
                noise_text(c.noise.marker, &c.marker_source),
                noise_text(c.noise.sensor, &c.sensor_source)
            ),
        })
    };
    match (log, given.is_empty()) {
        (Some(_), false) => Err(PyValueError::new_err(format!(
            "log: give a log or arrays, not both (arrays given: {})",
            given.join(", ")
        ))),
        (None, true) => Err(PyValueError::new_err(
            "log: give a log path, or the arrays pressures, sensors, markers and marker_refs",
        )),
        (Some(path), true) => {
            let path: PathBuf = py
                .import("os")?
                .call_method1("fspath", (path,))
                .and_then(|p| p.extract())
                .map_err(|_| PyValueError::new_err("log: expected a path (str or os.PathLike)"))?;
            if !path.is_file() {
                return Err(PyFileNotFoundError::new_err(format!(
                    "log: {}: no such file",
                    path.display()
                )));
            }
            let l = py
                .detach(|| softskin_replay::read_log(&path))
                .map_err(crate::errors::replay)?;
            let (model, model_source) = match given_model {
                Some(m) => m,
                None => softskin_fit::log_dataset::log_subject(&l, &path).map_err(fit_error)?,
            };
            let chosen = choose_noise(Some(&l), [marker_noise, sensor_noise], names);
            let data = to_dataset(&l, chosen.noise).map_err(fit_error)?;
            let mut warnings = Vec::new();
            if let Some(w) = &chosen.warning {
                warnings.push(format!("{}: {w}", path.display()));
            }
            if !l.complete || l.rejected > 0 {
                warnings.push(format!(
                    "{}: {} records left out{}",
                    path.display(),
                    l.rejected,
                    if l.complete {
                        ""
                    } else {
                        "; unreadable past a point (everything before is used)"
                    }
                ));
            }
            Ok(Inputs {
                model,
                data,
                input: serde_json::json!({
                    "log": path.display().to_string(),
                    "model": model_source,
                    "noise": noise_input(&chosen),
                    "warnings": warnings,
                }),
            })
        }
        (None, false) => {
            let (model, model_source) = given_model.ok_or_else(|| {
                PyValueError::new_err(
                    "model: required with arrays (a softskin.Model, a preset name or a model file path)",
                )
            })?;
            let chosen = choose_noise(None, [marker_noise, sensor_noise], names);
            let data = dataset_of(arrays, &model, chosen.noise)?;
            Ok(Inputs {
                model,
                data,
                input: serde_json::json!({
                    "log": null,
                    "model": model_source,
                    "noise": noise_input(&chosen),
                    "warnings": Vec::<String>::new(),
                }),
            })
        }
    }
}

fn check_folds(folds: usize, samples: usize) -> PyResult<()> {
    if folds < 2 || folds > samples {
        return Err(PyValueError::new_err(format!(
            "folds: must be between 2 and the number of samples ({samples}), got {folds}"
        )));
    }
    Ok(())
}

/// `report` (as JSON) with `input` added, as a Python dict.
fn to_dict<'py>(
    py: Python<'py>,
    report: serde_json::Result<serde_json::Value>,
    input: serde_json::Value,
) -> PyResult<Bound<'py, PyAny>> {
    let mut v =
        report.map_err(|e| PyRuntimeError::new_err(format!("internal: report as JSON: {e}")))?;
    if let serde_json::Value::Object(map) = &mut v {
        map.insert("input".into(), input);
    }
    let text = serde_json::to_string(&v)
        .map_err(|e| PyRuntimeError::new_err(format!("internal: report as JSON: {e}")))?;
    py.import("json")?.call_method1("loads", (text,))
}

/// Where `model` and the data disagree, which effect of the catalog it
/// lacks, the model with it added, and how much of the gap closed on
/// held-out samples, with each sensor's offset, gain error or stuck
/// reading competing as a fault (`sensor_faults`); returns the report as a
/// dict (`steps`, `named`, `model`, `faults`, `dead_sensors`, `misfit`,
/// `conclusion`, ...; `input`).
#[pyfunction]
#[pyo3(signature = (
    log=None, *, model=None, pressures=None, sensors=None, markers=None, marker_refs=None,
    times=None, marker_noise=None, sensor_noise=None, effects=None, folds=3, threshold=25.0,
    sensor_faults=true
))]
#[allow(clippy::too_many_arguments)]
pub fn diagnose<'py>(
    py: Python<'py>,
    log: Option<&Bound<'py, PyAny>>,
    model: Option<&Bound<'py, PyAny>>,
    pressures: Option<&Bound<'py, PyAny>>,
    sensors: Option<&Bound<'py, PyAny>>,
    markers: Option<&Bound<'py, PyAny>>,
    marker_refs: Option<&Bound<'py, PyAny>>,
    times: Option<&Bound<'py, PyAny>>,
    marker_noise: Option<f64>,
    sensor_noise: Option<f64>,
    effects: Option<&Bound<'py, PyAny>>,
    folds: usize,
    threshold: f64,
    sensor_faults: bool,
) -> PyResult<Bound<'py, PyAny>> {
    if !(threshold >= 0.0 && threshold.is_finite()) {
        return Err(PyValueError::new_err(format!(
            "threshold: must be finite and >= 0, got {threshold}"
        )));
    }
    let effects = effects_arg(effects)?;
    let arrays = ArrayArgs {
        pressures,
        sensors,
        markers,
        marker_refs,
        times,
    };
    let inp = inputs(py, log, model, &arrays, marker_noise, sensor_noise)?;
    check_folds(folds, inp.data.len())?;
    let settings = DiagnoseSettings {
        folds,
        threshold,
        effects,
        sensor_faults,
        ..DiagnoseSettings::default()
    };
    let data = &inp.data;
    let report = match &inp.model {
        LogModel::Segment(m) => py
            .detach(|| softskin_fit::diagnose(m, data, &settings))
            .map(|d| serde_json::to_value(&d)),
        LogModel::Chain(c) => py
            .detach(|| softskin_fit::diagnose(c, data, &settings))
            .map(|d| serde_json::to_value(&d)),
    }
    .map_err(fit_error)?;
    to_dict(py, report, inp.input)
}

/// The seed 000 factorial study: every C/G/F/I combination of `model` on
/// the data, the interface stiffnesses calibrated per combination, ranked
/// by held-out error; returns a dict (`combinations`: 16 dicts, best
/// first; `input`).
#[pyfunction]
#[pyo3(signature = (
    log=None, *, model=None, pressures=None, sensors=None, markers=None, marker_refs=None,
    times=None, marker_noise=None, sensor_noise=None, folds=3
))]
#[allow(clippy::too_many_arguments)]
pub fn factorial<'py>(
    py: Python<'py>,
    log: Option<&Bound<'py, PyAny>>,
    model: Option<&Bound<'py, PyAny>>,
    pressures: Option<&Bound<'py, PyAny>>,
    sensors: Option<&Bound<'py, PyAny>>,
    markers: Option<&Bound<'py, PyAny>>,
    marker_refs: Option<&Bound<'py, PyAny>>,
    times: Option<&Bound<'py, PyAny>>,
    marker_noise: Option<f64>,
    sensor_noise: Option<f64>,
    folds: usize,
) -> PyResult<Bound<'py, PyAny>> {
    let arrays = ArrayArgs {
        pressures,
        sensors,
        markers,
        marker_refs,
        times,
    };
    let inp = inputs(py, log, model, &arrays, marker_noise, sensor_noise)?;
    check_folds(folds, inp.data.len())?;
    let settings = DiagnoseSettings {
        folds,
        ..DiagnoseSettings::default()
    };
    let m = &inp
        .model
        .clone()
        .segment(std::path::Path::new(
            inp.input["log"].as_str().unwrap_or("the data"),
        ))
        .map_err(fit_error)?;
    let data = &inp.data;
    let f = py
        .detach(|| softskin_fit::factorial(m, data, &settings))
        .map_err(fit_error)?;
    to_dict(py, serde_json::to_value(&f), inp.input)
}

/// Adds the functions to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(diagnose, m)?)?;
    m.add_function(wrap_pyfunction!(factorial, m)?)?;
    Ok(())
}

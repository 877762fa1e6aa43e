//! `softskin.Estimator`, `softskin.Estimate`, `softskin.estimate_batch`:
//! sensor lengths (and, where known, pressures) -> states.

use crate::arrays::{self, flags, reals};
use crate::errors;
use crate::model::Model;
use crate::sizes;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use softskin_core::estimate::{self, EstimateError, EstimatorSettings, Measurement, SensorStatus};
use softskin_core::solver::Loss;

/// The estimator's keyword arguments; `None` takes the model's value: its
/// `[estimator]` section's, else the Rust default
/// (`softskin_core::estimate::EstimatorSettings::default()`, the one place for each).
struct Keywords<'a> {
    sensor_noise: Option<f64>,
    model_error: Option<Vec<f64>>,
    model_error_ticks: Option<f64>,
    model_error_pressure: Option<f64>,
    pressure_noise: Option<f64>,
    pressure_walk: Option<f64>,
    tracking: Option<bool>,
    fault_window: Option<i64>,
    fault_chi2: Option<f64>,
    drift_chi2: Option<f64>,
    readmit_chi2: Option<f64>,
    consistency_limit: Option<f64>,
    exact_model_switch: Option<f64>,
    loss: Option<&'a str>,
    loss_scale: Option<f64>,
}

fn loss_name(l: &Loss) -> &'static str {
    match l {
        Loss::Huber(_) => "huber",
        Loss::Cauchy(_) => "cauchy",
        Loss::Trivial => "linear",
    }
}

fn loss_of(name: Option<&str>, scale: Option<f64>, default: Loss) -> PyResult<Loss> {
    let default_scale = match default {
        Loss::Huber(a) | Loss::Cauchy(a) => Some(a),
        Loss::Trivial => None,
    };
    let name = name.unwrap_or(loss_name(&default));
    let scale = || {
        scale
            .or(default_scale)
            .ok_or_else(|| PyValueError::new_err(format!("loss_scale: needed for loss {name:?}")))
    };
    match name {
        "huber" => Ok(Loss::Huber(scale()?)),
        "cauchy" => Ok(Loss::Cauchy(scale()?)),
        "linear" | "none" => Ok(Loss::Trivial),
        _ => Err(PyValueError::new_err(format!(
            "loss: expected 'huber', 'cauchy' or 'linear', got {name:?}"
        ))),
    }
}

impl Keywords<'_> {
    /// The estimator's settings: `base` (the model's,
    /// `ModelFile::estimator_settings`) where none is given, checked (a
    /// `ValueError` naming the field).
    fn settings(self, base: EstimatorSettings) -> PyResult<EstimatorSettings> {
        let d = base;
        let model_error = match self.model_error {
            None => d.model_error,
            Some(v) => <[f64; 4]>::try_from(v.as_slice()).map_err(|_| {
                PyValueError::new_err(format!(
                    "model_error: expected 4 values (kx, ky, lambda, alpha_max), got {}",
                    v.len()
                ))
            })?,
        };
        let s = EstimatorSettings {
            sensor_noise: self.sensor_noise.unwrap_or(d.sensor_noise),
            loss: loss_of(self.loss, self.loss_scale, d.loss)?,
            model_error,
            model_error_ticks: self.model_error_ticks.unwrap_or(d.model_error_ticks),
            model_error_pressure: self.model_error_pressure.unwrap_or(d.model_error_pressure),
            pressure_noise: self.pressure_noise.unwrap_or(d.pressure_noise),
            pressure_walk: self.pressure_walk.unwrap_or(d.pressure_walk),
            tracking: self.tracking.unwrap_or(d.tracking),
            // a negative window is out of range like 0 (validate names it)
            fault_window: self
                .fault_window
                .map_or(d.fault_window, |w| usize::try_from(w).unwrap_or(0)),
            fault_chi2: self.fault_chi2.unwrap_or(d.fault_chi2),
            drift_chi2: self.drift_chi2.unwrap_or(d.drift_chi2),
            readmit_chi2: self.readmit_chi2.unwrap_or(d.readmit_chi2),
            consistency_limit: self.consistency_limit.unwrap_or(d.consistency_limit),
            exact_model_switch: self.exact_model_switch.unwrap_or(d.exact_model_switch),
            ..d
        };
        s.validate().map_err(errors::estimate)?;
        Ok(s)
    }
}

/// The settings as a dict of the keyword arguments.
fn settings_dict<'py>(py: Python<'py>, s: &EstimatorSettings) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("sensor_noise", s.sensor_noise)?;
    d.set_item("model_error", s.model_error.to_vec())?;
    d.set_item("model_error_ticks", s.model_error_ticks)?;
    d.set_item("model_error_pressure", s.model_error_pressure)?;
    d.set_item("pressure_noise", s.pressure_noise)?;
    d.set_item("pressure_walk", s.pressure_walk)?;
    d.set_item("tracking", s.tracking)?;
    d.set_item("fault_window", s.fault_window)?;
    d.set_item("fault_chi2", s.fault_chi2)?;
    d.set_item("drift_chi2", s.drift_chi2)?;
    d.set_item("readmit_chi2", s.readmit_chi2)?;
    d.set_item("consistency_limit", s.consistency_limit)?;
    d.set_item("exact_model_switch", s.exact_model_switch)?;
    d.set_item("loss", loss_name(&s.loss))?;
    match s.loss {
        Loss::Huber(a) | Loss::Cauchy(a) => d.set_item("loss_scale", a)?,
        Loss::Trivial => d.set_item("loss_scale", py.None())?,
    }
    Ok(d)
}

/// One tick's estimate.
#[pyclass(module = "softskin._softskin", frozen)]
pub struct Estimate {
    state: [f64; 4],
    covariance: [f64; 16],
    data_information: [f64; 16],
    #[pyo3(get)]
    data_rank: usize,
    eigenvalues: [f64; 4],
    eigenvectors: [f64; 16],
    pressures: Vec<f64>,
    pressure_std: Vec<f64>,
    model_error: [f64; 4],
    model_error_std: [f64; 4],
    residuals: Vec<f64>,
    standardised: Vec<f64>,
    weights: Vec<f64>,
    modelled_lengths: Vec<f64>,
    flagged: Vec<bool>,
    sensor_status: Vec<&'static str>,
    consistency: estimate::Consistency,
    predicted: Option<[f64; 4]>,
    /// The probability (in [0, 1]) that the model is exact, from the
    /// estimator's test (`exact_model_switch`): the state is the mixture of
    /// `predicted` (this weight) and the filter's state; 0 where the test is
    /// off or the tick is not tested (a cold start, pressures unknown).
    #[pyo3(get)]
    exact_model_probability: f64,
    /// The exact model's misfit: the readings' chi-square per sensor row
    /// against its prediction, in the sensors' nominal noise (about 1 where
    /// the model is exact); NaN where the tick is not tested. The closed
    /// loop's feedback gates its correction on it.
    #[pyo3(get)]
    exact_model_misfit: f64,
    #[pyo3(get)]
    status: String,
    #[pyo3(get)]
    iterations: u32,
    #[pyo3(get)]
    evaluations: u32,
    #[pyo3(get)]
    cost: f64,
}

fn row_major(m: &nalgebra::Matrix4<f64>) -> [f64; 16] {
    let mut out = [0.0; 16];
    for r in 0..4 {
        for c in 0..4 {
            out[4 * r + c] = m[(r, c)];
        }
    }
    out
}

pub(crate) fn status_name(s: SensorStatus) -> &'static str {
    match s {
        SensorStatus::Used => "used",
        SensorStatus::Missing => "missing",
        SensorStatus::Faulty => "faulty",
        SensorStatus::Stuck => "stuck",
    }
}

impl Estimate {
    /// The estimate of a segment with `na` actuators.
    fn new(e: &estimate::Estimate, na: usize) -> Self {
        let n = e.n_sensors;
        Estimate {
            state: e.state.to_array(),
            covariance: row_major(&e.covariance),
            data_information: row_major(&e.data_information),
            data_rank: e.data_rank,
            eigenvalues: [
                e.data_eigenvalues[0],
                e.data_eigenvalues[1],
                e.data_eigenvalues[2],
                e.data_eigenvalues[3],
            ],
            eigenvectors: row_major(&e.data_eigenvectors),
            pressures: e.pressures[..na].to_vec(),
            pressure_std: e.pressure_std[..na].to_vec(),
            model_error: e.model_error.into(),
            model_error_std: e.model_error_std.into(),
            residuals: e.residuals[..n].to_vec(),
            standardised: e.standardised[..n].to_vec(),
            weights: e.weights[..n].to_vec(),
            modelled_lengths: e.modelled_lengths[..n].to_vec(),
            flagged: (0..n).map(|j| e.is_flagged(j)).collect(),
            sensor_status: e.status[..n].iter().map(|&s| status_name(s)).collect(),
            consistency: e.consistency,
            predicted: e.predicted.map(|s| s.to_array()),
            exact_model_probability: e.exact_model_probability,
            exact_model_misfit: e.exact_model_misfit,
            status: format!("{:?}", e.report.status),
            iterations: e.report.iterations,
            evaluations: e.report.evaluations,
            cost: e.report.final_cost,
        }
    }
}

#[pymethods]
impl Estimate {
    /// The estimated state `[kx, ky, lambda, alpha_max]`.
    #[getter]
    fn state<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        arrays::vector(py, self.state.to_vec())
    }
    /// Posterior covariance `(4, 4)` (state units squared), priors included.
    #[getter]
    fn covariance<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        arrays::array(py, &[4, 4], self.covariance.to_vec())
    }
    /// Information from the sensors alone, `J^T W J` `(4, 4)`.
    #[getter]
    fn data_information<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        arrays::array(py, &[4, 4], self.data_information.to_vec())
    }
    /// Eigenvalues of the data information, largest first `(4,)`.
    #[getter]
    fn data_eigenvalues<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        arrays::vector(py, self.eigenvalues.to_vec())
    }
    /// The directions `(4 - data_rank, 4)` of state space the sensors do
    /// not pin down (unit vectors in state units).
    #[getter]
    fn unconstrained_directions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let k = 4 - self.data_rank.min(4);
        let mut out = Vec::with_capacity(4 * k);
        for i in self.data_rank.min(4)..4 {
            for r in 0..4 {
                out.push(self.eigenvectors[4 * r + i]);
            }
        }
        arrays::array(py, &[k, 4], out)
    }
    /// The estimated actuator pressures (Pa) `(n_actuators,)`: the given
    /// ones fused with the sensors, or, unknown, from the sensors.
    #[getter]
    fn pressures<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        arrays::vector(py, self.pressures.clone())
    }
    /// Posterior standard deviations of `pressures` (Pa).
    #[getter]
    fn pressure_std<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        arrays::vector(py, self.pressure_std.clone())
    }
    /// The model's error at the estimate, `e = q - g(q, p)` `(4,)` (state
    /// units: 1/m, 1/m, -, rad).
    #[getter]
    fn model_error<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        arrays::vector(py, self.model_error.to_vec())
    }
    /// Posterior standard deviations of `model_error` `(4,)`.
    #[getter]
    fn model_error_std<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        arrays::vector(py, self.model_error_std.to_vec())
    }
    /// Measured minus modelled length per sensor (m); NaN where missing.
    #[getter]
    fn residuals<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        arrays::vector(py, self.residuals.clone())
    }
    /// Per sensor: the standardised residual `z` of the innovation test
    /// (about N(0, 1) under the model); NaN where missing.
    #[getter]
    fn standardised<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        arrays::vector(py, self.standardised.clone())
    }
    /// Final robust weight per sensor (1 for an inlier, 0 where missing or
    /// left out as faulty).
    #[getter]
    fn weights<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        arrays::vector(py, self.weights.clone())
    }
    /// Modelled sensor lengths at the estimate (m).
    #[getter]
    fn modelled_lengths<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        arrays::vector(py, self.modelled_lengths.clone())
    }
    /// Per sensor: flagged faulty by the innovation test and left out.
    #[getter]
    fn flagged<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        arrays::bools(py, self.flagged.clone())
    }
    /// Per sensor: `"used"`, `"missing"` (no valid reading), `"faulty"` or `"stuck"` (its reading stays put while the skin moves)
    /// (left out). (`status` is the solver's.)
    #[getter]
    fn sensor_status(&self) -> Vec<&'static str> {
        self.sensor_status.clone()
    }
    /// The model's fit over the last ticks: a dict with `chi2` (this tick's
    /// sum of `z^2` over the sensors used), `rows` (their number),
    /// `window_mean` (mean `z^2` per sensor row over the fault window, about
    /// 1 under the model) and `fits` (`window_mean <= consistency_limit`).
    #[getter]
    fn consistency<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let c = &self.consistency;
        let d = PyDict::new(py);
        d.set_item("chi2", c.chi2)?;
        d.set_item("rows", c.rows)?;
        d.set_item("window_mean", c.window_mean)?;
        d.set_item("fits", c.fits)?;
        Ok(d)
    }
    /// The model's own equilibrium under the estimated pressures (one
    /// Newton step from the estimate, without the model's error), or None.
    #[getter]
    fn predicted<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyAny>> {
        self.predicted.map(|p| arrays::vector(py, p.to_vec()))
    }
    /// Always true: a tick that does not converge raises `ConvergenceError`.
    #[getter]
    fn converged(&self) -> bool {
        true
    }
    fn __repr__(&self) -> String {
        let s = self.state;
        format!(
            "Estimate(state=[{}, {}, {}, {}], data_rank={}, iterations={})",
            s[0], s[1], s[2], s[3], self.data_rank, self.iterations
        )
    }
}

/// A state estimator for a model: one call per tick. Each tick solves for
/// the state, the actuators' pressures (given ones are measurements, unknown
/// ones are estimated from the sensors) and the model's error; the estimate
/// carries to the next tick as its prior (`tracking`), faulty sensors are
/// left out by innovation tests, and the sensors' strain memory moves.
///
/// Keyword arguments (None, the default: the model's value, from its
/// `[estimator]` section (`Model.estimator`), else the Rust default; see
/// `settings`):
/// `sensor_noise` (m, std of a sensor length), `model_error` (4 values, the
/// stationary std of the model's error `e = q - g(q, p)`: 1/m, 1/m, -,
/// rad), `model_error_ticks` (its correlation time, ticks),
/// `model_error_pressure` (its correlation length in pressure, Pa),
/// `pressure_noise` (Pa, std of a given pressure), `pressure_walk` (Pa per
/// tick, random walk of unknown pressures), `tracking` (False: every tick
/// starts cold), `fault_window` (ticks, 1 to 16), `fault_chi2` (window sum
/// of `z^2` above which a sensor is faulty), `drift_chi2` (the same over
/// the last 16 ticks: a persistent bias), `readmit_chi2` (below which it
/// is taken back), `consistency_limit` (mean `z^2` up to which the model
/// fits), `exact_model_switch` (probability per tick, in [0, 0.5], that the
/// model switches between exact and in error in the test of whether it is
/// exact; 0 turns the test off; see `Estimate.exact_model_probability`),
/// `loss` ('huber', 'cauchy' or 'linear') and `loss_scale` (in units
/// of `sensor_noise`). A bad value is a `ValueError` naming the field.
#[pyclass(module = "softskin._softskin")]
pub struct Estimator {
    inner: estimate::Estimator,
    n_sensors: usize,
    n_actuators: usize,
}

struct Tick {
    lengths: Vec<f64>,
    valid: Option<Vec<bool>>,
    pressures: Option<Vec<f64>>,
}

fn run(est: &mut estimate::Estimator, t: &Tick) -> Result<estimate::Estimate, EstimateError> {
    est.estimate(&Measurement {
        lengths: &t.lengths,
        valid: t.valid.as_deref(),
        pressures: t.pressures.as_deref(),
    })
}

fn valid_of(v: Option<&Bound<'_, PyAny>>, n: usize) -> PyResult<Option<Vec<bool>>> {
    match v {
        Some(v) if !v.is_none() => {
            let (shape, data) = flags(v, "valid")?;
            if shape != [n] {
                return Err(PyValueError::new_err(format!(
                    "valid: expected shape ({n},), got {shape:?}"
                )));
            }
            Ok(Some(data))
        }
        _ => Ok(None),
    }
}

#[pymethods]
impl Estimator {
    #[new]
    #[pyo3(signature = (
        model, *, sensor_noise=None, model_error=None, model_error_ticks=None,
        model_error_pressure=None, pressure_noise=None, pressure_walk=None,
        tracking=None, fault_window=None, fault_chi2=None, drift_chi2=None, readmit_chi2=None,
        consistency_limit=None, exact_model_switch=None, loss=None, loss_scale=None
    ))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        model: &Model,
        sensor_noise: Option<f64>,
        model_error: Option<Vec<f64>>,
        model_error_ticks: Option<f64>,
        model_error_pressure: Option<f64>,
        pressure_noise: Option<f64>,
        pressure_walk: Option<f64>,
        tracking: Option<bool>,
        fault_window: Option<i64>,
        fault_chi2: Option<f64>,
        drift_chi2: Option<f64>,
        readmit_chi2: Option<f64>,
        consistency_limit: Option<f64>,
        exact_model_switch: Option<f64>,
        loss: Option<&str>,
        loss_scale: Option<f64>,
    ) -> PyResult<Self> {
        let s = Keywords {
            sensor_noise,
            model_error,
            model_error_ticks,
            model_error_pressure,
            pressure_noise,
            pressure_walk,
            tracking,
            fault_window,
            fault_chi2,
            drift_chi2,
            readmit_chi2,
            consistency_limit,
            exact_model_switch,
            loss,
            loss_scale,
        }
        .settings(model.file.estimator_settings())?;
        let inner = estimate::Estimator::new(model.seg, s).map_err(errors::estimate)?;
        Ok(Self {
            inner,
            n_sensors: model.seg.n_sensors(),
            n_actuators: model.seg.n_actuators(),
        })
    }

    /// The settings in use, as a dict of the keyword arguments (the
    /// model's `[estimator]` section, else the Rust defaults, filled in).
    #[getter]
    fn settings<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        settings_dict(py, self.inner.settings())
    }

    /// Estimates the state from measured sensor `lengths` (m,
    /// `(n_sensors,)`), with `valid` flags (bool, default all) and the
    /// actuator `pressures` (Pa) when known (None: estimated too, see
    /// `Estimate.pressures`). Raises `ConvergenceError` when the solve does
    /// not converge (the estimator keeps its previous estimate then).
    #[pyo3(signature = (lengths, valid=None, pressures=None))]
    fn estimate(
        &mut self,
        py: Python<'_>,
        lengths: &Bound<'_, PyAny>,
        valid: Option<&Bound<'_, PyAny>>,
        pressures: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Estimate> {
        let tick = Tick {
            lengths: reals(lengths, "lengths")?.vector(self.n_sensors)?,
            valid: valid_of(valid, self.n_sensors)?,
            pressures: match pressures {
                Some(p) if !p.is_none() => Some(reals(p, "pressures")?.vector(self.n_actuators)?),
                _ => None,
            },
        };
        let inner = &mut self.inner;
        let e = py.detach(|| run(inner, &tick)).map_err(errors::estimate)?;
        Ok(Estimate::new(&e, self.n_actuators))
    }

    /// Forgets the previous estimate and the fault tests' windows (the next
    /// tick is a cold start); the sensors' strain memory is kept.
    fn reset(&mut self) {
        self.inner.reset();
    }

    /// The previous estimate's state, or None.
    #[getter]
    fn last_state<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyAny>> {
        self.inner
            .last()
            .map(|(s, _)| arrays::vector(py, s.to_array().to_vec()))
    }
}

/// Estimates a sequence of ticks: `lengths` `(N, n_sensors)`, optional
/// `pressures` `(N, n_actuators)` and `valid` `(N, n_sensors)` ->
/// states `(N, 4)` and covariances `(N, 4, 4)`, and with
/// `return_pressures=True` also the estimated pressures `(N, n_actuators)`
/// (Pa), in Rust with the GIL released. The ticks form one time series
/// (each estimate is the next one's prior, unless `tracking=False`); a tick
/// that does not converge is NaN and the next starts cold. The settings are
/// the `Estimator`'s keywords (None: the model's `[estimator]` section,
/// else the Rust default).
#[pyfunction]
#[pyo3(signature = (
    model, lengths, pressures=None, valid=None, *, sensor_noise=None,
    model_error=None, model_error_ticks=None, model_error_pressure=None,
    pressure_noise=None, pressure_walk=None, tracking=None, fault_window=None,
    fault_chi2=None, drift_chi2=None, readmit_chi2=None, consistency_limit=None,
    exact_model_switch=None, loss=None, loss_scale=None, return_pressures=false
))]
#[allow(clippy::too_many_arguments)]
pub fn estimate_batch<'py>(
    py: Python<'py>,
    model: &Model,
    lengths: &Bound<'py, PyAny>,
    pressures: Option<&Bound<'py, PyAny>>,
    valid: Option<&Bound<'py, PyAny>>,
    sensor_noise: Option<f64>,
    model_error: Option<Vec<f64>>,
    model_error_ticks: Option<f64>,
    model_error_pressure: Option<f64>,
    pressure_noise: Option<f64>,
    pressure_walk: Option<f64>,
    tracking: Option<bool>,
    fault_window: Option<i64>,
    fault_chi2: Option<f64>,
    drift_chi2: Option<f64>,
    readmit_chi2: Option<f64>,
    consistency_limit: Option<f64>,
    exact_model_switch: Option<f64>,
    loss: Option<&str>,
    loss_scale: Option<f64>,
    return_pressures: bool,
) -> PyResult<Bound<'py, PyTuple>> {
    let seg = model.seg;
    let (ns, na) = (seg.n_sensors(), seg.n_actuators());
    let s = Keywords {
        sensor_noise,
        model_error,
        model_error_ticks,
        model_error_pressure,
        pressure_noise,
        pressure_walk,
        tracking,
        fault_window,
        fault_chi2,
        drift_chi2,
        readmit_chi2,
        consistency_limit,
        exact_model_switch,
        loss,
        loss_scale,
    }
    .settings(model.file.estimator_settings())?;
    let (l, n) = reals(lengths, "lengths")?.matrix(ns)?;
    let p = match pressures {
        Some(p) if !p.is_none() => {
            let (p, m) = reals(p, "pressures")?.matrix(na)?;
            if m != n {
                return Err(PyValueError::new_err(format!(
                    "pressures: expected {n} rows (one per row of lengths), got {m}"
                )));
            }
            Some(p)
        }
        _ => None,
    };
    let v = match valid {
        Some(v) if !v.is_none() => {
            let (shape, data) = flags(v, "valid")?;
            if shape != [n, ns] {
                return Err(PyValueError::new_err(format!(
                    "valid: expected shape ({n}, {ns}), got {shape:?}"
                )));
            }
            Some(data)
        }
        _ => None,
    };
    let mut est = estimate::Estimator::new(seg, s).map_err(errors::estimate)?;
    let mut q = sizes::buffer("lengths (the states out)", sizes::product("lengths", n, 4)?)?;
    let mut c = sizes::buffer(
        "lengths (the covariances out)",
        sizes::product("lengths", n, 16)?,
    )?;
    let mut pr = if return_pressures {
        sizes::buffer(
            "lengths (the pressures out)",
            sizes::product("lengths", n, na)?,
        )?
    } else {
        Vec::new()
    };
    let out = py.detach(move || {
        for i in 0..n {
            let tick = Tick {
                lengths: l[ns * i..ns * (i + 1)].to_vec(),
                valid: v.as_ref().map(|v| v[ns * i..ns * (i + 1)].to_vec()),
                pressures: p.as_ref().map(|p| p[na * i..na * (i + 1)].to_vec()),
            };
            match run(&mut est, &tick) {
                Ok(e) => {
                    q.extend_from_slice(&e.state.to_array());
                    c.extend_from_slice(&row_major(&e.covariance));
                    if return_pressures {
                        pr.extend_from_slice(&e.pressures[..na]);
                    }
                }
                Err(EstimateError::NotConverged { .. }) => {
                    q.extend_from_slice(&[f64::NAN; 4]);
                    c.extend_from_slice(&[f64::NAN; 16]);
                    if return_pressures {
                        pr.extend(std::iter::repeat_n(f64::NAN, na));
                    }
                    est.reset();
                }
                Err(e) => return Err((i, e)),
            }
        }
        Ok((q, c, pr))
    });
    match out {
        Ok((q, c, pr)) => {
            let q = arrays::array(py, &[n, 4], q)?;
            let c = arrays::array(py, &[n, 4, 4], c)?;
            if return_pressures {
                PyTuple::new(py, [q, c, arrays::array(py, &[n, na], pr)?])
            } else {
                PyTuple::new(py, [q, c])
            }
        }
        Err((i, e)) => Err(PyValueError::new_err(format!("row {i}: {e}"))),
    }
}

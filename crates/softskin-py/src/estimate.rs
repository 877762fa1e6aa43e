//! `softskin.Estimator`, `softskin.Estimate`, `softskin.estimate_batch`:
//! sensor lengths (and, where known, pressures) -> states.

use crate::arrays::{self, flags, reals};
use crate::errors;
use crate::model::Model;
use crate::sizes;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use softskin_core::estimate::{self, EstimateError, Measurement, Settings};
use softskin_core::solver::Loss;

const DEFAULT_PROCESS_NOISE: [f64; 4] = [2.0, 2.0, 0.01, 0.05];
const DEFAULT_MECHANICS_PRIOR: [f64; 4] = [1.0, 1.0, 0.01, 0.05];

fn four(v: Option<Vec<f64>>, name: &str) -> PyResult<Option<[f64; 4]>> {
    match v {
        None => Ok(None),
        Some(v) => <[f64; 4]>::try_from(v.as_slice()).map(Some).map_err(|_| {
            PyValueError::new_err(format!("{name}: expected 4 values, got {}", v.len()))
        }),
    }
}

/// The estimator's settings from keyword arguments (the Rust defaults
/// where none is given).
fn settings(
    sensor_noise: f64,
    process_noise: Option<Vec<f64>>,
    mechanics_prior: Option<Vec<f64>>,
    loss: &str,
    loss_scale: f64,
) -> PyResult<Settings> {
    let loss = match loss {
        "huber" => Loss::Huber(loss_scale),
        "cauchy" => Loss::Cauchy(loss_scale),
        "linear" | "none" => Loss::Trivial,
        _ => {
            return Err(PyValueError::new_err(format!(
                "loss: expected 'huber', 'cauchy' or 'linear', got {loss:?}"
            )))
        }
    };
    Ok(Settings {
        sensor_noise,
        loss,
        process_noise: four(process_noise, "process_noise")?,
        mechanics_prior: four(mechanics_prior, "mechanics_prior")?,
        ..Settings::default()
    })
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
    residuals: Vec<f64>,
    weights: Vec<f64>,
    modelled_lengths: Vec<f64>,
    flagged: Vec<bool>,
    predicted: Option<[f64; 4]>,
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

impl Estimate {
    fn new(e: &estimate::Estimate) -> Self {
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
            residuals: e.residuals[..n].to_vec(),
            weights: e.weights[..n].to_vec(),
            modelled_lengths: e.modelled_lengths[..n].to_vec(),
            flagged: (0..n).map(|j| e.is_flagged(j)).collect(),
            predicted: e.predicted.map(|s| s.to_array()),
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
    /// Measured minus modelled length per sensor (m); NaN where missing.
    #[getter]
    fn residuals<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        arrays::vector(py, self.residuals.clone())
    }
    /// Final robust weight per sensor (1 for an inlier, 0 where missing).
    #[getter]
    fn weights<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        arrays::vector(py, self.weights.clone())
    }
    /// Modelled sensor lengths at the estimate (m).
    #[getter]
    fn modelled_lengths<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        arrays::vector(py, self.modelled_lengths.clone())
    }
    /// Per sensor: down-weighted as unresponsive or faulty.
    #[getter]
    fn flagged<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        arrays::bools(py, self.flagged.clone())
    }
    /// The mechanics prediction used as prior, if the pressures were given.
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

/// A state estimator for a model: one call per tick; each estimate is the
/// prior of the next (random walk), and the sensors' strain memory moves.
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
        model, *, sensor_noise=1e-4,
        process_noise=Some(DEFAULT_PROCESS_NOISE.to_vec()),
        mechanics_prior=Some(DEFAULT_MECHANICS_PRIOR.to_vec()),
        loss="huber", loss_scale=3.0
    ))]
    fn new(
        model: &Model,
        sensor_noise: f64,
        process_noise: Option<Vec<f64>>,
        mechanics_prior: Option<Vec<f64>>,
        loss: &str,
        loss_scale: f64,
    ) -> PyResult<Self> {
        let s = settings(
            sensor_noise,
            process_noise,
            mechanics_prior,
            loss,
            loss_scale,
        )?;
        let inner = estimate::Estimator::new(model.seg, s).map_err(errors::estimate)?;
        Ok(Self {
            inner,
            n_sensors: model.seg.n_sensors(),
            n_actuators: model.seg.n_actuators(),
        })
    }

    /// Estimates the state from measured sensor `lengths` (m,
    /// `(n_sensors,)`), with `valid` flags (bool, default all) and the
    /// actuator `pressures` (Pa) when known. Raises `ConvergenceError` when
    /// the solve does not converge (the estimator keeps its previous
    /// estimate then).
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
        Ok(Estimate::new(&e))
    }

    /// Forgets the previous estimate (the next tick is a cold start); the
    /// sensors' strain memory is kept.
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
/// states `(N, 4)` and covariances `(N, 4, 4)`, in Rust with the GIL
/// released. The ticks form one time series (each estimate is the next
/// one's prior); a tick that does not converge is NaN and the next starts
/// cold. The settings are the `Estimator`'s keywords.
#[pyfunction]
#[pyo3(signature = (
    model, lengths, pressures=None, valid=None, *, sensor_noise=1e-4,
    process_noise=Some(DEFAULT_PROCESS_NOISE.to_vec()),
    mechanics_prior=Some(DEFAULT_MECHANICS_PRIOR.to_vec()),
    loss="huber", loss_scale=3.0
))]
#[allow(clippy::too_many_arguments)]
pub fn estimate_batch<'py>(
    py: Python<'py>,
    model: &Model,
    lengths: &Bound<'py, PyAny>,
    pressures: Option<&Bound<'py, PyAny>>,
    valid: Option<&Bound<'py, PyAny>>,
    sensor_noise: f64,
    process_noise: Option<Vec<f64>>,
    mechanics_prior: Option<Vec<f64>>,
    loss: &str,
    loss_scale: f64,
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
    let seg = model.seg;
    let (ns, na) = (seg.n_sensors(), seg.n_actuators());
    let s = settings(
        sensor_noise,
        process_noise,
        mechanics_prior,
        loss,
        loss_scale,
    )?;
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
                }
                Err(EstimateError::NotConverged { .. }) => {
                    q.extend_from_slice(&[f64::NAN; 4]);
                    c.extend_from_slice(&[f64::NAN; 16]);
                    est.reset();
                }
                Err(e) => return Err((i, e)),
            }
        }
        Ok((q, c))
    });
    match out {
        Ok((q, c)) => Ok((
            arrays::array(py, &[n, 4], q)?,
            arrays::array(py, &[n, 4, 4], c)?,
        )),
        Err((i, e)) => Err(PyValueError::new_err(format!("row {i}: {e}"))),
    }
}

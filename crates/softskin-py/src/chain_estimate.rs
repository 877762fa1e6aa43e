//! `softskin.ChainEstimator`: the chain's state estimator (issue 21,
//! `softskin_core::chain_estimate`): every segment's state, and where they
//! are not given the actuators' pressures, from every segment's sensor
//! lengths, tick by tick (each estimate the next tick's prior).

use crate::arrays;
use crate::chain::{flags_per_segment, per_segment, Chain};
use crate::errors;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use softskin_core::chain_estimate::{
    self as core, ChainEstimateError, ChainEstimatorSettings, ChainMeasurement,
};

/// The chain's estimator (docs/chains.md, "The estimator").
#[pyclass(module = "softskin._softskin")]
pub struct ChainEstimator {
    inner: core::ChainEstimator,
    n_sensors: Vec<usize>,
    n_actuators: Vec<usize>,
}

fn estimate_error(e: ChainEstimateError) -> PyErr {
    match e {
        ChainEstimateError::NotConverged { .. } => errors::ConvergenceError::new_err(e.to_string()),
        e => PyValueError::new_err(e.to_string()),
    }
}

/// Four values of a keyword (state units per component), or the default.
fn four(v: Option<Vec<f64>>, default: [f64; 4], name: &str) -> PyResult<[f64; 4]> {
    match v {
        None => Ok(default),
        Some(v) => v.as_slice().try_into().map_err(|_| {
            PyValueError::new_err(format!(
                "{name}: expected 4 values (kx, ky, lambda, alpha_max), got {}",
                v.len()
            ))
        }),
    }
}

#[pymethods]
impl ChainEstimator {
    /// An estimator for `chain`. Keywords (None: the Rust default):
    /// `sensor_noise` (m, a sensor length's standard deviation),
    /// `model_noise` (4 values: the model error's spread per state
    /// component, 1/m, 1/m, -, rad), `process_noise` (4 values per tick: the
    /// states' random walk about the model's motion), `pressure_walk` (Pa
    /// per tick, the unknown pressures' random walk), `pressure_noise` (Pa,
    /// a measured pressure's standard deviation, in the exact-model test),
    /// `exact_model_switch` (probability per tick, in [0, 0.5], that the
    /// model switches between exact and in error in the test of whether it
    /// is exact; 0 turns the test off; see the tick's
    /// `exact_model_probability`), and the sensor fault test's
    /// `fault_window` (ticks, 1 to 16), `fault_chi2` and `readmit_chi2`
    /// (see the tick's `sensor_status`). A bad value is a `ValueError` naming the
    /// field.
    #[new]
    #[pyo3(signature = (chain, *, sensor_noise=None, model_noise=None, process_noise=None, pressure_walk=None, pressure_noise=None, exact_model_switch=None, fault_window=None, fault_chi2=None, readmit_chi2=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        chain: PyRef<'_, Chain>,
        sensor_noise: Option<f64>,
        model_noise: Option<Vec<f64>>,
        process_noise: Option<Vec<f64>>,
        pressure_walk: Option<f64>,
        pressure_noise: Option<f64>,
        exact_model_switch: Option<f64>,
        fault_window: Option<usize>,
        fault_chi2: Option<f64>,
        readmit_chi2: Option<f64>,
    ) -> PyResult<Self> {
        let d = ChainEstimatorSettings::default();
        let settings = ChainEstimatorSettings {
            sensor_noise: sensor_noise.unwrap_or(d.sensor_noise),
            model_noise: four(model_noise, d.model_noise, "model_noise")?,
            process_noise: four(process_noise, d.process_noise, "process_noise")?,
            pressure_walk: pressure_walk.unwrap_or(d.pressure_walk),
            pressure_noise: pressure_noise.unwrap_or(d.pressure_noise),
            exact_model_switch: exact_model_switch.unwrap_or(d.exact_model_switch),
            fault_window: fault_window.unwrap_or(d.fault_window),
            fault_chi2: fault_chi2.unwrap_or(d.fault_chi2),
            readmit_chi2: readmit_chi2.unwrap_or(d.readmit_chi2),
            ..d
        };
        let c = chain.model.chain;
        let inner = core::ChainEstimator::new(c, settings).map_err(estimate_error)?;
        Ok(Self {
            inner,
            n_sensors: c.links().iter().map(|l| l.segment.n_sensors()).collect(),
            n_actuators: c.links().iter().map(|l| l.segment.n_actuators()).collect(),
        })
    }

    /// The settings in use: `sensor_noise`, `model_noise`, `process_noise`,
    /// `pressure_walk`, `pressure_noise`, `exact_model_switch`,
    /// `fault_window`, `fault_chi2`, `readmit_chi2`.
    #[getter]
    fn settings<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = self.inner.settings();
        let d = PyDict::new(py);
        d.set_item("sensor_noise", s.sensor_noise)?;
        d.set_item("model_noise", s.model_noise.to_vec())?;
        d.set_item("process_noise", s.process_noise.to_vec())?;
        d.set_item("pressure_walk", s.pressure_walk)?;
        d.set_item("pressure_noise", s.pressure_noise)?;
        d.set_item("exact_model_switch", s.exact_model_switch)?;
        d.set_item("fault_window", s.fault_window)?;
        d.set_item("fault_chi2", s.fault_chi2)?;
        d.set_item("readmit_chi2", s.readmit_chi2)?;
        Ok(d)
    }

    /// One tick: the sensor `lengths` (m; one array per segment, or one
    /// flat array of every segment's sensors in order), with `valid` flags
    /// (the same shapes, bool; default all) and the actuators' `pressures`
    /// (Pa, the same forms) when known (None: estimated too). Returns a
    /// dict: `states` `(n_segments, 4)` (kx 1/m, ky 1/m, lambda, alpha_max
    /// rad), `std` `(n_segments, 4)` and `covariance` `(4 n, 4 n)` (state
    /// units), `pressures` and `pressure_std` (one array per segment, Pa;
    /// the measured ones held, std 0), `residuals` (one array per segment,
    /// m: measured minus modelled), `sensor_chi2` and `sensor_rows` (the
    /// squared residuals in units of the sensor noise, summed over the
    /// valid sensors: far above `sensor_rows` where a reading fits no
    /// state), `model_error` `(n_segments, 4)`, `exact_model_probability`
    /// (the probability that the model is exact; `states`, `std`,
    /// `covariance` and the estimated pressures are the mixture of the
    /// exact model's posterior, this weight, and the filter's; 0 on a cold
    /// tick or with the test off) and `exact_model_misfit` (the readings'
    /// chi-square per sensor row against the exact model's prediction,
    /// about 1 where it is exact; NaN where not tested), `sensor_status` (one list
    /// per segment, per sensor `"used"`, `"missing"`, or left out by the
    /// fault test as `"faulty"` or `"stuck"`), and
    /// the solve's `status`, `iterations`, `evaluations`, `initial_cost`,
    /// `final_cost`, `cold`. A tick that does not converge raises
    /// `ConvergenceError` (and is not the next tick's prior); a bad input
    /// `ValueError`.
    #[pyo3(signature = (lengths, pressures=None, valid=None))]
    fn estimate<'py>(
        &mut self,
        py: Python<'py>,
        lengths: &Bound<'py, PyAny>,
        pressures: Option<&Bound<'py, PyAny>>,
        valid: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let lengths = per_segment(lengths, &self.n_sensors, "lengths")?;
        let pressures = match pressures {
            Some(p) if !p.is_none() => Some(per_segment(p, &self.n_actuators, "pressures")?),
            _ => None,
        };
        let valid = match valid {
            Some(v) if !v.is_none() => Some(flags_per_segment(v, &self.n_sensors, "valid")?),
            _ => None,
        };
        let l: Vec<&[f64]> = lengths.iter().map(|v| &v[..]).collect();
        let p: Option<Vec<&[f64]>> = pressures
            .as_ref()
            .map(|p| p.iter().map(|v| &v[..]).collect());
        let v: Option<Vec<&[bool]>> = valid.as_ref().map(|v| v.iter().map(|x| &x[..]).collect());
        let inner = &mut self.inner;
        let e = py
            .detach(|| {
                inner.estimate(&ChainMeasurement {
                    lengths: &l,
                    valid: v.as_deref(),
                    pressures: p.as_deref(),
                })
            })
            .map_err(estimate_error)?;
        let n = e.n;
        let d = PyDict::new(py);
        let states: Vec<f64> = e.states().iter().flat_map(|q| q.to_array()).collect();
        d.set_item("states", arrays::array(py, &[n, 4], states)?)?;
        let std: Vec<f64> = (0..n).flat_map(|i| e.state_std(i)).collect();
        d.set_item("std", arrays::array(py, &[n, 4], std)?)?;
        let m = 4 * n;
        let cov: Vec<f64> = (0..m)
            .flat_map(|r| (0..m).map(move |c| (r, c)))
            .map(|(r, c)| e.covariance[(r, c)])
            .collect();
        d.set_item("covariance", arrays::array(py, &[m, m], cov)?)?;
        let rows = |v: &[[f64; softskin_core::segment::MAX_PATHS]], counts: &[usize]| {
            (0..n)
                .map(|i| arrays::vector(py, v[i][..counts[i]].to_vec()))
                .collect::<Vec<_>>()
        };
        d.set_item("pressures", rows(&e.pressures, &self.n_actuators))?;
        d.set_item("pressure_std", rows(&e.pressure_std, &self.n_actuators))?;
        d.set_item("residuals", rows(&e.residuals, &self.n_sensors))?;
        d.set_item("sensor_chi2", e.sensor_chi2)?;
        d.set_item("sensor_rows", e.sensor_rows)?;
        let me: Vec<f64> = e.model_error[..n].iter().flatten().copied().collect();
        d.set_item("model_error", arrays::array(py, &[n, 4], me)?)?;
        d.set_item("exact_model_probability", e.exact_model_probability)?;
        d.set_item("exact_model_misfit", e.exact_model_misfit)?;
        let status: Vec<Vec<&'static str>> = (0..n)
            .map(|i| {
                e.status[i][..self.n_sensors[i]]
                    .iter()
                    .map(|s| crate::estimate::status_name(*s))
                    .collect()
            })
            .collect();
        d.set_item("sensor_status", status)?;
        let r = &e.report;
        d.set_item("status", format!("{:?}", r.status))?;
        d.set_item("iterations", r.iterations)?;
        d.set_item("evaluations", r.evaluations)?;
        d.set_item("initial_cost", r.initial_cost)?;
        d.set_item("final_cost", r.final_cost)?;
        d.set_item("cold", r.cold)?;
        Ok(d)
    }

    /// Forgets the previous estimate (the next tick is cold); the sensors'
    /// memory is kept.
    fn reset(&mut self) {
        self.inner.reset();
    }

    fn __repr__(&self) -> String {
        format!(
            "ChainEstimator({} segments, {} sensors)",
            self.n_sensors.len(),
            self.n_sensors.iter().sum::<usize>()
        )
    }
}

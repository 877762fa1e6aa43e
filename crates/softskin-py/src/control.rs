//! `softskin.Controller` and `softskin.Command`: a desired state -> the
//! pressures in `[0, P_max]` whose equilibrium comes closest to it.

use crate::arrays::{self, reals};
use crate::errors;
use crate::model::{state_of, Model};
use crate::sizes;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use softskin_core::control::{self, ControlSettings, Target};

/// The controller's answer.
#[pyclass(module = "softskin._softskin", frozen)]
pub struct Command {
    pressures: Vec<f64>,
    state: [f64; 4],
    #[pyo3(get)]
    error: f64,
    #[pyo3(get)]
    reachable: bool,
    at_bounds: Vec<bool>,
    #[pyo3(get)]
    status: String,
    #[pyo3(get)]
    iterations: u32,
}

impl Command {
    fn new(c: &control::Command) -> Self {
        Command {
            pressures: c.pressures().to_vec(),
            state: c.state.to_array(),
            error: c.error,
            reachable: c.reachable,
            at_bounds: (0..c.n_actuators)
                .map(|i| c.at_bounds & (1 << i) != 0)
                .collect(),
            status: format!("{:?}", c.report.status),
            iterations: c.report.iterations,
        }
    }
}

#[pymethods]
impl Command {
    /// Pressures (Pa), one per actuator.
    #[getter]
    fn pressures<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        arrays::vector(py, self.pressures.clone())
    }
    /// The equilibrium state these pressures produce.
    #[getter]
    fn state<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        arrays::vector(py, self.state.to_vec())
    }
    /// Per actuator: the pressure sits on a bound (0 or `P_max`).
    #[getter]
    fn at_bounds<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        arrays::bools(py, self.at_bounds.clone())
    }
    fn __repr__(&self) -> String {
        format!(
            "Command(pressures={:?}, reachable={}, error={:.3e})",
            self.pressures,
            if self.reachable { "True" } else { "False" },
            self.error
        )
    }
}

/// A feedforward controller for a model. Each call warm-starts from the
/// previous command.
#[pyclass(module = "softskin._softskin")]
pub struct Controller {
    inner: control::Controller,
    n_actuators: usize,
}

fn target_of(t: &Bound<'_, PyAny>, w: Option<&Bound<'_, PyAny>>) -> PyResult<Target> {
    let state = state_of(&reals(t, "target")?.vector(4)?);
    let weights = match w {
        Some(w) if !w.is_none() => {
            let v = reals(w, "weights")?.vector(4)?;
            [v[0], v[1], v[2], v[3]]
        }
        _ => [1.0; 4],
    };
    Ok(Target { state, weights })
}

#[pymethods]
impl Controller {
    #[new]
    #[pyo3(signature = (model, *, regularization=0.0, reach_tolerance=1e-8))]
    fn new(model: &Model, regularization: f64, reach_tolerance: f64) -> PyResult<Self> {
        let s = ControlSettings {
            regularization,
            reach_tolerance,
            ..ControlSettings::default()
        };
        let inner = control::Controller::new(model.seg, s).map_err(errors::control)?;
        Ok(Self {
            inner,
            n_actuators: model.seg.n_actuators(),
        })
    }

    /// The pressures whose equilibrium comes closest to the state `target`
    /// `(4,)`, components weighted by `weights` (inverse state units;
    /// default ones; 0 = don't care, e.g. `[1, 1, 0, 0]` for the curvature
    /// only).
    #[pyo3(signature = (target, weights=None))]
    fn solve(
        &mut self,
        py: Python<'_>,
        target: &Bound<'_, PyAny>,
        weights: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Command> {
        let t = target_of(target, weights)?;
        let inner = &mut self.inner;
        let c = py.detach(|| inner.solve(&t)).map_err(errors::control)?;
        Ok(Command::new(&c))
    }

    /// `solve` along a trace of targets `(N, 4)` (each call warm from the
    /// previous) -> pressures `(N, n_actuators)`, states `(N, 4)`,
    /// reachable `(N,)`; a target that fails is NaN / False.
    #[pyo3(signature = (targets, weights=None))]
    fn solve_batch<'py>(
        &mut self,
        py: Python<'py>,
        targets: &Bound<'py, PyAny>,
        weights: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>, Bound<'py, PyAny>)> {
        let (t, n) = reals(targets, "targets")?.matrix(4)?;
        let w = match weights {
            Some(w) if !w.is_none() => {
                let v = reals(w, "weights")?.vector(4)?;
                [v[0], v[1], v[2], v[3]]
            }
            _ => [1.0; 4],
        };
        let na = self.n_actuators;
        let inner = &mut self.inner;
        let mut p = sizes::buffer(
            "targets (the pressures out)",
            sizes::product("targets", n, na)?,
        )?;
        let mut q = sizes::buffer("targets (the states out)", sizes::product("targets", n, 4)?)?;
        let mut ok = sizes::buffer("targets (the flags out)", n)?;
        let out = py.detach(move || {
            for i in 0..n {
                let target = Target {
                    state: state_of(&t[4 * i..4 * i + 4]),
                    weights: w,
                };
                match inner.solve(&target) {
                    Ok(c) => {
                        p.extend_from_slice(c.pressures());
                        q.extend_from_slice(&c.state.to_array());
                        ok.push(c.reachable);
                    }
                    Err(control::ControlError::Target(m)) => return Err((i, m)),
                    Err(_) => {
                        p.extend(std::iter::repeat_n(f64::NAN, na));
                        q.extend_from_slice(&[f64::NAN; 4]);
                        ok.push(false);
                        inner.reset();
                    }
                }
            }
            Ok((p, q, ok))
        });
        match out {
            Ok((p, q, ok)) => Ok((
                arrays::array(py, &[n, na], p)?,
                arrays::array(py, &[n, 4], q)?,
                arrays::bools(py, ok),
            )),
            Err((i, m)) => Err(PyValueError::new_err(format!("targets[{i}]: {m}"))),
        }
    }

    /// Forgets the previous command (the next call is a cold start).
    fn reset(&mut self) {
        self.inner.reset();
    }
}

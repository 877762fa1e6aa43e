//! `softskin.ChainController`: the chain's feedforward controller (issue
//! 21, `softskin_core::chain_control`): the pressures of every segment that
//! put the tip at a position or one segment's state at a target; it keeps
//! its last command as the next call's start.

use crate::arrays::{self, reals};
use crate::chain::Chain;
use crate::errors;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use softskin_core::chain_control::{self as core, ChainControlError, ChainGoal};
use softskin_core::control::Target;

/// The chain's controller (docs/chains.md). Made once per chain (it builds
/// a table of 64 equilibria, some milliseconds); `solve` starts from its
/// last command.
#[pyclass(module = "softskin._softskin")]
pub struct ChainController {
    inner: core::ChainController,
    n_actuators: Vec<usize>,
}

fn control_error(e: ChainControlError) -> PyErr {
    match e {
        ChainControlError::NotConverged { .. } => errors::ConvergenceError::new_err(e.to_string()),
        e => PyValueError::new_err(e.to_string()),
    }
}

#[pymethods]
impl ChainController {
    /// A controller for `chain` (default settings: 8 restarts, reached at
    /// a weighted error of 1e-9).
    #[new]
    fn new(chain: PyRef<'_, Chain>) -> PyResult<Self> {
        let c = chain.model.chain;
        let inner = core::ChainController::new(c, core::ChainControlSettings::default())
            .map_err(control_error)?;
        let n_actuators = c.links().iter().map(|l| l.segment.n_actuators()).collect();
        Ok(Self { inner, n_actuators })
    }

    /// The command for a goal: `tip` (m, the tip's position in the base
    /// frame), with `axis` (the direction the tip should point in, base
    /// frame, any length > 0) for the tip's pose, or `segment` (0-based)
    /// with its target `state` (kx 1/m, ky
    /// 1/m, lambda, alpha_max rad) and `weights` (inverse state units;
    /// default all 1). Returns a dict: `pressures` (one array per segment,
    /// Pa), `states` `(n_segments, 4)`, `tip_position` (m) and `tip_axis`
    /// (unit) of the equilibrium they give, `error` (the weighted error: a
    /// fraction of the arm's height for the tip, with the axis's error
    /// (about the angle, rad) in quadrature for a pose), `reachable`, `status`, `iterations`,
    /// `evaluations`, `starts`. A goal out of reach gives the closest state
    /// found with `reachable` False; no usable solve raises
    /// `ConvergenceError`; a bad goal `ValueError`.
    #[pyo3(signature = (tip=None, segment=None, state=None, weights=None, axis=None))]
    fn solve<'py>(
        &mut self,
        py: Python<'py>,
        tip: Option<&Bound<'py, PyAny>>,
        segment: Option<usize>,
        state: Option<&Bound<'py, PyAny>>,
        weights: Option<&Bound<'py, PyAny>>,
        axis: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let axis = axis.filter(|a| !a.is_none());
        let goal = match (tip, segment, state) {
            (Some(t), None, None) => {
                let v = reals(t, "tip")?.vector(3)?;
                let position = [v[0], v[1], v[2]];
                match axis {
                    Some(a) => {
                        let a = reals(a, "axis")?.vector(3)?;
                        ChainGoal::TipPose {
                            position,
                            axis: [a[0], a[1], a[2]],
                        }
                    }
                    None => ChainGoal::Tip { position },
                }
            }
            (None, Some(_), Some(_)) if axis.is_some() => {
                return Err(PyValueError::new_err(
                    "axis goes with tip=[x, y, z], not with a segment's state",
                ))
            }
            (None, Some(segment), Some(q)) => {
                let q = reals(q, "state")?.vector(4)?;
                let w = match weights {
                    Some(w) if !w.is_none() => reals(w, "weights")?.vector(4)?,
                    _ => vec![1.0; 4],
                };
                ChainGoal::Segment {
                    segment,
                    target: Target {
                        state: crate::model::state_of(&q),
                        weights: [w[0], w[1], w[2], w[3]],
                    },
                }
            }
            _ => {
                return Err(PyValueError::new_err(
                    "give tip=[x, y, z], or segment=i with state=[kx, ky, lambda, alpha_max]",
                ))
            }
        };
        let inner = &mut self.inner;
        let c = py.detach(|| inner.solve(&goal)).map_err(control_error)?;
        let chain = *self.inner.chain();
        let n = chain.len();
        let d = PyDict::new(py);
        let pressures: Vec<Bound<'py, PyAny>> = (0..n)
            .map(|i| arrays::vector(py, c.pressures[i][..self.n_actuators[i]].to_vec()))
            .collect();
        d.set_item("pressures", pressures)?;
        let states: Vec<f64> = c
            .equilibrium
            .states()
            .iter()
            .flat_map(|q| q.to_array())
            .collect();
        d.set_item("states", arrays::array(py, &[n, 4], states)?)?;
        let pose = chain.tip_pose(c.equilibrium.states());
        let (t, z) = (
            pose.translation.vector,
            pose.rotation * nalgebra::Vector3::z(),
        );
        d.set_item("tip_position", arrays::vector(py, vec![t.x, t.y, t.z]))?;
        d.set_item("tip_axis", arrays::vector(py, vec![z.x, z.y, z.z]))?;
        d.set_item("error", c.error)?;
        d.set_item("reachable", c.reachable)?;
        d.set_item("status", format!("{:?}", c.report.status))?;
        d.set_item("iterations", c.report.iterations)?;
        d.set_item("evaluations", c.report.evaluations)?;
        d.set_item("starts", c.starts)?;
        Ok(d)
    }

    /// Forgets the last command (the next call is cold).
    fn reset(&mut self) {
        self.inner.reset();
    }

    fn __repr__(&self) -> String {
        format!(
            "ChainController({} segments, {} actuators)",
            self.n_actuators.len(),
            self.n_actuators.iter().sum::<usize>()
        )
    }
}

//! `softskin.Chain`: an arm of several segments (issue 21), loaded from a
//! chain preset, a chain file, or a segment's model (a chain of one); its
//! mechanics as an `(n_segments, 4)` state and the tip pose.

use crate::arrays::{self, flags, reals};
use crate::errors;
use crate::sizes::{self, MAX_CENTERLINE_POINTS};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use softskin_core::chain::{ChainError, MAX_SEGMENTS};
use softskin_core::kinematics::centerline_points;
use softskin_core::mechanics::EquilibriumSettings;
use softskin_model::ChainModel;

/// An arm of 1 to 4 segments stacked end to end (docs/chains.md).
#[pyclass(module = "softskin._softskin", frozen)]
pub struct Chain {
    pub(crate) model: ChainModel,
}

#[pymethods]
impl Chain {
    /// A chain by chain preset name (`softskin.chain_presets()`), from a
    /// chain file (`[[segments]]`), or a segment's preset or model file as
    /// a chain of one.
    #[staticmethod]
    fn load(py: Python<'_>, name_or_path: &Bound<'_, PyAny>) -> PyResult<Self> {
        let os = py.import("os")?;
        let path: String = os.call_method1("fspath", (name_or_path,))?.extract()?;
        let model = softskin_model::load_chain(&path).map_err(errors::model)?;
        Ok(Self { model })
    }

    /// A chain from the text of a TOML chain file.
    #[staticmethod]
    fn from_toml(text: &str) -> PyResult<Self> {
        let model = softskin_model::ChainFile::from_toml_str(text).map_err(errors::model)?;
        Ok(Self { model })
    }

    /// The chain's name.
    #[getter]
    fn name(&self) -> String {
        self.model.file.name.clone()
    }

    /// Number of segments.
    #[getter]
    fn n_segments(&self) -> usize {
        self.model.chain.len()
    }

    /// The segments' model names, base first.
    #[getter]
    fn segment_names(&self) -> Vec<String> {
        self.model.models.iter().map(|m| m.name.clone()).collect()
    }

    /// Each segment's pressure limit `P_max` (Pa).
    #[getter]
    fn max_pressures(&self) -> Vec<f64> {
        self.model
            .chain
            .links()
            .iter()
            .map(|l| l.segment.max_pressure())
            .collect()
    }

    /// Actuators per segment.
    #[getter]
    fn n_actuators(&self) -> Vec<usize> {
        self.model
            .chain
            .links()
            .iter()
            .map(|l| l.segment.n_actuators())
            .collect()
    }

    /// `n` points of each segment's deformed centerline, from the base to
    /// the top of its cylinder, at `states` `(n_segments, 4)` (as
    /// `mechanics` returns them) -> `(n_segments, n, 3)` (m, in the chain's
    /// base frame: each segment's frame 0 placed on the top cap of the one
    /// below, `Chain::mount_pose`; kinematics.rs's `centerline_points`).
    /// `n` is at most `MAX_CENTERLINE_POINTS / 4` per segment: more is a
    /// `ValueError`, as are states of another shape.
    #[pyo3(signature = (states, n=21))]
    fn centerline<'py>(
        &self,
        py: Python<'py>,
        states: &Bound<'py, PyAny>,
        n: usize,
    ) -> PyResult<Bound<'py, PyAny>> {
        sizes::check_cap(
            "n",
            n,
            MAX_CENTERLINE_POINTS / MAX_SEGMENTS,
            std::mem::size_of::<[f64; 3]>() * MAX_SEGMENTS,
        )?;
        let chain = self.model.chain;
        let k = chain.len();
        let (data, rows) = reals(states, "states")?.matrix(4)?;
        if rows != k {
            return Err(PyValueError::new_err(format!(
                "states: expected shape ({k}, 4), got ({rows}, 4)"
            )));
        }
        let qs: Vec<_> = data.chunks(4).map(crate::model::state_of).collect();
        let mut pts = sizes::collect(
            "n",
            n,
            std::iter::repeat(nalgebra::Point3::new(0.0, 0.0, 0.0)),
        )?;
        let mut out = sizes::buffer("n", 3 * n * k)?;
        for (i, (link, q)) in chain.links().iter().zip(qs.iter()).enumerate() {
            centerline_points(&link.segment, q, &mut pts);
            let mount = chain.mount_pose(&qs, i);
            for p in &pts {
                let w = mount * p;
                out.extend_from_slice(&[w.x, w.y, w.z]);
            }
        }
        arrays::array(py, &[k, n, 3], out)
    }

    /// The chain's equilibrium under `pressures` (Pa): a sequence with one
    /// array per segment (its actuators), or one flat array of every
    /// segment's actuators in order. `warm`: states `(n_segments, 4)` to
    /// start from. Returns a dict: `states` `(n_segments, 4)` (kx 1/m, ky
    /// 1/m, lambda, alpha_max rad), `sensor_lengths` (one array per
    /// segment, m: what its sensors read there), `tip_position` (m) and
    /// `tip_orientation` (quaternion x, y, z, w) in the base frame,
    /// `converged`, `status`, `iterations`, `evaluations`, `residual`. A
    /// solve that does not converge raises `ConvergenceError`.
    #[pyo3(signature = (pressures, warm=None))]
    fn mechanics<'py>(
        &self,
        py: Python<'py>,
        pressures: &Bound<'py, PyAny>,
        warm: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let chain = self.model.chain;
        let n = chain.len();
        let counts = self.n_actuators();
        let per = per_segment(pressures, &counts, "pressures")?;
        for (i, (link, p)) in chain.links().iter().zip(per.iter()).enumerate() {
            link.segment
                .check_pressure_limits(p)
                .map_err(|e| PyValueError::new_err(format!("pressures of segment {i}: {e}")))?;
        }
        let warm = match warm {
            Some(w) if !w.is_none() => {
                let (data, rows) = reals(w, "warm")?.matrix(4)?;
                if rows != n {
                    return Err(PyValueError::new_err(format!(
                        "warm: expected shape ({n}, 4), got ({rows}, 4)"
                    )));
                }
                Some(
                    data.chunks(4)
                        .map(crate::model::state_of)
                        .collect::<Vec<_>>(),
                )
            }
            _ => None,
        };
        let memory = chain.initial_memory();
        let pr: Vec<&[f64]> = per.iter().map(|p| &p[..]).collect();
        let out = py.detach(|| {
            chain.solve(
                &pr,
                &memory[..n],
                warm.as_deref(),
                &EquilibriumSettings::default(),
            )
        });
        let eq = out.map_err(|e| match e {
            ChainError::NotConverged { .. } => errors::ConvergenceError::new_err(e.to_string()),
            e => PyValueError::new_err(e.to_string()),
        })?;
        let states: Vec<f64> = eq.states().iter().flat_map(|q| q.to_array()).collect();
        let tip = chain.tip_pose(eq.states());
        let (t, r) = (tip.translation.vector, tip.rotation);
        let d = PyDict::new(py);
        d.set_item("states", arrays::array(py, &[n, 4], states)?)?;
        let lengths: Vec<Bound<'py, PyAny>> = (0..n)
            .map(|i| {
                let mut l = [0.0; softskin_core::segment::MAX_PATHS];
                let k = eq.sensor_lengths(&chain, i, &mut l);
                arrays::vector(py, l[..k].to_vec())
            })
            .collect();
        d.set_item("sensor_lengths", lengths)?;
        d.set_item("tip_position", arrays::vector(py, vec![t.x, t.y, t.z]))?;
        d.set_item(
            "tip_orientation",
            arrays::vector(py, vec![r.i, r.j, r.k, r.w]),
        )?;
        d.set_item("converged", eq.report.converged())?;
        d.set_item("status", format!("{:?}", eq.report.status))?;
        d.set_item("iterations", eq.report.iterations)?;
        d.set_item("evaluations", eq.report.evaluations)?;
        d.set_item("residual", eq.report.residual)?;
        Ok(d)
    }

    fn __repr__(&self) -> String {
        format!(
            "Chain({:?}, {} segments: {})",
            self.model.file.name,
            self.model.chain.len(),
            self.segment_names().join(", ")
        )
    }
}

/// The chain presets' names.
#[pyfunction]
pub fn chain_presets() -> Vec<&'static str> {
    softskin_model::chain_preset_names().to_vec()
}

/// Per segment, the values of `obj`: one array per segment (segment `i`'s
/// of length `counts[i]`), or one flat array of every segment's values in
/// order. `name` names the argument in the errors.
pub(crate) fn per_segment(
    obj: &Bound<'_, PyAny>,
    counts: &[usize],
    name: &'static str,
) -> PyResult<Vec<Vec<f64>>> {
    let flat = |o: &Bound<'_, PyAny>| match reals(o, name) {
        Ok(r) if r.shape.len() == 1 => Some(r.vector(counts.iter().sum())),
        _ => None,
    };
    split_per_segment(obj, counts, name, flat, |o, c| reals(o, name)?.vector(c))
}

/// Per segment, the validity flags of `obj` (bool arrays, the forms of
/// [`per_segment`]).
pub(crate) fn flags_per_segment(
    obj: &Bound<'_, PyAny>,
    counts: &[usize],
    name: &'static str,
) -> PyResult<Vec<Vec<bool>>> {
    let total: usize = counts.iter().sum();
    let flat = |o: &Bound<'_, PyAny>| match flags(o, name) {
        Ok((shape, v)) if shape.len() == 1 && v.len() == total => Some(Ok(v)),
        _ => None,
    };
    let one = |o: &Bound<'_, PyAny>, c: usize| {
        let (_, v) = flags(o, name)?;
        if v.len() != c {
            return Err(PyValueError::new_err(format!(
                "{name}: expected {c} flags for a segment, got {}",
                v.len()
            )));
        }
        Ok(v)
    };
    split_per_segment(obj, counts, name, flat, one)
}

/// The one rule of both: `flat` reads `obj` as one flat array (`None`: it
/// is not one), which is split by `counts`; else `obj` is a sequence of one
/// array per segment, each read by `one` with its count.
fn split_per_segment<T: Clone>(
    obj: &Bound<'_, PyAny>,
    counts: &[usize],
    name: &'static str,
    flat: impl Fn(&Bound<'_, PyAny>) -> Option<PyResult<Vec<T>>>,
    one: impl Fn(&Bound<'_, PyAny>, usize) -> PyResult<Vec<T>>,
) -> PyResult<Vec<Vec<T>>> {
    if let Some(v) = flat(obj) {
        let v = v?;
        let mut out = Vec::new();
        let mut at = 0;
        for c in counts {
            out.push(v[at..at + c].to_vec());
            at += c;
        }
        return Ok(out);
    }
    let items: Vec<Bound<'_, PyAny>> = obj
        .try_iter()
        .map_err(|_| {
            PyValueError::new_err(format!(
                "{name}: expected one array per segment or one flat array"
            ))
        })?
        .collect::<PyResult<_>>()?;
    if items.len() != counts.len() {
        return Err(PyValueError::new_err(format!(
            "{name}: expected {} arrays (one per segment), got {}",
            counts.len(),
            items.len()
        )));
    }
    items
        .iter()
        .zip(counts.iter())
        .map(|(p, c)| one(p, *c))
        .collect()
}

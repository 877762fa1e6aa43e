//! `softskin.Model`: a validated model file and its core segment; the
//! mechanics (single and batch), the modelled sensor lengths and the
//! tracked points.

use crate::arrays::{self, reals};
use crate::errors;
use crate::sizes::{self, MAX_CENTERLINE_POINTS, MAX_RIM_MARKERS};
use nalgebra::Point3;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};
use softskin_core::kinematics::{centerline_points, rim_marker, top_cap_pose, PAPER_MARKERS};
use softskin_core::mechanics::{self, Equilibrium, EquilibriumSettings, MechanicsError, Validity};
use softskin_core::resultant::{evaluate, PathState};
use softskin_core::{Segment, State};
use softskin_model::ModelFile;
use std::mem::size_of;

/// A segment model (host cylinder + robotic skin + model features), loaded
/// from a preset or a model file. Immutable; `with_features` makes a copy.
#[pyclass(module = "softskin._softskin", frozen)]
pub struct Model {
    pub file: ModelFile,
    pub seg: Segment,
}

impl Model {
    pub fn from_file(file: ModelFile) -> PyResult<Self> {
        let seg = file.to_segment().map_err(errors::model)?;
        Ok(Self { file, seg })
    }
}

pub fn state_of(v: &[f64]) -> State {
    State::new(v[0], v[1], v[2], v[3])
}

/// The pressures argument: one per actuator, or zeros when `None`.
fn pressures_or_zero(seg: &Segment, p: Option<&Bound<'_, PyAny>>) -> PyResult<Vec<f64>> {
    match p {
        Some(p) if !p.is_none() => reals(p, "pressures")?.vector(seg.n_actuators()),
        _ => Ok(vec![0.0; seg.n_actuators()]),
    }
}

/// An equilibrium (or, for a failed solve, the state the iteration ended
/// at) with its lengths and tensions.
#[pyclass(module = "softskin._softskin", frozen)]
pub struct MechanicsResult {
    state: [f64; 4],
    pressures: Vec<f64>,
    #[pyo3(get)]
    converged: bool,
    #[pyo3(get)]
    status: String,
    #[pyo3(get)]
    iterations: u32,
    #[pyo3(get)]
    evaluations: u32,
    #[pyo3(get)]
    residual: f64,
    sensor_lengths: Vec<f64>,
    actuator_lengths: Vec<f64>,
    path_lengths: Vec<f64>,
    tensions: Vec<f64>,
    actuator_tensions: Vec<f64>,
    sensor_tensions: Vec<f64>,
    #[pyo3(get)]
    warnings: Vec<String>,
}

fn warnings(seg: &Segment, v: &Validity) -> Vec<String> {
    (0..seg.n_paths())
        .flat_map(|k| {
            v.path_warnings(k, seg.max_pressure())
                .map(move |w| format!("path {}: {w}", k + 1))
        })
        .collect()
}

impl MechanicsResult {
    fn new(
        seg: &Segment,
        state: State,
        pressures: Vec<f64>,
        paths: &[PathState],
        report: &mechanics::EquilibriumReport,
        validity: &Validity,
    ) -> Self {
        let mut r = MechanicsResult {
            state: state.to_array(),
            pressures,
            converged: report.converged(),
            status: format!("{:?}", report.status),
            iterations: report.iterations,
            evaluations: report.evaluations,
            residual: report.residual,
            sensor_lengths: Vec::new(),
            actuator_lengths: Vec::new(),
            path_lengths: Vec::new(),
            tensions: Vec::new(),
            actuator_tensions: Vec::new(),
            sensor_tensions: Vec::new(),
            warnings: warnings(seg, validity),
        };
        for (path, ps) in seg.paths().zip(paths.iter()) {
            if path.sensor.is_some() {
                r.sensor_lengths.push(ps.component_length);
            }
            if path.actuator.is_some() {
                r.actuator_lengths.push(ps.component_length);
            }
            r.path_lengths.push(ps.path_length);
            r.tensions.push(ps.tension);
            r.actuator_tensions.push(ps.actuator_tension);
            r.sensor_tensions.push(ps.sensor_tension);
        }
        r
    }
}

#[pymethods]
impl MechanicsResult {
    /// The state `[kx, ky, lambda, alpha_max]` (1/m, 1/m, -, rad).
    #[getter]
    fn state<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        arrays::vector(py, self.state.to_vec())
    }
    /// The pressures solved for (Pa), one per actuator.
    #[getter]
    fn pressures<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        arrays::vector(py, self.pressures.clone())
    }
    /// Modelled sensor lengths (m), sensors in path order.
    #[getter]
    fn sensor_lengths<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        arrays::vector(py, self.sensor_lengths.clone())
    }
    /// Actuator lengths (m), actuators in path order.
    #[getter]
    fn actuator_lengths<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        arrays::vector(py, self.actuator_lengths.clone())
    }
    /// Deformed path lengths `l_k` (m), eq. 13a, one per path.
    #[getter]
    fn path_lengths<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        arrays::vector(py, self.path_lengths.clone())
    }
    /// Path tensions `T_k = F_a + F_s` (N), one per path.
    #[getter]
    fn tensions<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        arrays::vector(py, self.tensions.clone())
    }
    /// Actuator tensions `F_a` (N), one per path (0 without an actuator).
    #[getter]
    fn actuator_tensions<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        arrays::vector(py, self.actuator_tensions.clone())
    }
    /// Sensor tensions `F_s` (N), one per path (0 without a sensor or feature F).
    #[getter]
    fn sensor_tensions<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        arrays::vector(py, self.sensor_tensions.clone())
    }
    fn __repr__(&self) -> String {
        let s = self.state;
        format!(
            "MechanicsResult(state=[{}, {}, {}, {}], converged={}, iterations={}, residual={:.3e})",
            s[0],
            s[1],
            s[2],
            s[3],
            if self.converged { "True" } else { "False" },
            self.iterations,
            self.residual
        )
    }
}

/// The solve of one row of a batch: the equilibrium or the error.
fn solve_row(
    seg: &Segment,
    p: &[f64],
    warm: Option<&State>,
) -> Result<Equilibrium, MechanicsError> {
    let mem = seg.initial_memory();
    let settings = EquilibriumSettings::default();
    match mechanics::solve(seg, p, &mem, mechanics::Start::from(warm), &settings) {
        Ok(eq) => Ok(eq),
        // a warm start across a kink can fail where a cold one succeeds
        Err(MechanicsError::NotConverged { .. }) if warm.is_some() => {
            mechanics::solve(seg, p, &mem, mechanics::Start::STRAIGHT, &settings)
        }
        Err(e) => Err(e),
    }
}

fn json_dumps(obj: &Bound<'_, PyAny>) -> PyResult<String> {
    let json = obj.py().import("json")?;
    json.call_method1("dumps", (obj,))?.extract()
}

#[pymethods]
impl Model {
    /// A model by preset name (see `softskin.presets()`) or from a model
    /// file (TOML, or JSON for a `.json` path). Neither a preset nor a file
    /// is a `FileNotFoundError` that lists the presets.
    #[staticmethod]
    fn load(py: Python<'_>, name_or_path: &Bound<'_, PyAny>) -> PyResult<Self> {
        let os = py.import("os")?;
        let path: String = os.call_method1("fspath", (name_or_path,))?.extract()?;
        Self::from_file(softskin_model::load(&path).map_err(errors::model)?)
    }

    /// A model from a dict with the structure of a model file
    /// (`shared/spec/model-file.md`); validated.
    #[staticmethod]
    fn from_dict(d: &Bound<'_, PyAny>) -> PyResult<Self> {
        if !d.is_instance_of::<PyDict>() {
            return Err(pyo3::exceptions::PyTypeError::new_err(
                "from_dict: expected a dict",
            ));
        }
        let text = json_dumps(d)?;
        Self::from_file(ModelFile::from_json_str(&text).map_err(errors::model)?)
    }

    /// A model from the text of a TOML model file.
    #[staticmethod]
    fn from_toml(text: &str) -> PyResult<Self> {
        Self::from_file(ModelFile::from_toml_str(text).map_err(errors::model)?)
    }

    /// A model from the text of a JSON model file.
    #[staticmethod]
    fn from_json(text: &str) -> PyResult<Self> {
        Self::from_file(ModelFile::from_json_str(text).map_err(errors::model)?)
    }

    /// The model file as a dict (JSON types: floats, lists, dicts).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let text = self.file.to_json_string().map_err(errors::model)?;
        py.import("json")?.call_method1("loads", (text,))
    }

    /// The model file as TOML text.
    fn to_toml(&self) -> PyResult<String> {
        self.file.to_toml_string().map_err(errors::model)
    }

    /// The model file as JSON text.
    fn to_json(&self) -> PyResult<String> {
        self.file.to_json_string().map_err(errors::model)
    }

    /// Writes the model file: JSON for a `.json` path, TOML otherwise.
    fn save(&self, py: Python<'_>, path: &Bound<'_, PyAny>) -> PyResult<()> {
        let path: String = py
            .import("os")?
            .call_method1("fspath", (path,))?
            .extract()?;
        self.file.save(&path).map_err(errors::model)
    }

    /// A copy with some model features switched (keywords: compressibility,
    /// gravity, sensor_forces, interface, sensor_plasticity, twist,
    /// strain_stiffening).
    #[pyo3(signature = (**features))]
    fn with_features(&self, features: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let mut file = self.file.clone();
        if let Some(kw) = features {
            let py = kw.py();
            // the switches by name are the core type's serde form (its keys
            // are the model file's), so no list of names is written here
            let current = features_dict(py, &file.features)?;
            // the text-valued key given, named in a bad value's error
            let mut named: Option<String> = None;
            for (k, v) in kw.iter() {
                let key: String = k.extract()?;
                if !current.contains(&key)? {
                    let known: Vec<String> = current
                        .keys()
                        .iter()
                        .map(|k| k.extract::<String>())
                        .collect::<PyResult<_>>()?;
                    return Err(PyValueError::new_err(format!(
                        "unknown feature {key:?}; the features are {}",
                        known.join(", ")
                    )));
                }
                // a switch takes a bool; `gravity_model` its name (a str)
                let text_valued = current
                    .get_item(&key)?
                    .is_some_and(|c| c.is_instance_of::<pyo3::types::PyString>());
                if text_valued {
                    let name: String = v.extract().map_err(|_| {
                        PyValueError::new_err(format!("features.{key}: expected a str"))
                    })?;
                    current.set_item(&key, name)?;
                    named = Some(key.clone());
                } else {
                    let on: bool = v.extract().map_err(|_| {
                        PyValueError::new_err(format!("features.{key}: expected a bool"))
                    })?;
                    current.set_item(&key, on)?;
                }
            }
            let text: String = py
                .import("json")?
                .call_method1("dumps", (current,))?
                .extract()?;
            file.features = serde_json::from_str(&text).map_err(|e| {
                let at = named.as_deref().map_or(String::new(), |k| format!(".{k}"));
                PyValueError::new_err(format!("features{at}: {e}"))
            })?;
        }
        Self::from_file(file)
    }

    /// The model features as a dict of bools.
    #[getter]
    fn features<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        features_dict(py, &self.file.features)
    }

    /// The model file's `[estimator]` section as a dict of the keys it
    /// sets (SI units: m, Pa, ticks; `model_error` a list of 4), or None
    /// when it has none. `softskin.Estimator(model)` and
    /// `softskin.estimate_batch(model, ...)` take their defaults from it.
    #[getter]
    fn estimator<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        let Some(e) = &self.file.estimator else {
            return Ok(None);
        };
        let text = serde_json::to_string(e)
            .map_err(|e| PyValueError::new_err(format!("estimator: {e}")))?;
        Ok(Some(py.import("json")?.call_method1("loads", (text,))?))
    }

    /// A copy with one model-file field set by its path, as `softskin
    /// simulate --set` does: `"body.yeoh=[36e3, 72e3, 0]"`,
    /// `"paths[*].interface_stiffness=300"`, `"features.gravity=false"`.
    /// A bad key or value is a ValueError naming the key.
    fn with_set(&self, assignment: &str) -> PyResult<Self> {
        let file = self.file.with_set(assignment).map_err(errors::model)?;
        Self::from_file(file)
    }

    /// The model's name.
    #[getter]
    fn name(&self) -> &str {
        &self.file.name
    }
    /// The model's description.
    #[getter]
    fn description(&self) -> &str {
        &self.file.description
    }
    /// Number of skin paths.
    #[getter]
    fn n_paths(&self) -> usize {
        self.seg.n_paths()
    }
    /// Number of actuators (the length of a pressure vector).
    #[getter]
    fn n_actuators(&self) -> usize {
        self.seg.n_actuators()
    }
    /// Number of sensors (the length of a sensor-length vector).
    #[getter]
    fn n_sensors(&self) -> usize {
        self.seg.n_sensors()
    }
    /// The pressure limit `P_max` (Pa).
    #[getter]
    fn max_pressure(&self) -> f64 {
        self.seg.max_pressure()
    }
    /// The host cylinder's length `l_cyl` (m).
    #[getter]
    fn length(&self) -> f64 {
        self.seg.body().length
    }
    /// The host cylinder's radius (m).
    #[getter]
    fn radius(&self) -> f64 {
        self.seg.body().radius
    }
    /// Each end cap's length `l_cap` (m).
    #[getter]
    fn cap_length(&self) -> f64 {
        self.seg.body().cap_length
    }
    /// The path names, in path order.
    #[getter]
    fn path_names(&self) -> Vec<String> {
        self.file.paths.iter().map(|p| p.name.clone()).collect()
    }

    /// The equilibrium under `pressures` (Pa, one per actuator). `warm`: a
    /// state to start from. A solve that does not converge raises
    /// `ConvergenceError`, or with `strict=False` returns the last iterate
    /// with `converged=False`.
    #[pyo3(signature = (pressures, warm=None, strict=true))]
    fn mechanics(
        &self,
        py: Python<'_>,
        pressures: &Bound<'_, PyAny>,
        warm: Option<&Bound<'_, PyAny>>,
        strict: bool,
    ) -> PyResult<MechanicsResult> {
        let seg = self.seg;
        let p = reals(pressures, "pressures")?.vector(seg.n_actuators())?;
        let warm = match warm {
            Some(w) if !w.is_none() => Some(state_of(&reals(w, "warm")?.vector(4)?)),
            _ => None,
        };
        let mem = seg.initial_memory();
        let out = py.detach(|| {
            mechanics::solve(
                &seg,
                &p,
                &mem,
                mechanics::Start::from(warm.as_ref()),
                &EquilibriumSettings::default(),
            )
        });
        match out {
            Ok(eq) => Ok(MechanicsResult::new(
                &seg,
                eq.state,
                p,
                &eq.paths[..eq.n_paths],
                &eq.report,
                &eq.validity,
            )),
            Err(MechanicsError::NotConverged { report, last }) if !strict => {
                let e = evaluate(&seg, &last, &p, &mem, false, None);
                Ok(MechanicsResult::new(
                    &seg,
                    last,
                    p,
                    &e.paths[..seg.n_paths()],
                    &report,
                    &Validity::default(),
                ))
            }
            Err(e) => Err(errors::mechanics(e)),
        }
    }

    /// Equilibrium states `(N, 4)` for pressure rows `P` `(N, n_actuators)`,
    /// solved in Rust with the GIL released, each row warm-started from the
    /// previous row's solution (`warm_start=False`: every row cold). A row
    /// that does not converge is NaN, or raises `ConvergenceError` with
    /// `strict=True`.
    #[pyo3(signature = (pressures, warm_start=true, strict=false))]
    fn mechanics_batch<'py>(
        &self,
        py: Python<'py>,
        pressures: &Bound<'py, PyAny>,
        warm_start: bool,
        strict: bool,
    ) -> PyResult<Bound<'py, PyAny>> {
        let seg = self.seg;
        let na = seg.n_actuators();
        let (p, n) = reals(pressures, "pressures")?.matrix(na)?;
        let mut states = sizes::buffer(
            "pressures (the states out)",
            sizes::product("pressures", n, 4)?,
        )?;
        let out = py.detach(move || {
            let mut warm: Option<State> = None;
            for (i, row) in p.chunks(na.max(1)).take(n).enumerate() {
                match solve_row(&seg, row, warm.as_ref()) {
                    Ok(eq) => {
                        states.extend_from_slice(&eq.state.to_array());
                        if warm_start {
                            warm = Some(eq.state);
                        }
                    }
                    Err(e) => {
                        if strict || matches!(e, MechanicsError::Input(_)) {
                            return Err((i, e));
                        }
                        states.extend_from_slice(&[f64::NAN; 4]);
                        warm = None;
                    }
                }
            }
            Ok(states)
        });
        match out {
            Ok(states) => arrays::array(py, &[n, 4], states),
            Err((i, e)) => {
                let err = errors::mechanics(e);
                let msg = format!("pressures[{i}]: {}", err.value(py));
                Err(match e {
                    MechanicsError::Input(_) => PyValueError::new_err(msg),
                    _ => errors::ConvergenceError::new_err(msg),
                })
            }
        }
    }

    /// Modelled sensor lengths (m) at `state` `(4,)` under `pressures`
    /// (default zero) -> `(n_sensors,)`; or for rows `(N, 4)` and `(N,
    /// n_actuators)` -> `(N, n_sensors)`. The sensors' strain memory is the
    /// model's initial one.
    #[pyo3(signature = (state, pressures=None))]
    fn sensor_lengths<'py>(
        &self,
        py: Python<'py>,
        state: &Bound<'py, PyAny>,
        pressures: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let seg = self.seg;
        let na = seg.n_actuators();
        let ns = seg.n_sensors();
        let (q, n, single) = reals(state, "state")?.rows(4)?;
        let p = match pressures {
            Some(p) if !p.is_none() => {
                let (p, m, _) = reals(p, "pressures")?.rows(na)?;
                if m == 1 {
                    let count = sizes::product("pressures (one row per state)", n, na)?;
                    sizes::collect(
                        "pressures (one row per state)",
                        count,
                        p.iter().copied().cycle(),
                    )?
                } else if m == n {
                    p
                } else {
                    return Err(PyValueError::new_err(format!(
                        "pressures: expected {n} rows (one per state) or one, got {m}"
                    )));
                }
            }
            _ => {
                let count = sizes::product("pressures (zeros, one row per state)", n, na)?;
                sizes::collect(
                    "pressures (zeros, one row per state)",
                    count,
                    std::iter::repeat(0.0),
                )?
            }
        };
        for i in 0..n {
            let s = state_of(&q[4 * i..4 * i + 4]);
            if !s.is_finite() || s.lambda <= 0.0 {
                return Err(PyValueError::new_err(format!(
                    "state{}: must be finite with lambda > 0",
                    if single {
                        String::new()
                    } else {
                        format!("[{i}]")
                    }
                )));
            }
            mechanics::check_pressures(&seg, &p[na * i..na * (i + 1)])
                .map_err(|e| PyValueError::new_err(e.to_string()))?;
        }
        let mem = seg.initial_memory();
        let mut out = sizes::buffer("state (the lengths out)", sizes::product("state", n, ns)?)?;
        let out = py.detach(move || {
            for i in 0..n {
                let s = state_of(&q[4 * i..4 * i + 4]);
                let e = evaluate(&seg, &s, &p[na * i..na * (i + 1)], &mem, false, None);
                for j in 0..ns {
                    let k = seg.sensor_path(j).unwrap_or(0);
                    out.push(e.paths[k].component_length);
                }
            }
            out
        });
        if single {
            Ok(arrays::vector(py, out))
        } else {
            arrays::array(py, &[n, ns], out)
        }
    }

    /// Tracked points on the top plane of the top cap (m, frame 0), eq. 18:
    /// `points` `(k, 2)` are their reference `(x, y)` (default: the eight rim
    /// markers). `state` `(4,)` -> `(k, 3)`; `(N, 4)` -> `(N, k, 3)`.
    #[pyo3(signature = (state, points=None))]
    fn top_points<'py>(
        &self,
        py: Python<'py>,
        state: &Bound<'py, PyAny>,
        points: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let seg = self.seg;
        let (q, n, single) = reals(state, "state")?.rows(4)?;
        let refs: Vec<[f64; 2]> = match points {
            Some(p) if !p.is_none() => {
                let (p, k, _) = reals(p, "points")?.rows(2)?;
                sizes::collect("points", k, p.chunks_exact(2).map(|c| [c[0], c[1]]))?
            }
            _ => (0..PAPER_MARKERS)
                .map(|i| rim_marker(&seg, i, PAPER_MARKERS))
                .collect(),
        };
        let k = refs.len();
        // (N, k, 3): the product of two arguments' lengths
        let what = "state x points (the points out)";
        let count = sizes::product(what, sizes::product(what, n, k)?, 3)?;
        let mut out = sizes::buffer(what, count)?;
        let out = py.detach(move || {
            for i in 0..n {
                let pose = top_cap_pose(&seg, &state_of(&q[4 * i..4 * i + 4]));
                for r in &refs {
                    let x = pose * nalgebra_point(r[0], r[1]);
                    out.extend_from_slice(&[x.x, x.y, x.z]);
                }
            }
            out
        });
        if single {
            arrays::array(py, &[k, 3], out)
        } else {
            arrays::array(py, &[n, k, 3], out)
        }
    }

    /// The reference `(x, y)` (m) of `n` markers evenly spaced around the
    /// top cap's rim, starting on +e1 -> `(n, 2)`. `n` is at most
    /// `MAX_RIM_MARKERS` (2^20, a 16 MiB result): more is a `ValueError`.
    #[pyo3(signature = (n=8))]
    fn rim_markers<'py>(&self, py: Python<'py>, n: usize) -> PyResult<Bound<'py, PyAny>> {
        sizes::check_cap("n", n, MAX_RIM_MARKERS, size_of::<[f64; 2]>())?;
        let mut out = sizes::buffer("n", 2 * n)?;
        for i in 0..n {
            out.extend_from_slice(&rim_marker(&self.seg, i, n));
        }
        arrays::array(py, &[n, 2], out)
    }

    /// `n` points of the deformed centerline from the base to the top of
    /// the cylinder (m, frame 0) -> `(n, 3)`. `n` is at most
    /// `MAX_CENTERLINE_POINTS` (2^20, a 24 MiB result): more is a
    /// `ValueError`.
    #[pyo3(signature = (state, n=21))]
    fn centerline<'py>(
        &self,
        py: Python<'py>,
        state: &Bound<'py, PyAny>,
        n: usize,
    ) -> PyResult<Bound<'py, PyAny>> {
        sizes::check_cap("n", n, MAX_CENTERLINE_POINTS, size_of::<[f64; 3]>())?;
        let q = state_of(&reals(state, "state")?.vector(4)?);
        let mut pts = sizes::collect("n", n, std::iter::repeat(nalgebra_point(0.0, 0.0)))?;
        centerline_points(&self.seg, &q, &mut pts);
        let out = sizes::collect("n", 3 * n, pts.iter().flat_map(|p| [p.x, p.y, p.z]))?;
        arrays::array(py, &[n, 3], out)
    }

    /// `dq/dP` `(4, n_actuators)` at an equilibrium `state` under
    /// `pressures` (implicit function theorem; 1/(m Pa), 1/Pa, rad/Pa).
    fn sensitivity<'py>(
        &self,
        py: Python<'py>,
        state: &Bound<'py, PyAny>,
        pressures: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let seg = self.seg;
        let q = state_of(&reals(state, "state")?.vector(4)?);
        let p = pressures_or_zero(&seg, Some(pressures))?;
        let mem = seg.initial_memory();
        let na = seg.n_actuators();
        let m = mechanics::sensitivity(&seg, &q, &p, &mem).ok_or_else(|| {
            PyValueError::new_err("sensitivity: I - dg/dq is singular at this state")
        })?;
        let mut out = Vec::with_capacity(4 * na);
        for r in 0..4 {
            for c in 0..na {
                out.push(m[(r, c)]);
            }
        }
        arrays::array(py, &[4, na], out)
    }

    fn __repr__(&self) -> String {
        format!(
            "Model({:?}, paths={}, actuators={}, sensors={})",
            self.file.name,
            self.seg.n_paths(),
            self.seg.n_actuators(),
            self.seg.n_sensors()
        )
    }
}

fn nalgebra_point(x: f64, y: f64) -> Point3<f64> {
    Point3::new(x, y, 0.0)
}

/// The names of the bundled presets.
#[pyfunction]
pub fn presets() -> Vec<&'static str> {
    softskin_model::preset_names().to_vec()
}

/// The TOML text of a preset, its source comments included.
#[pyfunction]
pub fn preset_source(name: &Bound<'_, PyString>) -> PyResult<&'static str> {
    let name: String = name.extract()?;
    softskin_model::preset_source(&name).map_err(errors::model)
}

/// `features` as a dict of bools, keyed and ordered as its serde form (the
/// model file's `[features]` keys, in the core type's order).
fn features_dict<'py>(
    py: Python<'py>,
    features: &softskin_core::Features,
) -> PyResult<Bound<'py, PyDict>> {
    let text = serde_json::to_string(features)
        .map_err(|e| PyValueError::new_err(format!("features: {e}")))?;
    Ok(py
        .import("json")?
        .call_method1("loads", (text,))?
        .cast_into::<PyDict>()?)
}

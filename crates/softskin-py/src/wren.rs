//! `softskin.wren`: seed 002's rotary actuator (`softskin-wren`): the
//! incremental finite-difference shell model and the Fig. 3 kinematics.

use crate::arrays;
use crate::errors::ConvergenceError;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use pyo3::types::PyList;
use softskin_wren::accuracy::{
    condition14, condition15_on_ramp, dxi, Inaccuracies, Sampling, Workspace,
};
use softskin_wren::calibrate::{calibrate, errors, synthesize, Measured, ShellCalibrationSettings};
use softskin_wren::chamber::{theta0_from_degrees, Design, Materials};
use softskin_wren::design::{search, Goal, SearchSettings, CALIBRATED};
use softskin_wren::identify::{identifiability, Scaling, DPHI_Z, DU_Z, XI_NAMES};
use softskin_wren::kinematics::{fig3_family, Fig3Settings};
use softskin_wren::measure::{
    paper_calibration, paper_verification, xi_jacobian, MeasuredActuator,
};
use softskin_wren::shell::{simulate, Reading, ShellSettings};
use softskin_wren::WrenError;

/// A wren error as a Python exception: `ValueError` for bad inputs,
/// `ConvergenceError` for a run that diverged.
fn wren_error(e: WrenError) -> PyErr {
    match e {
        WrenError::Diverged { .. } => ConvergenceError::new_err(e.to_string()),
        _ => PyValueError::new_err(e.to_string()),
    }
}

/// `reading` (`"printed"` or `"consistent"`, seed 002's eqs. 9-10, see
/// `softskin_wren::shell::Reading`), or a `ValueError` naming the
/// argument, the value and the choices.
fn reading_of(reading: &str) -> PyResult<Reading> {
    reading
        .parse()
        .map_err(|e| PyValueError::new_err(format!("reading: {e}")))
}

const DESIGN_FIELDS: &str = "n, w_vw, t_vw, theta0, r0, t0, l0";

/// Table I at `theta0` (rad), with the fields of `design` (SI) replacing
/// its values.
fn design_of(theta0: f64, design: Option<&Bound<'_, PyDict>>) -> PyResult<Design> {
    let mut d = Design::table1(theta0);
    let Some(kw) = design else {
        return Ok(d);
    };
    for (k, v) in kw.iter() {
        let key: String = k
            .extract()
            .map_err(|_| PyValueError::new_err("design: keys must be strings"))?;
        if key == "n" {
            d.n = v
                .extract()
                .map_err(|_| PyValueError::new_err("design.n: expected a non-negative integer"))?;
            continue;
        }
        let x: f64 = v
            .extract()
            .map_err(|_| PyValueError::new_err(format!("design.{key}: expected a number")))?;
        let slot = match key.as_str() {
            "w_vw" => &mut d.w_vw,
            "t_vw" => &mut d.t_vw,
            "theta0" => &mut d.theta0,
            "r0" => &mut d.r0,
            "t0" => &mut d.t0,
            "l0" => &mut d.l0,
            _ => {
                return Err(PyValueError::new_err(format!(
                    "design: unknown field {key:?}; the fields are {DESIGN_FIELDS}"
                )))
            }
        };
        *slot = x;
    }
    Ok(d)
}

/// Runs the finite-difference model (Table I materials, or `materials`'
/// fields replacing them) from 0 to
/// `pressure` (Pa) in `load_steps` steps on `nodes` nodes; returns a dict
/// of `(load_steps + 1,)` arrays `pressure` (Pa), `u_z` (m), `phi_z` (rad)
/// of the top, and the float `stability_number`. `theta0_deg` must lie
/// strictly between 0 and 180 deg; `load_steps` and `nodes` are capped
/// (`softskin_wren::shell::MAX_LOAD_STEPS`, `MAX_NODES`): a `ValueError`
/// names the argument, its value and the cap. `reading` picks the reading
/// of eqs. 9-10 (`"printed"`, the default, or `"consistent"`); the dict's
/// `reading` names it.
#[pyfunction]
#[pyo3(signature = (theta0_deg=55.0, pressure=1e5, load_steps=200, nodes=21, design=None, materials=None, reading="printed"))]
#[allow(clippy::too_many_arguments)]
pub fn wren_simulate<'py>(
    py: Python<'py>,
    theta0_deg: f64,
    pressure: f64,
    load_steps: usize,
    nodes: usize,
    design: Option<&Bound<'py, PyDict>>,
    materials: Option<&Bound<'py, PyDict>>,
    reading: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let r = reading_of(reading)?;
    let theta0 = theta0_from_degrees("theta0_deg", theta0_deg).map_err(wren_error)?;
    let d = design_of(theta0, design)?;
    let m = materials_of(Materials::TABLE1, materials)?;
    let settings = ShellSettings {
        load_steps,
        nodes,
        pressure,
        ..r.settings()
    };
    let sim = py
        .detach(|| simulate(&d, &m, &settings))
        .map_err(wren_error)?;
    let out = PyDict::new(py);
    out.set_item("pressure", arrays::vector(py, sim.pressure))?;
    out.set_item("u_z", arrays::vector(py, sim.u_z))?;
    out.set_item("phi_z", arrays::vector(py, sim.phi_z))?;
    out.set_item("stability_number", sim.stability_number)?;
    out.set_item("reading", r.name())?;
    Ok(out)
}

/// Fig. 3's family of output paths (eq. 4 with `L_B = L / sin theta0`):
/// a dict with `theta0` `(K,)` (rad), `beam_length` `(K,)` (m), and
/// `phi_z`, `u_z` `(K, points)` (rad, m; NaN past the end of a branch).
#[pyfunction]
#[pyo3(
    signature = (theta0_deg=None, length=0.040, radius=0.012, phi_end_deg=-40.0, points=41),
    text_signature = "(theta0_deg=None, length=0.04, radius=0.012, phi_end_deg=-40.0, points=41)"
)]
pub fn wren_fig3<'py>(
    py: Python<'py>,
    theta0_deg: Option<Vec<f64>>,
    length: f64,
    radius: f64,
    phi_end_deg: f64,
    points: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let mut s = Fig3Settings {
        length,
        radius,
        phi_end: phi_end_deg.to_radians(),
        points,
        ..Fig3Settings::default()
    };
    if let Some(t) = theta0_deg {
        s.theta0 = t
            .iter()
            .map(|&x| theta0_from_degrees("theta0_deg", x))
            .collect::<Result<_, _>>()
            .map_err(wren_error)?;
    }
    let curves = fig3_family(&s).map_err(wren_error)?;
    let k = curves.len();
    let mut phi = vec![f64::NAN; k * points];
    let mut uz = vec![f64::NAN; k * points];
    for (i, c) in curves.iter().enumerate() {
        for (j, p) in c.points.iter().take(points).enumerate() {
            phi[i * points + j] = p.phi_z;
            uz[i * points + j] = p.u_z;
        }
    }
    let out = PyDict::new(py);
    out.set_item(
        "theta0",
        arrays::vector(py, curves.iter().map(|c| c.theta0).collect()),
    )?;
    out.set_item(
        "beam_length",
        arrays::vector(py, curves.iter().map(|c| c.beam_length).collect()),
    )?;
    out.set_item("phi_z", arrays::array(py, &[k, points], phi)?)?;
    out.set_item("u_z", arrays::array(py, &[k, points], uz)?)?;
    Ok(out)
}

const MATERIAL_FIELDS: &str = "e_vw, e_tb, g_vw, g_tb, nu_vw, nu_tb";

/// `base` with the fields of `materials` (SI) replacing its values.
fn materials_of(base: Materials, materials: Option<&Bound<'_, PyDict>>) -> PyResult<Materials> {
    let mut m = base;
    let Some(kw) = materials else {
        return Ok(m);
    };
    for (k, v) in kw.iter() {
        let key: String = k
            .extract()
            .map_err(|_| PyValueError::new_err("materials: keys must be strings"))?;
        let x: f64 = v
            .extract()
            .map_err(|_| PyValueError::new_err(format!("materials.{key}: expected a number")))?;
        let slot = match key.as_str() {
            "e_vw" => &mut m.e_vw,
            "e_tb" => &mut m.e_tb,
            "g_vw" => &mut m.g_vw,
            "g_tb" => &mut m.g_tb,
            "nu_vw" => &mut m.nu_vw,
            "nu_tb" => &mut m.nu_tb,
            _ => {
                return Err(PyValueError::new_err(format!(
                    "materials: unknown field {key:?}; the fields are {MATERIAL_FIELDS}"
                )))
            }
        };
        *slot = x;
    }
    Ok(m)
}

fn design_dict<'py>(py: Python<'py>, d: &Design) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    out.set_item("n", d.n)?;
    out.set_item("w_vw", d.w_vw)?;
    out.set_item("t_vw", d.t_vw)?;
    out.set_item("theta0", d.theta0)?;
    out.set_item("r0", d.r0)?;
    out.set_item("t0", d.t0)?;
    out.set_item("l0", d.l0)?;
    Ok(out)
}

fn materials_dict<'py>(py: Python<'py>, m: &Materials) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    for (k, v) in XI_NAMES.iter().zip(m.to_array()) {
        out.set_item(k.to_lowercase(), v)?;
    }
    Ok(out)
}

/// Identifiability on the paper's calibration actuators C1-C3 (Table I
/// materials, ramp measurement model) and condition (15) for each at
/// 0.1..1 bar with `dE`, `dnu`: a dict with `names`, `singular_values`,
/// `identifiable` (bool array, `xi` order), `observability_index_o1`, and
/// `actuators`, a list of dicts (`name`, `o1`,
/// `condition15_min_pressure` and per row `_u_z` / `_phi_z`, Pa or None),
/// and `reading`, the reading of eqs. 9-10 used.
#[pyfunction]
#[pyo3(signature = (scaling="paper", threshold=1.0, de=75e6, dnu=0.1, reading="printed"))]
pub fn wren_identify<'py>(
    py: Python<'py>,
    scaling: &str,
    threshold: f64,
    de: f64,
    dnu: f64,
    reading: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let r = reading_of(reading)?;
    let sc = match scaling {
        "paper" => Scaling::paper(),
        "nominal" => Scaling::nominal(&Materials::TABLE1),
        other => {
            return Err(PyValueError::new_err(format!(
                "scaling: expected 'paper' or 'nominal', got {other:?}"
            )))
        }
    };
    type PerActuator = (String, f64, Option<f64>, Option<f64>, Option<f64>);
    let run = || -> Result<_, WrenError> {
        let m = Materials::TABLE1;
        let s = r.settings();
        let cal = paper_calibration();
        let mut jacs = Vec::new();
        for a in &cal {
            jacs.push(xi_jacobian(a, &m, &s)?);
        }
        let all = identifiability(&jacs, &sc, threshold)?;
        let mut per: Vec<PerActuator> = Vec::new();
        for (a, j) in cal.iter().zip(&jacs) {
            let one = identifiability(std::slice::from_ref(j), &sc, threshold)?;
            let c = condition15_on_ramp(a, &m, &dxi(de, dnu), &Inaccuracies::default(), &s)?;
            per.push((
                a.name.clone(),
                one.observability_index_o1,
                c.min_pressure,
                c.row_min_pressure(0),
                c.row_min_pressure(1),
            ));
        }
        Ok((all, per))
    };
    let (all, per) = py.detach(run).map_err(wren_error)?;
    let out = PyDict::new(py);
    out.set_item("names", XI_NAMES.to_vec())?;
    out.set_item(
        "singular_values",
        arrays::vector(py, all.singular_values.to_vec()),
    )?;
    out.set_item("identifiable", arrays::bools(py, all.identifiable.to_vec()))?;
    out.set_item("observability_index_o1", all.observability_index_o1)?;
    let list = PyList::empty(py);
    for (name, o1, p, pu, pp) in per {
        let d = PyDict::new(py);
        d.set_item("name", name)?;
        d.set_item("o1", o1)?;
        d.set_item("condition15_min_pressure", p)?;
        d.set_item("condition15_min_pressure_u_z", pu)?;
        d.set_item("condition15_min_pressure_phi_z", pp)?;
        list.append(d)?;
    }
    out.set_item("actuators", list)?;
    out.set_item("reading", r.name())?;
    Ok(out)
}

/// Condition (14) over Table II (theta0 in `[theta0_min_deg,
/// theta0_max_deg]`): a dict with `theta0` `(K,)` (rad), `dnu` `(L,)`,
/// `de_max_u_z`, `de_max_phi_z`, `de_max_joint` `(K, L)` (Pa), `worst`
/// (dict: `pressure` Pa, `design` SI dict) and `worst_per_theta0` (list of
/// them), `reduced_de_max` (Pa, joint, theta0 in [70, 85] deg at
/// `reference_dnu`), `evaluated`, `skipped`, and `reading`.
#[pyfunction]
#[pyo3(signature = (theta0_levels=10, levels=2, pressures=None, dnu=None, reference_dnu=0.1, theta0_min_deg=40.0, theta0_max_deg=85.0, reading="printed"))]
#[allow(clippy::too_many_arguments)]
pub fn wren_accuracy<'py>(
    py: Python<'py>,
    theta0_levels: usize,
    levels: usize,
    pressures: Option<Vec<f64>>,
    dnu: Option<Vec<f64>>,
    reference_dnu: f64,
    theta0_min_deg: f64,
    theta0_max_deg: f64,
    reading: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let r = reading_of(reading)?;
    let mut sampling = Sampling {
        theta0_levels,
        levels,
        reference_dnu,
        ..Sampling::default()
    };
    if let Some(p) = pressures {
        sampling.pressures = p;
    }
    if let Some(d) = dnu {
        sampling.dnu = d;
    }
    let mut ws = Workspace::table2();
    ws.theta0.min = theta0_from_degrees("theta0_min_deg", theta0_min_deg).map_err(wren_error)?;
    ws.theta0.max = theta0_from_degrees("theta0_max_deg", theta0_max_deg).map_err(wren_error)?;
    let c = py
        .detach(|| {
            condition14(
                &ws,
                &sampling,
                &Materials::TABLE1,
                &Inaccuracies::default(),
                &r.settings(),
            )
        })
        .map_err(wren_error)?;
    let (k, l) = (c.theta0.len(), c.dnu.len());
    let flat = |m: &Vec<Vec<f64>>| m.iter().flatten().copied().collect::<Vec<f64>>();
    let out = PyDict::new(py);
    out.set_item("theta0", arrays::vector(py, c.theta0.clone()))?;
    out.set_item("dnu", arrays::vector(py, c.dnu.clone()))?;
    out.set_item(
        "de_max_u_z",
        arrays::array(py, &[k, l], flat(&c.de_max[0]))?,
    )?;
    out.set_item(
        "de_max_phi_z",
        arrays::array(py, &[k, l], flat(&c.de_max[1]))?,
    )?;
    out.set_item(
        "de_max_joint",
        arrays::array(py, &[k, l], flat(&c.de_max_joint))?,
    )?;
    let sample = |s: &softskin_wren::accuracy::WorkspaceSample| -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("pressure", s.pressure)?;
        d.set_item("design", design_dict(py, &s.design)?)?;
        Ok(d)
    };
    let worst = PyList::empty(py);
    for s in &c.worst_per_theta0 {
        worst.append(sample(s)?)?;
    }
    out.set_item("worst_per_theta0", worst)?;
    match &c.worst {
        Some(s) => out.set_item("worst", sample(s)?)?,
        None => out.set_item("worst", py.None())?,
    }
    out.set_item(
        "reduced_de_max",
        c.admissible_de_over(70f64.to_radians(), 85f64.to_radians()),
    )?;
    out.set_item("evaluated", c.evaluated)?;
    out.set_item("skipped", c.skipped)?;
    out.set_item("reading", r.name())?;
    Ok(out)
}

/// One actuator's measurements from a dict `name`, `design` (SI dict over
/// Table I), `pressure` (Pa), `u_z` (m), `phi_z` (rad).
fn measured_of(obj: &Bound<'_, PyAny>) -> PyResult<Measured> {
    let d = obj
        .cast::<PyDict>()
        .map_err(|_| PyValueError::new_err("measurements: expected a list of dicts"))?;
    let get = |k: &str| -> PyResult<Bound<'_, PyAny>> {
        d.get_item(k)?
            .ok_or_else(|| PyValueError::new_err(format!("measurements: missing key {k:?}")))
    };
    let name: String = get("name")?
        .extract()
        .map_err(|_| PyValueError::new_err("measurements.name: expected a str"))?;
    let design_obj = get("design")?;
    let design_kw = design_obj
        .cast::<PyDict>()
        .map_err(|_| PyValueError::new_err("measurements.design: expected a dict"))?;
    let design = design_of(Design::table1(1.0).theta0, Some(design_kw))?;
    let p = arrays::reals(&get("pressure")?, "pressure")?;
    let n = p.data.len();
    let u = arrays::reals(&get("u_z")?, "u_z")?.vector(n)?;
    let f = arrays::reals(&get("phi_z")?, "phi_z")?.vector(n)?;
    let values = u.iter().zip(&f).flat_map(|(a, b)| [*a, *b]).collect();
    Ok(Measured {
        actuator: MeasuredActuator {
            name,
            design,
            pressures: p.data,
        },
        values,
    })
}

/// Levenberg-Marquardt calibration of the identifiable parameters from
/// Table I. Without `measurements`: synthetic C1-C3 measurements of the
/// model at `truth` (materials dict over Table I; default the paper's
/// identified `e_tb = 1.05e6`, `g_tb = 0.47e6`) with noise 20 um / 0.5 deg
/// (`noise=False`: none) seeded by `seed`, and the verification errors on
/// V1-V7, all under `reading`. Returns a dict (see
/// `softskin.wren.calibrate`).
#[pyfunction]
#[pyo3(signature = (measurements=None, truth=None, noise=true, seed=1, reading="printed"))]
pub fn wren_calibrate<'py>(
    py: Python<'py>,
    measurements: Option<&Bound<'py, PyList>>,
    truth: Option<&Bound<'py, PyDict>>,
    noise: bool,
    seed: u64,
    reading: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let r = reading_of(reading)?;
    let t = materials_of(CALIBRATED, truth)?;
    let given: Option<Vec<Measured>> = match measurements {
        Some(list) => Some(
            list.iter()
                .map(|o| measured_of(&o))
                .collect::<PyResult<_>>()?,
        ),
        None => None,
    };
    let (nu, np) = if noise { (DU_Z, DPHI_Z) } else { (0.0, 0.0) };
    let run = || -> Result<_, WrenError> {
        let s = r.settings();
        let (cal, ver) = match given {
            Some(m) => (m, Vec::new()),
            None => (
                synthesize(&paper_calibration(), &t, &s, nu, np, seed)?,
                synthesize(&paper_verification(), &t, &s, nu, np, seed.wrapping_add(1))?,
            ),
        };
        let settings = ShellCalibrationSettings {
            shell: s,
            ..ShellCalibrationSettings::default()
        };
        let c = calibrate(&cal, &Materials::TABLE1, &settings)?;
        let before = errors(&ver, &Materials::TABLE1, &s)?;
        let after = errors(&ver, &c.estimate, &s)?;
        Ok((c, before, after))
    };
    let (c, before, after) = py.detach(run).map_err(wren_error)?;
    let out = PyDict::new(py);
    out.set_item("names", XI_NAMES.to_vec())?;
    out.set_item("estimate", materials_dict(py, &c.estimate)?)?;
    out.set_item("nominal", materials_dict(py, &c.nominal)?)?;
    out.set_item("fitted", arrays::bools(py, c.fitted.to_vec()))?;
    out.set_item("std_dev", arrays::vector(py, c.std_dev.to_vec()))?;
    out.set_item(
        "covariance",
        arrays::array(
            py,
            &[6, 6],
            c.covariance.iter().flatten().copied().collect(),
        )?,
    )?;
    out.set_item(
        "singular_values",
        arrays::vector(py, c.identifiability.singular_values.to_vec()),
    )?;
    out.set_item("status", format!("{:?}", c.report.status))?;
    out.set_item("converged", c.converged())?;
    out.set_item("iterations", c.report.iterations)?;
    out.set_item("initial_cost", c.report.initial_cost)?;
    out.set_item("final_cost", c.report.final_cost)?;
    out.set_item("reduced_chi2", c.reduced_chi2)?;
    out.set_item("residuals", c.residuals)?;
    let ver = PyList::empty(py);
    for (b, a) in before.iter().zip(&after) {
        let d = PyDict::new(py);
        d.set_item("name", &b.name)?;
        d.set_item("max_u_z_before", b.max_u_z)?;
        d.set_item("max_u_z_after", a.max_u_z)?;
        d.set_item("max_phi_z_before", b.max_phi_z)?;
        d.set_item("max_phi_z_after", a.max_phi_z)?;
        ver.append(d)?;
    }
    out.set_item("verification", ver)?;
    out.set_item("reading", r.name())?;
    Ok(out)
}

/// The design search of section V (see `softskin.wren.design_search`).
#[pyfunction]
#[pyo3(
    signature = (levels=(3, 10, 3, 3, 8), refine=5, keep=10, materials=None, min_rotation_deg=15.0, max_translation=1e-4, pressure=1e5, reading="printed"),
    text_signature = "(levels=(3, 10, 3, 3, 8), refine=5, keep=10, materials=None, min_rotation_deg=15.0, max_translation=0.0001, pressure=100000.0, reading='printed')"
)]
#[allow(clippy::too_many_arguments)]
pub fn wren_design_search<'py>(
    py: Python<'py>,
    levels: (usize, usize, usize, usize, usize),
    refine: usize,
    keep: usize,
    materials: Option<&Bound<'py, PyDict>>,
    min_rotation_deg: f64,
    max_translation: f64,
    pressure: f64,
    reading: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let r = reading_of(reading)?;
    let m = materials_of(CALIBRATED, materials)?;
    let settings = SearchSettings {
        levels: [levels.0, levels.1, levels.2, levels.3, levels.4],
        refine,
        keep,
        goal: Goal {
            min_rotation: min_rotation_deg.to_radians(),
            max_translation,
            pressure,
        },
        shell: r.settings(),
        ..SearchSettings::default()
    };
    let found = py.detach(|| search(&m, &settings)).map_err(wren_error)?;
    let out = PyDict::new(py);
    let best = PyList::empty(py);
    for b in &found.best {
        let d = PyDict::new(py);
        d.set_item("design", design_dict(py, &b.design)?)?;
        d.set_item("max_abs_u_z", b.max_abs_u_z)?;
        d.set_item("max_abs_phi_z", b.max_abs_phi_z)?;
        d.set_item("u_z", b.u_z)?;
        d.set_item("phi_z", b.phi_z)?;
        d.set_item("score", b.score)?;
        d.set_item("feasible", b.feasible)?;
        best.append(d)?;
    }
    out.set_item("best", best)?;
    out.set_item("grid_evaluated", found.grid_evaluated)?;
    out.set_item("grid_feasible", found.grid_feasible)?;
    out.set_item("skipped", found.skipped)?;
    out.set_item("refine_evaluated", found.refine_evaluated)?;
    out.set_item("diverged", found.diverged)?;
    out.set_item("reading", r.name())?;
    Ok(out)
}

/// Registers the section IV-V functions (`wren_identify`, `wren_accuracy`,
/// `wren_calibrate`, `wren_design_search`).
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(wren_identify, m)?)?;
    m.add_function(wrap_pyfunction!(wren_accuracy, m)?)?;
    m.add_function(wrap_pyfunction!(wren_calibrate, m)?)?;
    m.add_function(wrap_pyfunction!(wren_design_search, m)?)?;
    Ok(())
}

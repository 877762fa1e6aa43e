//! `softskin.wren`: seed 002's rotary actuator (`softskin-wren`): the
//! incremental finite-difference shell model and the Fig. 3 kinematics.

use crate::arrays;
use crate::errors::ConvergenceError;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use softskin_wren::chamber::{Design, Materials};
use softskin_wren::kinematics::{fig3_family, Fig3Settings};
use softskin_wren::shell::{simulate, Settings};
use softskin_wren::WrenError;

/// A wren error as a Python exception: `ValueError` for bad inputs,
/// `ConvergenceError` for a run that diverged.
fn wren_error(e: WrenError) -> PyErr {
    match e {
        WrenError::Diverged { .. } => ConvergenceError::new_err(e.to_string()),
        _ => PyValueError::new_err(e.to_string()),
    }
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

/// Runs the finite-difference model (Table I materials) from 0 to
/// `pressure` (Pa) in `load_steps` steps on `nodes` nodes; returns a dict
/// of `(load_steps + 1,)` arrays `pressure` (Pa), `u_z` (m), `phi_z` (rad)
/// of the top, and the float `stability_number`.
#[pyfunction]
#[pyo3(signature = (theta0_deg=55.0, pressure=1e5, load_steps=200, nodes=21, design=None))]
pub fn wren_simulate<'py>(
    py: Python<'py>,
    theta0_deg: f64,
    pressure: f64,
    load_steps: usize,
    nodes: usize,
    design: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let d = design_of(theta0_deg.to_radians(), design)?;
    let settings = Settings {
        load_steps,
        nodes,
        pressure,
        ..Settings::default()
    };
    let sim = py
        .detach(|| simulate(&d, &Materials::TABLE1, &settings))
        .map_err(wren_error)?;
    let out = PyDict::new(py);
    out.set_item("pressure", arrays::vector(py, sim.pressure))?;
    out.set_item("u_z", arrays::vector(py, sim.u_z))?;
    out.set_item("phi_z", arrays::vector(py, sim.phi_z))?;
    out.set_item("stability_number", sim.stability_number)?;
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
        s.theta0 = t.iter().map(|x| x.to_radians()).collect();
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

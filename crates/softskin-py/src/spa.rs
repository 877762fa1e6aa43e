//! `softskin.spa.reduced_order`: seed 001's PneuNet reduced-order bending
//! model (`softskin-spa`): the moment balance per pressure, on numpy arrays.

use crate::arrays;
use crate::errors::ConvergenceError;
use crate::sizes;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use softskin_core::materials::{Material, Yeoh};
use softskin_spa::{bend, linear_angle, BendingCalibration, BendingSettings, PneuNet, SpaError};

/// An spa error as a Python exception: `ConvergenceError` for a solve that
/// did not converge, `ValueError` for bad inputs.
fn spa_error(e: SpaError) -> PyErr {
    match e {
        SpaError::NotConverged { .. } | SpaError::NoBracket { .. } => {
            ConvergenceError::new_err(e.to_string())
        }
        _ => PyValueError::new_err(e.to_string()),
    }
}

const GEOMETRY_FIELDS: &str = "length, height, width, n_chambers, wall, base, gap, end";

/// The default PneuNet with the fields of `geometry` (SI) replacing its
/// values.
fn geometry_of(geometry: Option<&Bound<'_, PyDict>>) -> PyResult<PneuNet> {
    let mut g = PneuNet::default();
    let Some(kw) = geometry else {
        return Ok(g);
    };
    for (k, v) in kw.iter() {
        let key: String = k
            .extract()
            .map_err(|_| PyValueError::new_err("geometry: keys must be strings"))?;
        if key == "n_chambers" {
            g.n_chambers = v.extract().map_err(|_| {
                PyValueError::new_err("geometry.n_chambers: expected a non-negative integer")
            })?;
            continue;
        }
        let x: f64 = v
            .extract()
            .map_err(|_| PyValueError::new_err(format!("geometry.{key}: expected a number")))?;
        let slot = match key.as_str() {
            "length" => &mut g.length,
            "height" => &mut g.height,
            "width" => &mut g.width,
            "wall" => &mut g.wall,
            "base" => &mut g.base,
            "gap" => &mut g.gap,
            "end" => &mut g.end,
            _ => {
                return Err(PyValueError::new_err(format!(
                    "geometry: unknown field {key:?}; the fields are {GEOMETRY_FIELDS}"
                )))
            }
        };
        *slot = x;
    }
    Ok(g)
}

/// The calibration factors of the moment balance fitted against the FEM
/// runs (`softskin_spa::BendingCalibration::FEM`), as a dict.
#[pyfunction]
pub fn spa_calibration(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("pressure_factor", BendingCalibration::FEM.pressure_factor)?;
    d.set_item("strain_factor", BendingCalibration::FEM.strain_factor)?;
    Ok(d)
}

/// Solves the moment balance at each pressure (Pa) for the default
/// PneuNet with `geometry`'s fields (m) replacing its values, in the preset
/// `material` or the Yeoh solid `yeoh = (C1, C2, C3)` (Pa), with the FEM
/// calibration unless `pressure_factor` / `strain_factor` are given.
/// Returns a dict of `(n,)` arrays: `pressure` (Pa), `angle` (rad),
/// `curvature` (1/m), `tip` (`(n, 2)`, m: dx, dz), `tip_displacement` (m),
/// `top_strain`, `top_stress` (Pa), `pressure_moment`, `wall_moment`
/// (N m), `linear_angle` (rad, the small-pressure closed form),
/// `iterations`, `residual`.
#[pyfunction]
#[pyo3(signature = (pressures, material="dragonskin10", yeoh=None, geometry=None, pressure_factor=None, strain_factor=None))]
pub fn spa_bend<'py>(
    py: Python<'py>,
    pressures: &Bound<'py, PyAny>,
    material: &str,
    yeoh: Option<(f64, f64, f64)>,
    geometry: Option<&Bound<'py, PyDict>>,
    pressure_factor: Option<f64>,
    strain_factor: Option<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let p = arrays::reals(pressures, "pressures")?;
    let m: Material = match yeoh {
        Some((c1, c2, c3)) => Material::Yeoh(
            Yeoh::new(c1, c2, c3).map_err(|e| PyValueError::new_err(format!("yeoh: {e}")))?,
        ),
        None => Material::preset(material).map_err(|e| PyValueError::new_err(e.to_string()))?,
    };
    let g = geometry_of(geometry)?;
    let cal = BendingCalibration {
        pressure_factor: pressure_factor.unwrap_or(BendingCalibration::FEM.pressure_factor),
        strain_factor: strain_factor.unwrap_or(BendingCalibration::FEM.strain_factor),
    };
    let data = p.data;
    let n = data.len();
    let mut out = sizes::buffer("pressures (the bendings)", n)?;
    py.detach(|| {
        for &pr in &data {
            let b = bend(&g, &m, pr, &cal, &BendingSettings::default())?;
            out.push((b, linear_angle(&g, &m, pr, &cal)?));
        }
        Ok::<(), SpaError>(())
    })
    .map_err(spa_error)?;
    let col = |f: &dyn Fn(&softskin_spa::Bending) -> f64| -> PyResult<Vec<f64>> {
        sizes::collect("pressures", n, out.iter().map(|(b, _)| f(b)))
    };
    let d = PyDict::new(py);
    d.set_item("pressure", arrays::vector(py, col(&|b| b.pressure)?))?;
    d.set_item("angle", arrays::vector(py, col(&|b| b.angle)?))?;
    d.set_item("curvature", arrays::vector(py, col(&|b| b.curvature)?))?;
    let tip = sizes::collect("pressures", 2 * n, out.iter().flat_map(|(b, _)| b.tip))?;
    d.set_item("tip", arrays::array(py, &[n, 2], tip)?)?;
    d.set_item(
        "tip_displacement",
        arrays::vector(py, col(&|b| b.tip_displacement)?),
    )?;
    d.set_item("top_strain", arrays::vector(py, col(&|b| b.top_strain)?))?;
    d.set_item("top_stress", arrays::vector(py, col(&|b| b.top_stress)?))?;
    d.set_item(
        "pressure_moment",
        arrays::vector(py, col(&|b| b.pressure_moment)?),
    )?;
    d.set_item("wall_moment", arrays::vector(py, col(&|b| b.wall_moment)?))?;
    let linear = sizes::collect("pressures", n, out.iter().map(|(_, l)| *l))?;
    d.set_item("linear_angle", arrays::vector(py, linear))?;
    d.set_item(
        "iterations",
        arrays::vector(py, col(&|b| b.iterations as f64)?),
    )?;
    d.set_item("residual", arrays::vector(py, col(&|b| b.residual)?))?;
    Ok(d)
}

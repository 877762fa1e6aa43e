//! `softskin.materials`: the host silicones' hyperelastic laws
//! (`softskin_core::materials`), evaluated on floats or numpy arrays, and
//! their fit to stress-stretch curves (`softskin_fit::material_fit`).

use crate::arrays::{self, reals};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyFloat, PyList};
use softskin_core::materials::{
    presets, Hyperelastic, Material, MaterialError, Mode, OgdenConvention, PRESETS,
};
use softskin_fit::material_fit::{self, Curve, FitResult, FitSettings, Law, MaterialFitError};

fn material_error(e: MaterialError) -> PyErr {
    PyValueError::new_err(e.to_string())
}

fn mode_of(name: &str) -> PyResult<Mode> {
    match name.to_ascii_lowercase().as_str() {
        "uniaxial" => Ok(Mode::Uniaxial),
        "biaxial" | "equibiaxial" => Ok(Mode::Equibiaxial),
        "planar" => Ok(Mode::Planar),
        _ => Err(PyValueError::new_err(format!(
            "mode: expected \"uniaxial\", \"biaxial\" (\"equibiaxial\") or \"planar\", got {name:?}"
        ))),
    }
}

/// A preset host material: an incompressible isotropic hyperelastic law
/// with its constants (Pa).
#[pyclass(name = "Material", module = "softskin._softskin", frozen)]
pub struct HostMaterial {
    name: String,
    product: String,
    source: String,
    estimate: bool,
    stretch_range: [f64; 2],
    material: Material,
}

impl HostMaterial {
    /// `f(stretch)` elementwise: a float for a scalar, an array of the
    /// same shape otherwise. The first bad stretch is a `ValueError`.
    fn map<'py>(
        &self,
        py: Python<'py>,
        stretch: &Bound<'py, PyAny>,
        f: impl Fn(&Material, f64) -> Result<f64, MaterialError> + Send + Sync,
    ) -> PyResult<Bound<'py, PyAny>> {
        let r = reals(stretch, "stretch")?;
        let m = self.material;
        let mut out = r.data;
        // in place: the copy of the argument is the result (no second buffer)
        py.detach(|| {
            out.iter_mut().try_for_each(|l| {
                *l = f(&m, *l)?;
                Ok(())
            })
        })
        .map_err(material_error)?;
        if r.shape.is_empty() {
            Ok(PyFloat::new(py, out.first().copied().unwrap_or(f64::NAN)).into_any())
        } else {
            arrays::array(py, &r.shape, out)
        }
    }
}

#[pymethods]
impl HostMaterial {
    /// The preset's name (`"dragonskin10"`, ...).
    #[getter]
    fn name(&self) -> &str {
        &self.name
    }
    /// The law's name (`"Yeoh"`, `"neo-Hookean"`, ...).
    #[getter]
    fn law(&self) -> &'static str {
        self.material.law()
    }
    /// The product (`"Smooth-On Dragon Skin 10"`, ...).
    #[getter]
    fn product(&self) -> &str {
        &self.product
    }
    /// Where the constants come from.
    #[getter]
    fn source(&self) -> &str {
        &self.source
    }
    /// True when the constants are an estimate, not a published fit.
    #[getter]
    fn estimate(&self) -> bool {
        self.estimate
    }
    /// The uniaxial stretches `(min, max)` the preset is meant for.
    #[getter]
    fn stretch_range(&self) -> (f64, f64) {
        (self.stretch_range[0], self.stretch_range[1])
    }
    /// Small-strain shear modulus `mu0` (Pa).
    #[getter]
    fn mu0(&self) -> f64 {
        self.material.mu0()
    }
    /// Small-strain Young's modulus `E0 = 3 mu0` (Pa).
    #[getter]
    fn e0(&self) -> f64 {
        self.material.e0()
    }
    /// Uniaxial nominal stress (Pa) at `stretch` (float or array).
    fn uniaxial_stress<'py>(
        &self,
        py: Python<'py>,
        stretch: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.map(py, stretch, |m, l| m.uniaxial(l))
    }
    /// Equibiaxial nominal stress (Pa) per loaded direction at `stretch`.
    fn biaxial_stress<'py>(
        &self,
        py: Python<'py>,
        stretch: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.map(py, stretch, |m, l| m.biaxial(l))
    }
    /// Planar (pure shear) nominal stress (Pa) at `stretch`.
    fn planar_stress<'py>(
        &self,
        py: Python<'py>,
        stretch: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.map(py, stretch, |m, l| m.planar(l))
    }
    /// Nominal stress (Pa) of `mode` ("uniaxial", "biaxial", "planar").
    fn stress<'py>(
        &self,
        py: Python<'py>,
        mode: &str,
        stretch: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let mode = mode_of(mode)?;
        self.map(py, stretch, move |m, l| m.nominal_stress(mode, l))
    }
    /// Tangent modulus `dP/dl` (Pa) of `mode` at `stretch`, exact.
    fn tangent<'py>(
        &self,
        py: Python<'py>,
        mode: &str,
        stretch: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let mode = mode_of(mode)?;
        self.map(py, stretch, move |m, l| m.tangent(mode, l))
    }
    /// Strain energy density `W` (Pa) at principal stretches `(3,)` (a
    /// float) or `(N, 3)` (an `(N,)` array), `l1 l2 l3 = 1`.
    fn energy<'py>(
        &self,
        py: Python<'py>,
        stretches: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (mut out, n, single) = reals(stretches, "stretches")?.rows(3)?;
        let m = self.material;
        // in place: row i's energy goes to slot i of the copy (i <= 3 i)
        py.detach(|| {
            for i in 0..n {
                let s = [out[3 * i], out[3 * i + 1], out[3 * i + 2]];
                out[i] = m.energy(s)?;
            }
            out.truncate(n);
            Ok(())
        })
        .map_err(material_error)?;
        if single {
            Ok(PyFloat::new(py, out.first().copied().unwrap_or(f64::NAN)).into_any())
        } else {
            arrays::array(py, &[n], out)
        }
    }
    /// Fits `law` to `curves` (see `softskin.materials.fit`); a dict with
    /// the fitted `Material` and the fit's statistics, solver report and
    /// checks. Bad input is a `ValueError` naming the field.
    #[staticmethod]
    #[pyo3(signature = (law, curves, terms=1, convention="classic", max_iters=200, ogden_starts=4))]
    fn fit<'py>(
        py: Python<'py>,
        law: &str,
        curves: &Bound<'py, PyAny>,
        terms: usize,
        convention: &str,
        max_iters: u64,
        ogden_starts: usize,
    ) -> PyResult<Bound<'py, PyDict>> {
        let law = law_of(law, terms, convention)?;
        let curves = curves_of(curves)?;
        let settings = FitSettings {
            max_iters,
            ogden_starts,
            ..FitSettings::default()
        };
        let r = py
            .detach(|| material_fit::fit(law, &curves, &settings))
            .map_err(fit_error)?;
        fit_dict(py, &r)
    }
    fn __repr__(&self) -> String {
        format!(
            "Material(name={:?}, law={:?}, e0={})",
            self.name,
            self.material.law(),
            self.material.e0()
        )
    }
}

/// The preset material `name` (ASCII case ignored).
#[pyfunction]
pub fn material_preset(name: &str) -> PyResult<HostMaterial> {
    let p = presets::find(name).map_err(material_error)?;
    Ok(HostMaterial {
        name: p.name.into(),
        product: p.product.into(),
        source: p.source.into(),
        estimate: p.estimate,
        stretch_range: p.stretch_range,
        material: p.material,
    })
}

/// The material presets' names, in table order.
#[pyfunction]
pub fn material_names() -> Vec<&'static str> {
    PRESETS.iter().map(|p| p.name).collect()
}

fn fit_error(e: MaterialFitError) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// The law named `name` (`"neo-hookean"`, `"mooney-rivlin"`, `"yeoh"`,
/// `"ogden"`; `_` or no separator also accepted), with `terms` and
/// `convention` (`"classic"`, `"abaqus"`) for Ogden.
fn law_of(name: &str, terms: usize, convention: &str) -> PyResult<Law> {
    let key: String = name
        .to_ascii_lowercase()
        .chars()
        .filter(|c| c.is_ascii_alphanumeric())
        .collect();
    let convention = match convention.to_ascii_lowercase().as_str() {
        "classic" => OgdenConvention::Classic,
        "abaqus" => OgdenConvention::Abaqus,
        _ => {
            return Err(PyValueError::new_err(format!(
                "convention: expected \"classic\" or \"abaqus\", got {convention:?}"
            )))
        }
    };
    match key.as_str() {
        "neohookean" => Ok(Law::NeoHookean),
        "mooneyrivlin" => Ok(Law::MooneyRivlin),
        "yeoh" => Ok(Law::Yeoh),
        "ogden" => Ok(Law::Ogden { terms, convention }),
        _ => Err(PyValueError::new_err(format!(
            "law: expected \"neo-hookean\", \"mooney-rivlin\", \"yeoh\" or \"ogden\", got {name:?}"
        ))),
    }
}

/// `curves`: a sequence of `(mode, stretch, stress)` or `(mode, stretch,
/// stress, sigma)` with 1-D arrays and `sigma` a float, an array or None.
fn curves_of(curves: &Bound<'_, PyAny>) -> PyResult<Vec<Curve>> {
    let mut out = Vec::new();
    for (i, item) in curves.try_iter()?.enumerate() {
        let item = item?;
        let n = item.len().unwrap_or(0);
        if n != 3 && n != 4 {
            return Err(PyValueError::new_err(format!(
                "curves[{i}]: expected (mode, stretch, stress) or (mode, stretch, stress, sigma)"
            )));
        }
        let mode = mode_of(&item.get_item(0)?.extract::<String>()?)?;
        let stretch = one_d(reals(&item.get_item(1)?, "stretch")?, i)?;
        let stress = one_d(reals(&item.get_item(2)?, "stress")?, i)?;
        let mut c = Curve::new(mode, stretch, stress);
        if n == 4 {
            let s = item.get_item(3)?;
            if !s.is_none() {
                let r = reals(&s, "sigma")?;
                c = if r.shape.is_empty() {
                    let v = r.data.first().copied().unwrap_or(f64::NAN);
                    c.with_sigma(v)
                } else {
                    c.with_sigmas(one_d(r, i)?)
                };
            }
        }
        out.push(c);
    }
    Ok(out)
}

/// A 1-D (or scalar: one point) array argument of curve `i`.
fn one_d(r: arrays::Reals, i: usize) -> PyResult<Vec<f64>> {
    if r.shape.len() > 1 {
        return Err(PyValueError::new_err(format!(
            "curves[{i}].{}: expected a 1-D array, got {} dimensions",
            r.name,
            r.shape.len()
        )));
    }
    Ok(r.data)
}

fn convention_name(c: OgdenConvention) -> &'static str {
    match c {
        OgdenConvention::Classic => "classic",
        OgdenConvention::Abaqus => "abaqus",
    }
}

/// The fit as a dict (see `python/softskin/_softskin.pyi`).
fn fit_dict<'py>(py: Python<'py>, r: &FitResult) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let uni = r.ranges.iter().find(|g| g.mode == Mode::Uniaxial);
    let range = match uni {
        Some(g) => [g.min, g.max],
        None => r.drucker.range,
    };
    let material = HostMaterial {
        name: "fit".into(),
        product: format!("{} fitted to {} points", r.material.law(), r.points),
        source: format!("softskin-fit material_fit: {}", r.solver.method),
        estimate: false,
        stretch_range: range,
        material: r.material,
    };
    d.set_item("material", Py::new(py, material)?)?;
    d.set_item("law", r.material.law())?;
    d.set_item(
        "convention",
        match r.law {
            Law::Ogden { convention, .. } => Some(convention_name(convention)),
            _ => None,
        },
    )?;
    let p = r.parameters.len();
    let names: Vec<&str> = r.parameters.iter().map(|q| q.name).collect();
    let units: Vec<&str> = r.parameters.iter().map(|q| q.unit).collect();
    d.set_item("names", names)?;
    d.set_item("units", units)?;
    d.set_item("values", arrays::vector(py, r.values()))?;
    d.set_item("std", arrays::vector(py, r.std()))?;
    let cov: Vec<f64> = (0..p)
        .flat_map(|i| (0..p).map(move |j| (i, j)))
        .map(|(i, j)| r.covariance.get((i, j)).copied().unwrap_or(f64::NAN))
        .collect();
    d.set_item("covariance", arrays::array(py, &[p, p], cov)?)?;
    d.set_item("points", r.points)?;
    d.set_item("sigma_given", r.sigma_given)?;
    d.set_item("residual_variance", r.residual_variance)?;
    d.set_item("rms", r.rms)?;
    d.set_item("r2", r.r2)?;
    let s = PyDict::new(py);
    s.set_item("method", r.solver.method)?;
    s.set_item("status", &r.solver.status)?;
    s.set_item("converged", r.solver.converged)?;
    s.set_item("iterations", r.solver.iterations)?;
    s.set_item("cost", r.solver.cost)?;
    s.set_item("final_step", r.solver.final_step)?;
    s.set_item("starts", r.solver.starts)?;
    d.set_item("solver", s)?;
    d.set_item("stable", r.drucker.stable)?;
    let unstable = PyList::empty(py);
    for u in &r.drucker.unstable {
        unstable.append((u.mode.name(), u.stretch, u.tangent))?;
    }
    let dr = PyDict::new(py);
    dr.set_item("range", (r.drucker.range[0], r.drucker.range[1]))?;
    dr.set_item("points_per_mode", r.drucker.points_per_mode)?;
    dr.set_item("unstable", unstable)?;
    d.set_item("drucker", dr)?;
    let ranges = PyDict::new(py);
    for g in &r.ranges {
        ranges.set_item(g.mode.name(), (g.min, g.max))?;
    }
    d.set_item("ranges", ranges)?;
    d.set_item("inadmissible", r.inadmissible.map(|e| e.to_string()))?;
    d.set_item("warnings", r.warnings.clone())?;
    Ok(d)
}

//! `softskin.materials`: the host silicones' hyperelastic laws
//! (`softskin_core::materials`), evaluated on floats or numpy arrays.

use crate::arrays::{self, reals};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyFloat;
use softskin_core::materials::{presets, Hyperelastic, Material, MaterialError, Mode, PRESETS};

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
    name: &'static str,
    product: &'static str,
    source: &'static str,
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
        let data = r.data;
        let out = py
            .detach(|| {
                data.iter()
                    .map(|&l| f(&m, l))
                    .collect::<Result<Vec<_>, _>>()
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
    fn name(&self) -> &'static str {
        self.name
    }
    /// The law's name (`"Yeoh"`, `"neo-Hookean"`, ...).
    #[getter]
    fn law(&self) -> &'static str {
        self.material.law()
    }
    /// The product (`"Smooth-On Dragon Skin 10"`, ...).
    #[getter]
    fn product(&self) -> &'static str {
        self.product
    }
    /// Where the constants come from.
    #[getter]
    fn source(&self) -> &'static str {
        self.source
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
        let (data, n, single) = reals(stretches, "stretches")?.rows(3)?;
        let m = self.material;
        let out = py
            .detach(|| {
                data.chunks_exact(3)
                    .map(|s| m.energy([s[0], s[1], s[2]]))
                    .collect::<Result<Vec<_>, _>>()
            })
            .map_err(material_error)?;
        if single {
            Ok(PyFloat::new(py, out.first().copied().unwrap_or(f64::NAN)).into_any())
        } else {
            arrays::array(py, &[n], out)
        }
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
        name: p.name,
        product: p.product,
        source: p.source,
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

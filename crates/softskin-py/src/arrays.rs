//! numpy in and out: every array argument goes through [`reals`] or
//! [`flags`], which accept anything `numpy.asarray` accepts (lists, tuples,
//! scalars, non-contiguous views: copied), refuse non-real dtypes with a
//! `TypeError` naming the argument, and leave shape checks to the caller
//! ([`Reals::vector`], [`Reals::rows`]), whose `ValueError`s name the
//! argument and the expected shape. The copy is allocated fallibly
//! ([`crate::sizes::buffer`]): a view too large to copy (a broadcast array
//! of 10**9 rows takes no memory until copied) is a `MemoryError` naming
//! the argument, not an abort.

use crate::sizes;
use numpy::{
    ndarray::Array, IntoPyArray, PyArrayDescrMethods, PyReadonlyArrayDyn, PyUntypedArray,
    PyUntypedArrayMethods,
};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;

/// A real array argument, copied out of Python: its shape and its values in
/// C order.
pub struct Reals {
    /// The argument's name, for messages.
    pub name: &'static str,
    /// The shape.
    pub shape: Vec<usize>,
    /// The values, C order.
    pub data: Vec<f64>,
}

fn as_numpy<'py>(obj: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyUntypedArray>> {
    if let Ok(a) = obj.cast::<PyUntypedArray>() {
        return Ok(a.clone());
    }
    let np = obj.py().import("numpy")?;
    let a = np.call_method1("asarray", (obj,))?;
    Ok(a.cast_into::<PyUntypedArray>()?)
}

fn shape_text(shape: &[usize]) -> String {
    match shape {
        [n] => format!("({n},)"),
        _ => format!(
            "({})",
            shape
                .iter()
                .map(|n| n.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// `obj` as float64 values: integer and floating dtypes are converted,
/// anything else (bool, complex, strings, objects) is a `TypeError`.
pub fn reals(obj: &Bound<'_, PyAny>, name: &'static str) -> PyResult<Reals> {
    let arr = as_numpy(obj).map_err(|e| {
        PyTypeError::new_err(format!("{name}: expected an array of real numbers ({e})"))
    })?;
    let dtype = arr.dtype();
    let kind = dtype.kind();
    if !matches!(kind, b'f' | b'i' | b'u') {
        return Err(PyTypeError::new_err(format!(
            "{name}: expected an array of real numbers (float64), got dtype {}",
            dtype.str()?
        )));
    }
    let arr: Bound<'_, PyAny> = if kind == b'f' && dtype.itemsize() == 8 {
        arr.into_any()
    } else {
        arr.call_method1("astype", ("float64",))?
    };
    let ro: PyReadonlyArrayDyn<'_, f64> = arr.extract().map_err(|e: PyErr| {
        PyTypeError::new_err(format!("{name}: expected a float64 array ({e})"))
    })?;
    let view = ro.as_array();
    Ok(Reals {
        name,
        shape: view.shape().to_vec(),
        data: sizes::collect(name, view.len(), view.iter().copied())?,
    })
}

/// `obj` as booleans (dtype bool, or a list of bools).
pub fn flags(obj: &Bound<'_, PyAny>, name: &'static str) -> PyResult<(Vec<usize>, Vec<bool>)> {
    let arr = as_numpy(obj).map_err(|e| {
        PyTypeError::new_err(format!("{name}: expected an array of booleans ({e})"))
    })?;
    let dtype = arr.dtype();
    if dtype.kind() != b'b' {
        return Err(PyTypeError::new_err(format!(
            "{name}: expected an array of booleans (dtype bool), got dtype {}",
            dtype.str()?
        )));
    }
    let ro: PyReadonlyArrayDyn<'_, bool> = arr.into_any().extract()?;
    let view = ro.as_array();
    let data = sizes::collect(name, view.len(), view.iter().copied())?;
    Ok((view.shape().to_vec(), data))
}

impl Reals {
    /// The values of a 1-D argument of length `n`.
    pub fn vector(self, n: usize) -> PyResult<Vec<f64>> {
        if self.shape.len() != 1 || self.shape[0] != n {
            return Err(PyValueError::new_err(format!(
                "{}: expected shape ({n},), got {}",
                self.name,
                shape_text(&self.shape)
            )));
        }
        Ok(self.data)
    }

    /// The rows of a 2-D argument `(N, n)`, or of a 1-D argument of length
    /// `n` as one row (then `single` is true).
    pub fn rows(self, n: usize) -> PyResult<(Vec<f64>, usize, bool)> {
        match self.shape.as_slice() {
            [m] if *m == n => Ok((self.data, 1, true)),
            [rows, m] if *m == n => Ok((self.data, *rows, false)),
            _ => Err(PyValueError::new_err(format!(
                "{}: expected shape ({n},) or (N, {n}), got {}",
                self.name,
                shape_text(&self.shape)
            ))),
        }
    }

    /// The rows of a 2-D argument `(N, n)`.
    pub fn matrix(self, n: usize) -> PyResult<(Vec<f64>, usize)> {
        match self.shape.as_slice() {
            [rows, m] if *m == n => Ok((self.data, *rows)),
            _ => Err(PyValueError::new_err(format!(
                "{}: expected shape (N, {n}), got {}",
                self.name,
                shape_text(&self.shape)
            ))),
        }
    }
}

/// A new numpy array of `shape` from C-ordered `data`.
pub fn array<'py>(py: Python<'py>, shape: &[usize], data: Vec<f64>) -> PyResult<Bound<'py, PyAny>> {
    let a = Array::from_shape_vec(shape.to_vec(), data)
        .map_err(|e| PyValueError::new_err(format!("internal shape error: {e}")))?;
    Ok(a.into_pyarray(py).into_any())
}

/// A new 1-D numpy array.
pub fn vector<'py>(py: Python<'py>, data: Vec<f64>) -> Bound<'py, PyAny> {
    data.into_pyarray(py).into_any()
}

/// A new 1-D numpy bool array.
pub fn bools<'py>(py: Python<'py>, data: Vec<bool>) -> Bound<'py, PyAny> {
    data.into_pyarray(py).into_any()
}

//! Rust errors -> Python exceptions, with the Rust message: `ValueError`
//! for bad values, `OSError` (its `FileNotFoundError`, ... subclasses) for
//! files, `softskin.ConvergenceError` (a `RuntimeError`) for a solve that
//! did not converge.

use pyo3::exceptions::{
    PyFileNotFoundError, PyIsADirectoryError, PyOSError, PyPermissionError, PyRuntimeError,
    PyValueError,
};
use pyo3::prelude::*;
use softskin_core::control::ControlError;
use softskin_core::estimate::EstimateError;
use softskin_core::mechanics::MechanicsError;
use softskin_model::ModelError;
use softskin_replay::ReplayError;

pyo3::create_exception!(
    _softskin,
    ConvergenceError,
    PyRuntimeError,
    "A solve (mechanics, estimate, control) did not converge; the message says how it ended."
);

/// A model-file error as a Python exception.
pub fn model(e: ModelError) -> PyErr {
    match &e {
        ModelError::Io { source, .. } => io_error(source.kind(), e.to_string()),
        _ => PyValueError::new_err(e.to_string()),
    }
}

fn io_error(kind: std::io::ErrorKind, msg: String) -> PyErr {
    match kind {
        std::io::ErrorKind::NotFound => PyFileNotFoundError::new_err(msg),
        std::io::ErrorKind::PermissionDenied => PyPermissionError::new_err(msg),
        std::io::ErrorKind::IsADirectory => PyIsADirectoryError::new_err(msg),
        _ => PyOSError::new_err(msg),
    }
}

/// A log-reading error as a Python exception: `OSError` (and its
/// subclasses) for a file that cannot be opened or read, `ValueError` for
/// one that is not MCAP (or anything else).
pub fn replay(e: ReplayError) -> PyErr {
    match &e {
        ReplayError::Io { source, .. } => io_error(source.kind(), e.to_string()),
        _ => PyValueError::new_err(e.to_string()),
    }
}

/// A mechanics error as a Python exception.
pub fn mechanics(e: MechanicsError) -> PyErr {
    match e {
        MechanicsError::Input(_) => PyValueError::new_err(e.to_string()),
        MechanicsError::NotConverged { .. } => ConvergenceError::new_err(e.to_string()),
    }
}

/// An estimator error as a Python exception.
pub fn estimate(e: EstimateError) -> PyErr {
    match e {
        EstimateError::NotConverged { .. } => ConvergenceError::new_err(e.to_string()),
        _ => PyValueError::new_err(e.to_string()),
    }
}

/// A controller error as a Python exception.
pub fn control(e: ControlError) -> PyErr {
    match e {
        ControlError::NotConverged { .. } | ControlError::Mechanics => {
            ConvergenceError::new_err(e.to_string())
        }
        _ => PyValueError::new_err(e.to_string()),
    }
}

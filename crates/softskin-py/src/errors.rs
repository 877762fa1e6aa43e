//! Rust errors -> Python exceptions, with the Rust message: `ValueError`
//! for bad values (a size over its documented cap among them), `OSError`
//! (its `FileNotFoundError`, ... subclasses) for files,
//! `softskin.ConvergenceError` (a `RuntimeError`) for a solve that did not
//! converge, `MemoryError` for a buffer the system would not give.

use pyo3::exceptions::{
    PyFileExistsError, PyFileNotFoundError, PyIsADirectoryError, PyMemoryError, PyOSError,
    PyPermissionError, PyRuntimeError, PyValueError,
};
use pyo3::prelude::*;
use softskin_core::control::ControlError;
use softskin_core::estimate::EstimateError;
use softskin_core::mechanics::MechanicsError;
use softskin_files::FileError;
use softskin_model::ModelError;
use softskin_replay::ReplayError;

pyo3::create_exception!(
    _softskin,
    ConvergenceError,
    PyRuntimeError,
    "A solve (mechanics, estimate, control) did not converge; the message says how it ended."
);

/// A model-file error as a Python exception: `FileNotFoundError` for a
/// name that is neither a preset nor a file (the message lists the
/// presets), `OSError` for a file that cannot be read, `ValueError` else.
pub fn model(e: ModelError) -> PyErr {
    model_for(e, None)
}

/// [`model`], the message prefixed with the argument's name (`"model: "`).
pub fn model_for(e: ModelError, arg: Option<&str>) -> PyErr {
    let msg = match arg {
        Some(a) => format!("{a}: {e}"),
        None => e.to_string(),
    };
    match &e {
        ModelError::Io { source, .. } | ModelError::NoSuchModel { source, .. } => {
            io_error(source.kind(), msg)
        }
        _ => PyValueError::new_err(msg),
    }
}

/// A size argument over its documented cap (see [`crate::sizes`]): a
/// `ValueError` naming the argument, its value and the cap (with the bytes
/// the cap implies).
pub fn over_cap(what: &str, value: usize, cap: usize, bytes_each: usize) -> PyErr {
    PyValueError::new_err(format!(
        "{what}: must be at most {cap} ({} bytes), got {value}",
        cap.saturating_mul(bytes_each)
    ))
}

/// A buffer of `count` values of `bytes_each` bytes for `what` that the
/// system would not give (or whose size overflows): a `MemoryError` naming
/// the argument and the size asked for.
pub fn out_of_memory(what: &str, count: usize, bytes_each: usize) -> PyErr {
    let bytes = match count.checked_mul(bytes_each) {
        Some(b) => b.to_string(),
        None => format!("more than {}", usize::MAX),
    };
    PyMemoryError::new_err(format!(
        "{what}: cannot allocate {count} values ({bytes} bytes)"
    ))
}

/// A buffer of `a x b` values for `what` whose count overflows: a
/// `MemoryError` naming the argument and the sizes.
pub fn size_overflow(what: &str, a: usize, b: usize) -> PyErr {
    PyMemoryError::new_err(format!(
        "{what}: cannot allocate {a} x {b} values (the count overflows)"
    ))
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
        ReplayError::Output(f) => match f {
            FileError::Io { source, .. } => io_error(source.kind(), e.to_string()),
            FileError::NoInput { .. } => io_error(std::io::ErrorKind::NotFound, e.to_string()),
            FileError::InputNotFile { kind, .. } if *kind == softskin_files::FOLDER => {
                io_error(std::io::ErrorKind::IsADirectory, e.to_string())
            }
            FileError::InputNotFile { .. } => PyOSError::new_err(e.to_string()),
            FileError::Exists { .. } => PyFileExistsError::new_err(e.to_string()),
            _ => PyValueError::new_err(e.to_string()),
        },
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

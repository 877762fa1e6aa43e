//! # softskin-py
//!
//! The Python module `softskin._softskin` (pyo3, rust-numpy): thin wrappers
//! of `softskin-model`, `softskin-core`, `softskin-fit` and `softskin-replay`
//! (`read_log`, `replay`) on numpy arrays. The Python
//! package `python/softskin` re-exports it and adds the papers' data and
//! the plots; its stubs (`_softskin.pyi`) document every name here.
//!
//! Conventions: arrays in are anything `numpy.asarray` takes (copied, so
//! views and non-contiguous arrays are fine), real dtypes only; arrays out
//! are new float64 arrays. Compute runs with the GIL released
//! (`Python::detach`), batch functions loop in Rust. Errors keep the Rust
//! message: `ValueError` for bad values, `OSError` for files,
//! `ConvergenceError` (a `RuntimeError`) for a solve that did not converge.
//! Sizes are checked before anything is allocated (`sizes`): a count over
//! its documented cap is a `ValueError`, a buffer the system will not give
//! a `MemoryError`, never an abort.
#![forbid(unsafe_code)]

mod arrays;
mod chain;
mod chain_control;
mod chain_estimate;
mod closed_loop;
mod control;
mod errors;
mod estimate;
mod fit;
mod log;
mod materials;
mod model;
mod paper;
mod replay;
mod sizes;
mod spa;
mod tracking;
mod wren;

use pyo3::prelude::*;

#[pymodule]
fn _softskin(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("MAX_RIM_MARKERS", sizes::MAX_RIM_MARKERS)?;
    m.add("MAX_CENTERLINE_POINTS", sizes::MAX_CENTERLINE_POINTS)?;
    m.add(
        "ConvergenceError",
        m.py().get_type::<errors::ConvergenceError>(),
    )?;
    m.add_class::<model::Model>()?;
    m.add_class::<chain::Chain>()?;
    m.add_class::<chain_control::ChainController>()?;
    m.add_class::<chain_estimate::ChainEstimator>()?;
    m.add_function(wrap_pyfunction!(chain::chain_presets, m)?)?;
    m.add_class::<model::MechanicsResult>()?;
    m.add_class::<estimate::Estimator>()?;
    m.add_class::<estimate::Estimate>()?;
    m.add_class::<control::Controller>()?;
    m.add_class::<control::Command>()?;
    m.add_function(wrap_pyfunction!(estimate::estimate_batch, m)?)?;
    m.add_function(wrap_pyfunction!(log::read_log, m)?)?;
    m.add_function(wrap_pyfunction!(replay::replay, m)?)?;
    m.add_function(wrap_pyfunction!(closed_loop::closed_loop, m)?)?;
    m.add_function(wrap_pyfunction!(tracking::tracking_error, m)?)?;
    m.add_function(wrap_pyfunction!(model::presets, m)?)?;
    m.add_function(wrap_pyfunction!(model::preset_source, m)?)?;
    m.add_function(wrap_pyfunction!(paper::paper_files, m)?)?;
    m.add_function(wrap_pyfunction!(paper::paper_parse, m)?)?;
    m.add_function(wrap_pyfunction!(paper::paper_tolerances, m)?)?;
    m.add_function(wrap_pyfunction!(paper::paper_judge, m)?)?;
    m.add_function(wrap_pyfunction!(paper::paper_compare, m)?)?;
    m.add_function(wrap_pyfunction!(paper::paper_source, m)?)?;
    m.add_function(wrap_pyfunction!(paper::paper_table, m)?)?;
    m.add_function(wrap_pyfunction!(paper::paper_max_travel, m)?)?;
    m.add_class::<materials::HostMaterial>()?;
    m.add_function(wrap_pyfunction!(materials::material_preset, m)?)?;
    m.add_function(wrap_pyfunction!(materials::material_names, m)?)?;
    m.add_function(wrap_pyfunction!(spa::spa_bend, m)?)?;
    m.add_function(wrap_pyfunction!(spa::spa_calibration, m)?)?;
    m.add_function(wrap_pyfunction!(wren::wren_simulate, m)?)?;
    m.add_function(wrap_pyfunction!(wren::wren_fig3, m)?)?;
    wren::register(m)?;
    fit::register(m)?;
    Ok(())
}

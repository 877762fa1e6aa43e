//! Any bytes as a TOML model file: parse and validate
//! (`ModelFile::from_toml_str`), build the segment (`to_segment`), and one
//! equilibrium (`softskin_core::mechanics::solve`) at pressures within the
//! model's limit (fractions of `max_pressure` taken from the input's
//! length, so the same input always solves the same case). Errors are
//! fine; panics, aborts and hangs (libFuzzer's `-timeout`) are not.
#![no_main]

use libfuzzer_sys::fuzz_target;
use softskin_core::mechanics::{solve, Start, EquilibriumSettings};
use softskin_core::sensor::SensorMemory;
use softskin_model::ModelFile;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(file) = ModelFile::from_toml_str(text) else {
        return;
    };
    let Ok(seg) = file.to_segment() else {
        return;
    };
    let max = seg.max_pressure();
    let pressures: Vec<f64> = (0..seg.n_actuators())
        .map(|i| max * ((data.len() + 7 * i) % 11) as f64 / 10.0)
        .collect();
    let _ = solve(
        &seg,
        &pressures,
        &SensorMemory::ZERO,
        Start::STRAIGHT,
        &EquilibriumSettings::default(),
    );
});

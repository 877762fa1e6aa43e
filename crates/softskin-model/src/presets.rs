//! The paper's five experiments as model files, embedded from
//! `fixtures/presets/<name>.toml` (each file cites its sources and marks its
//! assumptions in its leading comments), and beside each its calibrated
//! twin `<name>-calibrated`: the same file with the host's Young's modulus
//! fitted to the paper's maximum travel on the parallel skin (issue 17;
//! `docs/calibration.md`, `cargo run --release -p softskin-fit --example
//! calibrate_travel`). Compare with the paper's numbers on the calibrated
//! ones.

use crate::error::ModelError;
use crate::file::ModelFile;

/// What a calibrated preset's name adds to its original's:
/// `parallel-dragonskin10` -> `parallel-dragonskin10-calibrated`.
pub const CALIBRATED_SUFFIX: &str = "-calibrated";

const PRESETS: [(&str, &str); 10] = [
    (
        "parallel-ecoflex0050",
        include_str!("../../../fixtures/presets/parallel-ecoflex0050.toml"),
    ),
    (
        "parallel-dragonskin10",
        include_str!("../../../fixtures/presets/parallel-dragonskin10.toml"),
    ),
    (
        "parallel-smoothsil936",
        include_str!("../../../fixtures/presets/parallel-smoothsil936.toml"),
    ),
    (
        "twisting-ecoflex0050",
        include_str!("../../../fixtures/presets/twisting-ecoflex0050.toml"),
    ),
    (
        "twisting-dragonskin10",
        include_str!("../../../fixtures/presets/twisting-dragonskin10.toml"),
    ),
    (
        "parallel-ecoflex0050-calibrated",
        include_str!("../../../fixtures/presets/parallel-ecoflex0050-calibrated.toml"),
    ),
    (
        "parallel-dragonskin10-calibrated",
        include_str!("../../../fixtures/presets/parallel-dragonskin10-calibrated.toml"),
    ),
    (
        "parallel-smoothsil936-calibrated",
        include_str!("../../../fixtures/presets/parallel-smoothsil936-calibrated.toml"),
    ),
    (
        "twisting-ecoflex0050-calibrated",
        include_str!("../../../fixtures/presets/twisting-ecoflex0050-calibrated.toml"),
    ),
    (
        "twisting-dragonskin10-calibrated",
        include_str!("../../../fixtures/presets/twisting-dragonskin10-calibrated.toml"),
    ),
];

const NAMES: [&str; 10] = [
    PRESETS[0].0,
    PRESETS[1].0,
    PRESETS[2].0,
    PRESETS[3].0,
    PRESETS[4].0,
    PRESETS[5].0,
    PRESETS[6].0,
    PRESETS[7].0,
    PRESETS[8].0,
    PRESETS[9].0,
];

/// The names of the embedded presets: parallel skins on EcoFlex 00-50,
/// Dragon Skin 10 and Smooth-Sil 936, twisting skins on EcoFlex 00-50 and
/// Dragon Skin 10 (the first five), then the same five calibrated
/// (`<name>-calibrated`, [`CALIBRATED_SUFFIX`]).
pub fn preset_names() -> &'static [&'static str] {
    &NAMES
}

/// The five original presets (the paper's experiments as first modelled;
/// the tests and benchmarks' references).
pub fn original_preset_names() -> &'static [&'static str] {
    &NAMES[..5]
}

/// The five calibrated presets, in the originals' order.
pub fn calibrated_preset_names() -> &'static [&'static str] {
    &NAMES[5..]
}

/// The presets' names as one list for messages: `"a, b, c"`.
pub fn preset_list() -> String {
    NAMES.join(", ")
}

/// The TOML text of a preset, comments included.
pub fn preset_source(name: &str) -> Result<&'static str, ModelError> {
    PRESETS
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, text)| *text)
        .ok_or_else(|| ModelError::UnknownPreset(name.to_string()))
}

/// A preset by name, parsed and validated.
pub fn preset(name: &str) -> Result<ModelFile, ModelError> {
    ModelFile::from_toml_str(preset_source(name)?)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_preset_parses_and_is_named_after_itself() {
        for name in preset_names() {
            let m = preset(name).unwrap();
            assert_eq!(&m.name, name);
            m.to_segment().unwrap();
        }
        assert!(matches!(preset("x"), Err(ModelError::UnknownPreset(_))));
    }

    #[test]
    fn each_original_has_its_calibrated_twin() {
        assert_eq!(
            original_preset_names().len(),
            calibrated_preset_names().len()
        );
        for (o, c) in original_preset_names()
            .iter()
            .zip(calibrated_preset_names())
        {
            assert_eq!(format!("{o}{CALIBRATED_SUFFIX}"), *c);
            let (mo, mc) = (preset(o).unwrap(), preset(c).unwrap());
            // the same experiment: only the name, the description and the
            // host modulus differ
            let mut same = mc.clone();
            same.name = mo.name.clone();
            same.description = mo.description.clone();
            same.body.youngs_modulus = mo.body.youngs_modulus;
            assert_eq!(same, mo, "{c}");
            assert_ne!(mc.body.youngs_modulus, mo.body.youngs_modulus, "{c}");
        }
    }
}

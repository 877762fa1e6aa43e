//! The paper's five experiments as model files, embedded from
//! `fixtures/presets/<name>.toml` (each file cites its sources and marks its
//! assumptions in its leading comments).

use crate::error::ModelError;
use crate::file::ModelFile;

const PRESETS: [(&str, &str); 5] = [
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
];

const NAMES: [&str; 5] = [
    PRESETS[0].0,
    PRESETS[1].0,
    PRESETS[2].0,
    PRESETS[3].0,
    PRESETS[4].0,
];

/// The names of the embedded presets: parallel skins on EcoFlex 00-50,
/// Dragon Skin 10 and Smooth-Sil 936, twisting skins on EcoFlex 00-50 and
/// Dragon Skin 10.
pub fn preset_names() -> &'static [&'static str] {
    &NAMES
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
}

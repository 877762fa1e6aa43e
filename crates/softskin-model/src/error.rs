//! The errors of reading, checking, converting and writing model files.

/// Why a model file could not be read, checked, converted or written.
///
/// Every variant says what is at fault: [`ModelError::Invalid`] names the
/// field in the file's own terms (`paths[2].sensor.width`), and a parse
/// error carries the parser's message, which names an unknown or mistyped
/// key and its place in the text.
#[derive(Debug, thiserror::Error)]
pub enum ModelError {
    /// The text is not valid TOML or JSON, or does not have the structure of
    /// a model file (an unknown key, a missing field, a wrong type).
    #[error("invalid {format} model file: {message}")]
    Parse {
        /// `"TOML"`, `"JSON"`, or `"TOML or JSON"`.
        format: &'static str,
        /// The parser's message (it names the key at fault).
        message: String,
    },
    /// The file parsed, but a value is not admissible.
    #[error("{field}: {message}")]
    Invalid {
        /// The field at fault, e.g. `paths[2].sensor.width` (0-based index).
        field: String,
        /// What is wrong with it, e.g. `must be > 0, got 0`.
        message: String,
    },
    /// The model could not be written in the given format.
    #[error("cannot write the model as {format}: {message}")]
    Serialize {
        /// `"TOML"` or `"JSON"`.
        format: &'static str,
        /// The serializer's message.
        message: String,
    },
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file's path, as given.
        path: String,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// No preset of this name (see [`crate::preset_names`]).
    #[error(
        "unknown preset {0:?}; the presets are {names}",
        names = crate::presets::preset_list()
    )]
    UnknownPreset(String),
    /// [`crate::load`]'s argument is neither a preset's name nor the path of
    /// an existing file (a typo in a preset name, or a missing file): the
    /// message names the argument and lists the presets.
    #[error(
        "{name:?} is neither a preset nor an existing model file; the presets are {names}",
        names = crate::presets::preset_list()
    )]
    NoSuchModel {
        /// The argument, as given.
        name: String,
        /// The operating system's error on opening it as a file (not found).
        #[source]
        source: std::io::Error,
    },
    /// The core refused the model in a way that names no field of the
    /// file (not expected from a model file).
    #[error(transparent)]
    Core(#[from] softskin_core::InputError),
}

impl ModelError {
    /// An [`ModelError::Invalid`] for `field`.
    pub fn invalid(field: impl Into<String>, message: impl Into<String>) -> Self {
        ModelError::Invalid {
            field: field.into(),
            message: message.into(),
        }
    }

    /// The field at fault, for an [`ModelError::Invalid`].
    pub fn field(&self) -> Option<&str> {
        match self {
            ModelError::Invalid { field, .. } => Some(field),
            _ => None,
        }
    }
}

//! Reading and writing model files as text (TOML, JSON) and on disk.

use crate::error::ModelError;
use crate::file::ModelFile;
use crate::presets;
use std::path::Path;

/// The text formats of a model file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// TOML, the main form (`.toml`).
    Toml,
    /// JSON with the same structure (`.json`).
    Json,
}

impl Format {
    /// The format a file's extension names (`.toml`, `.json`, any case), if
    /// any.
    pub fn from_path(path: &Path) -> Option<Format> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "toml" => Some(Format::Toml),
            "json" => Some(Format::Json),
            _ => None,
        }
    }
}

impl ModelFile {
    /// Parses and validates a TOML model file.
    pub fn from_toml_str(text: &str) -> Result<ModelFile, ModelError> {
        let file: ModelFile = toml::from_str(text).map_err(|e| ModelError::Parse {
            format: "TOML",
            message: e.to_string(),
        })?;
        file.validate()?;
        Ok(file)
    }

    /// Parses and validates a JSON model file.
    pub fn from_json_str(text: &str) -> Result<ModelFile, ModelError> {
        let file: ModelFile = serde_json::from_str(text).map_err(|e| ModelError::Parse {
            format: "JSON",
            message: e.to_string(),
        })?;
        file.validate()?;
        Ok(file)
    }

    /// Parses and validates a model file in `format`.
    pub fn from_str_as(text: &str, format: Format) -> Result<ModelFile, ModelError> {
        match format {
            Format::Toml => ModelFile::from_toml_str(text),
            Format::Json => ModelFile::from_json_str(text),
        }
    }

    /// The model as TOML. The model is validated first: an invalid model is
    /// not written.
    pub fn to_toml_string(&self) -> Result<String, ModelError> {
        self.validate()?;
        toml::to_string(self).map_err(|e| ModelError::Serialize {
            format: "TOML",
            message: e.to_string(),
        })
    }

    /// The model as pretty-printed JSON. The model is validated first: an
    /// invalid model is not written.
    pub fn to_json_string(&self) -> Result<String, ModelError> {
        self.validate()?;
        serde_json::to_string_pretty(self).map_err(|e| ModelError::Serialize {
            format: "JSON",
            message: e.to_string(),
        })
    }

    /// The model as text in `format` (validated first).
    pub fn to_string_as(&self, format: Format) -> Result<String, ModelError> {
        match format {
            Format::Toml => self.to_toml_string(),
            Format::Json => self.to_json_string(),
        }
    }

    /// Writes the model to `path`, as JSON for a `.json` extension and as
    /// TOML otherwise (validated first), whole or not at all
    /// ([`softskin_files::write_atomic`]: a temporary file beside it, synced
    /// and renamed). An existing regular file is replaced; a folder or a
    /// device is not.
    pub fn save(&self, path: impl AsRef<Path>) -> Result<(), ModelError> {
        let path = path.as_ref();
        let format = Format::from_path(path).unwrap_or(Format::Toml);
        let text = self.to_string_as(format)?;
        // the file rules speak of the path; the model error carries them as I/O
        let io = |e: softskin_files::FileError| ModelError::Io {
            path: path.display().to_string(),
            source: match e {
                softskin_files::FileError::Io { source, .. } => source,
                e => std::io::Error::other(e.to_string()),
            },
        };
        softskin_files::check_output(path, &[], softskin_files::Overwrite::Replace).map_err(io)?;
        softskin_files::write_atomic(path, text.as_bytes())
            .map(|_| ())
            .map_err(io)
    }
}

/// A model by preset name (see [`presets::preset_names`]) or, if no preset
/// has that name, from the file at that path (see [`load_file`]).
///
/// When it is neither (no preset of that name and no file at that path), the
/// error is [`ModelError::NoSuchModel`], which names the argument and lists
/// the presets.
pub fn load(name_or_path: &str) -> Result<ModelFile, ModelError> {
    if presets::preset_names().contains(&name_or_path) {
        return presets::preset(name_or_path);
    }
    load_file(name_or_path).map_err(|e| match e {
        ModelError::Io { source, .. } if source.kind() == std::io::ErrorKind::NotFound => {
            ModelError::NoSuchModel {
                name: name_or_path.to_string(),
                source,
            }
        }
        e => e,
    })
}

/// A model from a file: TOML for `.toml`, JSON for `.json`; for any other
/// extension TOML is tried, then JSON, and if both fail the error gives both
/// parsers' messages. The model is validated.
pub fn load_file(path: impl AsRef<Path>) -> Result<ModelFile, ModelError> {
    let path = path.as_ref();
    let text = std::fs::read_to_string(path).map_err(|source| ModelError::Io {
        path: path.display().to_string(),
        source,
    })?;
    if let Some(format) = Format::from_path(path) {
        return ModelFile::from_str_as(&text, format);
    }
    match ModelFile::from_toml_str(&text) {
        Ok(m) => Ok(m),
        // It parsed as TOML: the values are at fault, not the format.
        Err(e @ ModelError::Invalid { .. }) => Err(e),
        Err(toml_err) => match ModelFile::from_json_str(&text) {
            Ok(m) => Ok(m),
            Err(e @ ModelError::Invalid { .. }) => Err(e),
            Err(json_err) => Err(ModelError::Parse {
                format: "TOML or JSON",
                message: format!(
                    "{} has neither a .toml nor a .json extension and parses as neither; \
                     as TOML: {toml_err}; as JSON: {json_err}",
                    path.display()
                ),
            }),
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn formats_follow_the_extension() {
        assert_eq!(Format::from_path(Path::new("a/b.toml")), Some(Format::Toml));
        assert_eq!(Format::from_path(Path::new("b.Json")), Some(Format::Json));
        assert_eq!(Format::from_path(Path::new("b.yaml")), None);
        assert_eq!(Format::from_path(Path::new("b")), None);
    }

    #[test]
    fn parse_errors_say_the_format() {
        let e = ModelFile::from_toml_str("name = ").unwrap_err();
        assert!(
            e.to_string().starts_with("invalid TOML model file: "),
            "{e}"
        );
        let e = ModelFile::from_json_str("{").unwrap_err();
        assert!(
            e.to_string().starts_with("invalid JSON model file: "),
            "{e}"
        );
    }
}

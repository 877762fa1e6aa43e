//! Typed errors of the crate.

use std::path::PathBuf;

/// Why a log could not be read, written, simulated or replayed.
#[derive(Debug, thiserror::Error)]
pub enum ReplayError {
    /// A file could not be opened, created, written or renamed.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// An output may not be written there, or writing it whole failed (the
    /// destination is untouched).
    #[error(transparent)]
    Output(#[from] softskin_files::FileError),
    /// The MCAP library refused a record we wrote.
    #[error("writing {path}: {source}")]
    Write {
        /// The output file.
        path: PathBuf,
        /// The cause.
        source: mcap::McapError,
    },
    /// The input is not an MCAP file at all (bad magic, unreadable header).
    #[error("{path}: not a readable MCAP file: {source}")]
    NotMcap {
        /// The input file.
        path: PathBuf,
        /// The cause.
        source: mcap::McapError,
    },
    /// The log carries no model and none was given.
    #[error("{path}: the log has no model attachment ({attachment}) before its first sample, and no --model was given")]
    NoModel {
        /// The input file.
        path: PathBuf,
        /// The attachment name looked for.
        attachment: &'static str,
    },
    /// A model file (given or attached) is invalid.
    #[error("model {source_name}: {error}")]
    Model {
        /// Where the model came from (`--model X` or the attachment).
        source_name: String,
        /// The cause.
        error: softskin_model::ModelError,
    },
    /// The estimator or controller could not be built, or a simulation step failed.
    #[error("{0}")]
    Setup(String),
    /// Bad options (empty time range, unknown protocol, ...).
    #[error("{0}")]
    Options(String),
}

impl ReplayError {
    pub(crate) fn io(path: impl Into<PathBuf>) -> impl FnOnce(std::io::Error) -> ReplayError {
        let path = path.into();
        move |source| ReplayError::Io { path, source }
    }
    pub(crate) fn write(path: impl Into<PathBuf>) -> impl FnOnce(mcap::McapError) -> ReplayError {
        let path = path.into();
        move |source| ReplayError::Write { path, source }
    }
}

/// A folder or a device (`/dev/zero`) given as an input log is refused
/// before it is opened; a missing file is left to the opening (an
/// [`ReplayError::Io`] of kind `NotFound`).
pub(crate) fn refuse_non_file(path: &std::path::Path) -> Result<(), ReplayError> {
    match softskin_files::check_input(path) {
        Err(e @ softskin_files::FileError::InputNotFile { .. }) => Err(e.into()),
        _ => Ok(()),
    }
}

//! The crate's one error type.

use std::path::PathBuf;

/// Why an output could not be written (each variant names the path).
#[derive(Debug, thiserror::Error)]
pub enum FileError {
    /// The output is one of the inputs (same device and inode).
    #[error("{output}: is the input {input} itself: refusing to write onto it")]
    SameAsInput {
        /// The output path as given.
        output: PathBuf,
        /// The input it resolves to.
        input: PathBuf,
    },
    /// The output exists and is not a regular file.
    #[error("{path}: is {kind}, not a regular file: refusing to replace it")]
    NotRegular {
        /// The output path.
        path: PathBuf,
        /// What it is ("a folder", "a device", "a pipe", ...).
        kind: &'static str,
    },
    /// The output exists and overwriting was not allowed.
    #[error("{path}: exists (--force to overwrite it)")]
    Exists {
        /// The output path.
        path: PathBuf,
    },
    /// The folder of the output does not exist.
    #[error("{path}: folder {folder} does not exist")]
    NoFolder {
        /// The output path.
        path: PathBuf,
        /// Its folder.
        folder: PathBuf,
    },
    /// An input does not exist.
    #[error("{path}: no such file")]
    NoInput {
        /// The input path.
        path: PathBuf,
    },
    /// An input exists but is not a regular file (a folder, a device such as
    /// `/dev/zero` that never ends, a pipe).
    #[error("{path}: is {kind}, not a regular file")]
    InputNotFile {
        /// The input path.
        path: PathBuf,
        /// What it is.
        kind: &'static str,
    },
    /// A file operation failed.
    #[error("{path}: {action}: {source}")]
    Io {
        /// The output path (the destination, not its temporary file).
        path: PathBuf,
        /// What was being done ("creating", "writing", "syncing", "renaming").
        action: &'static str,
        /// The cause.
        source: std::io::Error,
    },
}

impl FileError {
    pub(crate) fn io(
        path: impl Into<PathBuf>,
        action: &'static str,
    ) -> impl FnOnce(std::io::Error) -> FileError {
        let path = path.into();
        move |source| FileError::Io {
            path,
            action,
            source,
        }
    }
}

//! Which inputs may be read (regular files) and which output paths may be written: never an input, never a non-regular
//! file, an existing file only when the user said so.

use crate::error::FileError;
use std::path::{Path, PathBuf};

/// What to do when the output exists (a regular file that is no input).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Overwrite {
    /// Refuse, naming the path (the default).
    #[default]
    Refuse,
    /// Replace it once the new file is complete (the CLI's `--force`).
    Replace,
}

impl Overwrite {
    /// `Replace` when `force` (the CLI's `--force`), else `Refuse`.
    pub fn when(force: bool) -> Self {
        if force {
            Overwrite::Replace
        } else {
            Overwrite::Refuse
        }
    }
}

/// The `kind` of a folder in [`FileError::NotRegular`] and
/// [`FileError::InputNotFile`].
pub const FOLDER: &str = "a folder";

/// What a file that is not regular is, for the message.
fn kind(meta: &std::fs::Metadata) -> &'static str {
    let t = meta.file_type();
    if t.is_dir() {
        return FOLDER;
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if t.is_block_device() || t.is_char_device() {
            return "a device";
        }
        if t.is_fifo() {
            return "a pipe";
        }
        if t.is_socket() {
            return "a socket";
        }
    }
    "not a regular file"
}

/// Checks that `input` is a regular file (through links): an input that is
/// missing, a folder or a device gets an error that says which.
pub fn check_input(input: &Path) -> Result<(), FileError> {
    match std::fs::metadata(input) {
        Ok(m) if m.is_file() => Ok(()),
        Ok(m) => Err(FileError::InputNotFile {
            path: input.to_path_buf(),
            kind: kind(&m),
        }),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Err(FileError::NoInput {
            path: input.to_path_buf(),
        }),
        Err(e) => Err(FileError::io(input, "opening")(e)),
    }
}

/// The same file: device and inode on Unix, the canonical path elsewhere.
fn same_file(a: &std::fs::Metadata, a_path: &Path, b_path: &Path) -> bool {
    let Ok(b) = std::fs::metadata(b_path) else {
        return false;
    };
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        let _ = a_path;
        a.dev() == b.dev() && a.ino() == b.ino()
    }
    #[cfg(not(unix))]
    {
        let _ = (a, b);
        match (std::fs::canonicalize(a_path), std::fs::canonicalize(b_path)) {
            (Ok(x), Ok(y)) => x == y,
            _ => false,
        }
    }
}

/// The folder an output goes in ("." for a bare file name).
pub(crate) fn folder_of(dest: &Path) -> PathBuf {
    match dest.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// The folder of `dest`, which must exist ([`FileError::NoFolder`]).
pub(crate) fn existing_folder(dest: &Path) -> Result<PathBuf, FileError> {
    let folder = folder_of(dest);
    if folder.is_dir() {
        Ok(folder)
    } else {
        Err(FileError::NoFolder {
            path: dest.to_path_buf(),
            folder,
        })
    }
}

/// Checks that `dest` may be written as an output of a run that reads
/// `inputs` (see the crate docs): not an input (followed through links),
/// not something other than a regular file, in a folder that exists, and
/// not existing unless `overwrite` is [`Overwrite::Replace`].
pub fn check_output(dest: &Path, inputs: &[&Path], overwrite: Overwrite) -> Result<(), FileError> {
    existing_folder(dest)?;
    // through links: a link to the input is the input
    let meta = match std::fs::metadata(dest) {
        Ok(m) => m,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            // a dangling link is replaced by the rename like any file
            return match std::fs::symlink_metadata(dest) {
                Ok(_) if overwrite == Overwrite::Refuse => Err(FileError::Exists {
                    path: dest.to_path_buf(),
                }),
                _ => Ok(()),
            };
        }
        Err(e) => return Err(FileError::io(dest, "checking")(e)),
    };
    if let Some(input) = inputs.iter().find(|i| same_file(&meta, dest, i)) {
        return Err(FileError::SameAsInput {
            output: dest.to_path_buf(),
            input: input.to_path_buf(),
        });
    }
    if !meta.is_file() {
        return Err(FileError::NotRegular {
            path: dest.to_path_buf(),
            kind: kind(&meta),
        });
    }
    match overwrite {
        Overwrite::Refuse => Err(FileError::Exists {
            path: dest.to_path_buf(),
        }),
        Overwrite::Replace => Ok(()),
    }
}

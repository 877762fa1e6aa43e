//! An output written whole or not at all.

use crate::error::FileError;
use crate::output_check::{existing_folder, folder_of};
use crate::temp_registry::{register, sweep_stale_temp_files, unregister};
use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};

/// The temporary name of an output: `.NAME.tmp-PID` in the same folder (so
/// that the final rename stays on one file system).
pub fn temp_path(dest: &Path) -> PathBuf {
    let name = dest
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    dest.with_file_name(format!(".{name}.tmp-{}", std::process::id()))
}

/// An output being written to its temporary file (see the crate docs).
///
/// The caller writes to the [`File`] that [`create`](Self::create) hands
/// out and gives it back to [`commit`](Self::commit); dropping an
/// uncommitted `OutputFile` removes the temporary file.
#[derive(Debug)]
pub struct OutputFile {
    tmp: PathBuf,
    dest: PathBuf,
    committed: bool,
}

impl OutputFile {
    /// Starts an output at `dest`: the temporary file is created (and
    /// stale temporary files of dead processes beside it are swept). The
    /// caller checks the path first with [`check_output`](crate::check_output).
    pub fn create(dest: impl AsRef<Path>) -> Result<(Self, File), FileError> {
        let dest = dest.as_ref().to_path_buf();
        existing_folder(&dest)?;
        sweep_stale_temp_files(&dest);
        let tmp = temp_path(&dest);
        let file = File::create(&tmp).map_err(FileError::io(&dest, "creating"))?;
        register(&tmp);
        Ok((
            Self {
                tmp,
                dest,
                committed: false,
            },
            file,
        ))
    }

    /// The destination.
    pub fn dest(&self) -> &Path {
        &self.dest
    }

    /// The temporary file being written.
    pub fn temp(&self) -> &Path {
        &self.tmp
    }

    /// Syncs `file` (the one [`create`](Self::create) handed out), renames
    /// it onto the destination and syncs the folder, so that after a crash
    /// the destination is either the old file or the whole new one.
    pub fn commit(mut self, file: File) -> Result<PathBuf, FileError> {
        file.sync_all()
            .map_err(FileError::io(&self.dest, "syncing"))?;
        drop(file);
        std::fs::rename(&self.tmp, &self.dest).map_err(FileError::io(&self.dest, "renaming"))?;
        self.committed = true;
        unregister(&self.tmp);
        // the rename is durable once the folder is synced (not possible on
        // every platform: a failure here leaves a complete file in place)
        if let Ok(dir) = File::open(folder_of(&self.dest)) {
            let _ = dir.sync_all();
        }
        Ok(self.dest.clone())
    }
}

impl Drop for OutputFile {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_file(&self.tmp);
            unregister(&self.tmp);
        }
    }
}

/// Writes `bytes` to `dest` whole or not at all (an [`OutputFile`]).
pub fn write_atomic(dest: &Path, bytes: &[u8]) -> Result<PathBuf, FileError> {
    let (out, mut file) = OutputFile::create(dest)?;
    file.write_all(bytes)
        .map_err(FileError::io(dest, "writing"))?;
    out.commit(file)
}

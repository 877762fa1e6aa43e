//! The temporary files of this process, for a signal handler to remove,
//! and the sweep of those a dead process left behind.

use std::path::{Path, PathBuf};
use std::sync::Mutex;

static PENDING: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

pub(crate) fn register(tmp: &Path) {
    if let Ok(mut v) = PENDING.lock() {
        v.push(tmp.to_path_buf());
    }
}

pub(crate) fn unregister(tmp: &Path) {
    if let Ok(mut v) = PENDING.lock() {
        v.retain(|p| p != tmp);
    }
}

/// Removes every temporary file this process has open for an output and
/// not yet committed. For a signal handler (SIGINT, SIGTERM) that then
/// exits: the outputs being written are lost, the destinations untouched.
/// Returns how many were removed.
pub fn remove_temp_files() -> usize {
    let paths = match PENDING.lock() {
        Ok(mut v) => std::mem::take(&mut *v),
        Err(poisoned) => std::mem::take(&mut *poisoned.into_inner()),
    };
    paths
        .iter()
        .filter(|p| std::fs::remove_file(p).is_ok())
        .count()
}

/// Whether process `pid` is alive; `None` where it cannot be told (no
/// `/proc`).
fn alive(pid: u32) -> Option<bool> {
    let proc_root = Path::new("/proc/self");
    if !proc_root.exists() {
        return None;
    }
    Some(Path::new(&format!("/proc/{pid}")).exists())
}

/// Removes the temporary files `.NAME.tmp-PID` of `dest` (see
/// [`temp_path`](crate::temp_path)) whose process is gone (killed before it
/// could clean up). Files of live processes, and every file where liveness
/// cannot be told, are left. Returns the paths removed.
pub fn sweep_stale_temp_files(dest: &Path) -> Vec<PathBuf> {
    let Some(name) = dest.file_name().map(|n| n.to_string_lossy().into_owned()) else {
        return Vec::new();
    };
    let prefix = format!(".{name}.tmp-");
    let folder = crate::output_check::folder_of(dest);
    let Ok(entries) = std::fs::read_dir(&folder) else {
        return Vec::new();
    };
    let mut removed = Vec::new();
    for entry in entries.flatten() {
        let file_name = entry.file_name().to_string_lossy().into_owned();
        let Some(pid) = file_name
            .strip_prefix(&prefix)
            .and_then(|p| p.parse::<u32>().ok())
        else {
            continue;
        };
        if pid == std::process::id() || alive(pid) != Some(false) {
            continue;
        }
        let is_file = entry.file_type().map(|t| t.is_file()).unwrap_or(false);
        if is_file && std::fs::remove_file(entry.path()).is_ok() {
            removed.push(entry.path());
        }
    }
    removed
}

//! # softskin-files
//!
//! Every file softskin writes for a user goes through this crate, so that a
//! user's file is never destroyed:
//!
//! - [`check_output`]: an output path is refused when it is one of the
//!   inputs (the same file by device and inode, also through links), when it
//!   names something that is not a regular file (a device such as
//!   `/dev/null`, a folder, a pipe), when its folder does not exist, and,
//!   unless the caller allows it ([`Overwrite::Replace`], the CLI's
//!   `--force`), when it exists.
//! - [`check_input`]: an input is a regular file (not a folder, not a
//!   device such as `/dev/zero`), or an error saying what it is.
//! - [`OutputFile`]: the bytes go to a temporary file `.NAME.tmp-PID` beside
//!   the destination, which [`OutputFile::commit`] syncs, renames onto the
//!   destination and follows with a sync of the folder; dropped without a
//!   commit, it removes the temporary file. [`write_atomic`] does it all for
//!   a buffer.
//! - [`remove_temp_files`]: what a signal handler calls (the CLI's SIGINT,
//!   SIGTERM and SIGHUP) so that an interrupted run leaves nothing behind;
//!   temporary files of a process that died without that chance (SIGKILL,
//!   power loss) are swept by the next [`OutputFile::create`] beside them.
#![forbid(unsafe_code)]
#![warn(missing_docs)]
#![cfg_attr(
    not(test),
    deny(clippy::unwrap_used, clippy::expect_used, clippy::panic)
)]

mod error;
mod output_check;
mod output_file;
mod temp_registry;

pub use error::FileError;
pub use output_check::{check_input, check_output, Overwrite, FOLDER};
pub use output_file::{temp_path, write_atomic, OutputFile};
pub use temp_registry::{remove_temp_files, sweep_stale_temp_files};

//! The one verified write path (docs/CONVENTIONS.md §5): every file a run writes goes
//! through a [`Transaction`]:
//!
//! 1. [`plan`] checks every output path before any work: the folder exists and is a
//!    folder, the name is not too long, the path is not a directory, device, FIFO or
//!    socket, and no file is named twice (canonical paths, and device + inode where the
//!    file exists). A symlink to a regular file is resolved: its target is what gets
//!    replaced, atomically in the target's own folder, as editors do.
//! 2. [`Transaction::stage`] writes each encoded file to a temporary file
//!    (`.domegen-*.part`) in its target's folder, reads it back from disk and runs the
//!    format's verifier on what was read.
//! 3. [`Transaction::commit`] renames every staged file into place (and removes the
//!    files given to [`Transaction::remove`]), holding the folder's commit lock so
//!    commits into one folder happen one at a time. With more than one file, the files
//!    being replaced or removed are first hard-linked to backups and a journal listing
//!    each target and its backup is written beside them; if any rename fails, the ones
//!    already made are undone, and if the process dies meanwhile the next run into the
//!    folder rolls the commit back from the journal ([`super::lock`]). So a run's
//!    outputs commit together or not at all. A signal waits for a commit in progress
//!    ([`super::interrupt`]).
//!
//! Dropping a transaction without committing deletes its temporary files.

mod paths;
mod transaction;

pub use paths::{check_managed_path, check_output_path, parent_dir, plan, plan_with_inputs};
pub use transaction::{parse_journal, Transaction, JOURNAL_MAX_BYTES};

use std::path::PathBuf;

/// Longest file name accepted, bytes (the common `NAME_MAX` of Linux and macOS
/// filesystems); checked before any work so a long name cannot fail a run half-way.
pub const FILE_NAME_MAX: usize = 255;

/// Prefix of domegen's temporary files.
pub const TEMP_PREFIX: &str = ".domegen-";
/// Suffix of domegen's temporary files.
pub const TEMP_SUFFIX: &str = ".part";

/// An output path that has been checked: where the bytes will really land.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Target {
    /// The path as the user gave it (for messages).
    pub given: PathBuf,
    /// The file that is written: `given`, or the final target of a symlink.
    pub resolved: PathBuf,
}

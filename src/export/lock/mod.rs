//! Folder locks, the commit lock, and the recovery and sweep of what killed runs left.
//!
//! Every run holds the folders it writes to ([`FolderLock`]) through a directory handle
//! (so a folder renamed or swapped for a symlink mid-run is still the one written to)
//! and a set of advisory `flock` locks on small files in it:
//!
//! | file | held by | how |
//! |---|---|---|
//! | `.domegen.lock` | every run | shared; exclusive for a moment at the start, when no other run is in the folder, to recover and sweep |
//! | `.domegen-dome.lock` | single domes | shared |
//! | `.domegen-sequence.lock` | time-lapses | shared; holds the identity of the sequence (its manifest without frames, and the shard count) |
//! | `.domegen-shard-K-of-N.lock` | the run of shard K of N | exclusive; holds its PID |
//! | `.domegen-commit.lock` | a commit, a sequence joining the folder | exclusive, for a moment |
//!
//! So any number of single domes write into one folder at once; any number of shards
//! of **one** sequence render into one folder at once (each shard by one run); a
//! different sequence, a second run of the same shard, or a single dome beside a
//! time-lapse is refused (exit 2) naming the holder's PID where it is known. Commits
//! into a folder happen one at a time, so concurrent runs writing the same files leave
//! one run's complete set.
//!
//! A lock file is opened with `O_NOFOLLOW` and must be a regular file with one link
//! holding only what domegen writes there (a PID or a sequence identity); a symlink,
//! a hard link to another file, a FIFO or a file with other contents is refused and
//! left untouched. Each lock file is removed by its last holder.
//!
//! **Recovery and sweep**: when a run finds no other run in the folder, it first rolls
//! back any commit a killed run left half-done (its journal, `.domegen-*.jnl`,
//! lists each target and its backup: backups are put back, new files removed), then
//! removes every other `.domegen-*.part` and `.domegen-*.bak` regular file: temporary
//! files of killed runs, and backups of commits that had completed. Nothing else is
//! ever touched.

mod file;
mod folder;
mod held;
mod sweep;

pub use folder::{writable, Folder};
pub use held::{held_folders, CommitGuard, FolderLock};

use super::interrupt;
use super::safe_fs::{self, kind_of};
use crate::error::Error;
use file::{busy, holders_text, shard_holders, take, LockFile, Want};
use folder::dev_ino;
use std::fs::{File, OpenOptions, TryLockError};
use std::io::{Read, Seek, Write};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};
use sweep::recover_and_sweep;

/// The folder lock's name inside a folder.
pub const LOCK_NAME: &str = ".domegen.lock";
/// Held shared by single domes.
pub const DOME_LOCK_NAME: &str = ".domegen-dome.lock";
/// Held shared by the runs of one sequence.
pub const SEQUENCE_LOCK_NAME: &str = ".domegen-sequence.lock";
/// Held exclusively across a commit.
pub const COMMIT_LOCK_NAME: &str = ".domegen-commit.lock";
/// Suffix of a commit's journal.
pub const JOURNAL_SUFFIX: &str = ".jnl";
/// The largest lock file domegen writes, bytes.
const LOCK_MAX_BYTES: u64 = 4096;

/// The lock file of shard `k` of `n` (counted from 1).
pub fn shard_lock_name(k: usize, n: usize) -> String {
    format!(".domegen-shard-{k}-of-{n}.lock")
}

fn io(context: String) -> impl FnOnce(std::io::Error) -> Error {
    move |source| Error::Io { context, source }
}

fn refuse(path: &Path, why: impl Into<String>) -> Error {
    Error::OutputPath {
        path: path.to_path_buf(),
        why: why.into(),
    }
}

/// Whether `name` is one of domegen's temporary files (`.domegen-*.part`/`.bak`).
pub fn is_temp_name(name: &str) -> bool {
    name.starts_with(super::stage::TEMP_PREFIX)
        && (name.ends_with(super::stage::TEMP_SUFFIX) || name.ends_with(".bak"))
}

/// What a run holds a folder for.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Mode {
    /// Single domes: together with other single domes.
    Dome,
    /// A time-lapse: shard `shard.0` of `shard.1` (counted from 1) of the sequence
    /// `identity`, together with the other shards of the same sequence.
    Sequence {
        /// What makes two runs the same sequence (and the same sharding).
        identity: String,
        /// This run's shard, counted from 1, and the shard count.
        shard: (usize, usize),
    },
}

/// Locks every distinct folder of `dirs` for single domes (canonical paths).
pub fn acquire_all(dirs: &[PathBuf]) -> Result<Vec<FolderLock>, Error> {
    let mut seen: Vec<PathBuf> = dirs
        .iter()
        .map(|d| std::fs::canonicalize(d).unwrap_or_else(|_| d.clone()))
        .collect();
    seen.sort();
    seen.dedup();
    seen.iter()
        .map(|d| FolderLock::acquire(d, Mode::Dome))
        .collect()
}

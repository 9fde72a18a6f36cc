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
//! 3. [`Transaction::commit`] renames every staged file into place. Files being replaced
//!    are first hard-linked to a backup; if any rename fails, the ones already made are
//!    undone, so the run's outputs commit together or not at all.
//!
//! Dropping a transaction without committing deletes its temporary files.

use crate::error::Error;
use std::io::Write;
use std::path::{Path, PathBuf};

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

fn bad(path: &Path, why: impl Into<String>) -> Error {
    Error::OutputPath {
        path: path.to_path_buf(),
        why: why.into(),
    }
}

/// The kind of a non-regular file, for messages.
fn kind_of(meta: &std::fs::Metadata) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        let t = meta.file_type();
        if t.is_block_device() {
            return "a block device";
        }
        if t.is_char_device() {
            return "a character device";
        }
        if t.is_fifo() {
            return "a FIFO (named pipe)";
        }
        if t.is_socket() {
            return "a socket";
        }
    }
    if meta.is_dir() {
        "a directory"
    } else {
        "not a regular file"
    }
}

/// Checks one output path (see the module docs) and resolves a symlink to its target.
pub fn check_output_path(path: &Path) -> Result<Target, Error> {
    if path.as_os_str().is_empty() {
        return Err(bad(path, "the path is empty"));
    }
    let name = match path.file_name() {
        Some(n) => n,
        None => return Err(bad(path, "has no file name")),
    };
    if name.len() > FILE_NAME_MAX {
        return Err(bad(
            path,
            format!(
                "the file name is {} bytes long; at most {FILE_NAME_MAX} are allowed by the filesystem",
                name.len()
            ),
        ));
    }
    let mut resolved = path.to_path_buf();
    match std::fs::symlink_metadata(path) {
        Ok(meta) if meta.file_type().is_symlink() => match std::fs::metadata(path) {
            Ok(target) if target.is_file() => {
                resolved = std::fs::canonicalize(path)
                    .map_err(|e| bad(path, format!("cannot resolve the symlink: {e}")))?;
            }
            Ok(target) if target.is_dir() => {
                return Err(bad(
                    path,
                    "is a symlink to a directory; give a file name such as sky.glb",
                ))
            }
            Ok(target) => {
                return Err(bad(
                    path,
                    format!(
                        "is a symlink to {}, which domegen never replaces",
                        kind_of(&target)
                    ),
                ))
            }
            Err(_) => {
                return Err(bad(
                    path,
                    "is a dangling symlink; remove it or point it at a regular file",
                ))
            }
        },
        Ok(meta) if meta.is_dir() => {
            return Err(bad(
                path,
                "is a directory; give a file name such as sky.glb",
            ))
        }
        Ok(meta) if !meta.is_file() => {
            return Err(bad(
                path,
                format!("is {}, which domegen never replaces", kind_of(&meta)),
            ))
        }
        _ => {}
    }
    let dir = parent_dir(&resolved);
    match std::fs::metadata(&dir) {
        Err(_) => {
            return Err(bad(
                path,
                format!("the folder {} does not exist", dir.display()),
            ))
        }
        Ok(m) if !m.is_dir() => {
            return Err(bad(path, format!("{} is not a folder", dir.display())))
        }
        Ok(m) if m.permissions().readonly() => {
            return Err(bad(
                path,
                format!("the folder {} is not writable", dir.display()),
            ))
        }
        Ok(_) => {}
    }
    Ok(Target {
        given: path.to_path_buf(),
        resolved,
    })
}

/// An identity for duplicate detection: the canonical folder and the file name, plus
/// device and inode when the file exists.
fn identity(t: &Target) -> (PathBuf, Option<(u64, u64)>) {
    let dir = std::fs::canonicalize(parent_dir(&t.resolved)).unwrap_or(parent_dir(&t.resolved));
    let name = t
        .resolved
        .file_name()
        .map(PathBuf::from)
        .unwrap_or_default();
    #[cfg(unix)]
    let inode = {
        use std::os::unix::fs::MetadataExt;
        std::fs::metadata(&t.resolved)
            .ok()
            .map(|m| (m.dev(), m.ino()))
    };
    #[cfg(not(unix))]
    let inode = None;
    (dir.join(name), inode)
}

/// Checks every output of a run before any work: each path on its own, and that no
/// two name the same file.
pub fn plan(paths: &[&Path]) -> Result<Vec<Target>, Error> {
    let targets = paths
        .iter()
        .map(|p| check_output_path(p))
        .collect::<Result<Vec<_>, _>>()?;
    let ids: Vec<_> = targets.iter().map(identity).collect();
    for i in 0..ids.len() {
        for j in 0..i {
            let same_path = ids[i].0 == ids[j].0;
            let same_inode = ids[i].1.is_some() && ids[i].1 == ids[j].1;
            if same_path || same_inode {
                return Err(bad(
                    &targets[i].given,
                    format!(
                        "names the same file as {}; each output needs its own file",
                        targets[j].given.display()
                    ),
                ));
            }
        }
    }
    Ok(targets)
}

/// The folder a path's file lands in (`.` for a bare file name).
pub fn parent_dir(path: &Path) -> PathBuf {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// A file written to a temporary name beside its target, not yet in place.
/// Dropping it without committing deletes it.
#[derive(Debug)]
pub struct StagedFile {
    temp: tempfile::NamedTempFile,
    target: Target,
}

impl StagedFile {
    /// Writes `bytes` to a temporary file in the target's folder (synced to disk when
    /// `durable`; the rename is atomic either way, so an interrupted process never
    /// leaves a partial file, only a power loss could lose an un-synced one).
    pub fn write(target: &Target, bytes: &[u8], durable: bool) -> Result<Self, Error> {
        let io = |context: String| move |source| Error::Io { context, source };
        let dir = parent_dir(&target.resolved);
        let mut temp = tempfile::Builder::new()
            .prefix(TEMP_PREFIX)
            .suffix(TEMP_SUFFIX)
            .tempfile_in(&dir)
            .map_err(io(format!(
                "creating a temporary file in {}",
                dir.display()
            )))?;
        temp.write_all(bytes)
            .and_then(|_| {
                if durable {
                    temp.as_file().sync_all()
                } else {
                    Ok(())
                }
            })
            .map_err(io(format!("writing {}", temp.path().display())))?;
        Ok(Self {
            temp,
            target: target.clone(),
        })
    }

    /// Reads the staged bytes back from disk.
    pub fn read_back(&self) -> Result<Vec<u8>, Error> {
        std::fs::read(self.temp.path()).map_err(|source| Error::Io {
            context: format!("reading back {}", self.temp.path().display()),
            source,
        })
    }
}

/// The files of one run, staged and verified, committed together.
#[derive(Debug, Default)]
pub struct Transaction {
    staged: Vec<StagedFile>,
    durable: bool,
}

impl Transaction {
    /// An empty transaction whose files are synced to disk before the rename.
    pub fn new() -> Self {
        Self {
            staged: Vec::new(),
            durable: true,
        }
    }

    /// A transaction that skips the `fsync` (time-lapse frames: thousands of files).
    pub fn without_sync() -> Self {
        Self {
            staged: Vec::new(),
            durable: false,
        }
    }

    /// Stages `bytes` for `target`, reads them back from disk and verifies what was
    /// read with `verify`; a mismatch is [`Error::Verification`] naming the file.
    ///
    /// In a durable transaction the `fsync` runs on a second thread while the bytes are
    /// read back and verified (it must finish, like the verification, before the file
    /// can be committed; what the read-back sees is the same either way).
    pub fn stage(
        &mut self,
        target: &Target,
        bytes: &[u8],
        verify: impl FnOnce(&[u8]) -> Result<(), String>,
    ) -> Result<(), Error> {
        let staged = StagedFile::write(target, bytes, false)?;
        self.check(target, staged, verify)
    }

    /// [`Transaction::stage`] of bytes the caller has no further use for: they are
    /// dropped once written, before the read-back, so that a large file (an animated
    /// dome) is in memory once rather than twice while it is verified.
    pub fn stage_owned(
        &mut self,
        target: &Target,
        bytes: Vec<u8>,
        verify: impl FnOnce(&[u8]) -> Result<(), String>,
    ) -> Result<(), Error> {
        let staged = StagedFile::write(target, &bytes, false)?;
        drop(bytes);
        self.check(target, staged, verify)
    }

    /// Reads `staged` back, verifies it (syncing it meanwhile in a durable
    /// transaction) and keeps it for the commit.
    fn check(
        &mut self,
        target: &Target,
        staged: StagedFile,
        verify: impl FnOnce(&[u8]) -> Result<(), String>,
    ) -> Result<(), Error> {
        let check = || -> Result<(), Error> {
            let read = staged.read_back()?;
            verify(&read).map_err(|why| Error::Verification {
                path: target.given.clone(),
                why,
            })
        };
        if self.durable {
            let (synced, checked) = std::thread::scope(|scope| {
                let sync = scope.spawn(|| staged.temp.as_file().sync_all());
                let checked = check();
                (sync.join().expect("fsync does not panic"), checked)
            });
            checked?;
            synced.map_err(|source| Error::Io {
                context: format!("writing {}", staged.temp.path().display()),
                source,
            })?;
        } else {
            check()?;
        }
        self.staged.push(staged);
        Ok(())
    }

    /// Renames every staged file into place, all or none (see the module docs). New
    /// files get the ordinary mode of a new file (0644 on Unix) rather than the
    /// temporary file's 0600; a replaced file keeps its own mode.
    pub fn commit(self) -> Result<Vec<PathBuf>, Error> {
        let io = |context: String| move |source| Error::Io { context, source };
        // Backups of the files being replaced, by hard link beside them.
        let mut backups: Vec<Option<tempfile::TempPath>> = Vec::new();
        for s in &self.staged {
            let target = &s.target.resolved;
            let mode = std::fs::metadata(target).ok().map(|m| m.permissions());
            #[cfg(unix)]
            {
                use std::os::unix::fs::PermissionsExt;
                let perms = mode
                    .clone()
                    .unwrap_or_else(|| std::fs::Permissions::from_mode(0o644));
                std::fs::set_permissions(s.temp.path(), perms).map_err(io(format!(
                    "setting permissions of {}",
                    s.temp.path().display()
                )))?;
            }
            backups.push(if mode.is_some() {
                Some(backup_of(target)?)
            } else {
                None
            });
        }
        let mut done: Vec<(PathBuf, Option<tempfile::TempPath>)> = Vec::new();
        let mut error = None;
        for (s, backup) in self.staged.into_iter().zip(backups) {
            let target = s.target.resolved.clone();
            match s.temp.persist(&target) {
                Ok(_) => done.push((target, backup)),
                Err(e) => {
                    error = Some(Error::Io {
                        context: format!("renaming into {}", target.display()),
                        source: e.error,
                    });
                    break;
                }
            }
        }
        if let Some(e) = error {
            // Undo: restore replaced files from their backups, remove new ones.
            for (target, backup) in done {
                match backup {
                    Some(b) => {
                        let _ = b.persist(&target);
                    }
                    None => {
                        let _ = std::fs::remove_file(&target);
                    }
                }
            }
            return Err(e);
        }
        Ok(done.into_iter().map(|(t, _)| t).collect())
    }
}

/// A hard link to `target` under a temporary name in its folder, removed on drop.
fn backup_of(target: &Path) -> Result<tempfile::TempPath, Error> {
    let dir = parent_dir(target);
    let name = tempfile::Builder::new()
        .prefix(TEMP_PREFIX)
        .suffix(".bak")
        .make_in(&dir, |p| std::fs::hard_link(target, p));
    name.map(|f| f.into_temp_path())
        .map_err(|source| Error::Io {
            context: format!("backing up {} before replacing it", target.display()),
            source,
        })
}

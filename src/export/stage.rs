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

use super::safe_fs::kind_of;

/// Checks one output path (see the module docs) and resolves a symlink to its target.
pub fn check_output_path(path: &Path) -> Result<Target, Error> {
    if path.as_os_str().is_empty() {
        return Err(bad(path, "the path is empty"));
    }
    let name = match path.file_name() {
        Some(n) => n,
        None => return Err(bad(path, "has no file name")),
    };
    check_length(path).map_err(|why| bad(path, why))?;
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
        Ok(_) if !super::lock::writable(&dir) => {
            return Err(bad(
                path,
                format!(
                    "the folder {} is not writable (permissions or a read-only file system)",
                    dir.display()
                ),
            ))
        }
        Ok(_) => {}
    }
    check_length(&resolved).map_err(|why| bad(path, why))?;
    check_staged_length(&dir).map_err(|why| bad(path, why))?;
    Ok(Target {
        given: path.to_path_buf(),
        resolved,
    })
}

/// Checks a file name in a folder domegen manages (a sequence's frames and manifest),
/// held as `folder`: what is there must be a regular file or nothing; a symlink is
/// refused, never followed, and nothing is written through it.
pub fn check_managed_path(folder: &super::lock::Folder, name: &str) -> Result<Target, Error> {
    let given = folder.shown_at(name);
    let resolved = folder.at(name);
    if name.len() > FILE_NAME_MAX {
        return Err(bad(
            &given,
            format!(
                "the file name is {} bytes long; at most {FILE_NAME_MAX} are allowed",
                name.len()
            ),
        ));
    }
    match super::safe_fs::entry(&resolved) {
        Some((kind, false)) => Err(bad(
            &given,
            format!(
                "is {kind}; in a folder it manages domegen writes only regular files and never through a link: remove it, or choose another --out-dir"
            ),
        )),
        _ => Ok(Target { given, resolved }),
    }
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

/// The largest commit journal domegen writes, bytes (a sequence of 100 000 frames).
pub const JOURNAL_MAX_BYTES: u64 = 64 << 20;

/// One entry of a commit's journal: a file name in the journal's folder and the name of
/// its backup (None: the file did not exist before the commit).
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct JournalEntry {
    /// The target's file name.
    pub target: String,
    /// Its backup's file name, when it was replaced or removed.
    pub backup: Option<String>,
}

/// The entries of a journal's text (none if it does not parse).
pub fn parse_journal(text: &[u8]) -> Vec<JournalEntry> {
    serde_json::from_slice(text).unwrap_or_default()
}

fn file_name_of(path: &Path) -> Option<String> {
    path.file_name().and_then(|n| n.to_str()).map(String::from)
}

/// SHA-256 of `bytes` as lowercase hex.
fn sha256_hex(bytes: &[u8]) -> String {
    use sha2::Digest;
    sha2::Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// A file written to a temporary name beside its target, not yet in place.
/// Dropping it without committing deletes it.
#[derive(Debug)]
pub struct StagedFile {
    temp: tempfile::TempPath,
    target: Target,
    _registered: super::interrupt::Registered,
}

impl StagedFile {
    /// Writes `bytes` to a temporary file in the target's folder (synced to disk when
    /// `durable`; the rename is atomic either way, so an interrupted process never
    /// leaves a partial file, only a power loss could lose an un-synced one).
    pub fn write(target: &Target, bytes: &[u8], durable: bool) -> Result<Self, Error> {
        let dir = parent_dir(&target.resolved);
        let writing = |source| Error::Io {
            context: format!("writing {}", target.given.display()),
            source,
        };
        let (mut temp, registered) = super::interrupt::register_temp(|| {
            let t = tempfile::Builder::new()
                .prefix(TEMP_PREFIX)
                .suffix(TEMP_SUFFIX)
                .tempfile_in(&dir)?;
            let p = t.path().to_path_buf();
            Ok((t, p))
        })
        .map_err(|source| Error::Io {
            context: format!(
                "creating a temporary file for {} in its folder",
                target.given.display()
            ),
            source,
        })?;
        temp.write_all(bytes)
            .and_then(|_| temp.flush())
            .map_err(writing)?;
        if durable {
            temp.as_file().sync_all().map_err(writing)?;
        }
        Ok(Self {
            temp: temp.into_temp_path(),
            target: target.clone(),
            _registered: registered,
        })
    }

    /// Reads the staged bytes back from disk.
    pub fn read_back(&self) -> Result<Vec<u8>, Error> {
        std::fs::read(&self.temp).map_err(|source| Error::Io {
            context: format!(
                "reading back what was written for {}",
                self.target.given.display()
            ),
            source,
        })
    }

    fn sync(&self) -> std::io::Result<()> {
        std::fs::File::open(&self.temp)?.sync_all()
    }
}

/// The files of one run, staged and verified, committed together.
#[derive(Debug, Default)]
pub struct Transaction {
    staged: Vec<StagedFile>,
    /// Files the commit removes (with a backup until it completes).
    removed: Vec<Target>,
    durable: bool,
    /// With [`Transaction::hashing`], the SHA-256 (lowercase hex) of each staged file
    /// as read back and verified, by its given path.
    hashes: Option<Vec<(PathBuf, String)>>,
}

impl Transaction {
    /// An empty transaction whose files are synced to disk before the rename.
    pub fn new() -> Self {
        Self {
            staged: Vec::new(),
            removed: Vec::new(),
            durable: true,
            hashes: None,
        }
    }

    /// A transaction that skips the `fsync` (time-lapse frames: thousands of files).
    pub fn without_sync() -> Self {
        Self {
            staged: Vec::new(),
            removed: Vec::new(),
            durable: false,
            hashes: None,
        }
    }

    /// This transaction, also recording the SHA-256 of every file it stages, taken of
    /// the bytes read back and verified ([`Transaction::sha256_of`]).
    pub fn hashing(self) -> Self {
        Self {
            hashes: Some(Vec::new()),
            ..self
        }
    }

    /// The SHA-256 (lowercase hex) of the file staged for `target`, in a
    /// [`Transaction::hashing`] transaction.
    pub fn sha256_of(&self, target: &Target) -> Option<&str> {
        self.hashes
            .as_ref()?
            .iter()
            .find(|(p, _)| *p == target.given)
            .map(|(_, h)| h.as_str())
    }

    /// Takes over the staged files and removals of `other` (committed with these).
    pub fn absorb(&mut self, other: Transaction) {
        self.staged.extend(other.staged);
        self.removed.extend(other.removed);
        if let (Some(mine), Some(theirs)) = (self.hashes.as_mut(), other.hashes) {
            mine.extend(theirs);
        }
    }

    /// Whether nothing is staged or removed.
    pub fn is_empty(&self) -> bool {
        self.staged.is_empty() && self.removed.is_empty()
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
        let hashing = self.hashes.is_some();
        let check = || -> Result<Option<String>, Error> {
            let read = staged.read_back()?;
            verify(&read).map_err(|why| Error::Verification {
                path: target.given.clone(),
                why,
            })?;
            Ok(hashing.then(|| sha256_hex(&read)))
        };
        let hash = if self.durable {
            let (synced, checked) = std::thread::scope(|scope| {
                let sync = scope.spawn(|| staged.sync());
                let checked = check();
                (sync.join().expect("fsync does not panic"), checked)
            });
            let hash = checked?;
            synced.map_err(|source| Error::Io {
                context: format!("writing {}", target.given.display()),
                source,
            })?;
            hash
        } else {
            check()?
        };
        if let (Some(hashes), Some(h)) = (self.hashes.as_mut(), hash) {
            hashes.push((target.given.clone(), h));
        }
        self.staged.push(staged);
        Ok(())
    }

    /// Adds the removal of `target` (a regular file) to the commit: it is removed when
    /// the commit completes and restored if the commit fails.
    pub fn remove(&mut self, target: Target) {
        self.removed.push(target);
    }

    /// Renames every staged file into place and removes the files given to
    /// [`Transaction::remove`], all or none (see the module docs), holding the commit
    /// lock of each folder this process holds ([`super::lock`]). New files get the
    /// ordinary mode of a new file (0644 on Unix) rather than the temporary file's 0600;
    /// a replaced file keeps its own mode.
    pub fn commit(self) -> Result<Vec<PathBuf>, Error> {
        self.commit_holding(&[])
    }

    /// [`Transaction::commit`] by a caller that already holds the commit locks in
    /// `held`.
    pub fn commit_holding(
        self,
        held: &[&super::lock::CommitGuard<'_>],
    ) -> Result<Vec<PathBuf>, Error> {
        let io = |context: String| move |source| Error::Io { context, source };
        // A signal waits until the commit is complete or undone.
        let _no_signal = super::interrupt::commit_section();
        let dirs: Vec<PathBuf> = self
            .staged
            .iter()
            .map(|s| parent_dir(&s.target.resolved))
            .chain(self.removed.iter().map(|t| parent_dir(&t.resolved)))
            .collect();
        let folders = super::lock::held_folders(&dirs, held);
        let _guards = folders
            .iter()
            .map(|f| f.commit_guard())
            .collect::<Result<Vec<_>, _>>()?;
        // One rename is atomic on its own: no backup, no journal.
        let several = self.staged.len() + self.removed.len() > 1;
        // Backups of the files being replaced or removed, by hard link beside them.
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
                std::fs::set_permissions(&s.temp, perms).map_err(io(format!(
                    "setting permissions of {}",
                    s.target.given.display()
                )))?;
            }
            backups.push(if mode.is_some() && several {
                Some(backup_of(&s.target)?)
            } else {
                None
            });
        }
        let mut removed_backups = Vec::new();
        for t in &self.removed {
            removed_backups.push(backup_of(t)?);
        }
        // The journal: what the next run rolls back if this process dies mid-commit.
        let journals = if !several {
            Vec::new()
        } else {
            write_journals(
                self.durable,
                self.staged
                    .iter()
                    .zip(&backups)
                    .map(|(s, b)| (&s.target, b.as_ref()))
                    .chain(self.removed.iter().zip(removed_backups.iter().map(Some))),
            )?
        };
        let mut done: Vec<(PathBuf, Option<tempfile::TempPath>)> = Vec::new();
        let mut error = None;
        for (s, backup) in self.staged.into_iter().zip(backups) {
            let target = s.target.resolved.clone();
            match s.temp.persist(&target) {
                Ok(()) => done.push((target, backup)),
                Err(e) => {
                    error = Some(Error::Io {
                        context: format!("renaming into {}", s.target.given.display()),
                        source: e.error,
                    });
                    break;
                }
            }
        }
        let mut gone: Vec<(PathBuf, tempfile::TempPath)> = Vec::new();
        if error.is_none() {
            for (t, backup) in self.removed.iter().zip(removed_backups) {
                match std::fs::remove_file(&t.resolved) {
                    Ok(()) => gone.push((t.resolved.clone(), backup)),
                    Err(source) => {
                        error = Some(Error::Io {
                            context: format!("removing {}", t.given.display()),
                            source,
                        });
                        break;
                    }
                }
            }
        }
        if let Some(e) = error {
            // Undo: restore replaced and removed files from their backups, remove new ones.
            for (target, backup) in gone {
                let _ = backup.persist(&target);
            }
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
            for j in journals {
                let _ = std::fs::remove_file(j);
            }
            return Err(e);
        }
        // The commit point: without its journals, the backups are stale and go.
        for j in journals {
            let _ = std::fs::remove_file(j);
        }
        Ok(done.into_iter().map(|(t, _)| t).collect())
    }
}

/// Writes one journal per folder listing each target and its backup, synced to disk.
fn write_journals<'a>(
    durable: bool,
    entries: impl Iterator<Item = (&'a Target, Option<&'a tempfile::TempPath>)>,
) -> Result<Vec<PathBuf>, Error> {
    let mut per_dir: Vec<(PathBuf, Vec<JournalEntry>)> = Vec::new();
    for (t, backup) in entries {
        let dir = parent_dir(&t.resolved);
        let (Some(target), backup) = (file_name_of(&t.resolved), backup.map(|b| file_name_of(b)))
        else {
            continue;
        };
        let entry = JournalEntry {
            target,
            backup: backup.flatten(),
        };
        match per_dir.iter_mut().find(|(d, _)| *d == dir) {
            Some((_, v)) => v.push(entry),
            None => per_dir.push((dir, vec![entry])),
        }
    }
    let mut written = Vec::new();
    for (dir, list) in per_dir {
        let text = serde_json::to_vec(&list).expect("journal entries serialise");
        let made = tempfile::Builder::new()
            .prefix(TEMP_PREFIX)
            .suffix(super::lock::JOURNAL_SUFFIX)
            .tempfile_in(&dir)
            .and_then(|mut f| {
                f.write_all(&text)?;
                if durable {
                    f.as_file().sync_all()?;
                }
                f.into_temp_path().keep().map_err(|e| e.error)
            });
        match made {
            Ok(p) => written.push(p),
            Err(source) => {
                for j in written {
                    let _ = std::fs::remove_file(j);
                }
                return Err(Error::Io {
                    context: format!("writing the commit journal in {}", dir.display()),
                    source,
                });
            }
        }
    }
    Ok(written)
}

/// A hard link to `target` under a temporary name in its folder, removed on drop.
fn backup_of(target: &Target) -> Result<tempfile::TempPath, Error> {
    let dir = parent_dir(&target.resolved);
    let name = tempfile::Builder::new()
        .prefix(TEMP_PREFIX)
        .suffix(".bak")
        .make_in(&dir, |p| std::fs::hard_link(&target.resolved, p));
    name.map(|f| f.into_temp_path())
        .map_err(|source| Error::Io {
            context: format!("backing up {} before replacing it", target.given.display()),
            source,
        })
}

/// An input file's identity, as [`identity`] gives an output's: its canonical path
/// (symlinks resolved) and, where it exists, device and inode.
fn input_identity(path: &Path) -> (PathBuf, Option<(u64, u64)>) {
    let canonical = std::fs::canonicalize(path).unwrap_or_else(|_| {
        let dir = parent_dir(path);
        let dir = std::fs::canonicalize(&dir).unwrap_or(dir);
        dir.join(path.file_name().unwrap_or_default())
    });
    #[cfg(unix)]
    let inode = {
        use std::os::unix::fs::MetadataExt;
        std::fs::metadata(path).ok().map(|m| (m.dev(), m.ino()))
    };
    #[cfg(not(unix))]
    let inode = None;
    (canonical, inode)
}

/// Checks that no output of a run is one of the files it reads: an output never
/// replaces an input. The same file is found as [`plan`] finds an output named twice:
/// by canonical path (through symlinks and `..`) and by device + inode (hard links).
/// `inputs` pairs each input with what reads it (`--heightmap` on the command line,
/// `heightmap` in the library), for the message, which names the output's path.
pub fn check_inputs(targets: &[Target], inputs: &[(&str, &Path)]) -> Result<(), Error> {
    for (what, input) in inputs {
        let (path, inode) = input_identity(input);
        for t in targets {
            let (out_path, out_inode) = identity(t);
            if out_path == path || (inode.is_some() && out_inode == inode) {
                let named = if t.given == *input {
                    String::new()
                } else {
                    format!(" {} (the same file)", input.display())
                };
                return Err(bad(
                    &t.given,
                    format!("is the {what} input{named}; an output never replaces an input"),
                ));
            }
        }
    }
    Ok(())
}

/// [`plan`] for a run that also reads `inputs` (see [`check_inputs`]).
pub fn plan_with_inputs(paths: &[&Path], inputs: &[(&str, &Path)]) -> Result<Vec<Target>, Error> {
    let targets = plan(paths)?;
    check_inputs(&targets, inputs)?;
    Ok(targets)
}

/// Longest path a system call takes, bytes, counting the terminating NUL: the
/// platform's `PATH_MAX` (4096 on Linux, 1024 on macOS). A path may have at most
/// `PATH_MAX - 1` bytes.
#[cfg(unix)]
pub const PATH_MAX: usize = libc::PATH_MAX as usize;
/// Longest path a system call takes, counting the terminating NUL: Windows'
/// extended-length limit (in UTF-16 units; checked here in bytes, which is stricter).
#[cfg(not(unix))]
pub const PATH_MAX: usize = 32_767;

/// Random characters in a temporary file's name: `tempfile`'s default, which
/// [`StagedFile`] and the backups of [`Transaction::commit`] use.
pub const TEMP_RANDOM_LEN: usize = 6;

/// Length of the longest name domegen creates beside an output: its temporary file
/// `.domegen-XXXXXX.part` (the backups `.domegen-XXXXXX.bak`, the commit journal
/// `.domegen-XXXXXX.jnl` and the lock files a single dome takes are no longer).
pub const STAGED_NAME_LEN: usize = TEMP_PREFIX.len() + TEMP_RANDOM_LEN + TEMP_SUFFIX.len();

/// Refuses a path the system would refuse (`ENAMETOOLONG`), so that a long path fails
/// before any work rather than at the final rename.
fn check_length(path: &Path) -> Result<(), String> {
    let len = path.as_os_str().len();
    if len < PATH_MAX {
        return Ok(());
    }
    Err(format!(
        "the path is {len} bytes long; at most {} bytes are allowed (the system's \
         PATH_MAX is {PATH_MAX} with the terminating NUL): use a shorter folder or name",
        PATH_MAX - 1
    ))
}

/// Refuses a folder in which the temporary file staged beside an output would have a
/// path the system refuses: `tempfile` makes its path absolute (the current folder
/// joined with `dir` as given), and the folder lock is taken in the canonical folder,
/// so both must leave room for [`STAGED_NAME_LEN`] bytes.
fn check_staged_length(dir: &Path) -> Result<(), String> {
    let absolute = if dir.is_absolute() {
        dir.to_path_buf()
    } else {
        std::env::current_dir()
            .map_err(|e| format!("cannot read the current folder: {e}"))?
            .join(dir)
    };
    let canonical = std::fs::canonicalize(dir).ok();
    let folder = canonical
        .iter()
        .chain([&absolute])
        .map(|p| p.as_os_str().len())
        .max()
        .unwrap_or(0);
    let staged = folder + 1 + STAGED_NAME_LEN;
    if staged < PATH_MAX {
        return Ok(());
    }
    Err(format!(
        "the temporary file staged beside it ({TEMP_PREFIX}{}{TEMP_SUFFIX}, in the same \
         folder) would be {staged} bytes long as a full path; at most {} bytes are \
         allowed (the system's PATH_MAX is {PATH_MAX} with the terminating NUL): use a \
         shorter folder",
        "X".repeat(TEMP_RANDOM_LEN),
        PATH_MAX - 1
    ))
}

#[cfg(test)]
mod length_tests {
    use super::*;

    /// The temporary file really has the name length the path check reserves room for.
    #[test]
    fn staged_names_are_as_long_as_the_check_assumes() {
        let dir = tempfile::tempdir().unwrap();
        let target = check_output_path(&dir.path().join("x.glb")).unwrap();
        let staged = StagedFile::write(&target, b"x", false).unwrap();
        let name = staged.temp.file_name().unwrap().to_str().unwrap();
        assert!(
            name.starts_with(TEMP_PREFIX) && name.ends_with(TEMP_SUFFIX),
            "{name}"
        );
        assert_eq!(name.len(), STAGED_NAME_LEN, "{name}");
        assert_eq!(STAGED_NAME_LEN, ".domegen-XXXXXX.part".len());
        let backup = backup_of(&Target {
            given: staged.temp.to_path_buf(),
            resolved: staged.temp.to_path_buf(),
        })
        .unwrap();
        assert!(backup.file_name().unwrap().len() <= STAGED_NAME_LEN);
        // The journal and the lock files a single dome creates beside its outputs.
        let journal =
            TEMP_PREFIX.len() + TEMP_RANDOM_LEN + crate::export::lock::JOURNAL_SUFFIX.len();
        assert!(journal <= STAGED_NAME_LEN);
        for lock in [
            crate::export::lock::LOCK_NAME,
            crate::export::lock::DOME_LOCK_NAME,
            crate::export::lock::COMMIT_LOCK_NAME,
        ] {
            assert!(lock.len() <= STAGED_NAME_LEN, "{lock}");
        }
    }

    /// A path of `PATH_MAX - 1` bytes is accepted, one of `PATH_MAX` refused.
    #[test]
    fn the_limit_is_path_max_with_its_nul() {
        let ok = PathBuf::from(format!("/{}", "a".repeat(PATH_MAX - 2)));
        assert_eq!(ok.as_os_str().len(), PATH_MAX - 1);
        assert!(check_length(&ok).is_ok());
        let long = PathBuf::from(format!("/{}", "a".repeat(PATH_MAX - 1)));
        let why = check_length(&long).unwrap_err();
        assert!(why.contains(&format!("{PATH_MAX} bytes long")), "{why}");
        assert!(why.contains(&format!("at most {}", PATH_MAX - 1)), "{why}");
    }
}

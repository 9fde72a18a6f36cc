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

use super::interrupt;
use super::safe_fs::{self, kind_of};
use crate::error::Error;
use std::fs::{File, OpenOptions, TryLockError};
use std::io::{Read, Seek, Write};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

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

/// A folder held open: file operations go through the handle, so they land in the
/// folder that was opened even if its path is renamed or replaced meanwhile.
#[derive(Debug)]
pub struct Folder {
    /// The folder as the user named it (for messages).
    shown: PathBuf,
    /// The path file operations use: `/proc/self/fd/N` for the held handle on Linux,
    /// else the canonical path.
    base: PathBuf,
    #[allow(dead_code)]
    handle: File,
    /// Device and inode of the folder.
    id: (u64, u64),
}

#[cfg(unix)]
fn dev_ino(meta: &std::fs::Metadata) -> (u64, u64) {
    use std::os::unix::fs::MetadataExt;
    (meta.dev(), meta.ino())
}
#[cfg(not(unix))]
fn dev_ino(_: &std::fs::Metadata) -> (u64, u64) {
    (0, 0)
}

/// Whether the folder at `dir` can be written (mode bits, and a read-only mount).
pub fn writable(dir: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::ffi::OsStrExt;
        let Ok(c) = std::ffi::CString::new(dir.as_os_str().as_bytes()) else {
            return false;
        };
        // access(2) answers for the real user, and EROFS on a read-only mount, as root too.
        unsafe { libc::access(c.as_ptr(), libc::W_OK) == 0 }
    }
    #[cfg(not(unix))]
    {
        std::fs::metadata(dir).is_ok_and(|m| !m.permissions().readonly())
    }
}

impl Folder {
    /// Opens the folder `dir` (a symlink to a folder is followed here, once).
    pub fn open(dir: &Path) -> Result<Self, Error> {
        let meta = std::fs::metadata(dir).map_err(|_| match std::fs::symlink_metadata(dir) {
            Ok(m) if m.file_type().is_symlink() => refuse(
                dir,
                "is a dangling symlink; point it at a folder or give another folder",
            ),
            _ => refuse(dir, "does not exist"),
        })?;
        if !meta.is_dir() {
            return Err(refuse(dir, format!("is {}, not a folder", kind_of(&meta))));
        }
        if !writable(dir) {
            return Err(refuse(
                dir,
                "the folder is not writable (permissions or a read-only file system)",
            ));
        }
        let handle =
            File::open(dir).map_err(io(format!("opening the folder {}", dir.display())))?;
        let id = dev_ino(
            &handle
                .metadata()
                .map_err(io(format!("reading the folder {}", dir.display())))?,
        );
        let canonical = std::fs::canonicalize(dir).unwrap_or_else(|_| dir.to_path_buf());
        let base = Self::handle_path(&handle, id).unwrap_or(canonical);
        Ok(Self {
            shown: dir.to_path_buf(),
            base,
            handle,
            id,
        })
    }

    #[cfg(target_os = "linux")]
    fn handle_path(handle: &File, id: (u64, u64)) -> Option<PathBuf> {
        use std::os::fd::AsRawFd;
        let p = PathBuf::from(format!("/proc/self/fd/{}", handle.as_raw_fd()));
        let m = std::fs::metadata(&p).ok()?;
        (m.is_dir() && dev_ino(&m) == id).then_some(p)
    }
    #[cfg(not(target_os = "linux"))]
    fn handle_path(_: &File, _: (u64, u64)) -> Option<PathBuf> {
        None
    }

    /// The path file operations in the folder use.
    pub fn base(&self) -> &Path {
        &self.base
    }

    /// The folder as the user named it.
    pub fn shown(&self) -> &Path {
        &self.shown
    }

    /// `name` in the folder, for file operations.
    pub fn at(&self, name: &str) -> PathBuf {
        self.base.join(name)
    }

    /// `name` in the folder, for messages.
    pub fn shown_at(&self, name: &str) -> PathBuf {
        self.shown.join(name)
    }
}

/// One open lock file.
#[derive(Debug)]
struct LockFile {
    file: File,
    /// Where it is (through the folder's handle).
    path: PathBuf,
    /// Where it is, for messages.
    shown: PathBuf,
    /// Whether this handle holds a lock (only a holder may remove the file).
    held: bool,
}

/// What a lock file may hold: nothing, PID lines or an identity line.
fn lock_like(text: &[u8]) -> bool {
    std::str::from_utf8(text).is_ok_and(|s| {
        s.lines().all(|l| {
            let l = l.trim();
            l.is_empty()
                || l.bytes().all(|b| b.is_ascii_digit())
                || l.strip_prefix("pid ")
                    .is_some_and(|p| p.bytes().all(|b| b.is_ascii_digit()))
                || l.strip_prefix("identity ")
                    .is_some_and(|p| p.bytes().all(|b| b.is_ascii_alphanumeric() || b == b'/'))
        })
    })
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Want {
    Exclusive,
    Shared,
}

impl LockFile {
    /// Opens (creating when `create`) the lock file `name` of `folder`, refusing
    /// anything that is not domegen's own lock file. None when absent and not created.
    fn open(folder: &Folder, name: &str, create: bool) -> Result<Option<Self>, Error> {
        let path = folder.at(name);
        let shown = folder.shown_at(name);
        let mut options = OpenOptions::new();
        options
            .read(true)
            .write(true)
            .create(create)
            .truncate(false);
        #[cfg(unix)]
        {
            use std::os::unix::fs::OpenOptionsExt;
            options
                .custom_flags(libc::O_NOFOLLOW | libc::O_NONBLOCK | libc::O_CLOEXEC)
                .mode(0o644);
        }
        let mut file = match options.open(&path) {
            Ok(f) => f,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound && !create => return Ok(None),
            Err(e) => {
                return Err(match safe_fs::entry(&path) {
                    Some((kind, false)) => refuse(
                        &shown,
                        format!(
                            "is {kind}; domegen never follows or replaces a link or a special file where its lock goes: remove it, or choose another folder"
                        ),
                    ),
                    _ if e.raw_os_error() == Some(libc::EROFS)
                        || e.kind() == std::io::ErrorKind::PermissionDenied =>
                    {
                        refuse(
                            folder.shown(),
                            "the folder is not writable (permissions or a read-only file system)",
                        )
                    }
                    _ => Error::Io {
                        context: format!("opening the lock file {}", shown.display()),
                        source: e,
                    },
                })
            }
        };
        let meta = file
            .metadata()
            .map_err(io(format!("reading the lock file {}", shown.display())))?;
        if !meta.is_file() {
            return Err(refuse(
                &shown,
                format!(
                    "is {}; domegen's lock file must be a regular file: remove it",
                    kind_of(&meta)
                ),
            ));
        }
        #[cfg(unix)]
        {
            use std::os::unix::fs::MetadataExt;
            if meta.nlink() > 1 {
                return Err(refuse(
                    &shown,
                    "has other hard links, so it is not domegen's own lock file; domegen leaves it untouched: remove it, or choose another folder",
                ));
            }
        }
        let mut text = Vec::new();
        let ok = meta.len() <= LOCK_MAX_BYTES
            && (&mut file)
                .take(LOCK_MAX_BYTES + 1)
                .read_to_end(&mut text)
                .is_ok()
            && lock_like(&text);
        if !ok {
            return Err(refuse(
                &shown,
                "holds data domegen did not write, so it is not domegen's lock file; domegen leaves it untouched: remove it, or choose another folder",
            ));
        }
        Ok(Some(Self {
            file,
            path,
            shown,
            held: false,
        }))
    }

    fn try_lock(&mut self, want: Want) -> Result<bool, Error> {
        let r = match want {
            Want::Exclusive => self.file.try_lock(),
            Want::Shared => self.file.try_lock_shared(),
        };
        match r {
            Ok(()) => {
                self.held = true;
                Ok(true)
            }
            Err(TryLockError::WouldBlock) => Ok(false),
            Err(TryLockError::Error(e)) => Err(io(format!("locking {}", self.shown.display()))(e)),
        }
    }

    /// Whether the name still refers to this handle's file.
    fn still_linked(&self) -> bool {
        match (std::fs::symlink_metadata(&self.path), self.file.metadata()) {
            (Ok(a), Ok(b)) => a.file_type().is_file() && dev_ino(&a) == dev_ino(&b),
            _ => false,
        }
    }

    /// Replaces the contents (only of a lock file this handle holds).
    fn write_text(&mut self, text: &str) -> Result<(), Error> {
        self.file
            .set_len(0)
            .and_then(|_| self.file.rewind())
            .and_then(|_| self.file.write_all(text.as_bytes()))
            .map_err(io(format!("writing {}", self.shown.display())))
    }

    fn text(&mut self) -> String {
        let mut s = String::new();
        let _ = self.file.rewind();
        let _ = (&mut self.file).take(LOCK_MAX_BYTES).read_to_string(&mut s);
        s
    }

    /// The PIDs recorded in the file.
    fn pids(&mut self) -> Vec<u32> {
        self.text()
            .lines()
            .filter_map(|l| l.trim().trim_start_matches("pid ").parse().ok())
            .collect()
    }

    /// Removes the file if nobody holds it (a handle that only takes it now and then).
    fn release_unheld(mut self) {
        self.held = true;
    }

    /// Removes the file if this handle is its last holder.
    fn release(&self) {
        if self.held && self.file.try_lock().is_ok() && self.still_linked() {
            let _ = std::fs::remove_file(&self.path);
        }
    }
}

impl Drop for LockFile {
    fn drop(&mut self) {
        self.release();
    }
}

/// Takes the lock file `name` of `folder` as `want`, retrying for up to `patience`
/// while it is busy. `Ok(Err(file))`: still busy (the file stays open, unlocked, to
/// read who holds it).
fn take(
    folder: &Folder,
    name: &str,
    want: Want,
    patience: Duration,
) -> Result<Result<LockFile, LockFile>, Error> {
    let started = Instant::now();
    loop {
        let mut file = LockFile::open(folder, name, true)?.expect("created");
        if file.try_lock(want)? {
            // The last holder may have removed it between our open and our lock.
            if file.still_linked() {
                return Ok(Ok(file));
            }
            continue;
        }
        if started.elapsed() >= patience {
            return Ok(Err(file));
        }
        std::thread::sleep(Duration::from_millis(5));
    }
}

/// Whether some run holds the lock file `name` of `folder` (which is left as it is).
fn busy(folder: &Folder, name: &str) -> Result<Option<Vec<u32>>, Error> {
    match safe_fs::entry(&folder.at(name)) {
        None => return Ok(None),
        Some((_, true)) => {}
        Some((kind, false)) => {
            return Err(refuse(
                &folder.shown_at(name),
                format!("is {kind}; domegen's lock file must be a regular file: remove it"),
            ))
        }
    }
    let Some(mut file) = LockFile::open(folder, name, false)? else {
        return Ok(None);
    };
    if file.try_lock(Want::Exclusive)? {
        Ok(None) // stale: removed on drop
    } else {
        Ok(Some(file.pids()))
    }
}

/// The PIDs of the runs holding any shard of the folder's sequence.
fn shard_holders(folder: &Folder) -> Vec<u32> {
    let mut pids = Vec::new();
    for e in std::fs::read_dir(folder.base())
        .into_iter()
        .flatten()
        .flatten()
    {
        let name = e.file_name().to_string_lossy().into_owned();
        if name.starts_with(".domegen-shard-") && name.ends_with(".lock") {
            if let Ok(Some(found)) = busy(folder, &name) {
                pids.extend(found);
            }
        }
    }
    pids.sort_unstable();
    pids.dedup();
    pids
}

fn holders_text(pids: &[u32]) -> String {
    match pids {
        [] => "another domegen run".to_string(),
        [p] => format!("domegen process {p}"),
        _ => format!(
            "domegen processes {}",
            pids.iter()
                .map(|p| p.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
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

/// A folder some run holds: its handle and its commit lock file (open, locked only
/// across a commit; the slot also serialises this process's own commits).
#[derive(Debug)]
struct Held {
    folder: Folder,
    commit: Mutex<Option<LockFile>>,
}

/// The folders this process holds, for the commit lock.
static HELD: Mutex<Vec<Arc<Held>>> = Mutex::new(Vec::new());

/// The folders of `dirs` this process holds (each once, in a fixed order), less those
/// whose commit lock is in `already`.
pub fn held_folders(dirs: &[PathBuf], already: &[&CommitGuard<'_>]) -> Vec<HeldFolder> {
    let mut ids: Vec<(u64, u64)> = dirs
        .iter()
        .filter_map(|d| std::fs::metadata(d).ok().map(|m| dev_ino(&m)))
        .collect();
    ids.sort_unstable();
    ids.dedup();
    let all = HELD.lock().unwrap_or_else(|e| e.into_inner());
    ids.iter()
        .filter(|id| !already.iter().any(|g| g.held.folder.id == **id))
        .filter_map(|id| all.iter().find(|h| h.folder.id == *id).cloned())
        .map(HeldFolder)
        .collect()
}

/// A folder this process holds, whose commit lock can be taken.
#[derive(Debug)]
pub struct HeldFolder(Arc<Held>);

impl HeldFolder {
    /// Takes the folder's commit lock.
    pub fn commit_guard(&self) -> Result<CommitGuard<'_>, Error> {
        CommitGuard::take(&self.0)
    }
}

/// A held lock on one folder; released (and its files removed if nobody else holds
/// them) on drop.
#[derive(Debug)]
pub struct FolderLock {
    held: Arc<Held>,
    /// Role locks first, the folder lock last (dropped in this order).
    role: Vec<LockFile>,
    main: Option<LockFile>,
    _release: interrupt::Registered,
}

/// How long a run waits for another run's momentary hold (a sweep, a commit).
const PATIENCE: Duration = Duration::from_secs(30);

impl FolderLock {
    /// Takes `dir` for `mode` (see the module docs), recovering and sweeping first
    /// when no other run is in the folder. A busy folder is [`Error::OutputPath`]
    /// (exit 2).
    pub fn acquire(dir: &Path, mode: Mode) -> Result<Self, Error> {
        let folder = Folder::open(dir)?;
        let main = match take(&folder, LOCK_NAME, Want::Exclusive, Duration::ZERO)? {
            Ok(main) => {
                recover_and_sweep(&folder);
                main.file
                    .lock_shared()
                    .map_err(io(format!("locking {}", main.shown.display())))?;
                main
            }
            Err(open) => {
                drop(open);
                // Only a sweep holds it exclusively, for a moment.
                take(&folder, LOCK_NAME, Want::Shared, Duration::from_secs(2))?.map_err(|mut f| {
                    refuse(
                        dir,
                        format!(
                            "the folder is in use by {} (lock {}); wait for it to finish or choose another folder",
                            holders_text(&f.pids()),
                            f.shown.display()
                        ),
                    )
                })?
            }
        };
        let mut role = Vec::new();
        match &mode {
            Mode::Dome => {
                let dome = take(&folder, DOME_LOCK_NAME, Want::Shared, PATIENCE)?
                    .map_err(|_| refuse(dir, "the folder is in use by a time-lapse starting in it; wait for it to finish or choose another folder"))?;
                role.push(dome);
                if busy(&folder, SEQUENCE_LOCK_NAME)?.is_some() {
                    return Err(refuse(
                        dir,
                        format!(
                            "the folder is in use by a time-lapse ({}); wait for it to finish or choose another folder",
                            holders_text(&shard_holders(&folder))
                        ),
                    ));
                }
            }
            Mode::Sequence { identity, shard } => {
                let joining =
                    take(&folder, COMMIT_LOCK_NAME, Want::Exclusive, PATIENCE)?.map_err(|_| {
                        refuse(
                            dir,
                            "the folder is busy committing another run's files; try again",
                        )
                    })?;
                let line = format!("identity {identity}\n");
                let sequence = match take(
                    &folder,
                    SEQUENCE_LOCK_NAME,
                    Want::Exclusive,
                    Duration::ZERO,
                )? {
                    Ok(mut first) => {
                        first.write_text(&line)?;
                        first
                            .file
                            .lock_shared()
                            .map_err(io(format!("locking {}", first.shown.display())))?;
                        first
                    }
                    Err(open) => {
                        drop(open);
                        let mut joined = take(&folder, SEQUENCE_LOCK_NAME, Want::Shared, PATIENCE)?
                            .map_err(|_| {
                                refuse(dir, "the folder's sequence lock stays busy; try again")
                            })?;
                        if joined.text() != line {
                            return Err(refuse(
                                dir,
                                format!(
                                    "the folder is in use by {} rendering a different sequence (or the same one split into a different number of shards); wait for it to finish or choose another folder",
                                    holders_text(&shard_holders(&folder))
                                ),
                            ));
                        }
                        joined
                    }
                };
                drop(joining);
                role.push(sequence);
                let name = shard_lock_name(shard.0, shard.1);
                let mut mine = take(&folder, &name, Want::Exclusive, Duration::ZERO)?.map_err(|mut f| {
                    let what = if shard.1 == 1 {
                        "this sequence".to_string()
                    } else {
                        format!("shard {}/{} of this sequence", shard.0, shard.1)
                    };
                    refuse(
                        dir,
                        format!(
                            "the folder is in use by {} rendering {what}; wait for it to finish or choose another folder",
                            holders_text(&f.pids())
                        ),
                    )
                })?;
                mine.write_text(&format!("pid {}\n", std::process::id()))?;
                role.push(mine);
                if busy(&folder, DOME_LOCK_NAME)?.is_some() {
                    return Err(refuse(
                        dir,
                        "the folder is in use by a single-dome run writing into it; wait for it to finish or choose another folder",
                    ));
                }
            }
        }
        let held = Arc::new(Held {
            folder,
            commit: Mutex::new(None),
        });
        HELD.lock()
            .unwrap_or_else(|e| e.into_inner())
            .push(held.clone());
        // On a signal: release every lock file this run holds in the folder.
        let release = {
            let mut files: Vec<(File, PathBuf)> = Vec::new();
            for l in role.iter().chain(std::iter::once(&main)) {
                if let Ok(f) = l.file.try_clone() {
                    files.push((f, l.path.clone()));
                }
            }
            let commit_lock = held.folder.at(COMMIT_LOCK_NAME);
            interrupt::register_release(Box::new(move || {
                for (f, path) in &files {
                    let linked = match (std::fs::symlink_metadata(path), f.metadata()) {
                        (Ok(a), Ok(b)) => dev_ino(&a) == dev_ino(&b),
                        _ => false,
                    };
                    if linked && f.try_lock().is_ok() {
                        let _ = std::fs::remove_file(path);
                    }
                }
                // The commit lock, unless another run holds it (no commit of this
                // run is in progress when a signal is handled).
                if let Ok(Some((f, _))) = safe_fs::open_regular(&commit_lock) {
                    let linked = match (std::fs::symlink_metadata(&commit_lock), f.metadata()) {
                        (Ok(a), Ok(b)) => dev_ino(&a) == dev_ino(&b),
                        _ => false,
                    };
                    if linked && f.try_lock().is_ok() {
                        let _ = std::fs::remove_file(&commit_lock);
                    }
                }
            }))
        };
        Ok(Self {
            held,
            role,
            main: Some(main),
            _release: release,
        })
    }

    /// The held folder.
    pub fn folder(&self) -> &Folder {
        &self.held.folder
    }

    /// Takes the folder's commit lock (this process's commits and other runs').
    pub fn commit_guard(&self) -> Result<CommitGuard<'_>, Error> {
        CommitGuard::take(&self.held)
    }
}

impl Drop for FolderLock {
    fn drop(&mut self) {
        HELD.lock()
            .unwrap_or_else(|e| e.into_inner())
            .retain(|h| !Arc::ptr_eq(h, &self.held));
        if let Some(f) = self
            .held
            .commit
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .take()
        {
            f.release_unheld();
        }
        self.role.clear();
        self.main.take();
    }
}

/// The commit lock of one folder, held while it lives.
#[derive(Debug)]
pub struct CommitGuard<'a> {
    slot: std::sync::MutexGuard<'a, Option<LockFile>>,
    held: &'a Held,
}

impl<'a> CommitGuard<'a> {
    fn take(held: &'a Held) -> Result<Self, Error> {
        let mut slot = held.commit.lock().unwrap_or_else(|e| e.into_inner());
        let started = Instant::now();
        loop {
            if slot.as_ref().is_none_or(|f| !f.still_linked()) {
                // Another run, leaving, removed the file: open the one now there.
                *slot =
                    Some(LockFile::open(&held.folder, COMMIT_LOCK_NAME, true)?.expect("created"));
            }
            let file = slot.as_mut().expect("opened");
            if file.try_lock(Want::Exclusive)? {
                if file.still_linked() {
                    return Ok(Self { slot, held });
                }
                let _ = file.file.unlock();
                continue;
            }
            if started.elapsed() >= PATIENCE {
                return Err(refuse(
                    held.folder.shown(),
                    "another run's commit into this folder did not finish within 30 s",
                ));
            }
            std::thread::sleep(Duration::from_millis(2));
        }
    }
}

impl Drop for CommitGuard<'_> {
    fn drop(&mut self) {
        if let Some(f) = self.slot.as_ref() {
            let _ = f.file.unlock();
        }
    }
}

/// Rolls back the commits killed runs left half-done, then removes stale temporary
/// files (see the module docs). Returns what it restored and removed.
fn recover_and_sweep(folder: &Folder) -> Vec<PathBuf> {
    let mut touched = Vec::new();
    let names: Vec<String> = std::fs::read_dir(folder.base())
        .into_iter()
        .flatten()
        .flatten()
        .filter(|e| e.file_type().is_ok_and(|t| t.is_file()))
        .filter_map(|e| e.file_name().to_str().map(String::from))
        .collect();
    for name in names
        .iter()
        .filter(|n| n.starts_with(super::stage::TEMP_PREFIX) && n.ends_with(JOURNAL_SUFFIX))
    {
        let path = folder.at(name);
        if let Ok(Some(text)) = safe_fs::read_bounded(&path, super::stage::JOURNAL_MAX_BYTES) {
            for entry in super::stage::parse_journal(&text) {
                let target = folder.at(&entry.target);
                match &entry.backup {
                    Some(b) if safe_fs::entry(&folder.at(b)).is_some_and(|(_, r)| r) => {
                        if std::fs::rename(folder.at(b), &target).is_ok() {
                            touched.push(folder.shown_at(&entry.target));
                        }
                    }
                    Some(_) => {}
                    None => {
                        if safe_fs::entry(&target).is_some_and(|(_, r)| r)
                            && std::fs::remove_file(&target).is_ok()
                        {
                            touched.push(folder.shown_at(&entry.target));
                        }
                    }
                }
            }
        }
        if std::fs::remove_file(&path).is_ok() {
            touched.push(folder.shown_at(name));
        }
    }
    for e in std::fs::read_dir(folder.base())
        .into_iter()
        .flatten()
        .flatten()
    {
        let name = e.file_name();
        let Some(name) = name.to_str() else { continue };
        let regular = e.file_type().map(|t| t.is_file()).unwrap_or(false);
        if regular && is_temp_name(name) && std::fs::remove_file(folder.at(name)).is_ok() {
            touched.push(folder.shown_at(name));
        }
    }
    touched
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

#[cfg(all(test, unix))]
mod tests {
    use super::*;

    #[test]
    fn lock_contents_domegen_writes_are_recognised_and_nothing_else() {
        assert!(lock_like(b""));
        assert!(lock_like(b"1234\n"));
        assert!(lock_like(b"pid 99\n"));
        assert!(lock_like(b"identity 0a1b2c/3\n"));
        assert!(!lock_like(b"precious\n"));
        assert!(!lock_like(b"pid 12 and more\n"));
        assert!(!lock_like(&[0xff, 0xfe]));
    }
}

//! The locks a run holds: [`FolderLock`] (the folder lock and the role locks of a
//! single dome or of one shard of a sequence) and [`CommitGuard`] (a folder's commit
//! lock, one commit at a time).

use super::*;

/// A folder some run holds: its handle and its commit lock file (open, locked only
/// across a commit; the slot also serialises this process's own commits).
#[derive(Debug)]
pub(super) struct Held {
    pub(super) folder: Folder,
    pub(super) commit: Mutex<Option<LockFile>>,
}

/// The folders this process holds, for the commit lock.
pub(super) static HELD: Mutex<Vec<Arc<Held>>> = Mutex::new(Vec::new());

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
pub(super) const PATIENCE: Duration = Duration::from_secs(30);

impl FolderLock {
    /// Takes `dir` for `mode` (see the module docs), recovering and sweeping first
    /// when no other run is in the folder. A busy folder is [`Error::OutputPath`]
    /// (exit 2).
    pub fn acquire(dir: &Path, mode: Mode) -> Result<Self, Error> {
        let folder = Folder::open(dir)?;
        let main = take_folder_lock(&folder, dir)?;
        let role = match &mode {
            Mode::Dome => take_dome_role(&folder, dir)?,
            Mode::Sequence { identity, shard } => {
                take_sequence_role(&folder, dir, identity, *shard)?
            }
        };
        let held = Arc::new(Held {
            folder,
            commit: Mutex::new(None),
        });
        HELD.lock()
            .unwrap_or_else(|e| e.into_inner())
            .push(held.clone());
        let release = release_on_signal(&held, role.iter().chain(std::iter::once(&main)));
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

/// The folder lock: taken exclusively for a moment to recover and sweep when no other
/// run is in the folder, then held shared.
fn take_folder_lock(folder: &Folder, dir: &Path) -> Result<LockFile, Error> {
    match take(folder, LOCK_NAME, Want::Exclusive, Duration::ZERO)? {
        Ok(main) => {
            recover_and_sweep(folder);
            main.file
                .lock_shared()
                .map_err(io(format!("locking {}", main.shown.display())))?;
            Ok(main)
        }
        Err(open) => {
            drop(open);
            // Only a sweep holds it exclusively, for a moment.
            take(folder, LOCK_NAME, Want::Shared, Duration::from_secs(2))?.map_err(|mut f| {
                refuse(
                    dir,
                    format!(
                        "the folder is in use by {} (lock {}); wait for it to finish or choose another folder",
                        holders_text(&f.pids()),
                        f.shown.display()
                    ),
                )
            })
        }
    }
}

/// A single dome's role lock: the dome lock, refused beside a time-lapse.
fn take_dome_role(folder: &Folder, dir: &Path) -> Result<Vec<LockFile>, Error> {
    let dome = take(folder, DOME_LOCK_NAME, Want::Shared, PATIENCE)?
        .map_err(|_| refuse(dir, "the folder is in use by a time-lapse starting in it; wait for it to finish or choose another folder"))?;
    if busy(folder, SEQUENCE_LOCK_NAME)?.is_some() {
        return Err(refuse(
            dir,
            format!(
                "the folder is in use by a time-lapse ({}); wait for it to finish or choose another folder",
                holders_text(&shard_holders(folder))
            ),
        ));
    }
    Ok(vec![dome])
}

/// A shard's role locks: the sequence lock (its identity written by the first shard,
/// checked by the others, under the commit lock) and the shard's own lock, refused
/// beside a single dome.
fn take_sequence_role(
    folder: &Folder,
    dir: &Path,
    identity: &str,
    shard: (usize, usize),
) -> Result<Vec<LockFile>, Error> {
    let mut role = Vec::new();
    let joining = take(folder, COMMIT_LOCK_NAME, Want::Exclusive, PATIENCE)?.map_err(|_| {
        refuse(
            dir,
            "the folder is busy committing another run's files; try again",
        )
    })?;
    let line = format!("identity {identity}\n");
    let sequence = match take(folder, SEQUENCE_LOCK_NAME, Want::Exclusive, Duration::ZERO)? {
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
            let mut joined = take(folder, SEQUENCE_LOCK_NAME, Want::Shared, PATIENCE)?
                .map_err(|_| refuse(dir, "the folder's sequence lock stays busy; try again"))?;
            if joined.text() != line {
                return Err(refuse(
                    dir,
                    format!(
                        "the folder is in use by {} rendering a different sequence (or the same one split into a different number of shards); wait for it to finish or choose another folder",
                        holders_text(&shard_holders(folder))
                    ),
                ));
            }
            joined
        }
    };
    drop(joining);
    role.push(sequence);
    let name = shard_lock_name(shard.0, shard.1);
    let mut mine = take(folder, &name, Want::Exclusive, Duration::ZERO)?.map_err(|mut f| {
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
    if busy(folder, DOME_LOCK_NAME)?.is_some() {
        return Err(refuse(
            dir,
            "the folder is in use by a single-dome run writing into it; wait for it to finish or choose another folder",
        ));
    }
    Ok(role)
}

/// On a signal: release every lock file of `held` this run holds, and the commit lock
/// unless another run holds it.
fn release_on_signal<'a>(
    held: &Held,
    locks: impl Iterator<Item = &'a LockFile>,
) -> interrupt::Registered {
    let mut files: Vec<(File, PathBuf)> = Vec::new();
    for l in locks {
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
    pub(super) slot: std::sync::MutexGuard<'a, Option<LockFile>>,
    pub(super) held: &'a Held,
}

impl<'a> CommitGuard<'a> {
    pub(super) fn take(held: &'a Held) -> Result<Self, Error> {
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

//! One lock file: opened without following links, refused unless it holds only what
//! domegen writes there, locked shared or exclusive with patience, and removed by its
//! last holder; the holders a busy lock names.

use super::*;

/// One open lock file.
#[derive(Debug)]
pub(super) struct LockFile {
    pub(super) file: File,
    /// Where it is (through the folder's handle).
    pub(super) path: PathBuf,
    /// Where it is, for messages.
    pub(super) shown: PathBuf,
    /// Whether this handle holds a lock (only a holder may remove the file).
    pub(super) held: bool,
}

/// What a lock file may hold: nothing, PID lines or an identity line.
pub(super) fn lock_like(text: &[u8]) -> bool {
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
pub(super) enum Want {
    Exclusive,
    Shared,
}

impl LockFile {
    /// Opens (creating when `create`) the lock file `name` of `folder`, refusing
    /// anything that is not domegen's own lock file. None when absent and not created.
    pub(super) fn open(folder: &Folder, name: &str, create: bool) -> Result<Option<Self>, Error> {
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

    pub(super) fn try_lock(&mut self, want: Want) -> Result<bool, Error> {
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
    pub(super) fn still_linked(&self) -> bool {
        match (std::fs::symlink_metadata(&self.path), self.file.metadata()) {
            (Ok(a), Ok(b)) => a.file_type().is_file() && dev_ino(&a) == dev_ino(&b),
            _ => false,
        }
    }

    /// Replaces the contents (only of a lock file this handle holds).
    pub(super) fn write_text(&mut self, text: &str) -> Result<(), Error> {
        self.file
            .set_len(0)
            .and_then(|_| self.file.rewind())
            .and_then(|_| self.file.write_all(text.as_bytes()))
            .map_err(io(format!("writing {}", self.shown.display())))
    }

    pub(super) fn text(&mut self) -> String {
        let mut s = String::new();
        let _ = self.file.rewind();
        let _ = (&mut self.file).take(LOCK_MAX_BYTES).read_to_string(&mut s);
        s
    }

    /// The PIDs recorded in the file.
    pub(super) fn pids(&mut self) -> Vec<u32> {
        self.text()
            .lines()
            .filter_map(|l| l.trim().trim_start_matches("pid ").parse().ok())
            .collect()
    }

    /// Removes the file if nobody holds it (a handle that only takes it now and then).
    pub(super) fn release_unheld(mut self) {
        self.held = true;
    }

    /// Removes the file if this handle is its last holder.
    pub(super) fn release(&self) {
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
pub(super) fn take(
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
pub(super) fn busy(folder: &Folder, name: &str) -> Result<Option<Vec<u32>>, Error> {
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
pub(super) fn shard_holders(folder: &Folder) -> Vec<u32> {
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

pub(super) fn holders_text(pids: &[u32]) -> String {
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

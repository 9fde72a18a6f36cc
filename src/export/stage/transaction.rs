//! The write path's [`Transaction`]: staged files read back and verified, then
//! committed together under the folders' commit locks, with a journal that lets the
//! next run roll back a commit a killed run left half-done.

use super::*;
use crate::error::Error;
use std::io::Write;
use std::path::{Path, PathBuf};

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

pub(super) fn file_name_of(path: &Path) -> Option<String> {
    path.file_name().and_then(|n| n.to_str()).map(String::from)
}

/// A file written to a temporary name beside its target, not yet in place.
/// Dropping it without committing deletes it.
#[derive(Debug)]
pub struct StagedFile {
    pub(super) temp: tempfile::TempPath,
    target: Target,
    _registered: crate::export::interrupt::Registered,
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
        let (mut temp, registered) = crate::export::interrupt::register_temp(|| {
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

/// SHA-256 of `bytes` as lowercase hex.
fn sha256_hex(bytes: &[u8]) -> String {
    use sha2::Digest;
    sha2::Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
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
    pub fn stage<E: std::fmt::Display>(
        &mut self,
        target: &Target,
        bytes: &[u8],
        verify: impl FnOnce(&[u8]) -> Result<(), E>,
    ) -> Result<(), Error> {
        let staged = StagedFile::write(target, bytes, false)?;
        self.check(target, staged, verify)
    }

    /// [`Transaction::stage`] of bytes the caller has no further use for: they are
    /// dropped once written, before the read-back, so that a large file (an animated
    /// dome) is in memory once rather than twice while it is verified.
    pub fn stage_owned<E: std::fmt::Display>(
        &mut self,
        target: &Target,
        bytes: Vec<u8>,
        verify: impl FnOnce(&[u8]) -> Result<(), E>,
    ) -> Result<(), Error> {
        let staged = StagedFile::write(target, &bytes, false)?;
        drop(bytes);
        self.check(target, staged, verify)
    }

    /// Reads `staged` back, verifies it (syncing it meanwhile in a durable
    /// transaction) and keeps it for the commit.
    fn check<E: std::fmt::Display>(
        &mut self,
        target: &Target,
        staged: StagedFile,
        verify: impl FnOnce(&[u8]) -> Result<(), E>,
    ) -> Result<(), Error> {
        let hashing = self.hashes.is_some();
        let check = || -> Result<Option<String>, Error> {
            let read = staged.read_back()?;
            verify(&read).map_err(|why| Error::Verification {
                path: target.given.clone(),
                why: why.to_string(),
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
    /// lock of each folder this process holds ([`crate::export::lock`]). New files get the
    /// ordinary mode of a new file (0644 on Unix) rather than the temporary file's 0600;
    /// a replaced file keeps its own mode.
    pub fn commit(self) -> Result<Vec<PathBuf>, Error> {
        self.commit_holding(&[])
    }

    /// [`Transaction::commit`] by a caller that already holds the commit locks in
    /// `held`.
    pub fn commit_holding(
        self,
        held: &[&crate::export::lock::CommitGuard<'_>],
    ) -> Result<Vec<PathBuf>, Error> {
        let io = |context: String| move |source| Error::Io { context, source };
        // A signal waits until the commit is complete or undone.
        let _no_signal = crate::export::interrupt::commit_section();
        let dirs: Vec<PathBuf> = self
            .staged
            .iter()
            .map(|s| parent_dir(&s.target.resolved))
            .chain(self.removed.iter().map(|t| parent_dir(&t.resolved)))
            .collect();
        let folders = crate::export::lock::held_folders(&dirs, held);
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
pub(super) fn write_journals<'a>(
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
            .suffix(crate::export::lock::JOURNAL_SUFFIX)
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
pub(super) fn backup_of(target: &Target) -> Result<tempfile::TempPath, Error> {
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

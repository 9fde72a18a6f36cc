//! Writing files so that a failed run leaves nothing behind: every file goes to a
//! temporary file in the target folder, is checked, and is renamed into place.

use crate::error::Error;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Checks, before any work, that `path` can receive a file: its folder exists and
/// is a folder, and `path` itself is not a directory.
pub fn check_output_path(path: &Path) -> Result<(), Error> {
    let bad = |why: &str| Error::OutputPath {
        path: path.to_path_buf(),
        why: why.to_string(),
    };
    if path.as_os_str().is_empty() {
        return Err(bad("the path is empty"));
    }
    if path.is_dir() {
        return Err(bad("is a directory; give a file name such as sky.glb"));
    }
    if path.file_name().is_none() {
        return Err(bad("has no file name"));
    }
    let dir = parent_dir(path);
    if !dir.exists() {
        return Err(bad(&format!("the folder {} does not exist", dir.display())));
    }
    if !dir.is_dir() {
        return Err(bad(&format!("{} is not a folder", dir.display())));
    }
    Ok(())
}

/// The folder a path's file lands in (`.` for a bare file name).
pub fn parent_dir(path: &Path) -> PathBuf {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// A file written to a temporary name beside its target, not yet in place.
/// Dropping it without [`StagedFile::commit`] deletes it.
#[derive(Debug)]
pub struct StagedFile {
    temp: tempfile::NamedTempFile,
    target: PathBuf,
}

impl StagedFile {
    /// Writes `bytes` to a temporary file in `target`'s folder and syncs it to disk.
    pub fn write(target: &Path, bytes: &[u8]) -> Result<Self, Error> {
        Self::write_with(target, bytes, true)
    }

    /// Like [`StagedFile::write`]; `durable: false` skips the `fsync`. The rename is
    /// still atomic, so an interrupted process (Ctrl-C, SIGKILL) never leaves a partial
    /// file; only a power loss could lose an un-synced frame. Time-lapse frames use it.
    pub fn write_with(target: &Path, bytes: &[u8], durable: bool) -> Result<Self, Error> {
        let io = |context: String| move |source| Error::Io { context, source };
        let dir = parent_dir(target);
        let mut temp = tempfile::Builder::new()
            .prefix(".domegen-")
            .suffix(".part")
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
            target: target.to_path_buf(),
        })
    }

    /// The temporary file's path (for reading it back before committing).
    pub fn temp_path(&self) -> &Path {
        self.temp.path()
    }

    /// Reads the staged bytes back from disk.
    pub fn read_back(&self) -> Result<Vec<u8>, Error> {
        std::fs::read(self.temp.path()).map_err(|source| Error::Io {
            context: format!("reading back {}", self.temp.path().display()),
            source,
        })
    }

    /// Renames the file into place (atomic on one filesystem). The file gets the
    /// ordinary mode of a new file (0644 on Unix) rather than the temporary file's 0600,
    /// so web servers and other users can read it.
    pub fn commit(self) -> Result<PathBuf, Error> {
        let target = self.target.clone();
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            std::fs::set_permissions(self.temp.path(), std::fs::Permissions::from_mode(0o644))
                .map_err(|source| Error::Io {
                    context: format!("setting permissions of {}", self.temp.path().display()),
                    source,
                })?;
        }
        self.temp.persist(&target).map_err(|e| Error::Io {
            context: format!("renaming into {}", target.display()),
            source: e.error,
        })?;
        Ok(target)
    }
}

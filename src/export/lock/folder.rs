//! The folder handle: a folder held open, so that every file operation lands in the
//! folder that was opened even if its path is renamed or replaced meanwhile.

use super::*;

/// A folder held open: file operations go through the handle, so they land in the
/// folder that was opened even if its path is renamed or replaced meanwhile.
#[derive(Debug)]
pub struct Folder {
    /// The folder as the user named it (for messages).
    pub(super) shown: PathBuf,
    /// The path file operations use: `/proc/self/fd/N` for the held handle on Linux,
    /// else the canonical path.
    pub(super) base: PathBuf,
    #[allow(dead_code)]
    pub(super) handle: File,
    /// Device and inode of the folder.
    pub(super) id: (u64, u64),
}

#[cfg(unix)]
pub(super) fn dev_ino(meta: &std::fs::Metadata) -> (u64, u64) {
    use std::os::unix::fs::MetadataExt;
    (meta.dev(), meta.ino())
}
#[cfg(not(unix))]
pub(super) fn dev_ino(_: &std::fs::Metadata) -> (u64, u64) {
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
    pub(super) fn handle_path(handle: &File, id: (u64, u64)) -> Option<PathBuf> {
        use std::os::fd::AsRawFd;
        let p = PathBuf::from(format!("/proc/self/fd/{}", handle.as_raw_fd()));
        let m = std::fs::metadata(&p).ok()?;
        (m.is_dir() && dev_ino(&m) == id).then_some(p)
    }
    #[cfg(not(target_os = "linux"))]
    pub(super) fn handle_path(_: &File, _: (u64, u64)) -> Option<PathBuf> {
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

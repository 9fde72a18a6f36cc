//! Reads inside folders domegen manages: a file is opened without following a symlink
//! and without blocking (a FIFO or a device answers at once), its type is checked on
//! the open handle before a byte is read, and no read takes more than the largest file
//! domegen itself could have written there.

use std::io::Read;
use std::path::Path;

/// Why a file in a managed folder was not read.
#[derive(Debug)]
pub enum ReadRefusal {
    /// The name is a symlink, directory, FIFO, device or socket.
    NotRegular(&'static str),
    /// The file is larger than anything domegen writes under that name.
    TooLarge {
        /// Its size, bytes.
        len: u64,
        /// The most domegen could have written, bytes.
        max: u64,
    },
    /// Opening or reading failed.
    Io(std::io::Error),
}

impl std::fmt::Display for ReadRefusal {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ReadRefusal::NotRegular(kind) => write!(f, "is {kind}, not a regular file"),
            ReadRefusal::TooLarge { len, max } => write!(
                f,
                "is {len} bytes, larger than the {max} bytes domegen writes under that name"
            ),
            ReadRefusal::Io(e) => write!(f, "cannot be read: {e}"),
        }
    }
}

/// The kind of what `meta` describes, for messages ("a symlink", "a FIFO (named pipe)").
pub fn kind_of(meta: &std::fs::Metadata) -> &'static str {
    let t = meta.file_type();
    if t.is_symlink() {
        return "a symlink";
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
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
    if t.is_dir() {
        "a directory"
    } else if t.is_file() {
        "a regular file"
    } else {
        "not a regular file"
    }
}

/// What a name in a folder is, without following a symlink: None when nothing is
/// there, else its kind ([`kind_of`]) and whether it is a regular file.
pub fn entry(path: &Path) -> Option<(&'static str, bool)> {
    let meta = std::fs::symlink_metadata(path).ok()?;
    Some((kind_of(&meta), meta.file_type().is_file()))
}

/// Opens `path` for reading: never follows a symlink in the last component, never
/// blocks on a FIFO, and checks on the handle that it is a regular file.
/// `Ok(None)` when nothing is there.
pub fn open_regular(path: &Path) -> Result<Option<(std::fs::File, u64)>, ReadRefusal> {
    let mut options = std::fs::OpenOptions::new();
    options.read(true);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        options.custom_flags(libc::O_NOFOLLOW | libc::O_NONBLOCK | libc::O_CLOEXEC);
    }
    let file = match options.open(path) {
        Ok(f) => f,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        #[cfg(unix)]
        Err(e) if e.raw_os_error() == Some(libc::ELOOP) => {
            return Err(ReadRefusal::NotRegular("a symlink"))
        }
        Err(e) => {
            // A socket cannot be opened at all; name what is there.
            return match std::fs::symlink_metadata(path) {
                Ok(m) if !m.is_file() => Err(ReadRefusal::NotRegular(kind_of(&m))),
                _ => Err(ReadRefusal::Io(e)),
            };
        }
    };
    let meta = file.metadata().map_err(ReadRefusal::Io)?;
    if !meta.is_file() {
        return Err(ReadRefusal::NotRegular(kind_of(&meta)));
    }
    Ok(Some((file, meta.len())))
}

/// Reads a whole regular file of at most `max` bytes (see [`open_regular`]); a larger
/// file, or one that grows past `max` while it is read, is refused unread beyond that.
pub fn read_bounded(path: &Path, max: u64) -> Result<Option<Vec<u8>>, ReadRefusal> {
    let Some((file, len)) = open_regular(path)? else {
        return Ok(None);
    };
    if len > max {
        return Err(ReadRefusal::TooLarge { len, max });
    }
    let mut bytes = Vec::with_capacity(len as usize);
    file.take(max.saturating_add(1))
        .read_to_end(&mut bytes)
        .map_err(ReadRefusal::Io)?;
    if bytes.len() as u64 > max {
        return Err(ReadRefusal::TooLarge {
            len: bytes.len() as u64,
            max,
        });
    }
    Ok(Some(bytes))
}

#[cfg(all(test, unix))]
mod tests {
    use super::*;

    #[test]
    fn links_fifos_and_oversized_files_are_refused_unread() {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        std::fs::write(d.join("a"), b"12345").unwrap();
        assert_eq!(read_bounded(&d.join("a"), 5).unwrap().unwrap(), b"12345");
        assert!(matches!(
            read_bounded(&d.join("a"), 4),
            Err(ReadRefusal::TooLarge { len: 5, max: 4 })
        ));
        assert!(read_bounded(&d.join("missing"), 9).unwrap().is_none());
        std::os::unix::fs::symlink("a", d.join("link")).unwrap();
        assert!(matches!(
            read_bounded(&d.join("link"), 9),
            Err(ReadRefusal::NotRegular("a symlink"))
        ));
        std::os::unix::fs::symlink("nowhere", d.join("dangling")).unwrap();
        assert!(matches!(
            read_bounded(&d.join("dangling"), 9),
            Err(ReadRefusal::NotRegular("a symlink"))
        ));
        let fifo = d.join("fifo");
        let c = std::ffi::CString::new(fifo.to_str().unwrap()).unwrap();
        assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
        // Would block for ever on a plain open.
        assert!(matches!(
            read_bounded(&fifo, 9),
            Err(ReadRefusal::NotRegular("a FIFO (named pipe)"))
        ));
        std::fs::create_dir(d.join("dir")).unwrap();
        assert!(matches!(
            read_bounded(&d.join("dir"), 9),
            Err(ReadRefusal::NotRegular("a directory"))
        ));
        assert!(matches!(
            read_bounded(Path::new("/dev/zero"), 9),
            Err(ReadRefusal::NotRegular("a character device"))
        ));
    }
}

//! The checks of the write path's output paths before any work ([`plan`],
//! [`plan_with_inputs`], [`check_managed_path`]): folders, names, lengths, kinds of
//! file, no file named twice, no output replacing an input.

use super::*;
use crate::error::Error;
use std::path::Path;
#[cfg(test)]
use transaction::{backup_of, StagedFile};

pub(super) fn bad(path: &Path, why: impl Into<String>) -> Error {
    Error::OutputPath {
        path: path.to_path_buf(),
        why: why.into(),
    }
}

use crate::export::safe_fs::kind_of;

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
        Ok(_) if !crate::export::lock::writable(&dir) => {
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
pub fn check_managed_path(
    folder: &crate::export::lock::Folder,
    name: &str,
) -> Result<Target, Error> {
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
    match crate::export::safe_fs::entry(&resolved) {
        Some((kind, false)) => Err(bad(
            &given,
            format!(
                "is {kind}; in a folder it manages domegen writes only regular files and never through a link: remove it, or choose another {}",
                crate::error::Parameter::OutDir.mention()
            ),
        )),
        _ => Ok(Target { given, resolved }),
    }
}

/// An identity for duplicate detection: the canonical folder and the file name, plus
/// device and inode when the file exists.
pub(super) fn identity(t: &Target) -> (PathBuf, Option<(u64, u64)>) {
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

/// An input file's identity, as [`identity`] gives an output's: its canonical path
/// (symlinks resolved) and, where it exists, device and inode.
pub(super) fn input_identity(path: &Path) -> (PathBuf, Option<(u64, u64)>) {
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
pub(super) fn check_length(path: &Path) -> Result<(), String> {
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
pub(super) fn check_staged_length(dir: &Path) -> Result<(), String> {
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

//! `--overwrite` over a different sequence: what may be replaced, and which of that
//! sequence's files go with the commit. Only a file its manifest lists **and** that
//! still verifies (a `.glb` by its SHA-256 and its BIN chunk's, another frame file by
//! its SHA-256) is replaced or removed; anything else named like a frame file is left
//! and reported.

use super::frame::{FrameResult, Frames};
use super::*;

/// That sequence's files as its manifest lists them, and the largest it could hold.
type Replacing = (Vec<(String, String)>, u64);

/// Whether `bytes` are the file `name` as the replaced sequence's manifest recorded it
/// (`recorded`, its SHA-256).
fn is_recorded(name: &str, bytes: &[u8], recorded: &str) -> bool {
    if is_frame_name(name) {
        is_recorded_frame(bytes, recorded)
    } else {
        sha256_hex(bytes) == recorded
    }
}

/// The names of the files this shard writes (each owned frame's `.glb`, then its other
/// files), each with the most bytes domegen writes under it.
fn owned_names<'a>(frames: &'a Frames<'_>) -> impl Iterator<Item = (&'a String, u64)> + 'a {
    let vertices = frames.mesh.vertex_count();
    frames
        .sequence
        .frames()
        .iter()
        .filter(|f| frames.options.shard.owns(f.index))
        .flat_map(move |f| {
            let (glb, _) = &frames.glb[f.index];
            std::iter::once((glb, frames.max_frame)).chain(frames.files[f.index].iter().map(
                move |(name, _)| (name, frames.options.frame_outputs.max_bytes(name, vertices)),
            ))
        })
}

/// Refuses, before any work, a file in the way of one this shard writes that is not a
/// file of the sequence the folder holds.
pub(super) fn check_replaceable(frames: &Frames<'_>, replacing: &Replacing) -> Result<(), Error> {
    let (old, old_max) = replacing;
    for (name, _) in owned_names(frames) {
        let Some(bytes) = read_in_folder(frames.folder, name, *old_max)? else {
            continue;
        };
        let listed = old.iter().find(|(n, _)| n == name);
        if !listed.is_some_and(|(_, h)| is_recorded(name, &bytes, h)) {
            return Err(Error::OutputPath {
                path: frames.folder.shown_at(name),
                why: format!(
                    "is not a frame of the sequence this folder holds (its manifest does not list it, or its content differs), so {} does not replace it: move it away, or choose another {}",
                    crate::error::Parameter::Overwrite.mention(),
                    crate::error::Parameter::OutDir.mention()
                ),
            });
        }
    }
    Ok(())
}

/// Refuses, before any work, a file under a name this shard writes that is larger than
/// any domegen writes under that name (a user's file, however named, is not replaced).
pub(super) fn check_sizes(frames: &Frames<'_>) -> Result<(), Error> {
    owned_names(frames).try_for_each(|(name, max)| check_replaceable_size(frames.folder, name, max))
}

/// Adds to `tx` the removal of the replaced sequence's files that this one does not
/// write, each only if it still verifies; returns the files named like frame files
/// that are left in place.
pub(super) fn remove_replaced(
    frames: &Frames<'_>,
    replacing: &Replacing,
    results: &[FrameResult],
    tx: &mut Transaction,
) -> Result<Vec<PathBuf>, Error> {
    let (old, old_max) = replacing;
    let folder = frames.folder;
    let mut keep: std::collections::HashSet<&String> = std::collections::HashSet::new();
    for (i, r) in results.iter().enumerate() {
        if matches!(r.status, FrameStatus::Written | FrameStatus::Present) {
            keep.insert(&frames.glb[i].0);
            keep.extend(frames.files[i].iter().map(|(n, _)| n));
        }
    }
    let mut left = Vec::new();
    for (name, h) in old {
        if keep.contains(name) {
            continue;
        }
        match read_in_folder(folder, name, *old_max) {
            Ok(Some(bytes)) if is_recorded(name, &bytes, h) => {
                tx.remove(stage::check_managed_path(folder, name)?)
            }
            Ok(None) => {}
            _ => left.push(folder.shown_at(name)),
        }
    }
    // Other frame files are named only where either sequence has them.
    let any_files =
        !frames.options.frame_outputs.is_empty() || old.iter().any(|(n, _)| is_frame_file_name(n));
    for e in std::fs::read_dir(folder.base())
        .into_iter()
        .flatten()
        .flatten()
    {
        let name = e.file_name().to_string_lossy().into_owned();
        let named = is_frame_name(&name) || (any_files && is_frame_file_name(&name));
        if named && !keep.contains(&name) && !old.iter().any(|(n, _)| *n == name) {
            left.push(folder.shown_at(&name));
        }
    }
    left.sort();
    left.dedup();
    Ok(left)
}

//! `--preview-animation`: the frames' all-sky preview charts as one animated PNG
//! (APNG), each frame shown for the same delay, looping; written through the one
//! verified write path (staged, decoded back frame by frame, committed).

use crate::error::Error;
use crate::export::png::animated;
use crate::export::stage::{self, Transaction};
use std::path::{Path, PathBuf};

/// The default time each frame is shown, in milliseconds (10 frames a second).
pub const DEFAULT_DELAY_MS: u16 = 100;

/// The times a frame can be shown, in milliseconds (an APNG delay is a 16-bit fraction
/// of a second; 0, "as fast as possible", is left out).
pub const DELAY_RANGE_MS: (u16, u16) = (1, u16::MAX);

/// The animated preview of a sequence.
#[derive(Debug, Clone, PartialEq)]
pub struct PreviewAnimation {
    /// Where the APNG goes.
    pub path: PathBuf,
    /// Side of each frame in pixels.
    pub side: u32,
    /// How long each frame is shown, milliseconds (1 to 65535).
    pub delay_ms: u16,
}

/// What was written.
#[derive(Debug, Clone, PartialEq)]
pub struct AnimationWritten {
    /// Where.
    pub path: PathBuf,
    /// Frames in the file.
    pub frames: usize,
    /// File size in bytes.
    pub bytes: usize,
}

impl PreviewAnimation {
    /// Writes `charts` (in order, each `side` square) as the APNG.
    pub fn write(&self, charts: &[&image::RgbImage]) -> Result<AnimationWritten, Error> {
        let target = stage::check_output_path(&self.path)?;
        if charts.is_empty() {
            return Err(Error::OutputPath {
                path: self.path.clone(),
                why: format!(
                    "the sequence has no frame with a dome to show (give {} for the frames beyond the model)",
                    crate::error::Parameter::Night.mention()
                ),
            });
        }
        let _locks = crate::export::lock::acquire_all(&[stage::parent_dir(&target.resolved)])?;
        let bytes = animated::encode(charts, self.delay_ms).map_err(Error::Encode)?;
        let mut tx = Transaction::new();
        tx.stage(&target, &bytes, |read| {
            animated::verify(read, charts, self.delay_ms)
        })?;
        tx.commit()?;
        Ok(AnimationWritten {
            path: self.path.clone(),
            frames: charts.len(),
            bytes: bytes.len(),
        })
    }

    /// The most bytes its `frames` charts take in memory while it is written: each
    /// chart kept (3 bytes a pixel), the file and its read-back.
    pub fn memory_bytes(&self, frames: u64) -> u64 {
        let px = self.side as u64 * self.side as u64;
        frames.saturating_mul(px).saturating_mul(3 + 2 * 4)
    }

    /// Its path.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

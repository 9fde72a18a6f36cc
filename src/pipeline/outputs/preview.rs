//! The preview PNG: the all-sky chart of what the dome's file shows, or with a terrain
//! the scene seen from the eye ([`Assembled::preview`]).

use super::{encode_error, Output, Staged};
use crate::error::Error;
use crate::export::png;
use crate::export::stage::{Target, Transaction};
use crate::pipeline::assemble::Assembled;
use crate::pipeline::budget::{self, Estimate};
use crate::pipeline::settings::DomeSettings;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// A preview PNG, `side` pixels square.
#[derive(Debug, Clone, PartialEq)]
pub struct PreviewOutput {
    /// Where the PNG goes.
    pub path: PathBuf,
    /// Side in pixels.
    pub side: u32,
}

impl Output for PreviewOutput {
    fn kind(&self) -> &'static str {
        "preview"
    }
    fn path(&self) -> &Path {
        &self.path
    }
    fn add_estimate(&self, _settings: &DomeSettings, est: &mut Estimate) {
        let n = self.side as u64 * self.side as u64;
        est.add(
            format!("preview {0}x{0}", self.side),
            n * budget::PREVIEW_BYTES_PER_PIXEL,
        );
    }
    fn stage(
        &self,
        dome: &Assembled<'_>,
        tx: &mut Transaction,
        target: &Target,
    ) -> Result<Staged, Error> {
        let t = Instant::now();
        let img = dome.preview(self.side)?;
        let bytes = png::encode(&img).map_err(encode_error)?;
        let encode = t.elapsed();
        let t = Instant::now();
        tx.stage(target, &bytes, |read| png::verify(read, &img))?;
        Ok(Staged {
            bytes: bytes.len(),
            encode,
            verify: t.elapsed(),
        })
    }
}

//! The dome's `.glb`: the assembled dome's content, encoded and read back through
//! [`crate::export::glb::verify`].

use super::{encode_error, Output, Staged};
use crate::error::Error;
use crate::export::glb;
use crate::export::stage::{Target, Transaction};
use crate::pipeline::assemble::Assembled;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The dome's `.glb` file.
#[derive(Debug, Clone, PartialEq)]
pub struct GlbOutput {
    path: PathBuf,
}

impl GlbOutput {
    /// The `.glb` at `path`.
    pub fn new(path: impl Into<PathBuf>) -> Self {
        Self { path: path.into() }
    }
}

impl Output for GlbOutput {
    fn kind(&self) -> &'static str {
        "dome"
    }
    fn path(&self) -> &Path {
        &self.path
    }
    fn is_dome(&self) -> bool {
        true
    }
    fn stage(
        &self,
        dome: &Assembled<'_>,
        tx: &mut Transaction,
        target: &Target,
    ) -> Result<Staged, Error> {
        let t = Instant::now();
        let content = dome.content();
        let bytes = glb::encode(&content).map_err(encode_error)?;
        let encode = t.elapsed();
        let t = Instant::now();
        tx.stage(target, &bytes, |read| glb::verify(read, &content))?;
        Ok(Staged {
            bytes: bytes.len(),
            encode,
            verify: t.elapsed(),
        })
    }
}

//! The OpenSceneGraph `.osgt` scene of a vertex-coloured dome ([`Assembled::osgt`]).

use super::{encode_error, Output, Staged};
use crate::error::Error;
use crate::export::stage::{Target, Transaction};
use crate::pipeline::assemble::{Assembled, Parts};
use crate::pipeline::budget::{self, Estimate};
use crate::pipeline::settings::DomeSettings;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// An `.osgt` scene of the dome (vertex colours only).
#[derive(Debug, Clone, PartialEq)]
pub struct OsgtOutput {
    /// Where the scene goes.
    pub path: PathBuf,
}

impl Output for OsgtOutput {
    fn kind(&self) -> &'static str {
        "OSG scene"
    }
    fn path(&self) -> &Path {
        &self.path
    }
    fn add_estimate(&self, settings: &DomeSettings, est: &mut Estimate) {
        let v = settings.dome.vertex_count();
        est.add("scene", v * budget::OSGT_BYTES_PER_VERTEX);
    }
    fn refuse(&self, settings: &DomeSettings, _parts: &Parts) -> Result<(), Error> {
        if settings.texture.is_some() {
            return Err(Error::OutputPath {
                path: self.path.clone(),
                why: format!(
                    "an .osgt scene carries vertex colours; leave out {}",
                    crate::error::Parameter::Texture.mention()
                ),
            });
        }
        Ok(())
    }
    fn stage(
        &self,
        dome: &Assembled<'_>,
        tx: &mut Transaction,
        target: &Target,
    ) -> Result<Staged, Error> {
        let t = Instant::now();
        let scene = dome
            .osgt()
            .ok_or_else(|| Error::Encode("an .osgt scene needs vertex colours".into()))?;
        let bytes = scene.encode().map_err(encode_error)?;
        let encode = t.elapsed();
        let t = Instant::now();
        tx.stage(target, &bytes, |read| scene.verify(read))?;
        Ok(Staged {
            bytes: bytes.len(),
            encode,
            verify: t.elapsed(),
        })
    }
}

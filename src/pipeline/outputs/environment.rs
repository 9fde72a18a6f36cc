//! The equirectangular HDR environment map (`.hdr` or `.exr`) of the same sky and disc
//! ([`Assembled::environment`]).

use super::{encode_error, Output, Staged};
use crate::bake::environment::EnvironmentSpec;
use crate::error::Error;
use crate::export::environment::{encode_environment, verify_environment, EnvironmentFormat};
use crate::export::stage::{Target, Transaction};
use crate::pipeline::assemble::Assembled;
use crate::pipeline::budget::{self, Estimate};
use crate::pipeline::settings::DomeSettings;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// An environment map: path, format and spec.
#[derive(Debug, Clone, PartialEq)]
pub struct EnvironmentOutput {
    /// Where the map goes.
    pub path: PathBuf,
    /// Its format.
    pub format: EnvironmentFormat,
    /// Size, ground and exposure.
    pub spec: EnvironmentSpec,
}

impl Output for EnvironmentOutput {
    fn kind(&self) -> &'static str {
        "environment"
    }
    fn path(&self) -> &Path {
        &self.path
    }
    fn add_estimate(&self, _settings: &DomeSettings, est: &mut Estimate) {
        let (w, h) = (self.spec.width() as u64, self.spec.height() as u64);
        est.add(
            format!("environment map {w}x{h}"),
            w * h * budget::ENVIRONMENT_BYTES_PER_PIXEL,
        );
    }
    fn stage(
        &self,
        dome: &Assembled<'_>,
        tx: &mut Transaction,
        target: &Target,
    ) -> Result<Staged, Error> {
        let t = Instant::now();
        let img = dome.environment(self.spec);
        let bytes = encode_environment(&img, self.format).map_err(encode_error)?;
        let encode = t.elapsed();
        let t = Instant::now();
        tx.stage(target, &bytes, |read| {
            verify_environment(read, &img, self.format)
        })?;
        Ok(Staged {
            bytes: bytes.len(),
            encode,
            verify: t.elapsed(),
        })
    }
}

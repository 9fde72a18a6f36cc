//! The files a frame gets beside its `.glb`: the preview chart, the environment map and
//! the `.osgt` scene, as the same [`Output`]s a single dome is written through, named
//! after the frame (`frame-NNNN.png`, `.exr` or `.hdr`, `.osgt`).
//!
//! The `.glb` vouches for them: its mesh extras record each one's SHA-256 under
//! [`FILES_KEY`], so a frame and its files verify without a manifest (a killed run,
//! shards rendering into one folder); the manifest lists them per frame with their
//! SHA-256 too. A frame whose file is missing or whose hash differs is not kept.

use super::*;
use crate::bake::environment::EnvironmentSpec;
use crate::export::environment::EnvironmentFormat;
use crate::export::lock::Folder;
use crate::pipeline::outputs::{EnvironmentOutput, OsgtOutput, Output, PreviewOutput};

/// The key of a frame's mesh extras recording its other files: file name → SHA-256.
pub const FILES_KEY: &str = "frame_files";

/// The files each frame gets beside its `.glb` (none by default).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct FrameOutputs {
    /// The all-sky preview chart, this many pixels square (`frame-NNNN.png`).
    pub preview: Option<u32>,
    /// The environment map (`frame-NNNN.exr` or `.hdr`).
    pub environment: Option<(EnvironmentFormat, EnvironmentSpec)>,
    /// The OpenSceneGraph scene (`frame-NNNN.osgt`; vertex colours only).
    pub osgt: bool,
}

/// The extensions of a frame's other files, as [`FrameOutputs`] can name them.
pub const FRAME_FILE_EXTENSIONS: [&str; 4] = ["png", "exr", "hdr", "osgt"];

/// Whether `name` is one of domegen's per-frame files beside the `.glb`:
/// `frame-` + at least 4 digits + `.png`, `.exr`, `.hdr` or `.osgt`.
pub fn is_frame_file_name(name: &str) -> bool {
    let Some((stem, ext)) = name.rsplit_once('.') else {
        return false;
    };
    FRAME_FILE_EXTENSIONS.contains(&ext) && is_frame_name(&format!("{stem}.glb"))
}

/// Whether `name` is any file domegen writes per frame (the `.glb` or another).
pub fn is_any_frame_name(name: &str) -> bool {
    is_frame_name(name) || is_frame_file_name(name)
}

fn extension(format: EnvironmentFormat) -> &'static str {
    match format {
        EnvironmentFormat::OpenExr => "exr",
        EnvironmentFormat::RadianceHdr => "hdr",
    }
}

impl FrameOutputs {
    /// Whether a frame has no file but its `.glb`.
    pub fn is_empty(&self) -> bool {
        self.preview.is_none() && self.environment.is_none() && !self.osgt
    }

    /// The extensions of a frame's other files, in the order they are staged.
    pub fn extensions(&self) -> Vec<&'static str> {
        let mut v = Vec::new();
        if self.preview.is_some() {
            v.push("png");
        }
        if let Some((format, _)) = self.environment {
            v.push(extension(format));
        }
        if self.osgt {
            v.push("osgt");
        }
        v
    }

    /// The other files of the frame whose `.glb` is `glb_name`.
    pub fn names(&self, glb_name: &str) -> Vec<String> {
        let stem = glb_name.strip_suffix(".glb").unwrap_or(glb_name);
        self.extensions()
            .iter()
            .map(|e| format!("{stem}.{e}"))
            .collect()
    }

    /// The output that writes the file `name` of a frame (one of [`Self::names`]),
    /// shown at its place in `folder`.
    pub fn output(&self, folder: &Folder, name: &str) -> Box<dyn Output> {
        let path = folder.shown_at(name);
        match name.rsplit_once('.').map(|(_, e)| e) {
            Some("png") => Box::new(PreviewOutput {
                path,
                side: self
                    .preview
                    .unwrap_or(crate::render::chart::PREVIEW_SIDE_RANGE.0),
            }),
            Some("osgt") => Box::new(OsgtOutput { path }),
            _ => {
                let (format, spec) = self
                    .environment
                    .expect("an environment map's name comes with its spec");
                Box::new(EnvironmentOutput { path, format, spec })
            }
        }
    }

    /// The most bytes the file `name` can take on a mesh of `vertices`: the preview
    /// under 4 bytes a pixel, the map under 16, the scene under 400 bytes a vertex,
    /// each plus 1 MiB. A larger file under that name is not one of these.
    pub fn max_bytes(&self, name: &str, vertices: usize) -> u64 {
        let pixels = match name.rsplit_once('.').map(|(_, e)| e) {
            Some("png") => self.preview.map_or(0, |s| 4 * s as u64 * s as u64),
            Some("osgt") => 400 * vertices as u64,
            _ => self
                .environment
                .map_or(0, |(_, s)| 16 * s.width() as u64 * s.height() as u64),
        };
        pixels.saturating_add(1 << 20)
    }

    /// Refuses what a frame's files cannot carry with these settings: the `.osgt`
    /// scene needs vertex colours.
    pub fn refuse(
        &self,
        settings: &DomeSettings,
        folder: &Folder,
        glb_name: &str,
    ) -> Result<(), Error> {
        let parts = Parts::default();
        for name in self.names(glb_name) {
            self.output(folder, &name).refuse(settings, &parts)?;
        }
        Ok(())
    }

    /// What the manifest records of them (part of what makes a sequence: a folder's
    /// frames all have the same files), or None when there are none.
    pub fn manifest_entry(&self) -> Option<serde_json::Value> {
        if self.is_empty() {
            return None;
        }
        let mut m = serde_json::Map::new();
        if let Some(side) = self.preview {
            m.insert("preview".into(), serde_json::json!({ "side": side }));
        }
        if let Some((format, spec)) = self.environment {
            m.insert(
                "environment".into(),
                serde_json::json!({
                    "format": extension(format),
                    "width": spec.width(),
                    "height": spec.height(),
                    "ground_albedo": spec.ground_albedo(),
                    "exposure_ev": spec.exposure_ev(),
                }),
            );
        }
        if self.osgt {
            m.insert("osgt".into(), true.into());
        }
        Some(serde_json::Value::Object(m))
    }
}

/// A frame's other files as a frame's extras record them ([`FILES_KEY`]).
pub(super) fn files_extras(files: &[(String, String)]) -> serde_json::Value {
    serde_json::Value::Object(
        files
            .iter()
            .map(|(n, h)| (n.clone(), serde_json::Value::from(h.as_str())))
            .collect(),
    )
}

/// Checks a frame's other files against what its `.glb` records (`vouched`, the
/// [`FILES_KEY`] object, or None) and what a manifest recorded (`recorded`): each of
/// `names` is listed with the hash of the regular file under that name (read bounded,
/// never through a link, never blocking), and nothing else is listed. Returns the
/// files with their SHA-256, or None when one is missing or differs.
pub(super) fn check_frame_files(
    folder: &Folder,
    outputs: &FrameOutputs,
    names: &[String],
    vertices: usize,
    vouched: Option<&serde_json::Value>,
    recorded: &std::collections::HashMap<String, String>,
) -> Result<Option<Vec<(String, String)>>, Error> {
    let listed = vouched.and_then(|v| v.as_object());
    if names.is_empty() {
        return Ok(listed.is_none_or(|l| l.is_empty()).then(Vec::new));
    }
    let Some(listed) = listed.filter(|l| l.len() == names.len()) else {
        return Ok(None);
    };
    let mut files = Vec::with_capacity(names.len());
    for name in names {
        let Some(want) = listed.get(name).and_then(|h| h.as_str()) else {
            return Ok(None);
        };
        if recorded.get(name).is_some_and(|r| r != want) {
            return Ok(None);
        }
        let Some(bytes) = read_in_folder(folder, name, outputs.max_bytes(name, vertices))? else {
            return Ok(None);
        };
        if sha256_hex(&bytes) != want {
            return Ok(None);
        }
        files.push((name.clone(), want.to_string()));
    }
    Ok(Some(files))
}

//! The whole job for one dome: bake, encode, write through a temporary file, read
//! back, verify, rename into place. Each stage is timed.
//!
//! Only what the output calls for is computed: vertex colours when no texture is
//! requested, the texture (and no vertex colours) when one is, the preview only when
//! asked for.

use crate::bake::{self, ColourEncoding, Precision, PreviewSource, TextureSpec};
use crate::colour::Tonemap;
use crate::dome::{DomeMesh, DomeSpec};
use crate::error::Error;
use crate::glb::{self, DomeContent, TextureContent};
use crate::output::{check_output_path, StagedFile};
use crate::sky::Preetham1999;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// Everything about a dome file except the sky: shape, texture, encodings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DomeSettings {
    /// The tessellation (its layout carries `TEXCOORD_0` exactly when `texture` is set).
    pub dome: DomeSpec,
    /// Bake a texture of this size instead of vertex colours.
    pub texture: Option<TextureSpec>,
    /// How `COLOR_0` is stored.
    pub colour_encoding: ColourEncoding,
    /// The display tone map.
    pub tonemap: Tonemap,
    /// The arithmetic of the sky evaluation.
    pub precision: Precision,
}

/// The baked sky of one dome: what goes into the file.
#[derive(Debug, Clone)]
pub struct Baked {
    /// Linear vertex colours (None when a texture is baked instead).
    pub colours: Option<Vec<[f32; 3]>>,
    /// The sRGB texture and its PNG encoding.
    pub texture: Option<(image::RgbImage, Vec<u8>)>,
}

/// Wall time of each stage.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Timings {
    /// Building the mesh.
    pub tessellate: Duration,
    /// Evaluating the sky (vertex colours or texels).
    pub evaluate: Duration,
    /// PNG and GLB encoding.
    pub encode: Duration,
    /// Writing, reading back, verifying, renaming.
    pub verify: Duration,
}

impl Timings {
    /// Sum of all stages.
    pub fn total(&self) -> Duration {
        self.tessellate + self.evaluate + self.encode + self.verify
    }
}

/// What a written dome contains.
#[derive(Debug, Clone, PartialEq)]
pub struct Report {
    /// Where it was written.
    pub path: PathBuf,
    /// Vertices in the mesh.
    pub vertices: usize,
    /// Triangles in the mesh.
    pub triangles: usize,
    /// File size in bytes.
    pub bytes: usize,
    /// Texture size, when one was baked.
    pub texture: Option<(u32, u32)>,
    /// Stage times.
    pub timings: Timings,
}

/// The mesh `extras` (CONVENTIONS.md §5): the inputs that made the dome.
pub fn provenance(
    sky: &Preetham1999,
    settings: &DomeSettings,
) -> serde_json::Map<String, serde_json::Value> {
    let mut m = serde_json::Map::new();
    let mut put = |k: &str, v: serde_json::Value| {
        m.insert(k.to_string(), v);
    };
    put("model", "preetham1999".into());
    put("turbidity", sky.turbidity().into());
    put("sun_zenith_deg", sky.sun().zenith.to_degrees().into());
    put("sun_azimuth_deg", sky.sun().azimuth.to_degrees().into());
    put("rings", settings.dome.rings().into());
    put("segments", settings.dome.segments().into());
    put("radius_m", settings.dome.radius_m().into());
    put("tonemap", settings.tonemap.name().into());
    put("precision", settings.precision.name().into());
    put("luminance_unit", "kcd/m2".into());
    put(
        "colour_space",
        "linear sRGB (Rec. 709 primaries, D65), clamped to [0, 1]".into(),
    );
    match settings.texture {
        Some(t) => {
            put("texture", format!("{}x{}", t.width(), t.height()).into());
        }
        None => {
            put("color_0", settings.colour_encoding.name().into());
        }
    }
    m
}

/// Bakes what `settings` asks for on an existing mesh (built once, reused per frame).
pub fn bake(sky: &Preetham1999, mesh: &DomeMesh, settings: &DomeSettings) -> Result<Baked, Error> {
    match settings.texture {
        Some(spec) => {
            let img = bake::bake_texture(sky, spec, settings.tonemap, settings.precision);
            let png = bake::encode_png(&img).map_err(|e| Error::Encode(e.to_string()))?;
            Ok(Baked {
                colours: None,
                texture: Some((img, png)),
            })
        }
        None => Ok(Baked {
            colours: Some(bake::bake_vertex_colours(
                sky,
                mesh,
                settings.tonemap,
                settings.precision,
            )),
            texture: None,
        }),
    }
}

/// The file content for a baked dome.
pub fn content<'a>(
    mesh: &'a DomeMesh,
    baked: &'a Baked,
    settings: &DomeSettings,
    extras: &'a serde_json::Map<String, serde_json::Value>,
) -> DomeContent<'a> {
    DomeContent {
        mesh,
        colours: baked.colours.as_deref(),
        colour_encoding: settings.colour_encoding,
        texture: baked
            .texture
            .as_ref()
            .map(|(pixels, png)| TextureContent { png, pixels }),
        extras,
    }
}

/// Writes `bytes` to a temporary file beside `path`, reads it back, verifies it
/// against `content` and renames it into place. On any failure nothing is left.
pub fn write_verified(
    path: &Path,
    bytes: &[u8],
    content: &DomeContent<'_>,
) -> Result<StagedFile, Error> {
    let staged = StagedFile::write(path, bytes)?;
    let read = staged.read_back()?;
    glb::verify(&read, content).map_err(|why| Error::Verification {
        path: path.to_path_buf(),
        why,
    })?;
    Ok(staged)
}

/// The preview chart of what a baked dome's file shows.
pub fn preview(
    mesh: &DomeMesh,
    baked: &Baked,
    settings: &DomeSettings,
    side: u32,
) -> Result<image::RgbImage, Error> {
    let stored: Vec<[f32; 3]>;
    let source = match (&baked.texture, &baked.colours) {
        (Some((img, _)), _) => PreviewSource::Texture(img),
        (None, Some(colours)) => {
            stored = colours
                .iter()
                .map(|c| c.map(|ch| settings.colour_encoding.stored_value(ch)))
                .collect();
            PreviewSource::VertexColours {
                mesh,
                colours: &stored,
            }
        }
        (None, None) => return Err(Error::Encode("nothing baked to preview".into())),
    };
    Ok(bake::render_sky_chart(source, side)?)
}

/// A preview request: path and square side in pixels.
#[derive(Debug, Clone, PartialEq)]
pub struct PreviewRequest {
    /// Where the PNG goes.
    pub path: PathBuf,
    /// Side in pixels.
    pub side: u32,
}

/// Generates one dome file (and optionally its preview) from a sky and settings.
/// Output paths are checked before any work; the files appear only if every step,
/// including verification, succeeded.
pub fn generate(
    sky: &Preetham1999,
    settings: &DomeSettings,
    path: &Path,
    preview_request: Option<&PreviewRequest>,
) -> Result<Report, Error> {
    check_output_path(path)?;
    if let Some(p) = preview_request {
        check_output_path(&p.path)?;
    }
    let mut timings = Timings::default();
    let t = Instant::now();
    let mesh = DomeMesh::new(settings.dome);
    timings.tessellate = t.elapsed();

    let t = Instant::now();
    let extras = provenance(sky, settings);
    let baked = bake(sky, &mesh, settings)?;
    timings.evaluate = t.elapsed();

    let t = Instant::now();
    let c = content(&mesh, &baked, settings, &extras);
    let bytes = glb::encode(&c).map_err(Error::Encode)?;
    timings.encode = t.elapsed();

    let t = Instant::now();
    let staged = write_verified(path, &bytes, &c)?;
    timings.verify = t.elapsed();

    let staged_preview = match preview_request {
        Some(p) => {
            let img = preview(&mesh, &baked, settings, p.side)?;
            let png = bake::encode_png(&img).map_err(|e| Error::Encode(e.to_string()))?;
            Some(StagedFile::write(&p.path, &png)?)
        }
        None => None,
    };
    let path = staged.commit()?;
    if let Some(p) = staged_preview {
        p.commit()?;
    }
    Ok(Report {
        path,
        vertices: mesh.vertex_count(),
        triangles: mesh.triangle_count(),
        bytes: bytes.len(),
        texture: settings.texture.map(|t| (t.width(), t.height())),
        timings,
    })
}

//! Baking the sky into what a file carries: per-vertex linear colours (`COLOR_0`),
//! an sRGB texture evaluated per texel, and an all-sky preview chart.
//!
//! Everything here goes through one pipeline (docs/CONVENTIONS.md §4):
//! any [`SkyModel`]'s XYZ (kcd/m²) → tone map ([`Display`]) → linear sRGB clamped to
//! [0, 1], row by row through [`grid::eval_rows`].

pub mod environment;
pub mod grid;
mod srgb8;
pub(crate) mod sun_disc;

pub use srgb8::Srgb8Encoder;
pub use sun_disc::DiscOverlay;

pub use grid::display_linear_rgb;

use crate::colour::{unorm, Display};
use crate::error::{Parameter, ParameterError};
use crate::frame::SkyAngles;
use crate::geometry::dome::DomeMesh;
use crate::sky::SkyModel;
use image::RgbImage;
use rayon::prelude::*;
use std::f64::consts::{FRAC_PI_2, TAU};

/// How `COLOR_0` is stored in the file. Values are linear in every case.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum ColourEncoding {
    /// 32-bit float `VEC3` (the default): the baked value exactly.
    #[default]
    Float,
    /// Normalized unsigned 16-bit `VEC3` (stride 8): `round(c · 65535)`.
    Unorm16,
    /// Normalized unsigned 8-bit `VEC3` (stride 4): `round(c · 255)`.
    /// Linear 8-bit bands visibly in dark colours; offered for size, not quality.
    Unorm8,
}

impl ColourEncoding {
    /// The name used on the command line and in metadata.
    pub fn name(self) -> &'static str {
        match self {
            ColourEncoding::Float => "float",
            ColourEncoding::Unorm16 => "unorm16",
            ColourEncoding::Unorm8 => "unorm8",
        }
    }

    /// The largest code value of a normalized encoding (None for float).
    pub fn max_code(self) -> Option<u32> {
        match self {
            ColourEncoding::Float => None,
            ColourEncoding::Unorm16 => Some(65_535),
            ColourEncoding::Unorm8 => Some(255),
        }
    }

    /// The value a client decodes from the file for a baked value `c`.
    pub fn stored_value(self, c: f32) -> f32 {
        match self.max_code() {
            None => c,
            Some(max) => unorm(c as f64, max) as f32 / max as f32,
        }
    }
}

/// The arithmetic a bake evaluates the sky in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum Precision {
    /// The vectorised f32 kernel of [`crate::sky::preetham::kernel`] (the default): within 2e-6 of the
    /// f64 path in linear RGB over the whole domain (see `tests/models/fast_path.rs`).
    #[default]
    F32,
    /// The f64 reference path of [`crate::sky`] and [`crate::colour`].
    F64,
}

impl Precision {
    /// The name used on the command line and in metadata.
    pub fn name(self) -> &'static str {
        match self {
            Precision::F32 => "f32",
            Precision::F64 => "f64",
        }
    }
}

/// Bakes linear `COLOR_0` values for every vertex of `mesh`, ring by ring through
/// [`grid::eval_rows`] (per-ring work once per ring, per-column work once per mesh).
pub fn bake_vertex_colours(
    sky: &dyn SkyModel,
    mesh: &DomeMesh,
    display: impl Into<Display>,
    precision: Precision,
) -> Vec<[f32; 3]> {
    let mut colours = vec![[0.0f32; 3]; mesh.vertex_count()];
    // Rows are consecutive in the vertex buffer; the zenith row's azimuth is irrelevant
    // (sin θ = 0), so it reuses the ring azimuths.
    let rows = grid::rows_of(
        &mut colours,
        mesh.rows.iter().map(|r| (r.zenith, r.len as usize)),
    );
    grid::eval_rows(
        sky,
        display.into(),
        precision,
        &mesh.ring_azimuths,
        rows,
        None,
    );
    colours
}

/// Largest texture side, texels (the common GPU limit for 2D textures).
pub const TEXTURE_SIDE_MAX: u32 = 8192;

/// The checked size of a baked sky texture.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TextureSpec {
    width: u32,
    height: u32,
}

impl TextureSpec {
    /// Checks a texture size: each side in 1 ..= [`TEXTURE_SIDE_MAX`].
    pub fn new(width: u32, height: u32) -> Result<Self, ParameterError> {
        for (parameter, v) in [
            (Parameter::TextureWidth, width),
            (Parameter::TextureHeight, height),
        ] {
            if !(1..=TEXTURE_SIDE_MAX).contains(&v) {
                return Err(ParameterError::new(
                    parameter,
                    v,
                    "1 ≤ side ≤ 8192 texels",
                    "8192 is the largest texture most GPUs accept",
                ));
            }
        }
        Ok(Self { width, height })
    }
    /// Width in texels (covers azimuth 0° … 360°).
    pub fn width(&self) -> u32 {
        self.width
    }
    /// Height in texels (covers zenith angle 0° … 90°).
    pub fn height(&self) -> u32 {
        self.height
    }
}

/// The direction at the centre of texel (column, row) in domegen's texture mapping
/// (docs/CONVENTIONS.md §4): `u = φ / 360°` from north toward east, `v = θ / 90°`, row 0
/// at the zenith (top of the image), the last row just above the horizon.
pub fn texel_angles(spec: TextureSpec, column: u32, row: u32) -> SkyAngles {
    SkyAngles {
        zenith: FRAC_PI_2 * (row as f64 + 0.5) / spec.height as f64,
        azimuth: TAU * (column as f64 + 0.5) / spec.width as f64,
    }
}

/// Bakes the sky into an sRGB-encoded 8-bit texture, each texel evaluated at its own
/// centre direction (not interpolated from vertices), with the solar disc drawn per
/// texel when one is given ([`DiscOverlay`]).
pub fn bake_texture(
    sky: &dyn SkyModel,
    spec: TextureSpec,
    display: impl Into<Display>,
    precision: Precision,
    disc: Option<&DiscOverlay>,
) -> RgbImage {
    let (w, h) = (spec.width as usize, spec.height as usize);
    let azimuths = texel_azimuths(spec);
    let zeniths: Vec<f64> = (0..spec.height)
        .map(|r| texel_angles(spec, 0, r).zenith)
        .collect();
    let disc = disc.map(|overlay| texture_disc(spec, overlay));
    let mut pixels = vec![0u8; 3 * w * h];
    grid::eval_rows_srgb8(
        sky,
        display.into(),
        precision,
        &azimuths,
        &zeniths,
        disc,
        &mut pixels,
    );
    RgbImage::from_raw(spec.width, spec.height, pixels).expect("buffer has w·h·3 bytes")
}

/// The disc on a texture's grid of texels.
fn texture_disc(spec: TextureSpec, overlay: &DiscOverlay) -> grid::GridDisc<'_> {
    grid::GridDisc {
        overlay,
        d_zenith: FRAC_PI_2 / spec.height as f64,
        d_azimuth: TAU / spec.width as f64,
    }
}

/// The compass azimuth (radians) of each texture column's centre.
fn texel_azimuths(spec: TextureSpec) -> Vec<f64> {
    (0..spec.width)
        .map(|c| texel_angles(spec, c, 0).azimuth)
        .collect()
}

/// Evaluates the sky at every texel centre (same mapping as [`bake_texture`]) and
/// returns the linear RGB values row by row, unclamped above for HDR displays; the
/// solar disc is drawn per texel when one is given.
pub fn bake_texture_linear(
    sky: &dyn SkyModel,
    spec: TextureSpec,
    display: impl Into<Display>,
    precision: Precision,
    disc: Option<&DiscOverlay>,
) -> Vec<[f32; 3]> {
    let (w, h) = (spec.width as usize, spec.height as usize);
    let mut texels = vec![[0.0f32; 3]; w * h];
    let azimuths = texel_azimuths(spec);
    let rows = grid::rows_of(
        &mut texels,
        (0..spec.height).map(|r| (texel_angles(spec, 0, r).zenith, w)),
    );
    let disc = disc.map(|overlay| texture_disc(spec, overlay));
    grid::eval_rows(sky, display.into(), precision, &azimuths, rows, disc);
    texels
}

/// An HDR sky texture for glTF: linear radiance normalised by its largest channel
/// value `strength`, sRGB-encoded to 8 bits. A client that shows the texture as
/// emission times `strength` (`KHR_materials_emissive_strength`) reproduces linear
/// sRGB whose luminance is `2^EV ·` the sky luminance in kcd/m².
#[derive(Debug, Clone)]
pub struct HdrTexture {
    /// The normalised sRGB texture.
    pub image: RgbImage,
    /// The largest linear channel value over all texels (kcd/m² scale), ≥ 1e-6.
    pub strength: f32,
}

/// Bakes an [`HdrTexture`] (the display should be [`crate::colour::Tonemap::None`]),
/// with the solar disc at its true radiance when one is given.
pub fn bake_hdr_texture(
    sky: &dyn SkyModel,
    spec: TextureSpec,
    display: impl Into<Display>,
    precision: Precision,
    disc: Option<&DiscOverlay>,
) -> HdrTexture {
    let texels = bake_texture_linear(sky, spec, display, precision, disc);
    let strength = texels
        .par_iter()
        .map(|t| t[0].max(t[1]).max(t[2]))
        .reduce(|| 1e-6f32, f32::max);
    let encoder = Srgb8Encoder::shared();
    let inv = 1.0 / strength;
    let row = 3 * spec.width as usize;
    let mut pixels = vec![0u8; texels.len() * 3];
    pixels
        .par_chunks_mut(row)
        .zip(texels.as_flattened().par_chunks(row))
        .for_each(|(out, linear)| encoder.encode_slice(linear, inv, out));
    HdrTexture {
        image: RgbImage::from_raw(spec.width, spec.height, pixels).expect("w·h·3 bytes"),
        strength,
    }
}

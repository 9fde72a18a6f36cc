//! Equirectangular HDR environment maps (`.hdr` Radiance RGBE, `.exr` OpenEXR):
//! encoding and the read-back check of the one write path. The map itself is baked by
//! [`crate::bake::environment`].

use crate::error::{Format, FormatError};
use image::Rgb32FImage;

/// File formats for environment maps.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum EnvironmentFormat {
    /// Radiance RGBE (`.hdr`): 8-bit mantissas with a shared exponent (≈ 0.4 % steps).
    RadianceHdr,
    /// OpenEXR (`.exr`): 32-bit float RGB.
    OpenExr,
}

impl EnvironmentFormat {
    /// The format for a file name's extension (`.hdr` or `.exr`, any case).
    pub fn from_path(path: &std::path::Path) -> Option<Self> {
        match path.extension()?.to_str()?.to_ascii_lowercase().as_str() {
            "hdr" => Some(Self::RadianceHdr),
            "exr" => Some(Self::OpenExr),
            _ => None,
        }
    }
}

/// Encodes the map in `format`.
pub fn encode_environment(
    img: &Rgb32FImage,
    format: EnvironmentFormat,
) -> Result<Vec<u8>, image::ImageError> {
    let mut out = std::io::Cursor::new(Vec::new());
    match format {
        EnvironmentFormat::RadianceHdr => {
            let pixels: Vec<image::Rgb<f32>> = img.pixels().copied().collect();
            image::codecs::hdr::HdrEncoder::new(&mut out).encode(
                &pixels,
                img.width() as usize,
                img.height() as usize,
            )?;
        }
        EnvironmentFormat::OpenExr => {
            image::DynamicImage::ImageRgb32F(img.clone())
                .write_to(&mut out, image::ImageFormat::OpenExr)?;
        }
    }
    Ok(out.into_inner())
}

/// The decoder limits for reading back a `width` × `height` map domegen wrote: exactly
/// that size, and room for the decoded RGBA f32 image twice (the decoder's buffer and
/// its conversion) plus 64 MiB, rather than `image`'s default 512 MiB, which refused
/// `.hdr` maps from 9460 pixels wide and `.exr` from 12000.
pub fn read_back_limits(width: u32, height: u32) -> image::Limits {
    let mut l = image::Limits::default();
    l.max_image_width = Some(width);
    l.max_image_height = Some(height);
    l.max_alloc = Some(width as u64 * height as u64 * 16 * 2 + (64 << 20));
    l
}

/// Decodes `bytes` and checks they hold `img`: same size, every pixel within the
/// format's precision (exact for EXR; RGBE's 8-bit mantissa: 1/128 of the pixel's
/// largest channel).
pub fn verify_environment(
    bytes: &[u8],
    img: &Rgb32FImage,
    format: EnvironmentFormat,
) -> Result<(), FormatError> {
    verify_environment_text(bytes, img, format).map_err(FormatError::mismatch(Format::Environment))
}

/// [`verify_environment`] with its failure as text.
fn verify_environment_text(
    bytes: &[u8],
    img: &Rgb32FImage,
    format: EnvironmentFormat,
) -> Result<(), String> {
    let fmt = match format {
        EnvironmentFormat::RadianceHdr => image::ImageFormat::Hdr,
        EnvironmentFormat::OpenExr => image::ImageFormat::OpenExr,
    };
    let mut reader = image::ImageReader::with_format(std::io::Cursor::new(bytes), fmt);
    reader.limits(read_back_limits(img.width(), img.height()));
    let decoded = reader.decode().map_err(|e| e.to_string())?.into_rgb32f();
    if decoded.dimensions() != img.dimensions() {
        return Err(format!(
            "decoded {:?}, expected {:?}",
            decoded.dimensions(),
            img.dimensions()
        ));
    }
    for (i, (a, b)) in decoded.pixels().zip(img.pixels()).enumerate() {
        let scale = b.0.iter().copied().fold(0.0f32, f32::max);
        let tol = match format {
            EnvironmentFormat::OpenExr => 0.0,
            EnvironmentFormat::RadianceHdr => scale / 128.0 + 1e-30,
        };
        if (0..3).any(|k| (a.0[k] - b.0[k]).abs() > tol) {
            return Err(format!("pixel {i}: decoded {:?}, expected {:?}", a.0, b.0));
        }
    }
    Ok(())
}

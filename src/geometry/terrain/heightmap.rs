//! Heightmap decoding: a greyscale PNG read through the bounded reader of
//! [`crate::geometry::heightmap`] into a [`HeightField`] of normalised heights.

use super::{HeightField, Invalid, TerrainError};
use crate::error::Parameter;
use crate::geometry::heightmap::{self as bounded, Refusal};
use std::path::Path;

/// Reads a greyscale PNG heightmap into normalised heights: `code / 255` (8-bit) or
/// `code / 65535` (16-bit). Grey + alpha is accepted, the alpha ignored.
///
/// Errors name the path and the reason: a missing or unreadable file, a file that is not
/// a decodable image, a colour (non-greyscale) image, or fewer than 2 × 2 pixels; a
/// file that is not regular, larger than 256 MiB or declares more than 2²⁶ pixels is
/// refused before it is decoded (`geometry::heightmap`).
pub fn load_heightmap(path: &Path) -> Result<HeightField, TerrainError> {
    let fail = |why: String| TerrainError::Heightmap {
        path: path.to_path_buf(),
        why,
    };
    // Bounded: a regular file, at most 256 MiB, header checked before decoding
    // (crate::geometry::heightmap).
    let img = match bounded::read(path) {
        Ok(img) => img,
        Err(Refusal::File(why)) => return Err(fail(why)),
        Err(Refusal::TooLarge(size)) => {
            return Err(TerrainError::invalid(
                Parameter::HeightmapSize,
                format!("{size} ({})", path.display()),
                "at most 67108864 pixels (8192 × 8192), each side at most 65536",
                format!(
                    "every pixel becomes a height sample in memory, and the mesh keeps at most 16777216 vertices after {}",
                    Parameter::Decimate.mention()
                ),
            ))
        }
    };
    let (columns, rows) = (img.width(), img.height());
    let samples: Vec<f64> = match &img {
        image::DynamicImage::ImageLuma8(g) => g.pixels().map(|p| p.0[0] as f64 / 255.0).collect(),
        image::DynamicImage::ImageLumaA8(g) => g.pixels().map(|p| p.0[0] as f64 / 255.0).collect(),
        image::DynamicImage::ImageLuma16(g) => {
            g.pixels().map(|p| p.0[0] as f64 / 65535.0).collect()
        }
        image::DynamicImage::ImageLumaA16(g) => {
            g.pixels().map(|p| p.0[0] as f64 / 65535.0).collect()
        }
        other => {
            return Err(fail(format!(
                "a {:?} image is not greyscale: heights are read from a single grey \
                 channel (8- or 16-bit); convert it, e.g. `magick IN -colorspace Gray \
                 -depth 16 OUT.png`",
                other.color()
            )))
        }
    };
    if columns < 2 || rows < 2 {
        return Err(TerrainError::invalid(
            Parameter::HeightmapSize,
            format!("{columns}x{rows} ({})", path.display()),
            "at least 2 × 2 pixels",
            "a grid cell needs two samples in each direction",
        ));
    }
    Ok(HeightField {
        columns,
        rows,
        samples,
    })
}

//! Bounded reading of a PNG heightmap: the file must be a regular
//! file of at most [`FILE_BYTES_MAX`] bytes; its PNG header (signature, `IHDR` size,
//! bit depth, colour type; PNG 1.2 §11.2.2) is checked before anything is decoded, and
//! the decoder runs with limits from what a terrain can use ([`PIXELS_MAX`]).

use image::ImageReader;
use std::io::Read;
use std::path::Path;

/// Largest heightmap file read, bytes (256 MiB; a 16-bit 8192 × 8192 PNG is at most
/// 128 MiB even uncompressed).
pub const FILE_BYTES_MAX: u64 = 256 << 20;
/// Most pixels in a heightmap: 2²⁶ (8192 × 8192). Every pixel becomes an f64 sample
/// (8 bytes), and the mesh keeps at most 2²⁴ vertices after `--decimate`.
pub const PIXELS_MAX: u64 = 1 << 26;
/// Longest side accepted, pixels.
pub const SIDE_MAX: u32 = 65_536;

/// The PNG signature (PNG 1.2 §12.12).
pub const PNG_SIGNATURE: [u8; 8] = [0x89, b'P', b'N', b'G', b'\r', b'\n', 0x1a, b'\n'];

/// What the `IHDR` chunk says.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PngHeader {
    /// Width, pixels.
    pub width: u32,
    /// Height, pixels.
    pub height: u32,
    /// Bits per sample.
    pub bit_depth: u8,
    /// PNG colour type (0 grey, 2 RGB, 3 palette, 4 grey + alpha, 6 RGBA).
    pub colour_type: u8,
}

/// Why a heightmap cannot be used.
#[derive(Debug, Clone, PartialEq)]
pub enum Refusal {
    /// The file itself (kind, size, signature, header, decoder): the message.
    File(String),
    /// Too many pixels: the size `WxH`.
    TooLarge(String),
}

/// Parses the signature and `IHDR` of `bytes` (needs its first 33 bytes).
pub fn parse_header(bytes: &[u8]) -> Result<PngHeader, Refusal> {
    let file = |s: &str| Refusal::File(s.to_string());
    if bytes.len() < 8 || bytes[..8] != PNG_SIGNATURE {
        return Err(file(
            "not an image this build can decode (a greyscale PNG is expected)",
        ));
    }
    let ihdr = bytes
        .get(8..33)
        .filter(|c| c[..4] == [0, 0, 0, 13] && &c[4..8] == b"IHDR")
        .ok_or_else(|| file("cannot decode the image: the PNG has no IHDR header chunk"))?;
    let be = |i: usize| u32::from_be_bytes(ihdr[i..i + 4].try_into().expect("4 bytes"));
    let h = PngHeader {
        width: be(8),
        height: be(12),
        bit_depth: ihdr[16],
        colour_type: ihdr[17],
    };
    // PNG 1.2 §11.2.2: allowed bit depths per colour type.
    let depth_ok = match h.colour_type {
        0 => [1, 2, 4, 8, 16].contains(&h.bit_depth),
        3 => [1, 2, 4, 8].contains(&h.bit_depth),
        2 | 4 | 6 => [8, 16].contains(&h.bit_depth),
        _ => false,
    };
    if !depth_ok {
        return Err(Refusal::File(format!(
            "cannot decode the image: the PNG header declares colour type {} with bit depth {}, which PNG does not define",
            h.colour_type, h.bit_depth
        )));
    }
    if h.width == 0 || h.height == 0 {
        return Err(file(
            "cannot decode the image: the PNG declares zero pixels",
        ));
    }
    Ok(h)
}

/// Reads the heightmap at `path` within the bounds of this module and decodes it.
pub fn read(path: &Path) -> Result<image::DynamicImage, Refusal> {
    let meta =
        std::fs::metadata(path).map_err(|e| Refusal::File(format!("cannot open the file: {e}")))?;
    if !meta.is_file() {
        return Err(Refusal::File(
            "cannot open the file: it is not a regular file (a directory, device, FIFO or socket); give a PNG file".into(),
        ));
    }
    if meta.len() > FILE_BYTES_MAX {
        return Err(Refusal::File(format!(
            "the file is {} bytes; heightmaps of at most {FILE_BYTES_MAX} bytes (256 MiB) are read",
            meta.len()
        )));
    }
    let f = std::fs::File::open(path)
        .map_err(|e| Refusal::File(format!("cannot open the file: {e}")))?;
    let mut bytes = Vec::new();
    f.take(FILE_BYTES_MAX + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| Refusal::File(format!("cannot read the file: {e}")))?;
    if bytes.len() as u64 > FILE_BYTES_MAX {
        return Err(Refusal::File(format!(
            "the file grew beyond {FILE_BYTES_MAX} bytes while being read"
        )));
    }
    let h = parse_header(&bytes)?;
    let pixels = h.width as u64 * h.height as u64;
    if pixels > PIXELS_MAX || h.width > SIDE_MAX || h.height > SIDE_MAX {
        return Err(Refusal::TooLarge(format!("{}x{}", h.width, h.height)));
    }
    let name = |d: u8| if d == 16 { "16" } else { "8" };
    match h.colour_type {
        2 => return Err(not_grey(format!("Rgb{}", name(h.bit_depth)))),
        3 => return Err(not_grey("indexed (palette)".into())),
        6 => return Err(not_grey(format!("Rgba{}", name(h.bit_depth)))),
        _ => {}
    }
    let mut limits = image::Limits::default();
    limits.max_image_width = Some(h.width);
    limits.max_image_height = Some(h.height);
    // Grey + alpha at 16 bits is the largest decoded form: 4 bytes per pixel.
    limits.max_alloc = Some(pixels * 4 + (1 << 20));
    let mut reader =
        ImageReader::with_format(std::io::Cursor::new(&bytes), image::ImageFormat::Png);
    reader.limits(limits);
    reader
        .decode()
        .map_err(|e| Refusal::File(format!("cannot decode the image: {e}")))
}

fn not_grey(kind: String) -> Refusal {
    Refusal::File(format!(
        "a {kind} image is not greyscale: heights are read from a single grey channel (8- or 16-bit); convert it, e.g. `magick IN -colorspace Gray -depth 16 OUT.png`"
    ))
}

//! Bounded reading of a PNG heightmap: the file must be a regular file of at most
//! [`FILE_BYTES_MAX`] bytes; its PNG header is read by the `png` crate (signature and
//! `IHDR`: size, bit depth, colour type; then the chunks up to the image data, within
//! [`HEADER_BYTES_MAX`], allocating nothing for the pixels) and checked before anything
//! is decoded; the decoder then runs with limits from what a terrain can use
//! ([`PIXELS_MAX`]).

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
/// Most memory the header read may use (the chunks before the image data, such as text
/// or an ICC profile, and the count of one row, at most 512 KiB within [`SIDE_MAX`]),
/// bytes.
pub const HEADER_BYTES_MAX: usize = 16 << 20;

/// What the `IHDR` chunk says.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PngHeader {
    /// Width, pixels.
    pub width: u32,
    /// Height, pixels.
    pub height: u32,
    /// Bits per sample.
    pub bit_depth: png::BitDepth,
    /// PNG colour type.
    pub colour_type: png::ColorType,
}

/// Why a heightmap cannot be used.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Refusal {
    /// The file itself (kind, size, signature, header, decoder): the message.
    File(String),
    /// Too many pixels: the size `WxH`.
    TooLarge(String),
}

/// Reads the PNG header of `bytes` with the `png` crate: the signature and `IHDR`
/// (whose size, bit depth and colour type it checks against PNG's rules), refused as
/// [`Refusal::TooLarge`] beyond [`PIXELS_MAX`] or [`SIDE_MAX`], then the chunks up to the
/// first `IDAT` within [`HEADER_BYTES_MAX`] of memory.
pub fn parse_header(bytes: &[u8]) -> Result<PngHeader, Refusal> {
    if image::guess_format(bytes).ok() != Some(image::ImageFormat::Png) {
        return Err(Refusal::File(
            "not an image this build can decode (a greyscale PNG is expected)".into(),
        ));
    }
    let refused = |e: png::DecodingError| {
        Refusal::File(match e {
            png::DecodingError::IoError(e) if e.kind() == std::io::ErrorKind::UnexpectedEof => {
                "cannot decode the image: the file ends before the PNG's image data".into()
            }
            png::DecodingError::LimitsExceeded => format!(
                "cannot decode the image: the chunks before its image data need more than {} MiB",
                HEADER_BYTES_MAX >> 20
            ),
            e => format!("cannot decode the image: {e}"),
        })
    };
    let limits = png::Limits {
        bytes: HEADER_BYTES_MAX,
    };
    let mut decoder = png::Decoder::new_with_limits(std::io::Cursor::new(bytes), limits);
    let info = decoder.read_header_info().map_err(refused)?;
    let h = PngHeader {
        width: info.width,
        height: info.height,
        bit_depth: info.bit_depth,
        colour_type: info.color_type,
    };
    let pixels = h.width as u64 * h.height as u64;
    if pixels > PIXELS_MAX || h.width > SIDE_MAX || h.height > SIDE_MAX {
        return Err(Refusal::TooLarge(format!("{}x{}", h.width, h.height)));
    }
    decoder.read_info().map_err(refused)?;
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
    let bits = if h.bit_depth == png::BitDepth::Sixteen {
        "16"
    } else {
        "8"
    };
    match h.colour_type {
        png::ColorType::Rgb => return Err(not_grey(format!("Rgb{bits}"))),
        png::ColorType::Indexed => return Err(not_grey("indexed (palette)".into())),
        png::ColorType::Rgba => return Err(not_grey(format!("Rgba{bits}"))),
        png::ColorType::Grayscale | png::ColorType::GrayscaleAlpha => {}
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

#[cfg(test)]
mod tests {
    use super::{parse_header, Refusal, HEADER_BYTES_MAX};

    fn chunk(kind: &[u8; 4], data: &[u8]) -> Vec<u8> {
        let mut c = (data.len() as u32).to_be_bytes().to_vec();
        c.extend_from_slice(kind);
        c.extend_from_slice(data);
        let mut crc = crc32fast::Hasher::new();
        crc.update(&c[4..]);
        c.extend_from_slice(&crc.finalize().to_be_bytes());
        c
    }

    /// A PNG signature and `IHDR` (then `rest`) of a `w` × `h` image.
    fn png(w: u32, h: u32, depth: u8, colour: u8, rest: &[&[u8]]) -> Vec<u8> {
        let mut ihdr = w.to_be_bytes().to_vec();
        ihdr.extend_from_slice(&h.to_be_bytes());
        ihdr.extend_from_slice(&[depth, colour, 0, 0, 0]);
        let mut out = vec![0x89, b'P', b'N', b'G', b'\r', b'\n', 0x1a, b'\n'];
        out.extend(chunk(b"IHDR", &ihdr));
        for c in rest {
            out.extend_from_slice(c);
        }
        out
    }

    fn refusal(bytes: &[u8]) -> String {
        match parse_header(bytes) {
            Err(Refusal::File(why)) => why,
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn the_header_is_read_without_the_pixels_and_bad_ones_are_refused() {
        let idat = chunk(b"IDAT", &[0x78, 0x9c, 0x03, 0x00, 0x00, 0x00, 0x00, 0x01]);
        // 8192 × 8192 16-bit grey: 128 MiB of pixels, only the header is read.
        let h = parse_header(&png(8192, 8192, 16, 0, &[&idat])).unwrap();
        assert_eq!((h.width, h.height), (8192, 8192));
        assert_eq!(
            (h.bit_depth, h.colour_type),
            (png::BitDepth::Sixteen, png::ColorType::Grayscale)
        );
        // Too many pixels, or a side too long, even when one row alone would exceed the
        // header's memory (3 000 000 16-bit RGBA pixels: 24 MB).
        for (w, h, depth, colour) in [(60_000, 60_000, 16, 0), (3_000_000, 1, 16, 6)] {
            match parse_header(&png(w, h, depth, colour, &[&idat])) {
                Err(Refusal::TooLarge(size)) => assert_eq!(size, format!("{w}x{h}")),
                other => panic!("{w}x{h}: {other:?}"),
            }
        }
        assert!(refusal(b"GIF89a").contains("not an image"));
        assert!(refusal(&png(4, 4, 5, 0, &[])).contains("bit depth 5"));
        assert!(refusal(&png(4, 4, 16, 3, &[])).starts_with("cannot decode"));
        assert!(refusal(&png(0, 4, 8, 0, &[])).starts_with("cannot decode"));
        let truncated = refusal(&png(4, 4, 8, 0, &[]));
        assert!(truncated.contains("ends before"), "{truncated}");
    }

    #[test]
    fn metadata_before_the_image_data_is_bounded() {
        let idat = chunk(b"IDAT", &[0x78, 0x9c, 0x03, 0x00, 0x00, 0x00, 0x00, 0x01]);
        let mut text = b"Comment\0".to_vec();
        text.resize(HEADER_BYTES_MAX / 2, b'x');
        let ok = png(4, 4, 8, 0, &[&chunk(b"tEXt", &text), &idat]);
        assert!(parse_header(&ok).is_ok());
        text.resize(HEADER_BYTES_MAX + 1, b'x');
        let big = png(4, 4, 8, 0, &[&chunk(b"tEXt", &text), &idat]);
        let why = refusal(&big);
        assert!(why.contains("more than 16 MiB"), "{why}");
    }
}

//! 8-bit sRGB PNG images (textures inside `.glb` files, previews): encoding, and the
//! read-back check of the one write path ([`super::stage`]).

use image::RgbImage;

use rayon::prelude::*;

mod deflate;

/// Filtered bytes per independently compressed piece of an image (about 40 rows of a
/// 4096-wide texture): large enough that each piece's Huffman header (~100 bytes) is
/// noise, small enough that a large image splits into many pieces for the cores.
const PIECE_BYTES: usize = 512 * 1024;

/// PNG file signature (PNG §5.2).
const SIGNATURE: [u8; 8] = [0x89, b'P', b'N', b'G', b'\r', b'\n', 0x1A, b'\n'];

/// zlib header (RFC 1950 §2.2): deflate, 32 KiB window, no dictionary, "fastest"
/// level; `0x7801` is a multiple of 31 as FCHECK requires.
const ZLIB_HEADER: [u8; 2] = [0x78, 0x01];

/// Encodes an 8-bit RGB image as PNG (ISO/IEC 15948) with filter type Up (2), whose
/// rows unfilter about 4× faster than Paeth's in the read-back decode (the per-pixel
/// Paeth predictor is the decoder's slowest step) for a few per cent more bytes
/// (measured on sky textures by `examples/texture_pipeline.rs`).
///
/// An image of more than [`PIECE_BYTES`] is compressed in pieces of about that size on
/// all cores by [`deflate`], each piece its own `IDAT` chunk and the pieces together one
/// zlib stream; a smaller one, where there is nothing to share out, by the `png` crate's
/// `fdeflate` coder (fixed Huffman table, runs of zeros), which is about twice as fast
/// per byte on one core but compresses less.
pub fn encode(image: &RgbImage) -> Result<Vec<u8>, image::ImageError> {
    let (w, h) = (image.width() as usize, image.height() as usize);
    let stride = 3 * w;
    let raw = image.as_raw();
    let rows_per_piece = (PIECE_BYTES / (stride + 1)).max(1);
    let pieces = h.div_ceil(rows_per_piece).max(1);
    if pieces == 1 {
        use image::codecs::png::{CompressionType, FilterType, PngEncoder};
        use image::ImageEncoder;
        let mut out = Vec::new();
        PngEncoder::new_with_quality(&mut out, CompressionType::Fast, FilterType::Up).write_image(
            raw,
            image.width(),
            image.height(),
            image::ExtendedColorType::Rgb8,
        )?;
        return Ok(out);
    }
    let chunks: Vec<Vec<u8>> = (0..pieces)
        .into_par_iter()
        .map_init(
            || (Vec::new(), Vec::new()),
            |(filtered, tokens): &mut (Vec<u8>, Vec<u16>), k| {
                let rows = k * rows_per_piece..((k + 1) * rows_per_piece).min(h);
                filtered.clear();
                for r in rows {
                    let line = &raw[r * stride..(r + 1) * stride];
                    if r == 0 {
                        filtered.push(0);
                        filtered.extend_from_slice(line);
                    } else {
                        let above = &raw[(r - 1) * stride..r * stride];
                        filtered.push(2);
                        filtered.extend(line.iter().zip(above).map(|(c, a)| c.wrapping_sub(*a)));
                    }
                }
                let last = k + 1 == pieces;
                let mut data = Vec::new();
                if k == 0 {
                    data.extend_from_slice(&ZLIB_HEADER);
                }
                deflate::compress_piece(filtered, last, tokens, &mut data);
                let adler = simd_adler32::adler32(&filtered.as_slice());
                (data, adler, filtered.len())
            },
        )
        .collect::<Vec<_>>()
        .into_iter()
        .scan(1u32, |adler, (data, piece_adler, len)| {
            *adler = deflate::adler32_concat(*adler, piece_adler, len);
            Some((data, *adler))
        })
        .collect::<Vec<_>>()
        .into_par_iter()
        .enumerate()
        .map(|(k, (mut data, adler))| {
            if k + 1 == pieces {
                data.extend_from_slice(&adler.to_be_bytes());
            }
            chunk(b"IDAT", &data)
        })
        .collect();
    let mut ihdr = Vec::with_capacity(13);
    ihdr.extend_from_slice(&image.width().to_be_bytes());
    ihdr.extend_from_slice(&image.height().to_be_bytes());
    // Bit depth 8, colour type 2 (RGB), compression 0, filter method 0, no interlace.
    ihdr.extend_from_slice(&[8, 2, 0, 0, 0]);
    let mut out = Vec::with_capacity(64 + chunks.iter().map(Vec::len).sum::<usize>());
    out.extend_from_slice(&SIGNATURE);
    out.extend_from_slice(&chunk(b"IHDR", &ihdr));
    for c in &chunks {
        out.extend_from_slice(c);
    }
    out.extend_from_slice(&chunk(b"IEND", &[]));
    Ok(out)
}

/// One PNG chunk (PNG §5.3): length, type, data, CRC-32 of type and data.
fn chunk(kind: &[u8; 4], data: &[u8]) -> Vec<u8> {
    let mut c = Vec::with_capacity(data.len() + 12);
    c.extend_from_slice(&(data.len() as u32).to_be_bytes());
    c.extend_from_slice(kind);
    c.extend_from_slice(data);
    let mut crc = crc32fast::Hasher::new();
    crc.update(&c[4..]);
    c.extend_from_slice(&crc.finalize().to_be_bytes());
    c
}

/// Decodes `bytes` with the `png` crate (the decoder behind the `image` crate, an
/// implementation independent of [`encode`]) and checks they hold exactly `image`: an
/// 8-bit RGB, non-interlaced PNG of its size whose every row decodes to its row, with
/// valid chunk CRCs and nothing but ancillary chunks after the image data. Rows are
/// compared as they are decoded, so the check needs no second image in memory.
pub fn verify(bytes: &[u8], image: &RgbImage) -> Result<(), String> {
    let decode = |e: png::DecodingError| format!("the PNG does not decode: {e}");
    let mut reader = png::Decoder::new(std::io::Cursor::new(bytes))
        .read_info()
        .map_err(decode)?;
    let info = reader.info();
    if (info.width, info.height) != image.dimensions() {
        return Err(format!(
            "decoded {:?} pixels, expected {:?}",
            (info.width, info.height),
            image.dimensions()
        ));
    }
    if (info.color_type, info.bit_depth, info.interlaced)
        != (png::ColorType::Rgb, png::BitDepth::Eight, false)
    {
        return Err(format!(
            "the PNG is {:?} {:?}{}, expected 8-bit RGB without interlacing",
            info.bit_depth,
            info.color_type,
            if info.interlaced { " interlaced" } else { "" }
        ));
    }
    let stride = 3 * image.width() as usize;
    let mut row = vec![0u8; stride];
    for (y, want) in image.as_raw().chunks_exact(stride.max(1)).enumerate() {
        match reader.read_row(&mut row).map_err(decode)? {
            Some(_) if row == want => {}
            Some(_) => {
                let x = first_difference(&row, want).unwrap_or(0) / 3;
                return Err(format!(
                    "pixel ({x}, {y}) decodes differently from what was encoded"
                ));
            }
            None => return Err(format!("the image data ends at row {y}")),
        }
    }
    reader.finish().map_err(decode)?;
    Ok(())
}

/// The index of the first byte where `a` and `b` differ (or where the shorter ends), on
/// all cores: 64 KiB chunks compared in parallel, the first differing chunk searched.
pub fn first_difference(a: &[u8], b: &[u8]) -> Option<usize> {
    const CHUNK: usize = 1 << 16;
    let n = a.len().min(b.len());
    let chunk = a[..n]
        .par_chunks(CHUNK)
        .zip(b[..n].par_chunks(CHUNK))
        .position_first(|(x, y)| x != y);
    match chunk {
        Some(c) => {
            let start = c * CHUNK;
            a[start..n]
                .iter()
                .zip(&b[start..n])
                .position(|(x, y)| x != y)
                .map(|i| start + i)
        }
        None if a.len() != b.len() => Some(n),
        None => None,
    }
}

#[cfg(test)]
mod tests {
    use super::{encode, first_difference, verify};
    use image::RgbImage;

    /// Images that exercise every path of the encoder: one pixel, widths that are not
    /// a multiple of 8, several pieces, long runs, noise (no matches), smooth ramps.
    fn test_images() -> Vec<(&'static str, RgbImage)> {
        let mut state = 0x9E37_79B9u32;
        let mut noise = move || {
            state ^= state << 13;
            state ^= state >> 17;
            state ^= state << 5;
            state as u8
        };
        let ramp = |w: u32, h: u32| {
            RgbImage::from_fn(w, h, |x, y| {
                image::Rgb([(x / 7) as u8, ((x + y) / 13) as u8, (255 - y / 3) as u8])
            })
        };
        vec![
            ("1×1", RgbImage::from_pixel(1, 1, image::Rgb([1, 2, 3]))),
            ("black 37×5", RgbImage::new(37, 5)),
            ("ramp 1000×700 (several pieces)", ramp(1000, 700)),
            (
                "noise 600×400 (two pieces, no matches)",
                RgbImage::from_fn(600, 400, |_, _| image::Rgb([noise(), noise(), noise()])),
            ),
            ("ramp 1×3000 (one pixel wide)", ramp(1, 3000)),
            (
                "noise 301×203",
                RgbImage::from_fn(301, 203, |_, _| image::Rgb([noise(), noise(), noise()])),
            ),
            (
                "stripes 64×64",
                RgbImage::from_fn(64, 64, |x, _| image::Rgb([(x % 3 * 100) as u8, 7, 7])),
            ),
        ]
    }

    #[test]
    fn encoded_images_decode_to_the_same_pixels_with_the_image_crate() {
        let images = test_images();
        assert_eq!(images.len(), 7);
        for (name, img) in &images {
            let png = encode(img).unwrap();
            let decoded = image::load_from_memory_with_format(&png, image::ImageFormat::Png)
                .unwrap_or_else(|e| panic!("{name}: {e}"))
                .into_rgb8();
            assert_eq!(decoded.dimensions(), img.dimensions(), "{name}");
            assert!(decoded.as_raw() == img.as_raw(), "{name}: pixels differ");
            verify(&png, img).unwrap_or_else(|e| panic!("{name}: {e}"));
        }
    }

    #[test]
    fn a_changed_byte_fails_verification() {
        let (_, img) = &test_images()[2];
        let png = encode(img).unwrap();
        for at in [40usize, png.len() / 2, png.len() - 20] {
            let mut bad = png.clone();
            bad[at] ^= 0x10;
            assert!(
                verify(&bad, img).is_err(),
                "flipped byte {at} of {}",
                png.len()
            );
        }
    }

    #[test]
    fn first_difference_matches_a_sequential_search() {
        let a: Vec<u8> = (0..300_000u32).map(|i| (i * 7 % 251) as u8).collect();
        assert_eq!(first_difference(&a, &a), None);
        for at in [0usize, 1, 65_535, 65_536, 65_537, 200_000, 299_999] {
            let mut b = a.clone();
            b[at] ^= 1;
            b[(at + 70_000).min(299_999)] ^= 2;
            let want = a.iter().zip(&b).position(|(x, y)| x != y);
            assert_eq!(first_difference(&a, &b), want, "flipped byte {at}");
        }
        assert_eq!(first_difference(&a, &a[..1000]), Some(1000));
    }
}

//! 8-bit sRGB PNG images (textures inside `.glb` files, previews): encoding, and the
//! read-back check of the one write path (`export::stage`).

pub mod animated;

use crate::error::{Format, FormatError};
use flate2::{Compress, Compression, FlushCompress, Status};
use image::RgbImage;

use rayon::prelude::*;

/// Filtered bytes per independently compressed piece of an image (about 40 rows of a
/// 4096-wide texture): large enough that what each piece loses by starting with an empty
/// window is noise, small enough that a large image splits into many pieces for the
/// cores.
const PIECE_BYTES: usize = 512 * 1024;

/// The deflate level of the pieces: 2, the smallest output with which a 4096 × 2048
/// textured dome stays within 10 % of the time of a reference build whose own
/// dynamic-Huffman coder writes its texture in 628 398 B. The command
/// `domegen --segments 64 --sun 30,90 --texture 4096x2048 sky.glb`, 31 runs alternating
/// with the reference build on 2 shared AMD EPYC cores, median time relative to it and
/// texture size: level 1 0.99× (1 453 826 B), level 2 1.07× (865 452 B), level 3 1.28×
/// (818 362 B); level 6 (606 213 B) takes 2×. Images of one piece (time-lapse
/// textures) do not use it.
const LEVEL: u32 = 2;

/// PNG file signature (PNG §5.2).
const SIGNATURE: [u8; 8] = [0x89, b'P', b'N', b'G', b'\r', b'\n', 0x1A, b'\n'];

/// Encodes an 8-bit RGB image as PNG (ISO/IEC 15948) with filter type Up (2), whose
/// rows unfilter about 4× faster than Paeth's in the read-back decode (the per-pixel
/// Paeth predictor is the decoder's slowest step) for a few per cent more bytes
/// (measured on sky textures by `examples/texture_pipeline.rs`).
///
/// An image of more than [`PIECE_BYTES`] is compressed in pieces of about that size on
/// all cores, as `pigz` does for gzip: each piece is its own `IDAT` chunk and a deflate
/// stream of its own (`flate2`), every piece but the last ended by a sync flush (an
/// empty stored block, so the next starts on a byte boundary; RFC 1951 §3.2.4) and the
/// last by a final block, so the pieces concatenate into one deflate stream; the first
/// carries the zlib header and the last the Adler-32 of the whole, combined from the
/// pieces' ([`adler32_concat`]), which together make one zlib stream (RFC 1950). A
/// smaller image, where there is nothing to share out, is compressed by the `png`
/// crate's `fdeflate` coder (fixed Huffman table, runs of zeros), which is faster per
/// byte on one core (on sky textures between levels 1 and 2 in size) but
/// writes one zlib stream that cannot be split.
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
    let compressed: Vec<(Vec<u8>, u32, usize)> = (0..pieces)
        .into_par_iter()
        .map_init(Vec::new, |filtered: &mut Vec<u8>, k| {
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
            let data = deflate_piece(filtered, k == 0, k + 1 == pieces)?;
            Ok((
                data,
                simd_adler32::adler32(&filtered.as_slice()),
                filtered.len(),
            ))
        })
        .collect::<Result<_, image::ImageError>>()?;
    let adler = compressed.iter().fold(1, |adler, (_, piece, len)| {
        adler32_concat(adler, *piece, *len)
    });
    let chunks: Vec<Vec<u8>> = compressed
        .into_par_iter()
        .enumerate()
        .map(|(k, (mut data, _, _))| {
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

/// One piece of the zlib stream of [`encode`]: `filtered` deflated on its own (no
/// reference to earlier pieces), with the zlib header if it is the `first` piece, and
/// ended by a sync flush, or by the final block if it is the `last` (without the
/// Adler-32 trailer, which covers all pieces).
fn deflate_piece(filtered: &[u8], first: bool, last: bool) -> Result<Vec<u8>, image::ImageError> {
    let mut deflate = Compress::new(Compression::new(LEVEL), first);
    let flush = if last {
        FlushCompress::Finish
    } else {
        FlushCompress::Sync
    };
    let mut out = Vec::with_capacity(filtered.len() / 8 + 1024);
    loop {
        if out.len() == out.capacity() {
            out.reserve(out.capacity());
        }
        let (done, written) = (deflate.total_in() as usize, out.len());
        let status = deflate
            .compress_vec(&filtered[done..], &mut out, flush)
            .map_err(encoding_error)?;
        // Finished when the final block is out; a flush, when all input is taken and the
        // output was not filled (zlib's rule: a full output means more is pending) or the
        // call had nothing more to write.
        let all_in = deflate.total_in() as usize == filtered.len();
        let progress = deflate.total_in() as usize != done || out.len() != written;
        match status {
            Status::StreamEnd => break,
            _ if !last && all_in && (out.len() < out.capacity() || !progress) => break,
            _ if !progress => return Err(encoding_error("deflate made no progress")),
            _ => {}
        }
    }
    Ok(out)
}

fn encoding_error(e: impl Into<Box<dyn std::error::Error + Send + Sync>>) -> image::ImageError {
    image::ImageError::Encoding(image::error::EncodingError::new(
        image::ImageFormat::Png.into(),
        e,
    ))
}

/// Adler-32 of `a ‖ b` from the checksums of `a` and `b` and the length `n` of `b`
/// (zlib's `adler32_combine`). RFC 1950 §8.2 defines A = 1 + Σ bytes and B = Σ of the
/// running A after each byte, both mod 65521; over `a ‖ b` the running A after the i-th
/// byte of `b` is A(a) − 1 + A_i(b), so A(a ‖ b) = A(a) + A(b) − 1 and
/// B(a ‖ b) = B(a) + B(b) + n·(A(a) − 1).
pub fn adler32_concat(a: u32, b: u32, b_len: usize) -> u32 {
    const M: u64 = 65_521;
    let (a1, b1) = ((a & 0xFFFF) as u64, (a >> 16) as u64);
    let (a2, b2) = ((b & 0xFFFF) as u64, (b >> 16) as u64);
    let sum_a = (a1 + a2 + M - 1) % M;
    let sum_b = (b1 + b2 + (b_len as u64 % M) * ((a1 + M - 1) % M)) % M;
    (sum_b << 16 | sum_a) as u32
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
pub fn verify(bytes: &[u8], image: &RgbImage) -> Result<(), FormatError> {
    verify_text(bytes, image).map_err(FormatError::mismatch(Format::Png))
}

/// [`verify`] with its failure as text.
fn verify_text(bytes: &[u8], image: &RgbImage) -> Result<(), String> {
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
    use super::{adler32_concat, encode, first_difference, verify};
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
    fn a_multi_piece_image_is_one_zlib_stream_and_decodes_exactly() {
        // A 4096 × 300 sky-like gradient with a little noise: 8 pieces of 42 rows.
        let mut state = 0x2545_F491u32;
        let img = RgbImage::from_fn(4096, 300, |x, y| {
            state ^= state << 13;
            state ^= state >> 17;
            state ^= state << 5;
            let n = (state % 3) as u8;
            image::Rgb([
                (40 + y / 3) as u8 + n,
                (90 + y / 4 + x / 200) as u8,
                (250 - y / 2) as u8 - n,
            ])
        });
        let png = encode(&img).unwrap();

        // The png crate (fdeflate's inflater) decodes it byte for byte.
        let mut reader = png::Decoder::new(std::io::Cursor::new(&png))
            .read_info()
            .unwrap();
        let mut decoded = vec![0; reader.output_buffer_size().unwrap()];
        let frame = reader.next_frame(&mut decoded).unwrap();
        assert_eq!((frame.width, frame.height), img.dimensions());
        assert_eq!(
            (frame.color_type, frame.bit_depth),
            (png::ColorType::Rgb, png::BitDepth::Eight)
        );
        assert!(decoded == *img.as_raw(), "pixels differ");

        // The IDAT chunks, concatenated, are one zlib stream (zlib-rs's inflater checks
        // the header and the Adler-32 trailer) of exactly the filtered rows.
        let mut idat = Vec::new();
        let mut pieces = 0;
        let mut at = 8;
        while at < png.len() {
            let len = u32::from_be_bytes(png[at..at + 4].try_into().unwrap()) as usize;
            if &png[at + 4..at + 8] == b"IDAT" {
                idat.extend_from_slice(&png[at + 8..at + 8 + len]);
                pieces += 1;
            }
            at += len + 12;
        }
        assert_eq!(at, png.len());
        let stride = 3 * 4096 + 1;
        assert_eq!(pieces, 300usize.div_ceil(super::PIECE_BYTES / stride));
        assert!(pieces > 1);
        let mut inflater = flate2::read::ZlibDecoder::new(idat.as_slice());
        let mut filtered = Vec::new();
        std::io::Read::read_to_end(&mut inflater, &mut filtered).unwrap();
        assert_eq!(
            inflater.total_in() as usize,
            idat.len(),
            "bytes after the stream"
        );
        assert_eq!(filtered.len(), 300 * stride);
        let trailer = u32::from_be_bytes(idat[idat.len() - 4..].try_into().unwrap());
        assert_eq!(trailer, simd_adler32::adler32(&filtered.as_slice()));
        let raw = img.as_raw();
        for (y, row) in filtered.chunks_exact(stride).enumerate() {
            let line = &raw[y * (stride - 1)..(y + 1) * (stride - 1)];
            if y == 0 {
                assert_eq!((row[0], &row[1..]), (0, line));
            } else {
                let above = &raw[(y - 1) * (stride - 1)..y * (stride - 1)];
                assert_eq!(row[0], 2, "row {y}: filter Up");
                assert!(
                    row[1..]
                        .iter()
                        .zip(line.iter().zip(above))
                        .all(|(f, (c, a))| *f == c.wrapping_sub(*a)),
                    "row {y}"
                );
            }
        }
    }

    #[test]
    fn adler_of_a_concatenation() {
        let data: Vec<u8> = (0..100_000u32).map(|i| (i * 31 % 253) as u8).collect();
        let whole = simd_adler32::adler32(&data.as_slice());
        for cut in [0usize, 1, 5551, 5552, 70_000, 100_000] {
            let (a, b) = data.split_at(cut);
            let joined = adler32_concat(
                simd_adler32::adler32(&a),
                simd_adler32::adler32(&b),
                b.len(),
            );
            assert_eq!(joined, whole, "cut at {cut}");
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

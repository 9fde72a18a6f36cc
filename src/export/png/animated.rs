//! Animated PNG (APNG): frames of one size, each shown for the same delay, looping;
//! the read-back check decodes every frame with the `png` crate and compares it.

use image::RgbImage;

/// Encodes `frames` (at least one, all of one size) as an APNG that loops forever,
/// each frame shown `delay_ms` milliseconds (1 to 65535).
pub fn encode(frames: &[&RgbImage], delay_ms: u16) -> Result<Vec<u8>, String> {
    let first = frames.first().ok_or("an animated PNG needs a frame")?;
    let (w, h) = first.dimensions();
    if frames.iter().any(|f| f.dimensions() != (w, h)) {
        return Err("the frames of an animated PNG must have one size".into());
    }
    let count = u32::try_from(frames.len()).map_err(|_| "too many frames")?;
    let e = |e: png::EncodingError| format!("encoding the animated PNG: {e}");
    let mut out = Vec::new();
    {
        let mut encoder = png::Encoder::new(&mut out, w, h);
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        encoder.set_animated(count, 0).map_err(e)?;
        encoder.set_frame_delay(delay_ms, 1000).map_err(e)?;
        let mut writer = encoder.write_header().map_err(e)?;
        for f in frames {
            writer.write_image_data(f.as_raw()).map_err(e)?;
        }
        writer.finish().map_err(e)?;
    }
    Ok(out)
}

/// Checks `bytes` are the APNG of `frames` as [`encode`] writes it: the frame count
/// and size in its header, every frame full-size, at `delay_ms`, decoding to its
/// image.
pub fn verify(bytes: &[u8], frames: &[&RgbImage], delay_ms: u16) -> Result<(), String> {
    let decode = |e: png::DecodingError| format!("the animated PNG does not decode: {e}");
    let mut reader = png::Decoder::new(std::io::Cursor::new(bytes))
        .read_info()
        .map_err(decode)?;
    let info = reader.info();
    let want = frames.first().map(|f| f.dimensions()).unwrap_or_default();
    if (info.width, info.height) != want {
        return Err(format!(
            "decoded {:?} pixels, expected {want:?}",
            (info.width, info.height)
        ));
    }
    let count = info.animation_control.map(|a| a.num_frames);
    if count != Some(frames.len() as u32) {
        return Err(format!(
            "the animated PNG has {count:?} frames, expected {}",
            frames.len()
        ));
    }
    let mut buf = vec![
        0u8;
        reader
            .output_buffer_size()
            .ok_or("the frame is too large")?
    ];
    for (i, want) in frames.iter().enumerate() {
        let out = reader.next_frame(&mut buf).map_err(decode)?;
        let fc = reader
            .info()
            .frame_control
            .ok_or("a frame has no fcTL chunk")?;
        if (fc.width, fc.height, fc.x_offset, fc.y_offset) != (want.width(), want.height(), 0, 0)
            || (fc.delay_num, fc.delay_den) != (delay_ms, 1000)
            || (out.color_type, out.bit_depth) != (png::ColorType::Rgb, png::BitDepth::Eight)
        {
            return Err(format!(
                "frame {i} is not a full {}x{} RGB frame of {delay_ms} ms",
                want.width(),
                want.height()
            ));
        }
        if buf[..out.buffer_size()] != *want.as_raw().as_slice() {
            return Err(format!(
                "frame {i} decodes differently from what was encoded"
            ));
        }
    }
    reader.finish().map_err(decode)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frames_read_back_and_a_changed_frame_is_caught() {
        let a = RgbImage::from_pixel(16, 8, image::Rgb([10, 20, 30]));
        let b = RgbImage::from_pixel(16, 8, image::Rgb([200, 20, 30]));
        let bytes = encode(&[&a, &b, &a], 100).unwrap();
        verify(&bytes, &[&a, &b, &a], 100).unwrap();
        assert!(verify(&bytes, &[&a, &a, &a], 100).is_err());
        assert!(verify(&bytes, &[&a, &b], 100).is_err());
        assert!(verify(&bytes, &[&a, &b, &a], 50).is_err());
        assert!(encode(&[], 100).is_err());
    }
}

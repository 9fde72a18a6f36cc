//! The display pipeline of [`Display`] in f32 for rows of CIE XYZ (kcd/m²), the pass
//! every sky model's f32 rows go through: tone map on luminance, chromaticity kept,
//! then linear sRGB clamped to [0, channel max]. Same formulas as
//! [`super::xyz_to_display_linear_srgb`]; written as fixed-length loops over blocks so
//! the compiler vectorises them.

use super::{Display, Tonemap, XYZ_TO_LINEAR_SRGB};
use crate::math::exp2m1_f32_at;
use crate::simd::LANES;

/// Luminance (kcd/m²) at or below which a colour is treated as black: the tone maps'
/// `Y'/Y` is then taken at its limit, never 0/0.
const MIN_LUMINANCE_KCD: f32 = 1e-30;

/// Per-display constants for the f32 pass.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DisplayF32 {
    tonemap: Tonemap,
    /// kcd/m² → the curve's input `L`.
    luminance_scale: f32,
    /// `luminance_scale · log₂e`.
    luminance_scale_log2e: f32,
    channel_max: f32,
    matrix: [[f32; 3]; 3],
}

impl DisplayF32 {
    /// Precomputes the constants of `display`.
    pub fn new(display: impl Into<Display>) -> Self {
        let display = display.into();
        Self {
            tonemap: display.tonemap,
            luminance_scale: display.luminance_scale() as f32,
            luminance_scale_log2e: (display.luminance_scale() * std::f64::consts::LOG2_E) as f32,
            channel_max: display.channel_max() as f32,
            matrix: XYZ_TO_LINEAR_SRGB.map(|r| r.map(|v| v as f32)),
        }
    }

    crate::simd::dispatched! {
        /// Converts a row of XYZ (kcd/m²) in place into display linear sRGB, on the
        /// path [`crate::simd::SimdPath::detected`] chose.
        pub fn apply / apply_on / apply_avx512 / apply_avx2 (&self, row: &mut [[f32; 3]]) => apply_generic
    }

    #[inline(always)]
    fn apply_generic<const LEVEL: u8>(&self, row: &mut [[f32; 3]]) {
        let mut blocks = row.chunks_exact_mut(LANES);
        for block in &mut blocks {
            let block: &mut [[f32; 3]; LANES] = block.try_into().expect("exact chunk");
            self.apply_block::<LEVEL>(block);
        }
        let rest = blocks.into_remainder();
        if !rest.is_empty() {
            let mut block = [[0.0f32; 3]; LANES];
            block[..rest.len()].copy_from_slice(rest);
            self.apply_block::<LEVEL>(&mut block);
            rest.copy_from_slice(&block[..rest.len()]);
        }
    }

    #[inline(always)]
    fn apply_block<const LEVEL: u8>(&self, block: &mut [[f32; 3]; LANES]) {
        // Planar within the block, so that every step below is a vector operation.
        let [x, y, z] = crate::simd::deinterleave3::<LEVEL>(block);
        // factor = Y' / Y: the curve's value over its input, at its limit for Y → 0.
        let mut factor = [0.0f32; LANES];
        let s = self.luminance_scale;
        match self.tonemap {
            Tonemap::Seed => {
                for l in 0..LANES {
                    let mapped = -exp2m1_f32_at::<LEVEL>(-y[l] * self.luminance_scale_log2e);
                    factor[l] = if y[l] > MIN_LUMINANCE_KCD {
                        mapped / y[l]
                    } else {
                        s
                    };
                }
            }
            Tonemap::Reinhard => {
                for l in 0..LANES {
                    let v = y[l] * s;
                    factor[l] = s / (1.0 + v);
                }
            }
            Tonemap::AcesFilmic => {
                for l in 0..LANES {
                    let v = y[l] * s;
                    let a = (v * (2.51 * v + 0.03) / (v * (2.43 * v + 0.59) + 0.14))
                        .max(0.0)
                        .min(1.0);
                    factor[l] = if y[l] > MIN_LUMINANCE_KCD {
                        a / y[l]
                    } else {
                        s * 0.03 / 0.14
                    };
                }
            }
            Tonemap::None => factor = [s; LANES],
        }
        let m = &self.matrix;
        let mut rgb = [[0.0f32; LANES]; 3];
        for r in 0..3 {
            for l in 0..LANES {
                let (xs, ys, zs) = (x[l] * factor[l], y[l] * factor[l], z[l] * factor[l]);
                let v = m[r][0] * xs + m[r][1] * ys + m[r][2] * zs;
                rgb[r][l] = v.max(0.0).min(self.channel_max);
            }
        }
        crate::simd::interleave3::<LEVEL>(&rgb, block);
    }
}

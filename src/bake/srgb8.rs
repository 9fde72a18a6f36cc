//! Exact linear → 8-bit sRGB encoding of texture rows by table, with an AVX2 gather
//! path chosen at run time ([`crate::simd`]).

use crate::colour::linear_to_srgb8;
use std::sync::OnceLock;

/// Exact linear → 8-bit sRGB encoding by table: the same code values as
/// [`linear_to_srgb8`] (round to nearest of the IEC 61966-2-1 curve) without a `powf`
/// per channel. A 4096-bin table gives the code at each bin's start; since every bin is
/// narrower than the narrowest code interval (1/(255·12.92) ≈ 3.0e-4 in linear), at
/// most one code boundary falls in a bin, settled by one comparison.
#[derive(Debug, Clone)]
pub struct Srgb8Encoder {
    /// The code at the start of each bin, widened to `i32` for the gather path.
    start_code: Vec<i32>,
    /// `upper[k]`: the smallest linear value that encodes to k + 1 (k < 255).
    upper: [f32; 256],
}

const SRGB8_BINS: usize = 4096;

impl Default for Srgb8Encoder {
    fn default() -> Self {
        Self::new()
    }
}

impl Srgb8Encoder {
    /// Builds the tables (≈ 17 kB; about 8 000 `powf` calls, so share one through
    /// [`Srgb8Encoder::shared`] rather than building one per image).
    pub fn new() -> Self {
        // Boundaries: the f32 value where the exact f64 rounding changes, found by
        // bisection on f32 values so that the comparison below reproduces it exactly.
        let mut upper = [f32::INFINITY; 256];
        for k in 0..255u32 {
            let (mut lo, mut hi) = (0.0f32, 1.0f32);
            while f32::from_bits(lo.to_bits() + 1) < hi {
                let mid = f32::from_bits((lo.to_bits() + hi.to_bits()) / 2);
                if (linear_to_srgb8(mid as f64) as u32) > k {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            upper[k as usize] = hi;
        }
        let start_code = (0..SRGB8_BINS)
            .map(|b| linear_to_srgb8(b as f64 / SRGB8_BINS as f64) as i32)
            .collect();
        Self { start_code, upper }
    }

    /// The process-wide encoder, built on first use.
    pub fn shared() -> &'static Srgb8Encoder {
        static SHARED: OnceLock<Srgb8Encoder> = OnceLock::new();
        SHARED.get_or_init(Srgb8Encoder::new)
    }

    /// The 8-bit sRGB code of a linear value (clamped into [0, 1]; NaN gives 0).
    #[inline]
    pub fn encode(&self, c: f32) -> u8 {
        let c = c.max(0.0).min(1.0);
        let bin = ((c * SRGB8_BINS as f32) as usize).min(SRGB8_BINS - 1);
        let code = self.start_code[bin] as usize;
        (code + (c >= self.upper[code]) as usize) as u8
    }

    /// Encodes `input[i] · scale` into `out[i]` for `i < min(len)`: the same codes as
    /// [`Srgb8Encoder::encode`] of each product, 8 values per step on CPUs with AVX2
    /// (gathers from the two tables), one at a time elsewhere.
    pub fn encode_slice(&self, input: &[f32], scale: f32, out: &mut [u8]) {
        let n = input.len().min(out.len());
        let (input, out) = (&input[..n], &mut out[..n]);
        #[cfg(target_arch = "x86_64")]
        if crate::simd::SimdPath::detected() != crate::simd::SimdPath::Sse2
            && std::is_x86_feature_detected!("avx2")
        {
            // SAFETY: the CPU has AVX2 (checked just above).
            let done = unsafe { self.encode_avx2(input, scale, out) };
            for (o, &c) in out[done..].iter_mut().zip(&input[done..]) {
                *o = self.encode(c * scale);
            }
            return;
        }
        for (o, &c) in out.iter_mut().zip(input) {
            *o = self.encode(c * scale);
        }
    }

    /// The AVX2 body of [`Srgb8Encoder::encode_slice`] over whole blocks of 32 values;
    /// returns how many it encoded.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn encode_avx2(&self, input: &[f32], scale: f32, out: &mut [u8]) -> usize {
        use std::arch::x86_64::*;
        let blocks = input.len() / 32;
        let scale = _mm256_set1_ps(scale);
        // Undoes the lane interleaving of the two 128-bit halves by the packs below.
        let order = _mm256_setr_epi32(0, 4, 1, 5, 2, 6, 3, 7);
        for b in 0..blocks {
            let p = input.as_ptr().add(32 * b);
            let c0 = self.codes8(p, scale);
            let c1 = self.codes8(p.add(8), scale);
            let c2 = self.codes8(p.add(16), scale);
            let c3 = self.codes8(p.add(24), scale);
            let lo = _mm256_packus_epi32(c0, c1);
            let hi = _mm256_packus_epi32(c2, c3);
            let bytes = _mm256_permutevar8x32_epi32(_mm256_packus_epi16(lo, hi), order);
            _mm256_storeu_si256(out.as_mut_ptr().add(32 * b).cast(), bytes);
        }
        32 * blocks
    }

    /// The codes of the 8 values at `p` times `scale`, as 8 × i32.
    ///
    /// # Safety
    /// `p` points at 8 readable floats and the CPU has AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    #[inline]
    unsafe fn codes8(
        &self,
        p: *const f32,
        scale: std::arch::x86_64::__m256,
    ) -> std::arch::x86_64::__m256i {
        use std::arch::x86_64::*;
        let c = _mm256_mul_ps(_mm256_loadu_ps(p), scale);
        // max(c, 0) with c first gives 0 for NaN, as `f32::max` does.
        let c = _mm256_min_ps(_mm256_max_ps(c, _mm256_setzero_ps()), _mm256_set1_ps(1.0));
        let bin = _mm256_min_epi32(
            _mm256_cvttps_epi32(_mm256_mul_ps(c, _mm256_set1_ps(SRGB8_BINS as f32))),
            _mm256_set1_epi32(SRGB8_BINS as i32 - 1),
        );
        // The indices are < SRGB8_BINS and ≤ 255: inside the tables.
        let code = _mm256_i32gather_epi32::<4>(self.start_code.as_ptr(), bin);
        let up = _mm256_i32gather_ps::<4>(self.upper.as_ptr(), code);
        // The compare mask is −1 where c ≥ upper[code]: subtracting it adds 1.
        _mm256_sub_epi32(
            code,
            _mm256_castps_si256(_mm256_cmp_ps::<_CMP_GE_OQ>(c, up)),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slice_encoding_matches_the_scalar_one() {
        let enc = Srgb8Encoder::shared();
        // Values around every code boundary, outside [0, 1], NaN and infinities, in an
        // order that mixes codes within each 8-lane group.
        let mut input: Vec<f32> = Vec::new();
        for k in 0..255 {
            let u = enc.upper[k];
            for d in -2i32..=2 {
                input.push(f32::from_bits((u.to_bits() as i32 + d) as u32));
            }
        }
        input.extend([-1.0, 0.0, 1.0, 2.0, f32::NAN, f32::INFINITY, -f32::INFINITY]);
        input.extend((0..1000).map(|i| ((i * 7919) % 1000) as f32 / 999.0));
        for scale in [1.0f32, 0.37] {
            let mut out = vec![0u8; input.len()];
            enc.encode_slice(&input, scale, &mut out);
            for (i, (&c, &o)) in input.iter().zip(&out).enumerate() {
                assert_eq!(o, enc.encode(c * scale), "value {i}: {c:e} × {scale}");
            }
        }
    }
}

//! Branch-free f32 elementary functions for the vectorised kernels: `2^x`, `2^x − 1`,
//! `e^x`, `e^x − 1` through a degree-5 polynomial, and Cephes' `asin`. Each is within
//! 1–2 ulp of f64 on its stated range (tested below); none calls libm, so loops over
//! them compile to SIMD instructions.

#[cfg(test)]
const LOG2E: f32 = std::f32::consts::LOG2_E;
/// Round-to-nearest by adding and subtracting 1.5·2²³ (vectorises; no libm call).
const ROUND_MAGIC: f32 = 12_582_912.0;

/// `(2ⁿ, f)` with `x = n + f`, n an integer, |f| ≤ ½ (x clamped to [−126, 127]).
///
/// `n` is rounded by adding 1.5·2²³, which leaves it in the low mantissa bits; `2ⁿ` is
/// built from those bits with an integer add and a shift, so no float → int conversion
/// (and its saturation checks) is needed.
#[inline(always)]
pub fn split_exp2(x: f32) -> (f32, f32) {
    split_exp2_in_range(x.max(-126.0).min(127.0))
}

/// [`split_exp2`] for arguments already known to lie in [−126, 127].
#[inline(always)]
pub fn split_exp2_in_range(x: f32) -> (f32, f32) {
    let t = x + ROUND_MAGIC;
    let f = x - (t - ROUND_MAGIC);
    let n_bits = t.to_bits().wrapping_sub(ROUND_MAGIC.to_bits());
    (f32::from_bits(n_bits.wrapping_add(127) << 23), f)
}

#[cfg(test)]
/// `q(f) = (2^f − 1) / f` on |f| ≤ ½: degree-5 Chebyshev fit (coefficients in
/// `tests/reference/fit_exp2.py`), relative error of `f·q(f)` ≈ 1.3e-8 before f32 rounding.
#[inline(always)]
pub fn exp2m1_over_f(f: f32) -> f32 {
    exp2m1_over_f_at::<{ crate::simd::BASE }>(f)
}

/// [`exp2m1_over_f`] at a code level of [`crate::simd`] (fused multiply-adds above the
/// baseline).
#[inline(always)]
pub fn exp2m1_over_f_at<const LEVEL: u8>(f: f32) -> f32 {
    let m = crate::simd::madd::<LEVEL>;
    let q = 1.546_144_7e-4f32;
    let q = m(q, f, 1.339_086_7e-3);
    let q = m(q, f, 9.618_057e-3);
    let q = m(q, f, 5.550_357e-2);
    let q = m(q, f, 2.402_265e-1);
    m(q, f, 6.931_472e-1)
}

#[cfg(test)]
/// `2^x` in f32 (≈ 1 ulp), branch-free.
#[inline(always)]
pub fn exp2_f32(x: f32) -> f32 {
    let (scale, f) = split_exp2(x);
    scale + scale * (f * exp2m1_over_f(f))
}

/// `2^x` for x known to lie in [−126, 127] (no clamp), at a code level of
/// [`crate::simd`]: the Perez `e^(Dγ)` terms, whose argument `D·log₂e·γ` lies in
/// [−12, 0] over the whole domain.
#[inline(always)]
pub fn exp2_in_range_at<const LEVEL: u8>(x: f32) -> f32 {
    let (scale, f) = split_exp2_in_range(x);
    crate::simd::madd::<LEVEL>(scale, f * exp2m1_over_f_at::<LEVEL>(f), scale)
}

#[cfg(test)]
/// `2^x − 1` in f32, keeping relative precision for small |x|, branch-free.
#[inline(always)]
pub fn exp2m1_f32(x: f32) -> f32 {
    exp2m1_f32_at::<{ crate::simd::BASE }>(x)
}

/// [`exp2m1_f32`] at a code level of [`crate::simd`].
#[inline(always)]
pub fn exp2m1_f32_at<const LEVEL: u8>(x: f32) -> f32 {
    let (scale, f) = split_exp2(x);
    crate::simd::madd::<LEVEL>(scale, f * exp2m1_over_f_at::<LEVEL>(f), scale - 1.0)
}

#[cfg(test)]
/// `e^x` in f32 (≈ 1–2 ulp on [−87, 88]), branch-free.
#[inline(always)]
pub fn exp_f32(x: f32) -> f32 {
    exp2_f32(x * LOG2E)
}

#[cfg(test)]
/// `e^x − 1` in f32, keeping relative precision for small |x|, branch-free.
#[inline(always)]
pub fn expm1_f32(x: f32) -> f32 {
    exp2m1_f32(x * LOG2E)
}

#[cfg(test)]
/// `asin x` for x in [0, 1] in f32 (Cephes `asinf` minimax, ≈ 2.5e-7 relative), branch-free.
#[inline(always)]
pub fn asin_f32(x: f32) -> f32 {
    asin_f32_at::<{ crate::simd::BASE }>(x)
}

/// [`asin_f32`] at a code level of [`crate::simd`].
#[inline(always)]
pub fn asin_f32_at<const LEVEL: u8>(x: f32) -> f32 {
    let m = crate::simd::madd::<LEVEL>;
    let big = x > 0.5;
    let z = if big { 0.5 * (1.0 - x) } else { x * x };
    let s = if big { z.sqrt() } else { x };
    let p = 4.216_32e-2f32;
    let p = m(p, z, 2.418_131e-2);
    let p = m(p, z, 4.547_002_6e-2);
    let p = m(p, z, 7.495_300_3e-2);
    let p = m(p, z, 1.666_675_2e-1);
    let r = m(p * z, s, s);
    if big {
        std::f32::consts::FRAC_PI_2 - 2.0 * r
    } else {
        r
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exp_family_against_f64() {
        // 2^x and 2^x − 1 to ≈ 1 ulp; e^x adds the rounding of x·log₂e (∝ |x|).
        let mut worst = [0.0f64; 4];
        for i in 0..=200_000 {
            let x = -20.0 + 30.0 * i as f64 / 200_000.0;
            let x32 = x as f32 as f64;
            let rel = |got: f32, want: f64| {
                if want == 0.0 {
                    0.0
                } else {
                    ((got as f64 - want) / want).abs()
                }
            };
            worst[0] = worst[0].max(rel(exp2_f32(x32 as f32), x32.exp2()));
            worst[1] = worst[1].max(rel(
                exp2m1_f32(x32 as f32),
                (x32 * std::f64::consts::LN_2).exp_m1(),
            ));
            if x.abs() <= 10.0 {
                worst[2] = worst[2].max(rel(expm1_f32(x32 as f32), x32.exp_m1()));
                worst[3] = worst[3].max(rel(exp_f32(x32 as f32), x32.exp()));
            }
        }
        assert!(worst[0] < 2e-7, "exp2 rel error {}", worst[0]);
        assert!(worst[1] < 3e-7, "exp2m1 rel error {}", worst[1]);
        assert!(worst[2] < 1.2e-6, "expm1 rel error {}", worst[2]);
        assert!(worst[3] < 1.2e-6, "exp rel error {}", worst[3]);
        let mut worst_asin = 0.0f64;
        for i in 1..=100_000 {
            let x = (i as f64 / 100_000.0) as f32 as f64;
            worst_asin = worst_asin.max(((asin_f32(x as f32) as f64 - x.asin()) / x.asin()).abs());
        }
        assert!(worst_asin < 4e-7, "asin rel error {worst_asin}");
    }
}

//! A vectorisable f32 evaluation of the sky on grids laid out by rows of equal zenith
//! angle (dome rings, texture rows): the same formulas as [`crate::sky`] and
//! [`crate::colour`], arranged so the per-direction work is a few multiply-adds,
//! two short polynomials and no branches.
//!
//! What is hoisted:
//! - per sky: f32 copies of the Perez C, D, E coefficients, `sin θs`, the tone map;
//! - per row (θ fixed): the gradation `zenith_value · (1 + A e^(B/cos θ)) / F(0, θs)`
//!   for Y, x, y, evaluated in f64 with the exact horizon limit, plus
//!   `hav(θ − θs)` and `sin θ sin θs`;
//! - per column (φ fixed, shared by every row): `hav(φ − φs)`.
//!
//! Per direction, γ comes from the haversine form of the spherical law of cosines,
//! `hav γ = hav(θ − θs) + sin θ sin θs · hav(φ − φs)`, `γ = 2 asin √(hav γ)`,
//! `cos γ = 1 − 2 hav γ`, which stays accurate at γ → 0 (no `acos` of a rounded dot
//! product). `exp` and `expm1` go through `2^x` with a degree-5 polynomial, `asin` is
//! Cephes' single-precision minimax polynomial (all ≈ 1–2 ulp); the tone map uses `expm1` so that small
//! luminances keep their relative precision. The deviation from the f64 path over the
//! whole domain is measured in `tests/models/fast_path.rs` and reported in `docs/accuracy.md`.

use crate::colour::{Display, Tonemap, MIN_CHROMATICITY_Y, XYZ_TO_LINEAR_SRGB};
use crate::frame::sin_cos_zenith;
use crate::math::{asin_f32_at, exp2_in_range_at, exp2m1_f32_at};
use crate::simd::{madd, LANES};
use crate::sky::preetham::Preetham1999;

/// `hav x = sin²(x/2)`, in f64.
pub fn hav(x: f64) -> f64 {
    let s = (0.5 * x).sin();
    s * s
}

/// [`MIN_CHROMATICITY_Y`] in f32: the divisor floor that keeps `Y / y` finite in lanes
/// the `valid` mask then discards (an unconditional division vectorises).
const MIN_Y: f32 = MIN_CHROMATICITY_Y as f32;

/// Per-sky constants of the f32 kernel.
#[derive(Debug, Clone, PartialEq)]
pub struct SkyKernelF32 {
    /// Perez C and E (f64): folded into the per-row `k·C`, `k·E`.
    c: [f64; 3],
    e: [f64; 3],
    /// Perez D · log₂e, so that `e^(Dγ) = 2^(D'γ)`.
    d: [f32; 3],
    sun_zenith: f64,
    sun_azimuth: f64,
    sin_sun_zenith: f64,
    gradation: [(f64, f64); 3],
    scale: [f64; 3],
    tonemap: Tonemap,
    /// [`Display::luminance_scale`]: kcd/m² → the curve's input `L`.
    luminance_scale: f32,
    /// `luminance_scale · log₂e`: the seed curve as `1 − 2^(−Y·s)`.
    luminance_scale_log2e: f32,
    /// Upper clamp of RGB channels (1, or ∞ for HDR).
    channel_max: f32,
    matrix: [[f32; 3]; 3],
}

/// Per-row constants (θ fixed).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RowConstants {
    /// `k = zenith_value · (1 + A e^(B/cos θ)) / F(0, θs)` for Y, x, y.
    k: [f32; 3],
    /// `k · C` for Y, x, y.
    kc: [f32; 3],
    /// `k · E` for Y, x, y.
    ke: [f32; 3],
    hav_dz: f32,
    sin_product: f32,
}

impl SkyKernelF32 {
    /// Precomputes the kernel for a sky and a display transform (tone map and exposure).
    pub fn new(sky: &Preetham1999, display: impl Into<Display>) -> Self {
        Self::from_parts(sky.coefficients(), sky.zenith(), sky.sun(), display.into())
    }

    /// [`SkyKernelF32::new`] from the sky's parts (Perez coefficients for Y, x, y, zenith
    /// values, sun), for [`Preetham1999::new`], which keeps an XYZ kernel.
    pub(crate) fn from_parts(
        co: &[crate::sky::preetham::PerezCoefficients; 3],
        z: crate::colour::Yxy,
        sun: crate::frame::SkyAngles,
        display: Display,
    ) -> Self {
        let zenith_values = [z.luminance, z.x, z.y];
        let scale = std::array::from_fn(|i| zenith_values[i] / co[i].perez(1.0, sun.zenith));
        Self {
            c: co.map(|k| k.c),
            e: co.map(|k| k.e),
            d: co.map(|k| (k.d * std::f64::consts::LOG2_E) as f32),
            sun_zenith: sun.zenith,
            sun_azimuth: sun.azimuth,
            sin_sun_zenith: sin_cos_zenith(sun.zenith).0,
            gradation: co.map(|k| (k.a, k.b)),
            scale,
            tonemap: display.tonemap,
            luminance_scale: display.luminance_scale() as f32,
            luminance_scale_log2e: (display.luminance_scale() * std::f64::consts::LOG2_E) as f32,
            channel_max: display.channel_max() as f32,
            matrix: XYZ_TO_LINEAR_SRGB.map(|r| r.map(|v| v as f32)),
        }
    }

    /// `hav(φ − φs)` for each column azimuth (radians): the per-column table shared by
    /// every row of a grid.
    pub fn azimuth_table(&self, azimuths: impl IntoIterator<Item = f64>) -> Vec<f32> {
        azimuths
            .into_iter()
            .map(|phi| hav(phi - self.sun_azimuth) as f32)
            .collect()
    }

    /// The constants of the row at zenith angle θ (radians); the gradation factor is
    /// evaluated in f64 with the exact horizon limit.
    pub fn row(&self, zenith: f64) -> RowConstants {
        let (sin_t, cos_t) = sin_cos_zenith(zenith);
        let k: [f64; 3] = std::array::from_fn(|i| {
            let (a, b) = self.gradation[i];
            let g = if cos_t > 0.0 {
                1.0 + a * (b / cos_t).exp()
            } else {
                1.0
            };
            self.scale[i] * g
        });
        let k64: [f64; 3] = k;
        RowConstants {
            k: k64.map(|v| v as f32),
            kc: std::array::from_fn(|i| (k64[i] * self.c[i]) as f32),
            ke: std::array::from_fn(|i| (k64[i] * self.e[i]) as f32),
            hav_dz: hav(zenith - self.sun_zenith) as f32,
            sin_product: (sin_t * self.sin_sun_zenith) as f32,
        }
    }

    crate::simd::dispatched! {
        /// Evaluates one row: `out[j]` gets the clamped linear sRGB of the direction at
        /// this row's θ and the azimuth whose `hav(φ − φs)` is `hav_azimuth[j]`.
        ///
        /// Works in blocks of [`LANES`] directions, each stage a fixed-length loop that
        /// the compiler turns into SIMD instructions, on the path
        /// [`crate::simd::SimdPath::detected`] chose.
        pub fn eval_row / eval_row_on / eval_row_avx512 / eval_row_avx2
            (&self, row: &RowConstants, hav_azimuth: &[f32], out: &mut [[f32; 3]]) => eval_row_generic
    }

    crate::simd::dispatched! {
        /// Evaluates one row as CIE XYZ (kcd/m²), without the display transform: the
        /// kernel behind [`crate::sky::SkyModel::row_f32`]. Same blocking as
        /// [`SkyKernelF32::eval_row`]; `y ≤` [`MIN_CHROMATICITY_Y`] gives black.
        pub fn eval_row_xyz / eval_row_xyz_on / eval_row_xyz_avx512 / eval_row_xyz_avx2
            (&self, row: &RowConstants, hav_azimuth: &[f32], out: &mut [[f32; 3]]) => eval_row_xyz_generic
    }

    #[inline(always)]
    fn eval_row_generic<const LEVEL: u8>(
        &self,
        row: &RowConstants,
        hav_azimuth: &[f32],
        out: &mut [[f32; 3]],
    ) {
        crate::simd::for_blocks!(hav_azimuth, out, |h| self.eval_block::<LEVEL>(row, h));
    }

    #[inline(always)]
    fn eval_row_xyz_generic<const LEVEL: u8>(
        &self,
        row: &RowConstants,
        hav_azimuth: &[f32],
        out: &mut [[f32; 3]],
    ) {
        crate::simd::for_blocks!(hav_azimuth, out, |h| {
            let yxy = self.eval_block_yxy::<LEVEL>(row, h);
            let mut xyz = [[0.0f32; LANES]; 3];
            for l in 0..LANES {
                let (lum, x, y) = (yxy[0][l], yxy[1][l], yxy[2][l]);
                let valid = y > MIN_Y;
                let s = if valid { lum / y.max(MIN_Y) } else { 0.0 };
                xyz[0][l] = x * s;
                xyz[1][l] = if valid { lum } else { 0.0 };
                xyz[2][l] = (1.0 - x - y) * s;
            }
            xyz
        });
    }

    /// Evaluates one direction of a row (see [`SkyKernelF32::eval_row`]).
    pub fn eval(&self, row: &RowConstants, hav_azimuth: f32) -> [f32; 3] {
        let mut h = [0.0f32; LANES];
        h[0] = hav_azimuth;
        let rgb = self.eval_block::<{ crate::simd::BASE }>(row, &h);
        [rgb[0][0], rgb[1][0], rgb[2][0]]
    }

    /// One block of directions as planar Y (kcd/m²), x, y.
    #[inline(always)]
    fn eval_block_yxy<const LEVEL: u8>(
        &self,
        row: &RowConstants,
        hav_azimuth: &[f32; LANES],
    ) -> [[f32; LANES]; 3] {
        type V = [f32; LANES];
        let mut gamma: V = [0.0; LANES];
        let mut cos2: V = [0.0; LANES];
        for l in 0..LANES {
            let h = (row.hav_dz + row.sin_product * hav_azimuth[l])
                .max(0.0)
                .min(1.0);
            gamma[l] = 2.0 * asin_f32_at::<LEVEL>(h.sqrt());
            let cos_gamma = 1.0 - 2.0 * h;
            cos2[l] = cos_gamma * cos_gamma;
        }
        let mut yxy: [V; 3] = [[0.0; LANES]; 3];
        for i in 0..3 {
            // k (1 + C e^(Dγ) + E cos²γ) with k·C and k·E folded per row.
            let (k, kc, ke, d) = (row.k[i], row.kc[i], row.ke[i], self.d[i]);
            for l in 0..LANES {
                yxy[i][l] = madd::<LEVEL>(
                    ke,
                    cos2[l],
                    madd::<LEVEL>(kc, exp2_in_range_at::<LEVEL>(d * gamma[l]), k),
                );
            }
        }
        yxy
    }

    /// One block of directions, as planar R, G, B.
    #[inline(always)]
    fn eval_block<const LEVEL: u8>(
        &self,
        row: &RowConstants,
        hav_azimuth: &[f32; LANES],
    ) -> [[f32; LANES]; 3] {
        type V = [f32; LANES];
        let yxy = self.eval_block_yxy::<LEVEL>(row, hav_azimuth);
        let mut mapped: V = [0.0; LANES];
        match self.tonemap {
            Tonemap::Seed => {
                for l in 0..LANES {
                    mapped[l] = -exp2m1_f32_at::<LEVEL>(-yxy[0][l] * self.luminance_scale_log2e);
                }
            }
            Tonemap::Reinhard => {
                for l in 0..LANES {
                    let v = yxy[0][l] * self.luminance_scale;
                    mapped[l] = v / (1.0 + v);
                }
            }
            Tonemap::AcesFilmic => {
                for l in 0..LANES {
                    let v = yxy[0][l] * self.luminance_scale;
                    let a = v * (2.51 * v + 0.03) / (v * (2.43 * v + 0.59) + 0.14);
                    mapped[l] = a.max(0.0).min(1.0);
                }
            }
            Tonemap::None => {
                for l in 0..LANES {
                    mapped[l] = yxy[0][l] * self.luminance_scale;
                }
            }
        }
        let mut xyz: [V; 3] = [[0.0; LANES]; 3];
        for l in 0..LANES {
            let (x, y) = (yxy[1][l], yxy[2][l]);
            let valid = y > MIN_CHROMATICITY_Y as f32;
            let s = if valid { mapped[l] / y.max(MIN_Y) } else { 0.0 };
            xyz[0][l] = x * s;
            xyz[1][l] = if valid { mapped[l] } else { 0.0 };
            xyz[2][l] = (1.0 - x - y) * s;
        }
        let m = &self.matrix;
        let mut rgb: [V; 3] = [[0.0; LANES]; 3];
        for r in 0..3 {
            for l in 0..LANES {
                let v = m[r][0] * xyz[0][l] + m[r][1] * xyz[1][l] + m[r][2] * xyz[2][l];
                rgb[r][l] = v.max(0.0).min(self.channel_max);
            }
        }
        rgb
    }
}

//! A vectorisable f32 evaluation of the Hosek–Wilkie 2012 sky on grids laid out by rows of
//! equal zenith angle: the formulas of [`super`] (paper eq. 8–9) rearranged so the
//! per-direction work is a few multiply-adds, one `asin`, one `expm1` and one square root
//! per channel, with no branches.
//!
//! What is hoisted:
//! - per sky: the interpolated parameters (f64, for the rows), and in f32 `E·log₂e` and the
//!   two coefficients of χ's denominator written in `hav γ`:
//!   `1 + H² − 2H cos γ = (1 − H)² + 4H · hav γ` (no cancellation near the sun);
//! - per row (θ fixed, f64, `cos θ` clamped at 0): `k = L_M · (1 + A e^(B/(cos θ + 0.01)))`,
//!   and folded with it `k·(C + mD + I √cos θ)`, `k·D`, `k·F`, `k·G`; `hav(θ − θs)`,
//!   `hav(π − θ − θs)` and `sin θ sin θs`;
//! - per column (φ fixed, shared by every row), [`column`]: `hav Δφ` where
//!   `|Δφ| ≤ 90°` (Δφ = φ − φs), else `−hav(π − Δφ)` (negative): each half of the circle
//!   keeps its small quantity, so neither the sun's nor the anti-sun's side loses digits.
//!
//! Per direction, the spherical law of cosines in haversine form, toward the sun and
//! toward the anti-sun, each a sum of non-negative terms:
//! `hav γ = hav(θ − θs) + sin θ sin θs · hav Δφ` and
//! `hav(π − γ) = hav(π − θ − θs) + sin θ sin θs · hav(π − Δφ)`; then
//! `γ = 2 asin √(hav γ)` where `hav γ ≤ ½`, else `γ = π − 2 asin √(hav(π − γ))`, and
//! `cos γ = 1 − 2 hav γ` or `2 hav(π − γ) − 1` likewise. So γ is accurate to a few ulps at
//! the sun and at the anti-solar point alike (`acos` of an f32 `cos γ` loses half its
//! digits at both). The aureole `C + D e^(Eγ)` is written
//! `(C + mD) + D (e^(Eγ) − m)` with `m` chosen per sky and channel: `m = 1` (through
//! `expm1`) where `|C + D| < |C|`, so that the large, opposite C and D of some skies
//! (−57.9 and +58.1) do not cancel in f32 near the sun, else `m = 0` (the direct form,
//! which is the better conditioned one when C and D do not oppose). χ's `(…)^(−3/2)` is `r³` with `r = 1/√(…)`. Each channel is clamped at 0 as in the
//! f64 model. The deviation from the f64 path over the whole domain is measured in
//! `tests/models/hosek_wilkie.rs`.

use super::{Distribution, CHI_DENOMINATOR_MIN};
use crate::frame::{sin_cos_zenith, SkyAngles};
use crate::math::{asin_f32_at, exp2m1_f32_at};
use crate::simd::LANES;
use crate::sky::preetham::kernel::hav;

/// Per-sky constants of the f32 kernel.
#[derive(Debug, Clone, PartialEq)]
pub struct HosekKernelF32 {
    distributions: [Distribution; 3],
    radiance_kcd: [f64; 3],
    /// `E · log₂e`, so that `e^(Eγ) − 1 = 2^(E'γ) − 1`.
    e_log2: [f32; 3],
    /// The aureole's split `m` (0 or 1, see the module doc), and `1 − m` in f32.
    aureole_split: [f64; 3],
    one_minus_split: [f32; 3],
    /// `(1 − H)²`.
    chi_q0: [f32; 3],
    /// `4H`.
    chi_q1: [f32; 3],
    sun_zenith: f64,
    sin_sun_zenith: f64,
}

/// Per-row constants (θ fixed).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HosekRow {
    /// `k · (C + mD + I √cos θ)` per channel, `k = L_M (1 + A e^(B/(cos θ + 0.01)))`.
    base: [f32; 3],
    /// `k · D`.
    kd: [f32; 3],
    /// `k · F`.
    kf: [f32; 3],
    /// `k · G`.
    kg: [f32; 3],
    hav_dz: f32,
    /// `hav(π − θ − θs) = cos²((θ + θs)/2)`.
    hav_anti_dz: f32,
    sin_product: f32,
}

/// The per-column value for compass azimuth `azimuth` and sun azimuth `sun_azimuth`
/// (radians): `hav Δφ` for `|Δφ| ≤ π/2`, else `−hav(π − Δφ) = −cos²(Δφ/2)`.
pub fn column(azimuth: f64, sun_azimuth: f64) -> f32 {
    let d = (azimuth - sun_azimuth).rem_euclid(std::f64::consts::TAU);
    let d = if d > std::f64::consts::PI {
        std::f64::consts::TAU - d
    } else {
        d
    };
    if d <= std::f64::consts::FRAC_PI_2 {
        hav(d) as f32
    } else {
        let c = (0.5 * d).cos();
        -(c * c) as f32
    }
}

impl HosekKernelF32 {
    /// Precomputes the kernel from a sky's interpolated parameters, `L_M` (kcd/m²) and sun.
    pub fn new(distributions: &[Distribution; 3], radiance_kcd: [f64; 3], sun: SkyAngles) -> Self {
        let aureole_split = distributions.map(|d| {
            if (d.c + d.d).abs() < d.c.abs() {
                1.0
            } else {
                0.0
            }
        });
        Self {
            aureole_split,
            one_minus_split: aureole_split.map(|m| (1.0 - m) as f32),
            distributions: *distributions,
            radiance_kcd,
            e_log2: distributions.map(|d| (d.e * std::f64::consts::LOG2_E) as f32),
            chi_q0: distributions.map(|d| ((1.0 - d.h) * (1.0 - d.h)) as f32),
            chi_q1: distributions.map(|d| (4.0 * d.h) as f32),
            sun_zenith: sun.zenith,
            sin_sun_zenith: sin_cos_zenith(sun.zenith).0,
        }
    }

    /// The constants of the row at zenith angle θ (radians; rows below the horizon take
    /// the horizon's `cos θ = 0` but keep their true angle from the sun).
    pub fn row(&self, zenith: f64) -> HosekRow {
        let (sin_t, cos_t) = sin_cos_zenith(zenith);
        let ct = cos_t.max(0.0);
        let sqrt_ct = ct.sqrt();
        let k: [f64; 3] =
            std::array::from_fn(|c| self.radiance_kcd[c] * self.distributions[c].gradation(ct));
        let d = &self.distributions;
        HosekRow {
            base: std::array::from_fn(|c| {
                (k[c] * (d[c].c + self.aureole_split[c] * d[c].d + d[c].i * sqrt_ct)) as f32
            }),
            kd: std::array::from_fn(|c| (k[c] * d[c].d) as f32),
            kf: std::array::from_fn(|c| (k[c] * d[c].f) as f32),
            kg: std::array::from_fn(|c| (k[c] * d[c].g) as f32),
            hav_dz: hav(zenith - self.sun_zenith) as f32,
            hav_anti_dz: {
                let c = (0.5 * (zenith + self.sun_zenith)).cos();
                (c * c) as f32
            },
            sin_product: (sin_t * self.sin_sun_zenith) as f32,
        }
    }

    crate::simd::dispatched! {
        /// Evaluates one row: `out[j]` gets CIE XYZ (kcd/m²) toward this row's θ and the
        /// column whose [`column`] value is `columns[j]`. Works in blocks of [`LANES`]
        /// directions, each stage a fixed-length loop the compiler turns into SIMD, on
        /// the path [`crate::simd::SimdPath::detected`] chose.
        pub fn eval_row / eval_row_on / eval_row_avx512 / eval_row_avx2
            (&self, row: &HosekRow, columns: &[f32], out: &mut [[f32; 3]]) => eval_row_generic
    }

    #[inline(always)]
    fn eval_row_generic<const LEVEL: u8>(
        &self,
        row: &HosekRow,
        columns: &[f32],
        out: &mut [[f32; 3]],
    ) {
        crate::simd::for_blocks!(columns, out, |h| self.eval_block::<LEVEL>(row, h));
    }

    /// One block of directions as planar X, Y, Z (kcd/m²).
    #[inline(always)]
    fn eval_block<const LEVEL: u8>(
        &self,
        row: &HosekRow,
        columns: &[f32; LANES],
    ) -> [[f32; LANES]; 3] {
        type V = [f32; LANES];
        let mut gamma: V = [0.0; LANES];
        let mut hav_gamma: V = [0.0; LANES];
        let mut cos2: V = [0.0; LANES];
        for l in 0..LANES {
            let col = columns[l];
            let sun_side = col >= 0.0;
            // hav Δφ and hav(π − Δφ), each exact on its own half of the circle.
            let (hav_d, hav_anti_d) = if sun_side {
                (col, 1.0 - col)
            } else {
                (1.0 + col, -col)
            };
            let h = (row.hav_dz + row.sin_product * hav_d).max(0.0).min(1.0);
            let g = (row.hav_anti_dz + row.sin_product * hav_anti_d)
                .max(0.0)
                .min(1.0);
            let near_sun = h <= g;
            let a = 2.0 * asin_f32_at::<LEVEL>(if near_sun { h } else { g }.sqrt());
            gamma[l] = if near_sun {
                a
            } else {
                std::f32::consts::PI - a
            };
            hav_gamma[l] = if near_sun { h } else { 1.0 - g };
            let cos_gamma = if near_sun {
                1.0 - 2.0 * h
            } else {
                2.0 * g - 1.0
            };
            cos2[l] = cos_gamma * cos_gamma;
        }
        let floor = CHI_DENOMINATOR_MIN as f32;
        let mut xyz: [V; 3] = [[0.0; LANES]; 3];
        for c in 0..3 {
            let (base, kd, kf, kg) = (row.base[c], row.kd[c], row.kf[c], row.kg[c]);
            let (e, q0, q1) = (self.e_log2[c], self.chi_q0[c], self.chi_q1[c]);
            let one_minus_m = self.one_minus_split[c];
            for l in 0..LANES {
                let denominator = (q0 + q1 * hav_gamma[l]).max(floor);
                let r = 1.0 / denominator.sqrt();
                let chi = (1.0 + cos2[l]) * (r * r * r);
                let aureole = exp2m1_f32_at::<LEVEL>(e * gamma[l]) + one_minus_m;
                let v = base + kd * aureole + kf * cos2[l] + kg * chi;
                xyz[c][l] = v.max(0.0);
            }
        }
        xyz
    }
}

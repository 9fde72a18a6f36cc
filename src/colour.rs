//! Colour conversions of the domegen pipeline (CONVENTIONS.md §4).
//!
//! The chain is `Yxy` (luminance in kcd/m², CIE 1931 chromaticity) → tone map →
//! `XYZ` → linear sRGB (D65) → clamp to [0, 1] → optionally the sRGB transfer curve
//! for 8-bit images. Functions are named `source_to_target` and evaluate in `f64`.
//! This module depends on nothing else in the crate.

/// A colour as CIE 1931 luminance `Y` and chromaticity `(x, y)`.
///
/// `luminance` is in whatever unit the caller uses (kcd/m² for the sky model);
/// `x` and `y` are dimensionless.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Yxy {
    /// Luminance `Y` (kcd/m² in the sky model; after a tone map, display-relative in [0, 1]).
    pub luminance: f64,
    /// Chromaticity `x`.
    pub x: f64,
    /// Chromaticity `y`.
    pub y: f64,
}

/// Chromaticity `y` at or below this is treated as carrying no tristimulus value:
/// [`xyy_to_xyz`] returns black instead of dividing by (almost) zero.
///
/// Any physical colour with `Y > 0` has `y = Y / (X + Y + Z) > 0`; the guard only
/// matters for degenerate input, and the sky model stays far above it (y ≈ 0.25–0.45).
pub const MIN_CHROMATICITY_Y: f64 = 1e-12;

/// Converts `Yxy` to CIE XYZ: `X = x·Y/y`, `Z = (1 − x − y)·Y/y`.
///
/// Guarded at its singularity: for `y ≤` [`MIN_CHROMATICITY_Y`] (or a non-finite `y`)
/// the result is black `[0, 0, 0]`, never NaN or Inf. Black (`Y = 0`) stays black
/// for every chromaticity.
pub fn xyy_to_xyz(c: Yxy) -> [f64; 3] {
    if c.y.is_nan() || c.y <= MIN_CHROMATICITY_Y || !c.y.is_finite() || c.luminance == 0.0 {
        return [0.0; 3];
    }
    let scale = c.luminance / c.y;
    [c.x * scale, c.luminance, (1.0 - c.x - c.y) * scale]
}

/// XYZ → linear sRGB (Rec. 709 primaries, D65 white) matrix, as CONVENTIONS.md §4 fixes it.
pub const XYZ_TO_LINEAR_SRGB: [[f64; 3]; 3] = [
    [3.240479, -1.53715, -0.49853],
    [-0.969256, 1.875991, 0.041556],
    [0.055648, -0.204043, 1.057311],
];

/// Converts CIE XYZ to linear sRGB with [`XYZ_TO_LINEAR_SRGB`], unclamped.
pub fn xyz_to_linear_srgb(xyz: [f64; 3]) -> [f64; 3] {
    let m = &XYZ_TO_LINEAR_SRGB;
    [
        m[0][0] * xyz[0] + m[0][1] * xyz[1] + m[0][2] * xyz[2],
        m[1][0] * xyz[0] + m[1][1] * xyz[1] + m[1][2] * xyz[2],
        m[2][0] * xyz[0] + m[2][1] * xyz[1] + m[2][2] * xyz[2],
    ]
}

/// Clamps each channel into [0, 1]; NaN (which the pipeline never produces) maps to 0.
pub fn clamp_unit(rgb: [f64; 3]) -> [f64; 3] {
    rgb.map(|c| if c > 0.0 { c.min(1.0) } else { 0.0 })
}

/// The display tone map applied to sky luminance before conversion to RGB.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Tonemap {
    /// The seed article's curve `Y' = 1 − exp(−Y / 25)`, `Y` in kcd/m²
    /// (the article misprints it as `1 − e^(−1/25)·Y`, which goes negative).
    /// Chromaticity is kept; maps [0, ∞) onto [0, 1).
    #[default]
    Seed,
}

impl Tonemap {
    /// The name recorded in file metadata (`extras.tonemap`).
    pub fn name(self) -> &'static str {
        match self {
            Tonemap::Seed => "seed",
        }
    }

    /// Maps a luminance in kcd/m² to display luminance in [0, 1].
    pub fn apply(self, luminance_kcd: f64) -> f64 {
        match self {
            Tonemap::Seed => -(-luminance_kcd / SEED_TONEMAP_SCALE_KCD).exp_m1(),
        }
    }
}

/// The luminance scale of the [`Tonemap::Seed`] curve, kcd/m².
pub const SEED_TONEMAP_SCALE_KCD: f64 = 25.0;

/// The full display pipeline: tone map `Y`, convert to XYZ, then to linear sRGB
/// clamped to [0, 1] — the values stored in glTF `COLOR_0`.
pub fn yxy_to_display_linear_srgb(c: Yxy, tonemap: Tonemap) -> [f64; 3] {
    let mapped = Yxy {
        luminance: tonemap.apply(c.luminance),
        ..c
    };
    clamp_unit(xyz_to_linear_srgb(xyy_to_xyz(mapped)))
}

/// The sRGB transfer function (IEC 61966-2-1), linear [0, 1] → encoded [0, 1]:
/// `12.92·c` for `c ≤ 0.0031308`, else `1.055·c^(1/2.4) − 0.055`.
/// Input outside [0, 1] is clamped first.
pub fn linear_to_srgb(c: f64) -> f64 {
    let c = if c > 0.0 { c.min(1.0) } else { 0.0 };
    if c <= 0.0031308 {
        12.92 * c
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

/// The inverse sRGB transfer function (IEC 61966-2-1), encoded [0, 1] → linear [0, 1]:
/// `c/12.92` for `c ≤ 0.04045`, else `((c + 0.055)/1.055)^2.4`.
pub fn srgb_to_linear(c: f64) -> f64 {
    let c = if c > 0.0 { c.min(1.0) } else { 0.0 };
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// Encodes a linear value in [0, 1] as an 8-bit sRGB code value (rounded to nearest).
pub fn linear_to_srgb8(c: f64) -> u8 {
    (linear_to_srgb(c) * 255.0).round() as u8
}

/// Quantises a value in [0, 1] to an n-bit unsigned normalized integer
/// (glTF's `normalized` accessors: `q = round(c · (2ⁿ − 1))`).
pub fn unorm(c: f64, max_code: u32) -> u32 {
    let c = if c > 0.0 { c.min(1.0) } else { 0.0 };
    (c * max_code as f64).round() as u32
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn y_to_zero_gives_black_not_nan() {
        for y in [0.0, 1e-300, -0.1, f64::NAN, 1e-12] {
            let xyz = xyy_to_xyz(Yxy {
                luminance: 0.5,
                x: 0.3,
                y,
            });
            assert_eq!(xyz, [0.0; 3], "y = {y}");
        }
        // Black stays black for any chromaticity.
        let xyz = xyy_to_xyz(Yxy {
            luminance: 0.0,
            x: 0.9,
            y: 0.05,
        });
        assert_eq!(xyz, [0.0; 3]);
    }

    #[test]
    fn d65_white_maps_to_equal_rgb() {
        // D65 white point chromaticity (CIE 15): x = 0.31271, y = 0.32902.
        let xyz = xyy_to_xyz(Yxy {
            luminance: 1.0,
            x: 0.31271,
            y: 0.32902,
        });
        let rgb = xyz_to_linear_srgb(xyz);
        for c in rgb {
            assert!((c - 1.0).abs() < 2e-3, "{rgb:?}");
        }
    }

    #[test]
    fn matrix_matches_inverse_of_srgb_primaries() {
        // The sRGB → XYZ matrix from IEC 61966-2-1 (rounded to 4 decimals there);
        // its product with ours must be close to the identity.
        let to_xyz = [
            [0.4124, 0.3576, 0.1805],
            [0.2126, 0.7152, 0.0722],
            [0.0193, 0.1192, 0.9505],
        ];
        for (i, row) in XYZ_TO_LINEAR_SRGB.iter().enumerate() {
            for j in 0..3 {
                let p: f64 = (0..3).map(|k| row[k] * to_xyz[k][j]).sum();
                let want = if i == j { 1.0 } else { 0.0 };
                assert!((p - want).abs() < 1e-3, "({i},{j}) = {p}");
            }
        }
    }

    #[test]
    fn seed_tonemap_values() {
        // 1 − e^(−25/25) = 1 − 1/e.
        let v = Tonemap::Seed.apply(25.0);
        assert!((v - (1.0 - (-1.0f64).exp())).abs() < 1e-15);
        assert_eq!(Tonemap::Seed.apply(0.0), 0.0);
        assert!(Tonemap::Seed.apply(1e6) <= 1.0);
    }

    #[test]
    fn srgb_curve_published_points() {
        // The curve's two pieces meet at 0.0031308 ↦ 0.04045 (IEC 61966-2-1).
        assert!((linear_to_srgb(0.0031308) - 0.040449936).abs() < 1e-6);
        assert!((linear_to_srgb(0.5) - 0.735356983).abs() < 1e-6);
        assert_eq!(linear_to_srgb8(1.0), 255);
        assert_eq!(linear_to_srgb8(0.0), 0);
        assert_eq!(linear_to_srgb8(0.5), 188);
        for i in 0..=100 {
            let c = i as f64 / 100.0;
            assert!((srgb_to_linear(linear_to_srgb(c)) - c).abs() < 1e-12);
        }
    }
}

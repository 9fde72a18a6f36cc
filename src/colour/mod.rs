//! Colour conversions of the domegen pipeline (docs/CONVENTIONS.md §4).
//!
//! The chain is `Yxy` (luminance in kcd/m², CIE 1931 chromaticity) → tone map →
//! `XYZ` → linear sRGB (D65) → clamp to [0, 1] → optionally the sRGB transfer curve
//! for 8-bit images. Functions are named `source_to_target` and evaluate in `f64`.
//! This module depends on nothing else in the crate but [`crate::error`].

pub mod cie1931;
pub mod delta_e;
pub(crate) mod display_f32;

pub use display_f32::DisplayF32;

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

/// XYZ → linear sRGB (Rec. 709 primaries, D65 white) matrix, as docs/CONVENTIONS.md §4 fixes it.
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

/// The tone map applied to sky luminance before conversion to RGB. Every curve acts
/// on luminance only (chromaticity is kept) and takes `L = 2^EV · Y / 25 kcd/m²`
/// (see [`Display`]), so a luminance of 25 kcd/m² — a bright clear zenith — is `L = 1`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum Tonemap {
    /// The seed article's curve `Y' = 1 − exp(−L)` (the article misprints it as
    /// `1 − e^(−1/25)·Y`, which goes negative). Maps [0, ∞) onto [0, 1).
    #[default]
    Seed,
    /// Reinhard et al. 2002 ("Photographic Tone Reproduction for Digital Images"),
    /// the global operator of eq. 3: `Y' = L / (1 + L)`.
    Reinhard,
    /// The ACES filmic curve as fitted by Narkowicz 2015 ("ACES Filmic Tone Mapping
    /// Curve"): `Y' = L(2.51L + 0.03) / (L(2.43L + 0.59) + 0.14)`, clamped to [0, 1].
    AcesFilmic,
    /// No curve: linear luminance `Y' = 2^EV · Y` in **kcd/m²**, unbounded above
    /// (high dynamic range; cannot go into `COLOR_0`, which glTF keeps in [0, 1]).
    None,
}

impl Tonemap {
    /// The name used on the command line and recorded in metadata (`extras.tonemap`).
    pub fn name(self) -> &'static str {
        match self {
            Tonemap::Seed => "seed",
            Tonemap::Reinhard => "reinhard",
            Tonemap::AcesFilmic => "aces",
            Tonemap::None => "none",
        }
    }

    /// Parses a name of [`Tonemap::name`].
    pub fn from_name(name: &str) -> Option<Self> {
        [
            Tonemap::Seed,
            Tonemap::Reinhard,
            Tonemap::AcesFilmic,
            Tonemap::None,
        ]
        .into_iter()
        .find(|t| t.name() == name)
    }

    /// Maps a luminance in kcd/m² to display luminance in [0, 1] (no exposure).
    pub fn apply(self, luminance_kcd: f64) -> f64 {
        Display::from(self).map_luminance(luminance_kcd)
    }

    /// The curve on normalised luminance `L` (for [`Tonemap::None`], the identity).
    pub fn curve(self, l: f64) -> f64 {
        match self {
            Tonemap::Seed => -(-l).exp_m1(),
            Tonemap::Reinhard => l / (1.0 + l),
            Tonemap::AcesFilmic => {
                let v = l * (2.51 * l + 0.03) / (l * (2.43 * l + 0.59) + 0.14);
                v.max(0.0).min(1.0)
            }
            Tonemap::None => l,
        }
    }
}

/// The luminance that the LDR tone maps normalise by, kcd/m² (`L = Y / 25`).
pub const SEED_TONEMAP_SCALE_KCD: f64 = 25.0;

/// Most exposure correction accepted, in EV (stops) either way.
pub const EXPOSURE_EV_LIMIT: f64 = 20.0;

/// Checks an exposure correction: −20 ≤ EV ≤ 20, finite.
pub fn check_exposure(exposure_ev: f64) -> Result<(), crate::error::ParameterError> {
    if (-EXPOSURE_EV_LIMIT..=EXPOSURE_EV_LIMIT).contains(&exposure_ev) {
        Ok(())
    } else {
        Err(crate::error::ParameterError::new(
            crate::error::Parameter::Exposure,
            crate::error::shown_outside(exposure_ev, |v| {
                (-EXPOSURE_EV_LIMIT..=EXPOSURE_EV_LIMIT).contains(&v)
            }),
            "-20 ≤ EV ≤ 20",
            "2^20 covers every sky from night to the sun's disc",
        ))
    }
}

/// How sky luminance becomes a displayed (or, for HDR, emitted) value: an exposure
/// scale `2^EV` applied to luminance, then a [`Tonemap`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Display {
    /// The curve.
    pub tonemap: Tonemap,
    /// Exposure correction in EV (stops): luminance is multiplied by `2^EV` before the
    /// curve, so +1 EV doubles the linear value going into it.
    pub exposure_ev: f64,
}

impl Default for Display {
    fn default() -> Self {
        Tonemap::Seed.into()
    }
}

impl From<Tonemap> for Display {
    fn from(tonemap: Tonemap) -> Self {
        Self {
            tonemap,
            exposure_ev: 0.0,
        }
    }
}

impl Display {
    /// Whether the output is linear, unbounded radiance (no curve).
    pub fn is_hdr(&self) -> bool {
        self.tonemap == Tonemap::None
    }

    /// `2^EV`.
    pub fn exposure_scale(&self) -> f64 {
        self.exposure_ev.exp2()
    }

    /// The factor from luminance in kcd/m² to the curve's input `L`:
    /// `2^EV / 25` for the LDR curves, `2^EV` for [`Tonemap::None`].
    pub fn luminance_scale(&self) -> f64 {
        if self.is_hdr() {
            self.exposure_scale()
        } else {
            self.exposure_scale() / SEED_TONEMAP_SCALE_KCD
        }
    }

    /// Display luminance: [0, 1] for the LDR curves, kcd/m² (scaled by `2^EV`) for HDR.
    pub fn map_luminance(&self, luminance_kcd: f64) -> f64 {
        self.tonemap.curve(luminance_kcd * self.luminance_scale())
    }

    /// The upper clamp of RGB channels: 1 for the LDR curves, none for HDR.
    pub fn channel_max(&self) -> f64 {
        if self.is_hdr() {
            f64::INFINITY
        } else {
            1.0
        }
    }
}

/// The full display pipeline: map `Y` ([`Display`]), convert to XYZ, then to linear
/// sRGB with each channel clamped to [0, 1] (LDR; the values stored in glTF `COLOR_0`)
/// or to [0, ∞) (HDR).
pub fn yxy_to_display_linear_srgb(c: Yxy, display: impl Into<Display>) -> [f64; 3] {
    let display = display.into();
    let mapped = Yxy {
        luminance: display.map_luminance(c.luminance),
        ..c
    };
    let max = display.channel_max();
    xyz_to_linear_srgb(xyy_to_xyz(mapped)).map(|v| if v > 0.0 { v.min(max) } else { 0.0 })
}

/// The display pipeline from CIE XYZ (kcd/m²): the tone map acts on `Y` and keeps the
/// chromaticity (`X`, `Z` scale with `Y'/Y`), then linear sRGB clamped as in
/// [`yxy_to_display_linear_srgb`]. Black stays black.
pub fn xyz_to_display_linear_srgb(xyz: [f64; 3], display: impl Into<Display>) -> [f64; 3] {
    let display = display.into();
    let y = xyz[1];
    let factor = if y > 0.0 && y.is_finite() {
        display.map_luminance(y) / y
    } else {
        0.0
    };
    let max = display.channel_max();
    xyz_to_linear_srgb(xyz.map(|c| c * factor)).map(|v| if v > 0.0 { v.min(max) } else { 0.0 })
}

/// Inverse of [`XYZ_TO_LINEAR_SRGB`] (3 × 3 by cofactors, at compile time).
pub const LINEAR_SRGB_TO_XYZ: [[f64; 3]; 3] = invert3(&XYZ_TO_LINEAR_SRGB);

const fn invert3(m: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let c00 = m[1][1] * m[2][2] - m[1][2] * m[2][1];
    let c01 = m[1][2] * m[2][0] - m[1][0] * m[2][2];
    let c02 = m[1][0] * m[2][1] - m[1][1] * m[2][0];
    let det = m[0][0] * c00 + m[0][1] * c01 + m[0][2] * c02;
    let k = 1.0 / det;
    [
        [
            c00 * k,
            (m[0][2] * m[2][1] - m[0][1] * m[2][2]) * k,
            (m[0][1] * m[1][2] - m[0][2] * m[1][1]) * k,
        ],
        [
            c01 * k,
            (m[0][0] * m[2][2] - m[0][2] * m[2][0]) * k,
            (m[0][2] * m[1][0] - m[0][0] * m[1][2]) * k,
        ],
        [
            c02 * k,
            (m[0][1] * m[2][0] - m[0][0] * m[2][1]) * k,
            (m[0][0] * m[1][1] - m[0][1] * m[1][0]) * k,
        ],
    ]
}

/// Linear sRGB → CIE XYZ with [`LINEAR_SRGB_TO_XYZ`].
pub fn linear_srgb_to_xyz(rgb: [f64; 3]) -> [f64; 3] {
    let m = &LINEAR_SRGB_TO_XYZ;
    std::array::from_fn(|i| m[i][0] * rgb[0] + m[i][1] * rgb[1] + m[i][2] * rgb[2])
}

/// The dome's display pipeline for a linear-RGB radiance (kcd/m²): to XYZ, the tone map
/// of `display` on Y (chromaticity kept: XYZ scaled by `Y'/Y`), back to linear sRGB,
/// each channel clamped to [0, 1] (to [0, ∞) for the HDR [`Display`]). Zero, negative
/// or non-finite luminance gives black. For a sky radiance this equals
/// [`crate::bake::display_linear_rgb`] to rounding.
pub fn radiance_rgb_to_display(display: Display, radiance_kcd_rgb: [f64; 3]) -> [f64; 3] {
    let xyz = linear_srgb_to_xyz(radiance_kcd_rgb);
    let y = xyz[1];
    if !(y > 0.0 && y.is_finite()) {
        return [0.0; 3];
    }
    let k = display.map_luminance(y) / y;
    let max = display.channel_max();
    xyz_to_linear_srgb(xyz.map(|v| v * k)).map(|v| if v > 0.0 { v.min(max) } else { 0.0 })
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
    fn exposure_doubles_the_curve_input_per_ev() {
        for t in [
            Tonemap::Seed,
            Tonemap::Reinhard,
            Tonemap::AcesFilmic,
            Tonemap::None,
        ] {
            let d0 = Display {
                tonemap: t,
                exposure_ev: 0.0,
            };
            let d1 = Display {
                tonemap: t,
                exposure_ev: 1.0,
            };
            assert_eq!(d1.luminance_scale(), 2.0 * d0.luminance_scale());
            assert_eq!(
                d1.map_luminance(3.0),
                t.curve(2.0 * 3.0 * d0.luminance_scale())
            );
        }
        let hdr = Display {
            tonemap: Tonemap::None,
            exposure_ev: 1.0,
        };
        assert_eq!(hdr.map_luminance(7.5), 15.0);
    }

    #[test]
    fn standard_curves_published_points() {
        // Reinhard: L = 1 → 1/2. ACES fit: L = 1 → 2.54 / 3.16.
        assert!((Tonemap::Reinhard.curve(1.0) - 0.5).abs() < 1e-15);
        assert!((Tonemap::AcesFilmic.curve(1.0) - 2.54 / 3.16).abs() < 1e-15);
        assert_eq!(Tonemap::AcesFilmic.curve(0.0), 0.0);
        assert_eq!(Tonemap::AcesFilmic.curve(1e9), 1.0);
        for name in ["seed", "reinhard", "aces", "none"] {
            assert_eq!(Tonemap::from_name(name).unwrap().name(), name);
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

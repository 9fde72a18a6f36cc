//! The Preetham et al. 1999 analytic daylight sky ("A Practical Analytic Model for
//! Daylight", SIGGRAPH 1999, appendix A.2), evaluated in `f64`.
//!
//! The model gives, for a view direction at zenith angle θ and angle γ from the sun,
//! the sky's luminance `Y` (kcd/m²) and CIE chromaticity `(x, y)`:
//! `value(θ, γ) = zenith_value · F(θ, γ) / F(0, θs)` with the Perez distribution
//! `F(θ, γ) = (1 + A·e^(B / cos θ)) · (1 + C·e^(D·γ) + E·cos²γ)`.
//! Coefficients and zenith values are the paper's fits in turbidity T and sun zenith
//! angle θs, as docs/CONVENTIONS.md §3 reproduces them.
//!
//! This module knows nothing of meshes, images or glTF. Parameters are checked once in
//! [`Preetham1999::new`]; after that evaluation cannot fail and allocates nothing.
//! [`kernel`] is the vectorised f32 evaluation on grids of rows.

pub mod kernel;

use crate::colour::Yxy;
use crate::error::{Parameter, ParameterError};
use crate::frame::{angle_between, wrap_azimuth, SkyAngles};
use crate::sky::domain::{Bound, Domain};
use crate::sky::SkyModel;
use std::f64::consts::{FRAC_PI_2, PI};

/// Lowest turbidity of the valid domain. Below T ≈ 1.644 the fit's `1 + A·e^B`
/// turns negative (negative sky luminance), with a division by zero at T ≈ 1.643.
pub const TURBIDITY_MIN: f64 = 1.7;
/// Highest turbidity of the valid domain. Above T ≈ 11.2 a low sun gives negative
/// zenith luminance; the paper's fits were made for T up to 10.
pub const TURBIDITY_MAX: f64 = 10.0;
/// Largest sun zenith angle (radians): the sun on the horizon. Below it the fit
/// gives negative luminance; such a sun is outside the model.
pub const SUN_ZENITH_MAX: f64 = FRAC_PI_2;

/// Largest magnitude of the sun azimuth accepted (radians, one full turn); values are
/// wrapped into [0, 2π).
pub const SUN_AZIMUTH_LIMIT: f64 = std::f64::consts::TAU;
/// The allowed sun azimuth range, as printed in messages.
pub const SUN_AZIMUTH_RANGE: &str =
    "-360 ≤ φs ≤ 360 (degrees, compass bearing from north toward east)";

/// The allowed turbidity range, as printed in messages.
pub const TURBIDITY_RANGE: &str = "1.7 ≤ T ≤ 10";
/// The allowed sun zenith range, as printed in messages.
pub const SUN_ZENITH_RANGE: &str = "0 ≤ θs ≤ 90 (degrees from the zenith; 90 = sun on the horizon)";

/// The valid domain of Preetham 1999 (docs/CONVENTIONS.md §3): 1.7 ≤ T ≤ 10, the sun
/// on or above the horizon. Ground albedo is not an input of the model.
pub const DOMAIN: Domain = Domain::new(&[
    Bound {
        parameter: Parameter::Turbidity,
        min: TURBIDITY_MIN,
        max: TURBIDITY_MAX,
        shown_per_unit: 1.0,
        allowed: TURBIDITY_RANGE,
        below: "the Preetham fit gives negative sky luminance below T = 1.644 and divides by zero at T = 1.643",
        above: "the Preetham fit is only defined up to T = 10 and gives negative luminance with a low sun above T = 11.2",
    },
    Bound {
        parameter: Parameter::SunZenith,
        min: 0.0,
        max: SUN_ZENITH_MAX,
        shown_per_unit: 180.0 / PI,
        allowed: SUN_ZENITH_RANGE,
        below: "a zenith angle is measured from the zenith and cannot be negative",
        above: "the sun is below the horizon, where the Preetham fit gives negative luminance",
    },
]);

/// The five Perez coefficients (A, B, C, D, E) of one quantity (Y, x or y).
///
/// Appendix A.2 of Preetham et al. 1999 fits each linearly in turbidity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PerezCoefficients {
    /// A: darkening or brightening toward the horizon.
    pub a: f64,
    /// B: luminance gradient near the horizon (negative in the valid domain).
    pub b: f64,
    /// C: relative intensity of the circumsolar region.
    pub c: f64,
    /// D: width of the circumsolar region (per radian).
    pub d: f64,
    /// E: relative intensity of back-scattered light.
    pub e: f64,
}

impl PerezCoefficients {
    /// Luminance Y coefficients for turbidity T (appendix A.2).
    pub fn luminance(t: f64) -> Self {
        Self {
            a: 0.1787 * t - 1.4630,
            b: -0.3554 * t + 0.4275,
            c: -0.0227 * t + 5.3251,
            d: 0.1206 * t - 2.5771,
            e: -0.0670 * t + 0.3703,
        }
    }

    /// Chromaticity x coefficients for turbidity T (appendix A.2).
    pub fn chromaticity_x(t: f64) -> Self {
        Self {
            a: -0.0193 * t - 0.2592,
            b: -0.0665 * t + 0.0008,
            c: -0.0004 * t + 0.2125,
            d: -0.0641 * t - 0.8989,
            e: -0.0033 * t + 0.0452,
        }
    }

    /// Chromaticity y coefficients for turbidity T (appendix A.2).
    pub fn chromaticity_y(t: f64) -> Self {
        Self {
            a: -0.0167 * t - 0.2608,
            b: -0.0950 * t + 0.0092,
            c: -0.0079 * t + 0.2102,
            d: -0.0441 * t - 1.6537,
            e: -0.0109 * t + 0.0529,
        }
    }

    /// The gradation factor `1 + A·e^(B / cos θ)` for a view with `cos θ`.
    ///
    /// At the horizon (`cos θ ≤ 0`) this is the exact limit `1` (B < 0, so
    /// `e^(B / cos θ) → 0`); `cos θ` is never offset. For tiny positive `cos θ` the
    /// exponential underflows smoothly to 0.
    pub fn gradation(&self, cos_theta: f64) -> f64 {
        if cos_theta > 0.0 {
            1.0 + self.a * (self.b / cos_theta).exp()
        } else {
            1.0
        }
    }

    /// The indicatrix factor `1 + C·e^(D·γ) + E·cos²γ` for an angle γ (radians) from the sun.
    pub fn indicatrix(&self, gamma: f64) -> f64 {
        let cos_gamma = gamma.cos();
        1.0 + self.c * (self.d * gamma).exp() + self.e * cos_gamma * cos_gamma
    }

    /// The Perez distribution `F(θ, γ)` from `cos θ` and γ (radians).
    pub fn perez(&self, cos_theta: f64, gamma: f64) -> f64 {
        self.gradation(cos_theta) * self.indicatrix(gamma)
    }
}

/// Zenith luminance `Y_z` in kcd/m² (appendix A.2):
/// `Y_z = (4.0453 T − 4.9710) · tan((4/9 − T/120)(π − 2θs)) − 0.2155 T + 2.4192`.
pub fn zenith_luminance_kcd(turbidity: f64, sun_zenith: f64) -> f64 {
    let t = turbidity;
    let chi = (4.0 / 9.0 - t / 120.0) * (PI - 2.0 * sun_zenith);
    (4.0453 * t - 4.9710) * chi.tan() - 0.2155 * t + 2.4192
}

/// The matrix of the zenith chromaticity x fit (appendix A.2), rows for T², T, 1.
pub const ZENITH_X_MATRIX: [[f64; 4]; 3] = [
    [0.00166, -0.00375, 0.00209, 0.0],
    [-0.02903, 0.06377, -0.03203, 0.00394],
    [0.11693, -0.21196, 0.06052, 0.25886],
];

/// The matrix of the zenith chromaticity y fit (appendix A.2), rows for T², T, 1.
pub const ZENITH_Y_MATRIX: [[f64; 4]; 3] = [
    [0.00275, -0.00610, 0.00317, 0.0],
    [-0.04214, 0.08970, -0.04153, 0.00516],
    [0.15346, -0.26756, 0.06670, 0.26688],
];

/// `[T² T 1] · M · [θs³ θs² θs 1]ᵀ`, θs in radians (appendix A.2).
fn zenith_chromaticity(m: &[[f64; 4]; 3], t: f64, theta_s: f64) -> f64 {
    let tv = [t * t, t, 1.0];
    let sv = [theta_s.powi(3), theta_s.powi(2), theta_s, 1.0];
    (0..3)
        .map(|i| tv[i] * (0..4).map(|j| m[i][j] * sv[j]).sum::<f64>())
        .sum()
}

/// The zenith chromaticity `(x_z, y_z)` for turbidity T and sun zenith θs (radians).
pub fn zenith_chromaticity_xy(turbidity: f64, sun_zenith: f64) -> (f64, f64) {
    (
        zenith_chromaticity(&ZENITH_X_MATRIX, turbidity, sun_zenith),
        zenith_chromaticity(&ZENITH_Y_MATRIX, turbidity, sun_zenith),
    )
}

/// A Preetham 1999 sky for one turbidity and sun position, with every per-sky constant
/// precomputed. Luminance is in kcd/m²; angles in radians.
#[derive(Debug, Clone, PartialEq)]
pub struct Preetham1999 {
    turbidity: f64,
    sun: SkyAngles,
    sun_direction: [f64; 3],
    zenith: Yxy,
    coefficients: [PerezCoefficients; 3],
    /// `zenith_value / F(0, θs)` for Y, x, y.
    scale: [f64; 3],
    /// The f32 kernel without display transform, built once for
    /// [`SkyModel::row_f32`].
    xyz_kernel: kernel::SkyKernelF32,
}

impl Preetham1999 {
    /// Checks the domain and precomputes the sky.
    ///
    /// `turbidity` must lie in [`TURBIDITY_MIN`, `TURBIDITY_MAX`], `sun.zenith` in
    /// [0, π/2], `sun.azimuth` in [−2π, 2π] (wrapped into [0, 2π)).
    pub fn new(turbidity: f64, sun: SkyAngles) -> Result<Self, ParameterError> {
        DOMAIN.check(Parameter::Turbidity, turbidity)?;
        DOMAIN.check_sun(sun)?;
        let sun = SkyAngles {
            zenith: sun.zenith,
            azimuth: wrap_azimuth(sun.azimuth),
        };
        let t = turbidity;
        let (x_z, y_z) = zenith_chromaticity_xy(t, sun.zenith);
        let zenith = Yxy {
            luminance: zenith_luminance_kcd(t, sun.zenith),
            x: x_z,
            y: y_z,
        };
        let coefficients = [
            PerezCoefficients::luminance(t),
            PerezCoefficients::chromaticity_x(t),
            PerezCoefficients::chromaticity_y(t),
        ];
        let zenith_values = [zenith.luminance, zenith.x, zenith.y];
        // F(0, θs): the zenith view, whose angle from the sun is θs itself.
        let scale =
            std::array::from_fn(|i| zenith_values[i] / coefficients[i].perez(1.0, sun.zenith));
        let xyz_kernel = kernel::SkyKernelF32::from_parts(
            &coefficients,
            zenith,
            sun,
            crate::colour::Tonemap::None.into(),
        );
        Ok(Self {
            turbidity,
            sun,
            sun_direction: sun.direction(),
            zenith,
            coefficients,
            scale,
            xyz_kernel,
        })
    }

    /// Turbidity T.
    pub fn turbidity(&self) -> f64 {
        self.turbidity
    }

    /// The sun's zenith angle and azimuth (azimuth wrapped into [0, 2π)).
    pub fn sun(&self) -> SkyAngles {
        self.sun
    }

    /// The unit vector toward the sun in the glTF frame.
    pub fn sun_direction(&self) -> [f64; 3] {
        self.sun_direction
    }

    /// Zenith luminance (kcd/m²) and chromaticity, appendix A.2.
    pub fn zenith(&self) -> Yxy {
        self.zenith
    }

    /// The Perez coefficients for Y, x and y, in that order.
    pub fn coefficients(&self) -> &[PerezCoefficients; 3] {
        &self.coefficients
    }

    /// Sky Yxy (Y in kcd/m²) for a view with `cos θ` and angle γ (radians) from the sun.
    ///
    /// Views below the horizon (`cos θ < 0`) take the horizon's limit.
    pub fn yxy_at(&self, cos_theta: f64, gamma: f64) -> Yxy {
        self.row(cos_theta).yxy(gamma)
    }

    /// Sky Yxy for a unit view direction in the glTF frame (γ by `atan2`, see
    /// [`angle_between`]).
    pub fn yxy(&self, view: [f64; 3]) -> Yxy {
        self.yxy_at(view[1], angle_between(view, self.sun_direction))
    }

    /// The per-θ part of the model for one ring or texture row: the gradation factor
    /// `1 + A·e^(B / cos θ)` depends on θ alone, so it is computed once per row.
    pub fn row(&self, cos_theta: f64) -> SkyRow<'_> {
        let k = std::array::from_fn(|i| self.scale[i] * self.coefficients[i].gradation(cos_theta));
        SkyRow { sky: self, k }
    }
}

/// The sky along one circle of constant zenith angle, from [`Preetham1999::row`].
#[derive(Debug, Clone, Copy)]
pub struct SkyRow<'a> {
    sky: &'a Preetham1999,
    /// `zenith_value · (1 + A e^(B/cos θ)) / F(0, θs)` for Y, x, y.
    k: [f64; 3],
}

impl SkyRow<'_> {
    /// Sky Yxy (Y in kcd/m²) at angle γ (radians) from the sun on this row.
    pub fn yxy(&self, gamma: f64) -> Yxy {
        let c = &self.sky.coefficients;
        let cos_gamma = gamma.cos();
        let cos2 = cos_gamma * cos_gamma;
        let f = |i: usize| self.k[i] * (1.0 + c[i].c * (c[i].d * gamma).exp() + c[i].e * cos2);
        Yxy {
            luminance: f(0),
            x: f(1),
            y: f(2),
        }
    }
}

/// Sun angles from degrees (zenith angle θs, compass azimuth φs), the entry point
/// for user input in degrees (docs/CONVENTIONS.md §1). The domain ends map exactly:
/// 90° to π/2 and ±360° to ±2π, so they pass [`Preetham1999::new`]'s checks.
pub fn sun_from_degrees(zenith_deg: f64, azimuth_deg: f64) -> SkyAngles {
    let zenith = if zenith_deg == 90.0 {
        FRAC_PI_2
    } else {
        zenith_deg.to_radians()
    };
    let azimuth = if azimuth_deg.abs() == 360.0 {
        SUN_AZIMUTH_LIMIT.copysign(azimuth_deg)
    } else {
        azimuth_deg.to_radians()
    };
    SkyAngles { zenith, azimuth }
}

/// Preetham 1999 behind the seam: f64 `xyz` from the model, f32 rows from
/// [`kernel::SkyKernelF32`] (its per-sky constants built once, in [`Preetham1999::new`]).
impl SkyModel for Preetham1999 {
    fn name(&self) -> &'static str {
        "preetham1999"
    }

    fn sun(&self) -> SkyAngles {
        self.sun
    }

    fn turbidity(&self) -> f64 {
        self.turbidity
    }

    fn provenance(&self) -> Vec<(&'static str, serde_json::Value)> {
        vec![("turbidity", self.turbidity.into())]
    }

    fn xyz(&self, view: [f64; 3]) -> [f64; 3] {
        crate::colour::xyy_to_xyz(self.yxy(view))
    }

    fn column_f32(&self, azimuth: f64) -> f32 {
        kernel::hav(azimuth - self.sun.azimuth) as f32
    }

    fn row_f32(&self, zenith: f64, columns: &[f32], out: &mut [[f32; 3]]) {
        let kernel = &self.xyz_kernel;
        kernel.eval_row_xyz(&kernel.row(zenith), columns, out);
    }
}

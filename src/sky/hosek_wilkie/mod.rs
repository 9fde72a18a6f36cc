//! The Hosek & Wilkie 2012 analytic sky (L. Hosek, A. Wilkie, "An Analytic Model for Full
//! Spectral Sky-Dome Radiance", ACM TOG 31(4), SIGGRAPH 2012), with the authors' CIE XYZ
//! coefficient dataset version 1.4a ([`data`]), evaluated in `f64`.
//!
//! Radiance toward a view at zenith angle θ and angle γ from the sun, per channel X, Y, Z
//! (paper eq. 8 and 9):
//!
//! `L = F(θ, γ) · L_M`,
//! `F(θ, γ) = (1 + A e^(B / (cos θ + 0.01))) · (C + D e^(E γ) + F cos²γ + G χ(H, γ) + I √cos θ)`,
//! `χ(H, γ) = (1 + cos²γ) / (1 + H² − 2H cos γ)^(3/2)`.
//!
//! The `+ 0.01` is part of the published fit (the parameters were fitted with it), so it is
//! implemented as published — unlike Preetham 1999, where CONVENTIONS.md §3 forbids any
//! offset of `cos θ`.
//!
//! The nine parameters A…I and the radiance L_M are interpolated as §4 of the paper and the
//! dataset prescribe: a quintic Bézier over `t = (elevation / (π/2))^(1/3)` (elevation =
//! π/2 − θs) through six control points, `Σ_k C(5,k) (1 − t)^(5−k) t^k P_k`; linearly in
//! turbidity between the integer tables T = 1 … 10; linearly in ground albedo between the
//! tables for albedo 0 and 1.
//!
//! **Units.** The XYZ dataset is CIE 1931 colour-matching-function-weighted radiance in
//! W·m⁻²·sr⁻¹ (dataset version history, 1.1: "after multiplication with 683 lm/W, the Y
//! channel now corresponds to luminance"). Luminance is `K_m · Y` with K_m = 683 lm/W, and
//! lm·m⁻²·sr⁻¹ = cd/m², so `Y` in kcd/m² = 0.683 · the dataset's Y ([`KCD_PER_DATASET_UNIT`]);
//! X and Z are scaled alike so chromaticity is unchanged. Check: a clear sky (T = 3,
//! albedo 0.1) with the sun 45° high has a zenith luminance of 2.64 kcd/m² here, Preetham's
//! fit 7.3 kcd/m² (same order; `tests/models/hosek_wilkie.rs` prints both).
//!
//! **Guards** (the published fit's edges, see `tests/reference/hosek_wilkie_reference.py`):
//! - Views below the horizon take the horizon's value: `cos θ` is clamped at 0, as the
//!   authors' implementation does, so `√cos θ` is real and `B / (cos θ + 0.01)` finite.
//! - `B < 0` over the domain (−1.62 … −0.14 on a 0.25° × integer-T grid; T and albedo
//!   interpolate linearly between those tables), so `e^(B/(cos θ + 0.01)) ∈ (0, 1]`.
//! - χ's denominator `1 + H² − 2H cos γ = (1 − H)² + 2H (1 − cos γ) ≥ (1 − H)²`; H lies in
//!   [0.499, 0.901] over the domain (exact extremes of the quintics, computed by the
//!   reference script), so the denominator is ≥ (1 − 0.901)² ≈ 0.0098; it is also floored at
//!   [`CHI_DENOMINATOR_MIN`] at its source.
//! - The fit itself goes slightly negative (F down to ≈ −0.25) near the horizon for a low
//!   sun (elevation below ≈ 12°) and T above ≈ 2; each channel is clamped at 0 there, a
//!   departure from the authors' code, which returns the negative radiance.
//!
//! This module knows nothing of meshes, images or glTF. Parameters are checked once in
//! [`HosekWilkie2012::new`]; after that evaluation cannot fail and allocates nothing.
//! [`kernel`] is the vectorised f32 evaluation on grids of rows.

pub mod data;
pub mod kernel;

use crate::error::{Parameter, ParameterError};
use crate::frame::{angle_between, wrap_azimuth, SkyAngles};
use crate::sky::domain::{Bound, Domain, GROUND_ALBEDO};
use crate::sky::SkyModel;
use std::f64::consts::{FRAC_PI_2, PI};

/// The dataset's version.
pub const DATASET_VERSION: &str = "1.4a";
/// The dataset's name and version as recorded in the provenance.
pub const DATASET: &str = "HosekDataXYZ 1.4a";
/// kcd/m² per dataset unit (W·m⁻²·sr⁻¹, CMF-weighted): 683 lm/W / 1000.
pub const KCD_PER_DATASET_UNIT: f64 = 0.683;
/// The offset of `cos θ` in the gradation term, part of the published fit (paper eq. 9).
pub const COS_THETA_OFFSET: f64 = 0.01;
/// Floor of χ's denominator `1 + H² − 2H cos γ`; the domain's minimum is ≈ 0.0098.
pub const CHI_DENOMINATOR_MIN: f64 = 1e-6;

/// Lowest turbidity: the dataset's first table (T = 1, pure air).
pub const TURBIDITY_MIN: f64 = 1.0;
/// Highest turbidity: the dataset's last table.
pub const TURBIDITY_MAX: f64 = 10.0;
/// The allowed turbidity range, as printed in messages.
pub const TURBIDITY_RANGE: &str = "1 ≤ T ≤ 10";
/// The allowed sun zenith range, as printed in messages.
pub const SUN_ZENITH_RANGE: &str = "0 ≤ θs ≤ 90 (degrees from the zenith; 90 = sun on the horizon)";

/// The valid domain of Hosek–Wilkie 2012: the dataset's tables, 1 ≤ T ≤ 10, albedo 0 … 1,
/// solar elevation 0° … 90°.
pub const DOMAIN: Domain = Domain::new(&[
    Bound {
        parameter: Parameter::Turbidity,
        min: TURBIDITY_MIN,
        max: TURBIDITY_MAX,
        shown_per_unit: 1.0,
        allowed: TURBIDITY_RANGE,
        below: "the Hosek–Wilkie dataset starts at T = 1 (pure air); the fit is not defined below",
        above: "the Hosek–Wilkie dataset ends at T = 10; the fit is not defined above",
    },
    Bound {
        parameter: Parameter::SunZenith,
        min: 0.0,
        max: FRAC_PI_2,
        shown_per_unit: 180.0 / PI,
        allowed: SUN_ZENITH_RANGE,
        below: "a zenith angle is measured from the zenith and cannot be negative",
        above: "the sun is below the horizon; the Hosek–Wilkie dataset covers solar elevations from 0° to 90° only",
    },
    GROUND_ALBEDO,
]);

/// The nine distribution parameters of one channel (paper eq. 9), interpolated for one sky.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Distribution {
    /// A: darkening or brightening toward the horizon.
    pub a: f64,
    /// B: its gradient (negative over the domain).
    pub b: f64,
    /// C: the constant term.
    pub c: f64,
    /// D: the aureole's intensity.
    pub d: f64,
    /// E: the aureole's falloff (per radian).
    pub e: f64,
    /// F: the Rayleigh-like `cos²γ` term.
    pub f: f64,
    /// G: the weight of the anisotropic (Mie) term χ.
    pub g: f64,
    /// H: the anisotropy of χ (in [0.499, 0.901] over the domain).
    pub h: f64,
    /// I: the zenith-brightening weight of `√cos θ`.
    pub i: f64,
}

impl Distribution {
    /// From the nine figures in the dataset's order A, B, C, D, E, F, G, I, H.
    fn from_dataset(p: [f64; 9]) -> Self {
        Self {
            a: p[0],
            b: p[1],
            c: p[2],
            d: p[3],
            e: p[4],
            f: p[5],
            g: p[6],
            i: p[7],
            h: p[8],
        }
    }

    /// The gradation factor `1 + A e^(B / (cos θ + 0.01))`, `cos θ` clamped at 0.
    pub fn gradation(&self, cos_theta: f64) -> f64 {
        1.0 + self.a * (self.b / (cos_theta.max(0.0) + COS_THETA_OFFSET)).exp()
    }

    /// `χ(H, γ) = (1 + cos²γ) / (1 + H² − 2H cos γ)^(3/2)` (denominator floored at
    /// [`CHI_DENOMINATOR_MIN`]).
    pub fn chi(&self, cos_gamma: f64) -> f64 {
        let h = self.h;
        let denominator = (1.0 + h * h - 2.0 * h * cos_gamma).max(CHI_DENOMINATOR_MIN);
        (1.0 + cos_gamma * cos_gamma) / (denominator * denominator.sqrt())
    }

    /// `F(θ, γ)` of eq. 9 from `cos θ` (clamped at 0) and γ (radians); may be slightly
    /// negative near the horizon for a low sun, where the fit is.
    pub fn perez(&self, cos_theta: f64, gamma: f64) -> f64 {
        let ct = cos_theta.max(0.0);
        let cg = gamma.cos();
        self.gradation(ct)
            * (self.c
                + self.d * (self.e * gamma).exp()
                + self.f * cg * cg
                + self.g * self.chi(cg)
                + self.i * ct.sqrt())
    }
}

/// The Bernstein weights `C(5,k) (1 − t)^(5−k) t^k` of the quintic Bézier at sun zenith θs,
/// `t = (elevation / (π/2))^(1/3)`.
pub fn bezier_weights(sun_zenith: f64) -> [f64; 6] {
    let elevation = (FRAC_PI_2 - sun_zenith).max(0.0);
    let t = (elevation / FRAC_PI_2).cbrt();
    let s = 1.0 - t;
    let binomial = [1.0, 5.0, 10.0, 10.0, 5.0, 1.0];
    std::array::from_fn(|k| binomial[k] * s.powi(5 - k as i32) * t.powi(k as i32))
}

/// The dataset's tables and weights for one turbidity and albedo: `(albedo, T − 1, weight)`.
fn table_weights(turbidity: f64, ground_albedo: f64) -> [(usize, usize, f64); 4] {
    let lower = (turbidity.floor() as usize).clamp(1, 9);
    let frac = turbidity - lower as f64;
    let (a0, a1) = (1.0 - ground_albedo, ground_albedo);
    [
        (0, lower - 1, a0 * (1.0 - frac)),
        (0, lower, a0 * frac),
        (1, lower - 1, a1 * (1.0 - frac)),
        (1, lower, a1 * frac),
    ]
}

/// A Hosek–Wilkie 2012 sky for one turbidity, ground albedo and sun position, with its
/// parameters interpolated and its f32 kernel precomputed. XYZ in kcd/m².
#[derive(Debug, Clone, PartialEq)]
pub struct HosekWilkie2012 {
    turbidity: f64,
    ground_albedo: f64,
    sun: SkyAngles,
    sun_direction: [f64; 3],
    distributions: [Distribution; 3],
    /// `L_M` per channel, already in kcd/m² (× [`KCD_PER_DATASET_UNIT`]).
    radiance_kcd: [f64; 3],
    kernel: kernel::HosekKernelF32,
}

impl HosekWilkie2012 {
    /// Checks the domain ([`DOMAIN`]) and interpolates the dataset for this sky.
    ///
    /// `turbidity` in [1, 10], `ground_albedo` in [0, 1], `sun.zenith` in [0, π/2],
    /// `sun.azimuth` in [−2π, 2π] (wrapped into [0, 2π)).
    pub fn new(turbidity: f64, ground_albedo: f64, sun: SkyAngles) -> Result<Self, ParameterError> {
        DOMAIN.check(Parameter::Turbidity, turbidity)?;
        DOMAIN.check(Parameter::GroundAlbedo, ground_albedo)?;
        DOMAIN.check_sun(sun)?;
        let sun = SkyAngles {
            zenith: sun.zenith,
            azimuth: wrap_azimuth(sun.azimuth),
        };
        let w = bezier_weights(sun.zenith);
        let tables = table_weights(turbidity, ground_albedo);
        let mut figures = [[0.0f64; 9]; 3];
        let mut radiance_kcd = [0.0f64; 3];
        for (channel, (fig, rad)) in figures.iter_mut().zip(&mut radiance_kcd).enumerate() {
            for &(albedo, t, weight) in &tables {
                let points = &data::COEFFICIENTS[channel][albedo][t];
                for (k, point) in points.iter().enumerate() {
                    for (f, p) in fig.iter_mut().zip(point) {
                        *f += weight * w[k] * p;
                    }
                    *rad += weight * w[k] * data::RADIANCE[channel][albedo][t][k];
                }
            }
            *rad *= KCD_PER_DATASET_UNIT;
        }
        let distributions = figures.map(Distribution::from_dataset);
        let kernel = kernel::HosekKernelF32::new(&distributions, radiance_kcd, sun);
        Ok(Self {
            turbidity,
            ground_albedo,
            sun,
            sun_direction: sun.direction(),
            distributions,
            radiance_kcd,
            kernel,
        })
    }

    /// Turbidity T.
    pub fn turbidity(&self) -> f64 {
        self.turbidity
    }

    /// Ground albedo ρ.
    pub fn ground_albedo(&self) -> f64 {
        self.ground_albedo
    }

    /// The sun's zenith angle and azimuth (azimuth wrapped into [0, 2π)).
    pub fn sun(&self) -> SkyAngles {
        self.sun
    }

    /// The interpolated distribution parameters for X, Y, Z.
    pub fn distributions(&self) -> &[Distribution; 3] {
        &self.distributions
    }

    /// The interpolated `L_M` for X, Y, Z in kcd/m².
    pub fn radiance_kcd(&self) -> [f64; 3] {
        self.radiance_kcd
    }

    /// CIE XYZ (kcd/m²) for a view with `cos θ` and angle γ (radians) from the sun;
    /// `cos θ < 0` takes the horizon's value, each channel is clamped at 0.
    pub fn xyz_at(&self, cos_theta: f64, gamma: f64) -> [f64; 3] {
        std::array::from_fn(|c| {
            (self.distributions[c].perez(cos_theta, gamma) * self.radiance_kcd[c]).max(0.0)
        })
    }

    /// CIE XYZ (kcd/m²) toward a unit view direction in the glTF frame (γ by `atan2`, see
    /// [`angle_between`]).
    pub fn xyz(&self, view: [f64; 3]) -> [f64; 3] {
        self.xyz_at(view[1], angle_between(view, self.sun_direction))
    }
}

impl SkyModel for HosekWilkie2012 {
    fn name(&self) -> &'static str {
        "hosek_wilkie2012"
    }

    fn sun(&self) -> SkyAngles {
        self.sun
    }

    fn turbidity(&self) -> f64 {
        self.turbidity
    }

    fn provenance(&self) -> Vec<(&'static str, serde_json::Value)> {
        vec![
            ("turbidity", self.turbidity.into()),
            ("ground_albedo", self.ground_albedo.into()),
            ("dataset", DATASET.into()),
        ]
    }

    fn xyz(&self, view: [f64; 3]) -> [f64; 3] {
        HosekWilkie2012::xyz(self, view)
    }

    /// [`kernel::column`]: `hav(φ − φs)` on the sun's half of the circle, `−hav(π − φ + φs)`
    /// on the other, so γ stays accurate near the sun and the anti-solar point alike.
    fn column_f32(&self, azimuth: f64) -> f32 {
        kernel::column(azimuth, self.sun.azimuth)
    }

    fn row_f32(&self, zenith: f64, columns: &[f32], out: &mut [[f32; 3]]) {
        let row = self.kernel.row(zenith);
        self.kernel.eval_row(&row, columns, out);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bezier_weights_are_a_partition_of_unity_with_the_ends_on_the_end_points() {
        // Bernstein polynomials sum to 1 for every t; t = 0 (sun on the horizon) picks the
        // first control point alone, t = 1 (sun at the zenith) the last.
        for i in 0..=90 {
            let w = bezier_weights(FRAC_PI_2 * i as f64 / 90.0);
            let sum: f64 = w.iter().sum();
            assert!((sum - 1.0).abs() < 1e-14, "θs step {i}: Σw = {sum}");
            assert!(w.iter().all(|&x| x >= 0.0), "{w:?}");
        }
        assert_eq!(bezier_weights(FRAC_PI_2), [1.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
        assert_eq!(bezier_weights(0.0), [0.0, 0.0, 0.0, 0.0, 0.0, 1.0]);
    }

    #[test]
    fn table_weights_sum_to_one_and_use_the_integer_tables() {
        for &(t, a) in &[(1.0, 0.0), (1.5, 0.3), (9.99, 1.0), (10.0, 0.5), (4.0, 0.0)] {
            let w = table_weights(t, a);
            let sum: f64 = w.iter().map(|x| x.2).sum();
            assert!((sum - 1.0).abs() < 1e-15, "T={t} ρ={a}: {w:?}");
            assert!(w.iter().all(|x| x.1 < 10 && x.2 >= 0.0), "T={t}: {w:?}");
        }
        // T = 4 exactly: only the T = 4 table (index 3) carries weight.
        let w = table_weights(4.0, 0.0);
        assert!(w.iter().all(|x| x.2 == 0.0 || x.1 == 3), "{w:?}");
    }

    #[test]
    fn kernel_column_keeps_each_half_of_the_circle() {
        use kernel::column;
        assert_eq!(column(0.3, 0.3), 0.0);
        assert!((column(0.3 + FRAC_PI_2, 0.3) - 0.5).abs() < 1e-7);
        let anti = column(0.3 + PI, 0.3);
        assert!(anti <= 0.0 && anti > -1e-30, "anti-solar azimuth: {anti:e}");
        assert!(column(0.3 + 2.0, 0.3) < 0.0 && column(0.3 - 2.0, 0.3) < 0.0);
        let tiny = column(0.3 + PI - 1e-4, 0.3);
        assert!(
            (-tiny as f64 - 2.5e-9).abs() < 1e-12,
            "−hav(π − Δφ) = {tiny:e}"
        );
    }
}

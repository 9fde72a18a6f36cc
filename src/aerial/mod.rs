//! Aerial perspective after Preetham, Shirley & Smits 1999 ("A Practical Analytic Model
//! for Daylight", SIGGRAPH 1999, §5 and its appendix), with the figures of
//! docs/CONVENTIONS.md §6, and the lighting of terrain by the sun and the sky.
//!
//! # What a terrain vertex shows
//!
//! A vertex at `p`, seen from the eye `e` at distance `s = |p − e|` along the unit view
//! direction `d`, shows, per linear-RGB channel (radiance in **kcd/m²**, the sky model's
//! unit; Rec. 709 primaries, D65 white as [`crate::colour`]):
//!
//! `L = L₀ · F_ex + L_in`
//!
//! - **Lit albedo** `L₀ = ρ/π · (E_sun · max(0, n·ŝ) + E_sky · (1 + n_y)/2)`: a Lambertian
//!   surface of albedo ρ ([`Albedo`]) and normal n, lit by the sun (normal-incidence
//!   illuminance `E_sun`, klx, toward ŝ; [`Daylight`]) and by the sky (horizontal
//!   illuminance `E_sky` of the Preetham sky, integrated numerically once per sky; the
//!   `(1 + n_y)/2` view factor of an isotropic sky on a tilted plane). No cast shadows.
//! - **Extinction** `F_ex = exp(−Σᵢ τᵢ)`, per constituent i ∈ {molecules (Rayleigh),
//!   haze (Mie)} with density falling off exponentially with height
//!   (`e^(−αᵢ h)`, `1/α_R = 8.8 km`, `1/α_M = 1.2 km`, the paper's authors' figures):
//!   `τᵢ = βᵢ e^(−αᵢ h₀) (1 − e^(−αᵢ s cos θ)) / (αᵢ cos θ)`, θ the view zenith angle,
//!   h₀ the eye's height (y = 0 is sea level). Since `s cos θ = p_y − e_y`, this is
//!   `τᵢ = βᵢ e^(−αᵢ h₀) · s · φ(αᵢ (p_y − e_y))` with `φ(x) = (1 − e^(−x))/x`, whose
//!   limit `φ(0) = 1` gives `βᵢ e^(−αᵢ h₀) s` for horizontal paths; [`optical_depth_factor`]
//!   evaluates φ without dividing by (almost) zero.
//! - **In-scattering** `L_in = L_sky(d_h) · (1 − F_ex)`, with `L_sky` the Preetham sky's
//!   radiance and `d_h` the view direction clamped to the horizon (`d` itself when it
//!   points up; `(d_x, 0, d_z)/|(d_x, d_z)|` when it points down).
//!
//! # Why this in-scattering, and the far limit
//!
//! Along a ray through an atmosphere whose composition and lighting do not change along
//! it, the source function J (in-scattered radiance per unit optical depth: sun and sky
//! light times the Rayleigh and Mie phase functions at the ray's scattering angles) is a
//! constant, and the radiative transfer equation integrates to
//! `L(s) = L₀ e^(−τ) + J (1 − e^(−τ))` exactly (this is the constant-density closed form
//! of §5). A horizontal ray is such a ray in a horizontally uniform atmosphere, and the
//! radiance of an infinitely long one is J itself: it is what the sky shows at the
//! horizon. Preetham's fit gives that horizon radiance (with multiple scattering and the
//! real phase functions folded in), so we take `J = L_sky(d_h)` instead of recomputing J
//! from a single-scattering model that would disagree with the dome. For paths that are
//! not horizontal, J at the clamped direction is an approximation: the Rayleigh/Mie mix
//! changes with height, and a view down from a height takes the horizon's J at the same
//! azimuth (keeping its brightening toward the sun), an error that grows with the angle
//! below the horizon while the path, and so `1 − F_ex`, gets shorter.
//!
//! **Far limit (exact identity of the model):** `L − L_sky(d_h) = F_ex ⊙ (L₀ − L_sky(d_h))`
//! per channel, and with the densities at the path's highest point,
//! `F_ex,c ≤ exp(−s Σᵢ βᵢ,c e^(−αᵢ max(e_y, p_y)))`, so
//! `|L_c − L_sky,c| ≤ exp(−s Σᵢ βᵢ,c e^(−αᵢ max(e_y, p_y))) · |L₀,c − L_sky,c|`. A far
//! terrain point near the horizon therefore shows the dome's horizon colour in its
//! direction, exponentially in distance. After the display pipeline ([`display_rgb`]) with
//! a tone map `g` with `0 ≤ g' ≤ 1` and `0 ≤ g(u)/u ≤ 1` (seed, Reinhard) and
//! `k = 2^EV / 25`, the displayed channels differ from the dome's by at most
//! `k (|ΔL_c| + |L_sky,c| · |ΔY| / min(Y, Y_sky))`, where `ΔL = L − L_sky` and `ΔY` is its
//! luminance (`tests/models/aerial.rs` checks both bounds).
//!
//! [`single_scattering_sun`] is the alternative closed form with explicit phase functions
//! (sun only, constant density); it does not tend to the dome's colour and is not used by
//! the bake.
//!
//! # Display
//!
//! The result goes through the dome's pipeline ([`display_rgb`]): linear RGB → XYZ (the
//! inverse of [`XYZ_TO_LINEAR_SRGB`]) → the tone map on Y with chromaticity kept →
//! linear sRGB → clamp: `COLOR_0` in [0, 1].

use crate::colour::{xyy_to_xyz, xyz_to_linear_srgb, Yxy};
use crate::error::{Parameter, ParameterError};
use crate::sky::preetham::{TURBIDITY_MAX, TURBIDITY_MIN, TURBIDITY_RANGE};
use crate::sky::SkyModel;
use glam::DVec3;

pub(crate) mod lighting;

pub use crate::geometry::terrain::{default_eye, eye_above_terrain};
pub use lighting::{bake_terrain_colours, Albedo, AlbedoRamp};

use std::f64::consts::{PI, TAU};

/// Wavelengths of the R, G, B channels, metres: 680, 550 and 450 nm. Evaluating the
/// spectral coefficients at one wavelength per channel approximates integrating them
/// against the linear sRGB primaries' spectral weights (the same choice as common
/// Preetham implementations, e.g. three.js's `Sky`).
pub const WAVELENGTHS_M: [f64; 3] = [680e-9, 550e-9, 450e-9];

/// Refractive index of air n (docs/CONVENTIONS.md §6, constant over the visible).
pub const REFRACTIVE_INDEX: f64 = 1.0003;
/// Molecular number density N at sea level, m⁻³ (docs/CONVENTIONS.md §6).
pub const MOLECULAR_NUMBER_DENSITY: f64 = 2.545e25;
/// Depolarisation factor p of air; `(6 + 3p)/(6 − 7p)` ≈ 1.06 corrects Rayleigh scattering
/// for molecular anisotropy (docs/CONVENTIONS.md §6).
pub const DEPOLARISATION: f64 = 0.035;
/// Scale height of the molecules (Rayleigh), metres: 8.8 km as the paper's authors used.
pub const MOLECULE_SCALE_HEIGHT_M: f64 = 8_800.0;
/// Scale height of the haze (Mie), metres: 1.2 km as the paper's authors used.
pub const HAZE_SCALE_HEIGHT_M: f64 = 1_200.0;
/// Junge exponent v of the haze particle size distribution (docs/CONVENTIONS.md §6).
pub const JUNGE_EXPONENT: f64 = 4.0;
/// Mie `K(λ)` at [`WAVELENGTHS_M`] (the paper's K ≈ 0.67–0.69 across the visible; these
/// are the readings three.js's Preetham `Sky` uses: 0.686, 0.678, 0.666).
pub const MIE_K: [f64; 3] = [0.686, 0.678, 0.666];
/// The Rayleigh angular factor: scattering ∝ `1 + 0.9324 cos²ψ` (docs/CONVENTIONS.md §6; the
/// anisotropy-corrected form of `1 + cos²ψ`).
pub const RAYLEIGH_PHASE_COEFFICIENT: f64 = 0.9324;
/// Asymmetry g of the Henyey–Greenstein phase function, a **stand-in** for the paper's
/// tabulated Mie phase function (forward-peaked haze, g ≈ 0.8).
pub const MIE_HG_ASYMMETRY: f64 = 0.8;

/// Below this `|x|` the factor `φ(x) = (1 − e^(−x))/x` is taken from its Taylor series
/// instead of the quotient (the one named tolerance of this module: the series' first
/// omitted term `x⁵/720` is below 2e-18 here, and `−expm1(−x)/x` is accurate to a few
/// ulps above it, so the two agree to rounding at the switch).
pub const SERIES_BELOW: f64 = 1e-3;

/// The molecular anisotropy correction `(6 + 3p)/(6 − 7p)` for depolarisation p.
pub fn anisotropy_correction(p: f64) -> f64 {
    (6.0 + 3.0 * p) / (6.0 - 7.0 * p)
}

/// Rayleigh total scattering coefficient at sea level, m⁻¹ (Preetham et al. 1999 §5,
/// docs/CONVENTIONS.md §6): `β_R(λ) = 8π³ (n² − 1)² · (6 + 3p)/(6 − 7p) / (3 N λ⁴)`, λ in
/// metres. At 680/550/450 nm: ≈ 5.80e-6, 1.36e-5, 3.03e-5 m⁻¹.
pub fn rayleigh_total_scattering(lambda_m: f64) -> f64 {
    // Products, not `powi`: its results differ in the last bit between constant folding
    // and run time, and the coefficient should be the same number everywhere.
    let n2m1 = REFRACTIVE_INDEX * REFRACTIVE_INDEX - 1.0;
    let l2 = lambda_m * lambda_m;
    8.0 * (PI * PI * PI) * n2m1 * n2m1 * anisotropy_correction(DEPOLARISATION)
        / (3.0 * MOLECULAR_NUMBER_DENSITY * (l2 * l2))
}

/// Haze concentration factor from turbidity (Preetham et al. 1999 appendix, docs/CONVENTIONS.md
/// §6): `c = (0.6544 T − 0.6510) · 1e-16`.
pub fn mie_concentration(turbidity: f64) -> f64 {
    (0.6544 * turbidity - 0.6510) * 1e-16
}

/// Mie total scattering coefficient at sea level, m⁻¹ (Preetham et al. 1999 §5,
/// docs/CONVENTIONS.md §6): `β_M(λ) = 0.434 π c (2π/λ)^(v−2) K(λ) · 0.01^(v−3)`, v = 4
/// ([`JUNGE_EXPONENT`]), c from [`mie_concentration`], λ in metres. About 1.6e-4 m⁻¹ at
/// 550 nm for T = 3 (a meteorological range of ≈ 23 km).
pub fn mie_total_scattering(lambda_m: f64, turbidity: f64, k: f64) -> f64 {
    let v = JUNGE_EXPONENT;
    0.434
        * PI
        * mie_concentration(turbidity)
        * (TAU / lambda_m).powf(v - 2.0)
        * k
        * 0.01f64.powf(v - 3.0)
}

/// Rayleigh phase function, sr⁻¹, normalised over the sphere:
/// `P_R(ψ) = (1 + 0.9324 cos²ψ) / (4π (1 + 0.9324/3))`, ψ the scattering angle.
pub fn rayleigh_phase(cos_psi: f64) -> f64 {
    let a = RAYLEIGH_PHASE_COEFFICIENT;
    (1.0 + a * cos_psi * cos_psi) / (4.0 * PI * (1.0 + a / 3.0))
}

/// Henyey–Greenstein phase function, sr⁻¹, normalised over the sphere (Henyey &
/// Greenstein 1941): `P(ψ) = (1 − g²) / (4π (1 + g² − 2g cos ψ)^(3/2))`. With g =
/// [`MIE_HG_ASYMMETRY`] it stands in for the paper's tabulated Mie phase function.
pub fn henyey_greenstein_phase(cos_psi: f64, g: f64) -> f64 {
    let denom = 1.0 + g * g - 2.0 * g * cos_psi;
    (1.0 - g * g) / (4.0 * PI * denom * denom.sqrt())
}

/// `φ(x) = (1 − e^(−x))/x`, continuous through its limit `φ(0) = 1`: the series
/// `1 − x/2 + x²/6 − x³/24 + x⁴/120` for `|x| <` [`SERIES_BELOW`], else `−expm1(−x)/x`.
/// Never divides by (almost) zero.
pub fn optical_depth_factor(x: f64) -> f64 {
    if x.abs() < SERIES_BELOW {
        1.0 + x * (-0.5 + x * (1.0 / 6.0 + x * (-1.0 / 24.0 + x / 120.0)))
    } else {
        -(-x).exp_m1() / x
    }
}

/// Optical depth of one constituent along a straight path (Preetham et al. 1999 §5):
/// `τ = β e^(−α h₀) (1 − e^(−α s cos θ)) / (α cos θ)` for a path of length `s` (m) from
/// height `h₀` (m) along view zenith `cos θ`, with sea-level coefficient `β` (m⁻¹) and
/// inverse scale height `α` (m⁻¹). Evaluated as `β e^(−α h₀) s φ(α s cos θ)`
/// ([`optical_depth_factor`]), so horizontal paths (`cos θ = 0`) give the limit
/// `β e^(−α h₀) s` exactly and nearby paths tend to it continuously.
pub fn path_optical_depth(beta: f64, alpha: f64, h0: f64, s: f64, cos_theta: f64) -> f64 {
    beta * (-alpha * h0).exp() * s * optical_depth_factor(alpha * s * cos_theta)
}

/// The scattering constituents of the air for one turbidity: sea-level total scattering
/// coefficients per channel (m⁻¹) at [`WAVELENGTHS_M`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Atmosphere {
    turbidity: f64,
    rayleigh: [f64; 3],
    mie: [f64; 3],
}

impl Atmosphere {
    /// The atmosphere of turbidity T, checked against the sky model's domain
    /// (1.7 ≤ T ≤ 10; the same T as the sky, so both halves of the model agree).
    pub fn new(turbidity: f64) -> Result<Self, ParameterError> {
        if !(TURBIDITY_MIN..=TURBIDITY_MAX).contains(&turbidity) {
            return Err(ParameterError::new(
                Parameter::Turbidity,
                crate::error::shown_outside(turbidity, |t| {
                    (TURBIDITY_MIN..=TURBIDITY_MAX).contains(&t)
                }),
                TURBIDITY_RANGE,
                "aerial perspective uses the sky's turbidity, valid where the Preetham fit is",
            ));
        }
        Ok(Self::unchecked(turbidity))
    }

    /// The atmosphere of a sky (its turbidity).
    pub fn of_sky(sky: &dyn SkyModel) -> Self {
        Self::unchecked(sky.turbidity())
    }

    fn unchecked(turbidity: f64) -> Self {
        Self {
            turbidity,
            rayleigh: WAVELENGTHS_M.map(rayleigh_total_scattering),
            mie: std::array::from_fn(|c| {
                mie_total_scattering(WAVELENGTHS_M[c], turbidity, MIE_K[c])
            }),
        }
    }

    /// Turbidity T.
    pub fn turbidity(&self) -> f64 {
        self.turbidity
    }
    /// Sea-level β_R per channel, m⁻¹.
    pub fn rayleigh(&self) -> [f64; 3] {
        self.rayleigh
    }
    /// Sea-level β_M per channel, m⁻¹.
    pub fn mie(&self) -> [f64; 3] {
        self.mie
    }

    /// Total optical depth `Σᵢ τᵢ` per channel of the straight path from `eye` to `point`
    /// (metres, glTF frame; y is height above sea level).
    pub fn optical_depth(&self, eye: [f64; 3], point: [f64; 3]) -> [f64; 3] {
        let v = DVec3::from(point) - DVec3::from(eye);
        let s = v.length();
        let h0 = eye[1];
        let (ar, am) = (1.0 / MOLECULE_SCALE_HEIGHT_M, 1.0 / HAZE_SCALE_HEIGHT_M);
        // s·cos θ = Δy exactly: no division by s, no cos θ rounding.
        let (kr, km) = (
            (-ar * h0).exp() * s * optical_depth_factor(ar * v.y),
            (-am * h0).exp() * s * optical_depth_factor(am * v.y),
        );
        std::array::from_fn(|c| self.rayleigh[c] * kr + self.mie[c] * km)
    }

    /// Transmittance `F_ex = e^(−Σ τᵢ)` per channel from `eye` to `point`.
    pub fn transmittance(&self, eye: [f64; 3], point: [f64; 3]) -> [f64; 3] {
        self.optical_depth(eye, point).map(|t| (-t).exp())
    }
}

/// Solid angle of the sun's disc, sr (docs/CONVENTIONS.md §6; angular radius ≈ 0.266°).
pub const SUN_SOLID_ANGLE_SR: f64 = 6.74e-5;
/// Mean luminance of the sun's disc outside the atmosphere, kcd/m² (1.9e9 cd/m²).
///
/// Source: the luminous solar constant used in daylighting, E_sc ≈ 128 klx (e.g. the
/// IES Lighting Handbook's extraterrestrial solar illuminance), over the disc's solid
/// angle: 128 klx / 6.74e-5 sr = 1.90e9 cd/m²; measured directly, "Luminance of the Sun",
/// J. Opt. Soc. Am. 45(6), 483–488 (1955) gives a mean disc luminance of
/// 1.93e9 cd/m² extrapolated to zero air mass.
pub const SUN_LUMINANCE_KCD: f64 = 1.9e6;
/// Colour temperature taken for the sun outside the atmosphere, K (the IAU 2015 nominal
/// effective temperature 5772 K; the extraterrestrial spectrum is close to it in colour).
pub const SUN_COLOUR_TEMPERATURE_K: f64 = 5772.0;
/// Ångström wavelength exponent α (Preetham et al. 1999 appendix, docs/CONVENTIONS.md §6).
pub const ANGSTROM_ALPHA: f64 = 1.3;

/// Relative optical air mass toward the sun (Kasten 1966, as Preetham et al. 1999 use
/// it; docs/CONVENTIONS.md §6): `m = 1 / (cos θs + 0.15 (93.885° − θs)^(−1.253))`, θs in
/// degrees inside the bracket. m ≈ 1 at the zenith, ≈ 2 at 60°, ≈ 36.5 on the horizon.
pub fn relative_optical_mass(sun_zenith: f64) -> f64 {
    let deg = sun_zenith.to_degrees();
    1.0 / (sun_zenith.cos().max(0.0) + 0.15 * (93.885 - deg).powf(-1.253))
}

/// Ångström turbidity coefficient from the sky's turbidity (Preetham et al. 1999
/// appendix): `β = 0.04608 T − 0.04586`.
pub fn angstrom_beta(turbidity: f64) -> f64 {
    0.04608 * turbidity - 0.04586
}

/// Vertical Rayleigh optical depth of the whole atmosphere (Leckner 1978, the fit the
/// paper's sun transmittance uses): `τ_R(λ) = 0.008735 λ^(−4.08)`, λ in µm.
pub fn rayleigh_vertical_optical_depth(lambda_m: f64) -> f64 {
    0.008735 * (lambda_m * 1e6).powf(-4.08)
}

/// Vertical aerosol optical depth (Ångström 1929, as in the paper's appendix):
/// `τ_a(λ) = β λ^(−α)`, λ in µm, β from [`angstrom_beta`], α = [`ANGSTROM_ALPHA`].
pub fn aerosol_vertical_optical_depth(lambda_m: f64, turbidity: f64) -> f64 {
    angstrom_beta(turbidity) * (lambda_m * 1e6).powf(-ANGSTROM_ALPHA)
}

/// Transmittance of direct sunlight per channel at [`WAVELENGTHS_M`]:
/// `exp(−m (τ_R(λ) + τ_a(λ)))` with the Kasten air mass m. Rayleigh and aerosol only: the
/// paper's ozone, water-vapour and mixed-gas absorption bands are left out (a few per
/// cent in the visible, most of it ozone's in the red near the horizon).
pub fn sun_transmittance(turbidity: f64, sun_zenith: f64) -> [f64; 3] {
    let m = relative_optical_mass(sun_zenith);
    WAVELENGTHS_M.map(|l| {
        (-m * (rayleigh_vertical_optical_depth(l) + aerosol_vertical_optical_depth(l, turbidity)))
            .exp()
    })
}

/// CIE 1931 chromaticity of a blackbody (the Planckian locus) for 4000 K ≤ T ≤ 25000 K,
/// by the cubic-spline fit of Kim et al. 2002 (US patent 7,024,034):
/// `x = −3.0258469e9/T³ + 2.1070379e6/T² + 0.2226347e3/T + 0.240390`,
/// `y = 3.0817580x³ − 5.87338670x² + 3.75112997x − 0.37001483`.
pub fn planckian_chromaticity(temperature_k: f64) -> (f64, f64) {
    let t = temperature_k;
    let x = -3.0258469e9 / (t * t * t) + 2.1070379e6 / (t * t) + 0.2226347e3 / t + 0.240390;
    let y = ((3.0817580 * x - 5.87338670) * x + 3.75112997) * x - 0.37001483;
    (x, y)
}

/// The sun's disc outside the atmosphere as linear sRGB radiance, kcd/m²: luminance
/// [`SUN_LUMINANCE_KCD`] at the chromaticity of a [`SUN_COLOUR_TEMPERATURE_K`] blackbody.
pub fn extraterrestrial_sun_radiance() -> [f64; 3] {
    let (x, y) = planckian_chromaticity(SUN_COLOUR_TEMPERATURE_K);
    xyz_to_linear_srgb(xyy_to_xyz(Yxy {
        luminance: SUN_LUMINANCE_KCD,
        x,
        y,
    }))
}

/// The Preetham sky's radiance toward a unit direction as linear sRGB (kcd/m², no tone
/// map): Yxy → XYZ → linear sRGB, unclamped. Directions below the horizon take the
/// model's horizon limit of the gradation term.
pub fn sky_radiance(sky: &dyn SkyModel, view: [f64; 3]) -> [f64; 3] {
    xyz_to_linear_srgb(sky.xyz(view))
}

/// The view direction clamped to the horizon: `d` itself when `d_y ≥ 0`, else
/// `(d_x, 0, d_z) / |(d_x, d_z)|`; straight down (no azimuth) gives north `(0, 0, −1)`.
pub fn horizon_clamped(d: [f64; 3]) -> [f64; 3] {
    if d[1] >= 0.0 {
        return d;
    }
    let h = d[0].hypot(d[2]);
    if h > 1e-300 {
        [d[0] / h, 0.0, d[2] / h]
    } else {
        [0.0, 0.0, -1.0]
    }
}

/// Rows (in `cos θ`) and columns (in azimuth) of the midpoint rule for the sky's
/// horizontal irradiance: 64 × 128 directions.
pub const SKY_IRRADIANCE_GRID: (u32, u32) = (64, 128);

/// Irradiance on a horizontal plane from a radiance field over the upper hemisphere,
/// `E = ∫ L(ω) cos θ dω = ∫₀^{2π} ∫₀¹ L(μ, φ) μ dμ dφ`, by the midpoint rule on a
/// `rows × columns` grid in (μ = cos θ, φ). Exact for radiance linear in μ and
/// independent of φ (a uniform sky of radiance L gives πL).
pub fn hemisphere_irradiance(
    radiance: impl Fn([f64; 3]) -> [f64; 3],
    rows: u32,
    columns: u32,
) -> [f64; 3] {
    let (dmu, dphi) = (1.0 / rows as f64, TAU / columns as f64);
    let mut e = [0.0; 3];
    for i in 0..rows {
        let mu = (i as f64 + 0.5) * dmu;
        let sin_t = (1.0 - mu * mu).sqrt();
        let mut ring = [0.0; 3];
        for j in 0..columns {
            let (sp, cp) = ((j as f64 + 0.5) * dphi).sin_cos();
            let l = radiance([sin_t * sp, mu, -sin_t * cp]);
            for c in 0..3 {
                ring[c] += l[c];
            }
        }
        for c in 0..3 {
            e[c] += ring[c] * mu * dmu * dphi;
        }
    }
    e
}

/// The light falling on the terrain from one sky, computed once per sky.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Daylight {
    sun_direction: [f64; 3],
    sun_irradiance: [f64; 3],
    sky_irradiance: [f64; 3],
}

impl Daylight {
    /// Sun and sky illuminance for `sky`: `E_sun = L_sun,ext · Ω_sun · T_sun` per channel
    /// at normal incidence ([`extraterrestrial_sun_radiance`], [`SUN_SOLID_ANGLE_SR`],
    /// [`sun_transmittance`]) and `E_sky` on a horizontal plane
    /// ([`hemisphere_irradiance`] of [`sky_radiance`] on [`SKY_IRRADIANCE_GRID`]), klx.
    pub fn new(sky: &dyn SkyModel) -> Self {
        let ext = extraterrestrial_sun_radiance();
        let t = sun_transmittance(sky.turbidity(), sky.sun().zenith);
        let (rows, columns) = SKY_IRRADIANCE_GRID;
        Self {
            sun_direction: sky.sun().direction(),
            sun_irradiance: std::array::from_fn(|c| ext[c] * SUN_SOLID_ANGLE_SR * t[c]),
            sky_irradiance: hemisphere_irradiance(|d| sky_radiance(sky, d), rows, columns),
        }
    }

    /// Unit vector toward the sun.
    pub fn sun_direction(&self) -> [f64; 3] {
        self.sun_direction
    }
    /// Direct sunlight at normal incidence after the atmosphere, linear RGB, klx.
    pub fn sun_irradiance(&self) -> [f64; 3] {
        self.sun_irradiance
    }
    /// Sky light on a horizontal plane, linear RGB, klx.
    pub fn sky_irradiance(&self) -> [f64; 3] {
        self.sky_irradiance
    }

    /// Lit albedo `L₀ = ρ/π (E_sun max(0, n·ŝ) + E_sky (1 + n_y)/2)`, kcd/m² per channel,
    /// for albedo ρ (linear RGB) and unit normal n.
    pub fn lit_albedo(&self, albedo: [f64; 3], normal: [f64; 3]) -> [f64; 3] {
        let cos_sun = DVec3::from(normal).dot(self.sun_direction.into()).max(0.0);
        let sky_view = 0.5 * (1.0 + normal[1]);
        std::array::from_fn(|c| {
            albedo[c] / PI * (self.sun_irradiance[c] * cos_sun + self.sky_irradiance[c] * sky_view)
        })
    }
}

/// Extinction and in-scattering of one path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathScattering {
    /// `F_ex` per channel, in (0, 1].
    pub transmittance: [f64; 3],
    /// `L_in` per channel, kcd/m².
    pub in_scattering: [f64; 3],
}

/// Aerial perspective for one sky: its atmosphere (same turbidity) and its radiance.
#[derive(Debug, Clone, Copy)]
pub struct AerialPerspective<'a> {
    sky: &'a dyn SkyModel,
    atmosphere: Atmosphere,
}

impl<'a> AerialPerspective<'a> {
    /// Aerial perspective under `sky` (the atmosphere takes the sky's turbidity).
    pub fn new(sky: &'a dyn SkyModel) -> Self {
        Self {
            sky,
            atmosphere: Atmosphere::of_sky(sky),
        }
    }

    /// The atmosphere.
    pub fn atmosphere(&self) -> &Atmosphere {
        &self.atmosphere
    }

    /// `F_ex` and `L_in = L_sky(d_h)(1 − F_ex)` of the path from `eye` to `point`.
    /// At zero distance `F_ex = 1` and `L_in = 0` exactly.
    pub fn path(&self, eye: [f64; 3], point: [f64; 3]) -> PathScattering {
        let v = DVec3::from(point) - DVec3::from(eye);
        let s = v.length();
        if s == 0.0 {
            return PathScattering {
                transmittance: [1.0; 3],
                in_scattering: [0.0; 3],
            };
        }
        let tau = self.atmosphere.optical_depth(eye, point);
        let sky = sky_radiance(self.sky, horizon_clamped((v / s).to_array()));
        PathScattering {
            transmittance: tau.map(|t| (-t).exp()),
            // 1 − e^(−τ) without cancellation for small τ.
            in_scattering: std::array::from_fn(|c| sky[c] * -(-tau[c]).exp_m1()),
        }
    }

    /// `L = L₀ F_ex + L_in` per channel (kcd/m²) for a surface of radiance `l0` at `point`.
    pub fn apply(&self, eye: [f64; 3], point: [f64; 3], l0: [f64; 3]) -> [f64; 3] {
        let p = self.path(eye, point);
        std::array::from_fn(|c| l0[c] * p.transmittance[c] + p.in_scattering[c])
    }
}

/// The alternative constant-density closed form with explicit phase functions, sun
/// light only (the single-scattering form of Hoffman & Preetham 2002, "Rendering Outdoor
/// Light Scattering in Real Time", after Preetham et al. 1999 §5):
/// `L_in = (β_R P_R(ψ) + β_M P_M(ψ)) / (β_R + β_M) · E_sun · (1 − F_ex)`, ψ the angle
/// between the view direction and the sun, β at the eye's height, P_R [`rayleigh_phase`],
/// P_M [`henyey_greenstein_phase`] with g = [`MIE_HG_ASYMMETRY`].
///
/// Not used by [`bake_terrain_colours`]: it leaves out skylight and multiple scattering,
/// so its far limit is not the dome's horizon (provided for comparison).
pub fn single_scattering_sun(
    atmosphere: &Atmosphere,
    daylight: &Daylight,
    eye: [f64; 3],
    point: [f64; 3],
) -> [f64; 3] {
    let v = DVec3::from(point) - DVec3::from(eye);
    let s = v.length();
    if s == 0.0 {
        return [0.0; 3];
    }
    let cos_psi = (v.dot(daylight.sun_direction().into()) / s).clamp(-1.0, 1.0);
    let (pr, pm) = (
        rayleigh_phase(cos_psi),
        henyey_greenstein_phase(cos_psi, MIE_HG_ASYMMETRY),
    );
    let (dr, dm) = (
        (-eye[1] / MOLECULE_SCALE_HEIGHT_M).exp(),
        (-eye[1] / HAZE_SCALE_HEIGHT_M).exp(),
    );
    let tau = atmosphere.optical_depth(eye, point);
    let e = daylight.sun_irradiance();
    std::array::from_fn(|c| {
        let (br, bm) = (atmosphere.rayleigh()[c] * dr, atmosphere.mie()[c] * dm);
        (br * pr + bm * pm) / (br + bm) * e[c] * -(-tau[c]).exp_m1()
    })
}

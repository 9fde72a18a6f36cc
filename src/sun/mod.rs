//! The sun as seen from the ground: spectral direct-beam transmittance of a clear
//! atmosphere, the direct normal illuminance and colour it leaves, and the solar disc.
//!
//! Physics after Preetham et al. 1999 ("A Practical Analytic Model for Daylight",
//! SIGGRAPH 1999), appendix "sun", which follows Iqbal 1983 and Leckner 1978
//! (CONVENTIONS.md §6, §8):
//! - [`transmittance`]: `τ(λ)` of Rayleigh, aerosol (Ångström), ozone, mixed gases and
//!   water vapour along Kasten's 1966 relative optical air mass; the [`Transmittance`]
//!   trait is the seam for other models;
//! - [`spectrum`] and [`data`]: the ASTM E490-00a extraterrestrial spectrum (1366.1 W/m²)
//!   and the absorption tables;
//! - [`light`]: [`sun_light`] integrates `E₀(λ) τ(λ)` with the CIE 1931 2° CMFs into the
//!   direct normal illuminance (lux), its XYZ, its linear Rec. 709 colour and the
//!   disc's mean luminance (kcd/m²);
//! - [`disc`]: angular radius 16′, solid angle, Eddington limb darkening, and the
//!   antialiased coverage of a texel for drawing the disc.
//!
//! Depends on [`crate::colour`], [`crate::error`] and [`crate::sky`] (the seam, for
//! [`SkySun`]: a sky's sun direction and turbidity).
//!
//! ```
//! use domegen::sun::{sun_light, Preetham1999Transmittance};
//! let t = Preetham1999Transmittance::new(3.0, 30f64.to_radians())?;
//! let light = sun_light(&t);
//! assert!(light.direct_normal_illuminance_lux > 80_000.0);
//! # Ok::<(), domegen::ParameterError>(())
//! ```

pub mod data;
pub mod disc;
pub mod light;
pub(crate) mod sky_sun;
pub mod spectrum;
pub mod transmittance;

pub use disc::{
    disc_coverage, disc_solid_angle_sr, disc_texel, limb_darkening, DiscTexel,
    SUN_ANGULAR_RADIUS_RAD,
};
pub use light::{direct_normal_spectral_irradiance, sun_light, SunLight};
pub use sky_sun::SkySun;
pub use transmittance::{Preetham1999Transmittance, Transmittance};

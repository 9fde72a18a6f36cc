//! Positions and photometric inputs of the night sky's lights: the stars of the Yale
//! Bright Star Catalogue and the Moon, as the observer sees them.
//!
//! "Meeus" is J. Meeus, *Astronomical Algorithms*, 2nd ed. (Willmann-Bell, 1998);
//! equation numbers are the book's. Everything is evaluated in f64.
//!
//! - [`Instant`] (`instant.rs`): UT1 and TT (ΔT from [`crate::solar::delta_t_estimate`]
//!   or given), the supported years [`YEAR_RANGE`], mean obliquity (Meeus eq. 22.2),
//!   nutation (the four-term IAU 1980 truncation of Meeus ch. 22: 0.5″ in Δψ, 0.1″ in
//!   Δε) and apparent sidereal time (Meeus eq. 12.4 plus the equation of the equinoxes);
//! - [`stars`] (`catalogue.rs`): BSC5, 9096 stars, J2000 place, great-circle proper
//!   motion, V and B−V (`data/bsc5.csv`, provenance in `data/README.md`);
//! - [`apparent_place`] (`apparent.rs`): proper motion, IAU 1976 precession (Lieske et
//!   al. 1977, Meeus eq. 21.2 and 21.4), nutation (eq. 23.1) and annual aberration
//!   (eq. 23.3); stellar parallax and light deflection are left out;
//! - [`horizontal`] (`horizon.rs`): hour angle, altitude and compass azimuth (Meeus
//!   eq. 13.5–13.6), refraction by [`crate::solar::refraction_deg`] (the SPA's
//!   equation 42, the Sun's own);
//! - [`moon()`] (`moon.rs`): the `astro` crate's Meeus ch. 47 series (ELP-2000/82
//!   truncated), topocentric parallax (Meeus ch. 40), distance, angular diameter, phase
//!   angle, illuminated fraction and bright-limb angle (Meeus ch. 48);
//! - `photometry.rs`: star illuminance from V, effective temperature from B−V
//!   (Ballesteros 2012), the Moon's illuminance (Krisciunas & Schaefer 1991).
//!
//! Precision, measured against Skyfield 1.55 with JPL DE421 and the IAU 2000A/2006
//! chain at three places (equator, 60° N, 70° S) and four dates (1950, 2000, 2026,
//! 2050) with Skyfield's ΔT (`tests/models/celestial.rs`): 20 bright stars within
//! 0.00015° (0.5″) in altitude and azimuth·cos(altitude); the Moon within 0.0012° (4″),
//! its illuminated fraction within 0.0001, its bright-limb angle within 0.005° and its
//! distance within 0.008 %. Refraction (the SPA's equation 42, a Saemundsson-type
//! formula) differs from Skyfield's Bennett formula by at most 0.0011° above the horizon
//! at 1010 hPa and 10 °C; below −0.83337° it is off, where Skyfield's still applies to
//! −1°. The error grows away from J2000 with the truncated series (Meeus quotes 10″ for
//! the Moon's longitude over a few millennia); [`Instant::new`] refuses years outside
//! [`YEAR_RANGE`] (1583 to 3000). Conventions follow `crate::solar`: degrees, longitude
//! east positive, compass azimuth from north toward east, civil time read as UT1.

mod apparent;
mod catalogue;
mod horizon;
mod instant;
mod moon;
mod photometry;

pub use apparent::{apparent_place, Equatorial};
pub use catalogue::{star_by_hr, stars, CatalogueStar};
pub use horizon::{horizontal, Horizontal};
pub use instant::{Instant, YEAR_RANGE};
pub use moon::{moon, MoonPosition};
pub use photometry::{
    effective_temperature_k, moon_illuminance_lux, moon_magnitude, star_illuminance_lux,
    LUX_ZERO_POINT_MAG, MEAN_MOON_DISTANCE_KM,
};

use crate::solar::Observer;

/// A catalogue star's place on the observer's sky at `instant`:
/// [`apparent_place`] then [`horizontal`].
pub fn star_position(star: &CatalogueStar, instant: &Instant, observer: &Observer) -> Horizontal {
    horizontal(&apparent_place(star, instant), instant, observer)
}

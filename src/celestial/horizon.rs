//! Equatorial place of date → the observer's horizon: hour angle, altitude, compass
//! azimuth, the topocentric shift of a near body, and refraction from `solar`.

use super::apparent::Equatorial;
use super::instant::Instant;
use crate::frame::SkyAngles;
use crate::solar::{refraction_deg, Observer};

/// Equatorial Earth radius a = 6378.14 km and polar-to-equatorial ratio b/a = 0.99664719
/// (Meeus ch. 11, the IAU 1976 ellipsoid).
pub(crate) const EARTH_RADIUS_KM: f64 = 6378.14;
const B_OVER_A: f64 = 0.996_647_19;

/// Where a body is seen on the observer's sky. Angles in degrees.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Horizontal {
    /// Geometric (unrefracted) altitude above the horizon, degrees.
    pub altitude_deg: f64,
    /// Altitude with [`crate::solar::refraction_deg`] added (the SPA's equation 42 at the
    /// observer's pressure and temperature; none below −0.83337° or at zero pressure).
    pub altitude_refracted_deg: f64,
    /// Compass azimuth, degrees from north toward east, [0, 360).
    pub azimuth_deg: f64,
}

impl Horizontal {
    /// The refracted direction as sky angles (zenith angle, compass azimuth; radians).
    pub fn angles(&self) -> SkyAngles {
        SkyAngles::from_degrees(90.0 - self.altitude_refracted_deg, self.azimuth_deg)
    }

    /// The refracted direction as a unit vector in the glTF frame (+Y up, north −Z,
    /// east +X; `crate::frame`).
    pub fn direction(&self) -> [f64; 3] {
        self.angles().direction()
    }
}

/// The observer's geocentric place: (ρ sin φ′, ρ cos φ′) in Earth radii (Meeus ch. 11,
/// u = atan((b/a) tan φ), ρ sin φ′ = (b/a) sin u + (H/6378140) sin φ,
/// ρ cos φ′ = cos u + (H/6378140) cos φ).
pub(crate) fn geocentric_observer(observer: &Observer) -> (f64, f64) {
    let phi = observer.latitude_deg().to_radians();
    let u = (B_OVER_A * phi.tan()).atan();
    let h = observer.elevation_m() / (EARTH_RADIUS_KM * 1000.0);
    let u = if phi.cos().abs() < 1e-15 { phi } else { u };
    (B_OVER_A * u.sin() + h * phi.sin(), u.cos() + h * phi.cos())
}

/// Local hour angle H = θ0 + λ − α in degrees, λ east positive (Meeus ch. 13, p. 92,
/// where λ is counted west positive and H = θ0 − L − α).
pub(crate) fn hour_angle_deg(ra_deg: f64, instant: &Instant, observer: &Observer) -> f64 {
    instant.apparent_sidereal_deg() + observer.longitude_deg() - ra_deg
}

/// Altitude and compass azimuth (degrees) of hour angle `h` and declination `dec`
/// (radians) at latitude `phi` (radians): Meeus eq. 13.5–13.6 written as the east,
/// north and up components of the unit vector, A_compass = atan2(east, north) =
/// Meeus's A (from the south) + 180°.
pub(crate) fn altaz(h: f64, dec: f64, phi: f64) -> (f64, f64) {
    let (sh, ch) = h.sin_cos();
    let (sd, cd) = dec.sin_cos();
    let (sp, cp) = phi.sin_cos();
    let east = -cd * sh;
    let north = sd * cp - cd * ch * sp;
    let up = sd * sp + cd * ch * cp;
    let alt = up.atan2(east.hypot(north)).to_degrees();
    let az = east.atan2(north).to_degrees().rem_euclid(360.0);
    (alt, if az >= 360.0 { 0.0 } else { az })
}

/// A distant body's (a star's: no parallax) place on the observer's sky.
pub fn horizontal(place: &Equatorial, instant: &Instant, observer: &Observer) -> Horizontal {
    let h = hour_angle_deg(place.ra_deg, instant, observer).to_radians();
    let (alt, az) = altaz(
        h,
        place.dec_deg.to_radians(),
        observer.latitude_deg().to_radians(),
    );
    refracted(alt, az, observer)
}

/// [`Horizontal`] from a geometric altitude and azimuth, refraction from `solar`.
pub(crate) fn refracted(alt: f64, az: f64, observer: &Observer) -> Horizontal {
    Horizontal {
        altitude_deg: alt,
        altitude_refracted_deg: (alt + refraction_deg(alt, observer)).min(90.0),
        azimuth_deg: az,
    }
}

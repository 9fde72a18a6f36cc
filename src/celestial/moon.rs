//! The Moon: geocentric place from the `astro` crate (Meeus ch. 47, the truncated
//! ELP-2000/82), then apparent equatorial place, topocentric parallax, the horizon,
//! distance, angular size, phase and bright limb (Meeus, *Astronomical Algorithms*,
//! 2nd ed., ch. 13, 40, 47, 48, 55).

use super::horizon::{
    altaz, geocentric_observer, hour_angle_deg, refracted, Horizontal, EARTH_RADIUS_KM,
};
use super::instant::Instant;
use crate::error::ParameterError;
use crate::solar::{geocentric, Observer};

/// The Moon's mean radius over the Earth's equatorial radius, k = 0.272481 (Meeus
/// ch. 55, the IAU value used for eclipses).
const MOON_K: f64 = 0.272_481;

/// One astronomical unit, km (IAU 2012).
const AU_KM: f64 = 149_597_870.7;

/// The Moon as the observer sees it at an instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MoonPosition {
    /// Topocentric place on the sky (parallax included), refraction from `solar`.
    pub horizontal: Horizontal,
    /// Apparent geocentric right ascension, degrees in [0, 360).
    pub geocentric_ra_deg: f64,
    /// Apparent geocentric declination, degrees.
    pub geocentric_dec_deg: f64,
    /// Distance between the centres of the Earth and the Moon, km (Meeus ch. 47).
    pub geocentric_distance_km: f64,
    /// Distance from the observer to the Moon's centre, km.
    pub topocentric_distance_km: f64,
    /// Apparent angular diameter seen by the observer, degrees: 2 asin(k a / Δ′).
    pub angular_diameter_deg: f64,
    /// Phase angle i, degrees in [0, 180]: Sun–Moon–Earth angle (Meeus eq. 48.3).
    pub phase_angle_deg: f64,
    /// Illuminated fraction k = (1 + cos i)/2 of the disc (Meeus eq. 48.1).
    pub illuminated_fraction: f64,
    /// Position angle χ of the midpoint of the bright limb, degrees in [0, 360),
    /// counted from the north point of the disc toward the east (Meeus eq. 48.5).
    pub bright_limb_angle_deg: f64,
}

/// The Moon seen by `observer` at `instant`.
///
/// Method: geocentric ecliptic longitude, latitude (mean equinox of date) and distance
/// from `astro::lunar::geocent_ecl_pos` (Meeus ch. 47: 60 + 60 terms of ELP-2000/82,
/// about 10″ in longitude and 4″ in latitude); apparent longitude λ + Δψ (Meeus ch. 47,
/// p. 343); to α, δ with the true obliquity (Meeus eq. 13.3–13.4); topocentric α′, δ′
/// (Meeus eq. 40.2–40.3, sin π = a/Δ); altitude and azimuth (Meeus eq. 13.5–13.6);
/// refraction as for the Sun. The Sun's apparent α0, δ0 and distance R come from the SPA
/// ([`crate::solar::geocentric`]); elongation, phase angle, fraction and bright limb
/// from Meeus eq. 48.2, 48.3, 48.1 and 48.5 (geocentric). Errors: those of
/// [`crate::solar::geocentric`] for the instant's ΔT.
pub fn moon(instant: &Instant, observer: &Observer) -> Result<MoonPosition, ParameterError> {
    let (ecl, distance_km) = astro::lunar::geocent_ecl_pos(instant.julian_ephemeris_day());
    let lambda = ecl.long + instant.nutation_longitude_deg().to_radians();
    let beta = ecl.lat;
    let eps = instant.true_obliquity_deg().to_radians();
    // Meeus eq. 13.3 and 13.4.
    let ra = (lambda.sin() * eps.cos() - beta.tan() * eps.sin()).atan2(lambda.cos());
    let dec = (beta.sin() * eps.cos() + beta.cos() * eps.sin() * lambda.sin())
        .clamp(-1.0, 1.0)
        .asin();

    // Meeus eq. 40.2–40.3: topocentric α′, δ′ and H′ with sin π = a/Δ (ch. 47, p. 337).
    let (rho_sin, rho_cos) = geocentric_observer(observer);
    let sin_pi = EARTH_RADIUS_KM / distance_km;
    let h = hour_angle_deg(ra.to_degrees(), instant, observer).to_radians();
    let (sh, ch) = h.sin_cos();
    let denom = dec.cos() - rho_cos * sin_pi * ch;
    let d_ra = (-rho_cos * sin_pi * sh).atan2(denom);
    let dec_topo = ((dec.sin() - rho_sin * sin_pi) * d_ra.cos()).atan2(denom);
    let h_topo = h - d_ra;
    let (alt, az) = altaz(h_topo, dec_topo, observer.latitude_deg().to_radians());

    // Observer-to-Moon distance from the same geometry: the Moon and the observer as
    // vectors in the equatorial frame of date (x toward the meridian's hour angle 0).
    let moon_vec = [dec.cos() * ch, -dec.cos() * sh, dec.sin()];
    let obs = [
        rho_cos * EARTH_RADIUS_KM / distance_km,
        0.0,
        rho_sin * EARTH_RADIUS_KM / distance_km,
    ];
    let topo_km = distance_km
        * ((moon_vec[0] - obs[0]).powi(2)
            + (moon_vec[1] - obs[1]).powi(2)
            + (moon_vec[2] - obs[2]).powi(2))
        .sqrt();

    let sun = geocentric(instant.time(), instant.delta_t_s())?;
    let (ra0, dec0) = (
        sun.right_ascension_deg.to_radians(),
        sun.declination_deg.to_radians(),
    );
    let sun_km = sun.earth_sun_distance_au * AU_KM;
    // Meeus eq. 48.2: geocentric elongation ψ; eq. 48.3: phase angle i. (Computed here:
    // `astro::lunar::illum_frac_frm_eq_coords` takes the arccosine of the separation
    // `EqPoint::anglr_sepr` already returns as an angle.)
    let cos_psi = dec0.sin() * dec.sin() + dec0.cos() * dec.cos() * (ra0 - ra).cos();
    let psi = cos_psi.clamp(-1.0, 1.0).acos();
    let i = (sun_km * psi.sin()).atan2(distance_km - sun_km * psi.cos());
    // Meeus eq. 48.5.
    let chi = (dec0.cos() * (ra0 - ra).sin())
        .atan2(dec0.sin() * dec.cos() - dec0.cos() * dec.sin() * (ra0 - ra).cos());

    Ok(MoonPosition {
        horizontal: refracted(alt, az, observer),
        geocentric_ra_deg: ra.to_degrees().rem_euclid(360.0),
        geocentric_dec_deg: dec.to_degrees(),
        geocentric_distance_km: distance_km,
        topocentric_distance_km: topo_km,
        angular_diameter_deg: 2.0 * (MOON_K * EARTH_RADIUS_KM / topo_km).asin().to_degrees(),
        phase_angle_deg: i.to_degrees(),
        illuminated_fraction: (1.0 + i.cos()) / 2.0,
        bright_limb_angle_deg: chi.to_degrees().rem_euclid(360.0),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solar::UtcDateTime;

    /// Meeus example 47.a: 1992 April 12, 0h TD: λ = 133.162655°, β = −3.229126°,
    /// Δ = 368409.7 km; apparent α = 134.688470°, δ = +13.768368°.
    #[test]
    fn astro_matches_meeus_example_47a() {
        let (ecl, d) = astro::lunar::geocent_ecl_pos(2_448_724.5);
        assert!((ecl.long.to_degrees().rem_euclid(360.0) - 133.162_655).abs() < 1e-5);
        assert!((ecl.lat.to_degrees() + 3.229_126).abs() < 1e-5);
        assert!((d - 368_409.7).abs() < 0.1, "{d}");
        let time = UtcDateTime::new(1992, 4, 12, 0, 0, 0.0).unwrap();
        let m = moon(
            &Instant::new(&time, 0.0).unwrap(),
            &Observer::new(0.0, 0.0, 0.0, 0.0, 10.0).unwrap(),
        )
        .unwrap();
        // The 0.5″ nutation truncation: within 1″.
        assert!(
            (m.geocentric_ra_deg - 134.688_470).abs() * 3600.0 < 1.0,
            "{}",
            m.geocentric_ra_deg
        );
        assert!(
            (m.geocentric_dec_deg - 13.768_368).abs() * 3600.0 < 1.0,
            "{}",
            m.geocentric_dec_deg
        );
        // Meeus example 48.a (the same instant): k = 0.6786, χ = 285.0°.
        assert!(
            (m.illuminated_fraction - 0.6786).abs() < 0.001,
            "{}",
            m.illuminated_fraction
        );
        assert!(
            (m.bright_limb_angle_deg - 285.0).abs() < 0.2,
            "{}",
            m.bright_limb_angle_deg
        );
    }
}

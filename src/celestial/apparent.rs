//! A catalogue star's apparent place at an instant: proper motion, precession,
//! nutation and annual aberration (Meeus, *Astronomical Algorithms*, 2nd ed., ch. 21–23).

use super::catalogue::CatalogueStar;
use super::instant::{Instant, J2000};

/// Equatorial coordinates, degrees: right ascension in [0, 360), declination.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Equatorial {
    /// Right ascension α, degrees in [0, 360).
    pub ra_deg: f64,
    /// Declination δ, degrees.
    pub dec_deg: f64,
}

/// Annual aberration constant κ = 20.49552″ (Meeus ch. 23).
const KAPPA_DEG: f64 = 20.495_52 / 3600.0;

/// The apparent place of `star` at `instant` (true equator and equinox of date).
///
/// 1. Proper motion to the date, linear in α and δ (Meeus ch. 21, p. 137), with
///    μα = (μα cos δ)/cos δ0 and the epoch J2000.0 in Julian years of TT;
/// 2. precession J2000.0 → date by the IAU 1976 angles ζ, z, θ (Lieske et al. 1977;
///    Meeus eq. 21.2 and the rigorous eq. 21.4);
/// 3. nutation in α and δ (Meeus eq. 23.1) with the 0.5″ truncated series;
/// 4. annual aberration (Meeus eq. 23.3, κ = 20.49552″, with the eccentricity term),
///    the Sun's true longitude from Meeus eq. 25.2–25.4.
///
/// Parallax, light deflection and the E-terms are left out (each below 1″ for these
/// stars). Against Skyfield's IAU 2000A/2006 chain the result agrees to well under 1″
/// for 1950–2050 (`tests/models/celestial.rs`).
pub fn apparent_place(star: &CatalogueStar, instant: &Instant) -> Equatorial {
    let t = instant.centuries_tt();
    let years = (instant.julian_ephemeris_day() - J2000) / 365.25;
    let dec0 = star.dec_deg + star.pm_dec_arcsec_yr * years / 3600.0;
    let cos_dec_epoch = star.dec_deg.to_radians().cos().max(1e-9);
    let ra0 = star.ra_deg + star.pm_ra_cosdec_arcsec_yr / cos_dec_epoch * years / 3600.0;
    let (ra, dec) = precess_from_j2000(ra0.to_radians(), dec0.to_radians(), t);
    let (d_ra_n, d_dec_n) = nutation_in_equatorial(ra, dec, instant);
    let (d_ra_a, d_dec_a) = aberration(ra, dec, instant);
    let ra = ra.to_degrees() + d_ra_n + d_ra_a;
    let dec = dec.to_degrees() + d_dec_n + d_dec_a;
    Equatorial {
        ra_deg: ra.rem_euclid(360.0),
        dec_deg: dec.clamp(-90.0, 90.0),
    }
}

/// Precession from J2000.0 to `t` Julian centuries (TT) later, radians in and out:
/// Meeus eq. 21.2 (ζ = 2306.2181″t + 0.30188″t² + 0.017998″t³,
/// z = 2306.2181″t + 1.09468″t² + 0.018203″t³, θ = 2004.3109″t − 0.42665″t² − 0.041833″t³)
/// and eq. 21.4 (A, B, C; α = atan2(A, B) + z, δ = asin C).
pub(crate) fn precess_from_j2000(ra: f64, dec: f64, t: f64) -> (f64, f64) {
    let arcsec = |x: f64| (x / 3600.0).to_radians();
    let zeta = arcsec(2306.2181 * t + 0.301_88 * t * t + 0.017_998 * t * t * t);
    let z = arcsec(2306.2181 * t + 1.094_68 * t * t + 0.018_203 * t * t * t);
    let theta = arcsec(2004.3109 * t - 0.426_65 * t * t - 0.041_833 * t * t * t);
    let (sd, cd) = dec.sin_cos();
    let (sa, ca) = (ra + zeta).sin_cos();
    let (st, ct) = theta.sin_cos();
    let a = cd * sa;
    let b = ct * cd * ca - st * sd;
    let c = st * cd * ca + ct * sd;
    (a.atan2(b) + z, c.clamp(-1.0, 1.0).asin())
}

/// Nutation in α and δ, degrees (Meeus eq. 23.1):
/// Δα1 = (cos ε + sin ε sin α tan δ) Δψ − cos α tan δ Δε, Δδ1 = sin ε cos α Δψ + sin α Δε.
fn nutation_in_equatorial(ra: f64, dec: f64, instant: &Instant) -> (f64, f64) {
    let (se, ce) = instant.true_obliquity_deg().to_radians().sin_cos();
    let (sa, ca) = ra.sin_cos();
    let td = dec.tan();
    let dpsi = instant.nutation_longitude_deg();
    let deps = instant.nutation_obliquity_deg();
    (
        (ce + se * sa * td) * dpsi - ca * td * deps,
        se * ca * dpsi + sa * deps,
    )
}

/// Annual aberration in α and δ, degrees (Meeus eq. 23.3), with the Sun's true longitude
/// ⊙ = L0 + C (eq. 25.2–25.4), the Earth's orbital eccentricity e (eq. 25.4) and the
/// longitude of its perihelion π = 102.93735° + 1.71946° T + 0.00046° T² (ch. 23).
fn aberration(ra: f64, dec: f64, instant: &Instant) -> (f64, f64) {
    let t = instant.centuries_tt();
    let l0 = 280.466_46 + 36_000.769_83 * t + 0.000_303_2 * t * t;
    let m = (357.529_11 + 35_999.050_29 * t - 0.000_153_7 * t * t).to_radians();
    let c = (1.914_602 - 0.004_817 * t - 0.000_014 * t * t) * m.sin()
        + (0.019_993 - 0.000_101 * t) * (2.0 * m).sin()
        + 0.000_289 * (3.0 * m).sin();
    let sun = (l0 + c).to_radians();
    let e = 0.016_708_634 - 0.000_042_037 * t - 0.000_000_126_7 * t * t;
    let pi = (102.937_35 + 1.719_46 * t + 0.000_46 * t * t).to_radians();
    let eps = instant.true_obliquity_deg().to_radians();
    let (sa, ca) = ra.sin_cos();
    let (sd, cd) = dec.sin_cos();
    let (ss, cs) = sun.sin_cos();
    let (sp, cp) = pi.sin_cos();
    let ce = eps.cos();
    let cd_safe = cd.max(1e-12);
    let d_ra = (-KAPPA_DEG * (ca * cs * ce + sa * ss) + e * KAPPA_DEG * (ca * cp * ce + sa * sp))
        / cd_safe;
    let common = eps.tan() * cd - sa * sd;
    let d_dec = -KAPPA_DEG * (cs * ce * common + ca * sd * ss)
        + e * KAPPA_DEG * (cp * ce * common + ca * sd * sp);
    (d_ra, d_dec)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solar::UtcDateTime;

    /// Meeus example 21.b: θ Persei, α0 = 41.054063°, δ0 = 49.227750° (J2000 place with
    /// the proper motion to the date applied) precessed to 2028 November 13.19 TD: α = 41.547214°,
    /// δ = 49.348483°.
    #[test]
    fn precession_matches_meeus_example_21b() {
        let t = (2_462_088.69 - J2000) / 36_525.0;
        let (ra0, dec0) = (41.054_063_f64, 49.227_750_f64);
        let (ra, dec) = precess_from_j2000(ra0.to_radians(), dec0.to_radians(), t);
        assert!(
            (ra.to_degrees() - 41.547_214).abs() < 2e-5,
            "{}",
            ra.to_degrees()
        );
        assert!(
            (dec.to_degrees() - 49.348_483).abs() < 2e-5,
            "{}",
            dec.to_degrees()
        );
    }

    /// Meeus example 23.a (θ Persei: J2000 α0 = 2h44m11.986s, δ0 = +49°13′42.48″,
    /// μα = +0.03425 s/yr, μδ = −0.0895″/yr; 2028 November 13.19 TD): apparent
    /// α = 2h46m14.390s = 41.559958°, δ = +49°21′07.45″ = 49.352069° from the full
    /// nutation series; the 0.5″ truncation stays within 1″.
    #[test]
    fn apparent_place_matches_meeus_example_23a() {
        let star = CatalogueStar {
            hr: 0,
            ra_deg: 41.049_942,
            dec_deg: 49.228_467,
            pm_ra_cosdec_arcsec_yr: 0.034_25 * 15.0 * 49.228_467_f64.to_radians().cos(),
            pm_dec_arcsec_yr: -0.0895,
            v_mag: 0.0,
            b_v: None,
        };
        // 2028-11-13.19 TD with ΔT = 0 (TD = UT here).
        let time = UtcDateTime::new(2028, 11, 13, 4, 33, 36.0).unwrap();
        let p = apparent_place(&star, &Instant::new(&time, 0.0).unwrap());
        let cos_dec = p.dec_deg.to_radians().cos();
        assert!(
            ((p.ra_deg - 41.559_958) * cos_dec).abs() * 3600.0 < 1.0,
            "{}",
            p.ra_deg
        );
        assert!(
            (p.dec_deg - 49.352_069).abs() * 3600.0 < 1.0,
            "{}",
            p.dec_deg
        );
    }
}

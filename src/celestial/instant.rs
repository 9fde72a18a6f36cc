//! The instant: UT and TT Julian days, the supported years, and the Earth's orientation
//! at that instant (mean and true obliquity, nutation, apparent sidereal time).
//!
//! "Meeus" is J. Meeus, *Astronomical Algorithms*, 2nd ed. (Willmann-Bell, 1998);
//! equation numbers are the book's.

use crate::error::{shown, Parameter, ParameterError};
use crate::solar::{delta_t_estimate, UtcDateTime};

/// The years [`Instant::new`] accepts, inclusive: 1583 (the first full Gregorian year,
/// [`crate::solar::MIN_YEAR`]) to 3000, where the ΔT fits end and beyond which the
/// truncated lunar series (ELP-2000/82 after Meeus ch. 47) and the IAU 1976 precession
/// polynomials drift from the ephemerides by more than this module's stated precision.
pub const YEAR_RANGE: (i32, i32) = (1583, 3000);

/// Largest |ΔT| accepted, seconds (about 4700 s at 3000 by the long-term parabola).
const DELTA_T_MAX_S: f64 = 86_400.0;

/// J2000.0, JD 2451545.0 (TT).
pub(crate) const J2000: f64 = 2_451_545.0;

/// One instant with everything the apparent places need that depends only on time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Instant {
    time: UtcDateTime,
    delta_t_s: f64,
    jd_ut: f64,
    jde: f64,
    /// Julian centuries of TT from J2000.0 (Meeus eq. 22.1).
    t: f64,
    /// Nutation in longitude Δψ and in obliquity Δε, degrees.
    nutation_longitude_deg: f64,
    nutation_obliquity_deg: f64,
    mean_obliquity_deg: f64,
    /// Apparent Greenwich sidereal time, degrees in [0, 360).
    sidereal_deg: f64,
}

impl Instant {
    /// The instant `time` (read as UT1) with ΔT = TT − UT1 = `delta_t_s` seconds.
    ///
    /// Errors: a year outside [`YEAR_RANGE`] ([`Parameter::Date`]); a non-finite or
    /// |ΔT| > 86400 s ([`Parameter::DeltaT`]).
    pub fn new(time: &UtcDateTime, delta_t_s: f64) -> Result<Self, ParameterError> {
        if !(YEAR_RANGE.0..=YEAR_RANGE.1).contains(&time.year()) {
            return Err(ParameterError::new(
                Parameter::Date,
                time.year().to_string(),
                "years 1583 to 3000",
                "the Moon's truncated series, the precession polynomials and the delta T fits hold over these years",
            ));
        }
        if !(delta_t_s.is_finite() && delta_t_s.abs() <= DELTA_T_MAX_S) {
            return Err(ParameterError::new(
                Parameter::DeltaT,
                shown(delta_t_s),
                "-86400 s to 86400 s",
                "delta T is about 69 s today and below 5000 s in every supported year",
            ));
        }
        let jd_ut = time.julian_day();
        let jde = jd_ut + delta_t_s / 86_400.0;
        let t = (jde - J2000) / 36_525.0;
        let (dpsi, deps) = nutation_deg(t);
        let eps0 = mean_obliquity_deg(t);
        // Meeus eq. 12.4: mean sidereal time at Greenwich, degrees, T from JD (UT).
        let tu = (jd_ut - J2000) / 36_525.0;
        let mean_sidereal =
            280.460_618_37 + 360.985_647_366_29 * (jd_ut - J2000) + 0.000_387_933 * tu * tu
                - tu * tu * tu / 38_710_000.0;
        // Meeus ch. 12, p. 88: apparent = mean + Δψ cos ε (the equation of the equinoxes).
        let sidereal = mean_sidereal + dpsi * (eps0 + deps).to_radians().cos();
        Ok(Self {
            time: *time,
            delta_t_s,
            jd_ut,
            jde,
            t,
            nutation_longitude_deg: dpsi,
            nutation_obliquity_deg: deps,
            mean_obliquity_deg: eps0,
            sidereal_deg: sidereal.rem_euclid(360.0),
        })
    }

    /// [`Instant::new`] with ΔT from [`crate::solar::delta_t_estimate`].
    pub fn with_estimated_delta_t(time: &UtcDateTime) -> Result<Self, ParameterError> {
        Self::new(time, delta_t_estimate(time.decimal_year()))
    }

    /// The civil time (UT1) this instant was built from.
    pub fn time(&self) -> &UtcDateTime {
        &self.time
    }

    /// ΔT = TT − UT1, seconds.
    pub fn delta_t_s(&self) -> f64 {
        self.delta_t_s
    }

    /// Julian day (UT1).
    pub fn julian_day(&self) -> f64 {
        self.jd_ut
    }

    /// Julian ephemeris day (TT).
    pub fn julian_ephemeris_day(&self) -> f64 {
        self.jde
    }

    /// Julian centuries of TT from J2000.0, Meeus eq. 22.1.
    pub fn centuries_tt(&self) -> f64 {
        self.t
    }

    /// Nutation in longitude Δψ, degrees.
    pub fn nutation_longitude_deg(&self) -> f64 {
        self.nutation_longitude_deg
    }

    /// Nutation in obliquity Δε, degrees.
    pub fn nutation_obliquity_deg(&self) -> f64 {
        self.nutation_obliquity_deg
    }

    /// True obliquity of the ecliptic ε = ε0 + Δε, degrees (Meeus ch. 22).
    pub fn true_obliquity_deg(&self) -> f64 {
        self.mean_obliquity_deg + self.nutation_obliquity_deg
    }

    /// Apparent Greenwich sidereal time, degrees in [0, 360) (Meeus ch. 12).
    pub fn apparent_sidereal_deg(&self) -> f64 {
        self.sidereal_deg
    }
}

/// Mean obliquity of the ecliptic ε0, degrees: Meeus eq. 22.2 (IAU 1980, Lieske et al.
/// 1977), 23°26′21.448″ − 46.8150″ T − 0.00059″ T² + 0.001813″ T³.
pub(crate) fn mean_obliquity_deg(t: f64) -> f64 {
    (84_381.448 - 46.815 * t - 0.000_59 * t * t + 0.001_813 * t * t * t) / 3600.0
}

/// Nutation (Δψ, Δε) in degrees: Meeus ch. 22, p. 144, the four-term truncation of the
/// IAU 1980 series, good to 0.5″ in Δψ and 0.1″ in Δε (Meeus's figures):
/// Δψ = −17.20″ sin Ω − 1.32″ sin 2L − 0.23″ sin 2L′ + 0.21″ sin 2Ω,
/// Δε = 9.20″ cos Ω + 0.57″ cos 2L + 0.10″ cos 2L′ − 0.09″ cos 2Ω,
/// with L = 280.4665° + 36000.7698° T, L′ = 218.3165° + 481267.8813° T and Ω from the
/// same page.
pub(crate) fn nutation_deg(t: f64) -> (f64, f64) {
    let omega =
        (125.044_52 - 1_934.136_261 * t + 0.002_070_8 * t * t + t * t * t / 450_000.0).to_radians();
    let l = (280.4665 + 36_000.769_8 * t).to_radians();
    let lp = (218.3165 + 481_267.881_3 * t).to_radians();
    let dpsi = -17.20 * omega.sin() - 1.32 * (2.0 * l).sin() - 0.23 * (2.0 * lp).sin()
        + 0.21 * (2.0 * omega).sin();
    let deps = 9.20 * omega.cos() + 0.57 * (2.0 * l).cos() + 0.10 * (2.0 * lp).cos()
        - 0.09 * (2.0 * omega).cos();
    (dpsi / 3600.0, deps / 3600.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Meeus example 22.a (1987 April 10, 0h TD): Δψ = −3.788″, Δε = +9.443″ by the
    /// full series; the truncation agrees to its stated 0.5″ and 0.1″.
    #[test]
    fn nutation_matches_meeus_example_22a() {
        let t = (2_446_895.5 - J2000) / 36_525.0;
        let (dpsi, deps) = nutation_deg(t);
        assert!((dpsi * 3600.0 + 3.788).abs() < 0.5, "{}", dpsi * 3600.0);
        assert!((deps * 3600.0 - 9.443).abs() < 0.1, "{}", deps * 3600.0);
        assert!((mean_obliquity_deg(t) - 23.440_946_1).abs() < 1e-6);
    }

    /// Meeus example 12.a: 1987 April 10, 0h UT, mean sidereal time 13h10m46.3668s.
    #[test]
    fn sidereal_time_matches_meeus_example_12a() {
        let time = UtcDateTime::new(1987, 4, 10, 0, 0, 0.0).unwrap();
        let i = Instant::new(&time, 0.0).unwrap();
        let mean = i.apparent_sidereal_deg()
            - i.nutation_longitude_deg() * i.true_obliquity_deg().to_radians().cos();
        let expected = (13.0 + 10.0 / 60.0 + 46.3668 / 3600.0) * 15.0;
        assert!((mean - expected).abs() < 1e-6, "{mean}");
    }

    #[test]
    fn refuses_years_outside_the_range() {
        let late = UtcDateTime::new(3001, 1, 1, 0, 0, 0.0).unwrap();
        assert_eq!(
            Instant::with_estimated_delta_t(&late)
                .unwrap_err()
                .parameter,
            Parameter::Date
        );
        let ok = UtcDateTime::new(3000, 12, 31, 23, 0, 0.0).unwrap();
        assert!(Instant::with_estimated_delta_t(&ok).is_ok());
        assert_eq!(
            Instant::new(&ok, f64::NAN).unwrap_err().parameter,
            Parameter::DeltaT
        );
    }
}

//! The sun's position by the NREL SPA, computed by `solar-positioning`; ΔT estimates.

use solar_positioning::time::JulianDate;
use solar_positioning::{Error as SpaError, Location, RefractionCorrection, SolarPositions};

use super::{Observer, UtcDateTime};
use crate::error::{shown, shown_outside, Parameter, ParameterError};

/// The sun's angular radius the paper uses for the sunrise/sunset rule, 0.26667° (§3.14,
/// the note under equation 42; appendix A.2).
pub const SUN_RADIUS_DEG: f64 = 0.26667;

/// Atmospheric refraction at the horizon the paper assumes for the sunrise/sunset rule,
/// 0.5667° (NREL's reference code's `atmos_refract` default). Refraction (equation 42) is
/// applied while the geometric elevation e0 is above −([`SUN_RADIUS_DEG`] + this) =
/// −0.83337°, `solar-positioning`'s fixed `REFRACTION_CUTOFF`.
pub const DEFAULT_ATMOS_REFRACT_DEG: f64 = 0.5667;

/// Largest |ΔT| [`spa`] accepts, seconds: the estimate stays below 16 h up to 5999.
const DELTA_T_MAX_S: f64 = 86_400.0;

/// Where the sun is seen from an [`Observer`], as returned by [`spa`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolarPosition {
    /// Topocentric zenith angle θ in degrees, **corrected for atmospheric refraction**
    /// (equations 42–44): 0 overhead, 90 on the horizon, up to 180. While the sun is
    /// below the horizon (e0 ≤ −0.83337°) or the pressure is 0 it equals
    /// `zenith_no_refraction_deg`.
    pub zenith_deg: f64,
    /// Topocentric zenith angle in degrees without refraction, 90° − e0 (equation 41): the
    /// geometric direction of the sun's centre, parallax included.
    pub zenith_no_refraction_deg: f64,
    /// Topocentric azimuth Φ in degrees as a compass bearing: from north toward east
    /// (90 = east, 180 = south, 270 = west), in [0, 360) (equation 46).
    pub azimuth_deg: f64,
}

impl SolarPosition {
    /// Apparent (refraction-corrected) elevation above the horizon, degrees:
    /// 90° − `zenith_deg` (the paper's e, equation 43).
    pub fn elevation_deg(&self) -> f64 {
        90.0 - self.zenith_deg
    }

    /// Geometric elevation without refraction, degrees: 90° − `zenith_no_refraction_deg`
    /// (the paper's e0, equation 41).
    pub fn elevation_no_refraction_deg(&self) -> f64 {
        90.0 - self.zenith_no_refraction_deg
    }
}

/// The observer-independent part of the SPA for one instant (paper §3.1–3.10), as far as
/// `solar-positioning` exposes it. Angles in degrees.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Geocentric {
    /// Julian day JD (UT), equation 4.
    pub julian_day: f64,
    /// Julian ephemeris day JDE = JD + ΔT/86400, equation 5.
    pub julian_ephemeris_day: f64,
    /// Julian century JC, equation 6.
    pub julian_century: f64,
    /// Julian ephemeris century JCE, equation 7.
    pub julian_ephemeris_century: f64,
    /// Julian ephemeris millennium JME, equation 8.
    pub julian_ephemeris_millennium: f64,
    /// Earth radius vector R, astronomical units (§3.2.8).
    pub earth_sun_distance_au: f64,
    /// Geocentric right ascension α in [0, 360), equation 30.
    pub right_ascension_deg: f64,
    /// Geocentric declination δ, equation 31.
    pub declination_deg: f64,
}

/// Maps a `solar-positioning` error to the parameter it is about. Inputs reach the crate
/// only after [`Observer::new`] and [`UtcDateTime`] checked them against the crate's own
/// ranges, so only a ΔT that pushes TT out of the SPA's years is left.
fn spa_error(e: SpaError, delta_t_s: f64) -> ParameterError {
    let (parameter, value) = match e {
        SpaError::InvalidLatitude { value } => (Parameter::Latitude, value),
        SpaError::InvalidLongitude { value } => (Parameter::Longitude, value),
        SpaError::InvalidHeight { value } => (Parameter::Elevation, value),
        SpaError::InvalidPressure { value } => (Parameter::Pressure, value),
        SpaError::InvalidTemperature { value } => (Parameter::Temperature, value),
        _ => (Parameter::DeltaT, delta_t_s),
    };
    ParameterError::new(
        parameter,
        shown(value),
        "within solar-positioning's SPA domain",
        "TT = UT + delta T must stay within the SPA's years -2000 to 6000",
    )
}

fn prepared(
    time: &UtcDateTime,
    delta_t_s: f64,
) -> Result<(JulianDate, solar_positioning::PreparedPositions), ParameterError> {
    if !(delta_t_s.is_finite() && delta_t_s.abs() <= DELTA_T_MAX_S) {
        return Err(ParameterError::new(
            Parameter::DeltaT,
            shown_outside(delta_t_s, |d| d.is_finite() && d.abs() <= DELTA_T_MAX_S),
            "-86400 s to 86400 s",
            "delta T is about 69 s today and below 16 h in every supported year",
        ));
    }
    let jd = JulianDate::from_datetime(&time.to_chrono(), delta_t_s)
        .map_err(|e| spa_error(e, delta_t_s))?;
    let prepared = SolarPositions::new()
        .for_time_from_julian(jd)
        .map_err(|e| spa_error(e, delta_t_s))?;
    Ok((jd, prepared))
}

/// Solar zenith and compass azimuth for `observer` at `time` (UTC), by the SPA (Reda &
/// Andreas 2004, ±0.0003°) in `solar-positioning`, with ΔT = TT − UT = `delta_t_s` seconds
/// (67 s for the paper's 2003 example; about 69 s in the 2020s; [`delta_t_estimate`]).
///
/// Refraction uses the observer's pressure and temperature (equation 42) while the sun's
/// upper limb is above the refracted horizon (see [`DEFAULT_ATMOS_REFRACT_DEG`]); a
/// pressure of 0 turns it off. Errors: a non-finite or |ΔT| > 86400 s, or a ΔT that takes
/// TT out of the SPA's years ([`Parameter::DeltaT`]).
pub fn spa(
    time: &UtcDateTime,
    observer: &Observer,
    delta_t_s: f64,
) -> Result<SolarPosition, ParameterError> {
    let (_, prepared) = prepared(time, delta_t_s)?;
    let location = Location {
        latitude: observer.latitude_deg(),
        longitude: observer.longitude_deg(),
    };
    let height = observer.elevation_m();
    let geometric = prepared
        .at(location, height, None)
        .map_err(|e| spa_error(e, delta_t_s))?;
    let apparent = if observer.pressure_mbar() > 0.0 {
        let air = RefractionCorrection::new(observer.pressure_mbar(), observer.temperature_c())
            .map_err(|e| spa_error(e, delta_t_s))?;
        prepared
            .at(location, height, Some(air))
            .map_err(|e| spa_error(e, delta_t_s))?
    } else {
        geometric
    };
    Ok(SolarPosition {
        zenith_deg: apparent.zenith_angle(),
        zenith_no_refraction_deg: geometric.zenith_angle(),
        azimuth_deg: geometric.azimuth(),
    })
}

/// [`spa`] with ΔT from [`delta_t_estimate`] at `time`'s decimal year. Cannot fail: the
/// observer and the time were checked against the crate's ranges when built, and the
/// estimate (below 58 000 s up to 5999) keeps TT inside the SPA's years.
pub fn spa_with_estimated_delta_t(time: &UtcDateTime, observer: &Observer) -> SolarPosition {
    spa(time, observer, delta_t_estimate(time.decimal_year()))
        .expect("validated observer and time with the estimated delta T stay in the SPA's domain")
}

/// Atmospheric refraction in degrees the SPA adds to a geometric elevation
/// `elevation_no_refraction_deg` (e0) seen by `observer`: equation 42,
/// Δe = (P/1010)(283/(273 + T)) · 1.02 / (60 tan(e0 + 10.3/(e0 + 5.11))), the formula
/// [`spa`] applies through `solar-positioning`, with its cutoff: 0 while e0 ≤ −0.83337°
/// (see [`DEFAULT_ATMOS_REFRACT_DEG`]) or the pressure is 0. Other bodies (the Moon,
/// stars) take their refraction from here so every light of the sky bends alike.
pub fn refraction_deg(elevation_no_refraction_deg: f64, observer: &Observer) -> f64 {
    let e0 = elevation_no_refraction_deg;
    if observer.pressure_mbar() <= 0.0 || e0 <= -(SUN_RADIUS_DEG + DEFAULT_ATMOS_REFRACT_DEG) {
        return 0.0;
    }
    (observer.pressure_mbar() / 1010.0) * (283.0 / (273.0 + observer.temperature_c())) * 1.02
        / (60.0 * (e0 + 10.3 / (e0 + 5.11)).to_radians().tan())
}

/// The observer-independent SPA quantities at `time` with ΔT = `delta_t_s` seconds;
/// errors as [`spa`]'s.
pub fn geocentric(time: &UtcDateTime, delta_t_s: f64) -> Result<Geocentric, ParameterError> {
    let (jd, prepared) = prepared(time, delta_t_s)?;
    Ok(Geocentric {
        julian_day: jd.julian_date(),
        julian_ephemeris_day: jd.julian_ephemeris_day(),
        julian_century: jd.julian_century(),
        julian_ephemeris_century: jd.julian_ephemeris_century(),
        julian_ephemeris_millennium: jd.julian_ephemeris_millennium(),
        earth_sun_distance_au: prepared.earth_radius_vector().unwrap_or(f64::NAN),
        right_ascension_deg: prepared.right_ascension(),
        declination_deg: prepared.declination(),
    })
}

/// The long-term ΔT parabola of Morrison & Stephenson (2004) that Espenak & Meeus use
/// outside their fitted years: −20 + 32 u² s, u = (year − 1820)/100.
fn long_term_parabola(year: f64) -> f64 {
    let u = (year - 1820.0) / 100.0;
    -20.0 + 32.0 * u * u
}

/// Estimated ΔT = TT − UT in seconds for a decimal `year` (e.g.
/// [`UtcDateTime::decimal_year`]).
///
/// From −500 to 3000: `solar_positioning::delta_t::estimate` — F. Espenak and J. Meeus's
/// polynomials ("Five Millennium Canon of Solar Eclipses", NASA/TP-2006-214141, with
/// Espenak's 2014 update), and from 2015 a quartic fitted to IERS observations through
/// mid-2026 followed by a quadratic fitted to Agnew's (2026) simulations. Outside that
/// span (the crate gives no value; the SPA and [`UtcDateTime`] go on to 5999) it is
/// the long-term parabola −20 + 32 u², u = (year − 1820)/100, shifted by a constant so it
/// joins the crate's value at each end (the way Espenak and Meeus join their own
/// segments). Beyond the present every value is an extrapolation; the SPA uses ΔT only for
/// the ephemeris time (equation 5), where 1 s of ΔT moves the sun by about 0.00001°.
/// A non-finite `year` gives NaN.
pub fn delta_t_estimate(year: f64) -> f64 {
    const FIRST: f64 = -500.0;
    const LAST: f64 = 3000.0;
    let crate_value = |y: f64| solar_positioning::delta_t::estimate(y).unwrap_or(f64::NAN);
    if year > LAST {
        long_term_parabola(year) + (crate_value(LAST) - long_term_parabola(LAST))
    } else if year < FIRST {
        long_term_parabola(year) + (crate_value(FIRST) - long_term_parabola(FIRST))
    } else {
        crate_value(year)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// [`refraction_deg`] is the refraction [`spa`] applies (the crate's equation 42).
    #[test]
    fn refraction_matches_the_spa() {
        for (hour, pressure, temperature) in
            [(7, 1010.0, 10.0), (9, 800.0, -20.0), (12, 1030.0, 35.0)]
        {
            let observer = Observer::new(48.0, 11.0, 500.0, pressure, temperature).unwrap();
            let time = UtcDateTime::new(2026, 3, 20, hour, 30, 0.0).unwrap();
            let p = spa(&time, &observer, 69.0).unwrap();
            let ours = refraction_deg(p.elevation_no_refraction_deg(), &observer);
            assert!((ours - (p.elevation_deg() - p.elevation_no_refraction_deg())).abs() < 1e-12);
        }
    }
}

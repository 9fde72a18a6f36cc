//! The observer: place on the Earth and the air the sun is seen through.

use crate::error::{shown_outside, Parameter, ParameterError};

/// Where the sun is seen from, and the air it is seen through (for refraction).
///
/// Always valid once built: see [`Observer::new`] for the ranges.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Observer {
    latitude_deg: f64,
    longitude_deg: f64,
    elevation_m: f64,
    pressure_hpa: f64,
    temperature_c: f64,
}

/// Checks that `value` is finite and `ok`; a refusal shows the value outside the range.
fn check(
    parameter: Parameter,
    value: f64,
    ok: impl Fn(f64) -> bool,
    allowed: &'static str,
    why: &'static str,
) -> Result<(), ParameterError> {
    let accepted = |v: f64| v.is_finite() && ok(v);
    if accepted(value) {
        Ok(())
    } else {
        Err(ParameterError::new(
            parameter,
            shown_outside(value, accepted),
            allowed,
            why,
        ))
    }
}

/// The elevation range of an observer, metres above sea level: below the Dead Sea
/// (−430 m, the lowest dry land) to 100 km, the edge of space, where the air of the
/// standard atmosphere is too thin to refract.
pub const ELEVATION_RANGE_M: (f64, f64) = (-1000.0, 100_000.0);
/// Geographic latitude, degrees north.
pub const LATITUDE_RANGE_DEG: (f64, f64) = (-90.0, 90.0);
/// Longitude, degrees east of Greenwich.
pub const LONGITUDE_RANGE_DEG: (f64, f64) = (-180.0, 180.0);

impl Observer {
    /// A validated observer.
    ///
    /// - `latitude_deg` φ: geographic latitude, −90..=90, north positive;
    /// - `longitude_deg` σ: −180..=180, **east positive** (west negative);
    /// - `elevation_m` E: height above sea level, [`ELEVATION_RANGE_M`];
    /// - `pressure_hpa` P: local (not sea-level) pressure, 0..=2000 hPa (= mbar); 0 turns
    ///   refraction off; above 0 the range is `solar-positioning`'s for its refraction;
    /// - `temperature_c` T: local temperature, −273 < T ≤ 100 °C (`solar-positioning`'s
    ///   range; the refraction formula divides by 273 + T).
    ///
    /// All must be finite. Errors name the parameter, its value, its range and why.
    pub fn new(
        latitude_deg: f64,
        longitude_deg: f64,
        elevation_m: f64,
        pressure_hpa: f64,
        temperature_c: f64,
    ) -> Result<Self, ParameterError> {
        check(
            Parameter::Latitude,
            latitude_deg,
            |v| (LATITUDE_RANGE_DEG.0..=LATITUDE_RANGE_DEG.1).contains(&v),
            "-90 to 90 degrees north",
            "a latitude lies between the poles",
        )?;
        check(
            Parameter::Longitude,
            longitude_deg,
            |v| (LONGITUDE_RANGE_DEG.0..=LONGITUDE_RANGE_DEG.1).contains(&v),
            "-180 to 180 degrees east",
            "longitudes are counted east of Greenwich, west negative",
        )?;
        check(
            Parameter::Elevation,
            elevation_m,
            |v| (ELEVATION_RANGE_M.0..=ELEVATION_RANGE_M.1).contains(&v),
            "-1000 to 100000 m",
            "from below the Dead Sea (-430 m) to the edge of space (100 km), where the standard atmosphere sets the refraction",
        )?;
        check(
            Parameter::Pressure,
            pressure_hpa,
            |v| (0.0..=2000.0).contains(&v),
            "0 to 2000 hPa",
            "the refraction model's range; 0 turns refraction off",
        )?;
        check(
            Parameter::Temperature,
            temperature_c,
            |v| v > -273.0 && v <= 100.0,
            "-273 < T <= 100 °C",
            "the refraction model divides by 273 + T",
        )?;
        Ok(Self {
            latitude_deg,
            longitude_deg,
            elevation_m,
            pressure_hpa,
            temperature_c,
        })
    }

    /// An observer whose pressure and temperature are those of the ICAO/ISO standard
    /// atmosphere (ISO 2533:1975) at `elevation_m`, read as a geopotential height: sea
    /// level 1013.25 hPa and 15 °C, lapse rate 6.5 K/km up to 11 km, isothermal −56.5 °C
    /// above.
    pub fn with_standard_atmosphere(
        latitude_deg: f64,
        longitude_deg: f64,
        elevation_m: f64,
    ) -> Result<Self, ParameterError> {
        let (pressure_hpa, temperature_c) = if elevation_m.is_finite() {
            standard_atmosphere(elevation_m)
        } else {
            (1013.25, 15.0) // `new` rejects the elevation anyway
        };
        Self::new(
            latitude_deg,
            longitude_deg,
            elevation_m,
            pressure_hpa,
            temperature_c,
        )
    }

    /// Latitude φ in degrees, north positive.
    pub fn latitude_deg(&self) -> f64 {
        self.latitude_deg
    }

    /// Longitude σ in degrees, east positive.
    pub fn longitude_deg(&self) -> f64 {
        self.longitude_deg
    }

    /// Elevation E above sea level, metres.
    pub fn elevation_m(&self) -> f64 {
        self.elevation_m
    }

    /// Local air pressure P, hPa (millibars).
    pub fn pressure_mbar(&self) -> f64 {
        self.pressure_hpa
    }

    /// Local air temperature T, degrees Celsius.
    pub fn temperature_c(&self) -> f64 {
        self.temperature_c
    }
}

/// ISA pressure (hPa) and temperature (°C) at a geopotential height in metres
/// (ISO 2533: T = 288.15 K − 6.5 K/km · h, P = 1013.25 (T/288.15)^5.255876 to 11 km;
/// P = P11 exp(−(h − 11 km)/6341.62 m) above, where g0 M/(R T11) = 1/6341.62 m).
fn standard_atmosphere(elevation_m: f64) -> (f64, f64) {
    let h = elevation_m;
    if h <= 11_000.0 {
        let t_k = 288.15 - 0.0065 * h;
        (1013.25 * (t_k / 288.15).powf(5.255_876), t_k - 273.15)
    } else {
        let p11 = 1013.25 * (216.65_f64 / 288.15).powf(5.255_876);
        (p11 * (-(h - 11_000.0) / 6341.62).exp(), -56.5)
    }
}

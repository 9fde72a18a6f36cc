//! Sun position from date, time and place: the NREL Solar Position Algorithm (SPA).
//!
//! Implements I. Reda and A. Andreas, "Solar Position Algorithm for Solar Radiation
//! Applications", NREL/TP-560-34302 (2003, revised January 2008), called "the paper"
//! below. Section and equation numbers cited here are the paper's (§3.1 … §3.14,
//! equations 1 … 47, tables A4.2 and A4.3 of its appendix). The paper quotes an
//! uncertainty of ±0.0003° in zenith and azimuth for the years −2000 to 6000.
//!
//! Conventions of this module:
//! - angles are degrees (`_deg`), distances metres (`_m`) unless the name says otherwise;
//! - longitude is positive **east** of Greenwich (the paper's σ);
//! - azimuths returned to callers are **compass bearings**: measured from north toward
//!   east, in [0°, 360°) — the same sense as `crate::frame`'s φ. The paper's
//!   intermediate "astronomers' azimuth" Γ (measured westward from south) is converted in
//!   one place only, [`compass_azimuth_from_astronomical`] (equation 46);
//! - times are UTC (more exactly UT1; the sub-second UT1 − UTC difference is ignored),
//!   and ΔT = TT − UT1 in seconds is an explicit input (see [`delta_t_estimate`]).
//!
//! The module depends on `std` only.

use std::fmt;

// ---------------------------------------------------------------------------------------
// Civil time
// ---------------------------------------------------------------------------------------

/// First calendar year [`UtcDateTime`] accepts: the first full year of the Gregorian
/// calendar. The paper's Julian-day formula (equation 4) reads dates before 1582-10-15 as
/// Julian-calendar dates, so earlier years would mean another calendar than the one this
/// type validates and steps through.
pub const MIN_YEAR: i32 = 1583;

/// Last calendar year [`UtcDateTime`] accepts: the end of the SPA's stated validity range
/// (the paper, abstract and §1: years −2000 to 6000).
pub const MAX_YEAR: i32 = 6000;

const SECONDS_PER_DAY: f64 = 86_400.0;

/// Largest `f64` strictly below 60: what a seconds field is clamped to when float
/// arithmetic would round it up to 60.
const SECOND_BELOW_60: f64 = f64::from_bits(60.0_f64.to_bits() - 1);

/// A civil date and time in UTC (Gregorian calendar, no leap seconds).
///
/// Always valid once built: month 1–12, a day that exists in that month (leap years
/// follow the Gregorian rule), hour 0–23, minute 0–59, second in [0, 60), year
/// [`MIN_YEAR`]..=[`MAX_YEAR`]. Build one with [`UtcDateTime::new`],
/// [`UtcDateTime::from_local`], [`UtcDateTime::from_strs`] or
/// [`UtcDateTime::parse_iso8601`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UtcDateTime {
    year: i32,
    month: u32,
    day: u32,
    hour: u32,
    minute: u32,
    second: f64,
}

/// Whether `year` is a leap year of the Gregorian calendar.
pub fn is_leap_year(year: i32) -> bool {
    (year % 4 == 0 && year % 100 != 0) || year % 400 == 0
}

/// Days in `month` (1–12) of `year`; 0 for a month outside 1–12.
fn days_in_month(year: i32, month: u32) -> u32 {
    match month {
        1 | 3 | 5 | 7 | 8 | 10 | 12 => 31,
        4 | 6 | 9 | 11 => 30,
        2 if is_leap_year(year) => 29,
        2 => 28,
        _ => 0,
    }
}

/// Days since 1970-01-01 of a Gregorian date (any year; month 1–12, day 1–31).
fn days_from_civil(year: i64, month: u32, day: u32) -> i64 {
    let y = if month <= 2 { year - 1 } else { year };
    let era = y.div_euclid(400);
    let year_of_era = y - era * 400;
    let month_from_march = i64::from((month + 9) % 12);
    let day_of_year = (153 * month_from_march + 2) / 5 + i64::from(day) - 1;
    let day_of_era = year_of_era * 365 + year_of_era / 4 - year_of_era / 100 + day_of_year;
    era * 146_097 + day_of_era - 719_468
}

/// The Gregorian date `(year, month, day)` of a day count since 1970-01-01.
fn civil_from_days(days: i64) -> (i64, u32, u32) {
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let day_of_era = z - era * 146_097;
    let year_of_era =
        (day_of_era - day_of_era / 1460 + day_of_era / 36_524 - day_of_era / 146_096) / 365;
    let day_of_year = day_of_era - (365 * year_of_era + year_of_era / 4 - year_of_era / 100);
    let month_from_march = (5 * day_of_year + 2) / 153;
    let day = (day_of_year - (153 * month_from_march + 2) / 5 + 1) as u32;
    let month = if month_from_march < 10 {
        month_from_march + 3
    } else {
        month_from_march - 9
    };
    let year = year_of_era + era * 400 + i64::from(month <= 2);
    (year, month as u32, day)
}

/// Parses a fixed-width decimal field of `input`; every character must be an ASCII digit.
fn parse_digits(field: &str, width: usize, what: &str, input: &str) -> Result<u32, String> {
    if field.len() != width || !field.bytes().all(|b| b.is_ascii_digit()) {
        return Err(format!(
            "{what} in {input:?} must be exactly {width} digits"
        ));
    }
    field
        .parse::<u32>()
        .map_err(|e| format!("{what} in {input:?}: {e}"))
}

impl UtcDateTime {
    /// A validated UTC date and time.
    ///
    /// `second` may carry a fraction and must lie in [0, 60) (leap seconds are not
    /// represented). Errors name the offending field and its allowed range.
    pub fn new(
        year: i32,
        month: u32,
        day: u32,
        hour: u32,
        minute: u32,
        second: f64,
    ) -> Result<Self, String> {
        if !(MIN_YEAR..=MAX_YEAR).contains(&year) {
            return Err(format!(
                "year {year} is outside {MIN_YEAR}..={MAX_YEAR} (Gregorian calendar, SPA range)"
            ));
        }
        if !(1..=12).contains(&month) {
            return Err(format!("month {month} is outside 1..=12"));
        }
        let last_day = days_in_month(year, month);
        if day < 1 || day > last_day {
            return Err(format!(
                "day {day} is outside 1..={last_day} for {year:04}-{month:02}"
            ));
        }
        if hour > 23 {
            return Err(format!("hour {hour} is outside 0..=23"));
        }
        if minute > 59 {
            return Err(format!("minute {minute} is outside 0..=59"));
        }
        if !(second.is_finite() && (0.0..60.0).contains(&second)) {
            return Err(format!("second {second} is outside [0, 60)"));
        }
        Ok(Self {
            year,
            month,
            day,
            hour,
            minute,
            second,
        })
    }

    /// Converts a local civil time at a fixed offset from UTC to UTC.
    ///
    /// `utc_offset_minutes` is local time minus UTC: +60 for UTC+01:00, −420 for the
    /// paper's example at UTC−07:00 (MST). It must lie in −1080..=1080 (±18 h, the ISO 8601
    /// limit). The local fields are validated like [`UtcDateTime::new`]'s; the UTC result
    /// may fall on another day, month or year.
    pub fn from_local(
        year: i32,
        month: u32,
        day: u32,
        hour: u32,
        minute: u32,
        second: f64,
        utc_offset_minutes: i32,
    ) -> Result<Self, String> {
        if !(-1080..=1080).contains(&utc_offset_minutes) {
            return Err(format!(
                "UTC offset {utc_offset_minutes} min is outside -1080..=1080 (±18 h)"
            ));
        }
        let local = Self::new(year, month, day, hour, minute, second)
            .map_err(|e| format!("local time: {e}"))?;
        local.plus_seconds(-60.0 * f64::from(utc_offset_minutes))
    }

    /// This time plus `seconds` (negative to go back), with day, month and year rollover
    /// (Gregorian leap years). Errors for a non-finite `seconds` or a result outside
    /// [`MIN_YEAR`]..=[`MAX_YEAR`].
    pub fn plus_seconds(&self, seconds: f64) -> Result<Self, String> {
        if !seconds.is_finite() {
            return Err(format!("cannot add {seconds} seconds to a time"));
        }
        // Whole days and the second of the day are kept apart so that the day count stays
        // exact; only the second of the day is a float.
        let second_of_day = f64::from(self.hour * 3600 + self.minute * 60) + self.second + seconds;
        let mut day_shift = (second_of_day / SECONDS_PER_DAY).floor();
        let mut rest = second_of_day - day_shift * SECONDS_PER_DAY;
        // Rounding can leave `rest` a hair outside [0, 86400); a tiny negative rest that
        // rounds up to 86400 when a day is added back becomes 00:00:00 of the next day.
        if rest < 0.0 {
            rest += SECONDS_PER_DAY;
            day_shift -= 1.0;
        }
        if rest >= SECONDS_PER_DAY {
            rest -= SECONDS_PER_DAY;
            day_shift += 1.0;
        }
        // 6000 years are about 2.2 million days; anything much larger is out of range.
        if day_shift.abs() > 1.0e8 {
            return Err(format!(
                "adding {seconds} s leaves the years {MIN_YEAR}..={MAX_YEAR}"
            ));
        }
        let days = days_from_civil(i64::from(self.year), self.month, self.day) + day_shift as i64;
        let (year, month, day) = civil_from_days(days);
        let whole = rest.floor();
        let whole_s = whole as u32;
        let mut second = f64::from(whole_s % 60) + (rest - whole);
        if second >= 60.0 {
            second = SECOND_BELOW_60;
        }
        let year = i32::try_from(year)
            .map_err(|_| format!("adding {seconds} s leaves the years {MIN_YEAR}..={MAX_YEAR}"))?;
        Self::new(
            year,
            month,
            day,
            whole_s / 3600,
            (whole_s % 3600) / 60,
            second,
        )
        .map_err(|e| format!("adding {seconds} s: {e}"))
    }

    /// Parses a calendar date `"YYYY-MM-DD"` (exactly 4-2-2 digits) into
    /// `(year, month, day)`, checking that the day exists (e.g. 2024-02-29 yes,
    /// 2023-02-29 no). The year range is checked later, by [`UtcDateTime::new`].
    pub fn parse_date(text: &str) -> Result<(i32, u32, u32), String> {
        let parts: Vec<&str> = text.trim().split('-').collect();
        if parts.len() != 3 {
            return Err(format!("date {text:?} is not of the form YYYY-MM-DD"));
        }
        let year = parse_digits(parts[0], 4, "year", text)? as i32;
        let month = parse_digits(parts[1], 2, "month", text)?;
        let day = parse_digits(parts[2], 2, "day", text)?;
        if !(1..=12).contains(&month) {
            return Err(format!("month {month} in {text:?} is outside 01..=12"));
        }
        let last_day = days_in_month(year, month);
        if day < 1 || day > last_day {
            return Err(format!(
                "day {day} in {text:?} is outside 01..={last_day:02}"
            ));
        }
        Ok((year, month, day))
    }

    /// Parses a time of day `"HH:MM"`, `"HH:MM:SS"` or `"HH:MM:SS.fff"` (two digits per
    /// field, any number of fraction digits) into `(hour, minute, second)`.
    pub fn parse_time(text: &str) -> Result<(u32, u32, f64), String> {
        let parts: Vec<&str> = text.trim().split(':').collect();
        if parts.len() != 2 && parts.len() != 3 {
            return Err(format!(
                "time {text:?} is not of the form HH:MM or HH:MM:SS"
            ));
        }
        let hour = parse_digits(parts[0], 2, "hour", text)?;
        let minute = parse_digits(parts[1], 2, "minute", text)?;
        let second = match parts.get(2) {
            None => 0.0,
            Some(field) => {
                let (whole, fraction) = match field.split_once('.') {
                    Some((w, f)) => (w, Some(f)),
                    None => (*field, None),
                };
                let whole = parse_digits(whole, 2, "second", text)?;
                let fraction = match fraction {
                    None => 0.0,
                    Some(f) if !f.is_empty() && f.bytes().all(|b| b.is_ascii_digit()) => {
                        format!("0.{f}")
                            .parse::<f64>()
                            .map_err(|e| format!("{text:?}: {e}"))?
                    }
                    Some(_) => {
                        return Err(format!("fraction of a second in {text:?} must be digits"))
                    }
                };
                f64::from(whole) + fraction
            }
        };
        if hour > 23 {
            return Err(format!("hour {hour} in {text:?} is outside 00..=23"));
        }
        if minute > 59 {
            return Err(format!("minute {minute} in {text:?} is outside 00..=59"));
        }
        if second >= 60.0 {
            return Err(format!("second {second} in {text:?} is outside [0, 60)"));
        }
        Ok((hour, minute, second))
    }

    /// Parses a UTC offset: `"Z"`, `"+HH:MM"`, `"-HH:MM"`, `"+HHMM"` or `"+HH"`, into
    /// minutes east of UTC (local minus UTC), e.g. `"-07:00"` → −420.
    pub fn parse_utc_offset(text: &str) -> Result<i32, String> {
        let t = text.trim();
        if t == "Z" || t == "z" {
            return Ok(0);
        }
        let (sign, rest) = match t.as_bytes().first() {
            Some(b'+') => (1, &t[1..]),
            Some(b'-') => (-1, &t[1..]),
            _ => {
                return Err(format!(
                    "UTC offset {text:?} must be Z or start with + or -"
                ))
            }
        };
        let (hh, mm) = if let Some((h, m)) = rest.split_once(':') {
            (h, m)
        } else if rest.len() == 4 {
            rest.split_at(2)
        } else {
            (rest, "00")
        };
        let hours = parse_digits(hh, 2, "offset hours", text)?;
        let minutes = parse_digits(mm, 2, "offset minutes", text)?;
        if minutes > 59 {
            return Err(format!(
                "offset minutes {minutes} in {text:?} are outside 00..=59"
            ));
        }
        let total = sign * (hours * 60 + minutes) as i32;
        if !(-1080..=1080).contains(&total) {
            return Err(format!("UTC offset {text:?} is beyond ±18:00"));
        }
        Ok(total)
    }

    /// A UTC time from a local date `"YYYY-MM-DD"` and time `"HH:MM[:SS]"` at
    /// `utc_offset_minutes` (0 when the strings already are UTC); see
    /// [`UtcDateTime::from_local`].
    pub fn from_strs(date: &str, time: &str, utc_offset_minutes: i32) -> Result<Self, String> {
        let (year, month, day) = Self::parse_date(date)?;
        let (hour, minute, second) = Self::parse_time(time)?;
        Self::from_local(year, month, day, hour, minute, second, utc_offset_minutes)
    }

    /// Parses an ISO 8601 date-time `"YYYY-MM-DDTHH:MM[:SS[.fff]]"` followed by `"Z"` or
    /// an offset `"±HH:MM"` (a space may stand for the `T`), e.g. the output of
    /// [`UtcDateTime::to_iso8601`] or `"2003-10-17T12:30:30-07:00"`.
    pub fn parse_iso8601(text: &str) -> Result<Self, String> {
        let t = text.trim();
        let Some((date, rest)) = t.split_once(['T', 't', ' ']) else {
            return Err(format!(
                "date-time {text:?} has no 'T' between date and time"
            ));
        };
        let offset_at = rest.find(['Z', 'z', '+', '-']).ok_or_else(|| {
            format!("date-time {text:?} needs a zone: Z or an offset like +01:00")
        })?;
        let (time, zone) = rest.split_at(offset_at);
        let offset = Self::parse_utc_offset(zone)?;
        Self::from_strs(date, time, offset)
    }

    /// ISO 8601 in UTC, e.g. `"2003-10-17T19:30:30Z"`. Whole seconds print as two
    /// digits; a fractional second prints with three decimals (rounded to the millisecond,
    /// but never up to 60), e.g. `"2024-12-31T23:59:59.500Z"`.
    pub fn to_iso8601(&self) -> String {
        let millis = ((self.second * 1000.0).round() as u32).min(59_999);
        let seconds = if millis % 1000 == 0 {
            format!("{:02}", millis / 1000)
        } else {
            format!("{:02}.{:03}", millis / 1000, millis % 1000)
        };
        format!(
            "{:04}-{:02}-{:02}T{:02}:{:02}:{}Z",
            self.year, self.month, self.day, self.hour, self.minute, seconds
        )
    }

    /// Calendar year.
    pub fn year(&self) -> i32 {
        self.year
    }

    /// Month, 1–12.
    pub fn month(&self) -> u32 {
        self.month
    }

    /// Day of the month, 1–31.
    pub fn day(&self) -> u32 {
        self.day
    }

    /// Hour, 0–23.
    pub fn hour(&self) -> u32 {
        self.hour
    }

    /// Minute, 0–59.
    pub fn minute(&self) -> u32 {
        self.minute
    }

    /// Second, [0, 60), possibly fractional.
    pub fn second(&self) -> f64 {
        self.second
    }

    /// Julian day (UT) by the paper's equation 4 (§3.1.1), with the day D carrying the
    /// fraction of the day. B = 2 − A + INT(A/4), A = INT(Y/100), as all accepted dates are
    /// Gregorian; INT truncates toward zero (the paper's definition).
    pub fn julian_day(&self) -> f64 {
        let (y, m) = if self.month < 3 {
            (f64::from(self.year) - 1.0, f64::from(self.month) + 12.0)
        } else {
            (f64::from(self.year), f64::from(self.month))
        };
        let day_fraction =
            (f64::from(self.hour * 3600 + self.minute * 60) + self.second) / SECONDS_PER_DAY;
        let a = (y / 100.0).trunc();
        let b = 2.0 - a + (a / 4.0).trunc();
        // The integer parts are summed first so the fraction is added to an exact value.
        let whole = (365.25 * (y + 4716.0)).trunc()
            + (30.6001 * (m + 1.0)).trunc()
            + f64::from(self.day)
            + b
            - 1524.5;
        whole + day_fraction
    }

    /// The year as a decimal number, e.g. 2024.5 near 2024-07-02 — the argument
    /// [`delta_t_estimate`] takes. (Espenak and Meeus use `year + (month − 0.5)/12`; the
    /// difference of at most half a month changes ΔT by well under a second.)
    pub fn decimal_year(&self) -> f64 {
        let start = days_from_civil(i64::from(self.year), 1, 1);
        let length = if is_leap_year(self.year) {
            366.0
        } else {
            365.0
        };
        let day_of_year =
            (days_from_civil(i64::from(self.year), self.month, self.day) - start) as f64;
        let second_of_day = f64::from(self.hour * 3600 + self.minute * 60) + self.second;
        f64::from(self.year) + (day_of_year + second_of_day / SECONDS_PER_DAY) / length
    }
}

impl fmt::Display for UtcDateTime {
    /// Same text as [`UtcDateTime::to_iso8601`].
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.to_iso8601())
    }
}

// ---------------------------------------------------------------------------------------
// ΔT
// ---------------------------------------------------------------------------------------

/// Estimated ΔT = TT − UT in seconds for a decimal `year` (e.g.
/// [`UtcDateTime::decimal_year`]), by the polynomial expressions of F. Espenak and J. Meeus
/// ("Five Millennium Canon of Solar Eclipses: −1999 to +3000", NASA/TP-2006-214141, and
/// NASA's eclipse web site "Polynomial Expressions for Delta T").
///
/// All of their segments are implemented, so any year gives a value; beyond −500 and
/// after 2150 it is their long-term parabola −20 + 32 u², u = (year − 1820)/100. The
/// 2005–2050 segment is an extrapolation made in 2006 and runs a few seconds above the
/// measured ΔT of the 2020s (about +5 s in 2024: 74 s against a measured 69 s); the SPA
/// uses ΔT only for the ephemeris time (equation 5), where 1 s of ΔT moves the sun by
/// about 0.00001°, so such an error is far below the algorithm's ±0.0003°. Sidereal time
/// and hence the hour angle use UT and do not depend on ΔT.
pub fn delta_t_estimate(year: f64) -> f64 {
    let y = year;
    let parabola = |y: f64| {
        let u = (y - 1820.0) / 100.0;
        -20.0 + 32.0 * u * u
    };
    // Horner evaluation of c[0] + c[1] t + c[2] t² + …
    let poly = |t: f64, c: &[f64]| c.iter().rev().fold(0.0, |acc, &k| acc * t + k);
    if y < -500.0 {
        parabola(y)
    } else if y < 500.0 {
        poly(
            y / 100.0,
            &[
                10583.6,
                -1014.41,
                33.78311,
                -5.952053,
                -0.1798452,
                0.022174192,
                0.0090316521,
            ],
        )
    } else if y < 1600.0 {
        poly(
            (y - 1000.0) / 100.0,
            &[
                1574.2,
                -556.01,
                71.23472,
                0.319781,
                -0.8503463,
                -0.005050998,
                0.0083572073,
            ],
        )
    } else if y < 1700.0 {
        poly(y - 1600.0, &[120.0, -0.9808, -0.01532, 1.0 / 7129.0])
    } else if y < 1800.0 {
        poly(
            y - 1700.0,
            &[8.83, 0.1603, -0.0059285, 0.00013336, -1.0 / 1_174_000.0],
        )
    } else if y < 1860.0 {
        poly(
            y - 1800.0,
            &[
                13.72,
                -0.332447,
                0.0068612,
                0.0041116,
                -0.00037436,
                0.0000121272,
                -0.0000001699,
                0.000000000875,
            ],
        )
    } else if y < 1900.0 {
        poly(
            y - 1860.0,
            &[
                7.62,
                0.5737,
                -0.251754,
                0.01680668,
                -0.0004473624,
                1.0 / 233_174.0,
            ],
        )
    } else if y < 1920.0 {
        poly(
            y - 1900.0,
            &[-2.79, 1.494119, -0.0598939, 0.0061966, -0.000197],
        )
    } else if y < 1941.0 {
        poly(y - 1920.0, &[21.20, 0.84493, -0.076100, 0.0020936])
    } else if y < 1961.0 {
        poly(y - 1950.0, &[29.07, 0.407, -1.0 / 233.0, 1.0 / 2547.0])
    } else if y < 1986.0 {
        poly(y - 1975.0, &[45.45, 1.067, -1.0 / 260.0, -1.0 / 718.0])
    } else if y < 2005.0 {
        poly(
            y - 2000.0,
            &[
                63.86,
                0.3345,
                -0.060374,
                0.0017275,
                0.000651814,
                0.00002373599,
            ],
        )
    } else if y < 2050.0 {
        poly(y - 2000.0, &[62.92, 0.32217, 0.005589])
    } else if y < 2150.0 {
        parabola(y) - 0.5628 * (2150.0 - y)
    } else {
        parabola(y)
    }
}

// ---------------------------------------------------------------------------------------
// Observer
// ---------------------------------------------------------------------------------------

/// Where the sun is seen from, and the air it is seen through (for refraction).
///
/// Always valid once built: see [`Observer::new`] for the ranges.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Observer {
    latitude_deg: f64,
    longitude_deg: f64,
    elevation_m: f64,
    pressure_mbar: f64,
    temperature_c: f64,
}

impl Observer {
    /// A validated observer.
    ///
    /// - `latitude_deg` φ: geographic latitude, −90..=90, north positive;
    /// - `longitude_deg` σ: −180..=180, **east positive** (west negative);
    /// - `elevation_m` E: height above sea level, −6 500 000..=100 000 m (the lower bound
    ///   is NREL's reference code's; the upper keeps the observer in the atmosphere);
    /// - `pressure_mbar` P: annual mean local (not sea-level) pressure, 0..=5000 mbar
    ///   (= hPa); 0 turns refraction off;
    /// - `temperature_c` T: annual mean local temperature, −273.15 < T ≤ 6000 °C.
    ///
    /// All must be finite. Errors name the field, its value and its range.
    pub fn new(
        latitude_deg: f64,
        longitude_deg: f64,
        elevation_m: f64,
        pressure_mbar: f64,
        temperature_c: f64,
    ) -> Result<Self, String> {
        let check = |name: &str, value: f64, lo: f64, hi: f64, unit: &str| {
            if value.is_finite() && (lo..=hi).contains(&value) {
                Ok(())
            } else {
                Err(format!(
                    "{name} {value} {unit} is outside {lo}..={hi} {unit}"
                ))
            }
        };
        check("latitude", latitude_deg, -90.0, 90.0, "deg")?;
        check(
            "longitude (east positive)",
            longitude_deg,
            -180.0,
            180.0,
            "deg",
        )?;
        check("elevation", elevation_m, -6_500_000.0, 100_000.0, "m")?;
        check("pressure", pressure_mbar, 0.0, 5000.0, "mbar")?;
        if !(temperature_c.is_finite() && temperature_c > -273.15 && temperature_c <= 6000.0) {
            return Err(format!(
                "temperature {temperature_c} °C is outside (-273.15, 6000] °C"
            ));
        }
        Ok(Self {
            latitude_deg,
            longitude_deg,
            elevation_m,
            pressure_mbar,
            temperature_c,
        })
    }

    /// An observer whose pressure and temperature are those of the ICAO/ISO standard
    /// atmosphere at `elevation_m`, read as a geopotential height (sea level 1013.25 mbar
    /// and 15 °C, lapse rate 6.5 K/km up to 11 km, isothermal −56.5 °C above). Below
    /// −5 000 m the standard atmosphere is taken at −5 000 m.
    pub fn with_standard_atmosphere(
        latitude_deg: f64,
        longitude_deg: f64,
        elevation_m: f64,
    ) -> Result<Self, String> {
        let (pressure_mbar, temperature_c) = if elevation_m.is_finite() {
            standard_atmosphere(elevation_m)
        } else {
            (1013.25, 15.0) // `new` rejects the elevation anyway
        };
        Self::new(
            latitude_deg,
            longitude_deg,
            elevation_m,
            pressure_mbar,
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

    /// Local air pressure P, millibars (hPa).
    pub fn pressure_mbar(&self) -> f64 {
        self.pressure_mbar
    }

    /// Local air temperature T, degrees Celsius.
    pub fn temperature_c(&self) -> f64 {
        self.temperature_c
    }
}

/// ISA pressure (mbar) and temperature (°C) at a geopotential height in metres.
fn standard_atmosphere(elevation_m: f64) -> (f64, f64) {
    let h = elevation_m.max(-5000.0);
    if h <= 11_000.0 {
        let t_k = 288.15 - 0.0065 * h;
        (1013.25 * (t_k / 288.15).powf(5.255_876), t_k - 273.15)
    } else {
        let p11 = 1013.25 * (216.65_f64 / 288.15).powf(5.255_876);
        (p11 * (-(h - 11_000.0) / 6341.62).exp(), -56.5)
    }
}

// ---------------------------------------------------------------------------------------
// Results
// ---------------------------------------------------------------------------------------

/// The sun's angular radius the paper uses for the sunrise/sunset rule, 0.26667° (§3.14,
/// the note under equation 42; appendix A.2).
pub const SUN_RADIUS_DEG: f64 = 0.26667;

/// Atmospheric refraction at the horizon the paper assumes for the sunrise/sunset rule,
/// 0.5667° (NREL's reference code's `atmos_refract` default). Used by [`spa`].
pub const DEFAULT_ATMOS_REFRACT_DEG: f64 = 0.5667;

/// Where the sun is seen from an [`Observer`], as returned by [`spa`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolarPosition {
    /// Topocentric zenith angle θ in degrees, **corrected for atmospheric refraction**
    /// (equations 43–44): 0 overhead, 90 on the horizon, up to 180. While the sun is
    /// below the horizon (see [`spa_with_atmos_refract`]) it equals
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

/// Every intermediate quantity of the SPA for one instant and place, named and numbered
/// as in the paper (angles in degrees unless stated). Returned by [`spa_intermediates`];
/// useful for checks against the paper's Table A5.2 and for the geocentric values
/// (declination, right ascension) that [`SolarPosition`] leaves out.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpaIntermediates {
    /// Julian day JD (UT), equation 4.
    pub jd: f64,
    /// Julian ephemeris day JDE = JD + ΔT/86400, equation 5.
    pub jde: f64,
    /// Julian century JC, equation 6.
    pub jc: f64,
    /// Julian ephemeris century JCE, equation 7.
    pub jce: f64,
    /// Julian ephemeris millennium JME, equation 8.
    pub jme: f64,
    /// Earth heliocentric longitude L in [0, 360), equations 9–12 (Table A4.2).
    pub l: f64,
    /// Earth heliocentric latitude B, §3.2.7 (Table A4.2).
    pub b: f64,
    /// Earth radius vector R in astronomical units, §3.2.8 (Table A4.2).
    pub r_au: f64,
    /// Geocentric longitude Θ = L + 180 in [0, 360), equation 13.
    pub theta: f64,
    /// Geocentric latitude β = −B, equation 14.
    pub beta: f64,
    /// Mean elongation of the moon from the sun X0, equation 15.
    pub x0: f64,
    /// Mean anomaly of the sun X1, equation 16.
    pub x1: f64,
    /// Mean anomaly of the moon X2, equation 17.
    pub x2: f64,
    /// Moon's argument of latitude X3, equation 18.
    pub x3: f64,
    /// Longitude of the ascending node of the moon's mean orbit X4, equation 19.
    pub x4: f64,
    /// Nutation in longitude Δψ, equations 20 and 22 (Table A4.3).
    pub delta_psi: f64,
    /// Nutation in obliquity Δε, equations 21 and 23 (Table A4.3).
    pub delta_epsilon: f64,
    /// Mean obliquity of the ecliptic ε0 in **arc seconds**, equation 24.
    pub epsilon0_arcsec: f64,
    /// True obliquity of the ecliptic ε, equation 25.
    pub epsilon: f64,
    /// Aberration correction Δτ, equation 26.
    pub delta_tau: f64,
    /// Apparent sun longitude λ, equation 27.
    pub lambda: f64,
    /// Mean sidereal time at Greenwich ν0 in [0, 360), equation 28.
    pub nu0: f64,
    /// Apparent sidereal time at Greenwich ν, equation 29.
    pub nu: f64,
    /// Geocentric sun right ascension α in [0, 360), equation 30.
    pub alpha: f64,
    /// Geocentric sun declination δ, equation 31.
    pub delta: f64,
    /// Observer local hour angle H in [0, 360), equation 32.
    pub h: f64,
    /// Equatorial horizontal parallax of the sun ξ, equation 33.
    pub xi: f64,
    /// Parallax in the sun right ascension Δα, equation 37.
    pub delta_alpha: f64,
    /// Topocentric sun right ascension α′, equation 38.
    pub alpha_prime: f64,
    /// Topocentric sun declination δ′, equation 39.
    pub delta_prime: f64,
    /// Topocentric local hour angle H′, equation 40.
    pub h_prime: f64,
    /// Topocentric elevation angle without refraction e0, equation 41.
    pub e0: f64,
    /// Atmospheric refraction correction Δe, equation 42 (0 while the sun is below the
    /// horizon, see [`spa_with_atmos_refract`]).
    pub delta_e: f64,
    /// Topocentric elevation angle e = e0 + Δe, equation 43.
    pub e: f64,
    /// Topocentric zenith angle θ = 90 − e, equation 44.
    pub zenith: f64,
    /// Topocentric astronomers' azimuth Γ in [0, 360), measured **westward from south**,
    /// equation 45.
    pub gamma: f64,
    /// Topocentric compass azimuth Φ = Γ + 180 in [0, 360), from north toward east,
    /// equation 46.
    pub phi: f64,
}

impl SpaIntermediates {
    /// The caller-facing part: zenith (with and without refraction) and compass azimuth.
    pub fn position(&self) -> SolarPosition {
        SolarPosition {
            zenith_deg: self.zenith,
            zenith_no_refraction_deg: 90.0 - self.e0,
            azimuth_deg: self.phi,
        }
    }
}

// ---------------------------------------------------------------------------------------
// The algorithm
// ---------------------------------------------------------------------------------------

/// Solar zenith and compass azimuth for `observer` at `time` (UTC), by the SPA, with
/// ΔT = TT − UT = `delta_t_s` seconds (67 s for the paper's 2003 example; about 69 s in
/// the 2020s; [`delta_t_estimate`] gives an estimate for any year).
///
/// Refraction is applied with the observer's pressure and temperature (equation 42) while
/// the sun's upper limb is above the apparent horizon, with the paper's default horizon
/// refraction [`DEFAULT_ATMOS_REFRACT_DEG`]; see [`spa_with_atmos_refract`].
/// A non-finite `delta_t_s` gives NaN angles.
pub fn spa(time: &UtcDateTime, observer: &Observer, delta_t_s: f64) -> SolarPosition {
    spa_with_atmos_refract(time, observer, delta_t_s, DEFAULT_ATMOS_REFRACT_DEG)
}

/// [`spa`] with ΔT from [`delta_t_estimate`] at `time`'s decimal year.
pub fn spa_with_estimated_delta_t(time: &UtcDateTime, observer: &Observer) -> SolarPosition {
    spa(time, observer, delta_t_estimate(time.decimal_year()))
}

/// [`spa`] with an explicit horizon refraction `atmos_refract_deg` (the paper's and NREL's
/// reference code's `atmos_refract`, 0.5667° by default).
///
/// The refraction correction Δe of equation 42 is applied only while
/// e0 ≥ −(0.26667° + `atmos_refract_deg`), i.e. while the sun's upper limb
/// ([`SUN_RADIUS_DEG`]) is above the refracted horizon; below that the sun is below the
/// horizon and Δe = 0 (the paper's rule, §3.14 / A.2, as in NREL's code).
pub fn spa_with_atmos_refract(
    time: &UtcDateTime,
    observer: &Observer,
    delta_t_s: f64,
    atmos_refract_deg: f64,
) -> SolarPosition {
    spa_intermediates(time, observer, delta_t_s, atmos_refract_deg).position()
}

/// All SPA intermediates (§3.1–3.14) for `observer` at `time` with ΔT = `delta_t_s`
/// seconds and horizon refraction `atmos_refract_deg` (see [`spa_with_atmos_refract`]).
pub fn spa_intermediates(
    time: &UtcDateTime,
    observer: &Observer,
    delta_t_s: f64,
    atmos_refract_deg: f64,
) -> SpaIntermediates {
    // §3.1: time scales.
    let jd = time.julian_day();
    let jde = jd + delta_t_s / SECONDS_PER_DAY; // (5)
    let jc = (jd - 2_451_545.0) / 36_525.0; // (6)
    let jce = (jde - 2_451_545.0) / 36_525.0; // (7)
    let jme = jce / 10.0; // (8)

    // §3.2: Earth heliocentric longitude, latitude and radius vector.
    let l = limit_degrees(earth_series(&L_TERMS, jme).to_degrees());
    let b = earth_series(&B_TERMS, jme).to_degrees();
    let r_au = earth_series(&R_TERMS, jme);

    // §3.3: geocentric longitude and latitude.
    let theta = limit_degrees(l + 180.0); // (13)
    let beta = -b; // (14)

    // §3.4: nutation.
    let x = nutation_arguments(jce);
    let (delta_psi, delta_epsilon) = nutation(jce, &x);

    // §3.5: true obliquity of the ecliptic.
    let epsilon0_arcsec = mean_obliquity_arcsec(jme);
    let epsilon = epsilon0_arcsec / 3600.0 + delta_epsilon; // (25)

    // §3.6–3.7: aberration and apparent sun longitude.
    let delta_tau = -20.4898 / (3600.0 * r_au); // (26)
    let lambda = theta + delta_psi + delta_tau; // (27)

    // §3.8: apparent sidereal time at Greenwich.
    let nu0 = limit_degrees(
        280.460_618_37 + 360.985_647_366_29 * (jd - 2_451_545.0) + 0.000_387_933 * jc * jc
            - jc * jc * jc / 38_710_000.0,
    ); // (28)
    let nu = nu0 + delta_psi * epsilon.to_radians().cos(); // (29)

    // §3.9–3.10: geocentric sun right ascension and declination.
    let (sin_lambda, cos_lambda) = lambda.to_radians().sin_cos();
    let (sin_eps, cos_eps) = epsilon.to_radians().sin_cos();
    let beta_rad = beta.to_radians();
    let alpha = limit_degrees(
        (sin_lambda * cos_eps - beta_rad.tan() * sin_eps)
            .atan2(cos_lambda)
            .to_degrees(),
    ); // (30)
    let delta = (beta_rad.sin() * cos_eps + beta_rad.cos() * sin_eps * sin_lambda)
        .asin()
        .to_degrees(); // (31)

    // §3.11: observer local hour angle.
    let h = limit_degrees(nu + observer.longitude_deg - alpha); // (32)

    // §3.12: topocentric sun right ascension (parallax).
    let xi = 8.794 / (3600.0 * r_au); // (33)
    let phi_rad = observer.latitude_deg.to_radians();
    let u = (0.996_647_19 * phi_rad.tan()).atan(); // (34)
    let e_ratio = observer.elevation_m / 6_378_140.0;
    let x_par = u.cos() + e_ratio * phi_rad.cos(); // (35)
    let y_par = 0.996_647_19 * u.sin() + e_ratio * phi_rad.sin(); // (36)
    let (sin_xi, _) = xi.to_radians().sin_cos();
    let (sin_h, cos_h) = h.to_radians().sin_cos();
    let delta_rad = delta.to_radians();
    let denominator = delta_rad.cos() - x_par * sin_xi * cos_h;
    let delta_alpha_rad = (-x_par * sin_xi * sin_h).atan2(denominator); // (37)
    let delta_alpha = delta_alpha_rad.to_degrees();
    let alpha_prime = alpha + delta_alpha; // (38)
    let delta_prime_rad =
        ((delta_rad.sin() - y_par * sin_xi) * delta_alpha_rad.cos()).atan2(denominator); // (39)
    let delta_prime = delta_prime_rad.to_degrees();

    // §3.13: topocentric local hour angle.
    let h_prime = h - delta_alpha; // (40)

    // §3.14: topocentric zenith angle, with refraction.
    let (sin_hp, cos_hp) = h_prime.to_radians().sin_cos();
    let e0 = (phi_rad.sin() * delta_prime_rad.sin()
        + phi_rad.cos() * delta_prime_rad.cos() * cos_hp)
        .clamp(-1.0, 1.0)
        .asin()
        .to_degrees(); // (41)
    let delta_e = refraction_correction_deg(
        e0,
        observer.pressure_mbar,
        observer.temperature_c,
        atmos_refract_deg,
    ); // (42)
    let e = e0 + delta_e; // (43)
    let zenith = 90.0 - e; // (44)

    // §3.15: topocentric azimuth.
    let gamma = limit_degrees(
        sin_hp
            .atan2(cos_hp * phi_rad.sin() - delta_prime_rad.tan() * phi_rad.cos())
            .to_degrees(),
    ); // (45)
    let phi = compass_azimuth_from_astronomical(gamma); // (46)

    SpaIntermediates {
        jd,
        jde,
        jc,
        jce,
        jme,
        l,
        b,
        r_au,
        theta,
        beta,
        x0: x[0],
        x1: x[1],
        x2: x[2],
        x3: x[3],
        x4: x[4],
        delta_psi,
        delta_epsilon,
        epsilon0_arcsec,
        epsilon,
        delta_tau,
        lambda,
        nu0,
        nu,
        alpha,
        delta,
        h,
        xi,
        delta_alpha,
        alpha_prime,
        delta_prime,
        h_prime,
        e0,
        delta_e,
        e,
        zenith,
        gamma,
        phi,
    }
}

/// Converts the paper's topocentric **astronomers' azimuth** Γ (measured westward from
/// south: 0 = south, 90 = west) to a **compass bearing** Φ (measured eastward from north:
/// 0 = north, 90 = east), in [0, 360): Φ = Γ + 180, equation 46. The only place in this
/// module where the two conventions meet.
pub fn compass_azimuth_from_astronomical(gamma_deg: f64) -> f64 {
    limit_degrees(gamma_deg + 180.0)
}

/// The atmospheric refraction correction Δe in degrees for a geometric elevation `e0_deg`
/// (equation 42), zero while e0 < −(0.26667° + `atmos_refract_deg`) (the sun below the
/// horizon) or when the pressure is 0.
fn refraction_correction_deg(
    e0_deg: f64,
    pressure_mbar: f64,
    temperature_c: f64,
    atmos_refract_deg: f64,
) -> f64 {
    if e0_deg < -(SUN_RADIUS_DEG + atmos_refract_deg) {
        return 0.0;
    }
    // Past about e0 = −5.11° the formula's argument is singular; the rule above keeps
    // e0 far from it for any sensible `atmos_refract_deg`, and this guard for any other.
    if e0_deg <= -4.0 {
        return 0.0;
    }
    (pressure_mbar / 1010.0) * (283.0 / (273.0 + temperature_c)) * 1.02
        / (60.0 * (e0_deg + 10.3 / (e0_deg + 5.11)).to_radians().tan())
}

/// Reduces an angle in degrees to [0, 360) (the paper's "limit to the range 0° to 360°").
fn limit_degrees(degrees: f64) -> f64 {
    let r = degrees.rem_euclid(360.0);
    // `rem_euclid` can round a tiny negative input up to exactly 360.
    if r >= 360.0 {
        0.0
    } else {
        r
    }
}

/// Evaluates one of the paper's Earth periodic term series (§3.2, equations 9–11): for
/// each power i, Xi = Σ A cos(B + C·JME) over its rows, then
/// (X0 + X1·JME + X2·JME² + …) / 10⁸. Radians for L and B, astronomical units for R.
fn earth_series(series: &[&[[f64; 3]]], jme: f64) -> f64 {
    let sum = series.iter().rev().fold(0.0, |acc, rows| {
        let xi: f64 = rows.iter().map(|&[a, b, c]| a * (b + c * jme).cos()).sum();
        acc * jme + xi
    });
    sum / 1.0e8
}

/// The five nutation arguments X0–X4 in degrees (equations 15–19).
fn nutation_arguments(jce: f64) -> [f64; 5] {
    let cubic = |c0: f64, c1: f64, c2: f64, c3_divisor: f64| {
        c0 + jce * (c1 + jce * (c2 + jce / c3_divisor))
    };
    [
        cubic(297.850_36, 445_267.111_480, -0.001_914_2, 189_474.0), // (15)
        cubic(357.527_72, 35_999.050_340, -0.000_160_3, -300_000.0), // (16)
        cubic(134.962_98, 477_198.867_398, 0.008_697_2, 56_250.0),   // (17)
        cubic(93.271_91, 483_202.017_538, -0.003_682_5, 327_270.0),  // (18)
        cubic(125.044_52, -1_934.136_261, 0.002_070_8, 450_000.0),   // (19)
    ]
}

/// Nutation in longitude Δψ and in obliquity Δε, degrees (equations 20–23, Table A4.3).
fn nutation(jce: f64, x: &[f64; 5]) -> (f64, f64) {
    let mut sum_psi = 0.0;
    let mut sum_eps = 0.0;
    for (y, [a, b, c, d]) in NUTATION_TERMS.iter() {
        let argument: f64 = x.iter().zip(y).map(|(xj, &yj)| xj * f64::from(yj)).sum();
        let (sin_arg, cos_arg) = argument.to_radians().sin_cos();
        sum_psi += (a + b * jce) * sin_arg; // (20)
        sum_eps += (c + d * jce) * cos_arg; // (21)
    }
    // The table's units are 0.0001″; 36 000 000 = 3600 × 10 000.
    (sum_psi / 36_000_000.0, sum_eps / 36_000_000.0) // (22), (23)
}

/// Mean obliquity of the ecliptic ε0 in arc seconds, equation 24 (U = JME/10).
fn mean_obliquity_arcsec(jme: f64) -> f64 {
    const C: [f64; 11] = [
        84_381.448, -4_680.93, -1.55, 1_999.25, -51.38, -249.67, -39.05, 7.12, 27.87, 5.79, 2.45,
    ];
    let u = jme / 10.0;
    C.iter().rev().fold(0.0, |acc, &k| acc * u + k)
}

// ---------------------------------------------------------------------------------------
// Tables (the paper's appendix, Table A4.2: Earth periodic terms, rows A, B, C; and
// Table A4.3: periodic terms for the nutation)
// ---------------------------------------------------------------------------------------

const L0: [[f64; 3]; 64] = [
    [175347046.0, 0.0, 0.0],
    [3341656.0, 4.6692568, 6283.07585],
    [34894.0, 4.6261, 12566.1517],
    [3497.0, 2.7441, 5753.3849],
    [3418.0, 2.8289, 3.5231],
    [3136.0, 3.6277, 77713.7715],
    [2676.0, 4.4181, 7860.4194],
    [2343.0, 6.1352, 3930.2097],
    [1324.0, 0.7425, 11506.7698],
    [1273.0, 2.0371, 529.691],
    [1199.0, 1.1096, 1577.3435],
    [990.0, 5.233, 5884.927],
    [902.0, 2.045, 26.298],
    [857.0, 3.508, 398.149],
    [780.0, 1.179, 5223.694],
    [753.0, 2.533, 5507.553],
    [505.0, 4.583, 18849.228],
    [492.0, 4.205, 775.523],
    [357.0, 2.92, 0.067],
    [317.0, 5.849, 11790.629],
    [284.0, 1.899, 796.298],
    [271.0, 0.315, 10977.079],
    [243.0, 0.345, 5486.778],
    [206.0, 4.806, 2544.314],
    [205.0, 1.869, 5573.143],
    [202.0, 2.458, 6069.777],
    [156.0, 0.833, 213.299],
    [132.0, 3.411, 2942.463],
    [126.0, 1.083, 20.775],
    [115.0, 0.645, 0.98],
    [103.0, 0.636, 4694.003],
    [102.0, 0.976, 15720.839],
    [102.0, 4.267, 7.114],
    [99.0, 6.21, 2146.17],
    [98.0, 0.68, 155.42],
    [86.0, 5.98, 161000.69],
    [85.0, 1.3, 6275.96],
    [85.0, 3.67, 71430.7],
    [80.0, 1.81, 17260.15],
    [79.0, 3.04, 12036.46],
    [75.0, 1.76, 5088.63],
    [74.0, 3.5, 3154.69],
    [74.0, 4.68, 801.82],
    [70.0, 0.83, 9437.76],
    [62.0, 3.98, 8827.39],
    [61.0, 1.82, 7084.9],
    [57.0, 2.78, 6286.6],
    [56.0, 4.39, 14143.5],
    [56.0, 3.47, 6279.55],
    [52.0, 0.19, 12139.55],
    [52.0, 1.33, 1748.02],
    [51.0, 0.28, 5856.48],
    [49.0, 0.49, 1194.45],
    [41.0, 5.37, 8429.24],
    [41.0, 2.4, 19651.05],
    [39.0, 6.17, 10447.39],
    [37.0, 6.04, 10213.29],
    [37.0, 2.57, 1059.38],
    [36.0, 1.71, 2352.87],
    [36.0, 1.78, 6812.77],
    [33.0, 0.59, 17789.85],
    [30.0, 0.44, 83996.85],
    [30.0, 2.74, 1349.87],
    [25.0, 3.16, 4690.48],
];

const L1: [[f64; 3]; 34] = [
    [628331966747.0, 0.0, 0.0],
    [206059.0, 2.678235, 6283.07585],
    [4303.0, 2.6351, 12566.1517],
    [425.0, 1.59, 3.523],
    [119.0, 5.796, 26.298],
    [109.0, 2.966, 1577.344],
    [93.0, 2.59, 18849.23],
    [72.0, 1.14, 529.69],
    [68.0, 1.87, 398.15],
    [67.0, 4.41, 5507.55],
    [59.0, 2.89, 5223.69],
    [56.0, 2.17, 155.42],
    [45.0, 0.4, 796.3],
    [36.0, 0.47, 775.52],
    [29.0, 2.65, 7.11],
    [21.0, 5.34, 0.98],
    [19.0, 1.85, 5486.78],
    [19.0, 4.97, 213.3],
    [17.0, 2.99, 6275.96],
    [16.0, 0.03, 2544.31],
    [16.0, 1.43, 2146.17],
    [15.0, 1.21, 10977.08],
    [12.0, 2.83, 1748.02],
    [12.0, 3.26, 5088.63],
    [12.0, 5.27, 1194.45],
    [12.0, 2.08, 4694.0],
    [11.0, 0.77, 553.57],
    [10.0, 1.3, 6286.6],
    [10.0, 4.24, 1349.87],
    [9.0, 2.7, 242.73],
    [9.0, 5.64, 951.72],
    [8.0, 5.3, 2352.87],
    [6.0, 2.65, 9437.76],
    [6.0, 4.67, 4690.48],
];

const L2: [[f64; 3]; 20] = [
    [52919.0, 0.0, 0.0],
    [8720.0, 1.0721, 6283.0758],
    [309.0, 0.867, 12566.152],
    [27.0, 0.05, 3.52],
    [16.0, 5.19, 26.3],
    [16.0, 3.68, 155.42],
    [10.0, 0.76, 18849.23],
    [9.0, 2.06, 77713.77],
    [7.0, 0.83, 775.52],
    [5.0, 4.66, 1577.34],
    [4.0, 1.03, 7.11],
    [4.0, 3.44, 5573.14],
    [3.0, 5.14, 796.3],
    [3.0, 6.05, 5507.55],
    [3.0, 1.19, 242.73],
    [3.0, 6.12, 529.69],
    [3.0, 0.31, 398.15],
    [3.0, 2.28, 553.57],
    [2.0, 4.38, 5223.69],
    [2.0, 3.75, 0.98],
];

const L3: [[f64; 3]; 7] = [
    [289.0, 5.844, 6283.076],
    [35.0, 0.0, 0.0],
    [17.0, 5.49, 12566.15],
    [3.0, 5.2, 155.42],
    [1.0, 4.72, 3.52],
    [1.0, 5.3, 18849.23],
    [1.0, 5.97, 242.73],
];

// The paper's phase 3.142 (or 3.14) is a table value, not π: kept as printed.
#[allow(clippy::approx_constant)]
const L4: [[f64; 3]; 3] = [
    [114.0, 3.142, 0.0],
    [8.0, 4.13, 6283.08],
    [1.0, 3.84, 12566.15],
];

// The paper's phase 3.142 (or 3.14) is a table value, not π: kept as printed.
#[allow(clippy::approx_constant)]
const L5: [[f64; 3]; 1] = [[1.0, 3.14, 0.0]];

const B0: [[f64; 3]; 5] = [
    [280.0, 3.199, 84334.662],
    [102.0, 5.422, 5507.553],
    [80.0, 3.88, 5223.69],
    [44.0, 3.7, 2352.87],
    [32.0, 4.0, 1577.34],
];

const B1: [[f64; 3]; 2] = [[9.0, 3.9, 5507.55], [6.0, 1.73, 5223.69]];

const R0: [[f64; 3]; 40] = [
    [100013989.0, 0.0, 0.0],
    [1670700.0, 3.0984635, 6283.07585],
    [13956.0, 3.05525, 12566.1517],
    [3084.0, 5.1985, 77713.7715],
    [1628.0, 1.1739, 5753.3849],
    [1576.0, 2.8469, 7860.4194],
    [925.0, 5.453, 11506.77],
    [542.0, 4.564, 3930.21],
    [472.0, 3.661, 5884.927],
    [346.0, 0.964, 5507.553],
    [329.0, 5.9, 5223.694],
    [307.0, 0.299, 5573.143],
    [243.0, 4.273, 11790.629],
    [212.0, 5.847, 1577.344],
    [186.0, 5.022, 10977.079],
    [175.0, 3.012, 18849.228],
    [110.0, 5.055, 5486.778],
    [98.0, 0.89, 6069.78],
    [86.0, 5.69, 15720.84],
    [86.0, 1.27, 161000.69],
    [65.0, 0.27, 17260.15],
    [63.0, 0.92, 529.69],
    [57.0, 2.01, 83996.85],
    [56.0, 5.24, 71430.7],
    [49.0, 3.25, 2544.31],
    [47.0, 2.58, 775.52],
    [45.0, 5.54, 9437.76],
    [43.0, 6.01, 6275.96],
    [39.0, 5.36, 4694.0],
    [38.0, 2.39, 8827.39],
    [37.0, 0.83, 19651.05],
    [37.0, 4.9, 12139.55],
    [36.0, 1.67, 12036.46],
    [35.0, 1.84, 2942.46],
    [33.0, 0.24, 7084.9],
    [32.0, 0.18, 5088.63],
    [32.0, 1.78, 398.15],
    [28.0, 1.21, 6286.6],
    [28.0, 1.9, 6279.55],
    [26.0, 4.59, 10447.39],
];

// The paper's phase 3.142 (or 3.14) is a table value, not π: kept as printed.
#[allow(clippy::approx_constant)]
const R1: [[f64; 3]; 10] = [
    [103019.0, 1.10749, 6283.07585],
    [1721.0, 1.0644, 12566.1517],
    [702.0, 3.142, 0.0],
    [32.0, 1.02, 18849.23],
    [31.0, 2.84, 5507.55],
    [25.0, 1.32, 5223.69],
    [18.0, 1.42, 1577.34],
    [10.0, 5.91, 10977.08],
    [9.0, 1.42, 6275.96],
    [9.0, 0.27, 5486.78],
];

// The paper's phase 3.142 (or 3.14) is a table value, not π: kept as printed.
#[allow(clippy::approx_constant)]
const R2: [[f64; 3]; 6] = [
    [4359.0, 5.7846, 6283.0758],
    [124.0, 5.579, 12566.152],
    [12.0, 3.14, 0.0],
    [9.0, 3.63, 77713.77],
    [6.0, 1.87, 5573.14],
    [3.0, 5.47, 18849.23],
];

const R3: [[f64; 3]; 2] = [[145.0, 4.273, 6283.076], [7.0, 3.92, 12566.15]];

const R4: [[f64; 3]; 1] = [[4.0, 2.56, 6283.08]];

/// L0…L5 (radians × 10⁸ per JMEⁱ).
const L_TERMS: [&[[f64; 3]]; 6] = [&L0, &L1, &L2, &L3, &L4, &L5];
/// B0, B1 (radians × 10⁸ per JMEⁱ).
const B_TERMS: [&[[f64; 3]]; 2] = [&B0, &B1];
/// R0…R4 (AU × 10⁸ per JMEⁱ).
const R_TERMS: [&[[f64; 3]]; 5] = [&R0, &R1, &R2, &R3, &R4];

/// Table A4.3: multipliers Y0–Y4 of X0–X4, then a, b (Δψ, 0.0001″ and per JCE) and
/// c, d (Δε, 0.0001″ and per JCE).
#[rustfmt::skip]
const NUTATION_TERMS: [([i8; 5], [f64; 4]); 63] = [
    ([0, 0, 0, 0, 1], [-171996.0, -174.2, 92025.0, 8.9]),
    ([-2, 0, 0, 2, 2], [-13187.0, -1.6, 5736.0, -3.1]),
    ([0, 0, 0, 2, 2], [-2274.0, -0.2, 977.0, -0.5]),
    ([0, 0, 0, 0, 2], [2062.0, 0.2, -895.0, 0.5]),
    ([0, 1, 0, 0, 0], [1426.0, -3.4, 54.0, -0.1]),
    ([0, 0, 1, 0, 0], [712.0, 0.1, -7.0, 0.0]),
    ([-2, 1, 0, 2, 2], [-517.0, 1.2, 224.0, -0.6]),
    ([0, 0, 0, 2, 1], [-386.0, -0.4, 200.0, 0.0]),
    ([0, 0, 1, 2, 2], [-301.0, 0.0, 129.0, -0.1]),
    ([-2, -1, 0, 2, 2], [217.0, -0.5, -95.0, 0.3]),
    ([-2, 0, 1, 0, 0], [-158.0, 0.0, 0.0, 0.0]),
    ([-2, 0, 0, 2, 1], [129.0, 0.1, -70.0, 0.0]),
    ([0, 0, -1, 2, 2], [123.0, 0.0, -53.0, 0.0]),
    ([2, 0, 0, 0, 0], [63.0, 0.0, 0.0, 0.0]),
    ([0, 0, 1, 0, 1], [63.0, 0.1, -33.0, 0.0]),
    ([2, 0, -1, 2, 2], [-59.0, 0.0, 26.0, 0.0]),
    ([0, 0, -1, 0, 1], [-58.0, -0.1, 32.0, 0.0]),
    ([0, 0, 1, 2, 1], [-51.0, 0.0, 27.0, 0.0]),
    ([-2, 0, 2, 0, 0], [48.0, 0.0, 0.0, 0.0]),
    ([0, 0, -2, 2, 1], [46.0, 0.0, -24.0, 0.0]),
    ([2, 0, 0, 2, 2], [-38.0, 0.0, 16.0, 0.0]),
    ([0, 0, 2, 2, 2], [-31.0, 0.0, 13.0, 0.0]),
    ([0, 0, 2, 0, 0], [29.0, 0.0, 0.0, 0.0]),
    ([-2, 0, 1, 2, 2], [29.0, 0.0, -12.0, 0.0]),
    ([0, 0, 0, 2, 0], [26.0, 0.0, 0.0, 0.0]),
    ([-2, 0, 0, 2, 0], [-22.0, 0.0, 0.0, 0.0]),
    ([0, 0, -1, 2, 1], [21.0, 0.0, -10.0, 0.0]),
    ([0, 2, 0, 0, 0], [17.0, -0.1, 0.0, 0.0]),
    ([2, 0, -1, 0, 1], [16.0, 0.0, -8.0, 0.0]),
    ([-2, 2, 0, 2, 2], [-16.0, 0.1, 7.0, 0.0]),
    ([0, 1, 0, 0, 1], [-15.0, 0.0, 9.0, 0.0]),
    ([-2, 0, 1, 0, 1], [-13.0, 0.0, 7.0, 0.0]),
    ([0, -1, 0, 0, 1], [-12.0, 0.0, 6.0, 0.0]),
    ([0, 0, 2, -2, 0], [11.0, 0.0, 0.0, 0.0]),
    ([2, 0, -1, 2, 1], [-10.0, 0.0, 5.0, 0.0]),
    ([2, 0, 1, 2, 2], [-8.0, 0.0, 3.0, 0.0]),
    ([0, 1, 0, 2, 2], [7.0, 0.0, -3.0, 0.0]),
    ([-2, 1, 1, 0, 0], [-7.0, 0.0, 0.0, 0.0]),
    ([0, -1, 0, 2, 2], [-7.0, 0.0, 3.0, 0.0]),
    ([2, 0, 0, 2, 1], [-7.0, 0.0, 3.0, 0.0]),
    ([2, 0, 1, 0, 0], [6.0, 0.0, 0.0, 0.0]),
    ([-2, 0, 2, 2, 2], [6.0, 0.0, -3.0, 0.0]),
    ([-2, 0, 1, 2, 1], [6.0, 0.0, -3.0, 0.0]),
    ([2, 0, -2, 0, 1], [-6.0, 0.0, 3.0, 0.0]),
    ([2, 0, 0, 0, 1], [-6.0, 0.0, 3.0, 0.0]),
    ([0, -1, 1, 0, 0], [5.0, 0.0, 0.0, 0.0]),
    ([-2, -1, 0, 2, 1], [-5.0, 0.0, 3.0, 0.0]),
    ([-2, 0, 0, 0, 1], [-5.0, 0.0, 3.0, 0.0]),
    ([0, 0, 2, 2, 1], [-5.0, 0.0, 3.0, 0.0]),
    ([-2, 0, 2, 0, 1], [4.0, 0.0, 0.0, 0.0]),
    ([-2, 1, 0, 2, 1], [4.0, 0.0, 0.0, 0.0]),
    ([0, 0, 1, -2, 0], [4.0, 0.0, 0.0, 0.0]),
    ([-1, 0, 1, 0, 0], [-4.0, 0.0, 0.0, 0.0]),
    ([-2, 1, 0, 0, 0], [-4.0, 0.0, 0.0, 0.0]),
    ([1, 0, 0, 0, 0], [-4.0, 0.0, 0.0, 0.0]),
    ([0, 0, 1, 2, 0], [3.0, 0.0, 0.0, 0.0]),
    ([0, 0, -2, 2, 2], [-3.0, 0.0, 0.0, 0.0]),
    ([-1, -1, 1, 0, 0], [-3.0, 0.0, 0.0, 0.0]),
    ([0, 1, 1, 0, 0], [-3.0, 0.0, 0.0, 0.0]),
    ([0, -1, 1, 2, 2], [-3.0, 0.0, 0.0, 0.0]),
    ([2, -1, -1, 2, 2], [-3.0, 0.0, 0.0, 0.0]),
    ([0, 0, 3, 2, 2], [-3.0, 0.0, 0.0, 0.0]),
    ([2, -1, 0, 2, 2], [-3.0, 0.0, 0.0, 0.0]),
];

#[cfg(test)]
mod tests {
    use super::*;

    fn at(year: i32, month: u32, day: u32, hour: u32, minute: u32, second: f64) -> UtcDateTime {
        UtcDateTime::new(year, month, day, hour, minute, second).unwrap()
    }

    fn observer(lat: f64, lon: f64, elevation_m: f64, pressure: f64, temp_c: f64) -> Observer {
        Observer::new(lat, lon, elevation_m, pressure, temp_c).unwrap()
    }

    #[track_caller]
    fn assert_close(actual: f64, expected: f64, tolerance: f64, what: &str) {
        assert!(
            (actual - expected).abs() <= tolerance,
            "{what}: got {actual}, expected {expected} ± {tolerance} (off by {:e})",
            actual - expected
        );
    }

    /// `a − b` wrapped into (−180, 180].
    fn angle_difference(a: f64, b: f64) -> f64 {
        let d = (a - b).rem_euclid(360.0);
        if d > 180.0 {
            d - 360.0
        } else {
            d
        }
    }

    /// The paper's example (§A.5 / Table A5.1): 2003-10-17 12:30:30 at UTC−7, Golden CO.
    fn paper_example() -> (UtcDateTime, Observer) {
        let time = UtcDateTime::from_local(2003, 10, 17, 12, 30, 30.0, -7 * 60).unwrap();
        (time, observer(39.742476, -105.1786, 1830.14, 820.0, 11.0))
    }

    /// The moment near `start` when the sun crosses the observer's meridian (topocentric
    /// hour angle H′ = 0), found by Newton steps on H′ (≈ 360° per day).
    fn local_transit(start: UtcDateTime, obs: &Observer, delta_t_s: f64) -> UtcDateTime {
        let mut t = start;
        for _ in 0..8 {
            let hp = spa_intermediates(&t, obs, delta_t_s, DEFAULT_ATMOS_REFRACT_DEG).h_prime;
            let step_s = -angle_difference(hp, 0.0) / 360.0 * SECONDS_PER_DAY;
            t = t.plus_seconds(step_s).unwrap();
        }
        t
    }

    // --- The paper's worked example ----------------------------------------------------

    #[test]
    fn paper_example_intermediates_match_table_a5_2() {
        let (time, obs) = paper_example();
        let i = spa_intermediates(&time, &obs, 67.0, DEFAULT_ATMOS_REFRACT_DEG);
        // Table A5.2 of the paper (values printed there, to the paper's precision).
        assert_close(i.jd, 2_452_930.312847, 5e-7, "JD");
        assert_close(i.l, 24.018_261_691_7, 5e-11, "L");
        assert_close(i.b, -0.000_101_121_9, 5e-11, "B");
        assert_close(i.r_au, 0.996_542_297_4, 5e-11, "R");
        assert_close(i.theta, 204.018_261_691_7, 5e-11, "Θ");
        assert_close(i.beta, 0.000_101_121_9, 5e-11, "β");
        assert_close(i.delta_psi, -0.003_998_40, 5e-9, "Δψ");
        assert_close(i.delta_epsilon, 0.001_666_57, 5e-9, "Δε");
        assert_close(i.epsilon, 23.440_465, 5e-7, "ε");
        assert_close(i.lambda, 204.008_551_928_1, 5e-11, "λ");
        assert_close(i.alpha, 202.227_41, 5e-6, "α");
        assert_close(i.delta, -9.314_34, 5e-6, "δ");
        // The paper prints H = 11.105900; NREL's reference code prints 11.105902.
        assert_close(i.h, 11.105_902, 5e-6, "H");
        assert_close(i.alpha_prime, 202.227_04, 5e-6, "α′");
        assert_close(i.delta_prime, -9.316_179, 5e-7, "δ′");
        // The paper prints H′ = 11.10629, but its own H − Δα = 11.105902 + 0.000369 gives
        // 11.106271; the tolerance spans both.
        assert_close(i.h_prime, 11.106_27, 3e-5, "H′");
        assert_close(i.e, 39.888_378, 5e-7, "e");
        assert_close(i.zenith, 50.111_62, 5e-6, "θ");
        assert_close(i.phi, 194.340_24, 5e-6, "Φ");
        // Further intermediates as listed with the example by NREL's reference code and by
        // pvlib's tests of it (JC, JCE, JME, X0–X4, ε0, Δτ, ν0, ν, ξ, Δα, e0, Δe, Γ).
        assert_close(i.jc, 0.037_927_798_7, 5e-11, "JC");
        assert_close(i.jde, 2_452_930.313_623, 5e-7, "JDE");
        assert_close(i.jce, 0.037_927_819_9, 5e-11, "JCE");
        assert_close(i.jme, 0.003_792_781_99, 5e-12, "JME");
        assert_close(i.x0, 17_185.861_179, 5e-7, "X0");
        assert_close(i.x1, 1_722.893_218, 5e-7, "X1");
        assert_close(i.x2, 18_234.075_703, 5e-7, "X2");
        assert_close(i.x3, 18_420.071_012, 5e-7, "X3");
        assert_close(i.x4, 51.686_951, 5e-7, "X4");
        assert_close(i.epsilon0_arcsec, 84_379.672_625, 5e-7, "ε0");
        assert_close(i.delta_tau, -0.005_711, 5e-7, "Δτ");
        // (ν0 is listed as 318.515579, about 7e-7° above ν − Δψ cos ε of the listed ν.)
        assert_close(i.nu0, 318.515_579, 1e-6, "ν0");
        assert_close(i.nu, 318.511_910, 5e-7, "ν");
        assert_close(i.xi, 0.002_451, 5e-7, "ξ");
        assert_close(i.delta_alpha, -0.000_369, 5e-7, "Δα");
        assert_close(i.e0, 39.872_046, 5e-7, "e0");
        assert_close(i.delta_e, 0.016_332, 5e-7, "Δe");
        assert_close(i.gamma, 14.340_241, 5e-7, "Γ");
        // NREL's reference code (spa_tester.c) prints zenith 50.111622, azimuth 194.340241.
        assert_close(i.zenith, 50.111_622, 5e-7, "zenith (spa.c)");
        assert_close(i.phi, 194.340_241, 5e-7, "azimuth (spa.c)");
    }

    #[test]
    fn paper_example_through_the_public_api() {
        let (time, obs) = paper_example();
        assert_eq!(time.to_iso8601(), "2003-10-17T19:30:30Z");
        let p = spa(&time, &obs, 67.0);
        assert_close(p.zenith_deg, 50.111_62, 1e-5, "zenith");
        assert_close(p.azimuth_deg, 194.340_24, 1e-5, "azimuth");
        assert_close(
            p.zenith_no_refraction_deg,
            90.0 - 39.872_046,
            1e-6,
            "zenith e0",
        );
        assert_close(p.elevation_deg(), 39.888_378, 1e-6, "elevation");
        assert_close(
            p.elevation_no_refraction_deg(),
            39.872_046,
            1e-6,
            "elevation e0",
        );
        // The same instant from strings and from ISO 8601 with an offset.
        let from_strs = UtcDateTime::from_strs("2003-10-17", "12:30:30", -420).unwrap();
        assert_eq!(from_strs, time);
        let parsed = UtcDateTime::parse_iso8601("2003-10-17T12:30:30-07:00").unwrap();
        assert_eq!(parsed, time);
        assert_eq!(spa(&parsed, &obs, 67.0), p);
    }

    #[test]
    fn paper_example_sunrise_follows_the_horizon_rule() {
        // NREL's spa_tester.c prints "Sunrise: 06:12:43 Local Time" for the example; SPA's
        // sunrise is when the centre's geometric elevation e0 is −(0.26667° + 0.5667°).
        let (_, obs) = paper_example();
        let sunrise = UtcDateTime::from_local(2003, 10, 17, 6, 12, 43.0, -420).unwrap();
        let p = spa(&sunrise, &obs, 67.0);
        assert_close(
            p.elevation_no_refraction_deg(),
            -0.833_37,
            0.01,
            "e0 at sunrise",
        );
        // pvlib-python 0.16.1 (pvlib.spa.solar_position_numpy) gives 90.8372745 here.
        assert_close(
            p.zenith_no_refraction_deg,
            90.837_274_5,
            1e-6,
            "zenith at sunrise",
        );
        // Just below the rule's threshold: no refraction, zenith = geometric zenith.
        assert_eq!(p.zenith_deg, p.zenith_no_refraction_deg);
        // A minute later the sun is up and refraction lifts it by about half a degree.
        let later = spa(&sunrise.plus_seconds(60.0).unwrap(), &obs, 67.0);
        let lift = later.zenith_no_refraction_deg - later.zenith_deg;
        assert!(
            (0.3..0.6).contains(&lift),
            "refraction at the horizon {lift}"
        );
    }

    // --- Julian day -----------------------------------------------------------------------

    #[test]
    fn julian_day_matches_the_papers_table_a4_1() {
        // Table A4.1 of the paper (after Meeus), Gregorian entries.
        let cases = [
            (at(2000, 1, 1, 12, 0, 0.0), 2_451_545.0),
            (at(1999, 1, 1, 0, 0, 0.0), 2_451_179.5),
            (at(1987, 1, 27, 0, 0, 0.0), 2_446_822.5),
            (at(1987, 6, 19, 12, 0, 0.0), 2_446_966.0),
            (at(1988, 1, 27, 0, 0, 0.0), 2_447_187.5),
            (at(1988, 6, 19, 12, 0, 0.0), 2_447_332.0),
            (at(1900, 1, 1, 0, 0, 0.0), 2_415_020.5),
            (at(1600, 1, 1, 0, 0, 0.0), 2_305_447.5),
            (at(1600, 12, 31, 0, 0, 0.0), 2_305_812.5),
        ];
        for (time, jd) in cases {
            assert_eq!(time.julian_day(), jd, "{time}");
        }
    }

    #[test]
    fn julian_day_agrees_with_a_plain_day_count() {
        // Equation 4 against days since 1970-01-01 (JD 2440587.5) over the whole range.
        let mut year = MIN_YEAR;
        while year <= MAX_YEAR {
            for (month, day) in [(1, 1), (2, 28), (3, 1), (7, 15), (12, 31)] {
                let t = at(year, month, day, 18, 0, 0.0);
                let count = days_from_civil(i64::from(year), month, day) as f64;
                assert_eq!(t.julian_day(), 2_440_587.5 + count + 0.75, "{t}");
            }
            year += 37;
        }
        let leap = at(2024, 2, 29, 0, 0, 0.0).julian_day();
        assert_eq!(at(2024, 3, 1, 0, 0, 0.0).julian_day() - leap, 1.0);
    }

    // --- Azimuth convention and refraction ------------------------------------------------

    #[test]
    fn compass_azimuth_from_astronomical_converts_south_west_to_north_east() {
        // Γ: 0 south, 90 west, 180 north, 270 east  →  Φ: 180, 270, 0, 90.
        assert_eq!(compass_azimuth_from_astronomical(0.0), 180.0);
        assert_eq!(compass_azimuth_from_astronomical(90.0), 270.0);
        assert_eq!(compass_azimuth_from_astronomical(180.0), 0.0);
        assert_eq!(compass_azimuth_from_astronomical(270.0), 90.0);
        assert_close(
            compass_azimuth_from_astronomical(14.340_241),
            194.340_241,
            1e-12,
            "ex",
        );
        assert_close(
            compass_azimuth_from_astronomical(359.5),
            179.5,
            1e-12,
            "wrap",
        );
        assert_close(
            compass_azimuth_from_astronomical(-90.0),
            90.0,
            1e-12,
            "negative",
        );
        assert_close(
            compass_azimuth_from_astronomical(540.0),
            0.0,
            1e-12,
            "over 360",
        );
        for k in 0..3600 {
            let phi = compass_azimuth_from_astronomical(f64::from(k) * 0.1 - 180.0);
            assert!((0.0..360.0).contains(&phi), "{phi}");
        }
        // The example's sun (before noon, azimuth 194°) is a little west of south in the
        // paper's frame (Γ = 14.3° westward of south) and so at a bearing just past 180°.
        let (time, obs) = paper_example();
        let i = spa_intermediates(&time, &obs, 67.0, DEFAULT_ATMOS_REFRACT_DEG);
        assert_eq!(i.phi, compass_azimuth_from_astronomical(i.gamma));
    }

    #[test]
    fn refraction_formula_and_the_below_horizon_rule() {
        let threshold = -(SUN_RADIUS_DEG + DEFAULT_ATMOS_REFRACT_DEG);
        // Equation 42 at e0 = 0, P = 1010 mbar, T = 10 °C: 1.02 / (60 tan(10.3/5.11 °)).
        let expected = 1.02 / (60.0 * (10.3_f64 / 5.11).to_radians().tan());
        assert_close(
            refraction_correction_deg(0.0, 1010.0, 10.0, 0.5667),
            expected,
            1e-15,
            "0",
        );
        assert_close(expected, 0.4831, 1e-4, "horizon refraction ≈ 29′");
        // Scales with P / (273 + T).
        let thin = refraction_correction_deg(0.0, 505.0, 10.0, 0.5667);
        assert_close(thin, expected / 2.0, 1e-15, "half the pressure");
        // At the zenith it is tiny (the formula's tangent passes 90° just below the
        // zenith, leaving −3e-5° there, as in the paper); below the threshold and with
        // no air it is zero.
        assert!(refraction_correction_deg(90.0, 1010.0, 10.0, 0.5667).abs() < 1e-4);
        assert!(refraction_correction_deg(threshold, 1010.0, 10.0, 0.5667) > 0.5);
        assert_eq!(
            refraction_correction_deg(threshold - 1e-9, 1010.0, 10.0, 0.5667),
            0.0
        );
        assert_eq!(refraction_correction_deg(-30.0, 1010.0, 10.0, 0.5667), 0.0);
        assert_eq!(refraction_correction_deg(10.0, 0.0, 10.0, 0.5667), 0.0);
        // Decreasing with elevation above the horizon.
        let mut previous = f64::INFINITY;
        for k in 0..=89 {
            let r = refraction_correction_deg(f64::from(k), 1013.25, 15.0, 0.5667);
            assert!(r < previous && r >= 0.0, "{k}: {r}");
            previous = r;
        }
        // Through the public API: with P = 0 both zeniths agree.
        let (time, _) = paper_example();
        let vacuum = observer(39.742476, -105.1786, 1830.14, 0.0, 11.0);
        let p = spa(&time, &vacuum, 67.0);
        assert_eq!(p.zenith_deg, p.zenith_no_refraction_deg);
    }

    // --- Equinoxes, solstices and noon ----------------------------------------------------

    #[test]
    fn equinox_and_solstice_instants_of_2022() {
        // Instants (UT) from the NASA/JPL DE405-based table at
        // neoprogrammics.com/equinoxes_and_solstices_calculator (2022, TT − UT = 69 s):
        // JD_UT 2459659.14819135, 2459751.88461445, 2459845.54474215, 2459935.40848502.
        let events = [
            (at(2022, 3, 20, 15, 33, 23.73), 0.0),
            (at(2022, 6, 21, 9, 13, 50.69), 90.0),
            (at(2022, 9, 23, 1, 4, 25.72), 180.0),
            (at(2022, 12, 21, 21, 48, 13.11), 270.0),
        ];
        let greenwich = observer(51.4769, 0.0, 0.0, 1013.25, 10.0);
        for (time, longitude) in events {
            let i = spa_intermediates(&time, &greenwich, 69.2, DEFAULT_ATMOS_REFRACT_DEG);
            // The apparent longitude λ is 0/90/180/270° at these instants (the sun moves
            // ~0.00001°/s, so 0.0005° allows the two ephemerides ~45 s of disagreement).
            assert_close(angle_difference(i.lambda, longitude), 0.0, 5e-4, "λ");
            // Declination 0 at the equinoxes, ±ε at the solstices (β ≈ 0).
            let expected_delta = i.epsilon * longitude.to_radians().sin();
            assert_close(i.delta, expected_delta, 5e-4, &format!("δ at {time}"));
        }
        // ε itself is about 23.436° in 2022 (84381.448″ − 46.8″ per century from J2000).
        let i = spa_intermediates(&events[1].0, &greenwich, 69.2, DEFAULT_ATMOS_REFRACT_DEG);
        assert_close(i.epsilon, 23.4362, 3e-3, "ε 2022");
        assert_close(i.delta, 23.436, 3e-3, "δ June solstice");
    }

    #[test]
    fn sun_at_the_zenith_of_the_subsolar_point() {
        // At the equinox the subsolar point is on the equator, at the solstices on the
        // tropics (latitude = δ); its longitude is where H = 0: σ = α − ν (equation 32).
        let greenwich = observer(0.0, 0.0, 0.0, 1013.25, 15.0);
        for time in [
            at(2022, 3, 20, 15, 33, 23.73),
            at(2022, 6, 21, 9, 13, 50.69),
        ] {
            let i = spa_intermediates(&time, &greenwich, 69.2, DEFAULT_ATMOS_REFRACT_DEG);
            let longitude = angle_difference(i.alpha, i.nu);
            let under_sun = observer(i.delta, longitude, 0.0, 1013.25, 15.0);
            let p = spa(&time, &under_sun, 69.2);
            // Parallax vanishes overhead; the residual is the ε-δ / β level and rounding.
            assert!(p.zenith_no_refraction_deg < 1e-4, "{time}: {p:?}");
            assert!(p.zenith_deg < 1e-4, "{time}: {p:?}");
        }
    }

    #[test]
    fn noon_zenith_is_latitude_minus_declination() {
        // At the meridian transit (H′ = 0) equation 41 reduces to e0 = 90° − |φ − δ′|.
        let days = [
            at(2022, 3, 20, 12, 0, 0.0),
            at(2022, 6, 21, 12, 0, 0.0),
            at(2022, 12, 21, 12, 0, 0.0),
        ];
        for day in days {
            for latitude in [-78.2, -33.87, -23.44, 0.0, 23.44, 39.74, 51.48, 66.56] {
                let obs = observer(latitude, 10.0, 0.0, 1013.25, 15.0);
                let noon = local_transit(day.plus_seconds(-2400.0).unwrap(), &obs, 69.2);
                let i = spa_intermediates(&noon, &obs, 69.2, DEFAULT_ATMOS_REFRACT_DEG);
                assert!(
                    angle_difference(i.h_prime, 0.0).abs() < 1e-6,
                    "{noon} {latitude}"
                );
                let expected = (latitude - i.delta_prime).abs();
                assert_close(
                    90.0 - i.e0,
                    expected,
                    1e-9,
                    &format!("noon {noon} φ {latitude}"),
                );
                // North of the sun the noon sun bears south (180°), south of it north (0°).
                let bearing = i.phi;
                if latitude > i.delta_prime + 0.5 {
                    assert_close(angle_difference(bearing, 180.0), 0.0, 1e-6, "south");
                } else if latitude < i.delta_prime - 0.5 {
                    assert_close(angle_difference(bearing, 0.0), 0.0, 1e-6, "north");
                }
            }
        }
        // Near-zenith noons: the tropics at their solstices, the equator at the equinox.
        for (day, latitude) in [(days[1], 23.44), (days[2], -23.44), (days[0], 0.0)] {
            let obs = observer(latitude, 10.0, 0.0, 1013.25, 15.0);
            let noon = local_transit(day, &obs, 69.2);
            let p = spa(&noon, &obs, 69.2);
            assert!(p.zenith_no_refraction_deg < 0.5, "{noon} {latitude}: {p:?}");
        }
    }

    #[test]
    fn matches_an_independent_implementation() {
        // Values computed with pvlib-python 0.16.1, `pvlib.spa.solar_position_numpy`
        // (an independent implementation of the same paper; atmos_refract 0.5667). Each row:
        // UTC time, lat, lon, elevation m, pressure mbar, temperature °C, ΔT s →
        // refracted zenith, geometric zenith, compass azimuth.
        type Case = ((i32, u32, u32, u32, u32), [f64; 6], [f64; 3]);
        #[rustfmt::skip]
        let cases: [Case; 12] = [
            ((2022, 3, 20, 12, 0), [0.0, 0.0, 0.0, 1013.25, 15.0, 69.2],
                [1.8656284, 1.8661421, 91.7975540]),
            ((2022, 6, 21, 12, 0), [23.44, 0.0, 0.0, 1013.25, 15.0, 69.2],
                [0.4171130, 0.4172032, 90.2177616]),
            ((2022, 12, 21, 12, 0), [-23.44, 0.0, 0.0, 1013.25, 15.0, 69.2],
                [0.4519201, 0.4520205, 270.2155388]),
            ((2024, 6, 21, 0, 0), [78.2232, 15.6267, 10.0, 1013.0, 5.0, 69.2],
                [77.8814109, 77.9587975, 14.2141658]),
            ((2024, 12, 21, 11, 0), [78.2232, 15.6267, 10.0, 1013.0, -10.0, 69.2],
                [101.6658627, 101.6658627, 180.9921632]),
            ((2024, 12, 21, 2, 0), [-33.8688, 151.2093, 58.0, 1013.0, 22.0, 69.2],
                [10.5323705, 10.5353766, 351.4983253]),
            ((2024, 6, 21, 2, 0), [-33.8688, 151.2093, 58.0, 1013.0, 13.0, 69.2],
                [57.2873209, 57.3133416, 359.1809220]),
            ((2024, 1, 1, 0, 0), [-17.0, 180.0, 0.0, 1010.0, 25.0, 69.2],
                [6.1000256, 6.1017185, 173.3221564]),
            ((2024, 1, 1, 0, 0), [-17.0, -180.0, 0.0, 1010.0, 25.0, 69.2],
                [6.1000256, 6.1017185, 173.3221564]),
            ((1950, 1, 1, 12, 0), [51.4769, -0.0005, 46.0, 1010.0, 10.0, 29.1],
                [74.4553480, 74.5146910, 179.1695678]),
            ((2100, 6, 21, 12, 0), [51.4769, -0.0005, 46.0, 1010.0, 10.0, 203.0],
                [28.0437618, 28.0527625, 179.0190543]),
            ((2024, 12, 21, 9, 0), [-90.0, 0.0, 2835.0, 680.0, -28.0, 69.2],
                [66.5339109, 66.5638908, 44.5572829]),
        ];
        for ((y, mo, d, h, mi), [lat, lon, el, p, t, dt], [zen, zen0, az]) in cases {
            let time = at(y, mo, d, h, mi, 0.0);
            let got = spa(&time, &observer(lat, lon, el, p, t), dt);
            let what = format!("{time} at ({lat}, {lon})");
            assert_close(got.zenith_deg, zen, 2e-7, &format!("zenith {what}"));
            assert_close(
                got.zenith_no_refraction_deg,
                zen0,
                2e-7,
                &format!("zenith0 {what}"),
            );
            assert_close(
                angle_difference(got.azimuth_deg, az),
                0.0,
                2e-6,
                &format!("az {what}"),
            );
        }
    }

    // --- Places and years -----------------------------------------------------------------

    /// Elevations (refracted, geometric) every 10 minutes over one UTC day.
    fn day_of_elevations(day: UtcDateTime, obs: &Observer) -> Vec<SolarPosition> {
        (0..144)
            .map(|k| spa(&day.plus_seconds(600.0 * f64::from(k)).unwrap(), obs, 69.2))
            .collect()
    }

    #[test]
    fn polar_day_in_longyearbyen() {
        // Longyearbyen, Svalbard (78.2232° N, 15.6267° E): midnight sun in late June.
        // Noon elevation ≈ 90 − φ + δ ≈ 35.2°, midnight ≈ δ − (90 − φ) ≈ 11.7°.
        let obs = observer(78.2232, 15.6267, 10.0, 1013.0, 5.0);
        let day = day_of_elevations(at(2024, 6, 21, 0, 0, 0.0), &obs);
        let lowest = day
            .iter()
            .map(|p| p.elevation_no_refraction_deg())
            .fold(f64::MAX, f64::min);
        let highest = day
            .iter()
            .map(|p| p.elevation_no_refraction_deg())
            .fold(f64::MIN, f64::max);
        assert!(lowest > 11.0 && lowest < 12.0, "lowest {lowest}");
        assert!(highest > 34.8 && highest < 35.3, "highest {highest}");
        assert!(day
            .iter()
            .all(|p| p.elevation_deg() > p.elevation_no_refraction_deg()));
        // The sun goes all the way round: azimuths in every quadrant.
        for quadrant in 0..4 {
            let lo = 90.0 * f64::from(quadrant);
            assert!(
                day.iter().any(|p| (lo..lo + 90.0).contains(&p.azimuth_deg)),
                "{quadrant}"
            );
        }
    }

    #[test]
    fn polar_night_in_longyearbyen() {
        // Late December: the sun stays below the horizon all day, highest ≈ −11.7° at noon,
        // and (below −0.83°) no refraction is applied.
        let obs = observer(78.2232, 15.6267, 10.0, 1013.0, -10.0);
        let day = day_of_elevations(at(2024, 12, 21, 0, 0, 0.0), &obs);
        let highest = day
            .iter()
            .map(|p| p.elevation_deg())
            .fold(f64::MIN, f64::max);
        assert!(highest < -11.0 && highest > -12.0, "highest {highest}");
        assert!(day
            .iter()
            .all(|p| p.zenith_deg == p.zenith_no_refraction_deg));
    }

    #[test]
    fn date_line_longitudes_plus_and_minus_180_agree() {
        let time = at(2024, 1, 1, 0, 0, 0.0);
        for lat in [-60.0, -17.0, 0.0, 52.0] {
            let east = spa(&time, &observer(lat, 180.0, 0.0, 1010.0, 25.0), 69.2);
            let west = spa(&time, &observer(lat, -180.0, 0.0, 1010.0, 25.0), 69.2);
            assert_close(east.zenith_deg, west.zenith_deg, 1e-9, "zenith");
            assert_close(
                angle_difference(east.azimuth_deg, west.azimuth_deg),
                0.0,
                1e-9,
                "az",
            );
            // And it is continuous across the line.
            let near_east = spa(&time, &observer(lat, 179.9999, 0.0, 1010.0, 25.0), 69.2);
            let near_west = spa(&time, &observer(lat, -179.9999, 0.0, 1010.0, 25.0), 69.2);
            assert_close(
                near_east.zenith_deg,
                near_west.zenith_deg,
                2e-4,
                "zenith across",
            );
        }
        // Local noon of 2024-01-01 at 180° is 00:00 UTC (give or take the equation of time,
        // +3.3 min then): the sun is near the meridian, north of Fiji's latitude.
        let fiji = spa(&time, &observer(-17.0, 180.0, 0.0, 1010.0, 25.0), 69.2);
        assert!(fiji.zenith_deg < 7.0, "{fiji:?}");
    }

    #[test]
    fn sydney_sees_the_noon_sun_to_the_north() {
        let obs = observer(-33.8688, 151.2093, 58.0, 1013.0, 20.0);
        for (day, noon_elevation) in [
            (at(2024, 6, 21, 0, 0, 0.0), 90.0 - 33.8688 - 23.44),
            (at(2024, 12, 21, 0, 0, 0.0), 90.0 - 33.8688 + 23.44),
        ] {
            // Local noon at 151.2° E is near 01:55 UTC; find the transit precisely.
            let noon = local_transit(day.plus_seconds(6900.0).unwrap(), &obs, 69.2);
            assert_eq!(
                (noon.year(), noon.month(), noon.day()),
                (day.year(), day.month(), day.day())
            );
            assert!(noon.hour() == 1 || noon.hour() == 2, "{noon}");
            let p = spa(&noon, &obs, 69.2);
            assert!(
                p.azimuth_deg < 1e-6 || p.azimuth_deg > 360.0 - 1e-6,
                "{p:?}"
            );
            assert_close(
                p.elevation_no_refraction_deg(),
                noon_elevation,
                0.05,
                "noon elevation",
            );
            // In the morning the sun is in the (north-)east, in the afternoon in the west.
            let morning = spa(&noon.plus_seconds(-3.0 * 3600.0).unwrap(), &obs, 69.2);
            let afternoon = spa(&noon.plus_seconds(3.0 * 3600.0).unwrap(), &obs, 69.2);
            assert!((0.0..180.0).contains(&morning.azimuth_deg), "{morning:?}");
            assert!(
                (180.0..360.0).contains(&afternoon.azimuth_deg),
                "{afternoon:?}"
            );
        }
    }

    #[test]
    fn years_1950_and_2100_stay_finite_and_sensible() {
        let obs = observer(51.4769, -0.0005, 46.0, 1010.0, 10.0);
        for year in [1950, 2100] {
            let start = at(year, 1, 1, 12, 0, 0.0);
            let delta_t = delta_t_estimate(f64::from(year));
            let mut max_declination = f64::MIN;
            let mut min_declination = f64::MAX;
            let mut epsilon = 0.0;
            for day in 0..365 {
                let t = start
                    .plus_seconds(SECONDS_PER_DAY * f64::from(day))
                    .unwrap();
                let i = spa_intermediates(&t, &obs, delta_t, DEFAULT_ATMOS_REFRACT_DEG);
                for v in [i.zenith, i.e0, i.phi, i.alpha, i.delta, i.r_au] {
                    assert!(v.is_finite(), "{t}: {i:?}");
                }
                assert!((0.983..1.017).contains(&i.r_au), "{t}: R {}", i.r_au);
                assert!((0.0..360.0).contains(&i.phi));
                max_declination = max_declination.max(i.delta);
                min_declination = min_declination.min(i.delta);
                epsilon = i.epsilon;
            }
            // The declination swings between ±ε; ε shrinks by ~47″ a century (equation 24):
            // ≈ 23.446° in 1950, ≈ 23.426° in 2100 (plus nutation, ≤ 0.003°).
            let expected_epsilon = if year == 1950 { 23.4458 } else { 23.4263 };
            assert_close(epsilon, expected_epsilon, 3e-3, "ε");
            assert_close(max_declination, epsilon, 0.01, "max δ");
            assert_close(min_declination, -epsilon, 0.01, "min δ");
        }
    }

    #[test]
    fn poles_see_the_declination_as_elevation() {
        // At φ = ±90° the geometric elevation equals ±δ′ and the sun circles the horizon.
        let time = at(2024, 12, 21, 9, 0, 0.0);
        for lat in [90.0, -90.0] {
            let obs = observer(lat, 0.0, 0.0, 1013.25, -20.0);
            let i = spa_intermediates(&time, &obs, 69.2, DEFAULT_ATMOS_REFRACT_DEG);
            assert_close(i.e0, lat.signum() * i.delta_prime, 1e-9, "pole elevation");
            assert!(i.phi.is_finite());
        }
    }

    // --- ΔT --------------------------------------------------------------------------------

    #[test]
    fn delta_t_estimate_matches_espenak_meeus() {
        // The polynomials' own anchor values (t = 0 of each segment).
        assert_close(delta_t_estimate(1950.0), 29.07, 1e-12, "1950");
        assert_close(delta_t_estimate(1975.0), 45.45, 1e-12, "1975");
        assert_close(delta_t_estimate(2000.0), 63.86, 1e-12, "2000");
        assert_close(delta_t_estimate(1920.0), 21.20, 1e-12, "1920");
        // Measured ΔT (IERS/USNO): 1950.0 29.15 s, 1980.0 50.54 s, 2000.0 63.83 s,
        // 2003 ≈ 64.5 s, 2020 ≈ 69.4 s; the fits track them within ~1 s until the 2005+
        // extrapolation, which runs a few seconds high by the 2020s.
        assert_close(delta_t_estimate(1980.0), 50.54, 1.0, "1980");
        assert_close(delta_t_estimate(2003.79), 64.5, 1.0, "2003");
        let d2024 = delta_t_estimate(2024.5);
        assert!((69.0..76.0).contains(&d2024), "2024: {d2024}");
        // The 2050–2150 bridge joins both neighbours (Espenak & Meeus built it to).
        assert_close(
            delta_t_estimate(2050.0 - 1e-9),
            delta_t_estimate(2050.0),
            0.01,
            "2050",
        );
        assert_close(
            delta_t_estimate(2150.0 - 1e-9),
            delta_t_estimate(2150.0),
            0.01,
            "2150",
        );
        // Every segment boundary from 1600 on is continuous to within ~1.5 s, and the
        // values grow sensibly over 1950–2150.
        for boundary in [
            1600.0, 1700.0, 1800.0, 1860.0, 1900.0, 1920.0, 1941.0, 1961.0, 1986.0, 2005.0,
        ] {
            let step = delta_t_estimate(boundary) - delta_t_estimate(boundary - 1e-9);
            assert!(step.abs() < 1.5, "step of {step} s at {boundary}");
        }
        let mut previous = delta_t_estimate(1950.0);
        for k in 1..=200 {
            let year = 1950.0 + f64::from(k);
            let value = delta_t_estimate(year);
            assert!(
                value.is_finite() && value > previous - 1.0,
                "{year}: {value}"
            );
            previous = value;
        }
        assert_close(delta_t_estimate(2100.0), 202.7, 0.1, "2100");
        assert!(delta_t_estimate(-1000.0) > 20_000.0 && delta_t_estimate(5000.0) > 30_000.0);
    }

    #[test]
    fn estimated_delta_t_barely_moves_the_sun() {
        // ΔT enters only the ephemeris time: 67 s versus the estimate (≈ 64.6 s) changes the
        // example's angles by far less than the SPA's ±0.0003°.
        let (time, obs) = paper_example();
        let exact = spa(&time, &obs, 67.0);
        let estimated = spa_with_estimated_delta_t(&time, &obs);
        assert_close(estimated.zenith_deg, exact.zenith_deg, 1e-4, "zenith");
        assert_close(estimated.azimuth_deg, exact.azimuth_deg, 1e-4, "azimuth");
    }

    // --- UtcDateTime ------------------------------------------------------------------------

    #[test]
    fn utc_date_time_validates_fields_and_leap_years() {
        assert!(UtcDateTime::new(2024, 2, 29, 0, 0, 0.0).is_ok());
        assert!(UtcDateTime::new(2000, 2, 29, 0, 0, 0.0).is_ok());
        for (y, mo, d, h, mi, s) in [
            (2023, 2, 29, 0, 0, 0.0),
            (1900, 2, 29, 0, 0, 0.0),
            (2024, 4, 31, 0, 0, 0.0),
            (2024, 13, 1, 0, 0, 0.0),
            (2024, 0, 1, 0, 0, 0.0),
            (2024, 1, 0, 0, 0, 0.0),
            (2024, 1, 1, 24, 0, 0.0),
            (2024, 1, 1, 0, 60, 0.0),
            (2024, 1, 1, 0, 0, 60.0),
            (2024, 1, 1, 0, 0, -0.1),
            (2024, 1, 1, 0, 0, f64::NAN),
            (1582, 12, 31, 0, 0, 0.0),
            (6001, 1, 1, 0, 0, 0.0),
        ] {
            let result = UtcDateTime::new(y, mo, d, h, mi, s);
            assert!(result.is_err(), "{y}-{mo}-{d} {h}:{mi}:{s} accepted");
        }
        let message = UtcDateTime::new(2023, 2, 29, 0, 0, 0.0).unwrap_err();
        assert!(
            message.contains("day 29") && message.contains("2023-02"),
            "{message}"
        );
        assert!(is_leap_year(2024) && is_leap_year(2000) && !is_leap_year(1900));
        assert!(!is_leap_year(2023) && !is_leap_year(2100) && is_leap_year(2400));
        let t = at(2024, 2, 29, 23, 59, 59.5);
        assert_eq!(
            (
                t.year(),
                t.month(),
                t.day(),
                t.hour(),
                t.minute(),
                t.second()
            ),
            (2024, 2, 29, 23, 59, 59.5)
        );
    }

    #[test]
    fn from_local_crosses_midnight_month_and_year() {
        let utc = |y, mo, d, h, mi, s, offset| {
            UtcDateTime::from_local(y, mo, d, h, mi, s, offset)
                .unwrap()
                .to_iso8601()
        };
        // East of Greenwich: UTC is earlier, back across midnight / month / year.
        assert_eq!(utc(2024, 1, 1, 1, 30, 0.0, 120), "2023-12-31T23:30:00Z");
        assert_eq!(utc(2024, 3, 1, 0, 15, 0.0, 60), "2024-02-29T23:15:00Z");
        assert_eq!(utc(2023, 3, 1, 0, 15, 0.0, 60), "2023-02-28T23:15:00Z");
        assert_eq!(utc(2024, 5, 1, 5, 0, 0.0, 14 * 60), "2024-04-30T15:00:00Z");
        assert_eq!(utc(2024, 7, 1, 2, 0, 0.0, 330), "2024-06-30T20:30:00Z");
        // West of Greenwich: UTC is later, forward across midnight / month / year.
        assert_eq!(utc(2024, 12, 31, 20, 0, 0.0, -300), "2025-01-01T01:00:00Z");
        assert_eq!(utc(2024, 2, 28, 22, 0, 0.0, -180), "2024-02-29T01:00:00Z");
        assert_eq!(utc(2023, 2, 28, 22, 0, 0.0, -180), "2023-03-01T01:00:00Z");
        assert_eq!(
            utc(2003, 10, 17, 12, 30, 30.0, -420),
            "2003-10-17T19:30:30Z"
        );
        assert_eq!(utc(2024, 6, 1, 12, 0, 0.0, 0), "2024-06-01T12:00:00Z");
        // Offsets beyond ±18 h and invalid local fields are refused.
        assert!(UtcDateTime::from_local(2024, 1, 1, 0, 0, 0.0, 1081).is_err());
        assert!(UtcDateTime::from_local(2024, 1, 1, 0, 0, 0.0, -1081).is_err());
        assert!(UtcDateTime::from_local(2023, 2, 29, 0, 0, 0.0, 0).is_err());
        // A UTC result past the supported years is an error, not a wrap.
        assert!(UtcDateTime::from_local(6000, 12, 31, 23, 0, 0.0, -120).is_err());
    }

    #[test]
    fn plus_seconds_rolls_over_days_months_years() {
        let iso = |t: UtcDateTime, s: f64| t.plus_seconds(s).unwrap().to_iso8601();
        assert_eq!(
            iso(at(2024, 2, 28, 23, 59, 59.0), 1.0),
            "2024-02-29T00:00:00Z"
        );
        assert_eq!(
            iso(at(2023, 2, 28, 23, 59, 59.0), 1.0),
            "2023-03-01T00:00:00Z"
        );
        assert_eq!(
            iso(at(2024, 2, 29, 0, 0, 0.0), 86_400.0),
            "2024-03-01T00:00:00Z"
        );
        assert_eq!(
            iso(at(2024, 12, 31, 23, 59, 30.0), 45.0),
            "2025-01-01T00:00:15Z"
        );
        assert_eq!(
            iso(at(2025, 1, 1, 0, 0, 0.0), -0.5),
            "2024-12-31T23:59:59.500Z"
        );
        assert_eq!(iso(at(2024, 3, 1, 0, 0, 0.0), -1.0), "2024-02-29T23:59:59Z");
        assert_eq!(
            iso(at(2024, 1, 1, 0, 0, 0.0), 365.0 * 86_400.0),
            "2024-12-31T00:00:00Z"
        );
        assert_eq!(
            iso(at(2024, 1, 1, 0, 0, 0.0), 366.0 * 86_400.0),
            "2025-01-01T00:00:00Z"
        );
        assert_eq!(
            iso(at(2023, 1, 1, 0, 0, 0.0), 365.0 * 86_400.0),
            "2024-01-01T00:00:00Z"
        );
        // 2000 was a leap year, 1900 and 2100 were / will not be.
        assert_eq!(
            iso(at(2000, 2, 28, 12, 0, 0.0), 86_400.0),
            "2000-02-29T12:00:00Z"
        );
        assert_eq!(
            iso(at(2100, 2, 28, 12, 0, 0.0), 86_400.0),
            "2100-03-01T12:00:00Z"
        );
        assert_eq!(
            iso(at(1900, 2, 28, 12, 0, 0.0), 86_400.0),
            "1900-03-01T12:00:00Z"
        );
        // Many small steps land where one big step does (400 years = 146 097 days).
        let start = at(1999, 12, 31, 23, 0, 0.0);
        assert_eq!(iso(start, 146_097.0 * 86_400.0), "2399-12-31T23:00:00Z");
        let mut t = start;
        for _ in 0..(31 * 24) {
            t = t.plus_seconds(3600.0).unwrap();
        }
        assert_eq!(t.to_iso8601(), "2000-01-31T23:00:00Z");
        // Fractions survive, a round trip returns the start, tiny negatives stay sane.
        let t = at(2024, 6, 30, 23, 59, 59.25).plus_seconds(1.5).unwrap();
        assert_eq!(t.to_iso8601(), "2024-07-01T00:00:00.750Z");
        assert_eq!(
            t.plus_seconds(-1.5).unwrap(),
            at(2024, 6, 30, 23, 59, 59.25)
        );
        let back = at(2024, 1, 1, 0, 0, 0.0).plus_seconds(-1e-12).unwrap();
        assert!(back.second() < 60.0, "{back:?}");
        assert_eq!(
            at(2024, 5, 5, 5, 5, 5.0).plus_seconds(0.0).unwrap(),
            at(2024, 5, 5, 5, 5, 5.0)
        );
        // Errors: non-finite input and leaving the supported years.
        assert!(at(2024, 1, 1, 0, 0, 0.0).plus_seconds(f64::NAN).is_err());
        assert!(at(2024, 1, 1, 0, 0, 0.0)
            .plus_seconds(f64::INFINITY)
            .is_err());
        assert!(at(2024, 1, 1, 0, 0, 0.0).plus_seconds(1e300).is_err());
        assert!(at(1583, 1, 1, 0, 0, 0.0).plus_seconds(-1.0).is_err());
    }

    #[test]
    fn iso8601_formatting_and_parsing() {
        assert_eq!(
            at(2003, 10, 17, 19, 30, 30.0).to_iso8601(),
            "2003-10-17T19:30:30Z"
        );
        assert_eq!(
            at(2024, 2, 29, 0, 0, 0.0).to_string(),
            "2024-02-29T00:00:00Z"
        );
        assert_eq!(
            at(2024, 1, 2, 3, 4, 5.5).to_iso8601(),
            "2024-01-02T03:04:05.500Z"
        );
        assert_eq!(
            at(2024, 1, 2, 3, 4, 59.9999).to_iso8601(),
            "2024-01-02T03:04:59.999Z"
        );
        assert_eq!(
            at(2024, 1, 2, 3, 4, 12.345).to_iso8601(),
            "2024-01-02T03:04:12.345Z"
        );
        for text in [
            "2003-10-17T19:30:30Z",
            "2024-02-29T23:59:59.500Z",
            "1583-01-01T00:00:00Z",
        ] {
            assert_eq!(UtcDateTime::parse_iso8601(text).unwrap().to_iso8601(), text);
        }
        let offset = UtcDateTime::parse_iso8601("2024-01-01T01:30+02:00").unwrap();
        assert_eq!(offset.to_iso8601(), "2023-12-31T23:30:00Z");
        let spaced = UtcDateTime::parse_iso8601("2024-01-01 01:30:00-0130").unwrap();
        assert_eq!(spaced.to_iso8601(), "2024-01-01T03:00:00Z");
        for bad in [
            "2024-01-01",
            "2024-01-01T12:00",
            "2024-01-01T12:00:00+25:00",
            "nonsense",
        ] {
            assert!(UtcDateTime::parse_iso8601(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn parse_date_time_and_offset() {
        assert_eq!(UtcDateTime::parse_date("2024-02-29"), Ok((2024, 2, 29)));
        assert_eq!(UtcDateTime::parse_date(" 2003-10-17 "), Ok((2003, 10, 17)));
        for bad in [
            "2023-02-29",
            "2024-2-29",
            "24-02-29",
            "2024-13-01",
            "2024-04-31",
            "2024/01/01",
            "2024-01-01-01",
            "",
            "２０２４-01-01",
        ] {
            assert!(UtcDateTime::parse_date(bad).is_err(), "{bad}");
        }
        assert_eq!(UtcDateTime::parse_time("12:30"), Ok((12, 30, 0.0)));
        assert_eq!(UtcDateTime::parse_time("12:30:30"), Ok((12, 30, 30.0)));
        assert_eq!(UtcDateTime::parse_time("00:00:00.25"), Ok((0, 0, 0.25)));
        assert_eq!(
            UtcDateTime::parse_time("23:59:59.999"),
            Ok((23, 59, 59.999))
        );
        for bad in [
            "24:00",
            "12:60",
            "12:30:60",
            "1:30",
            "12:3",
            "12",
            "12:30:30:30",
            "12:30:3x",
            "12:30:30.",
            "12:30:30.-1",
            "-1:30",
        ] {
            assert!(UtcDateTime::parse_time(bad).is_err(), "{bad}");
        }
        let err = UtcDateTime::parse_time("25:00").unwrap_err();
        assert!(err.contains("hour 25"), "{err}");
        assert_eq!(UtcDateTime::parse_utc_offset("Z"), Ok(0));
        assert_eq!(UtcDateTime::parse_utc_offset("+05:30"), Ok(330));
        assert_eq!(UtcDateTime::parse_utc_offset("-07:00"), Ok(-420));
        assert_eq!(UtcDateTime::parse_utc_offset("-0700"), Ok(-420));
        assert_eq!(UtcDateTime::parse_utc_offset("+14"), Ok(840));
        for bad in ["", "0700", "+7", "+07:60", "+19:00", "UTC"] {
            assert!(UtcDateTime::parse_utc_offset(bad).is_err(), "{bad}");
        }
        let t = UtcDateTime::from_strs("2024-03-01", "00:15", 60).unwrap();
        assert_eq!(t.to_iso8601(), "2024-02-29T23:15:00Z");
        assert!(UtcDateTime::from_strs("2024-03-01", "00:15", 2000).is_err());
    }

    #[test]
    fn decimal_year_runs_through_the_year() {
        assert_eq!(at(2024, 1, 1, 0, 0, 0.0).decimal_year(), 2024.0);
        assert_close(
            at(2023, 7, 2, 12, 0, 0.0).decimal_year(),
            2023.5,
            1e-12,
            "mid 2023",
        );
        assert_close(
            at(2024, 12, 31, 23, 59, 59.999).decimal_year(),
            2025.0,
            1e-9,
            "end",
        );
    }

    // --- Observer ---------------------------------------------------------------------------

    #[test]
    fn observer_validates_ranges() {
        let ok = Observer::new(39.742476, -105.1786, 1830.14, 820.0, 11.0).unwrap();
        assert_eq!(
            (ok.latitude_deg(), ok.longitude_deg(), ok.elevation_m()),
            (39.742476, -105.1786, 1830.14)
        );
        assert_eq!((ok.pressure_mbar(), ok.temperature_c()), (820.0, 11.0));
        assert!(Observer::new(90.0, 180.0, 0.0, 0.0, 0.0).is_ok());
        assert!(Observer::new(-90.0, -180.0, -400.0, 5000.0, -273.0).is_ok());
        for (args, needle) in [
            ([90.01, 0.0, 0.0, 1013.0, 15.0], "latitude"),
            ([-91.0, 0.0, 0.0, 1013.0, 15.0], "latitude"),
            ([f64::NAN, 0.0, 0.0, 1013.0, 15.0], "latitude"),
            ([0.0, 180.5, 0.0, 1013.0, 15.0], "longitude"),
            ([0.0, -181.0, 0.0, 1013.0, 15.0], "longitude"),
            ([0.0, 0.0, -7_000_000.0, 1013.0, 15.0], "elevation"),
            ([0.0, 0.0, f64::INFINITY, 1013.0, 15.0], "elevation"),
            ([0.0, 0.0, 0.0, -1.0, 15.0], "pressure"),
            ([0.0, 0.0, 0.0, 5001.0, 15.0], "pressure"),
            ([0.0, 0.0, 0.0, 1013.0, -273.15], "temperature"),
            ([0.0, 0.0, 0.0, 1013.0, 6001.0], "temperature"),
        ] {
            let [lat, lon, el, p, t] = args;
            let err = Observer::new(lat, lon, el, p, t).unwrap_err();
            assert!(err.contains(needle), "{args:?}: {err}");
        }
    }

    #[test]
    fn standard_atmosphere_observer() {
        let sea = Observer::with_standard_atmosphere(0.0, 0.0, 0.0).unwrap();
        assert_close(sea.pressure_mbar(), 1013.25, 1e-9, "sea-level pressure");
        assert_close(sea.temperature_c(), 15.0, 1e-9, "sea-level temperature");
        // ISA by geopotential height: 1 000 m 898.76 hPa, 8.5 °C; 5 000 m 540.20 hPa;
        // 11 000 m 226.32 hPa; 20 000 m 54.75 hPa.
        let km = Observer::with_standard_atmosphere(0.0, 0.0, 1000.0).unwrap();
        assert_close(km.pressure_mbar(), 898.76, 0.05, "1 km");
        assert_close(km.temperature_c(), 8.5, 1e-9, "1 km temperature");
        let five = Observer::with_standard_atmosphere(0.0, 0.0, 5000.0).unwrap();
        assert_close(five.pressure_mbar(), 540.20, 0.05, "5 km");
        let eleven = Observer::with_standard_atmosphere(0.0, 0.0, 11_000.0).unwrap();
        assert_close(eleven.pressure_mbar(), 226.32, 0.05, "11 km");
        let twenty = Observer::with_standard_atmosphere(0.0, 0.0, 20_000.0).unwrap();
        assert_close(twenty.pressure_mbar(), 54.75, 0.1, "20 km");
        assert_eq!(twenty.temperature_c(), -56.5);
        assert!(Observer::with_standard_atmosphere(0.0, 0.0, f64::NAN).is_err());
        assert!(Observer::with_standard_atmosphere(95.0, 0.0, 0.0).is_err());
    }
}

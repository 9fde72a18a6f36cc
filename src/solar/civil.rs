//! Civil time in UTC: dates, times of day, fixed UTC offsets and ISO 8601, on `chrono`.
//!
//! `chrono` does the calendar (Gregorian leap years, day counts, rollover of days,
//! months and years, fixed offsets); this file keeps the strict text formats the CLI
//! accepts and the typed errors that name the parameter, its value, the allowed range and
//! the reason.

use std::fmt;

use chrono::{Datelike, NaiveDate, NaiveDateTime, NaiveTime, TimeDelta, Timelike};

use crate::error::{shown, shown_outside, Parameter, ParameterError};

/// First calendar year [`UtcDateTime`] accepts: the first full year of the Gregorian
/// calendar. Earlier dates would be read in another calendar than the one this type
/// validates and steps through.
pub const MIN_YEAR: i32 = 1583;

/// Last calendar year [`UtcDateTime`] accepts. The SPA's stated range ends with the year
/// 6000 (Reda & Andreas, abstract and §1) in terrestrial time TT = UT + ΔT, and
/// `solar-positioning` refuses a TT past 6001-01-01. The ΔT estimate for 6000 is about
/// 55 900 s (15.5 h), so the last hours of 6000 in UT would leave that range; whole years
/// up to 5999 never do.
pub const MAX_YEAR: i32 = 5999;

/// The allowed date range as messages show it.
const DATE_RANGE: &str = "YYYY-MM-DD, years 1583 to 5999";
/// Why the years are bounded.
const YEARS_WHY: &str =
    "the Gregorian calendar starts in 1583 and the SPA's range ends with 6000 in TT (UT + delta T)";
/// The allowed time-of-day range as messages show it.
const TIME_RANGE: &str = "HH:MM, HH:MM:SS or HH:MM:SS.fff, 00:00 to 23:59:59.999";
/// The allowed UTC offsets as messages show it.
const OFFSET_RANGE: &str = "Z or ±HH:MM (also ±HHMM, ±HH), -18:00 to +18:00";
/// The largest offset, minutes (ISO 8601's ±18 h).
const OFFSET_MAX_MIN: i32 = 18 * 60;
/// Largest shift [`UtcDateTime::plus_seconds`] tries, seconds (≈ 6300 years).
const SHIFT_MAX_S: f64 = 2.0e11;

const NANOS_PER_SECOND: f64 = 1.0e9;

/// A civil date and time in UTC (Gregorian calendar, no leap seconds), to the nanosecond.
///
/// Always valid once built: a date that exists, years [`MIN_YEAR`]..=[`MAX_YEAR`], second
/// in [0, 60). Build one with [`UtcDateTime::new`], [`UtcDateTime::from_local`],
/// [`UtcDateTime::from_strs`] or [`UtcDateTime::parse_iso8601`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UtcDateTime {
    at: NaiveDateTime,
}

/// Whether `year` is a leap year of the Gregorian calendar.
pub fn is_leap_year(year: i32) -> bool {
    NaiveDate::from_ymd_opt(year, 2, 29).is_some()
}

fn date_error(value: impl fmt::Display, why: &'static str) -> ParameterError {
    ParameterError::new(Parameter::Date, value, DATE_RANGE, why)
}

fn time_error(value: impl fmt::Display, why: &'static str) -> ParameterError {
    ParameterError::new(Parameter::Time, value, TIME_RANGE, why)
}

fn offset_error(value: impl fmt::Display, why: &'static str) -> ParameterError {
    ParameterError::new(Parameter::UtcOffset, value, OFFSET_RANGE, why)
}

/// `±HH:MM` for an offset in minutes (local − UTC).
fn offset_text(minutes: i32) -> String {
    let sign = if minutes < 0 { '-' } else { '+' };
    let m = minutes.unsigned_abs();
    format!("{sign}{:02}:{:02}", m / 60, m % 60)
}

/// A fixed-width decimal field; `None` unless every character is an ASCII digit.
fn digits(field: &str, width: usize) -> Option<u32> {
    if field.len() == width && field.bytes().all(|b| b.is_ascii_digit()) {
        field.parse().ok()
    } else {
        None
    }
}

/// Whole seconds and nanoseconds of a second in [0, 60); rounding never reaches 60.
fn split_second(second: f64) -> (u32, u32) {
    let nanos = ((second * NANOS_PER_SECOND).round() as u64).min(59_999_999_999);
    (
        (nanos / 1_000_000_000) as u32,
        (nanos % 1_000_000_000) as u32,
    )
}

impl UtcDateTime {
    /// A validated UTC date and time.
    ///
    /// `second` may carry a fraction (kept to the nanosecond) and must lie in [0, 60)
    /// (leap seconds are not represented). Errors blame [`Parameter::Date`] for the year,
    /// month or day and [`Parameter::Time`] for the hour, minute or second.
    pub fn new(
        year: i32,
        month: u32,
        day: u32,
        hour: u32,
        minute: u32,
        second: f64,
    ) -> Result<Self, ParameterError> {
        let date_text = format!("{year:04}-{month:02}-{day:02}");
        if !(MIN_YEAR..=MAX_YEAR).contains(&year) {
            return Err(date_error(date_text, YEARS_WHY));
        }
        if !(1..=12).contains(&month) {
            return Err(date_error(date_text, "months run from 01 to 12"));
        }
        let date = NaiveDate::from_ymd_opt(year, month, day).ok_or_else(|| {
            date_error(
                &date_text,
                "that day does not exist in that month (Gregorian calendar)",
            )
        })?;
        let time_text = format!("{hour:02}:{minute:02}:{}", shown(second));
        if hour > 23 || minute > 59 {
            return Err(time_error(time_text, "hours run 0-23 and minutes 0-59"));
        }
        if !(second.is_finite() && (0.0..60.0).contains(&second)) {
            let second = shown_outside(second, |s| (0.0..60.0).contains(&s));
            return Err(time_error(
                format!("{hour:02}:{minute:02}:{second}"),
                "seconds lie in [0, 60); leap seconds are not represented",
            ));
        }
        let (whole, nanos) = split_second(second);
        let time = NaiveTime::from_hms_nano_opt(hour, minute, whole, nanos)
            .ok_or_else(|| time_error(&time_text, "not a time of day"))?;
        Ok(Self {
            at: date.and_time(time),
        })
    }

    fn from_naive(
        at: NaiveDateTime,
        context: impl FnOnce() -> String,
    ) -> Result<Self, ParameterError> {
        if (MIN_YEAR..=MAX_YEAR).contains(&at.year()) {
            Ok(Self { at })
        } else {
            Err(date_error(context(), YEARS_WHY))
        }
    }

    /// Converts a local civil time at a fixed offset from UTC to UTC.
    ///
    /// `utc_offset_minutes` is local time minus UTC: +60 for UTC+01:00, −420 for the
    /// paper's example at UTC−07:00 (MST); it must lie in −1080..=1080 (±18 h, the ISO 8601
    /// limit, [`Parameter::UtcOffset`]). The local fields are validated like
    /// [`UtcDateTime::new`]'s; a UTC result outside the supported years blames the date.
    pub fn from_local(
        year: i32,
        month: u32,
        day: u32,
        hour: u32,
        minute: u32,
        second: f64,
        utc_offset_minutes: i32,
    ) -> Result<Self, ParameterError> {
        if !(-OFFSET_MAX_MIN..=OFFSET_MAX_MIN).contains(&utc_offset_minutes) {
            return Err(offset_error(
                offset_text(utc_offset_minutes),
                "ISO 8601 offsets stop at ±18 h",
            ));
        }
        let local = Self::new(year, month, day, hour, minute, second)?.at;
        let context = || {
            format!(
                "{year:04}-{month:02}-{day:02} at UTC{}",
                offset_text(utc_offset_minutes)
            )
        };
        let utc = local
            .checked_sub_signed(TimeDelta::minutes(i64::from(utc_offset_minutes)))
            .ok_or_else(|| date_error(context(), YEARS_WHY))?;
        Self::from_naive(utc, context)
    }

    /// This time plus `seconds` (negative to go back), with day, month and year rollover,
    /// to the nanosecond. Errors: a non-finite or absurd `seconds`
    /// ([`Parameter::TimeShift`]) or a result outside the supported years
    /// ([`Parameter::Date`]).
    pub fn plus_seconds(&self, seconds: f64) -> Result<Self, ParameterError> {
        if !(seconds.is_finite() && seconds.abs() <= SHIFT_MAX_S) {
            return Err(ParameterError::new(
                Parameter::TimeShift,
                shown_outside(seconds, |s| s.is_finite() && s.abs() <= SHIFT_MAX_S),
                "finite, at most ±2e11 s",
                "a shift must land within the supported years 1583 to 5999",
            ));
        }
        let whole = seconds.floor();
        let nanos = ((seconds - whole) * NANOS_PER_SECOND).round() as i64;
        let shift = TimeDelta::seconds(whole as i64) + TimeDelta::nanoseconds(nanos);
        let context = || format!("{self} + {} s", shown(seconds));
        let at = self
            .at
            .checked_add_signed(shift)
            .ok_or_else(|| date_error(context(), YEARS_WHY))?;
        Self::from_naive(at, context)
    }

    /// Parses a calendar date `"YYYY-MM-DD"` (exactly 4-2-2 digits, surrounding blanks
    /// ignored) into `(year, month, day)`, checking that the day exists (2024-02-29 yes,
    /// 2023-02-29 no) and that the year is in [`MIN_YEAR`]..=[`MAX_YEAR`].
    pub fn parse_date(text: &str) -> Result<(i32, u32, u32), ParameterError> {
        let parts: Vec<&str> = text.trim().split('-').collect();
        let fields = match parts.as_slice() {
            [y, m, d] => digits(y, 4).zip(digits(m, 2)).zip(digits(d, 2)),
            _ => None,
        };
        let Some(((year, month), day)) = fields else {
            return Err(date_error(
                text,
                "a date is a four-digit year, a two-digit month and day, e.g. 2024-06-21",
            ));
        };
        let year = year as i32;
        Self::new(year, month, day, 0, 0, 0.0).map_err(|e| ParameterError {
            value: text.to_string(),
            ..e
        })?;
        Ok((year, month, day))
    }

    /// Parses a time of day `"HH:MM"`, `"HH:MM:SS"` or `"HH:MM:SS.fff"` (two digits per
    /// field, any number of fraction digits) into `(hour, minute, second)`.
    pub fn parse_time(text: &str) -> Result<(u32, u32, f64), ParameterError> {
        let form = || time_error(text, "a time is HH:MM or HH:MM:SS[.fff], two digits each");
        let parts: Vec<&str> = text.trim().split(':').collect();
        if parts.len() != 2 && parts.len() != 3 {
            return Err(form());
        }
        let hour = digits(parts[0], 2).ok_or_else(form)?;
        let minute = digits(parts[1], 2).ok_or_else(form)?;
        let second = match parts.get(2) {
            None => 0.0,
            Some(field) => {
                let (whole, fraction) = match field.split_once('.') {
                    Some((w, f)) => (w, Some(f)),
                    None => (*field, None),
                };
                let whole = digits(whole, 2).ok_or_else(form)?;
                let fraction = match fraction {
                    None => 0.0,
                    Some(f) if !f.is_empty() && f.bytes().all(|b| b.is_ascii_digit()) => {
                        format!("0.{f}").parse::<f64>().map_err(|_| form())?
                    }
                    Some(_) => return Err(form()),
                };
                f64::from(whole) + fraction
            }
        };
        if hour > 23 || minute > 59 || second >= 60.0 {
            return Err(time_error(
                text,
                "hours run 00-23, minutes 00-59, seconds below 60",
            ));
        }
        Ok((hour, minute, second))
    }

    /// Parses a UTC offset: `"Z"`, `"+HH:MM"`, `"-HH:MM"`, `"+HHMM"` or `"+HH"`, into
    /// minutes east of UTC (local minus UTC), e.g. `"-07:00"` → −420.
    pub fn parse_utc_offset(text: &str) -> Result<i32, ParameterError> {
        let t = text.trim();
        if t == "Z" || t == "z" {
            return Ok(0);
        }
        let form = || offset_error(text, "an offset is Z or a sign and two-digit hours");
        let (sign, rest) = match t.as_bytes().first() {
            Some(b'+') => (1, &t[1..]),
            Some(b'-') => (-1, &t[1..]),
            _ => return Err(form()),
        };
        let (hh, mm) = if let Some((h, m)) = rest.split_once(':') {
            (h, m)
        } else if rest.len() == 4 {
            rest.split_at(2)
        } else {
            (rest, "00")
        };
        let hours = digits(hh, 2).ok_or_else(form)?;
        let minutes = digits(mm, 2).ok_or_else(form)?;
        if minutes > 59 {
            return Err(offset_error(text, "offset minutes run 00-59"));
        }
        let total = sign * (hours * 60 + minutes) as i32;
        if !(-OFFSET_MAX_MIN..=OFFSET_MAX_MIN).contains(&total) {
            return Err(offset_error(text, "ISO 8601 offsets stop at ±18 h"));
        }
        Ok(total)
    }

    /// A UTC time from a local date `"YYYY-MM-DD"` and time `"HH:MM[:SS]"` at
    /// `utc_offset_minutes` (0 when the strings already are UTC); see
    /// [`UtcDateTime::from_local`].
    pub fn from_strs(
        date: &str,
        time: &str,
        utc_offset_minutes: i32,
    ) -> Result<Self, ParameterError> {
        let (year, month, day) = Self::parse_date(date)?;
        let (hour, minute, second) = Self::parse_time(time)?;
        Self::from_local(year, month, day, hour, minute, second, utc_offset_minutes)
    }

    /// Parses an ISO 8601 date-time `"YYYY-MM-DDTHH:MM[:SS[.fff]]"` followed by `"Z"` or
    /// an offset `"±HH:MM"` (a space may stand for the `T`), e.g. the output of
    /// [`UtcDateTime::to_iso8601`] or `"2003-10-17T12:30:30-07:00"`.
    pub fn parse_iso8601(text: &str) -> Result<Self, ParameterError> {
        let t = text.trim();
        let Some((date, rest)) = t.split_once(['T', 't', ' ']) else {
            return Err(date_error(
                text,
                "a date-time is YYYY-MM-DDTHH:MM[:SS] and a zone (Z or ±HH:MM)",
            ));
        };
        let Some(offset_at) = rest.find(['Z', 'z', '+', '-']) else {
            return Err(offset_error(
                text,
                "a date-time needs a zone: Z or an offset like +01:00",
            ));
        };
        let (time, zone) = rest.split_at(offset_at);
        let offset = Self::parse_utc_offset(zone)?;
        Self::from_strs(date, time, offset)
    }

    /// ISO 8601 in UTC, e.g. `"2003-10-17T19:30:30Z"`. Whole seconds print as two
    /// digits; a fractional second prints with three decimals (rounded to the millisecond,
    /// but never up to 60), e.g. `"2024-12-31T23:59:59.500Z"`.
    pub fn to_iso8601(&self) -> String {
        let millis = ((self.second() * 1000.0).round() as u32).min(59_999);
        let seconds = if millis.is_multiple_of(1000) {
            format!("{:02}", millis / 1000)
        } else {
            format!("{:02}.{:03}", millis / 1000, millis % 1000)
        };
        format!(
            "{:04}-{:02}-{:02}T{:02}:{:02}:{}Z",
            self.year(),
            self.month(),
            self.day(),
            self.hour(),
            self.minute(),
            seconds
        )
    }

    /// The instant as a `chrono` UTC date-time.
    pub fn to_chrono(&self) -> chrono::DateTime<chrono::Utc> {
        self.at.and_utc()
    }

    /// Calendar year.
    pub fn year(&self) -> i32 {
        self.at.year()
    }

    /// Month, 1–12.
    pub fn month(&self) -> u32 {
        self.at.month()
    }

    /// Day of the month, 1–31.
    pub fn day(&self) -> u32 {
        self.at.day()
    }

    /// Hour, 0–23.
    pub fn hour(&self) -> u32 {
        self.at.hour()
    }

    /// Minute, 0–59.
    pub fn minute(&self) -> u32 {
        self.at.minute()
    }

    /// Second, [0, 60), possibly fractional (nanosecond resolution).
    pub fn second(&self) -> f64 {
        f64::from(self.at.second()) + f64::from(self.at.nanosecond()) / NANOS_PER_SECOND
    }

    /// Julian day (UT), as `solar-positioning` computes it for the SPA: 2440587.5 plus
    /// the days since 1970-01-01T00:00Z (the paper's equation 4 for Gregorian dates).
    pub fn julian_day(&self) -> f64 {
        solar_positioning::time::JulianDate::from_datetime(&self.to_chrono(), 0.0)
            .map(|jd| jd.julian_date())
            .expect("a validated UTC time in 1583..=5999 has a finite Julian day")
    }

    /// The year as a decimal number, e.g. 2024.5 near 2024-07-02 — the argument
    /// [`super::delta_t_estimate`] takes.
    pub fn decimal_year(&self) -> f64 {
        let length = if is_leap_year(self.year()) {
            366.0
        } else {
            365.0
        };
        let second_of_day = f64::from(self.at.num_seconds_from_midnight())
            + f64::from(self.at.nanosecond()) / NANOS_PER_SECOND;
        f64::from(self.year()) + (f64::from(self.at.ordinal0()) + second_of_day / 86_400.0) / length
    }
}

impl fmt::Display for UtcDateTime {
    /// Same text as [`UtcDateTime::to_iso8601`].
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.to_iso8601())
    }
}

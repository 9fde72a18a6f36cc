//! Civil time (`UtcDateTime`), the observer, and the typed errors of both.

use super::*;

#[track_caller]
fn blames(result: Result<impl std::fmt::Debug, ParameterError>, parameter: Parameter) -> String {
    let err = result.unwrap_err();
    assert_eq!(err.parameter, parameter, "{err}");
    // Every message names the parameter, the value, the range and a reason.
    let text = err.to_string();
    assert!(text.contains(&err.value), "{text}");
    assert!(
        !err.allowed.is_empty() && text.contains(err.allowed.as_ref()),
        "{text}"
    );
    assert!(
        !err.why.is_empty() && text.contains(err.why.as_ref()),
        "{text}"
    );
    text
}

#[test]
fn utc_date_time_validates_fields_and_leap_years() {
    assert!(UtcDateTime::new(2024, 2, 29, 0, 0, 0.0).is_ok());
    assert!(UtcDateTime::new(2000, 2, 29, 0, 0, 0.0).is_ok());
    for (y, mo, d) in [
        (2023, 2, 29),
        (1900, 2, 29),
        (2024, 4, 31),
        (2024, 13, 1),
        (2024, 0, 1),
        (2024, 1, 0),
        (1582, 12, 31),
        (6000, 1, 1),
    ] {
        blames(UtcDateTime::new(y, mo, d, 0, 0, 0.0), Parameter::Date);
    }
    for (h, mi, s) in [
        (24, 0, 0.0),
        (0, 60, 0.0),
        (0, 0, 60.0),
        (0, 0, -0.1),
        (0, 0, f64::NAN),
    ] {
        blames(UtcDateTime::new(2024, 1, 1, h, mi, s), Parameter::Time);
    }
    let err = UtcDateTime::new(2023, 2, 29, 0, 0, 0.0).unwrap_err();
    assert_eq!(err.value, "2023-02-29");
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
    // Offsets beyond ±18 h blame the offset; invalid local fields their own parameter.
    let text = blames(
        UtcDateTime::from_local(2024, 1, 1, 0, 0, 0.0, 1081),
        Parameter::UtcOffset,
    );
    assert!(text.contains("+18:01"), "{text}");
    blames(
        UtcDateTime::from_local(2024, 1, 1, 0, 0, 0.0, -1081),
        Parameter::UtcOffset,
    );
    blames(
        UtcDateTime::from_local(2023, 2, 29, 0, 0, 0.0, 0),
        Parameter::Date,
    );
    // A UTC result past the supported years is an error that blames the date, not the
    // offset; so is a local year outside them, whatever the offset.
    blames(
        UtcDateTime::from_local(MAX_YEAR, 12, 31, 23, 0, 0.0, -120),
        Parameter::Date,
    );
    blames(
        UtcDateTime::from_local(MIN_YEAR, 1, 1, 0, 30, 0.0, 60),
        Parameter::Date,
    );
    blames(
        UtcDateTime::from_local(12_000, 1, 1, 0, 0, 0.0, 60),
        Parameter::Date,
    );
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
    let year = 365.0 * 86_400.0;
    assert_eq!(iso(at(2024, 1, 1, 0, 0, 0.0), year), "2024-12-31T00:00:00Z");
    assert_eq!(
        iso(at(2024, 1, 1, 0, 0, 0.0), year + 86_400.0),
        "2025-01-01T00:00:00Z"
    );
    assert_eq!(iso(at(2023, 1, 1, 0, 0, 0.0), year), "2024-01-01T00:00:00Z");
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
    let same = at(2024, 5, 5, 5, 5, 5.0);
    assert_eq!(same.plus_seconds(0.0).unwrap(), same);
    // Errors: a non-finite or absurd shift blames the shift; leaving the years the date.
    let origin = at(2024, 1, 1, 0, 0, 0.0);
    for bad in [f64::NAN, f64::INFINITY, 1e300] {
        blames(origin.plus_seconds(bad), Parameter::TimeShift);
    }
    blames(
        at(MIN_YEAR, 1, 1, 0, 0, 0.0).plus_seconds(-1.0),
        Parameter::Date,
    );
    blames(
        at(MAX_YEAR, 12, 31, 23, 59, 59.0).plus_seconds(1.0),
        Parameter::Date,
    );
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
    blames(UtcDateTime::parse_iso8601("2024-01-01"), Parameter::Date);
    blames(UtcDateTime::parse_iso8601("nonsense"), Parameter::Date);
    blames(
        UtcDateTime::parse_iso8601("2024-01-01T12:00"),
        Parameter::UtcOffset,
    );
    blames(
        UtcDateTime::parse_iso8601("2024-01-01T12:00:00+25:00"),
        Parameter::UtcOffset,
    );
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
        "0001-01-01",
        "6000-01-01",
    ] {
        let text = blames(UtcDateTime::parse_date(bad), Parameter::Date);
        assert!(text.contains(bad.trim()), "{text}");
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
        blames(UtcDateTime::parse_time(bad), Parameter::Time);
    }
    let err = UtcDateTime::parse_time("25:00").unwrap_err();
    assert_eq!(err.value, "25:00");
    assert_eq!(UtcDateTime::parse_utc_offset("Z"), Ok(0));
    assert_eq!(UtcDateTime::parse_utc_offset("+05:30"), Ok(330));
    assert_eq!(UtcDateTime::parse_utc_offset("-07:00"), Ok(-420));
    assert_eq!(UtcDateTime::parse_utc_offset("-0700"), Ok(-420));
    assert_eq!(UtcDateTime::parse_utc_offset("+14"), Ok(840));
    for bad in ["", "0700", "+7", "+07:60", "+19:00", "UTC"] {
        blames(UtcDateTime::parse_utc_offset(bad), Parameter::UtcOffset);
    }
    let t = UtcDateTime::from_strs("2024-03-01", "00:15", 60).unwrap();
    assert_eq!(t.to_iso8601(), "2024-02-29T23:15:00Z");
    blames(
        UtcDateTime::from_strs("2024-03-01", "00:15", 2000),
        Parameter::UtcOffset,
    );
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
    let end = at(2024, 12, 31, 23, 59, 59.999).decimal_year();
    assert_close(end, 2025.0, 1e-9, "end");
}

#[test]
fn observer_validates_ranges_and_names_the_parameter() {
    let ok = Observer::new(39.742476, -105.1786, 1830.14, 820.0, 11.0).unwrap();
    assert_eq!(
        (ok.latitude_deg(), ok.longitude_deg(), ok.elevation_m()),
        (39.742476, -105.1786, 1830.14)
    );
    assert_eq!((ok.pressure_mbar(), ok.temperature_c()), (820.0, 11.0));
    assert!(Observer::new(90.0, 180.0, 0.0, 0.0, 0.0).is_ok());
    assert!(Observer::new(-90.0, -180.0, -400.0, 2000.0, -272.9).is_ok());
    for (args, parameter) in [
        ([90.01, 0.0, 0.0, 1013.0, 15.0], Parameter::Latitude),
        ([-91.0, 0.0, 0.0, 1013.0, 15.0], Parameter::Latitude),
        ([f64::NAN, 0.0, 0.0, 1013.0, 15.0], Parameter::Latitude),
        ([0.0, 180.5, 0.0, 1013.0, 15.0], Parameter::Longitude),
        ([0.0, -181.0, 0.0, 1013.0, 15.0], Parameter::Longitude),
        ([0.0, 0.0, -7_000_000.0, 1013.0, 15.0], Parameter::Elevation),
        (
            [0.0, 0.0, f64::INFINITY, 1013.0, 15.0],
            Parameter::Elevation,
        ),
        ([0.0, 0.0, 0.0, -1.0, 15.0], Parameter::Pressure),
        ([0.0, 0.0, 0.0, 2001.0, 15.0], Parameter::Pressure),
        ([0.0, 0.0, 0.0, 1013.0, -273.0], Parameter::Temperature),
        ([0.0, 0.0, 0.0, 1013.0, 101.0], Parameter::Temperature),
    ] {
        let [lat, lon, el, p, t] = args;
        blames(Observer::new(lat, lon, el, p, t), parameter);
    }
    // Values show at most 6 significant digits.
    let err = Observer::new(90.123_456_789, 0.0, 0.0, 1013.0, 15.0).unwrap_err();
    assert_eq!(err.value, "90.1235", "{err}");
    let err = Observer::with_standard_atmosphere(0.0, 0.0, 1.234_567_891e7).unwrap_err();
    assert_eq!(
        (err.parameter, err.value.as_str()),
        (Parameter::Elevation, "1.23457e7")
    );
}

#[test]
fn standard_atmosphere_observer() {
    let sea = Observer::with_standard_atmosphere(0.0, 0.0, 0.0).unwrap();
    assert_close(sea.pressure_mbar(), 1013.25, 1e-9, "sea-level pressure");
    assert_close(sea.temperature_c(), 15.0, 1e-9, "sea-level temperature");
    // ISA by geopotential height (ISO 2533 tables): 1 000 m 898.76 hPa, 8.5 °C;
    // 5 000 m 540.20 hPa; 11 000 m 226.32 hPa; 20 000 m 54.75 hPa.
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
    // Over the whole elevation range the air stays inside the refraction model's domain.
    for elevation in [-1000.0, -400.0, 8848.0, 50_000.0, 100_000.0] {
        assert!(Observer::with_standard_atmosphere(0.0, 0.0, elevation).is_ok());
    }
    blames(
        Observer::with_standard_atmosphere(0.0, 0.0, f64::NAN),
        Parameter::Elevation,
    );
    blames(
        Observer::with_standard_atmosphere(95.0, 0.0, 0.0),
        Parameter::Latitude,
    );
}

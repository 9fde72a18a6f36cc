//! Places, years and ΔT: pvlib on fixed and random cases, polar day and night, the date
//! line, Sydney's northern noon sun, the poles, and the ΔT estimate.

use super::*;

/// pvlib's angles differ from ours by rounding; the azimuth's by that over sin(zenith).
fn assert_agrees(got: &SolarPosition, zen: f64, zen0: f64, az: f64, what: &str) {
    assert_close(got.zenith_deg, zen, AGREE_DEG, &format!("zenith {what}"));
    assert_close(
        got.zenith_no_refraction_deg,
        zen0,
        AGREE_DEG,
        &format!("zenith0 {what}"),
    );
    let spread = angle_difference(got.azimuth_deg, az) * zen0.to_radians().sin();
    assert_close(spread, 0.0, 10.0 * AGREE_DEG, &format!("az {what}"));
    assert!((0.0..360.0).contains(&got.azimuth_deg), "{what}");
}

#[test]
fn matches_pvlib_on_chosen_places() {
    // Values computed with pvlib-python 0.16.1, `pvlib.spa.solar_position_numpy`
    // (an independent implementation of the same paper; atmos_refract 0.5667). Each row:
    // UTC time, lat, lon, elevation m, pressure hPa, temperature °C, ΔT s →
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
        let got = sun(&time, &observer(lat, lon, el, p, t), dt);
        assert_agrees(&got, zen, zen0, az, &format!("{time} at ({lat}, {lon})"));
    }
}

#[test]
fn matches_pvlib_on_random_cases() {
    // tests/data/solar_pvlib.json: 400 random instants (1600–2200), observers, air and ΔT,
    // computed by tests/reference/solar_pvlib.py with pvlib's SPA.
    let text = include_str!("../../data/solar_pvlib.json");
    let data: serde_json::Value = serde_json::from_str(text).unwrap();
    let cases = data["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 400);
    for case in cases {
        let f = |key: &str| case[key].as_f64().unwrap();
        let utc = chrono::DateTime::from_timestamp(case["unix_s"].as_i64().unwrap(), 0).unwrap();
        let time = at(
            utc.year(),
            utc.month(),
            utc.day(),
            utc.hour(),
            utc.minute(),
            f64::from(utc.second()),
        );
        let obs = observer(
            f("latitude_deg"),
            f("longitude_deg"),
            f("elevation_m"),
            f("pressure_hpa"),
            f("temperature_c"),
        );
        let got = sun(&time, &obs, f("delta_t_s"));
        let what = format!("{time} at {obs:?}");
        let (zen, zen0, az) = (
            f("zenith_deg"),
            f("zenith_no_refraction_deg"),
            f("azimuth_deg"),
        );
        assert_agrees(&got, zen, zen0, az, &what);
    }
}

/// Positions every 10 minutes over one UTC day.
fn day_of_positions(day: UtcDateTime, obs: &Observer) -> Vec<SolarPosition> {
    (0..144)
        .map(|k| sun(&day.plus_seconds(600.0 * f64::from(k)).unwrap(), obs, 69.2))
        .collect()
}

#[test]
fn polar_day_in_longyearbyen() {
    // Longyearbyen, Svalbard (78.2232° N, 15.6267° E): midnight sun in late June.
    // Noon elevation ≈ 90 − φ + δ ≈ 35.2°, midnight ≈ δ − (90 − φ) ≈ 11.7°.
    let obs = observer(78.2232, 15.6267, 10.0, 1013.0, 5.0);
    let day = day_of_positions(at(2024, 6, 21, 0, 0, 0.0), &obs);
    let elevations = day.iter().map(|p| p.elevation_no_refraction_deg());
    let lowest = elevations.clone().fold(f64::MAX, f64::min);
    let highest = elevations.fold(f64::MIN, f64::max);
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
    let day = day_of_positions(at(2024, 12, 21, 0, 0, 0.0), &obs);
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
        let east = sun(&time, &observer(lat, 180.0, 0.0, 1010.0, 25.0), 69.2);
        let west = sun(&time, &observer(lat, -180.0, 0.0, 1010.0, 25.0), 69.2);
        assert_close(east.zenith_deg, west.zenith_deg, 1e-9, "zenith");
        let az = angle_difference(east.azimuth_deg, west.azimuth_deg);
        assert_close(az, 0.0, 1e-9, "az");
        // And it is continuous across the line.
        let near_east = sun(&time, &observer(lat, 179.9999, 0.0, 1010.0, 25.0), 69.2);
        let near_west = sun(&time, &observer(lat, -179.9999, 0.0, 1010.0, 25.0), 69.2);
        let across = near_east.zenith_deg - near_west.zenith_deg;
        assert_close(across, 0.0, 2e-4, "zenith across");
    }
    // Local noon of 2024-01-01 at 180° is 00:00 UTC (give or take the equation of time,
    // +3.3 min then): the sun is near the meridian, north of Fiji's latitude.
    let fiji = sun(&time, &observer(-17.0, 180.0, 0.0, 1010.0, 25.0), 69.2);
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
        let p = sun(&noon, &obs, 69.2);
        assert!(
            p.azimuth_deg < 1e-6 || p.azimuth_deg > 360.0 - 1e-6,
            "{p:?}"
        );
        let e0 = p.elevation_no_refraction_deg();
        assert_close(e0, noon_elevation, 0.05, "noon elevation");
        // In the morning the sun is in the (north-)east, in the afternoon in the west.
        let morning = sun(&noon.plus_seconds(-3.0 * 3600.0).unwrap(), &obs, 69.2);
        let afternoon = sun(&noon.plus_seconds(3.0 * 3600.0).unwrap(), &obs, 69.2);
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
        for day in 0..365 {
            let t = start.plus_seconds(86_400.0 * f64::from(day)).unwrap();
            let g = geocentric(&t, delta_t).unwrap();
            let p = sun(&t, &obs, delta_t);
            for v in [
                p.zenith_deg,
                p.zenith_no_refraction_deg,
                p.azimuth_deg,
                g.right_ascension_deg,
                g.declination_deg,
                g.earth_sun_distance_au,
            ] {
                assert!(v.is_finite(), "{t}: {p:?} {g:?}");
            }
            let r = g.earth_sun_distance_au;
            assert!((0.983..1.017).contains(&r), "{t}: R {r}");
            assert!((0.0..360.0).contains(&p.azimuth_deg));
            max_declination = max_declination.max(g.declination_deg);
            min_declination = min_declination.min(g.declination_deg);
        }
        // The declination swings between ±ε; ε shrinks by ~47″ a century (equation 24):
        // ≈ 23.446° in 1950, ≈ 23.426° in 2100 (plus nutation, ≤ 0.003°).
        let epsilon = if year == 1950 { 23.4458 } else { 23.4263 };
        assert_close(max_declination, epsilon, 0.01, "max δ");
        assert_close(min_declination, -epsilon, 0.01, "min δ");
    }
}

#[test]
fn poles_see_the_declination_as_elevation() {
    // At φ = ±90° the geometric elevation equals ±δ′ and the sun circles the horizon.
    let time = at(2024, 12, 21, 9, 0, 0.0);
    let g = geocentric(&time, 69.2).unwrap();
    for lat in [90.0, -90.0] {
        let obs = observer(lat, 0.0, 0.0, 1013.25, -20.0);
        let p = sun(&time, &obs, 69.2);
        let delta_prime = topocentric_declination_at_meridian(
            lat,
            0.0,
            g.declination_deg,
            g.earth_sun_distance_au,
        );
        let e0 = p.elevation_no_refraction_deg();
        assert_close(e0, lat.signum() * delta_prime, 1e-9, "pole elevation");
        assert!(p.azimuth_deg.is_finite());
    }
}

// --- ΔT ---------------------------------------------------------------------------------

#[test]
fn delta_t_estimate_matches_espenak_meeus_and_measurements() {
    // The Espenak & Meeus polynomials' own anchor values (t = 0 of each segment).
    assert_close(delta_t_estimate(1950.0), 29.07, 1e-12, "1950");
    assert_close(delta_t_estimate(1975.0), 45.45, 1e-12, "1975");
    assert_close(delta_t_estimate(2000.0), 63.86, 1e-12, "2000");
    assert_close(delta_t_estimate(1920.0), 21.20, 1e-12, "1920");
    // Measured ΔT (IERS/USNO): 1980.0 50.54 s, 2003 ≈ 64.5 s, 2020.0 69.36 s,
    // 2024.5 ≈ 69.2 s; the fits track them within ~1 s.
    assert_close(delta_t_estimate(1980.0), 50.54, 1.0, "1980");
    assert_close(delta_t_estimate(2003.79), 64.5, 1.0, "2003");
    assert_close(delta_t_estimate(2020.0), 69.36, 1.0, "2020");
    assert_close(delta_t_estimate(2024.5), 69.2, 1.0, "2024");
    // Every segment boundary is continuous to within ~1.5 s, including 3000 where the
    // long-term parabola takes over, and the values grow from 1950 to 5999.
    for boundary in [
        1600.0, 1700.0, 1800.0, 1860.0, 1900.0, 1920.0, 1941.0, 1961.0, 1986.0, 2005.0, 2015.0,
        2026.5, 3000.0,
    ] {
        let step = delta_t_estimate(boundary + 1e-9) - delta_t_estimate(boundary - 1e-9);
        assert!(step.abs() < 1.5, "step of {step} s at {boundary}");
    }
    let mut previous = delta_t_estimate(1950.0);
    for k in 1..=4049 {
        let year = 1950.0 + f64::from(k);
        let value = delta_t_estimate(year);
        assert!(
            value.is_finite() && value > previous - 1.0,
            "{year}: {value}"
        );
        previous = value;
    }
    // The long-term parabola −20 + 32 u² grows by 32 (u1² − u0²) s from 3000 to 5999.
    let u = |y: f64| (y - 1820.0) / 100.0;
    let growth = delta_t_estimate(5999.0) - delta_t_estimate(3000.0);
    assert_close(
        growth,
        32.0 * (u(5999.0).powi(2) - u(3000.0).powi(2)),
        1e-6,
        "growth",
    );
    assert!(delta_t_estimate(5999.0) < 58_000.0);
}

#[test]
fn estimated_delta_t_barely_moves_the_sun_and_covers_every_year() {
    // ΔT enters only the ephemeris time: 67 s versus the estimate (≈ 64.6 s) changes the
    // example's angles by far less than the SPA's ±0.0003°.
    let (time, obs) = paper_example();
    let exact = sun(&time, &obs, 67.0);
    let estimated = spa_with_estimated_delta_t(&time, &obs);
    assert_close(estimated.zenith_deg, exact.zenith_deg, 1e-4, "zenith");
    assert_close(estimated.azimuth_deg, exact.azimuth_deg, 1e-4, "azimuth");
    // The first and last supported instants stay in the SPA's TT range.
    for t in [
        at(MIN_YEAR, 1, 1, 0, 0, 0.0),
        at(MAX_YEAR, 12, 31, 23, 59, 59.999),
    ] {
        let p = spa_with_estimated_delta_t(&t, &obs);
        assert!(p.zenith_deg.is_finite() && p.azimuth_deg.is_finite(), "{t}");
    }
}

#[test]
fn spa_blames_delta_t_for_a_time_scale_outside_the_algorithm() {
    let (time, obs) = paper_example();
    for bad in [f64::NAN, f64::INFINITY, 1.0e6, -1.0e6] {
        let err = spa(&time, &obs, bad).unwrap_err();
        assert_eq!(err.parameter, Parameter::DeltaT, "{bad}: {err}");
    }
    // The message names the value and the range.
    let err = spa(&time, &obs, 1.0e6).unwrap_err().to_string();
    assert!(err.contains("1000000") && err.contains("86400"), "{err}");
    // The largest legal ΔT at the last supported instant still gives a position.
    let late = at(MAX_YEAR, 12, 31, 23, 59, 59.0);
    assert!(spa(&late, &obs, 86_400.0).is_ok());
}

proptest::proptest! {
    #![proptest_config(crate::common::proptest_config("solar instants and observers", 2000, 0x50DA_2000))]
    /// Over the whole domain (every supported instant, every observer the standard
    /// atmosphere gives air for) the estimated-ΔT position is finite and in range, and
    /// refraction only ever lifts the sun, by at most the horizon value of equation 42
    /// (within 0.11° of the zenith equation 42's tangent passes 90° and it lowers the sun
    /// by up to 3e-5°, as in the paper; hence the 1e-4° below zero).
    #[test]
    fn every_supported_instant_and_observer_gives_a_sane_sun(
        day in 0i64..(i64::from(MAX_YEAR - MIN_YEAR + 1) * 365),
        second_of_day in 0.0f64..86_400.0,
        lat in -90.0f64..=90.0,
        lon in -180.0f64..=180.0,
        elevation in -1000.0f64..=100_000.0,
    ) {
        let start = at(MIN_YEAR, 1, 1, 0, 0, 0.0);
        let time = start.plus_seconds(86_400.0 * day as f64 + second_of_day).unwrap();
        let obs = Observer::with_standard_atmosphere(lat, lon, elevation).unwrap();
        let p = spa_with_estimated_delta_t(&time, &obs);
        proptest::prop_assert!((0.0..=180.0).contains(&p.zenith_deg), "{time} {obs:?} {p:?}");
        proptest::prop_assert!((0.0..=180.0).contains(&p.zenith_no_refraction_deg));
        proptest::prop_assert!((0.0..360.0).contains(&p.azimuth_deg), "{time} {obs:?} {p:?}");
        let lift = p.zenith_no_refraction_deg - p.zenith_deg;
        let most = equation_42(-(SUN_RADIUS_DEG + DEFAULT_ATMOS_REFRACT_DEG), 2000.0, -56.5);
        proptest::prop_assert!((-1e-4..=most).contains(&lift), "{time} {obs:?} lift {lift}");
    }
}

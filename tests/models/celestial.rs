//! `domegen::celestial` against Skyfield (IAU 2000A/2006, JPL DE421), written to
//! `tests/data/celestial_skyfield.json` by `tests/reference/celestial_skyfield.py`:
//! 20 bright stars and the Moon at the equator, 60° N and 70° S in 1950, 2000, 2026 and
//! 2050, each with Skyfield's ΔT. Plus property tests over the supported years and places.

use domegen::celestial::{moon, star_by_hr, star_position, Instant, YEAR_RANGE};
use domegen::solar::{Observer, UtcDateTime};
use proptest::prelude::*;
use serde_json::Value;

/// Stars: altitude and azimuth·cos(altitude), degrees (the brief's 0.02°).
const STAR_TOL_DEG: f64 = 0.02;
/// The Moon's topocentric altitude and azimuth·cos(altitude), degrees.
const MOON_TOL_DEG: f64 = 0.05;
/// Illuminated fraction, absolute.
const FRACTION_TOL: f64 = 0.005;
/// Geocentric distance, relative.
const DISTANCE_TOL: f64 = 1e-3;
/// Refracted altitude above 10°: the SPA's equation 42 against Skyfield's Bennett
/// formula, degrees.
const REFRACTED_TOL_DEG: f64 = 0.01;

fn f(v: &Value) -> f64 {
    v.as_f64().expect("a number")
}

fn reference() -> Value {
    let text = std::fs::read_to_string("tests/data/celestial_skyfield.json").unwrap();
    serde_json::from_str(&text).expect("reference JSON parses")
}

/// (altitude error, azimuth error × cos altitude), degrees.
fn errors(alt: f64, az: f64, want_alt: f64, want_az: f64) -> (f64, f64) {
    let daz = (az - want_az + 540.0).rem_euclid(360.0) - 180.0;
    (
        (alt - want_alt).abs(),
        (daz * want_alt.to_radians().cos()).abs(),
    )
}

fn case_setup(case: &Value) -> (Instant, Observer, String) {
    let u: Vec<f64> = case["ut1"].as_array().unwrap().iter().map(f).collect();
    let time = UtcDateTime::new(
        u[0] as i32,
        u[1] as u32,
        u[2] as u32,
        u[3] as u32,
        u[4] as u32,
        u[5],
    )
    .unwrap();
    let instant = Instant::new(&time, f(&case["delta_t_s"])).unwrap();
    let observer = Observer::new(
        f(&case["latitude_deg"]),
        f(&case["longitude_deg"]),
        f(&case["elevation_m"]),
        f(&case["pressure_mbar"]),
        f(&case["temperature_c"]),
    )
    .unwrap();
    let label = format!("{} {}", case["place"].as_str().unwrap(), time.to_iso8601());
    (instant, observer, label)
}

#[test]
fn stars_match_skyfield() {
    let data = reference();
    let (mut worst, mut worst_at) = (0.0_f64, String::new());
    let mut worst_refracted = 0.0_f64;
    for case in data["cases"].as_array().unwrap() {
        let (instant, observer, label) = case_setup(case);
        for s in case["stars"].as_array().unwrap() {
            let hr = s["hr"].as_u64().unwrap() as u16;
            let p = star_position(star_by_hr(hr).unwrap(), &instant, &observer);
            let (da, dz) = errors(
                p.altitude_deg,
                p.azimuth_deg,
                f(&s["alt_deg"]),
                f(&s["az_deg"]),
            );
            let name = s["name"].as_str().unwrap();
            assert!(
                da <= STAR_TOL_DEG && dz <= STAR_TOL_DEG,
                "{name} at {label}: Δalt {da}°, Δaz·cos {dz}°"
            );
            if da.max(dz) > worst {
                (worst, worst_at) = (da.max(dz), format!("{name} at {label}"));
            }
            if f(&s["alt_deg"]) > 10.0 {
                let dr = (p.altitude_refracted_deg - f(&s["alt_refracted_deg"])).abs();
                assert!(
                    dr <= REFRACTED_TOL_DEG,
                    "{name} at {label}: refracted Δalt {dr}°"
                );
                worst_refracted = worst_refracted.max(dr);
            }
        }
    }
    eprintln!(
        "stars: worst {:.6}° ({worst_at}); refracted above 10°: worst {worst_refracted:.6}°",
        worst
    );
}

#[test]
fn moon_matches_skyfield() {
    let data = reference();
    let (mut worst, mut worst_at) = (0.0_f64, String::new());
    let (mut worst_fraction, mut worst_distance, mut worst_refracted) = (0.0_f64, 0.0_f64, 0.0_f64);
    let (mut worst_chi, mut worst_delta_t, mut worst_own) = (0.0_f64, 0.0_f64, 0.0_f64);
    for case in data["cases"].as_array().unwrap() {
        let (instant, observer, label) = case_setup(case);
        let want = &case["moon"];
        let m = moon(&instant, &observer).unwrap();
        let h = m.horizontal;
        let (da, dz) = errors(
            h.altitude_deg,
            h.azimuth_deg,
            f(&want["alt_deg"]),
            f(&want["az_deg"]),
        );
        assert!(
            da <= MOON_TOL_DEG && dz <= MOON_TOL_DEG,
            "Moon at {label}: Δalt {da}°, Δaz·cos {dz}°"
        );
        if da.max(dz) > worst {
            (worst, worst_at) = (da.max(dz), label.clone());
        }
        let dk = (m.illuminated_fraction - f(&want["fraction_illuminated"])).abs();
        assert!(dk <= FRACTION_TOL, "Moon at {label}: fraction Δ {dk}");
        worst_fraction = worst_fraction.max(dk);
        let dd = (m.geocentric_distance_km / f(&want["geocentric_distance_km"]) - 1.0).abs();
        assert!(dd <= DISTANCE_TOL, "Moon at {label}: distance Δ {dd}");
        worst_distance = worst_distance.max(dd);
        let dt = (m.topocentric_distance_km / f(&want["distance_km"]) - 1.0).abs();
        assert!(
            dt <= DISTANCE_TOL,
            "Moon at {label}: topocentric distance Δ {dt}"
        );
        let di = (m.phase_angle_deg - f(&want["phase_angle_deg"])).abs();
        assert!(di <= 0.05, "Moon at {label}: phase angle Δ {di}°");
        let dchi = ((m.bright_limb_angle_deg - f(&want["bright_limb_angle_deg"]) + 540.0)
            .rem_euclid(360.0)
            - 180.0)
            .abs();
        assert!(dchi <= 0.05, "Moon at {label}: bright limb Δ {dchi}°");
        worst_chi = worst_chi.max(dchi);
        // With domegen's own ΔT estimate instead of Skyfield's.
        let own = Instant::with_estimated_delta_t(instant.time()).unwrap();
        worst_delta_t = worst_delta_t.max((own.delta_t_s() - instant.delta_t_s()).abs());
        let mh = moon(&own, &observer).unwrap().horizontal;
        let (da, dz) = errors(
            mh.altitude_deg,
            mh.azimuth_deg,
            f(&want["alt_deg"]),
            f(&want["az_deg"]),
        );
        assert!(
            da <= MOON_TOL_DEG && dz <= MOON_TOL_DEG,
            "Moon at {label}, own ΔT: Δalt {da}°, Δaz·cos {dz}°"
        );
        worst_own = worst_own.max(da.max(dz));
        if f(&want["alt_deg"]) > 10.0 {
            let dr = (h.altitude_refracted_deg - f(&want["alt_refracted_deg"])).abs();
            assert!(
                dr <= REFRACTED_TOL_DEG + MOON_TOL_DEG,
                "Moon at {label}: refracted Δalt {dr}°"
            );
            worst_refracted = worst_refracted.max(dr);
        }
    }
    eprintln!(
        "Moon: worst {worst:.6}° ({worst_at}); fraction {worst_fraction:.6}; distance {worst_distance:.2e}; refracted above 10° {worst_refracted:.6}°; bright limb {worst_chi:.6}°; with the estimated ΔT (up to {worst_delta_t:.1} s off) {worst_own:.6}°"
    );
}

fn unit_and_finite(d: [f64; 3]) -> bool {
    d.iter().all(|x| x.is_finite())
        && ((d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt() - 1.0).abs() < 1e-12
}

proptest! {
    #![proptest_config(crate::common::proptest_config("celestial_positions", 64, 0x6365_6c65))]

    /// Over the supported years and every place, stars and the Moon give finite,
    /// unit-length directions, altitudes in [−90, 90], azimuths in [0, 360) and a
    /// fraction in [0, 1].
    #[test]
    fn positions_are_finite_and_unit(
        year in YEAR_RANGE.0..=YEAR_RANGE.1,
        day_of_year in 0u32..365,
        second_of_day in 0.0f64..86_399.0,
        lat in -90.0f64..=90.0,
        lon in -180.0f64..=180.0,
        elevation in -1000.0f64..=100_000.0,
        hr_index in 0usize..9096,
    ) {
        let start = UtcDateTime::new(year, 1, 1, 0, 0, 0.0).unwrap();
        let Ok(time) = start.plus_seconds(f64::from(day_of_year) * 86_400.0 + second_of_day) else {
            return Ok(());
        };
        prop_assume!((YEAR_RANGE.0..=YEAR_RANGE.1).contains(&time.year()));
        let instant = Instant::with_estimated_delta_t(&time).unwrap();
        let observer = Observer::with_standard_atmosphere(lat, lon, elevation).unwrap();
        let star = &domegen::celestial::stars()[hr_index];
        let p = star_position(star, &instant, &observer);
        prop_assert!(unit_and_finite(p.direction()));
        prop_assert!((-90.0..=90.0).contains(&p.altitude_deg) && (0.0..360.0).contains(&p.azimuth_deg));
        let m = moon(&instant, &observer).unwrap();
        prop_assert!(unit_and_finite(m.horizontal.direction()));
        prop_assert!((0.0..=1.0).contains(&m.illuminated_fraction));
        prop_assert!((0.45..0.6).contains(&m.angular_diameter_deg), "{}", m.angular_diameter_deg);
        prop_assert!((350_000.0..410_000.0).contains(&m.geocentric_distance_km));
    }

    /// Years after [`YEAR_RANGE`] (which starts at `solar::MIN_YEAR`, the first a
    /// `UtcDateTime` holds) are refused with a `ParameterError` on the date.
    #[test]
    fn years_outside_are_refused(year in (YEAR_RANGE.1 + 1)..=domegen::solar::MAX_YEAR) {
        let time = UtcDateTime::new(year, 6, 1, 0, 0, 0.0).unwrap();
        prop_assert_eq!(Instant::with_estimated_delta_t(&time).unwrap_err().parameter, domegen::Parameter::Date);
    }
}

/// At the poles the altitude of a star is its apparent declination (up to the sign of
/// the latitude) and the Moon's direction stays a finite unit vector.
#[test]
fn poles() {
    use domegen::celestial::apparent_place;
    let time = UtcDateTime::new(2026, 12, 18, 3, 15, 0.0).unwrap();
    let instant = Instant::with_estimated_delta_t(&time).unwrap();
    for lat in [90.0, -90.0] {
        let observer = Observer::with_standard_atmosphere(lat, 0.0, 0.0).unwrap();
        for hr in [424, 2491, 4730] {
            let star = star_by_hr(hr).unwrap();
            let dec = apparent_place(star, &instant).dec_deg;
            let p = star_position(star, &instant, &observer);
            assert!(
                (p.altitude_deg - dec * lat.signum()).abs() < 1e-9,
                "HR {hr} at {lat}"
            );
            assert!(unit_and_finite(p.direction()));
        }
        assert!(unit_and_finite(
            moon(&instant, &observer).unwrap().horizontal.direction()
        ));
    }
}

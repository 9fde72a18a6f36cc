"""Writes tests/data/celestial_skyfield.json: apparent topocentric places of 20 bright
stars and of the Moon by Skyfield (Rhodes, https://rhodesmill.org/skyfield/; IAU
2000A/2006 precession-nutation, JPL DE421 from the skyfield-data package), the
independent reference of tests/models/celestial.rs.

    pip install skyfield==1.55 skyfield-data==7.0.0
    python3 tests/reference/celestial_skyfield.py

Dates run 1950 to 2050: the bundled DE421 covers 1900 to 2053.

Times are UT1 (domegen treats civil times as UT1); each case records Skyfield's
Delta T = TT - UT1 so the Rust side uses the same ephemeris time. Stars are built from
src/celestial/data/bsc5.csv (J2000 place and proper motion, no parallax or radial
velocity), so the comparison is of the apparent-place chain, not of the catalogue.
Altitudes are geometric (no refraction) and, in `alt_refracted_deg`, refracted by
Skyfield's Bennett-type formula at the case's pressure and temperature.
"""
import csv
import json
import os

from skyfield import almanac  # noqa: F401  (the package the fraction comes from)
from skyfield.api import Star, load, load_file, wgs84
from skyfield.trigonometry import position_angle_of
from skyfield_data import get_skyfield_data_path

ROOT = os.path.join(os.path.dirname(__file__), "..", "..")
STARS = {
    2491: "Sirius", 7001: "Vega", 5340: "Arcturus", 1708: "Capella", 1713: "Rigel",
    2943: "Procyon", 2061: "Betelgeuse", 7557: "Altair", 1457: "Aldebaran",
    6134: "Antares", 5056: "Spica", 2990: "Pollux", 8728: "Fomalhaut", 7924: "Deneb",
    3982: "Regulus", 2326: "Canopus", 472: "Achernar", 4730: "Acrux", 424: "Polaris",
    5459: "Alpha Cen",
}
PLACES = [  # name, latitude, longitude east, elevation m
    ("equator", 0.0, -78.5, 2800.0),
    ("60N", 60.0, 10.75, 50.0),
    ("70S", -70.0, 11.8, 0.0),
]
TIMES = [  # UT1
    (1950, 3, 14, 22, 30, 0.0),
    (2000, 1, 1, 12, 0, 0.0),
    (2026, 12, 18, 3, 15, 0.0),
    (2050, 7, 4, 18, 45, 0.0),  # DE421 ends in 2053: no 2100 case
]
PRESSURE_MBAR, TEMPERATURE_C = 1010.0, 10.0


def main():
    rows = {}
    with open(os.path.join(ROOT, "src", "celestial", "data", "bsc5.csv")) as f:
        for r in csv.DictReader(f):
            rows[int(r["hr"])] = r
    ts = load.timescale(builtin=True)
    eph = load_file(os.path.join(get_skyfield_data_path(), "de421.bsp"))
    earth, moon, sun = eph["earth"], eph["moon"], eph["sun"]
    cases = []
    for name, lat, lon, elev in PLACES:
        where = wgs84.latlon(lat, lon, elevation_m=elev)
        here = earth + where
        for (y, mo, d, h, mi, s) in TIMES:
            t = ts.ut1(y, mo, d, h, mi, s)
            case = {
                "place": name, "latitude_deg": lat, "longitude_deg": lon,
                "elevation_m": elev, "ut1": [y, mo, d, h, mi, s],
                "delta_t_s": float(t.delta_t), "pressure_mbar": PRESSURE_MBAR,
                "temperature_c": TEMPERATURE_C, "stars": [],
            }
            for hr, star_name in STARS.items():
                r = rows[hr]
                star = Star(
                    ra_hours=float(r["ra_deg"]) / 15.0,
                    dec_degrees=float(r["dec_deg"]),
                    ra_mas_per_year=1000.0 * float(r["pm_ra_cosdec_arcsec_yr"]),
                    dec_mas_per_year=1000.0 * float(r["pm_dec_arcsec_yr"]),
                )
                app = here.at(t).observe(star).apparent()
                alt, az, _ = app.altaz()
                ralt, _, _ = app.altaz(temperature_C=TEMPERATURE_C, pressure_mbar=PRESSURE_MBAR)
                case["stars"].append({
                    "hr": hr, "name": star_name, "alt_deg": alt.degrees,
                    "az_deg": az.degrees, "alt_refracted_deg": ralt.degrees,
                })
            app = here.at(t).observe(moon).apparent()
            alt, az, dist = app.altaz()
            ralt, _, _ = app.altaz(temperature_C=TEMPERATURE_C, pressure_mbar=PRESSURE_MBAR)
            geo = earth.at(t).observe(moon).apparent()
            m_ra, m_dec, _ = geo.radec(epoch="date")
            s_ra, s_dec, _ = earth.at(t).observe(sun).apparent().radec(epoch="date")
            chi = position_angle_of((m_dec, m_ra), (s_dec, s_ra))
            case["moon"] = {
                "alt_deg": alt.degrees, "az_deg": az.degrees,
                "alt_refracted_deg": ralt.degrees, "distance_km": dist.km,
                "geocentric_distance_km": geo.distance().km,
                "fraction_illuminated": float(geo.fraction_illuminated(sun)),
                "phase_angle_deg": float(geo.phase_angle(sun).degrees),
                "bright_limb_angle_deg": float(chi.degrees),
            }
            cases.append(case)
    out = os.path.join(ROOT, "tests", "data", "celestial_skyfield.json")
    with open(out, "w") as f:
        json.dump({"generator": "tests/reference/celestial_skyfield.py",
                   "skyfield": __import__("skyfield").__version__,
                   "ephemeris": "de421.bsp (skyfield-data)", "cases": cases}, f, indent=1)
        f.write("\n")


if __name__ == "__main__":
    main()

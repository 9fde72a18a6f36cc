"""Reference sun positions for tests/sequences/solar.rs, computed with pvlib-python's own NREL SPA.

pvlib.spa.solar_position_numpy (pvlib-python 0.16.1, BSD-3-Clause) is an independent
implementation of I. Reda and A. Andreas, "Solar Position Algorithm for Solar Radiation
Applications", NREL/TP-560-34302 (2008). Each case is a random UTC instant (whole seconds,
years 1600-2200), a random observer, air and an explicit delta T, so the comparison does not
depend on either side's delta T estimate. atmos_refract = 0.5667 deg, NREL's default.

Run: python3 tests/reference/solar_pvlib.py > tests/data/solar_pvlib.json
"""

import json
import random

import numpy as np
import pvlib
from pvlib import spa

random.seed(20031017)
UNIX_1600 = -11676096000  # 1600-01-01T00:00:00Z
UNIX_2200 = 7258118400  # 2200-01-01T00:00:00Z

cases = []
for _ in range(400):
    unixtime = random.randrange(UNIX_1600, UNIX_2200)
    lat = random.uniform(-90.0, 90.0)
    lon = random.uniform(-180.0, 180.0)
    elev = random.uniform(-400.0, 5000.0)
    pressure = random.uniform(500.0, 1050.0)
    temp = random.uniform(-40.0, 45.0)
    delta_t = random.uniform(-20.0, 200.0)
    theta, theta0, _e, _e0, phi, _eot = spa.solar_position_numpy(
        np.array([float(unixtime)]), lat, lon, elev, pressure, temp, delta_t, 0.5667, 1
    )
    cases.append(
        {
            "unix_s": unixtime,
            "latitude_deg": lat,
            "longitude_deg": lon,
            "elevation_m": elev,
            "pressure_hpa": pressure,
            "temperature_c": temp,
            "delta_t_s": delta_t,
            "zenith_deg": float(theta[0]),
            "zenith_no_refraction_deg": float(theta0[0]),
            "azimuth_deg": float(phi[0]),
        }
    )

print(
    json.dumps(
        {
            "source": f"pvlib-python {pvlib.__version__}, pvlib.spa.solar_position_numpy",
            "licence": "values computed by pvlib (BSD-3-Clause); script MIT OR Apache-2.0",
            "atmos_refract_deg": 0.5667,
            "cases": cases,
        },
        indent=1,
    )
)

#!/usr/bin/env python3
"""Vectorised numpy throughput baseline for domegen's sky evaluation.

A straightforward float64 numpy implementation of the same pipeline as
tests/reference/preetham_reference.py (written from /work/shared/CONVENTIONS.md §1, 3, 4):

    grid (θ, φ) -> directions d = (sinθ sinφ, cosθ, −sinθ cosφ)
    -> γ = atan2(|v × s|, v · s)
    -> Perez Y, x, y (zenith values × F(θ, γ) / F(0, θs), exact horizon limit)
    -> seed tone map Y' = 1 − exp(−Y/25) -> XYZ -> linear sRGB (D65) clamped to [0, 1]

The grid is laid out by rows: `rings` rows of zenith angle, `segments` columns of
azimuth, each sample at its cell centre, θ = (i + ½)/rings · 90°, φ = (j + ½)/segments · 360°
(the texture convention of CONVENTIONS §4). Default 2048 × 2048 ≈ 4.2 M directions,
turbidity 3, sun (θs, φs) = (45°, 180°).

Single-threaded: OMP_NUM_THREADS / OPENBLAS_NUM_THREADS / MKL_NUM_THREADS are set to 1
before numpy is imported (elementwise ufuncs are single-threaded anyway).

Usage:
    python3 benches/numpy_baseline.py            # human-readable
    python3 benches/numpy_baseline.py --json     # one JSON line
    options: --rings N --segments M --repeats K --turbidity T --sun THETA,PHI
"""

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS",
             "NUMEXPR_NUM_THREADS", "VECLIB_MAXIMUM_THREADS"):
    os.environ[_var] = "1"

import argparse  # noqa: E402
import json  # noqa: E402
import math  # noqa: E402
import statistics  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

MX = np.array([
    [0.00166, -0.00375, 0.00209, 0.0],
    [-0.02903, 0.06377, -0.03203, 0.00394],
    [0.11693, -0.21196, 0.06052, 0.25886],
])
MY = np.array([
    [0.00275, -0.00610, 0.00317, 0.0],
    [-0.04214, 0.08970, -0.04153, 0.00516],
    [0.15346, -0.26756, 0.06670, 0.26688],
])
XYZ_TO_RGB = np.array([
    [3.240479, -1.53715, -0.49853],
    [-0.969256, 1.875991, 0.041556],
    [0.055648, -0.204043, 1.057311],
])


def perez_coeffs(T):
    Y = (0.1787 * T - 1.4630, -0.3554 * T + 0.4275, -0.0227 * T + 5.3251,
         0.1206 * T - 2.5771, -0.0670 * T + 0.3703)
    x = (-0.0193 * T - 0.2592, -0.0665 * T + 0.0008, -0.0004 * T + 0.2125,
         -0.0641 * T - 0.8989, -0.0033 * T + 0.0452)
    y = (-0.0167 * T - 0.2608, -0.0950 * T + 0.0092, -0.0079 * T + 0.2102,
         -0.0441 * T - 1.6537, -0.0109 * T + 0.0529)
    return Y, x, y


def zenith_values(T, theta_s):
    tv = np.array([T * T, T, 1.0])
    sv = np.array([theta_s ** 3, theta_s ** 2, theta_s, 1.0])
    xz = float(tv @ MX @ sv)
    yz = float(tv @ MY @ sv)
    chi = (4.0 / 9.0 - T / 120.0) * (math.pi - 2.0 * theta_s)
    Yz = (4.0453 * T - 4.9710) * math.tan(chi) - 0.2155 * T + 2.4192
    return Yz, xz, yz


def perez_scalar(cos_theta, gamma, c):
    A, B, C, D, E = c
    eb = 0.0 if cos_theta == 0.0 else math.exp(B / cos_theta)
    return (1.0 + A * eb) * (1.0 + C * math.exp(D * gamma) + E * math.cos(gamma) ** 2)


def grid_angles(rings, segments):
    """Cell-centre zenith angles (rings,) and azimuths (segments,) in radians."""
    theta = (np.arange(rings, dtype=np.float64) + 0.5) * (0.5 * math.pi / rings)
    phi = (np.arange(segments, dtype=np.float64) + 0.5) * (2.0 * math.pi / segments)
    return theta, phi


def sky_rgb(theta, phi, T, sun_zenith_deg, sun_azimuth_deg):
    """Linear clamped RGB, shape (rings * segments, 3), rows = rings."""
    ts = math.radians(sun_zenith_deg)
    ps = math.radians(sun_azimuth_deg)
    if sun_zenith_deg == 90.0:
        sst, cst = 1.0, 0.0
    else:
        sst, cst = math.sin(ts), math.cos(ts)
    s = np.array([sst * math.sin(ps), cst, -sst * math.cos(ps)])

    # directions, laid out by rows
    st = np.sin(theta)[:, None]
    ct = np.cos(theta)
    sp = np.sin(phi)[None, :]
    cp = np.cos(phi)[None, :]
    vx = (st * sp).ravel()
    vy = np.broadcast_to(ct[:, None], (theta.size, phi.size)).ravel()
    vz = (-st * cp).ravel()

    # γ = atan2(|v × s|, v · s)
    cx = vy * s[2] - vz * s[1]
    cy = vz * s[0] - vx * s[2]
    cz = vx * s[1] - vy * s[0]
    cos_g_raw = vx * s[0] + vy * s[1] + vz * s[2]
    gamma = np.arctan2(np.sqrt(cx * cx + cy * cy + cz * cz), cos_g_raw)
    cos_g = np.cos(gamma)
    cos2_g = cos_g * cos_g

    # 1 / cosθ with the exact horizon limit e^(B/cosθ) -> 0 at cosθ = 0
    with np.errstate(divide="ignore"):
        inv_ct = np.where(vy > 0.0, 1.0 / vy, np.inf)  # B < 0: e^(B·inf) = 0

    Yz, xz, yz = zenith_values(T, ts)
    out = []
    for zval, c in zip((Yz, xz, yz), perez_coeffs(T)):
        A, B, C, D, E = c
        F = (1.0 + A * np.exp(B * inv_ct)) * (1.0 + C * np.exp(D * gamma) + E * cos2_g)
        out.append(F * (zval / perez_scalar(1.0, ts, c)))
    Y, x, y = out

    Yt = 1.0 - np.exp(-Y / 25.0)
    safe = y > 0.0
    ratio = np.where(safe, Yt / np.where(safe, y, 1.0), 0.0)
    X = x * ratio
    Z = (1.0 - x - y) * ratio
    xyz = np.stack([X, Yt, Z], axis=1)
    rgb = xyz @ XYZ_TO_RGB.T  # (n, 3) x (3, 3): tiny matmul, BLAS single-threaded
    np.clip(rgb, 0.0, 1.0, out=rgb)
    return rgb


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rings", type=int, default=2048)
    ap.add_argument("--segments", type=int, default=2048)
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--turbidity", type=float, default=3.0)
    ap.add_argument("--sun", default="45,180", help="THETA,PHI in degrees")
    ap.add_argument("--json", action="store_true", help="print one JSON line")
    a = ap.parse_args(argv)
    sun_theta, sun_phi = (float(t) for t in a.sun.split(","))

    theta, phi = grid_angles(a.rings, a.segments)
    n = a.rings * a.segments

    rgb = sky_rgb(theta, phi, a.turbidity, sun_theta, sun_phi)  # warm-up
    times = []
    for _ in range(a.repeats):
        t0 = time.perf_counter()
        rgb = sky_rgb(theta, phi, a.turbidity, sun_theta, sun_phi)
        times.append(time.perf_counter() - t0)
    med = statistics.median(times)
    ns_per_dir = med * 1e9 / n
    mdir = n / med / 1e6
    mean_rgb = [float(v) for v in rgb.mean(axis=0)]
    assert np.isfinite(rgb).all()

    if a.json:
        print(json.dumps({
            "median_ns_per_direction": ns_per_dir,
            "mdir_per_s": mdir,
            "n": n,
            "mean_rgb": mean_rgb,
        }))
    else:
        print("numpy %s, float64, single thread" % np.__version__)
        print("grid %d rings x %d segments = %d directions, T=%g, sun=(%g, %g) deg"
              % (a.rings, a.segments, n, a.turbidity, sun_theta, sun_phi))
        print("repeats %d: median %.3f ms, min %.3f ms"
              % (a.repeats, med * 1e3, min(times) * 1e3))
        print("median %.2f ns/direction, %.2f M directions/s" % (ns_per_dir, mdir))
        print("checksum mean RGB = [%r, %r, %r]" % tuple(mean_rgb))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

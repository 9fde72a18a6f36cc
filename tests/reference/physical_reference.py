#!/usr/bin/env python3
"""A second implementation of domegen's physical sky (issue 15) in numpy, for its tests.

Written from the physics, not from the Rust sources (src/sky/physical/): a spherical-shell
atmosphere (radii 6360 / 6460 km), air with an 8 km exponential profile and the Rayleigh
coefficient of Bucholtz 1995 (Appl. Opt. 34, eq. 2: sigma = 24 pi^3 / (lambda^4 N^2)
((n^2-1)/(n^2+2))^2 F_K, N = 2.546899e25 m^-3, F_K = 1.0455) with the refractive index of
Peck & Reeder 1972 (JOSA 62, eq. 2); aerosols with a 1.2 km exponential profile, vertical
optical depth beta lambda_um^-1.3 (Angstrom 1929), beta = 0.04608 T - 0.04586 (Preetham et al.
1999, appendix), single-scattering albedo 0.9, Cornette-Shanks phase (Cornette & Shanks 1992,
Appl. Opt. 31, eq. 4) with g = 0.8; an ozone tent 10-25-40 km holding the column in Dobson
units (2.687e20 m^-2 each) with the cross sections of Serdyuchenko et al. 2014 (read as data
from the table in src/sky/physical/spectrum.rs, the one input taken from the Rust tree).

Independent inputs: the solar spectrum is ASTM G-173-03's extraterrestrial column from pvlib
(`pvlib.spectrum.get_reference_spectra`), averaged over the 48 cells of 10 nm from 360 to
840 nm; the CIE 1931 2 degree colour-matching functions from colour-science at 1 nm, averaged
over the same cells; luminance = 683 lm/W x CMF-weighted radiance (kcd/m^2 = 0.683 x W).

Numerics (different from the Rust code's tables and midpoint sums): optical depths along any
ray by Gauss-Legendre quadrature (96 nodes) on two segments split at the ray's lowest point,
each mapped t = t0 + (t1 - t0) u^2 to crowd the nodes where the air is densest; the sun's disc
(angular radius 0.2667 deg) cut by the local geometric horizon as a circular segment (the
Rust code uses a linear ramp); view rays by the trapezoidal rule on 1600 nodes t = L u^2 with
the transmittance accumulated by the trapezoidal rule on the same nodes. Single scattering:
L = E_sun integral T(o, x) [beta_R rho_R(x) p_R(nu) + beta_M^s rho_M(x) p_M(nu)] T_sun(x) dt
(Bruneton & Neyret 2008, eq. 3 for one order; Hillaire 2020, eq. 1 without Psi_ms).

    python3 tests/reference/physical_reference.py          # rewrite tests/data/physical_single_scattering.json
    python3 tests/reference/physical_reference.py --check  # compare the JSON on disk (1e-9)
"""

import argparse
import json
import math
import os
import re
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
OUT = os.path.join(ROOT, "tests", "data", "physical_single_scattering.json")

R_BOTTOM = 6_360_000.0
R_TOP = 6_460_000.0
SUN_RADIUS = math.radians(0.2667)
DOBSON_M2 = 2.687e20
WAVELENGTHS_NM = 365.0 + 10.0 * np.arange(48)

_GX, _GW = np.polynomial.legendre.leggauss(96)
GL_U, GL_W = 0.5 * (_GX + 1.0), 0.5 * _GW


# --- inputs ---------------------------------------------------------------------------

def ozone_cross_sections():
    """The 48 cell averages (m^2) of OZONE_CROSS_SECTION_M2 in src/sky/physical/spectrum.rs."""
    text = open(os.path.join(ROOT, "src", "sky", "physical", "spectrum.rs"), encoding="utf-8").read()
    block = re.search(r"OZONE_CROSS_SECTION_M2: \[f64; FINE_CELLS\] = \[(.*?)\];", text, re.S).group(1)
    values = [float(v) for v in re.findall(r"[0-9.]+e-?[0-9]+", block)]
    assert len(values) == 48, len(values)
    return np.array(values)


def solar_cells():
    """ASTM G-173-03 extraterrestrial irradiance (W m^-2 nm^-1), mean over each 10 nm cell."""
    import pvlib
    s = pvlib.spectrum.get_reference_spectra(standard="ASTM G173-03")
    nm = np.arange(360.0, 840.0, 1.0) + 0.5
    e = np.interp(nm, s.index.values, s["extraterrestrial"].values)
    return e.reshape(48, 10).mean(axis=1)


def cmf_cells():
    """CIE 1931 2 degree x, y, z (colour-science, 1 nm), mean over each cell (0 past 830 nm)."""
    import warnings
    warnings.filterwarnings("ignore")
    import colour
    c = colour.MSDS_CMFS["CIE 1931 2 Degree Standard Observer"]
    nm = np.arange(360.0, 840.0, 1.0) + 0.5
    cols = [np.interp(nm, c.wavelengths, c.values[:, k], right=0.0) for k in range(3)]
    return np.stack([v.reshape(48, 10).mean(axis=1) for v in cols], axis=1)


def rayleigh_per_m(nm):
    """Sea-level Rayleigh scattering coefficient (m^-1), Bucholtz 1995 eq. 2 with Peck & Reeder."""
    s2 = (1000.0 / nm) ** 2
    n = 1.0 + (8060.51 + 2480990.0 / (132.274 - s2) + 17455.7 / (39.32957 - s2)) * 1e-8
    N = 2.546899e25
    lam = nm * 1e-9
    ratio = (n * n - 1.0) / (n * n + 2.0)
    return N * 24.0 * math.pi ** 3 / (lam ** 4 * N * N) * ratio * ratio * 1.0455


def rayleigh_phase(nu):
    return 3.0 / (16.0 * math.pi) * (1.0 + nu * nu)


def cornette_shanks(nu, g=0.8):
    return 3.0 / (8.0 * math.pi) * (1 - g * g) / (2 + g * g) * (1 + nu * nu) / (1 + g * g - 2 * g * nu) ** 1.5


def henyey_greenstein(nu, g=0.8):
    return (1 - g * g) / (4.0 * math.pi * (1 + g * g - 2 * g * nu) ** 1.5)


class Atmosphere:
    """Three species with fixed profiles: `profiles(h_m)` -> (..., 3) relative densities of air,
    aerosols, ozone; `ext` (3, W) extinction per unit density (m^-1); `sca_r`, `sca_m` (W,) the
    scattering of air and aerosols per unit density; `weights` (W, 3) radiance per unit solar
    irradiance -> XYZ; `psi(r, mu_s)` -> (..., W) the multiple-scattering term per unit
    scattering coefficient (None: single scattering)."""

    def __init__(self, profiles, ext, sca_r, sca_m, phase_m, weights, r_bottom=R_BOTTOM,
                 r_top=R_TOP, altitude_m=0.0, psi=None, albedo=0.0):
        self.profiles, self.ext, self.sca_r, self.sca_m = profiles, ext, sca_r, sca_m
        self.phase_m, self.weights, self.psi, self.albedo = phase_m, weights, psi, albedo
        self.r_bottom, self.r_top = r_bottom, r_top
        self.r0 = r_bottom + altitude_m


def domegen_profiles(h):
    h = np.maximum(h, 0.0)
    ozone = np.clip(np.minimum((h - 10_000.0) / 15_000.0, (40_000.0 - h) / 15_000.0), 0.0, None)
    return np.stack([np.exp(-h / 8000.0), np.exp(-h / 1200.0), ozone], axis=-1)


def domegen_atmosphere(turbidity=3.0, ozone_du=300.0, altitude_m=0.0, albedo=0.1):
    """domegen's atmosphere on the 48 cells (weights in kcd/m^2 per sr^-1 of response)."""
    nm = WAVELENGTHS_NM
    beta = max(0.04608 * turbidity - 0.04586, 0.0)
    tau_a = beta * (nm / 1000.0) ** -1.3
    ext = np.stack([rayleigh_per_m(nm), tau_a / 1200.0,
                    ozone_cross_sections() * ozone_du * DOBSON_M2 / 15_000.0])
    weights = 0.683 * cmf_cells() * solar_cells()[:, None] * 10.0
    return Atmosphere(domegen_profiles, ext, ext[0], 0.9 * ext[1], cornette_shanks, weights,
                      altitude_m=altitude_m, albedo=albedo)


# --- geometry and optical depths --------------------------------------------------------

def distance_to_top(atm, r, mu):
    return -r * mu + np.sqrt(np.maximum(r * r * (mu * mu - 1.0) + atm.r_top ** 2, 0.0))


def columns(atm, r, mu):
    """Column densities (..., 3) (m) from radius r along cosine mu to the top, ignoring the
    ground (callers decide about it): Gauss-Legendre on [0, t*] and [t*, L], t* the lowest point."""
    r, mu = np.broadcast_arrays(np.asarray(r, float), np.asarray(mu, float))
    L = distance_to_top(atm, r, mu)
    ts = np.clip(-r * mu, 0.0, L)
    u, w = GL_U, GL_W
    out = np.zeros(r.shape + (3,))
    for t0, t1 in ((ts, np.zeros_like(ts)), (ts, L)):
        span = (t1 - t0)[..., None]
        t = t0[..., None] + span * u * u
        dt = np.abs(span) * 2.0 * u * w
        rt = np.sqrt(np.maximum(r[..., None] ** 2 + 2.0 * r[..., None] * mu[..., None] * t + t * t, 0.0))
        out += np.einsum("...n,...nk->...k", dt, atm.profiles(rt - atm.r_bottom))
    return out


def disc_fraction(atm, r, mu_s):
    """Share of the sun's disc above the geometric horizon of a point at radius r (circular
    segment of a disc of angular radius 0.2667 deg cut at the horizon's zenith angle)."""
    cos_h = -np.sqrt(np.maximum(1.0 - (atm.r_bottom / r) ** 2, 0.0))
    x = np.clip((np.arccos(cos_h) - np.arccos(np.clip(mu_s, -1, 1))) / SUN_RADIUS, -1.0, 1.0)
    return 1.0 - (np.arccos(x) - x * np.sqrt(1.0 - x * x)) / math.pi, cos_h


def sun_transmittance(atm, r, mu_s):
    """(..., W): visible disc share times exp(-tau) toward the sun (the horizon ray's tau when
    the disc's centre is below the horizon)."""
    f, cos_h = disc_fraction(atm, r, mu_s)
    mu = np.maximum(mu_s, cos_h)
    tau = columns(atm, r, mu) @ atm.ext
    return f[..., None] * np.exp(-tau)


# --- view rays --------------------------------------------------------------------------

def view_xyz(atm, mu, nu, mu_s, nodes=1600, chunk=4):
    """XYZ toward view cosines mu (> horizon) with view-sun cosines nu, sun at mu_s."""
    mu, nu = np.atleast_1d(np.asarray(mu, float)), np.atleast_1d(np.asarray(nu, float))
    out = np.zeros(mu.shape + (3,))
    u = np.linspace(0.0, 1.0, nodes)
    r0 = atm.r0
    for a in range(0, mu.size, chunk):
        m, n = mu[a:a + chunk, None], nu[a:a + chunk, None]
        t = distance_to_top(atm, r0, m) * u * u
        r = np.sqrt(r0 * r0 + 2 * r0 * m * t + t * t)
        ms = np.clip((r0 * mu_s + t * n) / r, -1.0, 1.0)
        rho = atm.profiles(r - atm.r_bottom)
        dt = np.diff(t, axis=1)[..., None]
        col = np.concatenate([np.zeros(rho[:, :1].shape),
                              np.cumsum(0.5 * (rho[:, 1:] + rho[:, :-1]) * dt, axis=1)], axis=1)
        t_view = np.exp(-(col @ atm.ext))
        s_r = rho[..., :1] * atm.sca_r
        s_m = rho[..., 1:2] * atm.sca_m
        j = sun_transmittance(atm, r, ms) * (s_r * rayleigh_phase(n)[..., None]
                                              + s_m * atm.phase_m(n)[..., None])
        if atm.psi is not None:
            j = j + (s_r + s_m) * atm.psi(r, ms)
        f = t_view * j
        spectral = np.sum(0.5 * (f[:, 1:] + f[:, :-1]) * dt, axis=1)
        out[a:a + chunk] = spectral @ atm.weights
    return out


def direction_cosines(theta_deg, dphi_deg, sun_zenith_deg):
    th, dp, ts = (np.radians(np.asarray(v, float)) for v in (theta_deg, dphi_deg, sun_zenith_deg))
    mu = np.cos(th)
    nu = mu * np.cos(ts) + np.sin(th) * np.sin(ts) * np.cos(dp)
    return mu, nu, float(np.cos(ts))


# --- the test truth ---------------------------------------------------------------------

CASES = [  # (label, turbidity, ozone DU, altitude m, sun zenith deg)
    ("T3_sun30", 3.0, 300.0, 0.0, 30.0),
    ("T3_sun70", 3.0, 300.0, 0.0, 70.0),
    ("T3_sun85", 3.0, 300.0, 0.0, 85.0),
    ("T3_sun90", 3.0, 300.0, 0.0, 90.0),
    ("T3_sun94", 3.0, 300.0, 0.0, 94.0),
    ("T1_sun60_ozone0", 1.0, 0.0, 0.0, 60.0),
    ("T10_sun45", 10.0, 300.0, 0.0, 45.0),
    ("T3_sun80_alt10km", 3.0, 300.0, 10_000.0, 80.0),
]
# (zenith angle, azimuth from the sun), degrees; plus the point 5 deg from the sun.
VIEWS = [(0.0, 0.0), (30.0, 0.0), (30.0, 180.0), (60.0, 90.0), (80.0, 0.0), (80.0, 180.0),
         (88.0, 0.0), (88.0, 90.0), (88.0, 180.0), (89.5, 45.0)]


def truth():
    cases = []
    for label, T, du, alt, zs in CASES:
        atm = domegen_atmosphere(T, du, alt)
        views = list(VIEWS) + [(max(zs - 5.0, 0.5) if zs > 5.0 else zs + 5.0, 0.0)]
        views = [(th, dp) for th, dp in views if th < 89.9 or alt == 0.0]
        th, dp = np.array(views).T
        mu, nu, mu_s = direction_cosines(th, dp, zs)
        xyz = view_xyz(atm, mu, nu, mu_s)
        cases.append({"label": label, "turbidity": T, "ozone_du": du, "altitude_m": alt,
                      "sun_zenith_deg": zs,
                      "views": [{"zenith_deg": a, "dphi_deg": b, "xyz_kcd_m2": [float(v) for v in x]}
                                for (a, b), x in zip(views, xyz)]})
    return {
        "source": "tests/reference/physical_reference.py (numpy single scattering, see its docstring)",
        "scattering_orders": 1,
        "units": "CIE 1931 XYZ, Y in kcd/m^2",
        "frame": "zenith angle and azimuth relative to the sun's azimuth, degrees",
        "cases": cases,
    }


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--check", action="store_true")
    args = ap.parse_args(argv)
    data = truth()
    if args.check:
        old = json.load(open(OUT, encoding="utf-8"))
        worst = 0.0
        for a, b in zip(old["cases"], data["cases"]):
            for va, vb in zip(a["views"], b["views"]):
                for x, y in zip(va["xyz_kcd_m2"], vb["xyz_kcd_m2"]):
                    worst = max(worst, abs(x - y) / max(abs(y), 1e-30))
        print(f"largest relative change {worst:.2e}")
        return 0 if worst < 1e-9 else 1
    with open(OUT, "w", encoding="utf-8") as f:
        json.dump(data, f, indent=1)
        f.write("\n")
    print(f"wrote {OUT}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

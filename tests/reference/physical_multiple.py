#!/usr/bin/env python3
"""Hillaire 2020's multiple-scattering term Psi_ms in numpy, for physical_reference.py's engine.

S. Hillaire, "A Scalable and Production Ready Sky and Atmosphere Rendering Technique",
EGSR 2020, section 5.5: at a point x with the sun at cosine mu_s, with the isotropic phase
p_u = 1/(4 pi) over the whole sphere of directions w,
  L_2nd = int L'(w) p_u dw,  L'(w) = int_0^len T(x, y) sigma_s(y) p_u T_sun(y) dt
          + T(x, g) (rho/pi) max(mu_g, 0) T_sun(g) for rays that end on the ground (eqs. 6-7),
  f_ms  = int (int_0^len T(x, y) sigma_s(y) dt) p_u dw (eqs. 8-9),
  Psi_ms = L_2nd (1 + f_ms + ... + f_ms^(N-2)) (eq. 10 cut after order N).
Written from the paper for this engine (not from src/sky/physical/multiple.rs): directions by
Gauss-Legendre in mu (24 nodes) times 12 azimuths over [0, pi] (mirror-symmetric), 96
trapezoid nodes per ray (t = L u^2), the sun's transmittance from a table of column densities
on (altitude, zenith angle) at 0.25 km x 0.1 deg, bilinear; Psi tabulated on sun elevations
-30 ... 90 deg by 2 deg and n_h altitudes (0 ... top, quadratic; 17 by default), looked up
bilinearly in ln Psi. The test truth uses 32 x 4 directions, 65 altitudes and 1 deg steps of
elevation around the sun's: doubling each changes the skies by < 0.1 % (measured at T 6, sun
5 deg up; 17 altitudes were 1.8 % low there, the aerosol layer being thin).

    python3 tests/reference/physical_multiple.py   # rewrite tests/data/physical_multiple_scattering.json
        # (daylight skies only; the twilight integrand needs far more directions in mu, see
        # the direction grid in src/sky/physical/multiple.rs)
"""

import math

import numpy as np

import physical_reference as ref


class ColumnTable:
    """Column densities to the top on (altitude, zenith angle), bilinear."""

    def __init__(self, atm, dh=250.0, dth_deg=0.1):
        self.atm = atm
        top = atm.r_top - atm.r_bottom
        self.h = np.arange(0.0, top + dh / 2, dh)
        self.th = np.radians(np.arange(0.0, 180.0 + dth_deg / 2, dth_deg))
        H, TH = np.meshgrid(self.h, self.th, indexing="ij")
        r = atm.r_bottom + H
        cos_h = -np.sqrt(np.maximum(1.0 - (atm.r_bottom / r) ** 2, 0.0))
        mu = np.maximum(np.cos(TH), cos_h)  # below the horizon: the grazing ray
        self.col = np.zeros(H.shape + (3,))
        for i in range(H.shape[0]):
            self.col[i] = ref.columns(atm, r[i], mu[i])
        self.dh, self.dth = dh, math.radians(dth_deg)

    def transmittance(self, r, mu_s):
        atm = self.atm
        f, _ = ref.disc_fraction(atm, r, mu_s)
        fh = np.clip((r - atm.r_bottom) / self.dh, 0, len(self.h) - 1.000001)
        ft = np.clip(np.arccos(np.clip(mu_s, -1, 1)) / self.dth, 0, len(self.th) - 1.000001)
        i, j = fh.astype(int), ft.astype(int)
        a, b = (fh - i)[..., None], (ft - j)[..., None]
        c = self.col
        col = ((1 - a) * ((1 - b) * c[i, j] + b * c[i, j + 1])
               + a * ((1 - b) * c[i + 1, j] + b * c[i + 1, j + 1]))
        return f[..., None] * np.exp(-(col @ atm.ext))


def hillaire_psi(atm, orders=20, n_mu=24, n_phi=12, nodes=96, elevations_deg=None, n_h=17):
    """A callable psi(r, mu_s) -> (..., W) for `atm` (its albedo lights the ground), tabulated
    on `elevations_deg` (default -30 ... 90 by 2; lookups clamp to the range)."""
    table = ColumnTable(atm)
    top = atm.r_top - atm.r_bottom
    if elevations_deg is None:
        elevations_deg = np.arange(-30.0, 90.0 + 1e-9, 2.0)
    elev = np.radians(np.asarray(elevations_deg, float))
    heights = top * (np.arange(n_h) / (n_h - 1.0)) ** 2
    gx, gw = np.polynomial.legendre.leggauss(n_mu)
    phis = math.pi * (np.arange(n_phi) + 0.5) / n_phi
    MU, PHI = np.meshgrid(gx, phis, indexing="ij")
    MU, PHI = MU.ravel(), PHI.ravel()
    wdir = (np.repeat(gw, n_phi) * (2.0 * math.pi / n_phi)) / (4.0 * math.pi)  # dw p_u
    u = np.linspace(0.0, 1.0, nodes)
    W = atm.ext.shape[1]
    log_psi = np.zeros((len(heights), len(elev), W))
    p_u = 1.0 / (4.0 * math.pi)
    for ih, h in enumerate(heights):
        r = atm.r_bottom + min(h, top - 1.0)
        ground = (MU < 0) & (r * r * (MU * MU - 1) + atm.r_bottom ** 2 >= 0)
        disc = np.maximum(r * r * (MU * MU - 1) + atm.r_bottom ** 2, 0.0)
        length = np.where(ground, -r * MU - np.sqrt(disc), ref.distance_to_top(atm, r, MU))
        t = length[:, None] * u * u
        rt = np.sqrt(np.maximum(r * r + 2 * r * MU[:, None] * t + t * t, atm.r_bottom ** 2))
        rho = atm.profiles(rt - atm.r_bottom)
        dt = np.diff(t, axis=1)[..., None]
        col = np.concatenate([np.zeros(rho[:, :1].shape),
                              np.cumsum(0.5 * (rho[:, 1:] + rho[:, :-1]) * dt, axis=1)], axis=1)
        t_view = np.exp(-(col @ atm.ext))
        sig_s = rho[..., :1] * atm.sca_r + rho[..., 1:2] * atm.sca_m
        g_f = t_view * sig_s
        f_ms = np.einsum("d,dw->w", wdir, np.sum(0.5 * (g_f[:, 1:] + g_f[:, :-1]) * dt, axis=1))
        sin_v = np.sqrt(np.maximum(1 - MU * MU, 0))
        for ie, el in enumerate(elev):
            mu_s, sin_s = math.sin(el), math.cos(el)
            nu = MU * mu_s + sin_v * sin_s * np.cos(PHI)
            ms = np.clip((r * mu_s + t * nu[:, None]) / rt, -1, 1)
            f = g_f * p_u * table.transmittance(rt, ms)
            lp = np.sum(0.5 * (f[:, 1:] + f[:, :-1]) * dt, axis=1)
            if atm.albedo > 0:
                mu_g = np.clip((r * mu_s + length * nu) / atm.r_bottom, -1, 1)
                lit = ground & (mu_g > 0)
                tg = table.transmittance(np.full(MU.shape, atm.r_bottom), mu_g)
                lp += np.where(lit[:, None], t_view[:, -1] * atm.albedo / math.pi
                               * np.maximum(mu_g, 0)[:, None] * tg, 0.0)
            l2 = np.einsum("d,dw->w", wdir, lp)
            fc = np.clip(f_ms, 0, 0.999999)
            series = (1 - fc ** (orders - 1)) / (1 - fc) if orders > 1 else 0.0 * fc
            log_psi[ih, ie] = np.log(np.maximum(l2 * series, 1e-30))

    def psi(r, mu_s):
        fh = np.interp(r - atm.r_bottom, heights, np.arange(len(heights)))
        fe = np.interp(np.degrees(np.arcsin(np.clip(mu_s, -1, 1))), np.degrees(elev), np.arange(len(elev)))
        i = np.minimum(fh.astype(int), len(heights) - 2)
        j = np.minimum(fe.astype(int), len(elev) - 2)
        a, b = (fh - i)[..., None], (fe - j)[..., None]
        L = log_psi
        v = ((1 - a) * ((1 - b) * L[i, j] + b * L[i, j + 1]) + a * ((1 - b) * L[i + 1, j] + b * L[i + 1, j + 1]))
        return np.exp(v)

    psi.table = (heights, elev, log_psi)
    return psi


# --- the test truth: multiple scattering in daylight ------------------------------------

OUT = ref.os.path.join(ref.ROOT, "tests", "data", "physical_multiple_scattering.json")
CASES = [  # (label, turbidity, ozone DU, ground albedo, sun zenith deg)
    ("T3_sun30_albedo0.1", 3.0, 300.0, 0.1, 30.0),
    ("T3_sun70_albedo0.3", 3.0, 300.0, 0.3, 70.0),
    ("T1.5_sun45_albedo0", 1.5, 300.0, 0.0, 45.0),
    ("T6_sun85_albedo0.1", 6.0, 300.0, 0.1, 85.0),
]


def truth():
    cases = []
    for label, T, du, albedo, zs in CASES:
        atm = ref.domegen_atmosphere(T, du, 0.0, albedo=albedo)
        el = 90.0 - zs
        atm.psi = hillaire_psi(atm, n_mu=32, n_phi=4, n_h=65,
                               elevations_deg=np.arange(el - 8.0, el + 8.1, 1.0))
        views = list(ref.VIEWS) + [(zs - 5.0, 0.0)]
        th, dp = np.array(views).T
        mu, nu, mu_s = ref.direction_cosines(th, dp, zs)
        xyz = ref.view_xyz(atm, mu, nu, mu_s)
        cases.append({"label": label, "turbidity": T, "ozone_du": du, "ground_albedo": albedo,
                      "altitude_m": 0.0, "sun_zenith_deg": zs,
                      "views": [{"zenith_deg": a, "dphi_deg": b, "xyz_kcd_m2": [float(v) for v in x]}
                                for (a, b), x in zip(views, xyz)]})
    return {
        "source": "tests/reference/physical_multiple.py (numpy, Hillaire 2020 Psi_ms, see its docstring)",
        "scattering_orders": 20,
        "units": "CIE 1931 XYZ, Y in kcd/m^2",
        "frame": "zenith angle and azimuth relative to the sun's azimuth, degrees",
        "cases": cases,
    }


if __name__ == "__main__":
    import json
    with open(OUT, "w", encoding="utf-8") as f:
        json.dump(truth(), f, indent=1)
        f.write("\n")
    print(f"wrote {OUT}")

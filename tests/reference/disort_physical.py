#!/usr/bin/env python3
"""A DISORT reference for domegen's physical sky: sky luminance, CIE xy and diffuse horizontal
illuminance from the discrete-ordinate solution of the radiative transfer equation (Stamnes,
Tsay, Wiscombe & Jayaweera 1988, "Numerically stable algorithm for discrete-ordinate-method
radiative transfer in multiple scattering and emitting layered media", Appl. Opt. 27, 2502)
in cdisort 2.1.3 through its Python binding nanodisort (PyPI), for the atmosphere of
src/sky/physical/ rebuilt here from its constants.

The atmosphere (src/sky/physical/atmosphere.rs and spectrum.rs): a shell 6360-6460 km; air
with an 8 km exponential profile and the Rayleigh coefficient of Bucholtz 1995 with Peck &
Reeder's refractive index (physical_reference.rayleigh_per_m); aerosols with a 1.2 km profile,
vertical optical depth (0.04608 T - 0.04586) lambda_um^-1.3, single-scattering albedo 0.9 and
the Cornette-Shanks phase function with g = 0.8; ozone in the 10-25-40 km tent with 300 DU and
the cross sections of spectrum.rs; a Lambertian ground. The 48 cells of 10 nm (365 ... 835 nm)
are solved one by one. Luminance and colour: Y = sum_k W_k R_k with W_k = 0.683 x cell mean of
the CIE 1931 2 degree CMF (domegen's 5 nm table in src/colour/cie1931.rs, linear at 1 nm) x
the cell's solar irradiance (SOLAR_IRRADIANCE in spectrum.rs) x 10 nm, R_k the radiance per
unit solar irradiance (sr^-1): Y in kcd/m^2, the diffuse illuminance in klx. The tables are
parsed from the Rust sources, so the comparison tests the transfer, not the inputs.

Why this set-up. DISORT is plane-parallel; its pseudo-spherical option (spher, Dahlback &
Stamnes 1991) attenuates the sun's beam along the curved path to each layer but keeps the
scattered light's paths straight and flat, so near the horizon (view zenith 85 deg: flat air
mass 11.5 against 10.3 on the shell) its radiances are not those of domegen's shell. So:
  radiance = SS_shell + (U_disort - SS_disort) * SS_shell / SS_disort
- SS_shell: single scattering on the curved view ray of the shell, marched here (1200 nodes
  t = L u^2, trapezoids; the sun's columns by Gauss-Legendre from physical_reference.columns,
  its disc cut by the horizon from physical_reference.sun_transmittance);
- U_disort: DISORT's radiance, 50 layers (levels at 100 km (i/50)^2, the top), 32 streams, 64 Legendre
  moments of each layer's Rayleigh + Cornette-Shanks mixture, delta-M with the Nakajima-Tanaka
  intensity correction (cdisort's intensity_correction with old_intensity_correction: TMS and
  IMS from the 64 moments), pseudo-spherical beam (spher, radius 6360 km);
- SS_disort: the same DISORT run's own single scattering, obtained as the limit
  U(eps * omega) / eps with eps = 1e-6 and the ground black (single scattering is linear in
  omega, higher orders are O(eps^2); with the TMS this is the exact-phase single scattering
  of DISORT's pseudo-spherical layered medium). U - SS_disort is then DISORT's orders >= 2
  (the delta-M truncated peak included: light scattered into the peak and again is order 2);
- the orders >= 2 are carried to the shell by the ratio of the single scatterings along the
  same view direction, the path ratio. It is 1 within a few per cent except at the lowest
  views, where it carries the flat-versus-curved path difference the diffuse light shares.
The diffuse horizontal illuminance is DISORT's diffuse downward flux at the ground (the
pseudo-spherical flux; the horizon's share of it is small at the suns used).

Validation (--validate; exits 1 on failure; figures written into the JSON's header):
- energy: omega = 1, no ozone, black ground, plane-parallel, 365 and 555 nm, T 1.5 and 6, sun
  at 30 and 75 deg: reflected flux at the top + total flux at the ground = the incident mu0 F0
  (within 1e-4 relative; the pseudo-spherical beam's excess, which is not conservative, is
  recorded too);
- single scattering, plane-parallel, sun at 60 deg, every 6th cell, views 10-85 deg at
  azimuths 0/90/180 (2 deg from the sun included): DISORT against the closed form of the
  layered medium (plane_single), (a) in the thin limit, all optical depths x 1e-2 and x 1e-3
  (the residual, orders >= 2, must fall with tau: below 1e-2 and 5x smaller at x 1e-3), and
  (b) in the omega x 1e-6 limit at full depth, the SS_disort used above (within 1e-4);
- resolution (recorded, not checked): 64 streams with 128 moments, and 100 layers, at 555 nm
  with the sun at 75 deg and T 6 (resolution());
- orders >= 2 at 555 nm against physical_montecarlo.trace (the Monte Carlo of this folder,
  spherical) on two suns, T 3, ground albedo 0.1: within 3 standard errors + 2 %.

Needs numpy and nanodisort (pip install numpy nanodisort; 0.3.0 binds cdisort 2.1.3). The run
is deterministic (the Monte Carlo is seeded) and takes 12-16 minutes on 2 cores, 4-6 of them
the Monte Carlo. The path ratio of the written skies is 0.93-1.00.

    python3 tests/reference/disort_physical.py             # rewrite tests/data/disort_physical.json
    python3 tests/reference/disort_physical.py --validate  # the checks above only
"""

import argparse
import json
import math
import os
import re
import sys
import time

import numpy as np

import nanodisort as nd

import physical_reference as ref

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
OUT = os.path.join(ROOT, "tests", "data", "disort_physical.json")

R_BOTTOM_KM = ref.R_BOTTOM / 1000.0
TOP_M = ref.R_TOP - ref.R_BOTTOM
NLYR, NSTR, NMOM = 50, 32, 64
EPS = 1e-6
WL = ref.WAVELENGTHS_NM
CS_G = 0.8
MIE_ALBEDO = 0.9
RAYLEIGH_H, MIE_H = 8000.0, 1200.0


# --- inputs from the Rust sources -------------------------------------------------------

def rust_table(path, name, count):
    text = open(os.path.join(ROOT, path), encoding="utf-8").read()
    block = re.search(name + r"[^=]*= \[(.*?)\];", text, re.S).group(1)
    block = re.sub(r"//[^\n]*", "", block)
    values = [float(v) for v in re.findall(r"[-+]?[0-9]*\.?[0-9]+(?:e[-+]?[0-9]+)?", block)]
    assert len(values) == count, (name, len(values))
    return np.array(values)


def colour_weights():
    """(48, 3) kcd/m^2 per sr^-1 of response, as src/sky/physical/spectrum.rs forms them."""
    sun = rust_table("src/sky/physical/spectrum.rs", "SOLAR_IRRADIANCE", 48)
    cmf5 = rust_table("src/colour/cie1931.rs", "CIE1931_2DEG_5NM", 95 * 3).reshape(95, 3)
    nm = np.arange(360.0, 840.0, 1.0) + 0.5
    grid = 360.0 + 5.0 * np.arange(95)
    cmf = np.stack([np.interp(nm, grid, cmf5[:, k], right=0.0) for k in range(3)], axis=1)
    cells = cmf.reshape(48, 10, 3).mean(axis=1)
    return 0.683 * cells * sun[:, None] * 10.0


def coefficients(turbidity, ozone_du=300.0):
    """(3, 48) per unit density: Rayleigh, aerosol extinction, ozone at the tent's peak (m^-1)."""
    beta = max(0.04608 * turbidity - 0.04586, 0.0)
    return np.stack([ref.rayleigh_per_m(WL), beta * (WL / 1000.0) ** -1.3 / MIE_H,
                     ref.ozone_cross_sections() * ozone_du * ref.DOBSON_M2 / 15_000.0])


def shell(turbidity, albedo, ozone_du=300.0):
    ext = coefficients(turbidity, ozone_du)
    return ref.Atmosphere(ref.domegen_profiles, ext, ext[0], MIE_ALBEDO * ext[1], ref.cornette_shanks,
                          colour_weights(), albedo=albedo)


# --- layers ------------------------------------------------------------------------------

def levels_m():
    return TOP_M * (np.arange(NLYR, -1, -1) / NLYR) ** 2  # top first, 0 last


def tent_integral(z):
    """int_0^z of the ozone tent (m)."""
    z = np.clip(z, 10_000.0, 40_000.0)
    a = np.minimum(z, 25_000.0) - 10_000.0
    b = np.maximum(z - 25_000.0, 0.0)
    return a * a / 30_000.0 + b - b * b / 30_000.0


def layer_columns():
    """(NLYR, 3) column densities (m) of air, aerosols, ozone per layer, top layer first."""
    z = levels_m()
    hi, lo = z[:-1], z[1:]
    col = [RAYLEIGH_H * (np.exp(-lo / RAYLEIGH_H) - np.exp(-hi / RAYLEIGH_H)),
           MIE_H * (np.exp(-lo / MIE_H) - np.exp(-hi / MIE_H)),
           tent_integral(hi) - tent_integral(lo)]
    return np.stack(col, axis=1)


_X, _W = np.polynomial.legendre.leggauss(4000)


def legendre_moments(phase, n=NMOM):
    """chi_l = 1/2 int P(mu) P_l(mu) dmu of P = 4 pi phase (chi_0 = 1)."""
    p = 4.0 * math.pi * phase(_X)
    out = np.zeros(n + 1)
    p0, p1 = np.ones_like(_X), _X.copy()
    for l in range(n + 1):
        pl = p0 if l == 0 else p1
        out[l] = 0.5 * np.sum(_W * p * pl)
        if l >= 1:
            p0, p1 = p1, ((2 * l + 1) * _X * p1 - l * p0) / (l + 1)
    return out / out[0]


CHI_CS = legendre_moments(lambda m: ref.cornette_shanks(m, CS_G))
CHI_R = legendre_moments(ref.rayleigh_phase)


def optics(ext, scale=1.0, omega_scale=1.0, absorb=True):
    """Layer optical depth, single-scattering albedo (48, NLYR) and moments (NMOM+1, NLYR, 48)."""
    col = layer_columns()
    tau_r = col[:, 0][None, :] * ext[0][:, None]
    tau_m = col[:, 1][None, :] * ext[1][:, None]
    tau_o = col[:, 2][None, :] * ext[2][:, None] if absorb else 0.0 * tau_r
    sca_m = MIE_ALBEDO * tau_m if absorb else tau_m
    dtau = (tau_r + tau_m + tau_o) * scale
    sca = (tau_r + sca_m) * scale
    # cdisort 2.1.3 returns NaN for albedos within ~1e-13 of 1 (the pure-air top layers at
    # 800+ nm); 1 - 1e-9 changes the radiances by < 1e-8.
    ssalb = np.clip(sca / dtau * omega_scale, 0.0, 1.0 - 1e-9)
    f_r = tau_r / (tau_r + sca_m)
    pmom = (f_r.T[None, :, :] * CHI_R[:, None, None] + (1 - f_r).T[None, :, :] * CHI_CS[:, None, None])
    pmom[0] = 1.0
    return dtau, ssalb, np.asfortranarray(pmom)


def solve(ext, mu0, umu, phi, albedo, scale=1.0, omega_scale=1.0, absorb=True, spher=True,
          correction=True):
    """DISORT per cell: (uu (cells, numu, 2, nphi), flup, rfldn, rfldir (cells, 2)) at tau 0 and bottom."""
    dtau, ssalb, pmom = optics(ext, scale, omega_scale, absorb)
    s = nd.BatchSolver(nthreads=2)
    s.nstr, s.nlyr, s.nmom = NSTR, NLYR, NMOM
    s.ntau, s.numu, s.nphi = 2, len(umu), len(phi)
    s.usrtau, s.usrang, s.lamber, s.onlyfl, s.quiet = True, True, True, False, True
    s.intensity_correction = correction
    s.old_intensity_correction = correction
    s.spher = spher
    s.umu0, s.phi0 = mu0, 0.0
    s.accur = 0.0
    if spher:
        s.radius = R_BOTTOM_KM
        s.set_zd(levels_m() / 1000.0)
    s.set_umu(np.asarray(umu, float))
    s.set_phi(np.asarray(phi, float))
    s.allocate(ext.shape[1])
    s.set_utau_batched(np.stack([np.zeros(ext.shape[1]), dtau.sum(axis=1)], axis=1))
    s.set_dtauc(dtau)
    s.set_ssalb(ssalb)
    s.set_pmom(pmom)
    s.set_fbeam(np.ones(ext.shape[1]))
    s.set_albedo(np.full(ext.shape[1], albedo))
    s.solve()
    return np.array(s.uu), np.array(s.flup), np.array(s.rfldn), np.array(s.rfldir), dtau, ssalb


def plane_single(ext_k, mu0, mu, nu, scale=1.0):
    """Single scattering at the ground of the layered plane-parallel medium (sr^-1 per unit
    irradiance), exact: sum_i omega_i P_i / (4 pi mu) e^(-tau_i / mu0) e^(-(tau_b - tau_i - d_i) / mu)
    int_0^d_i e^(-t / mu0 - (d_i - t) / mu) dt, tau_i the depth of layer i's top, tau_b the ground's."""
    col = layer_columns()
    sr = col[:, 0] * ext_k[0] * scale
    sm = col[:, 1] * ext_k[1] * scale * MIE_ALBEDO
    d = sr + col[:, 1] * ext_k[1] * scale + col[:, 2] * ext_k[2] * scale
    top = np.concatenate([[0.0], np.cumsum(d)[:-1]])
    tb = d.sum()
    mu, nu = np.asarray(mu)[None, :], np.asarray(nu)[None, :]
    a = 1.0 / mu0 - 1.0 / mu
    dd = d[:, None]
    integral = np.where(np.abs(a * dd) > 1e-8, np.exp(-dd / mu) * np.expm1(-a * dd) / -a, dd * np.exp(-dd / mu))
    src = sr[:, None] * ref.rayleigh_phase(nu) + sm[:, None] * ref.cornette_shanks(nu)
    return np.sum(src / d[:, None] * np.exp(-top[:, None] / mu0) * np.exp(-(tb - top[:, None] - dd) / mu)
                  * integral / mu, axis=0)


# --- single scattering on the shell --------------------------------------------------------

def shell_geometry(atm, theta_deg, dphi_deg, sun_zenith_deg, nodes=1200, chunk=16):
    """What single scattering on the shell needs that does not depend on the wavelength: per
    view and node (t = L u^2), the trapezoid weights, densities, columns to the observer and
    to the sun, the sun's visible disc share, and the view-sun cosines."""
    mu, nu, mu_s = ref.direction_cosines(theta_deg, dphi_deg, sun_zenith_deg)
    u = np.linspace(0.0, 1.0, nodes)
    r0 = atm.r0
    parts = []
    for a in range(0, mu.size, chunk):
        m, n = mu[a:a + chunk, None], nu[a:a + chunk, None]
        t = ref.distance_to_top(atm, r0, m) * u * u
        r = np.sqrt(r0 * r0 + 2 * r0 * m * t + t * t)
        ms = np.clip((r0 * mu_s + t * n) / r, -1.0, 1.0)
        rho = atm.profiles(r - atm.r_bottom)
        dt = np.diff(t, axis=1)
        col = np.concatenate([np.zeros(rho[:, :1].shape),
                              np.cumsum(0.5 * (rho[:, 1:] + rho[:, :-1]) * dt[..., None], axis=1)], axis=1)
        frac, cos_h = ref.disc_fraction(atm, r, ms)
        col_sun = ref.columns(atm, r, np.maximum(ms, cos_h))
        w = np.zeros_like(t)
        w[:, 1:] += 0.5 * dt
        w[:, :-1] += 0.5 * dt
        parts.append((w, rho, col + col_sun, frac, n[:, 0]))
    return [np.concatenate(x, axis=0) for x in zip(*parts)]


def shell_single(atm, geometry):
    """(n, 48) single-scattered radiance per unit solar irradiance (sr^-1) at the ground, on
    the shell's curved view rays: int T(o, x) [sigma_R p_R + sigma_M p_CS] T_sun(x) dt."""
    w, rho, col, frac, nu = geometry
    out = np.zeros((w.shape[0], len(WL)))
    for a in range(0, w.shape[0], 16):
        sl = slice(a, a + 16)
        n = nu[sl, None, None]
        j = (np.exp(-(col[sl] @ atm.ext)) * frac[sl, :, None]
             * (rho[sl, :, :1] * atm.sca_r * ref.rayleigh_phase(n) + rho[sl, :, 1:2] * atm.sca_m * atm.phase_m(n)))
        out[sl] = np.einsum("vn,vnk->vk", w[sl], j)
    return out


# --- the sky of one case -------------------------------------------------------------------

PHIS = [0.0, 5.0, 10.0, 20.0, 45.0, 90.0, 135.0, 180.0]


def view_grid(sun_zenith):
    thetas = sorted(set(list(np.arange(0.0, 85.1, 5.0))
                        + [v for v in (sun_zenith - 3, sun_zenith - 2, sun_zenith + 2, sun_zenith + 3) if v <= 85]))
    return np.array(thetas)


def sky(turbidity, sun_zenith, albedos, ss_cache):
    """Per albedo: list of views (theta, dphi, Y, x, y, spectral parts) and the diffuse flux."""
    atm = shell(turbidity, 0.0)
    thetas = view_grid(sun_zenith)
    umu = -np.cos(np.radians(thetas))  # ascending, as DISORT wants
    mu0 = math.cos(math.radians(sun_zenith))
    th_all = np.repeat(thetas, len(PHIS))
    ph_all = np.tile(PHIS, len(thetas))
    if sun_zenith not in ss_cache:
        ss_cache[sun_zenith] = shell_geometry(atm, th_all, ph_all, sun_zenith)
    ss_shell = shell_single(atm, ss_cache[sun_zenith]).reshape(len(thetas), len(PHIS), -1)
    eps = solve(atm.ext, mu0, umu, PHIS, 0.0, omega_scale=EPS)
    ss_dis = eps[0][:, :, 1, :].transpose(1, 2, 0) / EPS  # (theta, phi, 48)
    w = atm.weights
    results = {}
    for albedo in albedos:
        uu, flup, rfldn, rfldir, _, _ = solve(atm.ext, mu0, umu, PHIS, albedo)
        total = uu[:, :, 1, :].transpose(1, 2, 0)
        ratio = ss_shell / ss_dis
        ms = (total - ss_dis) * ratio
        rad = ss_shell + ms
        xyz = rad @ w
        views = []
        for i, th in enumerate(thetas):
            for k, ph in enumerate(PHIS):
                if th == 0.0 and ph != 0.0:
                    continue
                gamma = math.degrees(math.acos(np.clip(float(ref.direction_cosines(th, ph, sun_zenith)[1]), -1, 1)))
                if gamma < 1.0:
                    continue
                X, Y, Z = xyz[i, k]
                views.append({"zenith_deg": float(th), "dphi_deg": float(ph),
                              "Y_kcd_m2": round(float(Y), 6),
                              "xy": [round(float(X / (X + Y + Z)), 5), round(float(Y / (X + Y + Z)), 5)],
                              "single_share": round(float((ss_shell[i, k] @ w[:, 1]) / Y), 4),
                              "path_ratio": round(float(ratio[i, k] @ w[:, 1] / w[:, 1].sum()), 4)})
        results[albedo] = {"views": views,
                           "diffuse_horizontal_klx": float(rfldn[:, 1] @ w[:, 1]),
                           "direct_horizontal_klx": float(rfldir[:, 1] @ w[:, 1])}
    return results


# --- validation ------------------------------------------------------------------------------

def validate():
    figs = {}
    ok = True
    # energy
    worst = 0.0
    worst_ps = 0.0
    for T in (1.5, 6.0):
        for zs in (30.0, 75.0):
            ext = coefficients(T)
            mu0 = math.cos(math.radians(zs))
            uu, flup, rfldn, rfldir, _, _ = solve(ext, mu0, [-1.0, -0.5, 0.5, 1.0], [0.0], 0.0,
                                                  absorb=False, spher=False)
            bal = (flup[:, 0] + rfldn[:, 1] + rfldir[:, 1]) / mu0 - 1.0
            worst = max(worst, float(np.max(np.abs(bal[[0, 19]]))))
            _, flup, rfldn, rfldir, _, _ = solve(ext, mu0, [-1.0, -0.5, 0.5, 1.0], [0.0], 0.0, absorb=False)
            bal = (flup[:, 0] + rfldn[:, 1] + rfldir[:, 1]) / mu0 - 1.0
            worst_ps = max(worst_ps, float(np.max(np.abs(bal[[0, 19]]))))
    figs["energy_conservation_max_rel_error"] = worst
    figs["energy_pseudo_spherical_beam_max_rel_excess"] = worst_ps
    ok &= worst < 1e-4
    # single scattering: the closed form of the layered plane-parallel medium against DISORT
    # in the thin limit (all tau x 1e-3) and against the omega x 1e-6 limit at full depth
    ext = coefficients(3.0)
    zs, mu0 = 60.0, 0.5
    thetas = np.array([10.0, 30.0, 50.0, 58.0, 62.0, 70.0, 85.0])
    phis = [0.0, 90.0, 180.0]
    umu = -np.cos(np.radians(thetas))
    for label, scale, om in (("thin_limit_1e-2", 1e-2, 1.0), ("thin_limit_1e-3", 1e-3, 1.0),
                             ("omega_limit", 1.0, EPS)):
        uu, _, _, _, dtau, ssalb = solve(ext, mu0, umu, phis, 0.0, scale=scale, omega_scale=om, spher=False)
        far = aureole = 0.0
        for ip, ph in enumerate(phis):
            mu, nu, _ = ref.direction_cosines(thetas, np.full(len(thetas), ph), zs)
            for k in range(0, 48, 6):
                closed = plane_single(ext[:, k], mu0, mu, nu, scale) * om
                err = np.abs(uu[k, :, 1, ip] / closed - 1.0)
                near = np.degrees(np.arccos(np.clip(nu, -1, 1))) < 5.0
                far = max(far, float(np.max(err[~near])))
                if near.any():
                    aureole = max(aureole, float(np.max(err[near])))
        figs[label + "_max_rel_error"] = far
        figs[label + "_aureole_2deg_max_rel_error"] = aureole
    # the thin limit's residual is the orders >= 2, linear in tau (below tau x 1e-4 cdisort's
    # rounding takes over: 1-2 %); the omega limit is single scattering exactly
    ok &= figs["thin_limit_1e-3_max_rel_error"] < min(1e-2, 0.2 * figs["thin_limit_1e-2_max_rel_error"])
    ok &= figs["omega_limit_max_rel_error"] < 1e-4
    # orders >= 2 against the Monte Carlo of physical_montecarlo.py
    import physical_montecarlo as pmc
    k = int(round((555.0 - 365.0) / 10.0))
    mc_rows = []
    for zs, paths in ((30.0, 20000), (60.0, 20000)):
        ext = coefficients(3.0)
        mono = ref.Atmosphere(ref.domegen_profiles, ext[:, k:k + 1], ext[0, k:k + 1],
                              MIE_ALBEDO * ext[1, k:k + 1], ref.cornette_shanks, np.ones((1, 3)), albedo=0.1)
        views = [(0.0, 0.0), (45.0, 180.0), (60.0, 90.0), (85.0, 0.0), (85.0, 90.0), (85.0, 180.0)]
        th = np.array([v[0] for v in views])
        thetas = np.array(sorted(set(th)))
        umu = -np.cos(np.radians(thetas))
        mu0 = math.cos(math.radians(zs))
        tot = solve(ext, mu0, umu, [0.0, 90.0, 180.0], 0.1)[0][k, :, 1, :]
        eps = solve(ext, mu0, umu, [0.0, 90.0, 180.0], 0.0, omega_scale=EPS)[0][k, :, 1, :] / EPS
        rng = np.random.default_rng(1)
        s = math.radians(zs)
        sun = np.array([math.sin(s), 0.0, math.cos(s)])
        for a, b in views:
            i, j = list(thetas).index(a), [0.0, 90.0, 180.0].index(b)
            ssh = shell_single(shell(3.0, 0.1), shell_geometry(shell(3.0, 0.1), [a], [b], zs))[0, k]
            dis = (tot[i, j] - eps[i, j]) * ssh / eps[i, j]
            ta, tb = math.radians(a), math.radians(b)
            v = np.array([math.sin(ta) * math.cos(tb), math.sin(ta) * math.sin(tb), math.cos(ta)])
            tally = pmc.trace(mono, v, sun, paths, rng)
            ms = tally[1:].sum(axis=0)
            mc, err = float(ms.mean()), float(ms.std() / math.sqrt(paths))
            good = abs(dis - mc) <= 3 * err + 0.02 * mc
            ok &= good
            mc_rows.append({"sun_zenith_deg": zs, "zenith_deg": a, "dphi_deg": b, "disort": dis,
                            "monte_carlo": mc, "mc_std_error": err, "ratio": dis / mc})
            print(f"MC sun {zs:g} view ({a:g}, {b:g}): DISORT {dis:.4e} MC {mc:.4e} +- {err:.1e} "
                  f"ratio {dis / mc:.4f}{'' if good else '  FAIL'}", flush=True)
    figs["orders_2plus_vs_monte_carlo_555nm_T3_albedo0.1"] = mc_rows
    figs["resolution"] = resolution()
    figs["passed"] = bool(ok)
    return figs, ok


def resolution():
    """DISORT's orders >= 2 and single scattering at 555 nm, sun at 75 deg, T 6, albedo 0.1,
    with 64 streams and 128 moments, and with 100 layers, against the set-up used: the
    largest relative change over views 0-85 deg at five azimuths."""
    global NSTR, NLYR, NMOM, CHI_CS, CHI_R
    saved = NSTR, NLYR, NMOM, CHI_CS, CHI_R
    ext = coefficients(6.0)[:, 19:20]
    mu0 = math.cos(math.radians(75.0))
    umu = -np.cos(np.radians([0.0, 30.0, 60.0, 72.0, 78.0, 85.0]))
    phis = [0.0, 20.0, 45.0, 90.0, 180.0]
    parts = {}
    try:
        for label, (nstr, nlyr, nmom) in (("base", saved[:3]), ("streams_64_moments_128", (64, NLYR, 128)),
                                          ("layers_100", (NSTR, 100, NMOM))):
            NSTR, NLYR, NMOM = nstr, nlyr, nmom
            CHI_CS = legendre_moments(lambda m: ref.cornette_shanks(m, CS_G), nmom)
            CHI_R = legendre_moments(ref.rayleigh_phase, nmom)
            tot = solve(ext, mu0, umu, phis, 0.1)[0][0, :, 1, :]
            ss = solve(ext, mu0, umu, phis, 0.0, omega_scale=EPS)[0][0, :, 1, :] / EPS
            parts[label] = (tot - ss, ss)
    finally:
        NSTR, NLYR, NMOM, CHI_CS, CHI_R = saved
    base = parts.pop("base")
    return {label: {"orders_2plus_max_rel_change": float(np.max(np.abs(v[0] / base[0] - 1))),
                    "single_max_rel_change": float(np.max(np.abs(v[1] / base[1] - 1)))}
            for label, v in parts.items()}


CASES = [(zs, T) for zs in (30.0, 60.0, 75.0) for T in (1.5, 3.0, 6.0)]
ALBEDOS = (0.1, 0.0)


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--validate", action="store_true", help="run the checks only, exit 1 on failure")
    args = ap.parse_args(argv)
    t0 = time.time()
    figs, ok = validate()
    print(json.dumps({k: v for k, v in figs.items() if not isinstance(v, list)}), flush=True)
    print(f"validation {'passed' if ok else 'FAILED'} in {time.time() - t0:.0f} s", flush=True)
    if args.validate:
        return 0 if ok else 1
    t1 = time.time()
    cache = {}
    cases = []
    for zs, T in CASES:
        res = sky(T, zs, ALBEDOS, cache)
        for albedo in ALBEDOS:
            r = res[albedo]
            cases.append({"sun_zenith_deg": zs, "turbidity": T, "ground_albedo": albedo, "ozone_du": 300.0,
                          "altitude_m": 0.0, "diffuse_horizontal_klx": round(r["diffuse_horizontal_klx"], 5),
                          "direct_horizontal_klx": round(r["direct_horizontal_klx"], 5), "views": r["views"]})
        print(f"sun {zs:g} T {T:g}: {time.time() - t1:.0f} s", flush=True)
    data = {
        "source": "tests/reference/disort_physical.py (see its docstring)",
        "provenance": "domegen's physical atmosphere (src/sky/physical/) rebuilt from its constants; "
                      "solar and CMF tables parsed from src/sky/physical/spectrum.rs and src/colour/cie1931.rs",
        "solver": "cdisort 2.1.3 (Stamnes et al. 1988) via nanodisort " + nd.__version__,
        "settings": {"layers": NLYR, "layer_levels": f"{TOP_M / 1000:g} km (i/50)^2", "streams": NSTR, "legendre_moments": NMOM,
                     "delta_m": True, "intensity_correction": "Nakajima-Tanaka (old_intensity_correction)",
                     "beam": "pseudo-spherical, radius 6360 km", "wavelength_cells": 48,
                     "single_scattering": "marched on the shell's curved view rays (1200 nodes)",
                     "orders_2plus": "DISORT total minus DISORT single scattering (omega x 1e-6 limit), "
                                     "times the shell/DISORT single-scattering ratio per cell"},
        "units": "Y in kcd/m^2, CIE 1931 xy; illuminance in klx",
        "frame": "view zenith angle and azimuth from the sun's azimuth, degrees; views within 1 deg "
                 "of the sun left out",
        "validation": figs,
        "run_time_s": round(time.time() - t0, 1),
        "cases": cases,
    }
    with open(OUT, "w", encoding="utf-8") as f:
        json.dump(data, f, separators=(",", ":"))
        f.write("\n")
    print(f"wrote {OUT} ({os.path.getsize(OUT) / 1000:.0f} kB) in {time.time() - t0:.0f} s")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

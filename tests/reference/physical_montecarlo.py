#!/usr/bin/env python3
"""Multiple scattering by Monte Carlo, at one wavelength, against the two approximations the
issue-15 comparison with Blender puts side by side: Hillaire 2020's Psi_ms (domegen's, here
physical_multiple.py) and Blender 5.0.1's fitted constant (blender_sky_model.py).

The truth: backward path tracing in domegen's spherical atmosphere (physical_reference.py:
air 8 km, aerosols 1.2 km with Cornette-Shanks g 0.8 and albedo 0.9, ozone tent; Lambertian
ground) from the observer along a view ray, with next-event estimation toward the sun at every
vertex (the sun's transmittance and disc from physical_reference.py) -- the standard estimator
of the radiative transfer equation's Neumann series (e.g. Pharr, Jakob & Humphreys,
"Physically Based Rendering", 4th ed., ch. 14). Free paths by inverting the optical depth along
the ray (256 trapezoid nodes t = L u^2); the scattering species chosen by its share of
sigma_s; Rayleigh directions sampled isotropically and weighted by 4 pi p_R, aerosol
directions sampled from Henyey-Greenstein g = 0.8 and weighted by p_CS / p_HG; the ground
reflects by cosine-weighted sampling (weight rho). Orders are tallied separately up to 40.

Output per view: order 1 (checks the deterministic single scattering), orders >= 2 with their
standard error, and the two approximations' orders >= 2, as radiance per unit solar irradiance
(sr^-1) in the 10 nm cell at `--nm`.

    python3 tests/reference/physical_montecarlo.py [--turbidity 3] [--sun-elevation 30]
        [--albedo 0.3] [--nm 555] [--paths 40000] [--seed 1]
"""

import argparse
import math
import sys

import numpy as np

import physical_multiple as pm
import physical_reference as ref

G = 0.8


def mono(atm, k):
    """The atmosphere restricted to fine cell k (one wavelength)."""
    return ref.Atmosphere(atm.profiles, atm.ext[:, k:k + 1], atm.sca_r[k:k + 1], atm.sca_m[k:k + 1],
                          atm.phase_m, np.ones((1, 3)), r_bottom=atm.r_bottom, r_top=atm.r_top,
                          altitude_m=atm.r0 - atm.r_bottom, albedo=atm.albedo)


def sample_hg(cos_rng, g=G):
    s = (1 - g * g) / (1 - g + 2 * g * cos_rng)
    return np.clip((1 + g * g - s * s) / (2 * g), -1.0, 1.0)


def rotate(d, cos_t, phi):
    """Directions at angle acos(cos_t), azimuth phi about the unit vectors d (N, 3)."""
    a = np.where(np.abs(d[:, 2:3]) < 0.9, np.array([[0, 0, 1.0]]), np.array([[1.0, 0, 0]]))
    u = np.cross(d, a)
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    v = np.cross(d, u)
    sin_t = np.sqrt(np.maximum(1 - cos_t * cos_t, 0))[:, None]
    return cos_t[:, None] * d + sin_t * (np.cos(phi)[:, None] * u + np.sin(phi)[:, None] * v)


def trace(atm, view, sun, paths, rng, orders=40, nodes=256):
    """Per-order radiance estimates (orders, paths) toward unit `view` (z up at the observer)."""
    n = paths
    pos = np.tile([0.0, 0.0, atm.r0], (n, 1))
    d = np.tile(view, (n, 1))
    w = np.ones(n)
    alive = np.ones(n, bool)
    tally = np.zeros((orders, n))
    u = np.linspace(0.0, 1.0, nodes)
    for k in range(orders):
        idx = np.nonzero(alive)[0]
        if idx.size == 0:
            break
        p, dd = pos[idx], d[idx]
        r = np.linalg.norm(p, axis=1)
        mu = np.sum(p * dd, axis=1) / r
        disc = r * r * (mu * mu - 1) + atm.r_bottom ** 2
        ground = (mu < 0) & (disc >= 0)
        length = np.where(ground, -r * mu - np.sqrt(np.maximum(disc, 0)), ref.distance_to_top(atm, r, mu))
        t = length[:, None] * u * u
        rt = np.sqrt(np.maximum(r[:, None] ** 2 + 2 * r[:, None] * mu[:, None] * t + t * t, 0))
        rho = atm.profiles(rt - atm.r_bottom)
        sig_t = (rho @ atm.ext)[..., 0]
        tau = np.concatenate([np.zeros((idx.size, 1)),
                              np.cumsum(0.5 * (sig_t[:, 1:] + sig_t[:, :-1]) * np.diff(t, axis=1), axis=1)], axis=1)
        target = -np.log(1.0 - rng.random(idx.size))
        inside = target < tau[:, -1]
        # medium vertices
        j = np.sum(tau < target[:, None], axis=1)
        j = np.clip(j, 1, nodes - 1)
        rows = np.arange(idx.size)
        f = (target - tau[rows, j - 1]) / np.maximum(tau[rows, j] - tau[rows, j - 1], 1e-300)
        tv = t[rows, j - 1] + np.clip(f, 0, 1) * (t[rows, j] - t[rows, j - 1])
        newp = p + dd * tv[:, None]
        # ground vertices
        gnd = ~inside & ground
        gp = p + dd * length[:, None]
        newp = np.where(gnd[:, None], gp, newp)
        escaped = ~inside & ~ground
        rn = np.linalg.norm(newp, axis=1)
        zen = newp / rn[:, None]
        mu_s = zen @ sun
        t_sun = ref.sun_transmittance(atm, np.maximum(rn, atm.r_bottom), mu_s)[:, 0]
        h = rn - atm.r_bottom
        rho_v = atm.profiles(h)
        s_r = rho_v[:, 0] * atm.sca_r[0]
        s_m = rho_v[:, 1] * atm.sca_m[0]
        s_t = (rho_v @ atm.ext)[:, 0]
        nu = dd @ sun
        phase = (s_r * ref.rayleigh_phase(nu) + s_m * ref.cornette_shanks(nu)) / np.maximum(s_r + s_m, 1e-300)
        omega = (s_r + s_m) / np.maximum(s_t, 1e-300)
        med = inside
        contrib = np.where(med, w[idx] * omega * phase * t_sun, 0.0)
        contrib = np.where(gnd, w[idx] * atm.albedo / math.pi * np.maximum(mu_s, 0) * t_sun, contrib)
        tally[k, idx] = contrib
        # continue
        xi = rng.random(idx.size)
        is_r = xi < s_r / np.maximum(s_r + s_m, 1e-300)
        c_iso = 2 * rng.random(idx.size) - 1
        c_hg = sample_hg(rng.random(idx.size))
        cos_t = np.where(is_r, c_iso, c_hg)
        weight = np.where(is_r, 4 * math.pi * ref.rayleigh_phase(cos_t),
                          ref.cornette_shanks(cos_t) / ref.henyey_greenstein(cos_t))
        nd = rotate(dd, cos_t, 2 * math.pi * rng.random(idx.size))
        # cosine-weighted about the ground's normal
        cg = np.sqrt(rng.random(idx.size))
        gd = rotate(zen, cg, 2 * math.pi * rng.random(idx.size))
        nd = np.where(gnd[:, None], gd, nd)
        neww = np.where(gnd, w[idx] * atm.albedo, w[idx] * omega * weight)
        pos[idx], d[idx], w[idx] = newp, nd, neww
        alive[idx] = ~escaped & (neww > 0)
        if atm.albedo == 0:
            alive[idx] &= ~gnd
    return tally


def approximations(atm, view_mu, view_nu, mu_s, nm_index):
    """(single, Hillaire orders >= 2, Blender-fit orders >= 2) per view, sr^-1."""
    single = ref.view_xyz(atm, view_mu, view_nu, mu_s)[:, 0]
    hill = pm.hillaire_psi(atm, n_mu=64, n_phi=8)
    atm.psi = hill
    with_h = ref.view_xyz(atm, view_mu, view_nu, mu_s)[:, 0]
    blender_560 = 0.02 * 0.347

    def fit(r, ms):
        omega = 2 * math.pi * (1 - np.sqrt(np.maximum(1 - (atm.r_bottom / r) ** 2, 0)))
        tg = ref.sun_transmittance(atm, np.full(np.shape(r), atm.r_bottom), ms)
        up = ref.columns(atm, np.full(np.shape(r), atm.r_bottom), np.ones(np.shape(r))) \
            - ref.columns(atm, r, np.ones(np.shape(r)))
        t_g2s = np.exp(-(up @ atm.ext))
        lg = (1 / (4 * math.pi)) * omega[..., None] * (0.3 / math.pi) * tg * t_g2s * ms[..., None]
        return blender_560 / (1 + 5 * np.exp(-17.92 * ms))[..., None] + lg
    atm.psi = fit
    with_b = ref.view_xyz(atm, view_mu, view_nu, mu_s)[:, 0]
    atm.psi = None
    return single, with_h - single, with_b - single


VIEWS = [(0.0, 0.0), (60.0, 0.0), (60.0, 180.0), (85.0, 0.0), (85.0, 90.0), (85.0, 180.0), (89.3, 180.0)]


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--turbidity", type=float, default=3.0)
    ap.add_argument("--sun-elevation", type=float, default=30.0)
    ap.add_argument("--albedo", type=float, default=0.3)
    ap.add_argument("--nm", type=float, default=555.0)
    ap.add_argument("--paths", type=int, default=40000)
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args(argv)
    k = int(round((args.nm - 365.0) / 10.0))
    atm = mono(ref.domegen_atmosphere(args.turbidity, 300.0, 0.0, albedo=args.albedo), k)
    zs = math.radians(90.0 - args.sun_elevation)
    sun = np.array([math.sin(zs), 0.0, math.cos(zs)])
    rng = np.random.default_rng(args.seed)
    th, dp = np.array(VIEWS).T
    mu, nu, mu_s = ref.direction_cosines(th, dp, 90.0 - args.sun_elevation)
    single, hill, fit = approximations(atm, mu, nu, mu_s, k)
    print(f"T {args.turbidity:g}, sun elevation {args.sun_elevation:g} deg, albedo {args.albedo:g}, "
          f"{ref.WAVELENGTHS_NM[k]:g} nm, {args.paths} paths; radiance per unit irradiance (sr^-1)")
    print(f"{'view (theta, dphi)':>20} {'SS det':>10} {'SS MC':>10} {'MS MC':>10} {'+-':>8} "
          f"{'Hillaire':>10} {'Blender fit':>11}  Hill/MC  fit/MC")
    for i, (a, b) in enumerate(VIEWS):
        ta, tb = math.radians(a), math.radians(b)
        v = np.array([math.sin(ta) * math.cos(tb), math.sin(ta) * math.sin(tb), math.cos(ta)])
        tally = trace(atm, v, sun, args.paths, rng)
        ss = tally[0].mean()
        ms = tally[1:].sum(axis=0)
        err = ms.std() / math.sqrt(args.paths)
        print(f"{f'({a:g}, {b:g})':>20} {single[i]:10.4e} {ss:10.4e} {ms.mean():10.4e} {err:8.1e} "
              f"{hill[i]:10.4e} {fit[i]:11.4e}  {hill[i] / ms.mean():6.3f}  {fit[i] / ms.mean():6.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

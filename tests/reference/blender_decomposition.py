#!/usr/bin/env python3
"""Which design choice explains how much of domegen's physical sky vs Blender 5.0.1's
MULTIPLE_SCATTERING sky (issue 15): from Blender's atmosphere (blender_sky_model.py) to
domegen's (physical_reference.py), one choice at a time, on physical_reference.py's engine.

Steps (cumulative; each sky normalised at the zenith like clients/blender_sky.py):
  B0  Blender exactly as it computes (its tables and 64-step marching: blender_sky_model.py,
      which reproduces a bpy 5.0.1 render to 5e-4 in luminance)
  B1  Blender's atmosphere on the reference engine (fine quadrature, no tables)
  R   + domegen's radii (6360 / 6460 km instead of 6371 / 6471) and observer at 0 m (not 1 m)
  A   + air: 8 km exponential and domegen's Rayleigh coefficients (Bucholtz 1995)
  O   + ozone: the 10-25-40 km tent, Serdyuchenko cross sections, `--ozone` DU
  H   + aerosol profile: 1.2 km exponential instead of 0.73 km (same optical depths)
  S   + aerosol spectrum: Angstrom 1.3 and single-scattering albedo 0.9 (Blender 1.08, 0.975)
  P   + aerosol phase: Cornette-Shanks instead of Henyey-Greenstein (g = 0.8 both)
  M   + multiple scattering: Hillaire 2020's Psi_ms (physical_multiple.py, ground albedo 0.3)
        instead of Blender's fitted constant
  W   + 48 cells of 10 nm, ASTM G-173 and the CIE 1931 CMFs instead of Blender's 4 wavelengths
        and fitted matrix: domegen's model (compared with domegen's own map by the caller)
Matched densities (same vertical optical depth at 560 nm): air tau_R(domegen) / tau_R(Blender),
aerosol tau_a(T) / 0.01815, ozone DU / 354.4.

    python3 tests/reference/blender_decomposition.py [--turbidity 3] [--ozone 300]
        [--elevations 60,20,5,0,-4] [--json OUT.json]
"""

import argparse
import json
import math
import sys

import numpy as np

import blender_sky_model as bm
import physical_multiple as pm
import physical_reference as ref

NM4 = np.array(bm.BLENDER["wavelengths_nm"])
B = bm.BLENDER
KM = 1e-3  # km^-1 -> m^-1


def blender_steps(turbidity, ozone_du):
    """The atmospheres R ... S ... of the docstring, as (label, Atmosphere) pairs (B1 first)."""
    air, aer, oz = bm.matched_densities(turbidity, ozone_du)
    base = B["aerosol_base_density"]
    sca_m = np.array(B["aerosol_scattering_km2"]) * base * aer * KM
    ext_m = (np.array(B["aerosol_scattering_km2"]) + np.array(B["aerosol_absorption_km2"])) * base * aer * KM
    ext = {
        "air": np.array(B["rayleigh_km"]) * air * KM,
        "aer": ext_m,
        "oz": np.array(B["ozone_cross_section_m2"]) * B["ozone_mean_dobson"] * oz * KM,
    }
    prof = {
        "air": lambda h: bm.air_profile(h / 1000.0),
        "aer": lambda h: bm.aerosol_profile(h / 1000.0) / base,
        "oz": lambda h: bm.ozone_profile(h / 1000.0),
    }
    weights = np.array(B["sun_irradiance"])[:, None] * np.array(B["spectral_xyz"]) * 0.683
    geo = {"r_bottom": 6_371_000.0, "r_top": 6_471_000.0, "altitude_m": 1.0}
    phase = ref.henyey_greenstein
    sca = sca_m

    def build(psi_kind="blender"):
        pa, pb, pc = prof["air"], prof["aer"], prof["oz"]

        def profiles(h):
            return np.stack([pa(h), pb(h), pc(h)], axis=-1)
        K = np.stack([ext["air"], ext["aer"], ext["oz"]])
        atm = ref.Atmosphere(profiles, K, ext["air"], sca, phase, weights, albedo=0.3, **geo)
        if psi_kind == "blender":
            atm.psi = blender_fit_psi(atm)
        return atm

    out = [("B1", build())]
    geo = {"r_bottom": ref.R_BOTTOM, "r_top": ref.R_TOP, "altitude_m": 0.0}
    out.append(("R", build()))
    ext["air"] = ref.rayleigh_per_m(NM4)
    prof["air"] = lambda h: np.exp(-np.maximum(h, 0) / 8000.0)
    out.append(("A", build()))
    sigma = np.interp(NM4, ref.WAVELENGTHS_NM, ref.ozone_cross_sections())
    ext["oz"] = sigma * ozone_du * ref.DOBSON_M2 / 15_000.0
    prof["oz"] = lambda h: ref.domegen_profiles(h)[..., 2]
    out.append(("O", build()))
    tau_b = ext_m * 0.73e3  # the same optical depths on a 1.2 km profile
    ext["aer"] = tau_b / 1200.0
    sca = sca_m * 0.73e3 / 1200.0
    prof["aer"] = lambda h: np.exp(-np.maximum(h, 0) / 1200.0)
    out.append(("H", build()))
    beta = 0.04608 * turbidity - 0.04586
    ext["aer"] = beta * (NM4 / 1000.0) ** -1.3 / 1200.0
    sca = 0.9 * ext["aer"]
    out.append(("S", build()))
    phase = ref.cornette_shanks
    out.append(("P", build()))
    out.append(("M", build("hillaire")))
    return out


def blender_fit_psi(atm):
    """Blender's multiple-scattering term on the exact engine: the fit plus the ground's
    second order with exact transmittances (blender_sky_model.py for the formula)."""
    def psi(r, mu_s):
        omega = 2 * math.pi * (1 - np.sqrt(np.maximum(1 - (atm.r_bottom / r) ** 2, 0)))
        t_ground = ref.sun_transmittance(atm, np.full(np.shape(r), atm.r_bottom), mu_s)
        up = ref.columns(atm, np.full(np.shape(r), atm.r_bottom), np.ones(np.shape(r))) \
            - ref.columns(atm, r, np.ones(np.shape(r)))
        t_g2s = np.exp(-(up @ atm.ext))
        l_g = (1 / (4 * math.pi)) * omega[..., None] * (0.3 / math.pi) * t_ground * t_g2s * mu_s[..., None]
        l_ms = 0.02 * np.array([0.217, 0.347, 0.594, 1.0]) / (1 + 5 * np.exp(-17.92 * mu_s))[..., None]
        return l_ms + l_g
    return psi


# The comparison grid: zenith angles (deg) x azimuths from the sun (deg).
THETAS = np.array([0.5, 10, 20, 30, 40, 50, 60, 70, 80, 85, 87, 88.5, 89.3])
DPHIS = np.arange(0.0, 181.0, 10.0)


def grid(sun_elevation_deg):
    T, P = np.meshgrid(THETAS, DPHIS, indexing="ij")
    mu, nu, mu_s = ref.direction_cosines(T.ravel(), P.ravel(), 90.0 - sun_elevation_deg)
    return T, P, mu, nu, mu_s


def relative(xyz, shape):
    y = xyz[..., 1].reshape(shape)
    return y / y[0].mean()


def xy(xyz):
    s = np.maximum(xyz.sum(-1), 1e-300)
    return np.stack([xyz[..., 0] / s, xyz[..., 1] / s], -1)


def compare(a, b, shape):
    """(max, mean) relative luminance / zenith difference and max Δxy of a against b."""
    ra, rb = relative(a, shape), relative(b, shape)
    rel = np.abs(ra - rb) / np.maximum(rb, 1e-12)
    dxy = np.linalg.norm(xy(a) - xy(b), axis=-1)
    return float(rel.max()), float(rel.mean()), float(dxy.max())


def skies(turbidity, ozone_du, elevation, steps_cache={}):
    key = (turbidity, ozone_du)
    if key not in steps_cache:
        steps = blender_steps(turbidity, ozone_du)
        atm_m = steps[-1][1]
        atm_m.psi = pm.hillaire_psi(atm_m)
        full = ref.domegen_atmosphere(turbidity, ozone_du, 0.0, albedo=0.3)
        full.psi = pm.hillaire_psi(full)
        steps_cache[key] = steps + [("W", full)]
    T, P, mu, nu, mu_s = grid(elevation)
    air, aer, oz = bm.matched_densities(turbidity, ozone_du)
    b0 = bm.BlenderSky(math.radians(elevation), 0.0, air, aer, oz)
    out = [("B0", b0.sample(math.radians(90.0) - np.radians(T.ravel()), np.radians(P.ravel())) * 0.683)]
    for label, atm in steps_cache[key]:
        out.append((label, ref.view_xyz(atm, mu, nu, mu_s, nodes=800)))
    return T.shape, out


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--turbidity", type=float, default=3.0)
    ap.add_argument("--ozone", type=float, default=300.0)
    ap.add_argument("--elevations", default="60,20,5,0,-4")
    ap.add_argument("--json")
    args = ap.parse_args(argv)
    air, aer, oz = bm.matched_densities(args.turbidity, args.ozone)
    print(f"T {args.turbidity:g}, {args.ozone:g} DU: Blender air {air:.4f}, aerosol {aer:.4f}, ozone {oz:.4f}")
    result = {"turbidity": args.turbidity, "ozone_du": args.ozone,
              "blender_densities": [air, aer, oz], "elevations": {}}
    for el in [float(e) for e in args.elevations.split(",")]:
        shape, sk = skies(args.turbidity, args.ozone, el)
        final = sk[-1][1]
        rows = []
        for (label, xyz), (_, prev) in zip(sk, [sk[0]] + sk[:-1]):
            vs_final = compare(xyz, final, shape)
            step = compare(xyz, prev, shape)
            rows.append({"step": label, "vs_domegen": vs_final, "this_step": step,
                         "zenith_kcd_m2": float(xyz[:len(DPHIS), 1].mean())})
            print(f"el {el:5.1f} {label:3s} vs domegen max {vs_final[0]:7.3f} mean {vs_final[1]:6.3f} "
                  f"dxy {vs_final[2]:.4f} | step max {step[0]:7.3f} mean {step[1]:6.3f} dxy {step[2]:.4f} "
                  f"| zenith {rows[-1]['zenith_kcd_m2']:.4g} kcd/m2")
        result["elevations"][f"{el:g}"] = rows
    if args.json:
        with open(args.json, "w", encoding="utf-8") as f:
            json.dump(result, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

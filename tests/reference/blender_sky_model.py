#!/usr/bin/env python3
"""Blender 5.0.1's MULTIPLE_SCATTERING Sky Texture, re-implemented in numpy from its source.

What Blender computes (read from the Blender repository, `intern/sky/source/
sky_multiple_scattering.cpp`, "converted version of the ShaderToy written by Fernando García
Liñán", SPDX MIT, (c) 2022 Fernando García Liñán, 2011-2025 Blender Authors; the sampling from
`intern/cycles/kernel/svm/sky.h`, Apache-2.0). The code below is written from that reading, not
copied; the constants in `BLENDER` are the file's figures (data, MIT licence as above):

  * Planet radius 6371 km, atmosphere 100 km thick (top at 6471 km). Lengths in km.
  * Four wavelengths, 630, 560, 490, 430 nm; solar irradiance (1.679, 1.828, 1.986, 1.307)
    W m^-2 nm^-1; radiance -> XYZ by a fitted 4x3 matrix (`SPECTRAL_XYZ`), i.e. CIE-weighted
    radiance in W m^-2 sr^-1 (no 683 lm/W): luminance in kcd/m^2 = 0.683 Y.
  * Air: sea-level scattering (6.605e-3, 1.067e-2, 1.842e-2, 3.156e-2) km^-1 times
    `air_density` times exp(-0.07771971 h^1.16364243) (h in km; a fit of the US standard
    atmosphere: column 8.52 km, where an 8 km exponential holds 8.0 km). No absorption.
  * Ozone: absorption cross sections (3.472e-25, 3.914e-25, 1.349e-25, 1.103e-26) m^2 times
    334.5 times a log-normal profile 3.78547397e20 exp(-5.5556 (ln h - 3.22261)^2 - ln h)
    (peak near 25 km) times `ozone_density`: a column of 354.4 DU at density 1 (not 334.5:
    the profile's integral is 2.847e20, one DU 2.687e20 m^-2).
  * Aerosols: number density 1.3681e20 km^-3 (exp(-h / 0.73 km) + 2e6 / 1.3681e20) times
    `aerosol_density`; scattering cross sections (1.5908, 1.7711, 2.0942, 2.4033)e-22 km^2,
    absorption (2.8722, 4.6168, 7.9706, 13.578)e-24 km^2: vertical optical depth 0.01815 at
    560 nm per unit density (Angstrom exponent 1.08, single-scattering albedo 0.975).
  * Phases: Rayleigh 3/(16 pi) (1 + cos^2); aerosols Henyey-Greenstein g = 0.8.
  * Transmittance table 256 (cos theta_s = 2u - 1) x 64 (altitude linear 0-100 km), 64
    midpoint steps to the top (rays below the horizon run through the planet with the
    density clamped at the ground: a transmittance of ~0, the planet's shadow).
  * Sky: 64 uniform steps along each view ray to the top or the ground, "energy-conserving"
    step integration (Hillaire 2015), the sun's light through the table, plus a multiple-
    scattering term per unit scattering coefficient that is a FIT, independent of the
    densities and of the node's ground albedo:
    L_ms = 0.02 (0.217, 0.347, 0.594, 1) / (1 + 5 exp(-17.92 cos theta_s)), plus the ground's
    second order, (1/4pi) Omega (0.3/pi) T_ground->sun T_ground->sample cos theta_s (albedo 0.3
    fixed; Omega the planet's solid angle seen from the sample).
  * Observer altitude clamped to at least 1 m. The sky is tabulated on 512 x 256 texels:
    azimuth linear, elevation el = sign(l) l^2 pi/2 with l = 2 (y + 0.5)/256 - 1, mirrored about
    the sun's vertical; Cycles reads it bilinearly (y = sqrt(|el| / (pi/2)) sign(el)/2 + 1/2).

    python3 tests/reference/blender_sky_model.py --exr-check MAP_FROM_BLENDER.exr --elevation 60
        # (bpy's python) compares this re-implementation with a Cycles render by blender_sky.py
"""

import math

import numpy as np

BLENDER = {
    "earth_radius_km": 6371.0,
    "atmosphere_km": 100.0,
    "wavelengths_nm": (630.0, 560.0, 490.0, 430.0),
    "sun_irradiance": (1.679, 1.828, 1.986, 1.307),
    "rayleigh_km": (6.605e-3, 1.067e-2, 1.842e-2, 3.156e-2),
    "ozone_cross_section_m2": (3.472e-25, 3.914e-25, 1.349e-25, 11.03e-27),
    "ozone_mean_dobson": 334.5,
    "aerosol_absorption_km2": (2.8722e-24, 4.6168e-24, 7.9706e-24, 1.3578e-23),
    "aerosol_scattering_km2": (1.5908e-22, 1.7711e-22, 2.0942e-22, 2.4033e-22),
    "aerosol_base_density": 1.3681e20,
    "aerosol_background_density": 2e6,
    "aerosol_scale_height_km": 0.73,
    "g": 0.8,
    "ground_albedo": 0.3,
    "spectral_xyz": (
        (53.386917738564668023, 22.981337506691024754, 0.0),
        (43.904844466369358263, 71.347795700053393866, 0.102506867965741307),
        (1.6137278251608962005, 18.422960591455485011, 31.742921188390805758),
        (20.762668673810577145, 2.3614213523314368527, 110.48009643252140334),
    ),
}

R_E = BLENDER["earth_radius_km"]
_trapz = getattr(np, "trapezoid", None) or np.trapz  # numpy 2 / numpy 1 (bpy 5.0.1's venv)
R_A = R_E + BLENDER["atmosphere_km"]


def air_profile(h):
    return np.exp(-0.07771971 * np.power(np.maximum(h, 0.0), 1.16364243))


def ozone_profile(h):
    lh = np.log(np.maximum(h, 1e-4))
    return 3.78547397e20 * np.exp(-((lh - 3.22261) ** 2) * 5.55555555 - lh)


def aerosol_profile(h):
    b = BLENDER
    return b["aerosol_base_density"] * (np.exp(-h / b["aerosol_scale_height_km"])
                                        + b["aerosol_background_density"] / b["aerosol_base_density"])


def coefficients(h, air, aerosol, ozone):
    """(scattering air, scattering aerosol, extinction) km^-1, shape h.shape + (4,)."""
    b = BLENDER
    h = np.maximum(h, 0.0)[..., None]
    s_air = np.array(b["rayleigh_km"]) * air_profile(h) * air
    n_aer = aerosol_profile(h) * aerosol
    s_aer = np.array(b["aerosol_scattering_km2"]) * n_aer
    a_aer = np.array(b["aerosol_absorption_km2"]) * n_aer
    a_oz = np.array(b["ozone_cross_section_m2"]) * b["ozone_mean_dobson"] * ozone_profile(h) * ozone
    return s_air, s_aer, s_air + s_aer + a_aer + a_oz


def matched_densities(turbidity, ozone_du):
    """Blender's (air, aerosol, ozone) densities that give domegen's vertical optical depths
    at 560 nm (one of Blender's four wavelengths) for turbidity T and an ozone column in DU:
    air tau_R = beta_R(560 nm) 8 km (1 - e^-7.5) against 1.067e-2 km^-1 x the fit's 8.52 km
    column; aerosols tau_a = (0.04608 T - 0.04586) 0.56^-1.3 against 0.01815 per unit
    density; ozone DU against 354.4 DU per unit density."""
    import physical_reference as ref
    h = np.linspace(0.0, 100.0, 200001)
    tau_r = ref.rayleigh_per_m(560.0) * 8000.0 * (1.0 - math.exp(-7.5))
    tau_rb = BLENDER["rayleigh_km"][1] * _trapz(air_profile(h), h)
    tau_a = max(0.04608 * turbidity - 0.04586, 0.0) * 0.56 ** -1.3
    tau_ab = (BLENDER["aerosol_scattering_km2"][1] + BLENDER["aerosol_absorption_km2"][1]) \
        * _trapz(aerosol_profile(h), h)
    du_b = BLENDER["ozone_mean_dobson"] * _trapz(ozone_profile(h), h) / ref.DOBSON_M2
    return tau_r / tau_rb, tau_a / tau_ab, ozone_du / du_b


def sphere_exit(origin_r, mu, radius):
    """Blender's ray_sphere_intersection for an origin at (0, 0, r) and direction cosine mu:
    the far hit from inside, the near hit from outside, -1 if none."""
    b = origin_r * mu
    c = origin_r * origin_r - radius * radius
    d = b * b - c
    out = np.where(d >= b * b, -b + np.sqrt(np.maximum(d, 0.0)), -b - np.sqrt(np.maximum(d, 0.0)))
    out = np.where(d < 0, -1.0, out)
    return np.where((c > 0) & (b > 0), -1.0, out)


def transmittance_direct(cos_s, r, air, aerosol, ozone, steps=64):
    """exp(-optical depth) from radius r (km) toward cos theta_s, 64 midpoint steps (Blender)."""
    cos_s, r = np.broadcast_arrays(np.asarray(cos_s, float), np.asarray(r, float))
    sin_s = np.sqrt(np.maximum(1.0 - cos_s * cos_s, 0.0))
    td = sphere_exit(r, cos_s, R_A)
    dt = td / steps
    tau = np.zeros(cos_s.shape + (4,))
    for k in range(steps):
        t = (k + 0.5) * dt
        x, z = -sin_s * t, r + cos_s * t
        h = np.maximum(np.hypot(x, z) - R_E, 0.0)
        tau += coefficients(h, air, aerosol, ozone)[2] * dt[..., None]
    return np.exp(-tau)


class BlenderSky:
    """One Blender sky: the transmittance table and the sky table, as Blender builds them."""

    def __init__(self, sun_elevation, altitude_m=0.0, air=1.0, aerosol=1.0, ozone=1.0,
                 width=512, height=256, steps=64):
        self.dens = (air, aerosol, ozone)
        u = np.arange(256) / 255.0
        v = np.arange(64) / 63.0
        cu, vv = np.meshgrid(2.0 * u - 1.0, v)
        self.lut = transmittance_direct(cu, R_E + vv * (R_A - R_E), *self.dens)  # [y][x]
        self.altitude_km = min(max(altitude_m, 1.0), 99999.0) / 1000.0
        self.sun_elevation = sun_elevation
        self.width, self.height, self.steps = width, height, steps
        self.sky = self._sky_table()

    def t_lookup(self, cos_s, nalt):
        x = 255.0 * np.clip(cos_s * 0.5 + 0.5, 0.0, 1.0)
        y = 63.0 * np.clip(nalt, 0.0, 1.0)
        x1, y1 = x.astype(int), y.astype(int)
        x2, y2 = np.minimum(x1 + 1, 255), np.minimum(y1 + 1, 63)
        fx, fy = (x - x1)[..., None], (y - y1)[..., None]
        lut = self.lut
        bottom = lut[y1, x1] + fx * (lut[y1, x2] - lut[y1, x1])
        top = lut[y2, x1] + fx * (lut[y2, x2] - lut[y2, x1])
        return bottom + fy * (top - bottom)

    def multiple(self, cos_s, nalt, d):
        omega = 2.0 * math.pi * (1.0 - np.sqrt(np.maximum(1.0 - (R_E / d) ** 2, 0.0)))
        t_ground = self.t_lookup(cos_s, np.zeros_like(cos_s))
        t_g2s = self.t_lookup(np.ones_like(cos_s), np.zeros_like(cos_s)) / self.t_lookup(
            np.ones_like(cos_s), nalt)
        l_ground = (1.0 / (4.0 * math.pi)) * omega[..., None] * (BLENDER["ground_albedo"] / math.pi) \
            * t_ground * t_g2s * cos_s[..., None]
        l_ms = 0.02 * np.array([0.217, 0.347, 0.594, 1.0]) / (1.0 + 5.0 * np.exp(-17.92 * cos_s))[..., None]
        return l_ms + l_ground

    def inscatter(self, elev, azim):
        """Spectral in-scattering (4,) for LUT rays of elevation `elev`, azimuth `azim` (arrays)."""
        cs = math.cos(math.pi / 2 - self.sun_elevation)
        sun = np.array([-math.sqrt(max(1.0 - cs * cs, 0.0)), 0.0, cs])
        d = np.stack([np.cos(elev) * np.cos(azim), np.cos(elev) * np.sin(azim), np.sin(elev)], -1)
        r0 = R_E + self.altitude_km
        atm = sphere_exit(r0, d[..., 2], R_A)
        gnd = sphere_exit(r0, d[..., 2], R_E)
        td = np.where(gnd < 0.0, atm, gnd)
        cos_t = -(d @ sun)
        g = BLENDER["g"]
        p_air = 3.0 / (16.0 * math.pi) * (1.0 + cos_t ** 2)
        den = 1.0 + g * g + 2.0 * g * cos_t
        p_aer = (1.0 - g * g) / (4.0 * math.pi * den * np.sqrt(den))
        dt = td / self.steps
        L = np.zeros(elev.shape + (4,))
        T = np.ones(elev.shape + (4,))
        sun_irr = np.array(BLENDER["sun_irradiance"])
        for i in range(self.steps):
            t = (i + 0.5) * dt
            x = d * t[..., None]
            x[..., 2] += r0
            dist = np.linalg.norm(x, axis=-1)
            h = np.maximum(dist - R_E, 0.0)
            nalt = h / (R_A - R_E)
            cos_s = (x @ sun) / dist
            s_air, s_aer, ext = coefficients(h, *self.dens)
            t_sun = self.t_lookup(cos_s, nalt)
            ms = self.multiple(cos_s, nalt, dist)
            S = sun_irr * (s_air * (p_air[..., None] * t_sun + ms) + s_aer * (p_aer[..., None] * t_sun + ms))
            step_t = np.exp(-dt[..., None] * ext)
            L += T * (S - S * step_t) / np.maximum(ext, 1e-7)
            T *= step_t
        return L

    def _sky_table(self):
        w, hgt = self.width, self.height
        x = (np.arange(w // 2) + 0.5) / w
        y = (np.arange(hgt) + 0.5) / hgt
        l = 2.0 * y - 1.0
        elev = np.sign(l) * l * l * (math.pi / 2)
        E, A = np.meshgrid(elev, 2.0 * math.pi * x, indexing="ij")
        xyz = self.inscatter(E, A) @ np.array(BLENDER["spectral_xyz"])
        return np.concatenate([xyz, xyz[:, ::-1]], axis=1)  # [row][column] XYZ

    def sample(self, elevation, dphi):
        """XYZ (Blender's units) as Cycles reads the table: view elevation (rad) and azimuth
        relative to the sun dphi (rad), bilinear, clamped at the edges."""
        w, hgt = self.width, self.height
        x = np.mod(0.5 + dphi / (2.0 * math.pi), 1.0)
        y = np.sqrt(np.abs(elevation) / (math.pi / 2)) * np.sign(elevation) * 0.5 + 0.5
        fx, fy = x * w - 0.5, y * hgt - 0.5
        x0 = np.floor(fx).astype(int)
        y0 = np.floor(fy).astype(int)
        wx, wy = (fx - x0)[..., None], (fy - y0)[..., None]
        cx = lambda i: np.clip(i, 0, w - 1)  # noqa: E731
        cy = lambda i: np.clip(i, 0, hgt - 1)  # noqa: E731
        t = self.sky
        a = t[cy(y0), cx(x0)] + wx * (t[cy(y0), cx(x0 + 1)] - t[cy(y0), cx(x0)])
        b = t[cy(y0 + 1), cx(x0)] + wx * (t[cy(y0 + 1), cx(x0 + 1)] - t[cy(y0 + 1), cx(x0)])
        return a + wy * (b - a)

    def equirect(self, width, sun_azimuth_deg):
        """(H, W, 3) XYZ map in domegen's layout (row 0 the zenith, north at u = 1/4)."""
        h = width // 2
        theta = math.pi * (np.arange(h) + 0.5) / h
        phi = 2.0 * math.pi * ((np.arange(width) + 0.5) / width - 0.25)
        T, P = np.meshgrid(theta, phi, indexing="ij")
        return self.sample(math.pi / 2 - T, P - math.radians(sun_azimuth_deg))

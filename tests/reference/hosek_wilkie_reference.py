#!/usr/bin/env python3
"""Independent reference implementation of the Hosek & Wilkie 2012 sky (CIE XYZ dataset 1.4a).

A second implementation of the model, written from the paper (L. Hosek, A. Wilkie, "An
Analytic Model for Full Spectral Sky-Dome Radiance", ACM TOG 31(4), SIGGRAPH 2012, eq. 8-9
and section 4) and from the layout notes of the original data file, not from domegen's Rust
sources. It reads the ORIGINAL header text, tests/reference/data/HosekDataXYZ.h (3-clause
BSD, (c) 2012-2013 Lukas Hosek and Alexander Wilkie; a copy of the public file HosekDataXYZ.h
of the repository andrewwillmott/sun-sky, commit e9b471a8eac6908c7f9e81a3b349e3f1555a26cc),
and writes tests/data/hosek_wilkie_reference.json (test truth for tests/models/hosek_wilkie.rs).

The model, per channel c in X, Y, Z:
  * Data: kHosekCoeffs<c>[albedo 0|1][turbidity 1..10][control point 0..5][9] and
    kHosekRad<c>[albedo][turbidity][control point]. The nine figures of a control point are
    stored in the order A, B, C, D, E, F, G, I, H (the authors' layout: the sqrt(cos theta)
    weight I before the anisotropy H).
  * Elevation parameter t = (elevation / (pi/2))^(1/3); each figure is the quintic Bezier
    sum_k binom(5,k) (1-t)^(5-k) t^k P_k over its six control points.
  * Turbidity: linear between the integer tables floor(T) and floor(T)+1 (T = 10 uses table
    10 alone); albedo: linear between the albedo-0 and albedo-1 tables.
  * F(theta, gamma) = (1 + A exp(B / (cos theta + 0.01)))
                      * (C + D exp(E gamma) + F cos^2 gamma + G chi(H, gamma) + I sqrt(cos theta)),
    chi(H, gamma) = (1 + cos^2 gamma) / (1 + H^2 - 2 H cos gamma)^(3/2)   (paper eq. 9);
    radiance = F * L_M with L_M the interpolated kHosekRad figure (paper eq. 8).
  * cos theta is clamped at 0 (views below the horizon take the horizon's value); F is
    clamped at 0: the published fit itself goes slightly negative near the horizon for a
    low sun (elevation below about 12 degrees) and T above about 2, down to F = -0.25 (the
    script's domain sweep reports the minimum over a geometrically consistent grid).
  * Units: the XYZ dataset gives CIE-1931-CMF-weighted radiance in W m^-2 sr^-1; luminance
    = 683 lm/W * Y cd/m^2, so Y in kcd/m^2 = 0.683 * Y (X and Z scaled alike).

Frame (CONVENTIONS.md section 1): d(theta, phi) = (sin theta sin phi, cos theta,
-sin theta cos phi), phi the compass azimuth from north toward east; gamma = atan2(|v x s|, v.s).

Checksum of the figures: FNV-1a 64 over the little-endian IEEE-754 float64 bytes of every
figure parsed from the header text (Python's correctly rounded float()), in file order
(CoeffsX, RadX, CoeffsY, RadY, CoeffsZ, RadZ).

    python3 tests/reference/hosek_wilkie_reference.py            # rewrite the JSON
    python3 tests/reference/hosek_wilkie_reference.py --check    # verify the JSON on disk
    python3 tests/reference/hosek_wilkie_reference.py --write-exr OUT.exr --turbidity 3 \\
        --albedo 0.1 --sun-zenith-deg 30 --sun-azimuth-deg 135 [--width 256]
        # an equirect map in domegen's layout (CONVENTIONS.md section 7), linear sRGB D65 of
        # XYZ in kcd/m^2, the lower half black: test input for clients/blender_sky.py
"""

import argparse
import json
import math
import os
import re
import struct
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
HEADER = os.path.join(HERE, "data", "HosekDataXYZ.h")
OUT_JSON = os.path.join(HERE, "..", "data", "hosek_wilkie_reference.json")

KCD_PER_W = 0.683  # 683 lm/W, per 1000 cd/m^2
DATASET = "HosekDataXYZ 1.4a"
XYZ_TO_SRGB = np.array(
    [[3.240479, -1.53715, -0.49853], [-0.969256, 1.875991, 0.041556], [0.055648, -0.204043, 1.057311]]
)


# --------------------------------------------------------------------------- data
def parse_header(path=HEADER):
    """The six arrays as float64 numpy arrays, file order, and their FNV-1a 64 checksum."""
    text = open(path, encoding="ascii").read()
    body = re.sub(r"/\*.*?\*/", " ", text, flags=re.S)
    body = re.sub(r"//[^\n]*", " ", body)
    arrays = {}
    order = []
    for m in re.finditer(r"float\s+kHosek(Coeffs|Rad)([XYZ])((?:\[\d+\])+)\s*=\s*\{(.*?)\};", body, re.S):
        kind, chan, dims, inner = m.groups()
        shape = tuple(int(d) for d in re.findall(r"\d+", dims))
        figures = [t for t in re.split(r"[,\s]+", inner) if t]
        values = [float(t) for t in figures]
        assert len(values) == int(np.prod(shape)), (kind, chan, len(values), shape)
        arrays[(kind, chan)] = np.array(values).reshape(shape)
        order.append((kind, chan))
    assert order == [(k, c) for c in "XYZ" for k in ("Coeffs", "Rad")], order
    h = 0xCBF29CE484222325
    count = 0
    for key in order:
        for v in arrays[key].ravel():
            for byte in struct.pack("<d", float(v)):
                h = ((h ^ byte) * 0x100000001B3) & 0xFFFFFFFFFFFFFFFF
            count += 1
    coeffs = np.stack([arrays[("Coeffs", c)] for c in "XYZ"])  # [3][2][10][6][9]
    rad = np.stack([arrays[("Rad", c)] for c in "XYZ"])  # [3][2][10][6]
    return coeffs, rad, count, h


COEFFS, RAD, COUNT, CHECKSUM = parse_header()
BINOM5 = np.array([1.0, 5.0, 10.0, 10.0, 5.0, 1.0])


def bezier_weights(sun_elevation):
    t = (sun_elevation / (math.pi / 2.0)) ** (1.0 / 3.0)
    k = np.arange(6)
    return BINOM5 * (1.0 - t) ** (5 - k) * t**k


def parameters(turbidity, albedo, sun_elevation):
    """Interpolated (9 figures in file order, L_M) per channel: arrays [3][9], [3]."""
    w = bezier_weights(sun_elevation)
    lo = int(math.floor(turbidity))
    frac = turbidity - lo
    tables = [(lo, 1.0 - frac)] + ([(lo + 1, frac)] if lo < 10 else [])
    p = np.zeros((3, 9))
    lm = np.zeros(3)
    for a, wa in ((0, 1.0 - albedo), (1, albedo)):
        for t, wt in tables:
            p += wa * wt * np.einsum("k,ckj->cj", w, COEFFS[:, a, t - 1])
            lm += wa * wt * (RAD[:, a, t - 1] @ w)
    return p, lm


def perez_extended(p, cos_theta, gamma):
    """Paper eq. 9 with file-order figures p = (A, B, C, D, E, F, G, I, H)."""
    A, B, C, D, E, F, G, I, H = p
    ct = max(cos_theta, 0.0)
    cg = math.cos(gamma)
    chi = (1.0 + cg * cg) / (1.0 + H * H - 2.0 * H * cg) ** 1.5
    f = (1.0 + A * math.exp(B / (ct + 0.01))) * (C + D * math.exp(E * gamma) + F * cg * cg + G * chi + I * math.sqrt(ct))
    return f


def direction(theta, phi):
    if theta == math.pi / 2:
        st, ct = 1.0, 0.0
    else:
        st, ct = math.sin(theta), math.cos(theta)
    return [st * math.sin(phi), ct, -st * math.cos(phi)]


def angle_between(a, b):
    c = np.cross(a, b)
    return math.atan2(float(np.linalg.norm(c)), float(np.dot(a, b)))


class Sky:
    def __init__(self, turbidity, albedo, sun_zenith, sun_azimuth):
        self.p, self.lm = parameters(turbidity, albedo, math.pi / 2 - sun_zenith)
        self.sun = direction(sun_zenith, sun_azimuth)
        self.min_f = math.inf

    def xyz(self, view):
        gamma = angle_between(view, self.sun)
        out = []
        for c in range(3):
            f = perez_extended(self.p[c], view[1], gamma)
            self.min_f = min(self.min_f, f)
            out.append(KCD_PER_W * max(f, 0.0) * self.lm[c])
        return out


# --------------------------------------------------------------------------- cases
SUN_ELEVATIONS_DEG = [0.0, 1.0, 5.0, 20.0, 45.0, 89.9]
TURBIDITIES = [1.0, 1.5, 3.0, 7.0, 10.0]
ALBEDOS = [0.0, 0.3, 1.0]


def views(sun_zenith, sun_azimuth):
    """Named views: zenith, at the sun, the anti-solar point (below the horizon unless the
    sun is on it), the anti-solar azimuth at the sun's height, the horizon toward, away
    from and across the sun, and a view below the horizon."""
    h = math.pi / 2
    return [
        ("zenith", (0.0, 0.0)),
        ("sun", (sun_zenith, sun_azimuth)),
        ("anti_solar", (math.pi - sun_zenith, sun_azimuth + math.pi)),
        ("anti_solar_azimuth", (sun_zenith, sun_azimuth + math.pi)),
        ("horizon_sun", (h, sun_azimuth)),
        ("horizon_opposite", (h, sun_azimuth + math.pi)),
        ("horizon_across", (h, sun_azimuth + h)),
        ("mid_sky", (math.radians(60.0), sun_azimuth + math.radians(40.0))),
        ("below_horizon", (math.radians(120.0), sun_azimuth + math.radians(10.0))),
    ]


def build_cases():
    cases = []
    i = 0
    min_f = math.inf
    for ie, e_deg in enumerate(SUN_ELEVATIONS_DEG):
        for it, t in enumerate(TURBIDITIES):
            for ia, a in enumerate(ALBEDOS):
                i += 1
                if (ie + it + ia) % 3 != 0 and not (t in (1.0, 10.0) and a in (0.0, 1.0)):
                    continue  # a subset of the product: every value, and the corners
                sz_deg = round(90.0 - e_deg, 9)
                sa_deg = (37.0 * i) % 360.0
                sz = math.pi / 2 if sz_deg == 90.0 else math.radians(sz_deg)
                sky = Sky(t, a, sz, math.radians(sa_deg))
                for name, (th, ph) in views(sz, math.radians(sa_deg)):
                    v = direction(th, ph)
                    xyz = sky.xyz(v)
                    cases.append(
                        {
                            "turbidity": t,
                            "ground_albedo": a,
                            "sun_zenith_deg": sz_deg,
                            "sun_azimuth_deg": sa_deg,
                            "view_name": name,
                            "view": v,
                            "xyz_kcd": xyz,
                        }
                    )
                min_f = min(min_f, sky.min_f)
    return cases, min_f


def domain_sweep():
    """Minimum of F (over views of the upper hemisphere, gamma from the geometry) and of L_M
    over a grid of the whole domain; extremes of H over the control points (chi's pole is at
    H = cos gamma = +-1; every interpolation here is a convex combination of control points,
    so H over the domain lies within their range)."""
    min_f, min_lm = math.inf, math.inf
    for e in np.linspace(0.0, math.pi / 2, 16):
        sz = math.pi / 2 - e
        for t in np.linspace(1.0, 10.0, 10):
            for a in (0.0, 1.0):
                p, lm = parameters(float(t), a, float(e))
                min_lm = min(min_lm, float(lm.min()))
                for th in np.linspace(0.0, math.pi / 2, 16):
                    for dphi in np.linspace(0.0, math.pi, 13):
                        cg = math.cos(th) * math.cos(sz) + math.sin(th) * math.sin(sz) * math.cos(dphi)
                        g = math.acos(max(-1.0, min(1.0, cg)))
                        for c in range(3):
                            min_f = min(min_f, perez_extended(p[c], math.cos(th), g))
    h_min, h_max = h_range()
    return min_f, min_lm, h_min, h_max


def h_range():
    """Exact range of the anisotropy H over the domain. At a fixed elevation parameter t the
    interpolation in T and albedo is a convex combination of the 20 tables, so the extremes
    lie on one table's quintic H(t), t in [0, 1]: take its ends and its stationary points."""
    lo, hi = math.inf, -math.inf
    k = np.arange(6)
    for c in range(3):
        for a in range(2):
            for t in range(10):
                ctrl = COEFFS[c, a, t, :, 8]
                # power-basis coefficients of sum_k binom(5,k) (1-x)^(5-k) x^k P_k
                poly = np.zeros(6)
                for kk in k:
                    term = np.polynomial.polynomial.polypow([1.0, -1.0], 5 - kk)
                    term = np.polynomial.polynomial.polymul(term, [0.0] * kk + [1.0])
                    poly[: len(term)] += BINOM5[kk] * ctrl[kk] * term
                roots = np.polynomial.polynomial.polyroots(np.polynomial.polynomial.polyder(poly))
                xs = [0.0, 1.0] + [float(r.real) for r in roots if abs(r.imag) < 1e-12 and 0 <= r.real <= 1]
                vals = np.polynomial.polynomial.polyval(xs, poly)
                lo, hi = min(lo, float(vals.min())), max(hi, float(vals.max()))
    return lo, hi


# --------------------------------------------------------------------------- EXR
def write_exr(path, rgb):
    """Minimal uncompressed scanline OpenEXR, FLOAT channels B, G, R (alphabetical)."""
    h, w, _ = rgb.shape

    def attr(name, typ, data):
        return name.encode() + b"\0" + typ.encode() + b"\0" + struct.pack("<i", len(data)) + data

    chlist = b"".join(c.encode() + b"\0" + struct.pack("<iBBBBii", 2, 0, 0, 0, 0, 1, 1) for c in "BGR") + b"\0"
    box = struct.pack("<iiii", 0, 0, w - 1, h - 1)
    header = (
        attr("channels", "chlist", chlist)
        + attr("compression", "compression", b"\0")
        + attr("dataWindow", "box2i", box)
        + attr("displayWindow", "box2i", box)
        + attr("lineOrder", "lineOrder", b"\0")
        + attr("pixelAspectRatio", "float", struct.pack("<f", 1.0))
        + attr("screenWindowCenter", "v2f", struct.pack("<ff", 0.0, 0.0))
        + attr("screenWindowWidth", "float", struct.pack("<f", 1.0))
        + b"\0"
    )
    start = 8 + len(header) + 8 * h
    line_size = 8 + 3 * 4 * w
    offsets = b"".join(struct.pack("<Q", start + y * line_size) for y in range(h))
    lines = []
    for y in range(h):
        row = rgb[y].astype("<f4")
        data = row[:, 2].tobytes() + row[:, 1].tobytes() + row[:, 0].tobytes()
        lines.append(struct.pack("<ii", y, len(data)) + data)
    with open(path, "wb") as f:
        f.write(struct.pack("<ii", 20000630, 2) + header + offsets + b"".join(lines))


def equirect(turbidity, albedo, sun_zenith_deg, sun_azimuth_deg, width):
    """domegen's layout: column centre u looks toward phi = 360 (u - 1/4), row r at
    theta = 180 (r + 1/2) / H; the lower half (ground) black."""
    height = width // 2
    sky = Sky(turbidity, albedo, math.radians(sun_zenith_deg), math.radians(sun_azimuth_deg))
    img = np.zeros((height, width, 3))
    for r in range(height // 2):
        theta = math.pi * (r + 0.5) / height
        for c in range(width):
            phi = 2 * math.pi * ((c + 0.5) / width - 0.25)
            img[r, c] = XYZ_TO_SRGB @ np.array(sky.xyz(direction(theta, phi)))
    return img


# --------------------------------------------------------------------------- main
def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--check", action="store_true")
    ap.add_argument("--write-exr")
    ap.add_argument("--turbidity", type=float, default=3.0)
    ap.add_argument("--albedo", type=float, default=0.1)
    ap.add_argument("--sun-zenith-deg", type=float, default=30.0)
    ap.add_argument("--sun-azimuth-deg", type=float, default=135.0)
    ap.add_argument("--width", type=int, default=256)
    args = ap.parse_args()
    if args.write_exr:
        img = equirect(args.turbidity, args.albedo, args.sun_zenith_deg, args.sun_azimuth_deg, args.width)
        write_exr(args.write_exr, img)
        print(f"wrote {args.write_exr} ({args.width}x{args.width // 2})")
        return 0
    cases, min_f_cases = build_cases()
    min_f, min_lm, h_min, h_max = domain_sweep()
    # Sanity: zenith luminance at 45 deg elevation, T = 3 (a few kcd/m^2 for a clear sky).
    z45 = Sky(3.0, 0.1, math.radians(45.0), 0.0).xyz([0.0, 1.0, 0.0])[1]
    doc = {
        "source": "tests/reference/hosek_wilkie_reference.py",
        "dataset": DATASET,
        "units": "CIE 1931 XYZ, Y in kcd/m^2 (0.683 x the dataset's W m^-2 sr^-1)",
        "figures": COUNT,
        "checksum_fnv1a64_f64le": f"{CHECKSUM:016x}",
        "zenith_luminance_kcd_t3_albedo0.1_elevation45": z45,
        "min_perez_over_domain_grid": min_f,
        "min_perez_over_cases": min_f_cases,
        "min_radiance_lm_over_domain_grid": min_lm,
        "anisotropy_h_range_over_domain": [h_min, h_max],
        "cases": cases,
    }
    text = json.dumps(doc, indent=1, sort_keys=True) + "\n"
    assert len(cases) >= 50, len(cases)
    assert min_lm > 0.0, min_lm
    assert 0.0 < h_min and h_max < 0.95, (h_min, h_max)  # chi's denominator >= (1 - H)^2 > 0
    print(f"{len(cases)} cases; {COUNT} figures; checksum {CHECKSUM:016x}")
    print(f"min F over the domain grid {min_f:.4g}, min L_M {min_lm:.4g}, H in [{h_min:.4f}, {h_max:.4f}]")
    print(f"zenith Y at elevation 45 deg, T = 3: {z45:.4f} kcd/m^2")
    if args.check:
        ok = open(OUT_JSON, encoding="utf-8").read() == text
        print("JSON on disk matches" if ok else "JSON on disk DIFFERS")
        return 0 if ok else 1
    with open(OUT_JSON, "w", encoding="utf-8") as f:
        f.write(text)
    print(f"wrote {os.path.normpath(OUT_JSON)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

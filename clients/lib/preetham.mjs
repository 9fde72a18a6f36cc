// Independent reference of CONVENTIONS.md §3–4 (Preetham et al. 1999 + the "seed" tone map),
// in float64. Used by the mock generator, to cross-check domegen's COLOR_0 and HDR texels, and
// for the environment maps (absolute luminance, kcd/m²).
const MX = [[0.00166, -0.00375, 0.00209, 0], [-0.02903, 0.06377, -0.03203, 0.00394], [0.11693, -0.21196, 0.06052, 0.25886]];
const MY = [[0.00275, -0.0061, 0.00317, 0], [-0.04214, 0.0897, -0.04153, 0.00516], [0.15346, -0.26756, 0.0667, 0.26688]];
const RAD = Math.PI / 180;

/** Unit direction for zenith angle theta and compass azimuth phi (radians). */
export function dir(theta, phi) {
  return [Math.sin(theta) * Math.sin(phi), Math.cos(theta), -Math.sin(theta) * Math.cos(phi)];
}

function chroma(M, T, ts) {
  const tv = [T * T, T, 1];
  const sv = [ts ** 3, ts ** 2, ts, 1];
  let r = 0;
  for (let i = 0; i < 3; i++) for (let j = 0; j < 4; j++) r += tv[i] * M[i][j] * sv[j];
  return r;
}

function perez([A, B, C, D, E], theta, gamma) {
  const c = Math.cos(theta);
  const h = c <= 0 ? 0 : Math.exp(B / c); // exact limit at the horizon (B < 0 in the domain)
  return (1 + A * h) * (1 + C * Math.exp(D * gamma) + E * Math.cos(gamma) ** 2);
}

// XYZ -> linear sRGB (Rec. 709 primaries, D65), the matrix CONVENTIONS.md §4 prescribes, and
// its inverse computed here in float64 (its middle row gives luminance Y from linear RGB).
export const XYZ_TO_RGB = [[3.240479, -1.53715, -0.49853], [-0.969256, 1.875991, 0.041556], [0.055648, -0.204043, 1.057311]];
function inv3(m) {
  const [[a, b, c], [d, e, f], [g, h, i]] = m;
  const A = e * i - f * h, B = -(d * i - f * g), C = d * h - e * g;
  const det = a * A + b * B + c * C;
  return [[A / det, -(b * i - c * h) / det, (b * f - c * e) / det], [B / det, (a * i - c * g) / det, -(a * f - c * d) / det], [C / det, -(a * h - b * g) / det, (a * e - b * d) / det]];
}
export const RGB_TO_XYZ = inv3(XYZ_TO_RGB);
/** Luminance of a linear sRGB triple, through the inverse of XYZ_TO_RGB (≈ 0.2127 R + 0.7152 G + 0.0722 B). */
export function luminance(rgb) {
  const r = RGB_TO_XYZ[1];
  return r[0] * rgb[0] + r[1] * rgb[1] + r[2] * rgb[2];
}
function xyYToRgb(x, y, Y) {
  if (y <= 1e-12) return [0, 0, 0];
  const X = (x * Y) / y, Z = ((1 - x - y) * Y) / y;
  return XYZ_TO_RGB.map((row) => row[0] * X + row[1] * Y + row[2] * Z);
}

/**
 * Preetham 1999 in absolute units: (T, sun zenith°, sun azimuth°) → function(unit direction) →
 * { Y, x, y }, Y in kcd/m² (the paper's zenith-luminance fit is in kcd/m²), plus `zenithY`.
 */
export function skyXyY(turbidity, sunZenithDeg, sunAzimuthDeg) {
  const T = turbidity;
  const ts = sunZenithDeg * RAD;
  const s = dir(ts, sunAzimuthDeg * RAD);
  const cY = [0.1787 * T - 1.463, -0.3554 * T + 0.4275, -0.0227 * T + 5.3251, 0.1206 * T - 2.5771, -0.067 * T + 0.3703];
  const cx = [-0.0193 * T - 0.2592, -0.0665 * T + 0.0008, -0.0004 * T + 0.2125, -0.0641 * T - 0.8989, -0.0033 * T + 0.0452];
  const cy = [-0.0167 * T - 0.2608, -0.095 * T + 0.0092, -0.0079 * T + 0.2102, -0.0441 * T - 1.6537, -0.0109 * T + 0.0529];
  const Yz = (4.0453 * T - 4.971) * Math.tan((4 / 9 - T / 120) * (Math.PI - 2 * ts)) - 0.2155 * T + 2.4192;
  const xz = chroma(MX, T, ts), yz = chroma(MY, T, ts);
  const nY = perez(cY, 0, ts), nx = perez(cx, 0, ts), ny = perez(cy, 0, ts);
  const f = function (v) {
    const theta = Math.acos(Math.min(1, Math.max(-1, v[1])));
    const cr = [v[1] * s[2] - v[2] * s[1], v[2] * s[0] - v[0] * s[2], v[0] * s[1] - v[1] * s[0]];
    const gamma = Math.atan2(Math.hypot(...cr), v[0] * s[0] + v[1] * s[1] + v[2] * s[2]);
    return { Y: (Yz * perez(cY, theta, gamma)) / nY, x: (xz * perez(cx, theta, gamma)) / nx, y: (yz * perez(cy, theta, gamma)) / ny };
  };
  f.zenithY = Yz;
  return f;
}

/** Linear sRGB radiance, luminance in kcd/m² × 2^EV, no tone map, no clamp (channels may be < 0). */
export function skyRadiance(turbidity, sunZenithDeg, sunAzimuthDeg, exposureEv = 0) {
  const m = skyXyY(turbidity, sunZenithDeg, sunAzimuthDeg);
  const k = Math.pow(2, exposureEv);
  const f = (v) => { const { Y, x, y } = m(v); return xyYToRgb(x, y, k * Y); };
  f.zenithY = k * m.zenithY;
  return f;
}

/** The README's tone curves on L = 2^EV·Y/25 (Y in kcd/m²): seed, reinhard, aces. */
export const TONEMAPS = {
  seed: (L) => 1 - Math.exp(-L),
  reinhard: (L) => L / (1 + L),
  aces: (L) => Math.min(1, Math.max(0, (L * (2.51 * L + 0.03)) / (L * (2.43 * L + 0.59) + 0.14))),
};

/**
 * Returns a function (unit direction) → linear RGB in [0,1], for sun (zenith, azimuth) in
 * degrees: the tone-mapped luminance with the model's chromaticity (CONVENTIONS.md §4).
 * Defaults: the "seed" curve, exposure 0 EV.
 */
export function skyModel(turbidity, sunZenithDeg, sunAzimuthDeg, { tonemap = 'seed', exposure = 0 } = {}) {
  const m = skyXyY(turbidity, sunZenithDeg, sunAzimuthDeg);
  const curve = TONEMAPS[tonemap];
  if (!curve) throw new Error(`reference has no tone map ${tonemap}`);
  const k = Math.pow(2, exposure) / 25;
  return function (v) {
    const { Y, x, y } = m(v);
    return xyYToRgb(x, y, curve(k * Y)).map((c) => Math.min(1, Math.max(0, c)));
  };
}

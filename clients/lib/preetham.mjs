// Independent reference of CONVENTIONS.md §3–4 (Preetham et al. 1999 + the "seed" tone map),
// in float64. Used by the mock generator and to cross-check domegen's COLOR_0 (informational).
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

/** Returns a function (unit direction) → linear RGB in [0,1], for sun (zenith, azimuth) in degrees. */
export function skyModel(turbidity, sunZenithDeg, sunAzimuthDeg) {
  const T = turbidity;
  const ts = sunZenithDeg * RAD;
  const s = dir(ts, sunAzimuthDeg * RAD);
  const cY = [0.1787 * T - 1.463, -0.3554 * T + 0.4275, -0.0227 * T + 5.3251, 0.1206 * T - 2.5771, -0.067 * T + 0.3703];
  const cx = [-0.0193 * T - 0.2592, -0.0665 * T + 0.0008, -0.0004 * T + 0.2125, -0.0641 * T - 0.8989, -0.0033 * T + 0.0452];
  const cy = [-0.0167 * T - 0.2608, -0.095 * T + 0.0092, -0.0079 * T + 0.2102, -0.0441 * T - 1.6537, -0.0109 * T + 0.0529];
  const Yz = (4.0453 * T - 4.971) * Math.tan((4 / 9 - T / 120) * (Math.PI - 2 * ts)) - 0.2155 * T + 2.4192;
  const xz = chroma(MX, T, ts), yz = chroma(MY, T, ts);
  const nY = perez(cY, 0, ts), nx = perez(cx, 0, ts), ny = perez(cy, 0, ts);
  return function (v) {
    const theta = Math.acos(Math.min(1, Math.max(-1, v[1])));
    const cr = [v[1] * s[2] - v[2] * s[1], v[2] * s[0] - v[0] * s[2], v[0] * s[1] - v[1] * s[0]];
    const gamma = Math.atan2(Math.hypot(...cr), v[0] * s[0] + v[1] * s[1] + v[2] * s[2]);
    const Y = (Yz * perez(cY, theta, gamma)) / nY;
    const x = (xz * perez(cx, theta, gamma)) / nx;
    const y = (yz * perez(cy, theta, gamma)) / ny;
    const Yt = 1 - Math.exp(-Y / 25);
    if (y <= 1e-12) return [0, 0, 0];
    const X = (x * Yt) / y, Z = ((1 - x - y) * Yt) / y;
    const r = 3.240479 * X - 1.53715 * Yt - 0.49853 * Z;
    const g = -0.969256 * X + 1.875991 * Yt + 0.041556 * Z;
    const b = 0.055648 * X - 0.204043 * Yt + 1.057311 * Z;
    return [r, g, b].map((c) => Math.min(1, Math.max(0, c)));
  };
}

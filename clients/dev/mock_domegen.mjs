#!/usr/bin/env node
// A stand-in for the domegen CLI, written to the CLI contract, so the client checks can be
// developed and self-tested before (or independently of) the real binary. Not used by CI
// unless CLIENTS_SELFTEST=1. Same flags as domegen, plus --pack-tight (write u16/u8 VEC3
// colours without the 4-byte stride padding, to see what the validator says about that).
// Also --tonemap none (HDR emissive dome, with --texture) / --exposure EV, and --env FILE.hdr
// (flat RGBE, north at u = 1/4; --env-width, --ground-albedo), each with broken variants.
import fs from 'node:fs';
import path from 'node:path';
import { writeGlb } from '../lib/glb.mjs';
import { encodePngRgb8 } from '../lib/png.mjs';
import { skyModel, skyRadiance, dir } from '../lib/preetham.mjs';
import { encodeRgbeFlat } from '../lib/rgbe.mjs';
import { srgbEncode } from '../lib/glb.mjs';

const args = process.argv.slice(2);
const opt = { tonemap: 'seed', exposure: 0, env: null, envWidth: 2048, albedo: 0, bad: new Set(), segments: 64, rings: null, sun: [45, 180], turbidity: 3, radius: 500, texture: null, colorFormat: 'float', packTight: false, out: null, flip: false, textureAndColor: false, southIsMinusZ: false };
for (let i = 0; i < args.length; i++) {
  const a = args[i];
  const next = () => args[++i];
  if (a === '--segments') opt.segments = parseInt(next(), 10);
  else if (a === '--rings') opt.rings = parseInt(next(), 10);
  else if (a === '--sun') opt.sun = next().split(',').map(Number);
  else if (a === '--turbidity') opt.turbidity = Number(next());
  else if (a === '--radius') opt.radius = Number(next());
  else if (a === '--texture') { const t = next(); opt.texture = t.includes('x') ? t.split('x').map(Number) : [Number(t), Number(t)]; }
  else if (a === '--color-format') opt.colorFormat = next();
  else if (a === '--pack-tight') opt.packTight = true;
  else if (a === '--tonemap') opt.tonemap = next();
  else if (a === '--exposure') opt.exposure = Number(next());
  else if (a === '--env') opt.env = next();
  else if (a === '--env-width') opt.envWidth = parseInt(next(), 10);
  else if (a === '--ground-albedo') opt.albedo = Number(next());
  // HDR dome: strength x 2 / KHR_materials_unlit kept / no KHR_materials_specular;
  // environment map: north at u = 0 / zenith at the bottom / ground off / cd/m² instead of kcd/m².
  else if (['--bad-hdr-strength', '--bad-hdr-unlit', '--bad-hdr-specular', '--bad-env-north-at-0', '--bad-env-flip', '--bad-env-ground', '--bad-env-cd'].includes(a)) opt.bad.add(a.slice(6));
  // Deliberately broken variants, for the harness's own negative self-tests:
  else if (a === '--bad-flip-winding') opt.flip = true; // triangles face outward
  else if (a === '--bad-texture-and-color') opt.textureAndColor = true; // texture x COLOR_0
  else if (a === '--bad-north-plus-z') opt.southIsMinusZ = true; // north at +Z (wrong frame)
  else if (a === '--help') { console.log('mock domegen [--segments M] [--rings N] [--sun T,P] [--turbidity T] [--radius R] [--texture WxH] [--color-format float|unorm16|unorm8] OUT.glb'); process.exit(0); }
  else if (a.startsWith('--')) { console.error(`unknown flag ${a}`); process.exit(2); }
  else opt.out = a;
}
if (!opt.out) { console.error('missing OUT.glb'); process.exit(2); }
const M = opt.segments, N = opt.rings ?? Math.max(1, Math.floor(M / 4)), R = opt.radius;
const hdr = opt.tonemap === 'none';
if (hdr && !opt.texture) { console.error('--tonemap none needs --texture'); process.exit(2); }
const sky = skyModel(opt.turbidity, opt.sun[0], opt.sun[1], { tonemap: hdr ? 'seed' : opt.tonemap, exposure: opt.exposure });
const radiance = skyRadiance(opt.turbidity, opt.sun[0], opt.sun[1], opt.exposure);
const textured = !!opt.texture;

// Vertices. Untextured: one apex + N rings of M. Textured: (N+1) rows of (M+1) (seam and apex duplicated for UVs).
const pos = [], nrm = [], col = [], uv = [], idx = [];
const cols = textured ? M + 1 : M;
function vert(theta, phi, u, v) {
  const d = dir(theta, phi);
  if (theta === Math.PI / 2) d[1] = 0;
  const colour = sky(d);
  if (opt.southIsMinusZ) d[2] = -d[2];
  pos.push(d.map((c) => Math.fround(c * R)));
  nrm.push(d.map((c) => -c));
  col.push(colour);
  uv.push([u, v]);
  return pos.length - 1;
}
const grid = [];
if (!textured) {
  const apex = vert(0, 0, 0, 0);
  grid.push(new Array(M).fill(apex));
} else {
  grid.push(Array.from({ length: M }, (_, j) => vert(0, 0, (j + 0.5) / M, 0)));
}
for (let i = 1; i <= N; i++) {
  const th = i === N ? Math.PI / 2 : (i / N) * (Math.PI / 2);
  grid.push(Array.from({ length: cols }, (_, j) => vert(th, (2 * Math.PI * (j % M)) / M, j / M, i / N)));
}
for (let i = 0; i < N; i++) {
  for (let j = 0; j < M; j++) {
    const jn = textured ? j + 1 : (j + 1) % M;
    const u0 = grid[i][j], u1 = grid[i][jn], l0 = grid[i + 1][j], l1 = grid[i + 1][jn];
    const tri = (a, b, c) => (opt.flip !== opt.southIsMinusZ ? idx.push(a, c, b) : idx.push(a, b, c));
    if (i === 0) tri(u0, l0, l1);
    else { tri(u0, l0, l1); tri(u0, l1, u1); }
  }
}
const nv = pos.length;
const u32 = nv > 65535;

// Binary layout.
const parts = [];
let binLen = 0;
const bufferViews = [], accessors = [];
function addView(bytes, target, byteStride) {
  while (binLen % 4) { parts.push(new Uint8Array(1)); binLen++; }
  const bv = { buffer: 0, byteOffset: binLen, byteLength: bytes.length };
  if (target) bv.target = target;
  if (byteStride) bv.byteStride = byteStride;
  bufferViews.push(bv);
  parts.push(bytes);
  binLen += bytes.length;
  return bufferViews.length - 1;
}
function floatAttr(rows, n, minmax) {
  const f = new Float32Array(rows.length * n);
  rows.forEach((r, i) => r.forEach((v, c) => (f[i * n + c] = v)));
  const view = addView(new Uint8Array(f.buffer), 34962);
  const acc = { bufferView: view, componentType: 5126, count: rows.length, type: n === 3 ? 'VEC3' : 'VEC2' };
  if (minmax) {
    acc.min = [0, 1, 2].map((c) => { let m = Infinity; for (let i = 0; i < rows.length; i++) m = Math.min(m, f[i * n + c]); return m; });
    acc.max = [0, 1, 2].map((c) => { let m = -Infinity; for (let i = 0; i < rows.length; i++) m = Math.max(m, f[i * n + c]); return m; });
  }
  accessors.push(acc);
  return accessors.length - 1;
}
const attributes = {};
attributes.POSITION = floatAttr(pos, 3, true);
attributes.NORMAL = floatAttr(nrm, 3, false);
if (textured) attributes.TEXCOORD_0 = floatAttr(uv, 2, false);
if (textured && !opt.textureAndColor) { /* COLOR_0 left out */ }
else if (opt.colorFormat === 'float') attributes.COLOR_0 = floatAttr(col, 3, false);
else {
  const is16 = opt.colorFormat === 'unorm16';
  const size = is16 ? 2 : 1;
  const stride = opt.packTight ? 3 * size : is16 ? 8 : 4;
  const buf = new Uint8Array(nv * stride);
  const dv = new DataView(buf.buffer);
  const q = is16 ? 65535 : 255;
  col.forEach((c, i) => c.forEach((v, k) => (is16 ? dv.setUint16(i * stride + k * 2, Math.round(v * q), true) : dv.setUint8(i * stride + k, Math.round(v * q)))));
  const view = addView(buf, 34962, opt.packTight ? undefined : stride);
  accessors.push({ bufferView: view, componentType: is16 ? 5123 : 5121, normalized: true, count: nv, type: 'VEC3' });
  attributes.COLOR_0 = accessors.length - 1;
}
const ib = u32 ? new Uint32Array(idx) : new Uint16Array(idx);
const iview = addView(new Uint8Array(ib.buffer), 34963);
accessors.push({ bufferView: iview, componentType: u32 ? 5125 : 5123, count: idx.length, type: 'SCALAR' });
const indicesAcc = accessors.length - 1;

const material = { name: 'sky', pbrMetallicRoughness: { baseColorFactor: [1, 1, 1, 1], metallicFactor: 0, roughnessFactor: 1 }, extensions: { KHR_materials_unlit: {} } };
const json = {
  asset: { version: '2.0', generator: 'domegen-mock 0.0.0' },
  extensionsUsed: ['KHR_materials_unlit'],
  scene: 0,
  scenes: [{ nodes: [0] }],
  nodes: [{ mesh: 0, name: 'sky dome' }],
  meshes: [{
    name: 'sky dome',
    primitives: [{ attributes, indices: indicesAcc, material: 0, mode: 4 }],
    extras: { model: 'preetham1999', turbidity: opt.turbidity, sun_zenith_deg: opt.sun[0], sun_azimuth_deg: opt.sun[1], rings: N, segments: M, radius_m: R, tonemap: opt.tonemap, exposure_ev: opt.exposure },
  }],
  materials: [material],
};
if (textured) {
  const [W, H] = opt.texture;
  const rgb = new Uint8Array(W * H * 3);
  const lin = [];
  for (let y = 0; y < H; y++) for (let x = 0; x < W; x++) lin.push((hdr ? radiance : sky)(dir(((y + 0.5) / H) * (Math.PI / 2), ((x + 0.5) / W) * 2 * Math.PI)).map((v) => Math.max(0, v)));
  const strength = hdr ? Math.max(...lin.map((c) => Math.max(...c))) : 1;
  lin.forEach((c, i) => c.forEach((v, k) => (rgb[i * 3 + k] = Math.round(srgbEncode(v / strength) * 255))));
  const png = encodePngRgb8(W, H, rgb);
  const view = addView(png);
  json.images = [{ bufferView: view, mimeType: 'image/png' }];
  json.samplers = [{ magFilter: 9729, minFilter: 9729, wrapS: 10497, wrapT: 33071 }];
  json.textures = [{ source: 0, sampler: 0 }];
  if (!hdr) material.pbrMetallicRoughness.baseColorTexture = { index: 0 };
  else {
    const st = Math.fround(opt.bad.has('hdr-strength') ? 2 * strength : strength);
    material.name = 'sky_emissive_hdr';
    material.pbrMetallicRoughness.baseColorFactor = [0, 0, 0, 1];
    material.emissiveTexture = { index: 0 };
    material.emissiveFactor = [1, 1, 1];
    material.extensions = { KHR_materials_emissive_strength: { emissiveStrength: st } };
    json.extensionsUsed = ['KHR_materials_emissive_strength'];
    if (!opt.bad.has('hdr-specular')) { material.extensions.KHR_materials_specular = { specularFactor: 0 }; json.extensionsUsed.push('KHR_materials_specular'); }
    if (opt.bad.has('hdr-unlit')) { material.extensions.KHR_materials_unlit = {}; json.extensionsUsed.push('KHR_materials_unlit'); }
    json.meshes[0].extras.hdr = { emissive_strength: st, unit: 'kcd/m2' };
  }
}
if (opt.env) {
  // Equirectangular: column centre u → compass azimuth 360u − 90 (north at 1/4), row centre →
  // zenith angle 180°·v; lower half a Lambertian ground ρ·E/π (E by the midpoint rule).
  const W = opt.envWidth, H = W / 2, f = new Float64Array(W * H * 3);
  const k = opt.bad.has('env-cd') ? 1000 : 1;
  const E = [0, 0, 0];
  for (let r = 0; r < H / 2; r++) {
    const th = ((r + 0.5) / H) * Math.PI;
    for (let c = 0; c < W; c++) {
      const u = (c + 0.5) / W;
      const az = opt.bad.has('env-north-at-0') ? 360 * u : 360 * u - 90;
      const v = radiance(dir(th, (az * Math.PI) / 180)).map((x) => Math.max(0, x) * k);
      const rr = opt.bad.has('env-flip') ? H - 1 - r : r;
      for (let q = 0; q < 3; q++) { f[(rr * W + c) * 3 + q] = v[q]; E[q] += v[q] * Math.cos(th) * Math.sin(th) * (Math.PI / H) * ((2 * Math.PI) / W); }
    }
  }
  const g = E.map((e) => (opt.bad.has('env-ground') ? 0.5 + (opt.albedo * e) / Math.PI : (opt.albedo * e) / Math.PI));
  for (let r = H / 2; r < H; r++) for (let c = 0; c < W; c++) {
    const rr = opt.bad.has('env-flip') ? H - 1 - r : r;
    for (let q = 0; q < 3; q++) f[(rr * W + c) * 3 + q] = g[q];
  }
  fs.writeFileSync(opt.env, encodeRgbeFlat(W, H, f));
}
while (binLen % 4) { parts.push(new Uint8Array(1)); binLen++; }
const bin = new Uint8Array(binLen);
let o = 0;
for (const p of parts) { bin.set(p, o); o += p.length; }
json.buffers = [{ byteLength: binLen }];
json.accessors = accessors;
json.bufferViews = bufferViews;
fs.mkdirSync(path.dirname(path.resolve(opt.out)), { recursive: true });
fs.writeFileSync(opt.out, writeGlb(json, bin));

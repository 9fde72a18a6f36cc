#!/usr/bin/env node
// Environment maps (domegen --env FILE.hdr|FILE.exr) in three.js under Node: HDRLoader (the
// r180+ name of RGBELoader, which r187 keeps as a deprecated subclass) and EXRLoader, each parsed
// from an ArrayBuffer, compared with an independent float64 Preetham (lib/preetham.mjs) in
// absolute units (kcd/m², the paper's zenith-luminance unit).
//
//   node env_check.mjs [--expect N] [--samples DIR] PATH...
//
// PATH: .hdr/.exr files or folders of them. Each FILE needs FILE.args next to it: the domegen
// arguments that made it (--sun, --turbidity, --exposure, --ground-albedo, --env-width; the
// expectations come from what was asked for, not from anything domegen reports).
// Per file:
//   * loads with FloatType: width == --env-width, height == width/2, Float32Array RGBA; .hdr also
//     through RGBELoader (same data) and an independent RGBE decoder (lib/rgbe.mjs): three's floats
//     are exactly byte·2^(e−128)/255; the default HalfFloatType load agrees within half precision;
//   * three's own mapping (the equirectUv() GLSL in ShaderChunk.common, parsed and required to be
//     u = atan(z, x)/2π + 0.5, v = asin(y)/π + 0.5) puts north (−Z) at u = 1/4, east (+X) at 1/2,
//     south at 3/4, west at 0/1, zenith at v = 1 (after the loader's flipY): the README's layout;
//   * every sky texel, as three samples it (texel centre → direction through the inverse of
//     equirectUv), equals the reference radiance × 2^EV in that direction: .exr |Δ| ≤ 1e-5 of the
//     texel's largest channel; .hdr Radiance-decoded bytes ≤ 1/256 of it (one 8-bit mantissa step:
//     the encoder truncates) and three's floats ≤ 1/128;
//   * the brightest texel of the row at the sun's zenith angle is within 1 column of
//     (φ_sun + 90°)/360°·W (suns 20°–85° from the zenith), e.g. --sun 60,0 → W/4, 60,90 → W/2;
//   * the top row's mean luminance (inverse of domegen's XYZ→RGB matrix) is Y_zenith × 2^EV
//     within 1 % (.hdr: three's floats within 1 % + one mantissa step, largest channel/128/Y;
//     the Radiance-decoded bytes within 1 %);
//   * the lower half: albedo 0 → every channel exactly 0; albedo ρ → one positive constant, equal
//     to ρ·E/π with E the sky irradiance integrated from the reference (720×180 midpoint rule)
//     within 1 % per channel (.hdr: + one mantissa step of the largest channel);
//   * pairs of files with the same sun, turbidity, albedo and width but different --exposure
//     (whatever the tone map): ratio 2^ΔEV (.exr: 1e-6; .hdr: one mantissa step).
// --samples DIR writes DIR/NAME.samples.json (a few texels, top-row-first coordinates, the
// floats three decoded and, for .hdr, the raw RGBE bytes) for blender_check.py --env.
import fs from 'node:fs';
import path from 'node:path';
import { skyRadiance, skyXyY, luminance, dir } from './lib/preetham.mjs';
import { decodeRgbe, rgbeThree, rgbeRadiance } from './lib/rgbe.mjs';

const THREE = await import('three');
const { HDRLoader } = await import('three/examples/jsm/loaders/HDRLoader.js');
const { RGBELoader } = await import('three/examples/jsm/loaders/RGBELoader.js');
const { EXRLoader } = await import('three/examples/jsm/loaders/EXRLoader.js');

const args = process.argv.slice(2);
let expect = null, samplesDir = null;
const inputs = [];
for (let i = 0; i < args.length; i++) {
  if (args[i] === '--expect') expect = parseInt(args[++i], 10);
  else if (args[i] === '--samples') samplesDir = args[++i];
  else if (args[i].startsWith('--')) { console.error(`env_check.mjs: unknown flag ${args[i]}`); process.exit(2); }
  else inputs.push(args[i]);
}
if (!inputs.length) { console.error('usage: node env_check.mjs [--expect N] [--samples DIR] FILE.hdr|FILE.exr|DIR...'); process.exit(2); }
const isEnv = (f) => /\.(hdr|exr)$/i.test(f);
const files = inputs.flatMap((p) => (fs.statSync(p).isFile() ? [p] : fs.readdirSync(p).filter(isEnv).sort().map((f) => path.join(p, f))));

const RAD = Math.PI / 180;
// three's equirectUv(), checked against its GLSL source below.
const threeUv = (d) => [Math.atan2(d[2], d[0]) / (2 * Math.PI) + 0.5, Math.asin(Math.max(-1, Math.min(1, d[1]))) / Math.PI + 0.5];
const threeDir = (u, v) => { const el = (v - 0.5) * Math.PI, a = (u - 0.5) * 2 * Math.PI; return [Math.cos(el) * Math.cos(a), Math.sin(el), Math.cos(el) * Math.sin(a)]; };
function checkThreeMapping() {
  const src = THREE.ShaderChunk.common;
  const m = /vec2 equirectUv\(\s*in vec3 dir\s*\)\s*\{([\s\S]*?)\n\}/.exec(src);
  const body = m ? m[1].replace(/\s+/g, '') : '';
  const ok = body.includes('floatu=atan(dir.z,dir.x)*RECIPROCAL_PI2+0.5;') && body.includes('floatv=asin(clamp(dir.y,-1.0,1.0))*RECIPROCAL_PI+0.5;');
  return ok ? null : `three's equirectUv() is not the formula this check inverts: ${m ? m[1].trim().replace(/\s+/g, ' ') : 'not found in ShaderChunk.common'}`;
}

function parseArgs(file) {
  const p = file + '.args';
  if (!fs.existsSync(p)) throw new Error(`${p} missing (the domegen arguments that made the file)`);
  const a = fs.readFileSync(p, 'utf8').trim().split(/\s+/);
  const o = { sun: [45, 180], turbidity: 3, exposure: 0, albedo: 0, width: 2048, tonemap: 'seed' };
  for (let i = 0; i < a.length; i++) {
    if (a[i] === '--sun') o.sun = a[++i].split(',').map(Number);
    else if (a[i] === '--turbidity') o.turbidity = Number(a[++i]);
    else if (a[i] === '--exposure') o.exposure = Number(a[++i]);
    else if (a[i] === '--ground-albedo') o.albedo = Number(a[++i]);
    else if (a[i] === '--env-width') o.width = Number(a[++i]);
    else if (a[i] === '--tonemap') o.tonemap = a[++i];
  }
  return o;
}

const toAb = (b) => b.buffer.slice(b.byteOffset, b.byteOffset + b.byteLength);
function load(file, bytes, type) {
  const L = /\.exr$/i.test(file) ? new EXRLoader() : new HDRLoader();
  L.setDataType(type);
  return L.parse(toAb(bytes));
}

// Sky irradiance on a horizontal plane from the reference: E = ∫ L cosθ dω (midpoint rule).
function irradiance(sky) {
  const NT = 180, NP = 720, E = [0, 0, 0];
  for (let i = 0; i < NT; i++) {
    const th = ((i + 0.5) / NT) * (Math.PI / 2), w = Math.cos(th) * Math.sin(th) * (Math.PI / 2 / NT) * (2 * Math.PI / NP);
    for (let j = 0; j < NP; j++) {
      const c = sky(dir(th, ((j + 0.5) / NP) * 2 * Math.PI));
      for (let k = 0; k < 3; k++) E[k] += w * c[k];
    }
  }
  return E;
}

const results = [];
let failures = 0;
const mappingErr = checkThreeMapping();
for (const f of files) {
  const errs = [], notes = [];
  const check = (c, m) => { if (!c) errs.push(m); };
  let rec = null;
  try {
    if (mappingErr) errs.push(mappingErr);
    const o = parseArgs(f);
    const exr = /\.exr$/i.test(f);
    const bytes = fs.readFileSync(f);
    const t = load(f, bytes, THREE.FloatType);
    const W = t.width, H = t.height;
    check(W === o.width && H === o.width / 2, `size ${W}x${H}, expected ${o.width}x${o.width / 2} (2:1)`);
    check(t.data instanceof Float32Array, `data is ${t.data && t.data.constructor.name}, not Float32Array`);
    check(t.type === THREE.FloatType, `texture type ${t.type} is not FloatType`);
    check(t.data.length === W * H * 4, `data length ${t.data.length} != W·H·4 (RGBA)`);
    notes.push(`${exr ? 'EXRLoader' : 'HDRLoader'} ${W}x${H} Float32 RGBA flipY=${t.flipY}`);
    if (exr && t.header) notes.push(`EXR ${t.header.type} ${t.header.compression} ${t.header.channels.map((c) => c.name + (c.pixelType === 2 ? ':f32' : c.pixelType === 1 ? ':f16' : ':u32')).join(',')}`);
    // Image rows top first, whatever the loader's storage order: three uploads with flipY, so
    // after upload v = 1 is data row 0 when flipY, the last data row otherwise.
    const dataRow = (r) => (t.flipY ? r : H - 1 - r);
    const px = (c, r) => { const q = (dataRow(r) * W + c) * 4; return [t.data[q], t.data[q + 1], t.data[q + 2]]; };

    let raw = null;
    if (!exr) {
      const warn = console.warn; console.warn = () => {};
      const l2 = new RGBELoader(); l2.setDataType(THREE.FloatType);
      const t2 = l2.parse(toAb(bytes));
      console.warn = warn;
      check(t2.width === W && t2.height === H && t2.data.every((v, i) => v === t.data[i]), 'RGBELoader and HDRLoader decode differently');
      raw = decodeRgbe(bytes);
      check(raw.width === W && raw.height === H, `RGBE header says ${raw.width}x${raw.height}`);
      let exact = 0, n = 0;
      for (let i = 0; i < W * H; i++) {
        const q = raw.rgbe.subarray(i * 4, i * 4 + 4);
        const e3 = rgbeThree(q[0], q[1], q[2], q[3]);
        for (let k = 0; k < 3; k++) { n++; if (Math.fround(e3[k]) === t.data[i * 4 + k]) exact++; }
      }
      check(exact === n, `three's HDRLoader floats differ from byte·2^(e−128)/255 in ${n - exact} of ${n} channels`);
      notes.push(`three decodes RGBE as byte·2^(e−128)/255 (${exact}/${n}); header ${JSON.stringify(raw.header.slice(1))}`);
    }
    // Default (HalfFloatType) load: what a user gets without setDataType.
    const th = load(f, bytes, THREE.HalfFloatType);
    if (th.data instanceof Uint16Array && th.width === W && th.height === H) {
      let worst = 0;
      for (let i = 0; i < W * H * 4; i += 4) {
        const m = Math.max(t.data[i], t.data[i + 1], t.data[i + 2], 1e-3);
        for (let k = 0; k < 3; k++) worst = Math.max(worst, Math.abs(THREE.DataUtils.fromHalfFloat(th.data[i + k]) - t.data[i + k]) / m);
      }
      check(worst <= 1e-3, `HalfFloatType load differs from FloatType by ${worst.toExponential(2)} of the largest channel`);
    } else errs.push(`HalfFloatType load gave ${th.data && th.data.constructor.name} ${th.width}x${th.height}`);

    // three's mapping of the compass: the README's layout.
    for (const [name, d, want] of [['north', [0, 0, -1], 0.25], ['east', [1, 0, 0], 0.5], ['south', [0, 0, 1], 0.75], ['west', [-1, 0, 0], 0]]) {
      const u = threeUv(d)[0];
      const du = Math.abs(((u - want + 1.5) % 1) - 0.5);
      check(du < 1e-12, `three maps ${name} to u = ${u}, the README says ${want}`);
    }
    check(Math.abs(threeUv([0, 1, 0])[1] - 1) < 1e-12, 'three does not map the zenith to v = 1');

    // Every sky texel against the reference, where three's mapping says the texel looks.
    const sky = skyRadiance(o.turbidity, o.sun[0], o.sun[1], o.exposure);
    let worst3 = 0, worstRad = 0, worstAt = null;
    const bias = { three: 0, radiance: 0, blender: 0 };
    for (let r = 0; r < H / 2; r++) for (let c = 0; c < W; c++) {
      const ref = sky(threeDir((c + 0.5) / W, 1 - (r + 0.5) / H));
      const m = Math.max(...ref.map(Math.abs));
      const got = px(c, r);
      for (let k = 0; k < 3; k++) {
        const d = Math.abs(got[k] - Math.max(0, ref[k])) / m;
        if (d > worst3) { worst3 = d; worstAt = [c, r, k, got[k], ref[k]]; }
      }
      if (raw) {
        const q = raw.rgbe.subarray((r * W + c) * 4, (r * W + c) * 4 + 4);
        const dec = rgbeRadiance(q[0], q[1], q[2], q[3]);
        for (let k = 0; k < 3; k++) worstRad = Math.max(worstRad, Math.abs(dec[k] - Math.max(0, ref[k])) / m);
        const ly = luminance(ref);
        bias.three += luminance(rgbeThree(q[0], q[1], q[2], q[3])) / ly - 1;
        bias.radiance += luminance(dec) / ly - 1;
        bias.blender += luminance([0, 1, 2].map((k) => q[k] * Math.pow(2, q[3] - 136))) / ly - 1;
      }
    }
    const tol3 = exr ? 1e-5 : 1 / 128;
    check(worst3 <= tol3, `sky texel (${worstAt && worstAt.slice(0, 2)}) channel ${worstAt && worstAt[2]}: ${worstAt && worstAt[3]} vs reference ${worstAt && worstAt[4]} (|Δ| ${worst3.toExponential(2)} of the largest channel > ${tol3.toExponential(2)})`);
    if (raw) check(worstRad <= 1 / 256 + 1e-6, `Radiance-decoded RGBE differs from the reference by ${worstRad.toExponential(2)} of the largest channel (> 1/256)`);
    notes.push(`sky vs reference: max |Δ| ${worst3.toExponential(2)}${raw ? ` (three), ${worstRad.toExponential(2)} (Radiance decode)` : ''} of the largest channel`);
    if (raw) notes.push(`mean luminance bias: three ${(bias.three / (W * H / 2) * 100).toFixed(3)} %, Radiance (byte+0.5)·2^(e−136) ${(bias.radiance / (W * H / 2) * 100).toFixed(3)} %, Blender byte·2^(e−136) ${(bias.blender / (W * H / 2) * 100).toFixed(3)} %`);

    // The sun's column in its row.
    if (o.sun[0] >= 20 && o.sun[0] <= 85) {
      const r = Math.min(H / 2 - 1, Math.floor((o.sun[0] / 180) * H));
      let best = 0, bl = -Infinity;
      for (let c = 0; c < W; c++) { const l = luminance(px(c, r)); if (l > bl) { bl = l; best = c; } }
      const want = ((((o.sun[1] + 90) / 360) * W - 0.5) % W + W) % W;
      const dc = Math.min(Math.abs(best - want), W - Math.abs(best - want));
      check(dc <= 1, `brightest texel of row ${r} (θ ${((r + 0.5) / H * 180).toFixed(2)}°) at column ${best}, the sun's azimuth ${o.sun[1]}° maps to ${want.toFixed(1)}`);
      notes.push(`sun row ${r}: brightest column ${best} (expected ${want.toFixed(1)})`);
    }

    // The zenith. RGBE: the top row is nearly uniform, so its 8-bit mantissa rounding does not
    // average out: allow one step of three's decoding (largest channel / 128) on top of 1 %.
    let zl = 0, zmax = 0, zrad = 0;
    for (let c = 0; c < W; c++) {
      const p = px(c, 0);
      zl += luminance(p); zmax = Math.max(zmax, ...p);
      if (raw) { const q = raw.rgbe.subarray(c * 4, c * 4 + 4); zrad += luminance(rgbeRadiance(q[0], q[1], q[2], q[3])); }
    }
    zl /= W; zrad /= W;
    const yz = skyXyY(o.turbidity, o.sun[0], o.sun[1]).zenithY * Math.pow(2, o.exposure);
    const tolZ = 0.01 + (raw ? zmax / 128 / yz : 0);
    check(Math.abs(zl / yz - 1) <= tolZ, `top row mean luminance ${zl.toFixed(4)} kcd/m² vs Y_zenith·2^EV ${yz.toFixed(4)} (${((zl / yz - 1) * 100).toFixed(2)} % > ${(tolZ * 100).toFixed(2)} %)`);
    if (raw) check(Math.abs(zrad / yz - 1) <= 0.01, `top row mean luminance (Radiance decode) ${zrad.toFixed(4)} vs Y_zenith·2^EV ${yz.toFixed(4)} (> 1 %)`);
    notes.push(`zenith Y ${zl.toFixed(4)}${raw ? ` (three; Radiance decode ${zrad.toFixed(4)})` : ''} vs ${yz.toFixed(4)} kcd/m² (${((zl / yz - 1) * 100).toFixed(3)} %${raw ? `, ${((zrad / yz - 1) * 100).toFixed(3)} %` : ''})`);

    // The ground.
    const g0 = px(0, H / 2);
    let nonConst = 0, nonZero = 0;
    for (let r = H / 2; r < H; r++) for (let c = 0; c < W; c++) {
      const g = px(c, r);
      for (let k = 0; k < 3; k++) { if (g[k] !== g0[k]) nonConst++; if (g[k] !== 0) nonZero++; }
    }
    if (o.albedo === 0) {
      check(nonZero === 0, `albedo 0: ${nonZero} ground channels are not exactly 0`);
      notes.push('ground exactly 0');
    } else {
      check(nonConst === 0, `albedo ${o.albedo}: the ground is not one constant (${nonConst} channels differ from ${g0})`);
      check(g0.every((v) => v > 0), `albedo ${o.albedo}: ground ${g0} is not positive`);
      const E = irradiance(sky);
      const want = E.map((e) => (o.albedo * e) / Math.PI);
      const d = Math.max(...want.map((w, k) => Math.abs(g0[k] / w - 1)));
      // RGBE: one mantissa step of the largest channel (three's decoding) on top of 1 %.
      const q = Math.max(...want) / 128;
      const okG = want.every((w, k) => Math.abs(g0[k] - w) <= 0.01 * w + (raw ? q : 0));
      check(okG, `albedo ${o.albedo}: ground ${g0.map((v) => v.toFixed(4))} vs ρ·E/π ${want.map((v) => v.toFixed(4))} (${(d * 100).toFixed(2)} % > 1 %${raw ? ' + one RGBE step' : ''})`);
      notes.push(`ground ${g0.map((v) => v.toFixed(4))} = ρE/π within ${(d * 100).toFixed(3)} %`);
    }

    // Samples for Blender (top-row-first coordinates).
    const picks = [[0, 0], [W / 2, 0], [W / 4, Math.floor(H / 6)], [(3 * W) / 4, Math.floor(H / 3)], [W - 1, H / 2 - 1], [W / 2, H / 2], [W - 1, H - 1], [(7 * W) >> 3, (3 * H) >> 3]];
    if (o.sun[0] <= 85) picks.push([Math.floor((((o.sun[1] + 90) / 360 + 1) % 1) * W), Math.min(H / 2 - 1, Math.floor((o.sun[0] / 180) * H))]);
    rec = { file: path.resolve(f), width: W, height: H, format: exr ? 'exr' : 'hdr', exposure: o.exposure, sun: o.sun, albedo: o.albedo, samples: picks.map(([c, r]) => ({ col: c, row: r, three: px(c, r), rgbe: raw ? [...raw.rgbe.subarray((r * W + c) * 4, (r * W + c) * 4 + 4)] : null })) };
    results.push({ f, o, W, H, exr, px });
  } catch (e) {
    errs.push(`exception: ${e && e.stack ? e.stack.split('\n').slice(0, 3).join(' | ') : e}`);
  }
  if (samplesDir && rec) {
    fs.mkdirSync(samplesDir, { recursive: true });
    fs.writeFileSync(path.join(samplesDir, path.basename(f) + '.samples.json'), JSON.stringify(rec, null, 1));
  }
  if (errs.length) failures++;
  console.log(`${errs.length ? 'FAIL' : 'ok  '} ${f}${notes.length ? ' (' + notes.join('; ') + ')' : ''}`);
  for (const e of errs) console.log(`       ${e}`);
}

// Exposure pairs: +1 EV doubles the map, whatever --tonemap says (the map is never tone-mapped).
let pairs = 0;
for (let i = 0; i < results.length; i++) for (let j = i + 1; j < results.length; j++) {
  const a = results[i], b = results[j];
  if (a.o.exposure === b.o.exposure || a.W !== b.W || a.o.albedo !== b.o.albedo || a.o.turbidity !== b.o.turbidity || a.o.sun.join() !== b.o.sun.join()) continue;
  pairs++;
  const k = Math.pow(2, b.o.exposure - a.o.exposure);
  const tol = a.exr && b.exr ? 1e-6 : 1 / 64;
  let worst = 0;
  for (let r = 0; r < a.H; r++) for (let c = 0; c < a.W; c++) {
    const pa = a.px(c, r), pb = b.px(c, r);
    const m = Math.max(...pb, 1e-9);
    if (Math.max(...pa) === 0 && Math.max(...pb) === 0) continue;
    for (let q = 0; q < 3; q++) worst = Math.max(worst, Math.abs(pa[q] * k - pb[q]) / m);
  }
  const ok = worst <= tol;
  if (!ok) failures++;
  console.log(`${ok ? 'ok  ' : 'FAIL'} exposure pair ${path.basename(a.f)} (EV ${a.o.exposure}, --tonemap ${a.o.tonemap}) × 2^${b.o.exposure - a.o.exposure} = ${path.basename(b.f)} (EV ${b.o.exposure}, --tonemap ${b.o.tonemap}): max |Δ| ${worst.toExponential(2)} of the largest channel (≤ ${tol.toExponential(1)})`);
}

console.log(`three ${THREE.REVISION}: ${files.length} environment map(s), ${pairs} exposure pair(s), ${failures} failed` + (expect !== null ? `, expected ${expect}` : ''));
let bad = failures > 0 || files.length === 0;
if (expect !== null && files.length !== expect) { console.log(`FAIL: ${files.length} files but --expect ${expect}`); bad = true; }
console.log(bad ? 'env_check: FAILED' : 'env_check: passed');
process.exit(bad ? 1 : 0);

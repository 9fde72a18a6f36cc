#!/usr/bin/env node
// three.js plays an animated dome (`domegen timelapse … --animate day.glb`, issue 17) the way
// the frame folder of the same run shows it: GLTFLoader + AnimationMixer under Node.
//
//   node animate_check.mjs [--no-negative] --frames DIR FILE.glb [--frames DIR FILE.glb …]
//
// DIR is the frame folder the same run wrote (--out-dir: manifest.json + frame-NNNN.glb); each
// keyframe's frame file is found through extras.animation.keyframes[k].frame and the manifest.
// Per file (GLTFLoader.parse of the bytes; frames loaded with GLTFLoader too):
//   * targets = keyframes − 1; geometry.morphAttributes.color has one entry per target (count ==
//     the position count), no position/normal morphs, morphTargetsRelative === true, the mesh's
//     morphTargetInfluences start at 0; exactly one AnimationClip, named `day`, with a LINEAR
//     `sky_dome.morphTargetInfluences` track (keyframes × targets values) and, when the file has
//     a sun light, a LINEAR `sun.quaternion` track; the track times equal extras time_s (f32);
//   * the time axis: each keyframe's time_local == start_time_local + time_s × 3600 /
//     rate_s_per_hour (1 ms), and equals its frame file's extras.time_local;
//   * an AnimationMixer (clip action, LoopOnce, clampWhenFinished: t = the clip's end shows the
//     last keyframe, not the first), mixer.setTime(t) at every keyframe time and half-way
//     between every two: the colours three computes — base `color` × morphTargetBaseInfluence
//     (1 with relative morphs, else 1 − Σ influences) + Σ morphTargetInfluences[i] ×
//     morphAttributes.color[i] (three's morphcolor_vertex shader chunk), in float64 — equal the
//     keyframe's frame COLOR_0, then the mean of the two frames' COLOR_0, within the encoding's
//     tolerance: float 1e-6, snorm16 one code (1/32767) + 1e-7 (f32 rounding);
//   * the `sun` DirectionalLight (light position → target in world space after the mixer has
//     set the node's quaternion) at each keyframe equals the frame file's light direction within
//     1e-6; half-way, it equals (0, 0, −1) turned by an independent slerp (written here) of the
//     two frame nodes' quaternions, within 1e-6;
//   * one keyframe: no targets, no mesh weights, no animation, no morph attributes, and the
//     colours and light of the frame.
// Negative test (unless --no-negative): corrupted copies of the first file with targets — one
// target's delta at the zenith vertex moved by 50 codes (1e-3 for float), one keyframe's weight
// 1 → 0.9, one keyframe's sun rotation replaced by the next one's — must each fail the checks.
import fs from 'node:fs';
import path from 'node:path';
import { installShims } from './lib/node_shims.mjs';
import { readGlb, writeGlb } from './lib/glb.mjs';

installShims();
const THREE = await import('three');
const { GLTFLoader } = await import('three/examples/jsm/loaders/GLTFLoader.js');

const TOL_FLOAT = 1e-6;
const TOL_SNORM16 = 1 / 32767 + 1e-7;
const TOL_DIR = 1e-6;

const args = process.argv.slice(2);
let negative = true;
let frames = null;
const jobs = [];
for (let i = 0; i < args.length; i++) {
  if (args[i] === '--no-negative') negative = false;
  else if (args[i] === '--frames') frames = args[++i];
  else if (args[i].startsWith('--')) { console.error(`animate_check.mjs: unknown flag ${args[i]}`); process.exit(2); }
  else if (!frames) { console.error(`animate_check.mjs: ${args[i]} has no --frames DIR before it`); process.exit(2); }
  else jobs.push({ file: args[i], frames });
}
if (!jobs.length) { console.error('usage: node animate_check.mjs [--no-negative] --frames DIR FILE.glb …'); process.exit(2); }

function parse(bytes) {
  const ab = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength);
  return new Promise((resolve, reject) => new GLTFLoader().parse(ab, '', resolve, reject));
}
function objects(gltf) {
  const meshes = [], lights = [];
  gltf.scene.traverse((o) => { if (o.isMesh) meshes.push(o); if (o.isLight) lights.push(o); });
  return { meshes, lights };
}
// Light position → target position in world space, normalised (three puts the target at the
// node's local (0, 0, −1)).
function lightDir(L) {
  L.updateWorldMatrix(true, true);
  const p = new THREE.Vector3(), t = new THREE.Vector3();
  L.getWorldPosition(p); L.target.getWorldPosition(t);
  return t.sub(p).normalize().toArray();
}
const maxAbs = (a, b) => Math.max(...a.map((v, k) => Math.abs(v - b[k])));

// The frame folder: frame index → { colors (three's color attribute, float64), dir, rotation, local }.
const frameCache = new Map();
async function frameOf(dir, index) {
  const key = `${dir}#${index}`;
  if (frameCache.has(key)) return frameCache.get(key);
  const man = JSON.parse(fs.readFileSync(path.join(dir, 'manifest.json'), 'utf8'));
  const entry = man.frames.find((f) => f.index === index);
  if (!entry || !entry.file) throw new Error(`frame ${index} has no file in ${dir}/manifest.json (status ${entry && entry.status})`);
  const bytes = fs.readFileSync(path.join(dir, entry.file));
  const json = readGlb(bytes).json;
  const gltf = await parse(bytes);
  const { meshes, lights } = objects(gltf);
  const C = meshes[0].geometry.attributes.color;
  const colors = new Float64Array(C.count * 3);
  for (let i = 0; i < C.count; i++) { colors[3 * i] = C.getX(i); colors[3 * i + 1] = C.getY(i); colors[3 * i + 2] = C.getZ(i); }
  const sunNode = (json.nodes || []).find((n) => n.name === 'sun');
  const out = {
    file: entry.file, colors, local: json.meshes[0].extras.time_local,
    dir: lights.length ? lightDir(lights[0]) : null, rotation: sunNode ? sunNode.rotation || [0, 0, 0, 1] : null,
  };
  frameCache.set(key, out);
  return out;
}

// Independent slerp (shortest path) and rotation of (0, 0, −1) by a unit quaternion (x, y, z, w).
function slerp(a, b, s) {
  let d = a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3];
  const bb = d < 0 ? b.map((v) => -v) : b;
  d = Math.abs(d);
  if (d > 1 - 1e-12) return a.map((v, k) => v + s * (bb[k] - v));
  const th = Math.acos(d), w0 = Math.sin((1 - s) * th) / Math.sin(th), w1 = Math.sin(s * th) / Math.sin(th);
  const q = a.map((v, k) => w0 * v + w1 * bb[k]);
  const n = Math.hypot(...q);
  return q.map((v) => v / n);
}
function minusZ([x, y, z, w]) {
  // R(q)·(0, 0, −1) = −(third column of the rotation matrix).
  return [-(2 * (x * z + w * y)), -(2 * (y * z - w * x)), -(1 - 2 * (x * x + y * y))];
}

async function checkAnimated(bytes, framesDir) {
  const errs = [], notes = [];
  const check = (cond, msg) => { if (!cond) errs.push(msg); };
  const { json } = readGlb(bytes);
  const meshJs = json.meshes[0];
  const anim = (meshJs.extras || {}).animation;
  if (!anim || !Array.isArray(anim.keyframes)) return { errs: ['no extras.animation.keyframes on the dome mesh'], notes };
  const keys = anim.keyframes, K = keys.length;
  const jsTargets = (meshJs.primitives[0].targets || []).length;
  check(jsTargets === K - 1, `${jsTargets} morph targets in the file for ${K} keyframes`);
  const frames = [];
  for (const k of keys) frames.push(await frameOf(framesDir, k.frame));

  // The time axis, against the frames' own local times.
  const start = Date.parse(anim.start_time_local);
  keys.forEach((k, i) => {
    const want = start + (k.time_s * 3600 * 1000) / anim.rate_s_per_hour;
    check(Math.abs(Date.parse(k.time_local) - want) <= 1, `keyframe ${i}: time_local ${k.time_local} != start ${anim.start_time_local} + ${k.time_s} s × 3600 / ${anim.rate_s_per_hour}`);
    check(frames[i].local === k.time_local, `keyframe ${i}: frame file ${frames[i].file} is at ${frames[i].local}, keyframe at ${k.time_local}`);
  });

  const gltf = await parse(bytes);
  const { meshes, lights } = objects(gltf);
  check(meshes.length === 1 && meshes[0].name === 'sky_dome', `three made meshes ${meshes.map((m) => m.name)}, expected sky_dome alone`);
  const mesh = meshes[0], geom = mesh.geometry, C = geom.attributes.color, n = C.count;
  const M = geom.morphAttributes.color || [];
  const sunJs = (json.nodes || []).find((nd) => nd.name === 'sun');
  const L = lights.find((l) => l.name === 'sun') || null;
  check(!!L === !!(sunJs && frames[0].dir), `sun light in three ${!!L}, in the file ${!!sunJs}`);
  const tol = K > 1 && json.accessors[meshJs.primitives[0].targets[0].COLOR_0].componentType === 5122 ? TOL_SNORM16 : TOL_FLOAT;
  if (K > 1) check((tol === TOL_SNORM16 ? 'snorm16' : 'float') === anim.morph_encoding, `targets stored as ${tol === TOL_SNORM16 ? 'snorm16' : 'float'}, extras say ${anim.morph_encoding}`);

  // What three draws: base × morphTargetBaseInfluence + Σ influence × delta (morphcolor_vertex).
  const colours = () => {
    const inf = mesh.morphTargetInfluences || [];
    const base = geom.morphTargetsRelative ? 1 : 1 - inf.reduce((s, v) => s + v, 0);
    const out = new Float64Array(n * 3);
    for (let i = 0; i < n; i++) {
      out[3 * i] = base * C.getX(i); out[3 * i + 1] = base * C.getY(i); out[3 * i + 2] = base * C.getZ(i);
    }
    inf.forEach((w, j) => {
      if (w === 0) return;
      for (let i = 0; i < n; i++) { out[3 * i] += w * M[j].getX(i); out[3 * i + 1] += w * M[j].getY(i); out[3 * i + 2] += w * M[j].getZ(i); }
    });
    return out;
  };
  const diff = (a, b) => { let d = 0, at = 0; for (let i = 0; i < a.length; i++) if (Math.abs(a[i] - b[i]) > d) { d = Math.abs(a[i] - b[i]); at = i; } return { d, vertex: Math.floor(at / 3) }; };

  if (K === 1) {
    check(M.length === 0 && !geom.morphAttributes.position, 'one keyframe: three has morph attributes');
    check(gltf.animations.length === 0 && !json.animations && meshJs.weights === undefined, `one keyframe: ${gltf.animations.length} animation(s), weights ${meshJs.weights}`);
    const d = diff(colours(), frames[0].colors);
    check(d.d <= TOL_FLOAT, `one keyframe: colours differ from ${frames[0].file} by ${d.d.toExponential(2)} at vertex ${d.vertex}`);
    if (L && frames[0].dir) check(maxAbs(lightDir(L), frames[0].dir) <= TOL_DIR, `one keyframe: sun direction ${lightDir(L)} != frame ${frames[0].dir}`);
    notes.push(`one keyframe: a plain dome (no targets, no animation), colours = ${frames[0].file} within ${d.d.toExponential(1)}`);
    return { errs, notes };
  }

  check(M.length === K - 1, `geometry.morphAttributes.color has ${M.length} entries, expected ${K - 1} targets`);
  // Colour-only targets, or (a workaround for three's WebGLRenderer, see clients/README.md)
  // position targets that are all zeros.
  const posTargets = meshJs.primitives[0].targets.filter((t) => t.POSITION !== undefined).length;
  const PM = geom.morphAttributes.position;
  check(!geom.morphAttributes.normal && (posTargets === 0 ? !PM : PM && PM.length === K - 1 && PM.every((a) => a.array.every((v) => v === 0))),
    `morph attributes: position ${PM ? PM.length : 'none'} (file: ${posTargets} POSITION targets, which must be zeros), normal ${geom.morphAttributes.normal ? 'present' : 'none'}`);
  if (!PM) notes.push(`colour-only morphs: three r${THREE.REVISION}'s WebGLRenderer cannot compile them (browser_animate.mjs)`);
  check(M.every((a) => a.count === n), 'a morph colour attribute has the wrong count');
  check(geom.morphTargetsRelative === true, `morphTargetsRelative ${geom.morphTargetsRelative} (glTF targets are displacements)`);
  check((mesh.morphTargetInfluences || []).length === K - 1 && mesh.morphTargetInfluences.every((w) => w === 0), `morphTargetInfluences ${mesh.morphTargetInfluences && mesh.morphTargetInfluences.length} entries, not all 0 at rest`);
  check(gltf.animations.length === 1 && gltf.animations[0].name === 'day', `animations ${gltf.animations.map((a) => a.name)}, expected one named day`);
  const clip = gltf.animations.find((a) => a.name === 'day');
  if (!clip || M.length !== K - 1) return { errs, notes };
  const wt = clip.tracks.find((t) => t.name === 'sky_dome.morphTargetInfluences');
  const qt = clip.tracks.find((t) => t.name === 'sun.quaternion');
  check(clip.tracks.length === (sunJs ? 2 : 1), `clip tracks ${clip.tracks.map((t) => t.name)}`);
  check(!!wt && wt.getInterpolation() === THREE.InterpolateLinear && wt.times.length === K && wt.values.length === K * (K - 1), `weights track: ${wt ? `${wt.times.length} times, ${wt.values.length} values, interpolation ${wt.getInterpolation()}` : 'missing'}`);
  if (sunJs) check(!!qt && qt.getInterpolation() === THREE.InterpolateLinear && qt.times.length === K, `sun rotation track: ${qt ? `${qt.times.length} times` : 'missing'}`);
  if (!wt) return { errs, notes };
  const times = Array.from(wt.times);
  times.forEach((t, i) => check(Math.abs(t - keys[i].time_s) <= 1e-6 * Math.max(1, Math.abs(t)), `track time ${i} ${t} != extras time_s ${keys[i].time_s}`));
  check(Math.abs(clip.duration - times[K - 1]) <= 1e-9, `clip duration ${clip.duration} != last keyframe time ${times[K - 1]}`);

  const mixer = new THREE.AnimationMixer(gltf.scene);
  const action = mixer.clipAction(clip);
  action.setLoop(THREE.LoopOnce, 1);
  action.clampWhenFinished = true;
  const setTime = (t) => { action.reset().play(); mixer.setTime(t); gltf.scene.updateMatrixWorld(true); };
  let worstKey = 0, worstMid = 0, worstDir = 0, worstMidDir = 0, largestStep = 0;
  for (let k = 0; k < K; k++) {
    setTime(times[k]);
    const d = diff(colours(), frames[k].colors);
    worstKey = Math.max(worstKey, d.d);
    check(d.d <= tol, `t = ${times[k]} s (keyframe ${k}, ${keys[k].time_local}): three's colours differ from ${frames[k].file} by ${d.d.toExponential(2)} > ${tol.toExponential(2)} at vertex ${d.vertex}`);
    if (L && frames[k].dir) {
      const dd = maxAbs(lightDir(L), frames[k].dir);
      worstDir = Math.max(worstDir, dd);
      check(dd <= TOL_DIR, `t = ${times[k]} s (keyframe ${k}): sun light direction ${lightDir(L).map((x) => x.toFixed(7))} != ${frames[k].file}'s ${frames[k].dir.map((x) => x.toFixed(7))} (|Δ| ${dd.toExponential(2)})`);
    }
    if (k + 1 === K) break;
    const tm = (times[k] + times[k + 1]) / 2;
    setTime(tm);
    const mean = frames[k].colors.map((v, i) => (v + frames[k + 1].colors[i]) / 2);
    const dm = diff(colours(), mean);
    worstMid = Math.max(worstMid, dm.d);
    largestStep = Math.max(largestStep, diff(frames[k].colors, frames[k + 1].colors).d);
    check(dm.d <= tol, `t = ${tm} s (half-way between keyframes ${k} and ${k + 1}): three's colours differ from the mean of ${frames[k].file} and ${frames[k + 1].file} by ${dm.d.toExponential(2)} > ${tol.toExponential(2)} at vertex ${dm.vertex}`);
    if (L && frames[k].rotation && frames[k + 1].rotation) {
      const want = minusZ(slerp(frames[k].rotation, frames[k + 1].rotation, 0.5));
      const dd = maxAbs(lightDir(L), want);
      worstMidDir = Math.max(worstMidDir, dd);
      check(dd <= TOL_DIR, `t = ${tm} s: sun light direction ${lightDir(L).map((x) => x.toFixed(7))} != slerp half-way of the frames' rotations ${want.map((x) => x.toFixed(7))} (|Δ| ${dd.toExponential(2)})`);
    }
  }
  // Not vacuous: consecutive frames must differ by far more than the tolerance.
  check(largestStep > 100 * tol, `consecutive frames differ by at most ${largestStep.toExponential(2)}: nothing to tell apart`);
  notes.push(`${K - 1} morphAttributes.color (${M[0].array.constructor.name}${M[0].normalized ? ' normalized' : ''}${M[0].isInterleavedBufferAttribute ? ' interleaved' : ''}), clip day ${clip.duration} s`);
  notes.push(`${K} keyframes max |Δ| ${worstKey.toExponential(2)}, ${K - 1} half-ways ${worstMid.toExponential(2)} (tolerance ${tol.toExponential(2)}; frames differ by up to ${largestStep.toFixed(3)})`);
  if (L) notes.push(`sun direction at keyframes ${worstDir.toExponential(1)}, half-way vs slerp ${worstMidDir.toExponential(1)}; intensity stays ${L.intensity} lx (three skips the KHR_animation_pointer channels)`);
  return { errs, notes };
}

// ------------------------------------------------------------------- run
let failed = false;
let firstAnimated = null;
for (const { file, frames: dir } of jobs) {
  let r;
  const bytes = fs.readFileSync(file);
  try { r = await checkAnimated(bytes, dir); } catch (e) { r = { errs: [`exception: ${e && e.stack ? e.stack.split('\n').slice(0, 3).join(' | ') : e}`], notes: [] }; }
  console.log(`${r.errs.length ? 'FAIL' : 'ok  '} ${file} (frames ${dir}; ${r.notes.join('; ')})`);
  for (const e of r.errs.slice(0, 12)) console.log(`       ${e}`);
  if (r.errs.length > 12) console.log(`       … and ${r.errs.length - 12} more`);
  if (r.errs.length) failed = true;
  else if (!firstAnimated && (readGlb(bytes).json.meshes[0].primitives[0].targets || []).length > 1) firstAnimated = { file, dir, bytes };
}

if (negative) {
  if (!firstAnimated) { console.log('FAIL: negative test impossible: no passing file with two or more targets'); failed = true; }
  else {
    const { json } = readGlb(firstAnimated.bytes);
    const T = json.meshes[0].primitives[0].targets.length, K = T + 1;
    const view = (g, acc) => {
      const a = g.json.accessors[acc], bv = g.json.bufferViews[a.bufferView];
      return { a, bv, off: (bv.byteOffset || 0) + (a.byteOffset || 0), dv: new DataView(g.bin.buffer, g.bin.byteOffset, g.bin.byteLength) };
    };
    const corruptions = [
      {
        name: `target ${T >> 1}'s COLOR_0 delta at the zenith vertex moved by 50 codes (1e-3 float)`,
        make: (g) => {
          const p = g.json.meshes[0].primitives[0];
          const pos = view(g, p.attributes.POSITION);
          let zi = 0, zy = -Infinity;
          for (let i = 0; i < pos.a.count; i++) { const y = pos.dv.getFloat32(pos.off + i * (pos.bv.byteStride || 12) + 4, true); if (y > zy) { zy = y; zi = i; } }
          const t = view(g, p.targets[T >> 1].COLOR_0);
          if (t.a.componentType === 5122) { const o = t.off + zi * (t.bv.byteStride || 6) + 2; t.dv.setInt16(o, t.dv.getInt16(o, true) + 50, true); }
          else { const o = t.off + zi * (t.bv.byteStride || 12) + 4; t.dv.setFloat32(o, t.dv.getFloat32(o, true) + 1e-3, true); }
        },
      },
      {
        name: `keyframe ${K >> 1}'s weight 1 → 0.9`,
        make: (g) => {
          const s = g.json.animations[0].samplers[g.json.animations[0].channels.find((c) => c.target.path === 'weights').sampler];
          const w = view(g, s.output), k = K >> 1;
          w.dv.setFloat32(w.off + 4 * (k * T + k - 1), 0.9, true);
        },
      },
    ];
    if (json.animations[0].channels.some((c) => c.target.path === 'rotation')) {
      corruptions.push({
        name: `keyframe ${K >> 1}'s sun rotation replaced by keyframe ${(K >> 1) + 1}'s`,
        make: (g) => {
          const s = g.json.animations[0].samplers[g.json.animations[0].channels.find((c) => c.target.path === 'rotation').sampler];
          const q = view(g, s.output), k = K >> 1;
          for (let c = 0; c < 4; c++) q.dv.setFloat32(q.off + 16 * k + 4 * c, q.dv.getFloat32(q.off + 16 * (k + 1) + 4 * c, true), true);
        },
      });
    }
    for (const c of corruptions) {
      const g = readGlb(new Uint8Array(firstAnimated.bytes));
      g.bin = new Uint8Array(g.bin);
      c.make(g);
      let r;
      try { r = await checkAnimated(writeGlb(g.json, g.bin), firstAnimated.dir); } catch (e) { r = { errs: [`exception: ${e}`] }; }
      const flagged = r.errs.length > 0;
      console.log(`${flagged ? 'ok  ' : 'FAIL'} negative test (${c.name}) on ${path.basename(firstAnimated.file)}: ${flagged ? `${r.errs.length} error(s), first: ${r.errs[0].slice(0, 160)} (flagged, as it must be)` : 'the check PASSED a corrupted file'}`);
      if (!flagged) failed = true;
    }
  }
}
console.log(`animate_check (three ${THREE.REVISION}): ${jobs.length} file(s)` + (failed ? ' — FAILED' : ' — passed'));
process.exit(failed ? 1 : 0);

#!/usr/bin/env node
// three.js GLTFLoader under Node, on every .glb in the given folders (or files).
//
//   node three_check.mjs [--expect N] PATH...
//
// Per file (parsed from an ArrayBuffer with GLTFLoader.parse; see lib/node_shims.mjs):
//   * exactly one Mesh in the scene; its position count equals the file's POSITION count;
//   * material is MeshBasicMaterial (KHR_materials_unlit), color (1,1,1), single-sided (FrontSide);
//   * without a texture: a `color` attribute with count == position count and the file's
//     COLOR_0 values (zenith vertex compared), material.vertexColors === true, no map;
//   * with a texture (baseColorTexture): material.map present, sRGB colour space, the decoded
//     PNG's size, a `uv` attribute, and NO `color` attribute / vertexColors false, i.e. the sky
//     shows once, not texture × COLOR_0;
//   * every triangle faces the centre: cross(b−a, c−a)·centroid < 0, and none is degenerate;
//   * max y ≈ radius (extras.radius_m, else 500), min y == 0 exactly (horizon ring), all
//     vertices at distance ≈ radius.
// Also prints (informational) the zenith colour against an independent float64 Preetham +
// "seed" tone map reference (lib/preetham.mjs) computed from the mesh extras.
import fs from 'node:fs';
import path from 'node:path';
import { installShims } from './lib/node_shims.mjs';
import { readGlb, readDome, zenithVertex, srgbEncode } from './lib/glb.mjs';
import { skyModel } from './lib/preetham.mjs';

installShims();
const THREE = await import('three');
const { GLTFLoader } = await import('three/examples/jsm/loaders/GLTFLoader.js');

const args = process.argv.slice(2);
let expect = null;
const inputs = [];
for (let i = 0; i < args.length; i++) {
  if (args[i] === '--expect') expect = parseInt(args[++i], 10);
  else if (args[i].startsWith('--')) { console.error(`three_check.mjs: unknown flag ${args[i]}`); process.exit(2); }
  else inputs.push(args[i]);
}
if (!inputs.length) { console.error('usage: node three_check.mjs [--expect N] PATH...'); process.exit(2); }
const files = inputs.flatMap((p) => (fs.statSync(p).isFile() ? [p] : fs.readdirSync(p).filter((f) => f.endsWith('.glb')).sort().map((f) => path.join(p, f))));

function parse(bytes) {
  const ab = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength);
  return new Promise((resolve, reject) => new GLTFLoader().parse(ab, '', resolve, reject));
}

let failures = 0;
let checked = 0;
for (const f of files) {
  const errs = [];
  const notes = [];
  const check = (cond, msg) => { if (!cond) errs.push(msg); };
  try {
    const bytes = fs.readFileSync(f);
    const file = readGlb(bytes);
    const dome = readDome(file);
    const extras = dome.mesh.extras || {};
    const radius = extras.radius_m ?? 500;
    const textured = !!(dome.material && dome.material.pbrMetallicRoughness && dome.material.pbrMetallicRoughness.baseColorTexture);

    const gltf = await parse(bytes);
    const meshes = [];
    gltf.scene.traverse((o) => { if (o.isMesh) meshes.push(o); });
    check(meshes.length === 1, `expected 1 mesh, three found ${meshes.length}`);
    const mesh = meshes[0];
    const geom = mesh.geometry;
    const mat = mesh.material;
    const P = geom.attributes.position;
    check(P.count === dome.positions.length, `position count ${P.count} != file ${dome.positions.length}`);
    check(mat.isMeshBasicMaterial === true, `material is ${mat.type}, not MeshBasicMaterial (unlit)`);
    check(mat.side === THREE.FrontSide, `material.side ${mat.side} is not FrontSide (single-sided)`);
    check(mat.color.r === 1 && mat.color.g === 1 && mat.color.b === 1, `material.color ${mat.color.toArray()} != (1,1,1)`);
    mesh.updateWorldMatrix(true, false);
    check(mesh.matrixWorld.equals(new THREE.Matrix4()), 'mesh has a non-identity world transform');

    const C = geom.attributes.color;
    if (!textured) {
      check(!!C, 'no `color` attribute (COLOR_0) on the untextured dome');
      check(mat.vertexColors === true, `material.vertexColors is ${mat.vertexColors}, not true`);
      check(!mat.map, 'untextured dome has material.map');
      if (C) {
        check(C.count === P.count, `color count ${C.count} != position count ${P.count}`);
        const z = zenithVertex(dome.positions);
        const got = [C.getX(z), C.getY(z), C.getZ(z)];
        const want = dome.colors[z];
        const d = Math.max(...got.map((v, k) => Math.abs(v - want[k])));
        check(d < 1e-6, `three's color at the zenith vertex ${got} != file COLOR_0 ${want}`);
        notes.push(`colour ${C.array.constructor.name}${C.normalized ? ' normalized' : ''} x${C.itemSize}`);
        notes.push(`zenith sRGB8 ${want.map((c) => Math.round(srgbEncode(c) * 255)).join(',')}`);
      }
    } else {
      const map = mat.map;
      check(!!map, 'textured dome: material.map missing');
      check(!C, 'textured dome has a `color` attribute: three would show texture × COLOR_0');
      check(mat.vertexColors === false, `textured dome: material.vertexColors is ${mat.vertexColors} (texture × vertex colour)`);
      check(!!geom.attributes.uv, 'textured dome: no `uv` attribute (TEXCOORD_0)');
      if (map) {
        check(map.colorSpace === THREE.SRGBColorSpace, `map.colorSpace ${map.colorSpace} is not sRGB`);
        const img = map.image;
        check(img && img.complete && img.width > 0 && img.height > 0, 'texture image was not decoded');
        if (img && img.png) {
          notes.push(`texture ${img.width}x${img.height} PNG colourType ${img.png.colorType} ${img.png.bitDepth}-bit${img.png.srgbChunk ? ' sRGB-chunk' : ''}${img.png.gamma ? ` gAMA ${img.png.gamma}` : ''}`);
          if (extras.model === 'preetham1999' && extras.sun_zenith_deg !== undefined) {
            // Informational: the top-row texel centres are θ = 90°/H/2 from the zenith.
            const sky = skyModel(extras.turbidity, extras.sun_zenith_deg, extras.sun_azimuth_deg);
            let worst = 0;
            for (const [x, y] of [[0, 0], [img.width >> 1, 0], [0, img.height - 1], [img.width >> 2, img.height >> 1]]) {
              const th = ((y + 0.5) / img.height) * (Math.PI / 2), ph = ((x + 0.5) / img.width) * 2 * Math.PI;
              const ref = sky([Math.sin(th) * Math.sin(ph), Math.cos(th), -Math.sin(th) * Math.cos(ph)]).map((c) => Math.round(srgbEncode(c) * 255));
              const got = [0, 1, 2].map((k) => img.data[(y * img.width + x) * 4 + k]);
              worst = Math.max(worst, ...got.map((v, k) => Math.abs(v - ref[k])));
            }
            notes.push(`texels vs reference: max |Δ| ${worst}/255`);
          }
        }
      }
    }

    // Geometry: faces toward the centre, no degenerate triangles, on the sphere, horizon at y = 0.
    const idx = geom.index;
    const nIdx = idx ? idx.count : P.count;
    check(nIdx % 3 === 0 && nIdx > 0, `index count ${nIdx} is not a positive multiple of 3`);
    let outward = 0, degenerate = 0;
    const a = new THREE.Vector3(), b = new THREE.Vector3(), c = new THREE.Vector3(), n = new THREE.Vector3(), m = new THREE.Vector3();
    for (let k = 0; k + 2 < nIdx; k += 3) {
      const [ia, ib, ic] = idx ? [idx.getX(k), idx.getX(k + 1), idx.getX(k + 2)] : [k, k + 1, k + 2];
      a.fromBufferAttribute(P, ia); b.fromBufferAttribute(P, ib); c.fromBufferAttribute(P, ic);
      m.copy(a).add(b).add(c).divideScalar(3);
      n.subVectors(b, a).cross(c.clone().sub(a));
      if (n.length() <= 1e-9 * radius * radius) degenerate++;
      else if (n.dot(m) >= 0) outward++;
    }
    check(outward === 0, `${outward} of ${nIdx / 3} triangles do not face the centre (cross(b−a,c−a)·centroid ≥ 0)`);
    check(degenerate === 0, `${degenerate} degenerate triangles`);
    let maxY = -Infinity, minY = Infinity, maxDev = 0;
    for (let i = 0; i < P.count; i++) {
      const y = P.getY(i);
      maxY = Math.max(maxY, y); minY = Math.min(minY, y);
      maxDev = Math.max(maxDev, Math.abs(Math.hypot(P.getX(i), y, P.getZ(i)) - radius));
    }
    check(Math.abs(maxY - radius) <= 1e-5 * radius, `max y ${maxY} != radius ${radius}`);
    check(minY === 0, `min y ${minY} != 0 exactly (horizon ring, CONVENTIONS §2)`);
    check(maxDev <= 1e-4 * radius, `a vertex is ${maxDev} m off the sphere of radius ${radius}`);

    // The sun's side in the glTF frame (north = −Z, east = +X): the brightest vertices must
    // lie toward extras.sun_azimuth_deg when the sun is at least 30° from the zenith.
    if (!textured && dome.colors && extras.sun_zenith_deg >= 30 && extras.sun_azimuth_deg !== undefined) {
      const lum = dome.colors.map((c) => 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]);
      const mx = Math.max(...lum);
      let top = lum.map((l, i) => (l >= mx - 1e-3 ? i : -1)).filter((i) => i >= 0);
      if (top.length < 3) { const q = [...lum].sort((x, y) => x - y)[Math.floor(lum.length * 0.995)]; top = lum.map((l, i) => (l >= q ? i : -1)).filter((i) => i >= 0); }
      const cx = top.reduce((s, i) => s + dome.positions[i][0], 0) / top.length;
      const cz = top.reduce((s, i) => s + dome.positions[i][2], 0) / top.length;
      const az = ((Math.atan2(cx, -cz) * 180) / Math.PI + 360) % 360;
      const dd = Math.abs(((az - extras.sun_azimuth_deg + 540) % 360) - 180);
      check(dd <= 20, `brightest vertices toward azimuth ${az.toFixed(1)}° (glTF x ${cx.toFixed(0)}, z ${cz.toFixed(0)}), sun azimuth ${extras.sun_azimuth_deg}°`);
      notes.push(`brightest toward az ${az.toFixed(1)}°`);
    }

    // Informational cross-check of the zenith colour against the independent reference.
    if (!textured && dome.colors && extras.model === 'preetham1999' && extras.sun_zenith_deg !== undefined && (extras.tonemap ?? 'seed') === 'seed') {
      const ref = skyModel(extras.turbidity, extras.sun_zenith_deg, extras.sun_azimuth_deg)([0, 1, 0]);
      const z = dome.colors[zenithVertex(dome.positions)];
      notes.push(`zenith vs reference: max |Δ| ${Math.max(...z.map((v, k) => Math.abs(v - ref[k]))).toExponential(2)} linear`);
    }
    checked++;
  } catch (e) {
    errs.push(`exception: ${e && e.stack ? e.stack.split('\n').slice(0, 3).join(' | ') : e}`);
  }
  if (errs.length) failures++;
  console.log(`${errs.length ? 'FAIL' : 'ok  '} ${f}${notes.length ? ' (' + notes.join('; ') + ')' : ''}`);
  for (const e of errs) console.log(`       ${e}`);
}
console.log(`three ${THREE.REVISION}: ${files.length} file(s), ${failures} failed` + (expect !== null ? `, expected ${expect}` : ''));
let bad = failures > 0 || files.length === 0;
if (expect !== null && files.length !== expect) { console.log(`FAIL: ${files.length} files but --expect ${expect}`); bad = true; }
console.log(bad ? 'three_check: FAILED' : 'three_check: passed');
process.exit(bad ? 1 : 0);

#!/usr/bin/env node
// The proposed domegen-side fix for animated domes (issue 17), as a post-process for trying it
// out with the client checks; not used by CI.
//
//   node dev/zero_position_targets.mjs IN.glb OUT.glb
//
// Adds one accessor of zeros — FLOAT VEC3, count = the dome's vertices, min = max = (0, 0, 0),
// and no bufferView, which glTF 2.0 defines as all zeros (accessor.bufferView: "When undefined,
// the accessor MUST be initialized with zeros"), so it costs no bytes in the BIN chunk — and
// points every morph target's POSITION at it. Then three r187's WebGLRenderer compiles the
// colour morphs (it defines USE_MORPHTARGETS only when morphAttributes.position exists) and
// Blender 5.0.1's importer makes one (still) shape key per target, so its weights animation
// finds shape keys to drive and the import finishes, with the sun's rotation. Every target
// needs it: GLTFLoader fills a target without POSITION with the base positions, which
// morphTargetsRelative would add to the vertices. The Khronos validator reports nothing on
// the result (0/0/0/0).
import fs from 'node:fs';
import { readGlb, writeGlb } from '../lib/glb.mjs';

const [src, dst] = process.argv.slice(2);
if (!src || !dst) { console.error('usage: node dev/zero_position_targets.mjs IN.glb OUT.glb'); process.exit(2); }
const g = readGlb(fs.readFileSync(src));
const prim = g.json.meshes[0].primitives[0];
if (!prim.targets || !prim.targets.length) { console.error(`${src} has no morph targets`); process.exit(1); }
const count = g.json.accessors[prim.attributes.POSITION].count;
g.json.accessors.push({ componentType: 5126, count, type: 'VEC3', min: [0, 0, 0], max: [0, 0, 0] });
const zero = g.json.accessors.length - 1;
for (const t of prim.targets) t.POSITION = zero;
fs.writeFileSync(dst, writeGlb(g.json, g.bin));
console.log(`${dst}: ${prim.targets.length} targets with POSITION = accessor ${zero} (zeros, no bufferView)`);

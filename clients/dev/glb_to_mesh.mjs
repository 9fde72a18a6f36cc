#!/usr/bin/env node
// Dumps a .glb's dome (positions, normals, linear COLOR_0, indices) to a raw little-endian
// file for the osgt harness: u32 nv, u32 ni, u32 has_normals, u32 has_colors, then nv*3 f32
// positions, [nv*3 f32 normals], [nv*3 f32 colours], ni u32 indices.
//   node glb_to_mesh.mjs IN.glb OUT.mesh
import fs from 'node:fs';
import { readGlb, readDome } from '../lib/glb.mjs';

const [inp, out] = process.argv.slice(2);
const d = readDome(readGlb(fs.readFileSync(inp)));
const nv = d.positions.length, ni = d.indices.length;
const hasN = d.normals ? 1 : 0, hasC = d.colors ? 1 : 0;
const buf = Buffer.alloc(16 + nv * 12 * (1 + hasN + hasC) + ni * 4);
let o = 0;
for (const v of [nv, ni, hasN, hasC]) { buf.writeUInt32LE(v, o); o += 4; }
for (const arr of [d.positions, hasN ? d.normals : null, hasC ? d.colors : null]) {
  if (!arr) continue;
  for (const t of arr) for (let k = 0; k < 3; k++) { buf.writeFloatLE(t[k], o); o += 4; }
}
for (const i of d.indices) { buf.writeUInt32LE(i, o); o += 4; }
fs.writeFileSync(out, buf);

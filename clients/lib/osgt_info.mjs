#!/usr/bin/env node
// Reads an OSG ASCII scene (.osgt, as domegen's write_osgt or OSG's own writer produce it) and
// prints one JSON line: the declared and actual element counts of VertexArray, NormalArray,
// ColorArray and DrawElementsUInt, whether GL_LIGHTING is OFF and GL_CULL_FACE ON, the up
// axis (the one along which no vertex is below 0), and the zenith vertex's colour.
//   node osgt_info.mjs FILE.osgt
import fs from 'node:fs';

const lines = fs.readFileSync(process.argv[2], 'utf8').split('\n');
const arrays = {};
let cur = null, inVector = false, rows = [];
const modes = {};
let inModes = false;
for (const raw of lines) {
  const l = raw.trim();
  if (/^ModeList \d+ \{$/.test(l)) { inModes = true; continue; }
  if (inModes) { if (l === '}') inModes = false; else { const [k, v] = l.split(/\s+/); modes[k] = v; } continue; }
  let m;
  if ((m = l.match(/^(VertexArray|NormalArray|ColorArray) TRUE \{$/))) { cur = m[1]; continue; }
  if (l === 'osg::DrawElementsUInt {' || l === 'osg::DrawElementsUShort {') { cur = 'Indices'; continue; }
  if (cur && !inVector && (m = l.match(/^vector (\d+) \{$/))) { inVector = true; rows = []; arrays[cur] = { declared: Number(m[1]) }; continue; }
  if (inVector) {
    if (l === '}') {
      const a = arrays[cur];
      const nums = rows.map((r) => r.split(/\s+/).map(Number));
      a.values = cur === 'Indices' ? nums.flat() : nums;
      a.actual = a.values.length;
      a.widths = [...new Set(nums.map((r) => r.length))];
      a.finite = nums.flat().every(Number.isFinite);
      inVector = false; cur = null;
    } else if (l !== "") rows.push(l);
  }
}
const out = { modes };
for (const [k, a] of Object.entries(arrays)) out[k] = { declared: a.declared, actual: a.actual, widths: a.widths, finite: a.finite };
const V = arrays.VertexArray ? arrays.VertexArray.values : [];
if (V.length) {
  // A hemisphere: along its up axis no vertex is below 0, along the others they reach -R.
  let iy = 0, iz = 0, minY = Infinity, minZ = Infinity;
  V.forEach((p, i) => { if (p[1] > V[iy][1]) iy = i; if (p[2] > V[iz][2]) iz = i; minY = Math.min(minY, p[1]); minZ = Math.min(minZ, p[2]); });
  const up = minY >= minZ ? 'Y' : 'Z';
  const zi = up === 'Y' ? iy : iz;
  out.up = up;
  out.radius = up === 'Y' ? V[iy][1] : V[iz][2];
  out.zenith_index = zi;
  if (arrays.ColorArray) out.zenith_color = arrays.ColorArray.values[zi];
  const I = arrays.Indices ? arrays.Indices.values : [];
  out.max_index = I.reduce((m, x) => (x > m ? x : m), -1);
}
console.log(JSON.stringify(out));

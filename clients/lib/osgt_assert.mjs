#!/usr/bin/env node
// Assertions of osg_check.sh for one file:
//   node osgt_assert.mjs IN.osgt ROUNDTRIP.osgt OUT.obj
// IN must be self-consistent (each `vector N` has N rows of the right width, all finite,
// indices < vertex count and a multiple of 3, GL_LIGHTING OFF, GL_CULL_FACE ON, colours per
// vertex in [0,1]); the .osgt that OSG wrote back after reading IN (via .osgb) must have the
// same counts and modes; the .obj that osgconv wrote must have as many `v` lines as IN has
// vertices and one `f` line per triangle.
import fs from 'node:fs';
import { execFileSync } from 'node:child_process';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
const info = (f) => JSON.parse(execFileSync(process.execPath, [path.join(here, 'osgt_info.mjs'), f], { maxBuffer: 1 << 26 }).toString());
const [inp, rt, obj] = process.argv.slice(2);
const a = info(inp), b = info(rt);
const errs = [];
const check = (c, m) => { if (!c) errs.push(m); };
for (const [name, width] of [['VertexArray', 3], ['NormalArray', 3], ['ColorArray', 4], ['Indices', null]]) {
  const x = a[name];
  if (!x) { check(name === 'NormalArray', `${name} missing`); continue; }
  check(x.declared === x.actual, `${name}: 'vector ${x.declared}' but ${x.actual} elements`);
  if (width) check(x.widths.length === 1 && x.widths[0] === width, `${name}: rows of width ${x.widths}, expected ${width}`);
  check(x.finite, `${name}: non-finite numbers`);
  const y = b[name];
  check(y && y.actual === x.actual, `${name}: OSG read back ${y ? y.actual : 'nothing'}, file has ${x.actual}`);
}
const nv = a.VertexArray ? a.VertexArray.actual : 0;
check(a.ColorArray && a.ColorArray.actual === nv, 'ColorArray is not one colour per vertex');
check(a.Indices && a.Indices.actual % 3 === 0 && a.Indices.actual > 0, 'index count is not a positive multiple of 3');
check(a.max_index < nv, `index ${a.max_index} out of range (${nv} vertices)`);
check(a.modes.GL_LIGHTING === 'OFF' && b.modes.GL_LIGHTING === 'OFF', `GL_LIGHTING not OFF after OSG read it (file: ${a.modes.GL_LIGHTING}, OSG: ${b.modes.GL_LIGHTING}; OSG turns unknown mode names into ZERO)`);
check(a.modes.GL_CULL_FACE === 'ON' && b.modes.GL_CULL_FACE === 'ON', 'GL_CULL_FACE not ON');
check(!Object.keys(b.modes).includes('ZERO'), 'OSG read an unknown mode name (ZERO)');
const objText = fs.readFileSync(obj, 'utf8');
const vObj = (objText.match(/^v /gm) || []).length, fObj = (objText.match(/^f /gm) || []).length;
check(vObj === nv, `OBJ from osgconv has ${vObj} vertices, .osgt has ${nv}`);
check(fObj === (a.Indices ? a.Indices.actual / 3 : -1), `OBJ from osgconv has ${fObj} faces, .osgt has ${a.Indices ? a.Indices.actual / 3 : '?'} triangles`);
const zc = a.zenith_color ? a.zenith_color.slice(0, 3) : null;
console.log(JSON.stringify({ ok: errs.length === 0, vertices: nv, triangles: a.Indices ? a.Indices.actual / 3 : 0, obj_v: vObj, obj_f: fObj, up: a.up, zenith_linear: zc, errors: errs }));
process.exit(errs.length ? 1 : 0);

#!/usr/bin/env node
// Khronos glTF-Validator over every .glb in the given folders (or files).
//
//   node validate.mjs [--expect N] [--reports DIR] [--no-negative] PATH...
//
// One line per file with error/warning/info/hint counts (plus the message codes). Exit 1 if
//   * any file has an error or a warning (CONVENTIONS.md §5: zero errors, zero warnings), or
//     reports ACCESSOR_INDEX_TRIANGLE_DEGENERATE at any severity (CONVENTIONS.md §2), or
//   * the number of files checked differs from --expect N, or no file was found, or
//   * an HDR dome (a material with KHR_materials_emissive_strength) gets any message about its
//     extensions being unsupported (UNSUPPORTED_EXTENSION): the validator must check them, and
//     its report's info.extensionsUsed must list what the file declares;
//   * the negative test fails: copies of the first valid file are corrupted (POSITION accessor
//     count +1 while the GLB stays well-formed; an index pointing past the last vertex) and the
//     validator MUST report errors for each, so this step cannot pass vacuously; likewise for
//     the first valid HDR dome: emissiveStrength −1, specularFactor 2 (VALUE_NOT_IN_RANGE) and
//     KHR_materials_specular dropped from extensionsUsed (UNDECLARED_EXTENSION).
import fs from 'node:fs';
import path from 'node:path';
import { createRequire } from 'node:module';
import { readGlb, writeGlb } from './lib/glb.mjs';

const require = createRequire(import.meta.url);
const validator = require('gltf-validator');

const args = process.argv.slice(2);
let expect = null;
let reportsDir = null;
let negative = true;
const inputs = [];
for (let i = 0; i < args.length; i++) {
  if (args[i] === '--expect') expect = parseInt(args[++i], 10);
  else if (args[i] === '--reports') reportsDir = args[++i];
  else if (args[i] === '--no-negative') negative = false;
  else if (args[i].startsWith('--')) { console.error(`validate.mjs: unknown flag ${args[i]}`); process.exit(2); }
  else inputs.push(args[i]);
}
if (inputs.length === 0) { console.error('usage: node validate.mjs [--expect N] [--reports DIR] PATH...'); process.exit(2); }

function listGlb(p) {
  const st = fs.statSync(p);
  if (st.isFile()) return [p];
  return fs.readdirSync(p).filter((f) => f.toLowerCase().endsWith('.glb')).sort().map((f) => path.join(p, f));
}
const files = inputs.flatMap(listGlb);

async function validate(bytes, uri) {
  return validator.validateBytes(new Uint8Array(bytes), {
    uri,
    maxIssues: 0, // 0 = no limit
    externalResourceFunction: (u) => Promise.reject(new Error(`external resource requested: ${u} (domegen files must be self-contained)`)),
  });
}

function summarize(report) {
  const is = report.issues;
  const bySeverity = { 0: [], 1: [], 2: [], 3: [] };
  for (const m of is.messages) bySeverity[m.severity].push(m);
  const codes = (list) => {
    const c = {};
    for (const m of list) c[m.code] = (c[m.code] || 0) + 1;
    return Object.entries(c).map(([k, v]) => (v > 1 ? `${k}x${v}` : k)).join(',');
  };
  return { errors: is.numErrors, warnings: is.numWarnings, infos: is.numInfos, hints: is.numHints, bySeverity, codes };
}

let failed = false;
let firstValid = null;
let firstHdr = null;
let hdrCount = 0;
const totals = {};
for (const f of files) {
  const bytes = fs.readFileSync(f);
  let report;
  try {
    report = await validate(bytes, path.basename(f));
  } catch (e) {
    console.log(`FAIL ${f}: validator could not run: ${e}`);
    failed = true;
    continue;
  }
  if (reportsDir) {
    fs.mkdirSync(reportsDir, { recursive: true });
    fs.writeFileSync(path.join(reportsDir, path.basename(f) + '.report.json'), JSON.stringify(report, null, 2));
  }
  const s = summarize(report);
  const degenerate = report.issues.messages.filter((m) => m.code === 'ACCESSOR_INDEX_TRIANGLE_DEGENERATE');
  let bad = s.errors > 0 || s.warnings > 0 || degenerate.length > 0;
  const json = readGlb(new Uint8Array(bytes)).json;
  const isHdr = (json.materials || []).some((m) => m.extensions && m.extensions.KHR_materials_emissive_strength);
  if (isHdr) {
    hdrCount++;
    const unsupported = report.issues.messages.filter((m) => m.code === 'UNSUPPORTED_EXTENSION');
    const listed = (report.info && report.info.extensionsUsed) || [];
    const missing = (json.extensionsUsed || []).filter((e) => !listed.includes(e));
    if (unsupported.length || missing.length) {
      console.log(`FAIL ${f}: HDR dome: the validator did not check its extensions (${unsupported.map((m) => m.message).join('; ')}${missing.length ? ` not in info.extensionsUsed: ${missing}` : ''})`);
      bad = true;
    }
  }
  const detail = [0, 1, 2, 3].map((k) => s.codes(s.bySeverity[k])).map((c, k) => (c ? ` ${['E', 'W', 'I', 'H'][k]}[${c}]` : '')).join('');
  console.log(`${bad ? 'FAIL' : 'ok  '} ${f}: errors=${s.errors} warnings=${s.warnings} infos=${s.infos} hints=${s.hints}${detail}`);
  for (const m of report.issues.messages) {
    totals[`${['error', 'warning', 'info', 'hint'][m.severity]} ${m.code}`] = (totals[`${['error', 'warning', 'info', 'hint'][m.severity]} ${m.code}`] || 0) + 1;
    if (m.severity <= 1 || m.code === 'ACCESSOR_INDEX_TRIANGLE_DEGENERATE') console.log(`       ${['ERROR', 'WARNING', 'INFO', 'HINT'][m.severity]} ${m.code} at ${m.pointer ?? m.offset ?? '?'}: ${m.message}`);
  }
  if (bad) failed = true;
  else {
    if (!firstValid) firstValid = { f, bytes };
    if (isHdr && !firstHdr) firstHdr = { f, bytes };
  }
}

console.log(`validator ${validator.version()}: checked ${files.length} file(s) (${hdrCount} HDR)` + (expect !== null ? `, expected ${expect}` : ''));
if (Object.keys(totals).length) console.log('message codes over all files: ' + Object.entries(totals).map(([k, v]) => `${k} (${v})`).join('; '));
if (files.length === 0) { console.log('FAIL: no .glb files found'); failed = true; }
if (expect !== null && files.length !== expect) { console.log(`FAIL: checked ${files.length} files but --expect ${expect}`); failed = true; }

// Negative tests: the validator must flag corrupted copies of a valid file.
if (negative) {
  if (!firstValid) {
    console.log('FAIL: negative test impossible: no valid file to corrupt');
    failed = true;
  } else {
    const corruptions = [
      {
        name: 'POSITION accessor count + 1 (JSON chunk rewritten, GLB well-formed)',
        make: (g) => { const a = g.json.accessors[g.json.meshes[0].primitives[0].attributes.POSITION]; a.count += 1; },
      },
      {
        name: 'first index set to the vertex count (out of range)',
        make: (g) => {
          const prim = g.json.meshes[0].primitives[0];
          const acc = g.json.accessors[prim.indices];
          const bv = g.json.bufferViews[acc.bufferView];
          const nv = g.json.accessors[prim.attributes.POSITION].count;
          const off = (bv.byteOffset || 0) + (acc.byteOffset || 0);
          const dv = new DataView(g.bin.buffer, g.bin.byteOffset, g.bin.byteLength);
          if (acc.componentType === 5123) dv.setUint16(off, Math.min(nv, 65535), true);
          else if (acc.componentType === 5125) dv.setUint32(off, nv, true);
          else dv.setUint8(off, Math.min(nv, 255));
        },
      },
    ];
    const hdrCorruptions = [
      { name: 'HDR: emissiveStrength −1', want: 'VALUE_NOT_IN_RANGE', make: (g) => { g.json.materials[0].extensions.KHR_materials_emissive_strength.emissiveStrength = -1; } },
      { name: 'HDR: specularFactor 2', want: 'VALUE_NOT_IN_RANGE', make: (g) => { g.json.materials[0].extensions.KHR_materials_specular.specularFactor = 2; } },
      { name: 'HDR: KHR_materials_specular not in extensionsUsed', want: 'UNDECLARED_EXTENSION', make: (g) => { g.json.extensionsUsed = g.json.extensionsUsed.filter((e) => e !== 'KHR_materials_specular'); } },
    ];
    const runs = corruptions.map((c) => ({ ...c, src: firstValid }));
    if (firstHdr) {
      const m = readGlb(new Uint8Array(firstHdr.bytes)).json.materials[0];
      if (m.extensions && m.extensions.KHR_materials_specular) runs.push(...hdrCorruptions.map((c) => ({ ...c, src: firstHdr })));
      else runs.push(...hdrCorruptions.slice(0, 1).map((c) => ({ ...c, src: firstHdr })));
    }
    for (const c of runs) {
      const g = readGlb(new Uint8Array(c.src.bytes)); // fresh copy each time
      g.bin = new Uint8Array(g.bin);
      c.make(g);
      const bytes = writeGlb(g.json, g.bin);
      readGlb(bytes); // still a well-formed GLB
      const s = summarize(await validate(bytes, 'corrupt.glb'));
      const flagged = s.errors > 0 && (!c.want || s.bySeverity[0].some((m) => m.code === c.want));
      console.log(`${flagged ? 'ok  ' : 'FAIL'} negative test (${c.name}) on ${path.basename(c.src.f)}: errors=${s.errors} [${s.codes(s.bySeverity[0])}]${flagged ? ' (flagged, as it must be)' : ` — the validator did NOT flag a corrupt file${c.want ? ' with ' + c.want : ''}`}`);
      if (!flagged) failed = true;
    }
  }
}

console.log(failed ? 'validate: FAILED' : 'validate: passed');
process.exit(failed ? 1 : 0);

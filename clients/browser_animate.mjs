#!/usr/bin/env node
// Headless Chromium plays an animated dome (`domegen timelapse … --animate`, issue 17) and its
// pixels are held to the frame folder of the same run, rendered by the same page.
//
//   node browser_animate.mjs [--shots DIR] [--timeout SECONDS] --frames DIR FILE.glb [--frames DIR FILE.glb …]
//
// The page is browser_test.mjs's (clients/browser/: three.js, camera at the centre, 257×257,
// fov 60°, NoToneMapping, sRGB output, Chromium flags as there); window.domeSetTime(t) runs an
// AnimationMixer on the loaded file (LoopOnce, clampWhenFinished). Per file, with keyframes k and
// k + 1 the consecutive pair (k ≥ 1, so two targets are in play half-way) whose frames differ most:
//   * as it is: the file must render in a page of its own (three r187 cannot: its WebGLRenderer
//     defines USE_MORPHTARGETS only with morphAttributes.position, while morphcolor_vertex uses
//     the uniforms declared under it; that failure is named, and the comparisons below then run
//     with zero position morphs added after loading, the user-side workaround);
//   * keyframe: the animated file at t_{k+1} against frame k+1's file;
//   * half-way: the animated file at (t_k + t_{k+1}) / 2 against a dome whose COLOR_0 is the mean
//     of frames k and k+1 (frame k's file with its float COLOR_0 replaced, written beside the
//     screenshots). The animation blends the colours in linear light and the page sRGB-encodes
//     the blend, so the right reference is the encoded mean, not the mean of the two frames'
//     encoded pixels (sRGB is not linear: the two differ by several /255 at dawn; printed);
// each in two views (straight up, north at the top; toward keyframe k+1's sun azimuth 10° above
// the horizon): every pixel of the canvas screenshot within 3/255 per channel. Not vacuous: the
// two frames' own renders must differ by more than 3/255 somewhere, and the influences the page
// reports must be the one-hot / half-and-half weights.
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import http from 'node:http';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';
import { readGlb, readAccessor, writeGlb } from './lib/glb.mjs';
import { decodePng } from './lib/png.mjs';

const HERE = path.dirname(fileURLToPath(import.meta.url));
const W = 257, H = 257, FOV = 60, TOL = 3;
// three r187's WebGLRenderer defines USE_MORPHTARGETS only when geometry.morphAttributes.position
// exists (WebGLPrograms: morphTargets), yet morphcolor_vertex uses the uniforms declared under it.
const KNOWN_R187 = /'morphTargetBaseInfluence' : undeclared identifier/;
const THREE_REVISION = JSON.parse(fs.readFileSync(path.join(path.dirname(fileURLToPath(import.meta.url)), 'node_modules', 'three', 'package.json'), 'utf8')).version.split('.')[1];
const args = process.argv.slice(2);
let shots = path.resolve(HERE, '..', 'out', 'clients', 'animate', 'browser');
let timeoutS = 120;
let frames = null;
const jobs = [];
for (let i = 0; i < args.length; i++) {
  if (args[i] === '--shots') shots = path.resolve(args[++i]);
  else if (args[i] === '--timeout') timeoutS = Number(args[++i]);
  else if (args[i] === '--frames') frames = path.resolve(args[++i]);
  else if (args[i].startsWith('--')) { console.error(`browser_animate.mjs: unknown flag ${args[i]}`); process.exit(2); }
  else if (!frames) { console.error(`browser_animate.mjs: ${args[i]} has no --frames DIR before it`); process.exit(2); }
  else jobs.push({ file: path.resolve(args[i]), frames });
}
if (!jobs.length) { console.error('usage: node browser_animate.mjs [--shots DIR] --frames DIR FILE.glb …'); process.exit(2); }
const CHROMIUM = process.env.CHROMIUM || '/usr/bin/chromium';
const CHROMIUM_ARGS = ['--headless', '--no-sandbox', '--disable-gpu', '--disable-background-networking', '--disable-component-update', '--disable-sync', '--no-first-run', '--disable-quic',
  '--enable-unsafe-swiftshader', `--use-angle=${process.env.DOMEGEN_ANGLE || 'swiftshader'}`, '--force-color-profile=srgb'];

// ---------- static server (127.0.0.1, ephemeral port): the page, three, and /glb/N = served[N]
const served = [];
const ROOTS = {
  '/browser/': path.join(HERE, 'browser'),
  '/three/build/': path.join(HERE, 'node_modules', 'three', 'build'),
  '/three/examples/jsm/': path.join(HERE, 'node_modules', 'three', 'examples', 'jsm'),
};
const TYPES = { '.html': 'text/html; charset=utf-8', '.js': 'text/javascript; charset=utf-8', '.glb': 'model/gltf-binary' };
const server = http.createServer((req, res) => {
  const url = new URL(req.url, 'http://127.0.0.1');
  let file = null;
  if (url.pathname === '/favicon.ico') { res.writeHead(204); res.end(); return; }
  if (url.pathname === '/' || url.pathname === '/index.html') file = path.join(HERE, 'browser', 'index.html');
  else if (url.pathname.startsWith('/glb/')) file = served[parseInt(url.pathname.slice(5), 10)] ?? null;
  else for (const [prefix, root] of Object.entries(ROOTS)) {
    if (url.pathname.startsWith(prefix)) {
      const p = path.resolve(root, '.' + decodeURIComponent(url.pathname.slice(prefix.length - 1)));
      if (p.startsWith(root + path.sep)) file = p;
    }
  }
  if (!file || !fs.existsSync(file) || !fs.statSync(file).isFile()) { res.writeHead(404); res.end('not found'); return; }
  res.writeHead(200, { 'content-type': TYPES[path.extname(file)] || 'application/octet-stream', 'cache-control': 'no-store' });
  fs.createReadStream(file).pipe(res);
});
let context = null;
const hardTimer = setTimeout(async () => {
  console.log(`FAIL browser_animate: hard timeout after ${timeoutS} s`);
  try { if (context) await context.close(); } catch {}
  process.exit(1);
}, timeoutS * 1000);

function frameFile(dir, index) {
  const man = JSON.parse(fs.readFileSync(path.join(dir, 'manifest.json'), 'utf8'));
  const e = man.frames.find((f) => f.index === index);
  if (!e || !e.file) throw new Error(`frame ${index} has no file in ${dir}/manifest.json`);
  return path.join(dir, e.file);
}
const colorsOf = (g) => readAccessor(g, g.json.meshes[0].primitives[0].attributes.COLOR_0);
function maxDiff(a, b) { // two decoded PNGs, RGB channels
  let d = 0;
  for (let i = 0; i < a.data.length; i += 4) for (let k = 0; k < 3; k++) d = Math.max(d, Math.abs(a.data[i + k] - b.data[i + k]));
  return d;
}
function countOver(a, b, tol) {
  let n = 0;
  for (let i = 0; i < a.data.length; i += 4) if ([0, 1, 2].some((k) => Math.abs(a.data[i + k] - b.data[i + k]) > tol)) n++;
  return n;
}

let failed = false;
let checked = 0;
let printedInfo = false;
try {
  await new Promise((r) => server.listen(0, '127.0.0.1', r));
  const port = server.address().port;
  const userDataDir = fs.mkdtempSync(path.join(os.tmpdir(), 'domegen-chromium-'));
  context = await chromium.launchPersistentContext(userDataDir, { executablePath: CHROMIUM, headless: true, args: CHROMIUM_ARGS, viewport: { width: W + 20, height: H + 20 }, deviceScaleFactor: 1 });
  const pageErrors = [], consoleErrors = [];
  const openPage = async (quiet) => {
    const p = await context.newPage();
    p.setDefaultTimeout(60000);
    p.on('pageerror', (e) => (quiet ? consoleErrors : pageErrors).push(String(e)));
    p.on('console', (m) => {
      if (!(m.type() === 'error' || m.type() === 'warning') || /GPU stall due to ReadPixels/.test(m.text())) return;
      if (quiet) consoleErrors.push(m.text()); else console.log(`  [page ${m.type()}] ${m.text()}`);
    });
    await p.goto(`http://127.0.0.1:${port}/`);
    await p.waitForFunction(() => window.domeReady === true);
    return p;
  };
  const page = await openPage(false);
  fs.mkdirSync(shots, { recursive: true });

  const load = async (f, opts = {}, pg = page) => {
    served.push(f);
    const r = await pg.evaluate(([u, w, h, o]) => window.domeLoad(u, w, h, o).catch((e) => ({ error: String(e && e.stack || e) })), [`/glb/${served.length - 1}`, W, H, opts]);
    if (r.error) throw new Error(`page could not load ${f}: ${r.error}`);
    if (r.info && !printedInfo) { printedInfo = true; console.log(`WebGL: ${r.info.version} | ${r.info.renderer} | three r${r.info.three}`); }
    return r;
  };
  const render = async (views, stem) => {
    const out = [];
    for (const v of views) {
      await page.evaluate((view) => window.domeView(view), { ...v, fov: FOV, near: 5, far: 2000, samples: [[(W - 1) / 2, (H - 1) / 2]] });
      const shot = await page.locator('canvas').screenshot();
      fs.writeFileSync(path.join(shots, `${stem}-${v.name}.png`), shot);
      const png = decodePng(shot);
      if (png.width !== W || png.height !== H) throw new Error(`screenshot ${png.width}x${png.height}, not ${W}x${H}`);
      out.push(png);
    }
    return out;
  };

  for (const { file, frames: dir } of jobs) {
    const errs = [], notes = [];
    const g = readGlb(fs.readFileSync(file));
    const keys = g.json.meshes[0].extras.animation.keyframes;
    if (keys.length < 3) throw new Error(`${file}: ${keys.length} keyframes; the check needs 3 or more`);
    const fg = keys.map((k) => readGlb(fs.readFileSync(frameFile(dir, k.frame))));
    const cols = fg.map(colorsOf);
    // The pair (k, k+1), k ≥ 1, whose COLOR_0 differ most.
    let k = 1, best = -1;
    for (let j = 1; j + 1 < keys.length; j++) {
      let d = 0;
      cols[j].forEach((c, i) => { for (let ch = 0; ch < 3; ch++) d = Math.max(d, Math.abs(c[ch] - cols[j + 1][i][ch])); });
      if (d > best) { best = d; k = j; }
    }
    const stem = path.basename(path.dirname(file)) + '_' + path.basename(file, '.glb');
    // The mean dome: frame k's file, COLOR_0 (float VEC3) = (C_k + C_{k+1}) / 2.
    const mg = readGlb(fs.readFileSync(frameFile(dir, keys[k].frame)));
    mg.bin = new Uint8Array(mg.bin);
    const ca = mg.json.accessors[mg.json.meshes[0].primitives[0].attributes.COLOR_0];
    if (ca.componentType !== 5126 || ca.type !== 'VEC3') throw new Error(`frame COLOR_0 is ${ca.componentType} ${ca.type}, the mean dome needs float VEC3`);
    const bv = mg.json.bufferViews[ca.bufferView], stride = bv.byteStride || 12, off = (bv.byteOffset || 0) + (ca.byteOffset || 0);
    const dv = new DataView(mg.bin.buffer, mg.bin.byteOffset, mg.bin.byteLength);
    cols[k].forEach((c, i) => { for (let ch = 0; ch < 3; ch++) dv.setFloat32(off + i * stride + 4 * ch, (c[ch] + cols[k + 1][i][ch]) / 2, true); });
    const meanFile = path.join(shots, `${stem}-mean-${k}-${k + 1}.glb`);
    fs.writeFileSync(meanFile, writeGlb(mg.json, mg.bin));

    const az = (keys[k + 1].sun_azimuth_deg * Math.PI) / 180, e = (10 * Math.PI) / 180;
    const views = [
      { name: 'zenith', up: [0, 0, -1], target: [0, 1, 0] },
      { name: 'horizon', up: [0, 1, 0], target: [Math.sin(az) * Math.cos(e), Math.sin(e), -Math.cos(az) * Math.cos(e)] },
    ];
    const tKey = keys[k + 1].time_s, tMid = (keys[k].time_s + keys[k + 1].time_s) / 2;
    // As it is: does three render the file? (A page of its own: a failed shader compile leaves
    // the renderer's caches behind.) three r187 does not (colour-only morphs, see the header).
    consoleErrors.length = 0;
    const probe = await openPage(true);
    let stockRenders = false;
    try {
      await load(file, {}, probe);
      await probe.evaluate((t) => window.domeSetTime(t), tKey);
      await probe.evaluate((view) => window.domeView(view), { ...views[0], fov: FOV, near: 5, far: 2000, samples: [[(W - 1) / 2, (H - 1) / 2]] });
      stockRenders = consoleErrors.length === 0;
    } catch (e) { consoleErrors.push(String(e).split('\n')[0]); }
    await probe.close();
    const known = consoleErrors.some((m) => KNOWN_R187.test(m));
    if (!stockRenders) {
      errs.push(known ? `KNOWN three r${THREE_REVISION} limitation: its WebGLRenderer does not compile COLOR_0-only morph targets ('morphTargetBaseInfluence' : undeclared identifier: USE_MORPHTARGETS needs morphAttributes.position); the file renders only with zero position morphs added (compared below)`
        : `three cannot render the file as it is: ${consoleErrors.slice(0, 2).join(' | ').slice(0, 300)}`);
    }
    const loaded = await load(file, { zeroPositionMorphs: !stockRenders });
    if (!stockRenders && loaded.patched !== keys.length - 1) errs.push(`the workaround patched ${loaded.patched} morph targets, expected ${keys.length - 1}`);
    notes.push(stockRenders ? 'renders as it is' : `as it is: shader error (known); with zero position morphs on ${loaded.patched} targets`);
    const sKey = await page.evaluate((t) => window.domeSetTime(t), tKey);
    const animKey = await render(views, `${stem}-t${tKey}`);
    const sMid = await page.evaluate((t) => window.domeSetTime(t), tMid);
    const animMid = await render(views, `${stem}-t${tMid}`);
    await load(frameFile(dir, keys[k].frame));
    const frameA = await render(views, `${stem}-frame${keys[k].frame}`);
    await load(frameFile(dir, keys[k + 1].frame));
    const frameB = await render(views, `${stem}-frame${keys[k + 1].frame}`);
    await load(meanFile);
    const meanDome = await render(views, `${stem}-mean`);

    const oneHot = sKey.influences.every((w, i) => w === (i === k ? 1 : 0));
    const half = sMid.influences.every((w, i) => (i === k - 1 || i === k ? Math.abs(w - 0.5) <= 1e-6 : w === 0));
    if (!oneHot) errs.push(`t = ${tKey}: influences ${sKey.influences.map((w) => +w.toFixed(4))} are not one-hot on target ${k}`);
    if (!half) errs.push(`t = ${tMid}: influences ${sMid.influences.map((w) => +w.toFixed(4))} are not ½ on targets ${k - 1}, ${k}`);
    views.forEach((v, i) => {
      const dKey = maxDiff(animKey[i], frameB[i]), dMid = maxDiff(animMid[i], meanDome[i]), dFrames = maxDiff(frameA[i], frameB[i]);
      // The mean of the two frames' encoded pixels, against the encoded mean (information).
      const avg = { data: frameA[i].data.map((x, j) => Math.round((x + frameB[i].data[j]) / 2)) };
      const dAvg = maxDiff(avg, meanDome[i]);
      if (dKey > TOL) errs.push(`${v.name}: at t = ${tKey} s (keyframe ${k + 1}) ${countOver(animKey[i], frameB[i], TOL)} pixels differ from frame ${keys[k + 1].frame} by more than ${TOL} (max ${dKey})`);
      if (dMid > TOL) errs.push(`${v.name}: at t = ${tMid} s (half-way) ${countOver(animMid[i], meanDome[i], TOL)} pixels differ from the mean dome by more than ${TOL} (max ${dMid})`);
      if (dFrames <= TOL) errs.push(`${v.name}: frames ${keys[k].frame} and ${keys[k + 1].frame} render within ${dFrames}/255 of each other: the comparison cannot tell them apart`);
      notes.push(`${v.name}: keyframe max|Δ| ${dKey}, half-way ${dMid} (frames differ by ${dFrames}; mean of their pixels vs the mean dome ${dAvg})`);
    });
    if (pageErrors.length) errs.push(`page errors: ${pageErrors.splice(0).join(' | ')}`);
    console.log(`${errs.length ? 'FAIL' : 'ok  '} ${file} (keyframes ${k}–${k + 1}: ${keys[k].time_local} – ${keys[k + 1].time_local}, t ${tKey} s and ${tMid} s; ${notes.join('; ')})`);
    for (const x of errs) console.log(`       ${x}`);
    if (errs.length) failed = true;
    checked++;
  }
  fs.rmSync(userDataDir, { recursive: true, force: true });
} catch (e) {
  const msg = String(e && e.stack || e);
  console.log(`FAIL browser_animate: ${/WebGL/i.test(msg) ? 'WebGL IS UNAVAILABLE in headless Chromium: ' : ''}${msg.split('\n').slice(0, 4).join(' | ')}`);
  failed = true;
} finally {
  try { if (context) await context.close(); } catch {}
  server.close();
  clearTimeout(hardTimer);
}
console.log(`browser_animate: ${checked} of ${jobs.length} file(s) rendered and compared (screenshots in ${shots})` + (failed ? ' — FAILED' : ' — passed'));
process.exit(failed || checked !== jobs.length ? 1 : 0);

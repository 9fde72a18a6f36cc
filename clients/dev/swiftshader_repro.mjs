#!/usr/bin/env node
// Reproduces, with raw WebGL2 (no three.js), the SwiftShader problem that makes
// browser_test.mjs skip very coarse domes: one triangle with a red vertex at the zenith
// (0,500,0) and green/blue vertices on the horizon (y = 0, i.e. on the plane of a camera at
// the origin looking straight up, clip w = 0). A correct rasterizer shades a gradient; Debian's
// Chromium 156 with SwiftShader fills the whole triangle with the zenith vertex's red.
//   node clients/dev/swiftshader_repro.mjs   → prints {"distinct": N, ...}; N = 1 shows the bug
import { chromium } from 'playwright-core';
import fs from 'node:fs';
const dir = fs.mkdtempSync('/tmp/domegen-swiftshader-');
const ctx = await chromium.launchPersistentContext(dir, { executablePath: '/usr/bin/chromium', headless: true, args: ['--headless','--no-sandbox','--disable-gpu','--disable-background-networking','--disable-component-update','--disable-sync','--no-first-run','--disable-quic'] });
const page = ctx.pages()[0];
await page.setContent('<canvas id=c width=257 height=257></canvas>');
const res = await page.evaluate(() => {
  const gl = document.getElementById('c').getContext('webgl2', { antialias: false, preserveDrawingBuffer: true });
  const vs = `#version 300 es
  in vec3 p; in vec3 col; uniform mat4 mvp; out vec3 vc; void main(){ vc = col; gl_Position = mvp * vec4(p,1.0); }`;
  const fs = `#version 300 es
  precision highp float; in vec3 vc; out vec4 o; void main(){ o = vec4(vc,1.0); }`;
  const sh = (t, s) => { const x = gl.createShader(t); gl.shaderSource(x, s); gl.compileShader(x); return x; };
  const prog = gl.createProgram(); gl.attachShader(prog, sh(gl.VERTEX_SHADER, vs)); gl.attachShader(prog, sh(gl.FRAGMENT_SHADER, fs)); gl.linkProgram(prog); gl.useProgram(prog);
  const P = new Float32Array([0,500,0, 0,0,-500, 433.0127,0,250]);
  const C = new Float32Array([1,0,0, 0,1,0, 0,0,1]);
  const buf = (data, name) => { const b = gl.createBuffer(); gl.bindBuffer(gl.ARRAY_BUFFER, b); gl.bufferData(gl.ARRAY_BUFFER, data, gl.STATIC_DRAW); const l = gl.getAttribLocation(prog, name); gl.enableVertexAttribArray(l); gl.vertexAttribPointer(l, 3, gl.FLOAT, false, 0, 0); };
  buf(P, 'p'); buf(C, 'col');
  // camera at origin looking +Y, up -Z; fov 60, near 5, far 2000. view: world->camera: x->x, y-> -z_cam, z -> y_cam? camera looks along -Zc = +Y world, camera up +Yc = -Z world.
  // so Xc = Xw, Yc = -Zw, Zc = -Yw
  const f = 1/Math.tan(Math.PI/6), n = 5, fa = 2000;
  const proj = [f,0,0,0, 0,f,0,0, 0,0,(fa+n)/(n-fa),-1, 0,0,2*fa*n/(n-fa),0];
  const view = [1,0,0,0, 0,0,-1,0, 0,-1,0,0, 0,0,0,1]; // column-major: columns are images of world axes
  const mul = (a, b) => { const r = new Array(16).fill(0); for (let i=0;i<4;i++) for (let j=0;j<4;j++) for (let k=0;k<4;k++) r[j*4+i] += a[k*4+i]*b[j*4+k]; return r; };
  gl.uniformMatrix4fv(gl.getUniformLocation(prog, 'mvp'), false, new Float32Array(mul(proj, view)));
  gl.clearColor(1,0,1,1); gl.clear(gl.COLOR_BUFFER_BIT); gl.disable(gl.CULL_FACE);
  gl.drawArrays(gl.TRIANGLES, 0, 3);
  const px = new Uint8Array(257*257*4); gl.readPixels(0,0,257,257,gl.RGBA,gl.UNSIGNED_BYTE,px);
  let covered = 0, bad = 0, worst = 0, ex = null;
  for (let i = 0; i < 257*257; i++) { const r=px[i*4],g=px[i*4+1],b=px[i*4+2]; if (r===255&&g===0&&b===255) continue; covered++; const s=r+g+b; const d=Math.abs(s-255); if (d>3) { bad++; if (d>worst){worst=d; ex=[i%257, Math.floor(i/257), r,g,b];} } }
  const dbg = gl.getExtension('WEBGL_debug_renderer_info');
  const distinct = new Set(); for (let i=0;i<257*257;i++){const r=px[i*4],g=px[i*4+1],b=px[i*4+2]; if(!(r===255&&g===0&&b===255)) distinct.add(r+","+g+","+b);} return { distinct: distinct.size, first: [...distinct].slice(0,3), covered, bad, worst, ex, centre: Array.from(px.slice((128*257+128)*4, (128*257+128)*4+3)), renderer: gl.getParameter(dbg.UNMASKED_RENDERER_WEBGL) };
});
console.log(JSON.stringify(res));
await ctx.close();
fs.rmSync(dir, { recursive: true, force: true });

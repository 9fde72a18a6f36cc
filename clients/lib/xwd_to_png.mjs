#!/usr/bin/env node
// Converts an X window dump (xwd -root, TrueColor ZPixmap, 24/32 bpp) to PNG and prints the
// 8-bit RGB at the requested pixels, so the OSG check needs no ImageMagick.
//   node xwd_to_png.mjs IN.xwd OUT.png [X,Y ...]   → prints "X,Y R G B" per point
import fs from 'node:fs';
import { encodePngRgb8 } from './png.mjs';

const [inp, out, ...pts] = process.argv.slice(2);
const b = fs.readFileSync(inp);
const h = (i) => b.readUInt32BE(i * 4);
const headerSize = h(0), version = h(1), format = h(2), width = h(4), height = h(5);
const byteOrder = h(7), bpp = h(11), bpl = h(12), rmask = h(14), gmask = h(15), bmask = h(16), ncolors = h(19);
if (version !== 7 || format !== 2 || (bpp !== 32 && bpp !== 24)) throw new Error(`unsupported xwd: version ${version} format ${format} bpp ${bpp}`);
const data = headerSize + ncolors * 12;
const shift = (m) => { let s = 0; while (m && !(m & 1)) { m >>>= 1; s++; } return s; };
const [rs, gs, bs] = [rmask, gmask, bmask].map(shift);
const rgb = new Uint8Array(width * height * 3);
for (let y = 0; y < height; y++) for (let x = 0; x < width; x++) {
  const o = data + y * bpl + x * (bpp / 8);
  let p = 0;
  for (let k = 0; k < bpp / 8; k++) p |= b[o + k] << (8 * (byteOrder === 0 ? k : bpp / 8 - 1 - k));
  p >>>= 0;
  rgb.set([(p & rmask) >>> rs, (p & gmask) >>> gs, (p & bmask) >>> bs], (y * width + x) * 3);
}
fs.writeFileSync(out, encodePngRgb8(width, height, rgb));
for (const pt of pts) {
  const [x, y] = pt.split(',').map(Number);
  const o = (y * width + x) * 3;
  console.log(`${x},${y} ${rgb[o]} ${rgb[o + 1]} ${rgb[o + 2]}`);
}

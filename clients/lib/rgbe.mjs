// Radiance RGBE (.hdr) codec, independent of three.js: the raw 4-byte pixels, so the checks can
// say exactly how each client decodes them. Reads the flat and the "new" run-length encoded
// scanline formats (what every current writer produces) with the standard "-Y H +X W"
// orientation (top row first); writes the flat format (for the mock generator).

/** Parse a .hdr file. Returns { width, height, header: [lines], rgbe: Uint8Array(W*H*4), top row first }. */
export function decodeRgbe(bytes) {
  const u8 = bytes instanceof Uint8Array ? bytes : new Uint8Array(bytes);
  let off = 0;
  const line = () => {
    const s = off;
    while (off < u8.length && u8[off] !== 0x0a) off++;
    if (off >= u8.length) throw new Error('RGBE: truncated header');
    return new TextDecoder('latin1').decode(u8.subarray(s, off++));
  };
  const header = [line()];
  if (!/^#\?(RADIANCE|RGBE)/.test(header[0])) throw new Error(`RGBE: bad magic ${JSON.stringify(header[0])}`);
  for (;;) {
    const l = line();
    if (l === '') break;
    header.push(l);
  }
  const fmt = header.find((l) => l.startsWith('FORMAT='));
  if (fmt && fmt !== 'FORMAT=32-bit_rle_rgbe') throw new Error(`RGBE: unsupported ${fmt}`);
  const res = line();
  const m = /^-Y (\d+) \+X (\d+)$/.exec(res.trim());
  if (!m) throw new Error(`RGBE: unsupported resolution line ${JSON.stringify(res)} (only -Y H +X W)`);
  const height = +m[1], width = +m[2];
  const out = new Uint8Array(width * height * 4);
  for (let y = 0; y < height; y++) {
    const row = out.subarray(y * width * 4, (y + 1) * width * 4);
    if (width >= 8 && width <= 0x7fff && u8[off] === 2 && u8[off + 1] === 2 && !(u8[off + 2] & 0x80)) {
      const w = (u8[off + 2] << 8) | u8[off + 3];
      if (w !== width) throw new Error(`RGBE: scanline ${y} width ${w} != ${width}`);
      off += 4;
      for (let c = 0; c < 4; c++) {
        let x = 0;
        while (x < width) {
          let n = u8[off++];
          if (n > 128) {
            n -= 128;
            const v = u8[off++];
            if (x + n > width) throw new Error(`RGBE: run overflows scanline ${y}`);
            for (let k = 0; k < n; k++) row[(x++) * 4 + c] = v;
          } else {
            if (n === 0 || x + n > width) throw new Error(`RGBE: bad literal count at scanline ${y}`);
            for (let k = 0; k < n; k++) row[(x++) * 4 + c] = u8[off++];
          }
        }
      }
    } else {
      if (off + width * 4 > u8.length) throw new Error(`RGBE: truncated at scanline ${y}`);
      row.set(u8.subarray(off, off + width * 4));
      off += width * 4;
    }
  }
  if (off !== u8.length) throw new Error(`RGBE: ${u8.length - off} trailing bytes`);
  return { width, height, header, rgbe: out };
}

/** three.js HDRLoader's decoding (r187 RGBEByteToRGBFloat): byte × 2^(e−128) / 255. */
export function rgbeThree(r, g, b, e) {
  if (e === 0) return [0, 0, 0]; // three computes 0 × 2^-128/255 = 0 for zero mantissas
  const s = Math.pow(2, e - 128) / 255;
  return [r * s, g * s, b * s];
}

/** Radiance's own decoding (Ward's colour.c, also Blender's imbuf): (byte + 0.5) × 2^(e−136); e = 0 is black. */
export function rgbeRadiance(r, g, b, e) {
  if (e === 0) return [0, 0, 0];
  const s = Math.pow(2, e - 136);
  return [(r + 0.5) * s, (g + 0.5) * s, (b + 0.5) * s];
}

/** Flat (uncompressed) .hdr from linear RGB floats (row-major, top row first), Ward's float2rgbe. */
export function encodeRgbeFlat(width, height, rgb) {
  const head = new TextEncoder().encode(`#?RADIANCE\n# domegen client mock\nFORMAT=32-bit_rle_rgbe\n\n-Y ${height} +X ${width}\n`);
  const out = new Uint8Array(head.length + width * height * 4);
  out.set(head, 0);
  for (let i = 0; i < width * height; i++) {
    const [r, g, b] = [rgb[i * 3], rgb[i * 3 + 1], rgb[i * 3 + 2]].map((v) => Math.max(0, v));
    const v = Math.max(r, g, b);
    const o = head.length + i * 4;
    if (v < 1e-32) continue; // 0,0,0,0
    const e = Math.floor(Math.log2(v)) + 1; // v = f·2^e, f in [0.5, 1)
    const s = Math.pow(2, 8 - e);
    out[o] = Math.min(255, Math.floor(r * s));
    out[o + 1] = Math.min(255, Math.floor(g * s));
    out[o + 2] = Math.min(255, Math.floor(b * s));
    out[o + 3] = e + 128;
  }
  return out;
}

// Tiny PNG codec on node:zlib: enough to decode the texture domegen embeds (8- or 16-bit,
// grey/RGB/RGBA, non-interlaced) and to encode the mock fixtures' textures.
import zlib from 'node:zlib';

const SIG = [137, 80, 78, 71, 13, 10, 26, 10];

let CRC_TABLE = null;
function crc32(buf) {
  if (!CRC_TABLE) {
    CRC_TABLE = new Uint32Array(256);
    for (let n = 0; n < 256; n++) {
      let c = n;
      for (let k = 0; k < 8; k++) c = c & 1 ? 0xedb88320 ^ (c >>> 1) : c >>> 1;
      CRC_TABLE[n] = c >>> 0;
    }
  }
  let c = 0xffffffff;
  for (let i = 0; i < buf.length; i++) c = CRC_TABLE[(c ^ buf[i]) & 0xff] ^ (c >>> 8);
  return (c ^ 0xffffffff) >>> 0;
}

/**
 * Decode a PNG. Returns { width, height, channels, bitDepth, colorType, srgbChunk, gamma,
 * data } where data is a Uint8Array of width*height*4 RGBA8 (16-bit samples are reduced to
 * their high byte). Throws on anything it cannot decode (interlaced, palette, bad CRC).
 */
export function decodePng(bytes) {
  const u8 = bytes instanceof Uint8Array ? bytes : new Uint8Array(bytes);
  for (let i = 0; i < 8; i++) if (u8[i] !== SIG[i]) throw new Error('not a PNG (bad signature)');
  const dv = new DataView(u8.buffer, u8.byteOffset, u8.byteLength);
  let off = 8;
  let ihdr = null;
  const idat = [];
  let srgbChunk = false;
  let gamma = null;
  let iccp = false;
  while (off < u8.length) {
    const len = dv.getUint32(off);
    const type = String.fromCharCode(...u8.subarray(off + 4, off + 8));
    const data = u8.subarray(off + 8, off + 8 + len);
    const crc = dv.getUint32(off + 8 + len);
    if (crc32(u8.subarray(off + 4, off + 8 + len)) !== crc) throw new Error(`PNG chunk ${type}: bad CRC`);
    if (type === 'IHDR') {
      const d = new DataView(data.buffer, data.byteOffset, data.byteLength);
      ihdr = { width: d.getUint32(0), height: d.getUint32(4), bitDepth: data[8], colorType: data[9], interlace: data[12] };
    } else if (type === 'IDAT') idat.push(data);
    else if (type === 'sRGB') srgbChunk = true;
    else if (type === 'gAMA') gamma = new DataView(data.buffer, data.byteOffset).getUint32(0) / 100000;
    else if (type === 'iCCP') iccp = true;
    else if (type === 'IEND') break;
    off += 12 + len;
  }
  if (!ihdr) throw new Error('PNG without IHDR');
  const { width, height, bitDepth, colorType, interlace } = ihdr;
  if (interlace) throw new Error('interlaced PNG not supported');
  const channels = { 0: 1, 2: 3, 4: 2, 6: 4 }[colorType];
  if (!channels) throw new Error(`PNG colour type ${colorType} not supported`);
  if (bitDepth !== 8 && bitDepth !== 16) throw new Error(`PNG bit depth ${bitDepth} not supported`);
  const bpp = (channels * bitDepth) / 8;
  const stride = width * bpp;
  const raw = zlib.inflateSync(Buffer.concat(idat.map((b) => Buffer.from(b))));
  if (raw.length < height * (stride + 1)) throw new Error('PNG image data too short');
  const px = new Uint8Array(height * stride);
  for (let y = 0; y < height; y++) {
    const f = raw[y * (stride + 1)];
    const src = raw.subarray(y * (stride + 1) + 1, (y + 1) * (stride + 1));
    const o = y * stride;
    for (let x = 0; x < stride; x++) {
      const a = x >= bpp ? px[o + x - bpp] : 0;
      const b = y > 0 ? px[o - stride + x] : 0;
      const c = x >= bpp && y > 0 ? px[o - stride + x - bpp] : 0;
      let v = src[x];
      if (f === 1) v += a;
      else if (f === 2) v += b;
      else if (f === 3) v += (a + b) >> 1;
      else if (f === 4) {
        const p = a + b - c, pa = Math.abs(p - a), pb = Math.abs(p - b), pc = Math.abs(p - c);
        v += pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
      } else if (f !== 0) throw new Error(`PNG filter ${f} invalid`);
      px[o + x] = v & 0xff;
    }
  }
  const data = new Uint8Array(width * height * 4);
  const step = bitDepth / 8;
  for (let i = 0; i < width * height; i++) {
    const s = (k) => px[i * bpp + k * step]; // high byte for 16-bit
    if (channels === 1) data.set([s(0), s(0), s(0), 255], i * 4);
    else if (channels === 2) data.set([s(0), s(0), s(0), s(1)], i * 4);
    else if (channels === 3) data.set([s(0), s(1), s(2), 255], i * 4);
    else data.set([s(0), s(1), s(2), s(3)], i * 4);
  }
  return { width, height, channels, bitDepth, colorType, srgbChunk, gamma, iccp, data };
}

/** Encode RGB8 pixels (Uint8Array width*height*3) as a PNG with an sRGB chunk. */
export function encodePngRgb8(width, height, rgb) {
  const chunk = (type, data) => {
    const b = Buffer.alloc(12 + data.length);
    b.writeUInt32BE(data.length, 0);
    b.write(type, 4, 'latin1');
    Buffer.from(data).copy(b, 8);
    b.writeUInt32BE(crc32(b.subarray(4, 8 + data.length)), 8 + data.length);
    return b;
  };
  const ihdr = Buffer.alloc(13);
  ihdr.writeUInt32BE(width, 0);
  ihdr.writeUInt32BE(height, 4);
  ihdr[8] = 8; ihdr[9] = 2; ihdr[10] = 0; ihdr[11] = 0; ihdr[12] = 0;
  const raw = Buffer.alloc(height * (width * 3 + 1));
  for (let y = 0; y < height; y++) {
    raw[y * (width * 3 + 1)] = 0;
    Buffer.from(rgb.buffer, rgb.byteOffset + y * width * 3, width * 3).copy(raw, y * (width * 3 + 1) + 1);
  }
  return new Uint8Array(Buffer.concat([Buffer.from(SIG), chunk('IHDR', ihdr), chunk('sRGB', Buffer.from([0])), chunk('IDAT', zlib.deflateSync(raw)), chunk('IEND', Buffer.alloc(0))]));
}

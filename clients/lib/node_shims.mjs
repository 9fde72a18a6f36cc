// Just enough of a browser for three.js's GLTFLoader under Node (no DOM).
//
// GLTFLoader picks TextureLoader when createImageBitmap is undefined (as in Node); TextureLoader
// uses ImageLoader, which calls document.createElementNS('…', 'img') and sets .src to a blob:
// URL made from the embedded PNG's bufferView. The fake <img> below resolves that blob URL
// (node:buffer resolveObjectURL), really decodes the PNG with lib/png.mjs and fires 'load', so
// the texture three builds carries the actual decoded pixels ({width, height, data}).
import { resolveObjectURL } from 'node:buffer';
import { decodePng } from './png.mjs';

class FakeImage extends EventTarget {
  constructor() {
    super();
    this.width = 0;
    this.height = 0;
    this.complete = false;
    this.data = null;
    this.png = null;
    this._src = '';
  }
  get src() { return this._src; }
  set src(url) {
    this._src = url;
    (async () => {
      let bytes;
      if (url.startsWith('blob:')) {
        const blob = resolveObjectURL(url);
        if (!blob) throw new Error(`blob URL not found: ${url}`);
        bytes = new Uint8Array(await blob.arrayBuffer());
      } else if (url.startsWith('data:')) {
        bytes = new Uint8Array(Buffer.from(url.slice(url.indexOf(',') + 1), 'base64'));
      } else {
        throw new Error(`fake <img> only loads blob:/data: URLs (file must be self-contained): ${url}`);
      }
      const png = decodePng(bytes);
      this.png = png;
      this.width = png.width;
      this.height = png.height;
      this.data = png.data;
      this.complete = true;
      this.dispatchEvent(new Event('load'));
    })().catch((e) => {
      this.error = e;
      this.dispatchEvent(new Event('error'));
    });
  }
}

export function installShims() {
  if (typeof globalThis.self === 'undefined') globalThis.self = globalThis;
  globalThis.document = {
    createElementNS(_ns, name) {
      if (name === 'img') return new FakeImage();
      if (name === 'canvas') throw new Error('no <canvas> under Node');
      throw new Error(`no <${name}> under Node`);
    },
  };
  return { FakeImage };
}

// The dome viewer the browser test drives: three.js, camera at the dome centre, no tone
// mapping, sRGB output. window.domeLoad(url) loads a .glb; window.domeView(view) renders one
// view and returns the RGBA bytes at the requested pixels and the world ray of each pixel;
// window.domeSetTime(t) plays an animated dome's first clip to t seconds (browser_animate.mjs).
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';

const BACKGROUND = [255, 0, 255]; // sentinel: any pixel not covered by the dome shows magenta

let renderer, scene, camera, size, current = null, mixer = null, action = null;

function init(w, h) {
  const canvas = document.createElement('canvas');
  canvas.width = w; canvas.height = h;
  document.body.appendChild(canvas);
  const gl = canvas.getContext('webgl2', { antialias: false, preserveDrawingBuffer: true, alpha: false });
  if (!gl) throw new Error('WebGL2 unavailable in this browser (no context)');
  renderer = new THREE.WebGLRenderer({ canvas, context: gl, antialias: false, preserveDrawingBuffer: true });
  renderer.setPixelRatio(1);
  renderer.setSize(w, h, false);
  renderer.outputColorSpace = THREE.SRGBColorSpace;
  renderer.toneMapping = THREE.NoToneMapping;
  scene = new THREE.Scene();
  scene.background = new THREE.Color().setRGB(...BACKGROUND.map((c) => c / 255), THREE.SRGBColorSpace);
  size = [w, h];
  const dbg = gl.getExtension('WEBGL_debug_renderer_info');
  return {
    version: gl.getParameter(gl.VERSION),
    renderer: dbg ? gl.getParameter(dbg.UNMASKED_RENDERER_WEBGL) : gl.getParameter(gl.RENDERER),
    vendor: dbg ? gl.getParameter(dbg.UNMASKED_VENDOR_WEBGL) : gl.getParameter(gl.VENDOR),
    three: THREE.REVISION,
  };
}

// opts.zeroPositionMorphs (browser_animate.mjs): give colour-only morph targets zero position
// morphs before the first render, the workaround for three r187's WebGLRenderer, which compiles
// the morph uniforms only when geometry.morphAttributes.position exists (see clients/README.md).
window.domeLoad = async function (url, w, h, opts = {}) {
  const info = renderer ? null : init(w, h);
  for (const o of [...scene.children]) scene.remove(o);
  const gltf = await new GLTFLoader().loadAsync(url);
  scene.add(gltf.scene);
  current = gltf; mixer = null; action = null;
  let patched = 0;
  if (opts.zeroPositionMorphs) {
    gltf.scene.traverse((o) => {
      const g = o.isMesh ? o.geometry : null;
      if (g && g.morphAttributes.color && !g.morphAttributes.position) {
        const zero = new THREE.Float32BufferAttribute(new Float32Array(g.attributes.position.count * 3), 3);
        g.morphAttributes.position = g.morphAttributes.color.map(() => zero);
        patched += g.morphAttributes.color.length;
      }
    });
  }
  // The dome: the only mesh, or the one named sky_dome beside a sun_disc (--sun-disc).
  let mesh = null;
  gltf.scene.traverse((o) => { if (o.isMesh && (!mesh || o.name === 'sky_dome')) mesh = o; });
  const meshes = [], lights = [];
  gltf.scene.traverse((o) => { if (o.isMesh) meshes.push(o.name); if (o.isLight) lights.push(o.type); });
  const m = mesh.material;
  return {
    info,
    material: {
      type: m.type, vertexColors: m.vertexColors, hasMap: !!m.map, mapColorSpace: m.map ? m.map.colorSpace : null, side: m.side, hasColorAttr: !!mesh.geometry.attributes.color,
      color: m.color.toArray(), hasEmissiveMap: !!m.emissiveMap, emissiveIntensity: m.emissiveIntensity ?? null, specularIntensity: m.specularIntensity ?? null,
    },
    toneMapping: renderer.toneMapping === THREE.NoToneMapping ? 'NoToneMapping' : renderer.toneMapping,
    background: BACKGROUND,
    meshes, lights, patched,
  };
};

window.domeView = function (view) {
  const [w, h] = size;
  camera = new THREE.PerspectiveCamera(view.fov, w / h, view.near, view.far);
  camera.position.set(0, 0, 0);
  camera.up.set(...view.up);
  camera.lookAt(new THREE.Vector3(...view.target));
  camera.updateMatrixWorld(true);
  renderer.render(scene, camera);
  const gl = renderer.getContext();
  const buf = new Uint8Array(w * h * 4);
  gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, buf);
  const out = [];
  for (const [px, py] of view.samples) {
    // px, py: image coordinates, origin top-left; GL rows start at the bottom.
    const o = ((h - 1 - py) * w + px) * 4;
    const ndc = new THREE.Vector3(((px + 0.5) / w) * 2 - 1, 1 - ((py + 0.5) / h) * 2, 0.5);
    const d = ndc.unproject(camera).sub(camera.position).normalize();
    out.push({ px, py, rgba: [buf[o], buf[o + 1], buf[o + 2], buf[o + 3]], dir: [d.x, d.y, d.z] });
  }
  return out;
};

// An animated dome (timelapse --animate): an AnimationMixer on the loaded scene plays its first
// clip to t seconds (LoopOnce + clampWhenFinished, so the clip's end shows the last keyframe).
window.domeSetTime = function (t) {
  if (!current || !current.animations.length) throw new Error('the loaded file has no animation');
  if (!mixer) {
    mixer = new THREE.AnimationMixer(current.scene);
    action = mixer.clipAction(current.animations[0]);
    action.setLoop(THREE.LoopOnce, 1);
    action.clampWhenFinished = true;
  }
  action.reset().play();
  mixer.setTime(t);
  let influences = null;
  current.scene.traverse((o) => { if (o.isMesh && o.morphTargetInfluences && o.morphTargetInfluences.length) influences = [...o.morphTargetInfluences]; });
  return { clip: current.animations[0].name, duration: current.animations[0].duration, influences };
};

window.domeReady = true;

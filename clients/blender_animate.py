#!/usr/bin/env python3
"""Blender (PyPI ``bpy``) imports an animated dome (``domegen timelapse … --animate``, issue 17).

    python3.11 blender_animate.py --frames DIR FILE.glb [--frames DIR FILE.glb …]

DIR is the frame folder of the same run (manifest.json + frame-NNNN.glb). Without bpy:
``SKIPPED: Blender animate checks (…)``, exit 77, as blender_check.py.

What Blender 5.0.1's glTF importer (5.0.21) does with such a file (io_scene_gltf2/blender/imp):
a shape key is made only for a morph target that has POSITION (blender_gltf.py: "Skip shape key
for target that doesn't morph POSITION"), so COLOR_0-only targets give no shape keys and the
colours are never animated; the weights channel still goes to animation_weight.py, whose
get_or_create_action_and_slot asks for ``obj.data.shape_keys.id_type`` and raises
AttributeError on the mesh without shape keys: the operator fails after the objects were made
(before the sun's rotation channel is read). With a POSITION target on every morph target the
import finishes: one shape key per target (Basis + T) driven by the weights, and the sun's
rotation as four LINEAR rotation_quaternion F-curves, keyframe k at frame time_s × scene fps.

Per file:
  * bpy.ops.import_scene.gltf returns FINISHED and raises nothing (the known failure above is
    named when it happens; the checks below still run on what was imported);
  * the ``sky_dome`` mesh: vertex count == POSITION count; its colour attribute (BYTE_COLOR,
    CORNER, averaged per vertex) equals the first keyframe's frame-file COLOR_0 at every vertex
    in sRGB8 (±1), and the second keyframe's frame differs by more (not vacuous);
  * shape keys: none for COLOR_0-only targets; with POSITION targets, Basis + one per target,
    every point at the Basis position (1e-6 × radius), and one LINEAR F-curve per target with a
    keyframe per keyframe at frame time_s × fps, one-hot values;
  * the sun: one SUN lamp; with one keyframe its strength = the file's lux / 683 (importer mode
    SPEC); with two or more, the importer's KHR_animation_pointer support gives the lamp data
    ``energy`` and ``color`` F-curves, and at each keyframe's frame the strength is that
    keyframe's lux / 683 (1e-5) and the colour the file's (1e-6); and an action with four
    LINEAR rotation_quaternion F-curves of one keyframe per keyframe at time_s × fps, and at each
    such frame the lamp shines (object −Z) along −d(θ_k, φ_k) of extras.animation.keyframes[k]
    mapped to Blender (x, −z, y), within 1e-6; half-way between keyframes Blender interpolates
    the quaternion's components linearly (three slerps): the difference a quarter of the way
    between keyframes is printed, not asserted (half-way the two coincide);
  * one keyframe: no shape keys, no action, the frame's colours and light.
"""
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from blender_check import read_glb, accessor, srgb8, quiet, sun_dir_blender, LUMENS_PER_WATT  # noqa: E402 (exits 77 without bpy)
import numpy as np  # noqa: E402
import bpy  # noqa: E402

DIR_TOL = 1e-6
KNOWN_IMPORT_FAILURE = "'NoneType' object has no attribute 'id_type'"


def frame_file(frames_dir, index):
    import json
    man = json.load(open(os.path.join(frames_dir, "manifest.json")))
    e = next((f for f in man["frames"] if f["index"] == index), None)
    if not e or not e.get("file"):
        raise ValueError(f"frame {index} has no file in {frames_dir}/manifest.json")
    return os.path.join(frames_dir, e["file"])


def vertex_colours(me):
    attr = me.color_attributes[0]
    cols = np.empty(len(attr.data) * 4)
    attr.data.foreach_get("color", cols)
    cols = cols.reshape(-1, 4)[:, :3]
    if attr.domain != "CORNER":
        return cols, attr
    lv = np.empty(len(me.loops), dtype=np.int64)
    me.loops.foreach_get("vertex_index", lv)
    out, cnt = np.zeros((len(me.vertices), 3)), np.zeros(len(me.vertices))
    np.add.at(out, lv, cols)
    np.add.at(cnt, lv, 1)
    return out / np.maximum(cnt, 1)[:, None], attr


def fcurves_of(action, slot):
    out = []
    for layer in action.layers:
        for strip in layer.strips:
            cb = strip.channelbag(slot) if slot is not None else None
            if cb is not None:
                out += list(cb.fcurves)
    return out


def lamp_dir(lamp):
    mw = np.array(lamp.matrix_world)
    return -mw[:3, 2] / np.linalg.norm(mw[:3, 2])


def quat_dir_blender(q):
    """(0, 0, −1) turned by glTF quaternion (x, y, z, w), mapped to Blender (x, −z, y)."""
    x, y, z, w = q
    g = (-(2 * (x * z + w * y)), -(2 * (y * z - w * x)), -(1 - 2 * (x * x + y * y)))
    return np.array([g[0], -g[2], g[1]])


def slerp(a, b, s):
    a, b = np.array(a, float), np.array(b, float)
    d = float(a @ b)
    if d < 0:
        b, d = -b, -d
    th = math.acos(min(1.0, d))
    if th < 1e-9:
        return a
    q = (math.sin((1 - s) * th) * a + math.sin(s * th) * b) / math.sin(th)
    return q / np.linalg.norm(q)


def check_file(path, frames_dir):
    errs, notes = [], []

    def check(cond, msg):
        if not cond:
            errs.append(msg)

    js, binc = read_glb(path)
    mesh_js = js["meshes"][0]
    prim = mesh_js["primitives"][0]
    anim = mesh_js["extras"]["animation"]
    keys = anim["keyframes"]
    K = len(keys)
    targets = prim.get("targets", [])
    pos_targets = sum("POSITION" in t for t in targets)
    radius = float(mesh_js["extras"].get("radius_m", 500.0))
    nv = js["accessors"][prim["attributes"]["POSITION"]]["count"]
    sun_node = next((n for n in js.get("nodes", []) if n.get("name") == "sun" and "KHR_lights_punctual" in n.get("extensions", {})), None)
    fcols = []
    for k in keys[:2]:
        fj, fb = read_glb(frame_file(frames_dir, k["frame"]))
        fcols.append(accessor(fj, fb, fj["meshes"][0]["primitives"][0]["attributes"]["COLOR_0"])[:, :3])

    bpy.ops.wm.read_factory_settings(use_empty=True)

    def run():
        try:
            return bpy.ops.import_scene.gltf(filepath=os.path.abspath(path)), None
        except RuntimeError as e:
            return None, e
    (res, exc), log = quiet(run)
    if exc is not None:
        last = [line for line in str(exc).strip().splitlines() if line.strip()][-2:]
        known = KNOWN_IMPORT_FAILURE in str(exc) and "get_or_create_action_and_slot" in str(exc)
        errs.append(("KNOWN Blender importer failure: the weights animation on a mesh without shape keys (COLOR_0-only morph targets make none) raises in animation_utils.get_or_create_action_and_slot: "
                     if known else "import_scene.gltf raised: ") + " | ".join(s.strip() for s in last)[:300])
    else:
        check(res == {"FINISHED"}, f"import_scene.gltf returned {res}")
    for line in log.splitlines():
        if ("WARNING" in line or "ERROR" in line) and "Traceback" not in line and exc is None:
            notes.append(f"importer said: {line.strip()[:160]}")

    objs = [o for o in bpy.context.scene.objects if o.type == "MESH"]
    check(len(objs) == 1 and objs[0].name == "sky_dome", f"mesh objects {[o.name for o in objs]}, expected sky_dome")
    if not objs:
        return errs, notes
    me = objs[0].data
    check(len(me.vertices) == nv, f"Blender has {len(me.vertices)} vertices, the file {nv}")
    check(len(me.color_attributes) >= 1, "no colour attribute")
    if len(me.color_attributes) and len(me.vertices) == nv:
        vcol, attr = vertex_colours(me)
        d0 = int(np.abs(srgb8(vcol) - srgb8(fcols[0])).max())
        check(d0 <= 1, f"colour attribute vs the first keyframe's frame COLOR_0: sRGB8 max |Δ| {d0} > 1")
        msg = f"colour attribute {attr.data_type} {attr.domain} = first keyframe's COLOR_0 (sRGB8 max |Δ| {d0})"
        if K > 1:
            d1 = int(np.abs(srgb8(vcol) - srgb8(fcols[1])).max())
            check(d1 > 1, f"the first two keyframes' frames are within 1/255 of each other (max {d1}): the colour check cannot tell them apart")
            msg += f", second keyframe's differs by {d1}: colours not animated"
        notes.append(msg)

    # Shape keys and their weights animation.
    sk = me.shape_keys
    fps = bpy.context.scene.render.fps / bpy.context.scene.render.fps_base
    if not targets:
        check(sk is None, "shape keys on a dome without morph targets")
    elif pos_targets == 0:
        check(sk is None, f"{len(sk.key_blocks) if sk else 0} shape keys for COLOR_0-only targets")
        notes.append(f"{len(targets)} COLOR_0-only morph targets: no shape keys")
    else:
        check(pos_targets == len(targets), f"{pos_targets} of {len(targets)} targets have POSITION")
        n_keys = len(sk.key_blocks) if sk else 0
        check(n_keys == len(targets) + 1, f"{n_keys} shape keys, expected Basis + {len(targets)}")
        if sk and n_keys > 1:
            basis = np.empty(nv * 3)
            sk.key_blocks[0].points.foreach_get("co", basis)
            worst = 0.0
            for kb in sk.key_blocks[1:]:
                co = np.empty(nv * 3)
                kb.points.foreach_get("co", co)
                worst = max(worst, float(np.abs(co - basis).max()))
            check(worst <= 1e-6 * radius, f"a shape key moves a vertex by {worst} m (POSITION targets must be zeros)")
            ad = sk.animation_data
            fcs = fcurves_of(ad.action, ad.action_slot) if ad and ad.action else []
            check(len(fcs) == len(targets), f"{len(fcs)} shape-key F-curves, expected {len(targets)}")
            for j, fc in enumerate(fcs):
                kp = fc.keyframe_points
                want = [(keys[k]["time_s"] * fps, 1.0 if k == j + 1 else 0.0) for k in range(K)]
                got = [tuple(p.co) for p in kp]
                ok = len(got) == K and all(abs(a[0] - b[0]) <= 1e-3 and a[1] == b[1] for a, b in zip(got, want)) and all(p.interpolation == "LINEAR" for p in kp)
                check(ok, f"shape key F-curve {fc.data_path}: keyframes {got[:4]}…, expected {want[:4]}… LINEAR")
            notes.append(f"{n_keys - 1} shape keys (zero displacement, max {worst:.1e} m) driven by {len(fcs)} LINEAR F-curves: the weights animate, the colours do not")

    # The sun.
    lamps = [o for o in bpy.context.scene.objects if o.type == "LIGHT"]
    check(len(lamps) == (1 if sun_node else 0), f"{len(lamps)} lamps, the file has {'a' if sun_node else 'no'} sun light")
    if lamps and sun_node:
        lamp = lamps[0]
        fl = js["extensions"]["KHR_lights_punctual"]["lights"][sun_node["extensions"]["KHR_lights_punctual"]["light"]]
        check(lamp.data.type == "SUN", f"lamp {lamp.data.type}, expected SUN")
        if K == 1:
            check(abs(lamp.data.energy / (fl["intensity"] / LUMENS_PER_WATT) - 1) <= 1e-6,
                  f"lamp {lamp.data.energy} W/m2, expected {fl['intensity']} lux / 683")
        ad = lamp.animation_data
        fcs = fcurves_of(ad.action, ad.action_slot) if ad and ad.action else []
        if K == 1:
            check(not fcs and not bpy.data.actions, "one keyframe: Blender made an action")
            dd = float(np.abs(lamp_dir(lamp) + sun_dir_blender(keys[0]["sun_zenith_deg"], keys[0]["sun_azimuth_deg"])).max())
            check(dd <= DIR_TOL, f"one keyframe: lamp direction off −d by {dd:.2e}")
            notes.append(f"one keyframe: a plain dome, no action, lamp −d within {dd:.1e}")
        else:
            ok = len(fcs) == 4 and all(fc.data_path == "rotation_quaternion" and len(fc.keyframe_points) == K and all(abs(p.co[0] - keys[k]["time_s"] * fps) <= 1e-3 and p.interpolation == "LINEAR" for k, p in enumerate(fc.keyframe_points)) for fc in fcs)
            check(ok, f"sun action: F-curves {[(fc.data_path, len(fc.keyframe_points)) for fc in fcs]}, expected 4 rotation_quaternion of {K} LINEAR keyframes at time_s × {fps:g} fps" + (" (the import stopped before the sun's channel)" if exc is not None else ""))
            if fcs:
                sc = bpy.context.scene
                worst, worst_mid = 0.0, 0.0
                rot = _gltf_rotations(js, binc)
                lux = np.ravel(_gltf_pointer(js, binc, "/extensions/KHR_lights_punctual/lights/0/intensity"))
                rgb = _gltf_pointer(js, binc, "/extensions/KHR_lights_punctual/lights/0/color")
                light_ad = lamp.data.animation_data
                light_fcs = fcurves_of(light_ad.action, light_ad.action_slot) if light_ad and light_ad.action else []
                check(sorted({fc.data_path for fc in light_fcs}) == ["color", "energy"],
                      f"the lamp's own F-curves are {sorted({fc.data_path for fc in light_fcs})}, expected color and energy (KHR_animation_pointer)")
                worst_lux = 0.0
                for k in range(K):
                    f = keys[k]["time_s"] * fps
                    sc.frame_set(int(math.floor(f)), subframe=f - math.floor(f))
                    want_w = float(lux[k]) / LUMENS_PER_WATT
                    err = abs(lamp.data.energy - want_w) / max(want_w, 1e-3)
                    worst_lux = max(worst_lux, err)
                    check(err <= 1e-5, f"frame {f} (keyframe {k}): lamp {lamp.data.energy} W/m2, the file's pointer channel says {lux[k]} lux / 683")
                    dc = float(np.abs(np.array(lamp.data.color) - np.array(rgb[k])).max())
                    check(dc <= 1e-6, f"frame {f} (keyframe {k}): lamp colour {list(lamp.data.color)}, the file's pointer channel says {list(rgb[k])}")
                    dd = float(np.abs(lamp_dir(lamp) + sun_dir_blender(keys[k]["sun_zenith_deg"], keys[k]["sun_azimuth_deg"])).max())
                    worst = max(worst, dd)
                    check(dd <= DIR_TOL, f"frame {f} (keyframe {k}, {keys[k]['time_local']}): lamp shines along {lamp_dir(lamp).round(7).tolist()}, −d is off by {dd:.2e}")
                    if k + 1 < K:
                        # A quarter of the way (half-way, normalised linear and slerp coincide).
                        fm = (0.75 * keys[k]["time_s"] + 0.25 * keys[k + 1]["time_s"]) * fps
                        sc.frame_set(int(math.floor(fm)), subframe=fm - math.floor(fm))
                        worst_mid = max(worst_mid, float(np.abs(lamp_dir(lamp) - quat_dir_blender(slerp(rot[k], rot[k + 1], 0.25))).max()))
                notes.append(f"sun: {len(fcs)} LINEAR rotation_quaternion F-curves x {K} keyframes at time_s x {fps:g} fps, −d within {worst:.1e} at keyframes; a quarter of the way (component-wise linear) vs slerp {worst_mid:.1e}; energy and colour from KHR_animation_pointer at every keyframe (energy rel {worst_lux:.1e})")
    return errs, notes


def _gltf_pointer(js, binc, pointer):
    """The output of the KHR_animation_pointer channel on ``pointer``, per keyframe."""
    a = js["animations"][0]
    ch = next(c for c in a["channels"] if c["target"].get("extensions", {}).get("KHR_animation_pointer", {}).get("pointer") == pointer)
    return accessor(js, binc, a["samplers"][ch["sampler"]]["output"]).tolist()


def _gltf_rotations(js, binc):
    """The sun channel's quaternions (x, y, z, w) per keyframe, from the file."""
    a = js["animations"][0]
    ch = next(c for c in a["channels"] if c["target"]["path"] == "rotation")
    return accessor(js, binc, a["samplers"][ch["sampler"]]["output"]).tolist()


def main(argv):
    jobs, frames = [], None
    i = 0
    while i < len(argv):
        if argv[i] == "--frames":
            frames = argv[i + 1]
            i += 2
            continue
        if argv[i].startswith("--") or frames is None:
            print("usage: blender_animate.py --frames DIR FILE.glb [--frames DIR FILE.glb …]")
            return 2
        jobs.append((argv[i], frames))
        i += 1
    if not jobs:
        print("usage: blender_animate.py --frames DIR FILE.glb [--frames DIR FILE.glb …]")
        return 2
    import addon_utils
    import io_scene_gltf2
    print(f"Blender {bpy.app.version_string}, glTF importer {'.'.join(map(str, addon_utils.module_bl_info(io_scene_gltf2)['version']))}")
    failed = 0
    for f, d in jobs:
        try:
            errs, notes = check_file(f, d)
        except Exception as e:
            errs, notes = [f"exception: {type(e).__name__}: {e}"], []
        print(f"{'FAIL' if errs else 'ok  '} {f}" + (f" ({'; '.join(notes)})" if notes else ""))
        for e in errs:
            print(f"       {e}")
        failed += bool(errs)
    print(f"blender_animate: {len(jobs)} file(s), {failed} failed" + (" — FAILED" if failed else " — passed"))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

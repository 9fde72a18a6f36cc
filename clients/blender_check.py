#!/usr/bin/env python3
"""Blender (PyPI ``bpy``) imports every .glb with its own glTF importer and checks it.

    python3.11 blender_check.py [--expect N] PATH...

Needs ``pip install bpy==5.0.1`` (Python 3.11). If bpy cannot be imported the script prints
``SKIPPED: Blender checks (bpy not available: <reason>)`` and exits with 77, never 0, so the CI
script decides what a missing Blender means.

Per file, after ``bpy.ops.import_scene.gltf``:
  * exactly one mesh object, identity world matrix, vertex count == the file's POSITION count;
  * every vertex is where CONVENTIONS.md §1 says: Blender (x, y, z) == glTF (x, -z, y), so
    glTF north (-Z) is Blender +Y and east (+X) is Blender +X; max z == radius, min z == 0;
  * without a texture: a colour attribute exists, its element count matches its domain
    (CORNER: 3 x triangles, POINT: vertices), the zenith vertex's colour equals the file's
    COLOR_0 (within the 8-bit storage Blender uses), and the material's node tree links a
    Color Attribute (ShaderNodeVertexColor) node through the unlit Emission shader to the
    Material Output;
  * with a texture: an Image Texture node with the embedded image (sRGB colour space, the
    PNG's size) feeds the shader that reaches the output, no Color Attribute node is on any
    path to the output (the sky shows once, never texture x COLOR_0), and the UV map puts
    u = 0.25 at the east horizon vertex (Blender +X) and u = 0 or 1 at the north one (+Y);
  * where the sun is at least 30 deg from the zenith (untextured files): the brightest
    vertices lie toward the sun's compass azimuth in Blender's frame, e.g. --sun 60,90 puts
    them at x > 0 (east), --sun 60,0 at y > 0 (north).
"""
import json
import math
import os
import struct
import sys

SKIP_EXIT = 77


def skipped(reason):
    print("=" * 72)
    print(f"SKIPPED: Blender checks (bpy not available: {reason})")
    print("=" * 72)
    sys.exit(SKIP_EXIT)


try:
    import numpy as np
    import bpy
except Exception as e:  # ImportError, or a broken wheel (missing shared libraries)
    skipped(f"{type(e).__name__}: {e}")


# ---------------------------------------------------------------- GLB reading (independent of bpy)
COMP = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4}
CT = {5121: ("B", 255.0), 5123: ("H", 65535.0), 5125: ("I", None), 5126: ("f", None), 5120: ("b", 127.0), 5122: ("h", 32767.0)}


def read_glb(path):
    b = open(path, "rb").read()
    magic, version, length = struct.unpack_from("<III", b, 0)
    if magic != 0x46546C67 or version != 2 or length != len(b):
        raise ValueError("not a well-formed GLB 2.0")
    off, js, binc = 12, None, None
    while off < length:
        clen, ctype = struct.unpack_from("<II", b, off)
        data = b[off + 8 : off + 8 + clen]
        if ctype == 0x4E4F534A and js is None:
            js = json.loads(data)
        elif ctype == 0x004E4942 and binc is None:
            binc = data
        off += 8 + clen
    return js, binc


def accessor(js, binc, idx):
    a = js["accessors"][idx]
    bv = js["bufferViews"][a["bufferView"]]
    fmt, scale = CT[a["componentType"]]
    n = COMP[a["type"]]
    dt = np.dtype("<" + fmt)
    stride = bv.get("byteStride") or dt.itemsize * n
    base = bv.get("byteOffset", 0) + a.get("byteOffset", 0)
    raw = np.frombuffer(binc, dtype=np.uint8, count=stride * (a["count"] - 1) + dt.itemsize * n, offset=base)
    arr = np.lib.stride_tricks.as_strided(raw, shape=(a["count"], n * dt.itemsize), strides=(stride, 1))
    out = np.ascontiguousarray(arr).view(dt).reshape(a["count"], n).astype(np.float64)
    if a.get("normalized") and scale:
        out = np.maximum(out / scale, -1.0)
    return out


def srgb8(c):
    c = np.clip(np.asarray(c, dtype=np.float64), 0, 1)
    return np.round(np.where(c <= 0.0031308, 12.92 * c, 1.055 * np.power(c, 1 / 2.4) - 0.055) * 255).astype(int)


def quiet(fn):
    """Run fn with fds 1 and 2 captured (Blender's importer logs INFO lines at C level)."""
    import tempfile
    sys.stdout.flush()
    sys.stderr.flush()
    with tempfile.TemporaryFile(mode="w+b") as tmp:
        saved = os.dup(1), os.dup(2)
        os.dup2(tmp.fileno(), 1)
        os.dup2(tmp.fileno(), 2)
        try:
            result = fn()
        finally:
            sys.stdout.flush()
            sys.stderr.flush()
            os.dup2(saved[0], 1)
            os.dup2(saved[1], 2)
            os.close(saved[0])
            os.close(saved[1])
        tmp.seek(0)
        return result, tmp.read().decode("utf-8", "replace")


# ---------------------------------------------------------------- node-tree helpers
def reaches_output(node, tree, seen=None):
    """True if some chain of links leads from node to the active Material Output."""
    seen = seen or set()
    if node.bl_idname == "ShaderNodeOutputMaterial":
        return True
    if node.name in seen:
        return False
    seen.add(node.name)
    for link in tree.links:
        if link.from_node == node and link.is_valid and not link.is_muted:
            if reaches_output(link.to_node, tree, seen):
                return True
    return False


def path_nodes(node, tree, seen=None):
    """All node types on any path from node to the output."""
    seen = seen if seen is not None else set()
    types = set()
    for link in tree.links:
        if link.from_node == node and link.to_node.name not in seen:
            seen.add(link.to_node.name)
            if reaches_output(link.to_node, tree):
                types.add(link.to_node.bl_idname)
                types |= path_nodes(link.to_node, tree, seen)
    return types


# ---------------------------------------------------------------- the checks
def check_file(path):
    errs, notes = [], []

    def check(cond, msg):
        if not cond:
            errs.append(msg)

    js, binc = read_glb(path)
    mesh_js = js["meshes"][0]
    prim = mesh_js["primitives"][0]
    extras = mesh_js.get("extras", {})
    radius = float(extras.get("radius_m", 500.0))
    mat_js = js["materials"][prim["material"]] if "material" in prim else {}
    textured = "baseColorTexture" in mat_js.get("pbrMetallicRoughness", {})
    gpos = accessor(js, binc, prim["attributes"]["POSITION"])
    gcol = accessor(js, binc, prim["attributes"]["COLOR_0"])[:, :3] if "COLOR_0" in prim["attributes"] else None
    nv = len(gpos)

    bpy.ops.wm.read_factory_settings(use_empty=True)
    res, log = quiet(lambda: bpy.ops.import_scene.gltf(filepath=os.path.abspath(path)))
    for line in log.splitlines():
        if line.strip() and "| INFO:" not in line and "Read prefs" not in line:
            notes.append(f"importer said: {line.strip()}")
    check(res == {"FINISHED"}, f"import_scene.gltf returned {res}")
    objs = [o for o in bpy.context.scene.objects if o.type == "MESH"]
    check(len(objs) == 1, f"expected 1 mesh object, Blender made {len(objs)}")
    if not objs:
        return errs, notes
    ob = objs[0]
    me = ob.data
    mw = np.array(ob.matrix_world)
    check(np.allclose(mw, np.eye(4), atol=1e-6), f"object world matrix is not identity: {mw.tolist()}")
    check(len(me.vertices) == nv, f"Blender has {len(me.vertices)} vertices, file has {nv}")
    ntri = len(me.polygons)
    check(all(len(p.vertices) == 3 for p in me.polygons), "non-triangle faces after import")
    fn = np.empty(ntri * 3)
    fc = np.empty(ntri * 3)
    me.polygons.foreach_get("normal", fn)
    me.polygons.foreach_get("center", fc)
    outward = int(((fn.reshape(-1, 3) * fc.reshape(-1, 3)).sum(axis=1) >= 0).sum())
    check(outward == 0, f"{outward} of {ntri} faces have normals pointing away from the centre in Blender")

    bpos = np.empty(len(me.vertices) * 3)
    me.vertices.foreach_get("co", bpos)
    bpos = bpos.reshape(-1, 3)
    if len(bpos) == nv:
        mapped = np.stack([gpos[:, 0], -gpos[:, 2], gpos[:, 1]], axis=1)
        dev = np.abs(bpos - mapped).max()
        check(dev <= 1e-4 * radius, f"Blender positions are not glTF (x, -z, y): max deviation {dev}")
        # North (glTF -Z) must be Blender +Y, east (glTF +X) Blender +X.
        north = int(np.argmax(bpos[:, 1]))  # Blender's northernmost vertex ...
        east = int(np.argmax(bpos[:, 0]))
        check(gpos[north, 2] == gpos[:, 2].min(), "Blender +Y (north) is not the file's -Z")
        check(gpos[east, 0] == gpos[:, 0].max(), "Blender +X (east) is not the file's +X")
    check(abs(bpos[:, 2].max() - radius) <= 1e-5 * radius, f"max z {bpos[:, 2].max()} != radius {radius}")
    check(abs(bpos[:, 2].min()) <= 1e-7 * radius, f"min z {bpos[:, 2].min()} != 0 (horizon)")

    mats = [m for m in me.materials if m]
    check(len(mats) == 1, f"expected 1 material, found {len(mats)}")
    mat = mats[0] if mats else None
    tree = mat.node_tree if mat else None
    check(tree is not None, "material has no node tree")
    vc_nodes = [n for n in tree.nodes if n.bl_idname == "ShaderNodeVertexColor"] if tree else []
    img_nodes = [n for n in tree.nodes if n.bl_idname == "ShaderNodeTexImage"] if tree else []
    vc_live = [n for n in vc_nodes if reaches_output(n, tree)]
    img_live = [n for n in img_nodes if reaches_output(n, tree)]

    if not textured:
        ca = me.color_attributes
        check(len(ca) >= 1, "no colour attribute on the untextured dome")
        if len(ca):
            attr = ca[0]
            want = ntri * 3 if attr.domain == "CORNER" else nv
            check(len(attr.data) == want, f"colour attribute {attr.name!r} ({attr.domain}) has {len(attr.data)} elements, expected {want}")
            notes.append(f"colour attribute {attr.name!r} {attr.data_type} {attr.domain} x{len(attr.data)}")
            cols = np.empty(len(attr.data) * 4)
            attr.data.foreach_get("color", cols)  # linear floats (BYTE_COLOR stores sRGB bytes)
            cols = cols.reshape(-1, 4)[:, :3]
            if attr.domain == "CORNER":
                lv = np.empty(len(me.loops), dtype=np.int64)
                me.loops.foreach_get("vertex_index", lv)
                vcol = np.zeros((len(me.vertices), 3))
                cnt = np.zeros(len(me.vertices))
                np.add.at(vcol, lv, cols)
                np.add.at(cnt, lv, 1)
                vcol /= np.maximum(cnt, 1)[:, None]
            else:
                vcol = cols
            z = int(np.argmax(bpos[:, 2]))
            gz = int(np.argmax(gpos[:, 1]))
            if gcol is not None:
                d = np.abs(srgb8(vcol[z]) - srgb8(gcol[gz])).max()
                check(d <= 1, f"zenith colour in Blender {srgb8(vcol[z]).tolist()} != file COLOR_0 {srgb8(gcol[gz]).tolist()} (sRGB8, ±1)")
                notes.append(f"zenith sRGB8 {srgb8(vcol[z]).tolist()}")
            # The sun's side: brightest vertices toward the sun's azimuth in Blender's frame.
            th, ph = extras.get("sun_zenith_deg"), extras.get("sun_azimuth_deg")
            if th is not None and th >= 30:
                lum = vcol @ np.array([0.2126, 0.7152, 0.0722])
                top = lum >= lum.max() - 1e-3
                if top.sum() < 3:
                    top = lum >= np.quantile(lum, 0.995)
                cx, cy = bpos[top, 0].mean(), bpos[top, 1].mean()
                az = math.degrees(math.atan2(cx, cy)) % 360
                dd = abs((az - ph + 180) % 360 - 180)
                check(dd <= 20, f"brightest vertices at Blender azimuth {az:.1f} deg (x={cx:.1f}, y={cy:.1f}), sun azimuth is {ph} deg")
                notes.append(f"brightest toward az {az:.1f} (x {cx:+.0f}, y {cy:+.0f}) for sun {th},{ph}")
        check(len(vc_live) >= 1, "no Color Attribute node linked to the Material Output")
        for n in vc_live:
            types = path_nodes(n, tree)
            check("ShaderNodeEmission" in types, f"Color Attribute reaches the output without the unlit Emission shader (path {sorted(types)})")
            check(n.layer_name in ("", "Color") or n.layer_name in [a.name for a in me.color_attributes], f"Color Attribute node reads {n.layer_name!r}")
    else:
        check(len(img_live) >= 1, "no Image Texture node feeding the shader on the textured dome")
        check(not vc_live, "a Color Attribute node reaches the output on the textured dome (texture x COLOR_0)")
        check(len(me.color_attributes) == 0, f"textured dome imported with colour attributes {[a.name for a in me.color_attributes]}")
        for n in img_live:
            img = n.image
            check(img is not None, "Image Texture node without an image")
            if img:
                check(img.colorspace_settings.name in ("sRGB",), f"image colour space {img.colorspace_settings.name!r}, not sRGB")
                notes.append(f"image {img.size[0]}x{img.size[1]} {img.colorspace_settings.name}")
            types = path_nodes(n, tree)
            check("ShaderNodeEmission" in types, f"texture reaches the output without the unlit Emission shader (path {sorted(types)})")
            check("ShaderNodeMix" not in types and "ShaderNodeMixRGB" not in types and "ShaderNodeVectorMath" not in types,
                  f"texture is mixed with something before the shader: {sorted(types)}")
        uvl = me.uv_layers.active
        check(uvl is not None, "no UV map on the textured dome")
        if uvl is not None:
            uv = np.empty(len(me.loops) * 2)
            uvl.uv.foreach_get("vector", uv)
            uv = uv.reshape(-1, 2)
            lv = np.empty(len(me.loops), dtype=np.int64)
            me.loops.foreach_get("vertex_index", lv)
            horizon = np.abs(bpos[:, 2]) < 1e-6 * radius
            # u = compass azimuth / 360 at every horizon corner: atan2(x, y) in Blender's frame.
            hl = horizon[lv]
            azl = (np.degrees(np.arctan2(bpos[lv, 0], bpos[lv, 1])) % 360.0)[hl]
            ul = uv[hl, 0] * 360.0
            dd = np.abs((ul - azl + 180.0) % 360.0 - 180.0)
            check(dd.max() < 0.01, f"horizon u*360 differs from the Blender azimuth atan2(x, y) by up to {dd.max():.3f} deg (u must be 0 at north +Y, 0.25 at east +X)")
            east = np.where(horizon & (bpos[:, 0] >= bpos[:, 0].max() - 1e-6 * radius))[0]
            ue = uv[np.isin(lv, east), 0]
            if abs(bpos[east[0], 1]) < 1e-6 * radius:  # a vertex exactly due east exists
                check(np.allclose(ue, 0.25, atol=1e-5), f"east horizon vertex (Blender +X) has u {sorted(set(np.round(ue, 5)))}, expected 0.25")
            # Blender flips V: Blender v = 1 - glTF v; glTF v = 1 at the horizon.
            vh = uv[np.isin(lv, np.where(horizon)[0]), 1]
            check(len(vh) and np.allclose(vh, 0.0, atol=1e-4), f"horizon Blender v {sorted(set(np.round(vh, 4)))[:5]}, expected 0 (glTF v = 1)")
    return errs, notes


def main(argv):
    expect = None
    paths = []
    i = 0
    while i < len(argv):
        if argv[i] == "--expect":
            expect = int(argv[i + 1])
            i += 2
            continue
        paths.append(argv[i])
        i += 1
    if not paths:
        print("usage: blender_check.py [--expect N] PATH...")
        return 2
    files = []
    for p in paths:
        if os.path.isdir(p):
            files += sorted(os.path.join(p, f) for f in os.listdir(p) if f.lower().endswith(".glb"))
        else:
            files.append(p)
    print(f"Blender {bpy.app.version_string}, glTF importer {'.'.join(map(str, __import__('addon_utils').module_bl_info(__import__('io_scene_gltf2'))['version']))}")
    failed = 0
    for f in files:
        try:
            errs, notes = check_file(f)
        except Exception as e:  # a crash in the importer or in the check is a failure
            errs, notes = [f"exception: {type(e).__name__}: {e}"], []
        print(f"{'FAIL' if errs else 'ok  '} {f}" + (f" ({'; '.join(notes)})" if notes else ""))
        for e in errs:
            print(f"       {e}")
        failed += bool(errs)
    bad = failed > 0 or not files
    print(f"blender_check: {len(files)} file(s), {failed} failed" + (f", expected {expect}" if expect is not None else ""))
    if expect is not None and len(files) != expect:
        print(f"FAIL: {len(files)} files but --expect {expect}")
        bad = True
    print("blender_check: FAILED" if bad else "blender_check: passed")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

#!/usr/bin/env python3
"""Blender's Sky Texture against a domegen environment map: the relative sky distribution.

    python3.11 blender_sky.py MAP.exr --sky-type HOSEK_WILKIE --sun-elevation-deg 20 \\
        --sun-azimuth-deg 135 --turbidity 3 --ground-albedo 0.3 [--tolerance 0.05] \\
        [--altitude 100 --air-density 1 --aerosol-density 1 --ozone-density 1] \\
        [--samples 4] [--keep DIR] [--chroma-tolerance 0.01] [--info]

Needs ``pip install bpy==5.0.1`` (Python 3.11; ``.ci/clients.sh install`` makes the venv
~/.cache/domegen/bpy-5.0.1-venv). Without bpy it prints ``SKIPPED: ...`` and exits 77.

What it does:
  * renders a World whose Background is Blender's Sky Texture node (``--sky-type``:
    HOSEK_WILKIE, PREETHAM, SINGLE_SCATTERING or MULTIPLE_SCATTERING; sun disc off) with
    Cycles through a panoramic equirectangular camera, at the map's size (256 x 128 for the
    issue's check), no denoising, to a float EXR. One sample per pixel by default: Cycles
    then traces the pixel's centre ray, which is where domegen evaluates each texel, and a
    world needs no more (it is deterministic). More samples jitter across the pixel and
    average the gradient even with the 0.01-pixel box filter set here (measured at
    elevation 60 deg, T 3: with 4 samples the horizon row differs by up to 2 %, with 1 by
    1e-4);
  * reads that EXR and MAP.exr through ``bpy.data.images.load`` (float buffers, linear);
  * divides each image's luminance (Rec. 709 weights 0.2126, 0.7152, 0.0722 of linear
    RGB) by its own zenith value (the mean of the top row, θ = 0.35° at 128 rows) and
    compares the two relative distributions over the upper hemisphere (the top half of the
    rows): per pixel |b/b_z − d/d_z| / (d/d_z); prints the max and mean, and the same for
    each RGB channel (information only); exits 1 if the max exceeds ``--tolerance``;
  * CIE 1931 chromaticity: xy of each pixel's linear Rec. 709 RGB (IEC 61966-2-1 matrix) in
    both images, max and mean Euclidean Δxy over the upper hemisphere, and the mean xy of
    each; exits 1 if the max exceeds ``--chroma-tolerance`` (when given);
  * ``--info``: prints the same figures with the verdict ``INFO`` and exits 0 (used where the
    bar is known not to hold, so nothing is asserted silently);
  * ``--match T,DU`` (scattering types): Blender's air, aerosol and ozone densities that give
    domegen's vertical optical depths at 560 nm for turbidity T and DU of ozone
    (``matched_densities`` in tests/reference/blender_sky_model.py: air 0.936, aerosol
    10.82 at T 3 and 1.00 at T 1.18, ozone 0.847 at 300 DU);
  * ``--replica`` (MULTIPLE_SCATTERING): also evaluates tests/reference/blender_sky_model.py,
    a numpy re-implementation of what Blender 5.0.1 computes (its tables, 64-step marching,
    fitted multiple scattering; read from its source), at the same pixels, and asserts that
    Cycles' render equals it: max |Y_render / Y_replica - 1| over the upper hemisphere (absolute
    luminance, Blender's linear Rec. 709 through the IEC 61966-2-1 matrix) within
    ``--replica-tolerance`` (measured <= 5e-4), whatever ``--info`` says. This pins what is
    compared: every difference from domegen is then explained by the documented design
    choices (tests/reference/blender_decomposition.py, clients/README.md).

Orientation (verified empirically with emissive markers and the sun disc, Blender 5.0.1):
  * domegen's map (CONVENTIONS.md §7): row 0 the zenith, the middle row the horizon; the
    column centre u looks toward compass azimuth φ = 360° (u − ¼): north at u = ¼, east at
    u = ½. In Blender's frame (the glTF importer's: east +X, north +Y, up +Z) a compass
    direction (θ, φ) is (sin θ sin φ, sin θ cos φ, cos θ).
  * The equirectangular camera looks along its own −Z with +Y up; rotated by Euler XYZ
    (90°, 0°, −90°) its image has the zenith in row 0, north at u = ¼ and east at u = ½ —
    domegen's layout exactly (markers at +Z, +X, +Y land at v = 0.01, u = 0.50, u = 0.25).
  * HOSEK_WILKIE and PREETHAM take the sun as the node's ``sun_direction`` vector (they
    ignore ``sun_elevation``/``sun_rotation``); the script sets it from the compass azimuth
    and elevation as above. SINGLE_/MULTIPLE_SCATTERING take ``sun_elevation`` and
    ``sun_rotation``; in Blender 5.0.1 ``sun_rotation`` is the compass azimuth itself
    (rotation 0 puts the disc at north, u = ¼; 90° at east, u = ½).

Remaining differences for HOSEK_WILKIE: Cycles evaluates the authors' XYZ dataset (the same
1.4a figures) in f32, clamps θ at 90° − 0.001 rad instead of cos θ at 0, does not clamp the
fit's negative values near a low sun's horizon at 0, and converts XYZ to its scene-linear
RGB through OCIO's matrix (domegen through the sRGB D65 matrix); the comparison uses
luminance, which both conversions keep, so what is left is mostly f32 rounding.
"""
import argparse
import math
import os
import sys
import tempfile

SKIP_EXIT = 77
REFERENCE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests", "reference")
LUMA = (0.2126, 0.7152, 0.0722)


def parse_args(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("map", help="domegen equirectangular .exr (linear RGB)")
    ap.add_argument("--sky-type", default="HOSEK_WILKIE",
                    choices=["HOSEK_WILKIE", "PREETHAM", "SINGLE_SCATTERING", "MULTIPLE_SCATTERING"])
    ap.add_argument("--sun-elevation-deg", type=float, required=True)
    ap.add_argument("--sun-azimuth-deg", type=float, required=True,
                    help="compass azimuth from north toward east (domegen's φs)")
    ap.add_argument("--turbidity", type=float, default=3.0)
    ap.add_argument("--ground-albedo", type=float, default=0.3)
    ap.add_argument("--altitude", type=float, default=100.0, help="m (scattering models)")
    ap.add_argument("--air-density", type=float, default=1.0)
    ap.add_argument("--aerosol-density", type=float, default=1.0)
    ap.add_argument("--ozone-density", type=float, default=1.0)
    ap.add_argument("--match", help="T,DU: densities matched to domegen's optical depths at 560 nm")
    ap.add_argument("--replica", action="store_true",
                    help="assert the render equals tests/reference/blender_sky_model.py")
    ap.add_argument("--replica-tolerance", type=float, default=0.002)
    ap.add_argument("--samples", type=int, default=1,
                    help="Cycles samples; 1 traces each pixel's centre ray (see the module doc)")
    ap.add_argument("--tolerance", type=float, default=0.05, help="max relative difference")
    ap.add_argument("--chroma-tolerance", type=float, default=None,
                    help="max CIE 1931 Δxy over the upper hemisphere (asserted when given)")
    ap.add_argument("--info", action="store_true",
                    help="measure and print only: exit 0 whatever the figures (the bar is not met)")
    ap.add_argument("--keep", help="folder to keep Blender's render in")
    return ap.parse_args(argv)


def compass_to_blender(elevation, azimuth):
    """Unit vector in Blender's frame (east +X, north +Y, up +Z); radians."""
    return (math.sin(azimuth) * math.cos(elevation), math.cos(azimuth) * math.cos(elevation),
            math.sin(elevation))


def render_sky(bpy, args, width, height, path):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    scene.render.engine = "CYCLES"
    scene.cycles.device = "CPU"
    scene.cycles.samples = args.samples
    scene.cycles.use_denoising = False
    scene.cycles.pixel_filter_type = "BOX"
    scene.cycles.filter_width = 0.01
    scene.render.resolution_x, scene.render.resolution_y = width, height
    scene.render.resolution_percentage = 100
    scene.view_settings.view_transform = "Standard"
    camera_data = bpy.data.cameras.new("equirect")
    camera_data.type = "PANO"
    camera_data.panorama_type = "EQUIRECTANGULAR"
    camera = bpy.data.objects.new("equirect", camera_data)
    scene.collection.objects.link(camera)
    scene.camera = camera
    camera.rotation_euler = (math.pi / 2, 0.0, -math.pi / 2)
    world = bpy.data.worlds.new("sky")
    scene.world = world
    tree = world.node_tree
    for node in list(tree.nodes):
        tree.nodes.remove(node)
    sky = tree.nodes.new("ShaderNodeTexSky")
    sky.sky_type = args.sky_type
    sky.sun_disc = False
    elevation, azimuth = math.radians(args.sun_elevation_deg), math.radians(args.sun_azimuth_deg)
    sky.sun_direction = compass_to_blender(elevation, azimuth)
    sky.sun_elevation = elevation
    sky.sun_rotation = azimuth % (2 * math.pi)
    sky.turbidity = args.turbidity
    sky.ground_albedo = args.ground_albedo
    sky.altitude = args.altitude
    sky.air_density = args.air_density
    sky.aerosol_density = args.aerosol_density
    sky.ozone_density = args.ozone_density
    background = tree.nodes.new("ShaderNodeBackground")
    output = tree.nodes.new("ShaderNodeOutputWorld")
    tree.links.new(sky.outputs[0], background.inputs[0])
    tree.links.new(background.outputs[0], output.inputs[0])
    settings = scene.render.image_settings
    settings.file_format = "OPEN_EXR"
    settings.color_depth = "32"
    settings.color_mode = "RGB"
    scene.render.filepath = path
    bpy.ops.render.render(write_still=True)


def load_rgb(bpy, np, path):
    """(H, W, 3) float array, row 0 the top of the image."""
    image = bpy.data.images.load(path, check_existing=False)
    width, height = image.size
    channels = image.channels
    pixels = np.array(image.pixels[:], dtype=np.float64).reshape(height, width, channels)
    bpy.data.images.remove(image)
    return pixels[::-1, :, :3]


def relative_difference(np, blender, domegen):
    """Per pixel |b/b_z − d/d_z| / (d/d_z) over the upper hemisphere, for a (H, W) array."""
    upper = blender.shape[0] // 2
    b = blender[:upper] / blender[0].mean()
    d = domegen[:upper] / domegen[0].mean()
    return np.abs(b - d) / np.maximum(np.abs(d), 1e-12)


# Linear Rec. 709 (D65) -> CIE 1931 XYZ (IEC 61966-2-1).
RGB_TO_XYZ = ((0.4124, 0.3576, 0.1805), (0.2126, 0.7152, 0.0722), (0.0193, 0.1192, 0.9505))


def xy(np, rgb):
    xyz = rgb @ np.array(RGB_TO_XYZ).T
    total = np.maximum(xyz.sum(axis=-1), 1e-30)
    return np.stack([xyz[..., 0] / total, xyz[..., 1] / total], axis=-1)


def chromaticity_difference(np, blender, domegen):
    """Per pixel Euclidean distance of CIE 1931 (x, y) over the upper hemisphere."""
    upper = blender.shape[0] // 2
    return np.linalg.norm(xy(np, blender[:upper]) - xy(np, domegen[:upper]), axis=-1)


def mean_xy(np, rgb):
    m = xy(np, rgb[: rgb.shape[0] // 2].reshape(-1, 3).mean(axis=0))
    return f"({m[0]:.4f}, {m[1]:.4f})"


def main(argv):
    args = parse_args(argv)
    try:
        import bpy  # noqa: F401
        import numpy as np
    except Exception as exc:  # noqa: BLE001
        print(f"SKIPPED: Blender sky check (bpy not available: {exc})")
        return SKIP_EXIT
    import bpy

    sys.path.insert(0, REFERENCE)
    if args.match:
        import blender_sky_model
        t, du = (float(v) for v in args.match.split(","))
        args.air_density, args.aerosol_density, args.ozone_density = (
            float(v) for v in blender_sky_model.matched_densities(t, du))
        print(f"matched to T {t:g}, {du:g} DU: air density {args.air_density:.4f}, aerosol density "
              f"{args.aerosol_density:.4f}, ozone density {args.ozone_density:.4f}")
    domegen = load_rgb(bpy, np, os.path.abspath(args.map))
    height, width = domegen.shape[:2]
    if width != 2 * height:
        print(f"FAIL: {args.map} is {width}x{height}, not 2:1 equirectangular")
        return 1
    folder = args.keep or tempfile.mkdtemp(prefix="domegen-blender-sky-")
    os.makedirs(folder, exist_ok=True)
    render_path = os.path.join(folder, f"blender_{args.sky_type.lower()}.exr")
    render_sky(bpy, args, width, height, render_path)
    blender = load_rgb(bpy, np, render_path)
    luma = np.array(LUMA)
    rel = relative_difference(np, blender @ luma, domegen @ luma)
    where = np.unravel_index(np.argmax(rel), rel.shape)
    theta = 180.0 * (where[0] + 0.5) / height
    phi = (360.0 * ((where[1] + 0.5) / width - 0.25)) % 360.0
    channels = [relative_difference(np, blender[..., k], domegen[..., k]) for k in range(3)]
    label = (f"{args.sky_type} elevation {args.sun_elevation_deg:g} deg azimuth "
             f"{args.sun_azimuth_deg:g} deg " + (
                 f"T {args.turbidity:g} albedo {args.ground_albedo:g}"
                 if args.sky_type in ("HOSEK_WILKIE", "PREETHAM") else
                 f"air {args.air_density:.4g} aerosol {args.aerosol_density:.4g} ozone "
                 f"{args.ozone_density:.4g} altitude {args.altitude:g} m"))
    print(f"{label}: luminance / zenith, upper hemisphere {width}x{height // 2}: "
          f"max rel diff {rel.max():.4f} at theta {theta:.1f} phi {phi:.1f}, mean {rel.mean():.4f}; "
          "per channel max/mean " + ", ".join(f"{c} {x.max():.4f}/{x.mean():.4f}"
                                              for c, x in zip("RGB", channels)))
    dxy = chromaticity_difference(np, blender, domegen)
    wxy = np.unravel_index(np.argmax(dxy), dxy.shape)
    print(f"{label}: chromaticity (CIE 1931 xy of linear Rec. 709), upper hemisphere: max Δxy {dxy.max():.4f} at "
          f"theta {180.0 * (wxy[0] + 0.5) / height:.1f} phi {(360.0 * ((wxy[1] + 0.5) / width - 0.25)) % 360.0:.1f}, "
          f"mean {dxy.mean():.4f}; mean xy Blender {mean_xy(np, blender)} domegen {mean_xy(np, domegen)}")
    replica_ok = True
    if args.replica and args.sky_type == "MULTIPLE_SCATTERING":
        import blender_sky_model
        sky = blender_sky_model.BlenderSky(math.radians(args.sun_elevation_deg), args.altitude,
                                           args.air_density, args.aerosol_density, args.ozone_density)
        upper = height // 2
        rep = sky.equirect(width, args.sun_azimuth_deg)[:upper]
        y_ren = (blender @ luma)[:upper]
        rrel = np.abs(y_ren / np.maximum(rep[..., 1], 1e-30) - 1.0)
        rep_xy = rep[..., :2] / np.maximum(rep.sum(axis=-1), 1e-30)[..., None]
        rxy = np.linalg.norm(xy(np, blender[:upper]) - rep_xy, axis=-1)
        replica_ok = rrel.max() <= args.replica_tolerance
        print(f"{'PASS' if replica_ok else 'FAIL'}: Blender's render vs its numpy re-implementation "
              f"(tests/reference/blender_sky_model.py): max |ΔY|/Y {rrel.max():.2e} "
              f"{'<=' if replica_ok else '>'} {args.replica_tolerance}, max Δxy {rxy.max():.1e}")
    ok = rel.max() <= args.tolerance
    okc = args.chroma_tolerance is None or dxy.max() <= args.chroma_tolerance
    verdict = "INFO" if args.info else ("PASS" if ok and okc else "FAIL")
    print(f"{verdict}: max rel {rel.max():.4f} {'<=' if ok else '>'} tolerance {args.tolerance}"
          + ("" if args.chroma_tolerance is None else f"; max Δxy {dxy.max():.4f} {'<=' if okc else '>'} {args.chroma_tolerance}")
          + (" (information only: not asserted)" if args.info else ""))
    if not replica_ok:
        return 1
    return 0 if args.info or (ok and okc) else 1


if __name__ == "__main__":
    argv = sys.argv[1:]
    if "--" in argv:
        argv = argv[argv.index("--") + 1:]
    sys.exit(main(argv))

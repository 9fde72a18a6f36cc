//! The built `domegen` binary end to end: files read back with the `gltf` crate and
//! compared with the independent reference values; every bad input refused.

use crate::common;
use crate::common::domegen;
use common::reference_cases;
use std::path::{Path, PathBuf};

fn files_in(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    v.sort();
    v
}

fn colours_of(path: &Path) -> (Vec<[f32; 3]>, Vec<[f32; 3]>, serde_json::Value) {
    let glb = common::Glb::read(path);
    let (pos, col, extras) = (glb.positions(0), glb.colours(0), glb.extras(0));
    assert!(!col.is_empty(), "{}: COLOR_0", path.display());
    assert!(extras.is_object(), "{}: mesh extras", path.display());
    (pos, col, extras)
}

fn unit(p: [f32; 3]) -> [f64; 3] {
    let v = p.map(f64::from);
    let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    v.map(|c| c / l)
}

/// `--sun 45,180 --turbidity 3` with 64 segments and 16 rings puts vertices exactly at
/// the zenith, on the horizon under the sun and opposite it, and at the sun itself
/// (ring 8 = 45°, vertex 32 = 180°): their COLOR_0 must equal the independent values.
#[test]
fn colour_0_matches_the_reference_at_zenith_horizon_and_sun() {
    let dir = tempfile::tempdir().unwrap();
    let out = domegen(
        &[
            "--segments",
            "64",
            "--sun",
            "45,180",
            "--turbidity",
            "3",
            "sky.glb",
        ],
        dir.path(),
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let line = String::from_utf8(out.stdout).unwrap();
    assert!(
        line.starts_with("wrote sky.glb: 1025 vertices, 1984 triangles, "),
        "{line}"
    );
    assert_eq!(line.lines().count(), 1);

    let (pos, col, extras) = colours_of(&dir.path().join("sky.glb"));
    assert_eq!(pos.len(), 1025);
    assert_eq!(extras["model"], "preetham1999");
    assert_eq!(extras["turbidity"], 3.0);
    assert_eq!(extras["sun_zenith_deg"], 45.0);
    assert_eq!(extras["sun_azimuth_deg"], 180.0);
    assert_eq!(extras["rings"], 16);
    assert_eq!(extras["segments"], 64);
    assert_eq!(extras["radius_m"], 500.0);
    assert_eq!(extras["tonemap"], "seed");

    let cases: Vec<_> = reference_cases()
        .into_iter()
        .filter(|c| c.turbidity == 3.0 && c.sun_zenith_deg == 45.0 && c.sun_azimuth_deg == 180.0)
        .collect();
    let mut checked = 0;
    for c in &cases {
        // The vertex closest to the case's direction must sit on it exactly.
        let (best, dist) = pos
            .iter()
            .enumerate()
            .map(|(i, p)| {
                let u = unit(*p);
                let d = (0..3)
                    .map(|k| (u[k] - c.view_dir[k]).powi(2))
                    .sum::<f64>()
                    .sqrt();
                (i, d)
            })
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap();
        if dist > 1e-6 {
            continue; // the case's direction is not a vertex of this mesh
        }
        for k in 0..3 {
            assert_close!(
                col[best][k],
                c.rgb_linear[k],
                1e-6,
                "COLOR_0[{best}] ch {k} vs view ({},{})",
                c.view_zenith_deg,
                c.view_azimuth_deg
            );
        }
        checked += 1;
    }
    // zenith, sun, horizon under the sun, anti-solar horizon, horizon at 90° — at least.
    assert!(
        checked >= 4,
        "only {checked} reference directions are vertices"
    );
}

#[test]
fn texture_option_embeds_a_verified_png_without_colour_0() {
    let dir = tempfile::tempdir().unwrap();
    let out = domegen(
        &[
            "--texture",
            "64x16",
            "--sun",
            "45,180",
            "tex.glb",
            "--preview",
            "p.png",
        ],
        dir.path(),
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let (doc, buffers, images) = gltf::import(dir.path().join("tex.glb")).unwrap();
    let prim = doc.meshes().next().unwrap().primitives().next().unwrap();
    assert!(
        prim.get(&gltf::Semantic::Colors(0)).is_none(),
        "COLOR_0 would multiply the texture"
    );
    assert!(prim.get(&gltf::Semantic::TexCoords(0)).is_some());
    let mat = prim.material();
    assert!(mat.unlit());
    let info = mat
        .pbr_metallic_roughness()
        .base_color_texture()
        .expect("baseColorTexture");
    let img = &images[info.texture().source().index()];
    assert_eq!((img.width, img.height), (64, 16));
    // Texel (column 32, row 7) is centred at φ = 360·32.5/64 = 182.8125°, θ = 90·7.5/16 = 42.1875°.
    let sky =
        domegen::sky::Preetham1999::new(3.0, domegen::sky::sun_from_degrees(45.0, 180.0)).unwrap();
    let d = domegen::frame::SkyAngles::from_degrees(42.1875, 182.8125).direction();
    let want = domegen::bake::display_linear_rgb(&sky, domegen::colour::Tonemap::Seed, d);
    let i = 3 * (7 * 64 + 32);
    for k in 0..3 {
        assert_eq!(
            img.pixels[i + k],
            domegen::colour::linear_to_srgb8(want[k]),
            "channel {k}"
        );
    }
    let _ = buffers;
    let preview = image::open(dir.path().join("p.png")).unwrap();
    assert_eq!((preview.width(), preview.height()), (512, 512));
}

#[test]
fn sun_east_lands_on_plus_x_and_north_on_minus_z() {
    let dir = tempfile::tempdir().unwrap();
    for (name, sun, axis, sign) in [
        ("e.glb", "60,90", 0usize, 1.0f32),
        ("n.glb", "60,0", 2, -1.0),
    ] {
        let out = domegen(&["--segments", "32", "--sun", sun, name], dir.path());
        assert!(out.status.success());
        let (pos, col, _) = colours_of(&dir.path().join(name));
        let brightest = (0..pos.len())
            .max_by(|&a, &b| (col[a].iter().sum::<f32>()).total_cmp(&col[b].iter().sum::<f32>()))
            .unwrap();
        assert!(
            pos[brightest][axis] * sign > 0.0,
            "--sun {sun}: brightest vertex at {:?}",
            pos[brightest]
        );
    }
}

#[test]
fn colour_formats_store_the_same_sky() {
    let dir = tempfile::tempdir().unwrap();
    let mut sets = Vec::new();
    for fmt in ["float", "unorm16", "unorm8"] {
        let name = format!("{fmt}.glb");
        let out = domegen(
            &["--segments", "16", "--color-format", fmt, &name],
            dir.path(),
        );
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        sets.push(colours_of(&dir.path().join(&name)).1);
    }
    for (i, c) in sets[0].iter().enumerate() {
        for k in 0..3 {
            assert!((sets[1][i][k] - c[k]).abs() <= 0.5 / 65535.0 + 1e-7);
            assert!((sets[2][i][k] - c[k]).abs() <= 0.5 / 255.0 + 1e-7);
        }
    }
}

/// Each bad input: exit code 2, the flag named in the message, nothing written and
/// nothing overwritten.
#[test]
fn bad_input_exits_2_names_the_flag_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("keep.glb"), b"precious").unwrap();
    std::fs::create_dir(dir.path().join("adir")).unwrap();
    let cases: &[(&[&str], &str)] = &[
        (&["--segments", "2", "keep.glb"], "--segments"),
        (&["--rings", "0", "keep.glb"], "--rings"),
        (&["--sun", "95,0", "keep.glb"], "--sun"),
        (&["--sun", "-5,0", "keep.glb"], "--sun"),
        (&["--sun", "abc", "keep.glb"], "--sun"),
        (&["--sun", "30", "keep.glb"], "--sun"),
        (&["--sun", "30,400", "keep.glb"], "--sun"),
        (&["--sun", "nan,0", "keep.glb"], "--sun"),
        (&["--turbidity", "1", "keep.glb"], "--turbidity"),
        (&["--turbidity", "11", "keep.glb"], "--turbidity"),
        (&["--turbidity", "nan", "keep.glb"], "--turbidity"),
        (&["--turbidity", "inf", "keep.glb"], "--turbidity"),
        (&["--radius", "0", "keep.glb"], "--radius"),
        (&["--radius", "-1", "keep.glb"], "--radius"),
        (&["--texture", "0x0", "keep.glb"], "--texture"),
        (&["--texture", "9000x10", "keep.glb"], "--texture"),
        (&["--texture", "abc", "keep.glb"], "--texture"),
        (
            &["--segments", "65536", "--rings", "16384", "keep.glb"],
            "--segments/--rings",
        ),
        (&["--color-format", "half", "keep.glb"], "--color-format"),
        (
            &["--preview-size", "2", "--preview", "p.png", "keep.glb"],
            "--preview-size",
        ),
        (&["--segments", "abc", "keep.glb"], "--segments"),
        (&["nosuchdir/sky.glb"], "nosuchdir"),
        (&["adir"], "is a directory"),
        (&["--preview", "nosuchdir/p.png", "keep.glb"], "nosuchdir"),
    ];
    for (args, needle) in cases {
        let out = domegen(args, dir.path());
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(
            err.contains(needle),
            "{args:?}: message does not name {needle}: {err}"
        );
        assert_eq!(
            std::fs::read(dir.path().join("keep.glb")).unwrap(),
            b"precious",
            "{args:?} overwrote"
        );
        let names: Vec<_> = files_in(dir.path())
            .into_iter()
            .map(|p| p.file_name().unwrap().to_owned())
            .collect();
        assert_eq!(names.len(), 2, "{args:?} left files: {names:?}");
    }
    // The range is in the message.
    let out = domegen(&["--turbidity", "1", "x.glb"], dir.path());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("1.7 ≤ T ≤ 10") && err.contains("negative sky luminance"),
        "{err}"
    );
}

#[test]
fn success_overwrites_and_leaves_no_temporary_files() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("sky.glb"), b"old").unwrap();
    let out = domegen(&["sky.glb"], dir.path());
    assert!(out.status.success());
    let files = files_in(dir.path());
    assert_eq!(files.len(), 1, "{files:?}");
    assert_eq!(&std::fs::read(&files[0]).unwrap()[..4], b"glTF");
}

#[test]
fn help_documents_ranges_defaults_and_the_domain() {
    let out = domegen(&["--help"], Path::new("."));
    assert!(out.status.success());
    let help = String::from_utf8(out.stdout).unwrap();
    for needle in [
        "--segments",
        "[default: 64]",
        "--sun",
        "[default: 45,180]",
        "--turbidity",
        "1.7 ≤ T ≤ 10",
        "[default: 3]",
        "--radius",
        "[default: 500]",
        "--texture",
        "8192",
        "--preview",
        "preetham: 1.7 ≤ T ≤ 10; 0 ≤ θs ≤ 90",
        "north = -Z",
    ] {
        assert!(help.contains(needle), "--help lacks {needle}");
    }
}

/// `domegen completions SHELL` prints a script the shell itself accepts, and
/// `domegen man` a roff page naming every flag.
#[test]
fn completions_and_manual_pages() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for shell in ["bash", "zsh", "fish", "powershell", "elvish"] {
        let o = crate::common::domegen(&["completions", shell], d);
        assert!(
            o.status.success(),
            "{shell}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let text = String::from_utf8_lossy(&o.stdout);
        assert!(
            text.contains("segments") && text.contains("timelapse"),
            "{shell}"
        );
    }
    // bash itself loads the script and registers the completion.
    let script = d.join("domegen.bash");
    let o = crate::common::domegen(&["completions", "bash"], d);
    std::fs::write(&script, &o.stdout).unwrap();
    let bash = std::process::Command::new("bash")
        .arg("-c")
        .arg(format!(
            "source {} && complete -p domegen",
            script.display()
        ))
        .output()
        .unwrap();
    assert!(
        String::from_utf8_lossy(&bash.stdout).contains("-F _domegen domegen"),
        "{}",
        String::from_utf8_lossy(&bash.stderr)
    );
    for (args, title, flag) in [
        (&["man"][..], ".TH domegen 1", "\\-\\-segments"),
        (
            &["man", "timelapse"][..],
            ".TH domegen-timelapse 1",
            "\\-\\-lat",
        ),
    ] {
        let o = crate::common::domegen(args, d);
        assert!(o.status.success(), "{args:?}");
        let page = String::from_utf8_lossy(&o.stdout);
        assert!(
            page.contains(title),
            "{args:?}: {}",
            &page[..page.len().min(300)]
        );
        assert!(page.contains(".SH NAME") && page.contains(flag), "{args:?}");
    }
    let o = crate::common::domegen(&["completions", "tcsh"], d);
    assert_eq!(o.status.code(), Some(2));
}

/// The output line states the whole run's time: at least the sum of its parts, the
/// physical model's tables ("sky") included.
#[test]
fn the_output_line_times_the_whole_run_tables_included() {
    let dir = tempfile::tempdir().unwrap();
    let out = domegen(
        &[
            "--model",
            "physical",
            "--quality",
            "draft",
            "--sun",
            "60,90",
            "x.glb",
        ],
        dir.path(),
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let line = String::from_utf8(out.stdout).unwrap();
    let number = |after: &str| -> f64 {
        let rest = &line[line
            .find(after)
            .unwrap_or_else(|| panic!("{after}: {line}"))
            + after.len()..];
        rest.split([' ', ',', ')'])
            .next()
            .and_then(|n| n.parse().ok())
            .unwrap_or_else(|| panic!("{after}: {line}"))
    };
    let total = number(" bytes in ");
    let parts: f64 = ["(sky ", "tessellate ", "evaluate ", "encode ", "verify "]
        .iter()
        .map(|p| number(p))
        .sum();
    assert!(number("(sky ") > 0.0, "the tables take time: {line}");
    // Each figure is rounded to 0.1 ms.
    assert!(
        total + 0.3 >= parts,
        "the whole {total} ms < its parts {parts} ms: {line}"
    );
}

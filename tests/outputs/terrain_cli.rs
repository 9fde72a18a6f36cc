//! Terrain scenes through the built binary: the terrain is its own node and mesh with
//! baked COLOR_0; a dome-only run has no terrain and does no terrain work; aerial
//! perspective changes distant colours only when it is on; bad terrain input is refused.

use crate::common::{domegen, Glb};
use std::path::Path;

/// A mesh's name, POSITION and COLOR_0 as read back.
type MeshData = (String, Vec<[f32; 3]>, Vec<[f32; 3]>);

fn meshes(path: &Path) -> Vec<MeshData> {
    let glb = Glb::read(path);
    glb.mesh_names()
        .into_iter()
        .enumerate()
        .map(|(i, name)| (name, glb.positions(i), glb.colours(i)))
        .collect()
}

const SCENE: [&str; 12] = [
    "--radius",
    "30000",
    "--terrain",
    "--terrain-size",
    "40000",
    "--terrain-height",
    "0,2500",
    "--terrain-samples",
    "65",
    "--sun",
    "60,120",
    "--eye",
];

#[test]
fn terrain_is_its_own_node_with_baked_colours_and_haze() {
    let dir = tempfile::tempdir().unwrap();
    let mut a: Vec<&str> = SCENE.to_vec();
    a.extend(["0,150,0", "--preview", "view.png", "hazy.glb"]);
    let out = domegen(&a, dir.path());
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let mut b: Vec<&str> = SCENE.to_vec();
    b.extend(["0,150,0", "--no-aerial-perspective", "clear.glb"]);
    assert!(domegen(&b, dir.path()).status.success());
    let hazy = meshes(&dir.path().join("hazy.glb"));
    let clear = meshes(&dir.path().join("clear.glb"));
    assert_eq!(hazy.len(), 2);
    assert_eq!(hazy[1].0, "terrain");
    assert_eq!(hazy[1].1.len(), 65 * 65);
    assert_eq!(hazy[1].2.len(), 65 * 65);
    assert!(hazy[1]
        .2
        .iter()
        .flatten()
        .all(|c| c.is_finite() && (0.0..=1.0).contains(c)));
    // The dome is the same with or without aerial perspective on the terrain.
    assert_eq!(hazy[0].2, clear[0].2);
    assert_eq!(hazy[1].1, clear[1].1);
    // Near the eye the two agree closely; far away the haze changes the colour.
    let diff = |i: usize| {
        (0..3)
            .map(|k| (hazy[1].2[i][k] - clear[1].2[i][k]).abs())
            .fold(0.0f32, f32::max)
    };
    let dist = |i: usize| {
        let p = hazy[1].1[i];
        (p[0] * p[0] + (p[1] - 150.0) * (p[1] - 150.0) + p[2] * p[2]).sqrt()
    };
    let near = (0..hazy[1].1.len())
        .min_by(|&a, &b| dist(a).total_cmp(&dist(b)))
        .unwrap();
    let far = (0..hazy[1].1.len())
        .max_by(|&a, &b| dist(a).total_cmp(&dist(b)))
        .unwrap();
    assert!(diff(near) < 0.01, "near vertex changed by {}", diff(near));
    assert!(
        diff(far) > 0.02 && diff(far) > 3.0 * diff(near),
        "far vertex changed by {}, near by {}",
        diff(far),
        diff(near)
    );
    // --preview-size (default 512) is the perspective view's width, at 16:9.
    let view = image::open(dir.path().join("view.png")).unwrap();
    assert_eq!((view.width(), view.height()), (512, 288));
}

#[test]
fn dome_only_runs_have_no_terrain() {
    let dir = tempfile::tempdir().unwrap();
    assert!(domegen(&["plain.glb"], dir.path()).status.success());
    assert_eq!(meshes(&dir.path().join("plain.glb")).len(), 1);
}

#[test]
fn heightmap_terrain_loads_and_bad_terrain_input_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let gray = image::GrayImage::from_fn(17, 9, |x, y| image::Luma([(x * 15 + y) as u8]));
    gray.save(dir.path().join("h8.png")).unwrap();
    let gray16 = image::ImageBuffer::<image::Luma<u16>, Vec<u16>>::from_fn(5, 5, |x, y| {
        image::Luma([(x * 10000 + y) as u16])
    });
    gray16.save(dir.path().join("h16.png")).unwrap();
    image::RgbImage::new(4, 4)
        .save(dir.path().join("rgb.png"))
        .unwrap();
    std::fs::write(dir.path().join("junk.png"), b"not a png").unwrap();
    for (hm, n) in [("h8.png", 17 * 9), ("h16.png", 25)] {
        let out = domegen(
            &[
                "--heightmap",
                hm,
                "--terrain-size",
                "600",
                "--terrain-height",
                "0,50",
                "t.glb",
            ],
            dir.path(),
        );
        assert!(
            out.status.success(),
            "{hm}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert_eq!(meshes(&dir.path().join("t.glb"))[1].1.len(), n, "{hm}");
    }
    std::fs::remove_file(dir.path().join("t.glb")).unwrap();
    let cases: &[(&[&str], &str)] = &[
        (&["--heightmap", "missing.png", "x.glb"], "--heightmap"),
        (&["--heightmap", "rgb.png", "x.glb"], "--heightmap"),
        (&["--heightmap", "junk.png", "x.glb"], "--heightmap"),
        (
            &["--terrain", "--terrain-size", "0", "x.glb"],
            "--terrain-size",
        ),
        (
            &["--terrain", "--terrain-size", "-5", "x.glb"],
            "--terrain-size",
        ),
        (
            &["--terrain", "--terrain-size", "5000", "x.glb"],
            "--terrain-size/--radius",
        ),
        (
            &["--terrain", "--terrain-height", "100,0", "x.glb"],
            "--terrain-height",
        ),
        (
            &[
                "--terrain",
                "--terrain-height",
                "0,40",
                "--eye",
                "0,-10,0",
                "x.glb",
            ],
            "--eye",
        ),
        (&["--terrain", "--albedo", "2,0,0", "x.glb"], "--albedo"),
        (
            &["--terrain", "--heightmap", "h8.png", "x.glb"],
            "--terrain and --heightmap",
        ),
        (&["--eye", "0,2,0", "x.glb"], "need --terrain"),
        (
            &[
                "--terrain",
                "--view-heading",
                "nan",
                "--preview",
                "p.png",
                "x.glb",
            ],
            "--view-heading heading NaN",
        ),
        (
            &[
                "--terrain",
                "--tonemap",
                "none",
                "--texture",
                "64x16",
                "x.glb",
            ],
            "--tonemap",
        ),
    ];
    for (args, needle) in cases {
        let out = domegen(args, dir.path());
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
        assert!(!dir.path().join("x.glb").exists(), "{args:?} wrote a file");
    }
}

//! Terrain under the dome (`src/geometry/terrain/`) and its baked colours
//! (`src/aerial/`) against independent truth: small heightmaps written here with `image`,
//! planes whose normals and heights are known exactly, the grid and decimation counts,
//! and the colours over the whole domain. The aerial-perspective physics is checked in
//! `tests/models/aerial.rs`.
//!
//! The property sweep runs with a fixed, printed seed (override with
//! `DOMEGEN_PROPTEST_SEED=<u64>`).

use domegen::aerial::{bake_terrain_colours, AerialPerspective, Albedo, AlbedoRamp, Daylight};
use domegen::bake::{display_linear_rgb, Precision};
use domegen::colour::{linear_srgb_to_xyz, radiance_rgb_to_display as display_rgb};
use domegen::colour::{Display, Tonemap};
use domegen::geometry::dome::DomeSpec;
use domegen::geometry::terrain::{
    decimated_count, default_eye, eye_above_terrain, eye_inside_dome, load_heightmap,
    procedural_height_field, HeightField, TerrainError, TerrainMesh, TerrainSource, TerrainSpec,
    DEFAULT_EYE_HEIGHT_M,
};
use domegen::render::perspective::{render_perspective, PerspectiveView};
use domegen::sky::{sun_from_degrees, Preetham1999};
use domegen::Parameter;
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed, TestRunner};
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

fn sky(turbidity: f64, zenith_deg: f64, azimuth_deg: f64) -> Preetham1999 {
    Preetham1999::new(turbidity, sun_from_degrees(zenith_deg, azimuth_deg)).unwrap()
}

fn seed_display() -> Display {
    Display::from(Tonemap::Seed)
}

fn procedural(size_m: f64, range: [f64; 2], samples: u32, decimate: u32) -> TerrainMesh {
    let spec = TerrainSpec::new(
        TerrainSource::Procedural { seed: 7, samples },
        size_m,
        range,
        decimate,
    )
    .unwrap();
    TerrainMesh::new(&spec).unwrap()
}

fn flat_field(columns: u32, rows: u32, v: f64) -> HeightField {
    HeightField {
        columns,
        rows,
        samples: vec![v; (columns * rows) as usize],
    }
}

fn y_of(rgb: [f64; 3]) -> f64 {
    linear_srgb_to_xyz(rgb)[1]
}

// ---------------------------------------------------------------------------------------
// Heightmaps.

fn write_png(dir: &Path, name: &str, img: image::DynamicImage) -> PathBuf {
    let path = dir.join(name);
    img.save(&path).unwrap();
    path
}

fn spec_for(path: &Path, size: f64, range: [f64; 2], decimate: u32) -> TerrainSpec {
    TerrainSpec::new(TerrainSource::Heightmap(path.into()), size, range, decimate).unwrap()
}

#[test]
fn heightmap_8_bit_loads_with_size_orientation_and_heights() {
    let dir = tempfile::tempdir().unwrap();
    let (w, h) = (5u32, 3u32);
    let code = |r: u32, c: u32| ((r * w + c) * 255 / (w * h - 1)) as u8;
    let img = image::GrayImage::from_fn(w, h, |c, r| image::Luma([code(r, c)]));
    let path = write_png(dir.path(), "h8.png", img.into());
    let mesh = TerrainMesh::new(&spec_for(&path, 100.0, [-10.0, 90.0], 1)).unwrap();
    assert_eq!((mesh.columns, mesh.rows), (w, h));
    for r in 0..h {
        for c in 0..w {
            let p = mesh.positions[(r * w + c) as usize];
            let v = code(r, c) as f64 / 255.0;
            assert!(
                (p[1] - (-10.0 + 100.0 * v)).abs() < 1e-12,
                "({r},{c}) {p:?}"
            );
            assert!((p[0] - (-50.0 + 100.0 * c as f64 / (w - 1) as f64)).abs() < 1e-12);
            assert!((p[2] - (-50.0 + 100.0 * r as f64 / (h - 1) as f64)).abs() < 1e-12);
        }
    }
    // Row 0 is north (−Z), column 0 west (−X); code 0 and 255 hit the range exactly.
    assert_eq!(mesh.positions[0], [-50.0, -10.0, -50.0]);
    assert_eq!(mesh.positions[(w * h - 1) as usize], [50.0, 90.0, 50.0]);
    assert_eq!(mesh.min, [-50.0, -10.0, -50.0]);
    assert_eq!(mesh.max, [50.0, 90.0, 50.0]);
}

#[test]
fn heightmap_16_bit_keeps_its_resolution() {
    let dir = tempfile::tempdir().unwrap();
    let img = image::ImageBuffer::<image::Luma<u16>, Vec<u16>>::from_fn(4, 4, |c, r| {
        image::Luma([match (r, c) {
            (0, 0) => 0,
            (3, 3) => 65535,
            (1, 2) => 1,
            _ => 40_000,
        }])
    });
    let path = write_png(dir.path(), "h16.png", image::DynamicImage::ImageLuma16(img));
    let field = load_heightmap(&path).unwrap();
    assert_eq!(field.at(1, 2), 1.0 / 65535.0);
    let mesh = TerrainMesh::new(&spec_for(&path, 30.0, [100.0, 1100.0], 1)).unwrap();
    let y = |r: usize, c: usize| mesh.positions[r * 4 + c][1];
    assert_eq!(y(0, 0), 100.0);
    assert_eq!(y(3, 3), 1100.0);
    assert!(
        (y(1, 2) - (100.0 + 1000.0 / 65535.0)).abs() < 1e-12,
        "a 16-bit step survives"
    );
    assert!((y(2, 1) - (100.0 + 1000.0 * 40_000.0 / 65535.0)).abs() < 1e-9);
    // Grey + alpha: the alpha is ignored.
    let la = image::ImageBuffer::<image::LumaA<u8>, Vec<u8>>::from_fn(3, 2, |c, _| {
        image::LumaA([(c * 100) as u8, 7])
    });
    let path = write_png(dir.path(), "la8.png", image::DynamicImage::ImageLumaA8(la));
    let field = load_heightmap(&path).unwrap();
    assert_eq!(field.at(1, 2), 200.0 / 255.0);
}

fn heightmap_error(path: &Path) -> String {
    match load_heightmap(path) {
        Ok(_) => panic!("{} loaded", path.display()),
        Err(e) => {
            let msg = e.to_string();
            assert!(
                msg.contains(&path.display().to_string()),
                "names the path: {msg}"
            );
            msg
        }
    }
}

#[test]
fn bad_heightmaps_are_refused_with_the_path_and_the_reason() {
    let dir = tempfile::tempdir().unwrap();
    let rgb = image::RgbImage::from_pixel(4, 4, image::Rgb([10, 20, 30]));
    let path = write_png(dir.path(), "colour.png", rgb.into());
    let msg = heightmap_error(&path);
    assert!(
        msg.contains("not greyscale") && msg.contains("Rgb8"),
        "{msg}"
    );

    let msg = heightmap_error(&dir.path().join("missing.png"));
    assert!(msg.contains("cannot open"), "{msg}");

    let text = dir.path().join("notes.png");
    std::fs::write(&text, "this is not an image\n").unwrap();
    let msg = heightmap_error(&text);
    assert!(msg.contains("not an image"), "{msg}");

    // A PNG signature followed by garbage.
    let broken = dir.path().join("broken.png");
    std::fs::write(&broken, b"\x89PNG\r\n\x1a\nxxxxxxxxxxxxxxxxxxxx").unwrap();
    let msg = heightmap_error(&broken);
    assert!(msg.contains("cannot decode"), "{msg}");

    // A directory.
    let msg = heightmap_error(dir.path());
    assert!(msg.contains("heightmap"), "{msg}");

    // Too small for a grid.
    let thin = image::GrayImage::from_pixel(1, 5, image::Luma([3]));
    let path = write_png(dir.path(), "thin.png", thin.into());
    match load_heightmap(&path) {
        Err(TerrainError::Parameter(p)) => {
            assert_eq!(p.parameter, Parameter::HeightmapSize)
        }
        other => panic!("{other:?}"),
    }
}

fn invalid(r: Result<TerrainSpec, TerrainError>) -> (Parameter, String) {
    match r {
        Err(TerrainError::Parameter(p)) => (p.parameter, p.to_string()),
        other => panic!("expected an invalid parameter, got {other:?}"),
    }
}

#[test]
fn bad_sizes_ranges_and_steps_are_refused() {
    let src = || TerrainSource::Procedural {
        seed: 1,
        samples: 33,
    };
    for size in [0.0, -5.0, f64::NAN, f64::INFINITY, 1e-9, 2e7] {
        let (p, msg) = invalid(TerrainSpec::new(src(), size, [0.0, 10.0], 1));
        assert_eq!(p, Parameter::TerrainSize, "{msg}");
        assert!(msg.contains("allowed range"), "{msg}");
    }
    let (p, msg) = invalid(TerrainSpec::new(src(), 100.0, [50.0, 10.0], 1));
    assert_eq!(p, Parameter::TerrainHeightRange);
    assert!(msg.contains("inverted"), "{msg}");
    for range in [[f64::NAN, 1.0], [-5000.0, 0.0], [0.0, 20_000.0]] {
        let (p, _) = invalid(TerrainSpec::new(src(), 100.0, range, 1));
        assert_eq!(p, Parameter::TerrainHeightRange);
    }
    let (p, _) = invalid(TerrainSpec::new(src(), 100.0, [0.0, 1.0], 0));
    assert_eq!(p, Parameter::Decimate);
    let (p, _) = invalid(TerrainSpec::new(
        TerrainSource::Procedural {
            seed: 1,
            samples: 1,
        },
        100.0,
        [0.0, 1.0],
        1,
    ));
    assert_eq!(p, Parameter::TerrainSamples);
    // A flat range is allowed.
    assert!(TerrainSpec::new(src(), 100.0, [5.0, 5.0], 1).is_ok());
}

#[test]
fn terrain_larger_than_the_dome_is_refused() {
    // A square of side S reaches S/√2 at its corners.
    let flat = flat_field(9, 9, 0.0);
    let fits = TerrainMesh::from_height_field(&flat, 700.0, [0.0, 0.0], 1).unwrap();
    assert!(
        fits.check_inside_dome(500.0).is_ok(),
        "700/√2 = 495 m < 500 m"
    );
    let big = TerrainMesh::from_height_field(&flat, 1000.0, [0.0, 0.0], 1).unwrap();
    match big.check_inside_dome(500.0) {
        Err(e @ TerrainError::OutsideDome { distance_m, .. }) => {
            assert!((distance_m - 500.0 * 2f64.sqrt()).abs() < 1e-9);
            let msg = e.to_string();
            assert!(msg.contains("500") && msg.contains("radius"), "{msg}");
        }
        other => panic!("{other:?}"),
    }
    // A mountain poking through the top of the dome.
    let mut field = flat_field(9, 9, 0.0);
    field.samples[4 * 9 + 4] = 1.0;
    let tall = TerrainMesh::from_height_field(&field, 100.0, [0.0, 600.0], 1).unwrap();
    assert!(tall.check_inside_dome(500.0).is_err());
    // Ground below the horizon plane counts by its horizontal distance.
    let low = TerrainMesh::from_height_field(&flat, 700.0, [-900.0, -900.0], 1).unwrap();
    assert!(low.check_inside_dome(500.0).is_ok());
}

#[test]
fn an_eye_inside_the_ground_is_refused() {
    let terrain = procedural(2000.0, [100.0, 400.0], 65, 1);
    let eye = default_eye(&terrain);
    let ground = terrain.height_at(0.0, 0.0).unwrap();
    assert!((eye[1] - ground - DEFAULT_EYE_HEIGHT_M).abs() < 1e-12);
    assert!(eye_above_terrain(&terrain, eye).is_ok());
    let sky = sky(3.0, 45.0, 180.0);
    for bad in [
        [0.0, ground - 1.0, 0.0],
        [0.0, ground, 0.0],
        [
            300.0,
            terrain.height_at(300.0, -200.0).unwrap() - 0.5,
            -200.0,
        ],
        [f64::NAN, 500.0, 0.0],
    ] {
        let err = eye_above_terrain(&terrain, bad).unwrap_err();
        assert!(
            matches!(
                err,
                TerrainError::Parameter(domegen::ParameterError {
                    parameter: Parameter::Eye,
                    ..
                })
            ),
            "{err:?}"
        );
        // And the bake refuses it too, before any work.
        let baked = bake_terrain_colours(
            &sky,
            seed_display(),
            &terrain,
            bad,
            &Albedo::default(),
            true,
        );
        assert!(baked.is_err());
        let msg = err.to_string();
        assert!(msg.contains("eye"), "{msg}");
    }
    // Beside the terrain there is no ground under the eye.
    assert!(eye_above_terrain(&terrain, [1500.0, 0.0, 0.0]).is_ok());
    assert!(eye_inside_dome(eye, 1500.0).is_ok());
    assert!(eye_inside_dome([0.0, 2000.0, 0.0], 1500.0).is_err());
    // A bad albedo is refused.
    let baked = bake_terrain_colours(
        &sky,
        seed_display(),
        &terrain,
        eye,
        &Albedo::Constant([0.5, 1.5, 0.5]),
        false,
    );
    assert!(baked.is_err());
}

// ---------------------------------------------------------------------------------------
// Geometry.

#[test]
fn triangles_face_up_counter_clockwise_from_above() {
    let terrain = procedural(5000.0, [0.0, 1500.0], 97, 1);
    for t in terrain.indices.chunks_exact(3) {
        let [a, b, c] = [0, 1, 2].map(|k| terrain.positions[t[k] as usize]);
        // Seen from above: screen x = east = +x, screen up = north = −z.
        let (ax, ay) = (a[0], -a[2]);
        let (bx, by) = (b[0], -b[2]);
        let (cx, cy) = (c[0], -c[2]);
        let signed_area = (bx - ax) * (cy - ay) - (cx - ax) * (by - ay);
        assert!(signed_area > 0.0, "triangle {t:?} is clockwise from above");
        // Its geometric normal points up.
        let u = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
        let v = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
        assert!(u[2] * v[0] - u[0] * v[2] > 0.0);
    }
}

#[test]
fn normals_are_unit_up_and_exact_on_a_plane() {
    let terrain = procedural(3000.0, [0.0, 800.0], 65, 2);
    for n in &terrain.normals {
        let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        assert!((len - 1.0).abs() < 1e-12 && n[1] > 0.0, "{n:?}");
    }
    // A tilted plane h = 0.3 x − 0.2 z + c: central differences are exact, normal
    // ∝ (−0.3, 1, 0.2). Build its samples in [0, 1] over a 100 m square, range [0, 100].
    let (w, h) = (11u32, 7u32);
    let size = 100.0;
    let plane = |x: f64, z: f64| 50.0 + 0.3 * x - 0.2 * z;
    let mut samples = Vec::new();
    for r in 0..h {
        for c in 0..w {
            let x = -50.0 + size * c as f64 / (w - 1) as f64;
            let z = -50.0 + size * r as f64 / (h - 1) as f64;
            samples.push(plane(x, z) / 100.0);
        }
    }
    let field = HeightField {
        columns: w,
        rows: h,
        samples,
    };
    for k in [1, 3] {
        let mesh = TerrainMesh::from_height_field(&field, size, [0.0, 100.0], k).unwrap();
        let norm = (0.09f64 + 1.0 + 0.04).sqrt();
        let want = [-0.3 / norm, 1.0 / norm, 0.2 / norm];
        for n in &mesh.normals {
            for i in 0..3 {
                assert!((n[i] - want[i]).abs() < 1e-12, "{n:?} vs {want:?}");
            }
        }
        // The surface lookup is exact on the plane, between vertices too.
        for (x, z) in [(0.0, 0.0), (12.3, -40.1), (-49.9, 49.9), (50.0, -50.0)] {
            let y = mesh.height_at(x, z).unwrap();
            assert!((y - plane(x, z)).abs() < 1e-9, "({x},{z}): {y}");
        }
        assert_eq!(mesh.height_at(50.1, 0.0), None);
    }
}

#[test]
fn counts_follow_the_grid_and_decimation() {
    for (w, h, k, want_c, want_r) in [
        (17, 17, 1, 17, 17),
        (17, 17, 4, 5, 5),
        (18, 9, 4, 6, 3),
        (5, 5, 100, 2, 2),
        (2, 2, 1, 2, 2),
        (33, 10, 3, 12, 4),
    ] {
        let field = flat_field(w, h, 0.5);
        let mesh = TerrainMesh::from_height_field(&field, 10.0, [0.0, 1.0], k).unwrap();
        assert_eq!((mesh.columns, mesh.rows), (want_c, want_r), "{w}x{h} k {k}");
        assert_eq!(
            (decimated_count(w, k), decimated_count(h, k)),
            (want_c, want_r)
        );
        assert_eq!(mesh.vertex_count(), (want_c * want_r) as usize);
        assert_eq!(
            mesh.triangle_count(),
            (2 * (want_c - 1) * (want_r - 1)) as usize
        );
        let mut used = vec![false; mesh.vertex_count()];
        for &i in &mesh.indices {
            used[i as usize] = true;
        }
        assert!(used.iter().all(|&u| u), "every vertex is used");
        // The footprint stays exact: the last row and column are kept.
        assert_eq!(
            (mesh.min[0], mesh.max[0], mesh.min[2], mesh.max[2]),
            (-5.0, 5.0, -5.0, 5.0)
        );
        assert_eq!(mesh.fits_u16_indices(), mesh.vertex_count() <= 65535);
    }
}

#[test]
fn bounds_are_exact_f32_and_span_the_range() {
    let terrain = procedural(1234.5, [-37.25, 812.125], 129, 1);
    let p32 = terrain.positions_f32();
    for k in 0..3 {
        let lo = p32.iter().map(|p| p[k]).fold(f32::INFINITY, f32::min);
        let hi = p32.iter().map(|p| p[k]).fold(f32::NEG_INFINITY, f32::max);
        assert_eq!((terrain.min[k], terrain.max[k]), (lo, hi), "axis {k}");
    }
    assert_eq!(
        (terrain.min[1], terrain.max[1]),
        (-37.25, 812.125),
        "procedural spans the range"
    );
}

#[test]
fn procedural_terrain_is_deterministic_per_seed() {
    let a = procedural_height_field(42, 65);
    let b = procedural_height_field(42, 65);
    assert_eq!(a, b, "same seed, same bits");
    let c = procedural_height_field(43, 65);
    let differing = a
        .samples
        .iter()
        .zip(&c.samples)
        .filter(|(x, y)| x != y)
        .count();
    assert!(
        differing > a.samples.len() * 9 / 10,
        "seeds 42 and 43 differ in {differing}"
    );
    let lo = a.samples.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = a.samples.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    assert_eq!((lo, hi), (0.0, 1.0));
    // Rolling ground at the centre, mountains toward the rim.
    let n = 65usize;
    let centre: f64 = (28..37)
        .flat_map(|r| (28..37).map(move |c| (r, c)))
        .map(|(r, c)| a.samples[r * n + c])
        .sum::<f64>()
        / 81.0;
    let rim: f64 = (0..n)
        .map(|c| a.samples[c] + a.samples[(n - 1) * n + c])
        .sum::<f64>()
        / (2 * n) as f64;
    assert!(centre < rim, "centre {centre} vs rim {rim}");
    // Known bits for seed 42 (debug and release builds alike) guard against silent
    // changes of the generator: a README demo must stay the same terrain.
    assert_eq!(a.at(10, 20).to_bits(), 0x3fed_c9b1_7384_88f9);
    assert_eq!(a.at(32, 32).to_bits(), 0x3f6c_b71b_27c1_3e67);
    let sum: f64 = a.samples.iter().sum();
    assert_eq!(sum.to_bits(), 0x40a0_7b39_21ee_c2aa);
}

#[test]
fn albedo_ramp_puts_rock_on_slopes_and_snow_up_high() {
    let ramp = AlbedoRamp::default();
    let a = Albedo::Ramp(ramp);
    let up = [0.0, 1.0, 0.0];
    let steep = [0.0, 40f64.to_radians().cos(), -40f64.to_radians().sin()];
    let cliff = [70f64.to_radians().sin(), 70f64.to_radians().cos(), 0.0];
    assert_eq!(a.at(0.1, up), ramp.grass);
    assert_eq!(a.at(0.95, up), ramp.snow);
    assert_eq!(a.at(0.1, cliff), ramp.rock);
    assert_eq!(
        a.at(0.95, cliff),
        ramp.rock,
        "snow does not stick to cliffs"
    );
    let mid = a.at(0.1, steep);
    for c in 0..3 {
        let (g, r) = (ramp.grass[c], ramp.rock[c]);
        assert!(mid[c] >= g.min(r) && mid[c] <= g.max(r));
    }
    assert!(a.check().is_ok());
    assert!(Albedo::Constant([0.2, -0.1, 0.2]).check().is_err());
}

// ---------------------------------------------------------------------------------------
// The whole domain.

#[test]
fn colours_are_finite_and_in_range_over_the_domain() {
    let seed = crate::common::proptest_seed("terrain sweep", 0x7E44_A1A1_1999);
    let mut runner = TestRunner::new(Config {
        cases: 3000,
        rng_seed: RngSeed::Fixed(seed),
        failure_persistence: None,
        ..Config::default()
    });
    let tonemaps = [Tonemap::Seed, Tonemap::Reinhard, Tonemap::AcesFilmic];
    let strategy = (
        prop_oneof![Just(0.0), Just(90.0), 0.0..=90.0f64],
        -360.0..=360.0f64,
        prop_oneof![Just(1.7), Just(10.0), 1.7..=10.0f64],
        (
            -20_000.0..20_000.0f64,
            -1000.0..10_000.0f64,
            -20_000.0..20_000.0f64,
        ),
        (-1000.0..10_000.0f64, 0.0..1.0f64),
        (0usize..3, -4.0..4.0f64),
        (0.0..1.0f64, 0.0..1.0f64, 0.0..1.0f64),
    );
    let result = runner.run(
        &strategy,
        |(zen, azi, t, (px, py, pz), (ey, nx), (tm, ev), rho)| {
            let sky = sky(t, zen, azi);
            let display = Display {
                tonemap: tonemaps[tm],
                exposure_ev: ev,
            };
            let day = Daylight::new(&sky);
            let n = {
                let len = (nx * nx + 1.0).sqrt();
                [nx / len, 1.0 / len, 0.0]
            };
            let l0 = day.lit_albedo([rho.0, rho.1, rho.2], n);
            let aerial = AerialPerspective::new(&sky);
            let eye = [0.0, ey, 0.0];
            let p = [px, py, pz];
            let path = aerial.path(eye, p);
            for c in 0..3 {
                prop_assert!(path.transmittance[c] > 0.0 || y_of(path.in_scattering) > 0.0);
                prop_assert!(path.transmittance[c] <= 1.0 && path.transmittance[c] >= 0.0);
                prop_assert!(path.in_scattering[c].is_finite() && l0[c].is_finite());
                prop_assert!(l0[c] >= 0.0, "lit albedo {l0:?}");
            }
            let l = aerial.apply(eye, p, l0);
            for rgb in [display_rgb(display, l), display_rgb(display, l0)] {
                for v in rgb {
                    prop_assert!(
                        v.is_finite() && (0.0..=1.0).contains(&v),
                        "{rgb:?} from {l:?}"
                    );
                }
            }
            Ok(())
        },
    );
    if let Err(e) = result {
        panic!("terrain sweep failed with seed {seed}: {e}");
    }
    // Whole bakes at the corners of the domain.
    let terrain = procedural(20_000.0, [0.0, 2500.0], 65, 1);
    let eye = default_eye(&terrain);
    for t in [1.7, 3.0, 10.0] {
        for zen in [0.0, 45.0, 80.0, 90.0] {
            let sky = sky(t, zen, 135.0);
            for aerial in [true, false] {
                let colours = bake_terrain_colours(
                    &sky,
                    seed_display(),
                    &terrain,
                    eye,
                    &Albedo::default(),
                    aerial,
                )
                .unwrap();
                assert_eq!(colours.len(), terrain.vertex_count());
                for c in colours.iter().flatten() {
                    assert!(
                        c.is_finite() && (0.0..=1.0).contains(c),
                        "T {t} θs {zen}: {c}"
                    );
                }
            }
        }
    }
}

// ---------------------------------------------------------------------------------------
// The perspective preview.

#[test]
fn perspective_view_shows_baked_terrain_below_and_the_dome_above() {
    let sky = sky(3.0, 50.0, 180.0);
    let display = seed_display();
    // A flat 2 km terrain at y = 0 in one colour, seen from 10 m looking south, level.
    let terrain =
        TerrainMesh::from_height_field(&flat_field(9, 9, 0.0), 2000.0, [0.0, 0.0], 1).unwrap();
    let colour = [0.2f32, 0.4, 0.1];
    let colours = vec![colour; terrain.vertex_count()];
    let eye = [0.0, 10.0, 0.0];
    let view = PerspectiveView {
        width: 64,
        height: 48,
        heading: PI,
        pitch: 0.0,
        horizontal_fov: 60f64.to_radians(),
        supersample: 1,
    };
    let img = render_perspective(&sky, display, &terrain, &colours, eye, view).unwrap();
    assert_eq!(img.dimensions(), (64, 48));
    // Bottom rows: the terrain's colour, sRGB-encoded.
    let want = colour.map(|c| domegen::colour::linear_to_srgb8(c as f64));
    assert_eq!(img.get_pixel(32, 47).0, want);
    assert_eq!(img.get_pixel(5, 40).0, want);
    // Top row, centre column: the dome's colour toward that pixel's direction.
    let tan_x = 30f64.to_radians().tan();
    let tan_y = tan_x * 48.0 / 64.0;
    let (nx, ny) = (2.0 * 32.5 / 64.0 - 1.0, 1.0 - 2.0 * 0.5 / 48.0);
    // Looking south: forward +Z, right −X, up +Y.
    let d = [-nx * tan_x, ny * tan_y, 1.0];
    let len = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
    let d = d.map(|c| c / len);
    let sky_rgb = display_linear_rgb(&sky, display, d).map(domegen::colour::linear_to_srgb8);
    assert_eq!(img.get_pixel(32, 0).0, sky_rgb);
    // Bad views are refused.
    for bad in [
        PerspectiveView { width: 0, ..view },
        PerspectiveView {
            supersample: 9,
            ..view
        },
        PerspectiveView {
            horizontal_fov: PI,
            ..view
        },
        PerspectiveView { pitch: 1.6, ..view },
    ] {
        let err = render_perspective(&sky, display, &terrain, &colours, eye, bad).unwrap_err();
        assert!(
            matches!(
                err,
                TerrainError::Parameter(domegen::ParameterError {
                    parameter: Parameter::View,
                    ..
                })
            ),
            "{err:?}"
        );
    }
}

/// The library refuses, like the CLI, an output that is the heightmap it reads: by
/// path, through a symlink, or as a hard link; the heightmap is left as it was.
#[test]
fn no_output_of_a_dome_replaces_its_heightmap() {
    use domegen::bake::ColourEncoding;
    use domegen::{write, DomeSettings, Parts, TerrainRequest};
    use domegen::{PreviewOutput, Run};
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let img = image::GrayImage::from_fn(9, 9, |c, r| image::Luma([(r * 9 + c) as u8]));
    let hm = write_png(d, "h.png", img.into());
    let bytes = std::fs::read(&hm).unwrap();
    std::os::unix::fs::symlink("h.png", d.join("link.png")).unwrap();
    std::fs::hard_link(&hm, d.join("hard.png")).unwrap();
    let sky = Preetham1999::new(3.0, sun_from_degrees(40.0, 120.0)).unwrap();
    let settings = DomeSettings {
        dome: DomeSpec::new(8, None, 500.0, false).unwrap(),
        texture: None,
        colour_encoding: ColourEncoding::Float,
        tonemap: Tonemap::Seed,
        exposure_ev: 0.0,
        precision: Precision::F32,
    };
    let run = |dome: &str, preview: Option<&str>| {
        let mut run = Run::dome(d.join(dome)).with_parts(Parts {
            terrain: Some(TerrainRequest {
                spec: spec_for(&hm, 300.0, [0.0, 20.0], 1),
                eye: None,
                albedo: Default::default(),
                aerial_perspective: true,
                view_heading: 0.0,
            }),
            ..Parts::default()
        });
        if let Some(p) = preview {
            run = run.with(PreviewOutput {
                path: d.join(p),
                side: 64,
            });
        }
        run
    };
    for (dome, preview) in [
        ("h.png", None),
        ("sky.glb", Some("h.png")),
        ("sky.glb", Some("link.png")),
        ("hard.png", None),
    ] {
        let e = write(&sky, &settings, &run(dome, preview)).unwrap_err();
        let msg = e.to_string();
        assert!(e.is_usage(), "{msg}");
        assert!(
            msg.contains("is the heightmap input") && msg.contains("never replaces an input"),
            "{dome} {preview:?}: {msg}"
        );
        assert_eq!(std::fs::read(&hm).unwrap(), bytes, "{dome} {preview:?}");
        assert!(!d.join("sky.glb").exists());
    }
    write(&sky, &settings, &run("sky.glb", Some("p.png"))).unwrap();
    assert_eq!(std::fs::read(&hm).unwrap(), bytes);
}

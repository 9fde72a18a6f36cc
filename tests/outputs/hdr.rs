//! Exposure, tone maps, HDR domes and environment maps (issue: exposure control and
//! HDR output): values against the model's luminance, +1 EV doubling, layout of the
//! equirectangular map, and refusal of bad input.

use crate::common::domegen;
use domegen::bake::environment::{bake_environment, EnvironmentSpec};
use domegen::bake::{Precision, TextureSpec};
use domegen::colour::{srgb_to_linear, xyz_to_linear_srgb, Display, Tonemap, XYZ_TO_LINEAR_SRGB};
use domegen::frame::SkyAngles;
use domegen::sky::{sun_from_degrees, Preetham1999};

/// Luminance of linear sRGB through the inverse of the conventions' XYZ → RGB matrix.
fn luminance_of(rgb: [f64; 3]) -> f64 {
    let m = XYZ_TO_LINEAR_SRGB;
    // Row 2 of m⁻¹ by cofactors: Y = (C₁₀ r + C₁₁ g + C₁₂ b) / det with the adjugate.
    let det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
        - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
        + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
    let inv_row1 = [
        -(m[1][0] * m[2][2] - m[1][2] * m[2][0]) / det,
        (m[0][0] * m[2][2] - m[0][2] * m[2][0]) / det,
        -(m[0][0] * m[1][2] - m[0][2] * m[1][0]) / det,
    ];
    let y = inv_row1[0] * rgb[0] + inv_row1[1] * rgb[1] + inv_row1[2] * rgb[2];
    // Self-check of the inverse: a pure-Y XYZ comes back.
    let back = xyz_to_linear_srgb([0.0, 1.0, 0.0]);
    assert!(
        ((inv_row1[0] * back[0] + inv_row1[1] * back[1] + inv_row1[2] * back[2]) - 1.0).abs()
            < 1e-12
    );
    y
}

#[test]
fn environment_map_holds_the_models_luminance_in_kcd() {
    let sky = Preetham1999::new(3.0, sun_from_degrees(50.0, 120.0)).unwrap();
    for ev in [0.0, 1.5] {
        let spec = EnvironmentSpec::new(256, 0.0, ev).unwrap();
        let (img, ground) = bake_environment(&sky, spec, Precision::F32, None);
        assert_eq!(img.dimensions(), (256, 128));
        assert_eq!(ground, [0.0; 3], "ρ = 0 gives a black ground");
        let mut checked = 0;
        for row in (0..64).step_by(7) {
            for col in (0..256).step_by(13) {
                let p = img.get_pixel(col, row).0.map(f64::from);
                if p.contains(&0.0) {
                    continue; // a clamped channel changes Y
                }
                let d = spec.pixel_angles(col, row).direction();
                let want = sky.yxy(d).luminance * 2f64.powf(ev);
                let got = luminance_of(p);
                assert_close!(got, want, 2e-5, "Y at pixel ({col},{row}), EV {ev}");
                checked += 1;
            }
        }
        assert!(checked > 100, "{checked}");
        for p in img.rows().skip(64).flatten() {
            assert_eq!(p.0, [0.0; 3]);
        }
    }
}

#[test]
fn plus_one_ev_doubles_linear_output() {
    let sky = Preetham1999::new(5.0, sun_from_degrees(70.0, 300.0)).unwrap();
    let a = bake_environment(
        &sky,
        EnvironmentSpec::new(64, 0.3, 0.0).unwrap(),
        Precision::F32,
        None,
    )
    .0;
    let b = bake_environment(
        &sky,
        EnvironmentSpec::new(64, 0.3, 1.0).unwrap(),
        Precision::F32,
        None,
    )
    .0;
    for (p, q) in a.pixels().zip(b.pixels()) {
        for k in 0..3 {
            assert_eq!(q.0[k], 2.0 * p.0[k]);
        }
    }
    // Before an LDR curve, +1 EV is the curve of twice the luminance.
    let y = sky
        .yxy(SkyAngles::from_degrees(30.0, 10.0).direction())
        .luminance;
    for t in [Tonemap::Seed, Tonemap::Reinhard, Tonemap::AcesFilmic] {
        let plus = Display {
            tonemap: t,
            exposure_ev: 1.0,
        }
        .map_luminance(y);
        assert_close!(plus, t.curve(2.0 * y / 25.0), 1e-15, "{t:?}");
    }
}

#[test]
fn ground_reflects_the_skys_irradiance() {
    let sky = Preetham1999::new(3.0, sun_from_degrees(40.0, 200.0)).unwrap();
    let rho = 0.25;
    let (_, ground) = bake_environment(
        &sky,
        EnvironmentSpec::new(512, rho, 0.0).unwrap(),
        Precision::F32,
        None,
    );
    // Independent quadrature of E = ∫ L cos θ dω in f64 on a different grid.
    let hdr = Display {
        tonemap: Tonemap::None,
        exposure_ev: 0.0,
    };
    let (nt, np) = (180, 360);
    let mut e = [0.0; 3];
    for i in 0..nt {
        let theta = (i as f64 + 0.5) / nt as f64 * std::f64::consts::FRAC_PI_2;
        for j in 0..np {
            let phi = (j as f64 + 0.5) / np as f64 * std::f64::consts::TAU;
            let l = domegen::bake::display_linear_rgb(
                &sky,
                hdr,
                SkyAngles {
                    zenith: theta,
                    azimuth: phi,
                }
                .direction(),
            );
            let w = theta.cos()
                * theta.sin()
                * (std::f64::consts::FRAC_PI_2 / nt as f64)
                * (std::f64::consts::TAU / np as f64);
            for k in 0..3 {
                e[k] += l[k] * w;
            }
        }
    }
    for k in 0..3 {
        assert_close!(
            ground[k],
            rho * e[k] / std::f64::consts::PI,
            3e-3,
            "ground ch {k}"
        );
    }
}

#[test]
fn north_is_at_a_quarter_of_the_width_and_east_at_the_centre() {
    for (azimuth, column_fraction) in [(0.0, 0.25), (90.0, 0.5), (180.0, 0.75)] {
        let sky = Preetham1999::new(3.0, sun_from_degrees(60.0, azimuth)).unwrap();
        let spec = EnvironmentSpec::new(360, 0.0, 0.0).unwrap();
        let (img, _) = bake_environment(&sky, spec, Precision::F32, None);
        let row = (60.0 / 180.0 * 180.0) as u32; // θ = 60° row
        let brightest = (0..360)
            .max_by(|&a, &b| img.get_pixel(a, row).0[1].total_cmp(&img.get_pixel(b, row).0[1]))
            .unwrap();
        let want = (column_fraction * 360.0) as i64;
        assert!(
            (brightest as i64 - want).abs() <= 1,
            "sun at {azimuth}°: brightest column {brightest}, want ≈ {want}"
        );
    }
}

#[test]
fn hdr_dome_emits_the_sky_through_emissive_strength() {
    let dir = tempfile::tempdir().unwrap();
    let out = domegen(
        &[
            "--tonemap",
            "none",
            "--texture",
            "128x32",
            "--sun",
            "60,90",
            "--exposure",
            "-1",
            "hdr.glb",
        ],
        dir.path(),
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let (doc, _, images) = gltf::import(dir.path().join("hdr.glb")).unwrap();
    let mesh = doc.meshes().next().unwrap();
    let extras: serde_json::Value =
        serde_json::from_str(mesh.extras().as_ref().unwrap().get()).unwrap();
    assert_eq!(extras["tonemap"], "none");
    assert_eq!(extras["exposure_ev"], -1.0);
    assert_eq!(extras["hdr"]["unit"], "kcd/m2");
    let strength = extras["hdr"]["emissive_strength"].as_f64().unwrap();
    let prim = mesh.primitives().next().unwrap();
    assert!(prim.get(&gltf::Semantic::Colors(0)).is_none());
    let mat = prim.material();
    assert!(!mat.unlit());
    assert_eq!(mat.emissive_strength().unwrap() as f64, strength);
    assert_eq!(
        mat.pbr_metallic_roughness().base_color_factor(),
        [0.0, 0.0, 0.0, 1.0]
    );
    let img = &images[mat.emissive_texture().unwrap().texture().source().index()];
    assert!(
        img.pixels.contains(&255),
        "normalised to the brightest channel"
    );
    let sky = Preetham1999::new(3.0, sun_from_degrees(60.0, 90.0)).unwrap();
    let spec = TextureSpec::new(128, 32).unwrap();
    let mut checked = 0;
    for (row, col) in [(2u32, 10u32), (16, 30), (30, 64), (8, 100), (20, 120)] {
        let i = 3 * (row * 128 + col) as usize;
        let emitted: Vec<f64> = (0..3)
            .map(|k| srgb_to_linear(img.pixels[i + k] as f64 / 255.0) * strength)
            .collect();
        let d = domegen::bake::texel_angles(spec, col, row).direction();
        let want = domegen::bake::display_linear_rgb(
            &sky,
            Display {
                tonemap: Tonemap::None,
                exposure_ev: -1.0,
            },
            d,
        );
        for k in 0..3 {
            // 8-bit sRGB steps: < 0.5 code ≈ 0.5/255 · 2.4 · c^(1/2.4)…; bound by 1 % of the max + 0.5 % of strength.
            assert!(
                (emitted[k] - want[k]).abs() <= 0.01 * want[k] + 0.005 * strength,
                "texel ({col},{row}) ch {k}: {} vs {}",
                emitted[k],
                want[k]
            );
        }
        checked += 1;
    }
    assert_eq!(checked, 5);
    let ext: Vec<&str> = doc.extensions_used().collect();
    assert!(
        ext.contains(&"KHR_materials_emissive_strength") && ext.contains(&"KHR_materials_specular"),
        "{ext:?}"
    );
    assert_eq!(doc.extensions_required().count(), 0);
}

#[test]
fn environment_files_round_trip_and_bad_input_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    for name in ["env.hdr", "env.exr"] {
        let out = domegen(
            &[
                "--env",
                name,
                "--env-width",
                "64",
                "--ground-albedo",
                "0.2",
                "d.glb",
            ],
            dir.path(),
        );
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let img = image::open(dir.path().join(name)).unwrap().into_rgb32f();
        assert_eq!(img.dimensions(), (64, 32));
        assert!(img.get_pixel(16, 31).0[2] > 0.0, "albedo 0.2 ground is lit");
    }
    let cases: &[(&[&str], &str)] = &[
        (&["--env", "env.png", "x.glb"], "--env"),
        (
            &["--env", "e.hdr", "--env-width", "15", "x.glb"],
            "--env-width",
        ),
        (
            &["--env", "e.hdr", "--env-width", "100000", "x.glb"],
            "--env-width",
        ),
        (
            &["--env", "e.hdr", "--ground-albedo", "1.5", "x.glb"],
            "--ground-albedo",
        ),
        (&["--exposure", "30", "x.glb"], "--exposure"),
        (&["--exposure", "nan", "x.glb"], "--exposure"),
        (&["--tonemap", "none", "x.glb"], "--tonemap"),
        (&["--tonemap", "filmic", "x.glb"], "--tonemap"),
        (&["--env", "nodir/e.exr", "x.glb"], "nodir"),
    ];
    for (args, needle) in cases {
        let out = domegen(args, dir.path());
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
        assert!(!dir.path().join("x.glb").exists() && !dir.path().join("e.hdr").exists());
    }
}

#[test]
fn ldr_tonemaps_write_valid_domes() {
    let dir = tempfile::tempdir().unwrap();
    for t in ["seed", "reinhard", "aces"] {
        let name = format!("{t}.glb");
        let out = domegen(
            &[
                "--tonemap",
                t,
                "--exposure",
                "0.5",
                "--segments",
                "16",
                &name,
            ],
            dir.path(),
        );
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
}

//! Numerical robustness over the whole valid domain (1.7 ≤ T ≤ 10, 0 ≤ θs ≤ 90°, any
//! φs, every view direction of the upper hemisphere including the horizon itself), the
//! named hard cases, and refusal of everything outside the domain.
//!
//! Property tests run with a fixed, printed seed (override with
//! `DOMEGEN_PROPTEST_SEED=<u64>`), so a failure is reproducible from the log.

use domegen::bake::{
    bake_texture, bake_vertex_colours, display_linear_rgb, Precision, TextureSpec,
};
use domegen::colour::{xyy_to_xyz, xyz_to_linear_srgb, Tonemap, Yxy};
use domegen::frame::{angle_between, SkyAngles};
use domegen::geometry::dome::{DomeMesh, DomeSpec};
use domegen::sky::preetham::PerezCoefficients;
use domegen::sky::{sun_from_degrees, Preetham1999};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed, TestRunner};
use std::f64::consts::{FRAC_PI_2, PI, TAU};
use std::sync::atomic::{AtomicUsize, Ordering};

/// Runs a property over `cases` samples with the printed seed; returns how many ran.
fn check<S: Strategy>(
    name: &str,
    cases: u32,
    strategy: S,
    test: impl Fn(S::Value) -> Result<(), TestCaseError>,
) -> usize
where
    S::Value: std::fmt::Debug,
{
    let seed = crate::common::proptest_seed(&format!("{name}: {cases} cases"), 0x5EED_D0E5_1999);
    let mut runner = TestRunner::new(Config {
        cases,
        rng_seed: RngSeed::Fixed(seed),
        failure_persistence: None,
        ..Config::default()
    });
    let ran = AtomicUsize::new(0);
    let result = runner.run(&strategy, |v| {
        ran.fetch_add(1, Ordering::Relaxed);
        test(v)
    });
    if let Err(e) = result {
        panic!("{name} failed with seed {seed}: {e}");
    }
    let ran = ran.into_inner();
    assert!(ran >= cases as usize, "{name}: only {ran} cases ran");
    ran
}

/// Turbidity over the domain, with its ends drawn often.
fn turbidity() -> impl Strategy<Value = f64> {
    prop_oneof![1 => Just(1.7), 1 => Just(10.0), 8 => 1.7f64..=10.0]
}
/// Zenith angle (radians) over [0, π/2], ends included and drawn often.
fn zenith() -> impl Strategy<Value = f64> {
    prop_oneof![1 => Just(0.0), 1 => Just(FRAC_PI_2), 1 => (FRAC_PI_2 - 1e-6)..FRAC_PI_2, 8 => 0.0f64..=FRAC_PI_2]
}
/// Any azimuth in the accepted range.
fn azimuth() -> impl Strategy<Value = f64> {
    prop_oneof![1 => Just(0.0), 1 => Just(TAU), 1 => Just(-TAU), 8 => -TAU..=TAU]
}

fn finite_in_unit(rgb: [f64; 3]) -> bool {
    rgb.iter().all(|c| c.is_finite() && (0.0..=1.0).contains(c))
}

#[test]
fn every_value_is_finite_and_positive_over_the_whole_domain() {
    let ran = check(
        "whole domain",
        20_000,
        (turbidity(), zenith(), azimuth(), zenith(), 0.0f64..TAU),
        |(t, sun_z, sun_a, view_z, view_a)| {
            let sky = Preetham1999::new(
                t,
                SkyAngles {
                    zenith: sun_z,
                    azimuth: sun_a,
                },
            )
            .unwrap();
            let view = SkyAngles {
                zenith: view_z,
                azimuth: view_a,
            }
            .direction();
            let v = sky.yxy(view);
            prop_assert!(
                v.luminance.is_finite() && v.luminance > 0.0,
                "Y = {}",
                v.luminance
            );
            prop_assert!(v.x.is_finite() && v.x > 0.0 && v.x < 1.0, "x = {}", v.x);
            prop_assert!(v.y.is_finite() && v.y > 0.0 && v.y < 1.0, "y = {}", v.y);
            let mapped = Yxy {
                luminance: Tonemap::Seed.apply(v.luminance),
                ..v
            };
            let xyz = xyy_to_xyz(mapped);
            prop_assert!(xyz.iter().all(|c| c.is_finite()), "XYZ = {xyz:?}");
            let raw = xyz_to_linear_srgb(xyz);
            prop_assert!(raw.iter().all(|c| c.is_finite()), "RGB = {raw:?}");
            let rgb = display_linear_rgb(&sky, Tonemap::Seed, view);
            prop_assert!(finite_in_unit(rgb), "clamped RGB = {rgb:?}");
            Ok(())
        },
    );
    eprintln!("whole domain: {ran} cases passed");
}

/// No NaN or Inf reaches a file, whatever the tessellation or texture size.
#[test]
fn baked_colours_and_texels_are_always_valid() {
    check(
        "bakes",
        300,
        (
            turbidity(),
            zenith(),
            azimuth(),
            3u32..40,
            1u32..12,
            1u32..24,
            1u32..12,
        ),
        |(t, sun_z, sun_a, m, n, tw, th)| {
            let sky = Preetham1999::new(
                t,
                SkyAngles {
                    zenith: sun_z,
                    azimuth: sun_a,
                },
            )
            .unwrap();
            let mesh = DomeMesh::new(DomeSpec::new(m, Some(n), 1.0, false).unwrap());
            for c in bake_vertex_colours(&sky, &mesh, Tonemap::Seed, Precision::F32) {
                prop_assert!(finite_in_unit(c.map(f64::from)), "{c:?}");
            }
            let img = bake_texture(
                &sky,
                TextureSpec::new(tw, th).unwrap(),
                Tonemap::Seed,
                Precision::F32,
                None,
            );
            prop_assert_eq!(img.dimensions(), (tw, th));
            Ok(())
        },
    );
}

/// Sun at the zenith: γ equals θ for every view, and φs is irrelevant — two different
/// φs give the same dome, bit for bit.
#[test]
fn sun_at_zenith() {
    let a = Preetham1999::new(3.0, sun_from_degrees(0.0, 0.0)).unwrap();
    let b = Preetham1999::new(3.0, sun_from_degrees(0.0, 137.0)).unwrap();
    for (vz, va) in [(0.0, 0.0), (30.0, 10.0), (89.0, 250.0), (90.0, 90.0)] {
        let d = SkyAngles::from_degrees(vz, va).direction();
        let gamma = angle_between(d, a.sun_direction());
        assert_close!(
            gamma,
            f64::to_radians(vz),
            1e-15,
            "γ = θ at view ({vz},{va})"
        );
    }
    let mesh = DomeMesh::new(DomeSpec::new(48, None, 1.0, false).unwrap());
    assert_eq!(
        bake_vertex_colours(&a, &mesh, Tonemap::Seed, Precision::F32),
        bake_vertex_colours(&b, &mesh, Tonemap::Seed, Precision::F32)
    );
    // The zenith view looks straight at the sun: finite and the brightest point.
    let zen = a.yxy([0.0, 1.0, 0.0]).luminance;
    let off = a
        .yxy(SkyAngles::from_degrees(5.0, 0.0).direction())
        .luminance;
    assert!(zen.is_finite() && zen > off);
}

/// Sun on the horizon and views on the horizon: the exact limit e^(B/cos θ) → 0 is
/// taken, with no offset of cos θ. Worked from the formula: on the horizon
/// `Y = Y_z · (1 + C e^(Dγ) + E cos²γ) / ((1 + A e^B)(1 + C e^(D θs) + E cos²θs))`.
#[test]
fn sun_and_view_on_the_horizon() {
    for t in [1.7, 3.0, 10.0] {
        let sky = Preetham1999::new(t, sun_from_degrees(90.0, 180.0)).unwrap();
        let k = PerezCoefficients::luminance(t);
        let y_z = 2.4192 - 0.2155 * t; // tan(0) = 0 at θs = 90°
        assert_close!(sky.zenith().luminance, y_z, 1e-14, "Y_z at θs = 90°, T={t}");
        for va in [0.0, 45.0, 90.0, 180.0, 300.0] {
            let d = SkyAngles::from_degrees(90.0, va).direction();
            assert_eq!(d[1], 0.0);
            let gamma = angle_between(d, sky.sun_direction());
            let want = y_z * (1.0 + k.c * (k.d * gamma).exp() + k.e * gamma.cos().powi(2))
                / ((1.0 + k.a * k.b.exp()) * (1.0 + k.c * (k.d * FRAC_PI_2).exp()));
            let got = sky.yxy(d).luminance;
            assert_close!(got, want, 1e-12, "horizon Y at φ={va}, T={t}");
            assert!(finite_in_unit(display_linear_rgb(&sky, Tonemap::Seed, d)));
        }
        // An offset such as cos θ + 0.01 would change the horizon visibly; the limit is
        // approached smoothly instead: 1e-9 above the horizon agrees to 1e-6.
        let near = SkyAngles {
            zenith: FRAC_PI_2 - 1e-9,
            azimuth: 1.0,
        }
        .direction();
        let on = SkyAngles {
            zenith: FRAC_PI_2,
            azimuth: 1.0,
        }
        .direction();
        assert_close!(
            sky.yxy(near).luminance,
            sky.yxy(on).luminance,
            1e-6,
            "horizon limit T={t}"
        );
    }
    // The f32 horizon ring sits at y = 0, not cos(π/2) ≈ −4.4e-8.
    assert!((std::f32::consts::FRAC_PI_2).cos() != 0.0);
    let mesh = DomeMesh::new(DomeSpec::new(64, None, 1.0, false).unwrap());
    let last = mesh.rows.last().unwrap();
    assert!(mesh.positions[last.first as usize..]
        .iter()
        .all(|p| p[1] == 0.0));
}

/// Looking straight at the sun with f32 unit vectors whose dot product rounds above 1,
/// and at the anti-solar point (γ = π).
#[test]
fn view_at_the_sun_and_the_antisolar_point() {
    let mut above_one = 0;
    for i in 0..2000 {
        let zd = 90.0 * i as f64 / 2000.0;
        let ad = 360.0 * ((i * 7919) % 2000) as f64 / 2000.0;
        let sun = sun_from_degrees(zd, ad);
        let sky = Preetham1999::new(2.5, sun).unwrap();
        let s32 = sun.direction().map(|c| c as f32);
        let dot32: f32 = s32.iter().map(|c| c * c).sum();
        if dot32 > 1.0 {
            above_one += 1;
            // acos of the rounded dot product would be NaN here.
            assert!(dot32.acos().is_nan());
        }
        let v = s32.map(f64::from);
        let gamma = angle_between(v, sky.sun_direction());
        assert!(gamma.is_finite() && gamma < 1e-6, "γ = {gamma}");
        let rgb = display_linear_rgb(&sky, Tonemap::Seed, v);
        assert!(finite_in_unit(rgb));
        // Anti-solar: γ = π where the direction is above the horizon.
        let anti = sky.sun_direction().map(|c| -c);
        assert_close!(
            angle_between(anti, sky.sun_direction()),
            PI,
            1e-15,
            "anti-solar γ"
        );
        if anti[1] >= 0.0 {
            assert!(sky.yxy(anti).luminance > 0.0);
        }
    }
    assert!(
        above_one > 0,
        "the case where an f32 dot product rounds above 1 was exercised"
    );
}

/// The corners of the domain box, through whole dome and texture bakes.
#[test]
fn corners_of_the_domain() {
    let mesh = DomeMesh::new(DomeSpec::new(64, None, 1.0, false).unwrap());
    for t in [1.7, 10.0] {
        for zd in [0.0, 90.0] {
            let sky = Preetham1999::new(t, sun_from_degrees(zd, 123.0)).unwrap();
            let colours = bake_vertex_colours(&sky, &mesh, Tonemap::Seed, Precision::F32);
            assert!(
                colours.iter().all(|c| finite_in_unit(c.map(f64::from))),
                "T={t} θs={zd}"
            );
            let y = sky.zenith().luminance;
            assert!(y.is_finite() && y > 0.0, "Y_z at T={t} θs={zd}: {y}");
            let img = bake_texture(
                &sky,
                TextureSpec::new(64, 16).unwrap(),
                Tonemap::Seed,
                Precision::F32,
                None,
            );
            assert_eq!(img.dimensions(), (64, 16));
        }
    }
}

/// Yxy → XYZ with y → 0: black, never NaN.
#[test]
fn yxy_to_xyz_as_y_goes_to_zero() {
    let mut y = 0.3;
    while y > 1e-320 {
        let xyz = xyy_to_xyz(Yxy {
            luminance: 0.5,
            x: 0.3,
            y,
        });
        assert!(xyz.iter().all(|c| c.is_finite()), "y = {y}: {xyz:?}");
        y /= 10.0;
    }
    assert_eq!(
        xyy_to_xyz(Yxy {
            luminance: 0.5,
            x: 0.3,
            y: 0.0
        }),
        [0.0; 3]
    );
    assert_eq!(
        xyy_to_xyz(Yxy {
            luminance: 0.0,
            x: 0.3,
            y: 0.0
        }),
        [0.0; 3]
    );
    assert_eq!(
        xyy_to_xyz(Yxy {
            luminance: 0.5,
            x: 0.3,
            y: -1e-3
        }),
        [0.0; 3]
    );
}

/// No jump across the seam φ = 0/360°, across the zenith, or as θs reaches 90°.
#[test]
fn continuity_across_seam_zenith_and_horizon_sun() {
    let sky = Preetham1999::new(4.0, sun_from_degrees(60.0, 10.0)).unwrap();
    for vz in [10.0, 45.0, 80.0, 90.0] {
        let a = display_linear_rgb(
            &sky,
            Tonemap::Seed,
            SkyAngles::from_degrees(vz, 1e-7).direction(),
        );
        let b = display_linear_rgb(
            &sky,
            Tonemap::Seed,
            SkyAngles::from_degrees(vz, 360.0 - 1e-7).direction(),
        );
        for k in 0..3 {
            assert_close!(a[k], b[k], 1e-8, "seam at θ={vz} ch {k}");
        }
    }
    let zenith = display_linear_rgb(&sky, Tonemap::Seed, [0.0, 1.0, 0.0]);
    for va in [0.0, 90.0, 190.0, 270.0] {
        let near = display_linear_rgb(
            &sky,
            Tonemap::Seed,
            SkyAngles::from_degrees(1e-6, va).direction(),
        );
        for k in 0..3 {
            assert_close!(
                near[k],
                zenith[k],
                1e-7,
                "zenith approach from φ={va} ch {k}"
            );
        }
    }
    let below = Preetham1999::new(4.0, sun_from_degrees(89.99, 10.0)).unwrap();
    let at = Preetham1999::new(4.0, sun_from_degrees(90.0, 10.0)).unwrap();
    for (vz, va) in [
        (0.0, 0.0),
        (45.0, 100.0),
        (90.0, 10.0),
        (90.0, 190.0),
        (89.0, 10.0),
    ] {
        let d = SkyAngles::from_degrees(vz, va).direction();
        let (p, q) = (
            display_linear_rgb(&below, Tonemap::Seed, d),
            display_linear_rgb(&at, Tonemap::Seed, d),
        );
        for k in 0..3 {
            assert!(
                (p[k] - q[k]).abs() < 1e-3,
                "θs 89.99 → 90 at view ({vz},{va}) ch {k}: {} vs {}",
                p[k],
                q[k]
            );
        }
    }
}

/// Everything outside the domain is refused with the value, the range and why.
#[test]
fn outside_the_domain_is_refused() {
    for t in [
        1.69,
        1.643,
        1.0,
        0.0,
        -3.0,
        10.01,
        11.2,
        1e9,
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
    ] {
        let e = Preetham1999::new(t, sun_from_degrees(30.0, 0.0)).unwrap_err();
        assert_eq!(e.parameter, domegen::Parameter::Turbidity);
        assert_eq!(e.allowed, "1.7 ≤ T ≤ 10");
        assert!(!e.why.is_empty());
    }
    let low = Preetham1999::new(1.0, sun_from_degrees(30.0, 0.0)).unwrap_err();
    assert!(low.why.contains("negative sky luminance"), "{low}");
    for zd in [-0.001, 90.001, 95.0, 180.0, f64::NAN, f64::INFINITY] {
        let e = Preetham1999::new(3.0, sun_from_degrees(zd, 0.0)).unwrap_err();
        assert_eq!(e.parameter, domegen::Parameter::SunZenith, "θs = {zd}");
    }
    for ad in [360.001, -400.0, f64::NAN, f64::INFINITY] {
        let e = Preetham1999::new(3.0, sun_from_degrees(30.0, ad)).unwrap_err();
        assert_eq!(e.parameter, domegen::Parameter::SunAzimuth, "φs = {ad}");
    }
    // The ends themselves are inside.
    for (t, zd, ad) in [(1.7, 0.0, -360.0), (10.0, 90.0, 360.0)] {
        Preetham1999::new(t, sun_from_degrees(zd, ad)).unwrap();
    }
}

/// Minimal and large meshes and extreme radii go through the whole writer and its
/// read-back verification.
#[test]
fn minimal_large_and_extreme_meshes_write_and_verify() {
    use domegen::{write, DomeSettings, Run};
    let dir = tempfile::tempdir().unwrap();
    let sky = Preetham1999::new(3.0, sun_from_degrees(45.0, 180.0)).unwrap();
    for (m, n, r, name) in [
        (3, 1, 1.0, "min.glb"),
        (257, 255, 1.0, "u32.glb"),
        (64, 16, 1e-3, "small.glb"),
        (64, 16, 1e6, "big.glb"),
    ] {
        let settings = DomeSettings {
            dome: DomeSpec::new(m, Some(n), r, false).unwrap(),
            texture: None,
            colour_encoding: Default::default(),
            tonemap: Tonemap::Seed,
            exposure_ev: 0.0,
            precision: Default::default(),
        };
        let path = dir.path().join(name);
        let report = write(&sky, &settings, &Run::dome(&path)).unwrap();
        assert_eq!(report.vertices as u64, settings.dome.vertex_count());
        let (doc, _, _) = gltf::import(&path).unwrap();
        let prim = doc.meshes().next().unwrap().primitives().next().unwrap();
        let idx = prim.indices().unwrap();
        let want = if report.vertices <= 65_535 {
            gltf::accessor::DataType::U16
        } else {
            gltf::accessor::DataType::U32
        };
        assert_eq!(idx.data_type(), want, "{name}");
        let pos = prim.get(&gltf::Semantic::Positions).unwrap();
        let max = pos.max().unwrap();
        assert_eq!(
            max[1].as_f64().unwrap() as f32,
            r as f32,
            "{name}: max y is the exact f32 radius"
        );
    }
}

/// One bounded input: how the library is called with a value in user units, the range
/// as numbers (user units) and as its refusal prints it, and how to read the refused
/// number back from the printed value.
struct Bounded {
    name: &'static str,
    lo: f64,
    hi: f64,
    /// Whether `lo` itself is refused (`lo < v`) and `hi` itself (`v < hi`).
    open: (bool, bool),
    /// Text the `allowed` range contains.
    range: &'static str,
    refuse: Box<dyn Fn(f64) -> Option<domegen::ParameterError>>,
    /// The refused number in the printed value.
    read: fn(&str) -> Option<f64>,
}

fn whole(s: &str) -> Option<f64> {
    s.parse().ok()
}
fn first(s: &str) -> Option<f64> {
    s.split(',').next()?.parse().ok()
}
fn second(s: &str) -> Option<f64> {
    s.split(',').nth(1)?.parse().ok()
}
fn seconds_field(s: &str) -> Option<f64> {
    s.rsplit(':').next()?.parse().ok()
}

fn bounded_inputs() -> Vec<Bounded> {
    use domegen::sky::domain::{Bound, GROUND_ALBEDO, SUN_AZIMUTH};
    use domegen::sky::ModelKind;
    use domegen::solar::{Observer, UtcDateTime};
    let mut v = Vec::new();
    let mut bound = |name: &'static str, b: Bound| {
        let spu = b.shown_per_unit;
        v.push(Bounded {
            name,
            lo: b.min * spu,
            hi: b.max * spu,
            open: (false, false),
            range: b.allowed,
            refuse: Box::new(move |x| b.check(x / spu).err()),
            read: whole,
        });
    };
    for kind in ModelKind::ALL {
        for b in kind.domain().bounds() {
            let name = format!("{:?} of {}", b.parameter, kind.name());
            bound(Box::leak(name.into_boxed_str()), *b);
        }
    }
    bound("sun azimuth", SUN_AZIMUTH);
    bound("ground albedo", GROUND_ALBEDO);
    bound(
        "scattering orders",
        domegen::sky::physical::SCATTERING_ORDERS,
    );
    bound("sun turbidity", domegen::sun::transmittance::TURBIDITY);
    bound("sun zenith (sun)", domegen::sun::transmittance::SUN_ZENITH);
    let mut f = |name, lo, hi, open, range, refuse: Box<dyn Fn(f64) -> Option<_>>, read| {
        v.push(Bounded {
            name,
            lo,
            hi,
            open,
            range,
            refuse,
            read,
        })
    };
    let closed = (false, false);
    let observer = |i: usize| {
        move |x: f64| {
            let mut a = [0.0, 0.0, 0.0, 1000.0, 10.0];
            a[i] = x;
            Observer::new(a[0], a[1], a[2], a[3], a[4]).err()
        }
    };
    f(
        "latitude",
        -90.0,
        90.0,
        closed,
        "-90 to 90",
        Box::new(observer(0)),
        whole,
    );
    f(
        "longitude",
        -180.0,
        180.0,
        closed,
        "-180 to 180",
        Box::new(observer(1)),
        whole,
    );
    f(
        "elevation",
        -1000.0,
        1e5,
        closed,
        "-1000 to 100000",
        Box::new(observer(2)),
        whole,
    );
    f(
        "pressure",
        0.0,
        2000.0,
        closed,
        "0 to 2000",
        Box::new(observer(3)),
        whole,
    );
    f(
        "temperature",
        -273.0,
        100.0,
        (true, false),
        "-273 < T <= 100",
        Box::new(observer(4)),
        whole,
    );
    f(
        "radius",
        0.001,
        1e7,
        closed,
        "0.001 ≤ radius ≤ 1e7",
        Box::new(|x| DomeSpec::new(64, Some(16), x, false).err()),
        whole,
    );
    f(
        "exposure",
        -20.0,
        20.0,
        closed,
        "-20 ≤ EV ≤ 20",
        Box::new(|x| domegen::colour::check_exposure(x).err()),
        whole,
    );
    f(
        "max error",
        0.1,
        50.0,
        closed,
        "0.1 ≤ ΔE00 ≤ 50",
        Box::new(|x| domegen::max_error::MaxError::new(x).err()),
        whole,
    );
    f(
        "environment ground albedo",
        0.0,
        1.0,
        closed,
        "0 ≤ albedo ≤ 1",
        Box::new(|x| domegen::bake::environment::EnvironmentSpec::new(64, x, 0.0).err()),
        whole,
    );
    f(
        "aerial turbidity",
        1.7,
        10.0,
        closed,
        "1.7 ≤ T ≤ 10",
        Box::new(|x| domegen::aerial::Atmosphere::new(x).err()),
        whole,
    );
    let terrain = |size: f64, h: [f64; 2]| {
        use domegen::geometry::terrain::{TerrainError, TerrainSource, TerrainSpec};
        let source = TerrainSource::Procedural {
            seed: 1,
            samples: 9,
        };
        match TerrainSpec::new(source, size, h, 1) {
            Err(TerrainError::Parameter(p)) => Some(p),
            _ => None,
        }
    };
    f(
        "terrain size",
        0.01,
        1.414e7,
        closed,
        "0.01 ≤ size ≤ 1.414e7",
        Box::new(move |x| terrain(x, [0.0, 1.0])),
        whole,
    );
    f(
        "terrain lowest height",
        -1000.0,
        f64::INFINITY,
        closed,
        "-1000 ≤ h_min",
        Box::new(move |x| terrain(100.0, [x, 10_000.0])),
        first,
    );
    f(
        "terrain highest height",
        f64::NEG_INFINITY,
        10_000.0,
        closed,
        "h_max ≤ 10000",
        Box::new(move |x| terrain(100.0, [-1000.0, x])),
        second,
    );
    f(
        "time step",
        1.0,
        86_400.0,
        closed,
        "1 s to 24 h",
        Box::new(|x| {
            let o = Observer::new(0.0, 0.0, 0.0, 1000.0, 10.0).unwrap();
            domegen::timelapse::Sequence::new(o, "2020-03-20", "00:00", "00:00", x, 0).err()
        }),
        whole,
    );
    f(
        "animation rate",
        0.01,
        3600.0,
        closed,
        "0.01 to 3600",
        Box::new(|x| domegen::timelapse::animate::check_rate(x).err()),
        whole,
    );
    let noon = UtcDateTime::new(2020, 3, 20, 12, 0, 0.0).unwrap();
    f(
        "time shift",
        -2e11,
        2e11,
        closed,
        "at most ±2e11 s",
        Box::new(move |x| noon.plus_seconds(x).err()),
        whole,
    );
    f(
        "delta T",
        -86_400.0,
        86_400.0,
        closed,
        "-86400 s to 86400 s",
        Box::new(move |x| domegen::solar::geocentric(&noon, x).err()),
        whole,
    );
    f(
        "second of a minute",
        0.0,
        60.0,
        (false, true),
        "23:59:59.999",
        Box::new(|x| UtcDateTime::new(2020, 3, 20, 12, 0, x).err()),
        seconds_field,
    );
    v
}

/// A value beside `bound`, toward `low` or above: `k` ulps, or a relative step of
/// m × 10^-e (relative to at least 1, so a bound of 0 is left by a normal number).
fn beside(bound: f64, low: bool, ulps: Option<u32>, m: f64, e: i32) -> f64 {
    match ulps {
        Some(k) if bound != 0.0 => {
            (0..k).fold(bound, |v, _| if low { v.next_down() } else { v.next_up() })
        }
        _ => {
            let step = bound.abs().max(1.0) * m * 10f64.powi(-e);
            if low {
                bound - step
            } else {
                bound + step
            }
        }
    }
}

/// A refusal never contradicts itself: for a value just outside a bound (and for the
/// bound itself where it is excluded), the value as printed parses back to a number
/// outside the printed range, however close to the bound it is.
#[test]
fn refused_values_print_outside_the_range_they_are_refused_by() {
    for b in bounded_inputs() {
        let outside = |x: f64| {
            (if b.open.0 { x <= b.lo } else { x < b.lo })
                || (if b.open.1 { x >= b.hi } else { x > b.hi })
        };
        let strategy = (
            any::<bool>(),
            proptest::option::of(0u32..=4),
            1.0f64..10.0,
            1i32..=16,
        );
        check(b.name, 256, strategy, |(low, ulps, m, e)| {
            let bound = if low { b.lo } else { b.hi };
            prop_assume!(bound.is_finite());
            let x = beside(bound, low, ulps, m, e);
            prop_assume!(outside(x));
            let err = (b.refuse)(x);
            prop_assert!(err.is_some(), "{}: {x:e} accepted", b.name);
            let err = err.unwrap();
            prop_assert!(
                err.allowed.contains(b.range),
                "{}: range {:?} lacks {:?}",
                b.name,
                err.allowed,
                b.range
            );
            let read = (b.read)(&err.value);
            prop_assert!(read.is_some(), "{}: no number in {:?}", b.name, err.value);
            let shown = read.unwrap();
            prop_assert!(
                outside(shown),
                "{}: {x:e} printed as {:?}, inside {}: {err}",
                b.name,
                err.value,
                b.range
            );
            prop_assert!(
                err.value.len() <= 40,
                "{}: {:?} too long",
                b.name,
                err.value
            );
            Ok(())
        });
    }
}

//! The sun's physics (`domegen::sun`): the data tables against published figures, the
//! illuminance against an independent spectral model (SPECTRL2 via pvlib, committed as
//! `tests/data/sun_spectrl2.json` by `tests/reference/sun_spectrl2.py`), closed forms,
//! monotonicity, the whole domain by proptest, and the disc's geometry.

use std::f64::consts::{FRAC_PI_2, PI};

use domegen::colour::cie1931::{cmf, spectrum_to_xyz, xyz_to_xy, CIE1931_2DEG_5NM};
use domegen::sun::spectrum::{extraterrestrial_total_irradiance, SOLAR_CONSTANT_E490_W_PER_M2};
use domegen::sun::transmittance::{angstrom_beta_preetham1999, relative_optical_mass_kasten1966};
use domegen::sun::{
    disc_coverage, disc_solid_angle_sr, disc_texel, limb_darkening, sun_light,
    Preetham1999Transmittance, SunLight, Transmittance, SUN_ANGULAR_RADIUS_RAD,
};
use proptest::prelude::*;

// Tolerances, one per kind of check, each with its reason.
/// The data tables against their published totals (the 1 %).
const TABLE_REL: f64 = 0.01;
/// Two different spectral models (Preetham/Iqbal vs. Bird & Riordan) with matched inputs.
const MODEL_REL: f64 = 0.10;
/// Numerical quadrature of the disc against its closed forms.
const QUADRATURE_REL: f64 = 1e-4;
/// Published air masses against Kasten's 1966 fit (his stated accuracy above 4° altitude).
const KASTEN_REL: f64 = 1e-3;
/// Closed-form transmittance against the implementation (same formula, f64 rounding).
const F64_REL: f64 = 1e-12;

/// Asserts `|got − want| ≤ tol · |want|`, printing both.
macro_rules! assert_rel {
    ($got:expr, $want:expr, $tol:expr, $($ctx:tt)+) => {{
        let (got, want, tol): (f64, f64, f64) = ($got, $want, $tol);
        assert!(
            (got - want).abs() <= tol * want.abs(),
            "{}: got {got}, want {want} (relative error {:.3e} > {tol:e})",
            format!($($ctx)+),
            (got - want).abs() / want.abs()
        );
    }};
}

fn light(turbidity: f64, sun_zenith_deg: f64) -> SunLight {
    let t = Preetham1999Transmittance::new(turbidity, sun_zenith_deg.to_radians())
        .expect("inside the domain");
    sun_light(&t)
}

#[test]
fn extraterrestrial_table_integrates_to_the_solar_constant() {
    // ASTM E490-00a publishes 1366.1 W/m² for its own table; the TSIS-era value is
    // 1361 W/m² (Kopp & Lean 2011). Both lie within 1 % of the integral.
    let total = extraterrestrial_total_irradiance();
    assert_rel!(
        total,
        SOLAR_CONSTANT_E490_W_PER_M2,
        TABLE_REL,
        "E490 integral vs 1366.1 W/m²"
    );
    assert_rel!(
        total,
        1361.0,
        TABLE_REL,
        "E490 integral vs 1361 W/m² (Kopp & Lean 2011)"
    );
}

#[test]
fn cie_1931_tables_have_their_published_properties() {
    // CIE 018:2019: Σ ȳ Δλ at 5 nm over 360–830 nm = 106.857; ȳ(555) = 1; illuminant E
    // at x = y = 1/3.
    let sum_5nm: f64 = CIE1931_2DEG_5NM.iter().map(|row| row[1] * 5.0).sum();
    assert_rel!(sum_5nm, 106.857, 1e-5, "5 nm sum of ȳ");
    assert_rel!(spectrum_to_xyz(|_| 1.0)[1], 106.857, 1e-3, "∫ȳ dλ");
    assert_eq!(cmf(555.0)[1], 1.0);
    let [x, y] = xyz_to_xy(spectrum_to_xyz(|_| 1.0));
    assert!(
        (x - 1.0 / 3.0).abs() < 1e-3 && (y - 1.0 / 3.0).abs() < 1e-3,
        "E white at ({x}, {y})"
    );
}

#[derive(serde::Deserialize)]
struct Spectrl2Case {
    sun_zenith_deg: f64,
    turbidity: f64,
    direct_normal_illuminance_lux: f64,
}

#[derive(serde::Deserialize)]
struct Spectrl2File {
    cases: Vec<Spectrl2Case>,
}

#[test]
fn illuminance_agrees_with_spectrl2() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/sun_spectrl2.json"
    ))
    .expect("tests/data/sun_spectrl2.json");
    let file: Spectrl2File = serde_json::from_str(&text).expect("valid JSON");
    assert_eq!(
        file.cases.len(),
        12,
        "θs ∈ {{0, 30, 60, 80}} × T ∈ {{2, 3, 6}}"
    );
    for case in &file.cases {
        let ours = light(case.turbidity, case.sun_zenith_deg).direct_normal_illuminance_lux;
        let theirs = case.direct_normal_illuminance_lux;
        println!(
            "θs = {:4.1}°, T = {:.0}: E_n = {ours:8.0} lx, SPECTRL2 {theirs:8.0} lx ({:+.1} %)",
            case.sun_zenith_deg,
            case.turbidity,
            100.0 * (ours / theirs - 1.0)
        );
        assert_rel!(
            ours,
            theirs,
            MODEL_REL,
            "θs = {}°, T = {}",
            case.sun_zenith_deg,
            case.turbidity
        );
    }
}

#[test]
fn orientation_figure_at_30_degrees() {
    // Sanity band, not the main check: the orientation figure for θs = 30°,
    // T = 3 is roughly 80–110 klx of direct normal illuminance.
    let e = light(3.0, 30.0).direct_normal_illuminance_lux;
    assert!(
        (80_000.0..=110_000.0).contains(&e),
        "E_n = {e} lx at θs = 30°, T = 3"
    );
}

#[test]
fn illuminance_falls_with_sun_zenith_and_turbidity() {
    // Grid of 0.25° × 0.25 over the whole domain. (Kasten's fit dips by 8e-8 between
    // 0° and 0.02°, below this step.)
    let zeniths: Vec<f64> = (0..=360).map(|i| i as f64 * 0.25).collect();
    let turbidities: Vec<f64> = (0..=36).map(|j| 1.0 + j as f64 * 0.25).collect();
    let grid: Vec<Vec<f64>> = turbidities
        .iter()
        .map(|&t| {
            zeniths
                .iter()
                .map(|&z| light(t, z).direct_normal_illuminance_lux)
                .collect()
        })
        .collect();
    for (j, row) in grid.iter().enumerate() {
        for i in 1..row.len() {
            assert!(
                row[i] < row[i - 1],
                "T = {}: E_n({}°) = {} ≥ E_n({}°) = {}",
                turbidities[j],
                zeniths[i],
                row[i],
                zeniths[i - 1],
                row[i - 1]
            );
        }
        if j > 0 {
            for i in 0..row.len() {
                assert!(
                    row[i] < grid[j - 1][i],
                    "θs = {}°: E_n(T = {}) = {} ≥ E_n(T = {}) = {}",
                    zeniths[i],
                    turbidities[j],
                    row[i],
                    turbidities[j - 1],
                    grid[j - 1][i]
                );
            }
        }
    }
}

#[test]
fn transmittance_beyond_the_absorption_tables_is_the_closed_form() {
    // At 1000 nm no table has an entry (k_o, k_g, k_wa = 0), so
    // τ = exp(−(0.008735 · 1^−4.08 + β · 1^−1.3) m).
    for (t, z) in [(1.0, 0.0), (3.0, 30.0), (10.0, 89.0)] {
        let tr = Preetham1999Transmittance::new(t, f64::to_radians(z)).unwrap();
        let m = relative_optical_mass_kasten1966(f64::to_radians(z));
        let want = (-(0.008735 + angstrom_beta_preetham1999(t)) * m).exp();
        assert_rel!(
            tr.at(1000.0),
            want,
            F64_REL,
            "τ(1 µm) at T = {t}, θs = {z}°"
        );
    }
}

#[test]
fn kasten_air_mass_against_published_values() {
    // m(0°) = 1 by definition; Kasten 1966 states his fit is within 0.1 % of his table
    // above 4° altitude. At 60° a homogeneous spherical shell of height H = 8.434 km
    // (p₀/(ρ₀ g) of the standard atmosphere) over R = 6371 km gives
    // √((R/H cos θ)² + 2R/H + 1) − R/H cos θ = 1.9960 (refraction neglected); Kasten's
    // fit gives 1.9928 (0.16 % lower), checked against that at 0.5 %.
    assert_rel!(
        relative_optical_mass_kasten1966(0.0),
        1.0,
        KASTEN_REL,
        "m(0°)"
    );
    let (r, h) = (6371.0, 8.4345);
    let c = 60f64.to_radians().cos();
    let shell = ((r / h * c).powi(2) + 2.0 * r / h + 1.0).sqrt() - r / h * c;
    assert_rel!(
        relative_optical_mass_kasten1966(60f64.to_radians()),
        shell,
        5.0 * KASTEN_REL,
        "m(60°)"
    );
    // The horizon: Kasten & Young 1989 tabulate 38.0868 (ISO 1972 atmosphere); the 1966
    // fit gives 36.51, 4.1 % lower (its largest stated error, 1.25 %, is against its own
    // 1966 table at 0.5° altitude). Finite and within 5 % is what the fit can promise.
    let horizon = relative_optical_mass_kasten1966(FRAC_PI_2);
    assert!(horizon.is_finite());
    assert_rel!(
        horizon,
        38.0868,
        50.0 * KASTEN_REL,
        "m(90°) vs Kasten & Young 1989"
    );
}

#[test]
fn refuses_parameters_outside_the_domain() {
    for (t, z) in [
        (0.99, 0.3),
        (10.01, 0.3),
        (f64::NAN, 0.3),
        (3.0, -1e-9),
        (3.0, FRAC_PI_2 + 1e-9),
        (3.0, f64::NAN),
    ] {
        assert!(
            Preetham1999Transmittance::new(t, z).is_err(),
            "T = {t}, θs = {z} rad accepted"
        );
    }
}

fn check_light(l: &SunLight) {
    let values = [l.direct_normal_illuminance_lux, l.disc_mean_luminance_kcd]
        .into_iter()
        .chain(l.xyz_normal_lux)
        .chain(l.colour_linear_rec709);
    for v in values {
        assert!(v.is_finite() && v >= 0.0, "{l:?}");
    }
    assert!(l.direct_normal_illuminance_lux > 0.0, "{l:?}");
    assert!(l.colour_linear_rec709.iter().all(|&c| c <= 1.0), "{l:?}");
    let largest = l.colour_linear_rec709.iter().copied().fold(0.0, f64::max);
    assert_eq!(largest, 1.0, "{l:?}");
}

#[test]
fn hard_cases_zenith_and_grazing_sun() {
    for t in [1.0, 3.0, 10.0] {
        for z in [0.0, 89.99, 90.0] {
            let tr = Preetham1999Transmittance::new(t, f64::to_radians(z)).unwrap();
            assert!(tr.optical_mass().is_finite() && tr.optical_mass() > 0.0);
            check_light(&sun_light(&tr));
        }
    }
    let low = light(3.0, 89.99);
    assert!(
        low.colour_linear_rec709[0] == 1.0,
        "a grazing sun is red: {low:?}"
    );
}

proptest! {
    #![proptest_config(crate::common::proptest_config("sun light domain", 512, 0x5A11_0512))]
    #[test]
    fn whole_domain_is_finite_and_normalised(
        t in prop_oneof![1 => Just(1.0), 1 => Just(10.0), 6 => 1.0f64..=10.0],
        z in prop_oneof![1 => Just(0.0), 1 => Just(FRAC_PI_2), 6 => 0.0f64..=FRAC_PI_2],
    ) {
        let tr = Preetham1999Transmittance::new(t, z).unwrap();
        check_light(&sun_light(&tr));
        for w in [300.0, 360.0, 555.0, 760.0, 830.0, 2000.0, f64::NAN] {
            let v = tr.at(w);
            prop_assert!((0.0..=1.0).contains(&v), "τ({w}) = {v}");
        }
    }
}

#[test]
fn limb_darkening_averages_to_one_over_the_disc() {
    // ∫ L(ρ) 2π sin ρ dρ / Ω by the midpoint rule in ρ.
    let n = 200_000;
    let r = SUN_ANGULAR_RADIUS_RAD;
    let step = r / n as f64;
    let integral: f64 = (0..n)
        .map(|i| {
            let rho = (i as f64 + 0.5) * step;
            limb_darkening(rho) * 2.0 * PI * rho.sin() * step
        })
        .sum();
    assert_rel!(
        integral / disc_solid_angle_sr(),
        1.0,
        QUADRATURE_REL,
        "mean limb darkening"
    );
    // The Eddington law normalised: centre (2+3)/5 / (2/5 + 3/5 · 2/3) = 1.25, limb 0.5.
    assert_rel!(limb_darkening(0.0), 1.25, QUADRATURE_REL, "centre");
    assert_eq!(limb_darkening(r * 1.0001), 0.0);
    // 2π(1 − cos r) by its series (1 − cos r cancels 5 digits in f64 at r = 4.65 mrad).
    let one_minus_cos = r * r / 2.0 - r.powi(4) / 24.0 + r.powi(6) / 720.0;
    assert_rel!(
        disc_solid_angle_sr(),
        2.0 * PI * one_minus_cos,
        F64_REL,
        "2π(1 − cos r)"
    );
    assert!((6.7e-5..6.9e-5).contains(&disc_solid_angle_sr()));
}

#[test]
fn coverage_at_centre_edge_and_far_away() {
    let r = SUN_ANGULAR_RADIUS_RAD;
    assert_eq!(disc_coverage(0.0, r * 0.1), 1.0);
    assert_eq!(disc_coverage(3.0 * r, r * 0.5), 0.0);
    let edge = disc_coverage(r, r * 0.01);
    assert!((edge - 0.5).abs() < 0.01, "coverage {edge} at the edge");
    // A texel much larger than the disc holds all of it: coverage = Ω-ish area ratio.
    let big = disc_coverage(0.0, 10.0 * r);
    assert_rel!(
        big,
        PI * r * r / (400.0 * r * r),
        QUADRATURE_REL,
        "disc inside a big texel"
    );
    // Its mean limb darkening is then the disc mean, 1.
    assert_rel!(
        disc_texel(0.0, 10.0 * r).limb_darkening,
        1.0,
        1e-3,
        "mean darkening of the whole disc"
    );
    assert_eq!(disc_coverage(f64::NAN, r), 0.0);
    assert_eq!(disc_coverage(0.5 * r, 0.0), 1.0);
}

#[test]
fn coverage_summed_over_a_sky_grid_is_the_disc_solid_angle() {
    // Equirectangular texels of r/8 in zenith angle and azimuth around a sun at
    // θs = 60°: Σ coverage × texel solid angle ≈ Ω_disc.
    let r = SUN_ANGULAR_RADIUS_RAD;
    let (sun_zenith, sun_azimuth) = (60f64.to_radians(), 1.0);
    let sun = direction(sun_zenith, sun_azimuth);
    for cells_per_radius in [8.0, 3.0] {
        let d = r / cells_per_radius;
        let span = (3.0 * cells_per_radius) as i32;
        let mut total = 0.0;
        for i in -span..=span {
            let zenith = sun_zenith + i as f64 * d + 0.3 * d;
            for j in -2 * span..=2 * span {
                let azimuth = sun_azimuth + j as f64 * d + 0.2 * d;
                let solid_angle = d * ((zenith - 0.5 * d).cos() - (zenith + 0.5 * d).cos());
                let distance = angle_between(direction(zenith, azimuth), sun);
                total += disc_coverage(distance, 0.5 * solid_angle.sqrt()) * solid_angle;
            }
        }
        println!(
            "{cells_per_radius} texels per radius: Σ = {total:e} sr, Ω = {:e} sr",
            disc_solid_angle_sr()
        );
        assert_rel!(
            total,
            disc_solid_angle_sr(),
            TABLE_REL,
            "Σ coverage·ΔΩ, {cells_per_radius} texels per radius"
        );
    }
}

fn direction(zenith: f64, azimuth: f64) -> [f64; 3] {
    [
        zenith.sin() * azimuth.sin(),
        zenith.cos(),
        -zenith.sin() * azimuth.cos(),
    ]
}

fn angle_between(a: [f64; 3], b: [f64; 3]) -> f64 {
    let cross = [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ];
    let sin = (cross[0].powi(2) + cross[1].powi(2) + cross[2].powi(2)).sqrt();
    let cos = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    sin.atan2(cos)
}

/// `--sun-light` through the CLI: the `sun` node's light is directional, its −Z points
/// from the sun into the scene (the conventions' d(θ, φ), negated, within 1e-6), its
/// intensity agrees with pvlib's spectrl2 within 10 %, and the validator-relevant
/// extension is listed. A plain dome has no light.
#[test]
fn cli_sun_light_points_from_the_sun_with_the_spectrl2_illuminance() {
    let text = std::fs::read_to_string("tests/data/sun_spectrl2.json").unwrap();
    let data: serde_json::Value = serde_json::from_str(&text).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let mut checked = 0;
    for (i, c) in data["cases"].as_array().unwrap().iter().enumerate() {
        let (theta, t) = (
            c["sun_zenith_deg"].as_f64().unwrap(),
            c["turbidity"].as_f64().unwrap(),
        );
        let phi = (37.0 + 50.0 * i as f64) % 360.0;
        let name = format!("s{i}.glb");
        let (ts, sun) = (t.to_string(), format!("{theta},{phi}"));
        let args = [
            "--sun-light",
            "--segments",
            "16",
            "--turbidity",
            &ts,
            "--sun",
            &sun,
            &name,
        ];
        crate::common::domegen_ok(&args, dir.path());
        let (doc, _, _) = gltf::import(dir.path().join(&name)).unwrap();
        let node = doc
            .nodes()
            .find(|n| n.name() == Some("sun"))
            .expect("sun node");
        let light = node.light().expect("a light");
        assert!(matches!(
            light.kind(),
            gltf::khr_lights_punctual::Kind::Directional
        ));
        let want = c["direct_normal_illuminance_lux"].as_f64().unwrap();
        let got = light.intensity() as f64;
        assert!(
            ((got - want) / want).abs() < 0.10,
            "θs {theta}, T {t}: {got} lux, spectrl2 {want} lux"
        );
        let [x, y, z, w] = node.transform().decomposed().1.map(|v| v as f64);
        // Rotate (0, 0, −1) by the unit quaternion (x, y, z, w).
        let v = [0.0, 0.0, -1.0];
        let uv = [
            y * v[2] - z * v[1],
            z * v[0] - x * v[2],
            x * v[1] - y * v[0],
        ];
        let uuv = [
            y * uv[2] - z * uv[1],
            z * uv[0] - x * uv[2],
            x * uv[1] - y * uv[0],
        ];
        let shines: Vec<f64> = (0..3).map(|k| v[k] + 2.0 * (w * uv[k] + uuv[k])).collect();
        let (st, ct) = (theta.to_radians().sin(), theta.to_radians().cos());
        let (sp, cp) = (phi.to_radians().sin(), phi.to_radians().cos());
        let toward = [st * sp, ct, -st * cp];
        for k in 0..3 {
            assert!(
                (shines[k] + toward[k]).abs() < 1e-6,
                "θs {theta}, φs {phi}: -Z {shines:?}, sun {toward:?}"
            );
        }
        assert!(shines[1] < 0.0, "the light points down into the scene");
        checked += 1;
    }
    assert_eq!(checked, 12);
    crate::common::domegen_ok(&["--segments", "16", "plain.glb"], dir.path());
    let (doc, _, _) = gltf::import(dir.path().join("plain.glb")).unwrap();
    assert_eq!(doc.nodes().count(), 1, "a plain dome is the dome alone");
    assert!(doc.lights().is_none_or(|mut l| l.next().is_none()));
}

fn domegen_in(dir: &std::path::Path, args: &[&str]) {
    crate::common::domegen_ok(args, dir);
}

/// `--sun-disc` in an OpenEXR environment map: the disc's pixels (the map with the disc
/// minus the map without), integrated over their solid angle, give the direct normal
/// illuminance that `--sun-light` records, within 2 %; and the brightest pixel is the
/// sun's. Cases include the disc straddling the map's u = 0/1 seam (φs = 270°).
#[test]
fn cli_environment_map_disc_integrates_to_the_direct_illuminance() {
    let dir = tempfile::tempdir().unwrap();
    for (theta, phi, t) in [
        (30.0f64, 90.0f64, 3.0),
        (60.0, 270.0, 6.0),
        (0.5, 10.0, 2.0),
    ] {
        let sun = format!("{theta},{phi}");
        let ts = t.to_string();
        let base = ["--segments", "16", "--turbidity", &ts, "--sun", &sun];
        let mut a = base.to_vec();
        a.extend([
            "--sun-disc",
            "--sun-light",
            "--env",
            "d.exr",
            "--env-width",
            "4096",
            "d.glb",
        ]);
        domegen_in(dir.path(), &a);
        let mut b = base.to_vec();
        b.extend(["--env", "p.exr", "--env-width", "4096", "p.glb"]);
        domegen_in(dir.path(), &b);
        let with = image::open(dir.path().join("d.exr")).unwrap().into_rgb32f();
        let without = image::open(dir.path().join("p.exr")).unwrap().into_rgb32f();
        let (w, h) = with.dimensions();
        let (d_theta, d_phi) = (
            std::f64::consts::PI / h as f64,
            std::f64::consts::TAU / w as f64,
        );
        let m = domegen::colour::LINEAR_SRGB_TO_XYZ;
        let mut e_klx = 0.0;
        let mut brightest = (0.0f64, 0, 0);
        for (x, y, p) in with.enumerate_pixels() {
            let q = without.get_pixel(x, y);
            let d: Vec<f64> = (0..3).map(|k| (p.0[k] - q.0[k]) as f64).collect();
            let lum = m[1][0] * d[0] + m[1][1] * d[1] + m[1][2] * d[2];
            let row_theta = (y as f64 + 0.5) * d_theta;
            e_klx += lum * row_theta.sin() * d_theta * d_phi;
            if lum > brightest.0 {
                brightest = (lum, x, y);
            }
        }
        let (doc, _, _) = gltf::import(dir.path().join("d.glb")).unwrap();
        let light = doc.nodes().find(|n| n.name() == Some("sun")).unwrap();
        let want = light.light().unwrap().intensity() as f64;
        let got = e_klx * 1e3;
        assert!(
            ((got - want) / want).abs() < 0.02,
            "θs {theta}, φs {phi}, T {t}: disc integrates to {got} lux, light says {want} lux"
        );
        // The brightest disc pixel looks toward the sun (within two pixels).
        let az = (std::f64::consts::TAU * ((brightest.1 as f64 + 0.5) / w as f64)
            - std::f64::consts::FRAC_PI_2)
            .rem_euclid(std::f64::consts::TAU);
        let zen = (brightest.2 as f64 + 0.5) * d_theta;
        let dz = (zen - theta.to_radians()).abs();
        let mut da = (az - phi.to_radians()).abs();
        da = da.min(std::f64::consts::TAU - da);
        assert!(
            dz < 2.0 * d_theta,
            "brightest row at θ {}°",
            zen.to_degrees()
        );
        if theta > 1.0 {
            assert!(
                da * zen.sin() < 2.0 * d_phi,
                "brightest column at φ {}°",
                az.to_degrees()
            );
        }
    }
}

/// `--sun-disc` on a vertex-colour dome adds a `sun_disc` node whose centre lies toward
/// the sun, inside the dome; a texture dome draws the disc into the texture instead (the
/// sun's texel is white, a texel 2° away is not), also across the u = 0/1 seam; and the
/// sun on the horizon gives no disc.
#[test]
fn cli_disc_node_and_texture_disc() {
    let dir = tempfile::tempdir().unwrap();
    domegen_in(
        dir.path(),
        &["--sun-disc", "--sun", "40,123", "--radius", "100", "v.glb"],
    );
    let (doc, buffers, _) = gltf::import(dir.path().join("v.glb")).unwrap();
    let mesh = doc
        .meshes()
        .find(|m| m.name() == Some("sun_disc"))
        .expect("sun_disc mesh");
    let prim = mesh.primitives().next().unwrap();
    let reader = prim.reader(|b| Some(&buffers[b.index()].0[..]));
    let p: Vec<[f32; 3]> = reader.read_positions().unwrap().collect();
    let (st, ct) = (40f64.to_radians().sin(), 40f64.to_radians().cos());
    let (sp, cp) = (123f64.to_radians().sin(), 123f64.to_radians().cos());
    let toward = [st * sp, ct, -st * cp];
    let c = p[0].map(|v| v as f64);
    let r = (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt();
    assert!(r < 100.0 && r > 95.0, "disc centre {r} m from the origin");
    for k in 0..3 {
        assert!(
            (c[k] / r - toward[k]).abs() < 1e-6,
            "disc centre {c:?}, sun {toward:?}"
        );
    }
    // Its angular radius is the sun's (16′) seen from the centre.
    let e = p[1].map(|v| v as f64);
    let cos = (c[0] * e[0] + c[1] * e[1] + c[2] * e[2])
        / (r * (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]).sqrt());
    let radius_deg = cos.min(1.0).acos().to_degrees();
    assert!(
        (radius_deg - 16.0 / 60.0).abs() < 1e-3,
        "disc radius {radius_deg}°"
    );

    for phi in [200.0, 0.0] {
        let sun = format!("50,{phi}");
        domegen_in(
            dir.path(),
            &[
                "--sun-disc",
                "--texture",
                "2048x512",
                "--sun",
                &sun,
                "t.glb",
            ],
        );
        let (_, _, images) = gltf::import(dir.path().join("t.glb")).unwrap();
        let img = &images[0];
        let (w, h) = (img.width as f64, img.height as f64);
        let texel = |az_deg: f64, zen_deg: f64| {
            let x = ((az_deg / 360.0 * w).floor() as i64).rem_euclid(w as i64) as usize;
            let y = (zen_deg / 90.0 * h).floor() as usize;
            let i = 3 * (y * img.width as usize + x);
            [img.pixels[i], img.pixels[i + 1], img.pixels[i + 2]]
        };
        // Displayed luminance Y' of a texel (the seed tone map saturates the disc).
        let shown = |t: [u8; 3]| {
            let m = domegen::colour::LINEAR_SRGB_TO_XYZ;
            let l = t.map(|v| domegen::colour::srgb_to_linear(v as f64 / 255.0));
            m[1][0] * l[0] + m[1][1] * l[1] + m[1][2] * l[2]
        };
        let at_sun = shown(texel(phi, 50.0));
        let beside = shown(texel(phi + 3.0, 50.0));
        assert!(at_sun > 0.9, "φs {phi}: the sun's texel shows Y' {at_sun}");
        assert!(
            beside < 0.9 * at_sun,
            "φs {phi}: 3° beside the sun Y' {beside}"
        );
        if phi == 0.0 {
            // Straddling the seam: both edges of the texture show the disc.
            assert!(shown(texel(-0.01, 50.0)) > 0.9);
            assert!(shown(texel(0.01, 50.0)) > 0.9);
        }
    }
    domegen_in(
        dir.path(),
        &["--sun-disc", "--sun-light", "--sun", "90,0", "h.glb"],
    );
    let (doc, _, _) = gltf::import(dir.path().join("h.glb")).unwrap();
    assert_eq!(
        doc.nodes().count(),
        1,
        "the sun on the horizon has no disc and no light"
    );
}

/// The physical model supplies its own transmittance: its `--sun-light` intensity is the
/// direct normal illuminance of its own transmitted spectrum (within 3 %: domegen's light
/// integrates over ASTM E490, the model over ASTM G-173, whose visible parts agree to
/// about that), and the light's extras name the physical model.
#[test]
fn physical_sun_light_uses_the_models_own_transmittance() {
    use domegen::sky::physical::PhysicalSky;
    use domegen::sky::{physical::PhysicalAtmosphere, physical::PhysicalSettings};
    use domegen::sky::{sun_from_degrees, Conditions};
    let dir = tempfile::tempdir().unwrap();
    for theta in [30.0, 80.0] {
        let sun = format!("{theta},120");
        domegen_in(
            dir.path(),
            &[
                "--model",
                "physical",
                "--sun-light",
                "--segments",
                "16",
                "--sun",
                &sun,
                "p.glb",
            ],
        );
        let (doc, _, _) = gltf::import(dir.path().join("p.glb")).unwrap();
        let node = doc.nodes().find(|n| n.name() == Some("sun")).unwrap();
        let got = node.light().unwrap().intensity() as f64;
        let extras: serde_json::Value =
            serde_json::from_str(node.extras().as_ref().unwrap().get()).unwrap();
        assert_eq!(extras["transmittance_model"], "physical");
        let settings = PhysicalSettings::from_conditions(&Conditions::default());
        let atmosphere = std::sync::Arc::new(PhysicalAtmosphere::new(&settings).unwrap());
        let sky = PhysicalSky::new(atmosphere, sun_from_degrees(theta, 120.0)).unwrap();
        let want = sky.sun_illuminance_xyz_lux()[1];
        assert!(
            ((got - want) / want).abs() < 0.03,
            "θs {theta}: light {got} lux, the model's own spectrum {want} lux"
        );
    }
}

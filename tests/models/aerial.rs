//! Preetham et al. 1999 §5 aerial perspective and the daylight that lights the terrain
//! (`src/aerial/`), against independent truth: the limits of the formulas, numerical
//! quadrature of the density integral, docs/CONVENTIONS.md §6 figures, the dome's own
//! baked colours and the environment map's own irradiance.

use domegen::aerial::{
    bake_terrain_colours, hemisphere_irradiance, henyey_greenstein_phase, horizon_clamped,
    mie_total_scattering, optical_depth_factor, path_optical_depth, planckian_chromaticity,
    rayleigh_phase, rayleigh_total_scattering, relative_optical_mass, single_scattering_sun,
    sky_radiance, sun_transmittance, AerialPerspective, Albedo, Atmosphere, Daylight,
    HAZE_SCALE_HEIGHT_M, MIE_K, MOLECULE_SCALE_HEIGHT_M, SERIES_BELOW, WAVELENGTHS_M,
};
use domegen::bake::environment::{bake_environment, EnvironmentSpec};
use domegen::bake::{bake_vertex_colours, display_linear_rgb, Precision};
use domegen::colour::{linear_srgb_to_xyz, radiance_rgb_to_display as display_rgb};
use domegen::colour::{Display, Tonemap};
use domegen::geometry::dome::{DomeMesh, DomeSpec};
use domegen::geometry::terrain::{HeightField, TerrainMesh};
use domegen::sky::{sun_from_degrees, Preetham1999};
use std::f64::consts::PI;

fn sky(turbidity: f64, zenith_deg: f64, azimuth_deg: f64) -> Preetham1999 {
    Preetham1999::new(turbidity, sun_from_degrees(zenith_deg, azimuth_deg)).unwrap()
}

fn seed_display() -> Display {
    Display::from(Tonemap::Seed)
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
// Aerial perspective: limits and monotonicity.

#[test]
fn zero_distance_shows_the_lit_albedo() {
    let sky = sky(3.0, 40.0, 120.0);
    let aerial = AerialPerspective::new(&sky);
    let eye = [12.0, 301.7, -40.0];
    let p = aerial.path(eye, eye);
    assert_eq!(p.transmittance, [1.0; 3], "no extinction at s = 0");
    assert_eq!(p.in_scattering, [0.0; 3], "no in-scattering at s = 0");
    let l0 = [1.25, 2.5, 0.75];
    assert_eq!(aerial.apply(eye, eye, l0), l0);

    // A 2 cm flat terrain of constant albedo seen from 1 cm above it (the least
    // clearance): every vertex lies within 2 cm of the eye, τ < 1e-5, so with aerial
    // perspective the colours equal the lit albedo; and the lit albedo is the Lambert
    // formula from an independent sum.
    let field = flat_field(3, 3, 0.0);
    let terrain = TerrainMesh::from_height_field(&field, 0.02, [0.0, 0.0], 1).unwrap();
    let rho = [0.3, 0.2, 0.1];
    let eye = [0.0, 0.0100001, 0.0];
    let bake = |aerial| {
        bake_terrain_colours(
            &sky,
            seed_display(),
            &terrain,
            eye,
            &Albedo::Constant(rho),
            aerial,
        )
        .unwrap()
    };
    let (with, without) = (bake(true), bake(false));
    let daylight = Daylight::new(&sky);
    let cos_sun = sky.sun_direction()[1];
    let l0: [f64; 3] = std::array::from_fn(|c| {
        rho[c] / PI * (daylight.sun_irradiance()[c] * cos_sun + daylight.sky_irradiance()[c])
    });
    let want = display_rgb(seed_display(), l0);
    for (a, b) in with.iter().zip(&without) {
        for c in 0..3 {
            assert!((a[c] - b[c]).abs() < 1e-5, "aerial {a:?} vs lit {b:?}");
            assert!((b[c] as f64 - want[c]).abs() < 1e-6, "{b:?} vs {want:?}");
        }
    }
}

#[test]
fn transmittance_falls_and_in_scattering_grows_with_distance() {
    for (t, zenith, azimuth) in [(2.0, 10.0, 0.0), (3.0, 60.0, 200.0), (8.0, 88.0, 270.0)] {
        let sky = sky(t, zenith, azimuth);
        let aerial = AerialPerspective::new(&sky);
        let eye = [0.0, 120.0, 0.0];
        // Horizontal, down onto the ground, slightly up, steeply down.
        for dir in [
            [1.0, 0.0, 0.0],
            [0.0, -0.05, 0.998_749_2],
            [-0.6, 0.02, 0.8],
            [0.3, -0.9, 0.316_227_8],
        ] {
            let mut last = aerial.path(eye, eye);
            for i in 1..=200 {
                let s = 500.0 * i as f64;
                let p = [
                    eye[0] + s * dir[0],
                    eye[1] + s * dir[1],
                    eye[2] + s * dir[2],
                ];
                if p[1] < -1000.0 {
                    break;
                }
                let now = aerial.path(eye, p);
                for c in 0..3 {
                    let (f0, f1) = (last.transmittance[c], now.transmittance[c]);
                    assert!(
                        f1 < f0 || (f1 == 0.0 && f0 == 0.0) || f0 < 1e-300,
                        "F_ex must fall: {f0} → {f1} at s = {s} ({dir:?}, ch {c})"
                    );
                    assert!(f1 > 0.0 || f0 < 1e-300, "F_ex > 0");
                    let (l0, l1) = (last.in_scattering[c], now.in_scattering[c]);
                    assert!(
                        l1.abs() >= l0.abs(),
                        "L_in must grow: {l0} → {l1} at s = {s} ({dir:?}, ch {c})"
                    );
                }
                assert!(y_of(now.in_scattering) > y_of(last.in_scattering) || i > 150);
                last = now;
            }
        }
    }
}

/// The bound the module documents, in radiance: `|L − L_sky| ≤ F_bound · |L₀ − L_sky|`
/// with `F_bound = exp(−s Σ β e^(−α max(h_eye, h_point)))` from the sea-level
/// coefficients alone (independent of the module's path integral).
fn far_bound_radiance(
    atm: &Atmosphere,
    eye: [f64; 3],
    p: [f64; 3],
    l0: f64,
    sky: f64,
    c: usize,
) -> f64 {
    let s = ((p[0] - eye[0]).powi(2) + (p[1] - eye[1]).powi(2) + (p[2] - eye[2]).powi(2)).sqrt();
    let h = eye[1].max(p[1]);
    let k = atm.rayleigh()[c] * (-h / MOLECULE_SCALE_HEIGHT_M).exp()
        + atm.mie()[c] * (-h / HAZE_SCALE_HEIGHT_M).exp();
    (-s * k).exp() * (l0 - sky).abs()
}

#[test]
fn far_point_near_the_horizon_tends_to_the_dome_colour() {
    let displays = [
        seed_display(),
        Display::from(Tonemap::Reinhard),
        Display {
            tonemap: Tonemap::Seed,
            exposure_ev: 1.5,
        },
    ];
    for display in displays {
        far_limit_for(display);
    }
}

fn far_limit_for(display: Display) {
    // The dome's own colours: its horizon ring, baked by the dome code (f64 path).
    let dome = DomeMesh::new(DomeSpec::new(8, Some(4), 500.0, false).unwrap());
    let horizon = dome.rows.last().unwrap();
    for (t, zenith, azimuth) in [
        (2.0, 30.0, 90.0),
        (3.0, 45.0, 180.0),
        (6.0, 75.0, 200.0),
        (10.0, 88.0, 270.0),
        (1.7, 0.0, 0.0),
    ] {
        let sky = sky(t, zenith, azimuth);
        let dome_colours = bake_vertex_colours(&sky, &dome, display, Precision::F64);
        let aerial = AerialPerspective::new(&sky);
        let atm = *aerial.atmosphere();
        let eye = [0.0, 1.7, 0.0];
        let l0 = Daylight::new(&sky).lit_albedo([0.2, 0.25, 0.1], [0.0, 1.0, 0.0]);
        for v in horizon.first..horizon.first + horizon.len {
            let d = dome.directions[v as usize];
            let dome_rgb = dome_colours[v as usize];
            let l_sky = sky_radiance(&sky, d);
            assert_eq!(
                horizon_clamped([d[0], -0.01, d[2]]).map(|x| (x * 1e9).round()),
                [d[0], 0.0, d[2]].map(|x| (x * 1e9).round())
            );
            let mut last_err = f64::INFINITY;
            for s in [1e3, 1e4, 3e4, 1e5, 3e5, 1e6] {
                // On the ground at y = 0, just below the horizon seen from 1.7 m.
                let p = [s * d[0], 0.0, s * d[2]];
                let l = aerial.apply(eye, p, l0);
                let shown = display_rgb(display, l);
                // Radiance bound.
                for c in 0..3 {
                    let bound = far_bound_radiance(&atm, eye, p, l0[c], l_sky[c], c);
                    let err = (l[c] - l_sky[c]).abs();
                    assert!(
                        err <= bound * (1.0 + 1e-12) + 1e-12,
                        "T {t} θs {zenith} s {s} ch {c}: |ΔL| {err} > bound {bound}"
                    );
                }
                // Display bound: k (|ΔL_c| + |L_sky,c| |ΔY| / min(Y, Y_sky)), k = 2^EV/25.
                let dl: [f64; 3] = std::array::from_fn(|c| l[c] - l_sky[c]);
                let (y, y_sky) = (y_of(l), y_of(l_sky));
                let k = display.exposure_ev.exp2() / 25.0;
                let mut err_max = 0.0f64;
                for c in 0..3 {
                    let bound = k * (dl[c].abs() + l_sky[c].abs() * y_of(dl).abs() / y.min(y_sky));
                    let err = (shown[c] - dome_rgb[c] as f64).abs();
                    // + f32 rounding of the stored dome colour.
                    assert!(
                        err <= bound + 1e-7,
                        "T {t} θs {zenith} s {s} ch {c}: display error {err} > bound {bound}"
                    );
                    err_max = err_max.max(err);
                }
                assert!(
                    err_max <= last_err + 1e-7,
                    "error must shrink with distance"
                );
                last_err = err_max;
            }
            assert!(
                last_err < 1e-6,
                "T {t} θs {zenith}: 1000 km away still {last_err} off"
            );
            // The dome's f64 colour and our pipeline on the sky's radiance agree exactly.
            let ours = display_rgb(display, l_sky);
            let dome64 = display_linear_rgb(&sky, display, d);
            for c in 0..3 {
                assert!(
                    (ours[c] - dome64[c]).abs() < 1e-12,
                    "{ours:?} vs {dome64:?}"
                );
            }
        }
    }
}

#[test]
fn hazier_air_scatters_more_at_the_same_distance() {
    let eye = [0.0, 2.0, 0.0];
    let compass = |deg: f64| [deg.to_radians().sin(), 0.0, -deg.to_radians().cos()];
    // Hazier air scatters a larger fraction of every path: 1 − F_ex grows with T in
    // every channel, at every distance, for every sun.
    for (zenith, azimuth) in [(0.0, 0.0), (20.0, 180.0), (60.0, 90.0), (85.0, 300.0)] {
        for s in [10.0, 300.0, 3000.0, 20_000.0] {
            for view in [0.0, 90.0, 135.0, 270.0] {
                let d = compass(view);
                let p = [s * d[0], -0.02 * s, s * d[2]];
                let mut last = [0.0; 3];
                for t in [1.7, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 10.0] {
                    let path = AerialPerspective::new(&sky(t, zenith, azimuth)).path(eye, p);
                    for c in 0..3 {
                        let scattered = 1.0 - path.transmittance[c];
                        assert!(
                            scattered > last[c] || scattered == 1.0,
                            "T {t} s {s} ch {c}"
                        );
                        last[c] = scattered;
                    }
                }
            }
        }
    }
    // The pair, T 2 → 8: more in-scattered light at the same distance, for the
    // paths of a terrain (100 m – 2 km; 1 km with the sun 75° from the zenith), every
    // azimuth.
    for (zenith, reach) in [
        (0.0, 2000.0),
        (30.0, 2000.0),
        (45.0, 2000.0),
        (60.0, 2000.0),
        (75.0, 1000.0),
    ] {
        let (clear, hazy) = (sky(2.0, zenith, 180.0), sky(8.0, zenith, 180.0));
        for view in (0..8).map(|k| 45.0 * k as f64) {
            let d = compass(view);
            for s in [100.0, 500.0, 1000.0, 2000.0]
                .into_iter()
                .filter(|&s| s <= reach)
            {
                let p = [s * d[0], 0.0, s * d[2]];
                let y2 = y_of(AerialPerspective::new(&clear).path(eye, p).in_scattering);
                let y8 = y_of(AerialPerspective::new(&hazy).path(eye, p).in_scattering);
                assert!(
                    y8 > y2,
                    "θs {zenith} view {view} s {s}: T 8 {y8} ≤ T 2 {y2}"
                );
            }
        }
    }
    // Where it does not hold, the dome's own horizon is why: L_in → L_sky, and with a
    // low sun the Preetham horizon away from the sun is darker in hazier air (sunlight
    // through T = 8 haze at θs = 85° is ~700× weaker). The fraction still grows.
    let (clear, hazy) = (sky(2.0, 85.0, 300.0), sky(8.0, 85.0, 300.0));
    let d = compass(90.0);
    let p = [20_000.0 * d[0], 0.0, 20_000.0 * d[2]];
    let (a2, a8) = (
        AerialPerspective::new(&clear),
        AerialPerspective::new(&hazy),
    );
    let (y2, y8) = (
        y_of(a2.path(eye, p).in_scattering),
        y_of(a8.path(eye, p).in_scattering),
    );
    let (h2, h8) = (y_of(sky_radiance(&clear, d)), y_of(sky_radiance(&hazy, d)));
    assert!(
        y8 < y2 && h8 < h2 / 5.0,
        "the hazy low-sun horizon is darker: {h8} vs {h2}"
    );
    assert!(y8 / h8 > y2 / h2);
}

// ---------------------------------------------------------------------------------------
// Extinction formula.

/// Simpson's rule for `∫₀^s β e^(−α (h₀ + t cos θ)) dt` (independent of the closed form).
fn simpson_depth(beta: f64, alpha: f64, h0: f64, s: f64, cos_theta: f64) -> f64 {
    let n = 20_000;
    let h = s / n as f64;
    let f = |t: f64| beta * (-alpha * (h0 + t * cos_theta)).exp();
    let mut sum = f(0.0) + f(s);
    for i in 1..n {
        sum += if i % 2 == 1 { 4.0 } else { 2.0 } * f(i as f64 * h);
    }
    sum * h / 3.0
}

#[test]
fn horizontal_path_limit_of_the_optical_depth_is_exact_and_continuous() {
    let (beta, alpha, h0, s): (f64, f64, f64, f64) = (1.6e-4, 1.0 / 1200.0, 350.0, 25_000.0);
    let limit = beta * (-alpha * h0).exp() * s;
    // Exactly horizontal: the limit itself (no 0/0).
    for cos_theta in [0.0, -0.0] {
        let tau = path_optical_depth(beta, alpha, h0, s, cos_theta);
        assert!((tau - limit).abs() <= 1e-15 * limit, "{tau} vs {limit}");
    }
    assert_eq!(optical_depth_factor(0.0), 1.0);
    assert_eq!(optical_depth_factor(-0.0), 1.0);
    assert_eq!(optical_depth_factor(1e-310), 1.0);
    // Approaching it from both sides: |τ/limit − 1| ≈ |x|/2, x = α s cos θ.
    for k in 1..=16 {
        for sign in [1.0, -1.0] {
            let cos_theta = sign * 10f64.powi(-k);
            let x = alpha * s * cos_theta;
            let tau = path_optical_depth(beta, alpha, h0, s, cos_theta);
            assert!(tau.is_finite() && tau > 0.0);
            let rel = tau / limit - 1.0;
            let want = -x / 2.0 + x * x / 6.0;
            assert!(
                (rel - want).abs() <= 1e-14 + x.abs().powi(3),
                "cos θ {cos_theta}: τ/limit − 1 = {rel}, want ≈ {want}"
            );
        }
    }
    // Continuous across the series/quotient switch: compare with a longer series.
    let long_series = |x: f64| {
        let mut term = 1.0;
        let mut sum = 1.0;
        for n in 1..30 {
            term *= -x / (n as f64 + 1.0);
            sum += term;
        }
        sum
    };
    for x in [
        SERIES_BELOW * (1.0 - 1e-12),
        SERIES_BELOW,
        SERIES_BELOW * (1.0 + 1e-12),
        -SERIES_BELOW * (1.0 - 1e-12),
        -SERIES_BELOW * (1.0 + 1e-12),
        0.5,
        -0.5,
    ] {
        let got = optical_depth_factor(x);
        let want = long_series(x);
        assert!((got - want).abs() < 4e-16, "φ({x}) = {got}, want {want}");
    }
    // Against quadrature of the density integral for slanted paths.
    for cos_theta in [-0.9, -0.3, -1e-4, 1e-4, 0.5, 1.0] {
        for (beta, alpha) in [(1.36e-5, 1.0 / 8800.0), (1.6e-4, 1.0 / 1200.0)] {
            let s = 12_000.0;
            let h0 = 8_000.0;
            let tau = path_optical_depth(beta, alpha, h0, s, cos_theta);
            let want = simpson_depth(beta, alpha, h0, s, cos_theta);
            assert!(
                (tau / want - 1.0).abs() < 1e-9,
                "cos θ {cos_theta}: {tau} vs {want}"
            );
        }
    }
    // Through the atmosphere: eye and point at the same height.
    let atm = Atmosphere::new(3.0).unwrap();
    let tau = atm.optical_depth([0.0, 500.0, 0.0], [3000.0, 500.0, 4000.0]);
    for c in 0..3 {
        let want = 5000.0
            * (atm.rayleigh()[c] * (-500.0 / 8800.0f64).exp()
                + atm.mie()[c] * (-500.0 / 1200.0f64).exp());
        assert!((tau[c] / want - 1.0).abs() < 1e-14, "{tau:?}");
    }
}

#[test]
fn rayleigh_coefficients_match_the_conventions() {
    let want = [5.80e-6, 1.36e-5, 3.03e-5];
    for c in 0..3 {
        let got = rayleigh_total_scattering(WAVELENGTHS_M[c]);
        assert!(
            (got / want[c] - 1.0).abs() < 5e-3,
            "β_R({}) = {got:e}",
            WAVELENGTHS_M[c]
        );
    }
    let atm = Atmosphere::new(5.0).unwrap();
    for c in 0..3 {
        assert_eq!(
            atm.rayleigh()[c],
            rayleigh_total_scattering(WAVELENGTHS_M[c])
        );
    }
    // λ⁻⁴ exactly.
    let r = rayleigh_total_scattering(450e-9) / rayleigh_total_scattering(680e-9);
    assert!((r - (680.0f64 / 450.0).powi(4)).abs() < 1e-12);
}

#[test]
fn haze_agrees_with_the_angstrom_turbidity_of_the_same_paper() {
    // Two descriptions of the same haze in Preetham et al. 1999: the Mie coefficient
    // from turbidity (§5) integrated over the haze scale height, and the Ångström
    // optical depth β λ^−1.3 with β = 0.04608 T − 0.04586 (sun appendix).
    for t in [2.0, 3.0, 4.5, 6.0, 8.0, 10.0] {
        for c in 0..3 {
            let l = WAVELENGTHS_M[c];
            let from_mie = mie_total_scattering(l, t, MIE_K[c]) * 1200.0;
            let angstrom = (0.04608 * t - 0.04586) * (l * 1e6).powf(-1.3);
            // Within 20 %: the spectral slopes differ (λ^−(v−2) = λ^−2 against λ^−1.3),
            // so they agree best mid-spectrum (≈ 5 % at 550 nm).
            let tol = if c == 1 { 0.07 } else { 0.2 };
            assert!(
                (from_mie / angstrom - 1.0).abs() < tol,
                "T {t} λ {l}: {from_mie} vs {angstrom}"
            );
        }
        // Junge v = 4: β_M ∝ K(λ) λ⁻².
        let b = |c: usize| mie_total_scattering(WAVELENGTHS_M[c], t, MIE_K[c]);
        let want = (MIE_K[2] / MIE_K[0]) * (680.0f64 / 450.0).powi(2);
        assert!((b(2) / b(0) - want).abs() < 1e-12);
    }
    // Rayleigh optical depth of the exponential atmosphere vs the paper's sun fit
    // 0.008735 λ^−4.08 (Leckner): the same physics within 25 %.
    for l in WAVELENGTHS_M {
        let exp_atm = rayleigh_total_scattering(l) * 8800.0;
        let leckner = 0.008735 * (l * 1e6).powf(-4.08);
        assert!(
            (exp_atm / leckner - 1.0).abs() < 0.25,
            "{l}: {exp_atm} vs {leckner}"
        );
    }
}

#[test]
fn phase_functions_are_normalised() {
    // 2π ∫₋₁¹ P(μ) dμ = 1 by Simpson's rule.
    let integrate = |p: &dyn Fn(f64) -> f64| {
        let n = 200_000;
        let h = 2.0 / n as f64;
        let mut sum = p(-1.0) + p(1.0);
        for i in 1..n {
            sum += if i % 2 == 1 { 4.0 } else { 2.0 } * p(-1.0 + i as f64 * h);
        }
        2.0 * PI * sum * h / 3.0
    };
    assert!((integrate(&rayleigh_phase) - 1.0).abs() < 1e-10);
    for g in [0.0, 0.5, 0.8] {
        let i = integrate(&|mu| henyey_greenstein_phase(mu, g));
        assert!((i - 1.0).abs() < 1e-6, "HG g {g}: {i}");
    }
    assert!((rayleigh_phase(1.0) / rayleigh_phase(0.0) - 1.9324).abs() < 1e-12);
    assert!((henyey_greenstein_phase(0.3, 0.0) - 1.0 / (4.0 * PI)).abs() < 1e-15);
}

#[test]
fn single_scattering_alternative_vanishes_at_zero_and_grows() {
    let sky = sky(3.0, 50.0, 180.0);
    let atm = Atmosphere::of_sky(&sky);
    let day = Daylight::new(&sky);
    let eye = [0.0, 1.7, 0.0];
    assert_eq!(single_scattering_sun(&atm, &day, eye, eye), [0.0; 3]);
    let mut last = [0.0; 3];
    for i in 1..50 {
        let now = single_scattering_sun(&atm, &day, eye, [0.0, 0.0, 1000.0 * i as f64]);
        for c in 0..3 {
            assert!(now[c] > last[c]);
        }
        last = now;
    }
}

// ---------------------------------------------------------------------------------------
// Lighting.

#[test]
fn sky_irradiance_matches_the_environment_maps_ground() {
    // environment.rs integrates its own sky rows (θ midpoints, sin θ cos θ dθ dφ) and
    // shows a ground of albedo ρ as ρE/π; ours is a midpoint rule in cos θ.
    for (t, zenith, azimuth) in [(2.0, 10.0, 30.0), (3.0, 45.0, 180.0), (8.0, 85.0, 250.0)] {
        let sky = sky(t, zenith, azimuth);
        let spec = EnvironmentSpec::new(1024, 1.0, 0.0).unwrap();
        let (_, ground) = bake_environment(&sky, spec, Precision::F64, None);
        let ours = Daylight::new(&sky).sky_irradiance();
        for c in 0..3 {
            let theirs = PI * ground[c] as f64;
            assert!(
                (ours[c] / theirs - 1.0).abs() < 5e-3,
                "T {t} θs {zenith}: {ours:?} vs π·{ground:?}"
            );
        }
    }
    // The quadrature: a uniform sky of radiance L gives πL; L = cos θ gives 2π/3.
    let e = hemisphere_irradiance(|_| [1.0, 2.0, 3.0], 16, 8);
    for c in 0..3 {
        assert!((e[c] - PI * (c + 1) as f64).abs() < 1e-12);
    }
    let e = hemisphere_irradiance(|d| [d[1]; 3], 400, 4);
    assert!((e[0] - 2.0 * PI / 3.0).abs() < 1e-5);
}

#[test]
fn sunlight_follows_kasten_angstrom_and_a_solar_blackbody() {
    // Kasten's air mass: secant law where it holds, ≈ 36.5 on the horizon.
    assert!((relative_optical_mass(0.0) - 1.0).abs() < 1e-3);
    for deg in [20.0f64, 40.0, 60.0] {
        let m = relative_optical_mass(deg.to_radians());
        assert!(
            (m * deg.to_radians().cos() - 1.0).abs() < 5e-3,
            "{deg}: {m}"
        );
    }
    assert!((relative_optical_mass(std::f64::consts::FRAC_PI_2) - 36.5).abs() < 0.1);
    // Planckian locus at 6500 K (CIE tables: x 0.3135, y 0.3236).
    let (x, y) = planckian_chromaticity(6500.0);
    assert!(
        (x - 0.3135).abs() < 5e-4 && (y - 0.3236).abs() < 5e-4,
        "{x} {y}"
    );
    // Transmittance: Rayleigh + aerosol, per channel, at T = 3 overhead.
    let t = sun_transmittance(3.0, 0.0);
    let m = relative_optical_mass(0.0);
    let beta = 0.04608 * 3.0 - 0.04586;
    for c in 0..3 {
        let um = WAVELENGTHS_M[c] * 1e6;
        let want = (-m * (0.008735 * um.powf(-4.08) + beta * um.powf(-1.3))).exp();
        assert!((t[c] - want).abs() < 1e-12);
    }
    // The lower the sun, the dimmer and redder its light.
    let mut last: Option<[f64; 3]> = None;
    for deg in [0.0, 30.0, 60.0, 75.0, 85.0, 89.0, 90.0] {
        let e = Daylight::new(&sky(3.0, deg, 180.0)).sun_irradiance();
        if let Some(prev) = last {
            assert!(y_of(e) < y_of(prev));
            assert!(e[0] / e[2] > prev[0] / prev[2]);
        }
        last = Some(e);
    }
    // Plausible magnitudes (clear sky, high sun): direct normal ≈ 80–115 klx, sky on a
    // horizontal plane ≈ 10–40 klx.
    let day = Daylight::new(&sky(2.5, 10.0, 180.0));
    let (e_sun, e_sky) = (y_of(day.sun_irradiance()), y_of(day.sky_irradiance()));
    assert!((80.0..115.0).contains(&e_sun), "E_sun {e_sun} klx");
    assert!((10.0..40.0).contains(&e_sky), "E_sky {e_sky} klx");
}

#[test]
fn lit_albedo_is_lambert_under_sun_and_sky() {
    let sky = sky(3.0, 60.0, 90.0);
    let day = Daylight::new(&sky);
    let rho = [0.5, 0.4, 0.3];
    let (es, ek) = (day.sun_irradiance(), day.sky_irradiance());
    // Facing the sun (east, 30° above the horizon): full sun, sky view (1 + n_y)/2.
    let n = sky.sun_direction();
    let l = day.lit_albedo(rho, n);
    for c in 0..3 {
        let want = rho[c] / PI * (es[c] + ek[c] * (1.0 + n[1]) / 2.0);
        assert!((l[c] - want).abs() < 1e-12 * want);
    }
    // A wall facing west: no sun, half the sky.
    let l = day.lit_albedo(rho, [-1.0, 0.0, 0.0]);
    for c in 0..3 {
        assert!((l[c] - rho[c] / PI * ek[c] / 2.0).abs() < 1e-12);
    }
}

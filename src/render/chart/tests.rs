use super::*;
use crate::bake::{bake_texture, bake_vertex_colours, Precision, TextureSpec};
use crate::colour::Tonemap;
use crate::frame::SkyAngles;
use crate::geometry::adaptive::{mesh_with_rings, snap_ring_to};
use crate::geometry::dome::DomeSpec;
use crate::sky::{sun_from_degrees, Preetham1999};

/// The chart drawn pixel by pixel, each ray looked up on its own by
/// [`DomeMesh::hit`] (vertex colours) or converted to angles and sampled with the
/// sRGB curve evaluated per texel: the reference the chart must reproduce.
fn reference_chart(source: PreviewSource<'_>, side: u32) -> RgbImage {
    let mut img = RgbImage::new(side, side);
    let centre = side as f64 / 2.0;
    let margin = (side as f64 / 40.0).max(3.0);
    let radius = centre - margin;
    for py in 0..side {
        for px in 0..side {
            let dx = (px as f64 + 0.5 - centre) / radius;
            let dy = (py as f64 + 0.5 - centre) / radius;
            let r = dx.hypot(dy);
            if r > 1.0 {
                if dx.abs() * radius < 1.5 && dy < 0.0 {
                    img.put_pixel(px, py, image::Rgb([200, 200, 200]));
                }
                continue;
            }
            let zenith = r * FRAC_PI_2;
            let mut azimuth = (-dx).atan2(-dy);
            if azimuth < 0.0 {
                azimuth += TAU;
            }
            let rgb = reference_sample(source, SkyAngles { zenith, azimuth });
            img.put_pixel(px, py, image::Rgb(rgb.map(linear_to_srgb8)));
        }
    }
    img
}

fn reference_sample(source: PreviewSource<'_>, a: SkyAngles) -> [f64; 3] {
    match source {
        PreviewSource::VertexColours { mesh, colours } => {
            let d = a.direction();
            match mesh.hit(d) {
                Some((t, w)) => {
                    let mut rgb = [0.0; 3];
                    for k in 0..3 {
                        let c = colours[mesh.indices[3 * t + k] as usize];
                        for ch in 0..3 {
                            rgb[ch] += w[k].clamp(0.0, 1.0) * c[ch] as f64;
                        }
                    }
                    rgb
                }
                None => [0.0; 3],
            }
        }
        PreviewSource::Texture(img) => {
            let (w, h) = (img.width() as f64, img.height() as f64);
            let x = a.azimuth / TAU * w - 0.5;
            let y = (a.zenith / FRAC_PI_2 * h - 0.5).clamp(0.0, h - 1.0);
            let (x0, y0) = (x.floor(), y.floor());
            let (fx, fy) = (x - x0, y - y0);
            let texel = |xi: f64, yi: f64| {
                let xi = xi.rem_euclid(w) as u32;
                let yi = yi.clamp(0.0, h - 1.0) as u32;
                img.get_pixel(xi, yi)
                    .0
                    .map(|c| srgb_to_linear(c as f64 / 255.0))
            };
            let (a00, a10, a01, a11) = (
                texel(x0, y0),
                texel(x0 + 1.0, y0),
                texel(x0, y0 + 1.0),
                texel(x0 + 1.0, y0 + 1.0),
            );
            std::array::from_fn(|ch| {
                (a00[ch] * (1.0 - fx) + a10[ch] * fx) * (1.0 - fy)
                    + (a01[ch] * (1.0 - fx) + a11[ch] * fx) * fy
            })
        }
    }
}

/// SplitMix64, fixed seed.
struct Rng(u64);
impl Rng {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
}

fn sky() -> Preetham1999 {
    Preetham1999::new(3.0, sun_from_degrees(40.0, 200.0)).unwrap()
}

/// Pixels that differ, and the largest difference of a channel (codes).
fn compare(got: &RgbImage, want: &RgbImage) -> (usize, u8) {
    assert_eq!(got.dimensions(), want.dimensions());
    let (mut differ, mut worst) = (0, 0u8);
    for (g, w) in got.pixels().zip(want.pixels()) {
        let d = (0..3).map(|k| g[k].abs_diff(w[k])).max().unwrap();
        differ += (d > 0) as usize;
        worst = worst.max(d);
    }
    (differ, worst)
}

/// The meshes the chart is checked on: uniform shared and seamed layouts from the
/// coarsest to a fine one, and `--max-error`-style meshes (rings moved to uneven
/// zeniths, one onto the sun, columns turned).
fn meshes() -> Vec<(String, DomeMesh)> {
    let uniform = |m: u32, n: Option<u32>, seamed: bool| {
        DomeMesh::new(DomeSpec::new(m, n, 500.0, seamed).unwrap())
    };
    let mut out = vec![
        ("3×1".to_string(), uniform(3, Some(1), false)),
        ("7×3".to_string(), uniform(7, Some(3), false)),
        ("64".to_string(), uniform(64, None, false)),
        ("64 seamed".to_string(), uniform(64, None, true)),
        ("256".to_string(), uniform(256, None, false)),
        ("1024×64".to_string(), uniform(1024, Some(64), false)),
    ];
    for (m, n, offset, sun) in [(48u32, 12u32, 0.3, 0.7), (96, 40, 2.0, 1.2)] {
        // Rings crowded toward the horizon (θ ∝ √i), one moved onto the sun.
        let mut z: Vec<f64> = (1..=n)
            .map(|i| FRAC_PI_2 * (i as f64 / n as f64).sqrt())
            .collect();
        snap_ring_to(&mut z, sun);
        let spec = DomeSpec::new(m, Some(n), 500.0, false).unwrap();
        out.push((
            format!("adaptive {m}×{n}"),
            mesh_with_rings(spec, &z, offset),
        ));
    }
    out
}

fn check_vertex_colours(label: &str, mesh: &DomeMesh, colours: &[[f32; 3]], sides: &[u32]) {
    for &side in sides {
        let source = PreviewSource::VertexColours { mesh, colours };
        let got = render_sky_chart(source, side).unwrap();
        let want = reference_chart(source, side);
        let (differ, worst) = compare(&got, &want);
        assert!(
            worst <= 1 && differ * 1000 <= (side * side) as usize,
            "{label}, side {side}: {differ} pixels differ, by up to {worst}/255"
        );
    }
}

#[test]
fn vertex_colour_chart_equals_the_per_pixel_lookup() {
    let sky = sky();
    for (label, mesh) in meshes() {
        let colours = bake_vertex_colours(&sky, &mesh, Tonemap::Seed, Precision::F32);
        let sides: &[u32] = match label.as_str() {
            "64" | "adaptive 96×40" => &[16, 17, 511, 512, 2048],
            _ => &[16, 17, 511, 512],
        };
        check_vertex_colours(&format!("{label}, sky"), &mesh, &colours, sides);
    }
}

/// Colours that change abruptly from vertex to vertex make any wrong triangle or
/// weight show. (The shared layout only: a seamed mesh's duplicated vertices hold
/// one colour in a real file.)
#[test]
fn vertex_colour_chart_equals_the_per_pixel_lookup_for_noise() {
    let mut rng = Rng(7);
    for (label, mesh) in meshes() {
        if mesh.spec().texcoords() {
            continue;
        }
        let colours: Vec<[f32; 3]> = (0..mesh.vertex_count())
            .map(|_| [0, 1, 2].map(|_| rng.unit() as f32))
            .collect();
        check_vertex_colours(&format!("{label}, noise"), &mesh, &colours, &[17, 512]);
    }
}

#[test]
fn texture_chart_equals_the_per_pixel_lookup() {
    let sky = sky();
    let mut rng = Rng(11);
    let noise = RgbImage::from_fn(37, 11, |_, _| {
        image::Rgb([0, 1, 2].map(|_| rng.next_u64() as u8))
    });
    let baked = |w, h| {
        let spec = TextureSpec::new(w, h).unwrap();
        bake_texture(&sky, spec, Tonemap::Seed, Precision::F32, None)
    };
    for (label, texture) in [
        ("noise 37×11", noise),
        ("sky 1×1", baked(1, 1)),
        ("sky 256×64", baked(256, 64)),
        ("sky 2048×512", baked(2048, 512)),
    ] {
        let sides: &[u32] = if label == "sky 2048×512" {
            &[16, 17, 511, 512, 2048]
        } else {
            &[16, 17, 511, 512]
        };
        for &side in sides {
            let source = PreviewSource::Texture(&texture);
            let got = render_sky_chart(source, side).unwrap();
            let want = reference_chart(source, side);
            assert_eq!(compare(&got, &want), (0, 0), "{label}, side {side}");
        }
    }
}

/// The walk's neighbour across each edge holds that edge's two corners.
#[test]
fn walk_neighbours_share_the_edge() {
    for (label, mesh) in meshes() {
        let colours = vec![[0.0f32; 3]; mesh.vertex_count()];
        let walk = Walk::new(&mesh, &colours);
        let corner = |t: usize, k: usize| mesh.directions[mesh.indices[3 * t + k] as usize];
        let mut horizon = 0;
        for t in 0..mesh.triangle_count() {
            assert_eq!(walk.triangle(walk.cell(t)), t, "{label}");
            for k in 0..3 {
                let edge = [corner(t, (k + 1) % 3), corner(t, (k + 2) % 3)];
                match walk.neighbour(walk.cell(t), k).map(|c| walk.triangle(c)) {
                    Some(u) => {
                        let corners: Vec<[f64; 3]> = (0..3).map(|i| corner(u, i)).collect();
                        assert!(
                            edge.iter().all(|p| corners.contains(p)) && u != t,
                            "{label}: triangle {t} edge {k} → {u}"
                        );
                    }
                    None => {
                        assert!(edge.iter().all(|p| p[1] == 0.0), "{label}: {t} {k}");
                        horizon += 1;
                    }
                }
            }
        }
        assert_eq!(horizon, mesh.spec().segments() as usize, "{label}");
    }
}

/// `r² > 1` puts every pixel centre of every side on the same side of the rim as
/// `hypot(dx, dy) > 1`, checked at the pixels next to the rim on each row.
#[test]
fn the_rim_test_on_r_squared_agrees_with_hypot() {
    for side in PREVIEW_SIDE_RANGE.0..=PREVIEW_SIDE_RANGE.1 {
        let layout = Layout::new(side);
        for py in 0..side.div_ceil(2) {
            let dy = (py as f64 + 0.5 - layout.centre) / layout.radius;
            let half = (1.0 - dy * dy).max(0.0).sqrt() * layout.radius;
            let rim = (layout.centre - half).floor() as i64;
            for px in (rim - 2).max(0)..=(rim + 2).min(side as i64 - 1) {
                let dx = (px as f64 + 0.5 - layout.centre) / layout.radius;
                let s = dx * dx + dy * dy;
                assert_eq!(s > 1.0, dx.hypot(dy) > 1.0, "side {side} ({px}, {py})");
                assert!((s - 1.0).abs() > 3e-11, "side {side} ({px}, {py}): {s}");
            }
        }
    }
}

/// The series in r² give the directions of [`SkyAngles::direction`] at the chart's
/// angles to within a few units in the last place.
#[test]
fn chart_directions_match_the_angles() {
    let mut rng = Rng(5);
    let mut worst = 0.0f64;
    for i in 0..200_000 {
        let (dx, dy) = if i == 0 {
            (0.0, 0.0)
        } else {
            (2.0 * rng.unit() - 1.0, 2.0 * rng.unit() - 1.0)
        };
        let s = dx * dx + dy * dy;
        if s > 1.0 {
            continue;
        }
        let p = ChartPoint { dx, dy, s };
        let four = p.directions();
        for (q, (sx, sy)) in [(1.0, 1.0), (-1.0, 1.0), (1.0, -1.0), (-1.0, -1.0)]
            .into_iter()
            .enumerate()
        {
            let (x, y) = (sx * dx, sy * dy);
            let a = SkyAngles {
                zenith: x.hypot(y) * FRAC_PI_2,
                azimuth: (-x).atan2(-y).rem_euclid(TAU),
            };
            let want = a.direction();
            for k in 0..3 {
                worst = worst.max((four[q][k] - want[k]).abs());
            }
        }
    }
    assert!(worst < 1e-15, "{worst:e}");
}

/// The encoding table gives [`linear_to_srgb8`]'s code on both sides of every code
/// boundary, at the ends, and on a sweep of [0, 1].
#[test]
fn encoding_table_matches_linear_to_srgb8() {
    let t = Tables::shared();
    let mut values = vec![-1.0, -0.0, 0.0, 1.0, 1.5, f64::NAN, f64::INFINITY];
    for k in 0..255 {
        let b = t.upper[k];
        for step in -2i64..=2 {
            values.push(f64::from_bits((b.to_bits() as i64 + step) as u64));
        }
    }
    let mut rng = Rng(3);
    values.extend((0..200_000).map(|_| rng.unit()));
    values.extend((0..=100_000).map(|i| i as f64 / 100_000.0));
    for c in values {
        assert_eq!(t.encode(c), linear_to_srgb8(c), "{c:e}");
    }
    for i in 0..256 {
        assert_eq!(t.to_linear[i], srgb_to_linear(i as f64 / 255.0));
    }
}

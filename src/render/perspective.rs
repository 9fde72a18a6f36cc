//! The perspective view of a terrain under the dome: a pinhole camera at the eye and a
//! small software rasteriser (perspective-correct colour interpolation, a depth buffer,
//! near-plane clipping), with the dome's sky where no terrain is in the way.

use crate::colour::Display;
use crate::error::{Parameter, ParameterError, TerrainError};
use crate::geometry::terrain::TerrainMesh;
use crate::sky::SkyModel;
use glam::DVec3;
use rayon::prelude::*;

/// A perspective camera at the eye for [`render_perspective`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PerspectiveView {
    /// Image width, pixels.
    pub width: u32,
    /// Image height, pixels.
    pub height: u32,
    /// Compass azimuth the camera looks toward, radians (0 north, π/2 east).
    pub heading: f64,
    /// Elevation of the view axis above the horizon, radians (negative looks down).
    pub pitch: f64,
    /// Horizontal field of view, radians.
    pub horizontal_fov: f64,
    /// Samples per pixel side (1 – 4), averaged in linear light.
    pub supersample: u32,
}

impl PerspectiveView {
    /// A 16:9 view `width` pixels wide (the preview size; 960 gives 960 × 540) toward
    /// `heading` (radians), 3° below the horizon, 70° wide, 2 × 2 samples per pixel.
    /// The height is at least 16 pixels.
    pub fn toward(heading: f64, width: u32) -> Self {
        Self {
            width,
            height: ((width as u64 * 9 + 8) / 16).max(16) as u32,
            heading,
            pitch: -3f64.to_radians(),
            horizontal_fov: 70f64.to_radians(),
            supersample: 2,
        }
    }

    fn check(&self) -> Result<(), TerrainError> {
        let bad = |what: &str, allowed: &str, why: &str| {
            Err(TerrainError::Parameter(ParameterError::new(
                Parameter::View,
                what,
                allowed.to_string(),
                why.to_string(),
            )))
        };
        if !(16..=8192).contains(&self.width) || !(16..=8192).contains(&self.height) {
            return bad(
                &format!("{}x{}", self.width, self.height),
                "16 – 8192 pixels per side",
                "smaller shows nothing, larger only costs memory",
            );
        }
        if !(1..=4).contains(&self.supersample) {
            return bad(
                &self.supersample.to_string(),
                "1 – 4 samples per pixel side",
                "more costs time for no visible gain",
            );
        }
        if !(1f64.to_radians()..=150f64.to_radians()).contains(&self.horizontal_fov) {
            return bad(
                &format!("{}°", self.horizontal_fov.to_degrees()),
                "1° – 150° horizontal field of view",
                "a pinhole view distorts beyond 150°",
            );
        }
        if !self.heading.is_finite() {
            return bad(
                &format!("heading {}°", self.heading.to_degrees()),
                "any finite compass heading in degrees",
                "the camera needs a direction to look in",
            );
        }
        if !(-89f64.to_radians()..=89f64.to_radians()).contains(&self.pitch) {
            return bad(
                &format!("pitch {}°", self.pitch.to_degrees()),
                "-89° ≤ pitch ≤ 89°",
                "the camera's up direction is undefined looking straight up or down",
            );
        }
        Ok(())
    }
}

/// Nearest depth rasterised, metres in front of the eye (triangles are clipped there).
const NEAR_M: f64 = 0.01;

/// A vertex in camera space: (right, up, forward) metres and a linear colour.
#[derive(Debug, Clone, Copy)]
struct CamVertex {
    p: [f64; 3],
    colour: [f64; 3],
}

/// Renders what a viewer at `eye` sees: the terrain with its baked `colours` (linear
/// `COLOR_0`, interpolated perspective-correctly across each triangle as a GPU does,
/// nearest surface by a depth buffer, triangles clipped at 1 cm in front of the eye) and,
/// where no terrain is in the way, the dome's sky colour toward the pixel's direction
/// ([`crate::bake::display_linear_rgb`]; the dome is taken as infinitely far, i.e. without
/// the parallax of an eye off its centre). Directions below the horizon that meet no
/// terrain are black: the file has nothing there. sRGB-encoded 8-bit (IEC 61966-2-1).
///
/// # Panics
///
/// If `colours` does not hold one colour per terrain vertex.
pub fn render_perspective(
    sky: &dyn SkyModel,
    display: Display,
    terrain: &TerrainMesh,
    colours: &[[f32; 3]],
    eye: [f64; 3],
    view: PerspectiveView,
) -> Result<image::RgbImage, TerrainError> {
    view.check()?;
    assert_eq!(
        colours.len(),
        terrain.vertex_count(),
        "one colour per vertex"
    );
    let ss = view.supersample as usize;
    let (w, h) = (view.width as usize * ss, view.height as usize * ss);
    let forward = DVec3::from(
        crate::frame::SkyAngles {
            zenith: std::f64::consts::FRAC_PI_2 - view.pitch,
            azimuth: view.heading,
        }
        .direction(),
    );
    let right = {
        let r = forward.cross(DVec3::Y);
        r / r.length()
    };
    let up = right.cross(forward);
    let tan_x = (0.5 * view.horizontal_fov).tan();
    let tan_y = tan_x * h as f64 / w as f64;
    let to_screen = |p: [f64; 3]| {
        [
            (0.5 + 0.5 * p[0] / (p[2] * tan_x)) * w as f64,
            (0.5 - 0.5 * p[1] / (p[2] * tan_y)) * h as f64,
        ]
    };

    // Depth buffer of 1/z (0 = nothing) and colour.
    let mut inv_depth = vec![0.0f64; w * h];
    let mut pixels = vec![[0.0f64; 3]; w * h];
    let cam: Vec<CamVertex> = terrain
        .positions
        .iter()
        .zip(colours)
        .map(|(p, c)| {
            let v = DVec3::from(*p) - DVec3::from(eye);
            CamVertex {
                p: [v.dot(right), v.dot(up), v.dot(forward)],
                colour: c.map(f64::from),
            }
        })
        .collect();
    let mut poly: Vec<CamVertex> = Vec::with_capacity(4);
    for tri in terrain.indices.chunks_exact(3) {
        let t = [0, 1, 2].map(|k| cam[tri[k] as usize]);
        if t.iter().all(|v| v.p[2] < NEAR_M) {
            continue;
        }
        clip_near(t, &mut poly);
        for k in 1..poly.len().saturating_sub(1) {
            let v = [poly[0], poly[k], poly[k + 1]];
            let s = v.map(|x| to_screen(x.p));
            let area = (s[1][0] - s[0][0]) * (s[2][1] - s[0][1])
                - (s[2][0] - s[0][0]) * (s[1][1] - s[0][1]);
            if area.abs() < 1e-12 || !area.is_finite() {
                continue;
            }
            raster_triangle(v, s, area, (w, h), &mut inv_depth, &mut pixels);
        }
    }
    // Sky where nothing was drawn and the pixel looks above the horizon.
    pixels
        .par_chunks_mut(w)
        .zip(inv_depth.par_chunks(w))
        .enumerate()
        .for_each(|(py, (row, depth))| {
            let ny = 1.0 - 2.0 * (py as f64 + 0.5) / h as f64;
            for (px, (p, &z)) in row.iter_mut().zip(depth).enumerate() {
                if z > 0.0 {
                    continue;
                }
                let nx = 2.0 * (px as f64 + 0.5) / w as f64 - 1.0;
                let d = forward + nx * tan_x * right + ny * tan_y * up;
                let d = d / d.length();
                if d.y >= 0.0 {
                    *p = crate::bake::display_linear_rgb(sky, display, d.to_array());
                }
            }
        });
    Ok(downsample(&pixels, w, view.width, view.height, ss))
}

/// The triangle `t` clipped against the plane z = [`NEAR_M`] in front of the eye
/// (Sutherland–Hodgman, one plane) into `poly`: none, three or four vertices, the
/// cut edges' positions and colours interpolated linearly.
fn clip_near(t: [CamVertex; 3], poly: &mut Vec<CamVertex>) {
    poly.clear();
    for k in 0..3 {
        let (a, b) = (t[k], t[(k + 1) % 3]);
        let (ina, inb) = (a.p[2] >= NEAR_M, b.p[2] >= NEAR_M);
        if ina {
            poly.push(a);
        }
        if ina != inb {
            let s = (NEAR_M - a.p[2]) / (b.p[2] - a.p[2]);
            let lerp = |x: f64, y: f64| x + (y - x) * s;
            poly.push(CamVertex {
                p: std::array::from_fn(|i| lerp(a.p[i], b.p[i])),
                colour: std::array::from_fn(|i| lerp(a.colour[i], b.colour[i])),
            });
        }
    }
}

/// Rasterises the camera-space triangle `v` at screen positions `s` (signed area
/// `area`) into a `w × h` image: each pixel centre inside it takes the triangle's
/// perspective-correct colour where its 1/z is larger than the depth buffer's.
fn raster_triangle(
    v: [CamVertex; 3],
    s: [[f64; 2]; 3],
    area: f64,
    (w, h): (usize, usize),
    inv_depth: &mut [f64],
    pixels: &mut [[f64; 3]],
) {
    let x0 = s
        .iter()
        .map(|p| p[0])
        .fold(f64::INFINITY, f64::min)
        .floor()
        .max(0.0);
    let x1 = s
        .iter()
        .map(|p| p[0])
        .fold(f64::NEG_INFINITY, f64::max)
        .ceil();
    let y0 = s
        .iter()
        .map(|p| p[1])
        .fold(f64::INFINITY, f64::min)
        .floor()
        .max(0.0);
    let y1 = s
        .iter()
        .map(|p| p[1])
        .fold(f64::NEG_INFINITY, f64::max)
        .ceil();
    let (x1, y1) = (x1.min(w as f64), y1.min(h as f64));
    let iz = v.map(|x| 1.0 / x.p[2]);
    for py in y0 as usize..y1 as usize {
        for px in x0 as usize..x1 as usize {
            let (qx, qy) = (px as f64 + 0.5, py as f64 + 0.5);
            let edge = |a: [f64; 2], b: [f64; 2]| {
                ((b[0] - a[0]) * (qy - a[1]) - (qx - a[0]) * (b[1] - a[1])) / area
            };
            let b0 = edge(s[1], s[2]);
            let b1 = edge(s[2], s[0]);
            let b2 = edge(s[0], s[1]);
            if b0 < 0.0 || b1 < 0.0 || b2 < 0.0 {
                continue;
            }
            let z = b0 * iz[0] + b1 * iz[1] + b2 * iz[2];
            let i = py * w + px;
            if z <= inv_depth[i] {
                continue;
            }
            inv_depth[i] = z;
            pixels[i] = std::array::from_fn(|c| {
                (b0 * iz[0] * v[0].colour[c]
                    + b1 * iz[1] * v[1].colour[c]
                    + b2 * iz[2] * v[2].colour[c])
                    / z
            });
        }
    }
}

/// The supersampled linear `pixels` (`w` wide) averaged over each `ss × ss` block into
/// a `width × height` sRGB image.
fn downsample(
    pixels: &[[f64; 3]],
    w: usize,
    width: u32,
    height: u32,
    ss: usize,
) -> image::RgbImage {
    let mut img = image::RgbImage::new(width, height);
    let norm = 1.0 / (ss * ss) as f64;
    for (x, y, px) in img.enumerate_pixels_mut() {
        let mut sum = [0.0; 3];
        for sy in 0..ss {
            for sx in 0..ss {
                let p = pixels[(y as usize * ss + sy) * w + x as usize * ss + sx];
                for c in 0..3 {
                    sum[c] += p[c];
                }
            }
        }
        *px = image::Rgb(sum.map(|c| crate::colour::linear_to_srgb8(c * norm)));
    }
    img
}

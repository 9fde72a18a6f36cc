//! The preview chart: an all-sky picture of exactly what a file holds (vertex colours
//! interpolated as a renderer does, or the texture sampled bilinearly).
//!
//! The chart is symmetric about its centre lines, so each step fills four pixels at
//! (±x, ±y) from one distance from the centre (one zenith angle), and pairs of rows are
//! drawn in parallel. Across a vertex-coloured dome each quarter row walks the mesh: a
//! pixel's ray is tested against the triangle that held the previous pixel's ray (it is
//! inside when it lies on the inner side of the three planes through the centre and an
//! edge), and a ray outside steps to the neighbour across the edge it lies beyond; the
//! first ray of each quarter row, and a ray the walk does not settle within a few steps,
//! is looked up by [`DomeMesh::hit`]. The interpolation weights are the ray's distances to those
//! planes, normalised: the barycentric weights of the point where it meets the
//! triangle. A texture is sampled per pixel. sRGB decoding and encoding go through
//! tables that give the same values as [`srgb_to_linear`] and [`linear_to_srgb8`].

use crate::colour::{linear_to_srgb8, srgb_to_linear};
use crate::error::{Parameter, ParameterError};
use crate::geometry::dome::DomeMesh;
use image::RgbImage;
use rayon::prelude::*;
use std::f64::consts::{FRAC_PI_2, TAU};
use std::sync::OnceLock;
use walk::Walk;

mod walk;

/// What a preview shows: exactly what the file holds.
#[derive(Debug, Clone, Copy)]
#[non_exhaustive]
pub enum PreviewSource<'a> {
    /// The mesh with its stored linear `COLOR_0`, interpolated across each triangle
    /// as a renderer does (barycentric weights of the ray's hit point).
    VertexColours {
        /// The dome.
        mesh: &'a DomeMesh,
        /// Linear colours as a client decodes them from the file.
        colours: &'a [[f32; 3]],
    },
    /// The baked sRGB texture, sampled bilinearly in linear light (u wraps, v clamps).
    Texture(&'a RgbImage),
}

/// Smallest and largest preview side, pixels.
pub const PREVIEW_SIDE_RANGE: (u32, u32) = (16, 8192);

/// Renders an all-sky chart (azimuthal equidistant projection) as seen lying on the
/// ground looking up: zenith at the centre, horizon on the rim (radius ∝ θ),
/// **north at the top, east on the left**, south at the bottom, west on the right.
/// Pixels outside the horizon circle are black; a grey tick marks north on the rim.
pub fn render_sky_chart(source: PreviewSource<'_>, side: u32) -> Result<RgbImage, ParameterError> {
    if !(PREVIEW_SIDE_RANGE.0..=PREVIEW_SIDE_RANGE.1).contains(&side) {
        return Err(ParameterError::new(
            Parameter::PreviewSize,
            side,
            "16 ≤ side ≤ 8192 pixels",
            "smaller shows nothing, larger only costs memory",
        ));
    }
    let layout = Layout::new(side);
    let tables = Tables::shared();
    let mut img = RgbImage::new(side, side);
    match source {
        PreviewSource::VertexColours { mesh, colours } => {
            layout.draw(&mut img, tables, || MeshShader::new(mesh, colours))
        }
        PreviewSource::Texture(texture) => {
            layout.draw(&mut img, tables, || TextureShader::new(texture, tables))
        }
    }
    Ok(img)
}

/// A pixel inside the horizon circle: its offset from the centre in units of the disc's
/// radius (x to the right, y down the page) and its squared distance `s = r²` ∈ [0, 1]
/// (the zenith angle is θ = r·90°).
#[derive(Debug, Clone, Copy)]
struct ChartPoint {
    dx: f64,
    dy: f64,
    s: f64,
}

/// Taylor coefficients in s = r² of `cos(r·π/2)` (to s¹¹; the next term is below 1e-19).
const COS_IN_S: [f64; 12] = [
    1.0,
    -1.2337005501361697,
    0.25366950790104803,
    -0.02086348076335296,
    0.0009192602748394266,
    -2.5202042373060607e-05,
    4.710874778818172e-07,
    -6.386603083791852e-09,
    6.565963114979473e-11,
    -5.294400200734623e-13,
    3.437739179098607e-15,
    -1.8359916521552453e-17,
];

/// Taylor coefficients in s = r² of `sin(r·π/2) / r` (to s¹⁰; the next term is below
/// 2e-18).
const SIN_OVER_R_IN_S: [f64; 11] = [
    FRAC_PI_2,
    -0.6459640975062463,
    0.07969262624616705,
    -0.004681754135318688,
    0.00016044118478735983,
    -3.598843235212085e-06,
    5.692172921967927e-08,
    -6.688035109811468e-10,
    6.0669357311061955e-12,
    -4.377065467313742e-14,
    2.571422892860474e-16,
];

fn polynomial(coefficients: &[f64], s: f64) -> f64 {
    coefficients.iter().rev().fold(0.0, |acc, &c| acc * s + c)
}

impl ChartPoint {
    /// The zenith angle, radians: `hypot(dx, dy) · π/2`.
    fn zenith(self) -> f64 {
        self.dx.hypot(self.dy) * FRAC_PI_2
    }

    /// The unit view directions `(sin θ sin φ, cos θ, −sin θ cos φ)` of the four points
    /// (dx, dy), (−dx, dy), (dx, −dy), (−dx, −dy), where up the page is north and left
    /// is east (looking up from below): `(sin φ, cos φ) = (−dx, −dy) / r`. `sin θ / r`
    /// and `cos θ` are even in r, so their series in s need neither a square root nor a
    /// sine (within 1e-15 of the direction of the angles).
    fn directions(self) -> [[f64; 3]; 4] {
        let k = polynomial(&SIN_OVER_R_IN_S, self.s);
        let cos_t = polynomial(&COS_IN_S, self.s);
        let (x, z) = (-k * self.dx, k * self.dy);
        [
            [x, cos_t, z],
            [-x, cos_t, z],
            [x, cos_t, -z],
            [-x, cos_t, -z],
        ]
    }
}

/// What a chart shows.
trait Shader {
    /// The linear colours at the four points (dx, dy), (−dx, dy), (dx, −dy), (−dx, −dy)
    /// of `p`, each called in turn with a point next to its previous one.
    fn four(&mut self, p: ChartPoint) -> [[f64; 3]; 4];
}

/// Where the chart's disc lies in the image.
#[derive(Debug, Clone, Copy)]
struct Layout {
    side: u32,
    centre: f64,
    radius: f64,
}

impl Layout {
    fn new(side: u32) -> Self {
        let centre = side as f64 / 2.0;
        let margin = (side as f64 / 40.0).max(3.0);
        Self {
            side,
            centre,
            radius: centre - margin,
        }
    }

    /// Draws the chart: row py with its mirror row side − 1 − py in parallel, and the
    /// middle row of an odd side on its own. Each task has its own shader.
    fn draw<S: Shader>(&self, img: &mut RgbImage, tables: &Tables, shader: impl Fn() -> S + Sync) {
        let side = self.side as usize;
        let row = 3 * side;
        let half = side / 2;
        let buf: &mut [u8] = img;
        let (top, rest) = buf.split_at_mut(row * half);
        let (middle, bottom) = rest.split_at_mut(row * (side % 2));
        top.par_chunks_mut(row)
            .zip(bottom.par_chunks_mut(row).rev())
            .enumerate()
            .for_each(|(py, (t, b))| self.rows(py, t, Some(b), tables, &mut shader()));
        if !middle.is_empty() {
            self.rows(half, middle, None, tables, &mut shader());
        }
    }

    /// Fills row `py` of the upper half (`top`, `3 · side` bytes) and its mirror row
    /// (`bottom`; None for the middle row), left and right halves together, from the
    /// outside in. Outside the horizon circle pixels stay black but for the north tick
    /// in the margin above the rim.
    fn rows(
        &self,
        py: usize,
        top: &mut [u8],
        mut bottom: Option<&mut [u8]>,
        tables: &Tables,
        shader: &mut impl Shader,
    ) {
        let side = self.side as usize;
        let dy = (py as f64 + 0.5 - self.centre) / self.radius;
        let put = |row: &mut [u8], px: usize, rgb: [f64; 3]| {
            let out = &mut row[3 * px..3 * px + 3];
            for ch in 0..3 {
                out[ch] = tables.encode(rgb[ch]);
            }
        };
        for px in 0..side.div_ceil(2) {
            let mirror = side - 1 - px;
            let dx = (px as f64 + 0.5 - self.centre) / self.radius;
            // Outside when r = hypot(dx, dy) > 1. r² · radius² is a sum of two squared
            // half-integers (or integers) and never equals radius², so no pixel centre
            // has |r² − 1| below 4e-11: r² > 1 decides it the same way.
            let s = dx * dx + dy * dy;
            if s > 1.0 {
                if dx.abs() * self.radius < 1.5 && dy < 0.0 {
                    top[3 * px..3 * px + 3].copy_from_slice(&[200; 3]);
                    top[3 * mirror..3 * mirror + 3].copy_from_slice(&[200; 3]);
                }
                continue;
            }
            // The middle column of an odd side is its own mirror.
            let c = shader.four(ChartPoint { dx, dy, s });
            put(top, px, c[0]);
            if mirror != px {
                put(top, mirror, c[1]);
            }
            if let Some(b) = bottom.as_deref_mut() {
                put(b, px, c[2]);
                if mirror != px {
                    put(b, mirror, c[3]);
                }
            }
        }
    }
}

/// A texture sampled bilinearly in linear light between the four nearest texel
/// centres, u (azimuth) wrapping and v (zenith angle) clamped.
struct TextureShader<'a> {
    texels: &'a [[u8; 3]],
    width: usize,
    height: usize,
    to_linear: &'a [f64; 256],
}

impl<'a> TextureShader<'a> {
    fn new(img: &'a RgbImage, tables: &'a Tables) -> Self {
        Self {
            texels: img.as_raw().as_chunks::<3>().0,
            width: img.width() as usize,
            height: img.height() as usize,
            to_linear: &tables.to_linear,
        }
    }

    /// The colour at azimuth `atan2(−dx, −dy)` (radians, before it is taken into
    /// [0, 2π)) between texel rows `rows`, `fy` of the way to the second.
    #[inline(always)]
    fn sample(&self, atan2: f64, rows: [&[[u8; 3]]; 2], fy: f64) -> [f64; 3] {
        let w = self.width as f64;
        let azimuth = if atan2 < 0.0 { atan2 + TAU } else { atan2 };
        let x = azimuth / TAU * w - 0.5;
        // x ∈ [−½, w − ½]: its floor is −1 below 0, the truncation elsewhere, and the
        // columns x0 and x0 + 1 wrap by at most one turn.
        let x0 = if x < 0.0 { -1 } else { x as i64 };
        let fx = x - x0 as f64;
        let wrap = |i: i64| {
            let n = self.width as i64;
            (if i < 0 {
                i + n
            } else if i >= n {
                i - n
            } else {
                i
            }) as usize
        };
        let (c0, c1) = (wrap(x0), wrap(x0 + 1));
        let texel = |row: &[[u8; 3]], c: usize| row[c].map(|v| self.to_linear[v as usize]);
        let (a00, a10, a01, a11) = (
            texel(rows[0], c0),
            texel(rows[0], c1),
            texel(rows[1], c0),
            texel(rows[1], c1),
        );
        std::array::from_fn(|ch| {
            (a00[ch] * (1.0 - fx) + a10[ch] * fx) * (1.0 - fy)
                + (a01[ch] * (1.0 - fx) + a11[ch] * fx) * fy
        })
    }
}

impl Shader for TextureShader<'_> {
    #[inline(always)]
    fn four(&mut self, p: ChartPoint) -> [[f64; 3]; 4] {
        let h = self.height as f64;
        let y = (p.zenith() / FRAC_PI_2 * h - 0.5).clamp(0.0, h - 1.0);
        // y ≥ 0, so its floor is the truncation.
        let y0 = y as usize;
        let fy = y - y0 as f64;
        let row = |y: usize| &self.texels[y * self.width..][..self.width];
        let rows = [row(y0), row((y0 + 1).min(self.height - 1))];
        // atan2 is odd in its first argument, so the mirror columns' azimuths are the
        // negated ones.
        let top = (-p.dx).atan2(-p.dy);
        let bottom = (-p.dx).atan2(p.dy);
        [top, -top, bottom, -bottom].map(|a| self.sample(a, rows, fy))
    }
}

/// A vertex-coloured mesh, one walk per quarter row.
struct MeshShader<'a> {
    walks: [Walk<'a>; 4],
}

impl<'a> MeshShader<'a> {
    fn new(mesh: &'a DomeMesh, colours: &'a [[f32; 3]]) -> Self {
        Self {
            walks: std::array::from_fn(|_| Walk::new(mesh, colours)),
        }
    }
}

impl Shader for MeshShader<'_> {
    #[inline(always)]
    fn four(&mut self, p: ChartPoint) -> [[f64; 3]; 4] {
        let d = p.directions();
        let [a, b, c, e] = &mut self.walks;
        [a.shown(d[0]), b.shown(d[1]), c.shown(d[2]), e.shown(d[3])]
    }
}

/// The chart's sRGB tables, built once per process.
struct Tables {
    /// `srgb_to_linear(i / 255)` for each 8-bit code.
    to_linear: [f64; 256],
    /// `upper[k]`: the smallest linear value that [`linear_to_srgb8`] encodes above k.
    upper: [f64; 256],
    /// `start[b]`: the code of `(b − ½) / ENCODE_BINS`, for the values that round to
    /// b in units of 1/[`ENCODE_BINS`] (b = 0 ..= ENCODE_BINS).
    start: Vec<u8>,
}

/// Bins of the encoding table: each is narrower than the narrowest code interval
/// (1/(255·12.92) ≈ 3.0e-4 in linear), so at most one code boundary falls in a bin.
const ENCODE_BINS: usize = 4096;

/// Added to a value in [0, 2²⁰] it leaves the value rounded to an integer in the low
/// bits of the sum (1.5 · 2⁵²: the sum's unit in the last place is 1).
const ROUNDING: f64 = 6_755_399_441_055_744.0;

impl Tables {
    fn shared() -> &'static Tables {
        static SHARED: OnceLock<Tables> = OnceLock::new();
        SHARED.get_or_init(Tables::new)
    }

    fn new() -> Self {
        let to_linear = std::array::from_fn(|i| srgb_to_linear(i as f64 / 255.0));
        let mut upper = [f64::INFINITY; 256];
        for k in 0..255u8 {
            upper[k as usize] = first_above(k);
        }
        // Codes never decrease with the value, so a value's code is the number of
        // boundaries at or below it.
        let mut code = 0usize;
        let start = (0..=ENCODE_BINS)
            .map(|b| {
                let c = (b as f64 - 0.5) / ENCODE_BINS as f64;
                while code < 255 && upper[code] <= c {
                    code += 1;
                }
                code as u8
            })
            .collect();
        Self {
            to_linear,
            upper,
            start,
        }
    }

    /// [`linear_to_srgb8`] of `c` (clamped into [0, 1]; NaN gives 0): the code of the
    /// start of the bin c rounds to, or the next one if c lies at or above its boundary.
    #[inline(always)]
    fn encode(&self, c: f64) -> u8 {
        let c = if c > 0.0 { c } else { 0.0 };
        let c = if c < 1.0 { c } else { 1.0 };
        let bin = ((c * ENCODE_BINS as f64 + ROUNDING).to_bits() as u32) as usize;
        let code = self.start[bin];
        code + (c >= self.upper[code as usize]) as u8
    }
}

/// The smallest f64 in [0, 1] that [`linear_to_srgb8`] encodes above `k` (k < 255), by
/// bisection on the bit patterns of positive floats (ordered as the values), started
/// from a bracket about the curve's inverse at the rounding midpoint k + ½.
fn first_above(k: u8) -> f64 {
    let above = |c: f64| linear_to_srgb8(c) > k;
    let e = (k as f64 + 0.5) / 255.0;
    let guess = if e <= 0.04045 {
        e / 12.92
    } else {
        ((e + 0.055) / 1.055).powf(2.4)
    };
    let (mut lo, mut hi) = (guess * (1.0 - 1e-9), guess * (1.0 + 1e-9));
    if above(lo) || !above(hi) {
        (lo, hi) = (0.0, 1.0);
    }
    let (mut lo, mut hi) = (lo.to_bits(), hi.to_bits());
    while lo + 1 < hi {
        let mid = lo + (hi - lo) / 2;
        if above(f64::from_bits(mid)) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    f64::from_bits(hi)
}

#[cfg(test)]
mod tests;

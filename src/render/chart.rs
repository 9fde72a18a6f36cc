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

/// What a preview shows: exactly what the file holds.
#[derive(Debug, Clone, Copy)]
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

/// Steps a walk may take from the previous pixel's triangle before the pixel is looked
/// up by [`DomeMesh::hit`] instead (a pixel that crosses many triangles of a fine mesh).
const WALK_STEPS: usize = 8;

/// A triangle of the mesh's layout: in band 0 the zenith fan's triangle (zenith,
/// ring₁ j, ring₁ j+1) at segment j; in band b ≥ 1 (between rings b and b + 1) the
/// triangle (a₀, b₀, b₁) or, `upper`, (a₀, b₁, a₁) of upper ring a and lower ring b.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Cell {
    band: usize,
    seg: usize,
    upper: bool,
}

/// A triangle ready for testing rays: `normals[k]` is normal to the plane through the
/// centre and the edge opposite corner k, pointing into the triangle, so that the ray d
/// is inside when every `normals[k] · d ≥ 0` and corner k's weight is proportional to
/// `normals[k] · d`.
#[derive(Debug, Clone, Copy)]
struct Corners {
    cell: Cell,
    normals: [[f64; 3]; 3],
    colours: [[f64; 3]; 3],
}

/// The walk of a quarter row across a vertex-coloured dome: `at` is the triangle the
/// previous ray was in, if `on`.
struct Walk<'a> {
    mesh: &'a DomeMesh,
    colours: &'a [[f32; 3]],
    segments: usize,
    rings: usize,
    at: Corners,
    on: bool,
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

impl<'a> Walk<'a> {
    fn new(mesh: &'a DomeMesh, colours: &'a [[f32; 3]]) -> Self {
        Self {
            mesh,
            colours,
            segments: mesh.spec().segments() as usize,
            rings: mesh.spec().rings() as usize,
            at: Corners {
                cell: Cell {
                    band: 0,
                    seg: 0,
                    upper: false,
                },
                normals: [[0.0; 3]; 3],
                colours: [[0.0; 3]; 3],
            },
            on: false,
        }
    }

    /// The index of `c` in the mesh's triangle list.
    fn triangle(&self, c: Cell) -> usize {
        let m = self.segments;
        if c.band == 0 {
            c.seg
        } else {
            m + 2 * m * (c.band - 1) + 2 * c.seg + c.upper as usize
        }
    }

    /// The cell of triangle `t`.
    fn cell(&self, t: usize) -> Cell {
        let m = self.segments;
        if t < m {
            return Cell {
                band: 0,
                seg: t,
                upper: false,
            };
        }
        let u = t - m;
        Cell {
            band: 1 + u / (2 * m),
            seg: (u % (2 * m)) / 2,
            upper: u % 2 == 1,
        }
    }

    /// Moves the walk onto triangle `c` (off the mesh if `c` is degenerate).
    #[inline(never)]
    fn enter(&mut self, c: Cell) {
        let t = self.triangle(c);
        let v: [usize; 3] = std::array::from_fn(|k| self.mesh.indices[3 * t + k] as usize);
        let p = v.map(|i| self.mesh.directions[i]);
        let mut normals = [cross(p[1], p[2]), cross(p[2], p[0]), cross(p[0], p[1])];
        // The mesh is wound one way throughout; orient the planes by this triangle's
        // own turn so the inside is where all three are positive. Negating keeps the
        // planes of a shared edge exact opposites in both triangles.
        let det = dot(p[0], normals[0]);
        if det < 0.0 {
            normals = normals.map(|n| n.map(|c| -c));
        }
        let at = &mut self.at;
        at.cell = c;
        at.normals = normals;
        for k in 0..3 {
            at.colours[k] = self.colours[v[k]].map(f64::from);
        }
        self.on = det.abs() > 0.0;
    }

    /// The triangle across the edge opposite corner `k` of `c`; None across the horizon.
    fn neighbour(&self, c: Cell, k: usize) -> Option<Cell> {
        let (m, n) = (self.segments, self.rings);
        let next = if c.seg + 1 == m { 0 } else { c.seg + 1 };
        let prev = if c.seg == 0 { m - 1 } else { c.seg - 1 };
        let at = |band: usize, seg: usize, upper: bool| Some(Cell { band, seg, upper });
        match (c.band, c.upper, k) {
            // (zenith, ring₁ j, ring₁ j+1)
            (0, _, 0) => (n >= 2).then_some(Cell {
                band: 1,
                seg: c.seg,
                upper: true,
            }),
            (0, _, 1) => at(0, next, false),
            (0, _, _) => at(0, prev, false),
            // (a₀, b₀, b₁)
            (b, false, 0) => (b + 1 < n).then_some(Cell {
                band: b + 1,
                seg: c.seg,
                upper: true,
            }),
            (b, false, 1) => at(b, c.seg, true),
            (b, false, _) => at(b, prev, true),
            // (a₀, b₁, a₁)
            (b, true, 0) => at(b, next, false),
            (b, true, 1) => at(b - 1, c.seg, false),
            (b, true, _) => at(b, c.seg, false),
        }
    }

    /// The colour along unit `d` if it lies in triangle `at`: the corners' colours
    /// weighted by the ray's distances to the edge planes, normalised.
    #[inline(always)]
    fn inside(at: &Corners, d: [f64; 3]) -> Result<[f64; 3], [f64; 3]> {
        let e = at.normals.map(|n| dot(n, d));
        let sum = e[0] + e[1] + e[2];
        if e[0] >= 0.0 && e[1] >= 0.0 && e[2] >= 0.0 && sum > 0.0 {
            let scale = 1.0 / sum;
            Ok(std::array::from_fn(|ch| {
                (e[0] * at.colours[0][ch] + e[1] * at.colours[1][ch] + e[2] * at.colours[2][ch])
                    * scale
            }))
        } else {
            Err(e)
        }
    }

    /// The linear colour the mesh shows along unit `d`.
    #[inline(always)]
    fn shown(&mut self, d: [f64; 3]) -> [f64; 3] {
        if self.on {
            if let Ok(rgb) = Self::inside(&self.at, d) {
                return rgb;
            }
        }
        self.walk(d)
    }

    /// [`Walk::shown`] for a ray outside the previous triangle: steps across the edge
    /// the ray is furthest beyond until a triangle holds it.
    #[inline(never)]
    fn walk(&mut self, d: [f64; 3]) -> [f64; 3] {
        for _ in 0..WALK_STEPS {
            if !self.on {
                break;
            }
            let e = match Self::inside(&self.at, d) {
                Ok(rgb) => return rgb,
                Err(e) => e,
            };
            let k = if e[0] <= e[1] && e[0] <= e[2] {
                0
            } else if e[1] <= e[2] {
                1
            } else {
                2
            };
            // Not beyond any edge (a degenerate sum or NaN): look it up.
            match (e[k] < 0.0)
                .then(|| self.neighbour(self.at.cell, k))
                .flatten()
            {
                Some(next) => self.enter(next),
                None => break,
            }
        }
        self.look_up(d)
    }

    /// [`DomeMesh::hit`]'s triangle and weights for `d` (each weight clamped into
    /// [0, 1]), which the walk continues from.
    #[cold]
    fn look_up(&mut self, d: [f64; 3]) -> [f64; 3] {
        let Some((t, w)) = self.mesh.hit(d) else {
            self.on = false;
            return [0.0; 3];
        };
        self.enter(self.cell(t));
        let mut rgb = [0.0; 3];
        for k in 0..3 {
            let c = self.colours[self.mesh.indices[3 * t + k] as usize];
            for ch in 0..3 {
                rgb[ch] += w[k].clamp(0.0, 1.0) * c[ch] as f64;
            }
        }
        rgb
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
mod tests {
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
            bake_texture(&sky, spec, Tonemap::Seed, Precision::F32)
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
}

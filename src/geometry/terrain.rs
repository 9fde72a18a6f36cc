//! Terrain under the dome: a height field (a greyscale heightmap image or a built-in
//! procedural terrain) tessellated into a regular grid mesh. Geometry only: this module
//! knows nothing of glTF, colour or the sky.
//!
//! # Frame and layout (docs/CONVENTIONS.md §1)
//!
//! glTF's frame: +Y up, metres, **north = −Z, east = +X**. The terrain is a square of
//! side `size_m` centred on the dome's origin: x and z run over `[−size/2, size/2]`.
//! Heights lie on `y ∈ [h_min, h_max]` metres; **y = 0 is taken as sea level**, the
//! datum of the exponential density profile of [`crate::aerial`].
//!
//! A heightmap of W columns × H rows covers the whole square whatever its aspect ratio
//! (a non-square image gives rectangular cells). **Row 0 is the north edge (z = −size/2),
//! column 0 the west edge (x = −size/2)**: the image reads like a map with north up.
//! Sample code 0 maps to `h_min` and the largest code (255 or 65535) to `h_max`,
//! linearly in between, so a heightmap that does not use its full code range does not
//! reach the ends of the height range.
//!
//! # Mesh
//!
//! Vertex `(r, c)` (row r north → south, column c west → east) has index `r·columns + c`.
//! Decimation by k keeps sample rows and columns `0, k, 2k, …` **and always the last
//! one** (so the footprint stays exact; the last cell may be narrower):
//! `⌈(n − 1)/k⌉ + 1` vertices along a side of n samples. Each cell has two triangles,
//! `(NW, SW, NE)` and `(NE, SW, SE)`, **counter-clockwise seen from above** (front faces
//! up; the cell diagonal runs from SW to NE). Normals come from the height field by
//! central differences on the decimated grid (one-sided on the edges):
//! `n ∝ (−∂h/∂x, 1, −∂h/∂z)`, unit length, always with `n_y > 0`.

pub use crate::error::TerrainError;
use crate::error::{Parameter, ParameterError};
use std::fmt;
use std::path::{Path, PathBuf};

/// Smallest terrain side, metres.
pub const SIZE_MIN_M: f64 = 0.01;
/// Largest terrain side, metres: its half diagonal (1.0e7 m) is the largest dome radius
/// ([`crate::geometry::dome::RADIUS_MAX_M`]).
pub const SIZE_MAX_M: f64 = 1.414e7;
/// Lowest terrain height accepted, metres (y = 0 is sea level).
pub const HEIGHT_MIN_M: f64 = -1_000.0;
/// Highest terrain height accepted, metres.
pub const HEIGHT_MAX_M: f64 = 10_000.0;
/// Largest decimation step.
pub const DECIMATE_MAX: u32 = 65_536;
/// Fewest samples per side of a procedural terrain.
pub const PROCEDURAL_SAMPLES_MIN: u32 = 2;
/// Most samples per side of a procedural terrain.
pub const PROCEDURAL_SAMPLES_MAX: u32 = 4_096;
/// Default samples per side of the procedural terrain (256 cells).
pub const PROCEDURAL_SAMPLES_DEFAULT: u32 = 257;
/// Most vertices in one terrain mesh (2²⁴, as for the dome): decimate larger heightmaps.
pub const VERTICES_MAX: u64 = 1 << 24;
/// Default eye height above the terrain at the centre, metres (a standing adult's eyes).
pub const DEFAULT_EYE_HEIGHT_M: f64 = 1.7;
/// Least clearance of the eye above the surface under it, metres. f32 vertex positions
/// round heights by up to ≈ 0.5 mm at 10 km, so a smaller gap could put the stored
/// surface above the eye.
pub const EYE_CLEARANCE_MIN_M: f64 = 0.01;

trait Invalid {
    fn invalid(
        parameter: Parameter,
        value: impl fmt::Display,
        allowed: impl Into<std::borrow::Cow<'static, str>>,
        why: impl Into<std::borrow::Cow<'static, str>>,
    ) -> Self;
}

impl Invalid for TerrainError {
    fn invalid(
        parameter: Parameter,
        value: impl fmt::Display,
        allowed: impl Into<std::borrow::Cow<'static, str>>,
        why: impl Into<std::borrow::Cow<'static, str>>,
    ) -> Self {
        TerrainError::Parameter(ParameterError::new(parameter, value, allowed, why))
    }
}

/// Where the heights come from.
#[derive(Debug, Clone, PartialEq)]
pub enum TerrainSource {
    /// A greyscale PNG (8- or 16-bit, optionally with an alpha channel, which is ignored).
    Heightmap(PathBuf),
    /// The built-in procedural terrain ([`procedural_height_field`]).
    Procedural {
        /// Seed: equal seeds give bit-identical terrains on every platform.
        seed: u64,
        /// Samples per side (a `samples × samples` grid).
        samples: u32,
    },
}

/// The checked description of a terrain.
#[derive(Debug, Clone, PartialEq)]
pub struct TerrainSpec {
    source: TerrainSource,
    size_m: f64,
    height_range_m: [f64; 2],
    decimate: u32,
}

impl TerrainSpec {
    /// Checks and builds a terrain description.
    ///
    /// - `size_m`: side of the square, [`SIZE_MIN_M`] … [`SIZE_MAX_M`];
    /// - `height_range_m = [h_min, h_max]`: finite, `h_min ≤ h_max` (equal gives a flat
    ///   terrain), both within [`HEIGHT_MIN_M`] … [`HEIGHT_MAX_M`];
    /// - `decimate`: take every k-th sample, 1 … [`DECIMATE_MAX`] (1 keeps all);
    /// - a procedural source's `samples`: [`PROCEDURAL_SAMPLES_MIN`] …
    ///   [`PROCEDURAL_SAMPLES_MAX`].
    ///
    /// The heightmap file is only read by [`TerrainMesh::new`].
    pub fn new(
        source: TerrainSource,
        size_m: f64,
        height_range_m: [f64; 2],
        decimate: u32,
    ) -> Result<Self, TerrainError> {
        if !(SIZE_MIN_M..=SIZE_MAX_M).contains(&size_m) {
            let why = if !size_m.is_finite() {
                "the size must be a finite number"
            } else if size_m < SIZE_MIN_M {
                "a terrain needs a positive extent"
            } else {
                "the terrain must fit inside the largest dome (radius 1e7 m)"
            };
            return Err(TerrainError::invalid(
                Parameter::TerrainSize,
                crate::error::shown_outside(size_m, |s| (SIZE_MIN_M..=SIZE_MAX_M).contains(&s)),
                "0.01 ≤ size ≤ 1.414e7 (metres, side of the square)",
                why,
            ));
        }
        let [lo, hi] = height_range_m;
        // The range as a refusal shows it: with the digits that keep it refused.
        let range_text =
            |refused: fn(&[f64]) -> bool| crate::error::shown_refused(&[lo, hi], refused);
        if !(lo.is_finite() && hi.is_finite()) {
            return Err(TerrainError::invalid(
                Parameter::TerrainHeightRange,
                range_text(|h| !h.iter().all(|v| v.is_finite())),
                "-1000 ≤ h_min ≤ h_max ≤ 10000 (metres)",
                "heights must be finite numbers",
            ));
        }
        if lo > hi {
            return Err(TerrainError::invalid(
                Parameter::TerrainHeightRange,
                range_text(|h| h[0] > h[1]),
                "-1000 ≤ h_min ≤ h_max ≤ 10000 (metres)",
                "the range is inverted: give the lowest height first",
            ));
        }
        if lo < HEIGHT_MIN_M || hi > HEIGHT_MAX_M {
            return Err(TerrainError::invalid(
                Parameter::TerrainHeightRange,
                range_text(|h| h[0] < HEIGHT_MIN_M || h[1] > HEIGHT_MAX_M),
                "-1000 ≤ h_min ≤ h_max ≤ 10000 (metres)",
                "y = 0 is sea level; the haze and molecule density profiles \
                 (scale heights 1.2 km and 8.8 km) and the ground-level sky model \
                 describe the lower atmosphere only",
            ));
        }
        if !(1..=DECIMATE_MAX).contains(&decimate) {
            return Err(TerrainError::invalid(
                Parameter::Decimate,
                decimate,
                "1 ≤ k ≤ 65536 (keep every k-th sample; 1 keeps all)",
                "a step of 0 takes no samples",
            ));
        }
        if let TerrainSource::Procedural { samples, .. } = source {
            if !(PROCEDURAL_SAMPLES_MIN..=PROCEDURAL_SAMPLES_MAX).contains(&samples) {
                return Err(TerrainError::invalid(
                    Parameter::TerrainSamples,
                    samples,
                    "2 ≤ samples ≤ 4096 (per side)",
                    "a grid needs two samples per side; 4096² = 16777216 is the most vertices a mesh holds",
                ));
            }
        }
        Ok(Self {
            source,
            size_m,
            height_range_m,
            decimate,
        })
    }

    /// Where the heights come from.
    pub fn source(&self) -> &TerrainSource {
        &self.source
    }
    /// Side of the square, metres.
    pub fn size_m(&self) -> f64 {
        self.size_m
    }
    /// `[h_min, h_max]`, metres.
    pub fn height_range_m(&self) -> [f64; 2] {
        self.height_range_m
    }
    /// Decimation step k.
    pub fn decimate(&self) -> u32 {
        self.decimate
    }
}

/// A grid of normalised heights in [0, 1], row 0 north, column 0 west.
#[derive(Debug, Clone, PartialEq)]
pub struct HeightField {
    /// Samples west → east.
    pub columns: u32,
    /// Samples north → south.
    pub rows: u32,
    /// `rows × columns` values in [0, 1], row-major (row 0 first).
    pub samples: Vec<f64>,
}

impl HeightField {
    /// The sample at (row, column).
    pub fn at(&self, row: u32, column: u32) -> f64 {
        self.samples[row as usize * self.columns as usize + column as usize]
    }
}

/// Reads a greyscale PNG heightmap into normalised heights: `code / 255` (8-bit) or
/// `code / 65535` (16-bit). Grey + alpha is accepted, the alpha ignored.
///
/// Errors name the path and the reason: a missing or unreadable file, a file that is not
/// a decodable image, a colour (non-greyscale) image, or fewer than 2 × 2 pixels; a
/// file that is not regular, larger than 256 MiB or declares more than 2²⁶ pixels is
/// refused before it is decoded ([`super::heightmap`]).
pub fn load_heightmap(path: &Path) -> Result<HeightField, TerrainError> {
    let fail = |why: String| TerrainError::Heightmap {
        path: path.to_path_buf(),
        why,
    };
    // Bounded: a regular file, at most 256 MiB, header checked before decoding
    // (crate::geometry::heightmap).
    let img = match super::heightmap::read(path) {
        Ok(img) => img,
        Err(super::heightmap::Refusal::File(why)) => return Err(fail(why)),
        Err(super::heightmap::Refusal::TooLarge(size)) => {
            return Err(TerrainError::invalid(
                Parameter::HeightmapSize,
                format!("{size} ({})", path.display()),
                "at most 67108864 pixels (8192 × 8192), each side at most 65536",
                "every pixel becomes a height sample in memory, and the mesh keeps at most 16777216 vertices after --decimate",
            ))
        }
    };
    let (columns, rows) = (img.width(), img.height());
    let samples: Vec<f64> = match &img {
        image::DynamicImage::ImageLuma8(g) => g.pixels().map(|p| p.0[0] as f64 / 255.0).collect(),
        image::DynamicImage::ImageLumaA8(g) => g.pixels().map(|p| p.0[0] as f64 / 255.0).collect(),
        image::DynamicImage::ImageLuma16(g) => {
            g.pixels().map(|p| p.0[0] as f64 / 65535.0).collect()
        }
        image::DynamicImage::ImageLumaA16(g) => {
            g.pixels().map(|p| p.0[0] as f64 / 65535.0).collect()
        }
        other => {
            return Err(fail(format!(
                "a {:?} image is not greyscale: heights are read from a single grey \
                 channel (8- or 16-bit); convert it, e.g. `magick IN -colorspace Gray \
                 -depth 16 OUT.png`",
                other.color()
            )))
        }
    };
    if columns < 2 || rows < 2 {
        return Err(TerrainError::invalid(
            Parameter::HeightmapSize,
            format!("{columns}x{rows} ({})", path.display()),
            "at least 2 × 2 pixels",
            "a grid cell needs two samples in each direction",
        ));
    }
    Ok(HeightField {
        columns,
        rows,
        samples,
    })
}

/// SplitMix64's finaliser (Steele, Lea & Flood 2014): a well-mixed 64-bit hash.
fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Lattice value in [0, 1) for one octave and integer lattice point.
fn lattice(seed: u64, octave: u32, i: i64, j: i64) -> f64 {
    let h = mix64(
        seed ^ mix64(
            (octave as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)
                ^ mix64((i as u64).wrapping_mul(0xD6E8_FEB8_6659_FD93) ^ (j as u64)),
        ),
    );
    (h >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// Quintic fade `6t⁵ − 15t⁴ + 10t³` (C² at the lattice lines).
fn fade(t: f64) -> f64 {
    t * t * t * (t * (t * 6.0 - 15.0) + 10.0)
}

/// Value noise of one octave at lattice coordinates (u, v).
fn value_noise(seed: u64, octave: u32, u: f64, v: f64) -> f64 {
    let (i0, j0) = (u.floor(), v.floor());
    let (fu, fv) = (fade(u - i0), fade(v - j0));
    let (i, j) = (i0 as i64, j0 as i64);
    let a = lattice(seed, octave, i, j);
    let b = lattice(seed, octave, i + 1, j);
    let c = lattice(seed, octave, i, j + 1);
    let d = lattice(seed, octave, i + 1, j + 1);
    let top = a + (b - a) * fu;
    let bottom = c + (d - c) * fu;
    top + (bottom - top) * fv
}

/// Octaves of the procedural terrain's noise.
pub const PROCEDURAL_OCTAVES: u32 = 7;
/// Lattice cells across the terrain in the first (coarsest) octave.
pub const PROCEDURAL_BASE_CELLS: f64 = 3.0;

/// `(sin, cos)` of the lattice rotation of each octave, multiples of 37.5° (written out,
/// so no platform's `sin` enters the terrain).
const OCTAVE_ROTATIONS: [(f64, f64); PROCEDURAL_OCTAVES as usize] = [
    (0.0, 1.0),
    (0.608_761_429_008_720_6, 0.793_353_340_291_235_2),
    (0.965_925_826_289_068_3, 0.258_819_045_102_520_8),
    (0.923_879_532_511_286_7, -0.382_683_432_365_089_8),
    (0.5, -0.866_025_403_784_438_6),
    (-0.130_526_192_220_051_6, -0.991_444_861_373_810_4),
    (-0.707_106_781_186_547_5, -0.707_106_781_186_547_5),
];

fn smoothstep(e0: f64, e1: f64, x: f64) -> f64 {
    let t = ((x - e0) / (e1 - e0)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// The built-in procedural terrain: rolling ground around the centre rising to ridged
/// mountains from about a fifth of the way out, so the default eye (at the centre) sees
/// ridge behind ridge receding into the haze in every direction.
///
/// Our own fractal value noise over [`PROCEDURAL_OCTAVES`] octaves (lattice doubling
/// and amplitude halving per octave from [`PROCEDURAL_BASE_CELLS`] cells across, each
/// octave's lattice turned by a further 37.5° about the centre; lattice values from a
/// SplitMix64 hash of (seed, octave, i, j), quintic interpolation): `rolling` is its
/// plain sum (fBm), `ridged` the sum of `(1 − |2n − 1|)²` per octave (sharp crests), and
/// the height is `0.2·rolling + ridged · smoothstep(0.1, 0.7, r)`, r the distance from
/// the centre over the half side, normalised so that the field spans [0, 1] exactly.
/// Integer hashing and IEEE arithmetic only: bit-identical on every
/// platform for a seed; different seeds give different terrains.
pub fn procedural_height_field(seed: u64, samples: u32) -> HeightField {
    use rayon::prelude::*;
    let n = samples.max(2);
    let last = (n - 1) as f64;
    let height = |row: u32, column: u32| {
        let (u, v) = (column as f64 / last, row as f64 / last);
        let (mut rolling, mut ridged, mut norm) = (0.0, 0.0, 0.0);
        let mut amplitude = 1.0;
        let mut frequency = PROCEDURAL_BASE_CELLS;
        for (octave, (sin_a, cos_a)) in OCTAVE_ROTATIONS.iter().enumerate() {
            // Each octave's lattice turned by its own angle: no axis-aligned crests.
            let (x, z) = (u - 0.5, v - 0.5);
            let (ru, rv) = (cos_a * x - sin_a * z, sin_a * x + cos_a * z);
            let noise = value_noise(seed, octave as u32, ru * frequency, rv * frequency);
            let crest = 1.0 - (2.0 * noise - 1.0).abs();
            rolling += amplitude * noise;
            ridged += amplitude * crest * crest;
            norm += amplitude;
            amplitude *= 0.5;
            frequency *= 2.0;
        }
        let r = (2.0 * u - 1.0).hypot(2.0 * v - 1.0);
        let mountains = smoothstep(0.1, 0.7, r);
        0.2 * rolling / norm + ridged / norm * mountains
    };
    // Rows in parallel; each sample depends on its own coordinates only.
    let height = &height;
    let values: Vec<f64> = (0..n)
        .into_par_iter()
        .flat_map_iter(|row| (0..n).map(move |column| height(row, column)))
        .collect();
    let lo = values.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let span = hi - lo;
    let samples = values
        .into_iter()
        .map(|h| if span > 0.0 { (h - lo) / span } else { 0.0 })
        .collect();
    HeightField {
        columns: n,
        rows: n,
        samples,
    }
}

/// Indices kept by decimation: `0, k, 2k, …` and always `n − 1`.
pub fn decimated_indices(n: u32, k: u32) -> Vec<u32> {
    let k = k.max(1);
    let mut v: Vec<u32> = (0..n).step_by(k as usize).collect();
    if *v.last().expect("n ≥ 1") != n - 1 {
        v.push(n - 1);
    }
    v
}

/// Vertices along a side of `n` samples decimated by `k`: `⌈(n − 1)/k⌉ + 1`.
pub fn decimated_count(n: u32, k: u32) -> u32 {
    (n - 1).div_ceil(k.max(1)) + 1
}

/// A terrain grid mesh (f64 positions; round to f32 when storing).
#[derive(Debug, Clone, PartialEq)]
pub struct TerrainMesh {
    /// Vertices west → east.
    pub columns: u32,
    /// Vertices north → south.
    pub rows: u32,
    /// Positions in metres, glTF frame; vertex `(r, c)` at index `r·columns + c`.
    pub positions: Vec<[f64; 3]>,
    /// Unit normals from central differences, `n_y > 0`.
    pub normals: Vec<[f64; 3]>,
    /// Triangle list, counter-clockwise seen from above.
    pub indices: Vec<u32>,
    /// Component-wise minimum of the f32-rounded positions (exact, for the accessor).
    pub min: [f32; 3],
    /// Component-wise maximum of the f32-rounded positions (exact, for the accessor).
    pub max: [f32; 3],
    /// Side of the square, metres.
    pub size_m: f64,
    /// `[h_min, h_max]` the samples were mapped to, metres.
    pub height_range_m: [f64; 2],
    /// x of each column, metres (west → east, increasing).
    xs: Vec<f64>,
    /// z of each row, metres (north → south, increasing).
    zs: Vec<f64>,
}

impl TerrainMesh {
    /// Builds the mesh of `spec`, reading the heightmap or generating the procedural field.
    pub fn new(spec: &TerrainSpec) -> Result<Self, TerrainError> {
        let field = match spec.source() {
            TerrainSource::Heightmap(path) => load_heightmap(path)?,
            TerrainSource::Procedural { seed, samples } => procedural_height_field(*seed, *samples),
        };
        Self::from_height_field(&field, spec.size_m, spec.height_range_m, spec.decimate)
    }

    /// Builds the mesh from normalised heights: `y = (1 − v)·h_min + v·h_max` (exact at
    /// both ends), decimated by `decimate`. `size_m`, the range and `decimate` are taken
    /// as checked by [`TerrainSpec::new`]; the field must be at least 2 × 2.
    pub fn from_height_field(
        field: &HeightField,
        size_m: f64,
        height_range_m: [f64; 2],
        decimate: u32,
    ) -> Result<Self, TerrainError> {
        if field.columns < 2 || field.rows < 2 {
            return Err(TerrainError::invalid(
                Parameter::HeightmapSize,
                format!("{}x{}", field.columns, field.rows),
                "at least 2 × 2 samples",
                "a grid cell needs two samples in each direction",
            ));
        }
        let cols_kept = decimated_indices(field.columns, decimate);
        let rows_kept = decimated_indices(field.rows, decimate);
        let vertex_count = cols_kept.len() as u64 * rows_kept.len() as u64;
        if vertex_count > VERTICES_MAX {
            return Err(TerrainError::invalid(
                Parameter::TerrainVertexCount,
                vertex_count,
                "at most 16777216 vertices",
                "decimate the heightmap (keep every k-th sample) to fit",
            ));
        }
        let (columns, rows) = (cols_kept.len() as u32, rows_kept.len() as u32);
        let half = 0.5 * size_m;
        // Sample index i of n maps to −S/2 + S·i/(n − 1); the ends exactly to ±S/2.
        let coord = |i: u32, n: u32| {
            if i == 0 {
                -half
            } else if i == n - 1 {
                half
            } else {
                -half + size_m * (i as f64 / (n - 1) as f64)
            }
        };
        let xs: Vec<f64> = cols_kept.iter().map(|&c| coord(c, field.columns)).collect();
        let zs: Vec<f64> = rows_kept.iter().map(|&r| coord(r, field.rows)).collect();
        let [lo, hi] = height_range_m;
        let height = |v: f64| {
            if v >= 1.0 {
                hi
            } else if v <= 0.0 {
                lo
            } else {
                (1.0 - v) * lo + v * hi
            }
        };
        let n = vertex_count as usize;
        let mut positions = Vec::with_capacity(n);
        for (ri, &r) in rows_kept.iter().enumerate() {
            for (ci, &c) in cols_kept.iter().enumerate() {
                positions.push([xs[ci], height(field.at(r, c)), zs[ri]]);
            }
        }
        let cols = columns as usize;
        let y = |r: usize, c: usize| positions[r * cols + c][1];
        let mut normals = Vec::with_capacity(n);
        for r in 0..rows as usize {
            let (r0, r1) = (r.saturating_sub(1), (r + 1).min(rows as usize - 1));
            for c in 0..cols {
                let (c0, c1) = (c.saturating_sub(1), (c + 1).min(cols - 1));
                let dhdx = (y(r, c1) - y(r, c0)) / (xs[c1] - xs[c0]);
                let dhdz = (y(r1, c) - y(r0, c)) / (zs[r1] - zs[r0]);
                let len = (dhdx * dhdx + 1.0 + dhdz * dhdz).sqrt();
                normals.push([-dhdx / len, 1.0 / len, -dhdz / len]);
            }
        }
        let mut indices = Vec::with_capacity(6 * (cols - 1) * (rows as usize - 1));
        for r in 0..rows - 1 {
            for c in 0..columns - 1 {
                let nw = r * columns + c;
                let ne = nw + 1;
                let sw = nw + columns;
                let se = sw + 1;
                indices.extend_from_slice(&[nw, sw, ne, ne, sw, se]);
            }
        }
        let mut min = [f32::INFINITY; 3];
        let mut max = [f32::NEG_INFINITY; 3];
        for p in &positions {
            for k in 0..3 {
                let v = p[k] as f32;
                min[k] = min[k].min(v);
                max[k] = max[k].max(v);
            }
        }
        Ok(Self {
            columns,
            rows,
            positions,
            normals,
            indices,
            min,
            max,
            size_m,
            height_range_m,
            xs,
            zs,
        })
    }

    /// Number of vertices (`columns · rows`).
    pub fn vertex_count(&self) -> usize {
        self.positions.len()
    }

    /// Number of triangles (`2 (columns − 1)(rows − 1)`).
    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }

    /// Whether u16 indices suffice (≤ 65535 vertices).
    pub fn fits_u16_indices(&self) -> bool {
        self.vertex_count() <= u16::MAX as usize
    }

    /// Positions rounded to f32 (what the file stores; `min`/`max` bound these exactly).
    pub fn positions_f32(&self) -> Vec<[f32; 3]> {
        self.positions.iter().map(|p| p.map(|v| v as f32)).collect()
    }

    /// Normals rounded to f32.
    pub fn normals_f32(&self) -> Vec<[f32; 3]> {
        self.normals.iter().map(|n| n.map(|v| v as f32)).collect()
    }

    /// Height of vertex `i` as a fraction of the height range (0 for a flat range).
    pub fn height_fraction(&self, i: usize) -> f64 {
        let [lo, hi] = self.height_range_m;
        if hi > lo {
            ((self.positions[i][1] - lo) / (hi - lo)).clamp(0.0, 1.0)
        } else {
            0.0
        }
    }

    /// Height of the mesh surface (its triangles, linearly interpolated) at (x, z),
    /// metres; `None` outside the footprint.
    pub fn height_at(&self, x: f64, z: f64) -> Option<f64> {
        let half = 0.5 * self.size_m;
        if !(x.abs() <= half && z.abs() <= half) {
            return None;
        }
        let cell = |v: &[f64], p: f64| -> usize {
            let i = v.partition_point(|&a| a <= p);
            i.clamp(1, v.len() - 1) - 1
        };
        let (c, r) = (cell(&self.xs, x), cell(&self.zs, z));
        let u = ((x - self.xs[c]) / (self.xs[c + 1] - self.xs[c])).clamp(0.0, 1.0);
        let w = ((z - self.zs[r]) / (self.zs[r + 1] - self.zs[r])).clamp(0.0, 1.0);
        let cols = self.columns as usize;
        let h = |rr: usize, cc: usize| self.positions[rr * cols + cc][1];
        let (h00, h01, h10, h11) = (h(r, c), h(r, c + 1), h(r + 1, c), h(r + 1, c + 1));
        // Triangle (NW, SW, NE) covers u + w ≤ 1; (NE, SW, SE) the rest.
        Some(if u + w <= 1.0 {
            h00 + u * (h01 - h00) + w * (h10 - h00)
        } else {
            h11 + (1.0 - u) * (h10 - h11) + (1.0 - w) * (h01 - h11)
        })
    }

    /// Checks that every vertex lies inside a dome of `radius_m` centred on the origin:
    /// `√(x² + max(y, 0)² + z²) ≤ R` (ground below the horizon plane y = 0 counts by
    /// its horizontal distance). For a flat terrain at y ≤ 0 this is the corner distance
    /// `S/√2 ≤ R`.
    pub fn check_inside_dome(&self, radius_m: f64) -> Result<(), TerrainError> {
        let mut far = (0.0f64, [0.0f64; 3]);
        for p in &self.positions {
            let y = p[1].max(0.0);
            let d = (p[0] * p[0] + y * y + p[2] * p[2]).sqrt();
            if d > far.0 {
                far = (d, *p);
            }
        }
        if far.0 > radius_m || radius_m.is_nan() {
            let p = far.1;
            return Err(TerrainError::OutsideDome {
                distance_m: far.0,
                x_m: p[0],
                y_m: p[1],
                z_m: p[2],
                radius_m,
            });
        }
        Ok(())
    }
}

/// The default viewpoint: [`DEFAULT_EYE_HEIGHT_M`] (1.7 m) above the terrain surface at
/// the centre of the square (x = z = 0).
pub fn default_eye(terrain: &TerrainMesh) -> [f64; 3] {
    let ground = terrain
        .height_at(0.0, 0.0)
        .unwrap_or(terrain.height_range_m[0]);
    [0.0, ground + DEFAULT_EYE_HEIGHT_M, 0.0]
}

/// Checks the viewpoint: finite, and where it is over the terrain, at least
/// [`EYE_CLEARANCE_MIN_M`] above the surface under it. An eye beside the terrain
/// (outside its footprint) has no ground under it and is accepted.
pub fn eye_above_terrain(terrain: &TerrainMesh, eye: [f64; 3]) -> Result<(), TerrainError> {
    if !eye.iter().all(|v| v.is_finite()) {
        return Err(TerrainError::invalid(
            Parameter::Eye,
            crate::error::shown_refused(&eye, |e| !e.iter().all(|v| v.is_finite())),
            "finite x,y,z (metres)",
            "the eye must be a point in space",
        ));
    }
    if let Some(ground) = terrain.height_at(eye[0], eye[2]) {
        if eye[1] < ground + EYE_CLEARANCE_MIN_M {
            return Err(TerrainError::invalid(
                Parameter::Eye,
                crate::error::shown_refused(&eye, |e| e[1] < ground + EYE_CLEARANCE_MIN_M),
                format!(
                    "y ≥ {} m here (the ground under the eye is at y = {ground} m, plus \
                     {EYE_CLEARANCE_MIN_M} m clearance)",
                    ground + EYE_CLEARANCE_MIN_M
                ),
                "the eye is inside the ground: aerial perspective is seen from above \
                 the terrain",
            ));
        }
    }
    Ok(())
}

/// Checks that the viewpoint lies inside the dome (`|eye| < R`, heights below 0 counting
/// as 0), so the sky the dome shows surrounds it.
pub fn eye_inside_dome(eye: [f64; 3], radius_m: f64) -> Result<(), TerrainError> {
    let inside = |eye: &[f64]| {
        let y = eye[1].max(0.0);
        (eye[0] * eye[0] + y * y + eye[2] * eye[2]).sqrt() < radius_m
    };
    if inside(&eye) {
        Ok(())
    } else {
        Err(TerrainError::invalid(
            Parameter::Eye,
            crate::error::shown_refused(&eye, |e| !inside(e)),
            format!("distance from the dome's centre < radius {radius_m} m"),
            "the eye must be under the dome to see the sky it shows",
        ))
    }
}

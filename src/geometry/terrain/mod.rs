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

mod eye;
mod heightmap;
mod mesh;
mod noise;

pub use crate::error::TerrainError;
pub use eye::{default_eye, eye_above_terrain, eye_inside_dome};
pub use heightmap::load_heightmap;
pub use mesh::{decimated_count, decimated_indices, TerrainMesh};
pub use noise::{procedural_height_field, PROCEDURAL_BASE_CELLS, PROCEDURAL_OCTAVES};

use crate::error::{Parameter, ParameterError};
use std::fmt;
use std::path::PathBuf;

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
#[non_exhaustive]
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

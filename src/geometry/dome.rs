//! Hemisphere dome tessellation (docs/CONVENTIONS.md §2).
//!
//! A dome of radius R (metres) centred on the origin, `segments` M vertices around
//! each ring and `rings` N bands from the zenith to the horizon. Ring `i` (1 ≤ i ≤ N)
//! lies at zenith angle `θᵢ = (i / N) · 90°`; the last ring lies exactly on the
//! horizon (y = 0 in f32, not `cos(π/2)`). Vertex `j` of a ring is at compass azimuth
//! `φⱼ = j · 360° / M`, so vertex 0 of every ring points north (−Z).
//!
//! Two layouts, chosen by whether texture coordinates are needed:
//! - **shared** (vertex colours only): one zenith vertex and M vertices per ring,
//!   `1 + N·M` vertices;
//! - **seamed** (with `TEXCOORD_0`, `u = φ / 360°`, `v = θ / 90°`): the ring's first
//!   vertex is repeated at u = 1 to close the seam, and the zenith is split into M
//!   vertices at `u = (j + ½) / M`, `v = 0`, one per fan triangle, so the texture is
//!   not sheared there: `M + N·(M + 1)` vertices.
//!
//! Both have `M · (2N − 1)` triangles, wound counter-clockwise seen from the centre
//! (front faces inward). Normals point inward (`−d`).

use crate::error::{Parameter, ParameterError};
use crate::frame::sin_cos_zenith;
use std::f64::consts::{FRAC_PI_2, TAU};

/// Fewest vertices around a ring.
pub const SEGMENTS_MIN: u32 = 3;
/// Most vertices around a ring.
pub const SEGMENTS_MAX: u32 = 65_536;
/// Fewest bands from zenith to horizon.
pub const RINGS_MIN: u32 = 1;
/// Most bands from zenith to horizon.
pub const RINGS_MAX: u32 = 16_384;
/// Smallest radius, metres.
pub const RADIUS_MIN_M: f64 = 1e-3;
/// Largest radius, metres (f32 positions keep 1 m precision out to here).
pub const RADIUS_MAX_M: f64 = 1e7;
/// Most vertices in one dome (2²⁴): beyond this a mesh stops being a sky dome
/// and becomes a memory problem (≈ 700 MB of vertex data).
pub const VERTICES_MAX: u64 = 1 << 24;

/// The default number of rings for `segments` M: `max(1, round(M / 4))`, which makes
/// the cells at the horizon roughly square (90° / N ≈ 360° / M).
pub fn default_rings(segments: u32) -> u32 {
    ((segments + 2) / 4).max(1)
}

/// The checked shape of a dome.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DomeSpec {
    segments: u32,
    rings: u32,
    radius_m: f64,
    texcoords: bool,
}

impl DomeSpec {
    /// Checks and builds a dome shape. `rings: None` takes [`default_rings`].
    /// `texcoords` selects the seamed layout that carries `TEXCOORD_0`.
    pub fn new(
        segments: u32,
        rings: Option<u32>,
        radius_m: f64,
        texcoords: bool,
    ) -> Result<Self, ParameterError> {
        if !(SEGMENTS_MIN..=SEGMENTS_MAX).contains(&segments) {
            return Err(ParameterError::new(
                Parameter::Segments,
                segments,
                "3 ≤ segments ≤ 65536",
                "a ring needs at least 3 vertices to enclose the zenith",
            ));
        }
        let rings = rings.unwrap_or_else(|| default_rings(segments));
        if !(RINGS_MIN..=RINGS_MAX).contains(&rings) {
            return Err(ParameterError::new(
                Parameter::Rings,
                rings,
                "1 ≤ rings ≤ 16384",
                "at least one band is needed from the zenith to the horizon",
            ));
        }
        if !(RADIUS_MIN_M..=RADIUS_MAX_M).contains(&radius_m) {
            return Err(ParameterError::new(
                Parameter::Radius,
                crate::error::shown_outside(radius_m, |r| {
                    (RADIUS_MIN_M..=RADIUS_MAX_M).contains(&r)
                }),
                "0.001 ≤ radius ≤ 1e7 (metres)",
                "f32 positions lose the dome's shape outside this range",
            ));
        }
        let spec = Self {
            segments,
            rings,
            radius_m,
            texcoords,
        };
        if spec.vertex_count() > VERTICES_MAX {
            return Err(ParameterError::new(
                Parameter::VertexCount,
                spec.vertex_count(),
                "at most 16777216 vertices (segments × rings)",
                format!(
                    "reduce {} or {}",
                    Parameter::Segments.mention(),
                    Parameter::Rings.mention()
                ),
            ));
        }
        Ok(spec)
    }

    /// Vertices around each ring (M).
    pub fn segments(&self) -> u32 {
        self.segments
    }
    /// Bands from zenith to horizon (N).
    pub fn rings(&self) -> u32 {
        self.rings
    }
    /// Radius in metres.
    pub fn radius_m(&self) -> f64 {
        self.radius_m
    }
    /// Whether the seamed layout with `TEXCOORD_0` is used.
    pub fn texcoords(&self) -> bool {
        self.texcoords
    }

    /// Vertices in the zenith row: 1 (shared) or M (seamed).
    pub fn zenith_vertices(&self) -> u64 {
        if self.texcoords {
            self.segments as u64
        } else {
            1
        }
    }

    /// Vertices in each ring: M (shared) or M + 1 (seamed).
    pub fn ring_vertices(&self) -> u64 {
        self.segments as u64 + self.texcoords as u64
    }

    /// Total vertex count.
    pub fn vertex_count(&self) -> u64 {
        self.zenith_vertices() + self.rings as u64 * self.ring_vertices()
    }

    /// Total triangle count, `M · (2N − 1)`.
    pub fn triangle_count(&self) -> u64 {
        self.segments as u64 * (2 * self.rings as u64 - 1)
    }

    /// Zenith angle of ring `i` (0 = the zenith row, N = the horizon), radians.
    /// The horizon ring is exactly π/2.
    pub fn ring_zenith(&self, i: u32) -> f64 {
        if i == self.rings {
            FRAC_PI_2
        } else {
            FRAC_PI_2 * i as f64 / self.rings as f64
        }
    }

    /// Index of vertex `j` (0 ≤ j < M, or ≤ M when seamed) of ring `i` (1 ≤ i ≤ N).
    /// In the shared layout `j = M` wraps to 0.
    pub fn ring_vertex(&self, i: u32, j: u32) -> u32 {
        let j = if self.texcoords { j } else { j % self.segments };
        (self.zenith_vertices() + (i as u64 - 1) * self.ring_vertices() + j as u64) as u32
    }

    /// Index of the zenith vertex for fan triangle `j`.
    pub fn zenith_vertex(&self, j: u32) -> u32 {
        if self.texcoords {
            j
        } else {
            0
        }
    }

    /// Index of the first triangle of band `b` (0 = the zenith fan, N − 1 = the band
    /// above the horizon) at segment `j`; bands below the fan hold two per segment.
    pub fn triangle_of_cell(&self, band: u32, j: u32) -> u64 {
        let m = self.segments as u64;
        if band == 0 {
            j as u64
        } else {
            m + 2 * m * (band as u64 - 1) + 2 * j as u64
        }
    }
}

/// One row of vertices sharing a zenith angle (the zenith row or a ring).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VertexRow {
    /// Zenith angle of the row, radians.
    pub zenith: f64,
    /// `cos θ` of the row, exact 1 at the zenith and 0 on the horizon.
    pub cos_zenith: f64,
    /// First vertex index.
    pub first: u32,
    /// Number of vertices.
    pub len: u32,
}

/// A tessellated dome: geometry only, no colour.
#[derive(Debug, Clone, PartialEq)]
pub struct DomeMesh {
    spec: DomeSpec,
    /// Unit view direction of each vertex (f64, glTF frame): what the sky is evaluated at.
    pub directions: Vec<[f64; 3]>,
    /// Vertex positions in metres, `radius · direction` rounded to f32 (y = 0 exactly on the horizon).
    pub positions: Vec<[f32; 3]>,
    /// Inward unit normals `−direction`.
    pub normals: Vec<[f32; 3]>,
    /// `TEXCOORD_0` in the seamed layout, else empty.
    pub texcoords: Vec<[f32; 2]>,
    /// Triangle list, counter-clockwise seen from the centre.
    pub indices: Vec<u32>,
    /// Rows of vertices of equal zenith angle, zenith first.
    pub rows: Vec<VertexRow>,
    /// Compass azimuth (radians) of column `j` of every ring; the seam column of the
    /// seamed layout repeats 0. Zenith-row vertices have no meaningful azimuth.
    pub ring_azimuths: Vec<f64>,
    /// Component-wise minimum of `positions` (exact f32).
    pub min: [f32; 3],
    /// Component-wise maximum of `positions` (exact f32).
    pub max: [f32; 3],
}

impl DomeMesh {
    /// Tessellates the dome of `spec`.
    pub fn new(spec: DomeSpec) -> Self {
        let m = spec.segments;
        let n = spec.rings;
        let vertex_count = spec.vertex_count() as usize;
        let mut directions = Vec::with_capacity(vertex_count);
        let mut texcoords = Vec::with_capacity(if spec.texcoords { vertex_count } else { 0 });
        let mut rows = Vec::with_capacity(n as usize + 1);

        // Zenith row.
        rows.push(VertexRow {
            zenith: 0.0,
            cos_zenith: 1.0,
            first: 0,
            len: spec.zenith_vertices() as u32,
        });
        for j in 0..spec.zenith_vertices() {
            directions.push([0.0, 1.0, 0.0]);
            if spec.texcoords {
                texcoords.push([((j as f64 + 0.5) / m as f64) as f32, 0.0]);
            }
        }
        // Rings.
        // The seam column (j = M, seamed layout only) repeats north exactly.
        let ring_azimuths: Vec<f64> = (0..spec.ring_vertices())
            .map(|j| {
                if j == m as u64 {
                    0.0
                } else {
                    TAU * j as f64 / m as f64
                }
            })
            .collect();
        let azimuths: Vec<(f64, f64)> = ring_azimuths.iter().map(|a| a.sin_cos()).collect();
        for i in 1..=n {
            let zenith = spec.ring_zenith(i);
            let (sin_t, cos_t) = sin_cos_zenith(zenith);
            rows.push(VertexRow {
                zenith,
                cos_zenith: cos_t,
                first: directions.len() as u32,
                len: spec.ring_vertices() as u32,
            });
            let v = (i as f64 / n as f64) as f32;
            for (j, &(sin_p, cos_p)) in azimuths.iter().enumerate() {
                directions.push([sin_t * sin_p, cos_t, -sin_t * cos_p]);
                if spec.texcoords {
                    texcoords.push([(j as f64 / m as f64) as f32, v]);
                }
            }
        }
        debug_assert_eq!(directions.len(), vertex_count);

        let r = spec.radius_m;
        let positions: Vec<[f32; 3]> = directions
            .iter()
            .map(|d| d.map(|c| (c * r) as f32))
            .collect();
        let normals: Vec<[f32; 3]> = directions.iter().map(|d| d.map(|c| (-c) as f32)).collect();
        let mut min = [f32::INFINITY; 3];
        let mut max = [f32::NEG_INFINITY; 3];
        for p in &positions {
            for k in 0..3 {
                min[k] = min[k].min(p[k]);
                max[k] = max[k].max(p[k]);
            }
        }

        let mut indices = Vec::with_capacity(3 * spec.triangle_count() as usize);
        // Zenith fan: (apex, ring₁ j, ring₁ j+1) is counter-clockwise seen from inside.
        for j in 0..m {
            indices.extend([
                spec.zenith_vertex(j),
                spec.ring_vertex(1, j),
                spec.ring_vertex(1, j + 1),
            ]);
        }
        // Bands between ring i (upper, a) and ring i + 1 (lower, b).
        for i in 1..n {
            for j in 0..m {
                let a0 = spec.ring_vertex(i, j);
                let a1 = spec.ring_vertex(i, j + 1);
                let b0 = spec.ring_vertex(i + 1, j);
                let b1 = spec.ring_vertex(i + 1, j + 1);
                indices.extend([a0, b0, b1, a0, b1, a1]);
            }
        }
        debug_assert_eq!(indices.len() as u64, 3 * spec.triangle_count());

        Self {
            spec,
            directions,
            positions,
            normals,
            texcoords,
            indices,
            rows,
            ring_azimuths,
            min,
            max,
        }
    }

    /// The shape this mesh was built from.
    pub fn spec(&self) -> &DomeSpec {
        &self.spec
    }

    /// Number of vertices.
    pub fn vertex_count(&self) -> usize {
        self.directions.len()
    }

    /// Number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }

    /// Whether the indices fit glTF's u16 index type (the largest index must stay
    /// below 65535, which is reserved for primitive restart).
    pub fn fits_u16_indices(&self) -> bool {
        self.vertex_count() <= 65_535
    }

    /// The triangle a ray from the centre along unit `d` (y ≥ 0) passes through, with
    /// its barycentric weights — what a renderer interpolates vertex attributes with.
    /// Works for any ring zeniths and column offset of this topology (the `--max-error`
    /// meshes of [`crate::geometry::adaptive::mesh_with_rings`]): the band is found from
    /// the rows' zenith angles and the segment from column 0's azimuth.
    pub fn hit(&self, d: [f64; 3]) -> Option<(usize, [f64; 3])> {
        let a = crate::frame::angles_of(d);
        let n = self.spec.rings;
        let m = self.spec.segments;
        let band = (self.rows.partition_point(|r| r.zenith <= a.zenith) as u32)
            .saturating_sub(1)
            .min(n - 1);
        let offset = self.ring_azimuths.first().copied().unwrap_or(0.0);
        let turn = (a.azimuth - offset).rem_euclid(TAU);
        let seg = ((turn / TAU * m as f64).floor().max(0.0) as u32).min(m - 1);
        let mut best: Option<(usize, [f64; 3])> = None;
        let mut best_score = f64::NEG_INFINITY;
        // Ring edges are chords, which bow toward the zenith; the ray may cross the
        // band next to the one its angle falls in, or, where bands are narrower than
        // the bow (moved rings), one further: widen until a triangle contains it.
        for reach in 1..n.max(2) {
            let lo = band.saturating_sub(reach);
            let hi = (band + reach).min(n - 1);
            for b in lo..=hi {
                if reach > 1 && b + reach > band && b < band + reach {
                    continue; // tried at the smaller reach
                }
                let first = self.spec.triangle_of_cell(b, seg) as usize;
                let count = if b == 0 { 1 } else { 2 };
                for t in first..first + count {
                    if let Some(w) = self.barycentric(t, d) {
                        let score = w[0].min(w[1]).min(w[2]);
                        if score > best_score {
                            best_score = score;
                            best = Some((t, w));
                        }
                    }
                }
            }
            if best_score >= -1e-12 || (lo == 0 && hi == n - 1) {
                break;
            }
        }
        best
    }

    /// Barycentric weights of the point where the ray from the centre along `d`
    /// meets the plane of triangle `t` (None if parallel or behind).
    pub fn barycentric(&self, t: usize, d: [f64; 3]) -> Option<[f64; 3]> {
        let p = |k: usize| {
            let v = self.directions[self.indices[3 * t + k] as usize];
            glam::DVec3::from_array(v)
        };
        let (p0, p1, p2) = (p(0), p(1), p(2));
        let dir = glam::DVec3::from_array(d);
        // Möller–Trumbore with the ray origin at the centre.
        let e1 = p1 - p0;
        let e2 = p2 - p0;
        let h = dir.cross(e2);
        let det = e1.dot(h);
        if det.abs() < 1e-300 {
            return None;
        }
        let s = -p0;
        let u = s.dot(h) / det;
        let q = s.cross(e1);
        let v = dir.dot(q) / det;
        let dist = e2.dot(q) / det;
        if dist <= 0.0 {
            return None;
        }
        Some([1.0 - u - v, u, v])
    }
}

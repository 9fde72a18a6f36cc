//! The terrain grid mesh: decimation, positions, normals by central differences,
//! triangles, the surface height under a point and the inside-the-dome check.

use super::{
    load_heightmap, procedural_height_field, HeightField, Invalid, TerrainError, TerrainSource,
    TerrainSpec, VERTICES_MAX,
};
use crate::error::Parameter;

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

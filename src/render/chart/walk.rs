//! The walk of a quarter row of the chart across a vertex-coloured dome's triangles.

use crate::geometry::dome::DomeMesh;
use glam::DVec3;

/// Steps a walk may take from the previous pixel's triangle before the pixel is looked
/// up by [`DomeMesh::hit`] instead (a pixel that crosses many triangles of a fine mesh).
pub(super) const WALK_STEPS: usize = 8;

/// A triangle of the mesh's layout: in band 0 the zenith fan's triangle (zenith,
/// ring₁ j, ring₁ j+1) at segment j; in band b ≥ 1 (between rings b and b + 1) the
/// triangle (a₀, b₀, b₁) or, `upper`, (a₀, b₁, a₁) of upper ring a and lower ring b.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Cell {
    band: usize,
    seg: usize,
    upper: bool,
}

/// A triangle ready for testing rays: `normals[k]` is normal to the plane through the
/// centre and the edge opposite corner k, pointing into the triangle, so that the ray d
/// is inside when every `normals[k] · d ≥ 0` and corner k's weight is proportional to
/// `normals[k] · d`.
#[derive(Debug, Clone, Copy)]
pub(super) struct Corners {
    cell: Cell,
    normals: [[f64; 3]; 3],
    colours: [[f64; 3]; 3],
}

/// The walk of a quarter row across a vertex-coloured dome: `at` is the triangle the
/// previous ray was in, if `on`.
pub(super) struct Walk<'a> {
    mesh: &'a DomeMesh,
    colours: &'a [[f32; 3]],
    segments: usize,
    rings: usize,
    at: Corners,
    on: bool,
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    DVec3::from(a).cross(DVec3::from(b)).into()
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    DVec3::from(a).dot(DVec3::from(b))
}

impl<'a> Walk<'a> {
    pub(super) fn new(mesh: &'a DomeMesh, colours: &'a [[f32; 3]]) -> Self {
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
    pub(super) fn triangle(&self, c: Cell) -> usize {
        let m = self.segments;
        if c.band == 0 {
            c.seg
        } else {
            m + 2 * m * (c.band - 1) + 2 * c.seg + c.upper as usize
        }
    }

    /// The cell of triangle `t`.
    pub(super) fn cell(&self, t: usize) -> Cell {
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
    pub(super) fn neighbour(&self, c: Cell, k: usize) -> Option<Cell> {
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
    pub(super) fn shown(&mut self, d: [f64; 3]) -> [f64; 3] {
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

//! The solar disc drawn into textures and environment maps, per texel with its coverage
//! antialiased at the edge, at its true radiance: the disc's
//! mean XYZ ([`SkySun::disc_xyz_kcd`]) times the limb darkening, added to the sky behind
//! it, so that integrating a map's disc texels over their solid angle gives the direct
//! normal illuminance. Only rows within the disc's reach do any work.
//!
//! Also the `sun_disc` mesh for vertex-colour domes, which cannot resolve a 0.53° disc.

use crate::colour::{xyz_to_display_linear_srgb, Display};
use crate::sky::SkyModel;
use crate::sun::{limb_darkening, SkySun, SUN_ANGULAR_RADIUS_RAD};

/// The sun direction `s` and an orthonormal frame `(u, v)` across it, `u` horizontal,
/// `(u, v, s)` right-handed.
fn frame_across(direction: [f64; 3]) -> (glam::DVec3, glam::DVec3, glam::DVec3) {
    let s = glam::DVec3::from_array(direction);
    let u = glam::DVec3::Y
        .cross(s)
        .try_normalize()
        .unwrap_or(glam::DVec3::X);
    (s, u, s.cross(u))
}

/// Rings and spokes of the polar sample grid over the disc.
const DISC_RINGS: usize = 24;
const DISC_SPOKES: usize = 96;

/// The disc to add to a grid's rows, as a fixed set of weighted sample directions over
/// the disc (a polar grid of [`DISC_RINGS`] × [`DISC_SPOKES`] cells, each weighted by its
/// exact solid angle and the limb darkening at its centre, the weights summing to 1).
/// A texel receives the samples that fall inside it, divided by its solid angle: the
/// texel shows the mean radiance over its area, its coverage at the edge is
/// antialiased, and the disc's energy is conserved whatever the texel size — a texel
/// much larger than the disc, or a sun exactly on a texel corner, still gets it.
#[derive(Debug, Clone, PartialEq)]
pub struct DiscOverlay {
    /// (zenith angle, azimuth, weight) of each sample.
    samples: Vec<(f64, f64, f64)>,
    /// The disc's XYZ times its solid angle: the direct normal XYZ in klx.
    xyz_klx: [f64; 3],
    sun_zenith: f64,
}

impl DiscOverlay {
    /// The overlay of a sun.
    pub fn new(sun: &SkySun) -> Self {
        let (s, u, v) = frame_across(sun.direction);
        let r = SUN_ANGULAR_RADIUS_RAD;
        let mut samples = Vec::with_capacity(DISC_RINGS * DISC_SPOKES);
        let mut total = 0.0;
        for i in 0..DISC_RINGS {
            let (r0, r1) = (
                r * i as f64 / DISC_RINGS as f64,
                r * (i + 1) as f64 / DISC_RINGS as f64,
            );
            let rho = 0.5 * (r0 + r1);
            // Solid angle of the annulus cell: (cos r0 − cos r1) · dα.
            let cell = (r0.cos() - r1.cos()) * std::f64::consts::TAU / DISC_SPOKES as f64;
            let w = cell * limb_darkening(rho);
            for k in 0..DISC_SPOKES {
                let a = std::f64::consts::TAU * (k as f64 + 0.5) / DISC_SPOKES as f64;
                let d = s * rho.cos() + (u * a.cos() + v * a.sin()) * rho.sin();
                let angles = crate::frame::angles_of(d.to_array());
                samples.push((angles.zenith, angles.azimuth, w));
                total += w;
            }
        }
        for x in &mut samples {
            x.2 /= total;
        }
        let omega = crate::sun::disc_solid_angle_sr();
        Self {
            samples,
            xyz_klx: sun.disc_xyz_kcd().map(|c| c * omega),
            sun_zenith: sun.angles.zenith,
        }
    }

    /// Whether the disc can reach a row of texels centred at zenith angle `zenith`,
    /// `d_zenith` high ([`Self::add_to_row`] leaves any other row as it is).
    pub fn touches(&self, zenith: f64, d_zenith: f64) -> bool {
        let (top, bottom) = (zenith - 0.5 * d_zenith, zenith + 0.5 * d_zenith);
        bottom >= self.sun_zenith - 2.0 * SUN_ANGULAR_RADIUS_RAD
            && top <= self.sun_zenith + 2.0 * SUN_ANGULAR_RADIUS_RAD
    }

    /// Adds the disc to one row of XYZ (kcd/m²) whose texels are centred at zenith angle
    /// `zenith`, `d_zenith` high, and at the uniformly spaced azimuths `azimuths`,
    /// `d_azimuth` apart (a texture's or an environment map's row).
    pub fn add_to_row(
        &self,
        zenith: f64,
        d_zenith: f64,
        d_azimuth: f64,
        azimuths: &[f64],
        out: &mut [[f32; 3]],
    ) {
        let (top, bottom) = (zenith - 0.5 * d_zenith, zenith + 0.5 * d_zenith);
        if !self.touches(zenith, d_zenith) || out.is_empty() {
            return;
        }
        // Solid angle of one texel of this row.
        let omega = d_azimuth * (top.max(0.0).cos() - bottom.min(std::f64::consts::PI).cos());
        if omega <= 0.0 {
            return;
        }
        let n = out.len() as i64;
        let first = azimuths[0];
        for &(t, phi, w) in &self.samples {
            if t < top || t >= bottom {
                continue;
            }
            let j = ((phi - first) / d_azimuth).round() as i64;
            let j = j.rem_euclid(n) as usize;
            for ch in 0..3 {
                out[j][ch] += (w * self.xyz_klx[ch] / omega) as f32;
            }
        }
    }
}

/// A small disc mesh facing the dome's centre at the sun's direction: a fan of
/// `SEGMENTS` rim vertices around a centre vertex, `radius_m` from the origin, with
/// linear `COLOR_0` of the sky plus the limb-darkened disc through `display`.
#[derive(Debug, Clone, PartialEq)]
pub struct DiscMesh {
    /// Positions, metres (glTF frame).
    pub positions: Vec<[f32; 3]>,
    /// Unit normals toward the dome's centre.
    pub normals: Vec<[f32; 3]>,
    /// Linear `COLOR_0` in [0, 1].
    pub colours: Vec<[f32; 3]>,
    /// Triangles, counter-clockwise seen from the centre.
    pub indices: Vec<u32>,
    /// Exact f32 bounds.
    pub min: [f32; 3],
    /// Exact f32 bounds.
    pub max: [f32; 3],
}

/// Rim vertices of the disc mesh.
pub const DISC_MESH_SEGMENTS: u32 = 32;

/// Fraction of the dome radius at which the disc mesh sits: just inside the dome.
pub const DISC_MESH_DISTANCE: f64 = 0.99;

impl DiscMesh {
    /// The disc of `sun` under `sky`, inside a dome of radius `dome_radius_m`.
    pub fn new(sky: &dyn SkyModel, sun: &SkySun, display: Display, dome_radius_m: f64) -> Self {
        let (s, u, v) = frame_across(sun.direction);
        let distance = DISC_MESH_DISTANCE * dome_radius_m;
        let radius = distance * SUN_ANGULAR_RADIUS_RAD.tan();
        let disc = sun.disc_xyz_kcd();
        let sky_xyz = sky.xyz(sun.direction);
        let colour = |angle: f64| {
            let l = limb_darkening(angle);
            let xyz: [f64; 3] = std::array::from_fn(|c| sky_xyz[c] + l * disc[c]);
            xyz_to_display_linear_srgb(xyz, display).map(|x| x.clamp(0.0, 1.0) as f32)
        };
        let centre = s * distance;
        let mut positions = vec![centre.as_vec3().to_array()];
        let mut colours = vec![colour(0.0)];
        for k in 0..DISC_MESH_SEGMENTS {
            let a = std::f64::consts::TAU * k as f64 / DISC_MESH_SEGMENTS as f64;
            let p = centre + (u * a.cos() + v * a.sin()) * radius;
            positions.push(p.as_vec3().to_array());
            colours.push(colour(SUN_ANGULAR_RADIUS_RAD));
        }
        let normal = (-s).as_vec3().to_array();
        let normals = vec![normal; positions.len()];
        let mut indices = Vec::new();
        for k in 0..DISC_MESH_SEGMENTS {
            let (a, b) = (1 + k, 1 + (k + 1) % DISC_MESH_SEGMENTS);
            // (u, v, s) is right-handed, so the fan 0, a, b winds counter-clockwise seen
            // from +s; seen from the centre (−s side) that is clockwise: swap.
            indices.extend([0, b, a]);
        }
        let mut min = [f32::INFINITY; 3];
        let mut max = [f32::NEG_INFINITY; 3];
        for p in &positions {
            for c in 0..3 {
                min[c] = min[c].min(p[c]);
                max[c] = max[c].max(p[c]);
            }
        }
        Self {
            positions,
            normals,
            colours,
            indices,
            min,
            max,
        }
    }
}

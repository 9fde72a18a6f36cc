//! The probes `--max-error` judges a mesh on, and the judge: the exact sky's CIELAB
//! at each probe against the mesh's interpolated `COLOR_0` there (see the parent
//! module's doc for what is judged and why the probes are dense enough).

use crate::bake::{self, display_linear_rgb, Precision};
use crate::colour::delta_e::{ciede2000, srgb_to_lab};
use crate::colour::Display;
use crate::frame::SkyAngles;
use crate::geometry::adaptive;
use crate::geometry::dome::DomeMesh;
use crate::sky::SkyModel;
use rayon::prelude::*;
use std::f64::consts::{FRAC_PI_2, TAU};

/// The band above the horizon (degrees of zenith angle) probed five times finer in θ:
/// where every model's interpolation error peaks, and where the physical model's
/// sky-view table crowds its rows, whose kinks make the error a tent a few tenths of a
/// degree wide rather than a smooth bump.
pub const HORIZON_BAND_DEG: f64 = 15.0;

/// Probe directions with their weights (solid angle; 0 = counts toward the maximum only).
#[derive(Debug, Clone)]
pub struct Probes {
    dirs: Vec<([f64; 3], f64, f64, f64)>,
}

impl Probes {
    /// The probes of the module doc at `density` × the base density: each sun's cap, the
    /// horizon every 0.1°, and the grid: 0.5° × 0.5° cells above [`HORIZON_BAND_DEG`],
    /// 0.1° × 0.5° in the band below it (÷ `density` each way). Ordered where the error
    /// peaks first (the sun, the horizon, the grid from the horizon up), so that a judge
    /// that stops at the first probe over a bound stops early.
    pub fn new(suns: &[SkyAngles], density: u32) -> Self {
        let d = density.max(1) as usize;
        let cols = 720 * d;
        let band = HORIZON_BAND_DEG.to_radians();
        // Row edges: (90° − band) / 0.5° rows above the band, band / 0.1° rows in it.
        let (upper, lower) = (
            ((FRAC_PI_2 - band) / 0.5f64.to_radians()).round() as usize * d,
            (band / 0.1f64.to_radians()).round() as usize * d,
        );
        let mut rows: Vec<(f64, f64)> = Vec::with_capacity(upper + lower); // (θ, height)
        let (hu, hl) = ((FRAC_PI_2 - band) / upper as f64, band / lower as f64);
        rows.extend((0..upper).map(|i| ((i as f64 + 0.5) * hu, hu)));
        rows.extend((0..lower).map(|i| (FRAC_PI_2 - band + (i as f64 + 0.5) * hl, hl)));
        let mut dirs = Vec::with_capacity(rows.len() * cols + 5 * cols);
        for sun in suns {
            push_cap(&mut dirs, *sun, d);
        }
        for j in 0..5 * cols {
            let azimuth = TAU * j as f64 / (5 * cols) as f64;
            let horizon = SkyAngles {
                zenith: FRAC_PI_2,
                azimuth,
            };
            dirs.push((horizon.direction(), FRAC_PI_2, azimuth, 0.0));
        }
        for &(zenith, height) in rows.iter().rev() {
            // Solid angle of the cell, up to the common factor of the column width.
            let w = zenith.sin() * height;
            for j in 0..cols {
                let azimuth = TAU * (j as f64 + 0.5) / cols as f64;
                let dir = SkyAngles { zenith, azimuth }.direction();
                dirs.push((dir, zenith, azimuth, w));
            }
        }
        Self { dirs }
    }

    /// The cap around `sun` alone (3° at 0.1° / `density`), counting toward the maximum.
    pub fn sun_cap(sun: SkyAngles, density: u32) -> Self {
        let mut dirs = Vec::new();
        push_cap(&mut dirs, sun, density.max(1) as usize);
        Self { dirs }
    }

    /// How many directions.
    pub fn len(&self) -> usize {
        self.dirs.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.dirs.is_empty()
    }
}

/// The cap of radius 3° around `sun` at 0.1° / `d` steps in (θ, φ·sin θ).
fn push_cap(dirs: &mut Vec<([f64; 3], f64, f64, f64)>, sun: SkyAngles, d: usize) {
    let cap = 3f64.to_radians();
    let step = 0.1f64.to_radians() / d as f64;
    let n = (cap / step) as i64;
    for a in -n..=n {
        for b in -n..=n {
            let (dz, da) = (a as f64 * step, b as f64 * step);
            if dz * dz + da * da > cap * cap {
                continue;
            }
            let zenith = (sun.zenith + dz).clamp(0.0, FRAC_PI_2);
            let azimuth = (sun.azimuth + da / zenith.sin().max(0.05)).rem_euclid(TAU);
            let dir = SkyAngles { zenith, azimuth }.direction();
            dirs.push((dir, zenith, azimuth, 0.0));
        }
    }
}

/// The exact CIELAB of each probe for one sky.
pub(super) fn reference_lab(
    sky: &dyn SkyModel,
    display: Display,
    probes: &Probes,
) -> Vec<[f64; 3]> {
    probes
        .dirs
        .par_iter()
        .map(|(d, ..)| srgb_to_lab(display_linear_rgb(sky, display, *d)))
        .collect()
}

/// Maximum and solid-angle mean ΔE00 of a mesh's interpolated colours over the probes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Achieved {
    /// Largest ΔE00 over all probes (and skies).
    pub max_delta_e00: f64,
    /// Solid-angle mean ΔE00 (the worst sky's).
    pub mean_delta_e00: f64,
}

/// Probes per chunk of [`judge`]'s parallel sum: fixed, so the mean is the same sum in
/// the same order whatever the thread count (shards and resumed runs agree bit for bit).
const JUDGE_CHUNK: usize = 4096;

/// Judges `colours` on `mesh` against the exact `reference` over `probes`; stops as
/// soon as a chunk of probes exceeds `stop_above` (then the maximum is that chunk's and
/// the mean NaN: a failed candidate's figures are never recorded).
pub(super) fn judge(
    mesh: &DomeMesh,
    colours: &[[f32; 3]],
    reference: &[[f64; 3]],
    probes: &Probes,
    stop_above: f64,
) -> Achieved {
    let one = |&(d, zenith, azimuth, w): &([f64; 3], f64, f64, f64), lab: &[f64; 3]| {
        let shown = match adaptive::hit(mesh, d, zenith, azimuth) {
            Some((t, bw)) => {
                let bw = bw.map(|x| x.max(0.0));
                let s = bw[0] + bw[1] + bw[2];
                let mut c = [0.0f64; 3];
                for k in 0..3 {
                    let v = colours[mesh.indices[3 * t + k] as usize];
                    for ch in 0..3 {
                        c[ch] += bw[k] / s * v[ch] as f64;
                    }
                }
                c
            }
            None => [0.0; 3],
        };
        let e = ciede2000(srgb_to_lab(shown), *lab);
        (e, e * w, w)
    };
    let chunks: Result<Vec<(f64, f64, f64)>, f64> = probes
        .dirs
        .par_chunks(JUDGE_CHUNK)
        .zip(reference.par_chunks(JUDGE_CHUNK))
        .map(|(p, r)| {
            let c = p
                .iter()
                .zip(r)
                .map(|(p, r)| one(p, r))
                .fold((0.0f64, 0.0f64, 0.0f64), |a, b| {
                    (a.0.max(b.0), a.1 + b.1, a.2 + b.2)
                });
            if c.0 > stop_above {
                Err(c.0)
            } else {
                Ok(c)
            }
        })
        .collect();
    let chunks = match chunks {
        Ok(c) => c,
        Err(max) => {
            return Achieved {
                max_delta_e00: max,
                mean_delta_e00: f64::NAN,
            }
        }
    };
    let (max, sum, wsum) = chunks.iter().fold((0.0f64, 0.0, 0.0), |a, b| {
        (a.0.max(b.0), a.1 + b.1, a.2 + b.2)
    });
    Achieved {
        max_delta_e00: max,
        mean_delta_e00: sum / wsum.max(1e-300),
    }
}

/// Judges a given mesh against `sky` on probes `density` × the base density (the
/// check that the search's probes were dense enough).
pub fn achieved_on(
    mesh: &DomeMesh,
    sky: &dyn SkyModel,
    display: Display,
    density: u32,
) -> Achieved {
    achieved_on_probes(mesh, sky, display, density).0
}

/// [`achieved_on`], and how many probe directions it judged.
pub fn achieved_on_probes(
    mesh: &DomeMesh,
    sky: &dyn SkyModel,
    display: Display,
    density: u32,
) -> (Achieved, usize) {
    let probes = Probes::new(&[sky.sun()], density);
    let a = achieved_within(mesh, sky, display, &probes, f64::INFINITY);
    (a, probes.len())
}

/// [`achieved_on_probes`] on given `probes`, stopping at the first chunk of probes over
/// `stop_above`.
pub(super) fn achieved_within(
    mesh: &DomeMesh,
    sky: &dyn SkyModel,
    display: Display,
    probes: &Probes,
    stop_above: f64,
) -> Achieved {
    let reference = reference_lab(sky, display, probes);
    let colours = bake::bake_vertex_colours(sky, mesh, display, Precision::F32);
    judge(mesh, &colours, &reference, probes, stop_above)
}

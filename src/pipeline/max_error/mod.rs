//! `--max-error ΔE00`: the cheapest vertex-coloured tessellation whose interpolated colours
//! stay within a CIEDE2000 bound of the exact sky, for any model ([`SkyModel`]) and for
//! a set of skies (a time-lapse: one mesh for every frame, judged on the worst).
//!
//! **What is judged.** A renderer shows the stored `COLOR_0` (f32 linear sRGB) interpolated
//! barycentrically over the triangle a view ray hits; the exact colour is the f64 display
//! colour of the direction ([`crate::bake::display_linear_rgb`]); the error is CIEDE2000
//! between the two ([`crate::colour::delta_e::ciede2000`] of [`crate::colour::delta_e::srgb_to_lab`]).
//!
//! **Probe directions** ([`Probes`]): the cell centres of a 0.5° × 0.5° grid in (θ, φ)
//! (180 × 720 = 129,600 directions, the mean weighted by solid angle, sin θ), plus the
//! horizon itself every 0.5°, plus a 3° cap around each sun at 0.1° (γ → 0 is where
//! Preetham's and Hosek–Wilkie's circumsolar terms are steepest). Why that is dense
//! enough: inside one triangle the interpolation error is a smooth bump vanishing at the
//! vertices; the meshes chosen for ΔE00 ≈ 1 have columns ≥ 3.9° wide (at most 92
//! segments, `examples/max_error_frontier.rs`), so each cell holds ≥ 7 probes across
//! and, where bands are high (≥ 1.5°), ≥ 3 along θ (narrower bands, down to 0.44°, lie
//! beside the ring moved onto the sun, and their error, ∝ height², is small); the sampled
//! maximum of a quadratic bump is
//! at most 1/(2·3)² ≈ 3 % below the true one; the sun, where the bump is sharpest, is
//! probed 5× finer. The search's winner is then judged again on probes twice as dense
//! (0.25°, 0.05° at the sun; 4× the directions) and the search repeated on those if
//! they find more (they did for one of the accuracy report's eight skies, the sun on the
//! horizon at T = 2: 1.09 against 0.97, and for a Hosek–Wilkie sky at θs = 75°, whose
//! aureole is sharper); the dense set's figures are the ones recorded.
//!
//! **Placement** ([`Placement::Adapted`]): rings at equal shares of `∫ρ dθ`, ρ the root
//! of the colour's second difference along θ at the sun's azimuth and ±90°, 180° from it
//! (the largest over the skies), ([`adaptive::ring_zeniths_from_density`]); for a single
//! sky, a ring through the sun ([`adaptive::snap_ring_to`]) and the columns turned so one
//! passes through it. **Search**: segment counts M (multiples of 4, ratio ≈ 2^(1/4)) from 8
//! to 2048; for each, the fewest rings N meeting the bound by bisection (N ≤ the previous
//! M's N, the error falling with M); the fewest vertices `1 + M·N` wins.
//! [`Placement::Uniform`] searches the M × round(M/4) domes for comparison: bisection on
//! the ladder, then on every integer M below the first rung that passes.

use crate::bake::{self, display_linear_rgb, Precision};
use crate::colour::delta_e::{ciede2000, srgb_to_lab};
use crate::colour::Display;
use crate::error::{Parameter, ParameterError};
use crate::frame::SkyAngles;
use crate::geometry::adaptive;
use crate::geometry::dome::{DomeMesh, DomeSpec};
use crate::sky::SkyModel;
use rayon::prelude::*;
use std::f64::consts::{FRAC_PI_2, TAU};

/// Smallest and largest bounds accepted (ΔE00).
pub const MAX_ERROR_RANGE: (f64, f64) = (0.1, 50.0);
/// Largest segment count the search tries.
pub const SEARCH_SEGMENTS_MAX: u32 = 2048;

/// A checked error bound (CIEDE2000).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MaxError(f64);

impl MaxError {
    /// Checks `delta_e00` ∈ [0.1, 50].
    pub fn new(delta_e00: f64) -> Result<Self, ParameterError> {
        if !(MAX_ERROR_RANGE.0..=MAX_ERROR_RANGE.1).contains(&delta_e00) {
            return Err(ParameterError::new(
                Parameter::MaxError,
                delta_e00,
                "0.1 ≤ ΔE00 ≤ 50",
                "below 0.1 the f32 colours themselves differ; above 50 any dome meets it",
            ));
        }
        Ok(Self(delta_e00))
    }
    /// The bound, ΔE00.
    pub fn get(self) -> f64 {
        self.0
    }
}

/// How rings and columns are placed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Placement {
    /// The library's uniform `M × round(M/4)` dome.
    Uniform,
    /// Rings by this sky's curvature, a ring and a column through a single sun.
    Adapted,
}

/// Probe directions with their weights (solid angle; 0 = counts toward the maximum only).
#[derive(Debug, Clone)]
pub struct Probes {
    dirs: Vec<([f64; 3], f64, f64, f64)>,
}

impl Probes {
    /// The probes of the module doc at `density` × the base density (1 = 0.5° grid).
    pub fn new(suns: &[SkyAngles], density: u32) -> Self {
        let d = density.max(1) as usize;
        let (rows, cols) = (180 * d, 720 * d);
        let mut dirs = Vec::with_capacity(rows * cols + cols);
        for i in 0..rows {
            let zenith = FRAC_PI_2 * (i as f64 + 0.5) / rows as f64;
            let w = zenith.sin();
            for j in 0..cols {
                let azimuth = TAU * (j as f64 + 0.5) / cols as f64;
                let dir = SkyAngles { zenith, azimuth }.direction();
                dirs.push((dir, zenith, azimuth, w));
            }
        }
        for j in 0..cols {
            let azimuth = TAU * j as f64 / cols as f64;
            dirs.push((
                SkyAngles {
                    zenith: FRAC_PI_2,
                    azimuth,
                }
                .direction(),
                FRAC_PI_2,
                azimuth,
                0.0,
            ));
        }
        let cap = 3f64.to_radians();
        let step = 0.1f64.to_radians() / d as f64;
        let n = (cap / step) as i64;
        for sun in suns {
            for a in -n..=n {
                for b in -n..=n {
                    let (dz, da) = (a as f64 * step, b as f64 * step);
                    if dz * dz + da * da > cap * cap {
                        continue;
                    }
                    let zenith = (sun.zenith + dz).clamp(0.0, FRAC_PI_2);
                    let azimuth = (sun.azimuth + da / zenith.sin().max(0.05)).rem_euclid(TAU);
                    dirs.push((
                        SkyAngles { zenith, azimuth }.direction(),
                        zenith,
                        azimuth,
                        0.0,
                    ));
                }
            }
        }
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

/// The exact CIELAB of each probe for one sky.
fn reference_lab(sky: &dyn SkyModel, display: Display, probes: &Probes) -> Vec<[f64; 3]> {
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

fn judge(
    mesh: &DomeMesh,
    colours: &[[f32; 3]],
    reference: &[[f64; 3]],
    probes: &Probes,
    stop_above: f64,
) -> Achieved {
    let (max, sum, wsum) = probes
        .dirs
        .par_iter()
        .zip(reference)
        .map(|(&(d, zenith, azimuth, w), lab)| {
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
        })
        .reduce(
            || (0.0, 0.0, 0.0),
            |a, b| (a.0.max(b.0), a.1 + b.1, a.2 + b.2),
        );
    let _ = stop_above;
    Achieved {
        max_delta_e00: max,
        mean_delta_e00: sum / wsum.max(1e-300),
    }
}

/// θ samples of the curvature profile.
const PROFILE_STEPS: usize = 360;

/// `ρ(θ)` of the module doc, the largest over `skies`.
pub fn curvature_density(skies: &[&dyn SkyModel], display: Display) -> Vec<f64> {
    let h = FRAC_PI_2 / PROFILE_STEPS as f64;
    let mut rho = vec![0.0f64; PROFILE_STEPS + 1];
    for sky in skies {
        for q in 0..4 {
            let azimuth = sky.sun().azimuth + q as f64 * FRAC_PI_2;
            let lab: Vec<[f64; 3]> = (0..=PROFILE_STEPS)
                .map(|k| {
                    let d = SkyAngles {
                        zenith: k as f64 * h,
                        azimuth,
                    }
                    .direction();
                    srgb_to_lab(display_linear_rgb(*sky, display, d))
                })
                .collect();
            for k in 1..PROFILE_STEPS {
                let d2 = (0..3)
                    .map(|c| (lab[k + 1][c] - 2.0 * lab[k][c] + lab[k - 1][c]).powi(2))
                    .sum::<f64>()
                    .sqrt()
                    / (h * h);
                rho[k] = rho[k].max(d2.sqrt());
            }
        }
    }
    rho[0] = rho[1];
    rho[PROFILE_STEPS] = rho[PROFILE_STEPS - 1];
    rho
}

/// A tessellation chosen for a bound, with what it achieves on the probes.
#[derive(Debug, Clone)]
pub struct Tessellation {
    /// The mesh (shared layout).
    pub mesh: DomeMesh,
    /// Ring zenith angles θ₁ … θ_N (radians).
    pub ring_zeniths: Vec<f64>,
    /// Compass azimuth of column 0 (radians).
    pub azimuth_offset: f64,
    /// Achieved maximum and mean ΔE00 over the probes (the worst sky).
    pub achieved: Achieved,
    /// How many probe directions per sky.
    pub probes: usize,
    /// How many candidate meshes were judged.
    pub candidates: usize,
}

struct Search<'a> {
    skies: &'a [&'a dyn SkyModel],
    display: Display,
    radius_m: f64,
    placement: Placement,
    probes: Probes,
    reference: Vec<Vec<[f64; 3]>>,
    rho: Vec<f64>,
    candidates: usize,
}

impl Search<'_> {
    fn mesh(&self, m: u32, n: u32) -> Option<(DomeMesh, Vec<f64>, f64)> {
        let spec = DomeSpec::new(m, Some(n), self.radius_m, false).ok()?;
        let (zeniths, offset) = match self.placement {
            Placement::Uniform => ((1..=n).map(|i| spec.ring_zenith(i)).collect(), 0.0),
            Placement::Adapted => {
                let mut z = adaptive::ring_zeniths_from_density(&self.rho, n);
                let offset = match self.skies {
                    [one] => {
                        adaptive::snap_ring_to(&mut z, one.sun().zenith);
                        one.sun().azimuth
                    }
                    _ => 0.0,
                };
                (z, offset)
            }
        };
        Some((
            adaptive::mesh_with_rings(spec, &zeniths, offset),
            zeniths,
            offset,
        ))
    }

    fn judge(&mut self, m: u32, n: u32) -> Option<(Achieved, DomeMesh, Vec<f64>, f64)> {
        let (mesh, z, off) = self.mesh(m, n)?;
        self.candidates += 1;
        let mut worst = Achieved {
            max_delta_e00: 0.0,
            mean_delta_e00: 0.0,
        };
        for (sky, reference) in self.skies.iter().zip(&self.reference) {
            let colours = bake::bake_vertex_colours(*sky, &mesh, self.display, Precision::F32);
            let a = judge(&mesh, &colours, reference, &self.probes, f64::INFINITY);
            worst.max_delta_e00 = worst.max_delta_e00.max(a.max_delta_e00);
            worst.mean_delta_e00 = worst.mean_delta_e00.max(a.mean_delta_e00);
        }
        Some((worst, mesh, z, off))
    }
}

/// Segment counts tried: multiples of 4 at a ratio of about 2^(1/4), 8 … 2048.
fn segment_ladder() -> Vec<u32> {
    let mut v = Vec::new();
    let mut x = 8.0f64;
    while x <= SEARCH_SEGMENTS_MAX as f64 + 0.5 {
        let m = ((x / 4.0).round() as u32 * 4).max(8);
        if v.last() != Some(&m) {
            v.push(m);
        }
        x *= 2f64.powf(0.25);
    }
    v
}

/// The cheapest tessellation (fewest vertices) of `placement` whose interpolated colours
/// stay within `bound` of every sky in `skies` on the probes; `None` if no mesh up to
/// [`SEARCH_SEGMENTS_MAX`] segments does.
///
/// The search judges on the base probes; its result is then judged on probes twice as
/// dense, and if that finds more than the bound the search is repeated on the dense
/// probes; the recorded achieved errors are those of the dense set.
pub fn cheapest(
    skies: &[&dyn SkyModel],
    display: Display,
    radius_m: f64,
    bound: MaxError,
    placement: Placement,
) -> Option<Tessellation> {
    let suns: Vec<SkyAngles> = skies.iter().map(|s| s.sun()).collect();
    let dense = Probes::new(&suns, 2);
    let dense_reference: Vec<Vec<[f64; 3]>> = skies
        .iter()
        .map(|s| reference_lab(*s, display, &dense))
        .collect();
    let mut candidates = 0;
    // First on the base probes; if the dense ones find more, again on the dense ones.
    for density in [1, 2] {
        let mut t = search(skies, display, radius_m, bound.get(), placement, density)?;
        candidates += t.candidates;
        t.candidates = candidates;
        let mut worst = Achieved {
            max_delta_e00: 0.0,
            mean_delta_e00: 0.0,
        };
        for (sky, reference) in skies.iter().zip(&dense_reference) {
            let colours = bake::bake_vertex_colours(*sky, &t.mesh, display, Precision::F32);
            let a = judge(&t.mesh, &colours, reference, &dense, f64::INFINITY);
            worst.max_delta_e00 = worst.max_delta_e00.max(a.max_delta_e00);
            worst.mean_delta_e00 = worst.mean_delta_e00.max(a.mean_delta_e00);
        }
        t.achieved = worst;
        t.probes = dense.len();
        if worst.max_delta_e00 <= bound.get() {
            return Some(t);
        }
    }
    None
}

fn search(
    skies: &[&dyn SkyModel],
    display: Display,
    radius_m: f64,
    bound: f64,
    placement: Placement,
    density: u32,
) -> Option<Tessellation> {
    let suns: Vec<SkyAngles> = skies.iter().map(|s| s.sun()).collect();
    let probes = Probes::new(&suns, density);
    let reference = skies
        .iter()
        .map(|s| reference_lab(*s, display, &probes))
        .collect();
    let rho = curvature_density(skies, display);
    let mut s = Search {
        skies,
        display,
        radius_m,
        placement,
        probes,
        reference,
        rho,
        candidates: 0,
    };
    let ok = |a: &Achieved| a.max_delta_e00 <= bound;
    let mut best: Option<(u64, Achieved, DomeMesh, Vec<f64>, f64)> = None;
    match placement {
        Placement::Uniform => {
            // Bisection over the ladder on M (error falls with M at N = M/4).
            let ladder = segment_ladder();
            let (mut lo, mut hi) = (0usize, ladder.len());
            while lo < hi {
                let mid = (lo + hi) / 2;
                let m = ladder[mid];
                match s.judge(m, crate::geometry::dome::default_rings(m)) {
                    Some((a, mesh, z, off)) if ok(&a) => {
                        best = Some((mesh.vertex_count() as u64, a, mesh, z, off));
                        hi = mid;
                    }
                    _ => lo = mid + 1,
                }
            }
            // Then every integer M between the last failing rung and the passing one.
            if lo < ladder.len() && lo > 0 {
                let (mut a, mut b) = (ladder[lo - 1] + 1, ladder[lo]);
                while a < b {
                    let m = (a + b) / 2;
                    match s.judge(m, crate::geometry::dome::default_rings(m)) {
                        Some((r, mesh, z, off)) if ok(&r) => {
                            best = Some((mesh.vertex_count() as u64, r, mesh, z, off));
                            b = m;
                        }
                        _ => a = m + 1,
                    }
                }
            }
        }
        Placement::Adapted => {
            let mut n_hi = 4 * SEARCH_SEGMENTS_MAX;
            for m in segment_ladder() {
                if let Some((v, ..)) = &best {
                    if 1 + m as u64 > *v {
                        break;
                    }
                }
                let cap = n_hi.min(4 * m).min(16_384);
                // Feasible at all with this many columns?
                let Some(top) = s.judge(m, cap) else { continue };
                if !ok(&top.0) {
                    continue;
                }
                let (mut lo, mut hi, mut found) = (1u32, cap, top);
                while lo < hi {
                    let mid = (lo + hi) / 2;
                    match s.judge(m, mid) {
                        Some(r) if ok(&r.0) => {
                            hi = mid;
                            found = r;
                        }
                        _ => lo = mid + 1,
                    }
                }
                n_hi = hi;
                let v = found.1.vertex_count() as u64;
                if best.as_ref().is_none_or(|b| v < b.0) {
                    best = Some((v, found.0, found.1, found.2, found.3));
                }
            }
        }
    }
    best.map(
        |(_, achieved, mesh, ring_zeniths, azimuth_offset)| Tessellation {
            mesh,
            ring_zeniths,
            azimuth_offset,
            achieved,
            probes: s.probes.len(),
            candidates: s.candidates,
        },
    )
}

/// Judges a given mesh against `sky` on probes `density` × the base density (the
/// check that the search's probes were dense enough).
pub fn achieved_on(
    mesh: &DomeMesh,
    sky: &dyn SkyModel,
    display: Display,
    density: u32,
) -> Achieved {
    let probes = Probes::new(&[sky.sun()], density);
    let reference = reference_lab(sky, display, &probes);
    let colours = bake::bake_vertex_colours(sky, mesh, display, Precision::F32);
    judge(mesh, &colours, &reference, &probes, f64::INFINITY)
}

/// The provenance entries of a `--max-error` dome (`extras`).
pub fn extras(bound: MaxError, t: &Tessellation) -> Vec<(&'static str, serde_json::Value)> {
    let round = |x: f64| (x * 1e4).round() / 1e4;
    vec![
        ("max_error_de00", bound.get().into()),
        ("achieved_max_de00", round(t.achieved.max_delta_e00).into()),
        (
            "achieved_mean_de00",
            round(t.achieved.mean_delta_e00).into(),
        ),
        ("error_probes", t.probes.into()),
        (
            "ring_placement",
            "curvature, ring and column through the sun".into(),
        ),
        (
            "azimuth_offset_deg",
            round(t.azimuth_offset.to_degrees()).into(),
        ),
        (
            "ring_zeniths_deg",
            t.ring_zeniths
                .iter()
                .map(|z| round(z.to_degrees()))
                .collect::<Vec<_>>()
                .into(),
        ),
    ]
}

/// Writes the cheapest vertex-coloured dome meeting `bound` for `sky` through the one
/// write path (plan, stage, read back, verify, commit), with the achieved errors and the
/// ring placement in the extras; `settings.dome`'s segments and rings are replaced by the
/// search's. Returns the tessellation and the file size.
pub fn write_dome(
    sky: &dyn SkyModel,
    settings: &super::dome::DomeSettings,
    bound: MaxError,
    path: &std::path::Path,
) -> Result<(Tessellation, usize), crate::error::Error> {
    use super::dome::{bake, content, provenance_of};
    use crate::export::{glb, stage};
    if settings.texture.is_some() {
        return Err(ParameterError::new(
            Parameter::MaxError,
            bound.get(),
            "--max-error without --texture",
            "a texture is evaluated per texel; --max-error chooses where vertex colours are",
        )
        .into());
    }
    let targets = stage::plan(&[path])?;
    let t = cheapest(
        &[sky],
        settings.display(),
        settings.dome.radius_m(),
        bound,
        Placement::Adapted,
    )
    .ok_or_else(|| {
        ParameterError::new(
            Parameter::MaxError,
            bound.get(),
            "a bound that 2048 segments can meet",
            "no dome up to 2048 segments meets it for this sky",
        )
    })?;
    let mut settings = *settings;
    settings.dome = *t.mesh.spec();
    let baked = bake(sky, &t.mesh, &settings)?;
    let mut extras = provenance_of(sky, &settings, &baked);
    for (k, v) in self::extras(bound, &t) {
        extras.insert(k.into(), v);
    }
    let c = content(&t.mesh, &baked, &settings, &extras);
    let bytes = glb::encode(&c).map_err(crate::error::Error::Encode)?;
    let mut tx = stage::Transaction::new();
    tx.stage(&targets[0], &bytes, |read| glb::verify(read, &c))?;
    tx.commit()?;
    Ok((t, bytes.len()))
}

//! The built-in procedural terrain: fractal value noise from integer hashing, so a seed
//! gives the same heights on every platform.

use super::HeightField;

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

//! The memory pre-flight: an estimate of a run's peak memory from the sizes it asks for,
//! checked against a limit before any work.
//!
//! The estimate is a sum of bytes per element, each a rounded-up bound of what the
//! stages hold at once. The dome and time-lapse figures are measured on the largest dome
//! (65536 × 255 segments × rings, 16.7 M vertices: 5.1 GB for one dome, 4.4 GB per
//! time-lapse worker); the image figures count the buffers each stage keeps (`docs/robustness.md`,
//! "Memory"):
//!
//! | part | bytes |
//! |---|---|
//! | dome mesh, colours, GLB, its read-back copy and the verifier's decode | 320 per vertex |
//! | texture: sRGB image, PNG, read-back and decoded copy | 16 per texel |
//! | environment map: f32 image, encoding, read-back and decoded RGBA f32 copy | 64 per pixel |
//! | preview: image, PNG, read-back, decoded copy | 16 per pixel |
//! | procedural terrain: heights, mesh, colours, GLB share | 400 per sample |
//! | time-lapse: the mesh once (64 per vertex) plus, per worker, one frame's colours, GLB and read-back (260 per vertex) and texture | |
//! | animated file (`--animate`): the base dome as a single dome (320 per vertex) plus, per keyframe, its colours (12) and its morph target (12 float, 8 snorm16) once, in the encoded file or, after it is written and dropped, in the read-back | 28 (float) or 24 (snorm16) per vertex per keyframe |
//! | physical model: transmittance table (column densities and 48 bins' transmittance) | 256 per texel |
//! | physical model: multiple-scattering table (48 bins) | 224 per texel |
//! | physical model: sky-view table, per sun held at once (its f64 texels, then f32) | 128 per texel |
//!
//! The physical tables hold every texel's 48 bin slots whatever `bins` is. Their figures
//! are measured on the same machine as the animated file's below, as the maximum
//! resident set of `domegen --model physical --quality draft --knobs bins=48,… --segments
//! 8 o.glb` less the draft run's (7912 KiB): `transmittance=8192x128,transmittance-steps=1`
//! 227 748 KiB, 214.7 bytes per texel; `multiple=512x256,multiple-directions=4,
//! multiple-steps=1` 32 116 KiB, 189.1; `sky-view=1024x1024x1024,sky-view-steps=1`
//! 227 452 KiB, 107.2.
//!
//! The animated file's figures are measured on a 2-core AMD EPYC (KVM, 23 GiB) with
//! `/usr/bin/time -v domegen timelapse --lat 0 --lon 0 --date 2020-03-20 --utc-offset Z
//! --step 384s --night --segments 1024 --rings 256 --animate-encoding float --animate
//! a.glb`: 225 keyframes × 262 145 vertices, maximum resident set 1 439 884 KiB, 25.0
//! bytes per vertex per keyframe with everything else included (1 209 528 KiB, 21.0,
//! with `--animate-encoding snorm16`; 366 952 and 309 776 KiB at 512 × 128).

use crate::sky::physical::Knobs;

/// Bytes per dome vertex of a single dome.
pub const DOME_BYTES_PER_VERTEX: u64 = 320;
/// Bytes per dome vertex shared by all frames of a time-lapse (the mesh).
pub const MESH_BYTES_PER_VERTEX: u64 = 64;
/// Bytes per dome vertex per time-lapse worker (one frame in flight).
pub const FRAME_BYTES_PER_VERTEX: u64 = 260;
/// Bytes per dome vertex per keyframe of an animated file with float displacements.
pub const KEYFRAME_FLOAT_BYTES_PER_VERTEX: u64 = 28;
/// Bytes per dome vertex per keyframe of an animated file with snorm16 displacements.
pub const KEYFRAME_SNORM16_BYTES_PER_VERTEX: u64 = 24;
/// Bytes per texel of the physical model's transmittance table.
pub const TRANSMITTANCE_BYTES_PER_TEXEL: u64 = 256;
/// Bytes per texel of the physical model's multiple-scattering table.
pub const MULTIPLE_BYTES_PER_TEXEL: u64 = 224;
/// Bytes per texel of the physical model's sky-view table (one per sun held at once).
pub const SKY_VIEW_BYTES_PER_TEXEL: u64 = 128;
/// Bytes per texel of a texture.
pub const TEXTURE_BYTES_PER_TEXEL: u64 = 16;
/// Bytes per pixel of an environment map.
pub const ENVIRONMENT_BYTES_PER_PIXEL: u64 = 64;
/// Bytes per vertex of an `.osgt` scene: the scene and its text (about 190 bytes a
/// vertex) and the re-parse of its read-back.
pub const OSGT_BYTES_PER_VERTEX: u64 = 600;
/// Bytes per pixel of a preview.
pub const PREVIEW_BYTES_PER_PIXEL: u64 = 16;
/// Bytes per sample of a procedural terrain.
pub const TERRAIN_BYTES_PER_SAMPLE: u64 = 400;
/// Fixed overhead: the program, thread stacks (the physical model's tables are counted
/// apart, [`Estimate::add_physical_tables`]).
pub const BASE_BYTES: u64 = 64 << 20;

/// A peak-memory estimate with its parts, for the message.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Estimate {
    /// What each part needs, bytes.
    pub parts: Vec<(String, u64)>,
}

impl Estimate {
    /// Adds a part.
    pub fn add(&mut self, what: impl Into<String>, bytes: u64) {
        if bytes > 0 {
            self.parts.push((what.into(), bytes));
        }
    }

    /// Adds the physical model's tables for `knobs` as the model builds them: the
    /// transmittance and multiple-scattering tables once, and `skies` sky-view tables
    /// (one per sun held at once), described as `skies_are` (e.g. `2 workers x `).
    pub fn add_physical_tables(&mut self, knobs: Knobs, skies: u64, skies_are: &str) {
        let [t, m, s] = knobs.table_sizes();
        self.add(
            format!("transmittance table {}", t.shape),
            t.texels.saturating_mul(TRANSMITTANCE_BYTES_PER_TEXEL),
        );
        self.add(
            format!("multiple-scattering table {}", m.shape),
            m.texels.saturating_mul(MULTIPLE_BYTES_PER_TEXEL),
        );
        self.add(
            format!("{skies_are}sky-view table {}", s.shape),
            s.texels
                .saturating_mul(SKY_VIEW_BYTES_PER_TEXEL)
                .saturating_mul(skies),
        );
    }

    /// Adds the tables of the model `kind` builds under `conditions` (the physical
    /// model's, with `skies` sky-view tables held at once, described as `skies_are`);
    /// nothing for the fits.
    pub fn add_model_tables(
        &mut self,
        kind: crate::sky::ModelKind,
        conditions: &crate::sky::Conditions,
        skies: u64,
        skies_are: &str,
    ) {
        if kind == crate::sky::ModelKind::Physical {
            let knobs = conditions.knobs.unwrap_or(conditions.quality.knobs());
            self.add_physical_tables(knobs, skies, skies_are);
        }
    }

    /// The total, bytes (with [`BASE_BYTES`]).
    pub fn total(&self) -> u64 {
        self.parts
            .iter()
            .fold(BASE_BYTES, |a, (_, b)| a.saturating_add(*b))
    }

    /// The parts as text: `dome 1025 vertices 320 KiB, texture ...`.
    pub fn describe(&self) -> String {
        self.parts
            .iter()
            .map(|(w, b)| format!("{w} {}", bytes_shown(*b)))
            .collect::<Vec<_>>()
            .join(", ")
    }
}

/// Bytes in binary units, three significant digits (`5.06 GiB`).
pub fn bytes_shown(b: u64) -> String {
    let units = ["B", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"];
    let mut v = b as f64;
    let mut i = 0;
    while v >= 1024.0 && i + 1 < units.len() {
        v /= 1024.0;
        i += 1;
    }
    if i == 0 {
        format!("{b} B")
    } else {
        format!("{v:.3} {}", units[i])
            .replacen(".000 ", " ", 1)
            .to_string()
    }
}

/// Parses a size such as `8G`, `512M`, `1.5GiB`, `4096` (bytes); units K, M, G, T are
/// powers of 1024, with or without `i`/`B`.
pub fn parse_size(s: &str) -> Option<u64> {
    let t = s.trim();
    let split = t
        .find(|c: char| !(c.is_ascii_digit() || c == '.'))
        .unwrap_or(t.len());
    let (num, unit) = t.split_at(split);
    let v: f64 = num.parse().ok()?;
    let unit = unit.trim().to_ascii_uppercase();
    let unit = unit.trim_end_matches('B').trim_end_matches('I');
    let scale: f64 = match unit {
        "" => 1.0,
        "K" => 1024.0,
        "M" => 1024f64.powi(2),
        "G" => 1024f64.powi(3),
        "T" => 1024f64.powi(4),
        _ => return None,
    };
    let bytes = v * scale;
    (1.0..1.8e19).contains(&bytes).then_some(bytes as u64)
}

/// Physical memory from `/proc/meminfo` (`MemTotal`), bytes; None where unknown.
pub fn physical_memory() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemTotal:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024)
}

/// The default limit: half the physical memory (None where it is unknown).
pub fn default_limit() -> Option<u64> {
    physical_memory().map(|b| b / 2)
}

//! The memory pre-flight of a sequence: what a time-lapse holds at its peak.

use super::preview_animation::PreviewAnimation;
use super::FrameOutputs;
use crate::export::glb::animated::MorphEncoding;
use crate::pipeline::budget::{self as b, Estimate};
use crate::pipeline::settings::DomeSettings;
use crate::sky::{Conditions, ModelKind};

/// The memory estimate of a sequence of domes with `settings` of the model `kind` under
/// `conditions`, on `workers` threads: the mesh once, one frame per worker with its
/// other files, the animated file (`animate`: its morph encoding and keyframes), the
/// preview animation (with its frame count) and the model's tables (one sky-view table
/// per worker, and one more for the animated file's first keyframe).
pub fn estimate(
    kind: ModelKind,
    conditions: &Conditions,
    settings: &DomeSettings,
    workers: u64,
    animate: Option<(MorphEncoding, usize)>,
    frame_outputs: &FrameOutputs,
    preview_animation: Option<(&PreviewAnimation, u64)>,
) -> Estimate {
    let mut est = Estimate::default();
    let v = settings.dome.vertex_count();
    est.add(format!("mesh {v} vertices"), v * b::MESH_BYTES_PER_VERTEX);
    let texels = settings
        .texture
        .map_or(0, |t| t.width() as u64 * t.height() as u64);
    est.add(
        format!("{workers} workers x one frame"),
        workers.saturating_mul(v * b::FRAME_BYTES_PER_VERTEX + texels * b::TEXTURE_BYTES_PER_TEXEL),
    );
    if let Some((encoding, keyframes)) = animate {
        let per_keyframe = match encoding {
            MorphEncoding::Float => b::KEYFRAME_FLOAT_BYTES_PER_VERTEX,
            MorphEncoding::Snorm16 => b::KEYFRAME_SNORM16_BYTES_PER_VERTEX,
        };
        est.add(
            format!(
                "animated file {keyframes} keyframes x {v} vertices ({})",
                encoding.name()
            ),
            (keyframes as u64)
                .saturating_mul(v)
                .saturating_mul(per_keyframe)
                .saturating_add(v * b::DOME_BYTES_PER_VERTEX),
        );
    }
    // A sky per worker in flight, and the animated file's first keyframe keeps its own.
    let skies_are = match animate {
        Some(_) => format!("({workers} workers + 1 kept keyframe) x "),
        None => format!("{workers} workers x "),
    };
    est.add_model_tables(
        kind,
        conditions,
        workers + animate.is_some() as u64,
        &skies_are,
    );
    add_frame_files(&mut est, workers, v, frame_outputs, preview_animation);
    est
}

/// The per-worker memory of a frame's other files, and the animation's kept charts.
fn add_frame_files(
    est: &mut Estimate,
    workers: u64,
    vertices: u64,
    outputs: &FrameOutputs,
    animation: Option<(&PreviewAnimation, u64)>,
) {
    let mut per_frame = 0u64;
    let mut what = Vec::new();
    if let Some(side) = outputs.preview {
        per_frame += side as u64 * side as u64 * b::PREVIEW_BYTES_PER_PIXEL;
        what.push(format!("preview {side}x{side}"));
    }
    if let Some((_, spec)) = outputs.environment {
        let (w, h) = (spec.width() as u64, spec.height() as u64);
        per_frame += w * h * b::ENVIRONMENT_BYTES_PER_PIXEL;
        what.push(format!("environment map {w}x{h}"));
    }
    if outputs.osgt {
        per_frame += vertices * b::OSGT_BYTES_PER_VERTEX;
        what.push("scene".into());
    }
    if let Some((a, _)) = animation {
        per_frame += a.side as u64 * a.side as u64 * b::PREVIEW_BYTES_PER_PIXEL;
        what.push(format!("chart {0}x{0}", a.side));
    }
    if per_frame > 0 {
        est.add(
            format!("{workers} workers x one frame's {}", what.join(", ")),
            workers.saturating_mul(per_frame),
        );
    }
    if let Some((a, frames)) = animation {
        est.add(
            format!("preview animation {frames} frames x {0}x{0}", a.side),
            a.memory_bytes(frames),
        );
    }
}

//! The time-lapse's per-frame files (`--preview`, `--env`, `--osgt`) and
//! `--preview-animation`: their flags validated.

use super::*;
use timelapse::preview_animation::PreviewAnimation;
use timelapse::FrameOutputs;

/// The files each frame gets beside its `.glb`, refusing flags with no effect.
pub(super) fn frame_outputs(
    t: &TimelapseFlags,
    m: &clap::ArgMatches,
    settings: &DomeSettings,
) -> Result<FrameOutputs, String> {
    if typed(m, "env_width") && t.env.is_none() {
        return Err("--env-width has no effect without --env: give --env exr or --env hdr".into());
    }
    if typed(m, "preview_size") && !t.preview && t.preview_animation.is_none() {
        return Err(
            "--preview-size has no effect without --preview or --preview-animation FILE.png".into(),
        );
    }
    if typed(m, "preview_animation_delay") && t.preview_animation.is_none() {
        return Err(
            "--preview-animation-delay has no effect without --preview-animation FILE.png".into(),
        );
    }
    if t.osgt && settings.texture.is_some() {
        return Err("--osgt with --texture: an .osgt scene carries vertex colours, and a textured frame has none; leave out --texture or --osgt".into());
    }
    let (lo, hi) = domegen::render::chart::PREVIEW_SIDE_RANGE;
    if (t.preview || t.preview_animation.is_some()) && !(lo..=hi).contains(&t.preview_size) {
        return Err(usage(&ParameterError::new(
            Parameter::PreviewSize,
            t.preview_size,
            "16 ≤ side ≤ 8192 pixels",
            "smaller shows nothing, larger only costs memory",
        )));
    }
    let environment = match t.env {
        Some(name) => {
            let format = match name {
                EnvFormatName::Exr => EnvironmentFormat::OpenExr,
                EnvFormatName::Hdr => EnvironmentFormat::RadianceHdr,
            };
            let spec = EnvironmentSpec::new(t.env_width, t.dome.ground_albedo, t.dome.exposure)
                .map_err(|e| usage(&e))?;
            Some((format, spec))
        }
        None => None,
    };
    Ok(FrameOutputs {
        preview: t.preview.then_some(t.preview_size),
        environment,
        osgt: t.osgt,
    })
}

/// `--preview-animation`: refuses what it cannot be, before any work; the animation and
/// how many frames it holds (those with a dome).
pub(super) fn preview_animation(
    t: &TimelapseFlags,
    sequence: &timelapse::Sequence,
    kind: ModelKind,
    write_frames: bool,
) -> Result<Option<(PreviewAnimation, u64)>, String> {
    let Some(path) = &t.preview_animation else {
        return Ok(None);
    };
    let flag = "--preview-animation";
    if t.shard.is_some() {
        return Err(format!("{flag} {} with --shard: the animation needs every frame's chart in one run, and a shard renders only some; leave out --shard (or write the animation in a run without it)", path.display()));
    }
    if !write_frames {
        return Err(format!("{flag} {} shows the frames of the frame folder, and --animate alone writes none: add --out-dir DIR", path.display()));
    }
    let (lo, hi) = timelapse::preview_animation::DELAY_RANGE_MS;
    if !(lo..=hi).contains(&t.preview_animation_delay) {
        return Err(format!(
            "--preview-animation-delay {} is outside the allowed range {lo} to {hi} ms: an animated PNG's delay of 0 asks the viewer to go as fast as it can, which is no frame rate",
            t.preview_animation_delay
        ));
    }
    check_extension(flag, path, &["png"])?;
    let mut outputs: Vec<(&str, &std::path::Path)> = vec![(flag, path)];
    outputs.extend(t.animate.as_deref().map(|p| ("--animate", p)));
    let paths: Vec<&std::path::Path> = outputs.iter().map(|o| o.1).collect();
    domegen::export::stage::plan(&paths).map_err(|e| output_usage(&e, &outputs))?;
    super::sequence::check_outside_frames(flag, path, &t.out_dir)?;
    let frames = sequence
        .frames()
        .iter()
        .filter(|f| t.night || timelapse::in_domain(kind, &sequence.sun_at(f)))
        .count() as u64;
    if frames == 0 {
        return Err(format!("{flag} {}: no frame of this sequence has a dome (the sun is beyond the model's range throughout); give --night to write the night sky", path.display()));
    }
    Ok(Some((
        PreviewAnimation {
            path: path.clone(),
            side: t.preview_size,
            delay_ms: t.preview_animation_delay,
        },
        frames,
    )))
}

//! The animated dome's read-back check: the base dome as a single frame's, then the
//! morph targets, the animation's channels and the `KHR_animation_pointer` channels,
//! which the `gltf` crate does not know, from the JSON chunk.

use super::*;
use crate::error::{Format, FormatError};

/// Reads an animated dome back and checks that it holds exactly `content`: the base
/// dome as [`verify`] does, each target's stored `COLOR_0` displacement (exact, in its
/// encoding), the mesh's default weights, and the animation: its name, LINEAR
/// samplers, the shared strictly increasing input times, the weights (keyframes ×
/// targets values, one-hot) and the sun's rotations.
pub fn verify_animated(bytes: &[u8], content: &AnimatedContent<'_>) -> Result<(), FormatError> {
    verify_animated_text(bytes, content).map_err(FormatError::mismatch(Format::AnimatedGlb))
}

/// [`verify_animated`] with its failure as text.
fn verify_animated_text(bytes: &[u8], content: &AnimatedContent<'_>) -> Result<(), String> {
    check_shape(content)?;
    let glb = gltf::binary::Glb::from_slice(bytes).map_err(|e| format!("gltf import: {e}"))?;
    let value: serde_json::Value = serde_json::from_slice(&glb.json).map_err(|e| e.to_string())?;
    let pointers = pointer_channels(&value);
    // The BIN chunk is read where it lies in `bytes` (no copy: it holds every target);
    // the `gltf` crate reads the JSON without the pointer channels.
    let root: json::Root = match pointers.is_empty() {
        true => serde_json::from_value(value.clone()),
        false => serde_json::from_value(without_pointer_channels(&value)?),
    }
    .map_err(|e| format!("gltf import: {e}"))?;
    let (doc, buffers) = verify::read_glb(root, glb.bin)?;
    verify::verify_document(&doc, &buffers, &content.base)?;
    let k = content.keyframes.len();
    let gmesh = doc.meshes().next().ok_or("no mesh")?;
    if k == 1 {
        if doc.animations().count() != 0 || gmesh.weights().is_some() {
            return Err("a single keyframe must give a plain dome".into());
        }
        return Ok(());
    }
    let targets = k - 1;
    if gmesh.weights() != Some(&vec![0.0f32; targets][..]) {
        return Err(format!(
            "the mesh's default weights are not {targets} zeros"
        ));
    }
    // The targets' COLOR_0 from the JSON chunk: gltf-json's typed root drops them.
    let listed = value["meshes"][0]["primitives"][0]["targets"]
        .as_array()
        .ok_or("the dome has no morph targets")?;
    if listed.len() != targets {
        return Err(format!(
            "{} morph targets, expected {targets}",
            listed.len()
        ));
    }
    verify_targets(listed, &value, &doc, &buffers, content)?;
    verify_channels(&doc, &buffers, content)?;
    verify_pointer_channels(&value, &pointers, &doc, &buffers, content)
}

/// Each morph target `listed` in the JSON chunk: only `POSITION` (the shared zero
/// displacements) and `COLOR_0`, whose displacements are the keyframe's (its codes
/// exact for snorm16, the decoded values within the encoding's error).
fn verify_targets(
    listed: &[serde_json::Value],
    value: &serde_json::Value,
    doc: &gltf::Document,
    buffers: &[&[u8]],
    content: &AnimatedContent<'_>,
) -> Result<(), String> {
    let data = |b: gltf::Buffer<'_>| buffers.get(b.index()).copied();
    let tolerance = content.morph_encoding.max_error();
    for (t, target) in listed.iter().enumerate() {
        let index = target["COLOR_0"]
            .as_u64()
            .ok_or_else(|| format!("target {t} has no COLOR_0"))?;
        if target.as_object().map(|o| o.len()) != Some(2) {
            return Err(format!("target {t} holds more than POSITION and COLOR_0"));
        }
        let zero = target["POSITION"]
            .as_u64()
            .and_then(|i| doc.accessors().nth(i as usize))
            .ok_or_else(|| format!("target {t} has no POSITION"))?;
        let zero_json = &value["accessors"][zero.index()];
        let zeros = gltf::accessor::Iter::<[f32; 3]>::new(zero.clone(), data)
            .ok_or("unreadable POSITION displacement")?;
        if zero.count() != content.base.mesh.vertex_count()
            || zeros.into_iter().any(|p| p != [0.0; 3])
            || zero_json["min"] != serde_json::json!([0.0, 0.0, 0.0])
            || zero_json["max"] != serde_json::json!([0.0, 0.0, 0.0])
        {
            return Err(format!(
                "target {t}: POSITION is not one zero displacement per vertex"
            ));
        }
        let a = doc
            .accessors()
            .nth(index as usize)
            .ok_or_else(|| format!("target {t}: accessor {index} missing"))?;
        let want = displacements(content, t + 1);
        let read: Vec<[f32; 3]> = match (content.morph_encoding, a.data_type(), a.normalized()) {
            (MorphEncoding::Float, gltf::accessor::DataType::F32, false) => {
                gltf::accessor::Iter::<[f32; 3]>::new(a, data)
                    .ok_or("unreadable target")?
                    .collect()
            }
            (MorphEncoding::Snorm16, gltf::accessor::DataType::I16, true) => {
                let codes =
                    gltf::accessor::Iter::<[i16; 3]>::new(a, data).ok_or("unreadable target")?;
                let exact = codes
                    .clone()
                    .eq(want.iter().map(|d| d.map(MorphEncoding::snorm16)));
                if !exact {
                    return Err(format!("target {t}: snorm16 codes differ"));
                }
                codes.map(|c| c.map(MorphEncoding::from_snorm16)).collect()
            }
            other => return Err(format!("target {t}: accessor is {other:?}")),
        };
        if read.len() != want.len() {
            return Err(format!("target {t}: {} displacements", read.len()));
        }
        for (v, (r, w)) in read.iter().zip(&want).enumerate() {
            if (0..3).any(|c| (r[c] - w[c]).abs() > tolerance) {
                return Err(format!(
                    "target {t}, vertex {v}: displacement {r:?} read, {w:?} meant"
                ));
            }
        }
    }
    Ok(())
}

/// The animation: one, named [`ANIMATION_NAME`], its channels LINEAR with the keyframe
/// times as input, the dome's weights one-hot per keyframe and the sun's rotations.
fn verify_channels(
    doc: &gltf::Document,
    buffers: &[&[u8]],
    content: &AnimatedContent<'_>,
) -> Result<(), String> {
    let k = content.keyframes.len();
    let targets = k - 1;
    let data = |b: gltf::Buffer<'_>| buffers.get(b.index()).copied();
    let anims: Vec<_> = doc.animations().collect();
    if anims.len() != 1 || anims[0].name() != Some(ANIMATION_NAME) {
        return Err(format!("expected one animation named {ANIMATION_NAME}"));
    }
    let want_channels = 1 + content.sun.is_some() as usize;
    if anims[0].channels().count() != want_channels {
        return Err(format!("expected {want_channels} animation channel(s)"));
    }
    for channel in anims[0].channels() {
        let sampler = channel.sampler();
        if sampler.interpolation() != gltf::animation::Interpolation::Linear {
            return Err("an animation sampler is not LINEAR".into());
        }
        let reader = channel.reader(data);
        let times: Vec<f32> = reader.read_inputs().ok_or("no sampler input")?.collect();
        if times != content.times_s {
            return Err("the sampler's times differ from the keyframes'".into());
        }
        if !times.windows(2).all(|w| w[0] < w[1]) {
            return Err("the sampler's times are not strictly increasing".into());
        }
        let node = channel.target().node();
        match (
            reader.read_outputs().ok_or("no sampler output")?,
            node.name(),
        ) {
            (gltf::animation::util::ReadOutputs::MorphTargetWeights(w), Some("sky_dome")) => {
                let w: Vec<f32> = w.into_f32().collect();
                if w.len() != k * targets || w != weights(k) {
                    return Err(format!(
                        "weights: {} values, expected {} one-hot",
                        w.len(),
                        k * targets
                    ));
                }
            }
            (gltf::animation::util::ReadOutputs::Rotations(r), Some("sun")) => {
                let r: Vec<[f32; 4]> = r.into_f32().collect();
                if Some(&r[..]) != content.sun.map(|s| s.rotations) {
                    return Err("the sun's rotations differ".into());
                }
            }
            (_, name) => return Err(format!("an unexpected channel on node {name:?}")),
        }
    }
    Ok(())
}

/// The `KHR_animation_pointer` channels of animation 0: (channel index, pointer).
fn pointer_channels(value: &serde_json::Value) -> Vec<(usize, String)> {
    value["animations"][0]["channels"]
        .as_array()
        .map(|channels| {
            channels
                .iter()
                .enumerate()
                .filter(|(_, c)| c["target"]["path"] == "pointer")
                .map(|(i, c)| {
                    let p = &c["target"]["extensions"][ANIMATION_POINTER]["pointer"];
                    (i, p.as_str().unwrap_or_default().to_string())
                })
                .collect()
        })
        .unwrap_or_default()
}

/// The JSON with the pointer channels (and their samplers, which are last) taken out,
/// for the `gltf` crate, which does not know the extension.
fn without_pointer_channels(value: &serde_json::Value) -> Result<serde_json::Value, String> {
    let mut v = value.clone();
    let anim = &mut v["animations"][0];
    let channels = anim["channels"].as_array_mut().ok_or("no channels")?;
    channels.retain(|c| c["target"]["path"] != "pointer");
    let keep = channels.len();
    anim["samplers"]
        .as_array_mut()
        .ok_or("no samplers")?
        .truncate(keep);
    if let Some(used) = v["extensionsUsed"].as_array_mut() {
        used.retain(|e| e != ANIMATION_POINTER);
    }
    Ok(v)
}

/// Checks the sun light's pointer channels: intensity then colour, LINEAR, the keyframe
/// times as input, and the intensities and colours meant, exactly.
fn verify_pointer_channels(
    value: &serde_json::Value,
    pointers: &[(usize, String)],
    doc: &gltf::Document,
    buffers: &[&[u8]],
    content: &AnimatedContent<'_>,
) -> Result<(), String> {
    let Some(sun) = content.sun else {
        return match pointers.is_empty() {
            true => Ok(()),
            false => Err("pointer channels without a sun light".into()),
        };
    };
    let names: Vec<&str> = pointers.iter().map(|(_, p)| p.as_str()).collect();
    if names != LIGHT_POINTERS {
        return Err(format!("the light's pointer channels are {names:?}"));
    }
    if !value["extensionsUsed"]
        .as_array()
        .is_some_and(|u| u.iter().any(|e| e == ANIMATION_POINTER))
    {
        return Err(format!("{ANIMATION_POINTER} is not in extensionsUsed"));
    }
    let data = |b: gltf::Buffer<'_>| buffers.get(b.index()).copied();
    let anim = &value["animations"][0];
    let read = |index: &serde_json::Value| -> Result<Vec<f32>, String> {
        let a = index
            .as_u64()
            .and_then(|i| doc.accessors().nth(i as usize))
            .ok_or("a pointer sampler's accessor is missing")?;
        if a.data_type() != gltf::accessor::DataType::F32 {
            return Err("a pointer sampler's accessor is not float".into());
        }
        Ok(match a.dimensions() {
            gltf::accessor::Dimensions::Scalar => gltf::accessor::Iter::<f32>::new(a, data)
                .ok_or("unreadable accessor")?
                .collect(),
            gltf::accessor::Dimensions::Vec3 => gltf::accessor::Iter::<[f32; 3]>::new(a, data)
                .ok_or("unreadable accessor")?
                .flatten()
                .collect(),
            d => return Err(format!("a pointer sampler's accessor is {d:?}")),
        })
    };
    let wants = [sun.intensities_lux.to_vec(), sun.colours.concat()];
    for ((channel, pointer), want) in pointers.iter().zip(wants) {
        let s = &anim["samplers"][anim["channels"][*channel]["sampler"]
            .as_u64()
            .ok_or("a pointer channel has no sampler")? as usize];
        if s["interpolation"] != "LINEAR" {
            return Err(format!("{pointer}: not LINEAR"));
        }
        if read(&s["input"])? != content.times_s {
            return Err(format!("{pointer}: the times differ from the keyframes'"));
        }
        if read(&s["output"])? != want {
            return Err(format!("{pointer}: the values differ from those meant"));
        }
    }
    Ok(())
}

//! An animated dome: a whole sequence of skies in one `.glb` (docs/CONVENTIONS.md §5).
//!
//! glTF 2.0 can morph a primitive's `COLOR_0` (§3.7.2.2, "Morph Targets": a target may
//! hold `COLOR_n` displacements as float, or normalized signed byte/short) and animate
//! the morph weights (§3.11, path `weights`). The file holds:
//! - the dome of the first keyframe, exactly as a single frame (its `COLOR_0` in the
//!   frame's colour encoding);
//! - one morph target per further keyframe: that keyframe's `COLOR_0` minus the base
//!   `COLOR_0` as stored (decoded), so base + delta is the keyframe's stored colour, and
//!   a zero `POSITION` displacement (one accessor of zeros shared by every target),
//!   without which three.js (r187) cannot compile its shader for colour morphs;
//! - one animation, `day`: a LINEAR `weights` channel on the dome node whose output at
//!   keyframe k is the unit vector of target k − 1 (all zeros at keyframe 0). Between
//!   keyframes k and k + 1 at fraction s the colour is (1 − s)·C_k + s·C_{k+1}, their
//!   linear blend;
//! - with a sun light, a LINEAR `rotation` channel on the `sun` node (glTF interpolates
//!   rotations by slerp), its quaternions per keyframe; and the light's `intensity` (lux)
//!   and `color` per keyframe as two LINEAR `KHR_animation_pointer` channels
//!   (`/extensions/KHR_lights_punctual/lights/0/intensity`, `.../color`), which clients
//!   without that extension skip (three.js r187's GLTFLoader ignores channels without a
//!   target node; Blender 5.0's importer reads them).
//!
//! `gltf` 1.4 knows neither `COLOR_0` in morph targets nor `KHR_animation_pointer`: both
//! are written into the JSON after serialising, and the read-back check gives the `gltf`
//! crate the JSON without the pointer channels and the BIN chunk where it lies in the
//! bytes read (no copy of it), then reads the targets and the pointer channels from the
//! JSON chunk and their accessors through that document.
//!

use super::*;

/// How the morph targets' `COLOR_0` displacements are stored (glTF 2.0 §3.7.2.2 allows
/// float and normalized signed byte or short).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MorphEncoding {
    /// 32-bit float VEC3: 12 bytes a vertex, exact.
    Float,
    /// Normalized signed 16-bit VEC3, padded to 8 bytes a vertex: code = round(32767 d),
    /// decoded max(code / 32767, −1), so the error is at most 0.5 / 32767 ≈ 1.5e-5.
    Snorm16,
}

impl MorphEncoding {
    /// The name on the command line and in the extras.
    pub fn name(self) -> &'static str {
        match self {
            MorphEncoding::Float => "float",
            MorphEncoding::Snorm16 => "snorm16",
        }
    }

    /// Bytes per vertex per morph target in the BIN chunk.
    pub fn bytes_per_vertex(self) -> usize {
        match self {
            MorphEncoding::Float => 12,
            MorphEncoding::Snorm16 => 8,
        }
    }

    /// The largest difference between a stored displacement, decoded, and the exact one:
    /// half a code, plus the f32 rounding of the decoding (one ε) for snorm16.
    pub fn max_error(self) -> f32 {
        match self {
            MorphEncoding::Float => 0.0,
            MorphEncoding::Snorm16 => 0.5 / 32_767.0 + f32::EPSILON,
        }
    }

    /// The snorm16 code of a displacement in [−1, 1] (glTF 2.0 §3.11 "normalized").
    pub fn snorm16(d: f32) -> i16 {
        (d.clamp(-1.0, 1.0) * 32_767.0).round() as i16
    }

    /// What a client decodes from a snorm16 code: max(c / 32767, −1).
    pub fn from_snorm16(c: i16) -> f32 {
        (c as f32 / 32_767.0).max(-1.0)
    }

    /// The displacement a client reads back for the exact displacement `d`.
    pub fn decoded(self, d: f32) -> f32 {
        match self {
            MorphEncoding::Float => d,
            MorphEncoding::Snorm16 => Self::from_snorm16(Self::snorm16(d)),
        }
    }
}

/// What goes into an animated dome file.
#[derive(Debug, Clone)]
pub struct AnimatedContent<'a> {
    /// The first keyframe as a plain dome: its colours (no texture) and, with a light,
    /// the first keyframe's sun. The extras describe the animation.
    pub base: DomeContent<'a>,
    /// The linear colours of every keyframe, the first included (`keyframes[0]` equals
    /// `base.colours`).
    pub keyframes: &'a [Vec<[f32; 3]>],
    /// The animation time of each keyframe, seconds, strictly increasing.
    pub times_s: &'a [f32],
    /// How the displacements are stored.
    pub morph_encoding: MorphEncoding,
    /// With a sun light (`base.sun_light`): the light at each keyframe.
    pub sun: Option<SunKeyframes<'a>>,
}

/// The sun light at each keyframe.
#[derive(Debug, Clone, Copy)]
pub struct SunKeyframes<'a> {
    /// The `sun` node's rotation (x, y, z, w): its −Z from the sun into the scene.
    pub rotations: &'a [[f32; 4]],
    /// Direct normal illuminance, lux (0 with the sun below the horizon).
    pub intensities_lux: &'a [f32],
    /// Linear Rec. 709 colour, largest channel 1.
    pub colours: &'a [[f32; 3]],
}

/// The extension that animates the light's intensity and colour.
pub const ANIMATION_POINTER: &str = "KHR_animation_pointer";

/// The JSON pointers of the sun light's animated properties (the file's only light).
pub const LIGHT_POINTERS: [&str; 2] = [
    "/extensions/KHR_lights_punctual/lights/0/intensity",
    "/extensions/KHR_lights_punctual/lights/0/color",
];

/// The animation's name.
pub const ANIMATION_NAME: &str = "day";

/// The stored (decoded) base colour a client reads from `COLOR_0`.
fn stored_colour(encoding: ColourEncoding, c: [f32; 3]) -> [f32; 3] {
    match encoding.max_code() {
        None => c,
        Some(m) => c.map(|ch| crate::colour::unorm(ch as f64, m) as f32 / m as f32),
    }
}

/// The exact displacements of keyframe `k` from the stored base.
fn displacements(content: &AnimatedContent<'_>, k: usize) -> Vec<[f32; 3]> {
    let enc = content.base.colour_encoding;
    let base = content.keyframes[0].iter();
    content.keyframes[k]
        .iter()
        .zip(base)
        .map(|(c, b)| {
            let (c, b) = (stored_colour(enc, *c), stored_colour(enc, *b));
            [c[0] - b[0], c[1] - b[1], c[2] - b[2]]
        })
        .collect()
}

/// The weights output: keyframe k is the unit vector of target k − 1 (zeros at 0).
fn weights(keyframes: usize) -> Vec<f32> {
    let targets = keyframes - 1;
    let mut w = vec![0.0f32; keyframes * targets];
    for k in 1..keyframes {
        w[k * targets + (k - 1)] = 1.0;
    }
    w
}

fn check_shape(content: &AnimatedContent<'_>) -> Result<(), String> {
    let k = content.keyframes.len();
    let n = content.base.mesh.vertex_count();
    if k == 0 || content.times_s.len() != k {
        return Err(format!("{k} keyframes and {} times", content.times_s.len()));
    }
    if content.base.texture.is_some() {
        return Err("glTF cannot morph an image: an animated dome has vertex colours".into());
    }
    if content.base.colours != Some(&content.keyframes[0][..]) {
        return Err("the base colours are not the first keyframe's".into());
    }
    if let Some(bad) = content.keyframes.iter().position(|c| c.len() != n) {
        return Err(format!("keyframe {bad} does not have {n} colours"));
    }
    if !content.times_s.windows(2).all(|w| w[0] < w[1]) || !content.times_s[0].is_finite() {
        return Err("keyframe times are not strictly increasing".into());
    }
    match (content.sun, &content.base.sun_light) {
        (Some(s), Some(_))
            if s.rotations.len() == k && s.intensities_lux.len() == k && s.colours.len() == k =>
        {
            Ok(())
        }
        (None, None) => Ok(()),
        _ => Err("a sun light needs its rotation, intensity and colour per keyframe".into()),
    }
}

/// Encodes the animated dome. One keyframe gives a plain dome: no targets, no animation.
pub fn encode_animated(content: &AnimatedContent<'_>) -> Result<Vec<u8>, String> {
    use json::accessor::{ComponentType as C, Type as T};
    check_shape(content)?;
    let mut built = build(&content.base)?;
    let k = content.keyframes.len();
    if k == 1 {
        let json_text = json::serialize::to_string(&built.finish()).map_err(|e| e.to_string())?;
        return Ok(glb_container(json_text.as_bytes(), &built.bin.data));
    }
    let n = content.base.mesh.vertex_count();
    let mut targets = Vec::with_capacity(k - 1);
    for key in 1..k {
        let d = displacements(content, key);
        let (bytes, component, stride, normalized) = match content.morph_encoding {
            MorphEncoding::Float => (f32_bytes(&d), C::F32, None, false),
            MorphEncoding::Snorm16 => {
                let mut b = Vec::with_capacity(8 * n);
                for c in &d {
                    for ch in c {
                        b.extend(MorphEncoding::snorm16(*ch).to_le_bytes());
                    }
                    b.extend([0, 0]); // each element padded to 4-byte alignment
                }
                (b, C::I16, Some(8), true)
            }
        };
        let view = built
            .bin
            .push(&bytes, Some(json::buffer::Target::ArrayBuffer), stride);
        targets.push(built.accessor(accessor(view, n, component, T::Vec3, normalized, None)));
    }
    // Zero POSITION displacements beside the colours, one accessor shared by every
    // target: three.js (r187) declares the morph uniforms only when POSITION morphs
    // exist, so colour-only targets fail its shader. (An accessor without a buffer view
    // would be zeros at no cost, glTF 2.0 §3.6.2.1, but the `gltf` crate 1.4 that reads
    // files back refuses it.)
    let zeros = vec![[0.0f32; 3]; n];
    let view = built.bin.push(
        &f32_bytes(&zeros),
        Some(json::buffer::Target::ArrayBuffer),
        None,
    );
    let mut zero = accessor(view, n, C::F32, T::Vec3, false, Some(([0.0; 3], [0.0; 3])));
    zero.name = Some("zero_position_displacements".into());
    let zero_positions = built.accessor(zero);
    // Animation data: views without a target (glTF 2.0 §3.6.2.3).
    let scalar = |built: &mut Built, values: &[f32], bounds: bool| {
        let bytes: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
        let view = built.bin.push(&bytes, None, None);
        let mut a = accessor(view, values.len(), C::F32, T::Scalar, false, None);
        if bounds {
            // Sampler inputs need min and max (glTF 2.0 §3.11).
            a.min = Some(json::Value::from(vec![values[0]]));
            a.max = Some(json::Value::from(vec![values[values.len() - 1]]));
        }
        built.accessor(a)
    };
    let input = scalar(&mut built, content.times_s, true);
    let output = scalar(&mut built, &weights(k), false);
    let sampler = |output| json::animation::Sampler {
        extensions: None,
        extras: Default::default(),
        input,
        interpolation: Valid(json::animation::Interpolation::Linear),
        output,
    };
    let channel = |sampler: u32, node: u32, path| json::animation::Channel {
        sampler: json::Index::new(sampler),
        target: json::animation::Target {
            extensions: None,
            extras: Default::default(),
            node: json::Index::new(node),
            path: Valid(path),
        },
        extensions: None,
        extras: Default::default(),
    };
    let mut samplers = vec![sampler(output)];
    let mut channels = vec![channel(0, 0, json::animation::Property::MorphTargetWeights)];
    let mut pointer_outputs = Vec::new();
    if let Some(sun) = content.sun {
        let vector = |built: &mut Built, values: Vec<f32>, ty| {
            let bytes: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
            let view = built.bin.push(&bytes, None, None);
            built.accessor(accessor(view, k, C::F32, ty, false, None))
        };
        let out = vector(&mut built, sun.rotations.concat(), T::Vec4);
        pointer_outputs.push(vector(&mut built, sun.intensities_lux.to_vec(), T::Scalar));
        pointer_outputs.push(vector(&mut built, sun.colours.concat(), T::Vec3));
        samplers.push(sampler(out));
        let sun = built
            .root
            .nodes
            .iter()
            .position(|n| n.name.as_deref() == Some("sun"))
            .ok_or("the sun light has no node")?;
        channels.push(channel(1, sun as u32, json::animation::Property::Rotation));
    }
    built.root.push(json::Animation {
        extensions: None,
        extras: Default::default(),
        channels,
        name: Some(ANIMATION_NAME.into()),
        samplers,
    });
    let mut value = json::serialize::to_value(built.finish()).map_err(|e| e.to_string())?;
    let mesh = &mut value["meshes"][0];
    mesh["weights"] = serde_json::Value::from(vec![0.0f32; k - 1]);
    mesh["primitives"][0]["targets"] = targets
        .iter()
        .map(|a| serde_json::json!({ "POSITION": zero_positions.value(), "COLOR_0": a.value() }))
        .collect();
    if !pointer_outputs.is_empty() {
        let anim = &mut value["animations"][0];
        for (pointer, output) in LIGHT_POINTERS.iter().zip(&pointer_outputs) {
            let samplers = anim["samplers"].as_array_mut().ok_or("no samplers")?;
            samplers.push(serde_json::json!({
                "input": input.value(), "output": output.value(), "interpolation": "LINEAR"
            }));
            let sampler = samplers.len() - 1;
            anim["channels"]
                .as_array_mut()
                .ok_or("no channels")?
                .push(serde_json::json!({
                    "sampler": sampler,
                    "target": {
                        "path": "pointer",
                        "extensions": { ANIMATION_POINTER: { "pointer": pointer } }
                    }
                }));
        }
        value["extensionsUsed"]
            .as_array_mut()
            .ok_or("no extensionsUsed")?
            .push(ANIMATION_POINTER.into());
    }
    let json_text = serde_json::to_string(&value).map_err(|e| e.to_string())?;
    Ok(glb_container_owned(json_text.as_bytes(), built.bin.data))
}

/// Reads an animated dome back and checks that it holds exactly `content`: the base
/// dome as [`verify`] does, each target's stored `COLOR_0` displacement (exact, in its
/// encoding), the mesh's default weights, and the animation: its name, LINEAR
/// samplers, the shared strictly increasing input times, the weights (keyframes ×
/// targets values, one-hot) and the sun's rotations.
pub fn verify_animated(bytes: &[u8], content: &AnimatedContent<'_>) -> Result<(), String> {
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
    let data = |b: gltf::Buffer<'_>| buffers.get(b.index()).copied();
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
    verify_pointer_channels(&value, &pointers, &doc, &buffers, content)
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

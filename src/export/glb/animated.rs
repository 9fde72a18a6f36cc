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

mod read_back;

use super::*;
use crate::error::{Format, FormatError};
pub use read_back::verify_animated;

/// How the morph targets' `COLOR_0` displacements are stored (glTF 2.0 §3.7.2.2 allows
/// float and normalized signed byte or short).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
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
pub fn encode_animated(content: &AnimatedContent<'_>) -> Result<Vec<u8>, FormatError> {
    encode_animated_text(content).map_err(FormatError::encoding(Format::AnimatedGlb))
}

/// [`encode_animated`] with its failure as text.
fn encode_animated_text(content: &AnimatedContent<'_>) -> Result<Vec<u8>, String> {
    check_shape(content)?;
    let mut built = build(&content.base)?;
    let k = content.keyframes.len();
    if k == 1 {
        let json_text = json::serialize::to_string(&built.finish()).map_err(|e| e.to_string())?;
        return Ok(glb_container(json_text.as_bytes(), &built.bin.data));
    }
    let (targets, zero_positions) = push_morph_targets(&mut built, content);
    let (input, pointer_outputs) = push_animation(&mut built, content)?;
    let mut value = json::serialize::to_value(built.finish()).map_err(|e| e.to_string())?;
    add_targets_and_pointers(
        &mut value,
        k,
        &targets,
        zero_positions,
        input,
        &pointer_outputs,
    )?;
    let json_text = serde_json::to_string(&value).map_err(|e| e.to_string())?;
    Ok(glb_container_owned(json_text.as_bytes(), built.bin.data))
}

/// The accessors of the morph targets' `COLOR_0` displacements, one per keyframe after
/// the first, and the accessor of zero `POSITION` displacements they share.
fn push_morph_targets(
    built: &mut Built,
    content: &AnimatedContent<'_>,
) -> (
    Vec<json::Index<json::Accessor>>,
    json::Index<json::Accessor>,
) {
    use json::accessor::{ComponentType as C, Type as T};
    let k = content.keyframes.len();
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
    (targets, zero_positions)
}

/// The animation `day`: the LINEAR morph-weights channel on the dome node and, with a
/// sun, the rotation channel on the `sun` node. Returns the accessor of the keyframe
/// times and those of the sun's intensities and colours, which the
/// `KHR_animation_pointer` channels take ([`add_targets_and_pointers`]).
fn push_animation(
    built: &mut Built,
    content: &AnimatedContent<'_>,
) -> Result<
    (
        json::Index<json::Accessor>,
        Vec<json::Index<json::Accessor>>,
    ),
    String,
> {
    use json::accessor::{ComponentType as C, Type as T};
    let k = content.keyframes.len();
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
    let input = scalar(built, content.times_s, true);
    let output = scalar(built, &weights(k), false);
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
        let out = vector(built, sun.rotations.concat(), T::Vec4);
        pointer_outputs.push(vector(built, sun.intensities_lux.to_vec(), T::Scalar));
        pointer_outputs.push(vector(built, sun.colours.concat(), T::Vec3));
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
    Ok((input, pointer_outputs))
}

/// Writes into the serialised document what `gltf-json` 1.4 cannot hold: the dome's
/// default weights and morph targets (`POSITION` and `COLOR_0`), and the
/// `KHR_animation_pointer` samplers and channels of the sun's intensity and colour.
fn add_targets_and_pointers(
    value: &mut serde_json::Value,
    k: usize,
    targets: &[json::Index<json::Accessor>],
    zero_positions: json::Index<json::Accessor>,
    input: json::Index<json::Accessor>,
    pointer_outputs: &[json::Index<json::Accessor>],
) -> Result<(), String> {
    let mesh = &mut value["meshes"][0];
    mesh["weights"] = serde_json::Value::from(vec![0.0f32; k - 1]);
    mesh["primitives"][0]["targets"] = targets
        .iter()
        .map(|a| serde_json::json!({ "POSITION": zero_positions.value(), "COLOR_0": a.value() }))
        .collect();
    if !pointer_outputs.is_empty() {
        let anim = &mut value["animations"][0];
        for (pointer, output) in LIGHT_POINTERS.iter().zip(pointer_outputs) {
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
    Ok(())
}

//! The dome's material and its embedded texture (image, sampler, texture), and the
//! unlit materials of the coloured meshes; the glTF extensions they use.

use super::*;

/// The dome's material, pushed into the root with the texture it shows (its PNG is the
/// buffer's next view): unlit with the texture (or `COLOR_0`) as base colour, or for an
/// HDR texture black with the texture as emission at its strength and no specular
/// reflection. Sets the extensions used so far.
pub(super) fn dome_material(
    built: &mut Built,
    content: &DomeContent<'_>,
) -> json::Index<json::Material> {
    use json::extensions::material as ext;
    let texture_info = content.texture.as_ref().map(|tex| texture(built, tex));
    let hdr_strength = content.texture.and_then(|t| t.hdr_strength);
    let dome_material = match hdr_strength {
        None => material(
            "sky_unlit",
            [1.0; 4],
            texture_info,
            None,
            ext::Material {
                unlit: Some(ext::Unlit {}),
                ..Default::default()
            },
        ),
        Some(strength) => material(
            "sky_emissive_hdr",
            [0.0, 0.0, 0.0, 1.0],
            None,
            texture_info,
            ext::Material {
                emissive_strength: Some(ext::EmissiveStrength {
                    emissive_strength: ext::EmissiveStrengthFactor(strength),
                }),
                specular: Some(ext::Specular {
                    specular_factor: ext::SpecularFactor(0.0),
                    specular_texture: None,
                    specular_color_factor: ext::SpecularColorFactor([1.0; 3]),
                    specular_color_texture: None,
                    extras: Default::default(),
                }),
                ..Default::default()
            },
        ),
    };
    built.root.extensions_used = if hdr_strength.is_some() {
        vec![EMISSIVE_STRENGTH.to_string(), SPECULAR.to_string()]
    } else {
        vec![UNLIT.to_string()]
    };
    built.root.push(dome_material)
}

/// The sky texture: its PNG as a buffer view, the image `sky_srgb`, a linear,
/// mipmapped sampler repeating around the azimuth and clamped at the poles, and the
/// texture `sky`.
fn texture(built: &mut Built, tex: &TextureContent<'_>) -> json::texture::Info {
    let view = built.bin.push(tex.png, None, None);
    let root = &mut built.root;
    let image = root.push(json::Image {
        buffer_view: Some(view),
        mime_type: Some(json::image::MimeType("image/png".into())),
        name: Some("sky_srgb".into()),
        uri: None,
        extensions: None,
        extras: Default::default(),
    });
    let sampler = root.push(json::texture::Sampler {
        mag_filter: Some(Valid(json::texture::MagFilter::Linear)),
        min_filter: Some(Valid(json::texture::MinFilter::LinearMipmapLinear)),
        name: None,
        wrap_s: Valid(json::texture::WrappingMode::Repeat),
        wrap_t: Valid(json::texture::WrappingMode::ClampToEdge),
        extensions: None,
        extras: Default::default(),
    });
    let texture = root.push(json::Texture {
        name: Some("sky".into()),
        sampler: Some(sampler),
        source: image,
        extensions: None,
        extras: Default::default(),
    });
    json::texture::Info {
        index: texture,
        tex_coord: 0,
        extensions: None,
        extras: Default::default(),
    }
}

/// The unlit material `<name>_unlit` of a coloured mesh (terrain, sun disc), which
/// shows its `COLOR_0`; declares `KHR_materials_unlit` if the dome did not.
pub(super) fn unlit_material(root: &mut json::Root, name: &str) -> json::Index<json::Material> {
    let ext = json::extensions::material::Material {
        unlit: Some(json::extensions::material::Unlit {}),
        ..Default::default()
    };
    let index = root.push(material(
        &format!("{name}_unlit"),
        [1.0; 4],
        None,
        None,
        ext,
    ));
    if !root.extensions_used.iter().any(|e| e == UNLIT) {
        root.extensions_used.push(UNLIT.to_string());
    }
    index
}

/// A single-sided, opaque, rough dielectric material.
fn material(
    name: &str,
    base_color: [f32; 4],
    base_color_texture: Option<json::texture::Info>,
    emissive_texture: Option<json::texture::Info>,
    extensions: json::extensions::material::Material,
) -> json::Material {
    let emissive = if emissive_texture.is_some() {
        [1.0; 3]
    } else {
        [0.0; 3]
    };
    json::Material {
        alpha_cutoff: None,
        alpha_mode: Valid(json::material::AlphaMode::Opaque),
        double_sided: false,
        name: Some(name.into()),
        pbr_metallic_roughness: json::material::PbrMetallicRoughness {
            base_color_factor: json::material::PbrBaseColorFactor(base_color),
            base_color_texture,
            metallic_factor: json::material::StrengthFactor(0.0),
            roughness_factor: json::material::StrengthFactor(1.0),
            metallic_roughness_texture: None,
            extensions: None,
            extras: Default::default(),
        },
        normal_texture: None,
        occlusion_texture: None,
        emissive_texture,
        emissive_factor: json::material::EmissiveFactor(emissive),
        extensions: Some(extensions),
        extras: Default::default(),
    }
}

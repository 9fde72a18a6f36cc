//! glTF 2.0 binary (`.glb`) writing with `gltf-json`, and verification by reading the
//! bytes back with the `gltf` crate (docs/CONVENTIONS.md §5).
//!
//! The file holds one scene, one node without a transform, one mesh with one triangle
//! primitive: `POSITION` (with exact f32 `min`/`max`), inward `NORMAL`, and either
//! linear `COLOR_0` (vertex colours) or `TEXCOORD_0` plus an embedded sRGB PNG. The
//! material is always `KHR_materials_unlit`, `baseColorFactor` [1, 1, 1, 1],
//! single-sided:
//! - without a texture, the dome shows `COLOR_0` exactly, lit by nothing;
//! - with a texture, the texture is the `baseColorTexture` and **no `COLOR_0` is
//!   written**. Under unlit, three.js and Blender honour only the base colour, and
//!   both multiply `COLOR_0` into it, so a file with both would show texture × COLOR_0;
//!   leaving `COLOR_0` out makes the sky show exactly once;
//! - with an **HDR** texture (`--tonemap none`) the material cannot be unlit (unlit
//!   clients ignore emission): it is a black, rough, non-metallic base with
//!   `KHR_materials_specular` factor 0 (no reflections) and the texture as
//!   `emissiveTexture` scaled by `KHR_materials_emissive_strength`, again without
//!   `COLOR_0`.

pub mod animated;
mod container;
pub mod sun;
mod verify;

pub use container::{glb_container, glb_container_owned};

pub use verify::{check_winding, verify};

pub use sun::SunLightContent;

use crate::bake::ColourEncoding;
use crate::geometry::dome::DomeMesh;
use gltf_json as json;
use json::validation::{Checked::Valid, USize64};
use std::collections::BTreeMap;

/// What goes into one dome file.
#[derive(Debug, Clone)]
pub struct DomeContent<'a> {
    /// The geometry.
    pub mesh: &'a DomeMesh,
    /// Linear vertex colours (as baked, before the encoding's quantisation), when no texture.
    pub colours: Option<&'a [[f32; 3]]>,
    /// How `COLOR_0` is stored.
    pub colour_encoding: ColourEncoding,
    /// The sky texture as PNG bytes, with its decoded sRGB pixels for verification.
    pub texture: Option<TextureContent<'a>>,
    /// The mesh's `extras`: the inputs that made it (docs/CONVENTIONS.md §5).
    pub extras: &'a serde_json::Map<String, serde_json::Value>,
    /// A terrain under the dome: its own node and mesh (none by default).
    pub terrain: Option<TerrainContent<'a>>,
    /// The sun as a directional light on a node `sun` (none by default).
    pub sun_light: Option<SunLightContent<'a>>,
    /// The solar disc as a small unlit mesh node `sun_disc` just inside the dome, for
    /// vertex-colour domes that cannot resolve it (none by default).
    pub sun_disc: Option<TerrainContent<'a>>,
}

/// A mesh with baked linear colours written as its own node with an unlit material:
/// the `terrain` (lighting and aerial perspective included) or the `sun_disc`.
#[derive(Debug, Clone, Copy)]
pub struct TerrainContent<'a> {
    /// Positions in metres (glTF frame).
    pub positions: &'a [[f32; 3]],
    /// Upward unit normals.
    pub normals: &'a [[f32; 3]],
    /// Linear COLOR_0 in [0, 1].
    pub colours: &'a [[f32; 3]],
    /// Triangle list, counter-clockwise seen from above.
    pub indices: &'a [u32],
    /// Exact f32 bounds of `positions`.
    pub min: [f32; 3],
    /// Exact f32 bounds of `positions`.
    pub max: [f32; 3],
    /// The terrain mesh's `extras`: its inputs.
    pub extras: &'a serde_json::Map<String, serde_json::Value>,
}

/// An embedded texture: its PNG bytes and the pixels they must decode to.
#[derive(Debug, Clone, Copy)]
pub struct TextureContent<'a> {
    /// The PNG file.
    pub png: &'a [u8],
    /// The sRGB 8-bit pixels the PNG encodes.
    pub pixels: &'a image::RgbImage,
    /// For an HDR texture, the factor that turns the decoded linear texel into
    /// radiance: written as `KHR_materials_emissive_strength` with the texture as
    /// `emissiveTexture`. `None` for an LDR texture (unlit `baseColorTexture`).
    pub hdr_strength: Option<f32>,
}

/// `asset.generator`: `"domegen <version>"`.
pub fn generator() -> String {
    format!("domegen {}", env!("CARGO_PKG_VERSION"))
}

const UNLIT: &str = "KHR_materials_unlit";
const EMISSIVE_STRENGTH: &str = "KHR_materials_emissive_strength";
const SPECULAR: &str = "KHR_materials_specular";

/// Binary buffer under construction: views are 4-byte aligned.
struct BinBuilder {
    data: Vec<u8>,
    views: Vec<json::buffer::View>,
}

impl BinBuilder {
    fn push(
        &mut self,
        bytes: &[u8],
        target: Option<json::buffer::Target>,
        stride: Option<usize>,
    ) -> json::Index<json::buffer::View> {
        while !self.data.len().is_multiple_of(4) {
            self.data.push(0);
        }
        let offset = self.data.len();
        self.data.extend_from_slice(bytes);
        self.views.push(json::buffer::View {
            buffer: json::Index::new(0),
            byte_length: USize64::from(bytes.len()),
            byte_offset: Some(USize64::from(offset)),
            byte_stride: stride.map(json::buffer::Stride),
            name: None,
            target: target.map(Valid),
            extensions: None,
            extras: Default::default(),
        });
        json::Index::new(self.views.len() as u32 - 1)
    }
}

fn accessor(
    view: json::Index<json::buffer::View>,
    count: usize,
    component: json::accessor::ComponentType,
    type_: json::accessor::Type,
    normalized: bool,
    min_max: Option<([f32; 3], [f32; 3])>,
) -> json::Accessor {
    json::Accessor {
        buffer_view: Some(view),
        byte_offset: Some(USize64(0)),
        count: USize64::from(count),
        component_type: Valid(json::accessor::GenericComponentType(component)),
        extensions: None,
        extras: Default::default(),
        type_: Valid(type_),
        min: min_max.map(|(lo, _)| json::Value::from(lo.to_vec())),
        max: min_max.map(|(_, hi)| json::Value::from(hi.to_vec())),
        name: None,
        normalized,
        sparse: None,
    }
}

fn f32_bytes(v: &[[f32; 3]]) -> Vec<u8> {
    v.iter().flatten().flat_map(|c| c.to_le_bytes()).collect()
}

/// Encodes the dome as a `.glb` byte vector.
pub fn encode(content: &DomeContent<'_>) -> Result<Vec<u8>, String> {
    encode_parts(content)?.to_glb()
}

/// A dome's glTF document and BIN chunk before they are packed ([`encode_parts`]): the
/// BIN chunk does not depend on the extras, so a caller can hash it, record the hash in
/// the extras and pack the file without building the buffer twice.
#[derive(Debug, Clone)]
pub struct Encoded {
    root: json::Root,
    /// The BIN chunk's content, padded with zeros to a multiple of 4 bytes.
    bin: Vec<u8>,
    /// Index of the dome's mesh (`sky_dome`) in `root.meshes`.
    dome_mesh: usize,
}

impl Encoded {
    /// The BIN chunk exactly as the file holds it (padding included).
    pub fn bin(&self) -> &[u8] {
        &self.bin
    }

    /// Replaces the dome mesh's `extras`.
    pub fn set_mesh_extras(
        &mut self,
        extras: &serde_json::Map<String, serde_json::Value>,
    ) -> Result<(), String> {
        let raw = serde_json::value::to_raw_value(extras).map_err(|e| e.to_string())?;
        self.root.meshes[self.dome_mesh].extras = Some(raw);
        Ok(())
    }

    /// The `.glb` file.
    pub fn to_glb(&self) -> Result<Vec<u8>, String> {
        let json_text = json::serialize::to_string(&self.root).map_err(|e| e.to_string())?;
        Ok(glb_container(json_text.as_bytes(), &self.bin))
    }
}

/// [`encode`] up to the packing of the file.
pub fn encode_parts(content: &DomeContent<'_>) -> Result<Encoded, String> {
    let built = build(content)?;
    let mut bin = built.bin.data.clone();
    bin.resize(bin.len().next_multiple_of(4), 0);
    Ok(Encoded {
        root: built.finish(),
        bin,
        dome_mesh: 0,
    })
}

/// A dome document under construction: the JSON root (the dome is mesh 0 on node 0)
/// and its binary buffer, whose views are not yet in the root ([`Built::finish`] puts
/// them there). [`animated`] adds morph targets and an animation before finishing.
struct Built {
    root: json::Root,
    bin: BinBuilder,
}

impl Built {
    /// Pads the buffer, declares it and its views in the root, and returns the root.
    fn finish(&self) -> json::Root {
        let mut root = self.root.clone();
        let len = self.bin.data.len().next_multiple_of(4);
        root.buffers.push(json::Buffer {
            byte_length: USize64::from(len),
            name: None,
            uri: None,
            extensions: None,
            extras: Default::default(),
        });
        root.buffer_views = self.bin.views.clone();
        root
    }

    /// Adds an accessor to the root.
    fn accessor(&mut self, a: json::Accessor) -> json::Index<json::Accessor> {
        self.root.push(a)
    }
}

/// Builds the dome's document (see [`encode`]).
fn build(content: &DomeContent<'_>) -> Result<Built, String> {
    use json::accessor::{ComponentType as C, Type as T};
    use json::buffer::Target;
    let mesh = content.mesh;
    let n = mesh.vertex_count();
    let mut bin = BinBuilder {
        data: Vec::new(),
        views: Vec::new(),
    };
    let mut accessors = Vec::new();
    let mut attributes = BTreeMap::new();
    let add = |a: json::Accessor, accessors: &mut Vec<json::Accessor>| {
        accessors.push(a);
        json::Index::<json::Accessor>::new(accessors.len() as u32 - 1)
    };

    let v = bin.push(&f32_bytes(&mesh.positions), Some(Target::ArrayBuffer), None);
    let pos = add(
        accessor(v, n, C::F32, T::Vec3, false, Some((mesh.min, mesh.max))),
        &mut accessors,
    );
    attributes.insert(Valid(json::mesh::Semantic::Positions), pos);
    let v = bin.push(&f32_bytes(&mesh.normals), Some(Target::ArrayBuffer), None);
    let nor = add(accessor(v, n, C::F32, T::Vec3, false, None), &mut accessors);
    attributes.insert(Valid(json::mesh::Semantic::Normals), nor);
    if content.texture.is_some() {
        if mesh.texcoords.len() != n {
            return Err("a texture needs the seamed dome layout with TEXCOORD_0".into());
        }
        let bytes: Vec<u8> = mesh
            .texcoords
            .iter()
            .flatten()
            .flat_map(|c| c.to_le_bytes())
            .collect();
        let v = bin.push(&bytes, Some(Target::ArrayBuffer), None);
        let uv = add(accessor(v, n, C::F32, T::Vec2, false, None), &mut accessors);
        attributes.insert(Valid(json::mesh::Semantic::TexCoords(0)), uv);
    } else if let Some(colours) = content.colours {
        if colours.len() != n {
            return Err(format!("{} colours for {} vertices", colours.len(), n));
        }
        let (bytes, component, stride, normalized) = match content.colour_encoding {
            ColourEncoding::Float => (f32_bytes(colours), C::F32, None, false),
            ColourEncoding::Unorm16 => {
                let mut b = Vec::with_capacity(8 * n);
                for c in colours {
                    for ch in c {
                        b.extend((crate::colour::unorm(*ch as f64, 65_535) as u16).to_le_bytes());
                    }
                    b.extend([0, 0]); // pad each element to 4-byte alignment
                }
                (b, C::U16, Some(8), true)
            }
            ColourEncoding::Unorm8 => {
                let mut b = Vec::with_capacity(4 * n);
                for c in colours {
                    b.extend(c.map(|ch| crate::colour::unorm(ch as f64, 255) as u8));
                    b.push(0);
                }
                (b, C::U8, Some(4), true)
            }
        };
        let v = bin.push(&bytes, Some(Target::ArrayBuffer), stride);
        let col = add(
            accessor(v, n, component, T::Vec3, normalized, None),
            &mut accessors,
        );
        attributes.insert(Valid(json::mesh::Semantic::Colors(0)), col);
    } else {
        return Err("a dome needs COLOR_0 or a texture".into());
    }

    let (index_bytes, index_type): (Vec<u8>, _) = if mesh.fits_u16_indices() {
        (
            mesh.indices
                .iter()
                .flat_map(|&i| (i as u16).to_le_bytes())
                .collect(),
            C::U16,
        )
    } else {
        (
            mesh.indices.iter().flat_map(|&i| i.to_le_bytes()).collect(),
            C::U32,
        )
    };
    let v = bin.push(&index_bytes, Some(Target::ElementArrayBuffer), None);
    let indices = add(
        accessor(v, mesh.indices.len(), index_type, T::Scalar, false, None),
        &mut accessors,
    );
    let mut coloured_primitive = |t: &TerrainContent<'_>| {
        let n = t.positions.len();
        let mut attributes = BTreeMap::new();
        let v = bin.push(&f32_bytes(t.positions), Some(Target::ArrayBuffer), None);
        let a = add(
            accessor(v, n, C::F32, T::Vec3, false, Some((t.min, t.max))),
            &mut accessors,
        );
        attributes.insert(Valid(json::mesh::Semantic::Positions), a);
        let v = bin.push(&f32_bytes(t.normals), Some(Target::ArrayBuffer), None);
        let a = add(accessor(v, n, C::F32, T::Vec3, false, None), &mut accessors);
        attributes.insert(Valid(json::mesh::Semantic::Normals), a);
        let v = bin.push(&f32_bytes(t.colours), Some(Target::ArrayBuffer), None);
        let a = add(accessor(v, n, C::F32, T::Vec3, false, None), &mut accessors);
        attributes.insert(Valid(json::mesh::Semantic::Colors(0)), a);
        let (bytes, ty): (Vec<u8>, _) = if n <= 65_535 {
            (
                t.indices
                    .iter()
                    .flat_map(|&i| (i as u16).to_le_bytes())
                    .collect(),
                C::U16,
            )
        } else {
            (
                t.indices.iter().flat_map(|&i| i.to_le_bytes()).collect(),
                C::U32,
            )
        };
        let v = bin.push(&bytes, Some(Target::ElementArrayBuffer), None);
        let idx = add(
            accessor(v, t.indices.len(), ty, T::Scalar, false, None),
            &mut accessors,
        );
        (attributes, idx)
    };
    let terrain_primitive = content.terrain.as_ref().map(&mut coloured_primitive);
    let disc_primitive = content.sun_disc.as_ref().map(&mut coloured_primitive);

    let mut root = json::Root {
        asset: json::Asset {
            generator: Some(generator()),
            version: "2.0".into(),
            copyright: None,
            extensions: None,
            extras: Default::default(),
            min_version: None,
        },
        ..Default::default()
    };
    let texture_info = if let Some(tex) = &content.texture {
        let view = bin.push(tex.png, None, None);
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
        Some(json::texture::Info {
            index: texture,
            tex_coord: 0,
            extensions: None,
            extras: Default::default(),
        })
    } else {
        None
    };
    let hdr_strength = content.texture.and_then(|t| t.hdr_strength);
    let dome_material = match hdr_strength {
        None => material(
            "sky_unlit",
            [1.0; 4],
            texture_info,
            None,
            json::extensions::material::Material {
                unlit: Some(json::extensions::material::Unlit {}),
                ..Default::default()
            },
        ),
        Some(strength) => material(
            "sky_emissive_hdr",
            [0.0, 0.0, 0.0, 1.0],
            None,
            texture_info,
            json::extensions::material::Material {
                emissive_strength: Some(json::extensions::material::EmissiveStrength {
                    emissive_strength: json::extensions::material::EmissiveStrengthFactor(strength),
                }),
                specular: Some(json::extensions::material::Specular {
                    specular_factor: json::extensions::material::SpecularFactor(0.0),
                    specular_texture: None,
                    specular_color_factor: json::extensions::material::SpecularColorFactor(
                        [1.0; 3],
                    ),
                    specular_color_texture: None,
                    extras: Default::default(),
                }),
                ..Default::default()
            },
        ),
    };
    root.extensions_used = if hdr_strength.is_some() {
        vec![EMISSIVE_STRENGTH.to_string(), SPECULAR.to_string()]
    } else {
        vec![UNLIT.to_string()]
    };
    let dome_material = root.push(dome_material);
    root.accessors = accessors;
    let extras = serde_json::value::to_raw_value(content.extras).map_err(|e| e.to_string())?;
    let mesh_index = root.push(json::Mesh {
        extensions: None,
        extras: Some(extras),
        name: Some("sky_dome".into()),
        primitives: vec![json::mesh::Primitive {
            attributes,
            extensions: None,
            extras: Default::default(),
            indices: Some(indices),
            material: Some(dome_material),
            mode: Valid(json::mesh::Mode::Triangles),
            targets: None,
        }],
        weights: None,
    });
    let node = root.push(json::Node {
        mesh: Some(mesh_index),
        name: Some("sky_dome".into()),
        ..Default::default()
    });
    let mut nodes = vec![node];
    for (name, primitive, t) in [
        ("terrain", terrain_primitive, content.terrain.as_ref()),
        ("sun_disc", disc_primitive, content.sun_disc.as_ref()),
    ] {
        let (Some((attributes, indices)), Some(t)) = (primitive, t) else {
            continue;
        };
        let ext = json::extensions::material::Material {
            unlit: Some(json::extensions::material::Unlit {}),
            ..Default::default()
        };
        let unlit_material = root.push(material(
            &format!("{name}_unlit"),
            [1.0; 4],
            None,
            None,
            ext,
        ));
        if !root.extensions_used.iter().any(|e| e == UNLIT) {
            root.extensions_used.push(UNLIT.to_string());
        }
        let extras = serde_json::value::to_raw_value(t.extras).map_err(|e| e.to_string())?;
        let mesh = root.push(json::Mesh {
            extensions: None,
            extras: Some(extras),
            name: Some(name.into()),
            primitives: vec![json::mesh::Primitive {
                attributes,
                extensions: None,
                extras: Default::default(),
                indices: Some(indices),
                material: Some(unlit_material),
                mode: Valid(json::mesh::Mode::Triangles),
                targets: None,
            }],
            weights: None,
        });
        nodes.push(root.push(json::Node {
            mesh: Some(mesh),
            name: Some(name.into()),
            ..Default::default()
        }));
    }
    if let Some(light) = &content.sun_light {
        nodes.push(sun::push_light(&mut root, light)?);
    }
    let scene = root.push(json::Scene {
        extensions: None,
        extras: Default::default(),
        name: Some("domegen".into()),
        nodes,
    });
    root.scene = Some(scene);
    Ok(Built { root, bin })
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

//! The baked sky of one dome and what is derived from it alone: the bake itself
//! (vertex colours or a texture), the provenance `extras`, the glTF content, the
//! preview chart and the `.osgt` scene.

use super::settings::DomeSettings;
use crate::bake::sun_disc::DiscOverlay;
use crate::bake::{self, Precision};
use crate::error::Error;
use crate::export::osgt::Scene;
use crate::export::png;
use crate::geometry::dome::DomeMesh;
use crate::render::chart::{render_sky_chart, PreviewSource};
use crate::sky::SkyModel;
use std::time::{Duration, Instant};

/// The baked sky of one dome: what goes into the file.
#[derive(Debug, Clone)]
pub struct Baked {
    /// Linear vertex colours (None when a texture is baked instead).
    pub colours: Option<Vec<[f32; 3]>>,
    /// The sRGB texture and its PNG encoding.
    pub texture: Option<(image::RgbImage, Vec<u8>)>,
    /// For an HDR texture, the emissive strength that restores its radiance scale.
    pub hdr_strength: Option<f32>,
    /// Time spent encoding the PNG inside [`bake()`] (reported under *encode*, not
    /// *evaluate*).
    pub png_time: Duration,
}

/// Degrees recovered from radians carry rounding residue (60° → 59.99999999999999);
/// a value within 1e-12° of a multiple of 1e-9° is snapped to it for the
/// metadata, anything else is kept as it is.
fn clean_degrees(x: f64) -> f64 {
    let snapped = (x * 1e9).round() / 1e9;
    if (snapped - x).abs() <= 1e-12 {
        snapped
    } else {
        x
    }
}

/// The mesh `extras` (docs/CONVENTIONS.md §5): the inputs that made the dome.
pub fn provenance(
    sky: &dyn SkyModel,
    settings: &DomeSettings,
) -> serde_json::Map<String, serde_json::Value> {
    let mut m = serde_json::Map::new();
    let mut put = |k: &str, v: serde_json::Value| {
        m.insert(k.to_string(), v);
    };
    put("model", sky.name().into());
    for (key, value) in sky.provenance() {
        put(key, value);
    }
    put(
        "sun_zenith_deg",
        clean_degrees(sky.sun().zenith.to_degrees()).into(),
    );
    put(
        "sun_azimuth_deg",
        clean_degrees(sky.sun().azimuth.to_degrees()).into(),
    );
    put("rings", settings.dome.rings().into());
    put("segments", settings.dome.segments().into());
    put("radius_m", settings.dome.radius_m().into());
    put("tonemap", settings.tonemap.name().into());
    put("precision", settings.precision.name().into());
    put(
        "simd",
        match settings.precision {
            Precision::F32 => crate::simd::simd_path(),
            Precision::F64 => "none",
        }
        .into(),
    );
    put("exposure_ev", settings.exposure_ev.into());
    put("luminance_unit", "kcd/m2".into());
    put(
        "colour_space",
        if settings.display().is_hdr() {
            "linear sRGB (Rec. 709 primaries, D65); the texture holds radiance / hdr.emissive_strength"
        } else {
            "linear sRGB (Rec. 709 primaries, D65), clamped to [0, 1]"
        }
        .into(),
    );
    match settings.texture {
        Some(t) => {
            put("texture", format!("{}x{}", t.width(), t.height()).into());
        }
        None => {
            put("color_0", settings.colour_encoding.name().into());
        }
    }
    m
}

/// The `hdr` entry of the extras for an HDR bake: how to recover absolute luminance.
pub fn hdr_extras(baked: &Baked) -> Option<serde_json::Value> {
    baked.hdr_strength.map(|strength| {
        serde_json::json!({
            "emissive_strength": strength,
            "unit": "kcd/m2",
            "meaning": "sRGB-decoded emissiveTexture x emissive_strength = linear sRGB (D65) whose luminance Y is 2^exposure_ev x the sky luminance in kcd/m2",
        })
    })
}

/// Bakes what `settings` asks for on an existing mesh (built once, reused per frame),
/// with the solar disc drawn into a texture when one is given (vertex colours never
/// carry it: they get a `sun::BakedDisc` node instead).
pub fn bake(
    sky: &dyn SkyModel,
    mesh: &DomeMesh,
    settings: &DomeSettings,
    disc: Option<&DiscOverlay>,
) -> Result<Baked, Error> {
    settings.check()?;
    let display = settings.display();
    match settings.texture {
        Some(spec) if display.is_hdr() => {
            let hdr = bake::bake_hdr_texture(sky, spec, display, settings.precision, disc);
            let t = Instant::now();
            let png = png::encode(&hdr.image).map_err(|e| Error::Encode(e.to_string()))?;
            let png_time = t.elapsed();
            Ok(Baked {
                colours: None,
                texture: Some((hdr.image, png)),
                hdr_strength: Some(hdr.strength),
                png_time,
            })
        }
        Some(spec) => {
            let img = bake::bake_texture(sky, spec, display, settings.precision, disc);
            let t = Instant::now();
            let png = png::encode(&img).map_err(|e| Error::Encode(e.to_string()))?;
            let png_time = t.elapsed();
            Ok(Baked {
                colours: None,
                texture: Some((img, png)),
                hdr_strength: None,
                png_time,
            })
        }
        None => Ok(Baked {
            colours: Some(bake::bake_vertex_colours(
                sky,
                mesh,
                display,
                settings.precision,
            )),
            texture: None,
            hdr_strength: None,
            png_time: Duration::ZERO,
        }),
    }
}

/// The preview chart of what a baked dome's file shows.
pub fn preview(
    mesh: &DomeMesh,
    baked: &Baked,
    settings: &DomeSettings,
    side: u32,
) -> Result<image::RgbImage, Error> {
    let stored: Vec<[f32; 3]>;
    let source = match (&baked.texture, &baked.colours) {
        (Some((img, _)), _) => PreviewSource::Texture(img),
        (None, Some(colours)) => {
            stored = colours
                .iter()
                .map(|c| c.map(|ch| settings.colour_encoding.stored_value(ch)))
                .collect();
            PreviewSource::VertexColours {
                mesh,
                colours: &stored,
            }
        }
        (None, None) => return Err(Error::Encode("nothing baked to preview".into())),
    };
    Ok(render_sky_chart(source, side)?)
}

/// The `.osgt` scene of a vertex-coloured dome: OSG's +Z-up frame (north = +Y,
/// east = +X, as Blender shows glTF), colours as a client decodes them from the `.glb`
/// but **sRGB-encoded**, because OpenSceneGraph 3.6 puts vertex colours on screen
/// without an sRGB framebuffer: what OSG shows then matches three.js and Blender.
pub fn osgt_scene(mesh: &DomeMesh, colours: &[[f32; 3]], settings: &DomeSettings) -> Scene {
    use crate::export::osgt::y_up_to_z_up;
    Scene {
        positions: mesh.positions.iter().map(|&p| y_up_to_z_up(p)).collect(),
        normals: mesh.normals.iter().map(|&n| y_up_to_z_up(n)).collect(),
        colors: colours
            .iter()
            .map(|c| {
                c.map(|ch| {
                    crate::colour::linear_to_srgb(settings.colour_encoding.stored_value(ch) as f64)
                        as f32
                })
            })
            .collect(),
        indices: mesh.indices.clone(),
    }
}

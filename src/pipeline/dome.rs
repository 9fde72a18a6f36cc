//! The whole job for one dome: bake, encode, write through a temporary file, read
//! back, verify, rename into place. Each stage is timed.
//!
//! Only what the output calls for is computed: vertex colours when no texture is
//! requested, the texture (and no vertex colours) when one is, the preview only when
//! asked for.

use crate::bake::environment::{self as bake_env, EnvironmentSpec};
use crate::bake::sun_disc::DiscOverlay;
use crate::bake::{self, ColourEncoding, Precision, TextureSpec};
use crate::colour::{check_exposure, Display, Tonemap};
use crate::error::Error;
use crate::error::{Parameter, ParameterError};
use crate::export::environment::{self, EnvironmentFormat};
use crate::export::glb::{self, DomeContent, TextureContent};
use crate::export::lock;
use crate::export::osgt::Scene;
use crate::export::png;
use crate::export::stage::{self, Target, Transaction};
use crate::geometry::dome::{DomeMesh, DomeSpec};

use crate::render::chart::{render_sky_chart, PreviewSource};
use crate::render::perspective::{render_perspective, PerspectiveView};
use crate::sky::SkyModel;
use crate::sun::SkySun;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

pub use super::sun::{disc_extras, BakedDisc, SunLightNode};
pub use super::terrain::{bake_terrain, BakedTerrain, TerrainRequest};

/// Everything about a dome file except the sky: shape, texture, encodings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DomeSettings {
    /// The tessellation (its layout carries `TEXCOORD_0` exactly when `texture` is set).
    pub dome: DomeSpec,
    /// Bake a texture of this size instead of vertex colours.
    pub texture: Option<TextureSpec>,
    /// How `COLOR_0` is stored.
    pub colour_encoding: ColourEncoding,
    /// The display tone map.
    pub tonemap: Tonemap,
    /// Exposure correction before the tone map, EV (stops); 0 = none.
    pub exposure_ev: f64,
    /// The arithmetic of the sky evaluation.
    pub precision: Precision,
}

impl DomeSettings {
    /// The display transform (tone map and exposure).
    pub fn display(&self) -> Display {
        Display {
            tonemap: self.tonemap,
            exposure_ev: self.exposure_ev,
        }
    }

    /// Checks the combination: exposure within ±20 EV; an HDR tone map (`none`) needs a
    /// texture, since glTF keeps `COLOR_0` in [0, 1].
    pub fn check(&self) -> Result<(), ParameterError> {
        check_exposure(self.exposure_ev)?;
        if self.tonemap == Tonemap::None && self.texture.is_none() {
            return Err(ParameterError::new(
                Parameter::Tonemap,
                "none",
                "seed, reinhard or aces without a texture; none only with --texture",
                "linear HDR values exceed 1, and glTF keeps COLOR_0 in [0, 1]: HDR goes into an emissive texture",
            ));
        }
        Ok(())
    }
}

/// The baked sky of one dome: what goes into the file.
#[derive(Debug, Clone)]
pub struct Baked {
    /// Linear vertex colours (None when a texture is baked instead).
    pub colours: Option<Vec<[f32; 3]>>,
    /// The sRGB texture and its PNG encoding.
    pub texture: Option<(image::RgbImage, Vec<u8>)>,
    /// For an HDR texture, the emissive strength that restores its radiance scale.
    pub hdr_strength: Option<f32>,
    /// Time spent encoding the PNG inside [`bake`] (reported under *encode*, not
    /// *evaluate*).
    pub png_time: Duration,
}

/// Wall time of each stage.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Timings {
    /// Building the mesh.
    pub tessellate: Duration,
    /// Evaluating the sky (vertex colours or texels).
    pub evaluate: Duration,
    /// PNG and GLB encoding.
    pub encode: Duration,
    /// Writing, reading back, verifying, renaming.
    pub verify: Duration,
}

impl Timings {
    /// Sum of all stages.
    pub fn total(&self) -> Duration {
        self.tessellate + self.evaluate + self.encode + self.verify
    }
}

/// What a written dome contains.
#[derive(Debug, Clone, PartialEq)]
pub struct Report {
    /// Where it was written.
    pub path: PathBuf,
    /// Vertices in the mesh.
    pub vertices: usize,
    /// Triangles in the mesh.
    pub triangles: usize,
    /// File size in bytes.
    pub bytes: usize,
    /// Texture size, when one was baked.
    pub texture: Option<(u32, u32)>,
    /// Stage times.
    pub timings: Timings,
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

/// [`provenance`] plus what the bake decided: for an HDR texture, how to recover
/// absolute luminance from it.
pub fn provenance_of(
    sky: &dyn SkyModel,
    settings: &DomeSettings,
    baked: &Baked,
) -> serde_json::Map<String, serde_json::Value> {
    let mut m = provenance(sky, settings);
    if let Some(hdr) = hdr_extras(baked) {
        m.insert("hdr".into(), hdr);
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

/// Bakes what `settings` asks for on an existing mesh (built once, reused per frame).
pub fn bake(sky: &dyn SkyModel, mesh: &DomeMesh, settings: &DomeSettings) -> Result<Baked, Error> {
    bake_with_disc(sky, mesh, settings, None)
}

/// [`bake`] with the solar disc drawn into a texture (vertex colours never carry it:
/// they get a [`BakedDisc`] node instead).
pub fn bake_with_disc(
    sky: &dyn SkyModel,
    mesh: &DomeMesh,
    settings: &DomeSettings,
    disc: Option<&DiscOverlay>,
) -> Result<Baked, Error> {
    settings.check()?;
    let display = settings.display();
    match settings.texture {
        Some(spec) if display.is_hdr() => {
            let hdr =
                bake::bake_hdr_texture_with_disc(sky, spec, display, settings.precision, disc);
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
            let img = bake::bake_texture_with_disc(sky, spec, display, settings.precision, disc);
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

/// The file content for a baked dome.
pub fn content<'a>(
    mesh: &'a DomeMesh,
    baked: &'a Baked,
    settings: &DomeSettings,
    extras: &'a serde_json::Map<String, serde_json::Value>,
) -> DomeContent<'a> {
    DomeContent {
        mesh,
        colours: baked.colours.as_deref(),
        colour_encoding: settings.colour_encoding,
        texture: baked.texture.as_ref().map(|(pixels, png)| TextureContent {
            png,
            pixels,
            hdr_strength: baked.hdr_strength,
        }),
        extras,
        terrain: None,
        sun_light: None,
        sun_disc: None,
    }
}

/// Encodes a dome and stages it in `tx` with its read-back check ([`glb::verify`]).
/// Returns the file's size in bytes. The one way a `.glb` is written: single domes,
/// time-lapse frames and the accuracy example all come through here.
pub fn stage_dome(
    tx: &mut Transaction,
    target: &Target,
    content: &DomeContent<'_>,
) -> Result<usize, Error> {
    let bytes = glb::encode(content).map_err(Error::Encode)?;
    tx.stage(target, &bytes, |read| glb::verify(read, content))?;
    Ok(bytes.len())
}

/// Bakes `sky` on an existing mesh and writes the `.glb` alone through the one
/// write path (checked, staged, read back, verified, committed), timing each stage
/// (tessellation is the caller's and left at zero). For callers that bring their own
/// mesh, such as the accuracy example. Returns the timings and the file size.
pub fn write_dome_file(
    sky: &dyn SkyModel,
    mesh: &DomeMesh,
    settings: &DomeSettings,
    path: &Path,
) -> Result<(Timings, usize), Error> {
    let targets = stage::plan(&[path])?;
    let _locks = lock_folders(&targets)?;
    let mut timings = Timings::default();
    let t = Instant::now();
    let baked = bake(sky, mesh, settings)?;
    let extras = provenance_of(sky, settings, &baked);
    timings.evaluate = t.elapsed().saturating_sub(baked.png_time);
    let t = Instant::now();
    let c = content(mesh, &baked, settings, &extras);
    let bytes = glb::encode(&c).map_err(Error::Encode)?;
    timings.encode = t.elapsed() + baked.png_time;
    let t = Instant::now();
    let mut tx = Transaction::new();
    tx.stage(&targets[0], &bytes, |read| glb::verify(read, &c))?;
    tx.commit()?;
    timings.verify = t.elapsed();
    Ok((timings, bytes.len()))
}

/// Takes the shared lock of every folder the targets land in, sweeping stale temporary
/// files of killed runs ([`crate::export::lock`]).
fn lock_folders(targets: &[Target]) -> Result<Vec<lock::FolderLock>, Error> {
    let dirs: Vec<PathBuf> = targets
        .iter()
        .map(|t| stage::parent_dir(&t.resolved))
        .collect();
    lock::acquire_all(&dirs)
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

/// A preview request: path and square side in pixels.
#[derive(Debug, Clone, PartialEq)]
pub struct PreviewRequest {
    /// Where the PNG goes.
    pub path: PathBuf,
    /// Side in pixels.
    pub side: u32,
}

/// An environment map request: path (its extension picks `.hdr` or `.exr`) and spec.
#[derive(Debug, Clone, PartialEq)]
pub struct EnvironmentRequest {
    /// Where the map goes.
    pub path: PathBuf,
    /// Its format.
    pub format: EnvironmentFormat,
    /// Size, ground and exposure.
    pub spec: EnvironmentSpec,
}

/// Files written beside the dome, each only when asked for.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Extras {
    /// The all-sky chart.
    pub preview: Option<PreviewRequest>,
    /// The equirectangular HDR environment map.
    pub environment: Option<EnvironmentRequest>,
    /// An OpenSceneGraph `.osgt` scene of the same dome (vertex colours only).
    pub osgt: Option<PathBuf>,
    /// A terrain under the dome, in the same `.glb`.
    pub terrain: Option<TerrainRequest>,
    /// The sun as a `KHR_lights_punctual` directional light on a node `sun`.
    pub sun_light: bool,
    /// The solar disc: per texel in textures and environment maps, a `sun_disc` mesh
    /// node on vertex-colour domes.
    pub sun_disc: bool,
}

impl Extras {
    /// The files the run reads, with what reads them: no output may replace one
    /// ([`stage::check_inputs`]).
    pub fn inputs(&self) -> Vec<(&'static str, &Path)> {
        match self.terrain.as_ref().map(|t| t.spec.source()) {
            Some(crate::geometry::terrain::TerrainSource::Heightmap(p)) => {
                vec![("heightmap", p.as_path())]
            }
            _ => Vec::new(),
        }
    }
}

/// Generates one dome file (and optionally its preview); see [`generate_with`].
pub fn generate(
    sky: &dyn SkyModel,
    settings: &DomeSettings,
    path: &Path,
    preview_request: Option<&PreviewRequest>,
) -> Result<Report, Error> {
    let extras = Extras {
        preview: preview_request.cloned(),
        ..Extras::default()
    };
    generate_with(sky, settings, path, &extras)
}

/// Generates one dome file and the extra files asked for. Every output path is checked
/// before any work ([`stage::plan`]); the files appear only if every step, including
/// read-back verification of each, succeeded, and they appear together.
pub fn generate_with(
    sky: &dyn SkyModel,
    settings: &DomeSettings,
    path: &Path,
    outputs: &Extras,
) -> Result<Report, Error> {
    generate_on(sky, None, settings, path, outputs, &[])
}

/// [`generate_with`] on `mesh` (`None`: `settings.dome`'s, built after the paths are
/// checked; a `--max-error` mesh's spec must be `settings.dome`), `more_extras` added.
pub fn generate_on(
    sky: &dyn SkyModel,
    mesh: Option<&DomeMesh>,
    settings: &DomeSettings,
    path: &Path,
    outputs: &Extras,
    more_extras: &[(&'static str, serde_json::Value)],
) -> Result<Report, Error> {
    settings.check()?;
    if outputs.terrain.is_some() && settings.display().is_hdr() {
        return Err(ParameterError::new(
            Parameter::Tonemap,
            "none",
            "seed, reinhard or aces with a terrain",
            "the terrain's baked COLOR_0 must stay in [0, 1]",
        )
        .into());
    }
    if let Some(p) = &outputs.osgt {
        if settings.texture.is_some() {
            return Err(Error::OutputPath {
                path: p.clone(),
                why: "an .osgt scene carries vertex colours; leave out --texture".into(),
            });
        }
    }
    let mut paths: Vec<&Path> = vec![path];
    paths.extend(outputs.preview.as_ref().map(|p| p.path.as_path()));
    paths.extend(outputs.environment.as_ref().map(|e| e.path.as_path()));
    paths.extend(outputs.osgt.as_deref());
    let planned = stage::plan_with_inputs(&paths, &outputs.inputs())?;
    let _locks = lock_folders(&planned)?;
    let mut targets = planned.into_iter();
    let dome_target = targets.next().expect("the dome's target");
    let preview_target = outputs
        .preview
        .as_ref()
        .map(|_| targets.next().expect("planned"));
    let env_target = outputs
        .environment
        .as_ref()
        .map(|_| targets.next().expect("planned"));
    let osgt_target = outputs
        .osgt
        .as_ref()
        .map(|_| targets.next().expect("planned"));

    let mut timings = Timings::default();
    let t = Instant::now();
    let built;
    let mesh = match mesh {
        Some(m) => m,
        None => {
            built = DomeMesh::new(settings.dome);
            &built
        }
    };
    timings.tessellate = t.elapsed();

    let t = Instant::now();
    // The sun is computed only when a disc or a light is asked for.
    let sun = if outputs.sun_disc || outputs.sun_light {
        SkySun::of(sky)?
    } else {
        None
    };
    let overlay = match (&sun, outputs.sun_disc) {
        (Some(s), true) => Some(DiscOverlay::new(s)),
        _ => None,
    };
    let baked = bake_with_disc(sky, mesh, settings, overlay.as_ref())?;
    let mut extras = provenance_of(sky, settings, &baked);
    for (k, v) in more_extras {
        extras.insert((*k).into(), v.clone());
    }
    if let (Some(s), true) = (&sun, outputs.sun_disc) {
        extras.insert("sun_disc".into(), disc_extras(s));
    }
    let disc_node = match (&sun, outputs.sun_disc, &baked.colours) {
        (Some(s), true, Some(_)) => Some(BakedDisc::new(sky, s, settings)),
        _ => None,
    };
    // Terrain work happens only when a terrain is requested.
    let baked_terrain = match &outputs.terrain {
        Some(request) => Some(bake_terrain(sky, settings, request)?),
        None => None,
    };
    timings.evaluate = t.elapsed().saturating_sub(baked.png_time);

    let mut tx = Transaction::new();
    let t = Instant::now();
    let light = match (&sun, outputs.sun_light) {
        (Some(s), true) => Some(SunLightNode::from_sun(sky, s)),
        _ => None,
    };
    let mut c = content(mesh, &baked, settings, &extras);
    c.terrain = baked_terrain.as_ref().map(|t| t.content());
    c.sun_light = light.as_ref().map(|l| l.content());
    c.sun_disc = disc_node.as_ref().map(|d| d.content());
    let bytes = glb::encode(&c).map_err(Error::Encode)?;
    timings.encode = t.elapsed() + baked.png_time;

    let t = Instant::now();
    tx.stage(&dome_target, &bytes, |read| glb::verify(read, &c))?;
    timings.verify = t.elapsed();

    if let (Some(target), Some(p)) = (&preview_target, &outputs.preview) {
        // With a terrain, the preview is the scene seen from the eye.
        let img = match (&baked_terrain, &outputs.terrain) {
            (Some(t), Some(request)) => render_perspective(
                sky,
                settings.display(),
                &t.mesh,
                &t.colours,
                t.eye,
                PerspectiveView::toward(request.view_heading, p.side),
            )?,
            _ => preview(mesh, &baked, settings, p.side)?,
        };
        let png = png::encode(&img).map_err(|e| Error::Encode(e.to_string()))?;
        tx.stage(target, &png, |read| png::verify(read, &img))?;
    }
    if let (Some(target), Some(e)) = (&env_target, &outputs.environment) {
        let (img, _ground) =
            bake_env::bake_environment_with_disc(sky, e.spec, settings.precision, overlay.as_ref());
        let bytes = environment::encode_environment(&img, e.format)
            .map_err(|err| Error::Encode(err.to_string()))?;
        tx.stage(target, &bytes, |read| {
            environment::verify_environment(read, &img, e.format)
        })?;
    }
    if let (Some(target), Some(colours)) = (&osgt_target, &baked.colours) {
        let scene = osgt_scene(mesh, colours, settings);
        let bytes = scene.encode().map_err(|e| Error::Encode(e.to_string()))?;
        tx.stage(target, &bytes, |read| scene.verify(read))?;
    }
    tx.commit()?;
    Ok(Report {
        path: path.to_path_buf(),
        vertices: mesh.vertex_count(),
        triangles: mesh.triangle_count(),
        bytes: bytes.len(),
        texture: settings.texture.map(|t| (t.width(), t.height())),
        timings,
    })
}

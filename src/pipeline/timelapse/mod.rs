//! Time-lapse sequences: one dome per time step over a span of a day, for a place, with
//! the sun from NREL SPA ([`crate::solar`]).
//!
//! Only the work that changes is done per frame: the mesh (positions, normals, UVs,
//! indices) is built once and shared; per frame only the sun, and so the colours or
//! texture, is computed. Frames run in parallel (rayon) and are written as they finish,
//! so memory stays bounded however long the sequence.
//!
//! - **Sun position**: SPA's topocentric position with refraction for a standard
//!   atmosphere at the observer's elevation, and ΔT from Espenak & Meeus. The
//!   refraction-corrected (apparent) zenith angle is the Preetham θs; the manifest also
//!   records the geometric one.
//! - **Sun below the horizon** (apparent zenith > 90°): outside the Preetham model; the
//!   frame is **not written** and its manifest entry has status `below_horizon` and no
//!   file. A polar night gives a manifest with every frame `below_horizon`.
//! - **Never lose work**: each frame is written to a temporary file in the folder, read
//!   back and verified, then renamed; an interrupted run leaves only complete frames
//!   (stray `.domegen-*.part` files of a killed run are swept by the next run, see
//!   [`crate::export::lock`]). `resume` keeps frames already present whose metadata
//!   match this run exactly and whose content hashes verify: the SHA-256 of the BIN
//!   chunk each frame records in its extras (`bin_sha256`), and the SHA-256 of the whole
//!   file the manifest records per frame (`sha256`), when an earlier manifest has it.
//! - **One sequence per folder**: a run holds the folder's lock exclusively (a second run
//!   is refused naming the holder's PID), and refuses a folder holding a different
//!   sequence unless `overwrite`, which then removes the frames (`frame-NNNN.glb`, only
//!   that pattern) that are not part of the new sequence.
//!   The manifest is written atomically and describes every frame of the sequence,
//!   whether this run, an earlier one or another shard made it.
//! - **Shards**: shard `K/N` renders the frames with `index % N == K`; shards can share a
//!   folder or be copied into one, and a final `resume` run over the merged folder
//!   renders nothing and writes the complete manifest.

use crate::bake::sun_disc::DiscOverlay;
use crate::error::{Error, Parameter, ParameterError};
use crate::export::glb;
use crate::export::lock::{FolderLock, Mode};
use crate::export::stage::{self, Transaction};
use crate::geometry::dome::DomeMesh;
use crate::pipeline::dome::{self as generate, DomeSettings};
use crate::sky::{sun_from_degrees, Model, ModelKind, SkyModel};
use crate::solar::{self, Observer, UtcDateTime};
use crate::sun::SkySun;
use rayon::prelude::*;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

pub mod animate;
mod folder;
mod max_error;
mod sequence;

pub use folder::*;
pub use max_error::{
    choose_sequence_mesh, ChosenMesh, FrameAchieved, SequenceMesh, ADDED_PER_PASS, DENSE_SHARE,
    NEIGHBOUR_DEG, SPREAD_DEG,
};
pub use sequence::*;

/// How to run a sequence.
#[derive(Debug, Clone, PartialEq)]
pub struct RunOptions {
    /// The folder the frames and `manifest.json` go to (must exist).
    pub out_dir: PathBuf,
    /// Keep frames already present and valid instead of rendering them again.
    pub resume: bool,
    /// Which frames this run renders.
    pub shard: Shard,
    /// Show a progress bar on stderr (only drawn when stderr is a terminal).
    pub progress: bool,
    /// Rayon threads (0 = all cores).
    pub threads: usize,
    /// Give every frame the sun as a directional light (node `sun`).
    pub sun_light: bool,
    /// Draw the solar disc in every frame (texture, or a `sun_disc` node).
    pub sun_disc: bool,
    /// Write frames beyond the model's domain as natural night-sky domes
    /// ([`crate::sky::night::NightSky`]) instead of leaving them out.
    pub night: bool,
    /// Replace a different sequence found in the folder, removing its frames.
    pub overwrite: bool,
}

/// What happened to one frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FrameStatus {
    /// Rendered and written by this run.
    Written,
    /// Already present and valid (resume, or another shard).
    Present,
    /// The sun is below the horizon: outside the model, no file.
    BelowHorizon,
    /// The sun is more than 18° below the horizon, beyond the physical model: no file
    /// (with `--night`, a natural night-sky dome is written instead).
    Night,
    /// Another shard's frame that is not in the folder (yet).
    Missing,
}

impl FrameStatus {
    /// The manifest's word for it.
    pub fn name(self) -> &'static str {
        match self {
            FrameStatus::Written => "written",
            FrameStatus::Present => "present",
            FrameStatus::BelowHorizon => "below_horizon",
            FrameStatus::Night => "night",
            FrameStatus::Missing => "missing",
        }
    }
}

/// The outcome of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct Summary {
    /// Status per frame, in order.
    pub statuses: Vec<FrameStatus>,
    /// Wall time.
    pub elapsed: Duration,
    /// Where the manifest went.
    pub manifest: PathBuf,
    /// With `--max-error`, the mesh chosen for every frame.
    pub max_error: Option<ChosenMesh>,
}

impl Summary {
    /// How many frames have a status.
    pub fn count(&self, status: FrameStatus) -> usize {
        self.statuses.iter().filter(|&&s| s == status).count()
    }
}

/// The `extras` of a frame: the dome's provenance plus its time and place
/// (docs/CONVENTIONS.md §5). An HDR bake adds its `hdr` entry to these afterwards.
pub fn frame_extras(
    sequence: &Sequence,
    frame: &FrameTime,
    sun: &solar::SolarPosition,
    sky: &dyn SkyModel,
    settings: &DomeSettings,
) -> serde_json::Map<String, serde_json::Value> {
    let mut m = generate::provenance(sky, settings);
    let o = sequence.observer();
    m.insert("time_utc".into(), frame.utc.to_iso8601().into());
    m.insert("time_local".into(), frame.local.clone().into());
    m.insert("latitude_deg".into(), o.latitude_deg().into());
    m.insert("longitude_deg".into(), o.longitude_deg().into());
    m.insert("elevation_m".into(), o.elevation_m().into());
    m.insert("frame".into(), frame.index.into());
    m.insert(
        "sun_zenith_no_refraction_deg".into(),
        sun.zenith_no_refraction_deg.into(),
    );
    for (k, v) in refraction_entries(sequence) {
        m.insert(k.into(), v);
    }
    m
}

/// The refraction inputs of the apparent zenith (docs/CONVENTIONS.md §9): pressure in
/// hPa, temperature in °C, and whether they are the standard atmosphere at the
/// observer's elevation.
pub fn refraction_entries(sequence: &Sequence) -> Vec<(&'static str, serde_json::Value)> {
    let o = sequence.observer();
    vec![
        ("pressure_hpa", o.pressure_mbar().into()),
        ("temperature_c", o.temperature_c().into()),
        (
            "refraction_atmosphere",
            "ICAO/ISO standard atmosphere at elevation_m".into(),
        ),
    ]
}

/// The sky of a frame, or None when the sun lies beyond the model's domain (below the
/// horizon for the daylight fits). SPA's
/// refraction formula gives −3e-5° right at the zenith; that is taken as 0.
pub fn frame_sky(
    model: &Model,
    sun: &solar::SolarPosition,
) -> Result<Option<Box<dyn SkyModel>>, ParameterError> {
    if !in_domain(model.kind(), sun) {
        return Ok(None);
    }
    model
        .sky(sun_from_degrees(sun.zenith_deg.max(0.0), sun.azimuth_deg))
        .map(Some)
}

/// Whether the model can make the sky of this sun ([`frame_sky`] gives Some).
pub fn in_domain(kind: ModelKind, sun: &solar::SolarPosition) -> bool {
    let zenith = sun_from_degrees(sun.zenith_deg.max(0.0), sun.azimuth_deg);
    zenith.zenith <= kind.domain().sun_zenith.max
}

/// Renders (this shard of) a sequence into `options.out_dir` and writes the manifest.
pub fn run(
    sequence: &Sequence,
    model: &Model,
    settings: &DomeSettings,
    options: &RunOptions,
) -> Result<Summary, Error> {
    run_with(sequence, model, settings, options, None)
}

/// [`run`] with `--max-error`: every frame on the one mesh [`choose_mesh`] chose for
/// this sequence (so every shard and a resumed run use the same, and an animated file
/// can share it); `settings.dome`'s segments and rings are replaced by the chosen
/// mesh's, and each frame's extras and the manifest record what that frame achieves on
/// it.
pub fn run_on_mesh(
    sequence: &Sequence,
    model: &Model,
    settings: &DomeSettings,
    options: &RunOptions,
    chosen: &SequenceMesh,
) -> Result<Summary, Error> {
    run_with(sequence, model, settings, options, Some(chosen))
}

/// The one `--max-error` mesh for every frame of `sequence` that has a dome (every
/// frame with `night`), searched on `threads` rayon threads (0 = all cores).
pub fn choose_mesh(
    sequence: &Sequence,
    model: &Model,
    settings: &DomeSettings,
    night: bool,
    bound: crate::pipeline::max_error::MaxError,
    threads: usize,
) -> Result<SequenceMesh, Error> {
    settings.check()?;
    let suns: Vec<solar::SolarPosition> = sequence
        .frames()
        .iter()
        .map(|f| sequence.sun_at(f))
        .collect();
    pool(threads)?.install(|| choose_sequence_mesh(model, settings, &suns, night, bound))
}

/// The sky of a frame: the model's, the natural night sky of `--night` for a frame
/// beyond the model when `night`, or None when the frame has no dome.
pub fn sky_or_night(
    model: &Model,
    sun: &solar::SolarPosition,
    night: bool,
) -> Result<Option<Box<dyn SkyModel>>, ParameterError> {
    Ok(match frame_sky(model, sun)? {
        Some(sky) => Some(sky),
        None if night => Some(Box::new(night_sky(model, sun))),
        None => None,
    })
}

/// The natural night sky of a frame beyond the model's domain (as `--night` writes it).
pub(crate) fn night_sky(model: &Model, sun: &solar::SolarPosition) -> crate::sky::night::NightSky {
    crate::sky::night::NightSky::new(
        sun_from_degrees(sun.zenith_deg.clamp(0.0, 180.0), sun.azimuth_deg),
        model.conditions().turbidity,
    )
}

/// A rayon pool of `threads` threads (0 = all cores).
pub(super) fn pool(threads: usize) -> Result<rayon::ThreadPool, Error> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| Error::ThreadPool(e.to_string()))
}

/// `settings` with `chosen`'s segments and rings (`--max-error`), or as given.
pub(super) fn settings_on(settings: &DomeSettings, chosen: Option<&SequenceMesh>) -> DomeSettings {
    match chosen {
        Some(c) => DomeSettings {
            dome: *c.mesh().spec(),
            ..*settings
        },
        None => *settings,
    }
}

/// `chosen`'s mesh (`--max-error`), or the uniform one of `settings`.
pub(super) fn mesh_on<'a>(
    settings: &DomeSettings,
    chosen: Option<&'a SequenceMesh>,
) -> std::borrow::Cow<'a, DomeMesh> {
    match chosen {
        Some(c) => std::borrow::Cow::Borrowed(c.mesh()),
        None => std::borrow::Cow::Owned(DomeMesh::new(settings.dome)),
    }
}

fn run_with(
    sequence: &Sequence,
    model: &Model,
    settings: &DomeSettings,
    options: &RunOptions,
    chosen: Option<&SequenceMesh>,
) -> Result<Summary, Error> {
    let started = Instant::now();
    settings.check()?;
    if !options.out_dir.is_dir() {
        return Err(Error::OutputPath {
            path: options.out_dir.clone(),
            why: "is not an existing folder".into(),
        });
    }
    let manifest_path = options.out_dir.join("manifest.json");
    let manifest_target = stage::check_output_path(&manifest_path)?;
    // One run per folder; stale temporary files of killed runs are swept here.
    let _lock = FolderLock::acquire(&options.out_dir, Mode::Exclusive)?;
    let suns: Vec<solar::SolarPosition> = sequence
        .frames()
        .iter()
        .map(|f| sequence.sun_at(f))
        .collect();
    let pool = pool(options.threads)?;
    let settings = &settings_on(settings, chosen);
    let manifest_of = |suns: &[solar::SolarPosition], statuses: &[FrameStatus]| {
        let mut m = manifest_json(sequence, model, settings, suns, statuses);
        if let Some(c) = &chosen {
            c.annotate_manifest(&mut m);
        }
        m
    };
    let extras_of = |frame: &FrameTime, sun: &solar::SolarPosition, sky: &dyn SkyModel| {
        let mut m = frame_extras(sequence, frame, sun, sky, settings);
        if let Some(c) = &chosen {
            c.add_frame_extras(&mut m, frame.index);
        }
        m
    };
    let new_identity = identity(&manifest_of(&[], &[]));
    let recorded = check_folder(sequence, &new_identity, options)?;

    let mesh = &*mesh_on(settings, chosen);
    let bar = if options.progress && std::io::IsTerminal::is_terminal(&std::io::stderr()) {
        let owned = sequence
            .frames()
            .iter()
            .filter(|f| options.shard.owns(f.index))
            .count();
        let bar = indicatif::ProgressBar::new(owned as u64);
        bar.set_style(
            indicatif::ProgressStyle::with_template(
                "{bar:40} {pos}/{len} frames, {per_sec}, eta {eta}",
            )
            .expect("static template"),
        );
        bar
    } else {
        indicatif::ProgressBar::hidden()
    };

    type Rendered = (FrameStatus, Option<String>);
    let render = |frame: &FrameTime| -> Result<Rendered, Error> {
        let sun = &suns[frame.index];
        let name = sequence.file_name(frame);
        let path = options.out_dir.join(&name);
        let sky: Box<dyn SkyModel> = match sky_or_night(model, sun, options.night)? {
            Some(sky) => sky,
            None if model.kind().domain().sun_zenith.max > std::f64::consts::FRAC_PI_2 => {
                return Ok((FrameStatus::Night, None))
            }
            None => return Ok((FrameStatus::BelowHorizon, None)),
        };
        if !options.shard.owns(frame.index) {
            return Ok((FrameStatus::Missing, None)); // settled by the scan below
        }
        let mut extras = extras_of(frame, sun, sky.as_ref());
        if options.resume {
            let old = recorded.get(&name).map(String::as_str);
            if let Some(h) = is_valid_frame(&path, &extras, mesh.vertex_count(), old) {
                bar.inc(1);
                return Ok((FrameStatus::Present, Some(h)));
            }
        }
        let sun = if options.sun_disc || options.sun_light {
            SkySun::of(sky.as_ref())?
        } else {
            None
        };
        let overlay = match (&sun, options.sun_disc) {
            (Some(s), true) => Some(DiscOverlay::new(s)),
            _ => None,
        };
        let baked = generate::bake_with_disc(sky.as_ref(), mesh, settings, overlay.as_ref())?;
        if let Some(hdr) = generate::hdr_extras(&baked) {
            extras.insert("hdr".into(), hdr);
        }
        if let (Some(s), true) = (&sun, options.sun_disc) {
            extras.insert("sun_disc".into(), generate::disc_extras(s));
        }
        let light = match (&sun, options.sun_light) {
            (Some(s), true) => Some(generate::SunLightNode::from_sun(sky.as_ref(), s)),
            _ => None,
        };
        let disc_node = match (&sun, options.sun_disc, &baked.colours) {
            (Some(s), true, Some(_)) => Some(generate::BakedDisc::new(sky.as_ref(), s, settings)),
            _ => None,
        };
        // The BIN chunk does not depend on the extras: build it once, hash it, record
        // the hash in the extras, then pack the file.
        let mut encoded = {
            let mut content = generate::content(mesh, &baked, settings, &extras);
            content.sun_light = light.as_ref().map(|l| l.content());
            content.sun_disc = disc_node.as_ref().map(|d| d.content());
            glb::encode_parts(&content).map_err(Error::Encode)?
        };
        extras.insert(BIN_HASH_KEY.into(), sha256_hex(encoded.bin()).into());
        encoded.set_mesh_extras(&extras).map_err(Error::Encode)?;
        let bytes = encoded.to_glb().map_err(Error::Encode)?;
        let mut content = generate::content(mesh, &baked, settings, &extras);
        content.sun_light = light.as_ref().map(|l| l.content());
        content.sun_disc = disc_node.as_ref().map(|d| d.content());
        // The same checks as every output: devices, FIFOs, symlinks, names.
        let target = stage::plan(&[path.as_path()])?.remove(0);
        let mut tx = Transaction::without_sync();
        tx.stage(&target, &bytes, |read| glb::verify(read, &content))?;
        tx.commit()?;
        bar.inc(1);
        Ok((FrameStatus::Written, Some(sha256_hex(&bytes))))
    };
    let rendered: Vec<Rendered> = pool.install(|| {
        sequence
            .frames()
            .par_iter()
            .map(render)
            .collect::<Result<Vec<_>, Error>>()
    })?;
    bar.finish_and_clear();
    let (mut statuses, mut hashes): (Vec<FrameStatus>, Vec<Option<String>>) =
        rendered.into_iter().unzip();

    // Frames of other shards: present if a valid file is there already.
    for ((frame, status), hash) in sequence
        .frames()
        .iter()
        .zip(statuses.iter_mut())
        .zip(hashes.iter_mut())
    {
        if *status == FrameStatus::Missing {
            let name = sequence.file_name(frame);
            let path = options.out_dir.join(&name);
            if path.exists() {
                let sun = &suns[frame.index];
                let sky: Box<dyn SkyModel> = match frame_sky(model, sun)? {
                    Some(sky) => sky,
                    None => Box::new(night_sky(model, sun)),
                };
                let extras = extras_of(frame, sun, sky.as_ref());
                let old = recorded.get(&name).map(String::as_str);
                if let Some(h) = is_valid_frame(&path, &extras, mesh.vertex_count(), old) {
                    *status = FrameStatus::Present;
                    *hash = Some(h);
                }
            }
        }
    }
    if options.overwrite {
        // Only domegen's frame pattern, and only frames not part of the new sequence.
        let keep: std::collections::HashSet<String> = sequence
            .frames()
            .iter()
            .zip(&statuses)
            .filter(|(_, s)| matches!(s, FrameStatus::Written | FrameStatus::Present))
            .map(|(f, _)| sequence.file_name(f))
            .collect();
        for e in std::fs::read_dir(&options.out_dir)
            .into_iter()
            .flatten()
            .flatten()
        {
            let name = e.file_name().to_string_lossy().into_owned();
            let regular = e.file_type().map(|t| t.is_file()).unwrap_or(false);
            if regular && is_frame_name(&name) && !keep.contains(&name) {
                std::fs::remove_file(e.path()).map_err(|source| Error::Io {
                    context: format!("removing the old frame {}", e.path().display()),
                    source,
                })?;
            }
        }
    }

    let mut manifest = manifest_of(&suns, &statuses);
    if let Some(list) = manifest["frames"].as_array_mut() {
        for (entry, hash) in list.iter_mut().zip(&hashes) {
            entry["sha256"] = hash.clone().into();
        }
    }
    let text = serde_json::to_string_pretty(&manifest).expect("JSON values serialise");
    let mut tx = Transaction::new();
    tx.stage(
        &manifest_target,
        text.as_bytes(),
        |read| match serde_json::from_slice::<serde_json::Value>(read) {
            Ok(v) if v == manifest => Ok(()),
            Ok(_) => Err("the manifest reads back differently".into()),
            Err(e) => Err(format!("the manifest does not parse: {e}")),
        },
    )?;
    tx.commit()?;
    Ok(Summary {
        statuses,
        elapsed: started.elapsed(),
        manifest: manifest_path,
        max_error: chosen.map(SequenceMesh::chosen),
    })
}

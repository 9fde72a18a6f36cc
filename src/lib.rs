//! # domegen
//!
//! Bakes physically based daylight skies into hemisphere sky-dome glTF binaries
//! (`.glb`), textures, HDR environment maps and time-lapse sequences. The default sky is
//! Preetham, Shirley & Smits 1999 ("A Practical Analytic Model for Daylight",
//! SIGGRAPH 1999); every model sits behind one seam, [`sky::SkyModel`].
//!
//! Folders follow the design (dependencies point down the list, never up):
//! - [`pipeline`]: whole jobs — one dome with its extra outputs, a time-lapse;
//! - [`export`]: file formats and the one verified write path (`stage`);
//! - [`render`]: the preview chart and the terrain's perspective view;
//! - [`bake`]: sky → vertex colours, textures, environment maps (rows in parallel);
//! - [`aerial`]: Preetham 1999 §5 aerial perspective and terrain lighting;
//! - [`geometry`]: the dome's tessellation, the terrain mesh;
//! - [`sky`]: the seam, each model's domain, the models (knows nothing of meshes,
//!   images or glTF);
//! - [`sun`]: the sun's light — spectral transmittance, illuminance, colour, disc;
//! - [`solar`]: the sun's position from date, time and place;
//! - [`colour`]: XYZ → display → linear sRGB, tone maps, the sRGB curve, CIEDE2000;
//! - [`math`], [`simd`], [`frame`], [`error`]: f32 elementary functions, run-time SIMD
//!   dispatch, the frame and angles, the error type (these depend on nothing else here).
//!
//! ```no_run
//! use domegen::{bake::ColourEncoding, colour::Tonemap, geometry::dome::DomeSpec};
//! use domegen::pipeline::dome::{generate, DomeSettings};
//! use domegen::sky::{sun_from_degrees, Conditions, Model, ModelKind};
//! let model = Model::new(ModelKind::Preetham1999, Conditions::default())?;
//! let sky = model.sky(sun_from_degrees(30.0, 90.0))?;
//! let settings = DomeSettings {
//!     dome: DomeSpec::new(64, None, 500.0, false)?,
//!     texture: None,
//!     colour_encoding: ColourEncoding::Float,
//!     tonemap: Tonemap::Seed,
//!     exposure_ev: 0.0,
//!     precision: Default::default(),
//! };
//! let report = generate(sky.as_ref(), &settings, "sky.glb".as_ref(), None)?;
//! println!("{} vertices", report.vertices);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![deny(missing_docs)]

pub mod aerial;
pub mod bake;
pub mod celestial;
pub mod colour;
pub mod error;
pub mod export;
pub mod frame;
pub mod geometry;
pub mod math;
pub mod pipeline;
pub mod render;
pub mod simd;
pub mod sky;
pub mod solar;
pub mod sun;

pub use error::{Error, Parameter, ParameterError};

/// The library's property tests: `cases` cases on a fixed seed, `DOMEGEN_PROPTEST_SEED`
/// when set (a u64), else `default_seed`, printed with `name`. Failures are still
/// persisted in `proptest-regressions/` and replayed first.
#[cfg(test)]
pub(crate) fn proptest_config(
    name: &str,
    cases: u32,
    default_seed: u64,
) -> proptest::test_runner::Config {
    let seed = std::env::var("DOMEGEN_PROPTEST_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(default_seed);
    eprintln!("{name}: seed {seed} (DOMEGEN_PROPTEST_SEED)");
    proptest::test_runner::Config {
        cases,
        rng_seed: proptest::test_runner::RngSeed::Fixed(seed),
        ..proptest::test_runner::Config::default()
    }
}

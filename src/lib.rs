//! # domegen
//!
//! Bakes the Preetham et al. 1999 analytic daylight sky ("A Practical Analytic Model
//! for Daylight", SIGGRAPH 1999) into hemisphere sky-dome glTF binaries (`.glb`).
//!
//! Module map (dependencies point down the list, never up):
//! - [`colour`]: Yxy → XYZ → linear sRGB, tone maps, the sRGB curve (depends on nothing);
//! - [`frame`]: the direction frame and angles (+Y up, north = −Z, east = +X);
//! - [`sky`]: the Preetham 1999 model (knows nothing of meshes, images or glTF);
//! - [`dome`]: hemisphere tessellation;
//! - [`fast`]: the vectorisable f32 sky kernel for row-structured grids;
//! - [`bake`]: vertex colours, textures and the preview chart from a sky and a dome;
//! - [`glb`]: glTF writing and verification by reading back;
//! - [`output`]: atomic file writes;
//! - [`generate`]: the whole job for one dome.
//!
//! ```no_run
//! use domegen::{bake::ColourEncoding, colour::Tonemap, dome::DomeSpec, generate, sky};
//! let sky = sky::Preetham1999::new(3.0, sky::sun_from_degrees(30.0, 90.0))?;
//! let settings = generate::DomeSettings {
//!     dome: DomeSpec::new(64, None, 500.0, false)?,
//!     texture: None,
//!     colour_encoding: ColourEncoding::Float,
//!     tonemap: Tonemap::Seed,
//!     precision: Default::default(),
//! };
//! let report = generate::generate(&sky, &settings, "sky.glb".as_ref(), None)?;
//! println!("{} vertices", report.vertices);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![deny(missing_docs)]

pub mod bake;
pub mod colour;
pub mod dome;
pub mod error;
pub mod fast;
pub mod frame;
pub mod generate;
pub mod glb;
pub mod output;
pub mod sky;

pub use error::{Error, Parameter, ParameterError};

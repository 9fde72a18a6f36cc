//! Geometry: the hemisphere dome's tessellation and the terrain under it. Nothing here
//! knows of sky models, colours or files.

pub mod adaptive;
pub mod dome;
pub(crate) mod heightmap;
pub mod terrain;

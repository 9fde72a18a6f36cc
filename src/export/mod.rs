//! File formats and the one verified write path: encode → temporary file in the
//! target folder → read back and verify → commit (`stage`). One file per format:
//! [`glb`] (glTF binary), [`osgt`] (OpenSceneGraph ASCII), [`environment`]
//! (equirectangular `.hdr`/`.exr`), [`png`] (8-bit sRGB images).

pub mod environment;
pub mod glb;
pub(crate) mod interrupt;
pub(crate) mod lock;
pub mod osgt;
pub mod png;
pub(crate) mod safe_fs;
pub(crate) mod stage;

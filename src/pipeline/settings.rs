//! What a dome file is made of besides its sky: tessellation, texture, encodings and
//! display. Shared by the single dome, the sequences and the parts they bake (sun,
//! terrain), so none of those depends on another's module.

use crate::bake::{ColourEncoding, Precision, TextureSpec};
use crate::colour::{check_exposure, Display, Tonemap};
use crate::error::{Parameter, ParameterError};
use crate::geometry::dome::DomeSpec;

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

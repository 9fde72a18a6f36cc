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

impl Default for DomeSettings {
    /// The command line's defaults: 64 segments, 16 rings, radius 500 m, vertex colours
    /// stored as float, the seed tone map at 0 EV, the f32 kernels.
    fn default() -> Self {
        Self {
            dome: DomeSpec::new(64, None, 500.0, false).expect("64 x 16 is a valid dome"),
            texture: None,
            colour_encoding: ColourEncoding::default(),
            tonemap: Tonemap::default(),
            exposure_ev: 0.0,
            precision: Precision::default(),
        }
    }
}

impl DomeSettings {
    /// These settings with `texture` baked instead of vertex colours (or, `None`, vertex
    /// colours again), the tessellation's layout following: texture coordinates exactly
    /// when a texture is baked. Refused when the layout with texture coordinates exceeds
    /// the vertex limit.
    pub fn with_texture(self, texture: Option<TextureSpec>) -> Result<Self, ParameterError> {
        let d = self.dome;
        Ok(Self {
            dome: DomeSpec::new(
                d.segments(),
                Some(d.rings()),
                d.radius_m(),
                texture.is_some(),
            )?,
            texture,
            ..self
        })
    }

    /// The display transform (tone map and exposure).
    pub fn display(&self) -> Display {
        Display {
            tonemap: self.tonemap,
            exposure_ev: self.exposure_ev,
        }
    }

    /// Checks the combination: the tessellation has texture coordinates exactly when a
    /// texture is baked ([`DomeSettings::with_texture`] keeps them so); exposure within
    /// ±20 EV; an HDR tone map (`none`) needs a texture, since glTF keeps `COLOR_0` in
    /// [0, 1].
    pub fn check(&self) -> Result<(), ParameterError> {
        if self.dome.texcoords() != self.texture.is_some() {
            return Err(ParameterError::new(
                Parameter::TextureWidth,
                if self.texture.is_some() {
                    "a texture on a dome without texture coordinates"
                } else {
                    "texture coordinates without a texture"
                },
                "the dome's layout made with texture coordinates exactly when a texture is baked",
                "a texture needs TEXCOORD_0 and its own zenith and seam vertices; set both with DomeSettings::with_texture",
            ));
        }
        check_exposure(self.exposure_ev)?;
        if self.tonemap == Tonemap::None && self.texture.is_none() {
            return Err(ParameterError::new(
                Parameter::Tonemap,
                "none",
                format!(
                    "seed, reinhard or aces without a texture; none only with {}",
                    Parameter::Texture.mention()
                ),
                "linear HDR values exceed 1, and glTF keeps COLOR_0 in [0, 1]: HDR goes into an emissive texture",
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The defaults are the command line's: 64 × 16, 500 m, vertex colours; with a
    /// texture the layout gains texture coordinates (M + N(M + 1) vertices, not 1 + NM),
    /// and a layout that does not match the texture is refused before any work.
    #[test]
    fn the_layout_follows_the_texture() {
        let d = DomeSettings::default();
        assert_eq!((d.dome.segments(), d.dome.rings()), (64, 16));
        assert_eq!(d.dome.radius_m(), 500.0);
        assert_eq!(d.dome.vertex_count(), 1 + 16 * 64);
        assert!(d.check().is_ok());
        let t = d
            .with_texture(Some(TextureSpec::new(256, 64).unwrap()))
            .unwrap();
        assert!(t.dome.texcoords());
        assert_eq!(t.dome.vertex_count(), 64 + 16 * 65);
        assert!(t.check().is_ok());
        assert_eq!(t.with_texture(None).unwrap(), d);
        let mismatched = DomeSettings {
            texture: t.texture,
            ..d
        };
        let e = mismatched.check().unwrap_err();
        assert_eq!(e.parameter, Parameter::TextureWidth);
        assert!(e.why.contains("with_texture"), "{}", e.why);
        assert!(DomeSettings { dome: t.dome, ..d }.check().is_err());
    }
}

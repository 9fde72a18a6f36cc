//! Terrain colours: ground albedo (a constant or a height/slope ramp), lit by the sun
//! and the sky ([`super::Daylight`]), seen through the air between the eye and each
//! vertex ([`super::AerialPerspective`]), mapped by the dome's display pipeline.

use super::{AerialPerspective, Daylight};
use crate::colour::{radiance_rgb_to_display, Display};
use crate::error::{Parameter, ParameterError};
use crate::geometry::terrain::{eye_above_terrain, TerrainError, TerrainMesh};
use crate::sky::SkyModel;
use rayon::prelude::*;

/// A height/slope colour ramp of ground albedo (linear RGB reflectances).
///
/// `rock` replaces `grass` on slopes from `rock_slope_deg.0` to `rock_slope_deg.1`
/// (smoothstep), and `snow` covers both above `snow_line ± snow_blend` (fractions of the
/// terrain's height range), except on cliffs from `snow_slope_deg.0` to
/// `snow_slope_deg.1` where it does not stick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AlbedoRamp {
    /// Low, gentle ground.
    pub grass: [f64; 3],
    /// Steep ground.
    pub rock: [f64; 3],
    /// High ground.
    pub snow: [f64; 3],
    /// Slope (degrees from horizontal) where rock starts and where it is complete.
    pub rock_slope_deg: (f64, f64),
    /// Snow line as a fraction of the height range.
    pub snow_line: f64,
    /// Half width of the snow line's blend, fraction of the height range.
    pub snow_blend: f64,
    /// Slope where snow starts thinning and where it is gone.
    pub snow_slope_deg: (f64, f64),
}

impl Default for AlbedoRamp {
    /// Representative reflectances (not measurements): grass (0.06, 0.11, 0.04), rock
    /// (0.22, 0.20, 0.17), fresh snow (0.85, 0.87, 0.90); rock on slopes 30°–45°, snow
    /// above 75 % ± 5 % of the height range, none on slopes steeper than 50°–60°.
    fn default() -> Self {
        Self {
            grass: [0.06, 0.11, 0.04],
            rock: [0.22, 0.20, 0.17],
            snow: [0.85, 0.87, 0.90],
            rock_slope_deg: (30.0, 45.0),
            snow_line: 0.75,
            snow_blend: 0.05,
            snow_slope_deg: (50.0, 60.0),
        }
    }
}

/// Ground albedo of the terrain (linear RGB reflectances in [0, 1]).
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum Albedo {
    /// One reflectance everywhere.
    Constant([f64; 3]),
    /// By height and slope ([`AlbedoRamp::default`] is grass/rock/snow).
    Ramp(AlbedoRamp),
}

impl Default for Albedo {
    fn default() -> Self {
        Albedo::Ramp(AlbedoRamp::default())
    }
}

fn smoothstep(e0: f64, e1: f64, x: f64) -> f64 {
    if e1 <= e0 {
        return if x >= e1 { 1.0 } else { 0.0 };
    }
    let t = ((x - e0) / (e1 - e0)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

impl Albedo {
    /// Checks every reflectance lies in [0, 1] and the ramp's fractions are finite.
    pub fn check(&self) -> Result<(), ParameterError> {
        let colours: Vec<[f64; 3]> = match self {
            Albedo::Constant(c) => vec![*c],
            Albedo::Ramp(r) => vec![r.grass, r.rock, r.snow],
        };
        for c in colours {
            if !c.iter().all(|v| (0.0..=1.0).contains(v)) {
                return Err(ParameterError::new(
                    Parameter::GroundAlbedo,
                    crate::error::shown_refused(&c, |c| !c.iter().all(|v| (0.0..=1.0).contains(v))),
                    "0 ≤ albedo ≤ 1 per channel",
                    "a surface reflects at most the light it receives",
                ));
            }
        }
        if let Albedo::Ramp(r) = self {
            let v = [
                r.rock_slope_deg.0,
                r.rock_slope_deg.1,
                r.snow_line,
                r.snow_blend,
                r.snow_slope_deg.0,
                r.snow_slope_deg.1,
            ];
            if !v.iter().all(|x| x.is_finite()) {
                return Err(ParameterError::new(
                    Parameter::GroundAlbedo,
                    format!("{r:?}"),
                    "finite slopes and fractions",
                    "the ramp's thresholds must be numbers",
                ));
            }
        }
        Ok(())
    }

    /// The albedo at a point with height fraction `height_fraction` (0 at `h_min`, 1 at
    /// `h_max`) and unit normal `normal`.
    pub fn at(&self, height_fraction: f64, normal: [f64; 3]) -> [f64; 3] {
        match self {
            Albedo::Constant(c) => *c,
            Albedo::Ramp(r) => {
                let slope = normal[1].clamp(-1.0, 1.0).acos().to_degrees();
                let rock = smoothstep(r.rock_slope_deg.0, r.rock_slope_deg.1, slope);
                let snow = smoothstep(
                    r.snow_line - r.snow_blend,
                    r.snow_line + r.snow_blend,
                    height_fraction,
                ) * (1.0 - smoothstep(r.snow_slope_deg.0, r.snow_slope_deg.1, slope));
                // `(1 − t)a + t b` is exact at both ends.
                std::array::from_fn(|c| {
                    let ground = (1.0 - rock) * r.grass[c] + rock * r.rock[c];
                    (1.0 - snow) * ground + snow * r.snow[c]
                })
            }
        }
    }
}

/// Bakes the terrain's linear `COLOR_0` (in [0, 1] for the LDR tone maps): per vertex the
/// lit albedo `L₀` ([`Daylight::lit_albedo`] with [`Albedo::at`]), then, when `aerial`,
/// `L = L₀ F_ex + L_in` along the path from `eye` ([`AerialPerspective::apply`]), then
/// [`display_rgb`]. With `aerial` false no scattering is computed at all (the lit albedo
/// only). The sky's irradiance is integrated once per call; vertices run in parallel.
///
/// Errors: the eye inside the ground ([`eye_above_terrain`]) or an albedo out of range.
pub fn bake_terrain_colours(
    sky: &dyn SkyModel,
    display: Display,
    terrain: &TerrainMesh,
    eye: [f64; 3],
    albedo: &Albedo,
    aerial: bool,
) -> Result<Vec<[f32; 3]>, TerrainError> {
    eye_above_terrain(terrain, eye)?;
    albedo.check()?;
    let daylight = Daylight::new(sky);
    let aerial = aerial.then(|| AerialPerspective::new(sky));
    Ok((0..terrain.vertex_count())
        .into_par_iter()
        .map(|i| {
            let p = terrain.positions[i];
            let n = terrain.normals[i];
            let l0 = daylight.lit_albedo(albedo.at(terrain.height_fraction(i), n), n);
            let l = match &aerial {
                Some(a) => a.apply(eye, p, l0),
                None => l0,
            };
            radiance_rgb_to_display(display, l).map(|v| v as f32)
        })
        .collect())
}

//! The viewpoint over the terrain: the default eye and the checks that it is above the
//! ground and under the dome.

use super::{Invalid, TerrainError, TerrainMesh, DEFAULT_EYE_HEIGHT_M, EYE_CLEARANCE_MIN_M};
use crate::error::Parameter;

/// The default viewpoint: [`DEFAULT_EYE_HEIGHT_M`] (1.7 m) above the terrain surface at
/// the centre of the square (x = z = 0).
pub fn default_eye(terrain: &TerrainMesh) -> [f64; 3] {
    let ground = terrain
        .height_at(0.0, 0.0)
        .unwrap_or(terrain.height_range_m[0]);
    [0.0, ground + DEFAULT_EYE_HEIGHT_M, 0.0]
}

/// Checks the viewpoint: finite, and where it is over the terrain, at least
/// [`EYE_CLEARANCE_MIN_M`] above the surface under it. An eye beside the terrain
/// (outside its footprint) has no ground under it and is accepted.
pub fn eye_above_terrain(terrain: &TerrainMesh, eye: [f64; 3]) -> Result<(), TerrainError> {
    if !eye.iter().all(|v| v.is_finite()) {
        return Err(TerrainError::invalid(
            Parameter::Eye,
            crate::error::shown_refused(&eye, |e| !e.iter().all(|v| v.is_finite())),
            "finite x,y,z (metres)",
            "the eye must be a point in space",
        ));
    }
    if let Some(ground) = terrain.height_at(eye[0], eye[2]) {
        if eye[1] < ground + EYE_CLEARANCE_MIN_M {
            return Err(TerrainError::invalid(
                Parameter::Eye,
                crate::error::shown_refused(&eye, |e| e[1] < ground + EYE_CLEARANCE_MIN_M),
                format!(
                    "y ≥ {} m here (the ground under the eye is at y = {ground} m, plus \
                     {EYE_CLEARANCE_MIN_M} m clearance)",
                    ground + EYE_CLEARANCE_MIN_M
                ),
                "the eye is inside the ground: aerial perspective is seen from above \
                 the terrain",
            ));
        }
    }
    Ok(())
}

/// Checks that the viewpoint lies inside the dome (`|eye| < R`, heights below 0 counting
/// as 0), so the sky the dome shows surrounds it.
pub fn eye_inside_dome(eye: [f64; 3], radius_m: f64) -> Result<(), TerrainError> {
    let inside = |eye: &[f64]| {
        let y = eye[1].max(0.0);
        (eye[0] * eye[0] + y * y + eye[2] * eye[2]).sqrt() < radius_m
    };
    if inside(&eye) {
        Ok(())
    } else {
        Err(TerrainError::invalid(
            Parameter::Eye,
            crate::error::shown_refused(&eye, |e| !inside(e)),
            format!("distance from the dome's centre < radius {radius_m} m"),
            "the eye must be under the dome to see the sky it shows",
        ))
    }
}

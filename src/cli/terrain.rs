//! Terrain flags → a validated terrain request, and terrain errors phrased for the
//! command line.

use super::*;

/// Comma-separated numbers for `flag`, exactly `n` of them.
pub(super) fn parse_numbers(flag: &str, s: &str, n: usize, what: &str) -> Result<Vec<f64>, String> {
    let v: Result<Vec<f64>, _> = s.split(',').map(|t| t.trim().parse::<f64>()).collect();
    match v {
        Ok(v) if v.len() == n && v.iter().all(|x| x.is_finite()) => Ok(v),
        _ => Err(format!("{flag} '{s}' is not {what}")),
    }
}

pub(super) fn terrain_request(
    raw: &RawArgs,
    settings: &DomeSettings,
    sun_azimuth_deg: f64,
) -> Result<Option<TerrainRequest>, String> {
    let source = match (&raw.heightmap, raw.terrain) {
        (Some(_), true) => {
            return Err("--terrain and --heightmap: choose one terrain source".into())
        }
        (Some(p), false) => TerrainSource::Heightmap(p.clone()),
        (None, true) => TerrainSource::Procedural {
            seed: raw.terrain_seed,
            samples: raw.terrain_samples,
        },
        (None, false) => {
            let terrain_only = raw.terrain_size.is_some()
                || raw.terrain_height.is_some()
                || raw.eye.is_some()
                || raw.no_aerial_perspective
                || raw.view_heading.is_some();
            if terrain_only {
                return Err("terrain flags (--terrain-size, --terrain-height, --eye, --no-aerial-perspective, --view-heading) need --terrain or --heightmap".into());
            }
            return Ok(None);
        }
    };
    if let TerrainSource::Procedural { samples, .. } = source {
        if !(domegen::geometry::terrain::PROCEDURAL_SAMPLES_MIN
            ..=domegen::geometry::terrain::PROCEDURAL_SAMPLES_MAX)
            .contains(&samples)
        {
            return Err(format!(
                "--terrain-samples {samples} is outside the allowed range 2 to 4096: 4096 x 4096 = 16777216 vertices is the most a mesh holds"
            ));
        }
    }
    if raw.decimate > domegen::geometry::terrain::DECIMATE_MAX {
        return Err(format!(
            "--decimate {} is outside the allowed range 1 to {}: a larger step keeps no more than the corners of any heightmap this build reads",
            raw.decimate,
            domegen::geometry::terrain::DECIMATE_MAX
        ));
    }
    let size = raw.terrain_size.unwrap_or(settings.dome.radius_m());
    let height = match &raw.terrain_height {
        Some(h) => {
            let v = parse_numbers("--terrain-height", h, 2, "MIN,MAX in metres, e.g. 0,800")?;
            [v[0], v[1]]
        }
        None => [0.0, 0.08 * size],
    };
    let spec = TerrainSpec::new(source, size, height, raw.decimate).map_err(|e| {
        use domegen::error::{shown_outside, shown_refused};
        use domegen::geometry::terrain::{HEIGHT_MAX_M, SIZE_MAX_M, SIZE_MIN_M};
        let msg = terrain_usage(&e);
        // The default heights are refused only for reaching above the highest.
        let default_height = shown_refused(&[0.0, 0.08 * size], |h| h[1] > HEIGHT_MAX_M);
        let default_from = shown_outside(size, |s| 0.08 * s <= HEIGHT_MAX_M);
        let derived = match &e {
            TerrainError::Parameter(p) => p.parameter,
            _ => Parameter::Eye,
        };
        match (derived, &raw.terrain_height, raw.terrain_size) {
            (Parameter::TerrainHeightRange, None, Some(_)) => format!(
                "--terrain-height was not given: its default {default_height} (8 % of --terrain-size {}) is out of range; give --terrain-height MIN,MAX or a smaller --terrain-size ({msg})",
                default_from
            ),
            (Parameter::TerrainHeightRange, None, None) => format!(
                "--terrain-height was not given: its default {default_height} (8 % of the terrain size, which defaults to --radius {}) is out of range; give --terrain-height MIN,MAX or --terrain-size ({msg})",
                default_from
            ),
            (Parameter::TerrainSize, _, None) => format!(
                "--terrain-size was not given: its default is --radius {}; give --terrain-size ({msg})",
                shown_outside(size, |s| (SIZE_MIN_M..=SIZE_MAX_M).contains(&s))
            ),
            _ => msg,
        }
    })?;
    let eye = match &raw.eye {
        Some(e) => {
            let v = parse_numbers("--eye", e, 3, "X,Y,Z in metres, e.g. 0,120,0")?;
            Some([v[0], v[1], v[2]])
        }
        None => None,
    };
    let albedo = if raw.albedo == "ramp" {
        Albedo::Ramp(Default::default())
    } else {
        let v = parse_numbers("--albedo", &raw.albedo, 3, "R,G,B linear in [0, 1] or ramp")?;
        let a = Albedo::Constant([v[0], v[1], v[2]]);
        a.check()
            .map_err(|e| format!("--albedo {}: {e}", raw.albedo))?;
        a
    };
    Ok(Some(TerrainRequest {
        spec,
        eye,
        albedo,
        aerial_perspective: !raw.no_aerial_perspective,
        view_heading: raw
            .view_heading
            .unwrap_or(sun_azimuth_deg + 180.0)
            .to_radians(),
    }))
}

/// A terrain error phrased for the command line.
pub(super) fn terrain_usage(e: &TerrainError) -> String {
    match e {
        TerrainError::Parameter(p) => usage(p),
        TerrainError::Heightmap { .. } => format!("--heightmap: {e}"),
        TerrainError::OutsideDome { .. } => format!("--terrain-size/--radius: {e}"),
    }
}

//! A terrain under the dome: built, checked against the dome and the eye, lit by the
//! sky's sun and sky, and seen through the air (aerial perspective), only when asked.

use super::settings::DomeSettings;
use crate::aerial::{self, Albedo};
use crate::error::Error;
use crate::geometry::terrain::{self, TerrainMesh, TerrainSource, TerrainSpec};
use crate::sky::SkyModel;

/// A terrain under the dome: geometry, viewpoint, albedo and whether to simulate
/// aerial perspective. Nothing of it is computed unless it is requested.
#[derive(Debug, Clone, PartialEq)]
pub struct TerrainRequest {
    /// Source, size, heights and decimation.
    pub spec: TerrainSpec,
    /// The viewpoint in metres (glTF frame); None = [`terrain::default_eye`].
    pub eye: Option<[f64; 3]>,
    /// Ground albedo (constant or the default height/slope ramp).
    pub albedo: Albedo,
    /// Simulate extinction and in-scattering between the eye and each vertex.
    pub aerial_perspective: bool,
    /// Compass heading of the perspective preview, radians.
    pub view_heading: f64,
}

/// A baked terrain: mesh, colours, eye and the `extras` of its mesh.
#[derive(Debug, Clone)]
pub struct BakedTerrain {
    /// The mesh.
    pub mesh: TerrainMesh,
    /// Linear COLOR_0.
    pub colours: Vec<[f32; 3]>,
    /// The viewpoint used.
    pub eye: [f64; 3],
    /// The inputs, for the terrain mesh's `extras`.
    pub extras: serde_json::Map<String, serde_json::Value>,
    positions: Vec<[f32; 3]>,
    normals: Vec<[f32; 3]>,
}

impl BakedTerrain {
    /// The file content for this terrain.
    pub fn content(&self) -> crate::export::glb::TerrainContent<'_> {
        crate::export::glb::TerrainContent {
            positions: &self.positions,
            normals: &self.normals,
            colours: &self.colours,
            indices: &self.mesh.indices,
            min: self.mesh.min,
            max: self.mesh.max,
            extras: &self.extras,
        }
    }
}

/// Builds and bakes a terrain: checks it lies inside the dome and the eye above the
/// ground and inside the dome, then lights it (and applies aerial perspective).
pub fn bake_terrain(
    sky: &dyn SkyModel,
    settings: &DomeSettings,
    request: &TerrainRequest,
) -> Result<BakedTerrain, Error> {
    let mesh = TerrainMesh::new(&request.spec)?;
    mesh.check_inside_dome(settings.dome.radius_m())?;
    let eye = request.eye.unwrap_or_else(|| terrain::default_eye(&mesh));
    terrain::eye_inside_dome(eye, settings.dome.radius_m())?;
    terrain::eye_above_terrain(&mesh, eye)?;
    let colours = aerial::bake_terrain_colours(
        sky,
        settings.display(),
        &mesh,
        eye,
        &request.albedo,
        request.aerial_perspective,
    )?;
    let mut extras = serde_json::Map::new();
    let source = match request.spec.source() {
        TerrainSource::Heightmap(p) => serde_json::json!({ "heightmap": p.display().to_string() }),
        TerrainSource::Procedural { seed, samples } => {
            serde_json::json!({ "procedural_seed": seed, "samples": samples })
        }
    };
    extras.insert("source".into(), source);
    extras.insert("size_m".into(), request.spec.size_m().into());
    extras.insert(
        "height_range_m".into(),
        serde_json::json!(request.spec.height_range_m()),
    );
    extras.insert("decimate".into(), request.spec.decimate().into());
    extras.insert("eye_m".into(), serde_json::json!(eye));
    extras.insert(
        "albedo".into(),
        serde_json::Value::String(format!("{:?}", request.albedo)),
    );
    extras.insert(
        "aerial_perspective".into(),
        request.aerial_perspective.into(),
    );
    extras.insert(
        "lighting".into(),
        "albedo/pi x (sun irradiance x max(0, n.s) + sky irradiance x (1 + n_y)/2); aerial perspective: L0 F_ex + L_sky(horizon) (1 - F_ex), Preetham et al. 1999 sec. 5".into(),
    );
    extras.insert("tonemap".into(), settings.tonemap.name().into());
    Ok(BakedTerrain {
        positions: mesh.positions_f32(),
        normals: mesh.normals_f32(),
        mesh,
        colours,
        eye,
        extras,
    })
}

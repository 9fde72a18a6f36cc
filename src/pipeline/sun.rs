//! The sun in a dome file: the `sun` light node and the `sun_disc` mesh node, each
//! computed from the sky's sun ([`SkySun`]) only when asked for.

use super::settings::DomeSettings;
use crate::aerial;
use crate::bake::sun_disc::{DiscMesh, DISC_MESH_DISTANCE};
use crate::error::Error;
use crate::export::glb::SunLightContent;
use crate::sky::SkyModel;
use crate::sun::SkySun;

/// The `extras` entry that records a drawn solar disc.
pub fn disc_extras(sun: &SkySun) -> serde_json::Value {
    serde_json::json!({
        "angular_radius_deg": crate::sun::SUN_ANGULAR_RADIUS_RAD.to_degrees(),
        "source": "mean semi-diameter 16 arcmin (Astronomical Almanac; Reda & Andreas 2004)",
        "limb_darkening": "Eddington grey atmosphere, I(mu)/I(1) = (2 + 3 mu)/5, normalised to a disc mean of 1",
        "mean_luminance_kcd": sun.light.disc_mean_luminance_kcd,
        "direct_normal_illuminance_lux": sun.light.direct_normal_illuminance_lux,
        "transmittance_model": sun.transmittance_model,
    })
}

/// A baked `sun_disc` mesh node.
#[derive(Debug, Clone, PartialEq)]
pub struct BakedDisc {
    /// The mesh.
    pub mesh: DiscMesh,
    /// Its extras.
    pub extras: serde_json::Map<String, serde_json::Value>,
}

impl BakedDisc {
    /// The disc mesh of `sun` for a vertex-colour dome of these settings.
    pub fn new(sky: &dyn SkyModel, sun: &SkySun, settings: &DomeSettings) -> Self {
        let mesh = DiscMesh::new(sky, sun, settings.display(), settings.dome.radius_m());
        let mut extras = serde_json::Map::new();
        if let serde_json::Value::Object(m) = disc_extras(sun) {
            extras = m;
        }
        extras.insert("tonemap".into(), settings.tonemap.name().into());
        extras.insert(
            "distance_m".into(),
            (DISC_MESH_DISTANCE * settings.dome.radius_m()).into(),
        );
        Self { mesh, extras }
    }

    /// The file content for this disc.
    pub fn content(&self) -> crate::export::glb::TerrainContent<'_> {
        crate::export::glb::TerrainContent {
            positions: &self.mesh.positions,
            normals: &self.mesh.normals,
            colours: &self.mesh.colours,
            indices: &self.mesh.indices,
            min: self.mesh.min,
            max: self.mesh.max,
            extras: &self.extras,
        }
    }
}

/// The sun's light for a sky: direction, colour and direct normal illuminance from the
/// Preetham 1999 spectral transmittance at the sky's turbidity and sun
/// ([`crate::sun::Preetham1999Transmittance`], docs/CONVENTIONS.md §8), and the node's
/// extras. None when the sun is on or below the horizon (no direct light).
#[derive(Debug, Clone, PartialEq)]
pub struct SunLightNode {
    /// Unit vector toward the sun.
    pub direction: [f64; 3],
    /// Linear Rec. 709, largest channel 1.
    pub colour: [f32; 3],
    /// Direct normal illuminance, lux.
    pub illuminance_lux: f64,
    /// The node's extras.
    pub extras: serde_json::Map<String, serde_json::Value>,
}

impl SunLightNode {
    /// The light of `sky`'s sun, or None at or below the horizon.
    pub fn of(sky: &dyn SkyModel) -> Result<Option<Self>, Error> {
        Ok(SkySun::of(sky)?.map(|sun| Self::from_sun(sky, &sun)))
    }

    /// The light of a sun already computed for `sky`.
    pub fn from_sun(sky: &dyn SkyModel, sun: &SkySun) -> Self {
        let light = &sun.light;
        let (rows, columns) = aerial::SKY_IRRADIANCE_GRID;
        // The sky's horizontal illuminance: ∫ L cos θ dω with L in kcd/m², × 1000 → lux.
        let sky_klx =
            aerial::hemisphere_irradiance(|d| [sky.xyz(d)[1], 0.0, 0.0], rows, columns)[0];
        let mut extras = serde_json::Map::new();
        extras.insert(
            "illuminance_lux".into(),
            light.direct_normal_illuminance_lux.into(),
        );
        extras.insert(
            "direct_horizontal_illuminance_lux".into(),
            (light.direct_normal_illuminance_lux * sun.angles.zenith.cos()).into(),
        );
        extras.insert("horizontal_illuminance_lux".into(), (sky_klx * 1e3).into());
        extras.insert("transmittance_model".into(), sun.transmittance_model.into());
        let inputs: serde_json::Map<String, serde_json::Value> = sun
            .transmittance_inputs
            .iter()
            .map(|(k, v)| (k.to_string(), v.clone()))
            .collect();
        extras.insert("transmittance".into(), serde_json::Value::Object(inputs));
        extras.insert(
            "colour_space".into(),
            "linear Rec. 709 (D65), largest channel 1".into(),
        );
        Self {
            direction: sun.direction,
            colour: light.colour_linear_rec709.map(|c| c as f32),
            illuminance_lux: light.direct_normal_illuminance_lux,
            extras,
        }
    }

    /// The file content for this light.
    pub fn content(&self) -> SunLightContent<'_> {
        SunLightContent {
            direction: self.direction,
            colour: self.colour,
            illuminance_lux: self.illuminance_lux as f32,
            extras: &self.extras,
        }
    }
}

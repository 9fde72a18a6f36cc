//! The frame and angle conventions, defined once (docs/CONVENTIONS.md §1).
//!
//! glTF's frame: right-handed, **+Y up**, metres; **north = −Z, east = +X**,
//! south = +Z, west = −X. A direction with zenith angle θ (0 at the zenith, π/2 at
//! the horizon) and compass azimuth φ (0 = north, π/2 = east) is
//! `d = (sin θ · sin φ, cos θ, −sin θ · cos φ)`. All angles here are radians.

use glam::DVec3;
use std::f64::consts::{FRAC_PI_2, TAU};

/// A direction on the sky given by zenith angle and compass azimuth, in radians.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SkyAngles {
    /// Zenith angle θ, radians: 0 at the zenith, π/2 on the horizon.
    pub zenith: f64,
    /// Compass azimuth φ, radians: 0 = north, π/2 = east, measured from north toward east.
    pub azimuth: f64,
}

impl SkyAngles {
    /// Builds angles from degrees (zenith angle, compass azimuth).
    pub fn from_degrees(zenith_deg: f64, azimuth_deg: f64) -> Self {
        Self {
            zenith: zenith_deg.to_radians(),
            azimuth: azimuth_deg.to_radians(),
        }
    }

    /// The unit direction vector `(sin θ sin φ, cos θ, −sin θ cos φ)`.
    ///
    /// At θ = π/2 exactly the y component is exactly 0 (not `cos(π/2) ≈ 6e-17`),
    /// so horizon vertices and texels lie on the horizon plane.
    pub fn direction(self) -> [f64; 3] {
        let (sin_t, cos_t) = sin_cos_zenith(self.zenith);
        let (sin_p, cos_p) = self.azimuth.sin_cos();
        [sin_t * sin_p, cos_t, -sin_t * cos_p]
    }
}

/// `(sin θ, cos θ)` for a zenith angle, exact at the ends: θ = 0 gives (0, 1) and
/// θ = π/2 gives (1, 0), where the libm values would carry rounding residue.
pub fn sin_cos_zenith(zenith: f64) -> (f64, f64) {
    if zenith == FRAC_PI_2 {
        (1.0, 0.0)
    } else if zenith == 0.0 {
        (0.0, 1.0)
    } else {
        zenith.sin_cos()
    }
}

/// The angles of a direction (need not be unit length; must not be zero).
///
/// The azimuth is in [0, 2π); at the zenith, where it is undefined, it is 0.
pub fn angles_of(d: [f64; 3]) -> SkyAngles {
    let horizontal = d[0].hypot(d[2]);
    let zenith = horizontal.atan2(d[1]);
    let mut azimuth = d[0].atan2(-d[2]);
    if azimuth < 0.0 {
        azimuth += TAU;
    }
    if azimuth >= TAU {
        azimuth -= TAU;
    }
    SkyAngles { zenith, azimuth }
}

/// The angle between two directions, radians in [0, π], as
/// `atan2(|a × b|, a · b)` — accurate near 0 and π, where `acos` of a rounded dot
/// product loses half its digits or returns NaN for a dot product just above 1.
pub fn angle_between(a: [f64; 3], b: [f64; 3]) -> f64 {
    let (a, b) = (DVec3::from(a), DVec3::from(b));
    a.cross(b).length().atan2(a.dot(b))
}

/// The angle between two directions given by their angles, through the spherical
/// law of cosines in its haversine form (well conditioned for small angles):
/// `hav γ = hav(θ₁ − θ₂) + sin θ₁ sin θ₂ hav(φ₁ − φ₂)`, `γ = 2 asin √(hav γ)`.
pub fn angle_between_angles(a: SkyAngles, b: SkyAngles) -> f64 {
    let hav_dz = (0.5 * (a.zenith - b.zenith)).sin().powi(2);
    let hav_da = (0.5 * (a.azimuth - b.azimuth)).sin().powi(2);
    let hav = hav_dz + a.zenith.sin() * b.zenith.sin() * hav_da;
    2.0 * hav.clamp(0.0, 1.0).sqrt().asin()
}

/// Wraps an azimuth in radians into [0, 2π).
pub fn wrap_azimuth(azimuth: f64) -> f64 {
    let w = azimuth.rem_euclid(TAU);
    if w >= TAU {
        0.0
    } else {
        w
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: [f64; 3], b: [f64; 3]) -> bool {
        (0..3).all(|i| (a[i] - b[i]).abs() < 1e-12)
    }

    #[test]
    fn compass_points() {
        let north = SkyAngles::from_degrees(90.0, 0.0).direction();
        let east = SkyAngles::from_degrees(90.0, 90.0).direction();
        let south = SkyAngles::from_degrees(90.0, 180.0).direction();
        let west = SkyAngles::from_degrees(90.0, 270.0).direction();
        assert!(close(north, [0.0, 0.0, -1.0]), "{north:?}");
        assert!(close(east, [1.0, 0.0, 0.0]), "{east:?}");
        assert!(close(south, [0.0, 0.0, 1.0]), "{south:?}");
        assert!(close(west, [-1.0, 0.0, 0.0]), "{west:?}");
        assert_eq!(north[1], 0.0, "horizon y must be exactly 0");
        assert_eq!(SkyAngles::from_degrees(0.0, 123.0).direction()[1], 1.0);
    }

    #[test]
    fn sun_30_90_is_60_degrees_up_in_the_east() {
        let d = SkyAngles::from_degrees(30.0, 90.0).direction();
        let elevation_deg = d[1].asin().to_degrees();
        assert!((elevation_deg - 60.0).abs() < 1e-12);
        assert!(d[0] > 0.0 && d[2].abs() < 1e-15);
    }

    #[test]
    fn angles_round_trip() {
        for zd in [1.0, 30.0, 89.0, 90.0] {
            for ad in [0.0, 10.0, 90.0, 180.0, 270.0, 359.0] {
                let a = SkyAngles::from_degrees(zd, ad);
                let b = angles_of(a.direction());
                assert!((a.zenith - b.zenith).abs() < 1e-12);
                assert!((a.azimuth - b.azimuth).abs() < 1e-12, "{zd} {ad} {b:?}");
            }
        }
    }

    use std::f64::consts::PI;

    #[test]
    fn angle_between_is_exact_at_the_ends() {
        let d = SkyAngles::from_degrees(37.0, 211.0).direction();
        assert_eq!(angle_between(d, d), 0.0);
        let anti = d.map(|c| -c);
        assert!((angle_between(d, anti) - PI).abs() < 1e-15);
        // A dot product that rounds above 1 in f32 still gives a small finite angle.
        let a32 = [0.6f32, 0.8, 0.0];
        let b32 = [0.600_000_1f32, 0.8, 0.0];
        let g = angle_between(a32.map(f64::from), b32.map(f64::from));
        assert!(g.is_finite() && g < 1e-6);
    }

    #[test]
    fn haversine_form_agrees_with_vectors() {
        for (a, b) in [
            ((10.0, 20.0), (80.0, 200.0)),
            ((45.0, 180.0), (45.0, 180.0)),
            ((0.0, 0.0), (90.0, 45.0)),
            ((90.0, 0.0), (90.0, 180.0)),
        ] {
            let (a, b) = (
                SkyAngles::from_degrees(a.0, a.1),
                SkyAngles::from_degrees(b.0, b.1),
            );
            let g1 = angle_between(a.direction(), b.direction());
            let g2 = angle_between_angles(a, b);
            assert!((g1 - g2).abs() < 1e-12, "{g1} {g2}");
        }
    }
}

//! Photometric inputs of the night sky: a star's illuminance above the atmosphere, its
//! effective temperature from B−V, and the Moon's illuminance from its phase angle.

/// The V magnitude of a source giving 1 lux outside the atmosphere is −13.99:
/// E_v = 10^(−0.4 (V + 13.99)) lux, i.e. 2.54 × 10⁻⁶ lx for V = 0 (Allen's
/// Astrophysical Quantities, 4th ed., ed. A. N. Cox, 2000, the photometric zero point;
/// B. E. Schaefer, PASP 102, 212 (1990) uses 13.98, 1 % apart). It equals Krisciunas &
/// Schaefer's (1991, eq. 8) 10^(−0.4 (m + 16.57)) foot-candles times 10.764 lx/fc.
pub const LUX_ZERO_POINT_MAG: f64 = 13.99;

/// Mean Earth–Moon distance, km, at which Krisciunas & Schaefer's magnitude holds.
pub const MEAN_MOON_DISTANCE_KM: f64 = 384_400.0;

/// Illuminance at the top of the atmosphere on a surface facing a point source of V
/// magnitude `v_mag`, lux: 10^(−0.4 (V + 13.99)) ([`LUX_ZERO_POINT_MAG`]).
pub fn star_illuminance_lux(v_mag: f64) -> f64 {
    10f64.powf(-0.4 * (v_mag + LUX_ZERO_POINT_MAG))
}

/// Effective temperature in kelvin from the B−V colour index: F. J. Ballesteros, "New
/// insights into black bodies", EPL 97, 34008 (2012), eq. 14:
/// T = 4600 K (1/(0.92 (B−V) + 1.7) + 1/(0.92 (B−V) + 0.62)). Fitted to main-sequence
/// stars with B−V from about −0.4 to 2; a value outside is the formula's
/// extrapolation (it diverges at B−V = −0.674).
pub fn effective_temperature_k(b_v: f64) -> f64 {
    4600.0 * (1.0 / (0.92 * b_v + 1.7) + 1.0 / (0.92 * b_v + 0.62))
}

/// The full Moon's V magnitude at phase angle `phase_angle_deg` (|i| in degrees) and
/// mean distance: K. Krisciunas and B. E. Schaefer, "A model of the brightness of
/// moonlight", PASP 103, 1033 (1991), eq. 9: m = −12.73 + 0.026 |i| + 4 × 10⁻⁹ i⁴.
/// The fit leaves out the opposition surge (|i| below about 7°, where the Moon is
/// brighter than this) and is meant for i up to about 150°.
pub fn moon_magnitude(phase_angle_deg: f64) -> f64 {
    let i = phase_angle_deg.abs();
    -12.73 + 0.026 * i + 4e-9 * i.powi(4)
}

/// The Moon's illuminance at the top of the atmosphere, lux, at phase angle
/// `phase_angle_deg` and Earth–Moon distance `distance_km`: Krisciunas & Schaefer
/// (1991) eq. 8, I* = 10^(−0.4 (m + 16.57)) foot-candles = 10^(−0.4 (m + 13.99)) lux
/// with m from [`moon_magnitude`], scaled by the inverse square of
/// `distance_km / 384400 km`.
pub fn moon_illuminance_lux(phase_angle_deg: f64, distance_km: f64) -> f64 {
    let scale = MEAN_MOON_DISTANCE_KM / distance_km;
    star_illuminance_lux(moon_magnitude(phase_angle_deg)) * scale * scale
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn photometry_values() {
        // V = 0: 2.54 µlx; Sirius (V = −1.46) about 9.7 µlx.
        assert!((star_illuminance_lux(0.0) - 2.535e-6).abs() < 1e-9);
        assert!((star_illuminance_lux(-1.46) / star_illuminance_lux(0.0) - 3.837).abs() < 1e-3);
        // Foot-candle form of K&S eq. 8 equals the lux form to 0.1 %.
        let fc = 10f64.powf(-0.4 * (-12.73 + 16.57)) * 10.763_9;
        assert!((fc / moon_illuminance_lux(0.0, MEAN_MOON_DISTANCE_KM) - 1.0).abs() < 2e-3);
        // Full Moon at mean distance about 0.27 lx; the Sun's B−V 0.65 near 5800 K.
        assert!((0.2..0.35).contains(&moon_illuminance_lux(0.0, MEAN_MOON_DISTANCE_KM)));
        assert!((effective_temperature_k(0.65) - 5790.0).abs() < 60.0);
        assert!(moon_magnitude(90.0) > moon_magnitude(0.0));
    }
}

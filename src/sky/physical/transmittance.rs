//! The transmittance table: column densities from a point of the shell to the top of
//! the atmosphere, as Bruneton 2017 ("Precomputed Atmospheric Scattering: a New
//! Implementation", `functions.glsl` section "Transmittance": "ComputeTransmittanceToTop
//! AtmosphereBoundary" and its texture mapping "GetTransmittanceTextureUvFromRMu") and
//! Hillaire 2020 (§5.1, the same table) compute it.
//!
//! Departure: each texel stores the three wavelength-independent column densities
//! `∫ρ dt` of air, aerosols and ozone (m) instead of a spectral transmittance; the
//! transmittance per bin is `exp(−Σ β_i · D_i)` at lookup. The table is then independent
//! of turbidity, ozone amount and wavelength, and bilinear interpolation acts on a smooth
//! quantity (an optical depth) rather than on its exponential.
//!
//! Mapping (Bruneton 2017): with `H = √(r_top² − r_bottom²)`, `ρ = √(r² − r_bottom²)`, `d`
//! the distance to the top, `d_min = r_top − r`, `d_max = ρ + H`:
//! `x_μ = (d − d_min)/(d_max − d_min)`, `x_r = ρ / H`; texel centres sit on the grid
//! `i / (n − 1)` (both ends included). Rays below the horizon take the horizon's value
//! (`x_μ` clamped to 1): they are only asked for inside the sun's penumbra.

use super::atmosphere::{
    densities, distance_to_top, quadratic_sample, sun_visible_fraction, Atmosphere,
    BOTTOM_RADIUS_M, TOP_RADIUS_M,
};
use super::spectrum::MAX_BINS;

/// `√(r_top² − r_bottom²)` (m): the length of the horizon ray from the ground to the
/// top (checked against the radii in the tests).
const H_TOP_M: f64 = 1_132_254.388_377_453;

#[inline(always)]
fn h_top() -> f64 {
    H_TOP_M
}

/// Column densities `[air, aerosols, ozone]` (m) from `r` along `μ` to the top boundary,
/// by the midpoint rule on `steps` samples with `t = L s²` (dense near the origin).
pub fn column_to_top(r: f64, mu: f64, steps: usize) -> [f64; 3] {
    let length = distance_to_top(r, mu);
    let mut d = [0.0; 3];
    for i in 0..steps {
        let (t, dt) = quadratic_sample(i, steps, length);
        let rt = (t * t + 2.0 * r * mu * t + r * r).sqrt();
        let rho = densities(rt - BOTTOM_RADIUS_M);
        for k in 0..3 {
            d[k] += rho[k] * dt;
        }
    }
    d
}

/// The transmittance table: `mu_size × r_size` texels of column densities.
#[derive(Debug, Clone)]
pub struct TransmittanceTable {
    mu_size: usize,
    r_size: usize,
    /// Row-major by `r` then `μ`: `data[ir * mu_size + imu]`.
    data: Vec<[f64; 3]>,
    /// The transmittance per bin of each texel for one atmosphere, once
    /// [`TransmittanceTable::with_spectrum`] has made it: lookups then interpolate it
    /// instead of taking one exponential per bin.
    spectral: Vec<[f32; MAX_BINS]>,
}

impl TransmittanceTable {
    /// Builds the table with `mu_size × r_size` texels (each ≥ 2) and `steps` samples
    /// per ray, in parallel over rows.
    pub fn new(mu_size: usize, r_size: usize, steps: usize) -> Self {
        use rayon::prelude::*;
        let (mu_size, r_size, steps) = (mu_size.max(2), r_size.max(2), steps.max(1));
        let h = h_top();
        let data: Vec<[f64; 3]> = (0..r_size)
            .into_par_iter()
            .flat_map_iter(|ir| {
                let rho = h * ir as f64 / (r_size - 1) as f64;
                let r = (rho * rho + BOTTOM_RADIUS_M * BOTTOM_RADIUS_M).sqrt();
                (0..mu_size).map(move |imu| {
                    let x_mu = imu as f64 / (mu_size - 1) as f64;
                    let d_min = TOP_RADIUS_M - r;
                    let d_max = rho + h;
                    let d = d_min + x_mu * (d_max - d_min);
                    let mu = if d <= 0.0 {
                        1.0
                    } else {
                        ((h * h - rho * rho - d * d) / (2.0 * r * d)).clamp(-1.0, 1.0)
                    };
                    column_to_top(r, mu, steps)
                })
            })
            .collect();
        Self {
            mu_size,
            r_size,
            data,
            spectral: Vec::new(),
        }
    }

    /// Adds the per-bin transmittance of every texel for `atmosphere`, which
    /// [`sun_transmittance`] then interpolates (Bruneton 2017 and Hillaire 2020 store
    /// the transmittance itself); it must be the atmosphere later lookups use.
    pub fn with_spectrum(mut self, atmosphere: &Atmosphere) -> Self {
        self.spectral = self
            .data
            .iter()
            .map(|d| {
                let mut t = [0.0; MAX_BINS];
                atmosphere.transmittance(*d, 1.0, &mut t);
                t.map(|v| v as f32)
            })
            .collect();
        self
    }

    /// Texel indices and weights of `(r, μ)`.
    #[inline]
    fn position(&self, r: f64, mu: f64) -> (usize, usize, f64, f64) {
        let h = h_top();
        let r = r.clamp(BOTTOM_RADIUS_M, TOP_RADIUS_M);
        let rho = (r * r - BOTTOM_RADIUS_M * BOTTOM_RADIUS_M).max(0.0).sqrt();
        let d = distance_to_top(r, mu);
        let d_min = TOP_RADIUS_M - r;
        let d_max = rho + h;
        let x_mu = ((d - d_min) / (d_max - d_min)).clamp(0.0, 1.0);
        let x_r = (rho / h).clamp(0.0, 1.0);
        let fu = x_mu * (self.mu_size - 1) as f64;
        let fv = x_r * (self.r_size - 1) as f64;
        let iu = (fu as usize).min(self.mu_size - 2);
        let iv = (fv as usize).min(self.r_size - 2);
        (iu, iv, fu - iu as f64, fv - iv as f64)
    }

    /// Transmittance per bin to the top from `r` along `μ`, times `scale`, from the
    /// spectral texels (bilinear); `None` without them.
    #[inline]
    fn lookup_spectral(
        &self,
        r: f64,
        mu: f64,
        count: usize,
        scale: f64,
        out: &mut [f64; MAX_BINS],
    ) -> bool {
        if self.spectral.is_empty() {
            return false;
        }
        let (iu, iv, wu, wv) = self.position(r, mu);
        let (wu, wv, s) = (wu as f32, wv as f32, scale as f32);
        let at = |a: usize, b: usize| &self.spectral[b * self.mu_size + a];
        let (p00, p10, p01, p11) = (
            at(iu, iv),
            at(iu + 1, iv),
            at(iu, iv + 1),
            at(iu + 1, iv + 1),
        );
        for k in 0..count {
            let a = p00[k] + wu * (p10[k] - p00[k]);
            let b = p01[k] + wu * (p11[k] - p01[k]);
            out[k] = (s * (a + wv * (b - a))) as f64;
        }
        true
    }

    /// Table size `(μ, r)`.
    pub fn size(&self) -> (usize, usize) {
        (self.mu_size, self.r_size)
    }

    /// Column densities to the top from `r` along `μ` (bilinear). Below the horizon the
    /// horizon's value.
    #[inline]
    pub fn lookup(&self, r: f64, mu: f64) -> [f64; 3] {
        let (iu, iv, wu, wv) = self.position(r, mu);
        let at = |a: usize, b: usize| &self.data[b * self.mu_size + a];
        let (p00, p10, p01, p11) = (
            at(iu, iv),
            at(iu + 1, iv),
            at(iu, iv + 1),
            at(iu + 1, iv + 1),
        );
        std::array::from_fn(|k| {
            let a = p00[k] + wu * (p10[k] - p00[k]);
            let b = p01[k] + wu * (p11[k] - p01[k]);
            a + wv * (b - a)
        })
    }
}

/// Transmittance per bin from `r` toward a sun at cosine `μ_s`, times the visible share
/// of the sun's disc (0 where the planet hides the sun; Bruneton 2017,
/// "GetTransmittanceToSun"). `out` gets the values, `scale` multiplies them.
#[inline]
pub fn sun_transmittance(
    atmosphere: &Atmosphere,
    table: &TransmittanceTable,
    r: f64,
    mu_s: f64,
    out: &mut [f64; MAX_BINS],
) {
    let visible = sun_visible_fraction(r, mu_s);
    if visible <= 0.0 {
        out[..atmosphere.bins.count].fill(0.0);
        return;
    }
    if !table.lookup_spectral(r, mu_s, atmosphere.bins.count, visible, out) {
        atmosphere.transmittance(table.lookup(r, mu_s), visible, out);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sky::physical::atmosphere::{
        MIE_SCALE_HEIGHT_M, OZONE_COLUMN_M, RAYLEIGH_SCALE_HEIGHT_M,
    };

    #[test]
    fn spectral_texels_match_the_exponential_path() {
        let atm = Atmosphere::new(3.0, 300.0, 0.1, 0.0, 16);
        let k = crate::sky::physical::Quality::Default.knobs();
        let plain =
            TransmittanceTable::new(k.transmittance_mu, k.transmittance_r, k.transmittance_steps);
        let spectral = plain.clone().with_spectrum(&atm);
        let (mut a, mut b) = ([0.0; MAX_BINS], [0.0; MAX_BINS]);
        for &(h, mu) in &[
            (0.0, 1.0),
            (0.0, 0.2),
            (0.0, 0.01),
            (8000.0, -0.02),
            (40_000.0, 0.5),
        ] {
            sun_transmittance(&atm, &plain, BOTTOM_RADIUS_M + h, mu, &mut a);
            sun_transmittance(&atm, &spectral, BOTTOM_RADIUS_M + h, mu, &mut b);
            for k in 0..16 {
                assert!(
                    (a[k] - b[k]).abs() < 2e-3 * a[k] + 1e-6,
                    "h {h} μ {mu}: {} vs {}",
                    a[k],
                    b[k]
                );
            }
        }
    }

    #[test]
    fn horizon_length_matches_the_radii() {
        let h = (TOP_RADIUS_M * TOP_RADIUS_M - BOTTOM_RADIUS_M * BOTTOM_RADIUS_M).sqrt();
        assert!((h - H_TOP_M).abs() < 1e-6);
    }

    #[test]
    fn zenith_column_equals_the_closed_form() {
        // ∫₀^100km e^(−h/H) dh = H (1 − e^(−100/H)); the ozone tent holds 15 km.
        let d = column_to_top(BOTTOM_RADIUS_M, 1.0, 4000);
        let top = TOP_RADIUS_M - BOTTOM_RADIUS_M;
        let exact = [
            RAYLEIGH_SCALE_HEIGHT_M * (1.0 - (-top / RAYLEIGH_SCALE_HEIGHT_M).exp()),
            MIE_SCALE_HEIGHT_M * (1.0 - (-top / MIE_SCALE_HEIGHT_M).exp()),
            OZONE_COLUMN_M,
        ];
        for k in 0..3 {
            assert!(
                (d[k] / exact[k] - 1.0).abs() < 1e-4,
                "{k}: {} vs {}",
                d[k],
                exact[k]
            );
        }
    }

    #[test]
    fn table_matches_direct_integration() {
        let t = TransmittanceTable::new(256, 64, 256);
        for &(h, mu) in &[
            (0.0, 1.0),
            (0.0, 0.3),
            (0.0, 0.02),
            (5000.0, 0.1),
            (30_000.0, -0.05),
        ] {
            let r = BOTTOM_RADIUS_M + h;
            let a = t.lookup(r, mu);
            let b = column_to_top(r, mu, 2000);
            // 1 % or 1 m of sea-level path (an optical depth of 1e-5 or less).
            for k in 0..2 {
                assert!(
                    (a[k] - b[k]).abs() < 0.01 * b[k] + 1.0,
                    "h {h} μ {mu} {k}: {} vs {}",
                    a[k],
                    b[k]
                );
            }
        }
    }
}

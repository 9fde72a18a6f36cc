//! The multiple-scattering table of Hillaire 2020 ("A Scalable and Production Ready Sky
//! and Atmosphere Rendering Technique", EGSR 2020, §5.5, eqs. 5–10).
//!
//! For a point at radius `r` with the sun at cosine `μ_s`, Hillaire approximates the
//! light scattered two or more times as isotropic and the same around the point, and
//! computes, over directions ω of the whole sphere (uniform phase `p_u = 1/4π`):
//! - `L_2nd = ∫ L′(ω) p_u dω`, with `L′(ω) = ∫ T(x, y) σ_s(y) p_u T_sun(y) dt` plus the
//!   Lambertian ground seen along ω, `T(x, g) · ρ/π · max(μ_g, 0) · T_sun(g)` (eqs. 6–7);
//! - `f_ms = ∫ (∫ T(x, y) σ_s(y) dt) p_u dω`, the share of isotropic light scattered
//!   once more around the point (eqs. 8–9);
//! - `Ψ_ms = L_2nd · F_ms` with the geometric series `F_ms = 1 + f_ms + f_ms² + …`
//!   (eq. 10). Here the series stops after the requested order N: `F_ms = Σ_{k=0}^{N−2} f^k
//!   = (1 − f^(N−1))/(1 − f)`; N = 1 (single scattering) gives Ψ = 0, N = 2 gives L_2nd.
//!
//! `Ψ_ms` is radiance per unit solar irradiance (sr⁻¹), per bin. The sky adds
//! `σ_s(y) Ψ_ms(y)` along each view ray (Hillaire 2020, eq. 11).
//!
//! Altitude: `r = r_bottom + v² (r_top − r_bottom)` (departure from Hillaire's linear
//! `v`: denser near the ground, where aerosols live).
//!
//! Directions (where Hillaire uses 64 uniform samples of the sphere): a product grid of
//! `directions` rays, `μ = x|x|` on midpoints `x` of [−1, 1] (denser at the horizon,
//! where at twilight the lit air is seen) times the relative azimuth `φ = π y²` on
//! midpoints `y` of [0, 1] (denser toward the sun's azimuth), about 8 `μ` per `φ` (see
//! `direction_grid`) — the integrand is symmetric about the sun's vertical plane, so
//! each ray stands for its mirror image too. At twilight the lit air is seen within a
//! degree or two of the horizontal and these grids converge slowly: doubling the
//! directions of `default` changes the dome by 1.6 % at −9° and 16 % at −12°
//! (`examples/physical_frontier.rs knobs`; the horizontal illuminance at −12° by 10 %).
//! Table: `μ_s = 2u − 1`, `r = r_bottom + v (r_top − r_bottom)` on the grid `i / (n − 1)` (Hillaire's mapping), bilinear lookup.

use super::atmosphere::{
    along_ray, densities, distance_to_bottom, distance_to_top, exp_neg, exp_neg_f32,
    quadratic_sample, ray_intersects_ground, Atmosphere, BOTTOM_RADIUS_M, TOP_RADIUS_M,
};
use super::spectrum::MAX_BINS;
use super::transmittance::{sun_transmittance, TransmittanceTable};
use std::f64::consts::PI;

/// Sizes and sample counts of the multiple-scattering table.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MultipleScatteringSize {
    /// Texels along `μ_s`.
    pub mu_s: usize,
    /// Texels along `r`.
    pub r: usize,
    /// Directions over the sphere per texel.
    pub directions: usize,
    /// Samples per ray.
    pub steps: usize,
}

/// `Ψ_ms` per bin on a `(μ_s, r)` grid.
#[derive(Debug, Clone)]
pub struct MultipleScatteringTable {
    mu_s_size: usize,
    r_size: usize,
    count: usize,
    /// Single scattering only: every lookup is 0.
    empty: bool,
    /// `ln Ψ_ms` (Ψ floored at [`PSI_FLOOR`]).
    data: Vec<[f32; MAX_BINS]>,
}

/// Smallest `Ψ_ms` kept (sr⁻¹): below it the table holds this value (≈ 0 in any sky).
pub const PSI_FLOOR: f64 = 1e-30;
/// `ln PSI_FLOOR` in f32.
const LN_FLOOR: f32 = -69.077_55;

/// `L_2nd` and `f_ms` at one point (Hillaire 2020 eqs. 6–9), per bin.
fn second_order(
    atmosphere: &Atmosphere,
    table: &TransmittanceTable,
    r: f64,
    mu_s: f64,
    size: &MultipleScatteringSize,
) -> ([f64; MAX_BINS], [f64; MAX_BINS]) {
    let b = &atmosphere.bins;
    let n = b.count;
    let mut l2 = [0.0; MAX_BINS];
    let mut fms = [0.0; MAX_BINS];
    let p_u = 1.0 / (4.0 * PI);
    let sin_s = (1.0 - mu_s * mu_s).max(0.0).sqrt();
    let mut tau = [0.0; MAX_BINS];
    let mut t_sun = [0.0; MAX_BINS];
    let (n_mu, n_phi) = direction_grid(size.directions);
    for i in 0..n_mu {
        // μ = x|x| on midpoints x of [−1, 1]: denser at the horizon; dμ = 2|x| dx.
        let x = -1.0 + 2.0 * (i as f64 + 0.5) / n_mu as f64;
        let mu = x * x.abs();
        let w_mu = 2.0 * x.abs() * 2.0 / n_mu as f64;
        let sin_v = (1.0 - mu * mu).max(0.0).sqrt();
        let ground = ray_intersects_ground(r, mu);
        let length = if ground {
            distance_to_bottom(r, mu)
        } else {
            distance_to_top(r, mu)
        };
        let steps = if length > 0.0 { size.steps } else { 0 };
        for j in 0..n_phi {
            // φ = π y² from the sun's vertical plane, y on midpoints of [0, 1] (dφ =
            // 2π y dy: denser toward the sun, where the lit air lies at twilight); the
            // other half mirrors it (weight 2).
            let y = (j as f64 + 0.5) / n_phi as f64;
            let phi = PI * y * y;
            let weight = w_mu * 2.0 * (2.0 * PI * y / n_phi as f64) * p_u;
            let nu = sin_v * phi.cos() * sin_s + mu * mu_s;
            tau[..n].fill(0.0);
            let mut lp = [0.0; MAX_BINS];
            let mut lf = [0.0; MAX_BINS];
            for step in 0..steps {
                let (t, dt) = quadratic_sample(step, steps, length);
                let (rt, mu_s_t) = along_ray(r, mu, mu_s, nu, t);
                let rho = densities(rt - BOTTOM_RADIUS_M);
                sun_transmittance(atmosphere, table, rt, mu_s_t, &mut t_sun);
                for k in 0..n {
                    let sigma_s = b.rayleigh[k] * rho[0] + b.mie_scattering[k] * rho[1];
                    let sigma_t =
                        b.rayleigh[k] * rho[0] + b.mie_extinction[k] * rho[1] + b.ozone[k] * rho[2];
                    let t_view = exp_neg(-(tau[k] + 0.5 * sigma_t * dt));
                    lp[k] += t_view * sigma_s * dt * p_u * t_sun[k];
                    lf[k] += t_view * sigma_s * dt;
                    tau[k] += sigma_t * dt;
                }
            }
            if ground && atmosphere.ground_albedo > 0.0 {
                let mu_g = ((r * mu_s + length * nu) / BOTTOM_RADIUS_M).clamp(-1.0, 1.0);
                if mu_g > 0.0 {
                    sun_transmittance(atmosphere, table, BOTTOM_RADIUS_M, mu_g, &mut t_sun);
                    for k in 0..n {
                        lp[k] += exp_neg(-tau[k]) * atmosphere.ground_albedo / PI * mu_g * t_sun[k];
                    }
                }
            }
            // ∫ · p_u dω over the sphere.
            for k in 0..n {
                l2[k] += weight * lp[k];
                fms[k] += weight * lf[k];
            }
        }
    }
    (l2, fms)
}

/// Slope `dμ_s/dx` of the `μ_s` mapping at the horizon.
const MU_S_SLOPE: f64 = 0.3;

/// The table's `μ_s` of texture coordinate `u` in [0, 1]: `μ_s = x (a + (1 − a)|x|)`,
/// `x = 2u − 1`, a = [`MU_S_SLOPE`] (departure from Hillaire's `μ_s = 2u − 1`: 3.3 times
/// the resolution at the horizon and the same at −18°, where twilight needs it).
#[inline]
fn mu_s_of(u: f64) -> f64 {
    let x = 2.0 * u - 1.0;
    x * (MU_S_SLOPE + (1.0 - MU_S_SLOPE) * x.abs())
}

/// Inverse of [`mu_s_of`]: the root of `(1 − a) x|x| + a x − μ_s = 0` of μ_s's sign.
#[inline]
fn u_of(mu_s: f64) -> f64 {
    let m = mu_s.clamp(-1.0, 1.0);
    let b = 1.0 - MU_S_SLOPE;
    let x = (-MU_S_SLOPE + (MU_S_SLOPE * MU_S_SLOPE + 4.0 * b * m.abs()).sqrt()) / (2.0 * b);
    ((x.copysign(m) + 1.0) * 0.5).clamp(0.0, 1.0)
}

/// The direction grid for `directions` rays: `(n_μ, n_φ)` with `n_μ ≈ 8 n_φ`. At
/// twilight the lit air is seen from a point in the shadow within a degree or two of
/// the horizontal, so the integral needs many `μ` and few `φ` (measured with
/// `tests/reference/physical_multiple.py`: at −12° and 10–30 km, 64 `μ` with 4 `φ`
/// are within 1 % of 192 × 48 where 10 × 6 were 80 % off; `φ` counts of 12 and 48 agree
/// to 1e-4).
fn direction_grid(directions: usize) -> (usize, usize) {
    let n_phi = ((directions as f64 / 8.0).sqrt().round() as usize).max(2);
    ((directions / n_phi).max(2), n_phi)
}

/// `F_ms = Σ_{k=0}^{N−2} f^k` (Hillaire 2020 eq. 10 truncated after order N).
pub fn order_series(f: f64, orders: u32) -> f64 {
    if orders <= 1 {
        return 0.0;
    }
    let f = f.clamp(0.0, 0.999_999);
    (1.0 - f.powi(orders as i32 - 1)) / (1.0 - f)
}

impl MultipleScatteringTable {
    /// Builds the table for scattering orders `orders` (≥ 1; 1 gives an empty table that
    /// looks up as 0), in parallel over texels.
    pub fn new(
        atmosphere: &Atmosphere,
        table: &TransmittanceTable,
        size: MultipleScatteringSize,
        orders: u32,
    ) -> Self {
        use rayon::prelude::*;
        let count = atmosphere.bins.count;
        let (mu_s_size, r_size) = (size.mu_s.max(2), size.r.max(2));
        if orders <= 1 {
            return Self {
                mu_s_size,
                r_size,
                count,
                empty: true,
                data: vec![[LN_FLOOR; MAX_BINS]; mu_s_size * r_size],
            };
        }
        let size = MultipleScatteringSize {
            directions: size.directions.max(4),
            steps: size.steps.max(1),
            ..size
        };
        let data = (0..mu_s_size * r_size)
            .into_par_iter()
            .map(|idx| {
                let (iu, iv) = (idx % mu_s_size, idx / mu_s_size);
                let mu_s = mu_s_of(iu as f64 / (mu_s_size - 1) as f64);
                let v = iv as f64 / (r_size - 1) as f64;
                let r = BOTTOM_RADIUS_M + (TOP_RADIUS_M - BOTTOM_RADIUS_M) * v * v;
                let (l2, fms) = second_order(atmosphere, table, r, mu_s, &size);
                let mut psi = [LN_FLOOR; MAX_BINS];
                for k in 0..count {
                    let v = l2[k] * order_series(fms[k], orders);
                    psi[k] = (v.max(PSI_FLOOR).ln() as f32).min(0.0);
                }
                psi
            })
            .collect();
        Self {
            mu_s_size,
            r_size,
            count,
            empty: false,
            data,
        }
    }

    /// Table size `(μ_s, r)`.
    pub fn size(&self) -> (usize, usize) {
        (self.mu_s_size, self.r_size)
    }

    /// `Ψ_ms` per bin at `r`, `μ_s`: bilinear in `ln Ψ` — at twilight Ψ falls by orders
    /// of magnitude across a few texels of `μ_s`, nearly exponentially, which a linear
    /// interpolation of Ψ itself would overestimate by far.
    #[inline]
    pub fn lookup(&self, r: f64, mu_s: f64, out: &mut [f64; MAX_BINS]) {
        if self.empty {
            out[..self.count].fill(0.0);
            return;
        }
        let fu = u_of(mu_s) * (self.mu_s_size - 1) as f64;
        let fv = ((r - BOTTOM_RADIUS_M) / (TOP_RADIUS_M - BOTTOM_RADIUS_M))
            .clamp(0.0, 1.0)
            .sqrt()
            * (self.r_size - 1) as f64;
        let iu = (fu as usize).min(self.mu_s_size - 2);
        let iv = (fv as usize).min(self.r_size - 2);
        let (wu, wv) = ((fu - iu as f64) as f32, (fv - iv as f64) as f32);
        let at = |a: usize, b: usize| &self.data[b * self.mu_s_size + a];
        let (p00, p10, p01, p11) = (
            at(iu, iv),
            at(iu + 1, iv),
            at(iu, iv + 1),
            at(iu + 1, iv + 1),
        );
        for k in 0..self.count {
            let a = p00[k] + wu * (p10[k] - p00[k]);
            let b = p01[k] + wu * (p11[k] - p01[k]);
            out[k] = exp_neg_f32(a + wv * (b - a)) as f64;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mu_s_mapping_inverts() {
        for i in 0..=100 {
            let u = i as f64 / 100.0;
            assert!((u_of(mu_s_of(u)) - u).abs() < 1e-9, "{u}");
        }
    }

    #[test]
    fn series_counts_orders() {
        assert_eq!(order_series(0.5, 1), 0.0);
        assert_eq!(order_series(0.5, 2), 1.0);
        assert!((order_series(0.5, 3) - 1.5).abs() < 1e-12);
        assert!((order_series(0.5, 60) - 2.0).abs() < 1e-9);
    }
}

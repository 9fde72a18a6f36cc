//! Perceptual colour difference: CIEDE2000 ΔE₀₀ on colours given as linear sRGB.
//!
//! The formula is the one of CIE 142-2001 as written out, with its implementation
//! pitfalls settled, by G. Sharma, W. Wu and E. N. Dalal, "The CIEDE2000
//! Color-Difference Formula: Implementation Notes, Supplementary Test Data, and
//! Mathematical Observations", *Color Research and Application* 30(1), 21–30 (2005),
//! section "Implementation" steps 1–3, with the parametric factors k_L = k_C = k_H = 1. The tests
//! (`tests/models/delta_e.rs`) check the 34 pairs of that paper's Table 1 to 1e-4.
//!
//! Colours reach CIELAB through CIE XYZ: linear sRGB (Rec. 709 primaries, D65) →
//! XYZ with the matrix of IEC 61966-2-1:1999 → CIE 1976 L\*a\*b\* relative to the D65
//! white of the same matrix, `XYZ(1, 1, 1)`, so that sRGB white has L\* = 100 and
//! a\* = b\* = 0 exactly. ΔE₀₀ ≈ 1 is the customary just-noticeable difference.
//!
//! This module depends on nothing else in the crate.

/// Linear sRGB → CIE XYZ (Y of white = 1), IEC 61966-2-1:1999 §5.2, rows X, Y, Z.
pub const LINEAR_SRGB_TO_XYZ: [[f64; 3]; 3] = [
    [0.4124, 0.3576, 0.1805],
    [0.2126, 0.7152, 0.0722],
    [0.0193, 0.1192, 0.9505],
];

/// The D65 reference white of the CIELAB conversion: [`LINEAR_SRGB_TO_XYZ`] applied to
/// RGB (1, 1, 1), i.e. (0.9505, 1, 1.0890).
pub const D65_WHITE_XYZ: [f64; 3] = [
    LINEAR_SRGB_TO_XYZ[0][0] + LINEAR_SRGB_TO_XYZ[0][1] + LINEAR_SRGB_TO_XYZ[0][2],
    LINEAR_SRGB_TO_XYZ[1][0] + LINEAR_SRGB_TO_XYZ[1][1] + LINEAR_SRGB_TO_XYZ[1][2],
    LINEAR_SRGB_TO_XYZ[2][0] + LINEAR_SRGB_TO_XYZ[2][1] + LINEAR_SRGB_TO_XYZ[2][2],
];

/// Converts linear sRGB (unclamped; the sky pipeline's display values lie in [0, 1]) to
/// CIE XYZ with [`LINEAR_SRGB_TO_XYZ`].
pub fn linear_srgb_to_xyz(rgb: [f64; 3]) -> [f64; 3] {
    let m = &LINEAR_SRGB_TO_XYZ;
    std::array::from_fn(|r| m[r][0] * rgb[0] + m[r][1] * rgb[1] + m[r][2] * rgb[2])
}

/// CIE 1976 L\*a\*b\* of an XYZ colour relative to the white `white` (CIE 15:2004
/// §8.2.1): `L* = 116 f(Y/Yn) − 16`, `a* = 500 (f(X/Xn) − f(Y/Yn))`,
/// `b* = 200 (f(Y/Yn) − f(Z/Zn))` with `f(t) = ∛t` above (6/29)³ and the linear
/// segment `t / (3 (6/29)²) + 4/29` below it.
pub fn xyz_to_lab(xyz: [f64; 3], white: [f64; 3]) -> [f64; 3] {
    const DELTA: f64 = 6.0 / 29.0;
    let f = |t: f64| {
        if t > DELTA * DELTA * DELTA {
            t.cbrt()
        } else {
            t / (3.0 * DELTA * DELTA) + 4.0 / 29.0
        }
    };
    let (fx, fy, fz) = (
        f(xyz[0] / white[0]),
        f(xyz[1] / white[1]),
        f(xyz[2] / white[2]),
    );
    [116.0 * fy - 16.0, 500.0 * (fx - fy), 200.0 * (fy - fz)]
}

/// CIELAB (D65, [`D65_WHITE_XYZ`]) of a **linear** sRGB colour: linear sRGB → XYZ by
/// IEC 61966-2-1 → L\*a\*b\*. Pass display values (clamped to [0, 1]) for the colour a
/// screen shows; no transfer curve is involved because the input is already linear.
pub fn srgb_to_lab(linear_rgb: [f64; 3]) -> [f64; 3] {
    xyz_to_lab(linear_srgb_to_xyz(linear_rgb), D65_WHITE_XYZ)
}

/// `25⁷`, the constant of the chroma terms G and R_C (Sharma et al. 2005, steps 1 and 3).
const POW25_7: f64 = 6_103_515_625.0;

/// The CIEDE2000 colour difference ΔE₀₀ between two CIELAB colours `[L*, a*, b*]`,
/// k_L = k_C = k_H = 1, exactly as Sharma, Wu & Dalal (2005) write it out:
///
/// 1. `C*ᵢ = √(a*ᵢ² + b*ᵢ²)`, `G = ½ (1 − √(C̄*⁷ / (C̄*⁷ + 25⁷)))`, `a′ᵢ = (1 + G) a*ᵢ`,
///    `C′ᵢ = √(a′ᵢ² + b*ᵢ²)`, `h′ᵢ = atan2(b*ᵢ, a′ᵢ)` in [0°, 360°), 0 where
///    `a′ᵢ = b*ᵢ = 0`;
/// 2. `ΔL′ = L₂ − L₁`, `ΔC′ = C′₂ − C′₁`, `Δh′` the hue difference taken into
///    [−180°, 180°] (0 if either chroma is 0), `ΔH′ = 2 √(C′₁C′₂) sin(Δh′/2)`;
/// 3. means `L̄′`, `C̄′` and the hue mean `h̄′` with its 360° wrap (the plain
///    sum where a chroma is 0), then `T`, `Δθ`, `R_C`, `S_L`, `S_C`, `S_H`, `R_T` and
///    `ΔE₀₀ = √((ΔL′/S_L)² + (ΔC′/S_C)² + (ΔH′/S_H)² + R_T (ΔC′/S_C)(ΔH′/S_H))`.
///
/// Symmetric in its arguments; 0 for equal colours.
pub fn ciede2000(lab1: [f64; 3], lab2: [f64; 3]) -> f64 {
    let [l1, a1, b1] = lab1;
    let [l2, a2, b2] = lab2;

    // Step 1: C′ and h′.
    let c_mean_ab = 0.5 * (a1.hypot(b1) + a2.hypot(b2));
    let c7 = c_mean_ab.powi(7);
    let g = 0.5 * (1.0 - (c7 / (c7 + POW25_7)).sqrt());
    let (a1p, a2p) = ((1.0 + g) * a1, (1.0 + g) * a2);
    let (c1p, c2p) = (a1p.hypot(b1), a2p.hypot(b2));
    let hue = |b: f64, ap: f64| {
        if b == 0.0 && ap == 0.0 {
            0.0
        } else {
            let h = b.atan2(ap).to_degrees();
            if h < 0.0 {
                h + 360.0
            } else {
                h
            }
        }
    };
    let (h1p, h2p) = (hue(b1, a1p), hue(b2, a2p));

    // Step 2: ΔL′, ΔC′, ΔH′.
    let dl = l2 - l1;
    let dc = c2p - c1p;
    let chroma_product = c1p * c2p;
    let dh_deg = if chroma_product == 0.0 {
        0.0
    } else {
        let d = h2p - h1p;
        if d > 180.0 {
            d - 360.0
        } else if d < -180.0 {
            d + 360.0
        } else {
            d
        }
    };
    let dh = 2.0 * chroma_product.sqrt() * (0.5 * dh_deg).to_radians().sin();

    // Step 3: weighting functions and the total.
    let l_mean = 0.5 * (l1 + l2);
    let c_mean = 0.5 * (c1p + c2p);
    let h_mean = if chroma_product == 0.0 {
        h1p + h2p
    } else if (h1p - h2p).abs() <= 180.0 {
        0.5 * (h1p + h2p)
    } else if h1p + h2p < 360.0 {
        0.5 * (h1p + h2p + 360.0)
    } else {
        0.5 * (h1p + h2p - 360.0)
    };
    let cos_deg = |x: f64| x.to_radians().cos();
    let t = 1.0 - 0.17 * cos_deg(h_mean - 30.0)
        + 0.24 * cos_deg(2.0 * h_mean)
        + 0.32 * cos_deg(3.0 * h_mean + 6.0)
        - 0.20 * cos_deg(4.0 * h_mean - 63.0);
    let d_theta = 30.0 * (-((h_mean - 275.0) / 25.0).powi(2)).exp();
    let c_mean7 = c_mean.powi(7);
    let r_c = 2.0 * (c_mean7 / (c_mean7 + POW25_7)).sqrt();
    let l50 = (l_mean - 50.0).powi(2);
    let s_l = 1.0 + 0.015 * l50 / (20.0 + l50).sqrt();
    let s_c = 1.0 + 0.045 * c_mean;
    let s_h = 1.0 + 0.015 * c_mean * t;
    let r_t = -(2.0 * d_theta).to_radians().sin() * r_c;

    let (tl, tc, th) = (dl / s_l, dc / s_c, dh / s_h);
    (tl * tl + tc * tc + th * th + r_t * tc * th)
        .max(0.0)
        .sqrt()
}

/// ΔE₀₀ between two linear sRGB colours: [`ciede2000`] of their [`srgb_to_lab`].
pub fn delta_e00_linear_srgb(rgb1: [f64; 3], rgb2: [f64; 3]) -> f64 {
    ciede2000(srgb_to_lab(rgb1), srgb_to_lab(rgb2))
}

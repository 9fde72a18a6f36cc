//! The f32 Preetham kernel (src/sky/preetham/kernel.rs) against the f64 reference path
//! over the whole domain, and the table sRGB encoder against the exact curve.
//!
//! Stated bound: |Δ| ≤ 2e-6 absolute in clamped linear RGB (values in [0, 1]), and
//! ≤ 1e-5 relative to the colour's largest channel where that exceeds 1e-2. (Relative
//! to a single small channel is ill-conditioned: XYZ → RGB subtracts near-equal
//! terms, so 1e-7 in XYZ can be 1e-5 of a 0.02 blue channel.) The worst deviations found are
//! printed (`cargo test --release --test models fast_path -- --nocapture`).

use domegen::bake::{display_linear_rgb, Srgb8Encoder};
use domegen::colour::{linear_to_srgb8, Tonemap};
use domegen::frame::SkyAngles;
use domegen::sky::preetham::kernel::SkyKernelF32;
use domegen::sky::Preetham1999;
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed, TestRunner};
use std::f64::consts::{FRAC_PI_2, TAU};
use std::sync::Mutex;

const ABS_BOUND: f64 = 2e-6;
const REL_BOUND: f64 = 1e-5;

#[test]
fn f32_kernel_agrees_with_f64_over_the_whole_domain() {
    let cases = 4000;
    let seed = crate::common::proptest_seed(
        &format!("f32 vs f64: {cases} skies × 64 directions"),
        0xFA57_0F32,
    );
    let mut runner = TestRunner::new(Config {
        cases,
        rng_seed: RngSeed::Fixed(seed),
        failure_persistence: None,
        ..Config::default()
    });
    let worst = Mutex::new((0.0f64, 0.0f64, 0usize));
    let edge = |lo: f64, hi: f64| prop_oneof![1 => Just(lo), 1 => Just(hi), 6 => lo..=hi];
    let strategy = (
        edge(1.7, 10.0),
        edge(0.0, FRAC_PI_2),
        -TAU..=TAU,
        prop::collection::vec((edge(0.0, FRAC_PI_2), 0.0..TAU), 64),
    );
    runner
        .run(&strategy, |(t, sz, sa, views)| {
            let sky = Preetham1999::new(
                t,
                SkyAngles {
                    zenith: sz,
                    azimuth: sa,
                },
            )
            .unwrap();
            let kernel = SkyKernelF32::new(&sky, Tonemap::Seed);
            for (vz, va) in views {
                let row = kernel.row(vz);
                let table = kernel.azimuth_table([va]);
                let got = kernel.eval(&row, table[0]);
                let want = display_linear_rgb(
                    &sky,
                    Tonemap::Seed,
                    SkyAngles {
                        zenith: vz,
                        azimuth: va,
                    }
                    .direction(),
                );
                let mut w = worst.lock().unwrap();
                w.2 += 1;
                let magnitude = want.iter().copied().fold(0.0, f64::max);
                for k in 0..3 {
                    let d = (got[k] as f64 - want[k]).abs();
                    prop_assert!(got[k].is_finite() && (0.0..=1.0).contains(&got[k]));
                    prop_assert!(
                        d <= ABS_BOUND,
                        "T={t} sun=({sz},{sa}) view=({vz},{va}) ch {k}: f32 {} vs f64 {}",
                        got[k],
                        want[k]
                    );
                    w.0 = w.0.max(d);
                    if magnitude > 1e-2 {
                        let r = d / magnitude;
                        prop_assert!(
                            r <= REL_BOUND,
                            "relative {r:e} at T={t} sun=({sz},{sa}) view=({vz},{va})"
                        );
                        w.1 = w.1.max(r);
                    }
                }
            }
            Ok(())
        })
        .unwrap_or_else(|e| panic!("seed {seed}: {e}"));
    let (abs, rel, n) = *worst.lock().unwrap();
    eprintln!("f32 vs f64 over {n} directions: worst |Δ| = {abs:e}, worst relative = {rel:e}");
    assert_eq!(n, cases as usize * 64, "every direction was checked");
}

#[test]
fn table_srgb8_encoder_is_exact() {
    let enc = Srgb8Encoder::new();
    let mut n = 0u64;
    // Every f32 in [0, 1] with a stride, plus both sides of every code boundary.
    let one = 1.0f32.to_bits();
    let mut bits = 0u32;
    while bits <= one {
        let c = f32::from_bits(bits);
        assert_eq!(enc.encode(c), linear_to_srgb8(c as f64), "c = {c:e}");
        n += 1;
        bits += 97;
    }
    for k in 0..255u32 {
        let target = (k as f64 + 0.5) / 255.0;
        let lin = domegen::colour::srgb_to_linear(target) as f32;
        for b in lin.to_bits().saturating_sub(3)..=lin.to_bits() + 3 {
            let c = f32::from_bits(b);
            assert_eq!(
                enc.encode(c),
                linear_to_srgb8(c as f64),
                "boundary {k}: c = {c:e}"
            );
        }
    }
    assert_eq!(enc.encode(-1.0), 0);
    assert_eq!(enc.encode(2.0), 255);
    assert!(n > 10_000_000);
}

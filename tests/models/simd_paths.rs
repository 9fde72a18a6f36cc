//! Every instruction-set path of the f32 kernels ([`domegen::SimdPath`]) that this machine has,
//! against the f64 reference path, over the whole domain of each model; the paths it lacks
//! are printed as SKIPPED (`cargo test --release --test models simd_paths -- --nocapture`).
//!
//! Bounds are the ones each kernel states (and `tests/models/fast_path.rs`,
//! `tests/models/hosek_wilkie.rs` check on the default path):
//! - Preetham, display kernel and XYZ kernel + [`DisplayF32`], clamped linear RGB:
//!   |Δ| ≤ 2e-6, and ≤ 1e-5 of the largest channel where that exceeds 1e-2;
//! - Hosek–Wilkie XYZ: |Δ| ≤ 1e-6 of the magnitude of the terms eq. 9 sums.
//!
//! Rows of 70 directions: two full blocks of [`domegen::__internal::LANES`] (32) and a padded
//! remainder, so both code paths of each kernel run.

use domegen::bake::display_linear_rgb;
use domegen::colour::{DisplayF32, Tonemap};
use domegen::frame::SkyAngles;
use domegen::sky::hosek_wilkie::kernel::{column, HosekKernelF32};
use domegen::sky::hosek_wilkie::HosekWilkie2012;
use domegen::sky::preetham::kernel::SkyKernelF32;
use domegen::sky::Preetham1999;
use domegen::SimdPath;
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed, TestRunner};
use std::f64::consts::{FRAC_PI_2, PI, TAU};

/// Preetham: absolute bound in clamped linear RGB (the kernel's stated bound).
const ABS_BOUND: f64 = 2e-6;
/// Preetham: relative to the largest channel, where that exceeds 1e-2.
const REL_BOUND: f64 = 1e-5;
/// Hosek–Wilkie: relative to the magnitude of the summed terms.
const HOSEK_REL: f64 = 1e-6;

const COLUMNS: usize = 70;

fn edge(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    prop_oneof![1 => Just(lo), 1 => Just(hi), 6 => lo..=hi]
}

fn runner(cases: u32, seed: u64) -> TestRunner {
    TestRunner::new(Config {
        cases,
        rng_seed: RngSeed::Fixed(seed),
        failure_persistence: None,
        ..Config::default()
    })
}

fn paths() -> Vec<SimdPath> {
    let mut have = Vec::new();
    for &p in SimdPath::ALL {
        if p.is_available() {
            have.push(p);
        } else {
            eprintln!("SKIPPED simd path {}: this CPU lacks it", p.name());
        }
    }
    eprintln!(
        "testing simd paths {:?}; detected {}",
        have.iter().map(|p| p.name()).collect::<Vec<_>>(),
        domegen::simd_path()
    );
    have
}

fn check_rgb(got: [f32; 3], want: [f64; 3], at: &str) -> Result<f64, TestCaseError> {
    let magnitude = want.iter().copied().fold(0.0, f64::max);
    let mut worst = 0.0f64;
    for k in 0..3 {
        let d = (got[k] as f64 - want[k]).abs();
        prop_assert!(got[k].is_finite(), "{at}: channel {k} not finite");
        prop_assert!(
            d <= ABS_BOUND,
            "{at} ch {k}: f32 {} vs f64 {}",
            got[k],
            want[k]
        );
        if magnitude > 1e-2 {
            prop_assert!(
                d / magnitude <= REL_BOUND,
                "{at} ch {k}: relative {:e}",
                d / magnitude
            );
        }
        worst = worst.max(d);
    }
    Ok(worst)
}

#[test]
fn preetham_paths_agree_with_f64() {
    for path in paths() {
        let worst = std::cell::Cell::new(0.0f64);
        let strategy = (
            edge(1.7, 10.0),
            edge(0.0, FRAC_PI_2),
            -TAU..=TAU,
            edge(0.0, FRAC_PI_2),
            prop::collection::vec(0.0..TAU, COLUMNS),
            prop_oneof![
                Just(Tonemap::Seed),
                Just(Tonemap::Reinhard),
                Just(Tonemap::AcesFilmic)
            ],
        );
        runner(
            3000,
            crate::common::proptest_seed(&format!("preetham on {}", path.name()), 0x51AD_0001),
        )
        .run(&strategy, |(t, sz, sa, vz, azimuths, tonemap)| {
            let sun = SkyAngles {
                zenith: sz,
                azimuth: sa,
            };
            let sky = Preetham1999::new(t, sun).unwrap();
            let display = SkyKernelF32::new(&sky, tonemap);
            let xyz = SkyKernelF32::new(&sky, Tonemap::None);
            let table = display.azimuth_table(azimuths.iter().copied());
            let mut a = vec![[0.0f32; 3]; COLUMNS];
            let mut b = vec![[0.0f32; 3]; COLUMNS];
            display.eval_row_on(path, &display.row(vz), &table, &mut a);
            xyz.eval_row_xyz_on(path, &xyz.row(vz), &table, &mut b);
            DisplayF32::new(tonemap).apply_on(path, &mut b);
            for (j, &va) in azimuths.iter().enumerate() {
                let view = SkyAngles {
                    zenith: vz,
                    azimuth: va,
                }
                .direction();
                let want = display_linear_rgb(&sky, tonemap, view);
                let at = format!(
                    "{} T={t} sun=({sz},{sa}) view=({vz},{va}) {tonemap:?}",
                    path.name()
                );
                worst.set(
                    worst
                        .get()
                        .max(check_rgb(a[j], want, &format!("{at} display kernel"))?),
                );
                worst.set(worst.get().max(check_rgb(
                    b[j],
                    want,
                    &format!("{at} xyz + DisplayF32"),
                )?));
            }
            Ok(())
        })
        .unwrap_or_else(|e| panic!("{}: {e}", path.name()));
        eprintln!(
            "preetham, path {}: worst |Δ| = {:e}",
            path.name(),
            worst.get()
        );
    }
}

/// The magnitude of the terms eq. 9 sums for channel `c` (as in `tests/models/hosek_wilkie.rs`).
fn term_scale(sky: &HosekWilkie2012, c: usize, view: [f64; 3]) -> f64 {
    let d = sky.distributions()[c];
    let ct = view[1].max(0.0);
    let sun = sky.sun().direction();
    let cg = (0..3)
        .map(|i| view[i] * sun[i])
        .sum::<f64>()
        .clamp(-1.0, 1.0);
    let terms = d.c.abs()
        + d.d.abs()
        + (d.f * cg * cg).abs()
        + (d.g * d.chi(cg)).abs()
        + (d.i * ct.sqrt()).abs();
    sky.radiance_kcd()[c] * d.gradation(ct).abs() * terms
}

#[test]
fn hosek_wilkie_paths_agree_with_f64() {
    for path in paths() {
        let worst = std::cell::Cell::new(0.0f64);
        let strategy = (
            edge(1.0, 10.0),
            edge(0.0, 1.0),
            edge(0.0, FRAC_PI_2),
            -TAU..=TAU,
            edge(0.0, PI),
            prop::collection::vec(0.0..TAU, COLUMNS),
        );
        runner(
            2000,
            crate::common::proptest_seed(&format!("hosek_wilkie on {}", path.name()), 0x51AD_0002),
        )
            .run(&strategy, |(t, albedo, sz, sa, vz, mut azimuths)| {
                let sun = SkyAngles { zenith: sz, azimuth: sa };
                let sky = HosekWilkie2012::new(t, albedo, sun).unwrap();
                // Near the sun's azimuth as well, where γ → 0 on the sun's row.
                azimuths[0] = sa;
                azimuths[1] = sa + 1e-3;
                let kernel = HosekKernelF32::new(sky.distributions(), sky.radiance_kcd(), sky.sun());
                let columns: Vec<f32> = azimuths.iter().map(|&a| column(a, sky.sun().azimuth)).collect();
                let mut out = vec![[0.0f32; 3]; COLUMNS];
                kernel.eval_row_on(path, &kernel.row(vz), &columns, &mut out);
                for (j, &va) in azimuths.iter().enumerate() {
                    let view = SkyAngles { zenith: vz, azimuth: va }.direction();
                    let want = sky.xyz(view);
                    for k in 0..3 {
                        let got = out[j][k] as f64;
                        let rel = (got - want[k]).abs() / term_scale(&sky, k, view);
                        prop_assert!(got.is_finite() && got >= 0.0);
                        prop_assert!(
                            rel <= HOSEK_REL,
                            "{} T={t} ρ={albedo} sun=({sz},{sa}) view=({vz},{va}) ch {k}: f32 {got:e} vs f64 {:e} (rel {rel:e})",
                            path.name(),
                            want[k]
                        );
                        worst.set(worst.get().max(rel));
                    }
                }
                Ok(())
            })
            .unwrap_or_else(|e| panic!("{}: {e}", path.name()));
        eprintln!(
            "hosek-wilkie, path {}: worst relative to the terms = {:e}",
            path.name(),
            worst.get()
        );
    }
}

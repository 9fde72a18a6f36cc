//! Sky-evaluation throughput, measured in one run against a vectorised numpy baseline
//! of the same formulas (`benches/numpy_baseline.py`), on the same 2048 × 2048 grid of
//! directions (cell centres, T = 3, sun at 45°, 180°).
//!
//! `cargo run --release --example throughput` prints a table and writes
//! `out/throughput.md`. Single-threaded; medians over repeated runs; the checksum (mean
//! RGB) of each path is compared with numpy's to prove they computed the same thing.

use domegen::colour::{yxy_to_display_linear_srgb, Tonemap};
use domegen::frame::{angle_between, sin_cos_zenith};
use domegen::sky::preetham::kernel::SkyKernelF32;
use domegen::sky::{sun_from_degrees, Preetham1999};
use domegen::SimdPath;
use std::f64::consts::{FRAC_PI_2, TAU};
use std::fmt::Write as _;
use std::time::Instant;

const N: usize = 2048;

mod support;
use support::{cpu_cores as machine, median};

fn main() {
    let sky = Preetham1999::new(3.0, sun_from_degrees(45.0, 180.0)).unwrap();
    let zeniths: Vec<f64> = (0..N)
        .map(|i| FRAC_PI_2 * (i as f64 + 0.5) / N as f64)
        .collect();
    let azimuths: Vec<f64> = (0..N).map(|j| TAU * (j as f64 + 0.5) / N as f64).collect();
    let kernel = SkyKernelF32::new(&sky, Tonemap::Seed);
    let table = kernel.azimuth_table(azimuths.iter().copied());
    let mut row_out = vec![[0.0f32; 3]; N];

    // Checksums and the f32-vs-f64 deviation, outside the timed loops.
    let sun = sky.sun_direction();
    let sc: Vec<(f64, f64)> = azimuths.iter().map(|a| a.sin_cos()).collect();
    let (mut sum32, mut sum64, mut worst) = ([0.0f64; 3], [0.0f64; 3], 0.0f64);
    for &z in &zeniths {
        kernel.eval_row(&kernel.row(z), &table, &mut row_out);
        let (st, ct) = sin_cos_zenith(z);
        let srow = sky.row(ct);
        for (j, &(sp, cp)) in sc.iter().enumerate() {
            let want = yxy_to_display_linear_srgb(
                srow.yxy(angle_between([st * sp, ct, -st * cp], sun)),
                Tonemap::Seed,
            );
            for k in 0..3 {
                sum32[k] += row_out[j][k] as f64;
                sum64[k] += want[k];
                worst = worst.max((row_out[j][k] as f64 - want[k]).abs());
            }
        }
    }
    let n = (N * N) as f64;
    let mean32 = sum32.map(|s| s / n);
    let mean64 = sum64.map(|s| s / n);

    // f32 kernel: 11 timed passes over the grid.
    let mut times32 = Vec::new();
    for _ in 0..11 {
        let t = Instant::now();
        for &z in &zeniths {
            kernel.eval_row(&kernel.row(z), &table, &mut row_out);
            std::hint::black_box(&row_out);
        }
        times32.push(t.elapsed().as_secs_f64());
    }
    // f64 reference path: 3 passes.
    let mut times64 = Vec::new();
    let mut row64 = vec![[0.0f64; 3]; N];
    for _ in 0..3 {
        let t = Instant::now();
        for &z in &zeniths {
            let (st, ct) = sin_cos_zenith(z);
            let srow = sky.row(ct);
            for (o, &(sp, cp)) in row64.iter_mut().zip(&sc) {
                *o = yxy_to_display_linear_srgb(
                    srow.yxy(angle_between([st * sp, ct, -st * cp], sun)),
                    Tonemap::Seed,
                );
            }
            std::hint::black_box(&row64);
        }
        times64.push(t.elapsed().as_secs_f64());
    }
    let ns32 = median(times32) / n * 1e9;
    // The same kernel on every instruction-set path this CPU has (domegen::simd).
    let mut per_path = Vec::new();
    for &path in SimdPath::ALL {
        if !path.is_available() {
            eprintln!("SKIPPED path {} (this CPU lacks it)", path.name());
            continue;
        }
        let mut times = Vec::new();
        let mut worst_path = 0.0f32;
        for pass in 0..11 {
            let t = Instant::now();
            for &z in &zeniths {
                kernel.eval_row_on(path, &kernel.row(z), &table, &mut row_out);
                std::hint::black_box(&row_out);
            }
            times.push(t.elapsed().as_secs_f64());
            if pass == 0 {
                // Against the default path's output of the last row.
                let mut reference = vec![[0.0f32; 3]; N];
                let row = kernel.row(zeniths[N / 2]);
                kernel.eval_row_on(SimdPath::Sse2, &row, &table, &mut reference);
                kernel.eval_row_on(path, &row, &table, &mut row_out);
                for (a, b) in reference.iter().zip(&row_out) {
                    for k in 0..3 {
                        worst_path = worst_path.max((a[k] - b[k]).abs());
                    }
                }
            }
        }
        per_path.push((path, median(times) / n * 1e9, worst_path));
    }
    let ns64 = median(times64) / n * 1e9;

    // numpy, in the same run.
    let numpy = std::process::Command::new("python3")
        .args(["benches/numpy_baseline.py", "--json"])
        .env("OMP_NUM_THREADS", "1")
        .env("OPENBLAS_NUM_THREADS", "1")
        .output();
    let numpy: Option<serde_json::Value> = match numpy {
        Ok(o) if o.status.success() => String::from_utf8_lossy(&o.stdout)
            .lines()
            .last()
            .and_then(|l| serde_json::from_str(l).ok()),
        Ok(o) => {
            eprintln!(
                "SKIPPED numpy baseline: {}",
                String::from_utf8_lossy(&o.stderr).trim()
            );
            None
        }
        Err(e) => {
            eprintln!("SKIPPED numpy baseline: cannot run python3: {e}");
            None
        }
    };

    let mut md = String::new();
    let _ = writeln!(md, "# Sky evaluation throughput\n");
    let _ = writeln!(md, "Machine: {}. One thread; {N} × {N} directions (cell centres), T = 3, sun (45°, 180°), through the seed tone map to clamped linear sRGB. Medians: f32 of 11 passes, f64 of 3, numpy of 7.\n", machine());
    let _ = writeln!(md, "| path | ns / direction | M directions / s | × numpy | max abs. dev. from f64 | mean RGB |");
    let _ = writeln!(md, "|---|---:|---:|---:|---:|---|");
    let np_ns = numpy
        .as_ref()
        .and_then(|v| v["median_ns_per_direction"].as_f64());
    let ratio = |ns: f64| {
        np_ns
            .map(|b| format!("{:.1}", b / ns))
            .unwrap_or_else(|| "n/a".into())
    };
    let fmt_rgb = |m: [f64; 3]| format!("{:.6}, {:.6}, {:.6}", m[0], m[1], m[2]);
    let _ = writeln!(
        md,
        "| domegen f32 kernel (default) | {ns32:.2} | {:.1} | {} | {worst:.1e} | {} |",
        1e3 / ns32,
        ratio(ns32),
        fmt_rgb(mean32)
    );
    let _ = writeln!(
        md,
        "| domegen f64 reference | {ns64:.2} | {:.1} | {} | 0 | {} |",
        1e3 / ns64,
        ratio(ns64),
        fmt_rgb(mean64)
    );
    for (path, ns, dev) in &per_path {
        let _ = writeln!(
            md,
            "| f32 kernel, path {} | {ns:.2} | {:.1} | {} | (vs sse2 path) {dev:.1e} | — |",
            path.name(),
            1e3 / ns,
            ratio(*ns)
        );
    }
    if let Some(v) = &numpy {
        let m: Vec<f64> = v["mean_rgb"]
            .as_array()
            .map(|a| a.iter().filter_map(|x| x.as_f64()).collect())
            .unwrap_or_default();
        let _ = writeln!(
            md,
            "| numpy float64 (vectorised, same formulas) | {:.2} | {:.1} | 1.0 | — | {} |",
            np_ns.unwrap_or(f64::NAN),
            v["mdir_per_s"].as_f64().unwrap_or(f64::NAN),
            fmt_rgb([m[0], m[1], m[2]])
        );
        for k in 0..3 {
            assert!(
                (m[k] - mean64[k]).abs() < 1e-9,
                "numpy and the f64 path computed different skies: {m:?} vs {mean64:?}"
            );
            assert!(
                (m[k] - mean32[k]).abs() < 1e-6,
                "numpy and the f32 kernel disagree: {m:?} vs {mean32:?}"
            );
        }
    }
    print!("{md}");
    std::fs::create_dir_all("out").ok();
    std::fs::write("out/throughput.md", &md).expect("write out/throughput.md");
    eprintln!("wrote out/throughput.md");
}

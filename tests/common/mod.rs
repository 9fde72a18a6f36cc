//! Shared test support: one tolerance module and the independent reference data.
#![allow(dead_code)]

/// Relative tolerance for comparing two f64 evaluations of the same formulas
/// (different operation order): a few ulps times the condition of the formula.
pub const F64_REL: f64 = 1e-12;

/// Asserts `|got − want| ≤ tol · max(1, |want|)` and prints both values.
#[macro_export]
macro_rules! assert_close {
    ($got:expr, $want:expr, $tol:expr, $($ctx:tt)+) => {{
        let (got, want, tol): (f64, f64, f64) = ($got as f64, $want as f64, $tol as f64);
        let err = (got - want).abs();
        let bound = tol * want.abs().max(1.0);
        assert!(
            err <= bound,
            "{}: got {got:e}, want {want:e} (|Δ| = {err:e} > {bound:e})",
            format!($($ctx)+)
        );
    }};
}

/// One case of `tests/data/preetham_reference.json`, made by an independent Python
/// implementation (`tests/reference/preetham_reference.py`) from docs/CONVENTIONS.md.
#[derive(Debug, serde::Deserialize)]
#[allow(non_snake_case)]
pub struct ReferenceCase {
    pub turbidity: f64,
    pub sun_zenith_deg: f64,
    pub sun_azimuth_deg: f64,
    pub view_zenith_deg: f64,
    pub view_azimuth_deg: f64,
    pub sun_dir: [f64; 3],
    pub view_dir: [f64; 3],
    pub gamma_rad: f64,
    pub zenith_Y_kcd: f64,
    pub zenith_x: f64,
    pub zenith_y: f64,
    pub perez_Y: f64,
    pub perez_x: f64,
    pub perez_y: f64,
    pub Y_kcd: f64,
    pub x: f64,
    pub y: f64,
    pub Y_tonemapped: f64,
    pub X: f64,
    pub Z: f64,
    pub rgb_linear_unclamped: [f64; 3],
    pub rgb_linear: [f64; 3],
    pub srgb8: [u8; 3],
}

#[derive(Debug, serde::Deserialize)]
struct ReferenceFile {
    cases: Vec<ReferenceCase>,
}

/// All reference cases.
pub fn reference_cases() -> Vec<ReferenceCase> {
    let text = include_str!("../data/preetham_reference.json");
    let file: ReferenceFile = serde_json::from_str(text).expect("reference JSON parses");
    assert!(file.cases.len() >= 40, "reference file lost cases");
    file.cases
}

/// Runs the `domegen` binary built for these tests in `dir` with `args`.
pub fn domegen(args: &[&str], dir: &std::path::Path) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_domegen"))
        .args(args)
        .current_dir(dir)
        .stdin(std::process::Stdio::null())
        .output()
        .expect("run domegen")
}

/// [`domegen`], asserting that it succeeded (the error is printed otherwise).
pub fn domegen_ok(args: &[&str], dir: &std::path::Path) -> std::process::Output {
    let out = domegen(args, dir);
    assert!(
        out.status.success(),
        "domegen {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// The colour a renderer shows along unit `d`, over candidate triangles given as (corner
/// directions, corner colours): barycentric weights by Möller–Trumbore (written out here,
/// independent of the library) for rays from the origin; of the triangles the ray
/// crosses, the one whose smallest weight is largest (which absorbs rounding on shared
/// edges), its weights clamped at 0 and renormalised. Returns that smallest weight
/// (−∞ when no triangle is crossed) and the colour.
pub fn shown_by_ray(
    d: [f64; 3],
    candidates: impl IntoIterator<Item = ([[f64; 3]; 3], [[f64; 3]; 3])>,
) -> (f64, [f64; 3]) {
    let sub = |a: [f64; 3], b: [f64; 3]| [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    let cross = |a: [f64; 3], b: [f64; 3]| {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    };
    let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let mut best = (f64::NEG_INFINITY, [0.0; 3]);
    for (p, colours) in candidates {
        let (e1, e2) = (sub(p[1], p[0]), sub(p[2], p[0]));
        let h = cross(d, e2);
        let det = dot(e1, h);
        if det.abs() < 1e-300 {
            continue;
        }
        let s = [-p[0][0], -p[0][1], -p[0][2]];
        let u = dot(s, h) / det;
        let q = cross(s, e1);
        let v = dot(d, q) / det;
        if dot(e2, q) / det <= 0.0 {
            continue;
        }
        let w = [1.0 - u - v, u, v];
        let score = w[0].min(w[1]).min(w[2]);
        if score > best.0 {
            let w = w.map(|x| x.max(0.0));
            let sum: f64 = w.iter().sum();
            best = (
                score,
                [0, 1, 2].map(|ch| (0..3).map(|k| w[k] * colours[k][ch]).sum::<f64>() / sum),
            );
        }
    }
    best
}

/// Runs the `domegen` binary with a deadline: a run still going after `limit` is killed
/// and fails the test (a refusal takes milliseconds; a regression must not hang the
/// suite).
pub fn run_within(
    args: &[&str],
    dir: &std::path::Path,
    limit: std::time::Duration,
) -> std::process::Output {
    let mut child = spawn_domegen(args, dir);
    let t0 = std::time::Instant::now();
    while child.try_wait().unwrap().is_none() {
        if t0.elapsed() > limit {
            child.kill().ok();
            child.wait().ok();
            panic!("domegen {args:?} still ran after {limit:?}");
        }
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    child.wait_with_output().unwrap()
}

/// Starts the `domegen` binary in `dir` with its output piped.
pub fn spawn_domegen(args: &[&str], dir: &std::path::Path) -> std::process::Child {
    std::process::Command::new(env!("CARGO_BIN_EXE_domegen"))
        .args(args)
        .current_dir(dir)
        .stdin(std::process::Stdio::null())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap()
}

/// Whether the tests run as root (device nodes, tmpfs mounts).
pub fn is_root() -> bool {
    std::process::Command::new("id")
        .arg("-u")
        .output()
        .map(|o| String::from_utf8_lossy(&o.stdout).trim() == "0")
        .unwrap_or(false)
}

/// A sequence folder's `manifest.json`, parsed.
pub fn manifest(dir: &std::path::Path) -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(dir.join("manifest.json")).unwrap()).unwrap()
}

/// The names in `dir` that start with `frame-`, sorted.
pub fn frame_files(dir: &std::path::Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with("frame-"))
        .collect();
    v.sort();
    v
}

//! `timelapse --animate`: the whole sequence in one `.glb`, read here by a small GLB
//! reader of its own (JSON chunk, BIN chunk, accessors decoded per glTF 2.0 §3.6.2 and
//! §3.11 "normalized"), independent of domegen's and the `gltf` crate's readers, and
//! held against the frame folder written by the same run.

use crate::common::{domegen, domegen_ok as ok};
use serde_json::Value;
use std::path::Path;

/// One snorm16 code (glTF decodes c / 32767), the bound for normalized displacements.
const SNORM16_CODE: f32 = 1.0 / 32_767.0;
/// Float displacements: base + delta in f32 against the frame's f32 colour.
const FLOAT_TOLERANCE: f32 = 1e-6;

fn refused(args: &[&str], dir: &Path) -> String {
    let out = domegen(args, dir);
    assert_eq!(
        out.status.code(),
        Some(2),
        "{args:?} should be a usage error"
    );
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// Golden, Colorado (the SPA paper's site), a day in October (the time-lapse tests' site).
fn golden(extra: &[&str]) -> Vec<String> {
    let site =
        crate::timelapse::GOLDEN
            .iter()
            .chain(&["-07:00", "--segments", "32", "--no-progress"]);
    site.chain(extra).map(|s| s.to_string()).collect()
}

/// Longyearbyen, Svalbard (78.22° N) at the June solstice: the sun never sets.
fn polar(date: &str, extra: &[&str]) -> Vec<String> {
    let mut v: Vec<String> = [
        "timelapse",
        "--lat",
        "78.22",
        "--lon",
        "15.65",
        "--date",
        date,
        "--utc-offset",
        "+02:00",
        "--segments",
        "16",
        "--no-progress",
    ]
    .map(String::from)
    .to_vec();
    v.extend(extra.iter().map(|s| s.to_string()));
    v
}

fn strs(v: &[String]) -> Vec<&str> {
    v.iter().map(String::as_str).collect()
}

/// Decodes one component from its little-endian bytes.
type Decoder = Box<dyn Fn(&[u8]) -> f32>;

/// A GLB read by hand.
struct Glb {
    json: Value,
    bin: Vec<u8>,
}

impl Glb {
    fn read(path: &Path) -> Self {
        let b = std::fs::read(path).unwrap();
        assert_eq!(&b[0..4], b"glTF", "{}", path.display());
        let u32_at = |i: usize| u32::from_le_bytes(b[i..i + 4].try_into().unwrap()) as usize;
        let json_len = u32_at(12);
        assert_eq!(&b[16..20], b"JSON");
        let json = serde_json::from_slice(&b[20..20 + json_len]).unwrap();
        let at = 20 + json_len;
        let bin_len = u32_at(at);
        assert_eq!(&b[at + 4..at + 8], b"BIN\0");
        Self {
            json,
            bin: b[at + 8..at + 8 + bin_len].to_vec(),
        }
    }

    /// Accessor `i` as decoded floats, `components` per element.
    fn floats(&self, i: u64) -> (Vec<f32>, usize) {
        let a = &self.json["accessors"][i as usize];
        let comps = match a["type"].as_str().unwrap() {
            "SCALAR" => 1,
            "VEC2" => 2,
            "VEC3" => 3,
            "VEC4" => 4,
            t => panic!("accessor type {t}"),
        };
        let count = a["count"].as_u64().unwrap() as usize;
        if a.get("bufferView").is_none() {
            assert!(a.get("sparse").is_none());
            return (vec![0.0; count * comps], comps); // glTF 2.0 §3.6.2.1: all zeros
        }
        let normalized = a["normalized"].as_bool().unwrap_or(false);
        let (size, decode): (usize, Decoder) = match a["componentType"].as_u64().unwrap() {
            5126 => (4, Box::new(|s| f32::from_le_bytes(s.try_into().unwrap()))),
            5122 if normalized => (
                2,
                Box::new(|s| {
                    (i16::from_le_bytes(s.try_into().unwrap()) as f32 / 32767.0).max(-1.0)
                }),
            ),
            5123 if normalized => (
                2,
                Box::new(|s| u16::from_le_bytes(s.try_into().unwrap()) as f32 / 65535.0),
            ),
            5121 if normalized => (1, Box::new(|s| s[0] as f32 / 255.0)),
            c => panic!("component type {c} (normalized {normalized})"),
        };
        let view = &self.json["bufferViews"][a["bufferView"].as_u64().unwrap() as usize];
        let start = view["byteOffset"].as_u64().unwrap_or(0) as usize
            + a["byteOffset"].as_u64().unwrap_or(0) as usize;
        let stride = view["byteStride"]
            .as_u64()
            .map_or(size * comps, |s| s as usize);
        let mut out = Vec::with_capacity(count * comps);
        for e in 0..count {
            for c in 0..comps {
                let o = start + e * stride + c * size;
                out.push(decode(&self.bin[o..o + size]));
            }
        }
        (out, comps)
    }

    fn primitive(&self) -> &Value {
        &self.json["meshes"][0]["primitives"][0]
    }

    fn colours(&self) -> Vec<f32> {
        self.floats(self.primitive()["attributes"]["COLOR_0"].as_u64().unwrap())
            .0
    }

    fn targets(&self) -> Vec<Vec<f32>> {
        self.primitive()["targets"]
            .as_array()
            .map(|t| {
                for target in t {
                    let (p, _) = self.floats(target["POSITION"].as_u64().expect("POSITION"));
                    assert!(p.iter().all(|&v| v == 0.0), "zero POSITION displacements");
                }
                t.iter()
                    .map(|t| self.floats(t["COLOR_0"].as_u64().unwrap()).0)
                    .collect()
            })
            .unwrap_or_default()
    }

    fn extras(&self) -> &Value {
        &self.json["meshes"][0]["extras"]
    }

    /// The animation's channel on `path`: (input times, output values).
    fn channel(&self, path: &str) -> (Vec<f32>, Vec<f32>) {
        let anim = &self.json["animations"][0];
        let ch = anim["channels"]
            .as_array()
            .unwrap()
            .iter()
            .find(|c| c["target"]["path"] == path)
            .unwrap_or_else(|| panic!("no {path} channel"));
        let s = &anim["samplers"][ch["sampler"].as_u64().unwrap() as usize];
        assert_eq!(s["interpolation"], "LINEAR");
        (
            self.floats(s["input"].as_u64().unwrap()).0,
            self.floats(s["output"].as_u64().unwrap()).0,
        )
    }

    /// The `KHR_animation_pointer` channel on `pointer`: its output values.
    fn pointer(&self, pointer: &str) -> Vec<f32> {
        let anim = &self.json["animations"][0];
        let ch = anim["channels"]
            .as_array()
            .unwrap()
            .iter()
            .find(|c| c["target"]["extensions"]["KHR_animation_pointer"]["pointer"] == pointer)
            .unwrap_or_else(|| panic!("no channel on {pointer}"));
        let s = &anim["samplers"][ch["sampler"].as_u64().unwrap() as usize];
        self.floats(s["output"].as_u64().unwrap()).0
    }

    /// The file's light: (intensity, colour).
    fn light(&self) -> (f32, Vec<f32>) {
        let l = &self.json["extensions"]["KHR_lights_punctual"]["lights"][0];
        let colour = l["color"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap() as f32)
            .collect();
        (l["intensity"].as_f64().unwrap() as f32, colour)
    }

    fn sun_rotation(&self) -> [f32; 4] {
        let node = self.json["nodes"]
            .as_array()
            .unwrap()
            .iter()
            .find(|n| n["name"] == "sun")
            .expect("a sun node");
        let r: Vec<f32> = node["rotation"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap() as f32)
            .collect();
        r.try_into().unwrap()
    }
}

fn keyframes(glb: &Glb) -> Vec<Value> {
    glb.extras()["animation"]["keyframes"]
        .as_array()
        .unwrap()
        .clone()
}

fn utc_seconds(text: &str) -> f64 {
    let t = chrono::DateTime::parse_from_rfc3339(text).unwrap();
    t.timestamp() as f64 + t.timestamp_subsec_nanos() as f64 * 1e-9
}

/// Each keyframe's colours, base + its displacement, against the frame file the same
/// run wrote; the keyframes are the manifest's written frames, in order.
fn check_against_frames(dir: &Path, anim: &str, tolerance: f32) -> usize {
    let glb = Glb::read(&dir.join(anim));
    let manifest: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("frames/manifest.json")).unwrap())
            .unwrap();
    let written: Vec<&Value> = manifest["frames"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|f| f["status"] == "written")
        .collect();
    let keys = keyframes(&glb);
    assert_eq!(
        keys.len(),
        written.len(),
        "keyframes are the written frames"
    );
    let base = glb.colours();
    let targets = glb.targets();
    assert_eq!(
        targets.len(),
        keys.len() - 1,
        "one morph target per further keyframe"
    );
    for (k, (key, frame)) in keys.iter().zip(&written).enumerate() {
        assert_eq!(key["time_utc"], frame["time_utc"]);
        let file = Glb::read(&dir.join("frames").join(frame["file"].as_str().unwrap()));
        let want = file.colours();
        assert_eq!(want.len(), base.len());
        let mut worst = 0.0f32;
        for (v, w) in want.iter().enumerate() {
            let got = base[v] + if k == 0 { 0.0 } else { targets[k - 1][v] };
            worst = worst.max((got - w).abs());
        }
        assert!(
            worst <= tolerance,
            "keyframe {k} ({}): base + delta differs from the frame's COLOR_0 by {worst:e} > {tolerance:e}",
            frame["file"]
        );
        if k == 0 {
            assert_eq!(base, want, "the base is the first keyframe exactly");
        }
        let frame_sun = file.sun_rotation();
        let (_, rotations) = glb.channel("rotation");
        assert_eq!(
            &rotations[4 * k..4 * k + 4],
            &frame_sun[..],
            "keyframe {k}: the sun's rotation is the frame's"
        );
        let (lux, colour) = file.light();
        let intensities = glb.pointer("/extensions/KHR_lights_punctual/lights/0/intensity");
        let colours = glb.pointer("/extensions/KHR_lights_punctual/lights/0/color");
        assert_eq!(
            intensities[k], lux,
            "keyframe {k}: the light's intensity is the frame's"
        );
        assert_eq!(
            &colours[3 * k..3 * k + 3],
            &colour[..],
            "keyframe {k}: the light's colour"
        );
    }
    keys.len()
}

#[test]
fn keyframes_reproduce_the_frame_folder_float_and_snorm16() {
    let dir = tempfile::tempdir().unwrap();
    for (encoding, tolerance) in [("float", FLOAT_TOLERANCE), ("snorm16", SNORM16_CODE)] {
        let name = format!("day-{encoding}.glb");
        let args = golden(&[
            "--start",
            "06:00",
            "--end",
            "19:00",
            "--step",
            "30m",
            "--sun-light",
            "--out-dir",
            "frames",
            "--overwrite",
            "--animate",
            &name,
            "--animate-encoding",
            encoding,
        ]);
        ok(&strs(&args), dir.path());
        let n = check_against_frames(dir.path(), &name, tolerance);
        assert!(n >= 20, "{n} keyframes between sunrise and sunset");
    }
    // The same in 8-bit COLOR_0: within one code of the frame's stored 1/255 steps.
    let args = golden(&[
        "--start",
        "06:00",
        "--end",
        "19:00",
        "--step",
        "1h",
        "--sun-light",
        "--color-format",
        "unorm8",
        "--out-dir",
        "frames",
        "--overwrite",
        "--animate",
        "day8.glb",
    ]);
    ok(&strs(&args), dir.path());
    check_against_frames(dir.path(), "day8.glb", SNORM16_CODE);
}

/// Sampler times are rate × (UTC − UTC₀) / 3600 from the keyframes' own times (parsed
/// here), strictly increasing, across midnight; the weights are keyframes × targets
/// values with the unit vector of target k − 1 at keyframe k; no gaps in a polar day.
#[test]
fn time_axis_maps_to_local_time_across_midnight() {
    let dir = tempfile::tempdir().unwrap();
    let args = polar(
        "2024-06-21",
        &[
            "--start",
            "18:00",
            "--end",
            "06:00",
            "--step",
            "1h",
            "--animate-rate",
            "2.5",
            "--animate",
            "night.glb",
        ],
    );
    ok(&strs(&args), dir.path());
    assert!(
        !dir.path().join("out").exists(),
        "--animate alone writes no frame folder"
    );
    let glb = Glb::read(&dir.path().join("night.glb"));
    let keys = keyframes(&glb);
    assert_eq!(keys.len(), 13, "18:00 to 06:00 hourly, the sun always up");
    assert_eq!(glb.extras()["animation"]["gaps"], serde_json::json!([]));
    let (times, weights) = glb.channel("weights");
    let t0 = utc_seconds(keys[0]["time_utc"].as_str().unwrap());
    for (k, key) in keys.iter().enumerate() {
        let want = 2.5 * (utc_seconds(key["time_utc"].as_str().unwrap()) - t0) / 3600.0;
        assert!(
            (times[k] as f64 - want).abs() <= 1e-6 * want.max(1.0),
            "keyframe {k}: time {} s, want {want} s",
            times[k]
        );
        assert_eq!(key["time_s"].as_f64().unwrap() as f32, times[k]);
    }
    assert!(times.windows(2).all(|w| w[0] < w[1]), "strictly increasing");
    assert_eq!(keys[0]["time_local"], "2024-06-21T18:00:00+02:00");
    assert_eq!(keys[12]["time_local"], "2024-06-22T06:00:00+02:00");
    let targets = keys.len() - 1;
    assert_eq!(weights.len(), keys.len() * targets);
    for k in 0..keys.len() {
        for t in 0..targets {
            let want = if k >= 1 && t == k - 1 { 1.0 } else { 0.0 };
            assert_eq!(
                weights[k * targets + t],
                want,
                "weight of target {t} at keyframe {k}"
            );
        }
    }
    let anim = &glb.json["animations"][0];
    assert_eq!(anim["name"], "day");
    assert_eq!(
        glb.json["meshes"][0]["weights"],
        serde_json::json!(vec![0.0; targets])
    );
}

/// The bound is exactly 225 keyframes: a polar day of 24 hours at 384 s steps has 225
/// and is written; at 383 s it has 226 and is refused, naming the step that fits,
/// ⌈span / 224⌉ = ⌈225 × 383 / 224⌉ = 385 s, which then works.
#[test]
fn polar_day_at_the_keyframe_bound() {
    let dir = tempfile::tempdir().unwrap();
    let at = |step: &str| {
        polar(
            "2024-06-21",
            &[
                "--start",
                "00:00",
                "--end",
                "23:59",
                "--step",
                step,
                "--animate",
                "d.glb",
            ],
        )
    };
    ok(&strs(&at("384")), dir.path());
    let glb = Glb::read(&dir.path().join("d.glb"));
    assert_eq!(keyframes(&glb).len(), 225);
    assert_eq!(glb.targets().len(), 224);
    let before = std::fs::read(dir.path().join("d.glb")).unwrap();
    let err = refused(&strs(&at("383")), dir.path());
    assert!(
        err.contains("--step") && err.contains("226 keyframes") && err.contains("--step 385 s"),
        "{err}"
    );
    assert_eq!(
        std::fs::read(dir.path().join("d.glb")).unwrap(),
        before,
        "a refused run leaves the file as it was"
    );
    ok(&strs(&at("385")), dir.path());
    assert_eq!(keyframes(&Glb::read(&dir.path().join("d.glb"))).len(), 225);
}

#[test]
fn one_keyframe_is_a_plain_dome() {
    let dir = tempfile::tempdir().unwrap();
    let args = golden(&[
        "--start",
        "12:00",
        "--end",
        "12:00",
        "--out-dir",
        "frames",
        "--animate",
        "one.glb",
    ]);
    ok(&strs(&args), dir.path());
    let glb = Glb::read(&dir.path().join("one.glb"));
    assert!(glb.json.get("animations").is_none(), "no animation");
    assert!(glb.primitive().get("targets").is_none(), "no morph targets");
    assert!(glb.json["meshes"][0].get("weights").is_none());
    let manifest: Value = serde_json::from_str(
        &std::fs::read_to_string(dir.path().join("frames/manifest.json")).unwrap(),
    )
    .unwrap();
    let name = manifest["frames"][0]["file"].as_str().unwrap();
    let frame = Glb::read(&dir.path().join("frames").join(name));
    assert_eq!(glb.colours(), frame.colours());
}

/// Frames with the sun below the horizon are left out and recorded as a gap; with the
/// physical model and --night every frame is a keyframe.
#[test]
fn night_frames_are_a_gap_unless_night_fills_them() {
    let dir = tempfile::tempdir().unwrap();
    let args = golden(&[
        "--start",
        "16:00",
        "--end",
        "10:00",
        "--step",
        "1h",
        "--animate",
        "a.glb",
    ]);
    let out = ok(&strs(&args), dir.path());
    let glb = Glb::read(&dir.path().join("a.glb"));
    let gaps = glb.extras()["animation"]["gaps"]
        .as_array()
        .unwrap()
        .clone();
    assert_eq!(
        gaps.len(),
        1,
        "one night between sunset and sunrise: {gaps:?}"
    );
    let keys = keyframes(&glb);
    let (a, b) = (gaps[0][0].as_u64().unwrap(), gaps[0][1].as_u64().unwrap());
    assert!(keys.iter().all(|k| {
        let f = k["frame"].as_u64().unwrap();
        f < a || f > b
    }));
    assert!(String::from_utf8_lossy(&out.stdout).contains("--night"));
    let args = golden(&[
        "--start",
        "16:00",
        "--end",
        "10:00",
        "--step",
        "1h",
        "--model",
        "physical",
        "--quality",
        "draft",
        "--night",
        "--animate",
        "b.glb",
    ]);
    ok(&strs(&args), dir.path());
    let glb = Glb::read(&dir.path().join("b.glb"));
    assert_eq!(
        keyframes(&glb).len(),
        19,
        "16:00 to 10:00 hourly, every frame"
    );
    assert_eq!(glb.extras()["animation"]["gaps"], serde_json::json!([]));
    let skies: Vec<&str> = keyframes(&glb)
        .iter()
        .map(|k| {
            if k["sky"] == "night_sky" {
                "night"
            } else {
                "physical"
            }
        })
        .collect();
    assert!(
        skies.contains(&"night") && skies.contains(&"physical"),
        "{skies:?}"
    );
}

#[test]
fn what_an_animated_file_cannot_hold_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let base = ["--start", "10:00", "--end", "12:00", "--animate", "x.glb"];
    let with = |extra: &[&str]| {
        let mut v = base.to_vec();
        v.extend_from_slice(extra);
        golden(&v)
    };
    let err = refused(&strs(&with(&["--shard", "1/2"])), d);
    assert!(
        err.contains("--shard") && err.contains("--animate"),
        "{err}"
    );
    let err = refused(&strs(&with(&["--texture", "64x16"])), d);
    assert!(
        err.contains("cannot morph an image") && err.contains("--out-dir"),
        "{err}"
    );
    let err = refused(&strs(&with(&["--sun-disc"])), d);
    assert!(err.contains("--sun-disc"), "{err}");
    let err = refused(&strs(&with(&["--resume"])), d);
    assert!(
        err.contains("--resume") && err.contains("--out-dir"),
        "{err}"
    );
    for rate in ["0", "-1", "3601", "nan"] {
        let err = refused(&strs(&with(&["--animate-rate", rate])), d);
        assert!(err.contains("--animate-rate"), "{rate}: {err}");
    }
    let err = refused(
        &strs(&golden(&["--animate-rate", "2", "--out-dir", "f"])),
        d,
    );
    assert!(
        err.contains("--animate-rate") && err.contains("without --animate"),
        "{err}"
    );
    // A polar night has no frame the daylight model can make.
    let err = refused(
        &strs(&polar(
            "2024-12-21",
            &["--step", "1h", "--animate", "x.glb"],
        )),
        d,
    );
    assert!(
        err.contains("--animate") && err.contains("--night"),
        "{err}"
    );
    // A folder in the way is never replaced.
    std::fs::create_dir(d.join("x.glb")).unwrap();
    let out = domegen(&strs(&golden(&base)), d);
    assert!(!out.status.success());
    assert!(d.join("x.glb").is_dir());
    assert!(
        !d.join("frames").exists() && !d.join("out").exists(),
        "no side effects"
    );
}

/// `--max-error` with `--animate`: the animated file is on the frames' own mesh (the
/// one chosen for the whole sequence), base + delta reproduces every frame file's
/// `COLOR_0`, and each keyframe records the ΔE00 its frame file records.
#[test]
fn max_error_animation_is_on_the_frames_mesh() {
    const BOUND: f64 = 2.0;
    let dir = tempfile::tempdir().unwrap();
    let mut args: Vec<&str> = crate::timelapse::GOLDEN.to_vec();
    args.extend_from_slice(&[
        "-07:00",
        "--no-progress",
        "--start",
        "07:00",
        "--end",
        "17:00",
        "--step",
        "2h",
        "--max-error",
        "2",
        "--sun-light",
        "--out-dir",
        "frames",
        "--animate",
        "day.glb",
    ]);
    ok(&args, dir.path());
    let n = check_against_frames(dir.path(), "day.glb", SNORM16_CODE);
    assert!(n >= 5, "{n} keyframes");
    let glb = Glb::read(&dir.path().join("day.glb"));
    let manifest: Value = serde_json::from_str(
        &std::fs::read_to_string(dir.path().join("frames/manifest.json")).unwrap(),
    )
    .unwrap();
    let block = &glb.extras()["animation"]["max_error"];
    assert_eq!(
        block, &manifest["dome"]["max_error"],
        "the animated file records the manifest's choice"
    );
    let worst = block["achieved_max_de00"].as_f64().unwrap();
    assert!(worst <= BOUND, "worst frame ΔE00 {worst} > bound {BOUND}");
    for key in keyframes(&glb) {
        let frame = &manifest["frames"][key["frame"].as_u64().unwrap() as usize];
        assert_eq!(
            key["achieved_max_de00"], frame["achieved_max_de00"],
            "keyframe {key} against frame {frame}"
        );
        assert!(key["achieved_max_de00"].as_f64().unwrap() <= BOUND);
    }
    assert_eq!(
        glb.extras()["segments"],
        manifest["dome"]["segments"],
        "the file names the chosen mesh's segments"
    );
}

/// Runs domegen with `args` in `dir` (output discarded) and returns its exit code and
/// peak resident memory, bytes: the child's own `ru_maxrss` from `wait4`, so that other
/// tests' children running meanwhile do not count.
#[cfg(target_os = "linux")]
#[allow(clippy::zombie_processes)] // reaped by wait4, which std's Child does not see
fn peak_rss(args: &[&str], dir: &Path) -> (i32, u64) {
    use std::process::{Command, Stdio};
    let child = Command::new(env!("CARGO_BIN_EXE_domegen"))
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("run domegen");
    let pid = child.id() as libc::pid_t;
    let mut status = 0;
    // SAFETY: a zeroed rusage is valid; wait4 fills it for our own child `pid`.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    let waited = unsafe { libc::wait4(pid, &mut status, 0, &mut usage) };
    assert_eq!(waited, pid, "wait4: {}", std::io::Error::last_os_error());
    assert!(libc::WIFEXITED(status), "domegen {args:?} did not exit");
    // Linux gives ru_maxrss in KiB.
    (libc::WEXITSTATUS(status), usage.ru_maxrss as u64 * 1024)
}

/// The estimate in a memory refusal, bytes: `needs an estimated 1.5 GiB of memory`.
fn estimate_in(err: &str) -> u64 {
    let rest = err
        .split("needs an estimated ")
        .nth(1)
        .unwrap_or_else(|| panic!("no estimate in {err}"));
    let mut words = rest.split_whitespace();
    let value: f64 = words.next().unwrap().parse().unwrap();
    let scale = match words.next().unwrap() {
        "B" => 1u64,
        "KiB" => 1 << 10,
        "MiB" => 1 << 20,
        "GiB" => 1 << 30,
        "TiB" => 1 << 40,
        u => panic!("unit {u} in {err}"),
    };
    (value * scale as f64) as u64
}

/// The memory pre-flight counts the animated file's keyframes: for a 225-keyframe day
/// of float displacements on a 512 × 128 dome, the estimate (read from the refusal
/// under a tiny `--max-memory`, which writes nothing) is at least the peak resident
/// memory measured when the same run goes ahead, and within a few times of it.
#[cfg(target_os = "linux")]
#[test]
fn memory_estimate_bounds_the_animated_runs_peak() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let args = [
        "timelapse",
        "--lat",
        "0",
        "--lon",
        "0",
        "--date",
        "2020-03-20",
        "--utc-offset",
        "Z",
        "--step",
        "384s",
        "--night",
        "--segments",
        "512",
        "--rings",
        "128",
        "--animate-encoding",
        "float",
        "--animate",
        "day.glb",
        "--no-progress",
    ];
    let mut tiny = args.to_vec();
    tiny.extend(["--max-memory", "1M"]);
    let err = refused(&tiny, d);
    assert!(err.contains("--max-memory 1M"), "{err}");
    assert!(
        std::fs::read_dir(d).unwrap().next().is_none(),
        "a refused run writes nothing"
    );
    let estimate = estimate_in(&err);
    let (code, peak) = peak_rss(&args, d);
    assert_eq!(code, 0, "the run itself succeeds");
    assert!(d.join("day.glb").is_file());
    let mib = |b: u64| b as f64 / (1 << 20) as f64;
    eprintln!(
        "estimate {:.1} MiB, measured peak {:.1} MiB ({err})",
        mib(estimate),
        mib(peak)
    );
    assert!(
        estimate >= peak,
        "the estimate {:.1} MiB is below the measured peak {:.1} MiB: {err}",
        mib(estimate),
        mib(peak)
    );
    assert!(
        estimate <= 3 * peak,
        "the estimate {:.1} MiB is over 3 x the measured peak {:.1} MiB: {err}",
        mib(estimate),
        mib(peak)
    );
    assert!(
        err.contains("225 keyframes"),
        "the parts name the keyframes: {err}"
    );
}

//! Every frame's other files through the CLI: `--preview`, `--env exr|hdr`, `--osgt`
//! beside each `.glb`, their SHA-256 in the manifest and in the frame's extras
//! (computed here with `sha2`, independently of domegen), `--resume`, `--overwrite`,
//! shards, planted links and FIFOs, the memory pre-flight, `--preview-animation` and
//! the refusals.

use crate::common::{domegen, domegen_ok, run_within};
use crate::timelapse::{manifest, GOLDEN};
use std::path::Path;

/// Golden, 05:00 to 19:00 every 2 h: frames 0 (05:00, sun below the horizon) to 7;
/// frames 1 … 6 have a dome, frame 7 (19:00) is below the horizon.
fn args<'a>(extra: &[&'a str]) -> Vec<&'a str> {
    let mut a: Vec<&str> = GOLDEN.to_vec();
    a.extend([
        "-07:00",
        "--start",
        "05:00",
        "--end",
        "19:00",
        "--step",
        "2h",
        "--segments",
        "16",
        "--no-progress",
    ]);
    a.extend_from_slice(extra);
    a
}

const FILES: [&str; 8] = [
    "--preview",
    "--preview-size",
    "32",
    "--env",
    "exr",
    "--env-width",
    "64",
    "--osgt",
];

fn sha256(bytes: &[u8]) -> String {
    use sha2::Digest;
    sha2::Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

fn read(p: &Path) -> Vec<u8> {
    std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// Every file of the folder with its bytes, by name.
fn snapshot(dir: &Path) -> std::collections::BTreeMap<String, Vec<u8>> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap())
        .filter(|e| e.file_type().unwrap().is_file())
        .map(|e| {
            (
                e.file_name().to_string_lossy().into_owned(),
                read(&e.path()),
            )
        })
        .collect()
}

/// The frames with a dome, by index, as the manifest lists them.
fn written(m: &serde_json::Value) -> Vec<u64> {
    m["frames"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|f| f["file"].is_string())
        .map(|f| f["index"].as_u64().unwrap())
        .collect()
}

/// The frame's mesh extras.
fn extras(glb: &Path) -> serde_json::Value {
    let g = gltf::Gltf::open(glb).unwrap();
    let m = g.meshes().next().unwrap();
    serde_json::from_str(m.extras().as_ref().unwrap().get()).unwrap()
}

/// Checks each frame with a dome has exactly `exts` beside it, each listed in the
/// manifest and in the frame's extras with the SHA-256 of its bytes.
fn check_listed(seq: &Path, exts: &[&str]) -> usize {
    let m = manifest(seq);
    let mut n = 0;
    for f in m["frames"].as_array().unwrap() {
        let Some(glb) = f["file"].as_str() else {
            assert_eq!(f["files"], serde_json::json!([]), "{f}");
            continue;
        };
        assert_eq!(f["sha256"], sha256(&read(&seq.join(glb))));
        let stem = glb.strip_suffix(".glb").unwrap();
        let listed = f["files"].as_array().unwrap();
        assert_eq!(listed.len(), exts.len(), "{f}");
        let vouched = extras(&seq.join(glb))["frame_files"].clone();
        for (entry, ext) in listed.iter().zip(exts) {
            let name = format!("{stem}.{ext}");
            assert_eq!(entry["file"], name.as_str());
            let h = sha256(&read(&seq.join(&name)));
            assert_eq!(entry["sha256"], h.as_str(), "{name}");
            assert_eq!(vouched[&name], h.as_str(), "{name} in the frame's extras");
            n += 1;
        }
    }
    n
}

#[test]
fn every_frame_gets_its_files_listed_with_their_sha256() {
    let dir = tempfile::tempdir().unwrap();
    let mut a = args(&FILES);
    a.extend(["--out-dir", "seq"]);
    domegen_ok(&a, dir.path());
    let seq = dir.path().join("seq");
    let m = manifest(&seq);
    assert_eq!(written(&m), [1, 2, 3, 4, 5, 6]);
    assert_eq!(check_listed(&seq, &["png", "exr", "osgt"]), 18);
    assert_eq!(m["frame_outputs"]["environment"]["width"], 64);
    for i in 1..=6 {
        let png = image::open(seq.join(format!("frame-000{i}.png"))).unwrap();
        assert_eq!((png.width(), png.height()), (32, 32));
        let exr = image::open(seq.join(format!("frame-000{i}.exr"))).unwrap();
        assert_eq!((exr.width(), exr.height()), (64, 32));
        let sky = exr.to_rgb32f();
        assert!(sky
            .pixels()
            .take(64 * 16)
            .all(|p| p.0.iter().all(|c| c.is_finite() && *c >= 0.0)));
        assert!(sky.get_pixel(32, 4).0[2] > 0.0, "the sky is lit");
        let osgt = std::fs::read_to_string(seq.join(format!("frame-000{i}.osgt"))).unwrap();
        assert!(osgt.starts_with("#Ascii Scene"), "{}", &osgt[..40]);
    }
    for f in ["frame-0000.png", "frame-0007.exr", "frame-0000.osgt"] {
        assert!(!seq.join(f).exists(), "{f}: its frame has no dome");
    }
    // Radiance .hdr, without the others.
    let mut a = args(&["--env", "hdr", "--env-width", "32"]);
    a.extend(["--out-dir", "hdr"]);
    domegen_ok(&a, dir.path());
    let hdr = dir.path().join("hdr");
    assert_eq!(check_listed(&hdr, &["hdr"]), 6);
    let img = image::open(hdr.join("frame-0003.hdr")).unwrap();
    assert_eq!((img.width(), img.height()), (32, 16));
    assert!(!hdr.join("frame-0003.png").exists());
}

#[test]
fn resume_redoes_a_frame_whose_file_is_corrupt_or_missing() {
    let dir = tempfile::tempdir().unwrap();
    let mut a = args(&FILES);
    a.extend(["--out-dir", "seq"]);
    domegen_ok(&a, dir.path());
    let seq = dir.path().join("seq");
    let good = snapshot(&seq);
    a.push("--resume");
    // Kept as they are: nothing to redo.
    let out = domegen_ok(&a, dir.path());
    assert!(String::from_utf8_lossy(&out.stdout).contains("wrote 0 of 8 frames"));
    // One bit of frame 2's map flipped, frame 4's map deleted, frame 5's chart cut short;
    // then the same without the manifest (each frame's extras vouch for its files).
    for without_manifest in [false, true] {
        let mut exr = read(&seq.join("frame-0002.exr"));
        let at = exr.len() / 2;
        exr[at] ^= 1;
        std::fs::write(seq.join("frame-0002.exr"), exr).unwrap();
        std::fs::remove_file(seq.join("frame-0004.exr")).unwrap();
        let png = read(&seq.join("frame-0005.png"));
        std::fs::write(seq.join("frame-0005.png"), &png[..png.len() - 20]).unwrap();
        if without_manifest {
            std::fs::remove_file(seq.join("manifest.json")).unwrap();
        }
        let out = domegen_ok(&a, dir.path());
        let line = String::from_utf8_lossy(&out.stdout);
        assert!(line.contains("wrote 3 of 8 frames"), "{line}");
        assert!(line.contains("3 kept"), "{line}");
        let now = snapshot(&seq);
        assert_eq!(
            now.keys().collect::<Vec<_>>(),
            good.keys().collect::<Vec<_>>()
        );
        // Every frame file as it was (the manifest says which were kept).
        for (name, bytes) in good.iter().filter(|(n, _)| n.starts_with("frame-")) {
            assert!(now[name] == *bytes, "{name} differs after --resume");
        }
        let statuses: Vec<String> = manifest(&seq)["frames"]
            .as_array()
            .unwrap()
            .iter()
            .map(|f| f["status"].as_str().unwrap().to_string())
            .collect();
        assert_eq!(
            statuses,
            [
                "below_horizon",
                "present",
                "written",
                "present",
                "written",
                "written",
                "present",
                "below_horizon"
            ]
        );
    }
    assert_eq!(check_listed(&seq, &["png", "exr", "osgt"]), 18);
}

#[test]
fn overwrite_removes_only_listed_files_that_verify() {
    let dir = tempfile::tempdir().unwrap();
    let seq = dir.path().join("seq");
    let mut a = args(&["--preview", "--preview-size", "32"]);
    a.extend(["--out-dir", "seq"]);
    domegen_ok(&a, dir.path());
    // The user edits frame 3's chart (listed, no longer the file recorded) and puts a
    // frame-0009.png of their own there (not listed).
    let mut edited = read(&seq.join("frame-0003.png"));
    edited.extend_from_slice(b"user");
    std::fs::write(seq.join("frame-0003.png"), &edited).unwrap();
    std::fs::write(seq.join("frame-0009.png"), b"mine").unwrap();
    // Another sequence without charts: the old charts go, except these two.
    let mut b = args(&["--overwrite"]);
    b.extend(["--out-dir", "seq", "--turbidity", "4"]);
    let out = domegen_ok(&b, dir.path());
    let line = String::from_utf8_lossy(&out.stdout);
    assert_eq!(read(&seq.join("frame-0003.png")), edited);
    assert_eq!(read(&seq.join("frame-0009.png")), b"mine");
    for i in [1, 2, 4, 5, 6] {
        assert!(
            !seq.join(format!("frame-000{i}.png")).exists(),
            "frame {i}'s chart stayed"
        );
    }
    assert!(
        line.contains("frame-0003.png") && line.contains("frame-0009.png"),
        "{line}"
    );
    assert!(manifest(&seq).get("frame_outputs").is_none());
    // A sequence that writes charts again, with the edited one in its way: refused, and
    // the folder is as it was.
    let before = snapshot(&seq);
    let mut c = args(&["--overwrite", "--preview", "--preview-size", "32"]);
    c.extend(["--out-dir", "seq"]);
    let out = domegen(&c, dir.path());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(
        err.contains("frame-0003.png") && err.contains("--overwrite does not replace it"),
        "{err}"
    );
    assert_eq!(snapshot(&seq), before);
}

#[test]
fn two_shards_into_one_folder_make_the_full_set() {
    let dir = tempfile::tempdir().unwrap();
    let files = [
        "--preview",
        "--preview-size",
        "32",
        "--env",
        "hdr",
        "--env-width",
        "32",
    ];
    for k in ["1/2", "2/2"] {
        let mut a = args(&files);
        a.extend(["--out-dir", "seq", "--shard", k]);
        domegen_ok(&a, dir.path());
    }
    let seq = dir.path().join("seq");
    assert_eq!(written(&manifest(&seq)), [1, 2, 3, 4, 5, 6]);
    assert_eq!(check_listed(&seq, &["png", "hdr"]), 12);
    // Shards rendered into two folders and copied together, without their manifests:
    // the final --resume run keeps every frame (their extras vouch for their files).
    for (k, part) in [("1/2", "p1"), ("2/2", "p2")] {
        let mut a = args(&files);
        a.extend(["--out-dir", part, "--shard", k]);
        domegen_ok(&a, dir.path());
    }
    let merged = dir.path().join("merged");
    std::fs::create_dir(&merged).unwrap();
    for part in ["p1", "p2"] {
        for e in std::fs::read_dir(dir.path().join(part)).unwrap() {
            let e = e.unwrap();
            let name = e.file_name().to_string_lossy().into_owned();
            if name.starts_with("frame-") {
                std::fs::copy(e.path(), merged.join(&name)).unwrap();
            }
        }
    }
    // One copied chart is damaged: only its frame is redone.
    let png = merged.join("frame-0004.png");
    let mut bytes = read(&png);
    bytes[40] ^= 0x10;
    std::fs::write(&png, bytes).unwrap();
    let mut a = args(&files);
    a.extend(["--out-dir", "merged", "--resume"]);
    let out = domegen_ok(&a, dir.path());
    let line = String::from_utf8_lossy(&out.stdout);
    assert!(
        line.contains("wrote 1 of 8 frames") && line.contains("5 kept"),
        "{line}"
    );
    assert_eq!(check_listed(&merged, &["png", "hdr"]), 12);
    assert_eq!(
        snapshot(&merged)["frame-0004.png"],
        snapshot(&seq)["frame-0004.png"]
    );
}

#[test]
fn planted_links_and_fifos_under_frame_file_names_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let seq = dir.path().join("seq");
    std::fs::create_dir(&seq).unwrap();
    let user = dir.path().join("user.exr");
    std::fs::write(&user, b"the user's map").unwrap();
    std::os::unix::fs::symlink(&user, seq.join("frame-0003.exr")).unwrap();
    let mut a = args(&FILES);
    a.extend(["--out-dir", "seq"]);
    for extra in [None, Some("--resume"), Some("--overwrite")] {
        let mut a = a.clone();
        a.extend(extra);
        let out = domegen(&a, dir.path());
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{a:?}: {err}");
        assert!(
            err.contains("frame-0003.exr") && err.contains("symlink"),
            "{err}"
        );
        assert_eq!(read(&user), b"the user's map");
        assert!(seq.join("frame-0003.exr").is_symlink());
        assert!(
            !seq.join("frame-0001.glb").exists(),
            "refused before any work"
        );
    }
    std::fs::remove_file(seq.join("frame-0003.exr")).unwrap();
    // A FIFO where a chart goes: refused at once, never opened for a blocking read.
    assert!(std::process::Command::new("mkfifo")
        .arg(seq.join("frame-0002.png"))
        .status()
        .unwrap()
        .success());
    for extra in [None, Some("--resume")] {
        let mut a = a.clone();
        a.extend(extra);
        let out = run_within(&a, dir.path(), std::time::Duration::from_secs(30));
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{err}");
        assert!(
            err.contains("frame-0002.png") && err.contains("FIFO"),
            "{err}"
        );
    }
    // Written, then a kept frame's map replaced by a link out of the folder: --resume
    // refuses it rather than reading through it.
    std::fs::remove_file(seq.join("frame-0002.png")).unwrap();
    domegen_ok(&a, dir.path());
    std::fs::remove_file(seq.join("frame-0004.exr")).unwrap();
    std::os::unix::fs::symlink(&user, seq.join("frame-0004.exr")).unwrap();
    let mut r = a.clone();
    r.push("--resume");
    let out = domegen(&r, dir.path());
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(read(&user), b"the user's map");
}

#[test]
fn frame_files_count_in_the_memory_estimate() {
    let dir = tempfile::tempdir().unwrap();
    let mut a = args(&["--env", "exr", "--env-width", "16384", "--jobs", "2"]);
    a.extend(["--max-memory", "8G", "--out-dir", "seq"]);
    let out = run_within(&a, dir.path(), std::time::Duration::from_secs(10));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("environment map 16384x8192") && err.contains("--max-memory"),
        "{err}"
    );
    let mut a = args(&["--preview-animation", "day.png", "--preview-size", "8192"]);
    a.extend(["--max-memory", "2G", "--out-dir", "seq"]);
    let out = run_within(&a, dir.path(), std::time::Duration::from_secs(10));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("preview animation 6 frames x 8192x8192"),
        "{err}"
    );
    assert!(!dir.path().join("seq").exists());
}

#[test]
fn preview_animation_has_a_frame_per_dome() {
    let dir = tempfile::tempdir().unwrap();
    let mut a = args(&[
        "--preview",
        "--preview-size",
        "48",
        "--preview-animation",
        "day.png",
    ]);
    a.extend(["--out-dir", "seq", "--preview-animation-delay", "40"]);
    domegen_ok(&a, dir.path());
    let decoder = png::Decoder::new(std::io::Cursor::new(read(&dir.path().join("day.png"))));
    let mut reader = decoder.read_info().unwrap();
    let info = reader.info();
    assert_eq!((info.width, info.height), (48, 48));
    assert_eq!(info.animation_control.unwrap().num_frames, 6);
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    for i in 1..=6 {
        reader.next_frame(&mut buf).unwrap();
        let fc = reader.info().frame_control.unwrap();
        assert_eq!((fc.delay_num, fc.delay_den), (40, 1000));
        // Each animation frame is that frame's chart.
        let chart = image::open(dir.path().join(format!("seq/frame-000{i}.png"))).unwrap();
        assert!(
            chart.to_rgb8().as_raw()[..] == buf[..48 * 48 * 3],
            "frame {i}"
        );
    }
    // --resume keeps every frame and writes the same animation; --night adds the two
    // night frames (a new sequence, so a new folder).
    let before = read(&dir.path().join("day.png"));
    a.push("--resume");
    domegen_ok(&a, dir.path());
    assert_eq!(read(&dir.path().join("day.png")), before);
    let mut n = args(&[
        "--night",
        "--preview-animation",
        "night.png",
        "--preview-size",
        "16",
    ]);
    n.extend(["--out-dir", "night"]);
    domegen_ok(&n, dir.path());
    let reader = png::Decoder::new(std::io::Cursor::new(read(&dir.path().join("night.png"))))
        .read_info()
        .unwrap();
    assert_eq!(reader.info().animation_control.unwrap().num_frames, 8);
}

#[test]
fn bad_frame_file_combinations_exit_2_naming_the_flag() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("seq")).unwrap();
    let cases: [(&[&str], &[&str]); 9] = [
        (
            &["--osgt", "--texture", "64x16"],
            &["--osgt", "--texture", "vertex colours"],
        ),
        (
            &["--env-width", "512"],
            &["--env-width", "no effect", "--env"],
        ),
        (
            &["--preview-size", "64"],
            &["--preview-size", "no effect", "--preview"],
        ),
        (
            &["--preview", "--preview-size", "8"],
            &["--preview-size 8", "16 ≤ side ≤ 8192"],
        ),
        (&["--env", "exr", "--env-width", "8"], &["--env-width", "8"]),
        (
            &["--preview-animation", "d.png", "--shard", "1/2"],
            &["--preview-animation d.png", "--shard"],
        ),
        (
            &["--preview-animation", "d.gif"],
            &["--preview-animation", "d.gif", ".png"],
        ),
        (
            &["--preview-animation", "seq/frame-0003.png"],
            &["--preview-animation", "frame-0003.png", "frame folder"],
        ),
        (
            &[
                "--preview-animation",
                "d.png",
                "--preview-animation-delay",
                "0",
            ],
            &["--preview-animation-delay 0", "1 to 65535 ms"],
        ),
    ];
    for (extra, said) in cases {
        let mut a = args(extra);
        a.extend(["--out-dir", "seq"]);
        let out = domegen(&a, dir.path());
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{extra:?}: {err}");
        for s in said {
            assert!(err.contains(s), "{extra:?}: {err} does not say {s}");
        }
        assert_eq!(
            std::fs::read_dir(dir.path().join("seq")).unwrap().count(),
            0,
            "{extra:?}"
        );
    }
    // clap refuses a value that is no format or no delay.
    for extra in [
        &["--env", "png"][..],
        &[
            "--preview-animation-delay",
            "70000",
            "--preview-animation",
            "d.png",
        ],
    ] {
        let out = domegen(&args(extra), dir.path());
        assert_eq!(out.status.code(), Some(2), "{extra:?}");
    }
}

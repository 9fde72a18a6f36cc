//! Issue 12: nothing a user points domegen at is destroyed, every resource is bounded.
//! One test per numbered item of the issue (`item_N_…`), with real FIFOs, device nodes
//! (as root), symlinks, concurrent processes and SIGKILL, and a randomised sweep over
//! argument vectors.

use crate::common::{domegen, frame_files, is_root, manifest, run_within};
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

/// The time-lapse flags of a small sequence (`--segments 16 --step 1h` unless given).
const SEQ_BASE: [&str; 9] = [
    "timelapse",
    "--lat",
    "0",
    "--lon",
    "0",
    "--date",
    "2020-03-20",
    "--utc-offset",
    "Z",
];

/// [`SEQ_BASE`] with `extra`, and `--segments 16`, `--step 1h`, `--lat 0` where not in it.
fn tl<'a>(extra: &[&'a str]) -> Vec<&'a str> {
    let mut v: Vec<&str> = SEQ_BASE.to_vec();
    if extra.contains(&"--lat") {
        v.drain(1..3);
    }
    for (f, val) in [("--segments", "16"), ("--step", "1h")] {
        if !extra.contains(&f) {
            v.extend([f, val]);
        }
    }
    v.extend(extra);
    v
}

fn err(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Asserts exit 2 and that stderr contains every `needle`; returns stderr.
fn refused(args: &[&str], dir: &Path, needles: &[&str]) -> String {
    let o = domegen(args, dir);
    let e = err(&o);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {e}");
    for n in needles {
        assert!(e.contains(n), "{args:?}: stderr lacks {n:?}: {e}");
    }
    e
}

fn temp_files(dir: &Path) -> Vec<PathBuf> {
    std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .filter(|e| {
            let n = e.file_name().to_string_lossy().into_owned();
            n.starts_with(".domegen-") && (n.ends_with(".part") || n.ends_with(".bak"))
        })
        .map(|e| e.path())
        .collect()
}

#[cfg(unix)]
fn is_fifo(p: &Path) -> bool {
    use std::os::unix::fs::FileTypeExt;
    std::fs::symlink_metadata(p).is_ok_and(|m| m.file_type().is_fifo())
}

#[test]
fn item_1_devices_fifos_and_symlinks_are_never_replaced() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    assert!(Command::new("mkfifo")
        .arg(d.join("f.glb"))
        .status()
        .unwrap()
        .success());
    refused(&["f.glb"], d, &["f.glb", "FIFO"]);
    refused(&["--segments", "8", "--preview", "f.glb", "x.glb"], d, &[]);
    assert!(is_fifo(&d.join("f.glb")), "the FIFO was replaced");
    if is_root() {
        refused(&["/dev/null"], d, &["/dev/null", "character device"]);
        refused(&["--preview", "/dev/null", "x.glb"], d, &["/dev/null"]);
        let m = std::fs::metadata("/dev/null").unwrap();
        use std::os::unix::fs::FileTypeExt;
        assert!(m.file_type().is_char_device(), "/dev/null was replaced");
    } else {
        eprintln!("SKIPPED: not root, so domegen cannot replace /dev/null anyway; the device-node case was not run");
    }
    // A symlink to a regular file: the target is written, the link stays a link.
    std::fs::write(d.join("real.glb"), b"old").unwrap();
    std::os::unix::fs::symlink("real.glb", d.join("link.glb")).unwrap();
    let o = domegen(&["--segments", "8", "link.glb"], d);
    assert!(o.status.success(), "{}", err(&o));
    assert!(std::fs::symlink_metadata(d.join("link.glb"))
        .unwrap()
        .file_type()
        .is_symlink());
    gltf::Gltf::from_slice(&std::fs::read(d.join("real.glb")).unwrap()).expect("target written");
    // Dangling symlinks and symlinks to FIFOs are refused.
    std::os::unix::fs::symlink("nowhere.glb", d.join("dangling.glb")).unwrap();
    refused(&["dangling.glb"], d, &["dangling"]);
    std::os::unix::fs::symlink("f.glb", d.join("tofifo.glb")).unwrap();
    refused(&["tofifo.glb"], d, &["FIFO"]);
    assert!(!d.join("nowhere.glb").exists());
    assert!(temp_files(d).is_empty());
}

#[test]
fn item_2_one_file_named_twice_is_refused_before_any_work() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::create_dir(d.join("sub")).unwrap();
    let abs = d.join("sky.glb").display().to_string();
    let cases: Vec<Vec<&str>> = vec![
        vec!["--preview", "./sky.glb", "sky.glb"],
        vec!["--osgt", "sky.glb", "sky.glb"],
        vec!["--env", "sky.exr", "sky.exr"],
        vec!["--env", "e.hdr", "--preview", "e.hdr", "x.glb"],
        vec!["--osgt", &abs, "sub/../sky.glb"],
    ];
    for c in &cases {
        refused(c, d, &["names the same file"]);
    }
    // The same file through a hard link (device + inode).
    std::fs::write(d.join("a.hdr"), b"A").unwrap();
    std::fs::hard_link(d.join("a.hdr"), d.join("b.png")).unwrap();
    refused(
        &["--preview", "b.png", "--env", "a.hdr", "x.glb"],
        d,
        &["names the same file"],
    );
    let names: Vec<_> = std::fs::read_dir(d)
        .unwrap()
        .flatten()
        .map(|e| e.file_name())
        .collect();
    assert_eq!(names.len(), 3, "nothing written: {names:?}");
}

#[test]
fn item_3_a_failed_run_changes_no_existing_file() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("ok.glb"), b"X\n").unwrap();
    let long = format!("{}.png", "b".repeat(300));
    refused(&["--preview", &long, "ok.glb"], d, &["bytes long"]);
    // A missing folder for the second output: refused before the first is written.
    let o = domegen(&["--preview", "nofolder/p.png", "ok.glb"], d);
    assert_eq!(o.status.code(), Some(2), "{}", err(&o));
    assert_eq!(std::fs::read(d.join("ok.glb")).unwrap(), b"X\n");
    assert!(temp_files(d).is_empty());
}

#[test]
fn item_4_stale_temp_files_of_a_killed_run_are_swept_by_the_next_run() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::create_dir(d.join("seq")).unwrap();
    let seq = d.join("seq");
    let args = tl(&[
        "--step",
        "1m",
        "--texture",
        "2048x512",
        "--jobs",
        "1",
        "--out-dir",
        "seq",
    ]);
    let mut child = Command::new(env!("CARGO_BIN_EXE_domegen"))
        .args(&args)
        .current_dir(d)
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    while temp_files(&seq).is_empty() && t0.elapsed() < Duration::from_secs(60) {
        std::thread::sleep(Duration::from_micros(200));
    }
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    if temp_files(&seq).is_empty() {
        eprintln!("NOTE: the kill missed every write; planting a stale .part file by hand");
        std::fs::write(seq.join(".domegen-planted.part"), b"partial").unwrap();
    }
    // Look-alikes that are not domegen's own temporary files stay.
    for keep in ["notes.part", ".domegen-notes.txt", "domegen-x.part"] {
        std::fs::write(seq.join(keep), b"mine").unwrap();
    }
    // While a live run holds the folder's lock, nothing is swept (and the run refused).
    let lock = std::fs::OpenOptions::new()
        .create(true)
        .truncate(false)
        .write(true)
        .open(seq.join(".domegen.lock"))
        .unwrap();
    lock.try_lock().unwrap();
    let stale = temp_files(&seq);
    assert!(!stale.is_empty());
    refused(&["--segments", "8", "seq/x.glb"], d, &["in use"]);
    assert_eq!(
        temp_files(&seq),
        stale,
        "swept while another run held the lock"
    );
    drop(lock);
    // The next run sweeps them: a single dome here, a --resume below. A process that
    // another test of this binary forked while `lock` was open shares its open file
    // (and so the lock) until it execs; under load that can outlast the drop by a
    // moment, so a run that finds the folder "in use" is tried again, for up to 10 s.
    std::fs::create_dir(d.join("other")).unwrap();
    std::fs::write(d.join("other/.domegen-old.bak"), b"b").unwrap();
    let t0 = Instant::now();
    let o = loop {
        let o = domegen(&["--segments", "8", "seq/x.glb"], d);
        if o.status.success()
            || !err(&o).contains("in use")
            || t0.elapsed() > Duration::from_secs(10)
        {
            break o;
        }
        std::thread::sleep(Duration::from_millis(100));
    };
    assert!(o.status.success(), "{}", err(&o));
    assert!(temp_files(&seq).is_empty(), "left {:?}", temp_files(&seq));
    let a = tl(&["--resume", "--out-dir", "other"]);
    let o = domegen(&a, d);
    assert!(o.status.success(), "{}", err(&o));
    assert!(temp_files(&d.join("other")).is_empty());
    for keep in ["notes.part", ".domegen-notes.txt", "domegen-x.part"] {
        assert!(seq.join(keep).exists(), "{keep} was removed");
    }
    assert!(
        !seq.join(".domegen.lock").exists(),
        "the lock file stays behind"
    );
}

/// CRC-32 (ISO 3309, as PNG 1.2 §3.4 and annex D), bitwise.
fn crc32(bytes: &[u8]) -> u32 {
    let mut c = 0xFFFF_FFFFu32;
    for &b in bytes {
        c ^= b as u32;
        for _ in 0..8 {
            c = if c & 1 != 0 {
                0xEDB8_8320 ^ (c >> 1)
            } else {
                c >> 1
            };
        }
    }
    !c
}

fn chunk(kind: &[u8; 4], data: &[u8]) -> Vec<u8> {
    let mut out = (data.len() as u32).to_be_bytes().to_vec();
    let mut body = kind.to_vec();
    body.extend(data);
    out.extend(&body);
    out.extend(crc32(&body).to_be_bytes());
    out
}

#[test]
fn item_5_heightmaps_are_bounded_before_decoding() {
    assert_eq!(
        crc32(b"IEND"),
        0xAE42_6082,
        "CRC of the IEND chunk (PNG 1.2 §3.4)"
    );
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let t = Instant::now();
    refused(
        &["--heightmap", "/dev/zero", "x.glb"],
        d,
        &["not a regular file"],
    );
    assert!(
        t.elapsed() < Duration::from_secs(10),
        "took {:?}",
        t.elapsed()
    );
    // A small PNG declaring 20000 x 20000 16-bit grey pixels.
    let mut ihdr = Vec::new();
    ihdr.extend(20_000u32.to_be_bytes());
    ihdr.extend(20_000u32.to_be_bytes());
    ihdr.extend([16, 0, 0, 0, 0]);
    let mut png = vec![0x89, b'P', b'N', b'G', b'\r', b'\n', 0x1a, b'\n'];
    png.extend(chunk(b"IHDR", &ihdr));
    png.extend(chunk(
        b"IDAT",
        &[0x78, 0x9c, 0x03, 0x00, 0x00, 0x00, 0x00, 0x01],
    ));
    png.extend(chunk(b"IEND", &[]));
    std::fs::write(d.join("huge.png"), &png).unwrap();
    let t = Instant::now();
    refused(
        &["--heightmap", "huge.png", "x.glb"],
        d,
        &["--heightmap", "20000x20000"],
    );
    assert!(
        t.elapsed() < Duration::from_secs(10),
        "took {:?}",
        t.elapsed()
    );
    // An undefined bit depth in the header.
    let mut bad = ihdr.clone();
    bad[8] = 5;
    let mut png2 = png[..8].to_vec();
    png2.extend(chunk(b"IHDR", &bad));
    std::fs::write(d.join("depth.png"), &png2).unwrap();
    refused(&["--heightmap", "depth.png", "x.glb"], d, &["bit depth 5"]);
    assert!(!d.join("x.glb").exists());
}

#[test]
fn item_6_memory_is_estimated_before_any_work() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let e = refused(
        &[
            "--segments",
            "65536",
            "--rings",
            "255",
            "--max-memory",
            "1G",
            "x.glb",
        ],
        d,
        &["estimated", "GiB", "--max-memory"],
    );
    assert!(e.contains("16711681 vertices"), "{e}");
    let a = tl(&["--segments", "4096", "--jobs", "8", "--max-memory", "256M"]);
    refused(&a, d, &["8 workers", "--max-memory"]);
    refused(&["--max-memory", "lots", "x.glb"], d, &["--max-memory"]);
    let o = domegen(&["--segments", "8", "--max-memory", "1G", "x.glb"], d);
    assert!(o.status.success(), "{}", err(&o));
    let help = String::from_utf8_lossy(&domegen(&["--help"], d).stdout).into_owned();
    assert!(help.contains("16,777,216"), "the vertex cap is in --help");
}

/// The physical model's tables are in the memory estimate: a 512 × 512 transmittance
/// table over a 100 MiB limit is refused before any work, naming the table and the flag;
/// under a larger limit the same run is written.
#[test]
fn physical_tables_are_in_the_memory_estimate() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let args = |limit| {
        [
            "--model",
            "physical",
            "--segments",
            "8",
            "--knobs",
            "transmittance=512x512,transmittance-steps=1",
            "--max-memory",
            limit,
            "x.glb",
        ]
    };
    let e = refused(
        &args("100M"),
        d,
        &[
            "estimated",
            "transmittance table 512x512",
            "--max-memory 100M",
        ],
    );
    assert!(
        e.contains("multiple-scattering table") && e.contains("sky-view table"),
        "every table is a part: {e}"
    );
    assert!(!d.join("x.glb").exists(), "nothing written: {e}");
    let o = domegen(&args("1G"), d);
    assert!(o.status.success(), "{}", err(&o));
    assert!(d.join("x.glb").is_file());
}

/// `--knobs` whose tables would take too long (or too much memory) to build are refused
/// before any work: exit 2, naming `--knobs`, the value, the allowed range and the
/// reason, for one dome and for a time-lapse; nothing is written.
#[test]
fn knobs_beyond_the_table_bounds_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for (knobs, value, bound) in [
        (
            "sky-view=8192x8192x8192",
            "sky-view=8192x8192x8192",
            "32768",
        ),
        (
            "sky-view=4096x4096x4096",
            "sky-view=4096x4096x4096",
            "32768",
        ),
        (
            "multiple=8192x8192,multiple-directions=8192,multiple-steps=8192",
            "multiple=8192x8192",
            "16384",
        ),
        (
            "transmittance=8192x8192,bins=48",
            "transmittance=8192x8192",
            "262144",
        ),
    ] {
        let single = [
            "--model",
            "physical",
            "--knobs",
            knobs,
            "--max-memory",
            "100M",
            "out.glb",
        ];
        let sequence = tl(&["--model", "physical", "--knobs", knobs, "--out-dir", "f"]);
        for args in [&single[..], &sequence[..]] {
            let o = run_within(args, d, Duration::from_secs(60));
            let e = err(&o);
            assert_eq!(o.status.code(), Some(2), "{args:?}: {e}");
            for needle in ["--knobs", value, bound, "2-core"] {
                assert!(e.contains(needle), "{args:?}: stderr lacks {needle:?}: {e}");
            }
            assert!(
                !e.contains("--max-memory"),
                "refused for time, not memory: {e}"
            );
        }
    }
    assert!(
        std::fs::read_dir(d).unwrap().next().is_none(),
        "nothing written"
    );
    let help = String::from_utf8_lossy(&domegen(&["--help"], d).stdout).into_owned();
    let flat = help.split_whitespace().collect::<Vec<_>>().join(" ");
    assert!(
        flat.contains("2-core") && flat.contains("32768"),
        "--help states the bounds and their time: {flat}"
    );
}

#[test]
fn item_7_environment_maps_read_back_at_both_ends_of_the_range() {
    // The largest map (16384 x 8192) is too slow for the suite: its decoder limits are
    // checked directly, and a real map just above image's default limit (9472 wide,
    // which failed before) and the smallest (16) are written and verified for real.
    let l = domegen::export::environment::read_back_limits(16384, 8192);
    assert!(l.max_alloc.unwrap() >= 16384 * 8192 * 16, "{l:?}");
    assert_eq!(
        (l.max_image_width, l.max_image_height),
        (Some(16384), Some(8192))
    );
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for (w, file) in [
        ("16", "small.exr"),
        ("16", "small.hdr"),
        ("9472", "large.hdr"),
    ] {
        let o = domegen(
            &["--segments", "8", "--env", file, "--env-width", w, "x.glb"],
            d,
        );
        assert!(
            o.status.success(),
            "--env {file} --env-width {w}: {}",
            err(&o)
        );
    }
}

#[test]
fn item_8_jobs_are_bounded() {
    let dir = tempfile::tempdir().unwrap();
    let a = tl(&["--jobs", "100000"]);
    let t = Instant::now();
    refused(&a, dir.path(), &["--jobs 100000", "available"]);
    assert!(t.elapsed() < Duration::from_secs(5));
}

#[test]
fn item_9_a_second_run_into_a_busy_folder_is_refused_with_the_holders_pid() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::create_dir(d.join("seq")).unwrap();
    let a = tl(&[
        "--step",
        "1m",
        "--texture",
        "512x128",
        "--jobs",
        "1",
        "--out-dir",
        "seq",
    ]);
    let mut first = Command::new(env!("CARGO_BIN_EXE_domegen"))
        .args(&a)
        .current_dir(d)
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let lock = d.join("seq/.domegen-shard-1-of-1.lock");
    let t0 = Instant::now();
    while std::fs::read_to_string(&lock).map_or(true, |s| s.trim().is_empty())
        && t0.elapsed() < Duration::from_secs(30)
    {
        std::thread::sleep(Duration::from_millis(2));
    }
    let b = tl(&["--out-dir", "seq"]);
    let pid = first.id().to_string();
    let o = domegen(&b, d);
    let still_running = first.try_wait().unwrap().is_none();
    first.kill().ok();
    first.wait().unwrap();
    assert!(
        still_running,
        "the first run ended before the second started"
    );
    assert_eq!(o.status.code(), Some(2), "{}", err(&o));
    assert!(err(&o).contains(&pid), "names PID {pid}: {}", err(&o));
}

#[test]
fn item_10_a_folder_holds_one_sequence() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let a = tl(&["--step", "30m", "--out-dir", "seq"]);
    assert!(domegen(&a, d).status.success());
    std::fs::write(d.join("seq/frame-notes.txt"), b"mine").unwrap();
    let before = frame_files(&d.join("seq"));
    let mut b = tl(&["--lat", "60", "--step", "2h", "--out-dir", "seq"]);
    refused(&b, d, &["different sequence", "--overwrite"]);
    assert_eq!(
        frame_files(&d.join("seq")),
        before,
        "a refused run changed the folder"
    );
    b.push("--overwrite");
    let o = domegen(&b, d);
    assert!(o.status.success(), "{}", err(&o));
    let m = manifest(&d.join("seq"));
    let mut listed: Vec<String> = m["frames"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|f| f["file"].as_str().map(String::from))
        .collect();
    listed.push("frame-notes.txt".into());
    listed.sort();
    assert_eq!(
        frame_files(&d.join("seq")),
        listed,
        "only the new sequence's frames remain"
    );
}

#[test]
fn item_11_resume_verifies_content_hashes() {
    use sha2::Digest;
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let a = tl(&["--out-dir", "seq"]);
    assert!(domegen(&a, d).status.success());
    let seq = d.join("seq");
    let m = manifest(&seq);
    let written: Vec<(String, String)> = m["frames"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|f| f["status"] == "written")
        .map(|f| {
            (
                f["file"].as_str().unwrap().into(),
                f["sha256"].as_str().unwrap().into(),
            )
        })
        .collect();
    assert!(written.len() >= 3);
    for (file, hash) in &written {
        let h: String = sha2::Sha256::digest(std::fs::read(seq.join(file)).unwrap())
            .iter()
            .map(|b| format!("{b:02x}"))
            .collect();
        assert_eq!(&h, hash, "{file}: the manifest's SHA-256 is the file's");
    }
    // Zero one frame's BIN chunk and fill another's with 0xFF.
    for (k, fill) in [(0usize, 0u8), (1, 0xFF)] {
        let p = seq.join(&written[k].0);
        let mut g = std::fs::read(&p).unwrap();
        let json_len = u32::from_le_bytes(g[12..16].try_into().unwrap()) as usize;
        for b in &mut g[20 + json_len + 8..] {
            *b = fill;
        }
        std::fs::write(&p, g).unwrap();
    }
    // Without the manifest (merged shards, a killed first run) the frame's own BIN hash
    // still catches it: check both ways.
    for drop_manifest in [false, true] {
        if drop_manifest {
            for (k, fill) in [(0usize, 0u8), (1, 0xFF)] {
                let p = seq.join(&written[k].0);
                let mut g = std::fs::read(&p).unwrap();
                let json_len = u32::from_le_bytes(g[12..16].try_into().unwrap()) as usize;
                for b in &mut g[20 + json_len + 8..] {
                    *b = fill;
                }
                std::fs::write(&p, g).unwrap();
            }
            std::fs::remove_file(seq.join("manifest.json")).unwrap();
        }
        let mut r = a.clone();
        r.push("--resume");
        let o = domegen(&r, d);
        assert!(o.status.success(), "{}", err(&o));
        let m = manifest(&seq);
        let status = |file: &str| {
            m["frames"]
                .as_array()
                .unwrap()
                .iter()
                .find(|f| f["file"] == file)
                .map(|f| f["status"].as_str().unwrap().to_string())
        };
        assert_eq!(
            status(&written[0].0).as_deref(),
            Some("written"),
            "zeroed BIN redone"
        );
        assert_eq!(
            status(&written[1].0).as_deref(),
            Some("written"),
            "0xFF BIN redone"
        );
        assert_eq!(
            status(&written[2].0).as_deref(),
            Some("present"),
            "intact frame kept"
        );
        gltf::import(seq.join(&written[0].0)).expect("the redone frame is valid");
    }
}

#[test]
fn item_12_messages_blame_the_right_flag_and_stay_short() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let mut a = tl(&[]);
    a[6] = "9999-12-31";
    refused(&a, d, &["--date"]);
    let a = tl(&["--shard", "0/100001"]);
    refused(&a, d, &["--shard", "N may be at most 100000"]);
    refused(
        &["--terrain", "--terrain-size", "1e7", "x.glb"],
        d,
        &["--terrain-height was not given", "--terrain-size"],
    );
    refused(
        &["--radius", "0.02", "--terrain", "x.glb"],
        d,
        &["--eye (not given", "--radius 0.02"],
    );
    let e = refused(
        &["--terrain", "--decimate", "65537", "x.glb"],
        d,
        &["--decimate 65537", "1 to 65536"],
    );
    assert!(!e.contains("step of 0"), "{e}");
    refused(
        &["--terrain", "--terrain-samples", "4097", "x.glb"],
        d,
        &["2 to 4096"],
    );
    std::fs::write(d.join("afile"), b"f").unwrap();
    let a = tl(&["--out-dir", "afile"]);
    refused(&a, d, &["exists and is not a folder"]);
    for args in [
        vec!["--turbidity", "1e308", "x.glb"],
        vec!["--radius", "1e300", "x.glb"],
        vec!["--exposure", "123456789012345", "x.glb"],
    ] {
        let e = refused(&args, d, &[]);
        let longest = e
            .split(|c: char| !c.is_ascii_digit())
            .map(str::len)
            .max()
            .unwrap_or(0);
        assert!(longest <= 10, "a number of {longest} digits: {e}");
    }
}

#[test]
fn item_13_flags_without_effect_and_bad_extensions_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    refused(
        &["--env-width", "512", "x.glb"],
        d,
        &["--env-width", "--env"],
    );
    refused(
        &["--preview-size", "64", "x.glb"],
        d,
        &["--preview-size", "--preview"],
    );
    refused(
        &["--terrain", "--view-heading", "90", "x.glb"],
        d,
        &["--view-heading", "--preview"],
    );
    refused(
        &["--texture", "64", "--color-format", "unorm8", "x.glb"],
        d,
        &["--color-format", "--texture"],
    );
    refused(
        &["--ground-albedo", "0.3", "x.glb"],
        d,
        &["--ground-albedo", "--env"],
    );
    for f in [
        ["--terrain-seed", "3"],
        ["--terrain-samples", "9"],
        ["--decimate", "2"],
        ["--albedo", "0.2,0.2,0.2"],
        ["--eye", "0,2,0"],
    ] {
        refused(&[f[0], f[1], "x.glb"], d, &[f[0], "--terrain"]);
    }
    refused(
        &["--ozone", "200", "x.glb"],
        d,
        &["--ozone", "--model physical"],
    );
    for ok in [
        vec![
            "--ground-albedo",
            "0.3",
            "--model",
            "hosek-wilkie",
            "--segments",
            "8",
            "a.glb",
        ],
        vec![
            "--ground-albedo",
            "0.3",
            "--env",
            "e.hdr",
            "--env-width",
            "16",
            "--segments",
            "8",
            "b.glb",
        ],
        vec![
            "--turbidity",
            " 3",
            "--segments",
            " 8 ",
            "--sun",
            " 30 , 90",
            "c.glb",
        ],
    ] {
        let o = domegen(&ok, d);
        assert!(o.status.success(), "{ok:?}: {}", err(&o));
    }
    refused(&["x.txt"], d, &[".glb"]);
    refused(&["--preview", "p.jpg", "x.glb"], d, &[".png"]);
    refused(&["--osgt", "s.osg", "x.glb"], d, &[".osgt"]);
    refused(&["--env", "e.png", "x.glb"], d, &[".hdr"]);
    let a = tl(&["--elevation", "200000"]);
    refused(&a, d, &["--elevation", "-1000 to 100000"]);
    assert!(!d.join("x.glb").exists());
}

/// A small deterministic generator (xorshift64*), so failures reproduce.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    fn pick<'a>(&mut self, v: &[&'a str]) -> &'a str {
        v[(self.next() % v.len() as u64) as usize]
    }
}

#[test]
fn random_argument_vectors_never_panic_leave_temp_files_or_change_files_on_failure() {
    let cases: u64 = std::env::var("HOSTILE_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(2000);
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("keep.glb"), b"precious").unwrap();
    std::fs::write(d.join("keep.png"), b"precious").unwrap();
    Command::new("mkfifo")
        .arg(d.join("fifo.glb"))
        .status()
        .unwrap();
    std::fs::create_dir(d.join("folder.glb")).unwrap();
    let flags: &[(&str, &[&str])] = &[
        (
            "--segments",
            &["3", "8", "0", "2", "65537", "-1", "x", " 16", "1e3", ""],
        ),
        ("--rings", &["1", "4", "0", "16385", "99999999999"]),
        (
            "--turbidity",
            &["3", "1.7", "1", "1e308", "nan", "inf", "-3", " 3"],
        ),
        (
            "--sun",
            &[
                "30,90", "90,0", "91,0", "nan,1", "30", "30,90,1", "-1,0", " 30 ,90",
            ],
        ),
        ("--radius", &["500", "0", "1e-9", "1e300", "-5"]),
        ("--texture", &["16", "64x16", "0", "9000", "axb", "8x"]),
        ("--tonemap", &["none", "aces", "bogus"]),
        ("--exposure", &["0", "21", "-1e9", "nan"]),
        ("--model", &["hosek-wilkie", "preetham", "physical", "x"]),
        ("--quality", &["draft"]),
        ("--ground-albedo", &["0.5", "2", "-1"]),
        ("--color-format", &["unorm8", "bad"]),
        (
            "--preview",
            &[
                "p.png",
                "keep.png",
                "keep.glb",
                "fifo.glb",
                "folder.glb",
                "nofolder/p.png",
                "p.jpg",
                "./out.glb",
            ],
        ),
        ("--preview-size", &["16", "15", "8193", "64"]),
        (
            "--env",
            &["e.hdr", "e.exr", "keep.png", "fifo.glb", "e.txt"],
        ),
        ("--env-width", &["16", "17", "0", "32"]),
        ("--osgt", &["s.osgt", "keep.glb", "out.glb", "s.txt"]),
        ("--terrain", &[]),
        ("--terrain-samples", &["2", "1", "4097", "33"]),
        ("--terrain-size", &["100", "1e9", "0", "-1"]),
        ("--terrain-height", &["0,10", "10,0", "0,1e6", "a,b"]),
        ("--decimate", &["1", "0", "65537", "3"]),
        (
            "--heightmap",
            &["/dev/zero", "keep.png", "missing.png", "folder.glb"],
        ),
        ("--eye", &["0,2,0", "0,1e9,0", "1,2", "nan,0,0"]),
        ("--albedo", &["ramp", "0.1,0.2,0.3", "2,2,2"]),
        ("--max-memory", &["1G", "1", "lots", "0"]),
        ("--sun-light", &[]),
    ];
    let outputs = [
        "out.glb",
        "keep.glb",
        "fifo.glb",
        "folder.glb",
        "nofolder/x.glb",
        "x.txt",
        "",
    ];
    let mut rng = Rng(0x5EED_1234_ABCD_0001);
    let (mut ok, mut no) = (0, 0);
    for case in 0..cases {
        let mut args: Vec<String> = Vec::new();
        let n = 1 + rng.next() % 4;
        for _ in 0..n {
            let (flag, values) = flags[(rng.next() % flags.len() as u64) as usize];
            args.push(flag.into());
            if !values.is_empty() {
                args.push(rng.pick(values).into());
            }
        }
        let out = rng.pick(&outputs);
        if !out.is_empty() {
            args.push(out.into());
        }
        if !args.iter().any(|a| a == "--segments") {
            args.extend(["--segments".into(), "8".into()]);
        }
        let refs: Vec<&str> = args.iter().map(String::as_str).collect();
        let o = domegen(&refs, d);
        let code = o.status.code();
        let e = err(&o);
        assert!(
            matches!(code, Some(0..=2)),
            "case {case} {refs:?}: exit {code:?}: {e}"
        );
        assert!(!e.contains("panicked"), "case {case} {refs:?}: {e}");
        assert!(
            temp_files(d).is_empty(),
            "case {case} {refs:?}: left {:?}",
            temp_files(d)
        );
        assert!(
            !d.join(".domegen.lock").exists(),
            "case {case} {refs:?}: lock left"
        );
        if code != Some(0) {
            no += 1;
            for f in ["keep.glb", "keep.png"] {
                assert_eq!(
                    std::fs::read(d.join(f)).unwrap(),
                    b"precious",
                    "case {case} {refs:?} changed {f}: {e}"
                );
            }
        } else {
            ok += 1;
            for f in ["keep.glb", "keep.png"] {
                std::fs::write(d.join(f), b"precious").unwrap();
            }
        }
        assert!(
            is_fifo(&d.join("fifo.glb")),
            "case {case} {refs:?} replaced the FIFO"
        );
        assert!(d.join("folder.glb").is_dir());
    }
    eprintln!("{cases} random argument vectors: {ok} ran, {no} refused; 0 files lost");
}

/// The value a refusal prints before " is outside the allowed range", the `index`-th of
/// a comma-separated list.
fn printed_value(stderr: &str, index: usize) -> f64 {
    let head = stderr
        .split(" is outside the allowed range")
        .next()
        .unwrap_or_default();
    let token = head.rsplit(' ').next().unwrap_or_default();
    let part = token.split(',').nth(index).unwrap_or_default();
    part.parse()
        .unwrap_or_else(|_| panic!("no number {index} in {token:?}: {stderr}"))
}

#[test]
fn refusals_print_values_just_outside_a_bound_as_outside() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    refused(
        &["--radius", "0.000999999999", "x.glb"],
        d,
        &["--radius 0.000999999999 is outside the allowed range 0.001 ≤ radius ≤ 1e7"],
    );
    let lon = [
        "timelapse",
        "--lat",
        "0",
        "--lon",
        "180.0000001",
        "--date",
        "2020-03-20",
        "--utc-offset",
        "Z",
    ];
    refused(
        &lon,
        d,
        &["--lon 180.0000001 is outside the allowed range -180 to 180"],
    );
    refused(
        &["--terrain", "--terrain-height", "5.0000000001,5", "x.glb"],
        d,
        &["--terrain-height 5.0000000001,5 is outside", "inverted"],
    );
    // A default derived from a value shows that value as it takes to be refused.
    refused(
        &["--terrain", "--terrain-size", "125000.0000001", "x.glb"],
        d,
        &[
            "its default 0,10000.00000001 (8 % of --terrain-size 125000.0000001)",
            "--terrain-height 0,10000.00000001 is outside",
        ],
    );
    // A terrain too small is not "too large for the dome".
    let e = refused(
        &["--terrain", "--terrain-size", "0.005", "x.glb"],
        d,
        &["--terrain-size 0.005 is outside", "positive extent"],
    );
    assert!(!e.contains("largest dome"), "{e}");
    // Long values far outside stay short.
    refused(
        &["--radius", "1e300", "x.glb"],
        d,
        &["--radius 1e300 is outside"],
    );
    assert!(!d.join("x.glb").exists());
}

/// One numeric flag: the arguments around its value (`{}`), how its refusal names it,
/// the allowed range as printed and as numbers, and which value of the printed list
/// (`a,b`) is the one refused.
struct NumericFlag {
    args: &'static [&'static str],
    flag: &'static str,
    range: &'static str,
    lo: f64,
    hi: f64,
    index: usize,
    sides: &'static [bool],
}

const BOTH: &[bool] = &[false, true];
const LOW: &[bool] = &[false];
const HIGH: &[bool] = &[true];

fn numeric_flags() -> Vec<NumericFlag> {
    let f = |args, flag, range, lo, hi, index, sides| NumericFlag {
        args,
        flag,
        range,
        lo,
        hi,
        index,
        sides,
    };
    vec![
        f(
            &["--radius", "{}", "x.glb"],
            "--radius",
            "0.001 ≤ radius ≤ 1e7",
            0.001,
            1e7,
            0,
            BOTH,
        ),
        f(
            &["--turbidity", "{}", "x.glb"],
            "--turbidity",
            "1.7 ≤ T ≤ 10",
            1.7,
            10.0,
            0,
            BOTH,
        ),
        f(
            &["--exposure", "{}", "x.glb"],
            "--exposure",
            "-20 ≤ EV ≤ 20",
            -20.0,
            20.0,
            0,
            BOTH,
        ),
        f(
            &["--max-error", "{}", "x.glb"],
            "--max-error",
            "0.1 ≤ ΔE00 ≤ 50",
            0.1,
            50.0,
            0,
            BOTH,
        ),
        f(
            &["--sun", "{},0", "x.glb"],
            "--sun (zenith angle THETA, degrees)",
            "0 ≤ θs ≤ 90",
            0.0,
            90.0,
            0,
            BOTH,
        ),
        f(
            &["--sun", "30,{}", "x.glb"],
            "--sun (azimuth PHI, degrees)",
            "-360 ≤ φs ≤ 360",
            -360.0,
            360.0,
            0,
            BOTH,
        ),
        f(
            &["--model", "hosek-wilkie", "--ground-albedo", "{}", "x.glb"],
            "--ground-albedo",
            "0 ≤ ρ ≤ 1",
            0.0,
            1.0,
            0,
            BOTH,
        ),
        f(
            &["--model", "physical", "--altitude", "{}", "x.glb"],
            "--altitude",
            "0 ≤ altitude ≤ 50000",
            0.0,
            50000.0,
            0,
            BOTH,
        ),
        f(
            &["--model", "physical", "--ozone", "{}", "x.glb"],
            "--ozone",
            "0 ≤ ozone ≤ 1000",
            0.0,
            1000.0,
            0,
            BOTH,
        ),
        f(
            &[
                "--terrain",
                "--terrain-height",
                "0,1",
                "--terrain-size",
                "{}",
                "x.glb",
            ],
            "--terrain-size",
            "0.01 ≤ size ≤ 1.414e7",
            0.01,
            1.414e7,
            0,
            BOTH,
        ),
        f(
            &["--terrain", "--terrain-height", "{},0", "x.glb"],
            "--terrain-height",
            "-1000 ≤ h_min ≤ h_max ≤ 10000",
            -1000.0,
            10000.0,
            0,
            LOW,
        ),
        f(
            &["--terrain", "--terrain-height", "0,{}", "x.glb"],
            "--terrain-height",
            "-1000 ≤ h_min ≤ h_max ≤ 10000",
            -1000.0,
            10000.0,
            1,
            HIGH,
        ),
        f(
            &[
                "timelapse",
                "--lon",
                "0",
                "--date",
                "2020-03-20",
                "--utc-offset",
                "Z",
                "--lat",
                "{}",
            ],
            "--lat",
            "-90 to 90",
            -90.0,
            90.0,
            0,
            BOTH,
        ),
        f(
            &[
                "timelapse",
                "--lat",
                "0",
                "--date",
                "2020-03-20",
                "--utc-offset",
                "Z",
                "--lon",
                "{}",
            ],
            "--lon",
            "-180 to 180",
            -180.0,
            180.0,
            0,
            BOTH,
        ),
        f(
            &[
                "timelapse",
                "--lat",
                "0",
                "--lon",
                "0",
                "--date",
                "2020-03-20",
                "--utc-offset",
                "Z",
                "--elevation",
                "{}",
            ],
            "--elevation",
            "-1000 to 100000",
            -1000.0,
            100000.0,
            0,
            BOTH,
        ),
        f(
            &[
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
                "{}",
            ],
            "--step",
            "1 s to 24 h",
            1.0,
            86400.0,
            0,
            BOTH,
        ),
        f(
            &[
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
                "1h",
                "--animate",
                "a.glb",
                "--animate-rate",
                "{}",
            ],
            "--animate-rate",
            "0.01 to 3600",
            0.01,
            3600.0,
            0,
            BOTH,
        ),
    ]
}

/// A value just outside `bound` (below it when `low`): a few ulps, or a relative step
/// of `m` × 10^-`e` (always relative to at least 1, so a zero bound is left by a
/// normal number).
fn just_outside(bound: f64, low: bool, ulps: Option<u32>, m: f64, e: i32) -> f64 {
    match ulps {
        Some(k) if bound != 0.0 => {
            let mut v = bound;
            for _ in 0..k {
                v = if low { v.next_down() } else { v.next_up() };
            }
            v
        }
        _ => {
            let step = bound.abs().max(1.0) * m * 10f64.powi(-e);
            if low {
                bound - step
            } else {
                bound + step
            }
        }
    }
}

#[test]
fn every_numeric_flag_prints_a_refused_value_outside_its_printed_range() {
    use proptest::prelude::*;
    use proptest::test_runner::{Config, RngSeed, TestRunner};
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let seed = crate::common::proptest_seed("refused values of every numeric flag", 0x5EED_0016);
    for nf in numeric_flags() {
        let mut runner = TestRunner::new(Config {
            cases: 12,
            rng_seed: RngSeed::Fixed(seed),
            failure_persistence: None,
            ..Config::default()
        });
        let strategy = (
            proptest::sample::select(nf.sides.to_vec()),
            proptest::option::of(1u32..=3),
            1.0f64..10.0,
            1i32..=15,
        );
        let result = runner.run(&strategy, |(high, ulps, m, e)| {
            let bound = if high { nf.hi } else { nf.lo };
            let v = just_outside(bound, !high, ulps, m, e);
            prop_assume!(v < nf.lo || v > nf.hi);
            let typed = v.to_string();
            let args: Vec<String> = nf.args.iter().map(|a| a.replace("{}", &typed)).collect();
            let refs: Vec<&str> = args.iter().map(String::as_str).collect();
            let o = domegen(&refs, d);
            let e = err(&o);
            prop_assert_eq!(o.status.code(), Some(2), "{:?}: {}", refs, e);
            prop_assert!(e.contains(nf.flag), "{:?}: no {}: {}", refs, nf.flag, e);
            prop_assert!(
                e.contains(nf.range),
                "{:?}: no range {}: {}",
                refs,
                nf.range,
                e
            );
            let shown = printed_value(&e, nf.index);
            prop_assert!(
                shown < nf.lo || shown > nf.hi,
                "{:?}: printed {} inside {}: {}",
                refs,
                shown,
                nf.range,
                e
            );
            Ok(())
        });
        if let Err(e) = result {
            panic!("{}: {e}", nf.flag);
        }
    }
    assert!(!d.join("x.glb").exists());
    assert!(!d.join("a.glb").exists());
}

#[test]
fn dates_outside_the_supported_years_say_which_years() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for (date, needles) in [
        (
            "9999-12-31",
            &["--date 9999-12-31", "years 1583 to 5999", "SPA"][..],
        ),
        (
            "1582-12-31",
            &["--date 1582-12-31", "years 1583 to 5999", "Gregorian"][..],
        ),
        (
            "2023-02-29",
            &["--date 2023-02-29", "that day does not exist"][..],
        ),
        (
            "2023-13-01",
            &["--date 2023-13-01", "months run from 01 to 12"][..],
        ),
        ("23-1-1", &["--date 23-1-1", "four-digit year"][..]),
    ] {
        let mut a = tl(&[]);
        a[6] = date;
        let e = refused(&a, d, needles);
        assert!(!e.contains("must be a calendar date"), "{date}: {e}");
    }
    // A local date inside the years whose frames are not, in UTC.
    let mut a = tl(&[]);
    a[6] = "5999-12-31";
    a[8] = "-18:00";
    refused(&a, d, &["--date 5999-12-31", "in UTC"]);
    // The ends of the range are accepted.
    for date in ["1583-01-01", "5999-12-31"] {
        let out = d.join(date);
        let out = out.to_str().unwrap();
        let mut a = tl(&["--start", "12:00", "--end", "12:00", "--out-dir", out]);
        a[6] = date;
        let o = domegen(&a, d);
        assert!(o.status.success(), "{date}: {}", err(&o));
    }
}

/// A small valid 8-bit greyscale heightmap PNG at `path`; returns its bytes.
fn heightmap_png(path: &Path) -> Vec<u8> {
    image::GrayImage::from_fn(9, 9, |c, r| image::Luma([(r * 9 + c) as u8 * 3]))
        .save_with_format(path, image::ImageFormat::Png)
        .unwrap();
    std::fs::read(path).unwrap()
}

/// An input is never replaced by an output, however it is named.
#[test]
fn an_output_never_replaces_an_input() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let png = heightmap_png(&d.join("h.png"));
    std::fs::write(d.join("hm.glb"), &png).unwrap();
    std::os::unix::fs::symlink("h.png", d.join("link.png")).unwrap();
    std::fs::create_dir(d.join("sub")).unwrap();
    std::fs::hard_link(d.join("h.png"), d.join("sub/hard.hdr")).unwrap();
    let abs = d.join("h.png").display().to_string();
    let abs_needle = format!("--osgt {abs} is the --heightmap input");
    let terrain = ["--terrain-size", "600", "--terrain-height", "0,50"];
    let cases: Vec<(Vec<&str>, Vec<&str>)> = vec![
        (
            vec!["--heightmap", "h.png", "--preview", "h.png", "sky.glb"],
            vec![
                "--preview h.png is the --heightmap input",
                "an output never replaces an input",
            ],
        ),
        // Through a symlink, either way round.
        (
            vec!["--heightmap", "h.png", "--preview", "link.png", "sky.glb"],
            vec!["--preview link.png is the --heightmap input"],
        ),
        (
            vec!["--heightmap", "link.png", "--preview", "./h.png", "sky.glb"],
            vec!["--preview ./h.png is the --heightmap input"],
        ),
        // The positional output.
        (
            vec!["--heightmap", "hm.glb", "hm.glb"],
            vec!["the output hm.glb is the --heightmap input"],
        ),
        (
            vec!["--heightmap", "h.png", "sub/../h.png"],
            vec!["is the --heightmap input"],
        ),
        // A hard link (device + inode) and an absolute path.
        (
            vec!["--heightmap", "h.png", "--env", "sub/hard.hdr", "sky.glb"],
            vec!["--env sub/hard.hdr is the --heightmap input"],
        ),
        (
            vec!["--heightmap", "sub/hard.hdr", "--osgt", &abs, "sky.glb"],
            vec![&abs_needle],
        ),
    ];
    for (args, needles) in &cases {
        let mut a = args.clone();
        a.extend(terrain);
        let e = refused(&a, d, needles);
        assert!(e.contains("h.png") || e.contains("hm.glb"), "{e}");
        assert_eq!(std::fs::read(d.join("h.png")).unwrap(), png, "{a:?}");
        assert_eq!(std::fs::read(d.join("hm.glb")).unwrap(), png, "{a:?}");
        assert!(std::fs::symlink_metadata(d.join("link.png"))
            .unwrap()
            .file_type()
            .is_symlink());
        assert!(!d.join("sky.glb").exists(), "{a:?}: nothing written");
        assert!(temp_files(d).is_empty(), "{a:?}");
    }
    // A heightmap beside its outputs is fine.
    let mut ok = vec!["--heightmap", "link.png", "--preview", "p.png", "sky.glb"];
    ok.extend(terrain);
    let o = domegen(&ok, d);
    assert!(o.status.success(), "{}", err(&o));
    assert_eq!(std::fs::read(d.join("h.png")).unwrap(), png);
}

/// Linux's `PATH_MAX`: the longest path a system call takes, with its NUL.
const PATH_MAX: usize = 4096;

/// A folder under `d` whose path relative to `d` is at least `len` bytes, built from
/// components of at most 200 bytes; returns that relative path.
fn deep_folder(d: &Path, len: usize) -> String {
    let mut rel = String::new();
    while rel.len() < len {
        let want = (len - rel.len()).saturating_sub(1).clamp(1, 200);
        if !rel.is_empty() {
            rel.push('/');
        }
        rel.push_str(&"d".repeat(want));
        std::fs::create_dir(d.join(&rel)).unwrap();
    }
    rel
}

/// Paths longer than the system takes are refused before any work: the output's own
/// path, and the temporary file staged beside it (whose path is absolute).
#[test]
fn paths_longer_than_path_max_are_refused_before_any_work() {
    let dir = tempfile::tempdir().unwrap();
    let d = std::fs::canonicalize(dir.path()).unwrap();
    let base = d.display().to_string().len() + 1;
    let temp_name = ".domegen-XXXXXX.part".len();
    // The temporary file fits beside the output, the output's own path does not: this
    // used to fail only at the final rename, after all the work.
    let folder = deep_folder(&d, PATH_MAX - 240 - base);
    let name = format!("{}.glb", "n".repeat(240));
    let out = format!("{}/{folder}/{name}", d.display());
    assert!(out.len() >= PATH_MAX);
    assert!(base + folder.len() + 1 + temp_name < PATH_MAX);
    let e = refused(
        &["--texture", "2048x512", &out],
        &d,
        &[
            &format!("the path is {} bytes long", out.len()),
            "at most 4095 bytes",
            "PATH_MAX",
        ],
    );
    assert!(!e.contains("renaming"), "{e}");
    // The output fits, the temporary file staged beside it does not.
    let tight = deep_folder(&d.join(&folder), PATH_MAX - base - folder.len() - 1 - 12);
    let short = format!("{folder}/{tight}/s.glb");
    let full = base + folder.len() + 1 + tight.len();
    assert!(base + short.len() < PATH_MAX);
    assert!(full + 1 + temp_name >= PATH_MAX);
    let e = refused(
        &["--segments", "8", &short],
        &d,
        &[
            "the temporary file",
            ".domegen-XXXXXX.part",
            &format!("{} bytes long", full + 1 + temp_name),
            "at most 4095 bytes",
        ],
    );
    assert!(!e.contains("lock"), "{e}");
    // A preview is checked like the dome, and named by its flag.
    refused(
        &[
            "--segments",
            "8",
            "--preview",
            &out.replace(".glb", ".png"),
            "x.glb",
        ],
        &d,
        &["--preview /", "at most 4095 bytes"],
    );
    assert!(!d.join("x.glb").exists());
    // What the system takes is accepted: a path of 4095 bytes, and a short relative
    // path in a deep current folder (only the temporary file's path is absolute).
    let keep = PATH_MAX - 1 - base - folder.len() - 1;
    let fits = format!("{}/{folder}/{}", d.display(), &name[name.len() - keep..]);
    assert_eq!(fits.len(), PATH_MAX - 1);
    let o = domegen(&["--segments", "8", &fits], &d);
    assert!(o.status.success(), "{}", err(&o));
    let o = domegen(&["--segments", "8", &name], &d.join(&folder));
    assert!(o.status.success(), "{}", err(&o));
    // (Its absolute path is too long to name, so it is found by listing the folder.)
    let listed: Vec<String> = std::fs::read_dir(d.join(&folder))
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    assert!(listed.contains(&name), "{listed:?}");
    assert!(temp_files(&d.join(&folder)).is_empty());
}

/// [`domegen`] with `DOMEGEN_SIMD` set to `simd`.
fn domegen_simd(args: &[&str], dir: &Path, simd: &str) -> Output {
    Command::new(env!("CARGO_BIN_EXE_domegen"))
        .args(args)
        .current_dir(dir)
        .env("DOMEGEN_SIMD", simd)
        .stdin(Stdio::null())
        .output()
        .unwrap()
}

#[test]
fn bad_domegen_simd_values_are_refused_with_the_paths_this_cpu_has() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let have: Vec<&str> = domegen::SimdPath::available()
        .iter()
        .map(|p| p.name())
        .collect();
    let missing = domegen::SimdPath::ALL
        .iter()
        .find(|p| !p.is_available())
        .map(|p| p.name());
    let mut bad = vec!["avx3", "AVX2", " sse2", "sse2,avx2+fma"];
    bad.extend(missing);
    for value in bad {
        let o = domegen_simd(&["--segments", "8", "x.glb"], d, value);
        let e = err(&o);
        assert_eq!(o.status.code(), Some(2), "DOMEGEN_SIMD={value:?}: {e}");
        assert!(e.contains(&format!("DOMEGEN_SIMD '{value}'")), "{e}");
        assert!(
            e.contains(&format!("this CPU has {}", have.join(", "))),
            "{e}"
        );
        assert!(!d.join("x.glb").exists(), "DOMEGEN_SIMD={value:?}");
    }
    // Every path this CPU has is taken when asked for, and recorded.
    for p in &have {
        let o = domegen_simd(&["--segments", "8", "x.glb"], d, p);
        assert!(o.status.success(), "{p}: {}", err(&o));
        let glb = gltf::Gltf::from_slice(&std::fs::read(d.join("x.glb")).unwrap()).unwrap();
        let mesh = glb.meshes().next().unwrap();
        let extras: serde_json::Value =
            serde_json::from_str(mesh.extras().as_ref().unwrap().get()).unwrap();
        assert_eq!(extras["simd"], *p);
    }
}

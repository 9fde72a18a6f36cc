//! Planted files and interrupted runs: links, FIFOs, directories, hard links and huge
//! sparse files where domegen's lock, frames and manifest go; failed and concurrent
//! overwrites; shards sharing a folder; signals; a folder swapped mid-run. In every
//! case the run is refused or completes, and no file of the user's is lost or changed.

use crate::common::{domegen, frame_files, is_root, manifest, run_within, spawn_domegen};
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

fn err(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A small time-lapse into `out` with `extra` flags (`--segments 16 --step 1h` unless
/// given).
fn tl<'a>(out: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
    let mut v = vec![
        "timelapse",
        "--lat",
        "0",
        "--lon",
        "0",
        "--date",
        "2020-03-20",
        "--utc-offset",
        "Z",
        "--out-dir",
        out,
    ];
    for (f, val) in [("--segments", "16"), ("--step", "1h")] {
        if !extra.contains(&f) {
            v.extend([f, val]);
        }
    }
    v.extend(extra);
    v
}

fn refused(args: &[&str], dir: &Path, needles: &[&str]) -> String {
    let o = run_within(args, dir, Duration::from_secs(60));
    let e = err(&o);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {e}");
    for n in needles {
        assert!(e.contains(n), "{args:?}: stderr lacks {n:?}: {e}");
    }
    e
}

/// Every file of a folder (not following links) with its bytes, or its link target.
fn snapshot(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .map(|e| {
            let n = e.file_name().to_string_lossy().into_owned();
            let t = e.file_type().unwrap();
            let bytes = if t.is_symlink() {
                std::fs::read_link(e.path())
                    .unwrap()
                    .to_string_lossy()
                    .as_bytes()
                    .to_vec()
            } else if t.is_file() {
                std::fs::read(e.path()).unwrap()
            } else {
                b"<special>".to_vec()
            };
            (n, bytes)
        })
        .collect();
    v.sort();
    v
}

fn domegen_files(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with(".domegen"))
        .collect()
}

fn mkfifo(p: &Path) {
    assert!(Command::new("mkfifo").arg(p).status().unwrap().success());
}

#[cfg(unix)]
#[test]
fn a_planted_lock_is_never_followed_truncated_or_removed() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::create_dir(d.join("out")).unwrap();
    std::fs::write(d.join("p.txt"), b"precious\n").unwrap();
    let lock = d.join("out/.domegen.lock");
    let single = ["--segments", "16", "out/sky.glb"];
    let sequence = tl("out", &[]);
    // A symlink to a user's file, for a single dome and for a time-lapse.
    std::os::unix::fs::symlink("../p.txt", &lock).unwrap();
    refused(&single, d, &[".domegen.lock", "symlink"]);
    refused(&sequence, d, &[".domegen.lock", "symlink"]);
    assert_eq!(std::fs::read(d.join("p.txt")).unwrap(), b"precious\n");
    assert!(lock.is_symlink(), "the planted link was removed");
    // A dangling link creates nothing.
    std::fs::remove_file(&lock).unwrap();
    std::os::unix::fs::symlink("../created.txt", &lock).unwrap();
    refused(&single, d, &["symlink"]);
    assert!(
        !d.join("created.txt").exists(),
        "a dangling lock link made its target"
    );
    // A hard link to the user's file, and a file with other contents.
    std::fs::remove_file(&lock).unwrap();
    std::fs::hard_link(d.join("p.txt"), &lock).unwrap();
    refused(&sequence, d, &["hard links"]);
    std::fs::remove_file(&lock).unwrap();
    std::fs::write(&lock, b"my notes\n").unwrap();
    refused(&single, d, &["did not write"]);
    assert_eq!(std::fs::read(&lock).unwrap(), b"my notes\n");
    assert_eq!(std::fs::read(d.join("p.txt")).unwrap(), b"precious\n");
    assert!(!d.join("out/sky.glb").exists());
    // A FIFO and a directory.
    std::fs::remove_file(&lock).unwrap();
    mkfifo(&lock);
    refused(&single, d, &["FIFO"]);
    std::fs::remove_file(&lock).unwrap();
    std::fs::create_dir(&lock).unwrap();
    refused(&sequence, d, &["directory"]);
    std::fs::remove_dir(&lock).unwrap();
    // A lock a killed run left (its PID) is domegen's own and is reused.
    std::fs::write(&lock, b"4194304\n").unwrap();
    let o = run_within(&single, d, Duration::from_secs(60));
    assert!(o.status.success(), "{}", err(&o));
    assert!(
        domegen_files(&d.join("out")).is_empty(),
        "locks left behind"
    );
}

#[cfg(unix)]
#[test]
fn fifos_links_and_directories_under_a_frames_name_are_refused_before_any_read() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let seq = d.join("seq");
    let o = domegen(&tl("seq", &[]), d);
    assert!(o.status.success(), "{}", err(&o));
    std::fs::write(d.join("p.txt"), b"precious\n").unwrap();
    let frame = seq.join("frame-0010.glb");
    std::fs::remove_file(&frame).unwrap();
    // A FIFO: a read would block for ever.
    mkfifo(&frame);
    let before = snapshot(&seq);
    refused(&tl("seq", &["--resume"]), d, &["frame-0010.glb", "FIFO"]);
    refused(
        &tl("seq", &["--shard", "1/2"]),
        d,
        &["frame-0010.glb", "FIFO"],
    );
    refused(
        &tl("seq", &["--shard", "2/2"]),
        d,
        &["frame-0010.glb", "FIFO"],
    );
    assert_eq!(snapshot(&seq), before);
    std::fs::remove_file(&frame).unwrap();
    // A symlink out of the folder: a fresh run, --resume and --overwrite.
    std::os::unix::fs::symlink("../p.txt", &frame).unwrap();
    let before = snapshot(&seq);
    refused(&tl("seq", &[]), d, &["frame-0010.glb", "symlink"]);
    refused(&tl("seq", &["--resume"]), d, &["frame-0010.glb", "symlink"]);
    refused(
        &tl("seq", &["--step", "30m", "--overwrite"]),
        d,
        &["frame-0010.glb", "symlink"],
    );
    assert_eq!(snapshot(&seq), before);
    assert_eq!(std::fs::read(d.join("p.txt")).unwrap(), b"precious\n");
    std::fs::remove_file(&frame).unwrap();
    // The manifest as a link, with --overwrite.
    let m = seq.join("manifest.json");
    std::fs::rename(&m, d.join("old-manifest.json")).unwrap();
    std::os::unix::fs::symlink("../p.txt", &m).unwrap();
    refused(
        &tl("seq", &["--step", "30m", "--overwrite"]),
        d,
        &["manifest.json", "symlink"],
    );
    assert_eq!(std::fs::read(d.join("p.txt")).unwrap(), b"precious\n");
    std::fs::remove_file(&m).unwrap();
    // A directory under another sequence's frame name: named for what it is.
    std::fs::create_dir(seq.join("frame-0097.glb")).unwrap();
    refused(&tl("seq", &[]), d, &["frame-0097.glb", "a directory"]);
}

#[cfg(unix)]
#[test]
fn reads_are_bounded_by_what_domegen_writes() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let seq = d.join("seq");
    let o = domegen(&tl("seq", &[]), d);
    assert!(o.status.success(), "{}", err(&o));
    // A 6 GiB sparse file under a frame's name, and as the manifest.
    let frame = seq.join("frame-0009.glb");
    std::fs::File::create(&frame)
        .unwrap()
        .set_len(6 << 30)
        .unwrap();
    refused(
        &tl("seq", &["--resume"]),
        d,
        &["frame-0009.glb", "larger than"],
    );
    // Without --resume the run would replace the frame: a file no domegen run could
    // have written is not replaced either, in this folder or in a fresh one.
    refused(&tl("seq", &[]), d, &["frame-0009.glb", "larger than"]);
    assert_eq!(std::fs::metadata(&frame).unwrap().len(), 6 << 30);
    let fresh = d.join("fresh");
    std::fs::create_dir(&fresh).unwrap();
    let stray = fresh.join("frame-0002.glb");
    std::fs::File::create(&stray)
        .unwrap()
        .set_len(6 << 30)
        .unwrap();
    refused(&tl("fresh", &[]), d, &["frame-0002.glb", "larger than"]);
    assert_eq!(std::fs::metadata(&stray).unwrap().len(), 6 << 30);
    std::fs::remove_file(&frame).unwrap();
    let m = seq.join("manifest.json");
    std::fs::File::create(&m).unwrap().set_len(6 << 30).unwrap();
    refused(
        &tl("seq", &["--resume"]),
        d,
        &["manifest.json", "larger than"],
    );
    std::fs::remove_file(&m).unwrap();
    // A frame that is a link to an endless device.
    std::os::unix::fs::symlink("/dev/zero", &frame).unwrap();
    refused(&tl("seq", &["--resume"]), d, &["frame-0009.glb", "symlink"]);
}

#[test]
fn an_animated_file_never_lands_on_the_frame_folders_files() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::create_dir(d.join("r")).unwrap();
    for name in [
        "r/frame-0003.glb",
        "r/.domegen-x.glb",
        "r/../r/frame-0010.glb",
    ] {
        let mut a = tl("r", &[]);
        a.extend(["--animate", name]);
        refused(&a, d, &["--animate", "--out-dir"]);
    }
    assert!(std::fs::read_dir(d.join("r")).unwrap().next().is_none());
    // Beside the frames under its own name, it is fine.
    let mut a = tl("r", &[]);
    a.extend(["--animate", "r/day.glb"]);
    let o = domegen(&a, d);
    assert!(o.status.success(), "{}", err(&o));
    assert!(d.join("r/day.glb").is_file());
}

#[test]
fn overwrite_removes_only_the_old_sequences_own_frames() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let seq = d.join("seq");
    let o = domegen(&tl("seq", &["--step", "30m"]), d);
    assert!(o.status.success(), "{}", err(&o));
    // A user's file named like a frame that the new sequence does not write, and one
    // of the old frames changed by hand.
    std::fs::write(seq.join("frame-0047.glb"), b"my notes\n").unwrap();
    std::fs::write(seq.join("frame-0099.glb"), b"more notes\n").unwrap();
    let o = domegen(&tl("seq", &["--step", "2h", "--overwrite"]), d);
    assert!(o.status.success(), "{}", err(&o));
    let out = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(
        out.contains("left in place")
            && out.contains("frame-0047.glb")
            && out.contains("frame-0099.glb"),
        "reports what it left: {out}"
    );
    assert_eq!(
        std::fs::read(seq.join("frame-0047.glb")).unwrap(),
        b"my notes\n"
    );
    assert_eq!(
        std::fs::read(seq.join("frame-0099.glb")).unwrap(),
        b"more notes\n"
    );
    let m = manifest(&seq);
    let mut listed: Vec<String> = m["frames"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|f| f["file"].as_str().map(String::from))
        .collect();
    listed.extend(["frame-0047.glb".into(), "frame-0099.glb".into()]);
    listed.sort();
    assert_eq!(
        frame_files(&seq),
        listed,
        "only the new sequence and the user's files"
    );
    // A user's file where a new frame goes is not replaced: the run is refused.
    let o = domegen(&tl("seq", &["--step", "30m"]), d);
    assert_eq!(o.status.code(), Some(2), "{}", err(&o));
    std::fs::write(seq.join("frame-0004.glb"), b"mine\n").unwrap();
    let before = snapshot(&seq);
    refused(
        &tl("seq", &["--step", "1h", "--overwrite"]),
        d,
        &["frame-0004.glb", "not a frame"],
    );
    assert_eq!(snapshot(&seq), before);
}

/// A tmpfs of `size` mounted on `at` (root only), unmounted on drop.
struct Tmpfs(PathBuf);
impl Tmpfs {
    fn mount(at: &Path, options: &str) -> Option<Self> {
        if !is_root() {
            return None;
        }
        std::fs::create_dir_all(at).unwrap();
        let ok = Command::new("mount")
            .args(["-t", "tmpfs", "-o", options, "tmpfs"])
            .arg(at)
            .status()
            .is_ok_and(|s| s.success());
        ok.then(|| Tmpfs(at.to_path_buf()))
    }
}
impl Drop for Tmpfs {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(&self.0).status();
    }
}

#[test]
fn a_failed_overwrite_leaves_the_old_sequence_whole() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let Some(_fs) = Tmpfs::mount(&d.join("disk"), "size=8m") else {
        eprintln!("SKIPPED a_failed_overwrite_leaves_the_old_sequence_whole: needs root to mount a small tmpfs");
        return;
    };
    let old = ["--texture", "256x64", "--step", "1h"];
    let o = domegen(&tl("disk/seq", &old), d);
    assert!(o.status.success(), "{}", err(&o));
    let seq = d.join("disk/seq");
    let used: u64 = std::fs::read_dir(&seq)
        .unwrap()
        .flatten()
        .map(|e| e.metadata().unwrap().len())
        .sum();
    // Leave room for about a third of the new sequence's frames (12 frames per 6 h of
    // daylight at 30 min, each a little larger than the old ones).
    let free = {
        let out = Command::new("df")
            .args(["--output=avail", "-B1"])
            .arg(&seq)
            .output()
            .unwrap();
        String::from_utf8_lossy(&out.stdout)
            .lines()
            .nth(1)
            .unwrap()
            .trim()
            .parse::<u64>()
            .unwrap()
    };
    let ballast = free.saturating_sub(used / 2);
    std::fs::File::create(d.join("disk/ballast"))
        .unwrap()
        .set_len(0)
        .unwrap();
    {
        use std::io::Write;
        let mut f = std::fs::File::create(d.join("disk/ballast")).unwrap();
        let chunk = vec![1u8; 1 << 16];
        let mut left = ballast;
        while left > 0 {
            let n = left.min(chunk.len() as u64) as usize;
            if f.write_all(&chunk[..n]).is_err() {
                break;
            }
            left -= n as u64;
        }
    }
    let before = snapshot(&seq);
    let new = tl(
        "disk/seq",
        &["--texture", "512x128", "--step", "30m", "--overwrite"],
    );
    let o = domegen(&new, d);
    assert_eq!(o.status.code(), Some(1), "the disk is full: {}", err(&o));
    assert!(err(&o).contains("seq/"), "names the output: {}", err(&o));
    let after = snapshot(&seq);
    assert_eq!(
        after.iter().map(|(n, _)| n.clone()).collect::<Vec<_>>(),
        before.iter().map(|(n, _)| n.clone()).collect::<Vec<_>>(),
        "the folder's files changed"
    );
    assert!(after == before, "a frame or the manifest changed");
    // The old sequence still resumes.
    std::fs::remove_file(d.join("disk/ballast")).unwrap();
    let mut resume = tl("disk/seq", &old);
    resume.push("--resume");
    let o = domegen(&resume, d);
    assert!(o.status.success(), "{}", err(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("wrote 0 of"));
}

#[test]
fn a_read_only_folder_is_a_usage_error_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let Some(_fs) = Tmpfs::mount(&d.join("ro"), "size=1m,ro") else {
        eprintln!("SKIPPED a_read_only_folder_is_a_usage_error_naming_it: needs root to mount a read-only tmpfs");
        return;
    };
    refused(&["--segments", "8", "ro/sky.glb"], d, &["not writable"]);
    refused(&tl("ro", &[]), d, &["not writable"]);
}

#[cfg(unix)]
#[test]
fn a_dangling_symlink_out_dir_is_a_usage_error() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::os::unix::fs::symlink("nowhere", d.join("seq")).unwrap();
    refused(&tl("seq", &[]), d, &["--out-dir", "dangling symlink"]);
    assert!(!d.join("nowhere").exists());
}

#[test]
fn shards_of_one_sequence_share_a_folder_at_the_same_time() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::create_dir(d.join("seq")).unwrap();
    let extra = ["--step", "2m", "--texture", "256x64", "--jobs", "1"];
    let spawn = |args: Vec<&str>| spawn_domegen(&args, d);
    let shard = |k: &'static str| {
        let mut a = tl("seq", &extra);
        a.extend(["--shard", k]);
        a
    };
    let children: Vec<_> = ["1/3", "2/3", "3/3"].map(|k| spawn(shard(k))).into();
    // While they run: the same shard again, another sharding and another sequence
    // are refused.
    let lock = d.join("seq/.domegen-shard-2-of-3.lock");
    let t0 = Instant::now();
    while !lock.exists() && t0.elapsed() < Duration::from_secs(30) {
        std::thread::sleep(Duration::from_millis(2));
    }
    let again = run_within(&shard("2/3"), d, Duration::from_secs(60));
    let mut other_n = tl("seq", &extra);
    other_n.extend(["--shard", "1/2"]);
    let other_n = run_within(&other_n, d, Duration::from_secs(60));
    let other = run_within(&tl("seq", &["--step", "1h"]), d, Duration::from_secs(60));
    let single = run_within(
        &["--segments", "8", "seq/sky.glb"],
        d,
        Duration::from_secs(60),
    );
    let outs: Vec<Output> = children
        .into_iter()
        .map(|c| c.wait_with_output().unwrap())
        .collect();
    for o in &outs {
        assert!(o.status.success(), "a shard failed: {}", err(o));
    }
    let ran_alongside = outs
        .iter()
        .all(|o| String::from_utf8_lossy(&o.stdout).contains("wrote "));
    assert!(ran_alongside);
    for (o, what) in [
        (&again, "the same shard"),
        (&other_n, "another sharding"),
        (&other, "another sequence"),
        (&single, "a single dome"),
    ] {
        assert_eq!(o.status.code(), Some(2), "{what}: {}", err(o));
        assert!(err(o).contains("in use"), "{what}: {}", err(o));
    }
    // The last shard to finish wrote the complete manifest.
    let m = manifest(&d.join("seq"));
    let statuses: Vec<&str> = m["frames"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["status"].as_str().unwrap())
        .collect();
    assert!(
        !statuses.contains(&"missing"),
        "frames missing from the manifest"
    );
    let files = m["frames"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|f| f["file"].is_string())
        .count();
    assert_eq!(files, frame_files(&d.join("seq")).len());
    assert!(files > 300);
    assert!(
        domegen_files(&d.join("seq")).is_empty(),
        "locks left: {:?}",
        domegen_files(&d.join("seq"))
    );
}

#[test]
fn concurrent_runs_writing_the_same_outputs_leave_one_runs_complete_set() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let turbidities = ["2", "3", "4", "5", "6", "7"];
    let args = |t: &'static str, out: &'static str, png: &'static str| {
        vec![
            "--segments",
            "64",
            "--turbidity",
            t,
            "--preview",
            png,
            "--preview-size",
            "128",
            out,
        ]
    };
    // Each run's own pair, made alone.
    let mut pairs = Vec::new();
    for t in turbidities {
        let o = domegen(&args(t, "ref.glb", "ref.png"), d);
        assert!(o.status.success(), "{}", err(&o));
        pairs.push((
            std::fs::read(d.join("ref.glb")).unwrap(),
            std::fs::read(d.join("ref.png")).unwrap(),
        ));
    }
    let strip = |glb: &[u8]| -> Vec<u8> {
        // The GLB records its run time nowhere; compare whole files.
        glb.to_vec()
    };
    for _round in 0..3 {
        let children: Vec<_> = turbidities
            .iter()
            .map(|&t| {
                Command::new(env!("CARGO_BIN_EXE_domegen"))
                    .args(args(t, "sky.glb", "p.png"))
                    .current_dir(d)
                    .stdout(Stdio::null())
                    .stderr(Stdio::piped())
                    .spawn()
                    .unwrap()
            })
            .collect();
        for c in children {
            let o = c.wait_with_output().unwrap();
            assert!(o.status.success(), "{}", err(&o));
        }
        let got = (
            strip(&std::fs::read(d.join("sky.glb")).unwrap()),
            std::fs::read(d.join("p.png")).unwrap(),
        );
        assert!(
            pairs.iter().any(|(g, p)| strip(g) == got.0 && *p == got.1),
            "sky.glb and p.png come from different runs"
        );
    }
}

#[test]
fn a_killed_commit_is_rolled_back_by_the_next_run() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // What a run killed half-way through committing sky.glb and p.png leaves: sky.glb
    // already new, p.png new where none was, the old sky.glb as a backup, the journal.
    std::fs::write(d.join("sky.glb"), b"new, from the killed run").unwrap();
    std::fs::write(d.join("p.png"), b"new as well").unwrap();
    std::fs::write(d.join(".domegen-a1b2c3.bak"), b"the old sky.glb").unwrap();
    std::fs::write(
        d.join(".domegen-d4e5f6.jnl"),
        br#"[{"target":"sky.glb","backup":".domegen-a1b2c3.bak"},{"target":"p.png","backup":null}]"#,
    )
    .unwrap();
    // A backup of a commit that completed (no journal) is only swept.
    std::fs::write(d.join(".domegen-0f0f0f.bak"), b"stale").unwrap();
    let o = domegen(&["--segments", "8", "other.glb"], d);
    assert!(o.status.success(), "{}", err(&o));
    assert_eq!(
        std::fs::read(d.join("sky.glb")).unwrap(),
        b"the old sky.glb"
    );
    assert!(!d.join("p.png").exists(), "the killed run's new file stays");
    assert!(domegen_files(d).is_empty(), "{:?}", domegen_files(d));
}

#[cfg(unix)]
#[test]
fn sigint_and_sigterm_remove_the_runs_temporary_files_and_locks() {
    for (sig, code) in [("-INT", 130), ("-TERM", 143), ("-HUP", 129)] {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        std::fs::create_dir(d.join("seq")).unwrap();
        let args = tl(
            "seq",
            &["--step", "5m", "--texture", "2048x512", "--jobs", "1"],
        );
        let child = spawn_domegen(&args, d);
        let t0 = Instant::now();
        while frame_files(&d.join("seq")).len() < 3 && t0.elapsed() < Duration::from_secs(60) {
            std::thread::sleep(Duration::from_millis(1));
        }
        let kill = Command::new("kill")
            .args([sig, &child.id().to_string()])
            .status()
            .unwrap();
        assert!(kill.success());
        let o = child.wait_with_output().unwrap();
        assert_eq!(o.status.code(), Some(code), "{sig}: {}", err(&o));
        assert!(err(&o).contains("stopped by"), "{}", err(&o));
        assert!(
            domegen_files(&d.join("seq")).is_empty(),
            "{sig} left {:?}",
            domegen_files(&d.join("seq"))
        );
        // What it committed is complete: a resumed run keeps it.
        let kept = frame_files(&d.join("seq")).len();
        let mut resume = args.clone();
        resume.push("--resume");
        let o = domegen(&resume, d);
        assert!(o.status.success(), "{}", err(&o));
        assert!(
            String::from_utf8_lossy(&o.stdout).contains(&format!("({kept} kept")),
            "{}",
            String::from_utf8_lossy(&o.stdout)
        );
    }
}

#[cfg(unix)]
#[test]
fn a_folder_swapped_for_a_link_mid_run_is_still_the_one_written() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::create_dir(d.join("seq")).unwrap();
    std::fs::create_dir(d.join("elsewhere")).unwrap();
    let args = tl(
        "seq",
        &["--step", "1m", "--texture", "1024x256", "--jobs", "1"],
    );
    let child = spawn_domegen(&args, d);
    let t0 = Instant::now();
    while frame_files(&d.join("seq")).is_empty() && t0.elapsed() < Duration::from_secs(60) {
        std::thread::sleep(Duration::from_millis(1));
    }
    std::fs::rename(d.join("seq"), d.join("moved")).unwrap();
    std::os::unix::fs::symlink("elsewhere", d.join("seq")).unwrap();
    let o = child.wait_with_output().unwrap();
    assert!(o.status.success(), "{}", err(&o));
    assert!(
        std::fs::read_dir(d.join("elsewhere"))
            .unwrap()
            .next()
            .is_none(),
        "wrote into the folder the link points at"
    );
    let m = manifest(&d.join("moved"));
    let files = m["frames"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|f| f["file"].is_string())
        .count();
    assert_eq!(files, frame_files(&d.join("moved")).len());
}

/// xorshift64*: the sweep's fixed-seed generator.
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

/// What a planted name was, to check it is still that afterwards.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Planted {
    LinkToPrecious,
    DanglingLink,
    Fifo,
    Directory,
    Sparse,
}

#[cfg(unix)]
fn plant(path: &Path, kind: Planted) {
    match kind {
        Planted::LinkToPrecious => std::os::unix::fs::symlink("../precious.txt", path).unwrap(),
        Planted::DanglingLink => std::os::unix::fs::symlink("../made-by-a-link.txt", path).unwrap(),
        Planted::Fifo => mkfifo(path),
        Planted::Directory => std::fs::create_dir(path).unwrap(),
        Planted::Sparse => std::fs::File::create(path)
            .unwrap()
            .set_len(6 << 30)
            .unwrap(),
    }
}

#[cfg(unix)]
fn still(path: &Path, kind: Planted) -> bool {
    use std::os::unix::fs::FileTypeExt;
    let Ok(m) = std::fs::symlink_metadata(path) else {
        return false;
    };
    let t = m.file_type();
    match kind {
        Planted::LinkToPrecious | Planted::DanglingLink => t.is_symlink(),
        Planted::Fifo => t.is_fifo(),
        Planted::Directory => t.is_dir(),
        Planted::Sparse => t.is_file() && m.len() == 6 << 30,
    }
}

/// Random time-lapse argument vectors (the sequence, shard, resume, overwrite, night,
/// animation and physical-model knobs flags) over a folder where domegen's lock, a
/// frame and the manifest are planted, in random combinations, as links, FIFOs,
/// directories and huge sparse files. Every run ends (no hang), exits 0, 1 or 2 without
/// a panic, leaves no temporary or lock file, and the planted names and the file they
/// point at are unchanged.
#[cfg(unix)]
#[test]
fn random_sequences_over_planted_files_lose_nothing() {
    let cases: u64 = std::env::var("HOSTILE_CASES")
        .ok()
        .and_then(|s| s.parse::<u64>().ok())
        .map_or(160, |n| n / 12)
        .max(1);
    let flags: &[(&str, &[&str])] = &[
        ("--step", &["2h", "3h", "90m", "2h", "0", "x"]),
        ("--segments", &["8", "12", "8", "0"]),
        ("--texture", &["64x16", "32x8", "0"]),
        ("--shard", &["1/2", "2/2", "1/3", "3/2"]),
        ("--resume", &[]),
        ("--overwrite", &[]),
        ("--night", &[]),
        ("--sun-light", &[]),
        ("--model", &["physical", "hosek-wilkie", "preetham"]),
        ("--quality", &["draft"]),
        (
            "--knobs",
            &[
                "bins=12",
                "sky-view=8x8x8",
                "bins=0",
                "nonsense=1",
                "sky-view=8192x8192x8192",
            ],
        ),
        (
            "--animate",
            &["day.glb", "seq/day.glb", "seq/frame-0002.glb", "day.txt"],
        ),
        ("--animate-encoding", &["float", "snorm16", "bad"]),
        ("--max-memory", &["1G", "1K"]),
        ("--preview", &[]),
        ("--preview-size", &["16", "32", "8"]),
        ("--env", &["exr", "hdr", "png"]),
        ("--env-width", &["16", "32", "7"]),
        ("--osgt", &[]),
        (
            "--preview-animation",
            &[
                "day.png",
                "seq/day.png",
                "seq/frame-0002.png",
                "seq/manifest.json",
            ],
        ),
    ];
    let plantable = [
        ".domegen.lock",
        "frame-0006.glb",
        "frame-0002.glb",
        "manifest.json",
        "frame-0006.png",
        "frame-0002.exr",
    ];
    let kinds = [
        Planted::LinkToPrecious,
        Planted::DanglingLink,
        Planted::Fifo,
        Planted::Directory,
        Planted::Sparse,
    ];
    let mut rng = Rng(0x5EED_2222_0000_0022);
    let (mut ran, mut refused) = (0, 0);
    for case in 0..cases {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        std::fs::write(d.join("precious.txt"), b"precious\n").unwrap();
        let seq = d.join("seq");
        std::fs::create_dir(&seq).unwrap();
        // Sometimes an earlier sequence is there first.
        if rng.next() % 2 == 0 {
            let o = domegen(&tl("seq", &[]), d);
            assert!(o.status.success(), "{}", err(&o));
        }
        let mut planted = Vec::new();
        for name in plantable {
            if rng.next() % 5 == 0 {
                let kind = kinds[(rng.next() % kinds.len() as u64) as usize];
                let p = seq.join(name);
                if p.is_dir() {
                    std::fs::remove_dir(&p).unwrap();
                } else if std::fs::symlink_metadata(&p).is_ok() {
                    std::fs::remove_file(&p).unwrap();
                }
                plant(&p, kind);
                planted.push((p, kind));
            }
        }
        let mut args: Vec<String> = Vec::new();
        for _ in 0..(rng.next() % 4) {
            let (flag, values) = flags[(rng.next() % flags.len() as u64) as usize];
            if args.iter().any(|a| a == flag) {
                continue; // clap refuses a repeated flag; that case is in the dome sweep
            }
            args.push(flag.into());
            if !values.is_empty() {
                args.push(rng.pick(values).into());
            }
        }
        // The base's --step and --segments give way to the case's own.
        let mut full: Vec<&str> = tl("seq", &[]);
        let extra: Vec<&str> = args.iter().map(String::as_str).collect();
        for f in ["--step", "--segments"] {
            if extra.contains(&f) {
                if let Some(i) = full.iter().position(|a| *a == f) {
                    full.drain(i..i + 2);
                }
            }
        }
        full.extend(extra.iter());
        let o = run_within(&full, d, Duration::from_secs(120));
        let code = o.status.code();
        let e = err(&o);
        assert!(
            matches!(code, Some(0..=2)),
            "case {case} {full:?}: exit {code:?}: {e}"
        );
        assert!(!e.contains("panicked"), "case {case} {full:?}: {e}");
        if code == Some(0) {
            ran += 1;
        } else {
            refused += 1;
        }
        assert_eq!(
            std::fs::read(d.join("precious.txt")).unwrap(),
            b"precious\n",
            "case {case} {full:?} changed the linked file: {e}"
        );
        assert!(
            !d.join("made-by-a-link.txt").exists(),
            "case {case} {full:?} wrote through a dangling link"
        );
        for (p, kind) in &planted {
            assert!(
                still(p, *kind),
                "case {case} {full:?}: {} is no longer {kind:?}: {e}",
                p.display()
            );
        }
        let left: Vec<String> = domegen_files(&seq)
            .into_iter()
            .filter(|n| !planted.iter().any(|(p, _)| p.ends_with(n)))
            .collect();
        assert!(left.is_empty(), "case {case} {full:?} left {left:?}: {e}");
    }
    eprintln!(
        "{cases} random sequences over planted files: {ran} ran, {refused} refused; 0 files lost"
    );
}
